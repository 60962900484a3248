//! Binding of `flexcraft_core::portrait`: the sweep runs chunk by chunk with the
//! GIL released; between chunks the results go to a Python `sink(start, chunk)`
//! (which stores them and reports progress) and Ctrl-C is checked.

use crate::convert::{description, modal_options, sweep_grid};
use crate::errors::to_py_err;
use flexcraft_core::portrait::{Carry, Chunk, PortraitOptions, Sweep, Workers};
use flexcraft_core::structured::Solver;
use numpy::{IntoPyArray, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn as_i64(v: &[usize]) -> Vec<i64> {
    v.iter().map(|&x| x as i64).collect()
}

fn chunk_dict<'py>(py: Python<'py>, c: Chunk, n_modes: usize, n_axes: usize) -> PyResult<Bound<'py, PyDict>> {
    let n = c.index.len();
    let out = PyDict::new(py);
    out.set_item("index", as_i64(&c.index).into_pyarray(py))?;
    out.set_item("omega", c.omega.into_pyarray(py).reshape([n, n_modes])?)?;
    out.set_item("k", c.k.into_pyarray(py).reshape([n, n_modes, n_axes])?)?;
    out.set_item("alpha_c", c.alpha_c.into_pyarray(py).reshape([n, n_modes, n_axes])?)?;
    out.set_item("lfs", c.lfs.into_pyarray(py).reshape([n, n_modes, n_axes])?)?;
    out.set_item("dominant", as_i64(&c.dominant).into_pyarray(py).reshape([n, n_axes])?)?;
    if c.mac.is_empty() {
        out.set_item("mac", py.None())?;
    } else {
        out.set_item("mac", c.mac.into_pyarray(py).reshape([n, n_modes])?)?;
    }
    Ok(out)
}

/// Sweep a spacecraft over a parameter grid, handing each chunk to `sink`.
///
/// `targets[t]` are the flat parameter indices set to `scales[t]` × the
/// `columns[t]` values (a product grid, or explicit points when `points`).
/// Returns the grid shape and the number of modes.
#[pyfunction]
#[pyo3(signature = (translation, kinds, offsets, params, targets, scales, names, columns, points, axes, sink,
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
    sink: Bound<'py, PyAny>,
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
    let chunk = chunk.max(1);
    let mut carry = Carry::default();
    let mut start = 0;
    while start < n {
        let range = start..(start + chunk).min(n);
        let result = py.detach(|| workers.install(|| sweep.run(range, &mut carry))).map_err(to_py_err)?;
        sink.call1((start, chunk_dict(py, result, n_modes, n_axes)?))?;
        py.check_signals()?;
        start += chunk;
    }
    Ok((sweep.shape().to_vec(), n_modes))
}
