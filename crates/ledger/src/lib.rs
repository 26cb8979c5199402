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

/// A tolerance and the reason it has this size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerance {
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
                    if t.abs.is_none() && t.rel.is_none() && t.log.is_none() {
                        return Err(bad("the tolerance names no abs, rel or log bound"));
                    }
                }
                (_, Some(_)) => return Err(bad("only results carry a tolerance")),
                _ => {}
            }
            if e.known_deviation.is_some() && e.role != Role::Result {
                return Err(bad("only a result can be a known deviation"));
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

    /// The verdict of every entry, given what the stages reproduced.
    pub fn evaluate(&self, reproduced: &[Reproduced]) -> Result<Vec<Check>, LedgerError> {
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
        Ok(self.entries.iter().map(|e| evaluate_entry(e, by_id.get(e.id.as_str()).copied())).collect())
    }
}

fn evaluate_entry(e: &Entry, r: Option<&Reproduced>) -> Check {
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
        (Role::Result, Some(r)) => {
            let t = e.tolerance.as_ref().expect("validated at parse time");
            let ok = within(t, e.published, r.value);
            let reason = match (&e.known_deviation, ok) {
                (Some(cause), false) => format!("known deviation: {cause}"),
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
        known_deviation: e.known_deviation.is_some() && verdict == Verdict::Fail,
        reason,
        section: r.map(|r| r.section.clone()),
        code: r.map(|r| r.code.clone()),
        on_emulated_data: e.on_emulated_data,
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

/// Counts of each verdict, and how many failures are not known deviations.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Summary {
    /// Checks that pass.
    pub pass: usize,
    /// Checks that fail.
    pub fail: usize,
    /// Checks pending (work not done).
    pub pending: usize,
    /// Context numbers nothing can check, each with its reason.
    pub context: usize,
    /// Of the failures, those with a documented cause.
    pub known_deviations: usize,
    /// Of the failures, those without: CI fails on any.
    pub unexplained_failures: usize,
    /// Of the passes, those on emulated data built with the published value.
    pub pass_on_emulated_data: usize,
    /// Of the passes, inputs confirmed as used as printed (they test
    /// nothing of the paper's results, and are counted apart).
    pub inputs_used_as_printed: usize,
}

/// The counts of `checks`.
pub fn summarise(checks: &[Check]) -> Summary {
    let mut s = Summary::default();
    for c in checks {
        match c.verdict {
            Verdict::Pass => {
                s.pass += 1;
                s.pass_on_emulated_data += usize::from(c.on_emulated_data);
                s.inputs_used_as_printed += usize::from(c.role == Role::Input)
            }
            Verdict::Fail if c.known_deviation => {
                s.fail += 1;
                s.known_deviations += 1
            }
            Verdict::Fail => {
                s.fail += 1;
                s.unexplained_failures += 1
            }
            Verdict::Pending => s.pending += 1,
            Verdict::Context => s.context += 1,
        }
    }
    s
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
tolerance = { rel = 0.01, reason = "rounding" }

[[entry]]
id = "b"
source = "Section 4"
quantity = "claim"
unit = "%"
published = 50.0
role = "result"
tolerance = { abs = 0.0, comparison = "at-least", reason = "the text says greater than" }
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
        let err = l.evaluate(&[rep("a", 10.0).from_emulated()]).unwrap_err();
        assert_eq!(err, LedgerError::EmulatedMark { id: "a".into(), stage: true });
        let marked =
            Ledger::parse(&TEXT.replacen("role = \"result\"", "role = \"result\"\non_emulated_data = true", 1), "t")
                .unwrap();
        assert!(marked.evaluate(&[rep("a", 10.0)]).is_err());
        let c = marked.evaluate(&[rep("a", 10.0).from_emulated()]).unwrap();
        assert!(c[0].on_emulated_data);
    }

    #[test]
    fn verdicts_follow_tolerances() {
        let l = Ledger::parse(TEXT, "t").unwrap();
        let c = l.evaluate(&[rep("a", 10.05), rep("b", 49.0), rep("c", 65.4)]).unwrap();
        assert_eq!(c[0].verdict, Verdict::Pass);
        assert_eq!(c[1].verdict, Verdict::Fail);
        assert!(c[1].known_deviation);
        assert_eq!(c[2].verdict, Verdict::Pass);
        let c = l.evaluate(&[rep("a", 10.2), rep("b", 51.0)]).unwrap();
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
        let c = Ledger::parse(with, "t").unwrap().evaluate(&[]).unwrap();
        assert_eq!((c[0].verdict, c[0].reason.as_str()), (Verdict::Context, "the test data are not published"));
        assert_eq!(summarise(&c).context, 1);
        let without = "[[entry]]\nid='x'\nsource='s'\nquantity='q'\nunit='1'\npublished=1.0\nrole='context'\n";
        assert!(matches!(Ledger::parse(without, "t"), Err(LedgerError::BadEntry { .. })));
    }

    #[test]
    fn nan_never_passes() {
        let t = Tolerance { abs: Some(1e9), rel: None, log: None, comparison: Comparison::Within, reason: "x".into() };
        assert!(!within(&t, 1.0, f64::NAN));
    }

    #[test]
    fn unknown_and_duplicate_ids_are_errors() {
        let l = Ledger::parse(TEXT, "t").unwrap();
        assert!(matches!(l.evaluate(&[rep("zzz", 1.0)]), Err(LedgerError::UnknownId { .. })));
        assert!(matches!(l.evaluate(&[rep("a", 1.0), rep("a", 1.0)]), Err(LedgerError::Duplicate { .. })));
    }

    #[test]
    fn a_result_without_a_reasoned_tolerance_is_rejected() {
        let bad = "[[entry]]\nid='x'\nsource='s'\nquantity='q'\nunit='1'\npublished=1.0\nrole='result'\n";
        assert!(matches!(Ledger::parse(bad, "t"), Err(LedgerError::BadEntry { .. })));
        let bad = "[[entry]]\nid='x'\nsource='s'\nquantity='q'\nunit='1'\npublished=1.0\nrole='result'\ntolerance={rel=0.1, reason=' '}\n";
        assert!(matches!(Ledger::parse(bad, "t"), Err(LedgerError::BadEntry { .. })));
    }
}
