//! Where the samples come from: an Owen-scrambled Sobol sequence (Burley,
//! "Practical Hash-based Owen Scrambling", JCGT 9(4), 2020, through the
//! `sobol_burley` crate), each point addressable by its index, dimension and
//! seed.
//!
//! Why Sobol rather than a Latin hypercube: any prefix of 2^m points of a
//! Sobol sequence is itself a balanced design, so the convergence of the
//! bands with the number of samples is read off one run's prefixes, and a
//! sample is computed from its index alone, so shards need no coordination.
//! A Latin hypercube of N points has no balanced prefix, and its points
//! depend on N.

/// Samples per sequence that `sobol_burley` supports.
pub const MAX_SAMPLES: usize = 1 << 16;
/// Dimensions per sequence that `sobol_burley` supports.
pub const MAX_DIMENSIONS: usize = sobol_burley::NUM_DIMENSIONS as usize;

/// The coordinate `dimension` of point `index` of the sequence of `seed`, in
/// the open interval (0, 1): the crate's 24-bit fraction moved to the middle
/// of its cell, so that a normal quantile is always finite.
pub fn point(index: usize, dimension: usize, seed: u32) -> f64 {
    assert!(index < MAX_SAMPLES && dimension < MAX_DIMENSIONS, "checked when the spec is parsed");
    let u = sobol_burley::sample(index as u32, dimension as u32, seed) as f64;
    let cells = (1u32 << 24) as f64;
    ((u * cells).floor() + 0.5) / cells
}

/// The quantile of the standard normal distribution at `u` in (0, 1):
/// sqrt(2) erf^-1(2u - 1).
pub fn standard_normal_quantile(u: f64) -> f64 {
    std::f64::consts::SQRT_2 * puruspe::inverf(2.0 * u - 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_are_inside_the_unit_interval_and_stratified() {
        // Each of the 16 intervals of width 1/16 holds exactly one of the
        // first 16 points in every dimension (the (0, m, s)-net property).
        for dim in 0..8 {
            let mut seen = [0; 16];
            for i in 0..16 {
                let u = point(i, dim, 7);
                assert!(u > 0.0 && u < 1.0);
                seen[(u * 16.0) as usize] += 1;
            }
            assert_eq!(seen, [1; 16], "dimension {dim}");
        }
        assert_ne!(point(3, 0, 7), point(3, 0, 8), "the seed changes the sequence");
        assert_eq!(point(3, 0, 7), point(3, 0, 7), "a point is a function of its address");
    }

    #[test]
    fn the_normal_quantile_has_its_known_values() {
        assert!(standard_normal_quantile(0.5).abs() < 1e-12);
        assert!((standard_normal_quantile(0.975) - 1.959963984540054).abs() < 1e-9);
        assert!((standard_normal_quantile(0.05) + 1.6448536269514722).abs() < 1e-9);
        let smallest = point(0, 0, 0).min((0..1 << 12).map(|i| point(i, 0, 0)).fold(1.0, f64::min));
        assert!(standard_normal_quantile(smallest).is_finite());
    }
}
