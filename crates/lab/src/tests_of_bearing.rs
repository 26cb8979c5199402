//! Tests of the bearing and of the building on bearings (Sections 4.1 and
//! 5.1): simulated with the bearing laws of Eqs. (2)-(5) and read through
//! emulated sensors.

use bearing::BearingParams;
use dynamics::{GroundMotion, InitialState, Method, Structure, simulate};
use recording::{Channel, Recording, TestMeta};

use crate::noise::{Noise, read};

/// What a channel measures.
#[derive(Debug, Clone, Copy)]
pub enum Measured {
    /// Absolute acceleration of a DOF, m/s^2.
    AbsoluteAccel(usize),
    /// The ground (shaker) acceleration, m/s^2.
    GroundAccel,
    /// Displacement of a DOF relative to the ground, m.
    Displacement(usize),
}

/// An emulated sensor.
#[derive(Debug, Clone)]
pub struct Sensor {
    /// Channel name in the recording.
    pub name: String,
    /// Where the sensor sits.
    pub location: String,
    /// What it measures.
    pub measured: Measured,
    /// Noise rms, in the measured quantity's unit.
    pub noise: f64,
    /// ADC resolution, in the measured quantity's unit per count.
    pub resolution: f64,
}

/// A dynamic test: the structure simulated with TR-BDF2 at `tol`, sampled at
/// `fs_hz`, read by the sensors with seeded noise.
#[allow(clippy::too_many_arguments)]
pub fn dynamic_test(
    kind: &str,
    setup: &str,
    structure: &Structure,
    ground: &GroundMotion,
    init: &InitialState,
    duration_s: f64,
    fs_hz: f64,
    sensors: &[Sensor],
    method: Method,
    generator: String,
    seed: u64,
) -> Result<Recording, dynamics::SolveError> {
    let n = (duration_s * fs_hz).round() as usize;
    let t: Vec<f64> = (0..=n).map(|i| i as f64 / fs_hz).collect();
    let r = simulate(structure, ground, init, &t, method, dynamics::Progress::NONE)?;
    let mut rng = Noise::new(seed);
    let channels = sensors
        .iter()
        .map(|s| {
            let unit = match s.measured {
                Measured::Displacement(_) => "m",
                _ => "m/s^2",
            };
            let samples = (0..t.len())
                .map(|i| {
                    let v = match s.measured {
                        Measured::AbsoluteAccel(d) => r.a_abs_m_s2[d][i],
                        Measured::GroundAccel => ground.accel(t[i]),
                        Measured::Displacement(d) => r.u_m[d][i],
                    };
                    read(v, s.noise, s.resolution, &mut rng)
                })
                .collect();
            Channel {
                name: s.name.clone(),
                location: s.location.clone(),
                direction: "x".into(),
                unit: unit.into(),
                calibration: s.resolution,
                samples,
            }
        })
        .collect();
    Ok(Recording {
        meta: TestMeta {
            kind: kind.into(),
            setup: format!("EMULATED: {setup}"),
            sample_rate_hz: fs_hz,
            emulated: true,
            generator: Some(generator),
            seed: Some(seed),
        },
        channels,
    })
}

/// The force-displacement characterisation (Fig. 7a, Fig. 8): the bearing
/// carrying `b.carried_mass_kg` moved by hand through `cycles` slow cycles
/// of +-`amplitude_m` (period `period_s`), an LVDT and a load cell reading
/// the displacement and the force needed: f_s + f_D + m u''.
#[allow(clippy::too_many_arguments)]
pub fn force_displacement_test(
    b: &BearingParams,
    amplitude_m: f64,
    period_s: f64,
    cycles: usize,
    fs_hz: f64,
    lvdt: (f64, f64),
    load_cell: (f64, f64),
    generator: String,
    seed: u64,
) -> Recording {
    let n = (period_s * cycles as f64 * fs_hz).round() as usize;
    let w = 2.0 * std::f64::consts::PI / period_s;
    let mut rng = Noise::new(seed);
    let mut y: f64 = 0.0;
    let mut prev = 0.0;
    let mut disp = Vec::with_capacity(n + 1);
    let mut force = Vec::with_capacity(n + 1);
    for i in 0..=n {
        let t = i as f64 / fs_hz;
        // A hand-driven cycle: a sine in displacement.
        let u = amplitude_m * (w * t).sin();
        let acc = -w * w * u;
        y = (y + (u - prev)).clamp(-b.d_m, b.d_m);
        let v = amplitude_m * w * (w * t).cos();
        let f = b.restoring_force_n(u) + b.friction_force_n(y, v) + b.carried_mass_kg * acc;
        prev = u;
        disp.push(read(u, lvdt.0, lvdt.1, &mut rng));
        force.push(read(f, load_cell.0, load_cell.1, &mut rng));
    }
    Recording {
        meta: TestMeta {
            kind: "bearing-cycles".into(),
            setup: format!(
                "EMULATED: roller bearing carrying {:.2} kg moved by hand through {cycles} cycles of +-{:.0} mm (Fig. 7a)",
                b.carried_mass_kg,
                amplitude_m * 1e3
            ),
            sample_rate_hz: fs_hz,
            emulated: true,
            generator: Some(generator),
            seed: Some(seed),
        },
        channels: vec![
            Channel {
                name: "lvdt".into(),
                location: "top plate".into(),
                direction: "x".into(),
                unit: "m".into(),
                calibration: lvdt.1,
                samples: disp,
            },
            Channel {
                name: "load_cell".into(),
                location: "top plate".into(),
                direction: "x".into(),
                unit: "N".into(),
                calibration: load_cell.1,
                samples: force,
            },
        ],
    }
}
