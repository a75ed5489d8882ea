//! `demwave study lateral`: side boundaries under a vertically incident SV
//! pulse, the case the free-field boundary is for (it cannot stand at a
//! bar's end or a column's base, so the accuracy study's sweep has no
//! place for it). A bonded lattice ground with a cavity
//! (`scripts/examples/free_field_cavity.dem`), its sides fixed, viscous or
//! free field, against the same ground three times as wide, at several
//! resolutions; and the plane wave alone (no cavity), where a side disk
//! should move exactly as the centre does.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use super::at_time;
use crate::io::record::Recorder;
use crate::plan::run::RunOptions;
use crate::run;

const SCENE: &str = include_str!("../../scripts/examples/free_field_cavity.dem");
/// The lattice's shear-wave speed (the scene's `cs`) and disk radius.
const CS: f64 = 707.0;
const RADIUS: f64 = 0.25;
pub const SIDES: [&str; 3] = ["fixed", "viscous", "free_field"];
const MONITORS: [&str; 4] = ["P1.vx", "P2.vx", "surface.vx", "surface_off.vx"];

#[derive(Clone, Debug)]
pub struct LateralPoint {
    pub sides: &'static str,
    pub disks_per_wavelength: f64,
    /// Model width, m (the height stays 40 m).
    pub width: f64,
    /// With the cavity: the largest |v - v_reference| at the four monitors
    /// (beside and above the cavity, at the surface above it and 10 m off),
    /// over the reference's peak there.
    pub deviation: f64,
    /// Plane wave: |v_side - v_centre| at the surface over the peak.
    pub side_against_centre: f64,
    pub wall_seconds: f64,
    pub particle_steps: f64,
}

struct Run {
    recorder: Recorder,
    wall: f64,
    particle_steps: f64,
}

fn run_with(sets: &[String]) -> Result<Run, String> {
    let scene = crate::check_scene("scripts/examples/free_field_cavity.dem", SCENE, sets)?;
    let start = Instant::now();
    let o = run(&scene, &RunOptions { out: None, quiet: true, ..Default::default() }).map_err(|e| format!("{e:?}"))?;
    let steps = o.summary["particles"].as_f64().unwrap_or(0.0) * o.summary["steps"].as_f64().unwrap_or(0.0);
    Ok(Run { recorder: o.recorder, wall: start.elapsed().as_secs_f64(), particle_steps: steps })
}

fn column<'a>(r: &'a Recorder, name: &str) -> Result<&'a [f64], String> {
    r.column(name).ok_or_else(|| format!("no history `{name}`"))
}

fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

/// Largest |other - reference| of `name` inside the reference's time span
/// (interpolated: the time steps differ), over the reference's peak.
fn deviation(reference: &Recorder, other: &Recorder, name: &str) -> Result<f64, String> {
    let (rt, rv) = (&reference.t, column(reference, name)?);
    let (t0, t1) = (rt.first().copied().unwrap_or(0.0), rt.last().copied().unwrap_or(0.0));
    let worst = other
        .t
        .iter()
        .zip(column(other, name)?)
        .filter(|(t, _)| **t >= t0 && **t <= t1)
        .map(|(t, v)| (at_time(rt, rv, *t) - v).abs())
        .fold(0.0f64, f64::max);
    Ok(worst / peak(rv).max(1e-30))
}

/// One point: `sides` on a ground `width` wide at `n` disks per
/// wavelength, against `reference` (the same pulse, 120 m wide).
fn point(reference: &Recorder, n: f64, width: f64, sides: &'static str) -> Result<LateralPoint, String> {
    let sets = [format!("T={}", n * 2.0 * RADIUS / CS), format!("width={width}"), format!("sides={sides}")];
    let bounded = run_with(&sets)?;
    let mut worst = 0.0f64;
    for m in MONITORS {
        worst = worst.max(deviation(reference, &bounded.recorder, m)?);
    }
    let plane = run_with(&[sets[0].clone(), sets[1].clone(), sets[2].clone(), "hole_r=0.01".into()])?;
    let (edge, centre) = (column(&plane.recorder, "edge_surface.vx")?, column(&plane.recorder, "surface.vx")?);
    let apart = edge.iter().zip(centre).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / peak(centre).max(1e-30);
    Ok(LateralPoint {
        sides,
        disks_per_wavelength: n,
        width,
        deviation: worst,
        side_against_centre: apart,
        wall_seconds: bounded.wall,
        particle_steps: bounded.particle_steps,
    })
}

/// One point of the sweep with its own reference run.
pub fn measure(n: f64, width: f64, sides: &'static str) -> Result<LateralPoint, String> {
    let reference = run_with(&[format!("T={}", n * 2.0 * RADIUS / CS), "width=120".into()])?.recorder;
    point(&reference, n, width, sides)
}

/// The sweep: each side boundary at 20 and 50 disks per wavelength (and
/// 141, the example's own T = 0.1 s, unless `quick`) on the 40 m ground;
/// then, at 50, the viscous and free-field sides on wider grounds.
pub fn sweep(quick: bool, progress: &mut dyn FnMut(&LateralPoint)) -> Result<Vec<LateralPoint>, String> {
    let resolutions: &[f64] = if quick { &[20.0, 50.0] } else { &[20.0, 50.0, 141.4] };
    let widths: &[f64] = if quick { &[80.0] } else { &[60.0, 80.0] };
    let mut out = Vec::new();
    let mut push = |p: LateralPoint| {
        progress(&p);
        out.push(p);
    };
    for &n in resolutions {
        let reference = run_with(&[format!("T={}", n * 2.0 * RADIUS / CS), "width=120".into()])?.recorder;
        for sides in SIDES {
            push(point(&reference, n, 40.0, sides)?);
        }
        if n == 50.0 {
            for &w in widths {
                for sides in ["viscous", "free_field"] {
                    push(point(&reference, n, w, sides)?);
                }
            }
        }
    }
    Ok(out)
}

impl LateralPoint {
    pub fn line(&self) -> String {
        format!(
            "n={:<6} width={:<4} sides={:<10} deviation={:.3e} side-vs-centre={:.3e} wall={:.3}s",
            self.disks_per_wavelength, self.width, self.sides, self.deviation, self.side_against_centre, self.wall_seconds
        )
    }
}

pub fn csv(points: &[LateralPoint]) -> String {
    let header = ["disks_per_wavelength", "width", "sides", "deviation", "side_against_centre", "wall_seconds", "particle_steps"];
    let rows = points.iter().map(|p| {
        [p.disks_per_wavelength, p.width]
            .iter()
            .map(f64::to_string)
            .chain(std::iter::once(p.sides.to_string()))
            .chain([p.deviation, p.side_against_centre, p.wall_seconds, p.particle_steps].iter().map(f64::to_string))
            .collect()
    });
    crate::io::csv_text::table(&header, rows).expect("a point has a field a column")
}

pub fn markdown(points: &[LateralPoint], command: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Side boundaries under a vertically incident SV pulse\n\nGenerated by `{command}`; do not edit by hand.\n");
    let _ = writeln!(
        s,
        "The ground of `scripts/examples/free_field_cavity.dem`: a bonded Pattern A lattice 40 m x 40 m (6 400 disks), a cavity of radius 4 m \
         at its centre, an SV raised-cosine pulse entering through a viscous input base (cs = 707 m/s, the lattice's measured shear speed), \
         free surface, 0.2 s. Disks per wavelength = cs T / (2 r), set by the pulse duration T. \
         **deviation**: the largest |v - v_ref| at four monitors (beside and above the cavity, at the surface above it and 10 m off), over the \
         reference's peak there, where the reference is the same ground 120 m wide (its sides too far to matter within the window). \
         **side vs centre**: the same scene without the cavity (a plane wave): the largest |v_side - v_centre| at the surface over the peak; \
         a side boundary that lets the ground beyond it move as the interior does gives 0. Wall seconds are the bounded model's alone \
         (the free-field column, 3 lattice columns, included).\n"
    );
    let _ = writeln!(
        s,
        "| disks/wavelength | width m | sides | deviation | side vs centre (plane wave) | wall s | particle-steps |\n|---|---|---|---|---|---|---|"
    );
    for p in points {
        let _ = writeln!(
            s,
            "| {:.0} | {} | {} | {:.3e} | {:.3e} | {:.3} | {:.3e} |",
            p.disks_per_wavelength, p.width, p.sides, p.deviation, p.side_against_centre, p.wall_seconds, p.particle_steps
        );
    }
    let _ = writeln!(s, "{}", conclusions(points));
    s
}

pub fn write_all(points: &[LateralPoint], dir: &Path, doc: &Path, command: &str) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    crate::io::commit::write_atomic(&dir.join("lateral.csv"), &csv(points))?;
    if let Some(parent) = doc.parent() {
        std::fs::create_dir_all(parent).map_err(|e| e.to_string())?;
    }
    crate::io::commit::write_atomic(doc, &markdown(points, command))
}

/// What the rows say, computed from them: each kind of side's deviation
/// over the resolutions and widths, the free-field sides' side against
/// centre, and what width buys.
fn conclusions(points: &[LateralPoint]) -> String {
    let mut out = String::from("\n");
    let range = |v: &mut dyn Iterator<Item = f64>| v.fold((f64::INFINITY, 0.0f64), |(lo, hi), x| (lo.min(x), hi.max(x)));
    for kind in SIDES.into_iter().filter(|k| points.iter().any(|p| p.sides == *k)) {
        let (lo, hi) = range(&mut points.iter().filter(|p| p.sides == kind).map(|p| p.deviation));
        let _ = write!(out, "{kind} sides: deviation {:.1} % to {:.1} % of the reference's peak over these rows. ", 100.0 * lo, 100.0 * hi);
    }
    let ff: Vec<&LateralPoint> = points.iter().filter(|p| p.sides == "free_field").collect();
    if !ff.is_empty() {
        let (_, side) = range(&mut ff.iter().map(|p| p.side_against_centre));
        let _ = write!(out, "Free-field sides follow the interior: side against centre at most {side:.1e} of the peak. ");
        // Width at one resolution: the narrowest against the widest.
        // The resolution with the most widths.
        let widths_at = |n: f64| ff.iter().filter(|p| p.disks_per_wavelength == n).count();
        let n = ff.iter().map(|p| p.disks_per_wavelength).max_by_key(|&n| widths_at(n)).unwrap_or(0.0);
        let mut at_n: Vec<&&LateralPoint> = ff.iter().filter(|p| p.disks_per_wavelength == n).collect();
        at_n.sort_by(|a, b| a.width.total_cmp(&b.width));
        if let (Some(a), Some(b)) = (at_n.first(), at_n.last()) {
            if b.width > a.width {
                let _ = write!(
                    out,
                    "At {n} disks per wavelength, a {} m ground gives {:.2} times the deviation of a {} m ground at {:.2} times its particle-steps.",
                    b.width,
                    b.deviation / a.deviation.max(1e-30),
                    a.width,
                    b.particle_steps / a.particle_steps.max(1.0)
                );
            }
        }
    }
    out
}
