//! A stage's inputs are exactly what it asked its `Source` for: run on a
//! source that holds only those files, it returns the same output to the
//! byte, so nothing it used escaped the record its cache is keyed on.

use std::collections::BTreeMap;
use std::path::Path;

use pipeline::{Inputs, MemorySource};

/// Every file of the project's data/, by its name relative to data/.
fn data_files() -> BTreeMap<String, Vec<u8>> {
    fn walk(dir: &Path, base: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, base, out);
            } else {
                let rel = p.strip_prefix(base).unwrap().to_string_lossy().replace('\\', "/");
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data");
    let mut out = BTreeMap::new();
    walk(&data, &data, &mut out);
    out
}

fn load(files: BTreeMap<String, Vec<u8>>) -> Inputs {
    Inputs::load(Box::new(MemorySource::new(files)), "code-test".into()).unwrap()
}

#[test]
fn a_stage_run_on_only_what_it_asked_for_returns_the_same_output() {
    let all = data_files();
    // The stages that run in seconds; the others read through the same
    // accessors (`layout.rs` checks that no stage reaches a file otherwise).
    for name in [
        "table1_model",
        "table1_identification",
        "real_measurements",
        "bearing_characterisation",
        "performance",
        "printed_inputs",
    ] {
        let stage = pipeline::ALL.iter().find(|s| s.name == name).unwrap();
        let inputs = load(all.clone()).for_stage(stage.name);
        let full = serde_json::to_string(&(stage.run)(&inputs).unwrap()).unwrap();
        let asked = inputs.take_reads();
        assert!(!asked.is_empty(), "stage {name} asked for nothing");
        // The loaded inputs are only those the stage asked for, plus the
        // five files every `Inputs` is built from.
        let kept: BTreeMap<_, _> = all
            .iter()
            .filter(|(f, _)| {
                asked.contains(*f)
                    || ["building.toml", "bearing.toml", "study.toml", "published.toml"].contains(&f.as_str())
                    || f.starts_with("records/")
            })
            .map(|(f, b)| (f.clone(), b.clone()))
            .collect();
        assert!(kept.len() < all.len(), "stage {name} asked for every file of data/: {asked:?}");
        let narrow = load(kept);
        let again =
            (stage.run)(&narrow).unwrap_or_else(|e| panic!("stage {name} used a file it did not ask for: {e:#}"));
        let again = serde_json::to_string(&again).unwrap();
        assert!(full == again, "stage {name} used a file it did not ask for (asked: {asked:?})");
    }
}

#[test]
fn a_file_the_source_lacks_is_named_in_the_error() {
    let mut files = data_files();
    files.remove("lab/impact.mcap");
    let inputs = load(files);
    let stage = pipeline::ALL.iter().find(|s| s.name == "table1_identification").unwrap();
    let err = format!("{:#}", (stage.run)(&inputs).err().expect("table1_identification needs lab/impact.mcap"));
    assert!(err.contains("data/lab/impact.mcap") && err.contains("cargo xtask emulate"), "{err}");
}

#[test]
fn each_stage_handle_records_its_own_reads() {
    // Stages run side by side: what one reads must not reach another's record.
    let inputs = load(data_files());
    let (a, b) = (inputs.for_stage("a"), inputs.for_stage("b"));
    let _ = a.building();
    b.read_bytes("lab/impact.mcap").unwrap();
    assert!(!b.exists("no-such-file.json"));
    assert_eq!(a.take_reads().into_iter().collect::<Vec<_>>(), ["building.toml"]);
    assert_eq!(b.take_reads().into_iter().collect::<Vec<_>>(), ["lab/impact.mcap", "no-such-file.json"]);
    assert!(a.take_reads().is_empty(), "taking the record empties it");
    assert!(inputs.take_reads().is_empty(), "the loading handle read nothing through its accessors");
}
