//! Modal identification from free decays alone, no force channel: a
//! structure struck, plucked or released, any number of times, in one file
//! or several.
//!
//! 1. Each decay is found ([`find_decays`]; after an input stops, as after a
//!    shake table's sine, [`decays_after_input`]): a strike is where the response
//!    jumps to more than twice anything in the half second before its rise, and
//!    to a fifth of the file's largest motion; its decay runs from the peak
//!    (plus a settling time) to the next strike, cut where its envelope has
//!    sunk into the noise; it is kept if its last third moves at most half
//!    as much (rms) as its first, as a free decay does and a forced or
//!    ambient motion does not.
//! 2. The band is decimated to what it needs ([`decimate`]): a windowed-sinc
//!    low-pass run forwards and backwards (no phase shift), then every q-th
//!    sample, so that the realisation spends its orders on the band.
//! 3. ERA (Juang & Pappa 1985) on every decay and channel at once
//!    ([`crate::realisation`]), swept over model orders into a
//!    stabilisation diagram, the stable chains chosen as for LSCF.
//! 4. The modes' residues are fitted to each decay by least squares, which
//!    gives the synthesis error and each mode's share of the decays: what
//!    decides whether anything is a mode at all.
//! 5. Each mode is also estimated decay by decay with the paper's STFT
//!    method ([`crate::decay::stft_decay`], Bucher 2001): its spread over
//!    the decays is the estimate's repeatability.
//!
//! Mains lines (50 or 60 Hz and their harmonics, undamped) are recognised
//! and reported as such, not as modes.

use nalgebra::{DMatrix, DVector};

use crate::pole_clusters::{Selector, select_by_clusters};
use crate::realisation::{Hankel, decay_hankel, realise};
use crate::stabilisation::{Criteria, SelectedPole, StabilisationDiagram, select, stabilise};
use crate::{C64, ModalError};

/// One free decay found in a record: samples `start..end`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Decay {
    /// The record (file) it is in, 0-based.
    pub record: usize,
    /// First sample of the decay (after the peak and the settling time).
    pub start: usize,
    /// One past its last sample.
    pub end: usize,
    /// Its start, s from the record's first sample.
    pub start_s: f64,
    /// Its length, s.
    pub length_s: f64,
}

/// How decays are found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecayOptions {
    /// A strike reaches at least this fraction of the record's largest motion.
    pub threshold_fraction: f64,
    /// ... and more than `jump` times the largest motion of the `quiet_s` before it.
    pub jump: f64,
    /// Seconds looked back for the jump.
    pub quiet_s: f64,
    /// Longest rise from quiet to a strike's peak, s (a quarter period of
    /// the lowest mode of interest: 0.1 s down to 2.5 Hz).
    pub rise_s: f64,
    /// Skipped after the peak (the contact of a hammer, a release), s.
    pub settle_s: f64,
    /// Shortest decay kept, s.
    pub min_length_s: f64,
}

impl Default for DecayOptions {
    fn default() -> DecayOptions {
        DecayOptions {
            threshold_fraction: 0.2,
            jump: 2.0,
            quiet_s: 0.5,
            rise_s: 0.1,
            settle_s: 0.01,
            min_length_s: 0.5,
        }
    }
}

/// The free decays of one record's channels `x[c]`, sampled at `fs_hz`.
pub fn find_decays(x: &[Vec<f64>], fs_hz: f64, record: usize, o: &DecayOptions) -> Vec<Decay> {
    let s = motion(x);
    let n = s.len();
    if n < 4 {
        return Vec::new();
    }
    let quiet = ((o.quiet_s * fs_hz) as usize).max(1);
    // The motion rises over up to a quarter period of the lowest mode: the
    // quiet window ends `rise` samples before the sample judged.
    let rise = (o.rise_s * fs_hz) as usize;
    let mut strikes = Vec::new();
    let mut i = 0;
    while i < n {
        let to = i.saturating_sub(rise);
        let before = s[to.saturating_sub(quiet)..to].iter().copied().fold(0.0, f64::max);
        if s[i] >= o.threshold_fraction && s[i] > o.jump * before {
            // The strike's peak: the largest motion within the rise time.
            let end = (i + rise.max(1)).min(n);
            let peak = (i..end).max_by(|a, b| s[*a].total_cmp(&s[*b])).unwrap_or(i);
            strikes.push((to, peak));
            i = peak + quiet;
        } else {
            i += 1;
        }
    }
    let settle = (o.settle_s * fs_hz).ceil() as usize;
    // A decay ends where the next strike's rise may begin.
    let spans: Vec<(usize, usize)> =
        strikes.iter().enumerate().map(|(k, &(_, p))| (p + settle, strikes.get(k + 1).map_or(n, |q| q.0))).collect();
    decays_in(&s, &spans, fs_hz, record, o)
}

/// The free decays of `x[c]` after its input (a shake table's
/// acceleration, a shaker's force) stops: spans where the input's 0.1 s
/// rms stays below a tenth of its largest (and within 5 times its quietest
/// tenth) after having been above it.
pub fn decays_after_input(input: &[f64], x: &[Vec<f64>], fs_hz: f64, record: usize, o: &DecayOptions) -> Vec<Decay> {
    let s = motion(x);
    let n = s.len().min(input.len());
    if n < 4 {
        return Vec::new();
    }
    let u = motion(&[input[..n].to_vec()]);
    let w = ((0.1 * fs_hz) as usize).max(2);
    let rms = window_rms(&u, w);
    let mut sorted = rms.clone();
    sorted.sort_by(f64::total_cmp);
    let (floor, top) = (sorted[sorted.len() / 10], sorted[sorted.len() - 1]);
    let active: Vec<bool> = rms.iter().map(|r| *r > (0.1 * top).max(5.0 * floor)).collect();
    let settle = (o.settle_s * fs_hz).ceil() as usize + w;
    let mut spans = Vec::new();
    for k in 1..active.len() {
        if active[k - 1] && !active[k] {
            let next = (k..active.len()).find(|&j| active[j]).map_or(n, |j| j * w);
            spans.push(((k * w + settle).min(n), next));
        }
    }
    decays_in(&s, &spans, fs_hz, record, o)
}

/// The motion of `x[c]`: each channel about its median, over its largest
/// deviation from it, the largest over channels at each sample.
fn motion(x: &[Vec<f64>]) -> Vec<f64> {
    let n = x.first().map_or(0, Vec::len);
    let norm: Vec<(f64, f64)> = x
        .iter()
        .map(|c| {
            let mut v = c.clone();
            v.sort_by(f64::total_cmp);
            let med = v.get(v.len() / 2).copied().unwrap_or(0.0);
            let peak = c.iter().map(|a| (a - med).abs()).fold(0.0, f64::max);
            (med, if peak > 0.0 { peak } else { 1.0 })
        })
        .collect();
    (0..n).map(|i| x.iter().zip(&norm).map(|(c, (m, p))| (c[i] - m).abs() / p).fold(0.0, f64::max)).collect()
}

fn window_rms(s: &[f64], w: usize) -> Vec<f64> {
    s.chunks(w).map(|c| (c.iter().map(|v| v * v).sum::<f64>() / c.len() as f64).sqrt()).collect()
}

/// The spans `(start, end)` of the motion `s` that are free decays: each
/// cut where its 0.1 s rms stays within 3 times the record's noise floor
/// (its quietest tenth of windows), kept if its last third moves at most
/// half as much (rms) as its first and it lasts `min_length_s`.
fn decays_in(s: &[f64], spans: &[(usize, usize)], fs_hz: f64, record: usize, o: &DecayOptions) -> Vec<Decay> {
    let w = ((0.1 * fs_hz) as usize).max(2);
    let rms = window_rms(s, w);
    let mut sorted = rms.clone();
    sorted.sort_by(f64::total_cmp);
    let floor = sorted[sorted.len() / 10];
    let mut out = Vec::new();
    for &(start, end) in spans {
        let mut end = end.min(s.len());
        while end > start + w {
            let wi = (end - 1) / w;
            if rms[wi] > 3.0 * floor {
                break;
            }
            end = wi * w;
        }
        let third = end.saturating_sub(start) / 3;
        let energy = |a: usize, b: usize| s[a..b].iter().map(|v| v * v).sum::<f64>();
        let decaying = third > 0 && energy(end - third, end) <= 0.25 * energy(start, start + third);
        if decaying && (end - start) as f64 / fs_hz >= o.min_length_s {
            out.push(Decay {
                record,
                start,
                end,
                start_s: start as f64 / fs_hz,
                length_s: (end - start) as f64 / fs_hz,
            });
        }
    }
    out
}

/// `x` low-passed below 0.8 of the new Nyquist frequency and kept every
/// `q`-th sample: a Hamming-windowed sinc of 16 q + 1 taps, run forwards
/// and backwards so that no phase is added (its gain is squared: -100 dB
/// and more in the stop band, within 0.1 % to 0.6 of the new Nyquist).
pub fn decimate(x: &[f64], q: usize) -> Vec<f64> {
    if q <= 1 {
        return x.to_vec();
    }
    let half = 8 * q;
    let fc = 0.8 / q as f64 * 0.5;
    let taps: Vec<f64> = (0..=2 * half)
        .map(|k| {
            let m = k as f64 - half as f64;
            let sinc = if m == 0.0 {
                2.0 * fc
            } else {
                (2.0 * std::f64::consts::PI * fc * m).sin() / (std::f64::consts::PI * m)
            };
            sinc * (0.54 - 0.46 * (2.0 * std::f64::consts::PI * k as f64 / (2 * half) as f64).cos())
        })
        .collect();
    let sum: f64 = taps.iter().sum();
    let taps: Vec<f64> = taps.iter().map(|t| t / sum).collect();
    let filter = |v: &[f64]| -> Vec<f64> {
        (0..v.len())
            .map(|i| {
                let mut acc = 0.0;
                for (k, t) in taps.iter().enumerate() {
                    // Edges held at their end values, so a decay's start is not pulled to zero.
                    let j = (i + k).saturating_sub(half).min(v.len() - 1);
                    acc += t * v[j];
                }
                acc
            })
            .collect()
    };
    let once = filter(x);
    let mut back: Vec<f64> = once.into_iter().rev().collect();
    back = filter(&back);
    back.reverse();
    back.into_iter().step_by(q).collect()
}

/// The default upper edge of the band of responses `x[c]` sampled at
/// `fs_hz`: 1.5 times the frequency below which 99.9 % of their spectral
/// energy lies, within 0.4 of the rate.
pub fn energy_band_hz(x: &[Vec<f64>], fs_hz: f64) -> f64 {
    let n = x.first().map_or(0, Vec::len);
    let nfft = n.next_power_of_two().clamp(16, 1 << 20);
    let mut planner = rustfft::FftPlanner::new();
    let fft = planner.plan_fft_forward(nfft);
    let mut energy = vec![0.0; nfft / 2];
    for c in x {
        let mut b: Vec<rustfft::num_complex::Complex<f64>> =
            (0..nfft).map(|i| rustfft::num_complex::Complex::new(c.get(i).copied().unwrap_or(0.0), 0.0)).collect();
        fft.process(&mut b);
        for (e, v) in energy.iter_mut().zip(&b) {
            *e += v.norm_sqr();
        }
    }
    let total: f64 = energy.iter().skip(1).sum();
    let mut acc = 0.0;
    let df = fs_hz / nfft as f64;
    for (k, e) in energy.iter().enumerate().skip(1) {
        acc += e;
        if acc >= 0.999 * total {
            return (1.5 * k as f64 * df).min(0.4 * fs_hz);
        }
    }
    0.4 * fs_hz
}

/// The decimation factor that keeps `hi_hz` below 0.4 of the new rate.
pub fn decimation_for(fs_hz: f64, hi_hz: f64) -> usize {
    ((fs_hz / (2.5 * hi_hz)).floor() as usize).max(1)
}

/// A time-domain modal model: the chosen poles of a stabilisation diagram
/// with their residues fitted to the data.
#[derive(Debug, Clone)]
pub struct TimeModel {
    /// The diagram every order's poles went into.
    pub diagram: StabilisationDiagram,
    /// The chosen poles, ascending in frequency.
    pub poles: Vec<SelectedPole>,
    /// The realisation's singular values, largest first.
    pub singular_values: Vec<f64>,
    /// Per pole, its share of the synthesised decays' energy.
    pub contribution: Vec<f64>,
    /// Per pole, the largest over channels and decays of its share of the
    /// data's spectrum within its own half-power band (at least 3 lines).
    pub local_share: Vec<f64>,
    /// Residual energy over the data's energy.
    pub synthesis_error: f64,
    /// Model orders swept.
    pub orders: usize,
    /// Highest order.
    pub max_order: usize,
}

/// ERA's block rows for `decays` (as [`era`] takes them) sampled every
/// `dt_s`: `asked`, checked (2 to a third of the shortest decay), or enough
/// for the order and a lag window of a second or of
/// [`crate::ambient_choices::LAG_PERIODS`] periods of the lowest spectral
/// peak `lowest_hz`, whichever is longer (a second tells close modes apart
/// over their beat; a mode under 3 Hz needs longer to show its period),
/// within 240 Hankel rows and a third of the shortest decay; with why, in
/// words.
pub fn era_block_rows(
    decays: &[Vec<Vec<f64>>],
    dt_s: f64,
    max_order: usize,
    lowest_hz: Option<f64>,
    asked: Option<usize>,
) -> Result<(usize, String), ModalError> {
    let l = decays.first().map_or(0, Vec::len);
    let shortest = decays.iter().map(|d| d[0].len()).min().unwrap_or(0);
    if let Some(r) = asked {
        if !(2..=shortest / 3).contains(&r) {
            return Err(ModalError::Input(format!(
                "{r} block rows: between 2 and a third of the shortest decay's {shortest} samples"
            )));
        }
        return Ok((r, format!("ERA: {r} block rows (--block-rows)")));
    }
    let for_order = max_order.div_ceil(l.max(1)) + 1;
    let periods = crate::ambient_choices::LAG_PERIODS;
    let span_s = lowest_hz.map_or(1.0, |f| (periods / f).max(1.0));
    let for_span = ((span_s / dt_s).ceil() as usize).min(240 / l.max(1));
    let rows = for_order.max(for_span).max(2).min(shortest / 3);
    let why = match lowest_hz {
        Some(f) if periods / f > 1.0 => format!(
            "ERA: {rows} block rows, a lag window of {:.3} s ({periods} periods of the lowest peak, {f:.3} Hz, asked; within 240 Hankel rows and a third of the shortest decay)",
            rows as f64 * dt_s
        ),
        _ => format!(
            "ERA: {rows} block rows, a lag window of {:.3} s (a second asked, to tell close modes apart over their beat; within 240 Hankel rows and a third of the shortest decay)",
            rows as f64 * dt_s
        ),
    };
    Ok((rows, why))
}

/// ERA on free decays: `decays[d][c]` is channel c of decay d, sampled
/// every `dt_s`, swept and chosen as `sweep` says, residues fitted to every
/// decay, with `block_rows` block rows ([`era_block_rows`]).
pub fn era(decays: &[Vec<Vec<f64>>], dt_s: f64, sweep: Sweep, block_rows: usize) -> Result<TimeModel, ModalError> {
    let h = decay_hankel(decays, block_rows)?;
    TimeModel::from_hankel(&h, dt_s, sweep, decays)
}

/// What a realisation sweeps and keeps: orders up to `max_order`, poles in
/// `band_hz`, chains chosen by `criteria` (and `count`).
#[derive(Debug, Clone, Copy)]
pub struct Sweep {
    /// The highest model order (capped by the Hankel matrix's).
    pub max_order: usize,
    /// The band, Hz.
    pub band_hz: (f64, f64),
    /// The stabilisation criteria.
    pub criteria: Criteria,
    /// How many modes to keep (None: every mode the selector finds).
    pub count: Option<usize>,
    /// How the modes are chosen from the diagram.
    pub selector: Selector,
}

impl TimeModel {
    /// The one way from a block Hankel matrix to a time-domain model, for
    /// ERA (a Hankel of free decays) and SSI-cov (one of correlations):
    /// realised at every even order of the sweep, stabilised, the chains
    /// chosen, and the residues fitted to `data` (`data[d][c]`: the decays,
    /// or the correlation functions, which are free decays of the same
    /// poles), sampled every `dt_s`.
    pub fn from_hankel(h: &Hankel, dt_s: f64, sweep: Sweep, data: &[Vec<Vec<f64>>]) -> Result<TimeModel, ModalError> {
        let top = sweep.max_order.min(h.max_order());
        let orders: Vec<usize> = (1..=top / 2).map(|k| 2 * k).collect();
        let r = realise(h, dt_s, &orders, sweep.band_hz)?;
        let diagram = stabilise(r.orders, sweep.criteria);
        let poles = match sweep.selector {
            Selector::Clusters => select_by_clusters(&diagram, sweep.band_hz, sweep.count)?,
            Selector::Chains => select(&diagram, sweep.band_hz, sweep.count)?,
        };
        let (contribution, local_share, synthesis_error) = synthesis_of(data, dt_s, &poles);
        Ok(TimeModel {
            orders: diagram.orders.len(),
            max_order: top,
            diagram,
            poles,
            singular_values: r.singular_values,
            contribution,
            local_share,
            synthesis_error,
        })
    }
}

/// Residues of `poles` fitted to every decay (`decays[d][c]`, sampled every `dt_s`) and channel by least squares
/// (x(t) = sum_r 2 Re(a_r exp(lambda_r t))): each pole's contribution and
/// local share (as in [`TimeModel`]), and the synthesis error.
pub fn synthesis_of(decays: &[Vec<Vec<f64>>], dt_s: f64, poles: &[SelectedPole]) -> (Vec<f64>, Vec<f64>, f64) {
    let m = poles.len();
    let mut own = vec![0.0; m];
    let mut local = vec![0.0f64; m];
    let (mut resid, mut total) = (0.0, 0.0);
    for d in decays {
        let n = d[0].len();
        // Basis: Re and Im parts of exp(lambda t) for each pole.
        let basis = DMatrix::from_fn(n, 2 * m, |i, j| {
            let z = (poles[j / 2].pole.lambda * (i as f64 * dt_s)).exp();
            if j % 2 == 0 { z.re } else { -z.im }
        });
        let svd = basis.clone().svd(true, true);
        for x in d {
            let xv = DVector::from_column_slice(x);
            let Ok(coef) = svd.solve(&xv, 1e-12) else { continue };
            let fitted = &basis * &coef;
            resid += (&xv - &fitted).norm_squared();
            total += xv.norm_squared();
            let parts: Vec<Vec<f64>> = (0..m)
                .map(|r| {
                    (0..n).map(|i| basis[(i, 2 * r)] * coef[2 * r] + basis[(i, 2 * r + 1)] * coef[2 * r + 1]).collect()
                })
                .collect();
            for (r, p) in parts.iter().enumerate() {
                own[r] += p.iter().map(|v| v * v).sum::<f64>();
            }
            for (r, share) in local_shares(&parts, x, poles, dt_s).into_iter().enumerate() {
                local[r] = local[r].max(share);
            }
        }
    }
    let sum: f64 = own.iter().sum();
    let contribution = own.iter().map(|o| if sum > 0.0 { o / sum } else { 0.0 }).collect();
    (contribution, local, if total > 0.0 { resid / total } else { 1.0 })
}

/// Each part's share of the data's spectrum within its pole's half-power
/// band (at least three lines either side): near its own frequency, a mode
/// explains most of the data; a pole fitted to noise explains little. Each
/// pole is judged over its own life, five time constants (1/(zeta omega))
/// of the data: beyond them its part is gone and only noise would be counted.
fn local_shares(parts: &[Vec<f64>], data: &[f64], poles: &[SelectedPole], dt_s: f64) -> Vec<f64> {
    let n = data.len();
    let mut planner = rustfft::FftPlanner::new();
    let mut spectrum = |x: &[f64], nfft: usize| -> Vec<C64> {
        let fft = planner.plan_fft_forward(nfft);
        let mut b: Vec<rustfft::num_complex::Complex<f64>> =
            (0..nfft).map(|i| rustfft::num_complex::Complex::new(x.get(i).copied().unwrap_or(0.0), 0.0)).collect();
        fft.process(&mut b);
        b.into_iter().map(|c| C64::new(c.re, c.im)).collect()
    };
    poles
        .iter()
        .enumerate()
        .map(|(r, p)| {
            let f = p.pole.frequency_hz;
            let sigma = p.pole.damping_ratio * 2.0 * std::f64::consts::PI * f;
            let life = if sigma > 0.0 { (5.0 / (sigma * dt_s)).ceil() as usize } else { n };
            let len = life.clamp(64.min(n), n);
            let nfft = (2 * len).next_power_of_two().max(16);
            let own = spectrum(&parts[r][..len], nfft);
            let all = spectrum(&data[..len], nfft);
            let df = 1.0 / (nfft as f64 * dt_s);
            let half = (p.pole.damping_ratio * f).max(3.0 * df);
            let lo = ((f - half) / df).floor().max(0.0) as usize;
            let hi = (((f + half) / df).ceil() as usize).min(nfft / 2);
            let (mut num, mut den) = (0.0, 0.0);
            for (o, d) in own[lo..=hi].iter().zip(&all[lo..=hi]) {
                num += o.norm_sqr();
                den += d.norm_sqr().max(o.norm_sqr());
            }
            if den > 0.0 { (num / den).min(1.0) } else { 0.0 }
        })
        .collect()
}

/// The mains frequency (50 or 60 Hz) whose harmonic (1 to 10) `f_hz` is
/// within 0.2 Hz or 0.2 % of, for a pole damped less than 0.1 % of
/// critical: an electrical line, not a structure's mode.
pub fn mains_line(f_hz: f64, damping_ratio: f64) -> Option<(f64, usize)> {
    if damping_ratio >= 1e-3 {
        return None;
    }
    for mains in [50.0, 60.0] {
        let k = (f_hz / mains).round() as usize;
        if (1..=10).contains(&k) && (f_hz - k as f64 * mains).abs() <= (0.2f64).max(0.002 * f_hz) {
            return Some((mains, k));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring(n: usize, fs: f64, modes: &[(f64, f64, f64)]) -> Vec<f64> {
        crate::known_systems::free_decay(modes, fs, n, -std::f64::consts::FRAC_PI_2)
    }

    #[test]
    fn strikes_are_found_and_their_decays_cut_at_the_noise() {
        let fs = 1000.0;
        let mut x = vec![0.0; 8000];
        for (at, amp) in [(500, 1.0), (4500, 0.7)] {
            for (i, v) in ring(3500, fs, &[(12.0, 0.01, amp)]).into_iter().enumerate() {
                x[at + i] += v;
            }
        }
        let mut s = 7u64;
        for v in &mut x {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            *v += 1e-3 * (((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5);
        }
        let d = find_decays(&[x], fs, 0, &DecayOptions::default());
        assert_eq!(d.len(), 2, "{d:?}");
        assert!((d[0].start_s - 0.53).abs() < 0.03, "{d:?}");
        assert!((d[1].start_s - 4.53).abs() < 0.03, "{d:?}");
        assert!(d[0].end <= 4500, "{d:?}");
    }

    #[test]
    fn decimation_keeps_the_band_and_its_phase() {
        let fs = 1000.0;
        let x = ring(4000, fs, &[(10.0, 0.0, 1.0), (300.0, 0.0, 1.0)]);
        let y = decimate(&x, 5);
        let want = ring(4000, fs, &[(10.0, 0.0, 1.0)]);
        // Away from the ends, the 10 Hz line is kept and 300 Hz is gone.
        for (k, v) in y.iter().enumerate().skip(40).take(700) {
            assert!((v - want[5 * k]).abs() < 2e-3, "sample {k}: {v} against {}", want[5 * k]);
        }
    }

    #[test]
    fn mains_lines_are_named() {
        assert_eq!(mains_line(50.02, 1e-5), Some((50.0, 1)));
        assert_eq!(mains_line(180.1, 0.0), Some((60.0, 3)));
        assert_eq!(mains_line(50.0, 0.01), None);
        assert_eq!(mains_line(47.0, 0.0), None);
    }
}
