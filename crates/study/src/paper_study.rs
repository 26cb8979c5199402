//! The paper's parametric study (Table 2, Section 5.2) as the project
//! reproduces it: every record component, as recorded and with each
//! candidate time-step reduction, on the fixed base and on each design
//! under both damping readings; the 162 cells of any combination of the
//! readings the paper leaves open, their score against the published
//! cells, and the list of every combination scored.

use std::collections::BTreeMap;

use bearing::BearingParams;
use dynamics::{Method, Structure};
use frame::IsolatedDamping;
use model::equations::Discretisation;
use params::BearingFile;
use params::building_file::kebab;
use params::study_file::{IntegratorReading, ShearReading, StudyFile, StudyReadings, UbDivisor};

use crate::{Job, Peaks, RunMemo, StudyError, run_all};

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

impl Results {
    /// These results under the damping reading `damping` alone (which must
    /// have been run).
    pub fn only_damping(&self, damping: IsolatedDamping) -> Results {
        let di = self.dampings.iter().position(|d| *d == damping).expect("the damping reading was run");
        Results {
            isolated: self.isolated.iter().map(|per| vec![per[di].clone()]).collect(),
            dampings: vec![damping],
            ..self.clone()
        }
    }
}

/// The bearing of each design of `study` (key, label, bearing): the
/// bearing of `bearing_file` under `building` (m_t and the friction laws
/// as its readings say) with the design's theta, mu_r and sliding force.
pub fn design_bearings(
    building: &model::Building,
    bearing_file: &BearingFile,
    study: &StudyFile,
) -> Result<Vec<(String, String, BearingParams)>, StudyError> {
    let base = building.bearing(bearing_file, &bearing_file.readings)?;
    Ok(study
        .design
        .iter()
        .zip(&study.si.designs)
        .map(|(d, si)| {
            let bearing =
                BearingParams { theta_rad: si.theta_rad, mu_r: si.mu_r, sliding_force_n: si.sliding_force_n, ..base };
            (d.key.clone(), d.label.clone(), bearing)
        })
        .collect())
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
    method: Method,
) -> Result<Results, StudyError> {
    let dampings = vec![IsolatedDamping::SuperstructureRelative, IsolatedDamping::RayleighWhole];
    compute_under(building, designs, records, compression_candidates, dampings, method)
}

/// [`compute`] under the damping readings `dampings` only (a costly method
/// scored at the chosen damping): the same runs of those, to the bit.
pub fn compute_under(
    building: &model::Building,
    designs: &[BearingParams],
    records: &[Vec<motion::Record>],
    compression_candidates: &[f64],
    dampings: Vec<IsolatedDamping>,
    method: Method,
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
    compute_variants(building, designs, &RunMemo::new(records), variants, dampings, method)
}

/// The method an integrator reading names: the exact solution, or the
/// emulated ode23tb at the reading's RelTol with AbsTol = 1e-3 RelTol
/// (Matlab's default ratio; `ode::ode23tb`). On it the fixed base is solved
/// by ode23tb too ([`crate::run_all`]).
pub fn integrator_method(reading: IntegratorReading) -> Method {
    match reading.rel_tol() {
        None => Method::Exact,
        Some(r) => Method::Ode23tb(dynamics::Ode23tbOptions::at_rel_tol(r)),
    }
}

/// Only the runs one combination of readings needs (Table 2 itself: per
/// record its chosen component as recorded and reduced, on the fixed base
/// and on each design under the chosen damping; 24 runs for the paper's
/// study), in parallel. [`cells`] reads the result under `readings` alone.
pub fn compute_for(
    building: &model::Building,
    designs: &[BearingParams],
    records: &[Vec<motion::Record>],
    readings: &StudyReadings,
    method: Method,
) -> Result<Results, StudyError> {
    compute_for_in(&RunMemo::new(records), building, designs, readings, method)
}

/// [`compute_for`] under the records of `memo`, taking from it every run it
/// already holds and keeping the others: the same results to the bit.
pub fn compute_for_in(
    memo: &RunMemo,
    building: &model::Building,
    designs: &[BearingParams],
    readings: &StudyReadings,
    method: Method,
) -> Result<Results, StudyError> {
    let records = memo.records();
    let mut variants = Vec::new();
    for (ri, c) in readings.components.iter().enumerate() {
        let component =
            c.checked_sub(1).filter(|c| records.get(ri).is_some_and(|r| *c < r.len())).ok_or_else(|| {
                StudyError::Input(format!("readings.components[{ri}] = {c} names no component of record {}", ri + 1))
            })?;
        variants.push(Variant { record: ri, component, factor: 1.0 });
        if readings.compression_factor != 1.0 {
            variants.push(Variant { record: ri, component, factor: readings.compression_factor });
        }
    }
    compute_variants(building, designs, memo, variants, vec![readings.damping], method)
}

/// The runs of `variants` on the fixed base and on each design under each
/// of `dampings`, through `memo` (whose records the variants index).
fn compute_variants(
    building: &model::Building,
    designs: &[BearingParams],
    memo: &RunMemo,
    variants: Vec<Variant>,
    dampings: Vec<IsolatedDamping>,
    method: Method,
) -> Result<Results, StudyError> {
    let disc = Discretisation::Levels;
    let fixed_s = building.fixed(disc)?;
    let iso_s: Vec<Vec<Structure>> = designs
        .iter()
        .map(|b| dampings.iter().map(|d| building.on_bearings(*b, *d, disc)).collect::<Result<Vec<_>, _>>())
        .collect::<Result<_, _>>()?;
    let mut order: Vec<(&Structure, Variant)> = variants.iter().map(|v| (&fixed_s, *v)).collect();
    for s in iso_s.iter().flatten() {
        order.extend(variants.iter().map(|v| (s, *v)));
    }
    let mut results = memo.run_all(&order, method).into_iter();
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

/// The study's results `res` with every design's friction laws replaced by
/// `friction` (rolling, sliding), rerunning only the runs that change: a
/// design's runs change when its rolling law changes, or its sliding law
/// where it has a sliding force. `designs` and `records` are those `res`
/// was computed with.
pub fn with_friction(
    building: &model::Building,
    designs: &[BearingParams],
    records: &[Vec<motion::Record>],
    res: &Results,
    friction: (bearing::FrictionModel, bearing::FrictionModel),
    method: Method,
) -> Result<Results, StudyError> {
    let mut alt = res.clone();
    let changed: Vec<usize> = (0..designs.len())
        .filter(|d| {
            let b = &designs[*d];
            friction.0 != b.friction || (friction.1 != b.sliding_friction && b.sliding_force_n > 0.0)
        })
        .collect();
    let disc = Discretisation::Levels;
    let structures: Vec<Vec<Structure>> = changed
        .iter()
        .map(|d| {
            let b = BearingParams { friction: friction.0, sliding_friction: friction.1, ..designs[*d] };
            res.dampings.iter().map(|r| building.on_bearings(b, *r, disc)).collect::<Result<Vec<_>, _>>()
        })
        .collect::<Result<_, _>>()?;
    let mut jobs = Vec::new();
    for per_damping in &structures {
        for s in per_damping {
            for v in &res.variants {
                let rec = &records[v.record][v.component];
                jobs.push(Job { structure: s, dt_s: rec.dt_s / v.factor, accel_m_s2: &rec.accel_m_s2 });
            }
        }
    }
    let mut peaks = run_all(&jobs, method, crate::Progress::NONE).into_iter();
    for d in &changed {
        for di in 0..res.dampings.len() {
            for vi in 0..res.variants.len() {
                alt.isolated[*d][di][vi] = peaks.next().expect("one result per job").map_err(|e| StudyError::Run {
                    record: format!("record {}", res.variants[vi].record + 1),
                    design: format!("design {}", d + 1),
                    reason: e.to_string(),
                })?;
            }
        }
    }
    Ok(alt)
}

/// The runs one column of Table 2 makes under `readings`: per record entry
/// of `study`, per earthquake it names, (earthquake number, variant), the
/// first earthquake as recorded and the second reduced by the chosen factor.
pub fn chosen_variants(study: &StudyFile, readings: &StudyReadings) -> Vec<(usize, Variant)> {
    let mut out = Vec::new();
    for (ri, rec) in study.record.iter().enumerate() {
        for (k, eq) in rec.earthquakes.iter().enumerate() {
            let factor = if k == 0 { 1.0 } else { readings.compression_factor };
            out.push((*eq, Variant { record: ri, component: readings.components[ri] - 1, factor }));
        }
    }
    out
}

/// The ground motion of `v`: its record's time step reduced by its factor, s,
/// and its acceleration, m/s^2.
pub fn motion_of<'a>(records: &'a [Vec<motion::Record>], v: &Variant) -> crate::sweep::Motion<'a> {
    let r = &records[v.record][v.component];
    (r.dt_s / v.factor, &r.accel_m_s2)
}

/// The 162 cells of Table 2 (any number, for another study file) under
/// one combination of readings, by ledger id `table2/<design>/eq<n>/<row>`.
pub fn cells(study: &StudyFile, res: &Results, readings: &StudyReadings) -> BTreeMap<String, f64> {
    let mut values = Vec::new();
    cell_values(study, res, readings, &mut values);
    cell_ids(study, res).into_iter().zip(values).collect()
}

/// The ids of [`cell_values`], in its order; the same under every
/// combination of readings (they choose the runs a cell reads, not the cell).
fn cell_ids(study: &StudyFile, res: &Results) -> Vec<String> {
    let storeys = res.fixed.first().map_or(0, |f| f.floor_acceleration_m_s2.len());
    let rows = crate::response_names(storeys);
    let mut ids = Vec::new();
    for rec in &study.record {
        for eq in &rec.earthquakes {
            for design in &study.design {
                ids.extend(rows.iter().map(|resp| format!("table2/{}/eq{eq}/{resp}", design.key)));
            }
        }
    }
    ids
}

/// The cells' values under `readings`, in the order of [`cell_ids`]
/// (record, earthquake, design, row), written to `out`.
fn cell_values(study: &StudyFile, res: &Results, readings: &StudyReadings, out: &mut Vec<f64>) {
    out.clear();
    let di = res.dampings.iter().position(|d| *d == readings.damping).expect("every damping reading is computed");
    for (ri, rec) in study.record.iter().enumerate() {
        let comp = readings.components[ri] - 1;
        let variant = |factor: f64| {
            res.variants
                .iter()
                .position(|v| v.record == ri && v.component == comp && v.factor == factor)
                .expect("every variant is computed")
        };
        let v0 = variant(1.0);
        for k in 0..rec.earthquakes.len() {
            let vi = variant(if k == 0 { 1.0 } else { readings.compression_factor });
            for d in 0..study.design.len() {
                let p = &res.isolated[d][di][vi];
                crate::ratio_values(&res.fixed[vi], p, res.pgd_m[vi], res.pgd_m[v0], readings, out);
            }
        }
    }
}

/// Scores many combinations of readings on one study's results as
/// [`rms_log`] scores their [`cells`] (same sums, in the same order, so the
/// same bits), but names the cells and looks up their published values
/// once: the ids are the same under every combination.
pub struct Scorer {
    /// Index into [`cell_values`]'s order of each cell, in id order.
    order: Vec<usize>,
    /// Each cell's published value, in id order (NaN where none).
    published: Vec<f64>,
}

impl Scorer {
    /// The scorer of `study`'s cells in results shaped like `res`,
    /// `published` giving each cell's published value.
    pub fn new(study: &StudyFile, res: &Results, published: &dyn Fn(&str) -> Option<f64>) -> Scorer {
        // A map, as `cells` makes: ids in order, a repeated id once (its last cell).
        let by_id: BTreeMap<String, usize> =
            cell_ids(study, res).into_iter().enumerate().map(|(i, id)| (id, i)).collect();
        let published = by_id.keys().map(|id| published(id).unwrap_or(f64::NAN)).collect();
        Scorer { order: by_id.into_values().collect(), published }
    }

    /// How many cells a score is over.
    pub fn cells(&self) -> usize {
        self.order.len()
    }

    /// rms of ln(ours / published) over every cell under `readings`;
    /// `scratch` holds the values between calls.
    pub fn score(&self, study: &StudyFile, res: &Results, readings: &StudyReadings, scratch: &mut Vec<f64>) -> f64 {
        cell_values(study, res, readings, scratch);
        let s: f64 = self.order.iter().zip(&self.published).map(|(i, p)| (scratch[*i] / p).ln().powi(2)).sum();
        (s / self.order.len().max(1) as f64).sqrt()
    }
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

/// The claims Sections 5.2 and 6 make of Table 2, as numbers computed from
/// its cells (ids `table2/<design>/eq<n>/<row>`, the paper's design keys
/// `theta5`, `theta2` and `theta2_fds`).
#[derive(Debug, Clone, PartialEq)]
pub struct Claims {
    /// 100 (1 - the largest acceleration ratio at theta = 5 deg), % ("greater than 50 %").
    pub reduction_theta5_acc_pct: f64,
    /// 100 (1 - the largest shear ratio at theta = 5 deg), % ("greater than 55 %").
    pub reduction_theta5_shear_pct: f64,
    /// The same for the largest acceleration ratio of the two theta = 2 deg designs, % ("71 %").
    pub reduction_best_acc_pct: f64,
    /// The same for the largest shear ratio of the two theta = 2 deg designs, % ("79 %").
    pub reduction_best_shear_pct: f64,
    /// Share of acceleration and shear cells where theta = 2 deg is below theta = 5 deg.
    pub theta2_below_theta5: f64,
    /// Share of earthquakes where the sliding device lowers u_b.
    pub sliding_lowers_ub: f64,
    /// The earthquakes at theta = 5 deg whose u_b ratio exceeds 1 (the base
    /// moves more than the ground's peak displacement), written as their
    /// numbers' digits in order (1, 3 and 5 are 135): "base displacements
    /// are excessive in earthquakes one, three and five".
    pub theta5_excessive_ub: f64,
    /// The number of earthquakes where theta = 2 deg lowers u_b below
    /// theta = 5 deg ("a slight reduction of base displacement").
    pub theta2_lowers_ub: f64,
}

impl Claims {
    /// The claims of `cells` for a building of `storeys` storeys and
    /// `earthquakes` inputs; a cell that is missing counts as NaN, so a
    /// reduction of an incomplete table cannot pass.
    pub fn of(cells: &BTreeMap<String, f64>, storeys: usize, earthquakes: usize) -> Claims {
        let cell = |design: &str, eq: usize, row: &str| {
            cells.get(&format!("table2/{design}/eq{eq}/{row}")).copied().unwrap_or(f64::NAN)
        };
        let names = crate::response_names(storeys);
        let largest = |design: &str, prefix: &str| {
            let mut m = f64::NEG_INFINITY;
            for eq in 1..=earthquakes {
                for row in names.iter().filter(|n| n.starts_with(prefix)) {
                    let v = cell(design, eq, row);
                    m = if v.is_nan() || m.is_nan() { f64::NAN } else { m.max(v) };
                }
            }
            m
        };
        let share =
            |pairs: &[(f64, f64)]| pairs.iter().filter(|(a, b)| a < b).count() as f64 / pairs.len().max(1) as f64;
        let mut below = Vec::new();
        let mut fds = Vec::new();
        let mut excessive = 0.0;
        let mut theta2_lower = 0.0;
        for eq in 1..=earthquakes {
            for row in &names[1..] {
                below.push((cell("theta2", eq, row), cell("theta5", eq, row)));
            }
            fds.push((cell("theta2_fds", eq, "ub"), cell("theta2", eq, "ub")));
            let ub5 = cell("theta5", eq, "ub");
            // NaN fails both comparisons and poisons the digits.
            if ub5.is_nan() {
                excessive = f64::NAN;
            } else if ub5 > 1.0 {
                excessive = excessive * 10.0 + eq as f64;
            }
            theta2_lower += f64::from(u8::from(cell("theta2", eq, "ub") < ub5));
        }
        Claims {
            reduction_theta5_acc_pct: 100.0 * (1.0 - largest("theta5", "acc")),
            reduction_theta5_shear_pct: 100.0 * (1.0 - largest("theta5", "shear")),
            reduction_best_acc_pct: 100.0 * (1.0 - largest("theta2", "acc").max(largest("theta2_fds", "acc"))),
            reduction_best_shear_pct: 100.0 * (1.0 - largest("theta2", "shear").max(largest("theta2_fds", "shear"))),
            theta2_below_theta5: share(&below),
            sliding_lowers_ub: share(&fds),
            theta5_excessive_ub: excessive,
            theta2_lowers_ub: if theta2_lower.is_nan() || excessive.is_nan() { f64::NAN } else { theta2_lower },
        }
    }

    /// The claims by ledger id, with what each means.
    pub fn by_id(&self) -> [(&'static str, f64, &'static str); 8] {
        [
            (
                "text/study/reduction_theta5_acc",
                self.reduction_theta5_acc_pct,
                "1 - largest acceleration ratio at theta = 5 deg",
            ),
            (
                "text/study/reduction_theta5_shear",
                self.reduction_theta5_shear_pct,
                "1 - largest shear ratio at theta = 5 deg",
            ),
            (
                "text/study/reduction_best_acc",
                self.reduction_best_acc_pct,
                "1 - largest acceleration ratio of the two variations",
            ),
            (
                "text/study/reduction_best_shear",
                self.reduction_best_shear_pct,
                "1 - largest shear ratio of the two variations",
            ),
            (
                "claim/theta2_below_theta5",
                self.theta2_below_theta5,
                "share of acceleration and shear cells where theta = 2 deg < theta = 5 deg",
            ),
            (
                "claim/sliding_lowers_ub",
                self.sliding_lowers_ub,
                "share of earthquakes where the sliding device lowers u_b",
            ),
            (
                "claim/theta5_excessive_ub",
                self.theta5_excessive_ub,
                "the earthquakes at theta = 5 deg with a u_b ratio above 1, as digits",
            ),
            ("claim/theta2_lowers_ub", self.theta2_lowers_ub, "earthquakes where theta = 2 deg has the lower u_b"),
        ]
    }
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
pub(crate) mod tests {
    use super::*;

    fn base() -> StudyReadings {
        StudyReadings {
            components: vec![1, 1, 2],
            compression_factor: 2.0,
            compression_candidates: vec![2.0, 3.0, 4.0, 5.0, 10.0],
            ub_divisor: UbDivisor::PeakGroundDisplacement,
            shear: ShearReading::Elastic,
            damping: IsolatedDamping::RayleighWhole,
            integrator: Default::default(),
        }
    }

    /// A two-storey frame on bearings (a design without and one with a
    /// sliding device) and one short record of two components.
    pub(crate) fn small_study() -> (model::Building, Vec<BearingParams>, Vec<Vec<motion::Record>>) {
        use frame::{ColumnMass, ColumnSection, FrameSpec, LevelRestraint, Rayleigh};
        let spec = FrameSpec {
            storey_heights_m: vec![0.2, 0.2],
            floor_masses_kg: vec![1.5, 1.0],
            base_mass_kg: 2.0,
            column: ColumnSection { e_pa: 65e9, i_m4: 2e-10, a_m2: 2.5e-4, mass_per_length_kg_m: 0.45 },
            restraint: LevelRestraint::Grounded { k_nm_per_rad: 7.5e4 },
            column_mass: ColumnMass::Lumped,
            elements_per_storey: 2,
        };
        let b = model::Building::new(spec, |w| Rayleigh::from_anchors(w[0], 0.006, w[1], 0.005).map_err(Into::into))
            .unwrap();
        let bearing = BearingParams {
            theta_rad: 5f64.to_radians(),
            mu_r: 0.0054,
            sliding_force_n: 0.0,
            d_m: 1.2e-3,
            carried_mass_kg: b.total_mass_kg,
            friction: bearing::FrictionModel::PreSlip,
            sliding_friction: bearing::FrictionModel::VelocityThreshold,
        };
        let device = BearingParams { sliding_force_n: 0.8, ..bearing };
        let rec = |k: f64| motion::Record {
            description: "synthetic".into(),
            dt_s: 0.01,
            accel_m_s2: (0..300).map(|i| 2.5 * (i as f64 * 0.02 * k).sin() * (-(i as f64) / 150.0).exp()).collect(),
        };
        (b, vec![bearing, device], vec![vec![rec(5.0), rec(7.0)]])
    }

    #[test]
    fn with_friction_reruns_only_what_the_laws_change() {
        use bearing::FrictionModel::{PreSlip, VelocityThreshold};
        let (b, designs, records) = small_study();
        let readings =
            StudyReadings { components: vec![1], compression_factor: 2.0, compression_candidates: vec![2.0], ..base() };
        let method = Method::Exact;
        let res = compute_for(&b, &designs, &records, &readings, method).unwrap();
        // The laws the designs already have: nothing changes.
        let same = with_friction(&b, &designs, &records, &res, (PreSlip, VelocityThreshold), method).unwrap();
        assert_eq!(same.isolated, res.isolated);
        // Another sliding law: only the design with a device changes.
        let sliding = with_friction(&b, &designs, &records, &res, (PreSlip, PreSlip), method).unwrap();
        assert_eq!(sliding.isolated[0], res.isolated[0]);
        assert_ne!(sliding.isolated[1], res.isolated[1]);
        // Another rolling law: both change, and each equals a fresh run.
        let rolling =
            with_friction(&b, &designs, &records, &res, (VelocityThreshold, VelocityThreshold), method).unwrap();
        let fresh_designs: Vec<BearingParams> = designs
            .iter()
            .map(|d| BearingParams { friction: VelocityThreshold, sliding_friction: VelocityThreshold, ..*d })
            .collect();
        let fresh = compute_for(&b, &fresh_designs, &records, &readings, method).unwrap();
        assert_eq!(rolling.isolated, fresh.isolated);
        assert_ne!(rolling.isolated[0], res.isolated[0]);
        assert_eq!(rolling.fixed, res.fixed, "the fixed base has no bearing");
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
    fn claims_are_computed_from_the_cells() {
        // Two storeys, one earthquake: theta5 acc 0.4/0.5, shear 0.3/0.45;
        // theta2 below theta5 in 3 of 4 cells; the device lowers u_b.
        let mut c = BTreeMap::new();
        for (d, ub, a1, a2, s1, s2) in [
            ("theta5", 1.0, 0.4, 0.5, 0.3, 0.45),
            ("theta2", 2.0, 0.3, 0.2, 0.35, 0.1),
            ("theta2_fds", 1.5, 0.25, 0.2, 0.1, 0.1),
        ] {
            for (row, v) in [("ub", ub), ("acc1", a1), ("acc2", a2), ("shear1", s1), ("shear2", s2)] {
                c.insert(format!("table2/{d}/eq1/{row}"), v);
            }
        }
        let k = Claims::of(&c, 2, 1);
        assert!((k.reduction_theta5_acc_pct - 50.0).abs() < 1e-9);
        assert!((k.reduction_theta5_shear_pct - 55.0).abs() < 1e-9);
        assert!((k.reduction_best_acc_pct - 70.0).abs() < 1e-9);
        assert!((k.reduction_best_shear_pct - 65.0).abs() < 1e-9);
        assert_eq!(k.theta2_below_theta5, 0.75);
        assert_eq!(k.sliding_lowers_ub, 1.0);
        c.remove("table2/theta5/eq1/acc2");
        assert!(Claims::of(&c, 2, 1).reduction_theta5_acc_pct.is_nan(), "a missing cell cannot pass");
    }

    #[test]
    fn the_scorer_gives_the_bits_of_rms_log_over_the_cells() {
        let (b, designs, records) = small_study();
        let mut study = params::StudyFile::parse(params::template::STUDY_TOML, "study.toml").unwrap();
        study.record.truncate(1);
        study.design.truncate(2);
        let res = compute(&b, &designs, &records, &[2.0, 3.0], Method::Exact).unwrap();
        // Published values that differ from cell to cell, so that a cell
        // paired with another's value changes the score.
        let published = |id: &str| Some(0.5 + (id.bytes().map(u32::from).sum::<u32>() % 97) as f64 / 50.0);
        let scorer = Scorer::new(&study, &res, &published);
        let mut scratch = Vec::new();
        let combos = all_combinations(
            &StudyReadings { components: vec![1], compression_candidates: vec![2.0, 3.0], ..base() },
            1,
        );
        for r in &combos {
            let c = cells(&study, &res, r);
            assert_eq!(scorer.cells(), c.len());
            let ours = scorer.score(&study, &res, r, &mut scratch);
            assert_eq!(ours.to_bits(), rms_log(&c, &published, &|_| true).to_bits(), "{}", label(r));
        }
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
