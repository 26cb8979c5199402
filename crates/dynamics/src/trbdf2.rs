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

use std::ops::AddAssign;

use nalgebra::{DMatrix, DVector};

use crate::ode::{check_times, error_norm, hermite, initial_step, OdeSystem, SolveError, Solution, SolverStats, Tolerances};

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

struct Newton {
    lu: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    /// Size of the implicit block (all but the quadratures).
    k: usize,
}

/// The factorised W = I - d h J of the implicit block, kept while neither h
/// nor that block of the Jacobian changes (it is piecewise constant for the
/// piecewise-linear bearing laws).
struct Cache {
    h: f64,
    jac: DMatrix<f64>,
    newton: Newton,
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
    let mut jac = DMatrix::zeros(n, n);
    let mut fz = DVector::zeros(n);
    let mut cache: Option<Cache> = None;

    while t < t_end {
        if stats.steps >= tol.max_steps {
            return Err(SolveError::TooManySteps { t_s: t, max_steps: tol.max_steps });
        }
        h = h.min(tol.h_max_s);
        // Land exactly on the end, and do not leave a sliver for a last step.
        if t + 1.1 * h >= t_end {
            h = t_end - t;
        }
        sys.jacobian(t, &x, &mut jac);
        stats.jacobian_evaluations += 1;
        let jkk = jac.view((0, 0), (k, k)).into_owned();
        loop {
            if h < tol.h_min_s {
                return Err(SolveError::StepTooSmall { t_s: t, h_s: h, state_norm: x.norm() });
            }
            let reuse = cache.as_ref().is_some_and(|c| c.h == h && c.jac == jkk);
            if !reuse {
                let lu = (DMatrix::identity(k, k) - &jkk * (D * h)).lu();
                stats.lu_factorisations += 1;
                if !lu.is_invertible() {
                    return Err(SolveError::Singular { t_s: t, h_s: h });
                }
                cache = Some(Cache { h, jac: jkk.clone(), newton: Newton { lu, k } });
            }
            let newton = &cache.as_ref().expect("set above").newton;

            // Stage 1 (trapezoidal rule): z1 = x + d h (f0 + f(t + gamma h, z1)).
            let c1 = &x + &f0 * (D * h);
            let guess1 = &x + &f0 * (GAMMA * h);
            let Some((_z1, f1)) = stage(sys, newton, t + GAMMA * h, h, &c1, guess1, &x, tol, &mut fz, &mut stats) else {
                stats.newton_failures += 1;
                h *= 0.25;
                continue;
            };
            // Stage 2 (BDF2): z2 = x + h (w f0 + w f1 + d f(t + h, z2)).
            let c2 = &x + (&f0 + &f1) * (W * h);
            let guess2 = &x + (&f0 * W + &f1 * (W + D)) * h;
            let Some((z2, f2)) = stage(sys, newton, t + h, h, &c2, guess2, &x, tol, &mut fz, &mut stats) else {
                stats.newton_failures += 1;
                h *= 0.25;
                continue;
            };

            let est = (&f0 * E0 + &f1 * E1 + &f2 * E2) * h;
            let mut filtered = est.clone();
            if let Some(e) = newton.lu.solve(&est.rows(0, k).into_owned()) {
                filtered.rows_mut(0, k).copy_from(&e);
            }
            let err = error_norm(sys, &filtered, &x, &z2, tol);
            if !err.is_finite() || z2.iter().any(|v| !v.is_finite()) {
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
            let t1 = t + h;
            while next_out < t_out.len() && t_out[next_out] <= t1 {
                out_t.push(t_out[next_out]);
                out_x.push(hermite(t, &x, &f0, t1, &z2, &f2, t_out[next_out]));
                next_out += 1;
            }
            stats.steps += 1;
            step_sizes.push(h);
            t = t1;
            x = z2;
            f0 = f2;
            let factor = if err == 0.0 { 5.0 } else { (0.9 * err.powf(-1.0 / 3.0)).clamp(0.2, 5.0) };
            if !(1.0..HOLD_GROWTH).contains(&factor) {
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

/// Solves z = c + d h f(t, z) by simplified Newton with the shared W on the
/// implicit block; the quadratures follow explicitly from the converged
/// stage.  Returns the stage value and f(t, z) (from the stage equation on
/// the implicit block, evaluated for the quadratures).
#[allow(clippy::too_many_arguments)]
fn stage<S: OdeSystem>(
    sys: &S,
    newton: &Newton,
    t: f64,
    h: f64,
    c: &DVector<f64>,
    mut z: DVector<f64>,
    x_ref: &DVector<f64>,
    tol: &Tolerances,
    fz: &mut DVector<f64>,
    stats: &mut SolverStats,
) -> Option<(DVector<f64>, DVector<f64>)> {
    let k = newton.k;
    let n = z.len();
    let mut prev_norm = f64::INFINITY;
    for iter in 0..MAX_NEWTON {
        sys.rhs(t, &z, fz);
        stats.rhs_evaluations += 1;
        stats.newton_iterations += 1;
        let residual = z.rows(0, k) - c.rows(0, k) - fz.rows(0, k) * (D * h);
        let delta = newton.lu.solve(&(-residual))?;
        z.rows_mut(0, k).add_assign(&delta);
        let mut full = DVector::zeros(n);
        full.rows_mut(0, k).copy_from(&delta);
        let norm = error_norm(sys, &full, x_ref, &z, tol);
        if !norm.is_finite() {
            return None;
        }
        let rate = if iter == 0 { 0.0 } else { norm / prev_norm };
        if rate >= 1.0 {
            return None; // diverging
        }
        let converged = if iter == 0 { norm <= 1e-3 } else { rate / (1.0 - rate) * norm <= KAPPA };
        if converged || norm <= 1e-10 {
            let mut f = (&z - c) / (D * h);
            if k < n {
                sys.rhs(t, &z, fz);
                stats.rhs_evaluations += 1;
                for i in k..n {
                    z[i] = c[i] + D * h * fz[i];
                    f[i] = fz[i];
                }
            }
            return Some((z, f));
        }
        prev_norm = norm;
    }
    None
}
