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
    /// A check that no section counts: each check is counted in exactly
    /// one section, so that the sections' counts add up to the totals.
    #[error(
        "check `{0}` belongs to no section of the report (no stage placed it in one, and no section's prefix claims it)"
    )]
    Unowned(String),
    /// Two figures or tables of one name: their data files would overwrite
    /// each other.
    #[error("two figures or tables are named `{0}` (each writes figures/{0}.csv): rename one")]
    DuplicateName(String),
    /// Two elements of index.html with one id (a section's anchor and a
    /// table's name, say): a link to it would reach the first only.
    #[error(
        "two elements of index.html have the id `{0}` (section anchors, figure and table names share them): rename one"
    )]
    DuplicateId(String),
}

/// A figure as the report refers to it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FigureRef {
    /// The figure as data.
    pub figure: Figure,
    /// What it shows and what the reader should see in it.
    pub caption: String,
    /// Shown folded under its caption (a detail of the figure before it,
    /// such as a zoom, which its interactive version also gives).
    #[serde(default)]
    pub folded: bool,
}

/// One section of the report: a table or figure of the paper, or one of ours.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Section {
    /// HTML anchor and the value of `Check::section` for its checks.
    pub anchor: String,
    /// Its heading.
    pub title: String,
    /// "reproduced", "partly reproduced", or "pending: ...".
    pub status: String,
    /// Plain-text paragraphs (escaped in HTML).
    pub paragraphs: Vec<String>,
    /// Its figures, in order.
    pub figures: Vec<FigureRef>,
    /// Its tables, in order.
    pub tables: Vec<Table>,
    /// Ledger ids that belong to this section start with one of these
    /// (a check the stages placed in another section stays there; of
    /// several prefixes the longest wins: `owners`).
    pub check_prefixes: Vec<String>,
    /// What the paper does not have (Part II of the report: readings
    /// scored, real measurements, model updating, uncertainty,
    /// performance); false for a section of the paper (Part I).
    #[serde(default)]
    pub beyond_paper: bool,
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
    /// The verdict in its reader's word (`Check::verdict_word`).
    verdict: &'static str,
    /// pass, fail, pending or context: what the filters and colours use.
    state: String,
    /// What the check tests (reproduction, self-check, reading, ...).
    kind: String,
    known_deviation: bool,
    reason: &'a str,
    section: String,
    code: String,
    /// Computed from an EMULATED recording: marked wherever the row shows.
    emulated: bool,
    /// The anchor of the one section that counts it.
    owner: String,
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
    beyond_paper: bool,
}

/// A table of more rows than this is folded under its caption (the page
/// stays short enough to read; a click opens it).
const FOLDED_ROWS: usize = 12;

/// A part of the report: the paper's sections (I) or ours (II).
#[derive(Serialize)]
struct PartView<'a> {
    anchor: &'static str,
    title: &'static str,
    intro: &'static str,
    sections: Vec<&'a SectionView<'a>>,
}

/// Failing checks that share a cause: the cause once, the ids under it.
#[derive(Serialize)]
struct FailureGroup<'a> {
    reason: &'a str,
    ids: Vec<&'a str>,
    known_deviation: bool,
    cause_not_found: bool,
}

/// A section's checks in words, each kind apart: reproductions pass or
/// fail, self-checks agree or differ, readings hold or fail.
fn counts(all: &[&Check]) -> String {
    use ledger::Kind;
    if all.is_empty() {
        return String::new();
    }
    let n = |k: Kind, v: Verdict| all.iter().filter(|c| c.kind == k && c.verdict == v).count();
    let known = all.iter().filter(|c| c.verdict == Verdict::Fail && c.known_deviation).count();
    let fails = all.iter().filter(|c| c.verdict == Verdict::Fail).count();
    let mut parts = Vec::new();
    // "3 pass, 1 fail", "2 self-checks agree, 1 differs", "1 self-check differs".
    let mut pair = |k: Kind, what: &str, yes: [&str; 2], no: [&str; 2]| {
        let (a, b) = (n(k, Verdict::Pass), n(k, Verdict::Fail));
        let noun = |m: usize| {
            if what.is_empty() { String::new() } else { format!(" {what}{}", if m == 1 { "" } else { "s" }) }
        };
        let verb = |m: usize, v: [&str; 2]| if m == 1 { v[0] } else { v[1] }.to_string();
        match (a, b) {
            (0, 0) => {}
            (a, 0) => parts.push(format!("{a}{} {}", noun(a), verb(a, yes))),
            (0, b) => parts.push(format!("{b}{} {}", noun(b), verb(b, no))),
            (a, b) => parts.push(format!("{a}{} {}, {b} {}", noun(a), verb(a, yes), verb(b, no))),
        }
    };
    pair(Kind::Reproduction, "", ["pass", "pass"], ["fail", "fail"]);
    pair(Kind::SelfCheck, "self-check", ["agrees", "agree"], ["differs", "differ"]);
    pair(Kind::Reading, "reading", ["holds", "hold"], ["fails", "fail"]);
    let inputs_off = n(Kind::Input, Verdict::Fail);
    if inputs_off > 0 {
        parts.push(format!("{inputs_off} inputs not as printed"));
    }
    if fails > 0 {
        let not_found = all.iter().filter(|c| c.verdict == Verdict::Fail && c.cause_not_found).count();
        let undocumented = fails - known - not_found;
        let doc: Vec<String> =
            [(known, "with a measured cause"), (not_found, "with the cause not found"), (undocumented, "undocumented")]
                .iter()
                .filter(|(m, _)| *m > 0)
                .map(|(m, w)| format!("{m} {w}"))
                .collect();
        parts.push(if known == fails {
            "each failure with its measured cause".to_string()
        } else {
            format!("failures: {}", doc.join(", "))
        });
    }
    for (v, word) in [(Verdict::Pending, "pending"), (Verdict::Context, "context")] {
        let k = all.iter().filter(|c| c.verdict == v).count();
        if k > 0 {
            parts.push(format!("{k} {word}"));
        }
    }
    let confirmed = n(Kind::Input, Verdict::Pass);
    let tested = parts.join(", ");
    match (tested.is_empty(), confirmed) {
        (true, _) => format!("{confirmed} inputs used as printed"),
        (false, 0) => tested,
        (false, c) => format!("{tested}; {c} inputs used as printed"),
    }
}

#[derive(Serialize)]
struct FigView<'a> {
    name: &'a str,
    caption: &'a str,
    folded: bool,
}

#[derive(Serialize)]
struct TableView<'a> {
    name: &'a str,
    caption: &'a str,
    header: &'a [String],
    rows: &'a [Vec<String>],
    total_rows: usize,
    /// Long: folded under its caption.
    folded: bool,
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
        verdict: c.verdict_word(),
        state: c.verdict.to_string(),
        kind: serde_json::to_value(c.kind).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default(),
        known_deviation: c.known_deviation,
        reason: &c.reason,
        section: c.section.clone().unwrap_or_default(),
        code: c.code.clone().unwrap_or_default(),
        emulated: c.on_emulated_data,
        owner: String::new(),
    }
}

/// The one section that counts each check (its index in `sections`): the
/// section the stage placed it in, when the report has it; else the
/// section with the longest prefix of its id (`Section::check_prefixes`),
/// the first of equals. None: no section claims it.
pub fn owners(sections: &[Section], checks: &[Check]) -> Vec<Option<usize>> {
    checks
        .iter()
        .map(|c| {
            if let Some(i) = c.section.as_deref().and_then(|a| sections.iter().position(|s| s.anchor == a)) {
                return Some(i);
            }
            let mut best: Option<(usize, usize)> = None;
            for (i, s) in sections.iter().enumerate() {
                for p in s.check_prefixes.iter().filter(|p| c.id.starts_with(p.as_str())) {
                    if best.is_none_or(|(_, len)| p.len() > len) {
                        best = Some((i, p.len()));
                    }
                }
            }
            best.map(|(i, _)| i)
        })
        .collect()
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
    let owner = owners(&input.sections, &input.checks);
    if let Some(i) = owner.iter().position(Option::is_none) {
        return Err(ReportError::Unowned(input.checks[i].id.clone()));
    }
    let owned = |k: usize| -> Vec<&Check> {
        input.checks.iter().zip(&owner).filter(|(_, o)| **o == Some(k)).map(|(c, _)| c).collect()
    };
    let sections: Vec<SectionView> =
        input.sections.iter().enumerate().map(|(k, s)| section_view(s, owned(k))).collect();
    let all: Vec<CheckRow> = input
        .checks
        .iter()
        .zip(&owner)
        .map(|(c, o)| CheckRow { owner: o.map(|k| input.sections[k].anchor.clone()).unwrap_or_default(), ..row(c) })
        .collect();
    let failing: Vec<CheckRow> = input.checks.iter().filter(|c| c.verdict == Verdict::Fail).map(row).collect();

    let mut ctx = tera::Context::new();
    ctx.insert("title", &input.title);
    ctx.insert("preamble", &input.preamble);
    ctx.insert("summary", &input.summary);
    let (part1, part2): (Vec<&SectionView>, Vec<&SectionView>) = sections.iter().partition(|s| !s.beyond_paper);
    let parts = [
        PartView {
            anchor: "part-1",
            title: "Part I — the paper, section by section",
            intro: "The paper's tables, figures and claims in its order: Section 3 (the frame, Table 1, Figs. 3-5), Section 4 (the bearing, Figs. 8-10), Section 5 (the building on bearings, Figs. 11-12) and Section 6 (Table 2). Every published number stands beside ours, with its tolerance and verdict.",
            sections: part1,
        },
        PartView {
            anchor: "part-2",
            title: "Part II — beyond the paper",
            intro: "What the paper does not have: our identification on real measurements, the frame updated to the identified frequencies, the readings of the paper's ambiguities scored jointly, Table 2 under the uncertainty of its inputs, and the performance of the tools.",
            sections: part2,
        },
    ];
    ctx.insert("sections", &sections);
    ctx.insert("parts", &parts);
    ctx.insert("outcome", &input.outcome.as_ref().map(|o| section_view(o, Vec::new())));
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
    if let Some(id) = duplicate_id(&html) {
        return Err(ReportError::DuplicateId(id));
    }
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

/// The first id that two elements of `html` share.
fn duplicate_id(html: &str) -> Option<String> {
    let mut seen = std::collections::BTreeSet::new();
    html.split(" id=\"")
        .skip(1)
        .filter_map(|rest| rest.split('"').next())
        .find(|id| !seen.insert(*id))
        .map(str::to_string)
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
    let mut seen = std::collections::BTreeSet::new();
    if let Some(f) = files.iter().find(|f| !seen.insert(f.path.as_str())) {
        let name = f.path.trim_start_matches("figures/").rsplit_once('.').map_or(f.path.as_str(), |(n, _)| n);
        return Err(ReportError::DuplicateName(name.to_string()));
    }
    Ok(files)
}

/// What the templates show of one section: its text, figures, the rows of
/// its tables that are shown, and the checks it counts (`owners`).
fn section_view<'a>(s: &'a Section, own: Vec<&'a Check>) -> SectionView<'a> {
    SectionView {
        beyond_paper: s.beyond_paper,
        anchor: &s.anchor,
        title: &s.title,
        status: &s.status,
        paragraphs: &s.paragraphs,
        figures: s
            .figures
            .iter()
            .map(|f| FigView { name: &f.figure.name, caption: &f.caption, folded: f.folded })
            .collect(),
        tables: s
            .tables
            .iter()
            .map(|t| TableView {
                name: &t.name,
                caption: &t.caption,
                header: &t.header,
                rows: if t.shown_rows == 0 { &t.rows } else { &t.rows[..t.shown_rows.min(t.rows.len())] },
                total_rows: t.rows.len(),
                folded: t.rows.len().min(if t.shown_rows == 0 { usize::MAX } else { t.shown_rows }) > FOLDED_ROWS,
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
        let reason = c.cause.as_deref().unwrap_or(&c.reason);
        match groups.iter_mut().find(|g| g.reason == reason) {
            Some(g) => g.ids.push(&c.id),
            None => groups.push(FailureGroup {
                reason,
                ids: vec![&c.id],
                known_deviation: c.known_deviation,
                cause_not_found: c.cause_not_found,
            }),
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

    fn check(id: &str, section: Option<&str>, role: ledger::Role, verdict: Verdict) -> Check {
        Check {
            id: id.into(),
            source: "s".into(),
            quantity: "q".into(),
            unit: "1".into(),
            role,
            published: 1.0,
            reproduced: Some(1.0),
            tolerance: "exact".into(),
            verdict,
            known_deviation: false,
            cause_not_found: false,
            cause: None,
            reason: "r".into(),
            section: section.map(Into::into),
            code: None,
            on_emulated_data: false,
            kind: if role == ledger::Role::Input { ledger::Kind::Input } else { ledger::Kind::Reproduction },
            basis: None,
        }
    }

    fn section(anchor: &str, prefixes: &[&str]) -> Section {
        Section {
            anchor: anchor.into(),
            beyond_paper: false,
            title: anchor.into(),
            status: "reproduced".into(),
            paragraphs: vec![],
            figures: vec![],
            tables: vec![],
            check_prefixes: prefixes.iter().map(|p| p.to_string()).collect(),
        }
    }

    /// Each check is counted by one section: the one the stage placed it
    /// in, else the longest prefix; the counts add up to the total, inputs
    /// apart; a check no section claims stops the report.
    #[test]
    fn each_check_is_counted_once() {
        use ledger::Role;
        let sections =
            [section("table2", &["claim/"]), section("fig03", &["claim/fig03"]), section("inputs", &["in/"])];
        let checks = vec![
            check("claim/fig03_mac", None, Role::Result, Verdict::Pass),
            check("claim/other", None, Role::Result, Verdict::Fail),
            check("claim/fig03_x", Some("table2"), Role::Result, Verdict::Pass),
            check("in/e", None, Role::Input, Verdict::Pass),
        ];
        assert_eq!(owners(&sections, &checks), vec![Some(1), Some(0), Some(0), Some(2)]);
        let owned = |k: usize| -> Vec<&Check> {
            checks.iter().zip(owners(&sections, &checks)).filter(|(_, o)| *o == Some(k)).map(|(c, _)| c).collect()
        };
        let total: usize = (0..sections.len()).map(|k| owned(k).len()).sum();
        assert_eq!(total, checks.len());
        assert_eq!(counts(&owned(0)), "1 pass, 1 fail, failures: 1 undocumented");
        assert_eq!(counts(&owned(2)), "1 inputs used as printed");
        let input = ReportInput {
            title: "t".into(),
            preamble: vec![],
            sections: sections.to_vec(),
            checks: vec![check("nowhere/x", None, Role::Result, Verdict::Pass)],
            summary: Summary::default(),
            outcome: None,
        };
        assert!(matches!(render(&input), Err(ReportError::Unowned(id)) if id == "nowhere/x"));
    }

    /// A table named like a figure would overwrite the figure's data file:
    /// the report refuses it, naming the name.
    #[test]
    fn two_outputs_of_one_name_are_refused() {
        let table = |name: &str| Table {
            name: name.into(),
            caption: "c".into(),
            header: vec!["a".into()],
            rows: vec![vec!["1".into()]],
            shown_rows: 0,
        };
        let mut s = section("s", &[]);
        s.tables = vec![table("x"), table("y")];
        let input = ReportInput {
            title: "t".into(),
            preamble: vec![],
            sections: vec![s.clone()],
            checks: vec![],
            summary: Summary::default(),
            outcome: None,
        };
        assert!(render(&input).is_ok());
        s.tables = vec![table("x"), table("x")];
        let input = ReportInput { sections: vec![s.clone()], ..input };
        assert!(matches!(render(&input), Err(ReportError::DuplicateName(n)) if n == "x"), "{:?}", render(&input).err());
        // A table named as its section's anchor: one id twice in index.html.
        s.tables = vec![table("s")];
        let input = ReportInput { sections: vec![s], ..input };
        assert!(matches!(render(&input), Err(ReportError::DuplicateId(n)) if n == "s"), "{:?}", render(&input).err());
    }
}
