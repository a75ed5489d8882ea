//! The fusion pass: the compiler hands it the step's stages by slot, and it
//! places them in the plan with the updates between them, merging passes
//! where the stages declare they allow it (`Stage::fusion`):
//!
//! - the velocity and the position update go in one pass when every stage
//!   between them replaces the velocities of known disks only; those
//!   disks' positions are corrected after them (`DriftCorrection`);
//! - the contact stages, the gather and that update go in one blocked
//!   step (`BlockedStep`) when, besides, every force stage after the
//!   gather adds to known disks only (their update is redone after it,
//!   `LoadRedo`), nothing follows the gather in the core (gravity), and no
//!   static stage will put its reactions there.
//!
//! Stages are matched by what they are (their types), not by position.

use super::engines::*;
use super::fused::*;
use super::{is, Fusion, Plan, Stage};
use crate::model::World;

/// A step's stages by where they go.
pub struct Slots {
    /// Neighbour search, contact forces, gather and gravity, in order.
    pub core: Vec<Box<dyn Stage>>,
    /// Force stages after the core, before the velocity update.
    pub forces: Vec<Box<dyn Stage>>,
    /// Stages between the velocity and the position update.
    pub between: Vec<Box<dyn Stage>>,
    /// Stages after the position update.
    pub after_positions: Vec<Box<dyn Stage>>,
}

/// What else the pass must know of the step.
pub struct Needs {
    /// Something reads every disk's force (monitors or snapshots of forces).
    pub store_forces: bool,
    /// A static stage will put its reactions after the core.
    pub static_stage: bool,
    /// Every stage apart, in slot order, the updates unfused (the energy
    /// budget's ledger books each stage by itself).
    pub apart: bool,
}

/// Places `slots` in `plan`, fused where they allow it.
pub fn place(plan: &mut Plan, slots: Slots, needs: &Needs, world: &World) {
    let Slots { mut core, forces, between, after_positions } = slots;
    if needs.apart {
        plan.push_all(core);
        plan.push_all(forces);
        plan.push(VelocityUpdate);
        plan.push_all(between);
        plan.push(PositionUpdate);
        plan.push_all(after_positions);
        return;
    }
    let replaced = declared(&between, |f| f.replaced_velocities());
    let loaded = declared(&forces, |f| f.loaded_disks());
    // Where the contact stages begin, when they fuse with the gather and the update.
    let fused_from = contact_tail(&core).filter(|_| loaded.is_some() && !needs.static_stage && replaced.is_some());
    let keep = match (&replaced, between.is_empty()) {
        // A few boundary disks: one pass over every disk, then those
        // corrected, instead of two passes.
        (Some(disks), false) => Some(KeptPositions::new(disks.clone())),
        _ => None,
    };
    if let Some(at) = fused_from {
        core.truncate(at);
        plan.push_all(core);
        plan.forces_on_demand = !needs.store_forces;
        let loaded = (!forces.is_empty()).then(|| LoadedDisks::new(loaded.unwrap_or_default()));
        plan.push(BlockedStep::new(GatherIntegrate::new(keep.clone(), needs.store_forces, loaded.clone()), world));
        if let Some(loaded) = loaded {
            plan.final_forces = loaded.disks.to_vec();
            plan.push(LoadRedo { loaded, stages: forces });
        }
    } else {
        plan.push_all(core);
        plan.push_all(forces);
        if replaced.is_some() {
            plan.push(Integrate { keep: keep.clone() });
        } else {
            plan.push(VelocityUpdate);
        }
    }
    plan.push_all(between);
    match keep {
        Some(keep) => plan.push(DriftCorrection(keep)),
        None if replaced.is_none() => plan.push(PositionUpdate),
        None => {}
    }
    plan.push_all(after_positions);
}

/// The disks every stage of `stages` declares (`what`), if every one does.
fn declared(stages: &[Box<dyn Stage>], what: fn(Fusion<'_>) -> Option<&[u32]>) -> Option<Vec<u32>> {
    stages.iter().map(|s| what(s.fusion()).map(|d| d.to_vec())).collect::<Option<Vec<_>>>().map(|v| v.concat())
}

/// Where the core's contact stages begin, if the core ends with them and
/// the gather (nothing after the gather: gravity adds to every disk).
fn contact_tail(core: &[Box<dyn Stage>]) -> Option<usize> {
    let fusable = |s: &dyn Stage| is::<BondedForces>(s) || is::<UnbondedForces>(s) || is::<Gather>(s);
    let last = core.last()?;
    if !is::<Gather>(last.as_ref()) {
        return None;
    }
    Some(core.iter().rposition(|s| !fusable(s.as_ref())).map_or(0, |k| k + 1))
}
