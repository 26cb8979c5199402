//! Explicit Runge-Kutta methods, kept to show (and test against) what the
//! paper reports in Section 2: the classical method "brought serious problems
//! of numeric instability, convergence and high computation costs".
//!
//! - [`rk4_fixed`]: the classical fourth-order method with a fixed step;
//! - [`dopri5`]: Dormand & Prince (1980) 5(4) with adaptive steps, the method
//!   of Matlab's ode45, as an independent reference for TR-BDF2.

use nalgebra::DVector;

use crate::system::{
    OdeSystem, Progress, Solution, SolveError, SolverStats, Tolerances, check_times, error_mask, error_norm, hermite,
    initial_step,
};

/// Classical RK4 with step `h_s`; outputs at multiples of the step nearest
/// each requested time (linear interpolation between steps).  Stops with
/// [`SolveError::NonFinite`] when the solution blows up.
pub fn rk4_fixed<S: OdeSystem>(
    sys: &S,
    t0: f64,
    x0: &DVector<f64>,
    t_out: &[f64],
    h_s: f64,
    progress: Progress,
) -> Result<Solution, SolveError> {
    check_times(t0, t_out)?;
    if !(h_s > 0.0 && h_s.is_finite()) {
        return Err(SolveError::Invalid(format!("RK4 step must be positive, got {h_s}")));
    }
    let n = sys.dim();
    let mut stats = SolverStats::default();
    let t_end = t_out.last().copied().unwrap_or(t0);
    let steps = ((t_end - t0) / h_s).ceil() as usize;
    let (mut k1, mut k2, mut k3, mut k4) = (DVector::zeros(n), DVector::zeros(n), DVector::zeros(n), DVector::zeros(n));
    let mut x = x0.clone();
    let mut t = t0;
    let mut out_t = Vec::new();
    let mut out_x = Vec::new();
    let mut next = 0;
    while next < t_out.len() && t_out[next] <= t0 {
        out_t.push(t_out[next]);
        out_x.push(x.clone());
        next += 1;
    }
    for i in 0..steps {
        // Times from the step count, not summed: a sum of 20,000 steps of
        // 1e-4 s ends 2e-13 s short of 2 s and would miss the last output.
        let t1 = if i + 1 == steps { t_end } else { t0 + (i + 1) as f64 * h_s };
        let h = t1 - t;
        sys.rhs(t, &x, &mut k1);
        sys.rhs(t + 0.5 * h, &(&x + &k1 * (0.5 * h)), &mut k2);
        sys.rhs(t + 0.5 * h, &(&x + &k2 * (0.5 * h)), &mut k3);
        sys.rhs(t + h, &(&x + &k3 * h), &mut k4);
        stats.rhs_evaluations += 4;
        let x1 = &x + (&k1 + &k2 * 2.0 + &k3 * 2.0 + &k4) * (h / 6.0);
        if x1.iter().any(|v| !v.is_finite()) || x1.amax() > 1e100 {
            return Err(SolveError::NonFinite { t_s: t, h_s: h });
        }
        while next < t_out.len() && t_out[next] <= t1 + 1e-12 * h {
            let s = (t_out[next] - t) / h;
            out_t.push(t_out[next]);
            out_x.push(&x * (1.0 - s) + &x1 * s);
            next += 1;
        }
        x = x1;
        t = t1;
        stats.steps += 1;
        progress.reached(out_t.len(), t_out.len());
    }
    Ok(Solution { t: out_t, x: out_x, stats, step_sizes: vec![h_s; stats.steps] })
}

// Dormand & Prince (1980) coefficients (Hairer, Norsett & Wanner 1993, Table II.5.2).
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
/// b - b_hat (fifth-order weights less the embedded fourth-order ones).
const E: [f64; 7] = [
    35.0 / 384.0 - 5179.0 / 57600.0,
    0.0,
    500.0 / 1113.0 - 7571.0 / 16695.0,
    125.0 / 192.0 - 393.0 / 640.0,
    -2187.0 / 6784.0 + 92097.0 / 339200.0,
    11.0 / 84.0 - 187.0 / 2100.0,
    -1.0 / 40.0,
];

/// Dormand-Prince 5(4), adaptive, FSAL, Hermite output.
pub fn dopri5<S: OdeSystem>(
    sys: &S,
    t0: f64,
    x0: &DVector<f64>,
    t_out: &[f64],
    tol: &Tolerances,
    progress: Progress,
) -> Result<Solution, SolveError> {
    check_times(t0, t_out)?;
    let n = sys.dim();
    let mask = error_mask(sys);
    let mut stats = SolverStats::default();
    let t_end = t_out.last().copied().unwrap_or(t0);
    let mut k: Vec<DVector<f64>> = (0..7).map(|_| DVector::zeros(n)).collect();
    let mut x = x0.clone();
    let mut t = t0;
    sys.rhs(t, &x, &mut k[0]);
    stats.rhs_evaluations += 1;
    let mut h = initial_step(&x, &k[0], tol, t_end - t0);
    let mut out_t = Vec::new();
    let mut out_x = Vec::new();
    let mut step_sizes = Vec::new();
    let mut next = 0;
    while next < t_out.len() && t_out[next] <= t0 {
        out_t.push(t_out[next]);
        out_x.push(x.clone());
        next += 1;
    }
    while t < t_end {
        if stats.steps >= tol.max_steps {
            return Err(SolveError::TooManySteps { t_s: t, max_steps: tol.max_steps });
        }
        if h < tol.h_min_s {
            return Err(SolveError::StepTooSmall { t_s: t, h_s: h, state_norm: x.norm() });
        }
        h = h.min(tol.h_max_s);
        if t + 1.1 * h >= t_end {
            h = t_end - t;
        }
        let (x1, err) = dopri5_step(sys, t, h, &x, &mut k, &mask, tol, &mut stats);
        if !err.is_finite() {
            stats.rejected_steps += 1;
            h *= 0.2;
            continue;
        }
        if err > 1.0 {
            stats.rejected_steps += 1;
            h *= (0.9 * err.powf(-0.2)).clamp(0.2, 0.9);
            continue;
        }
        let t1 = t + h;
        while next < t_out.len() && t_out[next] <= t1 {
            out_t.push(t_out[next]);
            out_x.push(hermite(t, &x, &k[0], t1, &x1, &k[6], t_out[next]));
            next += 1;
        }
        stats.steps += 1;
        step_sizes.push(h);
        t = t1;
        x = x1;
        k.swap(0, 6);
        progress.reached(out_t.len(), t_out.len());
        h *= if err == 0.0 { 5.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 5.0) };
    }
    Ok(Solution { t: out_t, x: out_x, stats, step_sizes })
}

/// One Dormand-Prince step of size h from (t, x) with k[0] = f(t, x):
/// fills k[1..7] (k[6] = f at the fifth-order solution, FSAL) and returns
/// that solution and the weighted norm of the embedded error estimate.
#[allow(clippy::too_many_arguments)]
fn dopri5_step<S: OdeSystem>(
    sys: &S,
    t: f64,
    h: f64,
    x: &DVector<f64>,
    k: &mut [DVector<f64>],
    mask: &[bool],
    tol: &Tolerances,
    stats: &mut SolverStats,
) -> (DVector<f64>, f64) {
    for s in 1..7 {
        let mut xs = x.clone();
        for (j, a) in A[s].iter().enumerate().take(s) {
            if *a != 0.0 {
                xs += &k[j] * (a * h);
            }
        }
        sys.rhs(t + C[s] * h, &xs, &mut k[s]);
        stats.rhs_evaluations += 1;
    }
    // The 7th stage is evaluated at the 5th-order solution (FSAL).
    let mut x1 = x.clone();
    for (j, a) in A[6].iter().enumerate() {
        x1 += &k[j] * (a * h);
    }
    let mut e = DVector::zeros(x.len());
    for (j, ej) in E.iter().enumerate() {
        e += &k[j] * (ej * h);
    }
    let err = error_norm(mask, &e, x, &x1, tol);
    (x1, err)
}
