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

/// The run used the automatic step: the default safety (0.8) times its
/// critical step, rounded down to three figures.
pub fn assert_near_limit(o: &Outcome, case: &str) -> (f64, f64) {
    let dt = o.summary["dt"].as_f64().unwrap();
    let limit = o.summary["dt_limit"].as_f64().unwrap();
    let ratio = dt / limit;
    assert!(ratio <= 0.8 && ratio > 0.79, "{case}: dt {dt:e} is not the automatic 0.8 x the limit {limit:e} ({ratio})");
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

/// Where a scene really blows up: the smallest fixed step (as a multiple
/// of its critical step, `dt_limit`) at which a run of `duration` goes
/// unstable, found by bisection to 1 %, with a small kick (a force pulse on
/// the disk nearest the first pack's centre, along x and y) added so that
/// every mode, rotations included, has something to grow from.
pub struct BlowUp {
    /// The automatic step, and the critical step it was taken from.
    pub dt_auto: f64,
    pub limit: f64,
    /// The smallest step found to blow up, and the largest found stable.
    pub unstable: f64,
    pub stable: f64,
}

impl BlowUp {
    /// The automatic step is below the blow-up with a margin, and not far
    /// below it: at least 0.6 of it (an estimate far too small fails too).
    pub fn assert_near(&self, case: &str) {
        eprintln!(
            "{case}: dt auto {:.4e} s (critical {:.4e} s); blows up from {:.4e} s ({:.3} x critical), stable at {:.4e} s; auto / blow-up {:.3}",
            self.dt_auto,
            self.limit,
            self.unstable,
            self.unstable / self.limit,
            self.stable,
            self.dt_auto / self.unstable
        );
        assert!(self.unstable.is_finite(), "{case}: stable at 4 times the critical step: the estimate is far too small");
        assert!(
            self.dt_auto < 0.9 * self.stable,
            "{case}: the automatic step {:.4e} s is not safely below the blow-up ({:.4e} s)",
            self.dt_auto,
            self.unstable
        );
        assert!(
            self.dt_auto >= 0.6 * self.unstable,
            "{case}: the automatic step {:.4e} s is below 0.6 of the blow-up {:.4e} s",
            self.dt_auto,
            self.unstable
        );
    }

    /// Unbonded contacts only push, and the estimate counts every pair
    /// the neighbour list holds, touching or not, as a two-sided spring
    /// (docs/time_step.md): there the automatic step is only asserted to
    /// be safely below the blow-up, and how far below is printed.
    pub fn assert_below(&self, case: &str) {
        let blows =
            if self.unstable.is_finite() { format!("blows up from {:.4e} s", self.unstable) } else { "no blow-up up to 4 x".to_string() };
        eprintln!(
            "{case} (unbonded): dt auto {:.4e} s (critical {:.4e} s); stable at {:.4e} s ({:.3} x critical), {blows}; auto / stable {:.3}",
            self.dt_auto,
            self.limit,
            self.stable,
            self.stable / self.limit,
            self.dt_auto / self.stable
        );
        assert!(self.dt_auto < 0.9 * self.stable, "{case}: the automatic step {:.4e} s is not safely below the blow-up", self.dt_auto);
    }
}

pub fn blow_up(path: &std::path::Path, sets: &[&str], duration: f64) -> BlowUp {
    use demwave::scene::TimeStep;
    let scene = demwave::load_scene(path, sets).unwrap_or_else(|e| panic!("{e}"));
    let [x0, y0, x1, y1] = scene.packs[0].region;
    let kick = format!(
        "\ngroup stability_kick = nearest({}, {})\nwave stability_kick_force = raised_cosine(1 N, {} s)\nload stability_kick {{ x = stability_kick_force  y = stability_kick_force }}\n",
        0.5 * (x0 + x1),
        0.5 * (y0 + y1),
        0.02 * duration
    );
    let kicked = path.with_extension("kicked.dem");
    std::fs::write(&kicked, std::fs::read_to_string(path).unwrap() + kick.as_str()).unwrap();
    let base = demwave::load_scene(&kicked, sets).unwrap_or_else(|e| panic!("{e}"));
    // The automatic step, whatever step the scene itself asks for.
    let mut automatic = base.clone();
    automatic.run.dt = TimeStep::Auto { safety: demwave::physics::timestep::DEFAULT_SAFETY };
    let auto = demwave::compile(&automatic).unwrap_or_else(|d| panic!("{}", d.render(&base.path, &base.text)));
    let (dt_auto, limit) = (auto.dt, auto.dt_limit);
    drop(auto);
    let blows_up = |k: f64| -> bool {
        let mut s = base.clone();
        s.run.dt = TimeStep::Fixed { dt: k * limit, force: true };
        s.run.duration = duration;
        match demwave::run(&s, &demwave::RunOptions { out: None, quiet: true, ..Default::default() }) {
            Ok(o) => {
                let d = &o.world.disks;
                (0..d.len()).any(|i| !(d.vx[i].is_finite() && d.vy[i].is_finite() && d.spin[i].is_finite()))
            }
            Err(demwave::RunError::Failed(m)) => {
                assert!(m.contains("unstable"), "a run that failed other than by blowing up: {m}");
                true
            }
            Err(demwave::RunError::Input(d)) => panic!("{}", d.render(&s.path, &s.text)),
            Err(demwave::RunError::Script(m)) | Err(demwave::RunError::Interrupted(m)) => panic!("{m}"),
        }
    };
    let (mut lo, mut hi) = (0.5, 4.0);
    assert!(!blows_up(lo), "{}: unstable at half the critical step", path.display());
    if !blows_up(hi) {
        // Stable up to 4 x: `assert_near` fails on it (the estimate far
        // too small), `assert_below` passes.
        let _ = std::fs::remove_file(&kicked);
        return BlowUp { dt_auto, limit, unstable: f64::INFINITY, stable: hi * limit };
    }
    while hi / lo > 1.01 {
        let mid = (lo * hi).sqrt();
        if blows_up(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let _ = std::fs::remove_file(&kicked);
    BlowUp { dt_auto, limit, unstable: hi * limit, stable: lo * limit }
}
