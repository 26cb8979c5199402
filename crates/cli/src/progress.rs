//! What the tool says of its work, apart from its results: progress of
//! long work on a terminal only (a line on stderr rewritten in place: done
//! of total, elapsed, time left, at most twice a second; nothing at all
//! when stderr is piped or redirected, so that scripts see only results),
//! the files written, and under `--verbose` each step and its time.
//!
//! `--quiet` keeps results, warnings (they say a result is not to be
//! trusted) and errors, and drops the rest.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicU8, Ordering};
use std::time::Instant;

/// How much the tool says of its work (`--quiet`, default, `--verbose`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Verbosity {
    /// Results, warnings and errors only.
    Quiet,
    /// Also the progress of long work (on a terminal) and the files written.
    Normal,
    /// Also each step, the time it took and the solver's statistics.
    Verbose,
}

static VERBOSITY: AtomicU8 = AtomicU8::new(Verbosity::Normal as u8);

/// Sets how much the tool says, once, from the command line.
pub fn set_verbosity(v: Verbosity) {
    VERBOSITY.store(v as u8, Ordering::Relaxed);
}

/// How much the tool says.
pub fn verbosity() -> Verbosity {
    match VERBOSITY.load(Ordering::Relaxed) {
        0 => Verbosity::Quiet,
        1 => Verbosity::Normal,
        _ => Verbosity::Verbose,
    }
}

/// Says on stderr what was done (`wrote FILE`), unless `--quiet`.
pub fn note(what: impl std::fmt::Display) {
    if verbosity() >= Verbosity::Normal {
        eprintln!("{what}");
    }
}

/// Says on stderr a detail of the work (a step, its time, a solver's
/// statistics), under `--verbose` only.
pub fn detail(what: impl std::fmt::Display) {
    if verbosity() >= Verbosity::Verbose {
        eprintln!("{what}");
    }
}

/// Times a step of the work: under `--verbose`, `name: N ms` on stderr
/// when the step ends (the guard is dropped).
#[must_use = "the step is timed until the guard is dropped"]
pub struct Step {
    name: String,
    start: Instant,
}

/// Starts timing the step `name`.
pub fn step(name: impl Into<String>) -> Step {
    Step { name: name.into(), start: Instant::now() }
}

impl Drop for Step {
    fn drop(&mut self) {
        detail(format_args!("{}: {:.1} ms", self.name, self.start.elapsed().as_secs_f64() * 1e3));
    }
}

/// A progress line for one piece of work, drawn by indicatif (the one
/// renderer, which `cargo xtask reproduce` uses as well): done of total,
/// elapsed and time left, rewritten in place at most a few times a second.
pub struct Meter {
    bar: indicatif::ProgressBar,
}

impl Meter {
    /// A meter counting `what` (`"samples"`), shown only on a terminal and
    /// not under `--quiet`.
    pub fn new(what: &'static str) -> Meter {
        Meter::shown_if(what, std::io::stderr().is_terminal() && verbosity() >= Verbosity::Normal)
    }

    /// A meter shown or not, as asked (for tests).
    pub fn shown_if(what: &'static str, shown: bool) -> Meter {
        if !shown {
            return Meter { bar: indicatif::ProgressBar::hidden() };
        }
        let bar = indicatif::ProgressBar::new(0);
        let template = format!("{{pos}}/{{len}} {what}, {{elapsed}}, about {{eta}} left");
        if let Ok(style) = indicatif::ProgressStyle::with_template(&template) {
            bar.set_style(style);
        }
        Meter { bar }
    }

    /// Tells the meter that `done` of `total` are done.
    pub fn report(&self, done: usize, total: usize) {
        self.bar.set_length(total as u64);
        self.bar.set_position(done as u64);
    }

    /// Ends the line (on a terminal), leaving the last count shown.
    pub fn finish(&self) {
        self.bar.abandon();
    }

    /// Done and total as the meter holds them.
    pub fn counts(&self) -> (u64, Option<u64>) {
        (self.bar.position(), self.bar.length())
    }

    /// Whether anything is drawn.
    pub fn is_shown(&self) -> bool {
        !self.bar.is_hidden()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Off a terminal nothing is drawn, but the counts are kept.
    #[test]
    fn the_meter_counts_and_draws_only_when_shown() {
        let m = Meter::shown_if("samples", false);
        m.report(4, 16);
        assert_eq!(m.counts(), (4, Some(16)));
        assert!(!m.is_shown());
    }
}
