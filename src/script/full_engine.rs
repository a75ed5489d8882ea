//! The engine with demwave's whole API: the model in callbacks (`sim`),
//! sessions (`load`, `sim.advance`) and scenes and runs as values.

use rhai::Engine;

use super::engine::{base_engine, EngineOptions};

pub fn new_engine(o: &EngineOptions) -> Engine {
    let (mut e, sandbox) = base_engine(o);
    super::callback::register_sim_api(&mut e);
    super::session::register_session_api(&mut e, sandbox.clone(), o.guard.clone(), new_engine);
    super::api_run::register_run_api(&mut e, sandbox, o.guard.clone(), new_engine);
    e
}
