//! The real shake-table frame of data/measured/mdof_mini_shake_table_flex3
//! through the tool's path, as a user gives it: what must hold on real
//! data whatever the estimators' details (the report shows the numbers).

use std::path::Path;

use roller_isolation::identification::Analysis;
use roller_isolation::identify_workflow::{Options, identify, load_bytes};

fn run(files: &[&str], options: &Options) -> Result<Analysis, String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/measured/mdof_mini_shake_table_flex3");
    let loaded = files
        .iter()
        .map(|f| {
            let p = root.join(f);
            let bytes = std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            Ok((f.to_string(), load_bytes(&bytes, Path::new(f), options).map_err(|e| e.to_string())?))
        })
        .collect::<Result<Vec<_>, String>>()?;
    identify(loaded, options).map_err(|e| e.to_string())
}

fn event(e: &str) -> Vec<String> {
    ["ground", "floor1", "floor2", "floor3"].iter().map(|s| format!("flex3_{e}_{s}.csv")).collect()
}

#[test]
fn the_table_alone_rings_at_its_own_frequency_not_the_frames() {
    // The table's own sensor after the 2.0 sine: its one decay rings at
    // 42.6 Hz, lightly damped (the paper's STFT finds the same line), and
    // none of the frame's lateral modes (3.7, 11.2, 16.7 Hz, the base
    // excitation runs) is in it. The clustering selector takes that ring as
    // a mode and says the modes reproduce under half the data; the chain
    // selector found no chain there and called the record no modal model.
    let a = run(&["flex3_sine_2_0_ground.csv"], &Options::default()).unwrap();
    let main = a.modes.iter().max_by(|p, q| p.contribution.total_cmp(&q.contribution)).unwrap();
    assert!((main.frequency_hz - 42.6).abs() < 0.3, "{:?}", a.modes.iter().map(|m| m.frequency_hz).collect::<Vec<_>>());
    for frame in [3.7, 11.2, 16.7] {
        assert!(
            a.modes.iter().all(|m| (m.frequency_hz / frame - 1.0).abs() > 0.05),
            "a frame mode at {frame} Hz in the table's record"
        );
    }
    assert!(a.warnings.iter().any(|w| w.contains("reproduce only")), "{:?}", a.warnings);
    let chains =
        Options { selector: roller_isolation::identification::pole_clusters::Selector::Chains, ..Options::default() };
    let e = run(&["flex3_sine_2_0_ground.csv"], &chains).unwrap_err();
    assert!(e.contains("no modal model") || e.contains("no mode") || e.contains("no stable pole"), "{e}");
}

#[test]
fn base_excitation_and_output_only_agree_on_the_first_three_modes() {
    let base = Options { base: Some("ground:acc_x".into()), channels: Some("*:acc_x".into()), ..Options::default() };
    let files = event("northridge");
    let a = run(&files.iter().map(String::as_str).collect::<Vec<_>>(), &base).unwrap();
    let files = event("bonus_event");
    let oo = Options { channels: Some("*:acc_x".into()), output_only: true, ..Options::default() };
    let b = run(&files.iter().map(String::as_str).collect::<Vec<_>>(), &oo).unwrap();
    // Three lateral modes in each, within 3 % of each other: two events
    // weeks apart, two methods, one frame (the report's agreement table
    // shows 3.1 % as the largest spread of mode 1 over nine runs).
    for m in a.modes.iter().take(3) {
        let near = b.modes.iter().map(|n| (n.frequency_hz / m.frequency_hz - 1.0).abs()).fold(f64::INFINITY, f64::min);
        assert!(near < 0.03, "mode at {} Hz: nearest output-only mode {:.1} % away", m.frequency_hz, 100.0 * near);
    }
}

/// The bonus event's sensors are on clocks of their own (files.csv says so:
/// not synchronised); the modes' phases find them off by whole samples
/// (floors 1 and 3 some 3-4 samples behind floor 2), and the Northridge
/// event's, on one clock, show nothing.
#[test]
fn the_unsynchronised_sensors_are_found_from_their_modes() {
    let oo = Options { channels: Some("*:acc_x".into()), output_only: true, ..Options::default() };
    let three = |e: &str| -> Vec<String> {
        ["floor1", "floor2", "floor3"].iter().map(|s| format!("flex3_{e}_{s}.csv")).collect()
    };
    let files = three("bonus_event");
    let b = run(&files.iter().map(String::as_str).collect::<Vec<_>>(), &oo).unwrap();
    assert!(!b.clock_offsets.is_empty(), "{:?}", b.warnings);
    for o in &b.clock_offsets {
        assert!(o.samples.abs() >= 1.0 && o.residual_deg <= 15.0, "{o:?}");
        assert!(b.warnings.iter().any(|w| w.contains(&o.channel) && w.contains("clock")), "{:?}", b.warnings);
    }
    let files = three("northridge");
    let n = run(&files.iter().map(String::as_str).collect::<Vec<_>>(), &oo).unwrap();
    assert!(n.clock_offsets.is_empty(), "{:?}", n.clock_offsets);
}
