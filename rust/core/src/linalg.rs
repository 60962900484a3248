//! Dense symmetric linear algebra with the guarantees the core needs: sorted
//! eigenvalues, an iteration limit (never an infinite loop), errors instead of
//! panics.

use crate::error::{CoreError, Result};
use nalgebra::{Cholesky, DMatrix, Dyn, SymmetricEigen};

/// Largest dimension [`sym_eigen`] hands to [`sym_eigen_small`] (element
/// condensation, secular matrices, the modal problems of small craft); larger
/// problems use nalgebra's solver: on a 400-coordinate craft of hundreds of
/// identical elements the QL iteration's 30 sweeps per eigenvalue did not
/// converge.
pub const SMALL_EIGEN_MAX: usize = 48;

/// Symmetric eigen-decomposition of `(m + mᵀ)/2`, eigenvalues ascending with
/// their eigenvectors as columns in the same order. Up to [`SMALL_EIGEN_MAX`]
/// rows by [`sym_eigen_small`] (several times faster there), falling back to
/// nalgebra's solver if its QL iteration gives up.
pub fn sym_eigen(m: &DMatrix<f64>, what: &str) -> Result<(Vec<f64>, DMatrix<f64>)> {
    let n = m.nrows();
    if n == 0 {
        return Ok((Vec::new(), DMatrix::zeros(0, 0)));
    }
    let sym = (m + m.transpose()) * 0.5;
    if n <= SMALL_EIGEN_MAX {
        match sym_eigen_small(&sym, what) {
            Err(CoreError::NoConvergence { .. }) => {}
            done => return done,
        }
    }
    // LAPACK's dsteqr allows 30 sweeps per eigenvalue; be a little more generous.
    let max_niter = 64 * n + 64;
    let eig = SymmetricEigen::try_new(sym, f64::EPSILON, max_niter)
        .ok_or_else(|| CoreError::NoConvergence { what: what.to_string(), iterations: max_niter })?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let values = order.iter().map(|&i| eig.eigenvalues[i]).collect();
    let vectors = DMatrix::from_fn(n, n, |r, c| eig.eigenvectors[(r, order[c])]);
    Ok((values, vectors))
}

/// Symmetric eigen-decomposition for the small dense problems of the modal
/// solution, as [`sym_eigen`] (eigenvalues ascending, eigenvectors as columns)
/// but written for matrices of a few dozen rows: Householder tridiagonalisation
/// accumulating the orthogonal factor (EISPACK `tred2`), then the implicit QL
/// iteration with Wilkinson-type shifts (`tql2`), on one flat row-major array.
/// The lower triangle of `m` is used. At most 30 QL sweeps per eigenvalue, as
/// LAPACK's `dsteqr`; beyond that [`CoreError::NoConvergence`].
pub fn sym_eigen_small(m: &DMatrix<f64>, what: &str) -> Result<(Vec<f64>, DMatrix<f64>)> {
    let n = m.nrows();
    let (mut z, mut d, e) = householder(m);
    accumulate_factor(&mut z, &mut d, n);
    // Q column-major, so that the QL rotations run over contiguous columns.
    small_ql(DMatrix::from_row_slice(n, n, &z), d, e, what)
}

/// As [`sym_eigen_small`], but returning `w` times the eigenvectors (p × n)
/// instead of the eigenvectors: Q is never formed and the QL rotations update p
/// rows instead of n, which is all a sweep that needs only the modes' rigid
/// participation (p = 3..6 rows) pays for.
pub fn sym_eigen_small_projected(m: &DMatrix<f64>, w: &DMatrix<f64>, what: &str) -> Result<(Vec<f64>, DMatrix<f64>)> {
    let n = m.nrows();
    let (z, mut d, e) = householder(m);
    let mut wq = w.clone();
    let rows = wq.nrows();
    project_factor(&z, &mut d, n, wq.as_mut_slice(), rows);
    small_ql(wq, d, e, what)
}

/// [`householder_reduce`] of the lower triangle of `m`: (z, d, e).
fn householder(m: &DMatrix<f64>) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = m.nrows();
    // z[i * n + j] = m[(i, j)] for j <= i: the lower triangle, row-major.
    let mut z = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..=i {
            z[i * n + j] = m[(i, j)];
        }
    }
    let mut d = vec![0.0; n];
    let mut e = vec![0.0; n];
    householder_reduce(&mut z, &mut d, &mut e, n);
    (z, d, e)
}

/// QL iteration on the tridiagonal (`d`, `e`), rotating the columns of `v` (any
/// number of rows: Q itself or a projection of it); eigenvalues ascending with
/// the columns of `v` in the same order.
fn small_ql(mut v: DMatrix<f64>, mut d: Vec<f64>, mut e: Vec<f64>, what: &str) -> Result<(Vec<f64>, DMatrix<f64>)> {
    let n = d.len();
    let rows = v.nrows();
    ql_implicit(v.as_mut_slice(), rows, &mut d, &mut e, n)
        .map_err(|iterations| CoreError::NoConvergence { what: what.to_string(), iterations })?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| d[a].total_cmp(&d[b]));
    let values = order.iter().map(|&i| d[i]).collect();
    let mut vectors = DMatrix::zeros(rows, n);
    for (c, &o) in order.iter().enumerate() {
        vectors.column_mut(c).copy_from(&v.column(o));
    }
    Ok((values, vectors))
}

/// √(a² + b²) without the cost of `hypot` where the squares cannot overflow or
/// underflow.
fn pythag(a: f64, b: f64) -> f64 {
    let big = a.abs().max(b.abs());
    if big > 1e-150 && big < 1e150 {
        (a * a + b * b).sqrt()
    } else {
        a.hypot(b)
    }
}

/// Householder reduction of the symmetric matrix whose lower triangle is in `z`
/// (n × n, row-major) to tridiagonal form T = Qᵀ A Q, Q = P_{n−1} ⋯ P_1
/// (Numerical Recipes' `tred2`): on return `e[1..]` holds the subdiagonal
/// (`e[0] = 0`), row i of `z` the vector u_i of P_i = I − u_i u_iᵀ/h_i (over
/// indices < i), column i of `z` below the diagonal u_i/h_i, `d[i]` = h_i (0: no
/// reflection). [`accumulate_factor`] or [`project_factor`] finish it.
fn householder_reduce(z: &mut [f64], d: &mut [f64], e: &mut [f64], n: usize) {
    for i in (1..n).rev() {
        let l = i - 1;
        let mut h = 0.0;
        if l > 0 {
            let scale: f64 = (0..=l).map(|k| z[i * n + k].abs()).sum();
            if scale == 0.0 {
                e[i] = z[i * n + l];
            } else {
                for k in 0..=l {
                    z[i * n + k] /= scale;
                    h += z[i * n + k] * z[i * n + k];
                }
                let f = z[i * n + l];
                let g = if f >= 0.0 { -h.sqrt() } else { h.sqrt() };
                e[i] = scale * g;
                h -= f * g;
                z[i * n + l] = f - g;
                let mut f = 0.0;
                for j in 0..=l {
                    z[j * n + i] = z[i * n + j] / h;
                    let mut g = 0.0;
                    for k in 0..=j {
                        g += z[j * n + k] * z[i * n + k];
                    }
                    for k in j + 1..=l {
                        g += z[k * n + j] * z[i * n + k];
                    }
                    e[j] = g / h;
                    f += e[j] * z[i * n + j];
                }
                let hh = f / (h + h);
                for j in 0..=l {
                    let f = z[i * n + j];
                    let g = e[j] - hh * f;
                    e[j] = g;
                    for k in 0..=j {
                        z[j * n + k] -= f * e[k] + g * z[i * n + k];
                    }
                }
            }
        } else {
            e[i] = z[i * n + l];
        }
        d[i] = h;
    }
    if n > 0 {
        d[0] = 0.0;
        e[0] = 0.0;
    }
}

/// After [`householder_reduce`]: `d` the diagonal of T and `z` the factor Q.
fn accumulate_factor(z: &mut [f64], d: &mut [f64], n: usize) {
    for i in 0..n {
        if d[i] != 0.0 {
            for j in 0..i {
                let g: f64 = (0..i).map(|k| z[i * n + k] * z[k * n + j]).sum();
                for k in 0..i {
                    z[k * n + j] -= g * z[k * n + i];
                }
            }
        }
        d[i] = z[i * n + i];
        z[i * n + i] = 1.0;
        for j in 0..i {
            z[j * n + i] = 0.0;
            z[i * n + j] = 0.0;
        }
    }
}

/// After [`householder_reduce`]: `d` the diagonal of T and `w` (`rows` × n,
/// column-major) replaced by W Q = W P_{n−1} ⋯ P_1, O(p n²) instead of the
/// O(n³) of forming Q.
fn project_factor(z: &[f64], d: &mut [f64], n: usize, w: &mut [f64], rows: usize) {
    for i in (1..n).rev() {
        if d[i] != 0.0 {
            for r in 0..rows {
                let g: f64 = (0..i).map(|k| w[r + k * rows] * z[i * n + k]).sum();
                for k in 0..i {
                    w[r + k * rows] -= g * z[k * n + i];
                }
            }
        }
    }
    for i in 0..n {
        d[i] = z[i * n + i];
    }
}

/// Implicit QL with shifts on the tridiagonal (`d`, `e` from
/// [`householder_reduce`]), rotating the orthogonal factor into eigenvectors
/// (Numerical Recipes' `tqli`): `v[j * rows..(j + 1) * rows]` is column j of Q
/// (or of a projection W Q) on entry and eigenvector j (W times it) on return.
/// Eigenvalues come back in `d`, unsorted.
/// `Err(limit)` if an eigenvalue needs more than 30 sweeps.
pub(crate) fn ql_implicit(
    v: &mut [f64],
    rows: usize,
    d: &mut [f64],
    e: &mut [f64],
    n: usize,
) -> std::result::Result<(), usize> {
    const MAX_SWEEPS: usize = 30;
    for i in 1..n {
        e[i - 1] = e[i];
    }
    if n > 0 {
        e[n - 1] = 0.0;
    }
    for l in 0..n {
        let mut iter = 0;
        loop {
            let mut m = l;
            while m + 1 < n {
                let dd = d[m].abs() + d[m + 1].abs();
                if e[m].abs() <= f64::EPSILON * dd {
                    break;
                }
                m += 1;
            }
            if m == l {
                break;
            }
            iter += 1;
            if iter > MAX_SWEEPS {
                return Err(MAX_SWEEPS);
            }
            let mut g = (d[l + 1] - d[l]) / (2.0 * e[l]);
            let mut r = pythag(g, 1.0);
            g = d[m] - d[l] + e[l] / (g + r.copysign(g));
            let (mut s, mut c, mut p) = (1.0, 1.0, 0.0);
            let mut underflow = false;
            for i in (l..m).rev() {
                let f = s * e[i];
                let b = c * e[i];
                r = pythag(f, g);
                e[i + 1] = r;
                if r == 0.0 {
                    d[i + 1] -= p;
                    e[m] = 0.0;
                    underflow = true;
                    break;
                }
                s = f / r;
                c = g / r;
                g = d[i + 1] - p;
                r = (d[i] - g) * s + 2.0 * c * b;
                p = s * r;
                d[i + 1] = g + p;
                g = c * r - b;
                let (head, tail) = v.split_at_mut((i + 1) * rows);
                for (vi, vi1) in head[i * rows..].iter_mut().zip(&mut tail[..rows]) {
                    let f = *vi1;
                    *vi1 = s * *vi + c * f;
                    *vi = c * *vi - s * f;
                }
            }
            if underflow {
                continue;
            }
            d[l] -= p;
            e[l] = g;
            e[m] = 0.0;
        }
    }
    Ok(())
}

/// Cholesky factor of a symmetric positive definite matrix.
pub fn cholesky(m: &DMatrix<f64>, what: &str) -> Result<Cholesky<f64, Dyn>> {
    let sym = (m + m.transpose()) * 0.5;
    Cholesky::new(sym).ok_or_else(|| CoreError::NotPositiveDefinite { what: what.to_string() })
}

/// Overwrite `b` with L⁻¹ b, for `l` lower triangular with a nonzero diagonal
/// (a Cholesky factor); only the lower triangle of `l` is read.
pub fn solve_lower_in_place(l: &DMatrix<f64>, b: &mut DMatrix<f64>) {
    let n = l.nrows();
    let ls = l.as_slice();
    if n == 0 {
        return;
    }
    for x in b.as_mut_slice().chunks_exact_mut(n) {
        for j in 0..n {
            let xj = x[j] / ls[j * n + j];
            x[j] = xj;
            if xj != 0.0 {
                for (xi, lij) in x[j + 1..n].iter_mut().zip(&ls[j * n + j + 1..(j + 1) * n]) {
                    *xi -= lij * xj;
                }
            }
        }
    }
}

/// Solve `a x = b` for symmetric positive definite `a`.
pub fn spd_solve(a: &DMatrix<f64>, b: &DMatrix<f64>, what: &str) -> Result<DMatrix<f64>> {
    Ok(cholesky(a, what)?.solve(b))
}

/// The standard form S = L⁻¹ K L⁻ᵀ of K φ = λ M φ and the factor L of
/// M = L Lᵀ (`mass` names M in errors).
pub fn standard_form(k: &DMatrix<f64>, m: &DMatrix<f64>, mass: &str) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let l = cholesky(m, mass)?.unpack();
    let x = l.solve_lower_triangular(k).ok_or_else(|| singular_factor(mass))?;
    let s = l.solve_lower_triangular(&x.transpose()).ok_or_else(|| singular_factor(mass))?;
    Ok((s, l))
}

/// φ = L⁻ᵀ y: eigenvectors y of a standard form back in the original
/// coordinates, M-normalised when y is orthonormal.
pub fn from_standard(l: &DMatrix<f64>, y: &DMatrix<f64>, mass: &str) -> Result<DMatrix<f64>> {
    l.transpose().solve_upper_triangular(y).ok_or_else(|| singular_factor(mass))
}

/// K φ = λ M φ through its standard form: ascending λ, M-normalised φ, and
/// the factor L of M (`mass` names M, `problem` the eigenproblem in errors).
pub fn sym_eigen_generalized(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
    mass: &str,
    problem: &str,
) -> Result<(Vec<f64>, DMatrix<f64>, DMatrix<f64>)> {
    let (s, l) = standard_form(k, m, mass)?;
    let (lambda, y) = sym_eigen(&s, problem)?;
    let phi = from_standard(&l, &y, mass)?;
    Ok((lambda, phi, l))
}

fn singular_factor(mass: &str) -> CoreError {
    CoreError::NotPositiveDefinite { what: format!("{mass} (singular factor)") }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues_come_back_sorted_with_their_vectors() {
        let m = DMatrix::from_row_slice(3, 3, &[3.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0]);
        let (vals, vecs) = sym_eigen(&m, "test").unwrap();
        assert_eq!(vals, vec![1.0, 2.0, 3.0]);
        assert!((vecs[(1, 0)].abs() - 1.0).abs() < 1e-15);
        assert!((vecs[(0, 2)].abs() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn indefinite_matrix_is_an_error_not_a_panic() {
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(matches!(cholesky(&m, "M"), Err(CoreError::NotPositiveDefinite { .. })));
    }
    /// A seeded xorshift stream in (−1, 1).
    fn stream(seed: u64) -> impl FnMut() -> f64 {
        let mut x = seed;
        move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// Q diag(λ) Qᵀ with Q orthogonal from the QR of a random matrix.
    fn with_spectrum(lambda: &[f64], seed: u64) -> DMatrix<f64> {
        let n = lambda.len();
        let mut r = stream(seed);
        let q = DMatrix::from_fn(n, n, |_, _| r()).qr().q();
        &q * DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(lambda)) * q.transpose()
    }

    /// Both solvers on `m`: equal eigenvalues to `tol` of the largest, and
    /// orthonormal eigenvectors with small residuals ‖A v − λ v‖.
    fn agree_with_nalgebra(m: &DMatrix<f64>, tol: f64) {
        let n = m.nrows();
        let mut a: Vec<f64> = SymmetricEigen::new(m.clone()).eigenvalues.iter().copied().collect();
        a.sort_by(f64::total_cmp);
        let (b, v) = sym_eigen_small(m, "t").unwrap();
        let scale = a.iter().fold(0.0f64, |s, x| s.max(x.abs())).max(f64::MIN_POSITIVE);
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= tol * scale, "{x} vs {y}");
        }
        assert!((v.transpose() * &v - DMatrix::identity(n, n)).amax() < 1e-13);
        let resid = m * &v - &v * DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&b));
        assert!(resid.amax() <= tol * scale, "residual {}", resid.amax());
    }

    #[test]
    fn projected_solver_gives_w_times_the_eigenvectors() {
        // Same eigenvalues bit for bit (the QL iteration does not depend on the
        // vectors), and W Q from the reflectors equal to W times the full vectors.
        for (seed, n) in (1..30u64).zip((1..16).cycle()) {
            let mut r = stream(seed);
            let a = DMatrix::from_fn(n, n, |_, _| r());
            let m = &a + a.transpose();
            let w = DMatrix::from_fn(1 + (seed as usize) % 6, n, |_, _| r());
            let (vals, vecs) = sym_eigen_small(&m, "t").unwrap();
            let (pvals, wv) = sym_eigen_small_projected(&m, &w, "t").unwrap();
            assert_eq!(vals, pvals);
            assert!((&w * vecs - wv).amax() < 1e-13 * w.amax() * n as f64, "n = {n}");
        }
    }

    #[test]
    fn small_solver_agrees_with_nalgebra_on_random_matrices() {
        for (seed, n) in (1..40u64).zip((1..14).cycle()) {
            let mut r = stream(seed);
            let a = DMatrix::from_fn(n, n, |_, _| r());
            agree_with_nalgebra(&(&a + a.transpose()), 1e-13);
        }
        for n in [20, 40] {
            let mut r = stream(n as u64);
            let a = DMatrix::from_fn(n, n, |_, _| r());
            agree_with_nalgebra(&(&a + a.transpose()), 1e-13);
        }
    }

    #[test]
    fn small_solver_separates_clustered_and_graded_spectra() {
        let clustered = [1.0, 1.0 + 1e-12, 1.0 + 2e-12, 2.0, 2.0, 2.0, 5.0, 5.0 + 1e-9, 9.0, 9.0, 9.0, 9.0, 10.0];
        agree_with_nalgebra(&with_spectrum(&clustered, 7), 1e-13);
        let graded: Vec<f64> = (0..13).map(|i| 10f64.powi(i - 6)).collect();
        agree_with_nalgebra(&with_spectrum(&graded, 11), 1e-13);
        let mut zeros = vec![0.0; 5];
        zeros.extend([3.0, 3.0, 4.0]);
        agree_with_nalgebra(&with_spectrum(&zeros, 3), 1e-13);
    }

    #[test]
    fn small_solver_handles_diagonal_and_tiny_matrices() {
        let m = DMatrix::from_row_slice(3, 3, &[3.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0]);
        let (vals, vecs) = sym_eigen_small(&m, "test").unwrap();
        assert_eq!(vals, vec![1.0, 2.0, 3.0]);
        assert!((vecs[(1, 0)].abs() - 1.0).abs() < 1e-15);
        assert_eq!(sym_eigen_small(&DMatrix::zeros(0, 0), "t").unwrap().0, Vec::<f64>::new());
        assert_eq!(sym_eigen_small(&DMatrix::from_element(1, 1, -2.5), "t").unwrap().0, vec![-2.5]);
        let (v, _) = sym_eigen_small(&DMatrix::zeros(4, 4), "t").unwrap();
        assert_eq!(v, vec![0.0; 4]);
    }

    #[test]
    fn small_solver_reports_non_finite_input_instead_of_looping() {
        let m = DMatrix::from_row_slice(2, 2, &[1.0, f64::NAN, f64::NAN, 1.0]);
        assert!(matches!(sym_eigen_small(&m, "nan"), Err(CoreError::NoConvergence { iterations: 30, .. })));
    }
    #[test]
    fn triangular_solve_inverts_a_cholesky_factor() {
        let mut r = stream(5);
        let a = DMatrix::from_fn(9, 9, |_, _| r());
        let spd = &a * a.transpose() + DMatrix::identity(9, 9);
        let l = cholesky(&spd, "t").unwrap().unpack();
        let b = DMatrix::from_fn(9, 4, |_, _| r());
        let mut x = b.clone();
        solve_lower_in_place(&l, &mut x);
        assert!((&l * &x - &b).amax() < 1e-13);
    }
}
