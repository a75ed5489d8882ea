//! Helpers of the stability suite (`tests/stability*.rs`).
//!
//! Energy bounds the suite uses:
//! - a velocity pulse `v(t) = raised_cosine(M, T)` driven into the end of a
//!   1D bar (a lattice pushed uniformly) puts in `rho c H M^2 3T/8` (bulk
//!   density, wave speed, height), while no reflection is back at the driven
//!   end; held at zero velocity afterwards, the end does no more work;
//! - a force pulse `f g(t)` with `g >= 0` on disks of a linear system at
//!   rest puts in at most `sum (f G)^2 / 2m`, `G = int g dt` (the free-disk
//!   value: every mode receives at most its zero-frequency share);
//! - with no damping, no load acting and only fixed or free sides, the
//!   energy stays what it was when the last input ended.

use demwave::plan::run::Outcome;

use super::col;

pub const RHO: f64 = 2500.0;

/// Energy of the raised-cosine velocity pulse driven into a bar of height `h`.
pub fn pulse_energy(rho: f64, c: f64, h: f64, m: f64, t: f64) -> f64 {
    rho * c * h * m * m * 3.0 * t / 8.0
}

/// Every disk's position, velocity and spin is finite at the end, and every
/// recorded value is finite.
pub fn assert_finite(o: &Outcome, case: &str) {
    let d = &o.world.disks;
    for k in 0..d.len() {
        assert!(
            d.x[k].is_finite() && d.y[k].is_finite() && d.vx[k].is_finite() && d.vy[k].is_finite() && d.spin[k].is_finite(),
            "{case}: disk {k} not finite: ({}, {}) v ({}, {}) spin {}",
            d.x[k],
            d.y[k],
            d.vx[k],
            d.vy[k],
            d.spin[k]
        );
    }
    for (name, c) in o.recorder.names.iter().zip(&o.recorder.cols) {
        assert!(c.iter().all(|v| v.is_finite()), "{case}: column {name} has a non-finite value");
    }
}

pub fn max_abs(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).fold(0.0, f64::max)
}

/// The run used `dt = 0.95 x` its stability limit.
pub fn assert_near_limit(o: &Outcome, case: &str) -> (f64, f64) {
    let dt = o.summary["dt"].as_f64().unwrap();
    let limit = o.summary["dt_limit"].as_f64().unwrap();
    assert!((dt / limit - 0.95).abs() < 1e-9, "{case}: dt {dt:e} is not 0.95 x the limit {limit:e}");
    (dt, limit)
}

/// Energy records strictly after `t0`, and the first of them.
pub fn energy_after(o: &Outcome, t0: f64) -> (Vec<f64>, f64) {
    let r = &o.recorder;
    let after: Vec<f64> = r.t.iter().zip(col(r, "E.energy")).filter(|(t, _)| **t > t0).map(|(_, e)| *e).collect();
    assert!(after.len() > 10, "only {} energy records after t = {t0}", after.len());
    let e0 = after[0];
    (after, e0)
}

/// Largest rise above and fall below `e0`, and the last value, relative to `e0`.
pub fn spread(after: &[f64], e0: f64) -> (f64, f64, f64) {
    let hi = after.iter().cloned().fold(f64::MIN, f64::max) / e0 - 1.0;
    let lo = after.iter().cloned().fold(f64::MAX, f64::min) / e0 - 1.0;
    (hi, lo, after[after.len() - 1] / e0 - 1.0)
}
