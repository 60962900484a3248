//! Allocation-free kernels on small dense symmetric matrices (d × d, d the size
//! of the extended rigid set), stored column-major in slices: the per-root work
//! of the secular iteration, which runs hundreds of times per solution.

const EPS: f64 = f64::EPSILON;

/// Cyclic Jacobi on the symmetric column-major `a` (d × d), accumulating the
/// rotations into `v`; false when 30 sweeps do not diagonalise it (or on NaN).
/// Converged when Σ_{p<q} a_pq² ≤ 1e-4 ε² Σ a_pp². A rotation is skipped when
/// a_pq² ≤ 1e-4 ε² (a_pp² + a_qq²) / d² (then all skipped means converged).
pub fn jacobi(a: &mut [f64], v: &mut [f64], d: usize) -> bool {
    let tol = 1e-4 * EPS * EPS;
    let skip = tol / (d * d) as f64;
    for _ in 0..30 {
        let (mut off, mut diag) = (0.0, 0.0);
        for c in 0..d {
            for r in 0..c {
                off += a[r + c * d] * a[r + c * d];
            }
            diag += a[c + c * d] * a[c + c * d];
        }
        if !(off.is_finite() && diag.is_finite()) {
            return false;
        }
        if off <= tol * diag {
            return true;
        }
        for p in 0..d {
            for q in p + 1..d {
                let apq = a[p + q * d];
                let (app, aqq) = (a[p + p * d], a[q + q * d]);
                if apq == 0.0 || apq * apq <= skip * (app * app + aqq * aqq) {
                    continue;
                }
                let theta = (aqq - app) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..d {
                    let (x, y) = (a[k + p * d], a[k + q * d]);
                    a[k + p * d] = c * x - s * y;
                    a[k + q * d] = s * x + c * y;
                }
                for k in 0..d {
                    let (x, y) = (a[p + k * d], a[q + k * d]);
                    a[p + k * d] = c * x - s * y;
                    a[q + k * d] = s * x + c * y;
                }
                for k in 0..d {
                    let (x, y) = (v[k + p * d], v[k + q * d]);
                    v[k + p * d] = c * x - s * y;
                    v[k + q * d] = s * x + c * y;
                }
                // The rotation annihilates a_pq; its rounding would stall the test.
                a[p + q * d] = 0.0;
                a[q + p * d] = 0.0;
            }
        }
    }
    false
}

/// Number of nonpositive eigenvalues of the symmetric column-major `a` (n × n,
/// both triangles stored; overwritten) by Sylvester's law of inertia on a
/// Bunch–Kaufman LDLᵀ factorisation (1 × 1 and 2 × 2 pivots, which stays stable
/// for indefinite and singular matrices). A zero pivot counts as nonpositive.
pub fn nonpositive_count(a: &mut [f64], n: usize) -> usize {
    let alpha = (1.0 + 17f64.sqrt()) / 8.0;
    let mut count = 0;
    let mut k = 0;
    while k < n {
        let akk = a[k + k * n].abs();
        let (mut r, mut lambda) = (k, 0.0);
        for i in k + 1..n {
            if a[i + k * n].abs() > lambda {
                lambda = a[i + k * n].abs();
                r = i;
            }
        }
        let two = if lambda == 0.0 || akk >= alpha * lambda {
            false
        } else {
            let sigma = (k..n).filter(|&i| i != r).map(|i| a[i + r * n].abs()).fold(0.0, f64::max);
            if akk * sigma >= alpha * lambda * lambda {
                false
            } else if a[r + r * n].abs() >= alpha * sigma {
                swap_sym(a, n, k, r);
                false
            } else {
                swap_sym(a, n, k + 1, r);
                true
            }
        };
        if two {
            let (e11, e21, e22) = (a[k + k * n], a[k + 1 + k * n], a[k + 1 + (k + 1) * n]);
            let det = e11 * e22 - e21 * e21;
            count += if det < 0.0 {
                1
            } else if det > 0.0 {
                if e11 + e22 < 0.0 {
                    2
                } else {
                    0
                }
            } else {
                1 + usize::from(e11 + e22 <= 0.0)
            };
            // A ← A − [a_ik a_i,k+1] E⁻¹ [a_kj; a_k+1,j] over i, j ≥ k + 2.
            for j in k + 2..n {
                let (left, right) = a.split_at_mut(j * n);
                let (ck, ck1) = (&left[k * n..(k + 1) * n], &left[(k + 1) * n..(k + 2) * n]);
                let cj = &mut right[..n];
                let y1 = (e22 * cj[k] - e21 * cj[k + 1]) / det;
                let y2 = (e11 * cj[k + 1] - e21 * cj[k]) / det;
                for ((x, &p), &q) in cj[k + 2..].iter_mut().zip(&ck[k + 2..]).zip(&ck1[k + 2..]) {
                    *x -= p * y1 + q * y2;
                }
            }
            k += 2;
        } else {
            let p = a[k + k * n];
            count += usize::from(p <= 0.0);
            if p != 0.0 {
                for j in k + 1..n {
                    let (left, right) = a.split_at_mut(j * n);
                    let ck = &left[k * n..(k + 1) * n];
                    let cj = &mut right[..n];
                    let f = cj[k] / p;
                    cj[k + 1..].iter_mut().zip(&ck[k + 1..]).for_each(|(x, &y)| *x -= y * f);
                }
            }
            k += 1;
        }
    }
    count
}

/// Swap index i and j of the symmetric column-major `a` (rows and columns).
fn swap_sym(a: &mut [f64], n: usize, i: usize, j: usize) {
    if i == j {
        return;
    }
    for c in 0..n {
        a.swap(i + c * n, j + c * n);
    }
    for r in 0..n {
        a.swap(r + i * n, r + j * n);
    }
}

/// Solve a x = b in place (`a` column-major n × n, overwritten) by Gaussian
/// elimination with partial pivoting; false when a pivot vanishes.
pub fn solve(a: &mut [f64], b: &mut [f64], n: usize) -> bool {
    for k in 0..n {
        let p = (k..n).max_by(|&i, &j| a[i + k * n].abs().total_cmp(&a[j + k * n].abs())).unwrap_or(k);
        if !(a[p + k * n].abs() > 0.0) {
            return false;
        }
        if p != k {
            for c in 0..n {
                a.swap(p + c * n, k + c * n);
            }
            b.swap(p, k);
        }
        let piv = a[k + k * n];
        for i in k + 1..n {
            let f = a[i + k * n] / piv;
            if f != 0.0 {
                for c in k + 1..n {
                    a[i + c * n] -= f * a[k + c * n];
                }
                b[i] -= f * b[k];
            }
        }
    }
    for k in (0..n).rev() {
        let s: f64 = (k + 1..n).map(|c| a[k + c * n] * b[c]).sum();
        b[k] = (b[k] - s) / a[k + k * n];
    }
    b.iter().all(|x| x.is_finite())
}

/// Zero of the model τ(y) = α + β/(p − y) matching τ and τ' at x, with p the
/// pole the branch runs to on the side of the root; Newton where there is none.
pub fn rational_step(x: f64, t: f64, slope: f64, pole: Option<f64>, right: bool) -> f64 {
    if let Some(p) = pole {
        let beta = slope * (p - x) * (p - x);
        let alpha = t - slope * (p - x);
        if alpha != 0.0 && (alpha < 0.0) == right {
            return p + beta / alpha;
        }
    }
    x - t / slope
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A symmetric n × n matrix with eigenvalues `vals` in a rotated basis.
    fn with_eigenvalues(vals: &[f64]) -> Vec<f64> {
        let n = vals.len();
        let q = nalgebra::DMatrix::from_fn(n, n, |r, c| {
            ((r * 7 + c * 3) as f64 * 0.37).sin() + if r == c { 2.0 } else { 0.0 }
        });
        let q = q.qr().q();
        let a = &q * nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(vals)) * q.transpose();
        a.as_slice().to_vec()
    }

    #[test]
    fn inertia_count_matches_the_spectrum_including_zero_and_indefinite_cases() {
        for vals in [
            vec![1.0, 2.0, 3.0],
            vec![-1.0, 2.0, -3.0, 4.0, 0.5, -0.25],
            vec![-5.0, -1e-9, 1e-9, 7.0, 3.0],
            vec![0.0, 1.0, -1.0],
        ] {
            let n = vals.len();
            let expect = vals.iter().filter(|&&v| v <= 0.0).count();
            let mut a = with_eigenvalues(&vals);
            assert_eq!(nonpositive_count(&mut a, n), expect, "{vals:?}");
        }
        // A zero diagonal forces the 2 × 2 pivot: [[0, 1], [1, 0]] has ±1.
        let mut a = vec![0.0, 1.0, 1.0, 0.0];
        assert_eq!(nonpositive_count(&mut a, 2), 1);
    }

    #[test]
    fn jacobi_diagonalises_and_solve_inverts() {
        let vals = [-2.0, 0.5, 3.0, 9.0];
        let a0 = with_eigenvalues(&vals);
        let (mut a, mut v) = (a0.clone(), vec![0.0; 16]);
        (0..4).for_each(|i| v[i * 5] = 1.0);
        assert!(jacobi(&mut a, &mut v, 4));
        let mut got: Vec<f64> = (0..4).map(|i| a[i * 5]).collect();
        got.sort_by(f64::total_cmp);
        for (g, e) in got.iter().zip(vals) {
            assert!((g - e).abs() < 1e-13 * 9.0);
        }
        // V diagonalises the original: (VᵀA₀V)_ii = a_ii.
        let (a0m, vm) =
            (nalgebra::DMatrix::from_column_slice(4, 4, &a0), nalgebra::DMatrix::from_column_slice(4, 4, &v));
        let out = vm.transpose() * a0m * &vm;
        assert!((0..4).all(|i| (out[(i, i)] - a[i * 5]).abs() < 1e-12));
        let (mut m, mut b) = (a0.clone(), vec![1.0, 2.0, 3.0, 4.0]);
        assert!(solve(&mut m, &mut b, 4));
        for r in 0..4 {
            let y: f64 = (0..4).map(|c| a0[r + c * 4] * b[c]).sum();
            assert!((y - (r + 1) as f64).abs() < 1e-12);
        }
    }
}
