//! A small, version-stable random generator (SplitMix64) so that a seed
//! gives the same pack on every machine and every release.

pub struct SplitMix64(u64);

/// What `new` mixes into a seed (so that seed 0 is no special state).
pub const SEED_MIX: u64 = 0x5DEE_CE66_D1CE_4E5B;

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed ^ SEED_MIX)
    }
    /// The generator whose state is `state` as it is (no mixing).
    pub fn from_state(state: u64) -> Self {
        SplitMix64(state)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}
