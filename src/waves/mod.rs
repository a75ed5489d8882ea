//! Input waveforms: the paper's raised-cosine pulse (eq. 12), the Lamb pulse
//! (eq. 19), the Ricker wavelet, tables, and ground motions given as data
//! (`record`: read, converted, filtered, integrated and baseline-corrected).

pub mod record;

use crate::scene::{Wave, WaveShape};

/// Eq. 12: one cycle of `0.5 M (1 - cos(2 pi t / T))`, zero after `T`.
pub fn raised_cosine(t: f64, peak: f64, period: f64) -> f64 {
    if t < 0.0 || t > period {
        0.0
    } else {
        0.5 * peak * (1.0 - (2.0 * std::f64::consts::PI * t / period).cos())
    }
}

/// Eq. 19: `16 [G(x) - 4G(x-1/4) + 6G(x-1/2) - 4G(x-3/4) + G(x-1)]`,
/// `G(x) = x^3 H(x)`, `x = t/T`; peak 1 at `t = T/2`, zero after `T`.
pub fn lamb_pulse(t: f64, period: f64) -> f64 {
    let x = t / period;
    if !(0.0..=1.0).contains(&x) {
        return 0.0;
    }
    let g = |u: f64| if u > 0.0 { u * u * u } else { 0.0 };
    16.0 * (g(x) - 4.0 * g(x - 0.25) + 6.0 * g(x - 0.5) - 4.0 * g(x - 0.75) + g(x - 1.0))
}

/// Its time integral, for the displacement that goes with a velocity input.
pub fn raised_cosine_integral(t: f64, peak: f64, period: f64) -> f64 {
    let t = t.clamp(0.0, period);
    let w = 2.0 * std::f64::consts::PI / period;
    0.5 * peak * (t - (w * t).sin() / w)
}

/// Ricker wavelet `A (1 - 2 a) exp(-a)`, `a = (pi f0 (t - 1.2/f0))^2`.
pub fn ricker(t: f64, peak: f64, f0: f64) -> f64 {
    let a = (std::f64::consts::PI * f0 * (t - 1.2 / f0)).powi(2);
    peak * (1.0 - 2.0 * a) * (-a).exp()
}

fn table(t: f64, ts: &[f64], vs: &[f64]) -> f64 {
    if t < ts[0] || t > ts[ts.len() - 1] {
        return 0.0;
    }
    let k = ts.partition_point(|&x| x <= t).clamp(1, ts.len() - 1);
    let (t0, t1) = (ts[k - 1], ts[k]);
    let a = (t - t0) / (t1 - t0);
    vs[k - 1] * (1.0 - a) + vs[k] * a
}

impl WaveShape {
    /// The shape times `k` (a wave block's `scale`, an outcrop's half);
    /// unchanged, to the bit, for `k = 1`.
    pub fn scaled(mut self, k: f64) -> WaveShape {
        if k == 1.0 {
            return self;
        }
        match &mut self {
            WaveShape::RaisedCosine { peak, .. } | WaveShape::Ricker { peak, .. } => *peak *= k,
            WaveShape::Lamb { amplitude, .. } => *amplitude *= k,
            WaveShape::Constant(c) => *c *= k,
            WaveShape::Table { v, .. } => v.iter_mut().for_each(|x| *x *= k),
            WaveShape::Motion(m) => {
                for x in m.acc.iter_mut().chain(m.vel.iter_mut()).chain(m.disp.iter_mut()) {
                    *x *= k;
                }
            }
        }
        self
    }
}

impl Wave {
    pub fn value(&self, t: f64) -> f64 {
        let t = t - self.delay;
        match &self.shape {
            WaveShape::RaisedCosine { peak, period } => raised_cosine(t, *peak, *period),
            WaveShape::Lamb { amplitude, period } => amplitude * lamb_pulse(t, *period),
            WaveShape::Table { t: ts, v } => table(t, ts, v),
            WaveShape::Constant(c) => *c,
            WaveShape::Ricker { peak, frequency } => ricker(t, *peak, *frequency),
            WaveShape::Motion(m) => m.velocity(t),
        }
    }

    /// The largest |value| the wave takes (a velocity wave's peak speed):
    /// exact for the pulses, the tables and ground motions (their samples),
    /// sampled for Lamb's pulse (its shape's maximum, at 1e-4 of a period).
    pub fn peak_abs(&self) -> f64 {
        match &self.shape {
            WaveShape::RaisedCosine { peak, .. } | WaveShape::Ricker { peak, .. } => peak.abs(),
            WaveShape::Constant(c) => c.abs(),
            WaveShape::Table { v, .. } => record::peak_abs(v),
            WaveShape::Motion(m) => record::peak_abs(&m.vel),
            WaveShape::Lamb { amplitude, period } => {
                amplitude.abs() * (0..=20_000).map(|k| lamb_pulse(k as f64 * 1e-4 * period, *period).abs()).fold(0.0, f64::max)
            }
        }
    }

    /// The wave times `k` (an outcrop motion's incident half).
    pub fn scaled(&self, k: f64) -> Wave {
        Wave { shape: self.shape.clone().scaled(k), ..self.clone() }
    }

    /// Time derivative at `t` (the acceleration of a velocity wave): exact
    /// for a ground motion, a central difference otherwise.
    pub fn derivative(&self, t: f64) -> f64 {
        match &self.shape {
            WaveShape::Motion(m) => m.acceleration(t - self.delay),
            WaveShape::Constant(_) => 0.0,
            _ => {
                let h = 1e-6 * self.time_scale();
                (self.value(t + h) - self.value(t - h)) / (2.0 * h)
            }
        }
    }

    /// A time over which the wave changes (for difference steps).
    fn time_scale(&self) -> f64 {
        match &self.shape {
            WaveShape::RaisedCosine { period, .. } | WaveShape::Lamb { period, .. } => *period,
            WaveShape::Ricker { frequency, .. } => 1.0 / frequency,
            WaveShape::Table { t, .. } => t.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min),
            WaveShape::Motion(m) => m.h,
            WaveShape::Constant(_) => 1.0,
        }
    }

    /// Time integral from 0 to `t` (the incident displacement of a velocity wave).
    pub fn integral(&self, t: f64) -> f64 {
        match &self.shape {
            WaveShape::RaisedCosine { peak, period } => raised_cosine_integral(t - self.delay, *peak, *period),
            WaveShape::Motion(m) => m.displacement(t - self.delay),
            _ => {
                // Trapezoid on a fine grid: used only where an exact form is missing.
                let n = 2000;
                let h = t / n as f64;
                (0..n).map(|i| 0.5 * h * (self.value(i as f64 * h) + self.value((i + 1) as f64 * h))).sum()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn pulse_shapes_match_the_paper() {
        assert!((raised_cosine(0.25, 0.5, 0.5) - 0.5).abs() < 1e-15);
        assert_eq!(raised_cosine(0.6, 0.5, 0.5), 0.0);
        assert!((lamb_pulse(0.25, 0.5) - 1.0).abs() < 1e-12);
        assert!(lamb_pulse(0.5, 0.5).abs() < 1e-12);
        // Displacement after the pulse: 0.5 M T (docs/method.md 6).
        assert!((raised_cosine_integral(1.0, 0.5, 0.5) - 0.125).abs() < 1e-15);
        let w = Wave {
            name: "t".into(),
            shape: WaveShape::Table { t: vec![0.0, 1.0], v: vec![0.0, 2.0] },
            delay: 0.0,
            span: Default::default(),
        };
        assert!((w.value(0.25) - 0.5).abs() < 1e-15);
    }
}
