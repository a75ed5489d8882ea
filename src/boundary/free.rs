//! The free side: no stage at all (a free surface).

use super::kind::BoundaryKind;
use super::stages::BoundaryStages;
use crate::diag::Diag;
use crate::lang::fields::Fields;
use crate::lang::kinds::{KindReader, SideFacts};
use crate::model::World;
use crate::scene::{Boundary, KindSpec, Scene};

/// The kind (its line in `boundary::KINDS`).
pub struct Free;

impl KindReader for Free {
    fn name(&self) -> &'static str {
        "free"
    }
    fn read(&self, _: &mut Fields, _: &SideFacts) -> Result<Box<dyn KindSpec>, Diag> {
        Ok(Box::new(FreeSpec))
    }
}

impl BoundaryKind for Free {
    fn add_side(&self, b: &Boundary, _: Vec<u32>, _: &mut World, _: &Scene, out: &mut BoundaryStages) -> Result<(), Diag> {
        out.notes.push(format!("boundary {}: free (no stage)", b.side.name()));
        Ok(())
    }
}

/// A free side: nothing to read, nothing to add.
#[derive(Clone, Debug)]
pub struct FreeSpec;

impl KindSpec for FreeSpec {
    fn name(&self) -> &'static str {
        "free"
    }
    fn has_dashpots(&self) -> bool {
        false
    }
    fn adds_nothing(&self) -> bool {
        true
    }
}
