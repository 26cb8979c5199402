//! Helpers shared by the whole-command tests.

#![allow(dead_code)] // each test binary uses its own subset

use std::path::{Path, PathBuf};

/// The project root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

/// Copies the tree `from` into `to` (created if needed), leaving out the
/// files whose extension `skip` names (the MCAP recordings, for tests that
/// do not read them).
pub fn copy_tree(from: &Path, to: &Path, skip: Option<&str>) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap().flatten() {
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_tree(&entry.path(), &target, skip);
        } else if skip.is_none_or(|s| entry.path().extension().is_none_or(|x| x != s)) {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}
