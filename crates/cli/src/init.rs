//! `roller-isolation init`: every input file to start from, in the layout
//! the commands read (frame, bearing, study and uncertainty files, and two
//! SYNTHETIC records the study names), so that the tool needs no copy of
//! this repository's `data/` and each command runs on the files as written.

use std::path::PathBuf;

use anyhow::bail;

use crate::io;

/// The command line of `init`.
#[derive(Debug, Clone, clap::Args)]
pub struct InitCmd {
    /// Number of storeys of the frame (4: the paper's frame).
    #[arg(long, default_value_t = 4)]
    pub storeys: usize,
    /// Directory to write frame.toml, bearing.toml, study.toml,
    /// uncertainty.toml and records/ into (created if needed).
    #[arg(long, default_value = ".")]
    pub dir: PathBuf,
    /// Overwrite files that exist.
    #[arg(long)]
    pub force: bool,
}

impl InitCmd {
    /// Writes the files, refusing to overwrite one unless `--force`.
    pub fn run(self) -> anyhow::Result<()> {
        let mut files = vec![
            (self.dir.join("frame.toml"), params::template::building_toml(self.storeys)?),
            (self.dir.join("bearing.toml"), params::template::BEARING_TOML.to_string()),
            (self.dir.join("study.toml"), params::template::STUDY_TOML.to_string()),
            (self.dir.join("uncertainty.toml"), params::template::UNCERTAINTY_TOML.to_string()),
        ];
        for (i, (file, description)) in params::template::SYNTHETIC_RECORDS.iter().enumerate() {
            files.push((self.dir.join(file), synthetic_record(i as u64 + 1, description).to_at2(SYNTHETIC_SOURCE)));
        }
        for (path, _) in &files {
            if path.exists() && !self.force {
                bail!("{} exists: give --force to overwrite it, or another --dir", path.display());
            }
        }
        for (path, text) in &files {
            io::write_atomic(path, text.as_bytes())?;
        }
        let dir = self.dir.display();
        println!(
            "a {}-storey frame, its bearings, a study and its uncertainty, filled with the paper's laboratory frame and two SYNTHETIC records: edit them, then\n  roller-isolation simulate --building {dir}/frame.toml --bearing {dir}/bearing.toml --free 0.025 --duration-s 8\n  roller-isolation study --building {dir}/frame.toml --bearing {dir}/bearing.toml --record {dir}/records/synthetic-1a.AT2\n  roller-isolation propagate --building {dir}/frame.toml --bearing {dir}/bearing.toml --study {dir}/study.toml --uncertainty {dir}/uncertainty.toml --out {dir}/run.json",
            self.storeys
        );
        Ok(())
    }
}

/// The first header line of the synthetic records.
const SYNTHETIC_SOURCE: &str = "SYNTHETIC RECORD WRITTEN BY roller-isolation init (NOT AN EARTHQUAKE)";

/// A synthetic ground motion to start from: band-limited noise (0.3-10 Hz,
/// seeded) under an earthquake-like envelope (a 2 s quadratic rise, 8 s of
/// strong motion, an exponential decay), 20 s at 0.005 s, its strong phase
/// at 0.3 m/s^2 rms (a peak near 0.1 g): enough to move the bearings of the
/// template within their capacity. It is not an earthquake and says so.
fn synthetic_record(seed: u64, description: &str) -> motion::Record {
    let (duration_s, dt_s) = (20.0, 0.005);
    let noise = dynamics::band_limited_random(seed, duration_s, dt_s, 0.3, 10.0, 0.3);
    let envelope = |t: f64| {
        if t < 2.0 {
            (t / 2.0).powi(2)
        } else if t < 10.0 {
            1.0
        } else {
            (-0.35 * (t - 10.0)).exp()
        }
    };
    let accel_m_s2 = noise.iter().enumerate().map(|(i, a)| a * envelope(i as f64 * dt_s)).collect();
    motion::Record { description: description.into(), dt_s, accel_m_s2 }
}
