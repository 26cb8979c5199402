//! Bounded fuzzing of the installed tool's command line: combinations of
//! valid and invalid options (numbers at and past their limits, NaN,
//! negative, huge; files that exist, do not, or are of the wrong kind) on
//! every command. Whatever the combination, the tool exits 0, 1 or 2 (never
//! a panic's 101 or a signal) within a bounded time and memory.
//! The cases are set below (128, some 10 s); break a command to panic on one
//! of these inputs and the test fails.

use std::path::PathBuf;
use std::process::Command;

use proptest::prelude::*;

/// A directory with `init`'s files, a record and a recording, made once.
fn scratch() -> &'static PathBuf {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let d = std::env::temp_dir().join(format!("roller-fuzz-cli-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let bin = env!("CARGO_BIN_EXE_roller-isolation");
        let st = Command::new(bin).args(["init", "--storeys", "2", "--dir"]).arg(&d).output().unwrap();
        assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
        let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data");
        std::fs::copy(data.join("measured/ladisk_lvm_read_impact_F_2acc/impact_hit1.csv"), d.join("hit.csv")).unwrap();
        std::fs::write(d.join("garbage.toml"), "[frame\nstorey_heights = 3").unwrap();
        d
    })
}

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0".to_string()),
        Just("-1".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("1e308".to_string()),
        Just("1e-300".to_string()),
        Just("abc".to_string()),
        (0.001f64..100.0).prop_map(|v| format!("{v:.3}")),
    ]
}

/// Counts at and past their limits.
fn count() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0".to_string()),
        Just("1".to_string()),
        Just("2".to_string()),
        Just("400".to_string()),
        Just("401".to_string()),
        Just("100000".to_string()),
        Just("-1".to_string()),
        Just("abc".to_string()),
    ]
}

fn file() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("frame.toml".to_string()),
        Just("bearing.toml".to_string()),
        Just("garbage.toml".to_string()),
        Just("records/synthetic-1a.AT2".to_string()),
        Just("hit.csv".to_string()),
        Just("missing.toml".to_string()),
        Just(".".to_string()),
    ]
}

/// One command line: a command, its file options and a few numeric ones.
fn command_line() -> impl Strategy<Value = Vec<String>> {
    let simulate = (file(), file(), number(), number(), prop::bool::ANY).prop_map(|(b, r, d, c, rec)| {
        let mut v: Vec<String> = ["simulate", "--building", &b, "--bearing", &r].map(String::from).to_vec();
        if rec {
            v.extend(["--record".into(), "records/synthetic-1a.AT2".into(), "--compression".into(), c]);
        } else {
            v.extend(["--free".into(), c]);
        }
        v.extend(["--duration-s".into(), d]);
        v
    });
    let study = (file(), number(), number(), number()).prop_map(|(rec, t, m, f)| {
        ["study", "--building", "frame.toml", "--bearing", "bearing.toml", "--record", &rec]
            .map(String::from)
            .into_iter()
            .chain(["--theta-deg".into(), t, "--mu-r".into(), m, "--sliding-force-n".into(), f])
            .collect()
    });
    let identify = (file(), count(), prop::option::of(count())).prop_map(|(f, o, m)| {
        let mut v = vec!["identify".into(), f, "--max-order".into(), o];
        v.extend(m.into_iter().flat_map(|m| ["--modes".to_string(), m]));
        v
    });
    let update = (file(), number(), number()).prop_map(|(b, f1, f2)| {
        vec!["update".into(), "--building".into(), b, "--frequencies-hz".into(), format!("{f1},{f2}")]
    });
    let init = count().prop_map(|n| vec!["init".into(), "--storeys".into(), n, "--dir".into(), "fuzz-init".into()]);
    prop_oneof![simulate, study, identify, update, init]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn every_command_line_ends_in_0_1_or_2(args in command_line()) {
        let bin = env!("CARGO_BIN_EXE_roller-isolation");
        let quoted: Vec<String> = args.iter().map(|a| format!("'{a}'")).collect();
        // 4 GB of address space and 60 s of CPU: an unbounded allocation or
        // loop ends in a signal, which fails the test.
        let out = Command::new("sh")
            .arg("-c")
            .arg(format!("ulimit -v 4000000; ulimit -t 60; exec '{bin}' {}", quoted.join(" ")))
            .current_dir(scratch())
            .output()
            .unwrap();
        let code = out.status.code();
        prop_assert!(
            matches!(code, Some(0..=2)),
            "{args:?}: status {:?}\n{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
        let err = String::from_utf8_lossy(&out.stderr);
        prop_assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

/// One mutation of a TOML layout: the line to touch (by index among the
/// lines that hold a `value`) and what happens to it.
#[derive(Debug, Clone)]
enum Mutation {
    /// The value replaced by this TOML text.
    Value(usize, &'static str),
    /// The line deleted.
    Delete(usize),
    /// The line written twice (a duplicated key).
    Duplicate(usize),
    /// The unit replaced by this one.
    Unit(usize, &'static str),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let value = prop::sample::select(vec![
        "nan",
        "-inf",
        "inf",
        "-1.0",
        "0.0",
        "1e308",
        "1e-308",
        "\"x\"",
        "[]",
        "[1.0, 2.0, 3.0]",
        "[nan]",
        "{}",
        "true",
        "[[1.0]]",
        "[1e9, 1e9, 1e9, 1e9, 1e9, 1e9, 1e9, 1e9, 1e9, 1e9, 1e9, 1e9]",
    ]);
    let unit = prop::sample::select(vec!["mm", "m", "t", "g", "Pa", "furlong", "", "%", "Hz", "1"]);
    prop_oneof![
        (0usize..40, value).prop_map(|(i, v)| Mutation::Value(i, v)),
        (0usize..40).prop_map(Mutation::Delete),
        (0usize..40).prop_map(Mutation::Duplicate),
        (0usize..40, unit).prop_map(|(i, u)| Mutation::Unit(i, u)),
    ]
}

/// `text` with `m` applied to its `k`-th line holding a value (modulo their
/// number).
fn mutate(text: &str, m: &Mutation) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let holders: Vec<usize> =
        (0..lines.len()).filter(|&i| lines[i].contains(" = ") && !lines[i].starts_with('#')).collect();
    let at = |k: usize| holders[k % holders.len()];
    match m {
        Mutation::Value(k, v) => {
            let i = at(*k);
            let line = &lines[i];
            lines[i] = match (line.find("value = "), line.find(", unit")) {
                (Some(a), Some(b)) if a < b => format!("{}value = {v}{}", &line[..a], &line[b..]),
                _ => format!("{} = {v}", line.split(" = ").next().unwrap_or("x")),
            };
        }
        Mutation::Delete(k) => {
            lines.remove(at(*k));
        }
        Mutation::Duplicate(k) => {
            let i = at(*k);
            let line = lines[i].clone();
            lines.insert(i, line);
        }
        Mutation::Unit(k, u) => {
            let i = at(*k);
            if let Some(a) = lines[i].find("unit = \"") {
                let rest = &lines[i][a + 8..];
                let end = rest.find('"').unwrap_or(0);
                lines[i] = format!("{}unit = \"{u}\"{}", &lines[i][..a], &rest[end + 1..]);
            }
        }
    }
    lines.join("\n") + "\n"
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// The TOML layouts under mutation (a value replaced by NaN, a string,
    /// an array or a table; a line deleted or written twice; a unit changed):
    /// `simulate` on the mutated frame or bearing file ends in 0, 1 or 2.
    #[test]
    fn every_mutated_layout_ends_in_0_1_or_2(m in mutation(), bearing in prop::bool::ANY) {
        let dir = scratch();
        let (name, other) = if bearing { ("bearing.toml", "frame.toml") } else { ("frame.toml", "bearing.toml") };
        let text = std::fs::read_to_string(dir.join(name)).unwrap();
        static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let file = format!("mutated-{}-{name}", N.fetch_add(1, std::sync::atomic::Ordering::Relaxed));
        std::fs::write(dir.join(&file), mutate(&text, &m)).unwrap();
        let (b, r) = if bearing { (other.to_string(), file.clone()) } else { (file.clone(), other.to_string()) };
        let bin = env!("CARGO_BIN_EXE_roller-isolation");
        let out = Command::new("sh")
            .arg("-c")
            .arg(format!(
                "ulimit -v 4000000; ulimit -t 60; exec '{bin}' simulate --building '{b}' --bearing '{r}' --free 0.025 --duration-s 1"
            ))
            .current_dir(dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        prop_assert!(matches!(out.status.code(), Some(0..=2)), "{m:?} on {name}: status {:?}\n{err}", out.status);
        prop_assert!(!err.contains("panicked"), "{m:?} on {name}: {err}");
        if out.status.code() == Some(1) {
            prop_assert!(err.contains(&file), "{m:?} on {name}: the error does not name the file: {err}");
        }
    }
}
