//! Multi-setup tests, the workflow: each set-up's files identified as one
//! test, then their modes merged on the reference channels by
//! `identification::multi_setup::merge` (PoSER).

use identification::analysis::{Analysis, ModeRow};
use identification::multi_setup::{MultiSetup, merge};

use crate::files::identify;
use crate::request::{IdentifyError, Loaded, Options};
use crate::response_only::glob;

/// Identifies each set-up (name, its files) with `options` (each set-up's
/// SSI-cov on all its channels as references) and merges
/// their modes on the channels the glob `references` picks in each set-up:
/// the k-th match of every set-up is the same sensor (files named by event,
/// `*floor3:acc_x`, pick a reference of a different name in each), merged
/// under the first set-up's name. Returns each set-up's analysis and the
/// merged modes.
pub fn identify_setups(
    setups: Vec<(String, Vec<(String, Loaded)>)>,
    options: &Options,
    references: &str,
) -> Result<(Vec<Analysis>, MultiSetup), IdentifyError> {
    // Each set-up's SSI-cov projects on all its channels: with two or three
    // sensors a set-up has little to spare, and the references are what the
    // set-ups share, not what each one's estimator needs.
    let own = Options { references: None, ..options.clone() };
    let mut analyses = Vec::new();
    let mut tables: Vec<(String, Vec<ModeRow>)> = Vec::new();
    for (name, files) in setups {
        let a = identify(files, &own)?;
        tables.push((name, a.modes.clone()));
        analyses.push(a);
    }
    let channels = |modes: &[ModeRow]| -> Vec<String> {
        modes.first().map_or_else(Vec::new, |m| m.shape.iter().map(|(c, ..)| c.clone()).collect())
    };
    if let Some(problem) = crate::response_only::glob_problem(references) {
        return Err(IdentifyError::Together(format!("multi-setup: --references `{references}` is no glob: {problem}")));
    }
    let matched: Vec<Vec<String>> =
        tables.iter().map(|(_, m)| channels(m).into_iter().filter(|c| glob(references, c)).collect()).collect();
    for ((name, modes), refs) in tables.iter().zip(&matched) {
        if modes.is_empty() {
            return Err(IdentifyError::Together(format!("multi-setup: {name}: no mode was identified in this set-up")));
        }
        if refs.is_empty() {
            return Err(IdentifyError::Together(format!(
                "multi-setup: --references `{references}` matches no channel of set-up {name}; its channels are {} (a glob: `*`, `?`, `[xy]`, or several separated by commas)",
                channels(modes).join(", ")
            )));
        }
        if refs.len() != matched[0].len() {
            return Err(IdentifyError::Together(format!(
                "multi-setup: --references `{references}` picks {} channel(s) of {name} ({}) but {} of {}: it must pick the same sensors in every set-up (its channels: {})",
                refs.len(),
                refs.join(", "),
                matched[0].len(),
                tables[0].0,
                channels(modes).join(", ")
            )));
        }
    }
    // Each set-up's references under the first set-up's names.
    for ((_, modes), refs) in tables.iter_mut().zip(&matched).skip(1) {
        for m in modes.iter_mut() {
            for (c, ..) in m.shape.iter_mut() {
                if let Some(k) = refs.iter().position(|r| r == c) {
                    *c = matched[0][k].clone();
                }
            }
        }
    }
    let merged = merge(&tables, &matched[0]).map_err(|e| IdentifyError::Together(e.to_string()))?;
    Ok((analyses, merged))
}
