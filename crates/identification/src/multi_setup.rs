//! Multi-setup tests: a structure measured in several set-ups, each with the
//! same reference channels and its own roving ones, identified set-up by
//! set-up (`identify_workflow::multi_setup_run`) and merged here into one set of
//! modes over every channel.
//!
//! The merge is post-separate estimation with re-scaling on the references
//! (PoSER: Döhler, Andersen & Mevel, "Data merging for multi-setup
//! operational modal analysis", IOMAC 2011; pyOMA2's `MultiSetup_PoSER`):
//! the modes of each set-up are paired with the first set-up's by frequency
//! and by the MAC of their reference parts; each set-up's shape is scaled
//! by the complex factor that best maps its reference part onto the first
//! set-up's (least squares); the merged shape takes the references' mean
//! and each set-up's roving channels, and the frequency and damping are the
//! mean over the set-ups, with their spread.

use crate::C64;
use crate::ModalError;
use crate::analysis::ModeRow;
use crate::quality::{mac, normalised};

/// Set-ups' modes whose frequencies differ by more than this share are not
/// paired: separate estimates of one mode scatter by well under 1 % (the
/// known-answer tests), a neighbouring mode of a frame lies tens of per
/// cent away.
pub const FREQUENCY_TOLERANCE: f64 = 0.03;
/// Nor are modes whose reference parts have a MAC under this: the usual
/// threshold of "the same shape" (Allemang 2003).
pub const REFERENCE_MAC_MIN: f64 = 0.8;

/// One mode of the merged set.
#[derive(Debug, Clone, serde::Serialize)]
pub struct MergedMode {
    /// Mode number, 1 for the lowest.
    pub mode: usize,
    /// Mean natural frequency over the set-ups that show it, Hz.
    pub frequency_hz: f64,
    /// Its standard deviation over them, Hz (None for one).
    pub frequency_sd_hz: Option<f64>,
    /// Mean damping ratio, %.
    pub damping_percent: f64,
    /// Its standard deviation, %.
    pub damping_sd_percent: Option<f64>,
    /// Set-ups that show it, of all.
    pub setups: (usize, usize),
    /// The lowest MAC of a set-up's reference part with the first set-up's.
    pub reference_mac: f64,
    /// Shape over every channel of the set-ups that show it, normalised to
    /// 1 at its largest: (channel, re, im).
    pub shape: Vec<(String, f64, f64)>,
}

/// The merged modes of a multi-setup test.
#[derive(Debug, Clone, serde::Serialize)]
pub struct MultiSetup {
    /// The set-ups, by name, in order.
    pub setups: Vec<String>,
    /// The reference channels every set-up has.
    pub references: Vec<String>,
    /// The merged modes, by frequency.
    pub modes: Vec<MergedMode>,
    /// What the user should know (modes not paired, channels renamed).
    pub warnings: Vec<String>,
}

/// Merges the modes of `setups` (name, modal table) on the channels
/// `references` (by name, present in every set-up). The first set-up's
/// modes are the ones merged; a mode of another set-up that pairs with
/// none of them is named in a warning. A roving channel whose name repeats
/// across set-ups becomes `SETUP:NAME`.
///
/// Over a screen: one pass of the PoSER merge (pairing by frequency and reference MAC, the complex scale factors, the merged shapes and their spreads) over the set-ups' tables, which every step reads.
pub fn merge(setups: &[(String, Vec<ModeRow>)], references: &[String]) -> Result<MultiSetup, ModalError> {
    let together = |reason: String| ModalError::Input(format!("multi-setup: {reason}"));
    if setups.len() < 2 {
        return Err(together(format!("{} set-up given: a multi-setup test needs at least two", setups.len())));
    }
    if references.is_empty() {
        return Err(together("no reference channel: name them with --references".into()));
    }
    for (name, modes) in setups {
        let Some(m) = modes.first() else {
            return Err(together(format!("{name}: no mode was identified in this set-up")));
        };
        if let Some(r) = references.iter().find(|r| !m.shape.iter().any(|(c, ..)| c == *r)) {
            let have: Vec<&str> = m.shape.iter().map(|(c, ..)| c.as_str()).collect();
            return Err(together(format!(
                "{name}: no reference channel `{r}` (its channels: {}); every set-up must measure the references",
                have.join(", ")
            )));
        }
    }
    let names = roving_names(setups, references);
    // One line per set-up for its renamed channels (a roving test renames
    // every one of them: 60 lines of the same words told nothing more).
    let mut warnings: Vec<String> = names
        .iter()
        .zip(setups)
        .filter_map(|(n, (setup, _))| {
            let renamed: Vec<String> =
                n.iter().filter(|(old, new)| old != new).map(|(old, new)| format!("`{old}` as `{new}`")).collect();
            (!renamed.is_empty()).then(|| {
                format!(
                    "{setup}: {} channel(s) renamed in the merged shapes, since another set-up has channels of their names: {}",
                    renamed.len(),
                    renamed.join(", ")
                )
            })
        })
        .collect();
    // For each mode of the first set-up, its partner in every set-up.
    let base = &setups[0].1;
    let mut used: Vec<Vec<bool>> = setups.iter().map(|(_, m)| vec![false; m.len()]).collect();
    let mut merged = Vec::new();
    for (bi, b) in base.iter().enumerate() {
        let rb = reference_part(b, references);
        // Set-up 0's own mode, and in each other set-up the unused mode of
        // the highest reference MAC within the frequency tolerance (the
        // nearest frequency among equal MACs: one reference gives every
        // candidate a MAC of 1).
        let partners: Vec<Option<(usize, f64)>> = setups
            .iter()
            .enumerate()
            .map(|(k, (_, modes))| {
                if k == 0 {
                    return Some((bi, 1.0));
                }
                modes
                    .iter()
                    .enumerate()
                    .filter(|(i, m)| {
                        !used[k][*i] && (m.frequency_hz / b.frequency_hz - 1.0).abs() <= FREQUENCY_TOLERANCE
                    })
                    .map(|(i, m)| {
                        (i, mac(&rb, &reference_part(m, references)), (m.frequency_hz - b.frequency_hz).abs())
                    })
                    .filter(|(_, mac, _)| *mac >= REFERENCE_MAC_MIN)
                    .max_by(|x, y| x.1.total_cmp(&y.1).then(y.2.total_cmp(&x.2)))
                    .map(|(i, mac, _)| (i, mac))
            })
            .collect();
        for (k, p) in partners.iter().enumerate() {
            if let Some((i, _)) = p {
                used[k][*i] = true;
            }
        }
        merged.push(merged_mode(setups, &names, references, &partners, &rb));
    }
    for (k, (setup, modes)) in setups.iter().enumerate().skip(1) {
        for (_, m) in modes.iter().enumerate().filter(|(i, _)| !used[k][*i]) {
            warnings.push(format!(
                "{setup}: its mode at {:.3} Hz pairs with no mode of {} (frequency within {:.0} % and reference MAC >= {REFERENCE_MAC_MIN}), so it is not merged",
                m.frequency_hz,
                setups[0].0,
                FREQUENCY_TOLERANCE * 100.0
            ));
        }
    }
    merged.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    for (i, m) in merged.iter_mut().enumerate() {
        m.mode = i + 1;
    }
    if references.len() == 1 {
        warnings.push(format!(
            "one reference channel ({}): the set-ups' modes are paired by frequency alone (the MAC of one component is 1), and a shape's scale rests on one value",
            references[0]
        ));
    }
    for m in merged.iter().filter(|m| m.setups.0 < m.setups.1) {
        warnings.push(format!(
            "mode {} ({:.3} Hz) is found in {} of {} set-ups: its shape lacks the roving channels of the others",
            m.mode, m.frequency_hz, m.setups.0, m.setups.1
        ));
    }
    Ok(MultiSetup {
        setups: setups.iter().map(|(n, _)| n.clone()).collect(),
        references: references.to_vec(),
        modes: merged,
        warnings,
    })
}

/// Each set-up's channels as (name in its files, name in the merged
/// shapes): the references as they are, a roving name that another set-up
/// also has as `SETUP:NAME`.
fn roving_names(setups: &[(String, Vec<ModeRow>)], references: &[String]) -> Vec<Vec<(String, String)>> {
    let channels: Vec<Vec<String>> =
        setups.iter().map(|(_, m)| m[0].shape.iter().map(|(c, ..)| c.clone()).collect()).collect();
    let repeats =
        |name: &str, k: usize| channels.iter().enumerate().any(|(j, c)| j != k && c.iter().any(|n| n == name));
    channels
        .iter()
        .enumerate()
        .map(|(k, c)| {
            c.iter()
                .map(|n| {
                    let merged = if references.contains(n) || !repeats(n, k) {
                        n.clone()
                    } else {
                        format!("{}:{n}", setups[k].0)
                    };
                    (n.clone(), merged)
                })
                .collect()
        })
        .collect()
}

/// A mode's shape at the `references`, in their order (0 where absent).
fn reference_part(m: &ModeRow, references: &[String]) -> Vec<C64> {
    references
        .iter()
        .map(|r| m.shape.iter().find(|(c, ..)| c == r).map_or(C64::new(0.0, 0.0), |(_, re, im)| C64::new(*re, *im)))
        .collect()
}

/// The mode merged from its partners (`partners[k]`: the index of set-up
/// k's mode and its reference MAC), with the first set-up's reference
/// part `rb`.
fn merged_mode(
    setups: &[(String, Vec<ModeRow>)],
    names: &[Vec<(String, String)>],
    references: &[String],
    partners: &[Option<(usize, f64)>],
    rb: &[C64],
) -> MergedMode {
    let found: Vec<(usize, &ModeRow, f64)> =
        partners.iter().enumerate().filter_map(|(k, p)| p.map(|(i, mac)| (k, &setups[k].1[i], mac))).collect();
    let mut shape: Vec<(String, C64)> = Vec::new();
    let mut reference_sum = vec![C64::new(0.0, 0.0); references.len()];
    for (k, m, _) in &found {
        let r = reference_part(m, references);
        // The complex factor alpha minimising |alpha r - rb|: r^H rb / r^H r.
        let rr: f64 = r.iter().map(|x| x.norm_sqr()).sum();
        let alpha =
            if rr > 0.0 { r.iter().zip(rb).map(|(x, y)| x.conj() * y).sum::<C64>() / rr } else { C64::new(1.0, 0.0) };
        for (j, x) in r.iter().enumerate() {
            reference_sum[j] += alpha * x;
        }
        for (original, name) in &names[*k] {
            if references.contains(name) {
                continue;
            }
            if let Some((_, re, im)) = m.shape.iter().find(|(c, ..)| c == original) {
                shape.push((name.clone(), alpha * C64::new(*re, *im)));
            }
        }
    }
    let count = found.len().max(1) as f64;
    let mut all: Vec<(String, C64)> = references.iter().cloned().zip(reference_sum.iter().map(|s| s / count)).collect();
    all.extend(shape);
    let values: Vec<C64> = all.iter().map(|(_, v)| *v).collect();
    let normal = normalised(&values);
    let (f, z): (Vec<f64>, Vec<f64>) = found.iter().map(|(_, m, _)| (m.frequency_hz, m.damping_percent)).unzip();
    let (f_mean, f_sd) = mean_sd(&f);
    let (z_mean, z_sd) = mean_sd(&z);
    MergedMode {
        mode: 0,
        frequency_hz: f_mean,
        frequency_sd_hz: f_sd,
        damping_percent: z_mean,
        damping_sd_percent: z_sd,
        setups: (found.len(), setups.len()),
        reference_mac: found.iter().map(|(_, _, mac)| *mac).fold(1.0, f64::min),
        shape: all.iter().zip(normal).map(|((n, _), v)| (n.clone(), v.re, v.im)).collect(),
    }
}

/// Mean and sample standard deviation (None for fewer than two values).
fn mean_sd(v: &[f64]) -> (f64, Option<f64>) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n.max(1.0);
    let sd = (v.len() > 1).then(|| (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
    (mean, sd)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(f: f64, shape: &[(&str, f64)]) -> ModeRow {
        ModeRow {
            mode: 1,
            frequency_hz: f,
            damping_percent: 1.0,
            frequency_sd_hz: None,
            damping_sd_percent: None,
            estimates: None,
            mpc: 1.0,
            mpd_deg: 0.0,
            contribution: 0.5,
            local_share: 0.5,
            stable_links: 5,
            order: 20,
            shape: shape.iter().map(|(c, v)| (c.to_string(), *v, 0.0)).collect(),
            shape_sd: Vec::new(),
        }
    }

    /// Two close modes and one reference (every MAC 1): each base mode is
    /// its own set-up's, and pairs with the nearest frequency of the other.
    #[test]
    fn close_modes_pair_by_the_nearest_frequency() {
        let a = vec![row(11.24, &[("ref", 1.0), ("x", 0.5)]), row(11.27, &[("ref", 1.0), ("x", -0.5)])];
        let b = vec![row(11.25, &[("ref", 2.0), ("y", 3.0)]), row(11.28, &[("ref", 2.0), ("y", -3.0)])];
        let m = merge(&[("a".into(), a), ("b".into(), b)], &["ref".into()]).unwrap();
        assert_eq!(m.modes.len(), 2);
        assert!((m.modes[0].frequency_hz - 11.245).abs() < 1e-12, "{:?}", m.modes[0]);
        assert!((m.modes[1].frequency_hz - 11.275).abs() < 1e-12, "{:?}", m.modes[1]);
        // Scaled on the reference: y of the first mode is 3 / 2 of the reference.
        let y = m.modes[0].shape.iter().find(|(c, ..)| c == "y").unwrap().1;
        let r = m.modes[0].shape.iter().find(|(c, ..)| c == "ref").unwrap().1;
        assert!((y / r - 1.5).abs() < 1e-12, "{:?}", m.modes[0].shape);
        assert!(m.warnings.iter().any(|w| w.starts_with("one reference channel")), "{:?}", m.warnings);
    }
}
