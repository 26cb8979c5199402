//! The readings of the paper's ambiguities scored jointly: every frame
//! reading close enough to the best on Table 1 to be a candidate, scored on
//! Table 1 and on Table 2 together (every published number of both counted
//! once), against the stage-by-stage choice of data/building.toml and
//! data/study.toml, and the rule that decides between them.

use params::Readings;
use params::study_file::StudyReadings;
use report::{Section, Table};
use study::paper_study::{all_combinations, label};

use super::common::{StageOutput, published};
use crate::Inputs;

const SECTION: &str = "readings";
const MODES: usize = 4;
/// A frame reading is a candidate when its Table 1 frequency score (rms %
/// error of f1-f4) is within this of the best: the rms that rounding Table
/// 1's frequencies to 0.01 Hz alone makes (0.005 Hz / sqrt(3) over f1-f4).
pub const FREQUENCY_MARGIN_PP: f64 = 0.023;
/// ... and its damping score (max error of zeta1-4, percentage points)
/// within this of the best: half the last printed digit of zeta_num.
pub const DAMPING_MARGIN_PP: f64 = 0.005;

/// One candidate frame reading and its scores.
struct Candidate {
    readings: Readings,
    freq_pct: f64,
    zeta_pp: f64,
    /// ln(ours / published) of Table 1's eight numerical values.
    t1_logs: Vec<f64>,
    /// Best Table 2 score over the study readings, and those readings.
    t2_best: (f64, StudyReadings),
    /// Table 2 score at the study readings of data/study.toml.
    t2_chosen: f64,
    /// How many Table 2 cells the scores are over.
    t2_cells: usize,
}

impl Candidate {
    /// rms of ln(ours / published) over Table 1's numerical values.
    fn t1_rms(&self) -> f64 {
        (self.t1_logs.iter().map(|l| l * l).sum::<f64>() / self.t1_logs.len() as f64).sqrt()
    }

    /// rms of ln(ours / published) over Table 1's values and the Table 2
    /// cells at the candidate's best study readings, each number once.
    fn joint(&self) -> f64 {
        let t1: f64 = self.t1_logs.iter().map(|l| l * l).sum();
        let t2 = self.t2_best.0 * self.t2_best.0 * self.t2_cells as f64;
        ((t1 + t2) / (self.t1_logs.len() + self.t2_cells) as f64).sqrt()
    }
}

fn table1_scores(
    inputs: &Inputs,
    r: &Readings,
    f_target: &[f64],
    z_target: &[f64],
) -> anyhow::Result<(f64, f64, Vec<f64>, model::Building)> {
    let m = model::Building::with_readings(inputs.building(), r)?;
    let f: Vec<f64> = m.modes.iter().take(MODES).map(|m| m.frequency_hz).collect();
    let z: Vec<f64> = f.iter().map(|f| 100.0 * m.rayleigh.ratio_at(2.0 * std::f64::consts::PI * f)).collect();
    let freq = ledger::rms_relative_error_pct(&f, f_target);
    let zeta = z.iter().zip(z_target).map(|(a, t)| (a - t).abs()).fold(0.0, f64::max);
    let logs = f.iter().zip(f_target).chain(z.iter().zip(z_target)).map(|(a, t)| (a / t).ln()).collect();
    Ok((freq, zeta, logs, m))
}

/// The readings scored jointly on Tables 1 and 2, and the rule that
/// decides between the joint optimum and the stage-by-stage choice.
pub fn run(inputs: &Inputs) -> anyhow::Result<StageOutput> {
    let chosen = inputs.building().readings;
    let combos = all_combinations(&inputs.study().readings, inputs.study().record.len());
    let candidates = candidates(inputs, &combos)?;
    let stage = candidates
        .iter()
        .position(|c| c.readings == chosen)
        .ok_or_else(|| anyhow::anyhow!("the chosen frame reading is not among the candidates of Table 1"))?;
    let joint = (0..candidates.len())
        .min_by(|a, b| candidates[*a].joint().total_cmp(&candidates[*b].joint()))
        .expect("the chosen reading is a candidate");
    let (s, j) = (&candidates[stage], &candidates[joint]);
    let n = s.t1_logs.len() + s.t2_cells;
    let section = Section {
        anchor: SECTION.into(),
        beyond_paper: true,
        title: "Readings scored jointly on Tables 1 and 2".into(),
        status: format!(
            "stage by stage {:.4}, joint optimum {:.4} (rms ln over {n} published numbers)",
            s.joint(),
            j.joint(),
        ),
        paragraphs: paragraphs(inputs, &candidates, (stage, joint), combos.len()),
        figures: vec![],
        tables: vec![joint_table(&candidates, (stage, joint), combos.len())],
        check_prefixes: vec![],
    };
    Ok(StageOutput { bands: Vec::new(), sections: vec![section], reproduced: Vec::new() })
}

/// Every frame reading with every Rayleigh anchoring within the Table 1
/// margins of the best, each with the whole study on its frame and every
/// combination of `combos` scored.
fn candidates(inputs: &Inputs, combos: &[StudyReadings]) -> anyhow::Result<Vec<Candidate>> {
    let f_target: Vec<f64> =
        (1..=MODES).map(|n| published(inputs, &format!("table1/mode{n}/f_num"))).collect::<anyhow::Result<_>>()?;
    let z_target: Vec<f64> =
        (1..=MODES).map(|n| published(inputs, &format!("table1/mode{n}/zeta_num"))).collect::<anyhow::Result<_>>()?;
    // Every frame reading with every Rayleigh anchoring, scored on Table 1.
    let mut all = Vec::new();
    for mut r in inputs.building().readings.frequency_alternatives() {
        for ray in Readings::rayleigh_alternatives(MODES) {
            r.rayleigh = ray;
            if let Ok((fs, zs, logs, m)) = table1_scores(inputs, &r, &f_target, &z_target) {
                all.push((r, fs, zs, logs, m));
            }
        }
    }
    let best_f = all.iter().map(|a| a.1).fold(f64::INFINITY, f64::min);
    let best_z = all.iter().map(|a| a.2).fold(f64::INFINITY, f64::min);
    all.into_iter()
        .filter(|(_, fs, zs, _, _)| *fs <= best_f + FREQUENCY_MARGIN_PP && *zs <= best_z + DAMPING_MARGIN_PP)
        .map(|(r, fs, zs, logs, m)| {
            let (t2_chosen, t2_cells, t2_best) = study_scores(inputs, &m, combos)?;
            Ok(Candidate { readings: r, freq_pct: fs, zeta_pp: zs, t1_logs: logs, t2_chosen, t2_cells, t2_best })
        })
        .collect()
}

/// The whole study under the frame `m`: the score at the study readings of
/// study.toml, the cells it is over, and the best of `combos` with its score.
fn study_scores(
    inputs: &Inputs,
    m: &model::Building,
    combos: &[StudyReadings],
) -> anyhow::Result<(f64, usize, (f64, StudyReadings))> {
    let ledger = inputs.ledger();
    let published_of = |id: &str| ledger.get(id).map(|e| e.published);
    let study_readings = &inputs.study().readings;
    let designs: Vec<bearing::BearingParams> =
        study::paper_study::design_bearings(m, inputs.bearing(), inputs.study())?.into_iter().map(|d| d.2).collect();
    let res = study::paper_study::compute(
        m,
        &designs,
        inputs.records(),
        &study_readings.compression_candidates,
        inputs.study_method(),
    )?;
    let scorer = study::paper_study::Scorer::new(inputs.study(), &res, &published_of);
    let mut scratch = Vec::new();
    let mut score = |sr: &StudyReadings| scorer.score(inputs.study(), &res, sr, &mut scratch);
    let mut best = (f64::INFINITY, study_readings.clone());
    for c in combos {
        let s = score(c);
        if s < best.0 || (s == best.0 && label(c) < label(&best.1)) {
            best = (s, c.clone());
        }
    }
    let cells = scorer.cells();
    Ok((score(study_readings), cells, best))
}

/// The candidates' scores on Table 1, Table 2 and jointly; `(stage, joint)`
/// are the indices of the stage-by-stage choice and the joint optimum.
fn joint_table(candidates: &[Candidate], (stage, joint): (usize, usize), combos: usize) -> Table {
    let rows = candidates
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let mark = match (i == stage, i == joint) {
                (true, true) => "stage by stage (chosen) and joint optimum",
                (true, false) => "stage by stage (chosen)",
                (false, true) => "joint optimum",
                _ => "",
            };
            vec![
                format!("{} / {}", c.readings.label(), c.readings.rayleigh.label()),
                mark.to_string(),
                format!("{:.3}", c.freq_pct),
                format!("{:.3}", c.zeta_pp),
                format!("{:.4}", c.t1_rms()),
                format!("{:.4}", c.t2_chosen),
                format!("{:.4}", c.t2_best.0),
                label(&c.t2_best.1),
                format!("{:.4}", c.joint()),
            ]
        })
        .collect();
    let (n1, n2) = (candidates[stage].t1_logs.len(), candidates[stage].t2_cells);
    Table {
        name: "readings-joint".into(),
        caption: format!(
            "The frame readings within the Table 1 margins of the best ({FREQUENCY_MARGIN_PP} pp on the frequency score, {DAMPING_MARGIN_PP} pp on the damping score), each with the whole study ({} combinations of the study readings) run on its frame: scores on Table 1, on Table 2, and jointly (rms of ln(ours / published) over the {n1} numerical values of Table 1 and the {n2} cells of Table 2, each number once)",
            combos
        ),
        header: [
            "frame reading / Rayleigh anchors".into(),
            String::new(),
            "Table 1: rms f error (%)".into(),
            "Table 1: max zeta error (pp)".into(),
            format!("Table 1: rms ln ({n1})"),
            "Table 2: rms ln, study readings of data/study.toml".into(),
            "Table 2: rms ln, best study readings".into(),
            "best study readings".into(),
            format!("joint rms ln ({})", n1 + n2),
        ]
        .to_vec(),
        rows,
        shown_rows: 0,
    }
}

/// The section's paragraphs: the two choices and the rule between them.
fn paragraphs(inputs: &Inputs, candidates: &[Candidate], (stage, joint): (usize, usize), combos: usize) -> Vec<String> {
    let (s, j) = (&candidates[stage], &candidates[joint]);
    let ledger = inputs.ledger();
    // Uniform rounding to 0.01: ln((p + e) / p) ~ e / p, e of sd 0.005 / sqrt(3).
    let cells: Vec<f64> = ledger.entries.iter().filter(|e| e.id.starts_with("table2/")).map(|e| e.published).collect();
    let rounding =
        (cells.iter().map(|p| (0.005 / 3f64.sqrt() / p).powi(2)).sum::<f64>() / cells.len().max(1) as f64).sqrt();
    vec![
        format!(
            "The readings are chosen stage by stage: the frame's (data/building.toml) on Table 1, the study's and the friction laws' (data/study.toml, data/bearing.toml) on Table 2 given the frame. Here every frame reading within the Table 1 margins is scored jointly with the study: {} candidates, each with all {} study readings (the friction laws at data/bearing.toml's). Stage by stage: {} / {}, Table 1 rms ln {:.4}, Table 2 {:.4}, joint {:.4}. Joint optimum: {} / {} with the study readings {}, Table 1 rms ln {:.4}, Table 2 {:.4}, joint {:.4}.",
            candidates.len(),
            combos,
            s.readings.label(),
            s.readings.rayleigh.label(),
            s.t1_rms(),
            s.t2_best.0,
            s.joint(),
            j.readings.label(),
            j.readings.rayleigh.label(),
            label(&j.t2_best.1),
            j.t1_rms(),
            j.t2_best.0,
            j.joint()
        ),
        format!(
            "The rule: the stage-by-stage choice is used. The frame is identified from the fixed-base tests, as the paper did, before the isolated study is run on it; choosing the frame's readings on Table 2 would fit the frame to peaks that the uncertainty section shows to be ill-conditioned (single theta = 5 deg cells move by tens of percent under the frame parameters' own spreads). The joint optimum's gain on Table 2, {:.4}, is below {rounding:.4}, the rms of ln(ours / published) that rounding the published cells to 0.01 alone makes: Table 2 does not tell the two apart, so the joint optimum is reported, never used, and the uncertainty section draws the readings within the margins as alternatives. tests/readings.rs fails when data/building.toml does not hold Table 1's best frame reading and Rayleigh anchors, and the Table 2 stage fails when data/study.toml does not hold the best study readings.",
            s.t2_best.0 - j.t2_best.0
        ),
    ]
}
