//! Spectral ratios: the amplification from one record to another, e.g. from
//! the bedrock input to the free surface.

use super::fft::{amplitude_spectrum, next_pow2};
use super::smoothing::konno_ohmachi_at;

/// Below this fraction of its peak the denominator spectrum is treated as
/// empty: the ratio there would be round-off over round-off.
const EMPTY_FRACTION: f64 = 1e-12;

/// An amplification function: `amplification[i]` at `frequency[i]` (Hz).
#[derive(Clone, Debug)]
pub struct Transfer {
    /// Frequencies (Hz), increasing, without the 0 Hz bin.
    pub frequency: Vec<f64>,
    /// `|To(f)| / |From(f)|`, NaN where `From` holds no energy.
    pub amplification: Vec<f64>,
}

/// The ratio of the Fourier amplitude of `to` to that of `from`, both sampled
/// every `dt` (s).
///
/// Both records are zero-padded to the same power of two, at least twice the
/// longer one, so a delay between them cannot wrap around. With
/// `smoothing_b = Some(b)` each amplitude spectrum is Konno-Ohmachi smoothed
/// (b = 40 is the usual) before the division. The 0 Hz bin is dropped; where
/// `|From|` is below 1e-12 of its maximum the ratio is NaN.
pub fn amplification(from: &[f64], to: &[f64], dt: f64, smoothing_b: Option<f64>) -> Transfer {
    amplification_above(from, to, dt, smoothing_b, EMPTY_FRACTION)
}

/// [`amplification`], NaN wherever `|From|` is below `floor` times its
/// maximum (a band where the input carries too little to divide by: a
/// record's content above its filter, the model's noise).
pub fn amplification_above(from: &[f64], to: &[f64], dt: f64, smoothing_b: Option<f64>, floor: f64) -> Transfer {
    let n_fft = next_pow2(2 * from.len().max(to.len()));
    let (frequency, mut from_amps) = amplitude_spectrum(from, dt, n_fft);
    let (_, mut to_amps) = amplitude_spectrum(to, dt, n_fft);
    // Smoothed, the curve is given at CENTRES_PER_DECADE log-spaced
    // frequencies from the first bin to the Nyquist frequency (the bins
    // themselves would be as many as the samples, each window spanning
    // thousands of them at the top: minutes for a long history).
    let mut frequency = frequency;
    if let Some(b) = smoothing_b {
        let centres = log_centres(frequency[1], frequency[frequency.len() - 1]);
        from_amps = konno_ohmachi_at(&frequency, &from_amps, b, &centres);
        to_amps = konno_ohmachi_at(&frequency, &to_amps, b, &centres);
        frequency = std::iter::once(0.0).chain(centres).collect();
        from_amps.insert(0, 0.0);
        to_amps.insert(0, 0.0);
    }
    let floor = floor.max(EMPTY_FRACTION) * from_amps.iter().fold(0.0f64, |m, &a| m.max(a));
    let amplification = from_amps.iter().zip(&to_amps).skip(1).map(|(&f, &t)| if f > floor { t / f } else { f64::NAN }).collect();
    Transfer { frequency: frequency[1..].to_vec(), amplification }
}

/// Centres of a smoothed curve per decade of frequency.
pub const CENTRES_PER_DECADE: usize = 200;

/// Log-spaced frequencies from `first` to `last` inclusive.
fn log_centres(first: f64, last: f64) -> Vec<f64> {
    let decades = (last / first).log10();
    let n = ((decades * CENTRES_PER_DECADE as f64).ceil() as usize).max(1);
    (0..=n).map(|k| first * 10f64.powf(decades * k as f64 / n as f64)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Noise whose spectrum is broad and without deep notches.
    fn broadband_record(n: usize) -> Vec<f64> {
        super::super::test_noise::uniform(n, 77)
    }

    #[test]
    fn doubled_record_has_amplification_two() {
        let dt = 0.01;
        let from = broadband_record(700);
        let to: Vec<f64> = from.iter().map(|x| 2.0 * x).collect();
        for b in [None, Some(40.0)] {
            let transfer = amplification(&from, &to, dt, b);
            assert_eq!(transfer.frequency.len(), transfer.amplification.len());
            // Unsmoothed: the bins; smoothed: 200 centres a decade from the first bin to 50 Hz.
            let expected = if b.is_none() { 1024 } else { (1024f64.log10() * CENTRES_PER_DECADE as f64).ceil() as usize + 1 };
            assert_eq!(transfer.frequency.len(), expected, "n_fft 2048 gives 1024 bins above 0 Hz");
            assert!(transfer.frequency[0] > 0.0);
            let finite: Vec<f64> = transfer.amplification.iter().copied().filter(|a| a.is_finite()).collect();
            let err = finite.iter().map(|a| (a - 2.0).abs() / 2.0).fold(0.0, f64::max);
            eprintln!(
                "transfer doubled (smoothing {b:?}): {} of {} bins finite, max rel err {err:.2e} (tol 1e-12)",
                finite.len(),
                transfer.amplification.len()
            );
            assert_eq!(finite.len(), transfer.amplification.len(), "noise has energy in every bin");
            assert!(err < 1e-12);
        }
    }

    #[test]
    fn delayed_record_has_amplification_one() {
        let (dt, delay) = (0.005, 137);
        let from = broadband_record(1000);
        let to: Vec<f64> = std::iter::repeat_n(0.0, delay).chain(from.iter().copied()).collect();
        let transfer = amplification(&from, &to, dt, None);
        // Round-off in |From| is about 1e-16 of its peak, so a 1e-9 ratio
        // needs bins holding at least 1e-6 of the peak.
        let (_, from_amps) = amplitude_spectrum(&from, dt, next_pow2(2 * to.len()));
        let peak = from_amps.iter().fold(0.0f64, |m, &a| m.max(a));
        let checked: Vec<f64> =
            transfer.amplification.iter().zip(&from_amps[1..]).filter(|(_, &f)| f > 1e-6 * peak).map(|(&a, _)| a).collect();
        let err = checked.iter().map(|a| (a - 1.0).abs()).fold(0.0, f64::max);
        eprintln!(
            "transfer delayed by {delay} samples: {} of {} bins checked, max abs err {err:.2e} (tol 1e-9)",
            checked.len(),
            transfer.amplification.len()
        );
        assert!(checked.len() * 10 > transfer.amplification.len() * 9);
        assert!(err < 1e-9);
    }

    #[test]
    fn silent_denominator_gives_nan() {
        // An all-zero denominator has no energy anywhere.
        let from = vec![0.0; 256];
        let transfer = amplification(&from, &from, 0.01, None);
        assert!(transfer.amplification.iter().all(|a| a.is_nan()));
    }
}
