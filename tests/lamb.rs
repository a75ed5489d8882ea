//! Lamb's problem, scaled (docs/method.md §6): a half model with absorbing
//! sides against the paper's "extended solution", a model three times as
//! large with fixed sides, whose reflections come back only after the
//! window.

mod common;
use common::*;

fn lamb() -> std::path::PathBuf {
    root().join("scripts/paper/lamb.dem")
}

/// size 25 m, T 0.1 s, monitor 5 m from the load, 0.45 s (the extended
/// model's first reflection reaches the monitor at about 0.5 s).
const SMALL: &[&str] = &["T=0.1", "monitor_x=5", "duration=0.45"];

/// Largest |a - b| over samples with t0 <= t < t1.
fn deviation(r: &demwave::io::record::Recorder, a: &[f64], b: &[f64], t0: f64, t1: f64) -> f64 {
    (0..a.len()).filter(|&k| r.t[k] >= t0 && r.t[k] < t1).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max)
}

#[test]
fn absorbing_half_models_follow_the_extended_solution_and_only_the_spring_returns() {
    let ext = run_with(&lamb(), SMALL, &["size=75", "far=fixed"]);
    let vis = run_with(&lamb(), SMALL, &["size=25", "far=viscous"]);
    let spr = run_with(&lamb(), SMALL, &["size=25", "far=viscous_spring"]);
    let fix = run_with(&lamb(), SMALL, &["size=25", "far=fixed"]);
    let r = &ext.recorder;
    let (e, v, f) = (col(r, "surface.uy"), col(&vis.recorder, "surface.uy"), col(&fix.recorder, "surface.uy"));
    let sp = col(&spr.recorder, "surface.uy");
    let peak = e.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let (t_peak, _) = (0..e.len()).map(|k| (r.t[k], e[k].abs())).fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    // Nothing from the half model's sides can reach the monitor before the
    // P wave's trip load -> bottom -> monitor, 25 + sqrt(25^2 + 5^2) m.
    let quiet = (25.0 + (25.0f64 * 25.0 + 25.0).sqrt()) / 300.0;
    let early = deviation(r, v, e, 0.0, 0.9 * quiet);
    let (dev_v, dev_f) = (deviation(r, v, e, 0.0, 0.3) / peak, deviation(r, f, e, 0.0, 0.3) / peak);
    let dev_s = deviation(r, sp, e, 0.0, 0.3) / peak;
    let n = e.len() - 1;
    eprintln!(
        "extended: peak uy {peak:.4e} m at {t_peak:.4} s; before {:.3} s the half model differs by {early:.1e} m; \
         over 0.3 s: viscous-spring {:.1} %, viscous {:.1} %, fixed {:.1} % of the peak; \
         uy at 0.45 s: extended {:.3e}, viscous-spring {:.3e}, viscous {:.3e}, fixed {:.3e}",
        0.9 * quiet,
        100.0 * dev_s,
        100.0 * dev_v,
        100.0 * dev_f,
        e[n],
        sp[n],
        v[n],
        f[n]
    );
    // The same lattice and load: identical until a side can matter, up to
    // rounding (the larger model's coordinates carry larger round-off:
    // measured 1.9e-11 m, 1.2e-8 of the peak).
    assert!(early < 1e-6 * peak, "half model differs before any reflection: {early}");
    // The surface settles downward, peaking after the load's own peak.
    assert!(e.iter().all(|x| x.is_finite()) && e[n] < 0.0 && t_peak > 0.05 && t_peak < 0.15, "extended peak at {t_peak}");
    // Measured over 0.3 s: viscous-spring 10.3 %, viscous 22.1 %, fixed
    // 83.8 % (a boundary 25 m from the source, a fifth of the P wavelength
    // away: the near field is what the spring is for).
    assert!(dev_s < 0.13, "viscous-spring half model strays {:.1} % from the extended solution", 100.0 * dev_s);
    assert!(dev_v < 0.25 && dev_s < 0.6 * dev_v, "viscous {:.1} %, viscous-spring {:.1} %", 100.0 * dev_v, 100.0 * dev_s);
    assert!(dev_f > 0.5 && dev_v < 0.35 * dev_f, "fixed {:.1} %, viscous {:.1} %", 100.0 * dev_f, 100.0 * dev_v);
    // Permanent displacement (the paper's Fig. 16): the dashpot-only model
    // keeps sinking, at 0.45 s 2.7 times the extended solution's still
    // decaying tail; the springs have pulled the surface back, here past
    // that tail to 0.14 of it (they overshoot: +1.8e-4 m at 0.36 s).
    assert!(v[n].abs() > 2.0 * e[n].abs(), "viscous {} against extended {}", v[n], e[n]);
    assert!(sp[n].abs() < 0.5 * e[n].abs(), "viscous-spring {} against extended {}", sp[n], e[n]);
}

/// Root-mean-square and largest |a - b| over the record, over b's peak.
fn nrmse_and_max(a: &[f64], b: &[f64]) -> (f64, f64) {
    let n = a.len().min(b.len());
    let peak = b[..n].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let sq: f64 = (0..n).map(|k| (a[k] - b[k]).powi(2)).sum();
    ((sq / n as f64).sqrt() / peak, (0..n).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max) / peak)
}

#[test]
fn a_shifted_layer_closed_by_springs_follows_the_same_lattice_s_extended_solution() {
    // `reference = true`: the same lattice, 81 m (0.6 cp duration), fixed
    // sides; the half model 25 m with the scene's default sides: layers
    // 1.5 Rayleigh wavelengths wide (27.9 m at T = 0.1 s) on the right and
    // bottom, with the shift, closed by springs. The plain layer is as wide.
    let sets = ["size=25", "T=0.1", "monitor_x=5", "duration=0.45"];
    let reference = run_with(&lamb(), &sets, &["reference=true"]);
    let plain = run_with(&lamb(), &sets, &["shift=0", "closure=viscous"]);
    let shifted = run_with(&lamb(), &sets, &[]);
    let spring = run_with(&lamb(), &sets, &["far=viscous_spring"]);
    let fig = |o: &demwave::plan::run::Outcome, q: &str| nrmse_and_max(col(&o.recorder, q), col(&reference.recorder, q));
    let e = col(&reference.recorder, "surface.uy");
    let peak = e.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let last = e.len() - 1;
    let final_error = |o: &demwave::plan::run::Outcome| (col(&o.recorder, "surface.uy")[last] - e[last]) / peak;
    for (name, o) in [("plain layer", &plain), ("shifted layer + springs", &shifted), ("viscous-spring", &spring)] {
        let (vy, uy) = (fig(o, "surface.vy"), fig(o, "surface.uy"));
        eprintln!(
            "Lamb scaled, {name}: NRMSE / largest deviation of the reference's peak: vy {:.2} / {:.2} %, uy {:.2} / {:.2} %; \
             final uy {:.3e} m against {:.3e} m ({:+.2} % of the peak)",
            100.0 * vy.0,
            100.0 * vy.1,
            100.0 * uy.0,
            100.0 * uy.1,
            col(&o.recorder, "surface.uy")[last],
            e[last],
            100.0 * final_error(o)
        );
    }
    // Measured: the shifted layer closed by springs vy 0.21 / 0.63 %, uy
    // 0.48 / 1.28 %, final uy -1.393e-4 m against -1.198e-4 m (-1.28 % of
    // the peak); the plain layer vy 1.39 / 3.4 %, uy 5.46 / 11.6 %, final
    // -9.5 % (it holds no static load and sinks); viscous-spring vy 4.50 /
    // 16.6 %, uy 6.86 / 17.2 %. The bounds: NRMSE 2 %, largest
    // deviation 5 %, final displacement within 2 % (of the peak: the
    // reference's own is a decaying tail, 8 % of it).
    let (vy, uy) = (fig(&shifted, "surface.vy"), fig(&shifted, "surface.uy"));
    assert!(vy.0 < 0.02 && vy.1 < 0.05 && uy.0 < 0.02 && uy.1 < 0.05, "shifted layer vy {vy:?} uy {uy:?}");
    assert!(final_error(&shifted).abs() < 0.02, "shifted layer's final uy {}", final_error(&shifted));
    let (pvy, puy) = (fig(&plain, "surface.vy"), fig(&plain, "surface.uy"));
    assert!(puy.0 > 3.0 * uy.0 && final_error(&plain) < -0.05, "the plain layer uy {puy:?}, final {}", final_error(&plain));
    assert!(pvy.0 < 0.5 * fig(&spring, "surface.vy").0, "the plain layer's vy {pvy:?} against viscous-spring's");
}
