//! Eq. (1) as a piecewise-linear system ([`ode::piecewise`]): with Sng
//! replaced by f1 of Eq. (5), the bearing force H is affine in the state
//! inside each region of the bearing's state, so the equations of motion are
//! linear there and solved exactly between switching events.
//!
//! A region is three independent switches, numbered u + 3 p + 9 v:
//! - u, Eq. (2): u_b below -d (0), inside +-d (1), above +d (2);
//! - p, the pre-slip y of Eq. (5): following u_b' (0), held at +d while
//!   u_b' > 0 (1), held at -d while u_b' < 0 (2);
//! - v, the velocity-threshold reading: u_b' below -d / 1 s (0), inside
//!   (1), above (2).
//!
//! The input w: (1) in free vibration; (1, u_g'', u_g''') for a sampled
//! record, linear between its samples; (1, sin, cos) of a harmonic.
//! Event kinds, in [`ode::SolverStats::events_by_kind`]: 0 |u_b| = d
//! (Eq. 2), 1 the pre-slip saturates (the bearing slides), 2 the slide
//! reverses (y follows u_b' again), 3 |u_b'| = d / 1 s.

use std::cell::Cell;

use nalgebra::DMatrix;
use ode::piecewise::{PiecewiseLinear, Surface};

use crate::excitation::GroundMotion;
use crate::structure::System;

/// Event kinds (indices of `SolverStats::events_by_kind`).
const RESTORING: usize = 0;
const SATURATES: usize = 1;
const REVERSES: usize = 2;
const VELOCITY: usize = 3;

/// The regions of a [`System`].
pub struct Regions<'s, 'a> {
    sys: &'s System<'a>,
    /// Whether y follows u_b' (the pre-slip reading tracks it).
    preslip: bool,
    /// Whether a velocity-threshold friction acts.
    velocity: bool,
    /// d, m (the velocity threshold is d / 1 s).
    d_m: f64,
    /// u_g''' on each segment of a sampled record, m/s^3 (empty for the
    /// other motions): worked out once, not at every step.
    slopes: Vec<f64>,
    /// 1 / dt of a sampled record, 1/s.
    per_sample_hz: f64,
    /// The last time whose segment of a sampled record was worked out, and
    /// the segment (the floor of its sample position): the solver asks for
    /// the next breakpoint at the time it last set the input at.
    last_segment: Cell<(f64, f64)>,
    /// S of the outputs y = S [u; v; a_abs], 3 n columns (none: no outputs).
    outputs: Option<&'s DMatrix<f64>>,
}

impl<'s, 'a> Regions<'s, 'a> {
    /// The regions of `sys`'s bearing (one region without a bearing).
    pub fn new(sys: &'s System<'a>) -> Self {
        let (preslip, velocity, d_m) = match &sys.law {
            Some((_, law)) => {
                (law.params().friction == bearing::FrictionModel::PreSlip, law.velocity_max_n() > 0.0, law.params().d_m)
            }
            None => (false, false, 1.0),
        };
        let (slopes, per_sample_hz) = match sys.ground {
            GroundMotion::Sampled { dt_s, accel_m_s2 } => {
                (accel_m_s2.windows(2).map(|a| (a[1] - a[0]) / dt_s).collect(), 1.0 / dt_s)
            }
            _ => (Vec::new(), 0.0),
        };
        let last_segment = Cell::new((f64::NAN, 0.0));
        Regions { sys, preslip, velocity, d_m, slopes, per_sample_hz, last_segment, outputs: None }
    }

    /// The regions of `sys`, with the outputs y = `rows` [u; v; a_abs]
    /// (3 n columns) in each region's output rows.
    pub fn with_outputs(sys: &'s System<'a>, rows: &'s DMatrix<f64>) -> Self {
        Regions { outputs: Some(rows), ..Self::new(sys) }
    }

    fn split(region: u32) -> (u32, u32, u32) {
        (region % 3, (region / 3) % 3, region / 9)
    }

    fn join(u: u32, p: u32, v: u32) -> u32 {
        u + 3 * p + 9 * v
    }

    /// H = h . z in `region` (z = [x; w]): the bearing force's coefficients.
    fn force_row(&self, region: u32) -> Vec<f64> {
        let n = self.sys.n;
        let mut h = vec![0.0; self.dim() + self.input_dim()];
        let Some((dof, law)) = &self.sys.law else { return h };
        let (u, _, v) = Self::split(region);
        let d = self.d_m;
        let one = self.dim();
        match u {
            1 => h[*dof] += law.restoring_max_n() / d,
            2 => h[one] += law.restoring_max_n(),
            _ => h[one] -= law.restoring_max_n(),
        }
        // Held at +-d while sliding, y gives the plateau through the same term.
        h[2 * n] += law.preslip_max_n() / d;
        if self.velocity {
            match v {
                1 => h[n + *dof] += law.velocity_max_n() / d,
                2 => h[one] += law.velocity_max_n(),
                _ => h[one] -= law.velocity_max_n(),
            }
        }
        h
    }

    /// The coefficient of `w[1]` in u_g'': 1 for a record, the amplitude of a
    /// harmonic (whose `w[1]` is the sine), 0 without ground motion.
    fn ground_scale(&self) -> f64 {
        match self.sys.ground {
            GroundMotion::None => 0.0,
            GroundMotion::Sampled { .. } => 1.0,
            GroundMotion::Harmonic { amplitude_m_s2, .. } => *amplitude_m_s2,
        }
    }

    /// floor of the sample position of `t_s` (`excitation::sample_position`).
    fn segment(&self, t_s: f64) -> f64 {
        let (t, i) = self.last_segment.get();
        if t.to_bits() == t_s.to_bits() {
            return i;
        }
        let i = crate::excitation::floor(crate::excitation::sample_position(t_s, self.per_sample_hz));
        self.last_segment.set((t_s, i));
        i
    }

    fn class(&self, x: f64, d: f64) -> u32 {
        if x.abs() < d {
            1
        } else if x > 0.0 {
            2
        } else {
            0
        }
    }
}

impl PiecewiseLinear for Regions<'_, '_> {
    fn dim(&self) -> usize {
        2 * self.sys.n + 1
    }

    fn input_dim(&self) -> usize {
        match self.sys.ground {
            GroundMotion::None => 1,
            _ => 3,
        }
    }

    fn region_of(&self, x: &[f64]) -> u32 {
        let n = self.sys.n;
        let Some((dof, _)) = &self.sys.law else { return 0 };
        let (ub, vb, y) = (x[*dof], x[n + *dof], x[2 * n]);
        let d = self.d_m;
        let p = match self.preslip {
            true if y >= d && vb > 0.0 => 1,
            true if y <= -d && vb < 0.0 => 2,
            _ => 0,
        };
        let v = if self.velocity { self.class(vb, d) } else { 0 };
        Self::join(self.class(ub, d), p, v)
    }

    fn dynamics(&self, region: u32) -> DMatrix<f64> {
        let sys = self.sys;
        let n = sys.n;
        let nx = self.dim();
        let mut ab = DMatrix::zeros(nx, nx + self.input_dim());
        for i in 0..n {
            ab[(i, n + i)] = 1.0;
        }
        // The acceleration rows: Eq. (1) (`System::accelerations`, linear in
        // its arguments) of each unit vector of z = [u; u'; y; w], with H =
        // h . z affine in z and u_g'' = scale w[1] (column nx + 1).
        let h = self.force_row(region);
        let (mut unit, mut acc) = (vec![0.0; 2 * n], vec![0.0; n]);
        for (k, hk) in h.iter().enumerate() {
            unit.fill(0.0);
            if k < 2 * n {
                unit[k] = 1.0;
            }
            let ag = if self.input_dim() > 1 && k == nx + 1 { self.ground_scale() } else { 0.0 };
            sys.accelerations(ag, *hk, &unit[..n], &unit[n..], &mut acc);
            for (i, a) in acc.iter().enumerate() {
                ab[(n + i, k)] = *a;
            }
        }
        if let Some((dof, _)) = &sys.law
            && self.preslip
            && Self::split(region).1 == 0
        {
            ab[(2 * n, n + *dof)] = 1.0;
        }
        ab
    }

    fn surfaces(&self, region: u32) -> Vec<Surface> {
        let n = self.sys.n;
        let Some((dof, _)) = &self.sys.law else { return Vec::new() };
        let (u, p, v) = Self::split(region);
        let d = self.d_m;
        let resolution = 1e-12 * d;
        let s = |component, level, sign, next, kind| Surface { component, level, sign, resolution, next, kind };
        let (ub, vb, y) = (*dof, n + *dof, 2 * n);
        let mut out = Vec::new();
        match u {
            1 => {
                out.push(s(ub, d, 1.0, Self::join(2, p, v), RESTORING));
                out.push(s(ub, -d, -1.0, Self::join(0, p, v), RESTORING));
            }
            2 => out.push(s(ub, d, -1.0, Self::join(1, p, v), RESTORING)),
            _ => out.push(s(ub, -d, 1.0, Self::join(1, p, v), RESTORING)),
        }
        if self.preslip {
            match p {
                0 => {
                    out.push(s(y, d, 1.0, Self::join(u, 1, v), SATURATES));
                    out.push(s(y, -d, -1.0, Self::join(u, 2, v), SATURATES));
                }
                1 => out.push(s(vb, 0.0, -1.0, Self::join(u, 0, v), REVERSES)),
                _ => out.push(s(vb, 0.0, 1.0, Self::join(u, 0, v), REVERSES)),
            }
        }
        if self.velocity {
            match v {
                1 => {
                    out.push(s(vb, d, 1.0, Self::join(u, p, 2), VELOCITY));
                    out.push(s(vb, -d, -1.0, Self::join(u, p, 0), VELOCITY));
                }
                2 => out.push(s(vb, d, -1.0, Self::join(u, p, 1), VELOCITY)),
                _ => out.push(s(vb, -d, 1.0, Self::join(u, p, 1), VELOCITY)),
            }
        }
        out
    }

    fn input_dynamics(&self) -> DMatrix<f64> {
        let mut s = DMatrix::zeros(self.input_dim(), self.input_dim());
        match self.sys.ground {
            GroundMotion::None => {}
            GroundMotion::Sampled { .. } => s[(1, 2)] = 1.0,
            GroundMotion::Harmonic { frequency_hz, .. } => {
                let w = 2.0 * std::f64::consts::PI * frequency_hz;
                s[(1, 2)] = w;
                s[(2, 1)] = -w;
            }
        }
        s
    }

    fn input_at(&self, t_s: f64, w: &mut [f64]) {
        w[0] = 1.0;
        match self.sys.ground {
            GroundMotion::None => {}
            GroundMotion::Sampled { dt_s, accel_m_s2 } => {
                // The segment that starts at or just before t (next_kink_s's rounding).
                let i = self.segment(t_s);
                if t_s < 0.0 || i < 0.0 || i as usize + 1 >= accel_m_s2.len() {
                    // Zero after the record's last sample, as GroundMotion::accel.
                    w[1] = 0.0;
                    w[2] = 0.0;
                    return;
                }
                let i = i as usize;
                let slope = self.slopes[i];
                w[1] = accel_m_s2[i] + slope * (t_s - i as f64 * dt_s).max(0.0);
                w[2] = slope;
            }
            GroundMotion::Harmonic { frequency_hz, phase_rad, .. } => {
                let (s, c) = (2.0 * std::f64::consts::PI * frequency_hz * t_s + phase_rad).sin_cos();
                w[1] = s;
                w[2] = c;
            }
        }
    }

    fn next_breakpoint(&self, t_s: f64) -> Option<f64> {
        match self.sys.ground {
            GroundMotion::Sampled { dt_s, accel_m_s2 } => {
                // excitation::next_kink, from the segment the input was last set in.
                let i = (self.segment(t_s).max(-1.0) as i64 + 1).max(0) as usize;
                (i < accel_m_s2.len()).then_some(i as f64 * dt_s)
            }
            ground => ground.next_kink_s(t_s),
        }
    }

    fn enter(&self, region: u32, x: &mut [f64]) {
        let n = self.sys.n;
        match Self::split(region).1 {
            1 if self.preslip => x[2 * n] = self.d_m,
            2 if self.preslip => x[2 * n] = -self.d_m,
            _ => {}
        }
    }

    fn outputs(&self, _region: u32, ab: &DMatrix<f64>) -> DMatrix<f64> {
        let (n, nx, p) = (self.sys.n, self.dim(), self.dim() + self.input_dim());
        let Some(rows) = self.outputs else { return DMatrix::zeros(0, p) };
        // S [u; v; a_abs] with u and v read off z and a_abs the acceleration
        // rows of [A | B] with Gamma u_g'' added back (u_g'' = scale w[1]).
        let (r, ab_rows) = (rows.nrows(), ab.nrows());
        let (s, ab) = (rows.as_slice(), ab.as_slice());
        // Column-major slices: c[i + r j], s[i + r k], ab[k + nx j].
        let mut c = vec![0.0; r * p];
        c[..r * 2 * n].copy_from_slice(&s[..r * 2 * n]);
        for k in 0..n {
            let weights = &s[r * (2 * n + k)..r * (2 * n + k + 1)];
            if weights.iter().all(|w| *w == 0.0) {
                continue;
            }
            for j in 0..p {
                let a = ab[n + k + ab_rows * j];
                for (ci, w) in c[r * j..r * (j + 1)].iter_mut().zip(weights) {
                    *ci += w * a;
                }
            }
            if self.input_dim() > 1 {
                let (gamma, scale) = (self.sys.s.gamma[k], self.ground_scale());
                for (ci, w) in c[r * (nx + 1)..r * (nx + 2)].iter_mut().zip(weights) {
                    *ci += w * gamma * scale;
                }
            }
        }
        DMatrix::from_vec(r, p, c)
    }

    fn quadratures(&self) -> usize {
        if self.sys.energy { 3 } else { 0 }
    }

    fn quadratic_forms(&self, region: u32) -> Vec<DMatrix<f64>> {
        if !self.sys.energy {
            return Vec::new();
        }
        let sys = self.sys;
        let n = sys.n;
        let p = self.dim() + self.input_dim();
        let sym = |q: &mut DMatrix<f64>, i: usize, j: usize, v: f64| {
            q[(i, j)] += 0.5 * v;
            q[(j, i)] += 0.5 * v;
        };
        // Input: -u_g'' v . M Gamma.
        let mut input = DMatrix::zeros(p, p);
        if self.input_dim() > 1 {
            for j in 0..n {
                sym(&mut input, n + j, self.dim() + 1, -sys.m_gamma[j] * self.ground_scale());
            }
        }
        // Viscous: v^T C v.
        let mut viscous = DMatrix::zeros(p, p);
        for i in 0..n {
            for j in 0..n {
                sym(&mut viscous, n + i, n + j, sys.s.damping[(i, j)]);
            }
        }
        // Bearing: H u_b'.
        let mut bearing = DMatrix::zeros(p, p);
        if let Some((dof, _)) = &sys.law {
            for (k, hk) in self.force_row(region).iter().enumerate() {
                sym(&mut bearing, n + *dof, k, *hk);
            }
        }
        vec![input, viscous, bearing]
    }
}
