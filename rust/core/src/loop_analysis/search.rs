//! One-dimensional searches on the frequency axis: a bracketed root (Illinois
//! false position) and a bracketed minimum (Brent's parabolic method).

use crate::brent::{self, Start};
use std::convert::Infallible;

/// A root of `f` in [a, b] where f(a), f(b) have opposite signs, to about
/// `rtol`·|b| in the abscissa.
pub fn root(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, mut fa: f64, mut fb: f64, rtol: f64) -> f64 {
    let mut side = 0i8;
    for _ in 0..100 {
        if (b - a).abs() <= rtol * b.abs().max(a.abs()) {
            break;
        }
        let mut c = (a * fb - b * fa) / (fb - fa);
        if !(c > a.min(b) && c < a.max(b)) {
            c = 0.5 * (a + b);
        }
        let fc = f(c);
        if fc == 0.0 {
            return c;
        }
        if (fc > 0.0) == (fb > 0.0) {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    if fa.abs() < fb.abs() {
        a
    } else {
        b
    }
}

/// The minimum of `f` on [a, b] from the interior point `x0` (f(x0) below both
/// ends, or the best grid point) with f(x0) = `fx0` (known already: not
/// evaluated again), to about `rtol`·|x| (Brent's method, at most 60 steps).
pub fn minimum(f: impl Fn(f64) -> f64, a: f64, b: f64, (x0, fx0): (f64, f64), rtol: f64) -> (f64, f64) {
    let found: Result<(f64, f64), Infallible> = brent::minimize(
        &mut (),
        |_, x| Ok(f(x)),
        a,
        b,
        Start::Known { x: x0, fx: fx0 },
        |x| rtol * x.abs() + 1e-300,
        60,
    );
    match found {
        Ok(min) => min,
        Err(never) => match never {},
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn root_of_a_cubic_and_minimum_of_a_quartic() {
        let f = |x: f64| x * x * x - 2.0;
        let r = root(f, 0.0, 3.0, f(0.0), f(3.0), 1e-14);
        assert!((r - 2f64.cbrt()).abs() < 1e-12);
        let q = |x: f64| (x - 1.3).powi(4) + 0.5;
        let (x, fx) = minimum(q, 0.0, 3.0, (1.0, q(1.0)), 1e-10);
        assert!((x - 1.3).abs() < 1e-2 && (fx - 0.5).abs() < 1e-8);
    }
}
