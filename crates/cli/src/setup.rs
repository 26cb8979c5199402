//! A user's building and bearing, read from TOML files in the layout of
//! `data/building.toml` and `data/bearing.toml`, turned into the model.

use std::path::Path;

use bearing::BearingParams;
use dynamics::Tolerances;
use model::Building;
use params::{BearingFile, BuildingFile};

use crate::io;

/// Everything a simulation or a study needs from the two files.
pub struct Setup {
    /// The building file as parsed.
    pub building_file: BuildingFile,
    /// The bearing file as parsed.
    pub bearing_file: BearingFile,
    /// The frame, its fixed-base modes and damping.
    pub building: Building,
    /// The bearing of `[isolated]`, carrying the mass the readings name.
    pub bearing: BearingParams,
    /// TR-BDF2 tolerances of the bearing file's `[solver]`.
    pub tolerances: Tolerances,
    /// The bearing file's `[solver] output_interval`, s.
    pub output_interval_s: f64,
    /// The bearing's displacement capacity (`[bearing] capacity`), m.
    pub capacity_m: f64,
}

impl Setup {
    /// Reads and checks both files; errors name the file and the field.
    pub fn load(building: &Path, bearing: &Path) -> anyhow::Result<Setup> {
        let shown_b = building.display().to_string();
        let building_file = BuildingFile::parse(&io::read_text(building)?, &shown_b)?;
        let shown_r = bearing.display().to_string();
        let bearing_file = BearingFile::parse(&io::read_text(bearing)?, &shown_r)?;
        let model = Building::from_file(&building_file).map_err(|e| anyhow::anyhow!("{shown_b}: {e}"))?;
        let bearing =
            model.bearing(&bearing_file, &bearing_file.readings).map_err(|e| anyhow::anyhow!("{shown_r}: {e}"))?;
        let s = &bearing_file.solver;
        let tolerances = model::solver_tolerances(&s.rtol, &s.atol);
        let output_interval_s = params::bearing_file::si(&s.output_interval, "solver.output_interval", "s");
        let capacity_m = params::bearing_file::si(&bearing_file.bearing.capacity, "bearing.capacity", "m");
        Ok(Setup { building_file, bearing_file, building: model, bearing, tolerances, output_interval_s, capacity_m })
    }

    /// A warning when a peak base displacement (m) exceeds the bearing's
    /// capacity: the model has no stops, so the run is beyond its validity.
    pub fn capacity_warning(&self, peak_base_displacement_m: f64, what: &str) -> Option<String> {
        (peak_base_displacement_m > self.capacity_m).then(|| {
            format!("warning: {what}: peak base displacement {peak_base_displacement_m:.4} m exceeds the bearing's capacity of {:.4} m ([bearing] capacity); the bearing would reach its stops, which the model does not include", self.capacity_m)
        })
    }
}

/// Reads a PEER `.AT2` record, naming the file in any error.
pub fn read_record(path: &Path) -> anyhow::Result<motion::Record> {
    Ok(motion::parse_at2(&io::read_text(path)?, &path.display().to_string())?)
}
