//! Several dense points at once through the reduction and the eigen stages,
//! one point per SIMD lane.
//!
//! A point's reduction and eigen-decomposition are chains of dependent
//! operations too short to fill a core at n ≈ 14: the QL iteration's ~200
//! plane rotations each wait through a square root and a division, the
//! reduction's loops are of length n. A [`Group`] of L points keeps every
//! matrix lane-interleaved (entry (i, j) of an r-row matrix at `i + j * r`,
//! an array of L values, lane l holding point l), so that every operation of
//! the kernels is one vector instruction over the L points and their latency
//! chains overlap. L = 1 is a single point, L = [`LANES`] a group; the
//! kernels are the same code for both.
//!
//! Per lane every kernel performs the same floating-point operations in the
//! same order whatever L is and whatever the other lanes hold: a per-lane
//! branch is a mask and a select that leaves a masked lane untouched, and no
//! operation is fused (IEEE addition, multiplication, division and square
//! root round alike in SSE2 and AVX2). A point's result is therefore bit for
//! bit the same whichever group and lane it is solved in, with L = 1 or L =
//! [`LANES`], and on any x86-64 CPU. The group's body is compiled twice,
//! portable and for AVX2, and chosen at run time as the structured route's
//! kernels are ([`crate::structured::kernels`], `FLEXCRAFT_KERNELS`).

use super::dense_assembly::{Assembly, AssemblyWork};
use super::kernels::{
    add_lower_times_blocks, cholesky, cholesky_solve_transposed, invert_lower, sub_gram, symmetrize, times,
    times_lower_transpose,
};
use super::lanes_eigen::{ql_implicit, times_tridiagonal_factor, tridiagonal_factor, tridiagonalize};

/// Points per group: one 256-bit register of f64.
pub(super) const LANES: usize = 4;

/// The lane-interleaved buffers of a group of L points, allocated once per
/// worker.
#[derive(Debug, Clone, Default)]
pub(super) struct Group<const L: usize> {
    /// A = M_r'r' (d × d), factored in place.
    pub(super) a: Vec<[f64; L]>,
    /// M_ee (n × n), then M* = M_ee − BᵀA⁻¹B, then its factor; K_ee.
    m: Vec<[f64; L]>,
    k: Vec<[f64; L]>,
    /// Bᵀ and (A⁻¹B)ᵀ (n × d).
    bt: Vec<[f64; L]>,
    ab: Vec<[f64; L]>,
    /// Reciprocals of the diagonals of A's and M*'s Cholesky factors.
    pub(super) ra: Vec<[f64; L]>,
    rm: Vec<[f64; L]>,
    /// L⁻¹ of M* = L Lᵀ (n × n).
    pub(super) linv: Vec<[f64; L]>,
    x: Vec<[f64; L]>,
    c: Vec<[f64; L]>,
    z: Vec<[f64; L]>,
    /// W = (A⁻¹B)[..rows] L⁻ᵀ (rows × n).
    w: Vec<[f64; L]>,
    /// The eigenvalues of C, unsorted.
    pub(super) diag: Vec<[f64; L]>,
    e: Vec<[f64; L]>,
    tau: Vec<[f64; L]>,
    p: Vec<[f64; L]>,
    /// C's eigenvectors (n × n) when shapes are needed, else W's attitude rows
    /// times them (rows × n); columns in the order of `diag`.
    pub(super) v: Vec<[f64; L]>,
    /// W times the eigenvectors (rows × n) when shapes are needed.
    pub(super) wy: Vec<[f64; L]>,
    /// L_rr⁻¹ (nr × nr) of A's leading factor: M_rr⁻¹ = L_rr⁻ᵀ L_rr⁻¹.
    pub(super) rr_inv: Vec<[f64; L]>,
    l_rr: Vec<[f64; L]>,
}

impl<const L: usize> Group<L> {
    /// The group from its points' assembled blocks, lane l from `points[l]`
    /// or, where that is `None`, a placeholder (unit masses, no stiffness)
    /// that the stages solve at once and whose results are discarded. Every
    /// entry is written whole (a store per lane would stall the vector loads
    /// that follow).
    pub(super) fn load(&mut self, asm: &Assembly, points: [Option<&AssemblyWork>; L]) {
        let (d, n) = (asm.d, asm.n);
        let unit = |r: usize, c: usize| if r == c { 1.0 } else { 0.0 };
        fill(&mut self.a, d, d, &points, |p, r, c| p.a[r + c * d], unit);
        fill(&mut self.m, n, n, &points, |p, r, c| p.m[r + c * n], unit);
        fill(&mut self.k, n, n, &points, |p, r, c| p.k[r + c * n], |_, _| 0.0);
        fill(&mut self.bt, n, d, &points, |p, r, c| p.b[c + r * d], |_, _| 0.0);
    }

    /// Standard form C = L⁻¹ K L⁻ᵀ, W = (A⁻¹B)[..rows] L⁻ᵀ and L_rr⁻¹ of every
    /// lane; a lane whose factorisation fails is marked false in `ok`.
    pub(super) fn reduce(&mut self, asm: &Assembly, rows: usize, ok: &mut [bool; L]) {
        #[cfg(target_arch = "x86_64")]
        if L > 1 && avx2() {
            // SAFETY: `avx2` checked that the CPU has AVX2.
            return unsafe { reduce_avx2(self, asm, rows, ok) };
        }
        reduce_body(self, asm, rows, ok);
    }

    /// Eigen-decomposition of every lane's C (n × n): eigenvalues into `diag`,
    /// with `vectors` the eigenvectors into `v` and W times them into `wy`,
    /// else W's `rows` rows times them into `v`; a lane where QL does not
    /// converge is marked false in `ok`.
    pub(super) fn eigen(&mut self, n: usize, rows: usize, vectors: bool, ok: &mut [bool; L]) {
        #[cfg(target_arch = "x86_64")]
        if L > 1 && avx2() {
            // SAFETY: `avx2` checked that the CPU has AVX2.
            return unsafe { eigen_avx2(self, n, rows, vectors, ok) };
        }
        eigen_body(self, n, rows, vectors, ok);
    }
}

/// `dst` ← a rows × cols matrix, lane l's entry (r, c) `at(points[l], r, c)`,
/// or `none(r, c)` where the lane has no point.
fn fill<const L: usize>(
    dst: &mut Vec<[f64; L]>,
    rows: usize,
    cols: usize,
    points: &[Option<&AssemblyWork>; L],
    at: impl Fn(&AssemblyWork, usize, usize) -> f64,
    none: impl Fn(usize, usize) -> f64,
) {
    dst.resize(rows * cols, [0.0; L]);
    for c in 0..cols {
        for r in 0..rows {
            dst[r + c * rows] = std::array::from_fn(|l| points[l].map_or_else(|| none(r, c), |p| at(p, r, c)));
        }
    }
}

/// Whether the group bodies run as AVX2 (the CPU has it and `FLEXCRAFT_KERNELS`
/// does not ask for the portable kernels).
#[cfg(target_arch = "x86_64")]
fn avx2() -> bool {
    crate::structured::kernels() != "portable"
}

/// [`Group::reduce`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn reduce_avx2<const L: usize>(g: &mut Group<L>, asm: &Assembly, rows: usize, ok: &mut [bool; L]) {
    reduce_body(g, asm, rows, ok);
}

/// [`Group::eigen`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn eigen_avx2<const L: usize>(g: &mut Group<L>, n: usize, rows: usize, vectors: bool, ok: &mut [bool; L]) {
    eigen_body(g, n, rows, vectors, ok);
}

#[inline(always)]
fn reduce_body<const L: usize>(g: &mut Group<L>, asm: &Assembly, rows: usize, ok: &mut [bool; L]) {
    let (nr, d, n) = (asm.nr, asm.d, asm.n);
    let zero = [0.0; L];
    g.ra.resize(d, zero);
    g.rm.resize(n, zero);
    cholesky(&mut g.a, d, &mut g.ra, ok);
    // (A⁻¹B)ᵀ on the columns of Bᵀ, then M* = M_ee − Bᵀ A⁻¹ B by columns.
    g.ab.clone_from(&g.bt);
    cholesky_solve_transposed(&g.a, &g.ra, d, &mut g.ab, n);
    sub_gram(&mut g.m, n, &g.bt, &g.ab, d);
    cholesky(&mut g.m, n, &mut g.rm, ok);
    g.linv.resize(n * n, zero);
    invert_lower(&g.m, &g.rm, n, &mut g.linv);
    // C = (L⁻¹ K) L⁻ᵀ, K block by block (elements share no elastic entry).
    g.x.resize(n * n, zero);
    g.x.fill(zero);
    add_lower_times_blocks(&g.linv, &g.k, n, &asm.k_blocks, &mut g.x);
    g.c.resize(n * n, zero);
    times_lower_transpose(&g.x, n, &g.linv, n, &mut g.c);
    symmetrize(&mut g.c, n);
    // W over the first `rows` rows of A⁻¹B.
    g.z.resize(rows * n, zero);
    for j in 0..n {
        for r in 0..rows {
            g.z[r + j * rows] = g.ab[j + r * n];
        }
    }
    g.w.resize(rows * n, zero);
    times_lower_transpose(&g.z, rows, &g.linv, n, &mut g.w);
    // L_rr⁻¹ from A's leading factor.
    g.l_rr.resize(nr * nr, zero);
    for c in 0..nr {
        for r in 0..nr {
            g.l_rr[r + c * nr] = if r >= c { g.a[r + c * d] } else { zero };
        }
    }
    g.rr_inv.resize(nr * nr, zero);
    invert_lower(&g.l_rr, &g.ra[..nr], nr, &mut g.rr_inv);
    // A failed lane's C is meaningless: zero, its eigen stage ends at once.
    for (l, _) in ok.iter().enumerate().filter(|(_, ok)| !**ok) {
        g.c.iter_mut().for_each(|v| v[l] = 0.0);
    }
}

#[inline(always)]
fn eigen_body<const L: usize>(g: &mut Group<L>, n: usize, rows: usize, vectors: bool, ok: &mut [bool; L]) {
    let zero = [0.0; L];
    // The reduction runs on P C P, P the reversal (entry (i, j) at
    // (n−1−i, n−1−j)), and its result is reversed back: T = P T' P and
    // Q = P Q' P are those of a reduction from C's last row up, the general
    // route's (`linalg`'s tred2), on which the QL iteration needs fewer sweeps
    // than on a reduction from the first column down.
    g.z.clear();
    g.z.extend(g.c.iter().rev());
    for buf in [&mut g.diag, &mut g.e, &mut g.tau, &mut g.p] {
        buf.resize(n, zero);
    }
    tridiagonalize(&mut g.z, n, &mut g.diag, &mut g.e, &mut g.tau, &mut g.p);
    g.diag.reverse();
    if n > 1 {
        g.e[1..].reverse();
    }
    let v_rows = if vectors {
        g.v.resize(n * n, zero);
        tridiagonal_factor(&g.z, &g.tau, n, &mut g.v);
        g.v.reverse();
        n
    } else {
        // W P, times the factor, times P again.
        g.v.clear();
        g.v.extend(g.w.chunks_exact(rows).rev().flatten());
        times_tridiagonal_factor(&g.z, &g.tau, n, &mut g.v, rows);
        for j in 0..n / 2 {
            let (head, tail) = g.v.split_at_mut((n - 1 - j) * rows);
            head[j * rows..(j + 1) * rows].swap_with_slice(&mut tail[..rows]);
        }
        rows
    };
    let converged = if L == 1 {
        // One point: the scalar QL, bit for bit each lane of the lockstep one
        // (lanes_eigen's tests), without its masks and selects.
        let (v, d, e) = (g.v.as_flattened_mut(), g.diag.as_flattened_mut(), g.e.as_flattened_mut());
        [crate::linalg::ql_implicit(v, v_rows, d, e, n).is_ok(); L]
    } else {
        ql_implicit(&mut g.v, v_rows, &mut g.diag, &mut g.e, n)
    };
    ok.iter_mut().zip(converged).for_each(|(o, c)| *o &= c);
    if vectors {
        g.wy.resize(rows * n, zero);
        times(&g.w, rows, &g.v, n, n, &mut g.wy);
    }
}
