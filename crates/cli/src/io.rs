//! The tool's file I/O: the one place it reads and writes.

use std::path::{Path, PathBuf};

use anyhow::Context;

/// Reads a text file, naming it in the error.
pub fn read_text(path: &Path) -> anyhow::Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))
}

/// The temporary sibling a write goes to first: `.NAME.PID.tmp`.
pub fn temporary_path(path: &Path) -> anyhow::Result<PathBuf> {
    let name = path.file_name().with_context(|| format!("{}: not a file path", path.display()))?.to_string_lossy();
    Ok(path.with_file_name(format!(".{name}.{}.tmp", std::process::id())))
}

/// Writes `contents` to the temporary sibling of `path` (creating its
/// directory) and returns the temporary's path.
pub fn write_temporary(path: &Path, contents: &[u8]) -> anyhow::Result<PathBuf> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let tmp = temporary_path(path)?;
    std::fs::write(&tmp, contents).with_context(|| format!("cannot write {}", tmp.display()))?;
    Ok(tmp)
}

/// Writes `contents` to `path` through its temporary sibling and a rename,
/// so that a reader never sees a half-written file.
pub fn write_atomic(path: &Path, contents: &[u8]) -> anyhow::Result<()> {
    let tmp = write_temporary(path, contents)?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot move {} into place", path.display()))?;
    Ok(())
}

/// The STEM of a plot prefix `DIR/STEM`: what the figures' names start with.
pub fn figure_stem(prefix: &Path) -> String {
    prefix.file_name().map_or_else(|| "plot".into(), |s| s.to_string_lossy().to_string())
}

/// Writes the figures beside `prefix` (`DIR/STEM`: each figure's name
/// starts with STEM) as SVG and CSV, each file atomically.
pub fn write_figures(prefix: &Path, figures: &[report::Figure]) -> anyhow::Result<()> {
    let dir = prefix.parent().filter(|d| !d.as_os_str().is_empty()).map_or_else(|| PathBuf::from("."), PathBuf::from);
    for fig in figures {
        for (ext, body) in [("svg", fig.to_svg()?), ("csv", fig.to_csv()?)] {
            let p = dir.join(format!("{}.{ext}", fig.name));
            write_atomic(&p, body.as_bytes())?;
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}
