//! Linear contact with Coulomb friction, and the parallel bond (docs/method.md §2,
//! PFC deformability convention, unit thickness).

use crate::model::period::Image;
use crate::scene::{BondSpec, Material};

/// Out-of-plane thickness of every disk (2D, per metre).
pub const THICKNESS: f64 = 1.0;

/// Normal and shear stiffness and friction of a linear contact between two
/// disks: `kn = E_c A / L`, `A = 2 min(rA, rB) t`, `L = rA + rB`.
pub fn linear_params(ra: f64, rb: f64, ma: &Material, mb: &Material) -> (f64, f64, f64) {
    let e = harmonic(ma.e_c, mb.e_c);
    let kappa = 0.5 * (ma.kappa + mb.kappa);
    let kn = e * 2.0 * ra.min(rb) * THICKNESS / (ra + rb);
    (kn, kn / kappa, ma.friction.min(mb.friction))
}

/// Stiffnesses of a parallel bond: (kbn Ab, kbs Ab, kbn Ib, Ab, Ib, rb).
pub fn bond_params(ra: f64, rb: f64, b: &BondSpec) -> [f64; 6] {
    let radius = b.radius_mult * ra.min(rb);
    let area = 2.0 * radius * THICKNESS;
    let inertia = 2.0 / 3.0 * radius.powi(3) * THICKNESS;
    let kbn = b.e_b / (ra + rb);
    let kbs = kbn / b.kappa;
    [kbn * area, kbs * area, kbn * inertia, area, inertia, radius]
}

fn harmonic(a: f64, b: f64) -> f64 {
    if a == b {
        a
    } else {
        2.0 * a * b / (a + b)
    }
}

/// Read-only disk state the force kernel needs.
pub struct DiskView<'a> {
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub vx: &'a [f64],
    pub vy: &'a [f64],
    pub spin: &'a [f64],
    pub r: &'a [f64],
    /// Every disk's radius, when they are all the same: read from a
    /// register instead of `r` (one stream fewer on a model larger than
    /// the cache; the same values).
    pub one_r: Option<f64>,
}

impl DiskView<'_> {
    #[inline(always)]
    pub fn radius(&self, i: usize) -> f64 {
        match self.one_r {
            Some(r) => r,
            None => self.r[i],
        }
    }
}

/// Geometry and relative motion of one pair: unit normal (i to j), overlap,
/// normal and tangential relative velocity at the contact point.
#[inline(always)]
pub fn kinematics(d: &DiskView, img: &impl Image, i: usize, j: usize) -> ([f64; 2], f64, f64, f64) {
    let (n, overlap) = geometry(d, img, i, j);
    let (vn, vt) = relative_velocity(d, i, j, n);
    (n, overlap, vn, vt)
}

/// Unit normal from i to j and the overlap `r_i + r_j - d`.
#[inline(always)]
pub fn geometry(d: &DiskView, img: &impl Image, i: usize, j: usize) -> ([f64; 2], f64) {
    let (dx, dy) = img.image(d.x[j] - d.x[i], d.y[j] - d.y[i]);
    let dist = (dx * dx + dy * dy).sqrt();
    let inv = if dist > 0.0 { 1.0 / dist } else { 0.0 };
    ([dx * inv, dy * inv], d.radius(i) + d.radius(j) - dist)
}

/// Normal and tangential relative velocity at the contact point.
#[inline(always)]
pub fn relative_velocity(d: &DiskView, i: usize, j: usize, n: [f64; 2]) -> (f64, f64) {
    let dvx = d.vx[j] - d.vx[i];
    let dvy = d.vy[j] - d.vy[i];
    (dvx * n[0] + dvy * n[1], -dvx * n[1] + dvy * n[0] - d.spin[i] * d.radius(i) - d.spin[j] * d.radius(j))
}

/// Linear spring part: returns (normal force on j along n, positive =
/// repulsive) and updates the incremental shear force, capped by friction.
#[inline(always)]
pub fn linear_force(overlap: f64, vt: f64, dt: f64, kn: f64, ks: f64, mu: f64, shear: &mut f64) -> f64 {
    if overlap > 0.0 {
        let fnormal = kn * overlap;
        let mut fs = *shear - ks * vt * dt;
        let cap = mu * fnormal;
        if fs.abs() > cap {
            fs = cap.copysign(fs);
        }
        *shear = fs;
        fnormal
    } else {
        *shear = 0.0;
        0.0
    }
}
