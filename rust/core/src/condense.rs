//! Per-element static condensation and mechanism separation.
//!
//! Because elastic coordinates of different elements never share a mass entry,
//! the null space of the whole mass matrix is the direct sum of the elements'
//! own null spaces, and likewise for the stiffness. So each element is reduced on
//! its own:
//! 1. massless combinations N (M_ee N = 0, hence M_re N = 0) carry no inertia:
//!    they follow the massive ones quasi-statically, z = −(NᵀKN)⁻¹NᵀKQ y, which is
//!    static (Guyan) condensation, exact here because N has no mass at all;
//! 2. zero-stiffness combinations of what remains are free mechanisms: they are
//!    moved first and flagged, so the modal solver treats them as extra rigid
//!    modes instead of zero or negative frequencies.

use crate::elements::ElementBlocks;
use crate::error::{CoreError, Result};
use crate::linalg::sym_eigen;
use nalgebra::{DMatrix, Matrix6};

/// Relative size below which a mass eigenvalue of an element counts as zero.
pub const MASSLESS_TOL: f64 = 1e-10;
/// Relative size below which a stiffness eigenvalue of an element counts as zero.
pub const MECHANISM_TOL: f64 = 1e-11;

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
}

impl Condensed {
    /// Number of condensed coordinates (mechanisms + elastic).
    pub fn n_coords(&self) -> usize {
        self.m_ee.nrows()
    }
}

/// Condense one element; `path` names it in errors.
pub fn condense(blocks: ElementBlocks, path: &str) -> Result<Condensed> {
    let n = blocks.n_coords();
    if n == 0 {
        return Ok(Condensed {
            m_rr: blocks.m_rr,
            m_re: blocks.m_re,
            m_ee: blocks.m_ee,
            k_ee: blocks.k_ee,
            n_mech: 0,
            expand: DMatrix::zeros(0, 0),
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
    let n_null = mu.iter().take_while(|&&m| m <= MASSLESS_TOL * mu_max).count();
    let mut t = if n_null == 0 {
        DMatrix::identity(n, n)
    } else {
        let nn = v.columns(0, n_null).into_owned();
        let q = v.columns(n_null, n - n_null).into_owned();
        let knn = nn.transpose() * k * &nn;
        let (kappa, _) = sym_eigen(&knn, &format!("{path}: stiffness of massless combinations"))?;
        if !(kappa[0] > MECHANISM_TOL * k.amax()) {
            return Err(CoreError::Degenerate {
                path: path.to_string(),
                reason: "a combination of its coordinates has neither mass nor stiffness \
                         (a massless mechanism); give the springs that hold it a stiffness > 0"
                    .into(),
            });
        }
        let coupling = nn.transpose() * k * &q;
        let z = crate::linalg::spd_solve(&knn, &coupling, path)?;
        q - nn * z
    };
    let mut k_c = t.transpose() * k * &t;
    k_c = (&k_c + k_c.transpose()) * 0.5;
    let (kappa, w) = sym_eigen(&k_c, &format!("{path}: condensed stiffness"))?;
    let k_max = kappa.last().copied().unwrap_or(0.0).max(0.0);
    let n_mech = kappa.iter().take_while(|&&x| x <= MECHANISM_TOL * k_max).count();
    if n_mech > 0 {
        // Mechanisms first; their stiffness is exactly zero by construction.
        t = &t * &w;
        k_c = DMatrix::zeros(kappa.len(), kappa.len());
        for i in n_mech..kappa.len() {
            k_c[(i, i)] = kappa[i];
        }
    }
    let m_ee = t.transpose() * &blocks.m_ee * &t;
    Ok(Condensed {
        m_rr: blocks.m_rr,
        m_re: &blocks.m_re * &t,
        m_ee: (&m_ee + m_ee.transpose()) * 0.5,
        k_ee: k_c,
        n_mech,
        expand: t,
    })
}
