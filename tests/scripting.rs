//! Scripting issue: the Rhai boundary matches the built-in one; ratio
//! iteration (paper §2.2) and its accelerated variant; the input boundary.

mod common;
use common::*;
use demwave::scene::Side;
use demwave::script::calibrate::{calibrate, Method, Request};

const M: f64 = 0.5;
/// Scaled Pattern B bar for calibration: 100 m, the pulse 100 m long.
const CAL_BAR: &[&str] = &["length=100", "height=5", "T=0.1", "duration=0.3", "pattern=B", "lambda=1.5"];

fn sets(extra: &[&str]) -> Vec<(String, String)> {
    CAL_BAR.iter().chain(extra).map(|s| demwave::lang::parse_override(s).unwrap()).collect()
}

fn request(scene: &str, side: Side, monitor: &str, method: Method, beta0: f64, extra: &[&str]) -> Request {
    Request {
        scene: root().join(scene),
        sets: sets(extra),
        side,
        component: demwave::script::calibrate::Component::Normal,
        monitor: monitor.into(),
        eps: 0.001,
        method,
        beta0,
        max_iter: 30,
        m_in: None,
        out: tmp_dir("cal"),
    }
}

#[test]
fn rhai_viscous_boundary_matches_the_built_in_one() {
    let builtin = run_scene(&bar(), SMALL_BAR);
    let script = run_scene(&root().join("scripts/examples/viscous_in_rhai.dem"), SMALL_BAR);
    let mut worst: f64 = 0.0;
    for name in ["P3.vx", "P4.vx", "P5.vx", "P5.ux"] {
        for (a, b) in col(&builtin.recorder, name).iter().zip(col(&script.recorder, name)) {
            worst = worst.max((a - b).abs() / a.abs().max(1e-6));
        }
    }
    eprintln!("Rhai viscous boundary vs built-in: worst relative difference {worst:.3e}");
    assert!(worst <= 1e-9, "Rhai boundary differs from the built-in by {worst}");
    // The boundary does absorb (it is not a free end): peak M, not 2M.
    let p5 = col(&script.recorder, "P5.vx").iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!((p5 - M).abs() < 0.01 * M, "P5 peak {p5}");
}

#[test]
fn explicit_rhai_law_approximates_the_dashpot_at_small_beta() {
    let builtin = run_scene(&bar(), SMALL_BAR);
    let explicit = run_with(&root().join("scripts/examples/viscous_in_rhai.dem"), SMALL_BAR, &["law=explicit_step", "at=step"]);
    let a = col(&builtin.recorder, "P5.vx");
    let b = col(&explicit.recorder, "P5.vx");
    let worst = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    eprintln!("explicit Rhai dashpot vs semi-implicit: max |dv| {worst:.3e} m/s");
    assert!(worst < 0.02 * M, "explicit law off by {worst}");
    assert!(worst > 0.0, "explicit and semi-implicit updates cannot be identical");
}

#[test]
fn ratio_iteration_converges_from_both_sides_and_secant_is_faster() {
    let mut finals = Vec::new();
    for beta0 in [0.5, 2.0] {
        let c = calibrate(&request("scripts/paper/bar_lf_rv.dem", Side::Right, "P5.vx", Method::Ratio, beta0, &[])).unwrap();
        eprintln!("ratio iteration from beta {beta0}: {} runs, beta = {:.6}", c.rows.len(), c.rows.last().unwrap().beta);
        assert!(c.converged, "no convergence from {beta0}: {:?}", c.rows.last());
        assert!(c.rows.len() >= 5 && c.rows.len() <= 14, "{} runs from {beta0}", c.rows.len());
        finals.push(c.rows.last().unwrap().beta);
    }
    assert!((finals[0] - finals[1]).abs() < 0.01 * finals[0], "different optima {finals:?}");
    for beta0 in [0.5, 2.0] {
        let s = calibrate(&request("scripts/paper/bar_lf_rv.dem", Side::Right, "P5.vx", Method::Secant, beta0, &[])).unwrap();
        eprintln!("secant from beta {beta0}: {} runs, beta = {:.6}", s.rows.len(), s.rows.last().unwrap().beta);
        assert!(s.converged);
        assert!(s.rows.len() <= 4, "secant took {} runs", s.rows.len());
        assert!((s.rows.last().unwrap().beta - finals[0]).abs() < 0.01 * finals[0]);
    }
}

#[test]
fn calibrated_pattern_b_boundary_reflects_below_one_percent() {
    // Reflection = the difference between the bounded bar's history at 3/4
    // length and that of a bar twice as long (nothing returns within the
    // window), over the incident peak.
    let c = calibrate(&request("scripts/paper/bar_lf_rv.dem", Side::Right, "P5.vx", Method::Secant, 1.0, &[])).unwrap();
    let beta = c.rows.last().unwrap().beta;
    let reference = run_with(&root().join("tests/data/bar_probe.dem"), &[], &["length=200", "probe=75"]);
    let reflection = |beta: f64| {
        let b = format!("beta_p={beta}");
        let o = run_with(&root().join("tests/data/bar_probe.dem"), &[], &["length=100", "probe=75", &b]);
        let a = col(&o.recorder, "probe.vx");
        let r = col(&reference.recorder, "probe.vx");
        a.iter().zip(r).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / M
    };
    let calibrated = reflection(beta);
    let uncalibrated = reflection(1.0);
    eprintln!(
        "Pattern B lambda 1.5: reflection at 3/4 length {:.3} % (beta = 1) -> {:.3} % (beta = {beta:.4})",
        100.0 * uncalibrated,
        100.0 * calibrated
    );
    assert!(calibrated < 0.01, "calibrated reflection {calibrated}");
    assert!(calibrated < uncalibrated, "calibration did not reduce the reflection");
}

#[test]
fn input_boundary_calibration_matches_the_input_peak() {
    let c = calibrate(&request("scripts/paper/bar_input.dem", Side::Left, "P1.vx", Method::Ratio, 1.0, &[])).unwrap();
    assert!(c.input);
    assert!(c.converged);
    let last = c.rows.last().unwrap();
    eprintln!("input boundary (Pattern B): {} runs, beta = {:.6}, M_out = {:.6}", c.rows.len(), last.beta, last.m_out);
    assert!((last.m_out - M).abs() / M < 0.001 * 1.01, "driven disk peak {} vs M", last.m_out);
    // Pattern A needs no calibration: beta = 1 is already within eps.
    let a = calibrate(&request("scripts/paper/bar_input.dem", Side::Left, "P1.vx", Method::Ratio, 1.0, &["pattern=A"])).unwrap();
    assert_eq!(a.rows.len(), 1, "Pattern A input boundary needed {} runs", a.rows.len());
}

/// A Pattern B column, periodic along x, with a shear input at its base.
const SHEAR_BASE: &str = "\
param beta_s = 1.0
material m {
  density = 2000 kg/m3  E_c = 2000 * 200^2  kappa = 1  friction = 0
  bond { E_b = 2000 * 200^2  kappa = 1  radius_mult = 1 }
}
pack p { pattern = B  box = (0, 0, 6 m, 30 m)  r_min = 0.2 m  lambda = 1.5  seed = 1  periodic = x }
wave sv = raised_cosine(0.1, 0.1 s)
boundary bottom { kind = viscous  input_s = sv  beta_s = beta_s }
monitor B { at = (3 m, 0.2 m)  record = vx }
monitor mid { at = (3 m, 15 m)  record = vx }
run { duration = 0.25 s }
";

#[test]
fn a_shear_input_base_calibrates_its_beta_s_and_refuses_a_monitor_off_the_side() {
    let dir = tmp_dir("cal-shear");
    let path = write_scene(&dir, "shear.dem", SHEAR_BASE);
    let req = |monitor: &str| Request {
        scene: path.clone(),
        sets: Vec::new(),
        side: Side::Bottom,
        component: demwave::script::calibrate::Component::Shear,
        monitor: monitor.into(),
        eps: 0.001,
        method: Method::Secant,
        beta0: 1.0,
        max_iter: 10,
        m_in: None,
        out: dir.join("cal"),
    };
    let c = calibrate(&req("B.vx")).unwrap();
    let last = c.rows.last().unwrap();
    eprintln!("beta_s calibration: {} runs, beta_s = {:.5}, ratio {:.6} (M_in {})", c.rows.len(), last.beta, last.ratio, last.m_in);
    assert!(c.converged && c.param == "beta_s", "{:?}", last);
    assert!((last.m_in - 0.1).abs() < 1e-9, "M_in is the shear input's peak: {}", last.m_in);
    // The base disk's peak starts off the input's on a random pack.
    assert!((c.rows[0].ratio - 1.0).abs() > 0.002, "nothing to calibrate: {:?}", c.rows[0]);
    let off = calibrate(&req("mid.vx")).err().expect("a monitor in the middle of the model is refused");
    assert!(off.contains("monitor `mid` is not on the bottom side"), "{off}");
}
