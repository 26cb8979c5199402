//! The options every computing command shares: the result files it writes
//! (`--csv`, `--json`, `--plots`) and how its runs on bearings are solved
//! (`--solver`), declared once and flattened into `simulate`, `study` and
//! `identify`, so that their names, checks and help are the same.

use std::path::{Path, PathBuf};

use crate::io;
use crate::model_files::SolverChoice;

/// Where a command writes its results.
#[derive(Debug, Clone, Default, clap::Args)]
#[command(next_help_heading = "Result files")]
pub struct ResultFiles {
    /// Write the results as CSV here (simulate: every DOF's history; study:
    /// the ratio table; identify: the modal table).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write the results as JSON here (simulate: the peaks, the model and
    /// the solver's statistics; study: the table; identify: the modal
    /// table with shapes and the estimator's statistics).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write the figures as PREFIX-NAME.svg, each with its data as
    /// PREFIX-NAME.csv (a PREFIX ending in / writes into that directory).
    #[arg(long, value_name = "PREFIX")]
    pub plots: Option<PathBuf>,
}

impl ResultFiles {
    /// The files, by option (the figures' prefix names no one file, so it
    /// is not among them).
    pub fn named(&self) -> [(&'static str, Option<&Path>); 2] {
        [("--csv", self.csv.as_deref()), ("--json", self.json.as_deref())]
    }

    /// Refuses before any work: a directory or one path given twice
    /// (`io::check_outputs`, with `more` outputs of the command's own), or
    /// an output that is one of `inputs` (`io::refuse_outputs_onto_inputs`).
    pub fn refuse_bad(&self, more: &[(&'static str, Option<&Path>)], inputs: &[&Path]) -> anyhow::Result<()> {
        let mut all = self.named().to_vec();
        all.extend_from_slice(more);
        io::check_outputs(&all)?;
        io::refuse_outputs_onto_inputs(&all, inputs, &[])
    }
}

/// How the runs on bearings are solved.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct SolverOption {
    /// How the runs on bearings are solved (default: the bearing file's
    /// `[solver] method`, exact unless it says otherwise).
    #[arg(long, value_enum)]
    pub solver: Option<SolverChoice>,
}
