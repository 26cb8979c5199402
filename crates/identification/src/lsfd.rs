//! Least-squares frequency-domain (LSFD) fit of the residues for given
//! poles, with lower and upper residuals (Peeters et al. 2004, Sect. 3;
//! Heylen, Lammens & Sas, "Modal Analysis Theory and Testing", 1997):
//!
//! H(omega) = (i omega)^k [ sum_r ( A_r / (i omega - lambda_r)
//!            + conj(A_r) / (i omega - conj(lambda_r)) ) + L / (i omega)^2 + U ]
//!
//! with k the power of the FRF kind (0 receptance, 1 mobility, 2
//! accelerance), A_r the complex receptance residues, and L, U real: the
//! lower residual stands for the modes below the band (their mass line,
//! -1/(omega^2 M)), the upper one for the modes above it (their stiffness,
//! 1/K). Every FRF shares the basis, so one QR factorisation serves them all.

use nalgebra::DMatrix;

use crate::{C64, FrfSet, ModalError};

/// The fitted model of every FRF.
#[derive(Debug, Clone, PartialEq)]
pub struct LsfdFit {
    /// The poles fitted, rad/s.
    pub poles: Vec<C64>,
    /// `residues[f][r]`: receptance residue of mode r in FRF f (the order of
    /// `FrfSet::frf_pairs`), m/N/s.
    pub residues: Vec<Vec<C64>>,
    /// Lower residual per FRF (receptance form, m/N/s^2... i.e. 1/kg).
    pub lower: Vec<f64>,
    /// Upper residual per FRF (receptance form, m/N).
    pub upper: Vec<f64>,
    /// The lines fitted.
    pub lines: Vec<usize>,
    /// `synthesis[f][j]`: the model at line `lines[j]`.
    pub synthesis: Vec<Vec<C64>>,
    /// Relative rms error ||H - model|| / ||H|| per FRF, over the band.
    pub error: Vec<f64>,
    /// Per mode: the share of the model's energy over the band that the mode
    /// carries alone, summed over the FRFs (0 to about 1).
    pub contribution: Vec<f64>,
    /// Per mode: the same share, but over the lines near the mode alone
    /// (within three half-power bandwidths, 3 x 2 zeta f, and at least two
    /// lines), in the FRF where it is largest: how much of the synthesis at
    /// its own resonance the mode carries where it is seen best. A physical
    /// mode dominates there (near 1), even when it is weak at most points; a
    /// pole fitted to noise explains little of any FRF even at its own
    /// frequency.
    pub local_share: Vec<f64>,
}

fn basis(s: C64, k: i32, lambda: C64) -> (C64, C64) {
    let a = C64::new(1.0, 0.0) / (s - lambda);
    let b = C64::new(1.0, 0.0) / (s - lambda.conj());
    let f = s.powi(k);
    (f * (a + b), f * C64::new(0.0, 1.0) * (a - b))
}

/// Fits the residues of `poles` (upper half-plane, rad/s) to every FRF of
/// `set` over `band_hz`.
pub fn lsfd(set: &FrfSet, poles: &[C64], band_hz: (f64, f64)) -> Result<LsfdFit, ModalError> {
    set.validate()?;
    let lines = set.band_lines(band_hz);
    let m = poles.len();
    let cols = 2 * m + 2;
    if lines.len() * 2 < 2 * cols {
        return Err(ModalError::BandTooNarrow {
            lo_hz: band_hz.0,
            hi_hz: band_hz.1,
            lines: lines.len(),
            order: m,
            needed: cols,
        });
    }
    let nl = lines.len();
    let basis_c = complex_basis(set, &lines, poles);
    let (a, scale) = scaled_real_basis(&basis_c)?;
    let qr = a.qr();
    let rmat = qr.r();
    if (0..cols).any(|c| rmat[(c, c)].abs() < 1e-12) {
        return Err(ModalError::Numerical("the LSFD basis is rank-deficient: two poles coincide".into()));
    }
    let mut fit = LsfdFit {
        poles: poles.to_vec(),
        residues: Vec::new(),
        lower: Vec::new(),
        upper: Vec::new(),
        lines: lines.clone(),
        synthesis: Vec::new(),
        error: Vec::new(),
        contribution: vec![0.0; m],
        local_share: vec![0.0; m],
    };
    let near = near_lines(set, &lines, poles);
    let pairs: Vec<(usize, usize)> = set.frf_pairs().collect();
    // Every FRF's right-hand side at once, through Q^T by its Householder
    // reflections (Q itself, lines x columns, is never formed).
    let mut rhs = DMatrix::from_fn(2 * nl, pairs.len(), |row, p| {
        let h = &set.h[pairs[p].0][pairs[p].1];
        if row < nl { h[lines[row]].re } else { h[lines[row - nl]].im }
    });
    qr.q_tr_mul(&mut rhs);
    let x_all = rmat
        .solve_upper_triangular(&rhs.rows(0, cols).into_owned())
        .ok_or_else(|| ModalError::Numerical("LSFD triangular solve failed".into()))?;
    let mut total_energy = 0.0;
    for (p, &(o, i)) in pairs.iter().enumerate() {
        let h = &set.h[o][i];
        let coef: Vec<f64> = (0..cols).map(|c| x_all[(c, p)] / scale[c]).collect();
        let residues: Vec<C64> = (0..m).map(|r| C64::new(coef[2 * r], coef[2 * r + 1])).collect();
        synthesise(&mut fit, (&basis_c, &coef), (h, &lines), &near, &mut total_energy);
        fit.residues.push(residues);
        fit.lower.push(coef[2 * m]);
        fit.upper.push(coef[2 * m + 1]);
    }
    if total_energy > 0.0 {
        for c in &mut fit.contribution {
            *c /= total_energy;
        }
    }
    Ok(fit)
}

/// The complex basis per line and column: each pole's residue pair, then
/// the lower and upper residuals, in the FRF's kind.
fn complex_basis(set: &FrfSet, lines: &[usize], poles: &[C64]) -> DMatrix<C64> {
    let k = set.kind.power();
    let (nl, m) = (lines.len(), poles.len());
    let cols = 2 * m + 2;
    let mut basis_c = DMatrix::from_element(nl, cols, C64::new(0.0, 0.0));
    for (j, &line) in lines.iter().enumerate() {
        let s = C64::new(0.0, 2.0 * std::f64::consts::PI * set.freq_hz[line]);
        for (r, l) in poles.iter().enumerate() {
            let (a, b) = basis(s, k, *l);
            basis_c[(j, 2 * r)] = a;
            basis_c[(j, 2 * r + 1)] = b;
        }
        basis_c[(j, 2 * m)] = s.powi(k - 2);
        basis_c[(j, 2 * m + 1)] = s.powi(k);
    }
    basis_c
}

/// The real basis, rows [Re; Im], its columns scaled to unit norm (the
/// residual columns span many decades); returns it and the scales.
fn scaled_real_basis(basis_c: &DMatrix<C64>) -> Result<(DMatrix<f64>, Vec<f64>), ModalError> {
    let (nl, cols) = basis_c.shape();
    let mut a = DMatrix::zeros(2 * nl, cols);
    for j in 0..nl {
        for c in 0..cols {
            a[(j, c)] = basis_c[(j, c)].re;
            a[(nl + j, c)] = basis_c[(j, c)].im;
        }
    }
    let scale: Vec<f64> = (0..cols).map(|c| a.column(c).norm()).collect();
    if scale.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(ModalError::Numerical(
            "an LSFD basis column is zero or not finite (a pole on the frequency axis?)".into(),
        ));
    }
    for (c, s) in scale.iter().enumerate() {
        a.column_mut(c).scale_mut(1.0 / s);
    }
    Ok((a, scale))
}

/// For each pole, the lines within three half-power bandwidths of its
/// frequency (at least two lines).
fn near_lines(set: &FrfSet, lines: &[usize], poles: &[C64]) -> Vec<Vec<bool>> {
    let nl = lines.len();
    let spacing = if nl > 1 { (set.freq_hz[lines[nl - 1]] - set.freq_hz[lines[0]]) / (nl - 1) as f64 } else { 0.0 };
    poles
        .iter()
        .map(|l| {
            let f_r = l.norm() / (2.0 * std::f64::consts::PI);
            let half = (3.0 * 2.0 * (-l.re / l.norm()) * f_r).max(2.0 * spacing);
            lines.iter().map(|&k| (set.freq_hz[k] - f_r).abs() <= half).collect()
        })
        .collect()
}

/// One FRF `h` on `lines` synthesised from `coef`: pushes its synthesis
/// and error, adds each pole's energy and its local share near its own
/// resonance, and the synthesis's energy to `total_energy` (line by line,
/// in the order of the whole fit's sum).
fn synthesise(
    fit: &mut LsfdFit,
    (basis_c, coef): (&DMatrix<C64>, &[f64]),
    (h, lines): (&[C64], &[usize]),
    near: &[Vec<bool>],
    total_energy: &mut f64,
) {
    let (nl, cols) = basis_c.shape();
    let m = (cols - 2) / 2;
    let mut synth = Vec::with_capacity(nl);
    let (mut num, mut den) = (0.0, 0.0);
    let (mut local_num, mut local_den) = (vec![0.0; m], vec![0.0; m]);
    for j in 0..nl {
        let v: C64 = (0..cols).map(|c| basis_c[(j, c)] * coef[c]).sum();
        num += (h[lines[j]] - v).norm_sqr();
        den += h[lines[j]].norm_sqr();
        synth.push(v);
        *total_energy += v.norm_sqr();
        for r in 0..m {
            let own = (basis_c[(j, 2 * r)] * coef[2 * r] + basis_c[(j, 2 * r + 1)] * coef[2 * r + 1]).norm_sqr();
            fit.contribution[r] += own;
            if near[r][j] {
                local_num[r] += own;
                local_den[r] += v.norm_sqr();
            }
        }
    }
    fit.error.push(if den > 0.0 { (num / den).sqrt() } else { 0.0 });
    for r in 0..m {
        if local_den[r] > 0.0 {
            fit.local_share[r] = fit.local_share[r].max(local_num[r] / local_den[r]);
        }
    }
    fit.synthesis.push(synth);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FrfKind;
    use crate::known_systems::KnownSystem;

    #[test]
    fn exact_poles_give_exact_residues() {
        let sys = KnownSystem::beam_like(&[(12.3, 0.01), (40.7, 0.005), (77.1, 0.02)], 4);
        let f: Vec<f64> = (1..=1000).map(|k| k as f64 * 0.1).collect();
        for kind in [FrfKind::Receptance, FrfKind::Mobility, FrfKind::Accelerance] {
            let set = sys.frf_set(&f, kind);
            let poles: Vec<C64> = (0..3).map(|r| sys.lambda(r)).collect();
            let fit = lsfd(&set, &poles, (1.0, 100.0)).unwrap();
            for o in 0..4 {
                for r in 0..3 {
                    let exact = sys.residue(r, o, 0);
                    assert!(
                        (fit.residues[o][r] - exact).norm() < 1e-8 * exact.norm().max(1e-6),
                        "{kind:?} o{o} r{r}: {} vs {exact}",
                        fit.residues[o][r]
                    );
                }
                assert!(fit.error[o] < 1e-9, "{}", fit.error[o]);
            }
        }
    }
}
