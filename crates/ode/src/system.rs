//! What an integrator needs from a problem ([`OdeSystem`]), what it reports
//! back ([`Solution`], [`SolverStats`]), and the errors it stops with.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// x' = f(t, x), with an analytic Jacobian.
pub trait OdeSystem {
    /// Number of components of x.
    fn dim(&self) -> usize;
    /// Writes f(t, x) into `dx`.
    fn rhs(&self, t: f64, x: &DVector<f64>, dx: &mut DVector<f64>);
    /// Writes df/dx at (t, x) into `jac`.
    fn jacobian(&self, t: f64, x: &DVector<f64>, jac: &mut DMatrix<f64>);
    /// Whether component `i` takes part in error control.  Quadratures that
    /// do not feed back into the dynamics (energy integrals) return false.
    fn error_controlled(&self, _i: usize) -> bool {
        true
    }
    /// How many trailing components are quadratures: f does not depend on
    /// them and they do not enter f.  Implicit methods then solve only for
    /// the others and integrate these explicitly from the stage values.
    fn quadratures(&self) -> usize {
        0
    }
    /// For f(t, x) = g(x) + q(t), where t enters additively (as a ground
    /// motion does): how f(t1, x) differs from f(t0, x), so that f at a new
    /// time is known without evaluating it.  On `Changed`, the leading
    /// `dim() - quadratures()` components of `dq` hold q(t1) - q(t0).
    /// `Unknown` (the default) is always safe.
    fn forcing_change(&self, _t0: f64, _t1: f64, _dq: &mut DVector<f64>) -> ForcingChange {
        ForcingChange::Unknown
    }
    /// For a second-order system in first-order form, x = [u, v, ...] with
    /// u' = v: the length n of u, so that f's first n components are
    /// x[n..2n] and J's first n rows are [0 I 0].  Implicit methods then
    /// solve with an iteration matrix of the trailing components only
    /// (see `trbdf2`).  0 (the default): no such structure.
    fn second_order(&self) -> usize {
        0
    }
    /// Writes the leading `dim() - quadratures()` components of f(t, x) into
    /// `dx` (the quadratures' rows may be left as they were, or used as
    /// scratch).  Implicit methods call it in their Newton iterations; the
    /// default evaluates the whole f.
    fn state_rates(&self, t: f64, x: &DVector<f64>, dx: &mut DVector<f64>) {
        self.rhs(t, x, dx);
    }
    /// Writes the trailing `quadratures()` components of f(t, x) into `dx`
    /// (the others may be overwritten).  Implicit methods call it once per
    /// converged stage; the default evaluates the whole f.
    fn quadrature_rates(&self, t: f64, x: &DVector<f64>, dx: &mut DVector<f64>) {
        self.rhs(t, x, dx);
    }
    /// For a piecewise-affine f: a key of the piece x lies on, equal for two
    /// states exactly when f(t, .) is the same affine function at both, so
    /// that the Jacobian's implicit block is the same too.  `None` (the
    /// default) when f is not known to be piecewise affine.  With a key, an
    /// implicit method reuses the Jacobian while the piece stays, and takes a
    /// Newton step that starts and ends on the Jacobian's piece as exact.
    fn affine_piece(&self, _x: &DVector<f64>) -> Option<u64> {
        None
    }
    /// The first time after `t` where f is not smooth in t (a sample of a
    /// sampled excitation); adaptive integrators end a step there instead
    /// of rejecting steps across it.  `None` (the default): f is smooth in t.
    fn next_breakpoint(&self, _t: f64) -> Option<f64> {
        None
    }
}

/// Where long work tells how far it has come, `(done, total)`: a solver
/// after each step (outputs emitted, outputs asked), a study after each
/// run, a propagation after each sample (from its worker threads, so the
/// callee is `Sync`). It never changes a result; a progress line reads it.
/// [`Progress::NONE`] tells no one.
#[derive(Clone, Copy)]
pub struct Progress<'a>(Option<&'a (dyn Fn(usize, usize) + Sync)>);

impl<'a> Progress<'a> {
    /// Tells no one.
    pub const NONE: Progress<'static> = Progress(None);

    /// Tells `f(done, total)`.
    pub fn to(f: &'a (dyn Fn(usize, usize) + Sync)) -> Self {
        Progress(Some(f))
    }

    /// `done` of `total` are done.
    #[inline]
    pub fn reached(&self, done: usize, total: usize) {
        if let Some(f) = self.0 {
            f(done, total);
        }
    }
}

/// The answer of [`OdeSystem::forcing_change`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForcingChange {
    /// f's dependence on t is not known to be additive.
    Unknown,
    /// f(t1, x) = f(t0, x) for every x (`dq` untouched).
    Unchanged,
    /// f(t1, x) = f(t0, x) + dq for every x.
    Changed,
}

/// Tolerances and limits of an adaptive integrator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tolerances {
    /// Relative tolerance of the local error, per component.
    pub rtol: f64,
    /// Absolute tolerance of the local error, in the components' units.
    pub atol: f64,
    /// First step, s (0: chosen from the problem's scale).
    pub h0_s: f64,
    /// Largest step, s.
    pub h_max_s: f64,
    /// Smallest step before the integrator gives up, s.
    pub h_min_s: f64,
    /// Steps after which the integrator gives up.
    pub max_steps: usize,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances { rtol: 1e-6, atol: 1e-9, h0_s: 0.0, h_max_s: f64::INFINITY, h_min_s: 1e-14, max_steps: 5_000_000 }
    }
}

/// Counters of one integration, as diffsol and SUNDIALS report them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SolverStats {
    /// Accepted steps.
    pub steps: usize,
    /// Steps rejected by the error test (and retried smaller).
    pub rejected_steps: usize,
    /// Evaluations of f (or of its parts: the state rates, the quadratures).
    pub rhs_evaluations: usize,
    /// Evaluations of the Jacobian.
    pub jacobian_evaluations: usize,
    /// LU factorisations of the iteration matrix.
    pub lu_factorisations: usize,
    /// Newton iterations over all stages.
    pub newton_iterations: usize,
    /// Stages whose Newton iteration did not converge (the step was retried).
    pub newton_failures: usize,
    /// Switching events located (the exact piecewise-linear solver).
    #[serde(default)]
    pub events: usize,
    /// The events by kind, in the order the system names them.
    #[serde(default)]
    pub events_by_kind: [usize; 4],
    /// Matrix exponentials computed (the exact piecewise-linear solver).
    #[serde(default)]
    pub exponentials: usize,
}

/// `12 steps, 1 rejected, 30 RHS, 2 Jacobians, 5 LU, 31 Newton iterations`:
/// the one way the statistics are written for a reader.
impl std::fmt::Display for SolverStats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.exponentials > 0 {
            let [a, b, c, d] = self.events_by_kind;
            return write!(
                f,
                "{} steps, {} events ({a}/{b}/{c}/{d} by kind), {} matrix exponentials",
                self.steps, self.events, self.exponentials
            );
        }
        write!(
            f,
            "{} steps, {} rejected, {} RHS, {} Jacobians, {} LU, {} Newton iterations",
            self.steps,
            self.rejected_steps,
            self.rhs_evaluations,
            self.jacobian_evaluations,
            self.lu_factorisations,
            self.newton_iterations
        )
    }
}

/// States at the requested output times, with the solver's statistics.
#[derive(Debug, Clone)]
pub struct Solution {
    /// The output times, s.
    pub t: Vec<f64>,
    /// The state at each output time.
    pub x: Vec<DVector<f64>>,
    /// The solver's counters.
    pub stats: SolverStats,
    /// Every accepted step size, s (for step-size plots and statistics).
    pub step_sizes: Vec<f64>,
}

/// What a solve that hands its outputs over as it goes returns: its
/// counters and step sizes.
#[derive(Debug, Clone, Default)]
pub struct Steps {
    /// The solver's counters.
    pub stats: SolverStats,
    /// Every accepted step size, s.
    pub step_sizes: Vec<f64>,
}

/// Why an integration stopped early.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum SolveError {
    /// The step size fell below `Tolerances::h_min_s`.
    #[error("step size {h_s:.3e} s fell below the minimum at t = {t_s:.6} s (|x| = {state_norm:.3e})")]
    StepTooSmall {
        /// Time reached, s.
        t_s: f64,
        /// The step size, s.
        h_s: f64,
        /// Euclidean norm of the state there.
        state_norm: f64,
    },
    /// The state or its error estimate became NaN or infinite.
    #[error("the state became non-finite at t = {t_s:.6} s (step {h_s:.3e} s)")]
    NonFinite {
        /// Time reached, s.
        t_s: f64,
        /// The step size, s.
        h_s: f64,
    },
    /// More than `Tolerances::max_steps` steps.
    #[error("more than {max_steps} steps before t = {t_s:.6} s")]
    TooManySteps {
        /// Time reached, s.
        t_s: f64,
        /// The limit.
        max_steps: usize,
    },
    /// The iteration matrix I - d h J could not be factorised.
    #[error("singular iteration matrix at t = {t_s:.6} s (step {h_s:.3e} s)")]
    Singular {
        /// Time reached, s.
        t_s: f64,
        /// The step size, s.
        h_s: f64,
    },
    /// The request itself is wrong (sizes, times, tolerances).
    #[error("invalid request: {0}")]
    Invalid(String),
    /// A region of the exact solver is so stiff that one output step would
    /// take more sub-steps than the solver allows (the sub-steps keep
    /// rho L <= 1 for the event checks; their rows cost memory in q).
    #[error(
        "a region's fastest rate is {rho_per_s:.3e} 1/s: an exact step of {h_s:.3e} s would need {substeps} sub-steps (at most {max}); no structure is that stiff, so check the model's damping and stiffness (a damping ratio written in % as a fraction, a unit slip), or solve it with TR-BDF2"
    )]
    TooStiff {
        /// The region's spectral radius, 1/s.
        rho_per_s: f64,
        /// The output step, s.
        h_s: f64,
        /// The sub-steps it would need.
        substeps: f64,
        /// The most allowed.
        max: usize,
    },
}

/// Which components of `sys` take part in error control, looked up once
/// per solve (the norm below runs several times per step).
pub fn error_mask<S: OdeSystem + ?Sized>(sys: &S) -> Vec<bool> {
    (0..sys.dim()).map(|i| sys.error_controlled(i)).collect()
}

/// Weighted RMS norm of `e` over the components `mask` selects, with the
/// weights atol + rtol max(|x0|, |x1|).
pub fn error_norm(mask: &[bool], e: &DVector<f64>, x0: &DVector<f64>, x1: &DVector<f64>, tol: &Tolerances) -> f64 {
    let mut s = 0.0;
    let mut n = 0usize;
    for (((c, e), a), b) in mask.iter().zip(e.as_slice()).zip(x0.as_slice()).zip(x1.as_slice()) {
        if *c {
            let w = tol.atol + tol.rtol * a.abs().max(b.abs());
            s += (e / w) * (e / w);
            n += 1;
        }
    }
    if n == 0 { 0.0 } else { (s / n as f64).sqrt() }
}

/// Checks the output times: finite, non-decreasing, starting at or after t0.
pub fn check_times(t0: f64, t_out: &[f64]) -> Result<(), SolveError> {
    if !t0.is_finite() {
        return Err(SolveError::Invalid("initial time is not finite".into()));
    }
    let mut prev = t0;
    for (i, t) in t_out.iter().enumerate() {
        if !t.is_finite() || *t < prev {
            return Err(SolveError::Invalid(format!("output time {i} ({t}) is not finite or decreases")));
        }
        prev = *t;
    }
    Ok(())
}

/// Cubic Hermite interpolation on [t0, t1] from the states and slopes at both ends.
pub fn hermite(
    t0: f64,
    x0: &DVector<f64>,
    f0: &DVector<f64>,
    t1: f64,
    x1: &DVector<f64>,
    f1: &DVector<f64>,
    t: f64,
) -> DVector<f64> {
    let mut out = DVector::zeros(x0.len());
    hermite_into(t0, x0, f0, t1, x1, f1, t, &mut out);
    out
}

/// [`hermite`] into `out`, without allocating (the implicit step loop's form).
#[allow(clippy::too_many_arguments)]
pub fn hermite_into(
    t0: f64,
    x0: &DVector<f64>,
    f0: &DVector<f64>,
    t1: f64,
    x1: &DVector<f64>,
    f1: &DVector<f64>,
    t: f64,
    out: &mut DVector<f64>,
) {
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

/// A first step from the problem's scale (Hairer, Norsett & Wanner 1993,
/// Section II.4, simplified): h = 0.01 |x| / |f|, bounded.
pub fn initial_step(x0: &DVector<f64>, f0: &DVector<f64>, tol: &Tolerances, span: f64) -> f64 {
    if tol.h0_s > 0.0 {
        return tol.h0_s.min(span);
    }
    let d0 = x0.amax() + tol.atol;
    let d1 = f0.amax();
    let h = if d1 > 0.0 { 0.01 * d0 / d1 } else { 1e-6 };
    h.clamp(1e-10, span.max(1e-10)).min(tol.h_max_s).min(1e-2)
}
