//! "Identification on real measurements": the four public test sets in
//! data/measured/ identified exactly as they are (the shake-table frame,
//! three ways, in `shake_table`), through the same path as
//! `cargo xtask identify`, and the agreement with an independent estimator
//! (sdypy-EMA, results in data/measured/sdypy-ema.json). The paper's own
//! impact recording through the same estimator is in the `identify` stage,
//! beside the paper's STFT method.

mod shake_table;

use rayon::prelude::*;
use report::{FigureRef, Origin, Section, Table};

use super::common::StageOutput;
use crate::Inputs;
use identification::Analysis;
use identify_workflow::{Options, identify, load_bytes, stabilisation_figure, synthesis_figure};

/// One test set: its files, the options a user would give, and its caption.
pub struct MeasuredSet {
    pub key: &'static str,
    pub title: &'static str,
    /// What a figure's title calls it (the key is ours, not the reader's).
    pub figure_title: &'static str,
    pub files: &'static [&'static str],
    /// `--unit` pairs (only where the source's header carries none).
    pub units: &'static [(&'static str, &'static str)],
    pub note: &'static str,
}

pub const SETS: &[MeasuredSet] = &[
    MeasuredSet {
        key: "impact",
        title: "LADISK impact test, force + 2 accelerations, 2 hits (lvm_read)",
        figure_title: "real impact test (LADISK, 2 hits)",
        files: &[
            "measured/ladisk_lvm_read_impact_F_2acc/impact_hit1.csv",
            "measured/ladisk_lvm_read_impact_F_2acc/impact_hit2.csv",
        ],
        units: &[],
        note: "Two files of one hit each, averaged. The pulses are negative, the accelerometers carry a DC offset of about 0.23 m/s^2, and the responses have not died out at the end of the 8 s records: the exponential window is chosen automatically and its added damping taken off. Unknown structure; the force unit is inferred by the curation.",
    },
    MeasuredSet {
        key: "sweep",
        title: "LADISK thin plate, swept sine 60-500 Hz, force + 1 acceleration, 5 repetitions (mssp-image-tutorial)",
        figure_title: "real swept-sine test of a thin plate (LADISK)",
        files: &[
            "measured/ladisk_mssp_plate_sweep_F_acc/sweep_view0_rep1.csv",
            "measured/ladisk_mssp_plate_sweep_F_acc/sweep_view0_rep2.csv",
            "measured/ladisk_mssp_plate_sweep_F_acc/sweep_view0_rep3.csv",
            "measured/ladisk_mssp_plate_sweep_F_acc/sweep_view0_rep4.csv",
            "measured/ladisk_mssp_plate_sweep_F_acc/sweep_view1_rep1.csv",
        ],
        units: &[],
        note: "Five repetitions of one sweep, Welch-averaged (Hamming, 65 % overlap); the spread is over the files. The default band ends where the summed force autospectrum falls 20 dB below its maximum.",
    },
    MeasuredSet {
        key: "frf",
        title: "LADISK measured accelerances H(1,1..3), 0-1000 Hz, df = 1 Hz (pyuff)",
        figure_title: "real measured accelerances (LADISK)",
        files: &["measured/ladisk_pyuff_accelerance_frf/frf_accelerance.csv"],
        units: &[("*", "(m/s^2)/N")],
        note: "A roving-excitation set of three FRFs; its header carries no unit, so the unit the curation infers is passed as --unit '*=(m/s^2)/N'. The 0 Hz line (real-valued junk) is outside every band.",
    },
];

/// The band around the impact set's first two modes, Hz, to measure how
/// much their damping depends on the band fitted.
const NARROW_BAND_HZ: (f64, f64) = (15.0, 25.0);

/// The options a user would give for the set: its units, where its
/// header carries none.
fn options_of(set: &MeasuredSet) -> Options {
    Options { units: set.units.iter().map(|(c, u)| (c.to_string(), u.to_string())).collect(), ..Options::default() }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:.digits$}"))
}

fn modal_table(name: &str, caption: String, a: &Analysis) -> Table {
    Table {
        name: name.into(),
        caption,
        header: [
            "mode",
            "f (Hz)",
            "sd f (Hz)",
            "zeta (%)",
            "sd zeta (%)",
            "estimates",
            "MPC",
            "MPD (deg)",
            "contribution",
            "local share",
            "stable links",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        rows: a
            .modes
            .iter()
            .map(|m| {
                vec![
                    m.mode.to_string(),
                    format!("{:.3}", m.frequency_hz),
                    opt(m.frequency_sd_hz, 4),
                    format!("{:.4}", m.damping_percent),
                    opt(m.damping_sd_percent, 4),
                    m.estimates.map_or("-".into(), |(k, n)| format!("{k}/{n}")),
                    format!("{:.3}", m.mpc),
                    format!("{:.1}", m.mpd_deg),
                    format!("{:.3}", m.contribution),
                    format!("{:.3}", m.local_share),
                    m.stable_links.to_string(),
                ]
            })
            .collect(),
        shown_rows: 0,
    }
}

/// Shown paths relative to data/, so the report does not depend on where
/// the repository is.
fn shown_files(set: &MeasuredSet) -> String {
    set.files.iter().map(|f| format!("data/{f}")).collect::<Vec<_>>().join(", ")
}

/// The section "Identification on real measurements": every public set
/// identified as it is, and sdypy-EMA's results beside ours.
pub fn run(inputs: &Inputs) -> anyhow::Result<StageOutput> {
    let mut paragraphs = vec![
        "Each set is identified exactly as it is, with the options a user would give (`cargo xtask identify FILES`): the same code path as the command line. None of the three sources publishes reference modal values, so nothing here can be checked against a truth; what can be checked is the agreement between hits and files (the spreads), the synthesis error of the identified model against the measured FRFs, and the agreement with an independent estimator (sdypy-EMA, below).".to_string(),
        "Estimator: poly-reference LSCF over model orders (Guillaume et al. 2003; Peeters et al. 2004), a stabilisation diagram with PolyMAX's criteria (frequency 1 %, damping 5 %, shape MAC 0.98), poles chosen automatically as chains of stable poles across orders, and LSFD residues with lower and upper residuals. MPC near 1 and MPD near 0 mark a normal (physical) mode. The contribution is a mode's share of the synthesis over the whole band (small for low modes of an accelerance); the local share is its share within three half-power bandwidths of its own frequency, in the FRF where it is largest. A stable chain whose local share is under 0.1 is kept in the fit as a computational pole (it models a neighbour's shape, out-of-band modes or the anti-aliasing filter) and named in the set's warnings, not listed as a mode.".to_string(),
    ];
    let mut tables = Vec::new();
    let mut figures = Vec::new();
    let mut band_dependence = None;
    // The sets and the shake-table frame are independent: identified side
    // by side, reported in order.
    let (analysed, shake) = rayon::join(
        || SETS.par_iter().map(|set| analyse_set(inputs, set)).collect::<Vec<_>>(),
        || shake_table::section_parts(inputs),
    );
    for (set, analysed) in SETS.iter().zip(analysed) {
        let (a, dependence) = analysed?;
        band_dependence = band_dependence.or(dependence);
        paragraphs.push(set_paragraph(set, &a));
        tables.push(modal_table(
            &format!("measured-{}-modes", set.key),
            format!("{} — identified modes ({})", set.title, shown_files(set)),
            &a,
        ));
        figures.extend(set_figures(set, &a));
    }
    if let Some(t) = sdypy_table(inputs)? {
        paragraphs.push(sdypy_paragraph(band_dependence));
        tables.push(t);
    }
    let (p, t, f) = shake?;
    paragraphs.extend(p);
    tables.extend(t);
    figures.extend(f);
    let section = Section {
        anchor: "measured".into(),
        beyond_paper: true,
        title: "Identification on real measurements".into(),
        status: "four public test sets identified (impact, swept sine, measured FRFs, a shake-table frame three ways); no reference values exist".into(),
        paragraphs,
        figures,
        tables,
        check_prefixes: Vec::new(),
    };
    Ok(StageOutput { bands: Vec::new(), sections: vec![section], reproduced: Vec::new() })
}

/// A mode's (frequency Hz, damping %) over the full band and over
/// [`NARROW_BAND_HZ`].
type BandDependence = ((f64, f64), (f64, f64));

/// One set identified with the options a user would give; for the impact
/// set, also how much its mode 1's damping depends on the band fitted.
fn analyse_set(inputs: &Inputs, set: &MeasuredSet) -> anyhow::Result<(Analysis, Option<BandDependence>)> {
    let options = options_of(set);
    let loaded = set
        .files
        .iter()
        .map(|f| {
            let shown = inputs.shown(f);
            let bytes = inputs.read_bytes(f)?;
            Ok((shown.clone(), load_bytes(&bytes, std::path::Path::new(&shown), &options)?))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    // How much the damping of the impact set's mode 1 depends on the
    // band fitted: the full band against one around modes 1 and 2.
    let narrow = if set.key == "impact" {
        Some(identify(loaded.clone(), &Options { band_hz: Some(NARROW_BAND_HZ), ..options.clone() })?)
    } else {
        None
    };
    let a = identify(loaded, &options)?;
    let mut band_dependence = None;
    if let Some(n) = &narrow {
        // The full band's lowest mode inside the narrow band, and the
        // narrow band's mode nearest to it.
        let full = a
            .modes
            .iter()
            .filter(|m| m.frequency_hz >= NARROW_BAND_HZ.0)
            .min_by(|p, q| p.frequency_hz.total_cmp(&q.frequency_hz));
        let near =
            |f: f64| n.modes.iter().min_by(|p, q| (p.frequency_hz - f).abs().total_cmp(&(q.frequency_hz - f).abs()));
        band_dependence = full.and_then(|m| {
            near(m.frequency_hz).map(|k| ((m.frequency_hz, m.damping_percent), (k.frequency_hz, k.damping_percent)))
        });
    }
    Ok((a, band_dependence))
}

/// What one set's identification found, in a paragraph.
fn set_paragraph(set: &MeasuredSet, a: &Analysis) -> String {
    format!(
        "{}: {} Method: {}. {}.{}",
        set.title,
        set.note,
        a.method,
        a.estimator_summary(),
        if a.warnings.is_empty() { String::new() } else { format!(" Warnings: {}", a.warnings.join("; ")) }
    )
}

/// One set's stabilisation diagram and synthesis.
fn set_figures(set: &MeasuredSet, a: &Analysis) -> [FigureRef; 2] {
    let st = stabilisation_figure(
        &format!("measured-{}-stabilisation", set.key),
        &format!("Stabilisation diagram: {}", set.figure_title),
        a,
    );
    let sy = synthesis_figure(
        &format!("measured-{}-synthesis", set.key),
        &format!("FRFs and the identified model: {}", set.figure_title),
        a,
        Origin::Measured,
    );
    [
        FigureRef {
            folded: false,
            figure: st,
            caption: format!(
                "{}: every physical pole of every model order, by its stability against the previous order; the chosen poles marked.",
                set.title
            ),
        },
        FigureRef {
            folded: false,
            figure: sy,
            caption: format!(
                "{}: measured FRFs (solid) against the LSFD synthesis of the identified modes (dashed), over the band fitted.",
                set.title
            ),
        },
    ]
}

/// How sdypy-EMA's results compare with ours, and why the damping rows
/// are reported, not enforced.
fn sdypy_paragraph(band_dependence: Option<BandDependence>) -> String {
    let band_note = match band_dependence {
        Some(((f, z_full), (_, z_narrow))) => format!(
            "ours gives the impact set's mode at {f:.2} Hz {z_full:.3} % damping over the full band and {z_narrow:.3} % over {}-{} Hz",
            NARROW_BAND_HZ.0, NARROW_BAND_HZ.1
        ),
        None => "the band dependence could not be measured".into(),
    };
    format!(
        "Agreement with an independent estimator: sdypy-EMA 0.31 on the same FRFs, run by tests/sdypy/compare.py in CI; its results are recorded in data/measured/sdypy-ema.json with `python3 tests/sdypy/compare.py --record`. On the synthetic set and the pyuff accelerances, where the comparison is well posed, sdypy's LSCF poles are its stable poles nearest each of ours (its own criteria, frequency 0.1 % and damping 5 %), and the script fails CI on disagreement: synthetic, noise-free: 1e-4 in f, 2 % in damping, MAC 0.999; pyuff (1 Hz lines, half-power widths under one line): 0.05 % in f, 40 % in damping, MAC 0.95. On the impact and sweep recordings our chain computes the FRFs (`identify --export-frf`) and both estimators fit those lines; sdypy's estimate of a mode is the median of its stable poles within a half-power bandwidth (2 zeta f, at least two lines) of ours, with the exponential window's decay taken off its poles as off ours. The tolerance there is three times our own standard deviation over hits or files (at least half a line in f, 10 % in damping), the scatter one estimator shows on this data; only modes our quality figures call physical (MPC at least 0.9, contribution at least 1 %) are judged. These rows are reported, not enforced: where they disagree, the estimators' dependence on model order and band exceeds the scatter between two hits ({band_note}), so the between-hit spread understates the uncertainty of a damping ratio on this record."
    )
}

/// sdypy-EMA's results beside ours, from data/measured/sdypy-ema.json.
fn sdypy_table(inputs: &Inputs) -> anyhow::Result<Option<Table>> {
    let file = "measured/sdypy-ema.json";
    let shown = inputs.shown(file);
    if !inputs.exists(file) {
        return Ok(None);
    }
    let v: serde_json::Value = serde_json::from_str(&inputs.read_text(file)?)?;
    let mut rows = Vec::new();
    for (set, modes) in v["sets"].as_object().into_iter().flatten() {
        for m in modes.as_array().into_iter().flatten() {
            let g = |k: &str| m[k].as_f64().unwrap_or(f64::NAN);
            let tol = |k: &str, scale: f64, digits: usize| {
                m[k].as_f64().map_or("-".to_string(), |v| format!("{:.digits$}", v * scale))
            };
            let verdict = match m["agree"].as_bool() {
                Some(true) => "agree",
                Some(false) => "DISAGREE",
                None => "not judged (MPC < 0.9 or contribution < 1 %)",
            };
            rows.push(vec![
                set.clone(),
                format!("{}", m["mode"]),
                format!("{:.4}", g("ours_hz")),
                format!("{:.4}", g("sdypy_hz")),
                tol("f_tol_hz", 1.0, 4),
                format!("{:.4}", 100.0 * g("ours_zeta")),
                format!("{:.4}", 100.0 * g("sdypy_zeta")),
                tol("zeta_tol", 100.0, 4),
                format!("{:.4}", g("mac")),
                m["sdypy_stable_poles"].as_u64().map_or("-".into(), |n| n.to_string()),
                verdict.into(),
            ]);
        }
    }
    anyhow::ensure!(rows.iter().flatten().all(|c| !c.contains("NaN")), "{shown}: a value is missing");
    Ok(Some(Table {
        name: "measured-sdypy-agreement".into(),
        caption: "Our LSCF/LSFD against sdypy-EMA on the same FRFs (synthetic: four known modes, two of them 1.5 % apart; pyuff: the measured accelerances; impact and sweep: the FRFs our chain computed from those recordings)".into(),
        header: ["set", "mode", "f ours (Hz)", "f sdypy (Hz)", "tol f (Hz)", "zeta ours (%)", "zeta sdypy (%)", "tol zeta (%)", "MAC", "sdypy stable poles", "verdict"].iter().map(|s| s.to_string()).collect(),
        rows,
        shown_rows: 0,
    }))
}
