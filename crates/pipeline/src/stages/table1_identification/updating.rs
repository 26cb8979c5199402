//! Model updating beside Table 1's identification: the frame fitted by
//! least squares to the identified frequencies, as the paper adjusted E by
//! hand, and Figs. 4-5 repeated with the updated model beside the paper's.

use frame::BaseCondition;
use identification::stats::correlation;
use report::{Figure, FigureRef, Origin, Section, Series, Style, Table, fmt_plain, fmt_sig};

use crate::stages::common::{accelerance_db, measured_and_numerical, numerical_absolute_accel, reproduced};

const CODE: &str = "crates/pipeline/src/stages/table1_identification/updating.rs (model::update::update)";

/// What the updated model is compared on: Fig. 5's record and recorded
/// second-storey acceleration, and Fig. 4's measured FRF.
pub(super) struct Comparisons<'a> {
    /// Sample interval of the random-base recording, s.
    pub(super) dt_s: f64,
    /// Its base acceleration, m/s^2.
    pub(super) ag: &'a [f64],
    /// Its second-storey absolute acceleration, m/s^2.
    pub(super) meas2: &'a [f64],
    /// The paper's model's second-storey acceleration, m/s^2.
    pub(super) paper2: &'a [f64],
    /// Fig. 5's correlation with the paper's model.
    pub(super) corr_paper: f64,
    /// Fig. 5's zoomed window, s.
    pub(super) window_s: (f64, f64),
    /// Fig. 4's measured H1 of floor 4, (Hz, dB).
    pub(super) frf_measured: Vec<(f64, f64)>,
    /// The paper's model's accelerance at the same lines, (Hz, dB).
    pub(super) frf_paper: Vec<(f64, f64)>,
}

/// Model updating, as the paper adjusted E by hand, done by least squares:
/// E, k_beta and the unprinted top mass of the chosen frame fitted to the
/// four frequencies identified from the (EMULATED) impact recording, and
/// Fig. 5's comparison repeated with the updated frame beside the paper's;
/// the updated model's frequencies and Fig. 5 correlation are checks of
/// their own (`updating/...`), pushed on `rep`.
pub(super) fn model_updating(
    spec: &frame::FrameSpec,
    ray: &frame::Rayleigh,
    identified_hz: &[f64],
    cmp: &Comparisons,
    paper_e_gpa: (f64, f64),
    rep: &mut Vec<ledger::Reproduced>,
) -> anyhow::Result<Section> {
    let (dt, ag, meas2) = (cmp.dt_s, cmp.ag, cmp.meas2);
    use model::update::{Parameter, UpdateOptions, update};
    let params = [Parameter::ElasticityModulus, Parameter::KBeta, Parameter::TopMass];
    let o = UpdateOptions::default();
    let r = update(spec, &params, identified_hz, &o)?;
    let fixed = model::equations::fixed_base(&r.spec, ray, model::equations::Discretisation::Levels)?;
    let num2: Vec<f64> = numerical_absolute_accel(&fixed, dt, ag)?.iter().map(|a| a[1]).collect();
    let corr_updated = correlation(meas2, &num2);
    let figures = both_models_figures(&r, ray, cmp, &num2, corr_updated)?;
    for (m, f) in r.updated_hz.iter().enumerate() {
        rep.push(reproduced(format!("updating/mode{}/f", m + 1), *f, "updating", CODE).from_emulated());
    }
    rep.push(
        reproduced(
            "updating/fig05_correlation",
            corr_updated,
            "updating",
            &format!("{CODE}: correlation of the measured and the updated model's second-storey accelerations"),
        )
        .from_emulated(),
    );
    Ok(Section {
        anchor: "updating".into(),
        beyond_paper: true,
        title: "Model updating — the frame fitted to the identified frequencies".into(),
        status: "beyond the paper: its hand adjustment of E done by least squares".into(),
        paragraphs: updating_paragraphs(&r, &o, paper_e_gpa, (cmp.corr_paper, corr_updated)),
        figures,
        tables: updating_tables(&r, &o, identified_hz),
        check_prefixes: vec!["updating/".into()],
    })
}

/// What the updating did and found; `corr` is Fig. 5's correlation with
/// the paper's model and with the updated one.
fn updating_paragraphs(
    r: &model::update::UpdateResult,
    o: &model::update::UpdateOptions,
    paper_e_gpa: (f64, f64),
    (corr_paper, corr_updated): (f64, f64),
) -> Vec<String> {
    vec![
        format!(
            "The paper adjusted its model by hand (Section 3.2: E = {} GPa, about twice the flexural test's {} GPa). Here the chosen frame's E, k_beta and unprinted top-floor mass are candidates, fitted by least squares (model::update: Levenberg-Marquardt on the relative residuals of the four sway frequencies, parameters as log-factors of their initial values within a factor {}, finite-difference sensitivities) to the frequencies identified from the EMULATED impact recording (STFT means of the Table 1 section). A parameter is updated only if the frequencies determine it: its standard error, from the frequencies' uncertainty of {} % (the spread of Table 1's identified frequencies between impacts) through the sensitivities, must be under {} %; the others stay at their initial values and the table says so. The paper's model stays the one Table 1's numerical columns are checked on; this is a second model beside it, never a silent replacement. On your own frame: `roller-isolation update`.",
            paper_e_gpa.0,
            paper_e_gpa.1,
            fmt_plain(o.bound_factor),
            fmt_plain(100.0 * o.frequency_noise),
            fmt_plain(100.0 * o.max_std_error)
        ),
        format!(
            "Result: {}; rms of the relative frequency residuals {:.3} % before and {:.3} % after ({} iterations; singular values of the sensitivity matrix {}). Fig. 5's comparison (second-storey acceleration under the recorded random base motion) repeated with each model: correlation {corr_paper:.4} with the paper's model, {corr_updated:.4} with the updated one.",
            r.changes
                .iter()
                .map(|c| if c.determined {
                    format!("{} {:+.2} %", c.parameter.name(), 100.0 * (c.updated / c.initial - 1.0))
                } else {
                    format!(
                        "{} not determined (standard error {})",
                        c.parameter.name(),
                        if c.std_error.is_finite() {
                            format!("{:.0} %", 100.0 * c.std_error)
                        } else {
                            "infinite".into()
                        }
                    )
                })
                .collect::<Vec<_>>()
                .join(", "),
            100.0 * r.initial_rms,
            100.0 * r.updated_rms,
            r.iterations,
            r.singular_values.iter().map(|s| fmt_sig(*s, 3)).collect::<Vec<_>>().join(", ")
        ),
    ]
}

/// The updated parameters and the frequencies before and after.
fn updating_tables(
    r: &model::update::UpdateResult,
    o: &model::update::UpdateOptions,
    identified_hz: &[f64],
) -> Vec<Table> {
    use model::update::Parameter;
    let unit = |p: Parameter| match p {
        Parameter::ElasticityModulus => ("GPa", 1e-9),
        Parameter::KBeta => ("N m/rad", 1.0),
        Parameter::TopMass | Parameter::BaseMass => ("kg", 1.0),
    };
    let rows = r
        .changes
        .iter()
        .map(|c| {
            let (u, k) = unit(c.parameter);
            vec![
                c.parameter.name().to_string(),
                u.to_string(),
                fmt_sig(c.initial * k, 5),
                fmt_sig(c.updated * k, 5),
                format!("{:+.2}", 100.0 * (c.updated / c.initial - 1.0)),
                format!("1/{} to {}", o.bound_factor, o.bound_factor),
                if c.std_error.is_finite() { format!("{:.3}", c.std_error) } else { "-".into() },
                if c.determined { "yes".into() } else { "no: left at its initial value".into() },
                if c.at_bound { "yes".into() } else { "no".into() },
            ]
        })
        .collect();
    let freq_rows = (0..identified_hz.len())
        .map(|m| {
            vec![
                (m + 1).to_string(),
                format!("{:.3}", identified_hz[m]),
                format!("{:.3}", r.initial_hz[m]),
                format!("{:+.2}", 100.0 * (r.initial_hz[m] / identified_hz[m] - 1.0)),
                format!("{:.3}", r.updated_hz[m]),
                format!("{:+.3}", 100.0 * (r.updated_hz[m] / identified_hz[m] - 1.0)),
            ]
        })
        .collect();
    vec![
        Table {
            name: "updating-parameters".into(),
            caption: "Updated parameters: initial (the chosen reading of data/building.toml), updated, change, bounds"
                .into(),
            header: [
                "parameter",
                "unit",
                "initial",
                "updated",
                "change (%)",
                "bounds (factor)",
                "relative std. error",
                "determined by the frequencies",
                "at a bound",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect(),
            rows,
            shown_rows: 0,
        },
        Table {
            name: "updating-frequencies".into(),
            caption: "Frequencies: identified (the targets), the paper's model and the updated one, with the residuals"
                .into(),
            header: ["mode", "identified (Hz)", "paper's model (Hz)", "residual (%)", "updated (Hz)", "residual (%)"]
                .iter()
                .map(|s| s.to_string())
                .collect(),
            rows: freq_rows,
            shown_rows: 0,
        },
    ]
}

/// Figs. 4 and 5 drawn for the paper's model and the updated one side by
/// side, each with its metric: the FRF with each model's resonances, and
/// the second-storey acceleration in a window with each model's correlation
/// over the whole record.
fn both_models_figures(
    r: &model::update::UpdateResult,
    ray: &frame::Rayleigh,
    cmp: &Comparisons,
    updated2: &[f64],
    corr_updated: f64,
) -> anyhow::Result<Vec<FigureRef>> {
    let asm = r.spec.assemble(BaseCondition::Fixed)?;
    let modes = frame::lateral_modes(&asm, &frame::solve(&asm)?, r.spec.storeys());
    let freqs: Vec<f64> = cmp.frf_measured.iter().map(|p| p.0).collect();
    let mut frf = Figure {
        name: "updating-fig04-both-models".into(),
        title: "Fig. 4 with both models: FRF of the fourth floor".into(),
        x_label: "frequency (Hz)".into(),
        y_label: "|H| (dB re 1 (m/s^2)/N)".into(),
        series: measured_and_numerical(
            "H1 measured",
            cmp.frf_measured.clone(),
            format!("paper's model (rms frequency residual {:.2} %)", 100.0 * r.initial_rms),
            cmp.frf_paper.clone(),
            0,
        ),
        ..Default::default()
    };
    frf.series.push(Series {
        label: format!("updated model ({:.2} %)", 100.0 * r.updated_rms),
        style: Style::Dashed,
        points: accelerance_db(&modes, ray, &freqs),
        ..Default::default()
    });
    let (t0, t1) = cmp.window_s;
    let window = |v: &[f64]| -> Vec<(f64, f64)> {
        v.iter().enumerate().map(|(i, a)| (i as f64 * cmp.dt_s, *a)).filter(|(t, _)| *t >= t0 && *t <= t1).collect()
    };
    let measured = |panel: usize| Series {
        label: "floor 2 measured".into(),
        legend_hidden: panel > 0,
        origin: Origin::EmulatedMeasurement,
        style: Style::Line,
        color: Some(0),
        panel,
        points: window(cmp.meas2),
        ..Default::default()
    };
    let time = Figure {
        name: "updating-fig05-both-models".into(),
        title: "Fig. 5 with both models: second-storey acceleration".into(),
        x_label: "time (s)".into(),
        y_label: "paper's model (m/s^2)".into(),
        panel_y_labels: vec!["updated model (m/s^2)".into()],
        series: vec![
            measured(0),
            Series {
                label: format!("paper's model (correlation {:.3} over the record)", cmp.corr_paper),
                style: Style::Dashed,
                color: Some(1),
                panel: 0,
                points: window(cmp.paper2),
                ..Default::default()
            },
            measured(1),
            Series {
                label: format!("updated model (correlation {corr_updated:.3})",),
                style: Style::Dashed,
                color: Some(2),
                panel: 1,
                points: window(updated2),
                ..Default::default()
            },
        ],
        ..Default::default()
    };
    Ok(vec![
        FigureRef { folded: false, figure: frf, caption: "Fig. 4 drawn for both models: the measured (EMULATED) FRF of the fourth floor with the accelerance of the paper's model and of the updated one; the legend gives each model's rms frequency residual against the identified frequencies. What to see: the updated model's resonances sit on the measured peaks, the paper's model's a little to their right.".into() },
        FigureRef { folded: false, figure: time, caption: format!("Fig. 5 drawn for both models, {t0}-{t1} s: the measured (EMULATED) second-storey acceleration against the paper's model (top) and the updated one (bottom); the legend gives each model's correlation over the whole record. What to see: the paper's model drifts out of phase with the recording, the updated one stays with it.") },
    ])
}
