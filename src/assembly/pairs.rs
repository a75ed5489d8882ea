//! All pairs of disks whose gap is below a per-pair tolerance, by cell grid.

use crate::model::period::{separation, Period};
use crate::physics::cell_grid::CellGrid;

/// Pairs `(i, j)`, `i < j`, sorted, with `dist - r_i - r_j < gap(i, j)`
/// (across a periodic edge by the minimum image). `max_gap` bounds every
/// `gap(i, j)`.
pub fn pairs_within(
    x: &[f64],
    y: &[f64],
    r: &[f64],
    max_gap: f64,
    period: Option<&Period>,
    gap: impl Fn(usize, usize) -> f64,
) -> Vec<(u32, u32)> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    let r_max = r.iter().cloned().fold(0.0, f64::max);
    let mut grid = CellGrid::default();
    grid.build(x, y, 2.0 * r_max + max_gap, period, usize::MAX);
    let (mut row, mut cells) = (Vec::new(), Vec::new());
    let mut row_of = |i: usize, row: &mut Vec<u32>| {
        row.clear();
        grid.around(period, x[i], y[i], &mut cells);
        for &c in &cells {
            for &j in grid.disks_in(c) {
                let j = j as usize;
                if j > i {
                    let (dx, dy) = separation(period, x[j] - x[i], y[j] - y[i]);
                    if (dx * dx + dy * dy).sqrt() - r[i] - r[j] < gap(i, j) {
                        row.push(j as u32);
                    }
                }
            }
        }
    };
    // Counted first, so the list is allocated once at its size (it is on
    // the memory peak of building).
    let mut count = 0;
    for i in 0..n {
        row_of(i, &mut row);
        count += row.len();
    }
    let mut out = Vec::with_capacity(count);
    for i in 0..n {
        row_of(i, &mut row);
        row.sort_unstable();
        out.extend(row.iter().map(|&j| (i as u32, j)));
    }
    out
}
