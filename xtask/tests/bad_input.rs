//! Malformed files fed to `cargo xtask identify` and `cargo xtask study`, as
//! a new user would: each must end with a non-zero exit and one error that
//! names the file, the place (line, channel, field) and what was expected;
//! never a panic.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{copy_tree, root};

/// This test's scratch directory: one per process and test (the tests run
/// side by side), removed by [`Cleanup`].
fn dir() -> PathBuf {
    let test = std::thread::current().name().unwrap_or("main").replace("::", "-");
    let d = std::env::temp_dir().join(format!("roller-bad-input-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Removes the test's scratch directory when the test ends, passed or failed.
struct Cleanup;

impl Drop for Cleanup {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(dir());
    }
}

/// Runs xtask and returns stderr, asserting a clean failure.
fn fails(args: &[&str], data: Option<&Path>) -> String {
    let mut c = Command::new(env!("CARGO_BIN_EXE_xtask"));
    if let Some(d) = data {
        c.arg("--data").arg(d);
    }
    let o = c.args(args).output().expect("xtask runs");
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(!o.status.success(), "{args:?} should fail:\n{err}");
    assert!(!err.contains("panicked"), "{args:?} panicked:\n{err}");
    assert!(err.starts_with("error: ") || err.contains("\nerror: "), "{args:?}: no error line:\n{err}");
    err
}

fn write(name: &str, contents: &[u8]) -> String {
    let p = dir().join(name);
    std::fs::write(&p, contents).unwrap();
    p.display().to_string()
}

fn assert_has(err: &str, parts: &[&str]) {
    for p in parts {
        assert!(err.contains(p), "error lacks `{p}`:\n{err}");
    }
}

fn at2() -> String {
    std::fs::read_to_string(
        root().join("data/records/ImperialValley1979_ElCentroArray6_RSN181/RSN181_IMPVALL.H_H-E06140.AT2"),
    )
    .unwrap()
}

#[test]
fn malformed_records_are_named_by_study() {
    let _cleanup = Cleanup;
    let good = at2();
    let header_line = good.lines().nth(3).unwrap().to_string();
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        ("bad-header.AT2", good.replacen(&header_line, "this is not a count line", 1), vec!["line 4"]),
        ("npts.AT2", good.replacen("NPTS=   7817", "NPTS=   7818", 1), vec!["7818", "7817"]),
        // Once an abort allocating 8 TB, with a backtrace and no file named.
        (
            "huge.AT2",
            good.replacen("NPTS=   7817", "NPTS= 999999999999", 1),
            vec!["line 4", "NPTS = 999999999999", "more than a file of"],
        ),
        ("text.AT2", good.replacen(" .", " x.", 1), vec!["line"]),
        ("empty.AT2", String::new(), vec![]),
        ("units.AT2", good.replacen("UNITS OF G", "UNITS OF CM/S/S", 1), vec!["G"]),
    ];
    for (name, text, parts) in cases {
        assert_ne!(text, good, "{name}: the edit did not apply");
        let p = write(name, text.as_bytes());
        let err = fails(&["study", "--record", &p], None);
        assert_has(&err, &[&p]);
        assert_has(&err, &parts);
    }
}

#[test]
fn malformed_recordings_are_named_by_identify() {
    let _cleanup = Cleanup;
    let mcap = std::fs::read(root().join("data/lab/bearing-forced.mcap")).unwrap();
    let p = write("truncated.mcap", &mcap[..mcap.len() / 2]);
    assert_has(&fails(&["identify", &p, "--force", "shaker_accel"], None), &[&p, "not a readable MCAP file"]);

    // A CSV export of a good recording, then damaged one way at a time.
    let csv_path = dir().join("good.csv");
    let st = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args([
            "identify",
            root().join("data/lab/bearing-forced.mcap").to_str().unwrap(),
            "--force",
            "shaker_accel",
            "--export-csv",
        ])
        .arg(&csv_path)
        .output()
        .unwrap();
    assert!(csv_path.exists(), "export failed: {}", String::from_utf8_lossy(&st.stderr));
    let good = std::fs::read_to_string(&csv_path).unwrap();
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "nan.csv",
            good.replacen("\n0.004000,8.3e-2,", "\n0.004000,NaN,", 1),
            vec!["shaker_accel", "sample 2", "not a finite number"],
        ),
        (
            "inf.csv",
            good.replacen("\n0.004000,8.3e-2,", "\n0.004000,inf,", 1),
            vec!["shaker_accel", "not a finite number"],
        ),
        ("order.csv", good.replacen("\n0.004000,", "\n0.001000,", 1), vec!["line"]),
        (
            "unit.csv",
            good.replacen("bearing_accel [m/s^2]", "bearing_accel [furlong]", 1),
            vec!["bearing_accel", "`furlong`", "`g`", "`m/s^2`"],
        ),
        ("dup.csv", good.replacen("bearing_accel [m/s^2]", "shaker_accel [m/s^2]", 1), vec!["shaker_accel", "twice"]),
        ("text.csv", good.replacen("\n0.004000,8.3e-2,", "\n0.004000,abc,", 1), vec!["line 11"]),
        ("cut.csv", good[..good.len() - 3].to_string(), vec!["line"]),
    ];
    for (name, text, parts) in cases {
        assert_ne!(text, good, "{name}: the edit did not apply");
        let p = write(name, text.as_bytes());
        let err = fails(&["identify", &p, "--force", "shaker_accel"], None);
        assert_has(&err, &[&p]);
        assert_has(&err, &parts);
    }
    let err = fails(&["identify", &csv_path.display().to_string(), "--force", "hammer"], None);
    assert_has(&err, &["channel `hammer` is missing", "shaker_accel, bearing_accel"]);

    let frf = "freq_hz,a_re,a_im\n0,1,2\n0.5,1,x\n";
    let p = write("frf.csv", frf.as_bytes());
    assert_has(&fails(&["identify", &p], None), &[&p, "line 3", "column `a_im`", "`x` is not a number"]);
}

/// The parameter files, damaged one field at a time in a copy of data/.
#[test]
fn malformed_parameter_files_are_named() {
    let _cleanup = Cleanup;
    let record = root().join("data/records/ImperialValley1979_ElCentroArray6_RSN181/RSN181_IMPVALL.H_H-E06140.AT2");
    let cases: Vec<(&str, &str, &str, Vec<&str>)> = vec![
        (
            "building.toml",
            "elasticity_modulus = {",
            "elasticity_modulus_x = {",
            vec!["building.toml", "elasticity_modulus"],
        ),
        ("building.toml", "base_mass = { value = ", "base_mass = { value = -", vec!["building.toml", "base_mass"]),
        ("bearing.toml", "theta = { value = 5.0,", "theta = { value = 95.0,", vec!["bearing.toml", "theta"]),
        ("bearing.toml", "d = { value = 1.20,", "d = { value = 0.0,", vec!["bearing.toml", "d"]),
        ("bearing.toml", "rtol = { value = 1e-6,", "rtol = { value = \"small\",", vec!["bearing.toml", "rtol"]),
        (
            "building.toml",
            "elements_per_storey = 4",
            "elements_per_storey = 1000000000",
            vec!["building.toml", "elements_per_storey", "1 to 64"],
        ),
    ];
    for (i, (file, from, to, parts)) in cases.into_iter().enumerate() {
        let data = dir().join(format!("data-{i}"));
        copy_tree(&root().join("data"), &data, Some("mcap"));
        let p = data.join(file);
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.contains(from), "{file} no longer has `{from}`");
        std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
        let err = fails(&["study", "--record", record.to_str().unwrap()], Some(&data));
        assert_has(&err, &parts);
        let _ = std::fs::remove_dir_all(&data);
    }
}

/// The identification's own failures: each an error naming the file and the
/// reason, with a non-zero exit, never a table of NaN.
#[test]
fn identification_failures_are_named() {
    let _cleanup = Cleanup;
    // A header without units: the error says exactly that, and how to fix it.
    let mut s = String::from("time_s,force,response\n");
    for k in 0..400 {
        s.push_str(&format!("{},{},{}\n", k as f64 * 0.01, if k == 10 { 5.0 } else { 0.0 }, (k as f64 * 0.3).sin()));
    }
    let p = write("no-units.csv", s.as_bytes());
    assert_has(
        &fails(&["identify", &p], None),
        &[&p, "channel `force` has no unit", "`force [UNIT]`", "--unit force=UNIT"],
    );
    // Every hit a double hit.
    let mut s = String::from("time_s,force [N],a [m/s^2]\n");
    for k in 0..2000 {
        let f = if k == 100 || k == 104 { 10.0 } else { 0.0 };
        s.push_str(&format!("{},{f},{}\n", k as f64 / 1000.0, (-(k as f64) / 300.0).exp() * (k as f64 * 0.2).sin()));
    }
    let p = write("double.csv", s.as_bytes());
    let err = fails(&["identify", &p], None);
    assert_has(&err, &[&p, "no usable hit", "double hit"]);
    // A band holding too few lines.
    let frf =
        format!("{}/../data/measured/ladisk_pyuff_accelerance_frf/frf_accelerance.csv", env!("CARGO_MANIFEST_DIR"));
    assert_has(
        &fails(&["identify", &frf, "--unit", "*=(m/s^2)/N", "--band", "50:51"], None),
        &["frf_accelerance.csv", "the band 50.00-51.00 Hz holds 2 frequency lines"],
    );
    // An FRF file without units.
    assert_has(&fails(&["identify", &frf], None), &["frf_accelerance.csv", "FRF `H_r1_e1` has no unit", "--unit"]);
}
