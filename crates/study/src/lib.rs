//! The parametric study of Section 5.2 (Table 2): the building fixed at its
//! base and on roller bearings under the same ground motion; peak base
//! displacement, peak absolute floor accelerations and peak storey shears.
//!
//! Values in, values out; runs in parallel with rayon, each run
//! independent, results in input order (so the output does not depend on
//! the number of threads).

#![warn(missing_docs)]

mod memo;
pub mod paper_study;
pub mod sweep;

use dynamics::{
    ExactCache, FirstOrderHold, GroundMotion, InitialState, Method, Progress, SolveError, SolverStats, Structure,
    simulate_outputs_in,
};
use nalgebra::{DMatrix, DVector};
use params::study_file::{ShearReading, StudyReadings, UbDivisor};
use rayon::prelude::*;
use serde::Serialize;

/// Peak responses of one run.  Floors and storeys are numbered 1..n; index
/// 0 of each vector is floor or storey 1.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Peaks {
    /// Peak |u_b| relative to the ground, m (0 for the fixed base).
    pub base_displacement_m: f64,
    /// Peak |u_b + u_g| (absolute base displacement, with u_g integrated
    /// from the record by the trapezoidal rule), m; PGD for the fixed base.
    pub base_absolute_displacement_m: f64,
    /// Peak |u_i| of each floor relative to the ground, m.
    pub floor_displacement_m: Vec<f64>,
    /// Peak absolute acceleration of each floor, m/s^2.
    pub floor_acceleration_m_s2: Vec<f64>,
    /// Peak storey shear from the inertia forces above the storey,
    /// Q_i = sum_{j >= i} (M a_abs)_j, N.
    pub shear_inertial_n: Vec<f64>,
    /// Peak storey shear from the elastic forces above the storey,
    /// Q_i = sum_{j >= i} (K u)_j, N.
    pub shear_elastic_n: Vec<f64>,
    /// Solver statistics (None for the exact linear solution).
    pub stats: Option<SolverStats>,
}

/// Running maxima over the samples of a response, of the outputs
/// y = S [u; v; a_abs] with S worked out once ([`Tracker::rows`]): u_b when
/// DOF 0 is the base, then each floor's displacement and absolute
/// acceleration and each storey's inertial and elastic shear. The shears
/// are rows of S too (the sums of the rows of M and K of the floors above
/// the storey), so a sample costs one product whatever solved the run, and
/// the exact solver works y out with its region's own rows.
struct Tracker {
    floors: usize,
    /// Index of floor 1 among the DOFs (1 when DOF 0 is the base).
    offset: usize,
    /// S: offset + 4 floors rows, 3 n columns.
    rows: DMatrix<f64>,
    /// max |y_i| so far, and max |u_b + u_g| (max |u_g| for a fixed base).
    highest: Vec<f64>,
    absolute: f64,
}

impl Tracker {
    fn new(s: &Structure, floors: usize, offset: usize) -> Self {
        let rows = Self::rows(s, floors, offset);
        Tracker { floors, offset, highest: vec![0.0; rows.nrows()], rows, absolute: 0.0 }
    }

    /// The peaks so far, with the solver's statistics.
    fn peaks(&self, stats: Option<SolverStats>) -> Peaks {
        let (f, o) = (self.floors, self.offset);
        let block = |b: usize| self.highest[o + b * f..o + (b + 1) * f].to_vec();
        Peaks {
            base_displacement_m: if o == 1 { self.highest[0] } else { 0.0 },
            base_absolute_displacement_m: self.absolute,
            floor_displacement_m: block(0),
            floor_acceleration_m_s2: block(1),
            shear_inertial_n: block(2),
            shear_elastic_n: block(3),
            stats,
        }
    }

    /// S over [u; v; a_abs]: storey i's inertial shear is
    /// Q_i = sum_{j >= i} (M a_abs)_j, its elastic one sum_{j >= i} (K u)_j
    /// (j over the floors, top floor down).
    fn rows(s: &Structure, floors: usize, offset: usize) -> DMatrix<f64> {
        let n = s.mass.nrows();
        let mut rows = DMatrix::zeros(offset + 4 * floors, 3 * n);
        if offset == 1 {
            rows[(0, 0)] = 1.0;
        }
        let (mut inertial, mut elastic) = (vec![0.0; n], vec![0.0; n]);
        for i in (0..floors).rev() {
            let dof = offset + i;
            rows[(offset + i, dof)] = 1.0;
            rows[(offset + floors + i, 2 * n + dof)] = 1.0;
            for k in 0..n {
                inertial[k] += s.mass[(dof, k)];
                elastic[k] += s.stiffness[(dof, k)];
                rows[(offset + 2 * floors + i, 2 * n + k)] = inertial[k];
                rows[(offset + 3 * floors + i, k)] = elastic[k];
            }
        }
        rows
    }

    /// One sample: the outputs `y` of [`Tracker::rows`], the ground
    /// displacement `ug` (m).
    fn record(&mut self, y: &[f64], ug: f64) {
        let absolute = if self.offset == 1 { y[0] + ug } else { ug };
        raise(&mut self.absolute, absolute.abs());
        for (peak, v) in self.highest.iter_mut().zip(y) {
            raise(peak, v.abs());
        }
    }
}

/// peak = max(peak, x) for a finite x (the solvers refuse a non-finite
/// state), without `f64::max`'s NaN handling.
fn raise(peak: &mut f64, x: f64) {
    if x > *peak {
        *peak = x;
    }
}

/// Ground displacement (m) at every sample of an acceleration sampled at
/// `dt_s`: trapezoidal double integration from rest.
pub fn ground_displacement(dt_s: f64, accel_m_s2: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(accel_m_s2.len());
    let (mut v, mut d) = (0.0, 0.0);
    out.push(0.0);
    for w in accel_m_s2.windows(2) {
        let v1 = v + 0.5 * (w[0] + w[1]) * dt_s;
        d += 0.5 * (v + v1) * dt_s;
        v = v1;
        out.push(d);
    }
    out
}

/// A record as a study's runs use it, worked out once for all the runs
/// under it ([`RunMemo`] keeps one per variant): the ground motion, the
/// output times (one per sample) and the ground displacement.
pub(crate) struct PreparedMotion {
    ground: GroundMotion,
    times: Vec<f64>,
    ug: Vec<f64>,
}

impl PreparedMotion {
    pub(crate) fn new(dt_s: f64, accel_m_s2: &[f64]) -> PreparedMotion {
        PreparedMotion {
            ground: GroundMotion::Sampled { dt_s, accel_m_s2: accel_m_s2.to_vec() },
            times: (0..accel_m_s2.len()).map(|i| i as f64 * dt_s).collect(),
            ug: ground_displacement(dt_s, accel_m_s2),
        }
    }

    fn samples(&self) -> (f64, &[f64]) {
        match &self.ground {
            GroundMotion::Sampled { dt_s, accel_m_s2 } => (*dt_s, accel_m_s2),
            _ => unreachable!("a PreparedMotion is built from samples"),
        }
    }
}

/// Peaks of a linear structure (no bearing) under a sampled ground motion,
/// by the exact first-order-hold discretisation at the record's step.
pub fn linear_peaks(s: &Structure, dt_s: f64, accel_m_s2: &[f64]) -> Result<Peaks, SolveError> {
    linear_peaks_of(s, &PreparedMotion::new(dt_s, accel_m_s2))
}

fn linear_peaks_of(s: &Structure, motion: &PreparedMotion) -> Result<Peaks, SolveError> {
    let n = s.mass.nrows();
    let (dt_s, accel_m_s2) = motion.samples();
    // Eq. (7), without bearing forces.
    let ss = frame::state_space(&s.mass, &s.damping, &s.stiffness, &s.gamma, &DVector::zeros(n))
        .map_err(|e| SolveError::Invalid(e.to_string()))?;
    let foh = FirstOrderHold::new(&ss.a1, &ss.a3, dt_s);
    let mut t = Tracker::new(s, n, 0);
    // [u; v; a_abs] = P x: u'' + Gamma u_g'' = (A1 x) on the velocity rows
    // (A3 = -Gamma cancels Gamma u_g''), so the outputs are C x, C = S P.
    let mut to_uva = DMatrix::zeros(3 * n, 2 * n);
    to_uva.view_mut((0, 0), (2 * n, 2 * n)).fill_with_identity();
    to_uva.view_mut((2 * n, 0), (n, 2 * n)).copy_from(&ss.a1.rows(n, n));
    let c = &t.rows * to_uva;
    let (mut y, c) = (vec![0.0; c.nrows()], ode::fixed_size::Rect::new(&c));
    let mut ug = motion.ug.iter();
    foh.run_each(&DVector::zeros(2 * n), accel_m_s2, &mut |x| {
        c.mul(x, &mut y);
        t.record(&y, ug.next().copied().unwrap_or(0.0));
    });
    Ok(t.peaks(None))
}

/// Peaks of the structure on bearings (DOF 0 the base) under a sampled
/// ground motion, solved by `method` (exactly, or by TR-BDF2 as the
/// cross-check) and sampled at the record's step.
pub fn isolated_peaks(s: &Structure, dt_s: f64, accel_m_s2: &[f64], method: Method) -> Result<Peaks, SolveError> {
    isolated_peaks_in(&mut ExactCache::default(), s, dt_s, accel_m_s2, method)
}

/// [`isolated_peaks`] with the exact solver's regions of earlier runs in
/// `cache`: the same peaks and statistics, to the bit.
pub fn isolated_peaks_in(
    cache: &mut ExactCache,
    s: &Structure,
    dt_s: f64,
    accel_m_s2: &[f64],
    method: Method,
) -> Result<Peaks, SolveError> {
    outputs_peaks_of(cache, s, &PreparedMotion::new(dt_s, accel_m_s2), method)
}

/// The peaks of `s` (on bearings when it has one, DOF 0 the base) solved
/// by `method` and sampled at the record's step.
fn outputs_peaks_of(
    cache: &mut ExactCache,
    s: &Structure,
    motion: &PreparedMotion,
    method: Method,
) -> Result<Peaks, SolveError> {
    let n = s.mass.nrows();
    let offset = usize::from(s.bearing.is_some());
    let mut t = Tracker::new(s, n - offset, offset);
    // Each sample into the maxima as the solver reaches it: no history kept.
    let (mut i, ug) = (0, &motion.ug);
    let (rows, rest) = (t.rows.clone(), InitialState::rest(n));
    let steps = simulate_outputs_in(cache, s, &motion.ground, &rest, &motion.times, method, &rows, &mut |_, y| {
        t.record(y, ug[i]);
        i += 1;
    })?;
    Ok(t.peaks(Some(steps.stats)))
}

/// Peaks of an integrated response `r` of `s` (on bearings when it has one,
/// DOF 0 the base), with the ground displacement `ug_m` (m) at each of its
/// samples (zeros for free vibration); the solver statistics attached.
pub fn response_peaks(s: &Structure, r: &dynamics::Response, ug_m: &[f64]) -> Peaks {
    let n = s.mass.nrows();
    let offset = usize::from(s.bearing.is_some());
    let mut t = Tracker::new(s, n - offset, offset);
    let (mut uva, mut y, rows) = (vec![0.0; 3 * n], vec![0.0; t.rows.nrows()], ode::fixed_size::Rect::new(&t.rows));
    for (i, ug) in ug_m.iter().enumerate().take(r.t_s.len()) {
        for d in 0..n {
            uva[d] = r.u_m[d][i];
            uva[n + d] = r.v_m_s[d][i];
            uva[2 * n + d] = r.a_abs_m_s2[d][i];
        }
        rows.mul(&uva, &mut y);
        t.record(&y, *ug);
    }
    t.peaks(Some(r.stats))
}

/// The names of a ratio row of a building of `storeys` storeys, in the
/// order [`ratio_row`] returns them: `ub`, then `acc1..accN` (peak absolute
/// floor acceleration) and `shear1..shearN` (peak storey shear).
pub fn response_names(storeys: usize) -> Vec<String> {
    let mut v = vec!["ub".to_string()];
    v.extend((1..=storeys).map(|l| format!("acc{l}")));
    v.extend((1..=storeys).map(|l| format!("shear{l}")));
    v
}

/// One column of Table 2, for any number of storeys: the ratios of an
/// isolated run `p` to the fixed-base run `f` under the same ground motion,
/// whose PGD is `pgd_m` (and `pgd_as_recorded_m` before any time-step
/// reduction); u_b over the divisor the readings name, then each floor's
/// acceleration and each storey's shear (the shear the readings name).
///
/// ```
/// use study::{ratio_row, Peaks};
/// use params::study_file::{ShearReading, StudyReadings, UbDivisor};
/// let peaks = |a: f64| Peaks { base_displacement_m: 0.02, base_absolute_displacement_m: 0.03, floor_displacement_m: vec![0.01; 2], floor_acceleration_m_s2: vec![a; 2], shear_inertial_n: vec![10.0 * a; 2], shear_elastic_n: vec![9.0 * a; 2], stats: None };
/// let readings = StudyReadings { components: vec![1], compression_factor: 1.0, compression_candidates: vec![1.0], ub_divisor: UbDivisor::PeakGroundDisplacement, shear: ShearReading::Elastic, damping: frame::IsolatedDamping::RayleighWhole, integrator: Default::default() };
/// let row = ratio_row(&peaks(4.0), &peaks(1.0), 0.1, 0.1, &readings);
/// assert_eq!(row.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>(), ["ub", "acc1", "acc2", "shear1", "shear2"]);
/// assert!((row[0].1 - 0.2).abs() < 1e-12); // 0.02 m over a PGD of 0.1 m
/// assert_eq!(row[1].1, 0.25);
/// ```
pub fn ratio_row(
    f: &Peaks,
    p: &Peaks,
    pgd_m: f64,
    pgd_as_recorded_m: f64,
    readings: &StudyReadings,
) -> Vec<(String, f64)> {
    let mut values = Vec::new();
    ratio_values(f, p, pgd_m, pgd_as_recorded_m, readings, &mut values);
    response_names(values.len() / 2).into_iter().zip(values).collect()
}

/// The values of [`ratio_row`], in its order, appended to `out` (no names:
/// the scoring of many combinations of readings reads only these).
pub fn ratio_values(
    f: &Peaks,
    p: &Peaks,
    pgd_m: f64,
    pgd_as_recorded_m: f64,
    readings: &StudyReadings,
    out: &mut Vec<f64>,
) {
    let divisor = match readings.ub_divisor {
        UbDivisor::FixedTopFloorDisplacement => f.floor_displacement_m.last().copied().unwrap_or(f64::NAN),
        UbDivisor::FixedFirstFloorDisplacement => f.floor_displacement_m.first().copied().unwrap_or(f64::NAN),
        UbDivisor::PeakGroundDisplacement | UbDivisor::AbsoluteOverPeakGroundDisplacement => pgd_m,
        UbDivisor::PeakGroundDisplacementAsRecorded | UbDivisor::AbsoluteOverPeakGroundDisplacementAsRecorded => {
            pgd_as_recorded_m
        }
        UbDivisor::Centimetres => 0.01,
    };
    let ub = match readings.ub_divisor {
        UbDivisor::AbsoluteOverPeakGroundDisplacement | UbDivisor::AbsoluteOverPeakGroundDisplacementAsRecorded => {
            p.base_absolute_displacement_m
        }
        _ => p.base_displacement_m,
    };
    let storeys = f.floor_acceleration_m_s2.len().min(p.floor_acceleration_m_s2.len());
    out.push(ub / divisor);
    for l in 0..storeys {
        out.push(p.floor_acceleration_m_s2[l] / f.floor_acceleration_m_s2[l]);
    }
    for l in 0..storeys {
        let (pi, fi) = match readings.shear {
            ShearReading::Inertial => (p.shear_inertial_n[l], f.shear_inertial_n[l]),
            ShearReading::Elastic => (p.shear_elastic_n[l], f.shear_elastic_n[l]),
        };
        out.push(pi / fi);
    }
}

/// One run of a study: a structure (fixed if it has no bearing) and a
/// sampled ground motion.
#[derive(Debug, Clone, Copy)]
pub struct Job<'a> {
    /// The structure: fixed if it has no bearing.
    pub structure: &'a Structure,
    /// Time step of the record, s.
    pub dt_s: f64,
    /// Ground acceleration samples, m/s^2.
    pub accel_m_s2: &'a [f64],
}

pub use memo::RunMemo;

/// Runs every job, in parallel, returning the results in job order and
/// telling `progress` of each run done (`Progress::NONE` for none). Each of rayon's
/// pieces of the job list keeps one [`ExactCache`]: neighbouring jobs (one
/// structure under several records) share their regions.
pub fn run_all(jobs: &[Job], method: Method, progress: Progress) -> Vec<Result<Peaks, SolveError>> {
    let done = std::sync::atomic::AtomicUsize::new(0);
    jobs.par_iter()
        .map_init(ExactCache::default, |cache, j| {
            let peaks = run_in(cache, j, method);
            progress.reached(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, jobs.len());
            peaks
        })
        .collect()
}

/// One job: by first-order hold on the fixed base, by `method` on bearings;
/// under the emulated ode23tb both by it, as the paper's one integrator
/// (Section 2) would have solved the fixed base too.
fn run_in(cache: &mut ExactCache, j: &Job, method: Method) -> Result<Peaks, SolveError> {
    run_of(cache, j.structure, &PreparedMotion::new(j.dt_s, j.accel_m_s2), method)
}

/// [`run_in`] under a prepared record.
fn run_of(cache: &mut ExactCache, s: &Structure, motion: &PreparedMotion, method: Method) -> Result<Peaks, SolveError> {
    match (s.bearing, method) {
        (None, Method::Ode23tb(_)) | (Some(_), _) => outputs_peaks_of(cache, s, motion, method),
        (None, _) => linear_peaks_of(s, motion),
    }
}

/// One bearing design of a parametric study.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// How the design is named in the tables.
    pub label: String,
    /// The bearing of the design.
    pub bearing: bearing::BearingParams,
}

/// One row of a parametric study: a record, a design, and its ratios.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyRow {
    /// The record's name.
    pub record: String,
    /// The design's label.
    pub design: String,
    /// Peak base displacement relative to the ground, m.
    pub base_displacement_m: f64,
    /// The ratios of [`ratio_row`], named by [`response_names`].
    pub ratios: Vec<(String, f64)>,
    /// What the solver did on the run on bearings (steps, events,
    /// exponentials), when it reports it.
    pub stats: Option<SolverStats>,
}

/// The inputs of [`parametric`], together.
pub struct ParametricStudy<'a> {
    /// The frame.
    pub building: &'a model::Building,
    /// How the building on bearings is damped.
    pub damping: frame::IsolatedDamping,
    /// The bearing designs.
    pub designs: &'a [Design],
    /// The records, by name.
    pub records: &'a [(String, motion::Record)],
    /// The time-step reduction of every record (>= 1).
    pub compression: f64,
    /// The readings of the ratios.
    pub readings: &'a StudyReadings,
    /// The solver of the runs on bearings.
    pub method: Method,
}

/// The parametric study of Section 5.2 on any building: every record
/// (name, record; its time step divided by `compression`) on the fixed
/// base and on each design, in parallel, as ratio rows in record-major
/// order, telling `progress` of each run done (records x (designs + the
/// fixed base); `Progress::NONE` for none).
pub fn parametric(study: &ParametricStudy, progress: Progress) -> Result<Vec<StudyRow>, StudyError> {
    let ParametricStudy { building, damping, designs, records, compression, readings, method } = *study;
    if !(compression.is_finite() && compression >= 1.0) {
        return Err(StudyError::Input(format!("the compression must be >= 1, got {compression}")));
    }
    let disc = model::equations::Discretisation::Levels;
    let fixed = building.fixed(disc)?;
    let iso: Vec<Structure> =
        designs.iter().map(|d| building.on_bearings(d.bearing, damping, disc)).collect::<Result<_, _>>()?;
    let mut jobs = Vec::new();
    for (_, r) in records {
        let dt = r.dt_s / compression;
        jobs.push(Job { structure: &fixed, dt_s: dt, accel_m_s2: &r.accel_m_s2 });
        jobs.extend(iso.iter().map(|s| Job { structure: s, dt_s: dt, accel_m_s2: &r.accel_m_s2 }));
    }
    let results = run_all(&jobs, method, progress);
    let per = designs.len() + 1;
    let mut rows = Vec::new();
    for (ri, (name, r)) in records.iter().enumerate() {
        let f = results[ri * per].as_ref().map_err(|e| StudyError::Run {
            record: name.clone(),
            design: "fixed base".into(),
            reason: e.to_string(),
        })?;
        let pgd_rec = motion::peak_ground_motion(r).pgd_m;
        for (di, d) in designs.iter().enumerate() {
            let p = results[ri * per + 1 + di].as_ref().map_err(|e| StudyError::Run {
                record: name.clone(),
                design: d.label.clone(),
                reason: e.to_string(),
            })?;
            rows.push(StudyRow {
                record: name.clone(),
                design: d.label.clone(),
                base_displacement_m: p.base_displacement_m,
                ratios: ratio_row(f, p, f.base_absolute_displacement_m, pgd_rec, readings),
                stats: p.stats,
            });
        }
    }
    Ok(rows)
}

/// Why a study could not be run.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// An input outside its range.
    #[error("{0}")]
    Input(String),
    /// The building could not be made into a structure.
    #[error(transparent)]
    Model(#[from] model::ModelError),
    /// A simulation failed: which record, which design, and why.
    #[error("{record}, {design}: {reason}")]
    Run {
        /// The record's name.
        record: String,
        /// The design's label (or "fixed base").
        design: String,
        /// The solver's error.
        reason: String,
    },
}

#[cfg(test)]
mod tests {
    use super::*;
    use dynamics::simulate;

    fn sdof() -> Structure {
        Structure::single_dof(2.0, 1.2, 800.0, None)
    }

    #[test]
    fn linear_peaks_match_the_integrator() {
        // The exact discretisation and TR-BDF2 agree on a linear oscillator.
        let s = sdof();
        let dt = 0.01;
        let a: Vec<f64> = (0..500).map(|i| ((i as f64) * dt * 9.0).sin() * 2.0).collect();
        let exact = linear_peaks(&s, dt, &a).unwrap();
        let ground = GroundMotion::Sampled { dt_s: dt, accel_m_s2: a.clone() };
        let times: Vec<f64> = (0..a.len()).map(|i| i as f64 * dt).collect();
        let tol = dynamics::Tolerances { rtol: 1e-9, atol: 1e-12, ..dynamics::Tolerances::default() };
        let r = simulate(&s, &ground, &InitialState::rest(1), &times, Method::TrBdf2(tol), dynamics::Progress::NONE)
            .unwrap();
        let peak_u = r.u_m[0].iter().map(|u| u.abs()).fold(0.0, f64::max);
        assert!(
            (exact.floor_displacement_m[0] - peak_u).abs() < 1e-6 * peak_u,
            "{} vs {peak_u}",
            exact.floor_displacement_m[0]
        );
        // The event-driven solver without a bearing is the same exact solution (to round-off).
        let r = simulate(&s, &ground, &InitialState::rest(1), &times, Method::Exact, dynamics::Progress::NONE).unwrap();
        let peak_exact = r.u_m[0].iter().map(|u| u.abs()).fold(0.0, f64::max);
        assert!((exact.floor_displacement_m[0] - peak_exact).abs() < 1e-12 * peak_u, "{peak_exact} vs {peak_u}");
        // For one storey the inertial shear is m |a_abs|.
        assert!((exact.shear_inertial_n[0] - 2.0 * exact.floor_acceleration_m_s2[0]).abs() < 1e-9);
    }

    fn peak_values(p: &Peaks) -> Vec<f64> {
        let mut v = vec![p.base_displacement_m, p.base_absolute_displacement_m];
        for block in [&p.floor_displacement_m, &p.floor_acceleration_m_s2, &p.shear_inertial_n, &p.shear_elastic_n] {
            v.extend(block);
        }
        v
    }

    /// The peaks taken as the solver streams its samples are those of the
    /// stored response: to the bit for TR-BDF2 (the same samples, the same
    /// product), to round-off for the exact solver.
    #[test]
    fn streamed_peaks_are_the_stored_responses() {
        use bearing::{BearingParams, FrictionModel};
        let (mb, m1, k) = (3.0, 7.0, 4.0e4);
        let b = BearingParams {
            theta_rad: 5f64.to_radians(),
            mu_r: 0.005,
            sliding_force_n: 0.0,
            d_m: 1.2e-3,
            carried_mass_kg: mb + m1,
            friction: FrictionModel::PreSlip,
            sliding_friction: FrictionModel::PreSlip,
        };
        let s = Structure {
            mass: nalgebra::DMatrix::from_diagonal(&DVector::from_vec(vec![mb, m1])),
            damping: nalgebra::DMatrix::from_row_slice(2, 2, &[0.4, -0.4, -0.4, 0.4]),
            stiffness: nalgebra::DMatrix::from_row_slice(2, 2, &[k, -k, -k, k]),
            gamma: DVector::from_element(2, 1.0),
            bearing: Some((0, b)),
        };
        let dt = 0.01;
        let a: Vec<f64> = (0..600).map(|i| 3.0 * ((i as f64) * dt * 7.0).sin()).collect();
        let ground = GroundMotion::Sampled { dt_s: dt, accel_m_s2: a.clone() };
        let times: Vec<f64> = (0..a.len()).map(|i| i as f64 * dt).collect();
        let tol = dynamics::Tolerances { rtol: 1e-6, atol: 1e-9, ..dynamics::Tolerances::default() };
        for method in [Method::Exact, Method::TrBdf2(tol)] {
            let streamed = isolated_peaks(&s, dt, &a, method).unwrap();
            let r = dynamics::simulate_without_energy(&s, &ground, &InitialState::rest(2), &times, method).unwrap();
            let stored = response_peaks(&s, &r, &ground_displacement(dt, &a));
            if let Method::Exact = method {
                // The exact solver's outputs come from its regions' rows,
                // the stored response's from each sample: round-off apart.
                assert_eq!(streamed.stats, stored.stats);
                let (a, b) = (peak_values(&streamed), peak_values(&stored));
                for (x, y) in a.iter().zip(&b) {
                    assert!((x - y).abs() <= 1e-12 * x.abs().max(1e-30), "{method}: {a:?} against {b:?}");
                }
            } else {
                assert_eq!(streamed, stored, "{method}");
            }
            assert!(streamed.base_displacement_m > 0.0 && streamed.shear_elastic_n[0] > 0.0, "{method}: {streamed:?}");
        }
    }

    #[test]
    fn results_do_not_depend_on_the_thread_count() {
        // Jobs that differ: bearings (TR-BDF2, nonlinear) and fixed bases,
        // records of different lengths and amplitudes, so that every result
        // is different, the jobs take different times, and a result landing
        // in another job's place would show.
        use bearing::{BearingParams, FrictionModel};
        let m = 7.58;
        let b = BearingParams {
            theta_rad: 5f64.to_radians(),
            mu_r: 0.005,
            sliding_force_n: 0.0,
            d_m: 1.2e-3,
            carried_mass_kg: m,
            friction: FrictionModel::PreSlip,
            sliding_friction: FrictionModel::PreSlip,
        };
        let isolated = Structure::single_dof(m, 0.0, 0.0, Some(b));
        let fixed = sdof();
        let records: Vec<Vec<f64>> = (0..8)
            .map(|k| {
                (0..(150 + 90 * k))
                    .map(|i| (1.0 + 0.7 * k as f64) * ((i as f64) * (0.21 + 0.03 * k as f64)).sin())
                    .collect()
            })
            .collect();
        let jobs: Vec<Job> = records
            .iter()
            .enumerate()
            .map(|(k, a)| Job { structure: if k % 4 == 3 { &fixed } else { &isolated }, dt_s: 0.01, accel_m_s2: a })
            .collect();
        let method = Method::Exact;
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| run_all(&jobs, method, Progress::NONE));
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
            .install(|| run_all(&jobs, method, Progress::NONE));
        let one: Vec<Peaks> = one.into_iter().map(Result::unwrap).collect();
        let two: Vec<Peaks> = two.into_iter().map(Result::unwrap).collect();
        assert_eq!(one, two);
        // Each result is its own job's, run alone.
        for (k, j) in jobs.iter().enumerate() {
            let alone = match j.structure.bearing {
                None => linear_peaks(j.structure, j.dt_s, j.accel_m_s2),
                Some(_) => isolated_peaks(j.structure, j.dt_s, j.accel_m_s2, method),
            };
            assert_eq!(alone.unwrap(), two[k], "job {k}");
        }
        // The test can fail: the results differ pairwise, so any reordering
        // would be caught by the comparisons above.
        for a in 0..one.len() {
            for b in a + 1..one.len() {
                assert_ne!(one[a], one[b], "jobs {a} and {b} give the same peaks");
            }
        }
        assert!(
            one.iter().filter(|p| p.stats.is_some()).all(|p| p.stats.as_ref().unwrap().steps > 0),
            "the isolated jobs ran TR-BDF2"
        );
    }
}
