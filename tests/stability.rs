//! Stability suite, part 1: boundedness and finiteness at the automatic
//! time step (0.8 of the model's critical step), and that step against
//! the step at which each case really blows up (found by bisection), for
//! stiff dashpots and boundary springs, free-field sides, polydisperse packs,
//! a stiffness contrast of 1e4 and a radius ratio of 50. Part 2
//! (`tests/stability_contacts.rs`) has the long undamped run, contact
//! chatter, disks flying far away, bond breakage and a fixed `dt` above the
//! limit; the energy bounds both use are in `tests/common/stability.rs`.
//! Every case prints its measured figures (`--nocapture`).

mod common;
use common::stability::*;
use common::*;

use std::path::Path;

// ---------------------------------------------------------------------------
// 1. Viscous boundary, beta_p from 0 to 1e4, near the limit.

/// The paper bar with a global energy monitor.
fn paper_bar_near_limit(dir: &Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string(bar()).unwrap();
    let auto = "  dt       = auto\n";
    assert!(text.contains(auto), "scripts/paper/bar_lf_rv.dem has no `{}` line to extend", auto.trim());
    let text = text + "\nmonitor E { record = kinetic, strain, energy }\n";
    write_scene(dir, "bar_near_limit.dem", &text)
}

#[test]
fn viscous_boundary_bounded_for_any_beta_near_the_limit() {
    let dir = tmp_dir("stab-beta");
    let path = paper_bar_near_limit(&dir);
    let m = 0.5;
    // length=200 height=5 T=0.1: the pulse is 100 m long, its tail has left
    // the driven end long before the first reflection returns (0.4 s).
    let w = pulse_energy(RHO, 1000.0, 5.0, m, 0.1);
    for beta in ["0", "1", "100", "10000"] {
        let o = run_with(&path, SMALL_BAR, &[&format!("beta_p={beta}")]);
        let case = format!("beta_p = {beta}");
        assert_finite(&o, &case);
        let (dt, limit) = assert_near_limit(&o, &case);
        let p5 = max_abs(col(&o.recorder, "P5.vx"));
        let p4 = max_abs(col(&o.recorder, "P4.vx"));
        let e = col(&o.recorder, "E.energy");
        let (e_max, e_end) = (max_abs(e), e[e.len() - 1]);
        eprintln!(
            "[1] beta_p = {beta:>5}: dt {dt:.4e} (limit {limit:.4e}); boundary peak {p5:.5} m/s (2M = {}), P4 peak {p4:.5}; \
             energy peak {e_max:.1} J, final {e_end:.1} J (pulse {w:.1} J)",
            2.0 * m
        );
        // Between a fixed end (0) and a free end (2 M), never beyond.
        assert!(p5 <= 2.0 * m * 1.01, "{case}: boundary disk peak {p5} above 2 M");
        // At 3/4 length the incident and reflected pulses pass separately.
        assert!(p4 <= m * 1.02, "{case}: P4 peak {p4}");
        // No energy beyond what the drive put in.
        assert!(e_max <= 1.01 * w, "{case}: energy peak {e_max} J above the pulse energy {w} J");
        if beta == "10000" {
            assert!(p5 < 0.01, "beta_p = 1e4 should act as a fixed end: boundary disk peak {p5}");
            assert!(e_end > 0.98 * w, "beta_p = 1e4 absorbed energy: {e_end} of {w} J left");
        }
        if beta == "1" {
            assert!(e_end < 0.01 * w, "beta_p = 1 should absorb the pulse: {e_end} of {w} J left");
        }
    }
    // The automatic step against where the bar really blows up.
    let sets: Vec<&str> = SMALL_BAR.iter().copied().chain(["beta_p=1"]).collect();
    blow_up(&path, &sets, 0.1).assert_near("[1] paper bar, beta_p = 1");
}

/// A viscous-spring boundary whose spring is 78 times stiffer than all of a
/// disk's bonds (alpha_n = 1e6 on the 200 m bar: K D = 1.6e12 N/m): the
/// automatic time step must shrink for it, and the run stay bounded.
#[test]
fn stiff_viscous_spring_boundary_is_bounded_near_the_limit() {
    let dir = tmp_dir("stab-spring");
    let path = paper_bar_near_limit(&dir);
    let soft = run_with(&path, SMALL_BAR, &["right=viscous_spring", "alpha_n=2.5"]);
    let stiff = run_with(&path, SMALL_BAR, &["right=viscous_spring", "alpha_n=1e6"]);
    let w = pulse_energy(RHO, 1000.0, 5.0, 0.5, 0.1);
    for (o, case) in [(&soft, "alpha_n = 2.5"), (&stiff, "alpha_n = 1e6")] {
        assert_finite(o, case);
        let (dt, limit) = assert_near_limit(o, case);
        let p5 = max_abs(col(&o.recorder, "P5.vx"));
        let e_max = max_abs(col(&o.recorder, "E.energy"));
        eprintln!("[1b] {case}: dt {dt:.4e} (limit {limit:.4e}); boundary peak {p5:.5} m/s; energy peak {e_max:.1} J (pulse {w:.1} J)");
        assert!(p5 <= 1.01, "{case}: boundary disk peak {p5} above 2 M");
        assert!(e_max <= 1.01 * w, "{case}: energy peak {e_max} J above the pulse energy {w} J");
    }
    let (soft_limit, stiff_limit) = (soft.summary["dt_limit"].as_f64().unwrap(), stiff.summary["dt_limit"].as_f64().unwrap());
    // sqrt(m / (k_bonds + K D)): measured 8.2 times smaller (sqrt(79) = 8.9).
    assert!(stiff_limit < soft_limit / 5.0, "the stiff spring did not lower the limit: {stiff_limit:e} vs {soft_limit:e}");
    // So stiff, the spring holds the end: it barely moves.
    assert!(max_abs(col(&stiff.recorder, "P5.vx")) < 0.05, "stiff spring end moved");
    let sets: Vec<&str> = SMALL_BAR.iter().copied().chain(["right=viscous_spring", "alpha_n=1e6"]).collect();
    // Long enough for the kick at the bar's middle to reach the spring.
    blow_up(&path, &sets, 0.12).assert_near("[1b] alpha_n = 1e6");
}

/// Free-field sides with beta 0, 1 and 1e4 near the limit (the column's
/// limit is in the model's), on the cavity ground of
/// `scripts/examples/free_field_cavity.dem` and on the same ground without
/// the cavity (a plane SV wave).
#[test]
fn free_field_sides_bounded_for_any_beta_near_the_limit() {
    let dir = tmp_dir("stab-free-field");
    let text = std::fs::read_to_string(root().join("scripts/examples/free_field_cavity.dem")).unwrap();
    // The SV pulse through the 40 m base: rho cs W M^2 3T/8.
    let w = pulse_energy(RHO, 707.0, 40.0, 0.5, 0.1);
    for beta in ["0", "1", "10000"] {
        let mut t = text.clone();
        for side in ["left  ", "right "] {
            let plain = format!("boundary {side} {{ kind = sides  cs = cs  width = layer  closure = free_field }}");
            assert!(t.contains(&plain), "the cavity scene has no `{plain}` line to extend");
            t = t.replace(
                &plain,
                &format!(
                    "boundary {side} {{ kind = sides  cs = cs  width = layer  closure = free_field  beta_p = {beta}  beta_s = {beta} }}"
                ),
            );
        }
        t += "\nmonitor E { record = kinetic, strain, energy }\n";
        let path = write_scene(&dir, &format!("cavity_beta_{beta}.dem"), &t);
        for (hole, what) in [("hole_r=0.01", "plane wave"), ("hole_r=4", "cavity")] {
            let o = run_with(&path, &[hole], &[]);
            let case = format!("free-field sides, beta {beta}, {what}");
            assert_finite(&o, &case);
            let (dt, limit) = assert_near_limit(&o, &case);
            let r = &o.recorder;
            let e_max = max_abs(col(r, "E.energy"));
            let surface = max_abs(col(r, "surface.vx"));
            let apart =
                col(r, "edge_surface.vx").iter().zip(col(r, "surface.vx")).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / surface;
            eprintln!(
                "[1c] {case}: dt {dt:.4e} (limit {limit:.4e}); surface peak {surface:.5} m/s; side against centre {apart:.3e}; \
                 energy peak {e_max:.4e} J ({:.4} of the input {w:.4e} J)",
                e_max / w
            );
            if what == "plane wave" {
                // The sides move as the interior does and nothing else works
                // on the model: the input's energy and no more (measured
                // 1.0008 of it, the sides 2e-10 of the peak off, every beta).
                assert!(e_max <= 1.01 * w, "{case}: energy peak {e_max:.4e} J above the input {w:.4e} J");
                assert!(apart < 1e-8, "{case}: side against centre {apart:.3e} of the peak");
            } else {
                // The free field's traction also works on what the cavity
                // scatters to the sides, so the input is not a strict bound
                // (measured 1.24, 1.08, 1.18 of it for beta 0, 1, 1e4;
                // with the corner disks' dashpots applied one after the
                // other, beta 1e4 gave 1.2e4 times the input).
                assert!(e_max <= 1.3 * w, "{case}: energy peak {e_max:.4e} J, {:.3} of the input", e_max / w);
                assert!(surface <= 1.1, "{case}: surface peak {surface} m/s (2 M = 1)");
            }
        }
        if beta == "1" {
            blow_up(&path, &["hole_r=4"], 0.05).assert_near("[1c] free-field sides, beta 1, cavity");
        }
    }
}

// ---------------------------------------------------------------------------
// 2. Pattern B, lambda 2 to 4, pulse-driven, near the limit.

/// A bonded Pattern B bar (12 m x 1.25 m, largest radius 0.2 m) driven at
/// its left end; the other sides are free, so after the pulse nothing works
/// on it (the driven disks are held at zero x-velocity, free in y).
const PATTERN_B_BAR: &str = r#"
param lambda = 2
param r_max  = 0.2 m
param L      = 12 m
param H      = 1.25 m
param M      = 0.5 m/s
param T      = 4 ms
material rock {
  density = 2500 kg/m3
  E_c = 1.25e9 Pa
  bond { E_b = 1.25e9 Pa }
}
pack bar { pattern = B  box = (0, 0, L, H)  r_min = r_max / lambda  lambda = lambda  seed = 3  brick = (H, H) }
wave pulse = raised_cosine(M, T)
drive left { x = pulse }
monitor Q1 { at = (L / 4, H / 2)      record = vx, vy }
monitor Q2 { at = (L / 2, H / 2)      record = vx, vy }
monitor Q3 { at = (3 * L / 4, H / 2)  record = vx, vy }
monitor E  { record = kinetic, strain, energy }
run { duration = 60 ms}
"#;

#[test]
fn pattern_b_up_to_lambda_4_is_bounded_near_the_limit() {
    let dir = tmp_dir("stab-lambda");
    let path = write_scene(&dir, "bar_b.dem", PATTERN_B_BAR);
    let (m, t_drive) = (0.5, 0.004);
    for lambda in ["2", "3", "4"] {
        let o = run_scene(&path, &[&format!("lambda={lambda}")]);
        let case = format!("lambda = {lambda}");
        assert_finite(&o, &case);
        let (dt, limit) = assert_near_limit(&o, &case);
        let r = &o.recorder;
        let mut peak: f64 = 0.0;
        for q in ["Q1", "Q2", "Q3"] {
            let (vx, vy) = (col(r, &format!("{q}.vx")), col(r, &format!("{q}.vy")));
            peak = vx.iter().zip(vy).map(|(a, b)| (a * a + b * b).sqrt()).fold(peak, f64::max);
        }
        let (after, e0) = energy_after(&o, t_drive + dt);
        let (hi, lo, last) = spread(&after, e0);
        eprintln!(
            "[2] {case}: {} disks, dt {dt:.4e} (limit {limit:.4e}); interior peak speed {peak:.4} m/s ({:.3} M); \
             energy after the drive {e0:.2} J: max {hi:+.2e}, min {lo:+.2e}, final {last:+.2e}",
            o.world.disks.len(),
            peak / m
        );
        assert!(peak <= 1.5 * m, "{case}: interior peak speed {peak} above 1.5 M");
        assert!(peak >= 0.5 * m, "{case}: the pulse did not arrive ({peak})");
        assert!(last <= 0.01, "{case}: energy grew by {last:+.3e} after the drive ended");
        assert!(hi <= 0.01, "{case}: energy rose {hi:+.3e} above its value at the end of the drive");
    }
    blow_up(&path, &["lambda=2"], 0.03).assert_near("[2] lambda = 2");
}

// ---------------------------------------------------------------------------
// 3. Two materials, stiffness contrast 1e4.

/// A stiff bonded pack (E 1e9 Pa) touching a soft bonded pack (E 1e5 Pa),
/// unbonded between them; the stiff end is driven with a pulse whose tail
/// leaves the driven end long before the reflection from the soft pack
/// (an almost free end: impedance ratio 100) comes back.
const TWO_MATERIALS: &str = r#"
param M = 0.1 m/s
param T = 10 ms
material hard { density = 2500 kg/m3  E_c = 1e9 Pa  bond { E_b = 1e9 Pa } }
material soft { density = 2500 kg/m3  E_c = 1e5 Pa  bond { E_b = 1e5 Pa } }
pack stiff { material = hard  pattern = A  box = (0, 0, 30 m, 2 m)   radius = 0.25 m }
pack gel   { material = soft  pattern = A  box = (30 m, 0, 34 m, 2 m) radius = 0.25 m }
wave pulse = raised_cosine(M, T)
drive left { x = pulse }
monitor E { record = kinetic, strain, energy }
monitor S { at = (15, 1)    record = vx }
monitor G { at = (30.25, 1) record = vx, ux }
run { duration = 80 ms}
"#;

#[test]
fn stiffness_contrast_1e4_is_bounded_near_the_limit() {
    let dir = tmp_dir("stab-contrast");
    let path = write_scene(&dir, "two.dem", TWO_MATERIALS);
    let o = run_scene(&path, &[]);
    assert_finite(&o, "contrast 1e4");
    let (dt, limit) = assert_near_limit(&o, "contrast 1e4");
    let (m, t_drive) = (0.1, 0.01);
    let w = pulse_energy(RHO, (2e9f64 / RHO).sqrt(), 2.0, m, t_drive);
    let e = col(&o.recorder, "E.energy");
    let e_max = max_abs(e);
    let (after, e0) = energy_after(&o, t_drive + dt);
    let (hi, lo, last) = spread(&after, e0);
    let s_peak = max_abs(col(&o.recorder, "S.vx"));
    let g_push = max_abs(col(&o.recorder, "G.ux"));
    eprintln!(
        "[3] contrast 1e4: dt {dt:.4e} (limit {limit:.4e}); energy peak {e_max:.3} J vs work bound {w:.3} J ({:+.2e}); \
         after the drive {e0:.3} J: max {hi:+.2e}, min {lo:+.2e}, final {last:+.2e}; stiff interior peak {s_peak:.5} m/s; \
         soft interface disk pushed {g_push:.3e} m",
        e_max / w - 1.0
    );
    assert!(e_max <= 1.01 * w, "energy {e_max} J above the work bound {w} J");
    assert!(e_max >= 0.95 * w, "energy {e_max} J far below the input {w} J: the drive did not act");
    assert!(hi <= 0.01 && lo >= -0.01, "energy after the drive moved by {hi:+.3e} / {lo:+.3e}");
    assert!(s_peak <= 1.02 * m, "stiff interior peak {s_peak}");
    assert!(g_push > 1e-6, "the soft pack was never pushed ({g_push} m)");
    blow_up(&path, &[], 0.04).assert_near("[3] contrast 1e4");
}

// ---------------------------------------------------------------------------
// 4. Radius ratio 50.

/// A 5 m disk shoved by a force pulse into a bonded pack of 0.1 m disks
/// (unbonded between them). The pulse ends before it touches, so the input
/// is exactly the free-disk work, and the impact must conserve it.
const RATIO_50: &str = r#"
param F = 5e6 N
param T = 10 ms
material rock { density = 2500 kg/m3  E_c = 1e9 Pa  bond { E_b = 1e9 Pa } }
pack big   { pattern = A  box = (0, 0, 10 m, 10 m)  radius = 5 m }
pack small { pattern = A  box = (10 m, 0, 12 m, 10 m)  radius = 0.1 m }
group boulder = nearest(5, 5)
wave shove = raised_cosine(F, T)
load boulder { x = shove }
monitor E { record = kinetic, strain, energy }
monitor B { group = boulder  record = vx, ux }
monitor S { at = (10.1, 5.1)  record = vx, vy }
run { duration = 50 ms}
"#;

#[test]
fn radius_ratio_50_is_bounded_near_the_limit() {
    let dir = tmp_dir("stab-ratio");
    let path = write_scene(&dir, "ratio.dem", RATIO_50);
    let o = run_scene(&path, &[]);
    assert_finite(&o, "radius ratio 50");
    let (dt, limit) = assert_near_limit(&o, "radius ratio 50");
    let d = &o.world.disks;
    let (r_max, r_min) = (d.r_max(), d.r.iter().cloned().fold(f64::INFINITY, f64::min));
    assert!((r_max / r_min - 50.0).abs() < 1e-9);
    let boulder = (0..d.len()).max_by(|&a, &b| d.r[a].total_cmp(&d.r[b])).unwrap();
    let (f, t_load): (f64, f64) = (5e6, 0.01);
    let w = (f * t_load / 2.0).powi(2) / (2.0 * d.mass[boulder]);
    let e_max = max_abs(col(&o.recorder, "E.energy"));
    let strain = max_abs(col(&o.recorder, "E.strain"));
    let (after, e0) = energy_after(&o, t_load + dt);
    let (hi, lo, last) = spread(&after, e0);
    let push = max_abs(col(&o.recorder, "B.ux"));
    let s_peak = max_abs(col(&o.recorder, "S.vx"));
    eprintln!(
        "[4] radius ratio 50: {} disks, dt {dt:.4e} (limit {limit:.4e}); energy peak {e_max:.3} J vs work bound {w:.3} J; \
         after the load {e0:.3} J: max {hi:+.2e}, min {lo:+.2e}, final {last:+.2e}; contact strain peak {strain:.2} J, \
         boulder moved {push:.4e} m, small disk at the contact peak {s_peak:.4} m/s",
        d.len()
    );
    assert!(e_max <= 1.01 * w, "energy {e_max} J above the work bound {w} J");
    assert!(hi <= 0.01 && lo >= -0.01, "energy after the load moved by {hi:+.3e} / {lo:+.3e}");
    // The impact really happened: the boulder indents the small pack.
    assert!(strain > 0.01 * w, "no impact: strain energy peak {strain} J");
    assert!(push > 1e-3, "boulder moved only {push} m");
    blow_up(&path, &[], 0.02).assert_near("[4] radius ratio 50");
}
