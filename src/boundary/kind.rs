//! What a boundary kind is to the compiler: the checker's reader of its
//! fields ([`KindReader`]), and the stages it adds to its side.

use super::stages::{BoundaryStages, SubModelCompiler};
use crate::diag::Diag;
use crate::lang::kinds::KindReader;
use crate::model::World;
use crate::scene::{Boundary, Scene};

pub trait BoundaryKind: KindReader {
    /// Adds the side `b` (of this kind) acting on `disks`, its side's.
    fn add_side(&self, b: &Boundary, disks: Vec<u32>, w: &mut World, scene: &Scene, out: &mut BoundaryStages) -> Result<(), Diag>;
    /// Once every side is in: what the kind's sides share (the free-field
    /// column), from what they left in `out`.
    fn finish(&self, _scene: &Scene, _w: &World, _out: &mut BoundaryStages, _compile: &SubModelCompiler) -> Result<(), Diag> {
        Ok(())
    }
}
