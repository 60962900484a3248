//! Binding of `flexcraft_core::phase` (exact propagation) and
//! `flexcraft_core::control` (native closed-loop laws).
//!
//! The plant crosses once, as a [`PyPlant`] handle (`_core.Plant`, cached on
//! the Python `phase.Plant`); a law crosses as the Python law object itself
//! (`control.Relay`, `PWPF`, `PD`), its fields read by name.

use crate::errors::{to_py_err, ModelError};
use flexcraft_core::control::pd::{self, PdCarry, PdLaw};
use flexcraft_core::control::{self, AxisLaw, Carry, RunOptions};
use flexcraft_core::phase::{self, EventOptions, Plant};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn flat2(a: &PyReadonlyArray2<'_, f64>) -> Vec<f64> {
    a.as_array().iter().copied().collect()
}

/// The core's plant (see `flexcraft.phase.Plant`): built once, then every
/// propagation and closed-loop call takes it.
#[pyclass(name = "Plant", module = "flexcraft._core", frozen)]
pub struct PyPlant {
    inner: Plant,
}

#[pymethods]
impl PyPlant {
    /// From `rigid` (m, m), `omega` (n,), `zeta` (n,), `input` and `output` (n, m).
    #[new]
    fn new(
        rigid: PyReadonlyArray2<'_, f64>,
        omega: PyReadonlyArray1<'_, f64>,
        zeta: PyReadonlyArray1<'_, f64>,
        input: PyReadonlyArray2<'_, f64>,
        output: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<PyPlant> {
        let (r, i, o) = (rigid.as_array().dim(), input.as_array().dim(), output.as_array().dim());
        let m = r.0;
        if r.1 != m || i.1 != m || o.1 != m {
            return Err(ModelError::new_err((
                "plant",
                format!("rigid must be (m, m) and input, output (n, m); got {r:?}, {i:?}, {o:?}"),
            )));
        }
        let inner = Plant::new(
            m,
            flat2(&rigid),
            omega.as_array().to_vec(),
            zeta.as_array().to_vec(),
            flat2(&input),
            flat2(&output),
        )
        .map_err(to_py_err)?;
        Ok(PyPlant { inner })
    }

    /// Control axes m.
    #[getter]
    fn axes(&self) -> usize {
        self.inner.axes
    }

    /// Flexure modes n.
    #[getter]
    fn n_modes(&self) -> usize {
        self.inner.n_modes()
    }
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
    plant: &PyPlant,
    x0: PyReadonlyArray1<'py, f64>,
    torques: PyReadonlyArray2<'py, f64>,
    dt: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = &plant.inner;
    let (x0, tq, dt) = (x0.as_array().to_vec(), flat2(&torques), dt.as_array().to_vec());
    let out = py.detach(|| phase::propagate(p, &x0, &tq, &dt)).map_err(to_py_err)?;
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
    plant: &PyPlant,
    x0: PyReadonlyArray1<'py, f64>,
    bounds: PyReadonlyArray1<'py, f64>,
    torques: PyReadonlyArray2<'py, f64>,
    t_eval: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let p = &plant.inner;
    let (x0, b, tq, te) =
        (x0.as_array().to_vec(), bounds.as_array().to_vec(), flat2(&torques), t_eval.as_array().to_vec());
    let out = py.detach(|| phase::sample(p, &x0, &b, &tq, &te)).map_err(to_py_err)?;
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
#[pyo3(signature = (plant, states, segments = None))]
pub fn phase_outputs<'py>(
    py: Python<'py>,
    plant: &PyPlant,
    states: PyReadonlyArray2<'py, f64>,
    segments: Option<Segments<'py>>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = &plant.inner;
    let (m, n) = (p.axes, p.n_modes());
    if states.as_array().ncols() != p.state_len() {
        return Err(ModelError::new_err((
            "states",
            format!("must have {} columns, got {}", p.state_len(), states.as_array().ncols()),
        )));
    }
    let x = flat2(&states);
    let out = py.detach(|| phase::sample_outputs(p, &x)).map_err(to_py_err)?;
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

/// A law parameter: one value for every axis, or one per axis; anything the
/// law's own check took, `numpy.asarray(value, dtype=float)` (e.g. a numeric string).
pub(crate) struct PerAxis(Vec<f64>);

impl<'a, 'py> FromPyObject<'a, 'py> for PerAxis {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if let Ok(v) = obj.extract::<f64>() {
            return Ok(PerAxis(vec![v]));
        }
        let py = obj.py();
        let dtype = PyDict::new(py);
        dtype.set_item("dtype", "float64")?;
        let values = py.import("numpy")?.call_method("asarray", (obj,), Some(&dtype))?.call_method0("ravel")?;
        Ok(PerAxis(values.extract::<Vec<f64>>()?))
    }
}

impl PerAxis {
    /// The value of axis `a` of `m`.
    fn at(&self, name: &str, a: usize, m: usize) -> PyResult<f64> {
        match self.0.len() {
            1 => Ok(self.0[0]),
            n if n == m && a < m => Ok(self.0[a]),
            _ if m == 1 => Err(ModelError::new_err((
                name.to_owned(),
                "a (3,) value needs the three-axis model (modal_model(sc, axis=None))",
            ))),
            n => Err(ModelError::new_err((name.to_owned(), format!("must be a scalar or {m} values, got {n}")))),
        }
    }
}

/// `flexcraft.control.Relay`, its fields read by name.
#[derive(FromPyObject)]
pub(crate) struct RelayLaw {
    #[pyo3(attribute)]
    torque: PerAxis,
    #[pyo3(attribute)]
    deadband: PerAxis,
    #[pyo3(attribute)]
    hysteresis: PerAxis,
    #[pyo3(attribute)]
    lead: PerAxis,
    #[pyo3(attribute)]
    min_on: PerAxis,
}

/// `flexcraft.control.PWPF`, its fields read by name.
#[derive(FromPyObject)]
pub(crate) struct PwpfLaw {
    #[pyo3(attribute)]
    torque: PerAxis,
    #[pyo3(attribute)]
    kp: PerAxis,
    #[pyo3(attribute)]
    kd: PerAxis,
    #[pyo3(attribute)]
    gain: PerAxis,
    #[pyo3(attribute)]
    time_constant: PerAxis,
    #[pyo3(attribute)]
    on: PerAxis,
    #[pyo3(attribute)]
    off: PerAxis,
}

/// An on-off law: Relay or PWPF.
#[derive(FromPyObject)]
pub(crate) enum OnOffLaw {
    Relay(RelayLaw),
    Pwpf(PwpfLaw),
}

/// `flexcraft.control.PD`, its fields read by name (no momentum limit: None).
#[derive(FromPyObject)]
pub(crate) struct PdFields {
    #[pyo3(attribute)]
    kp: PerAxis,
    #[pyo3(attribute)]
    kd: PerAxis,
    #[pyo3(attribute)]
    torque_limit: PerAxis,
    #[pyo3(attribute)]
    momentum_limit: Option<PerAxis>,
}

/// Any law the core flies.
#[derive(FromPyObject)]
pub(crate) enum Law {
    OnOff(OnOffLaw),
    Pd(PdFields),
}

/// The core law of axis `a` of `m` (scalars broadcast, (3,) values picked).
pub(crate) fn axis_law(law: &OnOffLaw, a: usize, m: usize) -> PyResult<AxisLaw> {
    Ok(match law {
        OnOffLaw::Relay(r) => AxisLaw::Relay {
            torque: r.torque.at("torque", a, m)?,
            deadband: r.deadband.at("deadband", a, m)?,
            hysteresis: r.hysteresis.at("hysteresis", a, m)?,
            lead: r.lead.at("lead", a, m)?,
            min_on: r.min_on.at("min_on", a, m)?,
        },
        OnOffLaw::Pwpf(p) => AxisLaw::Pwpf {
            torque: p.torque.at("torque", a, m)?,
            kp: p.kp.at("kp", a, m)?,
            kd: p.kd.at("kd", a, m)?,
            gain: p.gain.at("gain", a, m)?,
            time_constant: p.time_constant.at("time_constant", a, m)?,
            on: p.on.at("on", a, m)?,
            off: p.off.at("off", a, m)?,
        },
    })
}

/// The core PD law of axis 0 of `m` (the core refuses m > 1 with the reason).
fn pd_law(p: &PdFields, m: usize) -> PyResult<PdLaw> {
    let momentum_limit = p.momentum_limit.as_ref().map_or(Ok(f64::INFINITY), |h| h.at("momentum_limit", 0, m))?;
    Ok(PdLaw {
        kp: p.kp.at("kp", 0, m)?,
        kd: p.kd.at("kd", 0, m)?,
        torque_limit: p.torque_limit.at("torque_limit", 0, m)?,
        momentum_limit,
    })
}

/// Where a closed-loop run stopped between two spans, to continue it from
/// (opaque; `t` is the time reached, s).
#[pyclass(name = "Carry", module = "flexcraft._core", frozen)]
pub struct PyCarry {
    inner: Carried,
}

enum Carried {
    OnOff(Carry),
    Pd(PdCarry),
}

#[pymethods]
impl PyCarry {
    /// Time reached (s).
    #[getter]
    fn t(&self) -> f64 {
        match &self.inner {
            Carried::OnOff(c) => c.t,
            Carried::Pd(c) => c.t,
        }
    }
}

/// Where a run starts: a state at t = 0, or the carry of a previous span.
#[derive(FromPyObject)]
pub(crate) enum Start<'py> {
    Carry(Bound<'py, PyCarry>),
    State(PyReadonlyArray1<'py, f64>),
}

/// Options of a closed-loop run: at most `max_segments` segments (arcs) per
/// span, the event search's `rel_tol` and `max_iter`, the on-off laws'
/// chattering guard `max_switches`.
#[pyclass(name = "RunOptions", module = "flexcraft._core", frozen)]
pub struct PyRunOptions {
    max_segments: usize,
    opts: RunOptions,
}

#[pymethods]
impl PyRunOptions {
    #[new]
    #[pyo3(signature = (*, max_segments = usize::MAX, rel_tol = 1e-12, max_switches = 1_000_000, max_iter = 1_000_000))]
    fn new(max_segments: usize, rel_tol: f64, max_switches: usize, max_iter: usize) -> PyRunOptions {
        PyRunOptions { max_segments, opts: RunOptions { events: EventOptions { rel_tol, max_iter }, max_switches } }
    }
}

/// Closed-loop run of `law` (`control.Relay`, `PWPF` or `PD`) from `start` (a
/// state at t = 0, or the `carry` where a previous span stopped) to `t_end`,
/// for at most `options.max_segments` segments, sampling the full state at
/// the leading `t_eval` times the span covers (rows of `samples`). Returns
/// `bounds`, `torques` (per segment), `samples`, `switch_time`, the final
/// `state` and the `carry` to resume from; for an on-off law also `attitude`
/// (sensor at the bounds) and `switch_state` (thrust after each switch), for
/// PD `torque` and `work` at the samples and the `impulse` so far.
#[pyfunction]
#[pyo3(signature = (plant, law, start, t_end, t_eval = None, options = None))]
pub fn control_run<'py>(
    py: Python<'py>,
    plant: &PyPlant,
    law: Law,
    start: Start<'py>,
    t_end: f64,
    t_eval: Option<PyReadonlyArray1<'py, f64>>,
    options: Option<Bound<'py, PyRunOptions>>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = &plant.inner;
    let defaults = PyRunOptions::new(usize::MAX, 1e-12, 1_000_000, 1_000_000);
    let options = options.as_ref().map_or(&defaults, |o| o.get());
    let (opts, max_segments) = (options.opts, options.max_segments);
    let te = t_eval.as_ref().map(|a| a.as_array().to_vec()).unwrap_or_default();
    let carried = match start {
        Start::Carry(c) => match &c.get().inner {
            Carried::OnOff(c) => Carried::OnOff(c.clone()),
            Carried::Pd(c) => Carried::Pd(c.clone()),
        },
        Start::State(x0) => {
            let x0 = x0.as_array().to_vec();
            match &law {
                Law::OnOff(_) => Carried::OnOff(Carry::start(p, &x0).map_err(to_py_err)?),
                Law::Pd(_) => Carried::Pd(PdCarry::start(p, &x0).map_err(to_py_err)?),
            }
        }
    };
    let d = PyDict::new(py);
    let inner = match (law, carried) {
        (Law::OnOff(law), Carried::OnOff(mut c)) => {
            let laws = (0..p.axes).map(|a| axis_law(&law, a, p.axes)).collect::<PyResult<Vec<_>>>()?;
            let span = py
                .detach(|| control::run_span(p, &laws, &mut c, t_end, &opts, max_segments, &te))
                .map_err(to_py_err)?;
            d.set_item("bounds", span.bounds.into_pyarray(py))?;
            d.set_item("torques", rows(py, span.torques, p.axes)?)?;
            d.set_item("attitude", rows(py, span.attitude, p.axes)?)?;
            d.set_item("samples", rows(py, span.samples, p.state_len())?)?;
            d.set_item("switch_time", span.switches.iter().map(|s| s.time).collect::<Vec<_>>().into_pyarray(py))?;
            let states: Vec<i64> = span.switches.iter().map(|s| i64::from(s.state)).collect();
            d.set_item("switch_state", states.into_pyarray(py))?;
            d.set_item("state", c.state.clone().into_pyarray(py))?;
            Carried::OnOff(c)
        }
        (Law::Pd(law), Carried::Pd(mut c)) => {
            let law = pd_law(&law, p.axes)?;
            let span =
                py.detach(|| pd::run_span(p, &law, &mut c, t_end, &opts, max_segments, &te)).map_err(to_py_err)?;
            d.set_item("bounds", span.bounds.into_pyarray(py))?;
            d.set_item("torques", rows(py, span.torques, 1)?)?;
            d.set_item("samples", rows(py, span.samples, p.state_len())?)?;
            d.set_item("torque", span.torque.into_pyarray(py))?;
            d.set_item("work", span.work.into_pyarray(py))?;
            d.set_item("switch_time", span.switches.into_pyarray(py))?;
            d.set_item("impulse", c.impulse)?;
            d.set_item("state", c.state.clone().into_pyarray(py))?;
            Carried::Pd(c)
        }
        _ => return Err(ModelError::new_err(("carry", "was made by a run of another kind of law"))),
    };
    d.set_item("carry", PyCarry { inner })?;
    Ok(d)
}
