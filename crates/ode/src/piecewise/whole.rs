//! A whole step at once: exp(M h) = exp(M L)^q and the rows that give a
//! surface's value and rate at the q - 1 inner points of the sub-step grid,
//! worked out once per region and step length from exp(M L).

use nalgebra::DMatrix;

use super::quadrature::doubled;

/// A whole step of a region (the sub-step's `whole`): exp(M h), W_k(h),
/// and per probe its rows V_j and D_j for j = 1..q-1, one after the other
/// (V_1, D_1, V_2, ...), each of length p.
pub(super) struct Whole {
    pub(super) phi: Vec<f64>,
    pub(super) w: Vec<Vec<f64>>,
    pub(super) rows: Vec<Vec<f64>>,
}

/// [`Whole`] of a region for steps of q sub-steps of exp(M L) (`phi`,
/// with the sub-step's W_k(L) in `w_l`), without another exponential:
/// exp(M h) = exp(M L)^q by powering, W_k(h) by doubling from W_k(L)
/// (W(a + b) = W(a) + exp(M a)^T W(b) exp(M a)), each in log2 q products,
/// and the inner rows by the recursion V_j = V_(j-1) exp(M L).
/// `probes`: each watched component and its rate row of M (the region's
/// probes), so that this file needs nothing of the parent's region types.
pub(super) fn whole_step(probes: &[(usize, &[f64])], phi: &DMatrix<f64>, w_l: &[Vec<f64>], q: usize) -> Whole {
    let p = phi.nrows();
    let phi_h = power(phi, q);
    let w = w_l.iter().map(|w| doubled(phi, &DMatrix::from_column_slice(p, p, w), q)).collect();
    let rows = probes
        .iter()
        .map(|&(component, rate)| {
            let mut value = DMatrix::from_fn(1, p, |_, j| if j == component { 1.0 } else { 0.0 });
            let mut slope = DMatrix::from_row_slice(1, p, rate);
            let mut stacked = DMatrix::zeros(2 * (q - 1), p);
            for j in 0..q - 1 {
                value = &value * phi;
                slope = &slope * phi;
                stacked.row_mut(2 * j).copy_from(&value);
                stacked.row_mut(2 * j + 1).copy_from(&slope);
            }
            stacked.transpose().as_slice().to_vec()
        })
        .collect();
    Whole { phi: phi_h.as_slice().to_vec(), w, rows }
}

/// exp(M L)^q = exp(M q L) by binary powering: log2 q products, the
/// squarings a scaling-and-squaring exponential of M h would do itself.
fn power(phi: &DMatrix<f64>, q: usize) -> DMatrix<f64> {
    let (mut acc, mut base, mut rest) = (DMatrix::identity(phi.nrows(), phi.nrows()), phi.clone(), q);
    while rest > 0 {
        if rest & 1 == 1 {
            acc = &acc * &base;
        }
        rest >>= 1;
        if rest > 0 {
            base = &base * &base;
        }
    }
    acc
}
