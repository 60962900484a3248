//! Crossings and minima on the frequency grid, refined between grid points.
//!
//! A crossing is a sign change of a smooth function between grid points, or a
//! pair of them hidden between three grid points of one sign whose middle one
//! is closest to zero (a loop whose phase dips just past −180° and back, a gain
//! that touches 0 dB): Brent's method on that bracket says whether the function
//! changes sign inside, and the two roots are refined on either side.

use super::{abs, search, Loop, C64};

/// (margin, frequency rad/s) pairs.
type Margins = Vec<(f64, f64)>;

/// Gain margins at phase crossovers (arg L = −180°: Im L = 0, Re L < 0) and
/// phase margins at gain crossovers (|L| = 1): (dB or deg, rad/s), ascending.
pub(super) fn crossings(lp: &Loop<'_>, grid: &[f64], values: &[C64]) -> (Margins, Margins) {
    let mag = |w: f64| 0.5 * lp.response(w).norm_sqr().ln();
    let mags: Vec<f64> = values.iter().map(|l| 0.5 * l.norm_sqr().ln()).collect();
    let pm = roots(&mag, grid, &mags, 1.0)
        .into_iter()
        .map(|w| (lp.response(w).arg().to_degrees().rem_euclid(360.0) - 180.0, w))
        .collect();
    // sin arg L: bounded and smooth. At π/T the response is real: that end is
    // taken on its own, not as a sign change.
    let sine = |w: f64| {
        let l = lp.response(w);
        l.im / abs(l)
    };
    let end = if lp.period.is_some() { grid.len() - 1 } else { grid.len() };
    let sines: Vec<f64> = values[..end].iter().map(|&l| l.im / abs(l)).collect();
    let mut gm: Margins = roots(&sine, &grid[..end], &sines, 0.3)
        .into_iter()
        .filter_map(|w| {
            let l = lp.response(w);
            (l.re < 0.0).then(|| (-20.0 * l.norm().log10(), w))
        })
        .collect();
    if lp.period.is_some() && values[grid.len() - 1].re < 0.0 {
        gm.push((-20.0 * values[grid.len() - 1].norm().log10(), grid[grid.len() - 1]));
    }
    (gm, pm)
}

/// Roots of `f` (sampled as `vals` on `grid`): sign changes, and hidden pairs
/// where the middle of three values is within `near` of zero (a dip across zero
/// between grid points needs the function that close on the grid: 1 is 8.7 dB
/// of gain, 0.3 is 17° of phase).
fn roots(f: &impl Fn(f64) -> f64, grid: &[f64], vals: &[f64], near: f64) -> Vec<f64> {
    let mut out = Vec::new();
    for i in 0..grid.len().saturating_sub(1) {
        let (a, b) = (vals[i], vals[i + 1]);
        if a.is_finite() && b.is_finite() && ((a > 0.0 && b < 0.0) || (a < 0.0 && b > 0.0)) {
            out.push(search::root(f, grid[i], grid[i + 1], a, b, 1e-14));
        }
    }
    for i in 1..grid.len().saturating_sub(1) {
        let (a, b, c) = (vals[i - 1], vals[i], vals[i + 1]);
        let one_sign = (a > 0.0 && b > 0.0 && c > 0.0) || (a < 0.0 && b < 0.0 && c < 0.0);
        if one_sign && b.abs() < near && b.abs() <= a.abs() && b.abs() <= c.abs() {
            let s = b.signum();
            let (x, fx) = search::minimum(|w| s * f(w), grid[i - 1], grid[i + 1], (grid[i], s * b), 1e-12);
            if fx < 0.0 {
                out.push(search::root(f, grid[i - 1], x, a, s * fx, 1e-14));
                out.push(search::root(f, x, grid[i + 1], s * fx, c, 1e-14));
            }
        }
    }
    out.sort_by(f64::total_cmp);
    out
}

/// The minimum of a margin m(L(ω)) over the grid, refined by Brent's method around
/// the best grid point and around every frequency of `near` (the crossings, where a
/// near-critical loop's closest approach to −1 can be narrower than the grid):
/// (m, frequency). `g(L)` and `f(ω)` give m²: smooth as a parabola at a minimum
/// where m itself, a distance, has a hyperbola's point, so that Brent's parabolic
/// steps close in on it at once.
pub(super) fn minimise(
    grid: &[f64],
    values: &[C64],
    near: &[f64],
    g: impl Fn(C64) -> f64,
    f: impl Fn(f64) -> f64,
) -> (f64, f64) {
    let n = grid.len();
    let (mut best, mut at) = (f64::INFINITY, 0usize);
    for (i, &l) in values.iter().enumerate() {
        let v = g(l);
        if v < best {
            (best, at) = (v, i);
        }
    }
    let mut found = (best, grid[at]);
    let refine = |found: &mut (f64, f64), lo: usize, hi: usize, start: (f64, f64)| {
        let (a, b) = (grid[lo], grid[hi]);
        if a < b {
            let (w, v) = search::minimum(&f, a, b, start, 1e-10);
            if v < found.0 {
                *found = (v, w);
            }
        }
    };
    refine(&mut found, at.saturating_sub(1), (at + 1).min(n - 1), (grid[at], best));
    for &w in near {
        // Only where the crossing itself comes closer than the best so far.
        let fw = f(w);
        if fw < found.0 {
            let i = grid.partition_point(|&x| x < w);
            refine(&mut found, i.saturating_sub(2), (i + 1).min(n - 1), (w, fw));
        }
    }
    (found.0.sqrt(), found.1)
}
