//! The study's outputs: the CSV, the Pareto front, the recommended
//! resolutions, the markdown report and the plots.

use std::fmt::Write as _;
use std::path::Path;

use super::{bound_list, Bound, Point};
use crate::physics::timestep::DEFAULT_SAFETY;

impl Point {
    /// The figures in column order: full precision for the CSV, rounded
    /// for the markdown table.
    fn fields(&self, rounded: bool) -> [String; 12] {
        let f = |v: f64, digits: usize, exp: bool| match (rounded, exp) {
            (false, _) => format!("{v}"),
            (true, true) => format!("{v:.digits$e}"),
            (true, false) => format!("{v:.digits$}"),
        };
        [
            self.case.to_string(),
            self.pattern.to_string(),
            format!("{}", self.lambda),
            format!("{}", self.disks_per_wavelength),
            format!("{}", self.safety),
            self.boundary.name().to_string(),
            f(self.beta, 4, false),
            f(self.reflection_ratio, 3, true),
            f(self.arrival_error, 2, true),
            f(self.peak_error, 2, true),
            f(self.wall_seconds, 3, false),
            f(self.particle_steps, 3, true),
        ]
    }

    /// One progress line.
    pub fn line(&self) -> String {
        let [case, pattern, lambda, n, safety, boundary, beta, refl, arrival, peak, wall, _] = self.fields(true);
        format!("{case:<5} {pattern} lambda={lambda} n={n:<5} safety={safety} {boundary:<24} beta={beta} reflection={refl} arrival={arrival} peak={peak} wall={wall}s")
    }
}

const COLUMNS: &str =
    "case,pattern,lambda,disks_per_wavelength,safety,boundary,beta,reflection_ratio,arrival_error,peak_error,wall_seconds,particle_steps";

/// `study.csv` (labels such as "absorbing layer 1.5 wl, shifted" hold
/// commas: the `csv` crate quotes them).
pub fn csv(points: &[Point]) -> String {
    let header: Vec<&str> = COLUMNS.split(',').collect();
    crate::io::csv_text::table(&header, points.iter().map(|p| p.fields(false).to_vec())).expect("a point has a field a column")
}

/// `broadband.csv`: the reflection per frequency of each boundary.
pub fn broadband_csv(broadband: &[(Bound, Vec<(f64, f64)>)]) -> String {
    let rows = broadband.iter().flat_map(|(b, v)| v.iter().map(move |(f, r)| vec![b.name().to_string(), f.to_string(), r.to_string()]));
    crate::io::csv_text::table(&["boundary", "frequency_hz", "reflection"], rows).expect("three fields a row")
}

/// Points not beaten in both reflection and wall time by another point.
pub fn pareto(points: &[Point]) -> Vec<usize> {
    let mut front: Vec<usize> = (0..points.len())
        .filter(|&i| {
            !points.iter().enumerate().any(|(j, q)| {
                j != i
                    && q.wall_seconds <= points[i].wall_seconds
                    && q.reflection_ratio <= points[i].reflection_ratio
                    && (q.wall_seconds < points[i].wall_seconds || q.reflection_ratio < points[i].reflection_ratio)
            })
        })
        .collect();
    front.sort_by(|&a, &b| points[a].wall_seconds.total_cmp(&points[b].wall_seconds));
    front
}

/// The smallest resolution at which a boundary keeps the reflection below
/// `limit` (bar, default safety), per pattern.
pub fn recommended(points: &[Point], b: Bound, pattern: &str, lambda: f64, limit: f64) -> Option<f64> {
    let mut ns: Vec<&Point> = points
        .iter()
        .filter(|p| p.case == "bar" && p.boundary == b && p.pattern == pattern && p.lambda == lambda && p.safety == DEFAULT_SAFETY)
        .collect();
    ns.sort_by(|a, b| a.disks_per_wavelength.total_cmp(&b.disks_per_wavelength));
    // The smallest n from which every finer resolution also meets the limit.
    let mut best = None;
    for p in ns.iter().rev() {
        if p.reflection_ratio < limit {
            best = Some(p.disks_per_wavelength);
        } else {
            break;
        }
    }
    best
}

/// What the time-step safety factor changes at 50 disks per wavelength:
/// reflection and wall time at each safety against those at 0.8.
fn safety_section(s: &mut String, points: &[Point]) {
    let at = |p: &Point, safety: f64| {
        points.iter().find(|q| {
            q.case == p.case
                && q.pattern == p.pattern
                && q.lambda == p.lambda
                && q.boundary == p.boundary
                && q.disks_per_wavelength == p.disks_per_wavelength
                && q.safety == safety
        })
    };
    let _ = writeln!(s, "\n## Time-step safety factor (50 disks per wavelength), against the default 0.8\n");
    let _ = writeln!(s, "| case | pattern | lambda | boundary | safety | reflection | at 0.8 | particle-steps / those at 0.8 |\n|---|---|---|---|---|---|---|---|");
    for p in points.iter().filter(|p| p.safety != DEFAULT_SAFETY && p.disks_per_wavelength == 50.0) {
        if let Some(q) = at(p, DEFAULT_SAFETY) {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {:.3e} | {:.3e} | {:.2} |",
                p.case,
                p.pattern,
                p.lambda,
                p.boundary.name(),
                p.safety,
                p.reflection_ratio,
                q.reflection_ratio,
                p.particle_steps / q.particle_steps.max(1.0)
            );
        }
    }
    // The conclusion, from the rows above: how far a reflection moves
    // from its value at the default safety, and what that costs.
    let mut widest: Option<(f64, &Point)> = None;
    let (mut cost_lo, mut cost_hi) = (f64::INFINITY, 0.0f64);
    for p in points.iter().filter(|p| p.safety != DEFAULT_SAFETY && p.disks_per_wavelength == 50.0) {
        if let Some(q) = at(p, DEFAULT_SAFETY) {
            if q.reflection_ratio > 1e-3 {
                let change = (p.reflection_ratio / q.reflection_ratio - 1.0).abs();
                if widest.is_none_or(|(c, _)| change > c) {
                    widest = Some((change, p));
                }
            }
            let cost = p.particle_steps / q.particle_steps.max(1.0);
            cost_lo = cost_lo.min(cost);
            cost_hi = cost_hi.max(cost);
        }
    }
    if let Some((change, p)) = widest {
        let _ = writeln!(
            s,
            "\nOver these safety factors, a reflection above 1e-3 differs from its value at 0.8 by at most {:.1} % \
             ({} Pattern {} {}, safety {}), at {cost_lo:.2} to {cost_hi:.2} times the particle-steps. The safety factor is a fraction \
             of the model's critical step (docs/time_step.md).",
            100.0 * change,
            p.case,
            p.pattern,
            p.boundary.name(),
            p.safety
        );
    }
}

pub fn markdown(points: &[Point], broadband: &[(Bound, Vec<(f64, f64)>)], command: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Accuracy against cost\n\nGenerated by `{command}`; do not edit by hand.\n");
    let _ = writeln!(
        s,
        "Reflection ratio = peak of the reflected part of the history at 3/4 of the model (`bar`) or at the upper probe (`plane`) over the incident peak. \
         `bar`: the LF-RV bar, driven at the left, boundary at the right; the reflected part is `v_bounded - v_long`, where `v_long` comes from a bar twice as long \
         (nothing returns within the window), so dispersion at low resolution is not counted as reflection. \
         `plane`: a column, vertically incident P wave entering through the base (a viscous input boundary, or a rigid driven base for `fixed`), free top; \
         the base must absorb the wave reflected by the surface, and the reflected part is what passes the probe upwards again within one pulse length of \
         its expected return (a time window: a random pack's scattered coda in that window counts as reflection, so for Patterns B and C this is an upper bound). \
         Arrival error is against cp = sqrt((E_c + E_b) / rho), exact for Pattern A only. \
         The viscous-spring boundary (beta = 1, alpha_n = 2.5, L = the model's length, as in the paper's 1D test) reflects a pulse that carries a net \
         displacement by design: as the pulse passes, its spring stores K D u (u up to 0.5 M T) and pushes it back, about alpha_n lambda / (8 L) of the \
         incident peak (3.9 % at L = 4 wavelengths), whatever the resolution; it is the boundary for a near source and for the permanent drift a dashpot \
         leaves (docs/boundaries.md), not for a long pulse's far field. \
         `box`, `box_surface`, `box_lattice`, `lamb`, `tunnel`: the verification scenes (scripts/verify/point_source_box.dem, the same with \
         `--set surface=true`, and with `--set pattern=A`, a lattice that does not scatter; scripts/paper/lamb.dem, scripts/paper/tunnel.dem; scaled with --quick), each kind against the scene's own same-pack reference \
         (`--set reference=true`); the figure in the reflection column is the largest |v - v_ref| over the monitors (the box's ring, vx and vy together, \
         and under a free surface its two surface monitors too; Lamb's surface uy and vy each; the tunnel's P1, P2 and surface) \
         and the record, over the reference's peak there; `disks/wavelength` is the dominant wavelength's (Lamb: Rayleigh; the tunnel: shear).\n"
    );
    let mut columns: Vec<(&str, f64)> = Vec::new();
    for p in points.iter().filter(|p| p.case == "bar") {
        if !columns.iter().any(|c| c.0 == p.pattern && c.1 == p.lambda) {
            columns.push((p.pattern, p.lambda));
        }
    }
    let _ = writeln!(s, "## Recommended resolution (bar, safety 0.8): smallest disks per wavelength with reflection below 1 %\n");
    let head: Vec<String> =
        columns.iter().map(|(p, l)| if *p == "A" { "Pattern A".to_string() } else { format!("Pattern {p}, lambda {l}") }).collect();
    let _ = writeln!(s, "| boundary | {} |\n|---|{}", head.join(" | "), "---|".repeat(columns.len()));
    for b in bound_list() {
        let cells: Vec<String> = columns
            .iter()
            .map(|(p, l)| recommended(points, b, p, *l, 0.01).map(|n| format!("{n}")).unwrap_or_else(|| "not reached".into()))
            .collect();
        let _ = writeln!(s, "| {} | {} |", b.name(), cells.join(" | "));
    }
    safety_section(&mut s, points);
    let _ = writeln!(s, "\n## All points\n");
    let _ = writeln!(s, "| case | pattern | lambda | disks/wavelength | safety | boundary | beta | reflection | arrival err | peak err | wall s | particle-steps |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|");
    for p in points {
        let _ = writeln!(s, "| {} |", p.fields(true).join(" | "));
    }
    let front = pareto(points);
    let _ = writeln!(s, "\n## Pareto front (reflection against wall time)\n\n| wall s | reflection | point |\n|---|---|---|");
    for &i in &front {
        let p = &points[i];
        let _ = writeln!(
            s,
            "| {:.3} | {:.3e} | {} {} n={} safety={} {} |",
            p.wall_seconds,
            p.reflection_ratio,
            p.case,
            p.pattern,
            p.disks_per_wavelength,
            p.safety,
            p.boundary.name()
        );
    }
    scene_fronts(&mut s, points);
    cost_against_dashpots(&mut s, points);
    let _ = writeln!(s, "\n## Broadband input (Ricker, f0 = 4 Hz): reflection against frequency\n");
    let mut header = String::from("| f (Hz) |");
    let mut rule = String::from("|---|");
    for (b, _) in broadband {
        header.push_str(&format!(" {} |", b.name()));
        rule.push_str("---|");
    }
    let _ = writeln!(s, "{header}\n{rule}");
    if let Some((_, first)) = broadband.first() {
        for (k, (f, _)) in first.iter().enumerate() {
            let mut row = format!("| {f} |");
            for (_, v) in broadband {
                row.push_str(&format!(" {:.3e} |", v[k].1));
            }
            let _ = writeln!(s, "{row}");
        }
    }
    s
}

/// Each verification scene's own Pareto front (its figure against wall
/// time over its kinds): the global front is all bars, faster and more
/// accurate than any scene.
fn scene_fronts(s: &mut String, points: &[Point]) {
    let _ = writeln!(
        s,
        "\n## Each scene's Pareto front (its figure against wall time)\n\n| case | wall s | figure | boundary |\n|---|---|---|---|"
    );
    for case in super::scenes::names() {
        let scene: Vec<Point> = points.iter().filter(|p| p.case == case).cloned().collect();
        for i in pareto(&scene) {
            let p = &scene[i];
            let _ = writeln!(s, "| {case} | {:.3} | {:.3e} | {} |", p.wall_seconds, p.reflection_ratio, p.boundary.name());
        }
    }
}

/// Each verification kind's wall time and particle-steps over those of
/// its scene's dashpots (the measured ones where the scene has them).
fn cost_against_dashpots(s: &mut String, points: &[Point]) {
    let _ = writeln!(
        s,
        "\n## What each boundary costs against the scene's dashpots\n\n\
         Wall time (the faster of two runs of each kind, timed one after the other) and particle-steps over the dashpot model's (measured speeds \
         where the scene takes them, else beta 1). On this shared 2-core machine a ratio still moves by a tenth or more from one spell to another.\n\n\
         | case | boundary | wall s | time / dashpots' | particle-steps / dashpots' | figure |\n|---|---|---|---|---|---|"
    );
    for case in super::scenes::names() {
        let scene: Vec<&Point> = points.iter().filter(|p| p.case == case).collect();
        let base = [Bound::Measured, Bound::Viscous].iter().find_map(|b| scene.iter().find(|p| p.boundary == *b));
        let Some(base) = base else { continue };
        for p in &scene {
            let _ = writeln!(
                s,
                "| {case} | {} | {:.3} | {:.2} | {:.2} | {:.3e} |",
                p.boundary.name(),
                p.wall_seconds,
                p.wall_seconds / base.wall_seconds,
                p.particle_steps / base.particle_steps,
                p.reflection_ratio
            );
        }
    }
}

/// Writes study.csv, broadband.csv, the plots and the markdown report.
pub fn write_all(points: &[Point], broadband: &[(Bound, Vec<(f64, f64)>)], dir: &Path, doc: &Path, command: &str) -> Result<(), String> {
    use crate::io::plot::{line_plot, Axes, Series};
    use plotters::style::RGBColor;
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    crate::io::commit::write_atomic(&dir.join("study.csv"), &csv(points))?;
    crate::io::commit::write_atomic(&dir.join("broadband.csv"), &broadband_csv(broadband))?;
    let colors = [RGBColor(30, 30, 30), RGBColor(200, 30, 30), RGBColor(30, 120, 200), RGBColor(30, 160, 60), RGBColor(150, 60, 170)];
    // Reflection against disks per wavelength (log-log), bar, Pattern A:
    // fixed, viscous, calibrated, consistent mass, a layer one wavelength wide.
    let plotted = [Bound::Fixed, Bound::Viscous, Bound::Calibrated, Bound::ConsistentMass, Bound::Layer(2)];
    let per_bound: Vec<Vec<(f64, f64)>> = plotted
        .iter()
        .map(|&b| {
            points
                .iter()
                .filter(|p| p.case == "bar" && p.pattern == "A" && p.boundary == b && p.safety == DEFAULT_SAFETY)
                .map(|p| (p.disks_per_wavelength, p.reflection_ratio.max(1e-6)))
                .collect()
        })
        .collect();
    let series: Vec<Series> = per_bound
        .iter()
        .zip(colors)
        .zip(plotted)
        .map(|((p, c), b)| Series { points: p, color: c, markers: true, label: b.name() })
        .collect();
    let reflection = "reflected / incident peak (-)";
    let axes = Axes {
        x_log: true,
        y_log: true,
        ..Axes::new("Reflection against resolution: bar, Pattern A", "resolution (disks per wavelength)", reflection)
    };
    line_plot(&dir.join("reflection_vs_resolution.png"), &axes, &series)?;
    // Error against wall time, Pareto front as a line.
    let all: Vec<(f64, f64)> = points.iter().map(|p| (p.wall_seconds.max(1e-4), p.reflection_ratio.max(1e-6))).collect();
    let front: Vec<(f64, f64)> = pareto(points).iter().map(|&i| all[i]).collect();
    let cloud: Vec<Series> = all
        .iter()
        .map(|p| Series { points: std::slice::from_ref(p), color: RGBColor(120, 120, 120), markers: true, label: "every run" })
        .collect();
    let mut s2 = cloud;
    s2.push(Series { points: &front, color: RGBColor(200, 30, 30), markers: true, label: "Pareto front" });
    let axes =
        Axes { x_log: true, y_log: true, ..Axes::new("Reflection against cost: every run of the study", "wall time (s)", reflection) };
    line_plot(&dir.join("error_vs_cost.png"), &axes, &s2)?;
    if let Some(parent) = doc.parent() {
        std::fs::create_dir_all(parent).map_err(|e| e.to_string())?;
    }
    crate::io::commit::write_atomic(doc, &markdown(points, broadband, command))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(case: &'static str, boundary: Bound, figure: f64, wall: f64) -> Point {
        Point {
            case,
            pattern: "B",
            lambda: 1.5,
            disks_per_wavelength: 30.0,
            safety: 0.8,
            boundary,
            beta: 1.0,
            reflection_ratio: figure,
            arrival_error: 0.0,
            peak_error: 0.0,
            wall_seconds: wall,
            particle_steps: 1e6 * wall,
        }
    }

    #[test]
    fn each_kind_s_cost_is_given_against_its_own_scene_s_dashpots() {
        let points = [
            point("box", Bound::Viscous, 0.5, 1.0),
            point("box", Bound::Measured, 0.3, 2.0),
            point("box", Bound::Layer(2), 0.15, 4.2),
            point("lamb", Bound::Viscous, 0.2, 3.0),
            point("lamb", Bound::Layer(2), 0.1, 4.5),
        ];
        let mut s = String::new();
        cost_against_dashpots(&mut s, &points);
        // The box against its measured dashpots, Lamb (which has none) against beta 1.
        assert!(s.contains("| box | absorbing layer 1 wl | 4.200 | 2.10 | 2.10 | 1.500e-1 |"), "{s}");
        assert!(s.contains("| box | viscous beta=1 | 1.000 | 0.50 |"), "{s}");
        assert!(s.contains("| lamb | absorbing layer 1 wl | 4.500 | 1.50 |"), "{s}");
    }

    #[test]
    fn each_scene_has_its_own_front_without_the_points_it_dominates() {
        let points = [
            point("bar", Bound::Viscous, 1e-4, 0.01),
            point("box", Bound::Viscous, 0.3, 2.0),
            point("box", Bound::Fixed, 1.8, 2.5),
            point("box", Bound::Layer(2), 0.15, 3.5),
            point("tunnel", Bound::FreeField, 0.025, 7.7),
        ];
        let mut s = String::new();
        scene_fronts(&mut s, &points);
        assert!(
            s.contains("| box | 2.000 | 3.000e-1 | viscous beta=1 |") && s.contains("| box | 3.500 | 1.500e-1 | absorbing layer 1 wl |")
        );
        assert!(!s.contains("fixed"), "a dominated point: {s}");
        assert!(s.contains("| tunnel | 7.700 |") && !s.contains("| bar"), "{s}");
    }
}
