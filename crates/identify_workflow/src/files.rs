//! Modal identification of anyone's measurements, from the bytes of their
//! files to a modal table and its figures: the path `roller-isolation
//! identify` and the reproduction's "Identification on real measurements"
//! share.  The estimators are the crate's other modules; this one decides what
//! the files are (MCAP or CSV, time series or measured FRFs, with the unit
//! rule), which channel is the force, whether the test is an impact or a
//! continuous one, which exponential window an impact test needs, how
//! several files combine (averaged, or joined in a roving test), and what
//! the spread over hits or files is.
//!
//! It opens no file: the caller hands it each file's bytes and name.

use std::path::Path;

pub use crate::request::{IdentifyError, Loaded, MAX_SYNTHESIS_ERROR, MIN_MEAN_COHERENCE, Options, Result};
use crate::request::{input, modal_error};
pub use identification::analysis::{Analysis, FddRow, ModeRow, StftRow};
use identification::forced_series::{Excitation, ForcedSeries, classify};
use identification::hits::{ExpWindow, Hit, ImpactOptions, impact_frfs};
use identification::spectra::{WelchSettings, welch_frfs};
use identification::{C64, FrfKind, FrfSet, ModalOptions};
use recording::Recording;
use report::{Figure, Origin, Series, Style};

/// The units an FRF file may carry: receptance, mobility, accelerance.
const FRF_UNITS: [&str; 3] = ["m/N", "(m/s)/N", "(m/s^2)/N"];

/// A file's bytes as an input: MCAP by the extension of `path`, otherwise
/// CSV (an FRF export or a time series), with the unit rule applied;
/// `path` names it in errors. No I/O.
pub fn load_bytes(bytes: &[u8], path: &Path, options: &Options) -> Result<Loaded> {
    let origin = path.display().to_string();
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    if ext == "mcap" {
        return Ok(Loaded::Series(recording::LabSeries::of(Recording::from_mcap(bytes, &origin)?)));
    }
    let text = std::str::from_utf8(bytes).map_err(|_| input(&origin, "not UTF-8 text (a CSV file was expected)"))?;
    if recording::frf_csv::is_frf_csv(text) {
        let m = recording::frf_csv::parse_frf_csv(text, &origin)?;
        let mut kind = None;
        for (c, u) in m.channels.iter().zip(&m.units) {
            let unit = recording::resolve_unit(&origin, c, u, &options.units, &FRF_UNITS).map_err(|e| match e {
                recording::RecordingError::MissingUnit { .. } => input(&origin, format!("FRF `{c}` has no unit: write it in the header as `{c}_re [(m/s^2)/N]` and `{c}_im [(m/s^2)/N]` (or m/N, (m/s)/N), or pass `--unit {c}=(m/s^2)/N` (`--unit '*=(m/s^2)/N'` for every FRF)")),
                e => e.into(),
            })?;
            let unit = unit.as_str();
            let k = FrfKind::of_frf_unit(unit).ok_or_else(|| {
                input(&origin, format!("FRF `{c}` has unit `{unit}`; accepted: {}", FRF_UNITS.join(", ")))
            })?;
            if kind.is_some_and(|p| p != k) {
                return Err(input(&origin, "FRFs of different kinds in one file"));
            }
            kind = Some(k);
        }
        let h = m.h.iter().map(|ch| ch.iter().map(|(re, im)| C64::new(*re, *im)).collect()).collect();
        return Ok(Loaded::Frf(FrfSet::single_reference(
            m.freq_hz,
            m.channels,
            "reference",
            kind.expect("an FRF file has a channel"),
            h,
        )));
    }
    Ok(Loaded::Series(Recording::from_lab_csv(text, &origin, &options.units)?))
}

/// The record of a recording: the force channel and every response of one
/// motion unit.
/// `channels` (a glob, as `--channels`) selects the responses; one that
/// selects none is an error naming the channels it could have matched.
fn record_of(rec: &Recording, origin: &str, force: Option<&str>, channels: Option<&str>) -> Result<ForcedSeries> {
    let force_name = match force {
        Some(f) => f.to_string(),
        None => {
            let n: Vec<&str> = rec.channels.iter().filter(|c| c.unit == "N").map(|c| c.name.as_str()).collect();
            match n.as_slice() {
                [one] => one.to_string(),
                [] => return Err(input(origin, "no channel in N: name the force channel with --force CHANNEL")),
                _ => {
                    return Err(input(
                        origin,
                        format!(
                            "several channels in N ({}): name the force channel with --force CHANNEL",
                            n.join(", ")
                        ),
                    ));
                }
            }
        }
    };
    let f = rec.channel_in(&force_name, "N", origin)?;
    let resp: Vec<&recording::Channel> =
        rec.channels.iter().filter(|c| c.name != force_name && FrfKind::of_response_unit(&c.unit).is_some()).collect();
    let resp: Vec<&recording::Channel> = match channels {
        None => resp,
        Some(p) => {
            let picked: Vec<&recording::Channel> =
                resp.iter().copied().filter(|c| crate::response_only::glob(p, &c.name)).collect();
            if picked.is_empty() {
                let names: Vec<&str> = resp.iter().map(|c| c.name.as_str()).collect();
                return Err(input(
                    origin,
                    format!("--channels `{p}` matches none of the response channels ({})", names.join(", ")),
                ));
            }
            picked
        }
    };
    let Some(unit) = resp.first().map(|c| c.unit.clone()) else {
        return Err(input(
            origin,
            format!("no response channel (unit m, m/s or m/s^2) besides the force `{force_name}`"),
        ));
    };
    let kind = FrfKind::of_response_unit(&unit).expect("filtered");
    let resp: Vec<&recording::Channel> = resp.into_iter().filter(|c| c.unit == unit).collect();
    Ok(ForcedSeries {
        origin: origin.into(),
        sample_rate_hz: rec.meta.sample_rate_hz,
        force: f.samples.clone(),
        force_name,
        responses: resp.iter().map(|c| c.samples.clone()).collect(),
        response_names: resp.iter().map(|c| c.name.clone()).collect(),
        kind,
    })
}

/// FRFs from the inputs, with the per-hit (or per-file) FRFs behind the
/// spreads, the hits, the window and the default band.
struct Prepared {
    set: FrfSet,
    per_source: Vec<FrfSet>,
    hits: Vec<Hit>,
    tau_s: Option<f64>,
    default_band: Option<(f64, f64)>,
    method: String,
    excitation: String,
    /// Ordinary coherence per output and line, where the test gives one.
    coherence: Option<Vec<Vec<f64>>>,
}

fn prepare(loaded: Vec<(String, Loaded)>, options: &Options) -> Result<Prepared> {
    let all_frf = loaded.iter().all(|(_, l)| matches!(l, Loaded::Frf(_)));
    let any_frf = loaded.iter().any(|(_, l)| matches!(l, Loaded::Frf(_)));
    if any_frf && !all_frf {
        return Err(IdentifyError::Together("FRF files and time series cannot be identified together".into()));
    }
    if all_frf {
        let sets: Vec<FrfSet> =
            loaded.into_iter().map(|(_, l)| if let Loaded::Frf(s) = l { s } else { unreachable!() }).collect();
        let set = combine(&sets, options.roving)?;
        let per_source = if options.roving || sets.len() < 2 { Vec::new() } else { sets };
        return Ok(Prepared {
            set,
            per_source,
            hits: Vec::new(),
            tau_s: None,
            default_band: None,
            method: "measured FRFs".into(),
            excitation: "FRF".into(),
            coherence: None,
        });
    }
    if let Some(base) = options.base.as_deref() {
        let record = crate::response_only::base_record(&loaded, base, options.channels.as_deref(), options.absolute)?;
        let mut p = Notes::default();
        let origin = record.origin.clone();
        let set = continuous_group(std::slice::from_ref(&record), &origin, false, &mut p)?;
        return Ok(Prepared {
            set,
            per_source: Vec::new(),
            hits: Vec::new(),
            tau_s: None,
            default_band: p.default_band,
            method: format!(
                "base excitation: {} acceleration over `{base}`'s, {}",
                if options.absolute { "absolute" } else { "relative (to the base)" },
                p.method.trim_start_matches("continuous excitation: ")
            ),
            excitation: "base".into(),
            coherence: p.coherence,
        });
    }
    let records: Vec<ForcedSeries> = loaded
        .iter()
        .map(|(o, l)| {
            if let Loaded::Series(r) = l {
                record_of(&r.recording, o, options.force.as_deref(), options.channels.as_deref())
            } else {
                unreachable!()
            }
        })
        .collect::<Result<_>>()?;
    let excitation = options.excitation.unwrap_or_else(|| classify(&records[0].force));
    let groups: Vec<Vec<ForcedSeries>> =
        if options.roving { records.into_iter().map(|r| vec![r]).collect() } else { vec![records] };
    let window = exponential_window(&groups, options, excitation)?;
    let mut p = Notes::default();
    let mut sets = Vec::new();
    for g in &groups {
        let origin = g.iter().map(|r| r.origin.as_str()).collect::<Vec<_>>().join(", ");
        sets.push(match excitation {
            Excitation::Impact => impact_group(g, &origin, window, options.roving, sets.len(), &mut p)?,
            Excitation::Continuous => continuous_group(g, &origin, options.roving, &mut p)?,
        });
    }
    Ok(Prepared {
        set: combine(&sets, true)?,
        per_source: p.per_source,
        hits: p.hits,
        tau_s: p.tau_s,
        default_band: p.default_band,
        method: p.method,
        excitation: format!("{excitation:?}").to_lowercase(),
        coherence: if options.roving { None } else { p.coherence },
    })
}

/// What the groups of records add to a [`Prepared`] besides their FRFs.
#[derive(Default)]
struct Notes {
    per_source: Vec<FrfSet>,
    hits: Vec<Hit>,
    tau_s: Option<f64>,
    default_band: Option<(f64, f64)>,
    method: String,
    coherence: Option<Vec<Vec<f64>>>,
}

/// The exponential window of an impact test. A roving test needs one for
/// every file, so that one correction holds: the strongest the files ask for.
fn exponential_window(groups: &[Vec<ForcedSeries>], options: &Options, excitation: Excitation) -> Result<ExpWindow> {
    let exponential = options.exponential.unwrap_or(ExpWindow::Auto);
    Ok(if options.roving && exponential == ExpWindow::Auto && excitation == Excitation::Impact {
        let mut taus = Vec::new();
        for g in groups {
            taus.extend(impact_frfs(g, &ImpactOptions::default()).map_err(modal_error(&g[0].origin))?.tau_s);
        }
        taus.into_iter().reduce(f64::min).map_or(ExpWindow::None, ExpWindow::TauS)
    } else {
        exponential
    })
}

/// The narrower of the band so far and `b`.
fn narrowed(band: Option<(f64, f64)>, b: (f64, f64)) -> Option<(f64, f64)> {
    Some(band.map_or(b, |a| (a.0.max(b.0), a.1.min(b.1))))
}

/// One group of impact records (`file_offset` groups before it): its H1,
/// its hits, window and method noted in `p`.
fn impact_group(
    g: &[ForcedSeries],
    origin: &str,
    common_tau: ExpWindow,
    roving: bool,
    file_offset: usize,
    p: &mut Notes,
) -> Result<FrfSet> {
    let f = impact_frfs(g, &ImpactOptions { exponential: common_tau, ..ImpactOptions::default() })
        .map_err(modal_error(origin))?;
    let used = f.hits.iter().filter(|h| h.rejected.is_none()).count();
    p.method = format!(
        "impact: {used} of {} hits, {} samples a hit ({:.3} s), force window, exponential window {}; H1 averaged over hits",
        f.hits.len(),
        f.record_samples,
        f.record_samples as f64 / g[0].sample_rate_hz,
        f.tau_s.map_or("none".into(), |t| format!("tau = {t:.4} s"))
    );
    p.default_band = narrowed(p.default_band, f.force_band_hz);
    p.tau_s = f.tau_s;
    p.coherence = f.coherence.clone();
    p.hits.extend(f.hits.into_iter().map(|mut h| {
        h.record += file_offset;
        h
    }));
    if !roving {
        p.per_source = f.per_hit;
    }
    Ok(f.h1)
}

/// One group of continuously excited records: its Welch H1 (and each
/// file's, to show their spread), the method noted in `p`.
fn continuous_group(g: &[ForcedSeries], origin: &str, roving: bool, p: &mut Notes) -> Result<FrfSet> {
    let settings = WelchSettings::default();
    let f = welch_frfs(g, &settings).map_err(modal_error(origin))?;
    p.method = format!(
        "continuous excitation: Welch H1, Hamming window of {} samples, {} % overlap, {} averages over {} file(s)",
        f.segment,
        100.0 * settings.overlap,
        f.averages,
        g.len()
    );
    p.default_band = narrowed(p.default_band, f.force_band_hz);
    p.coherence = Some(f.coherence.clone());
    if !roving && g.len() > 1 {
        p.per_source = g
            .iter()
            .map(|r| {
                welch_frfs(std::slice::from_ref(r), &WelchSettings { segment: Some(f.segment), ..settings })
                    .map(|c| c.h1)
            })
            .collect::<Result<_, _>>()
            .map_err(modal_error(origin))?;
    }
    Ok(f.h1)
}

/// Averages FRF sets of the same channels, or (roving) joins their outputs.
fn combine(sets: &[FrfSet], roving: bool) -> Result<FrfSet> {
    let first = &sets[0];
    for s in sets {
        if s.freq_hz.len() != first.freq_hz.len()
            || s.freq_hz.iter().zip(&first.freq_hz).any(|(a, b)| (a - b).abs() > 1e-9 * b.abs().max(1.0))
        {
            return Err(IdentifyError::Together(format!(
                "the files' frequency lines differ ({} lines to {} Hz against {} to {} Hz): sample and cut them alike",
                s.freq_hz.len(),
                s.freq_hz.last().unwrap_or(&0.0),
                first.freq_hz.len(),
                first.freq_hz.last().unwrap_or(&0.0)
            )));
        }
        if s.kind != first.kind {
            return Err(IdentifyError::Together("the files' FRFs are of different kinds".into()));
        }
    }
    if sets.len() == 1 {
        return Ok(first.clone());
    }
    if roving {
        let mut out = first.clone();
        out.outputs.clear();
        out.h.clear();
        for (k, s) in sets.iter().enumerate() {
            for (o, name) in s.outputs.iter().enumerate() {
                out.outputs.push(format!("{}#{}", name, k + 1));
                out.h.push(s.h[o].clone());
            }
        }
        return Ok(out);
    }
    if sets.iter().any(|s| s.outputs != first.outputs) {
        return Err(IdentifyError::Together(
            "the files have different channels: pass --roving to join them, or give files of the same channels to average"
                .into(),
        ));
    }
    let mut out = first.clone();
    for (o, row) in out.h.iter_mut().enumerate() {
        for (i, frf) in row.iter_mut().enumerate() {
            for (k, v) in frf.iter_mut().enumerate() {
                *v = sets.iter().map(|s| s.h[o][i][k]).sum::<C64>() / sets.len() as f64;
            }
        }
    }
    Ok(out)
}

/// The standard deviation where there are at least two estimates.
fn spread(v: &[f64]) -> Option<f64> {
    (v.len() > 1).then(|| identification::stats::mean_std(v).1)
}

/// The identification of inputs already loaded, each with the name it is
/// shown by.
pub fn identify(loaded: Vec<(String, Loaded)>, options: &Options) -> Result<Analysis> {
    let emulated = loaded.iter().any(|(_, l)| matches!(l, Loaded::Series(r) if r.recording.meta.emulated));
    let files: Vec<String> = loaded.iter().map(|(o, _)| o.clone()).collect();
    let conversions: Vec<String> = loaded
        .iter()
        .flat_map(|(o, l)| match l {
            Loaded::Series(r) => r.conversions.iter().map(|c| format!("{o}: {c}")).collect(),
            Loaded::Frf(_) => Vec::new(),
        })
        .collect();
    let fs_hz = loaded.iter().find_map(|(_, l)| match l {
        Loaded::Series(r) => Some(r.recording.meta.sample_rate_hz),
        Loaded::Frf(_) => None,
    });
    // A channel that never moves (a sensor unplugged, a clipped range) gives
    // a mode-shape component of zero that reads as a node.
    let constant: Vec<String> = loaded
        .iter()
        .flat_map(|(o, l)| match l {
            Loaded::Series(r) => r
                .recording
                .channels
                .iter()
                .filter(|c| c.unit != "N" && c.samples.windows(2).all(|w| w[0] == w[1]))
                .map(|c| format!("{o}: channel `{}` is constant ({} throughout): a sensor that never moved; its mode-shape components are zero, not a node", c.name, c.samples.first().copied().unwrap_or(0.0)))
                .collect::<Vec<_>>(),
            Loaded::Frf(_) => Vec::new(),
        })
        .collect();
    let mut a = if options.free_decays
        || (options.base.is_none() && crate::response_only::is_response_only(&loaded, options))
    {
        let mut a = crate::response_only::identify_output_only(&loaded, options)?;
        a.files = files;
        a.emulated = emulated;
        a.conversions = conversions;
        a
    } else {
        forced(loaded, options, files, emulated, conversions)?
    };
    a.warnings.extend(constant);
    // Sensors on clocks that disagree, from the modes' phases (time series only).
    if let Some(fs) = fs_hz {
        a.clock_offsets = identification::clocks::clock_offsets(&a.modes, fs);
        a.warnings.extend(a.clock_offsets.iter().map(identification::clocks::warning));
    }
    Ok(a)
}

/// The forced (and base-excited) tests: FRFs, LSCF, LSFD; the band
/// checked, the model fitted and judged, each mode's spread over the hits
/// or files, in the order they run.
fn forced(
    loaded: Vec<(String, Loaded)>,
    options: &Options,
    files: Vec<String>,
    emulated: bool,
    conversions: Vec<String>,
) -> Result<Analysis> {
    let origin = files.join(", ");
    let prep = prepare(loaded, options)?;
    let band = fitted_band(&prep, options, &origin)?;
    let opts = ModalOptions {
        band_hz: Some(band),
        max_order: options.max_order,
        modes: options.modes,
        exponential_window_tau_s: prep.tau_s,
        ..ModalOptions::default()
    };
    let model = identification::modes_from_frfs(&prep.set, &opts).map_err(modal_error(&origin))?;
    judge_synthesis(&model, band, &origin)?;
    let modes = forced_mode_rows(&prep, &model, band, &opts);
    Ok(Analysis {
        files,
        emulated,
        uncertainty: None,
        choices: None,
        method: format!(
            "{}; poly-reference LSCF over orders up to {}, stabilisation diagram, LSFD with lower and upper residuals",
            prep.method, model.stats.max_order
        ),
        excitation: prep.excitation,
        frf_kind: Some(prep.set.kind),
        conversions,
        decays: Vec::new(),
        stft: Vec::new(),
        fdd: Vec::new(),
        diagram: Some(model.diagram.clone()),
        band_hz: band,
        exponential_tau_s: prep.tau_s,
        hits: prep.hits,
        estimator: model.stats.clone(),
        criteria: model.diagram.criteria.describe(),
        modes,
        clock_offsets: Vec::new(),
        warnings: model.warnings.clone(),
        model: Some(model),
        frfs: Some(prep.set),
    })
}

/// The band fitted (Hz): the one asked for, or the preparation's default,
/// or the whole FRF, within the lines that exist; an error when it holds
/// none, or when the responses are not related to the input there.
fn fitted_band(prep: &Prepared, options: &Options, origin: &str) -> Result<(f64, f64)> {
    let band = options.band_hz.or(prep.default_band).unwrap_or_else(|| identification::modes::full_band(&prep.set));
    // The band reported is the one fitted: within the lines that exist.
    let (first, last) = (prep.set.freq_hz[0], *prep.set.freq_hz.last().expect("an FRF set has lines"));
    let band = (band.0.max(first), band.1.min(last));
    if band.1 <= band.0 {
        return Err(input(
            origin,
            format!("the band asked for lies outside the FRFs' lines ({first:.4}-{last:.4} Hz)"),
        ));
    }
    // A response unrelated to its input is not a modal model: below a mean
    // coherence of 0.5 in the band, less than half the response's power is
    // linearly related to the input (unrelated signals give about 1/averages;
    // the real and emulated sets of data/ give 0.90-0.99).
    if let Some(c) = &prep.coherence {
        let lines = prep.set.band_lines(band);
        let mean =
            c.iter().flat_map(|o| lines.iter().map(|&k| o[k])).sum::<f64>() / (c.len() * lines.len()).max(1) as f64;
        if mean < MIN_MEAN_COHERENCE {
            return Err(input(
                origin,
                format!(
                    "the responses are not related to the input: mean coherence {mean:.2} over {:.2}-{:.2} Hz (at least {MIN_MEAN_COHERENCE} is needed); no modal model is fitted. Check that the force (or base) channel drives these responses",
                    band.0, band.1
                ),
            ));
        }
    }
    Ok(band)
}

/// An error when the fitted modes reproduce too little of the FRFs'
/// energy in `band` to be called a modal model.
fn judge_synthesis(model: &identification::ModalModel, band: (f64, f64), origin: &str) -> Result<()> {
    if model.stats.synthesis_error <= MAX_SYNTHESIS_ERROR {
        return Ok(());
    }
    Err(input(
        origin,
        format!(
            "no modal model: the {} mode(s) reproduce {:.1} % of the FRFs' energy in {:.2}-{:.2} Hz (synthesis error {:.1} %, at most {:.0} % is a model)",
            model.modes.len(),
            100.0 * (1.0 - model.stats.synthesis_error),
            band.0,
            band.1,
            100.0 * model.stats.synthesis_error,
            100.0 * MAX_SYNTHESIS_ERROR
        ),
    ))
}

/// One row per fitted mode, with its spread over the hits or files: each
/// source's own FRF tracked to the model's modes (a source that cannot be
/// fitted adds no estimate; the count beside each mode says how many did).
fn forced_mode_rows(
    prep: &Prepared,
    model: &identification::ModalModel,
    band: (f64, f64),
    opts: &ModalOptions,
) -> Vec<ModeRow> {
    let mut per: Vec<Vec<(f64, f64)>> = vec![Vec::new(); model.modes.len()];
    for s in &prep.per_source {
        if let Ok(t) = identification::modes::track(s, &model.modes, band, &opts.criteria, prep.tau_s) {
            for (m, e) in t.into_iter().enumerate() {
                per[m].extend(e);
            }
        }
    }
    model
        .modes
        .iter()
        .enumerate()
        .map(|(m, md)| {
            let fs: Vec<f64> = per[m].iter().map(|p| p.0).collect();
            let zs: Vec<f64> = per[m].iter().map(|p| p.1 * 100.0).collect();
            ModeRow {
                mode: m + 1,
                frequency_hz: md.frequency_hz,
                damping_percent: md.damping_ratio * 100.0,
                frequency_sd_hz: spread(&fs),
                damping_sd_percent: spread(&zs),
                estimates: (!prep.per_source.is_empty()).then_some((per[m].len(), prep.per_source.len())),
                mpc: md.mpc,
                mpd_deg: md.mpd_deg,
                contribution: md.contribution,
                local_share: md.local_share,
                stable_links: md.stable_links,
                order: md.order,
                shape: prep.set.outputs.iter().zip(&md.shape).map(|(c, v)| (c.clone(), v.re, v.im)).collect(),
                shape_sd: Vec::new(),
            }
        })
        .collect()
}

/// The stabilisation diagram: every physical pole of every order, drawn by
/// its stability class; the chosen poles ringed.
pub fn stabilisation_figure(name: &str, title: &str, a: &Analysis) -> Figure {
    let diagram = a.diagram.as_ref().expect("analysis holds its diagram");
    let classes = [
        identification::Stability::New,
        identification::Stability::Frequency,
        identification::Stability::FrequencyDamping,
        identification::Stability::FrequencyShape,
        identification::Stability::Stable,
    ];
    let mut series: Vec<Series> = classes
        .iter()
        .map(|c| Series {
            label: c.label().into(),
            origin: Origin::Numerical,
            style: Style::SmallMarkers,
            points: diagram
                .points
                .iter()
                .filter(|p| p.stability == *c)
                .map(|p| (p.frequency_hz, p.order as f64))
                .collect(),
            ..Default::default()
        })
        .filter(|s| !s.points.is_empty())
        .collect();
    series.push(Series {
        label: "chosen pole".into(),
        origin: Origin::Numerical,
        style: Style::Rings,
        points: a.modes.iter().map(|m| (m.frequency_hz, m.order as f64)).collect(),
        ..Default::default()
    });
    Figure {
        name: name.into(),
        title: title.into(),
        x_label: "frequency (Hz)".into(),
        y_label: "model order".into(),
        series,
        ..Default::default()
    }
}

/// Measured FRFs against the identified model's synthesis, magnitude in dB,
/// for up to four FRFs (the strongest).
pub fn synthesis_figure(name: &str, title: &str, a: &Analysis, measured_origin: Origin) -> Figure {
    let model = a.model.as_ref().expect("analysis holds its model");
    let set = a.frfs.as_ref().expect("analysis holds its FRFs");
    let pairs: Vec<(usize, usize)> = set.frf_pairs().collect();
    let mut order: Vec<usize> = (0..pairs.len()).collect();
    let energy = |f: usize| model.fit.lines.iter().map(|&l| set.h[pairs[f].0][pairs[f].1][l].norm_sqr()).sum::<f64>();
    order.sort_by(|a, b| energy(*b).total_cmp(&energy(*a)).then(a.cmp(b)));
    order.truncate(4);
    order.sort_unstable();
    let unit = set.kind.unit();
    let db = |v: C64| 20.0 * v.norm().max(1e-300).log10();
    let mut series = Vec::new();
    for f in order {
        let (o, i) = pairs[f];
        series.push(Series {
            // The origin (measured, emulated) follows in the legend.
            label: model.frf_names[f].clone(),
            origin: measured_origin,
            style: Style::Line,
            points: model.fit.lines.iter().map(|&l| (set.freq_hz[l], db(set.h[o][i][l]))).collect(),
            ..Default::default()
        });
        series.push(Series {
            label: format!("{}, LSFD synthesis", model.frf_names[f]),
            origin: Origin::Numerical,
            style: Style::Dashed,
            points: model
                .fit
                .lines
                .iter()
                .zip(&model.fit.synthesis[f])
                .map(|(&l, v)| (set.freq_hz[l], db(*v)))
                .collect(),
            ..Default::default()
        });
    }
    Figure {
        name: name.into(),
        title: title.into(),
        x_label: "frequency (Hz)".into(),
        y_label: format!("|H| (dB re 1 {unit})"),
        series,
        ..Default::default()
    }
}

/// An FRF set in the layout of `recording::frf_csv`, for other tools (the
/// sdypy-EMA comparison reads it): one column pair per output/reference.
pub fn frf_export(set: &FrfSet) -> recording::frf_csv::MeasuredFrf {
    let pairs: Vec<(usize, usize)> = set.frf_pairs().collect();
    recording::frf_csv::MeasuredFrf {
        freq_hz: set.freq_hz.clone(),
        channels: set.frf_names(),
        h: pairs.iter().map(|&(o, i)| set.h[o][i].iter().map(|v| (v.re, v.im)).collect()).collect(),
        units: vec![set.kind.unit().to_string(); pairs.len()],
    }
}
