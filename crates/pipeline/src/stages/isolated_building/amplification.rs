//! Why the top floor's acceleration exceeds the ground's under Fig. 12's
//! random input, measured on the run: how much of it lies above the
//! input's band (the building's own modes), and whether the moments it
//! exceeds the ground's peak follow the bearing's force reversals (the
//! vertex of Eq. (2), the rolling friction's reversal with the motion)
//! more often than the record as a whole does.

use bearing::G;
use dynamics::Response;
use report::fmt_plain;

/// The finding, in the text and, shorter, in the caption.
pub(super) struct Amplification {
    pub(super) sentence: String,
    pub(super) caption: String,
}

/// A kind of event of the bearing, and the samples it happens at.
struct Events {
    what: &'static str,
    at: Vec<bool>,
}

impl Events {
    /// The samples within `window` samples after an event.
    fn followed(&self, window: usize) -> Vec<bool> {
        let mut since = usize::MAX;
        self.at
            .iter()
            .map(|&e| {
                if e {
                    since = 0;
                } else if since != usize::MAX {
                    since += 1;
                }
                since <= window
            })
            .collect()
    }

    fn count(&self) -> usize {
        self.at.iter().filter(|e| **e).count()
    }
}

/// Measures why floor `top`'s absolute acceleration exceeds the ground's
/// (`ag`, m/s^2, every `dt_s`): the share of its variance above the
/// input's band (`f_hi_hz`; the ground has none there, so it is the
/// building's own modes), and, for each kind of force reversal of the
/// bearing, the share of the samples exceeding the ground's peak that fall
/// within one fixed-base period (`t1_s`) after one, against the share of
/// the whole record so placed (the control: a cause shows as at least 1.5
/// times the control).
///
/// Over a screen: the measurements of why the top floor exceeds the ground, in the order the paragraph states them; each block is one measured number.
pub(super) fn amplification(
    run: &Response,
    ag: &[f64],
    top: usize,
    dt_s: f64,
    f_hi_hz: f64,
    t1_s: f64,
) -> Amplification {
    let a = run.a_abs_of(top);
    let peak = |x: &[f64]| x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (a_peak, g_peak) = (peak(a), peak(ag));
    // Parseval over the record's lines, DC left out.
    let lines = identification::spectra::rfft(a);
    let df = 1.0 / (a.len() as f64 * dt_s);
    let energy = |keep: &dyn Fn(f64) -> bool| -> f64 {
        lines.iter().enumerate().skip(1).filter(|(k, _)| keep(*k as f64 * df)).map(|(_, c)| c.norm_sqr()).sum()
    };
    let above = energy(&|f| f > f_hi_hz) / energy(&|_| true).max(f64::MIN_POSITIVE);
    let strongest_hz = lines
        .iter()
        .enumerate()
        .filter(|(k, _)| *k as f64 * df > f_hi_hz)
        .max_by(|x, y| x.1.norm_sqr().total_cmp(&y.1.norm_sqr()))
        .map_or(f64::NAN, |(k, _)| k as f64 * df);
    let ub = run.u_of(0);
    let step = |k: usize| ub[k] - ub[k - 1];
    let kinds = [
        Events {
            what: "the base crosses the bearing's vertex (Eq. (2)'s restoring force reverses)",
            at: (0..ub.len()).map(|k| k > 0 && ub[k - 1] * ub[k] < 0.0).collect(),
        },
        Events {
            what: "the base reverses its motion (the rolling friction reverses)",
            at: (0..ub.len()).map(|k| k > 1 && step(k) * step(k - 1) < 0.0).collect(),
        },
    ];
    let window = (t1_s / dt_s).round() as usize;
    let exceeding: Vec<usize> = (0..a.len().min(ub.len())).filter(|k| a[*k].abs() > g_peak).collect();
    let findings: Vec<(String, bool)> = kinds
        .iter()
        .map(|e| {
            let near = e.followed(window);
            let of = |idx: &mut dyn Iterator<Item = usize>| -> f64 {
                let (mut n, mut hit) = (0usize, 0usize);
                for k in idx {
                    n += 1;
                    hit += usize::from(near[k]);
                }
                hit as f64 / n.max(1) as f64
            };
            let after = of(&mut exceeding.iter().copied());
            let control = of(&mut (0..near.len().min(a.len())));
            let cause = after > 1.5 * control;
            (
                format!(
                    "{} {} times, and {:.0} % of the samples above the ground's peak come within {t1_s:.3} s after, against {:.0} % of the record",
                    e.what,
                    e.count(),
                    100.0 * after,
                    100.0 * control
                ),
                cause,
            )
        })
        .collect();
    let causes: Vec<&str> = kinds.iter().zip(&findings).filter(|(_, f)| f.1).map(|(e, _)| e.what).collect();
    let conclusion = if exceeding.is_empty() {
        "the top floor never exceeds the ground's peak".to_string()
    } else if causes.is_empty() {
        "neither reversal explains the exceedances: the modes ring throughout the record".to_string()
    } else {
        format!("the exceedances follow when {}", causes.join(" and when "))
    };
    let measured = findings.iter().map(|f| f.0.as_str()).collect::<Vec<_>>().join("; ");
    Amplification {
        sentence: format!(
            "Why the top floor's acceleration (peak {:.2} g) exceeds the ground's (peak {:.2} g), measured on the run: {:.0} % of its variance lies above the input's {} Hz band (strongest at {strongest_hz:.1} Hz), where the ground has none: the building's own modes, driven by the bearing's force, the only force on the frame with content above the band (the frame is linear; the bearing's law is not). Within one fixed-base period ({t1_s:.3} s): {measured}; {conclusion}.",
            a_peak / G,
            g_peak / G,
            100.0 * above,
            fmt_plain(f_hi_hz)
        ),
        caption: format!(
            "The top floor's acceleration exceeds the ground's (peaks {:.2} g and {:.2} g) because the building's own modes ring, driven by the bearing's nonlinear force: {:.0} % of its variance lies above the input's band (strongest at {strongest_hz:.1} Hz); {conclusion} (section text).",
            a_peak / G,
            g_peak / G,
            100.0 * above
        ),
    }
}
