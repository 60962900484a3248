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
/// candidate pairs), reused from point to point so that matching allocates
/// nothing once its buffers have grown to the number of modes.
#[derive(Debug, Clone, Default)]
pub struct Matcher {
    cross: DMatrix<f64>,
    pp: Vec<f64>,
    cc: Vec<f64>,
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
        let prev = DMatrixView::from_slice(prev, rows, n);
        let cur = DMatrixView::from_slice(cur, rows, n);
        // One product for every pair's aᵀb, each squared norm once.
        if self.cross.shape() != (n, n) {
            self.cross = DMatrix::zeros(n, n);
        }
        prev.tr_mul_to(&cur, &mut self.cross);
        let sq = |m: &DMatrixView<'_, f64>, out: &mut Vec<f64>| {
            out.clear();
            out.extend(m.column_iter().map(|c| c.norm_squared()));
        };
        sq(&prev, &mut self.pp);
        sq(&cur, &mut self.cc);
        for c in 0..n {
            for p in 0..n {
                self.cross[(p, c)] = mac(self.cross[(p, c)], self.pp[p], self.cc[c]);
            }
        }
        let table = &self.cross;
        self.candidates.clear();
        for p in 0..n {
            for c in 0..n {
                if table[(p, c)] >= mac_min {
                    self.candidates.push((table[(p, c)], p, c));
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
            *m = table[(from[c], c)];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cols(rows: usize, data: &[f64]) -> DMatrix<f64> {
        DMatrix::from_column_slice(rows, data.len() / rows, data)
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
