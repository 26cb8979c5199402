//! The committed verdicts say what each check is: none is left pending (a
//! pending check is work not done), and every number that nothing can
//! check (a context number) says why, in its own words.

use std::path::Path;

#[test]
fn no_check_is_pending_and_every_context_number_says_why() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("report/checks.json");
    let checks: Vec<serde_json::Value> = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert!(checks.len() > 200, "{} checks", checks.len());
    let verdict = |c: &serde_json::Value| c["verdict"].as_str().unwrap().to_string();
    let pending: Vec<&str> =
        checks.iter().filter(|c| verdict(c) == "pending").map(|c| c["id"].as_str().unwrap()).collect();
    assert!(pending.is_empty(), "pending: {pending:?}");
    let mut reasons = std::collections::BTreeSet::new();
    for c in checks.iter().filter(|c| verdict(c) == "context") {
        let reason = c["reason"].as_str().unwrap();
        assert!(reason.len() > 20, "{}: the reason `{reason}` says too little", c["id"]);
        assert!(!reason.contains("no input of ours determines this number"), "{}: a generic reason", c["id"]);
        reasons.insert(reason.to_string());
    }
    assert!(reasons.len() >= 8, "context reasons are the numbers' own, not one sentence for all: {reasons:?}");
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn ledger() -> ledger::Ledger {
    let path = root().join("data/published.toml");
    ledger::Ledger::parse(&std::fs::read_to_string(&path).unwrap(), "data/published.toml").unwrap()
}

/// Words that point into the project's tracker or at a goal rather than
/// at a fact: none may stand where a reader looks.
fn tracker_word(text: &str) -> Option<&'static str> {
    let lower = text.to_lowercase();
    ["issue #", "issue:", "issue ", "target:", "target for", " target"].into_iter().find(|w| lower.contains(w))
}

/// Every tolerance rests on a basis a reviewer can check (the ledger's
/// parser refuses one without), and no reason, cause, note or source names
/// an issue or a target.
#[test]
fn every_reason_is_a_checkable_fact_and_names_no_issue() {
    let l = ledger();
    for e in &l.entries {
        let t = e.tolerance.as_ref();
        let texts = [
            t.map(|t| t.reason.as_str()),
            e.known_deviation.as_deref(),
            e.cause_not_found.as_deref(),
            e.note.as_deref(),
            Some(e.source.as_str()),
            Some(e.quantity.as_str()),
        ];
        for text in texts.into_iter().flatten() {
            assert_eq!(tracker_word(text), None, "{}: `{text}`", e.id);
        }
        if let Some(t) = t {
            // A band is judged against the band a stage hands in; every
            // other basis names its bound.
            let bounds = t.abs.is_some() || t.rel.is_some() || t.log.is_some();
            assert!(bounds || t.basis == ledger::Basis::PropagatedBand, "{}", e.id);
        }
    }
    // Every cell of Table 2 and every numerical value of Table 1 is judged
    // by the band of its inputs' printed precision and stated scatter.
    for e in l.entries.iter().filter(|e| e.id.starts_with("table2/") || e.id.contains("_num")) {
        assert_eq!(e.tolerance.as_ref().map(|t| t.basis), Some(ledger::Basis::PropagatedBand), "{}", e.id);
    }
}

/// No generated file a reader opens names the tracker.
#[test]
fn no_reader_visible_text_names_the_tracker() {
    let mut files =
        vec![root().join("report/index.html"), root().join("report/REPORT.md"), root().join("report/checks.json")];
    for dir in ["figures", "data", "data/lab"] {
        for entry in std::fs::read_dir(root().join(dir)).unwrap() {
            let p = entry.unwrap().path();
            if matches!(p.extension().and_then(|e| e.to_str()), Some("svg" | "csv" | "toml" | "js")) {
                files.push(p);
            }
        }
    }
    assert!(files.len() > 50, "{} files", files.len());
    for p in files {
        let text = std::fs::read_to_string(&p).unwrap();
        let lower = text.to_lowercase();
        for w in ["issue #", "issue:"] {
            if let Some(at) = lower.find(w) {
                let around = &text[at.saturating_sub(80)..(at + 40).min(text.len())];
                panic!("{}: `{w}` in `{around}`", p.display());
            }
        }
    }
}

/// A failure documented as "cause not found" that says the integrator is
/// ruled out is: no integrator reading of the Table 2 section's
/// convergence table comes within the printed rounding of the paper's cell.
#[test]
fn an_integrator_ruled_out_is_ruled_out_by_the_convergence_table() {
    let l = ledger();
    let mut reader = csv::Reader::from_path(root().join("figures/table2-integrator-convergence.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    let columns: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| h.starts_with("ode23tb") || *h == "exact" || h.starts_with("chosen, "))
        .map(|(i, _)| i)
        .collect();
    assert!(columns.len() >= 6, "{header:?}");
    let rows: std::collections::BTreeMap<String, Vec<f64>> = reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            (format!("table2/{}", &r[0]), columns.iter().map(|&i| r[i].parse::<f64>().unwrap()).collect())
        })
        .collect();
    let mut checked = 0;
    for e in l.entries.iter().filter(|e| e.cause_not_found.as_deref().is_some_and(|c| c.contains("integrator"))) {
        let Some(values) = rows.get(&e.id) else { continue };
        for v in values {
            assert!(
                (v - e.published).abs() > 0.005,
                "{}: an integrator reading gives {v}, within 0.005 of {}",
                e.id,
                e.published
            );
        }
        checked += 1;
    }
    assert!(checked >= 20, "{checked} cells");
}

/// A value computed from EMULATED data is a self-check everywhere: its
/// kind, its word, and the first screen's Table 1, where it never carries
/// the tick of a reproduction; and the count of the paper's numbers leaves
/// out the readings of its words.
#[test]
fn self_checks_stand_apart_from_reproductions() {
    let path = root().join("report/checks.json");
    let checks: Vec<serde_json::Value> = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let mut readings = 0;
    for c in &checks {
        let emulated = c["on_emulated_data"].as_bool().unwrap_or(false);
        assert_eq!(c["kind"] == "self-check", emulated, "{}", c["id"]);
        readings += usize::from(c["basis"] == "word-reading");
    }
    let md = std::fs::read_to_string(root().join("report/REPORT.md")).unwrap();
    let outcome = &md[md.find("## The paper's outcome").unwrap()..md.find("## Summary").unwrap()];
    let printed = format!("The paper prints {} numbers", checks.len() - readings);
    assert!(outcome.contains(&printed), "`{printed}` not in the outcome");
    let table1: Vec<&str> =
        outcome.lines().filter(|l| l.starts_with("| 1 |") || l.starts_with("| 2 |")).take(2).collect();
    assert_eq!(table1.len(), 2);
    for row in table1 {
        let cells: Vec<&str> = row.split(" | ").collect();
        for exp in [cells[1], cells[3]] {
            assert!(exp.contains("(self-check") && !exp.contains('✓'), "an experimental cell: `{exp}`");
        }
    }
}
