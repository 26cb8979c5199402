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
    /// Every quantity above in SI, converted and range-checked once by
    /// [`EmulatorFile::parse`].
    #[serde(skip)]
    pub si: EmulatorSi,
}

/// `data/lab/emulator.toml` in SI ([`EmulatorFile::si`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EmulatorSi {
    /// Natural frequency of each emulated mode, Hz.
    pub frequency_hz: Vec<f64>,
    /// Its spread between impacts, Hz.
    pub frequency_sd_hz: Vec<f64>,
    /// Damping ratio of each mode (1).
    pub damping: Vec<f64>,
    /// Its spread (1).
    pub damping_sd: Vec<f64>,
    /// Accelerometer noise rms, m/s^2.
    pub accel_noise_m_s2: f64,
    /// Accelerometer resolution, m/s^2.
    pub accel_resolution_m_s2: f64,
    /// Force transducer noise rms, N.
    pub force_noise_n: f64,
    /// Force transducer resolution, N.
    pub force_resolution_n: f64,
    /// The hammer test's duration, s.
    pub impact_duration_s: f64,
    /// Its sample rate, Hz.
    pub impact_sample_rate_hz: f64,
    /// Time between impacts, s.
    pub impact_interval_s: f64,
    /// Their jitter, s.
    pub impact_jitter_s: f64,
    /// One pulse's duration, s.
    pub pulse_duration_s: f64,
    /// Its mean peak, N.
    pub pulse_peak_n: f64,
    /// The peak's spread, N.
    pub pulse_peak_sd_n: f64,
    /// The random base test's duration, s.
    pub random_duration_s: f64,
    /// Its upper frequency, Hz.
    pub random_band_max_hz: f64,
    /// Its rms acceleration, m/s^2.
    pub random_rms_m_s2: f64,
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
        let mut f: EmulatorFile =
            toml::from_str(text).map_err(|e| ParamError::Toml { origin: origin.into(), message: e.to_string() })?;
        f.si = f.to_si().map_err(|e| e.in_file(origin))?;
        Ok(f)
    }

    /// Over a screen: one conversion and range check per field, in the file's order.
    fn to_si(&self) -> Result<EmulatorSi, ParamError> {
        let f = self;
        let frequency_hz = f.frame.frequency.si_positive("frame.frequency", "Hz")?;
        let n = frequency_hz.len();
        let per_mode = |name: &str, q: &Quantity<Vec<f64>>, unit: &str| -> Result<Vec<f64>, ParamError> {
            let v = q.si_positive(name, unit)?;
            if v.len() != n {
                return Err(ParamError::Invalid {
                    field: name.into(),
                    reason: format!("needs {n} values, one per mode"),
                });
            }
            Ok(v)
        };
        let positive = |name: &str, q: &Quantity, unit: &str| q.si_positive(name, unit);
        let si = EmulatorSi {
            frequency_sd_hz: per_mode("frame.frequency_sd", &f.frame.frequency_sd, "Hz")?,
            damping: per_mode("frame.damping", &f.frame.damping, "1")?,
            damping_sd: per_mode("frame.damping_sd", &f.frame.damping_sd, "1")?,
            frequency_hz,
            accel_noise_m_s2: positive("sensors.accel_noise", &f.sensors.accel_noise, "m/s^2")?,
            accel_resolution_m_s2: positive("sensors.accel_resolution", &f.sensors.accel_resolution, "m/s^2")?,
            force_noise_n: positive("sensors.force_noise", &f.sensors.force_noise, "N")?,
            force_resolution_n: positive("sensors.force_resolution", &f.sensors.force_resolution, "N")?,
            impact_duration_s: positive("impact.duration", &f.impact.duration, "s")?,
            impact_sample_rate_hz: positive("impact.sample_rate", &f.impact.sample_rate, "Hz")?,
            impact_interval_s: positive("impact.interval", &f.impact.interval, "s")?,
            impact_jitter_s: positive("impact.jitter", &f.impact.jitter, "s")?,
            pulse_duration_s: positive("impact.pulse_duration", &f.impact.pulse_duration, "s")?,
            pulse_peak_n: positive("impact.pulse_peak", &f.impact.pulse_peak, "N")?,
            pulse_peak_sd_n: positive("impact.pulse_peak_sd", &f.impact.pulse_peak_sd, "N")?,
            random_duration_s: positive("random_base.duration", &f.random_base.duration, "s")?,
            random_band_max_hz: positive("random_base.band_max", &f.random_base.band_max, "Hz")?,
            random_rms_m_s2: positive("random_base.rms", &f.random_base.rms, "m/s^2")?,
        };
        // Sizes bounded before anything is allocated from them: 2e7
        // samples a channel (160 MB) is 80 times the paper's 516 s at
        // 500 Hz; a mistyped duration or rate gets this error, not an
        // abort allocating terabytes.
        let rate = si.impact_sample_rate_hz;
        for (name, duration_s) in
            [("impact.duration", si.impact_duration_s), ("random_base.duration", si.random_duration_s)]
        {
            let samples = duration_s * rate;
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
        Ok(si)
    }
}
