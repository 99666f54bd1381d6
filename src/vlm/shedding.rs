//! Where the newest shed vortex line lies: the seam between the bound lattice and the wake.
//!
//! The lattice lumps each panel's vorticity on its quarter-panel line and imposes flow tangency at
//! the three-quarter point (the lumped-vortex rule). Between panels of equal length l every
//! control point then lies midway between two vortex lines, and a smooth vortex sheet is
//! represented consistently: the discrete induced velocity tends to the principal-value integral.
//! Behind the trailing edge the wake carries vortex lines one step of travel s = U dt apart, the
//! first of them (the shed vortex) at the bound lattice's last ring line. The last control point
//! must see a vortex sheet that crosses the trailing edge unchanged as the same smooth sheet, so
//! the regularized sums of 1 / distance over the bound lines ahead and the wake lines behind have
//! to balance:
//!
//! ```text
//! sum_{m >= 0} 1 / (m + 1/2)  (bound lines, spacing l)  =  sum_{k >= 0} 1 / (k + x)  (wake lines,
//! spacing s, the first one x s behind the control point),   i.e.  digamma(x) = digamma(1/2) + ln(l / s)
//! ```
//!
//! For s = l, x = 1/2: the shed vortex a quarter panel behind the trailing edge, where the
//! quarter-panel shifted rings put it. For l < s < 5 l it lies 0.25 to 0.26 s behind the trailing
//! edge (Katz & Plotkin's shed vortex at about 0.25 U dt), for longer steps a smaller fraction
//! (about s / (ln(s / l) + 1.4) behind the control point). For s < l the line moves forward, to the
//! trailing edge itself at s = l / 4 and ahead of it below that (0.14 l behind the control point
//! as s -> 0). A line held a quarter panel behind the trailing edge whatever the step makes the
//! trailing-edge region inconsistent, and the lattice's unsteady pitching moment then converges to
//! a wrong value (+10 % at half-panel steps) as the chord is refined.

/// digamma(1/2) = -gamma_Euler - 2 ln 2.
const DIGAMMA_HALF: f64 = -1.963_510_026_021_423_5;

/// The digamma function psi(x) = d ln Gamma(x) / dx for x > 0 (absolute error below 1e-13):
/// upward recurrence to x >= 16, then the asymptotic series.
fn digamma(mut x: f64) -> f64 {
    let mut shift = 0.0;
    while x < 16.0 {
        shift -= 1.0 / x;
        x += 1.0;
    }
    let inv2 = 1.0 / (x * x);
    let series = inv2 * (1.0 / 12.0 - inv2 * (1.0 / 120.0 - inv2 * (1.0 / 252.0 - inv2 / 240.0)));
    shift + x.ln() - 0.5 / x - series
}

/// Distance (m) of the newest shed vortex line behind the last control point of a chordwise
/// strip, along the strip's last panel: x s with digamma(x) = digamma(1/2) + ln(l / s), for the
/// last panel length `panel_length_m` (l) and the travel of the free stream over one time step
/// `travel_m` (s = U dt). Both must be positive; equals l / 2 (the quarter-panel line behind the
/// trailing edge) when s = l.
pub fn shed_line_distance(panel_length_m: f64, travel_m: f64) -> f64 {
    let target = DIGAMMA_HALF + (panel_length_m / travel_m).ln();
    // digamma is increasing on (0, inf): bisect in log space between brackets that hold for any
    // ratio a double can express.
    let (mut lo, mut hi) = (1e-300_f64.ln(), 1e300_f64.ln());
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if digamma(mid.exp()) < target {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-15 {
            break;
        }
    }
    travel_m * (0.5 * (lo + hi)).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digamma_matches_known_values() {
        let euler = 0.577_215_664_901_532_9;
        assert!((digamma(1.0) + euler).abs() < 1e-13);
        assert!((digamma(0.5) - DIGAMMA_HALF).abs() < 1e-13);
        assert!((digamma(2.0) - (1.0 - euler)).abs() < 1e-13);
        // psi(x + 1) = psi(x) + 1 / x
        for x in [0.013, 0.37, 3.3, 41.0] {
            assert!((digamma(x + 1.0) - digamma(x) - 1.0 / x).abs() < 1e-11 * (1.0 + 1.0 / x));
        }
    }

    #[test]
    fn shed_line_follows_the_step() {
        let l = 0.125;
        // One panel per step: a quarter panel behind the trailing edge (l / 2 behind the control
        // point, which is l / 4 ahead of the trailing edge).
        assert!((shed_line_distance(l, l) - 0.5 * l).abs() < 1e-14);
        // A quarter panel per step: exactly on the trailing edge (digamma(1) = digamma(1/2) + ln 4).
        assert!((shed_line_distance(l, 0.25 * l) - 0.25 * l).abs() < 1e-14);
        // Longer steps: Katz & Plotkin's quarter of the step behind the trailing edge.
        for (ratio, fraction) in [(2.0, 0.262_275), (4.0, 0.250_467)] {
            let s = ratio * l;
            let behind_te = shed_line_distance(l, s) - 0.25 * l;
            assert!((behind_te / s - fraction).abs() < 1e-5, "{}", behind_te / s);
        }
        // Short steps: ahead of the trailing edge, never ahead of the control point.
        let d = shed_line_distance(l, 1e-6 * l);
        assert!(d > 0.14 * l && d < 0.141 * l, "{}", d / l);
    }
}
