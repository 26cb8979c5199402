//! The inputs of `cargo xtask reproduce`, loaded and validated once: the
//! parameter files, the records, the ledger and the model built from them;
//! and the loaders of the emulator's file and of the emulated recordings.

use ledger::Ledger;
use params::lab::EmulatorFile;
use recording::Recording;

use crate::paths;

/// The inputs every stage may read, loaded and validated once.
///
/// The fields are private: a stage reaches them through the accessors,
/// which note the file behind each (`paths::note_read`), so that a stage's
/// cache key holds every input it used.
pub struct Inputs {
    building: params::BuildingFile,
    bearing: params::BearingFile,
    study: params::StudyFile,
    /// The records of the study, per record entry, per component, parsed.
    records: Vec<Vec<motion::Record>>,
    ledger: Ledger,
    /// The building of data/building.toml, its fixed-base modes solved once.
    model: model::Building,
    /// The texts of data/building.toml, bearing.toml and study.toml, with
    /// the names errors give them, for the stages that perturb them.
    texts: [(String, String); 3],
}

impl Inputs {
    /// data/building.toml.
    pub fn building(&self) -> &params::BuildingFile {
        paths::note_read("building.toml");
        &self.building
    }

    /// data/bearing.toml.
    pub fn bearing(&self) -> &params::BearingFile {
        paths::note_read("bearing.toml");
        &self.bearing
    }

    /// data/study.toml.
    pub fn study(&self) -> &params::StudyFile {
        paths::note_read("study.toml");
        &self.study
    }

    /// The study's records (data/study.toml names them), per record entry,
    /// per component.
    pub fn records(&self) -> &[Vec<motion::Record>] {
        paths::note_read("study.toml");
        for r in &self.study.record {
            for c in &r.components {
                paths::note_read(c);
            }
        }
        &self.records
    }

    /// data/published.toml.
    pub fn ledger(&self) -> &Ledger {
        paths::note_read("published.toml");
        &self.ledger
    }

    /// The building of data/building.toml.
    pub fn model(&self) -> &model::Building {
        paths::note_read("building.toml");
        &self.model
    }

    /// The texts of data/building.toml, bearing.toml and study.toml (name
    /// shown in errors, text), for perturbing them (the uncertainty stage).
    pub fn texts(&self) -> &[(String, String); 3] {
        for f in ["building.toml", "bearing.toml", "study.toml"] {
            paths::note_read(f);
        }
        &self.texts
    }

    pub fn load() -> anyhow::Result<Inputs> {
        let building_path = paths::data("building.toml");
        let building_text = paths::read_to_string(&building_path)?;
        let building = params::BuildingFile::parse(&building_text, &paths::shown(&building_path))?;
        let bearing_path = paths::data("bearing.toml");
        let bearing_text = paths::read_to_string(&bearing_path)?;
        let bearing = params::BearingFile::parse(&bearing_text, &paths::shown(&bearing_path))?;
        let study_path = paths::data("study.toml");
        let study_text = paths::read_to_string(&study_path)?;
        let study = params::StudyFile::parse(&study_text, &paths::shown(&study_path))?;
        let texts = [
            (paths::shown(&building_path), building_text),
            (paths::shown(&bearing_path), bearing_text),
            (paths::shown(&study_path), study_text),
        ];
        anyhow::ensure!(
            study.readings.damping == bearing.readings.isolated_damping,
            "{}: readings.damping ({:?}) differs from {} readings.isolated_damping ({:?}); one damping reading serves both",
            paths::shown(&study_path),
            study.readings.damping,
            paths::shown(&bearing_path),
            bearing.readings.isolated_damping
        );
        let records = study
            .record
            .iter()
            .map(|r| {
                r.components
                    .iter()
                    .map(|c| {
                        let p = paths::data(c);
                        Ok(motion::parse_at2(&paths::read_to_string(&p)?, &paths::shown(&p))?)
                    })
                    .collect::<anyhow::Result<Vec<_>>>()
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let ledger_path = paths::data("published.toml");
        let ledger = Ledger::parse(&paths::read_to_string(&ledger_path)?, &paths::shown(&ledger_path))?;
        let model = model::Building::from_file(&building)
            .map_err(|e| anyhow::anyhow!("{}: {e}", paths::shown(&building_path)))?;
        Ok(Inputs { building, bearing, study, records, ledger, model, texts })
    }
}

pub fn load_emulator() -> anyhow::Result<EmulatorFile> {
    let p = paths::data("lab/emulator.toml");
    Ok(EmulatorFile::parse(&paths::read_data("lab/emulator.toml")?, &paths::shown(&p))?)
}

pub fn load_recording(name: &str) -> anyhow::Result<Recording> {
    let file = format!("lab/{name}");
    let bytes = paths::read_data_bytes(&file).map_err(|e| anyhow::anyhow!("{e} (run `cargo xtask emulate`)"))?;
    Ok(Recording::from_mcap(&bytes, &paths::shown(&paths::data(&file)))?)
}
