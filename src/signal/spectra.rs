//! Response spectra: the peak response of damped single-degree-of-freedom
//! (SDOF) oscillators to a ground-acceleration record.

use std::f64::consts::PI;

/// 100 natural periods log-spaced from 0.01 s to 10 s, both ends included.
pub fn default_periods() -> Vec<f64> {
    const COUNT: usize = 100;
    const FIRST: f64 = 0.01;
    const LAST: f64 = 10.0;
    let log_span = (LAST / FIRST).ln();
    let mut periods: Vec<f64> = (0..COUNT).map(|i| FIRST * (log_span * i as f64 / (COUNT - 1) as f64).exp()).collect();
    // Pin the end exactly so callers can rely on 10 s being present.
    periods[COUNT - 1] = LAST;
    periods
}

/// One sample interval of the exact solution for a ground acceleration that
/// is linear between samples: `[u, v]_{k+1} = A [u, v]_k + B [a_k, a_{k+1}]`.
#[derive(Clone, Copy, Debug)]
struct Recurrence {
    a: [[f64; 2]; 2],
    b: [[f64; 2]; 2],
}

impl Recurrence {
    /// Nigam & Jennings (1969) closed forms for `u'' + 2 zeta w u' + w^2 u = -a_g`.
    fn new(period: f64, damping: f64, dt: f64) -> Self {
        let (w, zeta) = (2.0 * PI / period, damping);
        let root = (1.0 - zeta * zeta).sqrt();
        let wd = w * root;
        let (w2, w3) = (w * w, w * w * w);
        let decay = (-zeta * w * dt).exp();
        let (sin, cos) = (wd * dt).sin_cos();
        let a = [[decay * (zeta / root * sin + cos), decay * sin / wd], [-w / root * decay * sin, decay * (cos - zeta / root * sin)]];
        let k1 = (2.0 * zeta * zeta - 1.0) / (w2 * dt);
        let k2 = 2.0 * zeta / (w3 * dt);
        let damped_cos = cos - zeta / root * sin;
        let velocity_mix = wd * sin + zeta * w * cos;
        let b = [
            [decay * ((k1 + zeta / w) * sin / wd + (k2 + 1.0 / w2) * cos) - k2, -decay * (k1 * sin / wd + k2 * cos) - 1.0 / w2 + k2],
            [
                decay * ((k1 + zeta / w) * damped_cos - (k2 + 1.0 / w2) * velocity_mix) + 1.0 / (w2 * dt),
                -decay * (k1 * damped_cos - k2 * velocity_mix) - 1.0 / (w2 * dt),
            ],
        ];
        Recurrence { a, b }
    }

    fn step(&self, [u, v]: [f64; 2], acc_now: f64, acc_next: f64) -> [f64; 2] {
        let [a, b] = [self.a, self.b];
        [
            a[0][0] * u + a[0][1] * v + b[0][0] * acc_now + b[0][1] * acc_next,
            a[1][0] * u + a[1][1] * v + b[1][0] * acc_now + b[1][1] * acc_next,
        ]
    }
}

/// Peak |relative displacement| (m) of a damped SDOF oscillator of natural
/// period `period` (s) and damping ratio `damping` (in [0, 1)) under the
/// ground acceleration `acc` (m/s^2) sampled every `dt` (s).
///
/// Solves `u'' + 2 zeta w u' + w^2 u = -a_g(t)` from rest at t = 0, with
/// `a_g` linear between samples, by the exact recurrence of Nigam & Jennings
/// (1969), so the only error is round-off. The peak is taken over the record
/// samples and over the record only: pad `acc` with zeros for a
/// free-vibration tail.
pub fn sdof_peak(acc: &[f64], dt: f64, period: f64, damping: f64) -> f64 {
    assert!(dt > 0.0, "sdof_peak: dt must be positive");
    assert!(period > 0.0, "sdof_peak: period must be positive");
    assert!((0.0..1.0).contains(&damping), "sdof_peak: damping ratio {damping} is outside [0, 1)");
    let recurrence = Recurrence::new(period, damping, dt);
    let mut state = [0.0, 0.0];
    let mut peak = 0.0f64;
    for pair in acc.windows(2) {
        state = recurrence.step(state, pair[0], pair[1]);
        peak = peak.max(state[0].abs());
    }
    peak
}

/// Pseudo-spectral acceleration (m/s^2), `w^2 sdof_peak`, for each of
/// `periods` at damping ratio `damping`.
pub fn psa(acc: &[f64], dt: f64, periods: &[f64], damping: f64) -> Vec<f64> {
    periods.iter().map(|&period| (2.0 * PI / period).powi(2) * sdof_peak(acc, dt, period, damping)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn omega(period: f64) -> f64 {
        2.0 * PI / period
    }

    #[test]
    fn default_periods_span_0_01_to_10_s() {
        let periods = default_periods();
        assert_eq!(periods.len(), 100);
        assert_eq!(periods[0], 0.01);
        assert_eq!(periods[99], 10.0);
        let ratio = periods[1] / periods[0];
        let spread = periods.windows(2).map(|p| (p[1] / p[0] - ratio).abs()).fold(0.0, f64::max);
        eprintln!("default_periods: ratio {ratio:.6}, max deviation {spread:.2e} (tol 1e-12)");
        assert!(spread < 1e-12);
    }

    /// B rebuilt from a linear particular solution plus the homogeneous
    /// solution A carries, an independent route to the published closed forms.
    #[test]
    fn recurrence_matches_particular_plus_homogeneous_solution() {
        let mut worst = 0.0f64;
        for (period, damping, dt) in [(0.05, 0.05, 0.01), (1.0, 0.05, 0.01), (10.0, 0.02, 0.01), (0.3, 0.0, 0.002), (2.0, 0.5, 0.02)] {
            let r = Recurrence::new(period, damping, dt);
            let w = omega(period);
            for (column, (acc_now, acc_next)) in [(1.0, 0.0), (0.0, 1.0)].into_iter().enumerate() {
                // u_p = p0 + p1 t solves the ODE for a_g = acc_now + slope t.
                let slope = (acc_next - acc_now) / dt;
                let p1 = -slope / (w * w);
                let p0 = (-acc_now - 2.0 * damping * w * p1) / (w * w);
                let u = p0 + p1 * dt - r.a[0][0] * p0 - r.a[0][1] * p1;
                let v = p1 - r.a[1][0] * p0 - r.a[1][1] * p1;
                let scale = u.abs().max(v.abs() * dt);
                worst = worst.max((u - r.b[0][column]).abs() / scale).max((v - r.b[1][column]).abs() * dt / scale);
            }
        }
        eprintln!("Nigam-Jennings B vs particular solution: max rel err {worst:.2e} (tol 1e-8)");
        assert!(worst < 1e-8);
    }

    #[test]
    fn step_load_peaks_at_the_closed_form() {
        let a0 = 1.5;
        let mut worst = 0.0f64;
        for damping in [0.0, 0.05, 0.2] {
            for period in [0.05, 0.3, 1.0, 4.0] {
                let dt = period / 200.0;
                let acc = vec![a0; 20 * 200 + 1];
                let expected = a0 * (1.0 + (-PI * damping / (1.0 - damping * damping).sqrt()).exp());
                let got = psa(&acc, dt, &[period], damping)[0];
                worst = worst.max((got - expected).abs() / expected);
            }
        }
        eprintln!("psa step: max rel err {:.4} % (tol 0.5 %)", 100.0 * worst);
        assert!(worst < 5e-3);
    }

    /// A sine switched on abruptly starts a free vibration as large as the
    /// steady state, and the peak over the record keeps it for good. The
    /// forcing is therefore ramped in by a raised cosine over 20 decay times
    /// (1 / (zeta w)) and held for 20 more, which leaves the transient below
    /// 1e-5 of the steady amplitude, also at resonance.
    #[test]
    fn harmonic_load_peaks_at_the_steady_state() {
        let (a0, damping) = (0.8, 0.05);
        let mut worst = 0.0f64;
        for period in [0.2, 1.0] {
            let w = omega(period);
            for r in [0.5, 1.0, 2.0] {
                let forcing = r * w;
                let dt = period.min(2.0 * PI / forcing) / 200.0;
                let decay_time = 1.0 / (damping * w);
                let ramp = 20.0 * decay_time;
                let samples = (40.0 * decay_time / dt).ceil() as usize + 1;
                let acc: Vec<f64> = (0..samples)
                    .map(|k| {
                        let t = k as f64 * dt;
                        let envelope = if t < ramp { 0.5 * (1.0 - (PI * t / ramp).cos()) } else { 1.0 };
                        a0 * envelope * (forcing * t).sin()
                    })
                    .collect();
                let expected = a0 / ((1.0 - r * r).powi(2) + (2.0 * damping * r).powi(2)).sqrt();
                let got = psa(&acc, dt, &[period], damping)[0];
                let rel = (got - expected).abs() / expected;
                eprintln!("psa harmonic T = {period} s, r = {r}: rel err {:.4} % (tol 0.5 %)", 100.0 * rel);
                worst = worst.max(rel);
            }
        }
        assert!(worst < 5e-3);
    }

    /// Band-limited noise under a rise / strong / decay envelope, 20 s at 100 Hz.
    fn realistic_record(dt: f64) -> Vec<f64> {
        let samples = (20.0 / dt).round() as usize + 1;
        let white = super::super::test_noise::uniform(samples, 2024);
        // Two-pole resonator near 3 Hz: the colour of a typical record.
        let (radius, theta) = (0.97, 2.0 * PI * 3.0 * dt);
        let (mut y1, mut y2) = (0.0, 0.0);
        let coloured: Vec<f64> = white
            .iter()
            .map(|x| {
                let y = 2.0 * radius * theta.cos() * y1 - radius * radius * y2 + x;
                (y2, y1) = (y1, y);
                y
            })
            .collect();
        let envelope = |t: f64| match t {
            t if t < 2.0 => (t / 2.0).powi(2),
            t if t < 7.0 => 1.0,
            t if t < 15.0 => (1.0 - (t - 7.0) / 8.0).powi(2),
            _ => 0.0,
        };
        let shaped: Vec<f64> = coloured.iter().enumerate().map(|(k, y)| y * envelope(k as f64 * dt)).collect();
        let peak = shaped.iter().fold(0.0f64, |m, y| m.max(y.abs()));
        shaped.iter().map(|y| 3.0 * y / peak).collect()
    }

    /// RK4 on the same ODE and the same piecewise-linear a_g, 50 sub-steps per
    /// sample interval. Nigam-Jennings yields the response at the samples
    /// only, so the peak here is also taken at the samples, like with like.
    fn rk4_peak(acc: &[f64], dt: f64, period: f64, damping: f64) -> f64 {
        const SUBSTEPS: usize = 50;
        let w = omega(period);
        let h = dt / SUBSTEPS as f64;
        let rhs = |u: f64, v: f64, a_g: f64| (v, -a_g - 2.0 * damping * w * v - w * w * u);
        let (mut u, mut v, mut peak) = (0.0f64, 0.0f64, 0.0f64);
        for pair in acc.windows(2) {
            let a_g = |s: f64| pair[0] + (pair[1] - pair[0]) * s / dt;
            for j in 0..SUBSTEPS {
                let s = j as f64 * h;
                let (k1u, k1v) = rhs(u, v, a_g(s));
                let (k2u, k2v) = rhs(u + 0.5 * h * k1u, v + 0.5 * h * k1v, a_g(s + 0.5 * h));
                let (k3u, k3v) = rhs(u + 0.5 * h * k2u, v + 0.5 * h * k2v, a_g(s + 0.5 * h));
                let (k4u, k4v) = rhs(u + h * k3u, v + h * k3v, a_g(s + h));
                u += h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
                v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            }
            peak = peak.max(u.abs());
        }
        peak
    }

    #[test]
    fn realistic_record_matches_an_independent_rk4() {
        let (dt, damping) = (0.01, 0.05);
        let acc = realistic_record(dt);
        let periods: Vec<f64> = default_periods().into_iter().filter(|&p| (0.05..=5.0).contains(&p)).collect();
        let spectrum = psa(&acc, dt, &periods, damping);
        let mut worst = (0.0f64, 0.0);
        for (&period, &got) in periods.iter().zip(&spectrum) {
            let expected = omega(period).powi(2) * rk4_peak(&acc, dt, period, damping);
            let rel = (got - expected).abs() / expected;
            if rel > worst.0 {
                worst = (rel, period);
            }
        }
        eprintln!(
            "psa realistic record vs RK4 ({} periods 0.05-5 s): max rel err {:.2e} % at T = {:.3} s (tol 1 %)",
            periods.len(),
            100.0 * worst.0,
            worst.1
        );
        assert!(worst.0 < 1e-2);
    }

    #[test]
    fn short_records_and_zero_damping() {
        assert_eq!(sdof_peak(&[], 0.01, 1.0, 0.05), 0.0);
        assert_eq!(sdof_peak(&[3.0], 0.01, 1.0, 0.05), 0.0);
        // Undamped step response peaks at exactly twice the static value.
        let got = psa(&[1.0; 401], 0.005, &[1.0], 0.0)[0];
        assert!((got - 2.0).abs() < 1e-9, "undamped step psa {got}");
    }
}
