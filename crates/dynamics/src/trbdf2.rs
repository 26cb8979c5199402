//! TR-BDF2, the one-step method of Matlab's ode23tb, which the paper used
//! (Section 2; Shampine 1996).  Implementation after Hosea & Shampine (1996),
//! "Analysis and implementation of TR-BDF2", Appl. Numer. Math. 20, 21-37:
//!
//! - stage 1, trapezoidal rule to t + gamma h, gamma = 2 - sqrt 2;
//! - stage 2, BDF2 through t, t + gamma h and t + h;
//! - both stages share the iteration matrix W = I - d h J, d = gamma / 2;
//! - local error from the embedded third-order formula, filtered through W^-1
//!   so that it stays meaningful on stiff components (their Section 4).
//!
//! The method is L-stable and stiffly accurate, so the fast, heavily damped
//! frame modes cost no stability restriction on the step.
//!
//! The step loop allocates nothing: every vector and matrix it touches lives
//! in a [`Work`] set up once per solve, and the LU factors of W are kept
//! while neither h nor the implicit block of the Jacobian changes.  A
//! factorisation allocates its own storage, which is rare (see
//! `SolverStats::lu_factorisations`).

use nalgebra::{DMatrix, DVector};

use crate::small;
use crate::ode::{check_times, error_mask, error_norm, initial_step, OdeSystem, SolveError, Solution, SolverStats, Tolerances};

const GAMMA: f64 = 2.0 - std::f64::consts::SQRT_2;
const D: f64 = GAMMA / 2.0;
/// w = sqrt(2) / 4 = (1 - d) / 2.
const W: f64 = std::f64::consts::SQRT_2 / 4.0;
/// Error weights b - b_hat of the embedded pair (Hosea & Shampine 1996, Eq. 2.6).
const E0: f64 = (4.0 * W - 1.0) / 3.0;
const E1: f64 = -1.0 / 3.0;
const E2: f64 = 2.0 * D / 3.0;
const MAX_NEWTON: usize = 6;
/// Newton stops when the estimated remaining error is this fraction of the
/// error tolerance (Hairer & Wanner 1996, Section IV.8, kappa).
const KAPPA: f64 = 0.05;

/// Steps are kept when the controller would grow them by less than this,
/// so that the factorised iteration matrix can be reused (Shampine &
/// Reichelt 1997 do the same in Matlab's stiff solvers).
const HOLD_GROWTH: f64 = 1.25;
/// An accepted step whose error was close to the tolerance (the controller
/// would shrink h by less than 10 %) keeps h as well: on the Fig. 11 problem
/// this cuts the factorisations from 7,314 to 1,950 for 791 more rejected
/// steps, which cost less than the factorisations saved.
const HOLD_SHRINK: f64 = 0.9;

/// LU factors of W with partial pivoting (Golub & Van Loan 2013,
/// Algorithm 3.4.1), column-major in one buffer.  Written out rather than
/// taken from nalgebra because W is small (11 x 11 on the level models) and
/// is solved with three times per step: nalgebra's generic dynamic-size LU
/// and substitutions cost several times these loops there (measured with
/// callgrind on the Table 2 runs), and allocate per factorisation.
///
/// The elimination and the substitutions go column by column
/// (x[j+1..] -= l_j x_j), not row by row as dot products: a dot product is
/// one chain of dependent additions, which the compiler may not reorder,
/// while the column updates are independent and vectorise.
///
/// Blocks of at most [`small::MAX`] rows keep W^-1 instead, formed by the
/// fixed-size kernels of [`crate::small`] (see there why): on the Fig. 11
/// problem W is solved with about 30 times per factorisation.
struct Factors {
    k: usize,
    /// Column-major: L below the diagonal (unit diagonal implied), U on and above.
    a: Vec<f64>,
    /// Row i of the factored matrix is row perm[i] of W.
    perm: Vec<usize>,
    inv_diag: Vec<f64>,
    /// W^-1, column-major, when k <= small::MAX (else empty).
    inv: Vec<f64>,
    scratch: Vec<f64>,
}

impl Factors {
    fn new(k: usize) -> Self {
        let inv = if k <= small::MAX { vec![0.0; k * k] } else { Vec::new() };
        Factors { k, a: vec![0.0; k * k], perm: (0..k).collect(), inv_diag: vec![0.0; k], inv, scratch: vec![0.0; k] }
    }

    /// Factorises I - d h J from the column-major k x k block `j`.  Returns
    /// false when a pivot vanishes (W singular).
    fn factorise(&mut self, j: &DMatrix<f64>, dh: f64) -> bool {
        let k = self.k;
        let a = &mut self.a;
        for (w, jv) in a.iter_mut().zip(j.as_slice()) {
            *w = -dh * jv;
        }
        for i in 0..k {
            a[i * (k + 1)] += 1.0;
        }
        if !self.inv.is_empty() {
            return small::invert(k, a, &mut self.inv);
        }
        for (i, p) in self.perm.iter_mut().enumerate() {
            *p = i;
        }
        for col in 0..k {
            let column = &a[col * k..(col + 1) * k];
            let (mut piv, mut big) = (col, column[col].abs());
            for (r, v) in column.iter().enumerate().skip(col + 1) {
                if v.abs() > big {
                    (piv, big) = (r, v.abs());
                }
            }
            if !(big > 0.0 && big.is_finite()) {
                return false;
            }
            if piv != col {
                for c in 0..k {
                    a.swap(c * k + col, c * k + piv);
                }
                self.perm.swap(col, piv);
            }
            let inv = 1.0 / a[col * k + col];
            self.inv_diag[col] = inv;
            let (done, rest) = a.split_at_mut((col + 1) * k);
            let l = &mut done[col * k + col + 1..];
            for v in l.iter_mut() {
                *v *= inv;
            }
            for later in rest.chunks_exact_mut(k) {
                let u = later[col];
                if u != 0.0 {
                    for (x, l) in later[col + 1..].iter_mut().zip(l.iter()) {
                        *x -= l * u;
                    }
                }
            }
        }
        true
    }

    /// b <- W^-1 b.
    fn solve(&mut self, b: &mut [f64]) {
        if self.inv.is_empty() {
            self.substitute(b);
            return;
        }
        let k = self.k;
        self.scratch.fill(0.0);
        small::mul_acc(k, &self.inv, &b[..k], 1.0, &mut self.scratch);
        b[..k].copy_from_slice(&self.scratch);
    }

    /// b <- W^-1 b by forward and back substitution with the factors.
    fn substitute(&mut self, b: &mut [f64]) {
        let k = self.k;
        let x = &mut self.scratch;
        for (xi, p) in x.iter_mut().zip(&self.perm) {
            *xi = b[*p];
        }
        for (j, col) in self.a.chunks_exact(k).enumerate() {
            let (head, tail) = x.split_at_mut(j + 1);
            let xj = head[j];
            if xj != 0.0 {
                for (xi, l) in tail.iter_mut().zip(&col[j + 1..]) {
                    *xi -= l * xj;
                }
            }
        }
        for (j, col) in self.a.chunks_exact(k).enumerate().rev() {
            let (head, tail) = x.split_at_mut(j);
            tail[0] *= self.inv_diag[j];
            let xj = tail[0];
            if xj != 0.0 {
                for (xi, u) in head.iter_mut().zip(&col[..j]) {
                    *xi -= u * xj;
                }
            }
        }
        b[..k].copy_from_slice(x);
    }
}

/// Everything the step loop writes, allocated once.
struct Work {
    /// Size of the implicit block (all but the quadratures).
    k: usize,
    jac: DMatrix<f64>,
    /// The affine piece `jac` was evaluated on (OdeSystem::affine_piece).
    jac_piece: Option<u64>,
    /// Whether `jac` was evaluated since W was last factorised.
    jac_fresh: bool,
    /// The implicit block of the Jacobian W was factorised with, and its h.
    jkk: DMatrix<f64>,
    lu_h: f64,
    /// The factors of W, valid when `lu_h` is not NaN.
    lu: Factors,
    /// Which components take part in error control (OdeSystem::error_controlled).
    controlled: Vec<bool>,
    /// Stage constant c, Newton iterate z and f(t, z).
    c: DVector<f64>,
    fz: DVector<f64>,
    delta_n: DVector<f64>,
    z1: DVector<f64>,
    f1: DVector<f64>,
    z2: DVector<f64>,
    f2: DVector<f64>,
    est: DVector<f64>,
    out: DVector<f64>,
}

impl Work {
    fn new(n: usize, k: usize, controlled: Vec<bool>) -> Self {
        let v = || DVector::zeros(n);
        Work {
            k,
            jac: DMatrix::zeros(n, n),
            jac_piece: None,
            jac_fresh: true,
            jkk: DMatrix::zeros(k, k),
            lu_h: f64::NAN,
            lu: Factors::new(k),
            controlled,
            c: v(),
            fz: v(),
            delta_n: v(),
            z1: v(),
            f1: v(),
            z2: v(),
            f2: v(),
            est: v(),
            out: v(),
        }
    }

    /// Factorises W = I - d h J_kk unless the factors of the same h and the
    /// same block are at hand.  Returns whether it factorised.
    fn factorise(&mut self, h: f64, t: f64) -> Result<bool, SolveError> {
        let k = self.k;
        if self.lu_h == h {
            // An unevaluated Jacobian is the one W was built from; a fresh one
            // may still be the same (piecewise-linear laws).
            let same_block = !self.jac_fresh || self.jac.view((0, 0), (k, k)).iter().zip(self.jkk.as_slice()).all(|(a, b)| a == b);
            self.jac_fresh = false;
            if same_block {
                return Ok(false);
            }
        }
        self.jac_fresh = false;
        self.jkk.copy_from(&self.jac.view((0, 0), (k, k)));
        if !self.lu.factorise(&self.jkk, D * h) {
            self.lu_h = f64::NAN;
            return Err(SolveError::Singular { t_s: t, h_s: h });
        }
        self.lu_h = h;
        Ok(true)
    }
}

/// Integrates `sys` from (t0, x0) and returns the states at `t_out`.
pub fn solve<S: OdeSystem>(sys: &S, t0: f64, x0: &DVector<f64>, t_out: &[f64], tol: &Tolerances) -> Result<Solution, SolveError> {
    check_times(t0, t_out)?;
    let n = sys.dim();
    if x0.len() != n {
        return Err(SolveError::Invalid(format!("initial state has {} components, the system {n}", x0.len())));
    }
    let k = n - sys.quadratures().min(n);
    let mut stats = SolverStats::default();
    let mut out_t = Vec::with_capacity(t_out.len());
    let mut out_x = Vec::with_capacity(t_out.len());
    let mut step_sizes = Vec::new();
    let t_end = t_out.last().copied().unwrap_or(t0);
    let mut wk = Work::new(n, k, error_mask(sys));

    let mut t = t0;
    let mut x = x0.clone();
    let mut f0 = DVector::zeros(n);
    sys.rhs(t, &x, &mut f0);
    stats.rhs_evaluations += 1;
    let mut next_out = 0;
    while next_out < t_out.len() && t_out[next_out] <= t {
        out_t.push(t_out[next_out]);
        out_x.push(x.clone());
        next_out += 1;
    }
    let mut h = initial_step(&x, &f0, tol, t_end - t0);

    while t < t_end {
        if stats.steps >= tol.max_steps {
            return Err(SolveError::TooManySteps { t_s: t, max_steps: tol.max_steps });
        }
        h = h.min(tol.h_max_s);
        // Land exactly on the end, and do not leave a sliver for a last step.
        if t + 1.1 * h >= t_end {
            h = t_end - t;
        }
        // Likewise on the excitation's kinks (the samples of a record): a
        // step across one would be rejected, since the error estimate
        // assumes a smooth f.  The interval to the next kink is split into
        // equal steps no longer than h, so that on a record sampled every dt
        // the step is dt / m for whole stretches and W is reused.
        let mut landing = None;
        if let Some(tb) = sys.next_breakpoint(t).filter(|tb| *tb < t_end && *tb > t) {
            let interval = tb - t;
            // (The 1e-9 keeps an h of exactly interval / m from rounding up to m + 1.)
            let m = (interval / h * (1.0 - 1e-9)).ceil().max(1.0);
            h = interval / m;
            // The same step as the factorised W up to the rounding of tb - t.
            if (h - wk.lu_h).abs() <= 1e-9 * h {
                h = wk.lu_h;
            }
            if m == 1.0 {
                landing = Some(tb);
            }
        }
        // On a piecewise-affine system the implicit block of J is the same
        // on the whole piece: evaluate it only when the piece changes.
        let piece = sys.affine_piece(&x);
        if piece.is_none() || piece != wk.jac_piece {
            sys.jacobian(t, &x, &mut wk.jac);
            stats.jacobian_evaluations += 1;
            wk.jac_piece = piece;
            wk.jac_fresh = true;
        }
        loop {
            if h < tol.h_min_s {
                return Err(SolveError::StepTooSmall { t_s: t, h_s: h, state_norm: x.norm() });
            }
            if wk.factorise(h, t)? {
                stats.lu_factorisations += 1;
            }

            // Stage 1 (trapezoidal rule): z1 = x + d h (f0 + f(t + gamma h, z1)).
            for (((c, z), x), f0) in wk.c.as_mut_slice().iter_mut().zip(wk.z1.as_mut_slice()).zip(x.as_slice()).zip(f0.as_slice()) {
                *c = x + D * h * f0;
                *z = x + GAMMA * h * f0;
            }
            if !stage(sys, &mut wk, Stage::One, t + GAMMA * h, h, &x, tol, &mut stats) {
                stats.newton_failures += 1;
                h *= 0.25;
                continue;
            }
            // Stage 2 (BDF2): z2 = x + h (w f0 + w f1 + d f(t + h, z2)).
            for ((((c, z), x), f0), f1) in wk.c.as_mut_slice().iter_mut().zip(wk.z2.as_mut_slice()).zip(x.as_slice()).zip(f0.as_slice()).zip(wk.f1.as_slice()) {
                *c = x + W * h * (f0 + f1);
                *z = x + h * (W * f0 + (W + D) * f1);
            }
            if !stage(sys, &mut wk, Stage::Two, t + h, h, &x, tol, &mut stats) {
                stats.newton_failures += 1;
                h *= 0.25;
                continue;
            }

            for (((e, f0), f1), f2) in wk.est.as_mut_slice().iter_mut().zip(f0.as_slice()).zip(wk.f1.as_slice()).zip(wk.f2.as_slice()) {
                *e = h * (E0 * f0 + E1 * f1 + E2 * f2);
            }
            // Filter the implicit block through W^-1 (the quadratures keep the raw estimate).
            wk.lu.solve(&mut wk.est.as_mut_slice()[..k]);
            let err = error_norm(&wk.controlled, &wk.est, &x, &wk.z2, tol);
            if !err.is_finite() || wk.z2.as_slice().iter().any(|v| !v.is_finite()) {
                h *= 0.25;
                stats.rejected_steps += 1;
                if h < tol.h_min_s {
                    return Err(SolveError::NonFinite { t_s: t, h_s: h });
                }
                continue;
            }
            if err > 1.0 {
                stats.rejected_steps += 1;
                h *= (0.9 * err.powf(-1.0 / 3.0)).clamp(0.2, 0.9);
                continue;
            }

            // Accepted: emit outputs inside (t, t + h] by Hermite interpolation.
            let t1 = match landing {
                Some(tb) if t + h >= tb - 1e-12 * h.max(tb.abs()) => tb,
                _ => t + h,
            };
            while next_out < t_out.len() && t_out[next_out] <= t1 {
                hermite_into(t, &x, &f0, t1, &wk.z2, &wk.f2, t_out[next_out], &mut wk.out);
                out_t.push(t_out[next_out]);
                out_x.push(wk.out.clone());
                next_out += 1;
            }
            stats.steps += 1;
            step_sizes.push(h);
            t = t1;
            std::mem::swap(&mut x, &mut wk.z2);
            std::mem::swap(&mut f0, &mut wk.f2);
            let factor = if err == 0.0 { 5.0 } else { (0.9 * err.powf(-1.0 / 3.0)).clamp(0.2, 5.0) };
            if !(HOLD_SHRINK..HOLD_GROWTH).contains(&factor) {
                h *= factor;
            }
            break;
        }
    }
    while next_out < t_out.len() {
        out_t.push(t_out[next_out]);
        out_x.push(x.clone());
        next_out += 1;
    }
    Ok(Solution { t: out_t, x: out_x, stats, step_sizes })
}

#[derive(Clone, Copy)]
enum Stage {
    One,
    Two,
}

/// Solves z = c + d h f(t, z) by simplified Newton with the shared W on the
/// implicit block, starting from the guess in `wk.z1` or `wk.z2`; the
/// quadratures follow explicitly from the converged stage.  On success the
/// stage's z and f(t, z) are in (`z1`, `f1`) or (`z2`, `f2`); f on the
/// implicit block comes from the stage equation, (z - c) / (d h), which
/// saves an evaluation (Hosea & Shampine 1996, Section 3).
#[allow(clippy::too_many_arguments)]
fn stage<S: OdeSystem>(sys: &S, wk: &mut Work, which: Stage, t: f64, h: f64, x_ref: &DVector<f64>, tol: &Tolerances, stats: &mut SolverStats) -> bool {
    let Work { k, jac_piece, lu, controlled, c, fz, delta_n, z1, f1, z2, f2, .. } = wk;
    let (z, f) = match which {
        Stage::One => (z1, f1),
        Stage::Two => (z2, f2),
    };
    let k = *k;
    let n = z.len();
    let dh = D * h;
    let mut prev_norm = f64::INFINITY;
    // The Jacobian (and W) belong to the piece of the step's start; a first
    // Newton step that starts and ends on that piece solves the affine stage
    // equation exactly, so it needs no second iteration to confirm it.
    let piece = *jac_piece;
    let start_on_piece = piece.is_some() && sys.affine_piece(z) == piece;
    for iter in 0..MAX_NEWTON {
        sys.state_rates(t, z, fz);
        stats.rhs_evaluations += 1;
        stats.newton_iterations += 1;
        // delta = W^-1 (c + d h f(z) - z) on the implicit block.
        for (((d, c), f), z) in delta_n.as_mut_slice()[..k].iter_mut().zip(&c.as_slice()[..k]).zip(&fz.as_slice()[..k]).zip(&z.as_slice()[..k]) {
            *d = c + dh * f - z;
        }
        lu.solve(&mut delta_n.as_mut_slice()[..k]);
        for (z, d) in z.as_mut_slice()[..k].iter_mut().zip(&delta_n.as_slice()[..k]) {
            *z += d;
        }
        // A non-finite exact step is caught with the step's error estimate.
        let exact = iter == 0 && start_on_piece && sys.affine_piece(z) == piece;
        if !exact {
            let norm = error_norm(controlled, delta_n, x_ref, z, tol);
            if !norm.is_finite() {
                return false;
            }
            let rate = if iter == 0 { 0.0 } else { norm / prev_norm };
            if rate >= 1.0 {
                return false; // diverging
            }
            let converged = if iter == 0 { norm <= 1e-3 } else { rate / (1.0 - rate) * norm <= KAPPA };
            if !(converged || norm <= 1e-10) {
                prev_norm = norm;
                continue;
            }
        }
        for ((f, z), c) in f.as_mut_slice()[..k].iter_mut().zip(&z.as_slice()[..k]).zip(&c.as_slice()[..k]) {
            *f = (z - c) / dh;
        }
        if k < n {
            // Counted with the RHS evaluations: it is the quadratures' part of f.
            sys.quadrature_rates(t, z, fz);
            stats.rhs_evaluations += 1;
            let (f, z, c, fz) = (&mut f.as_mut_slice()[k..], &mut z.as_mut_slice()[k..], &c.as_slice()[k..], &fz.as_slice()[k..]);
            for (((f, z), c), fz) in f.iter_mut().zip(z.iter_mut()).zip(c).zip(fz) {
                *z = c + dh * fz;
                *f = *fz;
            }
        }
        return true;
    }
    false
}

/// Cubic Hermite interpolation on [t0, t1] into `out`.
#[allow(clippy::too_many_arguments)]
fn hermite_into(t0: f64, x0: &DVector<f64>, f0: &DVector<f64>, t1: f64, x1: &DVector<f64>, f1: &DVector<f64>, t: f64, out: &mut DVector<f64>) {
    let h = t1 - t0;
    if h == 0.0 {
        out.copy_from(x1);
        return;
    }
    let s = (t - t0) / h;
    let h00 = 2.0 * s.powi(3) - 3.0 * s * s + 1.0;
    let h10 = (s.powi(3) - 2.0 * s * s + s) * h;
    let h01 = -2.0 * s.powi(3) + 3.0 * s * s;
    let h11 = (s.powi(3) - s * s) * h;
    for i in 0..out.len() {
        out[i] = x0[i] * h00 + f0[i] * h10 + x1[i] * h01 + f1[i] * h11;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_solve_like_nalgebra_with_pivoting() {
        // Blocks whose first pivot is small, so that rows must be swapped;
        // sizes on both sides of small::MAX, so that both the
        // product with W^-1 and the substitutions are checked.
        for k in [6, small::MAX, small::MAX + 1, 23] {
            let j = DMatrix::from_fn(k, k, |r, c| ((r * 7 + c * 3) % 11) as f64 - 5.0 + if r == c { 0.3 } else { 0.0 });
            let dh = 0.7;
            let mut f = Factors::new(k);
            assert_eq!(f.inv.is_empty(), k > small::MAX);
            assert!(f.factorise(&j, dh));
            let w = DMatrix::identity(k, k) - &j * dh;
            let b = DVector::from_fn(k, |i, _| (i as f64 * 1.3).sin());
            let expected = w.clone().lu().solve(&b).unwrap();
            let mut x = b.clone();
            f.solve(x.as_mut_slice());
            let scale = expected.amax();
            assert!((&x - &expected).amax() < 1e-12 * scale, "k = {k}: {x} vs {expected}");
            assert!((&w * &x - &b).amax() < 1e-11 * scale, "k = {k}");
        }
    }

    #[test]
    fn singular_w_is_reported() {
        // I - dh J = 0 for J = I / dh.
        let j = DMatrix::identity(3, 3) * 2.0;
        assert!(!Factors::new(3).factorise(&j, 0.5));
    }
}
