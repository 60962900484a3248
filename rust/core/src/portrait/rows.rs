//! The output layout of a portrait: a chunk's results as owned arrays
//! ([`Chunk`]) or as mutable rows of the caller's arrays ([`Rows`]), and the
//! split of those rows into one [`Row`] per point.

use std::ops::Range;

/// The results of a chunk of points, in visiting order. Per point: `omega`
/// n_modes values (rad/s); `k`, `alpha_c` (rad) and `lfs` n_modes × n_axes values
/// (mode-major); `dominant` n_axes mode indices (largest α_c; i64, numpy's index
/// type); `mac` n_modes values when tracking (MAC with the previous point of the
/// line, NaN at a line's first point), else empty.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Chunk {
    /// Flat row-major grid index of each point.
    pub index: Vec<usize>,
    pub omega: Vec<f64>,
    pub k: Vec<f64>,
    pub alpha_c: Vec<f64>,
    pub lfs: Vec<bool>,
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
            dominant: &mut self.dominant[at(n_axes)],
            mac: if self.mac.is_empty() { &mut [] } else { &mut self.mac[at(n_modes)] },
        }
    }
}

/// One point's rows (the same fields, one point long).
pub(super) struct Row<'a> {
    pub(super) omega: &'a mut [f64],
    pub(super) k: &'a mut [f64],
    pub(super) alpha_c: &'a mut [f64],
    pub(super) lfs: &'a mut [bool],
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
