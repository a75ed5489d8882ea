//! `demwave plot RUN cracks`: where the run's bonds broke, a map of
//! `cracks.csv` (tension and shear apart, a metre as long across as up).

use std::path::Path;

use plotters::style::RGBColor;

use super::histories::PostError;
use crate::io::plot::{line_plot, Axes, Series};

const TENSION: RGBColor = RGBColor(200, 30, 30);
const SHEAR: RGBColor = RGBColor(30, 90, 200);

/// The crack map of the run in `folder` into `target`; returns what to print.
pub fn crack_map(folder: &Path, target: &Path) -> Result<String, PostError> {
    let file = folder.join(crate::io::cracks::FILE);
    let mut reader = csv::Reader::from_path(&file).map_err(|e| PostError::Plain(format!("cannot read {}: {e}", file.display())))?;
    let headers = reader.headers().map_err(|e| PostError::Plain(format!("{}: {e}", file.display())))?.clone();
    let column = |name: &str| {
        headers.iter().position(|h| h == name).ok_or_else(|| PostError::Plain(format!("{}: no `{name}` column", file.display())))
    };
    let (x, y, mode) = (column("x")?, column("y")?, column("mode")?);
    let (mut tension, mut shear) = (Vec::new(), Vec::new());
    for (row, record) in reader.records().enumerate() {
        let bad = |what: &str| PostError::Plain(format!("{}: row {}: {what}", file.display(), row + 2));
        let record = record.map_err(|e| bad(&e.to_string()))?;
        let number = |k: usize| record.get(k).and_then(|v| v.parse::<f64>().ok()).filter(|v| v.is_finite());
        let (Some(px), Some(py)) = (number(x), number(y)) else { return Err(bad("the crack's place is not a number")) };
        match record.get(mode) {
            Some("tension") => tension.push((px, py)),
            Some("shear") => shear.push((px, py)),
            other => return Err(bad(&format!("mode `{}` is neither tension nor shear", other.unwrap_or("")))),
        }
    }
    if tension.is_empty() && shear.is_empty() {
        return Err(PostError::Plain(format!("{}: no bond broke in this run: nothing to map", file.display())));
    }
    let name = folder.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| folder.display().to_string());
    let title = format!("Cracks of {name}: {} in tension, {} in shear", tension.len(), shear.len());
    // A series a crack, so that no line joins them (one legend entry a mode).
    let mut series: Vec<Series> = Vec::with_capacity(tension.len() + shear.len());
    for (points, color, label) in [(&tension, TENSION, "tension"), (&shear, SHEAR, "shear")] {
        series.extend(points.iter().map(|p| Series { points: std::slice::from_ref(p), color, markers: true, label }));
    }
    let axes = Axes { equal_aspect: true, ..Axes::new(&title, "x (m)", "y (m)") };
    line_plot(target, &axes, &series)?;
    Ok(format!("{} written ({} cracks)\n", target.display(), tension.len() + shear.len()))
}
