//! Calibration on the true reflection (`demwave calibrate --criterion
//! reflection`): beta_p chosen so that a monitor's history matches that of
//! a reference in which the boundary is out of reach: the same scene with
//! the packs reaching the side extended by half the distance a P wave
//! travels in the run (the same pack: the pbrick tiling keeps its origin)
//! and the side fixed, so nothing returns in time. The reflection is the
//! signed largest difference at the monitor over the reference's peak;
//! beta follows the dashpot's reflection `R = (1 - beta k) / (1 + beta k)`
//! from the first run, then the secant, at most `runs` runs in all, all
//! on the reference's time step.

use crate::boundary::absorbing_layer::extend_packs;
use crate::boundary::fixed::FixedSpec;
use crate::diag::Diag;
use crate::plan::run::{RunError, RunOptions};
use crate::scene::{Scene, Side, TimeStep};

pub struct ReflectionRow {
    pub beta: f64,
    /// The reflected energy at the monitor over the incident's, square
    /// rooted (an amplitude ratio): what the calibration minimises.
    pub reflection: f64,
    /// The largest |v - v_ref| over the reference's peak.
    pub largest: f64,
    pub seconds: f64,
}

pub struct ReflectionCalibration {
    pub rows: Vec<ReflectionRow>,
    /// The reference's disks and the model's.
    pub reference_disks: usize,
    pub disks: usize,
    pub reference_seconds: f64,
}

impl ReflectionCalibration {
    /// The row with the smallest |reflection|.
    pub fn best(&self) -> &ReflectionRow {
        self.rows.iter().min_by(|a, b| a.reflection.abs().total_cmp(&b.reflection.abs())).expect("at least one run")
    }
}

/// The compiler a calibration is handed (`demwave::compile_unmeasured`:
/// the scene's callbacks as script stages), its speeds already measured.
pub type Compiler = dyn Fn(&Scene) -> Result<crate::plan::compile::Compiled, Diag>;

fn run(scene: &Scene, monitor: &str, compile: &Compiler) -> Result<(Vec<f64>, Vec<f64>, usize, f64), String> {
    let start = std::time::Instant::now();
    // The scenes here are resolved once, in `calibrate`: compiled as they are.
    let mut compiled = compile(scene).map_err(|d| placed(scene, d))?;
    let o = crate::plan::run::run_compiled(scene, &mut compiled, &RunOptions { out: None, quiet: true, ..Default::default() }).map_err(
        |e| match e {
            RunError::Input(d) => placed(scene, d),
            RunError::Failed(m) | RunError::Script(m) | RunError::Interrupted(m) => placed(scene, Diag::bare(m)),
        },
    )?;
    let v = o.recorder.column(monitor).ok_or_else(|| placed(scene, Diag::bare(format!("no monitor quantity `{monitor}`"))))?.to_vec();
    Ok((o.recorder.t.clone(), v, o.world.disks.len(), start.elapsed().as_secs_f64()))
}

/// The reference: `side` moved out of reach and fixed.
pub fn reference_scene(scene: &Scene, side: Side) -> Result<Scene, Diag> {
    let mut s = scene.clone();
    let k = s
        .boundaries
        .iter()
        .position(|b| b.side == side)
        .ok_or_else(|| Diag::bare(format!("the scene has no boundary on the {} side", side.name())))?;
    let cp = s.boundaries[k].cp;
    let reach = 0.5 * cp * s.run.duration * 1.05;
    let edge = crate::scene::side_edge(&s.packs, side);
    let span = s.boundaries[k].span;
    extend_packs(side, edge, reach, &mut s.packs, span)?;
    let b = &mut s.boundaries[k];
    (b.kind, b.input_n, b.input_s) = (Box::new(FixedSpec), None, None);
    (b.cp_measured, b.cs_measured) = (false, false);
    Ok(s)
}

/// An error of a calibration of `scene`: `file:line:col: message` (or
/// `file: message`), with the `--set` values its place comes from, and no
/// newline at the end (the calibrations' messages all carry the file).
fn placed(scene: &Scene, d: Diag) -> String {
    crate::lang::provenance::render(scene, d).trim_end().to_string()
}

/// The side's kind takes an input wave and a calibration of its betas
/// (viscous, viscous_spring).
pub fn takes_input(b: &crate::scene::Boundary) -> bool {
    crate::boundary::kind_named(b.kind.name()).is_some_and(|k| k.takes_input())
}

/// The error for a calibration of a side whose dashpots it cannot tune,
/// at the boundary's declaration (with the `--set` values its kind may come
/// from).
pub fn not_viscous(scene: &Scene, b: &crate::scene::Boundary) -> String {
    let d = Diag::at(
        b.kind_span,
        format!(
            "the {} boundary is {}: a calibration tunes the beta of a viscous or viscous_spring side's dashpots",
            b.side.name(),
            b.kind.name()
        ),
    )
    .with_help("give this side `kind = viscous` (or `viscous_spring`); where its kind is a param, `--set` that param to viscous");
    placed(scene, d)
}

/// Calibrates beta_p of the boundary on `side` on the reflection seen at
/// `monitor`, in at most `runs` runs of the bounded model.
pub fn calibrate(
    scene: &Scene,
    side: Side,
    monitor: &str,
    beta0: f64,
    runs: usize,
    compile: &Compiler,
) -> Result<ReflectionCalibration, String> {
    let k = scene
        .boundaries
        .iter()
        .position(|b| b.side == side)
        .ok_or_else(|| placed(scene, Diag::bare(format!("the scene has no boundary on the {} side", side.name()))))?;
    if !takes_input(&scene.boundaries[k]) {
        return Err(not_viscous(scene, &scene.boundaries[k]));
    }
    if scene.boundaries[k].has_input() {
        return Err(placed(scene, Diag::bare(format!("the {} boundary is an input boundary: calibrate it with the peak criterion (its reference would need the wave brought in another way)", side.name()))));
    }
    // The measured speeds once, for every run (the reference's too).
    let (resolved, _) = super::resolve(scene).map_err(|d| placed(scene, d))?;
    let reference = reference_scene(&resolved, side).map_err(|d| placed(scene, d))?;
    let (t_ref, v_ref, reference_disks, reference_seconds) = run(&reference, monitor, compile)?;
    let dt = t_ref.get(1).copied().unwrap_or(0.0) - t_ref.first().copied().unwrap_or(0.0);
    let peak = v_ref.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if peak.is_nan() || peak <= 0.0 {
        return Err(placed(scene, Diag::bare(format!("`{monitor}` does not move in the reference: choose a monitor the wave passes"))));
    }
    let incident: f64 = v_ref.iter().map(|v| v * v).sum();
    let mut rows: Vec<ReflectionRow> = Vec::new();
    let mut disks = 0;
    let mut measure = |beta: f64| -> Result<f64, String> {
        let mut s = resolved.clone();
        s.boundaries[k].beta_p = beta;
        s.run.dt = TimeStep::Fixed { dt, force: false };
        let (t, v, n, seconds) = run(&s, monitor, compile)?;
        disks = n;
        let m = t.len().min(t_ref.len());
        let reflected: f64 = (0..m).map(|i| (v[i] - v_ref[i]).powi(2)).sum();
        let largest = (0..m).map(|i| (v[i] - v_ref[i]).abs()).fold(0.0, f64::max);
        let r = (reflected / incident).sqrt();
        rows.push(ReflectionRow { beta, reflection: r, largest: largest / peak, seconds });
        Ok(r)
    };
    // Three runs around beta0, then the vertex of the parabola through
    // them in ln beta (the reflected amplitude is about linear in
    // ln beta near its zero, its energy a parabola), kept within a factor
    // 3 of beta0.
    let spread = 1.25f64;
    let mut pts: Vec<(f64, f64)> = Vec::new();
    for (n, beta) in [beta0, beta0 / spread, beta0 * spread].into_iter().enumerate() {
        if n < runs {
            let r = measure(beta)?;
            pts.push((beta.ln(), r * r));
        }
    }
    if runs >= 4 && pts.len() == 3 {
        let [(x0, y0), (x1, y1), (x2, y2)] = [pts[0], pts[1], pts[2]];
        let den = (x0 - x1) * (x0 - x2) * (x1 - x2);
        let a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / den;
        let b = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / den;
        let best = pts.iter().min_by(|p, q| p.1.total_cmp(&q.1)).unwrap().0;
        let vertex = if a > 0.0 { -b / (2.0 * a) } else { best + (best - x0).signum() * spread.ln() };
        let x = vertex.clamp(x0 - 3f64.ln(), x0 + 3f64.ln());
        measure(x.exp())?;
    }
    Ok(ReflectionCalibration { rows, reference_disks, disks, reference_seconds })
}

/// The runs as a table, and as `calibration.csv`'s text.
pub fn table(c: &ReflectionCalibration) -> (String, String) {
    let mut text = format!("{:>4} {:>14} {:>14} {:>14} {:>9}\n", "run", "beta", "reflection", "largest", "seconds");
    let mut rows = Vec::new();
    for (n, r) in c.rows.iter().enumerate() {
        text += &format!("{:>4} {:>14.8} {:>13.4}% {:>13.4}% {:>9.3}\n", n + 1, r.beta, 100.0 * r.reflection, 100.0 * r.largest, r.seconds);
        rows.push(vec![(n + 1).to_string(), r.beta.to_string(), r.reflection.to_string(), r.largest.to_string(), r.seconds.to_string()]);
    }
    let csv = crate::io::csv_text::table(&["run", "beta", "reflection", "largest", "seconds"], rows).expect("five fields a row");
    let best = c.best();
    text += &format!(
        "best: beta = {} (reflection {:.4} %, largest difference {:.4} % of the peak), in {} runs of {} disks; the reference ({} disks) took {:.2} s\n",
        best.beta,
        100.0 * best.reflection,
        100.0 * best.largest,
        c.rows.len(),
        c.disks,
        c.reference_disks,
        c.reference_seconds
    );
    (text, csv)
}
