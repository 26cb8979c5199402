//! `cargo xtask emulate`: regenerates the emulated recordings in data/lab/
//! from data/lab/emulator.toml; `--check` fails if the committed files
//! differ from a fresh run.

use anyhow::Context;
use lab::{EmulatedMode, ImpactSpec, RandomBaseSpec, SensorSpec};
use params::bearing::si;
use params::lab::EmulatorFile;
use recording::Recording;

use crate::reproduce::Inputs;
use crate::{output, paths};

pub fn load() -> anyhow::Result<EmulatorFile> {
    let p = paths::data("lab/emulator.toml");
    Ok(EmulatorFile::parse(&paths::read_to_string(&p)?, &paths::shown(&p))?)
}

/// Every emulated recording, by its file name under data/lab/.
pub fn recordings(inputs: &Inputs, e: &EmulatorFile) -> anyhow::Result<Vec<(&'static str, Recording)>> {
    // The emulated frame: experimental frequencies and damping, shapes and
    // participation factors of our numerical model.
    let b = &inputs.building;
    let spec = b.frame_spec(&b.readings)?;
    let asm = spec.assemble(frame::BaseCondition::Fixed)?;
    let modes = frame::lateral_modes(&asm, &frame::solve(&asm)?, spec.storeys());
    let f = e.frame.frequency.si_positive("frame.frequency", "Hz")?;
    let fsd = e.frame.frequency_sd.si_positive("frame.frequency_sd", "Hz")?;
    let z = e.frame.damping.si_positive("frame.damping", "1")?;
    let zsd = e.frame.damping_sd.si_positive("frame.damping_sd", "1")?;
    anyhow::ensure!(modes.len() >= f.len(), "the numerical model has fewer modes than the emulator");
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
        accel_noise_m_s2: si(&e.sensors.accel_noise, "sensors.accel_noise", "m/s^2"),
        accel_resolution_m_s2: si(&e.sensors.accel_resolution, "sensors.accel_resolution", "m/s^2"),
        input_noise: si(&e.sensors.force_noise, "sensors.force_noise", "N"),
        input_resolution: si(&e.sensors.force_resolution, "sensors.force_resolution", "N"),
    };
    let fs = si(&e.impact.sample_rate, "impact.sample_rate", "Hz");
    let impact = ImpactSpec {
        duration_s: si(&e.impact.duration, "impact.duration", "s"),
        sample_rate_hz: fs,
        modes: emulated.clone(),
        impact_floor: e.impact.impact_floor,
        impact_interval_s: si(&e.impact.interval, "impact.interval", "s"),
        impact_jitter_s: si(&e.impact.jitter, "impact.jitter", "s"),
        pulse_duration_s: si(&e.impact.pulse_duration, "impact.pulse_duration", "s"),
        pulse_peak_n: si(&e.impact.pulse_peak, "impact.pulse_peak", "N"),
        pulse_peak_sd_n: si(&e.impact.pulse_peak_sd, "impact.pulse_peak_sd", "N"),
        sensors,
        seed: e.impact.seed,
    };
    let rb = &e.random_base;
    let duration = si(&rb.duration, "random_base.duration", "s");
    let band = si(&rb.band_max, "random_base.band_max", "Hz");
    let rms = si(&rb.rms, "random_base.rms", "m/s^2");
    let base = dynamics::band_limited_random(rb.seed, duration, 1.0 / fs, 0.0, band, rms);
    let random = RandomBaseSpec {
        duration_s: duration,
        sample_rate_hz: fs,
        modes: emulated,
        base_accel_m_s2: base,
        base_signal: format!("band-limited random base acceleration 0-{band} Hz, rms {rms} m/s^2, seed {}", rb.seed),
        sensors: SensorSpec { input_noise: sensors.accel_noise_m_s2, input_resolution: sensors.accel_resolution_m_s2, ..sensors },
        seed: rb.seed + 1000,
    };
    Ok(vec![("impact.mcap", lab::impact_test(&impact)), ("random-base.mcap", lab::random_base_test(&random))])
}

pub fn run(check: bool) -> anyhow::Result<()> {
    let inputs = Inputs::load()?;
    let e = load()?;
    let mut stale = Vec::new();
    for (name, rec) in recordings(&inputs, &e)? {
        let bytes = rec.to_mcap()?;
        let path = paths::data(&format!("lab/{name}"));
        if check {
            if std::fs::read(&path).ok().as_deref() != Some(bytes.as_slice()) {
                stale.push(paths::shown(&path));
            }
        } else {
            output::write_atomic(&path, &bytes).with_context(|| format!("writing {}", paths::shown(&path)))?;
            eprintln!("wrote {} ({} channels x {} samples, {:.1} MB, EMULATED)", paths::shown(&path), rec.channels.len(), rec.len(), bytes.len() as f64 / 1e6);
        }
    }
    if !stale.is_empty() {
        anyhow::bail!("emulated recordings are stale: {}; run `cargo xtask emulate` and commit data/lab/", stale.join(", "));
    }
    Ok(())
}
