//! From user coefficients in s (highest power first, as scipy.signal and
//! python-control store them) to the polynomials C(u), D(u) in u = s² of
//! W(s) = D(s)/(s² C(s)), with a clear error for every coefficient that breaks
//! the structure of an undamped modal model.

use crate::error::{CoreError, Result};

/// A polynomial in s, ascending powers, remembering where each power sat in the
/// user's (descending) array so errors can name it.
struct InS<'a> {
    name: &'a str,
    /// a[p] is the coefficient of s^p.
    a: Vec<f64>,
    /// Length of the user's array: power p is at index len − 1 − p.
    len: usize,
}

impl InS<'_> {
    fn path(&self, p: usize) -> String {
        format!("{}[{}]", self.name, self.len - 1 - p)
    }
    fn degree(&self) -> usize {
        self.a.len() - 1
    }
}

fn parse<'a>(name: &'a str, desc: &[f64]) -> Result<InS<'a>> {
    if let Some(i) = desc.iter().position(|x| !x.is_finite()) {
        return Err(CoreError::invalid(format!("{name}[{i}]"), format!("must be finite, got {}", desc[i])));
    }
    let Some(first) = desc.iter().position(|&x| x != 0.0) else {
        return Err(CoreError::invalid(name, "is identically zero (empty or all coefficients 0)"));
    };
    let a: Vec<f64> = desc[first..].iter().rev().copied().collect();
    Ok(InS { name, a, len: desc.len() })
}

/// Scale-invariant size of coefficient p from its neighbours: |a_p| is compared
/// with √(|a_{p−1}| |a_{p+1}|), which rescaling s by any factor leaves in ratio.
fn neighbour_scale(a: &[f64], p: usize) -> f64 {
    (a[p - 1].abs() * a[p + 1].abs()).sqrt()
}

fn check_even(poly: &mut InS<'_>, shift: usize, odd_tol: f64) -> Result<()> {
    let deg = poly.degree();
    if (deg - shift) % 2 == 1 {
        return Err(CoreError::invalid(
            poly.path(deg),
            format!(
                "the leading power s^{deg} is odd: an undamped structure's W(s) = D(s)/(s² C(s)) has only \
                 even powers of s (odd powers mean damping or a non-collocated delay)"
            ),
        ));
    }
    for p in (shift + 1..deg).step_by(2) {
        let x = poly.a[p];
        if x == 0.0 {
            continue;
        }
        let scale = neighbour_scale(&poly.a, p);
        if x.abs() > odd_tol * scale {
            return Err(CoreError::invalid(
                poly.path(p),
                format!(
                    "the coefficient of the odd power s^{p} is {x:e} ({:.3e} relative to its even neighbours, \
                     tolerance odd_tol = {odd_tol:e}): an undamped structure has only even powers of s; \
                     remove the damping or raise odd_tol if this is rounding noise",
                    if scale > 0.0 { x.abs() / scale } else { f64::INFINITY }
                ),
            ));
        }
        poly.a[p] = 0.0;
    }
    Ok(())
}

fn trailing_zeros(a: &[f64]) -> usize {
    a.iter().take_while(|&&x| x == 0.0).count()
}

/// C(u), D(u) ascending in u = s², C monic, from num and den in s (descending).
pub fn to_u_polynomials(num: &[f64], den: &[f64], odd_tol: f64) -> Result<(Vec<f64>, Vec<f64>)> {
    if !(odd_tol >= 0.0 && odd_tol.is_finite()) {
        return Err(CoreError::invalid("odd_tol", format!("must be finite and >= 0, got {odd_tol}")));
    }
    let mut n = parse("num", num)?;
    let mut d = parse("den", den)?;
    // Exact common factors s^z cancel.
    let common = trailing_zeros(&n.a).min(trailing_zeros(&d.a));
    // Rounding noise in the two trailing denominator coefficients (a near-zero
    // pair of poles) counts as zero when it is negligible at the scale the
    // Newton polygon extrapolates from s², s⁴: |a0| ≤ tol a2²/|a4|.
    if d.a.len() >= common + 5 {
        let (a2, a4) = (d.a[common + 2].abs(), d.a[common + 4].abs());
        if a2 > 0.0 && a4 > 0.0 {
            let e0 = a2 * a2 / a4;
            if d.a[common].abs() <= odd_tol * e0 {
                d.a[common] = 0.0;
            }
            if d.a[common + 1].abs() <= odd_tol * (e0 * a2).sqrt() {
                d.a[common + 1] = 0.0;
            }
        }
    }
    for p in common..common + 2 {
        if p > d.degree() || d.a[p] != 0.0 {
            let value = if p <= d.degree() { d.a[p] } else { 0.0 };
            return Err(CoreError::invalid(
                if p <= d.degree() { d.path(p) } else { "den".to_string() },
                format!(
                    "the coefficient of s^{} is {value:e}, but W(s) = D(s)/(s² C(s)) must contain the rigid-body \
                     double integrator 1/s²: den must end in two zero coefficients (of s¹ and s⁰){}",
                    p - common,
                    if common > 0 {
                        format!(" after cancelling the factor s^{common} common to num and den")
                    } else {
                        String::new()
                    }
                ),
            ));
        }
    }
    let shift = common + 2;
    if d.degree() < shift || d.a[shift] == 0.0 {
        return Err(CoreError::invalid(
            if d.degree() >= shift { d.path(shift) } else { "den".to_string() },
            "the coefficient of s² must not vanish too: more than a double integrator (C(0) = 0) is not a \
             rigid body plus modes",
        ));
    }
    if n.a[common] == 0.0 {
        return Err(CoreError::invalid(
            n.path(common),
            "is 0: num vanishes at s = 0 and cancels one integrator of den, so W(s) lacks the rigid-body \
             double integrator 1/s²",
        ));
    }
    check_even(&mut d, shift, odd_tol)?;
    check_even(&mut n, common, odd_tol)?;
    let m = (d.degree() - shift) / 2;
    let nd = (n.degree() - common) / 2;
    if nd > m {
        return Err(CoreError::invalid(
            "num",
            format!(
                "degree {} exceeds that of den minus 2 ({}): W(s) = D(s)/(s² C(s)) needs deg D <= deg C",
                n.degree() - common,
                2 * m
            ),
        ));
    }
    let lead = d.a[d.degree()];
    let c_u: Vec<f64> = (0..=m).map(|j| d.a[shift + 2 * j] / lead).collect();
    let d_u: Vec<f64> = (0..=m).map(|j| if j <= nd { n.a[common + 2 * j] / lead } else { 0.0 }).collect();
    Ok((c_u, d_u))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_mode_in_s_becomes_monic_polynomials_in_s_squared() {
        // W = (3 s² + 8)/(2 s⁴ + 8 s²) = [1.5 u + 4]/(u (u + 4)).
        let (c, d) = to_u_polynomials(&[3.0, 0.0, 8.0], &[2.0, 0.0, 8.0, 0.0, 0.0], 1e-9).unwrap();
        assert_eq!(c, vec![4.0, 1.0]);
        assert_eq!(d, vec![4.0, 1.5]);
    }

    #[test]
    fn errors_name_the_offending_coefficient() {
        let odd = to_u_polynomials(&[1.0, 0.0, 4.0], &[1.0, 0.3, 4.0, 0.0, 0.0], 1e-9).unwrap_err();
        assert!(matches!(&odd, CoreError::InvalidParameter { path, .. } if path == "den[1]"), "{odd}");
        let no_integrator = to_u_polynomials(&[1.0, 4.0], &[1.0, 0.0, 4.0], 1e-9).unwrap_err();
        assert!(matches!(&no_integrator, CoreError::InvalidParameter { path, .. } if path == "den[2]"));
        let nan = to_u_polynomials(&[f64::NAN], &[1.0, 0.0, 0.0], 1e-9).unwrap_err();
        assert!(matches!(&nan, CoreError::InvalidParameter { path, .. } if path == "num[0]"));
    }
}
