//! The report's Performance section: the timings `cargo xtask bench
//! --record` measured and wrote to data/performance.json, with the machine
//! they ran on.  Timings are an input here, never computed during a
//! reproduce run, so the report stays the same bytes on every run; the
//! section says when they were measured on other code than the report's.
//! The peer tools' times on the same problems, OpenSees and SciPy, are
//! inputs the same way, recorded by their comparison scripts.

use report::{Section, Table};

use super::common::StageOutput;

mod scipy;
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
            bands: Vec::new(),
            sections: vec![Section {
                anchor: "performance".into(),
                beyond_paper: true,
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
    let mut paragraphs = vec![format!(
        "Wall-clock timings of the hot paths, measured by `cargo xtask bench --record` (xtask/src/bench.rs) and read from {origin}: machine {}, {} cores, {}, profile {}. Median and best of the runs; the machine is shared, so timings scatter by tens of per cent from run to run.",
        perf.machine, perf.cores, perf.rustc, perf.profile
    )];
    if perf.code_version != current {
        paragraphs.push(format!(
            "These timings were measured on code version {}, not on the report's {current}: rerun `cargo xtask bench --record` and `cargo xtask reproduce`.",
            perf.code_version
        ));
    } else {
        paragraphs.push(format!("Measured on the report's code version, {current}."));
    }
    paragraphs.extend(exact_solver_paragraph(&perf.timings));
    paragraphs.extend(reproduce_paragraph(&perf.timings, perf.cores));
    let (opensees_text, opensees_table) = opensees_section(inputs)?;
    paragraphs.push(opensees_text);
    let scipy_text = if inputs.exists(scipy::SCIPY_FILE) { Some(inputs.read_text(scipy::SCIPY_FILE)?) } else { None };
    let (scipy_text, scipy_table) = scipy::section(&inputs.shown(scipy::SCIPY_FILE), scipy_text.as_deref())?;
    paragraphs.push(scipy_text);
    Ok(StageOutput {
        bands: Vec::new(),
        sections: vec![Section {
            anchor: "performance".into(),
            beyond_paper: true,
            title: "Performance".into(),
            status: format!("measured on {}", perf.machine),
            paragraphs,
            figures: vec![],
            tables: std::iter::once(performance_table(rows)).chain(opensees_table).chain(scipy_table).collect(),
            check_prefixes: vec![],
        }],
        reproduced: vec![],
    })
}

/// The OpenSees comparison `python3 tests/opensees/compare.py --record`
/// wrote (CI runs the script and fails on disagreement).
pub const OPENSEES_FILE: &str = "opensees.json";

#[derive(serde::Deserialize)]
struct OpenSeesRecord {
    opensees: String,
    /// OpenSees's two time steps, s.
    step_s: Vec<f64>,
    frequencies_hz: OpenSeesFrequencies,
    bearing_static_force_difference_n: f64,
    cases: Vec<OpenSeesCase>,
}

#[derive(serde::Deserialize)]
struct OpenSeesFrequencies {
    opensees: Vec<f64>,
    ours: Vec<f64>,
    largest_relative_difference: f64,
}

#[derive(serde::Deserialize)]
struct OpenSeesCase {
    record: String,
    compression: f64,
    kind: String,
    opensees_seconds: f64,
    ours_seconds: f64,
    opensees_step_s: f64,
    base_u: Option<OpenSeesPeak>,
    top_u: OpenSeesPeak,
    top_a_abs: OpenSeesPeak,
}

#[derive(serde::Deserialize)]
struct OpenSeesPeak {
    opensees: f64,
    ours: f64,
    tolerance: f64,
    correlation: f64,
}

/// The OpenSees comparison's paragraph and table, from data/opensees.json.
fn opensees_section(inputs: &Inputs) -> anyhow::Result<(String, Option<Table>)> {
    let origin = inputs.shown(OPENSEES_FILE);
    if !inputs.exists(OPENSEES_FILE) {
        return Ok((format!("{origin} does not exist: run `python3 tests/opensees/compare.py --record`."), None));
    }
    let rec: OpenSeesRecord = serde_json::from_str(&inputs.read_text(OPENSEES_FILE)?).map_err(|e| {
        anyhow::anyhow!("{origin}: not an OpenSees record ({e}); rerun `python3 tests/opensees/compare.py --record`")
    })?;
    let mut rows = Vec::new();
    let (mut os_total, mut ours_total, mut within, mut judged) = (0.0, 0.0, 0, 0);
    for c in &rec.cases {
        os_total += c.opensees_seconds;
        ours_total += c.ours_seconds;
        for (what, p) in
            [("u_b (m)", c.base_u.as_ref()), ("top u (m)", Some(&c.top_u)), ("top a_abs (m/s^2)", Some(&c.top_a_abs))]
        {
            let Some(p) = p else { continue };
            let ok = (p.ours - p.opensees).abs() <= p.tolerance;
            judged += 1;
            within += usize::from(ok);
            rows.push(vec![
                format!("{} x{}", c.record, c.compression),
                c.kind.clone(),
                what.into(),
                format!("{:.6e}", p.opensees),
                format!("{:.6e}", p.ours),
                format!("{:.1e}", (p.ours - p.opensees).abs()),
                format!("{:.1e}", p.tolerance),
                if ok { "within".into() } else { "OUTSIDE".into() },
                format!("{:.4}", p.correlation),
                format!("{:.2} s at {:.2e} s", c.opensees_seconds, c.opensees_step_s),
                format!("{:.3} s", c.ours_seconds),
            ]);
        }
    }
    let text = format!(
        "Checked against OpenSees (OpenSeesPy {}), the engine structural engineers would use instead, by tests/opensees/compare.py in CI (results recorded in {origin}): the frame as elasticBeamColumn elements with the rotational springs as zeroLength elements, the bearing as a zeroLength element with ElasticMultiLinear (Eq. 2) and ElasticPP (Eq. 3, pre-slip) materials. Fixed-base frequencies: OpenSees {} Hz, ours {} Hz, largest relative difference {:.1e}. The bearing's force statically through a cycle to +-3 d: largest difference {:.1e} N. The six inputs of Table 2 on the fixed base and on the bearing (every FE DOF, Rayleigh damping on the whole model; ours exact, OpenSees Newmark average acceleration at steps of about {} ms): {within} of {judged} peaks within OpenSees's own convergence (its change between the two steps). OpenSees took {:.0} s for the twelve runs at its finest step, ours {:.1} s: {:.0} times as long. With `-mass` on the elements OpenSees's ground-motion load is some 6 % above the mass it vibrates with (the script's note), so the column mass is lumped at the nodes.",
        rec.opensees,
        rec.frequencies_hz.opensees.iter().map(|f| format!("{f:.4}")).collect::<Vec<_>>().join(", "),
        rec.frequencies_hz.ours.iter().map(|f| format!("{f:.4}")).collect::<Vec<_>>().join(", "),
        rec.frequencies_hz.largest_relative_difference,
        rec.bearing_static_force_difference_n,
        rec.step_s.iter().map(|s| format!("{}", s * 1e3)).collect::<Vec<_>>().join(" and "),
        os_total,
        ours_total,
        os_total / ours_total.max(1e-9),
    );
    let table = Table {
        name: "opensees-comparison".into(),
        caption:
            "Peaks against OpenSees on the same FE model (tolerance: OpenSees's change between its two time steps)"
                .into(),
        header: [
            "input",
            "base",
            "peak",
            "OpenSees",
            "ours",
            "|difference|",
            "tolerance",
            "verdict",
            "history correlation",
            "OpenSees time",
            "our time",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        rows,
        shown_rows: 0,
    };
    Ok((text, Some(table)))
}

/// The exact solver's speed-up over TR-BDF2 on one isolated earthquake
/// run, from the two recorded timings (measured on the same code in the
/// same bench run), against its target of ten times.
fn exact_solver_paragraph(timings: &[Timing]) -> Option<String> {
    let find = |name: &str| timings.iter().find(|t| t.name == name);
    let (exact, trbdf2) = (find("quake")?, find("quake-trbdf2")?);
    let ratio = trbdf2.median_ms / exact.median_ms.max(1e-12);
    Some(format!(
        "The exact event-driven solver against TR-BDF2 at the study's tolerances on one isolated earthquake run (benchmarks `quake` and `quake-trbdf2`, the same code, the same run of the bench): {} ms against {} ms, {ratio:.1} times as fast (the target, ten times, is {}).",
        ms(exact.median_ms),
        ms(trbdf2.median_ms),
        if ratio >= 10.0 { "met" } else { "not met" }
    ))
}

/// How far a full reproduction is from its floor on these cores: the CPU
/// it uses over the cores.
fn reproduce_paragraph(timings: &[Timing], cores: usize) -> Option<String> {
    let t = timings.iter().find(|t| t.name == "reproduce")?;
    let cpu = t.cpu_ms?;
    let floor = cpu / cores.max(1) as f64;
    let s = |v_ms: f64| format!("{:.1}", v_ms / 1e3);
    let target = t.target_ms.map_or(String::new(), |target| {
        if t.median_ms < target {
            format!(" The target, {} s, is met.", s(target))
        } else if floor >= target {
            format!(
                " The target, {} s, is not met, and cannot be by scheduling alone: the work is {:.1} times what {cores} cores do in {} s.",
                s(target),
                floor / target,
                s(target)
            )
        } else {
            format!(" The target, {} s, is not met.", s(target))
        }
    });
    Some(format!(
        "A full `cargo xtask reproduce --force` (benchmark `reproduce`): {} s of wall-clock time and {} s of CPU (user and system, every thread), so on {cores} cores it cannot take under {} s; the stages run side by side, and the cores are busy {:.0} % of the run.{target}",
        s(t.median_ms),
        s(cpu),
        s(floor),
        100.0 * floor / t.median_ms.max(1e-12),
    ))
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
        name: "benchmarks".into(),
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

#[cfg(test)]
mod tests {
    use super::*;

    fn reproduce(median_ms: f64, cpu_ms: Option<f64>) -> Timing {
        Timing {
            name: "reproduce".into(),
            what: String::new(),
            runs: 3,
            median_ms,
            best_ms: median_ms,
            detail: String::new(),
            target_ms: Some(15_000.0),
            peer: None,
            cpu_ms,
        }
    }

    #[test]
    fn the_reproduction_is_set_against_its_floor_on_the_cores() {
        // 40 s of CPU on two cores: never under 20 s, so 21 s misses 15 s by work, not scheduling.
        let p = reproduce_paragraph(&[reproduce(21_000.0, Some(40_000.0))], 2).unwrap();
        assert!(p.contains("21.0 s of wall-clock time and 40.0 s of CPU"), "{p}");
        assert!(p.contains("cannot take under 20.0 s") && p.contains("busy 95 %"), "{p}");
        assert!(p.contains("not met, and cannot be by scheduling alone: the work is 1.3 times"), "{p}");
        // 24 s of CPU: a floor of 12 s, so 16 s misses by scheduling.
        let p = reproduce_paragraph(&[reproduce(16_000.0, Some(24_000.0))], 2).unwrap();
        assert!(p.ends_with("The target, 15.0 s, is not met."), "{p}");
        let p = reproduce_paragraph(&[reproduce(14_000.0, Some(24_000.0))], 2).unwrap();
        assert!(p.ends_with("is met."), "{p}");
        assert!(reproduce_paragraph(&[reproduce(14_000.0, None)], 2).is_none(), "no CPU time, no paragraph");
    }
}
