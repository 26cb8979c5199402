//! `cargo xtask reproduce`: runs every stage, evaluates the ledger, renders
//! the report, and writes (or, with `--check`, compares) the outputs.

use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use ledger::Verdict;
use rayon::prelude::*;

use crate::{cache, output, paths, provenance};

pub struct Options {
    pub check: bool,
    pub quiet: bool,
    /// Rerun every stage, whatever the cache holds.
    pub force: bool,
    /// List the checks whose value or verdict differs from the committed report/checks.json.
    pub diff: bool,
    /// Where figures/ and report/ are written (or compared, with `check`): the project root by default.
    pub out_root: Option<std::path::PathBuf>,
    /// The stage cache's directory: target/xtask-cache/ by default.
    pub cache_dir: Option<std::path::PathBuf>,
}

/// Runs every stage (or takes it from the cache), evaluates the ledger,
/// renders the report and writes or checks the outputs; fails when a check
/// fails that is not a documented known deviation.
pub fn run(opts: &Options) -> anyhow::Result<ExitCode> {
    let mut inputs = crate::data_source::load()?;
    let code = provenance::code_version()?;
    let mut sections = Vec::new();
    let mut reproduced = Vec::new();
    let mut bands = Vec::new();
    let readings = serde_json::json!({
        "data/building.toml": inputs.building().readings,
        "data/bearing.toml": inputs.bearing().readings,
        "data/study.toml": inputs.study().readings,
    });
    let mut manifest = provenance::Manifest { code_version: code.clone(), readings, stages: Vec::new() };
    let cache_dir = opts.cache_dir.clone().unwrap_or_else(cache::default_dir);
    let bar = progress_bar(pipeline::ALL.len(), opts.quiet);
    let status = std::sync::Arc::new(Status { bar: bar.clone(), running: Default::default() });
    let told = status.clone();
    inputs.set_progress(move |stage, done, total| told.progress(stage, done, total))?;
    // The stages side by side: each is a pure function of the inputs, and
    // its handle records what it read. Their outputs are taken in order.
    let ran: Vec<_> = pipeline::ALL
        .par_iter()
        .map(|stage| {
            status.start(stage.name);
            let t0 = Instant::now();
            let ran = run_stage(stage, &inputs.for_stage(stage.name), opts.force, &cache_dir, &code);
            status.finish(stage.name);
            if let (Ok((out, _, what)), false) = (&ran, opts.quiet) {
                bar.suspend(|| {
                    eprintln!(
                        "stage {:<10} {:>7.0} ms  {:>4} values, {} section(s)  {what}",
                        stage.name,
                        t0.elapsed().as_secs_f64() * 1e3,
                        out.reproduced.len(),
                        out.sections.len(),
                    )
                });
            }
            bar.inc(1);
            ran
        })
        .collect();
    for (stage, ran) in pipeline::ALL.iter().zip(ran) {
        let (mut out, files, _) = ran?;
        let line = provenance_line(stage.name, &code, &files);
        for s in &mut out.sections {
            s.paragraphs.push(line.clone());
        }
        manifest.stages.push(stage_provenance(stage.name, files, &out));
        sections.extend(out.sections);
        reproduced.extend(out.reproduced);
        bands.extend(out.bands);
    }
    bar.finish_and_clear();
    let checks = inputs.ledger().evaluate(&reproduced, &bands)?;
    let summary = ledger::summarise(&checks);
    let outcome = pipeline::outcome::section(&checks, &sections);
    let report_input = report::ReportInput {
        title: "Roller seismic isolation bearings: reproduction report".into(),
        preamble: pipeline::preamble(),
        sections,
        outcome: Some(outcome),
        checks: checks.clone(),
        summary,
    };
    let mut files = report::render(&report_input)?;
    let mut json = serde_json::to_string_pretty(&manifest)?;
    json.push('\n');
    files.push(report::OutputFile { path: "report/manifest.json".into(), contents: json });
    write_or_check(opts, &checks, &files)?;
    Ok(print_summary(opts, &checks, &summary))
}

/// One stage's output, the files it read, and why it ran or was skipped.
fn run_stage(
    stage: &pipeline::Stage,
    inputs: &pipeline::Inputs,
    force: bool,
    cache_dir: &std::path::Path,
    code: &str,
) -> anyhow::Result<(pipeline::StageOutput, Vec<provenance::InputFile>, String)> {
    let decision =
        if force { cache::Decision::Run("--force".into()) } else { cache::lookup(cache_dir, stage.name, code) };
    Ok(match decision {
        cache::Decision::Cached(out, files) => {
            (*out, files, format!("skipped: inputs and code unchanged, output from {}", paths::shown(cache_dir)))
        }
        cache::Decision::Run(why) => {
            let out = (stage.run)(inputs).with_context(|| format!("stage `{}`", stage.name))?;
            let files: Vec<provenance::InputFile> = inputs
                .take_reads()
                .iter()
                .map(|f| provenance::InputFile::of_read(&format!("data/{f}")))
                .collect::<anyhow::Result<_>>()?;
            let key = cache::StageKey::new(stage.name, code, &files);
            let note = cache::store(cache_dir, &key, &out)?;
            (out, files, format!("ran: {why}{}", note.map_or(String::new(), |n| format!(" ({n})"))))
        }
    })
}

/// The provenance paragraph each of a stage's sections ends with.
fn provenance_line(stage: &str, code: &str, files: &[provenance::InputFile]) -> String {
    let inputs = if files.is_empty() {
        "none".to_string()
    } else {
        files
            .iter()
            .map(|f| {
                let sha = f.sha256.get(..12).unwrap_or(&f.sha256);
                match (f.emulated, f.seed) {
                    (Some(true), Some(seed)) => format!("{} (sha256 {sha}, EMULATED, seed {seed})", f.path),
                    _ => format!("{} (sha256 {sha})", f.path),
                }
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!(
        "Provenance: stage `{stage}` (crates/pipeline/src/stages/{stage}.rs), code version {code}; inputs: {inputs}. Machine-readable, with the chosen readings and the solver statistics of each simulation: report/manifest.json."
    )
}

/// A stage's entry in report/manifest.json.
fn stage_provenance(
    stage: &str,
    files: Vec<provenance::InputFile>,
    out: &pipeline::StageOutput,
) -> provenance::StageProvenance {
    provenance::StageProvenance {
        stage: stage.into(),
        code: format!("crates/pipeline/src/stages/{stage}.rs"),
        inputs: files,
        sections: out.sections.iter().map(|s| s.anchor.clone()).collect(),
        figures: out
            .sections
            .iter()
            .flat_map(|s| s.figures.iter().map(|f| format!("figures/{}.svg", f.figure.name)))
            .collect(),
        simulations: out
            .sections
            .iter()
            .flat_map(|s| s.tables.iter())
            .filter(|t| t.header.iter().map(String::as_str).eq(pipeline::STATS_HEADER.iter().copied()))
            .flat_map(|t| {
                t.rows.iter().map(|r| provenance::Simulation(t.header.iter().cloned().zip(r.iter().cloned()).collect()))
            })
            .collect(),
    }
}

/// Writes the outputs, or with `--check` fails when the committed ones
/// differ; with `--diff`, first lists what moved against the committed files.
fn write_or_check(opts: &Options, checks: &[ledger::Check], files: &[report::OutputFile]) -> anyhow::Result<()> {
    let root = opts.out_root.clone().unwrap_or_else(paths::root);
    if opts.diff {
        print_diff(&paths::root().join("report/checks.json"), checks)?;
        print_figure_diff(files);
    }
    if opts.check {
        let stale = output::stale(&root, files)?;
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
        output::write_all(&root, files)?;
    }
    Ok(())
}

/// Prints every failing check and the summary line; the exit code fails
/// when a check fails that is not a documented known deviation.
fn print_summary(opts: &Options, checks: &[ledger::Check], summary: &ledger::Summary) -> ExitCode {
    // Unexplained failures one by one (they fail the run); the documented
    // known deviations in one line, which points to the report that explains
    // them, so that the last lines say where the report is.
    for c in checks.iter().filter(|c| c.verdict == Verdict::Fail && !c.known_deviation && !c.cause_not_found) {
        eprintln!(
            "FAIL {}: published {}, ours {}, tolerance {}: {}",
            c.id,
            c.published,
            c.reproduced.map_or("-".into(), |v| report::fmt_sig(v, 4)),
            c.tolerance,
            c.reason
        );
    }
    if summary.known_deviations + summary.cause_not_found > 0 {
        eprintln!(
            "{} known deviations (each with its measured cause) and {} failures whose cause was not found (each with what was ruled out): see \"The paper's outcome\" at the top of the report",
            summary.known_deviations, summary.cause_not_found
        );
    }
    eprintln!(
        "checks: reproductions {} pass, {} fail; self-checks {} agree, {} differ; readings {} hold, {} fail; {} failures with a measured cause, {} with the cause not found; {} pending, {} context{}",
        summary.reproductions[0],
        summary.reproductions[1],
        summary.self_checks[0],
        summary.self_checks[1],
        summary.readings[0],
        summary.readings[1],
        summary.known_deviations,
        summary.cause_not_found,
        summary.pending,
        summary.context,
        if opts.check { "; outputs are up to date" } else { "; wrote figures/ and report/" }
    );
    if !opts.check {
        let out = opts.out_root.as_ref().map_or_else(|| "report".to_string(), |d| format!("{}/report", d.display()));
        eprintln!("report: {out}/index.html (open it from disk) and {out}/REPORT.md");
    }
    if summary.unexplained_failures > 0 {
        eprintln!("{} check(s) fail that are not documented known deviations", summary.unexplained_failures);
        return ExitCode::FAILURE;
    }
    ExitCode::SUCCESS
}

/// The stages running, each with what its progress last told, on the bar.
struct Status {
    bar: indicatif::ProgressBar,
    /// Per running stage: when its count (re)started, s into the run, the
    /// highest count told, and what the bar shows of it.
    running: std::sync::Mutex<std::collections::BTreeMap<&'static str, (f64, usize, String)>>,
}

impl Status {
    fn start(&self, stage: &'static str) {
        self.start_at(stage, self.bar.elapsed().as_secs_f64());
    }

    fn start_at(&self, stage: &'static str, now: f64) {
        self.update(|r| {
            r.insert(stage, (now, 0, stage.to_string()));
        });
    }

    fn finish(&self, stage: &str) {
        self.update(|r| {
            r.remove(stage);
        });
    }

    /// `done` of `total` samples of `stage`, and the time its set has left.
    fn progress(&self, stage: &str, done: usize, total: usize) {
        self.progress_at(stage, done, total, self.bar.elapsed().as_secs_f64());
    }

    /// [`Status::progress`] at `now`, s into the run.
    fn progress_at(&self, stage: &str, done: usize, total: usize, now: f64) {
        self.update(|r| {
            let Some((name, c)) = r.iter_mut().find(|(k, _)| **k == stage) else { return };
            // Threads report out of order by a few; a count back under half
            // its highest is a new set (the stage's second), with its own clock.
            if done * 2 < c.1 {
                (c.0, c.1) = (now, 0);
            }
            c.1 = c.1.max(done);
            let secs = now - c.0;
            let left = if done > 0 { secs / done as f64 * total.saturating_sub(done) as f64 } else { f64::NAN };
            let left = if left.is_finite() { format!(", about {left:.0} s left") } else { String::new() };
            c.2 = format!("{name}: {done}/{total} samples{left}");
        });
    }

    fn update(&self, f: impl FnOnce(&mut std::collections::BTreeMap<&'static str, (f64, usize, String)>)) {
        let Ok(mut running) = self.running.lock() else { return };
        f(&mut running);
        let shown: Vec<&str> = running.values().map(|v| v.2.as_str()).collect();
        self.bar.set_message(shown.join("; "));
    }
}

/// A bar over the stages on an interactive terminal; nothing with `--quiet`
/// or when stderr is not a terminal (indicatif hides itself there).
fn progress_bar(stages: usize, quiet: bool) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(stages as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} [{pos}/{len} stages, {elapsed}] {msg}")
            .expect("a valid template"),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}

/// Prints the checks whose reproduced value or verdict differs from the
/// committed `report/checks.json`, and those added or removed.
fn print_diff(committed: &std::path::Path, now: &[ledger::Check]) -> anyhow::Result<()> {
    let text = paths::read_to_string(committed)?;
    let old: Vec<ledger::Check> =
        serde_json::from_str(&text).with_context(|| format!("{} is not a checks file", paths::shown(committed)))?;
    let lines = diff_lines(&old, now);
    if lines.is_empty() {
        println!("no check changed against {}", paths::shown(committed));
    } else {
        println!("{} check(s) changed against {}:", lines.len(), paths::shown(committed));
        for l in lines {
            println!("  {l}");
        }
    }
    Ok(())
}

/// Prints, for each figure's and table's data file, how it differs from the
/// committed one: rows added or removed, how many numbers moved and the
/// largest move, and text that changed (labels, readings).
fn print_figure_diff(files: &[report::OutputFile]) {
    let mut lines = Vec::new();
    for f in files.iter().filter(|f| f.path.starts_with("figures/") && f.path.ends_with(".csv")) {
        let committed = paths::root().join(&f.path);
        match std::fs::read_to_string(&committed) {
            Err(_) => lines.push(format!("{}: new", f.path)),
            Ok(old) => {
                if let Some(l) = csv_diff(&old, &f.contents) {
                    lines.push(format!("{}: {l}", f.path));
                }
            }
        }
    }
    if lines.is_empty() {
        println!("no figure or table data changed against figures/");
    } else {
        println!("{} figure or table data file(s) changed against figures/:", lines.len());
        for l in lines {
            println!("  {l}");
        }
    }
}

/// How two CSV texts differ, cell by cell (None if they are equal).
pub fn csv_diff(old: &str, now: &str) -> Option<String> {
    if old == now {
        return None;
    }
    let rows = |t: &str| -> Vec<Vec<String>> {
        csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(t.as_bytes())
            .records()
            .filter_map(Result::ok)
            .map(|r| r.iter().map(str::to_string).collect())
            .collect()
    };
    let (a, b) = (rows(old), rows(now));
    let (mut moved, mut numbers, mut texts) = (0usize, 0usize, 0usize);
    let (mut largest, mut largest_rel) = (0.0f64, 0.0f64);
    for (ra, rb) in a.iter().zip(&b) {
        for (x, y) in ra.iter().zip(rb) {
            match (x.parse::<f64>(), y.parse::<f64>()) {
                (Ok(p), Ok(q)) => {
                    numbers += 1;
                    if p.to_bits() != q.to_bits() {
                        moved += 1;
                        largest = largest.max((q - p).abs());
                        largest_rel = largest_rel.max((q - p).abs() / p.abs().max(q.abs()).max(1e-300));
                    }
                }
                _ => texts += usize::from(x != y),
            }
        }
    }
    let mut parts = Vec::new();
    if a.len() != b.len() {
        parts.push(format!("{} rows, were {}", b.len(), a.len()));
    }
    if moved > 0 {
        parts.push(format!(
            "{moved} of {numbers} numbers moved, the largest by {} ({:.2e} relative)",
            report::fmt_sig(largest, 3),
            largest_rel
        ));
    }
    if texts > 0 {
        parts.push(format!("{texts} text cell(s) changed"));
    }
    if parts.is_empty() {
        parts.push("formatting changed".into());
    }
    Some(parts.join("; "))
}

fn shown_value(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| report::fmt_sig(v, 6))
}

/// One line per check that moved, in the order of the current checks.
pub fn diff_lines(old: &[ledger::Check], now: &[ledger::Check]) -> Vec<String> {
    let mut out = Vec::new();
    for c in now {
        match old.iter().find(|o| o.id == c.id) {
            None => out.push(format!("{}: new check, {} {}", c.id, shown_value(c.reproduced), c.verdict)),
            Some(o) if o.reproduced != c.reproduced || o.verdict != c.verdict => {
                let unit =
                    if matches!(c.unit.as_str(), "1" | "-" | "") { String::new() } else { format!(" {}", c.unit) };
                let verdict = if o.verdict == c.verdict {
                    format!("still {}", c.verdict)
                } else {
                    format!("VERDICT {} -> {}", o.verdict, c.verdict)
                };
                out.push(format!(
                    "{}: {} -> {}{unit}, {verdict}",
                    c.id,
                    shown_value(o.reproduced),
                    shown_value(c.reproduced)
                ))
            }
            Some(_) => {}
        }
    }
    for o in old {
        if !now.iter().any(|c| c.id == o.id) {
            out.push(format!("{}: removed (was {} {})", o.id, shown_value(o.reproduced), o.verdict));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{Status, csv_diff};

    #[test]
    fn each_running_stage_shows_its_own_count_and_time_left() {
        let status = Status { bar: indicatif::ProgressBar::hidden(), running: Default::default() };
        status.start_at("bands", 0.0);
        status.start_at("sobol", 0.0);
        status.progress_at("bands", 64, 128, 8.0);
        status.progress_at("sobol", 10, 100, 5.0);
        assert_eq!(
            status.bar.message(),
            "bands: 64/128 samples, about 8 s left; sobol: 10/100 samples, about 45 s left"
        );
        // The bands' second set starts at 10 s: its own clock from there,
        // however many of its samples are under half the first set's count.
        status.progress_at("bands", 128, 128, 10.0);
        status.progress_at("bands", 2, 128, 10.0);
        status.progress_at("bands", 40, 128, 20.0);
        status.finish("sobol");
        assert_eq!(status.bar.message(), "bands: 40/128 samples, about 22 s left");
    }

    #[test]
    fn figure_data_differences_are_counted() {
        let old = "series,x,y\n\"a, b\",1,2.0\na,2,4.0\n";
        assert_eq!(csv_diff(old, old), None);
        let moved = "series,x,y\n\"a, b\",1,2.5\na,2,4.0\n";
        let d = csv_diff(old, moved).unwrap();
        assert!(d.contains("1 of 4 numbers moved, the largest by 0.500 (2.00e-1 relative)"), "{d}");
        let more = "series,x,y\n\"a, c\",1,2.0\na,2,4.0\na,3,6.0\n";
        let d = csv_diff(old, more).unwrap();
        assert!(d.contains("4 rows, were 3") && d.contains("1 text cell(s) changed"), "{d}");
        assert_eq!(csv_diff("x\n1.0\n", "x\n1.00\n").unwrap(), "formatting changed");
    }
}
