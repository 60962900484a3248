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
use crate::linalg::{
    cholesky, solve_lower_in_place, sym_eigen, sym_eigen_generalized, sym_eigen_small_projected, SMALL_EIGEN_MAX,
};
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
