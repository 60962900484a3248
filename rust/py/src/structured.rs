//! Binding of `flexcraft_core::structured`: the modal solution by a chosen
//! eigen-solver route, returned in the same dictionary as `modal`.

use crate::convert::{description, matrix};
use crate::errors::{to_py_err, ModelError};
use flexcraft_core::modal::ModalOptions;
use flexcraft_core::structured::{self, ElementCache, Solver, StructuredOptions};
use nalgebra::DMatrix;
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The three-axis modal solution by `solver` ("auto", "dense", "structured");
/// `shapes=False` skips the mode shapes (an empty (0, n_modes) array).
#[pyfunction]
#[pyo3(signature = (translation, kinds, offsets, params, cluster_tol = 1e-9, solver = "auto", shapes = true))]
#[allow(clippy::too_many_arguments)]
pub fn structured_modal<'py>(
    py: Python<'py>,
    translation: &str,
    kinds: Vec<String>,
    offsets: PyReadonlyArray1<'py, i64>,
    params: PyReadonlyArray1<'py, f64>,
    cluster_tol: f64,
    solver: &str,
    shapes: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let desc = description(translation, kinds, offsets, params)?;
    if !(cluster_tol >= 0.0 && cluster_tol < 1.0) {
        return Err(ModelError::new_err(("cluster_tol", format!("must be in [0, 1), got {cluster_tol}"))));
    }
    let route = Solver::parse(solver).map_err(to_py_err)?.resolve(&desc);
    let opts = StructuredOptions { modal: ModalOptions { cluster_tol }, shapes };
    let sol = py
        .detach(|| structured::solve(&desc, &opts, route, &mut ElementCache::new()))
        .map_err(to_py_err)?;
    let axes: Vec<_> = (0..3).map(|a| sol.axis(a)).collect();
    let rows = |f: &dyn Fn(usize) -> Vec<f64>| {
        let n = f(0).len();
        DMatrix::from_fn(3, n, |r, c| f(r)[c])
    };
    let out = PyDict::new(py);
    out.set_item("solver", if route == Solver::Dense { "dense" } else { "structured" })?;
    out.set_item("omega", sol.omega.clone().into_pyarray(py))?;
    out.set_item("participation", matrix(py, &sol.participation))?;
    out.set_item("mechanisms", matrix(py, &sol.mechanisms))?;
    out.set_item("inertia", matrix(py, &DMatrix::from_fn(3, 3, |r, c| sol.inertia[(r, c)])))?;
    out.set_item("inertia_inv", matrix(py, &DMatrix::from_fn(3, 3, |r, c| sol.inertia_inv[(r, c)])))?;
    let clusters: Vec<(usize, usize)> = sol.clusters.iter().map(|c| (c.start, c.end)).collect();
    out.set_item("clusters", clusters)?;
    out.set_item("shapes", matrix(py, &sol.shapes))?;
    out.set_item("axis_inertia", axes.iter().map(|a| a.inertia).collect::<Vec<_>>().into_pyarray(py))?;
    out.set_item("axis_k", matrix(py, &rows(&|a| axes[a].k.clone())))?;
    out.set_item("axis_participation", matrix(py, &rows(&|a| axes[a].participation.clone())))?;
    out.set_item("axis_mechanism_k", matrix(py, &rows(&|a| axes[a].mechanism_k.clone())))?;
    Ok(out)
}
