//! `data/building.toml`: the fixed-base frame as the paper prints it
//! (Sections 3.1-3.2), and the readings of its ambiguous numbers
//! (`model::from_files` turns both into a `frame::FrameSpec`).

use serde::{Deserialize, Serialize};

use crate::ParamError;
use crate::quantity::Quantity;

pub use crate::template::MAX_STOREYS;

/// The whole file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BuildingFile {
    /// `[frame]`: the frame as printed.
    pub frame: FrameParams,
    /// `[damping]`: the measured damping the Rayleigh matrix is anchored to.
    pub damping: DampingParams,
    /// `[readings]`: the chosen reading of each ambiguity.
    pub readings: Readings,
    /// The frame and damping quantities in SI, converted and range-checked
    /// once by [`BuildingFile::parse`] (the [`Quantity`] fields keep the
    /// values as written, for the report). The density is not among them:
    /// its unit is itself a reading ([`DensityReading::density_si`]).
    #[serde(skip)]
    pub si: BuildingSi,
}

/// `data/building.toml`'s quantities in SI ([`BuildingFile::si`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BuildingSi {
    /// Storey heights, bottom up, m.
    pub storey_heights_m: Vec<f64>,
    /// The printed floor masses, bottom up, kg.
    pub floor_masses_kg: Vec<f64>,
    /// Mass of the base plate, kg.
    pub base_mass_kg: f64,
    /// The added masses of floors 2 and 3, kg (None when not given).
    pub added_mass_kg: Option<f64>,
    /// Young's modulus E, Pa.
    pub elasticity_modulus_pa: f64,
    /// Second moment of area I, m^4 (as written; see readings.section).
    pub moment_of_inertia_m4: f64,
    /// Cross-section area A, m^2 (as written; see readings.section).
    pub area_m2: f64,
    /// Rotational spring stiffness k_beta, N m/rad (see readings.k_beta).
    pub k_beta_n_m_rad: f64,
    /// Number of columns (a positive count).
    pub column_count: f64,
    /// Measured damping ratios, mode by mode (1).
    pub zeta_exp: Vec<f64>,
    /// Measured frequencies, Hz (None when not given).
    pub f_exp_hz: Option<Vec<f64>>,
}

/// Printed frame parameters, as the paper gives them (units as printed).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameParams {
    /// Storey heights h1..hN, bottom first.
    pub storey_heights: Quantity<Vec<f64>>,
    /// m_1..m_3; the paper prints no m_4.
    pub floor_masses: Quantity<Vec<f64>>,
    /// Mass of the base plate m_b.
    pub base_mass: Quantity,
    /// The two added masses on floors 2 and 3 (Section 3.1); needed only by
    /// the `third-floor-less-added-mass` reading of the top mass.
    #[serde(default)]
    pub added_mass: Option<Quantity>,
    /// Young's modulus E of the columns.
    pub elasticity_modulus: Quantity,
    /// Second moment of area I (see readings.section).
    pub moment_of_inertia: Quantity,
    /// Cross-section area A (see readings.section).
    pub area: Quantity,
    /// Printed as "rho = 1800 Kg/m"; see [`DensityReading`].
    pub density: Quantity,
    /// Rotational spring stiffness k_beta (see readings.k_beta).
    pub k_beta: Quantity,
    /// Number of columns of the physical frame (Section 3.1, Fig. 2).
    pub column_count: Quantity,
    /// Frame elements per storey; a discretisation choice, not the paper's.
    pub elements_per_storey: usize,
}

/// Damping ratios measured in the modal test (Table 1, zeta_exp), which the
/// Rayleigh matrix is anchored to.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingParams {
    /// Measured damping ratio of each mode (% in the file).
    pub zeta_exp: Quantity<Vec<f64>>,
    /// Measured frequency of each mode; needed only when the Rayleigh
    /// matrix is anchored at the measured frequencies
    /// (`readings.rayleigh.at_measured_frequencies = true`).
    #[serde(default)]
    pub f_exp: Option<Quantity<Vec<f64>>>,
}

/// The mass of the fourth floor, which the paper does not print.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TopMassReading {
    /// m_4 = m_1: the top plate is a bare plate like the first floor.
    EqualToFirstFloor,
    /// m_4 = m_3 less the 0.50 kg added mass.
    ThirdFloorLessAddedMass,
    /// m_4 = m_2: a plate with an added mass.
    EqualToSecondFloor,
    /// No concentrated mass on the fourth level.
    None,
    /// `floor_masses` lists every floor, the top one included (a frame
    /// whose masses are all known: anyone's own building).
    Given,
}

/// What "rho = 1800 Kg/m" means.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DensityReading {
    /// A density in kg/m^3 with a misprinted unit; mass per length = rho A.
    VolumetricKgPerM3,
    /// Literally a mass per length in kg/m.
    LinearKgPerM,
    /// A specific weight in N/m^3 (the text says "specific weight"):
    /// mass per length = rho A / g.
    SpecificWeightNPerM3,
}

impl DensityReading {
    /// The SI unit of the density under this reading.
    pub fn si_unit(self) -> &'static str {
        match self {
            DensityReading::VolumetricKgPerM3 => "kg/m^3",
            DensityReading::LinearKgPerM => "kg/m",
            DensityReading::SpecificWeightNPerM3 => "N/m^3",
        }
    }

    /// The density in this reading's SI unit.  A file that writes a unit of
    /// the reading's kind is converted (`g/cm^3` under the volumetric
    /// reading, `kN/m^3` under the specific weight); one that writes the
    /// paper's printed `kg/m` has its number taken in the reading's unit,
    /// which is the ambiguity the readings resolve.
    pub fn density_si(self, q: &Quantity) -> Result<f64, ParamError> {
        const FIELD: &str = "frame.density";
        match q.si_positive(FIELD, self.si_unit()) {
            // The number as printed ("rho = 1800 Kg/m"), in the reading's unit.
            Err(ParamError::WrongUnit { .. }) if q.unit == "kg/m" => q.si_positive(FIELD, "kg/m"),
            Err(ParamError::WrongUnit { unit, .. }) => Err(ParamError::WrongUnit {
                field: FIELD.into(),
                unit,
                expected: format!(
                    "a unit of {} under readings.density = \"{}\" (or the paper's printed kg/m)",
                    self.si_unit(),
                    kebab(&self)
                ),
            }),
            other => other,
        }
    }
}

/// Whether the printed I and A describe one column or the four together.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SectionReading {
    /// The printed I and A are the totals of the four columns.
    TotalOfColumns,
    /// The printed I and A are per column; the model uses four times them.
    PerColumn,
}

/// How k_beta enters the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KBetaReading {
    /// One spring per level from the column rotation to the ground, N m/rad.
    GroundedPerLevel,
    /// Rigid floors; every column end joined to its floor by a spring.
    SemiRigidJoints,
    /// As `GroundedPerLevel`, but the unit misprinted for N mm/rad.
    GroundedPerLevelNmm,
}

/// The column mass model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ColumnMassReading {
    /// The columns' consistent mass matrix.
    Consistent,
    /// The columns' mass lumped at the floors.
    Lumped,
}

/// Where the Rayleigh damping is anchored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RayleighReading {
    /// The two modes (1-based) whose measured damping ratios are matched.
    pub modes: [usize; 2],
    /// Anchor at the measured frequencies (true) or the model's own (false).
    pub at_measured_frequencies: bool,
}

/// The chosen reading of each ambiguity.  The report scores every
/// alternative against Table 1; this file only says which one we use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Readings {
    /// The unprinted mass m4 of the top floor.
    pub top_mass: TopMassReading,
    /// How rho = 1800 "Kg/m" is read.
    pub density: DensityReading,
    /// Whether I and A are per column or for all columns.
    pub section: SectionReading,
    /// How k_beta is applied.
    pub k_beta: KBetaReading,
    /// How the columns' mass enters.
    pub column_mass: ColumnMassReading,
    /// Which two modes anchor the Rayleigh damping, at which frequencies.
    pub rayleigh: RayleighReading,
}

impl BuildingFile {
    /// Parses the file's text; `origin` names it in errors.
    /// Parses and validates `text`; errors name `origin` and the field.
    pub fn parse(text: &str, origin: &str) -> Result<Self, ParamError> {
        let mut file: BuildingFile = toml::from_str(text).map_err(|e| {
            let template = crate::template::building_toml(4).unwrap_or_default();
            crate::layout::error::<BuildingFile>(text, origin, &template, e)
        })?;
        file.si = file.to_si().map_err(|e| e.in_file(origin))?;
        Ok(file)
    }

    /// Over a screen: one check per field, in the file's order, each a few lines naming its field.
    /// Over a screen: one conversion and range check per field, in the file's order.
    fn to_si(&self) -> Result<BuildingSi, ParamError> {
        let f = &self.frame;
        let h = f.storey_heights.si_positive("frame.storey_heights", "m")?;
        if h.is_empty() || h.len() > MAX_STOREYS {
            return Err(ParamError::Invalid {
                field: "frame.storey_heights".into(),
                reason: if h.is_empty() {
                    "no storey: give one height per storey, at least one".into()
                } else {
                    format!(
                        "{} storeys, more than the {MAX_STOREYS} the tool solves (the runs' dense matrices grow as the square of the storeys and the exact solver's work as about their cube)",
                        h.len()
                    )
                },
            });
        }
        let m = f.floor_masses.si_positive("frame.floor_masses", "kg")?;
        if self.readings.top_mass == TopMassReading::Given {
            if m.len() != h.len() {
                return Err(ParamError::Invalid {
                    field: "frame.floor_masses".into(),
                    reason: format!(
                        "readings.top_mass = \"given\": expected {} floor masses, one per storey, got {}",
                        h.len(),
                        m.len()
                    ),
                });
            }
        } else if m.len() + 1 != h.len() {
            return Err(ParamError::Invalid {
                field: "frame.floor_masses".into(),
                reason: format!(
                    "expected {} printed floor masses (all but the top floor's, which readings.top_mass gives; or every floor's with top_mass = \"given\") for {} storeys, got {}",
                    h.len() - 1,
                    h.len(),
                    m.len()
                ),
            });
        }
        let base_mass_kg = f.base_mass.si_positive("frame.base_mass", "kg")?;
        let added_mass_kg = match &f.added_mass {
            Some(q) => Some(q.si_positive("frame.added_mass", "kg")?),
            None if self.readings.top_mass == TopMassReading::ThirdFloorLessAddedMass => {
                return Err(ParamError::Invalid {
                    field: "frame.added_mass".into(),
                    reason: "the top-mass reading third-floor-less-added-mass needs it".into(),
                });
            }
            None => None,
        };
        let elasticity_modulus_pa = f.elasticity_modulus.si_positive("frame.elasticity_modulus", "Pa")?;
        let moment_of_inertia_m4 = f.moment_of_inertia.si_positive("frame.moment_of_inertia", "m^4")?;
        let area_m2 = f.area.si_positive("frame.area", "m^2")?;
        self.readings.density.density_si(&f.density)?;
        let k_beta_n_m_rad = f.k_beta.si_positive("frame.k_beta", "N m/rad")?;
        let column_count = f.column_count.si_positive("frame.column_count", "1")?;
        // Bounded before the dense matrices are sized from it: 64 elements a
        // storey puts 190 DOFs in each storey's columns, beyond which the
        // frequencies no longer move (4 already gives Table 1 to 0.01 %) and
        // the dense eigen-solution only grows as DOFs^3.
        if f.elements_per_storey == 0 || f.elements_per_storey > 64 {
            return Err(ParamError::Invalid {
                field: "frame.elements_per_storey".into(),
                reason: format!("{} elements: must be 1 to 64", f.elements_per_storey),
            });
        }
        let z = self.damping.zeta_exp.si_positive("damping.zeta_exp", "1")?;
        // A measured modal damping ratio is below critical: buildings and
        // laboratory frames show 0.1-20 %; 100 % or more is a unit slip
        // (a percentage written with unit "1"), and the damping it builds
        // would make the exact solver's regions stiffer than any structure.
        if let Some((i, v)) = z.iter().enumerate().find(|(_, v)| **v >= 1.0) {
            return Err(ParamError::Invalid {
                field: format!("damping.zeta_exp[{i}]"),
                reason: format!(
                    "a damping ratio of {} % is not below critical (100 %): check its unit (\"%\" or \"1\")",
                    v * 100.0
                ),
            });
        }
        let f_exp_hz = match &self.damping.f_exp {
            Some(q) => Some(q.si_positive("damping.f_exp", "Hz")?),
            None => None,
        };
        let measured = f_exp_hz.as_ref().map_or(usize::MAX, Vec::len);
        if self.readings.rayleigh.at_measured_frequencies && f_exp_hz.is_none() {
            return Err(no_measured_frequencies());
        }
        for (i, mode) in self.readings.rayleigh.modes.iter().enumerate() {
            if *mode == 0 || *mode > z.len().min(measured) {
                return Err(ParamError::Invalid {
                    field: format!("readings.rayleigh.modes[{i}]"),
                    reason: format!("mode {mode} has no measured damping ratio (1..={})", z.len()),
                });
            }
        }
        if self.readings.rayleigh.modes[0] == self.readings.rayleigh.modes[1] {
            return Err(ParamError::Invalid {
                field: "readings.rayleigh.modes".into(),
                reason: "the two anchor modes must differ".into(),
            });
        }
        Ok(BuildingSi {
            storey_heights_m: h,
            floor_masses_kg: m,
            base_mass_kg,
            added_mass_kg,
            elasticity_modulus_pa,
            moment_of_inertia_m4,
            area_m2,
            k_beta_n_m_rad,
            column_count,
            zeta_exp: z,
            f_exp_hz,
        })
    }
}

impl BuildingFile {
    /// The measured frequencies, Hz, or an error saying that the Rayleigh
    /// reading anchored at them needs them.
    pub fn measured_frequencies_hz(&self) -> Result<Vec<f64>, ParamError> {
        self.si.f_exp_hz.clone().ok_or_else(no_measured_frequencies)
    }
}

fn no_measured_frequencies() -> ParamError {
    ParamError::Invalid {
        field: "damping.f_exp".into(),
        reason: "readings.rayleigh.at_measured_frequencies = true anchors the damping at the measured frequencies: give them (or set it false to anchor at the model's own)".into(),
    }
}

impl Readings {
    /// Every combination of the frequency-relevant readings (all but Rayleigh),
    /// each paired with this reading's Rayleigh anchors.
    pub fn frequency_alternatives(&self) -> Vec<Readings> {
        let mut out = Vec::new();
        for top_mass in [
            TopMassReading::EqualToFirstFloor,
            TopMassReading::ThirdFloorLessAddedMass,
            TopMassReading::EqualToSecondFloor,
            TopMassReading::None,
        ] {
            for density in
                [DensityReading::VolumetricKgPerM3, DensityReading::LinearKgPerM, DensityReading::SpecificWeightNPerM3]
            {
                for section in [SectionReading::TotalOfColumns, SectionReading::PerColumn] {
                    for k_beta in [
                        KBetaReading::GroundedPerLevel,
                        KBetaReading::SemiRigidJoints,
                        KBetaReading::GroundedPerLevelNmm,
                    ] {
                        for column_mass in [ColumnMassReading::Consistent, ColumnMassReading::Lumped] {
                            out.push(Readings {
                                top_mass,
                                density,
                                section,
                                k_beta,
                                column_mass,
                                rayleigh: self.rayleigh,
                            });
                        }
                    }
                }
            }
        }
        out
    }

    /// Every pair of anchor modes among `modes`, at model and measured frequencies.
    pub fn rayleigh_alternatives(modes: usize) -> Vec<RayleighReading> {
        let mut out = Vec::new();
        for i in 1..=modes {
            for j in i + 1..=modes {
                for at_measured_frequencies in [false, true] {
                    out.push(RayleighReading { modes: [i, j], at_measured_frequencies });
                }
            }
        }
        out
    }

    /// A short, stable label of the frequency-relevant readings.
    pub fn label(&self) -> String {
        format!(
            "{}|{}|{}|{}|{}",
            kebab(&self.top_mass),
            kebab(&self.density),
            kebab(&self.section),
            kebab(&self.k_beta),
            kebab(&self.column_mass)
        )
    }
}

impl RayleighReading {
    /// A short, stable label: `modes 1 and 2 at model frequencies`.
    pub fn label(&self) -> String {
        format!(
            "modes {} and {} at {} frequencies",
            self.modes[0],
            self.modes[1],
            if self.at_measured_frequencies { "measured" } else { "model" }
        )
    }
}

/// The serde (kebab-case) name of a unit-like enum variant.
pub fn kebab<T: Serialize>(v: &T) -> String {
    toml::Value::try_from(v).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_else(|| "?".into())
}
