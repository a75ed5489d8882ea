//! Everything the stages act on.

use super::{Bonds, Contacts, Disks};

#[derive(Clone, Debug, Default)]
pub struct World {
    pub disks: Disks,
    pub contacts: Contacts,
    pub bonds: Bonds,
    pub t: f64,
    pub dt: f64,
    pub step: u64,
}

impl World {
    pub fn strain_energy(&self) -> f64 {
        self.contacts.strain_energy(&self.disks.x, &self.disks.y, &self.disks.r, &self.bonds) + self.bonds.strain_energy()
    }
}
