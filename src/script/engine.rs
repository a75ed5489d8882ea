//! The Rhai engine as demwave configures it: limits, the wall-clock guard
//! and the sandboxed module resolver. The API is registered on it by
//! `full_engine`; the parts that build engines of their own (a scene's
//! callbacks, a session's scene) are handed `full_engine::new_engine` as a
//! `MakeEngine`, so they need not import what imports them.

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

/// Makes an engine with the whole API (`full_engine::new_engine`).
pub type MakeEngine = fn(&EngineOptions) -> Engine;

/// The engine without its API, and the sandbox its API is to use.
pub fn base_engine(o: &EngineOptions) -> (Engine, Sandbox) {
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
    (e, sandbox)
}
