//! Four verification gaps, each closed against a reference that does not
//! come from the code under test:
//!
//! 1. table resampling (`waves::record::uniform`): a ramp (exact), a sine
//!    on non-uniform times (an independent interpolant, and the linear
//!    interpolation error bound), and a scene's acceleration table through
//!    to the velocity a drive imposes (exact integrals of the table);
//! 2. local damping (`run { damping = d }`): a single-degree-of-freedom
//!    oscillator (one disk bonded to a fixed one) whose half-cycle
//!    amplitude ratio is `sqrt((1 - d) / (1 + d))` and half period
//!    `(pi / 2 w) (1 / sqrt(1 + d) + 1 / sqrt(1 - d))`;
//! 3. the response-spectrum recurrence (`signal::spectra::psa`): the exact
//!    response to a piecewise-linear record, by superposed ramp responses
//!    (closed form) and by the matrix exponential of the augmented state
//!    (scaling and squaring), at round-off tolerance;
//! 4. the critical time step (`physics::critical_step`): a fixed-fixed 1D
//!    chain (`omega_max = 2 sqrt(k / m) sin(N pi / 2 (N + 1))`) and a
//!    periodic square lattice with shear springs, rotations and bond
//!    moments (the largest eigenvalue of its 3 x 3 Bloch matrix over the
//!    lattice's wave vectors).

mod common;
use common::*;

use std::f64::consts::PI;

use demwave::scene::WaveShape;
use demwave::signal::spectra::psa;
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

// ---------------------------------------------------------------------
// 3. Response spectrum recurrence
// ---------------------------------------------------------------------

/// Response of `u'' + 2 xi w u' + w^2 u = -t H(t)` from rest (a unit ramp
/// of ground acceleration): `-(t - 2 xi / w) / w^2 - 2 xi / w^3 e cos(wd t)
/// + (1 - 2 xi^2) / (w^2 wd) e sin(wd t)`, `e = exp(-xi w t)`.
fn ramp_response(t: f64, w: f64, xi: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    let wd = w * (1.0 - xi * xi).sqrt();
    let e = (-xi * w * t).exp();
    let (s, c) = (wd * t).sin_cos();
    -(t - 2.0 * xi / w) / (w * w) - 2.0 * xi / (w * w * w) * e * c + (1.0 - 2.0 * xi * xi) / (w * w * wd) * e * s
}

/// `exp(a)` of a 4 x 4 matrix by scaling and squaring with a 30-term
/// Taylor series (the scaled norm below 1/2: truncation far below 1e-16).
fn expm4(a: [[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mul = |x: &[[f64; 4]; 4], y: &[[f64; 4]; 4]| {
        let mut z = [[0.0; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                z[i][j] = (0..4).map(|k| x[i][k] * y[k][j]).sum();
            }
        }
        z
    };
    let norm: f64 = a.iter().map(|r| r.iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max);
    let squarings = if norm > 0.5 { (norm / 0.5).log2().ceil() as u32 } else { 0 };
    let scale = 0.5f64.powi(squarings as i32);
    let b: Vec<[f64; 4]> = a.iter().map(|r| r.map(|x| x * scale)).collect();
    let b: [[f64; 4]; 4] = [b[0], b[1], b[2], b[3]];
    let mut sum = [[0.0; 4]; 4];
    let mut term = [[0.0; 4]; 4];
    for i in 0..4 {
        sum[i][i] = 1.0;
        term[i][i] = 1.0;
    }
    for n in 1..30 {
        term = mul(&term, &b).map(|r| r.map(|x| x / n as f64));
        for i in 0..4 {
            for j in 0..4 {
                sum[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..squarings {
        sum = mul(&sum, &sum);
    }
    sum
}

/// Peak |u| over the samples, by the exact flow of the augmented linear
/// system `z = (w u, v, a_g / w, (a_{k+1} - a_k) / w)` over one interval:
/// `z' dt = [[0, W, 0, 0], [-W, -2 xi W, -W, 0], [0, 0, 0, 1], [0, 0, 0, 0]] z`,
/// `W = w dt`, whose matrix exponential carries both the homogeneous
/// solution and the linear forcing's particular one.
fn expm_peak(acc: &[f64], dt: f64, period: f64, xi: f64) -> f64 {
    let w = 2.0 * PI / period;
    let big_w = w * dt;
    let phi = expm4([[0.0, big_w, 0.0, 0.0], [-big_w, -2.0 * xi * big_w, -big_w, 0.0], [0.0, 0.0, 0.0, 1.0], [0.0; 4]]);
    let (mut y1, mut y2, mut peak) = (0.0f64, 0.0f64, 0.0f64);
    for p in acc.windows(2) {
        let z = [y1, y2, p[0] / w, (p[1] - p[0]) / w];
        let next = |row: &[f64; 4]| row.iter().zip(&z).map(|(a, b)| a * b).sum::<f64>();
        (y1, y2) = (next(&phi[0]), next(&phi[1]));
        peak = peak.max((y1 / w).abs());
    }
    peak
}

/// Periods from a third of a sample interval to 10 s.
fn spectrum_periods(dt: f64) -> Vec<f64> {
    vec![0.3 * dt, 0.5 * dt, dt, 2.0 * dt, 5.0 * dt, 0.1, 0.37, 1.0, 3.0, 10.0]
}

const SPECTRUM_DAMPINGS: [f64; 5] = [0.0, 0.05, 0.5, 0.9, 0.99];

/// A record made of a few trapezoids and triangles (kinks at samples, zero
/// at t = 0 and after 3 s, 4 s long at dt = 0.01 s) is a sum of ramps
/// `c_j (t - t_j)+` with `c_j` its slope changes, so the response at each
/// sample is `sum c_j U(t - t_j)` with `U` the closed-form unit-ramp
/// response: PSA `w^2 max_k |u(t_k)|` (the peak over the samples, as the
/// code takes it) must match `psa` to 1e-9 relative for xi = 0, 0.05,
/// 0.5, 0.9 and 0.99 and periods from 0.3 dt to 10 s. Round-off of the
/// superposition (terms ~100 times the response) is ~1e-13; the existing
/// unit tests checked 0.5 to 1 %.
#[test]
fn psa_matches_the_closed_form_response_to_piecewise_linear_pulses() {
    let dt = 0.01;
    let n = 401;
    // (start, rise, hold, fall) in samples and the height.
    let pulses =
        [(5usize, 10usize, 20usize, 7usize, 2.0), (60, 3, 0, 3, -3.5), (90, 40, 15, 60, 1.2), (230, 1, 2, 1, 4.0), (260, 25, 0, 25, -1.7)];
    let mut acc = vec![0.0; n];
    for &(s, rise, hold, fall, height) in &pulses {
        for (k, a) in acc.iter_mut().enumerate() {
            let x = k as f64 - s as f64;
            let shape = if x <= 0.0 {
                0.0
            } else if x < rise as f64 {
                x / rise as f64
            } else if x <= (rise + hold) as f64 {
                1.0
            } else if x < (rise + hold + fall) as f64 {
                1.0 - (x - (rise + hold) as f64) / fall as f64
            } else {
                0.0
            };
            *a += height * shape;
        }
    }
    assert_eq!(acc[0], 0.0);
    // Slope changes at each sample.
    let kinks: Vec<(f64, f64)> = (0..n - 1)
        .filter_map(|j| {
            let before = if j == 0 { 0.0 } else { (acc[j] - acc[j - 1]) / dt };
            let after = (acc[j + 1] - acc[j]) / dt;
            let c = after - before;
            (c != 0.0).then_some((j as f64 * dt, c))
        })
        .collect();
    let mut worst = (0.0f64, 0.0, 0.0);
    for xi in SPECTRUM_DAMPINGS {
        let periods = spectrum_periods(dt);
        let got = psa(&acc, dt, &periods, xi);
        for (&period, &g) in periods.iter().zip(&got) {
            let w = 2.0 * PI / period;
            let peak = (1..n)
                .map(|k| kinks.iter().map(|&(tj, c)| c * ramp_response(k as f64 * dt - tj, w, xi)).sum::<f64>().abs())
                .fold(0.0, f64::max);
            let expected = w * w * peak;
            let rel = (g - expected).abs() / expected;
            if rel > worst.0 {
                worst = (rel, period, xi);
            }
            assert!(rel < 1e-9, "T = {period} s, xi = {xi}: psa {g}, closed form {expected} (rel {rel:e})");
        }
    }
    eprintln!(
        "psa vs closed-form ramp superposition ({} kinks): worst rel err {:.2e} at T = {} s, xi = {} (tol 1e-9)",
        kinks.len(),
        worst.0,
        worst.1,
        worst.2
    );
}

/// A random record (400 samples, uniform in [-1, 1] m/s2, a 1.5 Hz
/// harmonic on top) against the response by the matrix exponential of the
/// augmented state (`expm_peak`), same dampings and periods, 1e-9
/// relative: the two are exact solutions of the same ODE by different
/// algebra, so they agree to round-off (~1e-13, growing with the record's
/// length).
#[test]
fn psa_matches_a_matrix_exponential_reference_on_a_random_record() {
    let dt = 0.005;
    let mut rng = 99u64;
    let acc: Vec<f64> = (0..400).map(|k| 2.0 * lcg(&mut rng) - 1.0 + 0.8 * (2.0 * PI * 1.5 * k as f64 * dt).sin()).collect();
    let mut worst = (0.0f64, 0.0, 0.0);
    for xi in SPECTRUM_DAMPINGS {
        let periods = spectrum_periods(dt);
        let got = psa(&acc, dt, &periods, xi);
        for (&period, &g) in periods.iter().zip(&got) {
            let expected = (2.0 * PI / period).powi(2) * expm_peak(&acc, dt, period, xi);
            let rel = (g - expected).abs() / expected;
            if rel > worst.0 {
                worst = (rel, period, xi);
            }
            assert!(rel < 1e-9, "T = {period} s, xi = {xi}: psa {g}, matrix exponential {expected} (rel {rel:e})");
        }
    }
    eprintln!("psa vs matrix-exponential reference: worst rel err {:.2e} at T = {} s, xi = {} (tol 1e-9)", worst.0, worst.1, worst.2);
}

// ---------------------------------------------------------------------
// 4. Critical time step
// ---------------------------------------------------------------------

const RHO: f64 = 2500.0;
const RADIUS: f64 = 0.25;
const E_C: f64 = 1e9;
const E_B: f64 = 3e9;
const KAPPA: f64 = 1.5;
const KAPPA_B: f64 = 3.0;
const RADIUS_MULT: f64 = 1.2;

fn lattice_material() -> String {
    format!(
        "material rock {{ density = {RHO} kg/m3  E_c = {E_C} Pa  kappa = {KAPPA}  \
         bond {{ E_b = {E_B} Pa  kappa = {KAPPA_B}  radius_mult = {RADIUS_MULT} }} }}\n"
    )
}

/// The closed-form springs of one bonded pair of equal disks (docs/method.md
/// §2): normal `E_c + kbn Ab`, shear `E_c / kappa + kbn Ab / kappa_b`,
/// rotational `kbn Ib`, with `kbn = E_b / 2r`, `rb = eta r`, `Ab = 2 rb`,
/// `Ib = (2/3) rb^3`; the disk's mass `rho D^2` (bulk density over a
/// lattice cell) and inertia `m r^2 / 2`.
fn pair_springs() -> (f64, f64, f64, f64, f64) {
    let kbn = E_B / (2.0 * RADIUS);
    let rb = RADIUS_MULT * RADIUS;
    let (ab, ib) = (2.0 * rb, 2.0 / 3.0 * rb.powi(3));
    let kn = E_C + kbn * ab;
    let ks = E_C / KAPPA + kbn * ab / KAPPA_B;
    let kr = kbn * ib;
    let m = RHO * (2.0 * RADIUS).powi(2);
    (kn, ks, kr, m, m * RADIUS * RADIUS / 2.0)
}

fn compile(dir: &std::path::Path, name: &str, text: &str) -> demwave::plan::compile::Compiled {
    let path = write_scene(dir, name, text);
    let scene = demwave::load_scene(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
    demwave::compile(&scene).unwrap_or_else(|d| panic!("{}", d.render(&scene.path, &scene.text)))
}

/// The estimate's `omega_max^2 = theta + r` and its relative residual;
/// `theta = omega^2 / (1 + residual)`.
fn estimate(c: &demwave::plan::compile::Compiled) -> (f64, f64) {
    let critical = c.step.critical.expect("a critical step");
    assert_eq!(c.step.limit, critical.dt, "the limit is the critical step");
    ((2.0 / critical.dt).powi(2), critical.residual)
}

/// The estimate against the exact `omega_max^2`: the Ritz value `theta`
/// is never above it, `theta + r` (what the step is taken from) never below
/// it, `r` is below 1e-3 of theta (docs/time_step.md: 1.9e-3 on the paper
/// bar, 80 steps), and where the 80 steps span the free degrees of freedom
/// (`exhaustive`) theta is the eigenvalue to 1e-12.
fn check_bracket(case: &str, theta: f64, lambda: f64, residual: f64, exact: f64, exhaustive: bool) {
    assert!(theta <= exact * (1.0 + 1e-12), "{case}: Ritz value {theta:e} above the eigenvalue {exact:e}");
    assert!(lambda >= exact * (1.0 - 1e-12), "{case}: theta + residual {lambda:e} below the eigenvalue {exact:e}");
    assert!(residual < 1e-3, "{case}: residual {residual:e}");
    if exhaustive {
        assert!((theta / exact - 1.0).abs() < 1e-12, "{case}: Ritz value {theta:e}, eigenvalue {exact:e}");
    }
}

/// Largest eigenvalue of a real symmetric 3 x 3 matrix, by cyclic Jacobi
/// rotations (to round-off).
fn largest_eigenvalue_3(mut a: [[f64; 3]; 3]) -> f64 {
    for _ in 0..50 {
        let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
        if off <= 1e-30 * (a[0][0].powi(2) + a[1][1].powi(2) + a[2][2].powi(2)) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let (c, s) = (1.0 / (t * t + 1.0).sqrt(), t / (t * t + 1.0).sqrt());
            // a <- J^T a J with J the rotation in the (p, q) plane.
            for row in a.iter_mut() {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (rp, rq) = (a[p], a[q]);
            a[p] = std::array::from_fn(|k| c * rp[k] - s * rq[k]);
            a[q] = std::array::from_fn(|k| s * rp[k] + c * rq[k]);
        }
    }
    a[0][0].max(a[1][1]).max(a[2][2])
}

/// A 1D chain of N equal bonded disks between two fixed ones, only x free:
/// `M^-1 K = (k / m) tridiag(-1, 2, -1)`, `omega_max^2 = (4 k / m)
/// sin^2(N pi / 2 (N + 1))`, `k = E_c + kbn Ab` (the contact's and the
/// bond's normal springs in parallel; `radius_mult = 1.2` so `Ab = 2.4 r`),
/// `m = rho D^2` (the bulk density over a lattice cell). For N = 40 the
/// Lanczos iteration spans the free degrees of freedom (it stops on an
/// invariant subspace) and must find the eigenvalue to 1e-12; for N = 400
/// it does not (the top eigenvalues are 5e-5 apart), and the exact value
/// must lie in the bracket `[theta, theta + r]` the code reports, `r`
/// below 1e-3 (`check_bracket`). Leaving out the bond (k = E_c: a factor
/// 4.6), taking `Ab = 2 r` (1.2), or the disk's mass as `rho pi r^2`
/// instead of `rho D^2` (pi / 4) is far outside these.
#[test]
fn critical_step_of_a_fixed_fixed_chain_is_the_closed_form() {
    let dir = tmp_dir("gaps-chain");
    let (kn, _, _, m, _) = pair_springs();
    for n in [40usize, 400] {
        let text = format!(
            "{}pack chain {{ pattern = A  box = (0, 0, {}, {})  radius = {RADIUS} }}\n\
             fix all y rotation\nfix left x\nfix right x\nrun {{ duration = 1 ms }}\n",
            lattice_material(),
            (n + 2) as f64 * 2.0 * RADIUS,
            2.0 * RADIUS
        );
        let c = compile(&dir, &format!("chain{n}.dem"), &text);
        assert_eq!(c.world.disks.len(), n + 2);
        assert_eq!((c.world.contacts.len(), c.world.contacts.bonded), (n + 1, n + 1), "the chain's bonds and no other pair");
        let exact = 4.0 * kn / m * (n as f64 * PI / (2.0 * (n as f64 + 1.0))).sin().powi(2);
        let (lambda, residual) = estimate(&c);
        let theta = lambda / (1.0 + residual);
        let dt_exact = 2.0 / exact.sqrt();
        eprintln!(
            "chain N = {n}: critical step {:.10e} s, closed form {dt_exact:.10e} s (rel {:.2e}); theta / exact - 1 = {:.2e}, residual {residual:.2e}; \
             disk mass {} (closed form {m})",
            c.dt_limit,
            c.dt_limit / dt_exact - 1.0,
            theta / exact - 1.0,
            c.world.disks.mass[1]
        );
        check_bracket(&format!("chain N = {n}"), theta, lambda, residual, exact, n == 40);
    }
}

/// A periodic N x N square lattice of equal bonded disks, every degree of
/// freedom free: a Bloch wave `(Ux, Uy, i Theta) e^{i q.x}` (phases `px =
/// qx D`, `py = qy D` of the N x N allowed wave vectors `2 pi j / N`) sees
/// the real symmetric matrix (per cell: one bond along x, one along y)
/// `Dxx = 4 kn sx^2 + 4 ks sy^2`, `Dyy = 4 kn sy^2 + 4 ks sx^2`,
/// `DxT = 2 r ks sin py`, `DyT = -2 r ks sin px`, `DTT = 4 ks r^2 (cx^2 +
/// cy^2) + 4 kr (sx^2 + sy^2)` (`s = sin(p / 2)`, `c = cos(p / 2)`),
/// scaled by `M^-1/2` (`m, m, I`); `omega_max^2` is its largest
/// eigenvalue over the wave vectors. With these springs (`kappa = 1.5`,
/// bond `kappa = 3`, `radius_mult = 1.2`) it lies at `px = py = 3 pi / 2`,
/// a mode coupling translation and spin, 5 % or more above each uncoupled
/// candidate (the spin at q = 0, `16 ks / m`; the corner translation, `4
/// (kn + ks) / m`; the corner's bond rotation, `8 kr / I`), so the normal
/// and shear springs, their lever arms, the bond's moment, the mass and
/// the inertia all set it. N = 4 (48 degrees of freedom, spanned) must
/// match to 1e-12; N = 12 (432) must lie in the reported bracket, as for
/// the chain.
#[test]
fn critical_step_of_a_periodic_lattice_is_its_dispersion_maximum() {
    let dir = tmp_dir("gaps-lattice");
    let (kn, ks, kr, m, inertia) = pair_springs();
    let r = RADIUS;
    for n in [4usize, 12] {
        let side = n as f64 * 2.0 * r;
        let text = format!(
            "{}pack grid {{ pattern = A  box = (0, 0, {side}, {side})  radius = {r}  periodic = x, y }}\nrun {{ duration = 1 ms }}\n",
            lattice_material()
        );
        let c = compile(&dir, &format!("grid{n}.dem"), &text);
        assert_eq!(c.world.disks.len(), n * n);
        assert_eq!((c.world.contacts.len(), c.world.contacts.bonded), (2 * n * n, 2 * n * n), "nearest-neighbour bonds only");
        let mut exact = 0.0f64;
        let mut at = (0, 0);
        for jx in 0..n {
            for jy in 0..n {
                let (px, py) = (2.0 * PI * jx as f64 / n as f64, 2.0 * PI * jy as f64 / n as f64);
                let (sx, sy) = ((px / 2.0).sin().powi(2), (py / 2.0).sin().powi(2));
                let (cx, cy) = ((px / 2.0).cos().powi(2), (py / 2.0).cos().powi(2));
                let dxx = 4.0 * kn * sx + 4.0 * ks * sy;
                let dyy = 4.0 * kn * sy + 4.0 * ks * sx;
                let dxt = 2.0 * r * ks * py.sin();
                let dyt = -2.0 * r * ks * px.sin();
                let dtt = 4.0 * ks * r * r * (cx + cy) + 4.0 * kr * (sx + sy);
                let mi = (m * inertia).sqrt();
                let lam = largest_eigenvalue_3([[dxx / m, 0.0, dxt / mi], [0.0, dyy / m, dyt / mi], [dxt / mi, dyt / mi, dtt / inertia]]);
                if lam > exact {
                    (exact, at) = (lam, (jx, jy));
                }
            }
        }
        let (lambda, residual) = estimate(&c);
        let theta = lambda / (1.0 + residual);
        eprintln!(
            "periodic lattice {n} x {n}: omega_max^2 estimate {lambda:.10e}, dispersion maximum {exact:.10e} at j = {at:?} (rel {:.2e}); \
             theta / exact - 1 = {:.2e}, residual {residual:.2e}; spin mode 16 ks / m = {:.6e}, corner translation 4 (kn + ks) / m = {:.6e}",
            lambda / exact - 1.0,
            theta / exact - 1.0,
            16.0 * ks / m,
            4.0 * (kn + ks) / m
        );
        // The maximum is a coupled mode, above both uncoupled candidates.
        assert!(exact > 1.05 * (16.0 * ks / m).max(4.0 * (kn + ks) / m).max(8.0 * kr / inertia), "{n} x {n}: uncoupled maximum");
        check_bracket(&format!("periodic lattice {n} x {n}"), theta, lambda, residual, exact, n == 4);
    }
}
