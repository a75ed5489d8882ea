//! `summary.json`: counts, time step, wall time per stage, throughput, and
//! each monitor quantity's peak.

use std::path::{Path, PathBuf};

use serde_json::{json, Map, Value};

use super::record::Recorder;
use crate::build::PackReport;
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

pub fn summary(scene: &Scene, c: &RunFacts, rec: &Recorder) -> Value {
    let (wall, total_wall, static_steps, static_ratio) = (c.wall, c.total_wall, c.static_steps, c.static_ratio);
    let n = c.world.disks.len();
    let mut peaks = Map::new();
    for (k, name) in rec.names.iter().enumerate() {
        let (p, t) = rec.peak(k);
        peaks.insert(name.clone(), json!({ "peak_abs": p, "time_of_peak": t }));
    }
    let mut disk_peaks = Map::new();
    let d = &c.world.disks;
    for p in &rec.disk_peaks {
        let pick = |a: &[f64]| p.disks.iter().map(|&k| a[k as usize]).collect::<Vec<f64>>();
        disk_peaks.insert(p.name.clone(), json!({ "x": pick(&d.x0), "y": pick(&d.y0), "r": pick(&d.r), "peak_abs": p.peak }));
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

/// Writes via a temporary name and a rename, so a crash never leaves a
/// half-written file under the final name.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), String> {
    write_atomic_bytes(path, text.as_bytes())
}

/// [`write_atomic`] for bytes.
pub fn write_atomic_bytes(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let tmp = write_partial_bytes(path, bytes)?;
    commit_outputs(&[(tmp, path.to_path_buf())])
}

/// `path` with `.partial` after its whole name (`summary.json.partial`).
pub fn partial_name(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    path.with_file_name(name)
}

/// Writes `text` whole under `path`'s partial name and returns that name.
pub fn write_partial(path: &Path, text: &str) -> Result<PathBuf, String> {
    write_partial_bytes(path, text.as_bytes())
}

fn write_partial_bytes(path: &Path, bytes: &[u8]) -> Result<PathBuf, String> {
    let tmp = partial_name(path);
    let write = || -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        std::io::Write::write_all(&mut f, bytes)?;
        f.sync_all()
    };
    write().map_err(|e| format!("cannot write {}: {e}", tmp.display()))?;
    Ok(tmp)
}

/// Gives complete outputs their final names, all of them in one go once
/// every one is written: a run that fails before this leaves none of them
/// under a final name.
pub fn commit_outputs(files: &[(PathBuf, PathBuf)]) -> Result<(), String> {
    for (k, (partial, target)) in files.iter().enumerate() {
        if let Err(e) = std::fs::rename(partial, target) {
            // Those already renamed go back to their partial names.
            for (p, t) in files[..k].iter().rev() {
                let _ = std::fs::rename(t, p);
            }
            return Err(format!("cannot rename {} to {}: {e}", partial.display(), target.display()));
        }
    }
    Ok(())
}
