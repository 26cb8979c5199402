//! Writing generated files safely, and the staleness check.
//!
//! Every file is written to a temporary sibling and renamed into place, so a
//! run stopped at any point leaves each file either old or new, never half
//! written.

use std::collections::BTreeSet;
use std::path::Path;

use anyhow::Context;
use report::OutputFile;

/// Directories whose whole content is generated.
pub const GENERATED_DIRS: [&str; 2] = ["figures", "report"];

/// Writes `contents` to `path` atomically (temporary file + rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> anyhow::Result<()> {
    let dir = path.parent().context("output path has no parent")?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let name = path.file_name().context("output path has no file name")?.to_string_lossy();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    std::fs::write(&tmp, contents).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot move {} into place", path.display()))?;
    Ok(())
}

/// Writes all files, then removes generated files that this run no longer
/// produces (so `figures/` never holds a stale figure).
pub fn write_all(root: &Path, files: &[OutputFile]) -> anyhow::Result<()> {
    for f in files {
        write_atomic(&root.join(&f.path), f.contents.as_bytes())?;
    }
    let wanted: BTreeSet<&str> = files.iter().map(|f| f.path.as_str()).collect();
    for stale in existing(root)?.into_iter().filter(|p| !wanted.contains(p.as_str())) {
        std::fs::remove_file(root.join(&stale)).with_context(|| format!("cannot remove stale {stale}"))?;
    }
    Ok(())
}

/// Files currently in the generated directories, relative to the root.
fn existing(root: &Path) -> anyhow::Result<BTreeSet<String>> {
    let mut out = BTreeSet::new();
    for d in GENERATED_DIRS {
        let dir = root.join(d);
        if !dir.exists() {
            continue;
        }
        for entry in std::fs::read_dir(&dir).with_context(|| format!("cannot list {}", dir.display()))? {
            let entry = entry?;
            if entry.file_type()?.is_file() {
                let name = entry.file_name().to_string_lossy().to_string();
                if !name.starts_with('.') {
                    out.insert(format!("{d}/{name}"));
                }
            }
        }
    }
    Ok(out)
}

/// Differences between a fresh run and the files on disk: (path, what).
pub fn stale(root: &Path, files: &[OutputFile]) -> anyhow::Result<Vec<(String, &'static str)>> {
    let mut out = Vec::new();
    let wanted: BTreeSet<&str> = files.iter().map(|f| f.path.as_str()).collect();
    for f in files {
        match std::fs::read(root.join(&f.path)) {
            Ok(bytes) if bytes == f.contents.as_bytes() => {}
            Ok(_) => out.push((f.path.clone(), "differs from a fresh run")),
            Err(_) => out.push((f.path.clone(), "missing")),
        }
    }
    for extra in existing(root)?.into_iter().filter(|p| !wanted.contains(p.as_str())) {
        out.push((extra, "no longer generated"));
    }
    Ok(out)
}
