//! `summary.json`: counts, time step, wall time per stage, throughput, and
//! each monitor quantity's peak.

use serde_json::{json, Map, Value};

use crate::assembly::PackReport;
use crate::model::World;
use crate::scene::Scene;

/// What a run tells the summary, as plain values (the plan fills it in).
pub struct RunFacts<'a> {
    pub world: &'a World,
    pub packs: &'a [PackReport],
    pub dt: f64,
    /// The critical step, and the per-disk bound beside it.
    pub dt_limit: f64,
    pub dt_bound: f64,
    /// Steps taken (fewer than planned when interrupted).
    pub steps: u64,
    /// The step this process started from: 0, or a checkpoint's when
    /// resumed (the wall times and the rate are of the steps after it).
    pub first_step: u64,
    /// False when a signal stopped the run; `t_end` is where it stopped.
    pub complete: bool,
    pub t_end: f64,
    pub stage_seconds: Vec<(String, f64)>,
    pub neighbour_rebuilds: u64,
    pub static_steps: u64,
    pub static_ratio: f64,
    /// Wall seconds of the dynamic stage, and of the whole run.
    pub wall: f64,
    pub total_wall: f64,
}

/// Each history's peak |value| and its time, and the per-disk peak
/// tables (`monitor.quantity`, its disks, their peaks): what the recorder
/// found, as plain values.
pub struct Peaks<'a> {
    pub columns: Vec<(&'a str, f64, f64)>,
    pub disks: Vec<(&'a str, &'a [u32], &'a [f64])>,
}

pub fn summary(scene: &Scene, c: &RunFacts, rec: &Peaks) -> Value {
    let (wall, total_wall, static_steps, static_ratio) = (c.wall, c.total_wall, c.static_steps, c.static_ratio);
    let n = c.world.disks.len();
    let mut peaks = Map::new();
    for &(name, p, t) in &rec.columns {
        peaks.insert(name.to_string(), json!({ "peak_abs": p, "time_of_peak": t }));
    }
    let mut disk_peaks = Map::new();
    let d = &c.world.disks;
    for &(name, disks, peak) in &rec.disks {
        let pick = |a: &[f64]| disks.iter().map(|&k| a[k as usize]).collect::<Vec<f64>>();
        disk_peaks.insert(name.to_string(), json!({ "x": pick(&d.x0), "y": pick(&d.y0), "r": pick(&d.r), "peak_abs": peak }));
    }
    let stages: Vec<Value> = c.stage_seconds.iter().map(|(s, t)| json!({ "stage": s, "seconds": t })).collect();
    let packs: Vec<Value> = c
        .packs
        .iter()
        .map(|p| {
            json!({
                "name": p.name, "pattern": format!("{:?}", p.pattern), "disks": p.disks, "bonds": p.bonds,
                "brick": p.brick, "brick_disks": p.brick_disks, "porosity": p.porosity,
                "bond_coordination": p.coordination, "disk_density": p.disk_density,
            })
        })
        .collect();
    let params: Map<String, Value> = scene.params.iter().map(|(k, v)| (k.clone(), json!(v.to_string()))).collect();
    json!({
        "scene": scene.path,
        "demwave_version": env!("CARGO_PKG_VERSION"),
        "params": params,
        "particles": n,
        "contacts": c.world.contacts.len(),
        "bonds": c.world.bonds.len(),
        "bonds_broken": c.world.bonds.broken_count(),
        "dt": c.dt,
        "dt_limit": c.dt_limit,
        "dt_bound": c.dt_bound,
        "steps": c.steps,
        "complete": c.complete,
        "t_end": c.t_end,
        "static_steps": static_steps,
        "static_unbalanced_ratio": if static_ratio.is_finite() { json!(static_ratio) } else { json!(null) },
        "threads": rayon::current_num_threads(),
        "wall_seconds": wall,
        "peak_rss_bytes": crate::io::memory::peak_rss(),
        "wall_seconds_total": total_wall,
        "particle_steps_per_second": (n as f64 * (c.steps - c.first_step) as f64) / wall.max(1e-12),
        "resumed_from_step": if c.first_step > 0 { json!(c.first_step) } else { json!(null) },
        "stage_seconds": stages,
        "neighbour_rebuilds": c.neighbour_rebuilds,
        "packs": packs,
        "peaks": peaks,
        "disk_peaks": disk_peaks,
    })
}
