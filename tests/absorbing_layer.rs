//! The absorbing layer (issue 17): the true reflection of the raised-cosine
//! pulse on bars of Patterns A, B and C at 40 disks per wavelength, against
//! bars twice as long made of the same pack (tests/common/reflection.rs).

mod common;
use common::reflection::Bar;

/// A layer `wavelengths` wide with the default profile.
fn layer(wavelengths: f64) -> String {
    format!("kind = absorbing_layer  rho = 2500  cp = 1000  width = {}", wavelengths * 20.0)
}

fn reflection(pattern: &str, lambda: f64, right: &str) -> f64 {
    let r = Bar { pattern, lambda, disks_per_wavelength: 40.0, right }.reflection();
    eprintln!(
        "Pattern {pattern} lambda {lambda}, {right}: reflection {:.4} % ({} disks; reference {})",
        100.0 * r.ratio,
        r.disks,
        r.reference_disks
    );
    r.ratio
}

#[test]
fn a_layer_two_wavelengths_wide_reflects_under_0_3_percent_on_patterns_b_and_c() {
    // Measured: B 1.5 0.229 %, C 1.5 0.227 % (the dashpot alone at beta 1:
    // 23.5 % and 11.9 %).
    for (pattern, lambda) in [("B", 1.5), ("C", 1.5)] {
        let with_layer = reflection(pattern, lambda, &layer(2.0));
        assert!(with_layer < 0.003, "Pattern {pattern}: {:.3} %", 100.0 * with_layer);
        let dashpot = reflection(pattern, lambda, "kind = viscous  rho = 2500  cp = 1000");
        assert!(dashpot > 10.0 * with_layer, "Pattern {pattern}: the dashpot alone {:.3} %", 100.0 * dashpot);
    }
}

#[test]
fn a_wider_layer_reflects_less_pattern_b_lambda_2() {
    // Measured: 0.868 % (1 wavelength), 0.429 % (2), 0.151 % (3); the
    // dashpot alone at beta 1 12.7 %.
    let r: Vec<f64> = [1.0, 2.0, 3.0].iter().map(|&w| reflection("B", 2.0, &layer(w))).collect();
    assert!(r[0] > r[1] && r[1] > r[2], "{r:?}");
    assert!(r[2] < 0.003, "three wavelengths: {:.3} %", 100.0 * r[2]);
    let dashpot = reflection("B", 2.0, "kind = viscous  rho = 2500  cp = 1000");
    assert!(dashpot > 20.0 * r[2], "the dashpot alone {:.3} %", 100.0 * dashpot);
}

#[test]
fn on_the_lattice_the_layer_beats_the_lumped_dashpot() {
    // Measured: the dashpot 2.070 %, a layer of 1 wavelength 0.039 %, of 2
    // wavelengths 0.022 %; without damping the layer is the dashpot moved
    // out (2.081 %). (Before the bonds' increments were damped at mid-step,
    // as the velocity's are, 0.147 % and 0.037 %.)
    let dashpot = reflection("A", 1.0, "kind = viscous  rho = 2500  cp = 1000");
    let one = reflection("A", 1.0, &layer(1.0));
    let two = reflection("A", 1.0, &layer(2.0));
    let undamped = reflection("A", 1.0, &format!("{}  damping_max = 0", layer(1.0)));
    assert!((dashpot - 0.0207).abs() < 0.002, "dashpot {dashpot}");
    assert!((undamped - dashpot).abs() < 0.1 * dashpot, "undamped layer {undamped} vs dashpot {dashpot}");
    assert!(one < 0.03 * dashpot && two < 0.7 * one && two < 0.0003, "one {one}, two {two}");
}

/// The reflection against the layer's strength (`damping_max` times
/// `width / cp`) and width, printed:
/// `cargo test --release --test absorbing_layer -- --ignored --nocapture`.
#[test]
#[ignore]
fn strength_sweep() {
    for (pattern, lambda) in [("A", 1.0), ("B", 1.5), ("B", 2.0), ("C", 1.5)] {
        for width in [0.5, 1.0, 2.0, 3.0] {
            for strength in [1.0, 2.0, 4.0, 8.0, 16.0] {
                let right = format!("{}  damping_max = {}", layer(width), strength * 1000.0 / (20.0 * width));
                reflection(pattern, lambda, &right);
            }
        }
    }
}

/// The reflection against the shift (times the default `damping_max`),
/// printed: `cargo test --release --test absorbing_layer shift_sweep --
/// --ignored --nocapture`.
#[test]
#[ignore]
fn shift_sweep() {
    for (pattern, lambda) in [("A", 1.0), ("B", 1.5), ("B", 2.0), ("C", 1.5)] {
        for width in [1.0, 2.0] {
            for factor in [0.0, 0.5, 1.0, 2.0, 4.0] {
                let right = format!("{}  shift = {}", layer(width), factor * 8.0 * 1000.0 / (20.0 * width));
                reflection(pattern, lambda, &right);
            }
        }
    }
}

#[test]
fn the_accuracy_study_measures_the_new_boundaries() {
    // The study's own bar (its reference twice as long), Pattern B lambda
    // 1.5 at 40 disks per wavelength: the layer reflects least, the
    // measured and the reflection-calibrated dashpots less than beta 1.
    use demwave::study::{measure, Bound};
    let point = |b: Bound| measure("bar", "B", 1.5, 40.0, 0.8, b).unwrap();
    let (viscous, measured, by_reflection, layer) =
        (point(Bound::Viscous), point(Bound::Measured), point(Bound::ReflectionCalibrated), point(Bound::Layer(4)));
    eprintln!(
        "study bar B 1.5, n 40: viscous {:.3} %, measured {:.3} %, reflection-calibrated {:.3} % (beta {:.3}), layer 2 wl {:.3} % ({:.2} s against {:.2} s)",
        100.0 * viscous.reflection_ratio,
        100.0 * measured.reflection_ratio,
        100.0 * by_reflection.reflection_ratio,
        by_reflection.beta,
        100.0 * layer.reflection_ratio,
        layer.wall_seconds,
        viscous.wall_seconds
    );
    assert!(layer.reflection_ratio < 0.003, "layer {}", layer.reflection_ratio);
    assert!(measured.reflection_ratio < viscous.reflection_ratio && by_reflection.reflection_ratio < viscous.reflection_ratio);
    assert_eq!(by_reflection.boundary, Bound::ReflectionCalibrated);
    // The plane column takes the measured dashpot at its input base.
    let plane = measure("plane", "B", 1.5, 40.0, 0.8, Bound::Measured).unwrap();
    assert!(plane.reflection_ratio.is_finite());
}

#[test]
fn bad_layer_fields_are_located_errors_and_a_huge_damping_holds_still() {
    use common::script::{demwave, stderr};
    let dir = common::tmp_dir("layer-fields");
    let scene = |right: &str, pack_extra: &str| {
        format!(
            "material rock {{ density = 2500 kg/m3  E_c = 1.25e9 Pa  bond {{ E_b = 1.25e9 Pa }} }}\n\
             pack p {{ pattern = B  box = (0, 0, 20, 4)  r_min = 0.2  lambda = 1.5  seed = 1  brick = (4, 4) {pack_extra} }}\n\
             wave pulse = raised_cosine(0.5, 0.01)\ndrive left {{ x = pulse }}\n\
             boundary right {{ {right} }}\nmonitor m {{ at = (15, 2)  record = vx }}\nrun {{ duration = 0.03 }}\n"
        )
    };
    for (right, extra, needle) in [
        ("kind = absorbing_layer", "", "needs its `width`"),
        ("kind = absorbing_layer  width = -2 m", "", "`width` must be positive, got -2"),
        ("kind = absorbing_layer  width = 4  power = 9", "", "`power` (9) must be at most 8"),
        ("kind = absorbing_layer  width = 4  damping_max = 3 m", "", "unit mismatch"),
        ("kind = absorbing_layer  width = 1e9", "", "over a thousand times the model's size"),
        ("kind = absorbing_layer  width = 1e-6", "", "its width, 1e-6 m, holds no disk"),
        ("kind = absorbing_layer  width = 4  shift = 2 m", "", "unit mismatch"),
        ("kind = absorbing_layer  width = 4  shift = -1 Hz", "", "`shift` must be zero or positive"),
        ("kind = absorbing_layer  width = 4  closure = spring", "", "`spring` is not a valid layer closure"),
        ("kind = absorbing_layer  width = 4  closure = viscous_spring", "", "missing the required field `L`"),
        ("kind = viscous", "origin = (1e12, 0)", "more than a thousand box sizes"),
        ("kind = viscous", "tiled_rows = 2", "tiled_rows"),
        // A layer closed by the free field takes its column from the one pack.
        (
            "kind = absorbing_layer  width = 4  closure = free_field } pack q { pattern = B  box = (0, 4, 20, 8)  r_min = 0.2  lambda = 1.5  seed = 2",
            "",
            "the scene must have one pack",
        ),
        // ... and its column is vertical.
        ("kind = viscous } boundary bottom { kind = absorbing_layer  width = 1  closure = free_field", "", "is a left or right side"),
    ] {
        let path = common::write_scene(&dir, "bad.dem", &scene(right, extra));
        let o = demwave(&["check", path.to_str().unwrap()], &dir);
        assert_eq!(o.status.code(), Some(2), "{right}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle) && stderr(&o).contains("bad.dem:"), "{right}: {}", stderr(&o));
    }
    for right in [
        "kind = absorbing_layer  width = 4  damping_max = 1e12 Hz",
        "kind = absorbing_layer  width = 4  damping_max = 1e12 Hz  shift = 1e15 Hz  closure = viscous_spring  L = 1e-3",
    ] {
        let path = common::write_scene(&dir, "stiff.dem", &scene(right, ""));
        let o = demwave(&["run", path.to_str().unwrap(), "--quiet", "--out", dir.join("out").to_str().unwrap()], &dir);
        assert_eq!(o.status.code(), Some(0), "{right}: {}", stderr(&o));
    }
}

#[test]
fn a_layer_on_a_pack_with_no_bond_is_refused_and_says_what_to_take() {
    use common::script::{demwave, stderr};
    // The layer absorbs by relaxing bonds; on an unbonded pack it would be
    // the mass-proportional damping alone (12-25 % on these bars).
    let dir = common::tmp_dir("layer-unbonded");
    let scene = |right: &str| {
        format!(
            "material rock {{ density = 2500 kg/m3  E_c = 1e9 Pa }}\n\
             pack p {{ pattern = A  box = (0, 0, 20, 2)  radius = 0.25 }}\n\
             wave pulse = raised_cosine(0.001, 0.02)\ndrive left {{ x = pulse }}\n\
             boundary right {{ {right}  cp = 600 m/s  cs = 400 m/s  rho = 2500 kg/m3 }}\nmonitor m {{ at = (10, 1)  record = vx }}\nrun {{ duration = 0.02 }}\n"
        )
    };
    let path = common::write_scene(&dir, "unbonded.dem", &scene("kind = absorbing_layer  width = 4 m"));
    let o = demwave(&["check", path.to_str().unwrap()], &dir);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for needle in ["unbonded.dem:5:1:", "absorbing layer right: none of its", "disks is bonded", "take `kind = viscous`"] {
        assert!(err.contains(needle), "lacks `{needle}`: {err}");
    }
    let path = common::write_scene(&dir, "viscous.dem", &scene("kind = viscous"));
    let o = demwave(&["check", path.to_str().unwrap()], &dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}
