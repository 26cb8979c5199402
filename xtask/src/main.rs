//! `cargo xtask <task>`: the project's tasks, one module each.  Paths are
//! taken from the project root, wherever the command is run from.

mod bench;
mod cache;
mod emulate;
mod identify_cli;
mod output;
mod paths;
mod provenance;
mod reproduce;
mod stages;
mod study_cli;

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
    /// Run the parametric study of Section 5.2 on your own records and
    /// bearing parameters; prints the ratio table and writes it as CSV.
    Study {
        /// A PEER .AT2 record (repeat for several).
        #[arg(long = "record", required = true)]
        records: Vec<std::path::PathBuf>,
        /// Slope of the bearing, degrees (repeat for several).
        #[arg(long = "theta-deg")]
        theta_deg: Vec<f64>,
        /// Rolling friction coefficient (repeat for several).
        #[arg(long = "mu-r")]
        mu_r: Vec<f64>,
        /// Sliding friction force of a dissipation device, N (repeat for several).
        #[arg(long = "sliding-force-n")]
        sliding_force_n: Vec<f64>,
        /// Reduce the records' time step by this factor.
        #[arg(long, default_value_t = 1.0)]
        compression: f64,
        /// Write the table as CSV here.
        #[arg(long)]
        csv: Option<std::path::PathBuf>,
    },
    /// Identify modal parameters from measurements: time series with a force
    /// channel (MCAP, or CSV `time_s,<channel> [unit],...`; impact, random,
    /// burst or swept excitation) or measured FRFs (CSV
    /// `freq_hz,<ch>_re [unit],<ch>_im [unit],...`). Several files are
    /// averaged, or joined with --roving.
    Identify {
        /// The recordings or FRF files.
        #[arg(required = true)]
        files: Vec<std::path::PathBuf>,
        /// The force (input) channel; default: the one channel in N.
        #[arg(long)]
        force: Option<String>,
        /// Frequency band LO:HI in Hz; default: where the force spectrum is
        /// within 20 dB of its maximum (time series) or every line above 0 Hz.
        #[arg(long)]
        band: Option<String>,
        /// How many modes; default: every pole that meets the stability criteria.
        #[arg(long)]
        modes: Option<usize>,
        /// Highest model order of the stabilisation diagram (default 60).
        #[arg(long = "max-order")]
        max_order: Option<usize>,
        /// Unit of a CSV channel whose header carries none: CHANNEL=UNIT
        /// (`*=UNIT` for all); repeat for several.
        #[arg(long = "unit")]
        units: Vec<String>,
        /// Each file adds its own FRFs (a roving hammer or roving sensor test)
        /// instead of being averaged with the others.
        #[arg(long)]
        roving: bool,
        /// impact or continuous; default: judged from the force signal.
        #[arg(long)]
        excitation: Option<String>,
        /// Exponential window on impact records: auto, none, or a time
        /// constant in s. Its added damping is removed from the results.
        #[arg(long = "exp-window")]
        exp_window: Option<String>,
        /// Write the modal table as JSON here.
        #[arg(long)]
        json: Option<std::path::PathBuf>,
        /// Write PREFIX-stabilisation.svg/.csv and PREFIX-synthesis.svg/.csv.
        #[arg(long)]
        plots: Option<std::path::PathBuf>,
        /// Write the FRFs the estimator was given as an FRF CSV here.
        #[arg(long = "export-frf")]
        export_frf: Option<std::path::PathBuf>,
        /// Also convert the (MCAP) recording to CSV here.
        #[arg(long = "export-csv")]
        export_csv: Option<std::path::PathBuf>,
    },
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
        Task::Reproduce { check, quiet, force, diff, out, cache } => reproduce::run(&reproduce::Options { check, quiet, force, diff, out_root: out, cache_dir: cache }),
        Task::Study { records, theta_deg, mu_r, sliding_force_n, compression, csv } => {
            study_cli::run(&study_cli::StudyArgs { records, theta_deg, mu_r, sliding_force_n, compression, csv }).map(|()| std::process::ExitCode::SUCCESS)
        }
        Task::Identify { files, force, band, modes, max_order, units, roving, excitation, exp_window, json, plots, export_frf, export_csv } => (|| {
            if let Some(out) = &export_csv {
                let file = &files[0];
                let bytes = std::fs::read(file).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", file.display()))?;
                let rec = recording::Recording::from_mcap(&bytes, &file.display().to_string())?;
                output::write_atomic(out, rec.to_csv().as_bytes())?;
                eprintln!("wrote {}", out.display());
            }
            let excitation = match excitation.as_deref() {
                None => None,
                Some("impact") => Some(modal::testdata::Excitation::Impact),
                Some("continuous") => Some(modal::testdata::Excitation::Continuous),
                Some(x) => anyhow::bail!("--excitation `{x}`: expected impact or continuous"),
            };
            let args = identify_cli::IdentifyArgs {
                files,
                force,
                band_hz: band.as_deref().map(identify_cli::parse_band).transpose()?,
                modes,
                max_order,
                units: units.iter().map(|u| identify_cli::parse_unit(u)).collect::<anyhow::Result<_>>()?,
                roving,
                excitation,
                exponential: exp_window.as_deref().map(identify_cli::parse_exp_window).transpose()?,
                json,
                plots,
                export_frf,
            };
            identify_cli::run(&args)
        })()
        .map(|()| std::process::ExitCode::SUCCESS),
        Task::Emulate { check } => emulate::run(check).map(|()| std::process::ExitCode::SUCCESS),
        Task::Bench { runs, only, record } => bench::run(&bench::Options { runs, only: only.as_deref(), record }).map(|()| std::process::ExitCode::SUCCESS),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
