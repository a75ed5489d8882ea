//! Pattern A: equal disks on a square lattice, neighbours exactly touching.

/// Centres filling `region` (x0, y0, x1, y1) with disks of radius `r`,
/// numbered line by line along the region's shorter side: touching disks
/// are then at most one such line apart in number (100 in the paper's
/// 1000 m x 50 m bar, 2000 row by row), which the blocked step
/// (`physics::blocked`) needs to cut the model into blocks that fit a
/// core's cache.
pub fn square_lattice(region: [f64; 4], r: f64, d: f64) -> Vec<[f64; 2]> {
    // The first centre sits one radius in; the rest every `d`.
    let (nx, ny) = (count(region[2] - region[0], r, d), count(region[3] - region[1], r, d));
    let at = |i: usize, j: usize| [region[0] + r + d * i as f64, region[1] + r + d * j as f64];
    if nx > ny {
        (0..nx).flat_map(|i| (0..ny).map(move |j| at(i, j))).collect()
    } else {
        (0..ny).flat_map(|j| (0..nx).map(move |i| at(i, j))).collect()
    }
}

/// Disks of radius `r` at spacing `d` that fit along `length`, the first
/// one radius in.
pub fn count(length: f64, r: f64, d: f64) -> usize {
    ((length - 2.0 * r) / d + 1.0 + 1e-9).floor().max(0.0) as usize
}

#[cfg(test)]
mod tests {
    use super::square_lattice;

    #[test]
    fn a_lattice_is_numbered_along_its_shorter_side() {
        // 4 x 2 disks of radius 0.5: column by column.
        let wide = square_lattice([0.0, 0.0, 4.0, 2.0], 0.5, 1.0);
        assert_eq!(wide, vec![[0.5, 0.5], [0.5, 1.5], [1.5, 0.5], [1.5, 1.5], [2.5, 0.5], [2.5, 1.5], [3.5, 0.5], [3.5, 1.5]]);
        // 2 x 3 and square: row by row.
        let tall = square_lattice([0.0, 0.0, 2.0, 3.0], 0.5, 1.0);
        assert_eq!(tall, vec![[0.5, 0.5], [1.5, 0.5], [0.5, 1.5], [1.5, 1.5], [0.5, 2.5], [1.5, 2.5]]);
        assert_eq!(square_lattice([0.0, 0.0, 2.0, 2.0], 0.5, 1.0)[1], [1.5, 0.5]);
    }
}
