//! The soft end of a dense modal solution, refined: Rayleigh–Ritz on the soft
//! span, and the reciprocal problem M* φ = μ K φ beyond its reach. Serves the
//! dense route and each element's constrained modes, which spread as widely
//! when an element is stiff in bending and soft in torsion.

use crate::error::{CoreError, Result};
use crate::linalg::{cholesky, solve_lower_in_place, sym_eigen, sym_eigen_generalized};
use nalgebra::DMatrix;

/// Below this fraction of the largest ω², the modes from the dense route are
/// refined (see [`refine_soft_modes`]): there its absolute error ~ε·ω²_max
/// would exceed ~2e-11 relative (at 1e-6 a mode just above it kept 1.2e-10 in
/// ω, beyond the routes' 1e-10 agreement; the bundled examples spread ω² over
/// at most 5e4 and stay unrefined).
const SOFT_MODE_RATIO: f64 = 1e-5;

/// Rayleigh–Ritz on the soft modes, in the original coordinates.
///
/// The symmetric eigensolver leaves each ω² with an absolute error ~ε·ω²_max
/// (2e-4 relative for a soft hinge next to one 1e12 times stiffer), and mixes
/// the eigenvectors of soft modes whose gap is small next to ω²_max. The soft
/// modes' span, though, is accurate to ~ε (it is well separated from the stiff
/// modes), so the small problem ΦᵀKΦ y = ω² ΦᵀM*Φ y over that span gives their
/// ω² and shapes to full relative precision. What it cannot remove: the
/// computed span carries components ~ε along the stiff modes, which put
/// ~ε²·ω²_max into ΦᵀKΦ; modes below [`RITZ_LIMIT`] · ω²_max are therefore
/// taken from the reciprocal problem ([`soft_modes_from_flexibility`]).
/// docs/robustness.md has the measurements.
///
/// The same function refines the small-μ end of the reciprocal problem
/// M* φ = μ K φ, called with the two matrices swapped.
fn refine_soft_modes(
    lambda: &mut [f64],
    phi: &mut DMatrix<f64>,
    m_star: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<()> {
    // The soft span's own problem has the same absolute error ~ε·(its largest
    // ω²): when the soft modes themselves spread beyond 1/SOFT_MODE_RATIO (a
    // fine beam mesh: ω² over 1e13), the softest of them are refined again,
    // over a smaller span each time.
    let mut top = lambda.len();
    while top > 0 {
        let lam_max = lambda[top - 1];
        let n_soft = lambda[..top].iter().take_while(|&&l| l < SOFT_MODE_RATIO * lam_max).count();
        // (A rounding-negative largest ω² would count itself: no refinement then.)
        if n_soft == 0 || n_soft == top || !(lam_max > 0.0) {
            break;
        }
        let soft = phi.columns(0, n_soft).into_owned();
        let k_s = soft.transpose() * k * &soft;
        let m_s = soft.transpose() * m_star * &soft;
        let (mu, rotation, _) =
            sym_eigen_generalized(&k_s, &m_s, "hub-free mass matrix M* on the soft modes", "soft-mode eigenproblem")?;
        phi.columns_mut(0, n_soft).copy_from(&(soft * rotation));
        lambda[..n_soft].copy_from_slice(&mu);
        top = n_soft;
    }
    Ok(())
}

/// Below this fraction of the largest ω², the Rayleigh–Ritz refinement no
/// longer resolves a mode: its ω² carries ~ε²·ω²_max from the stiff
/// components of the soft span (5e-14 relative at the limit).
const RITZ_LIMIT: f64 = 1e-18;

/// Whether refined ascending ω² start below [`RITZ_LIMIT`] of the largest.
fn beyond_ritz(lambda: &[f64]) -> bool {
    let lam_max = lambda.last().copied().unwrap_or(0.0);
    lam_max > 0.0 && lambda[0] < RITZ_LIMIT * lam_max
}

/// Soft modes for stiffness spreads beyond the reach of Rayleigh–Ritz.
///
/// The reciprocal (flexibility) problem M* φ = μ K φ, μ = 1/ω², is the mirror
/// image of the direct one: K (positive definite: the mechanisms are in r', and
/// each element's stiffness over its other coordinates is positive definite)
/// is scaled to unit diagonal and factored, the eigensolver leaves μ
/// with an absolute error ~ε·μ_max, i.e. full precision at the soft end, and
/// [`refine_soft_modes`] with the matrices swapped refines its small-μ end.
/// With the same rule on both sides, the direct route resolves the modes with
/// ω² ≥ RITZ_LIMIT·ω²_max and the reciprocal one those with
/// ω² ≤ ω²_min/RITZ_LIMIT. The lowest s modes are taken from the reciprocal
/// problem and the others from the direct one, s at the widest relative gap
/// among the splits where both sides are resolved (so a pair of close modes is
/// never torn apart when a wider gap exists); if some mode is resolved by
/// neither (only for spreads beyond 1e36), [`CoreError::IllConditioned`]. The
/// modes taken from the reciprocal problem are made M*-orthonormal, softest
/// first, and get their ω² as Rayleigh quotients.
fn soft_modes_from_flexibility(
    lambda: &mut [f64],
    phi: &mut DMatrix<f64>,
    m_star: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<()> {
    let n = lambda.len();
    let d: Vec<f64> = (0..n).map(|i| 1.0 / k[(i, i)].sqrt()).collect();
    let scaled = |a: &DMatrix<f64>| DMatrix::from_fn(n, n, |r, c| a[(r, c)] * d[r] * d[c]);
    let l = cholesky(&scaled(k), "elastic stiffness K_ee (reciprocal modal problem)")?.unpack();
    let mut l_inv = DMatrix::identity(n, n);
    solve_lower_in_place(&l, &mut l_inv);
    let x = &l_inv * scaled(m_star) * l_inv.transpose();
    let (mut mu, z) = sym_eigen(&((&x + x.transpose()) * 0.5), "reciprocal modal eigenproblem")?;
    let mut psi = l_inv.transpose() * z;
    psi.row_iter_mut().zip(&d).for_each(|(mut row, &di)| row *= di);
    refine_soft_modes(&mut mu, &mut psi, k, m_star)?;
    // μ ascending is ω² descending; the resolved modes are the largest μ.
    let mu_max = mu[n - 1];
    if !(mu_max > 0.0 && mu_max.is_finite()) {
        return Err(CoreError::NotPositiveDefinite {
            what: "hub-free mass matrix M* (reciprocal modal problem)".into(),
        });
    }
    let n_reciprocal = mu.iter().rev().take_while(|&&m| m >= RITZ_LIMIT * mu_max).count();
    let lam_max = lambda[n - 1];
    let n_direct = lambda.iter().rev().take_while(|&&l| l >= RITZ_LIMIT * lam_max).count();
    if n_reciprocal + n_direct < n {
        // The highest ω² the soft end resolves and the lowest the stiff end does.
        let (lo, hi) = (1.0 / mu[n - n_reciprocal], lambda[n - n_direct]);
        return Err(CoreError::IllConditioned {
            what: "dense modal eigenproblem".into(),
            reason: format!(
                "the elastic stiffnesses spread ω² over {:.1e}, and {} mode(s) between ω = {:.3e} and \
                 {:.3e} rad/s are resolved in double precision neither from the soft end nor from the \
                 stiff end; use solver=\"structured\" (it solves each element's frequencies on its own), \
                 or, since an element 1e12 times stiffer than the rest already moves as if rigid, lower \
                 the largest stiffnesses so that ω² spreads over less than 1e36",
                lam_max * mu_max,
                n - n_reciprocal - n_direct,
                lo.sqrt(),
                hi.sqrt()
            ),
        });
    }
    // Reciprocal mode j (ascending ω²) is column n − 1 − j of psi, K-normalised.
    let split = (n - n_direct..=n_reciprocal.min(n - 1))
        .max_by(|&a, &b| (lambda[a] * mu[n - a]).total_cmp(&(lambda[b] * mu[n - b])))
        .unwrap_or(n - n_direct);
    for j in 0..split {
        let col = psi.column(n - 1 - j) * mu[n - 1 - j].sqrt().recip();
        phi.column_mut(j).copy_from(&col);
    }
    // A reciprocal mode is K-orthogonal to the softer ones only to ~ε, which
    // M*-normalised is ~ε·ω_j/ω_i of mode i in mode j (2e-12 in k at a ratio
    // 7e7 of ω²): Gram–Schmidt in M*, softest first, Φ ← Φ L⁻ᵀ with ΦᵀM*Φ = LLᵀ.
    let cols = phi.columns(0, split).into_owned();
    let l = cholesky(&(cols.transpose() * m_star * &cols), "hub-free mass matrix M* on the soft modes")?.unpack();
    let ortho = l.solve_lower_triangular(&cols.transpose()).ok_or_else(singular)?.transpose();
    // The eigenvalue μ_j is off by ~ε·μ_max (2e-10 relative at μ_max/μ_j = 1e6,
    // below the refined range); the Rayleigh quotient's error is quadratic in the
    // vector's, which is accurate to ~ε·μ_max/gap in the K norm.
    for (j, lam) in lambda[..split].iter_mut().enumerate() {
        let col = ortho.column(j);
        *lam = (col.transpose() * k * col)[0] / (col.transpose() * m_star * col)[0];
    }
    phi.columns_mut(0, split).copy_from(&ortho);
    Ok(())
}

/// The soft end of a dense solution of K φ = λ M φ (ascending λ, M-normalised φ)
/// refined in place: Rayleigh–Ritz on the soft span, and the reciprocal problem
/// beyond its reach. Serves the dense route and each element's constrained
/// modes (an element stiff in bending and soft in torsion spreads as widely).
pub(crate) fn refine_spread(
    lambda: &mut [f64],
    phi: &mut DMatrix<f64>,
    m: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<()> {
    refine_soft_modes(lambda, phi, m, k)?;
    if beyond_ritz(lambda) {
        soft_modes_from_flexibility(lambda, phi, m, k)?;
    }
    Ok(())
}

/// Whether ascending ω² start with modes below [`SOFT_MODE_RATIO`] of the largest.
pub(crate) fn has_soft_modes(lambda: &[f64]) -> bool {
    let lam_max = lambda.last().copied().unwrap_or(0.0);
    lambda.first().is_some_and(|&l| l < SOFT_MODE_RATIO * lam_max)
}

fn singular() -> CoreError {
    CoreError::NotPositiveDefinite { what: "hub-free mass matrix M* (singular factor)".into() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refinement_stops_on_rounding_negative_frequencies() {
        // All ω² below zero by rounding: each counts as "soft" next to the
        // largest, which once kept the repeated refinement going for ever.
        let mut lambda = [-1e-20, -1e-30];
        let mut phi = DMatrix::identity(2, 2);
        let (m, k) = (DMatrix::identity(2, 2), DMatrix::from_diagonal(&nalgebra::DVector::from_vec(lambda.to_vec())));
        refine_soft_modes(&mut lambda, &mut phi, &m, &k).unwrap();
        assert_eq!(lambda, [-1e-20, -1e-30]);
    }
}
