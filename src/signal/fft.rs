//! The continuous Fourier amplitude spectrum of a sampled record, and the
//! real transforms behind it and behind the band-pass filter, by the
//! `realfft` crate (over `rustfft`): any length, planned once per length.

use realfft::num_complex::Complex;
use realfft::RealFftPlanner;

/// The smallest power of two that is at least `n` (1 for `n = 0`): the
/// padded lengths the spectra and the filter use (any length would do;
/// these keep their frequency grids what they were).
pub fn next_pow2(n: usize) -> usize {
    n.max(1).next_power_of_two()
}

/// The spectrum of the real sequence `x`: `X_k = sum_j x_j exp(-2 pi i j
/// k / n)` for `k = 0..=n/2`.
pub fn real_forward(x: &[f64]) -> Vec<Complex<f64>> {
    let plan = RealFftPlanner::<f64>::new().plan_fft_forward(x.len());
    let mut input = x.to_vec();
    let mut spectrum = plan.make_output_vec();
    plan.process(&mut input, &mut spectrum).expect("buffers of the plan's lengths");
    spectrum
}

/// The real sequence of length `n` whose [`real_forward`] is `spectrum`
/// (`n / 2 + 1` values; the imaginary parts at 0 Hz and, for an even `n`,
/// at the Nyquist frequency are taken as zero), with the `1/n` scaling.
pub fn real_inverse(mut spectrum: Vec<Complex<f64>>, n: usize) -> Vec<f64> {
    let plan = RealFftPlanner::<f64>::new().plan_fft_inverse(n);
    spectrum[0].im = 0.0;
    if n.is_multiple_of(2) {
        spectrum[n / 2].im = 0.0;
    }
    let mut out = plan.make_output_vec();
    plan.process(&mut spectrum, &mut out).expect("buffers of the plan's lengths");
    let scale = 1.0 / n as f64;
    out.iter_mut().for_each(|v| *v *= scale);
    out
}

/// The one-sided Fourier amplitude spectrum of `x` sampled every `dt`,
/// zero-padded to `n_fft` samples (at least `x.len()`).
///
/// Returns `(frequencies, amplitudes)`, `n_fft / 2 + 1` values each, from 0 Hz
/// to the Nyquist frequency `1 / (2 dt)`. The amplitude is `|X(f)| dt`, the
/// modulus of the continuous Fourier transform `int x(t) exp(-2 pi i f t) dt`
/// (units of x times seconds), so it does not depend on the padding.
pub fn amplitude_spectrum(x: &[f64], dt: f64, n_fft: usize) -> (Vec<f64>, Vec<f64>) {
    assert!(n_fft >= x.len(), "amplitude_spectrum: n_fft {n_fft} is shorter than the record ({})", x.len());
    assert!(dt > 0.0, "amplitude_spectrum: dt must be positive");
    let mut padded = vec![0.0; n_fft];
    padded[..x.len()].copy_from_slice(x);
    let spectrum = real_forward(&padded);
    let df = 1.0 / (n_fft as f64 * dt);
    let frequencies = (0..spectrum.len()).map(|k| k as f64 * df).collect();
    let amplitudes = spectrum.iter().map(|c| c.re.hypot(c.im) * dt).collect();
    (frequencies, amplitudes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn noise(n: usize, seed: u64) -> Vec<f64> {
        super::super::test_noise::uniform(n, seed)
    }

    #[test]
    fn next_pow2_rounds_up() {
        let cases = [(0, 1), (1, 1), (2, 2), (3, 4), (1000, 1024), (1024, 1024), (1025, 2048)];
        for (n, expected) in cases {
            assert_eq!(next_pow2(n), expected, "next_pow2({n})");
        }
    }

    #[test]
    fn round_trip_restores_the_input() {
        for n in [4096, 1000, 999] {
            let original = noise(n, 1);
            let back = real_inverse(real_forward(&original), n);
            let err = back.iter().zip(&original).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            eprintln!("fft round trip (n = {n}): max abs err {err:.2e} (tol 1e-12)");
            assert!(err < 1e-12);
        }
    }

    #[test]
    fn matches_a_direct_dft() {
        for n in [64, 63] {
            let x = noise(n, 3);
            let spectrum = real_forward(&x);
            let mut err = 0.0f64;
            for (k, c) in spectrum.iter().enumerate() {
                let (mut dr, mut di) = (0.0, 0.0);
                for (j, xj) in x.iter().enumerate() {
                    let phase = -2.0 * PI * (j * k) as f64 / n as f64;
                    dr += xj * phase.cos();
                    di += xj * phase.sin();
                }
                err = err.max((c.re - dr).abs()).max((c.im - di).abs());
            }
            eprintln!("fft vs direct DFT (n = {n}): max abs err {err:.2e} (tol 1e-12)");
            assert!(err < 1e-12);
        }
    }

    #[test]
    fn sinusoid_peaks_at_its_bin() {
        let (n, dt, bin, amplitude) = (1024, 0.01, 37, 2.5);
        let frequency = bin as f64 / (n as f64 * dt);
        let x: Vec<f64> = (0..n).map(|j| amplitude * (2.0 * PI * frequency * j as f64 * dt).sin()).collect();
        let (freqs, amps) = amplitude_spectrum(&x, dt, n);
        assert_eq!(freqs.len(), n / 2 + 1);
        assert!((freqs[n / 2] - 0.5 / dt).abs() < 1e-9, "last frequency is Nyquist");
        let peak = amps.iter().enumerate().fold((0, 0.0), |best, (k, &a)| if a > best.1 { (k, a) } else { best });
        // A whole number of cycles: all energy in one bin, |X| dt = A n dt / 2.
        let expected = amplitude * n as f64 * dt / 2.0;
        let rel = (peak.1 - expected).abs() / expected;
        eprintln!("fft sinusoid: peak bin {} (expected {bin}), amplitude rel err {rel:.2e} (tol 1e-9)", peak.0);
        assert_eq!(peak.0, bin);
        assert!((freqs[peak.0] - frequency).abs() < 1e-12);
        assert!(rel < 1e-9);
    }

    #[test]
    fn parseval_holds_for_the_amplitude_spectrum() {
        let (dt, n_fft) = (0.005, 2048);
        let x = noise(1500, 4);
        let (freqs, amps) = amplitude_spectrum(&x, dt, n_fft);
        let df = freqs[1] - freqs[0];
        let energy_time: f64 = x.iter().map(|v| v * v).sum::<f64>() * dt;
        // One-sided: every bin except 0 Hz and Nyquist stands for two.
        let last = amps.len() - 1;
        let energy_freq: f64 =
            amps.iter().enumerate().map(|(k, a)| if k == 0 || k == last { a * a } else { 2.0 * a * a }).sum::<f64>() * df;
        let rel = (energy_freq - energy_time).abs() / energy_time;
        eprintln!("fft Parseval: rel err {rel:.2e} (tol 1e-12)");
        assert!(rel < 1e-12);
    }
}
