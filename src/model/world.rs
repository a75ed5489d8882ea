//! Everything the stages act on.

use super::{Bonds, Contacts, Disks, Period};

#[derive(Clone, Debug, Default)]
pub struct World {
    pub disks: Disks,
    pub contacts: Contacts,
    pub bonds: Bonds,
    /// The periodic cell, if the scene declares one.
    pub period: Option<Period>,
    pub t: f64,
    pub dt: f64,
    pub step: u64,
    /// Sum over the steps taken of the farthest any disk moved in that
    /// step (`dt max |v|`, added by the position update): a bound on how
    /// far any disk has gone between two of its values, so the neighbour
    /// grid need not measure every disk every step.
    pub travel: f64,
}

impl World {
    /// Strain energy at the half step, where the velocities are (positions
    /// taken back by dt/2): kinetic plus this is the central-difference
    /// scheme's conserved energy to second order, where strain at the whole
    /// step would swing by O(omega dt) as energy moves.
    pub fn strain_energy_half_step(&self) -> f64 {
        self.contacts.strain_energy(&self.disks, 0.5 * self.dt, &self.bonds, self.period.as_ref())
            + self.bonds.strain_energy(&self.contacts)
    }

    /// Strain energy at the positions as they are (the whole step).
    pub fn strain_energy(&self) -> f64 {
        self.contacts.strain_energy(&self.disks, 0.0, &self.bonds, self.period.as_ref()) + self.bonds.strain_energy(&self.contacts)
    }

    /// Releases the spare capacity left by building (up to half of each
    /// array): memory per disk is then what the model holds.
    pub fn shrink_to_fit(&mut self) {
        let d = &mut self.disks;
        for v in [&mut d.x, &mut d.y, &mut d.vx, &mut d.vy, &mut d.spin, &mut d.fx, &mut d.fy, &mut d.torque] {
            v.shrink_to_fit();
        }
        for v in [&mut d.r, &mut d.mass, &mut d.inertia, &mut d.inv_mx, &mut d.inv_my, &mut d.inv_i, &mut d.x0, &mut d.y0] {
            v.shrink_to_fit();
        }
        d.material.shrink_to_fit();
        let c = &mut self.contacts;
        for v in [&mut c.kn, &mut c.ks, &mut c.friction, &mut c.shear] {
            v.shrink_to_fit();
        }
        for v in [&mut c.i, &mut c.j, &mut c.adj_start, &mut c.adj] {
            v.shrink_to_fit();
        }
        c.out.shrink_to_fit();
        let b = &mut self.bonds;
        for v in [&mut b.kn_area, &mut b.ks_area, &mut b.kn_inertia, &mut b.ref_overlap] {
            v.shrink_to_fit();
        }
        b.state.shrink_to_fit();
        b.broken.shrink_to_fit();
    }
}
