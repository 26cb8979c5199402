//! Raw experimental series: one recording per test, one channel per
//! sensor, in MCAP (what the pipeline reads) or CSV (what acquisition
//! software often writes), and measured FRFs as CSV ([`frf_csv`]).  The format
//! is documented in `data/lab/FORMAT.md`.
//!
//! The types and their checks are here; the codecs are `mcap_codec` and
//! `csv_codec`, each a set of `Recording` methods.
//!
//! Takes and returns bytes and text; opens no file.

#![warn(missing_docs)]

mod csv_codec;
pub mod frf_csv;
mod mcap_codec;
pub mod units;

pub use csv_codec::LabSeries;
pub use mcap_codec::samples_per_message;

use serde::{Deserialize, Serialize};

/// What a test was, and how it was recorded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestMeta {
    /// `impact`, `random-base`, `bearing-cycles`, `bearing-free`, `bearing-forced`,
    /// `isolated-free`, `isolated-random`, or anything a user names.
    pub kind: String,
    /// Free text: the set-up (which structure, which base condition).
    pub setup: String,
    /// Sampling rate, Hz.
    pub sample_rate_hz: f64,
    /// True for a recording produced by the emulator, not by sensors.
    pub emulated: bool,
    /// For an emulated recording: the generator and its parameters (JSON).
    pub generator: Option<String>,
    /// For an emulated recording: the seed of its randomness.
    pub seed: Option<u64>,
}

/// One sensor's series.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Channel {
    /// `floor1_accel`, `hammer_force`, `base_accel`, `lvdt`, `load_cell`, ...
    pub name: String,
    /// Where: `floor 1`, `base plate`, `hammer`, ...
    pub location: String,
    /// `x` (the paper's direction of the modal tests) or other.
    pub direction: String,
    /// SI unit of the samples: `m/s^2`, `N`, `m`.
    pub unit: String,
    /// Sensor calibration: physical units per ADC count (the resolution).
    pub calibration: f64,
    /// The samples, in `unit`, at the test's sample rate.
    pub samples: Vec<f64>,
}

/// A test's series: what the test was, and every channel at one rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Recording {
    /// What the test was.
    pub meta: TestMeta,
    /// Its channels, all of one length.
    pub channels: Vec<Channel>,
}

/// A recording that cannot be used, with what a user needs to fix it.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum RecordingError {
    /// Not a readable MCAP file.
    #[error("{origin}: not a readable MCAP file (truncated or damaged?): {message}")]
    Mcap {
        /// The file.
        origin: String,
        /// The MCAP reader's message.
        message: String,
    },
    /// The MCAP file has no `test` metadata.
    #[error("{origin}: no `test` metadata record (kind, setup, sample rate)")]
    NoMetadata {
        /// The file.
        origin: String,
    },
    /// A metadata value is missing or invalid.
    #[error("{origin}: metadata `{key}`: {reason}")]
    BadMetadata {
        /// The file.
        origin: String,
        /// The metadata key.
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// A channel the analysis needs is not in the file.
    #[error("{origin}: channel `{channel}` is missing (channels present: {present})")]
    MissingChannel {
        /// The file.
        origin: String,
        /// The channel.
        channel: String,
        /// The channels the file has.
        present: String,
    },
    /// Two channels have the same name.
    #[error("{origin}: channel `{channel}` appears twice")]
    DuplicateChannel {
        /// The file.
        origin: String,
        /// The channel.
        channel: String,
    },
    /// A CSV channel has no unit.
    #[error(
        "{origin}: channel `{channel}` has no unit: write it in the CSV header as `{channel} [UNIT]` (for example `{channel} [N]` or `{channel} [m/s^2]`) or pass `--unit {channel}=UNIT`; accepted units: {accepted}"
    )]
    MissingUnit {
        /// The file.
        origin: String,
        /// The channel.
        channel: String,
        /// The units accepted.
        accepted: String,
    },
    /// A channel's unit is given twice, differently.
    #[error("{origin}: channel `{channel}` has unit `{unit}` in the header and `{given}` from --unit: give one")]
    UnitConflict {
        /// The file.
        origin: String,
        /// The channel.
        channel: String,
        /// The unit found.
        unit: String,
        /// The unit given on the command line.
        given: String,
    },
    /// A unit that is not one of the accepted SI units.
    #[error("{origin}: channel `{channel}` has unit `{unit}`, which is not one of {accepted}")]
    UnknownUnit {
        /// The file.
        origin: String,
        /// The channel.
        channel: String,
        /// The unit found.
        unit: String,
        /// The units accepted.
        accepted: String,
    },
    /// A channel in another unit than the analysis needs.
    #[error("{origin}: channel `{channel}` has unit `{unit}`, expected `{expected}`")]
    WrongUnit {
        /// The file.
        origin: String,
        /// The channel.
        channel: String,
        /// The unit found.
        unit: String,
        /// The unit the analysis needs.
        expected: String,
    },
    /// A sample that is not a finite number.
    #[error("{origin}: channel `{channel}`, sample {index} (t = {time_s} s): {value} is not a finite number")]
    NotFinite {
        /// The file.
        origin: String,
        /// The channel.
        channel: String,
        /// The sample (or message) index, 0-based.
        index: usize,
        /// Its time, s.
        time_s: f64,
        /// The value as written.
        value: String,
    },
    /// Timestamps that do not increase.
    #[error("{origin}: channel `{channel}`, sample {index}: time {time_s} s does not follow {previous_s} s")]
    NonMonotonic {
        /// The file.
        origin: String,
        /// The channel.
        channel: String,
        /// The sample (or message) index, 0-based.
        index: usize,
        /// Its time, s.
        time_s: f64,
        /// The time before it, s.
        previous_s: f64,
    },
    /// Timestamps that disagree with the sample rate.
    #[error("{origin}: channel `{channel}`: the timestamps give {found_hz} Hz, the metadata says {expected_hz} Hz")]
    RateMismatch {
        /// The file.
        origin: String,
        /// The channel.
        channel: String,
        /// The metadata's rate, Hz.
        expected_hz: f64,
        /// The timestamps' rate, Hz.
        found_hz: f64,
    },
    /// Channels of different lengths.
    #[error("{origin}: channel `{channel}` has {found} samples, the others {expected}")]
    LengthMismatch {
        /// The file.
        origin: String,
        /// The channel.
        channel: String,
        /// The other channels' length.
        expected: usize,
        /// This channel's length.
        found: usize,
    },
    /// A CSV line that cannot be read.
    #[error("{origin}, line {line}: {reason}")]
    Csv {
        /// The file.
        origin: String,
        /// The line, 1-based.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// An MCAP message that cannot be decoded.
    #[error("{origin}, channel `{channel}`, message {index}: {reason}")]
    BadMessage {
        /// The file.
        origin: String,
        /// The channel.
        channel: String,
        /// The sample (or message) index, 0-based.
        index: usize,
        /// What is wrong.
        reason: String,
    },
}

/// The unit rule of CSV files: a channel's unit comes from its header
/// (`header_unit`, empty when there is none) or from `given` (`(channel,
/// unit)` pairs from the command line, `*` standing for every channel
/// without a unit), never from both; with neither it is an error.
/// `accepted` is listed in the error.
pub fn resolve_unit(
    origin: &str,
    channel: &str,
    header_unit: &str,
    given: &[(String, String)],
    accepted: &[&str],
) -> Result<String, RecordingError> {
    let named = given.iter().find(|(n, _)| n == channel).map(|(_, u)| u.as_str());
    let any = given.iter().find(|(n, _)| n == "*").map(|(_, u)| u.as_str());
    match (header_unit.is_empty(), named.or(any)) {
        (true, Some(u)) => Ok(u.to_string()),
        (true, None) => Err(RecordingError::MissingUnit {
            origin: origin.into(),
            channel: channel.into(),
            accepted: accepted.iter().map(|u| format!("`{u}`")).collect::<Vec<_>>().join(", "),
        }),
        (false, _) => match named {
            Some(u) if u != header_unit => Err(RecordingError::UnitConflict {
                origin: origin.into(),
                channel: channel.into(),
                unit: header_unit.into(),
                given: u.into(),
            }),
            _ => Ok(header_unit.to_string()),
        },
    }
}

/// The units a channel may have: SI, as the pipeline computes in them.
pub const UNITS: [&str; 6] = ["m/s^2", "m/s", "m", "N", "V", "s"];
impl Recording {
    /// The channel `name`; an error naming `origin` and the channels present.
    pub fn channel(&self, name: &str, origin: &str) -> Result<&Channel, RecordingError> {
        self.channels.iter().find(|c| c.name == name).ok_or_else(|| RecordingError::MissingChannel {
            origin: origin.into(),
            channel: name.into(),
            present: self.channels.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", "),
        })
    }

    /// A channel that must be in `unit`.
    pub fn channel_in(&self, name: &str, unit: &str, origin: &str) -> Result<&Channel, RecordingError> {
        let c = self.channel(name, origin)?;
        if c.unit != unit {
            return Err(RecordingError::WrongUnit {
                origin: origin.into(),
                channel: name.into(),
                unit: c.unit.clone(),
                expected: unit.into(),
            });
        }
        Ok(c)
    }

    /// Sample times, s.
    pub fn time_s(&self, i: usize) -> f64 {
        i as f64 / self.meta.sample_rate_hz
    }

    /// Samples per channel.
    pub fn len(&self) -> usize {
        self.channels.first().map_or(0, |c| c.samples.len())
    }

    /// Whether the recording holds no sample.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The recording with every control character of a channel's name
    /// (a terminal escape, a newline) replaced by U+FFFD: a name is printed
    /// in tables and messages, and a file must not drive the terminal.
    pub fn with_printable_names(mut self) -> Recording {
        for c in &mut self.channels {
            if c.name.chars().any(char::is_control) {
                c.name = c.name.chars().map(|ch| if ch.is_control() { '\u{FFFD}' } else { ch }).collect();
            }
        }
        self
    }

    /// Checks what every reader relies on: a positive rate, unique channel
    /// names, equal lengths, finite samples.
    pub fn validate(&self, origin: &str) -> Result<(), RecordingError> {
        if !(self.meta.sample_rate_hz.is_finite() && self.meta.sample_rate_hz > 0.0) {
            return Err(RecordingError::BadMetadata {
                origin: origin.into(),
                key: "sample_rate_hz".into(),
                reason: format!("must be positive, got {}", self.meta.sample_rate_hz),
            });
        }
        let n = self.len();
        for (k, c) in self.channels.iter().enumerate() {
            if self.channels[..k].iter().any(|o| o.name == c.name) {
                return Err(RecordingError::DuplicateChannel { origin: origin.into(), channel: c.name.clone() });
            }
            if c.samples.len() != n {
                return Err(RecordingError::LengthMismatch {
                    origin: origin.into(),
                    channel: c.name.clone(),
                    expected: n,
                    found: c.samples.len(),
                });
            }
            if !UNITS.contains(&c.unit.as_str()) {
                return Err(RecordingError::UnknownUnit {
                    origin: origin.into(),
                    channel: c.name.clone(),
                    unit: c.unit.clone(),
                    accepted: UNITS.map(|u| format!("`{u}`")).join(", "),
                });
            }
            if let Some(i) = c.samples.iter().position(|v| !v.is_finite()) {
                return Err(RecordingError::NotFinite {
                    origin: origin.into(),
                    channel: c.name.clone(),
                    index: i,
                    time_s: self.time_s(i),
                    value: c.samples[i].to_string(),
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Recording {
        Recording {
            meta: TestMeta {
                kind: "impact".into(),
                setup: "fixed base".into(),
                sample_rate_hz: 500.0,
                emulated: true,
                generator: Some("{\"a\":1}".into()),
                seed: Some(7),
            },
            channels: vec![
                Channel {
                    name: "floor1_accel".into(),
                    location: "floor 1".into(),
                    direction: "x".into(),
                    unit: "m/s^2".into(),
                    calibration: 1e-4,
                    samples: vec![0.0, 0.0012, -0.0305, 0.0001],
                },
                Channel {
                    name: "hammer_force".into(),
                    location: "floor 1".into(),
                    direction: "x".into(),
                    unit: "N".into(),
                    calibration: 1e-3,
                    samples: vec![0.0, 12.5, 3.25, 0.0],
                },
            ],
        }
    }

    /// Byte offset of the first chunk record's body in an MCAP file.
    fn chunk_body(bytes: &[u8]) -> usize {
        let mut pos = 8;
        loop {
            let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().unwrap()) as usize;
            if bytes[pos] == 0x06 {
                return pos + 9;
            }
            pos += 9 + len;
        }
    }

    /// Regression (found by tests/fuzz_parsers.rs): a damaged size field made
    /// the mcap crate's reader allocate terabytes and abort the process.
    #[test]
    fn damaged_chunk_sizes_are_errors_not_aborts() {
        let bytes = sample().to_mcap().unwrap();
        let body = chunk_body(&bytes);
        let mut huge = bytes.clone();
        huge[body + 16..body + 24].copy_from_slice(&(1u64 << 44).to_le_bytes());
        let e = Recording::from_mcap(&huge, "t.mcap").unwrap_err();
        assert!(
            e.to_string().contains("t.mcap: not a readable MCAP file")
                && e.to_string().contains("declares 17592186044416 bytes uncompressed"),
            "{e}"
        );
        let mut crc = bytes.clone();
        crc[body + 24] ^= 0xFF;
        let e = Recording::from_mcap(&crc, "t.mcap").unwrap_err();
        assert!(e.to_string().contains("CRC"), "{e}");
    }

    #[test]
    fn mcap_round_trip() {
        let r = sample();
        let bytes = r.to_mcap().unwrap();
        let back = Recording::from_mcap(&bytes, "t.mcap").unwrap();
        assert_eq!(back, r);
        // Deterministic bytes.
        assert_eq!(bytes, r.to_mcap().unwrap());
    }

    /// Blocks of any length read back the same, down to one sample a
    /// message (what a converter writing sample by sample produces).
    #[test]
    fn any_block_length_reads_back() {
        let r = sample();
        for per in [1, 3, 4, 10] {
            let bytes = r.write_mcap(per, &|k, range| r.block_json(k, range)).unwrap();
            assert_eq!(Recording::from_mcap(&bytes, "t.mcap").unwrap(), r, "{per} a message");
        }
    }

    #[test]
    fn malformed_blocks_are_named() {
        let r = sample();
        let with = |f: &dyn Fn(usize, std::ops::Range<usize>) -> String| {
            Recording::from_mcap(&r.write_mcap(2, f).unwrap(), "t.mcap").unwrap_err()
        };
        // The layout of one message per sample without arrays.
        let e = with(&|k, range| format!("{{\"value\":{}}}", r.channels[k].samples[range.start]));
        assert!(
            matches!(e, RecordingError::BadMessage { index: 0, .. }) && e.to_string().contains("expected {\"t_s\""),
            "{e}"
        );
        let e = with(&|k, range| r.block_json(k, range).replacen("],\"value\":[", ",9],\"value\":[", 1));
        assert!(e.to_string().contains("`t_s` has 3 entries and `value` 2"), "{e}");
        // A block whose log time is not its first sample's time.
        let e = with(&|k, range| if range.start == 2 { r.block_json(k, 0..2) } else { r.block_json(k, range) });
        assert!(e.to_string().contains("log time 0.004 s disagrees with the first sample time t_s[0] = 0 s"), "{e}");
        // Times off the 500 Hz grid, and going back.
        let e = with(&|k, range| r.block_json(k, range).replace("0.006", "0.0075"));
        assert!(matches!(e, RecordingError::RateMismatch { .. }), "{e}");
        let e = with(&|k, range| r.block_json(k, range).replace("[0.004,0.006]", "[0.004,0.003]"));
        assert!(matches!(e, RecordingError::NonMonotonic { index: 3, .. }), "{e}");
    }

    #[test]
    fn csv_round_trip() {
        let r = sample();
        let mut back = Recording::from_csv(&r.to_csv(), "t.csv").unwrap();
        back.meta.generator = r.meta.generator.clone();
        assert_eq!(back, r);
    }

    /// A channel named with a comma and a quote is quoted by the writer
    /// and reads back as itself.
    #[test]
    fn a_channel_name_with_a_comma_round_trips() {
        let mut r = sample();
        r.channels[0].name = "acc,1 \"top\"".into();
        let text = r.to_csv();
        assert!(text.contains("\"acc,1 \"\"top\"\" ["), "{}", &text[..300.min(text.len())]);
        let back = Recording::from_csv(&text, "t.csv").unwrap();
        assert_eq!(back.channels[0].name, r.channels[0].name);
    }

    #[test]
    fn truncated_mcap_is_an_error_not_a_panic() {
        let bytes = sample().to_mcap().unwrap();
        for cut in [0, 8, bytes.len() / 2, bytes.len() - 10] {
            let e = Recording::from_mcap(&bytes[..cut], "t.mcap").unwrap_err();
            assert!(e.to_string().contains("t.mcap"), "{e}");
        }
    }

    #[test]
    fn bad_inputs_are_named() {
        let r = sample();
        assert!(matches!(r.channel("floor9_accel", "t").unwrap_err(), RecordingError::MissingChannel { .. }));
        assert!(matches!(r.channel_in("hammer_force", "m/s^2", "t").unwrap_err(), RecordingError::WrongUnit { .. }));
        let nan = r.to_csv().replacen("1.2e-3", "NaN", 1);
        assert!(matches!(Recording::from_csv(&nan, "t.csv").unwrap_err(), RecordingError::NotFinite { index: 1, .. }));
        let bad_rate = r.to_csv().replace("0.004000,", "0.005000,");
        assert!(matches!(Recording::from_csv(&bad_rate, "t.csv").unwrap_err(), RecordingError::Csv { .. }));
        let stated = r.to_csv().replace("# sample_rate_hz: 500", "# sample_rate_hz: 1000");
        assert!(matches!(Recording::from_csv(&stated, "t.csv").unwrap_err(), RecordingError::RateMismatch { .. }));
        let non_mono = r.to_csv().replace("0.004000,", "0.001000,");
        let e = Recording::from_csv(&non_mono, "t.csv").unwrap_err();
        assert!(matches!(e, RecordingError::Csv { .. }) && e.to_string().contains("does not follow"), "{e}");
        let text = r.to_csv().replace("-3.05e-2", "abc");
        let e = Recording::from_csv(&text, "t.csv").unwrap_err();
        assert!(e.to_string().contains("t.csv, line"), "{e}");
        let g = r.to_csv().replace("hammer_force [N]", "hammer_force [furlong]");
        let e = Recording::from_csv(&g, "t.csv").unwrap_err();
        assert!(matches!(e, RecordingError::UnknownUnit { .. }) && e.to_string().contains("`furlong`"), "{e}");
        let mut dup = r.clone();
        dup.channels[1].name = "floor1_accel".into();
        assert!(matches!(dup.validate("t").unwrap_err(), RecordingError::DuplicateChannel { .. }));
        let mut escaped = dup.clone();
        escaped.channels[0].name = "\u{1b}[31macc\n1".into();
        let shown = escaped.with_printable_names();
        assert_eq!(shown.channels[0].name, "\u{FFFD}[31macc\u{FFFD}1", "no control character reaches a terminal");
    }
}
