//! Dense kernels for the small square matrices of the level models (the
//! 6 x 6 Schur complement of TR-BDF2's iteration matrix for the frame's four
//! floors and base on a bearing, the 5 x 5 M^-1 K, M^-1 C and C), with the
//! size a compile-time constant.
//!
//! Why not dynamic loops: at these sizes a dynamic-size loop spends more
//! instructions on its set-up and remainder than on the arithmetic (about
//! 900 instructions for an 11 x 11 matrix-vector product, callgrind), while
//! with K known the loops unroll into straight vector code.  TR-BDF2 solves
//! three times per step and factorises rarely, so on these sizes it keeps
//! the inverse (formed here by Gauss-Jordan elimination) rather than LU
//! factors: a solve is then one product.  The matrix (I - d h J, or its
//! Schur complement) is close to the identity at the step sizes accuracy
//! asks for, so the explicit inverse is as accurate as the substitutions
//! here (tests against nalgebra's LU below and in `trbdf2`).

/// The largest size the kernels are instantiated for.
pub const MAX: usize = 16;

/// Calls `$f::<K>($args)` for the runtime size `$k` in 1..=MAX.
macro_rules! by_size {
    ($k:expr, $f:ident($($arg:expr),*)) => {
        match $k {
            1 => $f::<1>($($arg),*),
            2 => $f::<2>($($arg),*),
            3 => $f::<3>($($arg),*),
            4 => $f::<4>($($arg),*),
            5 => $f::<5>($($arg),*),
            6 => $f::<6>($($arg),*),
            7 => $f::<7>($($arg),*),
            8 => $f::<8>($($arg),*),
            9 => $f::<9>($($arg),*),
            10 => $f::<10>($($arg),*),
            11 => $f::<11>($($arg),*),
            12 => $f::<12>($($arg),*),
            13 => $f::<13>($($arg),*),
            14 => $f::<14>($($arg),*),
            15 => $f::<15>($($arg),*),
            16 => $f::<16>($($arg),*),
            k => panic!("small-matrix kernel called with k = {k} (at most {})", $crate::fixed_size::MAX),
        }
    };
}
pub(crate) use by_size;

/// Inverts the column-major k x k matrix `a` into `inv`
/// (column-major) by Gauss-Jordan elimination with partial pivoting
/// (Golub & Van Loan 2013, Section 3.4).  Returns false when a pivot
/// vanishes.  `a` and `inv` hold exactly k * k values, k <= [`MAX`].
pub fn invert(k: usize, a: &[f64], inv: &mut [f64]) -> bool {
    assert!(a.len() == k * k && inv.len() == k * k, "invert: {k} x {k} needs {} values", k * k);
    by_size!(k, invert_fixed(a, inv))
}

/// x <- A x for a column-major K x K matrix A (the first argument).
pub type MulInPlace = fn(&[f64], &mut [f64]);

/// y += alpha A x for a column-major K x K matrix A: (A, x, alpha, y).
pub type MulAcc = fn(&[f64], &[f64], f64, &mut [f64]);

/// The x <- A x kernel for k x k matrices, k in 1..=[`MAX`].  Callers keep
/// the function for the life of their matrices: the choice of size is made
/// once, not at every product (a `match` per call cost a quarter of a
/// 5 x 5 product).
pub fn mul_in_place_for(k: usize) -> MulInPlace {
    by_size!(k, pick_mul_in_place())
}

/// The y += alpha A x kernel for k x k matrices, k in 1..=[`MAX`].
pub fn mul_acc_for(k: usize) -> MulAcc {
    by_size!(k, pick_mul_acc())
}

/// y = A x for a column-major k x k matrix A: (A, x, y).
pub type MulTo = fn(&[f64], &[f64], &mut [f64]);

/// The y = A x kernel for any k: fixed-size for k <= [`MAX`], else a
/// dynamic loop. Each y_i is summed over the columns in order, as
/// nalgebra's product does, whichever is chosen.
pub fn mul_to_for(k: usize) -> MulTo {
    if k == 0 || k > MAX { mul_to_dynamic } else { by_size!(k, pick_mul_to()) }
}

/// Whether the AVX copies of the kernels may be used: where the CPU has
/// AVX, four-wide vectors instead of the baseline's two-wide ones (a tenth
/// of an isolated earthquake run). The same multiplications and additions
/// in the same order (AVX has no fused multiply-add, and none is asked
/// for), so the same bits on every machine; a test checks them against
/// the baseline copies.
fn avx() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::arch::is_x86_feature_detected!("avx");
    #[cfg(not(target_arch = "x86_64"))]
    return false;
}

/// `$avx`: the kernel `$base` compiled with AVX enabled (`$base` is
/// `inline(always)`, so its loops are vectorised for AVX inside).
macro_rules! with_avx {
    ($avx:ident, $base:ident, ($($arg:ident: $ty:ty),*)) => {
        fn $avx<const K: usize>($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx")]
                unsafe fn kernel<const K: usize>($($arg: $ty),*) {
                    $base::<K>($($arg),*)
                }
                // SAFETY: the pickers hand this kernel out only where `avx()` holds.
                unsafe { kernel::<K>($($arg),*) }
            }
            #[cfg(not(target_arch = "x86_64"))]
            $base::<K>($($arg),*)
        }
    };
}

/// [`with_avx`] for a kernel that returns a value.
macro_rules! with_avx_returning {
    ($avx:ident, $base:ident, ($($arg:ident: $ty:ty),*) -> $ret:ty) => {
        fn $avx<const K: usize>($($arg: $ty),*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx")]
                unsafe fn kernel<const K: usize>($($arg: $ty),*) -> $ret {
                    $base::<K>($($arg),*)
                }
                // SAFETY: the pickers hand this kernel out only where `avx()` holds.
                unsafe { kernel::<K>($($arg),*) }
            }
            #[cfg(not(target_arch = "x86_64"))]
            $base::<K>($($arg),*)
        }
    };
}

with_avx_returning!(mul_scale_max_avx, mul_scale_max_fixed, (a: &[f64], x: &[f64], f: f64, y: &mut [f64]) -> f64);
with_avx!(mul_to_avx, mul_to_fixed, (a: &[f64], x: &[f64], y: &mut [f64]));
with_avx!(mul_acc_avx, mul_acc_fixed, (a: &[f64], x: &[f64], alpha: f64, y: &mut [f64]));
with_avx!(mul_in_place_avx, mul_in_place_fixed, (a: &[f64], x: &mut [f64]));
with_avx!(rect_avx, rect_fixed, (a: &[f64], x: &[f64], y: &mut [f64]));
with_avx_returning!(dot_avx, dot_fixed, (a: &[f64], b: &[f64]) -> f64);
with_avx_returning!(max_abs_avx, max_abs_fixed, (x: &[f64]) -> f64);

fn pick_mul_to<const K: usize>() -> MulTo {
    if avx() { mul_to_avx::<K> } else { mul_to_fixed::<K> }
}

#[inline(always)]
fn mul_to_fixed<const K: usize>(a: &[f64], x: &[f64], y: &mut [f64]) {
    let (a, x, y) = (&a[..K * K], &x[..K], &mut y[..K]);
    let mut acc = [0.0f64; K];
    for j in 0..K {
        for i in 0..K {
            acc[i] += a[j * K + i] * x[j];
        }
    }
    y.copy_from_slice(&acc);
}

/// y = (A x) f for a column-major k x k matrix A, returning max |y_i| (a
/// NaN passed over): (A, x, f, y). A Taylor term of the exact solver in one
/// pass, the same bits as [`mul_to_for`]'s product, scaled, and
/// [`max_abs_for`].
pub type MulScaleMax = fn(&[f64], &[f64], f64, &mut [f64]) -> f64;

/// The [`MulScaleMax`] kernel for k x k matrices, fixed-size for k in
/// 1..=[`MAX`].
pub fn mul_scale_max_for(k: usize) -> MulScaleMax {
    if k == 0 || k > MAX { mul_scale_max_dynamic } else { by_size!(k, pick_mul_scale_max()) }
}

fn pick_mul_scale_max<const K: usize>() -> MulScaleMax {
    if avx() { mul_scale_max_avx::<K> } else { mul_scale_max_fixed::<K> }
}

#[inline(always)]
fn mul_scale_max_fixed<const K: usize>(a: &[f64], x: &[f64], f: f64, y: &mut [f64]) -> f64 {
    mul_to_fixed::<K>(a, x, y);
    for v in y[..K].iter_mut() {
        *v *= f;
    }
    max_abs_fixed::<K>(y)
}

fn mul_scale_max_dynamic(a: &[f64], x: &[f64], f: f64, y: &mut [f64]) -> f64 {
    mul_to_dynamic(a, x, y);
    y.iter_mut().for_each(|v| *v *= f);
    max_abs_dynamic(y)
}

fn mul_to_dynamic(a: &[f64], x: &[f64], y: &mut [f64]) {
    let k = x.len();
    y.fill(0.0);
    for (col, xj) in a.chunks_exact(k).zip(x) {
        for (yi, aij) in y.iter_mut().zip(col) {
            *yi += aij * xj;
        }
    }
}

/// Whether every z_i is finite: v * 0 is 0 for a finite v and NaN for
/// the others, so four interleaved sums of it are NaN exactly when one is
/// not finite (no branch per component).
pub fn all_finite(z: &[f64]) -> bool {
    let mut acc = [0.0f64; 4];
    let chunks = z.chunks_exact(4);
    let tail = chunks.remainder().iter().fold(0.0, |a, v| a + v * 0.0);
    for c in chunks {
        for i in 0..4 {
            acc[i] += c[i] * 0.0;
        }
    }
    !(acc[0] + acc[1] + acc[2] + acc[3] + tail).is_nan()
}

/// [`all_finite`] for vectors of length k, fixed-size for k in 1..=[`MAX`]
/// (the exact solver checks its state at every step).
pub fn all_finite_for(k: usize) -> fn(&[f64]) -> bool {
    if k == 0 || k > MAX { all_finite } else { by_size!(k, pick_all_finite()) }
}

fn pick_all_finite<const K: usize>() -> fn(&[f64]) -> bool {
    all_finite_fixed::<K>
}

fn all_finite_fixed<const K: usize>(z: &[f64]) -> bool {
    let z: &[f64; K] = z[..K].try_into().expect("K values");
    let mut acc = [0.0f64; 4];
    for (i, v) in z.iter().enumerate() {
        acc[i % 4] += v * 0.0;
    }
    !(acc[0] + acc[1] + acc[2] + acc[3]).is_nan()
}

/// A small rectangular matrix, for the product y = A x at every step or
/// output of a run. Leading rows that pick one component (a single 1,
/// zeros elsewhere: a displacement among the outputs, u' = v among the
/// rates) are copies; the R others are summed with R a compile-time
/// constant (R <= [`MAX`]), so that their sums stay in registers across
/// the columns. Each y_i is summed over the columns in order, as
/// nalgebra's product does, whichever copy runs.
#[derive(Debug, Clone)]
pub struct Rect {
    rows: usize,
    cols: usize,
    /// The components the leading rows pick.
    picks: Vec<usize>,
    /// The other rows, column-major.
    dense: Vec<f64>,
    kernel: fn(&[f64], &[f64], &mut [f64]),
}

impl Rect {
    /// The product's form of `a` (any shape).
    pub fn new(a: &nalgebra::DMatrix<f64>) -> Rect {
        let (rows, cols) = a.shape();
        let pick = |r: usize| {
            let row = a.row(r);
            let one = row.iter().position(|v| *v != 0.0)?;
            (row[one] == 1.0 && row.iter().filter(|v| **v != 0.0).count() == 1).then_some(one)
        };
        let picks: Vec<usize> = (0..rows).map_while(pick).collect();
        let r = rows - picks.len();
        let dense = a.rows(picks.len(), r).iter().copied().collect();
        let kernel = if r == 0 || r > MAX { rect_dynamic } else { by_size!(r, pick_rect()) };
        Rect { rows, cols, picks, dense, kernel }
    }

    /// The number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// y = A x; `x` has the matrix's columns, `y` its rows.
    pub fn mul(&self, x: &[f64], y: &mut [f64]) {
        assert!(x.len() == self.cols && y.len() == self.rows, "Rect::mul: sizes");
        let (picked, dense) = y.split_at_mut(self.picks.len());
        for (yi, j) in picked.iter_mut().zip(&self.picks) {
            // + 0.0: the sum from zero of the other rows, whose -0 is 0.
            *yi = x[*j] + 0.0;
        }
        if !dense.is_empty() {
            (self.kernel)(&self.dense, x, dense)
        }
    }
}

fn pick_rect<const R: usize>() -> fn(&[f64], &[f64], &mut [f64]) {
    if avx() { rect_avx::<R> } else { rect_fixed::<R> }
}

#[inline(always)]
fn rect_fixed<const R: usize>(a: &[f64], x: &[f64], y: &mut [f64]) {
    let mut acc = [0.0f64; R];
    for (col, xj) in a.chunks_exact(R).zip(x) {
        let col: &[f64; R] = col.try_into().expect("R rows a column");
        for i in 0..R {
            acc[i] += col[i] * xj;
        }
    }
    y[..R].copy_from_slice(&acc);
}

fn rect_dynamic(a: &[f64], x: &[f64], y: &mut [f64]) {
    y.fill(0.0);
    for (col, xj) in a.chunks_exact(y.len().max(1)).zip(x) {
        for (yi, aij) in y.iter_mut().zip(col) {
            *yi += aij * xj;
        }
    }
}

/// a . b for vectors of length k: (a, b).
pub type Dot = fn(&[f64], &[f64]) -> f64;

/// max |x_i| of a vector of length k.
pub type MaxAbs = fn(&[f64]) -> f64;

/// The a . b kernel for length k, summed in four interleaved sums (vector
/// code, no chain of k dependent additions; the event checks compare it
/// with a margin, they need no particular order), the same bits whatever k
/// selects: fixed-size for k in 1..=[`MAX`], else a dynamic loop.
pub fn dot_for(k: usize) -> Dot {
    if k == 0 || k > MAX { dot_dynamic } else { by_size!(k, pick_dot()) }
}

/// The max |x_i| kernel for length k (0 for an empty x; a NaN is passed
/// over), fixed-size for k in 1..=[`MAX`].
pub fn max_abs_for(k: usize) -> MaxAbs {
    if k == 0 || k > MAX { max_abs_dynamic } else { by_size!(k, pick_max_abs()) }
}

fn pick_dot<const K: usize>() -> Dot {
    if avx() { dot_avx::<K> } else { dot_fixed::<K> }
}

fn pick_max_abs<const K: usize>() -> MaxAbs {
    if avx() { max_abs_avx::<K> } else { max_abs_fixed::<K> }
}

#[inline(always)]
fn dot_fixed<const K: usize>(a: &[f64], b: &[f64]) -> f64 {
    // dot_dynamic's sums with the length known, so that the loops unroll.
    let (a, b) = (&a[..K], &b[..K]);
    let full = K / 4 * 4;
    let mut acc = [0.0f64; 4];
    for c in (0..full).step_by(4) {
        for i in 0..4 {
            acc[i] += a[c + i] * b[c + i];
        }
    }
    let tail: f64 = a[full..].iter().zip(&b[full..]).map(|(x, y)| x * y).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

#[inline(always)]
fn dot_dynamic(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca.remainder().iter().zip(cb.remainder()).map(|(x, y)| x * y).sum();
    for (x, y) in ca.zip(cb) {
        for i in 0..4 {
            acc[i] += x[i] * y[i];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

#[inline(always)]
fn max_abs_fixed<const K: usize>(x: &[f64]) -> f64 {
    // f64::max passes a NaN over as the comparisons of max_abs_dynamic do,
    // and compiles to vector maxima without a branch.
    let x = &x[..K];
    let full = K / 4 * 4;
    let mut acc = [0.0f64; 4];
    for c in (0..full).step_by(4) {
        for i in 0..4 {
            acc[i] = acc[i].max(x[c + i].abs());
        }
    }
    x[full..].iter().chain(&acc).fold(0.0f64, |a, v| a.max(v.abs()))
}

#[inline(always)]
fn max_abs_dynamic(x: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let chunks = x.chunks_exact(4);
    let tail = chunks.remainder().iter().fold(0.0f64, |a, v| if v.abs() > a { v.abs() } else { a });
    for c in chunks {
        for i in 0..4 {
            if c[i].abs() > acc[i] {
                acc[i] = c[i].abs();
            }
        }
    }
    acc.iter().fold(tail, |a, v| if *v > a { *v } else { a })
}

fn pick_mul_in_place<const K: usize>() -> MulInPlace {
    if avx() { mul_in_place_avx::<K> } else { mul_in_place_fixed::<K> }
}

fn pick_mul_acc<const K: usize>() -> MulAcc {
    if avx() { mul_acc_avx::<K> } else { mul_acc_fixed::<K> }
}

fn invert_fixed<const K: usize>(a: &[f64], inv: &mut [f64]) -> bool {
    // Row-major copies: the eliminations below work on whole rows.
    let mut m = [[0.0f64; K]; K];
    let mut r = [[0.0f64; K]; K];
    for c in 0..K {
        for i in 0..K {
            m[i][c] = a[c * K + i];
        }
        r[c][c] = 1.0;
    }
    for col in 0..K {
        let mut piv = col;
        for i in col + 1..K {
            if m[i][col].abs() > m[piv][col].abs() {
                piv = i;
            }
        }
        let p = m[piv][col];
        if !(p != 0.0 && p.is_finite()) {
            return false;
        }
        m.swap(col, piv);
        r.swap(col, piv);
        let inv_p = 1.0 / p;
        let (mrow, rrow) = (m[col], r[col]);
        for i in 0..K {
            if i != col {
                let l = m[i][col] * inv_p;
                if l != 0.0 {
                    for c in 0..K {
                        m[i][c] -= l * mrow[c];
                        r[i][c] -= l * rrow[c];
                    }
                }
            }
        }
        for c in 0..K {
            m[col][c] *= inv_p;
            r[col][c] *= inv_p;
        }
    }
    for c in 0..K {
        for i in 0..K {
            inv[c * K + i] = r[i][c];
        }
    }
    true
}

#[inline(always)]
fn mul_in_place_fixed<const K: usize>(a: &[f64], x: &mut [f64]) {
    // Fixed-size copies compile to register moves, not memcpy calls.
    let (a, x) = (&a[..K * K], &mut x[..K]);
    let mut b = [0.0f64; K];
    b.copy_from_slice(x);
    let mut y = [0.0f64; K];
    for j in 0..K {
        for i in 0..K {
            y[i] += a[j * K + i] * b[j];
        }
    }
    x.copy_from_slice(&y);
}

#[inline(always)]
fn mul_acc_fixed<const K: usize>(a: &[f64], x: &[f64], alpha: f64, y: &mut [f64]) {
    // With both sizes known the loops unroll into straight vector code (a
    // dynamic column count costs about 1.7 times the instructions at k = 11),
    // and the sums stay in registers.
    let (a, x, y) = (&a[..K * K], &x[..K], &mut y[..K]);
    for j in 0..K {
        let xj = alpha * x[j];
        for i in 0..K {
            y[i] += a[j * K + i] * xj;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn inverse_and_product_match_nalgebra_on_every_size() {
        for k in 1..=MAX {
            // A first pivot of zero forces a row swap.
            let w = DMatrix::from_fn(k, k, |r, c| {
                if r == c && r > 0 {
                    3.0
                } else {
                    ((r * 7 + c * 3) % 11) as f64 / 5.0 - 1.0 + if r == 0 && c == 0 { 0.2 } else { 0.0 }
                }
            });
            let w = if k > 1 {
                let mut w = w;
                w[(0, 0)] = 0.0;
                w
            } else {
                w
            };
            let mut inv = vec![0.0; k * k];
            assert!(invert(k, w.as_slice(), &mut inv), "k = {k}");
            let b = DVector::from_fn(k, |i, _| (i as f64 * 1.3).sin() + 0.5);
            let mut x = b.as_slice().to_vec();
            mul_in_place_for(k)(&inv, &mut x);
            let expected = w.clone().lu().solve(&b).unwrap();
            let err = (DVector::from_vec(x) - &expected).amax();
            assert!(err < 1e-12 * expected.amax().max(1.0), "k = {k}: error {err:e}");
        }
    }

    #[test]
    fn product_accumulates() {
        let a = DMatrix::from_fn(5, 5, |r, c| (r as f64 - 2.0) * 0.3 + c as f64 * 0.1);
        let x = DVector::from_fn(5, |i, _| (i as f64).cos());
        let mut y = vec![1.0; 5];
        mul_acc_for(5)(a.as_slice(), x.as_slice(), -2.0, &mut y);
        let expected = DVector::from_element(5, 1.0) - 2.0 * &a * &x;
        assert!((DVector::from_vec(y) - expected).amax() < 1e-13);
    }

    #[test]
    fn product_to_is_nalgebras_to_the_bit_on_every_size() {
        // The same column order as nalgebra's product: the exact solver's
        // results do not depend on which kernel a size gets.
        for k in 1..=MAX + 3 {
            let a = DMatrix::from_fn(k, k, |r, c| ((r * 5 + c * 3) % 7) as f64 / 3.0 - 0.9 + 1e-3 * c as f64);
            let x = DVector::from_fn(k, |i, _| (i as f64 * 0.7).sin() - 0.2);
            let mut y = vec![f64::NAN; k];
            mul_to_for(k)(a.as_slice(), x.as_slice(), &mut y);
            assert_eq!(y.as_slice(), (&a * &x).as_slice(), "k = {k}");
        }
    }

    #[test]
    fn avx_and_baseline_kernels_give_the_same_bits() {
        fn each<const K: usize>() {
            let a: Vec<f64> =
                (0..K * K).map(|i| ((i * 37 % 101) as f64 / 7.0 - 6.0) * 1.0001f64.powi(i as i32)).collect();
            let x: Vec<f64> = (0..K).map(|i| (i as f64 * 0.9).cos() * 1e3 + 1e-7).collect();
            let (mut y0, mut y1) = (vec![0.5; K], vec![0.5; K]);
            mul_to_fixed::<K>(&a, &x, &mut y0);
            mul_to_avx::<K>(&a, &x, &mut y1);
            assert_eq!(y0, y1, "y = A x, K = {K}");
            mul_acc_fixed::<K>(&a, &x, -0.7, &mut y0);
            mul_acc_avx::<K>(&a, &x, -0.7, &mut y1);
            assert_eq!(y0, y1, "y += alpha A x, K = {K}");
            mul_in_place_fixed::<K>(&a, &mut y0);
            mul_in_place_avx::<K>(&a, &mut y1);
            assert_eq!(y0, y1, "x <- A x, K = {K}");
        }
        if !avx() {
            return;
        }
        each::<1>();
        each::<5>();
        each::<11>();
        each::<14>();
        each::<16>();
    }

    #[test]
    fn dot_and_max_abs_give_the_same_bits_on_every_size() {
        // The event checks must not depend on which kernel a length gets.
        for k in 0..=MAX + 3 {
            let a: Vec<f64> = (0..k).map(|i| ((i * 37 % 101) as f64 / 7.0 - 6.0) * 1.0001f64.powi(i as i32)).collect();
            let b: Vec<f64> = (0..k).map(|i| (i as f64 * 0.9).cos() * 1e3 + 1e-7).collect();
            assert_eq!(dot_for(k)(&a, &b).to_bits(), dot_dynamic(&a, &b).to_bits(), "dot, k = {k}");
            let plain = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert_eq!(max_abs_for(k)(&a), plain, "max |a|, k = {k}");
            assert_eq!(max_abs_for(k)(&a), max_abs_dynamic(&a), "max |a|, k = {k}");
            if k > 0 {
                let mut with_nan = a.clone();
                with_nan[k / 2] = f64::NAN;
                let others = with_nan.iter().filter(|v| !v.is_nan()).fold(0.0f64, |m, v| m.max(v.abs()));
                assert_eq!(max_abs_for(k)(&with_nan), others, "a NaN passed over, k = {k}");
                assert_eq!(max_abs_dynamic(&with_nan), others, "a NaN passed over, k = {k}");
            }
            let exact: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            assert!((dot_for(k)(&a, &b) - exact).abs() <= 1e-12 * exact.abs().max(1.0), "k = {k}");
        }
    }

    #[test]
    fn rect_product_is_nalgebras_to_the_bit() {
        for cols in 0..=MAX + 2 {
            for rows in [0, 1, 3, 4, 7, 17, 20] {
                let mut a =
                    DMatrix::from_fn(rows, cols, |r, c| ((r * 5 + c * 3) % 7) as f64 / 3.0 - 0.9 + 1e-3 * c as f64);
                // Leading rows that pick a component (copies), and a -0 among x.
                for r in 0..rows.min(cols).min(3) {
                    a.row_mut(r).fill(0.0);
                    a[(r, (r * 2) % cols)] = 1.0;
                }
                let mut x = DVector::from_fn(cols, |i, _| (i as f64 * 0.7).sin() - 0.2);
                if cols > 0 {
                    x[0] = -0.0;
                }
                let rect = Rect::new(&a);
                assert_eq!(rect.picks.len(), rows.min(cols).min(3), "{rows} x {cols}");
                let mut y = vec![f64::NAN; rows];
                rect.mul(x.as_slice(), &mut y);
                assert_eq!(y.as_slice(), (&a * &x).as_slice(), "{rows} x {cols}");
                let dense = &y[rect.picks.len()..];
                let mut y1 = vec![f64::NAN; dense.len()];
                rect_dynamic(&rect.dense, x.as_slice(), &mut y1);
                assert_eq!(dense, y1, "{rows} x {cols}: the dynamic copy");
                if (1..=MAX).contains(&dense.len()) {
                    by_size!(dense.len(), check_copies(&rect.dense, x.as_slice(), dense));
                }
            }
        }
        fn check_copies<const R: usize>(a: &[f64], x: &[f64], want: &[f64]) {
            let (mut y0, mut y1) = (vec![0.0; R], vec![1.0; R]);
            rect_fixed::<R>(a, x, &mut y0);
            assert_eq!(y0, want, "R = {R}");
            if avx() {
                rect_avx::<R>(a, x, &mut y1);
                assert_eq!(y1, want, "R = {R}, AVX");
            }
        }
    }

    #[test]
    fn a_taylor_term_is_the_product_scaled_and_its_maximum() {
        for k in 1..=MAX + 2 {
            let a = DMatrix::from_fn(k, k, |r, c| ((r * 5 + c * 3) % 7) as f64 / 3.0 - 0.9 + 1e-3 * c as f64);
            let x = DVector::from_fn(k, |i, _| (i as f64 * 0.7).sin() - 0.2);
            let (mut y, mut want) = (vec![f64::NAN; k], vec![f64::NAN; k]);
            let size = mul_scale_max_for(k)(a.as_slice(), x.as_slice(), 0.37, &mut y);
            mul_to_for(k)(a.as_slice(), x.as_slice(), &mut want);
            want.iter_mut().for_each(|v| *v *= 0.37);
            assert_eq!(y, want, "k = {k}");
            assert_eq!(size, max_abs_for(k)(&want), "k = {k}");
        }
    }

    #[test]
    fn all_finite_finds_every_non_finite_value() {
        for k in 0..=MAX + 2 {
            assert!(all_finite(&vec![-1e308; k]), "k = {k}");
            assert!(all_finite_for(k)(&vec![-1e308; k]), "k = {k}");
            for i in 0..k {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    let mut z = vec![1.5; k];
                    z[i] = bad;
                    assert!(!all_finite(&z), "k = {k}, z[{i}] = {bad}");
                    assert!(!all_finite_for(k)(&z), "k = {k}, z[{i}] = {bad}");
                }
            }
        }
    }

    #[test]
    #[should_panic(expected = "at most 16")]
    fn sizes_beyond_the_kernels_are_refused() {
        let _ = mul_acc_for(MAX + 1);
    }

    #[test]
    #[should_panic]
    fn short_matrices_are_refused() {
        mul_acc_for(3)(&[1.0; 8], &[1.0; 3], 1.0, &mut [0.0; 3]);
    }

    #[test]
    fn singular_matrix_is_reported() {
        assert!(!invert(2, &[1.0, 2.0, 2.0, 4.0], &mut [0.0; 4]));
    }
}
