//! The frame reduced to one lateral DOF per level, the form Eq. (1) is
//! integrated in: M and K over [u_0 (base, if free), u_1, ..., u_n].
//!
//! Static (Guyan 1965) condensation: the other DOFs (rotations, interior
//! nodes, vertical) follow the level DOFs quasi-statically.  It is exact for
//! the stiffness and, for this frame whose columns carry 7 % of the mass, it
//! moves the first four frequencies by less than 0.01 % (tested).  It also
//! removes the kHz rotational and axial modes that make the full model stiff.

use nalgebra::{DMatrix, DVector};

use crate::FrameError;
use crate::assembly::{Assembled, DofKind};

/// M and K on the level lateral DOFs, with their heights (m).
#[derive(Debug, Clone)]
pub struct LevelModel {
    /// Mass matrix on the level lateral DOFs, kg.
    pub mass: DMatrix<f64>,
    /// Stiffness matrix on the level lateral DOFs (Guyan-reduced), N/m.
    pub stiffness: DMatrix<f64>,
    /// Height above the base of each DOF, m.
    pub heights_m: Vec<f64>,
    /// Level of each DOF (0 = base).
    pub levels: Vec<usize>,
    /// Index of the base DOF, when the base is free.
    pub base_dof: Option<usize>,
}

impl LevelModel {
    /// Number of DOFs.
    pub fn dim(&self) -> usize {
        self.mass.nrows()
    }

    /// Influence vector Gamma of Eq. (1): ones (all DOFs are lateral).
    pub fn influence(&self) -> DVector<f64> {
        DVector::from_element(self.dim(), 1.0)
    }

    /// Total mass moving laterally, Gamma^T M Gamma, kg.
    pub fn total_mass_kg(&self) -> f64 {
        let g = self.influence();
        g.dot(&(&self.mass * &g))
    }
}

/// Guyan-reduces an assembled model onto its level lateral DOFs.
pub fn reduce_to_levels(model: &Assembled) -> Result<LevelModel, FrameError> {
    let n = model.dofs.len();
    let masters: Vec<usize> =
        (0..n).filter(|&i| model.dofs[i].kind == DofKind::Lateral && model.dofs[i].level.is_some()).collect();
    let slaves: Vec<usize> = (0..n).filter(|i| !masters.contains(i)).collect();
    let mut t = DMatrix::zeros(n, masters.len());
    for (c, &m) in masters.iter().enumerate() {
        t[(m, c)] = 1.0;
    }
    if !slaves.is_empty() {
        let kss = model.stiffness.select_rows(&slaves).select_columns(&slaves);
        let ksm = model.stiffness.select_rows(&slaves).select_columns(&masters);
        // Vertical DOFs have no coupling and their own stiffness, so K_ss is
        // regular whenever the frame is not a mechanism.
        let g = kss.lu().solve(&(-ksm)).ok_or(FrameError::Singular("stiffness of the condensed DOFs"))?;
        for (r, &s) in slaves.iter().enumerate() {
            for c in 0..masters.len() {
                t[(s, c)] = g[(r, c)];
            }
        }
    }
    let mass = t.transpose() * &model.mass * &t;
    let stiffness = t.transpose() * &model.stiffness * &t;
    let sym = |m: DMatrix<f64>| (&m + m.transpose()) * 0.5;
    let levels: Vec<usize> = masters.iter().map(|&i| model.dofs[i].level.expect("masters are level DOFs")).collect();
    Ok(LevelModel {
        mass: sym(mass),
        stiffness: sym(stiffness),
        heights_m: masters.iter().map(|&i| model.dofs[i].height_m).collect(),
        base_dof: levels.iter().position(|&l| l == 0),
        levels,
    })
}

/// Natural frequencies (Hz) of a level model, ascending.
pub fn level_frequencies_hz(model: &LevelModel) -> Result<Vec<f64>, FrameError> {
    let chol = model.mass.clone().cholesky().ok_or(FrameError::Singular("reduced mass matrix"))?;
    let l_inv = chol.l().try_inverse().ok_or(FrameError::Singular("Cholesky factor"))?;
    let a = &l_inv * &model.stiffness * l_inv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let mut ev: Vec<f64> =
        a.symmetric_eigenvalues().iter().map(|l| l.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)).collect();
    ev.sort_by(f64::total_cmp);
    Ok(ev)
}
