//! Automatic choice of the physical poles by clustering the stabilisation
//! diagram, with no threshold for the user to set: after the multi-stage
//! scheme of Neu, Janser, Khatibi & Orifici 2017 ("Fully automated operational
//! modal analysis using multi-stage clustering", MSSP 84) on the distance
//! of Magalhães, Cunha & Caetano 2009 ("Online automatic identification of
//! the modal parameters of a long span arch bridge", MSSP 23).
//!
//! 1. **Stable poles.** Only the diagram's stable poles go on (frequency,
//!    damping and shape within the criteria of the order below, as
//!    Magalhães et al. and pyOMA2's clustering take them).
//! 2. **Modes.** Average-linkage hierarchical clustering (the `kodama`
//!    crate, Müllner 2011) of those poles on
//!    d = |lambda_i - lambda_j| / max(|lambda_i|, |lambda_j|) + 1 - MAC_ij,
//!    cut where the stability criteria stop calling two poles one mode
//!    ([`link_distance`]). Two poles of one order are never one mode, so
//!    two clusters that share an order never merge (what keeps two close
//!    modes apart when one channel's shapes cannot).
//! 3. **Which clusters are modes.** One pole per order is kept (the
//!    nearest the cluster's median frequency); a cluster is a mode when it
//!    spans as many orders as the chain selector asks stable links of a
//!    chain (a fifth of the orders swept, at least 3:
//!    [`StabilisationDiagram::min_stable_links`]). The mode's pole is the
//!    member of median frequency, as the chain selector takes. Two
//!    clusters of one shape closer than half their half-power bandwidth
//!    are one resonance whose poles wandered, and the larger is kept (the
//!    chain selector's rule).
//!
//! The chain selector of [`crate::stabilisation`] stays as a reading
//! ([`Selector::Chains`]).

use crate::ModalError;
use crate::lscf::Pole;
use crate::quality::mac;
use crate::stabilisation::{
    Criteria, SelectedPole, StabilisationDiagram, Stability, median_member, one_resonance, selected_pole,
};

/// How the modes are chosen from the diagram.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Selector {
    /// Clusters of consistent poles (this module).
    #[default]
    Clusters,
    /// Chains linked order to order with a count of stable links
    /// ([`crate::stabilisation::select`]).
    Chains,
}

/// The dendrogram's cut: the largest distance two poles of one mode may
/// have by the stability criteria themselves, frequency_rel + (1 - mac_min)
/// (|d lambda| / |lambda| is the relative change of frequency for light
/// damping): 0.03 at the defaults (1 %, MAC 0.98), beside the 0.02 that
/// Magalhães et al. set by hand. Measured on the real sets: a cut at the
/// 95th percentile of the stable poles' own steps to the order below
/// (0.0016 on the shake-table frame's third floor) split its first mode
/// into clusters of 2-4 poles and lost it.
pub fn link_distance(c: &Criteria) -> f64 {
    c.frequency_rel + (1.0 - c.mac_min)
}

/// The distance of two poles of one order, which are never one mode.
const SAME_ORDER: f64 = 1e6;

/// The fewest poles the clustering needs.
const MIN_CLUSTER: usize = 3;

/// Magalhães's distance of two poles.
fn distance(p: &Pole, q: &Pole) -> f64 {
    let m = if p.shape.is_empty() || q.shape.is_empty() { 1.0 } else { mac(&p.shape, &q.shape) };
    (p.lambda - q.lambda).norm() / p.lambda.norm().max(q.lambda.norm()) + (1.0 - m)
}

/// The modes by clustering (see the module's doc): every cluster that
/// spans enough orders (or the `count` largest), one pole each, ascending in frequency. Fails
/// when no cluster qualifies.
///
/// Over a screen: the three stages of the module's doc in order, sharing the list of consistent poles.
pub fn select_by_clusters(
    diagram: &StabilisationDiagram,
    band_hz: (f64, f64),
    count: Option<usize>,
) -> Result<Vec<SelectedPole>, ModalError> {
    let no_mode = |why: &str| ModalError::NoStablePole {
        lo_hz: band_hz.0,
        hi_hz: band_hz.1,
        max_order: diagram.orders.last().map_or(0, |o| o.order),
        criteria: format!("clusters of the stabilisation diagram's poles: {why}"),
    };
    let pole = |m: (usize, usize)| &diagram.orders[m.0].poles[m.1];
    // Stage 1: the diagram's stable poles (the points run order by order,
    // pole by pole, as the orders do).
    let mut members = Vec::new();
    let mut point = diagram.points.iter();
    for (oi, o) in diagram.orders.iter().enumerate() {
        for pi in 0..o.poles.len() {
            let stable = point.next().is_some_and(|d| d.stability == Stability::Stable);
            if stable && oi > 0 {
                members.push((oi, pi));
            }
        }
    }
    if members.len() < MIN_CLUSTER {
        return Err(no_mode("fewer than 3 stable poles"));
    }
    // Stage 2: average linkage, cut where the criteria stop calling two
    // poles one mode.
    let cut = link_distance(&diagram.criteria);
    let n = members.len();
    let mut condensed = Vec::with_capacity(n * (n - 1) / 2);
    for i in 0..n {
        for j in i + 1..n {
            // Two poles of one order are two modes: a distance no average
            // over up to a million pairs brings under the cut keeps any
            // two clusters that share an order apart.
            condensed.push(if members[i].0 == members[j].0 {
                SAME_ORDER
            } else {
                distance(pole(members[i]), pole(members[j]))
            });
        }
    }
    let dendrogram = kodama::linkage(&mut condensed, n, kodama::Method::Average);

    let mut parent: Vec<usize> = (0..2 * n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for (s, step) in dendrogram.steps().iter().enumerate() {
        if step.dissimilarity > cut {
            break;
        }
        let (a, b) = (root(&mut parent, step.cluster1), root(&mut parent, step.cluster2));
        parent[a] = n + s;
        parent[b] = n + s;
    }
    let mut groups: std::collections::BTreeMap<usize, Vec<(usize, usize)>> = std::collections::BTreeMap::new();
    for (i, &m) in members.iter().enumerate() {
        groups.entry(root(&mut parent, i)).or_default().push(m);
    }
    // One pole per order: the nearest the cluster's median frequency.
    let clusters: Vec<Vec<(usize, usize)>> = groups
        .into_values()
        .map(|g| {
            let mut fs: Vec<f64> = g.iter().map(|&m| pole(m).frequency_hz).collect();
            fs.sort_by(f64::total_cmp);
            let mid = fs[fs.len() / 2];
            let mut by_order: std::collections::BTreeMap<usize, (usize, usize)> = std::collections::BTreeMap::new();
            for m in g {
                let e = by_order.entry(m.0).or_insert(m);
                if (pole(m).frequency_hz - mid).abs() < (pole(*e).frequency_hz - mid).abs() {
                    *e = m;
                }
            }
            by_order.into_values().collect()
        })
        .collect();
    // Stage 3: clusters that span enough orders.
    let need = diagram.min_stable_links();
    let mut modes: Vec<Vec<(usize, usize)>> = clusters.into_iter().filter(|c| c.len() >= need).collect();
    if modes.is_empty() {
        return Err(no_mode(&format!("no cluster spans {need} orders")));
    }
    modes.sort_by(|a, b| b.len().cmp(&a.len()).then(a[0].cmp(&b[0])));
    // One resonance split in two (its poles wandering over the orders
    // farther than one step): clusters of one shape (MAC at least the
    // criterion's) closer than half their mean half-power bandwidth, as the
    // chain selector judges chains; the larger is kept.
    let mut kept_modes: Vec<Vec<(usize, usize)>> = Vec::new();
    for c in modes {
        let p = pole(median_member(diagram, &c));
        let split = kept_modes.iter().any(|k| {
            let q = pole(median_member(diagram, k));
            let same_shape = p.shape.is_empty() || mac(&p.shape, &q.shape) >= diagram.criteria.mac_min;
            same_shape && one_resonance(p, q)
        });
        if !split {
            kept_modes.push(c);
        }
    }
    let mut modes = kept_modes;
    if let Some(c) = count {
        modes.truncate(c);
    }
    let mut out: Vec<SelectedPole> = modes.iter().map(|c| selected_pole(diagram, c, c.len())).collect();
    out.sort_by(|a, b| a.pole.frequency_hz.total_cmp(&b.pole.frequency_hz));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::known_systems::{Noise, ambient};
    use crate::realisation::{covariance_hankel, realise};
    use crate::stabilisation::stabilise;

    const MODES: [(f64, f64); 3] = [(5.0, 0.005), (5.04, 0.005), (12.0, 0.015)];
    /// Two modes 0.8 % apart, closer than one half-power bandwidth (0.05 Hz
    /// at 0.5 % damping), with shapes of MAC 0.5, and a third, in 1 %
    /// sensor noise.
    fn close_modes_diagram(seed: u64) -> StabilisationDiagram {
        let modes = MODES;
        let shapes = vec![vec![1.0, 0.9, 0.5], vec![0.8, 0.3, -0.4], vec![0.3, 0.6, -1.0], vec![-0.5, -0.2, 0.9]];
        let mut y = ambient(&modes, &shapes, 50.0, 40_000, seed);
        let mut noise = Noise::new(seed + 100);
        for c in &mut y {
            for v in c.iter_mut() {
                *v += 0.01 * noise.normal();
            }
        }
        let h = covariance_hankel(&y, &[0, 1, 2, 3], 20).unwrap();
        let orders: Vec<usize> = (1..=20).map(|k| 2 * k).collect();
        let r = realise(&h, 1.0 / 50.0, &orders, (0.5, 20.0)).unwrap();
        stabilise(r.orders, Criteria { max_damping_ratio: 0.1, ..Criteria::default() })
    }

    #[test]
    fn close_modes_are_two_clusters_and_every_mode_is_found() {
        for seed in [1, 2, 3] {
            let d = close_modes_diagram(seed);
            let found = select_by_clusters(&d, (0.5, 20.0), None).unwrap();
            let f: Vec<f64> = found.iter().map(|p| p.pole.frequency_hz).collect();
            // 800 s of data, 4,000 periods of the lowest mode: frequency
            // within 0.5 % (under the pair's spacing of 0.8 %, so each is
            // found as itself), damping within 30 % (three standard deviations: the
            // uncertainty tests' known case scatters by 4.5 % at
            // zeta f T = 95, the relative deviation growing as
            // 1 / sqrt(zeta f T); here zeta f T = 20, so about 10 %), and
            // nothing else.
            for (ft, zt) in MODES {
                let p = found
                    .iter()
                    .min_by(|a, b| (a.pole.frequency_hz - ft).abs().total_cmp(&(b.pole.frequency_hz - ft).abs()))
                    .unwrap();
                assert!((p.pole.frequency_hz / ft - 1.0).abs() < 0.005, "seed {seed}: {ft} Hz in {f:?}");
                assert!((p.pole.damping_ratio / zt - 1.0).abs() < 0.3, "seed {seed}: {p:?}");
            }
            // The pair is two modes, not one cluster and not one split.
            assert_eq!(f.iter().filter(|x| (**x - 5.02).abs() < 0.1).count(), 2, "seed {seed}: {f:?}");
        }
    }
}
