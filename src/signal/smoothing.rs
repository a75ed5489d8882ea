//! Konno-Ohmachi (1998) smoothing of spectra: a window of constant width in
//! log frequency, so it smooths high frequencies over more hertz than low.

use std::f64::consts::PI;

/// Half-width of the window in `b log10(f / fc)`: the weight's first zeros
/// past its main lobe; the side lobes beyond stay below 1e-4 of the centre.
const HALF_WIDTH: f64 = 3.0 * PI;

/// The Konno-Ohmachi weight `[sin(x) / x]^4`, `x = b log10(f / fc)`.
fn weight(x: f64) -> f64 {
    // sin(x) / x = 1 - x^2 / 6 + ..., so below 1e-8 the 1 is exact in f64.
    if x.abs() < 1e-8 {
        1.0
    } else {
        (x.sin() / x).powi(4)
    }
}

/// Konno-Ohmachi smoothing of `amps` given at the increasing frequencies
/// `freqs` (Hz) with bandwidth coefficient `b` (40 is usual; larger is
/// narrower).
///
/// Each output is the weighted mean `sum W a / sum W` with
/// `W(f, fc) = [sin(b log10(f/fc)) / (b log10(f/fc))]^4` (1 at `f = fc`),
/// over the frequencies with `|b log10(f/fc)| <= 3 pi`, found by binary
/// search, so the cost is O(n window). A 0 Hz (or negative) bin is returned
/// unsmoothed and takes no part in its neighbours' means.
pub fn konno_ohmachi(freqs: &[f64], amps: &[f64], b: f64) -> Vec<f64> {
    konno_ohmachi_at(freqs, amps, b, freqs)
}

/// [`konno_ohmachi`] evaluated at the centre frequencies `centres` only
/// (increasing; a centre at 0 Hz or below gets the nearest bin's value):
/// an FFT's bins are many more than a smoothed curve needs, and the
/// window at a high centre spans many of them.
pub fn konno_ohmachi_at(freqs: &[f64], amps: &[f64], b: f64, centres: &[f64]) -> Vec<f64> {
    assert_eq!(freqs.len(), amps.len(), "konno_ohmachi: {} frequencies but {} amplitudes", freqs.len(), amps.len());
    assert!(b > 0.0, "konno_ohmachi: bandwidth coefficient b must be positive");
    debug_assert!(freqs.windows(2).all(|f| f[0] < f[1]), "konno_ohmachi: frequencies must increase");
    // Logarithms once per bin rather than once per weight; -inf keeps the
    // 0 Hz bin sorted first and outside every window.
    let log_freqs: Vec<f64> = freqs.iter().map(|&f| if f > 0.0 { f.log10() } else { f64::NEG_INFINITY }).collect();
    let half_width = HALF_WIDTH / b;
    centres
        .iter()
        .map(|&centre| {
            if centre <= 0.0 {
                let k = freqs.partition_point(|&f| f < centre).min(freqs.len() - 1);
                return amps[k];
            }
            let log_centre = centre.log10();
            let first = log_freqs.partition_point(|&lf| lf < log_centre - half_width);
            let end = log_freqs.partition_point(|&lf| lf <= log_centre + half_width);
            let (weighted, total) = log_freqs[first..end]
                .iter()
                .zip(&amps[first..end])
                .map(|(&lf, &a)| (weight(b * (lf - log_centre)), a))
                .fold((0.0, 0.0), |(weighted, total), (w, a)| (weighted + w * a, total + w));
            weighted / total
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn log_grid(first: f64, last: f64, count: usize) -> Vec<f64> {
        let step = (last / first).log10() / (count - 1) as f64;
        (0..count).map(|i| first * 10f64.powf(step * i as f64)).collect()
    }

    /// Indices whose whole window lies inside the grid.
    fn interior(freqs: &[f64], b: f64) -> std::ops::Range<usize> {
        let factor = 10f64.powf(HALF_WIDTH / b);
        let (low, high) = (freqs[1] * factor, freqs[freqs.len() - 1] / factor);
        freqs.partition_point(|&f| f < low)..freqs.partition_point(|&f| f <= high)
    }

    #[test]
    fn constant_spectrum_stays_constant() {
        let freqs: Vec<f64> = (0..4097).map(|k| k as f64 * 0.0244140625).collect();
        let amps = vec![3.25; freqs.len()];
        let smoothed = konno_ohmachi(&freqs, &amps, 40.0);
        let err = smoothed.iter().map(|s| (s - 3.25).abs() / 3.25).fold(0.0, f64::max);
        eprintln!("konno_ohmachi constant: max rel err {err:.2e} (tol 1e-12)");
        assert!(err < 1e-12);
    }

    #[test]
    fn zero_hz_is_returned_unsmoothed() {
        let freqs = [0.0, 0.5, 1.0, 1.5, 2.0];
        let amps = [100.0, 1.0, 1.0, 1.0, 1.0];
        let smoothed = konno_ohmachi(&freqs, &amps, 40.0);
        assert_eq!(smoothed[0], 100.0);
        assert!(smoothed[1..].iter().all(|s| (s - 1.0).abs() < 1e-12), "the 0 Hz value leaked: {smoothed:?}");
    }

    /// On a log-spaced grid a spike must spread into the weight function
    /// itself, mirrored about the spike in log frequency.
    #[test]
    fn spike_spreads_symmetrically_in_log_frequency() {
        let (b, count) = (40.0, 801);
        let freqs = log_grid(0.1, 100.0, count);
        let mid = count / 2;
        let mut amps = vec![0.0; count];
        amps[mid] = 1.0;
        let smoothed = konno_ohmachi(&freqs, &amps, b);
        let (mut asymmetry, mut shape_err) = (0.0f64, 0.0f64);
        let mut spread = 0;
        for k in 1..mid {
            let (below, above) = (smoothed[mid - k], smoothed[mid + k]);
            asymmetry = asymmetry.max((below - above).abs() / smoothed[mid]);
            let x = b * (freqs[mid + k] / freqs[mid]).log10();
            let expected = if x.abs() <= HALF_WIDTH { smoothed[mid] * weight(x) } else { 0.0 };
            shape_err = shape_err.max((above - expected).abs() / smoothed[mid]);
            if above > 0.0 {
                spread = k;
            }
        }
        let peak_index = smoothed.iter().enumerate().fold(0, |best, (k, &s)| if s > smoothed[best] { k } else { best });
        eprintln!(
            "konno_ohmachi spike: asymmetry {asymmetry:.2e}, shape err {shape_err:.2e} (tol 1e-12), spread +-{spread} bins of {:.4} decades",
            (freqs[1] / freqs[0]).log10()
        );
        assert_eq!(peak_index, mid);
        assert!(asymmetry < 1e-12 && shape_err < 1e-12);
        // The window ends at |b log10(f/fc)| = 3 pi, i.e. 0.2356 decades for b = 40.
        let expected_spread = (HALF_WIDTH / b / (freqs[1] / freqs[0]).log10()).floor() as usize;
        assert!(spread.abs_diff(expected_spread) <= 1, "spread {spread} vs {expected_spread} bins");
    }

    #[test]
    fn linear_in_log_spectrum_stays_close() {
        let (b, shape) = (40.0, |f: f64| 1.0 + 0.5 * f.log10());
        // Log-spaced grid: the symmetric window keeps a linear function exactly.
        let freqs = log_grid(0.1, 100.0, 1201);
        let amps: Vec<f64> = freqs.iter().map(|&f| shape(f)).collect();
        let smoothed = konno_ohmachi(&freqs, &amps, b);
        let log_err = interior(&freqs, b).map(|k| (smoothed[k] - amps[k]).abs() / amps[k].abs()).fold(0.0, f64::max);
        // FFT-style linear grid: the bins' density grows with f, tilting the
        // window's weights upward by f, i.e. by exp(ln(10) x / b) in x.
        let tilted_mean_x = {
            let steps = 20_000;
            let h = 2.0 * HALF_WIDTH / steps as f64;
            let (mut moment, mut mass) = (0.0, 0.0);
            for i in 0..=steps {
                let x = -HALF_WIDTH + i as f64 * h;
                let simpson = if i == 0 || i == steps {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                let w = simpson * weight(x) * (std::f64::consts::LN_10 * x / b).exp();
                moment += w * x;
                mass += w;
            }
            moment / mass
        };
        let predicted_bias = 0.5 * tilted_mean_x / b;
        let freqs: Vec<f64> = (0..8193).map(|k| k as f64 * 0.01).collect();
        let amps: Vec<f64> = freqs.iter().map(|&f| if f > 0.0 { shape(f) } else { 0.0 }).collect();
        let smoothed = konno_ohmachi(&freqs, &amps, b);
        let range = interior(&freqs, b);
        let range = range.start.max(10)..range.end;
        let linear_err = range.clone().map(|k| (smoothed[k] - amps[k]).abs()).fold(0.0, f64::max);
        // From 1 Hz up each window holds over 100 bins, close to the continuum.
        let bias_err = range.filter(|&k| freqs[k] >= 1.0).map(|k| (smoothed[k] - amps[k] - predicted_bias).abs()).fold(0.0, f64::max);
        eprintln!(
            "konno_ohmachi linear-in-log: log grid rel err {log_err:.2e} (tol 1e-12); linear grid 0.1-{:.0} Hz abs err {linear_err:.2e} \
             (amps 0.5-1.9, tol 1e-3), vs predicted bias {predicted_bias:.3e} above 1 Hz {bias_err:.2e} (tol 1e-6)",
            freqs[interior(&freqs, b).end - 1]
        );
        assert!(log_err < 1e-12);
        assert!(linear_err < 1e-3 && bias_err < 1e-6);
    }
}
