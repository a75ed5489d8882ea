//! Cell-grid neighbour search with a skin: the unbonded part of the contact
//! list holds every pair closer than `r_i + r_j + skin`, rebuilt only when a
//! disk has moved more than half the skin since the last build.

use crate::model::state::{StateReader, StateResult, StateWriter};
use rayon::prelude::*;

use super::cell_grid::CellGrid;
use super::chunk_len;
use crate::model::contacts::{UnbondedLaw, J_BIT};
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
    old: Vec<(u32, u32, f64)>,
    found: Vec<Found>,
}

/// Per-pair contact parameters, from the disks' materials.
pub trait PairParams: Sync {
    fn params(&self, disks: &Disks, i: usize, j: usize) -> (f64, f64, f64);
    /// How the contact list may hold them: per contact unless every pair's
    /// are known to share a form.
    fn law(&self) -> UnbondedLaw {
        UnbondedLaw::PerContact
    }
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
            old: Vec::new(),
            found: Vec::new(),
        }
    }

    /// The grid's reference positions and travel bound (checkpoints).
    pub fn save_state(&self, w: &mut StateWriter) {
        w.value(self.rebuilds);
        w.value(self.measurements);
        w.value(self.measured);
        w.value(self.travel_then);
        w.values(&self.x_ref);
        w.values(&self.y_ref);
    }
    pub fn restore_state(&mut self, r: &mut StateReader) -> StateResult<()> {
        self.rebuilds = r.value()?;
        self.measurements = r.value()?;
        self.measured = r.value()?;
        self.travel_then = r.value()?;
        self.x_ref = r.values()?;
        self.y_ref = r.values_of(self.x_ref.len(), "the grid's reference positions")?;
        Ok(())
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

    /// Rebuilds the unbonded contacts (`contacts[first..]`), carrying the
    /// shear state of pairs that persist, and the per-disk adjacency.
    ///
    /// The search and the fill run in parallel chunks of disks. The list
    /// comes out as the serial loop made it (by lower disk, then upper; the
    /// pairs across a periodic edge last, in the same order), so the step
    /// sums the same forces in the same order on any number of threads.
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
        contacts.set_law(params.law());

        // At most a few cells per disk, even when a disk has flown far away.
        self.grid.build(&disks.x, &disks.y, 2.0 * disks.r_max() + self.skin, period, 4 * n + 16);
        let size = chunk_len(n);
        // Each disk's pair count goes in the adjacency's start array, which
        // is rebuilt at the end anyway: no array of its own at the peak.
        let mut counts = std::mem::take(&mut contacts.adj_start);
        counts.resize(n + 1, 0);
        self.search(disks, period, size, &mut counts[..n]);
        let wrapped: usize = self.found.iter().map(|f| f.wrapped).sum();
        let total: usize = self.found.iter().map(|f| f.pairs.len()).sum();
        // Room for the new list: with an eighth to spare over the last one,
        // so that it is not regrown when it comes out a few pairs longer
        // (a list grown by doubling leaves its freed smaller copies
        // resident); the first time, exactly.
        contacts.reserve_unbonded(if before == 0 { total } else { total.max(before + before / 8 + 16) });
        // Each chunk's span of the straight pairs and of the wrapped tail.
        let (mut straight, mut across) = contacts.extend_unbonded(total).split_at(total - wrapped);
        let mut pieces = Vec::with_capacity(self.found.len());
        for f in &self.found {
            let (s, rest) = straight.split_at(f.pairs.len() - f.wrapped);
            let (a, rest_across) = across.split_at(f.wrapped);
            (straight, across) = (rest, rest_across);
            pieces.push((s, a));
        }
        let (found, per_disk, old) = (&self.found, &counts, &self.old);
        pieces.into_par_iter().enumerate().for_each(|(c, (mut s, mut a))| {
            let base = c * size;
            let f = &found[c];
            // The first saved pair at or after this chunk's first disk: the
            // merge below then finds what the serial scan found.
            let mut o = old.partition_point(|&(i, _, _)| (i as usize) < base);
            let (mut p, mut ks, mut ka) = (0usize, 0usize, 0usize);
            for (l, &count) in per_disk[base..(base + size).min(n)].iter().enumerate() {
                let i = base + l;
                for &jw in &f.pairs[p..p + count as usize] {
                    let j = jw & !J_BIT;
                    let key = (i as u32, j);
                    while o < old.len() && (old[o].0, old[o].1) < key {
                        o += 1;
                    }
                    let shear = if o < old.len() && (old[o].0, old[o].1) == key { old[o].2 } else { 0.0 };
                    let (kn, kt, mu) = params.params(disks, i, j as usize);
                    if jw & J_BIT != 0 {
                        a.set(ka, i as u32, j, [kn, kt, mu, shear]);
                        ka += 1;
                    } else {
                        s.set(ks, i as u32, j, [kn, kt, mu, shear]);
                        ks += 1;
                    }
                }
                p += count as usize;
            }
        });
        contacts.wrapped_from = first + total - wrapped;
        contacts.adj_start = counts;
        contacts.rebuild_adjacency(n);
    }

    /// Each chunk of `size` disks' unbonded neighbours `j > i` within reach,
    /// per disk sorted by `j` (the top bit set where the pair wraps a
    /// periodic edge), into `found`, and each disk's count into `counts`.
    fn search(&mut self, disks: &Disks, period: Option<&Period>, size: usize, counts: &mut [u32]) {
        let n = disks.len();
        self.found.resize_with(n.div_ceil(size), Found::default);
        let (grid, skin) = (&self.grid, self.skin);
        let (bonded_start, bonded) = (&self.bonded_start, &self.bonded);
        let is_bonded = |i: usize, j: u32| bonded[bonded_start[i] as usize..bonded_start[i + 1] as usize].binary_search(&j).is_ok();
        self.found.par_iter_mut().zip(counts.par_chunks_mut(size)).enumerate().for_each(|(c, (f, counts))| {
            f.pairs.clear();
            f.wrapped = 0;
            for (l, count) in counts.iter_mut().enumerate() {
                let i = c * size + l;
                let from = f.pairs.len();
                grid.around(period, disks.x[i], disks.y[i], &mut f.cells);
                for &cell in &f.cells {
                    for &j in grid.disks_in(cell) {
                        let ju = j as usize;
                        if ju <= i {
                            continue;
                        }
                        let (dx, dy) = separation(period, disks.x[ju] - disks.x[i], disks.y[ju] - disks.y[i]);
                        let wraps = dx != disks.x[ju] - disks.x[i] || dy != disks.y[ju] - disks.y[i];
                        let reach = disks.r[i] + disks.r[ju] + skin;
                        if dx * dx + dy * dy < reach * reach && !is_bonded(i, j) {
                            f.pairs.push(j | if wraps { J_BIT } else { 0 });
                            f.wrapped += wraps as usize;
                        }
                    }
                }
                f.pairs[from..].sort_unstable_by_key(|&j| j & !J_BIT);
                *count = (f.pairs.len() - from) as u32;
            }
        });
    }
}

/// One chunk's search results, kept between rebuilds (4 bytes a pair).
#[derive(Default)]
struct Found {
    pairs: Vec<u32>,
    wrapped: usize,
    cells: Vec<usize>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// Parameters that name their pair, to check they land with it.
    struct Named;
    impl PairParams for Named {
        fn params(&self, d: &Disks, i: usize, j: usize) -> (f64, f64, f64) {
            (d.r[i] + d.r[j], i as f64, j as f64)
        }
    }

    type Pairs = Vec<(u32, u32)>;

    /// Every unbonded pair within reach by brute force, in the list's
    /// order: by (i, j), the pairs across a periodic edge after the rest.
    fn brute(d: &Disks, p: &Period, skin: f64, bonded: &[(u32, u32)]) -> (Pairs, Pairs) {
        let (mut straight, mut across) = (Vec::new(), Vec::new());
        for i in 0..d.len() {
            for j in i + 1..d.len() {
                let (rx, ry) = (d.x[j] - d.x[i], d.y[j] - d.y[i]);
                let (dx, dy) = separation(Some(p), rx, ry);
                let reach = d.r[i] + d.r[j] + skin;
                if dx * dx + dy * dy < reach * reach && !bonded.contains(&(i as u32, j as u32)) {
                    let list = if (dx, dy) != (rx, ry) { &mut across } else { &mut straight };
                    list.push((i as u32, j as u32));
                }
            }
        }
        (straight, across)
    }

    fn rebuilt(threads: usize, d: &Disks, p: &Period, skin: f64, c: &mut Contacts) {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut g = NeighbourGrid::new(skin, d.len(), c);
            g.rebuild(d, Some(p), c, c.bonded, &Named);
        });
    }

    #[test]
    fn parallel_rebuild_lists_every_pair_in_serial_order_and_carries_shear() {
        let (n, side, skin) = (3000usize, 30.0, 0.05);
        let mut rng = SplitMix64::new(7);
        let mut d = Disks::default();
        for _ in 0..n {
            d.push(side * rng.uniform(), side * rng.uniform(), 0.2 + 0.1 * rng.uniform(), 1.0, 0);
        }
        let p = Period::new([0.0, 0.0], [side, side]);
        assert!(n.div_ceil(chunk_len(n)) >= 4, "the test needs several chunks");
        // Some near pairs bonded: the search must leave them out.
        let (all, _) = brute(&d, &p, skin, &[]);
        let bonded: Vec<(u32, u32)> = all.iter().step_by(7).take(60).copied().collect();
        let mut c = Contacts::default();
        for &(i, j) in &bonded {
            c.push_bonded(i, j);
        }
        rebuilt(3, &d, &p, skin, &mut c);
        let (straight, across) = brute(&d, &p, skin, &bonded);
        assert!(across.len() > 50, "pairs across the periodic edges: {}", across.len());
        let nb = c.bonded;
        let listed: Vec<(u32, u32)> = (nb..c.len()).map(|k| (c.i[k], c.j[k])).collect();
        assert_eq!(listed, [straight.clone(), across].concat());
        assert_eq!(c.wrapped_from, nb + straight.len());
        for k in nb..c.len() {
            let (i, j) = (c.i[k] as usize, c.j[k] as usize);
            assert_eq!([c.kn[k - nb], c.ks[k - nb], c.friction[k - nb]], [d.r[i] + d.r[j], i as f64, j as f64]);
        }

        // Shear carried by the pairs that persist; a new pair starts at 0.
        let before: std::collections::HashMap<(u32, u32), f64> = (nb..c.len()).map(|k| ((c.i[k], c.j[k]), 1.0 + (k % 97) as f64)).collect();
        for k in nb..c.len() {
            c.shear[k] = before[&(c.i[k], c.j[k])];
        }
        for k in 0..n {
            d.x[k] = (d.x[k] + 0.1 * (rng.uniform() - 0.5)).rem_euclid(side);
            d.y[k] = (d.y[k] + 0.1 * (rng.uniform() - 0.5)).rem_euclid(side);
        }
        let mut serial = c.clone();
        rebuilt(3, &d, &p, skin, &mut c);
        rebuilt(1, &d, &p, skin, &mut serial);
        let (mut kept, mut fresh) = (0, 0);
        for k in nb..c.len() {
            let want = before.get(&(c.i[k], c.j[k])).copied().unwrap_or(0.0);
            assert_eq!(c.shear[k], want, "pair ({}, {})", c.i[k], c.j[k]);
            if want != 0.0 {
                kept += 1
            } else {
                fresh += 1
            }
        }
        assert!(kept > 1000 && fresh > 10, "kept {kept}, new {fresh}");
        assert_eq!((&c.i, &c.j, &c.shear, c.wrapped_from), (&serial.i, &serial.j, &serial.shear, serial.wrapped_from));
    }
}
