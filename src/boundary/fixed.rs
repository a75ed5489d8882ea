//! The fixed side: its disks' x, y and rotation held, folded into zero
//! inverse masses (no stage, no per-step cost).

use super::kind::BoundaryKind;
use super::stages::BoundaryStages;
use crate::diag::Diag;
use crate::lang::fields::Fields;
use crate::lang::kinds::{KindReader, SideFacts};
use crate::model::World;
use crate::scene::{Boundary, KindSpec, Scene};

/// The kind (its line in `boundary::KINDS`).
pub struct Fixed;

impl KindReader for Fixed {
    fn name(&self) -> &'static str {
        "fixed"
    }
    fn read(&self, _: &mut Fields, _: &SideFacts) -> Result<Box<dyn KindSpec>, Diag> {
        Ok(Box::new(FixedSpec))
    }
}

impl BoundaryKind for Fixed {
    fn add_side(&self, b: &Boundary, disks: Vec<u32>, w: &mut World, _: &Scene, out: &mut BoundaryStages) -> Result<(), Diag> {
        for &k in &disks {
            let k = k as usize;
            w.disks.inv_mx[k] = 0.0;
            w.disks.inv_my[k] = 0.0;
            w.disks.inv_i[k] = 0.0;
        }
        out.notes.push(format!("boundary {}: fixed, {} disks (zero inverse mass)", b.side.name(), disks.len()));
        Ok(())
    }
}

/// A fixed side has no fields of its own, and no dashpots.
#[derive(Clone, Debug)]
pub struct FixedSpec;

impl KindSpec for FixedSpec {
    fn name(&self) -> &'static str {
        "fixed"
    }
    fn has_dashpots(&self) -> bool {
        false
    }
}
