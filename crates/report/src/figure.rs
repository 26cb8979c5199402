//! A figure as data: series of points with labels.  The same value renders
//! to SVG (what the report shows) and to CSV (what a reviewer audits), so the
//! two cannot disagree.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::{Deserialize, Serialize};

use crate::ReportError;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Style {
    /// A solid line.
    #[default]
    Line,
    /// A solid line with a marker at each point.
    LineWithMarkers,
    /// Round markers, no line.
    Markers,
    /// A dashed line.
    Dashed,
    /// Small markers, for figures of many points (a stabilisation diagram).
    SmallMarkers,
    /// Large black rings, to pick out a few points drawn over others.
    Rings,
    /// Square markers (a second kind of point beside `Markers`).
    Squares,
    /// Triangular markers (a third kind).
    Triangles,
}

/// Whether a series is computed by our model, identified from a recording,
/// or drawn from an emulated recording.  Shown in the legend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Origin {
    /// Computed by our model.
    #[default]
    Numerical,
    /// From an EMULATED recording (labelled so in every legend).
    EmulatedMeasurement,
    /// From a real measurement.
    Measured,
}

/// One series of a figure.
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
pub struct Series {
    /// What it is (empty: not in the legend).
    pub label: String,
    /// Where its data came from.
    pub origin: Origin,
    /// How it is drawn.
    pub style: Style,
    /// Its (x, y) points, in the axes' units.
    pub points: Vec<(f64, f64)>,
    /// The panel it is drawn in, 0 at the top, when the figure stacks
    /// panels that share the x-axis (`Figure::panel_y_labels`).
    #[serde(default)]
    pub panel: usize,
    /// Text written beside each point (for example the parameter the point
    /// was computed for); empty for none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub point_labels: Vec<String>,
    /// The colour, as an index into the palette (the last entry is grey),
    /// when series should share one (a kind of point drawn with several
    /// marker shapes); None: by the series' position.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color: Option<usize>,
    /// Drawn without a legend entry, though named (in the CSV and the
    /// interactive figure): a line that continues another's, with its
    /// colour, in another panel.
    pub legend_hidden: bool,
}

/// One figure of the paper (or of our own), with axis labels carrying units.
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
pub struct Figure {
    /// File stem, named after the paper's figure: `fig03-mode-shapes`.
    pub name: String,
    /// Its title.
    pub title: String,
    /// The x-axis label, with its unit.
    pub x_label: String,
    /// The y-axis label of the (first) panel.
    pub y_label: String,
    /// Its series, drawn in order.
    pub series: Vec<Series>,
    /// The y-axis labels of the panels below the first, for a figure of
    /// stacked panels sharing the x-axis; empty for one panel.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub panel_y_labels: Vec<String>,
    /// Logarithmic x axis (non-positive values are left out).
    #[serde(default)]
    pub log_x: bool,
    /// Logarithmic y axis (non-positive values are left out).
    #[serde(default)]
    pub log_y: bool,
    /// Names of the y positions 1, 2, ..., for a figure whose y-axis is a
    /// list of categories (the inputs of a tornado chart): the ticks are
    /// the names; empty for a numeric axis.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub y_categories: Vec<String>,
}

const PALETTE: [RGBColor; 7] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(127, 127, 127),
];

/// The colour of series `i`: its own choice, or the first six by position.
fn color_of(i: usize, s: &Series) -> RGBColor {
    s.color.map_or(PALETTE[i % 6], |c| PALETTE[c % PALETTE.len()])
}

/// An axis tick's label: at most four significant digits, trailing zeros
/// dropped (plotters' default prints the binary rounding of a logarithmic
/// axis's ticks, `0.30000000000000004`), in exponent form outside 1e-3..1e6.
fn tick_label(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    // A linear axis's zero tick comes out as a rounding residue (-2.2e-16).
    if v.abs() < 1e-12 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e6).contains(&a) {
        return format!("{v:.1e}");
    }
    let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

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

/// Pixel sizes of a rendered figure.
const WIDTH: u32 = 760;
const TITLE_HEIGHT: u32 = 34;
const SINGLE_PANEL_HEIGHT: u32 = 420;
const STACKED_PANEL_HEIGHT: u32 = 230;
const LEGEND_ROW_HEIGHT: u32 = 20;

/// A series' label as the legend writes it: what it is, and where its data
/// came from.
fn legend_label(s: &Series) -> String {
    match s.origin {
        Origin::Numerical => s.label.clone(),
        Origin::EmulatedMeasurement => format!("{} (EMULATED recording)", s.label),
        Origin::Measured => format!("{} (measured)", s.label),
    }
}

impl Figure {
    /// How many stacked panels the figure has (at least one).
    pub fn panels(&self) -> usize {
        self.series.iter().map(|s| s.panel + 1).max().unwrap_or(1).max(1 + self.panel_y_labels.len())
    }

    /// The y-axis label of panel `k`.
    fn panel_y_label(&self, k: usize) -> &str {
        if k == 0 { &self.y_label } else { self.panel_y_labels.get(k - 1).map_or("", String::as_str) }
    }

    /// A point as drawn: on a logarithmic axis only positive values are.
    fn shown(&self, p: &(f64, f64)) -> bool {
        p.0.is_finite() && p.1.is_finite() && (!self.log_x || p.0 > 0.0) && (!self.log_y || p.1 > 0.0)
    }

    /// Legend columns: two unless a label is too long for half the width.
    fn legend_columns(&self) -> usize {
        if self.series.iter().all(|s| legend_label(s).chars().count() <= 46) { 2 } else { 1 }
    }

    /// Renders the figure as an SVG document: the title, one panel or
    /// several stacked on a shared x-axis, and the legend below the data
    /// (never over it).
    /// The figure's data as a script for the HTML report's interactive
    /// version (`window.ROLLER_FIGURES[name]`): the same series as the SVG
    /// and the CSV. A script rather than JSON, since a page opened from disk
    /// may load scripts but not fetch files.
    pub fn to_js(&self) -> Result<String, ReportError> {
        let json = serde_json::to_string(self).map_err(|e| ReportError::Json(e.to_string()))?;
        let name = serde_json::to_string(&self.name).map_err(|e| ReportError::Json(e.to_string()))?;
        Ok(format!("window.ROLLER_FIGURES = window.ROLLER_FIGURES || {{}};\nwindow.ROLLER_FIGURES[{name}] = {json};\n"))
    }

    /// The figure as SVG (plotters), legend below the data.
    pub fn to_svg(&self) -> Result<String, ReportError> {
        let err = |e: &dyn std::fmt::Display| ReportError::Plot { figure: self.name.clone(), message: e.to_string() };
        let panels = self.panels();
        let panel_h = if panels == 1 { SINGLE_PANEL_HEIGHT } else { STACKED_PANEL_HEIGHT };
        let cols = self.legend_columns();
        let entries = self.series.iter().filter(|s| !s.label.is_empty() && !s.legend_hidden).count();
        let legend_h = 12 + LEGEND_ROW_HEIGHT * entries.div_ceil(cols) as u32;
        let height = TITLE_HEIGHT + panel_h * panels as u32 + legend_h;
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| err(&e))?;
            let (title_area, rest) = root.split_vertically(TITLE_HEIGHT);
            title_area
                .draw(&Text::new(
                    self.title.clone(),
                    (WIDTH as i32 / 2, 10),
                    TextStyle::from(("sans-serif", 18).into_font()).pos(Pos::new(HPos::Center, VPos::Top)),
                ))
                .map_err(|e| err(&e))?;
            let (plot_area, legend_area) = rest.split_vertically(panel_h * panels as u32);
            let areas = plot_area.split_evenly((panels, 1));
            let (x0, x1) = self.bounds(|_| true, |p| p.0, self.log_x);
            for (k, area) in areas.iter().enumerate() {
                let (y0, y1) = self.bounds(|s| s.panel == k, |p| p.1, self.log_y);
                let x_desc = if k + 1 == panels { self.x_label.as_str() } else { "" };
                self.draw_panel(area, k, (x0, x1), (y0, y1), x_desc).map_err(|e| err(&e))?;
            }
            self.draw_legend(&legend_area, cols).map_err(|e| err(&e))?;
            root.present().map_err(|e| err(&e))?;
        }
        Ok(svg)
    }

    /// The padded range of one coordinate over the shown points of the
    /// series `keep` selects (a decade either side on a logarithmic axis
    /// with a single value).
    fn bounds(&self, keep: impl Fn(&Series) -> bool, coord: impl Fn(&(f64, f64)) -> f64, log: bool) -> (f64, f64) {
        let values =
            self.series.iter().filter(|s| keep(s)).flat_map(|s| s.points.iter().filter(|p| self.shown(p)).map(&coord));
        if !log {
            return bounds(values);
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if !lo.is_finite() {
            return (0.1, 10.0);
        }
        if hi <= lo {
            return (lo / 10.0, hi * 10.0);
        }
        let pad = (hi / lo).powf(0.05);
        (lo / pad, hi * pad)
    }

    fn draw_panel(
        &self,
        area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
        k: usize,
        x: (f64, f64),
        y: (f64, f64),
        x_desc: &str,
    ) -> Result<(), String> {
        // One body for the four combinations of linear and logarithmic axes,
        // whose coordinate types differ.
        macro_rules! panel {
            ($xr:expr, $yr:expr) => {{
                let mut chart = ChartBuilder::on(area)
                    .margin_left(12)
                    .margin_right(18)
                    .margin_top(8)
                    .margin_bottom(4)
                    .x_label_area_size(if x_desc.is_empty() { 22 } else { 40 })
                    .y_label_area_size(if self.y_categories.is_empty() { 72 } else { 170 })
                    .build_cartesian_2d($xr, $yr)
                    .map_err(|e| e.to_string())?;
                let categories = &self.y_categories;
                let y_tick = |v: &f64| {
                    if categories.is_empty() {
                        return tick_label(*v);
                    }
                    let k = v.round();
                    if (v - k).abs() < 1e-6 && k >= 1.0 {
                        categories.get(k as usize - 1).cloned().unwrap_or_default()
                    } else {
                        String::new()
                    }
                };
                let mut mesh = chart.configure_mesh();
                if !categories.is_empty() {
                    mesh.y_labels(categories.len() + 2);
                }
                mesh.x_label_formatter(&|v| tick_label(*v))
                    .y_label_formatter(&y_tick)
                    .x_desc(x_desc)
                    .y_desc(self.panel_y_label(k))
                    .light_line_style(RGBColor(235, 235, 235))
                    .draw()
                    .map_err(|e| e.to_string())?;
                self.draw_series_of(&mut chart, k)?;
                Ok(())
            }};
        }
        match (self.log_x, self.log_y) {
            (false, false) => panel!(x.0..x.1, y.0..y.1),
            (true, false) => panel!((x.0..x.1).log_scale(), y.0..y.1),
            (false, true) => panel!(x.0..x.1, (y.0..y.1).log_scale()),
            (true, true) => panel!((x.0..x.1).log_scale(), (y.0..y.1).log_scale()),
        }
    }

    /// Every series of panel `k` on `chart`, in its style, with its point
    /// labels (any combination of linear and logarithmic axes).
    fn draw_series_of<X, Y>(
        &self,
        chart: &mut ChartContext<'_, SVGBackend<'_>, Cartesian2d<X, Y>>,
        k: usize,
    ) -> Result<(), String>
    where
        X: Ranged<ValueType = f64>,
        Y: Ranged<ValueType = f64>,
    {
        for (i, s) in self.series.iter().enumerate().filter(|(_, s)| s.panel == k) {
            let color = color_of(i, s);
            let pts: Vec<(f64, f64)> = s.points.iter().filter(|p| self.shown(p)).copied().collect();
            match s.style {
                Style::Line | Style::LineWithMarkers => {
                    chart
                        .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                        .map_err(|e| e.to_string())?;
                }
                Style::Dashed => {
                    chart
                        .draw_series(DashedLineSeries::new(pts.clone(), 6, 4, color.stroke_width(2)))
                        .map_err(|e| e.to_string())?;
                }
                Style::Markers => {
                    chart
                        .draw_series(pts.iter().map(|p| Circle::new(*p, 4, color.filled())))
                        .map_err(|e| e.to_string())?;
                }
                Style::SmallMarkers => {
                    chart
                        .draw_series(pts.iter().map(|p| Circle::new(*p, 2, color.filled())))
                        .map_err(|e| e.to_string())?;
                }
                Style::Rings => {
                    chart
                        .draw_series(pts.iter().map(|p| Circle::new(*p, 7, BLACK.stroke_width(2))))
                        .map_err(|e| e.to_string())?;
                }
                Style::Squares => {
                    chart
                        .draw_series(
                            pts.iter()
                                .map(|p| EmptyElement::at(*p) + Rectangle::new([(-4, -4), (4, 4)], color.filled())),
                        )
                        .map_err(|e| e.to_string())?;
                }
                Style::Triangles => {
                    chart
                        .draw_series(pts.iter().map(|p| TriangleMarker::new(*p, 5, color.filled())))
                        .map_err(|e| e.to_string())?;
                }
            }
            if s.style == Style::LineWithMarkers {
                chart.draw_series(pts.iter().map(|p| Circle::new(*p, 3, color.filled()))).map_err(|e| e.to_string())?;
            }
            let labelled = s.points.iter().zip(&s.point_labels).filter(|(p, _)| self.shown(p));
            chart
                .draw_series(labelled.map(|(p, l)| {
                    EmptyElement::at(*p) + Text::new(l.clone(), (6, -14), ("sans-serif", 12).into_font().color(&color))
                }))
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    /// The legend, in rows below the panels: a sample of each series'
    /// line or marker and its label.
    fn draw_legend(
        &self,
        area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
        cols: usize,
    ) -> Result<(), String> {
        let col_w = (WIDTH as i32 - 84) / cols as i32;
        // A series without a label (the second line of a band) has no entry.
        for (slot, (i, s)) in
            self.series.iter().enumerate().filter(|(_, s)| !s.label.is_empty() && !s.legend_hidden).enumerate()
        {
            let color = color_of(i, s);
            let (x, y) = (84 + (slot % cols) as i32 * col_w, 10 + (slot / cols) as i32 * LEGEND_ROW_HEIGHT as i32);
            let mid = y + 6;
            match s.style {
                Style::Markers => area.draw(&Circle::new((x + 10, mid), 4, color.filled())),
                Style::SmallMarkers => area.draw(&Circle::new((x + 10, mid), 3, color.filled())),
                Style::Rings => area.draw(&Circle::new((x + 10, mid), 6, BLACK.stroke_width(2))),
                Style::Squares => area.draw(&Rectangle::new([(x + 6, mid - 4), (x + 14, mid + 4)], color.filled())),
                Style::Triangles => area.draw(&TriangleMarker::new((x + 10, mid), 5, color.filled())),
                Style::Dashed => {
                    area.draw(&PathElement::new(vec![(x, mid), (x + 8, mid)], color.stroke_width(2))).and_then(|()| {
                        area.draw(&PathElement::new(vec![(x + 13, mid), (x + 21, mid)], color.stroke_width(2)))
                    })
                }
                Style::Line | Style::LineWithMarkers => {
                    area.draw(&PathElement::new(vec![(x, mid), (x + 21, mid)], color.stroke_width(2)))
                }
            }
            .map_err(|e| e.to_string())?;
            area.draw(&Text::new(legend_label(s), (x + 28, y), ("sans-serif", 13))).map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    /// The plotted data in long form: `series,origin,x,y`, with the axis
    /// labels (and their units) in a header comment-free first row.  A
    /// figure of stacked panels has a `panel` column after `origin`, the
    /// quantity (and unit) of the panel each point is drawn in, since its
    /// panels' y values are different quantities.
    pub fn to_csv(&self) -> Result<String, ReportError> {
        let mut w = csv::Writer::from_writer(Vec::new());
        let map = |e: csv::Error| ReportError::Csv { figure: self.name.clone(), message: e.to_string() };
        let panels = !self.panel_y_labels.is_empty();
        let panel_label = |p: usize| {
            if p == 0 { self.y_label.as_str() } else { self.panel_y_labels.get(p - 1).map_or("", |l| l.as_str()) }
        };
        if panels {
            w.write_record(["series", "origin", "panel", &self.x_label, "y (the panel's quantity)"]).map_err(map)?;
        } else {
            w.write_record(["series", "origin", &self.x_label, &self.y_label]).map_err(map)?;
        }
        for s in &self.series {
            let origin = match s.origin {
                Origin::Numerical => "numerical",
                Origin::EmulatedMeasurement => "emulated-measurement",
                Origin::Measured => "measured",
            };
            for (x, y) in &s.points {
                let (x, y) = (format!("{x:.9e}"), format!("{y:.9e}"));
                if panels {
                    w.write_record([s.label.as_str(), origin, panel_label(s.panel), &x, &y]).map_err(map)?;
                } else {
                    w.write_record([s.label.as_str(), origin, &x, &y]).map_err(map)?;
                }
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
    /// File stem of its CSV (`figures/<name>.csv`) and its anchor.
    pub name: String,
    /// What it shows.
    pub caption: String,
    /// Column headings.
    pub header: Vec<String>,
    /// Rows of cells, as shown.
    pub rows: Vec<Vec<String>>,
    /// How many rows the pages show (0: all); the CSV always has all.
    pub shown_rows: usize,
}

impl Table {
    /// Every row as CSV, the header first.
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stacked_figure_names_each_points_panel_in_its_csv() {
        let series =
            |label: &str, panel| Series { label: label.into(), points: vec![(1.0, 2.0)], panel, ..Default::default() };
        let mut fig = Figure {
            name: "f".into(),
            x_label: "t (s)".into(),
            y_label: "a (g)".into(),
            panel_y_labels: vec!["d (m)".into()],
            series: vec![series("top", 0), series("bottom", 1)],
            ..Default::default()
        };
        let csv = fig.to_csv().unwrap();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "series,origin,panel,t (s),y (the panel's quantity)");
        assert_eq!(lines[1], "top,numerical,a (g),1.000000000e0,2.000000000e0");
        assert_eq!(lines[2], "bottom,numerical,d (m),1.000000000e0,2.000000000e0");
        // One panel: no panel column, the y label heads the values.
        fig.panel_y_labels.clear();
        fig.series.truncate(1);
        assert_eq!(fig.to_csv().unwrap(), "series,origin,t (s),a (g)\ntop,numerical,1.000000000e0,2.000000000e0\n");
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(0.30000000000000004), "0.3");
        assert_eq!(tick_label(2.0), "2");
        assert_eq!(tick_label(37.5), "37.5");
        assert_eq!(tick_label(0.0125), "0.0125");
        assert_eq!(tick_label(-1500.0), "-1500");
        assert_eq!(tick_label(2.5e-5), "2.5e-5");
        assert_eq!(tick_label(0.0), "0");
        assert_eq!(tick_label(-2.220446049250313e-16), "0");
    }
}
