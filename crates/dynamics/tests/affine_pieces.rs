//! `OdeSystem::affine_piece` is a promise the integrator relies on to skip
//! Jacobian evaluations and Newton iterations: two states with the same key
//! must see the same affine right-hand side.  Checked on random states of a
//! two-DOF structure on a bearing, for both friction models and for the
//! pre-slip rolling friction with a velocity-threshold sliding device.

use bearing::{BearingParams, FrictionModel};
use dynamics::{GroundMotion, OdeSystem, Structure, System};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

fn structure(friction: FrictionModel, sliding_friction: FrictionModel) -> Structure {
    Structure {
        mass: DMatrix::from_row_slice(2, 2, &[3.0, 0.0, 0.0, 2.0]),
        damping: DMatrix::from_row_slice(2, 2, &[0.4, -0.1, -0.1, 0.3]),
        stiffness: DMatrix::from_row_slice(2, 2, &[900.0, -400.0, -400.0, 400.0]),
        gamma: DVector::from_element(2, 1.0),
        bearing: Some((
            0,
            BearingParams {
                theta_rad: 5f64.to_radians(),
                mu_r: 0.005,
                sliding_force_n: 0.3,
                d_m: 1.2e-3,
                carried_mass_kg: 5.0,
                friction,
                sliding_friction,
            },
        )),
    }
}

/// A state whose bearing coordinates sit near the switching thresholds, so
/// that the pieces on both sides of each threshold are exercised.
fn state() -> impl Strategy<Value = Vec<f64>> {
    let near = || prop_oneof![-3e-3..3e-3f64, -1.3e-3..-1.1e-3f64, 1.1e-3..1.3e-3f64];
    (near(), -0.01..0.01f64, near(), -0.05..0.05f64, near())
        .prop_map(|(u0, u1, v0, v1, y)| vec![u0, u1, v0, v1, y, 0.0, 0.0, 0.0])
}

/// A second state near the first, often on the same piece, sometimes across
/// a threshold.
fn step() -> impl Strategy<Value = Vec<f64>> {
    proptest::collection::vec(-4e-4..4e-4f64, 8)
}

fn check_same_piece_is_affine(
    friction: FrictionModel,
    sliding_friction: FrictionModel,
    a: Vec<f64>,
    b: Vec<f64>,
    w: f64,
) -> Result<(), TestCaseError> {
    let s = structure(friction, sliding_friction);
    let ground = GroundMotion::None;
    let sys = System::new(&s, &ground).unwrap();
    let (xa, xb) = (DVector::from_vec(a), DVector::from_vec(b));
    let xm = &xa * w + &xb * (1.0 - w);
    let key = sys.affine_piece(&xa);
    prop_assume!(key.is_some() && key == sys.affine_piece(&xb));
    // The pieces are convex, so the mixture lies on the same one.
    prop_assert_eq!(sys.affine_piece(&xm), key);
    let k = 2 * 2 + 1;
    let f = |x: &DVector<f64>| {
        let mut dx = DVector::zeros(sys.dim());
        sys.rhs(0.0, x, &mut dx);
        dx.rows(0, k).into_owned()
    };
    let mix = &f(&xa) * w + &f(&xb) * (1.0 - w);
    let scale = f(&xa).amax().max(f(&xb).amax()).max(1.0);
    prop_assert!((f(&xm) - mix).amax() <= 1e-9 * scale, "f is not affine on piece {:?}", key);
    let jac = |x: &DVector<f64>| {
        let mut j = DMatrix::zeros(sys.dim(), sys.dim());
        sys.jacobian(0.0, x, &mut j);
        j.view((0, 0), (k, k)).into_owned()
    };
    prop_assert_eq!(jac(&xa), jac(&xb));
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, max_global_rejects: 100_000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn preslip_pieces_are_affine(a in state(), step in step(), w in 0.0..1.0f64) {
        let b = a.iter().zip(&step).map(|(x, d)| x + d).collect();
        check_same_piece_is_affine(FrictionModel::PreSlip, FrictionModel::PreSlip, a, b, w)?;
    }

    #[test]
    fn velocity_threshold_pieces_are_affine(a in state(), step in step(), w in 0.0..1.0f64) {
        let b = a.iter().zip(&step).map(|(x, d)| x + d).collect();
        check_same_piece_is_affine(FrictionModel::VelocityThreshold, FrictionModel::VelocityThreshold, a, b, w)?;
    }

    #[test]
    fn mixed_regularisation_pieces_are_affine(a in state(), step in step(), w in 0.0..1.0f64) {
        let b = a.iter().zip(&step).map(|(x, d)| x + d).collect();
        check_same_piece_is_affine(FrictionModel::PreSlip, FrictionModel::VelocityThreshold, a, b, w)?;
    }
}
