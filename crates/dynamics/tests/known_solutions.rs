//! The integrators against problems with known solutions.

use bearing::{BearingParams, FrictionModel, G};
use dynamics::{GroundMotion, InitialState, Method, Structure, Tolerances, simulate};
use nalgebra::DVector;

fn oscillator(m: f64, k: f64, zeta: f64) -> Structure {
    Structure::single_dof(m, 2.0 * zeta * (k * m).sqrt(), k, None)
}

fn times(t_end: f64, dt: f64) -> Vec<f64> {
    (0..=((t_end / dt).round() as usize)).map(|i| i as f64 * dt).collect()
}

fn tol(rtol: f64, atol: f64) -> Tolerances {
    Tolerances { rtol, atol, ..Tolerances::default() }
}

/// u(t) of a damped oscillator released from u0 at rest.
fn damped_free(u0: f64, wn: f64, zeta: f64, t: f64) -> f64 {
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    u0 * (-zeta * wn * t).exp() * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin())
}

#[test]
fn damped_oscillator_matches_closed_form() {
    let (m, k, zeta): (f64, f64, f64) = (2.0, 800.0, 0.03);
    let wn = (k / m).sqrt();
    let s = oscillator(m, k, zeta);
    let init = InitialState { u_m: DVector::from_element(1, 0.01), v_m_s: DVector::zeros(1), aux_m: 0.0 };
    let t = times(3.0, 0.01);
    let rtol = 1e-8;
    for method in [Method::TrBdf2(tol(rtol, 1e-12)), Method::Dopri5(tol(rtol, 1e-12))] {
        let r = simulate(&s, &GroundMotion::None, &init, &t, method, dynamics::Progress::NONE).unwrap();
        let err =
            r.t_s.iter().zip(r.u_of(0)).map(|(t, u)| (u - damped_free(0.01, wn, zeta, *t)).abs()).fold(0.0, f64::max);
        // Local errors of at most rtol |u| add up over the steps at worst linearly.
        let bound = r.stats.steps as f64 * rtol * 0.01;
        assert!(err < bound, "{method:?}: max error {err:e} m above {bound:e} m ({} steps)", r.stats.steps);
        assert!(r.energy_closure() < 1e-5, "{method:?}: energy closure {}", r.energy_closure());
    }
}

#[test]
fn tightening_the_tolerance_converges_at_second_order() {
    let (m, k, zeta): (f64, f64, f64) = (1.0, 400.0, 0.02);
    let wn = (k / m).sqrt();
    let s = oscillator(m, k, zeta);
    let init = InitialState { u_m: DVector::from_element(1, 0.01), v_m_s: DVector::zeros(1), aux_m: 0.0 };
    let t = times(2.0, 0.01);
    let mut errors = Vec::new();
    for rtol in [1e-4, 1e-6, 1e-8] {
        let r = simulate(
            &s,
            &GroundMotion::None,
            &init,
            &t,
            Method::TrBdf2(tol(rtol, rtol * 1e-3)),
            dynamics::Progress::NONE,
        )
        .unwrap();
        let e =
            r.t_s.iter().zip(r.u_of(0)).map(|(t, u)| (u - damped_free(0.01, wn, zeta, *t)).abs()).fold(0.0, f64::max);
        errors.push((rtol, e, r.stats.steps));
    }
    for w in errors.windows(2) {
        assert!(w[1].1 < w[0].1 / 10.0, "error did not fall with the tolerance: {errors:?}");
        // A second-order method needs about 100^(1/3) = 4.6 times more steps per 100 x tolerance.
        let ratio = w[1].2 as f64 / w[0].2 as f64;
        assert!((3.0..7.0).contains(&ratio), "step ratio {ratio} is not that of a second-order method: {errors:?}");
    }
}

fn sliding_mass(mu: f64, d: f64) -> Structure {
    let m = 7.58;
    let b = BearingParams {
        theta_rad: 5f64.to_radians(),
        mu_r: mu,
        sliding_force_n: 0.0,
        d_m: d,
        carried_mass_kg: m,
        friction: FrictionModel::PreSlip,
        sliding_friction: FrictionModel::PreSlip,
    };
    Structure::single_dof(m, 0.0, 0.0, Some(b))
}

/// Turning points (t, u) of a free vibration: where u' changes sign.
fn turning_points(r: &dynamics::Response) -> Vec<(f64, f64)> {
    let v = &r.v_m_s[0];
    let u = r.u_of(0);
    (1..v.len()).filter(|&i| v[i - 1] * v[i] < 0.0 && u[i].abs() > 1e-3).map(|i| (r.t_s[i], u[i])).collect()
}

#[test]
fn coulomb_slope_free_vibration_matches_closed_form() {
    // A mass on a constant-force slope with Coulomb friction: each half cycle
    // shrinks by (0.5 sin theta - mu) / (0.5 sin theta + mu), and lasts
    // sqrt(2 A / a1) + sqrt(2 A' / a2) with a1,2 = g (0.5 sin theta -+ mu).
    let mu = 0.005;
    let d = 1e-5; // a sharp sign function, to compare with the ideal law
    let s = sliding_mass(mu, d);
    let init = InitialState { u_m: DVector::from_element(1, 0.035), v_m_s: DVector::zeros(1), aux_m: 0.0 };
    let t = times(4.0, 0.0005);
    let r = simulate(&s, &GroundMotion::None, &init, &t, Method::TrBdf2(tol(1e-8, 1e-11)), dynamics::Progress::NONE)
        .unwrap();
    let half = 0.5 * 5f64.to_radians().sin();
    let ratio = (half - mu) / (half + mu);
    let (a1, a2) = (G * (half - mu), G * (half + mu));
    let tp = turning_points(&r);
    assert!(tp.len() >= 3, "turning points: {tp:?}");
    let mut amp = 0.035;
    let mut t_prev = 0.0;
    for (t_turn, u_turn) in &tp[..3] {
        let next = amp * ratio;
        let duration = (2.0 * amp / a1).sqrt() + (2.0 * next / a2).sqrt();
        assert!((u_turn.abs() - next).abs() < 2e-3 * next + 2.0 * d, "amplitude {} vs {next}", u_turn.abs());
        assert!((t_turn - t_prev - duration).abs() < 2e-3, "half cycle {} s vs {duration} s", t_turn - t_prev);
        amp = next;
        t_prev = *t_turn;
    }
    assert!(r.energy_closure() < 1e-4, "energy closure {}", r.energy_closure());
}

#[test]
fn trbdf2_agrees_with_dormand_prince_on_the_bearing() {
    // The paper's bearing (d = 1.2 mm) under a 3 Hz, 0.11 g base excitation.
    let s = sliding_mass(0.005, 1.2e-3);
    let g = GroundMotion::Harmonic { amplitude_m_s2: 0.11 * G, frequency_hz: 3.0, phase_rad: 0.0 };
    let init = InitialState { u_m: DVector::zeros(1), v_m_s: DVector::zeros(1), aux_m: 0.0 };
    let t = times(3.0, 0.002);
    let a = simulate(&s, &g, &init, &t, Method::TrBdf2(tol(1e-9, 1e-12)), dynamics::Progress::NONE).unwrap();
    let b = simulate(&s, &g, &init, &t, Method::Dopri5(tol(1e-10, 1e-13)), dynamics::Progress::NONE).unwrap();
    let du = a.u_of(0).iter().zip(b.u_of(0)).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    let peak = b.u_of(0).iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(du < 1e-5 * peak.max(1e-3), "max difference {du:e} m (peak {peak:e} m)");
    assert!(a.energy_closure() < 1e-4 && b.energy_closure() < 1e-4, "{} {}", a.energy_closure(), b.energy_closure());
}

#[test]
fn step_too_small_is_reported_with_time_and_state() {
    let s = oscillator(1.0, 1e6, 0.0);
    let init = InitialState { u_m: DVector::from_element(1, 1.0), v_m_s: DVector::zeros(1), aux_m: 0.0 };
    let t = times(1.0, 0.1);
    let strict = Tolerances { rtol: 1e-14, atol: 1e-16, h_min_s: 1e-3, ..Tolerances::default() };
    let e = simulate(&s, &GroundMotion::None, &init, &t, Method::Dopri5(strict), dynamics::Progress::NONE).unwrap_err();
    assert!(matches!(e, dynamics::SolveError::StepTooSmall { .. }), "{e}");
    assert!(e.to_string().contains("t = "), "{e}");
}
