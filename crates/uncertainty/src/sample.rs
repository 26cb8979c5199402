//! Where the samples come from: Owen-scrambled Sobol points (Burley,
//! "Practical Hash-based Owen Scrambling", JCGT 9(4), 2020, through the
//! `sobol_burley` crate), each addressable by its index, dimension and
//! seed.
//!
//! Each parameter's dimension is the first dimension of its own,
//! independently seeded sequence (Burley's "padding", Section 4 of the
//! paper): every parameter alone is stratified (each 1/2^m of its
//! probability holds one of the first 2^m points), and the parameters are
//! only randomly associated with one another. One multi-dimensional Sobol
//! sequence would also stratify their joint projections, but at 64 points
//! its first bits repeat across dimensions: two binary readings drawn from
//! the top bit came out identical in every sample, so their effects could
//! not be told apart (measured on data/uncertainty.toml, 2026-12-15).
//!
//! Why Sobol rather than a Latin hypercube: any prefix of 2^m points is
//! itself stratified, so the convergence of the bands with the number of
//! samples is read off one run's prefixes, and a sample is computed from
//! its index alone, so shards need no coordination. A Latin hypercube of N
//! points has no stratified prefix, and its points depend on N.

/// Samples per sequence that `sobol_burley` supports.
pub const MAX_SAMPLES: usize = 1 << 16;
/// Dimensions per sequence that `sobol_burley` supports.
pub const MAX_DIMENSIONS: usize = sobol_burley::NUM_DIMENSIONS as usize;

/// The coordinate `dimension` of point `index` of the sequence of `seed`, in
/// the open interval (0, 1): the crate's 24-bit fraction moved to the middle
/// of its cell, so that a normal quantile is always finite.
pub fn point(index: usize, dimension: usize, seed: u32) -> f64 {
    assert!(index < MAX_SAMPLES && dimension < MAX_DIMENSIONS, "checked when the spec is parsed");
    let u = sobol_burley::sample(index as u32, 0, dimension_seed(seed, dimension)) as f64;
    let cells = (1u32 << 24) as f64;
    ((u * cells).floor() + 0.5) / cells
}

/// Coordinate `dimension` of point `index` of one multi-dimensional Sobol
/// sequence (not padded), in (0, 1): for estimators whose accuracy rests on
/// the joint stratification of the dimensions, as the Sobol indices'
/// Saltelli design does.
pub fn joint_point(index: usize, dimension: usize, seed: u32) -> f64 {
    assert!(index < MAX_SAMPLES && dimension < MAX_DIMENSIONS, "checked by the caller");
    let u = sobol_burley::sample(index as u32, dimension as u32, seed) as f64;
    let cells = (1u32 << 24) as f64;
    ((u * cells).floor() + 0.5) / cells
}

/// The seed of dimension `d`'s own sequence: `seed` and `d` mixed by the
/// "lowbias32" integer hash (Wellons, hash-prospector), so that nearby
/// dimensions get unrelated seeds.
fn dimension_seed(seed: u32, d: usize) -> u32 {
    let mut x = seed ^ (d as u32).wrapping_mul(0x9e37_79b9);
    x ^= x >> 16;
    x = x.wrapping_mul(0x21f0_aaad);
    x ^= x >> 15;
    x = x.wrapping_mul(0x735a_2d97);
    x ^= x >> 15;
    x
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
    fn binary_choices_of_different_dimensions_are_not_confounded() {
        // The top bit of 64 points in each of 32 dimensions: no two
        // dimensions may agree (or disagree) in every point, or the effects
        // of two readings drawn from them could not be told apart.
        let bits: Vec<Vec<bool>> = (0..32).map(|d| (0..64).map(|i| point(i, d, 20261215) >= 0.5).collect()).collect();
        for a in 0..bits.len() {
            assert_eq!(bits[a].iter().filter(|b| **b).count(), 32, "dimension {a} is balanced");
            for b in a + 1..bits.len() {
                let agree = bits[a].iter().zip(&bits[b]).filter(|(x, y)| x == y).count();
                assert!((8..=56).contains(&agree), "dimensions {a} and {b} agree in {agree} of 64 points");
            }
        }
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
