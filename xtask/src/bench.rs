//! `cargo xtask bench`: wall-clock timings of the hot paths, median of
//! repeated runs.  Speed is measured here, never asserted in tests; the
//! numbers depend on the machine and are printed, not written into the
//! deterministic report.

use std::time::Instant;

use dynamics::building::Discretisation;
use dynamics::{simulate, GroundMotion, Method};
use params::bearing::si;

use crate::reproduce::Inputs;
use crate::stages::{bearing::tolerances, isolated, sample_times};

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

pub fn run(runs: usize) -> anyhow::Result<()> {
    let inputs = Inputs::load()?;
    let runs = runs.max(1);
    println!("benchmark (median and best of {runs} runs, profile: dev opt-level 3)");

    let b = &inputs.building;
    let spec = b.frame_spec(&b.readings)?;
    let (m, best) = median_ms(runs, || {
        let asm = spec.assemble(frame::BaseCondition::Fixed)?;
        let modes = frame::solve(&asm)?;
        std::hint::black_box(frame::lateral_modes(&asm, &modes, spec.storeys()));
        Ok(())
    })?;
    println!("  eigen-analysis of the fixed-base frame ({} DOFs):  {m:9.3} ms  (best {best:.3})", spec.assemble(frame::BaseCondition::Fixed)?.dofs.len());

    let s = isolated::isolated_structure(&inputs, &inputs.bearing.readings, Discretisation::Levels)?;
    let u0 = si(&inputs.bearing.isolated.u0, "isolated.u0", "m");
    let init = isolated::initial(&s, u0, inputs.bearing.readings.pull);
    let t_end = si(&inputs.bearing.isolated.fv_duration, "isolated.fv_duration", "s");
    let t = sample_times(t_end, si(&inputs.bearing.solver.output_interval, "solver.output_interval", "s"));
    let tol = tolerances(&inputs);
    let mut steps = 0;
    let mut rhs = 0;
    let (m, best) = median_ms(runs, || {
        let r = simulate(&s, &GroundMotion::None, &init, &t, Method::TrBdf2(tol))?;
        steps = r.stats.steps;
        rhs = r.stats.rhs_evaluations;
        Ok(())
    })?;
    println!(
        "  Fig. 11 free vibration, {t_end} s, TR-BDF2 rtol {:.0e} atol {:.0e}: {m:9.3} ms  (best {best:.3}; {steps} steps, {rhs} RHS evaluations)",
        tol.rtol, tol.atol
    );
    let mut dp_steps = 0;
    let (m, best) = median_ms(runs, || {
        let r = simulate(&s, &GroundMotion::None, &init, &t, Method::Dopri5(tol))?;
        dp_steps = r.stats.steps;
        Ok(())
    })?;
    println!("  Fig. 11 free vibration, Dormand-Prince (explicit), same tolerances: {m:9.3} ms  (best {best:.3}; {dp_steps} steps)");
    let full = isolated::isolated_structure(&inputs, &inputs.bearing.readings, Discretisation::Full)?;
    let init_full = isolated::initial(&full, u0, inputs.bearing.readings.pull);
    let (m, best) = median_ms(runs.min(3), || {
        simulate(&full, &GroundMotion::None, &init_full, &t, Method::TrBdf2(tol))?;
        Ok(())
    })?;
    println!("  Fig. 11 on all FE DOFs (stiff), TR-BDF2:                          {m:9.1} ms  (best {best:.1}; Dormand-Prince is held below h = 1.8e-7 s by stability there)");
    let mut n = 0;
    let (m, best) = median_ms(runs.min(3), || {
        n = crate::stages::table2::chosen_runs(&inputs)?;
        Ok(())
    })?;
    println!("  the whole Table 2 ({n} runs, rayon on {} threads):            {m:9.1} ms  (best {best:.1})", rayon_threads());
    Ok(())
}

fn rayon_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
