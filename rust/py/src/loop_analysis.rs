//! Binding of `flexcraft_core::loop_analysis`: one loop, or the loop at every
//! point of a portrait grid (chunk by chunk with the GIL released, progress and
//! Ctrl-C between chunks).

use crate::convert::{description, modal_options, sweep_grid};
use crate::errors::{to_py_err, ModelError};
use flexcraft_core::loop_analysis::portrait::{LoopGrid, PointLoop};
use flexcraft_core::loop_analysis::{analyse, response, AxisModel, Controller, LoopOptions, LoopResult, Sampling, C64};
use flexcraft_core::portrait::Workers;
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The controller from its gain and the real and imaginary parts of its zeros and poles.
fn controller(gain: f64, zeros: (Vec<f64>, Vec<f64>), poles: (Vec<f64>, Vec<f64>)) -> PyResult<Controller> {
    let join = |(re, im): (Vec<f64>, Vec<f64>)| -> PyResult<Vec<C64>> {
        if re.len() != im.len() {
            return Err(ModelError::new_err(("controller", "real and imaginary parts differ in length")));
        }
        Ok(re.into_iter().zip(im).map(|(r, i)| C64::new(r, i)).collect())
    };
    Controller::new(gain, join(zeros)?, join(poles)?).map_err(to_py_err)
}

fn options(sample_time: Option<f64>, delay: f64, actuator_lag: f64, sensor_lag: f64) -> PyResult<LoopOptions> {
    let sampling = match sample_time {
        Some(t) => Some(Sampling::new(t, delay).map_err(to_py_err)?),
        None if delay != 0.0 => {
            return Err(ModelError::new_err((
                "delay",
                "a computation delay needs sample_time (a continuous loop's pure delay has infinitely many \
                 closed-loop poles); the delay margin says how much delay the continuous loop tolerates",
            )))
        }
        None => None,
    };
    Ok(LoopOptions { sampling, actuator_lag, sensor_lag })
}

/// One loop: the plant of one axis closed by a zero-pole-gain controller (in s,
/// or in z with `sample_time`). Returns a dict of the results (see `loop.py`).
#[pyfunction]
#[pyo3(signature = (inertia, rigid_gain, omega, k, damping, gain, zeros, poles, *, sample_time = None, delay = 0.0,
    actuator_lag = 0.0, sensor_lag = 0.0))]
#[allow(clippy::too_many_arguments)]
pub fn loop_analyse<'py>(
    py: Python<'py>,
    inertia: f64,
    rigid_gain: f64,
    omega: Vec<f64>,
    k: Vec<f64>,
    damping: Vec<f64>,
    gain: f64,
    zeros: (Vec<f64>, Vec<f64>),
    poles: (Vec<f64>, Vec<f64>),
    sample_time: Option<f64>,
    delay: f64,
    actuator_lag: f64,
    sensor_lag: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let ctl = controller(gain, zeros, poles)?;
    let opts = options(sample_time, delay, actuator_lag, sensor_lag)?;
    let model = AxisModel { inertia, rigid_gain, omega: &omega, k: &k, damping: &damping };
    let r = py.detach(|| analyse(&model, &ctl, &opts)).map_err(to_py_err)?;
    let d = PyDict::new(py);
    d.set_item("stable", r.stable)?;
    d.set_item(
        "poles",
        (r.poles.iter().map(|p| p.re).collect::<Vec<_>>(), r.poles.iter().map(|p| p.im).collect::<Vec<_>>()),
    )?;
    d.set_item("gain_margins", r.gain_margins.clone())?;
    d.set_item("phase_margins", r.phase_margins.clone())?;
    d.set_item("delay_margin", r.delay_margin)?;
    d.set_item("modulus_margin", r.modulus_margin)?;
    d.set_item("disk_margin", r.disk_margin)?;
    let m = &r.modes;
    d.set_item("mode_peak_frequency", m.iter().map(|x| x.peak_frequency).collect::<Vec<_>>())?;
    d.set_item("mode_peak_gain_db", m.iter().map(|x| x.peak_gain_db).collect::<Vec<_>>())?;
    d.set_item("mode_phase_deg", m.iter().map(|x| x.phase_deg).collect::<Vec<_>>())?;
    d.set_item("mode_class", m.iter().map(|x| x.class as u8).collect::<Vec<_>>())?;
    d.set_item(
        "mode_pole",
        (m.iter().map(|x| x.pole.re).collect::<Vec<_>>(), m.iter().map(|x| x.pole.im).collect::<Vec<_>>()),
    )?;
    d.set_item("mode_cl_frequency", m.iter().map(|x| x.cl_frequency).collect::<Vec<_>>())?;
    d.set_item("mode_cl_damping", m.iter().map(|x| x.cl_damping).collect::<Vec<_>>())?;
    Ok(d)
}

/// The loop's frequency response at `frequencies` (rad/s): (real, imaginary) parts.
#[pyfunction]
#[pyo3(signature = (inertia, rigid_gain, omega, k, damping, gain, zeros, poles, frequencies, *, sample_time = None,
    delay = 0.0, actuator_lag = 0.0, sensor_lag = 0.0))]
#[allow(clippy::too_many_arguments)]
pub fn loop_response(
    py: Python<'_>,
    inertia: f64,
    rigid_gain: f64,
    omega: Vec<f64>,
    k: Vec<f64>,
    damping: Vec<f64>,
    gain: f64,
    zeros: (Vec<f64>, Vec<f64>),
    poles: (Vec<f64>, Vec<f64>),
    frequencies: Vec<f64>,
    sample_time: Option<f64>,
    delay: f64,
    actuator_lag: f64,
    sensor_lag: f64,
) -> PyResult<(Vec<f64>, Vec<f64>)> {
    let ctl = controller(gain, zeros, poles)?;
    let opts = options(sample_time, delay, actuator_lag, sensor_lag)?;
    let model = AxisModel { inertia, rigid_gain, omega: &omega, k: &k, damping: &damping };
    let l = py.detach(|| response(&model, &ctl, &opts, &frequencies)).map_err(to_py_err)?;
    Ok((l.iter().map(|x| x.re).collect(), l.iter().map(|x| x.im).collect()))
}

/// Per-point arrays of a margin portrait, flat over the grid.
struct Columns {
    scalars: Vec<Vec<f64>>,
    stable: Vec<bool>,
    class: Vec<i8>,
    per_mode: Vec<Vec<f64>>,
}

const SCALARS: [&str; 10] = [
    "gain_margin_db",
    "gain_margin_frequency",
    "phase_margin_deg",
    "phase_margin_frequency",
    "delay_margin",
    "modulus_margin",
    "modulus_frequency",
    "disk_margin",
    "unstable_poles",
    "crossovers",
];
const PER_MODE: [&str; 4] = ["mode_peak_gain_db", "mode_phase_deg", "mode_cl_frequency", "mode_cl_damping"];

impl Columns {
    fn push(&mut self, r: &LoopResult, sampled: bool) {
        let (gm, gw) = r.gain_margin();
        let (pm, pw) = r.phase_margin();
        let unstable = r.poles.iter().filter(|p| if sampled { p.norm() >= 1.0 } else { p.re >= 0.0 }).count();
        let row = [
            gm,
            gw,
            pm,
            pw,
            r.delay_margin,
            r.modulus_margin.0,
            r.modulus_margin.1,
            r.disk_margin.0,
            unstable as f64,
            r.phase_margins.len() as f64,
        ];
        for (c, v) in self.scalars.iter_mut().zip(row) {
            c.push(v);
        }
        self.stable.push(r.stable);
        for m in &r.modes {
            self.class.push(m.class as i8);
            for (c, v) in self.per_mode.iter_mut().zip([m.peak_gain_db, m.phase_deg, m.cl_frequency, m.cl_damping]) {
                c.push(v);
            }
        }
    }
}

/// The loop at every point of a portrait grid (`targets` ... `points` as for
/// `portrait`), about `axis`. `done(start, count)` is called after every chunk.
/// Returns flat arrays: the scalars of `SCALARS` and `stable` (n_points,), and
/// `mode_class` and the `PER_MODE` arrays (n_points, n_modes).
#[pyfunction]
#[pyo3(signature = (translation, kinds, offsets, params, targets, scales, names, columns, points, axis, damping,
    gain, zeros, poles, done, *, sample_time = None, delay = 0.0, actuator_lag = 0.0, sensor_lag = 0.0,
    chunk = 4096, threads = None, cluster_tol = 1e-9))]
#[allow(clippy::too_many_arguments)]
pub fn loop_portrait<'py>(
    py: Python<'py>,
    translation: &str,
    kinds: Vec<String>,
    offsets: PyReadonlyArray1<'py, i64>,
    params: PyReadonlyArray1<'py, f64>,
    targets: Vec<Vec<usize>>,
    scales: Vec<Vec<f64>>,
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
    points: bool,
    axis: usize,
    damping: Vec<f64>,
    gain: f64,
    zeros: (Vec<f64>, Vec<f64>),
    poles: (Vec<f64>, Vec<f64>),
    done: Bound<'py, PyAny>,
    sample_time: Option<f64>,
    delay: f64,
    actuator_lag: f64,
    sensor_lag: f64,
    chunk: usize,
    threads: Option<usize>,
    cluster_tol: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let desc = description(translation, kinds, offsets, params)?;
    let (targets, grid) = sweep_grid(names, targets, scales, columns, points)?;
    let ctl = controller(gain, zeros, poles)?;
    let opts = options(sample_time, delay, actuator_lag, sensor_lag)?;
    let closing = PointLoop { damping, controller: ctl, opts };
    let lg = LoopGrid::new(desc, targets, grid, axis, modal_options(cluster_tol)?, closing).map_err(to_py_err)?;
    let workers = Workers::new(threads).map_err(to_py_err)?;
    let (n, n_modes) = (lg.n_points(), lg.n_modes());
    let mut cols = Columns {
        scalars: vec![Vec::with_capacity(n); SCALARS.len()],
        stable: Vec::with_capacity(n),
        class: Vec::with_capacity(n * n_modes),
        per_mode: vec![Vec::with_capacity(n * n_modes); PER_MODE.len()],
    };
    let chunk = chunk.max(1);
    let mut start = 0;
    while start < n {
        let end = (start + chunk).min(n);
        let results = py.detach(|| workers.install(|| lg.run(start..end))).map_err(to_py_err)?;
        for r in &results {
            if r.modes.len() != n_modes {
                return Err(ModelError::new_err((
                    "sweeps",
                    "the number of flexure modes changes across the grid: keep the sweep inside the physical range",
                )));
            }
            cols.push(r, sample_time.is_some());
        }
        done.call1((start, end - start))?;
        py.check_signals()?;
        start = end;
    }
    let d = PyDict::new(py);
    for (name, c) in SCALARS.iter().zip(cols.scalars) {
        d.set_item(*name, Array1::from(c).into_pyarray(py))?;
    }
    d.set_item("stable", Array1::from(cols.stable).into_pyarray(py))?;
    let shape = (n, n_modes);
    let class =
        Array2::from_shape_vec(shape, cols.class).map_err(|e| ModelError::new_err(("mode_class", e.to_string())))?;
    d.set_item("mode_class", class.into_pyarray(py))?;
    for (name, c) in PER_MODE.iter().zip(cols.per_mode) {
        let a = Array2::from_shape_vec(shape, c).map_err(|e| ModelError::new_err((*name, e.to_string())))?;
        d.set_item(*name, a.into_pyarray(py))?;
    }
    Ok(d)
}
