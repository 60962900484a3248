//! Polynomial evaluation: plain and compensated (twice-working-precision)
//! Horner schemes, real and complex, on coefficients ascending in the variable.

use nalgebra::Complex;

/// Sum and rounding error of `a + b` (Knuth's TwoSum): `a + b = s + e` exactly.
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let z = s - a;
    (s, (a - (s - z)) + (b - z))
}

/// Product and rounding error of `a · b` with a fused multiply-add: `a b = p + e`.
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

/// p(x) by the compensated Horner scheme (Graillat, Langlois and Louvet 2005):
/// as accurate as Horner's rule in doubled precision, then rounded.
pub fn horner_compensated(c: &[f64], x: f64) -> f64 {
    let Some((&last, rest)) = c.split_last() else { return 0.0 };
    let (mut s, mut err) = (last, 0.0);
    for &a in rest.iter().rev() {
        let (p, pe) = two_prod(s, x);
        let (t, se) = two_sum(p, a);
        s = t;
        err = err * x + (pe + se);
    }
    s + err
}

/// Σ |c_j| |x|^j: the scale of a polynomial's value under componentwise
/// perturbations of its coefficients.
pub fn abs_scale(c: &[f64], x: f64) -> f64 {
    let ax = x.abs();
    c.iter().rev().fold(0.0, |acc, &a| acc * ax + a.abs())
}

/// Derivative coefficients (ascending) of a polynomial given ascending.
pub fn derivative(c: &[f64]) -> Vec<f64> {
    c.iter().enumerate().skip(1).map(|(j, &a)| j as f64 * a).collect()
}

/// p(z) and p'(z) by Horner's rule in complex arithmetic.
pub fn horner_with_derivative(c: &[f64], z: Complex<f64>) -> (Complex<f64>, Complex<f64>) {
    let mut p = Complex::new(0.0, 0.0);
    let mut dp = Complex::new(0.0, 0.0);
    for &a in c.iter().rev() {
        dp = dp * z + p;
        p = p * z + a;
    }
    (p, dp)
}

/// p(z) by Horner's rule in complex arithmetic.
pub fn horner_complex(c: &[f64], z: Complex<f64>) -> Complex<f64> {
    c.iter().rev().fold(Complex::new(0.0, 0.0), |acc, &a| acc * z + a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compensated_horner_beats_plain_horner_near_a_multiple_root() {
        // (x − 1)^5 expanded: plain Horner loses everything near x = 1.
        let c = [-1.0, 5.0, -10.0, 10.0, -5.0, 1.0];
        let x = 1.001;
        let exact = (x - 1.0f64).powi(5); // x − 1 is exact (Sterbenz)
        let got = horner_compensated(&c, x);
        assert!(((got - exact) / exact).abs() < 1e-6, "{got} vs {exact}");
        let plain = c.iter().rev().fold(0.0, |acc, &a| acc * x + a);
        assert!(((plain - exact) / exact).abs() > 1e-3, "plain Horner should be inaccurate here");
    }

    #[test]
    fn derivative_and_complex_evaluation_agree_with_closed_forms() {
        // p = 2 + 3z + z², p' = 3 + 2z.
        let c = [2.0, 3.0, 1.0];
        assert_eq!(derivative(&c), vec![3.0, 2.0]);
        let z = Complex::new(0.5, -1.0);
        let (p, dp) = horner_with_derivative(&c, z);
        let want = Complex::new(2.0, 0.0) + z * 3.0 + z * z;
        assert!((p - want).norm() < 1e-15 && (dp - (z * 2.0 + 3.0)).norm() < 1e-15);
        assert!((horner_complex(&c, z) - want).norm() < 1e-15);
        assert_eq!(abs_scale(&[1.0, -2.0, 3.0], -2.0), 1.0 + 4.0 + 12.0);
    }
}
