//! The paper's case: each sample perturbs the building, bearing and study
//! files, builds the frame from them as `reproduce` does
//! ([`model::Building::from_file`]), and runs its fixed-base modal model
//! (Table 1's numerical columns) and the whole Table 2 under the study
//! file's readings ([`study::paper_study::compute_for`]: 24 runs for the paper's
//! study).

use std::collections::BTreeMap;

use crate::spec::{Draw, Spec};

/// The three files of a study, as text, with the names errors give them.
pub struct StudyFiles<'a> {
    /// The building file (`data/building.toml` layout): origin, text.
    pub building: (&'a str, &'a str),
    /// The bearing file: origin, text.
    pub bearing: (&'a str, &'a str),
    /// The study file: origin, text.
    pub study: (&'a str, &'a str),
}

/// The case, ready to run any sample.
pub struct StudyCase<'a> {
    docs: BTreeMap<String, toml::Table>,
    origins: BTreeMap<String, String>,
    records: &'a [Vec<motion::Record>],
    /// Every run of every sample, by its inputs, where samples repeat runs
    /// (a Sobol row whose group changes only some runs, or none, takes them
    /// from here); for the bands, whose samples never repeat one, only the
    /// records as the runs use them.
    memo: study::RunMemo<'a>,
}

impl<'a> StudyCase<'a> {
    /// The case of `files` with the study's `records` (per record entry,
    /// per component, as the study file lists them).
    pub fn new(files: &StudyFiles, records: &'a [Vec<motion::Record>]) -> Result<StudyCase<'a>, String> {
        let mut docs = BTreeMap::new();
        let mut origins = BTreeMap::new();
        for (name, (origin, text)) in [("building", files.building), ("bearing", files.bearing), ("study", files.study)]
        {
            let t: toml::Table = toml::from_str(text).map_err(|e| format!("{origin}: {e}"))?;
            docs.insert(name.to_string(), t);
            origins.insert(name.to_string(), origin.to_string());
        }
        Ok(StudyCase { docs, origins, records, memo: study::RunMemo::motions_only(records) })
    }

    /// The case, keeping every run of its samples to give to a later sample
    /// that repeats it (a Sobol design's rows): the same outputs to the bit.
    pub fn keeping_runs(mut self) -> StudyCase<'a> {
        self.memo = study::RunMemo::new(self.records);
        self
    }

    /// The parsed documents, by the names targets use (`building`,
    /// `bearing`, `study`), for [`Spec::parse`].
    pub fn documents(&self) -> &BTreeMap<String, toml::Table> {
        &self.docs
    }

    /// The three files as one sample's draws make them, parsed and
    /// validated as `reproduce` parses the originals.
    pub fn files(
        &self,
        spec: &Spec,
        draws: &[Draw],
    ) -> Result<(params::BuildingFile, params::BearingFile, params::StudyFile), String> {
        let mut docs = self.docs.clone();
        for (p, d) in spec.parameters.iter().zip(draws) {
            let doc = docs.get_mut(&p.file).ok_or_else(|| format!("no file `{}`", p.file))?;
            p.apply(doc, *d).map_err(|e| e.to_string())?;
        }
        let text = |name: &str| toml::to_string(&docs[name]).map_err(|e| format!("{}: {e}", self.origins[name]));
        let origin = |name: &str| format!("{} (perturbed)", self.origins[name]);
        let bf = params::BuildingFile::parse(&text("building")?, &origin("building")).map_err(|e| e.to_string())?;
        let brf = params::BearingFile::parse(&text("bearing")?, &origin("bearing")).map_err(|e| e.to_string())?;
        let sf = params::StudyFile::parse(&text("study")?, &origin("study")).map_err(|e| e.to_string())?;
        Ok((bf, brf, sf))
    }

    /// The outputs of one sample: `table1/mode<k>/f_num` (Hz) and
    /// `table1/mode<k>/zeta_num` (%) of the fixed-base model, then every
    /// cell of Table 2 by its ledger id.
    pub fn run(&self, spec: &Spec, draws: &[Draw]) -> Result<Vec<(String, f64)>, String> {
        let (bf, brf, sf) = self.files(spec, draws)?;
        let building = model::Building::from_file(&bf).map_err(|e| e.to_string())?;
        let mut out = Vec::new();
        for (k, m) in building.modes.iter().enumerate() {
            let w = 2.0 * std::f64::consts::PI * m.frequency_hz;
            let zeta = building.rayleigh.alpha_per_s / (2.0 * w) + building.rayleigh.beta_s * w / 2.0;
            out.push((format!("table1/mode{}/f_num", k + 1), m.frequency_hz));
            out.push((format!("table1/mode{}/zeta_num", k + 1), 100.0 * zeta));
        }
        let designs: Vec<bearing::BearingParams> = study::paper_study::design_bearings(&building, &brf, &sf)
            .map_err(|e| e.to_string())?
            .into_iter()
            .map(|d| d.2)
            .collect();
        let method = model::solver_method(sf.solver.method, sf.si.rtol, sf.si.atol);
        let res = study::paper_study::compute_for_in(&self.memo, &building, &designs, &sf.readings, method)
            .map_err(|e| e.to_string())?;
        out.extend(study::paper_study::cells(&sf, &res, &sf.readings));
        Ok(out)
    }
}

/// A propagation of a study: the files, the uncertainty file (origin,
/// text), the study's records, and what else the digest must cover (the
/// records' bytes, when they were read from files).
pub struct StudyPropagation<'a> {
    /// The study's files.
    pub files: StudyFiles<'a>,
    /// The uncertainty file: origin, text.
    pub uncertainty: (&'a str, &'a str),
    /// The records, per record entry, per component.
    pub records: &'a [Vec<motion::Record>],
    /// Further bytes the inputs' digest covers.
    pub digest_extra: Vec<&'a [u8]>,
}

impl StudyPropagation<'_> {
    /// The validated uncertainty file, restricted to `set`.
    pub fn spec(&self, set: crate::Set) -> Result<Spec, crate::UncertaintyError> {
        let case = StudyCase::new(&self.files, self.records)
            .map_err(|reason| crate::UncertaintyError::Sample { index: 0, reason })?;
        Ok(Spec::parse(self.uncertainty.1, self.uncertainty.0, case.documents())?.of_set(set))
    }

    /// Shard `shard` of the run of `set` with `samples` samples (default
    /// the uncertainty file's count), telling `progress` of each sample done.
    pub fn run(
        &self,
        set: crate::Set,
        samples: Option<usize>,
        shard: crate::Shard,
        progress: dynamics::Progress,
    ) -> Result<crate::Run, crate::UncertaintyError> {
        let (case, spec, digest) = self.prepare(set, &[])?;
        let samples = samples.unwrap_or(spec.sampling.samples);
        crate::propagate(&spec, samples, shard, &digest, &|draws| case.run(&spec, draws), progress)
    }

    /// Shard `shard` of the Sobol run of `set`: the Saltelli design of
    /// `base` rows (default the uncertainty file's `[sobol] base_samples`)
    /// over the file's groups, telling `progress` of each evaluation done.
    pub fn run_sobol(
        &self,
        set: crate::Set,
        base: Option<usize>,
        shard: crate::Shard,
        progress: dynamics::Progress,
    ) -> Result<crate::Run, crate::UncertaintyError> {
        let (_, spec, _) = self.prepare(set, &[])?;
        let base = match (base, &spec.sobol) {
            (Some(b), _) => b,
            (None, Some(s)) => s.base_samples,
            (None, None) => {
                return Err(crate::invalid(
                    self.uncertainty.0,
                    "sobol.base_samples".into(),
                    "missing: give `[sobol] base_samples` in the file or a count on the command line".into(),
                ));
            }
        };
        let design = crate::Saltelli::new(base, &spec.groups(), spec.parameters.len());
        let tag = format!("sobol {base}");
        let (case, spec, digest) = self.prepare(set, &[tag.as_bytes()])?;
        let case = case.keeping_runs();
        crate::propagate_sobol(&spec, &design, shard, &digest, &|draws| case.run(&spec, draws), progress)
    }

    /// The study case, the spec of `set` and the digest of every input
    /// (with `extra`).
    fn prepare(
        &self,
        set: crate::Set,
        extra: &[&[u8]],
    ) -> Result<(StudyCase<'_>, Spec, String), crate::UncertaintyError> {
        let case = StudyCase::new(&self.files, self.records)
            .map_err(|reason| crate::UncertaintyError::Sample { index: 0, reason })?;
        let spec = Spec::parse(self.uncertainty.1, self.uncertainty.0, case.documents())?.of_set(set);
        let f = &self.files;
        let mut parts: Vec<&[u8]> = vec![
            self.uncertainty.1.as_bytes(),
            f.building.1.as_bytes(),
            f.bearing.1.as_bytes(),
            f.study.1.as_bytes(),
            set.name().as_bytes(),
        ];
        parts.extend(self.digest_extra.iter().copied());
        parts.extend(extra.iter().copied());
        let digest = crate::inputs_digest(&parts);
        Ok((case, spec, digest))
    }
}
