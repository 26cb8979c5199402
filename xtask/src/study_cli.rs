//! `cargo xtask study`: the parametric study of Section 5.2 on any records
//! and bearing parameters.  Prints the ratio table (isolated over fixed
//! base, with the readings of data/study.toml) and writes it as CSV.

use std::path::PathBuf;

use anyhow::Context;
use bearing::BearingParams;
use dynamics::building::{fixed_base, on_bearings, Discretisation};

use crate::reproduce::Inputs;
use crate::stages::isolated::frame_and_damping;
use crate::stages::table2::{design_bearings, study_tolerances};
use study::{ratio_row, response_names};
use crate::{output, paths};

pub struct StudyArgs {
    pub records: Vec<PathBuf>,
    pub theta_deg: Vec<f64>,
    pub mu_r: Vec<f64>,
    pub sliding_force_n: Vec<f64>,
    pub compression: f64,
    pub csv: Option<PathBuf>,
}

pub fn run(args: &StudyArgs) -> anyhow::Result<()> {
    anyhow::ensure!(!args.records.is_empty(), "give at least one --record FILE.AT2");
    anyhow::ensure!(args.compression.is_finite() && args.compression >= 1.0, "--compression must be >= 1, got {}", args.compression);
    let inputs = Inputs::load()?;
    let readings = inputs.study.readings.clone();
    let base = design_bearings(&inputs)?.first().map(|d| d.2).context("data/study.toml has no design")?;
    let thetas = if args.theta_deg.is_empty() { vec![base.theta_rad.to_degrees()] } else { args.theta_deg.clone() };
    let mus = if args.mu_r.is_empty() { vec![base.mu_r] } else { args.mu_r.clone() };
    let slides = if args.sliding_force_n.is_empty() { vec![0.0] } else { args.sliding_force_n.clone() };
    let mut designs = Vec::new();
    for &t in &thetas {
        for &m in &mus {
            for &f in &slides {
                let b = BearingParams { theta_rad: t.to_radians(), mu_r: m, sliding_force_n: f, ..base };
                b.validate().with_context(|| format!("design theta = {t} deg, mu_r = {m}, sliding force = {f} N"))?;
                designs.push((format!("theta {t} deg, mu_r {m}, F_ds {f} N"), b));
            }
        }
    }
    let mut records = Vec::new();
    for p in &args.records {
        let text = std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
        let r = motion::parse_at2(&text, &p.display().to_string())?;
        records.push((p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().to_string()), r));
    }

    let (spec, ray) = frame_and_damping(&inputs)?;
    let fixed = fixed_base(&spec, &ray, Discretisation::Levels)?;
    let iso: Vec<_> = designs
        .iter()
        .map(|(_, b)| on_bearings(&spec, &ray, readings.damping, *b, Discretisation::Levels))
        .collect::<Result<_, _>>()?;
    let tol = study_tolerances(&inputs);
    let mut jobs = Vec::new();
    for (_, r) in &records {
        let dt = r.dt_s / args.compression;
        jobs.push(study::Job { structure: &fixed, dt_s: dt, accel_m_s2: &r.accel_m_s2 });
        for s in &iso {
            jobs.push(study::Job { structure: s, dt_s: dt, accel_m_s2: &r.accel_m_s2 });
        }
    }
    eprintln!("running {} simulations ({} records x ({} designs + fixed base)) ...", jobs.len(), records.len(), designs.len());
    let results = study::run_all(&jobs, &tol);
    let per = designs.len() + 1;

    let mut csv = String::from("record,design,peak_base_displacement_m");
    let names = response_names(inputs.model.storeys());
    for r in &names {
        csv.push_str(&format!(",{r}"));
    }
    csv.push('\n');
    println!("ratios, isolated over fixed base (u_b over the record's PGD as recorded; {} storey shear):", params::building::kebab(&readings.shear));
    println!("{:<34} {:<38} {}", "record", "design", names.iter().map(|r| format!("{r:>7}")).collect::<Vec<_>>().join(" "));
    for (ri, (name, r)) in records.iter().enumerate() {
        let f = results[ri * per].as_ref().map_err(|e| anyhow::anyhow!("{name}, fixed base: {e}"))?;
        let pgd_own = f.base_absolute_displacement_m;
        let pgd_rec = motion::peak_ground_motion(r).pgd_m;
        for (di, (dname, _)) in designs.iter().enumerate() {
            let p = results[ri * per + 1 + di].as_ref().map_err(|e| anyhow::anyhow!("{name}, {dname}: {e}"))?;
            let row = ratio_row(f, p, pgd_own, pgd_rec, &readings);
            println!("{:<34} {:<38} {}", name, dname, row.iter().map(|(_, v)| format!("{v:7.3}")).collect::<Vec<_>>().join(" "));
            csv.push_str(&format!("\"{name}\",\"{dname}\",{:.6e}", p.base_displacement_m));
            for (_, v) in row {
                csv.push_str(&format!(",{v:.6e}"));
            }
            csv.push('\n');
        }
    }
    if let Some(path) = &args.csv {
        output::write_atomic(path, csv.as_bytes())?;
        eprintln!("wrote {}", paths::shown(path));
    }
    Ok(())
}
