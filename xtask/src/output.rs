//! Writing generated files safely, and the staleness check.
//!
//! Every file is written to a temporary sibling and renamed into place, so a
//! run stopped at any point leaves each file either old or new, never half
//! written.  A whole set is written in two phases: every temporary first,
//! then the renames, so that a run stopped while computing or writing
//! leaves the previous set whole; only a stop inside the burst of renames
//! (about a millisecond) leaves some files new and some old, which the next
//! run repairs and `--check` detects.  Temporaries a stopped run left behind
//! are removed by the next complete one.

use std::collections::BTreeSet;
use std::path::Path;

use anyhow::Context;
use report::OutputFile;

/// Directories whose whole content is generated.
pub const GENERATED_DIRS: [&str; 2] = ["figures", "report"];

pub use roller_cli::io::write_atomic;
use roller_cli::io::write_temporary;

/// Writes all files (temporaries first, then the renames), then removes
/// generated files that this run no longer produces (so `figures/` never
/// holds a stale figure) and temporaries of interrupted runs.
pub fn write_all(root: &Path, files: &[OutputFile]) -> anyhow::Result<()> {
    let mut staged = Vec::with_capacity(files.len());
    for f in files {
        let path = root.join(&f.path);
        staged.push((write_temporary(&path, f.contents.as_bytes())?, path));
    }
    for (tmp, path) in &staged {
        std::fs::rename(tmp, path).with_context(|| format!("cannot move {} into place", path.display()))?;
    }
    let wanted: BTreeSet<&str> = files.iter().map(|f| f.path.as_str()).collect();
    for stale in existing(root)?.into_iter().filter(|p| !wanted.contains(p.as_str())) {
        std::fs::remove_file(root.join(&stale)).with_context(|| format!("cannot remove stale {stale}"))?;
    }
    for d in GENERATED_DIRS {
        let Ok(entries) = std::fs::read_dir(root.join(d)) else { continue };
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().to_string();
            if name.starts_with('.') && name.ends_with(".tmp") {
                std::fs::remove_file(entry.path()).with_context(|| format!("cannot remove leftover {d}/{name}"))?;
            }
        }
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
