//! A user's building and bearing, read from TOML files in the layout of
//! `data/building.toml` and `data/bearing.toml`, turned into the model.

use std::path::Path;

use bearing::BearingParams;
use dynamics::Method;
use model::Building;
use params::{BearingFile, BuildingFile};

use crate::io;

/// Everything a simulation or a study needs from the two files.
pub struct ModelFiles {
    /// The building file as parsed.
    pub building_file: BuildingFile,
    /// The bearing file as parsed.
    pub bearing_file: BearingFile,
    /// The frame, its fixed-base modes and damping.
    pub building: Building,
    /// The bearing of `[isolated]`, carrying the mass the readings name.
    pub bearing: BearingParams,
    /// How the runs on bearings are solved: the bearing file's `[solver]`
    /// (exact unless it says `method = "trbdf2"`), or `--solver`.
    pub method: Method,
    /// The bearing file's `[solver] output_interval`, s.
    pub output_interval_s: f64,
    /// The bearing's displacement capacity (`[bearing] capacity`), m.
    pub capacity_m: f64,
}

impl ModelFiles {
    /// Reads and checks both files; errors name the file and the field.
    pub fn load(building: &Path, bearing: &Path) -> anyhow::Result<ModelFiles> {
        let shown_b = building.display().to_string();
        let building_file = BuildingFile::parse(&io::read_text(building)?, &shown_b)?;
        let shown_r = bearing.display().to_string();
        let bearing_file = BearingFile::parse(&io::read_text(bearing)?, &shown_r)?;
        let model = Building::from_file(&building_file).map_err(|e| anyhow::anyhow!("{shown_b}: {e}"))?;
        let bearing =
            model.bearing(&bearing_file, &bearing_file.readings).map_err(|e| anyhow::anyhow!("{shown_r}: {e}"))?;
        let s = &bearing_file.si.solver;
        let method = model::solver_method(bearing_file.solver.method, s.rtol, s.atol);
        let (output_interval_s, capacity_m) = (s.output_interval_s, bearing_file.si.bearing.capacity_m);
        Ok(ModelFiles { building_file, bearing_file, building: model, bearing, method, output_interval_s, capacity_m })
    }

    /// The method `--solver` names (exact, TR-BDF2 at the bearing file's
    /// tolerances, or ode23tb at Matlab's defaults), or the file's when it
    /// is not given.
    pub fn with_solver(&mut self, solver: Option<SolverChoice>) {
        let s = &self.bearing_file.si.solver;
        self.method = match solver {
            None => self.method,
            Some(SolverChoice::Exact) => Method::Exact,
            Some(SolverChoice::Trbdf2) => Method::TrBdf2(model::solver_tolerances(s.rtol, s.atol)),
            Some(SolverChoice::Ode23tb) => Method::Ode23tb(dynamics::Ode23tbOptions::default()),
        };
    }

    /// Warnings on a frame that builds but is implausible: fixed-base
    /// frequencies outside 0.01 Hz-1 kHz, which buildings and laboratory
    /// models span (the paper's frame: 6.8-37 Hz; lengths in metres labelled
    /// mm once gave 87 kHz-1.1 MHz unsaid). Each names the file and what
    /// it found, and what is likely wrong.
    pub fn plausibility_warnings(&self, building: &Path) -> Vec<String> {
        let mut out = self.size_warnings(building);
        let f: Vec<f64> = self.building.modes.iter().map(|m| m.frequency_hz).collect();
        let (lo, hi) = (f.iter().copied().fold(f64::INFINITY, f64::min), f.iter().copied().fold(0.0, f64::max));
        // Written so that a NaN frequency is outside too.
        let within = lo >= 0.01 && hi <= 1000.0;
        if !(f.is_empty() || within) {
            out.push(format!(
                "warning: {}: the fixed-base frame's frequencies run from {lo:.4} Hz to {hi:.4} Hz, outside the 0.01 Hz-1 kHz of buildings and laboratory frames: check the units of its lengths, masses and stiffnesses",
                building.display()
            ));
        }
        out
    }

    /// Warnings on lengths and masses that a unit slip makes implausible: a
    /// storey height outside 1 cm-20 m or a floor mass outside 10 g-10^8 kg
    /// (the paper's 0.19 m and 1 kg to a tall building's 4 m and 10^6 kg,
    /// each with margin), and a storey or floor that differs from another
    /// of the same file by more than 10^3 (one value in mm among metres).
    fn size_warnings(&self, building: &Path) -> Vec<String> {
        let f = &self.building_file.si;
        let mut out = Vec::new();
        let lists = [
            (&f.storey_heights_m, "frame.storey_heights", "m", (0.01, 20.0)),
            (&f.floor_masses_kg, "frame.floor_masses", "kg", (0.01, 1e8)),
        ];
        for (v, field, unit, (lo, hi)) in lists {
            if v.is_empty() {
                continue;
            }
            let (min, max) = (v.iter().copied().fold(f64::INFINITY, f64::min), v.iter().copied().fold(0.0, f64::max));
            if min < lo || max > hi {
                out.push(format!(
                    "warning: {}: {field} runs from {min:e} {unit} to {max:e} {unit}, outside the {lo:e}-{hi:e} {unit} of buildings and laboratory frames: check its unit",
                    building.display()
                ));
            }
            if max > 1e3 * min {
                out.push(format!(
                    "warning: {}: {field} spans a factor of {:.0} ({min:e} to {max:e} {unit}): is one value in another unit?",
                    building.display(),
                    max / min
                ));
            }
        }
        out
    }

    /// A warning when a peak base displacement (m) exceeds the bearing's
    /// capacity: the model has no stops, so the run is beyond its validity.
    pub fn capacity_warning(&self, peak_base_displacement_m: f64, what: &str) -> Option<String> {
        (peak_base_displacement_m > self.capacity_m).then(|| {
            format!("warning: {what}: peak base displacement {peak_base_displacement_m:.4} m exceeds the bearing's capacity of {:.4} m ([bearing] capacity); the bearing would reach its stops, which the model does not include", self.capacity_m)
        })
    }
}

/// `--solver`: how the runs on bearings are solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SolverChoice {
    /// Exactly, region by region of the piecewise-linear bearing laws.
    Exact,
    /// Adaptive TR-BDF2 at the bearing file's `[solver]` rtol and atol
    /// (the cross-check).
    Trbdf2,
    /// The paper's integrator as Matlab documents ode23tb, at Matlab's
    /// defaults (RelTol 1e-3, AbsTol 1e-6, MaxStep a tenth of the run): what
    /// the paper could have computed, with that integrator's error.
    Ode23tb,
}

/// Reads a PEER `.AT2` record, naming the file in any error.
pub fn read_record(path: &Path) -> anyhow::Result<motion::Record> {
    Ok(motion::parse_at2(&io::read_text(path)?, &path.display().to_string())?)
}

/// The largest time step a strong-motion record plausibly has, s: PEER's
/// are 0.005-0.02 s; a DT of 1000 s once ran a 7.8e6 s simulation unsaid.
pub const PLAUSIBLE_DT_S: f64 = 0.1;

/// Warnings on a record that is readable but implausible, each naming the
/// file and what was found: a DT over [`PLAUSIBLE_DT_S`], a peak of zero.
pub fn record_warnings(path: &Path, r: &motion::Record) -> Vec<String> {
    let mut w = Vec::new();
    if r.dt_s > PLAUSIBLE_DT_S {
        w.push(format!(
            "warning: {}: DT = {} s, over the {PLAUSIBLE_DT_S} s of any strong-motion record (PEER's are 0.005-0.02 s): check the header's DT",
            path.display(),
            r.dt_s
        ));
    }
    if r.accel_m_s2.iter().all(|a| *a == 0.0) {
        w.push(format!("warning: {}: every acceleration is zero, so the ground does not move", path.display()));
    }
    w
}

/// The most output samples a run may hold: every sample keeps the state and
/// the accelerations (some 20 numbers for a five-storey frame, 160 bytes),
/// so 10^7 samples are 1.6 GB of histories, with their copies the most a
/// two-core, 24 GB machine should be asked for. No allocation is sized by a
/// user's number beyond it.
pub const MAX_SAMPLES: usize = 10_000_000;

/// The shortest time step a compressed record may have, s: 10 us, a
/// 100 kHz sampling, far above any frame's modes; a shorter one only
/// multiplies samples (a compression of 10^9 once ran at 5e-12 s).
pub const MIN_STEP_S: f64 = 1e-5;

/// The number of samples of a run of `end_s` seconds at `dt_s` (named
/// `step` in errors), checked: a finite duration of at least one step and
/// at most [`MAX_SAMPLES`] samples. `option` names what gave the duration.
pub fn sample_count(option: &str, end_s: f64, dt_s: f64, step: &str) -> anyhow::Result<usize> {
    if !(end_s.is_finite() && end_s >= dt_s) {
        anyhow::bail!("{option} {end_s}: expected a duration of at least one step of {step} ({dt_s} s), in seconds");
    }
    // The last sample at or before end_s; 1e-9 of a step absorbs the
    // rounding of a duration that is a whole number of steps.
    let n = (end_s / dt_s + 1e-9).floor() + 1.0;
    if n > MAX_SAMPLES as f64 {
        anyhow::bail!(
            "{option} {end_s}: {n:.3e} samples of {dt_s} s, above the {MAX_SAMPLES} a run may hold; shorten it (at most {:.0} s)",
            (MAX_SAMPLES - 1) as f64 * dt_s
        );
    }
    Ok(n as usize)
}

/// A record's time step divided by `compression` (>= 1), checked against
/// [`MIN_STEP_S`]; `record` names it in errors.
pub fn compressed_step(dt_s: f64, compression: f64, record: &str) -> anyhow::Result<f64> {
    if !(compression.is_finite() && compression >= 1.0) {
        anyhow::bail!("--compression {compression}: expected a factor of at least 1");
    }
    let dt = dt_s / compression;
    if dt < MIN_STEP_S {
        anyhow::bail!(
            "--compression {compression}: {record}'s step of {dt_s} s would become {dt:.3e} s, below {MIN_STEP_S} s; use a factor of at most {:.0}",
            (dt_s / MIN_STEP_S).floor()
        );
    }
    Ok(dt)
}
