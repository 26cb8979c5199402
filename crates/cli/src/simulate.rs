//! `roller-isolation simulate`: your frame on roller bearings (or fixed at
//! its base) under free vibration after a pull, a harmonic or band-limited
//! random base acceleration, or a PEER `.AT2` record. Prints the peaks and
//! the solver statistics; writes the time histories as CSV, the peaks as
//! JSON, and the base and floor histories as SVG with their CSV.

use std::path::PathBuf;

use anyhow::{Context, bail};
use dynamics::{GroundMotion, InitialState, Progress, Response, Structure, band_limited_random, simulate};
use model::equations::Discretisation;
use report::{Figure, Origin, Series, Style};
use serde::Serialize;

use crate::model_files::{ModelFiles, compressed_step, read_record, sample_count};
use crate::result_files::{ResultFiles, SolverOption};
use crate::{io, progress};

/// The command line of `simulate`.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct SimulateCmd {
    /// Your frame, in the layout of data/building.toml (any number of storeys).
    #[arg(long)]
    pub building: PathBuf,
    /// Your bearing, in the layout of data/bearing.toml (`[isolated]` and `[solver]` are used).
    #[arg(long)]
    pub bearing: PathBuf,
    /// The frame fixed at its base instead of on the bearings.
    #[arg(long)]
    pub fixed: bool,
    /// Free vibration after a slow pull of the base to U0_M metres (as the
    /// bearing file's readings.pull says: the whole building or the base).
    #[arg(long, value_name = "U0_M")]
    pub free: Option<f64>,
    /// Harmonic base acceleration FREQ_HZ:AMPLITUDE_M_S2.
    #[arg(long, value_name = "FREQ_HZ:AMPLITUDE_M_S2")]
    pub harmonic: Option<String>,
    /// Band-limited random base acceleration F_MAX_HZ:RMS_M_S2 (a flat band
    /// from 1/duration to F_MAX_HZ, seeded by --seed).
    #[arg(long, value_name = "F_MAX_HZ:RMS_M_S2")]
    pub random: Option<String>,
    /// Seed of --random.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// A PEER .AT2 ground-acceleration record.
    #[arg(long, value_name = "FILE.AT2")]
    pub record: Option<PathBuf>,
    /// Divide the record's time step by this factor.
    #[arg(long, default_value_t = 1.0)]
    pub compression: f64,
    /// Duration, s (default: the record's, or 10 s).
    #[arg(long = "duration-s")]
    pub duration_s: Option<f64>,
    /// `--solver`.
    #[command(flatten)]
    pub solver: SolverOption,
    /// `--csv` (every DOF's history), `--json` (the peaks, the model and the
    /// solver's statistics), `--plots` (PREFIX-displacement and
    /// PREFIX-acceleration).
    #[command(flatten)]
    pub results: ResultFiles,
}

/// What a simulation produced, as its JSON shows it.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Number of storeys.
    pub storeys: usize,
    /// The fixed-base sway frequencies, Hz.
    pub fixed_base_frequencies_hz: Vec<f64>,
    /// Whether the frame stood on bearings.
    pub on_bearings: bool,
    /// The bearing, if it did.
    pub bearing: Option<bearing::BearingParams>,
    /// The excitation, in words.
    pub excitation: String,
    /// How the run was solved, in words (exactly, or by TR-BDF2 at its tolerances).
    pub solver: String,
    /// Duration simulated, s.
    pub duration_s: f64,
    /// The peak responses.
    pub peaks: study::Peaks,
    /// What makes the run untrustworthy (a base beyond the bearing's
    /// capacity); empty when nothing does.
    pub warnings: Vec<String>,
}

fn pair(option: &str, s: &str) -> anyhow::Result<(f64, f64)> {
    let (a, b) = s.split_once(':').with_context(|| format!("{option} `{s}`: expected two numbers A:B"))?;
    let parse = |x: &str| {
        x.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && *v > 0.0)
            .with_context(|| format!("{option} `{s}`: `{x}` is not a positive number"))
    };
    Ok((parse(a)?, parse(b)?))
}

/// The ground motion, its name, the output times and the ground
/// displacement at each (m), from the options.
fn excitation(cmd: &SimulateCmd, dt_out_s: f64) -> anyhow::Result<(GroundMotion, String, Vec<f64>, Vec<f64>)> {
    let given = [cmd.free.is_some(), cmd.harmonic.is_some(), cmd.random.is_some(), cmd.record.is_some()]
        .iter()
        .filter(|g| **g)
        .count();
    if given != 1 {
        bail!(
            "give exactly one of --free U0_M, --harmonic FREQ_HZ:AMPLITUDE_M_S2, --random F_MAX_HZ:RMS_M_S2, --record FILE.AT2"
        );
    }
    if let Some(u0) = cmd.free
        && !(u0.is_finite() && u0 != 0.0)
    {
        bail!("--free {u0}: the pull must be a finite, non-zero displacement in metres");
    }
    if let Some(p) = &cmd.record {
        let r = read_record(p)?;
        let dt = compressed_step(r.dt_s, cmd.compression, &p.display().to_string())?;
        let end = cmd.duration_s.unwrap_or(dt * (r.accel_m_s2.len() - 1) as f64);
        let n = sample_count("--duration-s", end, dt, "the record's (compressed) step")?;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
        let mut ug = study::ground_displacement(dt, &r.accel_m_s2);
        ug.resize(n, *ug.last().unwrap_or(&0.0));
        let name = format!(
            "record {} (dt {:.4} s{})",
            p.display(),
            dt,
            if cmd.compression > 1.0 { format!(", reduced {}x", cmd.compression) } else { String::new() }
        );
        return Ok((GroundMotion::Sampled { dt_s: dt, accel_m_s2: r.accel_m_s2 }, name, t, ug));
    }
    if cmd.compression != 1.0 {
        bail!("--compression {} applies to --record only", cmd.compression);
    }
    let end = cmd.duration_s.unwrap_or(10.0);
    let n = sample_count("--duration-s", end, dt_out_s, "the output interval ([solver] output_interval)")?;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * dt_out_s).collect();
    let nyquist_hz = 0.5 / dt_out_s;
    let (g, name) = if let Some(h) = &cmd.harmonic {
        let (f, a) = pair("--harmonic", h)?;
        if f > nyquist_hz {
            bail!(
                "--harmonic {h}: {f} Hz is above the {nyquist_hz} Hz that the output interval of {dt_out_s} s can carry; lower the frequency or the bearing file's [solver] output_interval"
            );
        }
        (
            GroundMotion::Harmonic { amplitude_m_s2: a, frequency_hz: f, phase_rad: 0.0 },
            format!("harmonic {f} Hz, {a} m/s^2"),
        )
    } else if let Some(r) = &cmd.random {
        let (f, rms) = pair("--random", r)?;
        if f > nyquist_hz || f <= 1.0 / end {
            bail!(
                "--random {r}: the band runs from 1/duration = {:.4} Hz to {f} Hz, which must be above it and at most the {nyquist_hz} Hz the output interval of {dt_out_s} s can carry",
                1.0 / end
            );
        }
        let a = band_limited_random(cmd.seed, end, dt_out_s, 0.0, f, rms);
        (
            GroundMotion::Sampled { dt_s: dt_out_s, accel_m_s2: a },
            format!("random 0-{f} Hz, rms {rms} m/s^2, seed {}", cmd.seed),
        )
    } else {
        (GroundMotion::None, format!("free vibration from u0 = {} m", cmd.free.unwrap_or(0.0)))
    };
    let ug = match &g {
        GroundMotion::Sampled { dt_s, accel_m_s2 } => study::ground_displacement(*dt_s, accel_m_s2),
        // u_g of a sin(w t) from rest: a / w^2 (w t - sin w t).
        GroundMotion::Harmonic { amplitude_m_s2, frequency_hz, .. } => {
            let w = 2.0 * std::f64::consts::PI * frequency_hz;
            t.iter().map(|t| amplitude_m_s2 / (w * w) * (w * t - (w * t).sin())).collect()
        }
        GroundMotion::None => vec![0.0; n],
    };
    Ok((g, name, t, ug))
}

impl SimulateCmd {
    /// Runs the simulation and prints and writes its results.
    pub fn run(self) -> anyhow::Result<()> {
        let mut inputs = vec![self.building.as_path(), self.bearing.as_path()];
        inputs.extend(self.record.as_deref());
        self.results.refuse_bad(&[], &inputs)?;
        let step = progress::step("the frame, its modes and the bearing");
        let mut setup = ModelFiles::load(&self.building, &self.bearing)?;
        setup.with_solver(self.solver.solver);
        let b = &setup.building;
        let disc = Discretisation::Levels;
        let s: Structure = if self.fixed {
            b.fixed(disc)?
        } else {
            b.on_bearings(setup.bearing, setup.bearing_file.readings.isolated_damping, disc)?
        };
        drop(step);
        let step = progress::step("the excitation");
        let (ground, name, t, ug) = excitation(&self, setup.output_interval_s)?;
        let init = match self.free {
            Some(u0) if !self.fixed => model::released(&s, u0, setup.bearing_file.readings.pull),
            Some(_) => bail!("--free pulls the base, which --fixed holds: drop one"),
            None => InitialState::rest(s.mass.nrows()),
        };
        drop(step);
        let step =
            progress::step(format!("{} DOFs, {} output steps, solved {}", s.mass.nrows(), t.len(), setup.method));
        // On a terminal, the output steps done and the time left (nothing when piped).
        let meter = progress::Meter::new("output steps");
        let report = |done, total| meter.report(done, total);
        // A run that fails on an implausible frame says why it may be so.
        let r = simulate(&s, &ground, &init, &t, setup.method, Progress::to(&report)).map_err(|e| {
            let warned = setup.plausibility_warnings(&self.building);
            let also = if warned.is_empty() { String::new() } else { format!("\n{}", warned.join("\n")) };
            anyhow::anyhow!("{name}: {e}{also}")
        })?;
        meter.finish();
        drop(step);
        let peaks = study::response_peaks(&s, &r, &ug);
        let summary = Summary {
            storeys: b.storeys(),
            fixed_base_frequencies_hz: b.modes.iter().map(|m| m.frequency_hz).collect(),
            on_bearings: !self.fixed,
            bearing: (!self.fixed).then_some(setup.bearing),
            excitation: name.clone(),
            solver: setup.method.to_string(),
            duration_s: *t.last().unwrap_or(&0.0),
            warnings: {
                let mut w = setup.plausibility_warnings(&self.building);
                if let Some(p) = &self.record {
                    w.extend(crate::model_files::record_warnings(p, &read_record(p)?));
                }
                if !self.fixed {
                    w.extend(setup.capacity_warning(peaks.base_displacement_m, &name));
                }
                w
            },
            peaks,
        };
        print(&summary);
        for w in &summary.warnings {
            println!("{w}");
        }
        if let Some(p) = &self.results.csv {
            io::write_atomic(p, histories_csv(&s, &r)?.as_bytes())?;
        }
        if let Some(p) = &self.results.json {
            io::write_atomic(p, (serde_json::to_string_pretty(&summary)? + "\n").as_bytes())?;
        }
        if let Some(prefix) = &self.results.plots {
            io::write_figures(prefix, &figures(&io::figure_stem(prefix, "simulate"), &s, &r))?;
        }
        Ok(())
    }
}

fn print(s: &Summary) {
    println!(
        "{} storeys, fixed-base sway frequencies {} Hz",
        s.storeys,
        s.fixed_base_frequencies_hz.iter().map(|f| format!("{f:.3}")).collect::<Vec<_>>().join(", ")
    );
    match &s.bearing {
        Some(b) => println!(
            "on bearings: theta {:.2} deg, mu_r {}, d {} mm, sliding force {} N, carried mass {:.3} kg",
            b.theta_rad.to_degrees(),
            b.mu_r,
            b.d_m * 1e3,
            b.sliding_force_n,
            b.carried_mass_kg
        ),
        None => println!("fixed base"),
    }
    println!("{}, {:.3} s", s.excitation, s.duration_s);
    let p = &s.peaks;
    if s.on_bearings {
        println!(
            "peak base displacement {:.4e} m (relative to the ground), {:.4e} m (absolute)",
            p.base_displacement_m, p.base_absolute_displacement_m
        );
    }
    println!(
        "{:>6} {:>14} {:>16} {:>16} {:>16}",
        "floor", "peak u (m)", "peak a_abs (m/s^2)", "shear K u (N)", "shear M a (N)"
    );
    for l in 0..p.floor_acceleration_m_s2.len() {
        println!(
            "{:>6} {:>14.4e} {:>16.4e} {:>16.4e} {:>16.4e}",
            l + 1,
            p.floor_displacement_m[l],
            p.floor_acceleration_m_s2[l],
            p.shear_elastic_n[l],
            p.shear_inertial_n[l]
        );
    }
    if let Some(st) = &p.stats {
        println!("solved {}: {st}", s.solver);
    }
}

/// The DOFs' names: `base` (on bearings) then `floor1..floorN`.
fn dof_names(s: &Structure) -> Vec<String> {
    let offset = usize::from(s.bearing.is_some());
    (0..s.mass.nrows())
        .map(|d| if d < offset { "base".to_string() } else { format!("floor{}", d + 1 - offset) })
        .collect()
}

fn histories_csv(s: &Structure, r: &Response) -> anyhow::Result<String> {
    let names = dof_names(s);
    let mut header = vec!["t_s".to_string()];
    for n in &names {
        header.extend([format!("{n}_u_m"), format!("{n}_a_abs_m_s2")]);
    }
    header.push("bearing_force_n".into());
    let rows = (0..r.t_s.len()).map(|i| {
        let mut row = vec![r.t_s[i].to_string()];
        for d in 0..names.len() {
            row.extend([format!("{:e}", r.u_m[d][i]), format!("{:e}", r.a_abs_m_s2[d][i])]);
        }
        row.push(format!("{:e}", r.bearing_force_n[i]));
        row
    });
    crate::io::csv_table(&header.iter().map(String::as_str).collect::<Vec<_>>(), rows)
}

/// The histories as two figures.  On bearings the floors move with the
/// base, whose displacement is tens of times their deformation, so the
/// displacement figure has a second panel: each floor relative to the
/// base, where the superstructure's sway can be read (the top floor,
/// which sways most, drawn first so that the floors below stay visible).
fn figures(stem: &str, s: &Structure, r: &Response) -> [Figure; 2] {
    let names = dof_names(s);
    let series = |field: &Vec<Vec<f64>>| -> Vec<Series> {
        names
            .iter()
            .enumerate()
            .map(|(d, n)| Series {
                label: n.clone(),
                origin: Origin::Numerical,
                style: Style::Line,
                points: r.t_s.iter().zip(&field[d]).map(|(t, v)| (*t, *v)).collect(),
                color: Some(d % 6),
                ..Default::default()
            })
            .collect()
    };
    let mut displacement = series(&r.u_m);
    let mut panel_y_labels = Vec::new();
    if s.bearing.is_some() {
        let base = &r.u_m[0];
        displacement.extend(names.iter().enumerate().skip(1).rev().map(|(d, n)| Series {
            label: format!("{n} - base"),
            origin: Origin::Numerical,
            style: Style::Line,
            points: r.t_s.iter().zip(r.u_m[d].iter().zip(base)).map(|(t, (u, b))| (*t, u - b)).collect(),
            panel: 1,
            color: Some(d % 6),
            ..Default::default()
        }));
        panel_y_labels.push("u - u_base (m)".into());
    }
    [
        Figure {
            name: format!("{stem}-displacement"),
            title: "Displacement relative to the ground".into(),
            x_label: "time (s)".into(),
            y_label: "u (m)".into(),
            series: displacement,
            panel_y_labels,
            ..Default::default()
        },
        Figure {
            name: format!("{stem}-acceleration"),
            title: "Absolute acceleration".into(),
            x_label: "time (s)".into(),
            y_label: "a_abs (m/s^2)".into(),
            series: series(&r.a_abs_m_s2),
            ..Default::default()
        },
    ]
}
