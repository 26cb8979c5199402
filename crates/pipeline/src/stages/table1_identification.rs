//! Table 1's experimental columns and Figs. 3-5, identified from the
//! (emulated) recordings in data/lab/: STFT free-decay identification impact
//! by impact, H1 FRFs, mode shapes from the FRFs, and the time-domain check
//! of the random base test.

use frame::BaseCondition;
use identification::decay::{ImpactDecays, PAPER_FRF_OVERLAP, impact_decays};
use identification::forced_series::ForcedSeries;
use identification::quality::mac_real;
use identification::stats::{correlation, mean_std};
use recording::Recording;
use report::{Figure, FigureRef, Origin, Section, Series, Style, Table};

use super::common::{
    StageOutput, accelerance_db, measured_and_numerical, numerical_absolute_accel, published, reproduced,
};
use crate::Inputs;
use updating::{Comparisons, model_updating};

mod updating;

const CODE: &str = "crates/identification/src/decay.rs (identification::decay::impact_decays, STFT over impacts)";
const FLOORS: usize = 4;

/// The impact recording's hammer force and floor accelerations as a forced
/// test of the identification crate, in N and m/s^2.
fn impact_record(rec: &Recording, origin: &str, force: &str, responses: &[String]) -> anyhow::Result<ForcedSeries> {
    Ok(ForcedSeries {
        origin: origin.to_string(),
        sample_rate_hz: rec.meta.sample_rate_hz,
        force: rec.channel_in(force, "N", origin)?.samples.clone(),
        force_name: force.to_string(),
        responses: responses
            .iter()
            .map(|c| rec.channel_in(c, "m/s^2", origin).map(|c| c.samples.clone()))
            .collect::<Result<_, _>>()?,
        response_names: responses.to_vec(),
        kind: identification::FrfKind::Accelerance,
    })
}

/// A curve of (x, y) points: here an FRF, (frequency Hz, dB).
type Curve = Vec<(f64, f64)>;

/// Table 1's experimental columns and Figs. 3-5: the modes identified from
/// the impact recording, the FRFs, and the model updated to them.
pub fn run(inputs: &Inputs) -> anyhow::Result<StageOutput> {
    let origin = "data/lab/impact.mcap";
    let rec = inputs.recording("impact.mcap")?;
    let floors: Vec<String> = (1..=FLOORS).map(|i| format!("floor{i}_accel")).collect();
    let id = impact_decays(&impact_record(&rec, origin, "hammer_force", &floors)?, 4)?;
    let mut rep = Vec::new();
    let (id_table, mean_f) = table1_identified(&id, &mut rep);
    // Every lateral mode of the frame, not only the building's sway modes
    // (`model::Building::modes`): the columns' local modes above them add to
    // the FRF up to 50 Hz (4e-6 of it), so the synthesis keeps them.
    let spec = &inputs.model().spec;
    let asm = spec.assemble(BaseCondition::Fixed)?;
    let modes = frame::lateral_modes(&asm, &frame::solve(&asm)?, spec.storeys());
    // The LSCF comparison is independent of the figures: computed beside them.
    let (figures, lscf) = rayon::join(
        || -> anyhow::Result<_> {
            let (fig4, frf_measured, frf_paper) = fig04(inputs, &rec, &id, &mean_f, &modes, &mut rep)?;
            let fig3 = fig03(spec, &id, &mean_f, &modes, &mut rep);
            let (fig5, updating) = fig05(inputs, &modes, &mean_f, (frf_measured, frf_paper), &mut rep)?;
            Ok((fig3, fig4, fig5, updating))
        },
        || lscf_beside_stft(inputs, &rec, origin, &id),
    );
    let (fig3, fig4, fig5, updating) = figures?;
    let (lscf_table, lscf_text, shapes) = lscf?;
    Ok(StageOutput {
        bands: Vec::new(),
        sections: vec![table1_extra(vec![id_table, lscf_table], lscf_text, shapes), fig3, fig4, fig5, updating],
        reproduced: rep,
    })
}

/// Table 1's experimental columns from the impacts: the table and the mean
/// frequency of each mode, Hz.
fn table1_identified(id: &ImpactDecays, rep: &mut Vec<ledger::Reproduced>) -> (Table, Vec<f64>) {
    let mut rows = Vec::new();
    let mut mean_f = Vec::new();
    for (m, fits) in id.per_impact.iter().enumerate() {
        let f: Vec<f64> = fits.iter().map(|x| x.0).collect();
        let z: Vec<f64> = fits.iter().map(|x| x.1 * 100.0).collect();
        let (fm, fs) = mean_std(&f);
        let (zm, zs) = mean_std(&z);
        mean_f.push(fm);
        let n = m + 1;
        rep.push(reproduced(format!("table1/mode{n}/f_exp"), fm, "table1", CODE).from_emulated());
        rep.push(reproduced(format!("table1/mode{n}/f_exp_sd"), fs, "table1", CODE).from_emulated());
        rep.push(reproduced(format!("table1/mode{n}/zeta_exp"), zm, "table1", CODE).from_emulated());
        rep.push(reproduced(format!("table1/mode{n}/zeta_exp_sd"), zs, "table1", CODE).from_emulated());
        rows.push(vec![
            n.to_string(),
            format!("{:.2}", id.guesses_hz[m]),
            fits.len().to_string(),
            format!("{fm:.3} ± {fs:.3}"),
            format!("{zm:.3} ± {zs:.3}"),
        ]);
    }
    let id_table = Table {
        name: "table1-identified".into(),
        caption: format!(
            "STFT identification of the EMULATED impact recording ({} impacts found): mean ± standard deviation over impacts",
            id.impacts
        ),
        header: vec![
            "mode".into(),
            "FRF peak (Hz)".into(),
            "impacts fitted".into(),
            "f (Hz)".into(),
            "zeta (%)".into(),
        ],
        rows,
        shown_rows: 0,
    };
    (id_table, mean_f)
}

/// Fig. 4: H1 of the fourth floor against the model's accelerance, the
/// estimators at the resonances, and the peaks against Table 1; returns the
/// section and the two curves (frequency Hz, dB) for the model updating.
///
/// Over a screen: Fig. 4's FRF, checks and text in the order the section shows them; each block is one figure, table or paragraph.
fn fig04(
    inputs: &Inputs,
    rec: &Recording,
    id: &ImpactDecays,
    mean_f: &[f64],
    modes: &[frame::LateralMode],
    rep: &mut Vec<ledger::Reproduced>,
) -> anyhow::Result<(Section, Curve, Curve)> {
    let ray = inputs.model().rayleigh;
    let min_averages = published(inputs, "text/frf/min_averages")?;
    let (freq_hz, h1_4) = (&id.frf.h1.freq_hz, &id.frf.h1.h[FLOORS - 1][0]);
    let lines: Vec<usize> = (1..freq_hz.len()).filter(|&k| freq_hz[k] <= 50.0).collect();
    let db = |v: f64| 20.0 * v.max(1e-12).log10();
    let measured: Vec<(f64, f64)> = lines.iter().map(|&k| (freq_hz[k], db(h1_4[k].norm()))).collect();
    let line_hz: Vec<f64> = lines.iter().map(|&k| freq_hz[k]).collect();
    let numerical = accelerance_db(modes, &ray, &line_hz);
    // The measured FRF has the resolution of its Welch segment; the model's
    // is drawn on a grid fine enough for mode 1's half-power band (2 zeta f,
    // about 0.08 Hz, would span under one measured line): 0.01 Hz over the
    // measured band.
    let df_hz = freq_hz.get(1).copied().unwrap_or(0.0) - freq_hz.first().copied().unwrap_or(0.0);
    let f_lo = line_hz.first().copied().unwrap_or(0.01);
    let fine_hz: Vec<f64> = (0..).map(|k| f_lo + 0.01 * f64::from(k)).take_while(|f| *f <= 50.0).collect();
    let numerical_fine = accelerance_db(modes, &ray, &fine_hz);
    let band1_hz =
        modes.first().map_or(0.0, |m| 2.0 * ray.ratio_at(2.0 * std::f64::consts::PI * m.frequency_hz) * m.frequency_hz);
    rep.push(reproduced(
        "text/frf/overlap",
        PAPER_FRF_OVERLAP * 100.0,
        "fig04",
        "crates/identification/src/decay.rs: PAPER_FRF_OVERLAP",
    ));
    // Fig. 4's claim: the FRF's resonances against Table 1. Each peak of
    // |H1| is sought within 3 % of our own STFT frequency of the mode (a
    // window from the data, not from the paper) and refined by a parabola
    // through the log-magnitudes of the three top lines.
    for (m, f) in mean_f.iter().enumerate().take(FLOORS) {
        if let Some(peak) = frf_peak_hz(freq_hz, h1_4, f * 0.97, f * 1.03) {
            rep.push(
                reproduced(
                    format!("claim/fig04/mode{}_peak", m + 1),
                    peak,
                    "fig04",
                    "crates/pipeline/src/stages/table1_identification.rs: frf_peak_hz (|H1| peak, parabolic)",
                )
                .from_emulated(),
            );
        }
    }
    rep.push(
        reproduced(
            "text/frf/min_averages",
            id.frf.averages as f64,
            "fig04",
            "crates/identification/src/spectra.rs: identification::spectra::welch_frfs averages",
        )
        .from_emulated(),
    );
    let fig4 = Section {
        anchor: "fig04".into(),
        beyond_paper: false,
        title: "Fig. 4 — FRFs of the fourth floor".into(),
        status: "reproduced from the EMULATED impact recording".into(),
        paragraphs: vec![format!(
            "H1 = G_fa / G_ff of the fourth-floor acceleration over the hammer force, from the EMULATED impact recording: Hamming window of {} samples ({:.1} s), {} % overlap, {} averages (the paper: 'always higher than {}'); against the numerical accelerance of the chosen model with its Rayleigh damping. The resonances of the first three modes (and the fourth) stand at the frequencies of Table 1. Resolution: the measured H1 has a line every {df_hz:.3} Hz, the segment's; mode 1's half-power band in the model (2 zeta f) is {band1_hz:.3} Hz, {:.1} lines, so the measured peak is cut off and the peaks are read by a parabola through the top three lines (below); the numerical accelerance is drawn every 0.01 Hz, fine enough for its peaks.",
            id.frf.segment,
            id.frf.segment as f64 / rec.meta.sample_rate_hz,
            PAPER_FRF_OVERLAP * 100.0,
            id.frf.averages,
            min_averages,
            band1_hz / df_hz.max(f64::MIN_POSITIVE),
        )],
        tables: vec![fig04_estimators_table(&id.frf, mean_f)],
        figures: vec![FigureRef {
            folded: false,
            figure: Figure {
                name: "fig04-frf-floor4".into(),
                title: "Fig. 4: FRF of the fourth floor, force on the first floor".into(),
                x_label: "frequency (Hz)".into(),
                y_label: "|H| (dB re 1 (m/s^2)/N)".into(),
                series: measured_and_numerical(
                    "H1 measured (lines of the Welch segment)",
                    measured.clone(),
                    "numerical (every 0.01 Hz)",
                    numerical_fine,
                    0,
                ),
                ..Default::default()
            },
            caption: "Fig. 4: FRF of the fourth floor, measured (EMULATED recording, on its Welch lines) against numerical (on a 0.01 Hz grid). What to see: the resonances nearly coincide (the model's modes 1 and 2 lie about 1 % higher, Table 1); the peak heights differ by the damping (the emulated frame has Table 1's experimental damping, the model Rayleigh's, about twice it in modes 3 and 4) and, at mode 1, by the measured lines' resolution (the section's text gives the numbers).".into(),
        }],
        check_prefixes: vec!["text/frf/".into(), "text/modal_test/".into(), "claim/fig04/".into()],
    };
    Ok((fig4, measured, numerical))
}

/// H1, H2 and coherence of the fourth floor at the identified frequencies.
fn fig04_estimators_table(frf: &identification::spectra::WelchFrfs, mean_f: &[f64]) -> Table {
    let o = FLOORS - 1;
    Table {
        name: "fig04-estimators".into(),
        caption: "H1, H2 and coherence of the fourth floor at the identified natural frequencies".into(),
        header: vec![
            "mode".into(),
            "f (Hz)".into(),
            "|H1| ((m/s^2)/N)".into(),
            "|H2| ((m/s^2)/N)".into(),
            "coherence".into(),
        ],
        rows: mean_f
            .iter()
            .enumerate()
            .map(|(m, f)| {
                let k = frf.h1.freq_hz.iter().position(|x| x >= f).unwrap_or(0);
                vec![
                    (m + 1).to_string(),
                    format!("{f:.2}"),
                    format!("{:.3}", frf.h1.h[o][0][k].norm()),
                    format!("{:.3}", frf.h2.h[o][0][k].norm()),
                    format!("{:.4}", frf.coherence[o][k]),
                ]
            })
            .collect(),
        shown_rows: 0,
    }
}

/// Fig. 3: the identified shapes (quadrature part of the FRFs at the
/// identified frequencies) against the model's, and their MAC.
fn fig03(
    spec: &frame::FrameSpec,
    id: &ImpactDecays,
    mean_f: &[f64],
    modes: &[frame::LateralMode],
    rep: &mut Vec<ledger::Reproduced>,
) -> Section {
    let (series, mac_rows, macs) = fig03_shapes(spec, id, mean_f, modes);
    let min_mac = macs.iter().take(3).copied().fold(f64::INFINITY, f64::min);
    rep.push(reproduced(
        "claim/fig03_mac",
        min_mac,
        "fig03",
        "crates/pipeline/src/stages/table1_identification.rs: identification::quality::mac_real of the identified and numerical shapes, modes 1-3",
    ).from_emulated());
    Section {
        anchor: "fig03".into(),
        beyond_paper: false,
        title: "Fig. 3 — vibration modes".into(),
        status: "numerical and identified (EMULATED recording) mode shapes reproduced".into(),
        paragraphs: vec![
            "Numerical shapes: the first three lateral modes of the chosen fixed-base model, scaled to a unit maximum. Identified shapes: the quadrature (imaginary) part of the H1 FRF of each floor at the identified natural frequency, from the EMULATED impact recording, scaled the same way; the base (height 0) is locked. The MAC compares them.".into(),
            "The emulated frame's shapes are those of our numerical model (data/lab/emulator.toml), so a MAC near 1 verifies the shape extraction from raw FRFs, not the paper's measured shapes.".into(),
        ],
        figures: vec![FigureRef {
            folded: false,
            figure: Figure {
                name: "fig03-mode-shapes".into(),
                title: "Fig. 3: lateral mode shapes, fixed base".into(),
                x_label: "normalised lateral displacement (-)".into(),
                y_label: "height above base (m)".into(),
                series, ..Default::default()
            },
            caption: "Fig. 3: first three mode shapes, numerical and identified from the EMULATED impact recording.".into(),
        }],
        tables: vec![Table {
            name: "fig03-mac".into(),
            caption: "MAC of the identified shapes against the numerical ones".into(),
            header: vec!["mode".into(), "identified f (Hz)".into(), "MAC".into()],
            rows: mac_rows,
            shown_rows: 0,
        }],
        check_prefixes: vec!["claim/fig03".into()],
    }
}

/// The shapes of Fig. 3, normalised to a unit maximum (series of the first
/// three modes), with the MAC of each mode (table rows and values).
fn fig03_shapes(
    spec: &frame::FrameSpec,
    id: &ImpactDecays,
    mean_f: &[f64],
    modes: &[frame::LateralMode],
) -> (Vec<Series>, Vec<Vec<String>>, Vec<f64>) {
    let freq_hz = &id.frf.h1.freq_hz;
    let mut series = Vec::new();
    let mut mac_rows = Vec::new();
    let mut macs = Vec::new();
    let mut heights = vec![0.0];
    for h in &spec.storey_heights_m {
        heights.push(heights.last().copied().unwrap_or(0.0) + h);
    }
    for (m, f) in mean_f.iter().enumerate().take(4) {
        let k = freq_hz.iter().position(|x| x >= f).unwrap_or(0);
        let k = if k > 0 && (freq_hz[k] - f).abs() > (freq_hz[k - 1] - f).abs() { k - 1 } else { k };
        let mut exp: Vec<f64> = id.frf.h1.h.iter().map(|h| h[0][k].im).collect();
        let num = &modes[m].floor_shape;
        // Same sign convention as the numerical shape (its top floor positive).
        if exp[FLOORS - 1] * num[FLOORS - 1] < 0.0 {
            exp.iter_mut().for_each(|v| *v = -*v);
        }
        let scale = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let (se, sn) = (scale(&exp), scale(num));
        let value = mac_real(&exp, num);
        mac_rows.push(vec![(m + 1).to_string(), format!("{f:.2}"), format!("{value:.4}")]);
        macs.push(value);
        if m < 3 {
            let mut pn = vec![(0.0, 0.0)];
            pn.extend(num.iter().zip(&heights[1..]).map(|(v, z)| (v / sn, *z)));
            let mut pe = vec![(0.0, 0.0)];
            pe.extend(exp.iter().zip(&heights[1..]).map(|(v, z)| (v / se, *z)));
            // One colour a mode: its numerical line and its identified
            // points (squares) side by side, the MAC between them in the label.
            series.push(Series {
                label: format!("mode {} numerical", m + 1),
                origin: Origin::Numerical,
                style: Style::LineWithMarkers,
                points: pn,
                color: Some(m),
                ..Default::default()
            });
            series.push(Series {
                label: format!("mode {} identified, MAC {value:.3}", m + 1),
                origin: Origin::EmulatedMeasurement,
                style: Style::Squares,
                points: pe,
                color: Some(m),
                ..Default::default()
            });
        }
    }
    (series, mac_rows, macs)
}

/// Fig. 5: the recorded base acceleration through the fixed-base model
/// against the recorded second storey, why they differ, and the model
/// updated to the identified frequencies (its own section).
///
/// Over a screen: Fig. 5's runs, checks and text in the order the section shows them; each block is one figure, table or paragraph.
fn fig05(
    inputs: &Inputs,
    modes: &[frame::LateralMode],
    mean_f: &[f64],
    frf: (Curve, Curve),
    rep: &mut Vec<ledger::Reproduced>,
) -> anyhow::Result<(Section, Section)> {
    let (spec, ray) = (&inputs.model().spec, inputs.model().rayleigh);
    let rb = inputs.recording("random-base.mcap")?;
    let ro = "data/lab/random-base.mcap";
    let ag = &rb.channel_in("base_accel", "m/s^2", ro)?.samples;
    let meas2 = &rb.channel_in("floor2_accel", "m/s^2", ro)?.samples;
    let fixed = model::equations::fixed_base(spec, &ray, model::equations::Discretisation::Levels)?;
    let sim = numerical_absolute_accel(&fixed, 1.0 / rb.meta.sample_rate_hz, ag)?;
    let num2: Vec<f64> = sim.iter().map(|a| a[1]).collect();
    let corr = correlation(meas2, &num2);
    let nrmse = (meas2.iter().zip(&num2).map(|(a, b)| (a - b).powi(2)).sum::<f64>()
        / meas2.iter().map(|a| a * a).sum::<f64>())
    .sqrt();
    let dt_rb = 1.0 / rb.meta.sample_rate_hz;
    let (fe, corr_own, corr_model_f) = fig05_why(inputs, modes, dt_rb, ag, meas2)?;
    rep.push(reproduced("claim/fig05_correlation", corr, "fig05", "crates/pipeline/src/stages/table1_identification.rs: correlation of the measured and numerical second-storey accelerations over the whole record").from_emulated());
    let (t0, t1) = (10.0, 12.0);
    let window = |v: &[f64]| -> Vec<(f64, f64)> {
        v.iter()
            .enumerate()
            .map(|(i, a)| (i as f64 / rb.meta.sample_rate_hz, *a))
            .filter(|(t, _)| *t >= t0 && *t <= t1)
            .collect()
    };
    let cmp = Comparisons {
        dt_s: dt_rb,
        ag,
        meas2,
        paper2: &num2,
        corr_paper: corr,
        window_s: (t0, t1),
        frf_measured: frf.0,
        frf_paper: frf.1,
    };
    let paper_e_gpa = (published(inputs, "text/frame/E")?, published(inputs, "text/flexural/modulus")?);
    let updating = model_updating(spec, &ray, mean_f, &cmp, paper_e_gpa, rep)?;
    let (base_table, base_text) = base_excited_modes(inputs, &rb, ro)?;
    let fig5 = Section {
        anchor: "fig05".into(),
        beyond_paper: false,
        title: "Fig. 5 — acceleration response of the second storey".into(),
        status: "reproduced against the EMULATED random base recording".into(),
        paragraphs: vec![
            format!(
                "The recorded (EMULATED) base acceleration drives the numerical fixed-base model (exact first-order-hold solution); its second-storey absolute acceleration against the recorded one. Over the whole {:.0} s record: correlation coefficient {corr:.4}, normalised rms difference {nrmse:.3}. The difference is what separates the emulated frame (experimental frequencies and damping of Table 1) from the numerical model (its own frequencies, Rayleigh damping), plus sensor noise. Measured: a modal model with the emulated frame's own frequencies and damping (data/lab/emulator.toml) and our shapes gives a correlation of {corr_own:.4} with the recording (what is left is the sensors' noise and the modes above the fourth); with our model's frequencies and the emulated damping, {corr_model_f:.4}. The frequencies carry the difference: our model's are {:.2} % and {:.2} % higher in modes 1 and 2, and with damping of about 0.5 % a resonance shifted by more than its half-power bandwidth drifts out of phase over the record.",
                rb.len() as f64 / rb.meta.sample_rate_hz,
                100.0 * (modes[0].frequency_hz / fe[0] - 1.0),
                100.0 * (modes[1].frequency_hz / fe[1] - 1.0)
            ),
            base_text,
        ],
        figures: vec![FigureRef {
            folded: false,
            figure: Figure {
                name: "fig05-second-storey".into(),
                title: "Fig. 5: second-storey acceleration, random base excitation".into(),
                x_label: "time (s)".into(),
                y_label: "absolute acceleration (m/s^2)".into(),
                series: measured_and_numerical(
                    "floor 2 measured",
                    window(meas2),
                    "floor 2 numerical",
                    window(&num2),
                    0,
                ),
                ..Default::default()
            },
            caption: format!(
                "Fig. 5: second-storey acceleration between {t0} and {t1} s, measured (EMULATED recording) against numerical."
            ),
        }],
        tables: vec![base_table],
        check_prefixes: vec!["claim/fig05".into()],
    };
    Ok((fig5, updating))
}

/// The random base recording identified as the base-excited test it is
/// (`cargo xtask identify data/lab/random-base.mcap --base base_accel`),
/// beside the emulated frame's own modes (data/lab/emulator.toml): a known
/// answer for the base-excitation path, on EMULATED data.
fn base_excited_modes(inputs: &Inputs, rb: &Recording, origin: &str) -> anyhow::Result<(Table, String)> {
    let emu = inputs.emulator()?;
    let (fe, ze) = (&emu.si.frequency_hz, &emu.si.damping);
    let options = identify_workflow::Options { base: Some("base_accel".into()), ..Default::default() };
    let a = identify_workflow::identify(
        vec![(origin.to_string(), identify_workflow::Loaded::Series(recording::LabSeries::of(rb.clone())))],
        &options,
    )?;
    let rows: Vec<Vec<String>> = fe
        .iter()
        .zip(ze)
        .enumerate()
        .map(|(k, (f, z))| {
            let m = a.modes.iter().min_by(|p, q| (p.frequency_hz - f).abs().total_cmp(&(q.frequency_hz - f).abs()));
            let (fi, zi, mpc) = m.map_or(("-".into(), "-".into(), "-".into()), |m| {
                (format!("{:.3}", m.frequency_hz), format!("{:.3}", m.damping_percent), format!("{:.3}", m.mpc))
            });
            vec![(k + 1).to_string(), format!("{f:.2}"), fi, format!("{:.2}", 100.0 * z), zi, mpc]
        })
        .collect();
    let table = Table {
        name: "fig05-base-excited-modes".into(),
        caption: format!(
            "The EMULATED random base recording identified as a base-excited test (`cargo xtask identify {origin} --base base_accel`: each floor's acceleration relative to the base over the base's, Welch H1, LSCF/LSFD) beside the emulated frame's own modes (data/lab/emulator.toml, Table 1's experimental values as the emulator's input)"
        ),
        header: ["mode", "f emulated (Hz)", "f identified (Hz)", "zeta emulated (%)", "zeta identified (%)", "MPC"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        rows,
        shown_rows: 0,
    };
    let df = a.frfs.as_ref().map_or(f64::NAN, |s| s.freq_hz[1] - s.freq_hz[0]);
    anyhow::ensure!(df.is_finite() && df > 0.0, "{origin}: the base-excited FRFs have no line spacing");
    let text = format!(
        "The same recording is a base-excited test, and the tool identifies it as one (table below): {}. It is a known answer for the base-excitation path of `identify`, not a reproduction of the paper: the emulated frame's modes are the emulator's inputs. The frequencies agree to the third decimal; the damping ratios come out higher, most in mode 1 (whose half-power bandwidth, 2 zeta f = {:.3} Hz, spans {:.1} lines of the Welch segments): a Welch H1 widens a resonance that few lines resolve.",
        a.estimator_summary(),
        2.0 * ze[0] * fe[0],
        2.0 * ze[0] * fe[0] / df
    );
    Ok((table, text))
}

/// Why Fig. 5's correlation is what it is: the same comparison with a
/// modal model of the emulated frame's own frequencies and damping
/// (data/lab/emulator.toml: Table 1's experimental values) and the model's
/// shapes, and with the model's frequencies but the emulated damping.
/// Returns the emulated frequencies, Hz, and the two correlations.
fn fig05_why(
    inputs: &Inputs,
    modes: &[frame::LateralMode],
    dt_rb: f64,
    ag: &[f64],
    meas2: &[f64],
) -> anyhow::Result<(Vec<f64>, f64, f64)> {
    let emu = inputs.emulator()?;
    let (fe, ze) = (&emu.si.frequency_hz, &emu.si.damping);
    let own: Vec<(f64, f64)> = fe.iter().copied().zip(ze.iter().copied()).collect();
    let model_f: Vec<(f64, f64)> =
        modes.iter().take(fe.len()).map(|m| m.frequency_hz).zip(ze.iter().copied()).collect();
    let corr_own = correlation(meas2, &modal_floor_accel(modes, &own, 1, dt_rb, ag)?);
    let corr_model_f = correlation(meas2, &modal_floor_accel(modes, &model_f, 1, dt_rb, ag)?);
    Ok((fe.clone(), corr_own, corr_model_f))
}

/// The section of Table 1's experimental columns.
fn table1_extra(tables: Vec<Table>, lscf_text: String, shapes: FigureRef) -> Section {
    Section {
        anchor: "table1-identification".into(),
        beyond_paper: false,
        title: "Table 1 (experimental columns) — identification from the impact recording".into(),
        status: "reproduced from the EMULATED impact recording".into(),
        paragraphs: vec![
            "The experimental columns of Table 1, identified from data/lab/impact.mcap: impacts found on the hammer channel, resonances from the peaks of the summed H1 FRFs, then at every impact and for every mode the STFT free-decay fit (1 s Hann frames every 0.1 s at the mode's line, ln-magnitude fitted while above 5 % of its first value; Bucher 2001) on the floor that responds most. Mean and standard deviation over impacts.".into(),
            "The emulated frame has Table 1's experimental frequencies and damping ratios, with impact-to-impact spreads of the ± columns (data/lab/emulator.toml). These checks therefore verify that the identification recovers the properties of the structure that produced the recording, within the scatter the paper reports; they do not re-measure the paper's frame.".into(),
            lscf_text,
        ],
        figures: vec![shapes],
        tables,
        check_prefixes: vec!["table1/mode1/f_exp".into(), "table1/mode2/f_exp".into(), "table1/mode3/f_exp".into(), "table1/mode4/f_exp".into(), "table1/mode1/zeta_exp".into(), "table1/mode2/zeta_exp".into(), "table1/mode3/zeta_exp".into(), "table1/mode4/zeta_exp".into()],
    }
}

/// The absolute acceleration of floor `floor` (0-based) of a modal model:
/// the shapes and participation factors of `modes` with the frequencies (Hz)
/// and damping ratios of `modal`, each mode's q'' + 2 zeta w q' + w^2 q =
/// -Gamma a_g solved exactly (first-order hold), under the base
/// acceleration `ag` sampled at `dt` s.
fn modal_floor_accel(
    modes: &[frame::LateralMode],
    modal: &[(f64, f64)],
    floor: usize,
    dt: f64,
    ag: &[f64],
) -> anyhow::Result<Vec<f64>> {
    let mut out: Vec<f64> = ag.to_vec();
    for (m, (f, z)) in modes.iter().zip(modal) {
        let w = 2.0 * std::f64::consts::PI * f;
        let s = dynamics::Structure {
            mass: nalgebra::DMatrix::from_element(1, 1, 1.0),
            damping: nalgebra::DMatrix::from_element(1, 1, 2.0 * z * w),
            stiffness: nalgebra::DMatrix::from_element(1, 1, w * w),
            gamma: nalgebra::DVector::from_element(1, m.participation),
            bearing: None,
        };
        // The modal "absolute" output is q'' + Gamma a_g; the floor gets
        // phi (q''), and the ground's own a_g once.
        for (o, (q, a)) in out.iter_mut().zip(numerical_absolute_accel(&s, dt, ag)?.iter().zip(ag)) {
            *o += m.floor_shape[floor] * (q[0] - m.participation * a);
        }
    }
    Ok(out)
}

/// The frequency (Hz) of the largest |h| within [lo, hi], refined by a
/// parabola through the log-magnitudes of it and its two neighbours.
fn frf_peak_hz(freq_hz: &[f64], h: &[nalgebra::Complex<f64>], lo: f64, hi: f64) -> Option<f64> {
    let k = (1..freq_hz.len().saturating_sub(1))
        .filter(|&k| freq_hz[k] >= lo && freq_hz[k] <= hi)
        .max_by(|&a, &b| h[a].norm().total_cmp(&h[b].norm()))?;
    let (a, b, c) = (h[k - 1].norm().ln(), h[k].norm().ln(), h[k + 1].norm().ln());
    let den = a - 2.0 * b + c;
    let shift = if den < 0.0 { (0.5 * (a - c) / den).clamp(-0.5, 0.5) } else { 0.0 };
    Some(freq_hz[k] + shift * (freq_hz[k + 1] - freq_hz[k]))
}

/// The paper's (EMULATED) impact recording through both methods: the STFT
/// free decay of Table 1 (Bucher 2001), as `id` holds it, and LSCF/LSFD on
/// the H1 averaged over the hits, through `cargo xtask identify`'s path.
fn lscf_beside_stft(
    inputs: &Inputs,
    rec: &Recording,
    origin: &str,
    id: &ImpactDecays,
) -> anyhow::Result<(Table, String, FigureRef)> {
    let options = identify_workflow::Options {
        force: Some("hammer_force".into()),
        band_hz: Some((2.0, 50.0)),
        ..Default::default()
    };
    let a = identify_workflow::identify(
        vec![(origin.to_string(), identify_workflow::Loaded::Series(recording::LabSeries::of(rec.clone())))],
        &options,
    )?;
    let pm = |v: f64, sd: Option<f64>| format!("{v:.3} ± {}", sd.map_or("-".into(), |s| format!("{s:.3}")));
    let rows = (0..a.modes.len().max(id.per_impact.len()))
        .map(|m| {
            let (sf, sz) = id.per_impact.get(m).map_or(("-".into(), "-".into()), |fits| {
                let (fm, fsd) = mean_std(&fits.iter().map(|x| x.0).collect::<Vec<_>>());
                let (zm, zsd) = mean_std(&fits.iter().map(|x| 100.0 * x.1).collect::<Vec<_>>());
                (pm(fm, Some(fsd)), pm(zm, Some(zsd)))
            });
            let (lf, lz, q) = a.modes.get(m).map_or(("-".into(), "-".into(), "-".into()), |md| {
                (
                    pm(md.frequency_hz, md.frequency_sd_hz),
                    pm(md.damping_percent, md.damping_sd_percent),
                    format!("{:.3} / {:.1}", md.mpc, md.mpd_deg),
                )
            });
            vec![(m + 1).to_string(), sf, sz, lf, lz, q]
        })
        .collect();
    let table = Table {
        name: "table1-stft-and-lscf".into(),
        caption: format!(
            "The EMULATED impact recording ({origin}) by the paper's STFT free-decay method (the columns checked against Table 1 above) and by LSCF/LSFD on the H1 averaged over the hits (band 2-50 Hz, `cargo xtask identify {origin} --force hammer_force --band 2:50`); mean ± standard deviation over the impacts"
        ),
        header: ["mode", "STFT f (Hz)", "STFT zeta (%)", "LSCF f (Hz)", "LSCF zeta (%)", "LSCF MPC / MPD (deg)"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        rows,
        shown_rows: 0,
    };
    let text = format!(
        "The same recording through the parametric estimator of the section 'Identification on real measurements': {} of {} hits used; LSCF chose {} modes in 2-50 Hz, synthesis error {:.2} %. The STFT method stays the one Table 1's experimental columns are checked on.",
        a.hits.iter().filter(|h| h.rejected.is_none()).count(),
        a.hits.len(),
        a.modes.len(),
        100.0 * a.estimator.synthesis_error
    );
    let geometry = "lab/geometry.toml";
    let shown = inputs.shown(geometry);
    let g = params::GeometryFile::parse(&inputs.read_text(geometry)?, &shown)?;
    let shapes = FigureRef {
        folded: true,
        figure: identify_workflow::shape_drawing::shape_figure(
            "table1-shapes",
            "Mode shapes on the structure: the frame's impact test by LSCF/LSFD (EMULATED recording)",
            &a,
            &g,
            &shown,
        )?,
        caption: format!(
            "The four bending modes that LSCF/LSFD finds in the EMULATED impact recording, drawn on the frame from {shown} (the storey heights of Section 3.2; the width is assumed, for the drawing only), at rest in grey: the real parts of the normalised residues at the four floors' accelerometers, the base fixed. The interactive figure animates each mode. `cargo xtask identify {origin} --force hammer_force --band 2:50 --plots PREFIX --geometry data/{geometry}` draws the same."
        ),
    };
    Ok((table, text, shapes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frf_peak_between_lines() {
        // An SDOF accelerance at 6.83 Hz, 0.6 % damping, on 0.122 Hz lines:
        // the parabola puts the peak within a twentieth of a line.
        let (fr, z, df) = (6.83, 0.006, 500.0 / 4096.0);
        let freq: Vec<f64> = (0..200).map(|k| k as f64 * df).collect();
        let h: Vec<nalgebra::Complex<f64>> = freq
            .iter()
            .map(|f| {
                let (w, wr) = (2.0 * std::f64::consts::PI * f, 2.0 * std::f64::consts::PI * fr);
                nalgebra::Complex::new(-w * w, 0.0) / nalgebra::Complex::new(wr * wr - w * w, 2.0 * z * wr * w)
            })
            .collect();
        let p = frf_peak_hz(&freq, &h, 6.5, 7.2).unwrap();
        assert!((p - fr).abs() < 0.05 * df, "{p} vs {fr}");
    }
}
