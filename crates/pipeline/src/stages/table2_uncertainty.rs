//! How much of Table 2 is inside the uncertainty of its inputs: the
//! parameters of data/uncertainty.toml propagated through the fixed-base
//! model and the whole Table 2 (`uncertainty::paper_model`), as two sets (the
//! continuous parameters alone, and with the readings drawn among their
//! alternatives); percentile bands against the published cells, the share
//! of samples in which each claim of the paper holds, rank-regression
//! sensitivities, and the convergence of the bands with the sample count.

use std::collections::BTreeMap;

use report::{Figure, FigureRef, Origin, Section, Series, Style, Table};
use uncertainty::paper_model::StudyPropagation;
use uncertainty::sensitivity::srrc;
use uncertainty::{Band, Run, Set, Shard, Spec};

use super::common::{ROW_TYPES, StageOutput, cell_ids, group_of, group_series};
use crate::Inputs;

const SECTION: &str = "uncertainty";
fn fmt(v: f64) -> String {
    report::fmt_sig(v, 3)
}

/// Table 2 under the uncertainty of its inputs: bands, claim shares,
/// sensitivities and convergence.
/// Table 2 under the uncertainty of its inputs: bands, claim shares,
/// sensitivities and convergence.
pub fn run(inputs: &Inputs) -> anyhow::Result<StageOutput> {
    let text = inputs.read_text(crate::UNCERTAINTY_FILE)?;
    let origin = inputs.shown(crate::UNCERTAINTY_FILE);
    let prop = inputs.propagation((&origin, &text));
    let spec = prop.spec(Set::All)?;
    let e_note = e_spread_check(inputs, &spec, &prop, &origin)?;
    let report = |done: usize, total: usize| inputs.report_progress(done, total);
    let runs =
        [Set::Parameters, Set::All].map(|set| prop.run(set, None, Shard::WHOLE, dynamics::Progress::to(&report)));
    let [params_run, all_run] = runs;
    let (params_run, all_run) = (params_run?, all_run?);
    let nominal = nominal_matches_table2(inputs, &spec, &prop)?;
    let cells = compare_cells(inputs, &nominal, &params_run, &all_run);
    let (sens_table, sens_fig) = sensitivity(&all_run, &spec, inputs);
    let (conv_fig, conv_note) = convergence(&[&params_run, &all_run]);
    let name = |v: serde_json::Value| v.as_str().unwrap_or("?").to_string();
    let study = inputs.study();
    let solver = name(serde_json::to_value(study.solver.method)?);
    let integrator = name(serde_json::to_value(study.readings.integrator)?);
    let mut paragraphs = paragraphs(&spec, &cells, params_run.cases.len(), all_run.cases.len(), (&solver, &integrator));
    paragraphs.extend([e_note, conv_note, format!("Number of samples: {}", spec.sampling.reason)]);
    let section = Section {
        anchor: SECTION.into(),
        beyond_paper: true,
        title: "Table 2 under the uncertainty of its inputs".into(),
        status: format!(
            "{} of {} published cells inside the band of the continuous parameters, {} inside the band of all",
            cells.inside[0],
            cells.rows.len(),
            cells.inside[1]
        ),
        paragraphs,
        figures: vec![
            FigureRef { folded: false, figure: bands_figure(inputs, &params_run, &all_run), caption: "Table 2 with our bands: for each design (one panel each), the 54 cells grouped by earthquake (the x-axis) and, within each, u_b, acc1-4, shear1-4 from left to right; the grey dashed pair is our 5-95 % band over all parameters, the blue pair that of the continuous parameters alone (each cell's tolerance), the red dots the published cells. What to see: the bands follow the published pattern across the earthquakes; a red dot outside the blue pair, beyond the printed rounding of 0.005, is a failing check; the readings widen the bands most under Northridge (earthquakes 5 and 6) and for the sliding device's shears; a dot outside even the grey pair is a difference no input uncertainty we know of explains (listed in the text above).".into() },
            FigureRef { folded: false, figure: sens_fig, caption: "Which input drives which group of cells: standardised rank regression coefficients of the geometric mean of each group (design x row type) on each input, over the samples of all parameters; a coefficient within two standard errors of 0 is not drawn, and an input with none beyond is left out (all are in the table). What to see: the readings that define a cell dominate where they apply (the u_b divisor for u_b, the shear reading for the shears, the Northridge component everywhere for theta = 5 deg); the theta = 2 deg groups respond to the frame's own parameters (E, zeta_1, m_b), the ill-conditioning of these peaks; the bearing's fitted mu_r and d matter little within their spreads.".into() },
            FigureRef { folded: false, figure: conv_fig, caption: "Convergence: the mean width of the 5-95 % bands (relative to the median) over the 162 cells, from the first 4, 8, 16, ... samples of each run (each prefix of 2^m points is itself stratified). What to see: how much the widths still change between the last two counts (written in the text above); a larger count is what the sharded workflow is for.".into() },
        ],
        tables: vec![
            groups_table(&cells),
            cells_table(&cells, params_run.cases.len(), all_run.cases.len()),
            claims_table(inputs, &params_run, &all_run)?,
            table1_table(inputs, &params_run, &all_run),
            sens_table,
            parameters_table(&spec),
        ],
        check_prefixes: vec![],
    };
    let bands = ledger_bands(inputs, &params_run, &all_run);
    Ok(StageOutput { bands, sections: vec![section], reproduced: Vec::new() })
}

/// The bands the ledger judges Table 1's numerical columns and Table 2's
/// cells by: the continuous parameters' (printed precision and stated
/// scatter), with the band of all (the readings drawn too) as the measured
/// cause when only that one reaches the published value.
fn ledger_bands(inputs: &Inputs, params_run: &Run, all_run: &Run) -> Vec<ledger::Band> {
    let ledger = inputs.ledger();
    let banded = |id: &str| {
        ledger.get(id).and_then(|e| e.tolerance.as_ref()).is_some_and(|t| t.basis == ledger::Basis::PropagatedBand)
    };
    let over = format!(
        "{} samples of the continuous parameters of {}",
        params_run.cases.len(),
        inputs.shown(crate::UNCERTAINTY_FILE)
    );
    params_run
        .outputs
        .iter()
        .filter(|id| banded(id))
        .filter_map(|id| {
            let bp = Band::of(&params_run.output(id, params_run.cases.len())?);
            let ba = all_run.output(id, all_run.cases.len()).map(|v| Band::of(&v));
            Some(ledger::Band {
                id: id.clone(),
                p05: bp.p05,
                p95: bp.p95,
                over: over.clone(),
                with_readings: ba.map(|b| [b.p05, b.p95]),
            })
        })
        .collect()
}

/// The published cells against our deterministic run and our two bands.
struct CellComparison {
    /// Per cell: inside the parameters' band, and its table row; outside first.
    rows: Vec<(bool, Vec<String>)>,
    /// Per (design, row type): cells, inside the parameters' band, inside
    /// the band of all.
    counts: BTreeMap<(String, &'static str), [usize; 3]>,
    /// Published cells inside the parameters' band and inside the band of all.
    inside: [usize; 2],
    /// Cells outside the parameters' band but inside the band of all.
    reached_by_readings: usize,
    /// Cells outside even the band of all.
    outside_all: Vec<String>,
}

/// Table 2 prints its ratios to 0.01: a published cell stands for any
/// value within half that of it (the ledger's `abs` of these entries).
const PRINTED_HALF_DIGIT: f64 = 0.005;

/// Whether the printed value, give or take its rounding, meets the band.
fn meets(b: &Band, published: f64) -> bool {
    published + PRINTED_HALF_DIGIT >= b.p05 && published - PRINTED_HALF_DIGIT <= b.p95
}

/// Each published cell against `nominal` (our deterministic cells) and the
/// 5-95 % bands of the two runs: the parameters' band is the ledger's
/// tolerance of the cell, the band of all the measured cause of a miss.
fn compare_cells(inputs: &Inputs, nominal: &BTreeMap<String, f64>, params_run: &Run, all_run: &Run) -> CellComparison {
    let ledger = inputs.ledger();
    let bands = |run: &Run, id: &str| run.output(id, run.cases.len()).map(|v| Band::of(&v));
    let mut c = CellComparison {
        rows: Vec::new(),
        counts: BTreeMap::new(),
        inside: [0; 2],
        reached_by_readings: 0,
        outside_all: Vec::new(),
    };
    for id in cell_ids(params_run) {
        let Some(e) = ledger.get(id) else { continue };
        let (Some(bp), Some(ba)) = (bands(params_run, id), bands(all_run, id)) else { continue };
        let ours = nominal[id];
        let (ip, ia) = (meets(&bp, e.published), meets(&ba, e.published));
        c.inside[0] += usize::from(ip);
        c.inside[1] += usize::from(ia);
        c.reached_by_readings += usize::from(!ip && ia);
        if !ia {
            c.outside_all.push(id.to_string());
        }
        if let Some((design, kind)) = group_of(id) {
            let g = c.counts.entry((design.to_string(), kind)).or_default();
            g[0] += 1;
            g[1] += usize::from(ip);
            g[2] += usize::from(ia);
        }
        let yes = |b: bool| if b { "yes" } else { "no" }.to_string();
        c.rows.push((
            ip,
            vec![
                id.to_string(),
                format!("{}", e.published),
                format!("{ours:.3}"),
                format!("{:.3} [{:.3}, {:.3}]", bp.median, bp.p05, bp.p95),
                yes(ip),
                format!("{:.3} [{:.3}, {:.3}]", ba.median, ba.p05, ba.p95),
                yes(ia),
            ],
        ));
    }
    // The cells outside the band first: they are the failing checks.
    c.rows.sort_by_key(|(ok, _)| *ok);
    c
}

/// Every cell against the bands of the `n` and `n_all` samples.
fn cells_table(c: &CellComparison, n: usize, n_all: usize) -> Table {
    let n_cells = c.rows.len();
    Table {
        name: "uncertainty-table2-cells".into(),
        caption: format!(
            "Table 2 cells: published, ours (the deterministic run), the median and 5-95 % band over {n} samples of the continuous parameters (the check: the published value, give or take 0.005, inside it) and over {n_all} samples of all parameters (readings drawn too); the cells outside the first band first (all {n_cells} in the data file)"
        ),
        header: [
            "cell",
            "published",
            "ours",
            "parameters: median [5 %, 95 %]",
            "published inside (the check)",
            "all, readings too: median [5 %, 95 %]",
            "published inside",
        ]
        .map(String::from)
        .to_vec(),
        rows: c.rows.iter().map(|(_, r)| r.clone()).collect(),
        shown_rows: 24,
    }
}

/// Per design and row type, the cells inside each band.
fn groups_table(c: &CellComparison) -> Table {
    Table {
        name: "uncertainty-groups".into(),
        caption: "Per design and row type: cells, and cells whose published value (give or take 0.005) lies inside our 5-95 % band of the continuous parameters (the check) and of all parameters".into(),
        header: ["design", "row type", "cells", "inside the parameters' band (pass)", "inside the band of all"]
            .map(String::from)
            .to_vec(),
        rows: c.counts
            .iter()
            .map(|((d, k), g)| vec![d.clone(), k.to_string(), g[0].to_string(), g[1].to_string(), g[2].to_string()])
            .collect(),
        shown_rows: 0,
    }
}

/// What was sampled and how, and what the bands say of the cells.
/// `solved`: how the bands' runs are solved and the chosen integrator
/// reading the checks' values come from, as the files name them.
fn paragraphs(spec: &Spec, c: &CellComparison, n: usize, n_all: usize, solved: (&str, &str)) -> Vec<String> {
    let (solver, integrator) = solved;
    let (inside, n_cells) = (c.inside, c.rows.len());
    // A 5-95 % band leaves a tenth of the values of a model that is the
    // paper's own outside it by chance: the count to compare against.
    let by_chance = (n_cells as f64 * 0.1).round();
    vec![
        format!(
            "The inputs of data/uncertainty.toml ({} parameters: {} continuous, each with its source, and {} readings drawn among the alternatives within the stated score margin of the chosen one) are sampled by an Owen-scrambled Sobol sequence (seed {}; Burley 2020, through the `sobol_burley` crate). Each sample perturbs data/building.toml, bearing.toml and study.toml, rebuilds the frame from them and runs its fixed-base modal model and the whole Table 2 (24 runs: 6 fixed-base, 18 on bearings), in parallel; the result does not depend on the thread count or on how the samples are sharded (`cargo xtask propagate --shard K/N`, then `merge`). Two sets: the continuous parameters alone ({n} samples, the readings at the chosen ones) and all of them ({} samples).",
            spec.parameters.len(),
            spec.parameters
                .iter()
                .filter(|p| !matches!(p.distribution, uncertainty::spec::Distribution::Choice { .. }))
                .count(),
            spec.parameters
                .iter()
                .filter(|p| matches!(p.distribution, uncertainty::spec::Distribution::Choice { .. }))
                .count(),
            spec.sampling.seed,
            n_all
        ),
        format!(
            "These bands are the tolerance of Table 2's checks and of Table 1's numerical columns: a published cell passes when it lies, give or take half its last printed digit (0.005), inside our 5-95 % band of the continuous parameters, the inputs' printed precision and stated scatter. The bands are propagated through the equations solved as study.toml's [solver] asks (`{solver}`): the sample with every parameter at its file's value reproduces that deterministic Table 2 to the bit (checked on every run). The checks' reproduced values are those of the chosen integrator reading of the Table 2 section (`{integrator}`), so where the two differ a cell's band is centred on the `{solver}` solution, not on the value it stands beside; propagating under the emulated ode23tb would cost several times as much (the Performance section's quake and quake-ode23tb runs). Of the {n_cells} published cells, {} pass; a 5-95 % band would leave about {by_chance} of a model that is the paper's own outside by chance. Of the {} outside, {} lie inside the band of all parameters (the paper's unstated readings drawn among their alternatives as well): an unstated reading is their measured cause, and the check names the band.",
            inside[0],
            n_cells - inside[0],
            c.reached_by_readings,
        ),
        format!(
            "Cells outside even the band of all parameters, which no input uncertainty we know of explains (each check gives its own measured cause or says it has none): {}.",
            if c.outside_all.is_empty() { "none".to_string() } else { c.outside_all.join(", ") }
        ),
    ]
}

/// The sample with every draw at the file's value, run through the
/// propagation's own path, against the deterministic Table 2 computed as
/// the Table 2 section does: they must agree to the bit, or the bands would
/// be of another model.
fn nominal_matches_table2(
    inputs: &Inputs,
    spec: &Spec,
    prop: &StudyPropagation,
) -> anyhow::Result<BTreeMap<String, f64>> {
    let case = uncertainty::paper_model::StudyCase::new(&prop.files, prop.records).map_err(anyhow::Error::msg)?;
    let draws = spec.nominal_draws();
    let through: BTreeMap<String, f64> = case.run(spec, &draws).map_err(anyhow::Error::msg)?.into_iter().collect();
    let designs: Vec<bearing::BearingParams> = inputs.design_bearings()?.into_iter().map(|d| d.2).collect();
    let readings = &inputs.study().readings;
    let res =
        study::paper_study::compute_for(inputs.model(), &designs, inputs.records(), readings, inputs.study_method())?;
    let direct = study::paper_study::cells(inputs.study(), &res, readings);
    for (id, v) in &direct {
        anyhow::ensure!(
            through.get(id).map(|x| x.to_bits()) == Some(v.to_bits()),
            "the propagation's nominal sample gives {id} = {:?}, the deterministic Table 2 {v}: the perturbed files do not rebuild the same model",
            through.get(id)
        );
    }
    Ok(direct)
}

/// The spread of E in the uncertainty file is Table 1's spread of f1
/// carried through the model's sensitivity d ln f1 / d ln E: computed here
/// (E moved by 1 % through the file, the frame rebuilt), and the file's
/// spread must agree with it to 5 % (a model change must be carried into
/// the file). Table 1's spread is compared against, not fed into anything.
fn e_spread_check(inputs: &Inputs, spec: &Spec, prop: &StudyPropagation, origin: &str) -> anyhow::Result<String> {
    const TARGET: &str = "building:frame.elasticity_modulus";
    let Some(p) = spec.parameters.iter().find(|p| p.target == TARGET) else {
        return Ok(format!("{TARGET} is not among the uncertain parameters."));
    };
    let uncertainty::spec::Distribution::Normal { std } = p.distribution else {
        return Ok(format!("{} is not normal: its spread is not derived from Table 1's.", p.name));
    };
    let e = p.nominal.as_float().ok_or_else(|| anyhow::anyhow!("{TARGET} is not a number"))?;
    let case = uncertainty::paper_model::StudyCase::new(&prop.files, prop.records).map_err(anyhow::Error::msg)?;
    let mut draws = spec.nominal_draws();
    let i = spec.parameters.iter().position(|q| q.target == TARGET).expect("found above");
    draws[i] = uncertainty::Draw::Shift(0.01 * e);
    let (moved, _, _) = case.files(spec, &draws).map_err(anyhow::Error::msg)?;
    let f1 = |b: &model::Building| b.modes[0].frequency_hz;
    let sens = (f1(&model::Building::from_file(&moved)?) / f1(inputs.model())).ln() / 1.01f64.ln();
    let f_exp = super::common::published(inputs, "table1/mode1/f_exp")?;
    let f_sd = super::common::published(inputs, "table1/mode1/f_exp_sd")?;
    let implied = e * (f_sd / f_exp) / sens;
    anyhow::ensure!(
        (std / implied - 1.0).abs() <= 0.05,
        "{origin}: {} has std {std} {}, but Table 1's f1 spread ({f_sd} of {f_exp} Hz) through the model's d ln f1 / d ln E = {sens:.3} implies {implied:.3}: update the file",
        p.name,
        p.unit.as_deref().unwrap_or("")
    );
    Ok(format!(
        "The spread of E: the model's sensitivity d ln f1 / d ln E is {sens:.3} (E moved by 1 % in the file and the frame rebuilt); Table 1's f1 spread, {f_sd} Hz of {f_exp} Hz, then implies a standard deviation of {implied:.3} GPa, and {origin} has {std} GPa (checked to 5 % on every run)."
    ))
}

fn parameters_table(spec: &Spec) -> Table {
    use uncertainty::spec::Distribution;
    Table {
        name: "uncertainty-parameters".into(),
        caption:
            "The uncertain inputs (data/uncertainty.toml): target, distribution about the file's own value, and source"
                .into(),
        header: ["name", "target", "file's value", "distribution", "source"].map(String::from).to_vec(),
        rows: spec
            .parameters
            .iter()
            .map(|p| {
                let unit = p.unit.clone().unwrap_or_default();
                let dist = match &p.distribution {
                    Distribution::Normal { std } => format!("normal, sd {std} {unit}"),
                    Distribution::Uniform { half_width } => format!("uniform, +-{half_width} {unit}"),
                    Distribution::Choice { values } => {
                        format!("one of {}", values.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", "))
                    }
                };
                vec![p.name.clone(), p.target.clone(), p.nominal.to_string(), dist, p.source.clone()]
            })
            .collect(),
        shown_rows: 0,
    }
}

/// The share of samples in which each claim of Sections 5.2 and 6 holds,
/// "holds" judged as the ledger judges the deterministic value.
fn claims_table(inputs: &Inputs, params_run: &Run, all_run: &Run) -> anyhow::Result<Table> {
    let storeys = inputs.model().storeys();
    let n_eq: usize = inputs.study().record.iter().map(|r| r.earthquakes.len()).sum();
    let per_sample = |run: &Run| -> Vec<study::paper_study::Claims> {
        // Each cell's position among the outputs, found once for all cases.
        let cols: Vec<(&str, usize)> = run
            .outputs
            .iter()
            .enumerate()
            .filter(|(_, o)| o.starts_with("table2/"))
            .map(|(j, o)| (o.as_str(), j))
            .collect();
        run.cases
            .iter()
            .map(|c| {
                let cells: BTreeMap<String, f64> = cols.iter().map(|(id, j)| (id.to_string(), c.values[*j])).collect();
                study::paper_study::Claims::of(&cells, storeys, n_eq)
            })
            .collect()
    };
    let (cp, ca) = (per_sample(params_run), per_sample(all_run));
    let ledger = inputs.ledger();
    let mut rows = Vec::new();
    for k in 0..cp[0].by_id().len() {
        let (id, _, what) = cp[0].by_id()[k];
        let e = ledger.get(id).ok_or_else(|| anyhow::anyhow!("data/published.toml has no {id}"))?;
        let t = e.tolerance.as_ref().ok_or_else(|| anyhow::anyhow!("{id} has no tolerance"))?;
        let share = |claims: &[study::paper_study::Claims]| {
            let held = claims.iter().filter(|c| ledger::within(t, e.published, c.by_id()[k].1)).count();
            format!("{:.0} %", 100.0 * held as f64 / claims.len().max(1) as f64)
        };
        let values: Vec<f64> = ca.iter().map(|c| c.by_id()[k].1).collect();
        let b = Band::of(&values);
        rows.push(vec![
            id.to_string(),
            what.to_string(),
            format!("{}", e.published),
            share(&cp),
            share(&ca),
            format!("{} [{}, {}]", fmt(b.median), fmt(b.p05), fmt(b.p95)),
        ]);
    }
    Ok(Table {
        name: "uncertainty-claims".into(),
        caption: "The paper's claims about Table 2: the share of samples in which each holds (judged by the ledger's tolerance, as the deterministic value is), and the value's median and 5-95 % band over all parameters".into(),
        header: ["claim", "what", "published", "holds: parameters", "holds: all", "all: median [5 %, 95 %]"].map(String::from).to_vec(),
        rows,
        shown_rows: 0,
    })
}

fn table1_table(inputs: &Inputs, params_run: &Run, all_run: &Run) -> Table {
    let ledger = inputs.ledger();
    let rows = params_run
        .outputs
        .iter()
        .filter(|o| o.starts_with("table1/"))
        .filter_map(|id| {
            let e = ledger.get(id)?;
            let bp = Band::of(&params_run.output(id, params_run.cases.len())?);
            let ba = Band::of(&all_run.output(id, all_run.cases.len())?);
            let yes = |b: bool| if b { "yes" } else { "no" }.to_string();
            Some(vec![
                id.clone(),
                format!("{}", e.published),
                format!("{} [{}, {}]", fmt(bp.median), fmt(bp.p05), fmt(bp.p95)),
                yes(bp.contains(e.published)),
                format!("{} [{}, {}]", fmt(ba.median), fmt(ba.p05), fmt(ba.p95)),
                yes(ba.contains(e.published)),
            ])
        })
        .collect();
    Table {
        name: "uncertainty-table1".into(),
        caption: "Table 1's numerical columns under the same samples (the fixed-base model of each)".into(),
        header: ["value", "published", "parameters: median [5 %, 95 %]", "inside", "all: median [5 %, 95 %]", "inside"]
            .map(String::from)
            .to_vec(),
        rows,
        shown_rows: 0,
    }
}

/// Rank-regression sensitivities of each group of cells to each input:
/// the propagation's own samples give them for nothing, and their R^2 says
/// how much of each group's (rank) variance they explain. The model-free
/// Sobol indices, at N (groups + 2) Table 2s, are the `table2_sobol`
/// stage's.
///
/// Over a screen: the rank regressions, their table and their figure, which share the groups and inputs.
fn sensitivity(run: &Run, spec: &Spec, inputs: &Inputs) -> (Table, Figure) {
    let n = run.cases.len();
    let designs: Vec<String> = inputs.study().design.iter().map(|d| d.key.clone()).collect();
    let x: Vec<Vec<f64>> = (0..run.parameters.len()).map(|i| run.draws(i, n)).collect();
    let mut groups = Vec::new();
    for d in &designs {
        for (kind, _) in ROW_TYPES {
            groups.push((format!("{d} {kind}"), srrc(&x, &group_series(run, d, kind, n))));
        }
    }
    let mut header = vec!["input".to_string()];
    header.extend(groups.iter().map(|(g, _)| g.clone()));
    let mut rows: Vec<Vec<String>> = run
        .parameters
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut r = vec![p.clone()];
            r.extend(groups.iter().map(|(_, s)| {
                let c = format!("{:+.2} (+-{:.2})", s.coefficients[i], s.standard_errors[i]);
                if s.significant(i) { format!("**{c}**") } else { c }
            }));
            r
        })
        .collect();
    let mut r2 = vec!["R^2 of the rank regression".to_string()];
    r2.extend(groups.iter().map(|(_, s)| format!("{:.2}", s.r2)));
    rows.push(r2);
    let table = Table {
        name: "uncertainty-srrc".into(),
        caption: format!(
            "Standardised rank regression coefficients of each group's geometric mean (design x row type) on each input, over the {n} samples of all parameters; the last row is each regression's R^2"
        ),
        header,
        rows,
        shown_rows: 0,
    };
    // The figure: the inputs with a coefficient told apart from noise
    // somewhere, one panel per row type, one marker series per design; a
    // coefficient within two standard errors of 0 is not drawn.
    let keep: Vec<usize> =
        (0..run.parameters.len()).filter(|i| groups.iter().any(|(_, s)| s.significant(*i))).collect();
    let shapes = [Style::Markers, Style::Squares, Style::Triangles];
    let mut series = Vec::new();
    for ki in 0..ROW_TYPES.len() {
        for (di, d) in designs.iter().enumerate() {
            let s = &groups[di * ROW_TYPES.len() + ki].1;
            series.push(Series {
                label: if ki == 0 { d.clone() } else { format!("{d}, {}", ROW_TYPES[ki].0) },
                legend_hidden: ki > 0,
                style: shapes[di % 3],
                color: Some(di),
                panel: ki,
                points: keep
                    .iter()
                    .enumerate()
                    .filter(|(_, i)| s.significant(**i))
                    .map(|(j, i)| (s.coefficients[*i], j as f64 + 1.0))
                    .collect(),
                ..Default::default()
            });
        }
        series.push(Series {
            label: format!("zero, {}", ROW_TYPES[ki].0),
            legend_hidden: true,
            style: Style::Dashed,
            color: Some(6),
            panel: ki,
            points: vec![(0.0, 0.5), (0.0, keep.len() as f64 + 0.5)],
            ..Default::default()
        });
    }
    let figure = Figure {
        name: "uncertainty-sensitivity".into(),
        title: "Sensitivity of the groups of Table 2 cells to the inputs".into(),
        x_label: "standardised rank regression coefficient (-1 to 1)".into(),
        y_label: "u_b".into(),
        panel_y_labels: vec!["accelerations".into(), "shears".into()],
        series,
        y_categories: keep.iter().map(|i| spec.parameters[*i].name.clone()).collect(),
        ..Default::default()
    };
    (table, figure)
}

/// Mean relative band width over the Table 2 cells from growing prefixes
/// of each run (prefixes of 2^m Sobol points are balanced designs).
fn convergence(runs: &[&Run; 2]) -> (Figure, String) {
    let names = ["continuous parameters", "all parameters"];
    let mut series = Vec::new();
    let mut notes = Vec::new();
    for (run, name) in runs.iter().zip(names) {
        let ids = cell_ids(run);
        let mut points = Vec::new();
        let mut m = 4;
        while m <= run.cases.len() {
            let w = ids
                .iter()
                .filter_map(|id| run.output(id, m))
                .map(|v| {
                    let b = Band::of(&v);
                    b.width() / b.median.abs().max(1e-12)
                })
                .sum::<f64>()
                / ids.len().max(1) as f64;
            points.push((m as f64, w));
            m *= 2;
        }
        if points.len() >= 2 {
            let (a, b) = (points[points.len() - 2], points[points.len() - 1]);
            notes.push(format!(
                "{name}: {:.1} % of the median at {} samples, {:.1} % at {} ({:+.0} % of the width)",
                100.0 * a.1,
                a.0,
                100.0 * b.1,
                b.0,
                100.0 * (b.1 / a.1 - 1.0)
            ));
        }
        series.push(Series { label: name.into(), style: Style::LineWithMarkers, points, ..Default::default() });
    }
    let figure = Figure {
        name: "uncertainty-convergence".into(),
        title: "Convergence of the 5-95 % band widths with the number of samples".into(),
        x_label: "samples".into(),
        y_label: "mean band width / median (-)".into(),
        series,
        log_x: true,
        ..Default::default()
    };
    (
        figure,
        format!("Mean width of the 5-95 % bands over the 162 cells, relative to the median: {}.", notes.join("; ")),
    )
}

/// Over a screen: one figure's series per design panel (bands, rules, published points), built in the order drawn.
fn bands_figure(inputs: &Inputs, params_run: &Run, all_run: &Run) -> Figure {
    let ledger = inputs.ledger();
    let designs = &inputs.study().design;
    let mut series = Vec::new();
    let mut labels = Vec::new();
    for (di, d) in designs.iter().enumerate() {
        let prefix = format!("table2/{}/", d.key);
        let mut ids: Vec<&str> = cell_ids(params_run).into_iter().filter(|id| id.starts_with(&prefix)).collect();
        // Earthquake-major, then the row order of the paper.
        let names = study::response_names(inputs.model().storeys());
        let key = |id: &str| {
            let mut p = id.rsplit('/');
            let row = p.next().unwrap_or("");
            let eq = p.next().unwrap_or("").trim_start_matches("eq").parse::<usize>().unwrap_or(0);
            (eq, names.iter().position(|n| n == row).unwrap_or(0))
        };
        ids.sort_by_key(|id| key(id));
        let earthquakes = ids.iter().filter(|id| id.ends_with("/ub")).count().max(1);
        let rows = (ids.len() / earthquakes).max(1);
        // The x-axis is the earthquake: its cells spread over (e - 0.4, e +
        // 0.4) in the paper's row order, so that the ticks name them.
        let cell_unit = 0.8 / rows as f64;
        let x_of = |j: usize| (j / rows + 1) as f64 + ((j % rows) as f64 - (rows as f64 - 1.0) / 2.0) * cell_unit;
        // Each cell's band as a vertical segment (cells are discrete: a line
        // would join them), the two runs side by side about the cell.
        let bars = |run: &Run, dx: f64| -> Vec<(f64, f64)> {
            ids.iter()
                .enumerate()
                .filter_map(|(j, id)| run.output(id, run.cases.len()).map(|v| (x_of(j) + dx * cell_unit, Band::of(&v))))
                .flat_map(|(x, b)| [(x, b.p05), (x, b.p95)])
                .collect()
        };
        let first = di == 0;
        // Named in every panel (the CSV and the interactive figure); in the
        // SVG's legend once.
        let label = |s: &str| if first { s.to_string() } else { format!("{s}, {}", d.label) };
        for (run, name, color, dx) in
            [(all_run, "all parameters", 3, -0.18), (params_run, "continuous parameters", 0, 0.18)]
        {
            series.push(Series {
                label: label(&format!("5-95 %, {name}")),
                legend_hidden: !first,
                style: Style::Segments,
                color: Some(color),
                panel: di,
                points: bars(run, dx),
                ..Default::default()
            });
        }
        // A grey rule between earthquakes (each has one u_b, then the
        // accelerations and shears of every floor).
        let band_values: Vec<f64> = series
            .iter()
            .filter(|s| s.panel == di)
            .flat_map(|s| s.points.iter().map(|p| p.1))
            .filter(|v| *v > 0.0)
            .collect();
        let (lo, hi) = (
            band_values.iter().copied().fold(f64::INFINITY, f64::min),
            band_values.iter().copied().fold(0.0, f64::max),
        );
        if rows > 0 && lo.is_finite() {
            series.push(Series {
                label: label("between earthquakes"),
                legend_hidden: true,
                style: Style::Segments,
                color: Some(6),
                panel: di,
                points: (1..earthquakes)
                    .flat_map(|e| {
                        let x = e as f64 + 0.5;
                        [(x, lo), (x, hi)]
                    })
                    .collect(),
                ..Default::default()
            });
        }
        series.push(Series {
            label: label("published"),
            legend_hidden: !first,
            origin: Origin::Numerical,
            style: Style::Markers,
            color: Some(1),
            panel: di,
            points: ids
                .iter()
                .enumerate()
                .filter_map(|(j, id)| ledger.get(id).map(|e| (x_of(j), e.published)))
                .collect(),
            ..Default::default()
        });
        labels.push(format!("ratio, {}", d.label));
    }
    Figure {
        name: "uncertainty-table2-bands".into(),
        title: "Table 2: published cells against our 5-95 % bands".into(),
        x_label: "earthquake (its cells left to right: u_b, acc1-4, shear1-4)".into(),
        y_label: labels.first().cloned().unwrap_or_default(),
        panel_y_labels: labels.into_iter().skip(1).collect(),
        series,
        log_y: true,
        ..Default::default()
    }
}
