//! Whole runs of `cargo xtask reproduce`, each writing into its own
//! temporary directory (`--out`, `--cache`), never into the committed
//! figures/ and report/:
//!
//! - determinism: two runs from a clean state, one on one thread and one on
//!   two, give byte-identical outputs, and so does a run served from the cache;
//! - a damaged cache is detected, named, rebuilt, and changes nothing;
//! - a run killed at any point leaves the previous outputs intact, and the
//!   next run is correct and leaves no temporaries behind.
//!
//! One test function, because the phases build on each other's outputs and
//! every full run takes seconds.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::copy_tree;

/// Stages of a reproduce run (crates/pipeline/src/stages.rs, ALL).
const STAGES: usize = pipeline::ALL.len();

fn xtask() -> Command {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
}

struct Run {
    stderr: String,
}

fn reproduce(out: &Path, cache: &Path, threads: usize, extra: &[&str]) -> Run {
    let o = xtask()
        .args(["reproduce", "--out"])
        .arg(out)
        .arg("--cache")
        .arg(cache)
        .args(extra)
        .env("RAYON_NUM_THREADS", threads.to_string())
        .output()
        .expect("xtask runs");
    let stderr = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "reproduce into {} failed:\n{stderr}", out.display());
    Run { stderr }
}

/// Every file under figures/ and report/ (dotfiles included, so that a
/// leftover temporary shows up), by path relative to `root`.
fn tree(root: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    for d in ["figures", "report"] {
        let Ok(entries) = std::fs::read_dir(root.join(d)) else { continue };
        for e in entries.flatten() {
            if e.file_type().unwrap().is_file() {
                out.insert(format!("{d}/{}", e.file_name().to_string_lossy()), std::fs::read(e.path()).unwrap());
            }
        }
    }
    out
}

fn assert_same(a: &BTreeMap<String, Vec<u8>>, b: &BTreeMap<String, Vec<u8>>, what: &str) {
    let only_a: Vec<_> = a.keys().filter(|k| !b.contains_key(*k)).collect();
    let only_b: Vec<_> = b.keys().filter(|k| !a.contains_key(*k)).collect();
    assert!(
        only_a.is_empty() && only_b.is_empty(),
        "{what}: files only in the first {only_a:?}, only in the second {only_b:?}"
    );
    for (k, v) in a {
        assert!(b[k] == *v, "{what}: {k} differs");
    }
}

fn temp(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("roller-reproduce-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    std::fs::create_dir_all(&p).unwrap();
    p
}

#[test]
fn runs_are_deterministic_cached_safely_and_survive_being_killed() {
    // Determinism: one thread against two, both from a clean state.
    let (a, cache_a) = (temp("a"), temp("cache-a"));
    let run_a = reproduce(&a, &cache_a, 1, &[]);
    assert_eq!(run_a.stderr.matches("ran: no cached result").count(), STAGES, "{}", run_a.stderr);
    let out_a = tree(&a);
    assert!(out_a.contains_key("report/index.html") && out_a.contains_key("report/checks.json"));
    let (b, cache_b) = (temp("b"), temp("cache-b"));
    reproduce(&b, &cache_b, 2, &["--force"]);
    assert_same(&out_a, &tree(&b), "one thread against two");

    // A run served wholly from the cache gives the same bytes.
    let c = temp("c");
    let run_c = reproduce(&c, &cache_a, 2, &[]);
    assert_eq!(run_c.stderr.matches("skipped: inputs and code unchanged").count(), STAGES, "{}", run_c.stderr);
    assert_same(&out_a, &tree(&c), "cached against computed");

    // A damaged cache: a flipped byte in one entry, another truncated.
    let (d, cache_d) = (temp("d"), temp("cache-d"));
    copy_tree(&cache_a, &cache_d, None);
    let t1 = cache_d.join("table1_model.json");
    let mut bytes = std::fs::read(&t1).unwrap();
    let at = bytes.len() - 40;
    bytes[at] = if bytes[at] == b'1' { b'2' } else { b'1' };
    std::fs::write(&t1, bytes).unwrap();
    let id = cache_d.join("bearing_characterisation.json");
    let len = std::fs::metadata(&id).unwrap().len();
    std::fs::OpenOptions::new().write(true).open(&id).unwrap().set_len(len / 2).unwrap();
    let run_d = reproduce(&d, &cache_d, 2, &[]);
    assert_eq!(run_d.stderr.matches("cache damaged").count(), 2, "{}", run_d.stderr);
    assert!(run_d.stderr.contains("stage table1_model") && run_d.stderr.contains("stage bearing_characterisation"));
    assert_same(&out_a, &tree(&d), "after rebuilding a damaged cache");
    let d2 = temp("d2");
    let again = reproduce(&d2, &cache_d, 2, &[]);
    assert_eq!(again.stderr.matches("skipped").count(), STAGES, "the rebuilt cache is used: {}", again.stderr);

    // Killed runs: start from the previous outputs, kill at points spread
    // over a cached run (rendering and writing, where a kill could tear a
    // file) and over a forced one (computing), and check after each kill
    // that every output is whole.
    let e = temp("e");
    copy_tree(&a, &e, None);
    let mut kills = 0;
    for (force, delays_ms) in [(false, (0..30).map(|i| i * 15).collect::<Vec<u64>>()), (true, vec![300, 2000, 6000])] {
        for delay in delays_ms {
            let mut cmd = xtask();
            cmd.args(["reproduce", "--quiet", "--out"])
                .arg(&e)
                .arg("--cache")
                .arg(&cache_a)
                .stdout(Stdio::null())
                .stderr(Stdio::null());
            if force {
                cmd.arg("--force");
            }
            let mut child = cmd.spawn().unwrap();
            let t0 = Instant::now();
            while t0.elapsed() < Duration::from_millis(delay) {
                if child.try_wait().unwrap().is_some() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(1));
            }
            if child.try_wait().unwrap().is_none() {
                child.kill().unwrap();
                kills += 1;
            }
            child.wait().unwrap();
            let now: BTreeMap<String, Vec<u8>> = tree(&e).into_iter().filter(|(k, _)| !k.ends_with(".tmp")).collect();
            assert_same(&out_a, &now, &format!("after a kill at {delay} ms (force: {force})"));
        }
    }
    assert!(kills >= 5, "only {kills} runs were still going when killed");
    reproduce(&e, &cache_a, 2, &[]);
    assert_same(&out_a, &tree(&e), "the run after the kills (no temporaries left either)");

    for p in [a, cache_a, b, cache_b, c, d, d2, cache_d, e] {
        let _ = std::fs::remove_dir_all(p);
    }
}

/// The walk-through: change one bearing parameter in a copy of
/// data/, rerun, and see that only the stages that read that file ran, and
/// which checks moved.
#[test]
fn changing_one_input_reruns_only_the_stages_that_read_it() {
    let root = common::root();
    let (data, out, cache) = (temp("data"), temp("out"), temp("cache"));
    copy_tree(&root.join("data"), &data, None);
    let run = |extra: &[&str]| {
        let o = xtask()
            .arg("--data")
            .arg(&data)
            .args(["reproduce", "--out"])
            .arg(&out)
            .arg("--cache")
            .arg(&cache)
            .args(extra)
            .output()
            .expect("xtask runs");
        let (stdout, stderr) =
            (String::from_utf8_lossy(&o.stdout).to_string(), String::from_utf8_lossy(&o.stderr).to_string());
        assert!(o.status.success(), "{stderr}");
        (stdout, stderr)
    };
    run(&[]);
    let toml = data.join("bearing.toml");
    let text = std::fs::read_to_string(&toml).unwrap();
    // The tolerance of the TR-BDF2 cross-check: the bearing stages read
    // the file, so they rerun; every checked number is solved exactly, so
    // none may move (the cross-check's figures do).
    let changed = text.replace("rtol = { value = 1e-6,", "rtol = { value = 2e-6,");
    assert_ne!(text, changed, "data/bearing.toml no longer has the line this test edits");
    std::fs::write(&toml, changed).unwrap();
    let (stdout, stderr) = run(&["--diff"]);
    let line = |stage: &str| {
        stderr
            .lines()
            .find(|l| l.starts_with(&format!("stage {stage} ")))
            .unwrap_or_else(|| panic!("no line for {stage}:\n{stderr}"))
            .to_string()
    };
    assert!(line("table1_model").contains("skipped"), "{stderr}");
    for stage in ["bearing_characterisation", "isolated_building", "table2"] {
        assert!(
            line(stage).contains(&format!("ran: {} changed", data.join("bearing.toml").display()))
                || line(stage).contains("ran: data/bearing.toml changed"),
            "{}",
            line(stage)
        );
    }
    assert!(
        stdout.contains("no check changed against report/checks.json"),
        "a check moved with the cross-check's tolerance:\n{stdout}"
    );
    assert!(
        stdout.contains("figure or table data file(s) changed against figures/:")
            && stdout.contains("fig11-explicit-vs-trbdf2"),
        "the cross-check's table (TR-BDF2 against the explicit methods, Fig. 11) should move:\n{stdout}"
    );
    for p in [data, out, cache] {
        let _ = std::fs::remove_dir_all(p);
    }
}
