//! The scripting layer's answer to the compiler's request for callback
//! stages (`plan::callbacks`): each `callback` block's script loaded and
//! wrapped as a stage.

use std::cell::RefCell;
use std::path::Path;
use std::rc::Rc;

use super::callback::{load_script, LoadedScript, ScriptCallback, ScriptDashpots, Sim, SimState};
use crate::diag::Diag;
use crate::model::World;
use crate::plan::callbacks::{CallbackBuilder, CallbackStages};
use crate::plan::Stage;
use crate::scene::{CallbackAt, Scene};

/// Callbacks as Rhai script stages, their scripts run by engines made
/// with `make_engine` (`full_engine::new_engine`).
pub struct ScriptCallbacks {
    pub make_engine: super::engine::MakeEngine,
}

impl CallbackBuilder for ScriptCallbacks {
    /// The scene's callbacks as stages, one script loaded once however many
    /// callbacks name it, and the script-dashpot stage (only when the scene
    /// declares callbacks).
    fn build(&self, scene: &Scene, groups: &[Vec<u32>]) -> Result<CallbackStages, Diag> {
        let mut out = CallbackStages::default();
        if scene.callbacks.is_empty() {
            return Ok(out);
        }
        let state = SimState {
            world: World::default(),
            recorder: None,
            groups: scene.groups.iter().zip(groups).map(|(g, m)| (g.name.clone(), m.clone())).collect(),
            waves: scene.waves.clone(),
            params: scene.params.clone(),
            dashpots: Default::default(),
            store: Default::default(),
        };
        let sim = Sim(Rc::new(RefCell::new(state)));
        let mut loaded: Vec<(std::path::PathBuf, Rc<LoadedScript>)> = Vec::new();
        let mut static_end = Vec::new();
        let mut start = Vec::new();
        for cb in &scene.callbacks {
            let script = match loaded.iter().find(|(p, _)| *p == cb.script) {
                Some((_, s)) => s.clone(),
                None => {
                    let s = load_script(&cb.script, Path::new("out"), cb.timeout, self.make_engine).map_err(Diag::external)?;
                    loaded.push((cb.script.clone(), s.clone()));
                    s
                }
            };
            let stage = ScriptCallback::new(cb.clone(), script, sim.clone()).map_err(|m| Diag::at(cb.span, m))?;
            match cb.at {
                CallbackAt::Step => out.step.push(Box::new(stage)),
                CallbackAt::Start => start.push(Box::new(stage) as Box<dyn Stage>),
                CallbackAt::StaticEnd => static_end.push(Box::new(stage) as Box<dyn Stage>),
                CallbackAt::End => out.at_end.push(Box::new(stage)),
            }
        }
        out.at_start.extend(static_end);
        out.at_start.extend(start);
        out.dashpots = Some(Box::new(ScriptDashpots(sim)));
        Ok(out)
    }
}
