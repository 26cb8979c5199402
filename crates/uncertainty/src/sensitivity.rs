//! Global sensitivity indices.
//!
//! - [`srrc`]: standardised rank regression coefficients (Saltelli et al.,
//!   *Global Sensitivity Analysis: The Primer*, Wiley 2008, Section 1.2.5):
//!   the output's ranks regressed on the inputs' ranks, all standardised.
//!   They come from the propagation's own samples at no extra cost, and
//!   measure the share of the output's (rank) variance each input explains
//!   when the model is monotone in it; R^2 says how much of it that is.
//! - [`sobol_indices`]: first-order (Saltelli et al. 2010, Comput. Phys.
//!   Commun. 181, Table 2, estimator (b)) and total (Jansen 1999) Sobol
//!   indices from the A, B and A_B^(i) matrices of [`saltelli_points`]:
//!   model-free, but N (k + 2) runs for k inputs.
//!
//! The paper's Table 2 uses the first (see the report for why); the second
//! is checked here on the Ishigami function, whose indices are known.

use nalgebra::{DMatrix, DVector};

/// Average ranks (1-based; ties share the mean of their ranks).
pub fn ranks(x: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let mut r = vec![0.0; x.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && x[order[j + 1]] == x[order[i]] {
            j += 1;
        }
        let mean = (i + j) as f64 / 2.0 + 1.0;
        for k in &order[i..=j] {
            r[*k] = mean;
        }
        i = j + 1;
    }
    r
}

/// Standardised rank regression coefficients of `output` on each column of
/// `inputs` (one vector per input, each as long as `output`), and the R^2
/// of the rank regression. A constant input gets 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Srrc {
    /// One coefficient per input.
    pub coefficients: Vec<f64>,
    /// The standard error of each coefficient, from the residual variance
    /// and (X^T X)^-1 of the standardised ranks (0 for a constant input):
    /// with few samples and many inputs the coefficients carry sampling
    /// noise, and one within two standard errors of 0 is not told apart
    /// from it.
    pub standard_errors: Vec<f64>,
    /// Share of the output's rank variance the regression explains.
    pub r2: f64,
}

impl Srrc {
    /// Whether coefficient `i` is more than two standard errors from 0.
    pub fn significant(&self, i: usize) -> bool {
        self.coefficients[i].abs() > 2.0 * self.standard_errors[i]
    }
}

/// See [`Srrc`].
pub fn srrc(inputs: &[Vec<f64>], output: &[f64]) -> Srrc {
    let n = output.len();
    let standardise = |v: Vec<f64>| -> Option<Vec<f64>> {
        let mean = v.iter().sum::<f64>() / n as f64;
        let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        (sd > 0.0).then(|| v.iter().map(|x| (x - mean) / sd).collect())
    };
    let none = || Srrc { coefficients: vec![0.0; inputs.len()], standard_errors: vec![0.0; inputs.len()], r2: 0.0 };
    let Some(y) = standardise(ranks(output)) else {
        return none();
    };
    let cols: Vec<Option<Vec<f64>>> = inputs.iter().map(|x| standardise(ranks(x))).collect();
    let used: Vec<usize> = (0..cols.len()).filter(|i| cols[*i].is_some()).collect();
    let mut coefficients = vec![0.0; inputs.len()];
    let mut standard_errors = vec![0.0; inputs.len()];
    if used.is_empty() || n <= used.len() + 1 {
        return none();
    }
    let x = DMatrix::from_fn(n, used.len(), |r, c| cols[used[c]].as_ref().expect("used")[r]);
    let yv = DVector::from_vec(y);
    let b = x.clone().svd(true, true).solve(&yv, 1e-12).unwrap_or_else(|_| DVector::zeros(used.len()));
    let fitted = &x * &b;
    let ss_res: f64 = (&yv - &fitted).iter().map(|e| e * e).sum();
    let ss_tot: f64 = yv.iter().map(|e| e * e).sum();
    // Var(b) = s^2 (X^T X)^-1, s^2 = SS_res / (n - p - 1); the
    // pseudo-inverse where inputs are collinear.
    let s2 = ss_res / (n - used.len() - 1) as f64;
    let xtx = x.transpose() * &x;
    let inv = xtx.clone().pseudo_inverse(1e-12).unwrap_or_else(|_| DMatrix::zeros(used.len(), used.len()));
    for (c, i) in used.iter().enumerate() {
        coefficients[*i] = b[c];
        standard_errors[*i] = (s2 * inv[(c, c)]).max(0.0).sqrt();
    }
    Srrc { coefficients, standard_errors, r2: 1.0 - ss_res / ss_tot }
}

/// The points of a Saltelli design for `k` inputs and `n` base samples:
/// A (dimensions 0..k of one Sobol sequence of `seed`, not padded: the
/// estimators' accuracy rests on the joint stratification), B (dimensions
/// k..2k) and, for each input i, A with its column i taken from B. Each
/// point is a vector of k coordinates in (0, 1).
pub struct SaltelliPoints {
    /// Matrix A, n points.
    pub a: Vec<Vec<f64>>,
    /// Matrix B, n points.
    pub b: Vec<Vec<f64>>,
    /// A_B^(i) for each input i, n points each.
    pub ab: Vec<Vec<Vec<f64>>>,
}

/// See [`SaltelliPoints`].
pub fn saltelli_points(n: usize, k: usize, seed: u32) -> SaltelliPoints {
    let a: Vec<Vec<f64>> = (0..n).map(|j| (0..k).map(|d| crate::sample::joint_point(j, d, seed)).collect()).collect();
    let b: Vec<Vec<f64>> =
        (0..n).map(|j| (0..k).map(|d| crate::sample::joint_point(j, k + d, seed)).collect()).collect();
    let ab = (0..k)
        .map(|i| {
            a.iter()
                .zip(&b)
                .map(|(pa, pb)| {
                    let mut p = pa.clone();
                    p[i] = pb[i];
                    p
                })
                .collect()
        })
        .collect();
    SaltelliPoints { a, b, ab }
}

/// First-order and total Sobol index of one input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SobolIndex {
    /// S_i: the share of the variance the input explains alone.
    pub first: f64,
    /// S_Ti: the share it explains with all its interactions.
    pub total: f64,
}

/// Sobol indices from the model's values at the points of
/// [`saltelli_points`]: `f_a`, `f_b` and `f_ab[i]`.
pub fn sobol_indices(f_a: &[f64], f_b: &[f64], f_ab: &[Vec<f64>]) -> Vec<SobolIndex> {
    let n = f_a.len() as f64;
    let all: Vec<f64> = f_a.iter().chain(f_b).copied().collect();
    let mean = all.iter().sum::<f64>() / all.len() as f64;
    let var = all.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / all.len() as f64;
    f_ab.iter()
        .map(|fi| {
            let first = f_b.iter().zip(fi).zip(f_a).map(|((b, ab), a)| b * (ab - a)).sum::<f64>() / n / var;
            let total = f_a.iter().zip(fi).map(|(a, ab)| (a - ab).powi(2)).sum::<f64>() / (2.0 * n) / var;
            SobolIndex { first, total }
        })
        .collect()
}

/// The Ishigami function (Ishigami and Homma 1990), a test problem with
/// known Sobol indices, on x in [-pi, pi]^3.
pub mod ishigami {
    use std::f64::consts::PI;

    /// The usual constants.
    pub const A: f64 = 7.0;
    /// The usual constants.
    pub const B: f64 = 0.1;

    /// f(x) = sin x1 + a sin^2 x2 + b x3^4 sin x1.
    pub fn f(x: &[f64; 3]) -> f64 {
        x[0].sin() + A * x[1].sin().powi(2) + B * x[2].powi(4) * x[0].sin()
    }

    /// The analytical first-order and total indices of x1, x2, x3.
    pub fn indices() -> [(f64, f64); 3] {
        let v1 = 0.5 * (1.0 + B * PI.powi(4) / 5.0).powi(2);
        let v2 = A * A / 8.0;
        let v13 = B * B * PI.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
        let v = v1 + v2 + v13;
        [(v1 / v, (v1 + v13) / v), (v2 / v, v2 / v), (0.0, v13 / v)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn sobol_indices_of_the_ishigami_function() {
        let n = 1 << 14;
        let pts = saltelli_points(n, 3, 11);
        let f =
            |p: &Vec<f64>| ishigami::f(&[PI * (2.0 * p[0] - 1.0), PI * (2.0 * p[1] - 1.0), PI * (2.0 * p[2] - 1.0)]);
        let fa: Vec<f64> = pts.a.iter().map(f).collect();
        let fb: Vec<f64> = pts.b.iter().map(f).collect();
        let fab: Vec<Vec<f64>> = pts.ab.iter().map(|m| m.iter().map(f).collect()).collect();
        let got = sobol_indices(&fa, &fb, &fab);
        // Known: S = (0.314, 0.442, 0), ST = (0.558, 0.442, 0.244). With
        // 2^14 base samples of a scrambled Sobol design the estimators are
        // good to about 0.01 (Saltelli et al. 2010, Fig. 3).
        for (i, (g, (s, st))) in got.iter().zip(ishigami::indices()).enumerate() {
            assert!((g.first - s).abs() < 0.01, "S{} = {} against {s}", i + 1, g.first);
            assert!((g.total - st).abs() < 0.01, "ST{} = {} against {st}", i + 1, g.total);
        }
        assert!((ishigami::indices()[0].0 - 0.3139).abs() < 1e-4);
    }

    #[test]
    fn rank_regression_of_a_monotone_model() {
        // y = 3 x1 + x2 (+ nothing of x3), x uniform: the standardised
        // coefficients of a linear model are b_i sd(x_i) / sd(y), so
        // 3 / sqrt(10) and 1 / sqrt(10) (0.949, 0.316); ranks keep them
        // to about 0.02 at this size.
        let n = 1024;
        let x: Vec<Vec<f64>> = (0..3).map(|d| (0..n).map(|i| crate::sample::point(i, d, 5)).collect()).collect();
        let y: Vec<f64> = (0..n).map(|i| 3.0 * x[0][i] + x[1][i]).collect();
        let s = srrc(&x, &y);
        assert!((s.coefficients[0] - 3.0 / 10f64.sqrt()).abs() < 0.02, "{s:?}");
        assert!((s.coefficients[1] - 1.0 / 10f64.sqrt()).abs() < 0.02, "{s:?}");
        assert!(s.coefficients[2].abs() < 0.02, "{s:?}");
        assert!(s.r2 > 0.98, "{s:?}");
        assert!(s.significant(0) && s.significant(1) && !s.significant(2), "{s:?}");
        // Noise alone: an output unrelated to the inputs gives no
        // coefficient beyond two standard errors, bar the 5 % chance.
        let noise: Vec<f64> = (0..n).map(|i| crate::sample::point(i, 7, 99)).collect();
        let s_noise = srrc(&x, &noise);
        assert!(s_noise.r2 < 0.05, "{s_noise:?}");
        assert!((0..3).filter(|i| s_noise.significant(*i)).count() <= 1, "{s_noise:?}");
        // A constant input gets 0 and does not break the regression.
        let s = srrc(&[x[0].clone(), vec![1.0; n]], &y);
        assert_eq!(s.coefficients[1], 0.0);
    }

    #[test]
    fn ties_share_their_mean_rank() {
        assert_eq!(ranks(&[3.0, 1.0, 3.0, 2.0]), vec![3.5, 1.0, 3.5, 2.0]);
    }
}
