//! What the scene's boundaries add to the plan, collected side by side:
//! each kind's module reads its checked spec and adds its stages here
//! (`add_side`); the compiler places them. A kind is its grammar and check
//! entry, its module, and its line in [`add_side`].

use super::stages::BoundaryStages;
use crate::lang::diag::Diag;
use crate::model::World;
use crate::scene::{Boundary, BoundaryKind, Scene};

/// Adds the boundary `spec` acting on `disks` (its side's).
pub fn add_side(spec: &Boundary, disks: Vec<u32>, w: &mut World, scene: &Scene, out: &mut BoundaryStages) -> Result<(), Diag> {
    let disks = if matches!(spec.kind, BoundaryKind::Free | BoundaryKind::Fixed) { disks } else { without_loose(spec, disks, w, out) };
    match spec.kind {
        BoundaryKind::Free => out.notes.push(format!("boundary {}: free (no stage)", spec.side.name())),
        BoundaryKind::Fixed => super::fixed::add_side(spec, &disks, w, out),
        BoundaryKind::Viscous | BoundaryKind::ViscousSpring => super::viscous::add_side(spec, disks, w, scene, out),
        BoundaryKind::AbsorbingLayer => super::absorbing_layer::add_side(spec, disks, w, out)?,
        BoundaryKind::FreeField => super::free_field::add_side(spec, disks, w, out),
    }
    Ok(())
}

/// The side's disks but the loose ones (`super::connected`), said in the plan.
fn without_loose(spec: &Boundary, disks: Vec<u32>, w: &World, out: &mut BoundaryStages) -> Vec<u32> {
    let (kept, loose) = super::connected(&disks, w);
    if loose == 0 || kept.is_empty() {
        return disks;
    }
    out.notes
        .push(format!("boundary {}: {loose} loose disk(s) of the side (no bond, no contact) left out of its dashpots", spec.side.name()));
    kept
}
