//! The Markdown report must render on a repository web page: every image
//! and link is relative and points at a committed file, and every in-page
//! link at an anchor the page defines (an `<a id>` or a heading's slug as
//! GitHub makes it).  The HTML report is checked in a real browser by
//! tests/browser/check-report.mjs (run by .ci/run).

use std::collections::BTreeSet;
use std::path::Path;

/// GitHub's heading slug: lower case, punctuation dropped but '-' and '_',
/// spaces to '-'.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// Targets of `](...)` links and images.
fn targets(md: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = md;
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        if let Some(j) = rest.find(')') {
            out.push(rest[..j].to_string());
            rest = &rest[j..];
        }
    }
    out
}

#[test]
fn markdown_report_links_and_images_resolve() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let md_path = root.join("report/REPORT.md");
    let md = std::fs::read_to_string(&md_path).expect("report/REPORT.md exists (run `cargo xtask reproduce`)");
    let mut anchors: BTreeSet<String> =
        md.lines().filter_map(|l| l.strip_prefix('#')).map(|h| slug(h.trim_start_matches('#'))).collect();
    for part in md.split("<a id=\"").skip(1) {
        anchors.insert(part.split('"').next().unwrap().to_string());
    }
    let all = targets(&md);
    assert!(all.len() > 50, "only {} links found: the parser or the report changed", all.len());
    let mut broken = Vec::new();
    for t in &all {
        if let Some(a) = t.strip_prefix('#') {
            if !anchors.contains(a) {
                broken.push(format!("anchor {t}"));
            }
        } else if t.contains("://") || t.starts_with('/') {
            broken.push(format!("{t}: not a relative link"));
        } else if !md_path.parent().unwrap().join(t.split('#').next().unwrap()).exists() {
            broken.push(format!("{t}: no such file"));
        }
    }
    assert!(broken.is_empty(), "report/REPORT.md: {} broken link(s): {broken:?}", broken.len());
    let images = md.matches("![").count();
    assert!(images >= 10, "report/REPORT.md shows only {images} images");
}
