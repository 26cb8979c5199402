//! The inputs of the stages, loaded and validated once, and the one way a
//! stage reaches a file: [`Source`].

use std::collections::{BTreeMap, BTreeSet};
use std::sync::{Arc, Mutex};

use ledger::Ledger;
use params::emulator_file::EmulatorFile;
use recording::Recording;

/// The uncertainty file, in the data directory.
pub const UNCERTAINTY_FILE: &str = "uncertainty.toml";

/// Where the stages' files come from. Names are relative to the data
/// directory (`"building.toml"`, `"lab/impact.mcap"`).
///
/// An implementation decides what a read means: the reproduction's reads
/// `data/`, a test's ([`MemorySource`]) serves files from memory. What a
/// stage read is recorded by its [`Inputs`] ([`Inputs::for_stage`]), not
/// here, so that stages that run side by side keep apart what they read.
pub trait Source: Send + Sync {
    /// The bytes of `file`.
    fn read(&self, file: &str) -> anyhow::Result<Vec<u8>>;
    /// Whether `file` exists.
    fn exists(&self, file: &str) -> bool;
    /// The file's name as errors and the report show it (`data/...`).
    fn shown(&self, file: &str) -> String {
        format!("data/{file}")
    }
}

/// Files held in memory: for tests, and for running the stages on inputs
/// that never touch a disk.
#[derive(Default)]
pub struct MemorySource {
    files: BTreeMap<String, Vec<u8>>,
}

impl MemorySource {
    /// A source serving `files` (name relative to the data directory, bytes).
    pub fn new(files: impl IntoIterator<Item = (String, Vec<u8>)>) -> MemorySource {
        MemorySource { files: files.into_iter().collect() }
    }
}

impl Source for MemorySource {
    fn read(&self, file: &str) -> anyhow::Result<Vec<u8>> {
        self.files.get(file).cloned().ok_or_else(|| anyhow::anyhow!("cannot read {}: no such file", self.shown(file)))
    }

    fn exists(&self, file: &str) -> bool {
        self.files.contains_key(file)
    }
}

/// The inputs every stage may read, loaded and validated once.
///
/// The fields are private: a stage reaches them through the accessors,
/// which note the file behind each in this handle's record of reads, and
/// reaches any other file through [`Inputs::read_text`],
/// [`Inputs::read_bytes`] and [`Inputs::exists`], which go to the source and
/// are noted alike. [`Inputs::for_stage`] gives each stage a handle on the
/// same loaded inputs with a record of its own: what its cache is keyed on.
pub struct Inputs {
    loaded: Arc<Loaded>,
    /// The stage this handle serves (its progress is told under this name).
    stage: &'static str,
    /// Every file reached through this handle, by its name in the data
    /// directory.
    reads: Mutex<BTreeSet<String>>,
}

/// What [`Inputs::load`] loads, shared by every stage's handle.
struct Loaded {
    source: Box<dyn Source>,
    code_version: String,
    building: params::BuildingFile,
    bearing: params::BearingFile,
    study: params::StudyFile,
    /// The records of the study, per record entry, per component, parsed.
    records: Vec<Vec<motion::Record>>,
    ledger: Ledger,
    /// The building of building.toml, its fixed-base modes solved once.
    model: model::Building,
    /// The texts of building.toml, bearing.toml and study.toml, with the
    /// names errors give them, for the stages that perturb them.
    texts: [(String, String); 3],
    /// Told of the long stages' progress, (stage, done, total) (the
    /// caller's display; none by default: the stages do no I/O).
    progress: Option<StageProgress>,
}

/// A caller's progress display: (stage, done, total).
type StageProgress = Box<dyn Fn(&str, usize, usize) + Send + Sync>;

impl Inputs {
    /// Loads and validates building.toml, bearing.toml, study.toml, the
    /// study's records and published.toml from `source`, and builds the
    /// building's model once. `code_version` names the code that runs the
    /// stages (the Performance stage compares the benchmarks' with it).
    pub fn load(source: Box<dyn Source>, code_version: String) -> anyhow::Result<Inputs> {
        let text = |file: &str| -> anyhow::Result<(String, String)> {
            let shown = source.shown(file);
            let bytes = source.read(file)?;
            let t = String::from_utf8(bytes).map_err(|e| anyhow::anyhow!("{shown}: not UTF-8 text ({e})"))?;
            Ok((shown, t))
        };
        let (building_shown, building_text) = text("building.toml")?;
        let building = params::BuildingFile::parse(&building_text, &building_shown)?;
        let (bearing_shown, bearing_text) = text("bearing.toml")?;
        let bearing = params::BearingFile::parse(&bearing_text, &bearing_shown)?;
        let (study_shown, study_text) = text("study.toml")?;
        let study = params::StudyFile::parse(&study_text, &study_shown)?;
        anyhow::ensure!(
            study.readings.damping == bearing.readings.isolated_damping,
            "{study_shown}: readings.damping ({:?}) differs from {bearing_shown} readings.isolated_damping ({:?}); one damping reading serves both",
            study.readings.damping,
            bearing.readings.isolated_damping
        );
        let records = study
            .record
            .iter()
            .map(|r| {
                r.components
                    .iter()
                    .map(|c| {
                        let (shown, t) = text(c)?;
                        Ok(motion::parse_at2(&t, &shown)?)
                    })
                    .collect::<anyhow::Result<Vec<_>>>()
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let (ledger_shown, ledger_text) = text("published.toml")?;
        let ledger = Ledger::parse(&ledger_text, &ledger_shown)?;
        let model = model::Building::from_file(&building).map_err(|e| anyhow::anyhow!("{building_shown}: {e}"))?;
        let texts = [(building_shown, building_text), (bearing_shown, bearing_text), (study_shown, study_text)];
        let loaded =
            Loaded { source, code_version, building, bearing, study, records, ledger, model, texts, progress: None };
        Ok(Inputs { loaded: Arc::new(loaded), stage: "", reads: Mutex::default() })
    }

    /// A handle on the same loaded inputs for the stage `name`, with an
    /// empty record of reads: stages that run side by side each record
    /// their own.
    pub fn for_stage(&self, name: &'static str) -> Inputs {
        Inputs { loaded: Arc::clone(&self.loaded), stage: name, reads: Mutex::default() }
    }

    /// Every file reached through this handle since the last call, by its
    /// name in the data directory, sorted; the record starts empty again.
    pub fn take_reads(&self) -> BTreeSet<String> {
        std::mem::take(&mut *self.reads.lock().unwrap_or_else(|poisoned| poisoned.into_inner()))
    }

    /// Notes that this handle's stage depends on `file`.
    fn note(&self, file: &str) {
        self.reads.lock().unwrap_or_else(|poisoned| poisoned.into_inner()).insert(file.to_string());
    }

    /// Has the long stages (the uncertainty propagation) tell `progress`
    /// of each unit of work done, as (stage, done, total). Only before any
    /// stage's handle is made ([`Inputs::for_stage`]): an error after.
    pub fn set_progress(
        &mut self,
        progress: impl Fn(&str, usize, usize) + Send + Sync + 'static,
    ) -> anyhow::Result<()> {
        let loaded = Arc::get_mut(&mut self.loaded)
            .ok_or_else(|| anyhow::anyhow!("the progress display is set before the stages' handles are made"))?;
        loaded.progress = Some(Box::new(progress));
        Ok(())
    }

    /// Tells the caller's progress display, if any, that `done` of `total`
    /// of this handle's stage are done.
    pub fn report_progress(&self, done: usize, total: usize) {
        if let Some(p) = &self.loaded.progress {
            p(self.stage, done, total);
        }
    }

    /// building.toml.
    pub fn building(&self) -> &params::BuildingFile {
        self.note("building.toml");
        &self.loaded.building
    }

    /// bearing.toml.
    pub fn bearing(&self) -> &params::BearingFile {
        self.note("bearing.toml");
        &self.loaded.bearing
    }

    /// study.toml.
    pub fn study(&self) -> &params::StudyFile {
        self.note("study.toml");
        &self.loaded.study
    }

    /// The study's records (study.toml names them), per record entry, per
    /// component.
    pub fn records(&self) -> &[Vec<motion::Record>] {
        self.note("study.toml");
        for r in &self.loaded.study.record {
            for c in &r.components {
                self.note(c);
            }
        }
        &self.loaded.records
    }

    /// published.toml.
    pub fn ledger(&self) -> &Ledger {
        self.note("published.toml");
        &self.loaded.ledger
    }

    /// The building of building.toml.
    pub fn model(&self) -> &model::Building {
        self.note("building.toml");
        &self.loaded.model
    }

    /// The texts of building.toml, bearing.toml and study.toml (name shown
    /// in errors, text), for perturbing them (the uncertainty stage).
    pub fn texts(&self) -> &[(String, String); 3] {
        for f in ["building.toml", "bearing.toml", "study.toml"] {
            self.note(f);
        }
        &self.loaded.texts
    }

    /// The bearing simulations' integration tolerances (bearing.toml's `[solver]`).
    pub fn bearing_tolerances(&self) -> dynamics::Tolerances {
        let s = &self.bearing().si.solver;
        model::solver_tolerances(s.rtol, s.atol)
    }

    /// How the bearing simulations are solved (bearing.toml's `[solver]`).
    pub fn bearing_method(&self) -> dynamics::Method {
        let b = self.bearing();
        model::solver_method(b.solver.method, b.si.solver.rtol, b.si.solver.atol)
    }

    /// How the study's isolated runs are solved (study.toml's `[solver]`).
    pub fn study_method(&self) -> dynamics::Method {
        let s = self.study();
        model::solver_method(s.solver.method, s.si.rtol, s.si.atol)
    }

    /// The study's integration tolerances (study.toml's `[solver]`).
    pub fn study_tolerances(&self) -> dynamics::Tolerances {
        let s = &self.study().si;
        model::solver_tolerances(s.rtol, s.atol)
    }

    /// The bearing of each of the study's designs (name, label, bearing),
    /// with m_t and the friction model of bearing.toml.
    pub fn design_bearings(&self) -> anyhow::Result<Vec<(String, String, bearing::BearingParams)>> {
        Ok(study::paper_study::design_bearings(self.model(), self.bearing(), self.study())?)
    }

    /// The building on bearings under `readings`, in the given discretisation.
    pub fn isolated_structure(
        &self,
        readings: &params::bearing_file::BearingReadings,
        disc: model::equations::Discretisation,
    ) -> anyhow::Result<dynamics::Structure> {
        let m = self.model();
        Ok(m.on_bearings(m.bearing(self.bearing(), readings)?, readings.isolated_damping, disc)?)
    }

    /// The propagation of the study of these inputs under the uncertainty
    /// file `(name shown, text)`.
    pub fn propagation<'a>(
        &'a self,
        uncertainty: (&'a str, &'a str),
    ) -> uncertainty::paper_model::StudyPropagation<'a> {
        let [(bo, bt), (ro, rt), (so, st)] = self.texts();
        uncertainty::paper_model::StudyPropagation {
            files: uncertainty::paper_model::StudyFiles { building: (bo, bt), bearing: (ro, rt), study: (so, st) },
            uncertainty,
            records: self.records(),
            digest_extra: Vec::new(),
        }
    }

    /// The version of the code running the stages.
    pub fn code_version(&self) -> &str {
        &self.loaded.code_version
    }

    /// `file` as text.
    pub fn read_text(&self, file: &str) -> anyhow::Result<String> {
        String::from_utf8(self.read_bytes(file)?)
            .map_err(|e| anyhow::anyhow!("{}: not UTF-8 text ({e})", self.shown(file)))
    }

    /// `file` as bytes.
    pub fn read_bytes(&self, file: &str) -> anyhow::Result<Vec<u8>> {
        self.note(file);
        self.loaded.source.read(file)
    }

    /// Whether `file` exists (noted as read either way).
    pub fn exists(&self, file: &str) -> bool {
        self.note(file);
        self.loaded.source.exists(file)
    }

    /// `file`'s name as errors and the report show it.
    pub fn shown(&self, file: &str) -> String {
        self.loaded.source.shown(file)
    }

    /// The emulator's description, lab/emulator.toml.
    pub fn emulator(&self) -> anyhow::Result<EmulatorFile> {
        let file = "lab/emulator.toml";
        Ok(EmulatorFile::parse(&self.read_text(file)?, &self.shown(file))?)
    }

    /// The emulated recording lab/`name`.
    pub fn recording(&self, name: &str) -> anyhow::Result<Recording> {
        let file = format!("lab/{name}");
        let bytes = self.read_bytes(&file).map_err(|e| anyhow::anyhow!("{e} (run `cargo xtask emulate`)"))?;
        Ok(Recording::from_mcap(&bytes, &self.shown(&file))?)
    }
}
