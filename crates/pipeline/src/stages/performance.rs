//! The report's Performance section: the timings `cargo xtask bench
//! --record` measured and wrote to data/performance.json, with the machine
//! they ran on.  Timings are an input here, never computed during a
//! reproduce run, so the report stays the same bytes on every run; the
//! section says when they were measured on other code than the report's.

use report::{Section, Table};

use super::common::StageOutput;
use crate::Inputs;

use crate::performance_file::{PERFORMANCE_FILE, Performance, Timing};

fn ms(v: f64) -> String {
    if v >= 100.0 { format!("{v:.0}") } else { format!("{v:.2}") }
}

/// The Performance section: the recorded timings against their targets and peers.
pub fn run(inputs: &Inputs) -> anyhow::Result<StageOutput> {
    let origin = inputs.shown(PERFORMANCE_FILE);
    let perf: Option<Performance> = if inputs.exists(PERFORMANCE_FILE) {
        Some(serde_json::from_str(&inputs.read_text(PERFORMANCE_FILE)?).map_err(|e| {
            anyhow::anyhow!("{origin}: not a performance record ({e}); rerun `cargo xtask bench --record`")
        })?)
    } else {
        None
    };
    let Some(perf) = perf else {
        return Ok(StageOutput {
            sections: vec![Section {
                anchor: "performance".into(),
                title: "Performance".into(),
                status: "not measured".into(),
                paragraphs: vec![format!(
                    "{origin} does not exist: run `cargo xtask bench --record` to measure and record the benchmarks."
                )],
                figures: vec![],
                tables: vec![],
                check_prefixes: vec![],
            }],
            reproduced: vec![],
        });
    };
    let current = inputs.code_version();
    let rows = perf.timings.iter().map(timing_row).collect();
    let mut paragraphs = vec![
        format!(
            "Wall-clock timings of the hot paths, measured by `cargo xtask bench --record` (xtask/src/bench.rs) and read from {origin}: machine {}, {} cores, {}, profile {}. Median and best of the runs; the machine is shared, so timings scatter by tens of per cent from run to run.",
            perf.machine, perf.cores, perf.rustc, perf.profile
        ),
        "For scale (the issues): a SciPy BDF solver with an analytic Jacobian needs about 18,000 RHS evaluations and about 1 s for the Fig. 11 problem, and a SciPy implementation 3 to 9 s per isolated earthquake run.".into(),
    ];
    if perf.code_version != current {
        paragraphs.push(format!(
            "These timings were measured on code version {}, not on the report's {current}: rerun `cargo xtask bench --record` and `cargo xtask reproduce`.",
            perf.code_version
        ));
    } else {
        paragraphs.push(format!("Measured on the report's code version, {current}."));
    }
    Ok(StageOutput {
        sections: vec![Section {
            anchor: "performance".into(),
            title: "Performance".into(),
            status: format!("measured on {}", perf.machine),
            paragraphs,
            figures: vec![],
            tables: vec![performance_table(rows)],
            check_prefixes: vec![],
        }],
        reproduced: vec![],
    })
}

/// One benchmark's row: its times against its target and its peer.
fn timing_row(t: &Timing) -> Vec<String> {
    let verdict = match t.target_ms {
        Some(target) if t.median_ms < target => format!("under {} ms: met", ms(target)),
        Some(target) => format!("under {} ms: NOT met ({:.1} x the target)", ms(target), t.median_ms / target),
        None => "-".into(),
    };
    let peer = t
        .peer
        .as_ref()
        .map_or("-".into(), |p| format!("{}: {} ms, {:.1} x ours", p.tool, ms(p.median_ms), p.median_ms / t.median_ms));
    vec![
        t.name.clone(),
        t.what.clone(),
        ms(t.median_ms),
        ms(t.best_ms),
        t.runs.to_string(),
        verdict,
        peer,
        t.detail.clone(),
    ]
}

/// The benchmarks' table of `rows`.
fn performance_table(rows: Vec<Vec<String>>) -> Table {
    Table {
        name: "performance".into(),
        caption: "Benchmarks (ms)".into(),
        header: [
            "benchmark",
            "what",
            "median (ms)",
            "best (ms)",
            "runs",
            "target",
            "peer tool on the same input",
            "solver statistics / sizes",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        rows,
        shown_rows: 0,
    }
}
