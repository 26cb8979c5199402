//! Test problems with known answers, kept as library code (as diffsol keeps
//! its test problems) so that a user can check the estimator on their own
//! frequency grid and sampling: a proportionally damped system given by its
//! poles and real mode shapes, its exact FRFs, and its exact response to a
//! sampled force.

use crate::{C64, FrfKind, FrfSet};

/// A proportionally damped system with mass-normalised real modes.
#[derive(Debug, Clone, PartialEq)]
pub struct KnownSystem {
    /// Per mode: natural frequency (Hz) and damping ratio.
    pub modes: Vec<(f64, f64)>,
    /// `shapes[r][dof]`: mass-normalised shape of mode r.
    pub shapes: Vec<Vec<f64>>,
    /// The DOFs measured (outputs).
    pub outputs: Vec<usize>,
    /// The DOFs driven (references).
    pub references: Vec<usize>,
}

impl KnownSystem {
    /// Modes of a pinned beam measured at `points` equally spaced points
    /// (shape sin((r + 1) pi x)), driven at the first point.
    pub fn beam_like(modes: &[(f64, f64)], points: usize) -> KnownSystem {
        let shapes = (0..modes.len())
            .map(|r| {
                (0..points)
                    .map(|o| ((r + 1) as f64 * std::f64::consts::PI * (o as f64 + 0.37) / (points as f64 + 0.1)).sin())
                    .collect()
            })
            .collect();
        KnownSystem { modes: modes.to_vec(), shapes, outputs: (0..points).collect(), references: vec![0] }
    }

    /// The continuous-time pole of mode r, rad/s.
    pub fn lambda(&self, r: usize) -> C64 {
        let (f, z) = self.modes[r];
        let w = 2.0 * std::f64::consts::PI * f;
        C64::new(-z * w, w * (1.0 - z * z).sqrt())
    }

    /// Receptance residue of mode r between two DOFs: A = phi_o phi_i / (2 i omega_d).
    pub fn residue(&self, r: usize, out_dof: usize, ref_dof: usize) -> C64 {
        let wd = self.lambda(r).im;
        C64::new(0.0, -1.0) * (self.shapes[r][out_dof] * self.shapes[r][ref_dof] / (2.0 * wd))
    }

    /// The exact FRF between two DOFs at `f_hz`, of the given kind.
    pub fn frf(&self, out_dof: usize, ref_dof: usize, f_hz: f64, kind: FrfKind) -> C64 {
        let w = 2.0 * std::f64::consts::PI * f_hz;
        let s = C64::new(0.0, w);
        let rec: C64 = (0..self.modes.len())
            .map(|r| {
                let (fr, z) = self.modes[r];
                let wr = 2.0 * std::f64::consts::PI * fr;
                C64::new(self.shapes[r][out_dof] * self.shapes[r][ref_dof], 0.0)
                    / C64::new(wr * wr - w * w, 2.0 * z * wr * w)
            })
            .sum();
        rec * s.powi(kind.power())
    }

    /// The exact FRFs of every output to every reference on `freq_hz`.
    pub fn frf_set(&self, freq_hz: &[f64], kind: FrfKind) -> FrfSet {
        FrfSet {
            freq_hz: freq_hz.to_vec(),
            outputs: self.outputs.iter().map(|d| format!("p{d}")).collect(),
            references: self.references.iter().map(|d| format!("r{d}")).collect(),
            kind,
            h: self
                .outputs
                .iter()
                .map(|&o| {
                    self.references
                        .iter()
                        .map(|&i| freq_hz.iter().map(|&f| self.frf(o, i, f, kind)).collect())
                        .collect()
                })
                .collect(),
        }
    }

    /// The response at `out_dof` (of the FRF kind `kind`) to the sampled
    /// force `force` (N) at `ref_dof`, sampled at `fs_hz`: the force is
    /// zero-padded to four times its length, multiplied by the exact FRF on
    /// that record's lines and transformed back, so that the response is the
    /// one whose DFT over a decayed record is exactly H F (what an ideal
    /// anti-aliased acquisition records), then cut to the force's length.
    pub fn response(&self, out_dof: usize, ref_dof: usize, force: &[f64], fs_hz: f64, kind: FrfKind) -> Vec<f64> {
        let n = 4 * force.len();
        let mut padded = force.to_vec();
        padded.resize(n, 0.0);
        let f = crate::spectra::rfft(&padded);
        let x: Vec<C64> = f
            .iter()
            .enumerate()
            .map(|(k, v)| {
                if k == 0 {
                    C64::new(0.0, 0.0)
                } else {
                    v * self.frf(out_dof, ref_dof, k as f64 * fs_hz / n as f64, kind)
                }
            })
            .collect();
        let mut out = crate::spectra::irfft(&x, n);
        out.truncate(force.len());
        out
    }
}

/// A free decay of viscously damped modes, `samples` long at `fs_hz`:
/// x(t) = sum of a exp(-zeta w t) cos(w_d t + phase_rad) over the modes
/// (frequency Hz, damping ratio, amplitude), w_d = w sqrt(1 - zeta^2)
/// (`phase_rad` = -pi/2: a decay from rest, as after a strike).
pub fn free_decay(modes: &[(f64, f64, f64)], fs_hz: f64, samples: usize, phase_rad: f64) -> Vec<f64> {
    (0..samples)
        .map(|i| {
            let t = i as f64 / fs_hz;
            modes
                .iter()
                .map(|(f, z, a)| {
                    let w = 2.0 * std::f64::consts::PI * f;
                    a * (-z * w * t).exp() * (w * (1.0 - z * z).sqrt() * t + phase_rad).cos()
                })
                .sum()
        })
        .collect()
}

/// A half-sine hammer pulse of `peak_n` newtons lasting `width_s`, starting
/// at sample `start`, in a record of `n` samples.
pub fn half_sine_pulse(n: usize, fs_hz: f64, start: usize, width_s: f64, peak_n: f64) -> Vec<f64> {
    let mut f = vec![0.0; n];
    let w = (width_s * fs_hz).max(1.0);
    for (k, v) in f.iter_mut().enumerate().skip(start) {
        let t = (k - start) as f64;
        if t > w {
            break;
        }
        *v = peak_n * (std::f64::consts::PI * t / w).sin();
    }
    f
}

/// A seeded uniform generator on [-0.5, 0.5) (PCG-style LCG), so that noisy
/// test problems are the same on every run.
pub struct Noise(u64);

impl Noise {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Noise {
        Noise(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0x2545_F491_4F6C_DD1D)
    }

    /// The next value in [-0.5, 0.5).
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    }

    /// A standard normal value (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = (self.uniform() + 0.5).max(1e-300);
        let u2 = self.uniform() + 0.5;
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// Output-only data of known modes: each mode's coordinate an exact
/// discrete-time oscillator (the poles exp(lambda dt)) driven by seeded
/// white noise scaled to give it unit variance (so no mode is buried in
/// another's estimation noise), the channels their sum through real shapes. Its correlation
/// functions are free decays of exactly these poles, so SSI-cov's answer is
/// known: `modes` as (frequency Hz, damping ratio), `shapes[c][r]` the
/// shape of mode r at channel c, `n` samples at `fs_hz`.
pub fn ambient(modes: &[(f64, f64)], shapes: &[Vec<f64>], fs_hz: f64, n: usize, seed: u64) -> Vec<Vec<f64>> {
    let dt = 1.0 / fs_hz;
    let mut noise = Noise::new(seed);
    let coefs: Vec<(f64, f64)> = modes
        .iter()
        .map(|(f, z)| {
            let w = 2.0 * std::f64::consts::PI * f;
            let r = (-z * w * dt).exp();
            (2.0 * r * (w * (1.0 - z * z).sqrt() * dt).cos(), -r * r)
        })
        .collect();
    // The variance of q_k = a1 q_(k-1) + a2 q_(k-2) + e_k under unit e (Box & Jenkins).
    let drive: Vec<f64> =
        coefs.iter().map(|(a1, a2)| ((1.0 + a2) * ((1.0 - a2).powi(2) - a1 * a1) / (1.0 - a2)).sqrt()).collect();
    let mut q = vec![(0.0, 0.0); modes.len()];
    let mut y = vec![Vec::with_capacity(n); shapes.len()];
    for _ in 0..n {
        for ((qr, (a1, a2)), g) in q.iter_mut().zip(&coefs).zip(&drive) {
            let next = a1 * qr.0 + a2 * qr.1 + g * noise.normal();
            *qr = (next, qr.0);
        }
        for (c, yc) in y.iter_mut().enumerate() {
            yc.push(shapes[c].iter().zip(&q).map(|(p, qr)| p * qr.0).sum());
        }
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_response_matches_the_frf() {
        // A unit impulse of one sample: the response spectrum over the force
        // spectrum is the accelerance, up to what is left of the decay at the
        // record's end: exp(-0.02 * 2 pi 10 * 8.19 s) = 3e-5.
        let sys = KnownSystem::beam_like(&[(10.0, 0.02)], 2);
        let fs = 1000.0;
        let mut f = vec![0.0; 8192];
        f[0] = 1.0;
        let a = sys.response(1, 0, &f, fs, FrfKind::Accelerance);
        let k = 82; // 10.01 Hz line
        let fk = k as f64 * fs / 8192.0;
        let dft = |x: &[f64]| -> C64 {
            x.iter()
                .enumerate()
                .map(|(j, v)| C64::from_polar(*v, -2.0 * std::f64::consts::PI * (k * j) as f64 / 8192.0))
                .sum()
        };
        let h = dft(&a) / dft(&f);
        let exact = sys.frf(1, 0, fk, FrfKind::Accelerance);
        assert!((h - exact).norm() / exact.norm() < 1e-4, "{h} vs {exact}");
    }
}
