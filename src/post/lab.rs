//! The lab tests' figures from a run's histories. `demwave post uniaxial
//! RUN --width W --height H`: a uniaxial compression test's stress-strain
//! curve from the platens' forces and the sides' spread (the monitors of
//! `scripts/lab/ucs.dem`), its peak (the uniaxial strength), Young's
//! modulus and Poisson's ratio. `demwave post brazilian RUN --diameter D`:
//! a Brazilian test's peak load and tensile strength `2 P / (pi D)` (the
//! monitors of `scripts/lab/brazilian.dem`).

use std::path::Path;

use super::{color, run_folder, write_table_and_plot, Histories, PostError};
use crate::io::plot::{Axes, Series};

/// The monitors the test reads: the platens' summed force and mean
/// displacement, the sides' mean displacement.
pub const TOP: &str = "top_platen";
pub const BOTTOM: &str = "bottom_platen";
pub const LEFT: &str = "left_side";
pub const RIGHT: &str = "right_side";

/// What the curve gives.
#[derive(Clone, Debug)]
pub struct Uniaxial {
    /// The peak stress (Pa) and the axial strain at it.
    pub strength: f64,
    pub strain_at_peak: f64,
    /// Young's modulus (Pa) and Poisson's ratio: least-squares slopes of
    /// the stress and of the lateral strain against the axial strain, over
    /// the rise from 10 % to 50 % of the peak.
    pub modulus: f64,
    pub poisson: f64,
    /// Per record: axial strain, lateral strain (extension positive), stress
    /// (compression positive).
    pub curve: Vec<[f64; 3]>,
}

/// The test's curve from the histories `h` of a `width` x `height` sample.
pub fn uniaxial(h: &Histories, width: f64, height: f64) -> Result<Uniaxial, String> {
    if !(width.is_finite() && width > 0.0 && height.is_finite() && height > 0.0) {
        return Err(format!("the sample's width and height must be positive lengths (m); got {width} and {height}"));
    }
    let column = |name: &str| {
        h.column(name).map_err(|_| format!("no history `{name}`: the test needs the monitors {TOP} and {BOTTOM} (fy, uy) and {LEFT} and {RIGHT} (ux), as scripts/lab/ucs.dem records them"))
    };
    let (top_f, bottom_f) = (column(&format!("{TOP}.fy"))?, column(&format!("{BOTTOM}.fy"))?);
    let (top_u, bottom_u) = (column(&format!("{TOP}.uy"))?, column(&format!("{BOTTOM}.uy"))?);
    let (left_u, right_u) = (column(&format!("{LEFT}.ux"))?, column(&format!("{RIGHT}.ux"))?);
    let curve: Vec<[f64; 3]> = (0..h.t.len())
        .map(|k| {
            // The platens' reactions, the mean of the two (pressing in:
            // the top's pushed up, the bottom's down).
            let stress = 0.5 * (top_f[k] - bottom_f[k]) / width;
            [(bottom_u[k] - top_u[k]) / height, (right_u[k] - left_u[k]) / width, stress]
        })
        .filter(|p| p.iter().all(|v| v.is_finite()))
        .collect();
    let Some(peak) = (0..curve.len()).max_by(|&a, &b| curve[a][2].total_cmp(&curve[b][2])) else {
        return Err("the histories hold no record".into());
    };
    let strength = curve[peak][2];
    if strength <= 0.0 {
        return Err("the platens never pressed the sample (no compressive stress)".into());
    }
    let rise: Vec<&[f64; 3]> = curve[..peak].iter().filter(|p| (0.1 * strength..=0.5 * strength).contains(&p[2])).collect();
    if rise.len() < 3 {
        return Err(format!("only {} records on the rise from 10 % to 50 % of the peak: record more often", rise.len()));
    }
    let slope = |y: usize| {
        let n = rise.len() as f64;
        let (mx, my) = (rise.iter().map(|p| p[0]).sum::<f64>() / n, rise.iter().map(|p| p[y]).sum::<f64>() / n);
        let sxy: f64 = rise.iter().map(|p| (p[0] - mx) * (p[y] - my)).sum();
        let sxx: f64 = rise.iter().map(|p| (p[0] - mx).powi(2)).sum();
        sxy / sxx
    };
    Ok(Uniaxial { strength, strain_at_peak: curve[peak][0], modulus: slope(2), poisson: slope(1), curve })
}

/// The command: `uniaxial.csv` and `uniaxial.png` into `out` (default
/// the run's folder); returns what to print.
pub fn uniaxial_command(run: &Path, width: f64, height: f64, out: Option<&Path>) -> Result<String, PostError> {
    let h = Histories::read(run)?;
    let u = uniaxial(&h, width, height)?;
    let rows = u.curve.iter().map(|p| p.iter().map(|v| format!("{v:e}")).collect::<Vec<_>>());
    let csv = crate::io::csv_text::table(&["axial_strain", "lateral_strain", "stress"], rows)?;
    let points: Vec<(f64, f64)> = u.curve.iter().map(|p| (p[0], p[2] / 1e6)).collect();
    let title = format!(
        "Uniaxial compression: strength {:.3} MPa, E {:.3} GPa, Poisson's ratio {:.3}",
        u.strength / 1e6,
        u.modulus / 1e9,
        u.poisson
    );
    let axes = Axes::new(&title, "axial strain (-)", "axial stress (MPa)");
    let series = [Series { points: &points, color: color(0), markers: false, label: "" }];
    let dir = out.map(Path::to_path_buf).unwrap_or_else(|| run_folder(run));
    write_table_and_plot(&dir, ("uniaxial.csv", &csv), ("uniaxial.png", &axes, &series))?;
    Ok(format!(
        "uniaxial strength {:.4} MPa at axial strain {:.4e}; Young's modulus {:.4} GPa and Poisson's ratio {:.4} (slopes over 10-50 % of the peak); uniaxial.csv and uniaxial.png in {}\n",
        u.strength / 1e6,
        u.strain_at_peak,
        u.modulus / 1e9,
        u.poisson,
        dir.display()
    ))
}

/// The Brazilian test's jaws (their summed force).
pub const TOP_JAW: &str = "top_jaw";
pub const BOTTOM_JAW: &str = "bottom_jaw";

/// A Brazilian test's peak load `P` (N per metre of thickness, the mean of
/// the two jaws'), its time, and the disk's strength in tension `2 P / (pi D)`.
#[derive(Clone, Copy, Debug)]
pub struct Brazilian {
    pub peak_load: f64,
    pub time_of_peak: f64,
    pub strength: f64,
}

/// The test's figures from the histories `h` of a disk of `diameter`.
pub fn brazilian(h: &Histories, diameter: f64) -> Result<Brazilian, String> {
    if !(diameter.is_finite() && diameter > 0.0) {
        return Err(format!("the disk's diameter must be a positive length (m); got {diameter}"));
    }
    let column = |name: &str| {
        h.column(name).map_err(|_| format!("no history `{name}`: the test needs the monitors {TOP_JAW} and {BOTTOM_JAW} (fy), as scripts/lab/brazilian.dem records them"))
    };
    let (top, bottom) = (column(&format!("{TOP_JAW}.fy"))?, column(&format!("{BOTTOM_JAW}.fy"))?);
    let (mut peak_load, mut time_of_peak) = (f64::NEG_INFINITY, 0.0);
    for (k, &t) in h.t.iter().enumerate() {
        let load = 0.5 * (top[k] - bottom[k]);
        if load > peak_load {
            (peak_load, time_of_peak) = (load, t);
        }
    }
    if peak_load.is_nan() || peak_load <= 0.0 {
        return Err("the jaws never pressed the disk (no compressive load)".into());
    }
    Ok(Brazilian { peak_load, time_of_peak, strength: 2.0 * peak_load / (std::f64::consts::PI * diameter) })
}

/// The command: what to print.
pub fn brazilian_command(run: &Path, diameter: f64) -> Result<String, PostError> {
    let b = brazilian(&Histories::read(run)?, diameter)?;
    Ok(format!(
        "peak load {:.4e} N/m at {:.4} s; Brazilian tensile strength 2 P / (pi D) = {:.4} MPa\n",
        b.peak_load,
        b.time_of_peak,
        b.strength / 1e6
    ))
}
