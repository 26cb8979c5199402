//! The report: figures (SVG via plotters, data as CSV), the HTML and
//! Markdown pages (tera templates) and `checks.json`.
//!
//! Only this crate knows plotters and tera.  It renders strings; the caller
//! writes them.

#![warn(missing_docs)]

pub mod figure;

use ledger::{Check, Summary, Verdict};
use serde::{Deserialize, Serialize};

pub use figure::{Figure, Origin, Series, Style, Table};

/// Why a file of the report could not be rendered.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// plotters could not draw a figure.
    #[error("figure `{figure}`: {message}")]
    Plot {
        /// The figure's name.
        figure: String,
        /// plotters' message.
        message: String,
    },
    /// A figure's or table's data could not be written as CSV.
    #[error("data file `{figure}`: {message}")]
    Csv {
        /// The figure's or table's name.
        figure: String,
        /// The CSV writer's message.
        message: String,
    },
    /// A page template failed (a bug of ours, with tera's message).
    #[error("template: {0}")]
    Template(String),
    /// JSON serialisation failed (checks.json, a figure's script).
    #[error("checks.json: {0}")]
    Json(String),
}

/// A figure as the report refers to it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FigureRef {
    /// The figure as data.
    pub figure: Figure,
    /// What it shows and what the reader should see in it.
    pub caption: String,
}

/// One section of the report: a table or figure of the paper, or one of ours.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Section {
    /// HTML anchor and the value of `Check::section` for its checks.
    pub anchor: String,
    /// Its heading.
    pub title: String,
    /// "reproduced", "partly reproduced", or "pending: issue #N ...".
    pub status: String,
    /// Plain-text paragraphs (escaped in HTML).
    pub paragraphs: Vec<String>,
    /// Its figures, in order.
    pub figures: Vec<FigureRef>,
    /// Its tables, in order.
    pub tables: Vec<Table>,
    /// Ledger ids that belong to this section start with one of these.
    pub check_prefixes: Vec<String>,
}

/// Everything the report shows.
#[derive(Debug, Clone)]
pub struct ReportInput {
    /// The report's title.
    pub title: String,
    /// Paragraphs before the summary.
    pub preamble: Vec<String>,
    /// The sections, in order.
    pub sections: Vec<Section>,
    /// Every check of the ledger.
    pub checks: Vec<Check>,
    /// Their counts.
    pub summary: Summary,
    /// The outcome on one screen, shown before everything else (its
    /// tables are views of the checks and claim none).
    pub outcome: Option<Section>,
}

/// A file to write, by its path relative to the project root.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputFile {
    /// Path relative to the project root (`figures/x.svg`).
    pub path: String,
    /// The file's text.
    pub contents: String,
}

#[derive(Serialize)]
struct CheckRow<'a> {
    id: &'a str,
    source: &'a str,
    quantity: &'a str,
    unit: &'a str,
    role: String,
    published: String,
    reproduced: String,
    tolerance: &'a str,
    verdict: &'static str,
    known_deviation: bool,
    reason: &'a str,
    section: String,
    code: String,
}

#[derive(Serialize)]
struct SectionView<'a> {
    anchor: &'a str,
    title: &'a str,
    status: &'a str,
    paragraphs: &'a [String],
    figures: Vec<FigView<'a>>,
    tables: Vec<TableView<'a>>,
    checks: Vec<CheckRow<'a>>,
    /// "3 pass, 1 fail (known deviation), 2 pending", or empty with no checks.
    counts: String,
}

/// Failing checks that share a cause: the cause once, the ids under it.
#[derive(Serialize)]
struct FailureGroup<'a> {
    reason: &'a str,
    ids: Vec<&'a str>,
    known_deviation: bool,
}

/// A section's checks in words.
fn counts(checks: &[&Check]) -> String {
    if checks.is_empty() {
        return String::new();
    }
    let n = |v: Verdict| checks.iter().filter(|c| c.verdict == v).count();
    let emulated = checks.iter().filter(|c| c.verdict == Verdict::Pass && c.on_emulated_data).count();
    let known = checks.iter().filter(|c| c.verdict == Verdict::Fail && c.known_deviation).count();
    let mut parts = vec![format!(
        "{} pass{}",
        n(Verdict::Pass),
        if emulated > 0 { format!(" ({emulated} on emulated data)") } else { String::new() }
    )];
    if n(Verdict::Fail) > 0 {
        parts.push(format!(
            "{} fail{}",
            n(Verdict::Fail),
            if known == n(Verdict::Fail) {
                if known == 1 { " (known deviation)".to_string() } else { " (known deviations)".to_string() }
            } else {
                format!(" ({known} known deviations)")
            }
        ));
    }
    if n(Verdict::Pending) > 0 {
        parts.push(format!("{} pending", n(Verdict::Pending)));
    }
    if n(Verdict::Context) > 0 {
        parts.push(format!("{} context", n(Verdict::Context)));
    }
    parts.join(", ")
}

#[derive(Serialize)]
struct FigView<'a> {
    name: &'a str,
    caption: &'a str,
}

#[derive(Serialize)]
struct TableView<'a> {
    name: &'a str,
    caption: &'a str,
    header: &'a [String],
    rows: &'a [Vec<String>],
    total_rows: usize,
}

/// A number as a sentence writes an input value: rounded to six significant
/// digits, trailing zeros dropped (25, 0.05, 7.58), so that a value taken
/// from a parameter file reads as it is printed there.
pub fn fmt_plain(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return format!("{v}");
    }
    let scale = 10f64.powi(5 - v.abs().log10().floor() as i32);
    format!("{}", (v * scale).round() / scale)
}

/// Formats a number with `sig` significant digits, without exponent for
/// ordinary magnitudes.
pub fn fmt_sig(v: f64, sig: usize) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".into();
    }
    let mag = v.abs().log10().floor() as i32;
    if !(-4..6).contains(&mag) {
        return format!("{:.*e}", sig.saturating_sub(1), v);
    }
    let decimals = (sig as i32 - 1 - mag).max(0) as usize;
    format!("{v:.decimals$}")
}

fn verdict_word(v: Verdict, known: bool) -> &'static str {
    match (v, known) {
        (Verdict::Pass, _) => "pass",
        (Verdict::Fail, true) => "fail (known deviation)",
        (Verdict::Fail, false) => "FAIL",
        (Verdict::Pending, _) => "pending",
        (Verdict::Context, _) => "context",
    }
}

fn row(c: &Check) -> CheckRow<'_> {
    CheckRow {
        id: &c.id,
        source: &c.source,
        quantity: &c.quantity,
        unit: &c.unit,
        role: format!("{:?}", c.role).to_lowercase(),
        published: fmt_published(c.published),
        reproduced: c.reproduced.map(|v| fmt_sig(v, 4)).unwrap_or_else(|| "—".into()),
        tolerance: &c.tolerance,
        verdict: verdict_word(c.verdict, c.known_deviation),
        known_deviation: c.known_deviation,
        reason: &c.reason,
        section: c.section.clone().unwrap_or_default(),
        code: c.code.clone().unwrap_or_default(),
    }
}

/// Published values as printed (shortest round-trip form).
fn fmt_published(v: f64) -> String {
    let s = format!("{v}");
    if s.len() > 10 { format!("{v:e}") } else { s }
}

const HTML: &str = include_str!("../templates/index.html.tera");
/// The HTML report's interactive figures (ours), and uPlot (MIT, vendored
/// unchanged from the npm registry; `vendor/uplot/README.md`), written
/// beside `index.html` so that the report works offline.
const STATIC_FILES: [(&str, &str); 4] = [
    ("report/interactive.js", include_str!("../templates/interactive.js")),
    ("report/uPlot.iife.min.js", include_str!("../vendor/uplot/uPlot.iife.min.js")),
    ("report/uPlot.min.css", include_str!("../vendor/uplot/uPlot.min.css")),
    ("report/uPlot.LICENSE", include_str!("../vendor/uplot/LICENSE")),
];
const MARKDOWN: &str = include_str!("../templates/REPORT.md.tera");

/// Renders every output file: figures (SVG + CSV), tables (CSV), the two
/// pages and `checks.json`.
pub fn render(input: &ReportInput) -> Result<Vec<OutputFile>, ReportError> {
    let mut files = data_files(input)?;
    let sections: Vec<SectionView> = input.sections.iter().map(|s| section_view(s, &input.checks)).collect();
    let all: Vec<CheckRow> = input.checks.iter().map(row).collect();
    let failing: Vec<CheckRow> = input.checks.iter().filter(|c| c.verdict == Verdict::Fail).map(row).collect();

    let mut ctx = tera::Context::new();
    ctx.insert("title", &input.title);
    ctx.insert("preamble", &input.preamble);
    ctx.insert("summary", &input.summary);
    ctx.insert("sections", &sections);
    ctx.insert("outcome", &input.outcome.as_ref().map(|o| section_view(o, &input.checks)));
    ctx.insert("checks", &all);
    ctx.insert("failing", &failing);
    ctx.insert("failure_groups", &failure_groups(&input.checks));

    let mut tera = tera::Tera::default();
    tera.register_filter("md", md_cell);
    tera.register_filter("md_html", md_html);
    tera.register_filter("md_text", md_text);
    tera.add_raw_templates([("index.html", HTML), ("REPORT.md", MARKDOWN)])
        .map_err(|e| ReportError::Template(format!("{e:?}")))?;
    tera.autoescape_on(vec!["index.html"]);
    let html = tera.render("index.html", &ctx).map_err(|e| ReportError::Template(format!("{e:?}")))?;
    let md = tera.render("REPORT.md", &ctx).map_err(|e| ReportError::Template(format!("{e:?}")))?;
    files.push(OutputFile { path: "report/index.html".into(), contents: html });
    for (path, contents) in STATIC_FILES {
        files.push(OutputFile { path: path.into(), contents: contents.into() });
    }
    files.push(OutputFile { path: "report/REPORT.md".into(), contents: md });
    let mut json = serde_json::to_string_pretty(&input.checks).map_err(|e| ReportError::Json(e.to_string()))?;
    json.push('\n');
    files.push(OutputFile { path: "report/checks.json".into(), contents: json });
    Ok(files)
}

/// Every figure's SVG, CSV and interactive data, and every table's CSV.
fn data_files(input: &ReportInput) -> Result<Vec<OutputFile>, ReportError> {
    let mut files = Vec::new();
    for s in &input.sections {
        for f in &s.figures {
            files.push(OutputFile { path: format!("figures/{}.svg", f.figure.name), contents: f.figure.to_svg()? });
            files.push(OutputFile { path: format!("figures/{}.csv", f.figure.name), contents: f.figure.to_csv()? });
            files.push(OutputFile { path: format!("figures/{}.js", f.figure.name), contents: f.figure.to_js()? });
        }
        for t in &s.tables {
            files.push(OutputFile { path: format!("figures/{}.csv", t.name), contents: t.to_csv()? });
        }
    }
    Ok(files)
}

/// What the templates show of one section: its text, figures, the rows of
/// its tables that are shown, and the checks whose ids it claims.
fn section_view<'a>(s: &'a Section, checks: &'a [Check]) -> SectionView<'a> {
    let own: Vec<&Check> =
        checks.iter().filter(|c| s.check_prefixes.iter().any(|p| c.id.starts_with(p.as_str()))).collect();
    SectionView {
        anchor: &s.anchor,
        title: &s.title,
        status: &s.status,
        paragraphs: &s.paragraphs,
        figures: s.figures.iter().map(|f| FigView { name: &f.figure.name, caption: &f.caption }).collect(),
        tables: s
            .tables
            .iter()
            .map(|t| TableView {
                name: &t.name,
                caption: &t.caption,
                header: &t.header,
                rows: if t.shown_rows == 0 { &t.rows } else { &t.rows[..t.shown_rows.min(t.rows.len())] },
                total_rows: t.rows.len(),
            })
            .collect(),
        checks: own.iter().map(|c| row(c)).collect(),
        counts: counts(&own),
    }
}

/// The failing checks grouped by their reason, in the order each reason
/// first fails.
fn failure_groups(checks: &[Check]) -> Vec<FailureGroup<'_>> {
    let mut groups: Vec<FailureGroup> = Vec::new();
    for c in checks.iter().filter(|c| c.verdict == Verdict::Fail) {
        let reason = c.reason.strip_prefix("known deviation: ").unwrap_or(&c.reason);
        match groups.iter_mut().find(|g| g.reason == reason) {
            Some(g) => g.ids.push(&c.id),
            None => groups.push(FailureGroup { reason, ids: vec![&c.id], known_deviation: c.known_deviation }),
        }
    }
    groups
}

/// Tera filter: makes a value safe inside a Markdown table cell.
fn md_cell(value: &tera::Value, _: &std::collections::HashMap<String, tera::Value>) -> tera::Result<tera::Value> {
    let s = text_of(value);
    Ok(tera::Value::String(s.replace('|', "\\|").replace('\n', " ")))
}

/// The text of a value, for a filter.
fn text_of(value: &tera::Value) -> String {
    match value {
        tera::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The report's text (paragraphs, captions, cells, reasons) is Markdown,
/// as REPORT.md shows it: the same text rendered to HTML (pulldown-cmark),
/// one paragraph without its `<p>`, so it can stand in a cell or a
/// caption. Raw HTML in the text is shown as text, never interpreted.
pub fn markdown_to_html(text: &str) -> String {
    use pulldown_cmark::{Event, Parser};
    let events = Parser::new(text).map(|e| match e {
        Event::Html(h) | Event::InlineHtml(h) => Event::Text(h),
        other => other,
    });
    let mut html = String::new();
    pulldown_cmark::html::push_html(&mut html, events);
    let trimmed = html.trim_end();
    match trimmed.strip_prefix("<p>").and_then(|t| t.strip_suffix("</p>")) {
        Some(inner) if !inner.contains("<p>") => inner.to_string(),
        _ => trimmed.to_string(),
    }
}

/// The report's Markdown text without its markup, for an attribute (an
/// image's alt text).
pub fn markdown_to_text(text: &str) -> String {
    use pulldown_cmark::{Event, Parser};
    let mut out = String::new();
    for e in Parser::new(text) {
        match e {
            Event::Text(t) | Event::Code(t) | Event::Html(t) | Event::InlineHtml(t) => out.push_str(&t),
            Event::SoftBreak | Event::HardBreak => out.push(' '),
            _ => {}
        }
    }
    out
}

/// Tera filter: Markdown to HTML (markdown_to_html); mark it `| safe`.
fn md_html(value: &tera::Value, _: &std::collections::HashMap<String, tera::Value>) -> tera::Result<tera::Value> {
    Ok(tera::Value::String(markdown_to_html(&text_of(value))))
}

/// Tera filter: Markdown to plain text (markdown_to_text).
fn md_text(value: &tera::Value, _: &std::collections::HashMap<String, tera::Value>) -> tera::Result<tera::Value> {
    Ok(tera::Value::String(markdown_to_text(&text_of(value))))
}

#[cfg(test)]
mod markdown_tests {
    use super::{markdown_to_html, markdown_to_text};

    #[test]
    fn code_spans_and_emphasis_render_and_html_stays_text() {
        assert_eq!(
            markdown_to_html("see `data/x.csv` and **this**"),
            "see <code>data/x.csv</code> and <strong>this</strong>"
        );
        assert_eq!(markdown_to_html("rho L <= 1 and <b>"), "rho L &lt;= 1 and &lt;b&gt;");
        assert_eq!(markdown_to_html("u_b and zeta_1"), "u_b and zeta_1");
        assert_eq!(markdown_to_text("the `ode` crate"), "the ode crate");
    }
}

#[cfg(test)]
mod plain_tests {
    use super::fmt_plain;

    #[test]
    fn input_values_read_as_printed() {
        assert_eq!(fmt_plain(1e3 * 0.025), "25");
        assert_eq!(fmt_plain(0.05), "0.05");
        assert_eq!(fmt_plain(7.58), "7.58");
        assert_eq!(fmt_plain(6.0), "6");
        assert_eq!(fmt_plain(0.0054), "0.0054");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits() {
        assert_eq!(fmt_sig(6.9134, 4), "6.913");
        assert_eq!(fmt_sig(20.6712, 4), "20.67");
        assert_eq!(fmt_sig(0.0059123, 3), "0.00591");
        assert_eq!(fmt_sig(1.974e-10, 3), "1.97e-10");
    }

    #[test]
    fn figure_renders_to_svg_and_csv() {
        let f = Figure {
            name: "t".into(),
            title: "T".into(),
            x_label: "x (m)".into(),
            y_label: "y (m)".into(),
            series: vec![Series {
                label: "a".into(),
                origin: Origin::Numerical,
                style: Style::LineWithMarkers,
                points: vec![(0.0, 1.0), (1.0, 2.0)],
                ..Default::default()
            }],
            ..Default::default()
        };
        let svg = f.to_svg().unwrap();
        assert!(svg.starts_with("<svg"));
        let csv = f.to_csv().unwrap();
        assert_eq!(csv.lines().count(), 3);
        assert!(csv.starts_with("series,origin,x (m),y (m)"));
    }
}
