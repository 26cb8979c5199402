//! Exact, event-driven solution of piecewise-linear systems.
//!
//! A [`PiecewiseLinear`] system is linear inside each of a few regions,
//! x' = A_r x + B_r w, under an input w that is itself the state of a linear
//! system between breakpoints, w' = S w (a constant, a ramp between the
//! samples of a record, a harmonic), and leaves a region when a component of
//! x crosses a level ([`Surface`]). Within a region the augmented state
//! z = [x; w] obeys z' = M z, so it advances exactly by exp(M h); nothing is
//! approximated but round-off and the detection of an event (below).
//!
//! How a step from t_a to t_b between two breakpoints or outputs is taken:
//!
//! - It is cut into q sub-steps of L = h / q with rho(M) L <= 1 (rho the
//!   spectral radius), and exp(M L) is computed once per region and step
//!   length (scaling and squaring with a Padé approximant, nalgebra's
//!   `exp`, which assumes no diagonalisable M: the free-floating regions
//!   of a bearing, with a double zero eigenvalue, are as exact as the
//!   others) and reused for every step of that length, in this run and, in
//!   a [`Cache`], in later runs of the same regions.
//! - A step in which no surface comes near is one product with
//!   exp(M h) = exp(M L)^q. Each surface g = sign (x_c - level) of the
//!   region is checked: a crossing is certain when g ends above its
//!   resolution, and suspected when the cubic through g and g' at the
//!   sub-step's ends comes within 1 % of g's variation of it (with
//!   rho L <= 1 the cubic is off g by at most (rho L)^4 / 384 of that
//!   variation); the whole step's own ends are tried first with q^4 times
//!   that margin, and only a step they cannot clear is checked sub-step by
//!   sub-step.
//! - A certain or suspected crossing is located on the Taylor series of the
//!   exact solution from the sub-step's start, z(s) = sum (M s)^k z / k!,
//!   which with rho L <= 1 converges to round-off in some 20 terms: g is
//!   then a polynomial, its first root is bracketed on 16 points and
//!   refined by safeguarded Newton to a relative 1e-15 of the sub-step.
//! - At the event the state is carried across exactly, the system puts it
//!   on what the next region holds fixed ([`PiecewiseLinear::enter`]), and
//!   the rest of the sub-step is again a Taylor piece in the new region.
//!
//! Quadratures of quadratic forms of z (energy integrals) are exact as well:
//! over a sub-step, z^T W z with W = int_0^L exp(M s)^T Q exp(M s) ds from
//! Van Loan's block exponential (Van Loan 1978, Theorem 1), over a whole
//! step W(h) by doubling from W(L); over a Taylor piece, Gauss-Legendre on
//! the series (exact to its degree 19).
//!
//! Sources: Moler & Van Loan, "Nineteen dubious ways to compute the
//! exponential of a matrix, twenty-five years later" (SIAM Review 45, 2003)
//! for the exponential; Van Loan, "Computing integrals involving the
//! matrix exponential" (IEEE TAC 23, 1978); event location on an exact
//! dense solution as in Hairer, Nørsett & Wanner, Solving ODEs I, II.6.

use std::collections::HashMap;

use nalgebra::{DMatrix, DVector};

mod checks;
mod quadrature;
mod whole;

use checks::{SUBSTEP_MARGIN, crossing_suspected, first_root};
use quadrature::{quadratic, series_quadratics, van_loan};
use whole::{Whole, whole_step};

use crate::fixed_size::{self, Dot, MaxAbs, MulTo};
use crate::system::{Progress, Solution, SolveError, SolverStats, Steps};

/// A level of one state component whose crossing ends a region: the region
/// holds while g = sign (`x[component]` - level) <= 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// The index of the component in x.
    pub component: usize,
    /// The level, in the component's unit.
    pub level: f64,
    /// +1: the region ends when the component rises through the level; -1:
    /// when it falls through it.
    pub sign: f64,
    /// How far past the level (component's unit) counts as a crossing:
    /// below it, a departure is round-off.
    pub resolution: f64,
    /// The region after the crossing.
    pub next: u32,
    /// Which kind of event this is, an index into
    /// [`SolverStats::events_by_kind`] (below its length).
    pub kind: usize,
}

/// x' = A_r x + B_r w in region r, w' = S w between breakpoints.
pub trait PiecewiseLinear {
    /// Number of components of x.
    fn dim(&self) -> usize;
    /// Number of components of the input's state w.
    fn input_dim(&self) -> usize;
    /// The region x lies in (any convention on a surface: a state outside
    /// the region by more than a surface's resolution is moved on at once).
    fn region_of(&self, x: &[f64]) -> u32;
    /// [A_r | B_r]: dim() rows, dim() + input_dim() columns.
    fn dynamics(&self, region: u32) -> DMatrix<f64>;
    /// The surfaces that end the region.
    fn surfaces(&self, region: u32) -> Vec<Surface>;
    /// S of w' = S w (input_dim() square).
    fn input_dynamics(&self) -> DMatrix<f64>;
    /// Writes w just after time `t_s` (s) into `w`.
    fn input_at(&self, t_s: f64, w: &mut [f64]);
    /// The first time after `t_s` where w must be reset (a sample of a
    /// record), s; `None` when there is none.
    fn next_breakpoint(&self, t_s: f64) -> Option<f64>;
    /// Puts x exactly on what `region` holds fixed, on entering it (a
    /// saturated variable onto its saturation level, say).
    fn enter(&self, _region: u32, _x: &mut [f64]) {}
    /// How many quadratures int z^T Q_k z dt are carried (appended to x in
    /// the solution).
    fn quadratures(&self) -> usize {
        0
    }
    /// The forms Q_k in `region` (quadratures() of them, each
    /// (dim() + input_dim()) square).
    fn quadratic_forms(&self, _region: u32) -> Vec<DMatrix<f64>> {
        Vec::new()
    }
    /// The rows C_r of outputs y = C_r z handed over with each x (any
    /// number of rows, dim() + input_dim() columns): quantities linear in
    /// the state and the input within a region, worked out by one product
    /// per output; `ab` is the region's [A_r | B_r] (rates are often among
    /// the outputs). None by default.
    fn outputs(&self, _region: u32, _ab: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::zeros(0, self.dim() + self.input_dim())
    }
}

/// Events allowed in one step before the solve stops (a Zeno sequence).
pub const MAX_EVENTS_PER_STEP: usize = 10_000;

/// A region's augmented matrix and what the event checks need of it.
struct RegionData {
    /// M = [[A, B], [0, S]].
    m: DMatrix<f64>,
    /// Its spectral radius, 1/s.
    rho: f64,
    surfaces: Vec<Surface>,
    /// The components the surfaces watch, each once (the two levels +-d of
    /// one component share it), and per surface the index of its own.
    probes: Vec<Probe>,
    probe_of: Vec<usize>,
    forms: Vec<DMatrix<f64>>,
    /// The output rows C_r, and in the form of the product at each output.
    outputs: DMatrix<f64>,
    output_rect: fixed_size::Rect,
}

/// The most sub-steps one output step may take: 2^16 keeps a region's
/// inner rows (2 q rows of the state's size per surface) to megabytes,
/// and is over 10^4 times what `init`'s frames need (q = 2 for 4 and for
/// 100 storeys under a record sampled at 0.005 s, measured 2026-12-22).
pub const MAX_SUBSTEPS: usize = 1 << 16;

/// A watched component and its rate row of M (g' = sign row . z),
/// evaluated at both ends of every step.
struct Probe {
    component: usize,
    rate: Rate,
}

/// A rate row of M.
struct Rate {
    /// The row, length p.
    row: Vec<f64>,
    /// Its one non-zero (column, value) when it has one (u' = v).
    single: Option<(usize, f64)>,
    /// row . z for rows of this length.
    dot: Dot,
}

impl Rate {
    fn of(row: Vec<f64>) -> Rate {
        let mut nonzero = row.iter().enumerate().filter(|(_, v)| **v != 0.0);
        let single = match (nonzero.next(), nonzero.next()) {
            (Some((j, v)), None) => Some((j, *v)),
            _ => None,
        };
        let dot = fixed_size::dot_for(row.len());
        Rate { row, single, dot }
    }

    /// row . z: a single term read off, the others summed in four
    /// interleaved sums ([`fixed_size::dot_for`]).
    fn at(&self, z: &[f64]) -> f64 {
        match self.single {
            Some((j, v)) => v * z[j],
            None => (self.dot)(&self.row, z),
        }
    }
}

/// exp(M L) and the quadrature matrices over a sub-step of a region.
struct SubStep {
    /// The index of the region's data.
    region: usize,
    q: usize,
    l: f64,
    /// Column-major exp(M L).
    phi: Vec<f64>,
    /// Column-major W_k(L).
    w: Vec<Vec<f64>>,
    /// The whole step at once: exp(M h) = exp(M L)^q, W_k(h), and per
    /// surface the rows that give its g and g' at the q - 1 inner points
    /// of the sub-step grid (g_j = sign V_j z, g'_j = sign D_j z), so that
    /// a step in which nothing comes near a surface costs one product.
    whole: Whole,
}

/// What the solver works out per region and per region and step length
/// (the spectral radius, exp(M L), the inner rows, W(L)), kept from run to
/// run: runs of the same structure on the same bearing share their regions'
/// M whatever the record, and records of the same time step their
/// sub-steps (a Table 2 design's six records, two time steps). A region is
/// reused only when its M, surfaces and forms are those of the run's, and a
/// sub-step only when its length is, bit for bit: a run's result does not
/// depend on what ran before it, nor do its statistics, which count what
/// the run needs, not what it found.
#[derive(Default)]
pub struct Cache {
    regions: Vec<RegionData>,
    /// Regions by a hash of their M, surfaces and forms.
    by_hash: HashMap<u64, Vec<usize>>,
    substeps: Vec<SubStep>,
    /// Sub-steps by region data index and the bits of their step length.
    substep_index: HashMap<(usize, u64), usize>,
}

impl Cache {
    /// The most regions kept: past it the cache starts again (a study's
    /// runs of one structure need nine or 27).
    pub const MAX_REGIONS: usize = 256;
}

/// The solver's state: the region data computed so far and the counters.
struct Solver<'a, S: PiecewiseLinear + ?Sized> {
    sys: &'a S,
    nx: usize,
    p: usize,
    s_in: DMatrix<f64>,
    cache: &'a mut Cache,
    /// The run's regions in the cache.
    region_index: HashMap<u32, usize>,
    /// The run's sub-steps in the cache, by region and step length (0.1 ps).
    run_substeps: HashMap<(u32, u64), usize>,
    /// The last sub-step looked up (most steps have the previous one's).
    last: Option<((u32, u64), usize)>,
    /// exp(M L) z, scratch.
    scratch: Vec<f64>,
    /// g and g' at the inner points of a whole step, scratch.
    inner: Vec<f64>,
    /// y = A x for p x p matrices (fixed-size when p is small).
    mul: MulTo,
    /// max |z_i| for z of length p, and a Taylor term with its maximum.
    max_abs: MaxAbs,
    term: fixed_size::MulScaleMax,
    /// The whole step's check, scratch.
    checks: Vec<f64>,
    stats: SolverStats,
    /// Taylor terms of the current piece, scratch.
    terms: Vec<Vec<f64>>,
}

/// What [`solve_each`] hands each output to: (t in s, x with the
/// quadratures appended, the outputs y).
pub type Each<'a> = &'a mut dyn FnMut(f64, &[f64], &[f64]);

/// Solves from x0 at t0 and returns x (with the quadratures appended) at
/// every time of `t_out` (non-decreasing, none before t0).
pub fn solve<S: PiecewiseLinear + ?Sized>(
    sys: &S,
    t0: f64,
    x0: &DVector<f64>,
    t_out: &[f64],
    progress: Progress,
) -> Result<Solution, SolveError> {
    let (mut t, mut x) = (Vec::with_capacity(t_out.len()), Vec::with_capacity(t_out.len()));
    let steps = solve_each(sys, t0, x0, t_out, progress, &mut |ti, xi, _| {
        t.push(ti);
        x.push(DVector::from_column_slice(xi));
    })?;
    Ok(Solution { t, x, stats: steps.stats, step_sizes: steps.step_sizes })
}

/// [`solve`], handing each output (t, x with the quadratures appended, and
/// the outputs y = C_r z of [`PiecewiseLinear::outputs`]) to `each` as it
/// is reached instead of storing the run: a study that wants only peaks
/// keeps no history.
pub fn solve_each<S: PiecewiseLinear + ?Sized>(
    sys: &S,
    t0: f64,
    x0: &DVector<f64>,
    t_out: &[f64],
    progress: Progress,
    each: Each,
) -> Result<Steps, SolveError> {
    solve_each_in(&mut Cache::default(), sys, t0, x0, t_out, progress, each)
}

/// [`solve_each`] with the regions and sub-steps of earlier runs in `cache`
/// (the same result and statistics, to the bit).
///
/// Over a screen: the event-driven loop (regions, their sub-steps, events and outputs share the loop's state); its parts are already `whole`, `checks` and `quadrature`.
pub fn solve_each_in<S: PiecewiseLinear + ?Sized>(
    cache: &mut Cache,
    sys: &S,
    t0: f64,
    x0: &DVector<f64>,
    t_out: &[f64],
    progress: Progress,
    each: Each,
) -> Result<Steps, SolveError> {
    if cache.regions.len() > Cache::MAX_REGIONS {
        *cache = Cache::default();
    }
    let nx = sys.dim();
    if x0.len() != nx {
        return Err(SolveError::Invalid(format!("x0 has {} components, the system {nx}", x0.len())));
    }
    if t_out.iter().any(|t| !t.is_finite()) || t_out.windows(2).any(|w| w[1] < w[0]) || t_out.first() < Some(&t0) {
        return Err(SolveError::Invalid("output times must be finite, non-decreasing and not before t0".into()));
    }
    let s_in = sys.input_dynamics();
    let p = nx + sys.input_dim();
    let mut solver = Solver {
        sys,
        nx,
        p,
        s_in,
        cache,
        region_index: HashMap::new(),
        run_substeps: HashMap::new(),
        last: None,
        scratch: vec![0.0; p],
        inner: Vec::new(),
        mul: fixed_size::mul_to_for(p),
        max_abs: fixed_size::max_abs_for(p),
        term: fixed_size::mul_scale_max_for(p),
        checks: Vec::new(),
        stats: SolverStats::default(),
        terms: Vec::new(),
    };
    let mut z = vec![0.0; p];
    z[..nx].copy_from_slice(x0.as_slice());
    sys.input_at(t0, &mut z[nx..]);
    let mut quad = vec![0.0; sys.quadratures()];
    let mut region = sys.region_of(&z[..nx]);
    region = solver.settle(region, &mut z, t0)?;
    let mut step_sizes = Vec::with_capacity(t_out.len());
    let mut t = t0;
    let mut next = 0;
    // x with the quadratures appended, and y, as handed over.
    let mut xq = vec![0.0; nx + quad.len()];
    let mut y = Vec::new();
    // The region's data index, looked up again only when the region changes.
    let mut data = (region, solver.region(region));
    let finite = fixed_size::all_finite_for(p);
    while next < t_out.len() {
        let target = t_out[next];
        let tiny = 1e-12 * t.abs().max(target.abs()).max(1e-3);
        if target <= t + tiny {
            if data.0 != region {
                data = (region, solver.region(region));
            }
            let outputs = &solver.cache.regions[data.1].output_rect;
            y.resize(outputs.rows(), 0.0);
            outputs.mul(&z, &mut y);
            if quad.is_empty() {
                each(target, &z[..nx], &y);
            } else {
                xq[..nx].copy_from_slice(&z[..nx]);
                xq[nx..].copy_from_slice(&quad);
                each(target, &xq, &y);
            }
            next += 1;
            progress.reached(next, t_out.len());
            continue;
        }
        let t_b = match sys.next_breakpoint(t) {
            Some(b) if b < target - tiny => b,
            _ => target,
        };
        region = solver.advance(region, &mut z, &mut quad, t, t_b)?;
        if !finite(&z) {
            return Err(SolveError::NonFinite { t_s: t_b, h_s: t_b - t });
        }
        step_sizes.push(t_b - t);
        solver.stats.steps += 1;
        t = t_b;
        // Reset the input to its exact value: no drift, and the ramp's new slope at a sample.
        sys.input_at(t, &mut z[nx..]);
    }
    Ok(Steps { stats: solver.stats, step_sizes })
}

impl<S: PiecewiseLinear + ?Sized> Solver<'_, S> {
    /// The index of region r's data, computed on first use.
    fn region(&mut self, r: u32) -> usize {
        if let Some(i) = self.region_index.get(&r) {
            return *i;
        }
        let (sys, nx, p) = (self.sys, self.nx, self.p);
        let ab = sys.dynamics(r);
        let mut m = DMatrix::zeros(p, p);
        m.view_mut((0, 0), (nx, p)).copy_from(&ab);
        m.view_mut((nx, nx), (p - nx, p - nx)).copy_from(&self.s_in);
        let (surfaces, forms, outputs) = (sys.surfaces(r), sys.quadratic_forms(r), sys.outputs(r, &ab));
        let hash = region_hash(&m, &surfaces, &forms, &outputs);
        let cache = &mut *self.cache;
        let found = cache.by_hash.get(&hash).and_then(|candidates| {
            candidates.iter().copied().find(|&i| {
                let c = &cache.regions[i];
                // Slices, not nalgebra's element iterators: a tenth of the instructions.
                let same = |a: &DMatrix<f64>, b: &DMatrix<f64>| a.shape() == b.shape() && a.as_slice() == b.as_slice();
                same(&c.m, &m)
                    && c.surfaces == surfaces
                    && c.forms.len() == forms.len()
                    && c.forms.iter().zip(&forms).all(|(a, b)| same(a, b))
                    && same(&c.outputs, &outputs)
            })
        });
        let i = match found {
            Some(i) => i,
            None => {
                // M is block upper triangular: its eigenvalues are A's and S's.
                let rho = spectral_radius(&m.view((0, 0), (nx, nx)).into_owned()).max(spectral_radius(&self.s_in));
                let (mut probes, mut probe_of) = (Vec::<Probe>::new(), Vec::new());
                for s in &surfaces {
                    let k = probes.iter().position(|p| p.component == s.component).unwrap_or_else(|| {
                        let rate = Rate::of(m.row(s.component).iter().copied().collect());
                        probes.push(Probe { component: s.component, rate });
                        probes.len() - 1
                    });
                    probe_of.push(k);
                }
                let output_rect = fixed_size::Rect::new(&outputs);
                cache.regions.push(RegionData { m, rho, surfaces, probes, probe_of, forms, outputs, output_rect });
                cache.by_hash.entry(hash).or_default().push(cache.regions.len() - 1);
                cache.regions.len() - 1
            }
        };
        self.region_index.insert(r, i);
        i
    }

    /// The index of the sub-step of region `r` for steps of `h_s`, computed
    /// once; an error when the region would need more than
    /// [`MAX_SUBSTEPS`] sub-steps a step.
    fn substep(&mut self, r: u32, h_s: f64) -> Result<usize, SolveError> {
        // Steps equal to within 0.1 ps share the run's first one's
        // exponential: steps between the samples of a record differ by the
        // round-off of the sample times (a few fs at 40 s), which is not a
        // difference of the problem. h_s > 0: adding a half and truncating
        // rounds it (without the libm call `round` is).
        let length = (h_s * 1e13 + 0.5) as u64;
        if let Some((k, i)) = self.last
            && k == (r, length)
        {
            return Ok(i);
        }
        let i = match self.run_substeps.get(&(r, length)) {
            Some(i) => *i,
            None => {
                // The run's first step of this length: from the cache only if
                // an earlier run computed this very length (bit for bit).
                let region = self.region(r);
                let key = (region, h_s.to_bits());
                let cache = &mut *self.cache;
                let i = match cache.substep_index.get(&key) {
                    Some(i) => *i,
                    None => {
                        let data = &cache.regions[region];
                        let substeps = (data.rho * h_s).ceil();
                        if substeps.is_nan() || substeps > MAX_SUBSTEPS as f64 {
                            return Err(SolveError::TooStiff { rho_per_s: data.rho, h_s, substeps, max: MAX_SUBSTEPS });
                        }
                        let q = (substeps as usize).max(1);
                        let l = h_s / q as f64;
                        let phi = (&data.m * l).exp();
                        let w: Vec<Vec<f64>> = data.forms.iter().map(|form| van_loan(&data.m, form, l)).collect();
                        let probes: Vec<(usize, &[f64])> =
                            data.probes.iter().map(|p| (p.component, p.rate.row.as_slice())).collect();
                        let whole = whole_step(&probes, &phi, &w, q);
                        cache.substeps.push(SubStep { region, q, l, phi: phi.as_slice().to_vec(), w, whole });
                        cache.substep_index.insert(key, cache.substeps.len() - 1);
                        cache.substeps.len() - 1
                    }
                };
                self.stats.exponentials += 1 + cache.regions[region].forms.len();
                self.run_substeps.insert((r, length), i);
                i
            }
        };
        self.last = Some(((r, length), i));
        Ok(i)
    }

    /// Advances z from t_a to t_b (no breakpoint between), through any
    /// events; returns the region at t_b.
    fn advance(
        &mut self,
        mut r: u32,
        z: &mut Vec<f64>,
        quad: &mut [f64],
        t_a: f64,
        t_b: f64,
    ) -> Result<u32, SolveError> {
        let h = t_b - t_a;
        // Times within snap of a grid point are on it (1e-12 of a step).
        let snap = 1e-12 * h;
        let mut tau = 0.0;
        let mut events = 0;
        let mut z1 = std::mem::take(&mut self.scratch);
        // The whole step at once when no surface comes near; else sub-step by sub-step.
        let first = self.substep(r, h)?;
        let (mul, sub) = (self.mul, &self.cache.substeps[first]);
        mul(&sub.whole.phi, z, &mut z1);
        if !suspected_whole(&self.cache.regions[sub.region], sub, z, &z1, &mut self.checks) {
            for (acc, w) in quad.iter_mut().zip(&sub.whole.w) {
                *acc += quadratic(mul, w, z, &mut self.inner);
            }
            // The new state's buffer becomes z's, and z's the scratch: no copy.
            std::mem::swap(z, &mut z1);
            self.scratch = z1;
            return Ok(r);
        }
        while tau < h - snap {
            let idx = self.substep(r, h)?;
            let (q, l) = (self.cache.substeps[idx].q, self.cache.substeps[idx].l);
            // This region's grid point at or before tau, and the next one.
            let j = ((tau + snap) / l).floor() as usize;
            let on_grid = (tau - j as f64 * l).abs() <= snap;
            let end = if j + 1 >= q { h } else { (j + 1) as f64 * l };
            let crossing = if on_grid {
                let sub = &self.cache.substeps[idx];
                mul(&sub.phi, z, &mut z1);
                if !suspected(&self.cache.regions[sub.region], z, &z1, l) {
                    for (acc, w) in quad.iter_mut().zip(&sub.w) {
                        *acc += quadratic(mul, w, z, &mut self.inner);
                    }
                    z.copy_from_slice(&z1);
                    tau = end;
                    continue;
                }
                self.taylor_piece(r, z, quad, end - tau)
            } else {
                self.taylor_piece(r, z, quad, end - tau)
            };
            match crossing {
                None => tau = end,
                Some((s, surface)) => {
                    tau += s * (end - tau);
                    events += 1;
                    if events > MAX_EVENTS_PER_STEP {
                        return Err(SolveError::Invalid(format!(
                            "more than {MAX_EVENTS_PER_STEP} switching events in the step ending at t = {t_b:.6} s (a Zeno sequence)"
                        )));
                    }
                    r = self.cross(surface, z);
                    r = self.settle(r, z, t_a + tau)?;
                }
            }
        }
        self.scratch = z1;
        Ok(r)
    }

    /// Advances z by `len` in region r on the Taylor series, stopping at the
    /// first crossing; returns it as (fraction of len, surface).
    fn taylor_piece(&mut self, r: u32, z: &mut [f64], quad: &mut [f64], len: f64) -> Option<(f64, Surface)> {
        let region = self.region(r);
        self.expand(region, z, len);
        let data = &self.cache.regions[region];
        let mut first: Option<(f64, Surface)> = None;
        let mut coef = std::mem::take(&mut self.inner);
        coef.resize(self.terms.len(), 0.0);
        for s in &data.surfaces {
            // g's series: the component's, less the level in the constant term.
            for (c, t) in coef.iter_mut().zip(&self.terms) {
                *c = s.sign * t[s.component];
            }
            coef[0] = s.sign * (self.terms[0][s.component] - s.level);
            if let Some(root) = first_root(&coef, s.resolution)
                && first.is_none_or(|(f, _)| root < f)
            {
                first = Some((root, *s));
            }
        }
        self.inner = coef;
        let upto = first.map_or(1.0, |(f, _)| f);
        if !quad.is_empty() {
            series_quadratics(self.mul, &data.forms, &self.terms, upto, len, quad);
        }
        let mut pw = 1.0;
        z.fill(0.0);
        for t in &self.terms {
            for (zi, ti) in z.iter_mut().zip(t) {
                *zi += pw * ti;
            }
            pw *= upto;
        }
        first
    }

    /// The Taylor terms (M len)^k z / k! of the region with data index
    /// `region`, into self.terms.
    fn expand(&mut self, region: usize, z: &[f64], len: f64) {
        let m = self.cache.regions[region].m.as_slice();
        // The term buffers are kept from piece to piece (no allocation per term).
        let mut terms = std::mem::take(&mut self.terms);
        let mut used = 1;
        if terms.is_empty() {
            terms.push(vec![0.0; self.p]);
        }
        terms[0].copy_from_slice(z);
        let scale = (self.max_abs)(z).max(f64::MIN_POSITIVE);
        let mut small = 0;
        for k in 1..=60 {
            if terms.len() <= k {
                terms.push(vec![0.0; self.p]);
            }
            let (done, next) = terms.split_at_mut(k);
            let next = &mut next[0];
            let size = (self.term)(m, &done[k - 1], len / k as f64, next);
            used = k + 1;
            small = if size <= 1e-18 * scale { small + 1 } else { 0 };
            if small == 2 {
                break;
            }
        }
        terms.truncate(used);
        self.terms = terms;
    }

    /// Crosses `surface`: the next region, with z put on what it holds fixed.
    fn cross(&mut self, surface: Surface, z: &mut [f64]) -> u32 {
        if let Some(c) = self.stats.events_by_kind.get_mut(surface.kind) {
            *c += 1;
        }
        self.stats.events += 1;
        self.sys.enter(surface.next, &mut z[..self.nx]);
        surface.next
    }

    /// Moves on from a region the state is already outside of (by more than
    /// a surface's resolution): at the start, and after an event that lands
    /// on another surface.
    fn settle(&mut self, mut r: u32, z: &mut [f64], t_s: f64) -> Result<u32, SolveError> {
        for _ in 0..64 {
            let i = self.region(r);
            let out = self.cache.regions[i]
                .surfaces
                .iter()
                .find(|s| s.sign * (z[s.component] - s.level) > s.resolution)
                .copied();
            match out {
                Some(s) => r = self.cross(s, z),
                None => return Ok(r),
            }
        }
        Err(SolveError::Invalid(format!("no region holds the state at t = {t_s:.6} s (the regions' surfaces cycle)")))
    }
}

/// A hash of a region's M, surfaces, forms and outputs (their bits), to
/// find the candidates a region is then compared with: a multiply-rotate
/// fold (as FxHash), a few instructions a value where SipHash takes some
/// forty; collisions cost a comparison, never a wrong region.
fn region_hash(m: &DMatrix<f64>, surfaces: &[Surface], forms: &[DMatrix<f64>], outputs: &DMatrix<f64>) -> u64 {
    const K: u64 = 0x517c_c1b7_2722_0a95;
    let mix = |h: u64, v: u64| (h.rotate_left(5) ^ v).wrapping_mul(K);
    let mut h = mix(0, outputs.nrows() as u64);
    for matrix in std::iter::once(m).chain(forms).chain(std::iter::once(outputs)) {
        for v in matrix.as_slice() {
            h = mix(h, v.to_bits());
        }
    }
    for s in surfaces {
        for v in [
            s.component as u64,
            s.level.to_bits(),
            s.sign.to_bits(),
            s.resolution.to_bits(),
            s.next.into(),
            s.kind as u64,
        ] {
            h = mix(h, v);
        }
    }
    h
}

/// Whether a surface may be crossed in a whole step from z0 to z1, checked
/// on each of its q sub-steps as [`suspected`] does.
///
/// A surface is first checked on the whole step's own ends: the cubic
/// through them is off g by up to q^4 times what it is on a sub-step
/// ((rho h)^4 / 384 against (rho L)^4 / 384), so the margin is q^4 times
/// the sub-steps' and the check is as safe. Most steps of a record are
/// cleared there; only the others pay for the inner points.
///
/// `inner`: the values and rates (per unit of the sub-step) at the inner
/// points of the last probe that needed them, worked out as far as a
/// surface went and reused by the next surface on the same probe (the two
/// levels +-d of one component are next to each other).
fn suspected_whole(data: &RegionData, sub: &SubStep, z0: &[f64], z1: &[f64], inner: &mut Vec<f64>) -> bool {
    let (q, l, p) = (sub.q, sub.l, z0.len());
    let (h, whole_margin) = (q as f64, (q as f64).powi(4) * SUBSTEP_MARGIN);
    let mut inner_of = usize::MAX;
    // The last probe's rates at both ends (per unit of the sub-step), for
    // the next surface on it.
    let mut rates_of = (usize::MAX, 0.0, 0.0);
    for (s, &k) in data.surfaces.iter().zip(&data.probe_of) {
        let rate = &data.probes[k].rate;
        if rates_of.0 != k {
            rates_of = (k, rate.at(z0) * l, rate.at(z1) * l);
        }
        let (g0, d0) = (s.sign * (z0[s.component] - s.level), s.sign * rates_of.1);
        let (g1, d1) = (s.sign * (z1[s.component] - s.level), s.sign * rates_of.2);
        if !crossing_suspected(g0, d0 * h, g1, d1 * h, s.resolution, whole_margin) {
            continue;
        }
        if q == 1 {
            return true;
        }
        if inner_of != k {
            inner_of = k;
            inner.clear();
        }
        let rows = &sub.whole.rows[k];
        let (mut a, mut da) = (g0, d0);
        for j in 0..q {
            let (b, db) = if j + 1 == q {
                (g1, d1)
            } else {
                if inner.len() <= 2 * j {
                    let vd = &rows[2 * j * p..2 * (j + 1) * p];
                    inner.extend([(rate.dot)(&vd[..p], z0), (rate.dot)(&vd[p..], z0) * l]);
                }
                (s.sign * (inner[2 * j] - s.level), s.sign * inner[2 * j + 1])
            };
            if crossing_suspected(a, da, b, db, s.resolution, SUBSTEP_MARGIN) {
                return true;
            }
            (a, da) = (b, db);
        }
    }
    false
}

/// Whether a surface of the region may be crossed between z0 and z1 (a
/// full sub-step of length l).
fn suspected(data: &RegionData, z0: &[f64], z1: &[f64], l: f64) -> bool {
    data.surfaces.iter().zip(&data.probe_of).any(|(s, &k)| {
        let rate = &data.probes[k].rate;
        let g0 = s.sign * (z0[s.component] - s.level);
        let g1 = s.sign * (z1[s.component] - s.level);
        let (d0, d1) = (s.sign * rate.at(z0) * l, s.sign * rate.at(z1) * l);
        crossing_suspected(g0, d0, g1, d1, s.resolution, SUBSTEP_MARGIN)
    })
}

/// The largest |eigenvalue| of m (its Frobenius norm if the Schur form
/// does not converge: an upper bound, so the sub-steps are only shorter).
fn spectral_radius(m: &DMatrix<f64>) -> f64 {
    match m.clone().try_schur(f64::EPSILON, 1000) {
        Some(schur) => schur.complex_eigenvalues().iter().fold(0.0, |a, l| a.max(l.norm())),
        None => m.norm(),
    }
}
