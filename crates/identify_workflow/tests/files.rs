//! The identification of files with known answers: a one-storey oscillator's
//! accelerance written as an FRF file is identified at its own frequency
//! and damping; files that cannot be used are refused with the file and
//! the fix named.

use std::path::Path;

use identify_workflow::{IdentifyError, Loaded, Options, identify, load_bytes};
use recording::frf_csv::MeasuredFrf;

/// 12 Hz, 2 % damping, 1 kg: the accelerance -w^2 / (k - w^2 m + i w c),
/// on 0.25 Hz lines from 1 to 40 Hz, in (m/s^2)/N (`units` empty: a
/// header without a unit).
fn oscillator_csv(channels: &[&str], with_units: bool) -> String {
    let (f0, zeta, m) = (12.0_f64, 0.02, 1.0);
    let w0 = 2.0 * std::f64::consts::PI * f0;
    let (k, c) = (m * w0 * w0, 2.0 * zeta * m * w0);
    let freq_hz: Vec<f64> = (4..=160).map(|i| 0.25 * i as f64).collect();
    let h: Vec<(f64, f64)> = freq_hz
        .iter()
        .map(|f| {
            let w = 2.0 * std::f64::consts::PI * f;
            let (re, im) = (k - w * w * m, w * c);
            let d = re * re + im * im;
            // -w^2 / (re + i im) = -w^2 (re - i im) / d
            (-w * w * re / d, w * w * im / d)
        })
        .collect();
    let unit = if with_units { "(m/s^2)/N" } else { "" };
    MeasuredFrf {
        freq_hz,
        channels: channels.iter().map(|c| c.to_string()).collect(),
        h: channels.iter().map(|_| h.clone()).collect(),
        units: vec![unit.to_string(); channels.len()],
    }
    .to_csv()
}

fn loaded(name: &str, text: &str, options: &Options) -> Result<(String, Loaded), IdentifyError> {
    Ok((name.to_string(), load_bytes(text.as_bytes(), Path::new(name), options)?))
}

#[test]
fn a_known_oscillator_is_identified_at_its_frequency_and_damping() {
    let o = Options::default();
    let a = identify(vec![loaded("one.csv", &oscillator_csv(&["a"], true), &o).unwrap()], &o).unwrap();
    assert_eq!(a.modes.len(), 1, "{:?}", a.modes);
    let m = &a.modes[0];
    // Noise-free data of the model LSCF fits: the answer to 1e-6.
    assert!((m.frequency_hz - 12.0).abs() < 1e-6 * 12.0, "f = {}", m.frequency_hz);
    assert!((m.damping_percent - 2.0).abs() < 1e-6 * 2.0, "zeta = {} %", m.damping_percent);
    assert!(m.mpc > 0.999);
}

#[test]
fn two_files_are_averaged_and_give_a_spread() {
    let o = Options::default();
    let files = vec![
        loaded("one.csv", &oscillator_csv(&["a"], true), &o).unwrap(),
        loaded("two.csv", &oscillator_csv(&["a"], true), &o).unwrap(),
    ];
    let a = identify(files, &o).unwrap();
    assert_eq!(a.files, ["one.csv", "two.csv"]);
    assert_eq!(a.modes[0].estimates, Some((2, 2)));
    assert!(a.modes[0].frequency_sd_hz.unwrap() < 1e-9, "identical files, no spread");
}

#[test]
fn a_file_without_units_names_itself_and_the_fix() {
    let e = loaded("bare.csv", &oscillator_csv(&["a"], false), &Options::default()).unwrap_err().to_string();
    assert!(e.starts_with("bare.csv: FRF `a` has no unit") && e.contains("--unit a=(m/s^2)/N"), "{e}");
    let o = Options { units: vec![("*".into(), "(m/s^2)/N".into())], ..Options::default() };
    assert!(loaded("bare.csv", &oscillator_csv(&["a"], false), &o).is_ok());
}

#[test]
fn files_of_different_channels_are_joined_only_when_roving() {
    let o = Options::default();
    let files = || {
        vec![
            loaded("one.csv", &oscillator_csv(&["a"], true), &o).unwrap(),
            loaded("two.csv", &oscillator_csv(&["b"], true), &o).unwrap(),
        ]
    };
    let e = identify(files(), &o).unwrap_err();
    assert!(matches!(e, IdentifyError::Together(_)) && e.to_string().contains("--roving"), "{e}");
    let roving = Options { roving: true, ..Options::default() };
    let a = identify(files(), &roving).unwrap();
    assert_eq!(a.modes[0].shape.len(), 2, "one shape entry per file's output");
}

#[test]
fn a_band_outside_the_lines_is_refused() {
    let o = Options { band_hz: Some((100.0, 200.0)), ..Options::default() };
    let e = identify(vec![loaded("one.csv", &oscillator_csv(&["a"], true), &o).unwrap()], &o).unwrap_err();
    assert!(e.to_string().starts_with("one.csv: the band asked for lies outside"), "{e}");
}
