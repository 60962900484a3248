//! From the secular roots to the [`ModalSolution`]: null vectors normalised to
//! unit hub-free mass, participation L = L_A⁻ᵀ u, optional mode shapes, and the
//! dense route's canonical cluster basis and sign convention.

use super::hybrid::{Deflated, Hybrid};
use super::secular::{Root, Secular};
use super::StructuredOptions;
use crate::description::Description;
use crate::error::{CoreError, Result};
use crate::linalg::{cholesky, sym_eigen};
use crate::modal::{canonical_rotation, find_clusters, mechanism_modes, normalise_signs, ModalSolution};
use nalgebra::{DMatrix, DVector, Matrix3};

/// Two roots whose eigenvalues of T are split by less than this at the root
/// (gap × uᵀT'u) share one projected null space: a lone eigenvector of T would be
/// ill-determined, by rounding / split.
pub const COUPLED_SPLIT_TOL: f64 = 1e-7;
/// ... provided the gap is this small a fraction of the distance to the nearest
/// pole, so that T is linear across the group to working accuracy.
pub const LINEAR_FRACTION: f64 = 1e-3;

/// A coupled unconstrained mode: ω² and u with T(ω²) u = 0, ω² uᵀT'u = 1.
pub struct Coupled {
    pub lambda: f64,
    pub u: DVector<f64>,
}

fn not_pd(what: &str) -> CoreError {
    CoreError::NotPositiveDefinite { what: what.to_string() }
}

/// Normalise each root's null vector; near-equal roots (a symmetric craft's
/// pairs, see [`COUPLED_SPLIT_TOL`]) get the eigenvectors of the pencil (uᵀTu, uᵀT'u) projected on the
/// near-null space of T at their mean, which splits them to second order.
pub fn null_vectors(sec: &Secular, mut roots: Vec<Root>) -> Result<Vec<Coupled>> {
    let mut out = Vec::with_capacity(roots.len());
    let mut w = Vec::new();
    let mut s = 0;
    while s < roots.len() {
        let mut e = s + 1;
        while e < roots.len() && {
            let (a, b) = (&roots[e - 1], &roots[e]);
            let gap = b.lambda - roots[s].lambda;
            (b.lambda - a.lambda) * a.curvature.min(b.curvature) <= COUPLED_SPLIT_TOL
                && gap <= LINEAR_FRACTION * sec.pole_distance(0.5 * (roots[s].lambda + b.lambda))
        } {
            e += 1;
        }
        let m = e - s;
        if m == 1 {
            let r = &mut roots[s];
            let g = r.lambda * r.curvature;
            if !(g > 0.0) {
                return Err(not_pd("secular slope ω² uᵀT'(ω²)u"));
            }
            // The root's own vector, scaled in place (an empty one is left).
            let mut u = std::mem::replace(&mut r.u, DVector::zeros(0));
            u.unscale_mut(g.sqrt());
            out.push(Coupled { lambda: r.lambda, u });
        } else {
            let mean = roots[s..e].iter().map(|r| r.lambda).sum::<f64>() / m as f64;
            let ev = sec.eval(mean, &mut w);
            let (tau, vecs) = sym_eigen(&ev.t, "secular matrix T(λ)")?;
            let mut idx: Vec<usize> = (0..tau.len()).collect();
            idx.sort_by(|&a, &b| tau[a].abs().total_cmp(&tau[b].abs()));
            let u = vecs.select_columns(&idx[..m]);
            let g = u.transpose() * &ev.tp * &u;
            let (gs, gv) = sym_eigen(&g, "projected secular slope")?;
            if !(gs[0] > 0.0) {
                return Err(not_pd("projected secular slope UᵀT'U"));
            }
            let g_inv_half = &gv
                * DMatrix::from_diagonal(&DVector::from_iterator(m, gs.iter().map(|x| x.sqrt().recip())))
                * gv.transpose();
            let hs = &g_inv_half * (u.transpose() * &ev.t * &u) * &g_inv_half;
            let (_, z) = sym_eigen(&hs, "projected secular matrix")?;
            // T(μ) ≈ T(λ̄) + (μ − λ̄) T': roots ascend as the projected values descend.
            for k in 0..m {
                let y = &g_inv_half * z.column(m - 1 - k);
                let lam = roots[s + k].lambda;
                out.push(Coupled { lambda: lam, u: (&u * y) / lam.sqrt() });
            }
        }
        s = e;
    }
    Ok(out)
}

enum Mode<'a> {
    Coupled(&'a Coupled),
    Deflated(&'a Deflated),
}

impl Mode<'_> {
    fn lambda(&self) -> f64 {
        match self {
            Mode::Coupled(c) => c.lambda,
            Mode::Deflated(d) => d.lambda,
        }
    }
}

/// Assemble the solution in the dense route's conventions.
pub fn solution(
    desc: &Description,
    h: &Hybrid,
    coupled: Vec<Coupled>,
    deflated: Vec<Deflated>,
    opts: &StructuredOptions,
) -> Result<ModalSolution> {
    let (nr, d) = (h.n_rigid, h.d());
    let mut modes: Vec<Mode> = coupled.iter().map(Mode::Coupled).chain(deflated.iter().map(Mode::Deflated)).collect();
    modes.sort_by(|a, b| a.lambda().total_cmp(&b.lambda()));
    let n_modes = modes.len();
    let mut lambda: Vec<f64> = modes.iter().map(Mode::lambda).collect();

    // C η per mode: u itself for coupled modes (T u = 0 ⇔ C η = u).
    let mut rhs = DMatrix::zeros(d, n_modes);
    for (i, m) in modes.iter().enumerate() {
        match m {
            Mode::Coupled(c) => rhs.column_mut(i).copy_from(&c.u),
            Mode::Deflated(df) => {
                for &(j, v) in &df.eta {
                    rhs.column_mut(i).axpy(v, &h.c.column(j), 1.0);
                }
            }
        }
    }
    let mut full = h.l.transpose().solve_upper_triangular(&rhs).ok_or_else(|| not_pd("M_rr factor"))?;
    let mut shapes = if opts.shapes { raw_shapes(h, &modes, &full) } else { DMatrix::zeros(0, n_modes) };

    for cl in &find_clusters(&lambda, opts.modal.cluster_tol) {
        let rot = canonical_rotation(&full.view((0, cl.start), (3, cl.len())).into_owned())?;
        let f = full.columns(cl.start, cl.len()) * &rot;
        full.columns_mut(cl.start, cl.len()).copy_from(&f);
        if shapes.nrows() > 0 {
            let s = shapes.columns(cl.start, cl.len()) * &rot;
            shapes.columns_mut(cl.start, cl.len()).copy_from(&s);
        }
        let mean = lambda[cl.clone()].iter().sum::<f64>() / cl.len() as f64;
        lambda[cl.clone()].iter_mut().for_each(|l| *l = mean);
    }
    let clusters = find_clusters(&lambda, opts.modal.cluster_tol);
    let mut participation = full.rows(0, nr).into_owned();
    normalise_signs(&mut participation, &mut shapes);

    let m_rr = h.a.view((0, 0), (nr, nr)).into_owned();
    let m_rr_inv = cholesky(&m_rr, "rigid-body mass matrix M_rr")?.inverse();
    let inertia_inv = Matrix3::from_fn(|r, c| m_rr_inv[(r, c)]);
    let j = cholesky(&DMatrix::from_fn(3, 3, |r, c| inertia_inv[(r, c)]), "J⁻¹")?.inverse();
    let mechanisms = if d > nr { mechanism_modes(&h.a, &m_rr_inv, nr)? } else { DMatrix::zeros(nr, 0) };
    Ok(ModalSolution {
        translation: desc.translation,
        omega: lambda.iter().map(|l| l.max(0.0).sqrt()).collect(),
        participation,
        mechanisms,
        inertia: Matrix3::from_fn(|r, c| j[(r, c)]),
        inertia_inv,
        clusters,
        shapes,
    })
}

/// Mode shapes over the raw coordinates: η = μ (μ − Λ_c)⁻¹ Cᵀu for coupled modes
/// (unit hub-free mass since μ uᵀT'u = 1), mechanisms following as −L (r' rows).
fn raw_shapes(h: &Hybrid, modes: &[Mode], full: &DMatrix<f64>) -> DMatrix<f64> {
    let n = h.lambda.len();
    let n_modes = modes.len();
    let mut eta = DMatrix::zeros(n, n_modes);
    for (i, m) in modes.iter().enumerate() {
        match m {
            Mode::Coupled(c) => {
                let cu = h.c.tr_mul(&c.u);
                for j in 0..n {
                    let gap = c.lambda - h.lambda[j];
                    eta[(j, i)] = if gap == 0.0 { 0.0 } else { c.lambda * cu[j] / gap };
                }
            }
            Mode::Deflated(df) => {
                for &(j, v) in &df.eta {
                    eta[(j, i)] = v;
                }
            }
        }
    }
    let n_raw: usize = h.elements.iter().map(|e| e.raw_modes.nrows()).sum();
    let mut out = DMatrix::zeros(n_raw, n_modes);
    let mut at = 0;
    for (e, &(om, oe)) in h.elements.iter().zip(&h.offsets) {
        let rows = e.raw_modes.nrows();
        if rows > 0 {
            let mut block = &e.raw_modes * eta.rows(oe, e.n_elastic());
            if e.n_mech > 0 {
                block -= &e.raw_mech * full.rows(om, e.n_mech);
            }
            out.rows_mut(at, rows).copy_from(&block);
        }
        at += rows;
    }
    out
}
