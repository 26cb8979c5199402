//! `cargo xtask <task>`: the project's tasks, one module each.  Paths are
//! taken from the project root, wherever the command is run from.

mod bench;
mod output;
mod paths;
mod reproduce;
mod stages;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "cargo xtask", about = "Tasks of the roller-isolation reproduction")]
struct Cli {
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
    },
    /// Time the hot paths (eigen-analysis, the Fig. 11 simulation).
    Bench {
        /// Repetitions of each benchmark.
        #[arg(long, default_value_t = 11)]
        runs: usize,
    },
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.task {
        Task::Reproduce { check, quiet } => reproduce::run(&reproduce::Options { check, quiet }),
        Task::Bench { runs } => bench::run(runs).map(|()| std::process::ExitCode::SUCCESS),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
