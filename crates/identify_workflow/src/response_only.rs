//! Identification from the responses alone, for files with no force
//! channel: free decays (ERA on every decay, with the paper's STFT estimate
//! decay by decay: [`identification::free_decays`]) or, where no decay is found or
//! `--output-only` asks for it, ambient vibration by covariance-driven SSI
//! ([`identification::realisation`]; Peeters & De Roeck 1999, as pyOMA2's `SSIcov`).
//!
//! Several files of one test are joined on their time column
//! ([`join`]): starts that differ by whole samples are lined up, others
//! refused; channel names that repeat become `FILESTEM:NAME`. A base-excited
//! test's record (the table as the input, the floors relative to it) is
//! built here too (`base_record`), from the same joined files.

use std::path::Path;

use crate::request::{IdentifyError, Loaded, MAX_SYNTHESIS_ERROR, Options};
use identification::analysis::{Analysis, ModeRow, StftRow};
use identification::decay::stft_decay;
use identification::forced_series::ForcedSeries;
use identification::free_decays::{
    Decay, DecayOptions, Sweep, TimeModel, decays_after_input, decimate, decimation_for, era, era_block_rows,
    find_decays, mains_line,
};
use identification::modes::{EstimatorStats, MIN_LOCAL_SHARE};
use identification::quality::{mpc, mpd_deg, normalised};
use identification::realisation::{correlations, covariance_inputs, hankel_of_correlations};
use identification::stabilisation::Criteria;
use identification::{FrfKind, ModalError};

type Result<T, E = IdentifyError> = std::result::Result<T, E>;

fn input(origin: &str, reason: impl Into<String>) -> IdentifyError {
    IdentifyError::Input { origin: origin.to_string(), reason: reason.into() }
}

/// Whether `loaded` is identified from its responses alone: time series
/// with no force channel named or in N (or `--output-only`).
pub fn is_response_only(loaded: &[(String, Loaded)], options: &Options) -> bool {
    let series = loaded.iter().all(|(_, l)| matches!(l, Loaded::Series(_)));
    let force = options.force.is_some()
        || loaded
            .iter()
            .any(|(_, l)| matches!(l, Loaded::Series(s) if s.recording.channels.iter().any(|c| c.unit == "N")));
    series && (options.output_only || !force)
}

/// `v` about its mean: offsets (a sensor's bias, gravity on a vertical
/// axis) are no mode.
fn centred(v: &[f64]) -> Vec<f64> {
    let m = v.iter().sum::<f64>() / v.len().max(1) as f64;
    v.iter().map(|x| x - m).collect()
}

/// Whether `name` matches `pattern`: shell globs as users write them (`*`,
/// `?`, classes `[xy]`, `[a-z]` and `[!x]`, alternatives `{a,b}`; by
/// globset, ripgrep's), or a comma-separated list of them, any of which may
/// match (`ref_x*,ref_y*`; a comma inside `[...]` or `{...}` belongs to its
/// glob). A pattern that is no glob matches nothing ([`glob_problem`] says why).
pub fn glob(pattern: &str, name: &str) -> bool {
    alternatives(pattern).iter().any(|p| globset::Glob::new(p).is_ok_and(|g| g.compile_matcher().is_match(name)))
}

/// Why `pattern` is no glob (an unclosed `[` or `{`), or None.
pub fn glob_problem(pattern: &str) -> Option<String> {
    alternatives(pattern).iter().find_map(|p| globset::Glob::new(p).err().map(|e| format!("`{p}`: {e}")))
}

/// The comma-separated alternatives of a pattern, commas inside `[...]` and
/// `{...}` kept, empty ones dropped.
fn alternatives(pattern: &str) -> Vec<&str> {
    let (mut out, mut depth, mut from) = (Vec::new(), 0i32, 0);
    for (i, c) in pattern.char_indices() {
        match c {
            '[' | '{' => depth += 1,
            ']' | '}' => depth -= 1,
            ',' if depth <= 0 => {
                out.push(pattern[from..i].trim());
                from = i + 1;
            }
            _ => {}
        }
    }
    out.push(pattern[from..].trim());
    out.retain(|p| !p.is_empty());
    out
}

/// The response channels of several files on one time axis.
#[derive(Debug, Clone)]
pub struct Joined {
    /// Channel names (`FILESTEM:NAME` where a name repeats across files).
    pub names: Vec<String>,
    /// Their SI units.
    pub units: Vec<String>,
    /// Samples per channel, all over the common span.
    pub samples: Vec<Vec<f64>>,
    /// Sample rate, Hz.
    pub fs_hz: f64,
    /// What joining did, in words.
    pub note: String,
}

/// The response channels (m, m/s, m/s^2) of every file selected by
/// `pattern`, joined on the files' time columns: each file's start (its
/// first time stamp) must differ from the others by whole samples (within
/// 5 % of a step), and the common span is kept.
pub fn join(loaded: &[(String, Loaded)], pattern: Option<&str>) -> Result<Joined> {
    let all = loaded.iter().map(|(o, _)| o.as_str()).collect::<Vec<_>>().join(", ");
    let series: Vec<(&str, &recording::LabSeries)> = loaded
        .iter()
        .map(|(o, l)| match l {
            Loaded::Series(s) => Ok((o.as_str(), s)),
            Loaded::Frf(_) => Err(input(o, "an FRF file cannot be identified from responses alone")),
        })
        .collect::<Result<_>>()?;
    let fs = series[0].1.recording.meta.sample_rate_hz;
    for (o, s) in &series {
        let r = s.recording.meta.sample_rate_hz;
        if ((r - fs) / fs).abs() > 1e-4 {
            return Err(input(o, format!("sampled at {r} Hz, {} at {fs} Hz: resample the files alike", series[0].0)));
        }
    }
    let stem = |o: &str| Path::new(o).file_stem().map_or(o.to_string(), |s| s.to_string_lossy().into_owned());
    let mut seen: Vec<&str> = Vec::new();
    let mut repeated = false;
    for (_, s) in &series {
        for c in &s.recording.channels {
            repeated |= seen.contains(&c.name.as_str());
            seen.push(&c.name);
        }
    }
    let dt = 1.0 / fs;
    let start = series.iter().map(|(_, s)| s.start_s).fold(f64::NEG_INFINITY, f64::max);
    let end = series.iter().map(|(_, s)| s.start_s + s.recording.len() as f64 * dt).fold(f64::INFINITY, f64::min);
    let n = ((end - start) / dt + 1e-6).floor() as usize;
    if n < 16 {
        return Err(input(
            &all,
            format!("the files share no common span on their time columns (from {start} s to {end} s)"),
        ));
    }
    let mut j = Joined { names: Vec::new(), units: Vec::new(), samples: Vec::new(), fs_hz: fs, note: String::new() };
    let mut dropped = 0;
    for (o, s) in &series {
        let shift = (start - s.start_s) / dt;
        if (shift - shift.round()).abs() > 0.05 {
            return Err(input(
                o,
                format!(
                    "starts at {} s, {:.4} samples from the latest start ({start} s): the files' clocks are not on one grid, so they cannot be aligned; identify each file alone, or output-only",
                    s.start_s, shift
                ),
            ));
        }
        let k0 = shift.round() as usize;
        dropped += s.recording.len() - n;
        for c in &s.recording.channels {
            if FrfKind::of_response_unit(&c.unit).is_none() {
                continue;
            }
            let name = if repeated { format!("{}:{}", stem(o), c.name) } else { c.name.clone() };
            if pattern.is_some_and(|p| !glob(p, &name) && !glob(p, &c.name)) {
                continue;
            }
            j.names.push(name);
            j.units.push(c.unit.clone());
            j.samples.push(c.samples[k0..k0 + n].to_vec());
        }
    }
    if j.names.is_empty() {
        return Err(input(
            &all,
            match pattern {
                Some(p) => format!("no response channel (m, m/s or m/s^2) matches --channels `{p}`"),
                None => "no response channel (unit m, m/s or m/s^2)".into(),
            },
        ));
    }
    if series.len() > 1 {
        j.note = format!(
            "{} files joined on their time columns: common span {start:.4}-{end:.4} s ({n} samples), {dropped} samples outside it dropped",
            series.len()
        );
    }
    Ok(j)
}

/// The channel of `j` that `base` names (NAME alone, FILESTEM:NAME, a glob,
/// or the end of FILESTEM:NAME such as `ground:acc_x`), which must be an
/// acceleration, and the responses: every other acceleration selected by
/// `channels`, except the base file's other axes (the table's own).
pub fn base_and_responses(j: &Joined, base: &str, channels: Option<&str>, origin: &str) -> Result<(usize, Vec<usize>)> {
    let matches: Vec<usize> = (0..j.names.len())
        .filter(|&c| {
            let n = &j.names[c];
            n == base
                || (!base.contains(':') && n.rsplit(':').next() == Some(base))
                || glob(base, n)
                || (base.contains(':') && n.ends_with(base) && n[..n.len() - base.len()].ends_with(['_', '-']))
        })
        .collect();
    let b = match matches.as_slice() {
        [one] => *one,
        [] => {
            return Err(input(origin, format!("--base `{base}`: no such channel (channels: {})", j.names.join(", "))));
        }
        _ => {
            return Err(input(
                origin,
                format!(
                    "--base `{base}` names several channels ({}): give FILESTEM:NAME",
                    matches.iter().map(|&c| j.names[c].as_str()).collect::<Vec<_>>().join(", ")
                ),
            ));
        }
    };
    if j.units[b] != "m/s^2" {
        return Err(input(
            origin,
            format!("--base `{base}` is in {}: the base input must be an acceleration", j.units[b]),
        ));
    }
    let ground_stem = j.names[b].split_once(':').map(|(s, _)| s.to_string());
    let resp: Vec<usize> = (0..j.names.len())
        .filter(|&c| c != b && j.units[c] == "m/s^2")
        .filter(|&c| ground_stem.as_deref().is_none_or(|g| j.names[c].split_once(':').map(|(s, _)| s) != Some(g)))
        .filter(|&c| channels.is_none_or(|p| glob(p, &j.names[c])))
        .collect();
    if resp.is_empty() {
        return Err(input(origin, "no response acceleration besides the base (check --channels)"));
    }
    Ok((b, resp))
}

/// The record of a base-excited test: the files joined on their time
/// columns, the base channel as the input, and every other acceleration
/// (selected by `channels`) relative to it as the responses.
pub(crate) fn base_record(
    loaded: &[(String, Loaded)],
    base: &str,
    channels: Option<&str>,
    absolute: bool,
) -> Result<ForcedSeries> {
    let origin = loaded.iter().map(|(o, _)| o.as_str()).collect::<Vec<_>>().join(", ");
    let j = join(loaded, None)?;
    let (b, resp) = base_and_responses(&j, base, channels, &origin)?;
    let ground = centred(&j.samples[b]);
    if ground.iter().all(|v| *v == 0.0) {
        return Err(input(
            &origin,
            format!("the base `{}` does not move (every sample equals its mean): it cannot be the input", j.names[b]),
        ));
    }
    Ok(ForcedSeries {
        origin: origin.clone(),
        sample_rate_hz: j.fs_hz,
        force: ground.clone(),
        force_name: j.names[b].clone(),
        responses: resp
            .iter()
            .map(|&c| {
                let a = centred(&j.samples[c]);
                if absolute { a } else { a.iter().zip(&ground).map(|(a, g)| a - g).collect() }
            })
            .collect(),
        response_names: resp.iter().map(|&c| j.names[c].clone()).collect(),
        kind: FrfKind::Transmissibility,
    })
}

/// A base channel: its name and its samples.
type BaseChannel = (String, Vec<f64>);

/// The files joined on their time columns, the response channels picked,
/// and the base channel when `--base` names one.
fn responses_and_base(
    loaded: &[(String, Loaded)],
    options: &Options,
    origin: &str,
) -> Result<(Joined, Option<BaseChannel>)> {
    Ok(match options.base.as_deref() {
        None => (join(loaded, options.channels.as_deref())?, None),
        Some(b) => {
            let all = join(loaded, None)?;
            let (bi, resp) = base_and_responses(&all, b, options.channels.as_deref(), origin)?;
            let pick = |v: &Vec<String>| resp.iter().map(|&c| v[c].clone()).collect();
            let sel = Joined {
                names: pick(&all.names),
                units: pick(&all.units),
                samples: resp.iter().map(|&c| all.samples[c].clone()).collect(),
                fs_hz: all.fs_hz,
                note: all.note.clone(),
            };
            (sel, Some((all.names[bi].clone(), all.samples[bi].clone())))
        }
    })
}

/// What an estimator made of the responses: the time-domain model, the
/// method in words, the excitation's name, the samples used, and the
/// decimated series when they are ambient (for FDD).
struct Estimate {
    model: TimeModel,
    method: String,
    excitation: String,
    samples: usize,
    /// What SSI-cov ran on (ambient records).
    ssi: Option<crate::uncertainty_rows::SsiInputs>,
    /// The block rows, and why (SSI-cov).
    block_rows: String,
}

/// The responses' common settings, as `identify_output_only` worked them out.
struct Settings<'a> {
    origin: &'a str,
    options: &'a Options,
    band: (f64, f64),
    /// The lowest peak of the singular-value spectrum in the band, Hz.
    lowest_hz: Option<f64>,
    q: usize,
    dt: f64,
    max_order: usize,
    criteria: Criteria,
}

/// The band (Hz), the lowest peak of the singular-value spectrum in it
/// (Hz), and why. For ambient data (`ambient`: no free decay to fit), the
/// one asked for, or 0 to 1.25 times the highest peak that stands over the
/// noise floor (within 0.4 of the sample rate), or the energy band
/// (`free_decays::energy_band_hz`) where no peak stands out; for free
/// decays, the band asked for or their energy band, as before.
fn chosen_band(
    centred: &[Vec<f64>],
    fs_hz: f64,
    options: &Options,
    ambient: bool,
) -> ((f64, f64), Option<f64>, String) {
    use identification::ambient_choices::{PEAK_OVER_FLOOR, spectrum_peaks};
    if !ambient {
        // Free decays: a decay's energy band holds its modes (the decays are
        // found first); the lowest spectral peak in it sets ERA's lag window.
        let band =
            options.band_hz.unwrap_or_else(|| (0.0, identification::free_decays::energy_band_hz(centred, fs_hz)));
        let lowest = spectrum_peaks(centred, fs_hz, band).ok().and_then(|p| p.peaks_hz.first().copied());
        let why = match options.band_hz {
            Some(_) => "free decays: band from --band".to_string(),
            None => format!("free decays: band 0-{:.2} Hz, where 99.9 % of their energy lies", band.1),
        };
        return (band, lowest, why);
    }
    let whole = options.band_hz.unwrap_or((0.0, 0.4 * fs_hz));
    let peaks = spectrum_peaks(centred, fs_hz, whole).map(|p| p.peaks_hz).unwrap_or_default();
    let lowest = peaks.first().copied();
    let (Some(lo), Some(hi)) = (lowest, peaks.last().copied()) else {
        let band =
            options.band_hz.unwrap_or_else(|| (0.0, identification::free_decays::energy_band_hz(centred, fs_hz)));
        let why = match options.band_hz {
            Some(_) => "band from --band; no peak of the singular-value spectrum stands out in it".to_string(),
            None => format!(
                "no peak of the singular-value spectrum stands {PEAK_OVER_FLOOR} times over its floor: band 0-{:.2} Hz, where 99.9 % of the energy lies",
                band.1
            ),
        };
        return (band, None, why);
    };
    let n = peaks.len();
    let duration_s = centred.first().map_or(0.0, |c| c.len() as f64 / fs_hz);
    let windows = duration_s * lo / identification::ambient_choices::LAG_PERIODS;
    if windows < identification::ambient_choices::MIN_WINDOWS as f64 {
        let band =
            options.band_hz.unwrap_or_else(|| (0.0, identification::free_decays::energy_band_hz(centred, fs_hz)));
        let why = format!(
            "the record's {duration_s:.1} s hold {windows:.0} lag windows of {} periods of the lowest peak ({lo:.3} Hz), fewer than {}: band 0-{:.2} Hz (where 99.9 % of the energy lies, or --band) and block rows for the order alone",
            identification::ambient_choices::LAG_PERIODS,
            identification::ambient_choices::MIN_WINDOWS,
            band.1
        );
        return (band, None, why);
    }
    match options.band_hz {
        Some(b) => (
            b,
            lowest,
            format!("band from --band; {n} peak(s) of the singular-value spectrum in it, {lo:.3}-{hi:.3} Hz"),
        ),
        None => {
            let band = (0.0, (1.25 * hi).min(0.4 * fs_hz));
            let why = format!(
                "{n} peak(s) of the singular-value spectrum stand {PEAK_OVER_FLOOR} times over its floor, {lo:.3}-{hi:.3} Hz: band 0-{:.2} Hz (1.25 times the highest)",
                band.1
            );
            (band, lowest, why)
        }
    }
}

/// The one line that says what was chosen and why.
fn choices_line(band_why: &str, q: usize, fs_hz: f64, block_rows: &str) -> Option<String> {
    let decimated = if q > 1 { format!(", decimated by {q} to {:.2} Hz", fs_hz / q as f64) } else { String::new() };
    let rows = if block_rows.is_empty() { String::new() } else { format!("; {block_rows}") };
    Some(format!("{band_why}{decimated}{rows}"))
}

/// Covariance-driven SSI on ambient responses (no free decay found, or
/// `--output-only`).
fn ssi(j: &Joined, centred: &[Vec<f64>], set: &Settings) -> Result<Estimate> {
    let (options, q, max_order) = (set.options, set.q, set.max_order);
    let err = |e: ModalError| IdentifyError::Modal { origin: set.origin.to_string(), error: e };
    let y: Vec<Vec<f64>> = centred.iter().map(|c| decimate(c, q)).collect();
    let refs: Vec<usize> = match options.references.as_deref() {
        None => (0..y.len()).collect(),
        Some(p) => (0..y.len()).filter(|&c| glob(p, &j.names[c])).collect(),
    };
    if refs.is_empty() {
        let p = options.references.as_deref().unwrap_or("");
        let why = crate::response_only::glob_problem(p).map_or_else(String::new, |e| format!(" (no glob: {e})"));
        return Err(input(
            set.origin,
            format!("no channel matches --references `{p}`{why}; the channels are {}", j.names.join(", ")),
        ));
    }
    let (block_rows, rows_why) = match options.block_rows {
        Some(r) => (r, format!("{r} block rows (--block-rows)")),
        None => identification::ambient_choices::block_rows(
            set.lowest_hz,
            set.dt,
            y.len(),
            refs.len(),
            max_order,
            y[0].len(),
        ),
    };
    if block_rows < 2 || block_rows > y[0].len() / 4 {
        return Err(input(
            set.origin,
            format!("--block-rows {block_rows}: between 2 and a quarter of the {} samples", y[0].len()),
        ));
    }
    covariance_inputs(&y, &refs, block_rows).map_err(err)?;
    // The correlation functions are free decays of the same poles
    // (NExT, James et al. 1993): the residues fitted to them, over up to
    // 4,096 lags (a quarter of the record at most), give the synthesis
    // and each mode's share of the data near its frequency; their first
    // lags make the Hankel matrix.
    let lags = (y[0].len() / 4).min(4096);
    let rk = correlations(&y, &refs, lags.max(2 * block_rows));
    let h = hankel_of_correlations(&rk, block_rows);
    let corr: Vec<Vec<Vec<f64>>> =
        (0..refs.len()).map(|jr| (0..y.len()).map(|o| (1..lags).map(|k| rk[k][(o, jr)]).collect()).collect()).collect();
    let sweep = Sweep {
        max_order,
        band_hz: set.band,
        criteria: set.criteria,
        count: options.modes,
        selector: options.selector,
    };
    let model = TimeModel::from_hankel(&h, set.dt, sweep, &corr).map_err(err)?;
    let top = model.max_order;
    let why = if options.output_only { "--output-only" } else { "no free decay found" };
    Ok(Estimate {
        method: format!(
            "output-only ({why}): covariance-driven SSI, {} channels, {} references, {block_rows} block rows, orders up to {top}{}",
            y.len(),
            refs.len(),
            if q > 1 { format!(", decimated by {q} to {:.2} Hz", j.fs_hz / q as f64) } else { String::new() }
        ),
        model,
        excitation: "ambient".to_string(),
        samples: y[0].len(),
        ssi: Some(crate::uncertainty_rows::SsiInputs { y, refs, block_rows, hankel: h }),
        block_rows: rows_why,
    })
}

/// ERA on every free decay found in the responses (after the base stops,
/// for a base-excited test).
fn era_on_decays(
    j: &Joined,
    centred: &[Vec<f64>],
    decays: &[Decay],
    base: Option<&str>,
    set: &Settings,
) -> Result<Estimate> {
    let q = set.q;
    let err = |e: ModalError| IdentifyError::Modal { origin: set.origin.to_string(), error: e };
    let segs: Vec<Vec<Vec<f64>>> =
        decays.iter().map(|d| centred.iter().map(|c| decimate(&c[d.start..d.end], q)).collect()).collect();
    let sweep = Sweep {
        max_order: set.max_order,
        band_hz: set.band,
        criteria: set.criteria,
        count: set.options.modes,
        selector: set.options.selector,
    };
    let (block_rows, rows_why) =
        era_block_rows(&segs, set.dt, set.max_order, set.lowest_hz, set.options.block_rows).map_err(err)?;
    let model = era(&segs, set.dt, sweep, block_rows).map_err(err)?;
    Ok(Estimate {
        model,
        method: format!(
            "free decays, response only: {} decays found{}; ERA on every decay and channel{}",
            decays.len(),
            base.map_or(String::new(), |b| format!(" after `{b}` stops")),
            if q > 1 { format!(", decimated by {q} to {:.2} Hz", j.fs_hz / q as f64) } else { String::new() }
        ),
        excitation: "free decay".to_string(),
        samples: segs.iter().map(|d| d[0].len()).sum(),
        ssi: None,
        block_rows: rows_why,
    })
}

/// The stable poles that are modes, by index: a mains line or a pole that
/// explains too little of the data near its frequency is named in a
/// warning and dropped; no mode, or a model that reproduces too little of
/// the data, is an error.
/// The most damping a pole of a response-only test may have to be a mode:
/// 10 %, pyOMA2's default hard criterion (`xi_max`) for SSI. Buildings and
/// laboratory frames are damped 0.1 to 10 % (the paper's frame 0.3-0.6 %,
/// the shake-table frame 0.2-1.8 %); without a force, an input's spectral
/// peak (a shaken table's motion) or a noise pole is what lies beyond it,
/// as the shake-table frame's 0.98 Hz pole damped 17 % is.
const MAX_OUTPUT_ONLY_DAMPING: f64 = 0.1;

fn physical_poles(model: &TimeModel, origin: &str, band: (f64, f64), warnings: &mut Vec<String>) -> Result<Vec<usize>> {
    // Mains lines and poles that carry nothing of the data are not modes.
    let mut kept = Vec::new();
    for (k, p) in model.poles.iter().enumerate() {
        if let Some((mains, h)) = mains_line(p.pole.frequency_hz, p.pole.damping_ratio) {
            warnings.push(format!(
                "{:.3} Hz (damping {:.4} %) is mains harmonic {h} of {mains} Hz, not reported as a mode",
                p.pole.frequency_hz,
                100.0 * p.pole.damping_ratio
            ));
        } else if model.local_share[k] < MIN_LOCAL_SHARE {
            warnings.push(format!(
                "a stable pole at {:.3} Hz explains {:.1} % of the data near its frequency: not reported as a mode",
                p.pole.frequency_hz,
                100.0 * model.local_share[k]
            ));
        } else {
            kept.push(k);
        }
    }
    if kept.is_empty() {
        return Err(input(
            origin,
            format!(
                "no mode: {} stable chains, none explaining at least {:.0} % of the data near its frequency (synthesis error {:.1} %); the responses hold no modal decay in {:.2}-{:.2} Hz",
                model.poles.len(),
                100.0 * MIN_LOCAL_SHARE,
                100.0 * model.synthesis_error,
                band.0,
                band.1
            ),
        ));
    }
    if model.synthesis_error > MAX_SYNTHESIS_ERROR {
        return Err(input(
            origin,
            format!(
                "no modal model: the {} stable mode(s) reproduce {:.1} % of the data's energy (synthesis error {:.1} %, at most {:.0} % is a model); the responses hold no modal decay in {:.2}-{:.2} Hz",
                kept.len(),
                100.0 * (1.0 - model.synthesis_error),
                100.0 * model.synthesis_error,
                100.0 * MAX_SYNTHESIS_ERROR,
                band.0,
                band.1
            ),
        ));
    }
    if model.synthesis_error > 0.5 {
        warnings.push(format!(
            "the modes reproduce only {:.0} % of the data's energy: the estimates are uncertain",
            100.0 * (1.0 - model.synthesis_error)
        ));
    }
    Ok(kept)
}

/// The modal table's rows of the poles `kept`, with the STFT spreads of
/// the decays where there are some.
fn mode_rows(model: &TimeModel, kept: &[usize], stft: &[StftRow], names: &[String]) -> Vec<ModeRow> {
    kept.iter()
        .enumerate()
        .map(|(i, &k)| {
            let p = &model.poles[k];
            let shape = normalised(&p.pole.shape);
            let row = stft.iter().find(|r| r.mode == i + 1);
            ModeRow {
                mode: i + 1,
                frequency_hz: p.pole.frequency_hz,
                damping_percent: 100.0 * p.pole.damping_ratio,
                frequency_sd_hz: row.and_then(|r| r.frequency_sd_hz),
                damping_sd_percent: row.and_then(|r| r.damping_sd_percent),
                estimates: row.map(|r| r.estimates),
                mpc: mpc(&p.pole.shape),
                mpd_deg: mpd_deg(&p.pole.shape),
                contribution: model.contribution[k],
                local_share: model.local_share[k],
                stable_links: p.stable_links,
                order: p.order,
                shape: names.iter().zip(&shape).map(|(c, v)| (c.clone(), v.re, v.im)).collect(),
                shape_sd: Vec::new(),
            }
        })
        .collect()
}

/// The estimator's statistics of a time-domain model over `samples`
/// samples of `channels` channels and `decays` decays (1 for ambient data).
fn estimator_stats(model: &TimeModel, samples: usize, channels: usize, decays: usize) -> EstimatorStats {
    EstimatorStats {
        lines: samples,
        frfs: channels,
        references: decays.max(1),
        orders: model.orders,
        max_order: model.max_order,
        poles: model.diagram.points.len(),
        stable_poles: model.diagram.points.iter().filter(|p| p.stability == identification::Stability::Stable).count(),
        min_stable_links: model.diagram.min_stable_links(),
        synthesis_error: model.synthesis_error,
        singular_values: {
            let first = model.singular_values.first().copied().unwrap_or(1.0).max(f64::MIN_POSITIVE);
            model.singular_values.iter().take(identification::modes::SHOWN_SINGULAR_VALUES).map(|s| s / first).collect()
        },
    }
}

/// The identification from responses alone (see the module's doc).
///
/// Over a screen: the output-only path in the order it runs (join, band, decimation, decays or ambient, the estimator, the physical poles, the rows); each step is already its own function.
pub fn identify_output_only(loaded: &[(String, Loaded)], options: &Options) -> Result<Analysis> {
    let origin = loaded.iter().map(|(o, _)| o.as_str()).collect::<Vec<_>>().join(", ");
    let (j, base) = responses_and_base(loaded, options, &origin)?;
    let nyquist = 0.5 * j.fs_hz;
    let centred: Vec<Vec<f64>> = j.samples.iter().map(|c| centred(c)).collect();
    let decays = match (&base, options.output_only) {
        (_, true) => Vec::new(),
        (Some((_, b)), false) => decays_after_input(b, &centred, j.fs_hz, 0, &DecayOptions::default()),
        (None, false) => find_decays(&centred, j.fs_hz, 0, &DecayOptions::default()),
    };
    if options.free_decays && decays.is_empty() {
        return Err(input(
            &origin,
            match &base {
                Some((name, _)) => format!(
                    "no free decay found after `{name}` stops: the responses do not die away while the base is quiet"
                ),
                None => "no free decay found: no strike rises to twice what precedes it and dies away; for ambient data use --output-only".into(),
            },
        ));
    }
    let (band, lowest_hz, band_why) = chosen_band(&centred, j.fs_hz, options, decays.is_empty());
    if band.1 > nyquist || band.0 >= band.1 {
        return Err(input(
            &origin,
            format!("the band {}-{} Hz is not within 0-{nyquist} Hz (half the sample rate)", band.0, band.1),
        ));
    }
    let q = decimation_for(j.fs_hz, band.1);
    let dt = q as f64 / j.fs_hz;
    let criteria = Criteria { max_damping_ratio: MAX_OUTPUT_ONLY_DAMPING, ..Criteria::default() };
    let mut warnings = Vec::new();
    if !j.note.is_empty() {
        warnings.push(j.note.clone());
    }
    let units: Vec<&str> = {
        let mut u: Vec<&str> = j.units.iter().map(String::as_str).collect();
        u.dedup();
        u
    };
    if units.len() > 1 {
        warnings.push(format!(
            "channels of different quantities ({}): the poles are common, the shapes mix units",
            units.join(", ")
        ));
    }
    let max_order = options.max_order.unwrap_or(if decays.is_empty() { 80 } else { 60 });
    let set = Settings { origin: &origin, options, band, lowest_hz, q, dt, max_order, criteria };
    let Estimate { model, method, excitation, samples, ssi, block_rows } = if decays.is_empty() {
        ssi(&j, &centred, &set)?
    } else {
        era_on_decays(&j, &centred, &decays, base.as_ref().map(|(b, _)| b.as_str()), &set)?
    };
    let kept = physical_poles(&model, &origin, band, &mut warnings)?;
    let stft = if decays.is_empty() { Vec::new() } else { stft_rows(&centred, j.fs_hz, &decays, &model, &kept) };
    let mut modes = mode_rows(&model, &kept, &stft, &j.names);
    let uncertainty = ssi
        .as_ref()
        .map(|s| crate::uncertainty_rows::fill(&mut modes, &model, &kept, s, dt, options.blocks, &mut warnings));
    let fdd = match &ssi {
        Some(s) => crate::fdd_rows::fdd_rows(&s.y, 1.0 / dt, &modes, &mut warnings),
        None => Vec::new(),
    };
    let stats = estimator_stats(&model, samples, j.names.len(), decays.len());
    Ok(Analysis {
        files: Vec::new(),
        emulated: false,
        method: format!("{method}; stabilisation diagram, residues fitted by least squares"),
        choices: choices_line(&band_why, q, j.fs_hz, &block_rows),
        uncertainty,
        excitation,
        frf_kind: None,
        conversions: Vec::new(),
        decays,
        stft,
        fdd,
        diagram: Some(model.diagram.clone()),
        band_hz: band,
        exponential_tau_s: None,
        hits: Vec::new(),
        estimator: stats,
        criteria: criteria.describe(),
        modes,
        clock_offsets: Vec::new(),
        warnings,
        model: None,
        frfs: None,
    })
}

/// FDD and EFDD at each of `modes` (SSI-cov's), on the channels `y[c]`
/// sampled at `fs_hz`: Welch segments of the largest power of two that
/// gives at least 16 averages at 65 % overlap (within 256 and 16,384 samples).
/// The paper's STFT estimate of each kept mode on every decay, on the
/// channel where the mode's shape is largest (Section 3.2, Bucher 2001).
fn stft_rows(
    x: &[Vec<f64>],
    fs: f64,
    decays: &[identification::free_decays::Decay],
    m: &TimeModel,
    kept: &[usize],
) -> Vec<StftRow> {
    let freqs: Vec<f64> = kept.iter().map(|&k| m.poles[k].pole.frequency_hz).collect();
    kept.iter()
        .enumerate()
        .map(|(i, &k)| {
            let p = &m.poles[k].pole;
            let f = p.frequency_hz;
            let spacing =
                freqs.iter().filter(|g| (**g - f).abs() > 0.0).map(|g| (g - f).abs()).fold(f64::INFINITY, f64::min);
            let half_band = (0.5 * spacing).min((10.0 * p.damping_ratio * f).max(0.5)).min(0.5 * f);
            let channel =
                (0..p.shape.len()).max_by(|a, b| p.shape[*a].norm().total_cmp(&p.shape[*b].norm())).unwrap_or(0);
            let mut fs_hz = Vec::new();
            let mut zs = Vec::new();
            for d in decays {
                let seg = &x[channel][d.start..d.end];
                // Long against the spacing of the modes (2 / spacing), at
                // least ten periods, short against the decay (a third of it).
                let window = (2.0 / spacing).max(10.0 / f).min(d.length_s / 3.0);
                if let Ok(fit) = stft_decay(seg, fs, f, half_band, window, 0.1 * window, 0.05) {
                    fs_hz.push(fit.frequency_hz);
                    zs.push(100.0 * fit.damping_ratio);
                }
            }
            let ms = |v: &[f64]| {
                if v.is_empty() {
                    (0.0, None)
                } else {
                    let (a, s) = identification::stats::mean_std(v);
                    (a, (v.len() > 1).then_some(s))
                }
            };
            let (f_mean, f_sd) = ms(&fs_hz);
            let (z_mean, z_sd) = ms(&zs);
            StftRow {
                mode: i + 1,
                frequency_hz: f_mean,
                frequency_sd_hz: f_sd,
                damping_percent: z_mean,
                damping_sd_percent: z_sd,
                estimates: (fs_hz.len(), decays.len()),
            }
        })
        .filter(|r| r.estimates.0 > 0)
        .collect()
}
