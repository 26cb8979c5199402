//! The scalar tests of event detection in [`super`]: whether a surface may
//! be crossed on a sub-step (the cubic through the sub-step's ends, with a
//! margin for what it misses of g), and where a crossing is on the Taylor
//! polynomial of a piece (bracketed on a grid, refined by safeguarded
//! Newton). They see numbers, not regions.

/// How near (as a fraction of g's variation and slopes over a sub-step)
/// the cubic through a sub-step's ends may come to a surface before a
/// crossing is suspected: with rho L <= 1 the cubic is off g by at most
/// (rho L)^4 / 384 = 0.26 % of that, so 1 % leaves a factor of four.
pub(super) const SUBSTEP_MARGIN: f64 = 0.01;

/// Whether g may rise above `resolution` on a sub-step with values g0, g1
/// and slopes (per unit of the sub-step) d0, d1 at its ends.
///
/// Inlined into the checks of every step: most calls end at the first two
/// tests, and the call would cost a third of them.
#[inline(always)]
pub(super) fn crossing_suspected(g0: f64, d0: f64, g1: f64, d1: f64, resolution: f64, fraction: f64) -> bool {
    if g1 > resolution {
        return true;
    }
    let margin = fraction * ((g1 - g0).abs() + d0.abs() + d1.abs());
    // The cubic's derivative terms weigh at most 4/27 each: most
    // sub-steps are cleared without locating its maximum.
    if g0.max(g1) + 4.0 / 27.0 * (d0.abs() + d1.abs()) <= -margin {
        return false;
    }
    hermite_max(g0, d0, g1, d1) > -margin
}

/// The largest value on [0, 1] of the cubic with values g0, g1 and
/// derivatives d0, d1 (per unit of s) at its ends.
#[inline(never)]
fn hermite_max(g0: f64, d0: f64, g1: f64, d1: f64) -> f64 {
    // H(s) = a s^3 + b s^2 + d0 s + g0.
    let a = 2.0 * g0 + d0 - 2.0 * g1 + d1;
    let b = -3.0 * g0 - 2.0 * d0 + 3.0 * g1 - d1;
    let h = |s: f64| ((a * s + b) * s + d0) * s + g0;
    let mut best = g0.max(g1);
    // H'(s) = 3 a s^2 + 2 b s + d0.
    let (qa, qb, qc) = (3.0 * a, 2.0 * b, d0);
    let mut consider = |s: f64| {
        if (0.0..=1.0).contains(&s) {
            best = best.max(h(s));
        }
    };
    if qa.abs() > 1e-300 {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let sq = disc.sqrt();
            consider((-qb + sq) / (2.0 * qa));
            consider((-qb - sq) / (2.0 * qa));
        }
    } else if qb.abs() > 1e-300 {
        consider(-qc / qb);
    }
    best
}

/// The first s in (0, 1] where the polynomial sum c_k s^k rises above
/// `resolution` (crossing zero there), refined to a relative 1e-15.
pub(super) fn first_root(c: &[f64], resolution: f64) -> Option<f64> {
    // On [0, 1], p(s) <= c_0 + sum of the positive c_k (k >= 1): a piece
    // that cannot reach the surface is passed over without the bracketing
    // below. The bound is lowered by what round-off can add to the
    // bracketing values (under 2 n eps sum |c_k| each, n terms), so it
    // passes over only what the bracketing would find no root in: the same
    // answer either way.
    let (mut reach, mut size) = (c.first().copied().unwrap_or(0.0), 0.0f64);
    for ck in c {
        size += ck.abs();
    }
    for ck in c.iter().skip(1) {
        reach += ck.max(0.0);
    }
    if reach + 4.0 * c.len() as f64 * f64::EPSILON * size <= resolution {
        return None;
    }
    bracketed_root(c, resolution)
}

/// [`first_root`] without the bound: bracketed on 16 points, refined by
/// safeguarded Newton.
fn bracketed_root(c: &[f64], resolution: f64) -> Option<f64> {
    // p(s) and p'(s) in one Horner pass.
    let p_and_slope = |s: f64| {
        let (mut v, mut d) = (0.0, 0.0);
        for ck in c.iter().rev() {
            d = d * s + v;
            v = v * s + ck;
        }
        (v, d)
    };
    const N: usize = 16;
    // The bracketing values at all N points at once (N independent Horner
    // sums, each in p's own order: the same values as p(s)).
    let mut at = [0.0f64; N];
    for ck in c.iter().rev() {
        for (i, v) in at.iter_mut().enumerate() {
            *v = *v * ((i + 1) as f64 / N as f64) + ck;
        }
    }
    let first = at.iter().position(|v| *v > resolution)?;
    let (mut lo, mut hi) = (first as f64 / N as f64, (first + 1) as f64 / N as f64);
    let (p_lo, p_hi) = (if first == 0 { c[0] } else { at[first - 1] }, at[first]);
    if p_lo >= 0.0 {
        return Some(lo);
    }
    // Safeguarded Newton on [lo, hi], p(lo) < 0 < p(hi), from the secant's point.
    let secant = lo + (hi - lo) * (-p_lo / (p_hi - p_lo));
    let mut s = if secant > lo && secant < hi { secant } else { 0.5 * (lo + hi) };
    for _ in 0..100 {
        let (v, d) = p_and_slope(s);
        if v == 0.0 {
            return Some(s);
        }
        if v < 0.0 {
            lo = s;
        } else {
            hi = s;
        }
        if hi - lo <= 1e-15 * hi.max(1e-300) {
            break;
        }
        let newton = s - v / d;
        s = if d != 0.0 && newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
    }
    Some(hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_max_of_a_parabola() {
        // g = -1 + 4 s (1 - s): max 0 at s = 1/2.
        let m = hermite_max(-1.0, 4.0, -1.0, -4.0);
        assert!(m.abs() < 1e-15, "{m}");
    }

    #[test]
    fn first_root_of_a_quadratic_to_round_off() {
        // (s - 0.3)(s + 1): root 0.3.
        let c = [-0.3, 0.7, 1.0];
        let r = first_root(&c, 1e-14).unwrap();
        assert!((r - 0.3).abs() < 1e-15, "{r}");
        assert_eq!(first_root(&[-1.0, 0.5], 1e-14), None);
    }

    #[test]
    fn first_root_passes_over_only_what_has_no_root() {
        // Below the level all along: no root, by the bound.
        assert_eq!(first_root(&[-1.0, 0.3, -0.2, 0.6], 1e-14), None);
        // The bound says it may reach (-1 + 0.7 + 0.6 > 0), and it does:
        // -1 + 0.7 s - 0.2 s^2 + 0.6 s^3 at s = 1 is 0.1.
        let r = first_root(&[-1.0, 0.7, -0.2, 0.6], 1e-14).unwrap();
        let p = -1.0 + 0.7 * r - 0.2 * r * r + 0.6 * r * r * r;
        assert!(p.abs() < 1e-14 && r > 0.9, "{r}");
        // A bound just above the level: the bracketing decides (no root).
        assert_eq!(first_root(&[-1.0, 0.6, -0.5, 0.5], 1e-14), None);
    }

    #[test]
    fn the_bound_changes_no_answer() {
        // Polynomials near the level (a constant term small against the
        // others) in many shapes: with and without the bound, the same bits.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let (mut passed_over, mut roots) = (0, 0);
        for n in 1..20 {
            for _ in 0..500 {
                let mut c: Vec<f64> = (0..n).map(|k| next() / (1 + k * k) as f64).collect();
                c[0] = -c[0].abs() * 1e-3f64.powf(next() + 0.5);
                let resolution = 1e-14 * c.iter().map(|v| v.abs()).sum::<f64>();
                let (got, reference) = (first_root(&c, resolution), bracketed_root(&c, resolution));
                assert_eq!(got.map(f64::to_bits), reference.map(f64::to_bits), "{c:?}");
                roots += usize::from(got.is_some());
                passed_over += usize::from(got.is_none());
            }
        }
        // Both outcomes are exercised.
        assert!(roots > 1000 && passed_over > 1000, "{roots} roots, {passed_over} without");
    }
}
