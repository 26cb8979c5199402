//! `cargo xtask <task>`: the project's tasks, one module each.  Paths are
//! taken from the project root, wherever the command is run from.

mod bench;
mod cache;
mod data_source;
mod emulate;
mod output;
mod paths;
mod provenance;
mod reproduce;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "cargo xtask", about = "Tasks of the roller-isolation reproduction")]
struct Cli {
    /// Read the inputs (parameter files, records, recordings, ledger) from
    /// DIR instead of the project's data/; DIR has the layout of data/.
    #[arg(long, global = true, value_name = "DIR")]
    data: Option<std::path::PathBuf>,
    #[command(subcommand)]
    task: Task,
}

#[derive(Subcommand)]
enum Task {
    /// Regenerate every table and figure of the paper, the checks and the
    /// report (figures/, report/).
    Reproduce {
        /// Write nothing; fail if the committed figures/ and report/ differ
        /// from a fresh run.
        #[arg(long)]
        check: bool,
        /// Print only warnings, errors and the summary line.
        #[arg(long)]
        quiet: bool,
        /// Rerun every stage; without it a stage whose inputs and code are
        /// unchanged takes its output from target/xtask-cache/.
        #[arg(long)]
        force: bool,
        /// List the checks whose value or verdict moved against the
        /// committed report/checks.json.
        #[arg(long)]
        diff: bool,
        /// Write (or, with --check, compare) figures/ and report/ under DIR
        /// instead of the project root.
        #[arg(long, value_name = "DIR")]
        out: Option<std::path::PathBuf>,
        /// Keep the stage cache in DIR instead of target/xtask-cache/.
        #[arg(long, value_name = "DIR")]
        cache: Option<std::path::PathBuf>,
    },
    /// The parametric study of Section 5.2 on any records and bearing
    /// parameters (the tool's `study`, with data/building.toml and
    /// data/bearing.toml unless --building and --bearing name others).
    Study(roller_cli::study::StudyCmd),
    /// Identify modal parameters from measurements (the tool's `identify`).
    Identify(roller_cli::identify::IdentifyCmd),
    /// Simulate a frame on bearings (the tool's `simulate`).
    Simulate(roller_cli::simulate::SimulateCmd),
    /// `roller-isolation propagate` on data/ (the files default to data/'s).
    Propagate(roller_cli::propagate::PropagateCmd),
    /// `roller-isolation merge`.
    Merge(roller_cli::propagate::MergeCmd),
    /// Regenerate the emulated laboratory recordings in data/lab/.
    Emulate {
        /// Write nothing; fail if data/lab/*.mcap differ from a fresh run.
        #[arg(long)]
        check: bool,
    },
    /// Time the hot paths (eigen-analysis, the Fig. 11 simulation).
    Bench {
        /// Repetitions of each benchmark.
        #[arg(long, default_value_t = 11)]
        runs: usize,
        /// Run only these benchmarks, comma-separated (eigen, fig11,
        /// fig11-dopri5, fig11-full, frf, quake, table2, reproduce).
        #[arg(long)]
        only: Option<String>,
        /// Write the timings and the machine to data/performance.json, for
        /// the report's Performance section.
        #[arg(long)]
        record: bool,
    },
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    if let Some(d) = &cli.data {
        paths::set_data_dir(d.clone());
    }
    let result = match cli.task {
        Task::Reproduce { check, quiet, force, diff, out, cache } => {
            reproduce::run(&reproduce::Options { check, quiet, force, diff, out_root: out, cache_dir: cache })
        }
        Task::Study(mut c) => {
            c.building.get_or_insert_with(|| paths::data("building.toml"));
            c.bearing.get_or_insert_with(|| paths::data("bearing.toml"));
            c.run()
        }
        .map(|()| std::process::ExitCode::SUCCESS),
        Task::Identify(c) => c.run().map(|()| std::process::ExitCode::SUCCESS),
        Task::Simulate(c) => c.run().map(|()| std::process::ExitCode::SUCCESS),
        Task::Propagate(mut c) => {
            c.building.get_or_insert_with(|| paths::data("building.toml"));
            c.bearing.get_or_insert_with(|| paths::data("bearing.toml"));
            c.study.get_or_insert_with(|| paths::data("study.toml"));
            c.uncertainty.get_or_insert_with(|| paths::data("uncertainty.toml"));
            c.run()
        }
        .map(|()| std::process::ExitCode::SUCCESS),
        Task::Merge(c) => c.run().map(|()| std::process::ExitCode::SUCCESS),
        Task::Emulate { check } => emulate::run(check).map(|()| std::process::ExitCode::SUCCESS),
        Task::Bench { runs, only, record } => bench::run(&bench::Options { runs, only: only.as_deref(), record })
            .map(|()| std::process::ExitCode::SUCCESS),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
