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
//! Stages 2 and 3 run on a group of points at once, one per SIMD lane
//! (`lanes.rs`): a sweep assembles up to [`LANES`] points into their lanes
//! ([`DensePlan::assemble`]), decomposes them together
//! ([`DensePlan::decompose`]) and extracts each ([`DensePlan::extract`]); a
//! point's result is the same bit for bit whatever group it is in.
//!
//! What this route does not handle it hands back (`Ok(false)`), and the sweep
//! solves that point by [`ModalSolution`](crate::modal::ModalSolution)
//! as before: soft modes that need refinement, equal-frequency clusters when
//! shapes are tracked, a swept element whose coordinate layout changes, and
//! every failure (so that errors say what they always said).

use super::dense_assembly::{Assembly, AssemblyWork};
use super::dense_shapes::raw_shapes;
use super::dense_update::Bounds;
use super::lanes::{Group, LANES};
use crate::condense::Condensed;
use crate::description::Description;
use crate::error::Result;
use crate::modal::find_clusters;
use crate::soft_modes::has_soft_modes;
use std::any::Any;

/// The sweep-constant part of the dense route.
#[derive(Debug, Clone)]
pub(super) struct DensePlan {
    pub(super) asm: Assembly,
    cluster_tol: f64,
}

/// Every buffer of a group of points, allocated once per worker.
#[derive(Debug, Clone, Default)]
pub(super) struct DenseWork {
    /// Each lane's assembled blocks.
    asm: Vec<AssemblyWork>,
    /// The reduction's and eigen stage's buffers: of [`LANES`] points, and of one.
    group: Group<LANES>,
    single: Group<1>,
    /// One point's eigenvalues in ascending order and their order in the group.
    order: Vec<usize>,
    lam: Vec<f64>,
    /// The point's W y (rows × n) and, when shapes are tracked, y and L⁻¹ (n × n).
    wy: Vec<f64>,
    y: Vec<f64>,
    linv: Vec<f64>,
    /// L_rr⁻¹ (nr × nr) of A's leading factor.
    rr_inv: Vec<f64>,
    /// Column α of A's inverse factor L⁻¹ ([`DensePlan::axis_gains`]).
    col: Vec<f64>,
    /// ω (n), k (n × n_axes, mode-major), raw shapes (n_raw × n).
    pub(super) omega: Vec<f64>,
    pub(super) k_out: Vec<f64>,
    pub(super) shapes: Vec<f64>,
    phi: Vec<f64>,
    /// Seconds spent per [`Stage`], when timing (benches' breakdown): a
    /// group's reduction and eigen stage count once for all its points.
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
    /// When timing, charge the time since the last mark to `stage` (none
    /// without a mark) and mark now.
    fn lap(&mut self, stage: Stage) {
        if let Some(t) = self.timing.as_mut() {
            let now = std::time::Instant::now();
            if let Some(m) = self.mark {
                t[stage as usize] += (now - m).as_secs_f64();
            }
            self.mark = Some(now);
        }
    }

    /// Mark the start of a stage.
    fn start(&mut self) {
        self.mark = None;
        self.lap(Stage::Assembly);
    }
}

/// The group buffers of L points: L = 1 or [`LANES`].
fn group<'a, const L: usize>(many: &'a mut Group<LANES>, one: &'a mut Group<1>) -> &'a mut Group<L> {
    let g: &mut dyn Any = if L == 1 { one } else { many };
    g.downcast_mut().expect("a group of one point or of LANES")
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

    /// Rows of W the stages carry: all of r' when shapes are tracked, else the
    /// attitude rows.
    fn rows(&self, shapes: bool) -> usize {
        if shapes {
            self.asm.d
        } else {
            3
        }
    }

    /// Solve the single point `ws` (the swept values already set) into
    /// `w.omega`, `w.k_out` (axes `axes`) and, with `shapes`, `w.shapes`.
    /// `Ok(false)`: the point is left to the general route (see the module's
    /// documentation).
    ///
    /// # Errors
    /// Only those of building a swept element (a parameter out of its range).
    pub(super) fn solve(&self, ws: &Description, w: &mut DenseWork, axes: &[usize], shapes: bool) -> Result<bool> {
        if !self.assemble(ws, w, 0, shapes)? {
            return Ok(false);
        }
        Ok(self.decompose::<1>(w, [true], shapes)[0] && self.extract::<1>(w, 0, axes, shapes))
    }

    /// Assemble the point `ws` (the swept values already set) into lane
    /// `lane` (< [`LANES`]). `Ok(false)`: the point is left to the general
    /// route.
    ///
    /// # Errors
    /// Only those of building a swept element (a parameter out of its range).
    pub(super) fn assemble(&self, ws: &Description, w: &mut DenseWork, lane: usize, shapes: bool) -> Result<bool> {
        if w.asm.len() < LANES {
            w.asm.resize_with(LANES, AssemblyWork::default);
        }
        w.start();
        let done = self.asm.assemble(ws, &mut w.asm[lane], shapes);
        w.lap(Stage::Assembly);
        done
    }

    /// Reduce and decompose the L points assembled in lanes `0..L` (L = 1 or
    /// [`LANES`]; lane l holds no point where `assembled[l]` is false): per
    /// lane whether it was decomposed (false: a factorisation failed, or no
    /// point).
    pub(super) fn decompose<const L: usize>(&self, w: &mut DenseWork, assembled: [bool; L], shapes: bool) -> [bool; L] {
        let (n, rows) = (self.asm.n, self.rows(shapes));
        let mut ok = assembled;
        let g = group::<L>(&mut w.group, &mut w.single);
        g.load(&self.asm, std::array::from_fn(|l| assembled[l].then(|| &w.asm[l])));
        g.reduce(&self.asm, rows, &mut ok);
        w.lap(Stage::Reduction);
        group::<L>(&mut w.group, &mut w.single).eigen(n, rows, shapes, &mut ok);
        w.lap(Stage::Eigen);
        ok
    }

    /// Point `lane` of the L points [`DensePlan::decompose`] decomposed last
    /// into `w.omega`, `w.k_out` (axes `axes`) and, with `shapes`, `w.shapes`;
    /// false: the point is left to the general route (soft modes, or clusters
    /// when shapes are tracked).
    pub(super) fn extract<const L: usize>(&self, w: &mut DenseWork, lane: usize, axes: &[usize], shapes: bool) -> bool {
        w.start();
        let done = self.extract_lane::<L>(w, lane, axes, shapes);
        w.lap(Stage::Extraction);
        done
    }

    fn extract_lane<const L: usize>(&self, w: &mut DenseWork, lane: usize, axes: &[usize], shapes: bool) -> bool {
        let (nr, n, rows) = (self.asm.nr, self.asm.n, self.rows(shapes));
        let g = group::<L>(&mut w.group, &mut w.single);
        let at = |x: &[[f64; L]], i: usize| x[i][lane];
        w.order.clear();
        w.order.extend(0..n);
        w.order.sort_unstable_by(|&a, &b| at(&g.diag, a).total_cmp(&at(&g.diag, b)));
        w.lam.clear();
        w.lam.extend(w.order.iter().map(|&o| at(&g.diag, o)));
        let lam_max = w.lam.last().copied().unwrap_or(0.0);
        if w.lam.iter().any(|&l| l < -1e-10 * lam_max.abs()) || has_soft_modes(&w.lam) {
            return false;
        }
        w.lam.iter_mut().for_each(|l| *l = l.max(0.0));
        let clusters = find_clusters(&w.lam, self.cluster_tol);
        if shapes && !clusters.is_empty() {
            return false;
        }
        for cl in &clusters {
            let mean = w.lam[cl.clone()].iter().sum::<f64>() / cl.len() as f64;
            w.lam[cl.clone()].iter_mut().for_each(|l| *l = mean);
        }
        // The lane's columns in ascending order of their eigenvalues.
        let sorted = |src: &[[f64; L]], r: usize, dst: &mut Vec<f64>| {
            dst.clear();
            dst.reserve(w.order.len() * r);
            dst.extend(w.order.iter().flat_map(|&o| (0..r).map(move |i| at(src, i + o * r))));
        };
        sorted(if shapes { &g.wy } else { &g.v }, rows, &mut w.wy);
        w.rr_inv.clear();
        w.rr_inv.extend((0..nr * nr).map(|i| at(&g.rr_inv, i)));
        w.omega.clear();
        w.omega.extend(w.lam.iter().map(|l| l.sqrt()));
        let na = axes.len();
        w.k_out.resize(n * na, 0.0);
        for (ai, &a) in axes.iter().enumerate() {
            let inertia = inertia(&w.rr_inv, nr, a);
            for i in 0..n {
                let l = w.wy[a + i * rows];
                w.k_out[i * na + ai] = inertia * l * l;
            }
            // Clusters' k concentrated in their first member, as
            // [`crate::modal::ModalSolution::axis`] does.
            for cl in &clusters {
                let total: f64 = cl.clone().map(|i| w.k_out[i * na + ai]).sum();
                for i in cl.clone() {
                    w.k_out[i * na + ai] = if i == cl.start { total } else { 0.0 };
                }
            }
        }
        if shapes {
            sorted(&g.v, n, &mut w.y);
            w.linv.clear();
            w.linv.extend((0..n * n).map(|i| at(&g.linv, i)));
            let a = &self.asm;
            let expansions = a.expansions(&w.asm[lane]);
            raw_shapes(n, a.d, a.n_raw, &w.linv, &w.y, &w.wy, expansions, &mut w.phi, &mut w.shapes);
        }
        true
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
        let inertia = inertia(&w.rr_inv, nr, a);
        let (l, ra) = (&w.single.a, &w.single.ra);
        w.col.resize(d, 0.0);
        w.col[..nr].copy_from_slice(&w.rr_inv[a * nr..(a + 1) * nr]);
        for i in nr..d {
            let s: f64 = (0..i).map(|k| l[i + k * d][0] * w.col[k]).sum();
            w.col[i] = -s * ra[i][0];
        }
        let mech: f64 = w.col[nr..].iter().map(|x| x * x).sum();
        (inertia, 1.0 + inertia * mech)
    }

    /// Number of raw coordinates (rows of the shapes).
    pub(super) fn n_raw(&self) -> usize {
        self.asm.n_raw
    }
}

/// J_α = 1/[M_rr⁻¹]_αα from L_rr⁻¹ (nr × nr): the squared norm of its column α.
fn inertia(rr_inv: &[f64], nr: usize, a: usize) -> f64 {
    1.0 / (0..nr).map(|r| rr_inv[r + a * nr].powi(2)).sum::<f64>()
}
