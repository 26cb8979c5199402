//! Where things are, from the project root.

use std::path::{Path, PathBuf};

/// The project root: the parent of `xtask/`.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask lives one level below the root").to_path_buf()
}

static DATA_DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();

/// Points every input at `dir` instead of data/ (the global `--data` option).
pub fn set_data_dir(dir: PathBuf) {
    let _ = DATA_DIR.set(dir);
}

/// Where the inputs are: data/ unless `--data` says otherwise.
pub fn data_dir() -> PathBuf {
    DATA_DIR.get().cloned().unwrap_or_else(|| root().join("data"))
}

pub fn data(file: &str) -> PathBuf {
    data_dir().join(file)
}

/// A path as the stages name their inputs ("data/..." or relative to the
/// root), resolved on disk.
pub fn resolve(rel: &str) -> PathBuf {
    match rel.strip_prefix("data/") {
        Some(r) => data(r),
        None => root().join(rel),
    }
}

/// Reads a file under the root, naming it in the error.
pub fn read_to_string(path: &Path) -> anyhow::Result<String> {
    std::fs::read_to_string(path).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))
}

/// Reads `data/{file}` as text.
pub fn read_data(file: &str) -> anyhow::Result<String> {
    read_to_string(&data(file))
}

/// Reads `data/{file}` as bytes.
pub fn read_data_bytes(file: &str) -> anyhow::Result<Vec<u8>> {
    let p = data(file);
    std::fs::read(&p).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", shown(&p)))
}

/// Whether `data/{file}` exists.
pub fn data_exists(file: &str) -> bool {
    data(file).exists()
}

/// The path as shown to users: relative to the root.
pub fn shown(path: &Path) -> String {
    path.strip_prefix(root()).unwrap_or(path).display().to_string()
}
