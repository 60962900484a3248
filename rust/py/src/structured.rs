//! Binding of `flexcraft_core::structured`: the modal solution by a chosen
//! eigen-solver route, returned in the same dictionary as `modal`.

use crate::convert::modal_options;
use crate::craft::Craft;
use crate::errors::to_py_err;
use crate::modal::solution_dict;
use flexcraft_core::structured::{self, ElementCache, RouteFeatures, Solver, StructuredOptions};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The three-axis modal solution by `solver` ("auto", "dense", "structured");
/// `shapes=False` skips the mode shapes (an empty (0, n_modes) array).
#[pyfunction]
#[pyo3(signature = (craft, cluster_tol = 1e-9, solver = "auto", shapes = true))]
pub fn structured_modal<'py>(
    py: Python<'py>,
    craft: PyRef<'py, Craft>,
    cluster_tol: f64,
    solver: &str,
    shapes: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let desc = craft.description();
    let solver = Solver::parse(solver).map_err(to_py_err)?;
    let opts = StructuredOptions { modal: modal_options(cluster_tol)?, shapes };
    let (sol, route) =
        py.detach(|| structured::solve(desc, &opts, solver, &mut ElementCache::new())).map_err(to_py_err)?;
    let out = solution_dict(py, &sol)?;
    out.set_item("solver", if route == Solver::Dense { "dense" } else { "structured" })?;
    Ok(out)
}

/// The cost model's predicted seconds per solution (dense, structured) on one
/// thread: of a portrait point whose sweep leaves every element alone
/// (`sweep=True`, the structured roots continued along a line) or of one
/// modal solution. `solver="auto"` takes the cheaper.
#[pyfunction]
#[pyo3(signature = (craft, sweep = true))]
pub fn route_costs(craft: PyRef<'_, Craft>, sweep: bool) -> (f64, f64) {
    let desc = craft.description();
    let f = if sweep { RouteFeatures::sweep(desc, &[]) } else { RouteFeatures::single(desc) };
    (f.dense_cost(), f.structured_cost())
}
