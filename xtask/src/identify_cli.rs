//! `cargo xtask identify FILE`: modal identification of anyone's data.
//!
//! - an MCAP or CSV time-series recording with a force channel (`--force`):
//!   impacts are found on it, the resonances from the H1 FRFs, and every
//!   mode is fitted at every impact by the STFT free-decay method;
//! - a CSV of measured FRFs (`freq_hz,<ch>_re,<ch>_im,...`): resonances from
//!   the peaks, damping from the half-power bandwidth, shape components from
//!   the quadrature part at each peak.
//!
//! Prints a modal table and writes it as JSON with `--json PATH`.

use std::path::PathBuf;

use anyhow::Context;
use recording::Recording;
use serde::Serialize;
use signal::mean_std;

use crate::output;
use crate::stages::identify::{identify_impacts, peaks};

pub struct IdentifyArgs {
    pub file: PathBuf,
    pub force: Option<String>,
    pub modes: usize,
    pub json: Option<PathBuf>,
}

#[derive(Serialize)]
struct ModeRow {
    mode: usize,
    frequency_hz: f64,
    frequency_sd_hz: Option<f64>,
    damping_percent: f64,
    damping_sd_percent: Option<f64>,
    /// Shape component per channel (quadrature part of the FRF, unit maximum).
    shape: Vec<(String, f64)>,
    impacts_fitted: Option<usize>,
}

#[derive(Serialize)]
struct ModalTable {
    file: String,
    method: String,
    emulated: bool,
    modes: Vec<ModeRow>,
}

pub fn run(args: &IdentifyArgs) -> anyhow::Result<()> {
    let origin = args.file.display().to_string();
    let ext = args.file.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    let table = if ext == "mcap" {
        let bytes = std::fs::read(&args.file).with_context(|| format!("cannot read {origin}"))?;
        time_series(&Recording::from_mcap(&bytes, &origin)?, &origin, args)?
    } else {
        let text = std::fs::read_to_string(&args.file).with_context(|| format!("cannot read {origin}"))?;
        if recording::frf::is_frf_csv(&text) {
            frf_table(&recording::frf::parse_frf_csv(&text, &origin)?, &origin, args.modes)?
        } else {
            time_series(&Recording::from_csv(&text, &origin)?, &origin, args)?
        }
    };
    println!("{} ({}){}", table.file, table.method, if table.emulated { " — EMULATED recording" } else { "" });
    println!("{:>4} {:>12} {:>10} {:>10} {:>10}  shape", "mode", "f (Hz)", "sd", "zeta (%)", "sd");
    for m in &table.modes {
        let sd = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4}"));
        let shape = m.shape.iter().map(|(c, v)| format!("{c}={v:+.3}")).collect::<Vec<_>>().join(" ");
        println!("{:>4} {:>12.4} {:>10} {:>10.4} {:>10}  {shape}", m.mode, m.frequency_hz, sd(m.frequency_sd_hz), m.damping_percent, sd(m.damping_sd_percent));
    }
    if let Some(p) = &args.json {
        let mut s = serde_json::to_string_pretty(&table)?;
        s.push('\n');
        output::write_atomic(p, s.as_bytes())?;
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}

fn time_series(rec: &Recording, origin: &str, args: &IdentifyArgs) -> anyhow::Result<ModalTable> {
    let force = args.force.clone().context("a time-series recording needs --force CHANNEL (the input)")?;
    rec.channel(&force, origin)?;
    let resp: Vec<String> = rec.channels.iter().filter(|c| c.name != force && c.unit == "m/s^2").map(|c| c.name.clone()).collect();
    anyhow::ensure!(!resp.is_empty(), "{origin}: no acceleration channel (unit m/s^2) besides `{force}`");
    let id = identify_impacts(rec, origin, &force, &resp, args.modes)?;
    let mut modes = Vec::new();
    for (m, fits) in id.per_impact.iter().enumerate() {
        let (fm, fs) = mean_std(&fits.iter().map(|x| x.0).collect::<Vec<_>>());
        let (zm, zs) = mean_std(&fits.iter().map(|x| x.1 * 100.0).collect::<Vec<_>>());
        let k = id.frf[0].freq_hz.iter().position(|f| *f >= fm).unwrap_or(0);
        let raw: Vec<f64> = id.frf.iter().map(|h| h.h1[k].im).collect();
        let peak = raw.iter().fold(0.0f64, |a, v| if v.abs() > a.abs() { *v } else { a });
        modes.push(ModeRow {
            mode: m + 1,
            frequency_hz: fm,
            frequency_sd_hz: Some(fs),
            damping_percent: zm,
            damping_sd_percent: Some(zs),
            shape: resp.iter().cloned().zip(raw.iter().map(|v| if peak != 0.0 { v / peak } else { 0.0 })).collect(),
            impacts_fitted: Some(fits.len()),
        });
    }
    Ok(ModalTable { file: origin.into(), method: format!("STFT free decay over {} impacts, H1 shapes", id.impacts), emulated: rec.meta.emulated, modes })
}

fn frf_table(frf: &recording::frf::MeasuredFrf, origin: &str, count: usize) -> anyhow::Result<ModalTable> {
    let (f, h, names) = (&frf.freq_hz, &frf.h, &frf.channels);
    let mag: Vec<f64> = (0..f.len()).map(|k| h.iter().map(|c| (c[k].0.powi(2) + c[k].1.powi(2)).sqrt()).sum()).collect();
    let fr = peaks(f, &mag, f[1], f[f.len() - 2], count, 3.0 * (f[1] - f[0]));
    let mut modes = Vec::new();
    for (m, fp) in fr.iter().enumerate() {
        let k = f.iter().position(|x| x >= fp).unwrap_or(0);
        // Half-power bandwidth: zeta = (f2 - f1) / (2 f_r).
        let half = mag[k] / std::f64::consts::SQRT_2;
        let mut lo = k;
        while lo > 0 && mag[lo] > half {
            lo -= 1;
        }
        let mut hi = k;
        while hi + 1 < f.len() && mag[hi] > half {
            hi += 1;
        }
        let zeta = (f[hi] - f[lo]) / (2.0 * f[k]) * 100.0;
        let raw: Vec<f64> = h.iter().map(|c| c[k].1).collect();
        let peak = raw.iter().fold(0.0f64, |a, v| if v.abs() > a.abs() { *v } else { a });
        modes.push(ModeRow {
            mode: m + 1,
            frequency_hz: f[k],
            frequency_sd_hz: None,
            damping_percent: zeta,
            damping_sd_percent: None,
            shape: names.iter().cloned().zip(raw.iter().map(|v| if peak != 0.0 { v / peak } else { 0.0 })).collect(),
            impacts_fitted: None,
        });
    }
    Ok(ModalTable { file: origin.into(), method: "FRF peaks, half-power bandwidth".into(), emulated: false, modes })
}
