//! The paper's outcome on one screen, built from the evaluated checks: Table
//! 1 and Table 2 in the paper's layout (ours beside the published value,
//! marked where outside the tolerance), the paper's claims with their
//! verdicts, and what does not reproduce with the cause each check states.
//! It is a view of the checks: it adds none and counts none.

use ledger::{Check, Kind, Verdict};
use report::{Section, Table, fmt_sig};

/// The mark a cell carries: within tolerance, outside it (a documented
/// known deviation, or not), or not reproduced. A self-check never carries
/// the tick of a reproduction.
fn mark(c: &Check) -> &'static str {
    match (c.kind, c.verdict, c.known_deviation) {
        (Kind::SelfCheck, Verdict::Pass, _) => "(self-check)",
        (Kind::SelfCheck, Verdict::Fail, _) => "(self-check ✗)",
        (_, Verdict::Pass, _) => "✓",
        (_, Verdict::Fail, true) => "✗ (known deviation)",
        (_, Verdict::Fail, false) => "✗",
        (_, Verdict::Pending, _) => "… (pending)",
        (_, Verdict::Context, _) => "context",
    }
}

/// What a check is, in a few words for a link: its quantity before the
/// paper's quoted words.
fn label(c: &Check) -> &str {
    c.quantity.split(" ('").next().unwrap_or(&c.quantity)
}

/// A check as a link to its row, in words.
fn link(c: &Check) -> String {
    format!("[{}](#check-{})", label(c), c.id)
}

fn find<'a>(checks: &'a [Check], id: &str) -> Option<&'a Check> {
    checks.iter().find(|c| c.id == id)
}

/// Our value to `sig` significant digits (the paper's are printed as it
/// prints them).
fn ours(c: &Check, sig: usize) -> String {
    c.reproduced.map_or_else(|| "-".into(), |v| fmt_sig(v, sig))
}

/// "paper → ours ✓" for a check, with the spread when both have one.
fn cell(checks: &[Check], id: &str, sd: Option<&str>) -> String {
    let Some(c) = find(checks, id) else { return "-".into() };
    // The spread, paper's and ours, where the table prints one.
    let (sp, sr) = sd
        .and_then(|s| find(checks, s))
        .map(|s| {
            (format!(" ± {}", s.published), s.reproduced.map_or_else(String::new, |r| format!(" ± {}", fmt_sig(r, 2))))
        })
        .unwrap_or_default();
    format!("{}{sp} → {}{sr} {}", c.published, ours(c, 4), mark(c))
}

/// Table 1 as the paper lays it out: per mode, the experimental and
/// numerical frequencies and damping ratios, the paper's and ours.
fn table1(checks: &[Check]) -> Table {
    let rows = (1..=4)
        .map(|m| {
            let id = |q: &str| format!("table1/mode{m}/{q}");
            vec![
                m.to_string(),
                cell(checks, &id("f_exp"), Some(&id("f_exp_sd"))),
                cell(checks, &id("f_num"), None),
                cell(checks, &id("zeta_exp"), Some(&id("zeta_exp_sd"))),
                cell(checks, &id("zeta_num"), None),
            ]
        })
        .collect();
    Table {
        name: "outcome-table1".into(),
        caption: "Table 1, the paper's → ours. The numerical columns are reproductions: ✓ where the paper's value lies inside our band of the inputs' printed precision and stated scatter, ✗ outside. The experimental columns are self-checks, not reproductions: identified from EMULATED recordings built with the paper's values, they test our identification chain, not the paper".into(),
        header: ["mode", "f_exp (Hz), self-check", "f_num (Hz), reproduction", "zeta_exp (%), self-check", "zeta_num (%), reproduction"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        rows,
        shown_rows: 0,
    }
}

/// The rows of Table 2: (id suffix, response, level).
const TABLE2_ROWS: [(&str, &str, &str); 9] = [
    ("ub", "u_b", "0"),
    ("acc1", "acceleration", "1"),
    ("acc2", "acceleration", "2"),
    ("acc3", "acceleration", "3"),
    ("acc4", "acceleration", "4"),
    ("shear1", "shear Q", "1"),
    ("shear2", "shear Q", "2"),
    ("shear3", "shear Q", "3"),
    ("shear4", "shear Q", "4"),
];

/// Table 2's block of one design in the paper's layout: each cell ours
/// (paper's), marked where outside the tolerance.
fn table2(checks: &[Check], design: &str, title: &str) -> Table {
    let rows = TABLE2_ROWS
        .iter()
        .map(|(key, response, level)| {
            let mut row = vec![response.to_string(), level.to_string()];
            for eq in 1..=6 {
                row.push(find(checks, &format!("table2/{design}/eq{eq}/{key}")).map_or_else(
                    || "-".into(),
                    |c| {
                        let m = if c.verdict == Verdict::Pass { "" } else { " ✗" };
                        format!("{} ({}){m}", ours(c, 3), c.published)
                    },
                ));
            }
            row
        })
        .collect();
    let outside =
        checks.iter().filter(|c| c.id.starts_with(&format!("table2/{design}/")) && c.verdict != Verdict::Pass).count();
    let mut header = vec!["response".to_string(), "level".to_string()];
    header.extend((1..=6).map(|e| format!("eq. {e}")));
    Table {
        name: format!("outcome-table2-{design}"),
        caption: format!(
            "Table 2, {title}: ours (the paper's), isolated over fixed base; ✗ marks the {outside} of 54 cells outside tolerance"
        ),
        header,
        rows,
        shown_rows: 0,
    }
}

/// The paper's claims (its text and figures), each with its verdict: the
/// numbers it prints apart from the readings of its words.
fn claims(checks: &[Check]) -> Table {
    let what = |c: &Check| match c.kind {
        Kind::Reading => "reading of the words",
        Kind::SelfCheck => "self-check",
        _ => "printed number",
    };
    let mut rows: Vec<(u8, Vec<String>)> = checks
        .iter()
        .filter(|c| c.id.starts_with("claim/") || c.id.starts_with("text/study/reduction"))
        .map(|c| {
            let order = match c.kind {
                Kind::Reproduction => 0,
                Kind::Reading => 1,
                _ => 2,
            };
            (
                order,
                vec![
                    link(c),
                    what(c).to_string(),
                    c.published.to_string(),
                    ours(c, 4),
                    format!(
                        "{}{}",
                        c.verdict_word(),
                        if c.verdict == Verdict::Fail && c.kind != Kind::SelfCheck { " ✗" } else { "" }
                    ),
                ],
            )
        })
        .collect();
    rows.sort_by_key(|(o, _)| *o);
    Table {
        name: "outcome-claims".into(),
        caption: "The paper's claims: first the numbers it prints, then its words read as numbers (each reading and why in its check), then the self-checks on EMULATED data".into(),
        header: ["claim", "what it is", "paper", "ours", "verdict"].iter().map(|s| s.to_string()).collect(),
        rows: rows.into_iter().map(|(_, r)| r).collect(),
        shown_rows: 0,
    }
}

/// The first clause of a failing check's reason: its cause, as measured
/// (after a leading "measured in the ... section", which says where, not
/// what).
fn cause(c: &Check) -> String {
    let text = c.cause.as_deref().unwrap_or(&c.reason);
    if let Some(ruled_out) = text.strip_prefix("cause not found; ruled out: ") {
        let first = ruled_out.split([':', '(']).next().unwrap_or(ruled_out).trim();
        return format!("cause not found (ruled out: {first})");
    }
    let reason = text.trim_start_matches("known deviation: ");
    let reason = match reason.split_once(": ") {
        Some((head, rest)) if head.starts_with("measured in ") => rest,
        _ => reason,
    };
    let first = reason.split("; ").next().unwrap_or(reason);
    first.split(": ").next().unwrap_or(first).trim_end_matches('.').to_string()
}

/// What does not reproduce, in one short paragraph: the failing checks
/// counted by what they are, the headline numbers named as links.
fn not_reproduced(checks: &[Check]) -> String {
    let failing: Vec<&Check> = checks.iter().filter(|c| c.verdict == Verdict::Fail).collect();
    if failing.is_empty() {
        return "Every check of the paper's numbers passes.".into();
    }
    let cells = failing.iter().filter(|c| c.id.starts_with("table2/")).count();
    let t1 = failing.iter().filter(|c| c.id.starts_with("table1/")).count();
    let named = |keep: &dyn Fn(&Check) -> bool| -> Vec<String> {
        failing
            .iter()
            .filter(|c| keep(c))
            .map(|c| format!("{} ({} against {})", link(c), ours(c, 3), c.published))
            .collect()
    };
    let headline = named(&|c| c.id.starts_with("text/study/reduction"));
    let readings = named(&|c| c.kind == Kind::Reading);
    let selfchecks = failing.iter().filter(|c| c.kind == Kind::SelfCheck).count();
    let others = named(&|c| {
        c.kind == Kind::Reproduction
            && !["table1/", "table2/", "text/study/reduction"].iter().any(|p| c.id.starts_with(p))
    });
    let unexplained = failing.iter().filter(|c| !c.known_deviation).count();
    let not_found = failing.iter().filter(|c| c.cause_not_found).count();
    let mut parts =
        vec![format!("{cells} of Table 2's 162 cells and {t1} of Table 1's numerical values (marked ✗ below)")];
    if !headline.is_empty() {
        parts.push(format!("the headline reductions, in % ({})", headline.join(", ")));
    }
    if !others.is_empty() {
        parts.push(format!("other printed numbers ({})", others.join(", ")));
    }
    if !readings.is_empty() {
        parts.push(format!("readings of the paper's words ({})", readings.join(", ")));
    }
    if selfchecks > 0 {
        parts.push(format!("{selfchecks} self-checks on EMULATED data"));
    }
    format!(
        "What does not reproduce: {} of {} checks fail ({}): {}. The causes, each measured in its section, are the last table below.",
        failing.len(),
        checks.len(),
        if unexplained == 0 {
            "each with a measured cause".to_string()
        } else {
            format!(
                "{} with a measured cause, {not_found} with a cause we looked for and did not find",
                failing.len() - unexplained
            )
        },
        parts.join("; "),
    )
}

/// The causes of the failing checks, each with the checks it explains.
fn causes(checks: &[Check]) -> Table {
    let mut rows: Vec<Vec<String>> = Vec::new();
    for c in checks.iter().filter(|c| c.verdict == Verdict::Fail) {
        let why = match (c.known_deviation, c.cause_not_found) {
            (false, false) => format!("UNDOCUMENTED: {}", cause(c)),
            _ => cause(c),
        };
        let to = format!("[{}](#check-{})", c.id, c.id);
        match rows.iter_mut().find(|r| r[0] == why) {
            Some(r) => r[1] = format!("{}, {to}", r[1]),
            None => rows.push(vec![why, to]),
        }
    }
    Table {
        name: "outcome-causes".into(),
        caption: "Why the failing checks fail, as each check states it (the whole reason is in the check's row)".into(),
        header: vec!["cause".into(), "checks".into()],
        rows,
        shown_rows: 0,
    }
}

/// The outcome in one sentence: the paper's printed numbers by what they
/// test, and apart from them the readings of its words.
fn tally(checks: &[Check]) -> String {
    let printed: Vec<&Check> = checks.iter().filter(|c| c.is_printed_number()).collect();
    let words: Vec<&Check> = checks.iter().filter(|c| !c.is_printed_number()).collect();
    let n = |cs: &[&Check], k: Kind, v: Verdict| cs.iter().filter(|c| c.kind == k && c.verdict == v).count();
    let all = |cs: &[&Check], k: Kind| cs.iter().filter(|c| c.kind == k).count();
    let inputs_off = n(&printed, Kind::Input, Verdict::Fail);
    let pending = checks.iter().filter(|c| c.verdict == Verdict::Pending).count();
    let held = words.iter().filter(|c| c.verdict == Verdict::Pass).count();
    format!(
        "The paper prints {} numbers we hold ours against. {} are results we recompute from the inputs: {} reproduce, {} do not. {} are values our chain identifies from EMULATED recordings built with them: self-checks of our chain, not of the paper ({} agree, {} differ). {} are inputs, {}; {} are context that the paper's data cannot check.{} Apart from these, {} of the paper's qualitative claims are read as numbers (each reading and why in its check; {} of them on EMULATED data, so self-checks): {held} hold, {} do not.",
        printed.len(),
        all(&printed, Kind::Reproduction),
        n(&printed, Kind::Reproduction, Verdict::Pass),
        n(&printed, Kind::Reproduction, Verdict::Fail),
        all(&printed, Kind::SelfCheck),
        n(&printed, Kind::SelfCheck, Verdict::Pass),
        n(&printed, Kind::SelfCheck, Verdict::Fail),
        all(&printed, Kind::Input),
        if inputs_off == 0 {
            "each used as printed".to_string()
        } else {
            format!("{inputs_off} of them not used as printed")
        },
        all(&printed, Kind::Context),
        if pending == 0 { String::new() } else { format!(" {pending} are not computed yet.") },
        words.len(),
        all(&words, Kind::SelfCheck),
        words.len() - held,
    )
}

/// The result in two sentences, first on the page (at 390 px too): the
/// headline claims, then the printed results by verdict.
fn lead(checks: &[Check], reductions: &[&Check]) -> String {
    let hold = reductions.iter().filter(|c| c.verdict == Verdict::Pass).count();
    let fails: Vec<String> = reductions
        .iter()
        .filter(|c| c.verdict == Verdict::Fail)
        .map(|c| format!("{}: ours {} %, the paper's more than {} %", label(c), ours(c, 3), c.published))
        .collect();
    let n = |v: Verdict| checks.iter().filter(|c| c.kind == Kind::Reproduction && c.verdict == v).count();
    let failing: Vec<&Check> =
        checks.iter().filter(|c| c.kind == Kind::Reproduction && c.verdict == Verdict::Fail).collect();
    let measured = failing.iter().filter(|c| c.known_deviation).count();
    format!(
        "**In short.** Of the paper's {} headline reductions of the seismic response, {hold} hold in ours and {} do not{}. Of the {} printed results we recompute from its inputs, {} lie within the band of their inputs' printed precision and stated scatter; of the {} others, {measured} have a measured cause and {} a cause we looked for and did not find ([the causes](#outcome-causes)).",
        reductions.len(),
        fails.len(),
        if fails.is_empty() { String::new() } else { format!(" ({})", fails.join("; ")) },
        n(Verdict::Pass) + n(Verdict::Fail),
        n(Verdict::Pass),
        n(Verdict::Fail),
        failing.len() - measured,
    )
}

/// The outcome for a reviewer with ten minutes, in plain sentences and in
/// this order: what the paper claims, which claims hold and which do not
/// (with the measured causes), what the study's regime means, and what we
/// could not check. Every number is a check's or a section table's.
fn plain_outcome(checks: &[Check], sections: &[Section]) -> Vec<String> {
    let reductions: Vec<&Check> = checks.iter().filter(|c| c.id.starts_with("text/study/reduction")).collect();
    let claim = |c: &Check| format!("{} greater than {} %", label(c), c.published);
    let mut out = vec![
        lead(checks, &reductions),
        format!(
            "**What the paper claims.** Roller bearings under its 4-storey laboratory frame reduce the response to six earthquake inputs against the fixed base: {}; and its numerical model matches its laboratory tests (Table 1, Figs. 3-12).",
            reductions.iter().map(|c| claim(c)).collect::<Vec<_>>().join("; ")
        ),
    ];
    let (hold, fail): (Vec<&&Check>, Vec<&&Check>) = reductions.iter().partition(|c| c.verdict == Verdict::Pass);
    let said = |cs: &[&&Check]| cs.iter().map(|c| format!("{} ({} %)", link(c), ours(c, 3))).collect::<Vec<_>>();
    let causes: Vec<String> = fail.iter().map(|c| format!("{}: {}", label(c), cause(c))).collect();
    out.push(format!(
        "**Which hold.** Of the four headline reductions, {} hold in ours{}{}. {}",
        hold.len(),
        if hold.is_empty() { String::new() } else { format!(" ({})", said(&hold).join(", ")) },
        if fail.is_empty() {
            String::new()
        } else {
            format!(" and {} do not ({})", fail.len(), said(&fail).join(", "))
        },
        if causes.is_empty() { String::new() } else { format!("Why, as measured: {}.", causes.join("; ")) }
    ));
    if let Some(t) = sections.iter().flat_map(|s| &s.tables).find(|t| t.name == crate::stages::table2::CAPACITY_TABLE) {
        let ratio = |r: &Vec<String>| r.get(3).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
        let beyond = t.rows.iter().filter(|r| ratio(r) > 1.0).count();
        if let Some(worst) = t.rows.iter().max_by(|a, b| ratio(a).total_cmp(&ratio(b))) {
            out.push(format!(
                "**The study's regime.** In {beyond} of the {} isolated runs the base moves farther than the bearing's capacity ([the base displacements against the capacity](#{})), up to {} mm ({} times the capacity; design {}, earthquake {}). The model has no stops, so those cells describe bearings with more travel than the laboratory's: the paper's study as printed, at the records' full scale.",
                t.rows.len(),
                t.name,
                worst[2],
                worst[3],
                worst[0],
                worst[1],
            ));
        }
    }
    let selfchecks = checks.iter().filter(|c| c.kind == Kind::SelfCheck).count();
    out.push(format!(
        "**What we could not check.** The laboratory's recordings are not public. The experimental columns of Table 1 and the measured curves of Figs. 3-12 are compared with EMULATED recordings built from the paper's own values: these {selfchecks} self-checks test our identification chain and our models, not the paper's experiments. Real public tests (Part II) show that the chain works on measured data."
    ));
    out
}

/// The outcome section, first in the report: its tables are views of
/// `checks`, so the section claims no check (the counts stay with the
/// sections that compute them).
pub fn section(checks: &[Check], sections: &[Section]) -> Section {
    let mut tables: Vec<Table> = conclusions(sections).into_iter().collect();
    tables.extend([
        table1(checks),
        table2(checks, "theta5", "theta = 5 deg"),
        table2(checks, "theta2", "theta = 2 deg"),
        table2(checks, "theta2_fds", "theta = 2 deg with the energy-dissipation device"),
        claims(checks),
        causes(checks),
    ]);
    Section {
        anchor: "outcome".into(),
        beyond_paper: false,
        title: "The paper's outcome, ours beside it".into(),
        status: "a view of the checks below".into(),
        paragraphs: {
            let mut p = plain_outcome(checks, sections);
            p.extend([tally(checks), not_reproduced(checks)]);
            p
        },
        figures: Vec::new(),
        tables,
        check_prefixes: Vec::new(),
    }
}

/// The paper's conclusions under its integrator and solved exactly, as the
/// Table 2 section states them (its table `table2-conclusions-by-integrator`),
/// first on the screen.
fn conclusions(sections: &[Section]) -> Option<Table> {
    let t = sections.iter().flat_map(|s| &s.tables).find(|t| t.name == "table2-conclusions-by-integrator")?;
    Some(Table { name: "outcome-conclusions".into(), ..t.clone() })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(id: &str, published: f64, ours: f64, verdict: Verdict) -> Check {
        Check {
            id: id.into(),
            source: "Table 2".into(),
            quantity: format!("the quantity of {id}"),
            unit: "1".into(),
            role: ledger::Role::Result,
            published,
            reproduced: Some(ours),
            tolerance: "±0.005".into(),
            verdict,
            known_deviation: verdict == Verdict::Fail,
            cause_not_found: false,
            cause: (verdict == Verdict::Fail).then(|| "a measured cause; and more".into()),
            kind: Kind::Reproduction,
            basis: Some(ledger::Basis::PropagatedBand),
            reason: "known deviation: a measured cause; and more".into(),
            section: None,
            code: None,
            on_emulated_data: false,
        }
    }

    #[test]
    fn cells_stand_in_the_papers_layout_and_failures_are_marked() {
        let checks = vec![
            check("table2/theta5/eq1/ub", 1.91, 1.8253, Verdict::Pass),
            check("table2/theta5/eq5/acc1", 0.48, 0.733, Verdict::Fail),
            Check {
                kind: Kind::SelfCheck,
                on_emulated_data: true,
                ..check("table1/mode1/f_exp", 6.82, 6.8225, Verdict::Pass)
            },
            Check {
                kind: Kind::SelfCheck,
                on_emulated_data: true,
                ..check("table1/mode1/f_exp_sd", 0.02, 0.0178, Verdict::Pass)
            },
            check("table1/mode1/f_num", 6.82, 6.81, Verdict::Pass),
        ];
        let s = section(&checks, &[]);
        assert!(s.check_prefixes.is_empty(), "the outcome claims no check");
        let t2 = &s.tables[1];
        assert_eq!(t2.rows[0][2], "1.83 (1.91)", "u_b, earthquake 1: ours (the paper's, as printed)");
        assert_eq!(t2.rows[1][6], "0.733 (0.48) ✗", "acceleration 1, earthquake 5: outside, marked");
        assert!(t2.caption.contains("the 1 of 54 cells"), "{}", t2.caption);
        assert_eq!(s.tables[0].rows[0][1], "6.82 ± 0.02 → 6.822 ± 0.018 (self-check)", "a self-check carries no tick");
        assert_eq!(s.tables[0].rows[0][2], "6.82 → 6.810 ✓", "a reproduction does");
        let failing = s.paragraphs.iter().find(|p| p.starts_with("What does not reproduce")).unwrap();
        assert!(failing.contains("1 of Table 2's 162 cells"), "{failing}");
        assert!(!failing.contains(" table2/"), "check ids stand in links, not in sentences: {failing}");
        let causes = s.tables.last().unwrap();
        assert_eq!(causes.rows, [["a measured cause", "[table2/theta5/eq5/acc1](#check-table2/theta5/eq5/acc1)"]]);
        let tally = s.paragraphs.iter().find(|p| p.starts_with("The paper prints")).unwrap();
        assert!(tally.contains("2 are values our chain identifies from EMULATED"), "{tally}");
        let mut where_first = check("claim/fig12_correlation", 0.8, 0.3, Verdict::Fail);
        where_first.cause = None;
        where_first.reason = "known deviation: measured in the Fig. 12 section: the runs part after 10 s; more".into();
        assert_eq!(cause(&where_first), "the runs part after 10 s");
    }
}
