//! Exact discretisation of a linear system x' = A x + B a(t) for an input
//! sampled at a fixed interval and linear between samples (first-order hold;
//! Franklin, Powell & Workman 1998, Section 6.3.2): the response at the
//! samples is exact, whatever the step, so long records cost one matrix
//! product per sample.

use nalgebra::{DMatrix, DVector};

/// x_{k+1} = Phi x_k + Gamma0 a_k + Gamma1 (a_{k+1} - a_k).
#[derive(Debug, Clone)]
pub struct FirstOrderHold {
    /// Phi = exp(A h), the state transition over one step.
    pub phi: DMatrix<f64>,
    /// The response over one step to a unit input held constant.
    pub gamma0: DVector<f64>,
    /// The response over one step to a unit input ramp (0 to 1).
    pub gamma1: DVector<f64>,
}

impl FirstOrderHold {
    /// From the block exponential exp([[A h, B h, 0], [0, 0, 1], [0, 0, 0]])
    /// = [[Phi, Gamma0, Gamma1], [0, 1, 1], [0, 0, 1]].
    pub fn new(a: &DMatrix<f64>, b: &DVector<f64>, h_s: f64) -> Self {
        let n = a.nrows();
        let mut big = DMatrix::zeros(n + 2, n + 2);
        big.view_mut((0, 0), (n, n)).copy_from(&(a * h_s));
        big.view_mut((0, n), (n, 1)).copy_from(&(b * h_s));
        big[(n, n + 1)] = 1.0;
        let e = big.exp();
        FirstOrderHold {
            phi: e.view((0, 0), (n, n)).into_owned(),
            gamma0: e.view((0, n), (n, 1)).column(0).into_owned(),
            gamma1: e.view((0, n + 1), (n, 1)).column(0).into_owned(),
        }
    }

    /// The states at every sample of `input`, starting from `x0`.
    pub fn run(&self, x0: &DVector<f64>, input: &[f64]) -> Vec<DVector<f64>> {
        let mut out = Vec::with_capacity(input.len());
        let mut x = x0.clone();
        out.push(x.clone());
        for w in input.windows(2) {
            x = &self.phi * &x + &self.gamma0 * w[0] + &self.gamma1 * (w[1] - w[0]);
            out.push(x.clone());
        }
        out
    }
}
