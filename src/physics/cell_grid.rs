//! A uniform grid of square-ish cells over disk centres, open or periodic
//! along each axis: the one binning used by bond detection and by the
//! contact neighbour search.

use crate::model::Period;

#[derive(Default)]
pub struct CellGrid {
    origin: [f64; 2],
    cell: [f64; 2],
    n: [usize; 2],
    wrap: [bool; 2],
    start: Vec<u32>,
    disks: Vec<u32>,
}

impl CellGrid {
    /// Bins the centres into cells at least `min_cell` wide, coarsened so
    /// the grid holds at most about `max_cells` cells (a disk flown far
    /// away must not blow the grid up). A periodic axis is cut into a whole
    /// number of cells over its period.
    pub fn build(&mut self, x: &[f64], y: &[f64], min_cell: f64, period: Option<&Period>, max_cells: usize) {
        let n_disks = x.len();
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for k in 0..n_disks {
            for (a, v) in [x[k], y[k]].into_iter().enumerate() {
                lo[a] = lo[a].min(v);
                hi[a] = hi[a].max(v);
            }
        }
        let mut cell = min_cell;
        let span = |a: usize, cell: f64| match period {
            Some(p) if p.is_periodic(a) => p.length[a],
            _ => (hi[a] - lo[a]).max(cell),
        };
        while (span(0, cell) / cell + 1.0) * (span(1, cell) / cell + 1.0) > max_cells as f64 {
            cell *= 2.0;
        }
        #[allow(clippy::needless_range_loop)] // one axis at a time, four arrays
        for a in 0..2 {
            match period {
                Some(p) if p.is_periodic(a) => {
                    let n = ((p.length[a] / cell) as usize).max(1);
                    self.n[a] = n;
                    self.cell[a] = p.length[a] / n as f64;
                    self.origin[a] = p.origin[a];
                    self.wrap[a] = true;
                }
                _ => {
                    self.n[a] = (span(a, cell) / cell) as usize + 1;
                    self.cell[a] = cell;
                    self.origin[a] = lo[a];
                    self.wrap[a] = false;
                }
            }
        }
        let cells = self.n[0] * self.n[1];
        // A disk's cell is worked out again wherever it is needed rather
        // than stored: 4 bytes a disk less at the neighbour rebuild's peak.
        self.start.clear();
        self.start.resize(cells + 1, 0);
        for k in 0..n_disks {
            let c = self.cell_index(period, x[k], y[k]);
            self.start[c + 1] += 1;
        }
        for c in 0..cells {
            self.start[c + 1] += self.start[c];
        }
        self.disks.clear();
        self.disks.resize(n_disks, 0);
        // Each cell's start as its cursor, shifted back by one after.
        for k in 0..n_disks {
            let c = self.cell_index(period, x[k], y[k]);
            self.disks[self.start[c] as usize] = k as u32;
            self.start[c] += 1;
        }
        self.start.copy_within(0..cells, 1);
        self.start[0] = 0;
    }

    fn axis_cell(&self, a: usize, period: Option<&Period>, v: f64) -> usize {
        let v = match period {
            Some(p) => p.fold(a, v),
            None => v,
        };
        (((v - self.origin[a]) / self.cell[a]).max(0.0) as usize).min(self.n[a] - 1)
    }

    fn cell_index(&self, period: Option<&Period>, x: f64, y: f64) -> usize {
        self.axis_cell(1, period, y) * self.n[0] + self.axis_cell(0, period, x)
    }

    /// The distinct cells around the cell of centre (x, y) (its own
    /// included), in a fixed order; `out` gets them.
    pub fn around(&self, period: Option<&Period>, x: f64, y: f64, out: &mut Vec<usize>) {
        out.clear();
        let c = self.cell_index(period, x, y);
        let (cx, cy) = (c % self.n[0], c / self.n[0]);
        // Up to three distinct cells per axis (a periodic axis of one or two
        // cells would otherwise visit a cell twice).
        let range = |a: usize, c: usize| -> ([usize; 3], usize) {
            let n = self.n[a] as i64;
            let (mut v, mut len) = ([0usize; 3], 0);
            for d in [-1i64, 0, 1] {
                let m = c as i64 + d;
                let m = if self.wrap[a] { m.rem_euclid(n) } else { m };
                if (0..n).contains(&m) && !v[..len].contains(&(m as usize)) {
                    v[len] = m as usize;
                    len += 1;
                }
            }
            (v, len)
        };
        let ((ys, ny), (xs, nx)) = (range(1, cy), range(0, cx));
        for &gy in &ys[..ny] {
            for &gx in &xs[..nx] {
                out.push(gy * self.n[0] + gx);
            }
        }
    }

    pub fn disks_in(&self, cell: usize) -> &[u32] {
        &self.disks[self.start[cell] as usize..self.start[cell + 1] as usize]
    }
}
