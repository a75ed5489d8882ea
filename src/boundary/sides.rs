//! What the scene's boundaries add to the plan, collected side by side:
//! each side's kind ([`super::KINDS`]) adds its stages, then each kind
//! finishes what its sides share; the compiler places them.

use super::stages::{BoundaryStages, SubModelCompiler};
use crate::diag::Diag;
use crate::model::World;
use crate::scene::{Boundary, Scene};

/// Adds every boundary of `scene`, each acting on its side's disks
/// (`side_disks`), then lets each kind finish.
pub fn add_sides(
    scene: &Scene,
    side_disks: &dyn Fn(&Boundary) -> Vec<u32>,
    w: &mut World,
    compile: &SubModelCompiler,
) -> Result<BoundaryStages, Diag> {
    let mut out = BoundaryStages::default();
    for b in &scene.boundaries {
        let disks = side_disks(b);
        if disks.is_empty() {
            return Err(Diag::at(b.span, format!("the {} side has no disks", b.side.name())));
        }
        let disks = if b.kind.has_dashpots() { without_loose(b, disks, w, &mut out) } else { disks };
        kind_of(b).add_side(b, disks, w, scene, &mut out)?;
    }
    for kind in super::KINDS {
        kind.finish(scene, w, &mut out, compile)?;
    }
    Ok(out)
}

/// The registered kind of a checked boundary.
fn kind_of(b: &Boundary) -> &'static dyn super::BoundaryKind {
    super::kind_named(b.kind.name()).expect("a checked boundary's kind is registered")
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
