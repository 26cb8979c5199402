//! The building's structures as `model::equations` assembles them.

use bearing::{BearingParams, FrictionModel};
use frame::IsolatedDamping;
use model::equations::{Discretisation, fixed_base, on_bearings};
use nalgebra::DVector;

#[test]
fn isolated_stiffness_is_the_fixed_one_on_the_drifts() {
    let spec = frame::FrameSpec {
        storey_heights_m: vec![0.1923, 0.1946, 0.1949, 0.1942],
        floor_masses_kg: vec![1.023, 1.5217, 1.5213, 1.023],
        base_mass_kg: 2.2,
        column: frame::ColumnSection { e_pa: 65.4e9, i_m4: 19.74e-11, a_m2: 2.54e-4, mass_per_length_kg_m: 0.457 },
        restraint: frame::LevelRestraint::Grounded { k_nm_per_rad: 7.5e4 },
        column_mass: frame::ColumnMass::Lumped,
        elements_per_storey: 4,
    };
    let ray = frame::Rayleigh { alpha_per_s: 0.4, beta_s: 5.6e-5 };
    let b = BearingParams {
        theta_rad: 0.087,
        mu_r: 0.0054,
        sliding_force_n: 0.0,
        d_m: 1.2e-3,
        carried_mass_kg: 7.6,
        friction: FrictionModel::PreSlip,
        sliding_friction: FrictionModel::PreSlip,
    };
    let fixed = fixed_base(&spec, &ray, Discretisation::Levels).unwrap();
    let iso = on_bearings(&spec, &ray, IsolatedDamping::SuperstructureRelative, b, Discretisation::Levels).unwrap();
    // A rigid-body motion of the isolated frame strains and damps nothing.
    let ones = DVector::from_element(5, 1.0);
    assert!((&iso.stiffness * &ones).amax() < 1e-6 * iso.stiffness.amax());
    assert!((&iso.damping * &ones).amax() < 1e-9 * iso.damping.amax().max(1.0));
    // The drift block is the fixed-base stiffness.
    let block = iso.stiffness.view((1, 1), (4, 4)).into_owned();
    assert!((block - &fixed.stiffness).amax() < 1e-6 * fixed.stiffness.amax());
}
