//! Free-field side boundaries (docs/method.md §7): the sides move as the ground
//! beyond them would, and what the model scatters leaves through them.
//! Each case runs plain viscous sides beside it as a control, and compares
//! with a reference in which the sides are too far away to matter (a
//! model three times as wide, or a periodic one).

mod common;
use common::*;

use demwave::io::record::Recorder;

fn cavity() -> std::path::PathBuf {
    root().join("scripts/examples/free_field_cavity.dem")
}

fn tunnel() -> std::path::PathBuf {
    root().join("scripts/paper/tunnel.dem")
}

fn peak(r: &Recorder, name: &str) -> f64 {
    col(r, name).iter().fold(0.0f64, |a, v| a.max(v.abs()))
}

#[test]
fn under_a_plane_shear_wave_the_free_field_sides_move_with_the_interior() {
    let plane = ["hole_r=0.01"];
    let ff = run_with(&cavity(), &plane, &[]);
    let vis = run_with(&cavity(), &plane, &["sides=viscous"]);
    let r = &ff.recorder;
    let surface = peak(r, "surface.vx");
    // Same run, same samples: the side disk against an interior one at its height.
    let apart = |a: &str, b: &str| col(r, a).iter().zip(col(r, b)).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / peak(r, b);
    let (side_top, side_mid) = (apart("edge_surface.vx", "surface.vx"), apart("edge_mid.vx", "P1.vx"));
    let vis_surface = peak(&vis.recorder, "surface.vx");
    eprintln!(
        "plane SV: surface peak {surface:.5} m/s (2 M = 1.0), edge against centre {side_top:.3e} of the peak, \
         at mid-height {side_mid:.3e}; viscous sides: surface peak {vis_surface:.5}"
    );
    // The free surface doubles the incident 0.5 m/s (measured 0.99974).
    assert!((surface - 1.0).abs() < 0.03, "surface peak {surface}");
    // The side disks move as the interior does, to rounding (measured
    // 1.7e-10 and 2.7e-10 of the peak; 2.5e-5 and 5.6e-5 while the corner
    // disks' two dashpots were applied one after the other).
    assert!(side_top < 1e-8, "side against centre at the surface: {side_top:.3e} of the peak");
    assert!(side_mid < 1e-8, "side against interior at mid-height: {side_mid:.3e} of the peak");
    // Viscous sides absorb the free field itself: a 40 m wide model barely
    // moves (measured 0.063 against 0.9997 m/s).
    assert!(vis_surface < 0.5 * surface, "viscous sides: surface peak {vis_surface}");
}

#[test]
fn what_a_cavity_scatters_leaves_through_free_field_sides() {
    let reference = run_with(&cavity(), &["width=120"], &[]);
    let ff = run_with(&cavity(), &[], &[]);
    let vis = run_with(&cavity(), &["sides=viscous"], &[]);
    let mut line = String::new();
    for (name, limit) in [("P1.vx", 0.08), ("P2.vx", 0.08), ("surface.vx", 0.08), ("surface_off.vx", 0.08)] {
        let (dev_ff, dev_vis) =
            (relative_deviation(&reference.recorder, &ff.recorder, name), relative_deviation(&reference.recorder, &vis.recorder, name));
        line += &format!("{name}: free-field {dev_ff:.4}, viscous {dev_vis:.4}; ");
        // Measured 0.053, 0.063, 0.046, 0.037: the scattered waves meet the
        // sides obliquely, where a dashpot absorbs less than at normal incidence.
        assert!(dev_ff < limit, "{name}: free-field sides deviate {dev_ff:.4} of the reference's peak");
        // Measured 0.90 to 0.95.
        assert!(dev_vis > 0.5, "{name}: viscous sides deviate only {dev_vis:.4}");
    }
    eprintln!("cavity, 40 m model against 120 m: {line}");
}

#[test]
fn on_a_lattice_a_layer_on_the_scattered_field_does_better_than_free_field_sides() {
    // The cavity ground (Pattern A) with layers 32 m wide (0.45 of the
    // 70 m shear wavelength) on the scattered field, closed by free-field
    // sides, against the same lattice 120 m wide (itself within 0.8 % of
    // one 360 m wide): every disk and bond of the layers repeats the
    // column's. Measured: layer 2.08, 2.58, 2.80, 2.48 %; free-field
    // sides 5.29, 6.29, 4.63, 3.71 % (8 m layers: 4.28, 4.77, 4.72, 3.47 %).
    let reference = run_with(&cavity(), &["width=120"], &[]);
    let ff = run_with(&cavity(), &[], &[]);
    let layer = run_with(&cavity(), &["sides=absorbing_layer"], &[]);
    let scene = demwave::load_scene(&cavity(), &["sides=absorbing_layer"]).unwrap();
    let plan = demwave::compile(&scene).unwrap().plan.describe();
    assert!(plan.contains("layer left: 5120 of 5120 disks and 10176 of 10176 bonds"), "{plan}");
    let mut line = String::new();
    for name in ["P1.vx", "P2.vx", "surface.vx", "surface_off.vx"] {
        let (f, l) =
            (relative_deviation(&reference.recorder, &ff.recorder, name), relative_deviation(&reference.recorder, &layer.recorder, name));
        line += &format!("{name}: free-field {f:.4}, layer {l:.4}; ");
        assert!(l < 0.75 * f && l < 0.03, "{name}: layer {l:.4}, free-field sides {f:.4}");
    }
    eprintln!("cavity, layers on the scattered field against 120 m: {line}");
}

#[test]
fn the_scaled_tunnel_with_free_field_sides_follows_a_laterally_infinite_ground() {
    // The scene's own reference: the same ground periodic along x (bottom
    // and top rows only), here 60 m and 180 m wide.
    // The paper's sides and rows (tunnel.dem ships a layer on the
    // scattered field: tests/tunnel.rs).
    let small = ["height=60", "tunnel_r=5", "T=0.05", "duration=0.15", "tunnel_x=30", "width=60", "sides=free_field", "tiled_rows=false"];
    // The plane wave (no tunnel) and the tunnel; the references are periodic,
    // 60 m and 180 m wide (the tunnel's images then 180 m apart: what they
    // scatter arrives after the window).
    for (hole, ref_width, limits) in
        [("hole_r=0.01", "model_width=60", [0.06, 0.06, 0.06]), ("hole_r=5", "model_width=180", [0.12, 0.06, 0.06])]
    {
        let reference = run_with(&tunnel(), &small, &[hole, "reference=true", ref_width]);
        let ff = run_with(&tunnel(), &small, &[hole]);
        let vis = run_with(&tunnel(), &small, &[hole, "sides=viscous"]);
        let mut line = String::new();
        for (name, limit) in ["P1.vx", "P2.vx", "free_surface.vx"].into_iter().zip(limits) {
            let dev_ff = relative_deviation(&reference.recorder, &ff.recorder, name);
            let dev_vis = relative_deviation(&reference.recorder, &vis.recorder, name);
            line += &format!("{name}: free-field {dev_ff:.4}, viscous {dev_vis:.4}; ");
            // Measured: plane 0.030, 0.023, 0.039; tunnel 0.087, 0.039, 0.033.
            assert!(dev_ff < limit, "{hole}: {name}: free-field sides deviate {dev_ff:.4}");
            // Measured: plane 0.51 to 0.79; tunnel 0.49 to 0.88.
            assert!(dev_vis > 0.4, "{hole}: {name}: viscous sides deviate only {dev_vis:.4}");
        }
        eprintln!("tunnel scene {hole}, 60 m model against periodic {ref_width}: {line}");
    }
}

#[test]
fn free_field_runs_are_bit_identical_on_one_and_two_threads() {
    let pool = |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
    let one = pool(1).install(|| run_with(&cavity(), &["duration=0.05"], &[]));
    let two = pool(2).install(|| run_with(&cavity(), &["duration=0.05"], &[]));
    for (a, b) in one.recorder.cols.iter().zip(&two.recorder.cols) {
        assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()));
    }
    assert_eq!(one.world.disks.vx, two.world.disks.vx);
}

#[test]
fn the_plan_shows_the_column_and_a_scene_without_free_field_has_none() {
    let plan = |sets: &[&str]| {
        let scene = demwave::load_scene(&cavity(), sets).unwrap_or_else(|e| panic!("{e}"));
        demwave::compile(&scene).unwrap_or_else(|d| panic!("{}", d.message)).plan.describe()
    };
    let ff = plan(&[]);
    eprintln!("{ff}");
    // Three lattice columns of the 80-disk-high ground, bonded across the seam.
    assert!(ff.contains("free-field column") && ff.contains("240 disks, 477 bonds"), "{ff}");
    assert!(ff.contains("on left (80 disks), right (80 disks)"), "{ff}");
    assert!(!plan(&["sides=viscous"]).contains("free-field"));
}

/// `demwave study lateral` at 50 disks per wavelength: free-field sides
/// against viscous ones, and a wider ground (docs/lateral.md).
#[test]
fn the_lateral_study_ranks_the_side_boundaries_and_the_width() {
    use demwave::study::lateral::measure;
    let ff = measure(50.0, 40.0, "free_field").unwrap();
    let vis = measure(50.0, 40.0, "viscous").unwrap();
    let wide = measure(50.0, 60.0, "free_field").unwrap();
    eprintln!("{}\n{}\n{}", ff.line(), vis.line(), wide.line());
    // Measured 0.134 (free field), 0.899 (viscous), 0.0705 (60 m wide).
    assert!(ff.deviation < 0.2, "free-field sides deviate {:.3e}", ff.deviation);
    assert!(vis.deviation > 0.6, "viscous sides deviate only {:.3e}", vis.deviation);
    assert!(wide.deviation < 0.7 * ff.deviation, "60 m wide: {:.3e} against {:.3e} at 40 m", wide.deviation, ff.deviation);
    // The plane wave: a free-field side moves as the centre does (1.7e-10).
    assert!(ff.side_against_centre < 1e-8, "side against centre {:.3e}", ff.side_against_centre);
    assert!(vis.side_against_centre > 0.3, "viscous side against centre {:.3e}", vis.side_against_centre);
}

#[test]
fn under_gravity_at_rest_the_free_field_closures_hold_still() {
    // The scaled tunnel ground under gravity with no input wave: what the
    // column leaves unbalanced after its static stage, the model's sides
    // follow as a drift. The column settles to a hundredth of the model's
    // ratio. Measured, surface |vy| over 0.2 s: free-field sides 4.4e-5
    // m/s and the layer on the free field 2.0e-5 (at the model's own
    // ratio 9.7e-5 and 1.5e-4); viscous sides, with no column, 2.8e-5.
    let text = std::fs::read_to_string(tunnel())
        .unwrap()
        .replace("kind = viscous  input_s = sv ", "kind = viscous ")
        .replace("(tunnel_x, height)     record = vx, ux", "(tunnel_x, height)     record = vx, vy, ux")
        + "gravity = (0, -9.81)\nstatic { ratio = 1e-5  steps = 40000 }\n";
    let dir = tmp_dir("free-field-gravity");
    let path = write_scene(&dir, "tunnel_gravity.dem", &text);
    let base = ["width=60", "height=60", "tunnel_r=5", "T=0.05", "duration=0.2"];
    let drift = |sets: &[&str]| {
        let o = run_with(&path, &base, sets);
        let d = peak(&o.recorder, "free_surface.vy");
        eprintln!("{sets:?}: surface |vy| up to {d:.2e} m/s");
        d
    };
    let sides = drift(&["sides=free_field", "tiled_rows=false"]);
    let layer = drift(&[]);
    assert!(sides < 6e-5 && layer < 4e-5, "free-field sides {sides:.2e}, layer {layer:.2e}");
    let scene = demwave::load_scene(&path, &base).unwrap();
    let plan = demwave::compile(&scene).unwrap().plan.describe();
    assert!(plan.contains("settled under gravity first"), "{plan}");
}
