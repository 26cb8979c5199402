//! The paper's integrator as Matlab documents it: `ode23tb` emulated.
//!
//! The paper (Section 2) solved Eq. (6) with Matlab's ode23tb and printed no
//! tolerance, so its Table 2 may carry that integrator's error at Matlab's
//! defaults. [`crate::trbdf2`] is the same formula tuned for this project
//! (an RMS error norm over a mask, steps ended at the record's samples, an
//! analytic Jacobian); this module is the formula run the way a Matlab user
//! runs ode23tb, so that its error can be measured.
//!
//! What is taken from documents, and where:
//! - the formula: TR-BDF2, "an implicit Runge-Kutta formula with a
//!   trapezoidal rule step as its first stage and a backward differentiation
//!   formula of order two as its second stage", both stages with one
//!   iteration matrix (Matlab's ode23tb reference page; Hosea & Shampine
//!   1996, "Analysis and implementation of TR-BDF2", Appl. Numer. Math. 20,
//!   Eqs. 2.1-2.3, gamma = 2 - sqrt 2);
//! - the local error estimate from the embedded third-order formula, filtered
//!   by the iteration matrix (Hosea & Shampine 1996, Section 4), and the step
//!   size as h (RelTol / err)^(1/3) for a method of error order 3;
//! - the error test on every component, |e(i)| <= max(RelTol |y(i)|,
//!   AbsTol(i)) (Matlab's odeset reference page, "Error Tolerances", with
//!   NormControl off): an infinity norm of e / max(|y|, AbsTol / RelTol);
//! - the defaults RelTol 1e-3, AbsTol 1e-6, MaxStep 0.1 |tf - t0| (odeset);
//! - the Jacobian by finite differences when none is given (odeset,
//!   "Jacobian"; `numjac`), formed only when the Newton iteration fails
//!   with a stale one, and the iteration matrix refactored when h changes
//!   (Shampine & Reichelt 1997, "The MATLAB ODE Suite", Section 3 on the
//!   stiff solvers);
//! - output at every point of a tspan of more than two points by the
//!   solver's interpolant, Refine then ignored (odeset, "Refine").
//!
//! Where the documents are silent the choice is written beside its constant
//! (the `Reading`s below): each is a reading of how Matlab behaves, not a
//! fact about it, and is reported as such. The right-hand side is called
//! as Matlab would call it: no breakpoint, piece or forcing structure of the
//! [`OdeSystem`] is used, only `rhs` (a sampled record is then interpolated
//! linearly inside it, as `interp1` would).

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::fixed_size;
use crate::system::{OdeSystem, Progress, SolveError, SolverStats, Steps, check_times, hermite_into};

const GAMMA: f64 = 2.0 - std::f64::consts::SQRT_2;
const D: f64 = GAMMA / 2.0;
/// Error weights of the embedded pair (Hosea & Shampine 1996, Eq. 2.6), as
/// in [`crate::trbdf2`].
const E0: f64 = (std::f64::consts::SQRT_2 - 1.0) / 3.0;
const E1: f64 = -1.0 / 3.0;
const E2: f64 = 2.0 * D / 3.0;
/// BDF2 stage: y1 = B_G y_gamma - B_0 y_n + d h f1 (Hosea & Shampine 1996, Eq. 2.2).
const B_G: f64 = 1.0 / (GAMMA * (2.0 - GAMMA));
const B_0: f64 = (1.0 - GAMMA) * (1.0 - GAMMA) / (GAMMA * (2.0 - GAMMA));

/// Reading: the step controller's growth bound, 5, after an accepted step
/// (the value the MATLAB ODE Suite paper gives for its one-step codes; not
/// stated for ode23tb). Its safety factor is [`Undocumented::safety`].
const MAX_GROWTH: f64 = 5.0;
/// Reading: after a rejected step h shrinks by at most 10 (first failure)
/// and by half on each further consecutive failure.
const MIN_SHRINK: f64 = 0.1;
/// Reading: a Newton failure with a current Jacobian cuts h to 0.3 h.
const NEWTON_SHRINK: f64 = 0.3;
/// Reading: at most 4 simplified-Newton iterations per stage; a stage is
/// converged when the correction is at round-off, or from the second
/// iteration on when the estimated remaining error, rate / (1 - rate) times
/// the last correction in the weighted norm, is below
/// [`Undocumented::newton_kappa`] RelTol; it is abandoned when the rate
/// exceeds 0.9 (the form of the test of Shampine & Reichelt 1997 for
/// ode15s, taken for ode23tb, whose own is not documented).
const MAX_NEWTON: usize = 4;

/// Two constants no document gives for ode23tb, kept as options so that
/// their weight on a result can be measured: a loose integrator's peaks on
/// a stick-slip problem move with any such detail.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Undocumented {
    /// The step controller's safety factor (default 0.8, the MATLAB ODE
    /// Suite paper's for its one-step codes).
    pub safety: f64,
    /// The Newton iteration's stopping fraction of RelTol (default 0.33).
    pub newton_kappa: f64,
}

impl Default for Undocumented {
    fn default() -> Self {
        Undocumented { safety: 0.8, newton_kappa: 0.33 }
    }
}

/// What a user sets in `odeset` for ode23tb; [`Options::default`] is
/// Matlab's defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Options {
    /// RelTol (default 1e-3).
    pub rel_tol: f64,
    /// AbsTol, in the components' units (default 1e-6).
    pub abs_tol: f64,
    /// MaxStep, s (None: 0.1 |tf - t0|, the default).
    pub max_step_s: Option<f64>,
    /// InitialStep, s (None: from the slope at t0, the default).
    pub initial_step_s: Option<f64>,
    /// Steps after which the solve gives up (ours: bounds the work).
    pub max_steps: usize,
    /// The constants no document gives.
    pub undocumented: Undocumented,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            rel_tol: 1e-3,
            abs_tol: 1e-6,
            max_step_s: None,
            initial_step_s: None,
            max_steps: 5_000_000,
            undocumented: Undocumented::default(),
        }
    }
}

impl Options {
    /// Matlab's defaults with RelTol `rel_tol` (AbsTol scaled alike, so that
    /// the threshold AbsTol / RelTol stays Matlab's 1e-3).
    pub fn at_rel_tol(rel_tol: f64) -> Self {
        Options { rel_tol, abs_tol: 1e-3 * rel_tol, ..Options::default() }
    }

    fn check(&self) -> Result<(), SolveError> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(self.rel_tol) || !positive(self.abs_tol) {
            return Err(SolveError::Invalid(format!(
                "RelTol ({}) and AbsTol ({}) must be positive and finite",
                self.rel_tol, self.abs_tol
            )));
        }
        // odeset warns and raises RelTol below 100 eps; we refuse instead.
        let u = &self.undocumented;
        if !(u.safety > 0.0 && u.safety <= 1.0 && u.newton_kappa > 0.0 && u.newton_kappa <= 1.0) {
            return Err(SolveError::Invalid(format!("{u:?}: both constants must lie in (0, 1]")));
        }
        if self.rel_tol < 100.0 * f64::EPSILON {
            return Err(SolveError::Invalid(format!("RelTol {} is below 100 eps", self.rel_tol)));
        }
        for (name, v) in [("MaxStep", self.max_step_s), ("InitialStep", self.initial_step_s)] {
            if v.is_some_and(|v| !positive(v)) {
                return Err(SolveError::Invalid(format!("{name} must be positive and finite")));
            }
        }
        Ok(())
    }
}

/// The iteration matrix W = I - d h J, factorised for one h: its inverse by
/// the fixed-size kernels when it is small (the equations of motion of a
/// frame of a few storeys), LU factors otherwise. When the Jacobian's first
/// n rows are exactly [0 I 0] (u' = v: the differences give them to the
/// bit), W is solved through its Schur complement on the trailing rows,
/// I - dh J_zz - (dh)^2 [J_zu 0]: the same solution to round-off, on a
/// matrix of half the size.
enum Iteration {
    Inverse {
        k: usize,
        inv: Vec<f64>,
        mul: fixed_size::MulInPlace,
    },
    /// `jzu`: dh J_zu, column-major k x n.
    Schur {
        n: usize,
        dh: f64,
        inv: Vec<f64>,
        mul: fixed_size::MulInPlace,
        jzu: Vec<f64>,
        scratch: Vec<f64>,
    },
    Lu(nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>),
}

impl Iteration {
    /// W for `jac` and `h`, or None when W is singular; `n` is the
    /// system's declared second-order length (0: none).
    fn new(jac: &DMatrix<f64>, h: f64, n: usize) -> Option<Self> {
        let m = jac.nrows();
        let dh = D * h;
        let k = m - n;
        let second_order = n > 0
            && k <= fixed_size::MAX
            && (0..n).all(|i| (0..m).all(|j| jac[(i, j)] == if j == n + i { 1.0 } else { 0.0 }));
        if second_order {
            let mut jzu = vec![0.0; k * n];
            for c in 0..n {
                for r in 0..k {
                    jzu[c * k + r] = dh * jac[(n + r, c)];
                }
            }
            let mut s = vec![0.0; k * k];
            for c in 0..k {
                for r in 0..k {
                    let mut v = -dh * jac[(n + r, n + c)];
                    if c < n {
                        v -= dh * jzu[c * k + r];
                    }
                    if r == c {
                        v += 1.0;
                    }
                    s[c * k + r] = v;
                }
            }
            let mut inv = vec![0.0; k * k];
            return fixed_size::invert(k, &s, &mut inv).then(|| Iteration::Schur {
                n,
                dh,
                inv,
                mul: fixed_size::mul_in_place_for(k),
                jzu,
                scratch: vec![0.0; k],
            });
        }
        let w = DMatrix::identity(m, m) - jac * dh;
        if m <= fixed_size::MAX {
            let mut inv = vec![0.0; m * m];
            fixed_size::invert(m, w.as_slice(), &mut inv).then(|| Iteration::Inverse {
                k: m,
                inv,
                mul: fixed_size::mul_in_place_for(m),
            })
        } else {
            let lu = w.lu();
            lu.is_invertible().then_some(Iteration::Lu(lu))
        }
    }

    /// x <- W^-1 x.
    fn solve(&mut self, x: &mut DVector<f64>) {
        match self {
            Iteration::Inverse { k, inv, mul } => {
                debug_assert_eq!(x.len(), *k);
                mul(inv, x.as_mut_slice())
            }
            Iteration::Schur { n, dh, inv, mul, jzu, scratch } => {
                let (n, dh) = (*n, *dh);
                let x = x.as_mut_slice();
                let (u, z) = x.split_at_mut(n);
                // z-rows: S dz = r_z + dh J_zu r_u; then du = r_u + dh dz[..n].
                scratch.copy_from_slice(z);
                let k = scratch.len();
                for (col, ru) in jzu.chunks_exact(k).zip(u.iter()) {
                    for (s, j) in scratch.iter_mut().zip(col) {
                        *s += j * ru;
                    }
                }
                mul(inv, scratch);
                z.copy_from_slice(scratch);
                for (ui, zi) in u.iter_mut().zip(z.iter()) {
                    *ui += dh * zi;
                }
            }
            Iteration::Lu(lu) => {
                lu.solve_mut(x);
            }
        }
    }
}

/// The work vectors of one solve, set up once.
struct Work {
    f0: DVector<f64>,
    fg: DVector<f64>,
    f1: DVector<f64>,
    yg: DVector<f64>,
    y1: DVector<f64>,
    rhs: DVector<f64>,
    delta: DVector<f64>,
    out: DVector<f64>,
    c1: DVector<f64>,
    c2: DVector<f64>,
    wt: Vec<f64>,
    jac: DMatrix<f64>,
    stats: SolverStats,
}

/// Solves x' = f(t, x) from `x0` at `t0` as ode23tb would with `opts`,
/// handing the state at each of `t_out` (non-decreasing, from t0) to
/// `each` as (t, x): the first output at t0 is x0 itself.
///
/// Over a screen: one step loop as Matlab documents ode23tb (the error test, the step control, Newton and the Jacobian's reuse share the loop's state); split, each part would take most of that state by reference.
pub fn solve_each<S: OdeSystem + ?Sized>(
    sys: &S,
    t0: f64,
    x0: &DVector<f64>,
    t_out: &[f64],
    opts: &Options,
    progress: Progress,
    each: &mut dyn FnMut(f64, &[f64]),
) -> Result<Steps, SolveError> {
    opts.check()?;
    check_times(t0, t_out)?;
    let m = sys.dim();
    if x0.len() != m {
        return Err(SolveError::Invalid(format!("initial state has {} components, the system {m}", x0.len())));
    }
    let Some(&tf) = t_out.last() else { return Ok(Steps::default()) };
    let mut next = 0;
    while next < t_out.len() && t_out[next] <= t0 {
        each(t_out[next], x0.as_slice());
        next += 1;
    }
    let span = tf - t0;
    if span <= 0.0 {
        return Ok(Steps::default());
    }
    let thresh = opts.abs_tol / opts.rel_tol;
    let h_max = opts.max_step_s.unwrap_or(0.1 * span).min(span);
    let zeros = || DVector::zeros(m);
    let mut w = Work {
        f0: zeros(),
        fg: zeros(),
        f1: zeros(),
        yg: zeros(),
        y1: zeros(),
        rhs: zeros(),
        delta: zeros(),
        out: zeros(),
        c1: zeros(),
        c2: zeros(),
        wt: vec![0.0; m],
        jac: DMatrix::zeros(m, m),
        stats: SolverStats::default(),
    };
    let mut steps = Steps::default();
    let (mut t, mut y) = (t0, x0.clone());
    sys.rhs(t, &y, &mut w.f0);
    w.stats.rhs_evaluations += 1;
    if !finite(&w.f0) {
        return Err(SolveError::NonFinite { t_s: t, h_s: 0.0 });
    }
    let mut h = match opts.initial_step_s {
        Some(h0) => h0.min(h_max),
        None => initial_step(&y, &w.f0, thresh, opts.rel_tol, opts.undocumented.safety, h_max),
    };
    numjac(sys, t, &y, opts.abs_tol, &mut w);
    let mut j_current = true;
    let mut factored: Option<(f64, Iteration)> = None;
    let mut failures = 0usize;
    while t < tf {
        // Reading: the smallest step is 16 eps |t| (as Matlab's codes print it
        // in their "unable to meet integration tolerances" warning).
        let h_min = 16.0 * f64::EPSILON * t.abs().max(f64::MIN_POSITIVE);
        h = h.min(h_max).max(h_min);
        // Reading: the last step is stretched to tf when within 10 % of it.
        if 1.1 * h >= tf - t {
            h = tf - t;
        }
        if w.stats.steps + w.stats.rejected_steps >= opts.max_steps {
            return Err(SolveError::TooManySteps { t_s: t, max_steps: opts.max_steps });
        }
        if factored.as_ref().is_none_or(|(hf, _)| *hf != h) {
            w.stats.lu_factorisations += 1;
            let it = Iteration::new(&w.jac, h, sys.second_order()).ok_or(SolveError::Singular { t_s: t, h_s: h })?;
            factored = Some((h, it));
        }
        let lu = &mut factored.as_mut().expect("factored above").1;
        for (s, v) in w.wt.iter_mut().zip(y.iter()) {
            *s = v.abs().max(thresh);
        }
        // Stage 1, the trapezoidal rule to t + gamma h; predictor: Euler.
        let tg = t + GAMMA * h;
        w.yg.copy_from(&y);
        w.yg.axpy(GAMMA * h, &w.f0, 1.0);
        // Constant part: y + d h f0.
        w.c1.copy_from(&y);
        w.c1.axpy(D * h, &w.f0, 1.0);
        let ok1 = newton(sys, tg, h, lu, opts.rel_tol, opts.undocumented.newton_kappa, &mut w, true);
        // Stage 2, BDF2 to t + h; predictor: extrapolation through y, y_gamma.
        let t1 = t + h;
        let ok2 = ok1 && {
            w.y1.copy_from(&y);
            w.y1.axpy(1.0 / GAMMA, &w.yg, 1.0);
            w.y1.axpy(-1.0 / GAMMA, &y, 1.0);
            w.c2.copy_from(&w.yg);
            w.c2.scale_mut(B_G);
            w.c2.axpy(-B_0, &y, 1.0);
            newton(sys, t1, h, lu, opts.rel_tol, opts.undocumented.newton_kappa, &mut w, false)
        };
        if !ok2 {
            w.stats.newton_failures += 1;
            if j_current {
                h *= NEWTON_SHRINK;
            } else {
                numjac(sys, t, &y, opts.abs_tol, &mut w);
                j_current = true;
                factored = None;
            }
            if h < h_min {
                return Err(SolveError::StepTooSmall { t_s: t, h_s: h, state_norm: y.norm() });
            }
            continue;
        }
        // The stage slopes from the stage equations (exact for converged
        // stages, and free: Hosea & Shampine 1996, Section 3).
        for i in 0..m {
            w.fg[i] = (w.yg[i] - w.c1[i]) / (D * h);
            w.f1[i] = (w.y1[i] - w.c2[i]) / (D * h);
        }
        // The embedded estimate, filtered by W^-1.
        for i in 0..m {
            w.delta[i] = h * (E0 * w.f0[i] + E1 * w.fg[i] + E2 * w.f1[i]);
        }
        lu.solve(&mut w.delta);
        let err = (0..m).map(|i| w.delta[i].abs() / y[i].abs().max(w.y1[i].abs()).max(thresh)).fold(0.0, f64::max);
        if !err.is_finite() || !finite(&w.y1) {
            return Err(SolveError::NonFinite { t_s: t, h_s: h });
        }
        if err > opts.rel_tol {
            w.stats.rejected_steps += 1;
            failures += 1;
            h *= if failures == 1 {
                (opts.undocumented.safety * (opts.rel_tol / err).cbrt()).max(MIN_SHRINK)
            } else {
                0.5
            };
            if h < h_min {
                return Err(SolveError::StepTooSmall { t_s: t, h_s: h, state_norm: y.norm() });
            }
            continue;
        }
        // Accepted: the outputs in (t, t1] by the cubic Hermite interpolant
        // (reading: ode23tb's own interpolant is not documented).
        w.stats.steps += 1;
        steps.step_sizes.push(h);
        while next < t_out.len() && t_out[next] <= t1 {
            let tq = t_out[next];
            if tq == t1 {
                each(tq, w.y1.as_slice());
            } else {
                hermite_into(t, &y, &w.f0, t1, &w.y1, &w.f1, tq, &mut w.out);
                each(tq, w.out.as_slice());
            }
            next += 1;
        }
        progress.reached(next, t_out.len());
        std::mem::swap(&mut y, &mut w.y1);
        std::mem::swap(&mut w.f0, &mut w.f1);
        t = if t1 >= tf { tf } else { t1 };
        j_current = false;
        let grow = if err > 0.0 {
            (opts.undocumented.safety * (opts.rel_tol / err).cbrt()).min(MAX_GROWTH)
        } else {
            MAX_GROWTH
        };
        if failures == 0 {
            h *= grow;
        }
        failures = 0;
    }
    while next < t_out.len() {
        each(t_out[next], y.as_slice());
        next += 1;
    }
    steps.stats = w.stats;
    Ok(steps)
}

/// Simplified Newton on z = c + d h f(t, z), from the predictor in
/// `w.yg` with c = `w.c1` (stage 1, `first`) or `w.y1` with c = `w.c2`
/// (stage 2); true when it converged.
#[allow(clippy::too_many_arguments)]
fn newton<S: OdeSystem + ?Sized>(
    sys: &S,
    t: f64,
    h: f64,
    lu: &mut Iteration,
    rel_tol: f64,
    kappa: f64,
    w: &mut Work,
    first: bool,
) -> bool {
    let mut prev = f64::INFINITY;
    let z = if first { &w.yg } else { &w.y1 };
    let round_off = 100.0 * f64::EPSILON * z.iter().zip(&w.wt).map(|(z, s)| z.abs() / s).fold(0.0, f64::max);
    for k in 0..MAX_NEWTON {
        let (z, c) = if first { (&w.yg, &w.c1) } else { (&w.y1, &w.c2) };
        sys.rhs(t, z, &mut w.rhs);
        w.stats.rhs_evaluations += 1;
        w.stats.newton_iterations += 1;
        // Residual c + d h f(z) - z, solved with W = I - d h J.
        for i in 0..z.len() {
            w.delta[i] = c[i] + D * h * w.rhs[i] - z[i];
        }
        lu.solve(&mut w.delta);
        let norm = w.delta.iter().zip(&w.wt).map(|(d, s)| d.abs() / s).fold(0.0, f64::max);
        if !norm.is_finite() {
            return false;
        }
        let z = if first { &mut w.yg } else { &mut w.y1 };
        *z += &w.delta;
        if norm <= round_off {
            return true;
        }
        if k > 0 {
            let rate = norm / prev;
            if rate > 0.9 {
                return false;
            }
            if rate / (1.0 - rate) * norm <= kappa * rel_tol {
                return true;
            }
        }
        prev = norm;
    }
    false
}

/// The Jacobian by forward differences into `w.jac`. Reading of `numjac`:
/// the increment of component j is sqrt(eps) max(|y_j|, AbsTol), AbsTol
/// standing for numjac's threshold of significance. f(t, y) is evaluated
/// afresh: the step's slope `w.f0` comes from the stage equation, and its
/// Newton residual over an increment of 1e-8 would swamp the differences.
fn numjac<S: OdeSystem + ?Sized>(sys: &S, t: f64, y: &DVector<f64>, abs_tol: f64, w: &mut Work) {
    let mut base = DVector::zeros(y.len());
    sys.rhs(t, y, &mut base);
    w.stats.rhs_evaluations += 1;
    let mut yd = y.clone();
    for j in 0..y.len() {
        let del = f64::EPSILON.sqrt() * y[j].abs().max(abs_tol);
        yd[j] = y[j] + del;
        let del = yd[j] - y[j];
        sys.rhs(t, &yd, &mut w.rhs);
        for i in 0..y.len() {
            w.jac[(i, j)] = (w.rhs[i] - base[i]) / del;
        }
        yd[j] = y[j];
    }
    w.stats.rhs_evaluations += y.len();
    w.stats.jacobian_evaluations += 1;
}

/// Reading of the documented "initial step from the slope at t0": h such
/// that the weighted slope moves the solution by 0.8 RelTol^(1/3) of its
/// weight, at most MaxStep (the rule the MATLAB ODE Suite paper gives for
/// its third-order codes).
fn initial_step(y: &DVector<f64>, f: &DVector<f64>, thresh: f64, rel_tol: f64, safety: f64, h_max: f64) -> f64 {
    let rh = y.iter().zip(f.iter()).map(|(y, f)| f.abs() / y.abs().max(thresh)).fold(0.0, f64::max)
        / (safety * rel_tol.cbrt());
    if h_max * rh > 1.0 { 1.0 / rh } else { h_max }
}

fn finite(v: &DVector<f64>) -> bool {
    v.iter().all(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problems::{DampedOscillator, Decay};

    fn run<S: OdeSystem>(sys: &S, x0: &[f64], t_out: &[f64], opts: &Options) -> (Vec<Vec<f64>>, Steps) {
        let mut out = Vec::new();
        let steps = solve_each(sys, 0.0, &DVector::from_column_slice(x0), t_out, opts, Progress::NONE, &mut |_, x| {
            out.push(x.to_vec())
        })
        .unwrap();
        (out, steps)
    }

    /// Many copies of one problem side by side, to tell an infinity norm
    /// from an RMS norm.
    struct Copies<S>(S, usize, usize);
    impl<S: OdeSystem> OdeSystem for Copies<S> {
        fn dim(&self) -> usize {
            self.0.dim() * self.1
        }
        fn rhs(&self, t: f64, x: &DVector<f64>, dx: &mut DVector<f64>) {
            let k = self.0.dim();
            for c in 0..self.1 {
                let xi = DVector::from_column_slice(&x.as_slice()[c * k..(c + 1) * k]);
                let mut di = DVector::zeros(k);
                self.0.rhs(t, &xi, &mut di);
                // Only the first `self.2` copies move; the others stay at zero.
                if c >= self.2 {
                    di.fill(0.0);
                }
                dx.as_mut_slice()[c * k..(c + 1) * k].copy_from_slice(di.as_slice());
            }
        }
        fn jacobian(&self, _t: f64, _x: &DVector<f64>, _j: &mut DMatrix<f64>) {
            unreachable!("ode23tb forms its Jacobian by differences")
        }
    }

    #[test]
    fn converges_to_the_exact_solution_as_rel_tol_falls() {
        let osc = DampedOscillator { wn_rad_s: 2.0 * std::f64::consts::PI, zeta: 0.05 };
        let t: Vec<f64> = (0..=400).map(|i| i as f64 * 0.01).collect();
        let mut last = f64::INFINITY;
        for rel_tol in [1e-3, 1e-4, 1e-5, 1e-6, 1e-7] {
            let (out, _) = run(&osc, &[1.0, 0.0], &t, &Options::at_rel_tol(rel_tol));
            let e = out.iter().zip(&t).map(|(x, t)| (x[0] - osc.exact(1.0, *t)[0]).abs()).fold(0.0, f64::max);
            assert!(e < 0.6 * last, "RelTol {rel_tol}: error {e:.3e} not below {last:.3e}");
            // A global error within a few hundred RelTol over 4 periods.
            assert!(e < 300.0 * rel_tol, "RelTol {rel_tol}: error {e:.3e}");
            last = e;
        }
    }

    #[test]
    fn the_error_test_is_on_every_component() {
        // With an infinity norm the zero copies change nothing; with an RMS
        // norm over 100 components the error would look ten times smaller.
        let osc = DampedOscillator { wn_rad_s: 2.0 * std::f64::consts::PI, zeta: 0.05 };
        let t = [0.0, 4.0];
        let (_, one) = run(&Copies(osc, 1, 1), &[1.0, 0.0], &t, &Options::default());
        let mut x0 = vec![0.0; 200];
        x0[0] = 1.0;
        let (_, many) = run(&Copies(osc, 100, 1), &x0, &t, &Options::default());
        assert_eq!(one.stats.steps, many.stats.steps);
        assert_eq!(one.stats.rejected_steps, many.stats.rejected_steps);
    }

    #[test]
    fn steps_never_exceed_a_tenth_of_the_span() {
        // x' = 0 has no error at all: only MaxStep bounds the step.
        let still = Decay { lambda_per_s: 0.0 };
        let (out, steps) = run(&still, &[1.0], &[0.0, 50.0], &Options::default());
        assert_eq!(steps.stats.steps, 10, "{:?}", steps.step_sizes);
        assert!(steps.step_sizes.iter().all(|h| *h <= 5.0 + 1e-12));
        // The stage slopes come from the stage equations: 1 to round-off.
        assert!(out.iter().all(|x| (x[0] - 1.0).abs() < 1e-12), "{out:?}");
        let (_, set) = run(&still, &[1.0], &[0.0, 50.0], &Options { max_step_s: Some(1.0), ..Options::default() });
        assert_eq!(set.stats.steps, 50);
    }

    #[test]
    fn a_stiff_decay_costs_no_stability_limit() {
        // L-stable: lambda 1e6 over 1 s in a few dozen steps, the answer ~0.
        let stiff = Decay { lambda_per_s: 1e6 };
        let (out, steps) = run(&stiff, &[1.0], &[0.0, 1.0], &Options::default());
        assert!(steps.stats.steps < 200, "{}", steps.stats);
        assert!(out[1][0].abs() < 1e-6, "{:?}", out[1]);
    }

    #[test]
    fn outputs_land_on_every_requested_time() {
        let osc = DampedOscillator { wn_rad_s: 3.0, zeta: 0.1 };
        let t: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.005).collect();
        let mut times = Vec::new();
        solve_each(
            &osc,
            0.0,
            &DVector::from_column_slice(&[1.0, 0.0]),
            &t,
            &Options::default(),
            Progress::NONE,
            &mut |t, _| times.push(t),
        )
        .unwrap();
        assert_eq!(times, t);
    }

    #[test]
    fn bad_options_are_refused() {
        let osc = DampedOscillator { wn_rad_s: 3.0, zeta: 0.1 };
        let x0 = DVector::from_column_slice(&[1.0, 0.0]);
        for opts in [
            Options { rel_tol: 0.0, ..Options::default() },
            Options { abs_tol: f64::NAN, ..Options::default() },
            Options { rel_tol: 1e-17, ..Options::default() },
            Options { max_step_s: Some(-1.0), ..Options::default() },
        ] {
            let r = solve_each(&osc, 0.0, &x0, &[0.0, 1.0], &opts, Progress::NONE, &mut |_, _| {});
            assert!(matches!(r, Err(SolveError::Invalid(_))), "{opts:?}: {r:?}");
        }
    }
}
