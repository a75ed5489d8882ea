//! What the scene's boundaries add to the plan, as each kind's module
//! fills it in (`sides::add_side`) and the compiler places it.

use super::column_coupling::LayerRequest;
use super::dashpots::ViscousBoundary;
use crate::diag::Diag;
use crate::model::World;
use crate::scene::{Boundary, Scene};
use crate::stage::{Plan, Stage};

/// The boundaries' part of the plan.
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
    /// The least time step limit of the models the boundaries step beside
    /// the model's (the free-field column's).
    pub dt_limit: f64,
}

impl Default for BoundaryStages {
    fn default() -> Self {
        BoundaryStages {
            held: Vec::new(),
            dashpots: Vec::new(),
            velocities: Vec::new(),
            forces: Vec::new(),
            after_positions: Vec::new(),
            stiffness: Vec::new(),
            notes: Vec::new(),
            free_field: Vec::new(),
            free_field_layers: Vec::new(),
            dt_limit: f64::INFINITY,
        }
    }
}

/// A model a boundary steps beside the scene's (the free-field column),
/// compiled by the compiler from the scene the boundary gives it.
pub struct SubModel {
    pub world: World,
    pub plan: Plan,
    /// It ran a static stage (its contact forces are its static state):
    /// its steps and the unbalanced force ratio it reached.
    pub settled: Option<(u64, f64)>,
    /// Its time step limit.
    pub dt_limit: f64,
}

/// The compiler, as a boundary is handed it to compile a [`SubModel`].
pub type SubModelCompiler<'a> = dyn Fn(&Scene) -> Result<SubModel, Diag> + 'a;
