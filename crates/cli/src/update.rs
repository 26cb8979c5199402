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
#[command(allow_negative_numbers = true)]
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
    /// Write the updated frame here: your frame file with the updated
    /// parameters' values (in the file's own units) and sources.
    #[arg(long)]
    pub write: Option<PathBuf>,
    /// Let `--write` replace the `--building` file itself (refused without).
    #[arg(long)]
    pub overwrite: bool,
    /// Exit with an error (status 1) when the update is not trustworthy: it
    /// did not converge, a parameter hit its bound or was left undetermined,
    /// or the residuals exceed what the frequencies' noise explains.
    #[arg(long)]
    pub strict: bool,
}

/// Identified frequencies a frame of `storeys` sway modes can be fitted to:
/// finite, positive, strictly ascending (mode 1 first), at most one per
/// storey.
fn check_frequencies(f: &[f64], storeys: usize) -> anyhow::Result<()> {
    if let Some(v) = f.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        anyhow::bail!("--frequencies-hz: {v} is not a positive frequency in Hz");
    }
    if let Some(k) = (1..f.len()).find(|&k| f[k] <= f[k - 1]) {
        anyhow::bail!(
            "--frequencies-hz: {} Hz follows {} Hz; give the sway frequencies lowest first, one per mode",
            f[k],
            f[k - 1]
        );
    }
    if f.len() > storeys {
        anyhow::bail!(
            "--frequencies-hz: {} frequencies for a frame of {storeys} storeys, which has {storeys} sway modes",
            f.len()
        );
    }
    Ok(())
}

/// The frame file's text with each determined parameter's value scaled by
/// its update (so in the file's own unit) and its source saying so.
fn updated_file(
    text: &str,
    file: &BuildingFile,
    r: &model::update::UpdateResult,
    targets_hz: &[f64],
) -> anyhow::Result<String> {
    let mut text = text.to_string();
    let targets: Vec<String> = targets_hz.iter().map(|f| f.to_string()).collect();
    for c in r.changes.iter().filter(|c| c.determined && c.updated != c.initial) {
        let (field, last) = match c.parameter {
            Parameter::ElasticityModulus => ("elasticity_modulus", false),
            Parameter::KBeta => ("k_beta", false),
            Parameter::BaseMass => ("base_mass", false),
            Parameter::TopMass => {
                anyhow::ensure!(
                    file.readings.top_mass == params::building_file::TopMassReading::Given,
                    "--write: the top mass is not a value of this file (readings.top_mass derives it); update it without --write, or give it (top_mass = \"given\")"
                );
                ("floor_masses", true)
            }
        };
        let source = format!("updated by roller-isolation update to the frequencies {} Hz", targets.join(", "));
        text = scaled_field(&text, field, c.updated / c.initial, last, &source)?;
    }
    Ok(text)
}

/// `text` with the value of `[frame] field = { value = ..., source = "..." }`
/// multiplied by `ratio` (its last entry when `last` and it is a list),
/// and its source replaced by `source` and the value it had.
fn scaled_field(text: &str, field: &str, ratio: f64, last: bool, source: &str) -> anyhow::Result<String> {
    let missing = || anyhow::anyhow!("--write: no `{field} = {{ value = ... }}` line in [frame] to update");
    let frame = text.find("[frame]").ok_or_else(missing)?;
    let start = frame
        + text[frame..]
            .match_indices('\n')
            .map(|(i, _)| i + 1)
            .find(|&i| text[frame + i..].trim_start().starts_with(&format!("{field} =")))
            .ok_or_else(missing)?;
    let end = text[start..].find('\n').map_or(text.len(), |i| start + i);
    let line = &text[start..end];
    let v0 = line.find("value =").ok_or_else(missing)? + "value =".len();
    let rest = &line[v0..];
    let (num_start, num_end) = if last {
        let close = rest.find(']').ok_or_else(missing)?;
        let open = rest[..close].rfind([',', '[']).ok_or_else(missing)? + 1;
        (open, close)
    } else {
        (0, rest.find([',', '}']).ok_or_else(missing)?)
    };
    let old: f64 = rest[num_start..num_end].trim().parse().map_err(|_| missing())?;
    let mut new_line = format!("{}{} {}{}", &line[..v0], &rest[..num_start], old * ratio, &rest[num_end..]);
    if let Some(s0) = new_line.find("source = \"") {
        let s1 = s0 + "source = \"".len();
        if let Some(len) = new_line[s1..].find('"') {
            new_line.replace_range(s1..s1 + len, &format!("{source} (was {old})"));
        }
    }
    Ok(format!("{}{}{}", &text[..start], new_line, &text[end..]))
}

/// What makes an update untrustworthy, in sentences.
fn warnings(r: &model::update::UpdateResult, o: &UpdateOptions) -> Vec<String> {
    let mut w = Vec::new();
    for c in &r.changes {
        if c.at_bound {
            w.push(format!(
                "{} reached its bound (a factor {} from its initial value): the frequencies ask for more than the model can give",
                c.parameter.name(),
                o.bound_factor
            ));
        }
        if !c.determined {
            w.push(format!(
                "{} is not determined by these frequencies (std error above {:.0} %): left at its initial value",
                c.parameter.name(),
                100.0 * o.max_std_error
            ));
        }
    }
    if r.iterations >= o.max_iterations {
        w.push(format!("the fit did not converge in {} iterations", o.max_iterations));
    }
    // Three standard deviations of the frequencies' noise: a residual above
    // it is not noise but a model that cannot match the targets.
    if r.updated_rms > 3.0 * o.frequency_noise {
        w.push(format!(
            "the rms residual after updating, {:.2} %, is above three times the frequencies' noise ({:.2} %): the model does not match them",
            100.0 * r.updated_rms,
            300.0 * o.frequency_noise
        ));
    }
    w
}

impl UpdateCmd {
    /// Runs the update and prints its table.
    ///
    /// Over a screen: the command's steps in the order it runs them (options, the frame, the targets, the fit, its verdicts under --strict, the outputs), each a few lines over `model::update`.
    pub fn run(self) -> anyhow::Result<()> {
        io::check_outputs(&[("--json", self.json.as_deref()), ("--write", self.write.as_deref())])?;
        // --write onto its own --building is what --overwrite allows.
        let write = if self.overwrite { None } else { self.write.as_deref() };
        io::refuse_outputs_onto_inputs(
            &[("--json", self.json.as_deref()), ("--write", write)],
            &[self.building.as_path()],
            &["--write"],
        )?;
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
        // A parameter named twice would be listed twice with verdicts that disagree.
        if let Some((i, p)) = params.iter().enumerate().find(|(i, p)| params[..*i].contains(p)) {
            let first = params.iter().position(|q| q == p).unwrap_or(0);
            anyhow::bail!(
                "--params: `{}` is named twice (entries {} and {}); name each parameter once",
                p.name(),
                first + 1,
                i + 1
            );
        }
        anyhow::ensure!(
            self.frequency_noise.is_finite() && self.frequency_noise > 0.0,
            "--frequency-noise must be positive"
        );
        check_frequencies(&self.frequencies_hz, spec.storey_heights_m.len())?;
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
        let warnings = warnings(&r, &o);
        for w in &warnings {
            println!("warning: {w}");
        }
        if let Some(p) = &self.json {
            // The result's fields, and the warnings beside them.
            let mut out = serde_json::to_value(&r)?;
            out["warnings"] = serde_json::json!(warnings);
            io::write_atomic(p, (serde_json::to_string_pretty(&out)? + "\n").as_bytes())?;
        }
        if let Some(p) = &self.write {
            let text = updated_file(&io::read_text(&self.building)?, &file, &r, &self.frequencies_hz)?;
            // The file written must build the updated frame.
            let again = BuildingFile::parse(&text, &p.display().to_string())?;
            let spec = model::from_files::frame_spec(&again, &again.readings)?;
            for c in r.changes.iter().filter(|c| c.determined) {
                let v = c.parameter.value(&spec);
                anyhow::ensure!(
                    (v / c.updated - 1.0).abs() < 1e-9,
                    "the updated file gives {} = {v}, not {}",
                    c.parameter.name(),
                    c.updated
                );
            }
            io::write_atomic_unless_input(p, text.as_bytes(), self.overwrite)?;
        }
        if self.strict && !warnings.is_empty() {
            anyhow::bail!("--strict: the update is not trustworthy ({} warning(s) above)", warnings.len());
        }
        Ok(())
    }
}
