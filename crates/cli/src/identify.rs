//! `roller-isolation identify FILE...` (and its alias `cargo xtask
//! identify`): modal identification of anyone's data, a shell over the
//! `identification` crate. This file parses the command line, reads the
//! files, and prints and writes what `identification` returns.
//!
//! - Time series (MCAP, or CSV `time_s,<channel> [unit],...`) with a force
//!   channel: impact tests (any number of hits, in one file or several) or
//!   random, burst and swept excitation, told apart from the force signal;
//! - measured FRFs as CSV (`freq_hz,<ch>_re [unit],<ch>_im [unit],...`).
//!
//! Several files are averaged (repeated tests); with `--roving` each file
//! adds its own FRFs (a roving hammer or roving accelerometer test).

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use identification::Analysis;
use identification::forced_series::Excitation;
use identification::hits::ExpWindow;
use identify_workflow::{Loaded, Options, frf_export, load_bytes, stabilisation_figure, synthesis_figure};
use recording::Recording;
use report::Origin;

use crate::io;
use crate::result_files::ResultFiles;

/// The command line of `identify`.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct IdentifyCmd {
    /// The recordings or FRF files (or --setup for each set-up of a
    /// multi-setup test).
    #[arg(required_unless_present = "setups")]
    pub files: Vec<PathBuf>,
    /// The force (input) channel; default: the one channel in N.
    #[arg(long)]
    pub force: Option<String>,
    /// Frequency band LO:HI in Hz; default: where the force spectrum is
    /// within 20 dB of its maximum (time series) or every line above 0 Hz.
    #[arg(long)]
    pub band: Option<String>,
    /// How many modes; default: every stable chain that carries at least a
    /// tenth of the synthesis near its own frequency.
    #[arg(long)]
    pub modes: Option<usize>,
    /// Highest model order of the stabilisation diagram (default: a
    /// thirtieth of the lines, from 60 to 120, over the references).
    #[arg(long = "max-order")]
    pub max_order: Option<usize>,
    /// Unit of a CSV channel whose header carries none: CHANNEL=UNIT
    /// (`*=UNIT` for all); repeat for several.
    #[arg(long = "unit")]
    pub units: Vec<String>,
    /// Each file adds its own FRFs (a roving hammer or roving sensor test)
    /// instead of being averaged with the others.
    #[arg(long)]
    pub roving: bool,
    /// impact or continuous; default: judged from the force signal.
    #[arg(long)]
    pub excitation: Option<String>,
    /// Exponential window on impact records: auto, none, or a time
    /// constant in s. Its added damping is removed from the results.
    #[arg(long = "exp-window")]
    pub exp_window: Option<String>,
    /// Identify from the responses alone (covariance-driven SSI), even
    /// where a file has a force channel. Files with no force channel are
    /// identified from their free decays, or output-only where none is found.
    #[arg(long = "output-only")]
    pub output_only: bool,
    /// Response channels to use, a glob on NAME or FILESTEM:NAME (names
    /// that repeat across files are FILESTEM:NAME), for example '*:acc_x'.
    #[arg(long)]
    pub channels: Option<String>,
    /// The base (shake-table) acceleration: the input of a base-excited
    /// test, NAME or FILESTEM:NAME. The responses are the other files'
    /// accelerations (--channels selects), relative to the base.
    #[arg(long)]
    pub base: Option<String>,
    /// With --base: the floors' absolute accelerations over the base's
    /// (the transmissibility) instead of their accelerations relative to it.
    #[arg(long, requires = "base")]
    pub absolute: bool,
    /// Identify from the free decays alone: after the base stops (with
    /// --base), or after each strike.
    #[arg(long = "free-decays")]
    pub free_decays: bool,
    /// Block rows of the Hankel matrix of an output-only (SSI-cov) or
    /// free-decay (ERA) test (default: chosen from the data, so that the lag
    /// window spans three periods of the lowest peak of the singular-value
    /// spectrum; the choice is printed).
    #[arg(long = "block-rows")]
    pub block_rows: Option<usize>,
    /// Blocks an output-only record is cut into for SSI-cov's standard
    /// deviations (pyOMA2's `nb`; default: 50, or fewer so that each block
    /// holds 40 times the Hankel matrix's largest lag; at least 10).
    #[arg(long)]
    pub blocks: Option<usize>,
    /// How an output-only or free-decay test's modes are chosen from the
    /// stabilisation diagram: `clusters` (default; consistent poles
    /// clustered on frequency and shape, no threshold to set) or `chains`
    /// (poles linked order to order, a count of stable links).
    #[arg(long, value_parser = ["clusters", "chains"])]
    pub selector: Option<String>,
    /// Reference channels of an output-only test: a glob (`*`, `?`,
    /// `[xy]`, `{a,b}`), several separated by commas, or the option
    /// repeated (default: every channel); with --setup, the channels every
    /// set-up shares, on which they are merged (each set-up's own estimate
    /// then takes all its channels as references).
    #[arg(long)]
    pub references: Vec<String>,
    /// One set-up of a multi-setup test, its files separated by commas;
    /// repeat for each set-up. Each is identified on its own, then all are
    /// merged into one set of modes over every set-up's channels by the
    /// shared --references (PoSER: each set-up's shapes scaled on the
    /// references).
    #[arg(long = "setup", value_name = "FILE[,FILE...]", requires = "references", conflicts_with = "files")]
    pub setups: Vec<String>,
    /// `--csv` (the modal table, one row per mode), `--json` (the modal
    /// table with shapes, the estimator's statistics and the warnings),
    /// `--plots` (PREFIX-stabilisation and PREFIX-synthesis).
    #[command(flatten)]
    pub results: ResultFiles,
    /// Write the FRFs the estimator was given as an FRF CSV here.
    #[arg(long = "export-frf")]
    pub export_frf: Option<PathBuf>,
    /// Also convert the (MCAP) recording to CSV here.
    #[arg(long = "export-csv")]
    pub export_csv: Option<PathBuf>,
    /// A geometry file (nodes, lines, and each channel's node and
    /// direction; see `params::geometry_file`): --plots then also draws
    /// each mode shape on the structure (PREFIX-shapes).
    #[arg(long, requires = "plots")]
    pub geometry: Option<PathBuf>,
}

impl IdentifyCmd {
    /// Runs the command: the optional MCAP-to-CSV export, then the
    /// identification.
    pub fn run(self) -> anyhow::Result<()> {
        let inputs: Vec<&Path> = self.files.iter().map(PathBuf::as_path).collect();
        let exports = [("--export-frf", self.export_frf.as_deref()), ("--export-csv", self.export_csv.as_deref())];
        self.results.refuse_bad(&exports, &inputs)?;
        if let Some(out) = &self.export_csv {
            let file = &self.files[0];
            let bytes = io::read_bytes(file)?;
            let rec = Recording::from_mcap(&bytes, &file.display().to_string())?;
            io::write_atomic(out, rec.to_csv().as_bytes())?;
        }
        if self.blocks.is_some_and(|b| b < identification::subspace_uncertainty::MIN_BLOCKS) {
            bail!(
                "--blocks {}: at least {} blocks, so that their covariance is an estimate",
                self.blocks.unwrap_or(0),
                identification::subspace_uncertainty::MIN_BLOCKS
            );
        }
        if self.modes == Some(0) {
            bail!("--modes 0: ask for at least one mode, or leave --modes out to report every stable one");
        }
        let excitation = match self.excitation.as_deref() {
            None => None,
            Some("impact") => Some(Excitation::Impact),
            Some("continuous") => Some(Excitation::Continuous),
            Some(x) => bail!("--excitation `{x}`: expected impact or continuous"),
        };
        let args = IdentifyArgs {
            files: self.files,
            options: Options {
                force: self.force,
                band_hz: self.band.as_deref().map(parse_band).transpose()?,
                modes: self.modes,
                max_order: self.max_order,
                units: self.units.iter().map(|u| parse_unit(u)).collect::<anyhow::Result<_>>()?,
                roving: self.roving,
                excitation,
                exponential: self.exp_window.as_deref().map(parse_exp_window).transpose()?,
                output_only: self.output_only,
                channels: self.channels,
                references: (!self.references.is_empty()).then(|| self.references.join(",")),
                base: self.base,
                free_decays: self.free_decays,
                absolute: self.absolute,
                block_rows: self.block_rows,
                blocks: self.blocks,
                selector: match self.selector.as_deref() {
                    Some("chains") => identification::pole_clusters::Selector::Chains,
                    _ => identification::pole_clusters::Selector::Clusters,
                },
            },
            results: self.results,
            export_frf: self.export_frf,
            geometry: self.geometry,
        };
        if !self.setups.is_empty() {
            if args.results.plots.is_some() || args.export_frf.is_some() {
                bail!("--plots and --export-frf are for one test; identify a set-up alone to draw it");
            }
            let setups: Vec<Vec<PathBuf>> = self
                .setups
                .iter()
                .map(|s| s.split(',').filter(|f| !f.is_empty()).map(PathBuf::from).collect())
                .collect();
            return run_multi_setup(&args, &setups);
        }
        run(&args)
    }
}

/// What the command line asks for.
#[derive(Debug, Clone, Default)]
pub struct IdentifyArgs {
    /// The recordings or FRF files.
    pub files: Vec<PathBuf>,
    /// What the identification is asked.
    pub options: Options,
    /// The modal table as CSV and the analysis as JSON, and the figures.
    pub results: ResultFiles,
    /// Write the FRFs the estimator was given (all lines) as an FRF CSV.
    pub export_frf: Option<PathBuf>,
    /// The geometry file whose structure the mode shapes are drawn on.
    pub geometry: Option<PathBuf>,
}

/// `LO:HI` in Hz.
pub fn parse_band(s: &str) -> anyhow::Result<(f64, f64)> {
    let (a, b) = s.split_once(':').with_context(|| format!("--band `{s}`: expected LO:HI in Hz, for example 2:480"))?;
    let (lo, hi): (f64, f64) = (
        a.trim().parse().with_context(|| format!("--band `{s}`: `{a}` is not a number"))?,
        b.trim().parse().with_context(|| format!("--band `{s}`: `{b}` is not a number"))?,
    );
    if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo) {
        bail!("--band `{s}`: expected 0 <= LO < HI");
    }
    Ok((lo, hi))
}

/// `CHANNEL=UNIT` (`*=UNIT` for every channel without a unit).
pub fn parse_unit(s: &str) -> anyhow::Result<(String, String)> {
    let (c, u) =
        s.split_once('=').with_context(|| format!("--unit `{s}`: expected CHANNEL=UNIT, for example force=N"))?;
    Ok((c.trim().to_string(), u.trim().to_string()))
}

/// `auto`, `none` or a time constant in seconds.
pub fn parse_exp_window(s: &str) -> anyhow::Result<ExpWindow> {
    match s {
        "auto" => Ok(ExpWindow::Auto),
        "none" => Ok(ExpWindow::None),
        t => {
            let v: f64 = t
                .parse()
                .with_context(|| format!("--exp-window `{t}`: expected auto, none or a time constant in s"))?;
            anyhow::ensure!(v > 0.0 && v.is_finite(), "--exp-window {t}: the time constant must be positive");
            Ok(ExpWindow::TauS(v))
        }
    }
}

fn display(p: &Path) -> String {
    p.display().to_string()
}

fn load(path: &Path, options: &Options) -> anyhow::Result<Loaded> {
    let _step = crate::progress::step(format!("read {}", display(path)));
    let bytes = io::read_bytes(path)?;
    Ok(load_bytes(&bytes, path, options)?)
}

/// The highest model order `--max-order` may ask for: 400 is 200 modes'
/// worth of poles, past any frame's band; the stabilisation sweep's work
/// grows as the cube of the order (100,000 once ran silently past 120 s).
pub const MAX_MODEL_ORDER: usize = 400;

/// The whole identification, files to modal table.
pub fn analysis_of(args: &IdentifyArgs) -> anyhow::Result<Analysis> {
    anyhow::ensure!(!args.files.is_empty(), "no file given");
    if let Some(o) = args.options.max_order
        && !(2..=MAX_MODEL_ORDER).contains(&o)
    {
        bail!(
            "--max-order {o}: the model order must lie in 2..={MAX_MODEL_ORDER} (at most {} modes)",
            MAX_MODEL_ORDER / 2
        );
    }
    let loaded: Vec<(String, Loaded)> =
        args.files.iter().map(|p| Ok((display(p), load(p, &args.options)?))).collect::<anyhow::Result<_>>()?;
    // One test given twice is not two: its spread would read as certainty.
    if let Some((a, b)) = io::identical_inputs(&args.files) {
        bail!(
            "{} and {} hold the same bytes: one test given twice would count as two independent ones; give each test once",
            a.display(),
            b.display()
        );
    }
    check_unit_channels(&loaded, &args.options.units)?;
    let _step = crate::progress::step("identification");
    Ok(identify_workflow::identify(loaded, &args.options)?)
}

/// Every channel named in `--unit` exists in some file: a mistyped name
/// would otherwise be ignored and its channel left without its unit.
fn check_unit_channels(loaded: &[(String, Loaded)], units: &[(String, String)]) -> anyhow::Result<()> {
    let mut present: Vec<String> = Vec::new();
    for (_, l) in loaded {
        match l {
            Loaded::Series(rec) => present.extend(rec.recording.channels.iter().map(|c| c.name.clone())),
            Loaded::Frf(set) => {
                present.extend(set.outputs.iter().cloned());
                present.extend(set.references.iter().cloned());
                present.extend(set.frf_names());
            }
        }
    }
    for (channel, unit) in units.iter().filter(|(c, _)| c != "*") {
        if !present.contains(channel) {
            bail!(
                "--unit {channel}={unit}: no channel `{channel}` in {} (channels: {})",
                loaded.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(", "),
                present.join(", ")
            );
        }
    }
    Ok(())
}

/// Prints the modal table.
pub fn print(a: &Analysis) {
    println!("{}{}", a.files.join(", "), if a.emulated { " — EMULATED recording" } else { "" });
    println!("{}", a.method);
    if let Some(c) = &a.choices {
        println!("chosen from the data: {c}");
    }
    if let Some(u) = &a.uncertainty {
        println!("{u}");
    }
    for c in &a.conversions {
        println!("unit converted: {c}");
    }
    println!("{}", a.estimator_summary());
    for d in &a.decays {
        println!("decay from {:.3} s, {:.3} s long", d.start_s, d.length_s);
    }
    for h in a.hits.iter().filter(|h| h.rejected.is_some()) {
        println!("rejected hit at {:.4} s (file {}): {}", h.time_s, h.record + 1, h.rejected.as_deref().unwrap_or(""));
    }
    println!(
        "{:>4} {:>12} {:>9} {:>9} {:>8} {:>7} {:>7} {:>7} {:>7} {:>7}",
        "mode", "f (Hz)", "sd", "zeta (%)", "sd", "n", "MPC", "MPD", "contr.", "local"
    );
    for m in &a.modes {
        let sd = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4}"));
        let n = m.estimates.map_or("-".to_string(), |(k, n)| format!("{k}/{n}"));
        println!(
            "{:>4} {:>12.4} {:>9} {:>9.4} {:>8} {:>7} {:>7.3} {:>7.1} {:>7.3} {:>7.3}",
            m.mode,
            m.frequency_hz,
            sd(m.frequency_sd_hz),
            m.damping_percent,
            sd(m.damping_sd_percent),
            n,
            m.mpc,
            m.mpd_deg,
            m.contribution,
            m.local_share
        );
    }
    if !a.stft.is_empty() {
        println!("STFT of each decay (the paper's method, Bucher 2001):");
        println!("{:>4} {:>12} {:>9} {:>9} {:>8} {:>7}", "mode", "f (Hz)", "sd", "zeta (%)", "sd", "n");
        for r in &a.stft {
            let sd = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4}"));
            println!(
                "{:>4} {:>12.4} {:>9} {:>9.4} {:>8} {:>7}",
                r.mode,
                r.frequency_hz,
                sd(r.frequency_sd_hz),
                r.damping_percent,
                sd(r.damping_sd_percent),
                format!("{}/{}", r.estimates.0, r.estimates.1)
            );
        }
    }
    if !a.fdd.is_empty() {
        println!("FDD and EFDD at each mode (Brincker et al. 2001):");
        println!("{:>4} {:>12} {:>12} {:>9} {:>9}", "mode", "FDD f (Hz)", "EFDD f (Hz)", "zeta (%)", "MAC SSI");
        for r in &a.fdd {
            let v = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.4}"));
            println!(
                "{:>4} {:>12.4} {:>12} {:>9} {:>9.3}",
                r.mode,
                r.fdd_hz,
                v(r.efdd_hz),
                v(r.efdd_damping_percent),
                r.mac_with_ssi
            );
        }
    }
    for w in &a.warnings {
        println!("warning: {w}");
    }
}

/// Identifies each set-up (its files) with `args`' options, merges them on
/// the references and prints (and writes as JSON) the merged modes. A
/// set-up is named by its first file's stem.
pub fn run_multi_setup(args: &IdentifyArgs, setups: &[Vec<PathBuf>]) -> anyhow::Result<()> {
    let references = args.options.references.clone().context("--setup needs --references")?;
    if setups.len() < 2 {
        bail!("--setup given {} time(s): a multi-setup test needs two set-ups or more", setups.len());
    }
    let setups: Vec<(String, Vec<(String, Loaded)>)> = setups
        .iter()
        .map(|files| {
            let first = files.first().context("--setup: a set-up without a file")?;
            let stem = first.file_stem().map_or_else(|| display(first), |s| s.to_string_lossy().to_string());
            let loaded =
                files.iter().map(|p| Ok((display(p), load(p, &args.options)?))).collect::<anyhow::Result<_>>()?;
            Ok((stem, loaded))
        })
        .collect::<anyhow::Result<_>>()?;
    for (_, files) in &setups {
        check_unit_channels(files, &args.options.units)?;
    }
    let _step = crate::progress::step("identification of every set-up and the merge");
    let (analyses, merged) = identify_workflow::multi_setup_run::identify_setups(setups, &args.options, &references)?;
    for a in &analyses {
        print(a);
        println!();
    }
    print_merged(&merged);
    if let Some(p) = &args.results.csv {
        io::write_atomic(p, merged_csv(&merged)?.as_bytes())?;
    }
    if let Some(p) = &args.results.json {
        let doc = serde_json::json!({ "multi_setup": merged, "setups": analyses });
        io::write_atomic(p, (serde_json::to_string_pretty(&doc)? + "\n").as_bytes())?;
    }
    Ok(())
}

/// A number for a CSV cell: empty where there is none.
fn cell(v: Option<f64>) -> String {
    v.map_or_else(String::new, |v| format!("{v}"))
}

/// The modal table of one analysis as CSV, one row per mode (frequencies
/// in Hz, damping in %, MPD in degrees; the spreads empty where one
/// estimate was made).
fn modal_csv(a: &identification::Analysis) -> anyhow::Result<String> {
    let header = [
        "mode",
        "frequency_hz",
        "frequency_sd_hz",
        "damping_percent",
        "damping_sd_percent",
        "estimates",
        "mpc",
        "mpd_deg",
        "contribution",
        "order",
    ];
    let rows = a.modes.iter().map(|m| {
        vec![
            m.mode.to_string(),
            m.frequency_hz.to_string(),
            cell(m.frequency_sd_hz),
            m.damping_percent.to_string(),
            cell(m.damping_sd_percent),
            m.estimates.map_or_else(String::new, |(k, n)| format!("{k}/{n}")),
            m.mpc.to_string(),
            m.mpd_deg.to_string(),
            m.contribution.to_string(),
            m.order.to_string(),
        ]
    });
    io::csv_table(&header, rows)
}

/// The merged modes of a multi-setup test as CSV, one row per mode.
fn merged_csv(m: &identification::multi_setup::MultiSetup) -> anyhow::Result<String> {
    let header =
        ["mode", "frequency_hz", "frequency_sd_hz", "damping_percent", "damping_sd_percent", "setups", "reference_mac"];
    let rows = m.modes.iter().map(|r| {
        vec![
            r.mode.to_string(),
            r.frequency_hz.to_string(),
            cell(r.frequency_sd_hz),
            r.damping_percent.to_string(),
            cell(r.damping_sd_percent),
            format!("{}/{}", r.setups.0, r.setups.1),
            r.reference_mac.to_string(),
        ]
    });
    io::csv_table(&header, rows)
}

/// Prints the merged modes of a multi-setup test and their shapes.
fn print_merged(m: &identification::multi_setup::MultiSetup) {
    println!(
        "merged over {} set-ups ({}) on the references {}:",
        m.setups.len(),
        m.setups.join(", "),
        m.references.join(", ")
    );
    println!(
        "{:>4} {:>12} {:>9} {:>9} {:>8} {:>7} {:>8}",
        "mode", "f (Hz)", "sd", "zeta (%)", "sd", "set-ups", "ref MAC"
    );
    let sd = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4}"));
    for r in &m.modes {
        println!(
            "{:>4} {:>12.4} {:>9} {:>9.4} {:>8} {:>7} {:>8.4}",
            r.mode,
            r.frequency_hz,
            sd(r.frequency_sd_hz),
            r.damping_percent,
            sd(r.damping_sd_percent),
            format!("{}/{}", r.setups.0, r.setups.1),
            r.reference_mac
        );
    }
    for r in &m.modes {
        let parts: Vec<String> = r.shape.iter().map(|(c, re, im)| format!("{c} {re:+.3}{im:+.3}i")).collect();
        println!("mode {} shape: {}", r.mode, parts.join(", "));
    }
    for w in &m.warnings {
        println!("warning: {w}");
    }
}

/// Analyses the files of `args`, prints the modes and writes what `args` asks for.
pub fn run(args: &IdentifyArgs) -> anyhow::Result<()> {
    let a = analysis_of(args)?;
    print(&a);
    if let Some(p) = &args.results.csv {
        io::write_atomic(p, modal_csv(&a)?.as_bytes())?;
    }
    if let Some(p) = &args.results.json {
        let mut s = serde_json::to_string_pretty(&a)?;
        s.push('\n');
        io::write_atomic(p, s.as_bytes())?;
    }
    if let Some(p) = &args.export_frf {
        let Some(frfs) = a.frfs.as_ref() else {
            bail!("--export-frf: a response-only identification has no FRFs to export");
        };
        io::write_atomic(p, frf_export(frfs).to_csv().as_bytes())?;
    }
    if let Some(prefix) = &args.results.plots {
        let stem = io::figure_stem(prefix, "identify");
        let origin = if a.emulated { Origin::EmulatedMeasurement } else { Origin::Measured };
        let mut figures = vec![stabilisation_figure(&format!("{stem}-stabilisation"), "Stabilisation diagram", &a)];
        if a.frfs.is_some() {
            figures.push(synthesis_figure(
                &format!("{stem}-synthesis"),
                "Measured FRFs and the identified model",
                &a,
                origin,
            ));
        }
        if let Some(path) = &args.geometry {
            let shown = path.display().to_string();
            let g = params::GeometryFile::parse(&io::read_text(path)?, &shown)?;
            figures.push(identify_workflow::shape_drawing::shape_figure(
                &format!("{stem}-shapes"),
                "Mode shapes on the structure",
                &a,
                &g,
                &shown,
            )?);
        }
        io::write_figures(prefix, &figures)?;
    }
    Ok(())
}
