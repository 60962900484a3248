//! Binding of `flexcraft_core::portrait`: the sweep runs chunk by chunk with the
//! GIL released, writing into output arrays the caller allocates once the number
//! of modes is known; between chunks a Python `done(start, count)` reports
//! progress and Ctrl-C is checked.

use crate::convert::{Chunks, Criterion, SweepSpec};
use crate::craft::Craft;
use crate::errors::to_py_err;
use flexcraft_core::portrait::{Carry, Chunk, Rows, Sweep, Workers};
use numpy::PyReadwriteArrayDyn;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The caller's output arrays, flat over the grid (row-major grid index first).
struct Outputs<'py> {
    omega: PyReadwriteArrayDyn<'py, f64>,
    k: PyReadwriteArrayDyn<'py, f64>,
    alpha_c: PyReadwriteArrayDyn<'py, f64>,
    lfs: PyReadwriteArrayDyn<'py, bool>,
    k_margin: PyReadwriteArrayDyn<'py, f64>,
    frequency_margin: PyReadwriteArrayDyn<'py, f64>,
    significance_margin: PyReadwriteArrayDyn<'py, f64>,
    lfs_margin: PyReadwriteArrayDyn<'py, f64>,
    dominant: PyReadwriteArrayDyn<'py, i64>,
    mac: Option<PyReadwriteArrayDyn<'py, f64>>,
}

impl<'py> Outputs<'py> {
    fn new(arrays: &Bound<'py, PyAny>, tracked: bool) -> PyResult<Self> {
        let get = |name: &str| arrays.get_item(name);
        Ok(Outputs {
            omega: get("omega")?.extract()?,
            k: get("k")?.extract()?,
            alpha_c: get("alpha_c")?.extract()?,
            lfs: get("lfs")?.extract()?,
            k_margin: get("k_margin")?.extract()?,
            frequency_margin: get("frequency_margin")?.extract()?,
            significance_margin: get("significance_margin")?.extract()?,
            lfs_margin: get("lfs_margin")?.extract()?,
            dominant: get("dominant")?.extract()?,
            mac: if tracked { Some(get("mac")?.extract()?) } else { None },
        })
    }

    /// The whole arrays as rows of `n` points, each array checked to be
    /// C-contiguous with the length the layout asks for.
    fn all(&mut self, n: usize, n_modes: usize, n_axes: usize) -> PyResult<Rows<'_>> {
        let per = n * n_modes * n_axes;
        Ok(Rows {
            omega: whole(&mut self.omega, "omega", n * n_modes)?,
            k: whole(&mut self.k, "k", per)?,
            alpha_c: whole(&mut self.alpha_c, "alpha_c", per)?,
            lfs: whole(&mut self.lfs, "lfs", per)?,
            k_margin: whole(&mut self.k_margin, "k_margin", per)?,
            frequency_margin: whole(&mut self.frequency_margin, "frequency_margin", per)?,
            significance_margin: whole(&mut self.significance_margin, "significance_margin", per)?,
            lfs_margin: whole(&mut self.lfs_margin, "lfs_margin", n * n_axes)?,
            dominant: whole(&mut self.dominant, "dominant", n * n_axes)?,
            mac: match &mut self.mac {
                Some(m) => whole(m, "mac", n * n_modes)?,
                None => &mut [],
            },
        })
    }
}

/// Output array `name` as a slice of `len` elements.
fn whole<'a, T: numpy::Element>(
    a: &'a mut PyReadwriteArrayDyn<'_, T>,
    name: &str,
    len: usize,
) -> PyResult<&'a mut [T]> {
    let slice = a.as_slice_mut().map_err(|_| PyValueError::new_err(format!("output {name:?} is not C-contiguous")))?;
    if slice.len() != len {
        return Err(PyValueError::new_err(format!("output {name:?} has {} elements, expected {len}", slice.len())));
    }
    Ok(slice)
}

/// Copy the rows of `chunk` to its grid points in `to` (a sweep visiting out of grid order).
fn scatter(chunk: &Chunk, to: &mut Rows<'_>, n_modes: usize, n_axes: usize) {
    let per = n_modes * n_axes;
    for (p, &g) in chunk.index.iter().enumerate() {
        copy_row(to.omega, &chunk.omega, g, p, n_modes);
        copy_row(to.k, &chunk.k, g, p, per);
        copy_row(to.alpha_c, &chunk.alpha_c, g, p, per);
        copy_row(to.lfs, &chunk.lfs, g, p, per);
        copy_row(to.k_margin, &chunk.k_margin, g, p, per);
        copy_row(to.frequency_margin, &chunk.frequency_margin, g, p, per);
        copy_row(to.significance_margin, &chunk.significance_margin, g, p, per);
        copy_row(to.lfs_margin, &chunk.lfs_margin, g, p, n_axes);
        copy_row(to.dominant, &chunk.dominant, g, p, n_axes);
        if !chunk.mac.is_empty() {
            copy_row(to.mac, &chunk.mac, g, p, n_modes);
        }
    }
}

/// Row `p` (of `width`) of `from` to row `g` of `to`.
fn copy_row<T: Copy>(to: &mut [T], from: &[T], g: usize, p: usize, width: usize) {
    to[g * width..(g + 1) * width].copy_from_slice(&from[p * width..(p + 1) * width]);
}

/// Sweep `craft` over the grid of `sweep`, reporting `criterion` at every
/// point, into the arrays of `allocate(n_modes)`, run in `chunks`.
///
/// `allocate(n_modes)` returns a mapping of C-contiguous arrays flat over the
/// grid: `omega` (n_points, n_modes), `k`, `alpha_c`, `k_margin`,
/// `frequency_margin`, `significance_margin` (float) and `lfs` (bool)
/// (n_points, n_modes, n_axes), `lfs_margin` (float) and `dominant` (int64)
/// (n_points, n_axes) and, when tracking, `mac` (n_points, n_modes). `chunks.done(start, count)` is called
/// after every chunk; `chunks.start` skips the points visited before it (a
/// resumed run; with tracking it must begin a tracked line). Returns the grid
/// shape and the number of modes.
#[pyfunction]
pub fn portrait<'py>(
    py: Python<'py>,
    craft: PyRef<'py, Craft>,
    sweep: SweepSpec<'py>,
    criterion: Criterion,
    allocate: Bound<'py, PyAny>,
    chunks: Chunks<'py>,
) -> PyResult<(Vec<usize>, usize)> {
    let (n_axes, track) = (criterion.axes.len(), sweep.track);
    let workers = Workers::new(chunks.threads).map_err(to_py_err)?;
    let sweep = build(py, &craft, &sweep, criterion, &workers)?;
    let (n, n_modes) = (sweep.n_points(), sweep.n_modes());
    let mut outputs = Outputs::new(&allocate.call1((n_modes,))?, track.is_some())?;
    let mut all = outputs.all(n, n_modes, n_axes)?;
    let mut start = chunks.start;
    if start > n || track.is_some_and(|t| !start.is_multiple_of(sweep.shape()[t])) {
        return Err(PyValueError::new_err(format!("start {start} does not begin a line of the {n}-point sweep")));
    }
    let chunk = chunks.size.max(1);
    let mut carry = Carry::default();
    while start < n {
        let range = start..(start + chunk).min(n);
        let count = range.len();
        if sweep.visits_in_grid_order() {
            let rows = all.points(range.clone(), n_modes, n_axes);
            py.detach(|| workers.install(|| sweep.run_into(range, &mut carry, rows))).map_err(to_py_err)?;
        } else {
            let to = &mut all;
            py.detach(|| {
                let c = workers.install(|| sweep.run(range, &mut carry))?;
                scatter(&c, to, n_modes, n_axes);
                Ok(())
            })
            .map_err(to_py_err)?;
        }
        chunks.done(py, start, count)?;
        start += chunk;
    }
    Ok((sweep.shape().to_vec(), n_modes))
}

/// The core's sweep of `craft` over the grid of `sweep`, built on `workers`.
fn build(
    py: Python<'_>,
    craft: &Craft,
    sweep: &SweepSpec<'_>,
    criterion: Criterion,
    workers: &Workers,
) -> PyResult<Sweep> {
    let (targets, grid) = sweep.grid()?;
    let opts = sweep.portrait_options(criterion)?;
    let desc = craft.description().clone();
    py.detach(|| workers.install(|| Sweep::new(desc, targets, grid, opts))).map_err(to_py_err)
}

/// Points per timed chunk of [`portrait_stages`] and runs per chunk (those of
/// the criterion bench's breakdown).
const STAGE_CHUNK: usize = 20;
const STAGE_REPEATS: usize = 3;

/// The dense route's cost per point and stage over the first `points` points
/// `craft` visits on the grid of `sweep`, on one worker (`Sweep::stage_costs`:
/// chunks of 20 points, each chunk's fastest of three runs): `assembly`,
/// `reduction`, `eigen`, `extraction` in seconds per point, and how many of
/// the points the pipeline solved (`dense`) or left to the general solution
/// (`general`). A bench's breakdown: it does not write the portrait's rows.
#[pyfunction]
pub fn portrait_stages<'py>(
    py: Python<'py>,
    craft: PyRef<'py, Craft>,
    sweep: SweepSpec<'py>,
    criterion: Criterion,
    points: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let workers = Workers::new(Some(1)).map_err(to_py_err)?;
    let sweep = build(py, &craft, &sweep, criterion, &workers)?;
    let range = 0..points.min(sweep.n_points());
    let per = range.len().max(1) as f64;
    let b = py.detach(|| sweep.stage_costs(range, STAGE_CHUNK, STAGE_REPEATS)).map_err(to_py_err)?;
    let out = PyDict::new(py);
    for (name, seconds) in
        [("assembly", b.assembly), ("reduction", b.reduction), ("eigen", b.eigen), ("extraction", b.extraction)]
    {
        out.set_item(name, seconds / per)?;
    }
    out.set_item("dense", b.stats.dense)?;
    out.set_item("general", b.stats.general)?;
    Ok(out)
}
