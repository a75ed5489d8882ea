//! A world's state for a checkpoint: everything a step changes (every
//! disk array, the whole contact list with its shear history and
//! adjacency, the bonds' state), and the clock. What only the build sets
//! (bond stiffnesses and strengths, the periodic cell, the unbonded law)
//! comes from building the same scene again.

use super::contacts::BondValues;
use super::state::{StateReader, StateResult, StateWriter};
use super::World;

impl World {
    pub fn save_state(&self, w: &mut StateWriter) {
        w.section("world");
        for v in [self.t, self.dt, self.travel] {
            w.value(v);
        }
        w.value(self.step);
        let d = &self.disks;
        for a in [&d.x, &d.y, &d.vx, &d.vy, &d.spin, &d.fx, &d.fy, &d.torque, &d.r, &d.mass, &d.inv_mx, &d.inv_my, &d.inv_i, &d.x0, &d.y0] {
            w.values(a);
        }
        w.values(&d.material);
        let c = &self.contacts;
        w.values(&c.i);
        w.values(&c.j);
        w.value(c.bonded as u64);
        for a in [&c.kn, &c.ks, &c.friction, &c.shear] {
            w.values(a);
        }
        w.values(&c.bonded_out);
        w.values(&c.free_out);
        w.values(&c.adj_start);
        w.values(&c.adj);
        w.value(c.wrapped_from as u64);
        w.value(c.generation);
        let b = &self.bonds;
        match &b.ref_overlap {
            BondValues::Uniform(v) => {
                w.value(0u8);
                w.value(*v);
            }
            BondValues::PerBond(v) => {
                w.value(1u8);
                w.values(v);
            }
        }
        w.values(&b.state);
        w.values(&b.broken);
        if let Some(r) = &b.relaxation {
            w.value(r.active as u8);
            w.values(&r.memory);
        }
        if let Some(books) = &self.books {
            books.save(w);
        }
        if self.bonds.strength.is_some() {
            super::cracks::save(&self.cracks, w);
        }
    }

    /// Reads a state saved by `save_state` into a world built from the
    /// same scene (its disk and bond counts must match).
    pub fn restore_state(&mut self, r: &mut StateReader) -> StateResult<()> {
        r.section("world")?;
        self.t = r.value()?;
        self.dt = r.value()?;
        self.travel = r.value()?;
        self.step = r.value()?;
        let d = &mut self.disks;
        let n = d.len();
        for a in [
            &mut d.x,
            &mut d.y,
            &mut d.vx,
            &mut d.vy,
            &mut d.spin,
            &mut d.fx,
            &mut d.fy,
            &mut d.torque,
            &mut d.r,
            &mut d.mass,
            &mut d.inv_mx,
            &mut d.inv_my,
            &mut d.inv_i,
            &mut d.x0,
            &mut d.y0,
        ] {
            *a = r.values_of(n, "disks")?;
        }
        d.material = r.values_of(n, "disk materials")?;
        let bonds = self.bonds.len();
        let c = &mut self.contacts;
        c.i = r.values()?;
        c.j = r.values()?;
        c.bonded = r.value::<u64>()? as usize;
        for a in [&mut c.kn, &mut c.ks, &mut c.friction, &mut c.shear] {
            *a = r.values()?;
        }
        c.bonded_out = r.values()?;
        c.free_out = r.values()?;
        c.adj_start = r.values()?;
        c.adj = r.values()?;
        c.wrapped_from = r.value::<u64>()? as usize;
        c.generation = r.value()?;
        let pairs = c.i.len();
        let fits = c.j.len() == pairs
            && c.bonded == bonds
            && c.bonded <= pairs
            && c.shear.len() == pairs
            && c.bonded_out.len() == bonds
            && c.free_out.len() == pairs - bonds
            && c.adj_start.len() == n + 1
            && c.i.iter().chain(&c.j).all(|&k| (k as usize) < n)
            && c.wrapped_from <= pairs
            && c.adj_start.windows(2).all(|s| s[0] <= s[1])
            && c.adj_start.last().is_some_and(|&e| e as usize == c.adj.len())
            && c.adj.iter().all(|&a| ((a & !super::contacts::J_BIT) as usize) < pairs)
            && c.kn.len() == pairs - bonds
            && [&c.ks, &c.friction].iter().all(|v| v.len() == held_per_contact(c.law, pairs - bonds));
        if !fits {
            return Err(format!("the contact list does not fit the model ({pairs} contacts, {bonds} bonds, {n} disks)"));
        }
        let b = &mut self.bonds;
        b.ref_overlap = match r.value::<u8>()? {
            0 => BondValues::Uniform(r.value()?),
            1 => BondValues::PerBond(r.values_of(bonds, "bond overlaps")?),
            k => return Err(format!("bond overlaps of an unknown kind {k}")),
        };
        b.state = r.values_of(bonds, "bond states")?;
        b.broken = r.values_of(bonds, "broken bonds")?;
        if let Some(relaxation) = &mut b.relaxation {
            relaxation.active = r.value::<u8>()? != 0;
            relaxation.memory = r.values_of(relaxation.width() * bonds, "damping memory values")?;
        }
        if let Some(books) = &mut self.books {
            books.restore(r)?;
        }
        if self.bonds.strength.is_some() {
            self.cracks = super::cracks::restore(r, bonds)?;
        }
        Ok(())
    }

    /// A fingerprint of the model as built (its disks' radii, masses,
    /// materials and first positions, and its bonds): a checkpoint is
    /// resumed only into the model it was taken from.
    pub fn build_fingerprint(&self) -> u64 {
        let mut w = StateWriter::new();
        let d = &self.disks;
        for a in [&d.x, &d.y, &d.r, &d.mass, &d.inv_mx, &d.inv_my, &d.inv_i] {
            w.values(a);
        }
        w.values(&d.material);
        w.values(&self.contacts.i[..self.bonds.len()]);
        w.values(&self.contacts.j[..self.bonds.len()]);
        super::state::fnv1a(&w.bytes)
    }
}

/// How many shear stiffnesses and frictions the unbonded law holds for
/// `free` unbonded contacts: one each, or none (`ks = kn`, one friction).
fn held_per_contact(law: super::contacts::UnbondedLaw, free: usize) -> usize {
    match law {
        super::contacts::UnbondedLaw::PerContact => free,
        super::contacts::UnbondedLaw::ShearIsNormal { .. } => 0,
    }
}
