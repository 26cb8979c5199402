//! Generalised eigenproblem K phi = omega^2 M phi, mass-normalised modes.

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use serde::{Deserialize, Serialize};

use crate::FrameError;
use crate::assembly::{Assembled, DofKind};

/// Natural modes of an assembled model, sorted by frequency.
#[derive(Debug, Clone)]
pub struct Modes {
    /// Circular frequencies, rad/s.
    pub omega_rad_s: Vec<f64>,
    /// Mode shapes as columns over the model's DOFs, normalised so that
    /// phi^T M phi = 1 (units m / sqrt(kg) on translations).
    pub shapes: DMatrix<f64>,
    /// Share of each mode's kinetic energy carried by lateral DOFs (0..1).
    pub lateral_share: Vec<f64>,
}

/// One lateral (x-direction) mode, in the terms of Table 1 and Fig. 3.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct LateralMode {
    /// Natural frequency, Hz.
    pub frequency_hz: f64,
    /// Lateral displacement of levels 1..n in the mass-normalised shape.
    pub floor_shape: Vec<f64>,
    /// Participation factor Gamma_i = phi^T M r with r the lateral influence
    /// vector, sqrt(kg).
    pub participation: f64,
}

impl Modes {
    /// The natural frequency of mode `mode` (0-based, as `omega_rad_s`), Hz.
    pub fn frequency_hz(&self, mode: usize) -> f64 {
        self.omega_rad_s[mode] / (2.0 * std::f64::consts::PI)
    }
}

/// Solves the generalised symmetric eigenproblem.  DOFs that carry no mass
/// (rotations of a lumped-mass model) are condensed out statically first,
/// which is exact for them, and their mode components are recovered after.
///
/// ```
/// use frame::closed_form::{fixed_fixed_sway_stiffness, two_storey_shear_omegas};
/// use frame::{BaseCondition, ColumnMass, ColumnSection, FrameSpec, LevelRestraint};
/// // Massless columns and very stiff rotational springs: a two-storey shear
/// // building, whose frequencies have a closed form.
/// let column = ColumnSection { e_pa: 65.4e9, i_m4: 1.974e-10, a_m2: 2.54e-4, mass_per_length_kg_m: 0.0 };
/// let spec = FrameSpec {
///     storey_heights_m: vec![0.2, 0.25],
///     floor_masses_kg: vec![1.5, 1.0],
///     base_mass_kg: 0.0,
///     column,
///     restraint: LevelRestraint::Grounded { k_nm_per_rad: 1e12 },
///     column_mass: ColumnMass::Lumped,
///     elements_per_storey: 1,
/// };
/// let asm = spec.assemble(BaseCondition::Fixed)?;
/// let modes = frame::lateral_modes(&asm, &frame::solve(&asm)?, spec.storeys());
/// let ei = column.e_pa * column.i_m4;
/// let (k1, k2) = (fixed_fixed_sway_stiffness(ei, 0.2), fixed_fixed_sway_stiffness(ei, 0.25));
/// let exact = two_storey_shear_omegas(1.5, 1.0, k1, k2);
/// for (m, w) in modes.iter().zip(exact) {
///     assert!((2.0 * std::f64::consts::PI * m.frequency_hz / w - 1.0).abs() < 1e-6);
/// }
/// # Ok::<(), frame::FrameError>(())
/// ```
pub fn solve(model: &Assembled) -> Result<Modes, FrameError> {
    let n = model.mass.nrows();
    let scale = model.mass.diagonal().amax().max(f64::MIN_POSITIVE);
    let massless: Vec<usize> = (0..n).filter(|&i| model.mass.row(i).iter().all(|v| v.abs() <= 1e-14 * scale)).collect();
    let masters: Vec<usize> = (0..n).filter(|i| !massless.contains(i)).collect();

    // T maps master DOFs to all DOFs: u = T u_m.
    let t = if massless.is_empty() {
        DMatrix::identity(n, n)
    } else {
        let kss = model.stiffness.select_rows(&massless).select_columns(&massless);
        let ksm = model.stiffness.select_rows(&massless).select_columns(&masters);
        let lu = kss.lu();
        let g = lu.solve(&(-ksm)).ok_or(FrameError::Singular("stiffness of the massless DOFs"))?;
        let mut t = DMatrix::zeros(n, masters.len());
        for (c, &mi) in masters.iter().enumerate() {
            t[(mi, c)] = 1.0;
        }
        for (r, &si) in massless.iter().enumerate() {
            for c in 0..masters.len() {
                t[(si, c)] = g[(r, c)];
            }
        }
        t
    };
    let k = t.transpose() * &model.stiffness * &t;
    let m = t.transpose() * &model.mass * &t;

    // Cholesky M = L L^T turns the problem into a standard symmetric one.
    let chol = m.clone().cholesky().ok_or(FrameError::Singular("mass matrix"))?;
    let l = chol.l();
    let l_inv = l.clone().try_inverse().ok_or(FrameError::Singular("Cholesky factor of M"))?;
    let a = &l_inv * &k * l_inv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = SymmetricEigen::new(a);
    let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));

    let mut omega = Vec::with_capacity(order.len());
    let mut shapes = DMatrix::zeros(n, order.len());
    let mut lateral_share = Vec::with_capacity(order.len());
    for (c, &i) in order.iter().enumerate() {
        let lam = eig.eigenvalues[i];
        if lam < -1e-9 * eig.eigenvalues.amax() {
            return Err(FrameError::Singular("stiffness matrix is not positive (a mechanism)"));
        }
        omega.push(lam.max(0.0).sqrt());
        let v = eig.eigenvectors.column(i);
        let phi_m = l_inv.transpose() * v;
        let mut phi: DVector<f64> = &t * phi_m;
        // Sign convention: the top lateral component is positive.
        if let Some(top) = (0..n).rev().find(|&d| model.dofs[d].kind == DofKind::Lateral)
            && phi[top] < 0.0
        {
            phi = -phi;
        }
        let mphi = &model.mass * &phi;
        let total: f64 = phi.dot(&mphi);
        let lat: f64 = (0..n).filter(|&d| model.dofs[d].kind == DofKind::Lateral).map(|d| phi[d] * mphi[d]).sum();
        lateral_share.push(if total > 0.0 { lat / total } else { 0.0 });
        shapes.set_column(c, &phi);
    }
    Ok(Modes { omega_rad_s: omega, shapes, lateral_share })
}

/// The lateral modes (kinetic energy mostly in x), lowest first, with the
/// floor components that Fig. 3 draws.
pub fn lateral_modes(model: &Assembled, modes: &Modes, storeys: usize) -> Vec<LateralMode> {
    let levels = model.level_lateral_dofs(storeys);
    let r = model.lateral_influence();
    let mr = &model.mass * r;
    (0..modes.omega_rad_s.len())
        .filter(|&i| modes.lateral_share[i] > 0.5)
        .map(|i| {
            let phi = modes.shapes.column(i);
            LateralMode {
                frequency_hz: modes.frequency_hz(i),
                floor_shape: levels[1..].iter().map(|d| d.map_or(0.0, |d| phi[d])).collect(),
                participation: phi.dot(&mr),
            }
        })
        .collect()
}
