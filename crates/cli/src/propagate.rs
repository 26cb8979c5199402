//! `roller-isolation propagate` and `roller-isolation merge` (aliases
//! `cargo xtask propagate` and `cargo xtask merge`): the uncertainty of a
//! study's inputs, propagated through its fixed-base model and its whole
//! Table 2; a run split into shards and merged back.

use std::path::{Path, PathBuf};

use anyhow::Context;
use uncertainty::paper_model::{StudyFiles, StudyPropagation};
use uncertainty::{Band, Run, Set, Shard};

use crate::io;

/// The command line of `propagate`.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct PropagateCmd {
    /// The frame, in the layout of data/building.toml.
    #[arg(long)]
    pub building: Option<PathBuf>,
    /// The bearing, in the layout of data/bearing.toml.
    #[arg(long)]
    pub bearing: Option<PathBuf>,
    /// The study (records, designs, readings), in the layout of data/study.toml.
    #[arg(long)]
    pub study: Option<PathBuf>,
    /// The uncertain parameters, in the layout of data/uncertainty.toml.
    #[arg(long)]
    pub uncertainty: Option<PathBuf>,
    /// The directory the study file's record paths are relative to
    /// (default: the study file's directory).
    #[arg(long)]
    pub records_root: Option<PathBuf>,
    /// `parameters` (the readings held at the files' own) or `all`.
    #[arg(long, default_value = "parameters")]
    pub set: String,
    /// Samples of the whole run (default: the uncertainty file's); with
    /// `--sobol`, the design's base rows N (default: the file's
    /// `[sobol] base_samples`).
    #[arg(long)]
    pub samples: Option<usize>,
    /// Run the Saltelli design of the Sobol indices instead of the bands'
    /// sample: N (groups + 2) evaluations, a group being the parameters
    /// that share a `group` in the uncertainty file (or one alone).
    #[arg(long)]
    pub sobol: bool,
    /// Run only shard K of N (`K/N`, 1-based): a contiguous slice of the samples.
    #[arg(long, default_value = "1/1")]
    pub shard: String,
    /// Write the run (or the shard) as JSON here.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write each output's 5 %, 50 % and 95 % percentiles as CSV here
    /// (a whole bands run only).
    #[arg(long)]
    pub bands: Option<PathBuf>,
    /// Also write each output's first-order and total Sobol index per
    /// group, with 95 % bootstrap intervals, as CSV here (a whole `--sobol`
    /// run only).
    #[arg(long)]
    pub indices: Option<PathBuf>,
}

/// A run's inputs, read and checked.
pub struct Loaded {
    /// The study's files.
    pub texts: [(String, String); 3],
    /// The uncertainty file's text and name.
    pub uncertainty: (String, String),
    /// The records, per record entry, per component.
    pub records: Vec<Vec<motion::Record>>,
    /// The bytes of the record files, in order (for the digest).
    pub record_bytes: Vec<Vec<u8>>,
}

impl PropagateCmd {
    fn load(&self) -> anyhow::Result<Loaded> {
        let given = |p: &Option<PathBuf>, option: &str| {
            p.clone().ok_or_else(|| {
                anyhow::anyhow!("{option} is required (a file in the layout of data/{}.toml)", &option[2..])
            })
        };
        let (building, bearing, study_path, uncertainty) = (
            given(&self.building, "--building")?,
            given(&self.bearing, "--bearing")?,
            given(&self.study, "--study")?,
            given(&self.uncertainty, "--uncertainty")?,
        );
        let read = |p: &Path| -> anyhow::Result<(String, String)> { Ok((p.display().to_string(), io::read_text(p)?)) };
        let texts = [read(&building)?, read(&bearing)?, read(&study_path)?];
        let study = params::StudyFile::parse(&texts[2].1, &texts[2].0)?;
        let root = match &self.records_root {
            Some(r) => r.clone(),
            None => study_path.parent().map(Path::to_path_buf).unwrap_or_default(),
        };
        let mut records = Vec::new();
        let mut record_bytes = Vec::new();
        for r in &study.record {
            let mut comps = Vec::new();
            for c in &r.components {
                let path = root.join(c);
                let text = io::read_text(&path)?;
                comps.push(motion::parse_at2(&text, &path.display().to_string())?);
                record_bytes.push(text.into_bytes());
            }
            records.push(comps);
        }
        Ok(Loaded { texts, uncertainty: read(&uncertainty)?, records, record_bytes })
    }

    /// Runs the command.
    pub fn run(&self) -> anyhow::Result<()> {
        let set = Set::parse(&self.set).map_err(|e| anyhow::anyhow!("--set: {e}"))?;
        let shard = Shard::parse(&self.shard)?;
        if self.bands.is_some() && shard != Shard::WHOLE {
            anyhow::bail!(
                "--bands needs the whole run, not --shard {}: merge the shards first (`merge ... --bands`)",
                self.shard
            );
        }
        if self.indices.is_some() && shard != Shard::WHOLE {
            anyhow::bail!(
                "--indices needs the whole run, not --shard {}: merge the shards first (`merge ... --indices`)",
                self.shard
            );
        }
        match (self.sobol, &self.bands, &self.indices) {
            (true, Some(_), _) => anyhow::bail!("--bands is for a bands run: drop --sobol, or write --indices"),
            (false, _, Some(_)) => anyhow::bail!("--indices needs a Sobol run: add --sobol"),
            _ => {}
        }
        let outputs = [
            ("--out", Some(self.out.as_path())),
            ("--bands", self.bands.as_deref()),
            ("--indices", self.indices.as_deref()),
        ];
        io::check_outputs(&outputs)?;
        let inputs: Vec<&Path> = [&self.building, &self.bearing, &self.study, &self.uncertainty]
            .into_iter()
            .flatten()
            .map(PathBuf::as_path)
            .collect();
        io::refuse_outputs_onto_inputs(&outputs, &inputs, &[])?;
        let loaded = self.load()?;
        let run = run_set(&loaded, set, self.samples, shard, self.sobol)?;
        io::write_atomic(&self.out, serde_json::to_string(&run)?.as_bytes())?;
        if let Some(path) = &self.indices {
            io::write_atomic(path, indices_csv(&run)?.as_bytes())?;
        }
        println!(
            "{} samples ({} to {}) of {} ({} parameters, {} outputs) written to {}",
            run.cases.len(),
            run.cases.first().map_or(0, |c| c.index),
            run.cases.last().map_or(0, |c| c.index),
            run.samples,
            run.parameters.len(),
            run.outputs.len(),
            self.out.display()
        );
        if let Some(path) = &self.bands {
            io::write_atomic(path, bands_csv(&run)?.as_bytes())?;
        }
        Ok(())
    }
}

/// Shard `shard` of the run of `set` over `loaded`: the bands' sample of
/// `samples` (default the uncertainty file's count), or with `sobol` the
/// Saltelli design of `samples` base rows (default the file's `[sobol]
/// base_samples`).
pub fn run_set(loaded: &Loaded, set: Set, samples: Option<usize>, shard: Shard, sobol: bool) -> anyhow::Result<Run> {
    let [(bo, bt), (ro, rt), (so, st)] = &loaded.texts;
    let p = StudyPropagation {
        files: StudyFiles { building: (bo, bt), bearing: (ro, rt), study: (so, st) },
        uncertainty: (&loaded.uncertainty.0, &loaded.uncertainty.1),
        records: &loaded.records,
        digest_extra: loaded.record_bytes.iter().map(Vec::as_slice).collect(),
    };
    let (what, counted) = if sobol { ("Sobol design", "evaluations") } else { ("propagation", "samples") };
    let _step = crate::progress::step(format!("{what} of the {set:?} set"));
    let meter = crate::progress::Meter::new(counted);
    let report = |done, total| meter.report(done, total);
    let run = if sobol {
        p.run_sobol(set, samples, shard, dynamics::Progress::to(&report))?
    } else {
        p.run(set, samples, shard, dynamics::Progress::to(&report))?
    };
    meter.finish();
    Ok(run)
}

/// Each output's Sobol indices per group, one CSV row each: the first-order
/// and total index and their 95 % bootstrap intervals.
pub fn indices_csv(run: &Run) -> anyhow::Result<String> {
    let design = run.sobol.as_ref().context("not a Sobol run (made without --sobol)")?;
    let mut rows = Vec::new();
    for name in &run.outputs {
        let indices = run.sobol_indices(name).context("the run is not whole: merge its shards first")?;
        for (g, i) in design.groups.iter().zip(indices) {
            rows.push(vec![
                name.clone(),
                g.clone(),
                i.first.to_string(),
                i.first_ci.0.to_string(),
                i.first_ci.1.to_string(),
                i.total.to_string(),
                i.total_ci.0.to_string(),
                i.total_ci.1.to_string(),
            ]);
        }
    }
    crate::io::csv_table(&["output", "group", "first", "first_lo", "first_hi", "total", "total_lo", "total_hi"], rows)
}

/// Each output's percentiles, one CSV row per output.
pub fn bands_csv(run: &Run) -> anyhow::Result<String> {
    let rows = run.outputs.iter().map(|name| {
        let b = Band::of(&run.output(name, run.cases.len()).unwrap_or_default());
        vec![name.clone(), b.p05.to_string(), b.median.to_string(), b.p95.to_string()]
    });
    crate::io::csv_table(&["output", "p05", "median", "p95"], rows)
}

/// The command line of `merge`.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct MergeCmd {
    /// The shards' JSON files, in any order.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// Write the merged run here.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write each output's percentiles as CSV here.
    #[arg(long)]
    pub bands: Option<PathBuf>,
    /// Also write the Sobol indices as CSV here (shards of a `--sobol` run).
    #[arg(long)]
    pub indices: Option<PathBuf>,
    /// Let `--out` replace one of the shards (refused without).
    #[arg(long)]
    pub overwrite: bool,
}

impl MergeCmd {
    /// Runs the command.
    pub fn run(&self) -> anyhow::Result<()> {
        io::check_outputs(&[
            ("--out", Some(self.out.as_path())),
            ("--bands", self.bands.as_deref()),
            ("--indices", self.indices.as_deref()),
        ])?;
        // --out onto one of its shards is what --overwrite allows.
        let inputs: Vec<&Path> = self.parts.iter().map(PathBuf::as_path).collect();
        let out = if self.overwrite { None } else { Some(self.out.as_path()) };
        io::refuse_outputs_onto_inputs(
            &[("--out", out), ("--bands", self.bands.as_deref()), ("--indices", self.indices.as_deref())],
            &inputs,
            &["--out"],
        )?;
        let parts = self
            .parts
            .iter()
            .map(|p| {
                serde_json::from_str::<Run>(&io::read_text(p)?)
                    .with_context(|| format!("{}: not a propagation run", p.display()))
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let run = uncertainty::merge(parts)?;
        if run.sobol.is_some() && self.bands.is_some() {
            anyhow::bail!("--bands is for a bands run; these shards are of a Sobol run: write --indices");
        }
        let indices = self.indices.as_ref().map(|p| Ok::<_, anyhow::Error>((p, indices_csv(&run)?))).transpose()?;
        io::write_atomic_unless_input(&self.out, serde_json::to_string(&run)?.as_bytes(), self.overwrite)?;
        if let Some(path) = &self.bands {
            io::write_atomic(path, bands_csv(&run)?.as_bytes())?;
        }
        if let Some((path, csv)) = indices {
            io::write_atomic(path, csv.as_bytes())?;
        }
        println!("{} shards merged: {} samples written to {}", self.parts.len(), run.samples, self.out.display());
        Ok(())
    }
}
