//! Cell-grid neighbour search with a skin: the unbonded part of the contact
//! list holds every pair closer than `r_i + r_j + skin`, rebuilt only when a
//! disk has moved more than half the skin since the last build.

use rayon::prelude::*;

use crate::model::{Contacts, Disks};

pub struct NeighbourGrid {
    pub skin: f64,
    pub rebuilds: u64,
    x_ref: Vec<f64>,
    y_ref: Vec<f64>,
    /// Bonded partners `j > i` of each disk, for excluding bonded pairs.
    bonded_start: Vec<u32>,
    bonded: Vec<u32>,
    // Reused buffers.
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    cell_disks: Vec<u32>,
    old_keys: Vec<(u32, u32)>,
    old_shear: Vec<f64>,
    candidates: Vec<u32>,
}

/// Per-pair contact parameters, from the disks' materials.
pub trait PairParams {
    fn params(&self, i: usize, j: usize) -> (f64, f64, f64);
}

impl NeighbourGrid {
    pub fn new(skin: f64, n_disks: usize, bonded_pairs: &[(u32, u32)]) -> Self {
        let mut bonded_start = vec![0u32; n_disks + 1];
        for &(i, _) in bonded_pairs {
            bonded_start[i as usize + 1] += 1;
        }
        for d in 0..n_disks {
            bonded_start[d + 1] += bonded_start[d];
        }
        let mut fill = bonded_start.clone();
        let mut bonded = vec![0u32; bonded_pairs.len()];
        for &(i, j) in bonded_pairs {
            bonded[fill[i as usize] as usize] = j;
            fill[i as usize] += 1;
        }
        for d in 0..n_disks {
            bonded[bonded_start[d] as usize..bonded_start[d + 1] as usize].sort_unstable();
        }
        NeighbourGrid {
            skin,
            rebuilds: 0,
            x_ref: Vec::new(),
            y_ref: Vec::new(),
            bonded_start,
            bonded,
            cell_of: Vec::new(),
            cell_start: Vec::new(),
            cell_disks: Vec::new(),
            old_keys: Vec::new(),
            old_shear: Vec::new(),
            candidates: Vec::new(),
        }
    }

    /// True when some disk moved more than half the skin since the last build.
    pub fn needs_rebuild(&self, disks: &Disks) -> bool {
        if self.x_ref.len() != disks.len() {
            return true;
        }
        let lim = 0.25 * self.skin * self.skin;
        // Every step, over every disk: in parallel chunks, each a plain
        // loop without an early exit so that it vectorises.
        const CHUNK: usize = 4096;
        let (x, y) = (disks.x.par_chunks(CHUNK), disks.y.par_chunks(CHUNK));
        x.zip(y).zip(self.x_ref.par_chunks(CHUNK).zip(self.y_ref.par_chunks(CHUNK))).any(|((x, y), (xr, yr))| {
            let mut moved = 0.0f64;
            for k in 0..x.len() {
                let (dx, dy) = (x[k] - xr[k], y[k] - yr[k]);
                moved = moved.max(dx * dx + dy * dy);
            }
            moved > lim
        })
    }

    fn is_bonded(&self, i: usize, j: u32) -> bool {
        let s = &self.bonded[self.bonded_start[i] as usize..self.bonded_start[i + 1] as usize];
        s.binary_search(&j).is_ok()
    }

    /// Rebuilds the unbonded contacts (`contacts[first..]`), carrying the
    /// shear state of pairs that persist, and the per-disk adjacency.
    pub fn rebuild(&mut self, disks: &Disks, contacts: &mut Contacts, first: usize, params: &dyn PairParams) {
        self.rebuilds += 1;
        let n = disks.len();
        self.x_ref.clear();
        self.x_ref.extend_from_slice(&disks.x);
        self.y_ref.clear();
        self.y_ref.extend_from_slice(&disks.y);

        self.old_keys.clear();
        self.old_shear.clear();
        for k in first..contacts.len() {
            self.old_keys.push((contacts.i[k], contacts.j[k]));
            self.old_shear.push(contacts.shear[k]);
        }
        contacts.clear_from(first);

        let r_max = disks.r_max();
        let e = disks.extent();
        let mut cell = 2.0 * r_max + self.skin;
        // Keep the grid at most a few cells per disk even when a disk has
        // flown far away.
        let (w, h) = ((e[2] - e[0]).max(cell), (e[3] - e[1]).max(cell));
        while (w / cell + 1.0) * (h / cell + 1.0) > 4.0 * n as f64 + 16.0 {
            cell *= 2.0;
        }
        let nx = (w / cell) as usize + 1;
        let ny = (h / cell) as usize + 1;
        let cell_index = |x: f64, y: f64| -> (usize, usize) {
            let cx = (((x - e[0]) / cell) as usize).min(nx - 1);
            let cy = (((y - e[1]) / cell) as usize).min(ny - 1);
            (cx, cy)
        };
        self.cell_of.clear();
        self.cell_start.clear();
        self.cell_start.resize(nx * ny + 1, 0);
        for d in 0..n {
            let (cx, cy) = cell_index(disks.x[d], disks.y[d]);
            let c = (cy * nx + cx) as u32;
            self.cell_of.push(c);
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..nx * ny {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.cell_disks.clear();
        self.cell_disks.resize(n, 0);
        let mut fill: Vec<u32> = self.cell_start[..nx * ny].to_vec();
        for d in 0..n {
            let c = self.cell_of[d] as usize;
            self.cell_disks[fill[c] as usize] = d as u32;
            fill[c] += 1;
        }

        let mut old = 0usize;
        for i in 0..n {
            let (cx, cy) = cell_index(disks.x[i], disks.y[i]);
            self.candidates.clear();
            for gy in cy.saturating_sub(1)..=(cy + 1).min(ny - 1) {
                for gx in cx.saturating_sub(1)..=(cx + 1).min(nx - 1) {
                    let c = gy * nx + gx;
                    for &j in &self.cell_disks[self.cell_start[c] as usize..self.cell_start[c + 1] as usize] {
                        if (j as usize) <= i {
                            continue;
                        }
                        let ju = j as usize;
                        let (dx, dy) = (disks.x[ju] - disks.x[i], disks.y[ju] - disks.y[i]);
                        let reach = disks.r[i] + disks.r[ju] + self.skin;
                        if dx * dx + dy * dy < reach * reach && !self.is_bonded(i, j) {
                            self.candidates.push(j);
                        }
                    }
                }
            }
            self.candidates.sort_unstable();
            for &j in &self.candidates {
                let key = (i as u32, j);
                while old < self.old_keys.len() && self.old_keys[old] < key {
                    old += 1;
                }
                let shear = if old < self.old_keys.len() && self.old_keys[old] == key { self.old_shear[old] } else { 0.0 };
                let (kn, ks, mu) = params.params(i, j as usize);
                contacts.push(i as u32, j, kn, ks, mu, shear);
            }
        }
        contacts.rebuild_adjacency(n);
    }
}
