//! The step plan: the compiler from a checked scene to an explicit,
//! ordered list of stages (`crate::stage`; YADE's engines, LAMMPS's
//! fixes), and the loop that runs it. Each declared effect is one stage
//! with its own timer; nothing the scene does not declare is in the list.

pub mod budget;
pub mod callbacks;
pub mod checkpoint;
pub mod compile;
pub mod drives;
pub mod engines;
pub mod fused;
pub mod fusion;
pub mod keep_warm;
pub mod ranks;
pub mod run;
pub mod run_parts;
pub mod statics;
pub mod time_step;

pub use crate::stage::{is, Context, Fusion, Localization, Plan, Stage, StepError};
pub(crate) use crate::stage::{restore_stages, save_stages};
