//! What the tool says of its work, apart from its results: progress of
//! long work on a terminal only (a line on stderr rewritten in place: done
//! of total, elapsed, time left, at most twice a second; nothing at all
//! when stderr is piped or redirected, so that scripts see only results),
//! the files written, and under `--verbose` each step and its time.
//!
//! `--quiet` keeps results, warnings (they say a result is not to be
//! trusted) and errors, and drops the rest.

use std::io::{IsTerminal, Write};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU8, Ordering};
use std::time::{Duration, Instant};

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

/// A progress line for one piece of work.
pub struct Meter {
    what: &'static str,
    start: Instant,
    /// When the line was last written; None when nothing is shown.
    last: Option<Mutex<Instant>>,
}

impl Meter {
    /// A meter counting `what` (`"samples"`), shown only on a terminal and
    /// not under `--quiet`.
    pub fn new(what: &'static str) -> Meter {
        Meter::shown_if(what, std::io::stderr().is_terminal() && verbosity() >= Verbosity::Normal)
    }

    /// A meter shown or not, as asked (for tests).
    pub fn shown_if(what: &'static str, shown: bool) -> Meter {
        let start = Instant::now();
        Meter { what, start, last: shown.then(|| Mutex::new(start - Duration::from_secs(1))) }
    }

    /// The line for `done` of `total` after `elapsed`.
    pub fn line(&self, done: usize, total: usize, elapsed: Duration) -> String {
        let secs = elapsed.as_secs_f64();
        let left = if done > 0 { secs / done as f64 * (total - done.min(total)) as f64 } else { f64::NAN };
        let left = if left.is_finite() { format!(", about {left:.0} s left") } else { String::new() };
        format!("{done}/{total} {}, {secs:.0} s{left}", self.what)
    }

    /// Tells the meter that `done` of `total` are done.
    pub fn report(&self, done: usize, total: usize) {
        let Some(last) = &self.last else { return };
        let Ok(mut last) = last.lock() else { return };
        let now = Instant::now();
        if now.duration_since(*last) < Duration::from_millis(500) && done < total {
            return;
        }
        *last = now;
        let mut err = std::io::stderr();
        let _ = write!(err, "\r{}\x1b[K", self.line(done, total, now - self.start));
        let _ = err.flush();
    }

    /// Ends the line (on a terminal).
    pub fn finish(&self) {
        if self.last.is_some() {
            eprintln!();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_line_says_done_total_and_time_left() {
        let m = Meter::shown_if("samples", false);
        assert_eq!(m.line(4, 16, Duration::from_secs(8)), "4/16 samples, 8 s, about 24 s left");
        assert_eq!(m.line(0, 16, Duration::from_secs(0)), "0/16 samples, 0 s");
    }
}
