//! The flat contact list and, index-aligned with its first entries, the
//! parallel bonds.
//!
//! Contacts `0..bonds.len()` are the bonded pairs, in bond order, so bond
//! state can be updated in the same parallel pass as its contact without
//! indirection; the rest are unbonded neighbour pairs found by the grid.

/// Per-contact data. `i < j` always.
#[derive(Clone, Debug, Default)]
pub struct Contacts {
    pub i: Vec<u32>,
    pub j: Vec<u32>,
    /// Contacts `0..bonded` are the bonds' (their stiffnesses are in
    /// `Bonds`); `kn`, `ks` and `friction` hold the rest, contact `k` at
    /// `k - bonded` (`ks` and `friction` only as `law` says).
    pub bonded: usize,
    pub kn: Vec<f64>,
    pub ks: Vec<f64>,
    pub friction: Vec<f64>,
    /// How the unbonded contacts hold their law's parameters.
    pub law: UnbondedLaw,
    /// Linear shear force, incremental, in the contact's tangent direction.
    pub shear: Vec<f64>,
    /// Force records, written each step then gathered per disk. Bonded
    /// contact `k`'s at `bonded_out[k]`: force on `j` (x, y) and torques on
    /// `i` and `j`. Unbonded contact `k`'s at `free_out[k - bonded]`: force
    /// on `j` (x, y) and the shear force `fs`, its torques being
    /// `-r_i fs` and `-r_j fs` (worked out by the gather, to the same bits:
    /// 8 bytes a contact less to hold and to stream).
    pub bonded_out: Vec<[f64; 4]>,
    pub free_out: Vec<[f64; 3]>,
    /// Per-disk adjacency in fixed order: `adj[adj_start[d]..adj_start[d+1]]`
    /// are contact indices, with the top bit set where the disk is `j`.
    pub adj_start: Vec<u32>,
    pub adj: Vec<u32>,
    /// In a periodic model, the unbonded contacts from here on cross a
    /// periodic edge (the neighbour grid puts them last): only they need
    /// the minimum image.
    pub wrapped_from: usize,
    /// Counts the adjacency rebuilds: whatever depends on the list's order
    /// (the blocked step's layout) was made for one generation.
    pub generation: u64,
}

pub const J_BIT: u32 = 1 << 31;

/// How the unbonded contacts hold their stiffnesses and friction.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum UnbondedLaw {
    /// kn, ks and friction per contact.
    #[default]
    PerContact,
    /// Every pair's ks is its kn (each material's kappa is 1, as in the
    /// paper's scenes) and one friction holds for all: only kn is held per
    /// contact, 16 bytes a contact less to hold and to read each step.
    ShearIsNormal { friction: f64 },
}

impl UnbondedLaw {
    /// What is held per contact, for the plan's text.
    pub fn held(&self) -> String {
        match self {
            UnbondedLaw::PerContact => "kn, ks and friction per contact".into(),
            UnbondedLaw::ShearIsNormal { friction } => format!("kn per contact, ks = kn, friction {friction}"),
        }
    }
}

/// `s` cut at `n`, or two empty spans if `s` is (a parameter the law does
/// not hold per contact).
fn split_held<T>(s: &mut [T], n: usize) -> (&mut [T], &mut [T]) {
    if s.is_empty() {
        (s, &mut [])
    } else {
        s.split_at_mut(n)
    }
}

/// A span of new unbonded contacts, set one by one.
pub struct NewContacts<'a> {
    i: &'a mut [u32],
    j: &'a mut [u32],
    kn: &'a mut [f64],
    ks: &'a mut [f64],
    friction: &'a mut [f64],
    shear: &'a mut [f64],
    law: UnbondedLaw,
}

impl<'a> NewContacts<'a> {
    /// The first `n` contacts and the rest.
    pub fn split_at(self, n: usize) -> (NewContacts<'a>, NewContacts<'a>) {
        let (i, i2) = self.i.split_at_mut(n);
        let (j, j2) = self.j.split_at_mut(n);
        let (kn, kn2) = self.kn.split_at_mut(n);
        let (ks, ks2) = split_held(self.ks, n);
        let (friction, friction2) = split_held(self.friction, n);
        let (shear, shear2) = self.shear.split_at_mut(n);
        let law = self.law;
        (
            NewContacts { i, j, kn, ks, friction, shear, law },
            NewContacts { i: i2, j: j2, kn: kn2, ks: ks2, friction: friction2, shear: shear2, law },
        )
    }

    /// Contact `k` of the span: pair `(i, j)` with kn, ks, friction and shear.
    #[inline]
    pub fn set(&mut self, k: usize, i: u32, j: u32, [kn, ks, friction, shear]: [f64; 4]) {
        self.i[k] = i;
        self.j[k] = j;
        self.kn[k] = kn;
        match self.law {
            UnbondedLaw::PerContact => {
                self.ks[k] = ks;
                self.friction[k] = friction;
            }
            UnbondedLaw::ShearIsNormal { friction: shared } => {
                debug_assert!(ks.to_bits() == kn.to_bits() && friction.to_bits() == shared.to_bits(), "not the shared law");
            }
        }
        self.shear[k] = shear;
    }
}

/// A bonded contact's stiffnesses: kn, ks, friction of its linear contact
/// and kbn Ab, kbs Ab, kbn Ib of its bond.
pub type BondSet = [f64; 6];

/// A per-bond quantity held once when every bond has the same value (equal
/// disks of one material, as Pattern A: read from registers), or one per
/// bond.
#[derive(Clone, Debug)]
pub enum BondValues<T> {
    Uniform(T),
    PerBond(Vec<T>),
}

/// Every bond's stiffness set.
pub type BondStiffness = BondValues<BondSet>;

impl<T> Default for BondValues<T> {
    fn default() -> Self {
        BondValues::PerBond(Vec::new())
    }
}

impl<T: Copy + PartialEq> BondValues<T> {
    /// `value(b)` for bonds `0..n`, held once if all are the same (`same`
    /// says when two are), else per bond.
    pub fn of(n: usize, value: impl Fn(usize) -> T, same: impl Fn(&T, &T) -> bool) -> Self {
        match (0..n).next().map(&value) {
            Some(first) if (1..n).all(|b| same(&value(b), &first)) => BondValues::Uniform(first),
            _ => BondValues::PerBond((0..n).map(value).collect()),
        }
    }
    #[inline(always)]
    pub fn at(&self, b: usize) -> T {
        match self {
            BondValues::Uniform(s) => *s,
            BondValues::PerBond(v) => v[b],
        }
    }
    /// Bytes held (allocated) for the per-bond values.
    pub fn held_bytes(&self) -> usize {
        match self {
            BondValues::Uniform(_) => 0,
            BondValues::PerBond(v) => v.capacity() * std::mem::size_of::<T>(),
        }
    }
    pub fn shrink_to_fit(&mut self) {
        if let BondValues::PerBond(v) = self {
            v.shrink_to_fit();
        }
    }
}

/// Parallel bonds (Potyondy & Cundall): bond `b` is contact `b`.
#[derive(Clone, Debug, Default)]
pub struct Bonds {
    pub stiffness: BondStiffness,
    /// Overlap `r_i + r_j - d` when the bond formed: while the bond is
    /// intact the contact's linear spring and the bond's normal spring act
    /// on the change from it, in compression and tension alike (as a PFC
    /// contact bond), so bonded rock is linear-elastic for waves of either
    /// sign. The bond's normal force is `kbn Ab (overlap - ref_overlap)`,
    /// computed, not stored. A lattice's bonds all have the same (0): it is
    /// then held once.
    pub ref_overlap: BondValues<f64>,
    /// Shear force and moment on `j` (incremental). The shear force is the
    /// whole of an intact bond's: its linear contact's spring and the bond's
    /// (they take the same increments; the contact's `shear` slot stays 0
    /// until the bond breaks).
    pub state: Vec<[f64; 2]>,
    pub broken: Vec<bool>,
    /// Only when some bond has a finite strength: otherwise no strength
    /// arrays are held and the strength test is skipped.
    pub strength: Option<BondStrengths>,
    /// Rayleigh damping's `beta` of each bond (its dashpots `beta k` beside
    /// its springs, in the bonded kernel), when a material declares one:
    /// otherwise none is held and the kernel has no dashpot to add.
    pub beta: Option<BondValues<f64>>,
    /// Frequency-independent damping's mechanisms and their memory, when
    /// a material declares it (stepped in the bonded kernel).
    pub relaxation: Option<super::relaxation::Relaxation>,
}

/// What the strength test needs, per bond.
#[derive(Clone, Debug, Default)]
pub struct BondStrengths {
    pub area: Vec<f64>,
    pub inertia: Vec<f64>,
    pub radius: Vec<f64>,
    pub tensile: Vec<f64>,
    /// The shear strength, or the cohesion where `tan_phi` is not zero.
    pub shear: Vec<f64>,
    /// `tan phi` of the bond's friction angle.
    pub tan_phi: Vec<f64>,
}

/// How a bond broke.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BreakMode {
    Tension,
    Shear,
}

impl BreakMode {
    pub fn name(self) -> &'static str {
        match self {
            BreakMode::Tension => "tension",
            BreakMode::Shear => "shear",
        }
    }
    /// The mark a broken bond keeps in its state's first slot (its state
    /// is not read once it is broken).
    pub fn mark(self) -> f64 {
        match self {
            BreakMode::Tension => 1.0,
            BreakMode::Shear => 2.0,
        }
    }
    pub fn of_mark(mark: f64) -> Option<BreakMode> {
        if mark == 1.0 {
            Some(BreakMode::Tension)
        } else if mark == 2.0 {
            Some(BreakMode::Shear)
        } else {
            None
        }
    }
}

impl BondStrengths {
    pub fn reserve_exact(&mut self, n: usize) {
        for v in [&mut self.area, &mut self.inertia, &mut self.radius, &mut self.tensile, &mut self.shear, &mut self.tan_phi] {
            v.reserve_exact(n);
        }
    }
    /// How bond `b` fails, if it does, with normal force `fn_` (positive =
    /// compression), shear force `fs` and moment `m`: in tension where its
    /// largest tensile stress (normal force and bending) passes the tensile
    /// strength, else in shear where its shear stress passes the shear
    /// strength, `c + sigma_n tan phi` (`sigma_n` the normal stress,
    /// compression positive).
    #[inline(always)]
    pub fn fails(&self, b: usize, fn_: f64, fs: f64, m: f64) -> Option<BreakMode> {
        let a = self.area[b];
        let sigma = -fn_ / a + m.abs() * self.radius[b] / self.inertia[b];
        if sigma > self.tensile[b] {
            return Some(BreakMode::Tension);
        }
        let tau = fs.abs() / a;
        (tau > self.shear[b] + self.tan_phi[b] * (fn_ / a)).then_some(BreakMode::Shear)
    }
}

impl Bonds {
    pub fn len(&self) -> usize {
        self.state.len()
    }
    pub fn is_empty(&self) -> bool {
        self.state.is_empty()
    }
    /// Room for `n` more bonds' state, exactly (the stiffnesses and
    /// overlaps at bonding are made whole, `BondValues::of`).
    pub fn reserve_exact(&mut self, n: usize) {
        self.state.reserve_exact(n);
        self.broken.reserve_exact(n);
    }
    /// The bonds `of` (indices into these), in that order: a rank's share.
    pub fn subset(&self, of: &[u32]) -> Bonds {
        fn pick<T: Copy>(v: &[T], of: &[u32]) -> Vec<T> {
            of.iter().map(|&b| v[b as usize]).collect()
        }
        fn values<T: Copy>(v: &BondValues<T>, of: &[u32]) -> BondValues<T> {
            match v {
                BondValues::Uniform(x) => BondValues::Uniform(*x),
                BondValues::PerBond(p) => BondValues::PerBond(pick(p, of)),
            }
        }
        Bonds {
            stiffness: values(&self.stiffness, of),
            ref_overlap: values(&self.ref_overlap, of),
            state: pick(&self.state, of),
            broken: pick(&self.broken, of),
            strength: self.strength.as_ref().map(|s| BondStrengths {
                area: pick(&s.area, of),
                inertia: pick(&s.inertia, of),
                radius: pick(&s.radius, of),
                tensile: pick(&s.tensile, of),
                shear: pick(&s.shear, of),
                tan_phi: pick(&s.tan_phi, of),
            }),
            beta: self.beta.as_ref().map(|b| values(b, of)),
            relaxation: self.relaxation.as_ref().map(|r| r.subset(of)),
        }
    }
    pub fn broken_count(&self) -> usize {
        self.broken.iter().filter(|b| **b).count()
    }
    /// Shear and bending energy of the intact bonds, their contacts' shear
    /// springs included (the normal part is in `Contacts::strain_energy`,
    /// which knows the overlaps).
    pub fn strain_energy(&self) -> f64 {
        let part = |f: f64, k: f64| if k > 0.0 { 0.5 * f * f / k } else { 0.0 };
        (0..self.len())
            .filter(|&b| !self.broken[b])
            .map(|b| {
                let [s, m] = self.state[b];
                let [_, ks, _, _, ksa, kni] = self.stiffness.at(b);
                part(s, ks + ksa) + part(m, kni)
            })
            .sum()
    }
}

impl Contacts {
    pub fn len(&self) -> usize {
        self.i.len()
    }
    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }

    /// Drops the unbonded contacts from `start` (`>= bonded`) on.
    pub fn clear_from(&mut self, start: usize) {
        self.i.truncate(start);
        self.j.truncate(start);
        let params = start - self.bonded;
        self.kn.truncate(params);
        self.ks.truncate(params);
        self.friction.truncate(params);
        self.shear.truncate(start);
        self.free_out.truncate(params);
    }

    /// Room for `n` more bonded contacts, exactly (they hold no kn, ks,
    /// friction of their own).
    pub fn reserve_bonded(&mut self, n: usize) {
        self.i.reserve_exact(n);
        self.j.reserve_exact(n);
        self.shear.reserve_exact(n);
        self.bonded_out.reserve_exact(n);
    }

    /// A bond's contact, before any unbonded one (its stiffnesses go in `Bonds`).
    pub fn push_bonded(&mut self, i: u32, j: u32) {
        debug_assert_eq!(self.bonded, self.len(), "bonded contacts come first");
        self.i.push(i);
        self.j.push(j);
        self.shear.push(0.0);
        self.bonded_out.push([0.0; 4]);
        self.bonded += 1;
    }

    /// Room for `n` more unbonded contacts, exactly (none if there is).
    pub fn reserve_unbonded(&mut self, n: usize) {
        self.i.reserve_exact(n);
        self.j.reserve_exact(n);
        for v in [&mut self.kn, &mut self.shear] {
            v.reserve_exact(n);
        }
        if self.law == UnbondedLaw::PerContact {
            self.ks.reserve_exact(n);
            self.friction.reserve_exact(n);
        }
        self.free_out.reserve_exact(n);
    }

    /// Sets how the unbonded contacts hold their parameters, while none is
    /// listed (the grid's rebuild, after `clear_from`).
    pub fn set_law(&mut self, law: UnbondedLaw) {
        debug_assert_eq!(self.len(), self.bonded, "unbonded contacts listed");
        if law != self.law && law != UnbondedLaw::PerContact {
            (self.ks, self.friction) = (Vec::new(), Vec::new());
        }
        self.law = law;
    }

    /// Contact `k`'s force record as force on `j` (x, y) and torques on
    /// `i` and `j`, whichever kind it is (`r`: the disks' radii).
    pub fn record(&self, k: usize, r: &[f64]) -> [f64; 4] {
        if k < self.bonded {
            self.bonded_out[k]
        } else {
            let [fx, fy, fs] = self.free_out[k - self.bonded];
            [fx, fy, -r[self.i[k] as usize] * fs, -r[self.j[k] as usize] * fs]
        }
    }

    /// kn, ks and friction of unbonded contact `k` (`>= bonded`).
    #[inline]
    pub fn unbonded_params(&self, k: usize) -> (f64, f64, f64) {
        let p = k - self.bonded;
        match self.law {
            UnbondedLaw::PerContact => (self.kn[p], self.ks[p], self.friction[p]),
            UnbondedLaw::ShearIsNormal { friction } => (self.kn[p], self.kn[p], friction),
        }
    }

    /// `n` more unbonded contacts, zeroed, to be set in place (in parallel
    /// spans: `NewContacts::split_at`).
    pub fn extend_unbonded(&mut self, n: usize) -> NewContacts<'_> {
        let (len, params) = (self.len(), self.len() - self.bonded);
        self.i.resize(len + n, 0);
        self.j.resize(len + n, 0);
        self.kn.resize(params + n, 0.0);
        if self.law == UnbondedLaw::PerContact {
            self.ks.resize(params + n, 0.0);
            self.friction.resize(params + n, 0.0);
        }
        self.shear.resize(len + n, 0.0);
        self.free_out.resize(params + n, [0.0; 3]);
        NewContacts {
            i: &mut self.i[len..],
            j: &mut self.j[len..],
            kn: &mut self.kn[params..],
            ks: self.ks.get_mut(params..).unwrap_or_default(),
            friction: self.friction.get_mut(params..).unwrap_or_default(),
            shear: &mut self.shear[len..],
            law: self.law,
        }
    }

    /// Rebuilds the per-disk adjacency (counting sort: fixed order).
    pub fn rebuild_adjacency(&mut self, n_disks: usize) {
        self.generation += 1;
        self.adj_start.clear();
        self.adj_start.resize(n_disks + 1, 0);
        for k in 0..self.len() {
            self.adj_start[self.i[k] as usize + 1] += 1;
            self.adj_start[self.j[k] as usize + 1] += 1;
        }
        for d in 0..n_disks {
            self.adj_start[d + 1] += self.adj_start[d];
        }
        self.adj.clear();
        self.adj.resize(2 * self.len(), 0);
        // Filled with each disk's start as its cursor, which leaves it at the
        // next disk's start: shifted back by one after (no copy of the
        // starts at the rebuild's peak).
        for k in 0..self.len() {
            let (i, j) = (self.i[k] as usize, self.j[k] as usize);
            self.adj[self.adj_start[i] as usize] = k as u32;
            self.adj_start[i] += 1;
            self.adj[self.adj_start[j] as usize] = k as u32 | J_BIT;
            self.adj_start[j] += 1;
        }
        self.adj_start.copy_within(0..n_disks, 1);
        self.adj_start[0] = 0;
    }

    /// Strain energy stored in the linear springs (normal from the overlap,
    /// relative to the bonding overlap for intact bonds), with each centre
    /// taken back by `back` times its velocity.
    pub fn strain_energy(&self, d: &super::Disks, back: f64, bonds: &Bonds, period: Option<&super::Period>) -> f64 {
        let at = |k: usize| (d.x[k] - back * d.vx[k], d.y[k] - back * d.vy[k]);
        (0..self.len())
            .map(|k| {
                let (i, j) = (self.i[k] as usize, self.j[k] as usize);
                let ((xi, yi), (xj, yj)) = (at(i), at(j));
                let (dx, dy) = super::period::separation(period, xj - xi, yj - yi);
                let dist = (dx * dx + dy * dy).sqrt();
                let overlap = d.r[i] + d.r[j] - dist;
                // kn, ks and (bonds only) kbn Ab.
                let (kn, ks, kna) = if k < self.bonded {
                    let set = bonds.stiffness.at(k);
                    (set[0], set[1], set[3])
                } else {
                    let (kn, ks, _) = self.unbonded_params(k);
                    (kn, ks, 0.0)
                };
                let mut e = 0.0;
                if k < bonds.len() && !bonds.broken[k] {
                    let s = overlap - bonds.ref_overlap.at(k);
                    e += 0.5 * (kn + kna) * s * s;
                } else if overlap > 0.0 {
                    e += 0.5 * kn * overlap * overlap;
                }
                if ks > 0.0 {
                    e += 0.5 * self.shear[k] * self.shear[k] / ks;
                }
                e
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::{BondStrengths, BondValues, BreakMode};

    /// Mohr-Coulomb in the bond's own numbers: area 2, no bending (radius
    /// 0), tensile strength 3, cohesion 4, tan phi 0.5.
    #[test]
    fn a_bond_fails_in_tension_past_its_strength_and_in_shear_past_c_plus_sigma_tan_phi() {
        let s = BondStrengths {
            area: vec![2.0],
            inertia: vec![1.0],
            radius: vec![0.0],
            tensile: vec![3.0],
            shear: vec![4.0],
            tan_phi: vec![0.5],
        };
        // Tension: -fn / A against 3.
        assert_eq!(s.fails(0, -5.9, 0.0, 0.0), None);
        assert_eq!(s.fails(0, -6.1, 0.0, 0.0), Some(BreakMode::Tension));
        // Shear without normal stress: |fs| / A against c = 4.
        assert_eq!(s.fails(0, 0.0, 7.9, 0.0), None);
        assert_eq!(s.fails(0, 0.0, -8.1, 0.0), Some(BreakMode::Shear));
        // Compression 4 (fn = 8) adds 4 x 0.5 = 2: 6, so |fs| = 11.9 holds, 12.1 breaks.
        assert_eq!(s.fails(0, 8.0, 11.9, 0.0), None);
        assert_eq!(s.fails(0, 8.0, 12.1, 0.0), Some(BreakMode::Shear));
        // Tension 2 (fn = -4) takes 1 off: 3, so |fs| = 6.1 breaks.
        assert_eq!(s.fails(0, -4.0, 6.1, 0.0), Some(BreakMode::Shear));
        assert_eq!(s.fails(0, -4.0, 5.9, 0.0), None);
        // Past both, tension is how it broke.
        assert_eq!(s.fails(0, -7.0, 100.0, 0.0), Some(BreakMode::Tension));
    }

    #[test]
    fn bond_values_are_held_once_only_when_all_are_the_same() {
        let bits = |a: &f64, b: &f64| a.to_bits() == b.to_bits();
        assert!(matches!(BondValues::of(4, |_| 0.25, bits), BondValues::Uniform(v) if v == 0.25));
        // 0 and -0 compare equal but are not the same bits.
        let v = BondValues::of(3, |b| [0.0, -0.0, 0.0][b], bits);
        assert!(matches!(&v, BondValues::PerBond(p) if p.len() == 3));
        assert_eq!(v.at(1).to_bits(), (-0.0f64).to_bits());
        assert!(matches!(BondValues::of(3, |b| [0.0, -0.0, 0.0][b], |a, b| a == b), BondValues::Uniform(_)));
        assert_eq!(BondValues::<f64>::of(0, |_| 1.0, bits).held_bytes(), 0);
    }
}
