//! The building on roller bearings, built from its parameters in one place:
//! [`from_files`] turns the files' checked SI values, under their readings,
//! into the frame, its damping and the bearings; [`equations`] assembles the
//! equations of motion (M, C, K, Gamma and the bearing on the base DOF,
//! Eq. 1) that `dynamics` integrates.
//!
//! [`Building`] holds the frame (any number of storeys), its fixed-base
//! lateral modes (solved once) and the Rayleigh damping anchored to the
//! measured damping ratios (Section 2); from it come the structures that
//! [`dynamics`] integrates, fixed at the base or on bearings (Eq. 1), and the
//! bearing that carries it (Eqs. 2-5). The files of `data/` (or a user's
//! own, in the same layout) enter through [`Building::from_file`] and
//! [`Building::bearing`]; code that has its own [`frame::FrameSpec`] calls
//! [`Building::new`].
//!
//! ```
//! use model::Building;
//! use frame::{ColumnMass, ColumnSection, FrameSpec, LevelRestraint, Rayleigh};
//!
//! // A two-storey frame of steel columns with rigid joints.
//! let spec = FrameSpec {
//!     storey_heights_m: vec![3.0, 3.0],
//!     floor_masses_kg: vec![2.0e4, 1.5e4],
//!     base_mass_kg: 1.0e4,
//!     column: ColumnSection { e_pa: 2.1e11, i_m4: 4.0e-4, a_m2: 1.0e-2, mass_per_length_kg_m: 80.0 },
//!     restraint: LevelRestraint::Grounded { k_nm_per_rad: 1.0e12 },
//!     column_mass: ColumnMass::Lumped,
//!     elements_per_storey: 2,
//! };
//! let b = Building::new(spec, |omegas| Rayleigh::from_anchors(omegas[0], 0.02, omegas[1], 0.02).map_err(Into::into)).unwrap();
//! assert_eq!(b.modes.len(), 2);
//! assert!(b.modes[0].frequency_hz < b.modes[1].frequency_hz);
//! ```

#![warn(missing_docs)]

pub mod equations;
pub mod friction_fit;
pub mod from_files;
pub mod update;

use bearing::BearingParams;
use dynamics::{InitialState, Structure};
use equations::{Discretisation, fixed_base, on_bearings};
use frame::{BaseCondition, ColumnMass, FrameSpec, IsolatedDamping, LateralMode, Rayleigh};
use nalgebra::DVector;
use params::bearing_file::{BearingFile, BearingReadings, Pull};
use params::building_file::{BuildingFile, Readings};

/// What can go wrong building the model, with the part that failed.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// A parameter file's value.
    #[error(transparent)]
    Param(#[from] params::ParamError),
    /// The frame's assembly or eigen-analysis.
    #[error("the frame: {0}")]
    Frame(#[from] frame::FrameError),
    /// The structure built from the frame.
    #[error("the structure: {0}")]
    Structure(#[from] dynamics::SolveError),
    /// Model updating cannot run on what it was given.
    #[error("model updating: {0}")]
    Update(String),
}

/// The frame, its fixed-base modes and its damping.
#[derive(Debug, Clone)]
pub struct Building {
    /// The frame as the readings make it.
    pub spec: FrameSpec,
    /// Rayleigh damping of the fixed-base frame.
    pub rayleigh: Rayleigh,
    /// Fixed-base sway modes, lowest first, one per storey.
    pub modes: Vec<LateralMode>,
    /// Mass above the rollers (base plate, floors, columns) of the level
    /// model, kg: what the bearings carry.
    pub total_mass_kg: f64,
}

impl Building {
    /// The building of a parsed building file under its own readings.
    pub fn from_file(file: &BuildingFile) -> Result<Building, ModelError> {
        Building::with_readings(file, &file.readings)
    }

    /// The building of a parsed building file under other readings (the
    /// alternatives the report scores).
    pub fn with_readings(file: &BuildingFile, readings: &Readings) -> Result<Building, ModelError> {
        let spec = from_files::frame_spec(file, readings)?;
        Building::new(spec, |omegas| Ok(from_files::rayleigh(file, &readings.rayleigh, omegas)?))
    }

    /// The building of a frame; `rayleigh` receives the fixed-base circular
    /// frequencies (rad/s, lowest first) and returns the damping.
    pub fn new(
        spec: FrameSpec,
        rayleigh: impl FnOnce(&[f64]) -> Result<Rayleigh, ModelError>,
    ) -> Result<Building, ModelError> {
        let asm = spec.assemble(BaseCondition::Fixed)?;
        let solved = frame::solve(&asm)?;
        // The lowest mode per storey: the sway modes. Above them, a column
        // meshed with several elements has its own local modes.
        let mut modes = frame::lateral_modes(&asm, &solved, spec.storeys());
        modes.truncate(spec.storeys());
        let omegas: Vec<f64> = modes.iter().map(|m| 2.0 * std::f64::consts::PI * m.frequency_hz).collect();
        let rayleigh = rayleigh(&omegas)?;
        let total_mass_kg = frame::reduce_to_levels(&spec.assemble(BaseCondition::Isolated)?)?.total_mass_kg();
        Ok(Building { spec, rayleigh, modes, total_mass_kg })
    }

    /// Number of storeys.
    pub fn storeys(&self) -> usize {
        self.spec.storeys()
    }

    /// The frame fixed at its base.
    pub fn fixed(&self, disc: Discretisation) -> Result<Structure, ModelError> {
        Ok(fixed_base(&self.spec_for(disc), &self.rayleigh, disc)?)
    }

    /// The frame on `bearing`, its base DOF (index 0) free.
    pub fn on_bearings(
        &self,
        bearing: BearingParams,
        damping: IsolatedDamping,
        disc: Discretisation,
    ) -> Result<Structure, ModelError> {
        Ok(on_bearings(&self.spec_for(disc), &self.rayleigh, damping, bearing, disc)?)
    }

    /// The bearing of a parsed bearing file under this building (Figs.
    /// 11-12): the carried mass m_t follows `readings.isolated_mass`.
    pub fn bearing(&self, file: &BearingFile, readings: &BearingReadings) -> Result<BearingParams, ModelError> {
        Ok(from_files::isolated_bearing(file, readings, self.total_mass_kg, self.spec.base_mass_kg)?)
    }

    /// The spec integrated in `disc`: the full FE model keeps every DOF's
    /// consistent mass (a plain FE model, to show its stiffness); the level
    /// model lumps as the readings say.
    fn spec_for(&self, disc: Discretisation) -> FrameSpec {
        let mut spec = self.spec.clone();
        if disc == Discretisation::Full {
            spec.column_mass = ColumnMass::Consistent;
        }
        spec
    }
}

/// The method a file's `[solver]` names: exact, or TR-BDF2 (or the
/// emulated ode23tb) at its tolerances `rtol` and `atol` (1, in SI from the
/// file's parse).
pub fn solver_method(method: params::bearing_file::SolverMethod, rtol: f64, atol: f64) -> dynamics::Method {
    match method {
        params::bearing_file::SolverMethod::Exact => dynamics::Method::Exact,
        params::bearing_file::SolverMethod::Trbdf2 => dynamics::Method::TrBdf2(solver_tolerances(rtol, atol)),
        params::bearing_file::SolverMethod::Ode23tb => {
            let t = solver_tolerances(rtol, atol);
            dynamics::Method::Ode23tb(dynamics::Ode23tbOptions {
                rel_tol: t.rtol,
                abs_tol: t.atol,
                ..Default::default()
            })
        }
    }
}

/// TR-BDF2 tolerances from a parameter file's `[solver]` rtol and atol
/// (in SI from the file's parse), the other settings the defaults: the
/// cross-check's, when the method is exact.
pub fn solver_tolerances(rtol: f64, atol: f64) -> dynamics::Tolerances {
    dynamics::Tolerances { rtol, atol, ..dynamics::Tolerances::default() }
}

/// The state released after a slow pull of the base to `u0_m` (m): the
/// whole building or the base alone displaced, at rest, with the bearing's
/// pre-slip spring loaded in the pull's direction (Fig. 11).
pub fn released(s: &Structure, u0_m: f64, pull: Pull) -> InitialState {
    let n = s.mass.nrows();
    let u = match pull {
        // A slow pull deforms nothing: the rigid-body displacement.
        Pull::WholeBuilding => &s.gamma * u0_m,
        Pull::BaseOnly => {
            let mut u = DVector::zeros(n);
            u[0] = u0_m;
            u
        }
    };
    let d = s.bearing.as_ref().map_or(0.0, |(_, b)| b.d_m);
    InitialState { u_m: u, v_m_s: DVector::zeros(n), aux_m: d * u0_m.signum() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use frame::{ColumnSection, LevelRestraint};

    /// A uniform shear building: massless columns, rotations
    /// held at every level by very stiff springs, so each storey is a
    /// fixed-fixed column of lateral stiffness 12 E I / h^3.
    fn shear_building(storeys: usize) -> (FrameSpec, f64, f64) {
        let (h, m, e, i) = (3.0, 1.0e4, 2.0e11, 1.0e-4);
        let spec = FrameSpec {
            storey_heights_m: vec![h; storeys],
            floor_masses_kg: vec![m; storeys],
            base_mass_kg: m,
            column: ColumnSection { e_pa: e, i_m4: i, a_m2: 1.0, mass_per_length_kg_m: 0.0 },
            restraint: LevelRestraint::Grounded { k_nm_per_rad: 1e12 },
            column_mass: ColumnMass::Lumped,
            elements_per_storey: 2,
        };
        (spec, frame::closed_form::fixed_fixed_sway_stiffness(e * i, h), m)
    }

    /// A bearing of about 3 deg slope carrying `mass_kg`.
    fn test_bearing(mass_kg: f64) -> BearingParams {
        BearingParams {
            theta_rad: 0.05,
            mu_r: 0.005,
            sliding_force_n: 0.0,
            d_m: 1e-3,
            carried_mass_kg: mass_kg,
            friction: bearing::FrictionModel::PreSlip,
            sliding_friction: bearing::FrictionModel::PreSlip,
        }
    }

    #[test]
    fn shear_buildings_of_two_and_six_storeys_have_their_closed_form_modes() {
        // Uniform shear building of n storeys, equal masses m and storey
        // stiffnesses k (the classical closed form): omega_j = 2 sqrt(k / m) sin((2j - 1) pi / (2 (2n + 1))).
        for n in [2usize, 6] {
            let (spec, k, m) = shear_building(n);
            let b = Building::new(spec, |w| Ok(Rayleigh::from_anchors(w[0], 0.02, w[1], 0.02)?)).unwrap();
            assert_eq!(b.modes.len(), n);
            for (j, mode) in b.modes.iter().enumerate() {
                let exact = 2.0
                    * (k / m).sqrt()
                    * ((2 * j + 1) as f64 * std::f64::consts::PI / (2.0 * (2 * n + 1) as f64)).sin()
                    / (2.0 * std::f64::consts::PI);
                // The springs of 1e12 N m/rad against the columns' 4 E I / L
                // = 5e7 N m/rad leave the joints turning by about 5e-5 of a
                // free joint, which softens the storeys by as much: 1e-4.
                // (Stiffer springs make the eigenproblem ill-conditioned:
                // 1e16 moved mode 1 by 0.7 %.)
                assert!(
                    (mode.frequency_hz - exact).abs() < 1e-4 * exact,
                    "{n} storeys, mode {}: {} Hz vs {exact} Hz",
                    j + 1,
                    mode.frequency_hz
                );
            }
            let fixed = b.fixed(Discretisation::Levels).unwrap();
            assert_eq!(fixed.mass.nrows(), n);
            let bearing = test_bearing(b.total_mass_kg);
            let iso = b.on_bearings(bearing, IsolatedDamping::RayleighWhole, Discretisation::Levels).unwrap();
            assert_eq!(iso.mass.nrows(), n + 1);
            assert!((b.total_mass_kg - (n + 1) as f64 * m).abs() < 1e-3, "{}", b.total_mass_kg);
        }
    }

    #[test]
    fn a_pull_releases_the_building_at_rest_with_the_spring_loaded() {
        let (spec, _, _) = shear_building(3);
        let b = Building::new(spec, |w| Ok(Rayleigh::from_anchors(w[0], 0.02, w[1], 0.02)?)).unwrap();
        let bearing = test_bearing(b.total_mass_kg);
        let s = b.on_bearings(bearing, IsolatedDamping::SuperstructureRelative, Discretisation::Levels).unwrap();
        let whole = released(&s, -0.02, Pull::WholeBuilding);
        assert!(whole.u_m.iter().all(|u| (*u + 0.02).abs() < 1e-12));
        assert_eq!(whole.aux_m, -1e-3);
        let base = released(&s, 0.02, Pull::BaseOnly);
        assert_eq!(base.u_m[0], 0.02);
        assert!(base.u_m.iter().skip(1).all(|u| *u == 0.0));
    }
}
