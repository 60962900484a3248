//! A point's output row from its modes: ω and k in the reported order, per
//! mode and axis α_c = f k/ω², the LFS flag and the LFS margins, and per axis
//! the dominant mode and the craft's LFS margin, all in the worker that solved
//! the point (no pass over the whole portrait afterwards).

use super::rows::Row;
use std::f64::consts::PI;

/// The LFS threshold of k, π²/4.
const K_THRESHOLD: f64 = PI * PI / 4.0;

/// What a row needs besides the point's modes: the control acceleration f of
/// α_c = f k/ω² (rad/s²) and the reference time t_ref of the LFS criterion (s).
#[derive(Debug, Clone, Copy)]
pub(super) struct Criteria {
    pub(super) f: f64,
    pub(super) reference_time: f64,
}

impl Criteria {
    /// The row of a point whose `omega` (n) and `k` (n × n_axes, mode-major)
    /// are in frequency order; mode `j` goes to slot `label[j]` (no label:
    /// frequency order). The margins are those of `flexcraft.lfs.margins`, with
    /// its operations in its order (the same values to the bit): k − π²/4,
    /// 2k − ω² t_ref², min(k/(π²/4) − 1, 2k/(ω² t_ref²) − 1) (a NaN kept, as
    /// numpy's minimum does) and their largest over the modes, at least −1.
    pub(super) fn fill(&self, omega: &[f64], k: &[f64], label: Option<&[usize]>, row: Row<'_>) {
        let (n, na) = (omega.len(), row.dominant.len());
        for j in 0..n {
            let l = label.map_or(j, |lab| lab[j]);
            row.omega[l] = omega[j];
            row.k[l * na..(l + 1) * na].copy_from_slice(&k[j * na..(j + 1) * na]);
        }
        let t2 = self.reference_time * self.reference_time;
        for a in 0..na {
            let (mut best, mut dominant, mut lfs_margin) = (f64::NEG_INFINITY, 0usize, -1.0);
            for i in 0..n {
                let at = i * na + a;
                let (w2t2, ki) = (row.omega[i] * row.omega[i] * t2, row.k[at]);
                let ac = self.f * ki / (row.omega[i] * row.omega[i]);
                row.alpha_c[at] = ac;
                row.lfs[at] = ki >= K_THRESHOLD && w2t2 <= 2.0 * ki;
                if ac.abs() > best {
                    (best, dominant) = (ac.abs(), i);
                }
                // ω² t_ref² underflowing to 0: the frequency condition holds if k > 0.
                let ratio = if w2t2 > 0.0 {
                    2.0 * ki / w2t2
                } else if ki > 0.0 {
                    f64::INFINITY
                } else {
                    0.0
                };
                let significance = nan_min(ki / K_THRESHOLD - 1.0, ratio - 1.0);
                row.k_margin[at] = ki - K_THRESHOLD;
                row.frequency_margin[at] = 2.0 * ki - w2t2;
                row.significance_margin[at] = significance;
                lfs_margin = nan_max(lfs_margin, significance);
            }
            row.dominant[a] = dominant as i64;
            row.lfs_margin[a] = lfs_margin;
        }
    }
}

/// The smaller of `a` and `b`, NaN if either is (numpy's `minimum`).
fn nan_min(a: f64, b: f64) -> f64 {
    if a.is_nan() || a < b {
        a
    } else {
        b
    }
}

/// The larger of `a` and `b`, NaN if either is (numpy's `maximum`).
fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || a > b {
        a
    } else {
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One point's rows as owned buffers.
    struct Owned {
        omega: Vec<f64>,
        k: Vec<f64>,
        alpha_c: Vec<f64>,
        lfs: Vec<bool>,
        km: Vec<f64>,
        fm: Vec<f64>,
        sm: Vec<f64>,
        lm: Vec<f64>,
        dominant: Vec<i64>,
    }

    impl Owned {
        fn new(n: usize, na: usize) -> Self {
            let per = vec![0.0; n * na];
            Owned {
                omega: vec![0.0; n],
                k: per.clone(),
                alpha_c: per.clone(),
                lfs: vec![false; n * na],
                km: per.clone(),
                fm: per.clone(),
                sm: per,
                lm: vec![0.0; na],
                dominant: vec![0; na],
            }
        }

        fn row(&mut self) -> Row<'_> {
            Row {
                omega: &mut self.omega,
                k: &mut self.k,
                alpha_c: &mut self.alpha_c,
                lfs: &mut self.lfs,
                k_margin: &mut self.km,
                frequency_margin: &mut self.fm,
                significance_margin: &mut self.sm,
                lfs_margin: &mut self.lm,
                dominant: &mut self.dominant,
            }
        }
    }

    #[test]
    fn rows_follow_the_definitions_in_label_order() {
        // Two modes on two axes, reported swapped: mode 0 (ω = 1, k = 3 / 0.5)
        // goes to slot 1, mode 1 (ω = 3, k = 0.2 / 9) to slot 0.
        let (omega, k) = ([1.0, 3.0], [3.0, 0.5, 0.2, 9.0]);
        let c = Criteria { f: 2.0, reference_time: 1.0 };
        let mut out = Owned::new(2, 2);
        c.fill(&omega, &k, Some(&[1, 0]), out.row());
        assert_eq!(out.omega, [3.0, 1.0]);
        assert_eq!(out.k, [0.2, 9.0, 3.0, 0.5]);
        assert_eq!(out.alpha_c, [2.0 * 0.2 / 9.0, 2.0 * 9.0 / 9.0, 6.0, 1.0]);
        // Slot 0 about y: k = 9 ≥ π²/4 and ω² = 9 ≤ 2k = 18; slot 1 about x: 3 ≥ 2.47, 1 ≤ 6.
        assert_eq!(out.lfs, [false, true, true, false]);
        assert_eq!(out.dominant, [1, 0]);
        let kt = PI * PI / 4.0;
        assert_eq!(out.km, [0.2 - kt, 9.0 - kt, 3.0 - kt, 0.5 - kt]);
        assert_eq!(out.fm, [0.4 - 9.0, 18.0 - 9.0, 6.0 - 1.0, 1.0 - 1.0]);
        let sig = |w: f64, k: f64| (k / kt - 1.0).min(2.0 * k / (w * w) - 1.0);
        assert_eq!(out.sm, [sig(3.0, 0.2), sig(3.0, 9.0), sig(1.0, 3.0), sig(1.0, 0.5)]);
        assert_eq!(out.lm, [sig(1.0, 3.0), sig(3.0, 9.0)]);
    }

    #[test]
    fn a_vanishing_frequency_term_and_a_nan_follow_numpy() {
        let c = Criteria { f: 1.0, reference_time: 1e-200 };
        let mut out = Owned::new(2, 1);
        // ω² t_ref² underflows to 0: the ratio is +∞ for k > 0, 0 for k = 0.
        c.fill(&[1.0, 2.0], &[4.0, 0.0], None, out.row());
        assert_eq!(out.sm, [4.0 / (PI * PI / 4.0) - 1.0, -1.0]);
        assert_eq!(out.lm, [4.0 / (PI * PI / 4.0) - 1.0]);
        c.fill(&[1.0, 2.0], &[f64::NAN, 0.0], None, out.row());
        assert!(out.sm[0].is_nan() && out.lm[0].is_nan());
    }
}
