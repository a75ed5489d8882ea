//! The Rhai engine as demwave configures it: limits, the wall-clock guard,
//! the sandboxed module resolver and the whole API.

use std::path::PathBuf;
use std::rc::Rc;

use rhai::Engine;

use super::sandbox::{Guard, Sandbox, SandboxResolver};
use super::{DEFAULT_MAX_OPERATIONS, MAX_CALL_LEVELS};

pub struct EngineOptions {
    pub base: PathBuf,
    pub out_root: PathBuf,
    pub guard: Rc<Guard>,
}

pub fn new_engine(o: &EngineOptions) -> Engine {
    let mut e = Engine::new();
    e.set_max_operations(DEFAULT_MAX_OPERATIONS);
    e.set_max_call_levels(MAX_CALL_LEVELS);
    e.set_max_expr_depths(256, 128);
    let guard = o.guard.clone();
    e.on_progress(move |ops| {
        if ops % 4096 == 0 && guard.exceeded() {
            Some(format!("wall-clock limit of {} s exceeded (an endless loop?)", guard.limit.get()).into())
        } else {
            None
        }
    });
    let sandbox = Sandbox::new(&o.base, &o.out_root);
    e.set_module_resolver(SandboxResolver { sandbox: sandbox.clone() });
    super::callback::register_sim_api(&mut e);
    super::repl::register_session_api(&mut e, sandbox.clone(), o.guard.clone());
    super::api_run::register_run_api(&mut e, sandbox, o.guard.clone());
    e
}
