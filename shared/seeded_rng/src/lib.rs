//! splitmix64 (Steele, Lea, Flood 2014) with uniform and Gaussian draws: seeded,
//! allocation-free and dependency-free, for the simulated arm's sensor noise and for
//! tests that sweep random configurations reproducibly.

pub struct SplitMix64 {
    state: u64,
    spare_gaussian: Option<f64>,
}

impl SplitMix64 {
    pub const fn new(seed: u64) -> Self {
        Self { state: seed, spare_gaussian: None }
    }

    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1), 53 random bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in [-1, 1).
    pub fn signed(&mut self) -> f64 {
        2.0 * self.unit() - 1.0
    }

    /// One value per joint, each uniform in [lo[j], hi[j]).
    pub fn joints<const N: usize>(&mut self, lo: &[f64; N], hi: &[f64; N]) -> [f64; N] {
        core::array::from_fn(|j| self.uniform(lo[j], hi[j]))
    }

    /// Normal with mean 0 and standard deviation `std` (Box–Muller, both values used).
    pub fn gaussian(&mut self, std: f64) -> f64 {
        if let Some(s) = self.spare_gaussian.take() {
            return s * std;
        }
        let u1 = 1.0 - self.unit(); // (0, 1]: ln stays finite
        let u2 = self.unit();
        let r = (-2.0 * u1.ln()).sqrt();
        let theta = std::f64::consts::TAU * u2;
        self.spare_gaussian = Some(r * theta.sin());
        r * theta.cos() * std
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_sequence_of_splitmix64() {
        // First outputs for seed 0 from the reference implementation (Vigna).
        let mut r = SplitMix64::new(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn uniform_stays_in_range_and_gaussian_has_the_requested_moments() {
        let mut r = SplitMix64::new(7);
        assert!((0..10_000).map(|_| r.uniform(-2.0, 3.0)).all(|v| (-2.0..3.0).contains(&v)));
        let samples: Vec<f64> = (0..200_000).map(|_| r.gaussian(0.5)).collect();
        let mean = samples.iter().sum::<f64>() / samples.len() as f64;
        let std = (samples.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / samples.len() as f64).sqrt();
        assert!(mean.abs() < 0.01 && (std - 0.5).abs() < 0.01, "mean {mean}, std {std}");
    }
}
