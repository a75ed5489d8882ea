//! Zero-phase Butterworth band-pass filtering in the frequency domain.

use super::fft::{next_pow2, real_forward, real_inverse};

/// Beyond this many record lengths of ringing the record cannot resolve the
/// corner frequency anyway, so the padding stops growing.
const MAX_RING_RECORDS: usize = 4;

/// Zero-phase gain of the band-pass at frequency `f` (Hz): the magnitude of
/// an order-`order` Butterworth high-pass at `low`,
/// `(f/fl)^n / sqrt(1 + (f/fl)^(2n))`, times that of a low-pass at `high`,
/// `1 / sqrt(1 + (f/fh)^(2n))`; a `None` corner contributes 1.
pub fn butterworth_gain(f: f64, low: Option<f64>, high: Option<f64>, order: u32) -> f64 {
    let two_n = 2.0 * f64::from(order);
    let f = f.abs();
    // (f/fl)^n / sqrt(1 + (f/fl)^(2n)) rewritten as 1 / sqrt(1 + (fl/f)^(2n)):
    // no overflow far above fl, and exactly 0 at f = 0.
    let high_pass = low.map_or(1.0, |fl| 1.0 / (1.0 + (fl / f).powf(two_n)).sqrt());
    let low_pass = high.map_or(1.0, |fh| 1.0 / (1.0 + (f / fh).powf(two_n)).sqrt());
    high_pass * low_pass
}

/// The FFT length for a record of `len` samples: twice the record plus room
/// for the ring of the lowest corner (about `1.5 order / f` seconds), so the
/// filter's response does not wrap around onto the record.
fn padded_length(len: usize, dt: f64, low: Option<f64>, high: Option<f64>, order: u32) -> usize {
    let lowest_corner = low.or(high);
    let ring = lowest_corner.map_or(0, |f| {
        // `as` saturates, so an absurdly low corner cannot overflow here.
        let samples = (1.5 * f64::from(order) / f / dt).ceil() as usize;
        samples.min(MAX_RING_RECORDS * len)
    });
    next_pow2(2 * len + ring)
}

/// Band-pass filters `x` sampled every `dt` (s) between the corners `low` and
/// `high` (Hz) with Butterworth slopes of order `order`, and returns
/// `x.len()` samples.
///
/// The record is zero-padded to a power of two of at least twice its length
/// plus the filter's ring, and its spectrum multiplied by the real gain
/// [`butterworth_gain`], the magnitude `|H(f)|` of a single order-`n`
/// Butterworth pass, so the filter is acausal with zero phase. This is one
/// pass's magnitude, not the squared magnitude a forward-backward (filtfilt)
/// pass of order n would give: the gain is 1/sqrt(2) at each corner and the
/// roll-off `20 n` (not `40 n`) dB per decade. A `None` corner is not
/// applied; with `low` set the DC is removed.
pub fn bandpass(x: &[f64], dt: f64, low: Option<f64>, high: Option<f64>, order: u32) -> Vec<f64> {
    assert!(dt > 0.0, "bandpass: dt must be positive");
    assert!(order >= 1, "bandpass: order must be at least 1");
    assert!(low.is_none_or(|f| f > 0.0) && high.is_none_or(|f| f > 0.0), "bandpass: corner frequencies must be positive");
    if let (Some(fl), Some(fh)) = (low, high) {
        assert!(fl < fh, "bandpass: low corner {fl} Hz is not below the high corner {fh} Hz");
    }
    if x.is_empty() {
        return Vec::new();
    }
    let n = padded_length(x.len(), dt, low, high, order);
    let mut padded = vec![0.0; n];
    padded[..x.len()].copy_from_slice(x);
    let mut spectrum = real_forward(&padded);
    let df = 1.0 / (n as f64 * dt);
    // The one-sided spectrum of a real record: the gain is even in f, so
    // the negative frequencies take the same and the output stays real.
    for (k, c) in spectrum.iter_mut().enumerate() {
        *c *= butterworth_gain(k as f64 * df, low, high, order);
    }
    let mut out = real_inverse(spectrum, n);
    out.truncate(x.len());
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn sine(frequency: f64, dt: f64, duration: f64) -> Vec<f64> {
        let samples = (duration / dt).round() as usize;
        (0..samples).map(|k| (2.0 * PI * frequency * k as f64 * dt).sin()).collect()
    }

    /// Largest |y| in the middle of the record, `margin` seconds from either end.
    fn middle_peak(y: &[f64], dt: f64, margin: f64) -> f64 {
        let skip = (margin / dt) as usize;
        y[skip..y.len() - skip].iter().fold(0.0f64, |m, v| m.max(v.abs()))
    }

    #[test]
    fn sine_at_the_band_centre_keeps_its_amplitude() {
        let (dt, low, high, order) = (0.005, 0.5f64, 8.0, 4);
        let centre = (low * high).sqrt();
        let x = sine(centre, dt, 20.0);
        let y = bandpass(&x, dt, Some(low), Some(high), order);
        assert_eq!(y.len(), x.len());
        let rel = (middle_peak(&y, dt, 4.0) - 1.0).abs();
        eprintln!("bandpass centre {centre} Hz: amplitude rel err {:.4} % (tol 1 %)", 100.0 * rel);
        assert!(rel < 1e-2);
    }

    #[test]
    fn sine_far_above_the_band_is_attenuated() {
        let (dt, low, high, order) = (0.005, 0.5, 8.0, 4);
        let x = sine(4.0 * high, dt, 20.0);
        let y = bandpass(&x, dt, Some(low), Some(high), order);
        let bound = butterworth_gain(4.0 * high, Some(low), Some(high), order);
        let ratio = middle_peak(&y, dt, 4.0);
        eprintln!("bandpass 4 fh: amplitude ratio {ratio:.4e} vs Butterworth gain {bound:.4e} (tol ratio <= 1.01 gain)");
        assert!(ratio <= 1.01 * bound);
    }

    #[test]
    fn sine_far_below_the_band_is_attenuated() {
        let (dt, low, high, order) = (0.02, 0.5, 8.0, 4);
        // fl / 4 has an 8 s period: a long record keeps its middle clear of
        // the ends' ringing (about 1.5 order / fl = 12 s).
        let x = sine(low / 4.0, dt, 200.0);
        let y = bandpass(&x, dt, Some(low), Some(high), order);
        let bound = butterworth_gain(low / 4.0, Some(low), Some(high), order);
        let ratio = middle_peak(&y, dt, 40.0);
        eprintln!("bandpass fl/4: amplitude ratio {ratio:.4e} vs Butterworth gain {bound:.4e} (tol ratio <= 1.01 gain)");
        assert!(ratio <= 1.01 * bound);
    }

    #[test]
    fn high_pass_removes_the_dc_offset() {
        let (dt, low, order) = (0.005, 0.5, 4);
        let wave = sine(2.0, dt, 30.0);
        let x: Vec<f64> = wave.iter().map(|w| w + 0.7).collect();
        let y = bandpass(&x, dt, Some(low), None, order);
        let gain = butterworth_gain(2.0, Some(low), None, order);
        let skip = (8.0 / dt) as usize;
        let err = y.iter().zip(&wave).skip(skip).take(y.len() - 2 * skip).map(|(y, w)| (y - gain * w).abs()).fold(0.0, f64::max);
        let mean: f64 = y[skip..y.len() - skip].iter().sum::<f64>() / (y.len() - 2 * skip) as f64;
        eprintln!("bandpass DC removal: middle |y - g sin| max {err:.2e} (tol 1e-3), middle mean {mean:.2e} (tol 1e-3)");
        assert!(err < 1e-3 && mean.abs() < 1e-3);
        assert_eq!(butterworth_gain(0.0, Some(low), None, order), 0.0);
    }

    #[test]
    fn open_corners_leave_the_record_alone() {
        let dt = 0.01;
        let x: Vec<f64> = super::super::test_noise::uniform(777, 5).iter().map(|v| v + 0.3).collect();
        let y = bandpass(&x, dt, None, None, 4);
        let all_pass = y.iter().zip(&x).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        // A low-pass only keeps the DC: a constant stays constant in the middle.
        let flat = bandpass(&[1.0; 3000], dt, None, Some(5.0), 4);
        let dc_err = flat[500..2500].iter().map(|v| (v - 1.0).abs()).fold(0.0, f64::max);
        eprintln!("bandpass no corners: max abs change {all_pass:.2e} (tol 1e-12); low-pass DC err {dc_err:.2e} (tol 1e-6)");
        assert!(all_pass < 1e-12 && dc_err < 1e-6);
        assert!(bandpass(&[], dt, Some(1.0), None, 2).is_empty());
    }

    #[test]
    fn gain_is_half_power_at_the_corners() {
        for order in [1, 2, 4, 8] {
            let at_low = butterworth_gain(1.0, Some(1.0), None, order);
            let at_high = butterworth_gain(10.0, None, Some(10.0), order);
            assert!((at_low - 0.5f64.sqrt()).abs() < 1e-15 && (at_high - 0.5f64.sqrt()).abs() < 1e-15);
        }
    }
}
