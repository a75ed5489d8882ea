//! Shared helpers for the integration tests.
#![allow(dead_code)]

pub mod bad_input;
pub mod docs;
pub mod fuzz;
pub mod fuzz_run;
pub mod fuzz_surfaces;
pub mod reflection;
pub mod ring;
pub mod script;
pub mod stability;

use std::path::{Path, PathBuf};

use demwave::io::record::Recorder;
use demwave::plan::run::Outcome;
use demwave::{RunError, RunOptions};

/// Every test process measures wave speeds with a cache of its own, empty
/// at its start, and never the user's (`~/.cache/demwave`): a test must
/// measure what it names, not read what another build measured. This runs
/// before `main` (an ELF initialiser, as the `ctor` crate makes), so it
/// holds for every test in the binary and for every demwave it spawns.
#[used]
#[link_section = ".init_array"]
static OWN_CACHE: extern "C" fn() = own_cache;

extern "C" fn own_cache() {
    let dir = own_cache_dir();
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::create_dir_all(&dir);
    std::env::set_var("DEMWAVE_CACHE", &dir);
}

/// The test process's own speeds cache.
pub fn own_cache_dir() -> PathBuf {
    std::env::temp_dir().join(format!("demwave-test-cache-{}", std::process::id()))
}

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn bar() -> PathBuf {
    root().join("scripts/paper/bar_lf_rv.dem")
}

/// The scaled-down paper bar of the foundation issue.
pub const SMALL_BAR: &[&str] = &["length=200", "height=5", "T=0.1", "duration=0.45"];

pub fn run_scene(path: &Path, sets: &[&str]) -> Outcome {
    let scene = demwave::load_scene(path, sets).unwrap_or_else(|e| panic!("{e}"));
    match demwave::run(&scene, &RunOptions { out: None, quiet: true, ..Default::default() }) {
        Ok(o) => o,
        Err(RunError::Input(d)) => panic!("input error: {}", d.render(&scene.path, &scene.text)),
        Err(RunError::Failed(m)) => panic!("run failed: {m}"),
        Err(RunError::Script(m)) => panic!("script failed: {m}"),
        Err(RunError::Interrupted(m)) => panic!("{m}"),
    }
}

pub fn run_with(path: &Path, base: &[&str], extra: &[&str]) -> Outcome {
    let sets: Vec<&str> = base.iter().chain(extra).copied().collect();
    run_scene(path, &sets)
}

pub fn col<'a>(r: &'a Recorder, name: &str) -> &'a [f64] {
    r.column(name).unwrap_or_else(|| panic!("no column {name}; have {:?}", r.names))
}

/// Peak of |v| within [t0, t1], and its time refined by a parabola through
/// the three samples around the discrete peak.
pub fn peak_in(r: &Recorder, name: &str, t0: f64, t1: f64) -> (f64, f64) {
    let v = col(r, name);
    let mut best = None;
    for k in 0..v.len() {
        if r.t[k] >= t0 && r.t[k] <= t1 && v[k].is_finite() && best.map(|b: usize| v[k].abs() > v[b].abs()).unwrap_or(true) {
            best = Some(k);
        }
    }
    let k = best.expect("samples in window");
    if k == 0 || k + 1 >= v.len() {
        return (v[k].abs(), r.t[k]);
    }
    let (a, b, c) = (v[k - 1].abs(), v[k].abs(), v[k + 1].abs());
    let denom = a - 2.0 * b + c;
    let shift = if denom != 0.0 { 0.5 * (a - c) / denom } else { 0.0 };
    let h = r.t[k + 1] - r.t[k];
    (b - 0.25 * (a - c) * shift, r.t[k] + shift * h)
}

pub fn tmp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("demwave-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub fn write_scene(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Largest |other - reference| of column `name` over the other run's
/// samples inside the reference's time span (the reference linearly
/// interpolated: the two time steps differ), over the reference's peak.
pub fn relative_deviation(reference: &Recorder, other: &Recorder, name: &str) -> f64 {
    let (rt, rv) = (&reference.t, col(reference, name));
    let peak = rv.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mut worst = 0.0f64;
    for (&t, &v) in other.t.iter().zip(col(other, name)) {
        let k = rt.partition_point(|&s| s < t);
        if k == 0 || k >= rt.len() {
            continue;
        }
        let a = (t - rt[k - 1]) / (rt[k] - rt[k - 1]);
        worst = worst.max((rv[k - 1] * (1.0 - a) + rv[k] * a - v).abs());
    }
    worst / peak
}
