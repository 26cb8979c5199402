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
/// so that a reader never sees a half-written file; a temporary whose
/// rename fails is removed, so that nothing is left behind. Says
/// `wrote PATH` on stderr (not under `--quiet`).
pub fn write_atomic(path: &Path, contents: &[u8]) -> anyhow::Result<()> {
    if path.is_dir() {
        anyhow::bail!("{} is a directory: give a file path", path.display());
    }
    let tmp = write_temporary(path, contents)?;
    if let Err(e) = std::fs::rename(&tmp, path) {
        let _ = std::fs::remove_file(&tmp);
        return Err(e).with_context(|| format!("cannot move {} into place", path.display()));
    }
    crate::progress::note(format_args!("wrote {}", path.display()));
    Ok(())
}

/// Checks a command's output paths before any work: none is an existing
/// directory (for a file output) and no two are the same path. `outputs`
/// pairs each option with its path, if given.
pub fn check_outputs(outputs: &[(&str, Option<&Path>)]) -> anyhow::Result<()> {
    let given: Vec<(&str, &Path)> = outputs.iter().filter_map(|(o, p)| p.map(|p| (*o, p))).collect();
    for (i, (option, path)) in given.iter().enumerate() {
        if path.is_dir() {
            anyhow::bail!("{option} {}: is a directory; give a file path", path.display());
        }
        if let Some((other, _)) = given[..i].iter().find(|(_, q)| same_path(q, path)) {
            anyhow::bail!("{other} and {option} both write {}: give each its own file", path.display());
        }
    }
    Ok(())
}

/// Whether two paths name the same file (the same text, or the same file
/// once the directory that exists is resolved).
fn same_path(a: &Path, b: &Path) -> bool {
    let resolved = |p: &Path| -> PathBuf {
        let dir = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        dir.canonicalize().map_or_else(|_| p.to_path_buf(), |d| d.join(p.file_name().unwrap_or_default()))
    };
    a == b || resolved(a) == resolved(b)
}

/// Whether a plot prefix names a directory: one that exists, or a path
/// written with a trailing `/`.
fn names_a_directory(prefix: &Path) -> bool {
    prefix.is_dir() || prefix.as_os_str().to_string_lossy().ends_with(std::path::MAIN_SEPARATOR)
}

/// The STEM of a plot prefix `DIR/STEM`: what the figures' names start with;
/// `command` (the command's name) when the prefix is a directory, whose
/// files then go inside it.
pub fn figure_stem(prefix: &Path, command: &str) -> String {
    if names_a_directory(prefix) {
        return command.into();
    }
    prefix.file_name().map_or_else(|| command.into(), |s| s.to_string_lossy().to_string())
}

/// Writes the figures beside `prefix` (`DIR/STEM`: each figure's name
/// starts with STEM; a directory prefix takes them inside) as SVG and CSV,
/// each file atomically.
pub fn write_figures(prefix: &Path, figures: &[report::Figure]) -> anyhow::Result<()> {
    let dir = if names_a_directory(prefix) {
        prefix.to_path_buf()
    } else {
        prefix.parent().filter(|d| !d.as_os_str().is_empty()).map_or_else(|| PathBuf::from("."), PathBuf::from)
    };
    for fig in figures {
        for (ext, body) in [("svg", fig.to_svg()?), ("csv", fig.to_csv()?)] {
            let p = dir.join(format!("{}.{ext}", fig.name));
            write_atomic(&p, body.as_bytes())?;
        }
    }
    Ok(())
}
