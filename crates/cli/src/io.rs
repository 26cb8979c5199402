//! The tool's file I/O: the one place it reads and writes.

use std::io::Read;
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::Context;

/// A CSV table as text, through the csv crate (the one CSV writer of the
/// tool: a name with a comma or a quote is quoted and doubled, never by
/// hand).
pub fn csv_table<R: AsRef<[String]>>(header: &[&str], rows: impl IntoIterator<Item = R>) -> anyhow::Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header)?;
    for row in rows {
        w.write_record(row.as_ref())?;
    }
    Ok(String::from_utf8(w.into_inner().context("writing a CSV table")?)?)
}

/// The most bytes an input file may hold, 1 GiB: the largest recording a
/// lab hands over (hours of 16 channels at 1 kHz as CSV) is a fraction of
/// it, and reading stops there whatever the file claims to be.
pub const MAX_INPUT_BYTES: u64 = 1 << 30;

/// Every file this process has read, by device and inode (so that a
/// symbolic or hard link to it is the same file), with the path it was
/// read by: no output may be written over one.
static INPUTS: Mutex<Vec<(u64, u64, PathBuf)>> = Mutex::new(Vec::new());

/// A hash and the length of every input's bytes, with its path: two
/// inputs with the same bytes are one measurement given twice.
static CONTENTS: Mutex<Vec<(u64, usize, PathBuf)>> = Mutex::new(Vec::new());

/// The first two of `paths` (each read already) whose bytes are the same
/// (the same file twice, or a copy of it), if any.
pub fn identical_inputs(paths: &[PathBuf]) -> Option<(PathBuf, PathBuf)> {
    let c = CONTENTS.lock().unwrap_or_else(|e| e.into_inner());
    let of = |p: &PathBuf| c.iter().rev().find(|(_, _, q)| q == p).map(|(h, n, _)| (*h, *n));
    paths.iter().enumerate().find_map(|(i, p)| {
        let key = of(p)?;
        paths[..i].iter().find(|q| of(q) == Some(key)).map(|q| (q.clone(), p.clone()))
    })
}

/// The temporaries being written and not yet renamed into place: an
/// interrupted command removes them ([`remove_temporaries_on_signal`]).
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// On SIGINT, SIGTERM or SIGHUP: remove every temporary still being
/// written, then exit with 130, so that no command leaves a half-written
/// `.NAME.PID.tmp` behind (a long `simulate --csv` once left 29 MB).
pub fn remove_temporaries_on_signal() {
    // An error here means a handler is set already (tests): nothing to do.
    let _ = ctrlc::set_handler(|| {
        remove_temporaries();
        std::process::exit(130);
    });
}

/// Removes every temporary still registered.
pub fn remove_temporaries() {
    for p in TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner()).drain(..) {
        let _ = std::fs::remove_file(p);
    }
}

fn forget_temporary(tmp: &Path) {
    TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner()).retain(|p| p != tmp);
}

/// Reads a file's bytes, naming it in the error: only a regular file (a
/// FIFO would block, a device never end), at most [`MAX_INPUT_BYTES`],
/// and remembered as an input that no output may replace.
pub fn read_bytes(path: &Path) -> anyhow::Result<Vec<u8>> {
    let meta = std::fs::metadata(path).with_context(|| format!("cannot read {}", path.display()))?;
    if !meta.is_file() {
        anyhow::bail!("{}: not a regular file (a directory, FIFO or device); give a file", path.display());
    }
    if meta.len() > MAX_INPUT_BYTES {
        anyhow::bail!(
            "{}: {} bytes, more than the {MAX_INPUT_BYTES} bytes (1 GiB) an input may hold",
            path.display(),
            meta.len()
        );
    }
    let file = std::fs::File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut bytes = Vec::new();
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("cannot read {}", path.display()))?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        anyhow::bail!("{}: grew past the {MAX_INPUT_BYTES} bytes (1 GiB) an input may hold while read", path.display());
    }
    INPUTS.lock().unwrap_or_else(|e| e.into_inner()).push((meta.dev(), meta.ino(), path.to_path_buf()));
    let hash = {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        bytes.hash(&mut h);
        h.finish()
    };
    CONTENTS.lock().unwrap_or_else(|e| e.into_inner()).push((hash, bytes.len(), path.to_path_buf()));
    Ok(bytes)
}

/// Reads a text file, naming it in the error ([`read_bytes`]'s rules).
pub fn read_text(path: &Path) -> anyhow::Result<String> {
    String::from_utf8(read_bytes(path)?).map_err(|_| anyhow::anyhow!("cannot read {}: not UTF-8 text", path.display()))
}

/// An error when `path` is a file this process read: writing it would
/// destroy an input (through any link to it).
fn refuse_input(path: &Path, option_hint: &str) -> anyhow::Result<()> {
    let Ok(meta) = std::fs::metadata(path) else { return Ok(()) };
    let inputs = INPUTS.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, _, read_as)) = inputs.iter().find(|(d, i, _)| *d == meta.dev() && *i == meta.ino()) {
        anyhow::bail!(
            "{} is an input of this command (read as {}): writing it would destroy it; give another output path{option_hint}",
            path.display(),
            read_as.display()
        );
    }
    Ok(())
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
    TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner()).push(tmp.clone());
    if let Err(e) = std::fs::write(&tmp, contents) {
        let _ = std::fs::remove_file(&tmp);
        forget_temporary(&tmp);
        return Err(e).with_context(|| format!("cannot write {}", tmp.display()));
    }
    Ok(tmp)
}

/// Writes `contents` to `path` through its temporary sibling and a rename,
/// so that a reader never sees a half-written file; a temporary whose
/// rename fails is removed, so that nothing is left behind. Says
/// `wrote PATH` on stderr (not under `--quiet`).
pub fn write_atomic(path: &Path, contents: &[u8]) -> anyhow::Result<()> {
    refuse_input(path, "")?;
    replace_atomic(path, contents)
}

/// [`write_atomic`] for an output that may replace an input only with
/// `--overwrite` (`overwrite`).
pub fn write_atomic_unless_input(path: &Path, contents: &[u8], overwrite: bool) -> anyhow::Result<()> {
    if !overwrite {
        refuse_input(path, ", or add --overwrite to replace it")?;
    }
    replace_atomic(path, contents)
}

fn replace_atomic(path: &Path, contents: &[u8]) -> anyhow::Result<()> {
    if path.is_dir() {
        anyhow::bail!("{} is a directory: give a file path", path.display());
    }
    let tmp = write_temporary(path, contents)?;
    let moved = std::fs::rename(&tmp, path);
    if moved.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    forget_temporary(&tmp);
    if let Err(e) = moved {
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

/// Refuses, before any work, an output that names one of the command's
/// input files (the same path, or the same file through another name or a
/// link): the write would destroy it after the whole run, so it is said
/// first. (`write_atomic` refuses it again at the write, for inputs found
/// only while reading.)
/// `overwritable` names the options that `--overwrite` lets replace an
/// input (`update --write`, `merge --out`): their error says so.
pub fn refuse_outputs_onto_inputs(
    outputs: &[(&str, Option<&Path>)],
    inputs: &[&Path],
    overwritable: &[&str],
) -> anyhow::Result<()> {
    let id = |p: &Path| std::fs::metadata(p).ok().map(|m| (m.dev(), m.ino()));
    for (option, path) in outputs.iter().filter_map(|(o, p)| p.map(|p| (*o, p))) {
        if let Some(input) = inputs.iter().find(|i| same_path(i, path) || id(i).is_some_and(|x| id(path) == Some(x))) {
            let hint = if overwritable.contains(&option) { ", or add --overwrite to replace it" } else { "" };
            anyhow::bail!(
                "{option}: {} is an input of this command (read as {}): writing it would destroy it; give another output path{hint}",
                path.display(),
                input.display()
            );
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A field with a comma or a quote is quoted, and reads back.
    #[test]
    fn csv_tables_quote_what_needs_it() {
        let text = csv_table(&["name", "v"], [vec!["a,b \"c\"".to_string(), "1".to_string()]]).unwrap();
        assert_eq!(text, "name,v\n\"a,b \"\"c\"\"\",1\n");
        let mut r = csv::Reader::from_reader(text.as_bytes());
        assert_eq!(&r.records().next().unwrap().unwrap()[0], "a,b \"c\"");
    }

    #[test]
    fn an_interruption_removes_the_temporaries_being_written() {
        let dir = std::env::temp_dir().join(format!("roller-io-{}", std::process::id()));
        let tmp = write_temporary(&dir.join("out.csv"), b"half").unwrap();
        assert!(tmp.is_file());
        // What the signal handler does before it exits.
        remove_temporaries();
        assert!(!tmp.exists(), "the temporary is left");
        // A write that completed is not touched.
        write_atomic(&dir.join("done.csv"), b"whole").unwrap();
        remove_temporaries();
        assert_eq!(std::fs::read(dir.join("done.csv")).unwrap(), b"whole");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
