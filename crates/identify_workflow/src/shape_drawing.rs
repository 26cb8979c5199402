//! Mode shapes drawn on the structure: each mode of an analysis beside the
//! others, the structure at rest (grey, dashed) and displaced by the mode
//! (its lines), from a geometry file (`params::geometry_file`). The figure's
//! moving series carry their displacement, so the HTML report animates
//! them.

use params::GeometryFile;
use params::geometry_file::Direction;
use report::{Figure, Origin, Series, Style};

use crate::request::{Result, input};
use crate::response_only::glob;
use identification::Analysis;

/// The largest displacement drawn, as a share of the structure's height
/// (or width, for a flat one): large enough to read, small enough that
/// the displaced lines stay beside their rest.
const AMPLITUDE: f64 = 0.25;

/// Each node's displacement (x, z) by one mode: the real part of its
/// normalised shape (the largest component 1) at every channel placed on
/// the node, along the channel's direction; zero at nodes no channel
/// moves (a fixed base).
fn node_motion(g: &GeometryFile, shape: &[(String, f64, f64)]) -> Vec<(f64, f64)> {
    let mut motion = vec![(0.0, 0.0); g.nodes.len()];
    for (channel, re, _) in shape {
        let Some(place) = g.channels.iter().find(|p| glob(&p.name, channel)) else { continue };
        let (ux, uz) = place.direction.unit();
        for n in place.nodes.iter().filter_map(|n| g.node(n)) {
            motion[n].0 += re * ux;
            motion[n].1 += re * uz;
        }
    }
    motion
}

/// The figure `name` of every mode of `a` on the structure `g` (`origin`
/// names the geometry file in errors): an error when no channel of the
/// analysis has a place in the geometry.
pub fn shape_figure(name: &str, title: &str, a: &Analysis, g: &GeometryFile, origin: &str) -> Result<Figure> {
    let Some(first) = a.modes.first() else {
        return Err(input(origin, "the analysis has no mode to draw"));
    };
    let placed = first.shape.iter().filter(|(c, _, _)| g.channels.iter().any(|p| glob(&p.name, c))).count();
    if placed == 0 {
        let channels: Vec<&str> = first.shape.iter().map(|(c, _, _)| c.as_str()).collect();
        return Err(input(
            origin,
            format!("no [[channel]] name matches a channel of the analysis ({})", channels.join(", ")),
        ));
    }
    let (xs, zs): (Vec<f64>, Vec<f64>) = g.nodes.iter().map(|n| (n.x_m, n.z_m)).unzip();
    let span = |v: &[f64]| {
        v.iter().copied().fold(f64::NEG_INFINITY, f64::max) - v.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let (width, height) = (span(&xs), span(&zs));
    let size = height.max(width).max(f64::MIN_POSITIVE);
    // Modes side by side, a structure's width and its swing apart.
    let pitch = width + 3.0 * AMPLITUDE * size;
    let lines: Vec<(usize, usize)> = g.lines.iter().filter_map(|l| Some((g.node(&l.from)?, g.node(&l.to)?))).collect();
    let origin_kind = if a.emulated { Origin::EmulatedMeasurement } else { Origin::Measured };
    let mut rest = Series {
        label: "at rest".into(),
        style: Style::Segments,
        color: Some(6),
        origin: Origin::Numerical,
        ..Series::default()
    };
    let mut series = Vec::new();
    for (k, m) in a.modes.iter().enumerate() {
        let dx0 = k as f64 * pitch;
        let motion = node_motion(g, &m.shape);
        let big = motion.iter().map(|(x, z)| x.hypot(*z)).fold(0.0, f64::max);
        let scale = if big > 0.0 { AMPLITUDE * size / big } else { 0.0 };
        let mut moved = Series {
            label: format!("mode {}: {:.3} Hz", m.mode, m.frequency_hz),
            style: Style::Segments,
            origin: origin_kind,
            ..Series::default()
        };
        for &(p, q) in &lines {
            for n in [p, q] {
                let (x, z) = (g.nodes[n].x_m + dx0, g.nodes[n].z_m);
                let (mx, mz) = (scale * motion[n].0, scale * motion[n].1);
                rest.points.push((x, z));
                moved.points.push((x + mx, z + mz));
                moved.motion.push((mx, mz));
            }
        }
        series.push(moved);
    }
    series.insert(0, rest);
    let direction_note = if g.channels.iter().all(|c| matches!(c.direction, Direction::PlusX | Direction::MinusX)) {
        "lateral"
    } else {
        "in-plane"
    };
    Ok(Figure {
        name: name.to_string(),
        title: title.to_string(),
        x_label: format!(
            "across (m), the modes side by side {:.3} m apart; {direction_note} shapes drawn to {:.0} % of the height",
            pitch,
            100.0 * AMPLITUDE
        ),
        y_label: "height (m)".into(),
        series,
        ..Figure::default()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use identification::ModeRow;

    const STICK: &str = r#"
[[node]]
name = "base"
x_m = 0.0
z_m = 0.0
[[node]]
name = "top"
x_m = 0.0
z_m = 2.0
[[line]]
from = "base"
to = "top"
[[channel]]
name = "*top*"
nodes = ["top"]
direction = "-x"
"#;

    fn analysis(shape: Vec<(String, f64, f64)>) -> Analysis {
        let row = ModeRow {
            mode: 1,
            frequency_hz: 2.0,
            damping_percent: 1.0,
            frequency_sd_hz: None,
            damping_sd_percent: None,
            estimates: None,
            mpc: 1.0,
            mpd_deg: 0.0,
            contribution: 1.0,
            local_share: 1.0,
            stable_links: 3,
            order: 2,
            shape,
            shape_sd: Vec::new(),
        };
        Analysis { modes: vec![row.clone(), ModeRow { mode: 2, ..row }], ..Analysis::default() }
    }

    #[test]
    fn a_channel_moves_its_nodes_along_its_direction_and_the_base_stays() {
        let g = GeometryFile::parse(STICK, "stick.toml").unwrap();
        let a = analysis(vec![("s:top_x".into(), 0.5, 0.1)]);
        let f = shape_figure("f", "t", &a, &g, "stick.toml").unwrap();
        // Mode 1: the top moves by -x at the drawing's amplitude (a quarter
        // of the 2 m height), the base not at all; mode 2 is drawn a pitch
        // (width 0 + 3 x 0.25 x 2 m) to the right.
        let m1 = &f.series[1];
        assert_eq!(m1.motion, vec![(0.0, 0.0), (-0.5, 0.0)]);
        assert_eq!(m1.points, vec![(0.0, 0.0), (-0.5, 2.0)]);
        assert_eq!(f.series[2].points[0], (1.5, 0.0));
        assert_eq!(f.series[0].points.len(), 4, "the rest drawn under each mode");
        let e = shape_figure("f", "t", &analysis(vec![("other".into(), 1.0, 0.0)]), &g, "stick.toml").unwrap_err();
        assert!(e.to_string().contains("stick.toml") && e.to_string().contains("other"), "{e}");
    }
}
