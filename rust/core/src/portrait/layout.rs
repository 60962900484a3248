//! The coordinate layout of the dense route's condensed elements: where each
//! sits in the partitioned blocks (and its blocks scattered there) and how its
//! condensed coordinates expand to its raw ones.

use nalgebra::{DMatrix, Matrix6};

/// Where an element's condensed coordinates sit: mechanism offset in r' and
/// count, elastic offset and count, raw offset and count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Place {
    pub(super) om: usize,
    pub(super) nm: usize,
    pub(super) oe: usize,
    pub(super) ne: usize,
    pub(super) raw: usize,
    pub(super) n_raw: usize,
}

/// An element's raw-coordinate expansion T (raw × condensed, mostly a
/// permutation) as its nonzero entries (raw row, condensed column, value) in
/// row-major order: a shape's raw rows from its condensed coordinates at the
/// cost of the nonzeros.
#[derive(Debug, Clone, Default)]
pub(super) struct Expansion(Vec<(usize, usize, f64)>);

impl Expansion {
    pub(super) fn of(t: &DMatrix<f64>) -> Self {
        let entries = (0..t.nrows()).flat_map(|r| (0..t.ncols()).map(move |c| (r, c, t[(r, c)])));
        Expansion(entries.filter(|e| e.2 != 0.0).collect())
    }

    /// `out[r]` = Σ_c T[r, c] x_c over the element's `nm` mechanisms (x =
    /// −`neg_mech`) plus the same over its elastic coordinates (x = `el`),
    /// each sum in column order (a dense row's sums less its zero terms).
    pub(super) fn apply(&self, nm: usize, neg_mech: &[f64], el: &[f64], out: &mut [f64]) {
        // One pass over the nonzeros, a row's sums stored when the next row
        // begins (rows without nonzeros stay 0). Each term goes to both sums,
        // +0 to the other: a sum that starts at +0 is never −0, and adding +0
        // leaves anything else unchanged, so the sums are the same without a
        // branch per term.
        out.fill(0.0);
        let (mut row, mut mech, mut elastic) = (0, 0.0, 0.0);
        for &(r, c, v) in &self.0 {
            if r != row {
                out[row] = mech + elastic;
                (row, mech, elastic) = (r, 0.0, 0.0);
            }
            let is_mech = c < nm;
            let t = v * if is_mech { -neg_mech[c] } else { el[c - nm] };
            mech += if is_mech { t } else { 0.0 };
            elastic += if is_mech { 0.0 } else { t };
        }
        if !self.0.is_empty() {
            out[row] = mech + elastic;
        }
    }
}

/// An element's condensed blocks: M_rr, M_re (6 × n_c), M_ee and K_ee over
/// [mechanisms, elastic].
type Blocks<'a> = (&'a Matrix6<f64>, &'a DMatrix<f64>, &'a DMatrix<f64>, &'a DMatrix<f64>);

/// Scatter an element's condensed blocks into A, B, M_ee, K_ee at `p`
/// (M_rr added to A's rigid block, the element's own entries set).
#[allow(clippy::too_many_arguments)]
pub(super) fn scatter(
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

/// [`scatter`] with M_re, M_ee and K_ee read through accessors (row, column).
#[allow(clippy::too_many_arguments)]
pub(super) fn scatter_with(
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
