//! The CSV codec of a recording: `# key: value` metadata lines, a header
//! `time_s,<channel> [unit],...`, one row per sample, with the unit rule
//! ([`crate::resolve_unit`]) for channels whose header carries no unit.
//! The reader takes files as laboratories write them
//! ([`Recording::from_lab_csv`]): other time columns and delimiters, comment
//! lines, units converted to SI by [`crate::units`].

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
        // The table through the csv crate, so that a channel named with a
        // comma or a quote is quoted and reads back as itself.
        let mut w = csv::Writer::from_writer(Vec::new());
        let header = std::iter::once("time_s".to_string())
            .chain(self.channels.iter().map(|c| format!("{} [{}]", c.name, c.unit)));
        let mut rows = vec![header.collect::<Vec<_>>()];
        for i in 0..self.len() {
            let row = std::iter::once(format!("{:.6}", self.time_s(i)))
                .chain(self.channels.iter().map(|c| format!("{:e}", c.samples[i])));
            rows.push(row.collect());
        }
        for row in rows {
            w.write_record(&row).expect("a CSV record to memory cannot fail");
        }
        let table = w.into_inner().expect("a CSV writer to memory cannot fail");
        s.push_str(&String::from_utf8(table).expect("the records are UTF-8"));
        s
    }

    /// Reads CSV: optional `# key: value` lines, a header `time_s,<channel>,...`
    /// (a unit may follow a name in brackets), one row per sample.  The
    /// sample rate comes from the timestamps, which must be uniform.
    pub fn from_csv(text: &str, origin: &str) -> Result<Recording, RecordingError> {
        Recording::from_csv_with_units(text, origin, &[])
    }

    /// [`Recording::from_lab_csv`] without what it says of the file.
    pub fn from_csv_with_units(
        text: &str,
        origin: &str,
        units: &[(String, String)],
    ) -> Result<Recording, RecordingError> {
        Ok(Recording::from_lab_csv(text, origin, units)?.recording)
    }

    /// Reads a CSV time series as laboratories write it: `# key: value`
    /// metadata lines at the top and `#` comment lines anywhere; comma,
    /// semicolon or tab as the delimiter (the one the header uses most; a
    /// decimal comma is read under semicolons); a first column of time named
    /// `time_s`, `time` or `t` with its unit in brackets or parentheses
    /// (`time [s]`, `t (ms)`); one channel per further column, `name [unit]`,
    /// in any unit of [`crate::units::LAB_UNITS`], converted to SI.
    ///
    /// The unit rule: a channel's unit comes from the header or from `units`
    /// (`(channel, unit)` pairs, `*` for every channel without one), never
    /// from both, and a channel with neither is an error saying how to give
    /// it. The sample rate comes from the timestamps, which must be uniform.
    pub fn from_lab_csv(text: &str, origin: &str, units: &[(String, String)]) -> Result<LabSeries, RecordingError> {
        let (meta, body_start, offset) = csv_comments(text);
        let body = &text.as_bytes()[offset.min(text.len())..];
        let delimiter = sniff_delimiter(body);
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(true)
            .delimiter(delimiter)
            .comment(Some(b'#'))
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(body);
        let header_line = body_start + 1;
        let csv_error = |line: usize, reason: String| RecordingError::Csv { origin: origin.into(), line, reason };
        let headers = rdr.headers().map_err(|e| csv_error(header_line, e.to_string()))?.clone();
        let (time_name, time_unit) = split_header(headers.get(0).unwrap_or(""));
        if !matches!(time_name.to_ascii_lowercase().as_str(), "time_s" | "time" | "t") {
            return Err(csv_error(
                header_line,
                format!(
                    "the first column is `{time_name}`: it must be the time, named `time_s`, `time [s]`, `time [ms]` or `t [s]`"
                ),
            ));
        }
        let time_written = if time_name == "time_s" && time_unit.is_empty() {
            "s".to_string()
        } else {
            resolve_unit(origin, &time_name, &time_unit, units, &["s", "ms", "us"])?
        };
        let time_factor = match crate::units::to_si(&time_written) {
            Some(("s", f)) => f,
            _ => {
                return Err(csv_error(
                    header_line,
                    format!("the time column `{time_name}` is in `{time_written}`: expected s, ms or us"),
                ));
            }
        };
        let mut channels = csv_channels(&headers, &meta);
        let mut factors = Vec::with_capacity(channels.len());
        let mut conversions = Vec::new();
        if time_factor != 1.0 {
            conversions.push(format!("{time_name} [{time_written}] -> s x {time_factor}"));
        }
        for c in &mut channels {
            let written = resolve_unit(origin, &c.name, &c.unit, units, &UNITS)?;
            let (si, factor) = crate::units::to_si(&written).ok_or_else(|| RecordingError::UnknownUnit {
                origin: origin.into(),
                channel: c.name.clone(),
                unit: written.clone(),
                accepted: crate::units::accepted(),
            })?;
            if written != si || factor != 1.0 {
                conversions.push(format!("{} [{written}] -> {si} x {factor}", c.name));
            }
            c.unit = si.to_string();
            factors.push(factor);
        }
        let decimal_comma = delimiter == b';';
        let (times, lines) =
            csv_rows(&mut rdr, &mut channels, (&factors, time_factor, decimal_comma), body, body_start, origin)?;
        let rate = uniform_rate(&times, &lines, header_line, &meta, origin)?;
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
        let r = r.with_printable_names();
        r.validate(origin)?;
        Ok(LabSeries { recording: r, start_s: times[0], conversions, delimiter: delimiter as char })
    }
}

/// A CSV time series and what its file said besides the samples.
#[derive(Debug, Clone, PartialEq)]
pub struct LabSeries {
    /// The series, in SI.
    pub recording: Recording,
    /// The time of the first sample as written, s (files of one event that
    /// share a clock start at different times).
    pub start_s: f64,
    /// Each unit converted to SI, as `name [unit] -> si x factor`.
    pub conversions: Vec<String>,
    /// The delimiter the file uses.
    pub delimiter: char,
}

impl LabSeries {
    /// A recording that carries its own clock from 0 s and is in SI (MCAP).
    pub fn of(recording: Recording) -> LabSeries {
        LabSeries { recording, start_s: 0.0, conversions: Vec::new(), delimiter: ',' }
    }
}

/// The delimiter a CSV body's first non-comment line uses most: `,`, `;` or a tab.
fn sniff_delimiter(body: &[u8]) -> u8 {
    let text = String::from_utf8_lossy(&body[..body.len().min(4096)]);
    let header = text.lines().find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#')).unwrap_or("");
    let count = |c: char| header.matches(c).count();
    let mut best = (count(','), b',');
    for d in [b';', b'\t'] {
        let n = count(d as char);
        if n > best.0 {
            best = (n, d);
        }
    }
    best.1
}

/// A header field `name [unit]` or `name (unit)`: the name and the unit
/// (empty when there is none).
fn split_header(h: &str) -> (String, String) {
    for (open, close) in [('[', ']'), ('(', ')')] {
        if let Some((n, u)) = h.split_once(open)
            && u.trim_end().ends_with(close)
        {
            return (n.trim().to_string(), u.trim_end().trim_end_matches(close).trim().to_string());
        }
    }
    (h.trim().to_string(), String::new())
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
            let (name, unit) = split_header(h);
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

/// Reads every row into `channels`, each sample times its channel's factor
/// to SI (the time times its own; a decimal comma read where asked); returns the times, s, checked to increase.
fn csv_rows(
    rdr: &mut csv::Reader<&[u8]>,
    channels: &mut [Channel],
    (factors, time_factor, decimal_comma): (&[f64], f64, bool),
    body: &[u8],
    body_start: usize,
    origin: &str,
) -> Result<(Vec<f64>, Vec<usize>), RecordingError> {
    let mut times = Vec::new();
    let mut lines = Vec::new();
    let mut row = csv::StringRecord::new();
    // The csv reader's line count skips comment lines, and a record's byte
    // offset is where the previous one ended: the row's line is the first
    // line from that offset that is neither blank nor a comment.
    let starts: Vec<usize> =
        std::iter::once(0).chain(body.iter().enumerate().filter(|(_, b)| **b == b'\n').map(|(i, _)| i + 1)).collect();
    let line_of = |p: Option<&csv::Position>| {
        let mut k = p.map_or(0, |p| starts.partition_point(|&s| s as u64 <= p.byte()).saturating_sub(1));
        while let (Some(&a), Some(&b)) = (starts.get(k), starts.get(k + 1)) {
            let l = String::from_utf8_lossy(&body[a..b]);
            if !(l.trim().is_empty() || l.trim_start().starts_with('#')) {
                break;
            }
            k += 1;
        }
        body_start + 1 + k
    };
    loop {
        let more = rdr.read_record(&mut row).map_err(|e| RecordingError::Csv {
            origin: origin.into(),
            line: line_of(e.position()),
            reason: e.to_string(),
        })?;
        if !more {
            break;
        }
        let line = line_of(row.position());
        if row.len() != channels.len() + 1 {
            return Err(RecordingError::Csv {
                origin: origin.into(),
                line,
                reason: format!("{} fields, the header has {}", row.len(), channels.len() + 1),
            });
        }
        let num = |k: usize| -> Result<f64, RecordingError> {
            let field = &row[k];
            field
                .parse::<f64>()
                .or_else(|e| if decimal_comma { field.replace(',', ".").parse::<f64>() } else { Err(e) })
                .map_err(|_| RecordingError::Csv {
                    origin: origin.into(),
                    line,
                    reason: format!("field {} (`{field}`) is not a number", k + 1),
                })
        };
        let t = num(0)? * time_factor;
        if let Some(prev) = times.last()
            && t <= *prev
        {
            return Err(RecordingError::Csv {
                origin: origin.into(),
                line,
                reason: format!("time {t} s does not follow {prev} s (times must increase)"),
            });
        }
        times.push(t);
        lines.push(line);
        for (k, c) in channels.iter_mut().enumerate() {
            c.samples.push(num(k + 1)? * factors[k]);
        }
    }
    Ok((times, lines))
}

/// The sample rate of `times`, Hz, checked to be uniform and to agree with
/// the `sample_rate_hz` comment where there is one.
fn uniform_rate(
    times: &[f64],
    lines: &[usize],
    header_line: usize,
    meta: &BTreeMap<String, String>,
    origin: &str,
) -> Result<f64, RecordingError> {
    if times.len() < 2 {
        return Err(RecordingError::Csv {
            origin: origin.into(),
            line: header_line + 1,
            reason: "fewer than two samples".into(),
        });
    }
    let dt = (times[times.len() - 1] - times[0]) / (times.len() - 1) as f64;
    for (i, w) in times.windows(2).enumerate() {
        if ((w[1] - w[0]) - dt).abs() > 1e-3 * dt + 1e-9 {
            return Err(RecordingError::Csv {
                origin: origin.into(),
                line: lines[i + 1],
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
            channel: "time".into(),
            expected_hz: stated,
            found_hz: rate,
        });
    }
    Ok(rate)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn files_as_labs_write_them_are_read_in_si() {
        // A cantilever's response-only file: `time [s]`, acceleration in g.
        let g = "time [s],acceleration [g]\n0.000,0.5\n0.001,-1.0\n0.002,0.25\n";
        let s = Recording::from_lab_csv(g, "cantilever.csv", &[]).unwrap();
        assert_eq!(s.recording.channels[0].unit, "m/s^2");
        assert_eq!(s.recording.channels[0].samples, vec![0.5 * 9.80665, -9.80665, 0.25 * 9.80665]);
        assert_eq!(s.conversions, vec!["acceleration [g] -> m/s^2 x 9.80665".to_string()]);
        assert!((s.recording.meta.sample_rate_hz - 1000.0).abs() < 1e-9);
        // Semicolons with decimal commas, time in ms, a comment inside, kN.
        let eu = "# exported by a logger\nt (ms);F (kN);x [mm]\n10;1,5;2\n# pause\n20;2,0;4\n30;2,5;8\n";
        let s = Recording::from_lab_csv(eu, "eu.csv", &[]).unwrap();
        assert_eq!(s.delimiter, ';');
        assert!((s.start_s - 0.01).abs() < 1e-15);
        assert!((s.recording.meta.sample_rate_hz - 100.0).abs() < 1e-9);
        assert_eq!(s.recording.channels[0].samples, vec![1500.0, 2000.0, 2500.0]);
        assert_eq!(s.recording.channels[1].samples, vec![0.002, 0.004, 0.008]);
        // Tabs, and a clock column in microseconds kept as a channel in s.
        let tab = "time_s\tclock [us]\tacc_x [m/s^2]\n0\t100\t1\n0.5\t500100\t2\n1.0\t1000100\t3\n";
        let s = Recording::from_lab_csv(tab, "tab.csv", &[]).unwrap();
        assert_eq!(s.recording.channels[0].unit, "s");
        assert!((s.recording.channels[0].samples[1] - 0.5001).abs() < 1e-12);
        // The unit from --unit is converted too; the time needs its unit.
        let bare = "time,acc\n0,1\n1,2\n";
        let given = [("time".to_string(), "s".to_string()), ("acc".to_string(), "mm/s^2".to_string())];
        let s = Recording::from_lab_csv(bare, "bare.csv", &given).unwrap();
        assert_eq!(s.recording.channels[0].samples, vec![1e-3, 2e-3]);
        let e = Recording::from_lab_csv(bare, "bare.csv", &given[1..]).unwrap_err();
        assert!(e.to_string().contains("`time` has no unit"), "{e}");
    }

    #[test]
    fn a_file_that_is_not_a_time_series_is_named() {
        let e = Recording::from_lab_csv("freq,acc [g]\n1,2\n", "f.csv", &[]).unwrap_err();
        assert!(e.to_string().contains("f.csv, line 1") && e.to_string().contains("must be the time"), "{e}");
        let e = Recording::from_lab_csv("time [s],a [g]\n0,1\n# c\n1,x\n", "f.csv", &[]).unwrap_err();
        assert!(e.to_string().contains("f.csv, line 4"), "{e}");
        let e = Recording::from_lab_csv("time [h],a [g]\n0,1\n1,2\n", "f.csv", &[]).unwrap_err();
        assert!(e.to_string().contains("`h`"), "{e}");
    }
}
