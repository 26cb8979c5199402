//! `cargo xtask reproduce`: runs every stage, evaluates the ledger, renders
//! the report, and writes (or, with `--check`, compares) the outputs.

use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use ledger::{Ledger, Verdict};

use crate::{output, paths, stages};

pub struct Options {
    pub check: bool,
    pub quiet: bool,
}

/// The inputs every stage may read, loaded and validated once.
pub struct Inputs {
    pub building: params::BuildingFile,
    pub bearing: params::BearingFile,
    pub ledger: Ledger,
}

impl Inputs {
    pub fn load() -> anyhow::Result<Inputs> {
        let building_path = paths::data("building.toml");
        let building = params::BuildingFile::parse(&paths::read_to_string(&building_path)?, &paths::shown(&building_path))?;
        let bearing_path = paths::data("bearing.toml");
        let bearing = params::BearingFile::parse(&paths::read_to_string(&bearing_path)?, &paths::shown(&bearing_path))?;
        let ledger_path = paths::data("published.toml");
        let ledger = Ledger::parse(&paths::read_to_string(&ledger_path)?, &paths::shown(&ledger_path))?;
        Ok(Inputs { building, bearing, ledger })
    }
}

pub fn run(opts: &Options) -> anyhow::Result<ExitCode> {
    let inputs = Inputs::load()?;
    let mut sections = Vec::new();
    let mut reproduced = Vec::new();
    for stage in stages::ALL {
        let t0 = Instant::now();
        let out = (stage.run)(&inputs).with_context(|| format!("stage `{}`", stage.name))?;
        if !opts.quiet {
            eprintln!(
                "stage {:<10} {:>4} values, {} section(s), {:.0} ms",
                stage.name,
                out.reproduced.len(),
                out.sections.len(),
                t0.elapsed().as_secs_f64() * 1e3
            );
        }
        sections.extend(out.sections);
        reproduced.extend(out.reproduced);
    }
    let checks = inputs.ledger.evaluate(&reproduced)?;
    let summary = ledger::summarise(&checks);
    let report_input = report::ReportInput {
        title: "Roller seismic isolation bearings: reproduction report".into(),
        preamble: stages::preamble(),
        sections,
        checks: checks.clone(),
        summary,
    };
    let files = report::render(&report_input)?;
    let root = paths::root();

    if opts.check {
        let stale = output::stale(&root, &files)?;
        if !stale.is_empty() {
            for (path, what) in &stale {
                eprintln!("stale: {path}: {what}");
            }
            anyhow::bail!(
                "{} generated file(s) are stale; run `cargo xtask reproduce` and commit figures/ and report/",
                stale.len()
            );
        }
    } else {
        output::write_all(&root, &files)?;
    }

    for c in checks.iter().filter(|c| c.verdict == Verdict::Fail) {
        eprintln!(
            "{} {}: published {}, ours {}, tolerance {}: {}",
            if c.known_deviation { "known deviation" } else { "FAIL" },
            c.id,
            c.published,
            c.reproduced.map_or("-".into(), |v| report::fmt_sig(v, 4)),
            c.tolerance,
            c.reason
        );
    }
    eprintln!(
        "checks: {} pass, {} fail ({} known deviations), {} pending{}",
        summary.pass,
        summary.fail,
        summary.known_deviations,
        summary.pending,
        if opts.check { "; outputs are up to date" } else { "; wrote figures/ and report/" }
    );
    if summary.unexplained_failures > 0 {
        eprintln!("{} check(s) fail that are not documented known deviations", summary.unexplained_failures);
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}
