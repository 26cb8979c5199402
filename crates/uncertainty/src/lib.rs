//! How much of a study is inside the uncertainty of its inputs.
//!
//! An uncertainty file ([`spec`]) says which values of the input files are
//! uncertain and how; [`sample`] draws Owen-scrambled Sobol points, each
//! addressable by (seed, index); [`propagate`] runs a model on every sample
//! of a shard in parallel, results in index order (so the output does not
//! depend on the number of threads, nor on how the samples were sharded:
//! [`merge`]); [`bands`] gives percentile bands and [`sensitivity`] rank
//! regression and Sobol indices. [`paper_model`] is the paper's case: each
//! sample builds the frame from the perturbed files and runs its fixed-base
//! model and the whole Table 2.
//!
//! No I/O: files come in as text and go out as values.

#![warn(missing_docs)]

pub mod bands;
pub mod paper_model;
pub mod sample;
pub mod sensitivity;
pub mod shard;
pub mod spec;

use dynamics::Progress;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

pub use bands::Band;
pub use sensitivity::{Saltelli, SobolIndex};
pub use shard::Shard;
pub use spec::{Draw, Set, Spec};

/// A field of the uncertainty file that is out of range or inconsistent:
/// `params`' error, in the file `origin`.
pub(crate) fn invalid(origin: &str, field: String, reason: String) -> UncertaintyError {
    UncertaintyError::File(params::ParamError::Invalid { field, reason }.in_file(origin))
}

/// What can go wrong, with what the user needs to fix it.
#[derive(Debug, thiserror::Error)]
pub enum UncertaintyError {
    /// The uncertainty file (or an input file it draws on) cannot be used:
    /// not TOML, not its layout, or a field out of range, with the file and
    /// field as `params` names them (one error type for every file the
    /// tool reads).
    #[error(transparent)]
    File(#[from] params::ParamError),
    /// A draw could not be applied to its target.
    #[error("parameter {parameter}: {reason}")]
    Apply {
        /// The parameter's name.
        parameter: String,
        /// What is wrong.
        reason: String,
    },
    /// A shard that does not exist.
    #[error("shard {shard}: {reason}")]
    Shard {
        /// The shard as written.
        shard: String,
        /// What is wrong.
        reason: String,
    },
    /// A sample whose model run failed.
    #[error("sample {index}: {reason}")]
    Sample {
        /// The sample's index.
        index: usize,
        /// The model's error.
        reason: String,
    },
    /// Shards that do not make one run.
    #[error("merge: {0}")]
    Merge(String),
}

/// One evaluated sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case {
    /// The sample's index in the sequence.
    pub index: usize,
    /// Each parameter's draw as a number (shift in its unit, or the index of
    /// the alternative).
    pub draws: Vec<f64>,
    /// The model's outputs, in the order of [`Run::outputs`].
    pub values: Vec<f64>,
}

/// The samples of a run, or of one shard of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Run {
    /// What the run was made from (the caller's digest of its inputs), so
    /// that shards of different inputs are never merged.
    pub inputs_digest: String,
    /// Seed of the sequence.
    pub seed: u32,
    /// Samples of the whole run.
    pub samples: usize,
    /// The parameters' names, one per draw.
    pub parameters: Vec<String>,
    /// The outputs' names, one per value.
    pub outputs: Vec<String>,
    /// The evaluated samples, by index.
    pub cases: Vec<Case>,
    /// The Saltelli design the samples follow, for a Sobol run (`samples`
    /// is then its evaluations); absent for a bands run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sobol: Option<Saltelli>,
    /// A digest (SHA-256, hex) of the run's results (its digest of inputs,
    /// parameters, outputs and every case's index, draws and values to the
    /// bit), so that a shard edited after it was made is never merged.
    #[serde(default)]
    pub results_digest: String,
}

impl Run {
    /// The digest of this run's results, as [`Run::results_digest`] holds it.
    pub fn digest_of_results(&self) -> String {
        let mut bytes: Vec<u8> = Vec::new();
        for text in [&self.inputs_digest].into_iter().chain(&self.parameters).chain(&self.outputs) {
            bytes.extend((text.len() as u64).to_le_bytes());
            bytes.extend(text.as_bytes());
        }
        for c in &self.cases {
            bytes.extend((c.index as u64).to_le_bytes());
            for v in c.draws.iter().chain(&c.values) {
                bytes.extend(v.to_bits().to_le_bytes());
            }
        }
        inputs_digest(&[&bytes])
    }

    /// This run with its results' digest set.
    fn signed(mut self) -> Run {
        self.results_digest = self.digest_of_results();
        self
    }
}

/// A model's outputs for one sample, by name, or why it failed.
pub type Outputs = Result<Vec<(String, f64)>, String>;

/// Runs `model` on every sample of `shard` of the run `spec` describes
/// with `samples` samples, in parallel, the cases in index order. `model`
/// receives a sample's draws and returns its outputs by name (the same
/// names, in the same order, for every sample). `progress` is told of each
/// sample done (`Progress::NONE` for none; the run is the same to the bit):
/// `(done, total)` samples of the shard, from the worker threads in no
/// particular order, so `done` counts, it does not index.
///
/// ```
/// use std::collections::BTreeMap;
/// use dynamics::Progress;
/// use uncertainty::{Band, Draw, Shard, Spec, propagate};
/// // One input file with a stiffness, and an uncertainty file that makes it
/// // uniform on +-10 %; the model is a closed form, u = F / k.
/// let doc: toml::Table = toml::from_str("[spring]\nk = { value = 1000.0, unit = \"N/m\" }").unwrap();
/// let docs: BTreeMap<String, toml::Table> = [("spring".to_string(), doc)].into();
/// let text = "[sampling]\nmethod = \"sobol-owen\"\nseed = 1\nsamples = 64\nreason = \"example\"\n\
///     [[parameter]]\nname = \"k\"\ntarget = \"spring:spring.k\"\ndistribution = \"uniform\"\n\
///     unit = \"N/m\"\nhalf_width = 100.0\nsource = \"example\"";
/// let spec = Spec::parse(text, "uncertainty.toml", &docs).unwrap();
/// let model = |d: &[Draw]| match d[0] {
///     Draw::Shift(dk) => Ok(vec![("u_m".to_string(), 10.0 / (1000.0 + dk))]),
///     _ => Err("k is continuous".to_string()),
/// };
/// let run = propagate(&spec, 64, Shard::WHOLE, "example", &model, Progress::NONE).unwrap();
/// let band = Band::of(&run.output("u_m", 64).unwrap());
/// // u = 10 / k for k in [900, 1100]: its 5-95 % band is inside [9.09, 11.1] mm.
/// assert!(band.p05 > 0.0909e-1 && band.p95 < 0.1111e-1 && band.contains(0.01));
/// ```
pub fn propagate(
    spec: &Spec,
    samples: usize,
    shard: Shard,
    inputs_digest: &str,
    model: &(dyn Fn(&[Draw]) -> Outputs + Sync),
    progress: Progress,
) -> Result<Run, UncertaintyError> {
    let seed = spec.sampling.seed;
    evaluate(spec, samples, shard, inputs_digest, &|e, d| sample::point(e, d, seed), model, progress, None)
}

/// The evaluations of shard `shard` of the Saltelli design `design` (its
/// `evaluations()` in all), for Sobol indices ([`Run::sobol_indices`] once
/// the shards are merged), telling `progress` of each one done.
pub fn propagate_sobol(
    spec: &Spec,
    design: &Saltelli,
    shard: Shard,
    inputs_digest: &str,
    model: &(dyn Fn(&[Draw]) -> Outputs + Sync),
    progress: Progress,
) -> Result<Run, UncertaintyError> {
    let seed = spec.sampling.seed;
    let total = design.evaluations();
    let coordinate = |e: usize, d: usize| design.coordinate(e, d, seed);
    evaluate(spec, total, shard, inputs_digest, &coordinate, model, progress, Some(design.clone()))
}

/// Runs `model` at the points `coordinate(index, parameter)` of shard
/// `shard` of `samples`, in parallel, the cases in index order.
#[allow(clippy::too_many_arguments)]
fn evaluate(
    spec: &Spec,
    samples: usize,
    shard: Shard,
    inputs_digest: &str,
    coordinate: &(dyn Fn(usize, usize) -> f64 + Sync),
    model: &(dyn Fn(&[Draw]) -> Outputs + Sync),
    progress: Progress,
    sobol: Option<Saltelli>,
) -> Result<Run, UncertaintyError> {
    if !(1..=sample::MAX_SAMPLES).contains(&samples) {
        return Err(UncertaintyError::Shard {
            shard: format!("{}/{}", shard.index, shard.count),
            reason: format!("{samples} samples is outside 1..={}", sample::MAX_SAMPLES),
        });
    }
    let range = shard.range(samples)?;
    let (done, total) = (std::sync::atomic::AtomicUsize::new(0), range.len());
    type Evaluated = Result<(Vec<f64>, Vec<(String, f64)>), UncertaintyError>;
    let results: Vec<Evaluated> = range
        .clone()
        .into_par_iter()
        .map(|index| {
            let draws: Vec<Draw> =
                spec.parameters.iter().enumerate().map(|(d, p)| p.draw(coordinate(index, d))).collect();
            let out = model(&draws).map_err(|reason| UncertaintyError::Sample { index, reason })?;
            if let Some((name, v)) = out.iter().find(|(_, v)| !v.is_finite()) {
                return Err(UncertaintyError::Sample { index, reason: format!("output {name} is {v}") });
            }
            progress.reached(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, total);
            Ok((draws.iter().map(|d| d.as_f64()).collect(), out))
        })
        .collect();
    let mut outputs: Option<Vec<String>> = None;
    let mut cases = Vec::new();
    for (index, r) in range.zip(results) {
        let (draws, out) = r?;
        let names: Vec<String> = out.iter().map(|(n, _)| n.clone()).collect();
        match &outputs {
            None => outputs = Some(names),
            Some(o) if *o != names => {
                return Err(UncertaintyError::Sample {
                    index,
                    reason: "its outputs differ from the first sample's".into(),
                });
            }
            Some(_) => {}
        }
        cases.push(Case { index, draws, values: out.into_iter().map(|(_, v)| v).collect() });
    }
    Ok(Run {
        inputs_digest: inputs_digest.to_string(),
        seed: spec.sampling.seed,
        samples,
        parameters: spec.parameters.iter().map(|p| p.name.clone()).collect(),
        outputs: outputs.unwrap_or_default(),
        cases,
        sobol,
        results_digest: String::new(),
    }
    .signed())
}

/// The run that the shards `parts` make together: the same inputs, seed,
/// sample count, parameters and outputs, every sample once. The result is
/// the run a single process would have made, case for case.
pub fn merge(mut parts: Vec<Run>) -> Result<Run, UncertaintyError> {
    let first = parts.first().ok_or_else(|| UncertaintyError::Merge("no shard given".into()))?;
    for (i, p) in parts.iter().enumerate() {
        if p.results_digest != p.digest_of_results() {
            return Err(UncertaintyError::Merge(format!(
                "shard {}'s results do not match their digest: the file was edited after it was made (or by an older version); make it again",
                i + 1
            )));
        }
        let same = p.inputs_digest == first.inputs_digest
            && p.seed == first.seed
            && p.samples == first.samples
            && p.parameters == first.parameters
            && p.sobol == first.sobol
            && (p.outputs == first.outputs || p.cases.is_empty() || first.cases.is_empty());
        if !same {
            return Err(UncertaintyError::Merge(format!(
                "shard {} was made from other inputs, seed, sample count, parameters or Sobol design than shard 1",
                i + 1
            )));
        }
    }
    let outputs = parts.iter().find(|p| !p.cases.is_empty()).map(|p| p.outputs.clone()).unwrap_or_default();
    let mut cases: Vec<Case> = parts.iter_mut().flat_map(|p| std::mem::take(&mut p.cases)).collect();
    cases.sort_by_key(|c| c.index);
    for (expected, c) in cases.iter().enumerate() {
        if c.index != expected {
            return Err(UncertaintyError::Merge(if c.index < expected {
                format!("sample {} appears twice", c.index)
            } else {
                format!("sample {expected} is missing")
            }));
        }
    }
    if cases.len() != parts[0].samples {
        return Err(UncertaintyError::Merge(format!("samples {}..{} are missing", cases.len(), parts[0].samples)));
    }
    let p = &parts[0];
    Ok(Run {
        inputs_digest: p.inputs_digest.clone(),
        seed: p.seed,
        samples: p.samples,
        parameters: p.parameters.clone(),
        outputs,
        cases,
        sobol: p.sobol.clone(),
        results_digest: String::new(),
    }
    .signed())
}

/// A digest (SHA-256, hex) of everything a run is made from, in order, for
/// [`Run::inputs_digest`].
pub fn inputs_digest(parts: &[&[u8]]) -> String {
    use sha2::Digest;
    let mut h = sha2::Sha256::new();
    for p in parts {
        h.update((p.len() as u64).to_le_bytes());
        h.update(p);
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

impl Run {
    /// The values of output `name` over the first `n` cases.
    pub fn output(&self, name: &str, n: usize) -> Option<Vec<f64>> {
        let j = self.outputs.iter().position(|o| o == name)?;
        Some(self.cases.iter().take(n).map(|c| c.values[j]).collect())
    }

    /// The Sobol indices of output `name`, one per group of the run's
    /// design, with 95 % bootstrap intervals (1,000 resamples, seeded by
    /// the run's seed); None for a bands run, an incomplete one (merge its
    /// shards first) or an unknown output.
    pub fn sobol_indices(&self, name: &str) -> Option<Vec<SobolIndex>> {
        let design = self.sobol.as_ref()?;
        if self.cases.len() != design.evaluations() {
            return None;
        }
        let values = self.output(name, self.cases.len())?;
        Some(design.indices(&values, 1000, u64::from(self.seed)))
    }

    /// The draws of parameter `i` over the first `n` cases.
    pub fn draws(&self, i: usize, n: usize) -> Vec<f64> {
        self.cases.iter().take(n).map(|c| c.draws[i]).collect()
    }
}
