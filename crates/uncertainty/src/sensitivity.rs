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
//!   indices from the A, B and A_B^(g) points of a [`Saltelli`] design,
//!   for single inputs or groups of them: model-free, but N (g + 2) runs
//!   for g groups, with bootstrap confidence intervals.
//!
//! The paper's Table 2 uses the first (see the report for why); the second
//! is checked here on the Ishigami function, whose indices are known.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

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

/// The Saltelli design of a Sobol analysis (Saltelli et al. 2010): `base`
/// rows, each evaluated at A, at B, and at A_B^(g) (A with group g's
/// columns taken from B) for each group g of parameters: (groups + 2) base
/// evaluations. Evaluation e is block e / base (0: A, 1: B, 2 + g:
/// A_B^(g)) of row e % base, computed from its index alone, so that shards
/// of a Sobol run need no coordination, as those of a bands run.
///
/// The columns are padded ([`crate::sample::point`]): parameter d of A is
/// dimension d, as in the bands' run, and of B dimension k + d, each its own
/// scrambled sequence. Not one joint sequence: its first bits repeat across
/// dimensions (see [`crate::sample`]), which would give a binary reading
/// the same column in A and B and hide its effect.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Saltelli {
    /// Base rows N.
    pub base: usize,
    /// The groups' names.
    pub groups: Vec<String>,
    /// Each parameter's group, an index into `groups`.
    pub group_of: Vec<usize>,
}

impl Saltelli {
    /// The design of `base` rows over `groups` (name, parameter indices;
    /// together every parameter of `parameters` exactly once).
    pub fn new(base: usize, groups: &[(String, Vec<usize>)], parameters: usize) -> Saltelli {
        let mut group_of = vec![0; parameters];
        for (g, (_, members)) in groups.iter().enumerate() {
            for m in members {
                group_of[*m] = g;
            }
        }
        Saltelli { base, groups: groups.iter().map(|(n, _)| n.clone()).collect(), group_of }
    }

    /// Evaluations of the whole design: base (groups + 2).
    pub fn evaluations(&self) -> usize {
        self.base * (self.groups.len() + 2)
    }

    /// The coordinate in (0, 1) of parameter `d` at evaluation `e`.
    pub fn coordinate(&self, e: usize, d: usize, seed: u32) -> f64 {
        let k = self.group_of.len();
        let (block, row) = (e / self.base, e % self.base);
        let from_b = block == 1 || (block >= 2 && self.group_of[d] == block - 2);
        crate::sample::point(row, if from_b { k + d } else { d }, seed)
    }

    /// Each group's indices from an output's `values` at every evaluation
    /// (in evaluation order), with 95 % confidence intervals from
    /// `resamples` bootstrap resamples of the rows (seeded: the same
    /// values give the same intervals).
    pub fn indices(&self, values: &[f64], resamples: usize, seed: u64) -> Vec<SobolIndex> {
        use rand_core::{RngCore, SeedableRng};
        let n = self.base;
        let block = |b: usize| &values[b * n..(b + 1) * n];
        let rows: Vec<usize> = (0..n).collect();
        let estimate = |rows: &[usize]| -> Vec<(f64, f64)> {
            let pick = |b: usize| rows.iter().map(|j| block(b)[*j]).collect::<Vec<f64>>();
            let (fa, fb) = (pick(0), pick(1));
            let fab: Vec<Vec<f64>> = (0..self.groups.len()).map(|g| pick(2 + g)).collect();
            sobol_indices(&fa, &fb, &fab).into_iter().map(|i| (i.first, i.total)).collect()
        };
        let point = estimate(&rows);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let mut draws: Vec<Vec<(f64, f64)>> = vec![Vec::with_capacity(resamples); self.groups.len()];
        for _ in 0..resamples {
            let rows: Vec<usize> = (0..n).map(|_| (rng.next_u64() % n as u64) as usize).collect();
            for (g, e) in estimate(&rows).into_iter().enumerate() {
                draws[g].push(e);
            }
        }
        let interval = |mut v: Vec<f64>| -> (f64, f64) {
            v.sort_by(f64::total_cmp);
            if v.is_empty() {
                return (f64::NAN, f64::NAN);
            }
            (crate::bands::quantile_sorted(&v, 0.025), crate::bands::quantile_sorted(&v, 0.975))
        };
        point
            .into_iter()
            .zip(draws)
            .map(|((first, total), d)| SobolIndex {
                first,
                total,
                first_ci: interval(d.iter().map(|x| x.0).collect()),
                total_ci: interval(d.iter().map(|x| x.1).collect()),
            })
            .collect()
    }
}

/// First-order and total Sobol index of one input (or group), with its
/// confidence intervals when bootstrapped ([`Saltelli::indices`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SobolIndex {
    /// S_i: the share of the variance the input explains alone.
    pub first: f64,
    /// S_Ti: the share it explains with all its interactions.
    pub total: f64,
    /// The 95 % interval of `first` (NaN, NaN when not bootstrapped).
    pub first_ci: (f64, f64),
    /// The 95 % interval of `total`.
    pub total_ci: (f64, f64),
}

/// Sobol indices from the model's values at A (`f_a`), B (`f_b`) and each
/// A_B^(i) (`f_ab[i]`), without intervals. The values are centred on their
/// mean first (Sobol 2001): the estimators' expectations are unchanged and
/// their variance no longer grows with the output's mean. An output whose
/// spread is below 1e-9 of its size (round-off) has indices of 0: no input
/// explains any of it.
pub fn sobol_indices(f_a: &[f64], f_b: &[f64], f_ab: &[Vec<f64>]) -> Vec<SobolIndex> {
    let n = f_a.len() as f64;
    let all: Vec<f64> = f_a.iter().chain(f_b).copied().collect();
    let mean = all.iter().sum::<f64>() / all.len() as f64;
    let var = all.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / all.len() as f64;
    let size = all.iter().fold(0.0f64, |m, y| m.max(y.abs()));
    let none = (f64::NAN, f64::NAN);
    f_ab.iter()
        .map(|fi| {
            if var.is_nan() || var.sqrt() <= 1e-9 * size {
                return SobolIndex { first: 0.0, total: 0.0, first_ci: none, total_ci: none };
            }
            let first = f_b.iter().zip(fi).zip(f_a).map(|((b, ab), a)| (b - mean) * (ab - a)).sum::<f64>() / n / var;
            let total = f_a.iter().zip(fi).map(|(a, ab)| (a - ab).powi(2)).sum::<f64>() / (2.0 * n) / var;
            SobolIndex { first, total, first_ci: none, total_ci: none }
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
        let groups: Vec<(String, Vec<usize>)> = (0..3).map(|i| (format!("x{}", i + 1), vec![i])).collect();
        let design = Saltelli::new(n, &groups, 3);
        let values: Vec<f64> = (0..design.evaluations())
            .map(|e| {
                let x = |d: usize| PI * (2.0 * design.coordinate(e, d, 11) - 1.0);
                ishigami::f(&[x(0), x(1), x(2)])
            })
            .collect();
        let got = design.indices(&values, 200, 3);
        // Known: S = (0.314, 0.442, 0), ST = (0.558, 0.442, 0.244). The
        // columns are padded, so the estimators' error is Monte Carlo's,
        // not a joint Sobol design's (about 0.01 at this size, Saltelli et
        // al. 2010, Fig. 3): what must hold is that each known value lies in
        // its bootstrap interval, and that the interval is narrow (its
        // half-width here is about 0.02).
        let inside = |ci: (f64, f64), v: f64| ci.0 <= v && v <= ci.1;
        for (i, (g, (s, st))) in got.iter().zip(ishigami::indices()).enumerate() {
            assert!(inside(g.first_ci, s), "S{} = {} {:?} against {s}", i + 1, g.first, g.first_ci);
            assert!(inside(g.total_ci, st), "ST{} = {} {:?} against {st}", i + 1, g.total, g.total_ci);
            assert!(g.first_ci.1 - g.first_ci.0 < 0.06 && g.total_ci.1 - g.total_ci.0 < 0.06, "{g:?} is not narrow");
        }
        assert!((ishigami::indices()[0].0 - 0.3139).abs() < 1e-4);
        // x1 and x3 as one group: alone it explains V1 + V13 (= ST1, x2 not
        // interacting), with x2's interactions 1 - S2.
        let grouped = Saltelli::new(n, &[("x1 and x3".into(), vec![0, 2]), ("x2".into(), vec![1])], 3);
        let values: Vec<f64> = (0..grouped.evaluations())
            .map(|e| {
                let x = |d: usize| PI * (2.0 * grouped.coordinate(e, d, 11) - 1.0);
                ishigami::f(&[x(0), x(1), x(2)])
            })
            .collect();
        let got = grouped.indices(&values, 200, 3);
        let [(_, st1), (s2, _), _] = ishigami::indices();
        assert!(inside(got[0].first_ci, st1) && inside(got[0].total_ci, 1.0 - s2), "{:?}", got[0]);
    }

    /// An output that does not move has no sensitivity, not a NaN.
    #[test]
    fn a_constant_output_has_indices_of_zero() {
        let design = Saltelli::new(8, &[("a".into(), vec![0])], 1);
        let got = design.indices(&vec![2.5; design.evaluations()], 50, 1);
        assert_eq!((got[0].first, got[0].total), (0.0, 0.0));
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
