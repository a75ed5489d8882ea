//! Measured speeds kept on disk, keyed by everything the strip is made of
//! (the pack's pattern, radii, seed, brick, bonding and its material) and
//! by what makes the measurement (this program's version and the method:
//! the measuring code itself), so a run does not measure the same pack
//! again, and an upgraded demwave never takes speeds an older one measured. The folder is
//! `$DEMWAVE_CACHE`, else `$XDG_CACHE_HOME/demwave`, else
//! `~/.cache/demwave`; `DEMWAVE_CACHE=off` turns it off. A cache that
//! cannot be read or written is skipped (the speeds are measured again).

use std::path::PathBuf;

use super::PackSpeeds;
use crate::model::state::fnv1a;
use crate::scene::Scene;

/// Bumped when the entries' form changes, so older entries are not read.
const VERSION: u32 = 3;

/// The method: the text of the code that builds and measures the strip.
/// Any change to it (strip length, pulse, the delay estimate) makes
/// another key, also between two builds of one version.
const METHOD: &[&str] = &[include_str!("strip.rs"), include_str!("mod.rs")];

/// The program's version, as the key holds it.
const PROGRAM: &str = env!("CARGO_PKG_VERSION");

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

fn method_hash() -> u64 {
    fnv1a(METHOD.concat().as_bytes())
}

/// What makes the measurement, at the head of every key's text.
fn key_text_prefix() -> String {
    format!("v{VERSION} demwave {PROGRAM} method {:016x}", method_hash())
}

/// FNV-1a of the pack's and its material's inputs, printed exactly.
pub fn key(scene: &Scene, pack: usize) -> String {
    let p = &scene.packs[pack];
    let m = &scene.materials[p.material];
    let text = format!(
        "{} | {:?} r{:e} s{:e} rmin{:e} l{:e} seed{} brick{:e},{:e} bonds{} gap{:e} | {:?} {:e} {:e} {:e} {:?}",
        key_text_prefix(),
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
    format!("speeds-{:016x}", fnv1a(text.as_bytes()))
}

/// Largest cache entry read (an entry is a few hundred bytes).
const MAX_ENTRY_BYTES: u64 = 64 << 10;

pub fn read(key: &str, name: &str) -> Option<PackSpeeds> {
    // Only a regular file, and only a small one: a FIFO or a device planted
    // in the cache folder must not block or fill memory.
    let bytes = crate::io::files::ReadAccess::anywhere().read(&folder()?.join(format!("{key}.json")), MAX_ENTRY_BYTES).ok()?;
    let text = String::from_utf8(bytes).ok()?;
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
    let written = crate::io::commit::write_fresh(&tmp, v.to_string().as_bytes());
    if written.is_ok() && std::fs::rename(&tmp, dir.join(format!("{key}.json"))).is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
}

#[cfg(test)]
mod tests {
    /// The key names the program's version and the measuring code's hash.
    #[test]
    fn the_key_covers_the_version_and_the_method() {
        let text = super::key_text_prefix();
        assert!(text.contains(super::PROGRAM) && text.contains(&format!("{:016x}", super::method_hash())), "{text}");
        assert!(super::METHOD.iter().all(|t| t.contains("fn ")));
    }
}
