//! Hybrid coordinates: the extended rigid set r' = (θ, x, mechanisms) and every
//! element's constrained modes, with the exact deflation of decoupled poles.
//!
//! With A = M_r'r' = L Lᵀ and P = M_r'e Ψ, C = L⁻¹P (d × n) and the hub-free mass
//! is I − CᵀC. A group of equal poles p with columns C_g (d × m) splits by the
//! eigenvectors of the d × d S_g = C_g C_gᵀ: its r_g ≤ d coupled combinations
//! enter the secular matrix through S_g; the m − r_g combinations v with
//! C_g v = 0 (a Householder completion) are unconstrained modes at p with no
//! participation (k = 0 families of identical appendages).

use super::element::{ElementCache, ElementModes};
use crate::description::Description;
use crate::error::{CoreError, Result};
use crate::linalg::{cholesky, sym_eigen};
use nalgebra::DMatrix;
use std::sync::Arc;

/// Poles closer than this (relative) are one pole: identical appendages give
/// constrained frequencies equal to rounding.
pub const POLE_MERGE_TOL: f64 = 1e-12;
/// A combination whose ‖C v‖² is below this is decoupled: its shift off the pole,
/// and its k, are of this order (below it the root is within a few ulp of the pole).
pub const DEFLATE_TOL: f64 = 1e-15;

/// The spacecraft in hybrid coordinates.
pub struct Hybrid {
    pub n_rigid: usize,
    /// M_r'r' (d × d).
    pub a: DMatrix<f64>,
    /// Lower Cholesky factor of `a`.
    pub l: DMatrix<f64>,
    /// L⁻¹ P (d × n).
    pub c: DMatrix<f64>,
    /// Constrained eigenvalues of all elements, element by element (n).
    pub lambda: Vec<f64>,
    pub elements: Vec<Arc<ElementModes>>,
    /// Per element: (offset of its mechanisms in r', offset of its modes).
    pub offsets: Vec<(usize, usize)>,
}

/// An unconstrained mode sitting exactly on a pole: η = Σ coefficient · e_j.
pub struct Deflated {
    pub lambda: f64,
    pub eta: Vec<(usize, f64)>,
}

/// The poles that enter the secular matrix, ascending: pole g with a basis V_g
/// (d × r_g) of its coupling, S_g = V_g V_gᵀ, the bases side by side in one
/// column-major d × Σ r_g buffer (group g owns columns cum[g]..cum[g + 1]), so
/// that a sweep point allocates no matrix per pole.
#[derive(Debug, Clone)]
pub struct Groups {
    pub d: usize,
    pub poles: Vec<f64>,
    pub cum: Vec<usize>,
    pub basis: Vec<f64>,
}

impl Groups {
    /// No group yet, for a rigid set of size `d`.
    pub fn new(d: usize) -> Self {
        Groups { d, poles: Vec::new(), cum: vec![0], basis: Vec::new() }
    }

    /// Add pole `pole` (above the last) with basis `basis` (d × r, column-major);
    /// a basis of rank 0 adds nothing.
    pub fn push(&mut self, pole: f64, basis: &[f64]) {
        if basis.is_empty() {
            return;
        }
        self.poles.push(pole);
        self.basis.extend_from_slice(basis);
        self.cum.push(self.basis.len() / self.d);
    }
}

impl Hybrid {
    /// Gather every element's modes (from `cache`) into hybrid coordinates.
    pub fn assemble(desc: &Description, cache: &mut ElementCache) -> Result<Self> {
        let nr = desc.translation.n_rigid();
        let elements = (0..desc.kinds().len()).map(|j| cache.modes(desc, j)).collect::<Result<Vec<_>>>()?;
        let n_m: usize = elements.iter().map(|e| e.n_mech).sum();
        let n: usize = elements.iter().map(|e| e.n_elastic()).sum();
        let d = nr + n_m;
        let mut a = DMatrix::zeros(d, d);
        let mut p = DMatrix::zeros(d, n);
        let mut lambda = Vec::with_capacity(n);
        let mut offsets = Vec::with_capacity(elements.len());
        let (mut om, mut oe) = (nr, 0);
        for e in &elements {
            let (nm, ne) = (e.n_mech, e.n_elastic());
            a.view_mut((0, 0), (nr, nr)).zip_apply(&e.m_rr.view((0, 0), (nr, nr)), |x, y| *x += y);
            a.view_mut((0, om), (nr, nm)).copy_from(&e.m_rm.rows(0, nr));
            a.view_mut((om, 0), (nm, nr)).copy_from(&e.m_rm.rows(0, nr).transpose());
            a.view_mut((om, om), (nm, nm)).copy_from(&e.m_mm);
            p.view_mut((0, oe), (nr, ne)).copy_from(&e.p_rigid.rows(0, nr));
            p.view_mut((om, oe), (nm, ne)).copy_from(&e.p_mech);
            lambda.extend_from_slice(&e.lambda);
            offsets.push((om, oe));
            om += nm;
            oe += ne;
        }
        let l = cholesky(&a, "rigid-body mass matrix M_rr")?.unpack();
        let c = l.solve_lower_triangular(&p).ok_or_else(|| CoreError::NotPositiveDefinite {
            what: "rigid-body mass matrix M_rr (singular factor)".into(),
        })?;
        Ok(Hybrid { n_rigid: nr, a, l, c, lambda, elements, offsets })
    }

    /// Size of the extended rigid set r'.
    pub fn d(&self) -> usize {
        self.a.nrows()
    }

    /// ‖C‖²; the hub-free mass I − CᵀC is positive definite iff it is < 1.
    pub fn c_norm2(&self) -> Result<f64> {
        let (s, _) = sym_eigen(&(&self.c * self.c.transpose()), "participation Gram matrix CCᵀ")?;
        let c2 = s.last().copied().unwrap_or(0.0);
        if c2 >= 1.0 - 1e-13 {
            return Err(CoreError::NotPositiveDefinite {
                what: format!("hub-free mass matrix M* (‖C‖² = {c2:.16})")
            });
        }
        Ok(c2.max(0.0))
    }

    /// Split the poles into deflated modes and secular-matrix groups.
    pub fn deflate(&self) -> Result<(Vec<Deflated>, Groups)> {
        let mut order: Vec<usize> = (0..self.lambda.len()).collect();
        order.sort_by(|&a, &b| self.lambda[a].total_cmp(&self.lambda[b]));
        let mut deflated = Vec::new();
        let mut groups = Groups::new(self.d());
        let mut start = 0;
        while start < order.len() {
            let first = self.lambda[order[start]];
            let mut end = start + 1;
            while end < order.len() && self.lambda[order[end]] - first <= POLE_MERGE_TOL * first {
                end += 1;
            }
            let members = &order[start..end];
            let pole = members.iter().map(|&j| self.lambda[j]).sum::<f64>() / members.len() as f64;
            if let [j] = members {
                self.split_single(*j, pole, &mut deflated, &mut groups);
            } else {
                let basis = self.split_group(members, pole, &mut deflated)?;
                groups.push(pole, basis.as_slice());
            }
            start = end;
        }
        Ok((deflated, groups))
    }

    /// A lone pole: coupled (basis c_j, S = c cᵀ, rank 1) unless ‖c‖² ≤ [`DEFLATE_TOL`].
    fn split_single(&self, j: usize, pole: f64, deflated: &mut Vec<Deflated>, groups: &mut Groups) {
        let d = self.d();
        let c = &self.c.as_slice()[j * d..(j + 1) * d];
        if c.iter().map(|x| x * x).sum::<f64>() <= DEFLATE_TOL {
            deflated.push(Deflated { lambda: pole, eta: vec![(j, 1.0)] });
        } else {
            groups.push(pole, c);
        }
    }

    /// A pole of multiplicity m > 1 with columns C_g (d × m). Its coupled part is
    /// S_g = C_g C_gᵀ = W σ Wᵀ (d × d, so rank r ≤ d by construction): the r
    /// combinations V = C_gᵀ W σ^(−1/2) (orthonormal in ℝ^m) enter the secular
    /// matrix; the m − r combinations orthogonal to V (a Householder completion
    /// of V) have C_g v = 0: unconstrained modes at the pole with k = 0.
    /// Eigenvalues of S_g below the rounding of its entries, 8 m ε tr S_g (or
    /// [`DEFLATE_TOL`]), are zero: their combinations are deflated and dropped
    /// from S_g, so the rank the root counts use and S_g itself agree. Returns the
    /// basis V_g = W σ^(1/2) over the kept eigenvalues (S_g = V_g V_gᵀ).
    fn split_group(&self, members: &[usize], pole: f64, deflated: &mut Vec<Deflated>) -> Result<DMatrix<f64>> {
        let cg = self.c.select_columns(members);
        let (m, d) = (members.len(), cg.nrows());
        let sg = &cg * cg.transpose();
        let (sigma, w) = sym_eigen(&sg, "pole group participation C_g C_gᵀ")?;
        let tol = DEFLATE_TOL.max(8.0 * m as f64 * f64::EPSILON * sg.trace());
        let keep: Vec<usize> = (0..d).filter(|&k| sigma[k] > tol).collect();
        let r = keep.len();
        let mut v = DMatrix::zeros(m, r);
        let mut basis = DMatrix::zeros(d, r);
        for (c, &k) in keep.iter().enumerate() {
            let wk = w.column(k);
            v.column_mut(c).copy_from(&(cg.tr_mul(&wk) / sigma[k].sqrt()));
            basis.column_mut(c).copy_from(&(wk * sigma[k].sqrt()));
        }
        // Rows r.. of Qᵀ (full Householder Q of V) span the complement of V.
        let mut qt = DMatrix::identity(m, m);
        if r > 0 {
            nalgebra::linalg::QR::new(v).q_tr_mul(&mut qt);
        }
        for row in r..m {
            let eta = members.iter().enumerate().map(|(c, &j)| (j, qt[(row, c)])).collect();
            deflated.push(Deflated { lambda: pole, eta });
        }
        Ok(basis)
    }
}
