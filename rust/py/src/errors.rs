//! The one mapping from core errors to `flexcraft.errors` classes. The `match`
//! has no wildcard: a new core variant cannot go unmapped.

use flexcraft_core::CoreError;
use pyo3::PyErr;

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
    }
}
