//! The real shake-table frame of data/measured/mdof_mini_shake_table_flex3
//! (a flexible 3-storey model, one file per sensor, five events) identified
//! three ways through `cargo xtask identify`'s path, for the section
//! "Identification on real measurements": base excitation from each
//! synchronised event, the free decays after the table stops, output-only
//! from the unsynchronised event; their agreement; a multi-setup test made
//! of two events' sensors, merged on a reference; and pyOMA2's SSI-cov on
//! the same data (data/measured/pyoma2.json, written by
//! tests/pyoma/compare.py --record).

use report::{FigureRef, Table};

use crate::Inputs;
use identification::Analysis;
use identify_workflow::{Options, identify, load_bytes, stabilisation_figure};

const DIR: &str = "measured/mdof_mini_shake_table_flex3";
const SENSORS: [&str; 4] = ["ground", "floor1", "floor2", "floor3"];
/// The events whose sensors share one clock, and the one whose do not.
const SYNCHRONISED: [&str; 4] = ["northridge", "sine_1_0", "sine_1_5", "sine_2_0"];
const UNSYNCHRONISED: &str = "bonus_event";

/// One identification of one event: its label, the command a user types,
/// and the analysis or the error it ends in.
struct Run {
    event: &'static str,
    method: &'static str,
    command: String,
    result: Result<Analysis, String>,
}

fn files(event: &str) -> Vec<String> {
    SENSORS.iter().map(|s| format!("{DIR}/flex3_{event}_{s}.csv")).collect()
}

fn run(
    inputs: &Inputs,
    event: &'static str,
    method: &'static str,
    options: &Options,
    flags: &str,
) -> anyhow::Result<Run> {
    let mut loaded = Vec::new();
    for f in files(event) {
        let shown = inputs.shown(&f);
        let bytes = inputs.read_bytes(&f)?;
        loaded.push((shown.clone(), load_bytes(&bytes, std::path::Path::new(&shown), options)?));
    }
    Ok(Run {
        event,
        method,
        command: format!("cargo xtask identify data/{DIR}/flex3_{event}_*.csv {flags}"),
        result: identify(loaded, options).map_err(|e| e.to_string()),
    })
}

/// The lateral modes as the base-excitation runs give them: the three
/// frequencies every synchronised event's base run reports within 5 % of
/// the others' (the frame has three storeys), averaged over the events.
fn lateral_modes(runs: &[Run]) -> Vec<f64> {
    let base: Vec<&Analysis> =
        runs.iter().filter(|r| r.method == "base excitation").filter_map(|r| r.result.as_ref().ok()).collect();
    let Some(first) = base.first() else { return Vec::new() };
    first
        .modes
        .iter()
        .filter_map(|m| {
            let near: Vec<f64> =
                base.iter().filter_map(|a| nearest(a, m.frequency_hz, 0.05).map(|n| n.frequency_hz)).collect();
            (near.len() == base.len()).then(|| near.iter().sum::<f64>() / near.len() as f64)
        })
        .take(3)
        .collect()
}

fn nearest(a: &Analysis, f: f64, rel: f64) -> Option<&identification::ModeRow> {
    a.modes
        .iter()
        .filter(|m| (m.frequency_hz / f - 1.0).abs() <= rel)
        .min_by(|p, q| (p.frequency_hz - f).abs().total_cmp(&(q.frequency_hz - f).abs()))
}

/// The selector as a reading: every time-domain run (free decays, output
/// only) again with the chain selector, beside the default clusters, on
/// the lateral modes.
fn selector_reading(inputs: &Inputs, runs: &[Run], lateral: &[f64]) -> anyhow::Result<(String, Table)> {
    use identification::pole_clusters::Selector;
    let mut rows = Vec::new();
    let mut worst: f64 = 0.0;
    for r in runs.iter().filter(|r| r.method != "base excitation") {
        let options = match r.method {
            "output-only" => Options { channels: Some("*:acc_x".into()), output_only: true, ..Options::default() },
            _ => Options {
                base: Some("ground:acc_x".into()),
                channels: Some("*:acc_x".into()),
                free_decays: true,
                ..Options::default()
            },
        };
        let chains = run(inputs, r.event, r.method, &Options { selector: Selector::Chains, ..options }, "")?;
        let mut row = vec![r.method.to_string(), r.event.to_string()];
        for a in [&r.result, &chains.result] {
            row.push(a.as_ref().map_or_else(|e| format!("error: {e}"), |a| a.modes.len().to_string()));
        }
        for &f in lateral {
            let pick = |a: &Result<Analysis, String>| {
                a.as_ref().ok().and_then(|a| nearest(a, f, 0.05)).map(|m| m.frequency_hz)
            };
            let (c, h) = (pick(&r.result), pick(&chains.result));
            row.push(match (c, h) {
                (Some(c), Some(h)) => {
                    worst = worst.max((c / h - 1.0).abs());
                    format!("{c:.3} / {h:.3}")
                }
                _ => format!(
                    "{} / {}",
                    c.map_or("-".into(), |c| format!("{c:.3}")),
                    h.map_or("-".into(), |h| format!("{h:.3}"))
                ),
            });
        }
        rows.push(row);
    }
    let mut header: Vec<String> =
        ["method", "event", "modes (clusters)", "modes (chains)"].iter().map(|s| s.to_string()).collect();
    header.extend((1..=lateral.len()).map(|k| format!("f{k} clusters / chains (Hz)")));
    let text = format!(
        "How the modes are chosen from the stabilisation diagram is a reading. The default clusters the diagram's stable poles (`identification::pole_clusters`: average-linkage hierarchical clustering on |d lambda| / |lambda| + 1 - MAC, after Magalhães et al. 2009 and Neu et al. 2017, cut where the stability criteria stop calling two poles one mode, two poles of one order never one mode); the alternative links poles order to order into chains and counts their stable links (`identification::stabilisation::select`, `--selector chains`). On the shake-table frame's time-domain runs the two give the lateral modes within {:.2} % of each other (the table). On synthetic records of two modes closer than one half-power bandwidth (0.8 % apart, shapes of MAC 0.5) both selectors and the local-share rule leave exactly the three modes (tests).",
        100.0 * worst
    );
    Ok((
        text,
        Table {
            name: "measured-shake-table-selectors".into(),
            caption: "The shake-table frame's time-domain runs with the two selectors: modes reported, and each lateral mode by clusters (the default) and by chains".into(),
            header,
            rows,
            shown_rows: 0,
        },
    ))
}

/// The subsection's paragraphs, tables and figures.
///
/// Over a screen: the shake-table section's three identifications (base-excited, output-only, multi-setup) and their comparisons, in the order the section shows them.
pub fn section_parts(inputs: &Inputs) -> anyhow::Result<(Vec<String>, Vec<Table>, Vec<FigureRef>)> {
    let base = |free: bool| Options {
        base: Some("ground:acc_x".into()),
        channels: Some("*:acc_x".into()),
        free_decays: free,
        ..Options::default()
    };
    let mut runs = Vec::new();
    for e in SYNCHRONISED {
        runs.push(run(inputs, e, "base excitation", &base(false), "--base ground:acc_x --channels '*:acc_x'")?);
    }
    for e in SYNCHRONISED {
        runs.push(run(
            inputs,
            e,
            "free decay after the table stops",
            &base(true),
            "--base ground:acc_x --channels '*:acc_x' --free-decays",
        )?);
    }
    let oo = Options { channels: Some("*:acc_x".into()), output_only: true, ..Options::default() };
    runs.push(run(inputs, UNSYNCHRONISED, "output-only", &oo, "--channels '*:acc_x' --output-only")?);
    let lateral = lateral_modes(&runs);
    let mut rows = Vec::new();
    for r in &runs {
        let mut row = vec![r.method.to_string(), r.event.to_string()];
        match &r.result {
            Ok(a) => {
                for &f in &lateral {
                    match nearest(a, f, 0.05) {
                        Some(m) => row.extend([format!("{:.3}", m.frequency_hz), format!("{:.2}", m.damping_percent)]),
                        None => row.extend(["-".into(), "-".into()]),
                    }
                }
                row.push(format!("{} ({:.1} %)", a.modes.len(), 100.0 * a.estimator.synthesis_error));
            }
            Err(e) => {
                row.extend(std::iter::repeat_n("-".to_string(), 2 * lateral.len()));
                row.push(format!("error: {e}"));
            }
        }
        rows.push(row);
    }
    // The spread of each lateral mode over every run that reports it.
    let mut spread = Vec::new();
    for (k, &f) in lateral.iter().enumerate() {
        let fs: Vec<f64> = runs
            .iter()
            .filter_map(|r| r.result.as_ref().ok())
            .filter_map(|a| nearest(a, f, 0.05))
            .map(|m| m.frequency_hz)
            .collect();
        let zs: Vec<f64> = runs
            .iter()
            .filter_map(|r| r.result.as_ref().ok())
            .filter_map(|a| nearest(a, f, 0.05))
            .map(|m| m.damping_percent)
            .collect();
        let (lo, hi) = (fs.iter().copied().fold(f64::INFINITY, f64::min), fs.iter().copied().fold(0.0, f64::max));
        let (zlo, zhi) = (zs.iter().copied().fold(f64::INFINITY, f64::min), zs.iter().copied().fold(0.0, f64::max));
        spread.push(format!(
            "mode {} {:.2}-{:.2} Hz ({:.1} % of its mean) and {:.2}-{:.2} % damping over {} runs",
            k + 1,
            lo,
            hi,
            100.0 * (hi - lo) / f,
            zlo,
            zhi,
            fs.len()
        ));
    }
    let mut header: Vec<String> = vec!["method".into(), "event".into()];
    for k in 1..=lateral.len() {
        header.push(format!("f{k} (Hz)"));
        header.push(format!("zeta{k} (%)"));
    }
    header.push("modes reported (synthesis error)".into());
    let table = Table {
        name: "measured-shake-table-agreement".into(),
        caption: format!(
            "Real shake-table frame (data/{DIR}): its three lateral modes identified three ways, event by event (the nearest reported mode within 5 %; '-': none there)"
        ),
        header,
        rows,
        shown_rows: 0,
    };
    let commands: Vec<String> = runs.iter().map(|r| format!("`{}`", r.command)).collect();
    let mut paragraphs = vec![
        format!(
            "Real shake-table frame (mdof, UC Berkeley teaching material, BSD-2-Clause; data/{DIR}/SOURCE.md): a flexible 3-storey model on a mini shake table, an Xsens DOT IMU on the table and on each floor at 120 Hz, one file per sensor (`time [s],sample_time_fine [us],acc_x [m/s^2],acc_y [m/s^2],acc_z [m/s^2]`), read exactly as they are: the sensors' clock column (us) is converted to s and kept, the files of an event are joined on their time columns (some start one sample later than others), and names repeat, so channels are `FILESTEM:acc_x`. Three ways, each the command shown: (1) base excitation, the table's x acceleration the input, each floor's acceleration relative to it over it (Welch H1), LSCF/LSFD in the accelerance form; (2) the free decay after the table stops (ERA on the decay of every floor; the paper's STFT beside it); (3) output-only covariance-driven SSI on the bonus event, whose sensors' clocks are not synchronised (so its shapes are complex: MPC 0.2-0.8, a delay per channel). No reference values are published for this frame; what can be checked is the agreement between events and methods: {}.",
            spread.join("; ")
        ),
        format!("Commands: {}.", commands.join("; ")),
    ];
    // The free decays show the amplitude dependence of a real frame.
    if let Some(Ok(a)) =
        runs.iter().find(|r| r.method.starts_with("free decay") && r.event == "sine_1_0").map(|r| &r.result)
        && !a.stft.is_empty()
    {
        paragraphs.push(format!(
            "The free decays are not those of a linear frame: after the 1.0 sine, ERA finds the first mode as two poles {} Hz apart (one heavily, one lightly damped), what a frequency that depends on the amplitude gives (the frame is not linear at these amplitudes); the paper's STFT on the same decay gives {:.3} Hz and {:.2} % for the first line. Base excitation, which averages over the whole event, gives one pole.",
            near_pair(a).map_or("-".into(), |d| format!("{d:.3}")),
            a.stft[0].frequency_hz,
            a.stft[0].damping_percent
        ));
    }
    if let Some(Ok(a)) = runs.iter().find(|r| r.method == "output-only").map(|r| &r.result)
        && !a.fdd.is_empty()
    {
        let v = |x: Option<f64>, d: usize| x.map_or("-".to_string(), |x| format!("{x:.d$}"));
        paragraphs.push(format!(
            "The output-only run's settings, as the tool chose them from the data (`identification::ambient_choices`): {}. Its modal uncertainty (`identification::subspace_uncertainty`): {}. It also gives FDD and EFDD at each SSI-cov mode (Brincker et al. 2001; the first singular value of the Welch spectral matrix, and its SDOF bell back in the time domain): {}. EFDD's damping is given only where SSI-cov's half-power band spans at least one line of the Welch spectrum (a \"-\" says the record's lines are too coarse for the bell, and the run's warning by how much), and a warning names any mode where the two dampings lie further apart than their uncertainty: EFDD's 40 % (its error on the synthetic shear building) and three of SSI-cov's standard deviations, or, where the record is too short for SSI-cov's own, a factor 2.",
            a.choices.as_deref().unwrap_or("none recorded"),
            a.uncertainty.as_deref().unwrap_or("none computed"),
            a.fdd
                .iter()
                .map(|f| format!(
                    "mode {} FDD {:.3} Hz, EFDD {} Hz and {} %, MAC with SSI-cov {:.3}",
                    f.mode,
                    f.fdd_hz,
                    v(f.efdd_hz, 3),
                    v(f.efdd_damping_percent, 2),
                    f.mac_with_ssi
                ))
                .collect::<Vec<_>>()
                .join("; ")
        ));
    }
    paragraphs.push(clock_paragraph(&runs));
    let mut figures = Vec::new();
    for r in &runs {
        let Ok(a) = &r.result else { continue };
        if (r.method == "base excitation" && r.event == "northridge") || r.method == "output-only" {
            let key = if r.method == "output-only" { "output-only" } else { "base" };
            figures.push(FigureRef {
                folded: false,
                figure: stabilisation_figure(
                    &format!("measured-shake-table-{key}-stabilisation"),
                    &format!("Stabilisation diagram: shake-table frame, {} ({})", r.method, r.event),
                    a,
                ),
                caption: format!(
                    "Real shake-table frame, {} of the {} event: every physical pole of every model order by its stability against the previous order; the chosen poles ringed.",
                    r.method, r.event
                ),
            });
        }
    }
    let geometry = format!("{DIR}/geometry.toml");
    if let Some(Ok(a)) =
        runs.iter().find(|r| r.method == "base excitation" && r.event == "northridge").map(|r| &r.result)
    {
        let shown = inputs.shown(&geometry);
        let g = params::GeometryFile::parse(&inputs.read_text(&geometry)?, &shown)?;
        figures.push(FigureRef {
            folded: false,
            figure: identify_workflow::shape_drawing::shape_figure(
                "measured-shake-table-shapes",
                "Mode shapes on the structure: shake-table frame, base excitation (northridge)",
                a,
                &g,
                &shown,
            )?,
            caption: format!(
                "Real shake-table frame, base excitation of the Northridge event (sensors on one clock): each mode's shape (the real part of its normalised residues at the floors' x channels) drawn on the frame from {shown} (storeys of 6 in, as SOURCE.md gives them; the width is assumed, for the drawing only), at rest in grey. The interactive figure animates each mode. `cargo xtask identify data/{DIR}/flex3_northridge_*.csv --base ground:acc_x --channels '*:acc_x' --plots PREFIX --geometry data/{geometry}` draws the same."
            ),
        });
    }
    let mut tables = vec![table];
    let (selector_text, selector_table) = selector_reading(inputs, &runs, &lateral)?;
    paragraphs.push(selector_text);
    tables.push(selector_table);
    let (multi_text, multi_table) = multi_setup(inputs)?;
    paragraphs.push(multi_text);
    tables.push(multi_table);
    if let Some((t, p)) = pyoma_table(inputs)? {
        tables.push(t);
        paragraphs.push(p);
    }
    if let Some((t, p)) = pyoma_uncertainty_table(inputs)? {
        tables.push(t);
        paragraphs.push(p);
    }
    Ok((paragraphs, tables, figures))
}

/// What the modes' phases say of the sensors' clocks, run by run
/// (`identification::clocks`).
fn clock_paragraph(runs: &[Run]) -> String {
    let mut found = Vec::new();
    let mut none = 0;
    for r in runs {
        let Ok(a) = &r.result else { continue };
        if a.clock_offsets.is_empty() {
            none += 1;
        }
        for o in &a.clock_offsets {
            found.push(format!(
                "{} ({}, {}): {:+.1} samples ({:.1} ms) against {}, {:.0} deg of phase left unexplained over {} modes against {:.0} deg without",
                o.channel, r.method, r.event, o.samples, 1e3 * o.offset_s, o.reference, o.residual_deg, o.modes, o.residual_without_deg
            ));
        }
    }
    format!(
        "Clocks, from the modes (`identification::clocks`: a sensor stamped tau late turns every mode's component by -360 f tau degrees, the one phase linear in frequency, so the phases relative to the strongest channel, modulo 180 degrees, are fitted by one delay; reported when it leaves at most 15 deg unexplained, a third of what no delay leaves, over at least 3 modes and half a sample): {}; {} of the {} runs show none, among them every run of the synchronised events. Cross-correlating the records could not tell this from the frame's own lag.",
        if found.is_empty() { "none found".to_string() } else { found.join("; ") },
        none,
        runs.iter().filter(|r| r.result.is_ok()).count()
    )
}

/// The multi-setup check on real data: two set-ups of two sensors each,
/// from two events (Northridge: floors 3 and 1; the 1.0 sine: floors 3
/// and 2), floor 3 the reference, identified output-only and merged;
/// against the output-only identification of all three floors of the
/// Northridge event in one set-up.
fn multi_setup(inputs: &Inputs) -> anyhow::Result<(String, Table)> {
    let oo = Options { channels: Some("*:acc_x".into()), output_only: true, ..Options::default() };
    let load = |names: &[&str]| -> anyhow::Result<Vec<(String, identify_workflow::Loaded)>> {
        names
            .iter()
            .map(|n| {
                let f = format!("{DIR}/flex3_{n}.csv");
                let shown = inputs.shown(&f);
                Ok((shown.clone(), load_bytes(&inputs.read_bytes(&f)?, std::path::Path::new(&shown), &oo)?))
            })
            .collect()
    };
    let setups = vec![
        ("northridge".to_string(), load(&["northridge_floor3", "northridge_floor1"])?),
        ("sine_1_0".to_string(), load(&["sine_1_0_floor3", "sine_1_0_floor2"])?),
    ];
    let (_, merged) = identify_workflow::multi_setup_run::identify_setups(setups, &oo, "*floor3:acc_x")?;
    let whole = identify(load(&["northridge_floor1", "northridge_floor2", "northridge_floor3"])?, &oo)?;
    // A shape over floors 1-3 from channel names ending in `floorN:acc_x`.
    let by_floor = |shape: &[(String, f64, f64)]| -> Option<Vec<identification::Complex<f64>>> {
        (1..=3)
            .map(|k| {
                shape
                    .iter()
                    .find(|(c, ..)| c.ends_with(&format!("floor{k}:acc_x")))
                    .map(|(_, re, im)| identification::Complex::new(*re, *im))
            })
            .collect()
    };
    let mut rows = Vec::new();
    let mut macs = Vec::new();
    for m in merged.modes.iter().filter(|m| m.setups.0 == m.setups.1) {
        let Some(ours) = by_floor(&m.shape) else { continue };
        let Some(w) = nearest(&whole, m.frequency_hz, 0.03) else { continue };
        let Some(theirs) = by_floor(&w.shape) else { continue };
        let mac = identification::quality::mac(&ours, &theirs);
        macs.push(mac);
        rows.push(vec![
            m.mode.to_string(),
            format!("{:.3} ({})", m.frequency_hz, m.frequency_sd_hz.map_or("-".into(), |s| format!("{s:.3}"))),
            format!("{:.2}", m.damping_percent),
            format!("{:.3}", w.frequency_hz),
            format!("{mac:.4}"),
        ]);
    }
    let text = format!(
        "Multi-setup, on real data: two set-ups of two sensors, from two events (Northridge: floors 3 and 1; the 1.0 sine: floors 3 and 2), floor 3 the reference, each identified output-only and merged by `identification::multi_setup` (PoSER: each set-up's shapes scaled onto the first's at the reference; `cargo xtask identify --setup data/{DIR}/flex3_northridge_floor3.csv,data/{DIR}/flex3_northridge_floor1.csv --setup data/{DIR}/flex3_sine_1_0_floor3.csv,data/{DIR}/flex3_sine_1_0_floor2.csv --references '*floor3:acc_x' --channels '*:acc_x' --output-only`). {} modes are in both set-ups; their merged shapes over the three floors against the Northridge event identified with all three floors at once: MAC {}. What the merge cannot check with one reference, it says: {}",
        rows.len(),
        macs.iter().map(|m| format!("{m:.4}")).collect::<Vec<_>>().join(", "),
        merged.warnings.iter().filter(|w| w.starts_with("one reference")).cloned().collect::<Vec<_>>().join(" ")
    );
    let table = Table {
        name: "measured-shake-table-multi-setup".into(),
        caption: "Real shake-table frame, multi-setup: the modes found in both set-ups (merged frequency, and its spread over the two; merged damping), the nearest mode of the three-floor Northridge identification, and the MAC of the merged shape with its shape over floors 1-3".into(),
        header: ["mode", "merged f (Hz) (sd)", "merged zeta (%)", "three floors at once f (Hz)", "MAC"]
            .map(String::from)
            .to_vec(),
        rows,
        shown_rows: 0,
    };
    Ok((text, table))
}

/// The smallest spacing between two reported modes below 5 Hz.
fn near_pair(a: &Analysis) -> Option<f64> {
    let f: Vec<f64> = a.modes.iter().map(|m| m.frequency_hz).filter(|f| *f < 5.0).collect();
    f.windows(2).map(|w| w[1] - w[0]).reduce(f64::min)
}

/// data/measured/pyoma2.json as shown and as JSON, where it exists
/// (tests/pyoma/compare.py --record writes it).
fn pyoma_record(inputs: &Inputs) -> anyhow::Result<Option<(String, serde_json::Value)>> {
    let file = "measured/pyoma2.json";
    if !inputs.exists(file) {
        return Ok(None);
    }
    Ok(Some((inputs.shown(file), serde_json::from_str(&inputs.read_text(file)?)?)))
}

/// pyOMA2 beside ours, from data/measured/pyoma2.json.
fn pyoma_table(inputs: &Inputs) -> anyhow::Result<Option<(Table, String)>> {
    let Some((shown, v)) = pyoma_record(inputs)? else { return Ok(None) };
    let mut rows = Vec::new();
    for (set, modes) in v["sets"].as_object().into_iter().flatten().filter(|(s, _)| *s != "synthetic_uncertainty") {
        for m in modes.as_array().into_iter().flatten() {
            let g = |k: &str| m[k].as_f64();
            let cell = |k: &str, scale: f64, digits: usize| {
                g(k).map_or("-".to_string(), |x| format!("{:.digits$}", x * scale))
            };
            rows.push(vec![
                set.clone(),
                format!("{}", m["mode"]),
                cell("true_hz", 1.0, 4),
                cell("ours_hz", 1.0, 4),
                cell("pyoma_hz", 1.0, 4),
                cell("true_zeta", 100.0, 3),
                cell("ours_zeta", 100.0, 3),
                cell("pyoma_zeta", 100.0, 3),
                g("mac").or(g("mac_ours_true")).map_or("-".into(), |x| format!("{x:.4}")),
            ]);
        }
    }
    anyhow::ensure!(!rows.is_empty(), "{shown}: no set");
    let t = &v["timing"];
    let text = format!(
        "Agreement with an independent output-only estimator: pyOMA2 {} (covariance-driven SSI with the same block rows and orders), run by tests/pyoma/compare.py in CI and recorded in {shown} with `--record`. CI fails when, on the synthetic shear building (simulated there by SciPy's exact zero-order hold, nothing of ours), either estimator is off the known modes by more than 1 % in frequency, 25 % in damping or 0.99 in MAC, or the two differ by more than 0.5 % and 25 %; and when, on the real frame, their frequencies differ by more than 1 % (damping and shapes reported, not enforced: on 2,700 samples of consumer IMUs their order-to-order scatter exceeds any tolerance we could justify). On a tall frame's synthetic ambient test (the rows tall_frame: 11 modes from 1.23 Hz to 13.85 Hz, 6 channels, 120 s at 256 Hz), run with our defaults alone (band, decimation and block rows chosen from the data), CI holds our modes within 1 % of the truth, and pyOMA2's, on the same data decimated to our rate at our block rows and order, within 1 % of ours. EFDD on the synthetic data: frequencies enforced within 1 % of the truth and of each other; damping recorded, not enforced, because both tools' EFDD damping is off the truth, in opposite directions (the rows synthetic_efdd): each mode's half-power band spans 2-7 lines of the 4,096-sample segments, and the bell-and-decrement rules differ. pyOMA2's poles are taken by its own rule (`mpe`, the lowest order where the pole is stable), or at our order where none is; its hard MPC criterion is off, since the bonus event's shapes are complex by the clocks. The benchmark of the issue, {}: ours {:.0} ms, pyOMA2 {:.0} ms ({:.1} x).",
        v["pyoma2"].as_str().unwrap_or("?"),
        t["what"].as_str().unwrap_or("?"),
        1e3 * t["ours_s"].as_f64().unwrap_or(f64::NAN),
        1e3 * t["pyoma2_s"].as_f64().unwrap_or(f64::NAN),
        t["ratio"].as_f64().unwrap_or(f64::NAN)
    );
    anyhow::ensure!(!text.contains("NaN"), "{shown}: a timing is missing");
    Ok(Some((
        Table {
            name: "measured-pyoma2-agreement".into(),
            caption: "Our SSI-cov against pyOMA2's on the same data (synthetic: a 3-storey shear building of known modes under white-noise forces; synthetic_efdd: the same data by both tools' EFDD; tall_frame: a tall frame's synthetic ambient test, our defaults; bonus and northridge: the real shake-table frame, output-only). MAC: ours against the true shape (synthetic), ours against pyOMA2's (real)".into(),
            header: ["set", "mode", "f true (Hz)", "f ours (Hz)", "f pyOMA2 (Hz)", "zeta true (%)", "zeta ours (%)", "zeta pyOMA2 (%)", "MAC"]
                .iter()
                .map(|s| s.to_string())
                .collect(),
            rows,
            shown_rows: 0,
        },
        text,
    )))
}

/// SSI-cov's standard deviations, ours beside pyOMA2's (`calc_unc`), from
/// data/measured/pyoma2.json's set `synthetic_uncertainty`.
fn pyoma_uncertainty_table(inputs: &Inputs) -> anyhow::Result<Option<(Table, String)>> {
    let Some((shown, v)) = pyoma_record(inputs)? else { return Ok(None) };
    let Some(modes) = v["sets"]["synthetic_uncertainty"].as_array() else { return Ok(None) };
    let range: Vec<f64> =
        v["uncertainty_pyoma_order_range_hz"].as_array().into_iter().flatten().filter_map(|x| x.as_f64()).collect();
    anyhow::ensure!(range.len() == 2, "{shown}: uncertainty_pyoma_order_range_hz is not a pair");
    let mut rows = Vec::new();
    for m in modes {
        let g = |k: &str| m[k].as_f64().ok_or_else(|| anyhow::anyhow!("{shown}: synthetic_uncertainty lacks {k}"));
        let (f_ours, f_py, z_ours, z_py) =
            (g("ours_sd_hz")?, g("pyoma_sd_hz")?, g("ours_zeta_sd")?, g("pyoma_zeta_sd")?);
        rows.push(vec![
            format!("{}", m["mode"]),
            format!("{}", m["order"]),
            format!("{:.4}", g("ours_hz")?),
            format!("{f_ours:.2e}"),
            format!("{f_py:.2e}"),
            format!("{:.2}", f_ours / f_py),
            format!("{:.3}", 100.0 * z_ours),
            format!("{:.3}", 100.0 * z_py),
            format!("{:.2}", z_ours / z_py),
        ]);
    }
    anyhow::ensure!(!rows.is_empty(), "{shown}: synthetic_uncertainty holds no mode");
    let text = format!(
        "Modal uncertainty from one record (`identification::subspace_uncertainty`: the record cut into blocks, the covariance of their Hankel matrices propagated to first order through the SVD, the shift equation and the eigenproblem, Reynders, Pintelon & De Roeck 2008), beside pyOMA2's own (`calc_unc`, Döhler & Mevel 2013) on the synthetic shear building, both from 50 blocks at the order ours took each mode from ({shown}). One order's deviation is fragile: pyOMA2's own for mode 3 ranges over {:.4}-{:.4} Hz across orders 20-40 of this record, a factor {:.1}. So CI fails when any of the six deviations differs from pyOMA2's by more than a factor 2, or when their geometric mean ratio, where a wrong formula would show as a bias, is off 1 by more than 20 % (six values scattering by about half that factor average to 8 %); it is {:.3}. Against the truth, the Rust tests hold our deviations of frequency, damping and shape to the scatter over 150 realisations of a two-mode record (within 17 %, three standard errors of that scatter) and each sensitivity to a central difference of the whole realisation (within 1e-6). By default the tool cuts a record into 50 blocks, or fewer so that each holds 40 times the Hankel matrix's largest lag (shorter blocks overstate a shape's deviation: by 23 % at 13 lags on the known case), and prints none where fewer than 10 such blocks fit: the shake-table records above (2,700 samples) are too short for that, so their table's sd columns stay empty.",
        range[0],
        range[1],
        range[1] / range[0],
        v["uncertainty_mean_ratio"].as_f64().unwrap_or(f64::NAN)
    );
    anyhow::ensure!(!text.contains("NaN"), "{shown}: uncertainty_mean_ratio is missing");
    Ok(Some((
        Table {
            name: "measured-pyoma2-uncertainty".into(),
            caption: "SSI-cov's standard deviations of frequency and damping, ours against pyOMA2's on the same synthetic record (3-storey shear building, 40,000 samples, 50 blocks each)".into(),
            header: ["mode", "order", "f (Hz)", "sd f ours (Hz)", "sd f pyOMA2 (Hz)", "ratio", "sd zeta ours (%)", "sd zeta pyOMA2 (%)", "ratio"]
                .iter()
                .map(|s| s.to_string())
                .collect(),
            rows,
            shown_rows: 0,
        },
        text,
    )))
}
