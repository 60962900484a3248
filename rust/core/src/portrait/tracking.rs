//! Mode tracking between neighbouring grid points by the modal assurance
//! criterion (MAC) of their raw-coordinate mode shapes.
//!
//! MAC(a, b) = (aᵀb)² / ((aᵀa)(bᵀb)) ∈ [0, 1]: 1 for the same shape (up to sign and
//! scale), 0 for orthogonal shapes. Raw coordinates keep their meaning from one
//! grid point to the next (condensed coordinates do not), so the shapes of two
//! neighbouring points are directly comparable.
//!
//! The rule, chosen so that crossings and veerings are both followed:
//! 1. pairs (previous mode, current mode) with MAC ≥ `mac_min` are matched
//!    greedily, highest MAC first (ties by index, so the result is deterministic);
//! 2. the modes left over on both sides are matched in frequency order.
//!
//! At a **crossing** (two modes that do not interact) each shape survives the
//! crossing unchanged, so rule 1 follows the shapes and the tracked frequency
//! curves cross. At a **veering** (two coupled modes whose frequencies approach
//! and repel) the shapes rotate into each other over the veering zone; while the
//! grid resolves that rotation, neighbouring shapes along each frequency branch
//! stay alike (MAC ≥ `mac_min`), and where the rotation between two points is
//! too large for either pairing to be convincing rule 2 keeps the frequency
//! order: the tracked curves follow the smooth eigenvalue branches and do not
//! cross. A veering narrower than one grid step (the shapes swap completely
//! between two points) cannot be told from a crossing by any tracker that sees
//! only the grid points: it is taken as a crossing; refine the grid there.

use nalgebra::{DMatrix, DMatrixView};

/// Default MAC threshold: a shape rotated by less than about 26.6° (cos² ≥ 0.8)
/// between two grid points counts as the same mode.
pub const DEFAULT_MAC_MIN: f64 = 0.8;

/// MAC of two shapes from aᵀb and the squared norms; 0 if either is zero.
fn mac(xy: f64, xx: f64, yy: f64) -> f64 {
    if xx > 0.0 && yy > 0.0 {
        xy * xy / (xx * yy)
    } else {
        0.0
    }
}

/// Match the modes of the current point to those of the previous one.
///
/// `prev` and `cur` hold mode shapes as columns (same rows: raw coordinates),
/// each in ascending frequency. Returns, for each current mode `j`, the index of
/// the previous mode it continues, and the MAC of that pair.
pub fn match_modes(prev: &DMatrix<f64>, cur: &DMatrix<f64>, mac_min: f64) -> (Vec<usize>, Vec<f64>) {
    let n = cur.ncols().min(prev.ncols());
    let (mut from, mut macs) = (vec![0; n], vec![0.0; n]);
    let rows = cur.nrows();
    Matcher::default().match_into(
        &prev.as_slice()[..rows * n],
        &cur.as_slice()[..rows * n],
        rows,
        mac_min,
        &mut from,
        &mut macs,
    );
    (from, macs)
}

/// The tracker's scratch (every pair's aᵀb and MAC, the squared norms, the
/// shapes of the last point row by row, the candidate pairs), reused from
/// point to point so that matching allocates nothing once its buffers have
/// grown to the number of modes.
#[derive(Debug, Clone, Default)]
pub struct Matcher {
    /// MAC of every pair (previous p, current c) at `p + c n`.
    table: Vec<f64>,
    pp: Vec<f64>,
    cc: Vec<f64>,
    /// The previous and current shapes row-major (rows × n): mode p of row r at `r n + p`.
    prev_rows: Vec<f64>,
    cur_rows: Vec<f64>,
    /// The dot products' eight partial sums of every previous mode (8 × n).
    partial: Vec<f64>,
    candidates: Vec<(f64, usize, usize)>,
    taken: Vec<bool>,
}

impl Matcher {
    /// [`match_modes`] of the `n = from.len()` modes whose shapes are the
    /// columns of `prev` and `cur` (column-major, `rows` each), into `from`
    /// and `macs`.
    pub fn match_into(
        &mut self,
        prev: &[f64],
        cur: &[f64],
        rows: usize,
        mac_min: f64,
        from: &mut [usize],
        macs: &mut [f64],
    ) {
        let n = from.len();
        let prev = &prev[..rows * n];
        // Into the current point's buffers, which `match_following` takes as the previous point's.
        transpose(prev, rows, n, &mut self.cur_rows);
        squared_norms(prev, rows, n, &mut self.cc);
        self.match_following(cur, rows, mac_min, from, macs);
    }

    /// [`Matcher::match_into`] with `prev` the `cur` of this matcher's last
    /// call (consecutive points of a line): its norms and rows are reused.
    pub fn match_following(&mut self, cur: &[f64], rows: usize, mac_min: f64, from: &mut [usize], macs: &mut [f64]) {
        let n = from.len();
        if n == 0 {
            return;
        }
        let cur = &cur[..rows * n];
        std::mem::swap(&mut self.prev_rows, &mut self.cur_rows);
        std::mem::swap(&mut self.pp, &mut self.cc);
        debug_assert_eq!((self.prev_rows.len(), self.pp.len()), (rows * n, n));
        transpose(cur, rows, n, &mut self.cur_rows);
        squared_norms(cur, rows, n, &mut self.cc);
        self.table.resize(n * n, 0.0);
        self.partial.resize(8 * n, 0.0);
        for c in 0..n {
            let (col, norms) = (&cur[c * rows..(c + 1) * rows], (&self.pp[..], self.cc[c]));
            macs_of(&self.prev_rows, col, norms, &mut self.partial, &mut self.table[c * n..(c + 1) * n]);
        }
        let table = &self.table;
        self.candidates.clear();
        for p in 0..n {
            for c in 0..n {
                if table[p + c * n] >= mac_min {
                    self.candidates.push((table[p + c * n], p, c));
                }
            }
        }
        // Every (p, c) is distinct: an unstable sort gives the one order.
        self.candidates.sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        from.fill(usize::MAX);
        self.taken.clear();
        self.taken.resize(n, false);
        for &(_, p, c) in &self.candidates {
            if from[c] == usize::MAX && !self.taken[p] {
                from[c] = p;
                self.taken[p] = true;
            }
        }
        let taken = &self.taken;
        let mut free_prev = (0..n).filter(|&p| !taken[p]);
        for slot in from.iter_mut() {
            if *slot == usize::MAX {
                // Both sides have the same number of unmatched modes.
                *slot = free_prev.next().unwrap_or(0);
            }
        }
        for (c, m) in macs.iter_mut().enumerate() {
            *m = table[from[c] + c * n];
        }
    }
}

/// `shapes` (rows × n, column-major) row-major into `out`.
fn transpose(shapes: &[f64], rows: usize, n: usize, out: &mut Vec<f64>) {
    out.resize(rows * n, 0.0);
    for p in 0..n {
        for (r, v) in shapes[p * rows..(p + 1) * rows].iter().enumerate() {
            out[r * n + p] = *v;
        }
    }
}

/// The squared norm of every column of `shapes` (nalgebra's `norm_squared`).
fn squared_norms(shapes: &[f64], rows: usize, n: usize, out: &mut Vec<f64>) {
    out.clear();
    out.extend(DMatrixView::from_slice(shapes, rows, n).column_iter().map(|c| c.norm_squared()));
}

/// The MAC of every previous mode a (the columns of `prev_rows`, row-major
/// rows × n) with the current one `b` into `out` (n), from the squared norms
/// (`norms`: the previous modes', b's): all n dot products at once, one
/// previous mode per lane, each summed as nalgebra's `dot` sums (eight
/// partial sums over blocks of eight rows, `partial`, combined in its order,
/// then the remaining rows), so the values are the same to the bit; the
/// lanes make the remaining rows' sums, one chain of adds in a single dot
/// product, independent, and the divisions vector ones.
fn macs_of(prev_rows: &[f64], b: &[f64], norms: (&[f64], f64), partial: &mut [f64], out: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (no FMA: the same operations as the portable body).
        return unsafe { macs_avx2(prev_rows, b, norms, partial, out) };
    }
    macs_body(prev_rows, b, norms, partial, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn macs_avx2(prev_rows: &[f64], b: &[f64], norms: (&[f64], f64), partial: &mut [f64], out: &mut [f64]) {
    macs_body(prev_rows, b, norms, partial, out);
}

#[inline(always)]
fn macs_body(prev_rows: &[f64], b: &[f64], norms: (&[f64], f64), partial: &mut [f64], out: &mut [f64]) {
    let n = out.len();
    let blocks = b.len() / 8 * 8;
    partial.fill(0.0);
    for (block, bs) in prev_rows[..blocks * n].chunks_exact(8 * n).zip(b.chunks_exact(8)) {
        for ((acc, row), &s) in partial.chunks_exact_mut(n).zip(block.chunks_exact(n)).zip(bs) {
            for (a, x) in acc.iter_mut().zip(row) {
                *a += x * s;
            }
        }
    }
    let acc = |m: usize, p: usize| partial[m * n + p];
    for (p, t) in out.iter_mut().enumerate() {
        let mut res = 0.0;
        res += acc(0, p) + acc(4, p);
        res += acc(1, p) + acc(5, p);
        res += acc(2, p) + acc(6, p);
        res += acc(3, p) + acc(7, p);
        *t = res;
    }
    for (row, &s) in prev_rows[blocks * n..].chunks_exact(n).zip(&b[blocks..]) {
        for (t, x) in out.iter_mut().zip(row) {
            *t += x * s;
        }
    }
    let (pp, cc) = norms;
    for (t, &xx) in out.iter_mut().zip(pp) {
        *t = mac(*t, xx, cc);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cols(rows: usize, data: &[f64]) -> DMatrix<f64> {
        DMatrix::from_column_slice(rows, data.len() / rows, data)
    }

    /// Every pair's MAC by nalgebra's product and norms (the tracker before
    /// its lane-wise dot products).
    fn reference_table(prev: &DMatrix<f64>, cur: &DMatrix<f64>) -> Vec<f64> {
        let cross = prev.tr_mul(cur);
        let (pp, cc): (Vec<f64>, Vec<f64>) = (
            prev.column_iter().map(|c| c.norm_squared()).collect(),
            cur.column_iter().map(|c| c.norm_squared()).collect(),
        );
        let n = cur.ncols();
        (0..n * n).map(|e| mac(cross[(e % n, e / n)], pp[e % n], cc[e / n])).collect()
    }

    #[test]
    fn the_lane_wise_table_is_nalgebras_to_the_bit_and_following_reuses_it() {
        let mut seed = 11u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        // Fewer rows than a block of eight, exactly two blocks, blocks and a rest.
        for (rows, n) in [(5, 3), (16, 4), (29, 13), (0, 2)] {
            let shapes: Vec<DMatrix<f64>> = (0..3).map(|_| DMatrix::from_fn(rows, n, |_, _| next())).collect();
            let mut m = Matcher::default();
            let (mut from, mut macs) = (vec![0; n], vec![0.0; n]);
            m.match_into(shapes[0].as_slice(), shapes[1].as_slice(), rows, 0.5, &mut from, &mut macs);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&m.table), bits(&reference_table(&shapes[0], &shapes[1])), "{rows} × {n}");
            assert_eq!((from.clone(), macs.clone()), match_modes(&shapes[0], &shapes[1], 0.5));
            // The portable body (what a CPU without AVX2 runs) gives the same bits.
            let mut portable = vec![0.0; n * n];
            for c in 0..n {
                let col = &shapes[1].as_slice()[c * rows..(c + 1) * rows];
                let out = &mut portable[c * n..(c + 1) * n];
                macs_body(&m.prev_rows, col, (&m.pp, m.cc[c]), &mut vec![0.0; 8 * n], out);
            }
            assert_eq!(bits(&portable), bits(&m.table), "{rows} × {n}, portable");
            m.match_following(shapes[2].as_slice(), rows, 0.5, &mut from, &mut macs);
            assert_eq!(bits(&m.table), bits(&reference_table(&shapes[1], &shapes[2])), "{rows} × {n}, following");
            assert_eq!((from, macs), match_modes(&shapes[1], &shapes[2], 0.5));
        }
    }

    #[test]
    fn identical_shapes_match_themselves_whatever_the_sign() {
        let a = cols(2, &[1.0, 0.0, 0.0, 1.0]);
        let b = cols(2, &[-2.0, 0.0, 0.0, 3.0]);
        let (from, macs) = match_modes(&a, &b, DEFAULT_MAC_MIN);
        assert_eq!(from, vec![0, 1]);
        assert_eq!(macs, vec![1.0, 1.0]);
    }

    #[test]
    fn swapped_shapes_are_a_crossing() {
        let a = cols(2, &[1.0, 0.0, 0.0, 1.0]);
        let b = cols(2, &[0.0, 1.0, 1.0, 0.1]);
        let (from, _) = match_modes(&a, &b, DEFAULT_MAC_MIN);
        assert_eq!(from, vec![1, 0]);
    }

    #[test]
    fn unconvincing_pairs_keep_frequency_order() {
        // Rotated by 50°: swap MAC 0.59, keep MAC 0.41, both below 0.8.
        let t = 50f64.to_radians();
        let a = cols(2, &[1.0, 0.0, 0.0, 1.0]);
        let b = cols(2, &[t.cos(), t.sin(), -t.sin(), t.cos()]);
        let (from, macs) = match_modes(&a, &b, DEFAULT_MAC_MIN);
        assert_eq!(from, vec![0, 1]);
        assert!((macs[0] - t.cos().powi(2)).abs() < 1e-15);
    }
}
