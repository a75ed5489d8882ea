//! Site response (scripts/site/layer_on_rock.dem): a layered ground in
//! one pack, its layers' measured speeds, the surface over the outcrop
//! motion against the closed form of a uniform elastic layer on elastic
//! rock, the spectra and transfer outputs, and a layered site under
//! gravity that starts at rest.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{col, run_scene, tmp_dir};

fn scene() -> PathBuf {
    common::root().join("scripts/site/layer_on_rock.dem")
}

/// The scaled site: 30 m wide, a 20 m soil layer over 10 m of rock (the
/// third resonance has 32 mean disk diameters a wavelength), elastic (the
/// damped site is `tests/material_damping.rs`'s).
const SCALED: &[&str] = &["width=30", "H=20", "depth=30", "xi_soil=0"];

fn demwave(args: &[&str]) -> (String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_demwave")).args(args).output().unwrap();
    let (so, se) = (String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned());
    assert!(out.status.success(), "demwave {args:?} failed:\n{se}");
    (so, se)
}

/// (rho, cs) of each layer, from `demwave measure --json`.
fn layers(sets: &[&str]) -> ((f64, f64), (f64, f64)) {
    let s = scene();
    let mut args = vec!["measure", s.to_str().unwrap(), "--json"];
    for x in sets {
        args.extend(["--set", x]);
    }
    let (json, _) = demwave(&args);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let get = |name: &str| {
        let p = v["packs"].as_array().unwrap().iter().find(|p| p["name"] == name).unwrap_or_else(|| panic!("no layer {name} in {json}"));
        (p["rho"].as_f64().unwrap(), p["cs"].as_f64().unwrap())
    };
    (get("ground/soil"), get("ground"))
}

/// Runs the scaled site and returns (frequency, amplification) of the raw
/// Fourier ratio surface.ax / rock.ax (the outcrop motion).
fn transfer(sets: &[&str], dir: &Path) -> Vec<(f64, f64)> {
    let s = scene();
    let out = dir.to_str().unwrap();
    let mut args = vec!["run", s.to_str().unwrap(), "--quiet", "--out", out];
    for x in sets {
        args.extend(["--set", x]);
    }
    demwave(&args);
    demwave(&["post", "transfer", out, "--from", "rock.ax", "--to", "surface.ax", "--smoothing", "0"]);
    let text = std::fs::read_to_string(dir.join("transfer.csv")).unwrap();
    assert!(text.starts_with("frequency,amplification\n"), "{}", &text[..40]);
    text.lines()
        .skip(1)
        .filter_map(|l| {
            let (f, a) = l.split_once(',')?;
            Some((f.parse().ok()?, a.parse().ok()?))
        })
        .collect()
}

/// The first three resonances against `f_n = (2n - 1) Vs / 4H` and the
/// peaks against `1 / alpha` (the closed form `1 / |cos kH + i alpha sin kH|`
/// at `kH = (2n - 1) pi / 2`).
fn check_resonances(pattern: &str) {
    let mut sets: Vec<&str> = SCALED.to_vec();
    let p = format!("pattern={pattern}");
    sets.push(&p);
    let ((rho_s, vs), (rho_r, vr)) = layers(&sets);
    let alpha = rho_s * vs / (rho_r * vr);
    let h = 20.0;
    let dir = tmp_dir(&format!("site-{pattern}"));
    let t = transfer(&sets, &dir);
    let closed = |f: f64| {
        let kh = 2.0 * std::f64::consts::PI * f * h / vs;
        1.0 / (kh.cos().powi(2) + (alpha * kh.sin()).powi(2)).sqrt()
    };
    for n in 1..=3 {
        let f_n = (2 * n - 1) as f64 * vs / (4.0 * h);
        // The largest ratio within a third of the spacing between resonances.
        let window = vs / (4.0 * h) * 2.0 / 3.0;
        let (f, a) = t.iter().copied().filter(|p| (p.0 - f_n).abs() < window).fold((0.0, 0.0), |b, p| if p.1 > b.1 { p } else { b });
        let (df, da) = (f / f_n - 1.0, a / closed(f_n) - 1.0);
        eprintln!(
            "Pattern {pattern}, resonance {n}: {f:.3} Hz against {f_n:.3} ({:+.2} %), amplification {a:.3} against {:.3} ({:+.2} %)",
            100.0 * df,
            closed(f_n),
            100.0 * da
        );
        assert!(df.abs() < 0.02, "resonance {n} at {f} Hz, closed form {f_n}");
        assert!(da.abs() < 0.05, "amplification {a} at resonance {n}, closed form {}", closed(f_n));
    }
    // Off resonance too: midway between the first two, where the closed form is ~1.
    let f_mid = vs / (2.0 * h);
    let a_mid = t.iter().min_by(|a, b| (a.0 - f_mid).abs().total_cmp(&(b.0 - f_mid).abs())).unwrap().1;
    eprintln!("Pattern {pattern}: at {f_mid:.3} Hz amplification {a_mid:.3} against {:.3}", closed(f_mid));
    assert!((a_mid / closed(f_mid) - 1.0).abs() < 0.05);
    // The labelled plot beside it.
    assert!(std::fs::read(dir.join("transfer.png")).unwrap().starts_with(b"\x89PNG"));
}

#[test]
fn the_lattice_site_resonates_at_the_closed_form_frequencies_and_amplitudes() {
    check_resonances("A");
}

#[test]
fn the_random_pack_site_resonates_at_the_closed_form_frequencies_and_amplitudes() {
    check_resonances("B");
}

#[test]
fn spectra_are_written_as_csv_with_a_period_column_and_a_labelled_png() {
    let dir = tmp_dir("site-spectra");
    let s = scene();
    let out = dir.to_str().unwrap();
    demwave(&["run", s.to_str().unwrap(), "--quiet", "--out", out, "--set", "width=10", "--set", "H=10", "--set", "depth=20"]);
    let (text, _) = demwave(&["post", "spectra", out, "--monitor", "surface.ax", "--monitor", "rock.ax", "--damping", "0.05"]);
    assert!(text.contains("surface.ax: peak PSA"), "{text}");
    let csv = std::fs::read_to_string(dir.join("spectra.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("period,surface.ax,rock.ax"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 100);
    assert!((rows[0][0] - 0.01).abs() < 1e-12 && (rows[99][0] - 10.0).abs() < 1e-9);
    // At a short period the PSA is the peak ground acceleration; the
    // soil amplifies the rock's motion near its resonance (0.2 s here).
    let pga = col(&run_scene(&scene(), &["width=10", "H=10", "depth=20"]).recorder, "rock.ax").iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!((rows[0][2] / pga - 1.0).abs() < 0.02, "PSA(0.01 s) {} against PGA {pga}", rows[0][2]);
    let at = |t: f64| rows.iter().min_by(|a, b| (a[0] - t).abs().total_cmp(&(b[0] - t).abs())).unwrap();
    assert!(at(0.2)[1] > 2.0 * at(0.2)[2], "surface {} rock {}", at(0.2)[1], at(0.2)[2]);
    assert!(std::fs::read(dir.join("spectra.png")).unwrap().starts_with(b"\x89PNG"));
    // `demwave plot`: histories against time.
    let png = dir.join("acc.png");
    let (said, _) = demwave(&["plot", out, "surface.ax", "rock.ax", "--out", png.to_str().unwrap()]);
    assert!(said.contains("acc.png written"), "{said}");
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    let bad = Command::new(env!("CARGO_BIN_EXE_demwave")).args(["plot", out, "surface.axx"]).output().unwrap();
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(2), "{err}");
    assert!(err.contains("no history `surface.axx`") && err.contains("did you mean `surface.ax`?"), "{err}");
}

#[test]
fn a_layered_site_under_gravity_starts_at_rest() {
    // Gravity, a static stage, free-field sides; no input wave. Without the
    // column's own equilibrium the sides would push the ground about.
    let sets = ["width=10", "H=10", "depth=20", "duration=0.3"];
    let dir = tmp_dir("site-gravity");
    let text = std::fs::read_to_string(scene()).unwrap();
    let text = text.replace("boundary bottom { kind = viscous  input_s = eq  motion = motion }", "boundary bottom { kind = viscous }")
        .replace("monitor rock    { outcrop = bottom         record = ax, vx }", "")
        .replace("run {", "gravity = (0, -9.81 m/s2)\nstatic { steps = 40000  ratio = 1e-6 }\nmonitor side { at = (0, 15 m)  record = vx, vy }\nmonitor top { at = (width / 2, depth)  record = vx, vy }\nrun {");
    let path = common::write_scene(&dir, "gravity.dem", &text);
    // The record the scene names, beside it.
    std::fs::copy(common::root().join("scripts/site/synthetic.AT2"), dir.join("synthetic.AT2")).unwrap();
    let o = run_scene(&path, &sets);
    let peak = |n: &str| col(&o.recorder, n).iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = ["surface.vx", "top.vx", "top.vy", "side.vx", "side.vy"].iter().map(|n| peak(n)).fold(0.0, f64::max);
    eprintln!("layered site under gravity, after its static stage: largest |v| {worst:.3e} m/s over 0.3 s");
    // The soil's own weight released at once would move it at ~ g H / vs = 0.5 m/s.
    assert!(worst < 1e-4, "the site moves at {worst} m/s");
}
