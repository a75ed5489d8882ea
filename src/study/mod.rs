//! `demwave study accuracy`: what accuracy costs in time. Sweeps resolution
//! (disks per wavelength), time-step safety, boundary and pattern on the
//! LF-RV bar and a vertically incident plane wave; measures reflection
//! (against a model long enough that nothing returns in the window),
//! arrival-time and peak errors, wall time and particle-steps; then the
//! point-source box, Lamb's problem and the tunnel against their own
//! references (`scenes`).

use std::time::Instant;

pub mod lateral;
mod report;
pub mod scenes;

pub use report::{broadband_csv, csv, markdown, pareto, recommended, write_all};

use crate::lang;
use crate::physics::timestep::DEFAULT_SAFETY;
use crate::plan::run::RunOptions;
use crate::run;

const CP: f64 = 1000.0;
const M: f64 = 0.5;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    Fixed,
    Viscous,
    Calibrated,
    ConsistentMass,
    /// beta = 1, springs with the paper's 1D alpha_n = 2.5 and L the
    /// model's length (the distance the wave has come).
    ViscousSpring,
    /// beta = 1 with the pack's measured cp and cs, the dashpots sharing
    /// the side's length (`cp = measured`).
    Measured,
    /// beta by `calibrate --criterion reflection` (bar only).
    ReflectionCalibrated,
    /// An absorbing layer this many half wavelengths wide (bar only).
    Layer(u8),
    /// Free-field sides (the tunnel, in the scene cases).
    FreeField,
    /// A layer 1.5 Rayleigh wavelengths wide with a shift, closed by
    /// springs (Lamb, in the scene cases: `lamb.dem`'s default).
    ShiftedLayer,
    /// A layer on the scattered field, closed by free-field sides (the
    /// tunnel, in the scene cases: `tunnel.dem`'s default, width / 5).
    FreeFieldLayer,
}

impl Bound {
    pub fn name(self) -> &'static str {
        match self {
            Bound::Fixed => "fixed",
            Bound::Viscous => "viscous beta=1",
            Bound::Calibrated => "viscous calibrated",
            Bound::ConsistentMass => "consistent-mass viscous",
            Bound::ViscousSpring => "viscous-spring",
            Bound::Measured => "viscous measured",
            Bound::ReflectionCalibrated => "viscous reflection-calibrated",
            Bound::Layer(1) => "absorbing layer 0.5 wl",
            Bound::Layer(2) => "absorbing layer 1 wl",
            Bound::Layer(4) => "absorbing layer 2 wl",
            Bound::Layer(_) => "absorbing layer",
            Bound::FreeField => "free-field",
            Bound::ShiftedLayer => "absorbing layer 1.5 wl, shifted, spring-closed",
            Bound::FreeFieldLayer => "absorbing layer on the scattered field, free-field-closed",
        }
    }
    /// Whether the plane-wave column (its base an input boundary) takes it.
    pub fn for_plane(self) -> bool {
        !matches!(self, Bound::ReflectionCalibrated | Bound::Layer(_) | Bound::FreeField | Bound::ShiftedLayer | Bound::FreeFieldLayer)
    }
}

#[derive(Clone, Debug)]
pub struct Point {
    pub case: &'static str,
    pub pattern: &'static str,
    pub lambda: f64,
    pub disks_per_wavelength: f64,
    pub safety: f64,
    pub boundary: Bound,
    pub beta: f64,
    pub reflection_ratio: f64,
    pub arrival_error: f64,
    pub peak_error: f64,
    pub wall_seconds: f64,
    pub particle_steps: f64,
}

/// What one model of the sweep is.
#[derive(Clone)]
struct Model<'a> {
    case: &'a str,
    pattern: &'a str,
    lambda: f64,
    t_pulse: f64,
    safety: f64,
    boundary: Bound,
    beta: f64,
    /// A wave expression replacing the raised-cosine pulse (broadband).
    wave: &'a str,
}

/// A bar (`bar`, driven at the left, boundary on the right) or a column
/// (`plane`, the wave entering at the base through a viscous input
/// boundary, free top): monitors A and B at `probes` along the axis.
fn scene_text(m: &Model, len: f64, duration: f64, probes: [f64; 2]) -> String {
    let r_min = if m.pattern == "A" { 0.25 } else { 0.5 / (1.0 + m.lambda) };
    let (kind, cm) = match m.boundary {
        Bound::Fixed => ("fixed", "false"),
        Bound::ConsistentMass => ("viscous", "true"),
        Bound::ViscousSpring => ("viscous_spring", "false"),
        Bound::Layer(_) => ("absorbing_layer", "false"),
        _ => ("viscous", "false"),
    };
    let half_wavelengths = if let Bound::Layer(h) = m.boundary { h as f64 } else { 1.0 };
    let cp = if m.boundary == Bound::Measured { "measured".to_string() } else { format!("{CP}") };
    let spring = format!("alpha_n = 2.5  L = {len}  width = {}", 0.5 * half_wavelengths * CP * m.t_pulse);
    let wave = if m.wave.is_empty() { format!("raised_cosine({M}, {})", m.t_pulse) } else { m.wave.to_string() };
    let (pattern, lambda, safety, beta) = (m.pattern, m.lambda, m.safety, m.beta);
    let common = format!(
        "material rock {{ density = 2500 kg/m3  E_c = 1.25e9 Pa  bond {{ E_b = 1.25e9 Pa }} }}\n\
         wave pulse = {wave}\n\
         run {{ duration = {duration}  safety = {safety} }}\n"
    );
    // Pattern C: the row of equal disks along the boundary side only (a row
    // along a thin model's long sides would carry the wave itself).
    let rows = match (pattern, m.case) {
        ("C", "bar") => "  rows = right",
        ("C", _) => "  rows = bottom",
        _ => "",
    };
    let pack = |bx: String| {
        format!(
            "pack p {{ pattern = {pattern}  box = {bx}  radius = 0.25  r_min = {r_min}  lambda = {lambda}  seed = 1  brick = (4, 4){rows} }}\n"
        )
    };
    if m.case == "bar" {
        format!(
            "{common}{}fix all y\ndrive left {{ x = pulse }}\n\
             boundary right {{ kind = {kind}  beta_p = {beta}  rho = 2500  cp = {cp}  consistent_mass = {cm}  {spring} }}\n\
             monitor A {{ at = ({}, 1)  record = vx }}\nmonitor B {{ at = ({}, 1)  record = vx }}\nmonitor C {{ at = ({len}, 1)  record = vx }}\n",
            pack(format!("(0, 0, {len}, 2)")),
            probes[0],
            probes[1]
        )
    } else {
        // The base both brings the wave in and absorbs what comes down.
        let base = if kind == "fixed" {
            // A rigid base driven with the pulse, still once it has passed.
            "drive bottom { y = pulse }".to_string()
        } else {
            format!("boundary bottom {{ kind = {kind}  input = pulse  beta_p = {beta}  rho = 2500  cp = {cp}  consistent_mass = {cm}  {spring} }}")
        };
        format!(
            "{common}{}fix all x\n{base}\n\
             monitor A {{ at = (1, {})  record = vy }}\nmonitor B {{ at = (1, {})  record = vy }}\nmonitor C {{ at = (1, 0)  record = vy }}\n",
            pack(format!("(0, 0, 2, {len})")),
            probes[0],
            probes[1]
        )
    }
}

struct Run {
    t: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    /// Peak at the boundary disk.
    c_peak: f64,
    wall: f64,
    psteps: f64,
    xa: f64,
    xb: f64,
}

fn run_text(text: &str, axis_x: bool) -> Result<Run, String> {
    let scene = lang::check("study.dem", text, &[], crate::boundary::READERS).map_err(|d| d.render("study.dem", text))?;
    let start = Instant::now();
    let o = run(&scene, &RunOptions { out: None, quiet: true, ..Default::default() }).map_err(|e| format!("{e:?}"))?;
    let wall = start.elapsed().as_secs_f64();
    let r = &o.recorder;
    let pos = |name: &str| -> f64 {
        match r.monitors().iter().find(|x| x.name == name).map(|m| &m.target) {
            Some(crate::io::record::Target::Disk(k)) => {
                if axis_x {
                    o.world.disks.x0[*k]
                } else {
                    o.world.disks.y0[*k]
                }
            }
            _ => 0.0,
        }
    };
    Ok(Run {
        t: r.t.clone(),
        a: r.cols[0].clone(),
        b: r.cols[1].clone(),
        c_peak: r.cols[2].iter().filter(|v| v.is_finite()).map(|v| v.abs()).fold(0.0, f64::max),
        wall,
        psteps: o.summary["particles"].as_f64().unwrap_or(0.0) * o.summary["steps"].as_f64().unwrap_or(0.0),
        xa: pos("A"),
        xb: pos("B"),
    })
}

/// Peak |v| and its time, refined by a parabola through three samples.
fn peak_time(t: &[f64], v: &[f64]) -> (f64, f64) {
    let mut k = 0;
    for i in 0..v.len() {
        if v[i].abs() > v[k].abs() {
            k = i;
        }
    }
    if k == 0 || k + 1 >= v.len() {
        return (v[k].abs(), t[k]);
    }
    let (a, b, c) = (v[k - 1].abs(), v[k].abs(), v[k + 1].abs());
    let den = a - 2.0 * b + c;
    let s = if den != 0.0 { 0.5 * (a - c) / den } else { 0.0 };
    (b - 0.25 * (a - c) * s, t[k] + s * (t[k + 1] - t[k]))
}

/// The bounded model, its reference twice as long (same probes), and the
/// figures. Returns the point and the two B histories (for spectra).
/// Linear interpolation of a history at time `t` (the two models' time
/// steps can differ slightly).
pub(crate) fn at_time(t: &[f64], v: &[f64], x: f64) -> f64 {
    let k = t.partition_point(|&s| s <= x).clamp(1, t.len() - 1);
    let a = ((x - t[k - 1]) / (t[k] - t[k - 1])).clamp(0.0, 1.0);
    v[k - 1] * (1.0 - a) + v[k] * a
}

fn point(m: &Model, n_lambda: f64) -> Result<(Point, Vec<f64>, Vec<f64>, f64), String> {
    let wavelength = n_lambda * 0.5;
    let len = (4.0 * wavelength).max(40.0);
    let duration = if m.case == "bar" { 3.0 * len / CP } else { 3.6 * len / CP };
    let probes = [0.25 * len, 0.75 * len];
    let axis_x = m.case == "bar";
    let bounded = run_text(&scene_text(m, len, duration, probes), axis_x)?;
    let dt = bounded.t.get(1).copied().unwrap_or(0.0) - bounded.t.first().copied().unwrap_or(0.0);
    let (reflected, incident, pb, speed) = if m.case == "bar" {
        // Against a bar twice as long: nothing returns within the window.
        let reference = run_text(&scene_text(m, 2.0 * len, duration, probes), axis_x)?;
        let tmax = reference.t.last().copied().unwrap_or(0.0);
        let reflected: Vec<f64> = bounded
            .t
            .iter()
            .zip(&bounded.b)
            .filter(|(t, _)| **t <= tmax)
            .map(|(t, v)| v - at_time(&reference.t, &reference.b, *t))
            .collect();
        let incident: Vec<f64> = bounded.t.iter().take(reflected.len()).map(|t| at_time(&reference.t, &reference.b, *t)).collect();
        let (pb, tb) = peak_time(&reference.t, &reference.b);
        let (_, ta) = peak_time(&reference.t, &reference.a);
        (reflected, incident, pb, (reference.xb - reference.xa) / (tb - ta))
    } else {
        // The column: up at B, down from the free top, down to the base;
        // whatever comes back up from the base through B is reflection.
        // The up-going peaks only: the wave reflected by the free top passes
        // B at about 1.25 len / c and A at 1.75 len / c, so cut at len / c
        // (plus half a pulse), which holds for c within 20 % of cp.
        let t_cut = len / CP + 0.5 * m.t_pulse.max(wavelength / CP);
        let k = bounded.t.partition_point(|&s| s <= t_cut);
        let (pb, tb) = peak_time(&bounded.t[..k], &bounded.b[..k]);
        let (_, ta) = peak_time(&bounded.t[..k], &bounded.a[..k]);
        let c = (bounded.xb - bounded.xa) / (tb - ta);
        let t_back = tb + 2.0 * (len - bounded.xb) / c + 2.0 * bounded.xb / c;
        let half = 0.75 * m.t_pulse.max(wavelength / c);
        let reflected: Vec<f64> =
            bounded.t.iter().zip(&bounded.b).map(|(t, v)| if (*t - t_back).abs() <= half { *v } else { 0.0 }).collect();
        let incident: Vec<f64> = bounded.t.iter().zip(&bounded.b).map(|(t, v)| if (*t - tb).abs() <= half { *v } else { 0.0 }).collect();
        (reflected, incident, pb, c)
    };
    let n = reflected.len();
    let diff = reflected.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let p = Point {
        case: if m.case == "bar" { "bar" } else { "plane" },
        pattern: match m.pattern {
            "A" => "A",
            "B" => "B",
            _ => "C",
        },
        lambda: m.lambda,
        disks_per_wavelength: n_lambda,
        safety: m.safety,
        boundary: m.boundary,
        beta: m.beta,
        reflection_ratio: diff / pb.max(1e-30),
        arrival_error: (speed - CP).abs() / CP,
        peak_error: (pb - M).abs() / M,
        wall_seconds: bounded.wall,
        particle_steps: bounded.psteps,
    };
    Ok((p, incident[..n].to_vec(), reflected, dt))
}

/// Secant calibration of beta on the boundary disk's peak (absorbing:
/// r = M_out / M; input: r = M / M_out), from beta = 1.
fn calibrate(m: &Model, n_lambda: f64) -> Result<f64, String> {
    let wavelength = n_lambda * 0.5;
    let len = (4.0 * wavelength).max(40.0);
    let duration = 3.0 * len / CP;
    let probes = [0.25 * len, 0.75 * len];
    let ratio = |beta: f64| -> Result<f64, String> {
        let mm = Model { beta, boundary: Bound::Viscous, ..m.clone() };
        let r = run_text(&scene_text(&mm, len, duration, probes), m.case == "bar")?;
        Ok(if m.case == "bar" { r.c_peak / M } else { M / r.c_peak.max(1e-30) })
    };
    let (mut b0, mut g0) = (1.0, ratio(1.0)? - 1.0);
    if g0.abs() < 1e-3 {
        return Ok(b0);
    }
    let r = g0 + 1.0;
    let mut b1 = if m.case == "bar" {
        if r < 2.0 {
            r / (2.0 - r)
        } else {
            r
        }
    } else if 2.0 * r - 1.0 > 0.0 {
        2.0 * r - 1.0
    } else {
        r
    };
    for _ in 0..4 {
        let g1 = ratio(b1)? - 1.0;
        if g1.abs() < 1e-3 || g1 == g0 {
            return Ok(b1);
        }
        let mut next = b1 - g1 * (b1 - b0) / (g1 - g0);
        if next <= 0.25 * b1 || next >= 4.0 * b1 {
            next = b1 * (g1 + 1.0);
        }
        (b0, g0, b1) = (b1, g1, next);
    }
    Ok(b1)
}

pub struct Options {
    pub quick: bool,
}

fn bound_list() -> [Bound; 10] {
    [
        Bound::Fixed,
        Bound::Viscous,
        Bound::Calibrated,
        Bound::ConsistentMass,
        Bound::ViscousSpring,
        Bound::Measured,
        Bound::ReflectionCalibrated,
        Bound::Layer(1),
        Bound::Layer(2),
        Bound::Layer(4),
    ]
}

/// beta by the true reflection at probe B (`measure::reflection`).
fn calibrate_on_reflection(m: &Model, n_lambda: f64) -> Result<f64, String> {
    let wavelength = n_lambda * 0.5;
    let len = (4.0 * wavelength).max(40.0);
    let text = scene_text(&Model { boundary: Bound::Viscous, ..m.clone() }, len, 3.0 * len / CP, [0.25 * len, 0.75 * len]);
    let scene = lang::check("study.dem", &text, &[], crate::boundary::READERS).map_err(|d| d.render("study.dem", &text))?;
    Ok(crate::measure::reflection::calibrate(&scene, crate::scene::Side::Right, "B.vx", 1.0, 4, &crate::compile_unmeasured)?.best().beta)
}

/// One point of the sweep: `case` "bar" or "plane", `n` disks per
/// wavelength (the pulse duration is n r_A / cp), the boundary calibrated
/// first where it is `Calibrated`.
pub fn measure(case: &str, pattern: &str, lambda: f64, n: f64, safety: f64, b: Bound) -> Result<Point, String> {
    let base = Model { case, pattern, lambda, t_pulse: n * 0.5 / CP, safety, boundary: b, beta: 1.0, wave: "" };
    let beta = match b {
        Bound::Calibrated => calibrate(&base, n)?,
        Bound::ReflectionCalibrated => calibrate_on_reflection(&base, n)?,
        _ => 1.0,
    };
    let boundary = if b == Bound::ReflectionCalibrated { Bound::Viscous } else { b };
    let mut p = point(&Model { beta, boundary, ..base }, n)?.0;
    p.boundary = b;
    Ok(p)
}

/// Runs the sweep. `progress` receives one line per point.
pub fn sweep(o: &Options, progress: &mut dyn FnMut(&Point)) -> Result<Vec<Point>, String> {
    let resolutions: &[f64] = if o.quick { &[10.0, 25.0, 50.0, 100.0, 200.0] } else { &[10.0, 20.0, 50.0, 100.0, 200.0, 400.0] };
    let safeties: &[f64] = if o.quick { &[0.3, DEFAULT_SAFETY] } else { &[0.1, 0.3, 0.5, 0.7, DEFAULT_SAFETY, 0.9] };
    let patterns: &[(&str, f64)] = if o.quick { &[("A", 1.0), ("B", 1.5)] } else { &[("A", 1.0), ("B", 1.5), ("B", 2.0), ("C", 1.5)] };
    let cases: &[&str] = &["bar", "plane"];
    let mut out = Vec::new();
    for &case in cases {
        for &(pattern, lambda) in patterns {
            for &n in resolutions {
                for &safety in safeties {
                    // The time-step sweep is done at one resolution, the
                    // resolution sweep at the default safety.
                    if safety != DEFAULT_SAFETY && n != 50.0 {
                        continue;
                    }
                    for b in bound_list().into_iter().filter(|b| case == "bar" || b.for_plane()) {
                        let p = measure(case, pattern, lambda, n, safety, b)?;
                        progress(&p);
                        out.push(p);
                    }
                }
            }
        }
    }
    // The verification scenes (scaled with --quick): every kind against
    // the scene's same-pack reference.
    out.extend(scenes::sweep(o.quick, progress)?);
    Ok(out)
}

/// Reflection against frequency for a broadband (Ricker, f0 = 4 Hz, about
/// 0-10 Hz) input: |DFT(reflected)| / |DFT(incident)| at each frequency.
pub fn broadband(bound: Bound) -> Result<Vec<(f64, f64)>, String> {
    let base = Model {
        case: "bar",
        pattern: "A",
        lambda: 1.0,
        t_pulse: 0.25,
        safety: DEFAULT_SAFETY,
        boundary: bound,
        beta: 1.0,
        wave: "ricker(0.5, 4 Hz)",
    };
    let beta = if bound == Bound::Calibrated { calibrate(&base, 500.0)? } else { 1.0 };
    let m = Model { beta, ..base };
    // n_lambda = 500 sets the bar length: 4 * 250 m = 1000 m.
    let (_, incident, reflected, dt) = point(&m, 500.0)?;
    let dft = |v: &[f64], f: f64| -> f64 {
        let (mut re, mut im) = (0.0, 0.0);
        for (k, x) in v.iter().enumerate() {
            let a = 2.0 * std::f64::consts::PI * f * k as f64 * dt;
            re += x * a.cos();
            im -= x * a.sin();
        }
        (re * re + im * im).sqrt()
    };
    Ok((1..=20).map(|i| 0.5 * i as f64).map(|f| (f, dft(&reflected, f) / dft(&incident, f).max(1e-30))).collect())
}
