//! `roller-isolation`: modal identification, simulation and parametric
//! studies of your own frame on roller bearings. A thin shell: each
//! subcommand is a module of the `roller_cli` library.

use clap::{CommandFactory, Parser, Subcommand};
use roller_cli::init::InitCmd;
use roller_cli::propagate::{MergeCmd, PropagateCmd};
use roller_cli::{identify::IdentifyCmd, simulate::SimulateCmd, study::StudyCmd, update::UpdateCmd};

#[derive(Parser)]
#[command(
    name = "roller-isolation",
    version = concat!(env!("CARGO_PKG_VERSION"), " (commit ", env!("ROLLER_COMMIT"), ")"),
    about = "Roller seismic isolation: identify, simulate, study"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write frame.toml and bearing.toml to start from: the paper's frame
    /// (or its storey repeated, `--storeys N`) and bearing, each field
    /// explained.
    Init(InitCmd),
    /// Identify modal parameters from measurements: time series with a force
    /// channel (MCAP, or CSV `time_s,<channel> [unit],...`; impact, random,
    /// burst or swept excitation) or measured FRFs (CSV
    /// `freq_hz,<ch>_re [unit],<ch>_im [unit],...`).
    Identify(IdentifyCmd),
    /// Simulate your frame on roller bearings (or fixed) under free
    /// vibration, a harmonic or random base motion, or an .AT2 record.
    Simulate(SimulateCmd),
    /// The parametric study of Section 5.2 on your frame, bearing and records.
    Study(StudyCmd),
    /// Fit your frame's parameters to identified frequencies (model updating).
    Update(UpdateCmd),
    /// Propagate the uncertainty of a study's inputs (an uncertainty file in
    /// the layout of data/uncertainty.toml) through its fixed-base model and
    /// Table 2; `--shard K/N` runs a slice.
    Propagate(PropagateCmd),
    /// Merge the shards of a propagation into the run one process would make.
    Merge(MergeCmd),
    /// Print the completion script of a shell (bash, zsh, fish, elvish,
    /// powershell): `roller-isolation completions bash > ~/.local/share/bash-completion/completions/roller-isolation`.
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
    /// Print the manual page (roff): `roller-isolation man > roller-isolation.1`.
    Man,
}

fn main() -> std::process::ExitCode {
    let result = match Cli::parse().command {
        Command::Init(c) => c.run(),
        Command::Identify(c) => c.run(),
        Command::Simulate(c) => c.run(),
        Command::Study(c) => c.run(),
        Command::Update(c) => c.run(),
        Command::Propagate(c) => c.run(),
        Command::Merge(c) => c.run(),
        Command::Completions { shell } => {
            clap_complete::generate(shell, &mut Cli::command(), "roller-isolation", &mut std::io::stdout());
            Ok(())
        }
        Command::Man => clap_mangen::Man::new(Cli::command()).render(&mut std::io::stdout()).map_err(Into::into),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
