//! A figure as data: series of points with labels.  The same value renders
//! to SVG (what the report shows) and to CSV (what a reviewer audits), so the
//! two cannot disagree.

use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use crate::ReportError;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Style {
    #[default]
    Line,
    LineWithMarkers,
    Markers,
    Dashed,
}

/// Whether a series is computed by our model, identified from a recording,
/// or drawn from an emulated recording.  Shown in the legend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Origin {
    #[default]
    Numerical,
    EmulatedMeasurement,
    Measured,
}

#[derive(Debug, Clone, Serialize, Deserialize, Default)]
pub struct Series {
    pub label: String,
    pub origin: Origin,
    pub style: Style,
    pub points: Vec<(f64, f64)>,
    /// The panel it is drawn in, 0 at the top, when the figure stacks
    /// panels that share the x-axis (`Figure::panel_y_labels`).
    #[serde(default)]
    pub panel: usize,
    /// Text written beside each point (for example the parameter the point
    /// was computed for); empty for none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub point_labels: Vec<String>,
}

/// One figure of the paper (or of our own), with axis labels carrying units.
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
pub struct Figure {
    /// File stem, named after the paper's figure: `fig03-mode-shapes`.
    pub name: String,
    pub title: String,
    pub x_label: String,
    /// The y-axis label of the (first) panel.
    pub y_label: String,
    pub series: Vec<Series>,
    /// The y-axis labels of the panels below the first, for a figure of
    /// stacked panels sharing the x-axis; empty for one panel.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub panel_y_labels: Vec<String>,
    /// Logarithmic x and y axes (non-positive values are left out).
    #[serde(default)]
    pub log_x: bool,
    #[serde(default)]
    pub log_y: bool,
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.5 * lo.abs().max(1.0) };
    (lo - pad, hi + pad)
}

impl Figure {
    /// Renders the figure as an SVG document.
    pub fn to_svg(&self) -> Result<String, ReportError> {
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (720, 480)).into_drawing_area();
            let err =
                |e: &dyn std::fmt::Display| ReportError::Plot { figure: self.name.clone(), message: e.to_string() };
            root.fill(&WHITE).map_err(|e| err(&e))?;
            let (x0, x1) = bounds(self.series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
            let (y0, y1) = bounds(self.series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
            let mut chart = ChartBuilder::on(&root)
                .caption(&self.title, ("sans-serif", 18))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc(&self.x_label)
                .y_desc(&self.y_label)
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
                .map_err(|e| err(&e))?;
            for (i, s) in self.series.iter().enumerate() {
                let color = PALETTE[i % PALETTE.len()];
                let label = match s.origin {
                    Origin::Numerical => s.label.clone(),
                    Origin::EmulatedMeasurement => format!("{} (EMULATED recording)", s.label),
                    Origin::Measured => format!("{} (measured)", s.label),
                };
                let pts = s.points.clone();
                let drawn = match s.style {
                    Style::Line | Style::LineWithMarkers => {
                        chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(2))).map_err(|e| err(&e))?
                    }
                    Style::Dashed => chart
                        .draw_series(DashedLineSeries::new(pts.clone(), 6, 4, color.stroke_width(2)))
                        .map_err(|e| err(&e))?,
                    Style::Markers => chart
                        .draw_series(pts.iter().map(|p| Circle::new(*p, 4, color.filled())))
                        .map_err(|e| err(&e))?,
                };
                drawn
                    .label(label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
                if s.style == Style::LineWithMarkers {
                    chart.draw_series(pts.iter().map(|p| Circle::new(*p, 3, color.filled()))).map_err(|e| err(&e))?;
                }
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperLeft)
                .draw()
                .map_err(|e| err(&e))?;
            root.present().map_err(|e| err(&e))?;
        }
        Ok(svg)
    }

    /// The plotted data in long form: `series,origin,x,y`, with the axis
    /// labels (and their units) in a header comment-free first row.
    pub fn to_csv(&self) -> Result<String, ReportError> {
        let mut w = csv::Writer::from_writer(Vec::new());
        let map = |e: csv::Error| ReportError::Csv { figure: self.name.clone(), message: e.to_string() };
        w.write_record(["series", "origin", &self.x_label, &self.y_label]).map_err(map)?;
        for s in &self.series {
            let origin = match s.origin {
                Origin::Numerical => "numerical",
                Origin::EmulatedMeasurement => "emulated-measurement",
                Origin::Measured => "measured",
            };
            for (x, y) in &s.points {
                w.write_record([s.label.as_str(), origin, &format!("{x:.9e}"), &format!("{y:.9e}")]).map_err(map)?;
            }
        }
        let bytes =
            w.into_inner().map_err(|e| ReportError::Csv { figure: self.name.clone(), message: e.to_string() })?;
        String::from_utf8(bytes).map_err(|e| ReportError::Csv { figure: self.name.clone(), message: e.to_string() })
    }
}

/// A table of our own (not a ledger check) that the report shows and also
/// writes as CSV: readings scored, mesh convergence, and so on.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Table {
    pub name: String,
    pub caption: String,
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
    /// How many rows the pages show (0: all); the CSV always has all.
    pub shown_rows: usize,
}

impl Table {
    pub fn to_csv(&self) -> Result<String, ReportError> {
        let mut w = csv::Writer::from_writer(Vec::new());
        let map = |e: csv::Error| ReportError::Csv { figure: self.name.clone(), message: e.to_string() };
        w.write_record(&self.header).map_err(map)?;
        for r in &self.rows {
            w.write_record(r).map_err(map)?;
        }
        let bytes =
            w.into_inner().map_err(|e| ReportError::Csv { figure: self.name.clone(), message: e.to_string() })?;
        String::from_utf8(bytes).map_err(|e| ReportError::Csv { figure: self.name.clone(), message: e.to_string() })
    }
}
