//! Dense symmetric linear algebra with the guarantees the core needs: sorted
//! eigenvalues, an iteration limit (never an infinite loop), errors instead of
//! panics.

use crate::error::{CoreError, Result};
use nalgebra::{Cholesky, DMatrix, Dyn, SymmetricEigen};

/// Symmetric eigen-decomposition of `(m + mᵀ)/2`, eigenvalues ascending with
/// their eigenvectors as columns in the same order.
pub fn sym_eigen(m: &DMatrix<f64>, what: &str) -> Result<(Vec<f64>, DMatrix<f64>)> {
    let n = m.nrows();
    if n == 0 {
        return Ok((Vec::new(), DMatrix::zeros(0, 0)));
    }
    let sym = (m + m.transpose()) * 0.5;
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

/// Cholesky factor of a symmetric positive definite matrix.
pub fn cholesky(m: &DMatrix<f64>, what: &str) -> Result<Cholesky<f64, Dyn>> {
    let sym = (m + m.transpose()) * 0.5;
    Cholesky::new(sym).ok_or_else(|| CoreError::NotPositiveDefinite { what: what.to_string() })
}

/// Solve `a x = b` for symmetric positive definite `a`.
pub fn spd_solve(a: &DMatrix<f64>, b: &DMatrix<f64>, what: &str) -> Result<DMatrix<f64>> {
    Ok(cholesky(a, what)?.solve(b))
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
}
