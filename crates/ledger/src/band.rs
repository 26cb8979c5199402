//! The verdict of a check judged by a propagated band: the published value,
//! give or take its printed rounding, inside the 5-95 % band a stage handed
//! in; the cause of a miss measured by the wider band with the readings.

use crate::{Band, Entry, Tolerance, Verdict};

/// A propagated-band check: the published value, give or take its printed
/// rounding, inside our band. The cause of a failure is measured when the
/// band with the readings drawn reaches it; else it must be the ledger's.
pub(crate) fn band_verdict(e: &Entry, t: &Tolerance, b: Option<&Band>) -> (Verdict, String, String, bool, bool) {
    let rounding = t.abs.unwrap_or(0.0);
    let Some(b) = b else {
        let why = format!("no band handed in yet; tolerance: {}", t.reason);
        return (Verdict::Pending, "inside our 5-95 % band".into(), why, false, false);
    };
    let meets = |lo: f64, hi: f64| e.published + rounding >= lo && e.published - rounding <= hi;
    let tolerance = format!("published ±{rounding} inside our 5-95 % band [{}, {}]", sig3(b.p05), sig3(b.p95));
    if meets(b.p05, b.p95) {
        return (Verdict::Pass, tolerance, format!("{} ({})", t.reason, b.over), false, false);
    }
    let side = if e.published < b.p05 { "below" } else { "above" };
    let reached = b.with_readings.filter(|[lo, hi]| meets(*lo, *hi));
    let reason = match (reached, &e.known_deviation) {
        (Some([lo, hi]), _) => format!(
            "known deviation: the published value lies {side} our band of the inputs' scatter ({}), but inside the band with the paper's unstated readings drawn among their alternatives as well, [{}, {}]: a reading the paper does not state is the measured cause",
            b.over,
            sig3(lo),
            sig3(hi)
        ),
        (None, Some(cause)) => format!("known deviation: {cause}"),
        (None, None) if e.cause_not_found.is_some() => format!(
            "cause not found: the published value lies {side} our band ({}) and {}; ruled out as well: {}",
            b.over,
            match b.with_readings {
                Some([lo, hi]) => format!("outside the band with the readings drawn too, [{}, {}]", sig3(lo), sig3(hi)),
                None => "no wider band was propagated".into(),
            },
            e.cause_not_found.as_deref().unwrap_or_default()
        ),
        (None, None) => format!(
            "the published value lies {side} our band ({}) and {}",
            b.over,
            match b.with_readings {
                Some([lo, hi]) => format!("outside the band with the readings drawn too, [{}, {}]", sig3(lo), sig3(hi)),
                None => "no wider band was propagated".into(),
            }
        ),
    };
    let known = reached.is_some() || e.known_deviation.is_some();
    (Verdict::Fail, tolerance, reason, known, reached.is_some())
}

/// The shared cause of the failures that the band with the readings drawn
/// explains.
pub const READINGS_CAUSE: &str = "the paper's unstated readings: the published value lies outside our band of the inputs' scatter but inside the band with the readings drawn among their alternatives as well";

fn sig3(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}
