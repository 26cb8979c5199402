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
        self.run_each(x0, input, &mut |x| out.push(DVector::from_column_slice(x)));
        out
    }

    /// [`run`](Self::run), handing each state to `each` as it is reached
    /// instead of storing them (a peak study keeps no history): the same
    /// states to the bit, each sum in nalgebra's order.
    pub fn run_each(&self, x0: &DVector<f64>, input: &[f64], each: &mut dyn FnMut(&[f64])) {
        let n = x0.len();
        let mul = crate::fixed_size::mul_to_for(n);
        let (phi, g0, g1) = (self.phi.as_slice(), self.gamma0.as_slice(), self.gamma1.as_slice());
        let mut x = x0.as_slice().to_vec();
        let mut next = vec![0.0; n];
        each(&x);
        for w in input.windows(2) {
            mul(phi, &x, &mut next);
            let dw = w[1] - w[0];
            for ((xi, (a, b)), yi) in x.iter_mut().zip(g0.iter().zip(g1)).zip(&next) {
                *xi = yi + a * w[0] + b * dw;
            }
            each(&x);
        }
    }
}
