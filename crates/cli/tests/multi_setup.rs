//! `identify --setup` on real sensors: a multi-setup test made of two
//! events of the shake-table frame of data/measured/mdof_mini_shake_table_flex3
//! (Northridge: floors 3 and 1; the 1.0 sine: floors 3 and 2), floor 3 the
//! reference, against the three floors of the Northridge event identified
//! at once.

use std::path::{Path, PathBuf};
use std::process::Command;

fn data(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/measured/mdof_mini_shake_table_flex3")
        .join(format!("flex3_{name}.csv"))
        .display()
        .to_string()
}

/// Runs `identify` with `args` and returns its JSON.
fn identify(args: &[String], tag: &str) -> serde_json::Value {
    let json: PathBuf = std::env::temp_dir().join(format!("roller-multi-setup-{tag}-{}.json", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_roller-isolation"))
        .arg("identify")
        .args(args)
        .args(["--channels", "*:acc_x", "--output-only", "--json"])
        .arg(&json)
        .output()
        .unwrap();
    let text = std::fs::read_to_string(&json).unwrap_or_default();
    let _ = std::fs::remove_file(&json);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_str(&text).unwrap()
}

/// A shape over floors 1-3, from channels named `...floorN:acc_x`.
fn floors(shape: &serde_json::Value) -> Vec<f64> {
    let shape: Vec<(String, f64, f64)> = serde_json::from_value(shape.clone()).unwrap();
    (1..=3).map(|k| shape.iter().find(|(c, ..)| c.ends_with(&format!("floor{k}:acc_x"))).unwrap().1).collect()
}

/// The three lateral modes are in both set-ups, and their merged shapes
/// are those of the three floors identified at once, MAC 0.99 (as the
/// known-answer test asks of one set-up's floors; measured 0.998-1.000).
#[test]
fn two_setups_of_real_sensors_merge_into_the_three_floor_shapes() {
    let setups = [
        "--setup".to_string(),
        format!("{},{}", data("northridge_floor3"), data("northridge_floor1")),
        "--setup".to_string(),
        format!("{},{}", data("sine_1_0_floor3"), data("sine_1_0_floor2")),
        "--references".to_string(),
        "*floor3:acc_x".to_string(),
    ];
    let merged = identify(&setups, "merged");
    let modes = merged["multi_setup"]["modes"].as_array().unwrap();
    let both: Vec<&serde_json::Value> = modes.iter().filter(|m| m["setups"][0] == m["setups"][1]).collect();
    assert_eq!(both.len(), 3, "{modes:#?}");
    let whole = identify(&["floor1", "floor2", "floor3"].map(|f| data(&format!("northridge_{f}"))), "whole");
    let whole = whole["modes"].as_array().unwrap();
    for m in both {
        let f = m["frequency_hz"].as_f64().unwrap();
        let w = whole
            .iter()
            .min_by(|a, b| {
                let d = |x: &serde_json::Value| (x["frequency_hz"].as_f64().unwrap() - f).abs();
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        assert!((w["frequency_hz"].as_f64().unwrap() / f - 1.0).abs() < 0.03, "{f} Hz against {w}");
        let (a, b) = (floors(&m["shape"]), floors(&w["shape"]));
        let dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        let mac = dot * dot / (a.iter().map(|x| x * x).sum::<f64>() * b.iter().map(|x| x * x).sum::<f64>());
        assert!(mac > 0.99, "{f} Hz: MAC {mac} ({a:?} against {b:?})");
    }
    // One set-up is not a multi-setup test; a reference one set-up lacks is named.
    let one = Command::new(env!("CARGO_BIN_EXE_roller-isolation"))
        .args(["identify", "--setup", &data("northridge_floor3"), "--references", "*floor3:acc_x"])
        .output()
        .unwrap();
    assert_eq!(one.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&one.stderr).contains("two set-ups or more"));
    let lacking = Command::new(env!("CARGO_BIN_EXE_roller-isolation"))
        .args(["identify", "--setup", &format!("{},{}", data("northridge_floor3"), data("northridge_floor1"))])
        .args(["--setup", &format!("{},{}", data("sine_1_0_floor1"), data("sine_1_0_floor2"))])
        .args(["--references", "*floor3:acc_x", "--channels", "*:acc_x", "--output-only"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&lacking.stderr);
    assert!(
        lacking.status.code() == Some(1)
            && e.contains("`*floor3:acc_x` matches no channel of set-up flex3_sine_1_0_floor1"),
        "{e}"
    );
    assert!(e.contains("its channels are flex3_sine_1_0_floor1:acc_x, flex3_sine_1_0_floor2:acc_x"), "{e}");
}

/// `--csv` writes the modal table the JSON holds: one row per mode, the
/// same frequencies and damping, with a header a spreadsheet reads.
#[test]
fn the_modal_table_as_csv_matches_the_json() {
    let dir = std::env::temp_dir().join(format!("roller-modal-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (csv, json) = (dir.join("modes.csv"), dir.join("modes.json"));
    let out = Command::new(env!("CARGO_BIN_EXE_roller-isolation"))
        .arg("identify")
        .args(["floor1", "floor2", "floor3"].map(|f| data(&format!("northridge_{f}"))))
        .args(["--channels", "*:acc_x", "--output-only", "--csv"])
        .arg(&csv)
        .arg("--json")
        .arg(&json)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let modes = serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&json).unwrap()).unwrap()["modes"]
        .as_array()
        .unwrap()
        .clone();
    let text = std::fs::read_to_string(&csv).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].starts_with("mode,frequency_hz,frequency_sd_hz,damping_percent"), "{text}");
    assert_eq!(lines.len(), modes.len() + 1, "{text}");
    assert!(!modes.is_empty());
    for (line, m) in lines[1..].iter().zip(&modes) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells[1].parse::<f64>().unwrap(), m["frequency_hz"].as_f64().unwrap(), "{line}");
        assert_eq!(cells[3].parse::<f64>().unwrap(), m["damping_percent"].as_f64().unwrap(), "{line}");
    }
}
