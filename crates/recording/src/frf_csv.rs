//! Measured FRFs as CSV, for users whose analyser exports them: a header
//! `freq_hz,<ch>_re,<ch>_im,...`, then one line per frequency; lines
//! starting with `#` are comments.

use crate::RecordingError;

/// FRFs of several channels on one frequency axis.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredFrf {
    /// Strictly increasing, Hz.
    pub freq_hz: Vec<f64>,
    /// Channel names, from the header.
    pub channels: Vec<String>,
    /// Per channel, per frequency line: (real, imaginary), in the unit of
    /// the export (accelerance: m/s^2 per N).
    pub h: Vec<Vec<(f64, f64)>>,
    /// Per channel, the unit written in the header (`H_re [(m/s^2)/N]`), or
    /// empty where none is.
    pub units: Vec<String>,
}

/// A column name and the unit in brackets after it, if any.
fn split_unit(col: &str) -> (&str, &str) {
    match col.split_once('[') {
        Some((n, u)) => (n.trim(), u.trim_end_matches(']').trim()),
        None => (col.trim(), ""),
    }
}

/// Fewer lines than this give no resonance to speak of.
pub const MIN_LINES: usize = 8;

/// Whether `text` looks like an FRF export (its header starts with `freq_hz`).
pub fn is_frf_csv(text: &str) -> bool {
    text.lines().find(|l| !l.starts_with('#')).is_some_and(|h| h.trim_start().starts_with("freq_hz"))
}

fn err(origin: &str, line: usize, reason: impl Into<String>) -> RecordingError {
    RecordingError::Csv { origin: origin.into(), line, reason: reason.into() }
}

/// Reads an FRF export, naming the line of whatever is wrong.
///
/// Over a screen: one pass over the file (metadata, header, units, rows), each step naming the line it reads.
pub fn parse_frf_csv(text: &str, origin: &str) -> Result<MeasuredFrf, RecordingError> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.starts_with('#') && !l.trim().is_empty());
    let (hl, header) =
        lines.next().ok_or_else(|| err(origin, 1, "empty file: expected a header `freq_hz,<ch>_re,<ch>_im,...`"))?;
    // The header through the csv crate: a channel's name may be quoted and
    // hold a comma or a quote (the data lines are numbers only).
    let header_fields: Vec<String> = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(header.as_bytes())
        .records()
        .next()
        .and_then(Result::ok)
        .map(|r| r.iter().map(|f| f.trim().to_string()).collect())
        .unwrap_or_default();
    let header: Vec<&str> = header_fields.iter().map(String::as_str).collect();
    if header.first().map(|h| split_unit(h).0) != Some("freq_hz")
        || header.len() < 3
        || !(header.len() - 1).is_multiple_of(2)
    {
        return Err(err(origin, hl + 1, "expected a header `freq_hz,<ch>_re,<ch>_im,...`"));
    }
    let mut channels = Vec::new();
    let mut units = Vec::new();
    for pair in header[1..].chunks(2) {
        let ((re, u_re), (im, u_im)) = (split_unit(pair[0]), split_unit(pair[1]));
        if !u_im.is_empty() && u_im != u_re {
            return Err(err(
                origin,
                hl + 1,
                format!("columns `{re}` and `{im}` have different units `{u_re}` and `{u_im}`"),
            ));
        }
        units.push(u_re.to_string());
        let name = re
            .strip_suffix("_re")
            .filter(|n| !n.is_empty())
            .ok_or_else(|| err(origin, hl + 1, format!("column `{re}` should be `<channel>_re`")))?;
        if im != format!("{name}_im") {
            return Err(err(origin, hl + 1, format!("column `{im}` should be `{name}_im`")));
        }
        if channels.iter().any(|c| c == name) {
            return Err(err(origin, hl + 1, format!("channel `{name}` appears twice")));
        }
        channels.push(name.to_string());
    }
    let mut freq_hz = Vec::new();
    let mut h: Vec<Vec<(f64, f64)>> = vec![Vec::new(); channels.len()];
    for (i, l) in lines {
        let line = i + 1;
        let fields: Vec<&str> = l.split(',').map(str::trim).collect();
        if fields.len() != header.len() {
            return Err(err(origin, line, format!("{} fields, the header has {}", fields.len(), header.len())));
        }
        let mut v = Vec::with_capacity(fields.len());
        for (col, x) in fields.iter().enumerate() {
            let value = x
                .parse::<f64>()
                .map_err(|_| err(origin, line, format!("column `{}`: `{x}` is not a number", header[col])))?;
            if !value.is_finite() {
                return Err(err(origin, line, format!("column `{}`: `{x}` is not finite", header[col])));
            }
            v.push(value);
        }
        if let Some(prev) = freq_hz.last() {
            if v[0] <= *prev {
                return Err(err(
                    origin,
                    line,
                    format!("frequency {} Hz does not follow {prev} Hz (must increase)", v[0]),
                ));
            }
        } else if v[0] < 0.0 {
            return Err(err(origin, line, format!("frequency {} Hz is negative", v[0])));
        }
        freq_hz.push(v[0]);
        for (c, hc) in h.iter_mut().enumerate() {
            hc.push((v[1 + 2 * c], v[2 + 2 * c]));
        }
    }
    if freq_hz.len() < MIN_LINES {
        return Err(err(
            origin,
            text.lines().count(),
            format!("{} frequency lines, at least {MIN_LINES} needed", freq_hz.len()),
        ));
    }
    Ok(MeasuredFrf { freq_hz, channels, h, units })
}

impl MeasuredFrf {
    /// The CSV that [`parse_frf_csv`] reads back: the header with each
    /// channel's unit, then one line per frequency, every number written in
    /// Rust's shortest round-trip form (so a written file reads back exactly).
    pub fn to_csv(&self) -> String {
        let mut fields = vec!["freq_hz".to_string()];
        for (c, u) in self.channels.iter().zip(&self.units) {
            let unit = if u.is_empty() { String::new() } else { format!(" [{u}]") };
            fields.extend([format!("{c}_re{unit}"), format!("{c}_im{unit}")]);
        }
        // The header through the csv crate, which quotes a name that needs it.
        let mut w = csv::Writer::from_writer(Vec::new());
        let mut s = w
            .write_record(&fields)
            .ok()
            .and_then(|_| w.into_inner().ok())
            .and_then(|b| String::from_utf8(b).ok())
            .expect("a CSV record of UTF-8 strings writes to memory");
        for (k, f) in self.freq_hz.iter().enumerate() {
            s.push_str(&f.to_string());
            for ch in &self.h {
                s.push_str(&format!(",{},{}", ch[k].0, ch[k].1));
            }
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> String {
        let mut s = String::from("# exported\nfreq_hz,f1_re,f1_im\n");
        for k in 0..10 {
            s.push_str(&format!("{},{},{}\n", k as f64 * 0.5, 0.1 * k as f64, -0.2));
        }
        s
    }

    #[test]
    fn reads_an_export() {
        let f = parse_frf_csv(&sample(), "t.csv").unwrap();
        assert_eq!(f.channels, vec!["f1"]);
        assert_eq!(f.freq_hz.len(), 10);
        assert_eq!(f.h[0][2], (0.2, -0.2));
        assert!(is_frf_csv(&sample()));
    }

    #[test]
    fn writes_what_it_reads() {
        let mut f = parse_frf_csv(&sample(), "t.csv").unwrap();
        f.units = vec!["(m/s^2)/N".into()];
        f.h[0][3] = (1.0 / 3.0, -2e-300);
        let back = parse_frf_csv(&f.to_csv(), "back.csv").unwrap();
        assert_eq!(back, f);
        assert!(f.to_csv().starts_with("freq_hz,f1_re [(m/s^2)/N],f1_im [(m/s^2)/N]\n"));
    }

    #[test]
    fn names_that_need_quoting_read_back() {
        // `acc,1` was written unquoted, so the tool's own export did not read back.
        let mut f = parse_frf_csv(&sample(), "t.csv").unwrap();
        for name in ["acc,1", "a \"b\" c"] {
            f.channels = vec![name.into()];
            let text = f.to_csv();
            let back = parse_frf_csv(&text, "back.csv").unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
            assert_eq!(back.channels, vec![name.to_string()], "{text}");
        }
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse_frf_csv(&sample().replace("1.5,", "abc,"), "t.csv").unwrap_err();
        assert_eq!(e.to_string(), "t.csv, line 6: column `freq_hz`: `abc` is not a number");
        let e = parse_frf_csv(&sample().replace("2,0.4", "0.2,0.4"), "t.csv").unwrap_err();
        assert!(e.to_string().contains("line 7: frequency 0.2 Hz does not follow 1.5 Hz"), "{e}");
        let e = parse_frf_csv(&sample().replace("f1_im", "f2_im"), "t.csv").unwrap_err();
        assert!(e.to_string().contains("line 2: column `f2_im` should be `f1_im`"), "{e}");
        let e = parse_frf_csv(&sample().replace(",-0.2\n4.5", ",NaN\n4.5"), "t.csv").unwrap_err();
        assert!(e.to_string().contains("not finite"), "{e}");
        assert!(parse_frf_csv("", "t.csv").unwrap_err().to_string().contains("empty file"));
    }
}
