//! Binding of `flexcraft_core::phase` (exact propagation) and
//! `flexcraft_core::control` (native closed-loop laws).
//!
//! A plant crosses as `(rigid (m, m), omega (n,), zeta (n,), input (n, m),
//! output (n, m))`; laws as a list of `(kind, params)` per axis.

use crate::errors::{to_py_err, ModelError};
use flexcraft_core::control::{self, AxisLaw, Carry, RunOptions};
use flexcraft_core::phase::{self, EventOptions, Plant};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

type PlantArrays<'py> = (
    PyReadonlyArray2<'py, f64>,
    PyReadonlyArray1<'py, f64>,
    PyReadonlyArray1<'py, f64>,
    PyReadonlyArray2<'py, f64>,
    PyReadonlyArray2<'py, f64>,
);

fn flat2(a: &PyReadonlyArray2<'_, f64>) -> Vec<f64> {
    a.as_array().iter().copied().collect()
}

fn plant(p: &PlantArrays<'_>) -> PyResult<Plant> {
    let (rigid, omega, zeta, input, output) = p;
    let (r, i, o) = (rigid.as_array().dim(), input.as_array().dim(), output.as_array().dim());
    let m = r.0;
    if r.1 != m || i.1 != m || o.1 != m {
        return Err(ModelError::new_err((
            "plant",
            format!("rigid must be (m, m) and input, output (n, m); got {r:?}, {i:?}, {o:?}"),
        )));
    }
    Plant::new(m, flat2(rigid), omega.as_array().to_vec(), zeta.as_array().to_vec(), flat2(input), flat2(output))
        .map_err(to_py_err)
}

fn rows<'py>(py: Python<'py>, values: Vec<f64>, width: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = values.len().checked_div(width).unwrap_or(0);
    Array2::from_shape_vec((n, width), values)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| ModelError::new_err((None::<String>, e.to_string())))
}

/// Exact propagation through intervals `dt` of constant `torques` (n_int, m):
/// the sensor at every boundary and the final state.
#[pyfunction]
pub fn phase_propagate<'py>(
    py: Python<'py>,
    plant_arrays: PlantArrays<'py>,
    x0: PyReadonlyArray1<'py, f64>,
    torques: PyReadonlyArray2<'py, f64>,
    dt: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = plant(&plant_arrays)?;
    let (x0, tq, dt) = (x0.as_array().to_vec(), flat2(&torques), dt.as_array().to_vec());
    let out = py.detach(|| phase::propagate(&p, &x0, &tq, &dt)).map_err(to_py_err)?;
    let d = PyDict::new(py);
    d.set_item("attitude", rows(py, out.attitude, p.axes)?)?;
    d.set_item("rate", rows(py, out.rate, p.axes)?)?;
    d.set_item("state", out.state.into_pyarray(py))?;
    Ok(d)
}

/// Full states (n_t, 2m + 2n) at sorted `t_eval` over segments `bounds` of
/// constant `torques` (n_seg, m).
#[pyfunction]
pub fn phase_sample<'py>(
    py: Python<'py>,
    plant_arrays: PlantArrays<'py>,
    x0: PyReadonlyArray1<'py, f64>,
    bounds: PyReadonlyArray1<'py, f64>,
    torques: PyReadonlyArray2<'py, f64>,
    t_eval: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let p = plant(&plant_arrays)?;
    let (x0, b, tq, te) =
        (x0.as_array().to_vec(), bounds.as_array().to_vec(), flat2(&torques), t_eval.as_array().to_vec());
    let out = py.detach(|| phase::sample(&p, &x0, &b, &tq, &te)).map_err(to_py_err)?;
    rows(py, out, p.state_len())
}

/// A piecewise-constant torque history: `(bounds (n_seg + 1,), torques (n_seg, m),
/// sensor attitude at the bounds (n_seg + 1, m), sample times (n_t,))`.
type Segments<'py> =
    (PyReadonlyArray1<'py, f64>, PyReadonlyArray2<'py, f64>, PyReadonlyArray2<'py, f64>, PyReadonlyArray1<'py, f64>);

/// What a simulation reports at the full `states` (n_t, 2m + 2n): `alpha`,
/// `rate` (n_t, m), `modal`, `modal_rate` (n_t, n, m), `energy` (n_t,); with
/// `segments`, also `torque` (n_t, m), `work` (n_t,) and `impulse` (m,).
#[pyfunction]
#[pyo3(signature = (plant_arrays, states, segments = None))]
pub fn phase_outputs<'py>(
    py: Python<'py>,
    plant_arrays: PlantArrays<'py>,
    states: PyReadonlyArray2<'py, f64>,
    segments: Option<Segments<'py>>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = plant(&plant_arrays)?;
    let (m, n) = (p.axes, p.n_modes());
    if states.as_array().ncols() != p.state_len() {
        return Err(ModelError::new_err((
            "states",
            format!("must have {} columns, got {}", p.state_len(), states.as_array().ncols()),
        )));
    }
    let x = flat2(&states);
    let out = py.detach(|| phase::sample_outputs(&p, &x)).map_err(to_py_err)?;
    let rows_n = out.energy.len();
    let cube = |v: Vec<f64>| {
        Array3::from_shape_vec((rows_n, n, m), v)
            .map(|a| a.into_pyarray(py))
            .map_err(|e| ModelError::new_err((None::<String>, e.to_string())))
    };
    let d = PyDict::new(py);
    if let Some((bounds, torques, bound_att, t_eval)) = segments {
        let (b, tq, ab, te) =
            (bounds.as_array().to_vec(), flat2(&torques), flat2(&bound_att), t_eval.as_array().to_vec());
        let w = py.detach(|| phase::segment_work(m, &b, &tq, &ab, &te, &out.attitude)).map_err(to_py_err)?;
        d.set_item("torque", rows(py, w.torque, m)?)?;
        d.set_item("work", w.work.into_pyarray(py))?;
        d.set_item("impulse", w.impulse.into_pyarray(py))?;
    }
    d.set_item("alpha", rows(py, out.attitude, m)?)?;
    d.set_item("rate", rows(py, out.rate, m)?)?;
    d.set_item("modal", cube(out.modal)?)?;
    d.set_item("modal_rate", cube(out.modal_rate)?)?;
    d.set_item("energy", out.energy.into_pyarray(py))?;
    Ok(d)
}

pub(crate) fn axis_law(kind: &str, v: &[f64]) -> PyResult<AxisLaw> {
    let need = |n: usize| -> PyResult<()> {
        if v.len() == n {
            Ok(())
        } else {
            Err(ModelError::new_err(("law", format!("{kind} takes {n} parameters, got {}", v.len()))))
        }
    };
    match kind {
        "relay" => {
            need(5)?;
            Ok(AxisLaw::Relay { torque: v[0], deadband: v[1], hysteresis: v[2], lead: v[3], min_on: v[4] })
        }
        "pwpf" => {
            need(7)?;
            Ok(AxisLaw::Pwpf { torque: v[0], kp: v[1], kd: v[2], gain: v[3], time_constant: v[4], on: v[5], off: v[6] })
        }
        _ => Err(ModelError::new_err(("law", format!("unknown native law {kind:?} (relay or pwpf)")))),
    }
}

/// A closed-loop run's carry across the boundary: (t, state, thrust, since, filter, switches).
type CarryTuple = (f64, Vec<f64>, Vec<i8>, Vec<f64>, Vec<f64>, usize);

/// Closed-loop run of native laws (one `(kind, params)` per axis) from `x0`
/// (or from `carry`, where a previous span stopped) to `t_end`, for at most
/// `max_segments` segments, sampling the full state at the leading `t_eval`
/// times the span covers (rows of `samples`). Returns `bounds`, `torques`,
/// `attitude`, `samples`, `switch_time`, `switch_state` (thrust after each
/// switch), the final `state` and the `carry` to resume from.
#[pyfunction]
#[pyo3(signature = (plant_arrays, laws, x0, t_end, t_eval = None, *, carry = None, max_segments = usize::MAX,
    rel_tol = 1e-12, max_switches = 1_000_000, max_iter = 1_000_000))]
#[allow(clippy::too_many_arguments)]
pub fn control_run<'py>(
    py: Python<'py>,
    plant_arrays: PlantArrays<'py>,
    laws: Vec<(String, Vec<f64>)>,
    x0: PyReadonlyArray1<'py, f64>,
    t_end: f64,
    t_eval: Option<PyReadonlyArray1<'py, f64>>,
    carry: Option<CarryTuple>,
    max_segments: usize,
    rel_tol: f64,
    max_switches: usize,
    max_iter: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let p = plant(&plant_arrays)?;
    let laws = laws.iter().map(|(k, v)| axis_law(k, v)).collect::<PyResult<Vec<_>>>()?;
    let opts = RunOptions { events: EventOptions { rel_tol, max_iter }, max_switches };
    let mut c = match carry {
        Some((t, state, thrust, since, filter, switches)) => Carry { t, state, thrust, since, filter, switches },
        None => Carry::start(&p, &x0.as_array().to_vec()).map_err(to_py_err)?,
    };
    let te = t_eval.as_ref().map(|a| a.as_array().to_vec()).unwrap_or_default();
    let span =
        py.detach(|| control::run_span(&p, &laws, &mut c, t_end, &opts, max_segments, &te)).map_err(to_py_err)?;
    let d = PyDict::new(py);
    d.set_item("bounds", span.bounds.into_pyarray(py))?;
    d.set_item("torques", rows(py, span.torques, p.axes)?)?;
    d.set_item("attitude", rows(py, span.attitude, p.axes)?)?;
    d.set_item("samples", rows(py, span.samples, p.state_len())?)?;
    d.set_item("switch_time", span.switches.iter().map(|s| s.time).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("switch_state", span.switches.iter().map(|s| i64::from(s.state)).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("state", c.state.clone().into_pyarray(py))?;
    d.set_item("carry", (c.t, c.state, c.thrust, c.since, c.filter, c.switches))?;
    Ok(d)
}
