//! `checkpoint { every = T }`: the run writes its whole state to
//! `checkpoint.bin` in its folder every T of simulated time, for
//! `demwave resume` (`run --checkpoint-every` does it by wall time).

use super::Checker;
use crate::diag::Diag;
use crate::lang::ast::Block;
use crate::lang::fields::{number, Fields};
use crate::lang::units::Dim;

/// Most checkpoints a run may write (each is the whole model).
const MAX_CHECKPOINTS: f64 = 10_000.0;

impl Checker {
    /// The interval, in seconds of simulated time.
    pub(super) fn checkpoint(&self, b: &Block, duration: f64) -> Result<f64, Diag> {
        let mut f = Fields::new(b, &self.env, "the checkpoint block")?;
        let Some(e) = f.value("every")? else {
            return Err(Diag::at(b.span, "a checkpoint block needs `every = T` (simulated time)"));
        };
        let t = number(&e, Dim::TIME, "every")?;
        if t.is_nan() || t <= 0.0 {
            return Err(Diag::at(e.span, "`every` must be a positive time"));
        }
        if duration / t > MAX_CHECKPOINTS {
            return Err(Diag::at(
                e.span,
                format!("every {t} s over a {duration} s run is {:.0} checkpoints, over the limit of {MAX_CHECKPOINTS}", duration / t),
            ));
        }
        f.finish(&["every"])?;
        Ok(t)
    }
}
