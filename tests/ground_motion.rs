//! Ground motions as data (issue: real earthquake records in): AT2
//! records, tables of a declared quantity and unit, exact integration,
//! baseline correction, the input sign convention, outcrop / within /
//! incident inputs, and acceleration monitors.

mod common;

use std::process::Command;

use common::{col, run_scene, tmp_dir, write_scene};
use demwave::scene::WaveShape;

const G: f64 = 9.80665;

/// An AT2 file of `a(t)` in g, `n` samples every `dt`.
fn at2(a: impl Fn(f64) -> f64, n: usize, dt: f64) -> String {
    let mut s = "PEER NGA STRONG MOTION DATABASE RECORD\nTEST, closed form\nACCELERATION TIME SERIES IN UNITS OF G\n".to_string();
    s += &format!("NPTS=  {n}, DT=   {dt:.6} SEC\n");
    for k in 0..n {
        s += &format!("  {:.10E}", a(k as f64 * dt));
        if k % 5 == 4 {
            s.push('\n');
        }
    }
    s.push('\n');
    s
}

/// A lattice column 2 m wide and 20 m tall with a bottom input: the scene
/// text around a `wave` definition and the bottom boundary's input fields.
fn column_scene(wave: &str, bottom: &str, extra: &str) -> String {
    format!(
        "param r = 0.25 m\n\
         material m {{ density = 2000 kg/m3  E_c = 2000 * 200^2  kappa = 1  friction = 0  bond {{ E_b = 2000 * 200^2  kappa = 1  radius_mult = 1 }} }}\n\
         pack p {{ pattern = A  box = (0, 0, 2 m, 20 m)  radius = r  periodic = x }}\n\
         {wave}\n\
         boundary bottom {{ kind = viscous  {bottom} }}\n\
         monitor mid {{ at = (1 m, 10 m)  record = vx, vy, ax }}\n\
         monitor low {{ at = (1 m, 0.25 m)  record = vx }}\n\
         {extra}\n\
         run {{ duration = 0.3 s }}\n"
    )
}

fn scene_of(dir: &std::path::Path, text: &str) -> demwave::scene::Scene {
    let p = write_scene(dir, "s.dem", text);
    demwave::load_scene(&p, &[]).unwrap_or_else(|e| panic!("{e}"))
}

fn motion(scene: &demwave::scene::Scene) -> &demwave::scene::Motion {
    match &scene.waves[0].shape {
        WaveShape::Motion(m) => m,
        s => panic!("not a motion: {s:?}"),
    }
}

#[test]
fn an_at2_record_integrates_to_its_closed_form_velocity() {
    // a = A sin(2 pi t / T) g: v = A g T / (2 pi) (1 - cos(2 pi t / T)).
    let dir = tmp_dir("at2-sine");
    let (amp, period, dt) = (0.2, 0.5, 0.5 / 2000.0);
    std::fs::write(dir.join("rec.AT2"), at2(|t| amp * (2.0 * std::f64::consts::PI * t / period).sin(), 3001, dt)).unwrap();
    let s = scene_of(&dir, &column_scene("wave eq { data = record(\"rec.AT2\")  baseline = none }", "input_s = eq", ""));
    let w = &s.waves[0];
    let closed = |t: f64| amp * G * period / (2.0 * std::f64::consts::PI) * (1.0 - (2.0 * std::f64::consts::PI * t / period).cos());
    let peak = 2.0 * amp * G * period / (2.0 * std::f64::consts::PI);
    let mut worst = 0.0f64;
    for k in 0..=6000 {
        let t = k as f64 * 0.75 / 6000.0; // between samples too
        worst = worst.max((w.value(t) - closed(t)).abs());
    }
    eprintln!("AT2 sine: velocity off by {:.3e} of its peak", worst / peak);
    assert!(worst < 1e-6 * peak, "velocity off by {:.3e} of its peak", worst / peak);
    // The acceleration is the record's, in m/s2.
    assert!((w.derivative(0.125) - amp * G).abs() < 1e-6 * amp * G);
}

#[test]
fn a_baseline_correction_brings_the_ground_to_rest() {
    // A pulse on an offset and a drift: uncorrected the ground keeps moving.
    let dir = tmp_dir("at2-drift");
    let a = |t: f64| 0.3 * (-((t - 1.0) / 0.15f64).powi(2)).exp() * (12.0 * t).sin() + 0.004 + 0.001 * t;
    std::fs::write(dir.join("rec.AT2"), at2(a, 801, 0.005)).unwrap();
    for (baseline, corrected) in [("none", false), ("linear", true), ("quadratic", true)] {
        let s =
            scene_of(&dir, &column_scene(&format!("wave eq {{ data = record(\"rec.AT2\")  baseline = {baseline} }}"), "input_s = eq", ""));
        let m = motion(&s);
        let peak = |x: &[f64]| x.iter().fold(0.0f64, |p, v| p.max(v.abs()));
        let (v_end, d_end) = (m.vel.last().unwrap().abs() / peak(&m.vel), m.disp.last().unwrap().abs() / peak(&m.disp));
        eprintln!("baseline {baseline}: final velocity {v_end:.3e}, displacement {d_end:.3e} of their peaks; {}", m.note);
        if corrected {
            assert!(v_end < 1e-6 && d_end < 1e-6, "{baseline}: {v_end:e} {d_end:e}");
            // The motion's own exact integral at the record's end agrees.
            assert!(s.waves[0].value(m.duration()).abs() < 1e-6 * peak(&m.vel));
        } else {
            assert!(v_end > 0.1 && d_end > 0.5, "the drift shows without a correction: {v_end} {d_end}");
        }
    }
}

#[test]
fn tables_take_a_quantity_and_a_unit_and_a_mismatch_names_the_declaration() {
    let dir = tmp_dir("table-units");
    // Acceleration in cm/s2: a constant 100 cm/s2 for 1 s is 1 m/s at its end.
    let rows: String = (0..=100).map(|k| format!("{},{}\n", k as f64 * 0.01, 100.0)).collect();
    std::fs::write(dir.join("acc.csv"), format!("t,a\n{rows}")).unwrap();
    let s = scene_of(
        &dir,
        &column_scene(
            "wave eq { data = table(\"acc.csv\")  quantity = acceleration  unit = \"cm/s2\"  baseline = none }",
            "input_s = eq",
            "",
        ),
    );
    assert!((s.waves[0].value(1.0) - 1.0).abs() < 1e-12, "{}", s.waves[0].value(1.0));
    assert!((s.waves[0].value(0.5) - 0.5).abs() < 1e-12);
    // A velocity unit on an acceleration: the error names both places.
    let bad = write_scene(
        &dir,
        "bad.dem",
        &column_scene("wave eq { data = table(\"acc.csv\")\n  quantity = acceleration\n  unit = \"cm/s\" }", "input_s = eq", ""),
    );
    let out = Command::new(env!("CARGO_BIN_EXE_demwave")).arg("check").arg(&bad).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("bad.dem:6:"), "points at the use: {err}");
    assert!(err.contains("`cm/s` is not a unit of acceleration") && err.contains("declared `acceleration` at 5:"), "{err}");
    assert!(err.contains("write `quantity = velocity`"), "{err}");
}

#[test]
fn bad_records_are_refused_with_their_line() {
    let dir = tmp_dir("at2-bad");
    let good = at2(|t| t, 10, 0.01);
    let cases = [
        (good.replace("NPTS=  10", "NPTS=  12"), "the header gives NPTS = 12, the file holds 10 samples"),
        (good.replace("NPTS=  10, DT=   0.010000 SEC", "garbage"), "line 4"),
        (good.replace("NPTS=  10", "NPTS=  99999999999"), "NPTS = 99999999999 must be between 2 and"),
        (format!("{good}  abc\n"), "`abc` is not a number"),
        ("PEER\n".to_string(), "4 header lines"),
    ];
    for (k, (text, want)) in cases.iter().enumerate() {
        std::fs::write(dir.join(format!("r{k}.AT2")), text).unwrap();
        let p = write_scene(&dir, &format!("s{k}.dem"), &column_scene(&format!("wave eq = record(\"r{k}.AT2\")"), "input_s = eq", ""));
        let out = Command::new(env!("CARGO_BIN_EXE_demwave")).arg("check").arg(&p).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "case {k}: {err}");
        assert!(err.contains(want), "case {k}: expected `{want}` in {err}");
        assert!(err.contains(&format!("s{k}.dem:4:")), "case {k} points at the wave: {err}");
    }
}

/// Peak of a column with its sign.
fn signed_peak(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, |p, x| if x.abs() > p.abs() { x } else { p })
}

#[test]
fn a_positive_tangential_input_moves_the_ground_along_plus_x_and_plus_y() {
    let dir = tmp_dir("sign");
    // Bottom and top: +x. A lattice strip periodic along x.
    for side in ["bottom", "top"] {
        let text = column_scene("wave sv = raised_cosine(0.1, 0.05 s)", "free", "")
            .replace("boundary bottom { kind = viscous  free }", &format!("boundary {side} {{ kind = viscous  input_s = sv }}"));
        let o = run_scene(&write_scene(&dir, &format!("{side}.dem"), &text), &[]);
        let p = signed_peak(col(&o.recorder, "mid.vx"));
        eprintln!("{side} input_s = +0.1: ground vx peak {p:+.4}");
        assert!(p > 0.09 && p < 0.11, "{side}: {p}");
    }
    // Left and right: +y. A lattice strip periodic along y.
    for side in ["left", "right"] {
        let text = column_scene("wave sv = raised_cosine(0.1, 0.05 s)", "free", "")
            .replace("box = (0, 0, 2 m, 20 m)  radius = r  periodic = x", "box = (0, 0, 20 m, 2 m)  radius = r  periodic = y")
            .replace("boundary bottom { kind = viscous  free }", &format!("boundary {side} {{ kind = viscous  input_s = sv }}"))
            .replace("at = (1 m, 10 m)", "at = (10 m, 1 m)")
            .replace("at = (1 m, 0.25 m)", "at = (0.25 m, 1 m)");
        let o = run_scene(&write_scene(&dir, &format!("{side}.dem"), &text), &[]);
        let p = signed_peak(col(&o.recorder, "mid.vy"));
        eprintln!("{side} input_s = +0.1: ground vy peak {p:+.4}");
        assert!(p > 0.09 && p < 0.11, "{side}: {p}");
    }
}

#[test]
fn an_outcrop_motion_is_twice_the_incident_wave_and_a_within_motion_moves_the_base() {
    let dir = tmp_dir("motion-kinds");
    let run = |motion: &str| {
        let text = column_scene("wave sv = raised_cosine(0.1, 0.05 s)", &format!("input_s = sv  motion = {motion}"), "");
        run_scene(&write_scene(&dir, &format!("{motion}.dem"), &text), &[])
    };
    let (incident, outcrop, within) = (run("incident"), run("outcrop"), run("within"));
    // Linear ground: the outcrop input's histories are the incident one's halved.
    let (a, b) = (col(&incident.recorder, "mid.vx"), col(&outcrop.recorder, "mid.vx"));
    let worst = a.iter().zip(b).map(|(x, y)| (0.5 * x - y).abs()).fold(0.0, f64::max);
    // (To 1e-6, not to the bit: a bonded lattice pair's contact acts in
    // compression only, so the lattice is linear to second order in the
    // motion; the halved input's histories differ by 2e-8 of the peak.)
    eprintln!("outcrop against half the incident: {:.3e} of the peak", worst / signed_peak(a).abs());
    assert!(worst <= 1e-6 * signed_peak(a).abs(), "outcrop is not half the incident: {worst:e}");
    // Within: the base disk moves with the record itself.
    let low = col(&within.recorder, "low.vx");
    let dt = within.summary["dt"].as_f64().unwrap();
    let mut off = 0.0f64;
    for (k, v) in low.iter().enumerate().skip(1) {
        // Recorded at t_k; the rigid base sets the half-step velocity t_k - dt/2.
        let t = within.recorder.t[k] - 0.5 * dt;
        off = off.max((v - demwave::waves::raised_cosine(t, 0.1, 0.05)).abs());
    }
    eprintln!("within: base vx off the record by {off:.3e} m/s");
    assert!(off < 1e-12, "{off}");
    // And a rigid base reflects what comes down: the mid-height disk sees the
    // pulse come back from the free top, and then again from the base.
    let late = col(&within.recorder, "mid.vx")
        .iter()
        .zip(&within.recorder.t)
        .filter(|(_, t)| **t > 0.25)
        .map(|(v, _)| v.abs())
        .fold(0.0, f64::max);
    let late_incident = col(&incident.recorder, "mid.vx")
        .iter()
        .zip(&incident.recorder.t)
        .filter(|(_, t)| **t > 0.25)
        .map(|(v, _)| v.abs())
        .fold(0.0, f64::max);
    eprintln!("after 0.25 s: within {late:.4}, incident (absorbing base) {late_incident:.2e} m/s");
    assert!(late > 0.05 && late_incident < 0.1 * late, "{late} {late_incident}");
}

#[test]
fn acceleration_monitors_record_the_integrators_own_velocity_change() {
    let dir = tmp_dir("ax");
    let text =
        column_scene("wave sv = raised_cosine(0.1, 0.05 s)", "input_s = sv", "monitor rock { outcrop = bottom  record = vx, ax, ux }");
    let o = run_scene(&write_scene(&dir, "ax.dem", &text), &[]);
    let (v, a) = (col(&o.recorder, "mid.vx"), col(&o.recorder, "mid.ax"));
    let dt = o.summary["dt"].as_f64().unwrap();
    // Every step is recorded: ax is the step's change of vx over dt, exactly.
    let worst = (1..v.len()).map(|k| ((v[k] - v[k - 1]) / dt - a[k]).abs()).fold(0.0, f64::max);
    assert!(worst <= 1e-9 * a.iter().fold(0.0f64, |p, x| p.max(x.abs())), "{worst:e}");
    // The outcrop monitor: twice the incident wave, its derivative and integral.
    let (w, wa, wu) = (col(&o.recorder, "rock.vx"), col(&o.recorder, "rock.ax"), col(&o.recorder, "rock.ux"));
    let omega = 2.0 * std::f64::consts::PI / 0.05;
    for (k, &t) in o.recorder.t.iter().enumerate() {
        let expect_v = 2.0 * demwave::waves::raised_cosine(t, 0.1, 0.05);
        let expect_a = if t <= 0.05 { 0.1 * omega * (omega * t).sin() } else { 0.0 };
        let expect_u = 2.0 * demwave::waves::raised_cosine_integral(t, 0.1, 0.05);
        assert!((w[k] - expect_v).abs() < 1e-12, "vx at {t}");
        assert!((wa[k] - expect_a).abs() < 1e-5 * 0.1 * omega, "ax at {t}: {} vs {expect_a}", wa[k]);
        assert!((wu[k] - expect_u).abs() < 1e-6 * 0.1 * 0.05, "ux at {t}");
    }
}

#[test]
fn the_shipped_synthetic_record_is_what_our_script_makes() {
    let root = common::root();
    let out = tmp_dir("synthetic");
    let status = Command::new(env!("CARGO_BIN_EXE_demwave"))
        .args(["script"])
        .arg(root.join("scripts/site/make_synthetic_at2.rhai"))
        .current_dir(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let made = std::fs::read_to_string(out.join("out/site/synthetic.AT2")).unwrap();
    let shipped = std::fs::read_to_string(root.join("scripts/site/synthetic.AT2")).unwrap();
    assert!(made == shipped, "scripts/site/synthetic.AT2 differs from make_synthetic_at2.rhai's output");
}
