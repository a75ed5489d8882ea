//! How the free-field column reaches the model's disks: by height bands
//! (a side disk takes the column disks beside it), and for an absorbing
//! layer closed by the free field (`closure = free_field`) disk for disk
//! and bond for bond, where the layer's pack repeats the column's.
//!
//! The column is one repeat of the pack, periodic along x: under a
//! vertically travelling wave the tiled ground moves as the column does,
//! repeat by repeat, so each layer disk's free field is the motion of the
//! column disk it repeats, and each layer bond's that of the column bond
//! it repeats. What the layer damps is the rest: the scattered field.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use crate::model::period::separation;
use crate::model::state::{StateReader, StateResult, StateWriter};
use crate::model::{Disks, World};
use crate::scene::Side;

/// Column disks in a height band per model disk, with their mass shares:
/// `members[start[n]..start[n + 1]]`.
pub struct Bands {
    start: Vec<u32>,
    members: Vec<u32>,
    share: Vec<f64>,
}

impl Default for Bands {
    fn default() -> Self {
        Bands { start: vec![0], members: Vec::new(), share: Vec::new() }
    }
}

impl Bands {
    /// Adds the band of a disk at height `y` of radius `r`: the column
    /// disks whose centres lie within `r` of `y` (none: the nearest one).
    pub fn push_band(&mut self, y: f64, r: f64, c: &Disks) -> Result<(), String> {
        let mut members: Vec<usize> = (0..c.len()).filter(|&t| (c.y[t] - y).abs() < r).collect();
        if members.is_empty() {
            // A band thinner than the column's disks: the nearest one.
            members = (0..c.len()).min_by(|&a, &t| (c.y[a] - y).abs().total_cmp(&(c.y[t] - y).abs())).into_iter().collect();
        }
        let mass: f64 = members.iter().map(|&t| c.mass[t]).sum();
        if members.is_empty() || mass <= 0.0 {
            return Err(format!("the free-field column has no disk at height {y:.4}"));
        }
        for t in members {
            self.members.push(t as u32);
            self.share.push(c.mass[t] / mass);
        }
        self.start.push(self.members.len() as u32);
        Ok(())
    }

    /// Adds a band of one column disk.
    pub fn push_disk(&mut self, t: u32) {
        self.members.push(t);
        self.share.push(1.0);
        self.start.push(self.members.len() as u32);
    }

    /// The band's mass-weighted velocity of model disk `n`.
    pub fn velocity(&self, n: usize, d: &Disks) -> [f64; 2] {
        self.mean(n, |t| [d.vx[t], d.vy[t]])
    }

    /// The band's mass-weighted mean of `value` (per column disk) for model disk `n`.
    fn mean(&self, n: usize, value: impl Fn(usize) -> [f64; 2]) -> [f64; 2] {
        let (a, b) = (self.start[n] as usize, self.start[n + 1] as usize);
        self.members[a..b].iter().zip(&self.share[a..b]).fold([0.0; 2], |v, (&t, &s)| {
            let u = value(t as usize);
            [v[0] + s * u[0], v[1] + s * u[1]]
        })
    }
}

/// What the column hands a layer closed by the free field each step
/// (written by the column's stage, read by the layer's).
#[derive(Default)]
pub struct LayerFreeField {
    /// Per layer disk (the layer's order): the free field's velocity at the
    /// whole step (the mean of the column's half-step velocities).
    pub velocity: Vec<[f64; 2]>,
    /// Per layer bond (the layer's order): the column bond repeating it
    /// ([`NO_BOND`]: none) and the sign its moment takes (its ends may be
    /// the other way round).
    pub column_bond: Vec<(u32, f64)>,
    /// Per column bond: its stretch, shear force and moment since the
    /// dynamic stage began, and this step's part of each.
    pub bond_change: Vec<[f64; 6]>,
}

/// No column bond repeats this layer bond.
pub const NO_BOND: u32 = u32::MAX;

pub type SharedFreeField = Arc<Mutex<LayerFreeField>>;

/// A layer's request for its free field: its damped disks and relaxed
/// bonds, in the orders of its stages, and where to put the field.
pub struct LayerRequest {
    pub side: Side,
    pub disks: Vec<u32>,
    pub bonds: Vec<u32>,
    pub shared: SharedFreeField,
}

/// What every layer closed by the free field takes from the column each
/// step, worked out once for all of them: the column disks' mean
/// velocities over the step and its bonds' changes.
pub struct ColumnMotion {
    /// Per column disk: its velocity before the column's step, then the
    /// mean over the step.
    velocity: Vec<[f64; 2]>,
    /// Per column bond: its overlap, shear force and moment when the
    /// dynamic stage began, and at the last step.
    start: Vec<[f64; 3]>,
    last: Vec<[f64; 3]>,
    /// Per column bond: [`LayerFreeField::bond_change`].
    bond_change: Vec<[f64; 6]>,
}

impl ColumnMotion {
    pub fn new(column: &World) -> Self {
        ColumnMotion {
            velocity: vec![[0.0; 2]; column.disks.len()],
            start: Vec::new(),
            last: Vec::new(),
            bond_change: vec![[0.0; 6]; column.contacts.bonded],
        }
    }

    /// Before the column's step: its velocities at the half step behind.
    pub fn before_step(&mut self, column: &Disks) {
        for (t, v) in self.velocity.iter_mut().enumerate() {
            *v = [column.vx[t], column.vy[t]];
        }
    }

    /// After the column's step: the mean velocities and the bonds' changes.
    pub fn after_step(&mut self, column: &World) {
        let c = &column.disks;
        for (t, v) in self.velocity.iter_mut().enumerate() {
            *v = [0.5 * (v[0] + c.vx[t]), 0.5 * (v[1] + c.vy[t])];
        }
        if self.start.is_empty() {
            self.start = (0..column.contacts.bonded).map(|b| bond_values(b, column)).collect();
            self.last.clone_from(&self.start);
        }
        for (b, ((out, start), last)) in self.bond_change.iter_mut().zip(&self.start).zip(&mut self.last).enumerate() {
            let v = bond_values(b, column);
            for n in 0..3 {
                out[n] = v[n] - start[n];
                out[3 + n] = v[n] - last[n];
            }
            *last = v;
        }
    }

    pub fn save(&self, w: &mut StateWriter) {
        w.values(&self.start);
        w.values(&self.last);
    }

    pub fn restore(&mut self, r: &mut StateReader) -> StateResult<()> {
        self.start = r.values()?;
        self.last = r.values()?;
        let bonds = self.bond_change.len();
        if !self.start.is_empty() && (self.start.len() != bonds || self.last.len() != bonds) {
            return Err(format!("{} column bonds saved for the layers, the column has {bonds}", self.start.len()));
        }
        Ok(())
    }
}

/// One layer's coupling to the column: per step, a look-up per layer disk
/// into the column's [`ColumnMotion`]; the layer's stages look its bonds'
/// changes up.
pub struct LayerCoupling {
    side: Side,
    bands: Bands,
    /// Layer disks that repeat a column disk (the rest take a height band).
    repeated_disks: usize,
    repeated_bonds: usize,
    shared: SharedFreeField,
}

/// A column bond's overlap, shear force and moment.
fn bond_values(b: usize, column: &World) -> [f64; 3] {
    let (c, cc) = (&column.disks, &column.contacts);
    let (i, j) = (cc.i[b] as usize, cc.j[b] as usize);
    let (dx, dy) = separation(column.period.as_ref(), c.x[j] - c.x[i], c.y[j] - c.y[i]);
    let [shear, moment] = column.bonds.state[b];
    [c.r[i] + c.r[j] - (dx * dx + dy * dy).sqrt(), shear, moment]
}

/// Relative tolerance (of the disk's radius) within which a layer disk
/// repeats a column disk: the same tiling puts them at the same place up
/// to rounding.
const SAME_PLACE: f64 = 1e-6;

impl LayerCoupling {
    /// `tiling`: where the model's pack's tiling starts along x (the
    /// column's starts at its own left edge: the same bricks, shifted).
    pub fn new(request: &LayerRequest, w: &World, column: &World, tiling: f64) -> Result<Self, String> {
        let (d, c) = (&w.disks, &column.disks);
        let period = column.period.expect("the column is periodic");
        let (x0, width) = (period.origin[0], period.length[0]);
        // Column disks by height, for the search.
        let mut by_height: Vec<u32> = (0..c.len() as u32).collect();
        by_height.sort_by(|&a, &b| c.y[a as usize].total_cmp(&c.y[b as usize]).then(a.cmp(&b)));
        let heights: Vec<f64> = by_height.iter().map(|&t| c.y[t as usize]).collect();
        let repeat_of = |k: usize| -> Option<u32> {
            let (x, y, r) = (d.x[k], d.y[k], d.r[k]);
            let tol = SAME_PLACE * r;
            let along = (x - tiling).rem_euclid(width);
            let from = heights.partition_point(|&h| h < y - tol);
            by_height[from..].iter().take_while(|&&t| c.y[t as usize] <= y + tol).copied().find(|&t| {
                let t = t as usize;
                let dx = (c.x[t] - x0).rem_euclid(width) - along;
                let dx = dx - width * (dx / width).round();
                dx.abs() <= tol && (c.r[t] - r).abs() <= tol
            })
        };
        let mut bands = Bands::default();
        let mut repeat = HashMap::new();
        for &k in &request.disks {
            match repeat_of(k as usize) {
                Some(t) => {
                    bands.push_disk(t);
                    repeat.insert(k, t);
                }
                None => bands.push_band(d.y[k as usize], d.r[k as usize], c)?,
            }
        }
        let repeated_disks = repeat.len();
        // A bond's end inside the region of interest (where sigma is 0) repeats a column disk too.
        for &b in &request.bonds {
            for k in [w.contacts.i[b as usize], w.contacts.j[b as usize]] {
                if let (std::collections::hash_map::Entry::Vacant(e), Some(t)) = (repeat.entry(k), repeat_of(k as usize)) {
                    e.insert(t);
                }
            }
        }
        // Column bonds by their ends.
        let cc = &column.contacts;
        let mut bond_of: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
        for b in 0..cc.bonded {
            bond_of.entry((cc.i[b].min(cc.j[b]), cc.i[b].max(cc.j[b]))).or_default().push(b as u32);
        }
        let mc = &w.contacts;
        let repeat_bond = |b: u32| -> Option<(u32, f64)> {
            let b = b as usize;
            let (i, j) = (mc.i[b], mc.j[b]);
            let (&ci, &cj) = (repeat.get(&i)?, repeat.get(&j)?);
            let (i, j) = (i as usize, j as usize);
            let s = separation(w.period.as_ref(), d.x[j] - d.x[i], d.y[j] - d.y[i]);
            let tol = SAME_PLACE * (d.r[i] + d.r[j]);
            bond_of.get(&(ci.min(cj), ci.max(cj)))?.iter().find_map(|&cb| {
                let (a, e) = (cc.i[cb as usize] as usize, cc.j[cb as usize] as usize);
                let t = separation(column.period.as_ref(), c.x[e] - c.x[a], c.y[e] - c.y[a]);
                let sign = if a == ci as usize { 1.0 } else { -1.0 };
                ((t.0 * sign - s.0).abs() <= tol && (t.1 * sign - s.1).abs() <= tol).then_some((cb, sign))
            })
        };
        let column_bond: Vec<(u32, f64)> = request.bonds.iter().map(|&b| repeat_bond(b).unwrap_or((NO_BOND, 1.0))).collect();
        let repeated_bonds = column_bond.iter().filter(|b| b.0 != NO_BOND).count();
        {
            let mut shared = request.shared.lock().expect("the layer's free field");
            shared.velocity = vec![[0.0; 2]; request.disks.len()];
            shared.column_bond = column_bond;
            shared.bond_change = vec![[0.0; 6]; cc.bonded];
        }
        Ok(LayerCoupling { side: request.side, bands, repeated_disks, repeated_bonds, shared: request.shared.clone() })
    }

    /// `demwave plan`'s words for it.
    pub fn describe(&self) -> String {
        let shared = self.shared.lock().expect("the layer's free field");
        format!(
            "layer {}: {} of {} disks and {} of {} bonds repeat the column's (the other disks take a height band; the other bonds are not relaxed)",
            self.side.name(),
            self.repeated_disks,
            shared.velocity.len(),
            self.repeated_bonds,
            shared.column_bond.len()
        )
    }

    /// After the column's step: the free field at the layer's disks and
    /// the column's bonds' changes, from `motion`.
    pub fn hand_over(&self, motion: &ColumnMotion) {
        let mut shared = self.shared.lock().expect("the layer's free field");
        for (n, out) in shared.velocity.iter_mut().enumerate() {
            *out = self.bands.mean(n, |t| motion.velocity[t]);
        }
        shared.bond_change.copy_from_slice(&motion.bond_change);
    }
}
