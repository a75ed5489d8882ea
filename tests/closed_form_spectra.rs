//! The response-spectrum recurrence (`signal::spectra::psa`) against the
//! exact response to a piecewise-linear record, by superposed ramp
//! responses (closed form) and by the matrix exponential of the augmented
//! state (scaling and squaring), at round-off tolerance, light to heavy
//! damping.

// For its own, empty speeds cache (tests/common/mod.rs).
mod common;

use std::f64::consts::PI;

use demwave::signal::spectra::psa;

/// A deterministic uniform number in [0, 1) (a 64-bit LCG's top 53 bits).
fn lcg(state: &mut u64) -> f64 {
    *state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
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
