//! Artificial boundaries, one file per kind, and the static-to-dynamic switch.
//! `fixed` folds into zero inverse masses and `free` is no stage at all.

pub mod absorbing_layer;
pub mod free_field;
pub mod static_switch;
pub mod viscous;
pub mod viscous_spring;
