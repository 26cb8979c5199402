//! Table 2 and the claims of Sections 5.2 and 6: the parametric study of the
//! building on roller bearings under six earthquake inputs, every reading of
//! what the paper leaves open scored against the 162 published cells.

use std::collections::BTreeMap;

use bearing::{BearingParams, G};
use model::equations::Discretisation;
use params::bearing_file::IsolatedDamping as DampingReading;
use params::building_file::kebab;
use params::study_file::{ShearReading, StudyReadings};
use report::{Figure, FigureRef, Origin, Section, Series, Style, Table};

use super::common::{StageOutput, reproduced};
use crate::Inputs;
use study::paper_study::{Results, UB_DIVISORS, all_combinations, label};

mod design_chart;
mod integrator;
use design_chart::design_chart;

const CODE: &str = "crates/pipeline/src/stages/table2.rs (study::isolated_peaks / study::linear_peaks)";
const SECTION: &str = "table2";
/// Table 2's cells, ours against published, by row type and design. Each
/// cell's tolerance is its own band (the uncertainty section), so no
/// common band is drawn: the verdicts are the checks'.
fn scatter_figure(inputs: &Inputs, ours: &BTreeMap<String, f64>) -> anyhow::Result<Figure> {
    let ledger = inputs.ledger();
    let published = |id: &str| ledger.get(id).map(|e| e.published);
    let kinds = [("u_b", "/ub"), ("floor acceleration", "/acc"), ("storey shear", "/shear")];
    let shapes = [Style::Markers, Style::Squares, Style::Triangles];
    let designs = &inputs.study().design;
    let mut series = Vec::new();
    for (ki, (kind, pat)) in kinds.iter().enumerate() {
        for (di, d) in designs.iter().enumerate() {
            let prefix = format!("table2/{}/", d.key);
            let points = ours
                .iter()
                .filter(|(id, _)| id.starts_with(&prefix) && id.contains(pat))
                .filter_map(|(id, v)| published(id).map(|p| (p, *v)))
                .collect();
            series.push(Series {
                label: format!("{kind}, {}", d.label),
                style: shapes[di % 3],
                color: Some(ki),
                points,
                ..Default::default()
            });
        }
    }
    let all: Vec<f64> =
        series.iter().flat_map(|s| s.points.iter().flat_map(|p| [p.0, p.1])).filter(|v| *v > 0.0).collect();
    let (lo, hi) = (all.iter().copied().fold(f64::INFINITY, f64::min), all.iter().copied().fold(0.0, f64::max));
    let line = |k: f64| vec![(lo, lo * k), (hi, hi * k)];
    series.push(Series {
        label: "ours = published".into(),
        style: Style::Line,
        color: Some(6),
        points: line(1.0),
        ..Default::default()
    });
    Ok(Figure {
        name: "table2-ours-vs-published".into(),
        title: "Table 2: reproduced against published ratios".into(),
        x_label: "published ratio (-)".into(),
        y_label: "reproduced ratio (-)".into(),
        series,
        log_x: true,
        log_y: true,
        ..Default::default()
    })
}

/// The whole study on the paper's inputs (`study::paper_study::compute`).
fn compute(inputs: &Inputs) -> anyhow::Result<Results> {
    let designs: Vec<BearingParams> = inputs.design_bearings()?.into_iter().map(|d| d.2).collect();
    let candidates = &inputs.study().readings.compression_candidates;
    Ok(study::paper_study::compute(inputs.model(), &designs, inputs.records(), candidates, inputs.study_method())?)
}

/// The cells under `readings`, by ledger id.
fn cells(inputs: &Inputs, res: &Results, readings: &StudyReadings) -> BTreeMap<String, f64> {
    study::paper_study::cells(inputs.study(), res, readings)
}

/// The score of `c` against the ledger (published values only compared against).
fn rms_log(inputs: &Inputs, c: &BTreeMap<String, f64>, filter: &dyn Fn(&str) -> bool) -> f64 {
    // The ledger taken once: its accessor notes a read, and this runs for
    // every cell of every one of the 1,120 combinations.
    let ledger = inputs.ledger();
    study::paper_study::rms_log(c, &|id| ledger.get(id).map(|e| e.published), filter)
}

/// The score of each of `combos` on `res`, as [`rms_log`] of its cells.
fn scores(inputs: &Inputs, res: &Results, combos: &[StudyReadings]) -> Vec<f64> {
    let ledger = inputs.ledger();
    let scorer = study::paper_study::Scorer::new(inputs.study(), res, &|id| ledger.get(id).map(|e| e.published));
    let mut scratch = Vec::new();
    combos.iter().map(|r| scorer.score(inputs.study(), res, r, &mut scratch)).collect()
}

/// Table 2 and Section 5.2's claims: every reading's study, the chosen one's
/// cells, the friction readings, the tolerance sensitivity and the design chart.
pub fn run(inputs: &Inputs) -> anyhow::Result<StageOutput> {
    let exact = compute(inputs)?;
    let chosen = inputs.study().readings.clone();
    // The paper's integrator, a reading: the chosen one's runs make the checks.
    let integrators = integrator::score_all(inputs, &exact, &chosen)?;
    let best =
        integrators.iter().min_by(|a, b| a.best_score.total_cmp(&b.best_score)).expect("four integrator readings");
    anyhow::ensure!(
        best.reading == chosen.integrator,
        "the best integrator reading of Table 2 is `{}` ({:.4}, with `{}`), not {}'s `{}`: update readings.integrator",
        kebab(&best.reading),
        best.best_score,
        label(&best.best),
        inputs.shown("study.toml"),
        kebab(&chosen.integrator),
    );
    let method = study::paper_study::integrator_method(chosen.integrator);
    let res = integrators.iter().find(|s| s.reading == chosen.integrator).expect("scored").res.clone();
    // The paper's integrator as the best-scoring ode23tb reading, for the
    // conclusions stated twice.
    let paper_integrator = integrators
        .iter()
        .filter(|s| s.reading.rel_tol().is_some())
        .min_by(|a, b| a.best_score.total_cmp(&b.best_score))
        .map_or(chosen.integrator, |s| s.reading);
    let (conclusions, finding) = integrator::conclusions(inputs, &integrators, paper_integrator);
    let ours = cells(inputs, &res, &chosen);
    let variants = integrator::undocumented_variants(inputs, &chosen)?;
    let spreads = integrator::spread(&ours, &variants);
    let scored = score_combinations(inputs, &exact, &chosen)?;
    let chosen_score = rms_log(inputs, &ours, &|_| true);
    let (flags, capacity, stats) = capacity_flags_and_stats(inputs, &res, &chosen, method);
    let mut paragraphs = study_paragraphs(inputs, &chosen, chosen_score, &scored, &flags, method)?;
    paragraphs.push(integrator::note(&integrators, chosen.integrator, &spreads));
    paragraphs.push(finding);
    // Solver tolerance: the six earthquakes of the first design again at
    // rtol / 10 and rtol / 100, to show how much of each peak is numerical.
    let (sensitivity, sensitivity_note) = tolerance_sensitivity(inputs, &chosen)?;
    paragraphs.push(sensitivity_note);
    let (friction_readings, friction_note) = friction_law_readings(inputs, &res, &chosen, method)?;
    paragraphs.push(friction_note);
    let (chart, chart_note) = design_chart(inputs, &exact, &chosen, first_design(inputs)?)?;
    paragraphs.push(chart_note);
    // Ours against published, on log-log axes: the cells span three
    // decades. Colour by row type, marker by design; the equality line and
    // the ledger's tolerance of each row type as a band.
    let fig = scatter_figure(inputs, &ours)?;
    let section = Section {
        anchor: SECTION.into(),
        beyond_paper: false,
        title: "Table 2 — seismic response of the building on roller bearings".into(),
        status: format!("reproduced (rms ln(ours/published) = {chosen_score:.3} over 162 cells)"),
        paragraphs,
        figures: vec![
            FigureRef { folded: false, figure: fig, caption: "Table 2: each of the 162 reproduced ratios against the published one, on log-log axes; colour by row type, marker by design; the solid line is equality. What to see: the cells follow the published pattern over two decades, with a scatter of tens of percent about equality; each cell is judged against its own band of the inputs' uncertainty (the bands figure of the uncertainty section), and the failing checks are listed with their causes in the checks above".into() },
            FigureRef { folded: false, figure: chart, caption: "Design chart beyond the paper: each bearing design (slope written beside its point, colour by the sliding device's force) plotted by its worst floor-acceleration ratio against its worst base displacement over the six inputs, both of the laboratory model at its own scale; the paper's three designs ringed. What to see: a gentler slope lowers the accelerations and a sliding device lowers the displacements, but every design moves several times the bearing's capacity (dashed) under these unscaled records.".into() },
            FigureRef { folded: false, figure: spectra_figure(inputs, &chosen), caption: "The six inputs (chosen components; dashed: expanded spectra) with the fixed-base first period and an isolated period marked.".into() },
            FigureRef { folded: false, figure: integrator::convergence_figure(inputs, &integrators), caption: "How far Table 2 is from the paper's numbers when the runs are solved by ode23tb at a given RelTol (solid, with each design's score as markers) and when solved exactly (dashed). What to see: the loosest tolerance, Matlab's default, scores nearest the paper; tightening it converges on the exact solution's score.".into() },
        ],
        tables: vec![
            conclusions,
            reproduced_table(inputs, &ours)?,
            capacity,
            integrator::scores_table(inputs, &integrators, chosen.integrator),
            integrator::convergence_table(inputs, &integrators, &variants, &spreads),
            one_at_a_time_table(inputs, &exact, &chosen),
            all_combinations_table(&scored),
            friction_readings,
            stats,
            sensitivity,
        ],
        check_prefixes: vec!["table2/".into(), "text/study/".into(), "claim/".into()],
    };
    Ok(StageOutput { bands: Vec::new(), sections: vec![section], reproduced: ledger_values(inputs, &ours) })
}

/// Every combination of the readings scored over all 162 cells, best first
/// (ties by label); an error unless the chosen readings rank first.
fn score_combinations(
    inputs: &Inputs,
    res: &Results,
    chosen: &StudyReadings,
) -> anyhow::Result<Vec<(f64, StudyReadings)>> {
    let combos = all_combinations(chosen, inputs.study().record.len());
    let mut scored: Vec<(f64, StudyReadings)> = scores(inputs, res, &combos).into_iter().zip(combos).collect();
    scored.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| label(&a.1).cmp(&label(&b.1))));
    let rank = scored.iter().position(|(_, r)| r == chosen).map_or(0, |p| p + 1);
    anyhow::ensure!(
        rank == 1,
        "the readings of {} rank {rank} of {} (rms ln {:.4}); the best is `{}` ({:.4}): update {} (and {} readings.isolated_damping)",
        inputs.shown("study.toml"),
        scored.len(),
        rms_log(inputs, &cells(inputs, res, chosen), &|_| true),
        label(&scored[0].1),
        scored[0].0,
        inputs.shown("study.toml"),
        inputs.shown("bearing.toml"),
    );
    Ok(scored)
}

/// One ambiguity at a time, the others at the chosen readings.
fn one_at_a_time_table(inputs: &Inputs, res: &Results, chosen: &StudyReadings) -> Table {
    let mut variations: Vec<(String, String, StudyReadings)> = Vec::new();
    for (ri, rec) in inputs.study().record.iter().enumerate() {
        for k in 1..=rec.components.len() {
            let mut r = chosen.clone();
            r.components[ri] = k;
            let file = rec.components[k - 1].rsplit('/').next().unwrap_or("").to_string();
            variations.push((format!("component of {}", rec.key), file, r));
        }
    }
    for f in &chosen.compression_candidates {
        let r = StudyReadings { compression_factor: *f, ..chosen.clone() };
        variations.push(("time-step reduction (eq. 2, 4, 6)".into(), format!("dt / {f}"), r));
    }
    for ub in UB_DIVISORS {
        variations.push(("u_b divided by".into(), kebab(&ub), StudyReadings { ub_divisor: ub, ..chosen.clone() }));
    }
    for sh in [ShearReading::Inertial, ShearReading::Elastic] {
        variations.push(("storey shear".into(), kebab(&sh), StudyReadings { shear: sh, ..chosen.clone() }));
    }
    for d in [DampingReading::SuperstructureRelative, DampingReading::RayleighWhole] {
        let r = StudyReadings { damping: d, ..chosen.clone() };
        variations.push(("damping of the isolated building".into(), kebab(&d), r));
    }
    let rows = variations
        .into_iter()
        .map(|(name, value, r)| {
            let c = cells(inputs, res, &r);
            vec![
                name,
                value,
                if r == *chosen { "chosen".into() } else { String::new() },
                format!("{:.3}", rms_log(inputs, &c, &|_| true)),
                format!("{:.3}", rms_log(inputs, &c, &|id| id.ends_with("/ub"))),
                format!("{:.3}", rms_log(inputs, &c, &|id| !id.ends_with("/ub"))),
            ]
        })
        .collect();
    Table {
        name: "table2-readings".into(),
        caption: "Readings of the parametric study, one at a time (the others at the chosen readings), scored by the rms of ln(ours / published) over Table 2, the runs solved exactly".into(),
        header: vec!["ambiguity".into(), "reading".into(), "".into(), "rms ln, all 162 cells".into(), "rms ln, u_b row (18)".into(), "rms ln, acceleration and shear (144)".into()],
        rows,
        shown_rows: 0,
    }
}

/// Every combination of the readings, best first.
fn all_combinations_table(scored: &[(f64, StudyReadings)]) -> Table {
    Table {
        name: "table2-readings-all".into(),
        caption: format!(
            "All {} combinations of the study readings, the runs solved exactly, best first (first 10 shown)",
            scored.len()
        ),
        header: vec!["rank".into(), "readings".into(), "rms ln, all cells".into()],
        rows: scored
            .iter()
            .enumerate()
            .map(|(i, (s, r))| vec![(i + 1).to_string(), label(r), format!("{s:.4}")])
            .collect(),
        shown_rows: 10,
    }
}

/// Table 2 as ours / published; each cell's verdict is its check's (the
/// band it is judged by comes from the uncertainty section).
fn reproduced_table(inputs: &Inputs, ours: &BTreeMap<String, f64>) -> anyhow::Result<Table> {
    let mut t2_rows = Vec::new();
    let designs = &inputs.study().design;
    for resp in study::response_names(inputs.model().storeys()) {
        let mut row = vec![resp.clone()];
        for d in designs {
            for eq in 1..=6 {
                let id = format!("table2/{}/eq{eq}/{resp}", d.key);
                let e = inputs.ledger().get(&id).ok_or_else(|| anyhow::anyhow!("ledger has no {id}"))?;
                let v = ours[&id];
                row.push(format!("{:.2} / {}", v, e.published));
            }
        }
        t2_rows.push(row);
    }
    let mut t2_header = vec!["response".to_string()];
    for d in designs {
        for eq in 1..=6 {
            t2_header.push(format!("{} eq {eq}", d.key));
        }
    }
    Ok(Table {
        name: "table2-reproduced".into(),
        caption: "Table 2, ours / published; each cell's verdict, against the band of its inputs' printed precision and stated scatter, is in the checks below and in the outcome's Table 2".into(),
        header: t2_header,
        rows: t2_rows,
        shown_rows: 0,
    })
}

/// The base displacements beyond the bearing's capacity (design and
/// earthquake, mm), every run's base displacement against the capacity
/// (the table the outcome states the study's regime from), and the solver
/// statistics of the isolated runs.
fn capacity_flags_and_stats(
    inputs: &Inputs,
    res: &Results,
    chosen: &StudyReadings,
    method: dynamics::Method,
) -> (Vec<String>, Table, Table) {
    let designs = &inputs.study().design;
    let cap = inputs.bearing().si.bearing.capacity_m;
    let di = res.dampings.iter().position(|d| *d == chosen.damping).expect("computed");
    let mut flags = Vec::new();
    let mut stats_rows = Vec::new();
    let mut capacity_rows = Vec::new();
    for (ri, rec) in inputs.study().record.iter().enumerate() {
        for (k, eq) in rec.earthquakes.iter().enumerate() {
            let factor = if k == 0 { 1.0 } else { chosen.compression_factor };
            let vi = res
                .variants
                .iter()
                .position(|v| v.record == ri && v.component == chosen.components[ri] - 1 && v.factor == factor)
                .expect("computed");
            for (d, design) in designs.iter().enumerate() {
                let p = &res.isolated[d][di][vi];
                let ub = p.base_displacement_m;
                if ub > cap {
                    flags.push(format!("{} eq {eq}: {:.0} mm", design.key, ub * 1e3));
                }
                capacity_rows.push(vec![
                    design.key.clone(),
                    eq.to_string(),
                    format!("{:.0}", ub * 1e3),
                    format!("{:.2}", ub / cap),
                ]);
                stats_rows.push(super::common::solver_stats_row(
                    &format!("{} eq {eq}", design.key),
                    super::common::method_name(method),
                    &p.stats.unwrap_or_default(),
                    None,
                ));
            }
        }
    }
    let stats = super::common::stats_table(
        "table2-solver-stats",
        "Solver statistics of the 18 isolated runs behind Table 2 (chosen readings); the energy balance is not tracked by the peak study",
        stats_rows,
    );
    let capacity = Table {
        name: CAPACITY_TABLE.into(),
        caption: format!(
            "The peak base displacement of each isolated run (chosen readings) against the bearing's capacity of {:.0} mm ([bearing] capacity): the model has no stops, so a run past 1 describes a bearing with more travel than the laboratory's",
            cap * 1e3
        ),
        header: ["design", "earthquake", "u_b (mm)", "u_b / capacity"].map(String::from).to_vec(),
        rows: capacity_rows,
        shown_rows: 0,
    };
    (flags, capacity, stats)
}

/// The name of the table of base displacements against the capacity.
pub const CAPACITY_TABLE: &str = "table2-capacity";

/// Response spectra of the six inputs, with the fixed-base first period
/// and an isolated period marked.
fn spectra_figure(inputs: &Inputs, chosen: &StudyReadings) -> Figure {
    // 300 periods over two decades: 1.6 % apart, so that the expanded
    // records' narrow peaks below 0.1 s are drawn as curves, not corners.
    let periods: Vec<f64> = (0..300).map(|i| 0.02 * (100.0f64).powf(i as f64 / 299.0)).collect();
    let mut spectra = Vec::new();
    for (ri, rec) in inputs.study().record.iter().enumerate() {
        let r = &inputs.records()[ri][chosen.components[ri] - 1];
        for (k, eq) in rec.earthquakes.iter().enumerate() {
            let rr = if k == 0 { r.clone() } else { r.compressed(chosen.compression_factor) };
            let sp = motion::response_spectrum(&rr, &periods, 0.05);
            // A record and its expanded version share a colour.
            let version =
                if k == 0 { "as recorded".to_string() } else { format!("expanded x{}", chosen.compression_factor) };
            spectra.push(Series {
                label: format!("earthquake {eq}: {}, {version}", rec.name),
                origin: Origin::Numerical,
                style: if k == 0 { Style::Line } else { Style::Dashed },
                color: Some(ri % 6),
                points: sp.iter().map(|p| (p.period_s, p.psa_m_s2 / G)).collect(),
                ..Default::default()
            });
        }
    }
    let t1 = 1.0 / inputs.model().modes[0].frequency_hz;
    let peak = spectra.iter().flat_map(|s| s.points.iter().map(|p| p.1)).fold(0.0f64, f64::max);
    spectra.push(Series {
        label: format!("fixed-base T1 = {t1:.3} s"),
        origin: Origin::Numerical,
        style: Style::Segments,
        color: Some(6),
        points: vec![(t1, 0.0), (t1, peak)],
        ..Default::default()
    });
    let theta_rad = inputs.study().si.designs.first().map_or(5f64.to_radians(), |d| d.theta_rad);
    let t_iso = 4.0 * (2.0 * 0.02 / (G * bearing::plateau_g(theta_rad))).sqrt();
    spectra.push(Series {
        label: format!("isolated, theta {:.0} deg, 20 mm: T = {t_iso:.2} s", theta_rad.to_degrees()),
        origin: Origin::Numerical,
        style: Style::Dashed,
        color: Some(6),
        points: vec![(t_iso, 0.0), (t_iso, peak)],
        ..Default::default()
    });
    Figure {
        name: "table2-input-spectra".into(),
        title: "Inputs of the study: 5 %-damped pseudo-acceleration spectra".into(),
        x_label: "period (s)".into(),
        y_label: "pseudo-acceleration (g)".into(),
        series: spectra,
        ..Default::default()
    }
}

/// The ledger values: the cells and the text's claims. Our aggregate
/// score (rms of ln) is our measure, in the section's text, not a number
/// of the paper's.
fn ledger_values(inputs: &Inputs, ours: &BTreeMap<String, f64>) -> Vec<ledger::Reproduced> {
    let mut rep: Vec<ledger::Reproduced> =
        ours.iter().map(|(id, v)| reproduced(id.clone(), *v, SECTION, CODE)).collect();
    let n_eq: usize = inputs.study().record.iter().map(|r| r.earthquakes.len()).sum();
    for (id, v, what) in study::paper_study::Claims::of(ours, inputs.model().storeys(), n_eq).by_id() {
        rep.push(reproduced(id, v, SECTION, &format!("study::paper_study::Claims: {what}")));
    }
    rep
}

/// The section's opening paragraphs: the study, how its readings were
/// chosen, the capacity flags and the isolated period of the spectra.
fn study_paragraphs(
    inputs: &Inputs,
    chosen: &StudyReadings,
    chosen_score: f64,
    scored: &[(f64, StudyReadings)],
    flags: &[String],
    method: dynamics::Method,
) -> anyhow::Result<Vec<String>> {
    let designs = &inputs.study().design;
    let rank = scored.iter().position(|(_, r)| r == chosen).map_or(0, |p| p + 1);
    let cap = inputs.bearing().si.bearing.capacity_m;
    let mut paragraphs = vec![
        format!(
            "The frame of Table 1 fixed at its base ({}) and on roller bearings (solved {}, sampled at the record's step), under six inputs: three recorded horizontal components and the same records with the time step reduced ('expanded spectra'). Each cell is the peak response of the building on bearings divided by that of the fixed-base building. The bearing designs: {}. The bearings carry m_t = {:.3} kg with the friction model of data/bearing.toml.",
            if let dynamics::Method::Ode23tb(_) = method {
                "solved by the same integrator"
            } else {
                "exact first-order-hold solution at the record's step"
            },
            method,
            designs
                .iter()
                .map(|d| format!("{} (mu_r {}, sliding force {} N)", d.label, d.mu_r.value, d.sliding_force.value))
                .collect::<Vec<_>>()
                .join("; "),
            inputs.design_bearings()?.first().map_or(0.0, |d| d.2.carried_mass_kg)
        ),
        format!(
            "What the paper leaves open is resolved by scoring every combination of readings ({} in all) by the rms of ln(ours / published) over all 162 cells; one combination is chosen for all cells, never cell by cell. The chosen readings ({}) score {:.3} and rank {} of {}; the best combination scores {:.3} ({}).",
            scored.len(),
            label(chosen),
            chosen_score,
            rank,
            scored.len(),
            scored[0].0,
            label(&scored[0].1)
        ),
    ];
    paragraphs.push(if flags.is_empty() {
        format!("No base displacement exceeds the bearing's {:.0} mm capacity.", cap * 1e3)
    } else {
        format!("Base displacements beyond the bearing's {:.0} mm capacity (flagged): {}.", cap * 1e3, flags.join(", "))
    });
    paragraphs.push(format!(
        "The isolated period marked on the spectra is that of a roller on a {:.0}-degree slope oscillating with 20 mm amplitude, T = 4 sqrt(2 A / (g 0.5 sin theta)); the bearing has no fixed period.",
        designs.first().map_or(5.0, |d| d.theta.value)
    ));
    Ok(paragraphs)
}

/// How the friction laws' Sng are regularised (data/bearing.toml
/// `readings.friction` and `readings.sliding_friction`): Eq. (5)'s pre-slip
/// y for both frictions, the velocity threshold (d read as d / 1 s) for the
/// sliding device only, or for both.  Each pair is scored with every
/// combination of the study readings, so that the chosen pair and study
/// readings are the best of the joint space; only the runs a pair changes
/// are repeated.
fn friction_law_readings(
    inputs: &Inputs,
    res: &Results,
    chosen: &StudyReadings,
    method: dynamics::Method,
) -> anyhow::Result<(Table, String)> {
    use bearing::FrictionModel::{PreSlip, VelocityThreshold};
    let readings = &inputs.bearing().readings;
    let chosen_pair = (readings.friction, readings.sliding_friction);
    let designs = inputs.design_bearings()?;
    let device_keys: Vec<&str> = designs.iter().filter(|d| d.2.sliding_force_n > 0.0).map(|d| d.0.as_str()).collect();
    // Under the emulated ode23tb the pairs are scored at the chosen damping
    // (its runs cost some ten exact ones); exactly, under both.
    let one_damping = res.dampings.len() == 1;
    let combos: Vec<StudyReadings> = all_combinations(chosen, inputs.study().record.len())
        .into_iter()
        .filter(|r| !one_damping || r.damping == chosen.damping)
        .collect();
    let res = &if one_damping { res.only_damping(chosen.damping) } else { res.clone() };
    let scores = [(PreSlip, PreSlip), (PreSlip, VelocityThreshold), (VelocityThreshold, VelocityThreshold)]
        .into_iter()
        .map(|pair| score_friction_pair(inputs, res, chosen, pair, &device_keys, &combos, method))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let best = scores.iter().min_by(|a, b| a.best_score.total_cmp(&b.best_score)).expect("three pairs");
    anyhow::ensure!(
        best.pair == chosen_pair && best.best_readings == *chosen,
        "the best of the joint space is rollers `{}`, device `{}` with `{}` ({:.4}), not {}'s `{}`, `{}` with {}'s readings: update the readings",
        kebab(&best.pair.0),
        kebab(&best.pair.1),
        label(&best.best_readings),
        best.best_score,
        inputs.shown("bearing.toml"),
        kebab(&chosen_pair.0),
        kebab(&chosen_pair.1),
        inputs.shown("study.toml"),
    );
    let keys = device_keys.join(", ");
    let describe = |s: &FrictionScore| {
        format!(
            "rollers {} with a {} device: {:.3} at the chosen study readings ({keys} {:.3}, the other designs {:.3}), {:.3} at its own best",
            kebab(&s.pair.0),
            kebab(&s.pair.1),
            s.all,
            s.device,
            s.others,
            s.best_score
        )
    };
    let note = format!(
        "How the friction laws' Sng are regularised (Eqs. 3-5): the paper gives one d and one auxiliary y, and does not say whether its sliding device shares them. The three readings, each with all {} combinations of the study readings (table below): {}. Chosen: the best of the joint space, rollers {} with a {} device and the study readings above. With it the device's accelerations and shears come out {:.2} times the published on average.",
        combos.len(),
        scores.iter().map(describe).collect::<Vec<_>>().join("; "),
        kebab(&chosen_pair.0),
        kebab(&chosen_pair.1),
        scores.iter().find(|s| s.pair == chosen_pair).map_or(f64::NAN, |s| s.gmean)
    );
    Ok((friction_table(&scores, chosen_pair, &keys, combos.len()), note))
}

/// A pair of friction laws (rolling, sliding) scored on Table 2.
struct FrictionScore {
    pair: (bearing::FrictionModel, bearing::FrictionModel),
    /// rms ln over all cells, the device's, the other designs', at the
    /// chosen study readings.
    all: f64,
    device: f64,
    others: f64,
    /// Geometric mean of ours / published over the device's accelerations
    /// and shears.
    gmean: f64,
    /// The best study readings with this pair, and their score.
    best_score: f64,
    best_readings: StudyReadings,
}

/// The study rerun with the friction laws `pair` (only the runs they
/// change), scored at the chosen readings and at its own best of `combos`.
fn score_friction_pair(
    inputs: &Inputs,
    res: &Results,
    chosen: &StudyReadings,
    pair: (bearing::FrictionModel, bearing::FrictionModel),
    device_keys: &[&str],
    combos: &[StudyReadings],
    method: dynamics::Method,
) -> anyhow::Result<FrictionScore> {
    let bearings: Vec<BearingParams> = inputs.design_bearings()?.into_iter().map(|d| d.2).collect();
    let published = |id: &str| inputs.ledger().get(id).map_or(f64::NAN, |e| e.published);
    let on_device = |id: &str| device_keys.iter().any(|k| id.starts_with(&format!("table2/{k}/")));
    let alt = study::paper_study::with_friction(inputs.model(), &bearings, inputs.records(), res, pair, method)?;
    let c = cells(inputs, &alt, chosen);
    let lns: Vec<f64> = c
        .iter()
        .filter(|(id, _)| on_device(id) && !id.ends_with("/ub"))
        .map(|(id, v)| (v / published(id)).ln())
        .collect();
    // The best study readings with this pair (ties broken by label, as the main ranking does).
    let (best_score, best_readings) = scores(inputs, &alt, combos)
        .into_iter()
        .zip(combos)
        .min_by(|a, b| a.0.total_cmp(&b.0).then_with(|| label(a.1).cmp(&label(b.1))))
        .expect("at least one combination");
    Ok(FrictionScore {
        pair,
        all: rms_log(inputs, &c, &|_| true),
        device: rms_log(inputs, &c, &on_device),
        others: rms_log(inputs, &c, &|id| !on_device(id)),
        gmean: (lns.iter().sum::<f64>() / lns.len().max(1) as f64).exp(),
        best_score,
        best_readings: best_readings.clone(),
    })
}

/// The friction readings' table; `keys` names the designs with a device.
fn friction_table(
    scores: &[FrictionScore],
    chosen_pair: (bearing::FrictionModel, bearing::FrictionModel),
    keys: &str,
    combos: usize,
) -> Table {
    let rows = scores
        .iter()
        .map(|s| {
            vec![
                kebab(&s.pair.0),
                kebab(&s.pair.1),
                if s.pair == chosen_pair { "chosen".into() } else { String::new() },
                format!("{:.3}", s.all),
                format!("{:.3}", s.device),
                format!("{:.3}", s.others),
                format!("{:.2}", s.gmean),
                format!("{:.3}", s.best_score),
                label(&s.best_readings),
            ]
        })
        .collect();
    Table {
        name: "table2-friction-readings".into(),
        caption: format!(
            "Readings of the friction laws' Sng (Eqs. 3-5), scored by the rms of ln(ours / published) over Table 2 at the chosen study readings, and with the study readings that suit each best ({combos} combinations each); 'ours / published': the geometric mean over the accelerations and shears of {keys}"
        ),
        header: [
            "rolling friction's Sng",
            "sliding device's Sng",
            "",
            "rms ln, all 162 cells",
            &format!("rms ln, {keys}"),
            "rms ln, the other designs",
            "ours / published, accelerations and shears of the device",
            "rms ln with its best study readings",
            "its best study readings",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        rows,
        shown_rows: 0,
    }
}

/// The six inputs of the chosen column (earthquake number, motion).
fn chosen_motions<'a>(inputs: &'a Inputs, chosen: &StudyReadings) -> Vec<(usize, study::sweep::Motion<'a>)> {
    let records = inputs.records();
    study::paper_study::chosen_variants(inputs.study(), chosen)
        .into_iter()
        .map(|(eq, v)| (eq, study::paper_study::motion_of(records, &v)))
        .collect()
}

/// The first design's bearing.
fn first_design(inputs: &Inputs) -> anyhow::Result<BearingParams> {
    let designs = inputs.design_bearings()?;
    Ok(designs.first().ok_or_else(|| anyhow::anyhow!("{} names no design", inputs.shown("study.toml")))?.2)
}

/// The first design's six runs solved exactly (the table's method) and by
/// TR-BDF2 at rtol, rtol / 100 and rtol / 10^4 (a table), and how far each
/// TR-BDF2 level is from the exact peaks (a paragraph): the base
/// displacement settles, but the superstructure's peaks follow the timing
/// of the bearing's stick-slip transitions, which any integration error
/// shifts.
fn tolerance_sensitivity(inputs: &Inputs, chosen: &StudyReadings) -> anyhow::Result<(Table, String)> {
    let tol = inputs.study_tolerances();
    let levels = [1.0, 100.0, 10_000.0];
    let s0 = inputs.model().on_bearings(first_design(inputs)?, chosen.damping, Discretisation::Levels)?;
    let runs = chosen_motions(inputs, chosen);
    let motions: Vec<_> = runs.iter().map(|r| r.1).collect();
    let jobs: Vec<study::Job> =
        motions.iter().map(|(dt, a)| study::Job { structure: &s0, dt_s: *dt, accel_m_s2: a }).collect();
    let exact: Vec<study::Peaks> = study::run_all(&jobs, dynamics::Method::Exact, dynamics::Progress::NONE)
        .into_iter()
        .collect::<Result<_, _>>()?;
    let ladder = study::sweep::tolerance_ladder(&s0, &motions, &tol, &levels)?;
    // Each TR-BDF2 level against the exact peaks.
    let off: Vec<[f64; 3]> = ladder
        .iter()
        .map(|level| study::sweep::largest_changes(&[exact.clone(), level.clone()], chosen.shear)[0])
        .collect();
    let mut rows = Vec::new();
    for (j, (eq, _)) in runs.iter().enumerate() {
        let named = std::iter::once(("exact".to_string(), &exact[j]))
            .chain(levels.iter().zip(&ladder).map(|(l, level)| (format!("TR-BDF2 {:.0e}", tol.rtol / l), &level[j])));
        for (method, p) in named {
            let mut row = vec![eq.to_string(), method, format!("{:.5}", p.base_displacement_m)];
            row.extend(p.floor_acceleration_m_s2.iter().map(|a| format!("{a:.4}")));
            row.extend(study::sweep::storey_shears(p, chosen.shear).iter().map(|v| format!("{v:.4}")));
            rows.push(row);
        }
    }
    let floors = inputs.model().storeys();
    let mut header = vec!["earthquake".to_string(), "solved".into(), "u_b (m)".into()];
    header.extend((1..=floors).map(|f| format!("a{f} (m/s^2)")));
    header.extend((1..=floors).map(|f| format!("Q{f} (N)")));
    let table = Table {
        name: "table2-tolerance-sensitivity".into(),
        caption: format!(
            "Peaks of the first design's six runs solved exactly and by TR-BDF2 at three tolerances (atol scaled alike; storey shear: the chosen {} reading)",
            kebab(&chosen.shear)
        ),
        header,
        rows,
        shown_rows: 0,
    };
    let pct = |x: f64| if x < 1e-4 { "less than 0.01 %".to_string() } else { format!("{:.2} %", 100.0 * x) };
    let per_level: Vec<String> = levels
        .iter()
        .zip(&off)
        .map(|(l, o)| format!("at rtol {:.0e} by up to {}, {} and {}", tol.rtol / l, pct(o[0]), pct(o[1]), pct(o[2])))
        .collect();
    let note = format!(
        "Solver: Table 2's isolated runs are solved exactly (event-driven: the equations are linear between switching events of the bearing laws, so each region advances by a matrix exponential and each event is located to round-off; crate `ode`, module `piecewise`). The first design's six runs by TR-BDF2 instead (table below) differ from the exact peaks (base displacement, floor accelerations, storey shears) {}. The superstructure's peaks follow the timing of the bearing's stick-slip transitions, which an integration error shifts; the base displacement barely moves.",
        per_level.join("; ")
    );
    Ok((table, note))
}
