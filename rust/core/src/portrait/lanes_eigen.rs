//! The eigen stage's kernels on L points at once, one point per SIMD lane:
//! Householder tridiagonalisation, its factor Q (formed, or applied to W) and
//! the implicit QL iteration, on lane-interleaved buffers (entry (i, j) of an
//! r-row column-major matrix at `i + j * r`, lane l of every entry = point l).
//!
//! Every lane's result is bit for bit that of the scalar kernel of the same
//! name (`kernels.rs`, `crate::linalg::ql_implicit`) on that lane's point,
//! whatever the other lanes hold: the same operations in the same order, and
//! each scalar branch (a reflection skipped, the QL deflation search, the
//! iteration limit, the underflow exit, `pythag`'s range test) a per-lane mask
//! that leaves a lane it excludes untouched. QL runs in lockstep: the chase of
//! a step covers the longest of the lanes' ranges, each lane rotating only
//! inside its own, so one rotation's square root and divisions serve L chains
//! whose latencies would otherwise add up.
//!
//! Every kernel is `#[inline(always)]` and its lane loops are branch-free, so
//! that a caller compiled under `#[target_feature(enable = "avx2")]` gets
//! packed AVX2 code and a portable one packed SSE2.

/// The start of std's float sum (−0.0, the additive identity): the lane sums
/// fold from it, in order, as `Iterator::sum` does, to match its sign of zero.
const SUM_START: f64 = -0.0;

/// Per lane `*old = new` where `mask` holds, as one store of the whole
/// vector: a plain store where every lane holds (the common case), else
/// merged by bits (a store per lane compiles to a branch per lane, and a
/// merged store to a masked store, which the next load of it waits for).
#[inline(always)]
fn select<const L: usize>(mask: &[bool; L], new: &[f64; L], old: &mut [f64; L]) {
    if mask.iter().fold(true, |a, &m| a & m) {
        *old = *new;
        return;
    }
    let was = *old;
    let mut out = [0.0; L];
    for l in 0..L {
        let m = 0u64.wrapping_sub(mask[l] as u64);
        let (w, n) = (was[l].to_bits(), new[l].to_bits());
        out[l] = f64::from_bits(w ^ ((w ^ n) & m));
    }
    *old = out;
}

/// Keeps the loop it is in one lane vector per iteration: the loop
/// vectoriser would otherwise widen such a loop across its iterations
/// (transposing lanes through shuffles) before the lanes are packed. With one
/// lane there is nothing to pack, and widening across iterations is what
/// vectorises the loop (each iteration's operations are its own either way).
#[inline(always)]
pub(super) fn one_lane_vector_per_iteration<const L: usize>() {
    if L > 1 {
        // SAFETY: an empty instruction sequence.
        unsafe { core::arch::asm!("", options(nomem, nostack, preserves_flags)) }
    }
}

/// Whether any lane of `mask` holds (without a branch per lane).
#[inline(always)]
fn any<const L: usize>(mask: &[bool; L]) -> bool {
    mask.iter().fold(false, |a, &m| a | m)
}

/// Householder tridiagonalisation of L symmetric n × n matrices `a` (both
/// triangles), lane by lane `kernels::tridiagonalize`: `d`, `e`,
/// `tau` and the reflectors left in `a` as it leaves them. `p` is scratch of
/// length n.
#[inline(always)]
pub fn tridiagonalize<const L: usize>(
    a: &mut [[f64; L]],
    n: usize,
    d: &mut [[f64; L]],
    e: &mut [[f64; L]],
    tau: &mut [[f64; L]],
    p: &mut [[f64; L]],
) {
    if n == 0 {
        return;
    }
    e[0] = [0.0; L];
    tau.fill([0.0; L]);
    for k in 0..n.saturating_sub(2) {
        let m = n - k - 1;
        let (head, trail) = a.split_at_mut((k + 1) * n);
        let x = &mut head[k * n + k + 1..(k + 1) * n];
        let alpha = x[0];
        let mut xnorm2 = [SUM_START; L];
        for xi in &x[1..] {
            one_lane_vector_per_iteration::<L>();
            for l in 0..L {
                xnorm2[l] += xi[l] * xi[l];
            }
        }
        // The lanes that reflect (a zero column below the subdiagonal is skipped).
        let mut on = [false; L];
        let (mut beta, mut t, mut scale) = ([0.0; L], [0.0; L], [0.0; L]);
        for l in 0..L {
            on[l] = xnorm2[l] != 0.0;
            beta[l] = -(alpha[l] * alpha[l] + xnorm2[l]).sqrt().copysign(alpha[l]);
            t[l] = (beta[l] - alpha[l]) / beta[l];
            scale[l] = 1.0 / (alpha[l] - beta[l]);
        }
        e[k + 1] = alpha;
        select(&on, &beta, &mut e[k + 1]);
        if !any(&on) {
            continue;
        }
        select(&on, &[1.0; L], &mut x[0]);
        for xi in &mut x[1..] {
            one_lane_vector_per_iteration::<L>();
            let mut scaled = *xi;
            for l in 0..L {
                scaled[l] *= scale[l];
            }
            select(&on, &scaled, xi);
        }
        select(&on, &t, &mut tau[k]);
        let v = &*x;
        // p = τ A₂₂ v, then w = p − (τ/2)(pᵀv) v (every lane: p is scratch).
        let p = &mut p[..m];
        p.fill([0.0; L]);
        for (j, vj) in v.iter().enumerate() {
            one_lane_vector_per_iteration::<L>();
            let mut s = [0.0; L];
            for l in 0..L {
                s[l] = t[l] * vj[l];
            }
            let col = &trail[j * n + k + 1..(j + 1) * n];
            for (pi, c) in p.iter_mut().zip(col) {
                one_lane_vector_per_iteration::<L>();
                let mut acc = *pi;
                for l in 0..L {
                    acc[l] += s[l] * c[l];
                }
                *pi = acc;
            }
        }
        let mut pv = [SUM_START; L];
        for (pi, vi) in p.iter().zip(v) {
            one_lane_vector_per_iteration::<L>();
            for l in 0..L {
                pv[l] += pi[l] * vi[l];
            }
        }
        let mut half = [0.0; L];
        for l in 0..L {
            half[l] = -0.5 * t[l] * pv[l];
        }
        for (pi, vi) in p.iter_mut().zip(v) {
            one_lane_vector_per_iteration::<L>();
            let mut w = *pi;
            for l in 0..L {
                w[l] += half[l] * vi[l];
            }
            *pi = w;
        }
        // A₂₂ −= v wᵀ + w vᵀ on the reflecting lanes.
        for j in 0..m {
            let (wj, vj) = (p[j], v[j]);
            let col = &mut trail[j * n + k + 1..(j + 1) * n];
            for ((c, vi), pi) in col.iter_mut().zip(v).zip(&*p) {
                one_lane_vector_per_iteration::<L>();
                let mut updated = *c;
                for l in 0..L {
                    updated[l] -= vi[l] * wj[l] + pi[l] * vj[l];
                }
                select(&on, &updated, c);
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

/// The factors Q (n × n) of [`tridiagonalize`] into `q`, lane by lane
/// `kernels::tridiagonal_factor`.
#[inline(always)]
pub fn tridiagonal_factor<const L: usize>(a: &[[f64; L]], tau: &[[f64; L]], n: usize, q: &mut [[f64; L]]) {
    q.fill([0.0; L]);
    for i in 0..n {
        q[i * n + i] = [1.0; L];
    }
    for k in (0..n.saturating_sub(2)).rev() {
        let t = tau[k];
        let on = t.map(|t| t != 0.0);
        if !any(&on) {
            continue;
        }
        let v = &a[k * n + k + 1..(k + 1) * n];
        for c in k + 1..n {
            let col = &mut q[c * n + k + 1..(c + 1) * n];
            let mut g = [SUM_START; L];
            for (x, vi) in col.iter().zip(v) {
                one_lane_vector_per_iteration::<L>();
                for l in 0..L {
                    g[l] += x[l] * vi[l];
                }
            }
            for l in 0..L {
                g[l] *= t[l];
            }
            for (x, vi) in col.iter_mut().zip(v) {
                one_lane_vector_per_iteration::<L>();
                let mut updated = *x;
                for l in 0..L {
                    updated[l] -= g[l] * vi[l];
                }
                select(&on, &updated, x);
            }
        }
    }
}

/// `w` (rows × n per lane) ← W Q for the factors Q of [`tridiagonalize`],
/// lane by lane `kernels::times_tridiagonal_factor`.
#[inline(always)]
pub fn times_tridiagonal_factor<const L: usize>(
    a: &[[f64; L]],
    tau: &[[f64; L]],
    n: usize,
    w: &mut [[f64; L]],
    rows: usize,
) {
    for k in 0..n.saturating_sub(2) {
        let t = tau[k];
        let on = t.map(|t| t != 0.0);
        if !any(&on) {
            continue;
        }
        let v = &a[k * n + k + 1..(k + 1) * n];
        for r in 0..rows {
            let mut g = [SUM_START; L];
            for (j, vj) in v.iter().enumerate() {
                one_lane_vector_per_iteration::<L>();
                let wj = w[r + (k + 1 + j) * rows];
                for l in 0..L {
                    g[l] += wj[l] * vj[l];
                }
            }
            for l in 0..L {
                g[l] *= t[l];
            }
            for (j, vj) in v.iter().enumerate() {
                one_lane_vector_per_iteration::<L>();
                let x = &mut w[r + (k + 1 + j) * rows];
                let mut updated = *x;
                for l in 0..L {
                    updated[l] -= g[l] * vj[l];
                }
                select(&on, &updated, x);
            }
        }
    }
}

/// Lane by lane `linalg`'s `pythag`: √(a² + b²), `hypot` on the lanes of
/// `live` where the squares could overflow or underflow (the others' results
/// are discarded by the caller and do not ask for it).
#[inline(always)]
fn pythag<const L: usize>(a: &[f64; L], b: &[f64; L], live: &[bool; L]) -> [f64; L] {
    let mut r = [0.0; L];
    let mut wide = false;
    for l in 0..L {
        let big = a[l].abs().max(b[l].abs());
        wide |= live[l] & !((big > 1e-150) & (big < 1e150));
        r[l] = (a[l] * a[l] + b[l] * b[l]).sqrt();
    }
    if wide {
        hypot_where_wide(a, b, live, &mut r);
    }
    r
}

/// `r = hypot(a, b)` on the lanes of `live` outside `pythag`'s range: rare,
/// and out of line so that the common path stays straight.
#[cold]
#[inline(never)]
fn hypot_where_wide<const L: usize>(a: &[f64; L], b: &[f64; L], live: &[bool; L], r: &mut [f64; L]) {
    for l in 0..L {
        let big = a[l].abs().max(b[l].abs());
        if live[l] && !(big > 1e-150 && big < 1e150) {
            r[l] = a[l].hypot(b[l]);
        }
    }
}

/// Implicit QL with shifts on L tridiagonals, lane by lane
/// `crate::linalg::ql_implicit`: `d` the diagonal and `e[i]` = T[i, i−1]
/// (`e[0]` unused), `v` (rows × n per lane) Q or W Q on entry, its rotation
/// into eigenvectors on return, eigenvalues in `d` (unsorted). Per lane true
/// if it converged (no eigenvalue needed more than 30 sweeps); a lane that did
/// not is left where the scalar iteration gives up.
#[inline(always)]
pub fn ql_implicit<const L: usize>(
    v: &mut [[f64; L]],
    rows: usize,
    d: &mut [[f64; L]],
    e: &mut [[f64; L]],
    n: usize,
) -> [bool; L] {
    const MAX_SWEEPS: usize = 30;
    for i in 1..n {
        e[i - 1] = e[i];
    }
    if n > 0 {
        e[n - 1] = [0.0; L];
    }
    let mut converged = [true; L];
    for l in 0..n {
        let mut iter = [0usize; L];
        loop {
            // Each lane's m: its first negligible e[m] from l on (n − 1: none).
            let mut m = [l; L];
            let mut searching = converged;
            for j in l..n.saturating_sub(1) {
                if !any(&searching) {
                    break;
                }
                for lane in 0..L {
                    let dd = d[j][lane].abs() + d[j + 1][lane].abs();
                    let split = e[j][lane].abs() <= f64::EPSILON * dd;
                    searching[lane] &= !split;
                    m[lane] = if searching[lane] { j + 1 } else { m[lane] };
                }
            }
            // The lanes that sweep: not yet split at l, within the limit.
            let mut on = [false; L];
            for lane in 0..L {
                if m[lane] != l {
                    iter[lane] += 1;
                    if iter[lane] > MAX_SWEEPS {
                        converged[lane] = false;
                    } else {
                        on[lane] = true;
                    }
                }
            }
            if !any(&on) {
                break;
            }
            let (mut g, mut dm) = ([0.0; L], [0.0; L]);
            for lane in 0..L {
                dm[lane] = d[m[lane]][lane];
            }
            for lane in 0..L {
                g[lane] = (d[l + 1][lane] - d[l][lane]) / (2.0 * e[l][lane]);
            }
            let r = pythag(&g, &[1.0; L], &on);
            for lane in 0..L {
                g[lane] = dm[lane] - d[l][lane] + e[l][lane] / (g[lane] + r[lane].copysign(g[lane]));
            }
            let (mut s, mut c, mut p) = ([1.0; L], [1.0; L], [0.0; L]);
            let top = (0..L).filter(|&lane| on[lane]).map(|lane| m[lane]).max().unwrap_or(l);
            for i in (l..top).rev() {
                // `live`: the lanes inside their chase at i.
                let mut live = [false; L];
                let (mut f, mut b) = ([0.0; L], [0.0; L]);
                for lane in 0..L {
                    live[lane] = on[lane] & (i < m[lane]);
                    f[lane] = s[lane] * e[i][lane];
                    b[lane] = c[lane] * e[i][lane];
                }
                let r = pythag(&f, &g, &live);
                select(&live, &r, &mut e[i + 1]);
                let mut under = [false; L];
                for lane in 0..L {
                    under[lane] = live[lane] & (r[lane] == 0.0);
                }
                if any(&under) {
                    for lane in 0..L {
                        if under[lane] {
                            d[i + 1][lane] -= p[lane];
                            e[m[lane]][lane] = 0.0;
                            on[lane] = false;
                            live[lane] = false;
                        }
                    }
                }
                let (mut s1, mut c1, mut g1, mut r1, mut p1, mut d1) =
                    ([0.0; L], [0.0; L], [0.0; L], [0.0; L], [0.0; L], [0.0; L]);
                for lane in 0..L {
                    s1[lane] = f[lane] / r[lane];
                    c1[lane] = g[lane] / r[lane];
                    g1[lane] = d[i + 1][lane] - p[lane];
                    r1[lane] = (d[i][lane] - g1[lane]) * s1[lane] + 2.0 * c1[lane] * b[lane];
                    p1[lane] = s1[lane] * r1[lane];
                    d1[lane] = g1[lane] + p1[lane];
                    g1[lane] = c1[lane] * r1[lane] - b[lane];
                }
                select(&live, &s1, &mut s);
                select(&live, &c1, &mut c);
                select(&live, &p1, &mut p);
                select(&live, &g1, &mut g);
                select(&live, &d1, &mut d[i + 1]);
                let (head, tail) = v.split_at_mut((i + 1) * rows);
                for (vi, vi1) in head[i * rows..].iter_mut().zip(&mut tail[..rows]) {
                    one_lane_vector_per_iteration::<L>();
                    let (mut lo, mut hi) = ([0.0; L], [0.0; L]);
                    for lane in 0..L {
                        let f = vi1[lane];
                        hi[lane] = s[lane] * vi[lane] + c[lane] * f;
                        lo[lane] = c[lane] * vi[lane] - s[lane] * f;
                    }
                    select(&live, &hi, vi1);
                    select(&live, &lo, vi);
                }
            }
            // The lanes that finished their chase (not by underflow).
            for lane in 0..L {
                if on[lane] {
                    d[l][lane] -= p[lane];
                    e[l][lane] = g[lane];
                    e[m[lane]][lane] = 0.0;
                }
            }
        }
    }
    converged
}

#[cfg(test)]
mod tests;
