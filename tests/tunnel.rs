//! The tunnel scene, scaled (docs/method.md §7): a vertically incident SV
//! pulse from a viscous input base through a bonded Pattern C ground with
//! a circular tunnel, against the same ground without the tunnel, and its
//! sides (the shipped layer on the scattered field, the paper's free-field
//! sides) against the same pack laterally infinite. (tests/free_field.rs
//! checks the paper's sides on the plane wave too.)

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

/// The paper's sides and rows.
const PAPER: &[&str] = &["sides=free_field", "tiled_rows=false"];

/// The worst of P1, P2 and the surface (vx) against `reference`, and the line saying each.
fn worst_of(reference: &demwave::plan::run::Outcome, o: &demwave::plan::run::Outcome) -> (f64, String) {
    let mut line = String::new();
    let mut worst = 0.0f64;
    for name in ["P1.vx", "P2.vx", "free_surface.vx"] {
        let d = relative_deviation(&reference.recorder, &o.recorder, name);
        line += &format!("{name} {:.2} % ", 100.0 * d);
        worst = worst.max(d);
    }
    (worst, line)
}

#[test]
fn the_shipped_layer_on_the_scattered_field_follows_the_same_pack_laterally_infinite() {
    // `reference = true`: the same pbrick tiling and (tiled) rows, 180 m,
    // periodic along x: laterally infinite, the tunnel's images 180 m apart.
    let reference = run_with(&tunnel(), SMALL, &["reference=true"]);
    // The default: a layer width / 5 = 12 m wide (0.37 shear wavelengths)
    // on the left and right, damping the motion less the column's, closed
    // by free-field sides. Measured 0.93, 1.13, 1.53 %.
    let (layer, l) = worst_of(&reference, &run_with(&tunnel(), SMALL, &[]));
    // Wider, 32 m (one shear wavelength): 0.31, 0.30, 0.67 %.
    let (wide, w) = worst_of(&reference, &run_with(&tunnel(), SMALL, &["layer=32"]));
    // The paper's free-field sides on this pack: 4.41, 3.39, 1.82 %.
    let (ff, f) = worst_of(&reference, &run_with(&tunnel(), SMALL, &["sides=free_field"]));
    // The same layer damping the whole motion: it absorbs the free field.
    let (whole, v) = worst_of(&reference, &run_with(&tunnel(), SMALL, &["closure=viscous"]));
    eprintln!("tunnel scaled against reference=true: layer {l}; 32 m {w}; free-field sides {f}; closure=viscous {v}");
    assert!(layer < 0.02, "the shipped layer: {l}");
    assert!(wide < 0.6 * layer, "a layer one wavelength wide: {w} (12 m: {l})");
    assert!(layer < 0.5 * ff, "free-field sides {f}, layer {l}");
    assert!(whole > 0.25, "a layer closed by dashpots: {v}");
}

#[test]
fn rows_resized_to_the_width_are_not_the_reference_s_rows() {
    // Untiled rows are resized to fill each pack's width, so the 60 m
    // model's, its layer's and the 180 m reference's bottom and top rows
    // differ: the same layer then deviates 2.09, 2.60, 1.17 %
    // (tiled: 0.93, 1.13, 1.53 %).
    let reference = run_with(&tunnel(), SMALL, &["reference=true", "tiled_rows=false"]);
    let (layer, l) = worst_of(&reference, &run_with(&tunnel(), SMALL, &["tiled_rows=false"]));
    eprintln!("untiled rows: layer {l}");
    assert!(layer > 0.02, "untiled rows: {l}");
}

#[test]
fn the_paper_s_free_field_sides_against_the_same_ground_three_times_as_wide_and_periodic() {
    // `reference = true`: the same pbrick tiling and row disks (the
    // paper's, resized to the width), 180 m, periodic along x.
    let reference = run_with(&tunnel(), SMALL, &["reference=true", "tiled_rows=false"]);
    let ff = run_with(&tunnel(), SMALL, PAPER);
    let vis = run_with(&tunnel(), SMALL, &["sides=viscous", "tiled_rows=false"]);
    let layer = run_with(&tunnel(), SMALL, &["sides=absorbing_layer", "layer=32", "closure=viscous", "tiled_rows=false"]);
    let rowless = run_with(&tunnel(), &[SMALL, PAPER].concat(), &["side_rows=false"]);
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
        // Measured: free-field 4.62, 4.28, 2.82 %; without the Pattern C
        // rows on the sides (which the reference's ground does not have
        // there) 2.46, 3.87, 2.05 %; viscous 51-89 %; a layer one shear
        // wavelength wide closed by dashpots 31-56 %: such a layer, like a
        // dashpot, absorbs the free field itself.
        assert!(f < 0.055 && n < 0.045, "{name}: free-field {f}, without side rows {n}");
        assert!(v > 0.4 && l > 0.25, "{name}: viscous {v}, layer {l}");
        worst = [worst[0].max(f), worst[1].max(n)];
    }
    assert!(worst[1] < 0.9 * worst[0], "without side rows {worst:?}");
    eprintln!("tunnel scaled against reference=true: {line}");
}

#[test]
fn the_layer_on_the_scattered_field_is_bit_identical_on_one_and_two_threads() {
    // Layers of over 4096 disks: their stages run in parallel halves.
    let sets = ["width=60", "height=120", "tunnel_r=5", "T=0.05", "duration=0.05", "layer=40"];
    let pool = |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
    let one = pool(1).install(|| run_with(&tunnel(), &sets, &[]));
    let two = pool(2).install(|| run_with(&tunnel(), &sets, &[]));
    let plan = demwave::compile(&demwave::load_scene(&tunnel(), &sets).unwrap()).unwrap().plan.describe();
    assert!(plan.contains("semi-implicit dashpots m sigma on 4719 disks"), "{plan}");
    for (a, b) in one.recorder.cols.iter().zip(&two.recorder.cols) {
        assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()));
    }
    assert_eq!(one.world.disks.vx, two.world.disks.vx);
    assert!(one.world.disks.vx.iter().any(|v| v.abs() > 1e-3), "the wave came in");
}
