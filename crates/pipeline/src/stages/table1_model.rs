//! Table 1 (numerical columns) and Fig. 3 (numerical mode shapes): the
//! fixed-base frame model, the readings of its ambiguous parameters scored
//! against Table 1, the mesh study and the Rayleigh anchors.

use frame::{BaseCondition, FrameSpec, LateralMode};
use params::building_file::{RayleighReading, kebab};
use params::{BuildingFile, Readings};
use report::{Section, Table, fmt_sig};

use super::common::{StageOutput, published, reproduced};
use crate::Inputs;

const SECTION: &str = "table1";
const CODE: &str = "crates/pipeline/src/stages/table1_model.rs (frame::solve, frame::lateral_modes, frame::Rayleigh)";
const MODES: usize = 4;

/// Lateral modes of the fixed-base frame for one reading.
fn lateral(spec: &FrameSpec) -> anyhow::Result<Vec<LateralMode>> {
    let asm = spec.assemble(BaseCondition::Fixed)?;
    let modes = frame::solve(&asm)?;
    Ok(frame::lateral_modes(&asm, &modes, spec.storeys()))
}

struct Scored {
    readings: Readings,
    f_hz: Vec<f64>,
    score: f64,
}

fn score_all(b: &BuildingFile, target: &[f64]) -> anyhow::Result<Vec<Scored>> {
    let mut out = Vec::new();
    for r in b.readings.frequency_alternatives() {
        let spec = model::from_files::frame_spec(b, &r)?;
        let f: Vec<f64> = lateral(&spec)?.iter().take(MODES).map(|m| m.frequency_hz).collect();
        let score = ledger::rms_relative_error_pct(&f, target);
        out.push(Scored { readings: r, f_hz: f, score });
    }
    // Stable order: by score, ties by label, so the table is deterministic.
    out.sort_by(|a, b| a.score.total_cmp(&b.score).then_with(|| a.readings.label().cmp(&b.readings.label())));
    Ok(out)
}

fn freq_cells(f: &[f64]) -> Vec<String> {
    (0..MODES).map(|i| f.get(i).map_or("—".into(), |v| format!("{v:.2}"))).collect()
}

/// Table 1's numerical columns: the chosen model's frequencies and Rayleigh
/// damping, every reading of the frame scored, the Rayleigh anchors and the
/// mesh study.
pub fn run(inputs: &Inputs) -> anyhow::Result<StageOutput> {
    let b = &inputs.building();
    let chosen = b.readings;
    let target: Vec<f64> =
        (1..=MODES).map(|n| published(inputs, &format!("table1/mode{n}/f_num"))).collect::<anyhow::Result<_>>()?;
    let zeta_target: Vec<f64> =
        (1..=MODES).map(|n| published(inputs, &format!("table1/mode{n}/zeta_num"))).collect::<anyhow::Result<_>>()?;
    // The chosen model, its modes solved once when the inputs were loaded.
    let model = inputs.model();
    let spec = &model.spec;
    anyhow::ensure!(model.modes.len() >= MODES, "the model has only {} lateral modes", model.modes.len());
    let omegas: Vec<f64> = model.modes.iter().map(|m| m.frequency_hz * 2.0 * std::f64::consts::PI).collect();
    let rep = ledger_values(model, &omegas);
    // Readings: every combination, scored.
    let all = score_all(b, &target)?;
    let chosen_rank = all.iter().position(|s| s.readings == chosen).map_or(0, |p| p + 1);
    let (rayleigh_table, best_ray) = rayleigh_table(b, &chosen, &omegas, &zeta_target)?;
    let paragraphs = paragraphs(spec, &chosen, &all, chosen_rank, best_ray);
    let table1 = Section {
        anchor: SECTION.into(),
        beyond_paper: false,
        title: "Table 1 — modal parameters of the fixed-base building".into(),
        status: "numerical columns computed and judged against the band of their inputs; experimental columns in the next section".into(),
        paragraphs,
        figures: vec![],
        tables: vec![
            one_at_a_time_table(&all, &chosen, &target),
            all_readings_table(&all),
            rayleigh_table,
            mesh_table(spec)?,
        ],
        check_prefixes: vec!["table1/".into(), "text/frame/".into(), "text/flexural/".into()],
    };
    Ok(StageOutput { bands: Vec::new(), sections: vec![table1], reproduced: rep })
}

/// The chosen model's frequencies and damping ratios, and its mean storey
/// height, for the ledger.
fn ledger_values(model: &model::Building, omegas: &[f64]) -> Vec<ledger::Reproduced> {
    let mut rep = Vec::new();
    for (i, m) in model.modes.iter().take(MODES).enumerate() {
        rep.push(reproduced(format!("table1/mode{}/f_num", i + 1), m.frequency_hz, SECTION, CODE));
        rep.push(reproduced(
            format!("table1/mode{}/zeta_num", i + 1),
            model.rayleigh.ratio_at(omegas[i]) * 100.0,
            SECTION,
            CODE,
        ));
    }
    let h = &model.spec.storey_heights_m;
    rep.push(reproduced(
        "text/frame/average_storey_height",
        h.iter().sum::<f64>() / h.len() as f64 * 1e3,
        SECTION,
        "crates/pipeline/src/stages/table1_model.rs (mean of data/building.toml frame.storey_heights)",
    ));
    rep
}

/// One ambiguity at a time, the others at the chosen reading, under the
/// published frequencies `target`.
fn one_at_a_time_table(all: &[Scored], chosen: &Readings, target: &[f64]) -> Table {
    let chosen = *chosen;
    let rank_of = |r: &Readings| all.iter().position(|s| s.readings == *r).map_or(0, |p| p + 1);
    let mut one_at_a_time = Vec::new();
    let mut add_rows = |name: &str, alts: Vec<Readings>| {
        for r in alts {
            let s = all.iter().find(|s| s.readings == r).expect("every alternative is scored");
            let mut row = vec![
                name.to_string(),
                reading_value(name, &r),
                if r == chosen { "chosen".into() } else { String::new() },
            ];
            row.extend(freq_cells(&s.f_hz));
            row.push(fmt_score(s.score));
            row.push(rank_of(&r).to_string());
            one_at_a_time.push(row);
        }
    };
    let vary = |f: &dyn Fn(&Readings) -> bool| -> Vec<Readings> {
        all.iter().map(|s| s.readings).filter(|r| f(r)).collect::<Vec<_>>()
    };
    let same = |r: &Readings, except: &str| {
        (except == "top_mass" || r.top_mass == chosen.top_mass)
            && (except == "density" || r.density == chosen.density)
            && (except == "section" || r.section == chosen.section)
            && (except == "k_beta" || r.k_beta == chosen.k_beta)
            && (except == "column_mass" || r.column_mass == chosen.column_mass)
    };
    for name in ["top_mass", "density", "section", "k_beta", "column_mass"] {
        let mut alts = vary(&|r| same(r, name));
        alts.sort_by_key(|r| reading_value(name, r));
        add_rows(name, alts);
    }
    let mut header = vec!["ambiguity".to_string(), "reading".into(), "".into()];
    header.extend((1..=MODES).map(|n| format!("f{n} (Hz)")));
    header.extend(["rms error vs Table 1 f_num (%)".into(), format!("rank of {}", all.len())]);
    let mut pub_row = vec!["Table 1".to_string(), "published f_num".into(), String::new()];
    pub_row.extend(freq_cells(target));
    pub_row.extend([String::new(), String::new()]);
    one_at_a_time.insert(0, pub_row);
    Table {
        name: "table1-readings".into(),
        caption: "Readings of the ambiguous frame parameters, one at a time (the others at the chosen reading), scored by the rms relative error of f1-f4 against Table 1's f_num".into(),
        header,
        rows: one_at_a_time,
        shown_rows: 0,
    }
}

/// Every combination of the frame readings, best first.
fn all_readings_table(all: &[Scored]) -> Table {
    let mut all_header = vec![
        "rank".to_string(),
        "top_mass".into(),
        "density".into(),
        "section".into(),
        "k_beta".into(),
        "column_mass".into(),
    ];
    all_header.extend((1..=MODES).map(|n| format!("f{n} (Hz)")));
    all_header.push("rms error (%)".into());
    let all_rows: Vec<Vec<String>> = all
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let r = &s.readings;
            let mut row = vec![
                (i + 1).to_string(),
                kebab(&r.top_mass),
                kebab(&r.density),
                kebab(&r.section),
                kebab(&r.k_beta),
                kebab(&r.column_mass),
            ];
            row.extend(freq_cells(&s.f_hz));
            row.push(fmt_score(s.score));
            row
        })
        .collect();
    Table {
        name: "table1-readings-all".into(),
        caption: format!(
            "All {} combinations of the frame readings, best first (first 10 shown; all in the data file)",
            all.len()
        ),
        header: all_header,
        rows: all_rows,
        shown_rows: 10,
    }
}

/// Which two modes anchor the Rayleigh damping: each pair's damping ratios
/// against the published `zeta_target`; returns the table and the best pair
/// with its largest error, percentage points.
fn rayleigh_table(
    b: &BuildingFile,
    chosen: &Readings,
    omegas: &[f64],
    zeta_target: &[f64],
) -> anyhow::Result<(Table, (f64, RayleighReading))> {
    let mut ray_rows = Vec::new();
    let mut best_ray: Option<(f64, RayleighReading)> = None;
    for alt in Readings::rayleigh_alternatives(MODES) {
        let r = model::from_files::rayleigh(b, &alt, omegas)?;
        let z: Vec<f64> = omegas.iter().take(MODES).map(|w| r.ratio_at(*w) * 100.0).collect();
        let max_err = z.iter().zip(zeta_target).map(|(a, t)| (a - t).abs()).fold(0.0, f64::max);
        if best_ray.is_none_or(|(e, _)| max_err < e) {
            best_ray = Some((max_err, alt));
        }
        let mut row = vec![alt.label(), if alt == chosen.rayleigh { "chosen".into() } else { String::new() }];
        row.push(fmt_sig(r.alpha_per_s, 4));
        row.push(fmt_sig(r.beta_s, 4));
        row.extend(z.iter().map(|v| format!("{v:.3}")));
        row.push(format!("{max_err:.3}"));
        ray_rows.push(row);
    }
    let mut zrow = vec!["Table 1 published zeta_num".to_string(), String::new(), String::new(), String::new()];
    zrow.extend(zeta_target.iter().map(|v| format!("{v:.2}")));
    zrow.push(String::new());
    ray_rows.insert(0, zrow);
    let mut ray_header =
        vec!["anchors (measured zeta_exp of Table 1)".to_string(), "".into(), "alpha (1/s)".into(), "beta (s)".into()];
    ray_header.extend((1..=MODES).map(|n| format!("zeta{n} (%)")));
    ray_header.push("max |error| vs zeta_num (pp)".into());
    let rayleigh_table = Table {
        name: "table1-rayleigh".into(),
        caption: "Which two modes anchor the Rayleigh damping: each pair, at the model's or the measured frequencies, and the resulting damping ratios".into(),
        header: ray_header,
        rows: ray_rows,
        shown_rows: 0,
    };
    Ok((rayleigh_table, best_ray.expect("at least one anchor pair")))
}

/// Mesh convergence of the chosen reading: Euler-Bernoulli elements per
/// storey.
fn mesh_table(spec: &FrameSpec) -> anyhow::Result<Table> {
    let mut mesh_rows = Vec::new();
    let mut finest = None;
    let counts = [1usize, 2, 4, 8, 16];
    let mut results = Vec::new();
    for n in counts {
        let mut s = spec.clone();
        s.elements_per_storey = n;
        let f: Vec<f64> = lateral(&s)?.iter().take(MODES).map(|m| m.frequency_hz).collect();
        results.push((n, f));
    }
    if let Some((_, f)) = results.last() {
        finest = Some(f.clone());
    }
    let finest = finest.expect("at least one mesh");
    for (n, f) in &results {
        let mut row = vec![n.to_string()];
        row.extend(f.iter().map(|v| format!("{v:.4}")));
        let change = f.iter().zip(&finest).map(|(a, b)| ((a - b) / b).abs() * 100.0).fold(0.0, f64::max);
        row.push(format!("{change:.2e}"));
        if *n == spec.elements_per_storey {
            row[0] = format!("{n} (used)");
        }
        mesh_rows.push(row);
    }
    let mut mesh_header = vec!["elements per storey".to_string()];
    mesh_header.extend((1..=MODES).map(|n| format!("f{n} (Hz)")));
    mesh_header.push("max change vs 16 per storey (%)".into());
    Ok(Table {
        name: "table1-mesh".into(),
        caption: "Mesh study of the chosen reading: Euler-Bernoulli elements per storey".into(),
        header: mesh_header,
        rows: mesh_rows,
        shown_rows: 0,
    })
}

/// The section's paragraphs: the model, the readings chosen and the
/// Rayleigh anchors (`best_ray`: largest error, pp, and pair).
fn paragraphs(
    spec: &FrameSpec,
    chosen: &Readings,
    all: &[Scored],
    chosen_rank: usize,
    best_ray: (f64, RayleighReading),
) -> Vec<String> {
    let (best_ray_err, best_ray_alt) = best_ray;
    let chosen_scored = &all[chosen_rank - 1];
    vec![
        format!(
            "Model: planar Euler-Bernoulli frame (Section 2), one equivalent column line with the printed E, I, A, rho, floor masses at each level, rotational springs k_beta at each level, base locked; {} elements per storey, generalised eigenproblem K phi = omega^2 M phi with mass-normalised modes (crate `frame`). Parameters: data/building.toml.",
            spec.elements_per_storey
        ),
        format!(
            "Ambiguities resolved: m4 ({}), rho ({}), I and A ({}), k_beta ({}), column mass ({}), Rayleigh anchors ({}). Of the {} combinations of the frame readings, the chosen one ranks {} with an rms frequency error of {} % against Table 1 (best: {} %). The column mass model barely matters: the columns carry {:.3} kg against {:.3} kg of floors. The base-locked model never uses m_b.",
            kebab(&chosen.top_mass),
            kebab(&chosen.density),
            kebab(&chosen.section),
            kebab(&chosen.k_beta),
            kebab(&chosen.column_mass),
            chosen.rayleigh.label(),
            all.len(),
            chosen_rank,
            fmt_score(chosen_scored.score),
            fmt_score(all[0].score),
            spec.column.mass_per_length_kg_m * spec.storey_heights_m.iter().sum::<f64>(),
            spec.floor_masses_kg.iter().sum::<f64>(),
        ),
        format!(
            "Rayleigh damping C = alpha M + beta K is anchored at the measured damping of two modes (Table 1, zeta_exp). Anchoring at modes {} and {} reproduces the numerical damping column best among the {} alternatives (max error {:.3} percentage points); the chosen anchors are {}. Because the Rayleigh curve rises with frequency, modes 3 and 4 get about twice their measured damping, which is the divergence the paper notes below Table 1.",
            best_ray_alt.modes[0],
            best_ray_alt.modes[1],
            Readings::rayleigh_alternatives(MODES).len(),
            best_ray_err,
            chosen.rayleigh.label()
        ),
        "The experimental columns (f_exp, zeta_exp and their spreads) are identified from the impact recording in the next section.".into(),
    ]
}

fn fmt_score(s: f64) -> String {
    if s.is_finite() { format!("{s:.3}") } else { "no 4th mode".into() }
}

fn reading_value(name: &str, r: &Readings) -> String {
    match name {
        "top_mass" => kebab(&r.top_mass),
        "density" => kebab(&r.density),
        "section" => kebab(&r.section),
        "k_beta" => kebab(&r.k_beta),
        "column_mass" => kebab(&r.column_mass),
        _ => unreachable!("unknown ambiguity {name}"),
    }
}
