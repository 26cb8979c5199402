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
//! in a `Work` set up once per solve, and the factors of W are kept while
//! neither h nor the implicit block of the Jacobian changes.  What the
//! system declares shortens the work (see `OdeSystem`): quadratures are
//! integrated outside the Newton system; a second-order system solves with
//! the Schur complement of W's identity block (`Factors`); on a
//! piecewise-affine system the Jacobian is re-evaluated only when the piece
//! changes and both stages start at the step's start, where one Newton step
//! is exact and f is known.
//!
//! Over 800 lines: the method, its dense output and the machinery of its
//! two stages are one algorithm whose parts share the step loop's state;
//! its unit tests reach the private stage solver, so they stay beside it.

use nalgebra::{DMatrix, DVector};

use crate::fixed_size;
use crate::system::{
    ForcingChange, OdeSystem, Progress, Solution, SolveError, SolverStats, Tolerances, check_times, error_mask,
    error_norm, hermite_into, initial_step,
};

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

/// A factorised dense m x m matrix (W, or its Schur complement S):
/// LU factors with partial pivoting (Golub & Van Loan 2013, Algorithm
/// 3.4.1), column-major in one buffer.  Written out rather than taken from
/// nalgebra because the matrix is solved with three times per step:
/// nalgebra's generic dynamic-size LU and substitutions cost several times
/// these loops on the level models (callgrind, the Table 2 runs), and
/// allocate per factorisation.
///
/// The elimination and the substitutions go column by column
/// (x[j+1..] -= l_j x_j), not row by row as dot products: a dot product is
/// one chain of dependent additions, which the compiler may not reorder,
/// while the column updates are independent and vectorise.
///
/// Matrices of at most [`fixed_size::MAX`] rows keep their inverse instead,
/// formed by the fixed-size kernels of [`crate::small`] (see there why): on
/// the Fig. 11 problem the matrix is solved with about 30 times per
/// factorisation.
struct Dense {
    k: usize,
    /// Column-major: L below the diagonal (unit diagonal implied), U on and above.
    a: Vec<f64>,
    /// Row i of the factored matrix is row perm[i] of A.
    perm: Vec<usize>,
    inv_diag: Vec<f64>,
    /// A^-1, column-major, when k <= fixed_size::MAX (else empty), and its product.
    inv: Vec<f64>,
    mul_inv: Option<fixed_size::MulInPlace>,
    scratch: Vec<f64>,
}

impl Dense {
    fn new(k: usize) -> Self {
        let inv = if k <= fixed_size::MAX { vec![0.0; k * k] } else { Vec::new() };
        let mul_inv = (k <= fixed_size::MAX).then(|| fixed_size::mul_in_place_for(k));
        Dense {
            k,
            a: vec![0.0; k * k],
            perm: (0..k).collect(),
            inv_diag: vec![0.0; k],
            inv,
            mul_inv,
            scratch: vec![0.0; k],
        }
    }

    /// Factorises the matrix the caller wrote into `a` (column-major).
    /// Returns false when a pivot vanishes (the matrix is singular).
    fn factorise(&mut self) -> bool {
        let k = self.k;
        let a = &mut self.a;
        if !self.inv.is_empty() {
            return fixed_size::invert(k, a, &mut self.inv);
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

    /// b <- A^-1 b.
    fn solve(&mut self, b: &mut [f64]) {
        match self.mul_inv {
            Some(mul) => mul(&self.inv, &mut b[..self.k]),
            None => self.substitute(b),
        }
    }

    /// b <- A^-1 b by forward and back substitution with the factors.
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

/// W = I - d h J, ready to solve with.
///
/// When the system declares `second_order() = n` (x = [u, v, ...] with
/// u' = v, so J's first n rows are [0 I 0]), W is not factorised whole: with
/// J's trailing rows [P Q] (P on u, Q on the rest r = [v, ...]), W z = b
/// gives z_u = b_u + d h z_v and
///
/// ```text
/// S z_r = b_r + d h P b_u,   S = I - d h Q - (d h)^2 [P 0],
/// ```
///
/// so only S, of size k - n, is factorised.  This is the reduction that
/// gives Newmark-type integrators their effective stiffness
/// M + gamma h C + beta h^2 K (here S = M^-1 (M + d h C + (d h)^2 K) plus
/// the bearing's terms).  On the level models it halves the size of the factorised
/// matrix (11 -> 6) and nearly halves the work of a solve; on the all-DOF
/// model (99 -> 50) the factorisation costs an eighth.
struct Factors {
    /// Size of the implicit block.
    k: usize,
    /// n of `second_order()` (0: W is factorised whole).
    lead: usize,
    /// The factorised matrix: W, or S when `lead > 0`.
    dense: Dense,
    /// d h P, (k - lead) x lead, column-major, stored in a (k - lead)^2 buffer.
    p: Vec<f64>,
    dh: f64,
    /// The fixed-size reduced solve, when lead > 0 and k - lead <= fixed_size::MAX.
    reduced: Option<ReducedSolve>,
}

/// (lead, S^-1, d h P, d h, b): see [`reduced_solve_fixed`].
type ReducedSolve = fn(usize, &[f64], &[f64], f64, &mut [f64]);

fn pick_reduced<const M: usize>() -> ReducedSolve {
    reduced_solve_fixed::<M>
}

impl Factors {
    fn new(k: usize, lead: usize) -> Self {
        let m = k - lead;
        let p = if lead > 0 { vec![0.0; m * m] } else { Vec::new() };
        let reduced = (lead > 0 && m <= fixed_size::MAX).then(|| fixed_size::by_size!(m, pick_reduced()));
        Factors { k, lead, dense: Dense::new(m), p, dh: f64::NAN, reduced }
    }

    /// Factorises W = I - d h J from the column-major k x k block `j`.
    /// Returns false when W is singular.
    fn factorise(&mut self, j: &DMatrix<f64>, dh: f64) -> bool {
        let (k, lead) = (self.k, self.lead);
        let m = k - lead;
        self.dh = dh;
        let a = &mut self.dense.a;
        for c in 0..m {
            let column = &j.as_slice()[(lead + c) * k + lead..(lead + c + 1) * k];
            for (w, jv) in a[c * m..(c + 1) * m].iter_mut().zip(column) {
                *w = -dh * jv;
            }
            a[c * m + c] += 1.0;
        }
        for c in 0..lead {
            // The P block enters S through its first `lead` columns.
            let column = &j.as_slice()[c * k + lead..(c + 1) * k];
            for ((w, p), jv) in a[c * m..(c + 1) * m].iter_mut().zip(&mut self.p[c * m..(c + 1) * m]).zip(column) {
                *w -= dh * dh * jv;
                *p = dh * jv;
            }
        }
        self.dense.factorise()
    }

    /// b <- W^-1 b.
    fn solve(&mut self, b: &mut [f64]) {
        let (k, lead) = (self.k, self.lead);
        if lead == 0 {
            self.dense.solve(&mut b[..k]);
            return;
        }
        if let Some(reduced) = self.reduced {
            reduced(lead, &self.dense.inv, &self.p, self.dh, &mut b[..k]);
            return;
        }
        let m = k - lead;
        let (bu, br) = b[..k].split_at_mut(lead);
        for (column, u) in self.p.chunks_exact(m).zip(bu.iter()) {
            for (r, p) in br.iter_mut().zip(column) {
                *r += p * u;
            }
        }
        self.dense.solve(br);
        for (u, v) in bu.iter_mut().zip(br.iter()) {
            *u += self.dh * v;
        }
    }
}

/// [`Factors::solve`] with S^-1 of fixed size M: z_r = S^-1 (b_r + d h P
/// b_u), z_u = b_u + d h z_v, in registers.
fn reduced_solve_fixed<const M: usize>(lead: usize, inv_s: &[f64], p: &[f64], dh: f64, b: &mut [f64]) {
    let (bu, br) = b.split_at_mut(lead);
    let (inv_s, p, br) = (&inv_s[..M * M], &p[..M * M], &mut br[..M]);
    let mut r = [0.0f64; M];
    r.copy_from_slice(br);
    for (j, u) in bu.iter().enumerate().take(M) {
        for i in 0..M {
            r[i] += p[j * M + i] * u;
        }
    }
    let mut z = [0.0f64; M];
    for j in 0..M {
        for i in 0..M {
            z[i] += inv_s[j * M + i] * r[j];
        }
    }
    br.copy_from_slice(&z);
    for (u, v) in bu.iter_mut().zip(&z) {
        *u += dh * v;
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
    /// f evaluated at the step's start (t, x), and at x and a stage's time
    /// (see `start_rates`).
    fx: DVector<f64>,
    f_start: DVector<f64>,
    delta_n: DVector<f64>,
    z1: DVector<f64>,
    f1: DVector<f64>,
    z2: DVector<f64>,
    f2: DVector<f64>,
    est: DVector<f64>,
    out: DVector<f64>,
}

impl Work {
    fn new(n: usize, k: usize, lead: usize, controlled: Vec<bool>) -> Self {
        let v = || DVector::zeros(n);
        Work {
            k,
            jac: DMatrix::zeros(n, n),
            jac_piece: None,
            jac_fresh: true,
            jkk: DMatrix::zeros(k, k),
            lu_h: f64::NAN,
            lu: Factors::new(k, lead),
            controlled,
            c: v(),
            fz: v(),
            fx: v(),
            f_start: v(),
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
        // An unevaluated Jacobian is the one W was built from; a fresh one
        // may still be the same (piecewise-linear laws).
        let fresh = std::mem::replace(&mut self.jac_fresh, false);
        let same_block = !fresh || self.jac.view((0, 0), (k, k)).iter().zip(self.jkk.as_slice()).all(|(a, b)| a == b);
        if same_block && self.lu_h == h {
            return Ok(false);
        }
        if !same_block {
            self.jkk.copy_from(&self.jac.view((0, 0), (k, k)));
        }
        if !self.lu.factorise(&self.jkk, D * h) {
            self.lu_h = f64::NAN;
            return Err(SolveError::Singular { t_s: t, h_s: h });
        }
        self.lu_h = h;
        Ok(true)
    }
}

/// Integrates `sys` from (t0, x0) and returns the states at `t_out`.
///
/// One long function on purpose: the step loop's state (h, the stages,
/// the factorised matrix and the Jacobian's piece, the dense-output
/// cursor) lives in its locals, where the hot path reaches it without
/// indirection; the parts that stand alone (a stage's Newton solve, the
/// rates at a step's start, the factorisation) are their own functions.
///
/// Over a screen: one step loop of TR-BDF2 (the two stages, Newton, the error estimate, the step control and the output interpolation share the loop's state); split, each part would take most of that state by reference.
pub fn solve<S: OdeSystem>(
    sys: &S,
    t0: f64,
    x0: &DVector<f64>,
    t_out: &[f64],
    tol: &Tolerances,
    progress: Progress,
) -> Result<Solution, SolveError> {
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
    let lead = sys.second_order();
    if 2 * lead > k {
        return Err(SolveError::Invalid(format!(
            "second_order() = {lead} needs at least {} implicit components, the system has {k}",
            2 * lead
        )));
    }
    let mut wk = Work::new(n, k, lead, error_mask(sys));

    let mut t = t0;
    let mut x = x0.clone();
    let mut f0 = DVector::zeros(n);
    sys.rhs(t, &x, &mut f0);
    stats.rhs_evaluations += 1;
    // Whether f0 is f(t, x) to rounding (see the step loop).
    let mut f0_exact = true;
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
        // On a piecewise-affine system, one Newton step from any point of
        // the Jacobian's piece solves a stage exactly.  The step's start x
        // is such a point, and where t enters f additively f(t_stage, x) is
        // f0 plus the forcing's change: both stages then start at x and a
        // step that stays on its piece evaluates no f (the explicit
        // predictors would cost one evaluation per stage).
        let from_start = piece.is_some();
        if from_start {
            // f0 is the previous step's f2 = (z2 - c) / (d h).  After exact
            // stages that is f(x); after an iterated one it is off f(x) by
            // the Newton residual over d h, and a Newton step taken as exact
            // would carry that on from step to step (Table 2's peaks stopped
            // converging in rtol when f0 was used regardless): evaluate.
            if f0_exact {
                wk.fx.as_mut_slice()[..k].copy_from_slice(&f0.as_slice()[..k]);
            } else {
                sys.state_rates(t, &x, &mut wk.fx);
                stats.rhs_evaluations += 1;
            }
        }
        if piece.is_none() || piece != wk.jac_piece {
            sys.jacobian(t, &x, &mut wk.jac);
            stats.jacobian_evaluations += 1;
            if !second_order_rows(&wk.jac, lead) {
                return Err(SolveError::Invalid(format!(
                    "second_order() = {lead}, but the Jacobian's first {lead} rows are not [0 I 0] at t = {t} s"
                )));
            }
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
            let start = if from_start { start_rates(sys, t, t + GAMMA * h, &mut wk) } else { None };
            for (((c, z), x), f0) in
                wk.c.as_mut_slice().iter_mut().zip(wk.z1.as_mut_slice()).zip(x.as_slice()).zip(f0.as_slice())
            {
                *c = x + D * h * f0;
                *z = if start.is_some() { *x } else { x + GAMMA * h * f0 };
            }
            let Some(exact1) = stage(sys, &mut wk, Stage::One, t + GAMMA * h, h, &x, start, tol, &mut stats) else {
                stats.newton_failures += 1;
                h *= 0.25;
                continue;
            };
            // Stage 2 (BDF2): z2 = x + h (w f0 + w f1 + d f(t + h, z2)).
            let start = if from_start { start_rates(sys, t, t + h, &mut wk) } else { None };
            for ((((c, z), x), f0), f1) in
                wk.c.as_mut_slice()
                    .iter_mut()
                    .zip(wk.z2.as_mut_slice())
                    .zip(x.as_slice())
                    .zip(f0.as_slice())
                    .zip(wk.f1.as_slice())
            {
                *c = x + W * h * (f0 + f1);
                *z = if start.is_some() { *x } else { x + h * (W * f0 + (W + D) * f1) };
            }
            let Some(exact2) = stage(sys, &mut wk, Stage::Two, t + h, h, &x, start, tol, &mut stats) else {
                stats.newton_failures += 1;
                h *= 0.25;
                continue;
            };

            for (((e, f0), f1), f2) in
                wk.est.as_mut_slice().iter_mut().zip(f0.as_slice()).zip(wk.f1.as_slice()).zip(wk.f2.as_slice())
            {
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
                h *= (0.9 / err.cbrt()).clamp(0.2, 0.9);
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
            progress.reached(out_t.len(), t_out.len());
            std::mem::swap(&mut x, &mut wk.z2);
            std::mem::swap(&mut f0, &mut wk.f2);
            f0_exact = exact1 && exact2;
            // 0.9 err^(-1/3) falls in the hold band [HOLD_SHRINK, HOLD_GROWTH)
            // exactly when err lies in ((0.9 / HOLD_GROWTH)^3, (0.9 / HOLD_SHRINK)^3]:
            // most steps, which then need no cube root.
            let held = err <= (0.9 / HOLD_SHRINK).powi(3) && err > (0.9 / HOLD_GROWTH).powi(3);
            if !held {
                let factor = if err == 0.0 { 5.0 } else { (0.9 / err.cbrt()).clamp(0.2, 5.0) };
                if !(HOLD_SHRINK..HOLD_GROWTH).contains(&factor) {
                    h *= factor;
                }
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

/// Whether J's first `lead` rows are [0 I 0] (u' = v), as
/// `OdeSystem::second_order` promises.
fn second_order_rows(jac: &DMatrix<f64>, lead: usize) -> bool {
    (0..lead).all(|r| (0..jac.ncols()).all(|c| jac[(r, c)] == if c == lead + r { 1.0 } else { 0.0 }))
}

#[derive(Clone, Copy)]
enum Stage {
    One,
    Two,
}

/// Where f(t_stage, x) is known from `wk.fx` = f(t, x) (see
/// `OdeSystem::forcing_change`): `None` when it is not, else whether it is
/// `fx` itself (false) or `fx` plus the forcing's change, left in
/// `wk.f_start`.
fn start_rates<S: OdeSystem>(sys: &S, t: f64, t_stage: f64, wk: &mut Work) -> Option<bool> {
    match sys.forcing_change(t, t_stage, &mut wk.f_start) {
        ForcingChange::Unknown => None,
        ForcingChange::Unchanged => Some(false),
        ForcingChange::Changed => {
            for (f, fx) in wk.f_start.as_mut_slice()[..wk.k].iter_mut().zip(wk.fx.as_slice()) {
                *f += fx;
            }
            Some(true)
        }
    }
}

/// Solves z = c + d h f(t, z) by simplified Newton with the shared W on the
/// implicit block, starting from the guess in `wk.z1` or `wk.z2`; the
/// quadratures follow explicitly from the converged stage.  On success the
/// stage's z and f(t, z) are in (`z1`, `f1`) or (`z2`, `f2`); f on the
/// implicit block comes from the stage equation, (z - c) / (d h), which
/// saves an evaluation (Hosea & Shampine 1996, Section 3).
///
/// `start`: whether the iteration starts at the step's start x_ref, with f
/// there as `start_rates` says.  Returns `None` when Newton fails, else
/// whether the first step solved the affine stage equation exactly.
#[allow(clippy::too_many_arguments)]
fn stage<S: OdeSystem>(
    sys: &S,
    wk: &mut Work,
    which: Stage,
    t: f64,
    h: f64,
    x_ref: &DVector<f64>,
    start: Option<bool>,
    tol: &Tolerances,
    stats: &mut SolverStats,
) -> Option<bool> {
    let Work { k, jac_piece, lu, controlled, c, fz, fx, f_start, delta_n, z1, f1, z2, f2, .. } = wk;
    let f_ref = start.map(|changed| if changed { &*f_start } else { &*fx });
    let (z, f) = match which {
        Stage::One => (z1, f1),
        Stage::Two => (z2, f2),
    };
    let k = *k;
    let dh = D * h;
    let mut prev_norm = f64::INFINITY;
    // The Jacobian (and W) belong to the piece of the step's start; a first
    // Newton step that starts and ends on that piece solves the affine stage
    // equation exactly, so it needs no second iteration to confirm it.
    // With `start` the iteration starts at the step's start x_ref, where f
    // is known (see `solve`), and its first step needs no evaluation of f.
    let piece = *jac_piece;
    let start_on_piece = piece.is_some() && (f_ref.is_some() || sys.affine_piece(z) == piece);
    for iter in 0..MAX_NEWTON {
        stats.newton_iterations += 1;
        let f_now = match f_ref {
            Some(f) if iter == 0 => f,
            _ => {
                sys.state_rates(t, z, fz);
                stats.rhs_evaluations += 1;
                &*fz
            }
        };
        // delta = W^-1 (c + d h f(z) - z) on the implicit block.
        for (((d, c), f), z) in delta_n.as_mut_slice()[..k]
            .iter_mut()
            .zip(&c.as_slice()[..k])
            .zip(&f_now.as_slice()[..k])
            .zip(&z.as_slice()[..k])
        {
            *d = c + dh * f - z;
        }
        lu.solve(&mut delta_n.as_mut_slice()[..k]);
        for (z, d) in z.as_mut_slice()[..k].iter_mut().zip(&delta_n.as_slice()[..k]) {
            *z += d;
        }
        // A non-finite exact step is caught with the step's error estimate.
        let exact = iter == 0 && start_on_piece && sys.affine_piece(z) == piece;
        if !exact {
            // A first step from the step's start that left the piece did
            // the predictor's work: its increment is the whole stage's, not
            // a correction, so the convergence test starts after it (a rate
            // measured against it would declare convergence too early).
            let Some(it) = iter.checked_sub(usize::from(f_ref.is_some())) else {
                continue;
            };
            let norm = error_norm(controlled, delta_n, x_ref, z, tol);
            if !norm.is_finite() {
                return None;
            }
            let rate = if it == 0 { 0.0 } else { norm / prev_norm };
            if rate >= 1.0 {
                return None; // diverging
            }
            let converged = if it == 0 { norm <= 1e-3 } else { rate / (1.0 - rate) * norm <= KAPPA };
            if !(converged || norm <= 1e-10) {
                prev_norm = norm;
                continue;
            }
        }
        finish_stage(sys, t, dh, k, c, z, f, fz, stats);
        return Some(exact);
    }
    None
}

/// The converged stage's rates: f on the implicit block from the stage
/// equation, (z - c) / (d h), and the quadratures (past `k`) integrated
/// explicitly from the converged z.
#[allow(clippy::too_many_arguments)]
fn finish_stage<S: OdeSystem>(
    sys: &S,
    t: f64,
    dh: f64,
    k: usize,
    c: &DVector<f64>,
    z: &mut DVector<f64>,
    f: &mut DVector<f64>,
    fz: &mut DVector<f64>,
    stats: &mut SolverStats,
) {
    // A product with 1 / (d h) rather than k divisions (each several
    // times the latency of a product, on the step's critical path).
    let inv_dh = 1.0 / dh;
    for ((f, z), c) in f.as_mut_slice()[..k].iter_mut().zip(&z.as_slice()[..k]).zip(&c.as_slice()[..k]) {
        *f = (z - c) * inv_dh;
    }
    if k < z.len() {
        // Counted with the RHS evaluations: it is the quadratures' part of f.
        sys.quadrature_rates(t, z, fz);
        stats.rhs_evaluations += 1;
        let (f, z, c, fz) =
            (&mut f.as_mut_slice()[k..], &mut z.as_mut_slice()[k..], &c.as_slice()[k..], &fz.as_slice()[k..]);
        for (((f, z), c), fz) in f.iter_mut().zip(z.iter_mut()).zip(c).zip(fz) {
            *z = c + dh * fz;
            *f = *fz;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A k x k Jacobian whose first `lead` rows are [0 I 0], the rest
    /// dense, with a small first pivot so that rows must be swapped.
    fn jacobian(k: usize, lead: usize) -> DMatrix<f64> {
        DMatrix::from_fn(k, k, |r, c| {
            if r < lead {
                if c == lead + r { 1.0 } else { 0.0 }
            } else {
                ((r * 7 + c * 3) % 11) as f64 - 5.0 + if r == c { 0.3 } else { 0.0 }
            }
        })
    }

    #[test]
    fn factors_solve_like_nalgebra_with_pivoting() {
        // Whole and reduced (second-order) W, with factorised sizes on both
        // sides of fixed_size::MAX, so that the product with an inverse and the
        // substitutions are both checked.
        for (k, lead) in [
            (6, 0),
            (fixed_size::MAX, 0),
            (fixed_size::MAX + 1, 0),
            (23, 0),
            (11, 5),
            (7, 3),
            (6, 3),
            (99, 49),
            (2 * fixed_size::MAX + 3, fixed_size::MAX + 1),
        ] {
            let j = jacobian(k, lead);
            let dh = 0.7;
            let mut f = Factors::new(k, lead);
            assert_eq!(f.dense.inv.is_empty(), k - lead > fixed_size::MAX);
            assert!(f.factorise(&j, dh), "k = {k}, lead = {lead}");
            let w = DMatrix::identity(k, k) - &j * dh;
            let b = DVector::from_fn(k, |i, _| (i as f64 * 1.3).sin());
            let expected = w.clone().lu().solve(&b).unwrap();
            let mut x = b.clone();
            f.solve(x.as_mut_slice());
            let scale = expected.amax();
            assert!((&x - &expected).amax() < 1e-11 * scale, "k = {k}, lead = {lead}: {x} vs {expected}");
            assert!((&w * &x - &b).amax() < 1e-10 * scale, "k = {k}, lead = {lead}");
        }
    }

    #[test]
    fn second_order_rows_are_checked() {
        assert!(second_order_rows(&jacobian(11, 5), 5));
        let mut j = jacobian(11, 5);
        j[(2, 0)] = 1e-3;
        assert!(!second_order_rows(&j, 5));
    }

    #[test]
    fn singular_w_is_reported() {
        // I - dh J = 0 for J = I / dh.
        let j = DMatrix::identity(3, 3) * 2.0;
        assert!(!Factors::new(3, 0).factorise(&j, 0.5));
    }
}
