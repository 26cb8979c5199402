//! Known answers for the tests without a force channel: free decays of
//! known poles (ERA and the paper's STFT), a shear building of known modes
//! under a base motion (one file per sensor, unequal starts) and under
//! white-noise forces (output-only SSI-cov). Each file goes in as the bytes
//! a lab would write, through `identify_workflow::load_bytes`.

use std::path::Path;

use identification::Analysis;
use identify_workflow::{Loaded, Options, identify, load_bytes};
use nalgebra::{DMatrix, SymmetricEigen};

/// A seeded uniform generator in [-0.5, 0.5) (an LCG: reproducible, no crate).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    }
}

fn load(name: &str, text: &str) -> (String, Loaded) {
    (name.to_string(), load_bytes(text.as_bytes(), Path::new(name), &Options::default()).unwrap())
}

fn near(a: &Analysis, f: f64) -> &identification::ModeRow {
    a.modes.iter().min_by(|x, y| (x.frequency_hz - f).abs().total_cmp(&(y.frequency_hz - f).abs())).unwrap()
}

#[test]
fn free_decays_in_g_give_their_poles_by_era_and_by_stft() {
    // Two strikes of a cantilever with two close modes, one sensor in g,
    // noise at 0.3 % of the peak and a 50 Hz mains line.
    let fs = 2000.0;
    let modes: [(f64, f64, f64); 3] = [(8.0, 0.012, 1.0), (52.0, 0.006, 0.4), (53.5, 0.008, 0.3)];
    let n = (12.0 * fs) as usize;
    let mut x = vec![0.0; n];
    for (at, amp) in [(1.0, 1.0), (6.0, 0.8)] {
        let i0 = (at * fs) as usize;
        let ring = identification::known_systems::free_decay(&modes, fs, n - i0, -std::f64::consts::FRAC_PI_2);
        for (v, r) in x[i0..].iter_mut().zip(ring) {
            *v += amp * r;
        }
    }
    let mut rng = Lcg(11);
    let mut text = String::from("time [s],acceleration [g]\n");
    for (i, v) in x.iter().enumerate() {
        let t = i as f64 / fs;
        let mains = 0.002 * (2.0 * std::f64::consts::PI * 50.0 * t).sin();
        text.push_str(&format!("{t:.6},{:.6e}\n", 0.3 * v + mains + 0.003 * rng.next()));
    }
    let a = identify(vec![load("cantilever.csv", &text)], &Options::default()).unwrap();
    assert_eq!(a.decays.len(), 2, "{:?}", a.decays);
    assert!(a.conversions[0].contains("[g] -> m/s^2 x 9.80665"), "{:?}", a.conversions);
    assert_eq!(a.modes.len(), 3, "{:#?}", a.modes);
    for (f, z, _) in modes {
        let fd = f * (1.0f64 - z * z).sqrt();
        let m = near(&a, fd);
        // Tolerances from the noise: 0.1 % in frequency and 10 % in damping
        // for modes 1.5 Hz apart (a beat of 0.7 s within 4 s decays).
        assert!((m.frequency_hz - fd).abs() < 1e-3 * fd, "{m:?} against {fd}");
        assert!((m.damping_percent / 100.0 - z).abs() < 0.1 * z, "{m:?} against {z}");
    }
    // The paper's STFT: the well-separated mode within 0.1 % and 5 %.
    let s = a.stft.iter().find(|r| (r.frequency_hz - 8.0).abs() < 0.1).unwrap();
    assert!((s.damping_percent / 100.0 - 0.012).abs() < 0.05 * 0.012, "{s:?}");
    assert_eq!(s.estimates, (2, 2));
}

/// A 3-storey shear building: masses 1 kg, storey stiffnesses (N/m),
/// Rayleigh damping; its undamped modes.
struct Shear {
    k: DMatrix<f64>,
    c: DMatrix<f64>,
    freq_hz: Vec<f64>,
    zeta: Vec<f64>,
    shapes: Vec<Vec<f64>>,
}

fn shear() -> Shear {
    let ks = [4000.0, 3000.0, 2000.0];
    let mut k = DMatrix::<f64>::zeros(3, 3);
    for (s, &ki) in ks.iter().enumerate() {
        k[(s, s)] += ki;
        if s > 0 {
            k[(s - 1, s - 1)] += ki;
            k[(s - 1, s)] -= ki;
            k[(s, s - 1)] -= ki;
        }
    }
    let e = SymmetricEigen::new(k.clone());
    let mut idx: Vec<usize> = (0..3).collect();
    idx.sort_by(|a, b| e.eigenvalues[*a].total_cmp(&e.eigenvalues[*b]));
    let w: Vec<f64> = idx.iter().map(|&i| e.eigenvalues[i].sqrt()).collect();
    let (alpha, beta) = (0.2, 2e-4);
    Shear {
        c: DMatrix::identity(3, 3) * alpha + &k * beta,
        freq_hz: w.iter().map(|w| w / (2.0 * std::f64::consts::PI)).collect(),
        zeta: w.iter().map(|w| alpha / (2.0 * w) + beta * w / 2.0).collect(),
        shapes: idx.iter().map(|&i| e.eigenvectors.column(i).iter().copied().collect()).collect(),
        k,
    }
}

/// Absolute floor accelerations of `b` under the ground acceleration `ag`
/// and floor forces `f` (N, per floor), by RK4 on 20 sub-steps a sample.
fn respond(b: &Shear, ag: &[f64], f: &[[f64; 3]], dt: f64) -> Vec<[f64; 3]> {
    let rate = |u: &[f64; 6], a: f64, force: &[f64; 3]| -> [f64; 6] {
        let mut d = [0.0; 6];
        for i in 0..3 {
            d[i] = u[3 + i];
            let mut acc = -a + force[i];
            for j in 0..3 {
                acc -= b.k[(i, j)] * u[j] + b.c[(i, j)] * u[3 + j];
            }
            d[3 + i] = acc;
        }
        d
    };
    let sub = 20;
    let h = dt / sub as f64;
    let mut u = [0.0; 6];
    let mut out = Vec::with_capacity(ag.len());
    for k in 0..ag.len() {
        let d = rate(&u, ag[k], &f[k]);
        out.push([d[3] + ag[k], d[4] + ag[k], d[5] + ag[k]]);
        let next = ag.get(k + 1).copied().unwrap_or(ag[k]);
        for s in 0..sub {
            let a0 = ag[k] + (next - ag[k]) * s as f64 / sub as f64;
            let a1 = ag[k] + (next - ag[k]) * (s as f64 + 0.5) / sub as f64;
            let a2 = ag[k] + (next - ag[k]) * (s as f64 + 1.0) / sub as f64;
            let add = |u: &[f64; 6], d: &[f64; 6], c: f64| std::array::from_fn::<f64, 6, _>(|i| u[i] + c * d[i]);
            let k1 = rate(&u, a0, &f[k]);
            let k2 = rate(&add(&u, &k1, h / 2.0), a1, &f[k]);
            let k3 = rate(&add(&u, &k2, h / 2.0), a1, &f[k]);
            let k4 = rate(&add(&u, &k3, h), a2, &f[k]);
            u = std::array::from_fn(|i| u[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        }
    }
    out
}

fn mac_real(a: &[f64], b: &[f64]) -> f64 {
    let ab: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    ab * ab / (a.iter().map(|x| x * x).sum::<f64>() * b.iter().map(|x| x * x).sum::<f64>())
}

fn check_modes(a: &Analysis, b: &Shear, damping_rel: f64, mac_min: f64) {
    for r in 0..3 {
        let m = near(a, b.freq_hz[r]);
        let re: Vec<f64> = m.shape.iter().map(|s| s.1).collect();
        assert!(
            (m.frequency_hz - b.freq_hz[r]).abs() < 0.01 * b.freq_hz[r],
            "mode {r}: {m:?} against {}",
            b.freq_hz[r]
        );
        assert!(
            (m.damping_percent / 100.0 - b.zeta[r]).abs() < damping_rel * b.zeta[r],
            "mode {r}: {m:?} against {}",
            b.zeta[r]
        );
        assert!(mac_real(&re, &b.shapes[r]) > mac_min, "mode {r}: shape {re:?} against {:?}", b.shapes[r]);
    }
}

#[test]
fn a_shear_building_on_a_shake_table_gives_its_modes_from_one_file_per_sensor() {
    let b = shear();
    let dt = 0.01;
    let n = 30_000;
    let mut rng = Lcg(5);
    let ag: Vec<f64> = (0..n).map(|_| 2.0 * rng.next()).collect();
    let y = respond(&b, &ag, &vec![[0.0; 3]; n], dt);
    // One file per sensor, as labs record: the floors start one sample later.
    let file = |skip: usize, offset_s: f64, col: &dyn Fn(usize) -> f64| {
        let mut s = String::from("time [s],acc_x [m/s^2]\n");
        for k in skip..n {
            s.push_str(&format!("{:.6},{:.9e}\n", k as f64 * dt + offset_s, col(k)));
        }
        s
    };
    let mut loaded = vec![load("run_ground.csv", &file(0, 0.0, &|k| ag[k]))];
    for (f, name) in ["run_floor1.csv", "run_floor2.csv", "run_floor3.csv"].iter().enumerate() {
        let floor = |k: usize| y[k][f];
        loaded.push(load(name, &file(1, 0.0, &floor)));
    }
    let options = Options { base: Some("ground:acc_x".into()), ..Options::default() };
    let a = identify(loaded.clone(), &options).unwrap();
    assert_eq!(a.excitation, "base");
    assert_eq!(a.modes.len(), 3, "{:#?}", a.modes);
    // Welch H1 on 30,000 samples (bias of the Hamming window at these
    // dampings a few %): frequency 1 %, damping 15 %, MAC 0.99.
    check_modes(&a, &b, 0.15, 0.99);
    // The absolute transmissibility gives the same modes (its constant 1
    // goes into the upper residual).
    let abs = identify(loaded.clone(), &Options { absolute: true, ..options.clone() }).unwrap();
    assert!(abs.method.contains("absolute"), "{}", abs.method);
    check_modes(&abs, &b, 0.15, 0.99);
    // A base that does not move is no input.
    let mut still = loaded.clone();
    still[0] = load("run_ground.csv", &file(0, 0.0, &|_| 0.25));
    let e = identify(still, &options).unwrap_err().to_string();
    assert!(e.contains("does not move"), "{e}");
    // A start off the sample grid cannot be aligned.
    let mut off = loaded;
    off[1] = load("run_floor1.csv", &file(0, 0.003, &|k| y[k][0]));
    let e = identify(off, &options).unwrap_err().to_string();
    assert!(e.contains("run_floor1.csv") && e.contains("cannot be aligned"), "{e}");
}

#[test]
fn a_shear_building_under_white_noise_gives_its_modes_output_only() {
    let b = shear();
    let dt = 0.01;
    let n = 40_000;
    let mut rng = Lcg(9);
    let f: Vec<[f64; 3]> = (0..n).map(|_| [rng.next(), rng.next(), rng.next()]).collect();
    let y = respond(&b, &vec![0.0; n], &f, dt);
    let mut s = String::from("time_s,a1 [m/s^2],a2 [m/s^2],a3 [m/s^2]\n");
    for (k, v) in y.iter().enumerate() {
        s.push_str(&format!("{:.6},{:.9e},{:.9e},{:.9e}\n", k as f64 * dt, v[0], v[1], v[2]));
    }
    let a = identify(vec![load("ambient.csv", &s)], &Options::default()).unwrap();
    assert!(a.method.starts_with("output-only"), "{}", a.method);
    // SSI-cov on 400 s of data: frequency 1 %, damping 20 % (the variance of
    // damping estimates from 100 to 300 periods), MAC 0.99.
    check_modes(&a, &b, 0.2, 0.99);
    // FDD and EFDD at each mode: frequency within 1 % (FDD: a line of
    // 0.024 Hz; EFDD: the crossings); EFDD's damping within 40 % (its bell
    // spans a few lines, which the Hamming window widens) and its shape
    // within MAC 0.99 of SSI-cov's.
    assert_eq!(a.fdd.len(), a.modes.len());
    for r in 0..3 {
        let m = near(&a, b.freq_hz[r]);
        let f = a.fdd.iter().find(|f| f.mode == m.mode).unwrap();
        assert!((f.fdd_hz / b.freq_hz[r] - 1.0).abs() < 0.01, "{f:?}");
        assert!((f.efdd_hz.unwrap() / b.freq_hz[r] - 1.0).abs() < 0.01, "{f:?}");
        assert!((f.efdd_damping_percent.unwrap() / 100.0 / b.zeta[r] - 1.0).abs() < 0.4, "{f:?}");
        assert!(f.mac_with_ssi > 0.99, "{f:?}");
    }
}

#[test]
fn a_response_unrelated_to_its_input_is_no_modal_model() {
    // Issue 24: two columns of uniform random numbers gave 22 "modes" with
    // MPC 1.000 and exit status 0. Mean coherence about 1/averages.
    let mut rng = Lcg(21);
    let mut s = String::from("time_s,force [N],acc [m/s^2]\n");
    for k in 0..100_000 {
        s.push_str(&format!("{:.4},{:.6},{:.6}\n", k as f64 * 1e-4, rng.next(), rng.next()));
    }
    let e = identify(vec![load("noise.csv", &s)], &Options::default()).unwrap_err().to_string();
    assert!(e.contains("noise.csv") && e.contains("not related to the input"), "{e}");
    // Responses alone of white noise: no stable chain, an error too.
    let mut s = String::from("time_s,a1 [m/s^2],a2 [m/s^2]\n");
    for k in 0..20_000 {
        s.push_str(&format!("{:.4},{:.6},{:.6}\n", k as f64 * 1e-3, rng.next(), rng.next()));
    }
    let e = identify(vec![load("ambient-noise.csv", &s)], &Options::default()).unwrap_err().to_string();
    assert!(e.contains("ambient-noise.csv") && (e.contains("no stable pole") || e.contains("no mode")), "{e}");
}

#[test]
fn the_free_decay_after_the_table_stops_gives_the_modes() {
    let b = shear();
    let dt = 0.01;
    let n = 12_000;
    let mut rng = Lcg(13);
    // 40 s of random table motion, then 80 s with the table still.
    let ag: Vec<f64> = (0..n).map(|k| if k < 4000 { 2.0 * rng.next() } else { 0.0 }).collect();
    let y = respond(&b, &ag, &vec![[0.0; 3]; n], dt);
    let mut s = String::from("time [s],ground [m/s^2],f1 [m/s^2],f2 [m/s^2],f3 [m/s^2]\n");
    for k in 0..n {
        let noise = 1e-4 * rng.next();
        s.push_str(&format!(
            "{:.4},{:.9e},{:.9e},{:.9e},{:.9e}\n",
            k as f64 * dt,
            ag[k] + noise,
            y[k][0],
            y[k][1],
            y[k][2]
        ));
    }
    let options = Options { base: Some("ground".into()), free_decays: true, ..Options::default() };
    let a = identify(vec![load("ringdown.csv", &s)], &options).unwrap();
    assert_eq!(a.decays.len(), 1, "{:?}", a.decays);
    assert!((a.decays[0].start_s - 40.2).abs() < 0.5, "{:?}", a.decays);
    // A free decay of noise-free responses: frequency 1 %, damping 5 %, MAC 0.999.
    check_modes(&a, &b, 0.05, 0.999);
}

/// An ambient test like a tall frame's: 11 modes from 1.23 to 13.85 Hz,
/// 6 acceleration channels, 30,720 samples at 256 Hz (the one set-up of
/// a 5-storey frame that the fixed default missed the lowest modes of). The
/// modal displacements fall as 1 / f, so the accelerations (their second
/// differences) grow as f: the lowest mode's power is a hundredth of the
/// highest's, and each mode's tail below it falls as f^4, as in a
/// building's ambient accelerations; white sensor noise at 1 % of the rms.
/// The defaults, with no band and no block rows given, find every mode.
#[test]
fn the_defaults_find_a_tall_frames_fundamental_modes() {
    let modes = [
        (1.23, 0.002),
        (1.44, 0.002),
        (2.10, 0.002),
        (4.02, 0.003),
        (4.77, 0.003),
        (6.68, 0.003),
        (7.62, 0.004),
        (9.67, 0.004),
        (12.17, 0.005),
        (12.60, 0.005),
        (13.85, 0.005),
    ];
    let (fs, n, channels) = (256.0, 30_720, 6);
    // Shapes: a smooth, different pattern per mode, the displacement as 1 / f.
    let shapes: Vec<Vec<f64>> = (0..channels)
        .map(|c| {
            modes
                .iter()
                .enumerate()
                .map(|(r, (f, _))| {
                    let x = (c as f64 + 1.0) / channels as f64;
                    ((r as f64 + 1.0) * 0.37 * std::f64::consts::PI * x + 0.3 * r as f64).sin() / f
                })
                .collect()
        })
        .collect();
    let u = identification::known_systems::ambient(&modes, &shapes, fs, n + 2, 5);
    let y: Vec<Vec<f64>> =
        u.iter().map(|uc| (0..n).map(|k| (uc[k + 2] - 2.0 * uc[k + 1] + uc[k]) * fs * fs).collect()).collect();
    let rms = (y.iter().flatten().map(|v| v * v).sum::<f64>() / (n * channels) as f64).sqrt();
    let mut noise = identification::known_systems::Noise::new(77);
    let mut s = String::from("time_s");
    for c in 0..channels {
        s.push_str(&format!(",a{c} [m/s^2]"));
    }
    s.push('\n');
    for k in 0..n {
        s.push_str(&format!("{:.8}", k as f64 / fs));
        for yc in &y {
            s.push_str(&format!(",{:.9e}", yc[k] + 0.01 * rms * noise.normal()));
        }
        s.push('\n');
    }
    let a = identify(vec![load("tall.csv", &s)], &Options { output_only: true, ..Options::default() }).unwrap();
    let found: Vec<f64> = a.modes.iter().map(|m| m.frequency_hz).collect();
    // Frequency within 1 %: SSI-cov on 120 s holds 150 periods of the
    // lowest mode; the closest pair (12.17, 12.60 Hz) is 3.5 % apart.
    for (f, _) in modes {
        let m = near(&a, f);
        assert!((m.frequency_hz / f - 1.0).abs() < 0.01, "{f} Hz not found: {found:?}\n{}\n{:?}", a.method, a.choices);
    }
    assert!(a.choices.as_deref().is_some_and(|c| c.contains("block rows")), "{:?}", a.choices);
    // EFDD's damping on the lowest mode: its half-power band (0.005 Hz) is a
    // tenth of a Welch line, so EFDD gives no damping and says why, rather
    // than the window's width printed beside SSI-cov's 0.2 %.
    let low = near(&a, 1.23).mode;
    let f = a.fdd.iter().find(|f| f.mode == low).unwrap();
    assert!(f.efdd_damping_percent.is_none(), "{f:?}");
    assert!(
        a.warnings.iter().any(|w| w.starts_with(&format!("mode {low} ")) && w.contains("EFDD's damping")),
        "{:?}",
        a.warnings
    );
}

/// An ambient record of known modes with 1 % sensor noise, as a lab's CSV.
fn ambient_csv(modes: &[(f64, f64)], fs: f64, n: usize, seed: u64) -> String {
    let shapes: Vec<Vec<f64>> = (0..3)
        .map(|c| (0..modes.len()).map(|r| ((r as f64 + 1.0) * 0.9 * (c as f64 + 1.0) + 0.2).sin()).collect())
        .collect();
    let y = identification::known_systems::ambient(modes, &shapes, fs, n, seed);
    let mut noise = identification::known_systems::Noise::new(seed + 1);
    let mut s = String::from("time_s,a0 [m/s^2],a1 [m/s^2],a2 [m/s^2]\n");
    for k in 0..n {
        s.push_str(&format!("{:.8}", k as f64 / fs));
        for yc in &y {
            s.push_str(&format!(",{:.9e}", yc[k] + 0.01 * noise.normal()));
        }
        s.push('\n');
    }
    s
}

#[test]
fn one_ambient_record_gives_standard_deviations_that_cover_the_truth() {
    let modes = [(1.5, 0.01), (4.2, 0.012), (7.0, 0.015)];
    let a = identify(
        vec![load("long.csv", &ambient_csv(&modes, 40.0, 120_000, 9))],
        &Options { output_only: true, ..Options::default() },
    )
    .unwrap();
    let why = a.uncertainty.as_deref().unwrap_or("");
    assert!(why.starts_with("standard deviations: first order"), "{why}");
    for (f, z) in modes {
        let m = near(&a, f);
        let (fsd, zsd) = (m.frequency_sd_hz.unwrap(), m.damping_sd_percent.unwrap() / 100.0);
        // The estimate's error over its standard deviation is a standard
        // normal: beyond 4 once in 16,000 of these six.
        let (zf, zz) = ((m.frequency_hz - f) / fsd, (m.damping_percent / 100.0 - z) / zsd);
        assert!(
            zf.abs() < 4.0 && zz.abs() < 4.0,
            "{f} Hz: {} +- {fsd}, zeta {} +- {zsd} ({zf:.1}, {zz:.1} sd)\n{why}",
            m.frequency_hz,
            m.damping_percent
        );
        assert_eq!(m.shape_sd.len(), 3, "{:?}", m.shape_sd);
        assert!(m.shape_sd.iter().all(|(_, r, i)| r.is_finite() && i.is_finite()), "{:?}", m.shape_sd);
    }
    // EFDD's damping is never beside SSI-cov's, beyond EFDD's 40 % and
    // three of SSI-cov's deviations, without a warning naming the mode.
    for f in &a.fdd {
        let (Some(e), m) = (f.efdd_damping_percent, a.modes.iter().find(|m| m.mode == f.mode).unwrap()) else {
            continue;
        };
        let apart = (e - m.damping_percent).abs() > 0.4 * e + 3.0 * m.damping_sd_percent.unwrap();
        let warned = a.warnings.iter().any(|w| w.starts_with(&format!("mode {} ", f.mode)) && w.contains("EFDD"));
        assert_eq!(
            apart, warned,
            "mode {}: EFDD {e} %, SSI {} +- {:?} %: {:?}",
            f.mode, m.damping_percent, m.damping_sd_percent, a.warnings
        );
    }
    // A record too short for blocks of its own says so and prints none.
    let short = identify(
        vec![load("short.csv", &ambient_csv(&modes, 40.0, 6_000, 9))],
        &Options { output_only: true, ..Options::default() },
    )
    .unwrap();
    assert!(short.modes.iter().all(|m| m.frequency_sd_hz.is_none()), "{:?}", short.modes);
    assert!(
        short.uncertainty.as_deref().is_some_and(|u| u.starts_with("no standard deviations:")),
        "{:?}",
        short.uncertainty
    );
}

#[test]
fn close_modes_come_out_as_two_modes_and_nothing_else() {
    // Two modes 0.8 % apart (closer than one half-power bandwidth at
    // 0.5 % damping) with shapes of MAC 0.5, and a third, seen by four
    // channels with 1 % sensor noise: the default selector (clusters of
    // the diagram's stable poles) and the local-share rule leave exactly
    // the three.
    let modes = [(5.0, 0.005), (5.04, 0.005), (12.0, 0.015)];
    let shapes = vec![vec![1.0, 0.9, 0.5], vec![0.8, 0.3, -0.4], vec![0.3, 0.6, -1.0], vec![-0.5, -0.2, 0.9]];
    for seed in [1, 2, 3] {
        let y = identification::known_systems::ambient(&modes, &shapes, 50.0, 40_000, seed);
        let mut noise = identification::known_systems::Noise::new(seed + 100);
        let mut s = String::from("time_s,a0 [m/s^2],a1 [m/s^2],a2 [m/s^2],a3 [m/s^2]\n");
        for k in 0..y[0].len() {
            s.push_str(&format!("{:.8}", k as f64 / 50.0));
            for yc in &y {
                s.push_str(&format!(",{:.9e}", yc[k] + 0.01 * noise.normal()));
            }
            s.push('\n');
        }
        let a = identify(vec![load("close.csv", &s)], &Options { output_only: true, ..Options::default() }).unwrap();
        let f: Vec<f64> = a.modes.iter().map(|m| m.frequency_hz).collect();
        assert_eq!(f.len(), 3, "seed {seed}: {f:?}\n{:?}", a.warnings);
        // Frequency within 0.5 %: under the pair's spacing, so each is itself.
        for ((ft, _), m) in modes.iter().zip(&a.modes) {
            assert!((m.frequency_hz / ft - 1.0).abs() < 0.005, "seed {seed}: {f:?}");
        }
    }
}

#[test]
fn eras_lag_window_spans_three_periods_of_a_low_mode() {
    // A tall frame's free decay: 1.23 and 1.44 Hz (its first bending and
    // torsion modes) and 4.02 Hz, damped 1 % (so the decay dies away within
    // the record, as the decay finder asks), on three channels after a
    // strike at 2 s, 0.1 % noise. ERA's window must span 3 periods of
    // the lowest peak (2.4 s), not the one second that suits higher modes.
    let fs = 64.0;
    let modes: [(f64, f64); 3] = [(1.23, 0.01), (1.44, 0.01), (4.02, 0.01)];
    let shapes = [[1.0, 0.8, 0.5], [0.6, -0.9, 1.0], [0.9, 0.3, -0.7]];
    let n = (62.0 * fs) as usize;
    let start = (2.0 * fs) as usize;
    let mut rng = Lcg(5);
    let mut s = String::from("time_s,a0 [m/s^2],a1 [m/s^2],a2 [m/s^2]\n");
    for k in 0..n {
        s.push_str(&format!("{:.8}", k as f64 / fs));
        for c in 0..3 {
            let t = (k as f64 - start as f64) / fs;
            let v: f64 = if k < start {
                0.0
            } else {
                modes
                    .iter()
                    .zip(&shapes)
                    .map(|((f, z), sh)| {
                        let w = 2.0 * std::f64::consts::PI * f;
                        sh[c] * (-z * w * t).exp() * (w * t).sin()
                    })
                    .sum()
            };
            s.push_str(&format!(",{:.9e}", v + 0.001 * rng.next()));
        }
        s.push('\n');
    }
    let a = identify(vec![load("decay.csv", &s)], &Options::default()).unwrap();
    assert_eq!(a.decays.len(), 1, "{}", a.method);
    let choices = a.choices.clone().unwrap_or_default();
    assert!(choices.contains("3 periods of the lowest peak"), "{choices}");
    let window: f64 = choices
        .split("a lag window of ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|w| w.parse().ok())
        .unwrap_or(0.0);
    assert!(window >= 3.0 / 1.25, "a lag window of {window} s: {choices}");
    // Within 0.5 %: 60 s of decay hold 74 periods of the lowest mode, and
    // the pair is 16 % apart.
    for (f, _) in modes {
        let m = near(&a, f);
        assert!(
            (m.frequency_hz / f - 1.0).abs() < 0.005,
            "{f} Hz: {:?}\n{choices}",
            a.modes.iter().map(|m| m.frequency_hz).collect::<Vec<_>>()
        );
    }
}
