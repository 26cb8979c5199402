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

use dynamics::building::Discretisation;
use dynamics::{GroundMotion, Method, simulate};
use params::bearing::si;

use crate::{output, paths, provenance};
use pipeline::stages::{bearing::tolerances, common::sample_times, identify, isolated, table2};

pub use pipeline::stages::performance::{PERFORMANCE_FILE, PeerTiming, Performance, Timing};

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

pub struct Options<'a> {
    pub runs: usize,
    pub only: Option<&'a str>,
    pub record: bool,
}

pub fn run(opts: &Options) -> anyhow::Result<()> {
    let want = |name: &str| opts.only.is_none_or(|o| o.split(',').any(|x| x == name));
    let inputs = crate::inputs::load()?;
    let runs = opts.runs.max(1);
    let few = runs.min(3);
    println!("benchmark (median and best of up to {runs} runs, dev profile)");
    let mut timings = Vec::new();
    let mut push = |t: Timing| {
        println!(
            "  {:<14} {:>10.3} ms (best {:.3}; {} runs)  {}  [{}]",
            t.name, t.median_ms, t.best_ms, t.runs, t.what, t.detail
        );
        if let Some(p) = &t.peer {
            println!("  {:<14} {:>10.3} ms  {}: {:.1} x ours", "", p.median_ms, p.tool, p.median_ms / t.median_ms);
        }
        timings.push(t);
    };

    let b = &inputs.building();
    let spec = b.frame_spec(&b.readings)?;
    if want("eigen") {
        let dofs = spec.assemble(frame::BaseCondition::Fixed)?.dofs.len();
        let (m, best) = median_ms(runs, || {
            let asm = spec.assemble(frame::BaseCondition::Fixed)?;
            let modes = frame::solve(&asm)?;
            std::hint::black_box(frame::lateral_modes(&asm, &modes, spec.storeys()));
            Ok(())
        })?;
        push(Timing {
            name: "eigen".into(),
            what: "assembly and eigen-analysis of the fixed-base frame".into(),
            runs,
            median_ms: m,
            best_ms: best,
            detail: format!("{dofs} DOFs"),
            target_ms: None,
            peer: None,
        });
    }

    if want("lscf") {
        push(lscf_benchmark(runs)?);
    }

    if want("read-mcap") {
        let path = crate::paths::root().join("data/lab/impact.mcap");
        let bytes = std::fs::read(&path)?;
        let mut samples = 0;
        let (m, best) = median_ms(runs, || {
            let rec = recording::Recording::from_mcap(&bytes, "data/lab/impact.mcap")?;
            samples = rec.len() * rec.channels.len();
            Ok(())
        })?;
        push(Timing {
            name: "read-mcap".into(),
            what: "decoding the impact recording (zstd chunks, JSON blocks, checks)".into(),
            runs,
            median_ms: m,
            best_ms: best,
            detail: format!("{:.1} MB, {samples} samples", bytes.len() as f64 / 1e6),
            target_ms: None,
            peer: None,
        });
    }

    if want("frf") {
        let rec = inputs.recording("impact.mcap")?;
        let force = &rec.channel_in("hammer_force", "N", "data/lab/impact.mcap")?.samples;
        let resp = &rec.channel_in("floor4_accel", "m/s^2", "data/lab/impact.mcap")?.samples;
        let fs = rec.meta.sample_rate_hz;
        let wopts = signal::WelchOptions { segment: 4096, overlap: identify::FRF_OVERLAP };
        let mut averages = 0;
        let (m, best) = median_ms(runs, || {
            averages = signal::welch_frf(force, resp, fs, &wopts)?.averages;
            Ok(())
        })?;
        push(Timing {
            name: "frf".into(),
            what: format!("H1/H2/coherence of one channel of the {:.0} s impact recording", force.len() as f64 / fs),
            runs,
            median_ms: m,
            best_ms: best,
            detail: format!("{} samples, segment 4096, 65 % overlap, {averages} averages", force.len()),
            target_ms: None,
            peer: None,
        });
    }

    let s = isolated::isolated_structure(&inputs, &inputs.bearing().readings, Discretisation::Levels)?;
    let u0 = si(&inputs.bearing().isolated.u0, "isolated.u0", "m");
    let init = isolated::initial(&s, u0, inputs.bearing().readings.pull);
    let t_end = si(&inputs.bearing().isolated.fv_duration, "isolated.fv_duration", "s");
    let t = sample_times(t_end, si(&inputs.bearing().solver.output_interval, "solver.output_interval", "s"));
    let tol = tolerances(&inputs);
    for (name, method, what, target) in [
        ("fig11", Method::TrBdf2(tol), "Fig. 11 free vibration on bearings, TR-BDF2", Some(10.0)),
        ("fig11-dopri5", Method::Dopri5(tol), "the same with Dormand-Prince 5(4) (explicit)", None),
    ] {
        if !want(name) {
            continue;
        }
        let mut st = dynamics::SolverStats::default();
        let (m, best) = median_ms(runs, || {
            st = simulate(&s, &GroundMotion::None, &init, &t, method)?.stats;
            Ok(())
        })?;
        push(Timing {
            name: name.into(),
            what: format!("{what}, {t_end} s, rtol {:.0e}, atol {:.0e}, level model", tol.rtol, tol.atol),
            runs,
            median_ms: m,
            best_ms: best,
            detail: st.to_string(),
            target_ms: target,
            peer: None,
        });
    }
    if want("fig11-full") {
        let full = isolated::isolated_structure(&inputs, &inputs.bearing().readings, Discretisation::Full)?;
        let init_full = isolated::initial(&full, u0, inputs.bearing().readings.pull);
        let mut st = dynamics::SolverStats::default();
        let (m, best) = median_ms(few, || {
            st = simulate(&full, &GroundMotion::None, &init_full, &t, Method::TrBdf2(tol))?.stats;
            Ok(())
        })?;
        push(Timing {
            name: "fig11-full".into(),
            what: format!("Fig. 11 on all {} FE DOFs (stiff), TR-BDF2", full.mass.nrows()),
            runs: few,
            median_ms: m,
            best_ms: best,
            detail: st.to_string(),
            target_ms: None,
            peer: None,
        });
    }
    if want("quake") {
        let mut name = String::new();
        let mut st_run = dynamics::SolverStats::default();
        let (m, best) = median_ms(few, || {
            (name, st_run) = table2::one_isolated_run(&inputs)?;
            Ok(())
        })?;
        push(Timing {
            name: "quake".into(),
            what: format!("one isolated earthquake run ({name}), TR-BDF2"),
            runs: few,
            median_ms: m,
            best_ms: best,
            detail: st_run.to_string(),
            target_ms: None,
            peer: None,
        });
    }
    if want("table2") {
        let mut n = 0;
        let (m, best) = median_ms(few, || {
            n = table2::chosen_runs(&inputs)?;
            Ok(())
        })?;
        push(Timing {
            name: "table2".into(),
            what: format!("the whole Table 2: {n} runs (fixed base by first-order hold, isolated by TR-BDF2), rayon"),
            runs: few,
            median_ms: m,
            best_ms: best,
            detail: format!("{} threads", std::thread::available_parallelism().map_or(1, |n| n.get())),
            target_ms: Some(1000.0),
            peer: None,
        });
    }
    if want("propagate") {
        // 256 samples of all the uncertain inputs, each the fixed-base
        // model and the whole Table 2: the target is 60 s. One run:
        // it is long enough that its noise is small against its length.
        let text = paths::read_data(pipeline::stages::uncertainty::UNCERTAINTY_FILE)?;
        let origin = paths::shown(&paths::data(pipeline::stages::uncertainty::UNCERTAINTY_FILE));
        let prop = pipeline::stages::uncertainty::propagation(&inputs, (&origin, &text));
        let samples = 256;
        let (m, best) = median_ms(1, || {
            prop.run(uncertainty::Set::All, Some(samples), uncertainty::Shard::WHOLE)?;
            Ok(())
        })?;
        push(Timing {
            name: "propagate".into(),
            what: format!(
                "uncertainty propagation: {samples} samples of all the inputs of data/uncertainty.toml, each rebuilding the frame and running the whole Table 2 ({} runs in all), rayon",
                samples * 24
            ),
            runs: 1,
            median_ms: m,
            best_ms: best,
            detail: format!("{} threads", std::thread::available_parallelism().map_or(1, |n| n.get())),
            target_ms: Some(60_000.0),
            peer: None,
        });
    }
    if want("reproduce") {
        // A full `cargo xtask reproduce --force` from a warm build, into a
        // scratch directory so that the committed outputs are untouched.
        let exe = std::env::current_exe()?;
        let scratch = std::env::temp_dir().join(format!("roller-bench-{}", std::process::id()));
        let (m, best) = median_ms(few, || {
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
            Ok(())
        })?;
        let _ = std::fs::remove_dir_all(&scratch);
        push(Timing { name: "reproduce".into(), what: "a full `cargo xtask reproduce --force` (every stage recomputed, figures and report rendered) from a warm build".into(), runs: few, median_ms: m, best_ms: best, detail: format!("{} stages", pipeline::stages::ALL.len()), target_ms: None, peer: None });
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

/// Nine FRFs of 51,200 lines (0.02 Hz to 1024 Hz), a roving-hammer test
/// of a known six-mode system with 0.5 % seeded noise, identified with the
/// defaults (orders up to 120, stabilisation, LSFD): the target is
/// under 1 s. sdypy-EMA is timed on the same FRFs where it is installed
/// (tests/sdypy/bench.py: its LSCF to the same top order and its LSFD).
fn lscf_benchmark(runs: usize) -> anyhow::Result<Timing> {
    let modes = [(48.3, 0.008), (131.5, 0.006), (257.0, 0.005), (425.2, 0.004), (634.8, 0.004), (887.1, 0.003)];
    let sys = modal::known::KnownSystem::beam_like(&modes, 9);
    let freq: Vec<f64> = (1..=51_200).map(|k| k as f64 * 0.02).collect();
    let mut set = sys.frf_set(&freq, modal::FrfKind::Accelerance);
    let mut noise = modal::known::Noise::new(7);
    for v in set.h.iter_mut().flatten().flatten() {
        let scale = 0.005 * v.norm();
        *v += modal::C64::new(scale * noise.normal(), scale * noise.normal());
    }
    let mut stats = None;
    let mut found = 0;
    let few = runs.min(5);
    let (m, best) = median_ms(few, || {
        let model = modal::identify(&set, &modal::IdentifyOptions::default())?;
        found = model.modes.len();
        stats = Some(model.stats);
        Ok(())
    })?;
    let st = stats.expect("ran at least once");
    let peer = sdypy_time(&set, st.max_order)?;
    Ok(Timing {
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

/// sdypy-EMA's time on the same FRFs, or None where Python or sdypy-EMA is
/// not installed (said on the terminal, so a missing peer is never silent).
fn sdypy_time(set: &modal::FrfSet, top_order: usize) -> anyhow::Result<Option<PeerTiming>> {
    let dir = std::env::temp_dir().join(format!("roller-bench-lscf-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let csv = dir.join("frf.csv");
    std::fs::write(&csv, roller_cli::identify::frf_export(set).to_csv())?;
    let out = std::process::Command::new("python3")
        .arg(paths::root().join("tests/sdypy/bench.py"))
        .arg(&csv)
        .arg(top_order.to_string())
        .output();
    let _ = std::fs::remove_dir_all(&dir);
    match out {
        Ok(o) if o.status.success() => {
            let v: serde_json::Value = serde_json::from_slice(&o.stdout)?;
            let tool = v["tool"].as_str().unwrap_or("sdypy-EMA").to_string();
            let median_ms =
                v["median_ms"].as_f64().ok_or_else(|| anyhow::anyhow!("tests/sdypy/bench.py printed no median_ms"))?;
            Ok(Some(PeerTiming { tool, median_ms }))
        }
        Ok(o) => {
            eprintln!(
                "sdypy-EMA not timed: {}",
                String::from_utf8_lossy(&o.stderr).lines().last().unwrap_or("tests/sdypy/bench.py failed")
            );
            Ok(None)
        }
        Err(e) => {
            eprintln!("sdypy-EMA not timed: python3: {e}");
            Ok(None)
        }
    }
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
