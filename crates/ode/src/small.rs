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
            k => panic!("small-matrix kernel called with k = {k} (at most {})", $crate::small::MAX),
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

with_avx!(mul_to_avx, mul_to_fixed, (a: &[f64], x: &[f64], y: &mut [f64]));
with_avx!(mul_acc_avx, mul_acc_fixed, (a: &[f64], x: &[f64], alpha: f64, y: &mut [f64]));
with_avx!(mul_in_place_avx, mul_in_place_fixed, (a: &[f64], x: &mut [f64]));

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

fn mul_to_dynamic(a: &[f64], x: &[f64], y: &mut [f64]) {
    let k = x.len();
    y.fill(0.0);
    for (col, xj) in a.chunks_exact(k).zip(x) {
        for (yi, aij) in y.iter_mut().zip(col) {
            *yi += aij * xj;
        }
    }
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
