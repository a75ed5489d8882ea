//! Why a run cannot go on, and the diagnosis of a blow-up: plain values
//! of the model's layer, so that the recorder (io) and the plan both use
//! them without depending on each other.

use super::World;

/// A run that cannot go on: a blow-up or an output failure, or (with
/// `bad_input`) an error in the user's script.
#[derive(Debug, Clone)]
pub struct StepError {
    pub message: String,
    pub bad_input: bool,
    /// A blow-up's worst disk: its speed (infinite: not finite) and global
    /// index, by which ranks that all blew up pick the one message one
    /// process gives (the first non-finite disk, else the fastest).
    pub worst: Option<(f64, usize)>,
}

impl StepError {
    pub fn new(message: impl Into<String>) -> Self {
        StepError { message: message.into(), bad_input: false, worst: None }
    }
    pub fn input(message: impl Into<String>) -> Self {
        StepError { message: message.into(), bad_input: true, worst: None }
    }
}

/// The first disk with a non-finite state (speed infinite), else the
/// fastest one and its speed.
pub fn fastest_disk(w: &World) -> Option<(usize, f64)> {
    fastest_among(w, 0..w.disks.len())
}

/// [`fastest_disk`] of the disks `of` only (a rank's own).
pub fn fastest_of(w: &World, of: &[u32]) -> Option<(usize, f64)> {
    fastest_among(w, of.iter().map(|&k| k as usize))
}

fn fastest_among(w: &World, disks: impl Iterator<Item = usize>) -> Option<(usize, f64)> {
    let d = &w.disks;
    let mut worst = None;
    let mut worst_v = 0.0;
    for k in disks {
        let v2 = d.vx[k] * d.vx[k] + d.vy[k] * d.vy[k];
        let bad = !v2.is_finite() || !d.x[k].is_finite() || !d.y[k].is_finite() || !d.spin[k].is_finite();
        if bad {
            return Some((k, f64::INFINITY));
        }
        if v2 > worst_v || worst.is_none() {
            worst_v = v2;
            worst = Some(k);
        }
    }
    worst.map(|k| (k, worst_v.sqrt()))
}

/// The blow-up error: the step, the time and disk `k`, with `why` after
/// its velocity.
pub fn unstable(w: &World, k: usize, why: &str) -> StepError {
    unstable_as(w, k, k, why)
}

/// [`unstable`] of local disk `k`, named `shown` (its global index).
pub fn unstable_as(w: &World, k: usize, shown: usize, why: &str) -> StepError {
    let d = &w.disks;
    // Blown-up coordinates have dozens of digits: exponent form past 1e6.
    let num = |x: f64| if x.abs() < 1e6 { format!("{x:.4}") } else { format!("{x:.4e}") };
    let speed = (d.vx[k] * d.vx[k] + d.vy[k] * d.vy[k]).sqrt();
    let finite = speed.is_finite() && d.x[k].is_finite() && d.y[k].is_finite() && d.spin[k].is_finite();
    let mut e = StepError::new(format!(
        "the run went unstable at step {} (t = {:.6e} s): disk {} at ({}, {}) has velocity ({:.4e}, {:.4e}) m/s, {why}. \
         The time step ({:.4e} s) is probably too large for the stiffest contact; use `dt = auto` or a smaller safety factor.",
        w.step + 1,
        w.t + w.dt,
        shown,
        num(d.x[k]),
        num(d.y[k]),
        d.vx[k],
        d.vy[k],
        w.dt
    ));
    e.worst = Some((if finite { speed } else { f64::INFINITY }, shown));
    e
}
