//! The first-order form of Eq. (1): Eqs. (6)-(7).

use nalgebra::{DMatrix, DVector};

use crate::FrameError;

/// x' = A1 x + A2 H + A3 u_g''  (Eq. 6), with x = [u; u'].
///
/// Eq. (7) prints A3 = [0; -M Gamma]; premultiplying Eq. (1) by M^-1 gives
/// [0; -Gamma], which is what we use.  A2 carries the minus sign of the
/// bearing forces moved to the right-hand side of Eq. (1), so that
/// H = f_s + f_Dr + f_Ds is the force the bearing exerts against u_b.
#[derive(Debug, Clone)]
pub struct StateSpace {
    /// The state matrix [0 I; -M^-1 K  -M^-1 C].
    pub a1: DMatrix<f64>,
    /// The bearing force's column [0; -M^-1 R].
    pub a2: DVector<f64>,
    /// The ground acceleration's column [0; -Gamma].
    pub a3: DVector<f64>,
}

/// Builds Eq. (7) from M, C, K, the influence vector Gamma and the bearing
/// position vector R (zero for the fixed base).
pub fn state_space(
    mass: &DMatrix<f64>,
    damping: &DMatrix<f64>,
    stiffness: &DMatrix<f64>,
    gamma: &DVector<f64>,
    r: &DVector<f64>,
) -> Result<StateSpace, FrameError> {
    let n = mass.nrows();
    let lu = mass.clone().lu();
    let minv_k = lu.solve(stiffness).ok_or(FrameError::Singular("mass matrix"))?;
    let minv_c = lu.solve(damping).ok_or(FrameError::Singular("mass matrix"))?;
    let minv_r = lu.solve(r).ok_or(FrameError::Singular("mass matrix"))?;
    let mut a1 = DMatrix::zeros(2 * n, 2 * n);
    a1.view_mut((0, n), (n, n)).fill_with_identity();
    a1.view_mut((n, 0), (n, n)).copy_from(&(-minv_k));
    a1.view_mut((n, n), (n, n)).copy_from(&(-minv_c));
    let mut a2 = DVector::zeros(2 * n);
    a2.rows_mut(n, n).copy_from(&(-minv_r));
    let mut a3 = DVector::zeros(2 * n);
    a3.rows_mut(n, n).copy_from(&(-gamma));
    Ok(StateSpace { a1, a2, a3 })
}
