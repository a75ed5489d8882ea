//! All pairs of disks whose gap is below a per-pair tolerance, by cell grid.

/// Pairs `(i, j)`, `i < j`, sorted, with `dist - r_i - r_j < gap(i, j)`.
/// `max_gap` bounds every `gap(i, j)`.
pub fn pairs_within(x: &[f64], y: &[f64], r: &[f64], max_gap: f64, gap: impl Fn(usize, usize) -> f64) -> Vec<(u32, u32)> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    let r_max = r.iter().cloned().fold(0.0, f64::max);
    let cell = 2.0 * r_max + max_gap;
    let x0 = x.iter().cloned().fold(f64::INFINITY, f64::min);
    let y0 = y.iter().cloned().fold(f64::INFINITY, f64::min);
    let x1 = x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let y1 = y.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let nx = ((x1 - x0) / cell) as usize + 1;
    let ny = ((y1 - y0) / cell) as usize + 1;
    let key = |k: usize| (((x[k] - x0) / cell) as usize).min(nx - 1) + nx * (((y[k] - y0) / cell) as usize).min(ny - 1);
    let mut start = vec![0usize; nx * ny + 1];
    for k in 0..n {
        start[key(k) + 1] += 1;
    }
    for c in 0..nx * ny {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut order = vec![0usize; n];
    for k in 0..n {
        let c = key(k);
        order[fill[c]] = k;
        fill[c] += 1;
    }
    let mut out = Vec::new();
    let mut row = Vec::new();
    for i in 0..n {
        let (cx, cy) = ((((x[i] - x0) / cell) as usize).min(nx - 1), (((y[i] - y0) / cell) as usize).min(ny - 1));
        row.clear();
        for gy in cy.saturating_sub(1)..=(cy + 1).min(ny - 1) {
            for gx in cx.saturating_sub(1)..=(cx + 1).min(nx - 1) {
                let c = gy * nx + gx;
                for &j in &order[start[c]..start[c + 1]] {
                    if j > i {
                        let d = ((x[j] - x[i]).powi(2) + (y[j] - y[i]).powi(2)).sqrt();
                        if d - r[i] - r[j] < gap(i, j) {
                            row.push(j as u32);
                        }
                    }
                }
            }
        }
        row.sort_unstable();
        out.extend(row.iter().map(|&j| (i as u32, j)));
    }
    out
}
