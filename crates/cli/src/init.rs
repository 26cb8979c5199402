//! `roller-isolation init`: a frame file and a bearing file to start from,
//! in the layout `simulate` and `study` read, so that the tool needs no
//! copy of this repository's `data/`.

use std::path::PathBuf;

use anyhow::bail;

use crate::io;

/// The command line of `init`.
#[derive(Debug, Clone, clap::Args)]
pub struct InitCmd {
    /// Number of storeys of the frame (4: the paper's frame).
    #[arg(long, default_value_t = 4)]
    pub storeys: usize,
    /// Directory to write frame.toml and bearing.toml into (created if needed).
    #[arg(long, default_value = ".")]
    pub dir: PathBuf,
    /// Overwrite files that exist.
    #[arg(long)]
    pub force: bool,
}

impl InitCmd {
    /// Writes the two files, refusing to overwrite one unless `--force`.
    pub fn run(self) -> anyhow::Result<()> {
        let files = [
            (self.dir.join("frame.toml"), params::template::building_toml(self.storeys)?),
            (self.dir.join("bearing.toml"), params::template::BEARING_TOML.to_string()),
        ];
        for (path, _) in &files {
            if path.exists() && !self.force {
                bail!("{} exists: give --force to overwrite it, or another --dir", path.display());
            }
        }
        for (path, text) in &files {
            io::write_atomic(path, text.as_bytes())?;
            eprintln!("wrote {}", path.display());
        }
        let dir = self.dir.display();
        println!(
            "a {}-storey frame and its bearings, filled with the paper's laboratory frame: edit them, then\n  roller-isolation simulate --building {dir}/frame.toml --bearing {dir}/bearing.toml --free 0.025 --duration-s 8",
            self.storeys
        );
        Ok(())
    }
}
