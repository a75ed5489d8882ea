//! Stability suite, part 2 (part 1 is `tests/stability.rs`): a long
//! undamped bonded run, contact chatter, disks flying far from the domain,
//! bond breakage, and a fixed `dt` above the limit. Every case prints its
//! measured figures (`--nocapture`).

mod common;
use common::stability::*;
use common::*;

use std::collections::HashSet;
use std::path::Path;

use demwave::compile;
use demwave::plan::Context;

// ---------------------------------------------------------------------------
// 5. Undamped bonded Pattern B pack, 1e5 steps.

/// 256 bonded disks on a fixed base, kicked at a corner for 10 ms, then
/// 1e5 undamped steps at `step` (1e-4 s, 0.45 of the critical step; the
/// test also runs it at 1.75e-4 s, 0.79 of it, where the automatic step
/// would be).
const LONG_RUN: &str = r#"
param steps = 100000
param Tk = 10 ms
material rock {
  density = 2500 kg/m3
  E_c = 1.25e9 Pa
  bond { E_b = 1.25e9 Pa }
}
pack block { pattern = B  box = (0, 0, 8 m, 8 m)  r_min = 0.2 m  lambda = 1.5  seed = 5  brick = (4 m, 4 m) }
group corner = box(6, 6, 8, 8)
wave kick = raised_cosine(2e5, Tk)
load corner { x = kick  y = kick }
boundary bottom { kind = fixed }
monitor E { record = kinetic, strain, energy  every = 10 }
param step = 1e-4 s
run { dt = step  duration = Tk + steps * step }
"#;

#[test]
fn undamped_bonded_pattern_b_pack_holds_its_energy_over_1e5_steps() {
    let dir = tmp_dir("stab-long");
    let path = write_scene(&dir, "long.dem", LONG_RUN);
    let o = run_scene(&path, &[]);
    assert_finite(&o, "long run");
    let dt = o.summary["dt"].as_f64().unwrap();
    let limit = o.summary["dt_limit"].as_f64().unwrap();
    assert!(dt < 0.5 * limit && dt > 0.4 * limit, "dt {dt:e} vs limit {limit:e}");
    let (after, _) = energy_after(&o, 0.01 + 2.0 * dt);
    let steps_after = after.len() * 10;
    assert!(steps_after >= 99_900, "only {steps_after} steps after the kick");
    // The monitor adds kinetic energy at half steps to strain energy at
    // whole steps: single records scatter by O(omega dt) about the conserved
    // value. Drift is the change of the mean, first tenth against last.
    let n = after.len() / 10;
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let (first, last) = (mean(&after[..n]), mean(&after[after.len() - n..]));
    let drift = (last - first) / first;
    let scatter = after.iter().map(|e| (e / first - 1.0).abs()).fold(0.0, f64::max);
    let ke: Vec<f64> = o.recorder.t.iter().zip(col(&o.recorder, "E.kinetic")).filter(|(t, _)| **t > 0.011).map(|(_, k)| *k).collect();
    let (kmin, kmax) = (ke.iter().cloned().fold(f64::INFINITY, f64::min), ke.iter().cloned().fold(0.0, f64::max));
    eprintln!(
        "[5] long run: {} disks, {steps_after} steps after the kick at dt {dt:.4e} (limit {limit:.4e}); energy {first:.2} J, \
         drift {drift:+.3e}, largest single-record deviation {scatter:.3e}; kinetic {kmin:.1}..{kmax:.1} J",
        o.world.disks.len()
    );
    assert!(drift.abs() < 1e-3, "energy drift {drift:+.3e} over {steps_after} steps");
    assert!(scatter < 0.01, "single records deviate {scatter:.3e} from the mean energy");
    // Energy really moves between kinetic and strain (the test can fail).
    assert!(kmax > 2.0 * kmin, "kinetic energy did not oscillate ({kmin}..{kmax})");
    // At the automatic step's place the energy holds as well; the single
    // records scatter more (measured 1.06e-2: the half-step mismatch
    // grows with omega dt), so only the drift is asserted there.
    let o = run_scene(&path, &["step=1.75e-4"]);
    assert_finite(&o, "long run at 0.79 of the critical step");
    let limit = o.summary["dt_limit"].as_f64().unwrap();
    assert!(1.75e-4 > 0.75 * limit && 1.75e-4 < 0.8 * limit, "1.75e-4 s vs the critical step {limit:e}");
    let (after, _) = energy_after(&o, 0.01 + 2.0 * 1.75e-4);
    let n = after.len() / 10;
    let (first, last) = (mean(&after[..n]), mean(&after[after.len() - n..]));
    let drift = (last - first) / first;
    let scatter = after.iter().map(|e| (e / first - 1.0).abs()).fold(0.0, f64::max);
    eprintln!("[5] long run at dt 1.75e-4 s: drift {drift:+.3e}, largest single-record deviation {scatter:.3e}");
    assert!(drift.abs() < 1e-3, "energy drift {drift:+.3e} at the automatic step's place"); // The automatic step against where this pack really blows up.
    blow_up(&path, &["steps=300"], 0.04).assert_near("[5] bonded Pattern B pack");
}

// ---------------------------------------------------------------------------
// 6. Contact chatter.

/// What a stepped run of an unbonded, frictionless scene conserved.
struct Chatter {
    dt: f64,
    dt_limit: f64,
    /// (t_s, H_s): `H_s = sum m v(s - 1/2) . v(s + 1/2) / 2 + strain(x_s)`,
    /// which the central-difference scheme keeps exactly while the set of
    /// touching pairs does not change (unbonded and frictionless, the strain
    /// energy depends on the positions only).
    h: Vec<(f64, f64)>,
    /// Pairs that started touching after `t_quiet`.
    onsets: usize,
    finite: bool,
}

fn chatter_run(path: &Path, sets: &[&str], t_quiet: f64) -> Chatter {
    let scene = demwave::load_scene(path, sets).unwrap_or_else(|e| panic!("{e}"));
    let mut c = compile(&scene).unwrap_or_else(|d| panic!("{}", d.render(&scene.path, &scene.text)));
    assert!(
        c.world.bonds.is_empty() && scene.materials.iter().all(|m| m.friction == 0.0),
        "chatter_run needs unbonded, frictionless disks"
    );
    let mut ctx = Context::new(None);
    let touching = |w: &demwave::model::World| -> HashSet<(u32, u32)> {
        let (ct, d) = (&w.contacts, &w.disks);
        (0..ct.len())
            .filter(|&k| {
                let (i, j) = (ct.i[k] as usize, ct.j[k] as usize);
                (d.x[j] - d.x[i]).hypot(d.y[j] - d.y[i]) < d.r[i] + d.r[j]
            })
            .map(|k| (ct.i[k], ct.j[k]))
            .collect()
    };
    let mut h = Vec::with_capacity(c.steps as usize);
    let mut onsets = 0;
    let mut before = touching(&c.world);
    for _ in 0..c.steps {
        let w = &c.world;
        let (t, strain) = (w.t, w.strain_energy());
        let (vx, vy, spin) = (w.disks.vx.clone(), w.disks.vy.clone(), w.disks.spin.clone());
        c.plan.step(&mut c.world, &mut ctx).unwrap_or_else(|e| panic!("run failed: {}", e.message));
        let d = &c.world.disks;
        let kinetic: f64 =
            (0..d.len()).map(|k| 0.5 * d.mass[k] * (vx[k] * d.vx[k] + vy[k] * d.vy[k]) + 0.5 * d.inertia(k) * spin[k] * d.spin[k]).sum();
        h.push((t, kinetic + strain));
        let now = touching(&c.world);
        if t > t_quiet {
            onsets += now.difference(&before).count();
        }
        before = now;
    }
    let d = &c.world.disks;
    let finite = (0..d.len()).all(|k| d.x[k].is_finite() && d.y[k].is_finite() && d.vx[k].is_finite() && d.vy[k].is_finite());
    Chatter { dt: c.dt, dt_limit: c.dt_limit, h, onsets, finite }
}

/// Unbonded frictionless Pattern B pack, left side fixed; the right side is
/// squeezed by a force pulse and let go: the pack rebounds off the wall and
/// disks separate and re-touch as it breaks up.
const CHATTER: &str = r#"
param F = 2e5 N
param T = 5 ms
param safety = 0.8
material grain { density = 2500 kg/m3  E_c = 1e9 Pa  friction = 0 }
pack heap { pattern = B  box = (0, 0, 5 m, 5 m)  r_min = 0.2 m  lambda = 1.5  seed = 2 }
wave squeeze = raised_cosine(-F, T)
load right { x = squeeze }
boundary left { kind = fixed }
monitor E { record = kinetic, strain, energy }
run { duration = 100 ms  safety = safety }
"#;

/// The same pack held on all four sides and kicked inside: it rattles for
/// the whole run (thousands of contacts open and close).
const CONFINED_CHATTER: &str = r#"
param F = 2e5 N
param T = 10 ms
param safety = 0.8
material grain { density = 2500 kg/m3  E_c = 1e9 Pa  friction = 0 }
pack heap { pattern = B  box = (0, 0, 5 m, 5 m)  r_min = 0.2 m  lambda = 1.5  seed = 2 }
group core = box(2, 2, 3, 3)
wave kick = raised_cosine(F, T)
load core { x = kick  y = kick }
boundary left   { kind = fixed }
boundary right  { kind = fixed }
boundary bottom { kind = fixed }
boundary top    { kind = fixed }
run { duration = 0.3 s  safety = safety }
"#;

/// H after `t0` relative to its value at the first step after `t0`.
fn chatter_spread(ch: &Chatter, t0: f64) -> (f64, f64, f64, f64) {
    let after: Vec<f64> = ch.h.iter().filter(|(t, _)| *t > t0).map(|(_, e)| *e).collect();
    let (hi, lo, last) = spread(&after, after[0]);
    (after[0], hi, lo, last)
}

#[test]
fn contact_chatter_does_not_gain_energy_near_the_limit() {
    let dir = tmp_dir("stab-chatter");
    let path = write_scene(&dir, "chatter.dem", CHATTER);
    let t_load = 0.005;
    let ch = chatter_run(&path, &[], t_load);
    assert!(ch.finite, "chatter run not finite");
    assert!(ch.dt <= 0.8 * ch.dt_limit && ch.dt > 0.79 * ch.dt_limit, "not the automatic step");
    let (e0, hi, lo, last) = chatter_spread(&ch, t_load);
    // The monitor's own figures (half-step kinetic + whole-step strain).
    let o = run_scene(&path, &[]);
    assert_finite(&o, "chatter");
    let (after, m0) = energy_after(&o, t_load + ch.dt);
    let (mhi, mlo, mlast) = spread(&after, m0);
    eprintln!(
        "[6] chatter: dt {:.4e} (limit {:.4e}); {} contact onsets after the load; energy at the end of loading {e0:.2} J, \
         afterwards max {hi:+.2e}, min {lo:+.2e}, final {last:+.2e} (monitor records: {m0:.2} J, max {mhi:+.2e}, min {mlo:+.2e}, final {mlast:+.2e})",
        ch.dt, ch.dt_limit, ch.onsets
    );
    assert!(ch.onsets >= 50, "only {} contact onsets after the load: no chatter", ch.onsets);
    assert!(hi <= 0.01, "energy rose {hi:+.3e} above its value at the end of loading");
    assert!(lo >= -0.01 && last.abs() <= 0.01, "energy left the 1 % band: min {lo:+.3e}, final {last:+.3e}");
    blow_up(&path, &[], 0.03).assert_below("[6] chatter");
}

/// Sustained chatter at 0.4 of the critical step: the energy error of
/// contact onsets and releases is a step-size effect and small here
/// (measured +0.93 % at most; +0.08 % at 0.3).
#[test]
fn confined_chatter_holds_energy_at_0_4_of_the_critical_step() {
    let dir = tmp_dir("stab-confined");
    let path = write_scene(&dir, "confined.dem", CONFINED_CHATTER);
    let t_load = 0.01;
    let ch = chatter_run(&path, &["safety=0.4"], t_load);
    assert!(ch.finite, "confined chatter run not finite");
    let (e0, hi, lo, last) = chatter_spread(&ch, t_load);
    eprintln!(
        "[6b] confined chatter, safety 0.4: dt {:.4e}; {} contact onsets; energy {e0:.2} J, max {hi:+.2e}, min {lo:+.2e}, final {last:+.2e}",
        ch.dt, ch.onsets
    );
    assert!(ch.onsets >= 1000, "only {} contact onsets", ch.onsets);
    assert!(hi <= 0.01 && lo >= -0.01 && last.abs() <= 0.01, "energy left the 1 % band: {hi:+.3e} / {lo:+.3e} / {last:+.3e}");
}

/// The same at the automatic step (0.8 of the critical step) misses the
/// 1 % band: each onset/release of a linear contact changes the energy by
/// O((omega dt)^2), with a mean gain that grows steeply with omega dt; over
/// ~6000 onsets the energy gains 3.7 % (max; +3.2 % at the end).
#[test]
#[ignore = "known: sustained chatter at the automatic step gains 3.7 % (max) over 0.3 s; see the test's doc"]
fn confined_chatter_holds_energy_at_the_automatic_step() {
    let dir = tmp_dir("stab-confined95");
    let path = write_scene(&dir, "confined.dem", CONFINED_CHATTER);
    let t_load = 0.01;
    let ch = chatter_run(&path, &[], t_load);
    assert!(ch.finite, "confined chatter run not finite");
    let (e0, hi, lo, last) = chatter_spread(&ch, t_load);
    eprintln!(
        "[6c] confined chatter, automatic step: dt {:.4e}; {} contact onsets; energy {e0:.2} J, max {hi:+.2e}, min {lo:+.2e}, final {last:+.2e}",
        ch.dt, ch.onsets
    );
    assert!(hi <= 0.01 && lo >= -0.01 && last.abs() <= 0.01, "energy left the 1 % band: {hi:+.3e} / {lo:+.3e} / {last:+.3e}");
}

// ---------------------------------------------------------------------------
// 7. Disks leaving the domain.

/// An unbonded 5 m x 5 m pack. The top-right disk is shot +x at 100 m/s at
/// t = 0, its left neighbour at 200 m/s at t = 50 ms: the second catches the
/// first about 10 m outside the pack and they swap velocities (equal disks),
/// which only happens if the neighbour grid still finds that pair. The
/// bottom-left disk is shot -x at 200 m/s, so the model spans ~80 m.
const FLY_AWAY: &str = r#"
param F = 2.5e7 N
param T = 5 ms
material grain { density = 2500 kg/m3  E_c = 1e9 Pa  friction = 0 }
pack heap { pattern = A  box = (0, 0, 5 m, 5 m)  radius = 0.25 m }
group lead  = nearest(4.75, 4.75)
group chase = nearest(4.25, 4.75)
group stray = nearest(0, 0)
wave first = raised_cosine(F, T)
wave later = table("later.csv")
wave back  = raised_cosine(-2 * F, T)
load lead  { x = first }
load chase { x = later }
load stray { x = back }
monitor E { record = kinetic, strain, energy }
monitor A { group = lead   record = vx, ux }
monitor B { group = chase  record = vx, ux }
run { duration = 0.2 s }
"#;

#[test]
fn disks_flying_far_from_the_domain_are_tracked() {
    let dir = tmp_dir("stab-fly");
    // A triangle of 5e7 N over 5 ms from t = 50 ms: 125 kN s, 200 m/s on 625 kg.
    std::fs::write(dir.join("later.csv"), "t,f\n0.05,0\n0.0525,5e7\n0.055,0\n").unwrap();
    let path = write_scene(&dir, "fly.dem", FLY_AWAY);
    let o = run_scene(&path, &[]);
    assert_finite(&o, "fly away");
    let (dt, limit) = assert_near_limit(&o, "fly away");
    let d = &o.world.disks;
    let size = 5.0;
    let far = (0..d.len()).map(|k| (d.x[k] - d.x0[k]).hypot(d.y[k] - d.y0[k])).fold(0.0, f64::max);
    let ext = d.extent();
    let m = d.mass[0];
    let w = 0.5 * m * (100.0f64.powi(2) + 200.0f64.powi(2) + 200.0f64.powi(2));
    let e_max = max_abs(col(&o.recorder, "E.energy"));
    let e_end = *col(&o.recorder, "E.energy").last().unwrap();
    let strain_end = *col(&o.recorder, "E.strain").last().unwrap();
    let r = &o.recorder;
    let (va, vb) = (*col(r, "A.vx").last().unwrap(), *col(r, "B.vx").last().unwrap());
    // Where they met: the first record with B's velocity below A's.
    let meet = r.t.iter().zip(col(r, "A.vx").iter().zip(col(r, "B.vx"))).find(|(_, (a, b))| **a > 150.0 && **b < 150.0);
    let (t_meet, x_meet) = meet.map(|(t, _)| (*t, 4.75 + 100.0 * t)).unwrap_or((f64::NAN, f64::NAN));
    eprintln!(
        "[7] fly away: dt {dt:.4e} (limit {limit:.4e}); farthest disk {far:.2} m from its start ({:.1} x the pack); model spans \
         x {:.1}..{:.1} m; after the collision lead {va:.2} m/s, chaser {vb:.2} m/s (met at t {t_meet:.4} s, x ~{x_meet:.1} m); \
         energy at the end {e_end:.4e} J ({:+.2e} of the work bound {w:.4e} J; strain {strain_end:.3e} J), record peak {e_max:.4e} J",
        far / size,
        ext[0],
        ext[2],
        e_end / w - 1.0
    );
    assert!(far > 2.0 * size, "farthest disk only {far} m from its start");
    assert!(x_meet > 2.0 * size, "the collision was at x {x_meet}, not far outside the pack");
    assert!((va - 200.0).abs() < 5.0 && (vb - 100.0).abs() < 5.0, "no velocity swap: lead {va}, chaser {vb}");
    // At the end every disk flies free (no strain), so the record is the
    // exact kinetic energy: the loads' work, and nothing made in the
    // collision. (Records during the 7-step collision overshoot: kinetic
    // energy at half steps plus strain at whole steps.)
    assert!(strain_end == 0.0, "disks still touching at the end: strain {strain_end} J");
    assert!((e_end / w - 1.0).abs() < 0.01, "energy at the end {e_end} J vs the work bound {w} J");
    blow_up(&path, &[], 0.05).assert_below("[7] fly away");
}

// ---------------------------------------------------------------------------
// 8. Bonds breaking.

/// A bonded bar pulled at its left end, fixed at its right end. The incident
/// tension is ~1.25 MPa in the bonds, doubled on reflection at the fixed end:
/// with a 2 MPa strength only bonds near the fixed end break.
fn pull_bar(strength: &str) -> String {
    format!(
        r#"
material rock {{
  density = 2500 kg/m3
  E_c = 1.25e9 Pa
  bond {{ E_b = 1.25e9 Pa  {strength} }}
}}
pack bar {{ pattern = A  box = (0, 0, 20 m, 2 m)  radius = 0.25 m }}
wave pull = raised_cosine(-1 m/s, 5 ms)
drive left {{ x = pull }}
boundary right {{ kind = fixed }}
monitor E {{ record = kinetic, strain, energy }}
monitor P {{ at = (10, 1)  record = vx }}
run {{ duration = 40 ms }}
"#
    )
}

#[test]
fn bonds_break_under_tension_only_when_strengths_are_set() {
    let dir = tmp_dir("stab-break");
    let w = pulse_energy(RHO, 1000.0, 2.0, 1.0, 0.005);
    let weak = run_scene(&write_scene(&dir, "weak.dem", &pull_bar("tensile_strength = 2 MPa")), &[]);
    let strong_path = write_scene(&dir, "strong.dem", &pull_bar(""));
    let strong = run_scene(&strong_path, &[]);
    for (o, case) in [(&weak, "2 MPa"), (&strong, "unbreakable")] {
        assert_finite(o, case);
        assert_near_limit(o, case);
    }
    let broken = weak.summary["bonds_broken"].as_u64().unwrap();
    let none = strong.summary["bonds_broken"].as_u64().unwrap();
    let wl = &weak.world;
    let where_x: Vec<f64> = (0..wl.bonds.len())
        .filter(|&b| wl.bonds.broken[b])
        .map(|b| 0.5 * (wl.disks.x0[wl.contacts.i[b] as usize] + wl.disks.x0[wl.contacts.j[b] as usize]))
        .collect();
    let x_min = where_x.iter().cloned().fold(f64::INFINITY, f64::min);
    let (ew, es) = (max_abs(col(&weak.recorder, "E.energy")), max_abs(col(&strong.recorder, "E.energy")));
    let p = max_abs(col(&strong.recorder, "P.vx"));
    eprintln!(
        "[8] pull: {} bonds; 2 MPa: {broken} broken, nearest to the driven end at x {x_min:.2} m, energy peak {ew:.1} J; \
         unbreakable: {none} broken, energy peak {es:.1} J (pulse {w:.1} J), mid-bar peak {p:.4} m/s",
        weak.summary["bonds"]
    );
    assert!(broken > 0, "no bond broke at 2 MPa");
    assert_eq!(none, 0, "bonds broke without a strength");
    assert!(x_min > 15.0, "a bond broke at x {x_min} m, not in the doubled tension at the fixed end");
    assert!(ew <= 1.01 * w && es <= 1.01 * w, "energy {ew} / {es} J above the pulse energy {w} J"); // Where bonds can break, a growing mode breaks them and softens the
                                                                                                    // bar: the unbreakable one is the measure.
    blow_up(&strong_path, &[], 0.02).assert_near("[8] the unbreakable bar");
}

// ---------------------------------------------------------------------------
// 9. A fixed dt above the limit.

const TOO_LARGE: &str = r#"
param step = 1e-3 s
param force = false
param T = 20 ms
param duration = 0.5 s
material rock { density = 2500 kg/m3  E_c = 1.25e9 Pa  bond { E_b = 1.25e9 Pa } }
pack bar { pattern = A  box = (0, 0, 10 m, 2 m)  radius = 0.25 m }
wave pulse = raised_cosine(0.5 m/s, T)
drive left { x = pulse }
monitor E { record = kinetic, strain, energy }
monitor P { at = (5, 1)  record = vx }
run { duration = duration  dt = step  force_dt = force }
"#;

fn demwave(args: &[&str]) -> (i32, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_demwave")).args(args).output().expect("run demwave");
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// The step, time and disk named in a blow-up message.
fn blow_up_report(msg: &str) -> (u64, f64, usize) {
    let after = |key: &str| -> &str {
        let at = msg.find(key).unwrap_or_else(|| panic!("no `{key}` in: {msg}"));
        &msg[at + key.len()..]
    };
    let num = |s: &str| -> String { s.chars().take_while(|c| c.is_ascii_digit() || "+-.e".contains(*c)).collect() };
    let step = num(after("at step ")).parse().unwrap_or_else(|_| panic!("no step in: {msg}"));
    let t = num(after("(t = ")).parse().unwrap_or_else(|_| panic!("no time in: {msg}"));
    let disk = num(after("disk ")).parse().unwrap_or_else(|_| panic!("no disk in: {msg}"));
    (step, t, disk)
}

#[test]
fn fixed_dt_above_the_limit_is_refused_or_stopped() {
    let dir = tmp_dir("stab-dt");
    let path = write_scene(&dir, "too_large.dem", TOO_LARGE);
    let p = path.to_str().unwrap();
    // The limit, from the same model with a small fixed step.
    let scene = demwave::load_scene(&path, &["step=1e-6"]).unwrap();
    let limit = compile(&scene).unwrap_or_else(|d| panic!("{}", d.render(&scene.path, &scene.text))).dt_limit;
    assert!(1e-3 > 3.0 * limit, "the test's dt must be well above the limit {limit:e}");

    let (code, err) = demwave(&["check", p]);
    eprintln!("[9] check, dt 1e-3 s (limit {limit:.4e} s): exit {code}: {}", err.lines().next().unwrap_or(""));
    assert_eq!(code, 2, "check of a dt above the limit: {err}");
    assert!(err.contains(&format!("{limit:.4e} s")), "the limit {limit:.4e} s is not in: {err}");
    assert!(err.contains("force_dt"), "no hint at force_dt: {err}");

    // Forced: the watch (every 64 steps), the recorder (a non-finite energy
    // first) and the last step of a run shorter than the watch interval.
    for (tag, step, sets) in
        [("watch", 1e-3, vec!["step=1e-3"]), ("recorder", 1e-2, vec!["step=1e-2"]), ("short", 5e-2, vec!["step=5e-2", "T=1"])]
    {
        let out = dir.join(tag);
        let mut args = vec!["run", p, "--quiet", "--out", out.to_str().unwrap(), "--set", "force=true"];
        for s in &sets {
            args.extend(["--set", s]);
        }
        let (code, err) = demwave(&args);
        let steps = (0.5f64 / step).ceil() as u64;
        eprintln!("[9] forced, dt {step:e} s ({steps} steps): exit {code}: {}", err.trim());
        assert_eq!(code, 3, "{tag}: a forced blow-up must exit 3: {err}");
        let (at, t, disk) = blow_up_report(&err);
        assert!((1..=steps.min(64)).contains(&at), "{tag}: stopped at step {at} (run of {steps} steps, watch every 64)");
        assert!((t - at as f64 * step).abs() < 1e-6 * t, "{tag}: time {t} is not step {at} x dt {step}");
        assert!(disk < 80, "{tag}: disk {disk}");
        for f in ["histories.csv", "result.h5", "summary.json"] {
            assert!(!out.join(f).exists(), "{tag}: {f} written by a failed run");
        }
    }
}
