//! Units as laboratories write them, and their conversion to SI: the one
//! table every reader of a channel's unit goes through.
//!
//! A channel's samples are kept in SI (`m/s^2`, `m/s`, `m`, `N`, `V`, `s`);
//! a file written in g, mm/s^2, kN, lbf, ms, ... is converted on reading,
//! and the conversion is named (`acc [g] -> m/s^2 x 9.80665`) so a reader
//! of the output sees what was done. The factors are exact by definition:
//! the standard gravity (CGPM 1901), the inch (0.0254 m, 1959) and the
//! pound-force (0.45359237 kg x 9.80665 m/s^2).

/// Standard gravity, m/s^2 (3rd CGPM, 1901).
pub const STANDARD_GRAVITY_M_S2: f64 = 9.80665;

/// The units a channel may be written in: (as written, SI unit, factor to SI).
pub const LAB_UNITS: &[(&str, &str, f64)] = &[
    ("m/s^2", "m/s^2", 1.0),
    ("g", "m/s^2", STANDARD_GRAVITY_M_S2),
    ("mm/s^2", "m/s^2", 1e-3),
    ("cm/s^2", "m/s^2", 1e-2),
    ("gal", "m/s^2", 1e-2),
    ("in/s^2", "m/s^2", 0.0254),
    ("ft/s^2", "m/s^2", 0.3048),
    ("m/s", "m/s", 1.0),
    ("mm/s", "m/s", 1e-3),
    ("cm/s", "m/s", 1e-2),
    ("um/s", "m/s", 1e-6),
    ("in/s", "m/s", 0.0254),
    ("m", "m", 1.0),
    ("mm", "m", 1e-3),
    ("cm", "m", 1e-2),
    ("um", "m", 1e-6),
    ("in", "m", 0.0254),
    ("N", "N", 1.0),
    ("kN", "N", 1e3),
    ("lbf", "N", 0.453_592_37 * STANDARD_GRAVITY_M_S2),
    ("kip", "N", 453.592_37 * STANDARD_GRAVITY_M_S2),
    ("V", "V", 1.0),
    ("mV", "V", 1e-3),
    ("s", "s", 1.0),
    ("ms", "s", 1e-3),
    ("us", "s", 1e-6),
];

/// A unit's spelling reduced to the table's: spaces dropped, `²` and a
/// trailing `s2` read as `^2`, `µ`/`μ` as `u`, `sec` as `s`.
fn normalise(unit: &str) -> String {
    let mut u: String = unit.chars().filter(|c| !c.is_whitespace()).collect();
    u = u.replace('²', "^2").replace(['µ', 'μ'], "u").replace("**", "^").replace("sec", "s");
    if u.ends_with("/s2") {
        u.insert(u.len() - 1, '^');
    }
    u
}

/// The SI unit and factor of `unit` as written, or None for a unit not in
/// [`LAB_UNITS`]. Case matters where it changes the unit (`mm` is not `Mm`),
/// except that `G` is accepted for g and `n` is not N.
pub fn to_si(unit: &str) -> Option<(&'static str, f64)> {
    let u = normalise(unit);
    let u = if u == "G" { "g".to_string() } else { u };
    LAB_UNITS.iter().find(|(w, _, _)| *w == u).map(|(_, si, f)| (*si, *f))
}

/// The units accepted, as an error lists them.
pub fn accepted() -> String {
    LAB_UNITS.iter().map(|(w, _, _)| format!("`{w}`")).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spellings_reach_their_si_unit() {
        assert_eq!(to_si("g"), Some(("m/s^2", 9.80665)));
        assert_eq!(to_si("m/s²"), Some(("m/s^2", 1.0)));
        assert_eq!(to_si("mm/s2"), Some(("m/s^2", 1e-3)));
        assert_eq!(to_si(" kN "), Some(("N", 1e3)));
        assert_eq!(to_si("µs"), Some(("s", 1e-6)));
        assert!((to_si("lbf").unwrap().1 - 4.448_221_615_260_5).abs() < 1e-12);
        assert_eq!(to_si("furlong"), None);
        assert_eq!(to_si("n"), None);
    }
}
