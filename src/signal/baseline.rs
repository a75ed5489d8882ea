//! Integration of an acceleration record to velocity and displacement, and
//! baseline correction that brings the ground back to rest at the end.
//!
//! The record is `a_k` at `t_k = k h` from t = 0, linear between samples,
//! with the ground at rest at t = 0.

/// An acceleration record with its velocity and displacement at the samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Integrated {
    /// Acceleration (m/s^2).
    pub acc: Vec<f64>,
    /// Velocity (m/s), 0 at t = 0.
    pub vel: Vec<f64>,
    /// Displacement (m), 0 at t = 0.
    pub disp: Vec<f64>,
}

/// The exact integrals of the piecewise-linear acceleration `acc` sampled
/// every `h` (s), from rest:
/// `v_{k+1} = v_k + h (a_k + a_{k+1}) / 2`,
/// `d_{k+1} = d_k + h v_k + h^2 (a_k / 3 + a_{k+1} / 6)`.
pub fn integrate(acc: &[f64], h: f64) -> Integrated {
    let mut vel = Vec::with_capacity(acc.len());
    let mut disp = Vec::with_capacity(acc.len());
    if !acc.is_empty() {
        vel.push(0.0);
        disp.push(0.0);
    }
    let (mut v, mut d) = (0.0, 0.0);
    for pair in acc.windows(2) {
        d += h * v + h * h * (pair[0] / 3.0 + pair[1] / 6.0);
        v += 0.5 * h * (pair[0] + pair[1]);
        vel.push(v);
        disp.push(d);
    }
    Integrated { acc: acc.to_vec(), vel, disp }
}

/// Which polynomial baseline [`correct`] adds to the acceleration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Baseline {
    /// Leave the record as it is.
    None,
    /// `c0 + c1 tau`: zero final velocity and displacement.
    Linear,
    /// `c0 + c1 tau + c2 tau^2`: zero final velocity and displacement with the
    /// smallest sum of squared velocity samples.
    Quadratic,
}

/// The baseline [`correct`] added and the end state it removed.
#[derive(Clone, Debug, PartialEq)]
pub struct Correction {
    /// Coefficients (m/s^2) of the polynomial in `tau = t / t_end` added to the
    /// acceleration, lowest degree first; empty for [`Baseline::None`].
    pub coefficients: Vec<f64>,
    /// Final velocity (m/s) of the uncorrected record.
    pub final_velocity_before: f64,
    /// Final displacement (m) of the uncorrected record.
    pub final_displacement_before: f64,
}

/// `sum_j c_j tau^j` by Horner's rule.
fn polynomial(coefficients: &[f64], tau: f64) -> f64 {
    coefficients.iter().rev().fold(0.0, |sum, c| sum * tau + c)
}

/// The final velocity and displacement of an integrated record.
fn end_state(record: &Integrated) -> (f64, f64) {
    (record.vel.last().copied().unwrap_or(0.0), record.disp.last().copied().unwrap_or(0.0))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The responses of `tau^0 .. tau^degree` sampled like the record, through
/// the same [`integrate`], so the constraints they build hold to round-off
/// for the discrete record rather than for a continuous idealisation.
fn basis_responses(samples: usize, h: f64, degree: usize) -> Vec<Integrated> {
    let t_steps = (samples - 1) as f64;
    (0..=degree)
        .map(|power| {
            let sampled: Vec<f64> = (0..samples).map(|k| (k as f64 / t_steps).powi(power as i32)).collect();
            integrate(&sampled, h)
        })
        .collect()
}

/// The quadratic's freedom left by the two end constraints: the direction
/// `n` in coefficient space with zero final velocity and displacement (the
/// cross product of the constraint rows), and the step `s` along it that
/// minimizes `|v_particular + s v_n|^2` over the velocity samples.
fn least_velocity_step(basis: &[Integrated], particular_velocity: &[f64]) -> ([f64; 3], f64) {
    let ends: Vec<(f64, f64)> = basis.iter().map(end_state).collect();
    let [(v0, d0), (v1, d1), (v2, d2)] = [ends[0], ends[1], ends[2]];
    let null = [v1 * d2 - v2 * d1, v2 * d0 - v0 * d2, v0 * d1 - v1 * d0];
    let null_velocity: Vec<f64> = (0..particular_velocity.len()).map(|k| null.iter().zip(basis).map(|(c, b)| c * b.vel[k]).sum()).collect();
    let step = -dot(particular_velocity, &null_velocity) / dot(&null_velocity, &null_velocity);
    (null, step)
}

/// Integrates `acc` (sampled every `h` s from t = 0) after adding a
/// polynomial baseline `p(tau)`, `tau = t / t_end`, `t_end = (n - 1) h`.
///
/// [`Baseline::Linear`] and [`Baseline::Quadratic`] choose the coefficients so
/// that the record integrated by [`integrate`] ends with zero velocity and
/// displacement, exactly up to round-off: the 2x2 system is built from the
/// sampled basis polynomials integrated the same way. The quadratic's
/// remaining freedom minimizes the sum of squared corrected velocity samples
/// (a one-dimensional least squares along the constraints' null direction).
/// [`Baseline::None`], or a record of fewer than two samples, is integrated
/// unchanged.
pub fn correct(acc: &[f64], h: f64, baseline: Baseline) -> (Integrated, Correction) {
    let raw = integrate(acc, h);
    let (final_velocity_before, final_displacement_before) = end_state(&raw);
    let unchanged = |coefficients: Vec<f64>| Correction { coefficients, final_velocity_before, final_displacement_before };
    let degree = match baseline {
        Baseline::None => return (raw, unchanged(Vec::new())),
        Baseline::Linear => 1,
        Baseline::Quadratic => 2,
    };
    if acc.len() < 2 {
        // At rest at t = 0 is already at rest at the end.
        return (raw, unchanged(vec![0.0; degree + 1]));
    }
    let basis = basis_responses(acc.len(), h, degree);
    let (v0, d0) = end_state(&basis[0]);
    let (v1, d1) = end_state(&basis[1]);
    // Cramer's rule on [v0 v1; d0 d1] c = -[v_end; d_end]; the determinant is
    // about -t_end^3 / 12, never zero for t_end > 0.
    let determinant = v0 * d1 - v1 * d0;
    let c0 = (-final_velocity_before * d1 + final_displacement_before * v1) / determinant;
    let c1 = (-final_displacement_before * v0 + final_velocity_before * d0) / determinant;
    let mut coefficients = vec![c0, c1];
    if baseline == Baseline::Quadratic {
        let particular_velocity: Vec<f64> =
            raw.vel.iter().zip(&basis[0].vel).zip(&basis[1].vel).map(|((v, b0), b1)| v + c0 * b0 + c1 * b1).collect();
        let (null, step) = least_velocity_step(&basis, &particular_velocity);
        coefficients = vec![c0 + step * null[0], c1 + step * null[1], step * null[2]];
    }
    let t_steps = (acc.len() - 1) as f64;
    let corrected: Vec<f64> = acc.iter().enumerate().map(|(k, a)| a + polynomial(&coefficients, k as f64 / t_steps)).collect();
    (integrate(&corrected, h), Correction { coefficients, final_velocity_before, final_displacement_before })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn peak(values: &[f64]) -> f64 {
        values.iter().fold(0.0f64, |m, v| m.max(v.abs()))
    }

    #[test]
    fn linear_acceleration_integrates_exactly() {
        let h = 0.01;
        let acc: Vec<f64> = (0..501).map(|k| 1.0 + 2.0 * k as f64 * h).collect();
        let r = integrate(&acc, h);
        let mut err = 0.0f64;
        for (k, (v, d)) in r.vel.iter().zip(&r.disp).enumerate() {
            let t = k as f64 * h;
            err = err.max((v - (t + t * t)).abs()).max((d - (t * t / 2.0 + t * t * t / 3.0)).abs());
        }
        eprintln!("integrate linear acceleration: max abs err {err:.2e} (tol 1e-12)");
        assert!(err < 1e-12);
        assert_eq!(integrate(&[], h), Integrated { acc: vec![], vel: vec![], disp: vec![] });
    }

    #[test]
    fn sine_integrates_to_its_closed_form() {
        let (amplitude, period) = (2.0, 1.0);
        let h = period / 2000.0;
        let w = 2.0 * PI / period;
        let acc: Vec<f64> = (0..=3000).map(|k| amplitude * (w * k as f64 * h).sin()).collect();
        let r = integrate(&acc, h);
        let velocity = |t: f64| amplitude / w * (1.0 - (w * t).cos());
        let displacement = |t: f64| amplitude / w * (t - (w * t).sin() / w);
        let (peak_v, peak_d) = (2.0 * amplitude / w, displacement(1.5 * period));
        let (mut v_err, mut d_err) = (0.0f64, 0.0f64);
        for (k, (v, d)) in r.vel.iter().zip(&r.disp).enumerate() {
            let t = k as f64 * h;
            v_err = v_err.max((v - velocity(t)).abs() / peak_v);
            d_err = d_err.max((d - displacement(t)).abs() / peak_d);
        }
        eprintln!("integrate sine: v err {v_err:.2e} of peak |v| (tol 1e-6), d err {d_err:.2e} of peak |d| (tol 1e-6)");
        assert!(v_err < 1e-6 && d_err < 1e-6);
    }

    /// A Gaussian's second derivative (it leaves the ground at rest, 1 m/s^2
    /// peak) plus the offset and drift 0.01 + 0.002 t m/s^2, 30 s at 100 Hz.
    fn drifting_record(h: f64) -> Vec<f64> {
        let (centre, width) = (5.0, 0.5);
        (0..=3000)
            .map(|k| {
                let t = k as f64 * h;
                let x: f64 = (t - centre) / width;
                -0.5 * (4.0 * x * x - 2.0) * (-x * x).exp() + 0.01 + 0.002 * t
            })
            .collect()
    }

    #[test]
    fn none_leaves_the_drift() {
        let h = 0.01;
        let acc = drifting_record(h);
        let (r, c) = correct(&acc, h, Baseline::None);
        assert_eq!(r, integrate(&acc, h));
        assert!(c.coefficients.is_empty());
        assert_eq!((c.final_velocity_before, c.final_displacement_before), (r.vel[3000], r.disp[3000]));
        eprintln!("baseline None: v_end {:.4} m/s, d_end {:.4} m left in place", r.vel[3000], r.disp[3000]);
        // 0.01 t + 0.001 t^2 and 0.005 t^2 + t^3 / 3000 at 30 s.
        assert!((r.vel[3000] - 1.2).abs() < 1e-6 && (r.disp[3000] - 13.5).abs() < 1e-6);
    }

    #[test]
    fn linear_and_quadratic_bring_the_ground_to_rest() {
        let h = 0.01;
        let acc = drifting_record(h);
        let mut velocity_energy = Vec::new();
        for baseline in [Baseline::Linear, Baseline::Quadratic] {
            let (r, c) = correct(&acc, h, baseline);
            let v_end = r.vel[3000].abs() / peak(&r.vel);
            let d_end = r.disp[3000].abs() / peak(&r.disp);
            eprintln!(
                "baseline {baseline:?}: |v_end| {v_end:.2e} of peak |v|, |d_end| {d_end:.2e} of peak |d| (tol 1e-9), coefficients {:?}",
                c.coefficients
            );
            assert!(v_end < 1e-9 && d_end < 1e-9);
            assert_eq!(c.coefficients.len(), if baseline == Baseline::Linear { 2 } else { 3 });
            assert!((c.final_velocity_before - 1.2).abs() < 1e-6);
            velocity_energy.push(dot(&r.vel, &r.vel));
        }
        // The pulse alone ends at rest, so the linear baseline is the drift.
        let (_, linear) = correct(&acc, h, Baseline::Linear);
        let coefficient_err = (linear.coefficients[0] + 0.01).abs().max((linear.coefficients[1] + 0.002 * 30.0).abs() / 0.06);
        eprintln!("baseline Linear recovers -(0.01 + 0.002 t): rel err {coefficient_err:.2e} (tol 1e-9)");
        assert!(coefficient_err < 1e-9);
        // Linear is the quadratic family's c2 = 0 member, so cannot do better.
        assert!(velocity_energy[1] <= velocity_energy[0]);
    }

    #[test]
    fn quadratic_velocity_is_least_squares_optimal() {
        let h = 0.01;
        let acc = drifting_record(h);
        let (r, _) = correct(&acc, h, Baseline::Quadratic);
        let basis = basis_responses(acc.len(), h, 2);
        let (null, _) = least_velocity_step(&basis, &r.vel);
        let null_velocity: Vec<f64> = (0..r.vel.len()).map(|k| null.iter().zip(&basis).map(|(c, b)| c * b.vel[k]).sum()).collect();
        // The normal equation: the optimum's velocity is orthogonal to the
        // only direction it may still move in.
        let cosine = dot(&r.vel, &null_velocity) / (dot(&r.vel, &r.vel) * dot(&null_velocity, &null_velocity)).sqrt();
        eprintln!("baseline Quadratic: cos(v, null direction) {cosine:.2e} (tol 1e-9)");
        assert!(cosine.abs() < 1e-9);
    }

    #[test]
    fn short_records_are_left_alone() {
        for baseline in [Baseline::Linear, Baseline::Quadratic] {
            let (r, c) = correct(&[0.4], 0.01, baseline);
            assert_eq!((r.vel, r.disp), (vec![0.0], vec![0.0]));
            assert!(c.coefficients.iter().all(|&x| x == 0.0));
        }
        assert!(correct(&[], 0.01, Baseline::Quadratic).0.vel.is_empty());
    }
}
