//! Pattern A: equal disks on a square lattice, neighbours exactly touching.

/// Centres filling `region` (x0, y0, x1, y1) with disks of radius `r`.
pub fn square_lattice(region: [f64; 4], r: f64, d: f64) -> Vec<[f64; 2]> {
    // The first centre sits one radius in; the rest every `d`.
    let (nx, ny) = (count(region[2] - region[0], r, d), count(region[3] - region[1], r, d));
    let mut out = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            out.push([region[0] + r + d * i as f64, region[1] + r + d * j as f64]);
        }
    }
    out
}

/// Disks of radius `r` at spacing `d` that fit along `length`, the first
/// one radius in.
pub fn count(length: f64, r: f64, d: f64) -> usize {
    ((length - 2.0 * r) / d + 1.0 + 1e-9).floor().max(0.0) as usize
}
