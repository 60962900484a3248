//! One element's constrained (hub-fixed) modes K ψ = λ M ψ, and the element
//! in those coordinates.
//!
//! A mesh (a beam) is where the assembled stiffness fails the soft modes: a
//! smooth mode's strain energy is ~N⁴ below the sizes of K's entries, so K φ
//! (in the eigensolver's backward error and in any Rayleigh quotient) loses
//! that many digits, ε·λ_max absolute, whatever the solver. The element's
//! closed-form flexibility F = K⁻¹ has no cancelling entry: the reciprocal
//! problem F M ψ = μ ψ, μ = 1/λ, leaves μ with an error ~ε·μ_max, so mode j
//! keeps ~ε·λ_j/λ_0 where the direct problem keeps ~ε·λ_max/λ_j. The soft
//! modes are taken from F, the stiff ones from K, split near √(λ_0 λ_max):
//! every mode then keeps at least ~ε·√(λ_max/λ_0) (8e-11 in ω² for a
//! 200-element boom, against 2e-8 from K alone).
//!
//! The dense route puts such an element in its constrained-mode coordinates
//! (K → diag λ, M → I, an exact change of coordinates), where Rayleigh–Ritz
//! sums positive terms only; the structured route uses the modes directly.

use crate::condense::Condensed;
use crate::error::{CoreError, Result};
use crate::linalg::{from_standard, sym_eigen, sym_eigen_generalized};
use crate::soft_modes::{has_soft_modes, refine_spread};
use nalgebra::{DMatrix, DVector};

/// Ascending λ and M-normalised ψ of K ψ = λ M ψ; `flexibility` is K⁻¹ in
/// closed form when the element has one; `path` names the element in errors.
pub fn constrained_modes(
    m: &DMatrix<f64>,
    k: &DMatrix<f64>,
    flexibility: Option<&DMatrix<f64>>,
    path: &str,
) -> Result<(Vec<f64>, DMatrix<f64>)> {
    let mass = format!("{path}: elastic mass");
    let (mut lam, mut psi, l) = sym_eigen_generalized(k, m, &mass, &format!("{path}: constrained modes"))?;
    match flexibility {
        Some(f) if has_soft_modes(&lam) => soft_modes_from(f, &l, &mut lam, &mut psi, path, &mass)?,
        // An element whose own stiffnesses spread widely (bending 1e9 N·m² next
        // to torsion 3000: 6e-10 in ω unrefined) is refined as the craft is.
        _ => refine_spread(&mut lam, &mut psi, m, k)?,
    }
    Ok((lam, psi))
}

/// The soft end of the direct solution replaced by the reciprocal one
/// Lᵀ F L y = μ y (M = L Lᵀ, ψ = L⁻ᵀ y, M-normalised), split at the widest
/// relative gap whose two modes lie within a factor 4 of √(λ_0 λ_max), so a
/// close pair is not torn apart when a wider gap is near.
fn soft_modes_from(
    f: &DMatrix<f64>,
    l: &DMatrix<f64>,
    lam: &mut [f64],
    psi: &mut DMatrix<f64>,
    path: &str,
    mass: &str,
) -> Result<()> {
    let n = lam.len();
    let a = l.transpose() * f * l;
    let (mu, y) = sym_eigen(&((&a + a.transpose()) * 0.5), &format!("{path}: flexibility modes"))?;
    if !(mu[0] > 0.0 && mu[n - 1].is_finite()) {
        return Err(CoreError::NotPositiveDefinite { what: format!("{path}: flexibility") });
    }
    let soft = from_standard(l, &y, mass)?;
    let middle = (lam[n - 1] / mu[n - 1]).sqrt();
    let split = (1..n)
        .filter(|&s| lam[s - 1] >= middle / 4.0 && lam[s] <= middle * 4.0)
        .max_by(|&a, &b| (lam[a] / lam[a - 1]).total_cmp(&(lam[b] / lam[b - 1])))
        .unwrap_or_else(|| lam.iter().take_while(|&&x| x < middle).count().max(1));
    // Mode j (ascending λ) is the (j + 1)-th largest μ.
    for j in 0..split {
        lam[j] = 1.0 / mu[n - 1 - j];
        psi.column_mut(j).copy_from(&soft.column(n - 1 - j));
    }
    Ok(())
}

/// An element with a closed-form flexibility over its constrained-mode
/// coordinates η (raw = expand Ψ η): M_ee → I, K_ee → diag λ, M_re → M_re Ψ;
/// any other element as it is.
pub fn in_constrained_modes(c: Condensed, path: &str) -> Result<Condensed> {
    let Some(f) = c.flexibility.as_ref() else { return Ok(c) };
    debug_assert_eq!(c.n_mech, 0, "condensation keeps a flexibility only when it moved nothing");
    let (lam, psi) = constrained_modes(&c.m_ee, &c.k_ee, Some(f), path)?;
    let n = lam.len();
    Ok(Condensed {
        m_rr: c.m_rr,
        m_re: &c.m_re * &psi,
        m_ee: DMatrix::identity(n, n),
        k_ee: DMatrix::from_diagonal(&DVector::from_vec(lam)),
        n_mech: 0,
        expand: &c.expand * &psi,
        flexibility: None,
    })
}
