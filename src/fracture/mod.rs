//! Ground that breaks: what the model keeps of its bonds' breaking (the
//! kernel breaks them, `model::contacts::BondStrengths::fails`).

mod watch;

pub use watch::CrackWatch;
