//! The one mapping from core errors to `flexcraft.errors` classes. The `match`
//! has no wildcard: a new core variant cannot go unmapped.

use flexcraft_core::CoreError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

pyo3::import_exception!(flexcraft.errors, ModelError);
pyo3::import_exception!(flexcraft.errors, SolverError);
pyo3::import_exception!(flexcraft.errors, ConditioningError);

/// Convert a core error into the matching Python exception.
pub fn to_py_err(err: CoreError) -> PyErr {
    let message = err.to_string();
    match err {
        CoreError::InvalidParameter { path, reason } | CoreError::Degenerate { path, reason } => {
            ModelError::new_err((path, reason))
        }
        CoreError::InvalidDescription { .. } => ModelError::new_err((None::<String>, message)),
        CoreError::NotPositiveDefinite { .. } | CoreError::NoConvergence { .. } => SolverError::new_err(message),
        CoreError::IllConditioned { .. } => ConditioningError::new_err(message),
        CoreError::AtPoint { source, index, values } => at_point(to_py_err(*source), index, values),
    }
}

/// `err` marked as the error of one sweep point (`FlexcraftError._at_point`):
/// `err.grid_index` and `err.point` (swept name → value) travel as data.
fn at_point(err: PyErr, index: usize, values: Vec<(String, f64)>) -> PyErr {
    Python::attach(|py| {
        let point = PyDict::new(py);
        for (name, v) in values {
            if let Err(e) = point.set_item(name, v) {
                return e;
            }
        }
        match err.value(py).call_method1("_at_point", (index, point)) {
            Ok(_) => err,
            Err(e) => e,
        }
    })
}
