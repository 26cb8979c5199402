//! A forced test's time series: one force channel and its responses, with
//! the checks every estimator needs (same channels, sampling and finite
//! samples) and the judgement of the excitation (impact or continuous).

use crate::{FrfKind, ModalError};

/// A time-series record with one force channel and its responses.
#[derive(Debug, Clone, PartialEq)]
pub struct ForcedSeries {
    /// Where it came from, for messages.
    pub origin: String,
    /// Sampling rate, Hz.
    pub sample_rate_hz: f64,
    /// The force, N.
    pub force: Vec<f64>,
    /// The force channel's name.
    pub force_name: String,
    /// Responses, all of one unit (`kind` says which).
    pub responses: Vec<Vec<f64>>,
    /// The response channels' names.
    pub response_names: Vec<String>,
    /// What the responses measure (displacement, velocity, acceleration).
    pub kind: FrfKind,
}

/// How the force signal looks: one or more short pulses, or a continuous
/// excitation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Excitation {
    /// One or more short pulses (a hammer).
    Impact,
    /// Random, burst or swept excitation.
    Continuous,
}

/// An impact test, or random/burst/swept excitation, judged from the force:
/// a crest factor (peak over rms, after the median is removed) above 6 with
/// under 2 % of the samples above a tenth of the peak is a train of pulses.
/// (A swept sine has a crest factor near 1.4, Gaussian noise 3-5; a 5 ms
/// hammer pulse in 1 s of record about 15.)
pub fn classify(force: &[f64]) -> Excitation {
    let base = median(force);
    let peak = force.iter().map(|v| (v - base).abs()).fold(0.0, f64::max);
    let rms = (force.iter().map(|v| (v - base).powi(2)).sum::<f64>() / force.len().max(1) as f64).sqrt();
    let above = force.iter().filter(|v| (*v - base).abs() > 0.1 * peak).count() as f64 / force.len().max(1) as f64;
    if rms > 0.0 && peak / rms > 6.0 && above < 0.02 { Excitation::Impact } else { Excitation::Continuous }
}

/// The median of a series (0 for an empty one).
pub(crate) fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[s.len() / 2]
}

/// Checks that the records can be averaged: responses, equal lengths,
/// finite samples, one sampling rate and the same channels.
pub(crate) fn check_alike(records: &[ForcedSeries]) -> Result<(), ModalError> {
    let first = &records[0];
    for r in records {
        if r.responses.is_empty() {
            return Err(ModalError::Input(format!(
                "{}: no response channel besides the force `{}`",
                r.origin, r.force_name
            )));
        }
        if r.responses.len() != r.response_names.len() || r.responses.iter().any(|x| x.len() != r.force.len()) {
            return Err(ModalError::Input(format!("{}: channels of unequal length", r.origin)));
        }
        if !(r.sample_rate_hz > 0.0 && r.sample_rate_hz.is_finite()) {
            return Err(ModalError::Input(format!("{}: sample rate {} Hz", r.origin, r.sample_rate_hz)));
        }
        if let Some(k) = r.force.iter().chain(r.responses.iter().flatten()).position(|v| !v.is_finite()) {
            return Err(ModalError::Input(format!(
                "{}: a sample is not finite (value {k} counted over the channels)",
                r.origin
            )));
        }
        if ((r.sample_rate_hz - first.sample_rate_hz) / first.sample_rate_hz).abs() > 1e-6 {
            return Err(ModalError::Input(format!(
                "{} is sampled at {} Hz, {} at {} Hz: records to average must share their sampling",
                r.origin, r.sample_rate_hz, first.origin, first.sample_rate_hz
            )));
        }
        if r.response_names != first.response_names || r.kind != first.kind {
            return Err(ModalError::Input(format!(
                "{} has responses {:?}, {} has {:?}: records to average must have the same channels (use --roving for a roving test)",
                r.origin, r.response_names, first.origin, first.response_names
            )));
        }
    }
    Ok(())
}
