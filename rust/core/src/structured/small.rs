//! Allocation-free kernels on small dense symmetric matrices (d × d, d the size
//! of the extended rigid set), stored column-major in slices: the per-root work
//! of the secular iteration, which runs hundreds of times per solution.

const EPS: f64 = f64::EPSILON;
/// Bunch–Kaufman's pivot threshold α = (1 + √17)/8, which bounds the growth of
/// the factors.
const BK_ALPHA: f64 = 0.6403882032022076;

/// Cyclic Jacobi on the symmetric column-major `a` (d × d), accumulating the
/// rotations into `v`; false when 30 sweeps do not diagonalise it (or on NaN).
/// Converged when Σ_{p<q} a_pq² ≤ 1e-4 ε² Σ a_pp². A rotation is skipped when
/// a_pq² ≤ 1e-4 ε² (a_pp² + a_qq²) / d² (then all skipped means converged).
pub fn jacobi(a: &mut [f64], v: &mut [f64], d: usize) -> bool {
    let tol = 1e-4 * EPS * EPS;
    let skip = tol / (d * d) as f64;
    for _ in 0..30 {
        let (mut off, mut diag) = (0.0, 0.0);
        for c in 0..d {
            for r in 0..c {
                off += a[r + c * d] * a[r + c * d];
            }
            diag += a[c + c * d] * a[c + c * d];
        }
        if !(off.is_finite() && diag.is_finite()) {
            return false;
        }
        if off <= tol * diag {
            return true;
        }
        for p in 0..d {
            for q in p + 1..d {
                let apq = a[p + q * d];
                let (app, aqq) = (a[p + p * d], a[q + q * d]);
                if apq == 0.0 || apq * apq <= skip * (app * app + aqq * aqq) {
                    continue;
                }
                let theta = (aqq - app) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..d {
                    let (x, y) = (a[k + p * d], a[k + q * d]);
                    a[k + p * d] = c * x - s * y;
                    a[k + q * d] = s * x + c * y;
                }
                for k in 0..d {
                    let (x, y) = (a[p + k * d], a[q + k * d]);
                    a[p + k * d] = c * x - s * y;
                    a[q + k * d] = s * x + c * y;
                }
                for k in 0..d {
                    let (x, y) = (v[k + p * d], v[k + q * d]);
                    v[k + p * d] = c * x - s * y;
                    v[k + q * d] = s * x + c * y;
                }
                // The rotation annihilates a_pq; its rounding would stall the test.
                a[p + q * d] = 0.0;
                a[q + p * d] = 0.0;
            }
        }
    }
    false
}

/// One pivot of a Bunch–Kaufman factorisation: at step `k` rows and columns
/// `swapped` (k, or k + 1 for a 2 × 2 pivot) and `with` were interchanged.
#[derive(Debug, Clone, Copy)]
pub struct Pivot {
    k: usize,
    swapped: usize,
    with: usize,
    two: bool,
}

/// Factor the symmetric column-major `a` (n × n, both triangles stored) in
/// place as P A Pᵀ = L D Lᵀ by Bunch–Kaufman (1 × 1 and 2 × 2 pivots, stable for
/// indefinite and singular matrices; each interchange also reaches the columns
/// of L already formed, so P is one permutation). L's multipliers overwrite the strict lower
/// triangle, D the diagonal (and the subdiagonal of a 2 × 2 pivot); `piv` receives
/// the pivots. Returns the number of nonpositive eigenvalues of `a` (Sylvester's
/// law of inertia on D; a zero pivot counts as nonpositive) and whether D is
/// nonsingular, so that [`ldl_solve`] may use the factors.
#[inline(always)]
pub fn ldl(a: &mut [f64], n: usize, piv: &mut Vec<Pivot>) -> (usize, bool) {
    factor::<true>(a, n, piv)
}

/// [`ldl`], with the factors (L, the pivots) formed when `FACTORS`; without,
/// only the Schur complements the count needs, their multipliers by one
/// reciprocal per pivot (a count is a third of the isolating step's time).
#[inline(always)]
fn factor<const FACTORS: bool>(a: &mut [f64], n: usize, piv: &mut Vec<Pivot>) -> (usize, bool) {
    let (mut count, mut regular) = (0, true);
    piv.clear();
    let mut k = 0;
    while k < n {
        let akk = a[k + k * n].abs();
        let (mut r, mut lambda) = (k, 0.0);
        for i in k + 1..n {
            if a[i + k * n].abs() > lambda {
                lambda = a[i + k * n].abs();
                r = i;
            }
        }
        let (two, swapped, with) = if lambda == 0.0 || akk >= BK_ALPHA * lambda {
            (false, k, k)
        } else {
            let sigma = (k..n).filter(|&i| i != r).map(|i| a[i + r * n].abs()).fold(0.0, f64::max);
            if akk * sigma >= BK_ALPHA * lambda * lambda {
                (false, k, k)
            } else if a[r + r * n].abs() >= BK_ALPHA * sigma {
                (false, k, r)
            } else {
                (true, k + 1, r)
            }
        };
        swap_sym(a, n, swapped, with);
        if FACTORS {
            piv.push(Pivot { k, swapped, with, two });
        }
        if two {
            let (e11, e21, e22) = (a[k + k * n], a[k + 1 + k * n], a[k + 1 + (k + 1) * n]);
            // The pivot test gives |e11 e22| < α² e21² with α² < 1/2, so
            // det < −e21²/2: one negative and one positive eigenvalue, E regular.
            let det = e11 * e22 - e21 * e21;
            count += 1;
            let rdet = 1.0 / det;
            // A ← A − [a_ik a_i,k+1] E⁻¹ [a_kj; a_k+1,j] over i, j ≥ k + 2.
            for j in k + 2..n {
                let (left, right) = a.split_at_mut(j * n);
                let (ck, ck1) = (&left[k * n..(k + 1) * n], &left[(k + 1) * n..(k + 2) * n]);
                let cj = &mut right[..n];
                let (y1, y2) = if FACTORS {
                    ((e22 * cj[k] - e21 * cj[k + 1]) / det, (e11 * cj[k + 1] - e21 * cj[k]) / det)
                } else {
                    ((e22 * cj[k] - e21 * cj[k + 1]) * rdet, (e11 * cj[k + 1] - e21 * cj[k]) * rdet)
                };
                for ((x, &p), &q) in cj[k + 2..].iter_mut().zip(&ck[k + 2..]).zip(&ck1[k + 2..]) {
                    *x -= p * y1 + q * y2;
                }
            }
            // L's rows j ≥ k + 2: [a_jk a_j,k+1] E⁻¹, from the (untouched) upper entries.
            for j in (k + 2..n).filter(|_| FACTORS) {
                let (x1, x2) = (a[k + j * n], a[k + 1 + j * n]);
                a[j + k * n] = (e22 * x1 - e21 * x2) / det;
                a[j + (k + 1) * n] = (e11 * x2 - e21 * x1) / det;
            }
            k += 2;
        } else {
            let p = a[k + k * n];
            count += usize::from(p <= 0.0);
            if p == 0.0 {
                regular = false;
            } else {
                let rp = 1.0 / p;
                for j in k + 1..n {
                    let (left, right) = a.split_at_mut(j * n);
                    let ck = &left[k * n..(k + 1) * n];
                    let cj = &mut right[..n];
                    let f = if FACTORS { cj[k] / p } else { cj[k] * rp };
                    cj[k + 1..].iter_mut().zip(&ck[k + 1..]).for_each(|(x, &y)| *x -= y * f);
                }
                for j in (k + 1..n).filter(|_| FACTORS) {
                    a[j + k * n] = a[k + j * n] / p;
                }
            }
            k += 1;
        }
    }
    (count, regular)
}

/// [`nonpositive_count`] of t − σI (t symmetric, D × D, column-major) where no
/// pivot needs an interchange: Bunch–Kaufman's operations when every pivot
/// passes its first test (|a_kk| ≥ α max_{i>k} |a_ik|), the same ones in the
/// same order, on a fixed-size copy so that they unroll; None at the first pivot
/// that fails it (the caller then pivots). Kept out of line: the pivoting
/// count inlined into the root step made that step 3–5 % slower.
#[inline(never)]
pub fn count_unpivoted<const D: usize>(t: &[f64], sigma: f64) -> Option<usize> {
    // a[c][r]: column c, row r.
    let mut a = [[0.0; D]; D];
    for (c, col) in a.iter_mut().enumerate() {
        col.copy_from_slice(&t[c * D..(c + 1) * D]);
        col[c] -= sigma;
    }
    let mut count = 0;
    for k in 0..D {
        let lambda = a[k][k + 1..].iter().fold(0.0, |m: f64, x| m.max(x.abs()));
        let p = a[k][k];
        if !(lambda == 0.0 || p.abs() >= BK_ALPHA * lambda) {
            return None;
        }
        count += usize::from(p <= 0.0);
        if p == 0.0 {
            // Then the column below is zero too: nothing to eliminate.
            continue;
        }
        let rp = 1.0 / p;
        for j in k + 1..D {
            let (left, right) = a.split_at_mut(j);
            let (ck, cj) = (&left[k], &mut right[0]);
            let f = cj[k] * rp;
            cj[k + 1..].iter_mut().zip(&ck[k + 1..]).for_each(|(x, &y)| *x -= y * f);
        }
    }
    Some(count)
}

/// Number of nonpositive eigenvalues of the symmetric column-major `a` (n × n,
/// both triangles; overwritten by its Schur complements), by [`ldl`]'s pivoting.
#[inline(always)]
pub fn nonpositive_count(a: &mut [f64], n: usize, piv: &mut Vec<Pivot>) -> usize {
    factor::<false>(a, n, piv).0
}

/// Solve A x = b in place from the factors of a regular [`ldl`] (`a`, `piv`):
/// P b, then L, D and Lᵀ, then Pᵀ (the interchanges reached the columns of L
/// formed before them, so P applies as a whole, not interleaved as in LAPACK's
/// dsytrs). False when the solution is not finite.
#[inline(always)]
pub fn ldl_solve(a: &[f64], n: usize, piv: &[Pivot], b: &mut [f64]) -> bool {
    piv.iter().for_each(|p| b.swap(p.swapped, p.with));
    for p in piv {
        let k = p.k;
        let w = if p.two { 2 } else { 1 };
        for c in k..k + w {
            let x = b[c];
            b[k + w..].iter_mut().zip(&a[c * n + k + w..(c + 1) * n]).for_each(|(y, &l)| *y -= l * x);
        }
        if p.two {
            let (e11, e21, e22) = (a[k + k * n], a[k + 1 + k * n], a[k + 1 + (k + 1) * n]);
            let det = e11 * e22 - e21 * e21;
            let (x1, x2) = (b[k], b[k + 1]);
            b[k] = (e22 * x1 - e21 * x2) / det;
            b[k + 1] = (e11 * x2 - e21 * x1) / det;
        } else {
            b[k] /= a[k + k * n];
        }
    }
    for p in piv.iter().rev() {
        let (k, w) = (p.k, if p.two { 2 } else { 1 });
        for c in k..k + w {
            let (head, tail) = b.split_at_mut(k + w);
            head[c] -= tail.iter().zip(&a[c * n + k + w..(c + 1) * n]).map(|(y, &l)| y * l).sum::<f64>();
        }
    }
    piv.iter().rev().for_each(|p| b.swap(p.swapped, p.with));
    b.iter().all(|x| x.is_finite())
}

/// Swap index i and j of the symmetric column-major `a` (rows and columns).
#[inline(always)]
fn swap_sym(a: &mut [f64], n: usize, i: usize, j: usize) {
    if i == j {
        return;
    }
    for c in 0..n {
        a.swap(i + c * n, j + c * n);
    }
    for r in 0..n {
        a.swap(r + i * n, r + j * n);
    }
}

/// Zero of the model τ(y) = α + β/(p − y) matching τ and τ' at x, with p the
/// pole the branch runs to on the side of the root; Newton where there is none.
pub fn rational_step(x: f64, t: f64, slope: f64, pole: Option<f64>, right: bool) -> f64 {
    if let Some(p) = pole {
        let beta = slope * (p - x) * (p - x);
        let alpha = t - slope * (p - x);
        if alpha != 0.0 && (alpha < 0.0) == right {
            return p + beta / alpha;
        }
    }
    x - t / slope
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A symmetric n × n matrix with eigenvalues `vals` in a rotated basis.
    fn with_eigenvalues(vals: &[f64]) -> Vec<f64> {
        let n = vals.len();
        let q = nalgebra::DMatrix::from_fn(n, n, |r, c| {
            ((r * 7 + c * 3) as f64 * 0.37).sin() + if r == c { 2.0 } else { 0.0 }
        });
        let q = q.qr().q();
        let a = &q * nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(vals)) * q.transpose();
        a.as_slice().to_vec()
    }

    #[test]
    fn inertia_count_matches_the_spectrum_including_zero_and_indefinite_cases() {
        for vals in [
            vec![1.0, 2.0, 3.0],
            vec![-1.0, 2.0, -3.0, 4.0, 0.5, -0.25],
            vec![-5.0, -1e-9, 1e-9, 7.0, 3.0],
            vec![0.0, 1.0, -1.0],
        ] {
            let n = vals.len();
            let expect = vals.iter().filter(|&&v| v <= 0.0).count();
            let mut a = with_eigenvalues(&vals);
            assert_eq!(nonpositive_count(&mut a, n, &mut Vec::new()), expect, "{vals:?}");
        }
        assert_eq!(BK_ALPHA, (1.0 + 17f64.sqrt()) / 8.0);
        // A zero diagonal forces the 2 × 2 pivot: [[0, 1], [1, 0]] has ±1.
        let mut a = vec![0.0, 1.0, 1.0, 0.0];
        assert_eq!(nonpositive_count(&mut a, 2, &mut Vec::new()), 1);
    }

    #[test]
    fn unpivoted_count_is_bunch_kaufmans_where_it_applies() {
        // Shifted across the spectrum, d = 3 and 6: where no pivot needs an
        // interchange the count is Bunch–Kaufman's exactly (same operations),
        // which matches the spectrum; a zero leading diagonal needs one.
        fn check<const D: usize>(vals: &[f64]) -> usize {
            let t = with_eigenvalues(vals);
            let mut applied = 0;
            for sigma in [-10.0, -2.5, -1e-3, 0.0, 0.7, 2.2, 3.9, 10.0] {
                let expect = vals.iter().filter(|&&v| v <= sigma).count();
                let mut m = t.clone();
                (0..D).for_each(|c| m[c * D + c] -= sigma);
                assert_eq!(nonpositive_count(&mut m, D, &mut Vec::new()), expect, "{vals:?} at {sigma}");
                if let Some(c) = count_unpivoted::<D>(&t, sigma) {
                    assert_eq!(c, expect, "{vals:?} at {sigma}");
                    applied += 1;
                }
            }
            applied
        }
        assert!(check::<3>(&[-1.0, 2.0, 3.0]) > 0);
        assert!(check::<6>(&[-1.0, 2.0, -3.0, 4.0, 0.5, -0.25]) > 0);
        assert_eq!(count_unpivoted::<2>(&[0.0, 1.0, 1.0, 0.0], 0.0), None);
        assert_eq!(count_unpivoted::<2>(&[2.0, 1.0, 1.0, -3.0], 0.0), Some(1));
    }

    #[test]
    fn jacobi_diagonalises() {
        let vals = [-2.0, 0.5, 3.0, 9.0];
        let a0 = with_eigenvalues(&vals);
        let (mut a, mut v) = (a0.clone(), vec![0.0; 16]);
        (0..4).for_each(|i| v[i * 5] = 1.0);
        assert!(jacobi(&mut a, &mut v, 4));
        let mut got: Vec<f64> = (0..4).map(|i| a[i * 5]).collect();
        got.sort_by(f64::total_cmp);
        for (g, e) in got.iter().zip(vals) {
            assert!((g - e).abs() < 1e-13 * 9.0);
        }
        // V diagonalises the original: (VᵀA₀V)_ii = a_ii.
        let (a0m, vm) =
            (nalgebra::DMatrix::from_column_slice(4, 4, &a0), nalgebra::DMatrix::from_column_slice(4, 4, &v));
        let out = vm.transpose() * a0m * &vm;
        assert!((0..4).all(|i| (out[(i, i)] - a[i * 5]).abs() < 1e-12));
    }

    #[test]
    fn ldl_solve_inverts_with_one_and_two_by_two_pivots() {
        // Indefinite spectra (2 × 2 pivots), a zero diagonal (forced 2 × 2) and
        // a definite one (1 × 1 only, with interchanges).
        let zero_diag = vec![0.0, 1.0, 2.0, 1.0, 0.0, 3.0, 2.0, 3.0, 0.0];
        for a0 in [
            with_eigenvalues(&[-2.0, 0.5, 3.0, 9.0]),
            with_eigenvalues(&[-1.0, 2.0, -3.0, 4.0, 0.5, -0.25]),
            with_eigenvalues(&[1.0, 2.0, 3.0, 4.0, 5.0]),
            zero_diag,
        ] {
            let n = (a0.len() as f64).sqrt() as usize;
            let (mut f, mut piv) = (a0.clone(), Vec::new());
            let (_, regular) = ldl(&mut f, n, &mut piv);
            assert!(regular);
            let mut b: Vec<f64> = (0..n).map(|r| (r + 1) as f64).collect();
            assert!(ldl_solve(&f, n, &piv, &mut b));
            for r in 0..n {
                let y: f64 = (0..n).map(|c| a0[r + c * n] * b[c]).sum();
                assert!((y - (r + 1) as f64).abs() < 1e-12, "{a0:?}: row {r}");
            }
        }
        // Symmetric matrices with no structure, n = 2..7: interchanges at later
        // steps, after columns of L exist, of both pivot sizes.
        for seed in 0..60u32 {
            let n = 2 + (seed % 6) as usize;
            let x = |i: usize| ((i as f64 + 1.0) * (seed as f64 * 0.7 + 1.3)).sin() * 3.0;
            let a0: Vec<f64> = (0..n * n).map(|e| x((e % n).min(e / n) * n + (e % n).max(e / n))).collect();
            let (mut f, mut piv) = (a0.clone(), Vec::new());
            let (count, regular) = ldl(&mut f, n, &mut piv);
            let (vals, _) = crate::linalg::sym_eigen(&nalgebra::DMatrix::from_column_slice(n, n, &a0), "test").unwrap();
            assert_eq!(count, vals.iter().filter(|&&v| v <= 0.0).count(), "seed {seed}");
            assert!(regular);
            let mut b: Vec<f64> = (0..n).map(|r| (r + 1) as f64).collect();
            assert!(ldl_solve(&f, n, &piv, &mut b));
            let cond = vals.iter().map(|v| v.abs()).fold(0.0, f64::max)
                / vals.iter().map(|v| v.abs()).fold(f64::INFINITY, f64::min);
            for r in 0..n {
                let y: f64 = (0..n).map(|c| a0[r + c * n] * b[c]).sum();
                assert!((y - (r + 1) as f64).abs() < 1e-13 * cond * n as f64, "seed {seed}: row {r}");
            }
        }
        // A singular matrix is reported.
        let (mut f, mut piv) = (vec![1.0, 1.0, 1.0, 1.0], Vec::new());
        assert!(!ldl(&mut f, 2, &mut piv).1);
    }
}
