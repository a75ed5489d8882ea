//! Calibration on the true reflection (issue 17, item 3): on Pattern B and
//! C bars at 40 disks per wavelength, beta chosen by the reflection at a
//! monitor against a reference with the side out of reach reflects less
//! than beta chosen by the paper's boundary-peak criterion, in 4 runs.

mod common;
use common::*;
use demwave::measure::reflection;
use demwave::scene::Side;

fn peak_criterion_beta(sets: &[&str]) -> f64 {
    use demwave::script::calibrate::{calibrate, Component, Method, Request};
    let req = Request {
        scene: bar(),
        sets: sets.iter().map(|s| demwave::lang::parse_override(s).unwrap()).collect(),
        side: Side::Right,
        component: Component::Normal,
        monitor: "P5.vx".into(),
        eps: 1e-3,
        method: Method::Secant,
        beta0: 1.0,
        max_iter: 10,
        m_in: None,
        out: tmp_dir("calibrate-peak"),
    };
    calibrate(&req).unwrap().rows.last().unwrap().beta
}

#[test]
fn the_reflection_criterion_reflects_less_than_the_peak_criterion_on_patterns_b_and_c() {
    for pattern in ["B", "C"] {
        let p = format!("pattern={pattern}");
        let sets = ["length=100", "height=5", "T=0.02", "duration=0.2", p.as_str(), "lambda=1.5", "cp=1000"];
        let scene = demwave::load_scene(&bar(), &sets).unwrap();
        let by_reflection = reflection::calibrate(&scene, Side::Right, "P4.vx", 1.0, 4, &demwave::compile_unmeasured).unwrap();
        let beta_peak = peak_criterion_beta(&sets);
        let at_peak_beta = reflection::calibrate(&scene, Side::Right, "P4.vx", beta_peak, 1, &demwave::compile_unmeasured).unwrap();
        let (best, peak) = (by_reflection.best(), &at_peak_beta.rows[0]);
        eprintln!(
            "Pattern {pattern}: reflection criterion beta {:.4}, reflection {:.3} % in {} runs; peak criterion beta {beta_peak:.4}, reflection {:.3} %; beta 1: {:.3} %",
            best.beta,
            100.0 * best.reflection,
            by_reflection.rows.len(),
            100.0 * peak.reflection,
            100.0 * by_reflection.rows[0].reflection
        );
        // Measured: B 3.26 % (beta 0.872) against 3.40 % (0.856), beta 1
        // 7.54 %; C 5.43 % (0.876) against 5.55 % (0.896), beta 1 8.52 %.
        // A dashpot on a random edge cannot do much better at this
        // resolution (the absorbing layer: 0.23 %, tests/absorbing_layer.rs).
        assert_eq!(by_reflection.rows.len(), 4);
        assert!(best.reflection < peak.reflection, "Pattern {pattern}: {} against {}", best.reflection, peak.reflection);
        assert!(best.reflection < 0.7 * by_reflection.rows[0].reflection, "Pattern {pattern}: no better than beta 1");
    }
}

#[test]
fn an_input_boundary_is_refused_with_a_reason() {
    let scene =
        demwave::load_scene(&root().join("scripts/paper/bar_input.dem"), &["length=100", "height=5", "T=0.1", "duration=0.3"]).unwrap();
    let e = reflection::calibrate(&scene, Side::Left, "P2.vx", 1.0, 4, &demwave::compile_unmeasured).err().unwrap();
    assert!(e.contains("input boundary"), "{e}");
}

#[test]
fn a_side_without_dashpots_is_refused_at_its_kind_with_the_set_that_made_it() {
    // Both criteria: the error is at the side's `kind`, once with the
    // file's name, and names the `--set` its kind comes from.
    let scene = root().join("scripts/verify/point_source_box.dem");
    let text = std::fs::read_to_string(&scene).unwrap();
    let (line, row) = text.lines().enumerate().find(|(_, l)| l.starts_with("boundary right")).unwrap();
    let place = format!("point_source_box.dem:{}:{}: the right boundary is fixed", line + 1, row.find("kind = kind").unwrap() + 8);
    for criterion in ["peak", "reflection"] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_demwave"))
            .args(["calibrate", scene.to_str().unwrap(), "--set", "half=15", "--set", "sides=fixed"])
            .args(["--side", "right", "--monitor", "ring0.vx", "--criterion", criterion])
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{criterion}: {e}");
        assert!(e.contains(&place), "{criterion}: {place} in {e}");
        assert_eq!(e.matches("point_source_box.dem").count(), 1, "{criterion}: the path once: {e}");
        assert!(e.contains("--set sides=fixed") && !e.contains("--set half=15"), "{criterion}: {e}");
    }
}
