//! The tool as an engineer uses it: frames of 2, 3 and 6 storeys and a
//! bearing written as TOML in a temporary directory outside the repository,
//! the installed binary run there on `.AT2` records copied beside them.
//! The repository's files serve only as templates compiled into the test
//! (its bearing file and two of its records); the runs never see `data/`.

use std::path::{Path, PathBuf};
use std::process::Command;

const BEARING: &str = include_str!("../../../data/bearing.toml");
const LOMA: &str = include_str!("../../../data/records/LomaPrieta1989_Corralitos_RSN753/RSN753_LOMAP_CLS000.AT2");
const IMPERIAL: &str =
    include_str!("../../../data/records/ImperialValley1979_ElCentroArray6_RSN181/RSN181_IMPVALL.H_H-E06140.AT2");

/// A scratch directory under the system's temporary one, removed when the
/// test that made it ends.
struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = PathBuf;
    fn deref(&self) -> &PathBuf {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn scratch(name: &str) -> Scratch {
    let d = std::env::temp_dir().join(format!("roller-own-building-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    Scratch(d)
}

/// A frame TOML of `n` storeys, every floor mass given.
fn frame_toml(heights_m: &[f64], masses_kg: &[f64], k_beta: f64, density: f64) -> String {
    let list = |v: &[f64]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(", ");
    let n = heights_m.len();
    let zeta: Vec<f64> = (0..n).map(|i| 0.8 - 0.1 * i as f64 / n as f64).collect();
    let fexp: Vec<f64> = (0..n).map(|i| 8.0 * (1 + 2 * i) as f64).collect();
    format!(
        r#"[frame]
storey_heights = {{ value = [{}], unit = "m", source = "measured" }}
floor_masses = {{ value = [{}], unit = "kg", source = "weighed" }}
base_mass = {{ value = 2.0, unit = "kg", source = "weighed" }}
elasticity_modulus = {{ value = 70.0, unit = "GPa", source = "aluminium" }}
moment_of_inertia = {{ value = 18.0e-11, unit = "m^4", source = "four columns" }}
area = {{ value = 2.4e-4, unit = "m^2", source = "four columns" }}
density = {{ value = {density}, unit = "kg/m", source = "read as kg/m^3" }}
k_beta = {{ value = {k_beta}, unit = "N m/rad", source = "estimated" }}
column_count = {{ value = 4.0, unit = "1", source = "four columns" }}
elements_per_storey = 2

[damping]
zeta_exp = {{ value = [{}], unit = "%", source = "hammer test" }}
f_exp = {{ value = [{}], unit = "Hz", source = "hammer test" }}

[readings]
top_mass = "given"
density = "volumetric-kg-per-m3"
section = "total-of-columns"
k_beta = "grounded-per-level"
column_mass = "lumped"
rayleigh = {{ modes = [1, 2], at_measured_frequencies = true }}
"#,
        list(heights_m),
        list(masses_kg),
        list(&zeta),
        list(&fexp)
    )
}

fn run(dir: &Path, args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_roller-isolation")).args(args).current_dir(dir).output().unwrap();
    assert!(out.status.success(), "{args:?} failed:\n{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn setup(name: &str, frame: &str) -> Scratch {
    let d = scratch(name);
    std::fs::write(d.join("frame.toml"), frame).unwrap();
    std::fs::write(d.join("bearing.toml"), BEARING).unwrap();
    std::fs::write(d.join("loma.AT2"), LOMA).unwrap();
    std::fs::write(d.join("imperial.AT2"), IMPERIAL).unwrap();
    d
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn all_finite(v: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
        serde_json::Value::Array(a) => a.iter().all(all_finite),
        serde_json::Value::Object(o) => o.values().all(all_finite),
        _ => true,
    }
}

#[test]
fn a_three_storey_frame_is_simulated_and_studied_outside_the_repository() {
    let d = setup("3", &frame_toml(&[0.2, 0.2, 0.2], &[1.5, 1.5, 1.0], 5e4, 2700.0));
    let out = run(
        &d,
        &[
            "simulate",
            "--building",
            "frame.toml",
            "--bearing",
            "bearing.toml",
            "--record",
            "loma.AT2",
            "--json",
            "sim.json",
            "--csv",
            "sim.csv",
            "--plots",
            "plots/sim",
        ],
    );
    assert!(out.starts_with("3 storeys"), "{out}");
    let s = json(&d.join("sim.json"));
    assert!(all_finite(&s));
    assert_eq!(s["peaks"]["floor_acceleration_m_s2"].as_array().unwrap().len(), 3);
    assert!(s["peaks"]["base_displacement_m"].as_f64().unwrap() > 0.0);
    let csv = std::fs::read_to_string(d.join("sim.csv")).unwrap();
    assert!(csv.starts_with("t_s,base_u_m,base_a_abs_m_s2,floor1_u_m"), "{}", &csv[..80]);
    assert!(d.join("plots/sim-displacement.svg").exists() && d.join("plots/sim-acceleration.csv").exists());
    // The displacement plot's second panel: each floor relative to the
    // base, whose peak is a small part of the floor's own (the bearing
    // carries the motion).
    let plot = std::fs::read_to_string(d.join("plots/sim-displacement.csv")).unwrap();
    let peak_of = |label: &str| {
        plot.lines()
            .filter_map(|l| l.strip_prefix(&format!("{label},numerical,")))
            .map(|rest| rest.rsplit(',').next().unwrap().parse::<f64>().unwrap().abs())
            .fold(0.0, f64::max)
    };
    let (relative, absolute) = (peak_of("floor3 - base"), peak_of("floor3"));
    assert!(relative > 0.0 && relative < 0.2 * absolute, "floor3 - base {relative}, floor3 {absolute}");

    let out = run(
        &d,
        &[
            "study",
            "--building",
            "frame.toml",
            "--bearing",
            "bearing.toml",
            "--record",
            "loma.AT2",
            "--record",
            "imperial.AT2",
            "--theta-deg",
            "2",
            "--theta-deg",
            "5",
            "--csv",
            "study.csv",
            "--json",
            "study.json",
            "--plots",
            "plots/study",
        ],
    );
    assert!(out.contains("shear3") && !out.contains("shear4"), "{out}");
    // The ratio profiles: four lines (two records x two slopes) of three
    // floors in the acceleration panel, and as many in the shear panel.
    let plot = std::fs::read_to_string(d.join("plots/study-ratios.csv")).unwrap();
    let in_panel = |p: &str| plot.lines().filter(|l| l.contains(&format!(",numerical,{p},"))).count();
    assert_eq!((in_panel("a_iso / a_fixed"), in_panel("V_iso / V_fixed")), (12, 12), "{plot}");
    assert!(d.join("plots/study-ratios.svg").exists());
    let study = json(&d.join("study.json"));
    let rows = &study["rows"];
    assert!(all_finite(rows));
    assert_eq!(rows.as_array().unwrap().len(), 4, "two records x two slopes");
    assert!(rows[0]["peak_base_displacement_m"].is_f64(), "the CSV's name for it");
    // The paper's finding holds on this frame too: the gentler slope gives
    // lower floor accelerations (Section 5.2).
    for r in 0..2 {
        let acc3 = |k: usize| rows[k]["ratios"]["acc3"].as_f64().unwrap();
        assert!(acc3(2 * r) < acc3(2 * r + 1), "record {r}: theta 2 deg {} vs 5 deg {}", acc3(2 * r), acc3(2 * r + 1));
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Equal storeys of fixed-fixed columns (rotations held by stiff springs,
/// columns nearly massless): a shear building, whose modes are known.
fn shear_building(n: usize) -> (String, Vec<f64>) {
    let (h, m, e, i) = (0.2f64, 1.5f64, 70e9f64, 18e-11f64);
    let k = 12.0 * e * i / h.powi(3);
    let exact = (0..n)
        .map(|j| {
            2.0 * (k / m).sqrt() * ((2 * j + 1) as f64 * std::f64::consts::PI / (2.0 * (2 * n + 1) as f64)).sin()
                / (2.0 * std::f64::consts::PI)
        })
        .collect();
    (frame_toml(&vec![h; n], &vec![m; n], 1e9, 1.0), exact)
}

#[test]
fn two_and_six_storey_shear_buildings_through_simulate_and_study() {
    for n in [2usize, 6] {
        let (toml, exact) = shear_building(n);
        let d = setup(&format!("shear{n}"), &toml);
        run(
            &d,
            &[
                "simulate",
                "--building",
                "frame.toml",
                "--bearing",
                "bearing.toml",
                "--free",
                "0.02",
                "--duration-s",
                "4",
                "--json",
                "free.json",
            ],
        );
        let s = json(&d.join("free.json"));
        assert!(all_finite(&s));
        let f: Vec<f64> =
            s["fixed_base_frequencies_hz"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert_eq!(f.len(), n);
        for (j, (f, e)) in f.iter().zip(&exact).enumerate() {
            // Springs of 1e9 N m/rad against the columns' 4 E I / L = 5e2
            // N m/rad hold the joints to 5e-7 of a free turn, and the
            // columns' mass (1 kg/m^3 x 2.4e-4 m^2 x 0.2 m) is 3e-5 of a
            // floor's, which lowers the frequencies by about half that:
            // 1e-4 is above both. (Columns a thousand times lighter made
            // the eigenproblem ill-conditioned: 1.1e-4 off.)
            assert!((f - e).abs() < 1e-4 * e, "{n} storeys, mode {}: {f} Hz vs {e} Hz", j + 1);
        }
        let out = run(
            &d,
            &[
                "study",
                "--building",
                "frame.toml",
                "--bearing",
                "bearing.toml",
                "--record",
                "loma.AT2",
                "--json",
                "study.json",
            ],
        );
        assert!(out.contains(&format!("shear{n}")) && !out.contains(&format!("shear{}", n + 1)), "{out}");
        let rows = &json(&d.join("study.json"))["rows"];
        assert!(all_finite(rows));
        assert_eq!(rows[0]["ratios"].as_object().unwrap().len(), 1 + 2 * n);
        let _ = std::fs::remove_dir_all(&d);
    }
}

#[test]
fn a_wrong_file_is_named_with_its_field() {
    let d = setup("bad", &frame_toml(&[0.2, 0.2, 0.2], &[1.5, 1.5], 5e4, 2700.0));
    let out = Command::new(env!("CARGO_BIN_EXE_roller-isolation"))
        .args(["simulate", "--building", "frame.toml", "--bearing", "bearing.toml", "--free", "0.01"])
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("frame.toml") && err.contains("floor_masses") && err.contains("expected 3 floor masses"),
        "{err}"
    );
    let out = Command::new(env!("CARGO_BIN_EXE_roller-isolation"))
        .args(["simulate", "--building", "frame.toml", "--bearing", "bearing.toml"])
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn update_fits_the_frame_to_identified_frequencies() {
    // Frequencies 2 % above the frame's own: E must rise by about 4 % (the
    // frequencies go as sqrt(E)); the top mass, free too, barely moves.
    let d = setup("update", &frame_toml(&[0.2, 0.2, 0.2], &[1.5, 1.5, 1.0], 5e4, 2700.0));
    run(
        &d,
        &[
            "simulate",
            "--building",
            "frame.toml",
            "--bearing",
            "bearing.toml",
            "--free",
            "0.01",
            "--duration-s",
            "0.1",
            "--json",
            "m.json",
        ],
    );
    let f: Vec<String> = json(&d.join("m.json"))["fixed_base_frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| format!("{}", v.as_f64().unwrap() * 1.02))
        .collect();
    run(
        &d,
        &[
            "update",
            "--building",
            "frame.toml",
            "--frequencies-hz",
            &f.join(","),
            "--params",
            "E,top_mass",
            "--json",
            "u.json",
        ],
    );
    let u = json(&d.join("u.json"));
    let e = &u["changes"][0];
    let ratio = e["updated"].as_f64().unwrap() / e["initial"].as_f64().unwrap();
    assert!((ratio - 1.0404).abs() < 0.005, "E ratio {ratio}");
    assert!(u["updated_rms"].as_f64().unwrap() < 1e-4, "{u}");
    let _ = std::fs::remove_dir_all(&d);
}

/// A study of one record (two components) and one design, for `propagate`.
const STUDY: &str = r#"
[[record]]
key = "loma"
earthquakes = [1, 2]
name = "Loma Prieta 1989, Corralitos"
components = ["loma.AT2", "imperial.AT2"]

[[design]]
key = "slope5"
label = "theta = 5 deg"
theta = { value = 5.0, unit = "deg", source = "design" }
mu_r = { value = 0.0054, unit = "1", source = "calibrated" }
sliding_force = { value = 0.0, unit = "N", source = "none" }

[solver]
rtol = { value = 1e-6, unit = "1", source = "ours" }
atol = { value = 1e-9, unit = "1", source = "ours" }

[readings]
components = [1]
compression_factor = 2.0
compression_candidates = [2.0]
ub_divisor = "peak-ground-displacement-as-recorded"
shear = "elastic"
damping = "rayleigh-whole"
"#;

fn uncertainty_toml(extra: &str) -> String {
    format!(
        r#"[sampling]
method = "sobol-owen"
seed = 7
samples = 4
reason = "a test"

[[parameter]]
name = "E"
target = "building:frame.elasticity_modulus"
distribution = "normal"
unit = "GPa"
std = 0.5
source = "identified"

[[parameter]]
name = "mu_r"
target = "study:design[*].mu_r"
distribution = "uniform"
unit = "1"
half_width = 0.0004
source = "two calibrations"

[[parameter]]
name = "shear"
target = "study:readings.shear"
distribution = "choice"
values = ["elastic", "inertial"]
source = "ambiguous"
{extra}"#
    )
}

fn run_fails(dir: &Path, args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_roller-isolation")).args(args).current_dir(dir).output().unwrap();
    assert!(!out.status.success(), "{args:?} should fail");
    String::from_utf8_lossy(&out.stderr).to_string()
}

#[test]
fn propagate_shards_and_merges_on_a_two_storey_frame() {
    let d = setup("propagate", &frame_toml(&[0.3, 0.3], &[2.0, 1.5], 1.0e5, 2700.0));
    std::fs::write(d.join("study.toml"), STUDY).unwrap();
    std::fs::write(d.join("uncertainty.toml"), uncertainty_toml("")).unwrap();
    let common = [
        "propagate",
        "--building",
        "frame.toml",
        "--bearing",
        "bearing.toml",
        "--study",
        "study.toml",
        "--uncertainty",
        "uncertainty.toml",
        "--set",
        "all",
    ];
    run(&d, &[&common[..], &["--out", "whole.json", "--bands", "bands.csv"]].concat());
    for k in 1..=2 {
        run(&d, &[&common[..], &["--shard", &format!("{k}/2"), "--out", &format!("part{k}.json")]].concat());
    }
    run(&d, &["merge", "part2.json", "part1.json", "--out", "merged.json"]);
    let whole = std::fs::read(d.join("whole.json")).unwrap();
    assert_eq!(
        whole,
        std::fs::read(d.join("merged.json")).unwrap(),
        "two merged shards are the whole run, byte for byte"
    );
    let run_json = json(&d.join("whole.json"));
    assert_eq!(run_json["cases"].as_array().unwrap().len(), 4);
    assert!(all_finite(&run_json["cases"]));
    let bands = std::fs::read_to_string(d.join("bands.csv")).unwrap();
    // Two Table 1 rows per storey, then 1 + 2 + 2 cells per earthquake, two earthquakes.
    assert_eq!(bands.lines().count(), 1 + 4 + 10, "{bands}");
    assert!(bands.contains("table2/slope5/eq2/shear2,"), "{bands}");

    // Bad input: each a clear error naming what to fix.
    let e = run_fails(&d, &[&common[..], &["--shard", "3/2", "--out", "x.json"]].concat());
    assert!(e.contains("shard 3/2") && e.contains("1..=2"), "{e}");
    std::fs::write(d.join("bad.toml"), uncertainty_toml("[[parameter]]\nname = \"G\"\ntarget = \"building:frame.shear_modulus\"\ndistribution = \"normal\"\nunit = \"GPa\"\nstd = 1.0\nsource = \"x\"\n")).unwrap();
    let bad = [&common[..7], &["--uncertainty", "bad.toml", "--out", "x.json"]].concat();
    let e = run_fails(&d, &bad);
    assert!(e.contains("bad.toml") && e.contains("parameter[3] (G)") && e.contains("no key `shear_modulus`"), "{e}");
    std::fs::write(d.join("bad.toml"), uncertainty_toml("").replace("std = 0.5", "std = -0.5")).unwrap();
    let e = run_fails(&d, &bad);
    assert!(e.contains("parameter[0] (E)") && e.contains("positive"), "{e}");
    std::fs::write(d.join("bad.toml"), uncertainty_toml("").replace("half_width = 0.0004", "half_width = 0.01"))
        .unwrap();
    let e = run_fails(&d, &bad);
    assert!(e.contains("parameter[1] (mu_r)") && e.contains("physical range"), "{e}");
    assert!(!d.join("x.json").exists(), "no output after an error");
}

/// A user with nothing but the tool: `init` writes a 5-storey frame and a
/// bearing, which `simulate` and `study` run as written; `init` does not
/// overwrite them unasked.
#[test]
fn init_writes_files_that_simulate_and_study_run() {
    let d = scratch("init");
    std::fs::write(d.join("loma.AT2"), LOMA).unwrap();
    run(&d, &["init", "--storeys", "5", "--dir", "mine"]);
    let out = run(
        &d,
        &[
            "simulate",
            "--building",
            "mine/frame.toml",
            "--bearing",
            "mine/bearing.toml",
            "--free",
            "0.02",
            "--duration-s",
            "2",
        ],
    );
    assert!(out.starts_with("5 storeys"), "{out}");
    let out = run(
        &d,
        &[
            "study",
            "--building",
            "mine/frame.toml",
            "--bearing",
            "mine/bearing.toml",
            "--record",
            "loma.AT2",
            "--json",
            "s.json",
        ],
    );
    assert!(out.contains("shear5"), "{out}");
    assert!(all_finite(&json(&d.join("s.json"))));

    let again = Command::new(env!("CARGO_BIN_EXE_roller-isolation"))
        .args(["init", "--dir", "mine"])
        .current_dir(&d)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(!again.status.success() && err.contains("frame.toml exists") && err.contains("--force"), "{err}");
    assert!(std::fs::read_to_string(d.join("mine/frame.toml")).unwrap().contains("5 storeys"));
    run(&d, &["init", "--dir", "mine", "--force"]);
    assert!(std::fs::read_to_string(d.join("mine/frame.toml")).unwrap().contains("the paper's frame (Section 3.2)"));
}
