//! Figs. 11-12 (numerical curves): the building on roller bearings in free
//! vibration and under a band-limited random base excitation; and Section 2's
//! claim that the classical Runge-Kutta method was unstable and costly.

use bearing::{BearingParams, G};
use dynamics::{
    GroundMotion, InitialState, Method, OdeSystem, Response, SolveError, Structure, System, Tolerances,
    band_limited_random, simulate,
};
use model::equations::Discretisation;
use nalgebra::{Complex, DMatrix, DVector};
use params::bearing_file::{BearingReadings, IsolatedMass, Pull};
use params::building_file::kebab;
use report::{Figure, FigureRef, Origin, Section, Series, Style, Table, fmt_plain, fmt_sig};

use super::common::{StageOutput, measured_and_numerical, published, stats_row, stats_table};
use crate::Inputs;
use dynamics::sample_times;

/// The window, s, of the zoomed figures beside Figs. 11 and 12.
const ZOOM_S: f64 = 2.0;

mod amplification;
use amplification::amplification;

/// `a - b` where both are sampled at the same times (the measured and the
/// numerical history on the recording's grid), drawn in `panel`.
fn difference(label: &str, a: &[(f64, f64)], b: &[(f64, f64)], panel: usize) -> Series {
    let points = a
        .iter()
        .zip(b)
        .filter(|(p, q)| (p.0 - q.0).abs() <= 1e-9 * p.0.abs().max(1.0))
        .map(|(p, q)| (p.0, p.1 - q.1))
        .collect();
    Series {
        label: label.into(),
        origin: Origin::EmulatedMeasurement,
        style: Style::Line,
        points,
        panel,
        ..Default::default()
    }
}

/// The figure cut to `lo..=hi` on the x-axis: the same series, as a figure of
/// its own whose CSV holds what it shows.
fn zoomed(f: &Figure, name: &str, title: &str, lo: f64, hi: f64) -> Figure {
    let series = f
        .series
        .iter()
        .map(|s| Series { points: s.points.iter().filter(|p| p.0 >= lo && p.0 <= hi).copied().collect(), ..s.clone() })
        .collect();
    Figure { name: name.into(), title: title.into(), series, ..f.clone() }
}

/// Floor DOF indices (level, index) of a level model: index = level.
fn peak_abs(r: &Response, dof: usize, after_s: f64) -> f64 {
    r.t_s.iter().zip(r.a_abs_of(dof)).filter(|(t, _)| **t >= after_s).map(|(_, a)| a.abs()).fold(0.0, f64::max)
}

/// RK4's stability function R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24.
fn rk4_gain(z: Complex<f64>) -> f64 {
    let one = Complex::new(1.0, 0.0);
    (one + z * (one + z * (one / 2.0 + z * (one / 6.0 + z / 24.0)))).norm()
}

/// Largest fixed step for which RK4 is stable on every eigenvalue, s.
fn rk4_step_limit(eigs: &[Complex<f64>]) -> f64 {
    let stable = |h: f64| eigs.iter().all(|l| rk4_gain(l * h) <= 1.0 + 1e-12);
    let rho = eigs.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let (mut lo, mut hi) = (0.0, 3.0 / rho.max(1e-300));
    while !stable(lo + 1e-9 * hi) && hi > 1e-300 {
        hi *= 0.5;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Eigenvalues of the dynamic block of the Jacobian (u, u', y) at `x`.
fn jacobian_eigenvalues(sys: &System, x: &DVector<f64>) -> Vec<Complex<f64>> {
    let n = sys.dim();
    let mut jac = DMatrix::zeros(n, n);
    sys.jacobian(0.0, x, &mut jac);
    let k = n - 3; // drop the three energy quadratures
    jac.view((0, 0), (k, k)).into_owned().complex_eigenvalues().iter().copied().collect()
}

struct RkStudy {
    rows: Vec<Vec<String>>,
    notes: Vec<String>,
}

fn explicit_study(inputs: &Inputs, readings: &BearingReadings, t_end: f64, dt: f64) -> anyhow::Result<RkStudy> {
    let tol = inputs.bearing_tolerances();
    let u0 = inputs.bearing().si.isolated.u0_m;
    let mut rows = Vec::new();
    let mut notes = Vec::new();
    for (disc, name, budget) in [
        (Discretisation::Levels, "level DOFs (ours)", 2_000_000usize),
        (Discretisation::Full, "all FE DOFs, consistent mass", 20_000),
    ] {
        let s = inputs.isolated_structure(readings, disc)?;
        let init = model::released(&s, u0, readings.pull);
        let ground = GroundMotion::None;
        let sys = System::new(&s, &ground)?;
        let x0 = sys.initial(&init)?;
        let at_rest = DVector::zeros(sys.dim());
        let mut eigs = jacobian_eigenvalues(&sys, &x0);
        eigs.extend(jacobian_eigenvalues(&sys, &at_rest));
        let critical = eigs.iter().copied().max_by(|a, b| a.norm().total_cmp(&b.norm())).unwrap_or_default();
        let h_star = rk4_step_limit(&eigs);
        let t = sample_times(t_end, dt);
        // TR-BDF2 and Dormand-Prince at the same tolerances.
        let trb = simulate(&s, &ground, &init, &t, Method::TrBdf2(tol), dynamics::Progress::NONE)?;
        let capped = dynamics::Tolerances { max_steps: budget, ..tol };
        let dp = simulate(&s, &ground, &init, &t, Method::Dopri5(capped), dynamics::Progress::NONE);
        let dp_cells = match &dp {
            Ok(r) => (r.stats.steps.to_string(), r.stats.rhs_evaluations.to_string(), "completed".to_string()),
            Err(SolveError::TooManySteps { t_s, max_steps }) => (
                format!("> {max_steps}"),
                format!("> {}", 7 * max_steps),
                format!("stopped at t = {t_s:.4} s of {t_end} s after {max_steps} steps"),
            ),
            Err(e) => ("—".into(), "—".into(), e.to_string()),
        };
        // Fixed-step RK4 just below and just above its stability limit, on a
        // window of at most 5,000 steps.
        let window = t_end.min(5_000.0 * h_star);
        let tw = vec![0.0, window];
        let below = simulate(&s, &ground, &init, &tw, Method::Rk4 { h_s: 0.9 * h_star }, dynamics::Progress::NONE);
        let above = simulate(&s, &ground, &init, &tw, Method::Rk4 { h_s: 1.1 * h_star }, dynamics::Progress::NONE);
        let fate = |r: &Result<Response, SolveError>| match r {
            Ok(r) => {
                let top = r.u_m.iter().filter_map(|u| u.last()).fold(0.0f64, |m, v| m.max(v.abs()));
                if top < 10.0 * u0 {
                    format!("bounded (|u| = {} m at {} s)", fmt_sig(top, 3), fmt_sig(window, 3))
                } else {
                    format!("grows to {} m", fmt_sig(top, 3))
                }
            }
            Err(SolveError::NonFinite { t_s, .. }) => format!("diverges (overflow at t = {} s)", fmt_sig(*t_s, 3)),
            Err(e) => e.to_string(),
        };
        rows.push(vec![
            name.into(),
            s.mass.nrows().to_string(),
            format!(
                "{} {} {}i",
                fmt_sig(critical.re, 4),
                if critical.im < 0.0 { "-" } else { "+" },
                fmt_sig(critical.im.abs(), 4)
            ),
            fmt_sig(h_star, 4),
            fate(&below),
            fate(&above),
            trb.stats.steps.to_string(),
            trb.stats.rhs_evaluations.to_string(),
            dp_cells.0,
            dp_cells.1,
            dp_cells.2,
        ]);
        if disc == Discretisation::Full {
            notes.push(format!(
                "With every DOF of the frame elements the largest eigenvalue of the Jacobian is {} 1/s in magnitude (the rotations' small rotary inertia and the axial stiffness): classical RK4 is stable only below h = {} s, so an explicit method needs some {} steps for the {} s of Fig. 11, and an adaptive one (Dormand-Prince, ode45) is held at that step by stability, not accuracy. TR-BDF2 is L-stable and takes {} steps.",
                fmt_sig(critical.norm(), 3), fmt_sig(h_star, 3), fmt_sig(t_end / h_star, 2), t_end, trb.stats.steps
            ));
        }
    }
    Ok(RkStudy { rows, notes })
}

/// Figs. 11-12: the building on bearings in free vibration and under random
/// base excitation, and the explicit method's cost.
pub fn run(inputs: &Inputs) -> anyhow::Result<StageOutput> {
    let ctx = Ctx::of(inputs)?;
    // Fig. 11's run, Fig. 12 and the explicit integrators' study are
    // independent: run side by side, reported in order.
    let ((fv, fig12), study) = rayon::join(
        || {
            rayon::join(
                || simulate(&ctx.s, &GroundMotion::None, &ctx.init11(), &ctx.t11, ctx.method, dynamics::Progress::NONE),
                || {
                    let mut rep = Vec::new();
                    fig12(&ctx, &mut rep).map(|section| (section, rep))
                },
            )
        },
        || explicit_study(inputs, &ctx.readings, ctx.t_fv, ctx.dt),
    );
    let fv = fv?;
    let ((fig12, rnd), mut rep) = fig12?;
    let fig11 = fig11(&ctx, &fv, &rnd, study?, &mut rep)?;
    Ok(StageOutput { bands: Vec::new(), sections: vec![fig11, fig12], reproduced: rep })
}

/// What both figures use: the bearing file and its readings, the building
/// on bearings, its bearing and size, tolerances and times.
struct Ctx<'a> {
    inputs: &'a Inputs,
    bf: &'a params::BearingFile,
    readings: BearingReadings,
    /// How the runs are solved (bearing.toml's `[solver]`).
    method: Method,
    /// Output interval, s.
    dt: f64,
    /// The pull, m.
    u0: f64,
    /// Duration of the free vibration, s.
    t_fv: f64,
    s: Structure,
    b: BearingParams,
    /// DOFs: the base and the floors.
    n: usize,
    /// Output times of Fig. 11, s.
    t11: Vec<f64>,
}

impl<'a> Ctx<'a> {
    fn of(inputs: &'a Inputs) -> anyhow::Result<Ctx<'a>> {
        let bf = inputs.bearing();
        let readings = bf.readings;
        let dt = bf.si.solver.output_interval_s;
        let t_fv = bf.si.isolated.fv_duration_s;
        let s = inputs.isolated_structure(&readings, Discretisation::Levels)?;
        let (_, b) = s.bearing.expect("on_bearings sets the bearing");
        let n = s.mass.nrows();
        Ok(Ctx {
            inputs,
            bf,
            readings,
            method: inputs.bearing_method(),
            dt,
            u0: bf.si.isolated.u0_m,
            t_fv,
            s,
            b,
            n,
            t11: sample_times(t_fv, dt),
        })
    }

    /// The released state of Fig. 11.
    fn init11(&self) -> InitialState {
        model::released(&self.s, self.u0, self.readings.pull)
    }
}

/// Fig. 11: the free vibration against the emulated recording, mu_r
/// fitted, the readings, the explicit methods' cost, and the solver
/// statistics of both figures.
fn fig11(
    ctx: &Ctx,
    fv: &Response,
    rnd: &Response,
    study: RkStudy,
    rep: &mut Vec<ledger::Reproduced>,
) -> anyhow::Result<Section> {
    let fo = "data/lab/isolated-free.mcap";
    let meas = fig11_measured(ctx)?;
    let (mu_fit, mu_text) = fig11_fit_mu_r(ctx, &meas);
    // Fig. 11's claim ('the high correlation'): the smaller of the base's and
    // the top floor's correlation, measured against numerical, whole record.
    let corr11 = [0, ctx.n - 1]
        .iter()
        .map(|&d| identification::stats::correlation(&meas[d], fv.a_abs_of(d)))
        .fold(f64::INFINITY, f64::min);
    rep.push(super::common::reproduced(
        "text/isolated/mu_r",
        mu_fit,
        "fig11",
        &format!("crates/pipeline/src/stages/isolated_building.rs: model::friction_fit::fit_one_parameter, least squares on {fo}"),
    ).from_emulated());
    rep.push(super::common::reproduced(
        "claim/fig11_correlation",
        corr11,
        "fig11",
        "crates/pipeline/src/stages/isolated_building.rs: the smaller correlation of base and top floor, measured against numerical, over the whole record",
    ).from_emulated());
    let mut paragraphs = fig11_paragraphs(ctx, &mu_text)?;
    paragraphs.extend(study.notes.iter().cloned());
    paragraphs.extend(super::common::energy_flags(&[("Fig. 11", fv), ("Fig. 12", rnd)]));
    let stats_rows = vec![
        stats_row("Fig. 11 free vibration", super::common::method_name(ctx.method), fv),
        stats_row("Fig. 12 random excitation", super::common::method_name(ctx.method), rnd),
    ];
    Ok(Section {
        anchor: "fig11".into(),
        beyond_paper: false,
        title: "Fig. 11 — free vibration of the building on bearings".into(),
        status: "numerical and EMULATED measured curves reproduced; mu_r fitted".into(),
        paragraphs,
        figures: fig11_figures(ctx, fig11_series(ctx, &meas, fv)),
        tables: vec![
            fig11_readings_table(ctx)?,
            rk_table(ctx, study, &ctx.inputs.bearing_tolerances()),
            stats_table(
                "fig11-12-solver-stats",
                "Solver statistics of the building-on-bearings simulations",
                stats_rows,
            ),
        ],
        check_prefixes: vec![
            "text/isolated/u0".into(),
            "text/isolated/mu_r".into(),
            "text/isolated/d".into(),
            "text/isolated/theta".into(),
        ],
    })
}

/// The emulated recording's accelerations of the base and every floor, m/s^2.
fn fig11_measured(ctx: &Ctx) -> anyhow::Result<Vec<Vec<f64>>> {
    let fo = "data/lab/isolated-free.mcap";
    let fr = ctx.inputs.recording("isolated-free.mcap")?;
    let mut names = vec!["base_accel".to_string()];
    names.extend((1..ctx.n).map(|f| format!("floor{f}_accel")));
    let meas: Vec<Vec<f64>> =
        names.iter().map(|c| fr.channel_in(c, "m/s^2", fo).map(|c| c.samples.clone())).collect::<Result<_, _>>()?;
    anyhow::ensure!(meas[0].len() == ctx.t11.len(), "{fo}: {} samples, expected {}", meas[0].len(), ctx.t11.len());
    Ok(meas)
}

/// mu_r of the building on bearings by least squares on the EMULATED
/// recording `meas`: the value and the sentence reporting the fit.
fn fig11_fit_mu_r(ctx: &Ctx, meas: &[Vec<f64>]) -> (f64, String) {
    let (s, n, t11) = (&ctx.s, ctx.n, &ctx.t11);
    let init11 = ctx.init11();
    let ssr = |mu: f64, method: Method| -> f64 {
        let mut st = s.clone();
        if let Some((_, bb)) = st.bearing.as_mut() {
            bb.mu_r = mu;
        }
        match simulate(&st, &GroundMotion::None, &init11, t11, method, dynamics::Progress::NONE) {
            Ok(r) => {
                (0..n).map(|d| r.a_abs_of(d).iter().zip(&meas[d]).map(|(a, m)| (a - m).powi(2)).sum::<f64>()).sum()
            }
            Err(_) => f64::INFINITY,
        }
    };
    super::common::fit_mu_r(ssr, n * meas[0].len(), ctx.method)
}

/// The top floor and the base, measured and numerical: base above, the
/// top floor below, as the paper draws Fig. 11, and their differences
/// measured minus numerical in a third panel.
fn fig11_series(ctx: &Ctx, meas: &[Vec<f64>], r: &Response) -> Vec<Series> {
    let (n, t11) = (ctx.n, &ctx.t11);
    let mut v = Vec::new();
    for (panel, dof) in [(0, 0), (1, n - 1)] {
        let label = if dof == 0 { "base".to_string() } else { format!("floor {dof}") };
        let measured: Vec<(f64, f64)> = t11.iter().zip(&meas[dof]).map(|(t, a)| (*t, a / G)).collect();
        let numerical: Vec<(f64, f64)> = r.t_s.iter().zip(r.a_abs_of(dof)).map(|(t, a)| (*t, a / G)).collect();
        v.extend(measured_and_numerical(
            label.clone(),
            measured.clone(),
            format!("{label}, numerical"),
            numerical.clone(),
            panel,
        ));
        v.push(difference(&format!("{label}, measured - numerical"), &measured, &numerical, 2));
    }
    v
}

/// Readings of Fig. 11, each changed alone.
fn fig11_readings_table(ctx: &Ctx) -> anyhow::Result<Table> {
    let (inputs, readings, u0, t11, method, t_fv, n) =
        (ctx.inputs, ctx.readings, ctx.u0, &ctx.t11, ctx.method, ctx.t_fv, ctx.n);
    let mut reading_rows = Vec::new();
    let mut row_for = |what: &str, value: String, r: &BearingReadings| -> anyhow::Result<()> {
        let st = inputs.isolated_structure(r, Discretisation::Levels)?;
        let resp = simulate(
            &st,
            &GroundMotion::None,
            &model::released(&st, u0, r.pull),
            t11,
            method,
            dynamics::Progress::NONE,
        )?;
        let (_, bb) = st.bearing.expect("bearing");
        let ub = resp.u_of(0);
        let last_amp =
            resp.t_s.iter().zip(ub).filter(|(t, _)| **t >= t_fv - 1.0).map(|(_, u)| u.abs()).fold(0.0, f64::max);
        reading_rows.push(vec![
            what.into(),
            value,
            if *r == readings { "chosen".into() } else { String::new() },
            format!("{:.3}", bb.carried_mass_kg),
            format!("{:.4}", peak_abs(&resp, n - 1, 0.0) / G),
            format!("{:.4}", peak_abs(&resp, n - 1, 0.5) / G),
            format!("{:.2}", last_amp * 1e3),
        ]);
        Ok(())
    };
    for pull in [Pull::WholeBuilding, Pull::BaseOnly] {
        row_for("pull", kebab(&pull), &BearingReadings { pull, ..readings })?;
    }
    for d in [
        params::bearing_file::IsolatedDamping::SuperstructureRelative,
        params::bearing_file::IsolatedDamping::RayleighWhole,
    ] {
        row_for("isolated_damping", kebab(&d), &BearingReadings { isolated_damping: d, ..readings })?;
    }
    for m in [IsolatedMass::StructureTotal, IsolatedMass::StructureWithoutBase, IsolatedMass::EquivalentMass] {
        row_for("isolated_mass", kebab(&m), &BearingReadings { isolated_mass: m, ..readings })?;
    }
    Ok(Table {
        name: "fig11-readings".into(),
        caption: "Readings of the free-vibration test of the building on bearings, each changed alone".into(),
        header: vec![
            "ambiguity".into(),
            "reading".into(),
            "".into(),
            "m_t (kg)".into(),
            "peak |a| floor 4 (g)".into(),
            "peak |a| floor 4 after 0.5 s (g)".into(),
            "base amplitude in the last second (mm)".into(),
        ],
        rows: reading_rows,
        shown_rows: 0,
    })
}

/// Section 2's claim on the Fig. 11 problem: explicit Runge-Kutta against
/// TR-BDF2.
fn rk_table(ctx: &Ctx, study: RkStudy, tol: &Tolerances) -> Table {
    let t_fv = ctx.t_fv;
    Table {
        name: "fig11-explicit-vs-trbdf2".into(),
        caption: format!(
            "Section 2's claim on the Fig. 11 problem ({t_fv} s): explicit Runge-Kutta against TR-BDF2 at rtol {:.0e}, atol {:.0e}",
            tol.rtol, tol.atol
        ),
        header: vec![
            "discretisation".into(),
            "DOFs".into(),
            "largest eigenvalue of the Jacobian (1/s)".into(),
            "RK4 stability limit h* (s)".into(),
            "RK4 at 0.9 h*".into(),
            "RK4 at 1.1 h*".into(),
            "TR-BDF2 steps".into(),
            "TR-BDF2 RHS evaluations".into(),
            "Dormand-Prince steps".into(),
            "Dormand-Prince RHS evaluations".into(),
            "Dormand-Prince outcome".into(),
        ],
        rows: study.rows,
        shown_rows: 0,
    }
}

/// Fig. 11's paragraphs: the fit, the model, the readings.
fn fig11_paragraphs(ctx: &Ctx, mu_text: &str) -> anyhow::Result<Vec<String>> {
    let (s, b, n, u0, readings) = (&ctx.s, ctx.b, ctx.n, ctx.u0, ctx.readings);
    let fo = "data/lab/isolated-free.mcap";
    let mu_pub = published(ctx.inputs, "text/isolated/mu_r")?;
    // The most a bearing transmits: its restoring plus friction force.
    let transmitted_g = bearing::plateau_g(b.theta_rad) + b.mu_r;
    Ok(vec![
        format!(
            "mu_r by least squares over the five accelerations of the EMULATED recording ({fo}), against the paper's {mu_pub}: {mu_text}"
        ),
        format!(
            "The chosen frame (Table 1 section) with its base free on the bearings: {} lateral DOFs (base and four floors, Guyan-reduced; see crate `frame::reduced`), base DOF mass {} kg (base plate and its share of the columns), bearing forces of Eqs. (2)-(5) on the base DOF with m_t = {:.3} kg (all the mass above the rollers), mu_r = {}, d = {} mm, theta = {:.1} deg. Released from u0 = {} m at rest and solved {}.",
            n,
            fmt_sig(s.mass[(0, 0)], 4),
            b.carried_mass_kg,
            b.mu_r,
            b.d_m * 1e3,
            b.theta_rad.to_degrees(),
            u0,
            ctx.method
        ),
        format!(
            "Readings (table below). 'Pulling the base': a slow pull moves the whole building as a rigid body, so the chosen initial state displaces every DOF by u0 (reading `{}`); displacing the base alone would start the frame with a {} mm first-storey drift, and its release gives the floor accelerations in the 'base-only' row, far beyond what a bearing transmitting at most about {} g can produce. Damping of the isolated building (reading `{}`): the fixed-base Rayleigh matrix on the storey drifts (no viscous damping of the isolation DOF) or alpha M + beta K on the whole model (the mass term also damps the rigid-body motion on the bearings). No number of Section 5.1 separates the two; Table 2 does, and the reading is chosen there (see the Table 2 section's scores).",
            kebab(&readings.pull),
            fmt_plain(1e3 * u0),
            fmt_sig(transmitted_g, 1),
            kebab(&readings.isolated_damping)
        ),
    ])
}

/// Fig. 11's figures: the whole record and its first seconds.
fn fig11_figures(ctx: &Ctx, series: Vec<Series>) -> Vec<FigureRef> {
    let (n, u0) = (ctx.n, ctx.u0);
    let title = format!("Fig. 11: building on bearings released from {} mm", fmt_plain(1e3 * u0));
    let whole = Figure {
        name: "fig11-isolated-free-vibration".into(),
        title: title.clone(),
        x_label: "time (s)".into(),
        y_label: "base, a_abs (g)".into(),
        panel_y_labels: vec![format!("floor {}, a_abs (g)", n - 1), "measured - numerical (g)".into()],
        series,
        ..Default::default()
    };
    let zoom =
        zoomed(&whole, "fig11-isolated-free-vibration-zoom", &format!("{title}: the first {ZOOM_S} s"), 0.0, ZOOM_S);
    vec![
        FigureRef {
            folded: false,
            figure: whole,
            caption: format!(
                "Fig. 11: absolute accelerations of the base (top panel) and of floor {} (middle), measured (EMULATED recording, solid) and numerical (dashed), and their differences (bottom). What to see: the two curves of each panel lie on each other over the whole decay; the differences stay a small fraction of the signals.",
                n - 1
            ),
        },
        FigureRef {
            folded: true,
            figure: zoom,
            caption: format!(
                "Fig. 11, the first {ZOOM_S} s: the phase and amplitude of each cycle, which the whole record is too dense to show."
            ),
        },
    ]
}

/// Fig. 12: a seeded band-limited random base acceleration, the top
/// floor against the emulated recording, and why the two part; returns the
/// section and the run (for Fig. 11's statistics).
///
/// Over a screen: Fig. 12's runs, checks and text in the order the section shows them; each block is one figure, table or paragraph.
fn fig12(ctx: &Ctx, rep: &mut Vec<ledger::Reproduced>) -> anyhow::Result<(Section, Response)> {
    let (inputs, bf, dt, s, n, method, b) = (ctx.inputs, ctx.bf, ctx.dt, &ctx.s, ctx.n, ctx.method, ctx.b);
    let seed = bf.si.isolated.random_seed;
    let t_rand = bf.si.isolated.random_duration_s;
    let f_hi = bf.si.isolated.random_band_max_hz;
    let rms = bf.si.isolated.random_rms_m_s2;
    let ag = band_limited_random(seed, t_rand, dt, 0.0, f_hi, rms);
    let ground = GroundMotion::Sampled { dt_s: dt, accel_m_s2: ag.clone() };
    let t12 = sample_times(t_rand, dt);
    let zero = InitialState::rest(n);
    let rnd = simulate(s, &ground, &zero, &t12, method, dynamics::Progress::NONE)?;
    let ub_peak = rnd.u_of(0).iter().fold(0.0f64, |m, u| m.max(u.abs()));
    let mut s12 = vec![Series {
        label: "ground (shaker) input".into(),
        origin: Origin::Numerical,
        style: Style::Line,
        points: t12.iter().zip(&ag).map(|(t, a)| (*t, a / G)).collect(),
        panel: 0,
        ..Default::default()
    }];
    let rr = inputs.recording("isolated-random.mcap")?;
    let top = rr.channel_in(&format!("floor{}_accel", n - 1), "m/s^2", "data/lab/isolated-random.mcap")?;
    let measured = top.samples.iter().enumerate().map(|(i, a)| (i as f64 / rr.meta.sample_rate_hz, a / G)).collect();
    let numerical = rnd.t_s.iter().zip(rnd.a_abs_of(n - 1)).map(|(t, a)| (*t, a / G)).collect();
    s12.extend(measured_and_numerical(
        format!("floor {}", n - 1),
        measured,
        format!("floor {}, numerical", n - 1),
        numerical,
        1,
    ));
    let corr12 = identification::stats::correlation(&top.samples, rnd.a_abs_of(n - 1));
    // The same run by TR-BDF2 at the bearing file's tolerances: how far an
    // integration error alone takes the stick-slip response from the
    // recording, which the emulator solved exactly.
    let tol = inputs.bearing_tolerances();
    let rnd_trbdf2 = simulate(s, &ground, &zero, &t12, Method::TrBdf2(tol), dynamics::Progress::NONE)?;
    let corr12_trbdf2 = identification::stats::correlation(&top.samples, rnd_trbdf2.a_abs_of(n - 1));
    let half = top.samples.len().min(rnd.t_s.len()) / 2;
    let corr12_halves = (
        identification::stats::correlation(&top.samples[..half], &rnd_trbdf2.a_abs_of(n - 1)[..half]),
        identification::stats::correlation(&top.samples[half..], &rnd_trbdf2.a_abs_of(n - 1)[half..]),
    );
    let horizon = predictability_horizon(s, &ground, &t12, method, n - 1)?;
    let identified = isolated_identification(&rr, "data/lab/isolated-random.mcap", f_hi);
    let t1_s = 1.0 / inputs.model().modes[0].frequency_hz;
    let mut why_amplified = amplification(&rnd, &ag, n - 1, dt, f_hi, t1_s);
    let cap = bf.si.bearing.capacity_m;
    if ub_peak > cap {
        why_amplified.caption.push_str(&format!(
            " Not a test the real bearings could run: under our input (its level is ours; the paper prints none) the base moves up to {:.0} mm, beyond the bearing's {:.0} mm capacity, and the model has no stops.",
            ub_peak * 1e3,
            cap * 1e3
        ));
    }
    rep.push(super::common::reproduced("claim/fig12_correlation", corr12, "fig12", "crates/pipeline/src/stages/isolated_building.rs: correlation of the top floor's measured and numerical accelerations over the whole record").from_emulated());
    let diff12 = difference(&format!("floor {}, measured - numerical", n - 1), &s12[1].points, &s12[2].points, 2);
    s12.push(diff12);

    let fig12 = Section {
        anchor: "fig12".into(),
        beyond_paper: false,
        title: "Fig. 12 — random base excitation of the building on bearings".into(),
        status: "numerical and EMULATED measured curves reproduced".into(),
        paragraphs: vec![
            format!(
                "A seeded band-limited random base acceleration (flat spectrum 0-{} Hz, rms {} g, {} s, seed {}; the paper prints neither level nor duration), applied to the building on bearings from rest. The base moves up to {:.1} mm, {:.0} times d, as Section 5.1 requires of the test ('base displacements greater than the transition interval defined by d'){}. Correlation of the top floor's measured and numerical accelerations over the whole record, both solved {method}: {corr12:.4}. The same run by TR-BDF2 at rtol {:.0e} correlates at {corr12_trbdf2:.4} ({:.4} over the first half, {:.4} over the second): an integration error alone moves the bearing's stick and slip transitions and the two runs part. How long any model can follow such a test: two exact runs whose base starts {:.0e} m apart part (their top-floor accelerations differ by more than {} % of its rms) after {}.",
                f_hi,
                fmt_sig(rms / G, 3),
                t_rand,
                seed,
                ub_peak * 1e3,
                ub_peak / b.d_m,
                {
                    let cap = bf.si.bearing.capacity_m;
                    if ub_peak > cap {
                        format!(
                            ", and beyond the bearing's capacity of {:.0} mm ([bearing] capacity): our emulated input (its level is ours, not printed) asks more travel of the rollers than the bearings of the study have, and the model has no stops, so the figure shows the model and the emulation agreeing, not a test the real bearings could run",
                            cap * 1e3
                        )
                    } else {
                        format!(", within the bearing's capacity of {:.0} mm", cap * 1e3)
                    }
                },
                tol.rtol,
                corr12_halves.0,
                corr12_halves.1,
                HORIZON_OFFSET_M,
                HORIZON_SHARE * 100.0,
                match horizon {
                    Some(t) => format!("{t:.2} s"),
                    None => format!("none: they stay together over the whole {t_rand} s"),
                }
            ),
            why_amplified.sentence.clone(),
            identified,
        ],
        figures: fig12_figures(ctx, s12, t_rand, (tol.rtol, corr12_trbdf2), &why_amplified.caption),
        tables: vec![],
        check_prefixes: vec!["text/isolated/random".into(), "claim/fig12".into()],
    };
    Ok((fig12, rnd))
}

/// The EMULATED isolated random test through `identify` as the
/// base-excited test it is, twice: the base plate above the bearings as the
/// input (the frame on its plate, a linear system) and the shaker below
/// them (the bearings' stick and slip between input and responses).
fn isolated_identification(rec: &recording::Recording, origin: &str, band_hz: f64) -> String {
    let run = |base: &str, channels: Option<&str>| {
        let options = identify_workflow::Options {
            base: Some(base.into()),
            channels: channels.map(str::to_string),
            ..Default::default()
        };
        identify_workflow::identify(
            vec![(origin.to_string(), identify_workflow::Loaded::Series(recording::LabSeries::of(rec.clone())))],
            &options,
        )
    };
    let plate = match run("base_accel", Some("floor*")) {
        Ok(a) => format!(
            "with the base plate above the bearings as the input (`--base base_accel --channels 'floor*'`), the frame on its plate: {} ({})",
            a.modes
                .iter()
                .map(|m| format!("{:.2} Hz, {:.2} %", m.frequency_hz, m.damping_percent))
                .collect::<Vec<_>>()
                .join("; "),
            a.estimator_summary()
        ),
        Err(e) => format!("with the base plate as the input: {e}"),
    };
    let shaker = match run("shaker_accel", None) {
        Ok(a) => format!(
            "with the shaker below the bearings as the input (`--base shaker_accel`): {} mode(s), synthesis error {:.1} %",
            a.modes.len(),
            100.0 * a.estimator.synthesis_error
        ),
        Err(e) => {
            format!("with the shaker below the bearings as the input (`--base shaker_accel`), the tool refuses: {e}")
        }
    };
    format!(
        "The recording is a base-excited test, and `cargo xtask identify {origin}` identifies it as one: {plate}; {shaker}. Between the shaker and the building the bearings stick and slip, which no linear modal model describes; above them the frame is linear, though the 0-{band_hz} Hz input reaches only its first modes."
    )
}

/// The offset of the base's initial displacement, m, between the two runs
/// of the predictability horizon: far below any sensor's resolution.
const HORIZON_OFFSET_M: f64 = 1e-9;

/// The share of the top floor's rms acceleration beyond which two runs
/// have parted: a tenth, where a measured and a numerical curve stop
/// looking alike.
const HORIZON_SHARE: f64 = 0.1;

/// How soon two runs of `s` under `ground`, one from rest and one with the
/// base displaced by [`HORIZON_OFFSET_M`], part: the first time their
/// absolute accelerations of `dof` differ by more than [`HORIZON_SHARE`]
/// of the first run's rms, s (`None` if they never do).
fn predictability_horizon(
    s: &Structure,
    ground: &GroundMotion,
    t: &[f64],
    method: Method,
    dof: usize,
) -> anyhow::Result<Option<f64>> {
    let n = s.mass.nrows();
    let a = simulate(s, ground, &InitialState::rest(n), t, method, dynamics::Progress::NONE)?;
    let mut moved = InitialState::rest(n);
    moved.u_m[0] = HORIZON_OFFSET_M;
    let b = simulate(s, ground, &moved, t, method, dynamics::Progress::NONE)?;
    let (a, b) = (a.a_abs_of(dof), b.a_abs_of(dof));
    let rms = (a.iter().map(|v| v * v).sum::<f64>() / a.len().max(1) as f64).sqrt();
    Ok(a.iter().zip(b).zip(t).find(|((x, y), _)| (*x - *y).abs() > HORIZON_SHARE * rms).map(|(_, t)| *t))
}

/// Fig. 12's figures: the whole record and its middle seconds.
fn fig12_figures(
    ctx: &Ctx,
    s12: Vec<Series>,
    t_rand: f64,
    (rtol, corr12_trbdf2): (f64, f64),
    why_amplified: &str,
) -> Vec<FigureRef> {
    let (bf, n) = (ctx.bf, ctx.n);
    {
        let title = format!(
            "Fig. 12: building on bearings, 0-{} Hz random base excitation",
            fmt_plain(bf.si.isolated.random_band_max_hz)
        );
        let whole = Figure {
            name: "fig12-isolated-random".into(),
            title: title.clone(),
            x_label: "time (s)".into(),
            y_label: "ground input (g)".into(),
            panel_y_labels: vec![format!("floor {}, a_abs (g)", n - 1), "measured - numerical (g)".into()],
            series: s12,
            ..Default::default()
        };
        let mid = 0.5 * t_rand;
        let zoom = zoomed(
            &whole,
            "fig12-isolated-random-zoom",
            &format!("{title}: {ZOOM_S} s in the middle"),
            mid - 0.5 * ZOOM_S,
            mid + 0.5 * ZOOM_S,
        );
        vec![
            FigureRef {
                folded: false,
                figure: whole,
                caption: format!(
                    "Fig. 12: the ground input (top), the absolute acceleration of floor {} measured (EMULATED recording, solid) and numerical (dashed) (middle), and their difference (bottom). What to see: measured and numerical lie on each other over the whole record, and their difference is the sensors' noise: the emulator and the model both solve the equations exactly. Solved by TR-BDF2 at rtol {rtol:.0e} instead, the model correlates at only {corr12_trbdf2:.4} (section text): the bearing's stick and slip are that sensitive to an integration error. {why_amplified}",
                    n - 1
                ),
            },
            FigureRef {
                folded: true,
                figure: zoom,
                caption: format!(
                    "Fig. 12, {ZOOM_S} s in the middle of the record: the cycles the whole record is too dense to show."
                ),
            },
        ]
    }
}
