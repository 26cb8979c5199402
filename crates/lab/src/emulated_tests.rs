//! The laboratory's set-ups as `data/lab/emulator.toml` and the parameter
//! files describe them: the emulated frame (Table 1's experimental modes
//! with the numerical model's shapes), the sensors, the hammer and random
//! base tests, and the bearing's and the isolated building's tests, each
//! simulated and read through the emulated sensors. `cargo xtask emulate`
//! writes what [`recordings`] returns.

use dynamics::Method;
use model::Building;
use params::BearingFile;
use params::emulator_file::EmulatorFile;
use recording::Recording;

use crate::{EmulatedMode, ImpactSpec, LabError, RandomBaseSpec, SensorSpec};

/// Every emulated recording, by its file name under data/lab/.
pub fn recordings(
    building: &Building,
    bf: &BearingFile,
    e: &EmulatorFile,
) -> Result<Vec<(&'static str, Recording)>, LabError> {
    // The emulated frame: experimental frequencies and damping, shapes and
    // participation factors of our numerical model.
    let modes = &building.modes;
    let es = &e.si;
    let (f, fsd, z, zsd) = (&es.frequency_hz, &es.frequency_sd_hz, &es.damping, &es.damping_sd);
    if modes.len() < f.len() {
        return Err(LabError::Emulation(format!(
            "the numerical model has {} modes, fewer than the emulator's {}",
            modes.len(),
            f.len()
        )));
    }
    let emulated: Vec<EmulatedMode> = (0..f.len())
        .map(|i| EmulatedMode {
            frequency_hz: f[i],
            frequency_sd_hz: fsd[i],
            damping_ratio: z[i],
            damping_sd: zsd[i],
            shape: modes[i].floor_shape.clone(),
            participation: modes[i].participation,
        })
        .collect();
    let sensors = SensorSpec {
        accel_noise_m_s2: es.accel_noise_m_s2,
        accel_resolution_m_s2: es.accel_resolution_m_s2,
        input_noise: es.force_noise_n,
        input_resolution: es.force_resolution_n,
    };
    let fs = es.impact_sample_rate_hz;
    let impact = ImpactSpec {
        duration_s: es.impact_duration_s,
        sample_rate_hz: fs,
        modes: emulated.clone(),
        impact_floor: e.impact.impact_floor,
        impact_interval_s: es.impact_interval_s,
        impact_jitter_s: es.impact_jitter_s,
        pulse_duration_s: es.pulse_duration_s,
        pulse_peak_n: es.pulse_peak_n,
        pulse_peak_sd_n: es.pulse_peak_sd_n,
        sensors,
        seed: e.impact.seed,
    };
    let rb = &e.random_base;
    let (duration, band, rms) = (es.random_duration_s, es.random_band_max_hz, es.random_rms_m_s2);
    let base = dynamics::band_limited_random(rb.seed, duration, 1.0 / fs, 0.0, band, rms);
    let random = RandomBaseSpec {
        duration_s: duration,
        sample_rate_hz: fs,
        modes: emulated,
        base_accel_m_s2: base,
        base_signal: format!("band-limited random base acceleration 0-{band} Hz, rms {rms} m/s^2, seed {}", rb.seed),
        sensors: SensorSpec {
            input_noise: sensors.accel_noise_m_s2,
            input_resolution: sensors.accel_resolution_m_s2,
            ..sensors
        },
        seed: rb.seed + 1000,
    };
    let mut out =
        vec![("impact.mcap", crate::impact_test(&impact)), ("random-base.mcap", crate::random_base_test(&random))];
    out.extend(bearing_tests(building, bf, &sensors)?);
    Ok(out)
}

/// The bearing's and the building-on-bearings' tests (Sections 4.1, 5.1),
/// simulated with the parameters of data/bearing.toml (the paper's values)
/// and read through the emulated sensors.
fn bearing_tests(
    building: &Building,
    bf: &BearingFile,
    sensors: &SensorSpec,
) -> Result<Vec<(&'static str, Recording)>, LabError> {
    // The emulator solves the equations exactly (event-driven), as the
    // models fitted to its recordings do: their differences are the
    // sensors' noise and the models', never an integrator's.
    let method = Method::Exact;
    let mut out = single_bearing_tests(bf, sensors, method)?;
    out.extend(isolated_tests(building, bf, sensors, method)?);
    Ok(out)
}

/// An accelerometer with the emulator's noise and resolution.
fn accelerometer(
    sensors: &SensorSpec,
    name: &str,
    location: &str,
    m: crate::tests_of_bearing::Measured,
) -> crate::tests_of_bearing::Sensor {
    crate::tests_of_bearing::Sensor {
        name: name.into(),
        location: location.into(),
        measured: m,
        noise: sensors.accel_noise_m_s2,
        resolution: sensors.accel_resolution_m_s2,
    }
}

/// The generator string a recording carries.
fn generator(what: &str) -> String {
    format!(
        "{{\"test\":\"{what}\",\"parameters\":\"data/bearing.toml (paper's values)\",\"solver\":\"exact (event-driven)\"}}"
    )
}

/// The single bearing's three tests (Figs. 8-10): force-displacement
/// cycles, free vibration, harmonic base excitation.
fn single_bearing_tests(
    bf: &BearingFile,
    sensors: &SensorSpec,
    method: Method,
) -> Result<Vec<(&'static str, Recording)>, LabError> {
    use crate::tests_of_bearing::{Measured, dynamic_test, force_displacement_test};
    let b = model::from_files::characterisation_bearing(bf, &bf.readings)?;
    let fs = 500.0;
    let acc = |name: &str, location: &str, m: Measured| accelerometer(sensors, name, location, m);
    let amp = bf.si.characterisation.cycle_amplitude_m;
    let cycles = force_displacement_test(
        &b,
        amp,
        10.0,
        3,
        100.0,
        (1e-5, 1e-6),
        (0.01, 1e-3),
        generator("force-displacement cycles"),
        41,
    );

    let u0 = bf.si.characterisation.fv_initial_displacement_m;
    let one = model::equations::single_bearing(b);
    let init = dynamics::InitialState {
        u_m: nalgebra::DVector::from_element(1, u0),
        v_m_s: nalgebra::DVector::zeros(1),
        aux_m: b.d_m,
    };
    let free = dynamic_test(
        "bearing-free",
        &format!("roller bearing carrying {:.2} kg pulled to {:.0} mm and released", b.carried_mass_kg, u0 * 1e3),
        &one,
        &dynamics::GroundMotion::None,
        &init,
        bf.si.characterisation.fv_duration_s,
        fs,
        &[acc("bearing_accel", "top plate", Measured::AbsoluteAccel(0))],
        method,
        generator("bearing free vibration"),
        42,
    )?;

    let f_hz = bf.si.characterisation.fov_frequency_hz;
    let ground = dynamics::GroundMotion::Harmonic {
        amplitude_m_s2: bf.si.characterisation.fov_amplitude_m_s2,
        frequency_hz: f_hz,
        phase_rad: 0.0,
    };
    let forced = dynamic_test(
        "bearing-forced",
        &format!("roller bearing on the shaker, {f_hz} Hz harmonic base acceleration"),
        &one,
        &ground,
        &dynamics::InitialState::rest(1),
        bf.si.characterisation.fov_duration_s,
        fs,
        &[
            acc("shaker_accel", "shaker", Measured::GroundAccel),
            acc("bearing_accel", "top plate", Measured::AbsoluteAccel(0)),
        ],
        method,
        generator("bearing forced vibration"),
        43,
    )?;
    Ok(vec![("bearing-cycles.mcap", cycles), ("bearing-free.mcap", free), ("bearing-forced.mcap", forced)])
}

/// The building on bearings' two tests (Figs. 11-12): free vibration from
/// a pull, and random base excitation.
fn isolated_tests(
    building: &Building,
    bf: &BearingFile,
    sensors: &SensorSpec,
    method: Method,
) -> Result<Vec<(&'static str, Recording)>, LabError> {
    use crate::tests_of_bearing::{Measured, Sensor, dynamic_test};
    let fs = 500.0;
    let acc = |name: &str, location: &str, m: Measured| accelerometer(sensors, name, location, m);
    let readings = &bf.readings;
    let s = building.on_bearings(
        building.bearing(bf, readings)?,
        readings.isolated_damping,
        model::equations::Discretisation::Levels,
    )?;
    let n = s.mass.nrows();
    let mut floor_sensors: Vec<Sensor> = vec![acc("base_accel", "base plate", Measured::AbsoluteAccel(0))];
    for f in 1..n {
        floor_sensors.push(acc(&format!("floor{f}_accel"), &format!("floor {f}"), Measured::AbsoluteAccel(f)));
    }
    let u0i = bf.si.isolated.u0_m;
    let iso_free = dynamic_test(
        "isolated-free",
        &format!("building on roller bearings pulled to {:.0} mm and released", u0i * 1e3),
        &s,
        &dynamics::GroundMotion::None,
        &model::released(&s, u0i, bf.readings.pull),
        bf.si.isolated.fv_duration_s,
        fs,
        &floor_sensors,
        method,
        generator("building on bearings, free vibration"),
        44,
    )?;

    let dt = 1.0 / fs;
    let band_hz = bf.si.isolated.random_band_max_hz;
    let ag = dynamics::band_limited_random(
        bf.si.isolated.random_seed,
        bf.si.isolated.random_duration_s,
        dt,
        0.0,
        band_hz,
        bf.si.isolated.random_rms_m_s2,
    );
    let g = dynamics::GroundMotion::Sampled { dt_s: dt, accel_m_s2: ag };
    let mut rs = vec![acc("shaker_accel", "shaker", Measured::GroundAccel)];
    rs.extend(floor_sensors);
    let iso_rand = dynamic_test(
        "isolated-random",
        &format!("building on roller bearings, 0-{band_hz} Hz random base acceleration"),
        &s,
        &g,
        &dynamics::InitialState::rest(n),
        bf.si.isolated.random_duration_s,
        fs,
        &rs,
        method,
        generator("building on bearings, random base excitation"),
        45,
    )?;
    Ok(vec![("isolated-free.mcap", iso_free), ("isolated-random.mcap", iso_rand)])
}
