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

/// Both k_beta lines removed: both named at once, each with its line,
/// and nothing else (the committed file's optional fields are no problem).
#[test]
fn every_missing_field_is_named_at_once() {
    let text: String = committed().lines().filter(|l| !l.starts_with("k_beta")).collect::<Vec<_>>().join("\n");
    let e = BuildingFile::parse(&text, "building.toml").unwrap_err();
    let ParamError::Layout { problems, .. } = &e else { panic!("not a layout error: {e}") };
    assert_eq!(problems.len(), 2, "{e}");
    assert!(problems[0].contains("frame.k_beta: missing") && problems[1].contains("readings.k_beta: missing"), "{e}");
    assert!(problems.iter().all(|p| p.starts_with("line ")), "{e}");
}

/// A misspelt field and a value of the wrong type, both named.
#[test]
fn a_misspelt_field_and_a_wrong_type_are_named_together() {
    let text = committed().replacen("base_mass", "base_mas", 1).replacen(
        "elements_per_storey = 4",
        "elements_per_storey = \"four\"",
        1,
    );
    let e = BuildingFile::parse(&text, "building.toml").unwrap_err();
    let s = e.to_string();
    assert!(s.contains("frame.base_mas: unknown field") && s.contains("frame.base_mass: missing"), "{s}");
    assert!(s.contains("elements_per_storey: invalid type"), "{s}");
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

/// The committed bearing and study files with one mistake each: exactly
/// that mistake is named, with its line (the committed files carry fields
/// the templates leave out, such as `note`, which are no problem).
#[test]
fn one_mistake_in_the_committed_bearing_and_study_files_is_one_problem() {
    let read =
        |name: &str| std::fs::read_to_string(format!("{}/../../data/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let bearing = read("bearing.toml").replacen("roller_mass =", "roller_mas =", 1);
    let e = params::BearingFile::parse(&bearing, "bearing.toml").unwrap_err();
    let ParamError::Layout { problems, .. } = &e else { panic!("not a layout error: {e}") };
    assert_eq!(problems.len(), 2, "{e}");
    assert!(problems.iter().any(|p| p.starts_with("line 10: bearing.roller_mas: unknown field")), "{e}");
    assert!(problems.iter().any(|p| p.contains("bearing.roller_mass: missing")), "{e}");
    let study = read("study.toml").replacen("earthquakes = [3, 4]", "earthquakes = [3]", 1);
    let e = params::StudyFile::parse(&study, "study.toml").unwrap_err();
    let ParamError::Layout { problems, .. } = &e else { panic!("not a layout error: {e}") };
    assert_eq!(problems.len(), 1, "{e}");
    assert!(problems[0].starts_with("line 17: record[1].earthquakes: invalid length 1"), "{e}");
}

/// The files hand out SI, converted once where they are read: the
/// templates' degrees, millimetres and grams arrive in rad, m and kg.
#[test]
fn the_files_hand_out_si_values() {
    use params::template::{BEARING_TOML, STUDY_TOML};
    let b = params::BearingFile::parse(BEARING_TOML, "bearing.toml").unwrap();
    assert_eq!(b.si.bearing.theta_rad, 5.0 * std::f64::consts::PI / 180.0);
    assert_eq!(b.si.bearing.capacity_m, 70.0 * 1e-3);
    assert_eq!(b.si.bearing.d_m, 1.20 * 1e-3);
    assert_eq!(b.si.isolated.random_seed, 20140101);
    let s = params::StudyFile::parse(STUDY_TOML, "study.toml").unwrap();
    assert_eq!(s.si.designs.len(), s.design.len());
    assert_eq!(s.si.designs[0].theta_rad, s.design[0].theta.value * std::f64::consts::PI / 180.0);
    let f = BuildingFile::parse(&committed(), "building.toml").unwrap();
    assert_eq!(f.si.elasticity_modulus_pa, 65.4 * 1e9);
    assert_eq!(f.si.storey_heights_m.len(), 4);
}

/// Theta is range-checked in one place (`bearing::theta_problem`): the
/// bearing file's slope and a study design's slope get the same words.
#[test]
fn a_slope_of_50_degrees_gets_the_same_error_in_both_files() {
    use params::template::{BEARING_TOML, STUDY_TOML};
    let bearing = BEARING_TOML.replacen("theta = { value = 5.0", "theta = { value = 50.0", 1);
    let e = params::BearingFile::parse(&bearing, "bearing.toml").unwrap_err().to_string();
    assert!(STUDY_TOML.contains("theta = { value = 5.0"));
    let study = STUDY_TOML.replacen("theta = { value = 5.0", "theta = { value = 50.0", 1);
    let s = params::StudyFile::parse(&study, "study.toml").unwrap_err().to_string();
    let words = "must lie in (0, 45) deg, got 50";
    assert!(e.contains(words) && e.contains("isolated.theta"), "{e}");
    assert!(s.contains(words) && s.contains("design[0].theta"), "{s}");
}

/// A damping ratio at or above critical is a unit slip, named with its
/// index (the exact solver would otherwise sub-step it into gigabytes).
#[test]
fn a_damping_ratio_above_critical_is_refused() {
    let e = parse_with("zeta_exp = { value = [", "zeta_exp = { value = [150.0, ").unwrap_err().to_string();
    assert!(e.contains("damping.zeta_exp[0]") && e.contains("not below critical"), "{e}");
}

/// A value so large that its products overflow (1e308 kg) is refused with
/// its field, before the model sums or multiplies it into infinity.
#[test]
fn a_value_beyond_any_structure_is_refused() {
    let e = parse_with("value = 2.2, unit = \"kg\"", "value = 1e308, unit = \"kg\"").unwrap_err().to_string();
    assert!(e.contains("frame.base_mass") && e.contains("overflow"), "{e}");
}
