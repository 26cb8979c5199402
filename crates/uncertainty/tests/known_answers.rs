//! Propagation through a model whose output distribution is known in
//! closed form, and the shards of a run merged back into it.

use std::collections::BTreeMap;

use dynamics::Structure;
use uncertainty::{Band, Draw, Shard, Spec, merge, propagate};

const K0_N_M: f64 = 1000.0;
const HALF_WIDTH_N_M: f64 = 200.0;
const MASS_KG: f64 = 2.0;
const A0_M_S2: f64 = 1.5;

fn spec(samples: usize) -> Spec {
    let doc: toml::Table =
        toml::from_str(&format!("[oscillator]\nstiffness = {{ value = {K0_N_M}, unit = \"N/m\" }}")).unwrap();
    let docs: BTreeMap<String, toml::Table> = [("sdof".to_string(), doc)].into();
    let text = format!(
        "[sampling]\nmethod = \"sobol-owen\"\nseed = 3\nsamples = {samples}\nreason = \"test\"\n\
         [[parameter]]\nname = \"k\"\ntarget = \"sdof:oscillator.stiffness\"\ndistribution = \"uniform\"\n\
         unit = \"N/m\"\nhalf_width = {HALF_WIDTH_N_M}\nsource = \"test\""
    );
    Spec::parse(&text, "sdof-uncertainty.toml", &docs).unwrap()
}

/// Peak displacement of an undamped oscillator under a ground acceleration
/// step of A0, by the exact discretisation of the study's fixed-base runs.
fn peak(draws: &[Draw]) -> Result<Vec<(String, f64)>, String> {
    let Draw::Shift(dk) = draws[0] else { return Err("k is continuous".into()) };
    let s = Structure::single_dof(MASS_KG, 0.0, K0_N_M + dk, None);
    let dt = 1e-4;
    let p = study::linear_peaks(&s, dt, &vec![A0_M_S2; 6000]).map_err(|e| e.to_string())?;
    Ok(vec![("u_max".into(), p.floor_displacement_m[0])])
}

#[test]
fn the_band_of_a_step_response_matches_its_closed_form() {
    // u_max = 2 A0 m / k for k uniform on k0 +- w: u_max is decreasing in
    // k, so its p-quantile is 2 A0 m / k_(1-p), k_q = k0 - w + 2 w q.
    let n = 256;
    let run = propagate(&spec(n), n, Shard::WHOLE, "sdof", &peak, dynamics::Progress::NONE).unwrap();
    let band = Band::of(&run.output("u_max", n).unwrap());
    let exact = |p: f64| 2.0 * A0_M_S2 * MASS_KG / (K0_N_M - HALF_WIDTH_N_M + 2.0 * HALF_WIDTH_N_M * (1.0 - p));
    // The Sobol points put one sample in each 1/n of probability, so the
    // empirical quantile is within 1/n of p: a stiffness error of at most
    // 2 w / n, relative to k, with a factor 2 of margin.
    for (got, p) in [(band.p05, 0.05), (band.median, 0.5), (band.p95, 0.95)] {
        let k = 2.0 * A0_M_S2 * MASS_KG / exact(p);
        let tol = exact(p) * 2.0 * (2.0 * HALF_WIDTH_N_M / n as f64) / k;
        assert!((got - exact(p)).abs() < tol, "quantile {p}: {got} against {} (+-{tol})", exact(p));
    }
}

#[test]
fn four_merged_shards_are_the_whole_run() {
    let n = 32;
    let whole = propagate(&spec(n), n, Shard::WHOLE, "sdof", &peak, dynamics::Progress::NONE).unwrap();
    let parts: Vec<_> = (1..=4)
        .rev()
        .map(|k| propagate(&spec(n), n, Shard { index: k, count: 4 }, "sdof", &peak, dynamics::Progress::NONE).unwrap())
        .collect();
    assert_eq!(parts[0].cases.len(), 8);
    let merged = merge(parts.clone()).unwrap();
    assert_eq!(merged, whole);
    // Byte for byte once written.
    assert_eq!(serde_json::to_string(&merged).unwrap(), serde_json::to_string(&whole).unwrap());
    // A shard missing, twice, or of other inputs is an error.
    let e = merge(parts[1..].to_vec()).unwrap_err().to_string();
    assert!(e.contains("missing"), "{e}");
    let e = merge([parts.clone(), vec![parts[2].clone()]].concat()).unwrap_err().to_string();
    assert!(e.contains("twice"), "{e}");
    let other =
        propagate(&spec(n), n, Shard { index: 1, count: 4 }, "other inputs", &peak, dynamics::Progress::NONE).unwrap();
    let e = merge(vec![other, parts[0].clone(), parts[1].clone(), parts[2].clone()]).unwrap_err().to_string();
    assert!(e.contains("other inputs"), "{e}");
    // A shard whose values were edited after it was made (its inputs intact).
    let mut edited = parts.clone();
    edited[2].cases[3].values[0] *= 1.0 + 1e-12;
    let e = merge(edited).unwrap_err().to_string();
    assert!(e.contains("shard 3's results do not match their digest"), "{e}");
}

#[test]
fn the_thread_count_does_not_change_a_run() {
    let n = 16;
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let a = one.install(|| propagate(&spec(n), n, Shard::WHOLE, "sdof", &peak, dynamics::Progress::NONE)).unwrap();
    let b = two.install(|| propagate(&spec(n), n, Shard::WHOLE, "sdof", &peak, dynamics::Progress::NONE)).unwrap();
    assert_eq!(a, b);
    let distinct: std::collections::BTreeSet<u64> = a.cases.iter().map(|c| c.values[0].to_bits()).collect();
    assert_eq!(distinct.len(), n, "every sample differs, so a reordering would show");
}

/// The template with two mistakes: both named at once, each with its line,
/// and nothing else (its parameters of other distributions are no problem).
#[test]
fn layout_mistakes_of_an_uncertainty_file_are_named_at_once() {
    let text = params::template::UNCERTAINTY_TOML.replacen("samples = 16", "samples = \"sixteen\"", 1).replacen(
        "half_width = 0.05",
        "half_widht = 0.05",
        1,
    );
    let e = uncertainty::Spec::parse(&text, "uncertainty.toml", &std::collections::BTreeMap::new()).unwrap_err();
    let uncertainty::UncertaintyError::File(params::ParamError::Layout { problems, .. }) = &e else {
        panic!("not a layout error: {e}")
    };
    assert_eq!(problems.len(), 2, "{e}");
    assert!(problems[0].contains("sampling.samples: invalid type"), "{e}");
    assert!(problems[1].contains("parameter[3].half_widht: unknown field"), "{e}");
}

/// A Sobol run of y = a + 3 b + c, three uniform parameters of equal width,
/// b and c grouped: the indices are known (additive: first = total, a 1/11,
/// {b, c} 10/11), its shards merge into the whole run, and the design's
/// evaluations are base (groups + 2).
#[test]
fn sobol_indices_of_an_additive_model_through_shards() {
    let doc: toml::Table =
        toml::from_str("[m]\na = { value = 10.0, unit = \"m\" }\nb = { value = 10.0, unit = \"m\" }\nc = { value = 10.0, unit = \"m\" }")
            .unwrap();
    let docs: BTreeMap<String, toml::Table> = [("f".to_string(), doc)].into();
    let param = |name: &str, group: &str| {
        format!(
            "[[parameter]]\nname = \"{name}\"\ntarget = \"f:m.{name}\"\ndistribution = \"uniform\"\nunit = \"m\"\nhalf_width = 1.0\n{group}source = \"test\"\n"
        )
    };
    let text = format!(
        "[sampling]\nmethod = \"sobol-owen\"\nseed = 5\nsamples = 8\nreason = \"test\"\n[sobol]\nbase_samples = 512\nreason = \"test\"\n{}{}{}",
        param("a", ""),
        param("b", "group = \"b and c\"\n"),
        param("c", "group = \"b and c\"\n")
    );
    let spec = Spec::parse(&text, "u.toml", &docs).unwrap();
    assert_eq!(spec.groups(), vec![("a".to_string(), vec![0]), ("b and c".to_string(), vec![1, 2])]);
    let design = uncertainty::Saltelli::new(512, &spec.groups(), 3);
    assert_eq!(design.evaluations(), 512 * 4);
    let model = |d: &[Draw]| {
        let x: Vec<f64> = d.iter().map(|d| d.as_f64()).collect();
        Ok(vec![("y".to_string(), x[0] + 3.0 * x[1] + x[2])])
    };
    let none = dynamics::Progress::NONE;
    let whole = uncertainty::propagate_sobol(&spec, &design, Shard::WHOLE, "t", &model, none).unwrap();
    let parts: Vec<_> = (1..=3)
        .map(|k| uncertainty::propagate_sobol(&spec, &design, Shard { index: k, count: 3 }, "t", &model, none).unwrap())
        .collect();
    assert!(parts[0].sobol_indices("y").is_none(), "a shard alone has no indices");
    let merged = merge(parts).unwrap();
    assert_eq!(serde_json::to_string(&merged).unwrap(), serde_json::to_string(&whole).unwrap());
    let idx = merged.sobol_indices("y").unwrap();
    // Variances 1 : 9 : 1 for equal widths.
    for (i, expected) in idx.iter().zip([1.0 / 11.0, 10.0 / 11.0]) {
        assert!(i.first_ci.0 <= expected && expected <= i.first_ci.1, "{i:?} against {expected}");
        assert!(i.total_ci.0 <= expected && expected <= i.total_ci.1, "{i:?} against {expected}");
        assert!((i.total - expected).abs() < 0.05, "{i:?} against {expected}");
    }
    // A bands run is not a Sobol run.
    let bands = propagate(&spec, 8, Shard::WHOLE, "t", &model, dynamics::Progress::NONE).unwrap();
    assert!(bands.sobol_indices("y").is_none() && bands.sobol.is_none());
    assert!(!serde_json::to_string(&bands).unwrap().contains("sobol"), "a bands run's file is unchanged");
}
