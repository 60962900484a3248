//! Small dense kernels of the per-point dense route on flat column-major
//! buffers (entry (i, j) of an r-row matrix at `i + j * r`), allocated once per
//! worker: a sweep point calls them on the same buffers again and again.

/// Cholesky factor L (A = L Lᵀ) of the n × n symmetric `a` in place, from its
/// lower triangle (the strict upper triangle is left as it was); false if A is
/// not positive definite.
pub(super) fn cholesky_in_place(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let pivot = a[j + j * n];
        if !(pivot > 0.0 && pivot.is_finite()) {
            return false;
        }
        let ljj = pivot.sqrt();
        a[j + j * n] = ljj;
        for x in &mut a[j + 1 + j * n..(j + 1) * n] {
            *x /= ljj;
        }
        // Right-looking update of the trailing lower triangle, column by column.
        for c in j + 1..n {
            let lcj = a[c + j * n];
            if lcj != 0.0 {
                let (head, tail) = a.split_at_mut(c * n);
                for (x, l) in tail[c..n].iter_mut().zip(&head[c + j * n..(j + 1) * n]) {
                    *x -= l * lcj;
                }
            }
        }
    }
    true
}

/// `x` (n × cols) ← A⁻¹ x for A = L Lᵀ, `l` from [`cholesky_in_place`].
pub(super) fn cholesky_solve(l: &[f64], n: usize, x: &mut [f64]) {
    if n == 0 {
        return;
    }
    for col in x.chunks_exact_mut(n) {
        for j in 0..n {
            let v = col[j] / l[j + j * n];
            col[j] = v;
            for (xi, lij) in col[j + 1..].iter_mut().zip(&l[j + 1 + j * n..(j + 1) * n]) {
                *xi -= lij * v;
            }
        }
        for j in (0..n).rev() {
            let s: f64 = col[j + 1..].iter().zip(&l[j + 1 + j * n..(j + 1) * n]).map(|(x, l)| x * l).sum();
            col[j] = (col[j] - s) / l[j + j * n];
        }
    }
}

/// `inv` ← L⁻¹ (lower triangular, zero above the diagonal) for the lower
/// triangular n × n `l`.
pub(super) fn lower_inverse(l: &[f64], n: usize, inv: &mut [f64]) {
    inv.fill(0.0);
    for j in 0..n {
        let col = &mut inv[j * n..(j + 1) * n];
        col[j] = 1.0;
        for k in j..n {
            let v = col[k] / l[k + k * n];
            col[k] = v;
            if v != 0.0 {
                for (xi, lik) in col[k + 1..].iter_mut().zip(&l[k + 1 + k * n..(k + 1) * n]) {
                    *xi -= lik * v;
                }
            }
        }
    }
}

/// `out` (r × n) ← X L⁻ᵀ for X (r × n) and the lower triangular `linv` = L⁻¹:
/// column j of the result is Σ_{k ≤ j} L⁻¹[j, k] X[:, k].
pub(super) fn times_lower_transpose(x: &[f64], rows: usize, linv: &[f64], n: usize, out: &mut [f64]) {
    out.fill(0.0);
    for j in 0..n {
        let (_, rest) = out.split_at_mut(j * rows);
        let dst = &mut rest[..rows];
        for k in 0..=j {
            let s = linv[j + k * n];
            if s != 0.0 {
                for (o, v) in dst.iter_mut().zip(&x[k * rows..(k + 1) * rows]) {
                    *o += s * v;
                }
            }
        }
    }
}

/// `out` (r × n) ← A B for A (r × m) and B (m × n).
pub(super) fn times(a: &[f64], rows: usize, b: &[f64], m: usize, n: usize, out: &mut [f64]) {
    for j in 0..n {
        let dst = &mut out[j * rows..(j + 1) * rows];
        dst.fill(0.0);
        for k in 0..m {
            let s = b[k + j * m];
            if s != 0.0 {
                for (o, v) in dst.iter_mut().zip(&a[k * rows..(k + 1) * rows]) {
                    *o += s * v;
                }
            }
        }
    }
}

/// Replace the n × n `a` by (A + Aᵀ)/2.
pub(super) fn symmetrize(a: &mut [f64], n: usize) {
    for j in 0..n {
        for i in j + 1..n {
            let v = 0.5 * (a[i + j * n] + a[j + i * n]);
            a[i + j * n] = v;
            a[j + i * n] = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn spd(n: usize) -> DMatrix<f64> {
        let a = DMatrix::from_fn(n, n, |i, j| ((3 * i + 7 * j) % 11) as f64 / 11.0 - 0.4);
        &a * a.transpose() + DMatrix::identity(n, n)
    }

    #[test]
    fn kernels_agree_with_nalgebra() {
        let n = 7;
        let a = spd(n);
        let mut l = a.as_slice().to_vec();
        assert!(cholesky_in_place(&mut l, n));
        let chol = a.clone().cholesky().unwrap().l();
        let mut linv = vec![0.0; n * n];
        lower_inverse(&l, n, &mut linv);
        let linv = DMatrix::from_column_slice(n, n, &linv);
        assert!((&linv - chol.try_inverse().unwrap()).amax() < 1e-13);
        let b = DMatrix::from_fn(n, 3, |i, j| (i + 2 * j) as f64);
        let mut x = b.as_slice().to_vec();
        cholesky_solve(&l, n, &mut x);
        assert!((&a * DMatrix::from_column_slice(n, 3, &x) - &b).amax() < 1e-12);
        let y = DMatrix::from_fn(3, n, |i, j| (i * j) as f64 - 2.0);
        let mut out = vec![0.0; 3 * n];
        times_lower_transpose(y.as_slice(), 3, linv.as_slice(), n, &mut out);
        assert!((DMatrix::from_column_slice(3, n, &out) - &y * linv.transpose()).amax() < 1e-12);
        let mut p = vec![0.0; 3 * n];
        times(y.as_slice(), 3, a.as_slice(), n, n, &mut p);
        assert!((DMatrix::from_column_slice(3, n, &p) - &y * &a).amax() < 1e-12);
        let mut bad = (-a).as_slice().to_vec();
        assert!(!cholesky_in_place(&mut bad, n));
    }
}
