//! A parameter file with a mistake is rejected with the field and the reason.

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
fn wrong_unit_names_the_field() {
    let e = parse_with("value = 65.4, unit = \"GPa\"", "value = 65.4, unit = \"kg\"").unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("building.toml") && msg.contains("frame.elasticity_modulus") && msg.contains("`kg`"), "{msg}");
}

#[test]
fn unknown_unit_lists_the_accepted_ones() {
    let e = parse_with("unit = \"GPa\"", "unit = \"GPascal\"").unwrap_err();
    assert!(e.to_string().contains("GPa"), "{e}");
}

#[test]
fn negative_mass_is_rejected() {
    let e = parse_with("value = 2.2, unit = \"kg\"", "value = -2.2, unit = \"kg\"").unwrap_err();
    assert!(e.to_string().contains("frame.base_mass"), "{e}");
}

#[test]
fn missing_field_is_a_toml_error_naming_it() {
    let text: String = committed().lines().filter(|l| !l.starts_with("k_beta")).collect::<Vec<_>>().join("\n");
    let e = BuildingFile::parse(&text, "building.toml").unwrap_err();
    assert!(matches!(e, ParamError::Toml { .. }) && e.to_string().contains("k_beta"), "{e}");
}

#[test]
fn wrong_number_of_floor_masses() {
    let e = parse_with("[1.023, 1.5217, 1.5213]", "[1.023, 1.5217]").unwrap_err();
    assert!(e.to_string().contains("frame.floor_masses"), "{e}");
}

#[test]
fn rayleigh_anchor_out_of_range() {
    let e = parse_with("modes = [1, 2]", "modes = [1, 7]").unwrap_err();
    assert!(e.to_string().contains("readings.rayleigh.modes"), "{e}");
}

#[test]
fn nan_value_is_rejected() {
    let e = parse_with("value = 7.5e4", "value = nan").unwrap_err();
    assert!(e.to_string().contains("frame.k_beta"), "{e}");
}
