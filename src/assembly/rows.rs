//! Pattern C boundary rows: one line of equal disks along chosen sides.
//! Bottom and top rows span the whole width; left and right rows fill
//! between them.

use crate::scene::{Pack, Side};

/// One row: centres at `from + (k + 1/2) step dir`, `k < n`.
pub struct Row {
    pub side: Side,
    from: [f64; 2],
    dir: [f64; 2],
    step: f64,
    pub n: usize,
    pub radius: f64,
}

impl Row {
    /// A row along the side edge from `from` to `to` (points on the edge),
    /// its disks touching the edge and each other.
    fn new(side: Side, from: [f64; 2], to: [f64; 2], radius: f64) -> Row {
        let len = ((to[0] - from[0]).powi(2) + (to[1] - from[1]).powi(2)).sqrt();
        // Touching disks that fill the side exactly: the count nearest to
        // len / 2r, the radius adjusted to it (a row with gaps would not
        // carry a wave along the boundary, nor hold the interior). A side
        // too short for one disk gets none.
        let n = (len / (2.0 * radius)).round() as usize;
        let step = if n > 0 { len / n as f64 } else { 0.0 };
        let radius = 0.5 * step;
        let dir = if len > 0.0 { [(to[0] - from[0]) / len, (to[1] - from[1]) / len] } else { [0.0, 0.0] };
        let inward = side.normal().map(|c| -c);
        let from = [from[0] + radius * inward[0], from[1] + radius * inward[1]];
        Row { side, from, dir, step, n, radius }
    }

    pub fn centre(&self, k: usize) -> [f64; 2] {
        let a = (0.5 + k as f64) * self.step;
        [self.from[0] + a * self.dir[0], self.from[1] + a * self.dir[1]]
    }

    /// Whether a disk at (x, y) of radius r overlaps a disk of this row.
    pub fn overlaps(&self, x: f64, y: f64, r: f64) -> bool {
        if self.n == 0 {
            return false;
        }
        let s = (x - self.from[0]) * self.dir[0] + (y - self.from[1]) * self.dir[1];
        let k0 = (s / self.step - 0.5).round() as i64;
        // A disk spans at most (r + radius) / step row places either way.
        let reach = ((r + self.radius) / self.step).ceil() as i64 + 1;
        let reach2 = (r + self.radius).powi(2);
        (k0 - reach..=k0 + reach).filter(|&k| k >= 0 && (k as usize) < self.n).any(|k| {
            let c = self.centre(k as usize);
            (x - c[0]).powi(2) + (y - c[1]).powi(2) < reach2
        })
    }

    /// Whether (x, y) lies on the model's side of the row's centre line.
    pub fn inward(&self, x: f64, y: f64, region: [f64; 4]) -> bool {
        let [x0, y0, x1, y1] = region;
        match self.side {
            Side::Left => x >= x0 + self.radius,
            Side::Right => x <= x1 - self.radius,
            Side::Bottom => y >= y0 + self.radius,
            Side::Top => y <= y1 - self.radius,
        }
    }

    /// A bottom or top row in whole steps from the tiling's origin `ox`, a
    /// whole number of steps to a brick `brick` wide: the disks whose
    /// places lie within `x0..x1` (a non-periodic side may end in a gap
    /// under a step, where the box is not whole steps from the origin).
    fn tiled(side: Side, [x0, x1]: [f64; 2], y: f64, radius: f64, ox: f64, brick: f64) -> Row {
        let per_brick = (brick / (2.0 * radius)).round().max(1.0);
        let step = brick / per_brick;
        let slack = 1e-9 * step;
        let first = ((x0 - ox - slack) / step).ceil();
        let end = ((x1 - ox + slack) / step).floor();
        let n = (end - first).max(0.0) as usize;
        let radius = 0.5 * step;
        let inward = -side.normal()[1];
        Row { side, from: [ox + first * step, y + radius * inward], dir: [1.0, 0.0], step, n, radius }
    }
}

/// The rows of a Pattern C pack filling `region` (its box, or its whole
/// bricks along a periodic axis); `[ox, brick]`: where its tiling starts
/// along x, and the brick's width.
pub fn rows(pack: &Pack, region: [f64; 4], [ox, brick]: [f64; 2]) -> Vec<Row> {
    let [x0, y0, x1, y1] = region;
    let rr = pack.row_radius;
    let has = |s: Side| pack.rows.contains(&s);
    let along = |side: Side, y: f64| {
        if pack.tiled_rows {
            Row::tiled(side, [x0, x1], y, rr, ox, brick)
        } else {
            Row::new(side, [x0, y], [x1, y], rr)
        }
    };
    let mut out = Vec::new();
    let (mut yb, mut yt) = (y0, y1);
    if has(Side::Bottom) {
        let row = along(Side::Bottom, y0);
        yb = y0 + 2.0 * row.radius;
        out.push(row);
    }
    if has(Side::Top) {
        let row = along(Side::Top, y1);
        yt = y1 - 2.0 * row.radius;
        out.push(row);
    }
    if has(Side::Left) {
        out.push(Row::new(Side::Left, [x0, yb], [x0, yt], rr));
    }
    if has(Side::Right) {
        out.push(Row::new(Side::Right, [x1, yb], [x1, yt], rr));
    }
    out
}
