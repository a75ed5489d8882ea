//! `cracks.csv`: each bond that broke in the dynamic stage, a row each in
//! the order they broke, and the summary's counts by mode.

use crate::model::contacts::BreakMode;
use crate::model::cracks::{count, Crack};

pub const FILE: &str = "cracks.csv";

/// The table: step, time, midpoint, mode, the two disks and the bond.
pub fn table(cracks: &[Crack]) -> Result<String, String> {
    let header = ["step", "t", "x", "y", "mode", "disk_i", "disk_j", "bond"];
    let rows = cracks.iter().map(|c| {
        vec![
            c.step.to_string(),
            format!("{:.9e}", c.t),
            format!("{:.9e}", c.x),
            format!("{:.9e}", c.y),
            c.mode.name().to_string(),
            c.i.to_string(),
            c.j.to_string(),
            c.bond.to_string(),
        ]
    });
    super::csv_text::table(&header, rows)
}

/// The summary's `cracks`: how many, by mode.
pub fn summary(cracks: &[Crack]) -> serde_json::Value {
    serde_json::json!({
        "total": cracks.len(),
        "tension": count(cracks, Some(BreakMode::Tension)),
        "shear": count(cracks, Some(BreakMode::Shear)),
    })
}
