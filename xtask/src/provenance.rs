//! Provenance: which input files (with their SHA-256) and which version of
//! the code produced each section of the report.  The code version is a
//! content hash of the sources and Cargo.lock, since a commit cannot name
//! its own hash; no timestamp, no path outside the project.

use std::path::Path;

use serde::Serialize;
use sha2::{Digest, Sha256};

use crate::paths;

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of a file under the project root.
pub fn file_sha256(rel: &str) -> anyhow::Result<String> {
    let p = paths::resolve(rel);
    let bytes = std::fs::read(&p).map_err(|e| anyhow::anyhow!("cannot read {rel}: {e}"))?;
    Ok(hex(&Sha256::digest(&bytes)))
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
}

#[derive(Serialize)]
pub struct StageProvenance {
    pub stage: String,
    pub code: String,
    pub inputs: Vec<InputFile>,
    pub sections: Vec<String>,
    pub figures: Vec<String>,
}

#[derive(Serialize)]
pub struct Manifest {
    pub code_version: String,
    pub stages: Vec<StageProvenance>,
}
