//! The installed tool refuses nonsense before it runs: each case of issue
//! #26 exits with status 1 (never an abort), names the option or the file
//! and field, and writes nothing (no output, no temporary). Every run is
//! under a 4 GB address-space limit, so a user's number that sized an
//! allocation would fail here rather than grow.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A scratch directory under the system's temporary one, removed when the
/// test ends (passing or not).
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Scratch {
        let d = std::env::temp_dir().join(format!("roller-refuses-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let bin = env!("CARGO_BIN_EXE_roller-isolation");
        let st = Command::new(bin).args(["init", "--storeys", "3", "--dir"]).arg(&d).output().unwrap();
        assert!(st.status.success(), "init: {}", String::from_utf8_lossy(&st.stderr));
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data");
        std::fs::copy(
            data.join("records/LomaPrieta1989_Corralitos_RSN753/RSN753_LOMAP_CLS000.AT2"),
            d.join("loma.AT2"),
        )
        .unwrap();
        std::fs::copy(data.join("measured/ladisk_lvm_read_impact_F_2acc/impact_hit1.csv"), d.join("hit.csv")).unwrap();
        Scratch(d)
    }

    /// Runs the tool in the directory under the memory limit.
    fn run(&self, args: &[&str]) -> Output {
        let bin = env!("CARGO_BIN_EXE_roller-isolation");
        let quoted: Vec<String> = args.iter().map(|a| format!("'{a}'")).collect();
        Command::new("sh")
            .arg("-c")
            .arg(format!("ulimit -v 4000000; exec '{bin}' {}", quoted.join(" ")))
            .current_dir(&self.0)
            .output()
            .unwrap()
    }

    /// The files in the directory, names only, sorted.
    fn files(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().to_string())
            .collect();
        v.sort();
        v
    }

    /// Runs `args`, expects a refusal whose message holds every one of
    /// `parts`, and that the directory holds the same files afterwards.
    fn refuses(&self, args: &[&str], parts: &[&str]) {
        let before = self.files();
        let out = self.run(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: status {:?}, expected 1:\n{err}", out.status);
        for p in parts {
            assert!(err.contains(p), "{args:?}: the error lacks `{p}`:\n{err}");
        }
        assert_eq!(self.files(), before, "{args:?} left files behind");
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

const SIM: [&str; 5] = ["simulate", "--building", "frame.toml", "--bearing", "bearing.toml"];

fn sim<'a>(more: &[&'a str]) -> Vec<&'a str> {
    SIM.iter().copied().chain(more.iter().copied()).collect()
}

#[test]
fn durations_compressions_and_bands_are_checked_before_any_work() {
    let s = Scratch::new("simulate");
    // Was an abort (a 400 GB allocation).
    s.refuses(&sim(&["--record", "loma.AT2", "--duration-s", "1e9", "--csv", "h.csv"]), &["--duration-s", "samples"]);
    // Were one all-zero sample with exit status 0.
    s.refuses(&sim(&["--record", "loma.AT2", "--duration-s=-1", "--json", "p.json"]), &["--duration-s -1"]);
    s.refuses(&sim(&["--record", "loma.AT2", "--duration-s", "0.001"]), &["--duration-s 0.001", "one step"]);
    s.refuses(&sim(&["--record", "loma.AT2", "--compression", "1e9"]), &["--compression", "at most"]);
    s.refuses(&sim(&["--harmonic", "3:1", "--compression", "2"]), &["--compression", "--record only"]);
    // An empty band, and bands above what the 0.002 s output step carries.
    s.refuses(&sim(&["--random", "0.01:0.5", "--duration-s", "2"]), &["--random 0.01:0.5", "1/duration"]);
    s.refuses(&sim(&["--random", "1000:0.5"]), &["--random 1000:0.5", "250 Hz"]);
    s.refuses(&sim(&["--harmonic", "1e6:1"]), &["--harmonic 1e6:1", "250 Hz"]);
    s.refuses(&sim(&["--free", "0"]), &["--free 0"]);
}

#[test]
fn outputs_are_refused_when_they_collide_or_are_directories() {
    let s = Scratch::new("outputs");
    s.refuses(&sim(&["--free", "0.01", "--csv", "x", "--json", "x"]), &["--csv and --json both write x"]);
    std::fs::create_dir(s.0.join("good")).unwrap();
    s.refuses(&sim(&["--free", "0.01", "--csv", "good"]), &["--csv good", "is a directory"]);
    // A directory given to --plots takes the figures inside it.
    let out = s.run(&sim(&["--free", "0.01", "--duration-s", "1", "--plots", "good/"]));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let inside: Vec<String> = std::fs::read_dir(s.0.join("good"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect();
    assert!(inside.iter().any(|f| f == "simulate-displacement.svg"), "{inside:?}");
    assert!(!s.files().iter().any(|f| f.ends_with(".svg") || f.ends_with(".tmp")), "{:?}", s.files());
}

#[test]
fn file_fields_name_the_file_and_the_field() {
    let s = Scratch::new("fields");
    let text = std::fs::read_to_string(s.0.join("bearing.toml")).unwrap();
    let isolated = text.find("[isolated]").unwrap();
    let at = isolated + text[isolated..].find("theta = { value = ").unwrap();
    let end = at + text[at..].find(',').unwrap();
    std::fs::write(s.0.join("steep.toml"), format!("{}theta = {{ value = 80.0{}", &text[..at], &text[end..])).unwrap();
    s.refuses(
        &["simulate", "--building", "frame.toml", "--bearing", "steep.toml", "--free", "0.01"],
        &["steep.toml", "isolated.theta", "(0, 45) deg"],
    );
}

#[test]
fn study_takes_negative_numbers_as_values_and_refuses_them() {
    let s = Scratch::new("study");
    let study = ["study", "--building", "frame.toml", "--bearing", "bearing.toml", "--record", "loma.AT2"];
    let with = |more: &[&'static str]| -> Vec<&str> { study.iter().copied().chain(more.iter().copied()).collect() };
    s.refuses(&with(&["--theta-deg", "-3"]), &["theta", "(0, 45) deg"]);
    s.refuses(&with(&["--mu-r", "-1"]), &["mu_r"]);
    s.refuses(&with(&["--compression", "1e9"]), &["--compression", "loma.AT2"]);
}

#[test]
fn update_refuses_targets_no_frame_has_and_warns_of_what_it_cannot_fit() {
    let s = Scratch::new("update");
    let up = |f: &'static str| vec!["update", "--building", "frame.toml", "--frequencies-hz", f];
    s.refuses(&up("30,20,10"), &["--frequencies-hz", "20 Hz follows 30 Hz"]);
    s.refuses(&up("8,24,35,40,50"), &["5 frequencies", "3 storeys"]);
    // Frequencies the frame's E alone cannot reach: warned, and refused under --strict.
    let mut strict = up("2,30,31");
    let warned = s.run(&strict);
    assert!(warned.status.success(), "{}", String::from_utf8_lossy(&warned.stderr));
    assert!(
        String::from_utf8_lossy(&warned.stdout).contains("warning:"),
        "{}",
        String::from_utf8_lossy(&warned.stdout)
    );
    strict.push("--strict");
    s.refuses(&strict, &["--strict", "not trustworthy"]);
}

#[test]
fn propagate_refuses_bands_of_a_shard_before_running_it() {
    let s = Scratch::new("propagate");
    let files = ["--building", "frame.toml", "--bearing", "bearing.toml", "--study", "study.toml"];
    let args: Vec<&str> = std::iter::once("propagate")
        .chain(files)
        .chain(["--uncertainty", "uncertainty.toml", "--shard", "1/4", "--out", "p.json", "--bands", "b.csv"])
        .collect();
    s.refuses(&args, &["--bands", "--shard 1/4"]);
}

#[test]
fn identify_refuses_zero_modes_and_unknown_unit_channels() {
    let s = Scratch::new("identify");
    s.refuses(&["identify", "hit.csv", "--modes", "0"], &["--modes 0"]);
    s.refuses(&["identify", "hit.csv", "--unit", "forc=N"], &["--unit forc=N", "no channel `forc`", "force"]);
    s.refuses(&["identify", "hit.csv", "--blocks", "3"], &["--blocks 3", "at least 10 blocks"]);
    // A geometry whose channels match none of the test's names the file and
    // the test's channels.
    std::fs::write(
        s.0.join("geometry.toml"),
        "[[node]]\nname = \"top\"\nx_m = 0.0\nz_m = 1.0\n[[channel]]\nname = \"roof*\"\nnodes = [\"top\"]\ndirection = \"x\"\n",
    )
    .unwrap();
    s.refuses(
        &["identify", "hit.csv", "--plots", "p", "--geometry", "geometry.toml"],
        &["geometry.toml", "no [[channel]] name matches"],
    );
}

/// `--format json`: the error as one JSON object on stderr, with its code,
/// file, line and option, for a script to act on; a usage error too.
#[test]
fn errors_as_json_name_code_file_line_and_option() {
    let s = Scratch::new("json");
    let frame = std::fs::read_to_string(s.0.join("frame.toml")).unwrap().replacen("base_mass =", "base_mas =", 1);
    std::fs::write(s.0.join("frame.toml"), frame).unwrap();
    let json = |args: &[&str]| -> (i32, serde_json::Value) {
        let out = s.run(args);
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        let v: serde_json::Value = serde_json::from_str(err.trim()).unwrap_or_else(|e| panic!("not JSON ({e}): {err}"));
        (out.status.code().unwrap_or(-1), v)
    };
    let (code, v) = json(&[
        "simulate",
        "--building",
        "frame.toml",
        "--bearing",
        "bearing.toml",
        "--free",
        "0.02",
        "--format",
        "json",
    ]);
    assert_eq!(code, 1);
    let e = &v["error"];
    assert_eq!(e["code"], "layout", "{v}");
    assert!(e["file"].as_str().unwrap().ends_with("frame.toml"), "{v}");
    assert_eq!(e["problems"].as_array().unwrap().len(), 2, "{v}");
    assert!(e["line"].as_u64().is_some(), "{v}");
    let (code, v) = json(&["simulate", "--bogus", "--format=json"]);
    assert_eq!((code, v["error"]["code"].as_str()), (2, Some("usage")), "{v}");
    // An option's own check names the option.
    std::fs::write(
        s.0.join("frame.toml"),
        std::fs::read_to_string(s.0.join("frame.toml")).unwrap().replacen("base_mas =", "base_mass =", 1),
    )
    .unwrap();
    let (code, v) = json(&[
        "simulate",
        "--building",
        "frame.toml",
        "--bearing",
        "bearing.toml",
        "--record",
        "loma.AT2",
        "--duration-s=-1",
        "--format",
        "json",
    ]);
    assert_eq!(code, 1);
    assert_eq!(v["error"]["option"], "--duration-s", "{v}");
}

impl Scratch {
    /// Every file's name and bytes, sorted by name.
    fn contents(&self) -> Vec<(String, Vec<u8>)> {
        self.files()
            .into_iter()
            .filter(|f| self.0.join(f).is_file())
            .map(|f| {
                let b = std::fs::read(self.0.join(&f)).unwrap();
                (f, b)
            })
            .collect()
    }

    /// [`Scratch::refuses`], and every file keeps its bytes.
    fn refuses_unchanged(&self, args: &[&str], parts: &[&str]) {
        let before = self.contents();
        self.refuses(args, parts);
        assert!(self.contents() == before, "{args:?} changed a file");
    }
}

/// One row per defect class found by the adversarial review: the defect's
/// own input and a variation, each ending in one clear error (status 1,
/// never a panic's 101), naming the field or file, with every file as it
/// was and no temporary left.
#[test]
fn malformed_files_end_in_an_error_not_a_panic() {
    let s = Scratch::new("panics");
    // An empty storey list panicked with an overflow in the frame's checks.
    let frame = std::fs::read_to_string(s.0.join("frame.toml")).unwrap();
    let line = frame.lines().find(|l| l.starts_with("storey_heights")).expect("the template's storey heights");
    let unit = &line[line.find("unit").unwrap()..];
    std::fs::write(s.0.join("empty.toml"), frame.replace(line, &format!("storey_heights = {{ value = [], {unit}")))
        .unwrap();
    let empty = ["simulate", "--building", "empty.toml", "--bearing", "bearing.toml", "--free", "0.01"];
    s.refuses_unchanged(&empty, &["empty.toml", "frame.storey_heights", "no storey"]);
    let update = ["update", "--building", "empty.toml", "--frequencies-hz", "6.8"];
    s.refuses_unchanged(&update, &["frame.storey_heights"]);
    // An AT2 record of no samples panicked in `simulate`; one sample spans no time either.
    let rec = std::fs::read_to_string(s.0.join("loma.AT2")).unwrap();
    let head: Vec<&str> = rec.lines().take(3).collect();
    for (name, npts) in [("zero.AT2", "0"), ("one.AT2", "1")] {
        let body = if npts == "0" { "" } else { "  .1E-02\n" };
        std::fs::write(s.0.join(name), format!("{}\nNPTS=   {npts}, DT=   .0050 SEC\n{body}", head.join("\n")))
            .unwrap();
        s.refuses_unchanged(&sim(&["--record", name]), &[name, "NPTS", "at least two samples"]);
    }
}

#[test]
fn special_files_are_refused_by_type() {
    let s = Scratch::new("special");
    // /dev/zero was read to 4.2 GB before failing; a FIFO blocked forever.
    s.refuses_unchanged(&["identify", "/dev/zero"], &["/dev/zero", "not a regular file"]);
    s.refuses_unchanged(&sim(&["--record", "/dev/zero"]), &["/dev/zero", "not a regular file"]);
    let st = Command::new("mkfifo").arg(s.0.join("fifo.csv")).status().unwrap();
    assert!(st.success());
    s.refuses_unchanged(&["identify", "fifo.csv"], &["fifo.csv", "not a regular file"]);
    s.refuses_unchanged(
        &["simulate", "--building", "fifo.csv", "--bearing", "bearing.toml", "--free", "0.01"],
        &["fifo.csv"],
    );
}

#[test]
fn no_output_is_written_over_an_input() {
    let s = Scratch::new("inputs");
    // The recording replaced by its own table.
    s.refuses_unchanged(&["identify", "hit.csv", "--json", "hit.csv"], &["hit.csv is an input"]);
    // Before any work: no identification is run (it warned, then refused).
    let early = s.run(&["identify", "hit.csv", "--json", "hit.csv"]);
    let said = String::from_utf8_lossy(&early.stderr);
    assert!(said.starts_with("error: --json: hit.csv is an input"), "{said}");
    // Through a symbolic and a hard link to it.
    std::os::unix::fs::symlink(s.0.join("hit.csv"), s.0.join("soft.json")).unwrap();
    std::fs::hard_link(s.0.join("hit.csv"), s.0.join("hard.json")).unwrap();
    s.refuses_unchanged(&["identify", "hit.csv", "--json", "soft.json"], &["soft.json is an input", "hit.csv"]);
    s.refuses_unchanged(&["identify", "hit.csv", "--json", "hard.json"], &["hard.json is an input"]);
    // The frame file replaced by the histories.
    s.refuses_unchanged(
        &sim(&["--free", "0.01", "--duration-s", "1", "--csv", "frame.toml"]),
        &["frame.toml is an input"],
    );
    // The record replaced by the study's table.
    let study = ["study", "--building", "frame.toml", "--bearing", "bearing.toml", "--record", "loma.AT2"];
    let mut onto_record = study.to_vec();
    onto_record.extend(["--theta-deg", "5", "--csv", "loma.AT2"]);
    s.refuses_unchanged(&onto_record, &["loma.AT2 is an input"]);
    // `update --write` onto its own frame needs --overwrite.
    let targets = ["update", "--building", "frame.toml", "--params", "E", "--frequencies-hz"];
    let mut write = targets.to_vec();
    write.extend(["2.5", "--write", "frame.toml"]);
    s.refuses_unchanged(&write, &["frame.toml is an input", "--overwrite"]);
}

/// One frequency cannot determine three parameters: `--strict` fails, and
/// no parameter is reported determined with a standard error the data
/// cannot give (it was three at 0.000 %, exit 0).
#[test]
fn an_update_with_fewer_frequencies_than_parameters_is_not_trusted() {
    let s = Scratch::new("underdetermined");
    let args = ["update", "--building", "frame.toml", "--frequencies-hz", "2.5", "--params", "E,k_beta,top_mass"];
    let mut strict = args.to_vec();
    strict.push("--strict");
    s.refuses_unchanged(&strict, &["--strict", "not trustworthy"]);
    let out = s.run(&args);
    let table = String::from_utf8_lossy(&out.stdout);
    let said = format!("{table}{}", String::from_utf8_lossy(&out.stderr));
    assert!(said.contains("is not determined by these frequencies"), "{said}");
    let determined = table.lines().filter(|l| l.trim_end().ends_with("  yes")).count();
    assert!(determined <= 1, "one frequency determines at most one parameter:\n{table}");
}

/// A record named with a comma and a quote: `study --csv` writes one field
/// for it, quoted and with the quote doubled (it wrote 13 fields under a
/// header of 12).
#[test]
fn csv_outputs_quote_what_needs_it() {
    let s = Scratch::new("quoting");
    std::fs::copy(s.0.join("loma.AT2"), s.0.join("rec,\"x\".AT2")).unwrap();
    let args = ["study", "--building", "frame.toml", "--bearing", "bearing.toml", "--record", "rec,\"x\".AT2"];
    let mut args = args.to_vec();
    args.extend(["--theta-deg", "5", "--csv", "s.csv"]);
    let out = s.run(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(s.0.join("s.csv")).unwrap();
    let row = text.lines().nth(1).unwrap();
    assert!(row.starts_with("\"rec,\"\"x\"\".AT2\","), "{row}");
}

/// Work bounded before it starts, and options that said nothing: each
/// now one clear error (a 2000-storey frame asked for 4.6 GB; a sliding
/// force of 1e9 N for 418 GB; `--channels` matching nothing used every
/// channel; `--params E,E` listed E twice; `init --storeys 1` wrote files
/// its own commands refused; an all-zero record gave NaN ratios).
#[test]
fn sizes_and_options_are_bounded_before_any_work() {
    let s = Scratch::new("bounds");
    let frame = std::fs::read_to_string(s.0.join("frame.toml")).unwrap();
    let heights = frame.lines().find(|l| l.starts_with("storey_heights")).unwrap();
    let masses = frame.lines().find(|l| l.starts_with("floor_masses")).unwrap();
    let many = |n: usize, v: f64| vec![v.to_string(); n].join(", ");
    let unit = |l: &str| l[l.find("unit").unwrap()..].to_string();
    let tall = frame
        .replace(heights, &format!("storey_heights = {{ value = [{}], {}", many(2000, 0.194), unit(heights)))
        .replace(masses, &format!("floor_masses = {{ value = [{}], {}", many(1999, 1.5), unit(masses)));
    std::fs::write(s.0.join("tall.toml"), tall).unwrap();
    s.refuses_unchanged(
        &["simulate", "--building", "tall.toml", "--bearing", "bearing.toml", "--free", "0.01"],
        &["tall.toml", "frame.storey_heights", "2000 storeys", "200"],
    );
    let study = ["study", "--building", "frame.toml", "--bearing", "bearing.toml", "--record", "loma.AT2"];
    let mut heavy = study.to_vec();
    heavy.extend(["--sliding-force-n", "1e9"]);
    s.refuses_unchanged(&heavy, &["sliding_force", "carried weight"]);
    s.refuses_unchanged(&["identify", "hit.csv", "--channels", "zzz*"], &["--channels `zzz*`", "acc_m_1"]);
    // The same test twice gave standard deviations of 0.0000 over "2/2".
    std::fs::copy(s.0.join("hit.csv"), s.0.join("copy.csv")).unwrap();
    s.refuses_unchanged(&["identify", "hit.csv", "hit.csv"], &["hit.csv and hit.csv hold the same bytes"]);
    s.refuses_unchanged(&["identify", "hit.csv", "copy.csv"], &["hit.csv and copy.csv hold the same bytes"]);
    // A stabilisation sweep to order 100,000 ran silently past 120 s.
    s.refuses_unchanged(&["identify", "hit.csv", "--max-order", "100000"], &["--max-order 100000", "400"]);
    s.refuses_unchanged(
        &["update", "--building", "frame.toml", "--frequencies-hz", "2.5", "--params", "E,E"],
        &["--params", "`E` is named twice"],
    );
    s.refuses_unchanged(&["init", "--storeys", "1", "--dir", "one"], &["storeys", "2 to 200"]);
    let rec = std::fs::read_to_string(s.0.join("loma.AT2")).unwrap();
    let zero: String = rec
        .lines()
        .enumerate()
        .map(|(i, l)| if i < 4 { l.to_string() } else { l.split_whitespace().map(|_| " 0.0").collect::<String>() })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(s.0.join("still.AT2"), zero).unwrap();
    let mut still = study.to_vec();
    still[6] = "still.AT2";
    s.refuses_unchanged(&still, &["still.AT2", "every acceleration is zero"]);
    let out = s.run(&sim(&["--record", "still.AT2", "--duration-s", "1", "--json", "still.json"]));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json = std::fs::read_to_string(s.0.join("still.json")).unwrap();
    assert!(json.contains("every acceleration is zero"), "the warning reaches the JSON:\n{json}");
}

/// SIGINT while `simulate --csv` writes its histories: the command exits
/// 130 and leaves no temporary (it left a 29 MB `.h.csv.NNNN.tmp`). The
/// histories of 2000 s at 500 Hz are some 100 MB, so their temporary is
/// on disk for many milliseconds: the test polls for it and interrupts.
#[test]
fn an_interrupted_write_leaves_no_temporary() {
    let s = Scratch::new("interrupt");
    let bin = env!("CARGO_BIN_EXE_roller-isolation");
    let mut child = Command::new(bin)
        .args(["simulate", "--building", "frame.toml", "--bearing", "bearing.toml", "--record", "loma.AT2"])
        .args(["--duration-s", "2000", "--csv", "h.csv"])
        .current_dir(&s.0)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    let seen = loop {
        if s.files().iter().any(|f| f.ends_with(".tmp")) {
            break true;
        }
        if child.try_wait().unwrap().is_some() || start.elapsed().as_secs() > 120 {
            break false;
        }
        std::thread::sleep(std::time::Duration::from_micros(200));
    };
    assert!(seen, "the histories' temporary was never seen on disk");
    let st = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(st.success());
    let status = child.wait().unwrap();
    // 130 from the handler; 0 if the run ended before the signal landed.
    assert!(matches!(status.code(), Some(130) | Some(0)), "{status:?}");
    // The signal may land after the rename: then h.csv is whole, never half.
    assert!(!s.files().iter().any(|f| f.ends_with(".tmp")), "{:?}", s.files());
}

/// Heights in metres labelled mm build a frame of 0.1-1 MHz: a warning
/// names the file and the likely cause (it ran without a word).
#[test]
fn an_implausible_frame_is_warned_of() {
    let s = Scratch::new("plausible");
    let frame = std::fs::read_to_string(s.0.join("frame.toml")).unwrap();
    let line = frame.lines().find(|l| l.starts_with("storey_heights")).unwrap();
    std::fs::write(s.0.join("mm.toml"), frame.replace(line, &line.replace("unit = \"m\"", "unit = \"mm\""))).unwrap();
    let out = s.run(&[
        "simulate",
        "--building",
        "mm.toml",
        "--bearing",
        "bearing.toml",
        "--free",
        "0.01",
        "--duration-s",
        "0.1",
    ]);
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(said.contains("warning: mm.toml") && said.contains("check the units"), "{said}");
    assert!(said.contains("frame.storey_heights runs from"), "the field is named: {said}");
    // One floor's mass in grams among kilograms (1023 "kg"): the spread
    // within the file is named, in the error of the run it breaks too.
    let masses = frame.lines().find(|l| l.starts_with("floor_masses")).unwrap();
    let grams = masses.replacen("1.023", "1023000.0", 1);
    std::fs::write(s.0.join("g.toml"), frame.replace(masses, &grams)).unwrap();
    let out = s.run(&[
        "simulate",
        "--building",
        "g.toml",
        "--bearing",
        "bearing.toml",
        "--free",
        "0.01",
        "--duration-s",
        "0.1",
    ]);
    let said = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(said.contains("warning: g.toml: frame.floor_masses spans a factor of"), "{said}");
}

/// A response channel that never moves is warned of: its mode-shape
/// components would read as a node (it was used silently).
#[test]
fn a_constant_channel_is_warned_of() {
    let s = Scratch::new("constant");
    let text = std::fs::read_to_string(s.0.join("hit.csv")).unwrap();
    let flat: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            let mut f: Vec<&str> = l.split(',').collect();
            if i > 0 && !l.starts_with('#') && f.len() == 4 {
                f[3] = "0.0";
            }
            f.join(",")
        })
        .collect();
    std::fs::write(s.0.join("flat.csv"), flat.join("\n")).unwrap();
    let out = s.run(&["identify", "flat.csv"]);
    let said = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(said.contains("flat.csv: channel `acc_m_2` is constant"), "{said}");
}
