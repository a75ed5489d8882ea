//! The viscous-spring boundary on the paper's external-source case
//! (docs/method.md §6, case 3.1), scaled: a bar fed through a viscous input
//! boundary on the left, with a viscous-spring boundary on the right.

mod common;
use common::*;

fn bar_input() -> std::path::PathBuf {
    root().join("scripts/paper/bar_input.dem")
}

/// 200 m x 5 m, T 0.1 s (the pulse is 100 m long), 2.5 s.
const SMALL: &[&str] = &["length=200", "height=5", "T=0.1", "duration=2.5"];
const M: f64 = 0.5;
const T: f64 = 0.1;

fn final_value(o: &demwave::plan::run::Outcome, name: &str) -> f64 {
    *col(&o.recorder, name).last().unwrap()
}

#[test]
fn external_source_arrives_evenly_peaks_at_theory_and_returns_to_rest() {
    let spring = run_with(&bar_input(), SMALL, &["right=viscous_spring"]);
    let dashpot = run_with(&bar_input(), SMALL, &["right=viscous"]);
    let theory = 0.5 * M * T;
    let mut arrivals = Vec::new();
    for p in ["P1", "P2", "P3", "P4", "P5"] {
        let ux = format!("{p}.ux");
        let (peak, _) = peak_in(&spring.recorder, &ux, 0.0, 2.5);
        let (_, t_v) = peak_in(&spring.recorder, &format!("{p}.vx"), 0.0, 0.5);
        let (end_s, end_d) = (final_value(&spring, &ux), final_value(&dashpot, &ux));
        eprintln!("{p}: vx peak at {t_v:.4} s; ux peak {peak:.5} m (theory {theory}); ux at 2.5 s: viscous-spring {end_s:.2e}, viscous {end_d:.5}");
        arrivals.push(t_v);
        // The pulse carries 0.5 M T of displacement past every point. On
        // the boundary itself (P5) the spring holds it back while the pulse
        // passes: measured 0.02335 m, 6.6 % low (K D u is 15 % of the
        // dashpot force there at L = 200 m).
        let tol = if p == "P5" { 0.08 } else { 0.01 };
        assert!((peak - theory).abs() < tol * theory, "{p}: peak displacement {peak}, theory {theory}");
        // With dashpots only, the bar stays where the pulse left it...
        assert!((end_d - theory).abs() < 0.02 * theory, "{p}: viscous boundary ends at {end_d}");
        // ...the springs pull it back (time constant 8 L / (alpha cp) = 0.64 s).
        assert!(end_s.abs() < 0.1 * theory, "{p}: viscous-spring boundary ends at {end_s}");
    }
    // Equal intervals of (length / 4) / cp = 0.05 s: between interior
    // monitors to 0.5 %; the end monitors' disks sit up to half a disk off
    // the quarter points, and the boundary's reflection shifts P5's peak
    // (measured 0.0495 and 0.0494 s).
    assert!((arrivals[3] - arrivals[1] - 0.1).abs() < 0.005 * 0.1, "P2 to P4 in {} s", arrivals[3] - arrivals[1]);
    for w in arrivals.windows(2) {
        assert!((w[1] - w[0] - 0.05).abs() < 0.02 * 0.05, "arrival interval {} s", w[1] - w[0]);
    }
}

/// The input boundary as a viscous-spring one too (eq. 18): its spring acts
/// on the displacement less the incident wave's, `u - u_in`.
#[test]
fn an_input_viscous_spring_boundary_lets_the_pulse_in_and_settles_between_its_targets() {
    let text = std::fs::read_to_string(bar_input()).unwrap();
    let dashpot_input = "  kind   = viscous\n  input  = pulse";
    assert!(text.contains(dashpot_input), "bar_input.dem's left boundary changed");
    let text = text.replacen(dashpot_input, "  kind   = viscous_spring\n  L      = length\n  alpha_n = alpha_n\n  input  = pulse", 1);
    let dir = tmp_dir("vs-input");
    let o = run_with(&write_scene(&dir, "bar_input_spring.dem", &text), SMALL, &["right=viscous_spring"]);
    let theory = 0.5 * M * T;
    let (p1, _) = peak_in(&o.recorder, "P1.vx", 0.0, 0.5);
    let (p3, _) = peak_in(&o.recorder, "P3.vx", 0.0, 0.5);
    let end = final_value(&o, "P3.ux");
    eprintln!("input spring: P1 vx peak {p1:.5}, P3 vx peak {p3:.5} m/s; P3 ux at 2.5 s {end:.6} m");
    // `+K D u_in` cancels the spring on the incoming wave: it enters at M.
    assert!((p1 - M).abs() < 1e-3 * M && (p3 - M).abs() < 1e-3 * M, "incident peaks {p1}, {p3}");
    // Afterwards the left spring pulls towards u_in = 0.5 M T, the equal
    // right one towards 0: the bar settles half way (measured 0.012507 m).
    assert!((end - 0.5 * theory).abs() < 0.02 * theory, "P3 ends at {end}, expected {}", 0.5 * theory);
}
