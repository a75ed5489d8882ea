//! What the scene's boundaries add to the plan, as each kind's module
//! fills it in (`sides::add_side`) and the compiler places it.

use super::column_coupling::LayerRequest;
use super::dashpots::ViscousBoundary;
use crate::plan::Stage;
use crate::scene::Boundary;

/// The boundaries' part of the plan.
#[derive(Default)]
pub struct BoundaryStages {
    /// Disks the static stage holds (the dynamic boundaries').
    pub held: Vec<u32>,
    /// Dashpots, applied after the velocity update (merged where sides
    /// share disks).
    pub dashpots: Vec<ViscousBoundary>,
    /// Stages that set their disks' velocities, after the velocity update
    /// and the dashpots (a rigid base).
    pub velocities: Vec<Box<dyn Stage>>,
    /// Force stages, before the velocity update, in the scenes' order.
    pub forces: Vec<Box<dyn Stage>>,
    /// Stages after the positions are updated, in order.
    pub after_positions: Vec<Box<dyn Stage>>,
    /// Per-disk stiffness (disk, kx, ky) the time step must allow for.
    pub stiffness: Vec<(u32, f64, f64)>,
    /// `demwave plan`'s set-up lines.
    pub notes: Vec<String>,
    /// The free-field sides: one column serves them all, built when every
    /// side is in ([`super::free_field::column_stage`]).
    pub free_field: Vec<(Boundary, Vec<u32>)>,
    /// Absorbing layers closed by the free field: the column gives them
    /// their free field.
    pub free_field_layers: Vec<LayerRequest>,
}
