//! The dense route of a sweep, point by point, doing only what a point needs.
//!
//! [`DensePlan`] is built once per sweep: the elements no target touches are
//! condensed and scattered into the partitioned blocks A = M_r'r', B = M_r'e,
//! M_ee and K_ee once; each swept element keeps its place and its base
//! condensation. [`DenseWork`] holds every buffer a point uses, allocated once
//! per worker. A point then
//! 1. copies the constant blocks and updates each swept element from terms
//!    computed once, where its checks and condensation are proved over the
//!    sweep (`dense_update.rs`), or rebuilds it and writes it over its place
//!    (an element whose m_ee and k_ee did not move keeps its condensation;
//!    one with nothing massless is only reordered: `dense_assembly.rs`);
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

use super::dense_assembly::{Assembly, AssemblyWork};
use super::dense_shapes::raw_shapes;
use super::dense_update::Bounds;
use super::kernels::{
    cholesky_in_place, cholesky_solve_transposed, lower_inverse, symmetrize, times, times_lower_transpose,
    times_tridiagonal_factor, tridiagonal_factor, tridiagonalize,
};
use crate::condense::Condensed;
use crate::description::Description;
use crate::error::Result;
use crate::linalg::ql_implicit;
use crate::modal::find_clusters;
use crate::soft_modes::has_soft_modes;

/// The sweep-constant part of the dense route.
#[derive(Debug, Clone)]
pub(super) struct DensePlan {
    pub(super) asm: Assembly,
    cluster_tol: f64,
}

/// Every buffer of one point, allocated once per worker.
#[derive(Debug, Clone, Default)]
pub(super) struct DenseWork {
    /// The point's assembled blocks (factored in place by the reduction).
    asm: AssemblyWork,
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

impl DensePlan {
    /// The plan of a sweep: `cached[j]` is element j condensed (constant) or
    /// `None` (swept), `base_swept[j]` a swept element's base blocks and
    /// condensation, `bounds` the box of the swept values.
    pub(super) fn new(
        desc: &Description,
        cached: &[Option<Condensed>],
        base_swept: &[Option<super::BaseElement>],
        bounds: &Bounds<'_>,
        cluster_tol: f64,
    ) -> Self {
        DensePlan { asm: Assembly::new(desc, cached, base_swept, bounds), cluster_tol }
    }

    /// Solve the point `ws` (the swept values already set) into `w.omega`,
    /// `w.k_out` (axes `axes`) and, with `shapes`, `w.shapes`. `Ok(false)`:
    /// the point is left to the general route (see the module's documentation).
    ///
    /// # Errors
    /// Only those of building a swept element (a parameter out of its range).
    pub(super) fn solve(&self, ws: &Description, w: &mut DenseWork, axes: &[usize], shapes: bool) -> Result<bool> {
        let d = self.asm.d;
        w.mark = None;
        w.lap(Stage::Assembly);
        if !self.asm.assemble(ws, &mut w.asm, shapes)? {
            return Ok(false);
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
            let a = &self.asm;
            raw_shapes(a.n, d, a.n_raw, &w.linv, &w.y, &w.wy, a.expansions(&w.asm), &mut w.phi, &mut w.shapes);
        }
        w.lap(Stage::Extraction);
        Ok(true)
    }

    /// Standard form C = L⁻¹ K L⁻ᵀ, W = (A⁻¹B)[..rows] L⁻ᵀ and the attitude
    /// block of M_rr⁻¹'s diagonal; false where a factorisation fails.
    fn reduce(&self, w: &mut DenseWork, rows: usize) -> bool {
        let (nr, d, n) = (self.asm.nr, self.asm.d, self.asm.n);
        w.ra.resize(d, 0.0);
        w.rm.resize(n, 0.0);
        if !cholesky_in_place(&mut w.asm.a, d, &mut w.ra) {
            return false;
        }
        // Bᵀ and (A⁻¹B)ᵀ (n × d): every update below is a contiguous column.
        w.bt.resize(n * d, 0.0);
        for i in 0..n {
            for k in 0..d {
                w.bt[i + k * n] = w.asm.b[k + i * d];
            }
        }
        w.ab.clone_from(&w.bt);
        cholesky_solve_transposed(&w.asm.a, &w.ra, d, &mut w.ab, n);
        // M* = M_ee − Bᵀ A⁻¹ B.
        for j in 0..n {
            let dst = &mut w.asm.m[j * n..(j + 1) * n];
            for k in 0..d {
                let s = w.ab[j + k * n];
                for (x, b) in dst.iter_mut().zip(&w.bt[k * n..(k + 1) * n]) {
                    *x -= s * b;
                }
            }
        }
        if !cholesky_in_place(&mut w.asm.m, n, &mut w.rm) {
            return false;
        }
        w.linv.resize(n * n, 0.0);
        lower_inverse(&w.asm.m, &w.rm, n, &mut w.linv);
        // X = L⁻¹ K, block by block of K.
        w.x.resize(n * n, 0.0);
        w.x.fill(0.0);
        for &(o, s) in &self.asm.k_blocks {
            for c in o..o + s {
                let dst = &mut w.x[c * n..(c + 1) * n];
                for r in o..o + s {
                    let kv = w.asm.k[r + c * n];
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
                l_rr[r + c * nr] = if r >= c { w.asm.a[r + c * d] } else { 0.0 };
            }
        }
        lower_inverse(&l_rr[..nr * nr], &w.ra[..nr], nr, &mut w.rr_inv);
        true
    }

    /// Eigen-decomposition of C: with `vectors` the eigenvectors into `w.y`,
    /// and W y into `w.wy` either way; false if QL does not converge.
    fn eigen(&self, w: &mut DenseWork, rows: usize, vectors: bool) -> bool {
        let n = self.asm.n;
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
        let (n, na) = (self.asm.n, axes.len());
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
        let nr = self.asm.nr;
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
        let (nr, d) = (self.asm.nr, self.asm.d);
        let inertia = self.inertia(w, a);
        w.col.resize(d, 0.0);
        w.col[..nr].copy_from_slice(&w.rr_inv[a * nr..(a + 1) * nr]);
        for i in nr..d {
            let s: f64 = (0..i).map(|k| w.asm.a[i + k * d] * w.col[k]).sum();
            w.col[i] = -s * w.ra[i];
        }
        let mech: f64 = w.col[nr..].iter().map(|x| x * x).sum();
        (inertia, 1.0 + inertia * mech)
    }

    /// Number of raw coordinates (rows of the shapes).
    pub(super) fn n_raw(&self) -> usize {
        self.asm.n_raw
    }
}
