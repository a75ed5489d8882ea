//! The tunnel scene, scaled (docs/method.md §7): a vertically incident SV
//! pulse from a viscous input base through a bonded Pattern C ground with
//! a circular tunnel and free-field sides, against the same ground without
//! the tunnel. (tests/free_field.rs checks the sides against a laterally
//! infinite ground.)

mod common;
use common::*;

fn tunnel() -> std::path::PathBuf {
    root().join("scripts/paper/tunnel.dem")
}

/// 60 m x 60 m, tunnel radius 5 m, pulse 0.05 s, 0.15 s.
const SMALL: &[&str] = &["width=60", "height=60", "tunnel_r=5", "T=0.05", "duration=0.15"];

#[test]
fn the_tunnel_stays_stable_shades_the_surface_above_it_and_swings_its_crown() {
    let with = run_with(&tunnel(), SMALL, &[]);
    let without = run_with(&tunnel(), SMALL, &["hole_r=0.01"]);
    let peak = |o: &demwave::plan::run::Outcome, name: &str| peak_in(&o.recorder, name, 0.0, 0.15);
    let mut line = String::new();
    for name in ["P1.vx", "P2.vx", "free_surface.vx"] {
        let ((a, ta), (b, tb)) = (peak(&with, name), peak(&without, name));
        line += &format!("{name}: tunnel {a:.4} m/s at {ta:.4} s, no tunnel {b:.4} at {tb:.4}; ");
    }
    eprintln!("{line}disks {} / {}", with.world.disks.len(), without.world.disks.len());
    for o in [&with, &without] {
        assert!(o.recorder.cols.iter().all(|c| c.iter().all(|v| v.is_finite())));
        let d = &o.world.disks;
        let v_max = (0..d.len()).map(|k| d.vx[k].hypot(d.vy[k])).fold(0.0, f64::max);
        // Bounded by the input: the free surface doubles the incident
        // 0.5 m/s (the peaks above: 1.03 m/s at most).
        assert!(v_max < 1.2, "a disk moves at {v_max} m/s");
    }
    // Above the tunnel the surface moves less than without it (measured
    // 0.895 against 1.030 m/s, 13 % less).
    let (shadow, open) = (peak(&with, "free_surface.vx").0, peak(&without, "free_surface.vx").0);
    assert!(shadow < 0.95 * open, "surface above the tunnel {shadow}, without the tunnel {open}");
    // The crown, a free surface itself, swings more than the same point of
    // the intact ground (measured 0.768 against 0.488 m/s).
    let (crown, free) = (peak(&with, "P2.vx").0, peak(&without, "P2.vx").0);
    assert!(crown > 1.3 * free, "crown {crown}, same point without the tunnel {free}");
}

#[test]
fn free_field_sides_against_the_same_ground_three_times_as_wide_and_periodic() {
    // `reference = true`: the same pbrick tiling and row disks, 180 m,
    // periodic along x: laterally infinite, the tunnel's images 180 m apart.
    let reference = run_with(&tunnel(), SMALL, &["reference=true"]);
    let ff = run_with(&tunnel(), SMALL, &[]);
    let vis = run_with(&tunnel(), SMALL, &["sides=viscous"]);
    let layer = run_with(&tunnel(), SMALL, &["sides=absorbing_layer", "layer=32"]);
    let rowless = run_with(&tunnel(), SMALL, &["side_rows=false"]);
    let mut line = String::new();
    let mut worst = [0.0f64; 2];
    for name in ["P1.vx", "P2.vx", "free_surface.vx"] {
        let (f, v, l, n) = (
            relative_deviation(&reference.recorder, &ff.recorder, name),
            relative_deviation(&reference.recorder, &vis.recorder, name),
            relative_deviation(&reference.recorder, &layer.recorder, name),
            relative_deviation(&reference.recorder, &rowless.recorder, name),
        );
        line += &format!(
            "{name}: free-field {:.2} % (without side rows {:.2} %), viscous {:.1} %, layer {:.1} %; ",
            100.0 * f,
            100.0 * n,
            100.0 * v,
            100.0 * l
        );
        // Measured: free-field 4.62, 4.28, 2.82 % (the 2 % is not
        // reached); without the Pattern C rows on the sides (which the
        // reference's ground does not have there) 2.46, 3.87, 2.05 %;
        // viscous 51-89 %; a layer one shear wavelength wide 31-56 %: a
        // layer, like a dashpot, absorbs the free field itself.
        assert!(f < 0.055 && n < 0.045, "{name}: free-field {f}, without side rows {n}");
        assert!(v > 0.4 && l > 0.25, "{name}: viscous {v}, layer {l}");
        worst = [worst[0].max(f), worst[1].max(n)];
    }
    assert!(worst[1] < 0.9 * worst[0], "without side rows {worst:?}");
    eprintln!("tunnel scaled against reference=true: {line}");
}
