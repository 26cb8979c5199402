//! The starting files `roller-isolation init` writes: the four-storey
//! frame is the paper's, the bearing is the paper's, every other number of
//! storeys a valid frame.

use params::template::{BEARING_TOML, building_toml};
use params::{BearingFile, BuildingFile};

fn committed(name: &str) -> String {
    std::fs::read_to_string(format!("{}/../../data/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// Known answer: the four-storey template is the paper's frame, the
/// model `data/building.toml` builds under its chosen readings.
#[test]
fn the_four_storey_frame_is_the_papers() {
    let t = BuildingFile::parse(&building_toml(4).unwrap(), "template").unwrap();
    let d = BuildingFile::parse(&committed("building.toml"), "data/building.toml").unwrap();
    assert_eq!(
        model::from_files::frame_spec(&t, &t.readings).unwrap(),
        model::from_files::frame_spec(&d, &d.readings).unwrap()
    );
    let omegas = [40.0, 120.0];
    assert_eq!(
        model::from_files::rayleigh(&t, &t.readings.rayleigh, &omegas).unwrap(),
        model::from_files::rayleigh(&d, &d.readings.rayleigh, &omegas).unwrap()
    );
}

#[test]
fn every_number_of_storeys_gives_a_valid_frame() {
    for n in [2, 3, 6, 200] {
        let b = BuildingFile::parse(&building_toml(n).unwrap(), "template").unwrap();
        let spec = model::from_files::frame_spec(&b, &b.readings).unwrap();
        assert_eq!((spec.storey_heights_m.len(), spec.floor_masses_kg.len()), (n, n));
    }
    // One storey has no second lateral mode for the templates' Rayleigh damping.
    assert!(building_toml(0).is_err() && building_toml(1).is_err() && building_toml(201).is_err());
}

/// The bearing template is the paper's bearing under its building.
#[test]
fn the_bearing_is_the_papers() {
    let t = BearingFile::parse(BEARING_TOML, "template").unwrap();
    let d = BearingFile::parse(&committed("bearing.toml"), "data/bearing.toml").unwrap();
    assert_eq!(
        model::from_files::isolated_bearing(&t, &t.readings, 7.5, 2.2).unwrap(),
        model::from_files::isolated_bearing(&d, &d.readings, 7.5, 2.2).unwrap()
    );
    assert_eq!(t.readings, d.readings);
    assert_eq!(t.si.solver, d.si.solver);
    assert_eq!(t.si.bearing.capacity_m, d.si.bearing.capacity_m);
}
