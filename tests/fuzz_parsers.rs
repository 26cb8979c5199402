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
use roller_isolation::{identification, ledger, motion, params, recording};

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
    /// A number of the first five lines (where headers declare sizes and
    /// steps) replaced, with large but valid counts among the tokens.
    ReplaceHeaderNumber(f64, &'static str),
    Insert(f64, char),
    DeleteChars(f64, usize),
}

const TOKENS: [&str; 17] = [
    "nan",
    "NaN",
    "inf",
    "-inf",
    "1e999",
    "-1",
    "0",
    "-0",
    "",
    "abc",
    "1e-320",
    "99999999999999999999999",
    "0x10",
    "1,5",
    "999999999999",
    "4294967296",
    "18446744073709551615",
];
const CHARS: [char; 14] = [',', '"', '=', '[', ']', '{', '}', '\n', '#', '.', '-', 'e', ' ', '\u{e9}'];

fn text_edit() -> impl Strategy<Value = TextEdit> {
    let p = || 0.0..1.0f64;
    prop_oneof![
        p().prop_map(TextEdit::DeleteLine),
        p().prop_map(TextEdit::RepeatLine),
        (p(), p()).prop_map(|(a, b)| TextEdit::SwapLines(a, b)),
        p().prop_map(TextEdit::Truncate),
        (p(), proptest::sample::select(&TOKENS[..])).prop_map(|(a, t)| TextEdit::ReplaceNumber(a, t)),
        (p(), proptest::sample::select(&TOKENS[..])).prop_map(|(a, t)| TextEdit::ReplaceHeaderNumber(a, t)),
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
            let j = (i..b.len())
                .find(|&j| !(b[j].is_ascii_digit() || matches!(b[j], b'.' | b'-' | b'+' | b'e' | b'E')))
                .unwrap_or(b.len());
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
            TextEdit::ReplaceHeaderNumber(p, t) => {
                let head = s.split('\n').take(5).map(|l| l.len() + 1).sum::<usize>().min(s.len());
                let n: Vec<(usize, usize)> = numbers(&s).into_iter().filter(|&(_, b)| b <= head).collect();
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

/// The FRF base with units in its header, as an analyser exports it.
fn frf_base_with_units() -> String {
    frf_base().replacen(
        "freq_hz,floor1_re,floor1_im,floor2_re,floor2_im",
        "freq_hz,floor1_re [(m/s^2)/N],floor1_im [(m/s^2)/N],floor2_re [m/N],floor2_im [m/N]",
        1,
    )
}

/// A short impact record of a known two-mode system: two hits, 1 kHz, 4 s.
fn impact_base() -> identification::forced_series::ForcedSeries {
    use identification::known_systems::{KnownSystem, half_sine_pulse};
    let sys = KnownSystem::beam_like(&[(12.0, 0.02), (31.0, 0.02)], 2);
    let (fs, n) = (1000.0, 4000);
    let mut force = half_sine_pulse(n, fs, 100, 0.004, 50.0);
    for (k, v) in half_sine_pulse(n, fs, 2100, 0.004, 40.0).into_iter().enumerate() {
        force[k] += v;
    }
    let responses = (0..2).map(|o| sys.response(o, 0, &force, fs, identification::FrfKind::Accelerance)).collect();
    identification::forced_series::ForcedSeries {
        origin: "fuzz".into(),
        sample_rate_hz: fs,
        force,
        force_name: "force".into(),
        responses,
        response_names: vec!["a1".into(), "a2".into()],
        kind: identification::FrfKind::Accelerance,
    }
}

/// Every number a successful identification returns is finite.
fn assert_finite_model(m: &identification::ModalModel) -> Result<(), TestCaseError> {
    for md in m.modes.iter().chain(&m.computational_poles) {
        prop_assert!(
            md.frequency_hz.is_finite()
                && md.damping_ratio.is_finite()
                && md.mpc.is_finite()
                && md.mpd_deg.is_finite()
                && md.local_share.is_finite(),
            "{md:?}"
        );
        prop_assert!(md.shape.iter().all(|v| v.re.is_finite() && v.im.is_finite()), "{md:?}");
    }
    prop_assert!(m.stats.synthesis_error.is_finite());
    Ok(())
}

#[test]
fn the_bases_are_valid() {
    recording::frf_csv::parse_frf_csv(&frf_base_with_units(), "base.csv").unwrap();
    let set = identification::hits::impact_frfs(&[impact_base()], &identification::hits::ImpactOptions::default())
        .unwrap()
        .h1;
    identification::modes_from_frfs(
        &set,
        &identification::ModalOptions { band_hz: Some((2.0, 60.0)), ..Default::default() },
    )
    .unwrap();
    motion::parse_at2(&at2_base(), "base.AT2").unwrap();
    let rec = small_recording();
    recording::Recording::from_csv(&rec.to_csv(), "base.csv").unwrap();
    recording::frf_csv::parse_frf_csv(&frf_base(), "base.csv").unwrap();
    params::BuildingFile::parse(&text("data/building.toml"), "building.toml").unwrap();
    params::BearingFile::parse(&text("data/bearing.toml"), "bearing.toml").unwrap();
    params::StudyFile::parse(&text("data/study.toml"), "study.toml").unwrap();
    params::emulator_file::EmulatorFile::parse(&text("data/lab/emulator.toml"), "emulator.toml").unwrap();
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
    fn lab_csv_reader_never_panics(e in edits(), given in proptest::collection::vec(("[a-z_*]{0,8}", "[a-zA-Z/^0-9 ]{0,8}"), 0..3)) {
        // Files as labs write them: `time [ms]`, units converted, semicolons
        // with decimal commas, comments inside. Whatever is accepted is in SI,
        // finite, and its conversions are named.
        let base = "# logger export\nt (ms);acc [g];F [kN];clock [us]\n0;0,5;1,0;100\n10;-1,0;2,0;10100\n# pause\n20;0,25;3,0;20100\n30;0,1;0,5;30100\n";
        let t = apply(base, &e);
        if let Ok(s) = recording::Recording::from_lab_csv(&t, "fuzz.csv", &given) {
            prop_assert!(s.recording.validate("fuzz.csv").is_ok());
            prop_assert!(s.start_s.is_finite());
            prop_assert!(s.recording.channels.iter().all(|c| recording::UNITS.contains(&c.unit.as_str())));
        }
    }

    #[test]
    fn response_only_chain_never_panics(scale in prop_oneof![Just(1.0), -1e3..1e3f64, Just(0.0), Just(1e300)], offset in -1e3..1e3f64, cut in 1usize..3000, spikes in proptest::collection::vec((0usize..3000, -1e6..1e6f64), 0..4), fs in prop_oneof![Just(200.0), 1e-2..1e5f64], output_only in any::<bool>()) {
        // A free decay scaled, offset, cut short, with spikes, at any rate,
        // as free decays or output-only: modes with finite numbers, or an error.
        let n = cut.max(2);
        let mut text = String::from("time_s,a [m/s^2],b [m/s^2]\n");
        for k in 0..n {
            let t = k as f64 / 200.0;
            let x = (-0.3 * t).exp() * (2.0 * std::f64::consts::PI * 5.0 * t).sin() * if k > 100 { 1.0 } else { 0.0 };
            let spike: f64 = spikes.iter().filter(|(i, _)| *i == k).map(|(_, v)| v).sum();
            text.push_str(&format!("{},{:e},{:e}\n", k as f64 / fs, x * scale + offset + spike, 0.5 * x * scale - offset));
        }
        let options = identify_workflow::Options { output_only, ..Default::default() };
        if let Ok(l) = identify_workflow::load_bytes(text.as_bytes(), Path::new("fuzz.csv"), &options)
            && let Ok(a) = identify_workflow::identify(vec![("fuzz.csv".into(), l)], &options)
        {
            prop_assert!(!a.modes.is_empty());
            for m in &a.modes {
                prop_assert!(m.frequency_hz.is_finite() && m.damping_percent.is_finite() && m.mpc.is_finite() && m.local_share.is_finite() && m.contribution.is_finite());
                prop_assert!(m.shape.iter().all(|s| s.1.is_finite() && s.2.is_finite()));
            }
            prop_assert!(a.stft.iter().all(|r| r.frequency_hz.is_finite() && r.damping_percent.is_finite()));
            prop_assert!(a.estimator.synthesis_error.is_finite());
        }
    }

    #[test]
    fn frf_reader_never_panics(e in edits()) {
        let t = apply(&frf_base(), &e);
        if let Ok(f) = recording::frf_csv::parse_frf_csv(&t, "fuzz.csv") {
            prop_assert!(f.freq_hz.windows(2).all(|w| w[1] > w[0]));
            prop_assert!(f.h.iter().all(|c| c.len() == f.freq_hz.len()));
        }
    }

    #[test]
    fn frf_units_never_panic(e in edits(), given in proptest::collection::vec(("[a-z0-9*]{0,8}", "[a-zA-Z0-9/^()*. ]{0,12}"), 0..3)) {
        let t = apply(&frf_base_with_units(), &e);
        if let Ok(f) = recording::frf_csv::parse_frf_csv(&t, "fuzz.csv") {
            prop_assert_eq!(f.units.len(), f.channels.len());
            for (c, u) in f.channels.iter().zip(&f.units) {
                if let Ok(unit) = recording::resolve_unit("fuzz.csv", c, u, &given, &["m/N", "(m/s)/N", "(m/s^2)/N"]) {
                    prop_assert!(!unit.is_empty());
                }
            }
            let back = recording::frf_csv::parse_frf_csv(&f.to_csv(), "back.csv");
            prop_assert_eq!(back.ok(), Some(f));
        }
    }

    #[test]
    fn estimator_never_panics_on_what_the_reader_accepts(e in edits(), lo in 0.0..20.0f64, width in 0.0..30.0f64, order in proptest::option::of(0usize..200)) {
        // Whatever FRF file the reader accepts, the estimator returns finite
        // numbers or an error; the band and order are fuzzed with it.
        let t = apply(&frf_base(), &e);
        if let Ok(f) = recording::frf_csv::parse_frf_csv(&t, "fuzz.csv") {
            let h = f.h.iter().map(|ch| ch.iter().map(|(re, im)| identification::C64::new(*re, *im)).collect()).collect();
            let set = identification::FrfSet::single_reference(f.freq_hz, f.channels, "force", identification::FrfKind::Accelerance, h);
            if let Ok(m) = identification::modes_from_frfs(&set, &identification::ModalOptions { band_hz: Some((lo, lo + width)), max_order: order, ..Default::default() }) {
                assert_finite_model(&m)?;
            }
        }
    }

    #[test]
    fn impact_chain_never_panics(scale in prop_oneof![Just(1.0), -1e3..1e3f64, Just(0.0), Just(1e300)], offset in -1e3..1e3f64, cut in 1usize..4000, spikes in proptest::collection::vec((0usize..4000, -1e6..1e6f64), 0..4), fs in prop_oneof![Just(1000.0), 1e-3..1e6f64]) {
        // A known record scaled (any sign, zero, huge), offset, cut short,
        // with spikes, at any sampling rate: FRFs and modes are finite or an
        // error says why.
        let mut r = impact_base();
        r.sample_rate_hz = fs;
        for v in r.force.iter_mut() {
            *v = *v * scale + offset;
        }
        for (k, v) in &spikes {
            r.force[*k] += v;
            r.responses[0][*k] -= v;
        }
        r.force.truncate(cut);
        for resp in &mut r.responses {
            resp.truncate(cut);
        }
        if let Ok(f) = identification::hits::impact_frfs(&[r], &identification::hits::ImpactOptions::default()) {
            prop_assert!(f.h1.h.iter().flatten().flatten().all(|v| v.re.is_finite() && v.im.is_finite()), "non-finite FRF");
            if let Ok(m) = identification::modes_from_frfs(&f.h1, &identification::ModalOptions { band_hz: Some(f.force_band_hz), ..Default::default() }) {
                assert_finite_model(&m)?;
            }
        }
    }

    #[test]
    fn building_file_never_panics(e in edits()) {
        let t = apply(&text("data/building.toml"), &e);
        if let Ok(b) = params::BuildingFile::parse(&t, "fuzz.toml")
            && let Ok(spec) = model::from_files::frame_spec(&b, &b.readings) {
                let _ = spec.assemble(roller_isolation::frame::BaseCondition::Fixed);
            }
    }

    #[test]
    fn bearing_file_never_panics(e in edits()) {
        let t = apply(&text("data/bearing.toml"), &e);
        if let Ok(b) = params::BearingFile::parse(&t, "fuzz.toml") {
            let _ = model::from_files::isolated_bearing(&b, &b.readings, 10.0, 1.0);
        }
    }

    #[test]
    fn study_and_emulator_files_never_panic(e in edits()) {
        let _ = params::StudyFile::parse(&apply(&text("data/study.toml"), &e), "fuzz.toml");
        let _ = params::emulator_file::EmulatorFile::parse(&apply(&text("data/lab/emulator.toml"), &e), "fuzz.toml");
    }

    #[test]
    fn uncertainty_file_never_panics(e in edits(), u in 0.0..1.0f64) {
        // Whatever uncertainty file the parser accepts, its draws (at one
        // point and at both ends of the unit interval) apply to the files
        // and the perturbed files parse or fail with an error.
        let case_records: Vec<Vec<roller_isolation::motion::Record>> = Vec::new();
        let (b, r, s) = (text("data/building.toml"), text("data/bearing.toml"), text("data/study.toml"));
        let files = roller_isolation::uncertainty::paper_model::StudyFiles { building: ("b", &b), bearing: ("r", &r), study: ("s", &s) };
        let case = roller_isolation::uncertainty::paper_model::StudyCase::new(&files, &case_records).unwrap();
        let t = apply(&text("data/uncertainty.toml"), &e);
        if let Ok(spec) = roller_isolation::uncertainty::Spec::parse(&t, "fuzz.toml", case.documents()) {
            for point in [u, 1e-7, 1.0 - 1e-7] {
                let mut docs = case.documents().clone();
                for p in &spec.parameters {
                    let d = p.draw(point);
                    prop_assert!(d.as_f64().is_finite());
                    let _ = p.apply(docs.get_mut(&p.file).unwrap(), d);
                }
                let text_of = |n: &str| toml::to_string(&docs[n]).unwrap();
                if let Ok(bf) = params::BuildingFile::parse(&text_of("building"), "fuzz") {
                    let _ = model::from_files::frame_spec(&bf, &bf.readings);
                }
                let _ = params::BearingFile::parse(&text_of("bearing"), "fuzz");
                let _ = params::StudyFile::parse(&text_of("study"), "fuzz");
            }
        }
    }

    #[test]
    fn multi_setup_merge_and_clock_check_never_panic(
        modes in proptest::collection::vec(
            (prop_oneof![1e-3..1e3f64, Just(0.0), Just(f64::NAN)], proptest::collection::vec((-1e3..1e3f64, -1e3..1e3f64), 0..4)),
            0..6,
        ),
        setups in 1usize..4,
        fs in prop_oneof![Just(120.0), 1e-3..1e6f64, Just(0.0)],
    ) {
        // Modal tables of any frequencies and shapes (NaN, zero, empty), in
        // several set-ups sharing channel `c0`: merged modes with finite
        // numbers, or an error; clock offsets finite.
        let row = |(f, shape): &(f64, Vec<(f64, f64)>)| identification::ModeRow {
            mode: 1, frequency_hz: *f, damping_percent: 1.0, frequency_sd_hz: None, damping_sd_percent: None,
            estimates: None, mpc: 1.0, mpd_deg: 0.0, contribution: 0.5, local_share: 0.5, stable_links: 3, order: 10,
            shape: shape.iter().enumerate().map(|(i, (re, im))| (format!("c{i}"), *re, *im)).collect(),
            shape_sd: Vec::new(),
        };
        let rows: Vec<identification::ModeRow> = modes.iter().map(row).collect();
        for o in identification::clocks::clock_offsets(&rows, fs) {
            prop_assert!(o.offset_s.is_finite() && o.samples.is_finite() && o.residual_deg.is_finite());
        }
        let tables: Vec<(String, Vec<identification::ModeRow>)> = (0..setups).map(|k| (format!("s{k}"), rows.clone())).collect();
        if let Ok(m) = identification::multi_setup::merge(&tables, &["c0".to_string()]) {
            for r in &m.modes {
                prop_assert!(r.shape.iter().all(|(_, re, im)| re.is_finite() && im.is_finite()), "{r:?}");
            }
        }
    }

    #[test]
    fn ledger_never_panics(e in edits()) {
        let _ = ledger::Ledger::parse(&apply(&text("data/published.toml"), &e), "fuzz.toml");
    }
}
