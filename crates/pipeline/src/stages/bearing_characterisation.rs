//! Figs. 8-10 (numerical curves): the bearing carrying the 7.58 kg equivalent
//! mass, its restoring force (Eq. 2), free vibration and forced vibration.

use bearing::{BearingParams, FrictionModel, G};
use dynamics::{GroundMotion, InitialState, Method, Response, simulate};
use nalgebra::DVector;
use params::bearing_file::{BearingReadings, CharacterisationMass, FovAcceleration};
use params::building_file::kebab;
use report::{Figure, FigureRef, Origin, Section, Series, Style, Table, fmt_plain, fmt_sig};

use super::common::{StageOutput, measured_and_numerical, published, reproduced, stats_row, stats_table};
use crate::Inputs;
use dynamics::sample_times;

const CODE: &str = "crates/pipeline/src/stages/bearing_characterisation.rs";

/// Quasi-static force-displacement cycle 0 -> +A -> -A -> +A: the pre-slip
/// variable follows du within +-d (Eq. 5), the force is f_s + f_D.
fn quasi_static_cycle(b: &BearingParams, amplitude_m: f64, points_per_leg: usize) -> Vec<(f64, f64)> {
    let mut path = Vec::new();
    let legs = [(0.0, amplitude_m), (amplitude_m, -amplitude_m), (-amplitude_m, amplitude_m)];
    for (from, to) in legs {
        for i in 0..points_per_leg {
            path.push(from + (to - from) * i as f64 / points_per_leg as f64);
        }
    }
    path.push(amplitude_m);
    let mut y: f64 = 0.0;
    let mut prev = 0.0;
    let mut out = Vec::with_capacity(path.len());
    for u in path {
        let du = u - prev;
        y = (y + du).clamp(-b.d_m, b.d_m);
        let v = du.signum() * 1e-3; // direction of motion, for the velocity model
        out.push((u, b.restoring_force_n(u) + b.friction_force_n(y, v)));
        prev = u;
    }
    out
}

/// Turning points |u| of a free vibration (where the velocity changes sign).
fn half_cycle_amplitudes(r: &Response) -> Vec<f64> {
    let v = &r.v_m_s[0];
    let u = r.u_of(0);
    (1..v.len())
        .filter(|&i| v[i - 1] > 0.0 && v[i] <= 0.0 || v[i - 1] < 0.0 && v[i] >= 0.0)
        .map(|i| u[i].abs())
        .collect()
}

/// Figs. 8-10: the single bearing's restoring force, free and forced
/// vibration.
pub fn run(inputs: &Inputs) -> anyhow::Result<StageOutput> {
    let ctx = Ctx::of(inputs)?;
    let mut rep = Vec::new();
    let fig8 = fig08(&ctx, &mut rep)?;
    let (fig9, fv) = fig09(&ctx, &mut rep)?;
    let fig10 = fig10(&ctx, &fv, &mut rep)?;
    Ok(StageOutput { bands: Vec::new(), sections: vec![fig8, fig9, fig10], reproduced: rep })
}

/// What every figure of the stage uses: the bearing file, its readings,
/// the characterisation bearing, the tolerances and the output interval.
struct Ctx<'a> {
    inputs: &'a Inputs,
    bf: &'a params::BearingFile,
    readings: BearingReadings,
    b: BearingParams,
    /// How the runs are solved (bearing.toml's `[solver]`).
    method: Method,
    /// Output interval, s.
    dt: f64,
}

impl<'a> Ctx<'a> {
    fn of(inputs: &'a Inputs) -> anyhow::Result<Ctx<'a>> {
        let bf = inputs.bearing();
        let readings = bf.readings;
        let b = model::from_files::characterisation_bearing(bf, &readings)?;
        let dt = bf.si.solver.output_interval_s;
        Ok(Ctx { inputs, bf, readings, b, method: inputs.bearing_method(), dt })
    }
}

/// Fig. 8: Eq. (2), the slow cycle, the mass readings and d identified
/// from the emulated cycles.
fn fig08(ctx: &Ctx, rep: &mut Vec<ledger::Reproduced>) -> anyhow::Result<Section> {
    let (inputs, bf, b) = (ctx.inputs, ctx.bf, ctx.b);
    let amp = bf.si.characterisation.cycle_amplitude_m;
    let eq2: Vec<(f64, f64)> =
        (0..=700).map(|i| -amp + 2.0 * amp * i as f64 / 700.0).map(|u| (u * 1e3, b.restoring_force_n(u))).collect();
    let cycle: Vec<(f64, f64)> = quasi_static_cycle(&b, amp, 400).into_iter().map(|(u, f)| (u * 1e3, f)).collect();
    rep.push(reproduced(
        "text/restoring_force_max",
        b.restoring_force_max_n(),
        "fig08",
        &format!("{CODE}: BearingParams::restoring_force_max_n (Eq. 2)"),
    ));
    let f_pub = published(inputs, "text/restoring_force_max")?;
    let (mass_rows, mass_sentence) = fig08_mass_readings(ctx, f_pub)?;
    let (fit_sentence, measured8) = fig08_fit(ctx, rep)?;
    Ok(Section {
        anchor: "fig08".into(),
        beyond_paper: false,
        title: "Fig. 8 — restoring force of the bearing".into(),
        status: "numerical curve and the EMULATED measured cycles reproduced; d identified".into(),
        paragraphs: vec![
            format!(
                "Eq. (2) with Sng replaced by f1 of Eq. (5): f_s = 0.5 m_t g sin(theta) f1(u_b), linear within +-d = {} mm and constant beyond, for m_t = {:.2} kg and theta = {:.1} deg. The plateau, {:.3} N, is the text's 'maximum restoring force of {f_pub} N'. The second curve adds the rolling friction of Eq. (3) (mu_r = {}) on a slow cycle of +-{} mm: the rectangular loop the text attributes to f_Dr.",
                b.d_m * 1e3,
                b.carried_mass_kg,
                b.theta_rad.to_degrees(),
                b.restoring_force_max_n(),
                b.mu_r,
                amp * 1e3
            ),
            mass_sentence,
            fit_sentence,
        ],
        figures: fig08_figures(bf, eq2, cycle, measured8),
        tables: vec![Table {
            name: "fig08-mass-readings".into(),
            caption: format!(
                "Which mass m_t of Eq. (2): the plateau 0.5 m_t g sin(theta) against the text's {f_pub} N"
            ),
            header: vec![
                "m_t reading".into(),
                "".into(),
                "m_t (kg)".into(),
                "plateau (N)".into(),
                format!("minus {f_pub} N (N)"),
            ],
            rows: mass_rows,
            shown_rows: 0,
        }],
        check_prefixes: vec![
            "text/restoring_force_max".into(),
            "text/bearing/d".into(),
            "text/bearing/theta".into(),
            "text/bearing/equivalent_mass".into(),
            "text/bearing/roller".into(),
            "text/bearing/capacity".into(),
        ],
    })
}

/// Fig. 8's figure: Eq. (2), the slow cycle and the emulated loop, mm and N.
fn fig08_figures(
    bf: &params::BearingFile,
    eq2: Vec<(f64, f64)>,
    cycle: Vec<(f64, f64)>,
    measured8: Vec<(f64, f64)>,
) -> Vec<FigureRef> {
    vec![FigureRef {
        folded: false,
        figure: Figure {
            name: "fig08-restoring-force".into(),
            title: format!(
                "Fig. 8: restoring force of the bearing, {} kg",
                fmt_plain(bf.si.characterisation.equivalent_mass_kg)
            ),
            x_label: "displacement u_b (mm)".into(),
            y_label: "force (N)".into(),
            series: vec![
                Series {
                    label: "Eq. (2), numerical".into(),
                    origin: Origin::Numerical,
                    style: Style::Line,
                    points: eq2,
                    ..Default::default()
                },
                Series {
                    label: "Eqs. (2)+(3), slow cycle, numerical".into(),
                    origin: Origin::Numerical,
                    style: Style::Dashed,
                    points: cycle,
                    ..Default::default()
                },
                Series {
                    label: "load cell against LVDT".into(),
                    origin: Origin::EmulatedMeasurement,
                    style: Style::Line,
                    points: measured8,
                    ..Default::default()
                },
            ],
            ..Default::default()
        },
        caption: "Fig. 8: restoring force against displacement, numerical and measured (EMULATED recording).".into(),
    }]
}

/// Which mass m_t Eq. (2) carries: each reading's plateau against the
/// text's `f_pub` N (table rows), and the readings within tolerance.
fn fig08_mass_readings(ctx: &Ctx, f_pub: f64) -> anyhow::Result<(Vec<Vec<String>>, String)> {
    let (inputs, bf, readings) = (ctx.inputs, ctx.bf, ctx.readings);
    let mass_rows: Vec<Vec<String>> =
        [CharacterisationMass::EquivalentMass, CharacterisationMass::EquivalentMassAndRollers]
            .iter()
            .map(|m| -> anyhow::Result<Vec<String>> {
                let r = BearingReadings { characterisation_mass: *m, ..readings };
                let bb = model::from_files::characterisation_bearing(bf, &r)?;
                Ok(vec![
                    kebab(m),
                    if *m == readings.characterisation_mass { "chosen".into() } else { String::new() },
                    format!("{:.3}", bb.carried_mass_kg),
                    format!("{:.3}", bb.restoring_force_max_n()),
                    format!("{:+.3}", bb.restoring_force_max_n() - f_pub),
                ])
            })
            .collect::<anyhow::Result<_>>()?;
    let tol8 = inputs
        .ledger()
        .get("text/restoring_force_max")
        .and_then(|e| e.tolerance.clone())
        .ok_or_else(|| anyhow::anyhow!("ledger: text/restoring_force_max has no tolerance"))?;
    let within: Vec<String> = mass_rows
        .iter()
        .filter(|r| r[3].parse::<f64>().is_ok_and(|f| ledger::within(&tol8, f_pub, f)))
        .map(|r| r[0].clone())
        .collect();
    let mass_sentence = format!(
        "Which mass m_t is meant: readings whose plateau lies within the ledger's tolerance ({}) of the text's {} N: {}.",
        ledger::describe(&tol8),
        f_pub,
        if within.is_empty() { "none".to_string() } else { within.join(", ") }
    );
    Ok((mass_rows, mass_sentence))
}

/// d identified from the emulated force-displacement cycles: the sentence
/// saying so and the measured loop, mm and N.
fn fig08_fit(ctx: &Ctx, rep: &mut Vec<ledger::Reproduced>) -> anyhow::Result<(String, Vec<(f64, f64)>)> {
    let (inputs, b) = (ctx.inputs, ctx.b);
    let cyc = inputs.recording("bearing-cycles.mcap")?;
    let co = "data/lab/bearing-cycles.mcap";
    let (um, fm) = (&cyc.channel_in("lvdt", "m", co)?.samples, &cyc.channel_in("load_cell", "N", co)?.samples);
    let grid: Vec<f64> = (10..=300).map(|i| i as f64 * 1e-5).collect();
    let fit =
        bearing::cycle_fit::fit_cycles(um, fm, &grid).ok_or_else(|| anyhow::anyhow!("{co}: no d fits the cycles"))?;
    rep.push(
        reproduced(
            "text/bearing/d",
            fit.d_m * 1e3,
            "fig08",
            &format!("{CODE}: bearing::cycle_fit::fit_cycles on {co}"),
        )
        .from_emulated(),
    );
    let measured8: Vec<(f64, f64)> = um.iter().zip(fm).map(|(u, f)| (u * 1e3, *f)).collect();
    let fit_sentence = format!(
        "Identified from the EMULATED force-displacement cycles ({co}): least squares of F = F_s f1(u, d) + F_f f1(y, d) over d on a 0.01 mm grid gives d = {:.2} mm, restoring plateau F_s = {:.3} N, friction F_f = {:.3} N (mu_r = F_f / (m g) = {:.4}), rms residual {:.3} N.",
        fit.d_m * 1e3,
        fit.restoring_max_n,
        fit.friction_n,
        fit.friction_n / (b.carried_mass_kg * G),
        fit.rms_residual_n
    );
    Ok((fit_sentence, measured8))
}

/// Fig. 9: free vibration from the pull, the friction readings scored
/// against Coulomb's closed form, and mu_r fitted to the emulated
/// recording; returns the section and the run (for Fig. 10's statistics).
fn fig09(ctx: &Ctx, rep: &mut Vec<ledger::Reproduced>) -> anyhow::Result<(Section, Response)> {
    let (inputs, bf, b, method, dt) = (ctx.inputs, ctx.bf, ctx.b, ctx.method, ctx.dt);
    let u0 = bf.si.characterisation.fv_initial_displacement_m;
    let t9 = sample_times(bf.si.characterisation.fv_duration_s, dt);
    // Pulled to +u0 by hand, so the pre-slip spring is loaded to +d.
    let init9 = InitialState { u_m: DVector::from_element(1, u0), v_m_s: DVector::zeros(1), aux_m: b.d_m };
    let fv = simulate(
        &model::equations::single_bearing(b),
        &GroundMotion::None,
        &init9,
        &t9,
        method,
        dynamics::Progress::NONE,
    )?;
    let ideal_ratio = bearing::coulomb_decay_ratio(b.theta_rad, b.mu_r);
    let fm_rows = fig09_friction_readings(ctx, &init9, &t9, u0)?;
    let a9: Vec<(f64, f64)> = fv.t_s.iter().zip(fv.a_abs_of(0)).map(|(t, a)| (*t, a / G)).collect();
    let fvr = inputs.recording("bearing-free.mcap")?;
    let fo = "data/lab/bearing-free.mcap";
    let meas9 = fvr.channel_in("bearing_accel", "m/s^2", fo)?.samples.clone();
    anyhow::ensure!(meas9.len() == t9.len(), "{fo}: {} samples, expected {}", meas9.len(), t9.len());
    let ssr = |mu: f64, method: Method| -> f64 {
        let bb = BearingParams { mu_r: mu, ..b };
        match simulate(
            &model::equations::single_bearing(bb),
            &GroundMotion::None,
            &init9,
            &t9,
            method,
            dynamics::Progress::NONE,
        ) {
            Ok(r) => r.a_abs_of(0).iter().zip(&meas9).map(|(a, m)| (a - m).powi(2)).sum(),
            Err(_) => f64::INFINITY,
        }
    };
    let (mu_fit, mu_text) = super::common::fit_mu_r(ssr, meas9.len(), method);
    rep.push(
        reproduced(
            "text/bearing/mu_r_fv",
            mu_fit,
            "fig09",
            &format!("{CODE}: model::friction_fit::fit_one_parameter, least squares on {fo}"),
        )
        .from_emulated(),
    );
    let m9: Vec<(f64, f64)> = t9.iter().zip(&meas9).map(|(t, a)| (*t, a / G)).collect();
    let fig9 = Section {
        anchor: "fig09".into(),
        beyond_paper: false,
        title: "Fig. 9 — free vibration of the bearing".into(),
        status: "numerical and EMULATED measured curves reproduced; mu_r fitted".into(),
        paragraphs: vec![
            format!(
                "mu_r by least squares on the EMULATED recording ({fo}; the paper matched by trial and error), against the paper's {}: {mu_text}",
                published(inputs, "text/bearing/mu_r_fv")?
            ),
            format!(
                "The bearing carrying {:.2} kg released from {} mm at rest, mu_r = {}, d = {} mm, no viscous damping, solved {} and sampled every {} s. Between reversals the acceleration is nearly constant, g (0.5 sin(theta) -+ mu_r), so the response is a square wave of about {:.3} g.",
                b.carried_mass_kg,
                u0 * 1e3,
                b.mu_r,
                b.d_m * 1e3,
                method,
                dt,
                bearing::plateau_g(b.theta_rad) + b.mu_r
            ),
            format!(
                "How Sng(u_b') of Eq. (3) is regularised (table below): the pre-slip reading (the auxiliary variable y of Eq. (5) follows u_b within +-d, an elastic-perfectly-plastic friction) against the velocity threshold (f1 applied to u_b' with d read as {} mm/s), each scored against the closed form of ideal Coulomb friction on a constant-force slope, whose amplitude shrinks by (0.5 sin(theta) - mu)/(0.5 sin(theta) + mu) = {ideal_ratio:.4} per half cycle. The pre-slip spring re-loads over 2d at every reversal, so it dissipates a little less than ideal Coulomb friction; the velocity threshold is nearly ideal. No number of Fig. 9 separates the two; Table 2 does, and favours the pre-slip rollers (the Table 2 section's friction readings, where the sliding device's law is scored apart). The pre-slip reading is also the one the paper's wording describes (d a 'yield' displacement with a 'yield stiffness', y an auxiliary variable), and the identification of the bearing tests fits mu_r under it.",
                fmt_plain(b.d_m * 1e3)
            ),
        ],
        figures: fig09_figures(bf, m9, a9),
        tables: fig09_tables(fm_rows),
        check_prefixes: vec!["text/bearing/fv_".into(), "text/bearing/mu_r".into(), "text/bearing/avallone".into()],
    };
    Ok((fig9, fv))
}

/// Fig. 9's table: the friction readings against Coulomb's closed form.
fn fig09_tables(fm_rows: Vec<Vec<String>>) -> Vec<Table> {
    vec![Table {
        name: "fig09-friction-readings".into(),
        caption: "Regularisation of the friction's sign function, scored against the Coulomb closed form".into(),
        header: vec![
            "friction reading".into(),
            "".into(),
            "first turning amplitudes (mm)".into(),
            "mean ratio per half cycle".into(),
            "Coulomb ratio".into(),
            "difference (%)".into(),
            "peak |acceleration| (g)".into(),
            "steps".into(),
        ],
        rows: fm_rows,
        shown_rows: 0,
    }]
}

/// Fig. 9's figure: the emulated recording against the run, g.
fn fig09_figures(bf: &params::BearingFile, m9: Vec<(f64, f64)>, a9: Vec<(f64, f64)>) -> Vec<FigureRef> {
    vec![FigureRef {
        folded: false,
        figure: Figure {
            name: "fig09-bearing-free-vibration".into(),
            title: format!(
                "Fig. 9: bearing free vibration from {} mm",
                fmt_plain(1e3 * bf.si.characterisation.fv_initial_displacement_m)
            ),
            x_label: "time (s)".into(),
            y_label: "acceleration (g)".into(),
            series: measured_and_numerical("bearing", m9, "bearing, numerical", a9, 0),
            ..Default::default()
        },
        caption: "Fig. 9: acceleration of the bearing in free vibration, measured (EMULATED recording) and numerical."
            .into(),
    }]
}

/// The friction readings' free vibrations against Coulomb's closed form:
/// turning amplitudes, their mean ratio per half cycle, peak acceleration.
fn fig09_friction_readings(ctx: &Ctx, init9: &InitialState, t9: &[f64], u0: f64) -> anyhow::Result<Vec<Vec<String>>> {
    let (b, method, readings) = (ctx.b, ctx.method, ctx.readings);
    let ideal_ratio = bearing::coulomb_decay_ratio(b.theta_rad, b.mu_r);
    let mut fm_rows = Vec::new();
    for fm in [FrictionModel::PreSlip, FrictionModel::VelocityThreshold] {
        let bb = BearingParams { friction: fm, sliding_friction: fm, ..b };
        let r = simulate(
            &model::equations::single_bearing(bb),
            &GroundMotion::None,
            init9,
            t9,
            method,
            dynamics::Progress::NONE,
        )?;
        let amps = half_cycle_amplitudes(&r);
        let ratios: Vec<f64> = std::iter::once(u0)
            .chain(amps.iter().copied())
            .collect::<Vec<_>>()
            .windows(2)
            .take(4)
            .map(|w| w[1] / w[0])
            .collect();
        let mean_ratio = ratios.iter().sum::<f64>() / ratios.len().max(1) as f64;
        let peak_acc = r.a_abs_of(0).iter().fold(0.0f64, |m, a| m.max(a.abs())) / G;
        fm_rows.push(vec![
            kebab(&fm),
            if fm == readings.friction { "chosen".into() } else { String::new() },
            amps.iter().take(4).map(|a| format!("{:.2}", a * 1e3)).collect::<Vec<_>>().join(", "),
            format!("{mean_ratio:.4}"),
            format!("{ideal_ratio:.4}"),
            format!("{:+.2}", (mean_ratio - ideal_ratio) / ideal_ratio * 100.0),
            format!("{peak_acc:.4}"),
            r.stats.steps.to_string(),
        ]);
    }
    Ok(fm_rows)
}

/// Fig. 10: harmonic base excitation, the absolute and relative
/// acceleration readings, and the solver statistics of Figs. 9-10.
///
/// Over a screen: Fig. 10's runs, checks and text in the order the section shows them; each block is one figure, table or paragraph.
fn fig10(ctx: &Ctx, fv: &Response, rep: &mut Vec<ledger::Reproduced>) -> anyhow::Result<Section> {
    let (inputs, bf, b, method, dt, readings) = (ctx.inputs, ctx.bf, ctx.b, ctx.method, ctx.dt, ctx.readings);
    let half = bearing::plateau_g(b.theta_rad);
    let f_hz = bf.si.characterisation.fov_frequency_hz;
    let a_g = bf.si.characterisation.fov_amplitude_m_s2;
    let t10 = sample_times(bf.si.characterisation.fov_duration_s, dt);
    let ground = GroundMotion::Harmonic { amplitude_m_s2: a_g, frequency_hz: f_hz, phase_rad: 0.0 };
    let init0 = InitialState::rest(1);
    let fov = simulate(&model::equations::single_bearing(b), &ground, &init0, &t10, method, dynamics::Progress::NONE)?;
    let stats_rows = vec![
        stats_row("Fig. 9 free vibration", super::common::method_name(method), fv),
        stats_row("Fig. 10 forced vibration", super::common::method_name(method), &fov),
    ];
    // The first cycle is a transient from rest; the peak is read after it.
    let steady = |a: &[f64]| {
        fov.t_s.iter().zip(a).filter(|(t, _)| **t >= 1.0 / f_hz).map(|(_, a)| a.abs()).fold(0.0, f64::max) / G
    };
    let abs_peak = steady(fov.a_abs_of(0));
    let rel = &fov.a_rel_m_s2[0];
    let rel_peak = steady(rel);
    let chosen_peak = match readings.fov_acceleration {
        FovAcceleration::Absolute => abs_peak,
        FovAcceleration::Relative => rel_peak,
    };
    rep.push(reproduced(
        "text/bearing/fov_max_acceleration",
        chosen_peak,
        "fig10",
        &format!("{CODE}: peak |a| of the Fig. 10 simulation after the first cycle"),
    ));
    let acc_pub = published(inputs, "text/bearing/fov_max_acceleration")?;
    let fr = inputs.recording("bearing-forced.mcap")?;
    let m10: Vec<(f64, f64)> = fr
        .channel_in("bearing_accel", "m/s^2", "data/lab/bearing-forced.mcap")?
        .samples
        .iter()
        .enumerate()
        .map(|(i, a)| (i as f64 / fr.meta.sample_rate_hz, a / G))
        .collect();
    let fig10_rows = vec![
        vec![
            "absolute".into(),
            if readings.fov_acceleration == FovAcceleration::Absolute { "chosen".into() } else { String::new() },
            format!("{abs_peak:.4}"),
            format!("{:+.4}", abs_peak - acc_pub),
        ],
        vec![
            "relative".into(),
            if readings.fov_acceleration == FovAcceleration::Relative { "chosen".into() } else { String::new() },
            format!("{rel_peak:.4}"),
            format!("{:+.4}", rel_peak - acc_pub),
        ],
    ];
    let base10: Vec<(f64, f64)> = t10.iter().map(|t| (*t, ground.accel(*t) / G)).collect();
    let a10: Vec<(f64, f64)> = fov.t_s.iter().zip(fov.a_abs_of(0)).map(|(t, a)| (*t, a / G)).collect();
    let fig10 = Section {
        anchor: "fig10".into(),
        beyond_paper: false,
        title: "Fig. 10 — forced vibration of the bearing".into(),
        status: format!("numerical and EMULATED measured curves and the {acc_pub} g check reproduced"),
        paragraphs: vec![
            format!(
                "The bearing carrying {:.2} kg on a {} Hz, {} g harmonic base acceleration, from rest. The bearing cannot transmit more than its restoring plus friction force, so its absolute acceleration saturates at g (0.5 sin(theta) + mu_r) = {:.4} g: the text's 'maximum acceleration of approximately {acc_pub} g'.",
                b.carried_mass_kg,
                f_hz,
                fmt_sig(a_g / G, 3),
                half + b.mu_r
            ),
            format!(
                "Which acceleration 'the RB responds with': the absolute acceleration of the bearing reproduces {acc_pub} g, the acceleration relative to the shaker does not (table below)."
            ),
        ],
        figures: fig10_figures(
            base10,
            m10,
            a10,
            format!("Fig. 10: bearing under {} Hz, {} g", fmt_plain(f_hz), fmt_plain(a_g / G)),
        ),
        tables: fig10_tables(acc_pub, fig10_rows, stats_rows),
        check_prefixes: vec!["text/bearing/fov_".into()],
    };

    let mut fig10 = fig10;
    fig10.paragraphs.extend(super::common::energy_flags(&[("Fig. 9", fv), ("Fig. 10", &fov)]));
    Ok(fig10)
}

/// Fig. 10's tables: the acceleration readings and the solver statistics of Figs. 9-10.
fn fig10_tables(acc_pub: f64, fig10_rows: Vec<Vec<String>>, stats_rows: Vec<Vec<String>>) -> Vec<Table> {
    vec![
        Table {
            name: "fig10-acceleration-readings".into(),
            caption: format!("Absolute or relative acceleration: the steady-state peak against the text's {acc_pub} g"),
            header: vec!["acceleration reading".into(), "".into(), "peak (g)".into(), format!("minus {acc_pub} g (g)")],
            rows: fig10_rows,
            shown_rows: 0,
        },
        stats_table("fig08-10-solver-stats", "Solver statistics of the bearing simulations", stats_rows),
    ]
}

/// Fig. 10's figure: the shaker's input, the emulated recording and the run, g.
fn fig10_figures(base10: Vec<(f64, f64)>, m10: Vec<(f64, f64)>, a10: Vec<(f64, f64)>, title: String) -> Vec<FigureRef> {
    vec![FigureRef {
            folded: false,
            figure: Figure {
                name: "fig10-bearing-forced-vibration".into(),
                title,
                x_label: "time (s)".into(),
                y_label: "acceleration (g)".into(),
                series: vec![
                    Series { label: "base (shaker) input".into(), origin: Origin::Numerical, style: Style::Dashed, points: base10, ..Default::default() },
                    Series { label: "bearing, absolute".into(), origin: Origin::EmulatedMeasurement, style: Style::Line, points: m10, ..Default::default() },
                    Series { label: "bearing, absolute, numerical".into(), origin: Origin::Numerical, style: Style::Dashed, points: a10, ..Default::default() },
                ], ..Default::default()
            },
            caption: "Fig. 10: absolute acceleration of the bearing under harmonic base excitation, measured (EMULATED recording) and numerical.".into(),
        }]
}
