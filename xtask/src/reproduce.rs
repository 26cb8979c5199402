//! `cargo xtask reproduce`: runs every stage, evaluates the ledger, renders
//! the report, and writes (or, with `--check`, compares) the outputs.

use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use ledger::{Ledger, Verdict};

use crate::{output, paths, provenance, stages};

pub struct Options {
    pub check: bool,
    pub quiet: bool,
}

/// The inputs every stage may read, loaded and validated once.
pub struct Inputs {
    pub building: params::BuildingFile,
    pub bearing: params::BearingFile,
    pub study: params::StudyFile,
    /// The records of the study, per record entry, per component, parsed.
    pub records: Vec<Vec<motion::Record>>,
    pub ledger: Ledger,
}

impl Inputs {
    pub fn load() -> anyhow::Result<Inputs> {
        let building_path = paths::data("building.toml");
        let building = params::BuildingFile::parse(&paths::read_to_string(&building_path)?, &paths::shown(&building_path))?;
        let bearing_path = paths::data("bearing.toml");
        let bearing = params::BearingFile::parse(&paths::read_to_string(&bearing_path)?, &paths::shown(&bearing_path))?;
        let study_path = paths::data("study.toml");
        let study = params::StudyFile::parse(&paths::read_to_string(&study_path)?, &paths::shown(&study_path))?;
        anyhow::ensure!(
            study.readings.damping == bearing.readings.isolated_damping,
            "{}: readings.damping ({:?}) differs from {} readings.isolated_damping ({:?}); one damping reading serves both",
            paths::shown(&study_path),
            study.readings.damping,
            paths::shown(&bearing_path),
            bearing.readings.isolated_damping
        );
        let records = study
            .record
            .iter()
            .map(|r| {
                r.components
                    .iter()
                    .map(|c| {
                        let p = paths::data(c);
                        Ok(motion::parse_at2(&paths::read_to_string(&p)?, &paths::shown(&p))?)
                    })
                    .collect::<anyhow::Result<Vec<_>>>()
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let ledger_path = paths::data("published.toml");
        let ledger = Ledger::parse(&paths::read_to_string(&ledger_path)?, &paths::shown(&ledger_path))?;
        Ok(Inputs { building, bearing, study, records, ledger })
    }
}

pub fn run(opts: &Options) -> anyhow::Result<ExitCode> {
    let inputs = Inputs::load()?;
    let code = provenance::code_version()?;
    let mut sections = Vec::new();
    let mut reproduced = Vec::new();
    let mut manifest = provenance::Manifest { code_version: code.clone(), stages: Vec::new() };
    for stage in stages::ALL {
        let t0 = Instant::now();
        let mut out = (stage.run)(&inputs).with_context(|| format!("stage `{}`", stage.name))?;
        let files: Vec<provenance::InputFile> = (stage.inputs)(&inputs)
            .into_iter()
            .map(|p| Ok(provenance::InputFile { sha256: provenance::file_sha256(&p)?, path: p }))
            .collect::<anyhow::Result<_>>()?;
        let line = format!(
            "Provenance: stage `{}` (xtask/src/stages/{}.rs), code version {code}; inputs: {}. Machine-readable: report/manifest.json.",
            stage.name,
            stage.name,
            files.iter().map(|f| format!("{} (sha256 {})", f.path, &f.sha256[..12])).collect::<Vec<_>>().join(", ")
        );
        for s in &mut out.sections {
            s.paragraphs.push(line.clone());
        }
        manifest.stages.push(provenance::StageProvenance {
            stage: stage.name.into(),
            code: format!("xtask/src/stages/{}.rs", stage.name),
            inputs: files,
            sections: out.sections.iter().map(|s| s.anchor.clone()).collect(),
            figures: out.sections.iter().flat_map(|s| s.figures.iter().map(|f| format!("figures/{}.svg", f.figure.name))).collect(),
        });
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
    let mut files = report::render(&report_input)?;
    let mut json = serde_json::to_string_pretty(&manifest)?;
    json.push('\n');
    files.push(report::OutputFile { path: "report/manifest.json".into(), contents: json });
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
