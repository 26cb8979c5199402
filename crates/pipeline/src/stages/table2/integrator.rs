//! Table 2 under each reading of the paper's integrator (Section 2: Matlab's
//! ode23tb, no tolerance printed): the exact solution and ode23tb emulated
//! (`ode::ode23tb`) at its default RelTol 1e-3 and at 1e-4 and 1e-5, each
//! scored with every combination of the study readings; the convergence of
//! every cell from the loosest to the exact; and the paper's conclusions
//! under the paper's integrator and under the exact solution.

use std::collections::BTreeMap;

use bearing::BearingParams;
use params::building_file::kebab;
use params::study_file::{IntegratorReading, StudyReadings};
use report::{Figure, Origin, Series, Style, Table};
use study::paper_study::{Claims, Results, all_combinations, integrator_method, label};

use crate::Inputs;

/// One integrator reading's study and its scores.
pub(super) struct Scored {
    pub reading: IntegratorReading,
    /// Its runs: both damping readings for the exact solution, the chosen
    /// damping alone for ode23tb (each of its runs costs some ten exact
    /// ones; the damping is decided with the other readings, exactly).
    pub res: Results,
    /// The cells at the chosen study readings.
    pub cells: BTreeMap<String, f64>,
    /// rms ln(ours / published) at the chosen study readings.
    pub at_chosen: f64,
    /// The same per design, in the study file's order.
    pub by_design: Vec<f64>,
    /// The best study readings under this integrator (at the chosen
    /// damping; for an ode23tb reading not chosen, over the u_b divisor and
    /// shear alone), and their score.
    pub best_score: f64,
    pub best: StudyReadings,
    /// Accepted steps and right-hand sides over its isolated runs at the
    /// chosen readings.
    pub steps: usize,
    pub rhs: usize,
}

/// The name of a reading as the report and study.toml write it.
pub(super) fn name(r: IntegratorReading) -> String {
    match r.rel_tol() {
        None => "exact solution".into(),
        Some(t) if r == IntegratorReading::Ode23tbDefaults => {
            format!("ode23tb at Matlab's defaults (RelTol {t:.0e}, AbsTol {:.0e})", t * 1e-3)
        }
        Some(t) => format!("ode23tb at RelTol {t:.0e} (AbsTol {:.0e})", t * 1e-3),
    }
}

/// Every integrator reading's study, scored; `exact` is the exact study
/// (both dampings) already computed.
pub(super) fn score_all(inputs: &Inputs, exact: &Results, chosen: &StudyReadings) -> anyhow::Result<Vec<Scored>> {
    let designs: Vec<BearingParams> = inputs.design_bearings()?.into_iter().map(|d| d.2).collect();
    let candidates = &inputs.study().readings.compression_candidates;
    let combos: Vec<StudyReadings> = all_combinations(chosen, inputs.study().record.len())
        .into_iter()
        .filter(|r| r.damping == chosen.damping)
        .collect();
    let ledger = inputs.ledger();
    let published = |id: &str| ledger.get(id).map(|e| e.published);
    IntegratorReading::ALL
        .into_iter()
        .map(|reading| {
            let res = match reading {
                IntegratorReading::Exact => exact.clone(),
                // Each ode23tb run costs some ten exact ones: the chosen
                // integrator's study (its runs make the checks) at the
                // chosen damping, the others' only the runs of the chosen
                // column (the u_b divisor and shear are searched on them).
                r if r == chosen.integrator => {
                    let (model, records) = (inputs.model(), inputs.records());
                    let dampings = vec![chosen.damping];
                    study::paper_study::compute_under(
                        model,
                        &designs,
                        records,
                        candidates,
                        dampings,
                        integrator_method(r),
                    )?
                }
                r => {
                    let (model, records) = (inputs.model(), inputs.records());
                    study::paper_study::compute_for(model, &designs, records, chosen, integrator_method(r))?
                }
            };
            let searched = |c: &&StudyReadings| {
                reading == chosen.integrator
                    || reading == IntegratorReading::Exact
                    || (c.compression_factor == chosen.compression_factor && c.components == chosen.components)
            };
            let at = StudyReadings { integrator: reading, ..chosen.clone() };
            let cells = study::paper_study::cells(inputs.study(), &res, &at);
            let score = |filter: &dyn Fn(&str) -> bool| study::paper_study::rms_log(&cells, &published, filter);
            let by_design = inputs
                .study()
                .design
                .iter()
                .map(|d| score(&|id: &str| id.starts_with(&format!("table2/{}/", d.key))))
                .collect();
            let scorer = study::paper_study::Scorer::new(inputs.study(), &res, &published);
            let mut scratch = Vec::new();
            let (best_score, best) = combos
                .iter()
                .filter(searched)
                .map(|r| (scorer.score(inputs.study(), &res, r, &mut scratch), r))
                .min_by(|a, b| a.0.total_cmp(&b.0).then_with(|| label(a.1).cmp(&label(b.1))))
                .expect("at least one combination");
            let (steps, rhs) = isolated_work(inputs, &res, &at);
            Ok(Scored {
                reading,
                at_chosen: score(&|_| true),
                by_design,
                best_score,
                best: StudyReadings { integrator: reading, ..best.clone() },
                cells,
                res,
                steps,
                rhs,
            })
        })
        .collect()
}

/// Accepted steps and right-hand sides of the isolated runs one column of
/// Table 2 makes under `readings`.
fn isolated_work(inputs: &Inputs, res: &Results, readings: &StudyReadings) -> (usize, usize) {
    let di = res.dampings.iter().position(|d| *d == readings.damping).expect("computed");
    let mut sum = (0, 0);
    for (_, v) in study::paper_study::chosen_variants(inputs.study(), readings) {
        let vi = res.variants.iter().position(|w| *w == v).expect("computed");
        for per in &res.isolated {
            let s = per[di][vi].stats.unwrap_or_default();
            sum = (sum.0 + s.steps, sum.1 + s.rhs_evaluations);
        }
    }
    sum
}

/// The chosen column of Table 2 under the chosen ode23tb reading with each
/// constant no document gives changed once (`dynamics::Ode23tbUndocumented`):
/// (what changed, the cells). Empty when the chosen integrator is exact.
pub(super) fn undocumented_variants(
    inputs: &Inputs,
    chosen: &StudyReadings,
) -> anyhow::Result<Vec<(String, BTreeMap<String, f64>)>> {
    let dynamics::Method::Ode23tb(base) = integrator_method(chosen.integrator) else { return Ok(Vec::new()) };
    let designs: Vec<BearingParams> = inputs.design_bearings()?.into_iter().map(|d| d.2).collect();
    let d = base.undocumented;
    [
        ("safety factor 0.9".to_string(), dynamics::Ode23tbUndocumented { safety: 0.9, ..d }),
        ("Newton stop 0.05 RelTol".to_string(), dynamics::Ode23tbUndocumented { newton_kappa: 0.05, ..d }),
    ]
    .into_iter()
    .map(|(what, undocumented)| {
        let method = dynamics::Method::Ode23tb(dynamics::Ode23tbOptions { undocumented, ..base });
        let res = study::paper_study::compute_for(inputs.model(), &designs, inputs.records(), chosen, method)?;
        Ok((what, study::paper_study::cells(inputs.study(), &res, chosen)))
    })
    .collect()
}

/// The largest |ln| by which a cell moves over `variants` against `cells`,
/// per cell id.
pub(super) fn spread(
    cells: &BTreeMap<String, f64>,
    variants: &[(String, BTreeMap<String, f64>)],
) -> BTreeMap<String, f64> {
    cells
        .iter()
        .map(|(id, v)| (id.clone(), variants.iter().map(|(_, c)| (c[id] / v).ln().abs()).fold(0.0, f64::max)))
        .collect()
}

/// The readings' scores, loosest first.
pub(super) fn scores_table(inputs: &Inputs, scored: &[Scored], chosen: IntegratorReading) -> Table {
    let designs = &inputs.study().design;
    let rows = scored
        .iter()
        .map(|s| {
            let mut row = vec![name(s.reading), if s.reading == chosen { "chosen".into() } else { String::new() }];
            row.push(format!("{:.3}", s.at_chosen));
            row.extend(s.by_design.iter().map(|v| format!("{v:.3}")));
            row.push(format!("{:.3}", s.best_score));
            row.push(label(&s.best));
            row.push(if s.rhs == 0 {
                format!("{} steps (exact)", s.steps)
            } else {
                format!("{} steps, {} RHS", s.steps, s.rhs)
            });
            row
        })
        .collect();
    let mut header = vec!["integrator".to_string(), String::new(), "rms ln, all 162 cells".into()];
    header.extend(designs.iter().map(|d| format!("rms ln, {}", d.label)));
    header.extend([
        "rms ln with its best study readings".into(),
        "its best study readings (chosen damping)".into(),
        "isolated runs' work".into(),
    ]);
    Table {
        name: "table2-integrator-readings".into(),
        caption: "The paper's integrator as a reading of Table 2: each candidate scored by the rms of ln(ours / published) at the chosen study readings and at the study readings that suit it best: for the chosen integrator and the exact solution every component, time-step reduction, u_b divisor and shear at the chosen damping; for the other ode23tb readings (each of their runs costs some ten exact ones) the u_b divisor and shear at the chosen components, time-step reduction and damping".into(),
        header,
        rows,
        shown_rows: 0,
    }
}

/// Every cell from ode23tb's defaults to the exact solution, beside the
/// published value.
pub(super) fn convergence_table(
    inputs: &Inputs,
    scored: &[Scored],
    variants: &[(String, BTreeMap<String, f64>)],
    spreads: &BTreeMap<String, f64>,
) -> Table {
    let ledger = inputs.ledger();
    let exact = scored.iter().find(|s| s.reading == IntegratorReading::Exact).expect("the exact reading is scored");
    let rows = exact
        .cells
        .keys()
        .map(|id| {
            let p = ledger.get(id).map_or(f64::NAN, |e| e.published);
            let mut row = vec![id.trim_start_matches("table2/").to_string(), format!("{p}")];
            row.extend(scored.iter().map(|s| format!("{:.3}", s.cells[id])));
            row.extend(variants.iter().map(|(_, c)| format!("{:.3}", c[id])));
            if let Some(sp) = spreads.get(id) {
                row.push(format!("{:.0} %", 100.0 * sp.exp_m1()));
            }
            // The reading nearest the published value, in ln.
            let nearest = scored
                .iter()
                .min_by(|a, b| (a.cells[id] / p).ln().abs().total_cmp(&(b.cells[id] / p).ln().abs()))
                .map_or(String::new(), |s| short(s.reading));
            row.push(nearest);
            row
        })
        .collect();
    let mut header = vec!["cell".to_string(), "published".into()];
    header.extend(scored.iter().map(|s| short(s.reading)));
    header.extend(variants.iter().map(|(what, _)| format!("chosen, {what}")));
    if !spreads.is_empty() {
        header.push("chosen reading's spread over undocumented constants".into());
    }
    header.push("nearest the published".into());
    Table {
        name: "table2-integrator-convergence".into(),
        caption: "Every cell of Table 2 at the chosen study readings, from ode23tb at Matlab's defaults through tighter RelTol to the exact solution, and the chosen reading again with each constant no document gives for ode23tb changed once, with the largest factor by which that moves the cell (first 10 shown; the CSV holds all 162)".into(),
        header,
        rows,
        shown_rows: 10,
    }
}

fn short(r: IntegratorReading) -> String {
    match r.rel_tol() {
        None => "exact".into(),
        Some(t) => format!("ode23tb {t:.0e}"),
    }
}

/// The score against RelTol, per design and overall, the exact solution
/// as dashed lines.
pub(super) fn convergence_figure(inputs: &Inputs, scored: &[Scored]) -> Figure {
    let designs = &inputs.study().design;
    let loose: Vec<&Scored> = scored.iter().filter(|s| s.reading.rel_tol().is_some()).collect();
    let exact = scored.iter().find(|s| s.reading == IntegratorReading::Exact).expect("scored");
    let span = |v: f64| vec![(1e-5, v), (1e-3, v)];
    let mut series = vec![Series {
        label: "all 162 cells".into(),
        origin: Origin::Numerical,
        style: Style::Line,
        color: Some(0),
        points: loose.iter().map(|s| (s.reading.rel_tol().unwrap_or(1.0), s.at_chosen)).collect(),
        ..Default::default()
    }];
    series.push(Series {
        label: format!("all cells, exact solution ({:.3})", exact.at_chosen),
        origin: Origin::Numerical,
        style: Style::Dashed,
        color: Some(0),
        points: span(exact.at_chosen),
        ..Default::default()
    });
    for (i, d) in designs.iter().enumerate() {
        series.push(Series {
            label: d.label.clone(),
            origin: Origin::Numerical,
            style: Style::Markers,
            color: Some(i + 1),
            points: loose.iter().map(|s| (s.reading.rel_tol().unwrap_or(1.0), s.by_design[i])).collect(),
            ..Default::default()
        });
        series.push(Series {
            label: format!("{}, exact ({:.3})", d.label, exact.by_design[i]),
            origin: Origin::Numerical,
            style: Style::Dashed,
            color: Some(i + 1),
            points: span(exact.by_design[i]),
            ..Default::default()
        });
    }
    Figure {
        name: "table2-integrator-scores".into(),
        title: "Table 2 against the paper: the score of ode23tb's RelTol".into(),
        x_label: "ode23tb RelTol (AbsTol = 1e-3 RelTol)".into(),
        y_label: "rms ln(ours / published)".into(),
        series,
        log_x: true,
        ..Default::default()
    }
}

/// The paper's conclusions from Table 2 under `paper` (the paper's
/// integrator, as the reading that scores best among ode23tb's) and under
/// the exact solution: the table and one plain sentence of what holds only
/// through the integration error.
pub(super) fn conclusions(inputs: &Inputs, scored: &[Scored], paper: IntegratorReading) -> (Table, String) {
    let storeys = inputs.model().storeys();
    let n_eq: usize = inputs.study().record.iter().map(|r| r.earthquakes.len()).sum();
    let of = |r: IntegratorReading| {
        let s = scored.iter().find(|s| s.reading == r).expect("scored");
        Claims::of(&s.cells, storeys, n_eq)
    };
    let (loose, exact) = (of(paper), of(IntegratorReading::Exact));
    let ledger = inputs.ledger();
    // Each conclusion judged as its check is: the ledger's published value
    // and tolerance (compared against, never used).
    let judged = |id: &str, v: f64| {
        ledger.get(id).and_then(|e| e.tolerance.as_ref().map(|t| ledger::within(t, e.published, v))).unwrap_or(false)
    };
    let verdict = |ok: bool| if ok { "holds" } else { "does not hold" };
    let fmt = |id: &str, v: f64| match id {
        _ if id.contains("reduction") => format!("{v:.1} %"),
        "claim/theta5_excessive_ub" | "claim/theta2_lowers_ub" => format!("{v:.0}"),
        _ => format!("{v:.2}"),
    };
    // "what ('the paper's words')": the what, and the words apart.
    let split = |id: &str| -> (String, String) {
        let q = ledger.get(id).map_or(id.to_string(), |e| e.quantity.clone());
        match q.split_once(" ('") {
            Some((what, words)) => (what.to_string(), format!("'{}", words.trim_end_matches(')'))),
            None => (q, String::new()),
        }
    };
    let pairs: Vec<(&str, f64, f64)> =
        loose.by_id().iter().zip(exact.by_id()).map(|((id, l, _), (_, e, _))| (*id, *l, e)).collect();
    let rows: Vec<Vec<String>> = pairs
        .iter()
        .map(|(id, l, e)| {
            vec![
                split(id).0,
                format!("{} ({})", fmt(id, *l), verdict(judged(id, *l))),
                format!("{} ({})", fmt(id, *e), verdict(judged(id, *e))),
                split(id).1,
            ]
        })
        .collect();
    let only_loose: Vec<String> = pairs
        .iter()
        .filter(|(id, l, e)| judged(id, *l) && !judged(id, *e))
        .map(|(id, l, e)| {
            format!("the {} ({} under ode23tb, {} solved exactly)", split(id).0, fmt(id, *l), fmt(id, *e))
        })
        .collect();
    let sentence = if only_loose.is_empty() {
        format!(
            "No conclusion of the paper's Table 2 changes its verdict between {} and the exact solution.",
            name(paper)
        )
    } else {
        format!(
            "Finding about the paper: {} hold{} under {} but not when the same equations are solved exactly, so {} on the integration error, not on the bearing.",
            only_loose.join("; "),
            if only_loose.len() == 1 { "s" } else { "" },
            name(paper),
            if only_loose.len() == 1 { "it rests" } else { "they rest" },
        )
    };
    let table = Table {
        name: "table2-conclusions-by-integrator".into(),
        caption: format!(
            "The paper's conclusions from Table 2, as the paper's integrator gives them ({}) and as the equations give them solved exactly, each at the chosen study readings. {sentence}",
            name(paper)
        ),
        header: vec![
            "the paper's conclusion".into(),
            format!("under {}", short(paper)),
            "solved exactly".into(),
            "in its words".into(),
        ],
        rows,
        shown_rows: 0,
    };
    (table, sentence)
}

/// The paragraph of the section: the scores, the chosen reading and why.
pub(super) fn note(scored: &[Scored], chosen: IntegratorReading, spreads: &BTreeMap<String, f64>) -> String {
    let list = scored
        .iter()
        .map(|s| {
            format!("{} {:.3} ({:.3} with its own best study readings)", name(s.reading), s.at_chosen, s.best_score)
        })
        .collect::<Vec<_>>()
        .join("; ");
    let mut sp: Vec<f64> = spreads.values().map(|v| v.exp_m1()).collect();
    sp.sort_by(f64::total_cmp);
    let scatter = if sp.is_empty() {
        String::new()
    } else {
        format!(
            " The emulation is exact to its documents, not to Matlab's code: changing one constant no document gives (the step controller's safety factor, the Newton iteration's stop) moves the chosen cells by a median {:.0} % and at most {:.0} %. A loose integrator's peaks on a stick-slip problem follow any such detail, so the paper's cells could carry that much of its implementation, and no cell under this reading is sharper than that.",
            100.0 * sp[sp.len() / 2],
            100.0 * sp[sp.len() - 1]
        )
    };
    format!(
        "The paper's integrator is a reading like the others (Section 2 names Matlab's ode23tb and prints no tolerance). The candidates, each the study solved anew and scored over the 162 cells: {list}. Chosen, as the best of the joint space: {}. ode23tb is emulated from its documentation (crate `ode`, module `ode23tb`: the infinity-norm error test, MaxStep a tenth of the run, a Jacobian by differences, the record interpolated inside the right-hand side, the fixed base solved by it too); where the documents are silent the choices are stated there as readings. Damping reading: {} for every candidate.{scatter}",
        name(chosen),
        scored.first().map_or_else(String::new, |s| kebab(&s.best.damping)),
    )
}
