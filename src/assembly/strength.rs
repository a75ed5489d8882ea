//! Each bond's strengths where a material's scatter (`(mean, sd)`,
//! `weibull(scale, m)`): drawn
//! from the bond's own generator, seeded by its pack's seed and its two
//! disks, so a seed breaks the same bonds whatever builds the model and in
//! whatever order.

use crate::rng::SplitMix64;
use crate::scene::{BondSpec, Scatter};

/// Redraws of a deviate that came out negative before it is taken as
/// zero (a normal of sd beyond its mean has negative draws; a strength is
/// not negative).
const REDRAWS: usize = 16;

/// The tensile and shear strength (or cohesion) of the bond between disks
/// `i` and `j` (`i < j` or not: the pair is ordered first).
pub fn drawn(spec: &BondSpec, seed: u64, i: u32, j: u32) -> [f64; 2] {
    if spec.tensile_scatter == Scatter::None && spec.shear_scatter == Scatter::None {
        return [spec.tensile_strength, spec.shear_strength];
    }
    let (a, b) = (i.min(j) as u64, i.max(j) as u64);
    let pair = seed ^ (a << 32 | b).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    // A generator each: one strength's scatter does not shift the other's draws.
    let mut tensile = SplitMix64::new(pair);
    let mut shear = SplitMix64::new(pair ^ 0xA5A5_A5A5_A5A5_A5A5);
    [draw(&mut tensile, spec.tensile_strength, spec.tensile_scatter), draw(&mut shear, spec.shear_strength, spec.shear_scatter)]
}

/// One strength of `value` scattered by `scatter` (an infinite value is
/// the value).
fn draw(rng: &mut SplitMix64, value: f64, scatter: Scatter) -> f64 {
    match scatter {
        Scatter::None => value,
        Scatter::Normal(sd) => normal_at_least_zero(rng, value, sd),
        Scatter::Weibull(m) => {
            // Inverse transform: 1 - u is in (0, 1], its logarithm finite.
            let x = value * (-(1.0 - rng.uniform()).ln()).powf(1.0 / m);
            if value.is_finite() {
                x
            } else {
                value
            }
        }
    }
}

/// A normal deviate of `mean` and `sd`, redrawn while negative.
fn normal_at_least_zero(rng: &mut SplitMix64, mean: f64, sd: f64) -> f64 {
    for _ in 0..REDRAWS {
        // Box-Muller: 1 - u is in (0, 1], so its logarithm is finite.
        let (u, v) = (rng.uniform(), rng.uniform());
        let z = (-2.0 * (1.0 - u).ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos();
        if !mean.is_finite() {
            return mean;
        }
        let x = mean + sd * z;
        if x >= 0.0 {
            return x;
        }
    }
    0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(tensile: (f64, Scatter), shear: (f64, Scatter)) -> BondSpec {
        BondSpec {
            e_b: 1.0,
            kappa: 1.0,
            radius_mult: 1.0,
            tensile_strength: tensile.0,
            tensile_scatter: tensile.1,
            shear_strength: shear.0,
            shear_scatter: shear.1,
            tan_phi: 0.0,
        }
    }

    #[test]
    fn drawn_strengths_have_the_declared_mean_and_scatter_and_depend_on_the_pair_only() {
        let s = spec((2e6, Scatter::Normal(0.4e6)), (f64::INFINITY, Scatter::None));
        let n = 20_000u32;
        let draws: Vec<f64> = (0..n).map(|k| drawn(&s, 7, k, k + 1)[0]).collect();
        let mean = draws.iter().sum::<f64>() / n as f64;
        let sd = (draws.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64).sqrt();
        // Standard errors: 0.4e6 / sqrt(2e4) = 2.8e3 on the mean, 2e3 on the sd.
        assert!((mean - 2e6).abs() < 1.2e4, "mean {mean}");
        assert!((sd - 0.4e6).abs() < 1e4, "sd {sd}");
        assert_eq!(drawn(&s, 7, 5, 9), drawn(&s, 7, 9, 5));
        assert_ne!(drawn(&s, 7, 5, 9), drawn(&s, 8, 5, 9));
        assert!(drawn(&s, 7, 5, 9)[1].is_infinite());
        // A scatter wider than the mean is cut at zero, never below.
        let wide = spec((1e6, Scatter::Normal(3e6)), (1e6, Scatter::None));
        assert!((0..2000).all(|k| drawn(&wide, 1, k, k + 7)[0] >= 0.0));
        assert!((0..2000).all(|k| drawn(&wide, 1, k, k + 7)[1] == 1e6));
    }

    /// Weibull of scale s and modulus m: its median is s (ln 2)^(1/m), and
    /// a share 1 - 1/e of the draws fall below s.
    #[test]
    fn weibull_strengths_have_the_declared_scale_and_modulus() {
        let (scale, m) = (3e6, 6.0);
        let s = spec((scale, Scatter::Weibull(m)), (2e6, Scatter::None));
        let n = 20_000u32;
        let mut draws: Vec<f64> = (0..n).map(|k| drawn(&s, 3, k, k + 2)[0]).collect();
        draws.sort_by(f64::total_cmp);
        let median = draws[n as usize / 2];
        let exact = scale * std::f64::consts::LN_2.powf(1.0 / m);
        // The median's standard error: 1 / (2 f(median) sqrt(n)), f the
        // density (m / s)(x / s)^(m-1) exp(-(x/s)^m) = 1.09e-6 /Pa there: 3.4e3 Pa.
        assert!((median - exact).abs() < 1.5e4, "median {median}, exact {exact}");
        let below = draws.iter().filter(|&&x| x < scale).count() as f64 / n as f64;
        assert!((below - (1.0 - (-1.0f64).exp())).abs() < 0.01, "{below} below the scale");
        assert!(draws.iter().all(|&x| x > 0.0));
        assert!((0..100).all(|k| drawn(&s, 3, k, k + 2)[1] == 2e6));
    }
}
