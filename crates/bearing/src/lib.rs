//! The roller bearing of Section 4 (Fig. 6a): restoring force (Eq. 2),
//! rolling friction (Eq. 3) and sliding friction (Eq. 4), with the sign
//! function replaced by the saturating function f1 of Eq. (5).
//!
//! Pure functions of the bearing's state; no I/O, no integration.

#![warn(missing_docs)]

pub mod cycle_fit;

use serde::{Deserialize, Serialize};

/// Standard gravity, m/s^2.
pub const G: f64 = 9.80665;

/// How Sng(u_b') of the friction laws, Eqs. (3)-(4), is regularised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FrictionModel {
    /// Eq. (5) applied to an auxiliary displacement y that follows u_b
    /// elastically within +-d and stops growing beyond (elastic-perfectly-
    /// plastic pre-slip of size d): y' = u_b' unless |y| >= d and y u_b' > 0.
    PreSlip,
    /// Eq. (5) applied to the velocity, with d / 1 s as the velocity
    /// threshold: Sng(v) ~ f1(v * 1 s).  No auxiliary variable.
    VelocityThreshold,
}

/// Parameters of one bearing (or of the set of bearings under a building,
/// acting together on the base DOF).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BearingParams {
    /// Slope of the sloping surfaces, rad.
    pub theta_rad: f64,
    /// Rolling friction coefficient mu_r (-).
    pub mu_r: f64,
    /// Sliding friction force mu_s N of the energy-dissipation device, N
    /// (0 when there is none).
    pub sliding_force_n: f64,
    /// "Yield" displacement d of Eq. (5), m.
    pub d_m: f64,
    /// Mass m_t whose weight the bearing carries, kg.
    pub carried_mass_kg: f64,
    /// How Sng of the rolling friction, Eq. (3), is regularised.
    pub friction: FrictionModel,
    /// How Sng of the sliding device's friction, Eq. (4), is regularised.
    /// The paper's Eq. (5) has one d and one y for both, which is
    /// `friction`; the alternative is a reading Table 2 scores.  With
    /// `friction` = velocity threshold no y is tracked, so this must then be
    /// the velocity threshold too.
    pub sliding_friction: FrictionModel,
}

/// What is wrong with a bearing's parameters.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BearingError {
    /// A parameter outside its physical range.
    #[error("bearing parameter `{field}`: {reason}")]
    Invalid {
        /// The parameter's name.
        field: &'static str,
        /// Its value and the range it must lie in.
        reason: String,
    },
}

/// What is wrong with a slope of `theta_rad`, if anything: it must lie in
/// (0, 45) deg (Eq. 2's sin theta; a steeper surface would lift the rollers
/// rather than roll them). The one check of theta, for the bearing's own
/// validation and for the files that give it.
pub fn theta_problem(theta_rad: f64) -> Option<String> {
    let within = theta_rad.is_finite() && theta_rad > 0.0 && theta_rad < std::f64::consts::FRAC_PI_4;
    (!within).then(|| format!("must lie in (0, 45) deg, got {} deg", theta_rad.to_degrees()))
}

/// The restoring plateau of Eq. (2) as a share of the carried weight,
/// 0.5 sin(theta): the most acceleration the slopes transmit, in g.
pub fn plateau_g(theta_rad: f64) -> f64 {
    0.5 * theta_rad.sin()
}

/// Coulomb's ratio of successive turning amplitudes of a free vibration on
/// a constant-force slope with friction coefficient `mu` (the amplitude
/// shrinks by (p - mu) / (p + mu) per half cycle, p = 0.5 sin(theta)).
pub fn coulomb_decay_ratio(theta_rad: f64, mu: f64) -> f64 {
    let p = plateau_g(theta_rad);
    (p - mu) / (p + mu)
}

/// f1 of Eq. (5) with k_y = 1/d: 1 above d, y/d between, -1 below -d.
pub fn f1(y: f64, d: f64) -> f64 {
    (y / d).clamp(-1.0, 1.0)
}

/// d f1 / d y.
pub fn f1_slope(y: f64, d: f64) -> f64 {
    if y.abs() < d { 1.0 / d } else { 0.0 }
}

impl BearingParams {
    /// Checks every parameter's range, naming the first one outside it.
    pub fn validate(&self) -> Result<(), BearingError> {
        let bad = |field, reason: String| Err(BearingError::Invalid { field, reason });
        if let Some(reason) = theta_problem(self.theta_rad) {
            return bad("theta", reason);
        }
        if !(self.mu_r.is_finite() && (0.0..1.0).contains(&self.mu_r)) {
            return bad("mu_r", format!("must lie in [0, 1), got {}", self.mu_r));
        }
        if !(self.sliding_force_n.is_finite() && self.sliding_force_n >= 0.0) {
            return bad("sliding_force", format!("must be >= 0 N, got {}", self.sliding_force_n));
        }
        if !(self.d_m.is_finite() && self.d_m > 0.0) {
            return bad("d", format!("must be > 0 m, got {}", self.d_m));
        }
        if self.friction == FrictionModel::VelocityThreshold && self.sliding_friction == FrictionModel::PreSlip {
            return bad(
                "sliding_friction",
                "pre-slip needs the auxiliary y, which the velocity-threshold rolling friction does not track".into(),
            );
        }
        if !(self.carried_mass_kg.is_finite() && self.carried_mass_kg > 0.0) {
            return bad("carried_mass", format!("must be > 0 kg, got {}", self.carried_mass_kg));
        }
        // A sliding force above the weight it acts under is a friction
        // coefficient above 1: no sliding device has one, and the run would
        // switch stick and slip at every step (1e9 N once asked for 418 GB).
        if self.sliding_force_n > self.carried_mass_kg * G {
            return bad(
                "sliding_force",
                format!(
                    "{} N is more than the carried weight m_t g = {:.4} N (a sliding coefficient above 1)",
                    self.sliding_force_n,
                    self.carried_mass_kg * G
                ),
            );
        }
        Ok(())
    }

    /// Plateau of the restoring force, 0.5 m_t g sin(theta), N (Eq. 2).
    ///
    /// ```
    /// // The paper's bearing (Section 4.1): 7.58 kg on a 5-degree slope, a
    /// // plateau of about 3.2 N.
    /// let b = bearing::BearingParams {
    ///     theta_rad: 5f64.to_radians(),
    ///     mu_r: 0.005,
    ///     sliding_force_n: 0.0,
    ///     d_m: 1.2e-3,
    ///     carried_mass_kg: 7.58,
    ///     friction: bearing::FrictionModel::PreSlip,
    ///     sliding_friction: bearing::FrictionModel::VelocityThreshold,
    /// };
    /// assert!((b.restoring_force_max_n() - 3.24).abs() < 0.01);
    /// // Eq. (2) with f1 of Eq. (5): linear within +-d, the plateau beyond.
    /// assert!((b.restoring_force_n(0.6e-3) - 0.5 * b.restoring_force_max_n()).abs() < 1e-12);
    /// assert_eq!(b.restoring_force_n(0.02), b.restoring_force_max_n());
    /// ```
    pub fn restoring_force_max_n(&self) -> f64 {
        self.carried_mass_kg * G * plateau_g(self.theta_rad)
    }

    /// Plateau of the friction force, mu_r m_t g + mu_s N, N (Eqs. 3-4).
    pub fn friction_force_max_n(&self) -> f64 {
        self.mu_r * self.carried_mass_kg * G + self.sliding_force_n
    }

    /// The force laws with their plateaus worked out once (see [`Law`]).
    pub fn law(&self) -> Law {
        let rolling = self.mu_r * self.carried_mass_kg * G;
        let (preslip_max_n, velocity_max_n) = match (self.friction, self.sliding_friction) {
            (FrictionModel::PreSlip, FrictionModel::PreSlip) => (self.friction_force_max_n(), 0.0),
            (FrictionModel::PreSlip, FrictionModel::VelocityThreshold) => (rolling, self.sliding_force_n),
            (FrictionModel::VelocityThreshold, _) => (0.0, self.friction_force_max_n()),
        };
        Law { params: *self, restoring_max_n: self.restoring_force_max_n(), preslip_max_n, velocity_max_n }
    }

    /// Restoring force f_s(u_b), N (Eq. 2 with Sng -> f1).
    pub fn restoring_force_n(&self, u_m: f64) -> f64 {
        self.law().restoring_force_n(u_m)
    }

    /// d f_s / d u_b, N/m.
    pub fn restoring_stiffness_n_per_m(&self, u_m: f64) -> f64 {
        self.restoring_force_max_n() * f1_slope(u_m, self.d_m)
    }

    /// Potential energy of the restoring force, integral of f_s du from 0, J.
    pub fn restoring_potential_j(&self, u_m: f64) -> f64 {
        let fmax = self.restoring_force_max_n();
        let d = self.d_m;
        if u_m.abs() <= d { 0.5 * fmax * u_m * u_m / d } else { fmax * (u_m.abs() - 0.5 * d) }
    }

    /// Friction force f_Dr + f_Ds, N, from the auxiliary variable `y` (pre-slip
    /// model) or from the velocity `v_m_s` (velocity-threshold model).
    pub fn friction_force_n(&self, y_m: f64, v_m_s: f64) -> f64 {
        self.law().friction_force_n(y_m, v_m_s)
    }

    /// Partial derivatives of the friction force with respect to y and v.
    pub fn friction_gradient(&self, y_m: f64, v_m_s: f64) -> (f64, f64) {
        self.law().friction_gradient(y_m, v_m_s)
    }

    /// y' of the pre-slip model: the auxiliary displacement follows u_b' while
    /// inside +-d or moving back towards zero.  Zero for the velocity model.
    pub fn aux_rate(&self, y_m: f64, v_m_s: f64) -> f64 {
        match self.friction {
            FrictionModel::PreSlip => {
                if y_m.abs() >= self.d_m && y_m * v_m_s > 0.0 {
                    0.0
                } else {
                    v_m_s
                }
            }
            FrictionModel::VelocityThreshold => 0.0,
        }
    }

    /// d y' / d v (the rate does not depend on y except at the switch).
    pub fn aux_rate_slope(&self, y_m: f64, v_m_s: f64) -> f64 {
        match self.friction {
            FrictionModel::PreSlip => {
                if y_m.abs() >= self.d_m && y_m * v_m_s > 0.0 {
                    0.0
                } else {
                    1.0
                }
            }
            FrictionModel::VelocityThreshold => 0.0,
        }
    }

    /// Elastic energy held in the pre-slip spring, J (recoverable, so not
    /// dissipated): F_max y^2 / (2 d) for |y| <= d.
    pub fn preslip_energy_j(&self, y_m: f64) -> f64 {
        let y = y_m.clamp(-self.d_m, self.d_m);
        0.5 * self.law().preslip_max_n * y * y / self.d_m
    }

    /// Which piece of the piecewise-affine laws (u_b, u_b', y) lies on: a
    /// number that is the same for two states exactly when the force H and
    /// the pre-slip rate y' are the same affine function of the state at
    /// both (each piece is convex: a slab of |u_b| against d, of |y| or
    /// |u_b'| against d, and for a saturated y the sign of y u_b').
    /// Integrators use it to know when a Newton step with the current
    /// Jacobian is exact.
    pub fn affine_piece(&self, u_m: f64, v_m_s: f64, y_m: f64) -> u8 {
        // 0 below -d, 1 strictly inside, 2 at or above +d (f1_slope's test).
        let class = |x: f64| {
            if x.abs() < self.d_m {
                1
            } else if x > 0.0 {
                2
            } else {
                0
            }
        };
        let preslip = || {
            let c = class(y_m);
            // Saturated: y' = 0 while pushed further out, y' = u_b' otherwise.
            if c == 1 { 1 } else { c + 3 * u8::from(y_m * v_m_s > 0.0) }
        };
        let friction = match (self.friction, self.sliding_friction) {
            (FrictionModel::PreSlip, FrictionModel::PreSlip) => preslip(),
            (FrictionModel::PreSlip, FrictionModel::VelocityThreshold) if self.sliding_force_n > 0.0 => {
                preslip() + 6 * class(v_m_s)
            }
            (FrictionModel::PreSlip, FrictionModel::VelocityThreshold) => preslip(),
            (FrictionModel::VelocityThreshold, _) => class(v_m_s),
        };
        class(u_m) * 18 + friction
    }

    /// Total bearing force H = f_s + f_D (Eq. 1), N.
    pub fn force_n(&self, u_m: f64, v_m_s: f64, y_m: f64) -> f64 {
        self.law().force_n(u_m, v_m_s, y_m)
    }

    /// Total bearing force H = f_s + f_D (Eq. 1) and its derivatives with
    /// respect to (u_b, u_b', y).
    pub fn force_and_gradient(&self, u_m: f64, v_m_s: f64, y_m: f64) -> (f64, [f64; 3]) {
        self.law().force_and_gradient(u_m, v_m_s, y_m)
    }
}

/// The bearing's force laws (Eqs. 2-5) with their plateaus worked out once:
/// what a simulation evaluates at every step, without the sine of theta
/// that [`BearingParams`] computes per call (a twentieth of a Fig. 11
/// run's instructions, callgrind).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Law {
    params: BearingParams,
    /// 0.5 m_t g sin(theta), N.
    restoring_max_n: f64,
    /// The plateaus of mu_r m_t g + mu_s N regularised by the pre-slip y and
    /// by the velocity threshold (see `friction` and `sliding_friction`), N.
    preslip_max_n: f64,
    velocity_max_n: f64,
}

impl Law {
    /// The parameters the law was worked out from.
    pub fn params(&self) -> &BearingParams {
        &self.params
    }

    /// The plateau of the restoring force, 0.5 m_t g sin(theta), N (Eq. 2).
    pub fn restoring_max_n(&self) -> f64 {
        self.restoring_max_n
    }

    /// The plateau of the friction regularised by the pre-slip y, N (0
    /// when none is).
    pub fn preslip_max_n(&self) -> f64 {
        self.preslip_max_n
    }

    /// The plateau of the friction regularised by the velocity threshold
    /// d / 1 s, N (0 when none is).
    pub fn velocity_max_n(&self) -> f64 {
        self.velocity_max_n
    }

    /// Restoring force f_s(u_b), N (Eq. 2 with Sng -> f1).
    pub fn restoring_force_n(&self, u_m: f64) -> f64 {
        self.restoring_max_n * f1(u_m, self.params.d_m)
    }

    /// Friction force f_Dr + f_Ds, N (Eqs. 3-4 with Sng -> f1).
    pub fn friction_force_n(&self, y_m: f64, v_m_s: f64) -> f64 {
        let d = self.params.d_m;
        // The velocity threshold reads d as d / 1 s.
        match (self.preslip_max_n > 0.0, self.velocity_max_n > 0.0) {
            (true, false) => self.preslip_max_n * f1(y_m, d),
            (false, true) => self.velocity_max_n * f1(v_m_s * 1.0, d),
            (true, true) => self.preslip_max_n * f1(y_m, d) + self.velocity_max_n * f1(v_m_s * 1.0, d),
            (false, false) => 0.0,
        }
    }

    /// Partial derivatives of the friction force with respect to y and v.
    pub fn friction_gradient(&self, y_m: f64, v_m_s: f64) -> (f64, f64) {
        let d = self.params.d_m;
        (self.preslip_max_n * f1_slope(y_m, d), self.velocity_max_n * f1_slope(v_m_s, d))
    }

    /// Total bearing force H = f_s + f_D (Eq. 1), N.
    pub fn force_n(&self, u_m: f64, v_m_s: f64, y_m: f64) -> f64 {
        self.restoring_force_n(u_m) + self.friction_force_n(y_m, v_m_s)
    }

    /// H and its derivatives with respect to (u_b, u_b', y).
    pub fn force_and_gradient(&self, u_m: f64, v_m_s: f64, y_m: f64) -> (f64, [f64; 3]) {
        let (dfd_dy, dfd_dv) = self.friction_gradient(y_m, v_m_s);
        (self.force_n(u_m, v_m_s, y_m), [self.restoring_max_n * f1_slope(u_m, self.params.d_m), dfd_dv, dfd_dy])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> BearingParams {
        BearingParams {
            theta_rad: 5f64.to_radians(),
            mu_r: 0.005,
            sliding_force_n: 0.0,
            d_m: 1.2e-3,
            carried_mass_kg: 7.58,
            friction: FrictionModel::PreSlip,
            sliding_friction: FrictionModel::PreSlip,
        }
    }

    /// The sliding device regularised by the velocity threshold, the
    /// rolling friction by the pre-slip y: each plateau follows its own
    /// variable.
    #[test]
    fn mixed_regularisation_splits_the_plateaus() {
        let b = BearingParams { sliding_force_n: 0.8, sliding_friction: FrictionModel::VelocityThreshold, ..p() };
        let rolling = b.mu_r * b.carried_mass_kg * G;
        let (y, v) = (0.3e-3, -0.6e-3);
        let f = b.friction_force_n(y, v);
        assert!((f - (rolling * y / b.d_m + 0.8 * v / b.d_m)).abs() < 1e-12, "{f}");
        let (dy, dv) = b.friction_gradient(y, v);
        assert!((dy - rolling / b.d_m).abs() < 1e-9 && (dv - 0.8 / b.d_m).abs() < 1e-9);
        // Only the rolling part loads the pre-slip spring.
        assert!((b.preslip_energy_j(b.d_m) - 0.5 * rolling * b.d_m).abs() < 1e-15);
        let bad = BearingParams {
            friction: FrictionModel::VelocityThreshold,
            sliding_friction: FrictionModel::PreSlip,
            ..p()
        };
        assert!(matches!(bad.validate(), Err(BearingError::Invalid { field: "sliding_friction", .. })));
    }

    #[test]
    fn f1_is_eq5() {
        assert_eq!(f1(2.0, 1.0), 1.0);
        assert_eq!(f1(-2.0, 1.0), -1.0);
        assert_eq!(f1(0.5, 1.0), 0.5);
    }

    #[test]
    fn restoring_force_plateau_is_section_4_value() {
        // 0.5 * 7.58 kg * g * sin 5 deg = 3.24 N (the text's "3.2 N").
        let f = p().restoring_force_n(0.03);
        assert!((f - 0.5 * 7.58 * G * 5f64.to_radians().sin()).abs() < 1e-12);
        assert!((f - 3.24).abs() < 0.01);
    }

    #[test]
    fn potential_is_the_integral_of_the_force() {
        let b = p();
        let n = 20000;
        let u_end = 0.01;
        let mut w = 0.0;
        for i in 0..n {
            let u = (i as f64 + 0.5) / n as f64 * u_end;
            w += b.restoring_force_n(u) * u_end / n as f64;
        }
        assert!((w - b.restoring_potential_j(u_end)).abs() < 1e-9);
    }

    #[test]
    fn preslip_stops_at_d_and_releases_on_reversal() {
        let b = p();
        assert_eq!(b.aux_rate(1.2e-3, 0.1), 0.0);
        assert_eq!(b.aux_rate(1.2e-3, -0.1), -0.1);
        assert_eq!(b.aux_rate(0.0, 0.1), 0.1);
    }

    #[test]
    fn bad_parameters_are_rejected() {
        let mut b = p();
        b.d_m = 0.0;
        assert!(b.validate().is_err());
        let mut b = p();
        b.theta_rad = 1.0;
        assert!(b.validate().is_err());
        assert!(p().validate().is_ok());
    }
}
