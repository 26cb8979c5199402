//! Sobol indices of Table 2: how much of each group of cells' variance each
//! group of inputs explains, alone (first order) and with its interactions
//! (total), with bootstrap intervals. The rank regression of the
//! uncertainty section is free but assumes a monotone model; these are
//! model-free, at the price of a Saltelli design (`uncertainty::Saltelli`)
//! of N (groups + 2) whole Table 2s, the run that `propagate --sobol`
//! shards and `merge` joins back.

use report::{Figure, FigureRef, Section, Series, Style, Table};
use uncertainty::{Run, Saltelli, Set, Shard, SobolIndex};

use super::common::{ROW_TYPES, StageOutput, group_series};
use crate::Inputs;

const SECTION: &str = "sobol";

/// One group of Table 2's cells (a design and a row type) and its indices,
/// one per input group.
struct CellGroup {
    design: String,
    kind: &'static str,
    indices: Vec<SobolIndex>,
}

/// What the figure must say of estimates a total index cannot take: above 1
/// is the estimator's sampling error at `base` rows, not an effect.
fn beyond_one(cells: &[CellGroup], base: usize) -> String {
    let above: Vec<f64> = cells.iter().flat_map(|c| c.indices.iter().map(|i| i.total)).filter(|t| *t > 1.0).collect();
    match above.iter().copied().fold(f64::NAN, f64::max) {
        m if m.is_nan() => format!("At N = {base} base rows no estimate exceeds 1."),
        m => format!(
            "At N = {base} base rows, {} estimates exceed 1 (up to {m:.2}), which no total index can: that is the estimator's sampling error at this N, so read the intervals, not the points, and a point above 1 as \"most of the variance\"; a larger N is what the sharded workflow is for.",
            above.len()
        ),
    }
}

/// The Sobol indices of Table 2's groups of cells over the uncertainty
/// file's groups of inputs.
pub fn run(inputs: &Inputs) -> anyhow::Result<StageOutput> {
    let text = inputs.read_text(crate::UNCERTAINTY_FILE)?;
    let origin = inputs.shown(crate::UNCERTAINTY_FILE);
    let prop = inputs.propagation((&origin, &text));
    let report = |done: usize, total: usize| inputs.report_progress(done, total);
    let run = prop.run_sobol(Set::All, None, Shard::WHOLE, dynamics::Progress::to(&report))?;
    let design = run.sobol.clone().ok_or_else(|| anyhow::anyhow!("a Sobol run without its design"))?;
    let spec = prop.spec(Set::All)?;
    let groups = spec.groups();
    let cells = cell_groups(inputs, &run, &design);
    let section = Section {
        anchor: SECTION.into(),
        beyond_paper: true,
        title: "Sobol indices of Table 2".into(),
        status: format!(
            "{} groups of inputs, {} base rows, {} whole Table 2s",
            design.groups.len(),
            design.base,
            design.evaluations()
        ),
        paragraphs: paragraphs(&design, &groups, &cells, spec.sobol.as_ref().map(|s| s.reason.as_str())),
        figures: vec![FigureRef {
            folded: false,
            figure: figure(&design, &cells),
            caption: format!(
                "{} {}",
                "Total Sobol indices of each group of Table 2 cells (the geometric mean of a design's cells of one row type; one panel per row type, one marker per design) for each group of inputs, with their 95 % bootstrap intervals as bars. What to see: which inputs a cell group's spread comes from, interactions included; an interval that reaches 0 is an effect the design cannot tell from none at this N.",
                beyond_one(&cells, design.base)
            ),
        }],
        tables: vec![
            indices_table(&design, &cells, "sobol-total-indices", "total", |i| (i.total, i.total_ci)),
            indices_table(&design, &cells, "sobol-first-indices", "first-order", |i| (i.first, i.first_ci)),
            groups_table(&groups, &spec),
        ],
        check_prefixes: vec![],
    };
    Ok(StageOutput { bands: Vec::new(), sections: vec![section], reproduced: Vec::new() })
}

/// Each group of cells (design x row type) with its indices over every
/// evaluation of the design.
fn cell_groups(inputs: &Inputs, run: &Run, design: &Saltelli) -> Vec<CellGroup> {
    let n = run.cases.len();
    let mut out = Vec::new();
    for d in inputs.study().design.iter().map(|d| d.key.clone()) {
        for (kind, _) in ROW_TYPES {
            let values = group_series(run, &d, kind, n);
            let indices = design.indices(&values, 1000, u64::from(run.seed));
            out.push(CellGroup { design: d.clone(), kind, indices });
        }
    }
    out
}

fn fmt(v: f64) -> String {
    format!("{v:.2}")
}

/// Rows: the input groups; columns: the cell groups; each entry the index
/// and its interval.
fn indices_table(
    design: &Saltelli,
    cells: &[CellGroup],
    name: &str,
    order: &str,
    pick: fn(&SobolIndex) -> (f64, (f64, f64)),
) -> Table {
    let mut header = vec!["inputs".to_string()];
    header.extend(cells.iter().map(|c| format!("{} {}", c.design, c.kind)));
    let mut rows: Vec<Vec<String>> = design
        .groups
        .iter()
        .enumerate()
        .map(|(g, name)| {
            let mut r = vec![name.clone()];
            r.extend(cells.iter().map(|c| {
                let (v, (lo, hi)) = pick(&c.indices[g]);
                format!("{} ({} to {})", fmt(v), fmt(lo), fmt(hi))
            }));
            r
        })
        .collect();
    let mut sum = vec![format!("sum of the {order} indices")];
    sum.extend(cells.iter().map(|c| fmt(c.indices.iter().map(|i| pick(i).0).sum())));
    rows.push(sum);
    Table {
        name: name.into(),
        caption: format!(
            "The {order} Sobol index of each group of inputs (rows) for each group of Table 2 cells (columns: a design and a row type, the geometric mean of its cells), with its 95 % bootstrap interval (1,000 resamples of the {} base rows); the last row is the indices' sum ({})",
            design.base,
            if order == "total" {
                "over 1 when the inputs interact"
            } else {
                "under 1 by the share of the interactions"
            }
        ),
        header,
        rows,
        shown_rows: 0,
    }
}

/// Which parameters make each group.
fn groups_table(groups: &[(String, Vec<usize>)], spec: &uncertainty::Spec) -> Table {
    Table {
        name: "sobol-groups".into(),
        caption: "The groups of inputs (data/uncertainty.toml's `group`; a parameter without one is its own)".into(),
        header: vec!["group".into(), "parameters".into()],
        rows: groups
            .iter()
            .map(|(g, members)| {
                let names: Vec<&str> = members.iter().map(|m| spec.parameters[*m].name.as_str()).collect();
                vec![g.clone(), names.join(", ")]
            })
            .collect(),
        shown_rows: 0,
    }
}

/// The method, the cost and what the indices say, from the numbers.
fn paragraphs(
    design: &Saltelli,
    groups: &[(String, Vec<usize>)],
    cells: &[CellGroup],
    reason: Option<&str>,
) -> Vec<String> {
    let parameters: usize = groups.iter().map(|(_, m)| m.len()).sum();
    let mut p = vec![format!(
        "The {parameters} parameters of data/uncertainty.toml (the readings drawn among their alternatives too) in {} groups, a Saltelli design (Saltelli et al. 2010) of {} base rows: each row's Table 2 at the points A and B, and at A with each group's parameters taken from B, {} whole Table 2s in all, each rebuilding the frame from the perturbed files. The first-order index is Saltelli et al.'s estimator (2010, Table 2 (b)) on outputs centred on their mean, the total index Jansen's (1999); the intervals are the 2.5 and 97.5 % points of 1,000 bootstrap resamples of the rows (seeded). The columns of A and B are separate scrambled Sobol sequences (as the bands' samples), since the first bits of one joint sequence repeat across its dimensions and would give a binary reading the same value in A and B. `uncertainty::sensitivity` checks the estimators on the Ishigami function, whose indices are known. The same run on any study: `roller-isolation propagate --sobol --shard K/N`, then `merge --indices` (and the Snakefile's `design=sobol`).",
        design.groups.len(),
        design.base,
        design.evaluations()
    )];
    let dominant: Vec<String> = cells
        .iter()
        .map(|c| {
            let (g, i) = c
                .indices
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total.total_cmp(&b.1.total))
                .map(|(g, i)| (design.groups[g].as_str(), *i))
                .unwrap_or(("none", SobolIndex { first: 0.0, total: 0.0, first_ci: (0.0, 0.0), total_ci: (0.0, 0.0) }));
            format!("{} {}: {g} ({} of the variance, interactions included)", c.design, c.kind, fmt(i.total))
        })
        .collect();
    p.push(format!("The largest total index of each group of cells: {}.", dominant.join("; ")));
    let widths: Vec<f64> = cells.iter().flat_map(|c| c.indices.iter().map(|i| i.total_ci.1 - i.total_ci.0)).collect();
    let widest = widths.iter().fold(0.0f64, |a, w| a.max(*w));
    let mean = widths.iter().sum::<f64>() / widths.len().max(1) as f64;
    p.push(format!(
        "The 95 % intervals of the total indices are {} wide on average and {} at the widest: at this N an index tells a dominant group from a minor one, not two of similar size. A total index above 1, or a first-order one below 0, is the estimators' noise at this N (a binary reading, such as the u_b divisor, has a total index of 1 where it alone decides a cell).",
        fmt(mean),
        fmt(widest)
    ));
    if let Some(r) = reason {
        p.push(format!("Number of base rows: {r}"));
    }
    p
}

/// One panel per row type: for each input group (y, by name), each
/// design's total index (a marker) and its interval (a bar).
fn figure(design: &Saltelli, cells: &[CellGroup]) -> Figure {
    let shapes = [Style::Markers, Style::Squares, Style::Triangles];
    let designs: Vec<&str> = cells.iter().map(|c| c.design.as_str()).fold(Vec::new(), |mut v, d| {
        if !v.contains(&d) {
            v.push(d);
        }
        v
    });
    let mut series = Vec::new();
    for (ki, (kind, _)) in ROW_TYPES.iter().enumerate() {
        for (di, d) in designs.iter().enumerate() {
            let Some(c) = cells.iter().find(|c| c.design == *d && c.kind == *kind) else { continue };
            // Each design a little off its group's line, so the bars do not overlap.
            let y = |g: usize| g as f64 + 1.0 + 0.2 * (di as f64 - 1.0);
            series.push(Series {
                label: if ki == 0 { d.to_string() } else { format!("{d}, {kind}") },
                legend_hidden: ki > 0,
                style: shapes[di % 3],
                color: Some(di),
                panel: ki,
                points: c.indices.iter().enumerate().map(|(g, i)| (i.total, y(g))).collect(),
                ..Default::default()
            });
            series.push(Series {
                label: format!("{d}, {kind}, 95 % interval"),
                legend_hidden: true,
                style: Style::Segments,
                color: Some(di),
                panel: ki,
                points: c
                    .indices
                    .iter()
                    .enumerate()
                    .flat_map(|(g, i)| [(i.total_ci.0, y(g)), (i.total_ci.1, y(g))])
                    .collect(),
                ..Default::default()
            });
        }
    }
    Figure {
        name: "sobol-total".into(),
        title: "Total Sobol indices of the groups of Table 2 cells".into(),
        x_label: "total Sobol index (share of the variance, interactions included)".into(),
        y_label: "u_b".into(),
        panel_y_labels: vec!["accelerations".into(), "shears".into()],
        series,
        y_categories: design.groups.clone(),
        ..Default::default()
    }
}
