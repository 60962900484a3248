//! Mode shapes over the raw coordinates from a dense point's standard-form
//! eigenvectors, for the MAC tracker.

use super::layout::{Expansion, Place};

/// The raw shapes (n_raw × n, column-major) into `shapes`: φ = L⁻ᵀ y on the
/// elastic coordinates (`linv` = L⁻¹ and `y` n × n; `scratch` holds L⁻ᵀ and
/// φ), the mechanisms following as −(A⁻¹B φ) (rows of `wy`, d × n), expanded
/// per element through `expansions`.
#[allow(clippy::too_many_arguments)]
pub(super) fn raw_shapes<'a>(
    n: usize,
    d: usize,
    n_raw: usize,
    linv: &[f64],
    y: &[f64],
    wy: &[f64],
    expansions: impl Iterator<Item = (Place, &'a Expansion)>,
    scratch: &mut Vec<f64>,
    shapes: &mut Vec<f64>,
) {
    scratch.resize(2 * n * n, 0.0);
    let (lt, phi) = scratch.split_at_mut(n * n);
    upper_times(linv, y, n, lt, phi);
    shapes.resize(n_raw * n, 0.0);
    for (p, t) in expansions {
        for mode in 0..n {
            let mech = &wy[p.om + mode * d..p.om + p.nm + mode * d];
            let el = &phi[p.oe + mode * n..p.oe + p.ne + mode * n];
            let out = p.raw + mode * n_raw;
            t.apply(p.nm, mech, el, &mut shapes[out..out + p.n_raw]);
        }
    }
}

/// φ = L⁻ᵀ y (n × n, column-major) from the lower triangular `linv` = L⁻¹
/// as rank-one updates: φ_j += y_kj (row k of L⁻¹)ᵀ for k = 0, 1, …, the
/// rows copied once into the columns of `lt` = L⁻ᵀ, so that every update is
/// a contiguous axpy over the rows i ≤ k (a dot product of row i of L⁻ᵀ with
/// y_j chains every term through one add). Each φ_ij still sums its terms in ascending k from −0
/// (as `Iterator::sum` folds), so the values are those of the dot products.
fn upper_times(linv: &[f64], y: &[f64], n: usize, lt: &mut [f64], phi: &mut [f64]) {
    for k in 0..n {
        for i in 0..=k {
            lt[i + k * n] = linv[k + i * n];
        }
    }
    phi.fill(-0.0);
    for k in 0..n {
        // Every column between two updates of the same entries (no store-to-load chain).
        let l = &lt[k * n..=k + k * n];
        for (phi_j, y_j) in phi.chunks_exact_mut(n).zip(y.chunks_exact(n)) {
            let s = y_j[k];
            for (p, l) in phi_j[..=k].iter_mut().zip(l) {
                *p += l * s;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// T x as a dense row's sums (mechanisms, x = −`neg_mech`, then elastic
    /// coordinates, each in column order from +0), less the zero terms.
    fn dense_apply(t: &DMatrix<f64>, nm: usize, neg_mech: &[f64], el: &[f64]) -> Vec<f64> {
        let x: Vec<f64> = neg_mech.iter().map(|v| -v).chain(el.iter().copied()).collect();
        let sum = |r: usize, cols: std::ops::Range<usize>| {
            cols.filter(|&c| t[(r, c)] != 0.0).fold(0.0, |s, c| s + t[(r, c)] * x[c])
        };
        (0..t.nrows()).map(|r| sum(r, 0..nm) + sum(r, nm..t.ncols())).collect()
    }

    #[test]
    fn an_expansion_applies_as_the_dense_rows() {
        // A permutation with a mechanism column, a dense row, an empty row, a
        // row of mechanism and elastic terms, and a −0 term; and random ones.
        let mut t = DMatrix::zeros(6, 4);
        (t[(0, 2)], t[(1, 0)], t[(2, 1)], t[(2, 2)], t[(2, 3)]) = (1.0, -1.0, 0.3, -0.7, 2.5);
        (t[(4, 0)], t[(4, 3)], t[(5, 1)]) = (0.5, 1e-3, 1.0);
        let (neg_mech, el) = ([0.25, -3.0], [-0.0, 7.0]);
        let mut cases = vec![(t, 2, neg_mech.to_vec(), el.to_vec())];
        let mut seed = 7u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for (rows, nm, ne) in [(9, 0, 5), (7, 3, 4), (12, 1, 9)] {
            let t = DMatrix::from_fn(rows, nm + ne, |_, _| next()).map(|v| if v.abs() < 0.3 { 0.0 } else { v });
            let (m, e) = ((0..nm).map(|_| next()).collect(), (0..ne).map(|_| next()).collect());
            cases.push((t, nm, m, e));
        }
        for (t, nm, neg_mech, el) in cases {
            let mut out = vec![f64::NAN; t.nrows()];
            Expansion::of(&t).apply(nm, &neg_mech, &el, &mut out);
            let want = dense_apply(&t, nm, &neg_mech, &el);
            assert_eq!(
                out.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                want.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
        }
    }

    #[test]
    fn upper_times_equals_the_dot_products_to_the_bit() {
        // A lower triangular L⁻¹ and a y with entries of both signs over five
        // decades, a zero and a −0 (φ's last row a single term: −0 · l stays −0).
        let n = 7;
        let val = |i: usize, j: usize, s: f64| {
            ((i * 31 + j * 17) as f64 * s).sin() * 10f64.powi(((i + 2 * j) % 5) as i32 - 2)
        };
        let linv: Vec<f64> = (0..n * n).map(|e| if e % n >= e / n { val(e % n, e / n, 0.7) } else { 0.0 }).collect();
        let mut y: Vec<f64> = (0..n * n).map(|e| val(e % n, e / n, 1.3)).collect();
        y[3 + 2 * n] = 0.0;
        y[n - 1 + 4 * n] = -0.0;
        let (mut lt, mut phi) = (vec![0.0; n * n], vec![0.0; n * n]);
        upper_times(&linv, &y, n, &mut lt, &mut phi);
        for j in 0..n {
            for i in 0..n {
                let dot: f64 = (i..n).map(|k| linv[k + i * n] * y[k + j * n]).sum();
                assert_eq!(phi[i + j * n].to_bits(), dot.to_bits(), "φ[{i}, {j}]");
            }
        }
    }
}
