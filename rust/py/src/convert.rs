//! Crossing the boundary: the flat description in, numpy arrays out.

use crate::errors::{to_py_err, ModelError};
use flexcraft_core::modal::ModalOptions;
use flexcraft_core::portrait::{Grid, Target};
use flexcraft_core::{Description, ElementKind, Translation};
use nalgebra::DMatrix;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;

/// Build and check a core description from the arrays `Spacecraft.flatten()` makes.
pub fn description(
    translation: &str,
    kinds: Vec<String>,
    offsets: PyReadonlyArray1<'_, i64>,
    params: PyReadonlyArray1<'_, f64>,
) -> PyResult<Description> {
    let translation = Translation::parse(translation).map_err(to_py_err)?;
    let kinds = kinds.iter().map(|k| ElementKind::parse(k)).collect::<Result<Vec<_>, _>>().map_err(to_py_err)?;
    let offsets =
        offsets.as_array().iter().map(|&o| usize::try_from(o)).collect::<Result<Vec<_>, _>>().map_err(|_| {
            to_py_err(flexcraft_core::CoreError::InvalidDescription { reason: "offsets must be non-negative".into() })
        })?;
    let params = params.as_array().to_vec();
    Description::new(translation, kinds, offsets, params).map_err(to_py_err)
}

/// The modal options of every binding that solves modes, `cluster_tol` checked.
pub fn modal_options(cluster_tol: f64) -> PyResult<ModalOptions> {
    if !(0.0..1.0).contains(&cluster_tol) {
        return Err(ModelError::new_err(("cluster_tol", format!("must be in [0, 1), got {cluster_tol}"))));
    }
    Ok(ModalOptions { cluster_tol })
}

/// A row-major numpy copy of a matrix.
pub fn matrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(r, c)| m[(r, c)]).into_pyarray(py)
}

/// The swept parameters and their grid from the arrays `portrait.py` builds:
/// per swept path its name, flat indices and scales, and its value column;
/// `points` makes the columns explicit points instead of a product grid.
pub fn sweep_grid(
    names: Vec<String>,
    targets: Vec<Vec<usize>>,
    scales: Vec<Vec<f64>>,
    columns: Vec<Vec<f64>>,
    points: bool,
) -> PyResult<(Vec<Target>, Grid)> {
    if names.len() != targets.len() || scales.len() != targets.len() {
        return Err(crate::errors::ModelError::new_err(("sweeps", "one name and scale list per swept parameter")));
    }
    let targets = names
        .into_iter()
        .zip(targets)
        .zip(scales)
        .map(|((name, indices), scales)| Target { name, indices, scales })
        .collect();
    Ok((targets, if points { Grid::Points(columns) } else { Grid::Product(columns) }))
}
