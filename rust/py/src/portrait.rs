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

/// `name` of `arrays`: a writable C-contiguous array of `len` elements.
fn output<'py, T: numpy::Element>(
    arrays: &Bound<'py, PyAny>,
    name: &str,
    len: usize,
) -> PyResult<PyReadwriteArrayDyn<'py, T>> {
    let mut arr: PyReadwriteArrayDyn<'py, T> = arrays.get_item(name)?.extract()?;
    let got =
        arr.as_slice_mut().map_err(|_| PyValueError::new_err(format!("output {name:?} is not C-contiguous")))?.len();
    if got != len {
        return Err(PyValueError::new_err(format!("output {name:?} has {got} elements, expected {len}")));
    }
    Ok(arr)
}

impl<'py> Outputs<'py> {
    fn new(arrays: &Bound<'py, PyAny>, n: usize, n_modes: usize, n_axes: usize, tracked: bool) -> PyResult<Self> {
        let per = n * n_modes * n_axes;
        Ok(Outputs {
            omega: output(arrays, "omega", n * n_modes)?,
            k: output(arrays, "k", per)?,
            alpha_c: output(arrays, "alpha_c", per)?,
            lfs: output(arrays, "lfs", per)?,
            dominant: output(arrays, "dominant", n * n_axes)?,
            mac: if tracked { Some(output(arrays, "mac", n * n_modes)?) } else { None },
        })
    }

    /// The whole arrays as rows.
    fn all(&mut self) -> PyResult<Rows<'_>> {
        Ok(Rows {
            omega: whole(&mut self.omega)?,
            k: whole(&mut self.k)?,
            alpha_c: whole(&mut self.alpha_c)?,
            lfs: whole(&mut self.lfs)?,
            dominant: whole(&mut self.dominant)?,
            mac: match &mut self.mac {
                Some(m) => whole(m)?,
                None => &mut [],
            },
        })
    }
}

fn whole<'a, T: numpy::Element>(a: &'a mut PyReadwriteArrayDyn<'_, T>) -> PyResult<&'a mut [T]> {
    a.as_slice_mut().map_err(|e| PyValueError::new_err(format!("output array: {e}")))
}

/// The rows of grid points `range` within `all`.
fn rows_of<'a>(all: &'a mut Rows<'_>, range: std::ops::Range<usize>, n_modes: usize, n_axes: usize) -> Rows<'a> {
    let per = n_modes * n_axes;
    let at = |w: usize| range.start * w..range.end * w;
    Rows {
        omega: &mut all.omega[at(n_modes)],
        k: &mut all.k[at(per)],
        alpha_c: &mut all.alpha_c[at(per)],
        lfs: &mut all.lfs[at(per)],
        dominant: &mut all.dominant[at(n_axes)],
        mac: if all.mac.is_empty() { &mut [] } else { &mut all.mac[at(n_modes)] },
    }
}

/// Copy the rows of `chunk` to its grid points in `to` (a sweep visiting out of grid order).
fn scatter(chunk: &Chunk, to: &mut Rows<'_>, n_modes: usize, n_axes: usize) {
    let per = n_modes * n_axes;
    for (p, &g) in chunk.index.iter().enumerate() {
        to.omega[g * n_modes..(g + 1) * n_modes].copy_from_slice(&chunk.omega[p * n_modes..(p + 1) * n_modes]);
        to.k[g * per..(g + 1) * per].copy_from_slice(&chunk.k[p * per..(p + 1) * per]);
        to.alpha_c[g * per..(g + 1) * per].copy_from_slice(&chunk.alpha_c[p * per..(p + 1) * per]);
        to.lfs[g * per..(g + 1) * per].copy_from_slice(&chunk.lfs[p * per..(p + 1) * per]);
        to.dominant[g * n_axes..(g + 1) * n_axes].copy_from_slice(&chunk.dominant[p * n_axes..(p + 1) * n_axes]);
        if !chunk.mac.is_empty() {
            to.mac[g * n_modes..(g + 1) * n_modes].copy_from_slice(&chunk.mac[p * n_modes..(p + 1) * n_modes]);
        }
    }
}

/// Sweep a spacecraft over a parameter grid into the arrays of `allocate(n_modes)`.
///
/// `targets[t]` are the flat parameter indices set to `scales[t]` × the
/// `columns[t]` values (a product grid, or explicit points when `points`).
/// `allocate(n_modes)` returns a mapping of C-contiguous arrays flat over the
/// grid: `omega` (n_points, n_modes), `k`, `alpha_c` (float) and `lfs` (bool)
/// (n_points, n_modes, n_axes), `dominant` (int64, (n_points, n_axes)) and, when
/// tracking, `mac` (n_points, n_modes). `done(start, count)` is called after
/// every chunk. Returns the grid shape and the number of modes.
#[pyfunction]
#[pyo3(signature = (translation, kinds, offsets, params, targets, scales, names, columns, points, axes, allocate, done,
    *, f = 1.0, reference_time = 1.0, track = None, mac_min = 0.8, cluster_tol = 1e-9,
    chunk = 2048, threads = None, solver = "auto"))]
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
) -> PyResult<(Vec<usize>, usize)> {
    let desc = description(translation, kinds, offsets, params)?;
    let (targets, grid) = sweep_grid(names, targets, scales, columns, points)?;
    let n_axes = axes.len();
    let solver = Solver::parse(solver).map_err(to_py_err)?;
    let opts = PortraitOptions { axes, f, reference_time, track, mac_min, modal: modal_options(cluster_tol)?, solver };
    let workers = Workers::new(threads).map_err(to_py_err)?;
    let sweep = py.detach(|| workers.install(|| Sweep::new(desc, targets, grid, opts))).map_err(to_py_err)?;
    let (n, n_modes) = (sweep.n_points(), sweep.n_modes());
    let mut outputs = Outputs::new(&allocate.call1((n_modes,))?, n, n_modes, n_axes, track.is_some())?;
    let mut all = outputs.all()?;
    let chunk = chunk.max(1);
    let mut carry = Carry::default();
    let mut start = 0;
    while start < n {
        let range = start..(start + chunk).min(n);
        let count = range.len();
        if sweep.visits_in_grid_order() {
            let rows = rows_of(&mut all, range.clone(), n_modes, n_axes);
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
