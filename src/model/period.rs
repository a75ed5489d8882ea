//! Periodic cell of a model: pairs see each other across a periodic edge
//! by the minimum image. Positions are never wrapped (displacement records
//! stay continuous); only differences and the neighbour grid's binning are.

/// Separation of two disks, `j - i`: plain for an open model, the minimum
/// image for a periodic one. A generic parameter of the force kernels, so
/// an open model's kernels carry no periodic arithmetic at all.
pub trait Image: Sync {
    fn image(&self, dx: f64, dy: f64) -> (f64, f64);
}

/// An open (non-periodic) model.
pub struct Open;

impl Image for Open {
    #[inline(always)]
    fn image(&self, dx: f64, dy: f64) -> (f64, f64) {
        (dx, dy)
    }
}

/// The periodic cell `[origin, origin + length)` along each periodic axis;
/// a length of 0 leaves that axis open.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Period {
    pub origin: [f64; 2],
    pub length: [f64; 2],
    /// 1 / length, 0 on an open axis.
    inverse: [f64; 2],
    /// length / 2, infinite on an open axis.
    half: [f64; 2],
}

impl Period {
    pub fn new(origin: [f64; 2], length: [f64; 2]) -> Self {
        let inv = |l: f64| if l > 0.0 { 1.0 / l } else { 0.0 };
        let half = |l: f64| if l > 0.0 { 0.5 * l } else { f64::INFINITY };
        Period { origin, length, inverse: [inv(length[0]), inv(length[1])], half: [half(length[0]), half(length[1])] }
    }

    pub fn is_periodic(&self, axis: usize) -> bool {
        self.length[axis] > 0.0
    }

    /// A coordinate folded into the cell along `axis` (unchanged if open).
    #[inline]
    pub fn fold(&self, axis: usize, v: f64) -> f64 {
        let l = self.length[axis];
        if l > 0.0 {
            let o = self.origin[axis];
            o + (v - o).rem_euclid(l)
        } else {
            v
        }
    }
}

/// `v` rounded to the nearest whole number (ties to even), for |v| < 2^51:
/// adding and taking away 1.5 * 2^52 leaves no fraction bits. `f64::round`
/// is a library call on baseline x86-64 and halved the contact kernel.
#[inline(always)]
fn nearest_whole(v: f64) -> f64 {
    const MAGIC: f64 = 6_755_399_441_055_744.0;
    (v + MAGIC) - MAGIC
}

impl Image for Period {
    #[inline(always)]
    fn image(&self, dx: f64, dy: f64) -> (f64, f64) {
        // Only pairs across the seam (a few in a thousand) take the wrap: a
        // well-predicted branch keeps the rounding off every other pair's
        // dependency chain (always rounding cost the contact stage 60 %). An
        // open axis has half = infinity and never wraps.
        let ([lx, ly], [ix, iy], [hx, hy]) = (self.length, self.inverse, self.half);
        let dx = if dx.abs() > hx { dx - lx * nearest_whole(dx * ix) } else { dx };
        let dy = if dy.abs() > hy { dy - ly * nearest_whole(dy * iy) } else { dy };
        (dx, dy)
    }
}

/// Separation `j - i` under an optional period (for code off the hot path).
pub fn separation(period: Option<&Period>, dx: f64, dy: f64) -> (f64, f64) {
    match period {
        Some(p) => p.image(dx, dy),
        None => (dx, dy),
    }
}
