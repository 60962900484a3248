//! Binding of `flexcraft_core::modal` and `flexcraft_core::assembly`.

use crate::convert::{matrix, modal_options};
use crate::craft::Craft;
use crate::errors::to_py_err;
use flexcraft_core::assembly;
use flexcraft_core::modal::ModalSolution;
use nalgebra::DMatrix;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Lagrange model (mass, stiffness, labels, n_rigid) in raw or condensed coordinates.
#[pyfunction]
#[pyo3(signature = (craft, condensed = false))]
pub fn lagrange_model<'py>(py: Python<'py>, craft: PyRef<'py, Craft>, condensed: bool) -> PyResult<Bound<'py, PyDict>> {
    let desc = craft.description();
    let model = py
        .detach(|| if condensed { assembly::condensed_model(desc) } else { assembly::lagrange_model(desc) })
        .map_err(to_py_err)?;
    let out = PyDict::new(py);
    out.set_item("mass", matrix(py, &model.mass))?;
    out.set_item("stiffness", matrix(py, &model.stiffness))?;
    out.set_item("input", matrix(py, &model.input))?;
    out.set_item("labels", model.labels)?;
    out.set_item("n_rigid", model.n_rigid)?;
    Ok(out)
}

/// The three-axis modal solution and the three single-axis models, in one solve.
#[pyfunction]
#[pyo3(signature = (craft, cluster_tol = 1e-9))]
pub fn modal<'py>(py: Python<'py>, craft: PyRef<'py, Craft>, cluster_tol: f64) -> PyResult<Bound<'py, PyDict>> {
    let desc = craft.description();
    let opts = modal_options(cluster_tol)?;
    let sol = py.detach(|| ModalSolution::compute(desc, &opts)).map_err(to_py_err)?;
    solution_dict(py, &sol)
}

/// The dictionary every modal binding returns: the three-axis solution and the
/// three single-axis models.
pub fn solution_dict<'py>(py: Python<'py>, sol: &ModalSolution) -> PyResult<Bound<'py, PyDict>> {
    let axes: Vec<_> = (0..3).map(|a| sol.axis(a)).collect();
    let rows = |f: &dyn Fn(usize) -> Vec<f64>| {
        let n = f(0).len();
        DMatrix::from_fn(3, n, |r, c| f(r)[c])
    };
    let out = PyDict::new(py);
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
