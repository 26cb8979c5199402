//! Every layout problem of a parameter file at once, each with its line:
//! the missing fields, the unknown ones and the values of the wrong type.
//!
//! A TOML parser stops at the first problem, which sends a user round the
//! loop once per mistake. Here each field of the user's file is judged on
//! its own, in the context of a complete file of the same layout (the
//! template `roller-isolation init` writes): the user's value put into the
//! template must still parse, and a field of the template that the user's
//! file lacks must be one the template parses without. Layout only: the
//! ranges and the fields' agreement with each other are checked after
//! parsing, by each file's own validation.

use serde::de::DeserializeOwned;
use toml::{Table, Value};

use crate::ParamError;

/// One step of a path into a TOML document.
#[derive(Debug, Clone, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

/// A path as a reader writes it: `frame.floor_masses.unit`, `record[1].name`.
fn shown(path: &[Step]) -> String {
    let mut s = String::new();
    for step in path {
        match step {
            Step::Key(k) if s.is_empty() => s.push_str(k),
            Step::Key(k) => {
                s.push('.');
                s.push_str(k);
            }
            Step::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Whether `table` deserialises as a `T`, and serde's message if not.
fn parses<T: DeserializeOwned>(table: &Table) -> Result<(), String> {
    Value::Table(table.clone()).try_into::<T>().map(|_| ()).map_err(|e| e.message().to_string())
}

/// The value at `path`, if there is one.
fn get<'a>(table: &'a Table, path: &[Step]) -> Option<&'a Value> {
    let (Step::Key(first), rest) = path.split_first()? else { return None };
    let mut v = table.get(first)?;
    for step in rest {
        v = match (step, v) {
            (Step::Key(k), Value::Table(t)) => t.get(k)?,
            (Step::Index(i), Value::Array(a)) => a.get(*i)?,
            _ => return None,
        };
    }
    Some(v)
}

/// `table` with `value` at `path` (None: the field removed), creating
/// tables on the way and, in an array of tables, copies of its first
/// element up to the index; None when the path cannot be made.
fn with(table: &Table, path: &[Step], value: Option<&Value>) -> Option<Table> {
    fn put(slot: &mut Value, rest: &[Step], value: Option<&Value>) -> Option<()> {
        let (step, rest) = rest.split_first()?;
        match (step, slot) {
            (Step::Key(k), Value::Table(t)) => {
                if rest.is_empty() {
                    match value {
                        Some(v) => {
                            t.insert(k.clone(), v.clone());
                        }
                        None => {
                            t.remove(k);
                        }
                    }
                    return Some(());
                }
                let next = t.entry(k.clone()).or_insert_with(|| match rest[0] {
                    Step::Key(_) => Value::Table(Table::new()),
                    Step::Index(_) => Value::Array(Vec::new()),
                });
                put(next, rest, value)
            }
            (Step::Index(i), Value::Array(a)) => {
                if *i > MAX_JUDGED {
                    return None;
                }
                while a.len() <= *i {
                    a.push(a.first()?.clone());
                }
                if rest.is_empty() {
                    match value {
                        Some(v) => a[*i] = v.clone(),
                        None => {
                            a.remove(*i);
                        }
                    }
                    return Some(());
                }
                put(&mut a[*i], rest, value)
            }
            _ => None,
        }
    }
    let mut root = Value::Table(table.clone());
    put(&mut root, path, value)?;
    match root {
        Value::Table(t) => Some(t),
        _ => None,
    }
}

/// The leaves of `table`: every value that is not a table, and the
/// elements of arrays of tables walked into, with their paths.
fn leaves(table: &Table) -> Vec<(Vec<Step>, Value)> {
    fn walk(v: &Value, path: &mut Vec<Step>, out: &mut Vec<(Vec<Step>, Value)>) {
        match v {
            Value::Table(t) => {
                for (k, v) in t {
                    path.push(Step::Key(k.clone()));
                    walk(v, path, out);
                    path.pop();
                }
            }
            Value::Array(a) if !a.is_empty() && a.iter().all(Value::is_table) => {
                for (i, v) in a.iter().enumerate() {
                    path.push(Step::Index(i));
                    walk(v, path, out);
                    path.pop();
                }
            }
            other => out.push((path.clone(), other.clone())),
        }
    }
    let mut out = Vec::new();
    let mut path = Vec::new();
    walk(&Value::Table(table.clone()), &mut path, &mut out);
    out
}

/// The fields of `table`, tables included, outermost first; an array of
/// tables is walked into through its first element (`[0]`).
fn fields(table: &Table) -> Vec<Vec<Step>> {
    fn walk(t: &Table, path: &mut Vec<Step>, out: &mut Vec<Vec<Step>>) {
        for (k, v) in t {
            path.push(Step::Key(k.clone()));
            out.push(path.clone());
            match v {
                Value::Table(inner) => walk(inner, path, out),
                Value::Array(a) => {
                    if let Some(Value::Table(first)) = a.first() {
                        path.push(Step::Index(0));
                        walk(first, path, out);
                        path.pop();
                    }
                }
                _ => {}
            }
            path.pop();
        }
    }
    let mut out = Vec::new();
    walk(table, &mut Vec::new(), &mut out);
    out
}

/// A template's path through arrays of tables (`[0]`), once for each
/// element the user's file has at each such array.
fn each_element(path: &[Step], user: &Table) -> Vec<Vec<Step>> {
    let mut out: Vec<Vec<Step>> = vec![Vec::new()];
    for step in path {
        let mut next = Vec::new();
        for p in out {
            match step {
                Step::Index(_) => {
                    let n = match get(user, &p) {
                        Some(Value::Array(a)) => a.len(),
                        _ => 1,
                    };
                    for i in 0..n.max(1) {
                        let mut q = p.clone();
                        q.push(Step::Index(i));
                        next.push(q);
                    }
                }
                key => {
                    let mut q = p.clone();
                    q.push(key.clone());
                    next.push(q);
                }
            }
        }
        out = next;
    }
    out
}

/// The 1-based line of the deepest part of `path` that `text` has (its
/// key, or the table holding it), 1 if none.
fn line_of(text: &str, path: &[Step]) -> usize {
    use toml::de::{DeTable, DeValue};
    let Ok(doc) = DeTable::parse(text) else { return 1 };
    let mut at = 0;
    let mut table: Option<&DeTable> = Some(doc.get_ref());
    let mut array: Option<&[toml::Spanned<DeValue>]> = None;
    for step in path {
        let next = match (step, table, array) {
            (Step::Key(k), Some(t), _) => t.iter().find(|(key, _)| key.get_ref() == k).map(|(key, v)| {
                at = key.span().start;
                v
            }),
            (Step::Index(i), _, Some(a)) => a.get(*i).inspect(|v| at = v.span().start),
            _ => None,
        };
        let Some(v) = next else { break };
        (table, array) = match v.get_ref() {
            DeValue::Table(t) => (Some(t), None),
            DeValue::Array(a) => (None, Some(a.as_ref())),
            _ => (None, None),
        };
    }
    text[..at.min(text.len())].matches('\n').count() + 1
}

/// At most this many of the user's fields are judged (a parameter file
/// has tens); the parser's own first error stands beyond.
const MAX_JUDGED: usize = 500;

/// Every layout problem of `text` as a `T`, judged against `template` (a
/// complete file of the layout, which parses as a `T`), in the file's
/// order: `line N: field: what is wrong`. Empty when `text` is not TOML
/// (the parser's own error says where) or when no field alone is wrong.
pub fn problems<T: DeserializeOwned>(text: &str, template: &str) -> Vec<String> {
    let (Ok(user), Ok(base)) = (toml::from_str::<Table>(text), toml::from_str::<Table>(template)) else {
        return Vec::new();
    };
    if parses::<T>(&base).is_err() {
        return Vec::new();
    }
    let mut found: Vec<(usize, String)> = Vec::new();
    // Each value of the user's, alone in the template; where the template
    // has no such table (an optional quantity it leaves out), the user's
    // whole table at the first step the template lacks.
    let mut judged: Vec<(Vec<Step>, Value)> = Vec::new();
    for (path, value) in leaves(&user) {
        // An element of an array of tables is judged against the
        // template's first.
        let as_template: Vec<Step> =
            path.iter().map(|s| if let Step::Index(_) = s { Step::Index(0) } else { s.clone() }).collect();
        let cut = (1..=path.len()).find(|k| get(&base, &as_template[..*k]).is_none()).unwrap_or(path.len());
        let (path, value) = if cut < path.len() {
            let prefix = path[..cut].to_vec();
            let whole = get(&user, &prefix).cloned().unwrap_or(value);
            (prefix, whole)
        } else {
            (path, value)
        };
        if !judged.iter().any(|(p, _)| *p == path) {
            judged.push((path, value));
        }
    }
    // A parameter file has tens of fields; a bound keeps a huge or hostile
    // file from costing more than a parser's pass would.
    judged.truncate(MAX_JUDGED);
    for (path, value) in judged {
        let Some(candidate) = with(&base, &path, Some(&value)) else {
            found.push((line_of(text, &path), format!("{}: not where this layout has it", shown(&path))));
            continue;
        };
        if let Err(message) = parses::<T>(&candidate) {
            found.push((line_of(text, &path), format!("{}: {message}", shown(&path))));
        }
    }
    // Each field of the template's that the user's file lacks, outermost
    // first (a missing table is named once, not with each of its fields).
    let mut missing: Vec<Vec<Step>> = Vec::new();
    for template_path in fields(&base) {
        // Required or not, judged once in the template.
        let Some(candidate) = with(&base, &template_path, None) else { continue };
        if parses::<T>(&candidate).is_ok() {
            continue;
        }
        for path in each_element(&template_path, &user) {
            if missing.iter().any(|m| path.starts_with(m)) || get(&user, &path).is_some() {
                continue;
            }
            // In an array of tables the user's file lacks altogether, the
            // array itself is what is missing.
            if path.iter().any(|s| matches!(s, Step::Index(_)))
                && get(&user, &path[..path.iter().position(|s| matches!(s, Step::Index(_))).unwrap_or(0)]).is_none()
            {
                continue;
            }
            found.push((line_of(text, &path[..path.len() - 1]), format!("{}: missing (required)", shown(&path))));
            missing.push(path);
        }
    }
    found.sort_by_key(|(line, _)| *line);
    found.into_iter().map(|(line, message)| format!("line {line}: {message}")).collect()
}

/// The error of a file that did not parse as a `T`: every layout problem
/// at once when the template finds them, else the parser's own message.
pub fn error<T: DeserializeOwned>(text: &str, origin: &str, template: &str, parser: toml::de::Error) -> ParamError {
    let problems = problems::<T>(text, template);
    if problems.is_empty() {
        ParamError::Toml { origin: origin.into(), message: parser.to_string() }
    } else {
        ParamError::Layout { origin: origin.into(), problems }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct File {
        a: A,
        b: Option<f64>,
        item: Vec<Item>,
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct A {
        x: f64,
        y: String,
        z: [u32; 2],
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Item {
        name: String,
    }

    const TEMPLATE: &str = "b = 1.0\n[a]\nx = 1.0\ny = \"s\"\nz = [1, 2]\n[[item]]\nname = \"n\"\n";

    #[test]
    fn every_problem_is_listed_with_its_line() {
        let text = "[a]\nx = \"one\"\nz = [1]\nw = 3\n[[item]]\nname = \"p\"\n[[item]]\nnome = \"q\"\n";
        let found = problems::<File>(text, TEMPLATE);
        assert_eq!(found.len(), 6, "{found:#?}");
        assert!(found[0].starts_with("line 1: a.y: missing"), "{found:#?}");
        assert!(found[1].starts_with("line 2: a.x: invalid type"), "{found:#?}");
        assert!(found[2].starts_with("line 3: a.z: invalid length 1"), "{found:#?}");
        assert!(found[3].starts_with("line 4: a.w: unknown field `w`"), "{found:#?}");
        // The second item lacks its name and has a misspelt one.
        assert!(found.iter().any(|f| f.starts_with("line 8: item[1].nome: unknown field")), "{found:#?}");
        assert!(found.iter().any(|f| f.contains("item[1].name: missing")), "{found:#?}");
        // b is optional: its absence is no problem.
        assert!(!found.iter().any(|f| f.contains(" b: ")), "{found:#?}");
    }

    #[test]
    fn a_missing_table_is_named_once_and_a_good_file_has_none() {
        let found = problems::<File>("b = 2.0\n[[item]]\nname = \"n\"\n", TEMPLATE);
        assert_eq!(found, vec!["line 1: a: missing (required)".to_string()]);
        assert!(problems::<File>(TEMPLATE, TEMPLATE).is_empty());
        // Not TOML: left to the parser's own message.
        assert!(problems::<File>("a = [", TEMPLATE).is_empty());
    }
}
