//! The files' values under their readings, as `model::from_files` builds
//! the frame from them.

use params::{BuildingFile, ParamError};

fn committed() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/building.toml")).unwrap()
}

fn parse_with(from: &str, to: &str) -> Result<BuildingFile, ParamError> {
    let text = committed();
    assert!(text.contains(from), "fixture text `{from}` not in building.toml");
    BuildingFile::parse(&text.replacen(from, to, 1), "building.toml")
}

#[test]
fn committed_file_parses() {
    let b = BuildingFile::parse(&committed(), "building.toml").unwrap();
    let spec = model::from_files::frame_spec(&b, &b.readings).unwrap();
    assert_eq!(spec.floor_masses_kg.len(), 4);
    assert!((spec.column.e_pa - 65.4e9).abs() < 1.0);
}

/// The column density in any unit of the reading's kind gives the same
/// frame; the paper's printed `kg/m` is taken in the reading's unit; a unit
/// of another kind is an error naming the reading (the file used to accept
/// only the printed `kg/m`, whatever the reading, and took its number as
/// written).
#[test]
fn density_units_follow_the_reading() {
    let printed = "density = { value = 1800.0, unit = \"kg/m\"";
    let mass_per_length = |text: Result<BuildingFile, ParamError>| {
        let b = text.unwrap();
        model::from_files::frame_spec(&b, &b.readings).unwrap().column.mass_per_length_kg_m
    };
    let as_printed = mass_per_length(parse_with(printed, printed));
    let in_si = mass_per_length(parse_with(printed, "density = { value = 1800.0, unit = \"kg/m^3\""));
    let in_cgs = mass_per_length(parse_with(printed, "density = { value = 1.8, unit = \"g/cm^3\""));
    assert_eq!(as_printed, in_si);
    assert!((in_cgs - in_si).abs() <= 1e-12 * in_si, "{in_cgs} vs {in_si}");
    let e = parse_with(printed, "density = { value = 1800.0, unit = \"N/m^3\"").unwrap_err().to_string();
    assert!(e.contains("frame.density") && e.contains("volumetric-kg-per-m3"), "{e}");
    let e = parse_with(printed, "density = { value = 1800.0, unit = \"g\"").unwrap_err().to_string();
    assert!(e.contains("frame.density"), "{e}");
}
