//! Group selectors to disk index lists.
//!
//! A side (`left`, ...) is the layer of disks a viewer outside the model
//! would see on that side: disks are taken in order of how far their edge
//! lies from the model's outer edge, and a disk joins the side when at least
//! half of its diameter (projected on the side) is not yet covered by disks
//! already in it. On a lattice this is exactly the outer row; on a ragged
//! random edge it is one irregular layer whose diameters add up to about the
//! side's length.

use crate::model::Disks;
use crate::scene::{Selector, Side};

pub fn select(disks: &Disks, selector: &Selector) -> Vec<u32> {
    match selector {
        Selector::All => (0..disks.len() as u32).collect(),
        Selector::Box(b) => (0..disks.len())
            .filter(|&k| disks.x[k] >= b[0] && disks.x[k] <= b[2] && disks.y[k] >= b[1] && disks.y[k] <= b[3])
            .map(|k| k as u32)
            .collect(),
        Selector::Nearest(p) => nearest(disks, *p).into_iter().map(|k| k as u32).collect(),
        Selector::Side(s) => side(disks, *s),
    }
}

/// Index of the disk whose centre is nearest `p` (lowest index on ties).
pub fn nearest(disks: &Disks, p: [f64; 2]) -> Option<usize> {
    let mut best = None;
    let mut best_d = f64::INFINITY;
    for k in 0..disks.len() {
        let d = (disks.x[k] - p[0]).powi(2) + (disks.y[k] - p[1]).powi(2);
        if d < best_d {
            best_d = d;
            best = Some(k);
        }
    }
    best
}

pub fn side(disks: &Disks, s: Side) -> Vec<u32> {
    let n = disks.len();
    if n == 0 {
        return Vec::new();
    }
    // depth: distance of the disk's outer edge from the model's edge;
    // along: the disk's position along the side.
    let (depth, along): (Vec<f64>, Vec<f64>) = (0..n)
        .map(|k| {
            let (x, y, r) = (disks.x[k], disks.y[k], disks.r[k]);
            match s {
                Side::Left => (x - r, y),
                Side::Right => (-(x + r), y),
                Side::Bottom => (y - r, x),
                Side::Top => (-(y + r), x),
            }
        })
        .unzip();
    let edge = depth.iter().cloned().fold(f64::INFINITY, f64::min);
    let band = 4.0 * disks.r_max();
    let mut cand: Vec<usize> = (0..n).filter(|&k| depth[k] - edge < band).collect();
    cand.sort_by(|&a, &b| depth[a].total_cmp(&depth[b]).then(a.cmp(&b)));
    // Covered intervals along the side, kept sorted and merged.
    let mut covered: Vec<(f64, f64)> = Vec::new();
    let mut out = Vec::new();
    for k in cand {
        let (a, b) = (along[k] - disks.r[k], along[k] + disks.r[k]);
        let mut hidden = 0.0;
        for &(c, d) in &covered {
            hidden += (b.min(d) - a.max(c)).max(0.0);
        }
        if b - a - hidden >= 0.5 * (b - a) * (1.0 + 1e-9) - 1e-12 * (b - a) {
            out.push(k as u32);
            covered.push((a, b));
            covered.sort_by(|p, q| p.0.total_cmp(&q.0));
            let mut merged: Vec<(f64, f64)> = Vec::with_capacity(covered.len());
            for &(c, d) in &covered {
                match merged.last_mut() {
                    Some(last) if c <= last.1 => last.1 = last.1.max(d),
                    _ => merged.push((c, d)),
                }
            }
            covered = merged;
        }
    }
    out.sort_unstable();
    out
}
