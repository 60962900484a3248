//! Binding of `flexcraft_core::portrait::refine`: zeros on segments and minima on
//! two-piece paths, batched, in chunks with the GIL released and Ctrl-C checked
//! between them.

use crate::convert::{Criterion, SweepSpec};
use crate::craft::Craft;
use crate::errors::{to_py_err, ModelError};
use flexcraft_core::portrait::refine::{Follow, MinimumTask, Quantity, RootTask, Value};
use flexcraft_core::portrait::{Grid, Sweep, Workers};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::prelude::*;

/// Tasks per chunk between Ctrl-C checks.
const CHUNK: usize = 1024;

fn quantity(name: &str, rank: usize, axis: usize) -> PyResult<Quantity> {
    Ok(match name {
        "lfs" => Quantity::LfsMargin { axis },
        "significance" => Quantity::Significance { rank, axis },
        "dominant" => Quantity::Dominance { rank, axis },
        "omega" => Quantity::Mode { rank, value: Value::Omega, axis },
        "k" => Quantity::Mode { rank, value: Value::K, axis },
        "alpha_c" => Quantity::Mode { rank, value: Value::AlphaC, axis },
        "gap" => Quantity::Gap { rank },
        other => {
            return Err(ModelError::new_err((
                "quantity",
                format!("must be lfs, significance, dominant, omega, k, alpha_c or gap, got {other:?}"),
            )))
        }
    })
}

/// Positions (m,), values (m,) and the number of solves of a batch.
type Refined<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, usize);

/// `flexcraft._native.RefineTasks`: a batch of refinements, each between grid
/// points of a sweep.
///
/// `what = "roots"`: `points` (m, 2, n_paths) are segments (start, end); the
/// zero of the quantity at t ∈ [0, 1] (NaN when the ends do not bracket one).
/// `what = "minima"`: `points` (m, 3, n_paths) are (lo, at, hi); the minimum at
/// s ∈ [−1, 1] (s < 0 towards lo), started from the quantity's values `ends`
/// (m, 2) at lo and hi when given. `ranks` (m,): the mode (frequency rank at the
/// segment's start, or at `at`); `tol` (m,): the tolerance in t or s. `follow`:
/// "frequency" or "shapes".
#[derive(FromPyObject)]
pub struct RefineTasks<'py> {
    #[pyo3(attribute)]
    what: String,
    #[pyo3(attribute)]
    points: PyReadonlyArray3<'py, f64>,
    #[pyo3(attribute)]
    quantity: String,
    #[pyo3(attribute)]
    ranks: PyReadonlyArray1<'py, i64>,
    #[pyo3(attribute)]
    tol: PyReadonlyArray1<'py, f64>,
    #[pyo3(attribute)]
    ends: Option<PyReadonlyArray2<'py, f64>>,
    #[pyo3(attribute)]
    follow: String,
}

/// Refine `tasks` on `craft` between points of `sweep` (its paths and modal
/// options; its grid is not used), the quantity taken on `criterion`'s one
/// axis. Returns (position (m,), value (m,), solves).
#[pyfunction]
#[pyo3(signature = (craft, sweep, criterion, tasks, *, threads = None))]
pub fn refine<'py>(
    py: Python<'py>,
    craft: PyRef<'py, Craft>,
    sweep: SweepSpec<'py>,
    criterion: Criterion,
    tasks: RefineTasks<'py>,
    threads: Option<usize>,
) -> PyResult<Refined<'py>> {
    let RefineTasks { what, points, quantity: quantity_name, ranks, tol, ends, follow } = tasks;
    let pts = points.as_array();
    let (m, parts, n) = pts.dim();
    let want = match what.as_str() {
        "roots" => 2,
        "minima" => 3,
        other => return Err(ModelError::new_err(("what", format!("must be 'roots' or 'minima', got {other:?}")))),
    };
    let axis = match criterion.axes[..] {
        [a] => a,
        _ => return Err(ModelError::new_err(("axis", "a refinement takes its quantity on one control axis"))),
    };
    let (ranks, tol) = (ranks.as_array(), tol.as_array());
    let ends = ends.map(|e| e.as_array().to_owned());
    if ends.as_ref().is_some_and(|e| e.dim() != (m, 2)) {
        return Err(ModelError::new_err(("ends", format!("need ({m}, 2) values at lo and hi"))));
    }
    let (targets, _) = sweep.grid()?;
    if parts != want || n != targets.len() || ranks.len() != m || tol.len() != m {
        return Err(ModelError::new_err((
            "points",
            format!("need ({m}, {want}, {}) points and {m} ranks and tolerances", targets.len()),
        )));
    }
    let follow = match follow.as_str() {
        "frequency" => Follow::Frequency,
        "shapes" => Follow::Shapes,
        other => {
            return Err(ModelError::new_err(("follow", format!("must be 'frequency' or 'shapes', got {other:?}"))))
        }
    };
    let row = |i: usize, p: usize| pts.slice(numpy::ndarray::s![i, p, ..]).to_vec();
    let quantities = (0..m)
        .map(|i| {
            let rank = usize::try_from(ranks[i]).map_err(|_| ModelError::new_err(("ranks", "must be >= 0")))?;
            quantity(&quantity_name, rank, axis)
        })
        .collect::<PyResult<Vec<_>>>()?;
    // A one-point grid (the first task's first point): the sweep only serves its solves.
    let columns: Vec<Vec<f64>> = (0..n).map(|j| vec![if m > 0 { pts[[0, 0, j]] } else { 0.0 }]).collect();
    let mut opts = sweep.portrait_options(criterion)?;
    opts.track = (follow == Follow::Shapes).then_some(0);
    let desc = craft.description().clone();
    let workers = Workers::new(threads).map_err(to_py_err)?;
    let sweep =
        py.detach(|| workers.install(|| Sweep::new(desc, targets, Grid::Points(columns), opts))).map_err(to_py_err)?;
    let (mut position, mut value, mut solves) = (Vec::with_capacity(m), Vec::with_capacity(m), 0);
    for start in (0..m).step_by(CHUNK) {
        let range = start..(start + CHUNK).min(m);
        let found = if want == 2 {
            let tasks: Vec<RootTask> = range
                .map(|i| RootTask { start: row(i, 0), end: row(i, 1), quantity: quantities[i], tol: tol[i] })
                .collect();
            py.detach(|| workers.install(|| sweep.roots(&tasks, follow)))
        } else {
            let tasks: Vec<MinimumTask> = range
                .map(|i| MinimumTask {
                    lo: row(i, 0),
                    at: row(i, 1),
                    hi: row(i, 2),
                    quantity: quantities[i],
                    tol: tol[i],
                    ends: ends.as_ref().map(|e| (e[[i, 0]], e[[i, 1]])),
                })
                .collect();
            py.detach(|| workers.install(|| sweep.minima(&tasks, follow)))
        }
        .map_err(to_py_err)?;
        for l in found {
            position.push(l.position);
            value.push(l.value);
            solves += l.solves;
        }
        py.check_signals()?;
    }
    Ok((position.into_pyarray(py), value.into_pyarray(py), solves))
}
