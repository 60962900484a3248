//! Closed-loop poles: the roots of χ(x) = D(x)(1 + L(x)), D = Π(x − p_j) over the
//! open-loop poles, by Aberth–Ehrlich simultaneous iteration started beside the
//! open-loop poles. χ'/χ = D'/D + L'/(1 + L) comes with L from the pole–residue
//! form of the plant (one division per mode gives its term of L, L' and D'/D)
//! and the product form of the controller, so one iteration over all n roots is
//! O(n²) with no matrix and no expanded polynomial (whose coefficients would lose
//! the lightly damped modes). Lightly coupled modes start next to their own
//! closed-loop poles and converge in a few steps.

use super::C64;
use crate::error::{CoreError, Result};

/// Iteration limit of the simultaneous iteration.
const MAX_ITER: usize = 400;

/// The roots of D(x)(1 + L(x)), `eval(x)` = (L, L', D'/D), `ol` the open-loop
/// poles (degree n = ol.len(); L must be strictly proper). `scale` is the size
/// of the problem (largest |p| or 1), used for roots at the origin.
pub fn closed_loop_poles(ol: &[C64], eval: impl Fn(C64) -> [C64; 3], scale: f64) -> Result<Vec<C64>> {
    let n = ol.len();
    let mut x: Vec<C64> = ol
        .iter()
        .enumerate()
        .map(|(j, &p)| {
            // Distinct starts beside every pole (the golden angle keeps repeated poles apart).
            let r = 1e-3 * (p.norm() + 1e-2 * scale) * (1.0 + 0.1 * j as f64 / n as f64);
            p + C64::from_polar(r, 0.5 + 2.399_963_229_728_653 * j as f64)
        })
        .collect();
    let mut done = vec![false; n];
    let mut last = vec![f64::INFINITY; n];
    let tiny = 1e-15 * scale;
    for _ in 0..MAX_ITER {
        let mut all = true;
        for k in 0..n {
            if done[k] {
                continue;
            }
            all = false;
            let xk = x[k];
            let [l, dl, logd] = eval(xk);
            let one = l + 1.0;
            if one.norm_sqr() == 0.0 {
                done[k] = true;
                continue;
            }
            let ratio = logd + dl / one;
            if !(ratio.re.is_finite() && ratio.im.is_finite()) || ratio.norm_sqr() == 0.0 {
                // On an open-loop pole: step aside.
                x[k] = xk + C64::new(tiny.max(1e-300), tiny.max(1e-300));
                continue;
            }
            let newton = ratio.inv();
            let mut rep = C64::new(0.0, 0.0);
            for (j, &xj) in x.iter().enumerate() {
                if j != k {
                    rep += (xk - xj).inv();
                }
            }
            let step = newton / (C64::new(1.0, 0.0) - newton * rep);
            let size = step.norm();
            x[k] = xk - step;
            // Converged at rounding level, or stalled there (the step stops shrinking).
            let floor = 4.0 * f64::EPSILON * x[k].norm() + tiny;
            if size <= floor || (size <= 1e-10 * (x[k].norm() + scale * 1e-6) && size >= 0.5 * last[k]) {
                done[k] = true;
            }
            last[k] = size;
        }
        if all {
            return Ok(x);
        }
    }
    if last.iter().zip(&x).all(|(&s, xi)| s <= 1e-8 * (xi.norm() + scale * 1e-6)) {
        return Ok(x);
    }
    Err(CoreError::NoConvergence { what: "closed-loop poles (Aberth iteration)".into(), iterations: MAX_ITER })
}
