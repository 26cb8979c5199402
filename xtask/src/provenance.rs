//! Provenance: which input files (with their SHA-256) and which version of
//! the code produced each section of the report.  The code version is a
//! content hash of the sources and Cargo.lock, since a commit cannot name
//! its own hash; no timestamp, no path outside the project.

use std::path::Path;

use serde::Serialize;
use sha2::{Digest, Sha256};

use crate::paths;

/// Lower-case hexadecimal of a digest.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn collect(dir: &Path, out: &mut Vec<std::path::PathBuf>) -> anyhow::Result<()> {
    if !dir.exists() {
        return Ok(());
    }
    for entry in std::fs::read_dir(dir)? {
        let p = entry?.path();
        let name = p.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
        if name.starts_with('.') || name == "target" {
            continue;
        }
        if p.is_dir() {
            collect(&p, out)?;
        } else if matches!(p.extension().and_then(|e| e.to_str()), Some("rs" | "toml" | "tera")) {
            out.push(p);
        }
    }
    Ok(())
}

/// Content hash of the code: every .rs, .toml and .tera file under crates/,
/// xtask/ and src/, the root Cargo.toml and Cargo.lock, in sorted order.
pub fn code_version() -> anyhow::Result<String> {
    let root = paths::root();
    let mut files = Vec::new();
    for d in ["crates", "xtask", "src"] {
        collect(&root.join(d), &mut files)?;
    }
    files.push(root.join("Cargo.toml"));
    files.push(root.join("Cargo.lock"));
    let mut rel: Vec<(String, std::path::PathBuf)> = files.into_iter().map(|p| (paths::shown(&p), p)).collect();
    rel.sort();
    let mut h = Sha256::new();
    for (name, p) in rel {
        let bytes = std::fs::read(&p)?;
        h.update(name.as_bytes());
        h.update((bytes.len() as u64).to_le_bytes());
        h.update(&bytes);
    }
    Ok(format!("code-{}", &hex(&h.finalize())[..16]))
}

#[derive(Serialize)]
pub struct InputFile {
    pub path: String,
    pub sha256: String,
    /// For a recording: whether it is emulated, and the seed it was generated from.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub emulated: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

impl InputFile {
    /// Hashes the file and, for an MCAP recording, reads its test metadata.
    /// An input a stage looked for: its hash, or `absent` when it is not
    /// there (a stage may read an optional file; its appearing must rerun it).
    pub fn of_read(rel: &str) -> anyhow::Result<InputFile> {
        if paths::resolve(rel).exists() {
            InputFile::of(rel)
        } else {
            Ok(InputFile { path: rel.into(), sha256: "absent".into(), emulated: None, seed: None })
        }
    }

    pub fn of(rel: &str) -> anyhow::Result<InputFile> {
        let bytes = std::fs::read(paths::resolve(rel)).map_err(|e| anyhow::anyhow!("cannot read {rel}: {e}"))?;
        let sha256 = hex(&Sha256::digest(&bytes));
        let (mut emulated, mut seed) = (None, None);
        if rel.ends_with(".mcap") {
            let meta = recording::Recording::mcap_test_metadata(&bytes, rel)?;
            emulated = Some(meta.get("emulated").is_some_and(|v| v == "true"));
            seed = meta.get("seed").and_then(|s| s.parse().ok());
        }
        Ok(InputFile { path: rel.into(), sha256, emulated, seed })
    }
}

/// One simulation behind a stage's figures, with its solver statistics (the
/// rows of the stage's solver-statistics tables).
#[derive(Serialize)]
pub struct Simulation(pub std::collections::BTreeMap<String, String>);

#[derive(Serialize)]
pub struct StageProvenance {
    pub stage: String,
    pub code: String,
    pub inputs: Vec<InputFile>,
    pub sections: Vec<String>,
    pub figures: Vec<String>,
    pub simulations: Vec<Simulation>,
}

#[derive(Serialize)]
pub struct Manifest {
    pub code_version: String,
    /// The readings chosen for the paper's ambiguities (data/*.toml `[readings]`).
    pub readings: serde_json::Value,
    pub stages: Vec<StageProvenance>,
}
