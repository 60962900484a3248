//! Crossing the boundary: the Python option objects in (read by attribute),
//! numpy arrays out.

use crate::errors::{to_py_err, ModelError};
use flexcraft_core::modal::ModalOptions;
use flexcraft_core::portrait::{Grid, PortraitOptions, Target};
use flexcraft_core::structured::Solver;
use nalgebra::DMatrix;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;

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

/// `flexcraft._sweep.SweepSpec`: the swept paths (flat indices and scales of
/// each), their value columns (a product grid, or explicit points), the tracked
/// grid axis and the modal options of every point.
#[derive(FromPyObject)]
pub struct SweepSpec<'py> {
    #[pyo3(attribute)]
    paths: Vec<String>,
    #[pyo3(attribute)]
    indices: Vec<Vec<usize>>,
    #[pyo3(attribute)]
    scales: Vec<Vec<f64>>,
    #[pyo3(attribute)]
    columns: Vec<PyReadonlyArray1<'py, f64>>,
    #[pyo3(attribute)]
    points: bool,
    #[pyo3(attribute)]
    pub track: Option<usize>,
    #[pyo3(attribute)]
    mac_min: f64,
    #[pyo3(attribute)]
    cluster_tol: f64,
    #[pyo3(attribute)]
    solver: String,
}

impl SweepSpec<'_> {
    /// The swept parameters and their grid.
    pub fn grid(&self) -> PyResult<(Vec<Target>, Grid)> {
        let n = self.paths.len();
        if self.indices.len() != n || self.scales.len() != n || self.columns.len() != n {
            return Err(ModelError::new_err(("sweeps", "one index list, scale list and column per swept path")));
        }
        let targets = self
            .paths
            .iter()
            .zip(&self.indices)
            .zip(&self.scales)
            .map(|((name, indices), scales)| Target {
                name: name.clone(),
                indices: indices.clone(),
                scales: scales.clone(),
            })
            .collect();
        let columns = self.columns.iter().map(|c| c.as_array().to_vec()).collect();
        Ok((targets, if self.points { Grid::Points(columns) } else { Grid::Product(columns) }))
    }

    /// The sweep's modal options, `cluster_tol` checked.
    pub fn modal(&self) -> PyResult<ModalOptions> {
        modal_options(self.cluster_tol)
    }

    /// The portrait options of this sweep reporting `criterion`.
    pub fn portrait_options(&self, criterion: Criterion) -> PyResult<PortraitOptions> {
        Ok(PortraitOptions {
            axes: criterion.axes,
            f: criterion.f,
            reference_time: criterion.reference_time,
            track: self.track,
            mac_min: self.mac_min,
            modal: self.modal()?,
            solver: Solver::parse(&self.solver).map_err(to_py_err)?,
        })
    }
}

/// `flexcraft._native.Criterion`: what every portrait point reports, per
/// control axis (0, 1, 2 = x, y, z): k, α_c = f k/ω² (f in rad/s²) and the LFS
/// flags of the reference time (s).
#[derive(FromPyObject)]
pub struct Criterion {
    #[pyo3(attribute)]
    pub axes: Vec<usize>,
    #[pyo3(attribute)]
    pub f: f64,
    #[pyo3(attribute)]
    pub reference_time: f64,
}

/// `flexcraft._native.Chunks`: how a long sweep runs: `size` points per chunk,
/// `done(start, count)` (when given) and a Ctrl-C check after each, `threads`
/// workers (None: one per core), from visiting position `start` on.
#[derive(FromPyObject)]
pub struct Chunks<'py> {
    #[pyo3(attribute)]
    done: Option<Bound<'py, PyAny>>,
    #[pyo3(attribute)]
    pub size: usize,
    #[pyo3(attribute)]
    pub threads: Option<usize>,
    #[pyo3(attribute)]
    pub start: usize,
}

impl Chunks<'_> {
    /// Report the chunk of `count` points from `start`, and let Ctrl-C interrupt.
    pub fn done(&self, py: Python<'_>, start: usize, count: usize) -> PyResult<()> {
        if let Some(done) = &self.done {
            done.call1((start, count))?;
        }
        py.check_signals()
    }
}
