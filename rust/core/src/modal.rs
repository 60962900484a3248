//! The modal physical model (the paper's eq. 7–13, docs/theory.rst sections 3-5).
//!
//! Over condensed coordinates, partition r' = (rigid [θ, x], free mechanisms) and
//! elastic e. Eliminating r̈' gives the hub-free mass M* = M_ee − M_er' M_r'r'⁻¹
//! M_r'e; the unconstrained modes solve K_ee φ = ω² M* φ with φᵀM*φ = 1, and
//! L_i = M_r'r'⁻¹ M_r'e φ_i is the participation of mode i in the rigid
//! coordinates. The hub attitude answers a hub torque as
//! θ(s) = [J⁻¹/s² + Σ_mech ℓ ℓᵀ/s² + Σ_i L_iθ L_iθᵀ/(s² + ω_i²)] Γ(s), so per axis
//! α/f = 1/s² + Σ k_i/(s² + ω_i²) with f = Γ_α/J_α and k_i = J_α L_iα².

use crate::assembly::condensed_elements;
use crate::condense::Condensed;
use crate::constrained::in_constrained_modes;
use crate::description::{Description, Translation};
use crate::error::{CoreError, Result};
use crate::linalg::{cholesky, solve_lower_in_place, sym_eigen, sym_eigen_small_projected, SMALL_EIGEN_MAX};
use crate::soft_modes::{has_soft_modes, refine_spread};
use nalgebra::{DMatrix, Matrix3};
use std::ops::Range;

/// Options of the modal solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalOptions {
    /// Two eigenvalues ω² closer than `cluster_tol` · ω² form one cluster of
    /// equal frequencies, rotated to a canonical basis.
    pub cluster_tol: f64,
}

impl Default for ModalOptions {
    fn default() -> Self {
        ModalOptions { cluster_tol: 1e-9 }
    }
}

/// The three-axis modal physical model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalSolution {
    pub translation: Translation,
    /// Unconstrained frequencies ω_i, ascending (rad/s).
    pub omega: Vec<f64>,
    /// L_i over the rigid coordinates [θ, x] (n_rigid × n_modes), per √(kg·m²).
    pub participation: DMatrix<f64>,
    /// Participation of the zero-frequency mechanism modes (n_rigid × n_mech).
    pub mechanisms: DMatrix<f64>,
    /// J: inertia of the undeformed craft (about the system CoM when free), kg·m².
    pub inertia: Matrix3<f64>,
    /// J⁻¹, the attitude block of M_rr⁻¹.
    pub inertia_inv: Matrix3<f64>,
    /// Equal-frequency groups of more than one mode (index ranges into `omega`).
    pub clusters: Vec<Range<usize>>,
    /// Mode shapes over the raw elastic coordinates of the elements, with the
    /// massless and mechanism coordinates following (n_raw × n_modes).
    pub shapes: DMatrix<f64>,
}

/// The single-axis model (eq. 13) extracted from a [`ModalSolution`].
#[derive(Debug, Clone, PartialEq)]
pub struct AxisModel {
    /// 0, 1, 2 for x, y, z.
    pub axis: usize,
    /// J_α = 1/[J⁻¹]_αα (kg·m²).
    pub inertia: f64,
    /// ω_i ascending (rad/s).
    pub omega: Vec<f64>,
    /// Excitability coefficients k_i = J_α L_iα² (dimensionless).
    pub k: Vec<f64>,
    /// L_iα (per √(kg·m²)); within an equal-frequency cluster concentrated in its
    /// first mode, so the others have k = 0.
    pub participation: Vec<f64>,
    /// k of the zero-frequency mechanism modes (concentrated likewise).
    pub mechanism_k: Vec<f64>,
}

/// Split the condensed elements into r' = (rigid, mechanisms) and elastic blocks.
struct Partitioned {
    n_rigid: usize,
    /// M_r'r' and M_r'e.
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    m_ee: DMatrix<f64>,
    k_ee: DMatrix<f64>,
    /// Per element: (mechanism offset in r', elastic offset, n_mech, n_elastic).
    offsets: Vec<(usize, usize, usize, usize)>,
    expand: Vec<DMatrix<f64>>,
}

fn partition(translation: Translation, elems: &[&Condensed]) -> Partitioned {
    let nr = translation.n_rigid();
    let n_m: usize = elems.iter().map(|e| e.n_mech).sum();
    let n_e: usize = elems.iter().map(|e| e.n_coords() - e.n_mech).sum();
    let mut a = DMatrix::zeros(nr + n_m, nr + n_m);
    let mut b = DMatrix::zeros(nr + n_m, n_e);
    let mut m_ee = DMatrix::zeros(n_e, n_e);
    let mut k_ee = DMatrix::zeros(n_e, n_e);
    let (mut om, mut oe) = (nr, 0);
    let mut offsets = Vec::with_capacity(elems.len());
    for e in elems {
        let (nm, ne) = (e.n_mech, e.n_coords() - e.n_mech);
        a.view_mut((0, 0), (nr, nr)).zip_apply(&e.m_rr.view((0, 0), (nr, nr)), |x, y| *x += y);
        let re = e.m_re.rows(0, nr);
        a.view_mut((0, om), (nr, nm)).copy_from(&re.columns(0, nm));
        a.view_mut((om, 0), (nm, nr)).copy_from(&re.columns(0, nm).transpose());
        a.view_mut((om, om), (nm, nm)).copy_from(&e.m_ee.view((0, 0), (nm, nm)));
        b.view_mut((0, oe), (nr, ne)).copy_from(&re.columns(nm, ne));
        b.view_mut((om, oe), (nm, ne)).copy_from(&e.m_ee.view((0, nm), (nm, ne)));
        m_ee.view_mut((oe, oe), (ne, ne)).copy_from(&e.m_ee.view((nm, nm), (ne, ne)));
        k_ee.view_mut((oe, oe), (ne, ne)).copy_from(&e.k_ee.view((nm, nm), (ne, ne)));
        offsets.push((om, oe, nm, ne));
        om += nm;
        oe += ne;
    }
    let expand = elems.iter().map(|e| e.expand.clone()).collect();
    Partitioned { n_rigid: nr, a, b, m_ee, k_ee, offsets, expand }
}

/// Canonical basis of a group of modes: rotate by the right singular vectors of
/// their attitude participation (largest first), so at most three members carry
/// attitude participation and each is well defined.
pub(crate) fn canonical_rotation(att: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let g = att.transpose() * att;
    let (_, v) = sym_eigen(&g, "cluster participation")?;
    let p = v.ncols();
    Ok(DMatrix::from_fn(p, p, |r, c| v[(r, p - 1 - c)]))
}

/// Flip column signs so the largest attitude participation is positive (or the
/// largest shape entry, for modes the hub torque cannot reach).
pub(crate) fn normalise_signs(part: &mut DMatrix<f64>, shapes: &mut DMatrix<f64>) {
    let scale = (0..part.ncols()).map(|i| part.fixed_view::<3, 1>(0, i).norm()).fold(0.0, f64::max);
    for i in 0..part.ncols() {
        let att = part.fixed_view::<3, 1>(0, i);
        let lead = if att.norm() > 1e-12 * scale && scale > 0.0 {
            att[att.iamax()]
        } else if shapes.nrows() > 0 {
            let col = shapes.column(i);
            col[col.iamax()]
        } else {
            1.0
        };
        if lead < 0.0 {
            part.column_mut(i).neg_mut();
            if shapes.nrows() > 0 {
                shapes.column_mut(i).neg_mut();
            }
        }
    }
}

/// Index ranges of consecutive eigenvalues within `tol` (relative) of each other.
pub(crate) fn find_clusters(lambda: &[f64], tol: f64) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=lambda.len() {
        let split = i == lambda.len() || lambda[i] - lambda[i - 1] > tol * lambda[i].abs();
        if split {
            if i - start > 1 {
                out.push(start..i);
            }
            start = i;
        }
    }
    out
}

fn inverse_spd3(m: &DMatrix<f64>, what: &str) -> Result<Matrix3<f64>> {
    let inv = cholesky(m, what)?.inverse();
    Ok(Matrix3::from_fn(|r, c| inv[(r, c)]))
}

impl ModalSolution {
    /// Solve the modal physical model of a spacecraft description.
    pub fn compute(desc: &Description, opts: &ModalOptions) -> Result<Self> {
        let elems = condensed_elements(desc)?
            .into_iter()
            .enumerate()
            .map(|(j, c)| in_constrained_modes(c, &desc.path(j)))
            .collect::<Result<Vec<_>>>()?;
        let refs: Vec<&Condensed> = elems.iter().collect();
        Self::compute_condensed(desc.translation, &refs, opts)
    }

    /// Solve from already condensed elements (in description order, each passed
    /// through [`in_constrained_modes`]), so that a parameter sweep rebuilds
    /// only the elements whose parameters change.
    pub fn compute_condensed(translation: Translation, elems: &[&Condensed], opts: &ModalOptions) -> Result<Self> {
        Self::compute_condensed_with(translation, elems, opts, true)
    }

    /// As [`ModalSolution::compute_condensed`]; with `shapes = false` the raw
    /// mode shapes are left empty (0 × 0), for sweeps that do not track modes.
    pub(crate) fn compute_condensed_with(
        translation: Translation,
        elems: &[&Condensed],
        opts: &ModalOptions,
        shapes: bool,
    ) -> Result<Self> {
        let p = partition(translation, elems);
        let nr = p.n_rigid;
        let n_m = p.a.nrows() - nr;
        let a_chol = cholesky(&p.a, "rigid-body mass matrix M_rr")?;
        let ab = a_chol.solve(&p.b);
        let m_star = &p.m_ee - p.b.transpose() * &ab;

        let (mut lambda, mut phi, mut full) = elastic_modes(&m_star, &p.k_ee, &ab, shapes)?;
        let lam_max = lambda.last().copied().unwrap_or(0.0);
        if let Some(&bad) = lambda.iter().find(|&&l| l < -1e-10 * lam_max.abs()) {
            return Err(CoreError::NotPositiveDefinite {
                what: format!("elastic stiffness (eigenvalue ω² = {bad:.3e})"),
            });
        }
        for l in &mut lambda {
            *l = l.max(0.0);
        }

        let clusters = find_clusters(&lambda, opts.cluster_tol);
        for cl in &clusters {
            let rot = canonical_rotation(&full.view((0, cl.start), (3, cl.len())).into_owned())?;
            let f = full.columns(cl.start, cl.len()) * &rot;
            full.columns_mut(cl.start, cl.len()).copy_from(&f);
            if let Some(phi) = phi.as_mut() {
                let s = phi.columns(cl.start, cl.len()) * &rot;
                phi.columns_mut(cl.start, cl.len()).copy_from(&s);
            }
            let mean = lambda[cl.clone()].iter().sum::<f64>() / cl.len() as f64;
            lambda[cl.clone()].iter_mut().for_each(|l| *l = mean);
        }
        let mut shapes = match (&phi, shapes) {
            (Some(phi), true) => raw_shapes(&p, phi, &full),
            _ => DMatrix::zeros(0, 0),
        };
        let mut participation = full.rows(0, nr).into_owned();
        normalise_signs(&mut participation, &mut shapes);

        let m_rr = p.a.view((0, 0), (nr, nr)).into_owned();
        let m_rr_inv = cholesky(&m_rr, "rigid-body mass matrix M_rr")?.inverse();
        let inertia_inv = Matrix3::from_fn(|r, c| m_rr_inv[(r, c)]);
        let inertia = inverse_spd3(&DMatrix::from_fn(3, 3, |r, c| inertia_inv[(r, c)]), "J⁻¹")?;

        let mechanisms = if n_m > 0 { mechanism_modes(&p.a, &m_rr_inv, nr)? } else { DMatrix::zeros(nr, 0) };
        Ok(ModalSolution {
            translation,
            omega: lambda.iter().map(|l| l.sqrt()).collect(),
            participation,
            mechanisms,
            inertia,
            inertia_inv,
            clusters,
            shapes,
        })
    }

    /// Number of elastic modes.
    pub fn n_modes(&self) -> usize {
        self.omega.len()
    }

    /// The decoupled single-axis model of axis `axis` (0, 1, 2 = x, y, z).
    pub fn axis(&self, axis: usize) -> AxisModel {
        let inertia = 1.0 / self.inertia_inv[(axis, axis)];
        let mut participation: Vec<f64> = self.participation.row(axis).iter().copied().collect();
        for cl in &self.clusters {
            concentrate(&mut participation[cl.clone()]);
        }
        let mut mech: Vec<f64> = self.mechanisms.row(axis).iter().copied().collect();
        concentrate(&mut mech);
        AxisModel {
            axis,
            inertia,
            omega: self.omega.clone(),
            k: participation.iter().map(|l| inertia * l * l).collect(),
            participation,
            mechanism_k: mech.iter().map(|l| inertia * l * l).collect(),
        }
    }
}

/// ω², the shapes φ (when asked for or needed) and the participation A⁻¹B φ over r'.
type ElasticModes = (Vec<f64>, Option<DMatrix<f64>>, DMatrix<f64>);

/// K φ = ω² M* φ: (ω², φ if `shapes` or soft modes need it, the participation
/// A⁻¹B φ over r'), with `ab` = A⁻¹B. Via M* = L Lᵀ and the standard problem
/// C y = L⁻¹ K L⁻ᵀ y = ω² y, φ = L⁻ᵀ y; without shapes only W y with
/// W = A⁻¹B L⁻ᵀ is formed, the QL rotations then touching p rows instead of n.
fn elastic_modes(m_star: &DMatrix<f64>, k: &DMatrix<f64>, ab: &DMatrix<f64>, shapes: bool) -> Result<ElasticModes> {
    let n_e = m_star.nrows();
    if n_e == 0 {
        return Ok((Vec::new(), Some(DMatrix::zeros(0, 0)), DMatrix::zeros(ab.nrows(), 0)));
    }
    // With L⁻¹ formed once the reduction and back-substitution are three small
    // matrix products, much faster than triangular solves per column.
    let l = cholesky(m_star, "hub-free mass matrix M*")?.unpack();
    let mut l_inv = DMatrix::identity(n_e, n_e);
    solve_lower_in_place(&l, &mut l_inv);
    let x = &l_inv * k * l_inv.transpose();
    let c = (&x + x.transpose()) * 0.5;
    if n_e <= SMALL_EIGEN_MAX && !shapes {
        let w = ab * l_inv.transpose();
        match sym_eigen_small_projected(&c, &w, "modal eigenproblem") {
            // Soft modes are refined in the original coordinates: they need φ.
            Ok((lam, full)) if !has_soft_modes(&lam) => return Ok((lam, None, full)),
            Ok(_) | Err(CoreError::NoConvergence { .. }) => {}
            Err(other) => return Err(other),
        }
    }
    let (mut lambda, y) = sym_eigen(&c, "modal eigenproblem")?;
    let mut phi = l_inv.transpose() * y;
    refine_spread(&mut lambda, &mut phi, m_star, k)?;
    let full = ab * &phi;
    Ok((lambda, Some(phi), full))
}

/// Rotate a group of equal-frequency participations so the first carries all.
fn concentrate(l: &mut [f64]) {
    if l.len() > 1 {
        let total = l.iter().map(|x| x * x).sum::<f64>().sqrt();
        l.iter_mut().for_each(|x| *x = 0.0);
        l[0] = total;
    }
}

/// Zero-frequency modes of the free mechanisms: with the Schur complement
/// S = M_mm − M_mr M_rr⁻¹ M_rm = Ψ⁻ᵀΨ⁻¹, their rigid participation is
/// M_rr⁻¹ M_rm Ψ, from the block inverse of M_r'r'.
pub(crate) fn mechanism_modes(a: &DMatrix<f64>, m_rr_inv: &DMatrix<f64>, nr: usize) -> Result<DMatrix<f64>> {
    let n_m = a.nrows() - nr;
    let a_rm = a.view((0, nr), (nr, n_m)).into_owned();
    let a_mm = a.view((nr, nr), (n_m, n_m)).into_owned();
    let coupling = m_rr_inv * &a_rm;
    let s = a_mm - a_rm.transpose() * &coupling;
    let (d, u) = sym_eigen(&s, "mechanism mass")?;
    if !(d[0] > 0.0) {
        return Err(CoreError::NotPositiveDefinite { what: "mechanism mass".into() });
    }
    let psi = DMatrix::from_fn(n_m, n_m, |r, c| u[(r, c)] / d[c].sqrt());
    let mut ell = coupling * psi;
    let rot = canonical_rotation(&ell.rows(0, 3).into_owned())?;
    ell *= rot;
    let mut none = DMatrix::zeros(0, 0);
    normalise_signs(&mut ell, &mut none);
    Ok(ell)
}

/// Mode shapes in the raw coordinates: elastic part φ, mechanism coordinates
/// following as r' = −M_r'r'⁻¹ M_r'e φ, both expanded per element.
fn raw_shapes(p: &Partitioned, phi: &DMatrix<f64>, full: &DMatrix<f64>) -> DMatrix<f64> {
    let n_raw: usize = p.expand.iter().map(|t| t.nrows()).sum();
    let n_modes = phi.ncols();
    let mut out = DMatrix::zeros(n_raw, n_modes);
    let mut at = 0;
    for (t, &(om, oe, nm, ne)) in p.expand.iter().zip(&p.offsets) {
        if t.nrows() > 0 {
            let mut c = DMatrix::zeros(nm + ne, n_modes);
            c.rows_mut(0, nm).copy_from(&(-full.rows(om, nm)));
            c.rows_mut(nm, ne).copy_from(&phi.rows(oe, ne));
            out.rows_mut(at, t.nrows()).copy_from(&(t * c));
        }
        at += t.nrows();
    }
    out
}
