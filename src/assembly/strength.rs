//! Each bond's strengths where a material's scatter (`(mean, sd)`): drawn
//! from the bond's own generator, seeded by its pack's seed and its two
//! disks, so a seed breaks the same bonds whatever builds the model and in
//! whatever order.

use crate::rng::SplitMix64;
use crate::scene::BondSpec;

/// Redraws of a deviate that came out negative before it is taken as
/// zero (a normal of sd beyond its mean has negative draws; a strength is
/// not negative).
const REDRAWS: usize = 16;

/// The tensile and shear strength (or cohesion) of the bond between disks
/// `i` and `j` (`i < j` or not: the pair is ordered first).
pub fn drawn(spec: &BondSpec, seed: u64, i: u32, j: u32) -> [f64; 2] {
    if spec.tensile_sd == 0.0 && spec.shear_sd == 0.0 {
        return [spec.tensile_strength, spec.shear_strength];
    }
    let (a, b) = (i.min(j) as u64, i.max(j) as u64);
    let mut rng = SplitMix64::new(seed ^ (a << 32 | b).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let tensile = normal_at_least_zero(&mut rng, spec.tensile_strength, spec.tensile_sd);
    let shear = normal_at_least_zero(&mut rng, spec.shear_strength, spec.shear_sd);
    [tensile, shear]
}

/// A normal deviate of `mean` and `sd`, redrawn while negative (an
/// infinite mean, or a zero sd, is the mean). Two uniforms are taken per
/// draw either way, so one strength's scatter does not shift the other's.
fn normal_at_least_zero(rng: &mut SplitMix64, mean: f64, sd: f64) -> f64 {
    for _ in 0..REDRAWS {
        // Box-Muller: 1 - u is in (0, 1], so its logarithm is finite.
        let (u, v) = (rng.uniform(), rng.uniform());
        let z = (-2.0 * (1.0 - u).ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos();
        if sd == 0.0 || !mean.is_finite() {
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

    fn spec(tensile: (f64, f64), shear: (f64, f64)) -> BondSpec {
        BondSpec {
            e_b: 1.0,
            kappa: 1.0,
            radius_mult: 1.0,
            tensile_strength: tensile.0,
            tensile_sd: tensile.1,
            shear_strength: shear.0,
            shear_sd: shear.1,
            tan_phi: 0.0,
        }
    }

    #[test]
    fn drawn_strengths_have_the_declared_mean_and_scatter_and_depend_on_the_pair_only() {
        let s = spec((2e6, 0.4e6), (f64::INFINITY, 0.0));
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
        let wide = spec((1e6, 3e6), (1e6, 0.0));
        assert!((0..2000).all(|k| drawn(&wide, 1, k, k + 7)[0] >= 0.0));
        assert!((0..2000).all(|k| drawn(&wide, 1, k, k + 7)[1] == 1e6));
    }
}
