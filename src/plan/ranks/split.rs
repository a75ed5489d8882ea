//! How the model is cut into ranks: slabs across its longer axis, cut at
//! disk-count quantiles of the disks' start positions, and fixed for the
//! run. A disk belongs to the slab its centre is in at the last neighbour
//! rebuild. (The results do not depend on where the cuts are: every
//! disk's forces are summed as in one process on any cut; the cuts only
//! balance the work.)

use crate::model::{Disks, Period};

#[derive(Clone, Debug)]
pub struct Split {
    /// 0: slabs across x (cut at x = const), 1: across y.
    pub axis: usize,
    /// `ranks - 1` cut positions, ascending.
    pub cuts: Vec<f64>,
    /// The period along `axis`, if the model is periodic along it: (origin, length).
    pub period: Option<(f64, f64)>,
}

impl Split {
    pub fn new(d: &Disks, period: Option<&Period>, ranks: usize) -> Split {
        let [x0, y0, x1, y1] = d.extent();
        let span = |a: usize| match period {
            Some(p) if p.is_periodic(a) => p.length[a],
            _ => [x1 - x0, y1 - y0][a],
        };
        let axis = if span(1) > span(0) { 1 } else { 0 };
        let period = period.filter(|p| p.is_periodic(axis)).map(|p| (p.origin[axis], p.length[axis]));
        let mut split = Split { axis, cuts: Vec::new(), period };
        let mut at: Vec<f64> = (0..d.len()).map(|k| split.coordinate(d, k)).collect();
        at.sort_unstable_by(f64::total_cmp);
        let n = at.len();
        split.cuts = (1..ranks)
            .map(|r| {
                let m = (n * r / ranks).clamp(1, n.max(1)) - 1;
                match (at.get(m), at.get(m + 1)) {
                    (Some(a), Some(b)) => 0.5 * (a + b),
                    (Some(a), None) => *a,
                    _ => 0.0,
                }
            })
            .collect();
        split
    }

    pub fn ranks(&self) -> usize {
        self.cuts.len() + 1
    }

    /// Disk `k`'s place along the axis (folded into the period).
    pub fn coordinate(&self, d: &Disks, k: usize) -> f64 {
        let v = if self.axis == 0 { d.x[k] } else { d.y[k] };
        match self.period {
            Some((o, l)) => o + (v - o).rem_euclid(l),
            None => v,
        }
    }

    /// Each disk's place along the axis and the rank whose slab holds it.
    pub fn deal(&self, d: &Disks) -> (Vec<f64>, Vec<usize>) {
        let at: Vec<f64> = (0..d.len()).map(|k| self.coordinate(d, k)).collect();
        let owner = at.iter().map(|&v| self.owner(v)).collect();
        (at, owner)
    }

    /// The rank whose slab holds `v` (a non-finite place goes to the last).
    pub fn owner(&self, v: f64) -> usize {
        if !v.is_finite() {
            return self.cuts.len();
        }
        self.cuts.partition_point(|&c| c <= v)
    }

    /// Whether `v` is within `margin` of rank `r`'s slab (either image
    /// across a periodic axis).
    pub fn near(&self, r: usize, v: f64, margin: f64) -> bool {
        let lo = if r == 0 { f64::NEG_INFINITY } else { self.cuts[r - 1] };
        let hi = self.cuts.get(r).copied().unwrap_or(f64::INFINITY);
        let (lo, hi) = match self.period {
            Some((o, l)) => (if r == 0 { o } else { lo }, if r == self.cuts.len() { o + l } else { hi }),
            None => (lo, hi),
        };
        let within = |v: f64| v >= lo - margin && v < hi + margin;
        match self.period {
            Some((_, l)) => within(v) || within(v - l) || within(v + l),
            None => within(v),
        }
    }

    /// For `demwave plan`: where the cuts are.
    pub fn describe(&self) -> String {
        let axis = ["x", "y"][self.axis];
        let cuts: Vec<String> = self.cuts.iter().map(|c| format!("{axis} = {c:.4} m")).collect();
        format!(
            "{} slabs across {axis} (the longer axis{}), cut at disk-count quantiles: {}",
            self.ranks(),
            if self.period.is_some() { ", periodic" } else { "" },
            if cuts.is_empty() { "none".to_string() } else { cuts.join(", ") }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slabs_hold_equal_counts_and_ghost_margins_wrap() {
        let mut d = Disks::default();
        for k in 0..100 {
            d.push(k as f64, 0.5 * (k % 3) as f64, 0.5, 1.0, 0);
        }
        let s = Split::new(&d, None, 4);
        assert_eq!(s.axis, 0);
        let counts: Vec<usize> = (0..4).map(|r| (0..100).filter(|&k| s.owner(s.coordinate(&d, k)) == r).count()).collect();
        assert_eq!(counts, vec![25, 25, 25, 25]);
        let p = Period::new([0.0, 0.0], [100.0, 10.0]);
        let s = Split::new(&d, Some(&p), 2);
        assert!(s.near(0, 99.5, 1.0), "the last column is a ghost of the first slab across the period");
        assert!(!s.near(0, 60.0, 1.0));
    }
}
