//! Residues of W(u) = D(u)/(u C(u)) at the root groups of C, in the scaled
//! variable v = u/σ (residues in u and in v are the same numbers).
//!
//! An isolated root v_i gives k_i = D̃(v_i) / (v_i Π_{j≠i}(v_i − v_j)), with D̃
//! evaluated by the compensated Horner scheme. A group of m > 1 roots (a
//! repeated or nearly repeated mode) gives one mode with the combined residue,
//! the contour integral (1/2πi)∮ W dv on a circle that encloses the group and
//! nothing else, by the trapezoidal rule (exponentially accurate for this
//! periodic analytic integrand). The same contour yields the coefficient of
//! 1/(v − v̄)², which must vanish: a double pole in s² is not a modal model.

use super::eft::{abs_scale, derivative, horner_compensated, horner_complex, horner_with_derivative};
use super::roots::Group;
use crate::error::{CoreError, Result};
use nalgebra::Complex;

type C64 = Complex<f64>;

/// Quadrature points on a cluster's contour.
const CONTOUR_POINTS: usize = 64;

/// One mode in the scaled variable.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaledMode {
    /// v̄ = −ω²/σ.
    pub v: f64,
    /// Number of roots of C merged into this mode.
    pub multiplicity: usize,
    /// Largest distance of a member root from v̄ (relative to |v̄|).
    pub spread: f64,
    pub k: f64,
    /// First-order absolute error bounds of v̄ and k.
    pub v_error: f64,
    pub k_error: f64,
}

/// Residue of an isolated real root v of C̃, the other roots given as refined
/// group centres (value, multiplicity, error bound).
fn simple_residue(d: &[f64], others: &[(f64, usize, f64)], v: f64, v_err: f64, prec: f64) -> Result<ScaledMode> {
    // Π (v − v̄_g)^m_g in logarithm and sign, overflow-free.
    let mut ln_cp = 0.0;
    let mut sign = v.signum();
    let mut push = 1.0 / v.abs();
    let mut from_others = 0.0;
    for &(z, m, e) in others {
        let gap = v - z;
        ln_cp += m as f64 * gap.abs().ln();
        if m % 2 == 1 {
            sign *= gap.signum();
        }
        push += m as f64 / gap.abs();
        from_others += m as f64 * e / gap.abs();
    }
    let dv = horner_compensated(d, v);
    let ln_den = ln_cp + v.abs().ln();
    let k = sign * dv.signum() * (dv.abs().ln() - ln_den).exp();
    let dd = horner_compensated(&derivative(d), v);
    // δk from D's coefficients, from v's own error (through D and the
    // denominator) and from the other roots' errors.
    let from_d = prec * (abs_scale(d, v).ln() - ln_den).exp() + v_err * (dd.abs().ln() - ln_den).exp();
    let k_error = from_d + k.abs() * (v_err * push + from_others);
    if !k.is_finite() || !k_error.is_finite() {
        return Err(overflow());
    }
    Ok(ScaledMode { v, multiplicity: 1, spread: 0.0, k, v_error: v_err, k_error })
}

fn overflow() -> CoreError {
    CoreError::IllConditioned {
        what: "partial fractions".into(),
        reason: "W(s) overflows double precision at a pole; keep fewer modes".into(),
    }
}

/// Combined residue of a group of roots by the contour integral.
fn group_residue(c: &[f64], d: &[f64], g: &Group, all: &[C64], prec: f64) -> Result<ScaledMode> {
    let centre = g.centre.re;
    let m = g.members.len();
    let inner = g
        .members
        .iter()
        .zip(&g.errors)
        .map(|(z, e)| (z - C64::new(centre, 0.0)).norm() + e)
        .fold(f64::EPSILON * centre.abs(), f64::max);
    let outer = all
        .iter()
        .filter(|z| !g.members.contains(z))
        .map(|z| (z - C64::new(centre, 0.0)).norm())
        .fold(centre.abs(), f64::min);
    if !(inner < 0.25 * outer) {
        return Err(CoreError::IllConditioned {
            what: format!("C(s) near ω² = {:.6e}·σ", -centre),
            reason: format!(
                "{m} roots of C(s²) cannot be told apart (uncertainty {inner:.2e}) and are not isolated \
                 from the next root (distance {outer:.2e}): the coefficients do not determine these modes"
            ),
        });
    }
    // Half-way to the nearest other pole: the trapezoidal error (ρ/outer)^N +
    // (inner/ρ)^N stays below 2⁻⁶³ and C is evaluated as far from its
    // cluster as possible (its rounding error grows like ρ^−m).
    let rho = 0.5 * outer;
    let zero = C64::new(0.0, 0.0);
    let (mut k, mut m2, mut sum, mut v_err, mut k_err) = (zero, zero, zero, 0.0, 0.0);
    for n in 0..CONTOUR_POINTS {
        let e = C64::from_polar(rho, std::f64::consts::TAU * (n as f64 + 0.5) / CONTOUR_POINTS as f64);
        let v = C64::new(centre, 0.0) + e;
        let ((cv, dcv), dv) = (horner_with_derivative(c, v), horner_complex(d, v));
        let w = dv / (v * cv);
        k += e * w;
        m2 += e * e * w;
        // (1/2πi)∮ (v − v̄) C'/C dv: the sum of the members' offsets from v̄.
        sum += e * e * dcv / cv;
        let (sc, sd) = (abs_scale(c, v.norm()), abs_scale(d, v.norm()));
        v_err += rho * sc / cv.norm();
        k_err += rho * (sd + dv.norm() * sc / cv.norm()) / (v.norm() * cv.norm());
    }
    let nf = CONTOUR_POINTS as f64;
    let (k, m2) = (k / nf, m2 / nf);
    let refined = centre + (sum / nf).re / m as f64;
    let quadrature = (inner / outer).powf(nf / 2.0);
    let k_error = prec * k_err / nf + quadrature * k.norm();
    let v_error = prec * v_err / nf / m as f64 + quadrature * rho;
    let lead = d.last().copied().unwrap_or(0.0).abs();
    if !(k.re.is_finite() && m2.re.is_finite()) {
        return Err(overflow());
    }
    if m2.norm() > 1e-3 * rho * (k.norm() + 1e-6 * lead) + 10.0 * rho * k_error {
        return Err(CoreError::InvalidParameter {
            path: "den".into(),
            reason: format!(
                "C(s) has a {m}-fold root at s² = {:.6e}·σ that the numerator does not share: W(s) has a \
                 repeated pole in s², which no undamped structure has (its modes give simple poles)",
                centre
            ),
        });
    }
    Ok(ScaledMode {
        v: refined,
        multiplicity: m,
        spread: (inner - g.errors.iter().cloned().fold(0.0, f64::max)).max(0.0) / centre.abs(),
        k: k.re,
        v_error,
        k_error,
    })
}

/// The modes of W(v) = D̃(v)/(v C̃(v)) at the root groups of C̃: groups first
/// (contour integrals refine their centres), then the isolated roots, refined
/// by Newton steps, with residues against the refined centres of all others.
pub fn modes(c: &[f64], d: &[f64], groups: &[Group], prec: f64) -> Result<Vec<ScaledMode>> {
    let all: Vec<C64> = groups.iter().flat_map(|g| g.members.iter().copied()).collect();
    let mut out: Vec<Option<ScaledMode>> = vec![None; groups.len()];
    let mut centres = Vec::with_capacity(groups.len());
    for (i, g) in groups.iter().enumerate() {
        if g.members.len() == 1 {
            centres.push((super::roots::refine_real(c, g.centre.re), 1, g.errors[0]));
        } else {
            let md = group_residue(c, d, g, &all, prec)?;
            centres.push((md.v, md.multiplicity, md.v_error));
            out[i] = Some(md);
        }
    }
    for i in 0..groups.len() {
        if out[i].is_none() {
            let others: Vec<(f64, usize, f64)> =
                centres.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, &x)| x).collect();
            out[i] = Some(simple_residue(d, &others, centres[i].0, centres[i].2, prec)?);
        }
    }
    Ok(out.into_iter().flatten().collect())
}
