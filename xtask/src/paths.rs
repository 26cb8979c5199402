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

/// The inputs read while a stage runs, by the names the report gives them
/// (`data/...`): what its cache entry is keyed on. A global, not a
/// thread-local, because a stage may read from rayon's threads.
static READS: std::sync::Mutex<Option<std::collections::BTreeSet<String>>> = std::sync::Mutex::new(None);

/// Notes that the running stage reads `data/{file}`.
pub fn note_read(file: &str) {
    if let Some(set) = READS.lock().expect("the read log is not poisoned").as_mut() {
        set.insert(format!("data/{file}"));
    }
}

/// Runs `f` and returns what it read of data/ (every read through this
/// module, the accessors of `Inputs` and the loaders).
pub fn tracking<T>(f: impl FnOnce() -> T) -> (T, std::collections::BTreeSet<String>) {
    *READS.lock().expect("the read log is not poisoned") = Some(Default::default());
    let out = f();
    let reads = READS.lock().expect("the read log is not poisoned").take().unwrap_or_default();
    (out, reads)
}

/// Reads `data/{file}` as text, noting the read.
pub fn read_data(file: &str) -> anyhow::Result<String> {
    note_read(file);
    read_to_string(&data(file))
}

/// Reads `data/{file}` as bytes, noting the read.
pub fn read_data_bytes(file: &str) -> anyhow::Result<Vec<u8>> {
    note_read(file);
    let p = data(file);
    std::fs::read(&p).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", shown(&p)))
}

/// Whether `data/{file}` exists, noting it as read: a stage that looks for
/// an optional input depends on whether it is there.
pub fn data_exists(file: &str) -> bool {
    note_read(file);
    data(file).exists()
}

/// The path as shown to users: relative to the root.
pub fn shown(path: &Path) -> String {
    path.strip_prefix(root()).unwrap_or(path).display().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_while_tracking_are_recorded_and_only_then() {
        note_read("before.toml");
        let (text, reads) = tracking(|| {
            let t = read_data("building.toml").unwrap();
            let _ = data_exists("no-such-file.json");
            t
        });
        assert!(text.contains("[frame]"));
        assert_eq!(reads.into_iter().collect::<Vec<_>>(), ["data/building.toml", "data/no-such-file.json"]);
        note_read("after.toml");
        let ((), reads) = tracking(|| ());
        assert!(reads.is_empty(), "{reads:?}");
    }
}
