//! Stochastic and deterministic subspace realisation from a block Hankel
//! matrix: one home for the Eigensystem Realization Algorithm on free decays
//! (ERA: Juang & Pappa 1985) and covariance-driven stochastic subspace
//! identification on output correlations (SSI-cov: Peeters & De Roeck 1999;
//! the method of pyOMA2's `SSIcov` and MATLAB's `n4sid` family).
//!
//! Both see a sequence Y_k = C A^(k-1) G (free-decay samples: G the initial
//! states; output correlations R_k = E[y_(t+k) y_ref,t^T]: G the
//! next-state/output covariance) and stack it in a block Hankel matrix
//! H = O Gamma. Its SVD gives the observability matrix O_n = U_n S_n^(1/2)
//! at every order n from one decomposition; A = O_up^+ O_down (the shift
//! structure), C = the first block row, and each eigenpair (mu, v) of A a
//! pole lambda = ln(mu) / dt with the shape C v.
//!
//! The eigenvectors come from the real Schur form A = Q T Q^T by
//! back-substitution on T (as LAPACK's `dtrevc`): O(n^2) a vector, against
//! O(n^3) for inverse iteration.

use nalgebra::{DMatrix, DVector, Schur};

use crate::lscf::{OrderPoles, Pole};
use crate::{C64, ModalError};

/// A block Hankel matrix with `outputs` rows per block row.
#[derive(Debug, Clone)]
pub struct Hankel {
    /// The matrix, `block_rows * outputs` rows.
    pub matrix: DMatrix<f64>,
    /// Rows per block row (channels).
    pub outputs: usize,
}

impl Hankel {
    /// The highest order the matrix determines: the observability matrix
    /// without its last block row must have at least as many rows.
    pub fn max_order(&self) -> usize {
        (self.matrix.nrows() - self.outputs).min(self.matrix.ncols())
    }
}

/// ERA's Hankel matrix of free decays: `decays[d][c]` is channel c of decay
/// d (all channels of a decay of one length). Each decay adds its columns,
/// so several decays (several initial states) are one realisation.
pub fn decay_hankel(decays: &[Vec<Vec<f64>>], block_rows: usize) -> Result<Hankel, ModalError> {
    let outputs = decays.first().map_or(0, Vec::len);
    if outputs == 0 || block_rows < 2 {
        return Err(ModalError::Input("a Hankel matrix needs a channel and two block rows".into()));
    }
    let cols: usize = decays.iter().map(|d| d[0].len().saturating_sub(block_rows - 1)).sum();
    if cols < block_rows * outputs {
        return Err(ModalError::Input(format!(
            "the decays hold {cols} Hankel columns; {block_rows} block rows of {outputs} channels need at least {}",
            block_rows * outputs
        )));
    }
    let mut h = DMatrix::zeros(block_rows * outputs, cols);
    let mut col = 0;
    for d in decays {
        let n = d[0].len();
        for j in 0..n.saturating_sub(block_rows - 1) {
            for b in 0..block_rows {
                for (c, x) in d.iter().enumerate() {
                    h[(b * outputs + c, col)] = x[j + b];
                }
            }
            col += 1;
        }
    }
    Ok(Hankel { matrix: h, outputs })
}

/// SSI-cov's Hankel matrix of the output correlations R_k (k = 1 ..
/// 2 `block_rows` - 1, [`correlations`]) of `y[c]` with the reference
/// channels `refs`: block (a, b) is R_(a+b+1).
pub fn covariance_hankel(y: &[Vec<f64>], refs: &[usize], block_rows: usize) -> Result<Hankel, ModalError> {
    covariance_inputs(y, refs, block_rows)?;
    Ok(hankel_of_correlations(&correlations(y, refs, 2 * block_rows), block_rows))
}

/// Whether `y` and its references `refs` can make a covariance Hankel
/// matrix of `block_rows` block rows: channels, references among them, and
/// four samples a block row.
pub fn covariance_inputs(y: &[Vec<f64>], refs: &[usize], block_rows: usize) -> Result<(), ModalError> {
    let l = y.len();
    let n = y.first().map_or(0, Vec::len);
    if l == 0 || refs.is_empty() || refs.iter().any(|&r| r >= l) {
        return Err(ModalError::Input("SSI-cov needs channels and references among them".into()));
    }
    if n < 4 * block_rows {
        return Err(ModalError::Input(format!(
            "{n} samples are too few for {block_rows} block rows (at least {})",
            4 * block_rows
        )));
    }
    Ok(())
}

/// The covariance Hankel matrix of `block_rows` block rows from output
/// correlations `r` (at least 2 `block_rows` lags, as [`correlations`]
/// gives them): block (a, b) is R_(a+b+1).
pub fn hankel_of_correlations(r: &[DMatrix<f64>], block_rows: usize) -> Hankel {
    let (l, m) = r[0].shape();
    let mut h = DMatrix::zeros(block_rows * l, block_rows * m);
    for a in 0..block_rows {
        for b in 0..block_rows {
            h.view_mut((a * l, b * m), (l, m)).copy_from(&r[a + b + 1]);
        }
    }
    Hankel { matrix: h, outputs: l }
}

/// The output correlations R_k, k = 0 .. `lags` - 1, of the channels `y[c]`
/// (their means taken out) with the reference channels `refs`:
/// `r[k][(o, j)]` = 1/(N-k) sum_t y_o(t+k) y_r(t), r = `refs[j]`, the unbiased
/// estimate: by the sums themselves where they are cheaper (a few lags, as
/// a Hankel matrix of block rows needs), by FFT otherwise (zero-padded to
/// twice the length, so no wrap-around).
pub fn correlations(y: &[Vec<f64>], refs: &[usize], lags: usize) -> Vec<DMatrix<f64>> {
    let l = y.len();
    let n = y.first().map_or(0, Vec::len);
    let lags = lags.min(n);
    let nfft = (2 * n).next_power_of_two().max(2);
    // Multiply-adds of the sums, against a radix-2 FFT's 5 N log2 N flops
    // for each forward and each inverse transform.
    let direct = (n * lags * l * refs.len()) as f64;
    let fft = 5.0 * (l + l * refs.len()) as f64 * nfft as f64 * (nfft as f64).log2();
    if direct < fft {
        return correlations_by_sums(y, refs, lags);
    }
    correlations_by_fft(y, refs, lags, nfft)
}

/// [`correlations`] by their defining sums.
fn correlations_by_sums(y: &[Vec<f64>], refs: &[usize], lags: usize) -> Vec<DMatrix<f64>> {
    let n = y.first().map_or(0, Vec::len);
    let centred: Vec<Vec<f64>> = y
        .iter()
        .map(|c| {
            let m = c.iter().sum::<f64>() / n.max(1) as f64;
            c.iter().map(|v| v - m).collect()
        })
        .collect();
    let mut r = vec![DMatrix::<f64>::zeros(y.len(), refs.len()); lags];
    for (k, rk) in r.iter_mut().enumerate() {
        for (o, yo) in centred.iter().enumerate() {
            for (j, &rf) in refs.iter().enumerate() {
                rk[(o, j)] = dot(&yo[k..], &centred[rf][..n - k]) / (n - k) as f64;
            }
        }
    }
    r
}

/// The dot product of two slices of one length, in eight running sums
/// (which the compiler keeps in vector registers; one running sum is a
/// chain of dependent adds it may not reorder).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f64 = ca.remainder().iter().zip(cb.remainder()).map(|(x, y)| x * y).sum();
    for (x, y) in ca.zip(cb) {
        for i in 0..8 {
            acc[i] += x[i] * y[i];
        }
    }
    acc.iter().sum::<f64>() + tail
}

/// [`correlations`] by FFT, `nfft` points.
fn correlations_by_fft(y: &[Vec<f64>], refs: &[usize], lags: usize, nfft: usize) -> Vec<DMatrix<f64>> {
    use rustfft::num_complex::Complex;
    let l = y.len();
    let n = y.first().map_or(0, Vec::len);
    let mut planner = rustfft::FftPlanner::new();
    let fwd = planner.plan_fft_forward(nfft);
    let inv = planner.plan_fft_inverse(nfft);
    let spectra: Vec<Vec<Complex<f64>>> = y
        .iter()
        .map(|c| {
            let m = c.iter().sum::<f64>() / n.max(1) as f64;
            let mut b: Vec<Complex<f64>> =
                (0..nfft).map(|i| Complex::new(if i < n { c[i] - m } else { 0.0 }, 0.0)).collect();
            fwd.process(&mut b);
            b
        })
        .collect();
    let mut r = vec![DMatrix::<f64>::zeros(l, refs.len()); lags];
    let mut buf = vec![Complex::new(0.0, 0.0); nfft];
    for o in 0..l {
        for (j, &rf) in refs.iter().enumerate() {
            for (b, (a, c)) in buf.iter_mut().zip(spectra[o].iter().zip(&spectra[rf])) {
                *b = a * c.conj();
            }
            inv.process(&mut buf);
            for (k, rk) in r.iter_mut().enumerate() {
                rk[(o, j)] = buf[k].re / nfft as f64 / (n - k) as f64;
            }
        }
    }
    r
}

/// The left singular vectors and singular values of `h`: by the SVD, or,
/// for a matrix much wider than tall (ERA on long decays), by the symmetric
/// eigenproblem of H H^T, whose cost grows with the columns only linearly.
pub(crate) fn left_singular(h: &DMatrix<f64>) -> Result<(DMatrix<f64>, Vec<f64>), ModalError> {
    let rows = h.nrows();
    let (u, s): (DMatrix<f64>, Vec<f64>) = if h.ncols() > 4 * rows {
        let g = h * h.transpose();
        let e = nalgebra::SymmetricEigen::new(g);
        let mut idx: Vec<usize> = (0..rows).collect();
        idx.sort_by(|a, b| e.eigenvalues[*b].total_cmp(&e.eigenvalues[*a]));
        let u = DMatrix::from_fn(rows, rows, |i, j| e.eigenvectors[(i, idx[j])]);
        (u, idx.iter().map(|&i| e.eigenvalues[i].max(0.0).sqrt()).collect())
    } else {
        let svd = h.clone().svd(true, false);
        let u = svd.u.ok_or_else(|| ModalError::Numerical("the Hankel matrix's SVD did not converge".into()))?;
        let mut idx: Vec<usize> = (0..svd.singular_values.len()).collect();
        idx.sort_by(|a, b| svd.singular_values[*b].total_cmp(&svd.singular_values[*a]));
        (
            DMatrix::from_fn(rows, idx.len(), |i, j| u[(i, idx[j])]),
            idx.iter().map(|&i| svd.singular_values[i]).collect(),
        )
    };
    if s.iter().any(|v| !v.is_finite()) || s.first().is_none_or(|v| *v <= 0.0) {
        return Err(ModalError::Input("the Hankel matrix is zero or not finite: the channels do not move".into()));
    }
    Ok((u, s))
}

/// What a realisation yields besides its poles.
#[derive(Debug, Clone)]
pub struct Realisation {
    /// The physical poles of every order (upper half-plane, inside the band).
    pub orders: Vec<OrderPoles>,
    /// The Hankel matrix's singular values, largest first (the drop after
    /// the last mode's pair is what a user reads the order from).
    pub singular_values: Vec<f64>,
}

/// The poles of every even order of `orders` (each at most
/// [`Hankel::max_order`]) realised from `h`, sampled every `dt_s` seconds;
/// only poles with a natural frequency inside `band_hz` are kept.
pub fn realise(h: &Hankel, dt_s: f64, orders: &[usize], band_hz: (f64, f64)) -> Result<Realisation, ModalError> {
    let (u, s) = left_singular(&h.matrix)?;
    let l = h.outputs;
    let rows = h.matrix.nrows();
    let usable = |n: usize| n > 0 && n <= h.max_order() && n <= s.len() && s[n - 1] > s[0] * 1e-14;
    let top = orders.iter().copied().filter(|&n| usable(n)).max().unwrap_or(0);
    let shift = ShiftEquation::new(&u, rows, l, top);
    let mut out = Vec::new();
    for &n in orders {
        if !usable(n) {
            continue;
        }
        let Some((a, c)) = shift.state_matrix(&u, &s, n) else {
            continue;
        };
        let Some(pairs) = upper_eigenpairs(a) else {
            continue;
        };
        let mut poles: Vec<Pole> = pairs
            .into_iter()
            .filter(|(mu, _)| mu.norm() > 0.0)
            .map(|(mu, v)| {
                let mut p = Pole::from_lambda(mu.ln() / dt_s);
                let cv = c.map(|x| C64::new(x, 0.0)) * v;
                p.shape = cv.iter().copied().collect();
                p
            })
            .filter(|p| p.frequency_hz >= band_hz.0 && p.frequency_hz <= band_hz.1)
            .collect();
        poles.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        out.push(OrderPoles { order: n, poles });
    }
    if out.is_empty() {
        return Err(ModalError::Numerical("no model order could be realised from the Hankel matrix".into()));
    }
    Ok(Realisation { orders: out, singular_values: s })
}

/// The shift equation A = O_up^+ O_down of every order up to `top` at once,
/// with O_n = U_n S_n^(1/2) (U's first n columns, orthonormal). Then
/// O_up^T O_up = S^(1/2) (I - W^T W) S^(1/2), W the last block row of U_n,
/// whose inverse the Woodbury identity gives from an l x l one:
/// (I - W^T W)^(-1) = I + W^T (I - W W^T)^(-1) W; and U_up^T U_down of the
/// highest order holds every lower order's as its leading block. One
/// product serves the sweep, where a least-squares solve per order (an SVD
/// of O_up each) cost a fifth of an output-only run.
pub(crate) struct ShiftEquation {
    /// U_up^T U_down, `top` x `top`.
    p: DMatrix<f64>,
    /// The last block row of U, `l` x `top`.
    last: DMatrix<f64>,
    /// The first block row of U, `l` x `top` (C in U's basis).
    first: DMatrix<f64>,
}

impl ShiftEquation {
    /// The products of `u` (a Hankel matrix's left singular vectors, `rows`
    /// rows, `l` per block row) for orders up to `top`.
    pub(crate) fn new(u: &DMatrix<f64>, rows: usize, l: usize, top: usize) -> ShiftEquation {
        let ut = u.columns(0, top);
        ShiftEquation {
            p: ut.rows(0, rows - l).transpose() * ut.rows(l, rows - l),
            last: ut.rows(rows - l, l).into_owned(),
            first: ut.rows(0, l).into_owned(),
        }
    }

    /// (I - W^T W)^(-1) of order `n`, where I - W W^T is well conditioned
    /// (its Cholesky factor's smallest pivot over 1e-6: a mode seen almost
    /// only in the last block row would make it singular); None otherwise.
    pub(crate) fn unit_gram_inverse(&self, n: usize) -> Option<DMatrix<f64>> {
        let w = self.last.columns(0, n);
        let l = w.nrows();
        let inner = DMatrix::identity(l, l) - w * w.transpose();
        let chol = nalgebra::Cholesky::new(inner)?;
        if (0..l).any(|i| chol.l_dirty()[(i, i)] < 1e-6) {
            return None;
        }
        Some(DMatrix::identity(n, n) + w.transpose() * chol.solve(&w.into_owned()))
    }

    /// The state matrix A and output matrix C of order `n` in the basis of
    /// O_n = U_n S_n^(1/2), `s` the singular values: by the products where
    /// the Gram matrix is well conditioned, by a least-squares solve of the
    /// shift equation (an SVD of O_up) otherwise. None where that fails too.
    pub(crate) fn state_matrix(&self, u: &DMatrix<f64>, s: &[f64], n: usize) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
        let root: Vec<f64> = s[..n].iter().map(|v| v.sqrt()).collect();
        let c = DMatrix::from_fn(self.first.nrows(), n, |i, j| self.first[(i, j)] * root[j]);
        let a = match self.unit_gram_inverse(n) {
            Some(g) => {
                let au = g * self.p.view((0, 0), (n, n));
                DMatrix::from_fn(n, n, |i, j| au[(i, j)] * root[j] / root[i])
            }
            None => {
                let (rows, l) = (u.nrows(), self.first.nrows());
                let o = DMatrix::from_fn(rows, n, |i, j| u[(i, j)] * root[j]);
                o.rows(0, rows - l).into_owned().svd(true, true).solve(&o.rows(l, rows - l), 1e-12 * root[0]).ok()?
            }
        };
        Some((a, c))
    }
}

/// The eigenvalues of a real matrix with positive imaginary part, each with
/// its eigenvector: the real Schur form, then back-substitution on its
/// quasi-triangular factor. None when the QR iteration does not converge.
pub fn upper_eigenpairs(a: DMatrix<f64>) -> Option<Vec<(C64, DVector<C64>)>> {
    let n = a.nrows();
    let (q, t) = Schur::try_new(a, f64::EPSILON, 100_000)?.unpack();
    let mut blocks = Vec::new();
    let mut j = 0;
    while j < n {
        let two = j + 1 < n && t[(j + 1, j)] != 0.0;
        blocks.push((j, if two { 2 } else { 1 }));
        j += if two { 2 } else { 1 };
    }
    let tc = t.map(|v| C64::new(v, 0.0));
    let qc = q.map(|v| C64::new(v, 0.0));
    let tiny = f64::EPSILON * t.norm().max(f64::MIN_POSITIVE);
    let mut out = Vec::new();
    for (bi, &(k, size)) in blocks.iter().enumerate() {
        if size == 1 {
            continue;
        }
        let (a11, a12, a21, a22) = (t[(k, k)], t[(k, k + 1)], t[(k + 1, k)], t[(k + 1, k + 1)]);
        let disc = 0.25 * (a11 - a22).powi(2) + a12 * a21;
        if disc >= 0.0 {
            continue;
        }
        let lambda = C64::new(0.5 * (a11 + a22), (-disc).sqrt());
        let mut y = DVector::from_element(n, C64::new(0.0, 0.0));
        // A null vector of the block minus lambda: (a12, lambda - a11).
        y[k] = C64::new(a12, 0.0);
        y[k + 1] = lambda - a11;
        for &(m, ms) in blocks[..bi].iter().rev() {
            let rhs = |row: usize| -> C64 { -(m + ms..k + 2).map(|p| tc[(row, p)] * y[p]).sum::<C64>() };
            if ms == 1 {
                let d = tc[(m, m)] - lambda;
                y[m] = rhs(m) / if d.norm() < tiny { C64::new(tiny, 0.0) } else { d };
            } else {
                let (b1, b2) = (rhs(m), rhs(m + 1));
                let (p11, p12, p21, p22) =
                    (tc[(m, m)] - lambda, tc[(m, m + 1)], tc[(m + 1, m)], tc[(m + 1, m + 1)] - lambda);
                let det = p11 * p22 - p12 * p21;
                let det = if det.norm() < tiny { C64::new(tiny, 0.0) } else { det };
                y[m] = (b1 * p22 - p12 * b2) / det;
                y[m + 1] = (p11 * b2 - p21 * b1) / det;
            }
        }
        let v = &qc * y;
        let norm = v.norm();
        if norm.is_finite() && norm > 0.0 {
            out.push((lambda, v / C64::new(norm, 0.0)));
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenpairs_satisfy_the_eigen_equation() {
        // A damped 3-DOF chain in discrete time: exp of its state matrix.
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[0.9, 0.3, 0.0, 0.1, -0.4, 0.8, 0.2, 0.0, 0.0, -0.2, 0.7, 0.5, 0.1, 0.0, -0.6, 0.75],
        );
        let pairs = upper_eigenpairs(a.clone()).unwrap();
        assert!(!pairs.is_empty());
        let ac = a.map(|v| C64::new(v, 0.0));
        for (mu, v) in pairs {
            let r = &ac * &v - &v * mu;
            assert!(r.norm() < 1e-12, "residual {} for {mu}", r.norm());
        }
    }

    #[test]
    fn the_shift_products_give_the_least_squares_state_matrix_at_every_order() {
        // Any tall matrix's left singular vectors: A by the Woodbury
        // products against A by an SVD solve of O_up A = O_down, order by
        // order, to round-off of their condition (1e-9).
        let mut noise = crate::known_systems::Noise::new(4);
        let h = DMatrix::from_fn(36, 30, |_, _| noise.normal());
        let (u, s) = left_singular(&h).unwrap();
        let (rows, l) = (36, 3);
        let shift = ShiftEquation::new(&u, rows, l, 24);
        for n in [2, 8, 16, 24] {
            let (a, c) = shift.state_matrix(&u, &s, n).unwrap();
            let o = DMatrix::from_fn(rows, n, |i, j| u[(i, j)] * s[j].sqrt());
            let direct = o.rows(0, rows - l).into_owned().svd(true, true).solve(&o.rows(l, rows - l), 1e-14).unwrap();
            assert!((&a - &direct).norm() < 1e-9 * direct.norm(), "order {n}: {}", (&a - &direct).norm());
            assert!((&c - o.rows(0, l)).norm() < 1e-12 * c.norm(), "order {n}");
        }
    }

    #[test]
    fn era_finds_the_poles_of_a_noise_free_decay() {
        let dt = 0.002;
        let modes = [(5.0f64, 0.02f64), (13.0, 0.01)];
        let x: Vec<f64> = (0..2000)
            .map(|k| {
                let t = k as f64 * dt;
                modes
                    .iter()
                    .map(|(f, z)| {
                        let w = 2.0 * std::f64::consts::PI * f;
                        (-z * w * t).exp() * (w * (1.0f64 - z * z).sqrt() * t + 0.3).cos()
                    })
                    .sum()
            })
            .collect();
        let h = decay_hankel(&[vec![x]], 20).unwrap();
        let r = realise(&h, dt, &[4], (0.0, 250.0)).unwrap();
        let p = &r.orders[0].poles;
        assert_eq!(p.len(), 2, "{p:?}");
        for (pole, (f, z)) in p.iter().zip(modes) {
            assert!((pole.frequency_hz - f).abs() < 1e-8 * f, "{pole:?}");
            assert!((pole.damping_ratio - z).abs() < 1e-7 * z, "{pole:?}");
        }
        // Order 4 of two modes: the fifth singular value is round-off, which
        // the Gram matrix H H^T (this wide Hankel's path) squares: sqrt(eps)
        // of the first, 1.5e-8, is its floor.
        assert!(r.singular_values[4] < 1e-7 * r.singular_values[0], "{:?}", &r.singular_values[..6]);
    }
}
