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
    /// The energy budget's books, when the scene records a budget quantity.
    pub books: Option<super::energy::Books>,
    /// The bonds that broke in the dynamic stage (kept only where bonds can break).
    pub cracks: Vec<super::cracks::Crack>,
}

impl World {
    /// Strain energy at the half step, where the velocities are (positions
    /// taken back by dt/2): kinetic plus this is the central-difference
    /// scheme's conserved energy to second order, where strain at the whole
    /// step would swing by O(omega dt) as energy moves.
    pub fn strain_energy_half_step(&self) -> f64 {
        self.contacts.strain_energy(&self.disks, 0.5 * self.dt, &self.bonds, self.period.as_ref()) + self.bonds.strain_energy()
    }

    /// Strain energy at the positions as they are (the whole step).
    pub fn strain_energy(&self) -> f64 {
        self.contacts.strain_energy(&self.disks, 0.0, &self.bonds, self.period.as_ref()) + self.bonds.strain_energy()
    }

    /// Bytes the model's arrays hold (disks, contacts and their adjacency,
    /// bonds), from their allocated sizes.
    pub fn model_bytes(&self) -> usize {
        #[allow(clippy::ptr_arg)] // the capacity, not the length, is what is held
        fn held<T>(v: &Vec<T>) -> usize {
            v.capacity() * std::mem::size_of::<T>()
        }
        let (d, c, b) = (&self.disks, &self.contacts, &self.bonds);
        let mut n =
            held(&d.material) + held(&c.bonded_out) + held(&c.free_out) + b.ref_overlap.held_bytes() + held(&b.state) + held(&b.broken);
        for v in [&d.x, &d.y, &d.vx, &d.vy, &d.spin, &d.fx, &d.fy, &d.torque, &d.r, &d.mass, &d.inv_mx, &d.inv_my, &d.inv_i, &d.x0, &d.y0] {
            n += held(v);
        }
        for v in [&c.kn, &c.ks, &c.friction, &c.shear] {
            n += held(v);
        }
        for v in [&c.i, &c.j, &c.adj_start, &c.adj] {
            n += held(v);
        }
        n += b.stiffness.held_bytes();
        if let Some(st) = &b.strength {
            for v in [&st.area, &st.inertia, &st.radius, &st.tensile, &st.shear, &st.tan_phi] {
                n += held(v);
            }
        }
        if let Some(r) = &b.relaxation {
            n += held(&r.memory) + held(&r.fit);
        }
        n
    }

    /// Releases the spare capacity left by building (up to half of each
    /// array): memory per disk is then what the model holds.
    pub fn shrink_to_fit(&mut self) {
        let d = &mut self.disks;
        for v in [&mut d.x, &mut d.y, &mut d.vx, &mut d.vy, &mut d.spin, &mut d.fx, &mut d.fy, &mut d.torque] {
            v.shrink_to_fit();
        }
        for v in [&mut d.r, &mut d.mass, &mut d.inv_mx, &mut d.inv_my, &mut d.inv_i, &mut d.x0, &mut d.y0] {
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
        c.bonded_out.shrink_to_fit();
        c.free_out.shrink_to_fit();
        let b = &mut self.bonds;
        b.ref_overlap.shrink_to_fit();
        b.stiffness.shrink_to_fit();
        b.state.shrink_to_fit();
        b.broken.shrink_to_fit();
    }
}
