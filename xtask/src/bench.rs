//! `cargo xtask bench`: wall-clock timings of the hot paths, median of
//! repeated runs.  Speed is measured here, never asserted in tests.
//!
//! Timings depend on the machine and on what else it is doing, so they are
//! not computed during `cargo xtask reproduce` (whose outputs must be the
//! same bytes on every run).  `--record` writes them, with a description of
//! the machine and the code version they were measured on, to
//! `data/performance.json`; the report's Performance section shows that
//! file and says when it was measured on other code than the report's.

use std::time::Instant;

use anyhow::Context;

use bearing::BearingParams;
use dynamics::{GroundMotion, Method, sample_times, simulate};
use model::equations::Discretisation;

use crate::{output, paths, provenance};

pub use pipeline::performance_file::{PERFORMANCE_FILE, PeerTiming, Performance, Timing};

fn median_ms(runs: usize, mut f: impl FnMut() -> anyhow::Result<()>) -> anyhow::Result<(f64, f64)> {
    let mut t = Vec::with_capacity(runs);
    for _ in 0..runs {
        let t0 = Instant::now();
        f()?;
        t.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    t.sort_by(f64::total_cmp);
    Ok((t[t.len() / 2], t[0]))
}

/// What `cargo xtask bench` was asked for.
pub struct Options<'a> {
    /// Runs per benchmark (the slow ones take at most three).
    pub runs: usize,
    /// Only these benchmarks, comma-separated.
    pub only: Option<&'a str>,
    /// Write the timings to data/performance.json.
    pub record: bool,
}

/// What every benchmark is given: the inputs and how many runs to take.
struct Bench {
    inputs: pipeline::Inputs,
    runs: usize,
    /// Runs of the slow benchmarks.
    few: usize,
}

/// One benchmark: its name (`--only`) and the function that times it.
type Benchmark = (&'static str, fn(&Bench) -> anyhow::Result<Timing>);

/// Every benchmark, in the order the report lists them.
const BENCHMARKS: &[Benchmark] = &[
    ("eigen", eigen),
    ("lscf", |b| lscf_benchmark(b.runs)),
    ("ssi-cov", |b| ssi_benchmark(b.runs)),
    ("ssi-cov-estimator", |b| ssi_estimator_benchmark(b.runs)),
    ("read-mcap", read_mcap),
    ("frf", frf),
    ("fig11", |b| fig11(b, "fig11")),
    ("fig11-trbdf2", |b| fig11(b, "fig11-trbdf2")),
    ("fig11-dopri5", |b| fig11(b, "fig11-dopri5")),
    ("fig11-full", fig11_full),
    ("quake", |b| quake(b, "quake")),
    ("quake-trbdf2", |b| quake(b, "quake-trbdf2")),
    ("quake-ode23tb", |b| quake(b, "quake-ode23tb")),
    ("table2", table2_runs),
    ("propagate", propagate),
    ("reproduce", reproduce),
];

/// Runs the benchmarks asked for, prints each, and records them all with
/// `--record`.
pub fn run(opts: &Options) -> anyhow::Result<()> {
    let want = |name: &str| opts.only.is_none_or(|o| o.split(',').any(|x| x == name));
    let runs = opts.runs.max(1);
    let bench = Bench { inputs: crate::data_source::load()?, runs, few: runs.min(3) };
    println!("benchmark (median and best of up to {runs} runs, dev profile)");
    let mut timings = Vec::new();
    for (name, f) in BENCHMARKS {
        if !want(name) {
            continue;
        }
        let t = f(&bench)?;
        println!(
            "  {:<14} {:>10.3} ms (best {:.3}; {} runs)  {}  [{}]",
            t.name, t.median_ms, t.best_ms, t.runs, t.what, t.detail
        );
        if let Some(p) = &t.peer {
            println!("  {:<14} {:>10.3} ms  {}: {:.1} x ours", "", p.median_ms, p.tool, p.median_ms / t.median_ms);
        }
        timings.push(t);
    }
    if opts.record {
        anyhow::ensure!(opts.only.is_none(), "--record writes every benchmark; drop --only");
        let perf = Performance {
            machine: machine(),
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            rustc: rustc_version(),
            profile: "dev (opt-level 3, no debug assertions, overflow checks on: the profile tests and xtask share)"
                .into(),
            code_version: provenance::code_version()?,
            timings,
        };
        let p = paths::data(PERFORMANCE_FILE);
        output::write_atomic(&p, (serde_json::to_string_pretty(&perf)? + "\n").as_bytes())?;
        println!("wrote {} (rerun `cargo xtask reproduce` to show it in the report)", paths::shown(&p));
    }
    Ok(())
}

/// A timing of `runs` runs.
fn timing(name: &str, what: String, runs: usize, (median_ms, best_ms): (f64, f64), detail: String) -> Timing {
    Timing { name: name.into(), what, runs, median_ms, best_ms, detail, target_ms: None, peer: None, cpu_ms: None }
}

fn threads() -> String {
    format!("{} threads", std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// Assembly and eigen-analysis of the fixed-base frame.
fn eigen(b: &Bench) -> anyhow::Result<Timing> {
    let bf = b.inputs.building();
    let spec = model::from_files::frame_spec(bf, &bf.readings)?;
    let dofs = spec.assemble(frame::BaseCondition::Fixed)?.dofs.len();
    let m = median_ms(b.runs, || {
        let asm = spec.assemble(frame::BaseCondition::Fixed)?;
        let modes = frame::solve(&asm)?;
        std::hint::black_box(frame::lateral_modes(&asm, &modes, spec.storeys()));
        Ok(())
    })?;
    Ok(timing("eigen", "assembly and eigen-analysis of the fixed-base frame".into(), b.runs, m, format!("{dofs} DOFs")))
}

/// Decoding the impact recording.
fn read_mcap(b: &Bench) -> anyhow::Result<Timing> {
    let bytes = paths::read_data_bytes("lab/impact.mcap")?;
    let mut samples = 0;
    let m = median_ms(b.runs, || {
        let rec = recording::Recording::from_mcap(&bytes, "data/lab/impact.mcap")?;
        samples = rec.len() * rec.channels.len();
        Ok(())
    })?;
    let what = "decoding the impact recording (zstd chunks, JSON blocks, checks)".into();
    Ok(timing("read-mcap", what, b.runs, m, format!("{:.1} MB, {samples} samples", bytes.len() as f64 / 1e6)))
}

/// H1/H2/coherence of one channel of the impact recording.
fn frf(b: &Bench) -> anyhow::Result<Timing> {
    let rec = b.inputs.recording("impact.mcap")?;
    let origin = "data/lab/impact.mcap";
    let force = rec.channel_in("hammer_force", "N", origin)?.samples.clone();
    let resp = rec.channel_in("floor4_accel", "m/s^2", origin)?.samples.clone();
    let fs = rec.meta.sample_rate_hz;
    let record = identification::forced_series::ForcedSeries {
        origin: origin.into(),
        sample_rate_hz: fs,
        force,
        force_name: "hammer_force".into(),
        responses: vec![resp],
        response_names: vec!["floor4_accel".into()],
        kind: identification::FrfKind::Accelerance,
    };
    let settings = identification::spectra::WelchSettings {
        segment: Some(4096),
        overlap: identification::decay::PAPER_FRF_OVERLAP,
        detrend: identification::spectra::Detrend::None,
    };
    let mut averages = 0;
    let m = median_ms(b.runs, || {
        averages = identification::spectra::welch_frfs(std::slice::from_ref(&record), &settings)?.averages;
        Ok(())
    })?;
    let force = &record.force;
    let what = format!("H1/H2/coherence of one channel of the {:.0} s impact recording", force.len() as f64 / fs);
    let detail = format!("{} samples, segment 4096, 65 % overlap, {averages} averages", force.len());
    Ok(timing("frf", what, b.runs, m, detail))
}

/// The Fig. 11 problem in `disc`: the structure, its released state, the
/// output times, s, and the duration, s.
fn fig11_problem(
    inputs: &pipeline::Inputs,
    disc: Discretisation,
) -> anyhow::Result<(dynamics::Structure, dynamics::InitialState, Vec<f64>, f64)> {
    let bf = inputs.bearing();
    let s = inputs.isolated_structure(&bf.readings, disc)?;
    let u0 = bf.si.isolated.u0_m;
    let init = model::released(&s, u0, bf.readings.pull);
    let t_end = bf.si.isolated.fv_duration_s;
    let t = sample_times(t_end, bf.si.solver.output_interval_s);
    Ok((s, init, t, t_end))
}

/// Fig. 11 on the level model, exact (`fig11`), with TR-BDF2 or with
/// Dormand-Prince: the response without the energy integrals, the job
/// SciPy's BDF does in tests/scipy/fig11_bdf.py (its target is a thousandth
/// of SciPy's recorded time).
fn fig11(b: &Bench, name: &str) -> anyhow::Result<Timing> {
    let (s, init, t, t_end) = fig11_problem(&b.inputs, Discretisation::Levels)?;
    let tol = b.inputs.bearing_tolerances();
    let (method, what, target) = match name {
        "fig11" => (
            Method::Exact,
            "Fig. 11 free vibration on bearings, exact (event-driven)".to_string(),
            scipy_ms()?.map(|ms| ms / 1000.0),
        ),
        "fig11-trbdf2" => {
            (Method::TrBdf2(tol), format!("the same with TR-BDF2, rtol {:.0e}, atol {:.0e}", tol.rtol, tol.atol), None)
        }
        _ => (
            Method::Dopri5(tol),
            format!("the same with Dormand-Prince 5(4) (explicit), rtol {:.0e}, atol {:.0e}", tol.rtol, tol.atol),
            None,
        ),
    };
    let mut st = dynamics::SolverStats::default();
    let m = median_ms(b.runs, || {
        st = dynamics::simulate_without_energy(&s, &GroundMotion::None, &init, &t, method)?.stats;
        Ok(())
    })?;
    let what =
        format!("{what}, {t_end} s, level model, the response (u, u', y and the outputs) without the energy integrals");
    Ok(Timing { target_ms: target, ..timing(name, what, b.runs, m, st.to_string()) })
}

/// SciPy's BDF on Fig. 11 at the bearing file's tolerance, ms, as
/// data/scipy.json records it (None when it is not recorded).
fn scipy_ms() -> anyhow::Result<Option<f64>> {
    let Ok(text) = std::fs::read_to_string(paths::data("scipy.json")) else { return Ok(None) };
    let v: serde_json::Value = serde_json::from_str(&text).context("data/scipy.json")?;
    Ok(v["scipy_bdf"][0]["seconds"].as_f64().map(|s| s * 1e3))
}

/// Fig. 11 on every FE DOF (stiff), TR-BDF2.
fn fig11_full(b: &Bench) -> anyhow::Result<Timing> {
    let (full, init, t, _) = fig11_problem(&b.inputs, Discretisation::Full)?;
    let tol = b.inputs.bearing_tolerances();
    let mut st = dynamics::SolverStats::default();
    let m = median_ms(b.few, || {
        st = simulate(&full, &GroundMotion::None, &init, &t, Method::TrBdf2(tol), dynamics::Progress::NONE)?.stats;
        Ok(())
    })?;
    let what = format!("Fig. 11 on all {} FE DOFs (stiff), TR-BDF2", full.mass.nrows());
    Ok(timing("fig11-full", what, b.few, m, st.to_string()))
}

/// One isolated earthquake run of Table 2, exact (`quake`) or with
/// TR-BDF2 at the study's tolerances.
fn quake(b: &Bench, bench: &str) -> anyhow::Result<Timing> {
    let tol = b.inputs.study_tolerances();
    let method = match bench {
        "quake" => Method::Exact,
        "quake-ode23tb" => Method::Ode23tb(dynamics::Ode23tbOptions::default()),
        _ => Method::TrBdf2(tol),
    };
    let mut name = String::new();
    let mut st = dynamics::SolverStats::default();
    let m = median_ms(b.runs, || {
        (name, st) = one_isolated_run(&b.inputs, method)?;
        Ok(())
    })?;
    let what = format!("one isolated earthquake run ({name}), solved {method}");
    Ok(timing(bench, what, b.runs, m, st.to_string()))
}

/// The runs behind Table 2 under the chosen readings only (6 fixed-base and
/// 18 isolated, `study::paper_study::compute_for`), for the benchmark; returns
/// the number of runs.
fn chosen_runs(inputs: &pipeline::Inputs) -> anyhow::Result<usize> {
    let designs: Vec<BearingParams> = inputs.design_bearings()?.into_iter().map(|d| d.2).collect();
    let chosen = &inputs.study().readings;
    let res =
        study::paper_study::compute_for(inputs.model(), &designs, inputs.records(), chosen, inputs.study_method())?;
    Ok(res.fixed.len() + res.isolated.iter().flatten().map(Vec::len).sum::<usize>())
}

/// The first record's first earthquake on the first design's bearings, as
/// Table 2 runs it: for the "one isolated earthquake run" benchmark.
fn one_isolated_run(inputs: &pipeline::Inputs, method: Method) -> anyhow::Result<(String, dynamics::SolverStats)> {
    let chosen = &inputs.study().readings;
    let (_, design, b) = inputs
        .design_bearings()?
        .into_iter()
        .next()
        .ok_or_else(|| anyhow::anyhow!("{} names no design", inputs.shown("study.toml")))?;
    let s = inputs.model().on_bearings(b, chosen.damping, Discretisation::Levels)?;
    let rec = inputs
        .study()
        .record
        .first()
        .ok_or_else(|| anyhow::anyhow!("{} names no record", inputs.shown("study.toml")))?;
    let r = &inputs.records()[0][chosen.components[0] - 1];
    let p = study::isolated_peaks(&s, r.dt_s, &r.accel_m_s2, method)?;
    let name = format!("earthquake {} ({}), {design}, {} samples", rec.earthquakes[0], rec.name, r.accel_m_s2.len());
    Ok((name, p.stats.unwrap_or_default()))
}

/// The whole Table 2 under the chosen readings.
fn table2_runs(b: &Bench) -> anyhow::Result<Timing> {
    let mut n = 0;
    let m = median_ms(b.few, || {
        n = chosen_runs(&b.inputs)?;
        Ok(())
    })?;
    let what = format!(
        "the whole Table 2: {n} runs (fixed base by first-order hold, isolated solved {}), rayon",
        b.inputs.study_method()
    );
    Ok(Timing { target_ms: Some(1000.0), ..timing("table2", what, b.few, m, threads()) })
}

/// 256 samples of all the uncertain inputs, each the fixed-base model and
/// the whole Table 2: the target set for the exact solver is 8 s. One run:
/// it is long enough that its noise is small against its length.
fn propagate(b: &Bench) -> anyhow::Result<Timing> {
    let file = pipeline::UNCERTAINTY_FILE;
    let text = paths::read_data(file)?;
    let origin = paths::shown(&paths::data(file));
    let prop = b.inputs.propagation((&origin, &text));
    let samples = 256;
    let m = median_ms(1, || {
        prop.run(uncertainty::Set::All, Some(samples), uncertainty::Shard::WHOLE, dynamics::Progress::NONE)?;
        Ok(())
    })?;
    let what = format!(
        "uncertainty propagation: {samples} samples of all the inputs of data/uncertainty.toml, each rebuilding the frame and running the whole Table 2 ({} runs in all), rayon",
        samples * 24
    );
    Ok(Timing { target_ms: Some(8_000.0), ..timing("propagate", what, 1, m, threads()) })
}

/// A full `cargo xtask reproduce --force` from a warm build, into a
/// scratch directory so that the committed outputs are untouched.
fn reproduce(b: &Bench) -> anyhow::Result<Timing> {
    let exe = std::env::current_exe()?;
    let scratch = std::env::temp_dir().join(format!("roller-bench-{}", std::process::id()));
    let mut cpu_ms = Vec::new();
    let m = median_ms(b.few, || {
        let before = children_cpu_ms()?;
        let o = std::process::Command::new(&exe)
            .args(["reproduce", "--quiet", "--force", "--out"])
            .arg(scratch.join("out"))
            .arg("--cache")
            .arg(scratch.join("cache"))
            .output()?;
        anyhow::ensure!(
            o.status.success(),
            "`cargo xtask reproduce --force` failed:\n{}",
            String::from_utf8_lossy(&o.stderr)
        );
        cpu_ms.push(children_cpu_ms()? - before);
        Ok(())
    })?;
    let _ = std::fs::remove_dir_all(&scratch);
    let what = "a full `cargo xtask reproduce --force` (every stage recomputed, figures and report rendered) from a warm build".into();
    cpu_ms.sort_by(f64::total_cmp);
    let cpu = cpu_ms.get(cpu_ms.len() / 2).copied();
    // The target of a reviewer's first run after the build, since Table 2
    // scores the paper's integrator (ode23tb emulated) as a reading: 20 s
    // (it was 15 s with the exact solver alone).
    Ok(Timing {
        target_ms: Some(20_000.0),
        cpu_ms: cpu,
        ..timing("reproduce", what, b.few, m, format!("{} stages, side by side", pipeline::ALL.len()))
    })
}

/// CPU time (user and system) of this process's waited-for children so far,
/// ms: fields 16 and 17 of /proc/self/stat, in clock ticks of 1/100 s
/// (Linux's USER_HZ).
fn children_cpu_ms() -> anyhow::Result<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat")?;
    // The fields after the command's name, which is in parentheses and may hold spaces.
    let rest =
        stat.rsplit_once(')').map(|(_, r)| r).ok_or_else(|| anyhow::anyhow!("/proc/self/stat: no command name"))?;
    let f: Vec<&str> = rest.split_whitespace().collect();
    // rest starts at field 3 (the state): cutime is field 16, cstime field 17.
    let ticks = |i: usize| -> anyhow::Result<f64> {
        Ok(f.get(i - 3).ok_or_else(|| anyhow::anyhow!("/proc/self/stat: no field {i}"))?.parse::<f64>()?)
    };
    Ok((ticks(16)? + ticks(17)?) * 10.0)
}

/// Nine FRFs of 51,200 lines (0.02 Hz to 1024 Hz), a roving-hammer test
/// of a known six-mode system with 0.5 % seeded noise, identified with the
/// defaults (orders up to 120, stabilisation, LSFD): the target is
/// under 1 s. sdypy-EMA is timed on the same FRFs where it is installed
/// (tests/sdypy/bench.py: its LSCF to the same top order and its LSFD).
fn lscf_benchmark(runs: usize) -> anyhow::Result<Timing> {
    let modes = [(48.3, 0.008), (131.5, 0.006), (257.0, 0.005), (425.2, 0.004), (634.8, 0.004), (887.1, 0.003)];
    let sys = identification::known_systems::KnownSystem::beam_like(&modes, 9);
    let freq: Vec<f64> = (1..=51_200).map(|k| k as f64 * 0.02).collect();
    let mut set = sys.frf_set(&freq, identification::FrfKind::Accelerance);
    let mut noise = identification::known_systems::Noise::new(7);
    for v in set.h.iter_mut().flatten().flatten() {
        let scale = 0.005 * v.norm();
        *v += identification::C64::new(scale * noise.normal(), scale * noise.normal());
    }
    let mut stats = None;
    let mut found = 0;
    let few = runs.min(5);
    let (m, best) = median_ms(few, || {
        let model = identification::modes_from_frfs(&set, &identification::ModalOptions::default())?;
        found = model.modes.len();
        stats = Some(model.stats);
        Ok(())
    })?;
    let st = stats.expect("ran at least once");
    let peer = sdypy_time(&set, st.max_order)?;
    Ok(Timing {
        cpu_ms: None,
        name: "lscf".into(),
        what:
            "identification of 9 FRFs x 51,200 lines (a known 6-mode system, 0.5 % noise): pLSCF, stabilisation, LSFD"
                .into(),
        runs: few,
        median_ms: m,
        best_ms: best,
        detail: format!(
            "{} orders to {}, {} poles, {} stable, {found} of {} modes found, synthesis error {:.2} %",
            st.orders,
            st.max_order,
            st.poles,
            st.stable_poles,
            modes.len(),
            100.0 * st.synthesis_error
        ),
        target_ms: Some(1000.0),
        peer,
    })
}

/// Output-only identification of 6 channels x 61,440 samples (a known
/// six-mode system under white noise, `identification::known_systems::ambient`) by
/// covariance-driven SSI over orders to 100, with its stabilisation and
/// synthesis: issue 24's target is under 1 s. pyOMA2 is timed on the same
/// data where it is installed (tests/pyoma/bench.py: its SSIcov run with
/// the same block rows and orders).
fn ssi_benchmark(runs: usize) -> anyhow::Result<Timing> {
    let (rec, modes) = ssi_bench_record();
    let fs = rec.meta.sample_rate_hz;
    let loaded = vec![("bench".to_string(), identify_workflow::Loaded::Series(recording::LabSeries::of(rec.clone())))];
    let options = identify_workflow::Options {
        output_only: true,
        max_order: Some(100),
        band_hz: Some((0.0, 0.4 * fs)),
        ..identify_workflow::Options::default()
    };
    let mut found = Vec::new();
    let mut summary = String::new();
    let few = runs.min(5);
    let (m, best) = median_ms(few, || {
        let a = identify_workflow::identify(loaded.clone(), &options)?;
        found = a.modes.iter().map(|m| format!("{:.3}", m.frequency_hz)).collect();
        summary = a.estimator_summary();
        Ok(())
    })?;
    let peer = pyoma_time(&rec, 100)?;
    Ok(Timing {
        cpu_ms: None,
        name: "ssi-cov".into(),
        what: "output-only identification of 6 channels x 61,440 samples (a known 6-mode system under white noise): SSI-cov, orders to 100, stabilisation, synthesis".into(),
        runs: few,
        median_ms: m,
        best_ms: best,
        detail: format!(
            "{summary}; {} of {} modes found ({} Hz)",
            found.len(),
            modes.len(),
            found.join(", ")
        ),
        target_ms: Some(1000.0),
        peer,
    })
}

/// The SSI-cov benchmarks' record: a known six-mode system under white
/// noise, 6 channels x 61,440 samples at 50 Hz, and its modes.
fn ssi_bench_record() -> (recording::Recording, [(f64, f64); 6]) {
    let modes = [(1.2, 0.01), (3.5, 0.012), (5.7, 0.015), (7.6, 0.01), (9.2, 0.02), (10.3, 0.01)];
    let shapes: Vec<Vec<f64>> = (0..6)
        .map(|c| (0..6).map(|r| ((c + 1) as f64 * (2 * r + 1) as f64 * std::f64::consts::PI / 13.0).sin()).collect())
        .collect();
    let fs = 50.0;
    let y = identification::known_systems::ambient(&modes, &shapes, fs, 61_440, 17);
    let rec = recording::Recording {
        meta: recording::TestMeta {
            kind: "ambient".into(),
            setup: "bench".into(),
            sample_rate_hz: fs,
            emulated: false,
            generator: None,
            seed: Some(17),
        },
        channels: y
            .iter()
            .enumerate()
            .map(|(c, v)| recording::Channel {
                name: format!("a{}", c + 1),
                location: String::new(),
                direction: "x".into(),
                unit: "m/s^2".into(),
                calibration: 0.0,
                samples: v.clone(),
            })
            .collect(),
    };
    (rec, modes)
}

/// The estimator alone on the SSI-cov benchmark's record, the job pyOMA2's
/// SSIcov run does (its Hankel matrix of 18 block rows, the realisation
/// and poles at every order to 100, their stability labels), in memory as
/// pyOMA2's is: what the ratio of the two tools' estimators is, without our
/// command's file reading, band choice, selection, synthesis, uncertainty
/// and FDD that pyOMA2's run does not do.
fn ssi_estimator_benchmark(runs: usize) -> anyhow::Result<Timing> {
    let (rec, _) = ssi_bench_record();
    let fs = rec.meta.sample_rate_hz;
    let y: Vec<Vec<f64>> = rec.channels.iter().map(|c| c.samples.clone()).collect();
    let refs: Vec<usize> = (0..y.len()).collect();
    let block_rows = 100usize.div_ceil(y.len()) + 1;
    let orders: Vec<usize> = (1..=50).map(|k| 2 * k).collect();
    let mut points = 0;
    let few = runs.min(5);
    let (m, best) = median_ms(few, || {
        let h = identification::realisation::covariance_hankel(&y, &refs, block_rows)?;
        let r = identification::realisation::realise(&h, 1.0 / fs, &orders, (0.0, 0.5 * fs))?;
        let d = identification::stabilise(r.orders, identification::Criteria::default());
        points = d.points.len();
        Ok(())
    })?;
    let peer = pyoma_time(&rec, 100)?;
    Ok(Timing {
        cpu_ms: None,
        name: "ssi-cov-estimator".into(),
        what: "the SSI-cov estimator alone on the same record, the job of pyOMA2's SSIcov run: covariance Hankel matrix (18 block rows), realisation and poles at every order to 100, stability labels; arrays in memory".into(),
        runs: few,
        median_ms: m,
        best_ms: best,
        detail: format!("{points} poles labelled"),
        target_ms: None,
        peer,
    })
}

/// pyOMA2's time on the same series, or None where it is not installed.
fn pyoma_time(rec: &recording::Recording, top_order: usize) -> anyhow::Result<Option<PeerTiming>> {
    let dir = std::env::temp_dir().join(format!("roller-bench-ssi-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let csv = dir.join("ambient.csv");
    std::fs::write(&csv, rec.to_csv())?;
    let out = std::process::Command::new("python3")
        .arg(paths::root().join("tests/pyoma/bench.py"))
        .arg(&csv)
        .arg(top_order.to_string())
        .output();
    let _ = std::fs::remove_dir_all(&dir);
    peer_of(out, "pyOMA2", "tests/pyoma/bench.py")
}

/// A peer's timing from its script's JSON (`tool`, `median_ms`), or None
/// with the reason on the terminal.
fn peer_of(out: std::io::Result<std::process::Output>, peer: &str, script: &str) -> anyhow::Result<Option<PeerTiming>> {
    match out {
        Ok(o) if o.status.success() => {
            let v: serde_json::Value = serde_json::from_slice(&o.stdout)?;
            let tool = v["tool"].as_str().unwrap_or(peer).to_string();
            let median_ms = v["median_ms"].as_f64().ok_or_else(|| anyhow::anyhow!("{script} printed no median_ms"))?;
            Ok(Some(PeerTiming { tool, median_ms }))
        }
        Ok(o) => {
            eprintln!(
                "{peer} not timed: {}",
                String::from_utf8_lossy(&o.stderr).lines().last().unwrap_or("its script failed")
            );
            Ok(None)
        }
        Err(e) => {
            eprintln!("{peer} not timed: python3: {e}");
            Ok(None)
        }
    }
}

/// sdypy-EMA's time on the same FRFs, or None where Python or sdypy-EMA is
/// not installed (said on the terminal, so a missing peer is never silent).
fn sdypy_time(set: &identification::FrfSet, top_order: usize) -> anyhow::Result<Option<PeerTiming>> {
    let dir = std::env::temp_dir().join(format!("roller-bench-lscf-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let csv = dir.join("frf.csv");
    std::fs::write(&csv, identify_workflow::frf_export(set).to_csv())?;
    let out = std::process::Command::new("python3")
        .arg(paths::root().join("tests/sdypy/bench.py"))
        .arg(&csv)
        .arg(top_order.to_string())
        .output();
    let _ = std::fs::remove_dir_all(&dir);
    peer_of(out, "sdypy-EMA", "tests/sdypy/bench.py")
}

/// The CPU model, from /proc/cpuinfo where there is one.
fn machine() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string())
}

fn rustc_version() -> String {
    std::process::Command::new("rustc")
        .arg("--version")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|| "unknown".into())
}
