//! Where a test's channels sit on the structure, so that its mode shapes
//! can be drawn on it: nodes in the elevation plane (x across, z up, in
//! metres), the lines between them, and for each channel (a glob on its
//! name, as `identify --channels` takes) the nodes it moves and the
//! direction it measures. A planar drawing: a channel measures along x or
//! z of the elevation, signed.
//!
//! ```toml
//! [[node]]
//! name = "floor1"
//! x_m = 0.0
//! z_m = 0.19
//!
//! [[line]]
//! from = "ground"
//! to = "floor1"
//!
//! [[channel]]
//! name = "*floor1*"
//! nodes = ["floor1"]
//! direction = "x"
//! ```

use serde::Deserialize;

use crate::ParamError;

/// A node of the drawing.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Node {
    /// Its name, unique in the file.
    pub name: String,
    /// Across the elevation, m.
    pub x_m: f64,
    /// Up, m.
    pub z_m: f64,
}

/// A line drawn between two nodes (a column, a floor).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Line {
    /// One end's node.
    pub from: String,
    /// The other's.
    pub to: String,
}

/// The direction a channel measures in the elevation plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
pub enum Direction {
    /// Along +x.
    #[serde(rename = "x")]
    PlusX,
    /// Along -x.
    #[serde(rename = "-x")]
    MinusX,
    /// Along +z.
    #[serde(rename = "z")]
    PlusZ,
    /// Along -z.
    #[serde(rename = "-z")]
    MinusZ,
}

impl Direction {
    /// The unit vector (x, z).
    pub fn unit(self) -> (f64, f64) {
        match self {
            Direction::PlusX => (1.0, 0.0),
            Direction::MinusX => (-1.0, 0.0),
            Direction::PlusZ => (0.0, 1.0),
            Direction::MinusZ => (0.0, -1.0),
        }
    }
}

/// Which nodes a channel moves, and along what.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelPlace {
    /// A glob on the channel's name (`*`, `?`, `[..]`, `{a,b}`).
    pub name: String,
    /// The nodes it moves (a floor's sensor moves the floor's nodes).
    pub nodes: Vec<String>,
    /// What it measures.
    pub direction: Direction,
}

/// A geometry file, checked: unique node names, finite coordinates, every
/// line and channel naming nodes that exist.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometryFile {
    /// The nodes.
    #[serde(rename = "node")]
    pub nodes: Vec<Node>,
    /// The lines between them.
    #[serde(rename = "line", default)]
    pub lines: Vec<Line>,
    /// Where each channel sits.
    #[serde(rename = "channel")]
    pub channels: Vec<ChannelPlace>,
}

impl GeometryFile {
    /// Parses and checks a geometry file's text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<GeometryFile, ParamError> {
        let g: GeometryFile = toml::from_str(text)
            .map_err(|e| ParamError::Toml { origin: origin.to_string(), message: e.to_string() })?;
        g.check().map_err(|e| e.in_file(origin))?;
        Ok(g)
    }

    /// The index of the node `name`.
    pub fn node(&self, name: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.name == name)
    }

    fn check(&self) -> Result<(), ParamError> {
        let invalid = |field: String, reason: String| ParamError::Invalid { field, reason };
        if self.nodes.is_empty() || self.channels.is_empty() {
            return Err(invalid("node".into(), "a geometry needs at least one [[node]] and one [[channel]]".into()));
        }
        for (i, n) in self.nodes.iter().enumerate() {
            if !(n.x_m.is_finite() && n.z_m.is_finite() && n.x_m.abs() < 1e6 && n.z_m.abs() < 1e6) {
                return Err(invalid(format!("node[{i}]"), format!("`{}`: coordinates must be finite metres", n.name)));
            }
            if self.nodes[..i].iter().any(|m| m.name == n.name) {
                return Err(invalid(format!("node[{i}].name"), format!("`{}` is named twice", n.name)));
            }
        }
        let known = |field: String, name: &str| -> Result<(), ParamError> {
            if self.node(name).is_some() {
                Ok(())
            } else {
                let all: Vec<&str> = self.nodes.iter().map(|n| n.name.as_str()).collect();
                Err(invalid(field, format!("no node `{name}`; the nodes are {}", all.join(", "))))
            }
        };
        for (i, l) in self.lines.iter().enumerate() {
            known(format!("line[{i}].from"), &l.from)?;
            known(format!("line[{i}].to"), &l.to)?;
        }
        for (i, c) in self.channels.iter().enumerate() {
            if c.nodes.is_empty() {
                return Err(invalid(format!("channel[{i}].nodes"), format!("`{}` moves no node", c.name)));
            }
            for (k, n) in c.nodes.iter().enumerate() {
                known(format!("channel[{i}].nodes[{k}]"), n)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FRAME: &str = r#"
[[node]]
name = "ground"
x_m = 0.0
z_m = 0.0
[[node]]
name = "top"
x_m = 0.0
z_m = 0.2
[[line]]
from = "ground"
to = "top"
[[channel]]
name = "a*"
nodes = ["top"]
direction = "-x"
"#;

    #[test]
    fn a_frame_parses_and_its_mistakes_are_named() {
        let g = GeometryFile::parse(FRAME, "g.toml").unwrap();
        assert_eq!(g.channels[0].direction.unit(), (-1.0, 0.0));
        let bad = FRAME.replace("to = \"top\"", "to = \"roof\"");
        let e = GeometryFile::parse(&bad, "g.toml").unwrap_err().to_string();
        assert!(e.contains("g.toml") && e.contains("line[0].to") && e.contains("no node `roof`"), "{e}");
        let e = GeometryFile::parse(&FRAME.replace("\"-x\"", "\"y\""), "g.toml").unwrap_err().to_string();
        assert!(e.contains("g.toml") && e.contains("direction"), "{e}");
        let e = GeometryFile::parse(&FRAME.replace("z_m = 0.2", "z_m = nan"), "g.toml").unwrap_err().to_string();
        assert!(e.contains("node[1]") && e.contains("finite"), "{e}");
        let twice = FRAME.replace("name = \"top\"", "name = \"ground\"");
        let e = GeometryFile::parse(&twice, "g.toml").unwrap_err().to_string();
        assert!(e.contains("named twice"), "{e}");
    }
}
