//! Closed-loop poles: the roots of χ(x) = D(x)(1 + L(x)), D = Π(x − p_j) over the
//! open-loop poles, by Aberth–Ehrlich simultaneous iteration started beside the
//! open-loop poles. χ'/χ = D'/D + L'/(1 + L) comes with L from the pole–residue
//! form of the plant (one division per mode gives its term of L, L' and D'/D)
//! and the product form of the controller, so one iteration over all n roots is
//! O(n²) with no matrix and no expanded polynomial (whose coefficients would lose
//! the lightly damped modes). Lightly coupled modes start next to their own
//! closed-loop poles and converge in a few steps.
//!
//! χ has real coefficients, so its roots are real or come in conjugate pairs.
//! When the open-loop poles do (every complex pole's conjugate is among them),
//! the iteration runs on one root of each pair and on the real roots, the other
//! half mirrored: half the evaluations of L for the same steps. A pair of
//! conjugate starts cannot end as two real roots, nor a real start leave the
//! axis: when that half iteration does not converge every root by the same test,
//! the full iteration runs from its own starts.

use super::{abs, recip, C64};
use crate::error::{CoreError, Result};

/// Iteration limit of the simultaneous iteration.
const MAX_ITER: usize = 400;
/// Iteration limit of the conjugate-symmetric iteration before the full one takes over.
const MAX_ITER_SYMMETRIC: usize = 100;
/// Relative distance within which two poles are taken as conjugate (or one as real).
const PAIR_TOL: f64 = 8.0 * f64::EPSILON;
/// The golden angle (rad): it keeps the starts beside repeated poles apart.
const GOLDEN_ANGLE: f64 = 2.399_963_229_728_653;

/// The roots of D(x)(1 + L(x)), `eval(x)` = (L, L', D'/D), `ol` the open-loop
/// poles (degree n = ol.len(); L must be strictly proper). `scale` is the size
/// of the problem (largest |p| or 1), used for roots at the origin. Roots are
/// in the order of `ol`: root j started beside pole j.
pub fn closed_loop_poles(ol: &[C64], eval: impl Fn(C64) -> [C64; 3], scale: f64) -> Result<Vec<C64>> {
    if let Some(x) = conjugate_pairs(ol).and_then(|leads| symmetric(ol, &leads, &eval, scale)) {
        return Ok(x);
    }
    full(ol, &eval, scale)
}

/// The start beside pole `p`, the `j`-th of `n`.
fn start(p: C64, j: usize, n: usize, scale: f64) -> C64 {
    let r = 1e-3 * (p.norm() + 1e-2 * scale) * (1.0 + 0.1 * j as f64 / n as f64);
    p + C64::from_polar(r, 0.5 + GOLDEN_ANGLE * j as f64)
}

/// What one Aberth step at `x` gives.
enum Step {
    /// x is a root of 1 + L exactly.
    Root,
    /// x sits on an open-loop pole (χ'/χ not finite or zero).
    OnPole,
    /// The Newton correction N = χ/χ'.
    Newton(C64),
}

#[inline]
fn newton_step(eval: &impl Fn(C64) -> [C64; 3], x: C64) -> Step {
    let [l, dl, logd] = eval(x);
    let one = l + 1.0;
    if one.norm_sqr() == 0.0 {
        return Step::Root;
    }
    let ratio = logd + dl / one;
    if !(ratio.re.is_finite() && ratio.im.is_finite()) || ratio.norm_sqr() == 0.0 {
        return Step::OnPole;
    }
    Step::Newton(recip(ratio))
}

/// Converged at rounding level, or stalled there (the step stops shrinking).
#[inline]
fn converged(size: f64, last: f64, x: C64, scale: f64) -> bool {
    let r = abs(x);
    size <= 4.0 * f64::EPSILON * r + 1e-15 * scale || (size <= 1e-10 * (r + scale * 1e-6) && size >= 0.5 * last)
}

/// Every open-loop pole's index in one of (lead, Some(conjugate partner)) or
/// (lead, None) for a real pole left unpaired; equal real poles pair up (their
/// closed-loop roots usually split into a complex pair). Conjugate and real to
/// [`PAIR_TOL`] relative: a controller's poles from roots of its coefficients
/// are conjugate to the last bit or two only, which moves its closed-loop roots
/// from exact pairs by as little. None when a complex pole has no conjugate.
fn conjugate_pairs(ol: &[C64]) -> Option<Vec<(usize, Option<usize>)>> {
    let n = ol.len();
    let mut used = vec![false; n];
    let mut leads = Vec::with_capacity(n);
    for j in 0..n {
        if used[j] {
            continue;
        }
        used[j] = true;
        let p = ol[j];
        let tol = PAIR_TOL * abs(p);
        match (j + 1..n).find(|&i| !used[i] && abs(ol[i] - p.conj()) <= tol) {
            Some(i) => {
                used[i] = true;
                leads.push((j, Some(i)));
            }
            None if p.im.abs() <= tol => leads.push((j, None)),
            None => return None,
        }
    }
    Some(leads)
}

/// The iteration on the leads of [`conjugate_pairs`], partners mirrored; None
/// when it does not converge every root within [`MAX_ITER_SYMMETRIC`] steps.
fn symmetric(
    ol: &[C64],
    leads: &[(usize, Option<usize>)],
    eval: &impl Fn(C64) -> [C64; 3],
    scale: f64,
) -> Option<Vec<C64>> {
    let n = ol.len();
    let x: Vec<C64> = leads
        .iter()
        .map(|&(j, partner)| {
            let s = start(ol[j], j, n, scale);
            let r = s - ol[j];
            match partner {
                // Off the axis: a pair of equal real poles starts as a conjugate pair.
                Some(_) if ol[j].im.abs() <= PAIR_TOL * abs(ol[j]) => {
                    ol[j] + C64::new(r.re, r.im.abs() + 0.5 * r.norm())
                }
                Some(_) => s,
                // On the axis, where the iteration stays.
                None => C64::new(ol[j].re + r.norm(), 0.0),
            }
        })
        .collect();
    let kinds: Vec<Kind> =
        leads.iter().map(|&(_, partner)| Kind { mirrored: partner.is_some(), real: partner.is_none() }).collect();
    let x = iterate(x, &kinds, eval, scale, MAX_ITER_SYMMETRIC, false)?;
    let mut out = vec![C64::new(0.0, 0.0); n];
    for (&xk, &(j, partner)) in x.iter().zip(leads) {
        out[j] = xk;
        if let Some(i) = partner {
            out[i] = xk.conj();
        }
    }
    Some(out)
}

/// The iteration on all n roots.
fn full(ol: &[C64], eval: &impl Fn(C64) -> [C64; 3], scale: f64) -> Result<Vec<C64>> {
    let n = ol.len();
    let x: Vec<C64> = ol.iter().enumerate().map(|(j, &p)| start(p, j, n, scale)).collect();
    let kinds = vec![Kind { mirrored: false, real: false }; n];
    iterate(x, &kinds, eval, scale, MAX_ITER, true).ok_or_else(|| CoreError::NoConvergence {
        what: "closed-loop poles (Aberth iteration)".into(),
        iterations: MAX_ITER,
    })
}

/// How an iterated root stands for the others.
#[derive(Debug, Clone, Copy)]
struct Kind {
    /// Its conjugate is a root too, mirrored rather than iterated.
    mirrored: bool,
    /// It stays on the real axis.
    real: bool,
}

/// Aberth–Ehrlich steps in Gauss–Seidel order from `x` until every root has
/// converged: the roots, or None after `max_iter` sweeps (unless `relaxed` and
/// every last step is below 1e-8 relative) or on a step that is not finite.
fn iterate(
    mut x: Vec<C64>,
    kinds: &[Kind],
    eval: &impl Fn(C64) -> [C64; 3],
    scale: f64,
    max_iter: usize,
    relaxed: bool,
) -> Option<Vec<C64>> {
    let m = x.len();
    let mut done = vec![false; m];
    let mut last = vec![f64::INFINITY; m];
    let tiny = (1e-15 * scale).max(1e-300);
    for _ in 0..max_iter {
        let mut all = true;
        for k in 0..m {
            if done[k] {
                continue;
            }
            all = false;
            let xk = x[k];
            let real = kinds[k].real;
            let newton = match newton_step(eval, xk) {
                Step::Root => {
                    done[k] = true;
                    continue;
                }
                Step::OnPole => {
                    // On an open-loop pole: step aside.
                    x[k] = xk + if real { C64::new(tiny, 0.0) } else { C64::new(tiny, tiny) };
                    continue;
                }
                Step::Newton(v) => v,
            };
            let mut rep = C64::new(0.0, 0.0);
            for (j, (&xj, kind)) in x.iter().zip(kinds).enumerate() {
                if j != k {
                    rep += recip(xk - xj);
                }
                if kind.mirrored {
                    rep += recip(xk - xj.conj());
                }
            }
            let mut step = newton / (C64::new(1.0, 0.0) - newton * rep);
            if real {
                step.im = 0.0;
            }
            if !(step.re.is_finite() && step.im.is_finite()) {
                return None;
            }
            let size = abs(step);
            x[k] = xk - step;
            if converged(size, last[k], x[k], scale) {
                done[k] = true;
            }
            last[k] = size;
        }
        if all {
            return Some(x);
        }
    }
    let close = last.iter().zip(&x).all(|(&s, xi)| s <= 1e-8 * (xi.norm() + scale * 1e-6));
    (relaxed && close).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// (L, L', D'/D) of the loop whose open-loop poles are `p` and closed-loop
    /// poles `r` (both monic of one degree): 1 + L = R/D.
    fn loop_of<'a>(p: &'a [C64], r: &'a [C64]) -> impl Fn(C64) -> [C64; 3] + 'a {
        move |x| {
            let prod = |v: &[C64]| v.iter().fold(C64::new(1.0, 0.0), |a, &q| a * (x - q));
            let logd = |v: &[C64]| v.iter().fold(C64::new(0.0, 0.0), |a, &q| a + (x - q).inv());
            let ratio = prod(r) / prod(p);
            [ratio - 1.0, ratio * (logd(r) - logd(p)), logd(p)]
        }
    }

    /// Every root of `want` has its own root in `got` within `tol`.
    fn same_roots(got: &[C64], want: &[C64], tol: f64) -> bool {
        let mut used = vec![false; got.len()];
        got.len() == want.len()
            && want.iter().all(|w| {
                let best = (0..got.len())
                    .filter(|&i| !used[i])
                    .min_by(|&a, &b| (got[a] - w).norm().total_cmp(&(got[b] - w).norm()));
                match best {
                    Some(i) if (got[i] - w).norm() <= tol * (1.0 + w.norm()) => {
                        used[i] = true;
                        true
                    }
                    _ => false,
                }
            })
    }

    /// Conjugate pairs and real values from (re, im, real?) triples.
    fn symmetric_set(v: &[(f64, f64, bool)]) -> Vec<C64> {
        v.iter()
            .flat_map(
                |&(re, im, real)| {
                    if real {
                        vec![C64::new(re, 0.0)]
                    } else {
                        vec![C64::new(re, im), C64::new(re, -im)]
                    }
                },
            )
            .collect()
    }

    #[test]
    fn a_double_real_pole_that_splits_into_two_real_roots_falls_back_to_the_full_iteration() {
        let p = [C64::new(1.0, 0.0), C64::new(1.0, 0.0), C64::new(0.2, 0.3), C64::new(0.2, -0.3)];
        let r = [C64::new(0.5, 0.0), C64::new(0.7, 0.0), C64::new(0.1, 0.25), C64::new(0.1, -0.25)];
        let leads = conjugate_pairs(&p).unwrap();
        assert_eq!(leads, vec![(0, Some(1)), (2, Some(3))]);
        // A conjugate pair of iterates cannot become the two real roots.
        assert!(symmetric(&p, &leads, &loop_of(&p, &r), 1.0).is_none());
        assert!(same_roots(&closed_loop_poles(&p, loop_of(&p, &r), 1.0).unwrap(), &r, 1e-10));
    }

    #[test]
    fn poles_conjugate_to_the_last_bit_pair_up() {
        let p = [C64::new(0.2, 0.3), C64::new(0.5, 1e-17), C64::new(0.2, -0.3 * (1.0 + 2.0 * f64::EPSILON))];
        assert_eq!(conjugate_pairs(&p).unwrap(), vec![(0, Some(2)), (1, None)]);
        let r = [C64::new(0.1, 0.2), C64::new(0.3, 0.0), C64::new(0.1, -0.2)];
        assert!(same_roots(&closed_loop_poles(&p, loop_of(&p, &r), 1.0).unwrap(), &r, 1e-10));
    }

    #[test]
    fn poles_without_their_conjugates_take_the_full_iteration() {
        let p = [C64::new(0.2, 0.3), C64::new(0.5, 0.0)];
        assert!(conjugate_pairs(&p).is_none());
        let r = [C64::new(0.1, 0.2), C64::new(0.3, -0.1)];
        assert!(same_roots(&closed_loop_poles(&p, loop_of(&p, &r), 1.0).unwrap(), &r, 1e-10));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Open-loop poles in conjugate pairs and real ones, the closed-loop
        /// roots moved from them: the half iteration converges, it and the
        /// full one find the same roots, and its roots come in exact pairs.
        #[test]
        fn the_half_iteration_finds_the_roots_of_the_full_one(
            poles in prop::collection::vec((-0.9f64..0.9, 0.05f64..0.9, any::<bool>()), 1..8),
            moves in prop::collection::vec((-0.05f64..0.05, -0.05f64..0.05), 8),
        ) {
            let p = symmetric_set(&poles);
            let shifted: Vec<(f64, f64, bool)> = poles
                .iter()
                .zip(&moves)
                .map(|(&(re, im, real), &(dr, di))| (re + dr, im + di, real))
                .collect();
            let r = symmetric_set(&shifted);
            let eval = loop_of(&p, &r);
            let leads = conjugate_pairs(&p).unwrap();
            let half = symmetric(&p, &leads, &eval, 1.0);
            prop_assert!(half.is_some());
            let half = half.unwrap();
            prop_assert!(same_roots(&half, &r, 1e-9));
            prop_assert!(same_roots(&half, &full(&p, &eval, 1.0).unwrap(), 1e-9));
            for &(j, partner) in &leads {
                if let Some(i) = partner {
                    prop_assert_eq!(half[i], half[j].conj());
                }
            }
        }
    }
}
