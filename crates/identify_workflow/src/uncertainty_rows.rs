//! SSI-cov's standard deviations on the modal table's rows of one ambient
//! record: the record cut into blocks, their Hankel matrices' covariance
//! propagated to each kept pole (`identification::subspace_uncertainty`).

use identification::analysis::ModeRow;
use identification::free_decays::TimeModel;
use identification::realisation::Hankel;
use identification::subspace_uncertainty::{
    LAGS_PER_BLOCK, MIN_BLOCKS, blocks_for, hankel_covariance, pole_uncertainties,
};

/// What SSI-cov was run on: the (decimated) record, its references and
/// the Hankel matrix of the whole record.
pub(crate) struct SsiInputs {
    /// The channels, as SSI-cov saw them.
    pub y: Vec<Vec<f64>>,
    /// The reference channels, by index.
    pub refs: Vec<usize>,
    /// Block rows of `hankel`.
    pub block_rows: usize,
    /// The whole record's covariance Hankel matrix.
    pub hankel: Hankel,
}

/// Fills the standard deviations of `modes` (the rows of `model`'s poles
/// `kept`, sampled every `dt_s`) from `ssi`'s blocks (`blocks`, or as many
/// as the record holds, `blocks_for`), and says in one line where they
/// come from or why there are none; a user's block count that leaves a
/// block short of `LAGS_PER_BLOCK` lags is named in `warnings`.
pub(crate) fn fill(
    modes: &mut [ModeRow],
    model: &TimeModel,
    kept: &[usize],
    ssi: &SsiInputs,
    dt_s: f64,
    blocks: Option<usize>,
    warnings: &mut Vec<String>,
) -> String {
    let samples = ssi.y.first().map_or(0, Vec::len);
    let lags = 2 * ssi.block_rows;
    let Some(nb) = blocks.or_else(|| blocks_for(samples, ssi.block_rows)) else {
        return format!(
            "no standard deviations: {samples} samples hold fewer than {MIN_BLOCKS} blocks of {LAGS_PER_BLOCK} times the largest lag ({lags} samples at {} block rows); a longer record, or --blocks, gives them",
            ssi.block_rows
        );
    };
    if blocks.is_some() && samples / nb.max(1) < LAGS_PER_BLOCK * lags {
        warnings.push(format!(
            "--blocks {nb}: blocks of {} samples hold {:.0} lags of the Hankel matrix's {lags}, under {LAGS_PER_BLOCK}; shorter blocks overstate the shapes' standard deviations (by 23 % at 13 lags on the tests' known case)",
            samples / nb.max(1),
            (samples / nb.max(1)) as f64 / lags as f64
        ));
    }
    let cov = match hankel_covariance(&ssi.y, &ssi.refs, ssi.block_rows, nb) {
        Ok(c) => c,
        Err(e) => return format!("no standard deviations: {e}"),
    };
    let wanted: Vec<(usize, f64)> =
        kept.iter().map(|&k| (model.poles[k].order, model.poles[k].pole.frequency_hz)).collect();
    let sds = match pole_uncertainties(&ssi.hankel, dt_s, &wanted, &cov) {
        Ok(s) => s,
        Err(e) => return format!("no standard deviations: {e}"),
    };
    let mut missing = Vec::new();
    for (row, sd) in modes.iter_mut().zip(sds) {
        match sd {
            Some(sd) => {
                row.frequency_sd_hz = Some(sd.frequency_sd_hz);
                row.damping_sd_percent = Some(100.0 * sd.damping_sd);
                row.shape_sd =
                    row.shape.iter().zip(&sd.shape_sd).map(|((c, _, _), (r, i))| (c.clone(), *r, *i)).collect();
            }
            None => missing.push(row.mode.to_string()),
        }
    }
    if !missing.is_empty() {
        warnings.push(format!(
            "mode(s) {}: no standard deviation (a repeated eigenvalue, or an order that splits equal singular values)",
            missing.join(", ")
        ));
    }
    format!(
        "standard deviations: first order, from the covariance of {nb} blocks of {} samples (Reynders, Pintelon & De Roeck 2008)",
        cov.block_samples
    )
}
