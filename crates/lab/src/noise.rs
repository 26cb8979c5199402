//! Seeded noise and ADC quantisation.

use rand_core::{RngCore, SeedableRng};

/// A seeded source of uniform and Gaussian numbers (PCG64).
pub struct Noise(rand_pcg::Pcg64);

impl Noise {
    /// A source seeded with `seed`: the same numbers on every run.
    pub fn new(seed: u64) -> Self {
        Noise(rand_pcg::Pcg64::seed_from_u64(seed))
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal (Box-Muller).
    pub fn gauss(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// A sensor reading: the true value plus Gaussian noise, rounded to the
/// ADC resolution.
pub fn read(true_value: f64, noise_rms: f64, resolution: f64, n: &mut Noise) -> f64 {
    ((true_value + noise_rms * n.gauss()) / resolution).round() * resolution
}
