//! The dense route of a sweep, point by point, doing only what a point needs.
//!
//! [`DensePlan`] is built once per sweep: the elements no target touches are
//! condensed and scattered into the partitioned blocks A = M_r'r', B = M_r'e,
//! M_ee and K_ee once; each swept element keeps its place and its base
//! condensation. [`DenseWork`] holds every buffer a point uses, allocated once
//! per worker. A point then
//! 1. rebuilds the swept elements and writes them over a copy of the constant
//!    blocks (an element whose m_ee and k_ee did not move keeps its
//!    condensation; one with nothing massless is only reordered);
//! 2. reduces to the standard form C = L⁻¹ K L⁻ᵀ (M* = A_ee − BᵀA⁻¹B = L Lᵀ),
//!    with K multiplied block by block;
//! 3. solves C y = ω² y by Householder tridiagonalisation and implicit QL,
//!    rotating only the attitude rows of the participation when no shapes are
//!    needed;
//! 4. forms k_i,α = J_α L_iα² from the attitude rows of W y, W = A⁻¹B L⁻ᵀ.
//!
//! What this route does not handle it hands back (`Ok(false)`), and the sweep
//! solves that point by [`ModalSolution`](crate::modal::ModalSolution)
//! as before: soft modes that need refinement, equal-frequency clusters when
//! shapes are tracked, a swept element whose coordinate layout changes, and
//! every failure (so that errors say what they always said).

use super::kernels::{
    cholesky_in_place, cholesky_solve_transposed, lower_inverse, symmetrize, times, times_lower_transpose,
    times_tridiagonal_factor, tridiagonal_factor, tridiagonalize,
};
use crate::condense::{Condensed, MASSLESS_TOL};
use crate::description::Description;
use crate::elements::{element_blocks_at, ElementBlocks};
use crate::error::Result;
use crate::linalg::ql_implicit;
use crate::modal::find_clusters;
use crate::soft_modes::has_soft_modes;
use nalgebra::{DMatrix, Matrix6};

/// Where an element's condensed coordinates sit: mechanism offset in r' and
/// count, elastic offset and count, raw offset and count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Place {
    om: usize,
    nm: usize,
    oe: usize,
    ne: usize,
    raw: usize,
    n_raw: usize,
}

/// A swept element: its place, base blocks and base condensation.
#[derive(Debug, Clone)]
struct Swept {
    j: usize,
    path: String,
    place: Place,
    base_m: DMatrix<f64>,
    base_k: DMatrix<f64>,
    base: Condensed,
    /// When the base condensation only reorders the raw coordinates
    /// (mechanisms first, nothing massless): the raw coordinate of each
    /// condensed one.
    order: Option<Vec<usize>>,
    /// The base condensation's expansion (tracked shapes).
    base_expand: Expansion,
}

/// An element's raw-coordinate expansion T (raw × condensed, mostly a
/// permutation) as its nonzero entries (raw row, condensed column, value) in
/// row-major order: a shape's raw rows from its condensed coordinates at the
/// cost of the nonzeros.
#[derive(Debug, Clone, Default)]
struct Expansion(Vec<(usize, usize, f64)>);

impl Expansion {
    fn of(t: &DMatrix<f64>) -> Self {
        let entries = (0..t.nrows()).flat_map(|r| (0..t.ncols()).map(move |c| (r, c, t[(r, c)])));
        Expansion(entries.filter(|e| e.2 != 0.0).collect())
    }

    /// `out[r]` = Σ_c T[r, c] x_c over the element's `nm` mechanisms (x =
    /// −`neg_mech`) plus the same over its elastic coordinates (x = `el`),
    /// each sum in column order (a dense row's sums less its zero terms).
    fn apply(&self, nm: usize, neg_mech: &[f64], el: &[f64], out: &mut [f64]) {
        let mut entries = self.0.iter().peekable();
        for (r, o) in out.iter_mut().enumerate() {
            let (mut mech, mut elastic) = (0.0, 0.0);
            while let Some(&(_, c, v)) = entries.next_if(|e| e.0 == r) {
                if c < nm {
                    mech += v * -neg_mech[c];
                } else {
                    elastic += v * el[c - nm];
                }
            }
            *o = mech + elastic;
        }
    }
}

/// The sweep-constant part of the dense route.
#[derive(Debug, Clone)]
pub(super) struct DensePlan {
    nr: usize,
    /// Size of r' (rigid + mechanisms) and of the elastic set.
    d: usize,
    n: usize,
    n_raw: usize,
    /// A, B, M_ee, K_ee with the constant elements in place (column-major).
    a0: Vec<f64>,
    b0: Vec<f64>,
    m0: Vec<f64>,
    k0: Vec<f64>,
    /// K_ee's diagonal blocks (elastic offset, size), one per element.
    k_blocks: Vec<(usize, usize)>,
    swept: Vec<Swept>,
    /// Raw-coordinate expansion of the constant elements (tracked shapes).
    fixed_expand: Vec<(Place, Expansion)>,
    cluster_tol: f64,
}

/// Every buffer of one point, allocated once per worker.
#[derive(Debug, Clone, Default)]
pub(super) struct DenseWork {
    a: Vec<f64>,
    b: Vec<f64>,
    m: Vec<f64>,
    k: Vec<f64>,
    /// Bᵀ and (A⁻¹B)ᵀ (n × d).
    bt: Vec<f64>,
    ab: Vec<f64>,
    linv: Vec<f64>,
    x: Vec<f64>,
    c: Vec<f64>,
    z: Vec<f64>,
    /// W = A⁻¹B L⁻ᵀ (rows × n), then W y.
    w: Vec<f64>,
    wy: Vec<f64>,
    diag: Vec<f64>,
    e: Vec<f64>,
    /// Householder scalars of the tridiagonalisation, and its scratch vector.
    tau: Vec<f64>,
    p: Vec<f64>,
    /// Reciprocals of the diagonals of A's and M*'s Cholesky factors.
    ra: Vec<f64>,
    rm: Vec<f64>,
    /// An element mass matrix's factor, its diagonal's reciprocals and its
    /// inverse ([`surely_massive`]).
    scratch: Vec<f64>,
    scratch_rdiag: Vec<f64>,
    scratch_inv: Vec<f64>,
    order: Vec<usize>,
    lam: Vec<f64>,
    /// Eigenvectors of C (n × n), when shapes are tracked.
    y: Vec<f64>,
    rr_inv: Vec<f64>,
    /// Column α of A's inverse factor L⁻¹ ([`DensePlan::axis_gains`]).
    col: Vec<f64>,
    /// ω (n), k (n × n_axes, mode-major), raw shapes (n_raw × n).
    pub(super) omega: Vec<f64>,
    pub(super) k_out: Vec<f64>,
    pub(super) shapes: Vec<f64>,
    phi: Vec<f64>,
    /// Each swept element's expansion when it is not its base one (tracked
    /// shapes), and its M_re in condensed coordinates when the base one is.
    expand: Vec<Option<Expansion>>,
    re: Vec<DMatrix<f64>>,
    /// Seconds spent per [`Stage`], when timing (benches' breakdown).
    pub(super) timing: Option<[f64; 4]>,
    mark: Option<std::time::Instant>,
}

/// The stages of a dense point, in order.
#[derive(Debug, Clone, Copy)]
pub(super) enum Stage {
    /// Swept elements rebuilt and scattered over the constant blocks.
    Assembly = 0,
    /// Standard form C = L⁻¹ K L⁻ᵀ and W.
    Reduction = 1,
    /// Eigen-decomposition.
    Eigen = 2,
    /// ω, k and, when tracking, the raw shapes.
    Extraction = 3,
}

impl DenseWork {
    /// When timing, charge the time since the last mark to `stage`.
    fn lap(&mut self, stage: Stage) {
        if let Some(t) = self.timing.as_mut() {
            let now = std::time::Instant::now();
            if let Some(m) = self.mark {
                t[stage as usize] += (now - m).as_secs_f64();
            }
            self.mark = Some(now);
        }
    }
}

/// Raw coordinate of each condensed one, when `expand` is a permutation.
fn permutation(expand: &DMatrix<f64>) -> Option<Vec<usize>> {
    if expand.nrows() != expand.ncols() {
        return None;
    }
    (0..expand.ncols())
        .map(|c| {
            let col = expand.column(c);
            let one = col.iter().position(|&v| v == 1.0)?;
            col.iter().enumerate().all(|(i, &v)| i == one || v == 0.0).then_some(one)
        })
        .collect()
}

/// Whether the mass matrix surely has no combination the condensation would
/// call massless (no eigenvalue ≤ [`MASSLESS_TOL`] of the largest): λ_min ≥
/// 1/‖L⁻¹‖²_F and λ_max ≤ tr M bound them without an eigen-decomposition.
fn surely_massive(m: &DMatrix<f64>, l: &mut Vec<f64>, inv: &mut Vec<f64>, rdiag: &mut Vec<f64>) -> bool {
    let n = m.nrows();
    l.clear();
    l.extend_from_slice(m.as_slice());
    rdiag.resize(n, 0.0);
    if !cholesky_in_place(l, n, rdiag) {
        return false;
    }
    inv.resize(n * n, 0.0);
    lower_inverse(l, rdiag, n, inv);
    let inv2: f64 = inv.iter().map(|v| v * v).sum();
    let trace: f64 = (0..n).map(|i| m[(i, i)]).sum();
    1.0 / inv2 > MASSLESS_TOL * trace
}

/// An element's condensed blocks: M_rr, M_re (6 × n_c), M_ee and K_ee over
/// [mechanisms, elastic].
type Blocks<'a> = (&'a Matrix6<f64>, &'a DMatrix<f64>, &'a DMatrix<f64>, &'a DMatrix<f64>);

/// Scatter an element's condensed blocks into A, B, M_ee, K_ee at `p`.
#[allow(clippy::too_many_arguments)]
fn scatter(
    p: &Place,
    nr: usize,
    d: usize,
    n: usize,
    (m_rr, m_re, m_ee, k_ee): Blocks<'_>,
    a: &mut [f64],
    b: &mut [f64],
    m: &mut [f64],
    k: &mut [f64],
) {
    fn at(x: &DMatrix<f64>) -> impl Fn(usize, usize) -> f64 + '_ {
        move |r, c| x[(r, c)]
    }
    scatter_with(p, nr, d, n, m_rr, (at(m_re), at(m_ee), at(k_ee)), a, b, m, k);
}

/// [`scatter`] of an element whose condensation reorders its raw coordinates:
/// condensed coordinate c is raw coordinate `order[c]` (M_ee and K_ee
/// symmetrised, as a condensation gives them).
#[allow(clippy::too_many_arguments)]
fn scatter_reordered(
    p: &Place,
    nr: usize,
    d: usize,
    n: usize,
    blocks: &ElementBlocks,
    order: &[usize],
    a: &mut [f64],
    b: &mut [f64],
    m: &mut [f64],
    k: &mut [f64],
) {
    fn sym<'a>(x: &'a DMatrix<f64>, order: &'a [usize]) -> impl Fn(usize, usize) -> f64 + 'a {
        move |r, c| 0.5 * (x[(order[r], order[c])] + x[(order[c], order[r])])
    }
    let re = |r: usize, c: usize| blocks.m_re[(r, order[c])];
    scatter_with(p, nr, d, n, &blocks.m_rr, (re, sym(&blocks.m_ee, order), sym(&blocks.k_ee, order)), a, b, m, k);
}

/// [`scatter`] with M_re, M_ee and K_ee read through accessors (row, column).
#[allow(clippy::too_many_arguments)]
fn scatter_with(
    p: &Place,
    nr: usize,
    d: usize,
    n: usize,
    m_rr: &Matrix6<f64>,
    (m_re, m_ee, k_ee): (impl Fn(usize, usize) -> f64, impl Fn(usize, usize) -> f64, impl Fn(usize, usize) -> f64),
    a: &mut [f64],
    b: &mut [f64],
    m: &mut [f64],
    k: &mut [f64],
) {
    for col in 0..nr {
        for row in 0..nr {
            a[row + col * d] += m_rr[(row, col)];
        }
    }
    for i in 0..p.nm {
        for row in 0..nr {
            a[row + (p.om + i) * d] = m_re(row, i);
            a[p.om + i + row * d] = m_re(row, i);
        }
        for i2 in 0..p.nm {
            a[p.om + i2 + (p.om + i) * d] = m_ee(i2, i);
        }
    }
    for e in 0..p.ne {
        let col = p.oe + e;
        for row in 0..nr {
            b[row + col * d] = m_re(row, p.nm + e);
        }
        for i in 0..p.nm {
            b[p.om + i + col * d] = m_ee(i, p.nm + e);
        }
        for e2 in 0..p.ne {
            m[p.oe + e2 + col * n] = m_ee(p.nm + e2, p.nm + e);
            k[p.oe + e2 + col * n] = k_ee(p.nm + e2, p.nm + e);
        }
    }
}

impl DensePlan {
    /// The plan of a sweep: `cached[j]` is element j condensed (constant) or
    /// `None` (swept), `base_swept[j]` a swept element's base blocks and
    /// condensation.
    pub(super) fn new(
        desc: &Description,
        cached: &[Option<Condensed>],
        base_swept: &[Option<super::BaseElement>],
        cluster_tol: f64,
    ) -> Self {
        let nr = desc.translation.n_rigid();
        let condensed = |j: usize| cached[j].as_ref().or(base_swept[j].as_ref().map(|b| &b.2));
        let (mut om, mut oe, mut raw) = (nr, 0, 0);
        let mut places = Vec::new();
        for j in 0..cached.len() {
            let c = condensed(j).expect("every element is either cached or swept");
            let (nm, ne) = (c.n_mech, c.n_coords() - c.n_mech);
            places.push(Place { om, nm, oe, ne, raw, n_raw: c.expand.nrows() });
            om += nm;
            oe += ne;
            raw += c.expand.nrows();
        }
        let (d, n) = (om, oe);
        let (mut a0, mut b0, mut m0, mut k0) = (vec![0.0; d * d], vec![0.0; d * n], vec![0.0; n * n], vec![0.0; n * n]);
        let mut swept = Vec::new();
        let mut fixed_expand = Vec::new();
        for (j, p) in places.iter().enumerate() {
            match (&cached[j], &base_swept[j]) {
                (Some(c), _) => {
                    scatter(p, nr, d, n, (&c.m_rr, &c.m_re, &c.m_ee, &c.k_ee), &mut a0, &mut b0, &mut m0, &mut k0);
                    fixed_expand.push((*p, Expansion::of(&c.expand)));
                }
                (None, Some((m, k, c))) => swept.push(Swept {
                    j,
                    path: desc.path(j),
                    place: *p,
                    base_m: m.clone(),
                    base_k: k.clone(),
                    base: c.clone(),
                    order: permutation(&c.expand).filter(|_| c.flexibility.is_none()),
                    base_expand: Expansion::of(&c.expand),
                }),
                (None, None) => {}
            }
        }
        let k_blocks = places.iter().filter(|p| p.ne > 0).map(|p| (p.oe, p.ne)).collect();
        DensePlan { nr, d, n, n_raw: raw, a0, b0, m0, k0, k_blocks, swept, fixed_expand, cluster_tol }
    }

    /// Solve the point `ws` (the swept values already set) into `w.omega`,
    /// `w.k_out` (axes `axes`) and, with `shapes`, `w.shapes`. `Ok(false)`:
    /// the point is left to the general route (see the module's documentation).
    ///
    /// # Errors
    /// Only those of building a swept element (a parameter out of its range).
    pub(super) fn solve(&self, ws: &Description, w: &mut DenseWork, axes: &[usize], shapes: bool) -> Result<bool> {
        let (nr, d, n) = (self.nr, self.d, self.n);
        w.mark = None;
        w.lap(Stage::Assembly);
        w.a.clone_from(&self.a0);
        w.b.clone_from(&self.b0);
        w.m.clone_from(&self.m0);
        w.k.clone_from(&self.k0);
        w.expand.resize(self.swept.len(), None);
        w.re.resize(self.swept.len(), DMatrix::zeros(0, 0));
        for (s, sw) in self.swept.iter().enumerate() {
            let blocks = element_blocks_at(ws, sw.j, &sw.path)?;
            let p = &sw.place;
            if super::same(&blocks.m_ee, &sw.base_m) && super::same(&blocks.k_ee, &sw.base_k) {
                // Only the rigid couplings moved (a drive angle, a position): the
                // condensation depends on m_ee and k_ee alone.
                let re = &mut w.re[s];
                if re.shape() != (6, sw.base.n_coords()) {
                    *re = DMatrix::zeros(6, sw.base.n_coords());
                }
                re.gemm(1.0, &blocks.m_re, &sw.base.expand, 0.0);
                let c = &sw.base;
                scatter(p, nr, d, n, (&blocks.m_rr, re, &c.m_ee, &c.k_ee), &mut w.a, &mut w.b, &mut w.m, &mut w.k);
                w.expand[s] = None;
                continue;
            }
            if self.reorders(sw, &blocks, w) {
                let order = sw.order.as_deref().unwrap_or_default();
                scatter_reordered(p, nr, d, n, &blocks, order, &mut w.a, &mut w.b, &mut w.m, &mut w.k);
                w.expand[s] = None;
                continue;
            }
            let Some(c) = super::condense_for_modes(blocks, &sw.path).ok() else { return Ok(false) };
            if c.n_mech != p.nm || c.n_coords() - c.n_mech != p.ne || c.expand.nrows() != p.n_raw {
                return Ok(false);
            }
            scatter(p, nr, d, n, (&c.m_rr, &c.m_re, &c.m_ee, &c.k_ee), &mut w.a, &mut w.b, &mut w.m, &mut w.k);
            w.expand[s] = shapes.then(|| Expansion::of(&c.expand));
        }
        w.lap(Stage::Assembly);
        let rows = if shapes { d } else { 3 };
        if !self.reduce(w, rows) {
            return Ok(false);
        }
        w.lap(Stage::Reduction);
        if !self.eigen(w, rows, shapes) {
            return Ok(false);
        }
        w.lap(Stage::Eigen);
        let lam_max = w.lam.last().copied().unwrap_or(0.0);
        if w.lam.iter().any(|&l| l < -1e-10 * lam_max.abs()) || has_soft_modes(&w.lam) {
            return Ok(false);
        }
        w.lam.iter_mut().for_each(|l| *l = l.max(0.0));
        let clusters = find_clusters(&w.lam, self.cluster_tol);
        if shapes && !clusters.is_empty() {
            return Ok(false);
        }
        for cl in &clusters {
            let mean = w.lam[cl.clone()].iter().sum::<f64>() / cl.len() as f64;
            w.lam[cl.clone()].iter_mut().for_each(|l| *l = mean);
        }
        self.extract(w, axes, rows, &clusters);
        if shapes {
            self.raw_shapes(w, d);
        }
        w.lap(Stage::Extraction);
        Ok(true)
    }

    /// Whether a swept element whose m_ee or k_ee moved condenses, as the
    /// general route would condense it, to the base's reordering of its raw
    /// coordinates: nothing massless at the base and here (m_ee as the base's,
    /// or surely massive), the same coordinates free.
    fn reorders(&self, sw: &Swept, blocks: &ElementBlocks, w: &mut DenseWork) -> bool {
        let Some(order) = &sw.order else { return false };
        let free = |i: usize| blocks.k_ee.row(i).iter().chain(blocks.k_ee.column(i).iter()).all(|&x| x == 0.0);
        let nm = sw.base.n_mech;
        order.iter().enumerate().all(|(c, &i)| free(i) == (c < nm))
            && (super::same(&blocks.m_ee, &sw.base_m)
                || surely_massive(&blocks.m_ee, &mut w.scratch, &mut w.scratch_inv, &mut w.scratch_rdiag))
    }

    /// Standard form C = L⁻¹ K L⁻ᵀ, W = (A⁻¹B)[..rows] L⁻ᵀ and the attitude
    /// block of M_rr⁻¹'s diagonal; false where a factorisation fails.
    fn reduce(&self, w: &mut DenseWork, rows: usize) -> bool {
        let (nr, d, n) = (self.nr, self.d, self.n);
        w.ra.resize(d, 0.0);
        w.rm.resize(n, 0.0);
        if !cholesky_in_place(&mut w.a, d, &mut w.ra) {
            return false;
        }
        // Bᵀ and (A⁻¹B)ᵀ (n × d): every update below is a contiguous column.
        w.bt.resize(n * d, 0.0);
        for i in 0..n {
            for k in 0..d {
                w.bt[i + k * n] = w.b[k + i * d];
            }
        }
        w.ab.clone_from(&w.bt);
        cholesky_solve_transposed(&w.a, &w.ra, d, &mut w.ab, n);
        // M* = M_ee − Bᵀ A⁻¹ B.
        for j in 0..n {
            let dst = &mut w.m[j * n..(j + 1) * n];
            for k in 0..d {
                let s = w.ab[j + k * n];
                for (x, b) in dst.iter_mut().zip(&w.bt[k * n..(k + 1) * n]) {
                    *x -= s * b;
                }
            }
        }
        if !cholesky_in_place(&mut w.m, n, &mut w.rm) {
            return false;
        }
        w.linv.resize(n * n, 0.0);
        lower_inverse(&w.m, &w.rm, n, &mut w.linv);
        // X = L⁻¹ K, block by block of K.
        w.x.resize(n * n, 0.0);
        w.x.fill(0.0);
        for &(o, s) in &self.k_blocks {
            for c in o..o + s {
                let dst = &mut w.x[c * n..(c + 1) * n];
                for r in o..o + s {
                    let kv = w.k[r + c * n];
                    if kv != 0.0 {
                        for (x, l) in dst[r..].iter_mut().zip(&w.linv[r + r * n..(r + 1) * n]) {
                            *x += kv * l;
                        }
                    }
                }
            }
        }
        w.c.resize(n * n, 0.0);
        times_lower_transpose(&w.x, n, &w.linv, n, &mut w.c);
        symmetrize(&mut w.c, n);
        // W over the first `rows` rows of A⁻¹B.
        w.z.resize(rows * n, 0.0);
        for j in 0..n {
            for r in 0..rows {
                w.z[r + j * rows] = w.ab[j + r * n];
            }
        }
        w.w.resize(rows * n, 0.0);
        times_lower_transpose(&w.z, rows, &w.linv, n, &mut w.w);
        // Diagonal of M_rr⁻¹ = L_rr⁻ᵀ L_rr⁻¹ from A's leading factor.
        w.rr_inv.resize(nr * nr, 0.0);
        let mut l_rr = [0.0; 36];
        for c in 0..nr {
            for r in 0..nr {
                l_rr[r + c * nr] = if r >= c { w.a[r + c * d] } else { 0.0 };
            }
        }
        lower_inverse(&l_rr[..nr * nr], &w.ra[..nr], nr, &mut w.rr_inv);
        true
    }

    /// Eigen-decomposition of C: with `vectors` the eigenvectors into `w.y`,
    /// and W y into `w.wy` either way; false if QL does not converge.
    fn eigen(&self, w: &mut DenseWork, rows: usize, vectors: bool) -> bool {
        let n = self.n;
        // The reduction runs on P C P, P the reversal (entry (i, j) at
        // (n−1−i, n−1−j)), and its result is reversed back: T = P T' P and
        // Q = P Q' P are those of a reduction from C's last row up, the
        // general route's (`linalg`'s tred2), on which the QL iteration needs
        // fewer sweeps than on a reduction from the first column down.
        w.z.clear();
        w.z.extend(w.c.iter().rev());
        w.diag.resize(n, 0.0);
        w.e.resize(n, 0.0);
        w.tau.resize(n, 0.0);
        w.p.resize(n, 0.0);
        tridiagonalize(&mut w.z, n, &mut w.diag, &mut w.e, &mut w.tau, &mut w.p);
        w.diag.reverse();
        if n > 1 {
            w.e[1..].reverse();
        }
        let (v, v_rows) = if vectors {
            w.x.resize(n * n, 0.0);
            tridiagonal_factor(&w.z, &w.tau, n, &mut w.x);
            w.x.reverse();
            (&mut w.x, n)
        } else {
            // W P.
            w.x.clear();
            w.x.extend(w.w.chunks_exact(rows).rev().flatten());
            times_tridiagonal_factor(&w.z, &w.tau, n, &mut w.x, rows);
            for j in 0..n / 2 {
                let (head, tail) = w.x.split_at_mut((n - 1 - j) * rows);
                head[j * rows..(j + 1) * rows].swap_with_slice(&mut tail[..rows]);
            }
            (&mut w.x, rows)
        };
        if ql_implicit(v, v_rows, &mut w.diag, &mut w.e, n).is_err() {
            return false;
        }
        w.order.clear();
        w.order.extend(0..n);
        let diag = &w.diag;
        w.order.sort_unstable_by(|&a, &b| diag[a].total_cmp(&diag[b]));
        w.lam.resize(n, 0.0);
        let dst = if vectors { &mut w.y } else { &mut w.wy };
        dst.resize(v_rows * n, 0.0);
        for (c, &o) in w.order.iter().enumerate() {
            w.lam[c] = w.diag[o];
            dst[c * v_rows..(c + 1) * v_rows].copy_from_slice(&v[o * v_rows..(o + 1) * v_rows]);
        }
        if vectors {
            w.wy.resize(rows * n, 0.0);
            times(&w.w, rows, &w.y, n, n, &mut w.wy);
        }
        true
    }

    /// ω and k = J_α (W y)_α² per mode and axis (clusters' k concentrated in
    /// their first member, as [`crate::modal::ModalSolution::axis`] does).
    fn extract(&self, w: &mut DenseWork, axes: &[usize], rows: usize, clusters: &[std::ops::Range<usize>]) {
        let (n, na) = (self.n, axes.len());
        w.omega.resize(n, 0.0);
        for (o, l) in w.omega.iter_mut().zip(&w.lam) {
            *o = l.sqrt();
        }
        w.k_out.resize(n * na, 0.0);
        for (ai, &a) in axes.iter().enumerate() {
            let inertia = self.inertia(w, a);
            for i in 0..n {
                let l = w.wy[a + i * rows];
                w.k_out[i * na + ai] = inertia * l * l;
            }
            for cl in clusters {
                let total: f64 = cl.clone().map(|i| w.k_out[i * na + ai]).sum();
                for i in cl.clone() {
                    w.k_out[i * na + ai] = if i == cl.start { total } else { 0.0 };
                }
            }
        }
    }

    /// J_α = 1/[M_rr⁻¹]_αα of the point solved last, from the leading factor of A.
    fn inertia(&self, w: &DenseWork, a: usize) -> f64 {
        let nr = self.nr;
        1.0 / (0..nr).map(|r| w.rr_inv[r + a * nr].powi(2)).sum::<f64>()
    }

    /// J_α and the rigid gain 1 + Σ k of the mechanism modes about axis `a`
    /// of the point [`DensePlan::solve`] solved last. The block inverse of
    /// A = M_r'r' gives [A⁻¹]_αα = [M_rr⁻¹]_αα + Σ_mech ℓ_α², ℓ the mechanisms'
    /// participation ([`crate::modal::mechanism_modes`]), and [A⁻¹]_αα is the
    /// squared norm of column α of L⁻¹ (A = L Lᵀ), whose rigid rows are
    /// L_rr⁻¹'s: Σ_mech k = J_α Σ ℓ_α² is J_α times the squared norm of its
    /// mechanism rows, the forward substitution continued past the rigid ones.
    pub(super) fn axis_gains(&self, w: &mut DenseWork, a: usize) -> (f64, f64) {
        let (nr, d) = (self.nr, self.d);
        let inertia = self.inertia(w, a);
        w.col.resize(d, 0.0);
        w.col[..nr].copy_from_slice(&w.rr_inv[a * nr..(a + 1) * nr]);
        for i in nr..d {
            let s: f64 = (0..i).map(|k| w.a[i + k * d] * w.col[k]).sum();
            w.col[i] = -s * w.ra[i];
        }
        let mech: f64 = w.col[nr..].iter().map(|x| x * x).sum();
        (inertia, 1.0 + inertia * mech)
    }

    /// Mode shapes over the raw coordinates (n_raw × n): φ = L⁻ᵀ y on the
    /// elastic coordinates, the mechanisms following as −(A⁻¹B φ), expanded
    /// per element.
    fn raw_shapes(&self, w: &mut DenseWork, d: usize) {
        let n = self.n;
        w.phi.resize(n * n, 0.0);
        for j in 0..n {
            for i in 0..n {
                let (l, y) = (&w.linv[i + i * n..(i + 1) * n], &w.y[i + j * n..(j + 1) * n]);
                w.phi[i + j * n] = l.iter().zip(y).map(|(a, b)| a * b).sum();
            }
        }
        w.shapes.resize(self.n_raw * n, 0.0);
        let swept = self.swept.iter().zip(&w.expand).map(|(s, e)| (s.place, e.as_ref().unwrap_or(&s.base_expand)));
        let all = self.fixed_expand.iter().map(|(p, e)| (*p, e)).chain(swept);
        for (p, t) in all {
            for mode in 0..n {
                let mech = &w.wy[p.om + mode * d..p.om + p.nm + mode * d];
                let el = &w.phi[p.oe + mode * n..p.oe + p.ne + mode * n];
                let out = p.raw + mode * self.n_raw;
                t.apply(p.nm, mech, el, &mut w.shapes[out..out + p.n_raw]);
            }
        }
    }

    /// Number of raw coordinates (rows of the shapes).
    pub(super) fn n_raw(&self) -> usize {
        self.n_raw
    }
}
