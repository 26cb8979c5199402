//! The stabilisation diagram and the automatic choice of physical poles.
//!
//! Each pole of order n is compared with the poles of the previous order
//! (Peeters et al. 2004; the criteria of LMS PolyMAX and sdypy-EMA): it is
//! *frequency-stable* when a pole of the previous order lies within
//! `frequency_rel` of its natural frequency, *damping-stable* when that pole's
//! damping ratio is also within `damping_rel`, *shape-stable* when the MAC of
//! their model shapes is at least `mac_min`, and *stable* when all three hold.
//!
//! Automatic choice, reproducible (no random start, no user click): poles are
//! linked order to order into chains, each pole to the nearest pole of the
//! last two orders (distance |d lambda| / |lambda| + (1 - MAC)), one to one and
//! greedily by distance. Two poles of one order never share a chain, so two
//! close modes stay two chains. A chain is a mode when at least
//! `min_stable_links` of its links meet all three criteria; chains that do
//! not overlap in order and agree in frequency are one mode broken by a
//! missing order, and are merged, so no mode is reported twice; chains
//! closer than half their half-power bandwidth are one resonance split in
//! two, and only the one with more stable links is kept. The mode's pole is
//! the chain's stable pole of median frequency.

use crate::ModalError;
use crate::lscf::{OrderPoles, Pole};
use crate::quality::mac;

/// Stability criteria and the rule that makes a chain a mode.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Criteria {
    /// Largest relative change of natural frequency between orders (0.01 = 1 %).
    pub frequency_rel: f64,
    /// Largest relative change of damping ratio between orders (0.05 = 5 %).
    pub damping_rel: f64,
    /// Smallest MAC of the model shapes between orders.
    pub mac_min: f64,
    /// Poles damped more than this are not physical here (fraction of critical).
    pub max_damping_ratio: f64,
    /// Stable links a chain needs to be a mode; None: a fifth of the orders
    /// swept, at least 3.
    pub min_stable_links: Option<usize>,
}

impl Default for Criteria {
    /// 1 % in frequency, 5 % in damping, MAC 0.98: the defaults of PolyMAX's
    /// stabilisation diagram (Peeters et al. 2004), also used by many tools.
    fn default() -> Criteria {
        Criteria {
            frequency_rel: 0.01,
            damping_rel: 0.05,
            mac_min: 0.98,
            max_damping_ratio: 0.2,
            min_stable_links: None,
        }
    }
}

impl Criteria {
    /// The criteria in words, for reports and errors.
    pub fn describe(&self) -> String {
        format!(
            "frequency within {} %, damping within {} %, shape MAC >= {}, damping ratio below {} %",
            self.frequency_rel * 100.0,
            self.damping_rel * 100.0,
            self.mac_min,
            self.max_damping_ratio * 100.0
        )
    }
}

/// How a pole compares with the previous order (the diagram's symbols).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stability {
    /// No pole of the previous order within the frequency criterion.
    New,
    /// Frequency only.
    Frequency,
    /// Frequency and damping.
    FrequencyDamping,
    /// Frequency and shape.
    FrequencyShape,
    /// Frequency, damping and shape.
    Stable,
}

impl Stability {
    /// Short label, as drawn in the diagram's legend.
    pub fn label(self) -> &'static str {
        match self {
            Stability::New => "new",
            Stability::Frequency => "stable frequency",
            Stability::FrequencyDamping => "stable frequency and damping",
            Stability::FrequencyShape => "stable frequency and shape",
            Stability::Stable => "stable",
        }
    }
}

/// One point of the diagram.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DiagramPoint {
    /// The model order.
    pub order: usize,
    /// The pole's natural frequency, Hz.
    pub frequency_hz: f64,
    /// Its damping ratio.
    pub damping_ratio: f64,
    /// Which criteria it meets against the order below.
    pub stability: Stability,
}

/// A chain of poles followed across orders.
#[derive(Debug, Clone, PartialEq)]
struct Chain {
    /// (index into the orders, index into that order's poles).
    members: Vec<(usize, usize)>,
    /// For each member but the first: whether its link met all criteria.
    stable: Vec<bool>,
}

/// The diagram: every pole of every order with its stability.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilisationDiagram {
    /// The poles of every order.
    pub orders: Vec<OrderPoles>,
    /// Every pole as a point of the diagram.
    pub points: Vec<DiagramPoint>,
    /// The criteria the points were judged by.
    pub criteria: Criteria,
    chains: Vec<Chain>,
}

/// A pole chosen as a mode, with what the diagram says of it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SelectedPole {
    /// The pole.
    pub pole: Pole,
    /// The model order the pole was taken from.
    pub order: usize,
    /// Links of its chain that met all criteria.
    pub stable_links: usize,
    /// Spread (standard deviation) of the natural frequency over the chain's
    /// stable poles, Hz.
    pub frequency_spread_hz: f64,
    /// Spread of the damping ratio over the chain's stable poles.
    pub damping_spread: f64,
}

fn physical(p: &Pole, c: &Criteria) -> bool {
    p.damping_ratio > 0.0 && p.damping_ratio < c.max_damping_ratio
}

fn rel(a: f64, b: f64) -> f64 {
    if b == 0.0 { f64::INFINITY } else { ((a - b) / b).abs() }
}

fn compare(p: &Pole, q: &Pole, c: &Criteria) -> Stability {
    if rel(p.frequency_hz, q.frequency_hz) > c.frequency_rel {
        return Stability::New;
    }
    let damp = rel(p.damping_ratio, q.damping_ratio) <= c.damping_rel;
    let shape = p.shape.is_empty() || mac(&p.shape, &q.shape) >= c.mac_min;
    match (damp, shape) {
        (true, true) => Stability::Stable,
        (true, false) => Stability::FrequencyDamping,
        (false, true) => Stability::FrequencyShape,
        (false, false) => Stability::Frequency,
    }
}

/// Builds the diagram of an order sweep; poles that are not physical
/// (damping outside (0, max_damping_ratio)) are dropped first.
pub fn stabilise(mut orders: Vec<OrderPoles>, criteria: Criteria) -> StabilisationDiagram {
    for o in &mut orders {
        o.poles.retain(|p| physical(p, &criteria));
    }
    let mut points = Vec::new();
    for (oi, o) in orders.iter().enumerate() {
        for p in &o.poles {
            let stability = if oi == 0 {
                Stability::New
            } else {
                let prev = &orders[oi - 1].poles;
                prev.iter()
                    .min_by(|a, b| rel(a.frequency_hz, p.frequency_hz).total_cmp(&rel(b.frequency_hz, p.frequency_hz)))
                    .map_or(Stability::New, |q| compare(p, q, &criteria))
            };
            points.push(DiagramPoint {
                order: o.order,
                frequency_hz: p.frequency_hz,
                damping_ratio: p.damping_ratio,
                stability,
            });
        }
    }
    let chains = link(&orders, &criteria);
    StabilisationDiagram { orders, points, criteria, chains }
}

/// Links poles into chains across orders (see the module's doc).
fn link(orders: &[OrderPoles], c: &Criteria) -> Vec<Chain> {
    let mut chains: Vec<Chain> = Vec::new();
    for (oi, o) in orders.iter().enumerate() {
        let mut cands: Vec<(f64, usize, usize)> = Vec::new();
        for (ci, ch) in chains.iter().enumerate() {
            let &(lo, lp) = ch.members.last().expect("chains are never empty");
            if lo + 2 < oi {
                continue;
            }
            let q = &orders[lo].poles[lp];
            for (pi, p) in o.poles.iter().enumerate() {
                // Link only within three times the frequency criterion: a pole
                // farther away is a different mode whatever else agrees.
                if rel(p.frequency_hz, q.frequency_hz) > 3.0 * c.frequency_rel {
                    continue;
                }
                let mac = if p.shape.is_empty() { 1.0 } else { mac(&p.shape, &q.shape) };
                cands.push(((p.lambda - q.lambda).norm() / q.lambda.norm() + (1.0 - mac), ci, pi));
            }
        }
        cands.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut chain_used = vec![false; chains.len()];
        let mut pole_used = vec![false; o.poles.len()];
        for (_, ci, pi) in cands {
            if chain_used[ci] || pole_used[pi] {
                continue;
            }
            chain_used[ci] = true;
            pole_used[pi] = true;
            let &(lo, lp) = chains[ci].members.last().expect("chains are never empty");
            let stable = compare(&o.poles[pi], &orders[lo].poles[lp], c) == Stability::Stable;
            chains[ci].members.push((oi, pi));
            chains[ci].stable.push(stable);
        }
        for (pi, used) in pole_used.iter().enumerate() {
            if !used {
                chains.push(Chain { members: vec![(oi, pi)], stable: Vec::new() });
            }
        }
    }
    chains
}

impl StabilisationDiagram {
    /// The rule's threshold: stable links a chain needs to be a mode.
    pub fn min_stable_links(&self) -> usize {
        self.criteria.min_stable_links.unwrap_or_else(|| (self.orders.len() / 5).max(3))
    }

    pub(crate) fn pole(&self, m: (usize, usize)) -> &Pole {
        &self.orders[m.0].poles[m.1]
    }

    /// Members of a chain that end a stable link (with the chain's first
    /// member when its first link is stable).
    fn stable_members(&self, ch: &Chain) -> Vec<(usize, usize)> {
        let mut v = Vec::new();
        for (k, s) in ch.stable.iter().enumerate() {
            if *s {
                if k == 0 || !ch.stable[k - 1] {
                    v.push(ch.members[k]);
                }
                v.push(ch.members[k + 1]);
            }
        }
        v
    }
}

/// Chooses the modes: every chain with enough stable links (or the `count`
/// with the most), one pole each, ascending in frequency. Fails when no chain
/// qualifies.
pub fn select(
    diagram: &StabilisationDiagram,
    band_hz: (f64, f64),
    count: Option<usize>,
) -> Result<Vec<SelectedPole>, ModalError> {
    let need = diagram.min_stable_links();
    let mut modes: Vec<(Vec<(usize, usize)>, usize)> = diagram
        .chains
        .iter()
        .map(|ch| (diagram.stable_members(ch), ch.stable.iter().filter(|s| **s).count()))
        .filter(|(_, n)| *n >= need)
        .collect();
    // Chains broken by a missing order: disjoint in orders, same frequency.
    modes.sort_by(|a, b| a.0[0].0.cmp(&b.0[0].0).then(a.0[0].1.cmp(&b.0[0].1)));
    let mut merged: Vec<(Vec<(usize, usize)>, usize)> = Vec::new();
    'next: for (members, n) in modes {
        let f = median_frequency(diagram, &members);
        for m in merged.iter_mut() {
            let disjoint =
                m.0.last().expect("non-empty").0 < members[0].0 || members.last().expect("non-empty").0 < m.0[0].0;
            if disjoint && rel(f, median_frequency(diagram, &m.0)) <= diagram.criteria.frequency_rel {
                m.0.extend(members);
                m.0.sort();
                m.1 += n;
                continue 'next;
            }
        }
        merged.push((members, n));
    }
    if merged.is_empty() {
        let max_order = diagram.orders.last().map_or(0, |o| o.order);
        return Err(ModalError::NoStablePole {
            lo_hz: band_hz.0,
            hi_hz: band_hz.1,
            max_order,
            criteria: format!("{}, at least {need} stable links", diagram.criteria.describe()),
        });
    }
    // Two chains closer than half their mean half-power bandwidth
    // (|f1 - f2| < (zeta1 f1 + zeta2 f2) / 2) are one resonance split in two,
    // as a test whose frequency wanders from hit to hit gives in the averaged
    // FRF: keep the chain with more stable links.
    merged.sort_by(|a, b| {
        b.1.cmp(&a.1).then(median_frequency(diagram, &a.0).total_cmp(&median_frequency(diagram, &b.0)))
    });
    let mut kept: Vec<(Vec<(usize, usize)>, usize)> = Vec::new();
    for m in merged {
        let p = median_pole(diagram, &m.0);
        let split = kept.iter().any(|k| one_resonance(p, median_pole(diagram, &k.0)));
        if !split {
            kept.push(m);
        }
    }
    let mut merged = kept;
    if let Some(c) = count {
        merged.truncate(c);
    }
    let mut out: Vec<SelectedPole> =
        merged.into_iter().map(|(members, n)| selected_pole(diagram, &members, n)).collect();
    out.sort_by(|a, b| a.pole.frequency_hz.total_cmp(&b.pole.frequency_hz));
    Ok(out)
}

/// Two poles closer than half their mean half-power bandwidth,
/// |f1 - f2| < (zeta1 f1 + zeta2 f2) / 2: one resonance split in two.
pub(crate) fn one_resonance(p: &Pole, q: &Pole) -> bool {
    (p.frequency_hz - q.frequency_hz).abs()
        < 0.5 * (p.damping_ratio * p.frequency_hz + q.damping_ratio * q.frequency_hz)
}

/// A mode from its poles `members` (order index, pole index) with `links`
/// counted for it: the pole of median frequency, its order, and the
/// members' spreads of frequency and damping.
pub(crate) fn selected_pole(d: &StabilisationDiagram, members: &[(usize, usize)], links: usize) -> SelectedPole {
    let mid = median_member(d, members);
    let fs: Vec<f64> = members.iter().map(|m| d.pole(*m).frequency_hz).collect();
    let zs: Vec<f64> = members.iter().map(|m| d.pole(*m).damping_ratio).collect();
    SelectedPole {
        pole: d.pole(mid).clone(),
        order: d.orders[mid.0].order,
        stable_links: links,
        frequency_spread_hz: sd(&fs),
        damping_spread: sd(&zs),
    }
}

/// The member whose pole has the median natural frequency (ties by index).
pub(crate) fn median_member(d: &StabilisationDiagram, members: &[(usize, usize)]) -> (usize, usize) {
    let mut by_f = members.to_vec();
    by_f.sort_by(|a, b| d.pole(*a).frequency_hz.total_cmp(&d.pole(*b).frequency_hz).then(a.cmp(b)));
    by_f[by_f.len() / 2]
}

fn median_pole<'a>(d: &'a StabilisationDiagram, members: &[(usize, usize)]) -> &'a Pole {
    d.pole(median_member(d, members))
}

fn median_frequency(d: &StabilisationDiagram, members: &[(usize, usize)]) -> f64 {
    median_pole(d, members).frequency_hz
}

/// Sample standard deviation; 0 for fewer than two values.
fn sd(v: &[f64]) -> f64 {
    if v.len() < 2 { 0.0 } else { crate::stats::mean_std(v).1 }
}
