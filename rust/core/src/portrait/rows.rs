//! The output layout of a portrait: a chunk's results as owned arrays
//! ([`Chunk`]) or as mutable rows of the caller's arrays ([`Rows`]), and the
//! split of those rows into one [`Row`] per point.

use std::ops::Range;

/// The results of a chunk of points, in visiting order. Per point: `omega`
/// n_modes values (rad/s); `k`, `alpha_c` (rad), `lfs` and the LFS margins
/// `k_margin` (k − π²/4), `frequency_margin` (2k − ω² t_ref²) and
/// `significance_margin` (min(k/(π²/4) − 1, 2k/(ω² t_ref²) − 1)) n_modes ×
/// n_axes values (mode-major); `lfs_margin` n_axes values (the largest
/// significance margin over the modes, at least −1); `dominant` n_axes mode
/// indices (largest α_c; i64, numpy's index type); `mac` n_modes values when
/// tracking (MAC with the previous point of the line, NaN at a line's first
/// point), else empty.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Chunk {
    /// Flat row-major grid index of each point.
    pub index: Vec<usize>,
    pub omega: Vec<f64>,
    pub k: Vec<f64>,
    pub alpha_c: Vec<f64>,
    pub lfs: Vec<bool>,
    pub k_margin: Vec<f64>,
    pub frequency_margin: Vec<f64>,
    pub significance_margin: Vec<f64>,
    pub lfs_margin: Vec<f64>,
    pub dominant: Vec<i64>,
    pub mac: Vec<f64>,
}

impl Chunk {
    /// Room for `len` points of `n_modes` modes on `n_axes` axes (`mac` only when `tracked`).
    pub fn with_points(len: usize, n_modes: usize, n_axes: usize, tracked: bool) -> Self {
        let per = n_modes * n_axes;
        Chunk {
            index: vec![0; len],
            omega: vec![0.0; len * n_modes],
            k: vec![0.0; len * per],
            alpha_c: vec![0.0; len * per],
            lfs: vec![false; len * per],
            k_margin: vec![0.0; len * per],
            frequency_margin: vec![0.0; len * per],
            significance_margin: vec![0.0; len * per],
            lfs_margin: vec![0.0; len * n_axes],
            dominant: vec![0; len * n_axes],
            mac: if tracked { vec![0.0; len * n_modes] } else { Vec::new() },
        }
    }

    /// All points as output rows.
    pub fn rows(&mut self) -> Rows<'_> {
        Rows {
            omega: &mut self.omega,
            k: &mut self.k,
            alpha_c: &mut self.alpha_c,
            lfs: &mut self.lfs,
            k_margin: &mut self.k_margin,
            frequency_margin: &mut self.frequency_margin,
            significance_margin: &mut self.significance_margin,
            lfs_margin: &mut self.lfs_margin,
            dominant: &mut self.dominant,
            mac: &mut self.mac,
        }
    }
}

/// Output rows of consecutive visited points, written in place by
/// [`super::Sweep::run_into`], with the per-point layout of [`Chunk`] (`mac` empty
/// unless tracking). The slices may be views of the caller's final arrays, so a
/// sweep in grid order writes its results where they belong, from the workers.
#[derive(Debug)]
pub struct Rows<'a> {
    pub omega: &'a mut [f64],
    pub k: &'a mut [f64],
    pub alpha_c: &'a mut [f64],
    pub lfs: &'a mut [bool],
    pub k_margin: &'a mut [f64],
    pub frequency_margin: &'a mut [f64],
    pub significance_margin: &'a mut [f64],
    pub lfs_margin: &'a mut [f64],
    pub dominant: &'a mut [i64],
    pub mac: &'a mut [f64],
}

impl Rows<'_> {
    /// The rows of points `range` (positions within these rows) of `n_modes`
    /// modes on `n_axes` axes.
    ///
    /// # Panics
    /// If `range` reaches past these rows.
    pub fn points(&mut self, range: Range<usize>, n_modes: usize, n_axes: usize) -> Rows<'_> {
        let per = n_modes * n_axes;
        let at = |w: usize| range.start * w..range.end * w;
        Rows {
            omega: &mut self.omega[at(n_modes)],
            k: &mut self.k[at(per)],
            alpha_c: &mut self.alpha_c[at(per)],
            lfs: &mut self.lfs[at(per)],
            k_margin: &mut self.k_margin[at(per)],
            frequency_margin: &mut self.frequency_margin[at(per)],
            significance_margin: &mut self.significance_margin[at(per)],
            lfs_margin: &mut self.lfs_margin[at(n_axes)],
            dominant: &mut self.dominant[at(n_axes)],
            mac: if self.mac.is_empty() { &mut [] } else { &mut self.mac[at(n_modes)] },
        }
    }
}

impl<'a> Rows<'a> {
    /// Whether these rows hold exactly `len` points of `n_modes` modes on
    /// `n_axes` axes (`mac` only when `tracked`).
    pub(super) fn fit(&self, len: usize, n_modes: usize, n_axes: usize, tracked: bool) -> bool {
        let (per, modes, axes) = (len * n_modes * n_axes, len * n_modes, len * n_axes);
        let per_mode = [self.k.len(), self.alpha_c.len(), self.lfs.len()];
        let margins = [self.k_margin.len(), self.frequency_margin.len(), self.significance_margin.len()];
        per_mode.iter().chain(&margins).all(|&l| l == per)
            && [self.omega.len(), self.lfs_margin.len(), self.dominant.len()] == [modes, axes, axes]
            && self.mac.len() == if tracked { modes } else { 0 }
    }

    /// One [`Row`] per point of rows that [`Rows::fit`] `len` points, and the MAC rows.
    pub(super) fn into_points(self, len: usize, n_modes: usize, n_axes: usize) -> (Vec<Row<'a>>, &'a mut [f64]) {
        let per = n_modes * n_axes;
        let (mut omega, mut k, mut alpha_c, mut lfs) =
            (split(self.omega, n_modes), split(self.k, per), split(self.alpha_c, per), split(self.lfs, per));
        let (mut k_margin, mut frequency_margin, mut significance_margin) =
            (split(self.k_margin, per), split(self.frequency_margin, per), split(self.significance_margin, per));
        let (mut lfs_margin, mut dominant) = (split(self.lfs_margin, n_axes), split(self.dominant, n_axes));
        let rows = (0..len)
            .map(|_| Row {
                omega: omega.next().unwrap_or_default(),
                k: k.next().unwrap_or_default(),
                alpha_c: alpha_c.next().unwrap_or_default(),
                lfs: lfs.next().unwrap_or_default(),
                k_margin: k_margin.next().unwrap_or_default(),
                frequency_margin: frequency_margin.next().unwrap_or_default(),
                significance_margin: significance_margin.next().unwrap_or_default(),
                lfs_margin: lfs_margin.next().unwrap_or_default(),
                dominant: dominant.next().unwrap_or_default(),
            })
            .collect();
        (rows, self.mac)
    }
}

/// One point's rows (the same fields, one point long; `mac` apart).
pub(super) struct Row<'a> {
    pub(super) omega: &'a mut [f64],
    pub(super) k: &'a mut [f64],
    pub(super) alpha_c: &'a mut [f64],
    pub(super) lfs: &'a mut [bool],
    pub(super) k_margin: &'a mut [f64],
    pub(super) frequency_margin: &'a mut [f64],
    pub(super) significance_margin: &'a mut [f64],
    pub(super) lfs_margin: &'a mut [f64],
    pub(super) dominant: &'a mut [i64],
}

/// `slice` as consecutive pieces of `width` (endless empty pieces when `width` is 0).
pub(super) fn split<T>(slice: &mut [T], width: usize) -> impl Iterator<Item = &mut [T]> {
    let mut rest = Some(slice);
    std::iter::from_fn(move || {
        let (piece, tail) = rest.take()?.split_at_mut(width);
        rest = Some(tail);
        Some(piece)
    })
}
