//! Scenes and runs as script values: `let r = run(scene("bar.dem", #{beta_p: 1.2})); r.peak("P5.vx")`.

use std::path::PathBuf;
use std::rc::Rc;
use std::time::Instant;

use rhai::{Array, Dynamic, Engine, Map};

use super::api_world::{column, to_array, Fallible};
use super::engine::MakeEngine;
use super::sandbox::{Guard, Sandbox};
use crate::io::files::ReadAccess;
use crate::io::record::Recorder;
use crate::plan::run::{RunError, RunOptions};

#[derive(Clone, Debug)]
pub struct SceneHandle {
    pub path: PathBuf,
    pub sets: Vec<(String, String)>,
    /// What the scene may read (its tables, its callback scripts): the
    /// script's sandbox, so that a scene a script writes and runs cannot
    /// read what the script may not.
    pub access: ReadAccess,
}

pub struct RunData {
    pub recorder: Recorder,
    pub summary: serde_json::Value,
    pub out: Option<String>,
}

#[derive(Clone)]
pub struct RunHandle(pub Rc<RunData>);

/// The named columns of a run's histories, for the post calculations.
fn histories_of(rec: &Recorder, names: &[&str]) -> Result<crate::post::Histories, String> {
    let mut cols = Vec::new();
    for n in names {
        cols.push(rec.column(n).ok_or_else(|| format!("unknown monitor quantity `{n}`"))?.to_vec());
    }
    Ok(crate::post::Histories { t: rec.t.clone(), names: names.iter().map(|n| n.to_string()).collect(), cols })
}

pub fn value_text(v: &Dynamic) -> String {
    if let Ok(f) = v.as_float() {
        format!("{f}")
    } else if let Ok(i) = v.as_int() {
        i.to_string()
    } else {
        v.to_string()
    }
}

fn json_to_dynamic(v: &serde_json::Value) -> Dynamic {
    match v {
        serde_json::Value::Null => Dynamic::UNIT,
        serde_json::Value::Bool(b) => Dynamic::from_bool(*b),
        serde_json::Value::Number(n) => match n.as_i64() {
            Some(i) => Dynamic::from_int(i),
            None => Dynamic::from_float(n.as_f64().unwrap_or(f64::NAN)),
        },
        serde_json::Value::String(s) => Dynamic::from(s.clone()),
        serde_json::Value::Array(a) => Dynamic::from_array(a.iter().map(json_to_dynamic).collect()),
        serde_json::Value::Object(o) => Dynamic::from_map(o.iter().map(|(k, v)| (k.as_str().into(), json_to_dynamic(v))).collect()),
    }
}

pub fn run_scene(h: &SceneHandle, out: Option<PathBuf>, make_engine: MakeEngine) -> Fallible<RunHandle> {
    let overrides: Vec<(String, String)> = h.sets.clone();
    let scene = crate::lang::load_with(&h.path, &overrides, &h.access, crate::boundary::READERS)
        .map_err(|(d, text)| d.render(&h.path.to_string_lossy(), &text))?;
    let opts = RunOptions { out: out.clone(), quiet: true, ..Default::default() };
    let resolved = crate::measure::resolve(&scene).map(|(s, _)| s).map_err(|d| crate::lang::provenance::render(&scene, d))?;
    match crate::plan::run::run(&resolved, &opts, &super::callback_stages::ScriptCallbacks { make_engine }) {
        Ok(o) => Ok(RunHandle(Rc::new(RunData { recorder: o.recorder, summary: o.summary, out: out.map(|p| p.display().to_string()) }))),
        Err(RunError::Input(d)) => Err(crate::lang::provenance::render(&scene, d).into()),
        Err(RunError::Failed(m)) | Err(RunError::Script(m)) | Err(RunError::Interrupted(m)) => Err(m.into()),
    }
}

pub fn register_run_api(engine: &mut Engine, sandbox: Sandbox, guard: Rc<Guard>, make_engine: MakeEngine) {
    engine.register_type_with_name::<SceneHandle>("Scene");
    engine.register_type_with_name::<RunHandle>("RunResult");
    let sb = sandbox.clone();
    engine.register_fn("scene", move |path: &str| -> Fallible<SceneHandle> {
        Ok(SceneHandle { path: sb.readable(path)?, sets: Vec::new(), access: sb.access() })
    });
    let sb = sandbox.clone();
    engine.register_fn("scene", move |path: &str, params: Map| -> Fallible<SceneHandle> {
        let sets = params.iter().map(|(k, v)| (k.to_string(), value_text(v))).collect();
        Ok(SceneHandle { path: sb.readable(path)?, sets, access: sb.access() })
    });
    engine.register_fn("set", |s: &mut SceneHandle, name: &str, v: Dynamic| -> SceneHandle {
        let mut n = s.clone();
        n.sets.retain(|(k, _)| k != name);
        n.sets.push((name.to_string(), value_text(&v)));
        n
    });
    engine.register_get("params", |s: &mut SceneHandle| -> Map {
        s.sets.iter().map(|(k, v)| (k.as_str().into(), Dynamic::from(v.clone()))).collect()
    });
    let g = guard.clone();
    engine.register_fn("run", move |s: SceneHandle| -> Fallible<RunHandle> {
        let start = Instant::now();
        let r = run_scene(&s, None, make_engine);
        g.add_native(start.elapsed());
        r
    });
    let g = guard.clone();
    let sb = sandbox.clone();
    engine.register_fn("run", move |s: SceneHandle, out: &str| -> Fallible<RunHandle> {
        let dir = sb.writable(out)?;
        let start = Instant::now();
        let r = run_scene(&s, Some(dir), make_engine);
        g.add_native(start.elapsed());
        r
    });
    engine.register_fn("peak", |r: &mut RunHandle, name: &str| -> Fallible<f64> {
        let c = column(Some(&r.0.recorder), name)?;
        Ok(c.iter().filter(|v| v.is_finite()).map(|v| v.abs()).fold(0.0, f64::max))
    });
    engine.register_fn("peak_time", |r: &mut RunHandle, name: &str| -> Fallible<f64> {
        let k = r.0.recorder.names.iter().position(|n| n == name).ok_or_else(|| format!("unknown monitor quantity `{name}`"))?;
        Ok(r.0.recorder.peak(k).1)
    });
    engine.register_fn("peak_in", |r: &mut RunHandle, name: &str, t0: f64, t1: f64| -> Fallible<f64> {
        let c = column(Some(&r.0.recorder), name)?;
        Ok(c.iter().zip(&r.0.recorder.t).filter(|(v, t)| **t >= t0 && **t <= t1 && v.is_finite()).map(|(v, _)| v.abs()).fold(0.0, f64::max))
    });
    engine.register_fn("history", |r: &mut RunHandle, name: &str| -> Fallible<Array> {
        Ok(to_array(column(Some(&r.0.recorder), name)?.iter().copied()))
    });
    // The engineer's outputs on a run value: #{period: [...], psa: [...]}
    // and #{frequency: [...], amplification: [...]} (docs/site_response.md).
    engine.register_fn("spectrum", |r: &mut RunHandle, name: &str, damping: f64| -> Fallible<Map> {
        let h = histories_of(&r.0.recorder, &[name])?;
        let s = crate::post::spectrum(&h, name, damping, &crate::signal::spectra::default_periods())?;
        Ok(Map::from_iter([
            ("period".into(), Dynamic::from_array(to_array(s.period))),
            ("psa".into(), Dynamic::from_array(to_array(s.psa))),
        ]))
    });
    engine.register_fn("transfer", |r: &mut RunHandle, from: &str, to: &str, smoothing: f64| -> Fallible<Map> {
        let h = histories_of(&r.0.recorder, &[from, to])?;
        let t = crate::post::amplification(&h, from, to, (smoothing != 0.0).then_some(smoothing))?;
        Ok(Map::from_iter([
            ("frequency".into(), Dynamic::from_array(to_array(t.frequency))),
            ("amplification".into(), Dynamic::from_array(to_array(t.amplification))),
        ]))
    });
    // A uniaxial compression test's figures (docs/fracture.md), as `demwave post uniaxial`.
    engine.register_fn("uniaxial", |r: &mut RunHandle, width: f64, height: f64| -> Fallible<Map> {
        let u = crate::post::lab::uniaxial(&crate::post::Histories::recorded(&r.0.recorder), width, height)?;
        Ok(Map::from_iter([
            ("strength".into(), Dynamic::from(u.strength)),
            ("strain_at_peak".into(), Dynamic::from(u.strain_at_peak)),
            ("modulus".into(), Dynamic::from(u.modulus)),
            ("poisson".into(), Dynamic::from(u.poisson)),
        ]))
    });
    engine.register_fn("brazilian", |r: &mut RunHandle, diameter: f64| -> Fallible<Map> {
        let b = crate::post::lab::brazilian(&crate::post::Histories::recorded(&r.0.recorder), diameter)?;
        Ok(Map::from_iter([
            ("strength".into(), Dynamic::from(b.strength)),
            ("peak_load".into(), Dynamic::from(b.peak_load)),
            ("time_of_peak".into(), Dynamic::from(b.time_of_peak)),
        ]))
    });
    engine.register_get("t", |r: &mut RunHandle| to_array(r.0.recorder.t.iter().copied()));
    engine.register_get("names", |r: &mut RunHandle| -> Array { r.0.recorder.names.iter().map(|n| Dynamic::from(n.clone())).collect() });
    engine.register_fn("disk_peaks", |r: &mut RunHandle, name: &str| -> Fallible<Dynamic> {
        match r.0.summary["disk_peaks"].get(name) {
            Some(v) => Ok(json_to_dynamic(v)),
            None => Err(format!("no per-disk peaks `{name}` (a group monitor with per_disk_peaks = true)").into()),
        }
    });
    engine.register_get("summary", |r: &mut RunHandle| json_to_dynamic(&r.0.summary));
    engine.register_get("wall_seconds", |r: &mut RunHandle| r.0.summary["wall_seconds"].as_f64().unwrap_or(0.0));
    engine.register_get("steps", |r: &mut RunHandle| r.0.summary["steps"].as_i64().unwrap_or(0));
    engine.register_get("dt", |r: &mut RunHandle| r.0.summary["dt"].as_f64().unwrap_or(0.0));
    engine.register_get("out", |r: &mut RunHandle| r.0.out.clone().map(Dynamic::from).unwrap_or(Dynamic::UNIT));
    let sb = sandbox.clone();
    engine.register_fn("save_text", move |path: &str, text: &str| -> Fallible<()> {
        let p = sb.writable(path)?;
        if let Some(dir) = p.parent() {
            std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
        }
        crate::io::commit::write_atomic(&p, text).map_err(|e| e.into())
    });
    let sb = sandbox;
    engine.register_fn("save_csv", move |path: &str, header: Array, rows: Array| -> Fallible<()> {
        let p = sb.writable(path)?;
        let header: Vec<String> = header.iter().map(value_text).collect();
        let mut cells: Vec<Vec<String>> = Vec::with_capacity(rows.len());
        for (k, row) in rows.into_iter().enumerate() {
            let row = row.into_array().map_err(|_| format!("save_csv: row {} is not an array (each row is an array of cells)", k + 1))?;
            if row.len() != header.len() {
                return Err(format!(
                    "save_csv: row {} has {} cells, the header {}: every row has one cell a column",
                    k + 1,
                    row.len(),
                    header.len()
                )
                .into());
            }
            cells.push(row.iter().map(value_text).collect());
        }
        let text = crate::io::csv_text::table(&header, cells).map_err(|e| format!("save_csv: {e}"))?;
        if let Some(dir) = p.parent() {
            std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
        }
        crate::io::commit::write_atomic(&p, &text).map_err(|e| e.into())
    });
}
