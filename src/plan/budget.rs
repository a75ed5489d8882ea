//! The energy budget at compile time: a scene whose monitors record a
//! budget quantity (`input`, `balance`, a term's work) keeps books. Its
//! stages then run apart (no fused passes), the plan's ledger books each
//! one by the role it declares, and a stage the books cannot account for
//! is refused, naming it.

use crate::diag::Diag;
use crate::ledger::{EnergyRole, Ledger};
use crate::model::energy::Books;
use crate::model::World;
use crate::scene::{Monitor, Scene};
use crate::stage::Plan;

/// The first monitor that records a budget quantity, if one does.
pub fn declared(scene: &Scene) -> Option<&Monitor> {
    scene.monitors.iter().find(|m| m.record.iter().any(|q| q.is_budget()))
}

/// Gives the plan its ledger and the world its books, or says why the
/// books cannot close on this scene.
pub fn keep_books(monitor: &Monitor, plan: &mut Plan, world: &mut World) -> Result<(), Diag> {
    let refuse = |why: String| Diag::at(monitor.span, format!("monitor `{}` records the energy budget, but {why}", monitor.name));
    let mut terms = Vec::new();
    for s in &plan.stages {
        match s.energy() {
            EnergyRole::Unaccounted => {
                return Err(refuse(format!("the books cannot account for what stage `{}` does to the model's energy", s.name())))
            }
            EnergyRole::Forces(t) | EnergyRole::Velocities(t) => terms.push(t),
            _ => {}
        }
    }
    plan.ledger = Some(Ledger::new(world.disks.len(), &terms));
    world.books = Some(Books::default());
    Ok(())
}

/// Opens the books where the dynamic stage begins (after the static
/// stage and the callbacks due at start): the model's kinetic and strain
/// energy then, each term at zero.
pub fn open_books(world: &mut World) {
    if world.books.is_some() {
        world.books = Some(Books::new(world.disks.kinetic_energy(), world.strain_energy_half_step()));
    }
}
