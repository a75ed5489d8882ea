//! The engineer's outputs from a run's histories: response spectra
//! (`demwave post spectra`) and Fourier amplification, the transfer
//! function between two motions (`demwave post transfer`), as CSV and a
//! labelled PNG. The same calculations serve the Rhai `run` value
//! (`r.spectra(...)`, `r.transfer(...)`).

mod crack_map;
pub mod histories;
pub mod lab;

use std::path::Path;

use crate::io::commit::{commit_outputs, write_partial};
use crate::io::plot::{line_plot, line_plot_partial, Axes, Series};
use crate::signal::{spectra, transfer};

pub use histories::{Histories, PostError};

/// A response spectrum: pseudo-spectral acceleration (m/s2) per period (s).
#[derive(Clone, Debug)]
pub struct Spectrum {
    pub name: String,
    pub period: Vec<f64>,
    pub psa: Vec<f64>,
}

/// The damped response spectrum of the acceleration history `name`.
pub fn spectrum(h: &Histories, name: &str, damping: f64, periods: &[f64]) -> Result<Spectrum, String> {
    if !(0.0..1.0).contains(&damping) {
        return Err(format!("the damping ratio must be from 0 to below 1, got {damping}"));
    }
    let (dt, acc) = h.uniform(name)?;
    Ok(Spectrum { name: name.to_string(), period: periods.to_vec(), psa: spectra::psa(&acc, dt, periods, damping) })
}

/// The Fourier amplification from history `from` to history `to`,
/// Konno-Ohmachi smoothed with bandwidth `b` (None: raw ratio).
pub fn amplification(h: &Histories, from: &str, to: &str, b: Option<f64>) -> Result<transfer::Transfer, String> {
    check_bandwidth(b)?;
    let (dt_a, a) = h.uniform(from)?;
    let (dt_b, c) = h.uniform(to)?;
    if (dt_a - dt_b).abs() > 1e-9 * dt_a {
        return Err(format!(
            "`{from}` and `{to}` are recorded at different intervals ({dt_a:e} s and {dt_b:e} s): record them with the same `every`"
        ));
    }
    Ok(transfer::amplification_above(&a, &c, dt_a, b, INPUT_FLOOR))
}

/// A Konno-Ohmachi bandwidth is positive and finite (None: unsmoothed).
fn check_bandwidth(b: Option<f64>) -> Result<(), String> {
    match b.filter(|b| !(b.is_finite() && *b > 0.0)) {
        Some(b) => Err(format!("the Konno-Ohmachi bandwidth must be positive, got {b} (0 leaves the ratio unsmoothed)")),
        None => Ok(()),
    }
}

/// The amplification is given where the base motion's Fourier amplitude is
/// within 60 dB of its peak; elsewhere (beyond a record's band) the ratio
/// would divide the model's noise by nothing, and is left empty.
pub const INPUT_FLOOR: f64 = 1e-3;

/// `spectra.csv` (`period` in s, then one PSA column in m/s2 per history)
/// and `spectra.png`, in `dir`.
pub fn write_spectra(dir: &Path, spectra: &[Spectrum], damping: f64) -> Result<(), String> {
    let header: Vec<&str> = std::iter::once("period").chain(spectra.iter().map(|s| s.name.as_str())).collect();
    let rows = (0..spectra[0].period.len())
        .map(|k| std::iter::once(format!("{:e}", spectra[0].period[k])).chain(spectra.iter().map(|s| format!("{:e}", s.psa[k]))).collect());
    let csv = crate::io::csv_text::table(&header, rows)?;
    let points: Vec<Vec<(f64, f64)>> = spectra.iter().map(|s| s.period.iter().copied().zip(s.psa.iter().copied()).collect()).collect();
    let series: Vec<Series> = points
        .iter()
        .zip(spectra)
        .enumerate()
        .map(|(k, (p, s))| Series { points: p, color: color(k), markers: false, label: &s.name })
        .collect();
    let title = format!("Pseudo-spectral acceleration, {} % damping", damping * 100.0);
    let axes = Axes { title: &title, x_label: "period (s)", y_label: "PSA (m/s2)", x_log: true, y_log: false, equal_aspect: false };
    write_table_and_plot(dir, ("spectra.csv", &csv), ("spectra.png", &axes, &series))
}

/// A CSV and its plot in `dir`, both or neither: each is written whole
/// under a partial name, and the two are renamed together once both are.
fn write_table_and_plot(dir: &Path, csv: (&str, &str), plot: (&str, &Axes, &[Series])) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let (csv_path, png_path) = (dir.join(csv.0), dir.join(plot.0));
    let csv_partial = write_partial(&csv_path, csv.1)?;
    let png_partial = match line_plot_partial(&png_path, plot.1, plot.2) {
        Ok(p) => p,
        Err(e) => {
            let _ = std::fs::remove_file(&csv_partial);
            return Err(format!("{}: {e}", png_path.display()));
        }
    };
    commit_outputs(&[(csv_partial.clone(), csv_path), (png_partial.clone(), png_path)]).inspect_err(|_| {
        let _ = std::fs::remove_file(&csv_partial);
        let _ = std::fs::remove_file(&png_partial);
    })
}

/// `transfer.csv` (`frequency` in Hz, `amplification`) and `transfer.png`, in `dir`.
pub fn write_transfer(dir: &Path, t: &transfer::Transfer, from: &str, to: &str, b: Option<f64>) -> Result<(), String> {
    // Empty where the input has no energy.
    let rows = t
        .frequency
        .iter()
        .zip(&t.amplification)
        .map(|(f, a)| vec![format!("{f:e}"), if a.is_finite() { format!("{a:e}") } else { String::new() }]);
    let csv = crate::io::csv_text::table(&["frequency", "amplification"], rows)?;
    // Left empty where the input has no energy: the line breaks there.
    let points: Vec<(f64, f64)> = t.frequency.iter().copied().zip(t.amplification.iter().copied()).collect();
    let label = format!("{to} / {from}");
    let title = match b {
        Some(b) => format!("Fourier amplification, Konno-Ohmachi b = {b}"),
        None => "Fourier amplification (unsmoothed)".to_string(),
    };
    let axes =
        Axes { title: &title, x_label: "frequency (Hz)", y_label: "amplification (-)", x_log: true, y_log: false, equal_aspect: false };
    let series = [Series { points: &points, color: color(0), markers: false, label: &label }];
    write_table_and_plot(dir, ("transfer.csv", &csv), ("transfer.png", &axes, &series))
}

fn color(k: usize) -> plotters::style::RGBColor {
    const COLORS: [(u8, u8, u8); 6] = [(200, 30, 30), (30, 90, 200), (20, 140, 60), (150, 60, 170), (230, 130, 0), (60, 60, 60)];
    let (r, g, b) = COLORS[k % COLORS.len()];
    plotters::style::RGBColor(r, g, b)
}

/// `demwave post spectra RUN --monitor NAME ...`: the spectra of the
/// named acceleration histories into `out` (default: the run folder);
/// returns what to print.
pub fn spectra_command(run: &Path, names: &[String], damping: f64, out: Option<&Path>) -> Result<String, PostError> {
    let h = Histories::read(run)?;
    let periods = spectra::default_periods();
    let all: Vec<Spectrum> = names.iter().map(|n| spectrum(&h, n, damping, &periods)).collect::<Result<_, _>>()?;
    let dir = out.map(Path::to_path_buf).unwrap_or_else(|| run_folder(run));
    write_spectra(&dir, &all, damping)?;
    let mut text = String::new();
    for s in &all {
        let (k, peak) = s.psa.iter().enumerate().fold((0, 0.0), |b, (k, &v)| if v > b.1 { (k, v) } else { b });
        text.push_str(&format!("{}: peak PSA {peak:.4e} m/s2 at T = {:.4} s\n", s.name, s.period[k]));
    }
    text.push_str(&format!("spectra.csv and spectra.png in {}\n", dir.display()));
    Ok(text)
}

/// `demwave post transfer RUN --from A --to B`.
pub fn transfer_command(run: &Path, from: &str, to: &str, b: Option<f64>, out: Option<&Path>) -> Result<String, PostError> {
    check_bandwidth(b)?;
    let h = Histories::read(run)?;
    let t = amplification(&h, from, to, b)?;
    let dir = out.map(Path::to_path_buf).unwrap_or_else(|| run_folder(run));
    write_transfer(&dir, &t, from, to, b)?;
    let best = t
        .frequency
        .iter()
        .zip(&t.amplification)
        .filter(|p| p.1.is_finite())
        .fold((0.0, 0.0), |m, (f, a)| if *a > m.1 { (*f, *a) } else { m });
    Ok(format!("largest amplification {:.4} at {:.4} Hz; transfer.csv and transfer.png in {}\n", best.1, best.0, dir.display()))
}

/// A plot is a PNG: its name ends in `.png`, and it is not the histories it
/// is drawn from (a PNG written over `histories.csv` would lose the run).
fn plot_target_is_new(target: &Path, run: &Path) -> Result<(), String> {
    if !target.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")) {
        return Err(format!("--out {}: a plot is a PNG; give a file name ending in .png", target.display()));
    }
    let source = histories::file_of(run);
    let same = |a: &Path, b: &Path| match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if same(target, &source) {
        return Err(format!("--out {}: that is the histories the plot is drawn from", target.display()));
    }
    Ok(())
}

fn run_folder(run: &Path) -> std::path::PathBuf {
    if run.is_dir() {
        run.to_path_buf()
    } else {
        run.parent().map(Path::to_path_buf).unwrap_or_default()
    }
}

/// The axis title of a history's quantity (the part after the dot).
fn quantity_axis(name: &str) -> &'static str {
    match name.rsplit('.').next().unwrap_or("") {
        "vx" | "vy" => "velocity (m/s)",
        "ux" | "uy" => "displacement (m)",
        "ax" | "ay" => "acceleration (m/s2)",
        "fx" | "fy" => "force (N)",
        "spin" => "angular velocity (rad/s)",
        "kinetic" | "strain" | "energy" | "input" | "balance" => "energy (J)",
        "cracks" | "cracks_tension" | "cracks_shear" => "broken bonds (count)",
        q if crate::model::energy::Term::ALL.iter().any(|t| t.name() == q) => "energy (J)",
        _ => "value (SI)",
    }
}

/// `demwave plot RUN NAME...`: the histories against time, as a PNG
/// (default `RUN/plot.png`); `demwave plot RUN cracks`: where its bonds
/// broke (default `RUN/cracks.png`).
pub fn plot_command(run: &Path, names: &[String], out: Option<&Path>) -> Result<String, PostError> {
    if names == ["cracks"] {
        // (A history is MONITOR.QUANTITY: none is called `cracks`.)
        let target = out.map(Path::to_path_buf).unwrap_or_else(|| run_folder(run).join("cracks.png"));
        plot_target_is_new(&target, run)?;
        return crack_map::crack_map(&run_folder(run), &target);
    }
    let h = Histories::read(run)?;
    let mut points = Vec::new();
    for n in names {
        let col = h.column(n)?;
        // Unrecorded rows (NaN) break the line.
        points.push(h.t.iter().copied().zip(col.iter().copied()).collect::<Vec<_>>());
    }
    let axes_of: Vec<&str> = names.iter().map(|n| quantity_axis(n)).collect();
    let y_label = if axes_of.iter().all(|a| *a == axes_of[0]) { axes_of[0] } else { "value (SI units of each history)" };
    let target = out.map(Path::to_path_buf).unwrap_or_else(|| run_folder(run).join("plot.png"));
    plot_target_is_new(&target, run)?;
    let folder = run_folder(run);
    let title = format!(
        "Histories of {}",
        folder.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| folder.display().to_string())
    );
    let series: Vec<Series> =
        points.iter().zip(names).enumerate().map(|(k, (p, n))| Series { points: p, color: color(k), markers: false, label: n }).collect();
    line_plot(&target, &Axes { title: &title, x_label: "time (s)", y_label, x_log: false, y_log: false, equal_aspect: false }, &series)?;
    Ok(format!("{} written\n", target.display()))
}
