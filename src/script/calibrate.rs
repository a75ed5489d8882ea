//! `demwave calibrate`: a thin command over the stdlib's ratio iteration.

use std::path::{Path, PathBuf};
use std::rc::Rc;

use rhai::{Dynamic, Map, Scope};

use super::engine::EngineOptions;
use super::errors::render_eval_error;
use super::full_engine::new_engine;
use super::sandbox::Guard;
use crate::scene::{MonitorTarget, Scene, Selector, Side};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// The paper's: beta <- beta * r.
    Ratio,
    /// One-shot estimate, then secant.
    Secant,
}

/// Which dashpot a calibration tunes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Component {
    /// beta_p, against a normal input (`input`).
    Normal,
    /// beta_s, against a shear input (`input_s`).
    Shear,
}

pub struct Request {
    pub scene: PathBuf,
    pub sets: Vec<(String, String)>,
    pub side: Side,
    pub component: Component,
    pub monitor: String,
    pub eps: f64,
    pub method: Method,
    pub beta0: f64,
    pub max_iter: i64,
    pub m_in: Option<f64>,
    pub out: PathBuf,
}

#[derive(Clone, Debug)]
pub struct Row {
    pub iteration: i64,
    pub beta: f64,
    pub m_out: f64,
    pub m_in: f64,
    pub ratio: f64,
    pub seconds: f64,
}

pub struct Calibration {
    pub rows: Vec<Row>,
    pub param: String,
    pub converged: bool,
    pub input: bool,
}

/// Peak of |wave| over the run, sampled finely.
fn wave_peak(scene: &Scene, w: usize) -> f64 {
    let n = 20000;
    (0..=n).map(|k| scene.waves[w].value(scene.run.duration * k as f64 / n as f64).abs()).fold(0.0, f64::max)
}

/// Refuses a monitor that is not on the calibrated side: the ratio
/// compares the side's own disk with the input, and a disk elsewhere sees
/// the wave after the ground has changed it (a layer, a cavity, spreading).
fn monitor_on_side(scene: &Scene, side: Side, name: &str) -> Result<(), String> {
    let monitor = name.split('.').next().unwrap_or(name);
    let Some(m) = scene.monitors.iter().find(|m| m.name == monitor) else { return Ok(()) };
    let axis = side.normal_axis();
    let outward = side.normal()[axis] > 0.0;
    let edge = scene.packs.iter().map(|p| if outward { p.region[axis + 2] } else { p.region[axis] });
    let edge = if outward { edge.fold(f64::NEG_INFINITY, f64::max) } else { edge.fold(f64::INFINITY, f64::min) };
    let reach = scene
        .packs
        .iter()
        .map(|p| 2.0 * if p.pattern == crate::scene::Pattern::A { p.radius } else { p.r_min * p.lambda })
        .fold(0.0, f64::max);
    let on_side = match &m.target {
        MonitorTarget::Point(p) => (p[axis] - edge).abs() <= reach,
        MonitorTarget::Group(g) => matches!(&scene.groups[*g].selector, Selector::Side(s) if *s == side),
        _ => false,
    };
    if on_side {
        Ok(())
    } else {
        Err(format!(
            "{}: monitor `{monitor}` is not on the {} side (a point within a disk diameter, {reach:.4} m, of the side's edge, or the side's group): the calibration compares the side's own disk with the input",
            scene.path,
            side.name()
        ))
    }
}

/// Errors are bad input (exit 2) unless a run failed.
pub fn calibrate(req: &Request) -> Result<Calibration, String> {
    let scene = crate::lang::load(&req.scene, &req.sets, crate::boundary::READERS)
        .map_err(|(d, text)| d.render(&req.scene.to_string_lossy(), &text))?;
    let side = req.side.name();
    let b = scene
        .boundaries
        .iter()
        .find(|b| b.side == req.side)
        .ok_or_else(|| format!("{}: the scene has no boundary on the {side} side", scene.path))?;
    // A viscous-spring boundary's dashpots take the same beta_p.
    if !crate::measure::reflection::takes_input(b) {
        return Err(crate::measure::reflection::not_viscous(&scene, b));
    }
    let (beta, param, input_wave) = match req.component {
        Component::Normal => ("beta_p", b.beta_p_param.clone(), b.input_n),
        Component::Shear => ("beta_s", b.beta_s_param.clone(), b.input_s),
    };
    let param = param.ok_or_else(|| {
        format!("{}: the {side} boundary's {beta} is not written as a param (write `{beta} = NAME` with `param NAME = ...`)", scene.path)
    })?;
    let input = input_wave.is_some();
    monitor_on_side(&scene, req.side, &req.monitor)?;
    let names: Vec<String> = scene.monitors.iter().flat_map(|m| m.record.iter().map(move |q| format!("{}.{}", m.name, q.name()))).collect();
    if !names.contains(&req.monitor) {
        let hint = crate::diag::closest(&req.monitor, names.iter().map(|s| s.as_str()))
            .map(|c| format!("; did you mean `{c}`?"))
            .unwrap_or_default();
        return Err(format!("{}: no monitor quantity `{}`{hint}", scene.path, req.monitor));
    }
    let m_in = match req.m_in {
        Some(m) => m,
        None => {
            let waves: Vec<usize> = if input {
                input_wave.into_iter().collect()
            } else {
                scene
                    .drives
                    .iter()
                    .filter(|d| d.kind == crate::scene::DriveKind::Velocity)
                    .flat_map(|d| d.waves.iter().flatten().copied())
                    .chain(scene.boundaries.iter().filter_map(|o| if req.component == Component::Shear { o.input_s } else { o.input_n }))
                    .collect()
            };
            let m = waves.iter().map(|&w| wave_peak(&scene, w)).fold(0.0, f64::max);
            if m <= 0.0 {
                return Err(format!("{}: cannot tell the input peak M_in from the scene; give --m-in", scene.path));
            }
            m
        }
    };
    let guard = Guard::new(f64::INFINITY);
    let base = req.scene.parent().map(Path::to_path_buf).unwrap_or_default();
    let engine = new_engine(&EngineOptions { base, out_root: req.out.clone(), guard: Rc::clone(&guard) });
    let mut params = Map::new();
    for (k, v) in &req.sets {
        if *k != param {
            params.insert(k.as_str().into(), Dynamic::from(v.clone()));
        }
    }
    let mut scope = Scope::new();
    scope.push("path", super::sandbox::normalise(&req.scene).display().to_string());
    scope.push("params", params);
    scope.push("beta_param", param.clone());
    scope.push("monitor", req.monitor.clone());
    scope.push("m_in", m_in);
    scope.push("beta0", req.beta0);
    scope.push("eps", req.eps);
    scope.push("max_iter", req.max_iter);
    scope.push("input", input);
    let f = if req.method == Method::Ratio { "ratio_iteration" } else { "secant_iteration" };
    let script =
        format!("import \"ratio_iteration\" as cal; cal::{f}(path, params, beta_param, monitor, m_in, beta0, eps, max_iter, input)");
    let trace: rhai::Array = engine.eval_with_scope(&mut scope, &script).map_err(|e| render_eval_error("calibrate", &e))?;
    let num = |m: &Map, k: &str| m.get(k).and_then(|v| v.as_float().ok().or_else(|| v.as_int().ok().map(|i| i as f64))).unwrap_or(f64::NAN);
    let rows: Vec<Row> = trace
        .iter()
        .filter_map(|d| d.clone().try_cast::<Map>())
        .map(|m| Row {
            iteration: num(&m, "iteration") as i64,
            beta: num(&m, "beta"),
            m_out: num(&m, "m_out"),
            m_in: num(&m, "m_in"),
            ratio: num(&m, "ratio"),
            seconds: num(&m, "seconds"),
        })
        .collect();
    let converged = rows.last().map(|r| (r.ratio - 1.0).abs() < req.eps).unwrap_or(false);
    Ok(Calibration { rows, param, converged, input })
}

pub fn table(c: &Calibration) -> String {
    let mut s = format!("{:>9} {:>14} {:>12} {:>10} {:>12} {:>9}\n", "iteration", "beta", "m_out", "m_in", "ratio", "seconds");
    for r in &c.rows {
        s.push_str(&format!(
            "{:>9} {:>14.8} {:>12.6} {:>10.6} {:>12.8} {:>9.3}\n",
            r.iteration, r.beta, r.m_out, r.m_in, r.ratio, r.seconds
        ));
    }
    s
}

/// `calibration.csv` and `calibration.png` (boundary peak against iteration,
/// with the input peak as a line: the paper's Figs. 6 and 13).
pub fn write_outputs(c: &Calibration, dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let rows = c.rows.iter().map(|r| {
        std::iter::once(r.iteration.to_string()).chain([r.beta, r.m_out, r.m_in, r.ratio, r.seconds].iter().map(f64::to_string)).collect()
    });
    let csv = crate::io::csv_text::table(&["iteration", "beta", "m_out", "m_in", "ratio", "seconds"], rows)?;
    crate::io::commit::write_atomic(&dir.join("calibration.csv"), &csv)?;
    let peaks: Vec<(f64, f64)> = c.rows.iter().map(|r| (r.iteration as f64, r.m_out)).collect();
    let m_in = c.rows.first().map(|r| r.m_in).unwrap_or(0.0);
    let first = peaks.first().map(|p| p.0).unwrap_or(1.0);
    let last = peaks.last().map(|p| p.0).unwrap_or(1.0).max(first + 1.0);
    let target = [(first, m_in), (last, m_in)];
    let tmp = dir.join("calibration.partial.png");
    let title = format!("Calibration of {}: boundary peak per run", c.param);
    crate::io::plot::line_plot(
        &tmp,
        &crate::io::plot::Axes::new(&title, "iteration (run)", "boundary disk peak velocity (m/s)"),
        &[
            crate::io::plot::Series {
                points: &peaks,
                color: plotters::style::RGBColor(200, 30, 30),
                markers: true,
                label: "M_out, boundary peak",
            },
            crate::io::plot::Series {
                points: &target,
                color: plotters::style::RGBColor(60, 60, 60),
                markers: false,
                label: "M_in, input peak (target)",
            },
        ],
    )?;
    std::fs::rename(&tmp, dir.join("calibration.png")).map_err(|e| e.to_string())?;
    // Beta and the ratio per iteration, the iteration's own course (1 = converged).
    let beta: Vec<(f64, f64)> = c.rows.iter().map(|r| (r.iteration as f64, r.beta)).collect();
    let ratio: Vec<(f64, f64)> = c.rows.iter().map(|r| (r.iteration as f64, r.ratio)).collect();
    let title = format!("Calibration of {}: beta and M_out / M_in per run", c.param);
    crate::io::plot::line_plot(
        &dir.join("calibration_beta.png"),
        &crate::io::plot::Axes::new(&title, "iteration (run)", "beta and ratio (-)"),
        &[
            crate::io::plot::Series { points: &beta, color: plotters::style::RGBColor(30, 90, 200), markers: true, label: "beta" },
            crate::io::plot::Series {
                points: &ratio,
                color: plotters::style::RGBColor(200, 30, 30),
                markers: true,
                label: "ratio M_out / M_in",
            },
        ],
    )
}
