//! pbrick: a dense, stress-free random pack in a periodic rectangular cell
//! (docs/method.md §5), so that tiled copies join without gaps or overlaps.
//!
//! Radii are drawn from [r_min, lambda r_min]; disks start at random places
//! with shrunken radii, then the radius scale grows step by step, each step
//! followed by a periodic overlap relaxation, until the pack jams. The cell
//! is then scaled so the radii are exactly the drawn ones, and opened just
//! enough that no pair overlaps: the brick carries no locked-in stress.

use crate::rng::SplitMix64;

#[derive(Clone, Debug)]
pub struct Brick {
    pub width: f64,
    pub height: f64,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub r: Vec<f64>,
}

impl Brick {
    pub fn porosity(&self) -> f64 {
        1.0 - self.r.iter().map(|r| std::f64::consts::PI * r * r).sum::<f64>() / (self.width * self.height)
    }

    /// Mean number of neighbours closer than `gap`, counted across the
    /// periodic edges.
    pub fn coordination(&self, gap: f64) -> f64 {
        let n = self.r.len();
        let mut pairs = 0usize;
        for i in 0..n {
            for j in i + 1..n {
                let (dx, dy) = self.min_image(self.x[j] - self.x[i], self.y[j] - self.y[i]);
                if (dx * dx + dy * dy).sqrt() - self.r[i] - self.r[j] < gap {
                    pairs += 1;
                }
            }
        }
        2.0 * pairs as f64 / n as f64
    }

    fn min_image(&self, dx: f64, dy: f64) -> (f64, f64) {
        (wrap(dx, self.width), wrap(dy, self.height))
    }
}

/// `d` less the whole periods `len` nearest to it. Most pairs are well
/// inside half a period, where that is `d` itself: tested first, without
/// the division and the library `round` (which were most of a brick's
/// build time); the result is the same bits.
#[inline]
fn wrap(d: f64, len: f64) -> f64 {
    if d.abs() < 0.49 * len {
        d
    } else {
        d - len * (d / len).round()
    }
}

/// Random-close packing fraction of such 2D polydisperse packs, used only to
/// choose the disk count.
const TARGET_PACKING: f64 = 0.83;

pub fn periodic_brick(width: f64, height: f64, r_min: f64, lambda: f64, seed: u64) -> Brick {
    let mut rng = SplitMix64::new(seed);
    let mean_r2 = r_min * r_min * (1.0 + lambda + lambda * lambda) / 3.0;
    let n = ((TARGET_PACKING * width * height / (std::f64::consts::PI * mean_r2)).round() as usize).max(4);
    let r: Vec<f64> = (0..n).map(|_| r_min * (1.0 + (lambda - 1.0) * rng.uniform())).collect();
    let mut x: Vec<f64> = Vec::with_capacity(n);
    let mut y: Vec<f64> = Vec::with_capacity(n);
    for _ in 0..n {
        x.push(width * rng.uniform());
        y.push(height * rng.uniform());
    }
    let mut relax = Relaxer { width, height, pairs: Vec::new(), xr: Vec::new(), yr: Vec::new() };
    let mut scale = 0.6;
    relax.run(&mut x, &mut y, &r, scale, 4000, 1e-3);
    let mut growth = 0.02;
    let tol = 1e-4;
    while growth > 2e-5 {
        let (xs, ys) = (x.clone(), y.clone());
        let next = scale * (1.0 + growth);
        if relax.run(&mut x, &mut y, &r, next, 3000, tol) {
            scale = next;
        } else {
            x = xs;
            y = ys;
            growth *= 0.5;
        }
    }
    // Exact radii: shrink the cell instead of the disks.
    let k = 1.0 / scale;
    let (mut w, mut h) = (width * k, height * k);
    x.iter_mut().for_each(|v| *v *= k);
    y.iter_mut().for_each(|v| *v *= k);
    relax.width = w;
    relax.height = h;
    // Open the cell just enough that no pair overlaps (stress free).
    let worst = relax.max_overlap_ratio(&x, &y, &r);
    if worst > 0.0 {
        let open = 1.0 + worst * 1.0001;
        x.iter_mut().for_each(|v| *v *= open);
        y.iter_mut().for_each(|v| *v *= open);
        w *= open;
        h *= open;
    }
    for i in 0..n {
        x[i] = x[i].rem_euclid(w);
        y[i] = y[i].rem_euclid(h);
    }
    Brick { width: w, height: h, x, y, r }
}

/// Periodic overlap relaxation (Gauss-Seidel projection) with a pair list
/// refreshed when disks have moved.
struct Relaxer {
    width: f64,
    height: f64,
    pairs: Vec<(usize, usize)>,
    xr: Vec<f64>,
    yr: Vec<f64>,
}

impl Relaxer {
    fn min_image(&self, dx: f64, dy: f64) -> (f64, f64) {
        (wrap(dx, self.width), wrap(dy, self.height))
    }

    /// The pairs within `scale (r_i + r_j) + margin` of each other, in
    /// the order of the all-pairs loop (i, then j > i, ascending), which
    /// the Gauss-Seidel sweeps depend on to the bit. Found through a
    /// periodic cell grid (the all-pairs loop made a brick of 3 000 disks
    /// take 45 s); a brick too small for three cells a side takes all pairs.
    fn refresh(&mut self, x: &[f64], y: &[f64], r: &[f64], scale: f64, margin: f64) {
        self.pairs.clear();
        let n = x.len();
        let r_max = r.iter().cloned().fold(0.0, f64::max);
        let cell = 2.0 * scale * r_max + margin;
        let (nx, ny) = ((self.width / cell).floor() as usize, (self.height / cell).floor() as usize);
        let mut pairs = std::mem::take(&mut self.pairs);
        let (width, height) = (self.width, self.height);
        let near = |i: usize, j: usize, pairs: &mut Vec<(usize, usize)>| {
            let (dx, dy) = (wrap(x[j] - x[i], width), wrap(y[j] - y[i], height));
            let reach = scale * (r[i] + r[j]) + margin;
            if dx * dx + dy * dy < reach * reach {
                pairs.push((i, j));
            }
        };
        if nx < 3 || ny < 3 {
            for i in 0..n {
                for j in i + 1..n {
                    near(i, j, &mut pairs);
                }
            }
        } else {
            let cell_of = |v: f64, len: f64, cells: usize| ((v.rem_euclid(len) / len * cells as f64) as usize).min(cells - 1);
            let (cx, cy): (Vec<usize>, Vec<usize>) =
                (0..n).map(|k| (cell_of(x[k], self.width, nx), cell_of(y[k], self.height, ny))).unzip();
            // Disks by cell (a counting sort: ascending within each cell).
            let mut start = vec![0usize; nx * ny + 1];
            for k in 0..n {
                start[cy[k] * nx + cx[k] + 1] += 1;
            }
            for c in 0..nx * ny {
                start[c + 1] += start[c];
            }
            let mut fill = start.clone();
            let mut by_cell = vec![0usize; n];
            for k in 0..n {
                let c = cy[k] * nx + cx[k];
                by_cell[fill[c]] = k;
                fill[c] += 1;
            }
            let mut candidates = Vec::new();
            for i in 0..n {
                candidates.clear();
                for oy in [ny - 1, 0, 1] {
                    for ox in [nx - 1, 0, 1] {
                        let c = ((cy[i] + oy) % ny) * nx + (cx[i] + ox) % nx;
                        candidates.extend(by_cell[start[c]..start[c + 1]].iter().copied().filter(|&j| j > i));
                    }
                }
                candidates.sort_unstable();
                for &j in &candidates {
                    near(i, j, &mut pairs);
                }
            }
        }
        self.pairs = pairs;
        self.xr = x.to_vec();
        self.yr = y.to_vec();
    }

    fn moved(&self, x: &[f64], y: &[f64], limit: f64) -> bool {
        x.iter().zip(y).zip(self.xr.iter().zip(&self.yr)).any(|((a, b), (c, d))| (a - c).powi(2) + (b - d).powi(2) > limit * limit)
    }

    /// Pushes overlapping pairs apart until the worst overlap is below
    /// `tol * r_min`; false if that needs more than `sweeps` sweeps (jammed).
    fn run(&mut self, x: &mut [f64], y: &mut [f64], r: &[f64], scale: f64, sweeps: usize, tol: f64) -> bool {
        let r_min = r.iter().cloned().fold(f64::INFINITY, f64::min) * scale;
        let margin = 0.5 * r_min;
        self.refresh(x, y, r, scale, margin);
        for _ in 0..sweeps {
            if self.moved(x, y, 0.5 * margin) {
                self.refresh(x, y, r, scale, margin);
            }
            let mut worst: f64 = 0.0;
            for &(i, j) in &self.pairs {
                let (dx, dy) = self.min_image(x[j] - x[i], y[j] - y[i]);
                let d = (dx * dx + dy * dy).sqrt().max(1e-12);
                let overlap = scale * (r[i] + r[j]) - d;
                if overlap > 0.0 {
                    worst = worst.max(overlap);
                    // Slight over-relaxation speeds up the approach to jamming.
                    let push = 0.5 * 1.05 * overlap / d;
                    x[i] -= dx * push;
                    y[i] -= dy * push;
                    x[j] += dx * push;
                    y[j] += dy * push;
                }
            }
            if worst < tol * r_min {
                return true;
            }
        }
        false
    }

    fn max_overlap_ratio(&mut self, x: &[f64], y: &[f64], r: &[f64]) -> f64 {
        self.refresh(x, y, r, 1.0, 0.0);
        let mut worst: f64 = 0.0;
        for &(i, j) in &self.pairs {
            let (dx, dy) = self.min_image(x[j] - x[i], y[j] - y[i]);
            let d = (dx * dx + dy * dy).sqrt();
            worst = worst.max((r[i] + r[j]) / d - 1.0);
        }
        worst
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn brick_is_dense_stress_free_and_seeded() {
        let b = periodic_brick(5.0, 5.0, 0.2, 1.5, 7);
        let p = b.porosity();
        assert!(p > 0.12 && p < 0.22, "porosity {p}");
        let mut worst: f64 = 0.0;
        for i in 0..b.r.len() {
            for j in i + 1..b.r.len() {
                let (dx, dy) = b.min_image(b.x[j] - b.x[i], b.y[j] - b.y[i]);
                worst = worst.max(b.r[i] + b.r[j] - (dx * dx + dy * dy).sqrt());
            }
        }
        assert!(worst <= 1e-12, "overlap {worst}");
        assert!(b.coordination(0.01) > 3.0, "coordination {}", b.coordination(0.01));
        // Through the cell grid, the pairs of the all-pairs loop, in its order.
        let mut relax = Relaxer { width: 5.0, height: 5.0, pairs: Vec::new(), xr: Vec::new(), yr: Vec::new() };
        let (mut x, mut y) = (b.x.clone(), b.y.clone());
        x.iter_mut().for_each(|v| *v = *v * 5.0 / b.width + 7.0);
        y.iter_mut().for_each(|v| *v = *v * 5.0 / b.height - 3.0);
        relax.refresh(&x, &y, &b.r, 1.0, 0.1);
        let mut all = Vec::new();
        for i in 0..x.len() {
            for j in i + 1..x.len() {
                let (dx, dy) = relax.min_image(x[j] - x[i], y[j] - y[i]);
                let reach = 1.0 * (b.r[i] + b.r[j]) + 0.1;
                if dx * dx + dy * dy < reach * reach {
                    all.push((i, j));
                }
            }
        }
        assert!(all.len() > b.r.len());
        assert_eq!(relax.pairs, all);
        let again = periodic_brick(5.0, 5.0, 0.2, 1.5, 7);
        assert_eq!(b.x, again.x);
        assert_ne!(b.x, periodic_brick(5.0, 5.0, 0.2, 1.5, 8).x);
    }
}
