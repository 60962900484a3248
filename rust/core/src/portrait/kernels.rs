//! Small dense kernels of the dense route's reduction on lane-interleaved
//! column-major buffers: entry (i, j) of an r-row matrix at `i + j * r`, each
//! entry an array of L lanes, lane l holding point l of a group
//! (`lanes.rs`; L = 1 is a single point). Per lane every kernel performs
//! the same floating-point operations in the same order whatever L is and
//! whatever the other lanes hold (a per-lane branch is a select that leaves a
//! lane untouched, no fused multiply-add), so a point's result does not depend
//! on the group it is solved in. Everything is `#[inline(always)]`: the lanes
//! compile into the caller's vector instructions, one lane vector per
//! iteration of a column's loop.

use super::lanes_eigen::one_lane_vector_per_iteration;

/// Lane-wise x ← x + s y over a column (x − s y as x + (−s) y: the same
/// rounding, negation being exact).
#[inline(always)]
fn add_scaled<const L: usize>(x: &mut [[f64; L]], s: [f64; L], y: &[[f64; L]]) {
    for (xi, yi) in x.iter_mut().zip(y) {
        one_lane_vector_per_iteration::<L>();
        let (a, b) = (*xi, *yi);
        let mut out = [0.0; L];
        for l in 0..L {
            out[l] = a[l] + s[l] * b[l];
        }
        *xi = out;
    }
}

/// −s per lane.
#[inline(always)]
fn neg<const L: usize>(s: [f64; L]) -> [f64; L] {
    s.map(|v| -v)
}

/// [`add_scaled`] in the lanes where s ≠ 0 only (the others untouched: a
/// sparse operand's zeros skipped as a scalar loop would skip them).
#[inline(always)]
fn add_scaled_nonzero<const L: usize>(x: &mut [[f64; L]], s: [f64; L], y: &[[f64; L]]) {
    let live = s.map(|v| v != 0.0);
    if !live.contains(&true) {
        return;
    }
    for (xi, yi) in x.iter_mut().zip(y) {
        one_lane_vector_per_iteration::<L>();
        let (a, b) = (*xi, *yi);
        let mut out = [0.0; L];
        for l in 0..L {
            let t = a[l] + s[l] * b[l];
            out[l] = if live[l] { t } else { a[l] };
        }
        *xi = out;
    }
}

/// Lane-wise x ← r x over a column.
#[inline(always)]
fn scale<const L: usize>(x: &mut [[f64; L]], r: [f64; L]) {
    for xi in x {
        one_lane_vector_per_iteration::<L>();
        let a = *xi;
        let mut out = [0.0; L];
        for l in 0..L {
            out[l] = a[l] * r[l];
        }
        *xi = out;
    }
}

/// Cholesky factor L (A = L Lᵀ) of the n × n symmetric `a` in place, from its
/// lower triangle (the strict upper triangle is left as it was), and the
/// reciprocals of L's diagonal into `rdiag` (the solves multiply by them: a
/// division per entry costs more than the rest of a solve at these sizes).
/// A lane whose pivot is not positive and finite is marked false in `ok` and
/// goes on with pivot 1 (its results are meaningless, the other lanes'
/// unaffected). Left-looking, so that every update is a contiguous column.
#[inline(always)]
pub(super) fn cholesky<const L: usize>(a: &mut [[f64; L]], n: usize, rdiag: &mut [[f64; L]], ok: &mut [bool; L]) {
    for j in 0..n {
        let (done, rest) = a.split_at_mut(j * n);
        let col = &mut rest[j..n];
        for k in 0..j {
            let lk = &done[k * n + j..(k + 1) * n];
            add_scaled(col, neg(lk[0]), lk);
        }
        let pivot = col[0];
        let good = pivot.map(|p| p > 0.0 && p.is_finite());
        let mut ljj = [1.0; L];
        for l in 0..L {
            ljj[l] = if good[l] { pivot[l] } else { ljj[l] }.sqrt();
        }
        let r = ljj.map(|x| 1.0 / x);
        ok.iter_mut().zip(good).for_each(|(o, g)| *o &= g);
        col[0] = ljj;
        scale(&mut col[1..], r);
        rdiag[j] = r;
    }
}

/// `xt` ← (A⁻¹ X)ᵀ for `xt` = Xᵀ (cols × n, column-major: column k is row k
/// of X) and A = L Lᵀ (n × n), `l` and `rdiag` from [`cholesky`]: the
/// substitutions' row operations on X are contiguous columns of `xt`, of
/// length cols, where a solve per column of X would run chains of length n.
#[inline(always)]
pub(super) fn cholesky_solve_transposed<const L: usize>(
    l: &[[f64; L]],
    rdiag: &[[f64; L]],
    n: usize,
    xt: &mut [[f64; L]],
    cols: usize,
) {
    for j in 0..n {
        let (done, rest) = xt.split_at_mut(j * cols);
        let xj = &mut rest[..cols];
        for (k, xk) in done.chunks_exact(cols).enumerate() {
            add_scaled(xj, neg(l[j + k * n]), xk);
        }
        scale(xj, rdiag[j]);
    }
    for j in (0..n).rev() {
        let (head, later) = xt.split_at_mut((j + 1) * cols);
        let xj = &mut head[j * cols..];
        for (k, xk) in later.chunks_exact(cols).enumerate() {
            add_scaled(xj, neg(l[j + 1 + k + j * n]), xk);
        }
        scale(xj, rdiag[j]);
    }
}

/// `inv` ← L⁻¹ (lower triangular, zero above the diagonal) for the lower
/// triangular n × n `l` with the reciprocals `rdiag` of its diagonal.
#[inline(always)]
pub(super) fn invert_lower<const L: usize>(l: &[[f64; L]], rdiag: &[[f64; L]], n: usize, inv: &mut [[f64; L]]) {
    inv.fill([0.0; L]);
    for j in 0..n {
        let col = &mut inv[j * n..(j + 1) * n];
        col[j] = [1.0; L];
        for k in j..n {
            let mut v = col[k];
            for (x, r) in v.iter_mut().zip(&rdiag[k]) {
                *x *= r;
            }
            col[k] = v;
            add_scaled(&mut col[k + 1..], neg(v), &l[k + 1 + k * n..(k + 1) * n]);
        }
    }
}

/// `out` (r × n) ← X L⁻ᵀ for X (r × n) and the lower triangular `linv` = L⁻¹:
/// column j of the result is Σ_{k ≤ j} L⁻¹[j, k] X[:, k].
#[inline(always)]
pub(super) fn times_lower_transpose<const L: usize>(
    x: &[[f64; L]],
    rows: usize,
    linv: &[[f64; L]],
    n: usize,
    out: &mut [[f64; L]],
) {
    out.fill([0.0; L]);
    for j in 0..n {
        let dst = &mut out[j * rows..(j + 1) * rows];
        for k in 0..=j {
            add_scaled(dst, linv[j + k * n], &x[k * rows..(k + 1) * rows]);
        }
    }
}

/// `out` (r × n) ← A B for A (r × m) and B (m × n), B's zeros skipped.
#[inline(always)]
pub(super) fn times<const L: usize>(
    a: &[[f64; L]],
    rows: usize,
    b: &[[f64; L]],
    m: usize,
    n: usize,
    out: &mut [[f64; L]],
) {
    for j in 0..n {
        let dst = &mut out[j * rows..(j + 1) * rows];
        dst.fill([0.0; L]);
        for k in 0..m {
            add_scaled_nonzero(dst, b[k + j * m], &a[k * rows..(k + 1) * rows]);
        }
    }
}

/// `x` (n × n) += L⁻¹ K for the lower triangular `linv` = L⁻¹ and K zero
/// outside the diagonal blocks `blocks` (offset, size), K's zeros skipped.
#[inline(always)]
pub(super) fn add_lower_times_blocks<const L: usize>(
    linv: &[[f64; L]],
    k: &[[f64; L]],
    n: usize,
    blocks: &[(usize, usize)],
    x: &mut [[f64; L]],
) {
    for &(o, s) in blocks {
        for c in o..o + s {
            let dst = &mut x[c * n..(c + 1) * n];
            for r in o..o + s {
                add_scaled_nonzero(&mut dst[r..], k[r + c * n], &linv[r + r * n..(r + 1) * n]);
            }
        }
    }
}

/// `m` (n × n) −= Bᵀ (A⁻¹B) for `bt` = Bᵀ and `ab` = (A⁻¹B)ᵀ (n × d each),
/// by whole columns.
#[inline(always)]
pub(super) fn sub_gram<const L: usize>(m: &mut [[f64; L]], n: usize, bt: &[[f64; L]], ab: &[[f64; L]], d: usize) {
    for j in 0..n {
        let dst = &mut m[j * n..(j + 1) * n];
        for k in 0..d {
            add_scaled(dst, neg(ab[j + k * n]), &bt[k * n..(k + 1) * n]);
        }
    }
}

/// Replace the n × n `a` by (A + Aᵀ)/2.
#[inline(always)]
pub(super) fn symmetrize<const L: usize>(a: &mut [[f64; L]], n: usize) {
    for j in 0..n {
        for i in j + 1..n {
            one_lane_vector_per_iteration::<L>();
            let mut v = [0.0; L];
            for l in 0..L {
                v[l] = 0.5 * (a[i + j * n][l] + a[j + i * n][l]);
            }
            a[i + j * n] = v;
            a[j + i * n] = v;
        }
    }
}

/// [`cholesky`] of one point on flat buffers; false if A is not positive
/// definite.
pub(super) fn cholesky_in_place(a: &mut [f64], n: usize, rdiag: &mut [f64]) -> bool {
    let mut ok = [true];
    cholesky(a.as_chunks_mut().0, n, rdiag.as_chunks_mut().0, &mut ok);
    ok[0]
}

/// [`invert_lower`] of one point on flat buffers.
pub(super) fn lower_inverse(l: &[f64], rdiag: &[f64], n: usize, inv: &mut [f64]) {
    invert_lower::<1>(l.as_chunks().0, rdiag.as_chunks().0, n, inv.as_chunks_mut().0);
}

// The scalar eigen kernels the lane kernels (`lanes_eigen.rs`) are tested
// against, lane by lane, bit for bit; the route runs the lane kernels.

#[cfg(test)]
/// Householder tridiagonalisation T = Qᵀ A Q of the symmetric n × n `a` (both
/// triangles, column-major), as LAPACK's `dsytd2` (lower): every step is a
/// matrix–vector product and a rank-2 update over contiguous columns of the
/// trailing block. On return `d` is T's diagonal, `e[i]` = T[i, i−1] (`e[0]` =
/// 0), column k of `a` below the diagonal holds v_k (v_k[k+1] = 1) of
/// H_k = I − τ_k v_k v_kᵀ, Q = H_0 H_1 ⋯ H_{n−3}, and `tau[k]` = τ_k. `p` is
/// scratch of length n.
pub(super) fn tridiagonalize(a: &mut [f64], n: usize, d: &mut [f64], e: &mut [f64], tau: &mut [f64], p: &mut [f64]) {
    if n == 0 {
        return;
    }
    e[0] = 0.0;
    tau.fill(0.0);
    for k in 0..n.saturating_sub(2) {
        let m = n - k - 1;
        let (head, trail) = a.split_at_mut((k + 1) * n);
        let x = &mut head[k * n + k + 1..(k + 1) * n];
        let alpha = x[0];
        let xnorm2: f64 = x[1..].iter().map(|v| v * v).sum();
        if xnorm2 == 0.0 {
            e[k + 1] = alpha;
            continue;
        }
        let beta = -(alpha * alpha + xnorm2).sqrt().copysign(alpha);
        let t = (beta - alpha) / beta;
        let scale = 1.0 / (alpha - beta);
        x[0] = 1.0;
        for v in &mut x[1..] {
            *v *= scale;
        }
        e[k + 1] = beta;
        tau[k] = t;
        let v = &*x;
        // p = τ A₂₂ v, then w = p − (τ/2)(pᵀv) v.
        let p = &mut p[..m];
        p.fill(0.0);
        for (j, &vj) in v.iter().enumerate() {
            let s = t * vj;
            let col = &trail[j * n + k + 1..(j + 1) * n];
            for (pi, c) in p.iter_mut().zip(col) {
                *pi += s * c;
            }
        }
        let pv: f64 = p.iter().zip(v).map(|(a, b)| a * b).sum();
        let half = -0.5 * t * pv;
        for (pi, vi) in p.iter_mut().zip(v) {
            *pi += half * vi;
        }
        // A₂₂ −= v wᵀ + w vᵀ.
        for j in 0..m {
            let (wj, vj) = (p[j], v[j]);
            let col = &mut trail[j * n + k + 1..(j + 1) * n];
            for ((c, vi), pi) in col.iter_mut().zip(v).zip(&*p) {
                *c -= vi * wj + pi * vj;
            }
        }
    }
    if n >= 2 {
        e[n - 1] = a[(n - 2) * n + n - 1];
    }
    for (k, dk) in d.iter_mut().enumerate().take(n) {
        *dk = a[k * n + k];
    }
}

#[cfg(test)]
/// The factor Q (n × n, column-major) of [`tridiagonalize`] into `q`, from
/// the reflectors it left in `a` and `tau`.
pub(super) fn tridiagonal_factor(a: &[f64], tau: &[f64], n: usize, q: &mut [f64]) {
    q.fill(0.0);
    for i in 0..n {
        q[i * n + i] = 1.0;
    }
    for k in (0..n.saturating_sub(2)).rev() {
        let t = tau[k];
        if t == 0.0 {
            continue;
        }
        let v = &a[k * n + k + 1..(k + 1) * n];
        for c in k + 1..n {
            let col = &mut q[c * n + k + 1..(c + 1) * n];
            let g = t * col.iter().zip(v).map(|(x, y)| x * y).sum::<f64>();
            for (x, vi) in col.iter_mut().zip(v) {
                *x -= g * vi;
            }
        }
    }
}

#[cfg(test)]
/// `w` (rows × n, column-major) ← W Q for the factor Q of [`tridiagonalize`]:
/// O(rows n²), without forming Q.
pub(super) fn times_tridiagonal_factor(a: &[f64], tau: &[f64], n: usize, w: &mut [f64], rows: usize) {
    for k in 0..n.saturating_sub(2) {
        let t = tau[k];
        if t == 0.0 {
            continue;
        }
        let v = &a[k * n + k + 1..(k + 1) * n];
        for r in 0..rows {
            let g: f64 = v.iter().enumerate().map(|(j, vj)| w[r + (k + 1 + j) * rows] * vj).sum();
            let g = t * g;
            for (j, vj) in v.iter().enumerate() {
                w[r + (k + 1 + j) * rows] -= g * vj;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn spd(n: usize) -> DMatrix<f64> {
        let a = DMatrix::from_fn(n, n, |i, j| ((3 * i + 7 * j) % 11) as f64 / 11.0 - 0.4);
        &a * a.transpose() + DMatrix::identity(n, n)
    }

    #[test]
    fn kernels_agree_with_nalgebra() {
        let n = 7;
        let a = spd(n);
        let mut l = a.as_slice().to_vec();
        let mut rdiag = vec![0.0; n];
        assert!(cholesky_in_place(&mut l, n, &mut rdiag));
        let chol = a.clone().cholesky().unwrap().l();
        for i in 0..n {
            assert!((chol[(i, i)] * rdiag[i] - 1.0).abs() < 1e-15);
        }
        let mut linv = vec![0.0; n * n];
        lower_inverse(&l, &rdiag, n, &mut linv);
        let linv = DMatrix::from_column_slice(n, n, &linv);
        assert!((&linv - chol.try_inverse().unwrap()).amax() < 1e-13);
        let b = DMatrix::from_fn(n, 3, |i, j| (i + 2 * j) as f64);
        let mut xt = b.transpose().as_slice().to_vec();
        cholesky_solve_transposed::<1>(l.as_chunks().0, rdiag.as_chunks().0, n, xt.as_chunks_mut().0, 3);
        assert!((&a * DMatrix::from_column_slice(3, n, &xt).transpose() - &b).amax() < 1e-12);
        let y = DMatrix::from_fn(3, n, |i, j| (i * j) as f64 - 2.0);
        let mut out = vec![0.0; 3 * n];
        times_lower_transpose::<1>(
            y.as_slice().as_chunks().0,
            3,
            linv.as_slice().as_chunks().0,
            n,
            out.as_chunks_mut().0,
        );
        assert!((DMatrix::from_column_slice(3, n, &out) - &y * linv.transpose()).amax() < 1e-12);
        let mut p = vec![0.0; 3 * n];
        times::<1>(y.as_slice().as_chunks().0, 3, a.as_slice().as_chunks().0, n, n, p.as_chunks_mut().0);
        assert!((DMatrix::from_column_slice(3, n, &p) - &y * &a).amax() < 1e-12);
        let mut bad = (-a).as_slice().to_vec();
        assert!(!cholesky_in_place(&mut bad, n, &mut rdiag));
    }

    /// Lane `l` of each entry.
    fn lane<const L: usize>(x: &[[f64; L]], l: usize) -> Vec<u64> {
        x.iter().map(|v| v[l].to_bits()).collect()
    }

    #[test]
    fn each_lane_is_its_point_solved_alone_bit_for_bit() {
        // Four different matrices, the third not positive definite, a sparse
        // operand with zeros in some lanes only: every lane of the four-lane
        // kernels equals the one-lane kernels on that lane's point.
        let n = 6;
        let mats: Vec<DMatrix<f64>> = (0..4)
            .map(|l| {
                let a =
                    spd(n) * (1.0 + 0.3 * l as f64) + DMatrix::from_fn(n, n, |i, j| 0.01 * ((i * j + l) % 5) as f64);
                let a = (&a + a.transpose()) * 0.5;
                if l == 2 {
                    -a
                } else {
                    a
                }
            })
            .collect();
        let interleave = |f: &dyn Fn(usize) -> Vec<f64>| -> Vec<[f64; 4]> {
            let cols: Vec<Vec<f64>> = (0..4).map(f).collect();
            (0..cols[0].len()).map(|i| std::array::from_fn(|l| cols[l][i])).collect()
        };
        let sparse =
            |l: usize| (0..n * n).map(|i| if (i + l).is_multiple_of(3) { 0.0 } else { i as f64 - 7.5 }).collect();
        let run = |a: &mut Vec<[f64; 4]>, b: &mut Vec<[f64; 4]>| {
            let (mut r, mut ok, mut inv, mut out) =
                (vec![[0.0; 4]; n], [true; 4], vec![[0.0; 4]; n * n], vec![[0.0; 4]; n * n]);
            cholesky(a, n, &mut r, &mut ok);
            invert_lower(a, &r, n, &mut inv);
            cholesky_solve_transposed(a, &r, n, b, n);
            times(&inv, n, b, n, n, &mut out);
            symmetrize(&mut out, n);
            let mut c = vec![[0.0; 4]; n * n];
            times_lower_transpose(&out, n, &inv, n, &mut c);
            (ok, [inv, out, c])
        };
        let (mut a4, mut b4) = (interleave(&|l| mats[l].as_slice().to_vec()), interleave(&sparse));
        let (ok4, outs4) = run(&mut a4, &mut b4);
        assert_eq!(ok4, [true, true, false, true]);
        for l in 0..4 {
            // The same kernels with this lane's point in every lane.
            let (mut a1, mut b1) = (interleave(&|_| mats[l].as_slice().to_vec()), interleave(&|_| sparse(l)));
            let (ok1, outs1) = run(&mut a1, &mut b1);
            assert_eq!(ok1[0], ok4[l], "lane {l}");
            if ok4[l] {
                for (o4, o1) in outs4.iter().zip(&outs1) {
                    assert_eq!(lane(o4, l), lane(o1, 0), "lane {l}");
                }
            }
            // And one lane alone.
            let mut a = mats[l].as_slice().to_vec();
            let mut rd = vec![0.0; n];
            assert_eq!(cholesky_in_place(&mut a, n, &mut rd), ok4[l]);
            if ok4[l] {
                let mut inv = vec![0.0; n * n];
                lower_inverse(&a, &rd, n, &mut inv);
                assert_eq!(inv.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), lane(&outs4[0], l), "lane {l}");
            }
        }
    }

    /// The tridiagonal T (n × n) of `d`, `e`.
    fn tridiagonal(d: &[f64], e: &[f64]) -> DMatrix<f64> {
        let n = d.len();
        DMatrix::from_fn(n, n, |i, j| match (i, j) {
            _ if i == j => d[i],
            _ if i == j + 1 => e[i],
            _ if j == i + 1 => e[j],
            _ => 0.0,
        })
    }

    #[test]
    fn tridiagonalisation_is_an_orthogonal_similarity() {
        // Q orthogonal, Qᵀ A Q = T, and W Q without forming Q equal to W times it;
        // sizes 0..=15, with a zero column (no reflection) among them.
        for n in 0..=15 {
            let mut a = spd(n);
            if n > 4 {
                for i in 3..n {
                    a[(i, 1)] = 0.0;
                    a[(1, i)] = 0.0;
                }
            }
            let mut z = a.as_slice().to_vec();
            let (mut d, mut e, mut tau, mut p) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            tridiagonalize(&mut z, n, &mut d, &mut e, &mut tau, &mut p);
            let mut q = vec![0.0; n * n];
            tridiagonal_factor(&z, &tau, n, &mut q);
            let q = DMatrix::from_column_slice(n, n, &q);
            assert!((q.transpose() * &q - DMatrix::identity(n, n)).amax() < 1e-14, "n = {n}");
            let scale = a.amax();
            assert!((q.transpose() * &a * &q - tridiagonal(&d, &e)).amax() <= 1e-14 * scale * n as f64, "n = {n}");
            let w = DMatrix::from_fn(3, n, |i, j| (i as f64 - 1.0) * (j as f64).sin());
            let mut wq = w.as_slice().to_vec();
            times_tridiagonal_factor(&z, &tau, n, &mut wq, 3);
            assert!((DMatrix::from_column_slice(3, n, &wq) - &w * &q).amax() <= 1e-14 * n as f64, "n = {n}");
        }
    }
}
