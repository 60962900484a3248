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

use nalgebra::DMatrix;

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
    let (prev, cur) = (prev.columns(0, n), cur.columns(0, n));
    // One product for every pair's aᵀb, each squared norm once.
    let cross = prev.tr_mul(&cur);
    let sq = |m: &nalgebra::DMatrixView<'_, f64>| m.column_iter().map(|c| c.norm_squared()).collect::<Vec<f64>>();
    let (pp, cc) = (sq(&prev), sq(&cur));
    let mut table = Vec::with_capacity(n * n);
    for p in 0..n {
        for c in 0..n {
            table.push((mac(cross[(p, c)], pp[p], cc[c]), p, c));
        }
    }
    let mut candidates: Vec<(f64, usize, usize)> = table.iter().copied().filter(|&(m, _, _)| m >= mac_min).collect();
    candidates.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut from = vec![usize::MAX; n];
    let mut taken = vec![false; n];
    for (_, p, c) in candidates {
        if from[c] == usize::MAX && !taken[p] {
            from[c] = p;
            taken[p] = true;
        }
    }
    let mut free_prev = (0..n).filter(|&p| !taken[p]);
    for slot in from.iter_mut() {
        if *slot == usize::MAX {
            // Both sides have the same number of unmatched modes.
            *slot = free_prev.next().unwrap_or(0);
        }
    }
    let macs = (0..n).map(|c| table[from[c] * n + c].0).collect();
    (from, macs)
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
