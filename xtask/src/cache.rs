//! The stage cache of `cargo xtask reproduce`: a stage's output is kept
//! under `target/xtask-cache/<stage>.json` (or `--cache DIR`) with the key it was computed
//! for: the stage's name, the code version and the SHA-256 of every input
//! file the stage read while it ran (recorded by its handle on the inputs,
//! `Inputs::for_stage`, not listed by hand, so that a stage cannot depend on a file its key does not
//! hold).  A stage whose recorded inputs and code are unchanged is not rerun.
//!
//! A cache file that does not parse, whose key is not its own, or whose
//! payload does not match the checksum written beside it is reported as
//! damaged and the stage reruns; a damaged cache is never used.  The cache
//! is outside the committed outputs: deleting it only costs time.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::provenance::{InputFile, hex};
use crate::{output, paths};
use pipeline::StageOutput;

/// What a stage's result is keyed on.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct StageKey {
    pub stage: String,
    pub code_version: String,
    pub inputs: Vec<(String, String)>,
}

impl StageKey {
    pub fn new(stage: &str, code_version: &str, inputs: &[InputFile]) -> Self {
        StageKey {
            stage: stage.into(),
            code_version: code_version.into(),
            inputs: inputs.iter().map(|f| (f.path.clone(), f.sha256.clone())).collect(),
        }
    }

    pub fn digest(&self) -> String {
        let mut h = Sha256::new();
        h.update(serde_json::to_vec(self).expect("a key serialises"));
        hex(&h.finalize())
    }
}

#[derive(Serialize, Deserialize)]
struct Entry {
    key: StageKey,
    key_digest: String,
    /// SHA-256 of `payload`.
    payload_sha256: String,
    /// The stage output as JSON text, so that its checksum is over the exact bytes.
    payload: String,
}

/// Whether a stage runs, and why.
pub enum Decision {
    /// The output, and the inputs it was computed from (unchanged).
    Cached(Box<StageOutput>, Vec<InputFile>),
    Run(String),
}

/// Where the cache lives unless `--cache DIR` says otherwise.
pub fn default_dir() -> PathBuf {
    paths::root().join("target").join("xtask-cache")
}

fn file(dir: &Path, stage: &str) -> PathBuf {
    dir.join(format!("{stage}.json"))
}

/// Looks the stage up: its cached output when the code version and every
/// input it read last time are unchanged and the entry is intact,
/// otherwise the reason it must run.
pub fn lookup(dir: &Path, stage: &str, code_version: &str) -> Decision {
    let p = file(dir, stage);
    let text = match std::fs::read_to_string(&p) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Decision::Run("no cached result".into()),
        Err(e) => return Decision::Run(format!("cache unreadable ({e}); rebuilding it")),
    };
    let damaged = |why: &str| Decision::Run(format!("cache damaged ({}: {why}); rebuilding it", paths::shown(&p)));
    let Ok(entry) = serde_json::from_str::<Entry>(&text) else {
        return damaged("not a cache entry");
    };
    if entry.key_digest != entry.key.digest() || entry.key.stage != stage {
        return damaged("its key does not match its digest");
    }
    if hex(&Sha256::digest(entry.payload.as_bytes())) != entry.payload_sha256 {
        return damaged("payload checksum mismatch");
    }
    let mut why = Vec::new();
    if entry.key.code_version != code_version {
        why.push(format!("code changed ({} -> {code_version})", entry.key.code_version));
    }
    let mut files = Vec::new();
    for (path, sha) in &entry.key.inputs {
        match InputFile::of_read(path) {
            Ok(f) if f.sha256 == *sha => files.push(f),
            Ok(f) if f.sha256 == "absent" => why.push(format!("{path} removed")),
            Ok(_) if sha == "absent" => why.push(format!("new input {path}")),
            Ok(_) => why.push(format!("{path} changed")),
            Err(e) => why.push(format!("{path} unreadable ({e})")),
        }
    }
    if !why.is_empty() {
        return Decision::Run(why.join(", "));
    }
    match serde_json::from_str::<StageOutput>(&entry.payload) {
        Ok(out) => Decision::Cached(Box::new(out), files),
        Err(e) => damaged(&format!("payload does not parse: {e}")),
    }
}

/// Stores a stage's output.  Returns a note when the output cannot be
/// cached faithfully (it does not parse back to the same JSON, for
/// instance because it holds a non-finite number); the stage then simply
/// reruns next time.
pub fn store(dir: &Path, key: &StageKey, out: &StageOutput) -> anyhow::Result<Option<String>> {
    let payload = serde_json::to_string(out)?;
    match serde_json::from_str::<StageOutput>(&payload).map(|back| serde_json::to_string(&back)) {
        Ok(Ok(again)) if again == payload => {}
        _ => return Ok(Some("its output does not round-trip through JSON; not cached".into())),
    }
    let entry = Entry {
        key: key.clone(),
        key_digest: key.digest(),
        payload_sha256: hex(&Sha256::digest(payload.as_bytes())),
        payload,
    };
    output::write_atomic(&file(dir, &key.stage), serde_json::to_string(&entry)?.as_bytes())?;
    Ok(None)
}
