//! The quadratures of quadratic forms of z over the exact solution
//! (energy integrals): over a sub-step, z^T W z with W from Van Loan's block
//! exponential, over a whole step W(h) by doubling from W(L), over a Taylor
//! piece Gauss-Legendre on the series.

use nalgebra::DMatrix;

use crate::fixed_size::MulTo;

/// W(q L) from exp(M L) and W(L), column-major, by binary doubling.
pub(super) fn doubled(phi: &DMatrix<f64>, w: &DMatrix<f64>, q: usize) -> Vec<f64> {
    let p = phi.nrows();
    // (exp(M a), W(a)) of the part summed so far and of the power of two.
    let (mut phi_sum, mut w_sum) = (DMatrix::identity(p, p), DMatrix::zeros(p, p));
    let (mut phi_pow, mut w_pow) = (phi.clone(), w.clone());
    let mut rest = q;
    while rest > 0 {
        if rest & 1 == 1 {
            w_sum += phi_sum.transpose() * &w_pow * &phi_sum;
            phi_sum *= &phi_pow;
        }
        rest >>= 1;
        if rest > 0 {
            w_pow = &w_pow + phi_pow.transpose() * &w_pow * &phi_pow;
            phi_pow = &phi_pow * &phi_pow;
        }
    }
    w_sum.as_slice().to_vec()
}

/// W = int_0^l exp(M s)^T Q exp(M s) ds, column-major, from Van Loan's
/// block exponential exp([[-M^T, Q], [0, M]] l) = [[., F12], [0, Phi]],
/// W = Phi^T F12.
pub(super) fn van_loan(m: &DMatrix<f64>, form: &DMatrix<f64>, l: f64) -> Vec<f64> {
    let p = m.nrows();
    let mut big = DMatrix::zeros(2 * p, 2 * p);
    big.view_mut((0, 0), (p, p)).copy_from(&(-m.transpose() * l));
    big.view_mut((0, p), (p, p)).copy_from(&(form * l));
    big.view_mut((p, p), (p, p)).copy_from(&(m * l));
    let e = big.exp();
    let w = e.view((p, p), (p, p)).transpose() * e.view((0, p), (p, p));
    w.as_slice().to_vec()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// z^T W z for a column-major W (`wz`: scratch).
pub(super) fn quadratic(mul: MulTo, w: &[f64], z: &[f64], wz: &mut Vec<f64>) -> f64 {
    wz.resize(z.len(), 0.0);
    mul(w, z, wz);
    dot(z, wz)
}

/// Adds len * int_0^upto z(s)^T Q_k z(s) ds to `quad[k]` for each form, for
/// z(s) = sum_k t_k s^k, by 10-point Gauss-Legendre: exact for the series'
/// terms to degree 19, and the others weigh (rho len)^20 / 20! < 1e-18 of
/// the whole. The series is evaluated once per node for all the forms.
pub(super) fn series_quadratics(
    mul: MulTo,
    forms: &[DMatrix<f64>],
    terms: &[Vec<f64>],
    upto: f64,
    len: f64,
    quad: &mut [f64],
) {
    // Nodes and weights on [-1, 1] (Abramowitz & Stegun, Table 25.4).
    const X: [f64; 5] = [
        0.148_874_338_981_631_2,
        0.433_395_394_129_247_2,
        0.679_409_568_299_024_4,
        0.865_063_366_688_984_5,
        0.973_906_528_517_171_7,
    ];
    const W: [f64; 5] = [
        0.295_524_224_714_752_9,
        0.269_266_719_309_996_4,
        0.219_086_362_515_982,
        0.149_451_349_150_580_6,
        0.066_671_344_308_688_1,
    ];
    let p = terms[0].len();
    let (mut z, mut qz) = (vec![0.0; p], vec![0.0; p]);
    let mut sums = vec![0.0; forms.len()];
    for (x, w) in X.iter().zip(&W) {
        for sign in [-1.0, 1.0] {
            let s = 0.5 * upto * (1.0 + sign * x);
            z.fill(0.0);
            for t in terms.iter().rev() {
                for (zi, ti) in z.iter_mut().zip(t) {
                    *zi = *zi * s + ti;
                }
            }
            for (sum, form) in sums.iter_mut().zip(forms) {
                mul(form.as_slice(), &z, &mut qz);
                *sum += w * dot(&z, &qz);
            }
        }
    }
    for (acc, sum) in quad.iter_mut().zip(sums) {
        *acc += len * 0.5 * upto * sum;
    }
}
