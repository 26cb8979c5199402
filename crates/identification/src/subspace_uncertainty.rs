//! Modal uncertainty of covariance-driven SSI from one set-up's data: the
//! standard deviations of each pole's natural frequency, damping ratio and
//! shape, by first-order propagation of the Hankel matrix's covariance
//! (Reynders, Pintelon & De Roeck 2008, "Uncertainty bounds on modal
//! parameters obtained from stochastic subspace identification", MSSP 22;
//! the sample-covariance form of Döhler & Mevel 2013, "Efficient multi-order
//! uncertainty computation for stochastic subspace identification", MSSP 38,
//! which pyOMA2's `calc_unc` also follows).
//!
//! The record is cut into `nb` contiguous blocks and each block's Hankel
//! matrix H_k is built as the whole record's is. Their sample covariance,
//! Cov(vec H) = T T^T with the columns of T the deviations
//! (H_k - mean) / sqrt(nb (nb - 1)), is that of the mean. A modal parameter
//! p is a smooth function of H, so to first order Cov(p) = J T T^T J^T =
//! sum_k (J t_k)^2: each column's directional derivative, computed here in
//! closed form through the SVD, the shift equation and the eigenproblem.
//!
//! The chain, for one order n (H = U S V^T, O = U_1 S_1^(1/2)):
//!
//! 1. The signal subspace. A change of basis inside span(U_1) changes A by a
//!    similarity, so neither the poles nor the shapes C v; only the part of
//!    dU_1 outside it counts. For left singular vector k and j > n (Stewart
//!    & Sun 1990, the first-order singular-vector perturbation):
//!    dU_1 = U_2 Y + (I - U U^T) dH V_1 S_1^(-1), Y_jk =
//!    (s_k (U_2^T dH V_1)_jk + s_j (V_2^T dH^T U_1)_jk) / (s_k^2 - s_j^2).
//! 2. The shift equation A = O_up^+ O_down (least squares): dA =
//!    O_up^+ (dO_down - dO_up A) + (O_up^T O_up)^(-1) dO_up^T R, with R the
//!    residual O_down - O_up A (the derivative of the pseudo-inverse,
//!    Golub & Pereyra 1973).
//! 3. The eigenvalue of a simple pole: d mu = w^H dA v / (w^H v), w the left
//!    eigenvector; the eigenvector from the bordered system
//!    [A - mu I, v; v^H, 0] [dv; s] = [(d mu - dA) v; 0].
//! 4. lambda = ln(mu) / dt, f = |lambda| / 2 pi, zeta = -Re lambda / |lambda|,
//!    shape C v normalised to its largest component, each differentiated.

use nalgebra::{DMatrix, DVector};

use crate::quality::normalised;
use crate::realisation::{Hankel, ShiftEquation, covariance_hankel, left_singular, upper_eigenpairs};
use crate::{C64, ModalError};

/// Blocks of the record when the user gives none: 50, pyOMA2's default
/// (`nb`), whose covariance estimate has a relative standard error of
/// 1 / sqrt(2 (nb - 1)) = 10 % (a chi-square with nb - 1 degrees of freedom).
pub const DEFAULT_BLOCKS: usize = 50;

/// The fewest blocks whose sample covariance is kept: ten give a standard
/// deviation uncertain by 1 / sqrt(2 * 9) = 24 %, the loosest a table
/// should print.
pub const MIN_BLOCKS: usize = 10;

/// A block should hold this many times the Hankel matrix's largest lag
/// (2 block rows). Measured on the known-answer case of the tests (two
/// modes, 15 block rows, 150 realisations): blocks of 40 lags (1,200
/// samples) predict every deviation within 11 % of the scatter; of 13 lags
/// (400 samples) a shape component's is 23 % too large, of 7 lags 41 %,
/// while the frequencies and dampings stay within 12 %.
pub const LAGS_PER_BLOCK: usize = 40;

/// The blocks a record of `samples` samples is cut into for `block_rows`
/// block rows: [`DEFAULT_BLOCKS`], or fewer so that each holds
/// [`LAGS_PER_BLOCK`] lags. Below [`MIN_BLOCKS`] the record is too short
/// for a covariance of its own, and None says so.
pub fn blocks_for(samples: usize, block_rows: usize) -> Option<usize> {
    let fit = samples / (LAGS_PER_BLOCK * 2 * block_rows).max(1);
    (fit >= MIN_BLOCKS).then_some(fit.min(DEFAULT_BLOCKS))
}

/// The square root T of the Hankel matrix's covariance: one deviation per
/// block, already divided by sqrt(nb (nb - 1)).
#[derive(Debug, Clone)]
pub struct HankelCovariance {
    /// (H_k - mean) / sqrt(nb (nb - 1)), k = 1 .. nb.
    pub deviations: Vec<DMatrix<f64>>,
    /// Samples per block.
    pub block_samples: usize,
}

/// The deviations of `blocks` contiguous blocks' covariance Hankel
/// matrices (as [`covariance_hankel`] builds the whole record's): an error
/// below [`MIN_BLOCKS`] blocks or where a block cannot hold the Hankel
/// matrix's lags.
pub fn hankel_covariance(
    y: &[Vec<f64>],
    refs: &[usize],
    block_rows: usize,
    blocks: usize,
) -> Result<HankelCovariance, ModalError> {
    let n = y.first().map_or(0, Vec::len);
    let per_block = n / blocks.max(1);
    if blocks < MIN_BLOCKS {
        return Err(ModalError::Input(format!("{blocks} blocks are too few for a covariance (at least {MIN_BLOCKS})")));
    }
    let hs: Vec<DMatrix<f64>> = (0..blocks)
        .map(|b| {
            let seg: Vec<Vec<f64>> = y.iter().map(|c| c[b * per_block..(b + 1) * per_block].to_vec()).collect();
            covariance_hankel(&seg, refs, block_rows).map(|h| h.matrix)
        })
        .collect::<Result<_, _>>()
        .map_err(|e| ModalError::Input(format!("{blocks} blocks of {per_block} samples: {e}")))?;
    let mean = hs.iter().fold(DMatrix::zeros(hs[0].nrows(), hs[0].ncols()), |acc, h| acc + h) / blocks as f64;
    let scale = 1.0 / ((blocks * (blocks - 1)) as f64).sqrt();
    Ok(HankelCovariance { deviations: hs.into_iter().map(|h| (h - &mean) * scale).collect(), block_samples: per_block })
}

/// One pole's standard deviations.
#[derive(Debug, Clone, PartialEq)]
pub struct PoleUncertainty {
    /// Natural frequency, Hz.
    pub frequency_sd_hz: f64,
    /// Damping ratio (fraction of critical).
    pub damping_sd: f64,
    /// The normalised shape's components (as [`normalised`]): the standard
    /// deviation of the real and of the imaginary part, per channel.
    pub shape_sd: Vec<(f64, f64)>,
}

/// The standard deviations of the poles `wanted` (model order, natural
/// frequency in Hz of a pole realised at that order from `h`, sampled
/// every `dt_s`), in their order: None for a pole not found at its order
/// (within 1e-9 of its frequency) or whose sensitivities are not finite (a
/// repeated eigenvalue, or an order that splits a pair of equal singular
/// values).
///
/// Over a screen: the four steps of the module's doc in order, each a few lines that share the SVD.
pub fn pole_uncertainties(
    h: &Hankel,
    dt_s: f64,
    wanted: &[(usize, f64)],
    cov: &HankelCovariance,
) -> Result<Vec<Option<PoleUncertainty>>, ModalError> {
    let (u, s) = left_singular(&h.matrix)?;
    // G = U^T H = S V^T: the right singular vectors without another SVD.
    let g = u.transpose() * &h.matrix;
    let l = h.outputs;
    let rows = h.matrix.nrows();
    let k_thin = s.len();
    let mut out = vec![None; wanted.len()];
    let mut orders: Vec<usize> = wanted.iter().map(|w| w.0).filter(|&n| n > 0 && n < k_thin).collect();
    orders.sort_unstable();
    orders.dedup();
    let Some(&top) = orders.last() else { return Ok(out) };
    // What step 1 needs of every block, once for the highest order (a lower
    // order's are its first columns): M = dH G_1^T, U^T M (term 1: s_k
    // (U^T dH V_1)_jk = (U^T M)_jk), G dH^T U_1 (term 2), and M's part
    // outside every left singular vector.
    let (g_top, u_top) = (g.rows(0, top).transpose(), u.columns(0, top).into_owned());
    let per_block: Vec<[DMatrix<f64>; 3]> = cov
        .deviations
        .iter()
        .map(|dh| {
            let m = dh * &g_top;
            let t1 = u.transpose() * &m;
            let t2 = &g * (dh.transpose() * &u_top);
            let outside = if k_thin < rows { &m - &u * &t1 } else { DMatrix::zeros(0, 0) };
            [t1, t2, outside]
        })
        .collect();
    let shift_eq = ShiftEquation::new(&u, rows, l, top);
    for n in orders {
        let Some((a, c)) = shift_eq.state_matrix(&u, &s, n) else { continue };
        let Some(pairs) = upper_eigenpairs(a.clone()) else { continue };
        let Some(left) = upper_eigenpairs(a.transpose()) else { continue };
        let root: Vec<f64> = s[..n].iter().map(|v| v.sqrt()).collect();
        let o = DMatrix::from_fn(rows, n, |i, j| u[(i, j)] * root[j]);
        let up = o.rows(0, rows - l).into_owned();
        // (O_up^T O_up)^(-1) = S^(-1/2) (I - W^T W)^(-1) S^(-1/2), or directly
        // where the Woodbury form is ill conditioned.
        let gram_inv = match shift_eq.unit_gram_inverse(n) {
            Some(g) => DMatrix::from_fn(n, n, |i, j| g[(i, j)] / (root[i] * root[j])),
            None => match (up.transpose() * &up).try_inverse() {
                Some(g) => g,
                None => continue,
            },
        };
        let resid = o.rows(l, rows - l) - &up * &a;
        let s1 = &s[..n];
        let u2 = u.columns(n, k_thin - n);
        // dO for every block deviation (step 1).
        let d_o: Vec<DMatrix<f64>> = per_block
            .iter()
            .map(|[t1, t2, outside]| {
                let y = DMatrix::from_fn(k_thin - n, n, |j, k| {
                    (t1[(n + j, k)] + t2[(n + j, k)]) / (s1[k] * s1[k] - s[n + j] * s[n + j])
                });
                let mut du = u2 * y;
                if k_thin < rows {
                    // (I - U U^T) dH V_1 S_1^(-1) = (I - U U^T) M S_1^(-2).
                    for (k, sk) in s1.iter().enumerate() {
                        du.column_mut(k).axpy(1.0 / (sk * sk), &outside.column(k), 1.0);
                    }
                }
                for (k, sk) in s1.iter().enumerate() {
                    du.column_mut(k).scale_mut(sk.sqrt());
                }
                du
            })
            .collect();
        for (slot, &(order, f_hz)) in out.iter_mut().zip(wanted) {
            if order != n {
                continue;
            }
            *slot = one_pole(
                f_hz,
                dt_s,
                &pairs,
                &left,
                &d_o,
                &Shift { a: &a, c: &c, up: &up, gram_inv: &gram_inv, resid: &resid, l },
            );
        }
    }
    Ok(out)
}

/// What the shift equation of one order holds, for its derivative.
struct Shift<'a> {
    a: &'a DMatrix<f64>,
    c: &'a DMatrix<f64>,
    /// O_up (its pseudo-inverse is `gram_inv` O_up^T).
    up: &'a DMatrix<f64>,
    gram_inv: &'a DMatrix<f64>,
    resid: &'a DMatrix<f64>,
    l: usize,
}

impl Shift<'_> {
    /// dA of a change dO of the observability matrix (step 2).
    fn d_a(&self, d_o: &DMatrix<f64>) -> DMatrix<f64> {
        let rows = d_o.nrows() - self.l;
        let d_up = d_o.rows(0, rows);
        let d_down = d_o.rows(self.l, rows);
        self.gram_inv * (self.up.transpose() * (d_down - d_up * self.a) + d_up.transpose() * self.resid)
    }
}

/// Steps 3 and 4 for the pole at `f_hz` among `pairs` (its left
/// eigenvector among `left`, the eigenpairs of A^T).
fn one_pole(
    f_hz: f64,
    dt_s: f64,
    pairs: &[(C64, DVector<C64>)],
    left: &[(C64, DVector<C64>)],
    d_o: &[DMatrix<f64>],
    shift: &Shift,
) -> Option<PoleUncertainty> {
    let lam = |mu: C64| mu.ln() / dt_s;
    let hz = |mu: C64| lam(mu).norm() / (2.0 * std::f64::consts::PI);
    let (mu, v) = pairs.iter().min_by(|x, y| (hz(x.0) - f_hz).abs().total_cmp(&(hz(y.0) - f_hz).abs()))?;
    if (hz(*mu) - f_hz).abs() > 1e-9 * f_hz {
        return None;
    }
    // A^T z = mu z gives the left eigenvector w = conj(z), so w^H = z^T.
    let (mu_l, z) = left.iter().min_by(|x, y| (x.0 - mu).norm().total_cmp(&(y.0 - mu).norm()))?;
    if (mu_l - mu).norm() > 1e-8 * mu.norm() {
        return None;
    }
    let n = v.len();
    let ac = shift.a.map(|x| C64::new(x, 0.0));
    let cc = shift.c.map(|x| C64::new(x, 0.0));
    let zv = z.transpose() * v;
    let zv = zv[(0, 0)];
    // The bordered matrix of step 3, factorised once for every block.
    let mut border = DMatrix::from_element(n + 1, n + 1, C64::new(0.0, 0.0));
    border.view_mut((0, 0), (n, n)).copy_from(&(&ac - DMatrix::identity(n, n) * *mu));
    for i in 0..n {
        border[(i, n)] = v[i];
        border[(n, i)] = v[i].conj();
    }
    let lu = border.lu();
    let shape = normalised(&(&cc * v).iter().copied().collect::<Vec<_>>());
    let phi = &cc * v;
    let big = (0..phi.len()).max_by(|&i, &j| phi[i].norm().total_cmp(&phi[j].norm()))?;
    let lambda = lam(*mu);
    let w = lambda.norm();
    let (mut var_f, mut var_z) = (0.0, 0.0);
    let mut var_shape = vec![(0.0, 0.0); phi.len()];
    for d in d_o {
        let da = shift.d_a(d).map(|x| C64::new(x, 0.0));
        let dmu = (z.transpose() * &da * v)[(0, 0)] / zv;
        let dlam = dmu / (mu * dt_s);
        let dw = (lambda.conj() * dlam).re / w;
        var_f += (dw / (2.0 * std::f64::consts::PI)).powi(2);
        var_z += (-dlam.re / w + lambda.re * dw / (w * w)).powi(2);
        let mut rhs = DVector::from_element(n + 1, C64::new(0.0, 0.0));
        rhs.rows_mut(0, n).copy_from(&(v * dmu - &da * v));
        let sol = lu.solve(&rhs)?;
        let dv = sol.rows(0, n).into_owned();
        let dc = d.rows(0, shift.l).map(|x| C64::new(x, 0.0));
        let dphi = dc * v + &cc * dv;
        // phi / phi_big: d = (dphi - shape dphi_big) / phi_big.
        for (i, acc) in var_shape.iter_mut().enumerate() {
            let dn = (dphi[i] - shape[i] * dphi[big]) / phi[big];
            acc.0 += dn.re * dn.re;
            acc.1 += dn.im * dn.im;
        }
    }
    let sd = PoleUncertainty {
        frequency_sd_hz: var_f.sqrt(),
        damping_sd: var_z.sqrt(),
        shape_sd: var_shape.iter().map(|(r, i)| (r.sqrt(), i.sqrt())).collect(),
    };
    (sd.frequency_sd_hz.is_finite()
        && sd.damping_sd.is_finite()
        && sd.shape_sd.iter().all(|(r, i)| r.is_finite() && i.is_finite()))
    .then_some(sd)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::known_systems::{Noise, ambient};
    use crate::realisation::realise;

    /// Two modes seen by three channels, with sensor noise of a tenth of
    /// each channel's deviation: one realisation's record.
    fn record(seed: u64) -> Vec<Vec<f64>> {
        let modes = [(2.0, 0.02), (5.3, 0.015)];
        let shapes = vec![vec![1.0, 0.8], vec![0.7, -0.6], vec![0.4, -1.0]];
        let mut y = ambient(&modes, &shapes, 50.0, 60_000, seed);
        let mut noise = Noise::new(seed ^ 0xABCD);
        for c in &mut y {
            let sd = (c.iter().map(|v| v * v).sum::<f64>() / c.len() as f64).sqrt();
            for v in c.iter_mut() {
                *v += 0.1 * sd * noise.normal();
            }
        }
        y
    }

    #[test]
    fn the_predicted_deviations_match_the_scatter_over_realisations() {
        let (dt, block_rows, refs) = (1.0 / 50.0, 15, [0, 1, 2]);
        let runs = 150;
        let mut estimates = vec![Vec::new(); 2];
        let mut predicted = vec![Vec::new(); 2];
        for seed in 0..runs {
            let y = record(seed);
            let h = covariance_hankel(&y, &refs, block_rows).unwrap();
            let r = realise(&h, dt, &[4], (0.5, 20.0)).unwrap();
            let poles = &r.orders[0].poles;
            assert_eq!(poles.len(), 2, "{poles:?}");
            let blocks = blocks_for(y[0].len(), block_rows).unwrap();
            assert_eq!(blocks, DEFAULT_BLOCKS);
            let cov = hankel_covariance(&y, &refs, block_rows, blocks).unwrap();
            let wanted: Vec<(usize, f64)> = poles.iter().map(|p| (4, p.frequency_hz)).collect();
            let sd = pole_uncertainties(&h, dt, &wanted, &cov).unwrap();
            for (m, (p, s)) in poles.iter().zip(sd).enumerate() {
                let s = s.expect("a simple pole has finite sensitivities");
                estimates[m].push((p.frequency_hz, p.damping_ratio, normalised(&p.shape)));
                predicted[m].push(s);
            }
        }
        let var = |v: &[f64]| {
            let m = v.iter().sum::<f64>() / v.len() as f64;
            v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64
        };
        let mean_sq = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64;
        // The scatter of R = 150 realisations is uncertain by
        // 1 / sqrt(2 (R - 1)) = 5.8 % (a chi-square's), three of those 17.4 %;
        // a shape component pools its real and imaginary parts, twice the
        // degrees of freedom, 12.3 %. The predictions' own 10 % (50 blocks)
        // averages out over the runs.
        let (tol, tol_shape) = (3.0 / (2.0 * (runs as f64 - 1.0)).sqrt(), 3.0 / (4.0 * (runs as f64 - 1.0)).sqrt());
        for m in 0..2 {
            let (e, p) = (&estimates[m], &predicted[m]);
            let f: Vec<f64> = e.iter().map(|e| e.0).collect();
            let z: Vec<f64> = e.iter().map(|e| e.1).collect();
            let pf: Vec<f64> = p.iter().map(|p| p.frequency_sd_hz).collect();
            let pz: Vec<f64> = p.iter().map(|p| p.damping_sd).collect();
            let ratio_f = (mean_sq(&pf) / var(&f)).sqrt();
            let ratio_z = (mean_sq(&pz) / var(&z)).sqrt();
            assert!((ratio_f - 1.0).abs() < tol, "mode {m}: frequency sd ratio {ratio_f}");
            assert!((ratio_z - 1.0).abs() < tol, "mode {m}: damping sd ratio {ratio_z}");
            for c in 0..3 {
                let re: Vec<f64> = e.iter().map(|e| e.2[c].re).collect();
                let im: Vec<f64> = e.iter().map(|e| e.2[c].im).collect();
                if var(&re) == 0.0 {
                    continue; // the largest component, 1 by definition
                }
                let pre: Vec<f64> = p.iter().map(|p| p.shape_sd[c].0).collect();
                let pim: Vec<f64> = p.iter().map(|p| p.shape_sd[c].1).collect();
                let ratio = ((mean_sq(&pre) + mean_sq(&pim)) / (var(&re) + var(&im))).sqrt();
                assert!((ratio - 1.0).abs() < tol_shape, "mode {m} channel {c}: shape sd ratio {ratio}");
            }
        }
    }

    #[test]
    fn each_sensitivity_is_the_central_difference_of_the_realisation() {
        // One direction D of the Hankel matrix: the predicted deviation is
        // |J D|, which central differences of the whole realisation give to
        // O(eps^2) (1e-10 here) plus round-off over eps (1e-16 / 1e-5).
        let (dt, block_rows, refs) = (1.0 / 50.0, 15, [0, 1]);
        let y = record(7);
        let h = covariance_hankel(&y, &refs, block_rows).unwrap();
        let mut noise = Noise::new(3);
        let d = DMatrix::from_fn(h.matrix.nrows(), h.matrix.ncols(), |_, _| noise.normal()) * (h.matrix.norm() * 1e-3);
        let r = realise(&h, dt, &[4], (0.5, 20.0)).unwrap();
        let wanted: Vec<(usize, f64)> = r.orders[0].poles.iter().map(|p| (4, p.frequency_hz)).collect();
        let cov = HankelCovariance { deviations: vec![d.clone()], block_samples: 0 };
        let sd = pole_uncertainties(&h, dt, &wanted, &cov).unwrap();
        let eps = 1e-5;
        let moved = |sign: f64| {
            let hm = Hankel { matrix: &h.matrix + &d * (sign * eps), outputs: h.outputs };
            realise(&hm, dt, &[4], (0.5, 20.0)).unwrap().orders[0].poles.clone()
        };
        let (plus, minus) = (moved(1.0), moved(-1.0));
        for (m, s) in sd.iter().enumerate() {
            let s = s.as_ref().unwrap();
            let df = (plus[m].frequency_hz - minus[m].frequency_hz).abs() / (2.0 * eps);
            let dz = (plus[m].damping_ratio - minus[m].damping_ratio).abs() / (2.0 * eps);
            assert!((s.frequency_sd_hz - df).abs() < 1e-6 * df, "mode {m}: {} against {df}", s.frequency_sd_hz);
            assert!((s.damping_sd - dz).abs() < 1e-6 * dz, "mode {m}: {} against {dz}", s.damping_sd);
            let (sp, sm) = (normalised(&plus[m].shape), normalised(&minus[m].shape));
            for c in 0..3 {
                let dre = (sp[c].re - sm[c].re).abs() / (2.0 * eps);
                let dim = (sp[c].im - sm[c].im).abs() / (2.0 * eps);
                assert!(
                    (s.shape_sd[c].0 - dre).abs() < 1e-6 * dre.max(1e-3),
                    "mode {m} channel {c}: {:?} against {dre}",
                    s.shape_sd[c]
                );
                assert!(
                    (s.shape_sd[c].1 - dim).abs() < 1e-6 * dim.max(1e-3),
                    "mode {m} channel {c}: {:?} against {dim}",
                    s.shape_sd[c]
                );
            }
        }
    }
}
