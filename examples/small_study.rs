//! A small parametric study in code: a two-storey frame, fixed and on two
//! bearing designs, under a synthetic ground motion (a decaying 2 Hz pulse
//! train, so that the example needs no record file); the ratios of Table 2,
//! isolated over fixed base, for any number of storeys.
//!
//! `cargo run --example small_study`

use roller_isolation::bearing::{BearingParams, FrictionModel};
use roller_isolation::frame::{ColumnMass, ColumnSection, FrameSpec, IsolatedDamping, LevelRestraint, Rayleigh};
use roller_isolation::model::Building;
use roller_isolation::motion::Record;
use roller_isolation::params::study_file::{ShearReading, StudyReadings, UbDivisor};
use roller_isolation::study::{Design, ParametricStudy, parametric, response_names};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let spec = FrameSpec {
        storey_heights_m: vec![0.2, 0.2],
        floor_masses_kg: vec![1.5, 1.0],
        base_mass_kg: 2.0,
        column: ColumnSection { e_pa: 70e9, i_m4: 18e-11, a_m2: 2.4e-4, mass_per_length_kg_m: 0.65 },
        restraint: LevelRestraint::Grounded { k_nm_per_rad: 5e4 },
        column_mass: ColumnMass::Lumped,
        elements_per_storey: 4,
    };
    let building = Building::new(spec, |w| Ok(Rayleigh::from_anchors(w[0], 0.01, w[1], 0.01)?))?;
    let base = BearingParams {
        theta_rad: 5f64.to_radians(),
        mu_r: 0.005,
        sliding_force_n: 0.0,
        d_m: 1.2e-3,
        carried_mass_kg: building.total_mass_kg,
        friction: FrictionModel::PreSlip,
        sliding_friction: FrictionModel::VelocityThreshold,
    };
    let designs: Vec<Design> = [5.0, 2.0]
        .iter()
        .map(|deg: &f64| Design {
            label: format!("theta {deg} deg"),
            bearing: BearingParams { theta_rad: deg.to_radians(), ..base },
        })
        .collect();
    // 20 s at 200 Hz: 2 Hz cycles of 3 m/s^2 under a decaying envelope.
    let dt = 0.005;
    let accel: Vec<f64> = (0..4000)
        .map(|i| {
            let t = i as f64 * dt;
            3.0 * (-0.2 * t).exp() * (2.0 * std::f64::consts::PI * 2.0 * t).sin()
        })
        .collect();
    let record = Record { description: "synthetic pulse train".into(), dt_s: dt, accel_m_s2: accel };
    let readings = StudyReadings {
        components: vec![1],
        compression_factor: 1.0,
        compression_candidates: vec![1.0],
        ub_divisor: UbDivisor::PeakGroundDisplacement,
        shear: ShearReading::Elastic,
        damping: IsolatedDamping::RayleighWhole,
        integrator: Default::default(),
    };
    let records = [("pulse train".into(), record)];
    let study = ParametricStudy {
        building: &building,
        damping: IsolatedDamping::RayleighWhole,
        designs: &designs,
        records: &records,
        compression: 1.0,
        readings: &readings,
        method: dynamics::Method::Exact,
    };
    let rows = parametric(&study, dynamics::Progress::NONE)?;
    println!(
        "{:<14} {}",
        "design",
        response_names(building.storeys()).iter().map(|n| format!("{n:>8}")).collect::<Vec<_>>().join("")
    );
    for r in &rows {
        println!("{:<14} {}", r.design, r.ratios.iter().map(|(_, v)| format!("{v:8.3}")).collect::<Vec<_>>().join(""));
    }
    Ok(())
}
