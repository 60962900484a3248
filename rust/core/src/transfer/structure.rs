//! C(s) and D(s) straight from the structure, without eigenvectors (the paper's
//! route to eq. 8): over condensed coordinates split into r' = (rigid,
//! zero-stiffness mechanisms) and elastic e,
//!
//!   W(u) = J_α [(M u + K)⁻¹]_αα = D(u)/(u C(u)),
//!   C(u) = det(K_ee + u M*)/det M*,            M*  = M_ee − M_er' M_r'r'⁻¹ M_r'e,
//!   D(u) = (J_α/J_hf) det(K_ee + u M*_α)/det M*_α,
//!
//! where M*_α eliminates r' without the axis α (the hub clamped about α): the
//! zeros of W are the clamped-hub frequencies. Each determinant is the
//! characteristic polynomial of S = L⁻¹ K_ee L⁻ᵀ (M* = L Lᵀ), from its
//! Householder tridiagonal form by the three-term recurrence.

use super::Polynomials;
use crate::assembly::condensed_model;
use crate::description::Description;
use crate::error::{CoreError, Result};
use crate::linalg::{cholesky, standard_form};
use nalgebra::{DMatrix, SymmetricTridiagonal};

fn sub(m: &DMatrix<f64>, rows: &[usize], cols: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), cols.len(), |r, c| m[(rows[r], cols[c])])
}

/// det(u I + S) (ascending in u) for S = L⁻¹ K L⁻ᵀ, M* = L Lᵀ.
fn char_poly(k: &DMatrix<f64>, m_star: &DMatrix<f64>, what: &str) -> Result<Vec<f64>> {
    let n = k.nrows();
    if n == 0 {
        return Ok(vec![1.0]);
    }
    let (s, _) = standard_form(k, m_star, what)?;
    let tri = SymmetricTridiagonal::new((&s + s.transpose()) * 0.5);
    let (a, b) = (tri.diagonal(), tri.off_diagonal());
    let mut prev: Vec<f64> = vec![1.0];
    let mut cur: Vec<f64> = vec![a[0], 1.0];
    for i in 1..n {
        let mut next = vec![0.0; i + 2];
        for (j, &cj) in cur.iter().enumerate() {
            next[j] += a[i] * cj;
            next[j + 1] += cj;
        }
        let b2 = b[i - 1] * b[i - 1];
        for (j, &pj) in prev.iter().enumerate() {
            next[j] -= b2 * pj;
        }
        prev = std::mem::replace(&mut cur, next);
    }
    Ok(cur)
}

/// M_ee − M_eq M_qq⁻¹ M_qe over the coordinates `q` eliminated.
fn hub_free_mass(m: &DMatrix<f64>, q: &[usize], e: &[usize], what: &str) -> Result<DMatrix<f64>> {
    let a = sub(m, q, q);
    let b = sub(m, q, e);
    let ab = cholesky(&a, what)?.solve(&b);
    Ok(sub(m, e, e) - b.transpose() * ab)
}

/// The polynomials of axis `axis` (0, 1, 2) of a spacecraft, from M and K
/// only, and J_α = 1/[M_rr⁻¹]_αα (kg·m²) that turns α/f into α/Γ.
pub fn structure_polynomials(desc: &Description, axis: usize) -> Result<(Polynomials, f64)> {
    if axis > 2 {
        return Err(CoreError::invalid("axis", format!("must be 0, 1 or 2, got {axis}")));
    }
    let model = condensed_model(desc)?;
    let (m, k, nr) = (&model.mass, &model.stiffness, model.n_rigid);
    let n = m.nrows();
    let free = |i: usize| i < nr || (0..n).all(|j| k[(i, j)] == 0.0);
    let q: Vec<usize> = (0..n).filter(|&i| free(i)).collect();
    let e: Vec<usize> = (0..n).filter(|&i| !free(i)).collect();
    let q_clamped: Vec<usize> = q.iter().copied().filter(|&i| i != axis).collect();
    let k_ee = sub(k, &e, &e);
    let c = char_poly(&k_ee, &hub_free_mass(m, &q, &e, "rigid-body mass matrix M_r'r'")?, "hub-free mass M*")?;
    let d_monic = char_poly(
        &k_ee,
        &hub_free_mass(m, &q_clamped, &e, "clamped-axis mass matrix")?,
        "clamped-axis hub-free mass M*_α",
    )?;
    let rigid: Vec<usize> = (0..nr).collect();
    let j_inv = cholesky(&sub(m, &rigid, &rigid), "rigid-body mass matrix M_rr")?.inverse();
    let m_inv = cholesky(m, "condensed mass matrix")?.inverse();
    let gain = m_inv[(axis, axis)] / j_inv[(axis, axis)];
    let d: Vec<f64> = d_monic.iter().map(|x| x * gain).collect();
    // The coefficients are products of up to n eigenvalues: a structure whose
    // frequencies span far enough (a 4-element beam 5e-7 m long) overflows them.
    if !c.iter().chain(&d).all(|x| x.is_finite()) {
        return Err(CoreError::IllConditioned {
            what: "transfer-function polynomials".into(),
            reason: "their coefficients overflow double precision: the structure's frequencies span too many \
                     orders of magnitude for the polynomial form; use the modal (partial-fraction) form"
                .into(),
        });
    }
    Ok((Polynomials { c, d }, 1.0 / j_inv[(axis, axis)]))
}
