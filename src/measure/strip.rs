//! The strip a pack's wave speed is measured on, and the measurement.

use crate::diag::Span;
use crate::model::DiskField;
use crate::plan::callbacks::{CallbackBuilder, CallbackStages};
use crate::plan::run::RunOptions;
use crate::scene::*;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Polarisation {
    /// Motion along the strip: the P wave.
    P,
    /// Motion across it: the S wave.
    S,
}

pub struct Measured {
    pub speed: f64,
    pub rho: f64,
    pub disks: usize,
}

/// The strip runs no script.
struct NoCallbacks;

impl CallbackBuilder for NoCallbacks {
    fn build(&self, _: &Scene, _: &[Vec<u32>]) -> Result<CallbackStages, crate::diag::Diag> {
        Ok(CallbackStages::default())
    }
}

/// Mean diameter of a pack's disks.
fn mean_diameter(p: &Pack) -> f64 {
    if p.pattern == Pattern::A {
        2.0 * p.radius
    } else {
        p.r_min * (1.0 + p.lambda)
    }
}

const STRIP_DIAMETERS: f64 = 80.0;
const PULSE_DIAMETERS: f64 = 20.0;

/// The strip scene: pack `pack` alone (a Pattern C pack's random interior,
/// without rows or holes), `how.strip_diameters` long from its tiling origin,
/// one brick (Pattern A: 8 spacings) across and periodic across, driven at
/// its left end, absorbing at its right, two monitor slabs at 0.2 and 0.6
/// of its length.
fn strip_scene(scene: &Scene, pack: usize, pol: Polarisation, how: Strip) -> (Scene, [f64; 2], f64) {
    let mut s = scene.clone();
    let mut p = s.packs[pack].clone();
    let d = mean_diameter(&p);
    let len = how.strip_diameters * d;
    let height = if p.pattern == Pattern::A { 8.0 * p.spacing } else { p.brick[1] };
    let [x0, y0] = if p.pattern == Pattern::A { [p.region[0], p.region[1]] } else { p.origin };
    p.region = [x0, y0, x0 + len, y0 + height];
    p.origin = [x0, y0];
    p.periodic = [false, true];
    p.holes.clear();
    p.rows.clear();
    // One material: a layer's is measured by giving the pack its material.
    p.bonded_to.clear();
    s.regions.clear();
    if p.pattern == Pattern::C {
        p.pattern = Pattern::B;
    }
    s.packs = vec![p];
    let rho = s.materials[s.packs[0].material].nominal_density();
    let cp_est = s.materials[s.packs[0].material].eq11_speeds(rho).0;
    let period = how.pulse_diameters * d / cp_est;
    let span = Span::default();
    s.waves = vec![Wave { name: "pulse".into(), shape: WaveShape::RaisedCosine { peak: 1e-3, period }, delay: 0.0, span }];
    s.groups.truncate(1 + Side::ALL.len());
    let probes = [x0 + 0.2 * len, x0 + 0.6 * len];
    for (k, x) in probes.iter().enumerate() {
        let sel = Selector::Box([x - 0.5 * d, y0 - d, x + 0.5 * d, y0 + height + d]);
        s.groups.push(Group { name: format!("slab{k}"), selector: sel, span });
    }
    let left = s.groups.iter().position(|g| g.name == "left").expect("built-in group");
    let waves = match pol {
        Polarisation::P => [Some(0), None],
        Polarisation::S => [None, Some(0)],
    };
    s.drives = vec![Drive { kind: DriveKind::Velocity, group: left, waves, split: false, span }];
    s.fixes.clear();
    s.callbacks.clear();
    s.static_stage = None;
    s.snapshot = None;
    s.gravity = None;
    let q = if pol == Polarisation::P { Quantity::Disk(DiskField::Vx) } else { Quantity::Disk(DiskField::Vy) };
    s.monitors = (0..2)
        .map(|k| Monitor {
            name: format!("slab{k}"),
            target: MonitorTarget::Group(1 + Side::ALL.len() + k),
            record: vec![q],
            every: 1,
            per_disk_peaks: false,
            span,
        })
        .collect();
    // The far end absorbs (eq. 11's impedance: what it sends back arrives
    // after the pulse has passed the second slab).
    s.boundaries = vec![Boundary {
        side: Side::Right,
        kind: Box::new(crate::boundary::viscous::ViscousSpec),
        beta_p: 1.0,
        beta_s: 1.0,
        cp: cp_est,
        cs: cp_est,
        rho,
        input_n: None,
        input_s: None,
        motion: InputMotion::Incident,
        consistent_mass: false,
        beta_p_param: None,
        beta_s_param: None,
        cp_measured: false,
        cs_measured: false,
        per_material: false,
        by_material: Vec::new(),
        span,
        kind_span: span,
    }];
    // Long enough for a shear wave at a quarter of eq. 11's P speed.
    s.run.duration = (probes[1] - x0) / (0.25 * cp_est) + 2.0 * period;
    s.run.damping = 0.0;
    // The elastic speeds (the cache's key leaves damping out): damping
    // would slow and spread the pulse by its own dispersion.
    if !how.damped {
        for m in &mut s.materials {
            m.damping = None;
        }
    }
    (s, probes, period)
}

/// How a strip is made: its length and its drive's in mean diameters, and
/// whether the materials keep their damping.
#[derive(Clone, Copy, Debug)]
pub struct Strip {
    pub strip_diameters: f64,
    pub pulse_diameters: f64,
    pub damped: bool,
}

/// The strip of the speeds: a short pulse, elastic.
const SPEEDS: Strip = Strip { strip_diameters: STRIP_DIAMETERS, pulse_diameters: PULSE_DIAMETERS, damped: false };

/// A strip's run: the two slabs' records, the slabs' positions along the
/// strip (from its start), the drive's period.
pub struct StripRun {
    pub outcome: crate::plan::run::Outcome,
    pub scene: Scene,
    pub probes: [f64; 2],
    pub period: f64,
}

/// Runs the strip of pack `pack` made `how`, driven with `pol`.
pub fn run_strip(scene: &Scene, pack: usize, pol: Polarisation, how: Strip) -> Result<StripRun, String> {
    let (strip, probes, period) = strip_scene(scene, pack, pol, how);
    let outcome =
        crate::plan::run::run(&strip, &RunOptions { out: None, quiet: true, ..Default::default() }, &NoCallbacks).map_err(|e| match e {
            crate::plan::run::RunError::Input(d) => d.message,
            crate::plan::run::RunError::Failed(m) | crate::plan::run::RunError::Script(m) | crate::plan::run::RunError::Interrupted(m) => m,
        })?;
    let x0 = strip.packs[0].region[0];
    Ok(StripRun { outcome, scene: strip, probes: [probes[0] - x0, probes[1] - x0], period })
}

/// Runs the strip and measures the speed of `pol`.
pub fn run(scene: &Scene, pack: usize, pol: Polarisation) -> Result<Measured, String> {
    let StripRun { outcome: o, scene: strip, probes, period } = run_strip(scene, pack, pol, SPEEDS)?;
    let r = &o.recorder;
    let (a, b) = (&r.cols[0], &r.cols[1]);
    let dt = r.t[1] - r.t[0];
    let peak = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    // A thousandth of the 1 mm/s drive (NaN: a run that went wrong).
    if peak.is_nan() || peak <= 1e-6 {
        return Err(format!(
            "no {pol:?} wave reached the second slab (peak {peak:e} m/s): a pack without bonds or confinement carries none"
        ));
    }
    let delay = best_delay(a, b, dt, (period / dt).ceil() as usize);
    let d = &o.world.disks;
    let mass: f64 = d.mass.iter().sum();
    let p = &strip.packs[0];
    let area = (p.region[2] - p.region[0]) * o.world.period.map(|q| q.length[1]).unwrap_or(p.region[3] - p.region[1]);
    Ok(Measured { speed: (probes[1] - probes[0]) / delay, rho: mass / area, disks: d.len() })
}

/// The delay (s) of `b` behind `a` that maximises their cross-correlation,
/// refined by a parabola through the three lags around the best.
fn best_delay(a: &[f64], b: &[f64], dt: f64, min_lag: usize) -> f64 {
    let n = a.len().min(b.len());
    let corr = |lag: usize| -> f64 { (0..n - lag).map(|k| a[k] * b[k + lag]).sum() };
    let lags: Vec<f64> = (0..n / 2).map(corr).collect();
    let best = (min_lag.min(lags.len() - 1)..lags.len()).max_by(|&x, &y| lags[x].total_cmp(&lags[y])).unwrap_or(0);
    let shift = if best > 0 && best + 1 < lags.len() {
        let (l, c, r) = (lags[best - 1], lags[best], lags[best + 1]);
        let den = l - 2.0 * c + r;
        if den != 0.0 {
            0.5 * (l - r) / den
        } else {
            0.0
        }
    } else {
        0.0
    };
    (best as f64 + shift) * dt
}
