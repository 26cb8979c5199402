//! Impact tests: the hits found on the force channel, and the FRFs of the
//! hits.
//!
//! **Impact tests** (Ewins 2000, Sect. 3.7; Brandt 2011, Ch. 13): the hits
//! are found on the force channel whatever its sign and offset; each hit's
//! record runs from just before its pulse to the next hit (or the end of the
//! file); a hit is rejected, with the reason, when a second pulse follows
//! within the double-hit window or when a channel is clipped (holds its
//! extreme value for several samples). The force is cut to its pulse by a
//! force window; an exponential window exp(-t / tau) on force and responses
//! forces a truncated decay to die out within the record, and its added
//! decay rate 1 / tau is taken off the poles afterwards ([`crate::modes::ModalOptions`]'s
//! `exponential_window_tau_s`). Every hit's own FRF is kept, and the average
//! over hits (and files) gives H1, H2 and the coherence.
//!
//! Random, burst and swept excitation go through [`crate::spectra::welch_frfs`].

use crate::forced_series::{ForcedSeries, check_alike, median};
use crate::spectra::{RealFft, estimators};
use crate::{C64, FrfSet, ModalError};

/// The exponential window: none, a given time constant, or the shortest
/// decay that brings the most truncated response down to 1 % of its start
/// by the record's end (the usual practice; Brandt 2011, Sect. 13.7).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum ExpWindow {
    /// No window.
    None,
    /// The shortest decay that brings the most truncated response to 1 %.
    Auto,
    /// A given time constant, s.
    TauS(f64),
}

/// Settings of the impact processing, with the reasons for the defaults.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ImpactOptions {
    /// A pulse starts where the force exceeds this fraction of the largest
    /// pulse (and five times the channel's noise): 0.1 catches every
    /// deliberate hit of a test, whose peaks vary by less than ten times.
    pub threshold_fraction: f64,
    /// A second pulse this soon after a hit makes it a double hit, s. Hammer
    /// rebounds follow within 1-30 ms; deliberate hits are seconds apart.
    pub double_hit_window_s: f64,
    /// ... if it exceeds this fraction of the hit's peak.
    pub double_hit_fraction: f64,
    /// A channel that holds its extreme value this many samples in a row is
    /// clipped (an overloaded amplifier or ADC flattens the peak).
    pub clip_run: usize,
    /// Longest record per hit, s (None: up to the next hit or the file's end).
    pub record_s: Option<f64>,
    /// The exponential window applied to each hit's record.
    pub exponential: ExpWindow,
}

impl Default for ImpactOptions {
    fn default() -> Self {
        ImpactOptions {
            threshold_fraction: 0.1,
            double_hit_window_s: 0.1,
            double_hit_fraction: 0.1,
            clip_run: 3,
            record_s: None,
            exponential: ExpWindow::Auto,
        }
    }
}

/// What was found of one hit, accepted or not.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Hit {
    /// Index of the record (file) the pulse is in.
    pub record: usize,
    /// The sample where it starts.
    pub sample: usize,
    /// Its start time in the record, s.
    pub time_s: f64,
    /// Peak force, N, with its sign as recorded.
    pub peak_n: f64,
    /// Width of the pulse above the threshold, s.
    pub width_s: f64,
    /// Why it was rejected (None: used).
    pub rejected: Option<String>,
}

/// The FRFs of an impact test: averaged and per hit.
#[derive(Debug, Clone)]
pub struct ImpactFrfs {
    /// H1 averaged over the accepted hits.
    pub h1: FrfSet,
    /// H2 = sum |X|^2 / sum X conj(F)... per output (None for one hit).
    pub h2: Option<FrfSet>,
    /// Ordinary coherence per output and line (None for one hit, where it is
    /// 1 by construction and says nothing).
    pub coherence: Option<Vec<Vec<f64>>>,
    /// Each accepted hit's own FRF, in the order of `hits` (accepted ones).
    pub per_hit: Vec<FrfSet>,
    /// Every pulse found, accepted or rejected, with why.
    pub hits: Vec<Hit>,
    /// Samples per hit record.
    pub record_samples: usize,
    /// The time constant of the exponential window applied, s (None: no window).
    pub tau_s: Option<f64>,
    /// The band where the averaged force spectrum stays within 20 dB of its
    /// maximum (the usual limit of a hammer's useful band), Hz.
    pub force_band_hz: (f64, f64),
}

/// Pulses of one force channel: (start, end, peak index), with the
/// baseline and polarity removed.
fn pulses(p: &[f64], threshold: f64) -> Vec<(usize, usize, usize)> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < p.len() {
        if p[k] >= threshold && (k == 0 || p[k - 1] < threshold) {
            let start = k;
            let mut peak = k;
            while k < p.len() && p[k] >= threshold {
                if p[k] > p[peak] {
                    peak = k;
                }
                k += 1;
            }
            out.push((start, k, peak));
        } else {
            k += 1;
        }
    }
    out
}

/// The run of a channel's extreme value, if at least `run` samples long.
/// `sign` limits the search to the maximum (+1), the minimum (-1) or both (0):
/// a force channel rests at its baseline, which may be its minimum.
fn clipped(x: &[f64], run: usize, sign: f64) -> Option<(f64, usize)> {
    if run < 2 || x.is_empty() {
        return None;
    }
    let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let lo = x.iter().copied().fold(f64::INFINITY, f64::min);
    if hi == lo {
        return None;
    }
    let ext: Vec<f64> = if sign > 0.0 {
        vec![hi]
    } else if sign < 0.0 {
        vec![lo]
    } else {
        vec![hi, lo]
    };
    for ext in ext {
        let mut best = 0;
        let mut cur = 0;
        for v in x {
            cur = if *v == ext { cur + 1 } else { 0 };
            best = best.max(cur);
        }
        if best >= run {
            return Some((ext, best));
        }
    }
    None
}

/// An accepted hit's samples: (record, start, end).
type Span = (usize, usize, usize);

/// A force channel with its baseline removed, turned so that its pulses
/// are positive, and the robust estimate of its noise.
struct Force {
    /// Force minus its median, N, with its sign as recorded.
    centred: Vec<f64>,
    /// `centred` times `sign`: the pulses point up.
    p: Vec<f64>,
    /// The polarity of the largest excursion (+1 or -1).
    sign: f64,
    /// 1.4826 times the median absolute value of `p`: the rms of Gaussian noise, N.
    noise: f64,
    /// The largest excursion's magnitude, N.
    peak: f64,
}

/// The force channel of one record, or why no hit can be found in it.
fn force_of(r: &ForcedSeries) -> Result<Force, ModalError> {
    let base = median(&r.force);
    let centred: Vec<f64> = r.force.iter().map(|v| v - base).collect();
    let big = centred.iter().copied().max_by(|a, b| a.abs().total_cmp(&b.abs())).unwrap_or(0.0);
    if big == 0.0 {
        return Err(ModalError::NoUsableHit(format!("{}: the force channel `{}` is constant", r.origin, r.force_name)));
    }
    let sign = big.signum();
    let p: Vec<f64> = centred.iter().map(|v| v * sign).collect();
    let mut dev: Vec<f64> = p.iter().map(|v| v.abs()).collect();
    dev.sort_by(f64::total_cmp);
    let noise = 1.4826 * dev[dev.len() / 2];
    let peak = big.abs();
    if peak < 10.0 * noise {
        return Err(ModalError::NoUsableHit(format!(
            "{}: no pulse stands out of the noise of `{}` (peak {peak:.3e} N, noise {noise:.3e} N rms)",
            r.origin, r.force_name
        )));
    }
    Ok(Force { centred, p, sign, noise, peak })
}

/// A pulse that starts a hit: its first sample above the threshold, the
/// sample after it, its peak's index, and why it is rejected (if it is).
struct Candidate {
    start: usize,
    end: usize,
    peak: usize,
    rejected: Option<String>,
}

/// The pulses that start hits: a pulse inside the double-hit window of the
/// one before belongs to that hit.
fn candidates(f: &Force, fs: f64, o: &ImpactOptions) -> Vec<Candidate> {
    let p = &f.p;
    let ps = pulses(p, (o.threshold_fraction * f.peak).max(5.0 * f.noise));
    let window = (o.double_hit_window_s * fs).round() as usize;
    let mut out = Vec::new();
    let mut k = 0;
    while k < ps.len() {
        let (s, e, pk) = ps[k];
        // Every later pulse inside the window, and any excursion above the
        // double-hit fraction after this pulse has ended, is a double hit.
        let scan_from = (e + (e - s)).min(p.len());
        let scan_to = (s + window).min(p.len());
        let limit = (o.double_hit_fraction * p[pk]).max(5.0 * f.noise);
        let rejected = (scan_from..scan_to).find(|&j| p[j] > limit).map(|j| {
            format!(
                "double hit: a second pulse of {:.0} % of the peak {:.1} ms after the first",
                100.0 * p[j] / p[pk],
                (j - s) as f64 / fs * 1000.0
            )
        });
        let mut next = k + 1;
        while next < ps.len() && ps[next].0 < s + window {
            next += 1;
        }
        out.push(Candidate { start: s, end: e, peak: pk, rejected });
        k = next;
    }
    out
}

/// Why the samples `begin..end` of a record cannot be used: a channel
/// clipped (the force only at its pulses' side).
fn clipping(r: &ForcedSeries, begin: usize, end: usize, sign: f64, o: &ImpactOptions) -> Option<String> {
    if let Some((v, n)) = clipped(&r.force[begin..end], o.clip_run, sign) {
        return Some(format!("force `{}` clipped: {n} samples in a row at {v}", r.force_name));
    }
    r.responses.iter().zip(&r.response_names).find_map(|(x, name)| {
        clipped(&x[begin..end], o.clip_run, 0.0)
            .map(|(v, n)| format!("response `{name}` clipped: {n} samples in a row at {v}"))
    })
}

/// Every pulse of one record's force channel that starts a hit, accepted or
/// rejected with the reason: the one impact detector of the crate, used by
/// the impact FRFs and by the paper's free-decay method (the `decay` module).
pub fn hits_of(record: &ForcedSeries, o: &ImpactOptions) -> Result<Vec<Hit>, ModalError> {
    Ok(find_hits(std::slice::from_ref(record), o)?.0)
}

/// Finds the hits of every record and the samples each hit may use.
fn find_hits(records: &[ForcedSeries], o: &ImpactOptions) -> Result<(Vec<Hit>, Vec<Span>), ModalError> {
    let mut hits = Vec::new();
    let mut spans = Vec::new();
    for (ri, r) in records.iter().enumerate() {
        let fs = r.sample_rate_hz;
        let force = force_of(r)?;
        let starts = candidates(&force, fs, o);
        // Each record starts a little before its pulse crosses the threshold
        // (twice the pulse's width, at least 4 samples, never before the
        // previous pulse ends) and ends where the next record starts.
        let begins: Vec<usize> = starts
            .iter()
            .enumerate()
            .map(|(h, c)| {
                let prev_end = if h == 0 { 0 } else { starts[h - 1].end };
                c.start - (c.start - prev_end).min((2 * (c.end - c.start)).max(4))
            })
            .collect();
        for (h, c) in starts.into_iter().enumerate() {
            let begin = begins[h];
            let end = begins.get(h + 1).copied().unwrap_or(r.force.len());
            let rejected = c.rejected.or_else(|| clipping(r, begin, end, force.sign, o));
            if rejected.is_none() {
                spans.push((ri, begin, end));
            }
            hits.push(Hit {
                record: ri,
                sample: c.start,
                time_s: c.start as f64 / fs,
                peak_n: force.centred[c.peak],
                width_s: (c.end - c.start) as f64 / fs,
                rejected,
            });
        }
    }
    Ok((hits, spans))
}

/// FRFs of an impact test over one or more records of the same channels
/// and sampling; the hits of all records are averaged.
pub fn impact_frfs(records: &[ForcedSeries], o: &ImpactOptions) -> Result<ImpactFrfs, ModalError> {
    let first = records.first().ok_or_else(|| ModalError::Input("no record given".into()))?;
    check_alike(records)?;
    let fs = first.sample_rate_hz;
    let (hits, spans) = find_hits(records, o)?;
    if spans.is_empty() {
        return Err(no_usable_hit(records, &hits));
    }
    let n = hit_length(&spans, o, fs)?;
    let prepared = baselined(records, &spans, n);
    let tau_s = exponential_tau(o, &prepared, fs)?;
    let w: Vec<f64> = (0..n).map(|k| tau_s.map_or(1.0, |t| (-(k as f64) / fs / t).exp())).collect();
    let lines = n / 2 + 1;
    let freq: Vec<f64> = (0..lines).map(|k| k as f64 * fs / n as f64).collect();
    let (mut sff, mut sxf, sxx, per_hit) = spectra(first, &prepared, &w, &freq);
    // Lines where the force spectrum is 200 dB below its maximum carry no
    // information (a pulse's spectral zeros, the Nyquist line): zero there.
    let floor = 1e-20 * sff.iter().copied().fold(0.0, f64::max);
    for (k, v) in sff.iter_mut().enumerate() {
        if *v <= floor {
            *v = 0.0;
            for row in sxf.iter_mut() {
                row[k] = C64::new(0.0, 0.0);
            }
        }
    }
    let (h1, h2, coherence) = estimators(&sff, &sxf, &sxx);
    // One hit's H2 equals its H1 and its coherence is 1: they say nothing.
    let several = prepared.len() > 1;
    let h2 = several.then(|| {
        FrfSet::single_reference(freq.clone(), first.response_names.clone(), &first.force_name, first.kind, h2)
    });
    let coherence = several.then_some(coherence);
    let force_band_hz = force_band(&freq, &sff);
    Ok(ImpactFrfs {
        h1: FrfSet::single_reference(freq, first.response_names.clone(), &first.force_name, first.kind, h1),
        h2,
        coherence,
        per_hit,
        hits,
        record_samples: n,
        tau_s,
        force_band_hz,
    })
}

/// The error when no hit is usable: every hit found and why it was rejected.
fn no_usable_hit(records: &[ForcedSeries], hits: &[Hit]) -> ModalError {
    let reasons: Vec<String> = hits
        .iter()
        .map(|h| {
            format!("{} at {:.3} s: {}", records[h.record].origin, h.time_s, h.rejected.clone().unwrap_or_default())
        })
        .collect();
    ModalError::NoUsableHit(if reasons.is_empty() {
        "no hit found".into()
    } else {
        format!("every hit was rejected ({})", reasons.join("; "))
    })
}

/// Samples per hit: the shortest hit's span, cut to `record_s` if given;
/// at least 64.
fn hit_length(spans: &[(usize, usize, usize)], o: &ImpactOptions, fs: f64) -> Result<usize, ModalError> {
    let mut n = spans.iter().map(|(_, b, e)| e - b).min().expect("spans checked non-empty");
    if let Some(t) = o.record_s {
        n = n.min((t * fs).round() as usize);
    }
    if n < 64 {
        return Err(ModalError::NoUsableHit(format!(
            "the shortest hit record holds {n} samples ({:.4} s); at least 64 are needed for an FRF",
            n as f64 / fs
        )));
    }
    Ok(n)
}

/// Each hit's `n` samples with its baselines taken off (the force's
/// median, the responses' mean), the force windowed.
fn baselined(records: &[ForcedSeries], spans: &[(usize, usize, usize)], n: usize) -> Vec<(Vec<f64>, Vec<Vec<f64>>)> {
    spans
        .iter()
        .map(|&(ri, b, _)| {
            let r = &records[ri];
            let f = &r.force[b..b + n];
            let base = median(f);
            let fc: Vec<f64> = f.iter().map(|v| v - base).collect();
            let resp: Vec<Vec<f64>> = r
                .responses
                .iter()
                .map(|x| {
                    let s = &x[b..b + n];
                    let m = s.iter().sum::<f64>() / n as f64;
                    s.iter().map(|v| v - m).collect()
                })
                .collect();
            (force_window(&fc), resp)
        })
        .collect()
}

/// The exponential window's time constant, s (None: no window).
fn exponential_tau(
    o: &ImpactOptions,
    prepared: &[(Vec<f64>, Vec<Vec<f64>>)],
    fs: f64,
) -> Result<Option<f64>, ModalError> {
    Ok(match o.exponential {
        ExpWindow::None => None,
        ExpWindow::TauS(t) if t > 0.0 && t.is_finite() => Some(t),
        ExpWindow::TauS(t) => {
            return Err(ModalError::Input(format!("exponential window time constant {t} s must be positive")));
        }
        ExpWindow::Auto => auto_tau(prepared, fs),
    })
}

/// The summed auto- and cross-spectra of the hits under the window `w`
/// (G_ff, G_xf, G_xx per output), and each hit's own FRFs.
#[allow(clippy::type_complexity)]
fn spectra(
    first: &ForcedSeries,
    prepared: &[(Vec<f64>, Vec<Vec<f64>>)],
    w: &[f64],
    freq: &[f64],
) -> (Vec<f64>, Vec<Vec<C64>>, Vec<Vec<f64>>, Vec<FrfSet>) {
    let (n, lines) = (w.len(), freq.len());
    let no = first.responses.len();
    let mut fft = RealFft::new(n);
    let mut sff = vec![0.0; lines];
    let mut sxf = vec![vec![C64::new(0.0, 0.0); lines]; no];
    let mut sxx = vec![vec![0.0; lines]; no];
    let mut per_hit = Vec::new();
    for (f, resp) in prepared {
        let fw: Vec<f64> = f.iter().zip(w).map(|(a, b)| a * b).collect();
        let ff: Vec<C64> = fft.transform(&fw).to_vec();
        let mut hh = Vec::with_capacity(no);
        for (c, x) in resp.iter().enumerate() {
            let xw: Vec<f64> = x.iter().zip(w).map(|(a, b)| a * b).collect();
            let xf = fft.transform(&xw);
            hh.push(
                (0..lines).map(|k| if ff[k].norm_sqr() > 0.0 { xf[k] / ff[k] } else { C64::new(0.0, 0.0) }).collect(),
            );
            for k in 0..lines {
                sxf[c][k] += xf[k] * ff[k].conj();
                sxx[c][k] += xf[k].norm_sqr();
            }
        }
        for k in 0..lines {
            sff[k] += ff[k].norm_sqr();
        }
        per_hit.push(FrfSet::single_reference(
            freq.to_vec(),
            first.response_names.clone(),
            &first.force_name,
            first.kind,
            hh,
        ));
    }
    (sff, sxf, sxx, per_hit)
}

/// Keeps the force pulse and zeroes the rest of the record (the force
/// window): after the pulse, the force channel holds only noise, which would
/// otherwise enter every line of the spectrum. The window ends with a
/// half-cosine over the pulse's own length.
fn force_window(f: &[f64]) -> Vec<f64> {
    let big = f.iter().copied().max_by(|a, b| a.abs().total_cmp(&b.abs())).unwrap_or(0.0);
    let peak = f.iter().position(|v| *v == big).unwrap_or(0);
    let thr = 0.02 * big.abs();
    let mut end = peak;
    while end < f.len() && f[end].abs() > thr {
        end += 1;
    }
    let width = (end - peak).max(2) * 2;
    let stop = (end + width).min(f.len());
    f.iter()
        .enumerate()
        .map(|(k, v)| {
            if k < end {
                *v
            } else if k < stop {
                v * 0.5 * (1.0 + (std::f64::consts::PI * (k - end) as f64 / (stop - end) as f64).cos())
            } else {
                0.0
            }
        })
        .collect()
}

/// The time constant that brings the most truncated response (rms of its
/// last tenth over the largest rms of a tenth) down to 1 % at the record's
/// end; None when every response already decays below 1 %.
fn auto_tau(prepared: &[(Vec<f64>, Vec<Vec<f64>>)], fs: f64) -> Option<f64> {
    let mut worst: f64 = 0.0;
    for (_, resp) in prepared {
        for x in resp {
            let n = x.len();
            let part = (n / 10).max(1);
            let rms = |a: usize| (x[a..(a + part).min(n)].iter().map(|v| v * v).sum::<f64>() / part as f64).sqrt();
            let top = (0..10).map(|i| rms(i * part)).fold(0.0, f64::max);
            if top > 0.0 {
                worst = worst.max(rms(n - part) / top);
            }
        }
    }
    if worst <= 0.01 {
        return None;
    }
    let t = prepared[0].0.len() as f64 / fs;
    Some(t / (worst / 0.01).ln())
}

/// The band from the first line above 0 Hz to the last line before the
/// force spectrum first falls 20 dB below its maximum.
fn force_band(freq: &[f64], gff: &[f64]) -> (f64, f64) {
    let max = gff.iter().skip(1).copied().fold(0.0, f64::max);
    let mut hi = 1;
    while hi + 1 < gff.len() && gff[hi + 1] >= 0.01 * max {
        hi += 1;
    }
    (freq[1.min(freq.len() - 1)], freq[hi.min(freq.len() - 1)])
}
