//! The estimator against systems whose poles and residues are known.
//! Tolerances are set from what each case's data can resolve, stated beside
//! each.

use identification::forced_series::ForcedSeries;
use identification::hits::{ExpWindow, ImpactOptions, impact_frfs};
use identification::known_systems::{KnownSystem, Noise, half_sine_pulse};
use identification::quality::mac;
use identification::{C64, FrfKind, ModalOptions, modes_from_frfs};

fn grid(df: f64, f_max: f64) -> Vec<f64> {
    (1..=(f_max / df).round() as usize).map(|k| k as f64 * df).collect()
}

/// Each known mode is found once, within `f_tol` (relative) and `z_tol`
/// (relative), with a shape MAC of at least `mac_min` against the truth.
fn check(sys: &KnownSystem, model: &identification::ModalModel, f_tol: f64, z_tol: f64, mac_min: f64) {
    assert_eq!(
        model.modes.len(),
        sys.modes.len(),
        "modes found: {:?}",
        model.modes.iter().map(|m| (m.frequency_hz, m.damping_ratio)).collect::<Vec<_>>()
    );
    for (r, (f, z)) in sys.modes.iter().enumerate() {
        let m = &model.modes[r];
        assert!(((m.frequency_hz - f) / f).abs() < f_tol, "mode {r}: f {} vs {f}", m.frequency_hz);
        assert!(((m.damping_ratio - z) / z).abs() < z_tol, "mode {r}: zeta {} vs {z}", m.damping_ratio);
        let truth: Vec<C64> = sys.outputs.iter().map(|&o| C64::new(sys.shapes[r][o], 0.0)).collect();
        let mac = mac(&m.shape, &truth);
        assert!(mac > mac_min, "mode {r}: MAC {mac}");
        assert!(
            m.frequency_hz.is_finite() && m.damping_ratio.is_finite() && m.mpc.is_finite() && m.mpd_deg.is_finite()
        );
    }
}

#[test]
fn clean_frfs_give_the_poles_and_shapes() {
    let sys = KnownSystem::beam_like(&[(12.3, 0.01), (40.7, 0.005), (77.1, 0.02)], 5);
    let set = sys.frf_set(&grid(0.1, 100.0), FrfKind::Accelerance);
    let model = modes_from_frfs(&set, &ModalOptions::default()).unwrap();
    // Noise-free: limited only by the z-domain model's approximation at the
    // chosen order (1e-4 in frequency, 2 % in damping is ample margin).
    check(&sys, &model, 1e-4, 0.02, 0.999);
    for m in &model.modes {
        assert!(m.mpc > 0.99 && m.mpd_deg < 2.0, "{m:?}");
    }
    assert!(model.stats.synthesis_error < 0.01, "{:?}", model.stats);
}

#[test]
fn two_modes_within_one_percent_are_two_modes() {
    // 100 and 100.8 Hz at 0.2 % damping: half-power widths of 0.4 Hz, so the
    // peaks overlap in |H| and a peak picker sees one.
    let sys = KnownSystem::beam_like(&[(60.0, 0.005), (100.0, 0.002), (100.8, 0.002)], 6);
    let set = sys.frf_set(&grid(0.05, 150.0), FrfKind::Accelerance);
    let model = modes_from_frfs(&set, &ModalOptions::default()).unwrap();
    check(&sys, &model, 1e-4, 0.05, 0.99);
}

#[test]
fn a_weak_mode_near_a_node_is_found() {
    // Mode 2's shape sin(2 pi x) is measured near its node at most points,
    // and the mode is scaled to a tenth of the others.
    let mut sys = KnownSystem::beam_like(&[(20.0, 0.01), (55.0, 0.01), (90.0, 0.01)], 5);
    for v in &mut sys.shapes[1] {
        *v *= 0.1;
    }
    let set = sys.frf_set(&grid(0.1, 120.0), FrfKind::Accelerance);
    let model = modes_from_frfs(&set, &ModalOptions::default()).unwrap();
    check(&sys, &model, 1e-4, 0.05, 0.99);
}

#[test]
fn heavy_noise_still_gives_the_modes() {
    // Complex Gaussian noise of 5 % of each FRF's rms on every line: the
    // frequencies move by a fraction of the half-power width (0.2 % here is
    // a tenth of a width of the 1 %-damped modes) and the damping by up to
    // about 15 %.
    let sys = KnownSystem::beam_like(&[(15.0, 0.01), (47.0, 0.01), (81.0, 0.01)], 4);
    let mut set = sys.frf_set(&grid(0.1, 100.0), FrfKind::Accelerance);
    let mut noise = Noise::new(7);
    for row in &mut set.h {
        for frf in row {
            let rms = (frf.iter().map(|v| v.norm_sqr()).sum::<f64>() / frf.len() as f64).sqrt();
            for v in frf.iter_mut() {
                *v += C64::new(noise.normal(), noise.normal()) * (0.05 * rms / 2f64.sqrt());
            }
        }
    }
    let model = modes_from_frfs(&set, &ModalOptions::default()).unwrap();
    check(&sys, &model, 2e-3, 0.15, 0.95);
}

#[test]
fn poly_reference_with_two_references() {
    let mut sys = KnownSystem::beam_like(&[(12.0, 0.01), (33.0, 0.008), (61.0, 0.01)], 5);
    sys.references = vec![0, 3];
    let set = sys.frf_set(&grid(0.1, 80.0), FrfKind::Accelerance);
    let model = modes_from_frfs(&set, &ModalOptions::default()).unwrap();
    check(&sys, &model, 1e-4, 0.05, 0.99);
}

fn impact_record(sys: &KnownSystem, fs: f64, n: usize, hits: &[(usize, f64)], sign: f64, offset: f64) -> ForcedSeries {
    let mut force = vec![0.0; n];
    for &(at, peak) in hits {
        for (a, b) in force.iter_mut().zip(half_sine_pulse(n, fs, at, 5.0 / fs, peak)) {
            *a += b;
        }
    }
    let responses: Vec<Vec<f64>> = sys
        .outputs
        .iter()
        .map(|&o| sys.response(o, 0, &force, fs, FrfKind::Accelerance).iter().map(|v| sign * v + offset).collect())
        .collect();
    ForcedSeries {
        origin: "synthetic".into(),
        sample_rate_hz: fs,
        force: force.iter().map(|v| sign * v + 0.05).collect(),
        force_name: "force".into(),
        responses,
        response_names: sys.outputs.iter().map(|o| format!("a{o}")).collect(),
        kind: FrfKind::Accelerance,
    }
}

#[test]
fn one_negative_hit_without_pretrigger_and_a_truncated_decay() {
    // One hit at sample 0, pulses negative, offsets on every channel, the
    // record cut after 2 s while the 0.5 %-damped first mode has decayed only
    // to exp(-0.005 * 2 pi 8 * 2) = 60 %: the exponential window is needed,
    // and its added damping must come off again.
    let sys = KnownSystem::beam_like(&[(8.0, 0.005), (27.0, 0.004), (52.0, 0.006)], 3);
    let fs = 512.0;
    let rec = impact_record(&sys, fs, 1024, &[(0, 40.0)], -1.0, 0.23);
    let frfs = impact_frfs(&[rec], &ImpactOptions::default()).unwrap();
    assert_eq!(frfs.hits.len(), 1);
    assert!(frfs.hits[0].peak_n < 0.0 && frfs.hits[0].rejected.is_none());
    let tau = frfs.tau_s.expect("a truncated decay gets an exponential window");
    let opts =
        ModalOptions { band_hz: Some((2.0, 80.0)), exponential_window_tau_s: Some(tau), ..ModalOptions::default() };
    let model = modes_from_frfs(&frfs.h1, &opts).unwrap();
    // 2 s of record: df = 0.5 Hz; the window's added damping (1 / tau over
    // omega: 2.9 % at 8 Hz) is six times the true one, so the corrected
    // damping carries the fit's error six times magnified: 10 % allowed.
    check(&sys, &model, 2e-3, 0.10, 0.99);
}

#[test]
fn hits_in_one_file_with_a_double_hit_and_a_clipped_channel() {
    let sys = KnownSystem::beam_like(&[(10.0, 0.02), (31.0, 0.02)], 2);
    let fs = 256.0;
    let n = 256 * 20;
    // Hits every 4 s; the second with a rebound 20 ms later.
    let mut rec = impact_record(
        &sys,
        fs,
        n,
        &[(10, 30.0), (1024 + 10, 30.0), (1024 + 15, 10.0), (2048 + 10, 25.0), (3072 + 10, 28.0), (4096 + 10, 33.0)],
        1.0,
        0.0,
    );
    // The fourth hit's response is clipped at half its peak.
    let seg = 3072..4096;
    let top = rec.responses[0][seg.clone()].iter().copied().fold(0.0, f64::max) * 0.5;
    for v in &mut rec.responses[0][seg] {
        *v = v.min(top);
    }
    let frfs = impact_frfs(&[rec], &ImpactOptions::default()).unwrap();
    assert_eq!(frfs.hits.len(), 5, "{:?}", frfs.hits);
    assert!(frfs.hits[1].rejected.as_deref().is_some_and(|r| r.starts_with("double hit")), "{:?}", frfs.hits[1]);
    assert!(frfs.hits[3].rejected.as_deref().is_some_and(|r| r.contains("clipped")), "{:?}", frfs.hits[3]);
    assert_eq!(frfs.per_hit.len(), 3);
    let coh = frfs.coherence.as_ref().unwrap();
    let k = (10.0 * frfs.record_samples as f64 / fs).round() as usize;
    assert!(coh[0][k] > 0.99, "coherence {} at 10 Hz", coh[0][k]);
    let model = modes_from_frfs(
        &frfs.h1,
        &ModalOptions { band_hz: Some((2.0, 60.0)), exponential_window_tau_s: frfs.tau_s, ..ModalOptions::default() },
    )
    .unwrap();
    check(&sys, &model, 2e-3, 0.05, 0.99);
    // Each hit's own estimate, as the spread is computed.
    for h in &frfs.per_hit {
        let per = identification::modes::track(h, &model.modes, (2.0, 60.0), &Default::default(), frfs.tau_s).unwrap();
        for (m, p) in per.iter().enumerate() {
            let (f, _) = p.expect("every hit sees every mode");
            assert!((f - sys.modes[m].0).abs() < 2e-3 * sys.modes[m].0);
        }
    }
}

#[test]
fn noise_alone_has_no_stable_pole() {
    let mut noise = Noise::new(3);
    let f = grid(1.0, 500.0);
    let h: Vec<Vec<C64>> =
        (0..3).map(|_| f.iter().map(|_| C64::new(noise.normal(), noise.normal())).collect()).collect();
    let set = identification::FrfSet::single_reference(
        f,
        vec!["a".into(), "b".into(), "c".into()],
        "f",
        FrfKind::Accelerance,
        h,
    );
    let e = modes_from_frfs(&set, &ModalOptions::default()).unwrap_err();
    assert!(matches!(e, identification::ModalError::NoStablePole { .. }), "{e}");
}

#[test]
fn every_hit_rejected_is_an_error_with_the_reasons() {
    let sys = KnownSystem::beam_like(&[(10.0, 0.02)], 1);
    let rec = impact_record(&sys, 256.0, 2048, &[(10, 30.0), (22, 20.0)], 1.0, 0.0);
    let e = impact_frfs(&[rec], &ImpactOptions { exponential: ExpWindow::None, ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("double hit"), "{e}");
}

#[test]
fn poles_fitted_to_noise_are_not_reported_as_modes() {
    // Six modes to 900 Hz on 0.02 Hz lines to 1024 Hz (51,200 lines), with noise of 0.5 % of
    // each line's value: the stabilisation finds stable chains in the noise
    // above the last mode, which carry almost nothing at their own
    // frequency. They stay in the fit as computational poles and are named
    // in a warning, never listed as modes.
    let modes = [(48.3, 0.008), (131.5, 0.006), (257.0, 0.005), (425.2, 0.004), (634.8, 0.004), (887.1, 0.003)];
    let sys = KnownSystem::beam_like(&modes, 9);
    let mut set = sys.frf_set(&grid(0.02, 1024.0), FrfKind::Accelerance);
    let mut noise = Noise::new(7);
    for v in set.h.iter_mut().flatten().flatten() {
        let scale = 0.005 * v.norm();
        *v += C64::new(scale * noise.normal(), scale * noise.normal());
    }
    let model = modes_from_frfs(&set, &ModalOptions::default()).unwrap();
    check(&sys, &model, 1e-4, 0.01, 0.999);
    assert!(
        !model.computational_poles.is_empty(),
        "this set is expected to show noise chains; if the estimator no longer finds any, the test no longer tests the split"
    );
    assert!(model.computational_poles.iter().all(|p| p.local_share < identification::modes::MIN_LOCAL_SHARE));
    assert!(
        model.modes.iter().all(|m| m.local_share > 0.9),
        "{:?}",
        model.modes.iter().map(|m| m.local_share).collect::<Vec<_>>()
    );
    assert!(model.warnings.iter().any(|w| w.contains("computational poles")), "{:?}", model.warnings);
}
