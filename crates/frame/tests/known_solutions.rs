//! The FE model against closed forms: a cantilever (Euler-Bernoulli) and a
//! two-storey shear building.

use frame::closed_form::{cantilever_frequency_hz, fixed_fixed_sway_stiffness, two_storey_shear_omegas};
use frame::{BaseCondition, ColumnMass, ColumnSection, FrameSpec, LevelRestraint};

fn cantilever(elements: usize, mass: ColumnMass) -> FrameSpec {
    FrameSpec {
        storey_heights_m: vec![0.8],
        floor_masses_kg: vec![0.0],
        base_mass_kg: 0.0,
        column: ColumnSection { e_pa: 65.4e9, i_m4: 1.974e-10, a_m2: 2.54e-4, mass_per_length_kg_m: 0.457 },
        restraint: LevelRestraint::Grounded { k_nm_per_rad: 0.0 },
        column_mass: mass,
        elements_per_storey: elements,
    }
}

fn lateral_hz(spec: &FrameSpec) -> Vec<f64> {
    let asm = spec.assemble(BaseCondition::Fixed).unwrap();
    let modes = frame::solve(&asm).unwrap();
    frame::lateral_modes(&asm, &modes, spec.storeys()).iter().map(|m| m.frequency_hz).collect()
}

#[test]
fn cantilever_converges_to_euler_bernoulli() {
    let c = cantilever(1, ColumnMass::Consistent).column;
    let ei = c.e_pa * c.i_m4;
    let exact: Vec<f64> = (0..3).map(|n| cantilever_frequency_hz(n, ei, c.mass_per_length_kg_m, 0.8)).collect();
    let mut previous_error = [f64::INFINITY; 3];
    for elements in [3, 6, 12, 24] {
        let f = lateral_hz(&cantilever(elements, ColumnMass::Consistent));
        for n in 0..3 {
            let err = (f[n] - exact[n]) / exact[n];
            // Consistent mass bounds the frequencies from above (Rayleigh-Ritz).
            assert!(err > -1e-9, "mode {n}, {elements} elements: {err}");
            assert!(err.abs() <= previous_error[n] + 1e-12, "mode {n} did not converge at {elements} elements");
            previous_error[n] = err.abs();
        }
    }
    // With 24 elements all three are within 1e-5 (Hermite elements converge as h^4).
    assert!(previous_error.iter().all(|e| *e < 1e-5), "{previous_error:?}");
}

#[test]
fn lumped_cantilever_converges_too() {
    let c = cantilever(1, ColumnMass::Lumped).column;
    let exact = cantilever_frequency_hz(0, c.e_pa * c.i_m4, c.mass_per_length_kg_m, 0.8);
    let f = lateral_hz(&cantilever(32, ColumnMass::Lumped));
    assert!(((f[0] - exact) / exact).abs() < 1e-3, "{} vs {exact}", f[0]);
}

#[test]
fn two_storey_shear_building() {
    // Massless columns and rotations locked by very stiff springs make the
    // frame a shear building with storey stiffness 12 EI / h^3.
    let section = ColumnSection { e_pa: 65.4e9, i_m4: 1.974e-10, a_m2: 2.54e-4, mass_per_length_kg_m: 0.0 };
    let spec = FrameSpec {
        storey_heights_m: vec![0.2, 0.25],
        floor_masses_kg: vec![1.5, 1.0],
        base_mass_kg: 0.0,
        column: section,
        restraint: LevelRestraint::Grounded { k_nm_per_rad: 1e12 },
        column_mass: ColumnMass::Lumped,
        elements_per_storey: 1,
    };
    let ei = section.e_pa * section.i_m4;
    let k1 = fixed_fixed_sway_stiffness(ei, 0.2);
    let k2 = fixed_fixed_sway_stiffness(ei, 0.25);
    let exact = two_storey_shear_omegas(1.5, 1.0, k1, k2);
    let f = lateral_hz(&spec);
    for n in 0..2 {
        let w = f[n] * 2.0 * std::f64::consts::PI;
        assert!(((w - exact[n]) / exact[n]).abs() < 1e-6, "mode {n}: {w} vs {}", exact[n]);
    }
}

#[test]
fn modes_are_mass_normalised_and_orthogonal() {
    let spec = cantilever(4, ColumnMass::Consistent);
    let asm = spec.assemble(BaseCondition::Fixed).unwrap();
    let modes = frame::solve(&asm).unwrap();
    let g = modes.shapes.transpose() * &asm.mass * &modes.shapes;
    let id = nalgebra::DMatrix::<f64>::identity(g.nrows(), g.ncols());
    assert!((g - id).amax() < 1e-9);
}

#[test]
fn bad_parameters_are_rejected() {
    let mut spec = cantilever(1, ColumnMass::Consistent);
    spec.column.e_pa = -1.0;
    assert!(spec.assemble(BaseCondition::Fixed).is_err());
    let mut spec = cantilever(1, ColumnMass::Consistent);
    spec.floor_masses_kg.push(1.0);
    assert!(spec.assemble(BaseCondition::Fixed).is_err());
}

#[test]
fn state_space_eigenvalues_are_the_damped_modes() {
    // Eq. (7): the eigenvalues of A1 are -zeta w +- i w sqrt(1 - zeta^2).
    let spec = FrameSpec {
        storey_heights_m: vec![0.2, 0.2],
        floor_masses_kg: vec![1.0, 1.0],
        base_mass_kg: 0.0,
        column: ColumnSection { e_pa: 65.4e9, i_m4: 1.974e-10, a_m2: 2.54e-4, mass_per_length_kg_m: 0.0 },
        restraint: LevelRestraint::Grounded { k_nm_per_rad: 1e12 },
        column_mass: ColumnMass::Lumped,
        elements_per_storey: 1,
    };
    let asm = spec.assemble(BaseCondition::Fixed).unwrap();
    // Keep only the lateral DOFs (rotations are stiff, axial decoupled).
    let lat: Vec<usize> = (0..asm.dofs.len()).filter(|&i| asm.dofs[i].kind == frame::DofKind::Lateral).collect();
    let modes = frame::solve(&asm).unwrap();
    let w: Vec<f64> =
        frame::lateral_modes(&asm, &modes, 2).iter().map(|m| m.frequency_hz * 2.0 * std::f64::consts::PI).collect();
    let ray = frame::Rayleigh::from_anchors(w[0], 0.02, w[1], 0.03).unwrap();
    // Condense statically onto the lateral DOFs (exact here: massless rotations).
    let others: Vec<usize> = (0..asm.dofs.len()).filter(|i| !lat.contains(i)).collect();
    let k = &asm.stiffness;
    let kll = k.select_rows(&lat).select_columns(&lat);
    let klo = k.select_rows(&lat).select_columns(&others);
    let koo = k.select_rows(&others).select_columns(&others);
    let kred = &kll - &klo * koo.clone().try_inverse().unwrap() * klo.transpose();
    let m = asm.mass.select_rows(&lat).select_columns(&lat);
    let c = ray.matrix(&m, &kred);
    let gamma = nalgebra::DVector::from_element(2, 1.0);
    let r = nalgebra::DVector::zeros(2);
    let ss = frame::state_space(&m, &c, &kred, &gamma, &r).unwrap();
    let eig = ss.a1.complex_eigenvalues();
    for (wi, zi) in w.iter().zip([0.02, 0.03]) {
        let expected_re = -zi * wi;
        let expected_im = wi * (1.0 - zi * zi).sqrt();
        assert!(
            eig.iter().any(|l| (l.re - expected_re).abs() < 1e-6 * wi && (l.im.abs() - expected_im).abs() < 1e-6 * wi),
            "no eigenvalue near {expected_re} +- {expected_im}i in {eig:?}"
        );
    }
    assert_eq!(ss.a3.rows(2, 2), -gamma);
}

#[test]
fn level_model_keeps_the_frequencies() {
    let spec = FrameSpec {
        storey_heights_m: vec![0.1923, 0.1946, 0.1949, 0.1942],
        floor_masses_kg: vec![1.023, 1.5217, 1.5213, 1.023],
        base_mass_kg: 2.2,
        column: ColumnSection { e_pa: 65.4e9, i_m4: 19.74e-11, a_m2: 2.54e-4, mass_per_length_kg_m: 1800.0 * 2.54e-4 },
        restraint: LevelRestraint::Grounded { k_nm_per_rad: 7.5e4 },
        column_mass: ColumnMass::Lumped,
        elements_per_storey: 4,
    };
    let full = lateral_hz(&spec);
    let asm = spec.assemble(BaseCondition::Fixed).unwrap();
    let red = frame::reduce_to_levels(&asm).unwrap();
    assert_eq!(red.dim(), 4);
    let f = frame::level_frequencies_hz(&red).unwrap();
    for i in 0..4 {
        assert!(((f[i] - full[i]) / full[i]).abs() < 1e-4, "mode {i}: {} vs {}", f[i], full[i]);
    }
    // Isolated: the base DOF is free, one rigid-body (zero) frequency.
    let iso = frame::reduce_to_levels(&spec.assemble(BaseCondition::Isolated).unwrap()).unwrap();
    assert_eq!(iso.dim(), 5);
    assert_eq!(iso.base_dof, Some(0));
    let fi = frame::level_frequencies_hz(&iso).unwrap();
    assert!(fi[0].abs() < 1e-3, "rigid-body mode {}", fi[0]);
    let col = 1800.0 * 2.54e-4 * 0.776;
    assert!((iso.total_mass_kg() - (2.2 + 1.023 * 2.0 + 1.5217 + 1.5213 + col)).abs() < 1e-9);
}
