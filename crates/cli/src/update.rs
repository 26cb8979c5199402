//! `roller-isolation update`: your frame's parameters fitted to the
//! frequencies you identified (`roller-isolation identify`), as the paper
//! adjusted E by hand; prints and writes the changes, their standard errors
//! and the residuals (`model::update`).

use std::path::PathBuf;

use anyhow::Context;
use model::update::{Parameter, UpdateOptions, update};
use params::BuildingFile;

use crate::io;

/// The command line of `update`.
#[derive(Debug, Clone, clap::Args)]
pub struct UpdateCmd {
    /// Your frame, in the layout of data/building.toml.
    #[arg(long)]
    pub building: PathBuf,
    /// The identified sway frequencies, Hz, lowest first: 6.82,20.44,31.7
    #[arg(long, value_delimiter = ',', required = true)]
    pub frequencies_hz: Vec<f64>,
    /// The parameters to update: E, k_beta, top_mass, base_mass.
    #[arg(long, value_delimiter = ',', default_value = "E,k_beta,top_mass")]
    pub params: Vec<String>,
    /// Relative uncertainty (1 sigma) of the frequencies: a parameter is
    /// updated only if they fix it to 10 % or better.
    #[arg(long, default_value_t = 0.003)]
    pub frequency_noise: f64,
    /// Write the result as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

impl UpdateCmd {
    /// Runs the update and prints its table.
    pub fn run(self) -> anyhow::Result<()> {
        let shown = self.building.display().to_string();
        let file = BuildingFile::parse(&io::read_text(&self.building)?, &shown)?;
        let spec = model::from_files::frame_spec(&file, &file.readings)?;
        let params = self
            .params
            .iter()
            .map(|p| {
                Parameter::parse(p.trim())
                    .with_context(|| format!("--params: `{p}` is not one of E, k_beta, top_mass, base_mass"))
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        anyhow::ensure!(
            self.frequency_noise.is_finite() && self.frequency_noise > 0.0,
            "--frequency-noise must be positive"
        );
        let o = UpdateOptions { frequency_noise: self.frequency_noise, ..UpdateOptions::default() };
        let r = update(&spec, &params, &self.frequencies_hz, &o).map_err(|e| anyhow::anyhow!("{shown}: {e}"))?;
        println!(
            "{:<10} {:>14} {:>14} {:>10} {:>12}  determined",
            "parameter", "initial", "updated", "change %", "std error"
        );
        for c in &r.changes {
            let err = if c.std_error.is_finite() { format!("{:.3}", c.std_error) } else { "inf".into() };
            println!(
                "{:<10} {:>14.6e} {:>14.6e} {:>+10.3} {:>12}  {}{}",
                c.parameter.name(),
                c.initial,
                c.updated,
                100.0 * (c.updated / c.initial - 1.0),
                err,
                if c.determined { "yes" } else { "no (left at its initial value)" },
                if c.at_bound { ", at its bound" } else { "" }
            );
        }
        println!("{:>6} {:>12} {:>12} {:>12}", "mode", "target Hz", "before Hz", "after Hz");
        for m in 0..r.target_hz.len() {
            println!("{:>6} {:>12.4} {:>12.4} {:>12.4}", m + 1, r.target_hz[m], r.initial_hz[m], r.updated_hz[m]);
        }
        println!(
            "rms relative residual {:.3} % before, {:.3} % after ({} iterations)",
            100.0 * r.initial_rms,
            100.0 * r.updated_rms,
            r.iterations
        );
        if let Some(p) = &self.json {
            io::write_atomic(p, (serde_json::to_string_pretty(&r)? + "\n").as_bytes())?;
            eprintln!("wrote {}", p.display());
        }
        Ok(())
    }
}
