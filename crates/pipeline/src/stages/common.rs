//! What the stages share: the output of a stage, the preamble of the
//! report, the ledger helpers, output times, and the solver-statistics
//! tables, the groups of Table 2's cells. The stages import it; it imports
//! no stage.

use ledger::Reproduced;
use report::Section;

use crate::Inputs;

/// What a stage returns: its report sections and the values it reproduced.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct StageOutput {
    /// The report sections, in order.
    pub sections: Vec<Section>,
    /// The values reproduced, each with its ledger id.
    pub reproduced: Vec<Reproduced>,
    /// The bands propagated for entries judged by a band
    /// (`ledger::Basis::PropagatedBand`).
    #[serde(default)]
    pub bands: Vec<ledger::Band>,
}

/// The report's opening paragraphs.
pub fn preamble() -> Vec<String> {
    vec![
        "This report reproduces the tables and figures of \"Numerical and experimental studies of a building with roller seismic isolation bearings\" from the inputs in data/, through the project's crates. Every number the paper prints stands beside ours with a tolerance, the tolerance's reason and a verdict; a result not reproduced yet is pending, never passed.".into(),
        "Regenerate with `cargo xtask reproduce`; `cargo xtask reproduce --check` fails when these committed files differ from a fresh run. Published values are only compared against: no published result flows into an output. Where the paper is ambiguous, each section lists the readings tried, their scores against the published numbers, and the one chosen.".into(),
        "The original laboratory recordings are not public. Where a figure shows measured curves, they come from emulated recordings (a physical simulation of the test set-up) and are labelled EMULATED wherever they appear.".into(),
    ]
}

/// The published value of a ledger entry, for scoring readings (never as an
/// input to a result).
pub fn published(inputs: &Inputs, id: &str) -> anyhow::Result<f64> {
    inputs.ledger().get(id).map(|e| e.published).ok_or_else(|| anyhow::anyhow!("the ledger has no entry `{id}`"))
}

/// A reproduced value for ledger entry `id`, from `section`, computed by `code`.
pub fn reproduced(id: impl Into<String>, value: f64, section: &str, code: &str) -> Reproduced {
    Reproduced { id: id.into(), value, section: section.into(), code: code.into(), on_emulated_data: false }
}

pub use model::friction_fit::fit_mu_r;

/// The method's name in a solver-statistics table.
pub fn method_name(method: dynamics::Method) -> &'static str {
    match method {
        dynamics::Method::Exact => "exact (event-driven)",
        dynamics::Method::TrBdf2(_) => "TR-BDF2",
        dynamics::Method::Ode23tb(_) => "ode23tb (emulated)",
        dynamics::Method::Dopri5(_) => "Dormand-Prince 5(4)",
        dynamics::Method::Rk4 { .. } => "RK4",
    }
}

/// The columns of a solver-statistics table.
pub const STATS_HEADER: [&str; 9] = [
    "simulation",
    "method",
    "steps",
    "rejected",
    "RHS evaluations",
    "Jacobians",
    "LU factorisations",
    "Newton iterations",
    "energy closure",
];

/// One row of a solver-statistics table.
pub fn stats_row(name: &str, method: &str, r: &dynamics::Response) -> Vec<String> {
    solver_stats_row(name, method, &r.stats, Some(r.energy_closure()))
}

/// The same from bare statistics, with the energy closure where it was tracked.
pub fn solver_stats_row(
    name: &str,
    method: &str,
    s: &dynamics::SolverStats,
    energy_closure: Option<f64>,
) -> Vec<String> {
    vec![
        name.into(),
        method.into(),
        s.steps.to_string(),
        s.rejected_steps.to_string(),
        s.rhs_evaluations.to_string(),
        s.jacobian_evaluations.to_string(),
        s.lu_factorisations.to_string(),
        s.newton_iterations.to_string(),
        energy_closure.map_or("-".into(), |c| format!("{c:.1e}")),
    ]
}

/// A solver-statistics table of `rows`.
pub fn stats_table(name: &str, caption: &str, rows: Vec<Vec<String>>) -> report::Table {
    report::Table {
        name: name.into(),
        caption: caption.into(),
        header: STATS_HEADER.iter().map(|s| s.to_string()).collect(),
        rows,
        shown_rows: 0,
    }
}

/// Energy balance closure above which a simulation is flagged in the report:
/// a run at rtol 1e-6 closes to about 1e-6; 1e-3 means something is wrong.
pub const ENERGY_CLOSURE_LIMIT: f64 = 1e-3;

/// Sentences flagging simulations whose energy balance does not close, or
/// one saying that all close.
pub fn energy_flags(runs: &[(&str, &dynamics::Response)]) -> Vec<String> {
    let bad: Vec<String> = runs
        .iter()
        .filter(|(_, r)| r.energy_closure().is_nan() || r.energy_closure() >= ENERGY_CLOSURE_LIMIT)
        .map(|(n, r)| format!("{n} (closure {:.1e})", r.energy_closure()))
        .collect();
    if bad.is_empty() {
        vec![format!(
            "Energy balance (initial + input = kinetic + strain + viscous + bearing stored + friction dissipated) closes within {ENERGY_CLOSURE_LIMIT:.0e} of the largest energy in every simulation of this section (column 'energy closure')."
        )]
    } else {
        vec![format!(
            "WARNING: the energy balance does not close within {ENERGY_CLOSURE_LIMIT:.0e} in: {}.",
            bad.join(", ")
        )]
    }
}

/// A recorded (EMULATED) series, a solid line, and our model's of the same
/// quantity, dashed, in `panel`: the pair of every figure that sets a
/// measurement against the model.
pub fn measured_and_numerical(
    measured_label: impl Into<String>,
    measured: Vec<(f64, f64)>,
    numerical_label: impl Into<String>,
    numerical: Vec<(f64, f64)>,
    panel: usize,
) -> Vec<report::Series> {
    use report::{Origin, Series, Style};
    vec![
        Series {
            label: measured_label.into(),
            origin: Origin::EmulatedMeasurement,
            style: Style::Line,
            points: measured,
            panel,
            ..Default::default()
        },
        Series {
            label: numerical_label.into(),
            origin: Origin::Numerical,
            style: Style::Dashed,
            points: numerical,
            panel,
            ..Default::default()
        },
    ]
}

/// Absolute floor accelerations of a linear structure under a sampled base
/// acceleration: Eq. (7) (`frame::state_space`), exact first-order hold.
pub fn numerical_absolute_accel(s: &dynamics::Structure, dt: f64, ag: &[f64]) -> anyhow::Result<Vec<Vec<f64>>> {
    let n = s.mass.nrows();
    let ss = frame::state_space(&s.mass, &s.damping, &s.stiffness, &s.gamma, &nalgebra::DVector::zeros(n))?;
    let foh = dynamics::FirstOrderHold::new(&ss.a1, &ss.a3, dt);
    Ok(foh
        .run(&nalgebra::DVector::zeros(2 * n), ag)
        .iter()
        .map(|x| {
            // u'' + Gamma u_g'' = (A1 x) on the velocity rows (A3 = -Gamma cancels Gamma u_g'').
            (&ss.a1 * x).rows(n, n).iter().copied().collect()
        })
        .collect())
}

/// |H| (dB re 1 (m/s^2)/N) of the top floor's accelerance to a force on floor 1
/// (`frame::modal_frf::accelerance`) at each frequency (Hz), as Fig. 4 draws it.
pub fn accelerance_db(modes: &[frame::LateralMode], ray: &frame::Rayleigh, freq_hz: &[f64]) -> Vec<(f64, f64)> {
    let top = modes.first().map_or(0, |m| m.floor_shape.len().saturating_sub(1));
    let h = frame::modal_frf::accelerance(modes, ray, top, 0, freq_hz);
    freq_hz.iter().zip(h).map(|(f, h)| (*f, 20.0 * h.norm().max(1e-12).log10())).collect()
}

/// The row types of Table 2, by the prefix of their row name.
pub const ROW_TYPES: [(&str, &str); 3] = [("u_b", "ub"), ("acceleration", "acc"), ("shear", "shear")];

/// The design and row type of a Table 2 cell id, `table2/<design>/eq<n>/<row>`.
pub fn group_of(id: &str) -> Option<(&str, &'static str)> {
    let mut parts = id.strip_prefix("table2/")?.split('/');
    let design = parts.next()?;
    let row = parts.nth(1)?;
    let kind = ROW_TYPES.iter().find(|(_, p)| row.starts_with(p) && (*p != "ub" || row == "ub"))?.0;
    Some((design, kind))
}

/// The Table 2 cells among a run's outputs.
pub fn cell_ids(run: &uncertainty::Run) -> Vec<&str> {
    run.outputs.iter().map(String::as_str).filter(|o| o.starts_with("table2/")).collect()
}

/// Mean of ln(cell) over a group's cells, per sample: the group's output
/// for the sensitivities (a geometric mean, since the cells span decades).
pub fn group_series(run: &uncertainty::Run, design: &str, kind: &str, n: usize) -> Vec<f64> {
    let ids: Vec<&str> = cell_ids(run).into_iter().filter(|id| group_of(id) == Some((design, kind))).collect();
    let cols: Vec<Vec<f64>> = ids.iter().filter_map(|id| run.output(id, n)).collect();
    (0..n.min(run.cases.len()))
        .map(|i| cols.iter().map(|c| c[i].ln()).sum::<f64>() / cols.len().max(1) as f64)
        .collect()
}
