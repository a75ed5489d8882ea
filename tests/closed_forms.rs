//! Physics that only closed forms can check: Coulomb friction on a disk
//! sliding or resting on a fixed one (deceleration mu g, sticking below the
//! threshold angle, sliding above it at g (sin - mu cos)), the shear
//! dashpot's reflection (1 - beta_s) / (1 + beta_s) for an SV pulse, and
//! the static stage's reactions against the weight they carry.

mod common;
use common::*;

const G: f64 = 9.81;

/// Two steel disks, one on the other; the lower one fixed, the upper one
/// free to slide (its rotation fixed, so it slides instead of rolling).
/// Their contact is horizontal; `theta` tilts gravity, which makes it a
/// contact on a slope of `theta`.
const SLIDE: &str = r#"
param mu    = 0.5
param theta = 0
param F     = 0 N
param T     = 0.5 ms
param duration = 25 ms
material steel { density = 7800 kg/m3  E_c = 3e11 Pa  friction = mu }
pack pair { pattern = A  box = (0, 0, 0.5, 1)  radius = 0.25 }
group base = nearest(0.25, 0.25)
group slider = nearest(0.25, 0.75)
fix base x y rotation
fix slider rotation
gravity = (9.81 m/s2 * sin(theta), -9.81 m/s2 * cos(theta))
wave push = raised_cosine(F, T)
load slider { x = push }
monitor S { group = slider  record = vx, ux }
run { duration = duration }
"#;

/// The slider's mass: the lattice's disk density over its disk area.
fn slider_mass() -> f64 {
    7800.0 / std::f64::consts::FRAC_PI_4 * std::f64::consts::PI * 0.25 * 0.25
}

/// Least-squares slope of `v` against `t`.
fn slope(t: &[f64], v: &[f64]) -> f64 {
    let n = t.len() as f64;
    let (mt, mv) = (t.iter().sum::<f64>() / n, v.iter().sum::<f64>() / n);
    let num: f64 = t.iter().zip(v).map(|(a, b)| (a - mt) * (b - mv)).sum();
    let den: f64 = t.iter().map(|a| (a - mt) * (a - mt)).sum();
    num / den
}

#[test]
fn a_sliding_disk_decelerates_at_mu_g_and_then_sticks() {
    let dir = tmp_dir("friction-slide");
    // Settled under its weight first, so the normal force is m g throughout.
    let path = write_scene(&dir, "slide.dem", &format!("{SLIDE}static {{ steps = 200000  damping = 0.8  ratio = 1e-9 }}\n"));
    let (mu, v0, t_push) = (0.5, 0.05, 0.5e-3);
    let f = 2.0 * slider_mass() * v0 / t_push;
    for (dir_sign, case) in [(1.0, "+x"), (-1.0, "-x")] {
        let o = run_scene(&path, &[&format!("F={}", dir_sign * f)]);
        let r = &o.recorder;
        let (vx, ux) = (col(r, "S.vx"), col(r, "S.ux"));
        let v = |k: usize| dir_sign * vx[k];
        // Sliding ends where the velocity first changes sign.
        let stop = (1..vx.len()).find(|&k| r.t[k] > t_push && v(k) <= 0.0).expect("the disk never stopped");
        let t_stop = r.t[stop];
        let window: Vec<usize> = (0..stop).filter(|&k| r.t[k] > t_push + 1e-3 && r.t[k] < t_stop - 1e-3).collect();
        let ts: Vec<f64> = window.iter().map(|&k| r.t[k]).collect();
        let vs: Vec<f64> = window.iter().map(|&k| v(k)).collect();
        let a = -slope(&ts, &vs);
        // After the stop: held by static friction (the shear spring's own
        // oscillation, mu m g / ks = 3e-8 m, is all that moves).
        let u_stop = ux[stop];
        let creep = (stop..ux.len()).map(|k| (ux[k] - u_stop).abs()).fold(0.0, f64::max);
        let v_after = (stop + 10..vx.len()).map(|k| vx[k].abs()).fold(0.0, f64::max);
        eprintln!(
            "slide {case}: deceleration {a:.5} m/s2 (mu g = {:.5}), {} samples; stopped at {t_stop:.5} s; afterwards |v| <= {v_after:.2e} m/s, creep {creep:.2e} m",
            mu * G,
            ts.len()
        );
        assert!(ts.len() > 20, "{case}: too few samples while sliding");
        assert!((a - mu * G).abs() < 0.01 * mu * G, "{case}: deceleration {a} m/s2, mu g = {}", mu * G);
        assert!(creep < 1e-6, "{case}: the disk kept moving after it stopped: {creep:e} m");
        assert!(v_after < 0.02 * v0, "{case}: |v| {v_after:e} m/s after the stop");
    }
}

#[test]
fn a_disk_sticks_below_the_threshold_angle_and_slides_above_it() {
    let dir = tmp_dir("friction-slope");
    let mu: f64 = 0.5;
    // Below: tan theta = 0.8 mu. Settled on the slope, it stays.
    let below = (0.8 * mu).atan();
    let path = write_scene(&dir, "stick.dem", &format!("{SLIDE}static {{ steps = 400000  damping = 0.8  ratio = 1e-9 }}\n"));
    let o = run_scene(&path, &[&format!("theta={below}")]);
    let ux = col(&o.recorder, "S.ux");
    let moved = ux.iter().map(|u| (u - ux[0]).abs()).fold(0.0, f64::max);
    eprintln!("tan theta = 0.8 mu: moved {moved:.2e} m in 25 ms");
    assert!(moved < 1e-6, "below the threshold angle the disk slid {moved:e} m");
    // Above: tan theta = 1.25 mu, from rest (no static stage: the normal
    // force oscillates about m g cos theta, 40 times over the run, and the
    // mean acceleration is g (sin - mu cos)).
    let above = (1.25 * mu).atan();
    let path = write_scene(&dir, "slide.dem", &format!("{SLIDE}static = none\n"));
    let o = run_scene(&path, &[&format!("theta={above}"), "duration=20 ms"]);
    let r = &o.recorder;
    let a = slope(&r.t, col(r, "S.vx"));
    let expected = G * (above.sin() - mu * above.cos());
    eprintln!("tan theta = 1.25 mu: acceleration {a:.5} m/s2, g (sin - mu cos) = {expected:.5}");
    assert!((a - expected).abs() < 0.01 * expected, "acceleration {a} m/s2 on the slope, expected {expected}");
}

#[test]
fn an_sv_pulse_meets_the_shear_dashpot_with_beta_s() {
    // The paper bar moved along y only, rotations fixed: a chain whose
    // shear springs (ks + kbs Ab = E_c + E_b) carry a plane SV wave at
    // exactly cp, so `cs = cp` is the chain's own impedance.
    let dir = tmp_dir("sv-beta-s");
    let text = std::fs::read_to_string(bar()).unwrap();
    assert!(text.contains("fix all y\n") && text.contains("drive left { x = pulse }") && text.contains("  cp      = cp\n"));
    let text = text
        .replace("fix all y\n", "fix all x\nfix all rotation\n")
        .replace("drive left { x = pulse }", "drive left { y = pulse }")
        .replace("  cp      = cp\n", "  cp      = cp\n  cs      = cp\n")
        + "monitor S4 { at = (3 * length / 4, height / 2) record = vy }\nmonitor S5 { at = (length, height / 2) record = vy }\n";
    let path = write_scene(&dir, "bar_sv.dem", &text);
    let m = 0.5;
    for (beta_s, beta_p) in [(0.5, 2.0), (2.0, 0.5)] {
        let o = run_with(&path, SMALL_BAR, &[&format!("beta_s={beta_s}"), &format!("beta_p={beta_p}")]);
        let r = &o.recorder;
        let edge = col(r, "S5.vy").iter().map(|v| v.abs()).fold(0.0, f64::max);
        // At 3/4 of the 200 m bar the incident pulse has passed by 0.3 s
        // (it is 100 m long); the reflection arrives at 0.25 s + ...
        let s4 = col(r, "S4.vy");
        let back = (0..s4.len()).filter(|&k| r.t[k] > 0.3).map(|k| s4[k]).fold(0.0f64, |a, v| if v.abs() > a.abs() { v } else { a });
        let (edge_theory, back_theory) = (2.0 * m / (1.0 + beta_s), m * (1.0 - beta_s) / (1.0 + beta_s));
        eprintln!(
            "beta_s = {beta_s} (beta_p = {beta_p}): boundary peak {edge:.5} m/s (2 M / (1 + beta_s) = {edge_theory:.5}); reflected {back:+.5} m/s (theory {back_theory:+.5})"
        );
        assert!((edge - edge_theory).abs() < 0.01 * edge_theory, "boundary disk peak {edge} vs {edge_theory}");
        assert!((back - back_theory).abs() < 0.02 * back_theory.abs(), "reflected {back} vs {back_theory}");
    }
}
