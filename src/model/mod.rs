//! Solver data: disks, contacts, bonds.

pub mod contacts;
pub mod cracks;
pub mod disks;
pub mod energy;
pub mod field;
pub mod period;
pub mod relaxation;
pub mod state;
pub mod step_error;
pub mod world;
mod world_state;

pub use contacts::{Bonds, Contacts};
pub use disks::Disks;
pub use field::DiskField;
pub use period::Period;
pub use step_error::StepError;
pub use world::World;
