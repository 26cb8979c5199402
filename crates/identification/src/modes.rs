//! The whole parametric identification of an FRF set: LSCF over the orders,
//! the stabilisation diagram, the automatic choice of poles, LSFD residues,
//! and the quality of every mode.

use crate::lscf::{LscfOptions, Pole, lscf};
use crate::lsfd::{LsfdFit, lsfd};
use crate::quality::{mpc, mpd_deg, normalised};
use crate::stabilisation::{Criteria, SelectedPole, StabilisationDiagram, select, stabilise};
use crate::{C64, FrfSet, ModalError};

/// What to identify, and how.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, Default)]
pub struct ModalOptions {
    /// The band, Hz; None: every line above 0 Hz.
    pub band_hz: Option<(f64, f64)>,
    /// Highest model order swept; None: a thirtieth of the band's lines,
    /// from 60 to 120 (a longer record resolves more lines, and its noise
    /// needs more poles beside the physical ones), fewer per reference for
    /// several (each order then carries Ni poles), capped to what the band's
    /// lines determine.
    pub max_order: Option<usize>,
    /// How many modes; None: every chain that meets the criteria.
    pub modes: Option<usize>,
    /// The stabilisation criteria a pole must meet between orders.
    pub criteria: Criteria,
    /// Time constant of an exponential window applied to the responses and
    /// the force, s; its added decay rate 1/tau is taken off every pole.
    pub exponential_window_tau_s: Option<f64>,
}

/// One identified mode.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Mode {
    /// Natural frequency, Hz (after the exponential window's correction).
    pub frequency_hz: f64,
    /// Damping ratio, fraction of critical (after the correction).
    pub damping_ratio: f64,
    /// The pole as fitted to the (windowed) FRFs, rad/s.
    #[serde(serialize_with = "crate::ser::complex")]
    pub fitted_pole: C64,
    /// Model order the pole was taken from.
    pub order: usize,
    /// Stable links of its chain across orders.
    pub stable_links: usize,
    /// Spread of the frequency over the chain's stable poles, Hz.
    pub frequency_spread_hz: f64,
    /// Spread of the damping ratio over them.
    pub damping_spread: f64,
    /// Mode shape over the outputs, from the residues of the reference that
    /// excites the mode most, rotated and scaled to a unit real largest
    /// component.
    #[serde(serialize_with = "crate::ser::complex_vec")]
    pub shape: Vec<C64>,
    /// Receptance residue per FRF (the order of `FrfSet::frf_pairs`).
    #[serde(serialize_with = "crate::ser::complex_vec")]
    pub residues: Vec<C64>,
    /// Modal phase collinearity of the shape, 0-1 (1 for a normal mode).
    pub mpc: f64,
    /// Mean phase deviation of the shape, degrees (0 for a normal mode).
    pub mpd_deg: f64,
    /// Share of the synthesized FRFs' energy that this mode carries.
    pub contribution: f64,
    /// Share of the synthesis near the mode's own resonance that it carries
    /// (`LsfdFit::local_share`).
    pub local_share: f64,
}

/// Counts of the estimator's work, reported like a solver's statistics.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct EstimatorStats {
    /// Frequency lines fitted.
    pub lines: usize,
    /// FRFs fitted.
    pub frfs: usize,
    /// References (inputs).
    pub references: usize,
    /// Model orders swept.
    pub orders: usize,
    /// The highest order, after capping to what the lines determine.
    pub max_order: usize,
    /// Physical poles over all orders.
    pub poles: usize,
    /// Of those, the fully stable ones.
    pub stable_poles: usize,
    /// Stable links a chain needed to be a mode.
    pub min_stable_links: usize,
    /// Relative rms synthesis error over all FRFs and the band.
    pub synthesis_error: f64,
    /// The time-domain realisation's first singular values over the
    /// largest (ERA, SSI-cov; empty for LSCF): where they drop tells the
    /// order the data carry.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub singular_values: Vec<f64>,
}

/// How many of the realisation's singular values the statistics keep.
pub const SHOWN_SINGULAR_VALUES: usize = 12;

/// The identified modal model.
#[derive(Debug, Clone)]
pub struct ModalModel {
    /// The band fitted, Hz.
    pub band_hz: (f64, f64),
    /// The modes, in frequency order.
    pub modes: Vec<Mode>,
    /// Stable poles fitted but not reported as modes ([`MIN_LOCAL_SHARE`]).
    pub computational_poles: Vec<Mode>,
    /// The stabilisation diagram.
    pub diagram: StabilisationDiagram,
    /// The LSFD of every mode and computational pole, in frequency order
    /// (its per-pole vectors are indexed in that joint order).
    pub fit: LsfdFit,
    /// The FRFs' names, in the order of the residues.
    pub frf_names: Vec<String>,
    /// The estimator's statistics.
    pub stats: EstimatorStats,
    /// Things the user should know (a mode whose damping the window's
    /// correction made negative, fewer modes than asked).
    pub warnings: Vec<String>,
}

/// The default band: every line above 0 Hz.
pub fn full_band(set: &FrfSet) -> (f64, f64) {
    let lo = set.freq_hz.iter().copied().find(|f| *f > 0.0).unwrap_or(0.0);
    (lo, set.freq_hz.last().copied().unwrap_or(0.0))
}

/// LSCF, stabilisation, selection and LSFD on `set`.
///
/// ```
/// // A known two-mode system at three points, its accelerances on 0.5 Hz
/// // lines: the identified modes are its own.
/// let sys = identification::known_systems::KnownSystem::beam_like(&[(12.0, 0.01), (31.0, 0.008)], 3);
/// let freq: Vec<f64> = (1..=120).map(|k| 0.5 * k as f64).collect();
/// let set = sys.frf_set(&freq, identification::FrfKind::Accelerance);
/// let model = identification::modes_from_frfs(&set, &identification::ModalOptions::default()).unwrap();
/// assert_eq!(model.modes.len(), 2);
/// assert!((model.modes[0].frequency_hz - 12.0).abs() < 1e-3);
/// assert!((model.modes[1].damping_ratio - 0.008).abs() < 1e-4);
/// ```
pub fn modes_from_frfs(set: &FrfSet, opts: &ModalOptions) -> Result<ModalModel, ModalError> {
    set.validate()?;
    let band = opts.band_hz.unwrap_or_else(|| full_band(set));
    let max_order = max_order(set, band, opts)?;
    let ni = set.references.len();
    let mut lo = LscfOptions::new(band, max_order);
    if ni > 1 {
        lo.min_order = 1;
        lo.order_step = 1;
    }
    let orders = lscf(set, &lo)?;
    let diagram = stabilise(orders, opts.criteria);
    let selected = select(&diagram, band, opts.modes)?;
    let poles: Vec<C64> = selected.iter().map(|s| s.pole.lambda).collect();
    let fit = lsfd(set, &poles, band)?;
    let mut warnings = Vec::new();
    let modes = modes_of(set, &selected, &fit, opts, &mut warnings);
    let (modes, computational_poles) =
        if opts.modes.is_none() { split_weak(modes, &mut warnings) } else { (modes, Vec::new()) };
    if let Some(n) = opts.modes
        && modes.len() < n
    {
        warnings.push(format!("{n} modes asked for, {} met the stability criteria", modes.len()));
    }
    let stats = estimator_stats(set, band, max_order, &diagram, &fit);
    Ok(ModalModel {
        band_hz: band,
        modes,
        computational_poles,
        diagram,
        fit,
        frf_names: set.frf_names(),
        stats,
        warnings,
    })
}

/// The highest model order: the one asked for, or one from the band's
/// line count, within what the lines can determine.
fn max_order(set: &FrfSet, band: (f64, f64), opts: &ModalOptions) -> Result<usize, ModalError> {
    let lines = set.band_lines(band).len();
    let ni = set.references.len();
    let no = set.outputs.len();
    let cap = crate::lscf::max_order_for(lines, no, ni);
    let wanted = opts.max_order.unwrap_or_else(|| (lines / 30).clamp(60, 120) / ni).max(if opts.max_order.is_some() {
        0
    } else {
        12
    });
    let max_order = wanted.min(cap);
    if max_order < 2 {
        return Err(ModalError::BandTooNarrow {
            lo_hz: band.0,
            hi_hz: band.1,
            lines,
            order: wanted,
            needed: crate::lscf::lines_needed(2, no, ni),
        });
    }
    Ok(max_order)
}

/// The selected chains as modes: each corrected for the exponential
/// window's added damping, its shape from the reference whose residues are
/// largest, with MPC, MPD and its shares of the synthesis.
fn modes_of(
    set: &FrfSet,
    selected: &[SelectedPole],
    fit: &LsfdFit,
    opts: &ModalOptions,
    warnings: &mut Vec<String>,
) -> Vec<Mode> {
    let ni = set.references.len();
    let pairs: Vec<(usize, usize)> = set.frf_pairs().collect();
    let added = opts.exponential_window_tau_s.map_or(0.0, |tau| 1.0 / tau);
    let mut modes = Vec::new();
    for (r, s) in selected.iter().enumerate() {
        let residues: Vec<C64> = fit.residues.iter().map(|v| v[r]).collect();
        // The reference whose column of residues is largest drives the shape.
        let best_ref = (0..ni)
            .max_by(|a, b| {
                let na: f64 = pairs.iter().zip(&residues).filter(|((_, i), _)| i == a).map(|(_, v)| v.norm_sqr()).sum();
                let nb: f64 = pairs.iter().zip(&residues).filter(|((_, i), _)| i == b).map(|(_, v)| v.norm_sqr()).sum();
                na.total_cmp(&nb)
            })
            .unwrap_or(0);
        let raw: Vec<C64> = pairs.iter().zip(&residues).filter(|((_, i), _)| *i == best_ref).map(|(_, v)| *v).collect();
        let corrected = Pole::from_lambda(s.pole.lambda + C64::new(added, 0.0));
        if added > 0.0 && corrected.damping_ratio <= 0.0 {
            warnings.push(format!(
                "mode at {:.4} Hz: the exponential window's added damping ({:.4} %) exceeds the fitted damping ({:.4} %); its damping is not determined by this record",
                s.pole.frequency_hz,
                100.0 * added / s.pole.lambda.norm(),
                100.0 * s.pole.damping_ratio
            ));
        }
        modes.push(Mode {
            frequency_hz: corrected.frequency_hz,
            damping_ratio: corrected.damping_ratio,
            fitted_pole: s.pole.lambda,
            order: s.order,
            stable_links: s.stable_links,
            frequency_spread_hz: s.frequency_spread_hz,
            damping_spread: s.damping_spread,
            mpc: mpc(&raw),
            mpd_deg: mpd_deg(&raw),
            shape: normalised(&raw),
            residues,
            contribution: fit.contribution[r],
            local_share: fit.local_share[r],
        });
    }
    modes
}

/// The estimator's statistics: sizes, orders, poles and the synthesis error.
fn estimator_stats(
    set: &FrfSet,
    band: (f64, f64),
    max_order: usize,
    diagram: &StabilisationDiagram,
    fit: &LsfdFit,
) -> EstimatorStats {
    let pairs: Vec<(usize, usize)> = set.frf_pairs().collect();
    let (lines, ni) = (set.band_lines(band).len(), set.references.len());
    let (num, den) = fit.synthesis.iter().zip(&pairs).fold((0.0, 0.0), |(n, d), (syn, &(o, i))| {
        let h = &set.h[o][i];
        let e: f64 = fit.lines.iter().zip(syn).map(|(&l, v)| (h[l] - v).norm_sqr()).sum();
        let t: f64 = fit.lines.iter().map(|&l| h[l].norm_sqr()).sum();
        (n + e, d + t)
    });
    EstimatorStats {
        lines,
        frfs: pairs.len(),
        references: ni,
        orders: diagram.orders.len(),
        max_order,
        poles: diagram.points.len(),
        stable_poles: diagram.points.iter().filter(|p| p.stability == crate::Stability::Stable).count(),
        min_stable_links: diagram.min_stable_links(),
        synthesis_error: if den > 0.0 { (num / den).sqrt() } else { 0.0 },
        singular_values: Vec::new(),
    }
}

/// A stable chain whose mode carries less than this share of the synthesis
/// within three half-power bandwidths of its own frequency, in every FRF,
/// is not a mode the data show. On known systems with noise the modes carry
/// over 0.9 and the chains fitted to noise under 0.001 (the test
/// `poles_fitted_to_noise_are_not_reported_as_modes`); a mode a tenth as
/// strong as its neighbours, near a node, still carries most of its own
/// resonance in the FRF where it is seen best. On the real impact set of
/// data/measured the shares spread from 0.003 to 1.3 with no clean gap: the
/// poles between 0.04 and 0.2 are marginal either way, and their MPC and
/// spread between hits say more. 0.1 is a tenth: a pole that changes the
/// synthesis at its own resonance by less than a tenth is not reported.
pub const MIN_LOCAL_SHARE: f64 = 0.10;

/// With the automatic choice, the modes that carry under
/// [`MIN_LOCAL_SHARE`] near their own frequency are moved out of `modes`
/// (they stay in the LSFD fit, as the computational poles of PolyMAX do,
/// where they model what lies beside the modes: a stronger neighbour's
/// shape, out-of-band modes, the anti-aliasing filter), with a warning that
/// names them. Nothing moves when every mode is weak: then the shares tell
/// the user.
fn split_weak(modes: Vec<Mode>, warnings: &mut Vec<String>) -> (Vec<Mode>, Vec<Mode>) {
    let weak = modes.iter().filter(|m| m.local_share < MIN_LOCAL_SHARE).count();
    if weak == 0 || weak == modes.len() {
        return (modes, Vec::new());
    }
    let (kept, moved): (Vec<Mode>, Vec<Mode>) = modes.into_iter().partition(|m| m.local_share >= MIN_LOCAL_SHARE);
    let named: Vec<String> = moved.iter().map(|m| format!("{:.2} Hz ({:.3})", m.frequency_hz, m.local_share)).collect();
    warnings.push(format!(
        "{} stable pole(s) kept in the fit as computational poles, not reported as modes: each carries under {:.0} % of the synthesis near its own frequency ({}); `--modes N` reports the N strongest chains instead",
        moved.len(),
        100.0 * MIN_LOCAL_SHARE,
        named.join(", ")
    ));
    (kept, moved)
}

/// For each mode, the pole of `set` nearest to it at the mode's own order
/// (within three times the frequency criterion), after the same window
/// correction: the per-hit (or per-file) estimates behind a spread. None
/// where no pole of that order is near.
pub fn track(
    set: &FrfSet,
    modes: &[Mode],
    band_hz: (f64, f64),
    criteria: &Criteria,
    exponential_window_tau_s: Option<f64>,
) -> Result<Vec<Option<(f64, f64)>>, ModalError> {
    let mut orders: Vec<usize> = modes.iter().map(|m| m.order).collect();
    orders.sort_unstable();
    orders.dedup();
    let added = exponential_window_tau_s.map_or(0.0, |tau| 1.0 / tau);
    let mut found: Vec<(usize, Vec<Pole>)> = Vec::new();
    for &n in &orders {
        let opts = LscfOptions { band_hz, max_order: n, min_order: n, order_step: 1 };
        let poles = lscf(set, &opts)?.into_iter().next().map(|o| o.poles).unwrap_or_default();
        found.push((n, poles));
    }
    Ok(modes
        .iter()
        .map(|m| {
            let poles = &found.iter().find(|(n, _)| *n == m.order)?.1;
            let target = Pole::from_lambda(m.fitted_pole);
            let p = poles
                .iter()
                .filter(|p| p.damping_ratio > 0.0 && p.damping_ratio < criteria.max_damping_ratio)
                .min_by(|a, b| (a.lambda - m.fitted_pole).norm().total_cmp(&(b.lambda - m.fitted_pole).norm()))?;
            if ((p.frequency_hz - target.frequency_hz) / target.frequency_hz).abs() > 3.0 * criteria.frequency_rel {
                return None;
            }
            let c = Pole::from_lambda(p.lambda + C64::new(added, 0.0));
            Some((c.frequency_hz, c.damping_ratio))
        })
        .collect())
}
