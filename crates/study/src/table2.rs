//! The paper's parametric study (Table 2, Section 5.2) as the project
//! reproduces it: every record component, as recorded and with each
//! candidate time-step reduction, on the fixed base and on each design
//! under both damping readings; the 162 cells of any combination of the
//! readings the paper leaves open, their score against the published
//! cells, and the list of every combination scored.

use std::collections::BTreeMap;

use bearing::BearingParams;
use dynamics::building::Discretisation;
use dynamics::{Structure, Tolerances};
use frame::IsolatedDamping;
use params::building::kebab;
use params::study::{ShearReading, StudyFile, StudyReadings, UbDivisor};

use crate::{Job, Peaks, StudyError, ratio_row, run_all};

/// Every divisor of u_b the report scores.
pub const UB_DIVISORS: [UbDivisor; 7] = [
    UbDivisor::FixedTopFloorDisplacement,
    UbDivisor::FixedFirstFloorDisplacement,
    UbDivisor::PeakGroundDisplacement,
    UbDivisor::AbsoluteOverPeakGroundDisplacement,
    UbDivisor::PeakGroundDisplacementAsRecorded,
    UbDivisor::AbsoluteOverPeakGroundDisplacementAsRecorded,
    UbDivisor::Centimetres,
];

/// A ground-motion variant: record entry, component (0-based), compression.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Variant {
    /// The record entry of the study file.
    pub record: usize,
    /// The component, 0-based.
    pub component: usize,
    /// The time-step reduction.
    pub factor: f64,
}

/// Every run of the study: the variants, the fixed-base peaks and the
/// isolated peaks of every design and damping reading.
#[derive(Clone)]
pub struct Results {
    /// The ground motions, in the order of the runs.
    pub variants: Vec<Variant>,
    /// Fixed-base peaks per variant.
    pub fixed: Vec<Peaks>,
    /// Indexed `[design][damping reading][variant]`.
    pub isolated: Vec<Vec<Vec<Peaks>>>,
    /// Peak ground displacement per variant (from its fixed-base run), m.
    pub pgd_m: Vec<f64>,
    /// The damping readings run, in the order of `isolated`.
    pub dampings: Vec<IsolatedDamping>,
}

/// Runs the whole study: each record component of `records` (per record
/// entry, per component) as recorded and reduced by each of
/// `compression_candidates`, on the fixed base and on each design under both
/// damping readings, in parallel (results in input order).
pub fn compute(
    building: &model::Building,
    designs: &[BearingParams],
    records: &[Vec<motion::Record>],
    compression_candidates: &[f64],
    tol: &Tolerances,
) -> Result<Results, StudyError> {
    let mut variants = Vec::new();
    for (ri, comps) in records.iter().enumerate() {
        for ci in 0..comps.len() {
            variants.push(Variant { record: ri, component: ci, factor: 1.0 });
            for f in compression_candidates {
                if *f != 1.0 {
                    variants.push(Variant { record: ri, component: ci, factor: *f });
                }
            }
        }
    }
    let disc = Discretisation::Levels;
    let fixed_s = building.fixed(disc)?;
    let dampings = vec![IsolatedDamping::SuperstructureRelative, IsolatedDamping::RayleighWhole];
    let iso_s: Vec<Vec<Structure>> = designs
        .iter()
        .map(|b| dampings.iter().map(|d| building.on_bearings(*b, *d, disc)).collect::<Result<Vec<_>, _>>())
        .collect::<Result<_, _>>()?;
    let recs: Vec<&motion::Record> = variants.iter().map(|v| &records[v.record][v.component]).collect();
    let mut jobs = Vec::new();
    for (v, rec) in variants.iter().zip(&recs) {
        jobs.push(Job { structure: &fixed_s, dt_s: rec.dt_s / v.factor, accel_m_s2: &rec.accel_m_s2 });
    }
    for per_design in &iso_s {
        for s in per_design {
            for (v, rec) in variants.iter().zip(&recs) {
                jobs.push(Job { structure: s, dt_s: rec.dt_s / v.factor, accel_m_s2: &rec.accel_m_s2 });
            }
        }
    }
    let mut results = run_all(&jobs, tol).into_iter();
    let nv = variants.len();
    let mut take = |n: usize| -> Result<Vec<Peaks>, StudyError> {
        (0..n)
            .map(|_| {
                results.next().expect("one result per job").map_err(|e| StudyError::Run {
                    record: "a Table 2 record".into(),
                    design: "a Table 2 design".into(),
                    reason: e.to_string(),
                })
            })
            .collect()
    };
    let fixed = take(nv)?;
    let mut isolated = Vec::new();
    for _ in designs {
        let mut per = Vec::new();
        for _ in &dampings {
            per.push(take(nv)?);
        }
        isolated.push(per);
    }
    let pgd_m = fixed.iter().map(|f| f.base_absolute_displacement_m).collect();
    Ok(Results { variants, fixed, isolated, pgd_m, dampings })
}

/// The 162 cells of Table 2 (any number, for another study file) under
/// one combination of readings, by ledger id `table2/<design>/eq<n>/<row>`.
pub fn cells(study: &StudyFile, res: &Results, readings: &StudyReadings) -> BTreeMap<String, f64> {
    let mut out = BTreeMap::new();
    let di = res.dampings.iter().position(|d| *d == readings.damping).expect("every damping reading is computed");
    for (ri, rec) in study.record.iter().enumerate() {
        for (k, eq) in rec.earthquakes.iter().enumerate() {
            let factor = if k == 0 { 1.0 } else { readings.compression_factor };
            let comp = readings.components[ri] - 1;
            let vi = res
                .variants
                .iter()
                .position(|v| v.record == ri && v.component == comp && v.factor == factor)
                .expect("every variant is computed");
            let f = &res.fixed[vi];
            let v0 = res
                .variants
                .iter()
                .position(|v| v.record == ri && v.component == comp && v.factor == 1.0)
                .expect("every record is computed as recorded");
            for (d, design) in study.design.iter().enumerate() {
                let p = &res.isolated[d][di][vi];
                for (resp, v) in ratio_row(f, p, res.pgd_m[vi], res.pgd_m[v0], readings) {
                    out.insert(format!("table2/{}/eq{eq}/{resp}", design.key), v);
                }
            }
        }
    }
    out
}

/// rms of ln(ours / published) over the cells whose id passes `filter`.
/// The score of a set of cells: rms of ln(ours / published) over the cells
/// whose id passes `filter`, `published` giving each cell's published value
/// (a cell without one counts as NaN, so a missing entry cannot improve a
/// score).
pub fn rms_log(
    c: &BTreeMap<String, f64>,
    published: &dyn Fn(&str) -> Option<f64>,
    filter: &dyn Fn(&str) -> bool,
) -> f64 {
    let mut s = 0.0;
    let mut n = 0;
    for (id, v) in c.iter().filter(|(id, _)| filter(id)) {
        let p = published(id).unwrap_or(f64::NAN);
        s += (v / p).ln().powi(2);
        n += 1;
    }
    (s / n.max(1) as f64).sqrt()
}

/// Every combination of the readings: a component per record, each
/// compression candidate, each u_b divisor, both shears, both dampings.
pub fn all_combinations(base: &StudyReadings, n_records: usize) -> Vec<StudyReadings> {
    let mut comps: Vec<Vec<usize>> = vec![vec![]];
    for _ in 0..n_records {
        comps = comps.into_iter().flat_map(|c| (1..=2).map(move |k| [c.clone(), vec![k]].concat())).collect();
    }
    let mut out = Vec::new();
    for c in &comps {
        for f in &base.compression_candidates {
            for ub in UB_DIVISORS {
                for shear in [ShearReading::Inertial, ShearReading::Elastic] {
                    for damping in [IsolatedDamping::SuperstructureRelative, IsolatedDamping::RayleighWhole] {
                        out.push(StudyReadings {
                            components: c.clone(),
                            compression_factor: *f,
                            ub_divisor: ub,
                            shear,
                            damping,
                            ..base.clone()
                        });
                    }
                }
            }
        }
    }
    out
}

/// A short, stable label of a combination of readings.
pub fn label(r: &StudyReadings) -> String {
    format!(
        "components {:?}, time step / {}, u_b / {}, {} shear, {} damping",
        r.components,
        r.compression_factor,
        kebab(&r.ub_divisor),
        kebab(&r.shear),
        kebab(&r.damping)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> StudyReadings {
        StudyReadings {
            components: vec![1, 1, 2],
            compression_factor: 2.0,
            compression_candidates: vec![2.0, 3.0, 4.0, 5.0, 10.0],
            ub_divisor: UbDivisor::PeakGroundDisplacement,
            shear: ShearReading::Elastic,
            damping: IsolatedDamping::RayleighWhole,
        }
    }

    #[test]
    fn the_search_spans_every_combination_once() {
        // 2^3 components x 5 reductions x 7 divisors x 2 shears x 2 dampings.
        let all = all_combinations(&base(), 3);
        assert_eq!(all.len(), 8 * 5 * 7 * 2 * 2);
        let labels: std::collections::BTreeSet<String> = all.iter().map(label).collect();
        assert_eq!(labels.len(), all.len(), "labels are unique");
    }

    #[test]
    fn the_score_is_the_rms_of_the_log_ratios() {
        let cells: BTreeMap<String, f64> =
            [("a/ub".to_string(), 2.0), ("b/acc1".to_string(), 0.5), ("c/acc1".to_string(), 1.0)].into();
        let published = |_: &str| Some(1.0);
        // ln 2, ln 0.5 and 0: rms = ln 2 sqrt(2/3).
        let s = rms_log(&cells, &published, &|_| true);
        assert!((s - 2f64.ln() * (2.0f64 / 3.0).sqrt()).abs() < 1e-12, "{s}");
        assert!((rms_log(&cells, &published, &|id| id.ends_with("/ub")) - 2f64.ln()).abs() < 1e-12);
        assert!(rms_log(&cells, &|_| None, &|_| true).is_nan(), "a cell without a published value cannot score");
    }
}
