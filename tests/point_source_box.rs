//! The point-source box (issue 17, item 4), scaled (`half = 15 m`, 30 mean
//! diameters per dominant wavelength): every side kind against the same
//! pack three times as wide, with fixed sides that send nothing back to
//! the ring within the record.

mod common;
use common::ring::{deviation, deviation_over, RINGS};
use common::*;

fn scene() -> std::path::PathBuf {
    root().join("scripts/verify/point_source_box.dem")
}

fn figure(reference: &demwave::io::record::Recorder, sets: &[&str]) -> f64 {
    figure_at(&["half=15"], reference, sets)
}

fn figure_at(base: &[&str], reference: &demwave::io::record::Recorder, sets: &[&str]) -> f64 {
    let o = run_with(&scene(), base, sets);
    let (dev, at) = deviation(&o.recorder, reference);
    eprintln!("{sets:?}: {:.2} % at ring{at} ({} disks)", 100.0 * dev, o.world.disks.len());
    dev
}

/// Under a free surface (`surface=true` in `base`): the figure over the
/// ring and the two surface monitors.
fn surface_figure_at(base: &[&str], reference: &demwave::io::record::Recorder, sets: &[&str]) -> f64 {
    let monitors: Vec<String> = (0..RINGS).map(|m| format!("ring{m}")).chain(["surface_left".into(), "surface_right".into()]).collect();
    let o = run_with(&scene(), base, sets);
    let (dev, at) = deviation_over(&o.recorder, reference, &monitors);
    eprintln!("{base:?}, {sets:?}: {:.2} % at {} ({} disks)", 100.0 * dev, monitors[at], o.world.disks.len());
    dev
}

#[test]
fn every_side_kind_against_the_same_pack_three_times_as_wide() {
    let reference = run_with(&scene(), &["half=15"], &["reference=true"]).recorder;
    // Measured: fixed 231 %; dashpots with the measured speeds 34.1 %
    // (consistent mass 32.0 %, viscous-spring 33.0 %), with eq. 11's 43.3 %;
    // absorbing layers 0.5 / 1 / 2 wavelengths wide 15.2 / 12.6 / 5.4 %.
    // At 30 mean diameters per dominant wavelength the Ricker's upper band
    // (14 diameters per wavelength at 2 f0) is scattered by the random
    // pack, and what the reference's pack beyond the region of interest
    // scatters back is in its record but cannot come from any boundary:
    // the layers' residual is that coda, oscillating at about 2 f0 (see
    // the next test, and docs/boundaries.md).
    let fixed = figure(&reference, &["sides=fixed"]);
    let measured = figure(&reference, &["sides=viscous"]);
    let eq11 = figure(&reference, &["sides=viscous", "eq11=true"]);
    let consistent = figure(&reference, &["sides=viscous", "consistent=true"]);
    let spring = figure(&reference, &["sides=viscous_spring"]);
    let half = figure(&reference, &["layer=0.5"]);
    let one = figure(&reference, &["layer=1"]);
    let two = figure(&reference, &["layer=2"]);
    assert!(fixed > 1.5, "fixed sides {fixed}");
    assert!(measured < 0.85 * eq11, "the measured speeds {measured} against eq. 11's {eq11}");
    for (what, v) in [("measured", measured), ("consistent", consistent), ("viscous-spring", spring)] {
        assert!((0.28..0.40).contains(&v), "{what} {v}");
    }
    assert!(half < 0.2 && one < 0.14 && two < 0.065, "layers {half} {one} {two}");
    assert!(two < 0.5 * one && one < 0.4 * measured, "a layer one wavelength wide {one} against the dashpots {measured}");
}

#[test]
fn at_60_diameters_per_wavelength_a_layer_two_wavelengths_wide_is_within_1_percent() {
    // f0 halved: the band the pack scatters is out of the source's
    // spectrum. Measured: one wavelength 1.59 %, two 0.32 % (the dashpots
    // 25.8 %); Pattern A at 30 diameters per wavelength, which does not
    // scatter, gives 1.35 % with one (the lattice's test).
    let base = ["half=30", "f0=33.333"];
    let reference = run_with(&scene(), &base, &["reference=true"]).recorder;
    let one = figure_at(&base, &reference, &["layer=1"]);
    let two = figure_at(&base, &reference, &["layer=2"]);
    let viscous = figure_at(&base, &reference, &["sides=viscous"]);
    assert!(one < 0.02 && two < 0.01, "layers {one} {two}");
    assert!(viscous > 10.0 * one, "dashpots {viscous}");
}

/// Over all ring monitors: the least and the largest, each over the
/// reference's peak there, of the largest `|v|` from `t0` on (after the
/// direct waves have passed the ring: the coda).
fn coda_after(reference: &demwave::io::record::Recorder, t0: f64) -> (f64, f64) {
    let from = reference.t.partition_point(|&t| t < t0);
    assert!(from < reference.t.len(), "the record ends before {t0} s");
    let mut range = (f64::INFINITY, 0.0f64);
    for m in 0..RINGS {
        let cols = [format!("ring{m}.vx"), format!("ring{m}.vy")];
        let largest =
            |from: usize| cols.iter().map(|c| col(reference, c)[from..].iter().fold(0.0f64, |a, v| a.max(v.abs()))).fold(0.0, f64::max);
        let share = largest(from) / largest(0);
        range = (range.0.min(share), range.1.max(share));
    }
    range
}

#[test]
fn on_a_lattice_that_does_not_scatter_a_layer_two_wavelengths_wide_is_within_1_percent_at_30_diameters_per_wavelength() {
    // `pattern = A`: the same box on a square lattice of disks of the
    // random pack's mean size, so the same 30 diameters per dominant
    // wavelength. The lattice does not scatter: after the direct waves its
    // reference's ring is still, where the random pack's rings out with
    // what the pack scatters, from beyond the region of interest too.
    // The lattice's P wave runs at eq. 11's cp, so the record stops at
    // 5 half / cp, before the reference's sides can reach the ring.
    let base = ["half=15", "pattern=A", "duration=0.075"];
    let reference = run_with(&scene(), &base, &["reference=true"]).recorder;
    let viscous = figure_at(&base, &reference, &["sides=viscous"]);
    let one = figure_at(&base, &reference, &["layer=1"]);
    let two = figure_at(&base, &reference, &["layer=2"]);
    // Measured: dashpots 25.8 %, layers one and two wavelengths wide
    // 1.35 % and 0.13 % (full size, half = 50 m: 24.0, 1.67 and 0.18 %).
    assert!(two < 0.01 && two < 0.3 * one && one < 0.03, "layers {one} {two}");
    assert!(viscous > 10.0 * one, "dashpots {viscous}");
    // The coda from 12 m / 613 m/s (the random pack's S wave) plus 2.5
    // periods on: measured at most 0.5 % of the peak on the lattice, at
    // least 13.4 % (up to 29 %) on the random pack (its reference, half =
    // 15 m).
    let (pack, _) = coda_after(&run_with(&scene(), &["half=15"], &["reference=true"]).recorder, 0.057);
    let (_, lattice) = coda_after(&reference, 0.057);
    eprintln!("coda over the peak: the random pack's least {:.1} %, the lattice's largest {:.1} %", 100.0 * pack, 100.0 * lattice);
    assert!(pack > 0.1 && lattice < 0.03, "coda: random pack {pack}, lattice {lattice}");
}

#[test]
fn at_60_diameters_per_wavelength_under_a_free_surface_two_wavelengths_of_layer_hold_the_rayleigh_wave_within_1_percent() {
    // Measured over the ring and the surface monitors: dashpots 33.7 %,
    // layers one and two wavelengths wide 3.46 % (at ring15) and 0.61 %
    // (at surface_right).
    let base = ["half=30", "f0=33.333", "surface=true"];
    let reference = run_with(&scene(), &base, &["reference=true"]).recorder;
    let figure = |sets: &[&str]| surface_figure_at(&base, &reference, sets);
    let (viscous, one, two) = (figure(&["sides=viscous"]), figure(&["layer=1"]), figure(&["layer=2"]));
    assert!(two < 0.01 && one < 0.045 && two < 0.3 * one, "layers {one} {two}");
    assert!(viscous > 0.25, "dashpots {viscous}");
}

#[test]
fn under_a_free_surface_three_sides_hold_the_rayleigh_wave_as_the_four_hold_the_body_waves() {
    // `surface = true`: the source `half` deep under the ground's free
    // surface, the layer on the other three sides, the reference widened
    // sideways and downwards; the figure over the ring and the two
    // surface monitors at x = -ring and ring, where the Rayleigh wave
    // meets the sides. Measured: dashpots 34.8 % (at surface_left);
    // layers 0.5 / 1 / 2 wavelengths 21.7 / 14.9 / 5.7 % (at
    // surface_right), the ring alone 16.3 / 11.0 / 5.3 %.
    let base = ["half=15", "surface=true"];
    let reference = run_with(&scene(), &base, &["reference=true"]).recorder;
    let figure = |sets: &[&str]| surface_figure_at(&base, &reference, sets);
    let viscous = figure(&["sides=viscous"]);
    let (half, one, two) = (figure(&["layer=0.5"]), figure(&["layer=1"]), figure(&["layer=2"]));
    assert!((0.28..0.42).contains(&viscous), "dashpots {viscous}");
    assert!(half < 0.25 && one < 0.17 && two < 0.07, "layers {half} {one} {two}");
    assert!(one < 0.5 * viscous && two < 0.5 * one, "layers {one} {two} against the dashpots {viscous}");
}

/// How many of `small`'s disks are not in `wide` at the same place.
fn missing_from(small: &demwave::model::Disks, wide: &demwave::model::Disks) -> usize {
    let key = |x: f64, y: f64| ((x * 1e6).round() as i64, (y * 1e6).round() as i64);
    let in_wide: std::collections::HashSet<_> = (0..wide.len()).map(|k| key(wide.x[k], wide.y[k])).collect();
    (0..small.len()).filter(|&k| !in_wide.contains(&key(small.x[k], small.y[k]))).count()
}

#[test]
fn the_reference_centre_is_the_same_pack() {
    // Disk for disk: every disk of the small box is in the wide one at the
    // same place (the tiling starts at the same origin).
    // `(box, reference, disks of the box not in the reference)`.
    let build = |sets: &[&str]| demwave::compile(&demwave::load_scene(&scene(), &[&["half=15"], sets].concat()).unwrap()).unwrap();
    let models = |extra: &[&str]| {
        let (small, wide) = (build(&[extra, &["sides=viscous"]].concat()), build(&[extra, &["reference=true"]].concat()));
        let missing = missing_from(&small.world.disks, &wide.world.disks);
        (small.world.disks, wide.world.disks, missing)
    };
    let (s, w, missing) = models(&[]);
    assert_eq!(missing, 0, "{missing} of {} disks of the small box are not in the reference", s.len());
    assert!(w.len() > 8 * s.len(), "{} vs {}", w.len(), s.len());
    // Under a free surface the reference keeps the surface where it is.
    let (s, w, missing) = models(&["surface=true"]);
    assert_eq!(missing, 0, "{missing} of {} disks of the small box under a surface are not in the reference", s.len());
    let top = |d: &demwave::model::Disks| (0..d.len()).map(|k| d.y[k] + d.r[k]).fold(f64::MIN, f64::max);
    assert!((top(&w) - top(&s)).abs() < 1e-9, "the surface at {} in the reference, {} in the box", top(&w), top(&s));
    // The lattice (`pattern = A`), and its layer's disks: the reference holds them too.
    let (s, _, missing) = models(&["pattern=A"]);
    assert_eq!(missing, 0, "{missing} of {} disks of the lattice box are not in its reference", s.len());
    let (layered, wide) = (build(&["pattern=A", "layer=2"]), build(&["pattern=A", "reference=true"]));
    let (l, missing) = (&layered.world.disks, missing_from(&layered.world.disks, &wide.world.disks));
    assert!(l.len() > 2 * s.len(), "the layers' disks: {} against {}", l.len(), s.len());
    assert_eq!(missing, 0, "{missing} of {} disks of the lattice box with its layers are not in its reference", l.len());
}

#[test]
fn a_beta_calibrated_on_the_true_reflection_at_one_angle_does_not_serve_the_ring() {
    use common::script::{demwave, stderr};
    // `demwave calibrate --criterion reflection` on ring0.vx, the right
    // side's normal incidence (the reference: that side out of reach).
    let dir = tmp_dir("box-calibrate");
    let path = scene();
    let args = ["calibrate", path.to_str().unwrap(), "--set", "half=15", "--set", "sides=viscous"];
    let o = demwave(&[&args[..], &["--side", "right", "--monitor", "ring0.vx", "--criterion", "reflection"]].concat(), &dir);
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    assert_eq!(o.status.code(), Some(0), "{out}{}", stderr(&o));
    let beta: f64 = out
        .lines()
        .find_map(|l| l.strip_prefix("best: beta = ").and_then(|r| r.split_whitespace().next()).and_then(|b| b.parse().ok()))
        .unwrap_or_else(|| panic!("no best beta in {out}"));
    let reference = run_with(&scene(), &["half=15"], &["reference=true"]).recorder;
    let measured = figure(&reference, &["sides=viscous"]);
    let calibrated = figure(&reference, &["sides=viscous", &format!("beta={beta}")]);
    eprintln!("calibrated beta {beta}: the ring {:.2} % against beta 1's {:.2} %", 100.0 * calibrated, 100.0 * measured);
    // Measured: beta 1.61 (ring0.vx's reflection 24.0 % -> 21.9 %); the
    // ring 45.5 % against 34.1 %: the beta best at one angle is worse at
    // the others (at full size beta 0.50, 39.7 % against 31.8 %).
    assert!((beta - 1.0).abs() > 0.1, "calibrated beta {beta}");
    assert!(calibrated > measured, "calibrated {calibrated}, beta 1 {measured}");
}
