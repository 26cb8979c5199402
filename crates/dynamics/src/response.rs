//! Runs of Eq. (1): which integrator ([`Method`]), the response at the
//! output times ([`Response`], [`Sample`]) with its energy balance, and
//! [`simulate`] and its variants over the solvers of the `ode` crate
//! (the exact solver through [`crate::regions`], the others through
//! [`crate::structure::System`]'s right-hand side).

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::excitation::GroundMotion;
use crate::regions::Regions;
use crate::structure::{InitialState, Structure, System};
use ode::explicit;
use ode::fixed_size;
use ode::trbdf2;
use ode::{OdeSystem, Progress, SolveError, SolverStats, Steps, Tolerances};

/// Which integrator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Method {
    /// The exact, event-driven solution of the piecewise-linear equations
    /// (`ode::piecewise`, the regions in `regions.rs`): no tolerance, the
    /// default of every run on bearings.
    Exact,
    /// TR-BDF2, adaptive (the paper's ode23tb).
    TrBdf2(Tolerances),
    /// The paper's integrator as Matlab documents ode23tb
    /// (`ode::ode23tb`): its defaults, error test and MaxStep, its Jacobian
    /// by differences, the record interpolated inside f. A reading of how
    /// the paper's numbers were computed, never the default.
    Ode23tb(ode::ode23tb::Options),
    /// Dormand-Prince 5(4), adaptive (ode45).
    Dopri5(Tolerances),
    /// Classical RK4 with a fixed step.
    Rk4 {
        /// The step, s.
        h_s: f64,
    },
}

/// `exactly (event-driven, region by region)` or `by TR-BDF2 (rtol 1e-6,
/// atol 1e-9)`: how a report says a run was solved.
impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Method::Exact => write!(f, "exactly (event-driven, region by region of the piecewise-linear laws)"),
            Method::TrBdf2(t) => write!(f, "by TR-BDF2 (rtol {:.0e}, atol {:.0e})", t.rtol, t.atol),
            Method::Ode23tb(o) => {
                write!(f, "by ode23tb as Matlab documents it (RelTol {:.0e}, AbsTol {:.0e})", o.rel_tol, o.abs_tol)
            }
            Method::Dopri5(t) => write!(f, "by Dormand-Prince 5(4) (rtol {:.0e}, atol {:.0e})", t.rtol, t.atol),
            Method::Rk4 { h_s } => write!(f, "by RK4 at a fixed step of {h_s:e} s"),
        }
    }
}

/// The response at the output times.
#[derive(Debug, Clone, Serialize)]
pub struct Response {
    /// The output times, s.
    pub t_s: Vec<f64>,
    /// Displacement relative to the ground, m: one history per DOF
    /// (`u_m[dof][sample]`), like the other per-DOF fields.
    pub u_m: Vec<Vec<f64>>,
    /// Velocity relative to the ground, m/s.
    pub v_m_s: Vec<Vec<f64>>,
    /// Absolute acceleration u'' + Gamma u_g'', m/s^2.
    pub a_abs_m_s2: Vec<Vec<f64>>,
    /// Acceleration relative to the ground, m/s^2.
    pub a_rel_m_s2: Vec<Vec<f64>>,
    /// Bearing force H, N (zero without a bearing).
    pub bearing_force_n: Vec<f64>,
    /// Auxiliary variable y, m.
    pub aux_m: Vec<f64>,
    /// The energy balance at each output time (empty for
    /// [`simulate_without_energy`]).
    pub energy: Vec<EnergyBalance>,
    /// The solver's counters.
    pub stats: SolverStats,
    /// Every accepted step size, s.
    pub step_sizes_s: Vec<f64>,
}

/// The energy balance at one instant, J: initial + input = kinetic + strain
/// + viscous + bearing stored + friction dissipated, all relative to the ground.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct EnergyBalance {
    /// Energy held at the start (kinetic, strain and bearing stored).
    pub initial_j: f64,
    /// Work of the effective earthquake force -M Gamma u_g'' on u'.
    pub input_j: f64,
    /// Kinetic energy 0.5 u'^T M u'.
    pub kinetic_j: f64,
    /// Strain energy 0.5 u^T K u.
    pub strain_j: f64,
    /// Energy dissipated by viscous damping, the integral of u'^T C u'.
    pub viscous_j: f64,
    /// Potential of the restoring force plus the pre-slip spring's energy.
    pub bearing_stored_j: f64,
    /// Energy dissipated by the bearing's friction (its work less what it stores).
    pub friction_dissipated_j: f64,
    /// initial + input - (all the others).
    pub residual_j: f64,
}

/// Integrates the structure from `init` and returns the response at
/// `t_out`, telling `progress` after each step how many of `t_out` are done
/// (a long run's progress line; `Progress::NONE` for none: the response is
/// the same to the bit).
pub fn simulate(
    structure: &Structure,
    ground: &GroundMotion,
    init: &InitialState,
    t_out: &[f64],
    method: Method,
    progress: Progress,
) -> Result<Response, SolveError> {
    collect(&System::new(structure, ground)?, init, t_out, method, progress)
}

/// [`simulate`] without the energy integrals, for runs that need only the
/// response: the same response to the bit, and `Response::energy` empty.
pub fn simulate_without_energy(
    structure: &Structure,
    ground: &GroundMotion,
    init: &InitialState,
    t_out: &[f64],
    method: Method,
) -> Result<Response, SolveError> {
    collect(&System::without_energy(structure, ground)?, init, t_out, method, Progress::NONE)
}

/// The outputs y = `rows` [u; v; a_abs] (u in m, v in m/s, a_abs the
/// absolute acceleration in m/s^2; `rows` has 3 n columns) of a run
/// without the energy integrals, handed to `each` as (t, y) at each of
/// `t_out` and none stored (the peak studies). The exact solver works y out
/// as one product with its region's output rows, the other methods from
/// each [`Sample`]: the same quantities, to round-off. `cache`: the exact
/// solver's regions of earlier runs (a study's runs of one structure; the
/// same outputs and statistics, to the bit); the other methods ignore it.
#[allow(clippy::too_many_arguments)]
pub fn simulate_outputs_in(
    cache: &mut ode::piecewise::Cache,
    structure: &Structure,
    ground: &GroundMotion,
    init: &InitialState,
    t_out: &[f64],
    method: Method,
    rows: &DMatrix<f64>,
    each: &mut dyn FnMut(f64, &[f64]),
) -> Result<Steps, SolveError> {
    let sys = System::without_energy(structure, ground)?;
    let n = sys.n;
    if rows.ncols() != 3 * n {
        return Err(SolveError::Invalid(format!(
            "output rows must have {} columns (u, v and a_abs of {n} DOFs), not {}",
            3 * n,
            rows.ncols()
        )));
    }
    if let Method::Exact = method {
        let x0 = sys.initial(init)?.rows(0, 2 * n + 1).into_owned();
        let t0 = t_out.first().copied().unwrap_or(0.0);
        let regions = Regions::with_outputs(&sys, rows);
        return ode::piecewise::solve_each_in(cache, &regions, t0, &x0, t_out, Progress::NONE, &mut |t, _, y| {
            each(t, y)
        });
    }
    let (mut uva, mut y, rect) = (vec![0.0; 3 * n], vec![0.0; rows.nrows()], fixed_size::Rect::new(rows));
    integrate(&sys, init, t_out, method, Progress::NONE, cache, &mut |s: &Sample| {
        uva[..n].copy_from_slice(s.u_m);
        uva[n..2 * n].copy_from_slice(s.v_m_s);
        uva[2 * n..].copy_from_slice(s.a_abs_m_s2);
        rect.mul(&uva, &mut y);
        each(s.t_s, &y);
    })
}

/// One output sample of a run, as the integration hands it over; every
/// per-DOF slice in DOF order.
#[derive(Debug)]
pub struct Sample<'a> {
    /// The output time, s.
    pub t_s: f64,
    /// Displacement relative to the ground, m.
    pub u_m: &'a [f64],
    /// Velocity relative to the ground, m/s.
    pub v_m_s: &'a [f64],
    /// Acceleration relative to the ground, m/s^2.
    pub a_rel_m_s2: &'a [f64],
    /// Absolute acceleration u'' + Gamma u_g'', m/s^2.
    pub a_abs_m_s2: &'a [f64],
    /// Bearing force H, N (zero without a bearing).
    pub bearing_force_n: f64,
    /// Auxiliary variable y, m.
    pub aux_m: f64,
    /// The energy balance (None without the energy integrals).
    pub energy: Option<EnergyBalance>,
}

/// Turns the solver's states into [`Sample`]s: the one place the output
/// quantities are worked out from a state, for a stored response and a
/// streamed one alike.
struct Sampler<'s, 'a> {
    sys: &'s System<'a>,
    dx: DVector<f64>,
    a_abs: Vec<f64>,
    scratch: Vec<f64>,
    /// The energy held at the first sample, and the bearing's part of it.
    start: Option<(f64, f64)>,
}

impl<'s, 'a> Sampler<'s, 'a> {
    fn new(sys: &'s System<'a>) -> Self {
        let n = sys.n;
        Sampler { sys, dx: DVector::zeros(sys.dim()), a_abs: vec![0.0; n], scratch: vec![0.0; n], start: None }
    }

    /// The sample of state `x` (with its quadratures) at `t`.
    fn sample<'b>(&'b mut self, t: f64, x: &'b [f64]) -> Sample<'b> {
        let (sys, n) = (self.sys, self.sys.n);
        // The state rates only: the energy integrals' rates are not outputs.
        let ag = sys.ground.accel(t);
        let h = sys.rates_under(ag, x, self.dx.as_mut_slice());
        let a_rel = &self.dx.as_slice()[n..2 * n];
        for (d, a) in self.a_abs.iter_mut().enumerate() {
            *a = a_rel[d] + sys.s.gamma[d] * ag;
        }
        let energy = if sys.energy { Some(self.energy(x)) } else { None };
        Sample {
            t_s: t,
            u_m: &x[..n],
            v_m_s: &x[n..2 * n],
            a_rel_m_s2: &self.dx.as_slice()[n..2 * n],
            a_abs_m_s2: &self.a_abs,
            bearing_force_n: h,
            aux_m: x[2 * n],
            energy,
        }
    }

    fn energy(&mut self, x: &[f64]) -> EnergyBalance {
        let (sys, n) = (self.sys, self.sys.n);
        let (u, v) = (&x[..n], &x[n..2 * n]);
        let scratch = &mut self.scratch;
        // 0.5 z^T A z, without temporaries (this runs at every output sample).
        let mut half_quadratic = |a: &DMatrix<f64>, z: &[f64]| {
            scratch.fill(0.0);
            sys.product(a, z, 1.0, scratch);
            0.5 * scratch.iter().zip(z).map(|(a, z)| a * z).sum::<f64>()
        };
        let kinetic = half_quadratic(&sys.s.mass, v);
        let strain = half_quadratic(&sys.s.stiffness, u);
        let stored = match &sys.s.bearing {
            Some((dof, b)) => b.restoring_potential_j(x[*dof]) + b.preslip_energy_j(x[2 * n]),
            None => 0.0,
        };
        let (initial, stored0) = *self.start.get_or_insert((kinetic + strain + stored, stored));
        let (input, viscous, bearing_work) = (x[2 * n + 1], x[2 * n + 2], x[2 * n + 3]);
        // The bearing's work is the change of what it stores plus what friction dissipates.
        let friction = bearing_work - (stored - stored0);
        EnergyBalance {
            initial_j: initial,
            input_j: input,
            kinetic_j: kinetic,
            strain_j: strain,
            viscous_j: viscous,
            bearing_stored_j: stored,
            friction_dissipated_j: friction,
            residual_j: initial + input - (kinetic + strain + viscous + stored + friction),
        }
    }
}

/// Runs `method` on `sys`, handing each output to `each` as a [`Sample`]
/// (the exact solver with the regions of `cache`).
fn integrate(
    sys: &System,
    init: &InitialState,
    t_out: &[f64],
    method: Method,
    progress: Progress,
    cache: &mut ode::piecewise::Cache,
    each: &mut dyn FnMut(&Sample),
) -> Result<Steps, SolveError> {
    let x0 = sys.initial(init)?;
    let t0 = t_out.first().copied().unwrap_or(0.0);
    let mut sampler = Sampler::new(sys);
    let mut hand = |t: f64, x: &[f64], _: &[f64]| each(&sampler.sample(t, x));
    let sol = match method {
        Method::Exact => {
            // The quadratures start at zero inside the solver.
            let x0 = x0.rows(0, 2 * sys.n + 1).into_owned();
            let regions = Regions::new(sys);
            return ode::piecewise::solve_each_in(cache, &regions, t0, &x0, t_out, progress, &mut hand);
        }
        Method::TrBdf2(tol) => trbdf2::solve(sys, t0, &x0, t_out, &tol, progress)?,
        Method::Ode23tb(opts) => {
            return ode::ode23tb::solve_each(sys, t0, &x0, t_out, &opts, progress, &mut |t, x| hand(t, x, &[]));
        }
        Method::Dopri5(tol) => explicit::dopri5(sys, t0, &x0, t_out, &tol, progress)?,
        Method::Rk4 { h_s } => explicit::rk4_fixed(sys, t0, &x0, t_out, h_s, progress)?,
    };
    for (t, x) in sol.t.iter().zip(&sol.x) {
        hand(*t, x.as_slice(), &[]);
    }
    Ok(Steps { stats: sol.stats, step_sizes: sol.step_sizes })
}

/// The run of `method` on `sys`, stored as a [`Response`].
fn collect(
    sys: &System,
    init: &InitialState,
    t_out: &[f64],
    method: Method,
    progress: Progress,
) -> Result<Response, SolveError> {
    let (n, len) = (sys.n, t_out.len());
    // Not vec![Vec::with_capacity(..); n]: a clone keeps the length, not the capacity.
    let per_dof = || (0..n).map(|_| Vec::with_capacity(len)).collect::<Vec<_>>();
    let mut r = Response {
        t_s: Vec::with_capacity(len),
        u_m: per_dof(),
        v_m_s: per_dof(),
        a_abs_m_s2: per_dof(),
        a_rel_m_s2: per_dof(),
        bearing_force_n: Vec::with_capacity(len),
        aux_m: Vec::with_capacity(len),
        energy: Vec::with_capacity(if sys.energy { len } else { 0 }),
        stats: SolverStats::default(),
        step_sizes_s: Vec::new(),
    };
    let steps =
        integrate(sys, init, t_out, method, progress, &mut ode::piecewise::Cache::default(), &mut |s: &Sample| {
            r.t_s.push(s.t_s);
            for d in 0..n {
                r.u_m[d].push(s.u_m[d]);
                r.v_m_s[d].push(s.v_m_s[d]);
                r.a_rel_m_s2[d].push(s.a_rel_m_s2[d]);
                r.a_abs_m_s2[d].push(s.a_abs_m_s2[d]);
            }
            r.bearing_force_n.push(s.bearing_force_n);
            r.aux_m.push(s.aux_m);
            r.energy.extend(s.energy);
        })?;
    (r.stats, r.step_sizes_s) = (steps.stats, steps.step_sizes);
    Ok(r)
}

impl Response {
    /// The history of one DOF's absolute acceleration, m/s^2.
    pub fn a_abs_of(&self, dof: usize) -> &[f64] {
        &self.a_abs_m_s2[dof]
    }

    /// The history of one DOF's displacement relative to the ground, m.
    pub fn u_of(&self, dof: usize) -> &[f64] {
        &self.u_m[dof]
    }

    /// Largest |energy residual| relative to the largest energy put in or
    /// held at any time (0 when nothing moves; NaN when the run did not
    /// carry the energy integrals, [`simulate_without_energy`]).
    pub fn energy_closure(&self) -> f64 {
        let scale = self
            .energy
            .iter()
            .map(|e| (e.initial_j + e.input_j.abs()).max(e.kinetic_j + e.strain_j + e.bearing_stored_j))
            .fold(0.0, f64::max);
        if self.energy.is_empty() {
            return f64::NAN;
        }
        let worst = self.energy.iter().map(|e| e.residual_j.abs()).fold(0.0, f64::max);
        if scale > 0.0 { worst / scale } else { worst }
    }
}
