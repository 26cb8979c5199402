//! A mass on a roller bearing released from 35 mm (the test of Fig. 9):
//! TR-BDF2 integration of Eq. (1) with the bearing's forces, Eqs. (2)-(5),
//! the decay of the amplitude by the rolling friction against the force
//! balance of a half cycle, the solver's
//! statistics and the energy balance.
//!
//! `cargo run --example bearing_free_vibration`

use roller_isolation::bearing::{BearingParams, FrictionModel};
use roller_isolation::dynamics::{GroundMotion, InitialState, Method, Structure, Tolerances, simulate};
use roller_isolation::nalgebra::DVector;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let bearing = BearingParams {
        theta_rad: 5f64.to_radians(),
        mu_r: 0.005,
        sliding_force_n: 0.0,
        d_m: 1.2e-3,
        carried_mass_kg: 7.58,
        friction: FrictionModel::PreSlip,
        sliding_friction: FrictionModel::PreSlip,
    };
    bearing.validate()?;
    let s = Structure::single_dof(bearing.carried_mass_kg, 0.0, 0.0, Some(bearing));
    // Pulled slowly to 35 mm: at rest, the pre-slip spring loaded (y = d).
    let init = InitialState { u_m: DVector::from_element(1, 0.035), v_m_s: DVector::zeros(1), aux_m: bearing.d_m };
    let t: Vec<f64> = (0..=5000).map(|i| i as f64 * 0.002).collect();
    let tol = Tolerances { rtol: 1e-6, atol: 1e-9, ..Tolerances::default() };
    let r = simulate(&s, &GroundMotion::None, &init, &t, Method::TrBdf2(tol), dynamics::Progress::NONE)?;
    // The turning points: where the velocity changes sign.
    let v = &r.v_m_s[0];
    let turns: Vec<(f64, f64)> =
        (1..v.len()).filter(|&i| v[i - 1] * v[i] < 0.0).map(|i| (r.t_s[i], r.u_m[0][i])).collect();
    println!(
        "turning points (t s, u mm): {}",
        turns.iter().take(8).map(|(t, u)| format!("({t:.3}, {:+.2})", u * 1e3)).collect::<Vec<_>>().join(" ")
    );
    if turns.len() >= 3 {
        // The restoring force has a constant magnitude beyond d (Eq. 2) and
        // so has the friction: a half cycle from A1 to A2 balances
        // F_r (A1 - A2) = F_f (A1 + A2), so each keeps the fraction
        // (F_r - F_f) / (F_r + F_f) of the amplitude (a geometric decay);
        // the pre-slip zone of +-d, where the forces are not yet constant,
        // makes the simulated ratio a little larger.
        let (fr, ff) = (bearing.restoring_force_max_n(), bearing.friction_force_max_n());
        let ratio = turns[2].1.abs() / turns[1].1.abs();
        println!(
            "amplitude ratio of a half cycle: {ratio:.3} simulated, {:.3} from the force balance",
            (fr - ff) / (fr + ff)
        );
    }
    println!("TR-BDF2: {}", r.stats);
    let e = r.energy.last().expect("one sample at least");
    println!(
        "energy at 10 s: initial {:.4} J, dissipated by friction {:.4} J, left {:.2e} J (closure {:.1e})",
        e.initial_j,
        e.friction_dissipated_j,
        e.kinetic_j + e.bearing_stored_j,
        r.energy_closure()
    );
    Ok(())
}
