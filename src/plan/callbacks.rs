//! What the compiler asks of the scripting layer: the stages of a scene's
//! `callback` blocks. The plan defines the request, `script` answers it
//! (`script::callback_stages`), so the plan never names the script engine.

use super::Stage;
use crate::diag::Diag;
use crate::scene::Scene;

/// A scene's callback stages, by where they run.
#[derive(Default)]
pub struct CallbackStages {
    /// Every step, in the scene's order, where the compiler places them.
    pub step: Vec<Box<dyn Stage>>,
    /// Once before the first step (those at `static_end` first).
    pub at_start: Vec<Box<dyn Stage>>,
    /// Once after the last step.
    pub at_end: Vec<Box<dyn Stage>>,
    /// The dashpots the scripts set (`sim.set_dashpot`), applied after the
    /// velocity update.
    pub dashpots: Option<Box<dyn Stage>>,
}

/// Builds the callback stages of a scene whose groups are `groups`.
pub trait CallbackBuilder {
    fn build(&self, scene: &Scene, groups: &[Vec<u32>]) -> Result<CallbackStages, Diag>;
}
