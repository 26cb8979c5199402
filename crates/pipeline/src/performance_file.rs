//! `data/performance.json`, the benchmarks' record: `cargo xtask bench
//! --record` writes it, the Performance stage reads it (an input, so that
//! no time is measured during a reproduce run).

use serde::{Deserialize, Serialize};

/// One benchmark's result.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Timing {
    /// The benchmark's name (`cargo xtask bench <name>`).
    pub name: String,
    /// What it times, in a sentence.
    pub what: String,
    /// How many times it ran.
    pub runs: usize,
    /// Median wall-clock time, ms.
    pub median_ms: f64,
    /// Best wall-clock time, ms.
    pub best_ms: f64,
    /// Solver statistics or sizes that explain the time.
    pub detail: String,
    /// The target, if it sets one, ms.
    pub target_ms: Option<f64>,
    /// A peer tool timed on the same input, where one does the same job.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peer: Option<PeerTiming>,
    /// CPU time (user and system, every thread), ms, the median over the
    /// runs, where the benchmark measures it: the wall-clock time cannot be
    /// under this over the cores.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cpu_ms: Option<f64>,
}

/// A peer tool's time on the same input as one of our benchmarks.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct PeerTiming {
    /// Tool and version, and what of it was timed.
    pub tool: String,
    /// Its median wall-clock time, ms.
    pub median_ms: f64,
}

/// What `data/performance.json` holds.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Performance {
    /// The machine's description.
    pub machine: String,
    /// Its cores.
    pub cores: usize,
    /// `rustc --version`.
    pub rustc: String,
    /// The Cargo profile the benchmarks were built with.
    pub profile: String,
    /// The code version (provenance::code_version) the timings were taken on.
    pub code_version: String,
    /// One entry per benchmark.
    pub timings: Vec<Timing>,
}

/// The benchmarks' record, in the data directory.
pub const PERFORMANCE_FILE: &str = "performance.json";
