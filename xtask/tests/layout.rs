//! The layout ARCHITECTURE.md states: no import cycle among the files of
//! xtask or of the pipeline crate, and no stage that reaches a file except
//! through its inputs' `Source`.
//! A file's module uses another's when it names it through `crate::`,
//! `super::` or `self::` (alone or in a `use ...::{...}` group), or, in a
//! parent module, through a child's name (`table1_identification::run` in `stages.rs`).

mod common;

use std::collections::{BTreeMap, BTreeSet};

use common::root;

type Graph = BTreeMap<String, BTreeSet<String>>;

/// Module paths (`stages::table2`, `crate` for main.rs) and their sources.
fn modules(dir: &std::path::Path) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix(dir).unwrap().with_extension("");
                let mut name = rel.to_string_lossy().replace('/', "::");
                name = name.trim_end_matches("::mod").to_string();
                if name == "main" || name == "lib" {
                    name = "crate".into();
                }
                // A file's unit tests (`#[cfg(test)] mod tests`, at its end)
                // are a module of their own, whose `super` is the file.
                let text = std::fs::read_to_string(&p).unwrap();
                let code = text.split("#[cfg(test)]\nmod tests").next().unwrap_or(&text).to_string();
                out.insert(name, code);
            }
        }
    }
    out
}

/// The module a path like `super::common::X` (written in `from`) lands in:
/// the longest prefix of it that is a module.
fn resolve(from: &str, path: &[&str], names: &BTreeSet<String>) -> Option<String> {
    let mut base: Vec<&str> = if from == "crate" { Vec::new() } else { from.split("::").collect() };
    let rest = match path.first() {
        Some(&"crate") => {
            base.clear();
            &path[1..]
        }
        Some(&"self") => &path[1..],
        Some(&"super") => {
            let supers = path.iter().take_while(|p| **p == "super").count();
            base.truncate(base.len().saturating_sub(supers));
            &path[supers..]
        }
        _ => return None,
    };
    for k in (1..=rest.len()).rev() {
        let cand = base.iter().chain(&rest[..k]).copied().collect::<Vec<_>>().join("::");
        if names.contains(&cand) {
            return Some(cand);
        }
    }
    let own = base.join("::");
    if own.is_empty() { Some("crate".into()) } else { names.contains(&own).then_some(own) }
}

fn is_ident(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

fn graph(mods: &BTreeMap<String, String>) -> Graph {
    let names: BTreeSet<String> = mods.keys().cloned().collect();
    let mut g = Graph::new();
    for (m, src) in mods {
        let edges = g.entry(m.clone()).or_default();
        let b = src.as_bytes();
        // Paths such as crate::a::b, super::x, and use groups crate::a::{b, c}.
        let mut i = 0;
        while i < b.len() {
            let at_path = ["crate::", "super::", "self::"].iter().any(|p| b[i..].starts_with(p.as_bytes()));
            if at_path && (i == 0 || !(is_ident(b[i - 1]) || b[i - 1] == b':')) {
                let mut j = i;
                while j < b.len() && (is_ident(b[j]) || b[j] == b':') {
                    j += 1;
                }
                let parts: Vec<&str> = src[i..j].split("::").filter(|s| !s.is_empty()).collect();
                let mut targets = vec![resolve(m, &parts, &names)];
                if j < b.len() && b[j] == b'{' {
                    let end = src[j..].find('}').map_or(b.len(), |k| j + k);
                    for item in src[j + 1..end].split(',').filter_map(|s| s.split_whitespace().next()) {
                        let mut p = parts.clone();
                        p.extend(item.split("::"));
                        targets.push(resolve(m, &p, &names));
                    }
                }
                edges.extend(targets.into_iter().flatten().filter(|t| t != m));
                i = j;
            } else {
                i += 1;
            }
        }
        // A parent naming a child relatively: `table1_identification::run`.
        let prefix = if m == "crate" { String::new() } else { format!("{m}::") };
        for child in
            names.iter().filter(|c| c.starts_with(&prefix) && c.matches("::").count() == prefix.matches("::").count())
        {
            let pat = format!("{}::", child.rsplit("::").next().unwrap());
            let named = src.match_indices(&pat).any(|(k, _)| k == 0 || !(is_ident(b[k - 1]) || b[k - 1] == b':'));
            if named && child != m {
                edges.insert(child.clone());
            }
        }
    }
    for e in g.values_mut() {
        e.remove("crate");
    }
    g.remove("crate");
    g
}

/// One cycle of the graph, if there is one.
fn cycle(g: &Graph) -> Option<Vec<String>> {
    fn visit(v: &str, g: &Graph, state: &mut BTreeMap<String, u8>, path: &mut Vec<String>) -> Option<Vec<String>> {
        state.insert(v.into(), 1);
        path.push(v.into());
        for w in g.get(v).into_iter().flatten() {
            match state.get(w.as_str()) {
                Some(1) => {
                    let start = path.iter().position(|p| p == w).unwrap();
                    let mut c = path[start..].to_vec();
                    c.push(w.clone());
                    return Some(c);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(w, g, state, path) {
                        return Some(c);
                    }
                }
            }
        }
        path.pop();
        state.insert(v.into(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for v in g.keys() {
        if !state.contains_key(v.as_str())
            && let Some(c) = visit(v, g, &mut state, &mut Vec::new())
        {
            return Some(c);
        }
    }
    None
}

#[test]
fn no_import_cycle_among_xtask_files() {
    let g = graph(&modules(&root().join("xtask/src")));
    assert!(g.len() > 6, "the module walk found too few modules: {:?}", g.keys());
    assert!(g["reproduce"].contains("cache"), "the edge finder misses `crate::cache`: {:?}", g["reproduce"]);
    if let Some(c) = cycle(&g) {
        panic!("import cycle: {}", c.join(" -> "));
    }
}

#[test]
fn no_import_cycle_among_the_pipeline_files() {
    let g = graph(&modules(&root().join("crates/pipeline/src")));
    assert!(g.len() > 10, "the module walk found too few modules: {:?}", g.keys());
    assert!(
        g["stages::table2"].contains("stages::common"),
        "the edge finder misses `super::common`: {:?}",
        g["stages::table2"]
    );
    if let Some(c) = cycle(&g) {
        panic!("import cycle: {}", c.join(" -> "));
    }
}

#[test]
fn a_cycle_is_found() {
    // The shape the layout had: a stage using a sibling that uses it back,
    // and a parent naming its child while the child uses the parent.
    let mods: BTreeMap<String, String> = [
        ("crate", "mod stages;"),
        ("stages", "pub mod a; pub mod b; pub const ALL: [fn(); 1] = [a::run];"),
        ("stages::a", "use super::b::helper; pub fn run() {}"),
        ("stages::b", "pub fn helper() { crate::stages::a::run() }"),
    ]
    .into_iter()
    .map(|(a, b)| (a.to_string(), b.to_string()))
    .collect();
    let c = cycle(&graph(&mods)).expect("a -> b -> a is a cycle");
    assert!(c.contains(&"stages::a".to_string()) && c.contains(&"stages::b".to_string()), "{c:?}");
}

/// A stage's cache key is what it asked its inputs' `Source` for (the
/// `Inputs` accessors, `read_text`, `read_bytes`, `exists`, `recording`,
/// `emulator`): a stage that opened a file any other way would depend on it
/// without the cache knowing. The pipeline crate does no I/O at all.
#[test]
fn stages_read_files_only_through_the_source() {
    let untracked = [
        "std::fs",
        "fs::read",
        "File::open",
        "std::env",
        "std::process",
        "std::net",
        ".exists()",
        "identify::analysis_of(",
        "io::stdin",
    ];
    for (name, src) in modules(&root().join("crates/pipeline/src")) {
        for (i, line) in src.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            if let Some(pat) = untracked.iter().find(|p| code.contains(**p)) {
                panic!(
                    "crates/pipeline {name}, line {}: `{pat}` reaches outside the inputs' Source, which the stage's cache key would not hold: {}",
                    i + 1,
                    line.trim()
                );
            }
        }
    }
}

/// No library crate touches the file system, the environment or other
/// processes: only the tool (`crates/cli`, in its `io` module and the
/// commands' shells) and xtask do.  Tests and examples may.
#[test]
fn library_crates_do_no_io() {
    let io = ["std::fs", "fs::read", "File::open", "std::env", "std::process", "std::net", "io::stdin"];
    let mut scanned = 0;
    for e in std::fs::read_dir(root().join("crates")).unwrap().flatten() {
        let krate = e.file_name().to_string_lossy().to_string();
        if krate == "cli" || !e.path().join("src").is_dir() {
            continue;
        }
        scanned += 1;
        for (name, src) in modules(&e.path().join("src")) {
            for (i, line) in src.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                if let Some(pat) = io.iter().find(|p| code.contains(**p)) {
                    panic!("crates/{krate} {name}, line {}: `{pat}` in a library crate: {}", i + 1, line.trim());
                }
            }
        }
    }
    assert!(scanned > 12, "scanned only {scanned} crates");
}

/// The workspace crates each crate's Cargo.toml names under
/// `[dependencies]`, by package name.
fn dependencies(manifest: &str) -> Vec<String> {
    let mut in_deps = false;
    let mut out = Vec::new();
    for line in manifest.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            in_deps = t == "[dependencies]";
        } else if in_deps && let Some((name, _)) = t.split_once(['=', '.']) {
            out.push(name.trim().to_string());
        }
    }
    out
}

/// The layering violations among `crates`: (package, its dependencies).
/// Library crates depend on library crates only; the tool (`cli`) not on
/// the reproduction (`pipeline`); nothing on xtask.
fn layering_violations(crates: &[(String, Vec<String>)]) -> Vec<String> {
    let above_libraries = ["pipeline", "roller-isolation-cli", "xtask"];
    let mut bad = Vec::new();
    for (name, deps) in crates {
        let forbidden: &[&str] = match name.as_str() {
            "pipeline" => &["roller-isolation-cli", "xtask"],
            "roller-isolation-cli" => &["pipeline", "xtask"],
            _ => &above_libraries,
        };
        for d in deps.iter().filter(|d| forbidden.contains(&d.as_str())) {
            bad.push(format!("{name} depends on {d}"));
        }
    }
    bad
}

#[test]
fn library_crates_do_not_depend_on_the_pipeline_the_tool_or_xtask() {
    let mut crates = Vec::new();
    for e in std::fs::read_dir(root().join("crates")).unwrap().flatten() {
        let Ok(text) = std::fs::read_to_string(e.path().join("Cargo.toml")) else { continue };
        let name = text
            .lines()
            .find_map(|l| l.strip_prefix("name = \""))
            .and_then(|l| l.strip_suffix('"'))
            .expect("a package name")
            .to_string();
        crates.push((name, dependencies(&text)));
    }
    assert!(crates.len() > 12, "found too few crates: {crates:?}");
    let pipeline = crates.iter().find(|(n, _)| n == "pipeline").expect("the pipeline crate");
    assert!(pipeline.1.contains(&"study".to_string()), "the dependency reader misses `study.workspace`: {pipeline:?}");
    let bad = layering_violations(&crates);
    assert!(bad.is_empty(), "layering: {}", bad.join("; "));
}

#[test]
fn a_layering_violation_is_found() {
    let crates = vec![
        ("study".to_string(), vec!["model".to_string(), "pipeline".to_string()]),
        ("roller-isolation-cli".to_string(), vec!["study".to_string()]),
        ("pipeline".to_string(), vec!["identification".to_string(), "roller-isolation-cli".to_string()]),
    ];
    assert_eq!(layering_violations(&crates), ["study depends on pipeline", "pipeline depends on roller-isolation-cli"]);
}

/// Every source file of the workspace (`crates/*/src`, `xtask/src`, `src`),
/// as (path from the root, text).
fn source_files() -> Vec<(String, String)> {
    let mut dirs = vec![root().join("xtask/src"), root().join("src")];
    for e in std::fs::read_dir(root().join("crates")).unwrap().flatten() {
        dirs.push(e.path().join("src"));
    }
    let mut out = Vec::new();
    while let Some(d) = dirs.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else { continue };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix(root()).unwrap().to_string_lossy().to_string();
                out.push((rel, std::fs::read_to_string(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

/// Files that do not open with a `//!` comment saying what they are.
fn files_without_a_module_comment(files: &[(String, String)]) -> Vec<String> {
    files.iter().filter(|(_, t)| !t.starts_with("//!")).map(|(p, _)| p.clone()).collect()
}

/// The longest a source file may be without saying why in its opening
/// comment (`Over 800 lines: ...`): one job per file.
const MAX_LINES: usize = 800;

/// Files over [`MAX_LINES`] whose opening comment gives no reason.
fn files_too_long(files: &[(String, String)]) -> Vec<String> {
    files
        .iter()
        .filter(|(_, t)| t.lines().count() > MAX_LINES)
        .filter(|(_, t)| !t.lines().take_while(|l| l.starts_with("//!")).any(|l| l.contains("Over 800 lines:")))
        .map(|(p, t)| format!("{p} ({} lines)", t.lines().count()))
        .collect()
}

/// Stage files (`crates/pipeline/src/stages/<stage>.rs`) that name another
/// stage: what two stages share belongs in `stages::common` or a library.
fn stages_importing_stages(files: &[(String, String)]) -> Vec<String> {
    let prefix = "crates/pipeline/src/stages/";
    let stages: Vec<String> = files
        .iter()
        .filter_map(|(p, _)| p.strip_prefix(prefix)?.strip_suffix(".rs").map(str::to_string))
        .filter(|s| !s.contains('/') && s != "common")
        .collect();
    let mut bad = Vec::new();
    for (p, t) in files {
        let Some(own) = p.strip_prefix(prefix).and_then(|s| s.split(['/', '.']).next()) else { continue };
        let nested = p.strip_prefix(prefix).is_some_and(|s| s.contains('/'));
        for other in stages.iter().filter(|s| *s != own) {
            let via_super = if nested { format!("super::super::{other}") } else { format!("super::{other}") };
            for pat in [via_super, format!("crate::stages::{other}"), format!("stages::{other}::")] {
                if t.lines().any(|l| l.split("//").next().unwrap_or("").contains(&pat)) {
                    bad.push(format!("{p} names stage {other} (`{pat}`)"));
                }
            }
        }
    }
    bad
}

/// Library modules that share their name with another library module or
/// with a workspace crate: one name, one thing. The tool's and xtask's
/// modules are named for their commands (`cli/src/study.rs` is the `study`
/// command over the `study` crate) and are not counted.
fn shared_names(files: &[(String, String)], crates: &[&str]) -> Vec<String> {
    let mut seen: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for (p, _) in files {
        if p.starts_with("crates/cli/") || p.starts_with("xtask/") || p.starts_with("src/") {
            continue;
        }
        let stem = p.rsplit('/').next().unwrap().trim_end_matches(".rs");
        if ["lib", "main", "mod"].contains(&stem) {
            continue;
        }
        seen.entry(stem.to_string()).or_default().push(p.clone());
    }
    let mut bad = Vec::new();
    for (name, paths) in &seen {
        if paths.len() > 1 {
            bad.push(format!("module `{name}` in {}", paths.join(" and ")));
        }
        if crates.contains(&name.as_str()) {
            bad.push(format!("module `{name}` ({}) is named as the crate `{name}`", paths.join(", ")));
        }
    }
    bad
}

/// The workspace's crates, by their directory under `crates/`.
fn crate_dirs() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect();
    v.sort();
    v
}

#[test]
fn every_source_file_opens_with_what_it_is_and_has_one_job() {
    let files = source_files();
    assert!(files.len() > 80, "found only {} source files", files.len());
    let missing = files_without_a_module_comment(&files);
    assert!(missing.is_empty(), "no opening `//!` comment: {}", missing.join(", "));
    let long = files_too_long(&files);
    assert!(long.is_empty(), "over {MAX_LINES} lines without `Over 800 lines:` and a reason: {}", long.join(", "));
}

#[test]
fn no_stage_imports_another() {
    let bad = stages_importing_stages(&source_files());
    assert!(bad.is_empty(), "{}", bad.join("; "));
}

#[test]
fn no_two_library_modules_share_a_name() {
    let crates = crate_dirs();
    let names: Vec<&str> = crates.iter().map(String::as_str).collect();
    let bad = shared_names(&source_files(), &names);
    assert!(bad.is_empty(), "{}", bad.join("; "));
}

/// The pipeline exports its stages, its inputs and its outputs: the stages'
/// modules are private, and xtask names nothing inside them.
#[test]
fn the_pipeline_exports_stages_not_helpers() {
    let files = source_files();
    let stages = &files.iter().find(|(p, _)| p == "crates/pipeline/src/stages.rs").expect("stages.rs").1;
    let public: Vec<&str> = stages.lines().filter(|l| l.starts_with("pub mod ")).collect();
    assert!(public.is_empty(), "public stage modules: {public:?}");
    for (p, t) in files.iter().filter(|(p, _)| p.starts_with("xtask/")) {
        assert!(!t.contains("pipeline::stages::"), "{p} reaches into the stages (`pipeline::stages::`)");
    }
}

#[test]
fn each_rule_finds_its_violation() {
    let f = |p: &str, t: &str| (p.to_string(), t.to_string());
    let long = format!("//! A file.\n{}", "x\n".repeat(MAX_LINES));
    let long_with_reason = format!("//! A file.\n//! Over 800 lines: one algorithm.\n{}", "x\n".repeat(MAX_LINES));
    let files = vec![
        f("crates/a/src/lib.rs", "//! A crate.\n"),
        f("crates/a/src/bare.rs", "use std::fmt;\n"),
        f("crates/a/src/long.rs", &long),
        f("crates/a/src/reasoned.rs", &long_with_reason),
        f("crates/pipeline/src/stages/common.rs", "//! Shared.\n"),
        f("crates/pipeline/src/stages/one.rs", "//! One.\nuse super::common::X;\nuse super::two::helper;\n"),
        f("crates/pipeline/src/stages/two.rs", "//! Two.\n// super::one in a comment\n"),
        f("crates/pipeline/src/stages/two/part.rs", "//! Part.\nuse super::helper;\nuse super::super::one::Y;\n"),
        f("crates/b/src/bare.rs", "//! Another bare.\n"),
        f("crates/b/src/a.rs", "//! Named as crate a.\n"),
    ];
    assert_eq!(files_without_a_module_comment(&files), ["crates/a/src/bare.rs"]);
    assert_eq!(files_too_long(&files), [format!("crates/a/src/long.rs ({} lines)", MAX_LINES + 1)]);
    assert_eq!(
        stages_importing_stages(&files),
        [
            "crates/pipeline/src/stages/one.rs names stage two (`super::two`)",
            "crates/pipeline/src/stages/two/part.rs names stage one (`super::super::one`)"
        ]
    );
    let shared = shared_names(&files, &["a", "b"]);
    assert_eq!(
        shared,
        [
            "module `a` (crates/b/src/a.rs) is named as the crate `a`",
            "module `bare` in crates/a/src/bare.rs and crates/b/src/bare.rs"
        ]
    );
}

/// The crates cut by concept keep apart: the solvers know no equation, the
/// equations no frame, the frame no bearing and the bearing no frame
/// (ARCHITECTURE.md's invariants), read from every `Cargo.toml`.
fn concept_violations(crates: &[(String, Vec<String>)]) -> Vec<String> {
    let rules: &[(&str, &[&str])] = &[
        ("ode", &["frame", "bearing", "dynamics", "model", "params", "study"]),
        ("dynamics", &["frame", "model", "params", "study"]),
        ("frame", &["bearing", "dynamics", "ode", "params", "model"]),
        ("bearing", &["frame", "dynamics", "ode", "params", "model"]),
        ("params", &["model", "dynamics", "ode", "study"]),
        ("identification", &["frame", "bearing", "dynamics", "ode", "model", "study"]),
    ];
    let mut bad = Vec::new();
    for (name, deps) in crates {
        if let Some((_, forbidden)) = rules.iter().find(|(n, _)| n == name) {
            for d in deps.iter().filter(|d| forbidden.contains(&d.as_str())) {
                bad.push(format!("{name} depends on {d}"));
            }
        }
    }
    bad
}

#[test]
fn concept_crates_keep_apart() {
    let mut crates = Vec::new();
    for e in std::fs::read_dir(root().join("crates")).unwrap().flatten() {
        let Ok(text) = std::fs::read_to_string(e.path().join("Cargo.toml")) else { continue };
        let name = e.file_name().to_string_lossy().to_string();
        crates.push((name, dependencies(&text)));
    }
    let bad = concept_violations(&crates);
    assert!(bad.is_empty(), "{}", bad.join("; "));
    let known = vec![("dynamics".to_string(), vec!["frame".to_string(), "ode".to_string()])];
    assert_eq!(concept_violations(&known), ["dynamics depends on frame"]);
}

/// The names the code map gives: every `crates/...` or `xtask/...` path
/// in ARCHITECTURE.md exists, and every `crate::item` whose first part is
/// one of the workspace's crates names a module (file or folder) or a
/// public item of that crate.
#[test]
fn the_code_maps_names_exist() {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let crates = crate_dirs();
    let sources = source_files();
    let spans: Vec<&str> = text.split('`').skip(1).step_by(2).collect();
    let mut missing = Vec::new();
    let mut checked = 0;
    for span in spans {
        let span = span.trim();
        if (span.starts_with("crates/") || span.starts_with("xtask/")) && !span.contains(' ') && !span.contains('<') {
            checked += 1;
            if !root().join(span.trim_end_matches('/')).exists() {
                missing.push(format!("path `{span}`"));
            }
            continue;
        }
        let parts: Vec<&str> = span.split("::").collect();
        let ident = |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if parts.len() < 2 || !crates.iter().any(|c| c == parts[0]) || !parts.iter().all(|p| ident(p)) {
            continue;
        }
        checked += 1;
        let src = root().join("crates").join(parts[0]).join("src");
        let module = parts[1];
        let is_module = src.join(format!("{module}.rs")).exists() || src.join(module).is_dir();
        let prefix = format!("crates/{}/src/", parts[0]);
        let is_item = is_module
            || sources.iter().filter(|(path, _)| path.starts_with(&prefix)).any(|(_, code)| {
                let declared = ["fn", "struct", "enum", "trait", "type", "const", "mod"].iter().any(|k| {
                    code.contains(&format!("pub {k} {module}")) || code.contains(&format!("pub(crate) {k} {module}"))
                });
                // Or re-exported: `pub use a::{b, module}`.
                let reexported = code.lines().any(|l| {
                    l.trim_start().starts_with("pub use")
                        && (l.contains(&format!("{module},"))
                            || l.contains(&format!("{module}}}"))
                            || l.contains(&format!("::{module};")))
                });
                declared || reexported
            });
        if !is_item {
            missing.push(format!("`{span}`: crates/{}/src has no module or public item `{module}`", parts[0]));
        }
    }
    assert!(checked > 40, "only {checked} names checked: the parser or the map changed");
    assert!(missing.is_empty(), "ARCHITECTURE.md names what the code does not have: {missing:#?}");
}

/// No import cycle among the files of any library crate, with the ones
/// still open listed by name (none now). When they are gone the list is empty; a circle
/// that appears anywhere else fails.
#[test]
fn no_import_cycle_in_any_crate() {
    const STILL_OPEN: [&str; 0] = [];
    let mut found = Vec::new();
    for name in crate_dirs() {
        let g = graph(&modules(&root().join("crates").join(&name).join("src")));
        match (cycle(&g), STILL_OPEN.contains(&name.as_str())) {
            (Some(c), false) => found.push(format!("{name}: {}", c.join(" -> "))),
            (None, true) => found.push(format!("{name}: no cycle any more; take it off STILL_OPEN")),
            _ => {}
        }
    }
    assert!(found.is_empty(), "import cycles: {found:#?}");
}

/// Every function over a screen (80 lines) either split or with its reason
/// in its doc comment (`Over a screen:`), in every library crate, the CLI
/// and xtask. Lengths are counted from `fn` to the closing brace at the same
/// indentation (rustfmt's layout, which CI enforces).
#[test]
fn no_function_over_a_screen_without_its_reason() {
    const SCREEN: usize = 80;
    let mut long = Vec::new();
    let mut seen = 0;
    for (path, text) in source_files() {
        let lines: Vec<&str> = text.lines().collect();
        let mut i = 0;
        while i < lines.len() {
            let line = lines[i];
            let body = line.trim_start();
            let indent = &line[..line.len() - body.len()];
            let is_fn =
                ["fn ", "pub fn ", "pub(crate) fn ", "pub(super) fn ", "async fn "].iter().any(|p| body.starts_with(p))
                    && !body.ends_with(';');
            if !is_fn {
                i += 1;
                continue;
            }
            seen += 1;
            let close = format!("{indent}}}");
            let end = (i..lines.len()).find(|&j| lines[j] == close).unwrap_or(i);
            let n = end - i + 1;
            if n > SCREEN {
                let docs: Vec<&str> = lines[..i]
                    .iter()
                    .rev()
                    .take_while(|l| l.trim_start().starts_with("///") || l.trim_start().starts_with("#["))
                    .copied()
                    .collect();
                if !docs.iter().any(|d| d.contains("Over a screen:")) {
                    let name = body.split('(').next().unwrap_or(body);
                    long.push(format!("{path}:{} `{name}` ({n} lines)", i + 1));
                }
            }
            i += 1;
        }
    }
    assert!(seen > 1000, "only {seen} functions found: the scan changed");
    assert!(
        long.is_empty(),
        "functions over {SCREEN} lines without `Over a screen:` and a reason in their doc: {long:#?}"
    );
}

/// Third-party crates stay where ARCHITECTURE.md's invariants put them:
/// (crate, the packages that may depend on it). A package outside the
/// list that names the crate under `[dependencies]` is a violation.
const CONFINED: &[(&str, &[&str])] = &[
    ("plotters", &["report"]),
    ("tera", &["report"]),
    ("pulldown-cmark", &["report"]),
    ("sobol_burley", &["uncertainty"]),
    ("mcap", &["recording"]),
    ("zstd", &["recording"]),
    ("rustfft", &["identification"]),
    ("kodama", &["identification"]),
    ("clap", &["roller-isolation-cli", "xtask"]),
    ("clap_complete", &["roller-isolation-cli"]),
    ("clap_mangen", &["roller-isolation-cli"]),
    ("indicatif", &["roller-isolation-cli", "xtask"]),
];

fn confinement_violations(packages: &[(String, Vec<String>)]) -> Vec<String> {
    let mut bad = Vec::new();
    for (name, deps) in packages {
        for (dep, homes) in CONFINED {
            if deps.iter().any(|d| d == dep) && !homes.contains(&name.as_str()) {
                bad.push(format!("{name} depends on {dep}, which only {} may use", homes.join(" and ")));
            }
        }
    }
    bad
}

#[test]
fn third_party_crates_stay_in_their_homes() {
    let mut manifests = vec![root().join("Cargo.toml"), root().join("xtask/Cargo.toml")];
    for e in std::fs::read_dir(root().join("crates")).unwrap().flatten() {
        manifests.push(e.path().join("Cargo.toml"));
    }
    let mut packages = Vec::new();
    for m in manifests {
        let Ok(text) = std::fs::read_to_string(&m) else { continue };
        let Some(name) = text
            .lines()
            .find_map(|l| l.strip_prefix("name = \""))
            .and_then(|l| l.strip_suffix('"'))
            .map(str::to_string)
        else {
            continue;
        };
        packages.push((name, dependencies(&text)));
    }
    let report = packages.iter().find(|(n, _)| n == "report").expect("the report crate");
    assert!(report.1.iter().any(|d| d == "plotters"), "the dependency reader misses plotters: {report:?}");
    let bad = confinement_violations(&packages);
    assert!(bad.is_empty(), "{}", bad.join("; "));
    let broken = vec![("study".to_string(), vec!["plotters".to_string(), "rayon".to_string()])];
    assert_eq!(confinement_violations(&broken), ["study depends on plotters, which only report may use"]);
}
