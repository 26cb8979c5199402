//! The exact piecewise-linear solver (`Method::Exact`) on problems with
//! known answers, on its events' corner cases, and against the adaptive
//! integrators as their tolerances tighten.

use bearing::{BearingParams, FrictionModel, G};
use dynamics::{
    ExactCache, GroundMotion, InitialState, Method, Response, Structure, Tolerances, simulate, simulate_outputs_in,
};
use nalgebra::{DMatrix, DVector};

fn times(t_end: f64, dt: f64) -> Vec<f64> {
    (0..=((t_end / dt).round() as usize)).map(|i| i as f64 * dt).collect()
}

fn tol(rtol: f64) -> Tolerances {
    Tolerances { rtol, atol: rtol * 1e-4, ..Tolerances::default() }
}

const M: f64 = 7.58;

fn bearing(mu: f64, d: f64, sliding: f64, friction: FrictionModel, sliding_friction: FrictionModel) -> BearingParams {
    BearingParams {
        theta_rad: 5f64.to_radians(),
        mu_r: mu,
        sliding_force_n: sliding,
        d_m: d,
        carried_mass_kg: M,
        friction,
        sliding_friction,
    }
}

fn preslip(mu: f64, d: f64) -> BearingParams {
    bearing(mu, d, 0.0, FrictionModel::PreSlip, FrictionModel::PreSlip)
}

fn released(u0: f64, y0: f64) -> InitialState {
    InitialState { u_m: DVector::from_element(1, u0), v_m_s: DVector::zeros(1), aux_m: y0 }
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn peak(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// The response at the times of `coarse` picked out of `fine` (whose
/// times include them).
fn at_times_of(fine: &Response, coarse: &Response) -> Vec<f64> {
    coarse
        .t_s
        .iter()
        .map(|t| {
            let i = fine.t_s.iter().position(|s| (s - t).abs() < 1e-12).expect("a common time");
            fine.u_m[0][i]
        })
        .collect()
}

#[test]
fn damped_oscillator_is_exact() {
    let (m, k, zeta): (f64, f64, f64) = (2.0, 800.0, 0.03);
    let wn = (k / m).sqrt();
    let s = Structure::single_dof(m, 2.0 * zeta * (k * m).sqrt(), k, None);
    let t = times(3.0, 0.01);
    let r =
        simulate(&s, &GroundMotion::None, &released(0.01, 0.0), &t, Method::Exact, dynamics::Progress::NONE).unwrap();
    let exact = ode::problems::DampedOscillator { wn_rad_s: wn, zeta };
    let err = r.t_s.iter().zip(r.u_of(0)).map(|(t, u)| (u - exact.exact(0.01, *t)[0]).abs()).fold(0.0, f64::max);
    // Round-off: 300 products of a 4 x 4 transition matrix on 1e-2 m.
    assert!(err < 1e-14, "max error {err:e} m");
    assert!(r.energy_closure() < 1e-12, "energy closure {}", r.energy_closure());
    assert_eq!(r.stats.events, 0);
}

/// The same with outputs five sub-steps apart (rho h = 4.5): exp(M h) and
/// the energy integrals W(h) are built from the sub-step's by powering and
/// doubling (q = 5 uses both branches), and must be as exact.
#[test]
fn damped_oscillator_is_exact_over_steps_of_many_sub_steps() {
    let (m, k, zeta): (f64, f64, f64) = (2.0, 4.05e5, 0.02);
    let wn = (k / m).sqrt();
    let s = Structure::single_dof(m, 2.0 * zeta * (k * m).sqrt(), k, None);
    let t = times(0.5, 0.01);
    assert!((4.0..5.0).contains(&(wn * 0.01)), "rho h = {}: not five sub-steps", wn * 0.01);
    let r =
        simulate(&s, &GroundMotion::None, &released(0.01, 0.0), &t, Method::Exact, dynamics::Progress::NONE).unwrap();
    let exact = ode::problems::DampedOscillator { wn_rad_s: wn, zeta };
    let err = r.t_s.iter().zip(r.u_of(0)).map(|(t, u)| (u - exact.exact(0.01, *t)[0]).abs()).fold(0.0, f64::max);
    // Round-off: 50 products of the step's transition matrix on 1e-2 m.
    assert!(err < 1e-14, "max error {err:e} m");
    // The viscous work is a quadrature over each step: a wrong W(h) leaves the balance open.
    assert!(r.energy_closure() < 1e-12, "energy closure {}", r.energy_closure());
}

/// The bearing in free vibration from a pull far beyond d (Fig. 9): outside
/// +-d with the pre-slip spring saturated the acceleration is exactly
/// -g (0.5 sin(theta) sign(u) + mu_r sign(u')), a square wave; each half
/// cycle shrinks by (0.5 sin theta - mu) / (0.5 sin theta + mu) and lasts
/// sqrt(2 A / a1) + sqrt(2 A' / a2) (a1,2 = g (0.5 sin theta -+ mu)), up to
/// the effect of the transition zone +-d.
#[test]
fn free_vibration_is_the_square_wave_of_coulomb_friction() {
    let (mu, d) = (0.005, 1e-5);
    let s = Structure::single_dof(M, 0.0, 0.0, Some(preslip(mu, d)));
    let t = times(4.0, 0.002);
    let r =
        simulate(&s, &GroundMotion::None, &released(0.035, d), &t, Method::Exact, dynamics::Progress::NONE).unwrap();
    let half = 0.5 * 5f64.to_radians().sin();
    let (u, v, a, y) = (r.u_of(0), &r.v_m_s[0], r.a_abs_of(0), &r.aux_m);
    let mut square = 0;
    for i in 0..u.len() {
        if u[i].abs() > d && y[i].abs() == d && v[i] != 0.0 && y[i] * v[i] > 0.0 {
            let expected = -G * (half * u[i].signum() + mu * v[i].signum());
            // The plateaus are sums of two products: round-off.
            assert!((a[i] - expected).abs() < 1e-13, "t = {}: a = {} vs {expected}", r.t_s[i], a[i]);
            square += 1;
        }
    }
    assert!(square > u.len() / 2, "only {square} of {} samples on the plateaus", u.len());
    // Turning points: where u' changes sign.
    let turns: Vec<(f64, f64)> =
        (1..v.len()).filter(|&i| v[i - 1] * v[i] < 0.0 && u[i].abs() > 1e-3).map(|i| (r.t_s[i], u[i])).collect();
    assert!(turns.len() >= 3, "{turns:?}");
    let ratio = (half - mu) / (half + mu);
    let (a1, a2) = (G * (half - mu), G * (half + mu));
    let (mut amp, mut t_prev) = (0.035, 0.0);
    for (t_turn, u_turn) in &turns[..3] {
        let next = amp * ratio;
        let duration = (2.0 * amp / a1).sqrt() + (2.0 * next / a2).sqrt();
        // The transition zone shifts each amplitude by about d; the turn is
        // read at the 2 ms sample after it.
        assert!(
            (u_turn.abs() - next).abs() < 3.0 * d + 0.5 * a2 * 0.002f64.powi(2) * 4.0,
            "{} vs {next}",
            u_turn.abs()
        );
        assert!((t_turn - t_prev - duration).abs() < 0.004, "half cycle {} s vs {duration} s", t_turn - t_prev);
        amp = next;
        t_prev = *t_turn;
    }
    assert!(r.energy_closure() < 1e-12, "energy closure {}", r.energy_closure());
}

/// Inside +-d the pre-slip bearing is a linear spring of stiffness
/// (f_s,max + f_D,max) / d: released inside, it oscillates for the whole
/// run without an event, as the closed form says.
#[test]
fn sticking_for_the_whole_run_is_a_linear_oscillator() {
    let (mu, d) = (0.005, 1.2e-3);
    let b = preslip(mu, d);
    let s = Structure::single_dof(M, 0.0, 0.0, Some(b));
    let u0 = 0.3 * d;
    let t = times(5.0, 0.01);
    let r = simulate(&s, &GroundMotion::None, &released(u0, u0), &t, Method::Exact, dynamics::Progress::NONE).unwrap();
    assert_eq!(r.stats.events, 0, "{}", r.stats);
    let w = ((b.restoring_force_max_n() + b.friction_force_max_n()) / (d * M)).sqrt();
    let err = r.t_s.iter().zip(r.u_of(0)).map(|(t, u)| (u - u0 * (w * t).cos()).abs()).fold(0.0, f64::max);
    assert!(err < 1e-15, "max error {err:e} m");
}

/// Sticking at an amplitude 0.1 % above d whose peak falls midway between
/// two outputs (w h = pi / 3, two sub-steps a step): both outputs are
/// inside +-d, and the cubic through them peaks 0.3 % of the amplitude
/// below the true peak, so only a check with a margin for that (the whole
/// step's q^4 % before the sub-steps' 1 %) finds the crossing. Found, the
/// run is that of outputs every 1/50 of the step.
#[test]
fn a_crossing_between_two_outputs_is_found() {
    let (mu, d) = (0.005, 1.2e-3);
    let b = preslip(mu, d);
    let s = Structure::single_dof(M, 0.0, 0.0, Some(b));
    let w = ((b.restoring_force_max_n() + b.friction_force_max_n()) / (d * M)).sqrt();
    let h = std::f64::consts::PI / (3.0 * w);
    let init = InitialState { u_m: DVector::zeros(1), v_m_s: DVector::from_element(1, w * d * 1.001), aux_m: 0.0 };
    let coarse =
        simulate(&s, &GroundMotion::None, &init, &times(4.0 * h, h), Method::Exact, dynamics::Progress::NONE).unwrap();
    assert!(coarse.u_of(0)[..3].iter().all(|u| u.abs() < d), "an output shows the crossing: {:?}", coarse.u_of(0));
    assert!(coarse.stats.events > 0, "the crossing between outputs 1 and 2 is missed: {}", coarse.stats);
    let fine =
        simulate(&s, &GroundMotion::None, &init, &times(4.0 * h, h / 50.0), Method::Exact, dynamics::Progress::NONE)
            .unwrap();
    let diff = max_diff(&at_times_of(&fine, &coarse), coarse.u_of(0));
    assert!(diff < 1e-15, "differ by {diff:e} m");
}

/// From u0 > d at rest without friction the acceleration is -f_s,max / m
/// until u = d, at t* = sqrt(2 (u0 - d) m / f_s,max): an output exactly at
/// the event, and a run whose steps straddle it, give the same states, and
/// the state at t* is on the surface.
#[test]
fn an_event_at_an_output_time_is_taken_there() {
    let d = 1.2e-3;
    let b = preslip(0.0, d);
    let s = Structure::single_dof(M, 0.0, 0.0, Some(b));
    let u0 = 0.02;
    let t_star = (2.0 * (u0 - d) * M / b.restoring_force_max_n()).sqrt();
    let on = simulate(
        &s,
        &GroundMotion::None,
        &released(u0, 0.0),
        &[0.0, t_star, 1.3 * t_star],
        Method::Exact,
        dynamics::Progress::NONE,
    )
    .unwrap();
    assert!((on.u_m[0][1] - d).abs() < 1e-15, "u(t*) = {} vs d = {d}", on.u_m[0][1]);
    let across = simulate(
        &s,
        &GroundMotion::None,
        &released(u0, 0.0),
        &[0.0, 1.3 * t_star],
        Method::Exact,
        dynamics::Progress::NONE,
    )
    .unwrap();
    assert!((on.u_m[0][2] - across.u_m[0][1]).abs() < 1e-15, "{} vs {}", on.u_m[0][2], across.u_m[0][1]);
    assert!((on.v_m_s[0][2] - across.v_m_s[0][1]).abs() < 1e-14);
}

/// Outputs every 0.5 s hold dozens of events in a step: the states at those
/// times are those of a run sampled every 1 ms.
#[test]
fn events_closer_than_a_step_are_all_taken() {
    let s = Structure::single_dof(M, 0.0, 0.0, Some(preslip(0.005, 1.2e-3)));
    let g = GroundMotion::Harmonic { amplitude_m_s2: 0.11 * G, frequency_hz: 3.0, phase_rad: 0.0 };
    let fine =
        simulate(&s, &g, &InitialState::rest(1), &times(3.0, 0.001), Method::Exact, dynamics::Progress::NONE).unwrap();
    let coarse =
        simulate(&s, &g, &InitialState::rest(1), &times(3.0, 0.5), Method::Exact, dynamics::Progress::NONE).unwrap();
    assert!(coarse.stats.events > 4 * coarse.stats.steps, "{}", coarse.stats);
    let diff = max_diff(&at_times_of(&fine, &coarse), coarse.u_of(0));
    // Two paths through the same events: round-off over thousands of products.
    assert!(diff < 1e-12 * peak(fine.u_of(0)), "differ by {diff:e} m");
    assert_eq!(fine.stats.events, coarse.stats.events, "{} | {}", fine.stats, coarse.stats);
}

/// Started exactly on the surfaces (u = d, y = d, at rest): the solver
/// finds the region the motion goes into, and the run is the limit of runs
/// started just off them.
#[test]
fn a_run_that_starts_on_a_switching_surface() {
    let d = 1.2e-3;
    let s = Structure::single_dof(M, 0.0, 0.0, Some(preslip(0.005, d)));
    let t = times(2.0, 0.002);
    let on = simulate(&s, &GroundMotion::None, &released(d, d), &t, Method::Exact, dynamics::Progress::NONE).unwrap();
    for eps in [1e-9, -1e-9] {
        let off = simulate(
            &s,
            &GroundMotion::None,
            &released(d * (1.0 + eps), d),
            &t,
            Method::Exact,
            dynamics::Progress::NONE,
        )
        .unwrap();
        // A 1.2e-12 m offset of a 1.2 mm oscillation.
        let diff = max_diff(on.u_of(0), off.u_of(0));
        assert!(diff < 1e-10, "eps {eps:e}: differ by {diff:e} m");
    }
    assert!(on.u_of(0).iter().all(|u| u.is_finite()) && on.energy_closure() < 1e-12);
}

/// Under a record and a harmonic, every friction reading: Dormand-Prince's
/// solutions approach the exact one as its tolerance tightens (TR-BDF2's
/// too, until its own round-off; reported, not asserted beyond 1e-10).
#[test]
fn the_adaptive_integrators_converge_to_the_exact_solution() {
    let readings = [
        ("pre-slip", preslip(0.005, 1.2e-3)),
        ("pre-slip + device", bearing(0.005, 1.2e-3, 0.8, FrictionModel::PreSlip, FrictionModel::VelocityThreshold)),
        ("velocity", bearing(0.005, 1.2e-3, 0.8, FrictionModel::VelocityThreshold, FrictionModel::VelocityThreshold)),
    ];
    let grounds = [
        GroundMotion::Harmonic { amplitude_m_s2: 0.11 * G, frequency_hz: 3.0, phase_rad: 0.0 },
        GroundMotion::Sampled { dt_s: 0.01, accel_m_s2: dynamics::band_limited_random(3, 6.0, 0.01, 0.5, 8.0, 1.0) },
    ];
    let t = times(6.0, 0.01);
    for (name, b) in readings {
        let s = Structure::single_dof(M, 0.0, 0.0, Some(b));
        for g in &grounds {
            let exact = simulate(&s, g, &InitialState::rest(1), &t, Method::Exact, dynamics::Progress::NONE).unwrap();
            assert!(exact.energy_closure() < 1e-12, "{name}: energy closure {}", exact.energy_closure());
            let scale = peak(exact.u_of(0));
            let off: Vec<f64> = [1e-6, 1e-8, 1e-10, 1e-12]
                .into_iter()
                .map(|r| {
                    let dp =
                        simulate(&s, g, &InitialState::rest(1), &t, Method::Dopri5(tol(r)), dynamics::Progress::NONE)
                            .unwrap();
                    max_diff(dp.u_of(0), exact.u_of(0)) / scale
                })
                .collect();
            println!("{name}: Dormand-Prince off the exact solution by {off:?} of the peak");
            assert!(off.windows(2).all(|w| w[1] < w[0]), "{name}: not converging: {off:?}");
            // rtol 1e-12 over 600 outputs of a few hundred steps each.
            assert!(off[3] < 1e-7, "{name}: {off:?}");
            let trb = simulate(&s, g, &InitialState::rest(1), &t, Method::TrBdf2(tol(1e-10)), dynamics::Progress::NONE)
                .unwrap();
            println!("{name}: TR-BDF2 at 1e-10 off by {:e}", max_diff(trb.u_of(0), exact.u_of(0)) / scale);
        }
    }
}

/// Every method tells its progress (outputs done, never decreasing, ending
/// at all of them) and the response it returns is the one `simulate`
/// returns, to the bit: the progress line of a long run changes nothing.
#[test]
fn every_method_tells_its_progress_and_changes_nothing() {
    let s = Structure::single_dof(M, 0.0, 0.0, Some(preslip(0.03, 0.4e-3)));
    let ground = GroundMotion::Harmonic { amplitude_m_s2: 1.0, frequency_hz: 2.0, phase_rad: 0.0 };
    let t = times(2.0, 0.01);
    for method in [Method::Exact, Method::TrBdf2(tol(1e-6)), Method::Dopri5(tol(1e-6)), Method::Rk4 { h_s: 1e-4 }] {
        let told = std::sync::Mutex::new(Vec::new());
        let f = |done: usize, total: usize| told.lock().unwrap().push((done, total));
        let rest = InitialState::rest(1);
        let r = dynamics::simulate(&s, &ground, &rest, &t, method, dynamics::Progress::to(&f)).unwrap();
        let plain = simulate(&s, &ground, &rest, &t, method, dynamics::Progress::NONE).unwrap();
        assert_eq!(r.u_m, plain.u_m, "{method}");
        let told = told.into_inner().unwrap();
        assert!(told.len() > 10, "{method}: told {} times", told.len());
        assert!(told.windows(2).all(|w| w[1].0 >= w[0].0), "{method}: progress went back");
        assert!(told.iter().all(|(_, total)| *total == t.len()), "{method}");
        assert_eq!(told.last().map(|p| p.0), Some(t.len()), "{method}: did not end at every output");
    }
}

/// Runs that share an [`ExactCache`] (regions and sub-steps of earlier
/// runs) give what each gives alone, to the bit, statistics included,
/// whatever ran before them: records of two time steps and two lengths
/// on one structure, in both orders.
#[test]
fn a_shared_cache_changes_nothing() {
    let s = Structure::single_dof(M, 0.0, 0.0, Some(preslip(0.005, 1.2e-3)));
    let record = |dt: f64, n: usize, f: f64| GroundMotion::Sampled {
        dt_s: dt,
        accel_m_s2: (0..n)
            .map(|i| 0.12 * G * (f * i as f64 * dt).sin() * (-(i as f64 * dt - 3.0).powi(2)).exp())
            .collect(),
    };
    let runs = [(record(0.005, 1400, 11.0), 0.005), (record(0.01, 900, 7.0), 0.01), (record(0.005, 1000, 5.0), 0.005)];
    let one = |cache: Option<&mut ExactCache>, (g, dt): &(GroundMotion, f64)| {
        let n = match g {
            GroundMotion::Sampled { accel_m_s2, .. } => accel_m_s2.len(),
            _ => unreachable!(),
        };
        let mut out = Vec::new();
        let mut keep = |_: f64, y: &[f64]| out.push((y[0], y[1], y[2]));
        let t = times((n - 1) as f64 * dt, *dt);
        let (rest, uva) = (InitialState::rest(1), DMatrix::identity(3, 3));
        let steps = match cache {
            Some(c) => simulate_outputs_in(c, &s, g, &rest, &t, Method::Exact, &uva, &mut keep),
            None => simulate_outputs_in(&mut ExactCache::default(), &s, g, &rest, &t, Method::Exact, &uva, &mut keep),
        }
        .unwrap();
        (out, steps.stats)
    };
    let alone: Vec<_> = runs.iter().map(|r| one(None, r)).collect();
    assert!(alone.iter().all(|(_, st)| st.events > 10), "{:?}", alone.iter().map(|a| a.1).collect::<Vec<_>>());
    for order in [[0, 1, 2], [2, 1, 0]] {
        let mut cache = ExactCache::default();
        for k in order {
            assert_eq!(one(Some(&mut cache), &runs[k]), alone[k], "run {k} after a shared cache, order {order:?}");
        }
    }
}

/// The outputs of [`simulate_outputs_in`] are the samples' u, v and a_abs
/// (to round-off) for the exact solver, whose region rows work them out,
/// and for TR-BDF2, which takes them from each sample; a wrong number of
/// columns is refused.
#[test]
fn outputs_are_the_samples_quantities() {
    let s = Structure::single_dof(M, 0.0, 0.0, Some(preslip(0.005, 1.2e-3)));
    let dt = 0.005;
    let g = GroundMotion::Sampled {
        dt_s: dt,
        accel_m_s2: (0..1200).map(|i| 0.15 * G * (9.0 * i as f64 * dt).sin()).collect(),
    };
    let t = times(1199.0 * dt, dt);
    // u, a_abs and u + 2 v: any linear rows.
    let rows = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 2.0, 0.0]);
    for method in [Method::Exact, Method::TrBdf2(tol(1e-8))] {
        let r = simulate(&s, &g, &InitialState::rest(1), &t, method, dynamics::Progress::NONE).unwrap();
        let mut ys = Vec::new();
        simulate_outputs_in(
            &mut ExactCache::default(),
            &s,
            &g,
            &InitialState::rest(1),
            &t,
            method,
            &rows,
            &mut |t, y| ys.push((t, y.to_vec())),
        )
        .unwrap();
        assert_eq!(ys.len(), t.len());
        let scale = r.a_abs_m_s2[0].iter().fold(0.0f64, |m, a| m.max(a.abs()));
        for (i, (ti, y)) in ys.iter().enumerate() {
            assert_eq!(*ti, r.t_s[i]);
            let want = [r.u_m[0][i], r.a_abs_m_s2[0][i], r.u_m[0][i] + 2.0 * r.v_m_s[0][i]];
            let worst = y.iter().zip(want).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            // Round-off of the two ways of summing the same rows, against the largest value.
            assert!(worst <= 1e-12 * scale, "{method:?} at {ti} s: {y:?} against {want:?}");
        }
    }
    let wrong = DMatrix::zeros(2, 2);
    let e = simulate_outputs_in(
        &mut ExactCache::default(),
        &s,
        &g,
        &InitialState::rest(1),
        &t,
        Method::Exact,
        &wrong,
        &mut |_, _| {},
    )
    .unwrap_err();
    assert!(e.to_string().contains("3 columns"), "{e}");
}

/// A model stiffer than any structure (1 kg damped at 10^9 N s/m: a rate
/// of 10^9 1/s) is refused with the stiffness named, not sub-stepped into
/// gigabytes: the exact solver bounds its sub-steps a step.
#[test]
fn a_model_stiffer_than_any_structure_is_refused() {
    let s = Structure::single_dof(1.0, 1e9, 1.0, None);
    let init = InitialState { u_m: DVector::from_element(1, 0.01), v_m_s: DVector::zeros(1), aux_m: 0.0 };
    let e = simulate(&s, &GroundMotion::None, &init, &times(0.1, 0.01), Method::Exact, dynamics::Progress::NONE)
        .unwrap_err();
    let dynamics::SolveError::TooStiff { rho_per_s, substeps, max, .. } = &e else { panic!("not TooStiff: {e}") };
    assert!(*rho_per_s > 1e8 && *substeps > *max as f64, "{e}");
    assert!(e.to_string().contains("check the model's damping and stiffness"), "{e}");
}
