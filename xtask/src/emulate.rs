//! `cargo xtask emulate`: regenerates the emulated recordings in data/lab/
//! from data/lab/emulator.toml (through `lab::emulated_tests`); `--check` fails if
//! the committed files differ from a fresh run.

use anyhow::Context;

use crate::{output, paths};

pub fn run(check: bool) -> anyhow::Result<()> {
    let inputs = crate::data_source::load()?;
    let e = inputs.emulator()?;
    let mut stale = Vec::new();
    for (name, rec) in lab::emulated_tests::recordings(inputs.model(), inputs.bearing(), &e)? {
        let bytes = rec.to_mcap()?;
        let path = paths::data(&format!("lab/{name}"));
        if check {
            if std::fs::read(&path).ok().as_deref() != Some(bytes.as_slice()) {
                stale.push(paths::shown(&path));
            }
        } else {
            output::write_atomic(&path, &bytes).with_context(|| format!("writing {}", paths::shown(&path)))?;
            eprintln!(
                "wrote {} ({} channels x {} samples, {:.1} MB, EMULATED)",
                paths::shown(&path),
                rec.channels.len(),
                rec.len(),
                bytes.len() as f64 / 1e6
            );
        }
    }
    if !stale.is_empty() {
        anyhow::bail!(
            "emulated recordings are stale: {}; run `cargo xtask emulate` and commit data/lab/",
            stale.join(", ")
        );
    }
    Ok(())
}
