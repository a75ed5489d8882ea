//! Cell-grid neighbour search with a skin: the unbonded part of the contact
//! list holds every pair closer than `r_i + r_j + skin`, rebuilt only when a
//! disk has moved more than half the skin since the last build.

use rayon::prelude::*;

use super::cell_grid::CellGrid;
use crate::model::contacts::J_BIT;
use crate::model::period::separation;
use crate::model::{Contacts, Disks, Period};

pub struct NeighbourGrid {
    pub skin: f64,
    pub rebuilds: u64,
    /// Times every disk's displacement was measured (the rest of the steps
    /// the world's travel bound showed no disk could have gone skin/2).
    pub measurements: u64,
    /// The largest displacement since the build, when last measured, and
    /// the world's travel then.
    measured: f64,
    travel_then: f64,
    x_ref: Vec<f64>,
    y_ref: Vec<f64>,
    /// Bonded partners `j > i` of each disk, for excluding bonded pairs.
    bonded_start: Vec<u32>,
    bonded: Vec<u32>,
    // Reused buffers.
    grid: CellGrid,
    cells: Vec<usize>,
    old: Vec<(u32, u32, f64)>,
    candidates: Vec<u32>,
    /// Pairs across a periodic edge, pushed after all the others.
    wrapped: Vec<(u32, u32, f64)>,
}

/// Per-pair contact parameters, from the disks' materials.
pub trait PairParams {
    fn params(&self, disks: &Disks, i: usize, j: usize) -> (f64, f64, f64);
}

impl NeighbourGrid {
    /// A grid for `contacts`, whose first `bonded` entries are the bonded
    /// pairs (excluded from the search).
    pub fn new(skin: f64, n_disks: usize, contacts: &Contacts) -> Self {
        let nb = contacts.bonded;
        let bonded_pairs = || contacts.i[..nb].iter().zip(&contacts.j[..nb]);
        let mut bonded_start = vec![0u32; n_disks + 1];
        for (&i, _) in bonded_pairs() {
            bonded_start[i as usize + 1] += 1;
        }
        for d in 0..n_disks {
            bonded_start[d + 1] += bonded_start[d];
        }
        let mut fill = bonded_start.clone();
        let mut bonded = vec![0u32; nb];
        for (&i, &j) in bonded_pairs() {
            bonded[fill[i as usize] as usize] = j;
            fill[i as usize] += 1;
        }
        for d in 0..n_disks {
            bonded[bonded_start[d] as usize..bonded_start[d + 1] as usize].sort_unstable();
        }
        NeighbourGrid {
            skin,
            rebuilds: 0,
            measurements: 0,
            measured: 0.0,
            travel_then: 0.0,
            x_ref: Vec::new(),
            y_ref: Vec::new(),
            bonded_start,
            bonded,
            grid: CellGrid::default(),
            cells: Vec::new(),
            old: Vec::new(),
            candidates: Vec::new(),
            wrapped: Vec::new(),
        }
    }

    /// True when some disk moved more than half the skin since the last
    /// build. Measures every disk only when the travel bound (the last
    /// measurement plus the world's travel since) allows that one has.
    pub fn needs_rebuild(&mut self, disks: &Disks, travel: f64) -> bool {
        if self.x_ref.len() != disks.len() {
            self.travel_then = travel;
            return true;
        }
        let half = 0.5 * self.skin;
        if self.measured + (travel - self.travel_then) < half {
            return false;
        }
        self.measurements += 1;
        // Over every disk: in parallel chunks, each a plain loop without an
        // early exit so that it vectorises.
        const CHUNK: usize = 4096;
        let (x, y) = (disks.x.par_chunks(CHUNK), disks.y.par_chunks(CHUNK));
        let moved2 = x
            .zip(y)
            .zip(self.x_ref.par_chunks(CHUNK).zip(self.y_ref.par_chunks(CHUNK)))
            .map(|((x, y), (xr, yr))| {
                let mut moved = 0.0f64;
                for k in 0..x.len() {
                    let (dx, dy) = (x[k] - xr[k], y[k] - yr[k]);
                    moved = moved.max(dx * dx + dy * dy);
                }
                moved
            })
            .reduce(|| 0.0, f64::max);
        self.measured = moved2.sqrt();
        self.travel_then = travel;
        // (A NaN position is passed over by the max: the stability watch reports it.)
        moved2 > half * half
    }

    fn is_bonded(&self, i: usize, j: u32) -> bool {
        let s = &self.bonded[self.bonded_start[i] as usize..self.bonded_start[i + 1] as usize];
        s.binary_search(&j).is_ok()
    }

    /// Fills `candidates` with the unbonded neighbours `j > i` of disk `i`
    /// within reach, sorted (the top bit set where the pair wraps a
    /// periodic edge), and returns how many.
    fn candidates_of(&mut self, disks: &Disks, period: Option<&Period>, i: usize) -> usize {
        self.candidates.clear();
        self.grid.around(i, &mut self.cells);
        for &c in &self.cells {
            for &j in self.grid.disks_in(c) {
                let ju = j as usize;
                if ju <= i {
                    continue;
                }
                let (dx, dy) = separation(period, disks.x[ju] - disks.x[i], disks.y[ju] - disks.y[i]);
                let wraps = dx != disks.x[ju] - disks.x[i] || dy != disks.y[ju] - disks.y[i];
                let reach = disks.r[i] + disks.r[ju] + self.skin;
                if dx * dx + dy * dy < reach * reach && !self.is_bonded(i, j) {
                    self.candidates.push(j | if wraps { J_BIT } else { 0 });
                }
            }
        }
        self.candidates.sort_unstable_by_key(|&j| j & !J_BIT);
        self.candidates.len()
    }

    /// Rebuilds the unbonded contacts (`contacts[first..]`), carrying the
    /// shear state of pairs that persist, and the per-disk adjacency.
    pub fn rebuild(&mut self, disks: &Disks, period: Option<&Period>, contacts: &mut Contacts, first: usize, params: &dyn PairParams) {
        self.rebuilds += 1;
        self.measured = 0.0;
        let n = disks.len();
        self.x_ref.clear();
        self.x_ref.extend_from_slice(&disks.x);
        self.y_ref.clear();
        self.y_ref.extend_from_slice(&disks.y);

        // Only pairs with shear to carry: any other new pair starts at 0.
        // (Reserved at its size: buffers grown by doubling leave freed
        // blocks behind that stay resident.)
        self.old.clear();
        self.old.reserve_exact(contacts.shear[first..].iter().filter(|s| **s != 0.0).count());
        for k in first..contacts.len() {
            if contacts.shear[k] != 0.0 {
                self.old.push((contacts.i[k], contacts.j[k], contacts.shear[k]));
            }
        }
        let before = contacts.len() - first;
        if period.is_some() {
            // The wrapped tail breaks the (i, j) order the merge below needs.
            self.old.sort_unstable_by_key(|&(i, j, _)| (i, j));
        }
        contacts.clear_from(first);
        self.wrapped.clear();

        // At most a few cells per disk, even when a disk has flown far away.
        self.grid.build(&disks.x, &disks.y, 2.0 * disks.r_max() + self.skin, period, 4 * n + 16);
        // Room for the new list: with an eighth to spare over the last one,
        // so that it is not regrown when it comes out a few pairs longer;
        // the first time, counted (a list grown from empty by doubling
        // leaves its freed smaller copies resident).
        let room = if before == 0 { (0..n).map(|i| self.candidates_of(disks, period, i)).sum() } else { before + before / 8 + 16 };
        contacts.reserve_unbonded(room);
        let mut old = 0usize;
        for i in 0..n {
            self.candidates_of(disks, period, i);
            for &jw in &self.candidates {
                let j = jw & !J_BIT;
                let key = (i as u32, j);
                while old < self.old.len() && (self.old[old].0, self.old[old].1) < key {
                    old += 1;
                }
                let shear = if old < self.old.len() && (self.old[old].0, self.old[old].1) == key { self.old[old].2 } else { 0.0 };
                if jw & J_BIT != 0 {
                    self.wrapped.push((i as u32, j, shear));
                } else {
                    let (kn, ks, mu) = params.params(disks, i, j as usize);
                    contacts.push(i as u32, j, kn, ks, mu, shear);
                }
            }
        }
        contacts.wrapped_from = contacts.len();
        for &(i, j, shear) in &self.wrapped {
            let (kn, ks, mu) = params.params(disks, i as usize, j as usize);
            contacts.push(i, j, kn, ks, mu, shear);
        }
        contacts.rebuild_adjacency(n);
    }
}
