//! The Rhai engine as demwave configures it: limits, the wall-clock guard,
//! the sandboxed module resolver and the whole API.

use std::path::PathBuf;
use std::rc::Rc;

use rhai::Engine;

use super::sandbox::{Guard, Sandbox, SandboxResolver};
use super::{
    DEFAULT_MAX_OPERATIONS, MAX_ARRAY_SIZE, MAX_CALL_LEVELS, MAX_EXPR_DEPTH, MAX_FUNCTION_EXPR_DEPTH, MAX_MAP_SIZE, MAX_MODULES,
    MAX_STRING_SIZE,
};

pub struct EngineOptions {
    pub base: PathBuf,
    pub out_root: PathBuf,
    pub guard: Rc<Guard>,
}

pub fn new_engine(o: &EngineOptions) -> Engine {
    let mut e = Engine::new();
    e.set_max_operations(DEFAULT_MAX_OPERATIONS);
    e.set_max_call_levels(MAX_CALL_LEVELS);
    e.set_max_expr_depths(MAX_EXPR_DEPTH, MAX_FUNCTION_EXPR_DEPTH);
    // Sizes: a history of a million rows fits an array; past these a
    // script is stopped with an error instead of the process aborting on
    // an allocation (`a += a`, `s += s`, `a.pad(1e12, 0)`, `blob(1e11)`).
    e.set_max_array_size(MAX_ARRAY_SIZE);
    e.set_max_string_size(MAX_STRING_SIZE);
    e.set_max_map_size(MAX_MAP_SIZE);
    e.set_max_modules(MAX_MODULES);
    let guard = o.guard.clone();
    e.on_progress(move |_ops| {
        if guard.exceeded_now() {
            Some(format!("wall-clock limit of {} s exceeded (an endless loop?)", guard.limit.get()).into())
        } else if crate::io::interrupt::take_for_script() {
            // Ctrl-C in the REPL: stop the command, not the session.
            Some("interrupted (Ctrl-C)".into())
        } else {
            None
        }
    });
    let sandbox = Sandbox::new(&o.base, &o.out_root);
    e.set_module_resolver(SandboxResolver::new(sandbox.clone()));
    super::callback::register_sim_api(&mut e);
    super::repl::register_session_api(&mut e, sandbox.clone(), o.guard.clone());
    super::api_run::register_run_api(&mut e, sandbox, o.guard.clone());
    e
}
