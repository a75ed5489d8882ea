//! Pattern A: equal disks on a square lattice, neighbours exactly touching.

/// Centres filling `region` (x0, y0, x1, y1) with disks of radius `r`.
pub fn square_lattice(region: [f64; 4], r: f64, d: f64) -> Vec<[f64; 2]> {
    // The first centre sits one radius in; the rest every `d`.
    let nx = ((region[2] - region[0] - 2.0 * r) / d + 1.0 + 1e-9).floor() as usize;
    let ny = ((region[3] - region[1] - 2.0 * r) / d + 1.0 + 1e-9).floor() as usize;
    let mut out = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            out.push([region[0] + r + d * i as f64, region[1] + r + d * j as f64]);
        }
    }
    out
}
