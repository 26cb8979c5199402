//! The frame as a [`Structure`]: fixed base, or on roller bearings with the
//! bearing forces on the base DOF through R (Eq. 1). The one place where
//! the frame's matrices and the bearing meet to make the equations of
//! motion that `dynamics` integrates.

use bearing::BearingParams;
use frame::{Assembled, BaseCondition, FrameSpec, IsolatedDamping, LevelModel, Rayleigh};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use dynamics::{SolveError, Structure};

/// Which discretisation to integrate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Discretisation {
    /// One lateral DOF per level (Guyan-reduced): what we integrate.
    Levels,
    /// Every DOF of the frame elements (lateral, vertical, rotations), as in
    /// a plain FE model: stiff, used to show why the paper needed TR-BDF2.
    Full,
}

fn err(e: impl std::fmt::Display) -> SolveError {
    SolveError::Invalid(e.to_string())
}

/// Mass, stiffness and lateral influence vector of one model.
type Matrices = (DMatrix<f64>, DMatrix<f64>, DVector<f64>);

/// M, K, Gamma of one base condition in the chosen discretisation.
fn matrices(spec: &FrameSpec, base: BaseCondition, disc: Discretisation) -> Result<Matrices, SolveError> {
    let asm: Assembled = spec.assemble(base).map_err(err)?;
    match disc {
        Discretisation::Levels => {
            let lm: LevelModel = frame::reduce_to_levels(&asm).map_err(err)?;
            let g = lm.influence();
            Ok((lm.mass, lm.stiffness, g))
        }
        Discretisation::Full => {
            let g = asm.lateral_influence();
            Ok((asm.mass, asm.stiffness, g))
        }
    }
}

/// The fixed-base frame with Rayleigh damping.
pub fn fixed_base(spec: &FrameSpec, rayleigh: &Rayleigh, disc: Discretisation) -> Result<Structure, SolveError> {
    let (m, k, gamma) = matrices(spec, BaseCondition::Fixed, disc)?;
    let c = rayleigh.matrix(&m, &k);
    Ok(Structure { mass: m, damping: c, stiffness: k, gamma, bearing: None })
}

/// The frame on roller bearings: the base DOF (index 0) free, carrying the
/// base mass and the bearing forces.
pub fn on_bearings(
    spec: &FrameSpec,
    rayleigh: &Rayleigh,
    damping: IsolatedDamping,
    bearing: BearingParams,
    disc: Discretisation,
) -> Result<Structure, SolveError> {
    let (m, k, gamma) = matrices(spec, BaseCondition::Isolated, disc)?;
    // `FrameSpec::assemble` numbers the isolated model as the fixed one with
    // the base DOF first, so L = [-Gamma_fixed | I] maps it to the drifts.
    let (mf, kf, gf) = matrices(spec, BaseCondition::Fixed, disc)?;
    let n = m.nrows();
    if mf.nrows() + 1 != n {
        return Err(SolveError::Invalid("isolated model is not the fixed one plus a base DOF".into()));
    }
    let c = match damping {
        IsolatedDamping::SuperstructureRelative => {
            let mut l = DMatrix::zeros(n - 1, n);
            l.view_mut((0, 1), (n - 1, n - 1)).fill_with_identity();
            for i in 0..n - 1 {
                l[(i, 0)] = -gf[i];
            }
            let cf = rayleigh.matrix(&mf, &kf);
            l.transpose() * cf * &l
        }
        IsolatedDamping::RayleighWhole => rayleigh.matrix(&m, &k),
    };
    Ok(Structure { mass: m, damping: c, stiffness: k, gamma, bearing: Some((0, bearing)) })
}

/// A single bearing carrying its mass (Section 4.1): one DOF, no stiffness,
/// no viscous damping ("a system with one DOF without energy dissipation"),
/// as in the characterisation tests of Figs. 8-10.
pub fn single_bearing(b: BearingParams) -> Structure {
    Structure::single_dof(b.carried_mass_kg, 0.0, 0.0, Some(b))
}
