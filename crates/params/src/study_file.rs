//! `data/study.toml`: the parametric study of Section 5.2.

use serde::{Deserialize, Serialize};

use crate::ParamError;
use crate::quantity::Quantity;

/// `data/study.toml`: the parametric study of Section 5.2.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// The records of the study.
    pub record: Vec<RecordEntry>,
    /// The bearing designs.
    pub design: Vec<DesignEntry>,
    /// The integrator's tolerances for the isolated runs.
    pub solver: StudySolver,
    /// The chosen reading of each ambiguity of Table 2.
    pub readings: StudyReadings,
    /// The designs and the solver in SI, converted and range-checked once
    /// by [`StudyFile::parse`] (the [`Quantity`] fields keep the values as
    /// written, for the report).
    #[serde(skip)]
    pub si: StudyFileSi,
}

/// `data/study.toml`'s quantities in SI ([`StudyFile::si`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StudyFileSi {
    /// Each `[[design]]`, in the file's order.
    pub designs: Vec<DesignSi>,
    /// Relative tolerance of the integrator (1).
    pub rtol: f64,
    /// Absolute tolerance (m, m/s).
    pub atol: f64,
}

/// One `[[design]]` in SI.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DesignSi {
    /// Slope, rad (checked by `bearing::theta_problem`).
    pub theta_rad: f64,
    /// Rolling friction coefficient, in [0, 1).
    pub mu_r: f64,
    /// The sliding device's force, N (>= 0).
    pub sliding_force_n: f64,
}

/// One record of the study: its components and earthquake numbers.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordEntry {
    /// Short key of the record.
    pub key: String,
    /// The paper's earthquake numbers: [as recorded, expanded spectrum].
    pub earthquakes: [usize; 2],
    /// Its name, as the report writes it.
    pub name: String,
    /// Paths under data/ of the two horizontal components.
    pub components: Vec<String>,
}

/// One bearing design of the study.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignEntry {
    /// Short key of the design (`theta5`), used in ledger ids.
    pub key: String,
    /// Its label in tables and figures.
    pub label: String,
    /// Slope of the bearing.
    pub theta: Quantity,
    /// Rolling friction coefficient.
    pub mu_r: Quantity,
    /// Friction force of the sliding dissipation device (0: none).
    pub sliding_force: Quantity,
}

/// The integrator of the study's isolated runs.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySolver {
    /// `exact` (the default) or `trbdf2`.
    #[serde(default)]
    pub method: crate::bearing_file::SolverMethod,
    /// Relative tolerance of TR-BDF2.
    pub rtol: Quantity,
    /// Absolute tolerance (m, m/s).
    pub atol: Quantity,
}

/// What Table 2's base-displacement row divides u_b by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "kebab-case")]
pub enum UbDivisor {
    /// The fixed-base building's peak top-floor displacement relative to the ground.
    FixedTopFloorDisplacement,
    /// The fixed-base building's peak first-floor displacement.
    FixedFirstFloorDisplacement,
    /// The record's peak ground displacement (the fixed base moves with the ground).
    PeakGroundDisplacement,
    /// The absolute base displacement |u_b + u_g| over the peak ground displacement.
    AbsoluteOverPeakGroundDisplacement,
    /// u_b over the PGD of the record as recorded (also for the expanded
    /// spectra, whose own PGD is smaller by the square of the reduction).
    PeakGroundDisplacementAsRecorded,
    /// |u_b + u_g| over the PGD of the record as recorded.
    AbsoluteOverPeakGroundDisplacementAsRecorded,
    /// Not a ratio: u_b in centimetres.
    Centimetres,
}

/// Which storey shear Table 2 means.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "kebab-case")]
pub enum ShearReading {
    /// Sum of the inertia forces above the storey.
    Inertial,
    /// Sum of the elastic forces above the storey.
    Elastic,
}

/// The chosen reading of each ambiguity of Table 2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyReadings {
    /// Per record, the component (1-based) used.
    pub components: Vec<usize>,
    /// The time-step reduction of the expanded-spectrum inputs.
    pub compression_factor: f64,
    /// The reductions the report scores.
    pub compression_candidates: Vec<f64>,
    /// What u_b is divided by.
    pub ub_divisor: UbDivisor,
    /// Which storey shear.
    pub shear: ShearReading,
    /// How the building on bearings is damped (must equal data/bearing.toml's).
    pub damping: crate::bearing_file::IsolatedDamping,
    /// How the paper integrated its runs (Section 2 names ode23tb and no
    /// tolerance): the exact solution, or ode23tb emulated at a RelTol.
    #[serde(default)]
    pub integrator: IntegratorReading,
}

/// The integrator behind the paper's Table 2, a reading scored like the
/// others: the equations solved exactly, or by ode23tb as Matlab documents
/// it at its default RelTol (1e-3) or tighter (AbsTol scaled alike).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum IntegratorReading {
    /// The piecewise-linear equations solved exactly (no integration error).
    #[default]
    #[serde(rename = "exact")]
    Exact,
    /// ode23tb at Matlab's defaults: RelTol 1e-3, AbsTol 1e-6.
    #[serde(rename = "ode23tb-defaults")]
    Ode23tbDefaults,
    /// ode23tb at RelTol 1e-4, AbsTol 1e-7.
    #[serde(rename = "ode23tb-rtol-1e-4")]
    Ode23tbRtol1e4,
    /// ode23tb at RelTol 1e-5, AbsTol 1e-8.
    #[serde(rename = "ode23tb-rtol-1e-5")]
    Ode23tbRtol1e5,
}

impl IntegratorReading {
    /// Every reading, loosest first, the exact solution last.
    pub const ALL: [IntegratorReading; 4] = [
        IntegratorReading::Ode23tbDefaults,
        IntegratorReading::Ode23tbRtol1e4,
        IntegratorReading::Ode23tbRtol1e5,
        IntegratorReading::Exact,
    ];

    /// ode23tb's RelTol, or None for the exact solution.
    pub fn rel_tol(self) -> Option<f64> {
        match self {
            IntegratorReading::Exact => None,
            IntegratorReading::Ode23tbDefaults => Some(1e-3),
            IntegratorReading::Ode23tbRtol1e4 => Some(1e-4),
            IntegratorReading::Ode23tbRtol1e5 => Some(1e-5),
        }
    }
}

impl StudyFile {
    /// Parses and validates `text`; errors name `origin` and the field.
    pub fn parse(text: &str, origin: &str) -> Result<Self, ParamError> {
        let mut f: StudyFile = toml::from_str(text)
            .map_err(|e| crate::layout::error::<StudyFile>(text, origin, crate::template::STUDY_TOML, e))?;
        f.si = f.to_si().map_err(|e| e.in_file(origin))?;
        Ok(f)
    }

    fn to_si(&self) -> Result<StudyFileSi, ParamError> {
        let bad = |field: String, reason: String| Err(ParamError::Invalid { field, reason });
        if self.record.is_empty() {
            return bad("record".into(), "at least one record is needed".into());
        }
        for (i, r) in self.record.iter().enumerate() {
            if r.components.is_empty() {
                return bad(format!("record[{i}].components"), "no component file".into());
            }
        }
        if self.readings.components.len() != self.record.len() {
            return bad("readings.components".into(), format!("needs one entry per record ({})", self.record.len()));
        }
        for (i, (c, r)) in self.readings.components.iter().zip(&self.record).enumerate() {
            if *c == 0 || *c > r.components.len() {
                return bad(
                    format!("readings.components[{i}]"),
                    format!("{c} is not a component of record `{}` (1..={})", r.key, r.components.len()),
                );
            }
        }
        let f = self.readings.compression_factor;
        if !(f.is_finite() && f >= 1.0) {
            return bad("readings.compression_factor".into(), format!("must be >= 1, got {f}"));
        }
        if !self.readings.compression_candidates.contains(&f) {
            return bad("readings.compression_factor".into(), "must be one of compression_candidates".into());
        }
        let mut designs = Vec::with_capacity(self.design.len());
        for (i, d) in self.design.iter().enumerate() {
            let theta_rad = crate::bearing_file::slope(&d.theta, &format!("design[{i}].theta"))?;
            let mu_r = d.mu_r.si(&format!("design[{i}].mu_r"), "1")?;
            if !(0.0..1.0).contains(&mu_r) {
                return bad(format!("design[{i}].mu_r"), format!("must lie in [0, 1), got {mu_r}"));
            }
            let sliding_force_n = d.sliding_force.si(&format!("design[{i}].sliding_force"), "N")?;
            if sliding_force_n < 0.0 {
                return bad(format!("design[{i}].sliding_force"), format!("must be >= 0 N, got {sliding_force_n}"));
            }
            designs.push(DesignSi { theta_rad, mu_r, sliding_force_n });
        }
        Ok(StudyFileSi {
            designs,
            rtol: self.solver.rtol.si_positive("solver.rtol", "1")?,
            atol: self.solver.atol.si_positive("solver.atol", "1")?,
        })
    }
}
