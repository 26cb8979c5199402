//! `roller-isolation study` (and its alias `cargo xtask study`): the
//! parametric study of Section 5.2 on your own frame, bearing and records.
//! Prints the ratio table (isolated over fixed base) and writes it as CSV
//! and JSON.

use std::path::{Path, PathBuf};

use anyhow::Context;
use bearing::BearingParams;
use params::study_file::{ShearReading, StudyReadings, UbDivisor};
use study::{Design, response_names};

use report::{Figure, Origin, Series, Style};

use crate::io;
use crate::model_files::{ModelFiles, compressed_step, read_record};
use crate::result_files::{ResultFiles, SolverOption};

/// The command line of `study`.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct StudyCmd {
    /// Your frame, in the layout of data/building.toml (any number of storeys).
    #[arg(long)]
    pub building: Option<PathBuf>,
    /// Your bearing, in the layout of data/bearing.toml: its `[isolated]`
    /// section is the base design, its `[solver]` the method and tolerances.
    #[arg(long)]
    pub bearing: Option<PathBuf>,
    /// A PEER .AT2 record (repeat for several).
    #[arg(long = "record", required = true)]
    pub records: Vec<PathBuf>,
    /// Slope of the bearing, degrees (repeat for several; default: the bearing file's).
    #[arg(long = "theta-deg")]
    pub theta_deg: Vec<f64>,
    /// Rolling friction coefficient (repeat for several; default: the bearing file's).
    #[arg(long = "mu-r")]
    pub mu_r: Vec<f64>,
    /// Sliding friction force of a dissipation device, N (repeat for several; default 0).
    #[arg(long = "sliding-force-n")]
    pub sliding_force_n: Vec<f64>,
    /// Reduce the records' time step by this factor (the paper's expanded spectra: 2).
    #[arg(long, default_value_t = 1.0)]
    pub compression: f64,
    /// What u_b is divided by (the readings of data/study.toml; default the
    /// one that reproduces Table 2 best).
    #[arg(long = "ub-divisor", default_value = "peak-ground-displacement-as-recorded")]
    pub ub_divisor: String,
    /// The storey shear: elastic (sum of K u above the storey) or inertial.
    #[arg(long, default_value = "elastic")]
    pub shear: String,
    /// `--solver`.
    #[command(flatten)]
    pub solver: SolverOption,
    /// `--csv` and `--json` (the ratio table), `--plots` (PREFIX-ratios:
    /// each floor's acceleration ratio and each storey's shear ratio over the
    /// height, one line per record and design).
    #[command(flatten)]
    pub results: ResultFiles,
}

/// A kebab-case reading name as its enum, naming the option on error.
pub fn reading<T: serde::de::DeserializeOwned>(option: &str, value: &str) -> anyhow::Result<T> {
    T::deserialize(toml::Value::String(value.into())).map_err(|e| anyhow::anyhow!("{option} `{value}`: {e}"))
}

impl StudyCmd {
    /// Runs the study and prints and writes its table.
    ///
    /// Over a screen: the command's steps in the order it runs them (options, files, designs, the runs, the table, the CSV, the JSON), each a few lines over the library crates; split, each part would take the same half-dozen locals.
    pub fn run(self) -> anyhow::Result<()> {
        let mut inputs: Vec<&Path> = self.records.iter().map(PathBuf::as_path).collect();
        inputs.extend(self.building.as_deref());
        inputs.extend(self.bearing.as_deref());
        self.results.refuse_bad(&[], &inputs)?;
        let building = self
            .building
            .as_deref()
            .context("give --building FILE (your frame, in the layout of data/building.toml)")?;
        let bearing = self
            .bearing
            .as_deref()
            .context("give --bearing FILE (your bearing, in the layout of data/bearing.toml)")?;
        let mut setup = ModelFiles::load(building, bearing)?;
        for w in setup.plausibility_warnings(building) {
            println!("{w}");
        }
        setup.with_solver(self.solver.solver);
        let base = setup.bearing;
        let designs = designs(&base, &self.theta_deg, &self.mu_r, &self.sliding_force_n)?;
        let records = self
            .records
            .iter()
            .map(|p| {
                Ok((
                    p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().to_string()),
                    read_record(p)?,
                ))
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        for (p, (name, r)) in self.records.iter().zip(&records) {
            compressed_step(r.dt_s, self.compression, name)?;
            // A ratio over a ground that never moves is 0 / 0.
            if r.accel_m_s2.iter().all(|a| *a == 0.0) {
                anyhow::bail!("{}: every acceleration is zero: the study's ratios would be 0 / 0", p.display());
            }
            for w in crate::model_files::record_warnings(p, r) {
                println!("{w}");
            }
        }
        let ub_divisor: UbDivisor = reading("--ub-divisor", &self.ub_divisor)?;
        let shear: ShearReading = reading("--shear", &self.shear)?;
        let damping = setup.bearing_file.readings.isolated_damping;
        let readings = StudyReadings {
            components: vec![1; records.len()],
            compression_factor: self.compression,
            compression_candidates: vec![self.compression],
            ub_divisor,
            shear,
            damping,
            integrator: Default::default(),
        };
        crate::progress::note(format_args!(
            "running {} simulations ({} records x ({} designs + fixed base)) ...",
            records.len() * (designs.len() + 1),
            records.len(),
            designs.len()
        ));
        let study = study::ParametricStudy {
            building: &setup.building,
            damping,
            designs: &designs,
            records: &records,
            compression: self.compression,
            readings: &readings,
            method: setup.method,
        };
        // On a terminal, the runs done and the time left (nothing when piped).
        let meter = crate::progress::Meter::new("runs");
        let report = |done, total| meter.report(done, total);
        let rows = study::parametric(&study, dynamics::Progress::to(&report))?;
        meter.finish();
        for r in &rows {
            if let Some(st) = &r.stats {
                crate::progress::detail(format_args!("{}, {}: {st}", r.record, r.design));
            }
        }
        let csv = self.print_table(setup.building.storeys(), &rows)?;
        let warnings: Vec<String> = rows
            .iter()
            .filter_map(|r| setup.capacity_warning(r.base_displacement_m, &format!("{}, {}", r.record, r.design)))
            .collect();
        for w in &warnings {
            println!("{w}");
        }
        if let Some(p) = &self.results.csv {
            io::write_atomic(p, csv.as_bytes())?;
        }
        if let Some(p) = &self.results.json {
            io::write_atomic(p, (serde_json::to_string_pretty(&study_json(&rows, &warnings))? + "\n").as_bytes())?;
        }
        if let Some(prefix) = &self.results.plots {
            io::write_figures(
                prefix,
                &[ratio_profiles(&io::figure_stem(prefix, "study"), setup.building.storeys(), &rows)],
            )?;
        }
        Ok(())
    }

    /// Prints the ratio table and returns it as CSV.
    fn print_table(&self, storeys: usize, rows: &[study::StudyRow]) -> anyhow::Result<String> {
        let names = response_names(storeys);
        println!(
            "ratios, isolated over fixed base ({storeys} storeys; u_b over {}; {} storey shear):",
            self.ub_divisor, self.shear
        );
        println!(
            "{:<34} {:<38} {}",
            "record",
            "design",
            names.iter().map(|r| format!("{r:>7}")).collect::<Vec<_>>().join(" ")
        );
        // The csv crate quotes and doubles what needs it (a record's name
        // may hold a comma or a quote); names and designs always quoted.
        let mut csv = csv::WriterBuilder::new().quote_style(csv::QuoteStyle::NonNumeric).from_writer(Vec::new());
        let mut header = vec!["record".to_string(), "design".into(), "peak_base_displacement_m".into()];
        header.extend(names.iter().map(|n| n.to_string()));
        csv.write_record(&header)?;
        for r in rows {
            println!(
                "{:<34} {:<38} {}",
                r.record,
                r.design,
                r.ratios.iter().map(|(_, v)| format!("{v:7.3}")).collect::<Vec<_>>().join(" ")
            );
            let mut row = vec![r.record.clone(), r.design.clone(), format!("{:.6e}", r.base_displacement_m)];
            row.extend(r.ratios.iter().map(|(_, v)| format!("{v:.6e}")));
            csv.write_record(&row)?;
        }
        Ok(String::from_utf8(csv.into_inner()?)?)
    }
}

/// The study as JSON: its rows under the CSV's names (`record`, `design`,
/// `peak_base_displacement_m`, the ratios keyed by `ub`, `acc1`, ..., the
/// solver's statistics of the run on bearings as `solver_stats`), and
/// the warnings (a design whose base exceeds the bearing's capacity).
fn study_json(rows: &[study::StudyRow], warnings: &[String]) -> serde_json::Value {
    let rows: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            let ratios: serde_json::Map<String, serde_json::Value> =
                r.ratios.iter().map(|(n, v)| (n.clone(), serde_json::json!(v))).collect();
            serde_json::json!({
                "record": r.record,
                "design": r.design,
                "peak_base_displacement_m": r.base_displacement_m,
                "ratios": ratios,
                "solver_stats": r.stats,
            })
        })
        .collect();
    serde_json::json!({ "rows": rows, "warnings": warnings })
}

/// The ratios over the height: each floor's peak absolute acceleration
/// (top panel) and each storey's peak shear (bottom panel), isolated over
/// fixed base, against the floor or storey number; one line per record and
/// design, the same colour in both panels.  A ratio below 1 is a reduction.
pub fn ratio_profiles(stem: &str, storeys: usize, rows: &[study::StudyRow]) -> Figure {
    let profile = |row: &study::StudyRow, kind: &str| -> Vec<(f64, f64)> {
        (1..=storeys)
            .filter_map(|l| {
                let name = format!("{kind}{l}");
                row.ratios.iter().find(|(n, _)| *n == name).map(|(_, v)| (l as f64, *v))
            })
            .collect()
    };
    let mut series = Vec::new();
    for (i, row) in rows.iter().enumerate() {
        for (panel, kind) in [(0, "acc"), (1, "shear")] {
            series.push(Series {
                label: format!("{}, {}", row.record, row.design),
                // One legend entry per line: the bottom panel's shares the top's colour.
                legend_hidden: panel == 1,
                origin: Origin::Numerical,
                style: Style::LineWithMarkers,
                points: profile(row, kind),
                panel,
                color: Some(i % 6),
                ..Default::default()
            });
        }
    }
    Figure {
        name: format!("{stem}-ratios"),
        title: "Peak response on bearings over fixed base, by floor and storey".into(),
        x_label: "floor (acceleration) or storey (shear), 1 = lowest".into(),
        y_label: "a_iso / a_fixed".into(),
        panel_y_labels: vec!["V_iso / V_fixed".into()],
        series,
        ..Default::default()
    }
}

/// Every combination of the slopes, friction coefficients and device
/// forces asked for, on the base bearing; an empty list keeps the base's.
pub fn designs(
    base: &BearingParams,
    theta_deg: &[f64],
    mu_r: &[f64],
    sliding_force_n: &[f64],
) -> anyhow::Result<Vec<Design>> {
    let thetas = if theta_deg.is_empty() { vec![base.theta_rad.to_degrees()] } else { theta_deg.to_vec() };
    let mus = if mu_r.is_empty() { vec![base.mu_r] } else { mu_r.to_vec() };
    let slides = if sliding_force_n.is_empty() { vec![base.sliding_force_n] } else { sliding_force_n.to_vec() };
    let mut out = Vec::new();
    for &t in &thetas {
        for &m in &mus {
            for &f in &slides {
                let b = BearingParams { theta_rad: t.to_radians(), mu_r: m, sliding_force_n: f, ..*base };
                b.validate().with_context(|| format!("design theta = {t} deg, mu_r = {m}, sliding force = {f} N"))?;
                out.push(Design { label: format!("theta {t} deg, mu_r {m}, F_ds {f} N"), bearing: b });
            }
        }
    }
    Ok(out)
}
