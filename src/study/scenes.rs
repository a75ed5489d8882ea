//! The accuracy study's verification scenes: the point-source box, Lamb's
//! problem and the tunnel, each with every boundary kind it takes against
//! its own same-pack reference (`reference = true`), with the wall time.
//! The figure is the largest |v - v_ref| over the listed monitors and the
//! record, each monitor over the reference's peak there (the reference
//! interpolated to the run's times where its time step differs).

use std::time::Instant;

use super::{Bound, Point};
use crate::io::record::Recorder;
use crate::physics::timestep::DEFAULT_SAFETY;
use crate::plan::run::RunOptions;

pub const BOX: &str = include_str!("../../scripts/verify/point_source_box.dem");
const LAMB: &str = include_str!("../../scripts/paper/lamb.dem");
const TUNNEL: &str = include_str!("../../scripts/paper/tunnel.dem");

struct Case {
    name: &'static str,
    text: &'static str,
    pattern: &'static str,
    lambda: f64,
    disks_per_wavelength: f64,
    /// The size: scaled (`--quick`) or full.
    sets: Vec<String>,
    /// Each boundary and the sets that select it.
    kinds: Vec<(Bound, Vec<String>)>,
    /// Monitors and the quantities compared, each entry over its own peak
    /// (the box's ring: vx and vy together).
    monitors: Vec<(String, &'static [&'static str])>,
}

fn sets(items: &[&str]) -> Vec<String> {
    items.iter().map(|s| s.to_string()).collect()
}

fn cases(quick: bool) -> Vec<Case> {
    let rings: Vec<(String, &'static [&'static str])> = (0..16).map(|k| (format!("ring{k}"), &["vx", "vy"][..])).collect();
    let surface_rings =
        rings.iter().cloned().chain(["surface_left", "surface_right"].map(|m| (m.to_string(), &["vx", "vy"][..]))).collect();
    // Lamb: the layers without a shift are 200 T m a wavelength (the
    // lattice's Rayleigh speed is 186 m/s, 0.873 of its 213 m/s shear
    // speed); the shifted one is the scene's default, 1.5 Rayleigh
    // wavelengths. The tunnel's shear wavelength is 650 T m.
    let (lamb_t, tunnel_t) = if quick { (0.1, 0.05) } else { (0.5, 0.5) };
    let lamb_layer = |h: f64| sets(&["far=absorbing_layer", &format!("layer={}", h * 200.0 * lamb_t), "shift=0", "closure=viscous"]);
    // The point-source box's cases: `extra` sets on the box (scaled to
    // half = 15 m, then also `quick_extra`), its dashpot kinds, then
    // layers 0.5, 1 and 2 wavelengths wide.
    type Kinds = Vec<(Bound, Vec<String>)>;
    let box_case =
        |name: &'static str, pattern: &'static str, lambda: f64, [extra, quick_extra]: [&[&str]; 2], dashpots: Kinds, monitors| {
            let size: &[&str] = if quick { &["half=15"] } else { &[] };
            let sizes = [size, extra, if quick { quick_extra } else { &[] }].concat();
            let layers =
                [(Bound::Layer(1), "layer=0.5"), (Bound::Layer(2), "layer=1"), (Bound::Layer(4), "layer=2")].map(|(b, s)| (b, sets(&[s])));
            let kinds = dashpots.into_iter().chain(layers).collect();
            Case { name, text: BOX, pattern, lambda, disks_per_wavelength: 30.0, sets: sets(&sizes), kinds, monitors }
        };
    let viscous = || (Bound::Viscous, sets(&["sides=viscous", "eq11=true"]));
    let measured = || (Bound::Measured, sets(&["sides=viscous"]));
    vec![
        box_case(
            "box",
            "B",
            1.5,
            [&[], &[]],
            vec![
                (Bound::Fixed, sets(&["sides=fixed"])),
                viscous(),
                measured(),
                (Bound::ConsistentMass, sets(&["sides=viscous", "consistent=true"])),
                (Bound::ViscousSpring, sets(&["sides=viscous_spring"])),
            ],
            rings.clone(),
        ),
        // The same box under a free surface: the layers (or dashpots) on
        // three sides, and the Rayleigh wave meeting two of them.
        box_case("box_surface", "B", 1.5, [&["surface=true"], &[]], vec![measured()], surface_rings),
        // The same box on a square lattice of the pack's mean disks, which
        // does not scatter: what the boundaries do where the reference's
        // record holds only waves that crossed the model. Scaled, the
        // record stops at 5 half / cp, before the reference's sides can
        // reach the ring (the lattice's P wave runs at eq. 11's cp).
        box_case("box_lattice", "A", 1.0, [&["pattern=A"], &["duration=0.075"]], vec![viscous(), measured()], rings),
        Case {
            name: "lamb",
            text: LAMB,
            pattern: "A",
            lambda: 1.0,
            disks_per_wavelength: 200.0 * lamb_t / 0.5,
            sets: if quick { sets(&["size=25", "T=0.1", "monitor_x=5", "duration=0.45"]) } else { Vec::new() },
            kinds: vec![
                (Bound::Fixed, sets(&["far=fixed"])),
                (Bound::Viscous, sets(&["far=viscous"])),
                (Bound::ViscousSpring, sets(&["far=viscous_spring"])),
                (Bound::Layer(1), lamb_layer(0.5)),
                (Bound::Layer(2), lamb_layer(1.0)),
                (Bound::ShiftedLayer, sets(&["far=absorbing_layer"])),
            ],
            monitors: vec![("surface".into(), &["uy"][..]), ("surface".into(), &["vy"][..])],
        },
        Case {
            name: "tunnel",
            text: TUNNEL,
            pattern: "C",
            lambda: 1.5,
            disks_per_wavelength: 650.0 * tunnel_t,
            sets: if quick { sets(&["width=60", "height=60", "tunnel_r=5", "T=0.05", "duration=0.15"]) } else { Vec::new() },
            kinds: vec![
                (Bound::FreeField, sets(&["sides=free_field"])),
                (Bound::Viscous, sets(&["sides=viscous"])),
                (Bound::Layer(2), vec!["closure=viscous".to_string(), format!("layer={}", 650.0 * tunnel_t)]),
                (Bound::FreeFieldLayer, Vec::new()),
            ],
            monitors: ["P1", "P2", "free_surface"].iter().map(|m| (m.to_string(), &["vx"][..])).collect(),
        },
    ]
}

/// The verification scenes' names, in the study's order.
pub fn names() -> Vec<&'static str> {
    cases(false).into_iter().map(|c| c.name).collect()
}

fn run(case: &Case, extra: &[String]) -> Result<(Recorder, f64, f64), String> {
    let scene = crate::check_scene(&format!("{}.dem", case.name), case.text, case.sets.iter().chain(extra))?;
    let start = Instant::now();
    let o = crate::run(&scene, &RunOptions { out: None, quiet: true, ..Default::default() }).map_err(|e| format!("{e:?}"))?;
    let steps = o.summary["particles"].as_f64().unwrap_or(0.0) * o.summary["steps"].as_f64().unwrap_or(0.0);
    Ok((o.recorder, start.elapsed().as_secs_f64(), steps))
}

/// The figure of `run` against `reference` over the case's monitors.
fn figure(case: &Case, run: &Recorder, reference: &Recorder) -> f64 {
    let mut worst = 0.0f64;
    for (monitor, quantities) in &case.monitors {
        let (mut peak, mut dev) = (0.0f64, 0.0f64);
        for q in *quantities {
            let name = format!("{monitor}.{q}");
            let (Some(a), Some(b)) = (run.column(&name), reference.column(&name)) else { continue };
            peak = b.iter().fold(peak, |m, v| m.max(v.abs()));
            let last = *reference.t.last().unwrap_or(&0.0);
            for (k, &t) in run.t.iter().enumerate().filter(|(_, &t)| t <= last) {
                dev = dev.max((a[k] - super::at_time(&reference.t, b, t)).abs());
            }
        }
        if peak > 0.0 {
            worst = worst.max(dev / peak);
        }
    }
    worst
}

/// Every case's points: each boundary's figure and wall time.
pub fn sweep(quick: bool, progress: &mut dyn FnMut(&Point)) -> Result<Vec<Point>, String> {
    let mut out = Vec::new();
    for case in cases(quick) {
        let (reference, _, _) = run(&case, &sets(&["reference=true"]))?;
        let mut points = Vec::new();
        for (bound, extra) in &case.kinds {
            let (r, wall, steps) = run(&case, extra)?;
            points.push(Point {
                case: case.name,
                pattern: case.pattern,
                lambda: case.lambda,
                disks_per_wavelength: case.disks_per_wavelength,
                safety: DEFAULT_SAFETY,
                boundary: *bound,
                beta: 1.0,
                reflection_ratio: figure(&case, &r, &reference),
                arrival_error: 0.0,
                peak_error: 0.0,
                wall_seconds: wall,
                particle_steps: steps,
            });
        }
        // The kinds are timed again, in the same order, and each keeps its
        // faster time: on this shared machine one run's time strays by a
        // tenth or more, and the costs are read against each other.
        if !quick {
            for (p, (_, extra)) in points.iter_mut().zip(&case.kinds) {
                let (_, wall, _) = run(&case, extra)?;
                p.wall_seconds = p.wall_seconds.min(wall);
            }
        }
        for p in points {
            progress(&p);
            out.push(p);
        }
    }
    Ok(out)
}
