//! Tests of the fixed-base frame (Section 3.2): hammer impacts on the first
//! floor (Table 1, Figs. 3-4) and random base excitation (Fig. 5).
//!
//! The emulated structure is modal: each mode has a frequency, a damping
//! ratio and a mass-normalised shape over the four floors (and a
//! participation factor for base excitation).  For the impact test every
//! impact draws its own frequencies and damping ratios around the means
//! with the given spreads, as a real frame's do from impact to impact.

use dynamics::FirstOrderHold;
use nalgebra::{DMatrix, DVector};
use recording::{Channel, Recording, TestMeta};
use serde::Serialize;

use crate::noise::{Noise, read};

/// One mode of the emulated structure.
#[derive(Debug, Clone, Serialize)]
pub struct EmulatedMode {
    /// Natural frequency, Hz.
    pub frequency_hz: f64,
    /// Impact-to-impact standard deviation of the frequency, Hz.
    pub frequency_sd_hz: f64,
    /// Fraction of critical.
    pub damping_ratio: f64,
    /// Impact-to-impact standard deviation of the damping ratio.
    pub damping_sd: f64,
    /// Mass-normalised shape at floors 1..4, 1/sqrt(kg).
    pub shape: Vec<f64>,
    /// Participation factor phi^T M Gamma for base excitation, sqrt(kg).
    pub participation: f64,
}

/// Accelerometer and force-sensor properties.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SensorSpec {
    /// Accelerometer noise, rms, m/s^2.
    pub accel_noise_m_s2: f64,
    /// Accelerometer ADC resolution, m/s^2 per count.
    pub accel_resolution_m_s2: f64,
    /// Force (or base accelerometer) noise rms, in its unit.
    pub input_noise: f64,
    /// Force (or base accelerometer) ADC resolution, in its unit per count.
    pub input_resolution: f64,
}

/// An emulated hammer test of the frame (Section 3.2).
#[derive(Debug, Clone, Serialize)]
pub struct ImpactSpec {
    /// Length of the recording, s.
    pub duration_s: f64,
    /// Sampling rate, Hz.
    pub sample_rate_hz: f64,
    /// The frame's modes the recording is made of.
    pub modes: Vec<EmulatedMode>,
    /// Floor hit by the hammer (1-based).
    pub impact_floor: usize,
    /// Mean time between impacts, s, and its jitter (uniform +-), s.
    pub impact_interval_s: f64,
    /// Jitter of the time between impacts (uniform +-), s.
    pub impact_jitter_s: f64,
    /// Half-sine hammer pulse: duration, s; peak force mean and sd, N.
    pub pulse_duration_s: f64,
    /// Mean peak force of a hit, N.
    pub pulse_peak_n: f64,
    /// Hit-to-hit standard deviation of the peak force, N.
    pub pulse_peak_sd_n: f64,
    /// The sensors' noise and resolution.
    pub sensors: SensorSpec,
    /// Seed of every random draw of the recording.
    pub seed: u64,
}

/// Response of one mode, q'' + 2 zeta w q' + w^2 q = g(t), to a half-sine
/// g(t) = g0 sin(pi t / T) for 0 <= t <= T: fine first-order-hold steps over
/// the pulse, then the closed-form free decay.  Returns q'' at `times`
/// (relative to the pulse start).
fn modal_pulse_accel(w: f64, z: f64, g0: f64, pulse_s: f64, times: &[f64]) -> Vec<f64> {
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]);
    let b = DVector::from_row_slice(&[0.0, 1.0]);
    let sub = 200;
    let h = pulse_s / sub as f64;
    let foh = FirstOrderHold::new(&a, &b, h);
    let g = |t: f64| if (0.0..=pulse_s).contains(&t) { g0 * (std::f64::consts::PI * t / pulse_s).sin() } else { 0.0 };
    let input: Vec<f64> = (0..=sub).map(|i| g(i as f64 * h)).collect();
    let states = foh.run(&DVector::zeros(2), &input);
    let end = states.last().cloned().expect("at least one state");
    let wd = w * (1.0 - z * z).sqrt();
    times
        .iter()
        .map(|&t| {
            if t < 0.0 {
                0.0
            } else if t <= pulse_s {
                let k = ((t / h).floor() as usize).min(sub - 1);
                let s = t / h - k as f64;
                let x = &states[k] * (1.0 - s) + &states[k + 1] * s;
                g(t) - 2.0 * z * w * x[1] - w * w * x[0]
            } else {
                // Free decay from (q, q') at the end of the pulse.
                let tau = t - pulse_s;
                let (q0, v0) = (end[0], end[1]);
                let e = (-z * w * tau).exp();
                let (c, s) = ((wd * tau).cos(), (wd * tau).sin());
                let q = e * (q0 * c + (v0 + z * w * q0) / wd * s);
                let v = e * (v0 * c - (w * w * q0 + z * w * v0) / wd * s);
                -2.0 * z * w * v - w * w * q
            }
        })
        .collect()
}

/// The floor accelerometers `floor1_accel`, ... reading the true
/// accelerations `accel[floor][sample]`, m/s^2.
fn floor_channels(accel: &[Vec<f64>], s: &SensorSpec, rng: &mut Noise) -> Vec<Channel> {
    accel
        .iter()
        .enumerate()
        .map(|(fl, a)| Channel {
            name: format!("floor{}_accel", fl + 1),
            location: format!("floor {}", fl + 1),
            direction: "x".into(),
            unit: "m/s^2".into(),
            calibration: s.accel_resolution_m_s2,
            samples: a.iter().map(|v| read(*v, s.accel_noise_m_s2, s.accel_resolution_m_s2, rng)).collect(),
        })
        .collect()
}

/// The impact test: a record of `duration_s` with hammer impacts on one
/// floor, four floor accelerometers and the hammer's force.
pub fn impact_test(spec: &ImpactSpec) -> Recording {
    let fs = spec.sample_rate_hz;
    let n = (spec.duration_s * fs).round() as usize;
    let mut rng = Noise::new(spec.seed);
    let floors = spec.modes.first().map_or(0, |m| m.shape.len());
    let mut accel = vec![vec![0.0; n]; floors];
    let mut force = vec![0.0; n];
    let mut t_imp = 2.0;
    // Each impact's response is followed for 40 s (decayed by then).
    let follow = (40.0 * fs) as usize;
    while t_imp + spec.pulse_duration_s < spec.duration_s - 1.0 {
        let peak = (spec.pulse_peak_n + spec.pulse_peak_sd_n * rng.gauss()).max(0.2 * spec.pulse_peak_n);
        let i0 = (t_imp * fs).ceil() as usize;
        let i1 = (i0 + follow).min(n);
        let times: Vec<f64> = (i0..i1).map(|i| i as f64 / fs - t_imp).collect();
        for (k, &t) in times.iter().enumerate() {
            if t <= spec.pulse_duration_s {
                force[i0 + k] += peak * (std::f64::consts::PI * t / spec.pulse_duration_s).sin();
            }
        }
        for m in &spec.modes {
            let f = m.frequency_hz + m.frequency_sd_hz * rng.gauss();
            let z = (m.damping_ratio + m.damping_sd * rng.gauss()).max(1e-4);
            let w = 2.0 * std::f64::consts::PI * f;
            let g0 = m.shape[spec.impact_floor - 1] * peak;
            let qdd = modal_pulse_accel(w, z, g0, spec.pulse_duration_s, &times);
            for (fl, acc) in accel.iter_mut().enumerate() {
                for (k, q) in qdd.iter().enumerate() {
                    acc[i0 + k] += m.shape[fl] * q;
                }
            }
        }
        t_imp += spec.impact_interval_s + spec.impact_jitter_s * (2.0 * rng.uniform() - 1.0);
    }
    let s = spec.sensors;
    let mut channels = floor_channels(&accel, &s, &mut rng);
    channels.push(Channel {
        name: "hammer_force".into(),
        location: format!("floor {}", spec.impact_floor),
        direction: "x".into(),
        unit: "N".into(),
        calibration: s.input_resolution,
        samples: force.iter().map(|v| read(*v, s.input_noise, s.input_resolution, &mut rng)).collect(),
    });
    Recording {
        meta: TestMeta {
            kind: "impact".into(),
            setup: "EMULATED: fixed-base frame, hammer impacts on the first floor (Section 3.2)".into(),
            sample_rate_hz: fs,
            emulated: true,
            generator: serde_json::to_string(spec).ok(),
            seed: Some(spec.seed),
        },
        channels,
    }
}

/// An emulated random base-excitation test of the frame on a shaking table.
#[derive(Debug, Clone, Serialize)]
pub struct RandomBaseSpec {
    /// Length of the recording, s.
    pub duration_s: f64,
    /// Sampling rate, Hz.
    pub sample_rate_hz: f64,
    /// The frame's modes the response is made of.
    pub modes: Vec<EmulatedMode>,
    /// The base (shaking-table) acceleration, m/s^2, at the sample rate.
    #[serde(skip)]
    pub base_accel_m_s2: Vec<f64>,
    /// Description of the base signal (band, rms, seed), for the metadata.
    pub base_signal: String,
    /// The sensors' noise and resolution.
    pub sensors: SensorSpec,
    /// Seed of the sensor noise.
    pub seed: u64,
}

/// Random base excitation of the fixed-base frame (Fig. 5): the base
/// acceleration and the four floors' absolute accelerations.
pub fn random_base_test(spec: &RandomBaseSpec) -> Recording {
    let fs = spec.sample_rate_hz;
    let dt = 1.0 / fs;
    let ag = &spec.base_accel_m_s2;
    let floors = spec.modes.first().map_or(0, |m| m.shape.len());
    let mut abs_acc = vec![ag.clone(); floors];
    for m in &spec.modes {
        let w = 2.0 * std::f64::consts::PI * m.frequency_hz;
        let z = m.damping_ratio;
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]);
        let b = DVector::from_row_slice(&[0.0, -m.participation]);
        let states = FirstOrderHold::new(&a, &b, dt).run(&DVector::zeros(2), ag);
        for (k, x) in states.iter().enumerate() {
            let qdd = -m.participation * ag[k] - 2.0 * z * w * x[1] - w * w * x[0];
            for (fl, acc) in abs_acc.iter_mut().enumerate() {
                acc[k] += m.shape[fl] * qdd;
            }
        }
    }
    let mut rng = Noise::new(spec.seed);
    let s = spec.sensors;
    let mut channels = vec![Channel {
        name: "base_accel".into(),
        location: "base plate".into(),
        direction: "x".into(),
        unit: "m/s^2".into(),
        calibration: s.input_resolution,
        samples: ag.iter().map(|v| read(*v, s.input_noise, s.input_resolution, &mut rng)).collect(),
    }];
    channels.extend(floor_channels(&abs_acc, &s, &mut rng));
    Recording {
        meta: TestMeta {
            kind: "random-base".into(),
            setup: format!("EMULATED: fixed-base frame on the shaking table, {}", spec.base_signal),
            sample_rate_hz: fs,
            emulated: true,
            generator: serde_json::to_string(spec).ok(),
            seed: Some(spec.seed),
        },
        channels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pulse_response_matches_the_impulse_response_for_a_short_pulse() {
        // A pulse much shorter than the period acts as an impulse I = 2 g0 T / pi.
        let (w, z, g0, tp) = (2.0 * std::f64::consts::PI * 5.0, 0.01, 100.0, 1e-4);
        let impulse = 2.0 * g0 * tp / std::f64::consts::PI;
        let t: Vec<f64> = (1..100).map(|i| i as f64 * 0.01).collect();
        let qdd = modal_pulse_accel(w, z, g0, tp, &t);
        let wd = w * (1.0f64 - z * z).sqrt();
        for (ti, a) in t.iter().zip(&qdd) {
            // q = I/wd e^{-zwt} sin(wd t); q'' from the equation of motion.
            let e = (-z * w * ti).exp();
            let q = impulse / wd * e * (wd * ti).sin();
            let v = impulse * e * ((wd * ti).cos() - z * w / wd * (wd * ti).sin());
            let exact = -2.0 * z * w * v - w * w * q;
            assert!((a - exact).abs() < 2e-3 * impulse * w, "t = {ti}: {a} vs {exact}");
        }
    }

    #[test]
    fn impact_test_is_deterministic_and_labelled() {
        let spec = ImpactSpec {
            duration_s: 30.0,
            sample_rate_hz: 500.0,
            modes: vec![EmulatedMode {
                frequency_hz: 6.8,
                frequency_sd_hz: 0.02,
                damping_ratio: 0.006,
                damping_sd: 0.0003,
                shape: vec![0.2, 0.4, 0.5, 0.6],
                participation: 1.5,
            }],
            impact_floor: 1,
            impact_interval_s: 10.0,
            impact_jitter_s: 1.0,
            pulse_duration_s: 0.015,
            pulse_peak_n: 30.0,
            pulse_peak_sd_n: 5.0,
            sensors: SensorSpec {
                accel_noise_m_s2: 1e-3,
                accel_resolution_m_s2: 1e-4,
                input_noise: 1e-2,
                input_resolution: 1e-3,
            },
            seed: 3,
        };
        let a = impact_test(&spec);
        assert_eq!(a, impact_test(&spec));
        assert!(a.meta.emulated && a.meta.setup.contains("EMULATED"));
        assert_eq!(a.channels.len(), 5);
        assert_eq!(a.len(), 15000);
    }
}
