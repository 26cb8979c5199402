//! A multi-setup output-only test of known modes: a 6-storey shear building
//! measured in two set-ups that share two reference floors and rove over
//! the others, under independent ambient excitation (so each set-up's
//! shapes come out at their own scale and phase). Identified set-up by
//! set-up (SSI-cov) and merged: every floor's shape against the true one.

use std::path::Path;

use identification::Analysis;
use identification::multi_setup::merge;
use identify_workflow::{Options, identify, load_bytes};
use nalgebra::{DMatrix, SymmetricEigen};

const FLOORS: usize = 6;

/// The first three modes of a uniform shear building (k / m = 4000 s^-2):
/// frequencies (Hz), damping ratios and shapes (floor, mode).
fn building() -> (Vec<(f64, f64)>, DMatrix<f64>) {
    let k = 4000.0;
    let kk: DMatrix<f64> = DMatrix::from_fn(FLOORS, FLOORS, |i, j| {
        if i == j {
            if i == FLOORS - 1 { k } else { 2.0 * k }
        } else if i.abs_diff(j) == 1 {
            -k
        } else {
            0.0
        }
    });
    let e = SymmetricEigen::new(kk);
    let mut order: Vec<usize> = (0..FLOORS).collect();
    order.sort_by(|a, b| e.eigenvalues[*a].total_cmp(&e.eigenvalues[*b]));
    let modes = order[..3].iter().map(|r| (e.eigenvalues[*r].sqrt() / (2.0 * std::f64::consts::PI), 0.01)).collect();
    let shapes = DMatrix::from_fn(FLOORS, 3, |i, r| e.eigenvectors[(i, order[r])]);
    (modes, shapes)
}

/// A set-up's CSV: the references (floors 4 and 6, as `ref4`, `ref6`) and
/// two roving floors (as `a`, `b`: the same names in every set-up).
fn setup(modes: &[(f64, f64)], shapes: &DMatrix<f64>, roving: [usize; 2], seed: u64) -> String {
    let floors = [3, 5, roving[0], roving[1]];
    let rows: Vec<Vec<f64>> = floors.iter().map(|f| shapes.row(*f).iter().copied().collect()).collect();
    let fs = 50.0;
    let y = identification::known_systems::ambient(modes, &rows, fs, 60_000, seed);
    let mut s = String::from("time_s,ref4 [m/s^2],ref6 [m/s^2],a [m/s^2],b [m/s^2]\n");
    for (k, ((r4, r6), (a, b))) in y[0].iter().zip(&y[1]).zip(y[2].iter().zip(&y[3])).enumerate() {
        s.push_str(&format!("{:.4},{r4:.9e},{r6:.9e},{a:.9e},{b:.9e}\n", k as f64 / fs));
    }
    s
}

fn analyse(name: &str, text: &str) -> Analysis {
    let loaded = load_bytes(text.as_bytes(), Path::new(name), &Options::default()).unwrap();
    let options = Options { output_only: true, ..Options::default() };
    identify(vec![(name.to_string(), loaded)], &options).unwrap()
}

#[test]
fn two_setups_merge_into_the_whole_buildings_modes() {
    let (modes, shapes) = building();
    let a = analyse("setup1.csv", &setup(&modes, &shapes, [0, 1], 3));
    let b = analyse("setup2.csv", &setup(&modes, &shapes, [2, 4], 11));
    let refs = vec!["ref4".to_string(), "ref6".to_string()];
    let m = merge(&[("setup1".into(), a.modes.clone()), ("setup2".into(), b.modes.clone())], &refs).unwrap();
    assert_eq!(m.modes.len(), 3, "{m:#?}");
    // Each floor's merged channel, by name.
    let floor_of = [("setup1:a", 0), ("setup1:b", 1), ("setup2:a", 2), ("ref4", 3), ("setup2:b", 4), ("ref6", 5)];
    // The renamed roving channels: one line per set-up, naming both.
    let renamed: Vec<&String> = m.warnings.iter().filter(|w| w.contains("in the merged shapes")).collect();
    assert_eq!(renamed.len(), 2, "{:?}", m.warnings);
    assert!(renamed[0].starts_with("setup1: 2 channel(s)") && renamed[0].contains("`a` as `setup1:a`"), "{renamed:?}");
    for (r, (f, _)) in modes.iter().enumerate() {
        let got = &m.modes[r];
        // SSI-cov on 1,200 s: frequency within 1 % (the single-setup test's
        // tolerance), both set-ups found it, their references agree.
        assert!((got.frequency_hz / f - 1.0).abs() < 0.01, "{got:?} against {f}");
        assert_eq!(got.setups, (2, 2));
        assert!(got.reference_mac > 0.99, "{got:?}");
        // The merged shape against the truth over all six floors: MAC 0.99,
        // as the single-setup test asks of one set-up's floors.
        let mut ours = vec![0.0; FLOORS];
        for (name, floor) in floor_of {
            let (_, re, _) = got.shape.iter().find(|(c, ..)| c == name).unwrap_or_else(|| panic!("{name} in {got:?}"));
            ours[floor] = *re;
        }
        let truth: Vec<f64> = shapes.column(r).iter().copied().collect();
        let dot: f64 = ours.iter().zip(&truth).map(|(x, y)| x * y).sum();
        let mac = dot * dot / (ours.iter().map(|x| x * x).sum::<f64>() * truth.iter().map(|x| x * x).sum::<f64>());
        assert!(mac > 0.99, "mode {}: MAC {mac} of {ours:?} against {truth:?}", r + 1);
    }
}

#[test]
fn a_setup_without_the_references_is_refused() {
    let (modes, shapes) = building();
    let a = analyse("setup1.csv", &setup(&modes, &shapes, [0, 1], 3));
    let refs = vec!["ref4".to_string(), "top".to_string()];
    let e = merge(&[("setup1".into(), a.modes.clone()), ("setup2".into(), a.modes.clone())], &refs).unwrap_err();
    assert!(e.to_string().contains("no reference channel `top`"), "{e}");
    let e = merge(&[("setup1".into(), a.modes)], &refs).unwrap_err();
    assert!(e.to_string().contains("at least two"), "{e}");
}

/// References as users write them: a class, a comma list, an alternative
/// and spaces after commas all pick the same two channels; a pattern that
/// picks none is named with the set-up and the channels it could match.
#[test]
fn references_are_written_as_users_write_them() {
    let (modes, shapes) = building();
    let file = |name: &str, roving: [usize; 2], seed: u64| {
        let text = setup(&modes, &shapes, roving, seed);
        (name.to_string(), load_bytes(text.as_bytes(), Path::new(name), &Options::default()).unwrap())
    };
    let (one, two) = (file("setup1.csv", [0, 1], 3), file("setup2.csv", [2, 4], 11));
    let setups = || vec![("setup1".to_string(), vec![one.clone()]), ("setup2".to_string(), vec![two.clone()])];
    let o = Options { output_only: true, ..Options::default() };
    for pattern in ["ref[46]", "ref4,ref6", "ref{4,6}", "ref4, ref6"] {
        let (_, m) = identify_workflow::multi_setup_run::identify_setups(setups(), &o, pattern).unwrap();
        assert_eq!(m.references, ["ref4", "ref6"], "{pattern}");
    }
    let e = identify_workflow::multi_setup_run::identify_setups(setups(), &o, "floor*").unwrap_err().to_string();
    assert!(e.contains("`floor*`") && e.contains("set-up setup1") && e.contains("ref4, ref6, a, b"), "{e}");
    let e = identify_workflow::multi_setup_run::identify_setups(setups(), &o, "ref[4").unwrap_err().to_string();
    assert!(e.contains("no glob"), "{e}");
}
