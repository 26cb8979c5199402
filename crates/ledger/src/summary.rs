//! The counts of a set of checks: by verdict, by what each check tests
//! (reproduction, self-check, reading, input), and how the failures are
//! documented (a measured cause, a cause not found, or neither: CI fails).

use serde::Serialize;

use crate::{Check, Kind, Role, Verdict};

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
    /// Of the failures, those whose cause was looked for and not found
    /// (documented with what was ruled out).
    pub cause_not_found: usize,
    /// Of the failures, those the ledger does not document: CI fails on any.
    pub unexplained_failures: usize,
    /// Of the passes, those on emulated data built with the published value.
    pub pass_on_emulated_data: usize,
    /// Of the passes, inputs confirmed as used as printed (they test
    /// nothing of the paper's results, and are counted apart).
    pub inputs_used_as_printed: usize,
    /// Reproductions of printed numbers: [pass, fail].
    pub reproductions: [usize; 2],
    /// Self-checks on emulated data: [agree, differ].
    pub self_checks: [usize; 2],
    /// Readings of the paper's words: [hold, fail].
    pub readings: [usize; 2],
    /// Inputs: [used as printed, not].
    pub inputs: [usize; 2],
}

/// The counts of `checks`.
pub fn summarise(checks: &[Check]) -> Summary {
    let mut s = Summary::default();
    for c in checks {
        let slot = match c.kind {
            Kind::Reproduction => Some(&mut s.reproductions),
            Kind::SelfCheck => Some(&mut s.self_checks),
            Kind::Reading => Some(&mut s.readings),
            Kind::Input => Some(&mut s.inputs),
            Kind::Context => None,
        };
        match (slot, c.verdict) {
            (Some(slot), Verdict::Pass) => slot[0] += 1,
            (Some(slot), Verdict::Fail) => slot[1] += 1,
            _ => {}
        }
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
            Verdict::Fail if c.cause_not_found => {
                s.fail += 1;
                s.cause_not_found += 1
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
