//! Percentile bands of sampled outputs.

use serde::{Deserialize, Serialize};

/// The median and the 5-95 % band of a sampled output.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Band {
    /// 5th percentile.
    pub p05: f64,
    /// Median.
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
}

impl Band {
    /// The band of `values` (finite; at least one), percentiles by linear
    /// interpolation between order statistics (Hyndman and Fan's type 7,
    /// the default of NumPy and R).
    pub fn of(values: &[f64]) -> Band {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        Band { p05: quantile_sorted(&v, 0.05), median: quantile_sorted(&v, 0.5), p95: quantile_sorted(&v, 0.95) }
    }

    /// Whether `x` lies in [p05, p95].
    pub fn contains(&self, x: f64) -> bool {
        self.p05 <= x && x <= self.p95
    }

    /// p95 - p05.
    pub fn width(&self) -> f64 {
        self.p95 - self.p05
    }
}

/// The `p`-quantile of sorted values (type 7).
pub fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    if n == 0 {
        return f64::NAN;
    }
    let h = (n - 1) as f64 * p.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_match_numpy() {
        // numpy.percentile(range(1, 11), [5, 50, 95]) = [1.45, 5.5, 9.55]
        let v: Vec<f64> = (1..=10).rev().map(f64::from).collect();
        let b = Band::of(&v);
        assert!(
            (b.p05 - 1.45).abs() < 1e-12 && (b.median - 5.5).abs() < 1e-12 && (b.p95 - 9.55).abs() < 1e-12,
            "{b:?}"
        );
        assert!(b.contains(5.0) && !b.contains(1.0) && !b.contains(9.9));
        assert_eq!(Band::of(&[2.0]).width(), 0.0);
    }
}
