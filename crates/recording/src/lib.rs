//! Raw experimental series: one recording per test, one channel per
//! sensor, in MCAP (what the pipeline reads) or CSV (what acquisition
//! software often writes), and measured FRFs as CSV ([`frf`]).  The format
//! is documented in `data/lab/FORMAT.md`.
//!
//! Takes and returns bytes and text; opens no file.

#![warn(missing_docs)]

pub mod frf;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Cursor;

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
    #[error(
        "{origin}: channel `{channel}` has unit `{unit}`, which is not one of {accepted} (SI; convert g to m/s^2 by x 9.80665)"
    )]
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
pub const UNITS: [&str; 5] = ["m/s^2", "m/s", "m", "N", "V"];

/// One message: a block of consecutive samples of one channel.
struct Block {
    channel_id: u16,
    /// Position of the message in the file, counted over all channels.
    index: usize,
    log_time_ns: u64,
    t_s: Vec<f64>,
    value: Vec<f64>,
}

/// What one pass over an MCAP file gathers: the test metadata, the channel
/// records, and every message's block of samples.
#[derive(Default)]
struct Collected {
    meta: Option<BTreeMap<String, String>>,
    channels: BTreeMap<u16, mcap::records::Channel>,
    blocks: Vec<Block>,
}

impl Collected {
    fn take(&mut self, rec: mcap::records::Record, origin: &str) -> Result<(), RecordingError> {
        #[derive(Deserialize)]
        struct Message {
            t_s: Vec<f64>,
            value: Vec<f64>,
        }
        match rec {
            mcap::records::Record::Metadata(m) if m.name == "test" => self.meta = Some(m.metadata),
            mcap::records::Record::Channel(c) => {
                self.channels.insert(c.id, c);
            }
            mcap::records::Record::Message { header, data } => {
                let index = self.blocks.len();
                let Some(ch) = self.channels.get(&header.channel_id) else {
                    return Err(RecordingError::BadMessage {
                        origin: origin.into(),
                        channel: format!("id {}", header.channel_id),
                        index,
                        reason: "no channel record precedes it".into(),
                    });
                };
                let bad = |reason: String| RecordingError::BadMessage {
                    origin: origin.into(),
                    channel: ch.topic.clone(),
                    index,
                    reason,
                };
                let m: Message = serde_json::from_slice(&data)
                    .map_err(|e| bad(format!("{e} (expected {{\"t_s\": [...], \"value\": [...]}})")))?;
                if m.value.is_empty() || m.t_s.len() != m.value.len() {
                    return Err(bad(format!(
                        "`t_s` has {} entries and `value` {}: they must be equal and not zero",
                        m.t_s.len(),
                        m.value.len()
                    )));
                }
                self.blocks.push(Block {
                    channel_id: header.channel_id,
                    index,
                    log_time_ns: header.log_time,
                    t_s: m.t_s,
                    value: m.value,
                });
            }
            _ => {}
        }
        Ok(())
    }
}

/// Largest uncompressed chunk accepted, bytes, and largest ratio of
/// uncompressed to compressed size (zstd on our JSON blocks: 7.2 on impact.mcap).
const MAX_CHUNK_BYTES: u64 = 1 << 30;
const MAX_CHUNK_RATIO: u64 = 1000;

const SCHEMA: &str = r#"{"type":"object","title":"roller_isolation.SampleBlock","properties":{"t_s":{"type":"array","items":{"type":"number"},"description":"sample times, s from the start of the test"},"value":{"type":"array","items":{"type":"number"},"description":"samples in the channel's unit (channel metadata `unit`), one per entry of t_s"}},"required":["t_s","value"]}"#;

/// Samples per message: half a second's worth (250 at 500 Hz).  One message
/// per sample would cost 4.8 bytes a sample after compression: 1.5 for the
/// 31-byte MCAP message header alone (an empty payload), the rest because
/// the headers break up the runs of similar numbers that zstd matches.
/// Blocks of 250 with their time array cost
/// 1.9 (measured on the first 100 s of the 516 s impact recording, 2026-12-13;
/// the whole file: 6.2 MB against 2.6 MB).  Longer blocks save little more (500: 1.87,
/// 1000: 1.81) and make playback coarser.
pub fn samples_per_message(sample_rate_hz: f64) -> usize {
    ((0.5 * sample_rate_hz).round() as usize).max(1)
}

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

    /// The recording as MCAP: a `test` metadata record, one JSON-encoded
    /// channel per sensor (topic `/sensor/<name>`, metadata: location,
    /// direction, unit, calibration), and per channel one message
    /// `{"t_s": [...], "value": [...]}` for each block of
    /// [`samples_per_message`] samples, with log time = the block's first
    /// sample time; chunks compressed with zstd.
    pub fn to_mcap(&self) -> Result<Vec<u8>, RecordingError> {
        self.write_mcap(samples_per_message(self.meta.sample_rate_hz), &|k, range| self.block_json(k, range))
    }

    /// One message's JSON: channel `k`'s samples in `range` and their times.
    fn block_json(&self, k: usize, range: std::ops::Range<usize>) -> String {
        let rate = self.meta.sample_rate_hz;
        // Printed with the calibration's decimals: the samples are whole
        // multiples of it, and more digits would only cost bytes.
        let decimals = ((-self.channels[k].calibration.log10()).ceil().max(0.0) as usize).min(12);
        let mut m = String::with_capacity(16 * range.len());
        m.push_str("{\"t_s\":[");
        for i in range.clone() {
            if i > range.start {
                m.push(',');
            }
            // Shortest round-trip form: 0.002, 123.456 at 500 Hz.
            let _ = write!(m, "{}", i as f64 / rate);
        }
        m.push_str("],\"value\":[");
        for i in range.clone() {
            if i > range.start {
                m.push(',');
            }
            let _ = write!(m, "{:.*}", decimals, self.channels[k].samples[i]);
        }
        m.push_str("]}");
        m
    }

    /// Writes the recording with `per_message` samples a message, each
    /// message's JSON made by `payload(channel index, sample range)`.
    fn write_mcap(
        &self,
        per_message: usize,
        payload: &dyn Fn(usize, std::ops::Range<usize>) -> String,
    ) -> Result<Vec<u8>, RecordingError> {
        self.validate("(in memory)")?;
        let err = |e: mcap::McapError| RecordingError::Mcap { origin: "(writing)".into(), message: e.to_string() };
        let mut buf = Cursor::new(Vec::new());
        {
            let mut w = mcap::WriteOptions::new()
                .compression(Some(mcap::Compression::Zstd))
                .profile("")
                .library("roller-isolation recording")
                // Level 19 rather than 9: impact.mcap 2.62 MB against 2.90 MB,
                // written in 6.1 s against 0.9 s (measured 2026-12-13); the
                // emulator writes it once.
                .compression_level(19)
                .create(&mut buf)
                .map_err(err)?;
            let mut meta = BTreeMap::new();
            meta.insert("kind".to_string(), self.meta.kind.clone());
            meta.insert("setup".to_string(), self.meta.setup.clone());
            meta.insert("sample_rate_hz".to_string(), format!("{}", self.meta.sample_rate_hz));
            meta.insert("emulated".to_string(), self.meta.emulated.to_string());
            if let Some(g) = &self.meta.generator {
                meta.insert("generator".to_string(), g.clone());
            }
            if let Some(s) = self.meta.seed {
                meta.insert("seed".to_string(), s.to_string());
            }
            w.write_metadata(&mcap::records::Metadata { name: "test".into(), metadata: meta }).map_err(err)?;
            let schema = w.add_schema("roller_isolation.SampleBlock", "jsonschema", SCHEMA.as_bytes()).map_err(err)?;
            let mut ids = Vec::new();
            for c in &self.channels {
                let mut m = BTreeMap::new();
                m.insert("location".to_string(), c.location.clone());
                m.insert("direction".to_string(), c.direction.clone());
                m.insert("unit".to_string(), c.unit.clone());
                m.insert("calibration".to_string(), format!("{:e}", c.calibration));
                ids.push(w.add_channel(schema, &format!("/sensor/{}", c.name), "json", &m).map_err(err)?);
            }
            // Blocks interleaved in time, as an acquisition system writes
            // them; sequence numbers count each channel's blocks from 1.
            let n = self.len();
            for (b, start) in (0..n).step_by(per_message.max(1)).enumerate() {
                let range = start..(start + per_message.max(1)).min(n);
                let t_ns = (start as f64 * 1e9 / self.meta.sample_rate_hz).round() as u64;
                for (k, &channel_id) in ids.iter().enumerate() {
                    let header = mcap::records::MessageHeader {
                        channel_id,
                        sequence: b as u32 + 1,
                        log_time: t_ns,
                        publish_time: t_ns,
                    };
                    w.write_to_known_channel(&header, payload(k, range.clone()).as_bytes()).map_err(err)?;
                }
            }
            w.finish().map_err(err)?;
        }
        Ok(buf.into_inner())
    }

    /// Reads an MCAP recording written by [`Recording::to_mcap`] or converted
    /// from real recordings the same way.
    pub fn from_mcap(bytes: &[u8], origin: &str) -> Result<Recording, RecordingError> {
        let merr = |e: mcap::McapError| RecordingError::Mcap { origin: origin.into(), message: e.to_string() };
        // Chunks are decompressed and walked here rather than by the mcap
        // crate's message stream, whose buffers follow whatever sizes a
        // damaged file declares (a flipped bit in a length field aborted the
        // process with a multi-terabyte allocation; see tests/fuzz_parsers.rs).
        let mut seen = Collected::default();
        for rec in mcap::read::LinearReader::new(bytes).map_err(merr)? {
            match rec.map_err(merr)? {
                mcap::records::Record::Chunk { header, data } => take_chunk(&header, &data, &mut seen, origin)?,
                other => seen.take(other, origin)?,
            }
        }
        let meta = seen.meta.take().ok_or_else(|| RecordingError::NoMetadata { origin: origin.into() })?;
        let test = test_meta(&meta, origin)?;
        let channels = channels_of(seen, test.sample_rate_hz, origin)?;
        let r = Recording { meta: test, channels };
        r.validate(origin)?;
        Ok(r)
    }

    /// The `test` metadata of an MCAP recording (kind, setup, rate, whether
    /// emulated, generator and seed), without reading its samples: the
    /// writer puts it before the first chunk, so this stops early.
    pub fn mcap_test_metadata(bytes: &[u8], origin: &str) -> Result<BTreeMap<String, String>, RecordingError> {
        let merr = |e: mcap::McapError| RecordingError::Mcap { origin: origin.into(), message: e.to_string() };
        for rec in mcap::read::LinearReader::new(bytes).map_err(merr)? {
            if let mcap::records::Record::Metadata(m) = rec.map_err(merr)?
                && m.name == "test"
            {
                return Ok(m.metadata);
            }
        }
        Err(RecordingError::NoMetadata { origin: origin.into() })
    }

    /// CSV: `# key: value` metadata lines, then a header
    /// `time_s,<channel> [unit],...` and one row per sample.
    pub fn to_csv(&self) -> String {
        let mut s = String::new();
        s.push_str(&format!(
            "# kind: {}\n# setup: {}\n# sample_rate_hz: {}\n# emulated: {}\n",
            self.meta.kind, self.meta.setup, self.meta.sample_rate_hz, self.meta.emulated
        ));
        if let Some(seed) = self.meta.seed {
            s.push_str(&format!("# seed: {seed}\n"));
        }
        for c in &self.channels {
            s.push_str(&format!(
                "# channel {}: location={}; direction={}; calibration={:e}\n",
                c.name, c.location, c.direction, c.calibration
            ));
        }
        s.push_str("time_s");
        for c in &self.channels {
            s.push_str(&format!(",{} [{}]", c.name, c.unit));
        }
        s.push('\n');
        for i in 0..self.len() {
            s.push_str(&format!("{:.6}", self.time_s(i)));
            for c in &self.channels {
                s.push_str(&format!(",{:e}", c.samples[i]));
            }
            s.push('\n');
        }
        s
    }

    /// Reads CSV: optional `# key: value` lines, a header `time_s,<channel>,...`
    /// (a unit may follow a name in brackets), one row per sample.  The
    /// sample rate comes from the timestamps, which must be uniform.
    pub fn from_csv(text: &str, origin: &str) -> Result<Recording, RecordingError> {
        Recording::from_csv_with_units(text, origin, &[])
    }

    /// [`Recording::from_csv`] with units given apart for channels whose
    /// header carries none: `(channel, unit)` pairs, `*` standing for every
    /// channel without one. One rule: a unit comes from the header or from
    /// here, never from both, and a channel with neither is an error.
    pub fn from_csv_with_units(
        text: &str,
        origin: &str,
        units: &[(String, String)],
    ) -> Result<Recording, RecordingError> {
        let (meta, body_start, offset) = csv_comments(text);
        let mut rdr =
            csv::ReaderBuilder::new().has_headers(true).from_reader(&text.as_bytes()[offset.min(text.len())..]);
        let headers = rdr
            .headers()
            .map_err(|e| RecordingError::Csv { origin: origin.into(), line: body_start + 1, reason: e.to_string() })?
            .clone();
        if headers.get(0).map(str::trim) != Some("time_s") {
            return Err(RecordingError::Csv {
                origin: origin.into(),
                line: body_start + 1,
                reason: "the first column must be `time_s`".into(),
            });
        }
        let mut channels = csv_channels(&headers, &meta);
        for c in &mut channels {
            c.unit = resolve_unit(origin, &c.name, &c.unit, units, &UNITS)?;
        }
        let times = csv_rows(&mut rdr, &mut channels, body_start, origin)?;
        let rate = uniform_rate(&times, body_start, &meta, origin)?;
        let r = Recording {
            meta: TestMeta {
                kind: meta.get("kind").cloned().unwrap_or_else(|| "unknown".into()),
                setup: meta.get("setup").cloned().unwrap_or_default(),
                sample_rate_hz: meta.get("sample_rate_hz").and_then(|s| s.parse().ok()).unwrap_or(rate),
                emulated: meta.get("emulated").is_some_and(|v| v == "true"),
                generator: None,
                seed: meta.get("seed").and_then(|s| s.parse().ok()),
            },
            channels,
        };
        r.validate(origin)?;
        Ok(r)
    }
}

/// The `# key: value` comment lines at the top of a CSV recording, the
/// line the header is on (0-based) and its byte offset.
fn csv_comments(text: &str) -> (BTreeMap<String, String>, usize, usize) {
    let mut meta: BTreeMap<String, String> = BTreeMap::new();
    let mut body_start = 0;
    let mut offset = 0;
    for (i, line) in text.lines().enumerate() {
        if let Some(rest) = line.strip_prefix('#') {
            if let Some((k, v)) = rest.split_once(':') {
                meta.insert(k.trim().to_string(), v.trim().to_string());
            }
            offset += line.len() + 1;
            body_start = i + 1;
        } else {
            break;
        }
    }
    (meta, body_start, offset)
}

/// The channels of a CSV header (`name [unit]`), with the location,
/// direction and calibration their `# channel <name>:` comment gives.
fn csv_channels(headers: &csv::StringRecord, meta: &BTreeMap<String, String>) -> Vec<Channel> {
    headers
        .iter()
        .skip(1)
        .map(|h| {
            let (name, unit) = match h.split_once('[') {
                Some((n, u)) => (n.trim().to_string(), u.trim_end_matches(']').trim().to_string()),
                None => (h.trim().to_string(), String::new()),
            };
            let info = meta.get(&format!("channel {name}")).cloned().unwrap_or_default();
            let field = |k: &str| {
                info.split(';')
                    .find_map(|p| p.trim().strip_prefix(&format!("{k}=")).map(str::to_string))
                    .unwrap_or_default()
            };
            Channel {
                name,
                location: field("location"),
                direction: field("direction"),
                unit,
                calibration: field("calibration").parse().unwrap_or(f64::NAN),
                samples: Vec::new(),
            }
        })
        .collect()
}

/// Reads every row into `channels`; returns the times, s, checked to
/// increase.
fn csv_rows(
    rdr: &mut csv::Reader<&[u8]>,
    channels: &mut [Channel],
    body_start: usize,
    origin: &str,
) -> Result<Vec<f64>, RecordingError> {
    let mut times = Vec::new();
    for (r, row) in rdr.records().enumerate() {
        let line = body_start + 2 + r;
        let row = row.map_err(|e| RecordingError::Csv { origin: origin.into(), line, reason: e.to_string() })?;
        if row.len() != channels.len() + 1 {
            return Err(RecordingError::Csv {
                origin: origin.into(),
                line,
                reason: format!("{} fields, the header has {}", row.len(), channels.len() + 1),
            });
        }
        let num = |k: usize| -> Result<f64, RecordingError> {
            row[k].trim().parse::<f64>().map_err(|_| RecordingError::Csv {
                origin: origin.into(),
                line,
                reason: format!("field {} (`{}`) is not a number", k + 1, &row[k]),
            })
        };
        let t = num(0)?;
        if let Some(prev) = times.last()
            && t <= *prev
        {
            return Err(RecordingError::Csv {
                origin: origin.into(),
                line,
                reason: format!("time_s = {t} s does not follow {prev} s (times must increase)"),
            });
        }
        times.push(t);
        for (k, c) in channels.iter_mut().enumerate() {
            c.samples.push(num(k + 1)?);
        }
    }
    Ok(times)
}

/// The sample rate of `times`, Hz, checked to be uniform and to agree with
/// the `sample_rate_hz` comment where there is one.
fn uniform_rate(
    times: &[f64],
    body_start: usize,
    meta: &BTreeMap<String, String>,
    origin: &str,
) -> Result<f64, RecordingError> {
    if times.len() < 2 {
        return Err(RecordingError::Csv {
            origin: origin.into(),
            line: body_start + 2,
            reason: "fewer than two samples".into(),
        });
    }
    let dt = (times[times.len() - 1] - times[0]) / (times.len() - 1) as f64;
    for (i, w) in times.windows(2).enumerate() {
        if ((w[1] - w[0]) - dt).abs() > 1e-3 * dt + 1e-9 {
            return Err(RecordingError::Csv {
                origin: origin.into(),
                line: body_start + 3 + i,
                reason: format!(
                    "time step {} s differs from the mean step {dt} s: the sampling is not uniform",
                    w[1] - w[0]
                ),
            });
        }
    }
    let rate = 1.0 / dt;
    if let Some(stated) = meta.get("sample_rate_hz").and_then(|s| s.parse::<f64>().ok())
        && ((stated - rate) / stated).abs() > 1e-3
    {
        return Err(RecordingError::RateMismatch {
            origin: origin.into(),
            channel: "time_s".into(),
            expected_hz: stated,
            found_hz: rate,
        });
    }
    Ok(rate)
}

/// Decompresses one chunk, every declared size bounded before it is
/// allocated, and takes each record it holds.
fn take_chunk(
    header: &mcap::records::ChunkHeader,
    data: &[u8],
    seen: &mut Collected,
    origin: &str,
) -> Result<(), RecordingError> {
    let merr = |e: mcap::McapError| RecordingError::Mcap { origin: origin.into(), message: e.to_string() };
    let damaged = |message: String| RecordingError::Mcap { origin: origin.into(), message };
    let limit = (data.len() as u64).saturating_mul(MAX_CHUNK_RATIO).clamp(1 << 20, MAX_CHUNK_BYTES);
    if header.uncompressed_size > limit {
        return Err(damaged(format!(
            "a chunk declares {} bytes uncompressed from {} compressed (at most {limit} accepted)",
            header.uncompressed_size,
            data.len()
        )));
    }
    let content = match header.compression.as_str() {
        "zstd" => zstd::bulk::decompress(data, header.uncompressed_size as usize)
            .map_err(|e| damaged(format!("a chunk does not decompress: {e}")))?,
        "" => data.to_vec(),
        other => {
            return Err(damaged(format!("chunk compression `{other}` is not supported (zstd or none)")));
        }
    };
    if content.len() as u64 != header.uncompressed_size {
        return Err(damaged(format!(
            "a chunk holds {} bytes, its header says {}",
            content.len(),
            header.uncompressed_size
        )));
    }
    if header.uncompressed_crc != 0 && crc32fast::hash(&content) != header.uncompressed_crc {
        return Err(damaged("a chunk fails its CRC".into()));
    }
    let mut rest = &content[..];
    while !rest.is_empty() {
        if rest.len() < 9 {
            return Err(damaged(format!("a chunk ends inside a record header ({} bytes left)", rest.len())));
        }
        let op = rest[0];
        let len = u64::from_le_bytes(rest[1..9].try_into().expect("8 bytes"));
        if len > (rest.len() - 9) as u64 {
            return Err(damaged(format!("a record in a chunk claims {len} bytes, {} are left", rest.len() - 9)));
        }
        let (body, next) = rest[9..].split_at(len as usize);
        seen.take(mcap::read::parse_record(op, body).map_err(merr)?, origin)?;
        rest = next;
    }
    Ok(())
}

/// The `test` metadata of a recording: kind, setup, a positive sample rate,
/// whether emulated, generator and seed.
fn test_meta(meta: &BTreeMap<String, String>, origin: &str) -> Result<TestMeta, RecordingError> {
    let get = |k: &str| {
        meta.get(k).cloned().ok_or_else(|| RecordingError::BadMetadata {
            origin: origin.into(),
            key: k.into(),
            reason: "missing".into(),
        })
    };
    let rate: f64 = get("sample_rate_hz")?.parse().map_err(|_| RecordingError::BadMetadata {
        origin: origin.into(),
        key: "sample_rate_hz".into(),
        reason: "not a number".into(),
    })?;
    if !(rate.is_finite() && rate > 0.0) {
        return Err(RecordingError::BadMetadata {
            origin: origin.into(),
            key: "sample_rate_hz".into(),
            reason: format!("must be a positive number of Hz, got {rate}"),
        });
    }
    Ok(TestMeta {
        kind: get("kind")?,
        setup: get("setup")?,
        sample_rate_hz: rate,
        emulated: get("emulated")? == "true",
        generator: meta.get("generator").cloned(),
        seed: meta.get("seed").and_then(|s| s.parse().ok()),
    })
}

/// The channels of a file's blocks of samples, in the order they first
/// appear; every sample time checked against the sampling grid.
fn channels_of(seen: Collected, rate: f64, origin: &str) -> Result<Vec<Channel>, RecordingError> {
    let mut channels: Vec<Channel> = Vec::new();
    let mut by_id: BTreeMap<u16, usize> = BTreeMap::new();
    let mut last_t: BTreeMap<u16, f64> = BTreeMap::new();
    let half_step_s = 0.5 / rate;
    for block in seen.blocks {
        let id = block.channel_id;
        let ch = &seen.channels[&id];
        let name = ch.topic.strip_prefix("/sensor/").unwrap_or(&ch.topic).to_string();
        let idx = match by_id.get(&id) {
            Some(i) => *i,
            None => {
                if channels.iter().any(|c| c.name == name) {
                    return Err(RecordingError::DuplicateChannel { origin: origin.into(), channel: name });
                }
                let md = |k: &str| ch.metadata.get(k).cloned().unwrap_or_default();
                let cal = md("calibration").parse().unwrap_or(f64::NAN);
                channels.push(Channel {
                    name: name.clone(),
                    location: md("location"),
                    direction: md("direction"),
                    unit: md("unit"),
                    calibration: cal,
                    samples: Vec::new(),
                });
                by_id.insert(id, channels.len() - 1);
                channels.len() - 1
            }
        };
        // The log time is what players order and seek by; it must be
        // the block's first sample time.
        if (block.log_time_ns as f64 * 1e-9 - block.t_s[0]).abs() > half_step_s {
            return Err(RecordingError::BadMessage {
                origin: origin.into(),
                channel: name,
                index: block.index,
                reason: format!(
                    "log time {} s disagrees with the first sample time t_s[0] = {} s",
                    block.log_time_ns as f64 * 1e-9,
                    block.t_s[0]
                ),
            });
        }
        append_samples(&mut channels[idx], &block, &mut last_t, rate, origin)?;
    }
    Ok(channels)
}

/// Appends one block's samples to `channel`, checking that times increase
/// and sit on the grid of `rate`; `last_t` holds each channel's last time.
fn append_samples(
    channel: &mut Channel,
    block: &Block,
    last_t: &mut BTreeMap<u16, f64>,
    rate: f64,
    origin: &str,
) -> Result<(), RecordingError> {
    let (id, name) = (block.channel_id, channel.name.clone());
    let half_step_s = 0.5 / rate;
    for (&t, &value) in block.t_s.iter().zip(&block.value) {
        let n = channel.samples.len();
        if let Some(&prev) = last_t.get(&id) {
            if t <= prev {
                return Err(RecordingError::NonMonotonic {
                    origin: origin.into(),
                    channel: name,
                    index: n,
                    time_s: t,
                    previous_s: prev,
                });
            }
            if n == 1 {
                let found = 1.0 / (t - prev);
                if ((found - rate) / rate).abs() > 1e-3 {
                    return Err(RecordingError::RateMismatch {
                        origin: origin.into(),
                        channel: name,
                        expected_hz: rate,
                        found_hz: found,
                    });
                }
            }
        }
        // Every sample time must sit on the sampling grid.
        if (t - n as f64 / rate).abs() > half_step_s {
            return Err(RecordingError::RateMismatch {
                origin: origin.into(),
                channel: name,
                expected_hz: rate,
                found_hz: n as f64 / t,
            });
        }
        last_t.insert(id, t);
        channel.samples.push(value);
    }
    Ok(())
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
        let g = r.to_csv().replace("hammer_force [N]", "hammer_force [lbf]");
        let e = Recording::from_csv(&g, "t.csv").unwrap_err();
        assert!(matches!(e, RecordingError::UnknownUnit { .. }) && e.to_string().contains("`lbf`"), "{e}");
        let mut dup = r.clone();
        dup.channels[1].name = "floor1_accel".into();
        assert!(matches!(dup.validate("t").unwrap_err(), RecordingError::DuplicateChannel { .. }));
    }
}
