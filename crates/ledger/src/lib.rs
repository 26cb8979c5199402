//! The published-value ledger (`data/published.toml`).
//!
//! Every number the paper prints is an [`Entry`]: where it appears, its unit,
//! whether the model uses it as an input or it is a result to check, and for
//! results the tolerance with its reason.  Stages hand in what they
//! reproduced; [`Ledger::evaluate`] turns both into [`Check`]s.  Nothing here
//! computes a model result: published values are compared against, never used.

#![warn(missing_docs)]

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

mod band;
mod summary;
pub use band::READINGS_CAUSE;
use band::band_verdict;
pub use summary::{Summary, summarise};

/// How a published number takes part in the reproduction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Role {
    /// A parameter the model uses as printed; the check is that our
    /// parameter files carry exactly this value.
    Input,
    /// A result the pipeline recomputes from inputs and checks.
    Result,
    /// A number that describes the experiment but that neither an input of
    /// ours nor the paper's other numbers determine (the flexural test's
    /// span); listed with the reason, never checked.
    Context,
}

/// How the reproduced value is compared with the published one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Comparison {
    /// |ours - published| within the tolerance.
    #[default]
    Within,
    /// ours >= published - tolerance (claims such as "greater than 50 %").
    AtLeast,
    /// ours <= published + tolerance.
    AtMost,
}

/// What a tolerance's size rests on: a fact a reviewer can check.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Basis {
    /// Half the last printed digit (or a count, exact; or a bound the text
    /// states, "greater than 50 %", carried through the printed digits).
    PrintedPrecision,
    /// The 5-95 % band of our value when the inputs vary by their printed
    /// precision and stated scatter (`data/uncertainty.toml`), handed in by
    /// a stage as a [`Band`]; the printed rounding (`abs`) is added to it.
    PropagatedBand,
    /// The paper's own stated scatter (its standard deviations).
    StatedScatter,
    /// A qualitative claim ("excellent correlation") read as a number: the
    /// reading and why are the reason; counted apart from printed numbers.
    WordReading,
}

impl Basis {
    /// The basis in words, as the report's tables show it.
    pub fn words(self) -> &'static str {
        match self {
            Basis::PrintedPrecision => "printed precision",
            Basis::PropagatedBand => "propagated band",
            Basis::StatedScatter => "stated scatter",
            Basis::WordReading => "reading of the words",
        }
    }
}

/// A tolerance and the reason it has this size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerance {
    /// What the size rests on.
    pub basis: Basis,
    /// Absolute tolerance in the entry's unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub abs: Option<f64>,
    /// Relative tolerance (fraction of the published value).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rel: Option<f64>,
    /// Tolerance on |ln(ours / published)|.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log: Option<f64>,
    /// Within, at least or at most.
    #[serde(default)]
    pub comparison: Comparison,
    /// Why the tolerance has this size, written beside it.
    pub reason: String,
}

/// One published number.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Entry {
    /// Stable id, `table2/theta5/eq1/ub`: what stages reproduce it under.
    pub id: String,
    /// Where in the paper: "Table 1", "Section 4.1", ...
    pub source: String,
    /// What the number is, in words.
    pub quantity: String,
    /// Its unit as printed.
    pub unit: String,
    /// The value as printed.
    pub published: f64,
    /// Input, result or context.
    pub role: Role,
    /// A result's tolerance, with its reason.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<Tolerance>,
    /// For a failing check whose cause we found: the cause.  The check still
    /// shows as failing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub known_deviation: Option<String>,
    /// For a failing check whose cause we looked for and did not find: what
    /// was measured and ruled out. The check fails, is counted apart from
    /// the failures with a measured cause, and is documented (CI does not
    /// fail on it; it fails on a failure the ledger does not document).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cause_not_found: Option<String>,
    /// Which stage and issue will reproduce a result not reproduced yet.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pending_until: Option<String>,
    /// Anything else a reader of the ledger should know.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// Our value comes from an emulated recording that was built with this
    /// published value (Table 1's experimental columns, mu_r, d): a pass
    /// verifies the identification chain, not the paper, and is counted apart.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub on_emulated_data: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LedgerFile {
    entry: Vec<Entry>,
}

/// The whole ledger, in file order.
#[derive(Debug, Clone)]
pub struct Ledger {
    /// Every entry, in file order.
    pub entries: Vec<Entry>,
}

/// A value a stage reproduced for a ledger id.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reproduced {
    /// The ledger id.
    pub id: String,
    /// Our value, in the entry's unit.
    pub value: f64,
    /// The figure or table of the report it belongs to (an anchor name).
    pub section: String,
    /// The code that computes it (a path and function).
    pub code: String,
    /// Computed from an EMULATED recording (data/lab/): the stage says so,
    /// and the ledger's entry must say so too (`Entry::on_emulated_data`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub on_emulated_data: bool,
}

impl Reproduced {
    /// The same value, marked as computed from an EMULATED recording.
    pub fn from_emulated(mut self) -> Self {
        self.on_emulated_data = true;
        self
    }
}

/// The 5-95 % band of a reproduced value over the inputs' uncertainty, for
/// an entry whose tolerance is a [`Basis::PropagatedBand`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Band {
    /// The ledger id.
    pub id: String,
    /// The 5 % quantile, in the entry's unit.
    pub p05: f64,
    /// The 95 % quantile.
    pub p95: f64,
    /// What was varied and how many samples ("128 samples of the continuous
    /// parameters of data/uncertainty.toml").
    pub over: String,
    /// When the published value lies outside this band: a wider band, over
    /// the paper's unstated readings drawn among their alternatives as
    /// well, whose reaching the published value is the measured cause.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub with_readings: Option<[f64; 2]>,
}

/// What a check tests, and so how it is counted and which word it gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// A number the paper prints, recomputed from inputs.
    Reproduction,
    /// A value computed from an EMULATED recording that was built with the
    /// published value: it checks our chain, not the paper.
    SelfCheck,
    /// A qualitative claim, read as a number ([`Basis::WordReading`]).
    Reading,
    /// An input used as printed.
    Input,
    /// A context number.
    Context,
}

/// The verdict of one check.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// Ours is within the tolerance (or an input equals the printed value).
    Pass,
    /// Ours is outside the tolerance.
    Fail,
    /// Not reproduced yet: work not done.
    Pending,
    /// A context number that nothing of ours or of the paper determines:
    /// not checkable, with the reason in the ledger's note.
    Context,
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "fail",
            Verdict::Pending => "pending",
            Verdict::Context => "context",
        })
    }
}

/// One row of `report/checks.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// The ledger id.
    pub id: String,
    /// Where in the paper.
    pub source: String,
    /// What the number is.
    pub quantity: String,
    /// Its unit.
    pub unit: String,
    /// Input, result or context.
    pub role: Role,
    /// The printed value.
    pub published: f64,
    /// Ours, if a stage reproduced it.
    pub reproduced: Option<f64>,
    /// The tolerance, in words ("±1.5 % (rel)"), or "exact" for inputs.
    pub tolerance: String,
    /// Pass, fail or pending.
    pub verdict: Verdict,
    /// Whether a failure has a documented cause (`Entry::known_deviation`).
    pub known_deviation: bool,
    /// Whether a failure's cause was looked for and not found, with what was
    /// ruled out in `reason` (`Entry::cause_not_found`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub cause_not_found: bool,
    /// A failure's cause in words shared by every check it explains (the
    /// reason carries the check's own numbers): what the report groups by.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cause: Option<String>,
    /// Why the tolerance is what it is, why the check is pending, or the
    /// known deviation's cause.
    pub reason: String,
    /// The report section (anchor) that reproduced it.
    pub section: Option<String>,
    /// The code that computed ours.
    pub code: Option<String>,
    /// See `Entry::on_emulated_data`.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub on_emulated_data: bool,
    /// What the check tests.
    pub kind: Kind,
    /// What its tolerance rests on (none for an input or a context
    /// number): a word reading is not a number the paper prints.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub basis: Option<Basis>,
}

impl Check {
    /// Whether the check stands for a number the paper prints (not a
    /// reading of its words, whose threshold is ours).
    pub fn is_printed_number(&self) -> bool {
        self.basis != Some(Basis::WordReading)
    }
}

impl Check {
    /// The verdict in the word a reader sees: a self-check "agrees" or
    /// "differs", never "pass"; a reading "holds" or "does not hold".
    pub fn verdict_word(&self) -> &'static str {
        match (self.kind, self.verdict, self.known_deviation) {
            (Kind::SelfCheck, Verdict::Pass, _) => "self-check: agrees",
            (Kind::SelfCheck, Verdict::Fail, _) => "self-check: differs",
            (Kind::Reading, Verdict::Pass, _) => "reading holds",
            (Kind::Reading, Verdict::Fail, true) => "reading fails (known deviation)",
            (Kind::Reading, Verdict::Fail, false) if self.cause_not_found => "reading fails (cause not found)",
            (Kind::Reading, Verdict::Fail, false) => "READING FAILS",
            (_, Verdict::Pass, _) => "pass",
            (_, Verdict::Fail, true) => "fail (known deviation)",
            (_, Verdict::Fail, false) if self.cause_not_found => "fail (cause not found)",
            (_, Verdict::Fail, false) => "FAIL",
            (_, Verdict::Pending, _) => "pending",
            (_, Verdict::Context, _) => "context",
        }
    }
}

/// What is wrong with the ledger file or with what stages handed in.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LedgerError {
    /// The file is not TOML of the ledger's layout.
    #[error("{origin}: not a valid ledger: {message}")]
    Toml {
        /// The file.
        origin: String,
        /// The parser's message, with line and column.
        message: String,
    },
    /// An entry breaks a rule of the ledger.
    #[error("{origin}: entry `{id}`: {reason}")]
    BadEntry {
        /// The file.
        origin: String,
        /// The entry's id.
        id: String,
        /// The rule it breaks.
        reason: String,
    },
    /// A stage handed in a value for an id the ledger does not list.
    #[error("a stage reproduced `{id}`, which the ledger does not list")]
    UnknownId {
        /// The id.
        id: String,
    },
    /// Two stages (or one twice) handed in the same id.
    #[error("`{id}` was reproduced twice (by {first} and {second})")]
    Duplicate {
        /// The id.
        id: String,
        /// The first code that reproduced it.
        first: String,
        /// The second.
        second: String,
    },
    /// A band for an entry whose tolerance is not a propagated band, or two
    /// for one entry.
    #[error("`{id}`: {reason}")]
    BadBand {
        /// The id.
        id: String,
        /// What is wrong.
        reason: String,
    },
    /// A stage and the ledger disagree on whether a value comes from an
    /// emulated recording: every check on emulated data is marked so.
    #[error(
        "`{id}`: the stage {} it from an EMULATED recording but data/published.toml {} (set `on_emulated_data` to match)",
        if *stage { "computes" } else { "does not compute" },
        if *stage { "does not mark it" } else { "marks it as such" }
    )]
    EmulatedMark {
        /// The id.
        id: String,
        /// What the stage says.
        stage: bool,
    },
}

impl Ledger {
    /// Parses the ledger text; `origin` names the file in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Self, LedgerError> {
        let file: LedgerFile =
            toml::from_str(text).map_err(|e| LedgerError::Toml { origin: origin.into(), message: e.to_string() })?;
        let mut seen = BTreeMap::new();
        for e in &file.entry {
            let bad =
                |reason: &str| LedgerError::BadEntry { origin: origin.into(), id: e.id.clone(), reason: reason.into() };
            if seen.insert(e.id.clone(), ()).is_some() {
                return Err(bad("the id appears twice"));
            }
            if !e.published.is_finite() {
                return Err(bad("published value is not finite"));
            }
            match (&e.role, &e.tolerance) {
                (Role::Result, None) => return Err(bad("a result needs a tolerance with its reason")),
                (Role::Result, Some(t)) => {
                    if t.reason.trim().is_empty() {
                        return Err(bad("the tolerance has no reason"));
                    }
                    let bounds = [t.abs.is_some(), t.rel.is_some(), t.log.is_some()];
                    match t.basis {
                        Basis::PropagatedBand if bounds[1] || bounds[2] => {
                            return Err(bad("a propagated band takes only `abs`, the printed rounding"));
                        }
                        Basis::PropagatedBand => {}
                        _ if !bounds.contains(&true) => {
                            return Err(bad("the tolerance names no abs, rel or log bound"));
                        }
                        _ => {}
                    }
                }
                (_, Some(_)) => return Err(bad("only results carry a tolerance")),
                _ => {}
            }
            if (e.known_deviation.is_some() || e.cause_not_found.is_some()) && e.role != Role::Result {
                return Err(bad("only a result can be a known deviation"));
            }
            if e.known_deviation.is_some() && e.cause_not_found.is_some() {
                return Err(bad("a failure has a measured cause or a cause not found, not both"));
            }
            if e.role == Role::Context && e.note.as_deref().is_none_or(|n| n.trim().is_empty()) {
                return Err(bad("a context number needs a note saying why nothing can check it"));
            }
        }
        Ok(Ledger { entries: file.entry })
    }

    /// The entry of `id`, if the ledger lists it.
    pub fn get(&self, id: &str) -> Option<&Entry> {
        self.entries.iter().find(|e| e.id == id)
    }

    /// The verdict of every entry, given what the stages reproduced and the
    /// bands they propagated.
    pub fn evaluate(&self, reproduced: &[Reproduced], bands: &[Band]) -> Result<Vec<Check>, LedgerError> {
        let mut band_of: BTreeMap<&str, &Band> = BTreeMap::new();
        for b in bands {
            let basis = self.get(&b.id).and_then(|e| e.tolerance.as_ref()).map(|t| t.basis);
            if basis != Some(Basis::PropagatedBand) {
                return Err(LedgerError::BadBand {
                    id: b.id.clone(),
                    reason: "a band was handed in, but the ledger's tolerance is not a propagated band".into(),
                });
            }
            if !(b.p05.is_finite() && b.p95.is_finite() && b.p05 <= b.p95) {
                return Err(LedgerError::BadBand { id: b.id.clone(), reason: format!("band [{}, {}]", b.p05, b.p95) });
            }
            if band_of.insert(&b.id, b).is_some() {
                return Err(LedgerError::BadBand { id: b.id.clone(), reason: "two bands".into() });
            }
        }
        let mut by_id: BTreeMap<&str, &Reproduced> = BTreeMap::new();
        for r in reproduced {
            if self.get(&r.id).is_none() {
                return Err(LedgerError::UnknownId { id: r.id.clone() });
            }
            if let Some(prev) = by_id.insert(&r.id, r) {
                return Err(LedgerError::Duplicate {
                    id: r.id.clone(),
                    first: prev.code.clone(),
                    second: r.code.clone(),
                });
            }
            if self.get(&r.id).is_some_and(|e| e.on_emulated_data != r.on_emulated_data) {
                return Err(LedgerError::EmulatedMark { id: r.id.clone(), stage: r.on_emulated_data });
            }
        }
        Ok(self
            .entries
            .iter()
            .map(|e| evaluate_entry(e, by_id.get(e.id.as_str()).copied(), band_of.get(e.id.as_str()).copied()))
            .collect())
    }
}

/// What a check of `e` tests.
pub fn kind_of(e: &Entry) -> Kind {
    match (e.role, e.on_emulated_data, e.tolerance.as_ref().map(|t| t.basis)) {
        (Role::Input, ..) => Kind::Input,
        (Role::Context, ..) => Kind::Context,
        (_, true, _) => Kind::SelfCheck,
        (_, _, Some(Basis::WordReading)) => Kind::Reading,
        _ => Kind::Reproduction,
    }
}

fn evaluate_entry(e: &Entry, r: Option<&Reproduced>, band: Option<&Band>) -> Check {
    let mut known = e.known_deviation.is_some();
    let mut by_readings = false;
    let (verdict, tolerance, reason) = match (e.role, r) {
        (Role::Context, _) => (Verdict::Context, "—".to_string(), e.note.clone().unwrap_or_default()),
        (Role::Input, Some(r)) => {
            let ok = r.value == e.published;
            (
                if ok { Verdict::Pass } else { Verdict::Fail },
                "exact".to_string(),
                "an input is used exactly as printed".to_string(),
            )
        }
        (Role::Input, None) => (Verdict::Pending, "exact".into(), "no stage uses this input yet".into()),
        (Role::Result, None) => {
            let t = e.tolerance.as_ref().expect("validated at parse time");
            let why = match &e.pending_until {
                Some(p) => format!("not reproduced yet ({p}); tolerance: {}", t.reason),
                None => format!("not reproduced yet; tolerance: {}", t.reason),
            };
            (Verdict::Pending, describe(t), why)
        }
        (Role::Result, Some(_)) if e.tolerance.as_ref().is_some_and(|t| t.basis == Basis::PropagatedBand) => {
            let t = e.tolerance.as_ref().expect("validated at parse time");
            let (verdict, tolerance, reason, k, readings) = band_verdict(e, t, band);
            known = k;
            by_readings = readings;
            (verdict, tolerance, reason)
        }
        (Role::Result, Some(r)) => {
            let t = e.tolerance.as_ref().expect("validated at parse time");
            let ok = within(t, e.published, r.value);
            let reason = match (&e.known_deviation, &e.cause_not_found, ok) {
                (Some(cause), _, false) => format!("known deviation: {cause}"),
                (None, Some(ruled_out), false) => format!("cause not found; ruled out: {ruled_out}"),
                _ => t.reason.clone(),
            };
            (if ok { Verdict::Pass } else { Verdict::Fail }, describe(t), reason)
        }
    };
    Check {
        id: e.id.clone(),
        source: e.source.clone(),
        quantity: e.quantity.clone(),
        unit: e.unit.clone(),
        role: e.role,
        published: e.published,
        reproduced: r.map(|r| r.value),
        tolerance,
        verdict,
        known_deviation: known && verdict == Verdict::Fail,
        cause_not_found: !known && e.cause_not_found.is_some() && verdict == Verdict::Fail,
        cause: (verdict == Verdict::Fail).then(|| match (by_readings, &e.known_deviation, &e.cause_not_found) {
            (true, ..) => READINGS_CAUSE.to_string(),
            (false, Some(cause), _) => cause.clone(),
            (false, None, Some(ruled_out)) => format!("cause not found; ruled out: {ruled_out}"),
            (false, None, None) => "no documented cause".to_string(),
        }),
        reason,
        section: r.map(|r| r.section.clone()),
        code: r.map(|r| r.code.clone()),
        on_emulated_data: e.on_emulated_data,
        kind: kind_of(e),
        basis: e.tolerance.as_ref().map(|t| t.basis),
    }
}

/// Whether `ours` meets the tolerance around `published`.  With several
/// bounds given, the check passes when any of them holds (each is stated
/// with its reason; the loosest governs).
pub fn within(t: &Tolerance, published: f64, ours: f64) -> bool {
    if !ours.is_finite() {
        return false;
    }
    let diff = ours - published;
    let slack = |d: f64| -> bool {
        let signed = match t.comparison {
            Comparison::Within => d.abs(),
            Comparison::AtLeast => -d,
            Comparison::AtMost => d,
        };
        let abs_ok = t.abs.is_some_and(|a| signed <= a);
        let rel_ok = t.rel.is_some_and(|r| signed <= r * published.abs());
        let log_ok = t.log.is_some_and(|l| {
            if published <= 0.0 || ours <= 0.0 {
                return false;
            }
            let ld = (ours / published).ln();
            let s = match t.comparison {
                Comparison::Within => ld.abs(),
                Comparison::AtLeast => -ld,
                Comparison::AtMost => ld,
            };
            s <= l
        });
        abs_ok || rel_ok || log_ok
    };
    slack(diff)
}

/// A tolerance in words.
pub fn describe(t: &Tolerance) -> String {
    let mut parts = Vec::new();
    if let Some(a) = t.abs {
        parts.push(format!("±{a}"));
    }
    if let Some(r) = t.rel {
        parts.push(format!("±{} %", trim(r * 100.0)));
    }
    if let Some(l) = t.log {
        parts.push(format!("|ln ratio| ≤ {l}"));
    }
    let body = parts.join(" or ");
    match t.comparison {
        Comparison::Within => body,
        Comparison::AtLeast => format!("≥ published, less {body}"),
        Comparison::AtMost => format!("≤ published, plus {body}"),
    }
}

fn trim(v: f64) -> String {
    let s = format!("{v:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Score of a reading: the rms over entries of the relative error of `ours`
/// against `target`, in percent; infinite when `ours` is missing entries.
pub fn rms_relative_error_pct(ours: &[f64], target: &[f64]) -> f64 {
    if ours.len() < target.len() || target.is_empty() {
        return f64::INFINITY;
    }
    let s: f64 = ours.iter().zip(target).map(|(a, b)| ((a - b) / b * 100.0).powi(2)).sum();
    (s / target.len() as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r#"
[[entry]]
id = "a"
source = "Table 1"
quantity = "f"
unit = "Hz"
published = 10.0
role = "result"
tolerance = { basis = "printed-precision", rel = 0.01, reason = "rounding" }

[[entry]]
id = "b"
source = "Section 4"
quantity = "claim"
unit = "%"
published = 50.0
role = "result"
tolerance = { basis = "printed-precision", abs = 0.0, comparison = "at-least", reason = "the text says greater than" }
known_deviation = "we found why"

[[entry]]
id = "c"
source = "Section 3"
quantity = "E"
unit = "GPa"
published = 65.4
role = "input"
"#;

    fn rep(id: &str, v: f64) -> Reproduced {
        Reproduced { id: id.into(), value: v, section: "s".into(), code: "c".into(), on_emulated_data: false }
    }

    /// A value from an emulated recording must be marked so in the ledger,
    /// and a marked entry must come from one.
    #[test]
    fn emulated_data_is_marked_on_both_sides() {
        let l = Ledger::parse(TEXT, "t").unwrap();
        let err = l.evaluate(&[rep("a", 10.0).from_emulated()], &[]).unwrap_err();
        assert_eq!(err, LedgerError::EmulatedMark { id: "a".into(), stage: true });
        let marked =
            Ledger::parse(&TEXT.replacen("role = \"result\"", "role = \"result\"\non_emulated_data = true", 1), "t")
                .unwrap();
        assert!(marked.evaluate(&[rep("a", 10.0)], &[]).is_err());
        let c = marked.evaluate(&[rep("a", 10.0).from_emulated()], &[]).unwrap();
        assert!(c[0].on_emulated_data);
    }

    #[test]
    fn verdicts_follow_tolerances() {
        let l = Ledger::parse(TEXT, "t").unwrap();
        let c = l.evaluate(&[rep("a", 10.05), rep("b", 49.0), rep("c", 65.4)], &[]).unwrap();
        assert_eq!(c[0].verdict, Verdict::Pass);
        assert_eq!(c[1].verdict, Verdict::Fail);
        assert!(c[1].known_deviation);
        assert_eq!(c[2].verdict, Verdict::Pass);
        let c = l.evaluate(&[rep("a", 10.2), rep("b", 51.0)], &[]).unwrap();
        assert_eq!(c[0].verdict, Verdict::Fail);
        assert!(!c[0].known_deviation);
        assert_eq!(c[1].verdict, Verdict::Pass);
        assert!(!c[1].known_deviation, "a passing check is never a deviation");
        assert_eq!(c[2].verdict, Verdict::Pending);
        let s = summarise(&c);
        assert_eq!((s.pass, s.fail, s.pending, s.unexplained_failures), (1, 1, 1, 1));
    }

    #[test]
    fn a_context_number_has_a_verdict_and_needs_its_reason() {
        let with = "[[entry]]\nid='x'\nsource='s'\nquantity='q'\nunit='1'\npublished=1.0\nrole='context'\nnote='the test data are not published'\n";
        let c = Ledger::parse(with, "t").unwrap().evaluate(&[], &[]).unwrap();
        assert_eq!((c[0].verdict, c[0].reason.as_str()), (Verdict::Context, "the test data are not published"));
        assert_eq!(summarise(&c).context, 1);
        let without = "[[entry]]\nid='x'\nsource='s'\nquantity='q'\nunit='1'\npublished=1.0\nrole='context'\n";
        assert!(matches!(Ledger::parse(without, "t"), Err(LedgerError::BadEntry { .. })));
    }

    #[test]
    fn nan_never_passes() {
        let t = Tolerance {
            basis: Basis::PrintedPrecision,
            abs: Some(1e9),
            rel: None,
            log: None,
            comparison: Comparison::Within,
            reason: "x".into(),
        };
        assert!(!within(&t, 1.0, f64::NAN));
    }

    const BANDED: &str = "[[entry]]\nid='x'\nsource='Table 2'\nquantity='q'\nunit='1'\npublished=0.30\nrole='result'\ntolerance={basis='propagated-band', abs=0.005, reason='printed to 0.01'}\n";

    fn band(lo: f64, hi: f64, with: Option<[f64; 2]>) -> Band {
        Band { id: "x".into(), p05: lo, p95: hi, over: "n samples".into(), with_readings: with }
    }

    /// The published value, give or take its rounding, inside the band
    /// passes; outside it fails, explained only when the band with the
    /// readings reaches it or the ledger names a cause.
    #[test]
    fn a_propagated_band_judges_the_published_value() {
        let l = Ledger::parse(BANDED, "t").unwrap();
        let judge = |b: Band| l.evaluate(&[rep("x", 0.4)], &[b]).unwrap().remove(0);
        assert_eq!(judge(band(0.301, 0.5, None)).verdict, Verdict::Pass, "within the rounding");
        let c = judge(band(0.31, 0.5, None));
        assert_eq!((c.verdict, c.known_deviation), (Verdict::Fail, false));
        let c = judge(band(0.31, 0.5, Some([0.25, 0.6])));
        assert_eq!((c.verdict, c.known_deviation), (Verdict::Fail, true));
        assert!(c.reason.contains("unstated readings"), "{}", c.reason);
        let c = judge(band(0.31, 0.5, Some([0.31, 0.6])));
        assert!(!c.known_deviation);
        let pending = l.evaluate(&[rep("x", 0.4)], &[]).unwrap();
        assert_eq!(pending[0].verdict, Verdict::Pending);
        assert!(matches!(l.evaluate(&[], &[band(0.2, 0.1, None)]), Err(LedgerError::BadBand { .. })));
        let other = Ledger::parse(TEXT, "t").unwrap();
        let mut b = band(0.0, 1.0, None);
        b.id = "a".into();
        assert!(matches!(other.evaluate(&[], &[b]), Err(LedgerError::BadBand { .. })), "a band needs a banded entry");
        assert!(Ledger::parse(&BANDED.replace("abs=0.005", "rel=0.1"), "t").is_err());
    }

    /// A self-check and a reading get their own words and counts.
    #[test]
    fn self_checks_and_readings_are_apart() {
        let marked = TEXT.replacen("role = \"result\"", "role = \"result\"\non_emulated_data = true", 1);
        let marked =
            marked.replacen("basis = \"printed-precision\", abs = 0.0", "basis = \"word-reading\", abs = 0.0", 1);
        let l = Ledger::parse(&marked, "t").unwrap();
        let c = l.evaluate(&[rep("a", 10.0).from_emulated(), rep("b", 51.0)], &[]).unwrap();
        assert_eq!((c[0].kind, c[0].verdict_word()), (Kind::SelfCheck, "self-check: agrees"));
        assert_eq!((c[1].kind, c[1].verdict_word()), (Kind::Reading, "reading holds"));
        let s = summarise(&c);
        assert_eq!((s.self_checks, s.readings, s.reproductions), ([1, 0], [1, 0], [0, 0]));
    }

    #[test]
    fn unknown_and_duplicate_ids_are_errors() {
        let l = Ledger::parse(TEXT, "t").unwrap();
        assert!(matches!(l.evaluate(&[rep("zzz", 1.0)], &[]), Err(LedgerError::UnknownId { .. })));
        assert!(matches!(l.evaluate(&[rep("a", 1.0), rep("a", 1.0)], &[]), Err(LedgerError::Duplicate { .. })));
    }

    #[test]
    fn a_result_without_a_reasoned_tolerance_is_rejected() {
        let bad = "[[entry]]\nid='x'\nsource='s'\nquantity='q'\nunit='1'\npublished=1.0\nrole='result'\n";
        assert!(matches!(Ledger::parse(bad, "t"), Err(LedgerError::BadEntry { .. })));
        let bad = "[[entry]]\nid='x'\nsource='s'\nquantity='q'\nunit='1'\npublished=1.0\nrole='result'\ntolerance={basis='printed-precision', rel=0.1, reason=' '}\n";
        assert!(matches!(Ledger::parse(bad, "t"), Err(LedgerError::BadEntry { .. })));
    }
}
