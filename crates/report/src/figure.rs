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
    /// Hollow square markers (a second kind of point beside `Markers`; a
    /// point under one still shows).
    Squares,
    /// Triangular markers (a third kind).
    Triangles,
    /// Separate line segments, one per pair of consecutive points (points
    /// 1-2, 3-4, ...): intervals such as error bars, or separators, which
    /// a line would join into one curve.
    Segments,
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
    /// What it is: never empty (every series is named in the CSV and the
    /// interactive figure; `legend_hidden` leaves it out of the SVG's legend).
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
    /// Each point's displacement at full amplitude, for a series that
    /// moves (a mode shape): `points` is the displaced series the SVG and
    /// the CSV show, `points - motion` its rest, and the interactive figure
    /// animates points - motion + cos(t) motion. Empty for a still series.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub motion: Vec<(f64, f64)>,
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

/// A logarithmic axis's ticks over `lo..hi`: (labelled, grid only).
/// Labelled at 1, 2 and 5 times a power of ten when the axis spans under
/// three decades, at the powers alone beyond, at every 1-9 multiple when
/// that leaves fewer than two; a grid line at every other 1-9 multiple.
/// (Plotters' own log ticks start at the first whole power above `lo`,
/// leaving the axis below it bare, and its 1-9 labels overprint near the
/// top of each decade.)
fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return (Vec::new(), Vec::new());
    }
    let mut all = Vec::new();
    for k in lo.log10().floor() as i32..=hi.log10().ceil() as i32 {
        for m in 1..=9 {
            // Rounded through its decimal form, so 3 x 0.1 is 0.3.
            let v: f64 = format!("{m}e{k}").parse().unwrap_or(f64::NAN);
            if v >= lo && v <= hi {
                all.push((m, v));
            }
        }
    }
    let decades = (hi / lo).log10();
    let keep: &[u32] = if decades < 3.0 { &[1, 2, 5] } else { &[1] };
    let mut bold: Vec<f64> = all.iter().filter(|(m, _)| keep.contains(m)).map(|p| p.1).collect();
    if bold.len() < 2 {
        bold = all.iter().map(|p| p.1).collect();
    }
    let light = all.iter().map(|p| p.1).filter(|v| !bold.contains(v)).collect();
    (bold, light)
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

/// Pixel sizes of a rendered figure, in the pixels a reader sees (CSS px).
const WIDTH: u32 = 760;
const TITLE_HEIGHT: u32 = 34;
const SINGLE_PANEL_HEIGHT: u32 = 420;
const STACKED_PANEL_HEIGHT: u32 = 230;
const LEGEND_ROW_HEIGHT: u32 = 20;

/// Backend units per displayed pixel. Plotters' backend coordinates are
/// whole numbers, so the figure is drawn ten times larger and the SVG's
/// viewBox scales it back: every coordinate lands on a tenth of a pixel,
/// and a curve enlarged in the browser stays smooth instead of stepping
/// between whole pixels.
const SCALE: i32 = 10;

/// A length of `v` displayed pixels in backend units.
const fn px(v: i32) -> i32 {
    v * SCALE
}

/// The closed outline of a hollow square marker, 8 displayed pixels a
/// side, about (`x`, `y`) in displayed pixels.
fn square_path(x: i32, y: i32) -> Vec<(i32, i32)> {
    [(-4, -4), (4, -4), (4, 4), (-4, 4), (-4, -4)].iter().map(|(dx, dy)| (px(x + dx), px(y + dy))).collect()
}

/// A sans-serif font of `size` displayed pixels.
fn font(size: i32) -> FontDesc<'static> {
    ("sans-serif", f64::from(px(size))).into_font()
}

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
        let entries = self.series.iter().filter(|s| !s.legend_hidden).count();
        let legend_h = 12 + LEGEND_ROW_HEIGHT * entries.div_ceil(cols) as u32;
        let height = TITLE_HEIGHT + panel_h * panels as u32 + legend_h;
        if let Some(i) = self.series.iter().position(|s| s.label.is_empty()) {
            // Every series is named: in the CSV, in the interactive figure's
            // legend, and (unless legend_hidden) in the SVG's.
            return Err(err(&format!("series {} has no label", i + 1)));
        }
        let scaled = |v: u32| v * SCALE as u32;
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (scaled(WIDTH), scaled(height))).into_drawing_area();
            root.fill(&WHITE).map_err(|e| err(&e))?;
            let (title_area, rest) = root.split_vertically(scaled(TITLE_HEIGHT));
            title_area
                .draw(&Text::new(
                    self.title.clone(),
                    (px(WIDTH as i32 / 2), px(10)),
                    TextStyle::from(font(18)).pos(Pos::new(HPos::Center, VPos::Top)),
                ))
                .map_err(|e| err(&e))?;
            let (plot_area, legend_area) = rest.split_vertically(scaled(panel_h * panels as u32));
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
        // Displayed at WIDTH x height pixels; the viewBox keeps the
        // backend's tenth-of-a-pixel coordinates.
        let drawn = format!("<svg width=\"{}\" height=\"{}\" ", scaled(WIDTH), scaled(height));
        let shown = format!("<svg width=\"{WIDTH}\" height=\"{height}\" ");
        if !svg.starts_with(&drawn) {
            return Err(err(&"plotters' SVG header is not the one expected"));
        }
        Ok(svg.replacen(&drawn, &shown, 1))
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
                    .margin_left(px(12))
                    .margin_right(px(18))
                    .margin_top(px(8))
                    .margin_bottom(px(4))
                    .x_label_area_size(px(if x_desc.is_empty() { 22 } else { 40 }))
                    .y_label_area_size(px(if self.y_categories.is_empty() { 72 } else { 170 }))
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
                    .label_style(font(12))
                    .axis_desc_style(font(12))
                    .set_all_tick_mark_size(px(5))
                    .axis_style(BLACK.stroke_width(px(1) as u32))
                    .bold_line_style(BLACK.mix(0.2).stroke_width(px(1) as u32))
                    .light_line_style(RGBColor(235, 235, 235).stroke_width(px(1) as u32))
                    // Four minor lines between major ones, not plotters' ten,
                    // which read as a grey block in a stacked panel.
                    .max_light_lines(4)
                    .draw()
                    .map_err(|e| e.to_string())?;
                self.draw_series_of(&mut chart, k)?;
                Ok(())
            }};
        }
        // Our own ticks on a logarithmic axis (log_ticks).
        let log = |r: (f64, f64)| {
            let (bold, light) = log_ticks(r.0, r.1);
            (r.0..r.1).log_scale().with_key_points(bold).with_light_points(light)
        };
        match (self.log_x, self.log_y) {
            (false, false) => panel!(x.0..x.1, y.0..y.1),
            (true, false) => panel!(log(x), y.0..y.1),
            (false, true) => panel!(x.0..x.1, log(y)),
            (true, true) => panel!(log(x), log(y)),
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
                        .draw_series(LineSeries::new(pts.clone(), color.stroke_width(px(2) as u32)))
                        .map_err(|e| e.to_string())?;
                }
                Style::Dashed => {
                    chart
                        .draw_series(DashedLineSeries::new(
                            pts.clone(),
                            px(6) as u32,
                            px(4) as u32,
                            color.stroke_width(px(2) as u32),
                        ))
                        .map_err(|e| e.to_string())?;
                }
                Style::Markers => {
                    chart
                        .draw_series(pts.iter().map(|p| Circle::new(*p, px(4), color.filled())))
                        .map_err(|e| e.to_string())?;
                }
                Style::SmallMarkers => {
                    chart
                        .draw_series(pts.iter().map(|p| Circle::new(*p, px(2), color.filled())))
                        .map_err(|e| e.to_string())?;
                }
                Style::Rings => {
                    chart
                        .draw_series(pts.iter().map(|p| Circle::new(*p, px(7), BLACK.stroke_width(px(2) as u32))))
                        .map_err(|e| e.to_string())?;
                }
                Style::Squares => {
                    chart
                        .draw_series(pts.iter().map(|p| {
                            // Hollow, so that a point under it (Fig. 3's numerical
                            // markers under the identified ones) still shows.
                            // (A path: the SVG backend gives a rectangle no stroke width.)
                            EmptyElement::at(*p) + PathElement::new(square_path(0, 0), color.stroke_width(px(2) as u32))
                        }))
                        .map_err(|e| e.to_string())?;
                }
                Style::Triangles => {
                    chart
                        .draw_series(pts.iter().map(|p| TriangleMarker::new(*p, px(5), color.filled())))
                        .map_err(|e| e.to_string())?;
                }
                Style::Segments => {
                    chart
                        .draw_series(
                            pts.chunks_exact(2).map(|c| PathElement::new(c.to_vec(), color.stroke_width(px(2) as u32))),
                        )
                        .map_err(|e| e.to_string())?;
                }
            }
            if s.style == Style::LineWithMarkers {
                chart
                    .draw_series(pts.iter().map(|p| Circle::new(*p, px(3), color.filled())))
                    .map_err(|e| e.to_string())?;
            }
        }
        self.draw_point_labels(chart, k)
    }

    /// The point labels of panel `k`, each put beside its point where it
    /// overlaps no label already placed and stays inside the plot (above
    /// right, below right, above left, below left: the first that fits).
    fn draw_point_labels<X, Y>(
        &self,
        chart: &mut ChartContext<'_, SVGBackend<'_>, Cartesian2d<X, Y>>,
        k: usize,
    ) -> Result<(), String>
    where
        X: Ranged<ValueType = f64>,
        Y: Ranged<ValueType = f64>,
    {
        type Rect = (i32, i32, i32, i32);
        let overlaps = |a: &Rect, b: &Rect| a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3;
        let (xs, ys) = chart.plotting_area().get_pixel_range();
        let area = chart.plotting_area().strip_coord_spec();
        let mut placed: Vec<Rect> = Vec::new();
        for (i, s) in self.series.iter().enumerate().filter(|(_, s)| s.panel == k) {
            let color = color_of(i, s);
            for (p, label) in s.points.iter().zip(&s.point_labels).filter(|(p, _)| self.shown(p)) {
                let (x, y) = chart.backend_coord(p);
                // A 12 px sans-serif label: about 7 px a character, 14 px high.
                let (w, h) = (px(7) * label.chars().count() as i32, px(14));
                let offsets = [(px(6), -px(4) - h), (px(6), px(4)), (-px(6) - w, -px(4) - h), (-px(6) - w, px(4))];
                let rect = |(dx, dy): (i32, i32)| (x + dx, y + dy, x + dx + w, y + dy + h);
                let inside = |r: &Rect| r.0 >= xs.start && r.2 <= xs.end && r.1 >= ys.start && r.3 <= ys.end;
                let chosen = offsets
                    .iter()
                    .map(|o| rect(*o))
                    .find(|r| inside(r) && !placed.iter().any(|q| overlaps(r, q)))
                    .or_else(|| offsets.iter().map(|o| rect(*o)).find(|r| inside(r)))
                    .unwrap_or_else(|| rect(offsets[0]));
                placed.push(chosen);
                area.draw(&Text::new(
                    label.clone(),
                    (chosen.0 - xs.start, chosen.1 - ys.start),
                    font(12).color(&color),
                ))
                .map_err(|e| e.to_string())?;
            }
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
        let line = |a: (i32, i32), b: (i32, i32), color: RGBColor| {
            PathElement::new(vec![(px(a.0), px(a.1)), (px(b.0), px(b.1))], color.stroke_width(px(2) as u32))
        };
        // A series continuing another (legend_hidden) has no entry.
        for (slot, (i, s)) in self.series.iter().enumerate().filter(|(_, s)| !s.legend_hidden).enumerate() {
            let color = color_of(i, s);
            let (x, y) = (84 + (slot % cols) as i32 * col_w, 10 + (slot / cols) as i32 * LEGEND_ROW_HEIGHT as i32);
            let mid = y + 6;
            let at = (px(x + 10), px(mid));
            match s.style {
                Style::Markers => area.draw(&Circle::new(at, px(4), color.filled())),
                Style::SmallMarkers => area.draw(&Circle::new(at, px(3), color.filled())),
                Style::Rings => area.draw(&Circle::new(at, px(6), BLACK.stroke_width(px(2) as u32))),
                Style::Squares => {
                    area.draw(&PathElement::new(square_path(x + 10, mid), color.stroke_width(px(2) as u32)))
                }
                Style::Triangles => area.draw(&TriangleMarker::new(at, px(5), color.filled())),
                Style::Dashed => area
                    .draw(&line((x, mid), (x + 8, mid), color))
                    .and_then(|()| area.draw(&line((x + 13, mid), (x + 21, mid), color))),
                Style::Line | Style::LineWithMarkers => area.draw(&line((x, mid), (x + 21, mid), color)),
                Style::Segments => area.draw(&line((x + 10, mid - 7), (x + 10, mid + 7), color)),
            }
            .map_err(|e| e.to_string())?;
            area.draw(&Text::new(legend_label(s), (px(x + 28), px(y)), font(13))).map_err(|e| e.to_string())?;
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

    /// A smooth curve's SVG coordinates carry tenths of a pixel (not whole
    /// pixels, which step when enlarged), the document shows at its
    /// displayed size, and a series without a name is refused.
    #[test]
    fn curves_are_drawn_to_a_tenth_of_a_pixel() {
        let points: Vec<(f64, f64)> = (0..400).map(|i| (i as f64 * 0.01, (i as f64 * 0.037).sin())).collect();
        let mut fig = Figure {
            name: "f".into(),
            x_label: "t (s)".into(),
            y_label: "a (g)".into(),
            series: vec![Series { label: "sine".into(), points, ..Default::default() }],
            ..Default::default()
        };
        let svg = fig.to_svg().unwrap();
        assert!(svg.starts_with("<svg width=\"760\" height=\""), "{}", &svg[..80]);
        assert!(svg.contains("viewBox=\"0 0 7600 "), "{}", &svg[..80]);
        let curve = svg.lines().find(|l| l.starts_with("<polyline") && l.contains("stroke-width=\"20\"")).unwrap();
        let coords: Vec<f64> = curve
            .split("points=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap()
            .split([' ', ','])
            .filter(|t| !t.is_empty())
            .map(|t| t.parse::<f64>().unwrap() / SCALE as f64)
            .collect();
        let fractional = coords.iter().filter(|c| c.fract().abs() > 1e-9).count();
        assert!(fractional > coords.len() / 2, "{fractional} of {} coordinates off whole pixels", coords.len());
        fig.series[0].label.clear();
        assert!(fig.to_svg().is_err());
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

    /// Log ticks cover the axis below its first whole power, and thin out
    /// over many decades.
    #[test]
    fn log_ticks_cover_the_axis() {
        let (bold, light) = log_ticks(0.045, 2.6);
        assert_eq!(bold, vec![0.05, 0.1, 0.2, 0.5, 1.0, 2.0]);
        assert!(light.contains(&0.06) && light.contains(&0.3) && !light.contains(&0.05), "{light:?}");
        let (bold, _) = log_ticks(0.011, 900.0);
        assert_eq!(bold, vec![0.1, 1.0, 10.0, 100.0]);
        // Within one decade without a 1, 2 or 5: every multiple.
        let (bold, _) = log_ticks(0.31, 0.45);
        assert_eq!(bold, vec![0.4]);
        assert_eq!(log_ticks(0.0, 1.0), (vec![], vec![]));
    }
}
