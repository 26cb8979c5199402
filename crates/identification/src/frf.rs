//! A set of FRFs on one frequency axis (outputs over references) and what
//! they measure (receptance, mobility, accelerance).

use crate::{C64, ModalError};

/// What an FRF measures per unit force: the power of i omega that turns a
/// receptance into it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FrfKind {
    /// Displacement over force, m/N.
    Receptance,
    /// Velocity over force, (m/s)/N.
    Mobility,
    /// Acceleration over force, (m/s^2)/N.
    Accelerance,
    /// A base-excited test's acceleration relative to the base over the
    /// base's acceleration: the accelerance form with the modal
    /// participation in the residues (-omega^2 sum Gamma_r phi_r / (omega_r^2
    /// - omega^2 + 2 i zeta_r omega_r omega)).
    Transmissibility,
}

impl FrfKind {
    /// The power k in H = (i omega)^k x receptance.
    pub fn power(self) -> i32 {
        match self {
            FrfKind::Receptance => 0,
            FrfKind::Mobility => 1,
            FrfKind::Accelerance | FrfKind::Transmissibility => 2,
        }
    }

    /// The kind whose response is measured in `unit` (SI: `m`, `m/s`, `m/s^2`).
    pub fn of_response_unit(unit: &str) -> Option<FrfKind> {
        match unit {
            "m" => Some(FrfKind::Receptance),
            "m/s" => Some(FrfKind::Mobility),
            "m/s^2" => Some(FrfKind::Accelerance),
            _ => None,
        }
    }

    /// The kind of an FRF whose unit is `unit`, for example `(m/s^2)/N`.
    pub fn of_frf_unit(unit: &str) -> Option<FrfKind> {
        let u: String = unit.chars().filter(|c| !c.is_whitespace() && *c != '(' && *c != ')').collect();
        let num = u.strip_suffix("/N")?;
        FrfKind::of_response_unit(num)
    }

    /// The FRF's unit, SI.
    pub fn unit(self) -> &'static str {
        match self {
            FrfKind::Receptance => "m/N",
            FrfKind::Mobility => "(m/s)/N",
            FrfKind::Accelerance => "(m/s^2)/N",
            FrfKind::Transmissibility => "(m/s^2)/(m/s^2)",
        }
    }
}

/// FRFs of several outputs (responses) to one or more references (inputs)
/// on one frequency axis.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfSet {
    /// Strictly increasing, Hz.
    pub freq_hz: Vec<f64>,
    /// Names of the outputs (response channels).
    pub outputs: Vec<String>,
    /// Names of the references (force channels).
    pub references: Vec<String>,
    /// What the FRFs measure.
    pub kind: FrfKind,
    /// `h[o][i][k]`: output o over reference i at line k, in `kind.unit()`.
    pub h: Vec<Vec<Vec<C64>>>,
}

impl FrfSet {
    /// A set with one reference: `h[o][k]`.
    pub fn single_reference(
        freq_hz: Vec<f64>,
        outputs: Vec<String>,
        reference: &str,
        kind: FrfKind,
        h: Vec<Vec<C64>>,
    ) -> FrfSet {
        FrfSet {
            freq_hz,
            outputs,
            references: vec![reference.to_string()],
            kind,
            h: h.into_iter().map(|v| vec![v]).collect(),
        }
    }

    /// Checks the shapes and values, naming what is wrong.
    pub fn validate(&self) -> Result<(), ModalError> {
        let n = self.freq_hz.len();
        if self.outputs.is_empty() || self.references.is_empty() {
            return Err(ModalError::Input("an FRF set needs at least one output and one reference".into()));
        }
        if self.h.len() != self.outputs.len() {
            return Err(ModalError::Input(format!(
                "{} outputs named, {} FRF rows given",
                self.outputs.len(),
                self.h.len()
            )));
        }
        for (o, row) in self.h.iter().enumerate() {
            if row.len() != self.references.len() {
                return Err(ModalError::Input(format!(
                    "output `{}` has {} FRFs for {} references",
                    self.outputs[o],
                    row.len(),
                    self.references.len()
                )));
            }
            for (i, frf) in row.iter().enumerate() {
                if frf.len() != n {
                    return Err(ModalError::Input(format!(
                        "FRF {}/{} has {} lines, the frequency axis {n}",
                        self.outputs[o],
                        self.references[i],
                        frf.len()
                    )));
                }
                if let Some(k) = frf.iter().position(|v| !v.re.is_finite() || !v.im.is_finite()) {
                    return Err(ModalError::Input(format!(
                        "FRF {}/{} is not finite at {} Hz",
                        self.outputs[o], self.references[i], self.freq_hz[k]
                    )));
                }
            }
        }
        // Not increasing, NaN included.
        if let Some(k) = (1..n).find(|&k| {
            self.freq_hz[k] <= self.freq_hz[k - 1] || self.freq_hz[k].is_nan() || self.freq_hz[k - 1].is_nan()
        }) {
            return Err(ModalError::Input(format!(
                "frequencies must increase: {} Hz follows {} Hz",
                self.freq_hz[k],
                self.freq_hz[k - 1]
            )));
        }
        if self.freq_hz.iter().any(|f| !f.is_finite() || *f < 0.0) {
            return Err(ModalError::Input("frequencies must be finite and not negative".into()));
        }
        Ok(())
    }

    /// Indices of the lines inside [lo, hi] Hz, the 0 Hz line excluded (an
    /// FRF has no meaning there and the residual terms are singular).
    pub fn band_lines(&self, band_hz: (f64, f64)) -> Vec<usize> {
        (0..self.freq_hz.len())
            .filter(|&k| self.freq_hz[k] > 0.0 && self.freq_hz[k] >= band_hz.0 && self.freq_hz[k] <= band_hz.1)
            .collect()
    }

    /// Names of the FRFs, output/reference, in the order `frf_pairs` gives.
    pub fn frf_names(&self) -> Vec<String> {
        self.frf_pairs()
            .map(|(o, i)| {
                if self.references.len() == 1 {
                    self.outputs[o].clone()
                } else {
                    format!("{}/{}", self.outputs[o], self.references[i])
                }
            })
            .collect()
    }

    /// Every (output, reference) pair, output-major.
    pub fn frf_pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        (0..self.outputs.len()).flat_map(move |o| (0..self.references.len()).map(move |i| (o, i)))
    }
}
