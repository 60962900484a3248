//! The d × d secular matrix T(λ) = I + λ Σ_g S_g / (p_g − λ) and its roots.
//!
//! p_g are the distinct coupled constrained eigenvalues ω_c², S_g = C_g C_gᵀ
//! (rank r_g ≤ d) the outer products of their normalised participations, d the
//! size of the extended rigid set. With P(σ) = Σ_{p_g < σ} r_g, the number of
//! unconstrained eigenvalues below σ is N(σ) = P(σ) − #{eigenvalues of T(σ) ≤ 0}
//! (Haynsworth inertia additivity on [[Λ − σI, Cᵀ], [C, −I/σ]]), and
//! dT/dλ = Σ_g p_g S_g / (p_g − λ)² ⪰ 0, so each eigenvalue branch of T rises
//! between poles. Root i is bracketed by the interlacing bounds
//! q_i ≤ μ_i ≤ min(q_{i+d}, q_i / (1 − ‖C‖²)) over the poles q counted with rank;
//! each evaluation narrows the bracket by the count and names the branch whose
//! zero is root i; a rational step osculating that branch (value and slope, with
//! the pole on the side it moves to, as LAPACK's dlaed4) or a bisection moves on
//! (the iteration itself is in `roots.rs`). All unconverged roots are evaluated
//! at once: by the fused AVX-512 kernels of `fused.rs`, or as one matrix product
//! of their weights with the packed S_g.

use super::fused;
use super::hybrid::Groups;
use crate::error::Result;
use crate::linalg::sym_eigen;
use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut, DVector, Dyn};

pub(super) const EPS: f64 = f64::EPSILON;
/// Iterations allowed per root (a bisection halves the bracket each time, so
/// 200 is far beyond any bracket of finite floats).
pub const MAX_ITER: usize = 200;
/// Roots within this fraction of λ from a pole are refined in their offset from
/// it (below, the offset's relative error from λ's rounding is < 1e-13).
pub const POLISH_FRACTION: f64 = 1e-2;
/// Newton steps of the refinement (from a few ulp of λ, each squares the
/// offset's relative error).
pub const POLISH_STEPS: usize = 3;

/// The secular matrix of one spacecraft.
#[derive(Debug, Clone)]
pub struct Secular {
    pub(super) d: usize,
    /// Distinct coupled poles, ascending.
    pub(super) poles: Vec<f64>,
    /// cum[g] = Σ_{h<g} r_h (length G + 1).
    pub(super) cum: Vec<usize>,
    /// Packed upper triangles of S_g (column by column), row-major
    /// G × d(d+1)/2: s[g np + k], each pole's entries contiguous.
    s: Vec<f64>,
    /// tr S_g, for the rounding bound of T.
    pub(super) tr: Vec<f64>,
    /// Bases V_g of the couplings (S_g = V_g V_gᵀ), column-major d × Σ r_g:
    /// group g owns columns cum[g]..cum[g + 1].
    pub(super) basis: Vec<f64>,
    /// Poles repeated by rank (the interlacing sequence q).
    q: Vec<f64>,
    /// ‖C‖², which is < 1 exactly when the hub-free mass is positive definite.
    c2max: f64,
}

/// Scratch of batched evaluations (one matrix product for many points), reused
/// across the rounds of the iteration.
#[derive(Debug, Default)]
pub struct Batch {
    w: Vec<f64>,
    /// The products, column-major with `stride` rows: the points in blocks of
    /// `block`, each block's T rows followed by its T' rows.
    out: Vec<f64>,
    /// Rounding scale of T at each point: 1 + Σ_g |λ/(p_g − λ)| tr S_g.
    pub scale: Vec<f64>,
    rows: usize,
    stride: usize,
    block: usize,
}

impl Batch {
    /// Packed entry k of T(x_r) − I (upper triangle, column by column).
    pub fn t(&self, r: usize, k: usize) -> f64 {
        let r0 = r - r % self.block;
        self.out[k * self.stride + r + r0]
    }

    /// Packed entry k of T'(x_r).
    pub fn tp(&self, r: usize, k: usize) -> f64 {
        let r0 = r - r % self.block;
        self.out[k * self.stride + r + r0 + self.block.min(self.rows - r0)]
    }
}

/// The first `n` entries of `v`, grown (never shrunk) to hold them: a buffer
/// reused across rounds and solutions is zero-filled only the first time it
/// reaches a size, not every time a round needs it again.
fn grow(v: &mut Vec<f64>, n: usize) -> &mut [f64] {
    if v.len() < n {
        v.resize(n, 0.0);
    }
    &mut v[..n]
}

/// T(λ) and T'(λ) at one point.
pub struct Eval {
    pub t: DMatrix<f64>,
    pub tp: DMatrix<f64>,
}

/// A converged root with the null vector u of T(μ) (unit) and uᵀT'(μ)u.
#[derive(Debug, Clone)]
pub struct Root {
    pub lambda: f64,
    pub u: DVector<f64>,
    pub curvature: f64,
}

impl Secular {
    /// The secular matrix of `groups`; `c2max` = ‖C‖².
    pub fn new(groups: Groups, c2max: f64) -> Self {
        let Groups { d, poles, cum, basis } = groups;
        let g_n = poles.len();
        let np = d * (d + 1) / 2;
        let mut s = vec![0.0; np * g_n];
        let mut q = Vec::with_capacity(cum[g_n]);
        let mut tr = Vec::with_capacity(g_n);
        for (g, &pole) in poles.iter().enumerate() {
            // S_g = V_g V_gᵀ entry by entry (no product matrix per pole).
            let (v, r) = (&basis[cum[g] * d..cum[g + 1] * d], cum[g + 1] - cum[g]);
            let entry = |a: usize, b: usize| (0..r).map(|j| v[j * d + a] * v[j * d + b]).sum::<f64>();
            let mut k = 0;
            for c in 0..d {
                for rr in 0..=c {
                    s[g * np + k] = entry(rr, c);
                    k += 1;
                }
            }
            q.extend(std::iter::repeat_n(pole, r));
            tr.push(v.iter().map(|x| x * x).sum());
        }
        Secular { d, poles, cum, s, tr, basis, q, c2max }
    }

    /// Packed T − I and T' at every x_r = origin_r + τ_r, formed as the
    /// distances (p_g − origin) − τ, so with the origin at a pole they keep
    /// relative precision however close x is to it (as LAPACK's dlaed4 shifts
    /// its origin). With `without`, point r leaves out the term of pole
    /// `without[r]`. By the fused AVX-512 kernel where the CPU has it (`fused.rs`,
    /// d = 3 or 6), else by matrix products ([`Secular::eval_by_product`]).
    pub fn eval_many(&self, origin: &[f64], tau: &[f64], without: Option<&[usize]>, b: &mut Batch) {
        self.eval_with(fused::kernels(), origin, tau, without, b);
    }

    /// [`Secular::eval_many`] by the kernels `k` (the portable route where
    /// they do not run here).
    fn eval_with(&self, k: fused::Kernels, origin: &[f64], tau: &[f64], without: Option<&[usize]>, b: &mut Batch) {
        let (r_n, np) = (origin.len(), self.d * (self.d + 1) / 2);
        if !fused::fused(k, self.d) {
            return self.eval_by_product(origin, tau, without, b);
        }
        *b = Batch { rows: r_n, stride: 2 * r_n, block: k.lanes(), ..std::mem::take(b) };
        b.scale.clear();
        b.scale.resize(r_n, 0.0);
        let poles = fused::Poles { p: &self.poles, tr: &self.tr, s: &self.s };
        let out = grow(&mut b.out, 2 * r_n * np);
        fused::eval(k, &poles, self.d, origin, tau, without, out, &mut b.scale, &mut b.w);
    }

    /// [`Secular::eval_many`] as matrix products: the weights λ/(p_g − λ) and
    /// p_g/(p_g − λ)² (2R × G) times the packed S_g (G × d(d+1)/2), in blocks of
    /// roots whose weights fit [`BLOCK_BYTES`], so that they are still in cache
    /// when the product reads them.
    fn eval_by_product(&self, origin: &[f64], tau: &[f64], without: Option<&[usize]>, b: &mut Batch) {
        let (g_n, r_n, np) = (self.poles.len(), origin.len(), self.d * (self.d + 1) / 2);
        let most = (BLOCK_BYTES / (16 * g_n.max(1))).max(16);
        let block = r_n.div_ceil(r_n.div_ceil(most).max(1)).max(1);
        *b = Batch { rows: r_n, stride: 2 * r_n, block, ..std::mem::take(b) };
        b.scale.clear();
        b.scale.resize(r_n, 1.0);
        let s = self.s_view();
        // gemm with β = 0 never reads the output.
        let out = grow(&mut b.out, 2 * r_n * np);
        for r0 in (0..r_n).step_by(block) {
            let m = block.min(r_n - r0);
            // Column g of the block's weights (2m × G, column-major) holds T's
            // rows 0..m, then T''s; every entry is written below.
            let w = grow(&mut b.w, 2 * m * g_n);
            for ((&p, &tr), col) in self.poles.iter().zip(&self.tr).zip(w.chunks_exact_mut(2 * m)) {
                let (wv, wd) = col.split_at_mut(m);
                let rows = r0..r0 + m;
                weights(p, tr, &origin[rows.clone()], &tau[rows.clone()], wv, wd, &mut b.scale[rows]);
            }
            for (k, &g) in without.map_or(&[][..], |wo| &wo[r0..r0 + m]).iter().enumerate() {
                w[g * 2 * m + k] = 0.0;
                w[g * 2 * m + m + k] = 0.0;
            }
            let w = DMatrixView::from_slice(w, 2 * m, g_n);
            DMatrixViewMut::from_slice_with_strides_mut(&mut out[2 * r0..], 2 * m, np, 1, 2 * r_n)
                .gemm(1.0, &w, &s, 0.0);
        }
    }

    /// Packed R_g − I at every pole: T(p_g) with the term of pole g left out.
    pub fn eval_at_poles(&self, b: &mut Batch) {
        let g_n = self.poles.len();
        for (h, (&p, col)) in self.poles.iter().zip(grow(&mut b.w, g_n * g_n).chunks_exact_mut(g_n)).enumerate() {
            // Branch-free so it vectorises; the term of pole h itself is then dropped.
            col.iter_mut().zip(&self.poles).for_each(|(v, &x)| *v = x / (p - x));
            col[h] = 0.0;
        }
        self.product(b, g_n);
    }

    /// b.out = b.w (rows × G) · S (G × d(d+1)/2), at matrix-product speed: T at
    /// `rows` points (no T').
    fn product(&self, b: &mut Batch, rows: usize) {
        let (g_n, np, stride) = (self.poles.len(), self.d * (self.d + 1) / 2, rows);
        *b = Batch { rows, stride, block: rows.max(1), ..std::mem::take(b) };
        // gemm with β = 0 never reads the output.
        let out = grow(&mut b.out, stride * np);
        let w = DMatrixView::from_slice(&b.w[..stride * g_n], stride, g_n);
        let s = self.s_view();
        let mut out = DMatrixViewMut::from_slice(out, stride, np);
        out.gemm(1.0, &w, &s, 0.0);
    }

    /// The packed S_g as a G × d(d+1)/2 matrix.
    fn s_view(&self) -> DMatrixView<'_, f64, Dyn, Dyn> {
        let np = self.d * (self.d + 1) / 2;
        DMatrixView::from_slice_with_strides(&self.s, self.poles.len(), np, np, 1)
    }

    /// Number of coupled roots (Σ r_g).
    pub fn n_roots(&self) -> usize {
        self.q.len()
    }

    /// T(x), T'(x); `w` is scratch.
    pub fn eval(&self, x: f64, w: &mut Vec<f64>) -> Eval {
        self.eval_about(0.0, x, w)
    }

    /// T and T' at x = origin + τ. The
    /// distances p_g − x are formed as (p_g − origin) − τ: with the origin at the
    /// pole nearest to x they keep relative precision however close x is to it
    /// (as LAPACK's dlaed4 shifts its origin), and so do T' and the k from it.
    fn eval_about(&self, origin: f64, tau: f64, w: &mut Vec<f64>) -> Eval {
        let np = self.d * (self.d + 1) / 2;
        let x = origin + tau;
        w.clear();
        w.resize(2 * np, 0.0);
        let (pt, ptp) = w.split_at_mut(np);
        for (g, &p) in self.poles.iter().enumerate() {
            let inv = 1.0 / ((p - origin) - tau);
            let (wv, wd) = (x * inv, p * inv * inv);
            for ((a, b), &sk) in pt.iter_mut().zip(ptp.iter_mut()).zip(&self.s[g * np..(g + 1) * np]) {
                *a += wv * sk;
                *b += wd * sk;
            }
        }
        let mut t = DMatrix::zeros(self.d, self.d);
        let mut tp = DMatrix::zeros(self.d, self.d);
        let mut k = 0;
        for c in 0..self.d {
            for r in 0..=c {
                t[(r, c)] = pt[k];
                t[(c, r)] = pt[k];
                tp[(r, c)] = ptp[k];
                tp[(c, r)] = ptp[k];
                k += 1;
            }
            t[(c, c)] += 1.0;
        }
        Eval { t, tp }
    }

    /// Distance from x to the nearest pole.
    pub fn pole_distance(&self, x: f64) -> f64 {
        let g = self.poles.partition_point(|&p| p < x);
        let right = self.poles.get(g).map_or(f64::INFINITY, |p| p - x);
        let left = g.checked_sub(1).map_or(f64::INFINITY, |h| x - self.poles[h]);
        right.min(left)
    }

    /// Interlacing bounds q_i ≤ μ_i ≤ min(q_{i+d}, q_i / (1 − ‖C‖²)), as q_i and
    /// the width of the bracket above it. A lone appendage's root lies on the
    /// upper bound, q_i ‖C‖²/(1 − ‖C‖²) above its pole: formed as an offset
    /// (q_i/(1 − ‖C‖²) − q_i would carry the ulp of λ, 1e-9 of an offset of 1e-7 λ,
    /// into the root and its k) and widened by the rounding of ‖C‖².
    pub(super) fn bracket(&self, i: usize) -> (f64, f64) {
        let lo = self.q[i];
        let mut width = lo * self.c2max / (1.0 - self.c2max) * (1.0 + 16.0 * EPS);
        if let Some(&q) = self.q.get(i + self.d) {
            width = width.min(q - lo);
        }
        (lo, width.max(0.0))
    }

    /// A root `r` converged in λ (to a few ulp of λ, in the bracket [lo, hi])
    /// refined in its offset y = λ − p from the nearest pole p when y ≤
    /// [`POLISH_FRACTION`] λ. The ulp of λ would otherwise be a relative error
    /// ε λ / y in p − λ, in T' ∝ 1/(p − λ)² and so in k (a weakly coupled
    /// appendage: y ≈ λ ‖c‖², k ≈ ‖c‖²). Newton steps on the branch of T(p + y)
    /// whose eigenvector continues r's, with T evaluated about the origin p
    /// (distances (p_g − p) − y), pin y to relative precision.
    pub(super) fn polish(&self, mut r: Root, lo: f64, hi: f64, w: &mut Vec<f64>) -> Result<Root> {
        let g = self.poles.partition_point(|&p| p < r.lambda);
        let near = [g.checked_sub(1), Some(g)]
            .into_iter()
            .flatten()
            .filter_map(|h| self.poles.get(h).copied())
            .min_by(|p, q| (p - r.lambda).abs().total_cmp(&(q - r.lambda).abs()));
        let Some(p) = near else { return Ok(r) };
        let mut y = r.lambda - p;
        if y == 0.0 || y.abs() > POLISH_FRACTION * r.lambda {
            return Ok(r);
        }
        let slack = 4.0 * EPS * r.lambda;
        let (ylo, yhi) = ((lo - p) - slack, (hi - p) + slack);
        for _ in 0..POLISH_STEPS {
            let ev = self.eval_about(p, y, w);
            let (vals, vecs) = sym_eigen(&ev.t, "secular matrix T(λ)")?;
            let kk = (0..vals.len())
                .max_by(|&a, &b| vecs.column(a).dot(&r.u).abs().total_cmp(&vecs.column(b).dot(&r.u).abs()))
                .unwrap_or(0);
            let u = vecs.column(kk).into_owned();
            let slope = (u.transpose() * &ev.tp * &u)[0];
            r = Root { lambda: p + y, u, curvature: slope };
            if !(slope > 0.0) {
                break;
            }
            let yn = y - vals[kk] / slope;
            if !(yn > ylo && yn < yhi) || (yn - y).abs() <= 2.0 * EPS * y.abs() {
                break;
            }
            y = yn;
        }
        Ok(r)
    }

    /// A root pinned by a collapsed bracket at x = origin + τ: the eigenvector
    /// nearest to zero there, T and T' evaluated about the origin so that the
    /// offset (and the k that depends on it) keeps its relative precision.
    pub(super) fn settle(&self, origin: f64, tau: f64, w: &mut Vec<f64>) -> Result<Root> {
        let x = origin + tau;
        let ev = self.eval_about(origin, tau, w);
        let (theta, vecs) = sym_eigen(&ev.t, "secular matrix T(λ)")?;
        let kk = (0..theta.len()).min_by(|&a, &b| theta[a].abs().total_cmp(&theta[b].abs())).unwrap_or(0);
        let u = vecs.column(kk).into_owned();
        let slope = (u.transpose() * &ev.tp * &u)[0];
        Ok(Root { lambda: x, u, curvature: slope })
    }
}

/// One pole's weights at every x_r = o_r + t_r: wv_r = x_r/(p − x_r),
/// wd_r = p/(p − x_r)², and scale_r += |wv_r| tr S_g, [`LANES`] roots at a time
/// in fixed-size arrays, so the divisions vectorise (a loop over zipped slices
/// compiled to scalar divisions: a third of a continued solution's time).
fn weights(p: f64, tr: f64, o: &[f64], t: &[f64], wv: &mut [f64], wd: &mut [f64], scale: &mut [f64]) {
    #[inline(always)]
    fn lanes<const L: usize>(p: f64, tr: f64, o: &[f64], t: &[f64], wv: &mut [f64], wd: &mut [f64], sc: &mut [f64]) {
        let mut inv = [0.0; L];
        for j in 0..L {
            inv[j] = 1.0 / ((p - o[j]) - t[j]);
        }
        for j in 0..L {
            let v = (o[j] + t[j]) * inv[j];
            wv[j] = v;
            wd[j] = p * inv[j] * inv[j];
            sc[j] += v.abs() * tr;
        }
    }
    let n = o.len();
    let body = n - n % LANES;
    for i in (0..body).step_by(LANES) {
        let r = i..i + LANES;
        lanes::<LANES>(p, tr, &o[r.clone()], &t[r.clone()], &mut wv[r.clone()], &mut wd[r.clone()], &mut scale[r]);
    }
    for i in body..n {
        let r = i..i + 1;
        lanes::<1>(p, tr, &o[r.clone()], &t[r.clone()], &mut wv[r.clone()], &mut wd[r.clone()], &mut scale[r]);
    }
}

/// Bytes of weights (2 × roots × poles) per matrix product of
/// [`Secular::eval_many`]: about half a core's L2 cache, so that they stay in
/// it between being written and read. One product for all roots at 200 poles;
/// at 400 poles three, 10 % faster than one (the weights of 400 roots, 2.6 MB,
/// spilled out of the 2 MB L2); smaller blocks at 200 poles cost 7 % more.
const BLOCK_BYTES: usize = 1 << 20;

/// Roots per step of [`weights`].
const LANES: usize = 4;

/// T(x_r) (d × d, column-major, both triangles) from row r of a batch.
#[inline(always)]
pub(super) fn unpack(batch: &Batch, r: usize, d: usize, t: &mut [f64]) {
    let mut k = 0;
    for c in 0..d {
        for rr in 0..=c {
            let v = batch.t(r, k);
            t[rr + c * d] = v;
            t[c + rr * d] = v;
            k += 1;
        }
        t[c + c * d] += 1.0;
    }
}

/// uᵀT'(x_r)u from row r of a batch.
#[inline(always)]
pub(super) fn packed_form(batch: &Batch, r: usize, d: usize, u: &[f64]) -> f64 {
    let mut k = 0;
    let mut sum = 0.0;
    for c in 0..d {
        for rr in 0..c {
            sum += 2.0 * batch.tp(r, k) * u[rr] * u[c];
            k += 1;
        }
        sum += batch.tp(r, k) * u[c] * u[c];
        k += 1;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A secular matrix of size d with `n` poles, some of rank 2.
    fn sample(d: usize, n: usize) -> Secular {
        let mut groups = Groups::new(d);
        for j in 0..n {
            let rank = 1 + usize::from(j % 5 == 3);
            let v: Vec<f64> = (0..d * rank).map(|i| ((i * 13 + j * 7) as f64 * 0.61).sin() * 0.3).collect();
            groups.push(1.0 + 0.41 * j as f64 + 0.05 * (j as f64).cos(), &v);
        }
        Secular::new(groups, 0.5)
    }

    #[test]
    fn fused_and_product_evaluations_agree_to_rounding() {
        // Both routes for d = 3 and 6, point counts that fill whole and partial
        // blocks of eight, and with one pole left out per point; next to a pole
        // (τ = 1e-9) T's terms are large, so agreement is relative to T's scale.
        let routes = [fused::Kernels::Avx2, fused::Kernels::Avx512];
        for (k, d) in routes.into_iter().filter(|&k| k <= fused::best()).flat_map(|k| [(k, 3), (k, 6)]) {
            let sec = sample(d, 40);
            let np = d * (d + 1) / 2;
            for r_n in [1, 7, 8, 13, 40] {
                let origin: Vec<f64> = (0..r_n).map(|r| sec.poles[(r * 3) % 40]).collect();
                let tau: Vec<f64> = (0..r_n).map(|r| [1e-9, -0.1, 0.2, 3e-4][r % 4]).collect();
                let without: Vec<usize> = (0..r_n).map(|r| (r * 3) % 40).collect();
                for wo in [None, Some(&without[..])] {
                    let (mut fb, mut pb) = (Batch::default(), Batch::default());
                    sec.eval_with(k, &origin, &tau, wo, &mut fb);
                    sec.eval_by_product(&origin, &tau, wo, &mut pb);
                    for r in 0..r_n {
                        let x = origin[r] + tau[r];
                        let slope_scale: f64 =
                            (0..40).map(|g| sec.poles[g] * sec.tr[g] / (sec.poles[g] - x).powi(2)).sum();
                        assert!((fb.scale[r] / pb.scale[r] - 1.0).abs() < 1e-14, "{k:?}, d {d}, {r_n} points: scale");
                        for e in 0..np {
                            let (ft, pt) = (fb.t(r, e), pb.t(r, e));
                            assert!(
                                (ft - pt).abs() <= 1e-14 * pb.scale[r],
                                "{k:?} d {d}, {r_n} points, T {e}: {ft} vs {pt}"
                            );
                            let (ftp, ptp) = (fb.tp(r, e), pb.tp(r, e));
                            assert!((ftp - ptp).abs() <= 1e-14 * slope_scale, "{k:?} d {d}, T' {e}: {ftp} vs {ptp}");
                        }
                    }
                    if wo.is_some() {
                        // The left-out term is the dominant one at τ = 1e-9.
                        assert!(fb.t(0, 0).abs() < 1e3, "pole term left out: {}", fb.t(0, 0));
                    }
                }
            }
        }
    }

    #[test]
    fn scalar_secular_equation_matches_the_one_coordinate_closed_form() {
        // One pole p with weight ζ: 1 + λζ/(p − λ) = 0 at λ = p/(1 − ζ).
        let (p, zeta): (f64, f64) = (4.0, 0.3);
        let mut groups = Groups::new(1);
        groups.push(p, &[zeta.sqrt()]);
        let sec = Secular::new(groups, zeta);
        let roots = sec.roots().unwrap();
        assert_eq!(roots.len(), 1);
        assert!((roots[0].lambda - p / (1.0 - zeta)).abs() < 1e-14 * p);
    }
}
