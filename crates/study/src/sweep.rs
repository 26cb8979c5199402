//! Sweeps around a study: the same runs at tighter solver tolerances (how
//! much of a peak is the integrator's), and a grid of bearing designs (a
//! design chart of worst base displacement against worst acceleration
//! ratio).

use bearing::BearingParams;
use dynamics::{Method, Structure, Tolerances};
use frame::IsolatedDamping;
use model::equations::Discretisation;
use params::study_file::ShearReading;

use crate::{Job, Peaks, StudyError, run_all};
use rayon::prelude::*;

/// A ground motion as a run takes it: time step, s, and acceleration, m/s^2.
pub type Motion<'a> = (f64, &'a [f64]);

/// The storey shears of `p` under the `shear` reading, N.
pub fn storey_shears(p: &Peaks, shear: ShearReading) -> &[f64] {
    match shear {
        ShearReading::Elastic => &p.shear_elastic_n,
        ShearReading::Inertial => &p.shear_inertial_n,
    }
}

/// Peaks of `structure` under each of `motions` by TR-BDF2 at rtol and atol divided by
/// each of `divisors`, indexed `[divisor][motion]`; each level's runs in
/// parallel.
pub fn tolerance_ladder(
    structure: &Structure,
    motions: &[Motion],
    tol: &Tolerances,
    divisors: &[f64],
) -> Result<Vec<Vec<Peaks>>, StudyError> {
    let jobs: Vec<Job> = motions.iter().map(|(dt, a)| Job { structure, dt_s: *dt, accel_m_s2: a }).collect();
    // The levels side by side, not one after another: the tightest takes
    // longest, and its runs alone would leave a thread idle.
    divisors
        .par_iter()
        .map(|l| {
            let level = Tolerances { rtol: tol.rtol / l, atol: tol.atol / l, ..*tol };
            run_all(&jobs, Method::TrBdf2(level), crate::Progress::NONE)
                .into_iter()
                .map(|r| r.map_err(|e| run_error("a tolerance-ladder run", &format!("rtol {:.0e}", level.rtol), e)))
                .collect()
        })
        .collect()
}

/// Between each pair of consecutive levels of a [`tolerance_ladder`], the
/// largest relative change over the motions of (base displacement, floor
/// accelerations, storey shears under `shear`); a change from 0 counts as 0.
pub fn largest_changes(ladder: &[Vec<Peaks>], shear: ShearReading) -> Vec<[f64; 3]> {
    let rel = |a: f64, b: f64| if b == 0.0 { 0.0 } else { ((a - b) / b).abs() };
    let worst = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| rel(*x, *y)).fold(0.0, f64::max);
    ladder
        .windows(2)
        .map(|w| {
            let mut m = [0.0f64; 3];
            for (p, prev) in w[1].iter().zip(&w[0]) {
                m[0] = m[0].max(rel(p.base_displacement_m, prev.base_displacement_m));
                m[1] = m[1].max(worst(&p.floor_acceleration_m_s2, &prev.floor_acceleration_m_s2));
                m[2] = m[2].max(worst(storey_shears(p, shear), storey_shears(prev, shear)));
            }
            m
        })
        .collect()
}

/// One design of a [`design_grid`] and its worst responses over the motions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignPoint {
    /// Slope of the rolling surface, degrees.
    pub theta_deg: f64,
    /// Sliding force of the device, N.
    pub sliding_force_n: f64,
    /// Largest peak base displacement relative to the ground, m.
    pub max_base_displacement_m: f64,
    /// Largest ratio of a floor's peak acceleration to the fixed base's.
    pub max_acceleration_ratio: f64,
}

/// The axes of a [`design_grid`].
#[derive(Debug, Clone, Copy)]
pub struct GridAxes<'a> {
    /// Slopes of the rolling surface, degrees.
    pub thetas_deg: &'a [f64],
    /// Sliding forces of the device, N (the outer loop).
    pub sliding_forces_n: &'a [f64],
}

/// Every design of `axes` (sliding force the outer loop), each the bearing
/// `base` with that slope and sliding force, under each of `motions`, whose
/// fixed-base peaks are `fixed`; all runs in parallel.
pub fn design_grid(
    building: &model::Building,
    base: BearingParams,
    damping: IsolatedDamping,
    axes: GridAxes,
    motions: &[Motion],
    fixed: &[Peaks],
    method: Method,
) -> Result<Vec<DesignPoint>, StudyError> {
    if fixed.len() != motions.len() {
        return Err(StudyError::Input(format!("{} fixed-base runs for {} motions", fixed.len(), motions.len())));
    }
    let grid: Vec<(f64, f64)> =
        axes.sliding_forces_n.iter().flat_map(|f| axes.thetas_deg.iter().map(move |t| (*t, *f))).collect();
    let structures: Vec<Structure> = grid
        .iter()
        .map(|(t, f)| {
            let b = BearingParams { theta_rad: t.to_radians(), sliding_force_n: *f, ..base };
            building.on_bearings(b, damping, Discretisation::Levels)
        })
        .collect::<Result<_, _>>()?;
    let jobs: Vec<Job> = structures
        .iter()
        .flat_map(|s| motions.iter().map(move |(dt, a)| Job { structure: s, dt_s: *dt, accel_m_s2: a }))
        .collect();
    let mut results = run_all(&jobs, method, crate::Progress::NONE).into_iter();
    grid.iter()
        .map(|&(t, f)| {
            let (mut ub, mut acc) = (0.0f64, 0.0f64);
            for fx in fixed {
                let design = format!("theta {t} deg, F_ds {f} N");
                let p = results
                    .next()
                    .expect("one result per job")
                    .map_err(|e| run_error("a design-grid run", &design, e))?;
                ub = ub.max(p.base_displacement_m);
                for (a, a_fixed) in p.floor_acceleration_m_s2.iter().zip(&fx.floor_acceleration_m_s2) {
                    acc = acc.max(a / a_fixed);
                }
            }
            Ok(DesignPoint {
                theta_deg: t,
                sliding_force_n: f,
                max_base_displacement_m: ub,
                max_acceleration_ratio: acc,
            })
        })
        .collect()
}

fn run_error(record: &str, design: &str, e: dynamics::SolveError) -> StudyError {
    StudyError::Run { record: record.into(), design: design.into(), reason: e.to_string() }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn peaks(ub: f64, acc: [f64; 2], shear: [f64; 2]) -> Peaks {
        Peaks {
            base_displacement_m: ub,
            base_absolute_displacement_m: ub,
            floor_displacement_m: vec![0.0; 2],
            floor_acceleration_m_s2: acc.to_vec(),
            shear_inertial_n: shear.to_vec(),
            shear_elastic_n: shear.iter().map(|s| 2.0 * s).collect(),
            stats: None,
        }
    }

    #[test]
    fn largest_changes_are_the_worst_relative_moves_between_levels() {
        let ladder = vec![
            vec![peaks(1.0, [1.0, 2.0], [1.0, 1.0]), peaks(2.0, [1.0, 1.0], [0.0, 1.0])],
            vec![peaks(1.1, [1.0, 2.2], [1.0, 1.0]), peaks(2.0, [0.7, 1.0], [5.0, 1.0])],
            vec![peaks(1.1, [1.0, 2.2], [1.0, 1.05]), peaks(2.0, [0.7, 1.0], [5.0, 1.0])],
        ];
        let m = largest_changes(&ladder, ShearReading::Inertial);
        assert_eq!(m.len(), 2);
        // u_b 1 -> 1.1; accelerations 1 -> 0.7 (30 %) beats 2 -> 2.2;
        // the shear from 0 counts as 0.
        assert!((m[0][0] - 0.1).abs() < 1e-12 && (m[0][1] - 0.3).abs() < 1e-12 && m[0][2] == 0.0, "{m:?}");
        assert!(m[1][0] == 0.0 && m[1][1] == 0.0 && (m[1][2] - 0.05).abs() < 1e-12, "{m:?}");
        // The elastic reading doubles both shears: the same relative move.
        assert!((largest_changes(&ladder, ShearReading::Elastic)[1][2] - 0.05).abs() < 1e-12);
    }

    #[test]
    fn a_grid_of_one_design_is_that_design_run_alone() {
        let (b, designs, records) = crate::paper_study::tests::small_study();
        let r = &records[0][0];
        let motions: Vec<Motion> = vec![(r.dt_s, &r.accel_m_s2), (r.dt_s / 2.0, &r.accel_m_s2)];
        let method = Method::Exact;
        let fixed_s = b.fixed(Discretisation::Levels).unwrap();
        let fixed: Vec<Peaks> = motions.iter().map(|(dt, a)| crate::linear_peaks(&fixed_s, *dt, a).unwrap()).collect();
        let d = designs[1];
        let grid = design_grid(
            &b,
            d,
            IsolatedDamping::RayleighWhole,
            GridAxes { thetas_deg: &[d.theta_rad.to_degrees()], sliding_forces_n: &[d.sliding_force_n] },
            &motions,
            &fixed,
            method,
        )
        .unwrap();
        let s = b.on_bearings(d, IsolatedDamping::RayleighWhole, Discretisation::Levels).unwrap();
        let alone: Vec<Peaks> =
            motions.iter().map(|(dt, a)| crate::isolated_peaks(&s, *dt, a, method).unwrap()).collect();
        let ub = alone.iter().map(|p| p.base_displacement_m).fold(0.0, f64::max);
        let acc = alone
            .iter()
            .zip(&fixed)
            .flat_map(|(p, f)| p.floor_acceleration_m_s2.iter().zip(&f.floor_acceleration_m_s2).map(|(a, b)| a / b))
            .fold(0.0, f64::max);
        assert_eq!(grid.len(), 1);
        assert_eq!(grid[0].max_base_displacement_m, ub);
        assert_eq!(grid[0].max_acceleration_ratio, acc);
        assert!(ub > 0.0 && acc > 0.0);
    }

    #[test]
    fn a_ladder_of_equal_levels_moves_nothing() {
        let (b, designs, records) = crate::paper_study::tests::small_study();
        let s = b.on_bearings(designs[0], IsolatedDamping::RayleighWhole, Discretisation::Levels).unwrap();
        let r = &records[0][1];
        let ladder =
            tolerance_ladder(&s, &[(r.dt_s, &r.accel_m_s2)], &Tolerances::default(), &[1.0, 1.0, 10.0]).unwrap();
        let m = largest_changes(&ladder, ShearReading::Elastic);
        assert_eq!(m[0], [0.0; 3], "the same tolerance twice is the same run");
        assert!(m[1].iter().any(|x| *x > 0.0), "a tighter tolerance moves some peak: {m:?}");
    }
}
