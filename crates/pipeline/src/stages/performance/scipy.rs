//! The SciPy comparison of the Performance section: Fig. 11 by SciPy's BDF
//! (an analytic Jacobian, the same equations) against our exact solver, as
//! `python3 tests/scipy/fig11_bdf.py --record` wrote it to data/scipy.json
//! (CI runs the script and fails when SciPy does not converge towards ours).

use report::Table;

/// The file the script records.
pub const SCIPY_FILE: &str = "scipy.json";

#[derive(serde::Deserialize)]
struct ScipyRecord {
    scipy_version: String,
    case: String,
    outputs: usize,
    ours_seconds_exact: f64,
    ours_seconds_trbdf2: f64,
    ours_seconds_exact_with_energy: f64,
    ours_stats: String,
    scipy_bdf: Vec<BdfRun>,
}

#[derive(serde::Deserialize)]
struct BdfRun {
    rtol: f64,
    atol: f64,
    seconds: f64,
    nfev: usize,
    njev: usize,
    nlu: usize,
    max_difference_of_peak: Difference,
}

#[derive(serde::Deserialize)]
struct Difference {
    base: f64,
    top: f64,
}

/// The paragraph and table from the record's text (`origin` names it);
/// a paragraph saying how to make it when there is none.
pub fn section(origin: &str, text: Option<&str>) -> anyhow::Result<(String, Option<Table>)> {
    let Some(text) = text else {
        return Ok((format!("{origin} does not exist: run `python3 tests/scipy/fig11_bdf.py --record`."), None));
    };
    let rec: ScipyRecord = serde_json::from_str(text).map_err(|e| {
        anyhow::anyhow!("{origin}: not a SciPy record ({e}); rerun `python3 tests/scipy/fig11_bdf.py --record`")
    })?;
    let first = rec.scipy_bdf.first().ok_or_else(|| anyhow::anyhow!("{origin}: no SciPy run"))?;
    let ratio = first.seconds / rec.ours_seconds_exact.max(1e-12);
    let text = format!(
        "Checked against SciPy {} (tests/scipy/fig11_bdf.py in CI, recorded in {origin}): {}, {} outputs, by `solve_ivp(method=\"BDF\")` with the analytic Jacobian of the same equations (examples/fig11_case.rs writes them). SciPy converges towards our exact solution: its largest difference from ours, relative to the peak, is {} (base) and {} (top floor) at rtol {:.0e}, and {} and {} at rtol {:.0e}. At the bearing file's tolerance SciPy takes {:.0} ms, our exact solver {:.2} ms ({}), our TR-BDF2 {:.2} ms, each on SciPy's job (the response u, u', y at the outputs; with the three energy integrals the reproduction also carries, the exact solver takes {:.2} ms): SciPy takes {ratio:.0} times as long as the exact solver (the target, 1,000 times, is {}).",
        rec.scipy_version,
        rec.case,
        rec.outputs,
        report::fmt_sig(first.max_difference_of_peak.base, 2),
        report::fmt_sig(first.max_difference_of_peak.top, 2),
        first.rtol,
        rec.scipy_bdf.last().map_or("-".into(), |r| report::fmt_sig(r.max_difference_of_peak.base, 2)),
        rec.scipy_bdf.last().map_or("-".into(), |r| report::fmt_sig(r.max_difference_of_peak.top, 2)),
        rec.scipy_bdf.last().map_or(0.0, |r| r.rtol),
        first.seconds * 1e3,
        rec.ours_seconds_exact * 1e3,
        rec.ours_stats,
        rec.ours_seconds_trbdf2 * 1e3,
        rec.ours_seconds_exact_with_energy * 1e3,
        if ratio >= 1000.0 { "met" } else { "not met" },
    );
    let rows = rec
        .scipy_bdf
        .iter()
        .map(|r| {
            vec![
                format!("{:.0e} / {:.0e}", r.rtol, r.atol),
                format!("{:.0}", r.seconds * 1e3),
                format!("{} f, {} J, {} LU", r.nfev, r.njev, r.nlu),
                report::fmt_sig(r.max_difference_of_peak.base, 2),
                report::fmt_sig(r.max_difference_of_peak.top, 2),
                format!("{:.0}", r.seconds / rec.ours_seconds_exact.max(1e-12)),
            ]
        })
        .collect();
    let table = Table {
        name: "scipy-comparison".into(),
        caption: "Fig. 11 by SciPy's BDF against our exact solution: SciPy's time, its work, its largest difference from ours relative to the peak, and its time over ours".into(),
        header: ["rtol / atol", "SciPy (ms)", "SciPy's work", "base, of peak", "top floor, of peak", "SciPy / ours exact"]
            .map(String::from)
            .to_vec(),
        rows,
        shown_rows: 0,
    };
    Ok((text, Some(table)))
}
