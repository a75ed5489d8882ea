//! Two verification gaps closed against references that do not come from
//! the code under test:
//!
//! 1. table resampling (`waves::record::uniform`): a ramp (exact), a sine
//!    on non-uniform times (an independent interpolant, and the linear
//!    interpolation error bound), and a scene's acceleration table through
//!    to the velocity a drive imposes (exact integrals of the table);
//! 2. local damping (`run { damping = d }`): a single-degree-of-freedom
//!    oscillator (one disk bonded to a fixed one) whose half-cycle
//!    amplitude ratio is `sqrt((1 - d) / (1 + d))` and half period
//!    `(pi / 2 w) (1 / sqrt(1 + d) + 1 / sqrt(1 - d))`.

mod common;
use common::*;

use std::f64::consts::PI;

use demwave::scene::WaveShape;
use demwave::waves::record::uniform;

/// A deterministic uniform number in [0, 1) (a 64-bit LCG's top 53 bits).
fn lcg(state: &mut u64) -> f64 {
    *state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

/// The piecewise-linear interpolant of (t, v) at `x` (inside the table),
/// by bisection: independent of `uniform`'s forward scan.
fn interpolant(t: &[f64], v: &[f64], x: f64) -> f64 {
    let k = t.partition_point(|&s| s <= x).clamp(1, t.len() - 1);
    let a = (x - t[k - 1]) / (t[k] - t[k - 1]);
    v[k - 1] + a * (v[k] - v[k - 1])
}

/// The sample count and interval `uniform` promises: the table's span in
/// whole steps of its smallest interval (rounded), the interval then
/// adjusted so those steps span it exactly.
fn expected_grid(t: &[f64]) -> (usize, f64) {
    let smallest = t.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    let span = t[t.len() - 1] - t[0];
    let n = (span / smallest).round() as usize + 1;
    (n, span / (n - 1) as f64)
}

// ---------------------------------------------------------------------
// 1. Table resampling
// ---------------------------------------------------------------------

/// A ramp `v = a + b t` on non-uniform times (starting at t0 = 0.37 s, not
/// 0) is resampled exactly: linear interpolation of a linear function has
/// no error, so every output sample `s` equals `a + b (t0 + s h)` to
/// round-off (tolerance 1e-13 of the ramp's size: a few ulps of the
/// interpolation's products). The sample count is `round(span / h_min) +
/// 1` and `h = span / (count - 1)`, checked to 1e-15 relative; the first
/// and last samples are the table's ends.
#[test]
fn resampling_a_ramp_is_exact_at_every_sample() {
    let (a, b) = (-1.3, 42.5);
    let gaps = [0.0131, 0.0207, 0.0100003, 0.0452, 0.0118, 0.0333, 0.0101, 0.0275, 0.0199, 0.0604, 0.0142];
    let mut t = vec![0.37];
    for g in gaps {
        t.push(t[t.len() - 1] + g);
    }
    let v: Vec<f64> = t.iter().map(|&x| a + b * x).collect();
    let (h, out) = uniform(&t, &v).unwrap();
    let (n, h_expected) = expected_grid(&t);
    assert_eq!(out.len(), n, "sample count");
    assert!((h - h_expected).abs() <= 1e-15 * h_expected, "h = {h:e}, expected {h_expected:e}");
    let scale = a.abs() + b.abs() * t[t.len() - 1];
    let worst = out.iter().enumerate().map(|(s, &y)| (y - (a + b * (t[0] + s as f64 * h_expected))).abs()).fold(0.0, f64::max);
    eprintln!(
        "uniform ramp: {n} samples every {h:.6e} s (smallest table interval 0.0100003 s); max error {:.2e} of the ramp (tol 1e-13)",
        worst / scale
    );
    assert!(worst <= 1e-13 * scale, "ramp resampled with error {worst:e}");
    assert!((out[0] - v[0]).abs() <= 1e-15 * scale && (out[n - 1] - v[v.len() - 1]).abs() <= 1e-13 * scale, "ends");
}

/// `sin(2 pi f t)` on 400 jittered times (intervals 1 to 2.5 times the
/// smallest): each output sample at `t0 + s h` is compared with the
/// piecewise-linear interpolant of the table computed here by bisection
/// (tolerance 1e-12: both are one interpolation of O(1) values, so they
/// differ by round-off only; a wrong interval, a shifted grid or an
/// off-by-one sample count is O(h f) = 1e-2), and with the sine itself
/// within the linear-interpolation bound `dt_k^2 max|f''| / 8`, `dt_k`
/// the table interval the sample falls in (plus 1e-12).
#[test]
fn resampling_a_nonuniform_sine_is_its_linear_interpolant() {
    let f = 3.0;
    let w = 2.0 * PI * f;
    let mut rng = 17u64;
    let mut t = vec![0.0];
    for _ in 0..399 {
        t.push(t[t.len() - 1] + 2e-3 * (1.0 + 1.5 * lcg(&mut rng)));
    }
    let v: Vec<f64> = t.iter().map(|&x| (w * x).sin()).collect();
    let (h, out) = uniform(&t, &v).unwrap();
    let (n, h_expected) = expected_grid(&t);
    assert_eq!(out.len(), n, "sample count");
    assert!((h - h_expected).abs() <= 1e-15 * h_expected, "h = {h:e}, expected {h_expected:e}");
    let (mut vs_interp, mut vs_sine) = (0.0f64, 0.0f64);
    for (s, &y) in out.iter().enumerate() {
        let x = t[0] + s as f64 * h_expected;
        vs_interp = vs_interp.max((y - interpolant(&t, &v, x)).abs());
        let k = t.partition_point(|&q| q <= x).clamp(1, t.len() - 1);
        let bound = (t[k] - t[k - 1]).powi(2) * w * w / 8.0;
        let err = (y - (w * x).sin()).abs();
        assert!(err <= bound + 1e-12, "sample {s} at t = {x}: |resampled - sin| = {err:e} above the bound {bound:e}");
        vs_sine = vs_sine.max(err / bound);
    }
    eprintln!(
        "uniform sine: {n} samples every {h:.6e} s; max |resampled - interpolant| {vs_interp:.2e} (tol 1e-12); |resampled - sin| up to {vs_sine:.3} of the bound"
    );
    assert!(vs_interp <= 1e-12, "resampled sine differs from its interpolant by {vs_interp:e}");
}

/// An acceleration table (in cm/s2, scale 2, no baseline correction) on
/// non-uniform times that are whole multiples of its smallest interval
/// (4 ms), so that the resampled record is the table's own
/// piecewise-linear function. Through the scene's `wave` block
/// (`table` -> `uniform` -> exact integration): its value (the velocity)
/// at arbitrary times must be the exact integral of the table,
/// `V_k + a_k tau + (a_{k+1} - a_k) tau^2 / (2 dt_k)`, its derivative the
/// table itself and its integral the displacement, each to 1e-12 of its
/// peak (round-off of the cumulative sums); and a lone disk driven by it
/// must move at the wave's value at its half-step times (to 1e-12 m/s).
/// A wrong interval in the resampling shifts a kink by 4 ms and the
/// velocity by ~1e-2 of its peak.
#[test]
fn a_scene_acceleration_table_reaches_the_drive_as_its_exact_integral() {
    let h0 = 0.004;
    let steps = [0usize, 1, 3, 4, 7, 9, 10, 14, 15, 19, 25, 26, 30];
    let vals = [0.0, 35.0, -12.0, 60.0, 18.0, -40.0, -45.0, 22.0, 5.0, 30.0, -8.0, 0.0, 0.0];
    let t: Vec<f64> = steps.iter().map(|&s| s as f64 * h0).collect();
    let factor = 2.0 * 1e-2;
    let a: Vec<f64> = vals.iter().map(|v| v * factor).collect();
    let dir = tmp_dir("gaps-table");
    let mut csv = String::from("t,a\n");
    for (x, y) in t.iter().zip(vals) {
        csv.push_str(&format!("{x},{y}\n"));
    }
    std::fs::write(dir.join("acc.csv"), csv).unwrap();
    let dt = 1e-4;
    let scene = format!(
        "material rock {{ density = 2500 kg/m3  E_c = 1e9 Pa }}\n\
         pack one {{ pattern = A  box = (0, 0, 0.5, 0.5)  radius = 0.25 }}\n\
         wave quake {{ data = table(\"acc.csv\")  quantity = acceleration  unit = \"cm/s2\"  baseline = none  scale = 2 }}\n\
         drive all {{ x = quake }}\n\
         monitor D {{ group = all  record = vx }}\n\
         run {{ duration = 0.14 s  dt = {dt} s }}\n"
    );
    let path = write_scene(&dir, "table.dem", &scene);
    // The table's exact integrals at x (inside it).
    let exact = |x: f64| -> (f64, f64, f64) {
        let (mut vel, mut disp) = (0.0, 0.0);
        for k in 0..t.len() - 1 {
            let dtk = t[k + 1] - t[k];
            let slope = (a[k + 1] - a[k]) / dtk;
            let tau = (x - t[k]).min(dtk);
            if tau < 0.0 {
                break;
            }
            let (v_end, d_end) =
                (vel + a[k] * tau + 0.5 * slope * tau * tau, disp + vel * tau + 0.5 * a[k] * tau * tau + slope * tau.powi(3) / 6.0);
            if x <= t[k + 1] {
                return (a[k] + slope * tau, v_end, d_end);
            }
            (vel, disp) = (v_end, d_end);
        }
        unreachable!("x outside the table")
    };
    let scene_checked = demwave::load_scene(&path, &[]).unwrap();
    let wave = scene_checked.waves.iter().find(|w| w.name == "quake").unwrap();
    assert!(matches!(wave.shape, WaveShape::Motion(_)), "an acceleration table becomes a ground motion");
    let samples: Vec<f64> = (0..=1200).map(|k| k as f64 * t[t.len() - 1] / 1200.0 * 0.999_999_7).collect();
    let peak = |f: &dyn Fn(f64) -> f64| samples.iter().map(|&x| f(x).abs()).fold(0.0, f64::max);
    let (pa, pv, pd) = (peak(&|x| exact(x).0), peak(&|x| exact(x).1), peak(&|x| exact(x).2));
    let (mut ea, mut ev, mut ed) = (0.0f64, 0.0f64, 0.0f64);
    for &x in &samples {
        let (acc, vel, disp) = exact(x);
        ea = ea.max((wave.derivative(x) - acc).abs() / pa);
        ev = ev.max((wave.value(x) - vel).abs() / pv);
        ed = ed.max((wave.integral(x) - disp).abs() / pd);
    }
    let o = run_scene(&path, &[]);
    let r = &o.recorder;
    let vx = col(r, "D.vx");
    let mut drive_err = 0.0f64;
    let mut compared = 0;
    for (k, (&tk, &v)) in r.t.iter().zip(vx).enumerate().skip(1) {
        let half = tk - 0.5 * dt;
        if half < t[t.len() - 1] {
            drive_err = drive_err.max((v - exact(half).1).abs());
            compared += 1;
        } else {
            // Beyond the record the ground keeps its final velocity.
            assert!((v - exact(t[t.len() - 1]).1).abs() < 1e-12, "after the record, sample {k}: {v}");
        }
    }
    eprintln!(
        "table -> wave: acceleration err {ea:.2e}, velocity {ev:.2e}, displacement {ed:.2e} of their peaks (tol 1e-12); \
         driven disk's vx vs exact at the half steps: {drive_err:.2e} m/s over {compared} steps (peak {pv:.3e} m/s, tol 1e-12)"
    );
    assert!(ea < 1e-12 && ev < 1e-12 && ed < 1e-12, "the wave is not the table's exact integral");
    assert!(compared > 1000 && drive_err < 1e-12, "the drive does not carry the table's velocity");
}

// ---------------------------------------------------------------------
// 2. Local damping
// ---------------------------------------------------------------------

/// One disk bonded to a fixed one, only its x free: a single-degree-of-
/// freedom oscillator of stiffness `k = E_c + E_b` (contact kn = E_c, bond
/// kbn Ab = E_b on equal disks) and mass `m = rho D^2`, kicked by a short
/// force pulse and then free.
fn oscillator(alpha: f64, dt: f64, duration: f64, force: f64, pulse: f64) -> String {
    format!(
        "material rock {{ density = 2500 kg/m3  E_c = 1e9 Pa  bond {{ E_b = 1e9 Pa }} }}\n\
         pack pair {{ pattern = A  box = (0, 0, 1, 0.5)  radius = 0.25 }}\n\
         group base = nearest(0.25, 0.25)\n\
         group mass = nearest(0.75, 0.25)\n\
         fix base x y rotation\n\
         fix mass y rotation\n\
         wave kick = raised_cosine({force} N, {pulse} s)\n\
         load mass {{ x = kick }}\n\
         monitor S {{ group = mass  record = ux }}\n\
         monitor E {{ record = kinetic, strain, energy }}\n\
         run {{ duration = {duration} s  dt = {dt} s  damping = {alpha} }}\n"
    )
}

/// The extrema of `u` after `t0` (value, from a parabola through the
/// three samples around each discrete extremum) and the zero crossings
/// (linear interpolation between the two samples around each).
fn extrema_and_crossings(t: &[f64], u: &[f64], t0: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut peaks, mut zeros) = (Vec::new(), Vec::new());
    for k in 1..u.len() - 1 {
        if t[k] <= t0 {
            continue;
        }
        let (a, b, c) = (u[k - 1], u[k], u[k + 1]);
        if (b > a && b >= c) || (b < a && b <= c) {
            let denom = a - 2.0 * b + c;
            let shift = if denom != 0.0 { 0.5 * (a - c) / denom } else { 0.0 };
            peaks.push(b - 0.25 * (a - c) * shift);
        }
        if a != 0.0 && (a < 0.0) != (b < 0.0) {
            zeros.push(t[k - 1] + (t[k] - t[k - 1]) * a / (a - b));
        }
    }
    (peaks, zeros)
}

/// PFC local damping on an SDOF oscillator, against its closed form.
/// The damping force `-d |F| sign(v)` makes the spring `k (1 + d)` while
/// the disk moves away from rest and `k (1 - d)` while it comes back, so
/// each half cycle the amplitude falls by `sqrt((1 - d) / (1 + d))` (the
/// kinetic energy at the crossing, `k (1 - d) A^2 / 2`, becomes
/// `k (1 + d) A'^2 / 2` at the next extremum), a full cycle by `(1 - d) /
/// (1 + d)`, zero crossings are `(pi / 2 w) (1 / sqrt(1 + d) + 1 /
/// sqrt(1 - d))` apart, and the energy never rises. Checked for d = 0
/// (amplitude kept), 0.05 and 0.3, at dt = T / 500 (`w dt = 0.0126`).
///
/// Tolerances, from the scheme: the damping reads the sign of the
/// half-step velocity `v(t - dt/2)` with the force at `t`, so at each
/// extremum the switch from `k (1 + d)` to `k (1 - d)` comes up to one
/// step late. That step's force error `2 d k A` changes the velocity by
/// `2 d w^2 A dt` where `v` is O(w^2 A dt): an energy error of at most
/// `2 d (w dt)^2` of `E` in that step (the only steps where the energy may
/// rise), an amplitude error of `O(d (w dt)^2)` per half cycle, but a
/// *time* shift of up to `2 d dt / (1 - d)` per extremum (the velocity
/// error over the returning deceleration `(1 - d) w^2 A`): the phase error
/// of local damping is first order in dt. So: each half-cycle amplitude
/// ratio within `2 (w dt)^2 = 3.2e-4` of the closed form (measured 1e-10,
/// 6e-6 and 7.5e-5; damping applied twice or as `d F` instead of `d |F|
/// sign(v)` is off by 5e-2 or more); each half period within `2 d dt /
/// ((1 - d) T_half) + (w dt)^2` (the late switch, plus the scheme's
/// frequency error `(w dt)^2 / 24` and the crossings' interpolation); the
/// energy (the monitor's `kinetic + strain`) rising in no step by more than
/// `2 d (w dt)^2` of itself and falling from each zero crossing to the
/// next; undamped, within `(w dt)^2 / 2` of its start (the monitor's strain
/// at the half step, `k ((u_n + u_{n+1}) / 2)^2 / 2`, exceeds the scheme's
/// conserved `k u_n u_{n+1} / 2` by `(k dt^2 / 8) v^2`, up to `(w dt)^2 / 4`
/// of E).
#[test]
fn local_damping_decays_an_oscillator_at_the_closed_form_rate() {
    let (m, k): (f64, f64) = (2500.0 * 0.5 * 0.5, 2e9);
    let w = (k / m).sqrt();
    let period = 2.0 * PI / w;
    let dt = period / 500.0;
    let pulse = period / 10.0;
    // Impulse F T / 2 for an amplitude of about 1e-5 m.
    let force = 2.0 * m * w * 1e-5 / pulse;
    let wdt = w * dt;
    let ratio_tol = 2.0 * wdt * wdt;
    let dir = tmp_dir("gaps-damping");
    for alpha in [0.0, 0.05, 0.3] {
        let cycles = if alpha == 0.3 { 8.0 } else { 12.0 };
        let path = write_scene(&dir, &format!("sdof-{alpha}.dem"), &oscillator(alpha, dt, pulse + cycles * period, force, pulse));
        let o = run_scene(&path, &[]);
        let r = &o.recorder;
        assert_eq!(o.world.disks.len(), 2, "two disks");
        assert_eq!(o.world.contacts.bonded, 1, "one bond");
        let u = col(r, "S.ux");
        let t_free = pulse + dt;
        let (peaks, zeros) = extrema_and_crossings(&r.t, u, t_free);
        assert!(peaks.len() >= 12, "d = {alpha}: only {} extrema", peaks.len());
        // Each extremum is on the other side of rest from the one before.
        assert!(peaks.windows(2).all(|p| p[0] * p[1] < 0.0), "d = {alpha}: extrema do not alternate");
        let half = ((1.0 - alpha) / (1.0 + alpha)).sqrt();
        let worst_ratio = peaks.windows(2).map(|p| (p[1].abs() / p[0].abs() - half).abs() / half).fold(0.0, f64::max);
        let full: Vec<f64> = peaks.windows(3).map(|p| p[2].abs() / p[0].abs()).collect();
        let full_mean = full.iter().sum::<f64>() / full.len() as f64;
        let half_period = PI / (2.0 * w) * (1.0 / (1.0 + alpha).sqrt() + 1.0 / (1.0 - alpha).sqrt());
        let half_tol = 2.0 * alpha * dt / ((1.0 - alpha) * half_period) + wdt * wdt;
        let half_devs: Vec<f64> = zeros.windows(2).map(|z| ((z[1] - z[0]) - half_period) / half_period).collect();
        let worst_half = half_devs.iter().map(|d| d.abs()).fold(0.0, f64::max);
        let mean_half = half_devs.iter().sum::<f64>() / half_devs.len() as f64;
        // Energy once the kick is over.
        let e = col(r, "E.energy");
        let first = r.t.partition_point(|&t| t <= t_free);
        let (times, after) = (&r.t[first..], &e[first..]);
        let e0 = after[0];
        let rise = after.windows(2).map(|p| (p[1] - p[0]) / p[0]).fold(f64::MIN, f64::max);
        let swing = after.iter().map(|e| (e / e0 - 1.0).abs()).fold(0.0, f64::max);
        let at_crossings: Vec<f64> = zeros.iter().map(|&z| after[times.partition_point(|&t| t < z)]).collect();
        eprintln!(
            "local damping d = {alpha}: {} extrema, {} crossings; half-cycle ratio closed form {half:.6}, worst rel dev {worst_ratio:.2e} (tol {ratio_tol:.2e}); \
             full cycle mean {full_mean:.6} vs {:.6}; half period worst rel dev {worst_half:.2e} (mean {mean_half:.2e}, tol {half_tol:.2e}); \
             energy: largest rise in a step {rise:.2e} of itself (tol {:.2e}), largest |E / E0 - 1| {swing:.2e}, final E / E0 {:.4e}",
            peaks.len(),
            zeros.len(),
            (1.0 - alpha) / (1.0 + alpha),
            2.0 * alpha * wdt * wdt,
            after[after.len() - 1] / e0
        );
        assert!(worst_ratio <= ratio_tol, "d = {alpha}: half-cycle amplitude ratio off the closed form by {worst_ratio:e}");
        assert!(worst_half <= half_tol, "d = {alpha}: half period off the closed form by {worst_half:e} (tol {half_tol:e})");
        if alpha == 0.0 {
            assert!(swing <= 0.5 * wdt * wdt, "undamped energy swings by {swing:e} of E0, above (w dt)^2 / 2");
        } else {
            assert!(rise <= 2.0 * alpha * wdt * wdt, "d = {alpha}: the energy rose by {rise:e} of itself in one step");
            assert!(at_crossings.windows(2).all(|p| p[1] < p[0]), "d = {alpha}: the energy rose over a half cycle: {at_crossings:?}");
        }
    }
}
