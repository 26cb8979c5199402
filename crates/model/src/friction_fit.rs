//! Bearing parameters fitted to measured responses by simulating them: the
//! rolling friction mu_r of Figs. 9 and 11 (Section 4.1, 5.1), and the
//! one-parameter least-squares search the fits run (golden section after a
//! bracketing scan, with a confidence interval from the curvature).

use dynamics::{Method, Tolerances};

/// Golden-section tolerance of the mu_r fits, 1: below the noise and
/// solver effects the fit reports, so it does not set the precision.
pub const MU_R_SEARCH_TOL: f64 = 1e-8;

/// mu_r fitted by least squares to a recording: `ssr(mu_r, method)` is
/// the sum of squared residuals of a simulation solved by `method`. Under
/// TR-BDF2 the fit runs at its tolerances and again at tolerances ten times
/// tighter, because the noise-only confidence interval of
/// [`fit_one_parameter`] assumes an exact model, and the integrator's error
/// is part of the model; the exact solver has none, so the noise alone
/// limits the fit. Returns the estimate and the sentence that reports it.
pub fn fit_mu_r(mut ssr: impl FnMut(f64, Method) -> f64, n_residuals: usize, method: Method) -> (f64, String) {
    let (fit, half, _) = fit_one_parameter(|mu| ssr(mu, method), n_residuals, 0.001, 0.02, MU_R_SEARCH_TOL, 39);
    let Method::TrBdf2(tol) = method else {
        let text = format!(
            "mu_r = {fit:.7} (golden-section search to {MU_R_SEARCH_TOL:.0e}); the 95 % confidence half-width from the sensor noise alone (curvature of the sum of squares) is {half:.1e}. The simulations are solved exactly (no integration tolerance enters), so the fit is good to about {half:.0e}, set by the sensor noise: this checks the identification chain on an emulated recording of the same model; on a real test the model's own error would dominate."
        );
        return (fit, text);
    };
    let tight = Tolerances { rtol: tol.rtol / 10.0, atol: tol.atol / 10.0, ..tol };
    let (refit, _, _) =
        fit_one_parameter(|mu| ssr(mu, Method::TrBdf2(tight)), n_residuals, 0.001, 0.02, MU_R_SEARCH_TOL, 39);
    let shift = (refit - fit).abs();
    let (limit, by) = if shift > half { (shift, "the integrator's tolerance") } else { (half, "the sensor noise") };
    let text = format!(
        "mu_r = {fit:.7} (golden-section search to {MU_R_SEARCH_TOL:.0e}); the 95 % confidence half-width from the sensor noise alone (curvature of the sum of squares) is {half:.1e}, and refitting with the integrator's tolerances ten times tighter (rtol {:.0e}) gives {refit:.7}, a change of {shift:.1e}. The fit is good to about {limit:.0e}, set by {by}: this checks the identification chain on an emulated recording of the same model; on a real test the model's own error would dominate.",
        tight.rtol
    );
    (fit, text)
}

/// Minimises a unimodal `f` on [lo, hi] by golden-section search to an
/// interval of `tol`; returns (argmin, min, evaluations).
pub fn golden_section(mut f: impl FnMut(f64) -> f64, lo: f64, hi: f64, tol: f64) -> (f64, f64, usize) {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (lo, hi);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    let mut n = 2;
    while (b - a).abs() > tol {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
        n += 1;
    }
    if fc < fd { (c, fc, n) } else { (d, fd, n) }
}

/// A one-parameter least-squares fit: the minimiser of the sum of squared
/// residuals `ssr(p)` over [lo, hi], and its 95 % confidence half-width from
/// the curvature of the ssr at the minimum (Gauss-Newton: var(p) =
/// s^2 / (J^T J), s^2 = ssr_min / (n - 1), J^T J = ssr'' / 2).
///
/// The ssr of an oscillating response is far from unimodal (a wrong
/// parameter drifts the phase through whole cycles), so a scan of `grid`
/// points brackets the global minimum before the golden-section search.
pub fn fit_one_parameter(
    mut ssr: impl FnMut(f64) -> f64,
    n_residuals: usize,
    lo: f64,
    hi: f64,
    tol: f64,
    grid: usize,
) -> (f64, f64, f64) {
    let grid = grid.max(3);
    let step = (hi - lo) / (grid - 1) as f64;
    let best = (0..grid).map(|i| (i, ssr(lo + i as f64 * step))).min_by(|a, b| a.1.total_cmp(&b.1)).map_or(0, |b| b.0);
    let a = lo + best.saturating_sub(1) as f64 * step;
    let b = lo + (best + 1).min(grid - 1) as f64 * step;
    let (p, smin, _) = golden_section(&mut ssr, a, b, tol);
    let h = (hi - lo) * 1e-3;
    let curv = (ssr(p + h) - 2.0 * smin + ssr(p - h)) / (h * h);
    let s2 = smin / (n_residuals.saturating_sub(1).max(1)) as f64;
    let half = if curv > 0.0 { 1.96 * (s2 / (curv / 2.0)).sqrt() } else { f64::INFINITY };
    (p, half, smin)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_known_minimum_is_found_and_the_limit_named() {
        // A parabola with its minimum at 0.0054 at the given tolerances and at
        // 0.0055 at the tighter ones: the integrator's shift (1e-4) is far
        // above the noise half-width of this sharp minimum, so it sets the
        // limit the sentence names.
        let tol = Tolerances { rtol: 1e-6, atol: 1e-9, ..Tolerances::default() };
        let ssr = |mu: f64, m: Method| {
            let tighter = matches!(m, Method::TrBdf2(t) if t.rtol < tol.rtol);
            let centre = if tighter { 0.0055 } else { 0.0054 };
            1e9 * (mu - centre).powi(2) + 1e-6
        };
        let (fit, text) = fit_mu_r(ssr, 1000, Method::TrBdf2(tol));
        assert!((fit - 0.0054).abs() < 1e-7, "{fit}");
        assert!(text.contains("set by the integrator's tolerance"), "{text}");
        // Solved exactly, there is no refit and the noise sets the limit.
        let (fit, text) = fit_mu_r(ssr, 1000, Method::Exact);
        assert!((fit - 0.0054).abs() < 1e-7, "{fit}");
        assert!(text.contains("set by the sensor noise"), "{text}");
    }
}

#[cfg(test)]
mod fit_tests {
    use super::*;

    #[test]
    fn golden_section_finds_a_parabola_minimum() {
        let (x, fx, _) = golden_section(|x| (x - 0.3).powi(2) + 1.0, 0.0, 1.0, 1e-9);
        // A flat minimum is located only to about sqrt(machine epsilon).
        assert!((x - 0.3).abs() < 1e-6 && (fx - 1.0).abs() < 1e-12);
    }

    #[test]
    fn confidence_of_a_linear_fit() {
        // y = p x + noise, sd 0.1: the 95 % half-width is 1.96 * 0.1 / sqrt(sum x^2).
        let x: Vec<f64> = (1..=100).map(|i| i as f64 / 100.0).collect();
        let mut s = 5u64;
        let noise: Vec<f64> = x
            .iter()
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let u1 = ((s >> 11) as f64 / (1u64 << 53) as f64).max(1e-12);
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let u2 = (s >> 11) as f64 / (1u64 << 53) as f64;
                0.1 * (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
            })
            .collect();
        let y: Vec<f64> = x.iter().zip(&noise).map(|(x, e)| 2.0 * x + e).collect();
        let (p, half, _) =
            fit_one_parameter(|p| x.iter().zip(&y).map(|(x, y)| (y - p * x).powi(2)).sum(), 100, 0.0, 4.0, 1e-10, 9);
        let sxx: f64 = x.iter().map(|v| v * v).sum();
        assert!((p - 2.0).abs() < 3.0 * 0.1 / sxx.sqrt(), "{p}");
        assert!((half / (1.96 * 0.1 / sxx.sqrt()) - 1.0).abs() < 0.25, "{half}");
    }
}
