//! The CSV codec of a recording: `# key: value` metadata lines, a header
//! `time_s,<channel> [unit],...`, one row per sample, with the unit rule
//! ([`crate::resolve_unit`]) for channels whose header carries no unit.

use std::collections::BTreeMap;

use crate::{Channel, Recording, RecordingError, TestMeta, UNITS, resolve_unit};

impl Recording {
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
