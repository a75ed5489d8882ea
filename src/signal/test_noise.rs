//! Deterministic pseudo-random test records shared by the module's tests, so
//! results do not depend on a random-number crate or on the run.

use crate::rng::SplitMix64;

/// `n` values uniform in [-1, 1) from a SplitMix64 generator whose state starts at `seed`.
pub fn uniform(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = SplitMix64::from_state(seed);
    (0..n).map(|_| 2.0 * rng.uniform() - 1.0).collect()
}
