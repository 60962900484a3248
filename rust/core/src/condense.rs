//! Per-element static condensation and mechanism separation.
//!
//! Because elastic coordinates of different elements never share a mass entry,
//! the null space of the whole mass matrix is the direct sum of the elements'
//! own null spaces, and likewise for the stiffness. So each element is reduced on
//! its own:
//! 1. massless combinations N (M_ee N = 0, hence M_re N = 0) carry no inertia:
//!    they follow the massive ones quasi-statically, z = −(NᵀKN)⁻¹NᵀKQ y, which is
//!    static (Guyan) condensation, exact here because N has no mass at all;
//! 2. coordinates no spring holds are free mechanisms: they are moved first and
//!    flagged, so the modal solver treats them as extra rigid modes instead of
//!    zero or negative frequencies.
//!
//! Mechanisms are found from the element's structure, not from the size of its
//! stiffness eigenvalues: every element builds its stiffness so that a
//! coordinate held by no spring (a zero rigidity) has an exactly zero row and
//! column, and the stiffness over the other coordinates is positive definite.
//! A threshold on eigenvalues would turn a soft but real spring next to a stiff
//! one into a mechanism (a link with bending 1e14 N·m² lost its 2000 N·m/rad
//! torsion mode), and the spread of a fine beam mesh (~N⁴) alone crosses any
//! fixed threshold (a 500-element beam lost its first mode at 1e-11).

use crate::elements::ElementBlocks;
use crate::error::{CoreError, Result};
use crate::linalg::sym_eigen;
use nalgebra::{DMatrix, Matrix6};

/// Relative size below which a mass eigenvalue of an element counts as zero.
pub const MASSLESS_TOL: f64 = 1e-10;

/// An element after condensation, over [θ, x, c] with c = [mechanisms, elastic].
#[derive(Debug, Clone, PartialEq)]
pub struct Condensed {
    pub m_rr: Matrix6<f64>,
    /// 6 × n_c.
    pub m_re: DMatrix<f64>,
    /// n_c × n_c.
    pub m_ee: DMatrix<f64>,
    /// n_c × n_c, exactly zero in the first `n_mech` rows and columns.
    pub k_ee: DMatrix<f64>,
    /// Number of leading zero-stiffness (mechanism) coordinates.
    pub n_mech: usize,
    /// Raw coordinates = `expand` · condensed coordinates (n_raw × n_c).
    pub expand: DMatrix<f64>,
    /// The element's closed-form K⁻¹ over the condensed coordinates, when it
    /// has one and condensation left its coordinates as they were.
    pub flexibility: Option<DMatrix<f64>>,
}

impl Condensed {
    /// Number of condensed coordinates (mechanisms + elastic).
    pub fn n_coords(&self) -> usize {
        self.m_ee.nrows()
    }
}

/// Raw coordinates held by no spring: their stiffness row and column are exactly zero.
fn free_coordinates(k: &DMatrix<f64>) -> Vec<usize> {
    (0..k.nrows()).filter(|&i| k.row(i).iter().chain(k.column(i).iter()).all(|&x| x == 0.0)).collect()
}

fn massless_mechanism(path: &str) -> CoreError {
    CoreError::Degenerate {
        path: path.to_string(),
        reason: "a combination of its coordinates has neither mass nor stiffness \
                 (a massless mechanism); give the springs that hold it a stiffness > 0"
            .into(),
    }
}

/// Condense one element; `path` names it in errors.
pub fn condense(blocks: ElementBlocks, path: &str) -> Result<Condensed> {
    let c = condense_blocks(blocks, path)?;
    let mut entries = c.m_rr.iter().chain(&c.m_re).chain(&c.m_ee).chain(&c.k_ee);
    if entries.any(|x| !x.is_finite()) {
        // Finite blocks whose condensation overflows (a stiffness of 1.8e308
        // scaled by the massless combinations' elimination).
        return Err(CoreError::invalid(
            path,
            "its condensed mass or stiffness overflows double precision: a value is far outside any \
             physical range (check the units)",
        ));
    }
    Ok(c)
}

/// [`condense`] without the final check.
fn condense_blocks(blocks: ElementBlocks, path: &str) -> Result<Condensed> {
    let n = blocks.n_coords();
    if n == 0 {
        return Ok(Condensed {
            m_rr: blocks.m_rr,
            m_re: blocks.m_re,
            m_ee: blocks.m_ee,
            k_ee: blocks.k_ee,
            n_mech: 0,
            expand: DMatrix::zeros(0, 0),
            flexibility: None,
        });
    }
    let k = &blocks.k_ee;
    let (mu, v) = sym_eigen(&blocks.m_ee, &format!("{path}: mass matrix"))?;
    let mu_max = mu.last().copied().unwrap_or(0.0);
    if !(mu_max > 0.0) {
        return Err(CoreError::Degenerate {
            path: path.to_string(),
            reason: "no coordinate of this element carries mass".into(),
        });
    }
    let free = free_coordinates(k);
    let n_null = mu.iter().take_while(|&&m| m <= MASSLESS_TOL * mu_max).count();
    // With nothing condensed or moved, the coordinates are the raw ones.
    let flexibility = if n_null == 0 && free.is_empty() { blocks.flexibility.clone() } else { None };
    let t = if n_null == 0 {
        // Mechanisms first, then the held coordinates: a permutation.
        let held = (0..n).filter(|i| !free.contains(i));
        let order: Vec<usize> = free.iter().copied().chain(held).collect();
        DMatrix::from_fn(n, n, |r, c| if r == order[c] { 1.0 } else { 0.0 })
    } else {
        let nn = v.columns(0, n_null).into_owned();
        let q = v.columns(n_null, n - n_null).into_owned();
        // Y = Qᵀ E_free: the free coordinates seen in the massive ones. A free
        // direction inside the massless span (Y rank-deficient) is a massless mechanism.
        let y = DMatrix::from_fn(n - n_null, free.len(), |r, c| q[(free[c], r)]);
        if !free.is_empty() {
            let (s, _) = sym_eigen(&(y.transpose() * &y), &format!("{path}: free coordinates"))?;
            if !(s[0] > MASSLESS_TOL) {
                return Err(massless_mechanism(path));
            }
        }
        let knn = nn.transpose() * k * &nn;
        let z =
            crate::linalg::spd_solve(&knn, &(nn.transpose() * k * &q), path).map_err(|_| massless_mechanism(path))?;
        let t0 = q - nn * z;
        if free.is_empty() {
            t0
        } else {
            // Every free coordinate lies in the range of t0 (t0 Y = E_free
            // exactly, since K E_free = 0); keep them as they are and complete
            // with t0 over the complement of Y's range.
            let (_, w) = sym_eigen(&(&y * y.transpose()), &format!("{path}: held coordinates"))?;
            let n_held = n - n_null - free.len();
            let mut t = DMatrix::zeros(n, n - n_null);
            for (c, &i) in free.iter().enumerate() {
                t[(i, c)] = 1.0;
            }
            t.columns_mut(free.len(), n_held).copy_from(&(t0 * w.columns(0, n_held)));
            t
        }
    };
    // K t has exactly zero columns for the free coordinates, so the mechanism
    // rows and columns of the condensed stiffness are exactly zero.
    let k_c = t.transpose() * k * &t;
    let m_ee = t.transpose() * &blocks.m_ee * &t;
    Ok(Condensed {
        m_rr: blocks.m_rr,
        m_re: &blocks.m_re * &t,
        m_ee: (&m_ee + m_ee.transpose()) * 0.5,
        k_ee: (&k_c + k_c.transpose()) * 0.5,
        n_mech: free.len(),
        expand: t,
        flexibility,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blocks(m: &[f64], k: &[f64]) -> ElementBlocks {
        let n = (m.len() as f64).sqrt() as usize;
        ElementBlocks {
            m_rr: Matrix6::identity(),
            m_re: DMatrix::zeros(6, n),
            m_ee: DMatrix::from_row_slice(n, n, m),
            k_ee: DMatrix::from_row_slice(n, n, k),
            flexibility: None,
        }
    }

    #[test]
    fn a_soft_spring_next_to_a_stiff_one_is_elastic_and_a_zero_one_a_mechanism() {
        let c = condense(blocks(&[1.0, 0.0, 0.0, 1.0], &[1e300, 0.0, 0.0, 1e-300]), "e").unwrap();
        assert_eq!(c.n_mech, 0);
        let c = condense(blocks(&[1.0, 0.0, 0.0, 1.0], &[1e300, 0.0, 0.0, 0.0]), "e").unwrap();
        assert_eq!(c.n_mech, 1);
        assert_eq!(c.expand, DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 1.0, 0.0]));
        assert_eq!(c.k_ee, DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 1e300]));
    }

    #[test]
    fn a_free_coordinate_beside_a_condensed_massless_one_keeps_the_raw_pencil() {
        // Coordinate 2 is massless and follows x2 = x1; coordinate 0 is free.
        // Guyan by hand: K = [[0, 0], [0, 1]], M = [[1, .5], [.5, 1]] on (x0, x1),
        // so the finite eigenvalues of the raw pencil are 0 and 4/3.
        let m = [1.0, 0.5, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 0.0];
        let k = [0.0, 0.0, 0.0, 0.0, 2.0, -1.0, 0.0, -1.0, 1.0];
        let c = condense(blocks(&m, &k), "e").unwrap();
        assert_eq!((c.n_mech, c.n_coords()), (1, 2));
        assert_eq!(c.expand.column(0).iter().copied().collect::<Vec<_>>(), [1.0, 0.0, 0.0]);
        assert!(c.k_ee.row(0).iter().chain(c.k_ee.column(0).iter()).all(|&x| x == 0.0));
        let l_inv = crate::linalg::cholesky(&c.m_ee, "m").unwrap().l().try_inverse().unwrap();
        let a = &l_inv * &c.k_ee * l_inv.transpose();
        let (lam, _) = sym_eigen(&((&a + a.transpose()) * 0.5), "k").unwrap();
        assert!(lam[0].abs() < 1e-15 && (lam[1] - 4.0 / 3.0).abs() < 1e-15, "{lam:?}");
    }

    #[test]
    fn a_free_massless_coordinate_is_an_error() {
        let err = condense(blocks(&[1.0, 0.0, 0.0, 0.0], &[1.0, 0.0, 0.0, 0.0]), "e").unwrap_err();
        assert!(matches!(err, CoreError::Degenerate { .. }), "{err}");
    }
}
