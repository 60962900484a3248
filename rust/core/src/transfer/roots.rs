//! Roots of C(u), u = s², a monic polynomial whose roots are real and negative
//! (u_i = −ω_i²), possibly spread over many decades and possibly clustered.
//!
//! Method: exact power-of-two scaling of the variable; Aberth–Ehrlich
//! simultaneous iteration from Newton-polygon starting circles (Bini 1996), with
//! a componentwise backward-error stopping test, so every root is found to its
//! componentwise condition (not to the normwise one of companion-matrix
//! eigenvalues, which ruins the low frequencies of a widely spread spectrum);
//! roots whose uncertainty disks overlap are grouped; isolated roots are then
//! refined by Newton steps with the compensated Horner scheme.

use super::eft::{abs_scale, derivative, horner_compensated, horner_with_derivative};
use crate::error::{CoreError, Result};
use nalgebra::Complex;

type C64 = Complex<f64>;

/// A polynomial in the scaled variable v = u / σ, σ = 2^`exp2`.
#[derive(Debug, Clone, PartialEq)]
pub struct Scaled {
    pub exp2: i32,
    /// Ascending coefficients of C̃(v) = C(σv)/σ^M (monic, |c̃_0| ≈ 1).
    pub coeffs: Vec<f64>,
}

impl Scaled {
    /// σ = 2^exp2.
    pub fn sigma(&self) -> f64 {
        pow2(self.exp2)
    }
}

/// 2^e for any e (through two factors, so no intermediate overflow).
fn pow2(e: i32) -> f64 {
    let h = e / 2;
    2f64.powi(h) * 2f64.powi(e - h)
}

/// p_j σ^(j − m) for the scaling σ = 2^e (exact unless it under- or overflows).
pub fn scale_coeffs(p: &[f64], exp2: i32, m: usize, what: &str) -> Result<Vec<f64>> {
    let out: Vec<f64> =
        p.iter().enumerate().map(|(j, &a)| a * pow2(exp2.saturating_mul(j as i32 - m as i32))).collect();
    if out.iter().any(|x| !x.is_finite()) {
        return Err(CoreError::IllConditioned {
            what: what.into(),
            reason: "the coefficients span more than the double-precision range after scaling s² \
                     to the geometric mean of the mode frequencies; keep fewer modes"
                .into(),
        });
    }
    Ok(out)
}

/// Scale a monic C(u) with C(0) ≠ 0 so that its roots have geometric mean ≈ 1.
pub fn scale_monic(c: &[f64]) -> Result<Scaled> {
    let m = c.len() - 1;
    let exp2 = (c[0].abs().log2() / m as f64).round() as i32;
    Ok(Scaled { exp2, coeffs: scale_coeffs(c, exp2, m, "C(s)")? })
}

/// Upper convex hull of (j, ln|c_j|) over the nonzero coefficients: its edges
/// give the moduli and counts of the roots (the Newton polygon).
fn newton_polygon_starts(c: &[f64]) -> Vec<C64> {
    let pts: Vec<(f64, f64)> =
        c.iter().enumerate().filter(|(_, a)| **a != 0.0).map(|(j, a)| (j as f64, a.abs().ln())).collect();
    let mut hull: Vec<(f64, f64)> = Vec::new();
    for &p in &pts {
        while hull.len() >= 2 {
            let (a, b) = (hull[hull.len() - 2], hull[hull.len() - 1]);
            // Keep only right turns (upper hull, points sorted by abscissa).
            if (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0) >= 0.0 {
                hull.pop();
            } else {
                break;
            }
        }
        hull.push(p);
    }
    let mut starts = Vec::with_capacity(c.len() - 1);
    for (e, w) in hull.windows(2).enumerate() {
        let n = (w[1].0 - w[0].0).round() as usize;
        let radius = ((w[0].1 - w[1].1) / n as f64).exp();
        for q in 0..n {
            // Off-axis, edge-dependent angles: never symmetric about the real axis.
            let theta = std::f64::consts::TAU * q as f64 / n as f64 + 0.4 + 0.7 * e as f64;
            starts.push(C64::from_polar(radius, theta));
        }
    }
    starts
}

/// Newton ratio p(z)/p'(z) and whether z is a root to within the componentwise
/// backward error `eta` (evaluated on the reversed polynomial when |z| > 1).
fn newton_ratio(c: &[f64], rev: &[f64], z: C64, eta: f64) -> (C64, bool) {
    let m = (c.len() - 1) as f64;
    if z.norm() <= 1.0 {
        let (p, dp) = horner_with_derivative(c, z);
        let scale = abs_scale(c, z.norm());
        (p / dp, p.norm() <= eta * scale)
    } else {
        let w = C64::new(1.0, 0.0) / z;
        let (r, dr) = horner_with_derivative(rev, w);
        let scale = abs_scale(rev, w.norm());
        (z * r / (r * m - w * dr), r.norm() <= eta * scale)
    }
}

/// All roots of a monic polynomial (ascending coefficients, degree ≥ 1) by the
/// Aberth–Ehrlich iteration.
pub fn aberth(c: &[f64]) -> Result<Vec<C64>> {
    let m = c.len() - 1;
    let rev: Vec<f64> = c.iter().rev().copied().collect();
    let eta = 8.0 * m as f64 * f64::EPSILON;
    let mut z = newton_polygon_starts(c);
    let mut done = vec![false; m];
    let max_sweeps = 100 + 20 * m;
    for _ in 0..max_sweeps {
        if done.iter().all(|&d| d) {
            return Ok(z);
        }
        for i in 0..m {
            if done[i] {
                continue;
            }
            let (ratio, converged) = newton_ratio(c, &rev, z[i], eta);
            if converged || !ratio.re.is_finite() || !ratio.im.is_finite() {
                done[i] = converged;
                if converged {
                    continue;
                }
            }
            let repulsion: C64 = (0..m).filter(|&j| j != i).map(|j| C64::new(1.0, 0.0) / (z[i] - z[j])).sum();
            let step = ratio / (C64::new(1.0, 0.0) - ratio * repulsion);
            if step.re.is_finite() && step.im.is_finite() {
                z[i] -= step;
                done[i] = step.norm() <= f64::EPSILON * z[i].norm();
            }
        }
    }
    Err(CoreError::NoConvergence { what: "roots of C(s²) (Aberth–Ehrlich)".into(), iterations: max_sweeps })
}

/// One group of roots whose uncertainty disks overlap.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// The member roots (scaled variable), real parts ascending.
    pub members: Vec<C64>,
    /// Their mean.
    pub centre: C64,
    /// First-order absolute error bound of each member, from `precision`.
    pub errors: Vec<f64>,
}

/// ln of the first-order error bound of a simple root z: prec · Σ|c_j||z|^j / |C'(z)|,
/// with C'(z) = Π_{j≠i}(z − z_j) (monic).
fn ln_error(c: &[f64], roots: &[C64], i: usize, prec: f64) -> f64 {
    let z = roots[i];
    let r = z.norm();
    let m = (c.len() - 1) as f64;
    let ln_scale = if r <= 1.0 {
        abs_scale(c, r).ln()
    } else {
        let rev: Vec<f64> = c.iter().rev().copied().collect();
        m * r.ln() + abs_scale(&rev, 1.0 / r).ln()
    };
    let ln_deriv: f64 = roots.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, &zj)| (z - zj).norm().ln()).sum();
    prec.ln() + ln_scale - ln_deriv
}

/// Group the roots: i and j join when |z_i − z_j| ≤ 3 (e_i + e_j) + tol · max|z|,
/// e_i the error bound of the unrefined root for the coefficient precision
/// `prec` plus the backward error the iteration stopped at; the bounds kept in
/// [`Group::errors`] are those for `prec` alone (what refinement reaches).
pub fn group_roots(c: &[f64], roots: &[C64], prec: f64, cluster_tol: f64) -> Vec<Group> {
    let n = roots.len();
    let stop = 8.0 * (c.len() - 1) as f64 * f64::EPSILON;
    let ln_e: Vec<f64> = (0..n).map(|i| ln_error(c, roots, i, 1.0)).collect();
    let err: Vec<f64> = ln_e.iter().map(|l| (l + (prec + stop).ln()).exp()).collect();
    let reported: Vec<f64> = ln_e.iter().map(|l| (l + prec.ln()).exp()).collect();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for i in 0..n {
        for j in i + 1..n {
            let gap = (roots[i] - roots[j]).norm();
            let near = 3.0 * (err[i] + err[j]) + cluster_tol * roots[i].norm().max(roots[j].norm());
            if gap <= near || !gap.is_finite() {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                parent[a] = b;
            }
        }
    }
    let mut by_root: Vec<Vec<usize>> = vec![Vec::new(); n];
    for i in 0..n {
        let r = find(&mut parent, i);
        by_root[r].push(i);
    }
    let mut groups: Vec<Group> = by_root
        .into_iter()
        .filter(|g| !g.is_empty())
        .map(|mut idx| {
            idx.sort_by(|&a, &b| roots[a].re.total_cmp(&roots[b].re));
            let members: Vec<C64> = idx.iter().map(|&i| roots[i]).collect();
            let centre = members.iter().sum::<C64>() / members.len() as f64;
            Group { centre, errors: idx.iter().map(|&i| reported[i]).collect(), members }
        })
        .collect();
    groups.sort_by(|a, b| b.centre.re.total_cmp(&a.centre.re));
    groups
}

/// Newton refinement of a simple real root with the compensated Horner scheme.
pub fn refine_real(c: &[f64], x0: f64) -> f64 {
    let dc = derivative(c);
    let mut x = x0;
    let mut last = f64::INFINITY;
    for _ in 0..4 {
        let step = horner_compensated(c, x) / horner_compensated(&dc, x);
        if !step.is_finite() || step.abs() >= last {
            break;
        }
        x -= step;
        last = step.abs();
        if step.abs() <= f64::EPSILON * x.abs() {
            break;
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly_from_roots(r: &[f64]) -> Vec<f64> {
        let mut c = vec![1.0];
        for &x in r {
            let mut next = vec![0.0; c.len() + 1];
            for (j, &a) in c.iter().enumerate() {
                next[j] -= x * a;
                next[j + 1] += a;
            }
            c = next;
        }
        c
    }

    #[test]
    fn newton_polygon_counts_and_moduli_of_spread_roots() {
        let c = poly_from_roots(&[-1e-6, -1.0, -1e6]);
        let starts = newton_polygon_starts(&c);
        assert_eq!(starts.len(), 3);
        let mut moduli: Vec<f64> = starts.iter().map(|z| z.norm()).collect();
        moduli.sort_by(f64::total_cmp);
        for (got, want) in moduli.iter().zip([1e-6, 1.0, 1e6]) {
            assert!((got / want).ln().abs() < 0.01, "{got} vs {want}");
        }
    }

    #[test]
    fn aberth_finds_spread_roots_to_full_relative_accuracy() {
        let want = [-1e-8, -3e-4, -1.0, -7.0, -2e5, -1e9];
        let s = scale_monic(&poly_from_roots(&want)).unwrap();
        let mut got: Vec<f64> = aberth(&s.coeffs).unwrap().iter().map(|z| z.re * s.sigma()).collect();
        got.sort_by(|a, b| b.total_cmp(a));
        for (g, w) in got.iter().zip(want) {
            assert!(((g - w) / w).abs() < 1e-13, "{g} vs {w}");
        }
    }

    #[test]
    fn a_double_root_forms_one_group_and_distinct_roots_do_not() {
        let c = poly_from_roots(&[-1.0, -1.0, -4.0]);
        let z = aberth(&c).unwrap();
        let g = group_roots(&c, &z, f64::EPSILON, 0.0);
        assert_eq!(g.len(), 2);
        assert_eq!(g[0].members.len(), 2);
        // The mean of stopped iterates is only as good as their backward error;
        // residues.rs refines it by a contour integral.
        assert!((g[0].centre.re + 1.0).abs() < 1e-6 && g[0].centre.im.abs() < 1e-6);
        assert!((g[1].centre.re + 4.0).abs() < 1e-14);
    }
}
