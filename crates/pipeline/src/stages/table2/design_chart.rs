//! Table 2's design chart: the sweep of bearing designs beyond the paper's
//! three (slope x sliding force), each design's worst base displacement
//! and acceleration ratio over the six chosen inputs.

use params::study_file::StudyReadings;
use report::{Figure, Origin, Series, Style, fmt_plain};
use study::Peaks;
use study::paper_study::Results;

use crate::Inputs;
use bearing::BearingParams;

/// A design of the chart: (theta deg, F_ds N), (largest u_b mm, largest
/// acceleration ratio).
type ChartPoint = ((f64, f64), (f64, f64));

/// The sweep of bearing designs beyond the paper (slope x sliding force at
/// the study's mu_r), over the six chosen inputs, in parallel.
/// `base`: the first design of the study, whose slope and sliding force
/// the sweep varies.
pub(super) fn design_chart(
    inputs: &Inputs,
    res: &Results,
    chosen: &StudyReadings,
    base: BearingParams,
) -> anyhow::Result<(Figure, String)> {
    const THETAS_DEG: [f64; 4] = [1.0, 2.0, 3.0, 5.0];
    const SLIDING_N: [f64; 4] = [0.0, 0.4, 0.8, 1.6];
    let records = inputs.records();
    let variants = study::paper_study::chosen_variants(inputs.study(), chosen);
    let motions: Vec<_> = variants.iter().map(|(_, v)| study::paper_study::motion_of(records, v)).collect();
    let fixed: Vec<Peaks> = variants
        .iter()
        .map(|(_, v)| {
            res.fixed[res.variants.iter().position(|w| w == v).expect("every chosen variant is computed")].clone()
        })
        .collect();
    let grid = study::sweep::design_grid(
        inputs.model(),
        base,
        chosen.damping,
        study::sweep::GridAxes { thetas_deg: &THETAS_DEG, sliding_forces_n: &SLIDING_N },
        &motions,
        &fixed,
        inputs.study_method(),
    )?;
    let points: Vec<ChartPoint> = grid
        .iter()
        .map(|p| ((p.theta_deg, p.sliding_force_n), (p.max_base_displacement_m * 1e3, p.max_acceleration_ratio)))
        .collect();
    let cap = inputs.bearing().si.bearing.capacity_m * 1e3;
    let series = design_chart_series(inputs, &points, &SLIDING_N, cap);
    let within: Vec<String> = points
        .iter()
        .filter(|(_, (ub, _))| *ub <= cap)
        .map(|((t, f), (_, a))| format!("theta {t} deg, F_ds {f} N (acc ratio {a:.2})"))
        .collect();
    let note = format!(
        "Design chart ({} designs x 6 inputs, mu_r = {}): designs that keep every base displacement within the {cap:.0} mm capacity: {}.",
        grid.len(),
        base.mu_r,
        if within.is_empty() { "none".to_string() } else { within.join("; ") }
    );
    let figure = Figure {
        name: "table2-design-chart".into(),
        title: "Design chart: worst acceleration ratio against worst base displacement".into(),
        x_label: if capacity_drawn(&points, cap) {
            "largest peak base displacement over the six inputs, laboratory model at its own scale (mm)".into()
        } else {
            let least = points.iter().map(|(_, (ub, _))| *ub).fold(f64::INFINITY, f64::min);
            format!(
                "largest peak base displacement over the six inputs (mm); every design exceeds the bearing's {} mm capacity, the least by {:.1} times",
                fmt_plain(cap),
                least / cap
            )
        },
        y_label: "largest floor acceleration ratio (-)".into(),
        series,
        ..Default::default()
    };
    Ok((figure, note))
}

/// The design chart's series: one per sliding force, the paper's designs
/// ringed, and the bearing's capacity (`cap_mm`) dashed.
fn design_chart_series(inputs: &Inputs, points: &[ChartPoint], sliding_n: &[f64], cap_mm: f64) -> Vec<Series> {
    let mut series: Vec<Series> = sliding_n
        .iter()
        .map(|f| Series {
            label: format!("F_ds = {f} N"),
            origin: Origin::Numerical,
            style: Style::Markers,
            points: points.iter().filter(|((_, ff), _)| ff == f).map(|(_, p)| *p).collect(),
            point_labels: points.iter().filter(|((_, ff), _)| ff == f).map(|((t, _), _)| format!("{t} deg")).collect(),
            ..Default::default()
        })
        .collect();
    let paper: Vec<(f64, f64)> = inputs
        .study()
        .design
        .iter()
        .filter_map(|d| {
            let t = d.theta.value;
            let f = d.sliding_force.value;
            points.iter().find(|((tt, ff), _)| (tt - t).abs() < 1e-9 && (ff - f).abs() < 1e-9).map(|(_, p)| *p)
        })
        .collect();
    series.push(Series {
        label: "the paper's three designs".into(),
        origin: Origin::Numerical,
        style: Style::Rings,
        points: paper,
        ..Default::default()
    });
    // The capacity is drawn where it is near the designs; far below them
    // it would leave most of the axis empty, and the axis label says it.
    let acc_max = points.iter().map(|(_, (_, a))| *a).fold(0.0, f64::max);
    if capacity_drawn(points, cap_mm) {
        series.push(Series {
            label: format!("the bearing's displacement capacity, {} mm", fmt_plain(cap_mm)),
            style: Style::Dashed,
            color: Some(6),
            points: vec![(cap_mm, 0.0), (cap_mm, acc_max)],
            ..Default::default()
        });
    }
    series
}

/// Whether the design chart draws the capacity line: when some design's
/// displacement is within twice the capacity.
fn capacity_drawn(points: &[ChartPoint], cap_mm: f64) -> bool {
    points.iter().any(|(_, (ub, _))| *ub <= 2.0 * cap_mm)
}
