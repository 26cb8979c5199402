//! Bearing parameters fitted to measured responses by simulating them: the
//! rolling friction mu_r of Figs. 9 and 11 (Section 4.1, 5.1).

use dynamics::Tolerances;

/// Golden-section tolerance of the mu_r fits, 1: below the noise and
/// solver effects the fit reports, so it does not set the precision.
pub const MU_R_SEARCH_TOL: f64 = 1e-8;

/// mu_r fitted by least squares to a recording: `ssr(mu_r, tolerances)` is
/// the sum of squared residuals of a simulation at those tolerances.  The
/// fit runs at `tol` and again at tolerances ten times tighter, because the
/// noise-only confidence interval of [`signal::fit_one_parameter`] assumes
/// an exact model, and the integrator's error is part of the model.
/// Returns the estimate at `tol` and the sentence that reports it.
pub fn fit_mu_r(mut ssr: impl FnMut(f64, &Tolerances) -> f64, n_residuals: usize, tol: &Tolerances) -> (f64, String) {
    let tight = Tolerances { rtol: tol.rtol / 10.0, atol: tol.atol / 10.0, ..*tol };
    let (fit, half, _) = signal::fit_one_parameter(|mu| ssr(mu, tol), n_residuals, 0.001, 0.02, MU_R_SEARCH_TOL, 39);
    let (refit, _, _) = signal::fit_one_parameter(|mu| ssr(mu, &tight), n_residuals, 0.001, 0.02, MU_R_SEARCH_TOL, 39);
    let shift = (refit - fit).abs();
    let (limit, by) = if shift > half { (shift, "the integrator's tolerance") } else { (half, "the sensor noise") };
    let text = format!(
        "mu_r = {fit:.7} (golden-section search to {MU_R_SEARCH_TOL:.0e}); the 95 % confidence half-width from the sensor noise alone (curvature of the sum of squares) is {half:.1e}, and refitting with the integrator's tolerances ten times tighter (rtol {:.0e}) gives {refit:.7}, a change of {shift:.1e}. The fit is good to about {limit:.0e}, set by {by}: this checks the identification chain on an emulated recording of the same model; on a real test the model's own error would dominate.",
        tight.rtol
    );
    (fit, text)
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
        let ssr = |mu: f64, t: &Tolerances| {
            let centre = if t.rtol < tol.rtol { 0.0055 } else { 0.0054 };
            1e9 * (mu - centre).powi(2) + 1e-6
        };
        let (fit, text) = fit_mu_r(ssr, 1000, &tol);
        assert!((fit - 0.0054).abs() < 1e-7, "{fit}");
        assert!(text.contains("set by the integrator's tolerance"), "{text}");
    }
}
