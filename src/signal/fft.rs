//! Iterative radix-2 FFT and the continuous Fourier amplitude spectrum of a
//! sampled record.

use std::f64::consts::PI;

/// The smallest power of two that is at least `n` (1 for `n = 0`).
pub fn next_pow2(n: usize) -> usize {
    n.max(1).next_power_of_two()
}

/// In-place discrete Fourier transform of the complex sequence `re + i im`.
///
/// Forward: `X_k = sum_j x_j exp(-2 pi i j k / n)`; inverse: the `+` sign and
/// the `1/n` scaling, so a forward then inverse transform returns the input.
/// Panics unless both slices have the same power-of-two length.
pub fn fft(re: &mut [f64], im: &mut [f64], inverse: bool) {
    let n = re.len();
    assert_eq!(im.len(), n, "fft: real and imaginary parts differ in length");
    assert!(n.is_power_of_two(), "fft: length {n} is not a power of two");
    if n == 1 {
        return;
    }
    let shift = usize::BITS - n.trailing_zeros();
    for i in 0..n {
        let j = i.reverse_bits() >> shift;
        if j > i {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let sign = if inverse { 1.0 } else { -1.0 };
    // Each twiddle is evaluated directly rather than by a rotation recurrence,
    // whose round-off grows with n and would spoil the 1e-12 round trip.
    let twiddles: Vec<(f64, f64)> = (0..n / 2)
        .map(|k| {
            let phase = sign * 2.0 * PI * k as f64 / n as f64;
            (phase.cos(), phase.sin())
        })
        .collect();
    let mut half = 1;
    while half < n {
        let stride = n / (2 * half);
        for (re_block, im_block) in re.chunks_exact_mut(2 * half).zip(im.chunks_exact_mut(2 * half)) {
            let (re_lo, re_hi) = re_block.split_at_mut(half);
            let (im_lo, im_hi) = im_block.split_at_mut(half);
            let butterflies = re_lo.iter_mut().zip(im_lo.iter_mut()).zip(re_hi.iter_mut().zip(im_hi.iter_mut()));
            for (k, ((a_re, a_im), (b_re, b_im))) in butterflies.enumerate() {
                let (w_re, w_im) = twiddles[k * stride];
                let t_re = *b_re * w_re - *b_im * w_im;
                let t_im = *b_re * w_im + *b_im * w_re;
                *b_re = *a_re - t_re;
                *b_im = *a_im - t_im;
                *a_re += t_re;
                *a_im += t_im;
            }
        }
        half *= 2;
    }
    if inverse {
        let scale = 1.0 / n as f64;
        re.iter_mut().chain(im.iter_mut()).for_each(|v| *v *= scale);
    }
}

/// The one-sided Fourier amplitude spectrum of `x` sampled every `dt`,
/// zero-padded to `n_fft` samples (a power of two, at least `x.len()`).
///
/// Returns `(frequencies, amplitudes)`, `n_fft / 2 + 1` values each, from 0 Hz
/// to the Nyquist frequency `1 / (2 dt)`. The amplitude is `|X(f)| dt`, the
/// modulus of the continuous Fourier transform `int x(t) exp(-2 pi i f t) dt`
/// (units of x times seconds), so it does not depend on the padding.
pub fn amplitude_spectrum(x: &[f64], dt: f64, n_fft: usize) -> (Vec<f64>, Vec<f64>) {
    assert!(n_fft >= x.len(), "amplitude_spectrum: n_fft {n_fft} is shorter than the record ({})", x.len());
    assert!(n_fft.is_power_of_two(), "amplitude_spectrum: n_fft {n_fft} is not a power of two");
    assert!(dt > 0.0, "amplitude_spectrum: dt must be positive");
    let mut re = vec![0.0; n_fft];
    re[..x.len()].copy_from_slice(x);
    let mut im = vec![0.0; n_fft];
    fft(&mut re, &mut im, false);
    let bins = n_fft / 2 + 1;
    let df = 1.0 / (n_fft as f64 * dt);
    let frequencies = (0..bins).map(|k| k as f64 * df).collect();
    let amplitudes = re.iter().zip(&im).take(bins).map(|(r, i)| r.hypot(*i) * dt).collect();
    (frequencies, amplitudes)
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let n = 4096;
        let original_re = noise(n, 1);
        let original_im = noise(n, 2);
        let (mut re, mut im) = (original_re.clone(), original_im.clone());
        fft(&mut re, &mut im, false);
        fft(&mut re, &mut im, true);
        let err = re.iter().zip(&original_re).chain(im.iter().zip(&original_im)).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        eprintln!("fft round trip (n = {n}): max abs err {err:.2e} (tol 1e-12)");
        assert!(err < 1e-12);
    }

    #[test]
    fn matches_a_direct_dft() {
        let n = 64;
        let x = noise(n, 3);
        let (mut re, mut im) = (x.clone(), vec![0.0; n]);
        fft(&mut re, &mut im, false);
        let mut err = 0.0f64;
        for (k, (r, i)) in re.iter().zip(&im).enumerate() {
            let (mut dr, mut di) = (0.0, 0.0);
            for (j, xj) in x.iter().enumerate() {
                let phase = -2.0 * PI * (j * k) as f64 / n as f64;
                dr += xj * phase.cos();
                di += xj * phase.sin();
            }
            err = err.max((r - dr).abs()).max((i - di).abs());
        }
        eprintln!("fft vs direct DFT (n = {n}): max abs err {err:.2e} (tol 1e-12)");
        assert!(err < 1e-12);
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
