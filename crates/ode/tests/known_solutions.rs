//! The solvers against the problems of `ode::problems`, whose solutions are
//! known in closed form.

use nalgebra::{DMatrix, DVector};
use ode::problems::{DampedOscillator, Decay};
use ode::{FirstOrderHold, Progress, Tolerances, explicit, trbdf2};

fn times(t_end: f64, dt: f64) -> Vec<f64> {
    (0..=((t_end / dt).round() as usize)).map(|i| i as f64 * dt).collect()
}

fn tol(rtol: f64, atol: f64) -> Tolerances {
    Tolerances { rtol, atol, ..Tolerances::default() }
}

/// The largest error in u over the outputs of a solution of the oscillator.
fn max_error(p: &DampedOscillator, u0: f64, t: &[f64], x: &[DVector<f64>]) -> f64 {
    t.iter().zip(x).map(|(t, x)| (x[0] - p.exact(u0, *t)[0]).abs()).fold(0.0, f64::max)
}

#[test]
fn trbdf2_and_dopri5_follow_the_damped_oscillator() {
    let p = DampedOscillator { wn_rad_s: 20.0, zeta: 0.03 };
    let x0 = DVector::from_row_slice(&[0.01, 0.0]);
    let t = times(3.0, 0.01);
    let rtol = 1e-8;
    for (name, sol) in [
        ("trbdf2", trbdf2::solve(&p, 0.0, &x0, &t, &tol(rtol, 1e-12), Progress::NONE).unwrap()),
        ("dopri5", explicit::dopri5(&p, 0.0, &x0, &t, &tol(rtol, 1e-12), Progress::NONE).unwrap()),
    ] {
        let err = max_error(&p, 0.01, &sol.t, &sol.x);
        // Local errors of at most rtol |u| add up over the steps at worst linearly.
        let bound = sol.stats.steps as f64 * rtol * 0.01;
        assert!(err < bound, "{name}: max error {err:e} above {bound:e} ({} steps)", sol.stats.steps);
    }
}

#[test]
fn trbdf2_converges_at_second_order() {
    let p = DampedOscillator { wn_rad_s: 20.0, zeta: 0.02 };
    let x0 = DVector::from_row_slice(&[0.01, 0.0]);
    let t = times(2.0, 0.01);
    let runs: Vec<(f64, f64, usize)> = [1e-4, 1e-6, 1e-8]
        .iter()
        .map(|&rtol| {
            let sol = trbdf2::solve(&p, 0.0, &x0, &t, &tol(rtol, rtol * 1e-3), Progress::NONE).unwrap();
            (rtol, max_error(&p, 0.01, &sol.t, &sol.x), sol.stats.steps)
        })
        .collect();
    for w in runs.windows(2) {
        assert!(w[1].1 < w[0].1 / 10.0, "error did not fall with the tolerance: {runs:?}");
        // Second order: 100^(1/3) = 4.6 times more steps per 100 x tolerance.
        let ratio = w[1].2 as f64 / w[0].2 as f64;
        assert!((3.0..7.0).contains(&ratio), "step ratio {ratio} is not that of a second-order method: {runs:?}");
    }
}

#[test]
fn rk4_at_a_fixed_step_is_fourth_order() {
    let p = DampedOscillator { wn_rad_s: 20.0, zeta: 0.05 };
    let x0 = DVector::from_row_slice(&[0.01, 0.0]);
    let t = times(1.0, 0.01);
    let e = |h: f64| {
        let sol = explicit::rk4_fixed(&p, 0.0, &x0, &t, h, Progress::NONE).unwrap();
        max_error(&p, 0.01, &sol.t, &sol.x)
    };
    // Halving the step divides the error by 2^4 = 16 (within 12-20).
    let ratio = e(0.01) / e(0.005);
    assert!((12.0..20.0).contains(&ratio), "error ratio {ratio} on halving the step");
}

#[test]
fn trbdf2_is_not_bound_by_stiffness() {
    // lambda = 1e5 /s over 1 s: Dormand-Prince's stability bound (h lambda
    // < 3.3) costs it some 3 x 10^4 steps whatever the tolerance; an
    // L-stable method steps by accuracy alone: a few hundred steps to follow
    // the transient to rtol 1e-6 (391 on 2026-12-17), then long ones. More
    // than 30 times fewer is what stiffness-independence must give here.
    let p = Decay { lambda_per_s: 1e5 };
    let x0 = DVector::from_element(1, 1.0);
    let t = times(1.0, 0.1);
    let sol = trbdf2::solve(&p, 0.0, &x0, &t, &tol(1e-6, 1e-9), Progress::NONE).unwrap();
    let explicit = explicit::dopri5(&p, 0.0, &x0, &t, &tol(1e-6, 1e-9), Progress::NONE).unwrap();
    assert!(explicit.stats.steps > 30 * sol.stats.steps, "{} against {} steps", explicit.stats.steps, sol.stats.steps);
    for (t, x) in sol.t.iter().zip(&sol.x).skip(1) {
        assert!((x[0] - p.exact(1.0, *t)).abs() < 1e-8, "t = {t}: {}", x[0]);
    }
}

#[test]
fn first_order_hold_is_exact_for_a_ramp() {
    // u'' + 2 zeta wn u' + wn^2 u = -a(t), a(t) = r t: exact at every sample.
    let (wn, zeta, rate) = (20.0f64, 0.05, 3.0);
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -wn * wn, -2.0 * zeta * wn]);
    let b = DVector::from_row_slice(&[0.0, -1.0]);
    let h = 0.02;
    let foh = FirstOrderHold::new(&a, &b, h);
    let input: Vec<f64> = (0..100).map(|i| rate * i as f64 * h).collect();
    let xs = foh.run(&DVector::zeros(2), &input);
    // Particular solution u_p = -r/wn^2 t + 2 zeta r / wn^3; homogeneous part fixed by u(0) = u'(0) = 0.
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let up0 = 2.0 * zeta * rate / wn.powi(3);
    let vp0 = -rate / (wn * wn);
    let c1 = -up0;
    let c2 = (-vp0 + zeta * wn * c1) / wd;
    for (i, x) in xs.iter().enumerate() {
        let t = i as f64 * h;
        let exact = -rate / (wn * wn) * t + up0 + (-zeta * wn * t).exp() * (c1 * (wd * t).cos() + c2 * (wd * t).sin());
        assert!((x[0] - exact).abs() < 1e-12, "t = {t}: {} vs {exact}", x[0]);
    }
}
