//! Material damping (a material's `damping` block): the damped site against
//! the closed form of a Kelvin-Voigt layer with mass drag on elastic rock,
//! the damped step against the central difference's stability limit, the
//! decay of a damped bar's standing wave, and the block's errors.

mod common;

use std::f64::consts::PI;

use common::{col, run_scene};
use demwave::io::record::Recorder;
use nalgebra::Complex;

fn site() -> std::path::PathBuf {
    common::root().join("scripts/site/layer_on_rock.dem")
}

/// The scaled site of `tests/site_response.rs`: 30 m wide, a 20 m soil
/// layer over 10 m of rock.
const SCALED: &[&str] = &["width=30", "H=20", "depth=30"];

/// (rho, cs) of the soil and the rock, measured on the pack.
fn layers(sets: &[&str]) -> ((f64, f64), (f64, f64)) {
    let scene = demwave::load_scene(&site(), sets).unwrap();
    let (packs, _) = demwave::measure::report(&scene).unwrap();
    let get = |name: &str| {
        let p = packs.iter().find(|p| p.name == name).unwrap_or_else(|| panic!("no layer {name}"));
        (p.rho, p.cs)
    };
    (get("ground/soil"), get("ground"))
}

/// |X(f)| of a history by the direct Fourier sum (any frequency, no grid).
fn spectrum(r: &Recorder, name: &str, f: f64) -> f64 {
    let x = col(r, name);
    let w = 2.0 * PI * f;
    let (mut re, mut im) = (0.0, 0.0);
    for (t, v) in r.t.iter().zip(x) {
        re += v * (w * t).cos();
        im -= v * (w * t).sin();
    }
    (re * re + im * im).sqrt()
}

/// The surface over outcrop motion of a layer `h` thick with shear modulus
/// `G (1 + i w beta)` and density `rho (1 - i alpha / w)` on elastic rock
/// of impedance `rho_r vr`: `1 / |cos kH + i a sin kH|`, `k^2 = rho (w^2 -
/// i w alpha) / (G (1 + i w beta))`, `a = G (1 + i w beta) k / (rho_r vr w)`.
fn kelvin_voigt(f: f64, h: f64, (rho, vs): (f64, f64), rock: (f64, f64), alpha: f64, beta: f64) -> f64 {
    let w = 2.0 * PI * f;
    let g = Complex::new(rho * vs * vs, rho * vs * vs * w * beta);
    layer_on_rock(w, h, Complex::new(rho, -rho * alpha / w), g, rock)
}

/// The same for a layer of density `rho` and shear modulus `g` (complex,
/// at the angular frequency `w`): `k = w sqrt(rho / g)`.
fn layer_on_rock(w: f64, h: f64, rho: Complex<f64>, g: Complex<f64>, (rho_r, vr): (f64, f64)) -> f64 {
    let k = w * (rho / g).sqrt();
    let a = g * k / (rho_r * vr * w);
    let i = Complex::new(0.0, 1.0);
    1.0 / ((k * h).cos() + i * a * (k * h).sin()).norm()
}

/// The largest of `f` over `n` frequencies evenly across `[lo, hi]`,
/// refined by a parabola through the three around it: (frequency, value).
fn peak(lo: f64, hi: f64, n: usize, f: impl Fn(f64) -> f64) -> (f64, f64) {
    let step = (hi - lo) / (n - 1) as f64;
    let v: Vec<f64> = (0..n).map(|k| f(lo + step * k as f64)).collect();
    let k = (1..n - 1).max_by(|&a, &b| v[a].total_cmp(&v[b])).unwrap();
    let (a, b, c) = (v[k - 1], v[k], v[k + 1]);
    let d = 0.5 * (a - c) / (a - 2.0 * b + c);
    (lo + step * (k as f64 + d), b - 0.25 * (a - c) * d)
}

#[test]
fn the_damped_site_follows_the_kelvin_voigt_closed_form_at_its_first_three_resonances() {
    // The shipped defaults: the soil 5 % at vs / 4H and 5 vs / 4H, the rock elastic.
    let sets: Vec<&str> = SCALED.to_vec();
    let scene = demwave::load_scene(&site(), &sets).unwrap();
    let soil = scene
        .materials
        .iter()
        .find(|m| m.name == "soil")
        .unwrap()
        .damping
        .and_then(|d| d.rayleigh())
        .expect("the soil is Rayleigh-damped by default");
    assert!(scene.materials.iter().find(|m| m.name == "rock").unwrap().damping.is_none());
    let (soil_layer, rock) = layers(&sets);
    let h = 20.0;
    let o = run_scene(&site(), &sets);
    let r = &o.recorder;
    let mut worst: (f64, f64) = (0.0, 0.0);
    for n in 1..=3 {
        let f_n = (2 * n - 1) as f64 * soil_layer.1 / (4.0 * h);
        let (lo, hi) = (0.8 * f_n, 1.2 * f_n);
        let (fc, ac) = peak(lo, hi, 801, |f| kelvin_voigt(f, h, soil_layer, rock, soil.alpha, soil.beta));
        let (fm, am) = peak(lo, hi, 801, |f| spectrum(r, "surface.ax", f) / spectrum(r, "rock.ax", f));
        let (df, da) = (fm / fc - 1.0, am / ac - 1.0);
        eprintln!(
            "damped site, resonance {n}: {fm:.4} Hz against {fc:.4} ({:+.2} %), amplification {am:.4} against {ac:.4} ({:+.2} %)",
            100.0 * df,
            100.0 * da
        );
        worst = (worst.0.max(df.abs()), worst.1.max(da.abs()));
    }
    assert!(
        worst.0 < 0.02 && worst.1 < 0.02,
        "largest deviation: frequency {:.2} %, amplification {:.2} %",
        100.0 * worst.0,
        100.0 * worst.1
    );
}

/// A bonded lattice block whose material has stiffness-proportional
/// damping `beta`, kicked at its centre (`common::stability::blow_up`).
const DAMPED_BLOCK: &str = r#"
param beta = 0 s
material rock {
  density = 2500 kg/m3  E_c = 1e9 Pa
  bond { E_b = 1e9 Pa }
  damping { alpha = 0 Hz  beta = beta }
}
pack block { material = rock  pattern = A  box = (0, 0, 10 m, 3 m)  radius = 0.25 m }
monitor E { record = kinetic }
run { duration = 40 ms }
"#;

#[test]
fn stiffness_damping_lowers_the_stable_step_as_the_central_difference_says() {
    let dir = common::tmp_dir("damped-step");
    let path = common::write_scene(&dir, "block.dem", DAMPED_BLOCK);
    let limit_of = |sets: &[&str]| demwave::compile(&demwave::load_scene(&path, sets).unwrap()).unwrap().dt_limit;
    let elastic = limit_of(&[]);
    // beta for a damping ratio of 0.5 at the highest frequency 2 / limit.
    let xi = 0.5;
    let beta = format!("beta={}", 2.0 * xi / (2.0 / elastic));
    let damped = limit_of(&[&beta]);
    let factor = (1.0 + xi * xi).sqrt() - xi;
    eprintln!("elastic limit {elastic:.4e} s, damped {damped:.4e} s: {:.4} of it, the formula {factor:.4}", damped / elastic);
    assert!((damped / elastic / factor - 1.0).abs() < 1e-9, "damped limit {damped} against {}", factor * elastic);
    // The blow-up step measured on both: the damped one blows up where its
    // own limit says, a clear step below the elastic one's.
    let (free, held) = (common::stability::blow_up(&path, &[], 0.2), common::stability::blow_up(&path, &[&beta], 0.2));
    free.assert_near("elastic block");
    held.assert_near("damped block (xi 0.5 at omega_max)");
    let (ratio_free, ratio_held) = (free.unstable / free.limit, held.unstable / held.limit);
    eprintln!(
        "blow-up over the limit: elastic {ratio_free:.3}, damped {ratio_held:.3}; damped / elastic blow-up {:.3}",
        held.unstable / free.unstable
    );
    assert!(
        held.unstable < 0.75 * free.unstable,
        "the damped block blows up at {:.4e} s, the elastic at {:.4e} s",
        held.unstable,
        free.unstable
    );
    assert!((ratio_held / ratio_free - 1.0).abs() < 0.1, "blow-up over limit: damped {ratio_held:.3}, elastic {ratio_free:.3}");
}

#[test]
fn measure_finds_the_declared_damping_ratio_of_each_damped_layer() {
    for (pattern, tolerance) in [("A", 0.03), ("B", 0.10)] {
        let p = format!("pattern={pattern}");
        let sets: Vec<&str> = SCALED.iter().copied().chain([p.as_str()]).collect();
        let scene = demwave::load_scene(&site(), &sets).unwrap();
        let (packs, _) = demwave::measure::report(&scene).unwrap();
        let damping = demwave::measure::damping_report(&scene, &packs).unwrap();
        // The soil only: the rock is elastic.
        assert_eq!(damping.iter().map(|d| d.name.as_str()).collect::<Vec<_>>(), ["ground/soil"]);
        let soil = scene.materials.iter().find(|m| m.name == "soil").unwrap().damping.unwrap();
        for &(f, measured, declared) in &damping[0].points {
            eprintln!(
                "Pattern {pattern}: damping ratio {measured:.4} at {f:.2} Hz, declared {declared:.4} ({:+.1} %)",
                100.0 * (measured / declared - 1.0)
            );
            assert!((declared - soil.ratio(f)).abs() < 1e-12);
            assert!((measured / declared - 1.0).abs() < tolerance, "Pattern {pattern}: {measured} at {f} Hz against {declared}");
        }
        // Three frequencies across the site's band (its resonances are at 2.5, 7.5 and 12.5 Hz).
        let f: Vec<f64> = damping[0].points.iter().map(|p| p.0).collect();
        assert!(f.len() == 3 && f[0] < 3.0 && f[2] > 9.0, "{f:?}");
    }
    // The command's JSON carries them too.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_demwave"))
        .args(["measure", site().to_str().unwrap(), "--json", "--set", "width=30", "--set", "H=20", "--set", "depth=30"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let points = v["damping"][0]["points"].as_array().unwrap();
    assert_eq!(points.len(), 3);
    assert!(points.iter().all(|p| p["measured"].as_f64().unwrap() > 0.03 && p["declared"].as_f64().unwrap() > 0.03), "{points:?}");
}

/// The site with frequency-independent damping in the soil, 3 % over 0.3
/// to 30 Hz.
const CONSTANT_Q: &[&str] = &["damping_form=constant", "xi_soil=0.03", "f_xi1=0.3Hz", "f_xi2=30Hz"];

#[test]
fn frequency_independent_damping_holds_its_ratio_and_the_complex_modulus_closed_form() {
    let path = site();
    // Against the mechanisms' own (causal, dispersive) modulus and against
    // the constant G (1 + 2 i xi), within 3 % on both packs. The random
    // pack's disks are half the site's default (radii 0.1 to 0.15 m): at
    // 0.2 to 0.3 m its third resonance (11.6 Hz, 17 m waves, 34 mean
    // diameters) lost 2.1 % of its amplification to scattering, -4.6 %
    // against G (1 + 2 i xi) with what the causal modulus takes.
    for (pattern, pack) in [("A", "r=0.25m"), ("B", "r_min=0.1m")] {
        let p = format!("pattern={pattern}");
        let sets: Vec<&str> = SCALED.iter().chain(CONSTANT_Q).copied().chain([p.as_str(), pack]).collect();
        let scene = demwave::load_scene(&path, &sets).unwrap();
        let q = scene.materials.iter().find(|m| m.name == "soil").unwrap().damping.and_then(|d| d.constant()).expect("constant Q");
        // Measured on the strip: within 10 % of 0.03 (0.027-0.033).
        let (packs, _) = demwave::measure::report(&scene).unwrap();
        let damping = demwave::measure::damping_report(&scene, &packs).unwrap();
        for &(f, measured, declared) in &damping[0].points {
            eprintln!("Pattern {pattern}, frequency-independent: damping ratio {measured:.4} at {f:.2} Hz, declared {declared}");
            assert!((0.027..=0.033).contains(&measured), "Pattern {pattern}: {measured} at {f} Hz");
        }
        // The site against the closed form with the complex modulus G (1 + 2 i xi).
        let soil = packs.iter().find(|p| p.name == "ground/soil").map(|p| (p.rho, p.cs)).unwrap();
        let rock = packs.iter().find(|p| p.name == "ground").map(|p| (p.rho, p.cs)).unwrap();
        let o = run_scene(&path, &sets);
        let r = &o.recorder;
        let h = 20.0;
        let g = soil.0 * soil.1 * soil.1;
        for n in 1..=3 {
            let f_n = (2 * n - 1) as f64 * soil.1 / (4.0 * h);
            let (lo, hi) = (0.8 * f_n, 1.2 * f_n);
            let shake = |f: f64| layer_on_rock(2.0 * PI * f, h, Complex::new(soil.0, 0.0), Complex::new(g, 2.0 * 0.03 * g), rock);
            let exact = |f: f64| {
                let (re, im) = q.modulus(f);
                layer_on_rock(2.0 * PI * f, h, Complex::new(soil.0, 0.0), Complex::new(g * re, g * im), rock)
            };
            let (fm, am) = peak(lo, hi, 801, |f| spectrum(r, "surface.ax", f) / spectrum(r, "rock.ax", f));
            let mut failed = Vec::new();
            for (what, closed) in [("G (1 + 2 i xi)", &shake as &dyn Fn(f64) -> f64), ("the mechanisms' own modulus", &exact)] {
                let (fc, ac) = peak(lo, hi, 801, closed);
                let (df, da) = (fm / fc - 1.0, am / ac - 1.0);
                eprintln!(
                    "Pattern {pattern}, resonance {n}, against {what}: {fm:.4} Hz against {fc:.4} ({:+.2} %), amplification {am:.4} against {ac:.4} ({:+.2} %)",
                    100.0 * df,
                    100.0 * da
                );
                if df.abs() >= 0.03 || da.abs() >= 0.03 {
                    failed.push(format!("Pattern {pattern}, resonance {n} against {what}"));
                }
            }
            assert!(failed.is_empty(), "{failed:?}");
        }
    }
}

#[test]
fn a_damped_site_under_gravity_stays_at_rest() {
    // The mechanisms act on the bonds' change since the dynamic stage
    // began: the static stress they start with does not creep.
    let dir = common::tmp_dir("damped-gravity");
    let text = std::fs::read_to_string(site()).unwrap();
    let text = text
        .replace("boundary bottom { kind = viscous  input_s = eq  motion = motion }", "boundary bottom { kind = viscous }")
        .replace("monitor rock    { outcrop = bottom         record = ax, vx }", "")
        .replace("run {", "gravity = (0, -9.81 m/s2)\nstatic { steps = 40000  ratio = 1e-6 }\nmonitor top { at = (width / 2, depth)  record = vx, vy }\nrun {");
    let path = common::write_scene(&dir, "gravity.dem", &text);
    std::fs::copy(common::root().join("scripts/site/synthetic.AT2"), dir.join("synthetic.AT2")).unwrap();
    for form in [&["damping_form=rayleigh"][..], CONSTANT_Q] {
        let sets: Vec<&str> = ["width=10", "H=10", "depth=20", "duration=1"].iter().chain(form).copied().collect();
        let o = run_scene(&path, &sets);
        let peak = |n: &str| col(&o.recorder, n).iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = ["surface.vx", "top.vx", "top.vy"].iter().map(|n| peak(n)).fold(0.0, f64::max);
        eprintln!("{form:?}: largest |v| {worst:.3e} m/s over 1 s after the static stage");
        assert!(worst < 1e-4, "{form:?}: the damped site moves at {worst} m/s");
    }
}

/// A disk resting on a held one under gravity, unbonded: dropped from the
/// touch, it rings about its rest overlap as a mass on the contact's
/// spring `kn`, damped by its dashpot `beta kn` alone.
const TWO_DISKS: &str = r#"
param beta = 0 s
material grain {
  disk_density = 2500 kg/m3  E_c = 1e8 Pa  friction = 0
  damping { alpha = 0 Hz  beta = beta }
}
pack pair { material = grain  pattern = A  box = (0, 0, 0.5 m, 1 m)  radius = 0.25 m  bonds = false }
group base = nearest(0.25, 0.25)
fix base x y rotation
fix all x rotation
gravity = (0, -9.81 m/s2)
static = none
monitor top { at = (0.25, 0.75)  record = vy }
run { duration = 0.15 s  dt = 2e-5 s }
"#;

#[test]
fn an_unbonded_contact_s_dashpot_decays_its_ringing_as_a_damped_oscillator() {
    let dir = common::tmp_dir("damped-contact");
    let path = common::write_scene(&dir, "pair.dem", TWO_DISKS);
    // kn = E_c (equal disks, unit thickness); m = rho pi r^2.
    let (kn, m) = (1e8, 2500.0 * PI * 0.25 * 0.25);
    let omega = (kn / m).sqrt();
    let xi = 0.05;
    let beta = format!("beta={}", 2.0 * xi / omega);
    let o = run_scene(&path, &[&beta]);
    let (t, v) = (&o.recorder.t, col(&o.recorder, "top.vy"));
    // The positive peaks of the velocity (refined by a parabola), and the
    // decrement between successive ones.
    let mut peaks = Vec::new();
    for k in 1..v.len() - 1 {
        if v[k] > 0.0 && v[k] >= v[k - 1] && v[k] > v[k + 1] {
            let (a, b, c) = (v[k - 1], v[k], v[k + 1]);
            let d = 0.5 * (a - c) / (a - 2.0 * b + c);
            peaks.push((t[k] + d * (t[1] - t[0]), b - 0.25 * (a - c) * d));
        }
    }
    assert!(peaks.len() >= 5, "{} peaks", peaks.len());
    let n = peaks.len() - 1;
    let decrement = (peaks[0].1 / peaks[n].1).ln() / n as f64;
    let measured = decrement / (4.0 * PI * PI + decrement * decrement).sqrt();
    let period = (peaks[n].0 - peaks[0].0) / n as f64;
    let expected_period = 2.0 * PI / (omega * (1.0 - xi * xi).sqrt());
    eprintln!(
        "unbonded contact: damping ratio {measured:.5} against {xi} ({:+.2} %), period {period:.5e} s against {expected_period:.5e} ({:+.2} %), over {n} cycles",
        100.0 * (measured / xi - 1.0),
        100.0 * (period / expected_period - 1.0)
    );
    assert!((measured / xi - 1.0).abs() < 0.03, "damping ratio {measured}");
    assert!((period / expected_period - 1.0).abs() < 0.01, "period {period}");
    // Elastic, it rings on undamped.
    let o = run_scene(&path, &[]);
    let v = col(&o.recorder, "top.vy");
    let (early, late) =
        (v[..v.len() / 4].iter().fold(0.0f64, |a, x| a.max(x.abs())), v[3 * v.len() / 4..].iter().fold(0.0f64, |a, x| a.max(x.abs())));
    assert!(late > 0.98 * early, "undamped ringing {early} -> {late}");
}

#[test]
fn a_bad_damping_block_is_refused_at_its_place() {
    let dir = common::tmp_dir("damping-errors");
    let base = "material rock {\n  density = 2400 kg/m3  E_c = 1e9 Pa\n  bond { E_b = 1e9 Pa }\n  BLOCK\n}\npack p { material = rock  box = (0, 0, 5, 5)  radius = 0.25 m }\nrun { duration = 0.01 s }\n";
    for (block, message) in [
        ("damping { rayleigh = (0.05, 12.5 Hz, 2.5 Hz) }", "4:24: the frequencies must be positive with f2 above f1"),
        ("damping { rayleigh = (0.05, 2.5 m, 12.5 Hz) }", "4:31: unit mismatch: f1 is a frequency (Hz), but this is a length (m)"),
        ("damping { rayleigh = (1.5, 2.5 Hz, 12.5 Hz) }", "4:25: the damping ratio must be at least 0 and below 1, got 1.5"),
        ("damping { alpha = 1 Hz  rayleigh = (0.05, 2.5 Hz, 12.5 Hz) }", "or the coefficients `alpha` and `beta`, not both"),
        ("damping { alpha = 1 s }", "4:21: unit mismatch: `alpha` is a frequency (Hz), but this is a time (s)"),
        ("damping { }", "4:3: the damping block of material `rock` is missing the required field `rayleigh`"),
        ("damping { rayleig = (0.05, 2.5 Hz, 12.5 Hz) }", "4:13: unknown field `rayleig` in the damping block of material `rock`"),
        ("damping { ratio = 0.03 }", "is missing the required field `band`"),
        ("damping { ratio = 0.03  band = (30 Hz, 0.3 Hz) }", "the band must be positive with f_hi above f_lo"),
        ("damping { ratio = 0.03  band = (0.01 Hz, 100 Hz) }", "the band spans 10000 times its lowest frequency; at most 1000"),
        ("damping { ratio = 0.6  band = (0.3 Hz, 30 Hz) }", "the damping ratio must be at least 0 and below 0.5"),
        (
            "damping { ratio = 0.03  band = (0.3 Hz, 30 Hz)  form = maxwell }",
            "`maxwell` is not a valid damping form; expected one of constant, rayleigh",
        ),
        (
            "damping { ratio = 0.03  band = (0.3 Hz, 30 Hz)  beta = 1 s }",
            "give either a frequency-independent `ratio` with its `band` or the coefficients",
        ),
        ("damping { rayleigh = (0.05, 2.5 Hz, 12.5 Hz)  form = rayleigh }", "`form` goes with `ratio` and `band`"),
        ("damping { beta = 1e-4 s }\n  damping { beta = 1e-4 s }", "5:3: a second `damping` block in material `rock`"),
        ("dampin { beta = 1e-4 s }", "unknown block `dampin` in a material"),
        // Numbers at the ends of the floating-point range: refused, not a
        // hang (an unbounded decomposition) nor a run with a NaN step.
        ("damping { ratio = 0.03  band = (1e-300 Hz, 1e-298 Hz) }", "4:34: no relaxation mechanisms fit this ratio over this band"),
        ("damping { ratio = 0.03  band = (1e300 Hz, 1e302 Hz) }", "no relaxation mechanisms fit this ratio over this band"),
        ("damping { beta = 1e300 s }", "bad.dem:1:1: material `rock`'s damping sets the step"),
        ("damping { rayleigh = (0.05, 1e-300 Hz, 1e-299 Hz) }", "material `rock`'s damping sets the step"),
    ] {
        let path = common::write_scene(&dir, "bad.dem", &base.replace("BLOCK", block));
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_demwave")).args(["check", path.to_str().unwrap()]).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{block}: {err}");
        assert!(err.contains("bad.dem:") && err.contains(message), "{block}: expected `{message}` in:\n{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}
