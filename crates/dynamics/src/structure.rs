//! Eq. (1) in the first-order form of Eqs. (6)-(7):
//! M u'' + C u' + K u + R H(u_b, u_b', y) = -M Gamma u_g'',
//! with u relative to the ground, H = f_s + f_Dr + f_Ds the bearing force on
//! the base DOF (Eqs. 2-5), and three energy integrals carried along.
//!
//! State layout: [u (n), u' (n), y, E_input, E_viscous, E_bearing], where y is
//! the auxiliary variable of Eq. (5) (unused without a bearing or with the
//! velocity-threshold friction model).

use bearing::BearingParams;
use nalgebra::{DMatrix, DVector};

use crate::excitation::GroundMotion;
use ode::fixed_size;
use ode::{ForcingChange, OdeSystem, SolveError};

/// The linear structure and, optionally, a bearing acting on one DOF.
#[derive(Debug, Clone)]
pub struct Structure {
    /// kg.
    pub mass: DMatrix<f64>,
    /// N s/m.
    pub damping: DMatrix<f64>,
    /// N/m.
    pub stiffness: DMatrix<f64>,
    /// Influence vector Gamma of Eq. (1).
    pub gamma: DVector<f64>,
    /// The DOF the bearing acts on (the vector R of Eq. 1 is its unit vector),
    /// and the bearing.
    pub bearing: Option<(usize, BearingParams)>,
}

impl Structure {
    /// One DOF: mass (kg), viscous damping (N s/m) and stiffness (N/m), the
    /// ground acting on it, and optionally a bearing under it.  The test
    /// problems with known solutions (a damped oscillator, a mass on a
    /// sloping surface with Coulomb friction) are built from it.
    pub fn single_dof(
        mass_kg: f64,
        damping_n_s_m: f64,
        stiffness_n_m: f64,
        bearing: Option<BearingParams>,
    ) -> Structure {
        Structure {
            mass: DMatrix::from_element(1, 1, mass_kg),
            damping: DMatrix::from_element(1, 1, damping_n_s_m),
            stiffness: DMatrix::from_element(1, 1, stiffness_n_m),
            gamma: DVector::from_element(1, 1.0),
            bearing: bearing.map(|b| (0, b)),
        }
    }
}

/// Initial state: displacements (m) and velocities (m/s) relative to the
/// ground, and the bearing's auxiliary variable y (m).
#[derive(Debug, Clone)]
pub struct InitialState {
    /// Displacement of each DOF relative to the ground, m.
    pub u_m: DVector<f64>,
    /// Velocity of each DOF relative to the ground, m/s.
    pub v_m_s: DVector<f64>,
    /// y of Eq. (5): 0 for a bearing at rest since installation; +-d after
    /// a pull in the + or - direction (the pre-slip spring is loaded).
    pub aux_m: f64,
}

impl InitialState {
    /// At rest, undisplaced.
    pub fn rest(n: usize) -> Self {
        InitialState { u_m: DVector::zeros(n), v_m_s: DVector::zeros(n), aux_m: 0.0 }
    }
}

/// Eq. (6) for an integrator, with M^-1 applied once.
pub struct System<'a> {
    pub(crate) s: &'a Structure,
    pub(crate) ground: &'a GroundMotion,
    pub(crate) n: usize,
    pub(crate) minv_k: DMatrix<f64>,
    pub(crate) minv_c: DMatrix<f64>,
    /// M^-1 R (zero without a bearing).
    pub(crate) minv_r: DVector<f64>,
    /// M Gamma, for the input energy.
    pub(crate) m_gamma: DVector<f64>,
    /// The fixed-size n x n product when n <= fixed_size::MAX.
    mul: Option<fixed_size::MulAcc>,
    /// The bearing's DOF and laws, with their constants worked out once.
    pub(crate) law: Option<(usize, bearing::Law)>,
    /// Whether the energy integrals are carried (three quadratures).
    pub(crate) energy: bool,
}

impl<'a> System<'a> {
    /// Eq. (6) of `s` under `ground`, with the energy integrals; an error
    /// if the matrices' sizes disagree, M is singular or the bearing is
    /// invalid.
    pub fn new(s: &'a Structure, ground: &'a GroundMotion) -> Result<Self, SolveError> {
        let n = s.mass.nrows();
        if s.damping.shape() != (n, n) || s.stiffness.shape() != (n, n) || s.gamma.len() != n {
            return Err(SolveError::Invalid("M, C, K and Gamma must have matching sizes".into()));
        }
        let lu = s.mass.clone().lu();
        let minv_k = lu.solve(&s.stiffness).ok_or_else(|| SolveError::Invalid("singular mass matrix".into()))?;
        let minv_c = lu.solve(&s.damping).ok_or_else(|| SolveError::Invalid("singular mass matrix".into()))?;
        let mut r = DVector::zeros(n);
        if let Some((dof, b)) = &s.bearing {
            if *dof >= n {
                return Err(SolveError::Invalid(format!("bearing DOF {dof} outside the {n} DOFs")));
            }
            b.validate().map_err(|e| SolveError::Invalid(e.to_string()))?;
            r[*dof] = 1.0;
        }
        let minv_r = lu.solve(&r).ok_or_else(|| SolveError::Invalid("singular mass matrix".into()))?;
        let m_gamma = &s.mass * &s.gamma;
        let mul = (n <= fixed_size::MAX).then(|| fixed_size::mul_acc_for(n));
        let law = s.bearing.as_ref().map(|(dof, b)| (*dof, b.law()));
        Ok(System { s, ground, n, minv_k, minv_c, minv_r, m_gamma, mul, law, energy: true })
    }

    /// The same system without the energy integrals, for runs that need
    /// only the response (the peak studies). The integrals are quadratures
    /// outside the error control, so the response is the same to the bit;
    /// they cost an eighth of an earthquake run (callgrind, 2026-12-15).
    pub fn without_energy(s: &'a Structure, ground: &'a GroundMotion) -> Result<Self, SolveError> {
        Ok(System { energy: false, ..System::new(s, ground)? })
    }

    /// y += alpha A x for an n x n matrix: the fixed-size kernel on the
    /// level models, nalgebra's product on the all-DOF one.
    pub(crate) fn product(&self, a: &DMatrix<f64>, x: &[f64], alpha: f64, y: &mut [f64]) {
        match self.mul {
            Some(mul) => mul(a.as_slice(), x, alpha, y),
            None => {
                let x = nalgebra::DVectorView::from_slice(x, x.len());
                nalgebra::DVectorViewMut::from_slice(y, self.n).gemv(alpha, a, &x, 1.0);
            }
        }
    }

    /// The bearing force H (N) and its gradient with respect to (u_b, u_b', y).
    fn bearing_force(&self, x: &DVector<f64>) -> (f64, [f64; 3]) {
        match &self.law {
            Some((dof, law)) => law.force_and_gradient(x[*dof], x[self.n + *dof], x[2 * self.n]),
            None => (0.0, [0.0; 3]),
        }
    }

    /// Eq. (1) solved for the accelerations, the one place it is written:
    /// u'' = -Gamma u_g'' - M^-1 R H - M^-1 (K u + C u') into `acc`, for the
    /// ground acceleration `ag` (m/s^2), the bearing force `h` (N), the
    /// displacements `u` (m) and velocities `v` (m/s) relative to the ground.
    /// TR-BDF2's right-hand side calls it at each state; the exact solver's
    /// regions (`regions.rs`, which use this file) call it on unit states, column by column
    /// of their matrices, since it is linear in (ag, h, u, v).
    pub(crate) fn accelerations(&self, ag: f64, h: f64, u: &[f64], v: &[f64], acc: &mut [f64]) {
        for ((a, g), r) in acc.iter_mut().zip(self.s.gamma.as_slice()).zip(self.minv_r.as_slice()) {
            *a = -g * ag - h * r;
        }
        self.product(&self.minv_k, u, -1.0, acc);
        self.product(&self.minv_c, v, -1.0, acc);
    }

    /// The state rates (u', u'', y') of x under the ground acceleration
    /// `ag` (m/s^2) into dx's first 2 n + 1 rows; returns the bearing
    /// force H, N. The integrators' hot path: slices and column updates,
    /// without nalgebra's dynamic-size products, whose set-up costs more
    /// than the arithmetic at n = 5 (callgrind).
    pub(crate) fn rates_under(&self, ag: f64, x: &[f64], dx: &mut [f64]) -> f64 {
        let n = self.n;
        let (du, rest) = dx.split_at_mut(n);
        du.copy_from_slice(&x[n..2 * n]);
        let (h, _) = self.bearing_force_n(x);
        self.accelerations(ag, h, &x[..n], &x[n..2 * n], &mut rest[..n]);
        dx[2 * n] = match &self.s.bearing {
            Some((dof, b)) => b.aux_rate(x[2 * n], x[n + *dof]),
            None => 0.0,
        };
        h
    }

    fn bearing_force_n(&self, x: &[f64]) -> (f64, f64) {
        let n = self.n;
        match &self.law {
            Some((dof, law)) => (law.force_n(x[*dof], x[n + *dof], x[2 * n]), x[n + *dof]),
            None => (0.0, 0.0),
        }
    }

    /// The state vector for an initial condition (energies zero, y = 0).
    pub fn initial(&self, init: &InitialState) -> Result<DVector<f64>, SolveError> {
        if init.u_m.len() != self.n || init.v_m_s.len() != self.n {
            return Err(SolveError::Invalid(format!(
                "initial state must have {} displacements and velocities",
                self.n
            )));
        }
        let mut x = DVector::zeros(self.dim());
        x.rows_mut(0, self.n).copy_from(&init.u_m);
        x.rows_mut(self.n, self.n).copy_from(&init.v_m_s);
        x[2 * self.n] = init.aux_m;
        Ok(x)
    }
}

impl OdeSystem for System<'_> {
    fn dim(&self) -> usize {
        2 * self.n + 1 + self.quadratures()
    }

    fn rhs(&self, t: f64, x: &DVector<f64>, dx: &mut DVector<f64>) {
        // The quadratures first: they use dx's first rows as scratch.
        if self.energy {
            self.quadrature_rates(t, x, dx);
        }
        self.state_rates(t, x, dx);
    }

    fn state_rates(&self, t: f64, x: &DVector<f64>, dx: &mut DVector<f64>) {
        self.rates_under(self.ground.accel(t), x.as_slice(), dx.as_mut_slice());
    }

    fn quadrature_rates(&self, t: f64, x: &DVector<f64>, dx: &mut DVector<f64>) {
        // The energy integrals only; C v is parked in dx's first rows.
        let n = self.n;
        let (x, dx) = (x.as_slice(), dx.as_mut_slice());
        let ag = self.ground.accel(t);
        let v = &x[n..2 * n];
        let cv = &mut dx[..n];
        cv.fill(0.0);
        self.product(&self.s.damping, v, 1.0, cv);
        let vcv: f64 = cv.iter().zip(v).map(|(c, v)| c * v).sum();
        let v_m_gamma: f64 = v.iter().zip(self.m_gamma.as_slice()).map(|(v, m)| v * m).sum();
        dx[2 * n + 1] = -ag * v_m_gamma;
        dx[2 * n + 2] = vcv;
        let (h, vb) = self.bearing_force_n(x);
        dx[2 * n + 3] = h * vb;
    }

    fn jacobian(&self, t: f64, x: &DVector<f64>, jac: &mut DMatrix<f64>) {
        let n = self.n;
        jac.fill(0.0);
        let v = x.rows(n, n);
        let ag = self.ground.accel(t);
        jac.view_mut((0, n), (n, n)).fill_with_identity();
        // -M^-1 K and -M^-1 C, copied without temporaries (hot path).
        for j in 0..n {
            for i in 0..n {
                jac[(n + i, j)] = -self.minv_k[(i, j)];
                jac[(n + i, n + j)] = -self.minv_c[(i, j)];
            }
        }
        for j in (0..n).filter(|_| self.energy) {
            // d(v^T C v)/dv = 2 C v (C symmetric).
            let cv_j = self.s.damping.row(j).iter().zip(v.iter()).map(|(a, b)| a * b).sum::<f64>();
            jac[(2 * n + 1, n + j)] = -ag * self.m_gamma[j];
            jac[(2 * n + 2, n + j)] = 2.0 * cv_j;
        }
        if let Some((dof, b)) = &self.s.bearing {
            let (h, [dh_du, dh_dv, dh_dy]) = self.bearing_force(x);
            let vb = v[*dof];
            for i in 0..n {
                jac[(n + i, *dof)] -= self.minv_r[i] * dh_du;
                jac[(n + i, n + *dof)] -= self.minv_r[i] * dh_dv;
                jac[(n + i, 2 * n)] -= self.minv_r[i] * dh_dy;
            }
            jac[(2 * n, n + *dof)] = b.aux_rate_slope(x[2 * n], vb);
            if !self.energy {
                return;
            }
            jac[(2 * n + 3, *dof)] = dh_du * vb;
            jac[(2 * n + 3, n + *dof)] = h + dh_dv * vb;
            jac[(2 * n + 3, 2 * n)] = dh_dy * vb;
        }
    }

    fn error_controlled(&self, i: usize) -> bool {
        // The energy integrals are quadratures: they do not feed back.
        i <= 2 * self.n
    }

    fn quadratures(&self) -> usize {
        if self.energy { 3 } else { 0 }
    }

    fn forcing_change(&self, t0: f64, t1: f64, dq: &mut DVector<f64>) -> ForcingChange {
        // Eq. (6): the ground enters as -Gamma u_g''(t) in the accelerations only.
        if matches!(self.ground, GroundMotion::None) {
            return ForcingChange::Unchanged;
        }
        let n = self.n;
        let dag = self.ground.accel(t1) - self.ground.accel(t0);
        if dag == 0.0 {
            return ForcingChange::Unchanged;
        }
        let dq = dq.as_mut_slice();
        dq[..n].fill(0.0);
        for (d, g) in dq[n..2 * n].iter_mut().zip(self.s.gamma.as_slice()) {
            *d = -g * dag;
        }
        dq[2 * n] = 0.0;
        ForcingChange::Changed
    }

    fn second_order(&self) -> usize {
        // x = [u, u', y, ...]: Eq. (6)'s first block row is u' = u'.
        self.n
    }

    fn next_breakpoint(&self, t: f64) -> Option<f64> {
        self.ground.next_kink_s(t)
    }

    fn affine_piece(&self, x: &DVector<f64>) -> Option<u64> {
        // M, C, K are constant and the ground motion enters additively, so
        // only the bearing's laws make f piecewise affine.
        Some(match &self.s.bearing {
            Some((dof, b)) => u64::from(b.affine_piece(x[*dof], x[self.n + *dof], x[2 * self.n])),
            None => 0,
        })
    }
}
