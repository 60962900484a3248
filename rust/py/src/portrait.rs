//! Binding of `flexcraft_core::portrait`: the sweep runs chunk by chunk with the
//! GIL released, writing into output arrays the caller allocates once the number
//! of modes is known; between chunks a Python `done(start, count)` reports
//! progress and Ctrl-C is checked.

use crate::convert::{description, modal_options, sweep_grid};
use crate::errors::to_py_err;
use flexcraft_core::portrait::{Carry, Chunk, PortraitOptions, Rows, Sweep, Workers};
use flexcraft_core::structured::Solver;
use numpy::{PyReadonlyArray1, PyReadwriteArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The caller's output arrays, flat over the grid (row-major grid index first).
struct Outputs<'py> {
    omega: PyReadwriteArrayDyn<'py, f64>,
    k: PyReadwriteArrayDyn<'py, f64>,
    alpha_c: PyReadwriteArrayDyn<'py, f64>,
    lfs: PyReadwriteArrayDyn<'py, bool>,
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

/// Sweep a spacecraft over a parameter grid into the arrays of `allocate(n_modes)`.
///
/// `targets[t]` are the flat parameter indices set to `scales[t]` × the
/// `columns[t]` values (a product grid, or explicit points when `points`).
/// `allocate(n_modes)` returns a mapping of C-contiguous arrays flat over the
/// grid: `omega` (n_points, n_modes), `k`, `alpha_c` (float) and `lfs` (bool)
/// (n_points, n_modes, n_axes), `dominant` (int64, (n_points, n_axes)) and, when
/// tracking, `mac` (n_points, n_modes). `done(start, count)` is called after
/// every chunk. `start` skips the points visited before it (a resumed run; with
/// tracking it must begin a tracked line). Returns the grid shape and the number
/// of modes.
#[pyfunction]
#[pyo3(signature = (translation, kinds, offsets, params, targets, scales, names, columns, points, axes, allocate, done,
    *, f = 1.0, reference_time = 1.0, track = None, mac_min = 0.8, cluster_tol = 1e-9,
    chunk = 2048, threads = None, solver = "auto", start = 0))]
#[allow(clippy::too_many_arguments)]
pub fn portrait<'py>(
    py: Python<'py>,
    translation: &str,
    kinds: Vec<String>,
    offsets: PyReadonlyArray1<'py, i64>,
    params: PyReadonlyArray1<'py, f64>,
    targets: Vec<Vec<usize>>,
    scales: Vec<Vec<f64>>,
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
    points: bool,
    axes: Vec<usize>,
    allocate: Bound<'py, PyAny>,
    done: Bound<'py, PyAny>,
    f: f64,
    reference_time: f64,
    track: Option<usize>,
    mac_min: f64,
    cluster_tol: f64,
    chunk: usize,
    threads: Option<usize>,
    solver: &str,
    start: usize,
) -> PyResult<(Vec<usize>, usize)> {
    let desc = description(translation, kinds, offsets, params)?;
    let (targets, grid) = sweep_grid(names, targets, scales, columns, points)?;
    let n_axes = axes.len();
    let solver = Solver::parse(solver).map_err(to_py_err)?;
    let opts = PortraitOptions { axes, f, reference_time, track, mac_min, modal: modal_options(cluster_tol)?, solver };
    let workers = Workers::new(threads).map_err(to_py_err)?;
    let sweep = py.detach(|| workers.install(|| Sweep::new(desc, targets, grid, opts))).map_err(to_py_err)?;
    let (n, n_modes) = (sweep.n_points(), sweep.n_modes());
    let mut outputs = Outputs::new(&allocate.call1((n_modes,))?, track.is_some())?;
    let mut all = outputs.all(n, n_modes, n_axes)?;
    if start > n || track.is_some_and(|t| !start.is_multiple_of(sweep.shape()[t])) {
        return Err(PyValueError::new_err(format!("start {start} does not begin a line of the {n}-point sweep")));
    }
    let chunk = chunk.max(1);
    let mut carry = Carry::default();
    let mut start = start;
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
        done.call1((start, count))?;
        py.check_signals()?;
        start += chunk;
    }
    Ok((sweep.shape().to_vec(), n_modes))
}
