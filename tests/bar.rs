//! The paper's LF-RV bar, scaled down (docs/method.md §4; foundation issue,
//! points 1-3 and 5).

mod common;
use common::*;

const M: f64 = 0.5;

fn monitor_x(o: &demwave::plan::run::Outcome, name: &str) -> f64 {
    // The monitor disk is the one whose recorded ux tracks; find it by name
    // through the recorder's monitor plan.
    let m = o.recorder.monitors().iter().find(|m| m.name == name).unwrap();
    match m.target {
        demwave::io::record::Target::Disk(k) => o.world.disks.x0[k],
        _ => panic!("point monitor expected"),
    }
}

#[test]
fn pattern_a_wave_speed_and_peaks_match_theory() {
    let o = run_scene(&bar(), SMALL_BAR);
    let r = &o.recorder;
    let cp = (2.5e9f64 / 2500.0).sqrt();
    // Peaks before any reflection: the pulse leaves P4 by ~0.2 s + T.
    let (p2, t2) = peak_in(r, "P2.vx", 0.0, 0.2);
    let (p3, t3) = peak_in(r, "P3.vx", 0.0, 0.25);
    let (p4, t4) = peak_in(r, "P4.vx", 0.0, 0.3);
    for p in [p2, p3, p4] {
        assert!((p - M).abs() < 0.01 * M, "peak {p} vs M {M}");
    }
    let speed = (monitor_x(&o, "P4") - monitor_x(&o, "P2")) / (t4 - t2);
    assert!((speed - cp).abs() < 0.01 * cp, "wave speed {speed} vs cp {cp}");
    eprintln!("wave speed P2-P4 {speed:.2} m/s (cp {cp}); peaks {p2:.5} {p3:.5} {p4:.5}");
    let speed23 = (monitor_x(&o, "P3") - monitor_x(&o, "P2")) / (t3 - t2);
    assert!((speed23 - cp).abs() < 0.01 * cp, "wave speed P2-P3 {speed23}");
}

#[test]
fn free_end_doubles_fixed_end_holds_viscous_end_absorbs() {
    let free = run_with(&bar(), SMALL_BAR, &["right=free"]);
    let (p5, _) = peak_in(&free.recorder, "P5.vx", 0.0, 0.45);
    assert!((p5 - 2.0 * M).abs() < 0.02 * 2.0 * M, "free end peak {p5}, expected 2M");

    let fixed = run_with(&bar(), SMALL_BAR, &["right=fixed"]);
    let v = col(&fixed.recorder, "P5.vx");
    assert!(v.iter().all(|x| *x == 0.0), "fixed end moved");
    // And the reflection from the fixed end comes back at full strength.
    let (back, _) = peak_in(&fixed.recorder, "P4.vx", 0.32, 0.45);
    assert!(back > 0.9 * M, "fixed-end reflection at P4 {back}");

    // Viscous, beta_p = 1: the pulse spans cp T / D = 200 diameters.
    let visc = run_with(&bar(), SMALL_BAR, &["right=viscous", "beta_p=1"]);
    let (p5v, _) = peak_in(&visc.recorder, "P5.vx", 0.0, 0.45);
    assert!((p5v - M).abs() < 0.01 * M, "viscous boundary peak {p5v}");
    // The incident pulse has passed P4 (at 150 m) by 0.15 + 0.1 s plus the
    // dispersive tail; anything later at P4 is reflection.
    let (refl, _) = peak_in(&visc.recorder, "P4.vx", 0.32, 0.45);
    eprintln!("viscous beta_p=1: boundary peak {p5v}, reflected peak at P4 {refl} ({:.3} % of M)", 100.0 * refl / M);
    assert!(refl < 0.01 * M, "reflected peak at P4 {refl} (>= 1 % of M)");
}

#[test]
fn pattern_b_needs_calibration_and_is_seeded() {
    let a = run_with(&bar(), SMALL_BAR, &["pattern=A"]);
    let b1 = run_with(&bar(), SMALL_BAR, &["pattern=B", "beta_p=1.0", "seed=1"]);
    let b1_again = run_with(&bar(), SMALL_BAR, &["pattern=B", "beta_p=1.0", "seed=1"]);
    let b2 = run_with(&bar(), SMALL_BAR, &["pattern=B", "beta_p=1.0", "seed=2"]);
    let err_a = (peak_in(&a.recorder, "P5.vx", 0.0, 0.45).0 - M).abs();
    let err_b = (peak_in(&b1.recorder, "P5.vx", 0.0, 0.45).0 - M).abs();
    eprintln!("boundary peak error: Pattern A {err_a:.3e}, Pattern B {err_b:.3e} m/s");
    assert!(err_b > 10.0 * err_a, "Pattern B boundary error {err_b} not above Pattern A's {err_a}");
    assert!(err_b > 0.005 * M, "Pattern B boundary peak error {err_b} suspiciously small");
    assert_eq!(col(&b1.recorder, "P5.vx"), col(&b1_again.recorder, "P5.vx"), "same seed, different result");
    assert_ne!(col(&b1.recorder, "P5.vx"), col(&b2.recorder, "P5.vx"), "different seeds, same result");
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(f)
}

#[test]
fn one_and_two_threads_give_bit_identical_histories() {
    let sets = ["length=100", "height=5", "T=0.1", "duration=0.2", "pattern=B"];
    let one = in_pool(1, || run_scene(&bar(), &sets));
    let two = in_pool(2, || run_scene(&bar(), &sets));
    assert_eq!(one.recorder.names, two.recorder.names);
    for (a, b) in one.recorder.cols.iter().zip(&two.recorder.cols) {
        let (a, b): (Vec<u64>, Vec<u64>) = (a.iter().map(|x| x.to_bits()).collect(), b.iter().map(|x| x.to_bits()).collect());
        assert_eq!(a, b);
    }
    assert_eq!(one.world.disks.x, two.world.disks.x);
}
