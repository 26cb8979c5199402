//! `data/lab/emulator.toml`: the emulated laboratory.

use serde::Deserialize;

use crate::ParamError;
use crate::quantity::Quantity;

/// `data/lab/emulator.toml`: the emulator of the laboratory tests.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmulatorFile {
    /// `[frame]`: the emulated frame's modes.
    pub frame: EmulatedFrame,
    /// `[sensors]`: noise and resolution of the emulated sensors.
    pub sensors: Sensors,
    /// `[impact]`: the emulated hammer test.
    pub impact: Impact,
    /// `[random_base]`: the emulated random base test.
    pub random_base: RandomBase,
}

/// The emulated frame's modes.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmulatedFrame {
    /// Natural frequency of each mode.
    pub frequency: Quantity<Vec<f64>>,
    /// Its spread between impacts.
    pub frequency_sd: Quantity<Vec<f64>>,
    /// Damping ratio of each mode.
    pub damping: Quantity<Vec<f64>>,
    /// Its spread between impacts.
    pub damping_sd: Quantity<Vec<f64>>,
}

/// The emulated sensors.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensors {
    /// Accelerometer noise (rms).
    pub accel_noise: Quantity,
    /// Accelerometer resolution (quantisation step).
    pub accel_resolution: Quantity,
    /// Force cell noise (rms).
    pub force_noise: Quantity,
    /// Force cell resolution.
    pub force_resolution: Quantity,
}

/// The emulated impact test.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Impact {
    /// Length of the recording.
    pub duration: Quantity,
    /// Sampling rate.
    pub sample_rate: Quantity,
    /// The floor hit (1-based).
    pub impact_floor: usize,
    /// Mean interval between hits.
    pub interval: Quantity,
    /// Random variation of that interval.
    pub jitter: Quantity,
    /// Duration of a hammer pulse.
    pub pulse_duration: Quantity,
    /// Peak force of a pulse.
    pub pulse_peak: Quantity,
    /// Its spread between hits.
    pub pulse_peak_sd: Quantity,
    /// Seed of the emulation.
    pub seed: u64,
}

/// The emulated random base test.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomBase {
    /// Length of the recording.
    pub duration: Quantity,
    /// Upper frequency of the band-limited base acceleration.
    pub band_max: Quantity,
    /// Its rms.
    pub rms: Quantity,
    /// Seed of the emulation.
    pub seed: u64,
}

/// The most samples an emulated channel may hold.
pub const MAX_SAMPLES: f64 = 2e7;

impl EmulatorFile {
    /// Parses and validates `text`; errors name `origin` and the field.
    pub fn parse(text: &str, origin: &str) -> Result<Self, ParamError> {
        let f: EmulatorFile =
            toml::from_str(text).map_err(|e| ParamError::Toml { origin: origin.into(), message: e.to_string() })?;
        let check = || -> Result<(), ParamError> {
            let n = f.frame.frequency.si_positive("frame.frequency", "Hz")?.len();
            for (name, q) in [
                ("frame.frequency_sd", &f.frame.frequency_sd),
                ("frame.damping", &f.frame.damping),
                ("frame.damping_sd", &f.frame.damping_sd),
            ] {
                let unit = if name.contains("frequency") { "Hz" } else { "1" };
                if q.si_positive(name, unit)?.len() != n {
                    return Err(ParamError::Invalid {
                        field: name.into(),
                        reason: format!("needs {n} values, one per mode"),
                    });
                }
            }
            f.sensors.accel_noise.si_positive("sensors.accel_noise", "m/s^2")?;
            f.sensors.accel_resolution.si_positive("sensors.accel_resolution", "m/s^2")?;
            f.sensors.force_noise.si_positive("sensors.force_noise", "N")?;
            f.sensors.force_resolution.si_positive("sensors.force_resolution", "N")?;
            for (name, q, u) in [
                ("impact.duration", &f.impact.duration, "s"),
                ("impact.sample_rate", &f.impact.sample_rate, "Hz"),
                ("impact.interval", &f.impact.interval, "s"),
                ("impact.jitter", &f.impact.jitter, "s"),
                ("impact.pulse_duration", &f.impact.pulse_duration, "s"),
                ("impact.pulse_peak", &f.impact.pulse_peak, "N"),
                ("impact.pulse_peak_sd", &f.impact.pulse_peak_sd, "N"),
                ("random_base.duration", &f.random_base.duration, "s"),
                ("random_base.band_max", &f.random_base.band_max, "Hz"),
                ("random_base.rms", &f.random_base.rms, "m/s^2"),
            ] {
                q.si_positive(name, u)?;
            }
            // Sizes bounded before anything is allocated from them: 2e7
            // samples a channel (160 MB) is 80 times the paper's 516 s at
            // 500 Hz; a mistyped duration or rate gets this error, not an
            // abort allocating terabytes.
            let rate = f.impact.sample_rate.si_positive("impact.sample_rate", "Hz")?;
            for (name, q) in
                [("impact.duration", &f.impact.duration), ("random_base.duration", &f.random_base.duration)]
            {
                let samples = q.si_positive(name, "s")? * rate;
                if samples > MAX_SAMPLES {
                    return Err(ParamError::Invalid {
                        field: name.into(),
                        reason: format!(
                            "{samples:.3e} samples at impact.sample_rate = {rate} Hz, more than the {MAX_SAMPLES:.0e} a channel may hold"
                        ),
                    });
                }
            }
            if f.impact.impact_floor == 0 || f.impact.impact_floor > 4 {
                return Err(ParamError::Invalid {
                    field: "impact.impact_floor".into(),
                    reason: "must be a floor, 1..=4".into(),
                });
            }
            Ok(())
        };
        check().map_err(|e| e.in_file(origin))?;
        Ok(f)
    }
}
