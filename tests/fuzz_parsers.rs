//! Bounded fuzzing of every parser the pipeline feeds with users' files:
//! PEER `.AT2` records, MCAP and CSV recordings, FRF exports, and the TOML
//! parameter files and ledger.  Each harness starts from a valid committed
//! file and applies a few random mutations (flipped, inserted or deleted
//! bytes, truncation, dropped or repeated lines, numbers replaced by NaN,
//! infinities, negatives, text), then asks that the parser answer with a
//! value or an error, never a panic, and that what it accepts is sound.
//!
//! Runs on the stable toolchain with proptest; the number of cases per
//! harness is `PROPTEST_CASES` (default below), so CI's time is bounded.
//! A failing case is shrunk and written under `tests/fuzz_parsers.proptest-regressions`,
//! which proptest replays first on every later run: commit that file and
//! it becomes a regression test.

use std::path::Path;

use proptest::prelude::*;
use roller_isolation::{ledger, motion, params, recording};

const DEFAULT_CASES: u32 = 300;

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(DEFAULT_CASES);
    ProptestConfig { cases, ..ProptestConfig::default() }
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn text(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// One edit of a text; positions are fractions of its length, so that the
/// same strategy serves every input.
#[derive(Debug, Clone)]
enum TextEdit {
    DeleteLine(f64),
    RepeatLine(f64),
    SwapLines(f64, f64),
    Truncate(f64),
    ReplaceNumber(f64, &'static str),
    Insert(f64, char),
    DeleteChars(f64, usize),
}

const TOKENS: [&str; 14] = ["nan", "NaN", "inf", "-inf", "1e999", "-1", "0", "-0", "", "abc", "1e-320", "99999999999999999999999", "0x10", "1,5"];
const CHARS: [char; 14] = [',', '"', '=', '[', ']', '{', '}', '\n', '#', '.', '-', 'e', ' ', '\u{e9}'];

fn text_edit() -> impl Strategy<Value = TextEdit> {
    let p = || 0.0..1.0f64;
    prop_oneof![
        p().prop_map(TextEdit::DeleteLine),
        p().prop_map(TextEdit::RepeatLine),
        (p(), p()).prop_map(|(a, b)| TextEdit::SwapLines(a, b)),
        p().prop_map(TextEdit::Truncate),
        (p(), proptest::sample::select(&TOKENS[..])).prop_map(|(a, t)| TextEdit::ReplaceNumber(a, t)),
        (p(), proptest::sample::select(&CHARS[..])).prop_map(|(a, c)| TextEdit::Insert(a, c)),
        (p(), 1..40usize).prop_map(|(a, n)| TextEdit::DeleteChars(a, n)),
    ]
}

fn at(p: f64, len: usize) -> usize {
    ((p * len as f64) as usize).min(len.saturating_sub(1))
}

/// Spans of number-like tokens: runs of digits, '.', 'e', 'E', '+', '-' holding a digit.
fn numbers(s: &str) -> Vec<(usize, usize)> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() || matches!(b[i], b'.' | b'-' | b'+') {
            let j = (i..b.len()).find(|&j| !(b[j].is_ascii_digit() || matches!(b[j], b'.' | b'-' | b'+' | b'e' | b'E'))).unwrap_or(b.len());
            if b[i..j].iter().any(u8::is_ascii_digit) {
                out.push((i, j));
            }
            i = j.max(i + 1);
        } else {
            i += 1;
        }
    }
    out
}

fn floor_char(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn apply(base: &str, edits: &[TextEdit]) -> String {
    let mut s = base.to_string();
    for e in edits {
        let mut lines: Vec<String> = s.split('\n').map(str::to_string).collect();
        match e {
            TextEdit::DeleteLine(p) => {
                let i = at(*p, lines.len());
                lines.remove(i);
                s = lines.join("\n");
            }
            TextEdit::RepeatLine(p) => {
                let i = at(*p, lines.len());
                let l = lines[i].clone();
                lines.insert(i, l);
                s = lines.join("\n");
            }
            TextEdit::SwapLines(a, b) => {
                let (i, j) = (at(*a, lines.len()), at(*b, lines.len()));
                lines.swap(i, j);
                s = lines.join("\n");
            }
            TextEdit::Truncate(p) => {
                let i = floor_char(&s, at(*p, s.len()));
                s.truncate(i);
            }
            TextEdit::ReplaceNumber(p, t) => {
                let n = numbers(&s);
                if !n.is_empty() {
                    let (a, b) = n[at(*p, n.len())];
                    s.replace_range(a..b, t);
                }
            }
            TextEdit::Insert(p, c) => {
                let i = floor_char(&s, at(*p, s.len() + 1).min(s.len()));
                s.insert(i, *c);
            }
            TextEdit::DeleteChars(p, n) => {
                let a = floor_char(&s, at(*p, s.len()));
                let b = floor_char(&s, (a + n).min(s.len()));
                s.replace_range(a..b.max(a), "");
            }
        }
    }
    s
}

fn edits() -> impl Strategy<Value = Vec<TextEdit>> {
    proptest::collection::vec(text_edit(), 1..4)
}

/// One edit of bytes (for MCAP).
#[derive(Debug, Clone)]
enum ByteEdit {
    Flip(f64, u8),
    Set(f64, u8),
    /// Eight 0xFF bytes: a length or offset field claiming the maximum.
    Huge(f64),
    Truncate(f64),
    Delete(f64, usize),
    Insert(f64, Vec<u8>),
}

fn byte_edits() -> impl Strategy<Value = Vec<ByteEdit>> {
    let p = || 0.0..1.0f64;
    let one = prop_oneof![
        (p(), 0..8u8).prop_map(|(a, b)| ByteEdit::Flip(a, b)),
        (p(), any::<u8>()).prop_map(|(a, v)| ByteEdit::Set(a, v)),
        p().prop_map(ByteEdit::Huge),
        p().prop_map(ByteEdit::Truncate),
        (p(), 1..64usize).prop_map(|(a, n)| ByteEdit::Delete(a, n)),
        (p(), proptest::collection::vec(any::<u8>(), 1..16)).prop_map(|(a, v)| ByteEdit::Insert(a, v)),
    ];
    proptest::collection::vec(one, 1..4)
}

fn apply_bytes(base: &[u8], edits: &[ByteEdit]) -> Vec<u8> {
    let mut b = base.to_vec();
    for e in edits {
        if b.is_empty() {
            break;
        }
        match e {
            ByteEdit::Flip(p, bit) => {
                let i = at(*p, b.len());
                b[i] ^= 1 << bit;
            }
            ByteEdit::Set(p, v) => {
                let i = at(*p, b.len());
                b[i] = *v;
            }
            ByteEdit::Huge(p) => {
                let i = at(*p, b.len());
                for x in b.iter_mut().skip(i).take(8) {
                    *x = 0xFF;
                }
            }
            ByteEdit::Truncate(p) => b.truncate(at(*p, b.len())),
            ByteEdit::Delete(p, n) => {
                let i = at(*p, b.len());
                let j = (i + n).min(b.len());
                b.drain(i..j);
            }
            ByteEdit::Insert(p, v) => {
                let i = at(*p, b.len());
                b.splice(i..i, v.iter().copied());
            }
        }
    }
    b
}

fn at2_base() -> String {
    text("data/records/ImperialValley1979_ElCentroArray6_RSN181/RSN181_IMPVALL.H_H-E06140.AT2")
}

fn small_recording() -> recording::Recording {
    let bytes = std::fs::read(root().join("data/lab/bearing-forced.mcap")).unwrap();
    recording::Recording::from_mcap(&bytes, "bearing-forced.mcap").unwrap()
}

fn frf_base() -> String {
    let mut s = String::from("freq_hz,floor1_re,floor1_im,floor2_re,floor2_im\n");
    for k in 0..40 {
        let f = k as f64 * 0.5;
        let x = 1.0 / (1.0 + (f - 7.0).powi(2));
        s.push_str(&format!("{f},{:.6},{:.6},{:.6},{:.6}\n", 0.1 * x, -x, 0.2 * x, -2.0 * x));
    }
    s
}

#[test]
fn the_bases_are_valid() {
    motion::parse_at2(&at2_base(), "base.AT2").unwrap();
    let rec = small_recording();
    recording::Recording::from_csv(&rec.to_csv(), "base.csv").unwrap();
    recording::frf::parse_frf_csv(&frf_base(), "base.csv").unwrap();
    params::BuildingFile::parse(&text("data/building.toml"), "building.toml").unwrap();
    params::BearingFile::parse(&text("data/bearing.toml"), "bearing.toml").unwrap();
    params::StudyFile::parse(&text("data/study.toml"), "study.toml").unwrap();
    params::lab::EmulatorFile::parse(&text("data/lab/emulator.toml"), "emulator.toml").unwrap();
    ledger::Ledger::parse(&text("data/published.toml"), "published.toml").unwrap();
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn at2_reader_never_panics(e in edits()) {
        let t = apply(&at2_base(), &e);
        if let Ok(r) = motion::parse_at2(&t, "fuzz.AT2") {
            prop_assert!(r.dt_s.is_finite() && r.dt_s > 0.0, "accepted dt = {}", r.dt_s);
            prop_assert!(r.accel_m_s2.iter().all(|a| a.is_finite()), "accepted a non-finite sample");
            let _ = motion::peak_ground_motion(&r);
        }
    }

    #[test]
    fn at2_reader_takes_any_text(t in ".{0,400}") {
        let _ = motion::parse_at2(&t, "fuzz.AT2");
    }

    #[test]
    fn mcap_reader_never_panics(e in byte_edits()) {
        let base = std::fs::read(root().join("data/lab/bearing-forced.mcap")).unwrap();
        let b = apply_bytes(&base, &e);
        if let Ok(rec) = recording::Recording::from_mcap(&b, "fuzz.mcap") {
            prop_assert!(rec.validate("fuzz.mcap").is_ok());
            for c in &rec.channels {
                prop_assert!(c.samples.iter().all(|v| v.is_finite()));
            }
        }
    }

    #[test]
    fn mcap_reader_takes_any_bytes(b in proptest::collection::vec(any::<u8>(), 0..600)) {
        let mut bytes = b"\x89MCAP0\r\n".to_vec();
        bytes.extend(b);
        let _ = recording::Recording::from_mcap(&bytes, "fuzz.mcap");
    }

    #[test]
    fn csv_recording_reader_never_panics(e in edits()) {
        let t = apply(&small_recording().to_csv(), &e);
        if let Ok(rec) = recording::Recording::from_csv(&t, "fuzz.csv") {
            prop_assert!(rec.validate("fuzz.csv").is_ok());
            let again = recording::Recording::from_csv(&rec.to_csv(), "again.csv");
            prop_assert!(again.is_ok(), "what was accepted does not read back: {:?}", again.err());
        }
    }

    #[test]
    fn frf_reader_never_panics(e in edits()) {
        let t = apply(&frf_base(), &e);
        if let Ok(f) = recording::frf::parse_frf_csv(&t, "fuzz.csv") {
            prop_assert!(f.freq_hz.windows(2).all(|w| w[1] > w[0]));
            prop_assert!(f.h.iter().all(|c| c.len() == f.freq_hz.len()));
        }
    }

    #[test]
    fn building_file_never_panics(e in edits()) {
        let t = apply(&text("data/building.toml"), &e);
        if let Ok(b) = params::BuildingFile::parse(&t, "fuzz.toml") {
            if let Ok(spec) = b.frame_spec(&b.readings) {
                let _ = spec.assemble(roller_isolation::frame::BaseCondition::Fixed);
            }
        }
    }

    #[test]
    fn bearing_file_never_panics(e in edits()) {
        let t = apply(&text("data/bearing.toml"), &e);
        if let Ok(b) = params::BearingFile::parse(&t, "fuzz.toml") {
            let _ = b.isolated_bearing(&b.readings, 10.0, 1.0);
        }
    }

    #[test]
    fn study_and_emulator_files_never_panic(e in edits()) {
        let _ = params::StudyFile::parse(&apply(&text("data/study.toml"), &e), "fuzz.toml");
        let _ = params::lab::EmulatorFile::parse(&apply(&text("data/lab/emulator.toml"), &e), "fuzz.toml");
    }

    #[test]
    fn ledger_never_panics(e in edits()) {
        let _ = ledger::Ledger::parse(&apply(&text("data/published.toml"), &e), "fuzz.toml");
    }
}
