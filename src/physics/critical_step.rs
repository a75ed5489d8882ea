//! The critical time step of the assembled model: the central-difference
//! scheme (velocity, then position, each a step `dt`) is stable for
//! `dt < 2 / omega_max`, with `omega_max^2` the largest eigenvalue of
//! `M^-1 K`, the model linearised about its state at build. `K` holds
//! every contact's and bond's springs (normal, shear with its lever arms,
//! the bond's rotational spring) and the boundary springs; `M` is the
//! disks' masses and inertias as the integrator uses them (a fixed degree
//! of freedom drops out, a consistent-mass boundary's lighter disks count
//! as lighter). Dashpots are integrated semi-implicitly and do not lower
//! it.
//!
//! `omega_max^2` comes from a Lanczos iteration on the symmetric
//! `M^-1/2 K M^-1/2` (run as Lanczos on `M^-1 K` in the `M` inner
//! product: the same iteration without square roots), applied contact by
//! contact in list order (so the same on any thread count), from a fixed
//! pseudo-random start. The Ritz value it returns is never above the true
//! eigenvalue, and converges to it from below; the residual bounds what is
//! left, and the estimate is raised by it (docs/time_step.md).

use crate::model::period::separation;
use crate::model::{Bonds, Contacts, Disks, Period};

/// Lanczos steps: the largest Ritz value of a lattice of 200 000 disks is
/// within 1e-3 of the eigenvalue after about 60.
const STEPS: usize = 80;

/// A spring set on one contact: normal, shear (with the disks' radii as
/// lever arms) and rotational (relative rotation).
#[derive(Clone, Copy)]
struct Springs {
    kn: f64,
    ks: f64,
    kr: f64,
}

/// What the estimate found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriticalStep {
    /// `2 / omega_max`, with `omega_max^2` the Ritz value raised by its
    /// residual bound.
    pub dt: f64,
    /// Applications of the stiffness operator it took.
    pub evaluations: usize,
    /// Relative size of the residual bound beside the Ritz value.
    pub residual: f64,
}

/// The model's stiffness and masses, as the estimate needs them.
pub struct Model<'a> {
    pub disks: &'a Disks,
    pub contacts: &'a Contacts,
    pub bonds: &'a Bonds,
    pub period: Option<&'a Period>,
    /// Boundary springs on single disks: (disk, k along x, k along y).
    pub springs: &'a [(u32, f64, f64)],
}

impl Model<'_> {
    fn springs_of(&self, c: usize) -> Springs {
        if c < self.contacts.bonded {
            let [kn, ks, _, kna, ksa, kni] = self.bonds.stiffness.at(c);
            Springs { kn: kn + kna, ks: ks + ksa, kr: kni }
        } else {
            // Every pair the list holds counts, touching or not yet: the
            // step then stays safe as near neighbours come into contact.
            let (kn, ks, _) = self.contacts.unbonded_params(c);
            Springs { kn, ks, kr: 0.0 }
        }
    }

    /// `M^-1` of component `c` (x, y, rotation) of disk `i`, as the
    /// integrator uses it (0 for a fixed degree of freedom).
    #[inline]
    fn inv_mass(&self, c: usize, i: usize) -> f64 {
        let d = self.disks;
        match c {
            0 => d.inv_mx[i],
            1 => d.inv_my[i],
            _ => d.inv_i[i],
        }
    }

    /// `y = M^-1 K x + c y`, in place, so that the iteration holds two
    /// vectors and no more. (Lanczos on `M^-1 K` in the `M` inner product
    /// is Lanczos on `M^-1/2 K M^-1/2`, without a square root per use.)
    fn apply(&self, x: &Vector, y: &mut Vector, c: f64) {
        // y is taken back through M^-1 first, so that the final M^-1
        // restores c y.
        for (comp, yc) in y.iter_mut().enumerate() {
            for (i, v) in yc.iter_mut().enumerate() {
                let s = self.inv_mass(comp, i);
                *v = if s > 0.0 { c * *v / s } else { 0.0 };
            }
        }
        let (d, ct) = (self.disks, self.contacts);
        let [ux, uy, ur] = x;
        for k in 0..ct.len() {
            let (i, j) = (ct.i[k] as usize, ct.j[k] as usize);
            let (dx, dy) = separation(self.period, d.x[j] - d.x[i], d.y[j] - d.y[i]);
            let dist = (dx * dx + dy * dy).sqrt();
            if dist == 0.0 {
                continue;
            }
            let n = [dx / dist, dy / dist];
            let t = [-n[1], n[0]];
            let s = self.springs_of(k);
            let (ri, rj) = (d.r[i], d.r[j]);
            let du = [ux[j] - ux[i], uy[j] - uy[i]];
            let stretch = du[0] * n[0] + du[1] * n[1];
            let slide = du[0] * t[0] + du[1] * t[1] - ri * ur[i] - rj * ur[j];
            let turn = ur[j] - ur[i];
            let (fn_, fs, m) = (s.kn * stretch, s.ks * slide, s.kr * turn);
            let f = [fn_ * n[0] + fs * t[0], fn_ * n[1] + fs * t[1]];
            y[0][j] += f[0];
            y[1][j] += f[1];
            y[0][i] -= f[0];
            y[1][i] -= f[1];
            y[2][i] += -ri * fs - m;
            y[2][j] += -rj * fs + m;
        }
        for &(k, kx, ky) in self.springs {
            let k = k as usize;
            y[0][k] += kx * ux[k];
            y[1][k] += ky * uy[k];
        }
        for (comp, yc) in y.iter_mut().enumerate() {
            for (i, v) in yc.iter_mut().enumerate() {
                *v *= self.inv_mass(comp, i);
            }
        }
    }

    /// The `M` inner product of two vectors (fixed degrees of freedom,
    /// where both are 0, left out).
    fn dot(&self, a: &Vector, b: &Vector) -> f64 {
        let mut sum = 0.0;
        for comp in 0..3 {
            for i in 0..a[comp].len() {
                let inv = self.inv_mass(comp, i);
                if inv > 0.0 {
                    sum += a[comp][i] * b[comp][i] / inv;
                }
            }
        }
        sum
    }
}

/// A vector over the degrees of freedom, by component (x, y, rotation),
/// each a disk array: the layout of the disks' own velocity and force
/// arrays, which the caller may lend as the iteration's two vectors.
pub type Vector = [Vec<f64>; 3];

/// The critical step of `model`, or `None` when it has no stiffness at all
/// (a step of 0 when its stiffness is not finite). `scratch` are the two
/// vectors the iteration works in (any contents, each component as long as
/// the disks); they are handed back zeroed.
pub fn critical_step(model: &Model, scratch: [Vector; 2]) -> (Option<CriticalStep>, [Vector; 2]) {
    let [mut v, mut w] = scratch;
    let result = iterate(model, &mut v, &mut w);
    for comp in v.iter_mut().chain(w.iter_mut()) {
        comp.iter_mut().for_each(|x| *x = 0.0);
    }
    (result, [v, w])
}

fn iterate(model: &Model, v: &mut Vector, w: &mut Vector) -> Option<CriticalStep> {
    let n = model.disks.len();
    if n == 0 {
        return None;
    }
    // A fixed start with a part in every mode: a hash of the index.
    let start = |k: usize| ((k as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
    for (comp, vc) in v.iter_mut().enumerate() {
        for (i, x) in vc.iter_mut().enumerate() {
            *x = if model.inv_mass(comp, i) > 0.0 { start(3 * i + comp) } else { 0.0 };
        }
    }
    let norm = model.dot(v, v).sqrt();
    if norm == 0.0 {
        return None;
    }
    scale_by(v, 1.0 / norm);
    w.iter_mut().for_each(|c| c.iter_mut().for_each(|x| *x = 0.0));
    let (mut alpha, mut beta) = (Vec::with_capacity(STEPS), Vec::with_capacity(STEPS));
    // `w` holds the previous Lanczos vector, then A v - beta w - alpha v.
    let mut evaluations = 0;
    for step in 0..STEPS.min(3 * n) {
        let b_prev = if step > 0 { beta[step - 1] } else { 0.0 };
        model.apply(v, w, -b_prev);
        evaluations += 1;
        let a = model.dot(w, v);
        for (wc, vc) in w.iter_mut().zip(v.iter()) {
            for (x, y) in wc.iter_mut().zip(vc) {
                *x -= a * y;
            }
        }
        alpha.push(a);
        let b = model.dot(w, w).sqrt();
        beta.push(b);
        // An invariant subspace found: T's eigenvalues are exact.
        if b.is_nan() || b <= 1e-12 * a.abs().max(f64::MIN_POSITIVE) {
            break;
        }
        // The next vector is w / b; the one before it is v.
        std::mem::swap(v, w);
        scale_by(v, 1.0 / b);
    }
    let m = alpha.len();
    let (theta, last) = largest_ritz(&alpha, &beta[..m - 1]);
    // The Ritz pair's residual norm: an eigenvalue lies within it of theta.
    let residual = (beta[m - 1] * last).abs();
    let lambda = theta + residual;
    if !lambda.is_finite() {
        // A stiffness or mass that overflows: no step is stable.
        return Some(CriticalStep { dt: 0.0, evaluations, residual: f64::INFINITY });
    }
    if lambda <= 0.0 {
        return None;
    }
    Some(CriticalStep { dt: 2.0 / lambda.sqrt(), evaluations, residual: residual / theta })
}

fn scale_by(v: &mut Vector, f: f64) {
    v.iter_mut().for_each(|c| c.iter_mut().for_each(|x| *x *= f));
}

/// Largest eigenvalue of the symmetric tridiagonal matrix (diagonal `a`,
/// off-diagonal `b`) by bisection on Sturm counts, and the last component
/// of its unit eigenvector (by inverse iteration's recurrence).
fn largest_ritz(a: &[f64], b: &[f64]) -> (f64, f64) {
    let m = a.len();
    // Gershgorin bounds the spectrum.
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..m {
        let r = if k > 0 { b[k - 1].abs() } else { 0.0 } + if k + 1 < m { b[k].abs() } else { 0.0 };
        lo = lo.min(a[k] - r);
        hi = hi.max(a[k] + r);
    }
    // Number of eigenvalues below x.
    let below = |x: f64| {
        let mut count = 0;
        let mut q = 1.0;
        for k in 0..m {
            let off = if k > 0 { b[k - 1] * b[k - 1] } else { 0.0 };
            q = a[k] - x - if k > 0 { off / q } else { 0.0 };
            if q == 0.0 {
                q = f64::MIN_POSITIVE;
            }
            if q < 0.0 {
                count += 1;
            }
        }
        count
    };
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if below(mid) == m {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let theta = hi;
    // Its eigenvector by inverse iteration: (T - sigma) y = x, sigma just
    // above theta, a few times; the tridiagonal solve is Thomas's.
    let sigma = theta + 1e-9 * theta.abs().max(f64::MIN_POSITIVE);
    let mut x = vec![1.0; m];
    for _ in 0..4 {
        let mut c = vec![0.0; m];
        let mut y = vec![0.0; m];
        let mut denom = a[0] - sigma;
        if denom == 0.0 {
            denom = f64::MIN_POSITIVE;
        }
        c[0] = if m > 1 { b[0] / denom } else { 0.0 };
        y[0] = x[0] / denom;
        for k in 1..m {
            let mut d = a[k] - sigma - b[k - 1] * c[k - 1];
            if d == 0.0 {
                d = f64::MIN_POSITIVE;
            }
            c[k] = if k + 1 < m { b[k] / d } else { 0.0 };
            y[k] = (x[k] - b[k - 1] * y[k - 1]) / d;
        }
        for k in (0..m - 1).rev() {
            y[k] -= c[k] * y[k + 1];
        }
        let norm = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            // Say nothing rather than something wrong: the largest bound.
            return (theta, 1.0);
        }
        x = y.iter().map(|v| v / norm).collect();
    }
    (theta, x[m - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_largest_eigenvalue_of_a_tridiagonal_matrix() {
        // The 1D chain's matrix tridiag(-1, 2, -1) of size m has
        // eigenvalues 2 - 2 cos(k pi / (m + 1)).
        let m = 30;
        let a = vec![2.0; m];
        let b = vec![-1.0; m - 1];
        let (theta, last) = largest_ritz(&a, &b);
        let exact = 2.0 - 2.0 * (m as f64 * std::f64::consts::PI / (m as f64 + 1.0)).cos();
        assert!((theta - exact).abs() < 1e-12, "{theta} vs {exact}");
        // Its eigenvector is sin(k j pi / (m + 1)), j = 1..m, normalised.
        let k = m as f64;
        let v = |j: f64| (k * j * std::f64::consts::PI / (k + 1.0)).sin();
        let norm = (1..=m).map(|j| v(j as f64).powi(2)).sum::<f64>().sqrt();
        assert!((last.abs() - (v(k) / norm).abs()).abs() < 1e-6, "{last}");
    }
}
