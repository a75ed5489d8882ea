//! Measured speeds kept on disk, keyed by everything the strip is made of
//! (the pack's pattern, radii, seed, brick, bonding and its material), so
//! a run does not measure the same pack again. The folder is
//! `$DEMWAVE_CACHE`, else `$XDG_CACHE_HOME/demwave`, else
//! `~/.cache/demwave`; `DEMWAVE_CACHE=off` turns it off. A cache that
//! cannot be read or written is skipped (the speeds are measured again).

use std::path::PathBuf;

use super::PackSpeeds;
use crate::scene::Scene;

/// Bumped when the measurement changes, so older entries are not read.
const VERSION: u32 = 2;

fn folder() -> Option<PathBuf> {
    match std::env::var_os("DEMWAVE_CACHE") {
        Some(v) if v == "off" => None,
        Some(v) => Some(PathBuf::from(v)),
        None => std::env::var_os("XDG_CACHE_HOME")
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
            .map(|d| d.join("demwave")),
    }
}

/// FNV-1a of the pack's and its material's inputs, printed exactly.
pub fn key(scene: &Scene, pack: usize) -> String {
    let p = &scene.packs[pack];
    let m = &scene.materials[p.material];
    let text = format!(
        "v{VERSION} {:?} r{:e} s{:e} rmin{:e} l{:e} seed{} brick{:e},{:e} bonds{} gap{:e} | {:?} {:e} {:e} {:e} {:?}",
        p.pattern,
        p.radius,
        p.spacing,
        p.r_min,
        p.lambda,
        p.seed,
        p.brick[0],
        p.brick[1],
        p.bonds,
        p.bond_gap,
        m.density,
        m.e_c,
        m.kappa,
        m.friction,
        m.bond.as_ref().map(|b| (b.e_b, b.kappa, b.radius_mult))
    );
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in text.bytes() {
        h ^= byte as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("speeds-{h:016x}")
}

pub fn read(key: &str, name: &str) -> Option<PackSpeeds> {
    let text = std::fs::read_to_string(folder()?.join(format!("{key}.json"))).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    // Bit patterns: a decimal round trip could change the last bit, and a
    // run from the cache must be the run that measured.
    let f = |k: &str| v[k].as_u64().map(f64::from_bits).filter(|x| x.is_finite() && *x > 0.0);
    Some(PackSpeeds {
        name: name.to_string(),
        rho: f("rho")?,
        cp: f("cp")?,
        cs: f("cs")?,
        cp_eq11: f("cp_eq11")?,
        cs_eq11: f("cs_eq11")?,
        strip_disks: v["strip_disks"].as_u64()? as usize,
    })
}

/// Writes the entry whole or not at all (a temporary file renamed).
pub fn write(key: &str, s: &PackSpeeds) {
    let Some(dir) = folder() else { return };
    if std::fs::create_dir_all(&dir).is_err() {
        return;
    }
    let v = serde_json::json!({
        "rho": s.rho.to_bits(), "cp": s.cp.to_bits(), "cs": s.cs.to_bits(),
        "cp_eq11": s.cp_eq11.to_bits(), "cs_eq11": s.cs_eq11.to_bits(), "strip_disks": s.strip_disks,
    });
    let tmp = dir.join(format!("{key}.{}.partial", std::process::id()));
    if std::fs::write(&tmp, v.to_string()).is_ok() && std::fs::rename(&tmp, dir.join(format!("{key}.json"))).is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
}
