//! The poly-reference least-squares complex frequency-domain estimator
//! (pLSCF, known commercially as PolyMAX): Guillaume, Verboven, Vanlanduit,
//! Van der Auweraer & Peeters, "A poly-reference implementation of the
//! least-squares complex frequency-domain estimator", IMAC XXI, 2003;
//! Peeters, Van der Auweraer, Guillaume & Leuridan, "The PolyMAX
//! frequency-domain method: a new standard for modal parameter estimation?",
//! Shock and Vibration 11, 2004.
//!
//! Each output's FRF row H_o (1 x Ni) is modelled as a right matrix-fraction
//! H_o = B_o(z) A(z)^-1 with z = exp(i omega dt), dt = 1 / (2 f_hi), and
//! polynomials of order n with a common matrix denominator A (Ni x Ni). The
//! linearised least-squares problem is reduced to the denominator alone
//! (the normal equations' "reduced" form): M = sum_o (T_o - S_o^T R^-1 S_o),
//! solved with the highest coefficient fixed to the identity. The poles are
//! the eigenvalues of A's block companion matrix, lambda = ln(z) / dt.
//!
//! Because the basis is z^r, every entry of R, S_o and T_o depends only on
//! the difference of the two powers (the matrices are block Toeplitz): all
//! orders are built from the sums sum_k z_k^m H_k, computed once for the
//! highest order. With one reference this is LSCF (Ni = 1), the common-
//! denominator form that sdypy-EMA's `lscf` also implements.
//!
//! Each output is weighted by the inverse of its rms over the band, so that a
//! weak FRF (a point near a node) counts as much as a strong one.

use nalgebra::{DMatrix, DVector, Schur};

use crate::{C64, FrfSet, ModalError};

/// What to sweep.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LscfOptions {
    /// Frequency band fitted, Hz.
    pub band_hz: (f64, f64),
    /// Highest model order (denominator degree).
    pub max_order: usize,
    /// Lowest model order.
    pub min_order: usize,
    /// Step between orders (2 keeps the number of complex pairs stepping by one
    /// for a single reference).
    pub order_step: usize,
}

impl LscfOptions {
    /// Orders 2, 4, ... up to `max_order` over `band_hz`.
    pub fn new(band_hz: (f64, f64), max_order: usize) -> LscfOptions {
        LscfOptions { band_hz, max_order, min_order: 2, order_step: 2 }
    }

    /// The orders the sweep visits.
    pub fn orders(&self) -> Vec<usize> {
        (self.min_order.max(1)..=self.max_order).step_by(self.order_step.max(1)).collect()
    }
}

/// One pole of a model order.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Pole {
    /// The continuous-time pole, rad/s (negative real part when stable).
    #[serde(serialize_with = "crate::ser::complex")]
    pub lambda: C64,
    /// Undamped natural frequency |lambda| / 2 pi, Hz.
    pub frequency_hz: f64,
    /// Damping ratio -Re(lambda) / |lambda|.
    pub damping_ratio: f64,
    /// The model's own mode shape at this pole, per output (from the
    /// numerator: B_o(z) v), for the shape criterion of the stabilisation.
    #[serde(skip)]
    pub shape: Vec<C64>,
    /// Participation factor per reference (A(z)'s null vector).
    #[serde(skip)]
    pub participation: Vec<C64>,
}

impl Pole {
    /// A pole from its continuous-time value.
    pub fn from_lambda(lambda: C64) -> Pole {
        let w = lambda.norm();
        Pole {
            lambda,
            frequency_hz: w / (2.0 * std::f64::consts::PI),
            damping_ratio: if w > 0.0 { -lambda.re / w } else { 0.0 },
            shape: Vec::new(),
            participation: Vec::new(),
        }
    }

    /// The pole with natural frequency `f_hz` and damping ratio `zeta`.
    pub fn from_modal(f_hz: f64, zeta: f64) -> Pole {
        let w = 2.0 * std::f64::consts::PI * f_hz;
        Pole::from_lambda(C64::new(-zeta * w, w * (1.0 - zeta * zeta).max(0.0).sqrt()))
    }
}

/// The physical poles of one model order: upper half-plane, stable, with
/// their natural frequency inside the band.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct OrderPoles {
    /// The model order.
    pub order: usize,
    /// Its physical poles.
    pub poles: Vec<Pole>,
}

/// The highest model order that `lines` frequency lines of `no` outputs and
/// `ni` references determine: the equations (lines x No complex) must be at
/// least twice the unknowns of numerator and denominator, (p + 1)(1 + Ni),
/// so that the fit is overdetermined.
pub fn max_order_for(lines: usize, no: usize, ni: usize) -> usize {
    (lines * no / (2 * (1 + ni))).saturating_sub(1)
}

/// The lines a model of order p needs (the inverse of [`max_order_for`]).
pub fn lines_needed(p: usize, no: usize, ni: usize) -> usize {
    (2 * (p + 1) * (1 + ni)).div_ceil(no.max(1))
}

/// Sums over the band that every order's matrices are built from.
struct Moments {
    /// c[m] = sum_k z_k^m, m = 0..=2p (only 0..=p are used).
    c: Vec<C64>,
    /// g[o][j][m + p] = sum_k w_o z_k^m H_oj,k for m = -p..=p.
    g: Vec<Vec<Vec<C64>>>,
    /// t[i][j][m] = sum_o sum_k w_o^2 z_k^m conj(H_oi,k) H_oj,k, m = 0..=p.
    t: Vec<Vec<Vec<C64>>>,
    p: usize,
}

fn moments(set: &FrfSet, lines: &[usize], dt: f64, p: usize, weights: &[f64]) -> Moments {
    let ni = set.references.len();
    let no = set.outputs.len();
    // Real and imaginary parts in arrays of their own, so that each sum
    // over the lines is four real dot products the compiler vectorises.
    let (mut zr, mut zi): (Vec<f64>, Vec<f64>) = (vec![1.0; lines.len()], vec![0.0; lines.len()]);
    let (wr, wi): (Vec<f64>, Vec<f64>) = lines
        .iter()
        .map(|&k| {
            let z = C64::from_polar(1.0, 2.0 * std::f64::consts::PI * set.freq_hz[k] * dt);
            (z.re, z.im)
        })
        .unzip();
    let mut c = vec![C64::new(0.0, 0.0); p + 1];
    let mut g = vec![vec![vec![C64::new(0.0, 0.0); 2 * p + 1]; ni]; no];
    let mut t = vec![vec![vec![C64::new(0.0, 0.0); p + 1]; ni]; ni];
    // Weighted FRFs, and the products conj(H_oi) H_oj summed over outputs.
    let split = |v: Vec<C64>| -> (Vec<f64>, Vec<f64>) { v.iter().map(|x| (x.re, x.im)).unzip() };
    let hw: Vec<Vec<(Vec<f64>, Vec<f64>)>> = (0..no)
        .map(|o| (0..ni).map(|j| split(lines.iter().map(|&k| set.h[o][j][k] * weights[o]).collect())).collect())
        .collect();
    let prod: Vec<Vec<(Vec<f64>, Vec<f64>)>> = (0..ni)
        .map(|i| {
            (0..ni)
                .map(|j| {
                    split(
                        (0..lines.len())
                            .map(|k| {
                                (0..no)
                                    .map(|o| {
                                        let (a, b) = (&hw[o][i], &hw[o][j]);
                                        C64::new(a.0[k], a.1[k]).conj() * C64::new(b.0[k], b.1[k])
                                    })
                                    .sum()
                            })
                            .collect(),
                    )
                })
                .collect()
        })
        .collect();
    for m in 0..=p {
        if m > 0 {
            // Powers z^m by repeated multiplication, renormalised to the
            // unit circle each step so that rounding does not grow with m.
            for k in 0..zr.len() {
                let (re, im) = (zr[k] * wr[k] - zi[k] * wi[k], zr[k] * wi[k] + zi[k] * wr[k]);
                // |z| is 1 to rounding: no overflow for hypot to guard.
                let norm = (re * re + im * im).sqrt();
                zr[k] = re / norm;
                zi[k] = im / norm;
            }
        }
        c[m] = C64::new(zr.iter().sum(), zi.iter().sum());
        for o in 0..no {
            for j in 0..ni {
                let (hr, hi) = &hw[o][j];
                let [rr, ii, ri, ir] = products(&zr, &zi, hr, hi);
                // z h and conj(z) h.
                g[o][j][p + m] = C64::new(rr - ii, ri + ir);
                g[o][j][p - m] = C64::new(rr + ii, ri - ir);
            }
        }
        for i in 0..ni {
            for j in 0..ni {
                let (pr, pi) = &prod[i][j];
                let [rr, ii, ri, ir] = products(&zr, &zi, pr, pi);
                t[i][j][m] = C64::new(rr - ii, ri + ir);
            }
        }
    }
    Moments { c, g, t, p }
}

/// The four real dot products of a complex product summed over lines:
/// sum zr hr, sum zi hi, sum zr hi, sum zi hr, each in eight running sums
/// (one running sum is a chain of dependent adds the compiler may not
/// reorder into vector registers).
fn products(zr: &[f64], zi: &[f64], hr: &[f64], hi: &[f64]) -> [f64; 4] {
    let mut acc = [[0.0f64; 8]; 4];
    let chunks = zr.chunks_exact(8).zip(zi.chunks_exact(8)).zip(hr.chunks_exact(8).zip(hi.chunks_exact(8)));
    for ((a, b), (c, d)) in chunks {
        for l in 0..8 {
            acc[0][l] += a[l] * c[l];
            acc[1][l] += b[l] * d[l];
            acc[2][l] += a[l] * d[l];
            acc[3][l] += b[l] * c[l];
        }
    }
    let mut out = acc.map(|a| a.iter().sum::<f64>());
    let n = zr.len() / 8 * 8;
    for k in n..zr.len() {
        out[0] += zr[k] * hr[k];
        out[1] += zi[k] * hi[k];
        out[2] += zr[k] * hi[k];
        out[3] += zi[k] * hr[k];
    }
    out
}

impl Moments {
    fn c_at(&self, m: isize) -> C64 {
        if m >= 0 { self.c[m as usize] } else { self.c[(-m) as usize].conj() }
    }
    fn g_at(&self, o: usize, j: usize, m: isize) -> C64 {
        self.g[o][j][(self.p as isize + m) as usize]
    }
    fn t_at(&self, i: usize, j: usize, m: isize) -> C64 {
        if m >= 0 { self.t[i][j][m as usize] } else { self.t[j][i][(-m) as usize].conj() }
    }
}

/// Runs the estimator at every order of `opts`. Fails when the band holds
/// too few lines, names the reason; an order whose system is singular is
/// skipped (its poles are simply absent from the diagram).
pub fn lscf(set: &FrfSet, opts: &LscfOptions) -> Result<Vec<OrderPoles>, ModalError> {
    set.validate()?;
    let (lo, hi) = opts.band_hz;
    if !(lo.is_finite() && hi.is_finite() && hi > lo && lo >= 0.0) {
        return Err(ModalError::Input(format!("band {lo}-{hi} Hz: expected 0 <= LO < HI")));
    }
    let lines = set.band_lines(opts.band_hz);
    let ni = set.references.len();
    let no = set.outputs.len();
    let p = opts.max_order;
    if p == 0 || p > max_order_for(lines.len(), no, ni) {
        return Err(ModalError::BandTooNarrow {
            lo_hz: lo,
            hi_hz: hi,
            lines: lines.len(),
            order: p,
            needed: lines_needed(p.max(1), no, ni),
        });
    }
    let dt = 1.0 / (2.0 * set.freq_hz[*lines.last().expect("lines checked non-empty")]);
    let weights: Vec<f64> = (0..no)
        .map(|o| {
            let ss: f64 = (0..ni).flat_map(|j| lines.iter().map(move |&k| set.h[o][j][k].norm_sqr())).sum();
            let rms = (ss / (lines.len() * ni) as f64).sqrt();
            if rms > 0.0 { 1.0 / rms } else { 0.0 }
        })
        .collect();
    if weights.iter().all(|w| *w == 0.0) {
        return Err(ModalError::Input(format!("every FRF is zero in {lo}-{hi} Hz")));
    }
    let mom = moments(set, &lines, dt, p, &weights);
    let reduced = Reduced::new(&mom, ni, no);
    let mut orders = opts.orders();
    orders.sort_unstable();
    let mut out = Vec::new();
    let mut acc = reduced.as_ref().map(|r| r.start());
    for n in orders {
        let poles = match (&reduced, &mut acc) {
            (Some(r), Some(a)) => {
                r.grow(a, n + 1);
                order_poles(r.order(&mom, a, n), &|alpha| r.numerators(n, alpha), n, ni, dt, opts.band_hz, &weights)
            }
            _ => per_order(&mom, n, ni, no).and_then(|(m, s_all)| {
                let numerators = |alpha: &DMatrix<f64>| Some(s_all.iter().map(|rs| -(rs * alpha)).collect());
                order_poles(m, &numerators, n, ni, dt, opts.band_hz, &weights)
            }),
        };
        if let Some(poles) = poles {
            out.push(OrderPoles { order: n, poles });
        }
    }
    Ok(out)
}

/// The reduced normal equations of every order from those of the highest
/// (Peeters et al. 2004's M = T - sum_o S_o^T R^-1 S_o): each order's R, S_o
/// and T are the leading blocks of the highest order's, and so is R's
/// Cholesky factor L. With W_o = L^-1 S_o once, S_o^T R^-1 S_o of order n
/// is the sum over W_o's first n + 1 rows of their outer products, which
/// grows by two rows an order: the sweep costs one triangular solve per
/// output and rank-one updates, where a solve and a product per order and
/// output cost a sixth of an identification.
struct Reduced {
    /// R's Cholesky factor at the highest order, lower.
    l: DMatrix<f64>,
    /// W_o = L^-1 S_o at the highest order, per output.
    w: Vec<DMatrix<f64>>,
    ni: usize,
}

/// The running sum of W_o's rows' outer products over the outputs.
struct Grown {
    sum: DMatrix<f64>,
    rows: usize,
}

impl Reduced {
    /// None where R of the highest order is not positive definite (each
    /// order is then solved on its own, as [`per_order`] does).
    fn new(mom: &Moments, ni: usize, no: usize) -> Option<Reduced> {
        let q = mom.p + 1;
        let r = DMatrix::from_fn(q, q, |a, b| mom.c_at(b as isize - a as isize).re);
        let l = r.cholesky()?.unpack();
        let w = (0..no)
            .map(|o| {
                let s = DMatrix::from_fn(q, q * ni, |a, b| -mom.g_at(o, b % ni, (b / ni) as isize - a as isize).re);
                l.solve_lower_triangular(&s)
            })
            .collect::<Option<Vec<_>>>()?;
        Some(Reduced { l, w, ni })
    }

    fn start(&self) -> Grown {
        let k = self.w.first().map_or(0, |w| w.ncols());
        Grown { sum: DMatrix::zeros(k, k), rows: 0 }
    }

    /// Adds W_o's rows up to `rows` to the running sum.
    fn grow(&self, g: &mut Grown, rows: usize) {
        for w in &self.w {
            for r in g.rows..rows {
                let row = w.row(r);
                g.sum.ger(1.0, &row.transpose(), &row.transpose(), 1.0);
            }
        }
        g.rows = g.rows.max(rows);
    }

    /// M of order `n`, from the sum grown to its n + 1 rows.
    fn order(&self, mom: &Moments, g: &Grown, n: usize) -> DMatrix<f64> {
        let (q, ni) = (n + 1, self.ni);
        DMatrix::from_fn(q * ni, q * ni, |a, b| {
            mom.t_at(a % ni, b % ni, (b / ni) as isize - (a / ni) as isize).re - g.sum[(a, b)]
        })
    }

    /// Each output's numerator beta_o = -R^-1 S_o alpha of order `n`, as
    /// -L^-T (W_o alpha): a product and a triangular solve of alpha's
    /// columns, not of S_o's.
    fn numerators(&self, n: usize, alpha: &DMatrix<f64>) -> Option<Vec<DMatrix<f64>>> {
        let q = n + 1;
        let ln = self.l.view((0, 0), (q, q));
        self.w
            .iter()
            .map(|w| ln.tr_solve_lower_triangular(&(w.view((0, 0), (q, q * self.ni)) * alpha)).map(|b| -b))
            .collect()
    }
}

/// M and R^-1 S_o of order `n` solved on its own; None where its R is not
/// positive definite.
fn per_order(mom: &Moments, n: usize, ni: usize, no: usize) -> Option<(DMatrix<f64>, Vec<DMatrix<f64>>)> {
    let q = n + 1;
    let r = DMatrix::from_fn(q, q, |a, b| mom.c_at(b as isize - a as isize).re);
    let chol = r.cholesky()?;
    let mut m =
        DMatrix::from_fn(q * ni, q * ni, |a, b| mom.t_at(a % ni, b % ni, (b / ni) as isize - (a / ni) as isize).re);
    let mut s_all = Vec::with_capacity(no);
    for o in 0..no {
        let s = DMatrix::from_fn(q, q * ni, |a, b| -mom.g_at(o, b % ni, (b / ni) as isize - a as isize).re);
        let rinv_s = chol.solve(&s);
        m -= s.transpose() * &rinv_s;
        s_all.push(rinv_s);
    }
    Some((m, s_all))
}

/// Each output's numerator coefficients for a denominator's.
type Numerators<'a> = dyn Fn(&DMatrix<f64>) -> Option<Vec<DMatrix<f64>>> + 'a;

/// The poles of order n from its reduced normal matrix `m` and the
/// numerators of its denominator, or None where the order's system is
/// singular.
fn order_poles(
    m: DMatrix<f64>,
    numerators: &Numerators,
    n: usize,
    ni: usize,
    dt: f64,
    band: (f64, f64),
    weights: &[f64],
) -> Option<Vec<Pole>> {
    let q = n + 1;
    // alpha_n = I: M_aa alpha_low = -M_ab.
    let k = n * ni;
    let maa = m.view((0, 0), (k, k)).clone_owned();
    let mab = m.view((0, k), (k, ni)).clone_owned();
    let alpha_low = maa.lu().solve(&(-mab))?;
    if alpha_low.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut alpha = DMatrix::zeros(q * ni, ni);
    alpha.view_mut((0, 0), (k, ni)).copy_from(&alpha_low);
    alpha.view_mut((k, 0), (ni, ni)).fill_with_identity();
    // Block companion matrix of A(z) = sum_r alpha_r z^r (alpha_r = rows r Ni..).
    let mut comp = DMatrix::zeros(k, k);
    for b in 0..n.saturating_sub(1) {
        comp.view_mut((b * ni, (b + 1) * ni), (ni, ni)).fill_with_identity();
    }
    // Last block row: z^n v = -sum_{r<n} alpha_r z^r v.
    for rr in 0..n {
        let blk = -alpha.view((rr * ni, 0), (ni, ni)).clone_owned();
        comp.view_mut(((n - 1) * ni, rr * ni), (ni, ni)).copy_from(&blk);
    }
    let zs = eigenvalues(comp)?;
    // Numerator coefficients per output: beta_o = -R^-1 S_o alpha.
    let betas = numerators(&alpha)?;
    let mut poles = Vec::new();
    for zp in zs {
        if zp.norm() < 1e-300 {
            continue;
        }
        let lambda = zp.ln() / dt;
        if lambda.im <= 0.0 || lambda.re >= 0.0 {
            continue;
        }
        let mut pole = Pole::from_lambda(lambda);
        if pole.frequency_hz < band.0 || pole.frequency_hz > band.1 || !pole.damping_ratio.is_finite() {
            continue;
        }
        let a_at = poly_at(&alpha, ni, zp);
        let (v, u) = null_vectors(&a_at);
        pole.shape = betas
            .iter()
            .zip(weights)
            .map(|(beta, w)| {
                let b = poly_at(beta, 1, zp);
                let s: C64 = (0..ni).map(|j| b[(0, j)] * v[j]).sum();
                if *w > 0.0 { s / *w } else { C64::new(0.0, 0.0) }
            })
            .collect();
        pole.participation = u;
        poles.push(pole);
    }
    poles.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    Some(poles)
}

/// sum_r coef_r z^r for a polynomial stored as row blocks of `rows_per` rows.
fn poly_at(coef: &DMatrix<f64>, rows_per: usize, z: C64) -> DMatrix<C64> {
    let terms = coef.nrows() / rows_per;
    let mut out = DMatrix::from_element(rows_per, coef.ncols(), C64::new(0.0, 0.0));
    let mut zr = C64::new(1.0, 0.0);
    for r in 0..terms {
        for a in 0..rows_per {
            for b in 0..coef.ncols() {
                out[(a, b)] += zr * coef[(r * rows_per + a, b)];
            }
        }
        zr *= z;
    }
    out
}

/// Right and left null vectors of a (nearly singular) square matrix: the
/// singular vectors of its smallest singular value.
fn null_vectors(a: &DMatrix<C64>) -> (Vec<C64>, Vec<C64>) {
    let n = a.nrows();
    if n == 1 {
        return (vec![C64::new(1.0, 0.0)], vec![C64::new(1.0, 0.0)]);
    }
    let svd = a.clone().svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
        return (vec![C64::new(1.0, 0.0); n], vec![C64::new(1.0, 0.0); n]);
    };
    let k = (0..n).min_by(|x, y| svd.singular_values[*x].total_cmp(&svd.singular_values[*y])).unwrap_or(0);
    let v: Vec<C64> = (0..n).map(|j| vt[(k, j)].conj()).collect();
    let left: Vec<C64> = (0..n).map(|j| u[(j, k)].conj()).collect();
    (v, left)
}

/// Eigenvalues of a real matrix, balanced first (Parlett & Reinsch 1969),
/// or None when the QR iteration does not converge.
fn eigenvalues(mut a: DMatrix<f64>) -> Option<Vec<C64>> {
    balance(&mut a);
    let schur = Schur::try_new(a, f64::EPSILON, 100_000)?;
    let ev: DVector<C64> = schur.complex_eigenvalues();
    Some(ev.iter().copied().filter(|z| z.re.is_finite() && z.im.is_finite()).collect())
}

/// Diagonal similarity scaling by powers of two that makes each row and
/// column of similar norm; eigenvalues unchanged, their accuracy improved.
fn balance(a: &mut DMatrix<f64>) {
    let n = a.nrows();
    for _ in 0..50 {
        let mut done = true;
        for i in 0..n {
            let c: f64 = (0..n).filter(|&j| j != i).map(|j| a[(j, i)].abs()).sum();
            let r: f64 = (0..n).filter(|&j| j != i).map(|j| a[(i, j)].abs()).sum();
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let mut f = 1.0;
            let (mut cc, rr) = (c, r);
            while cc < rr / 2.0 {
                cc *= 2.0;
                f *= 2.0;
            }
            while cc > rr * 2.0 {
                cc /= 2.0;
                f /= 2.0;
            }
            if (c * f + r / f) < 0.95 * (c + r) {
                done = false;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
            }
        }
        if done {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::known_systems::KnownSystem;

    #[test]
    fn poles_of_a_clean_three_mode_system_are_exact() {
        let sys = KnownSystem::beam_like(&[(12.3, 0.01), (40.7, 0.005), (77.1, 0.02)], 4);
        let set = sys.frf_set(&(1..=1000).map(|k| k as f64 * 0.1).collect::<Vec<_>>(), crate::FrfKind::Accelerance);
        // The z-domain model is exact only in the limit of high order (an
        // accelerance is no rational function of z), so the sweep is checked
        // at its top order, where noise-free data leave no bias to speak of.
        let orders = lscf(&set, &LscfOptions::new((1.0, 100.0), 24)).unwrap();
        let last = orders.last().unwrap();
        for (f, z) in [(12.3, 0.01), (40.7, 0.005), (77.1, 0.02)] {
            let p = last
                .poles
                .iter()
                .min_by(|a, b| (a.frequency_hz - f).abs().total_cmp(&(b.frequency_hz - f).abs()))
                .unwrap();
            assert!((p.frequency_hz - f).abs() < 1e-5 * f, "{p:?}");
            assert!((p.damping_ratio - z).abs() < 1e-3 * z, "{p:?}");
        }
    }
}
