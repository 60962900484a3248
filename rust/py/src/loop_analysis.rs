//! Binding of `flexcraft_core::loop_analysis`: one loop, or the loop at every
//! point of a portrait grid (chunk by chunk with the GIL released, progress and
//! Ctrl-C between chunks).

use crate::convert::{Chunks, SweepSpec};
use crate::craft::Craft;
use crate::errors::{to_py_err, ModelError};
use flexcraft_core::loop_analysis::portrait::{LoopGrid, PointLoop};
use flexcraft_core::loop_analysis::{analyse, response, AxisModel, Controller, LoopOptions, LoopResult, Sampling, C64};
use flexcraft_core::portrait::Workers;
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `flexcraft._loop_spec.Closing`: the controller in zero-pole-gain form (roots
/// in s, or in z with `sample_time`), the computation delay and the lags (s).
#[derive(FromPyObject)]
pub struct Closing<'py> {
    #[pyo3(attribute)]
    gain: f64,
    #[pyo3(attribute)]
    zeros: PyReadonlyArray1<'py, C64>,
    #[pyo3(attribute)]
    poles: PyReadonlyArray1<'py, C64>,
    #[pyo3(attribute)]
    sample_time: Option<f64>,
    #[pyo3(attribute)]
    delay: f64,
    #[pyo3(attribute)]
    actuator_lag: f64,
    #[pyo3(attribute)]
    sensor_lag: f64,
}

impl Closing<'_> {
    fn controller(&self) -> PyResult<Controller> {
        let (zeros, poles) = (self.zeros.as_array().to_vec(), self.poles.as_array().to_vec());
        Controller::new(self.gain, zeros, poles).map_err(to_py_err)
    }

    fn options(&self) -> PyResult<LoopOptions> {
        let sampling = match self.sample_time {
            Some(t) => Some(Sampling::new(t, self.delay).map_err(to_py_err)?),
            None if self.delay != 0.0 => {
                return Err(ModelError::new_err((
                    "delay",
                    "a computation delay needs sample_time (a continuous loop's pure delay has infinitely many \
                     closed-loop poles); the delay margin says how much delay the continuous loop tolerates",
                )))
            }
            None => None,
        };
        Ok(LoopOptions { sampling, actuator_lag: self.actuator_lag, sensor_lag: self.sensor_lag })
    }
}

/// `flexcraft._loop_spec.LoopSpec`: the plant of one axis, (1/J)[g/s² +
/// Σ k_i/(s² + 2ζ_iω_i s + ω_i²)], and the loop closing it.
#[derive(FromPyObject)]
pub struct LoopSpec<'py> {
    #[pyo3(attribute)]
    inertia: f64,
    #[pyo3(attribute)]
    rigid_gain: f64,
    #[pyo3(attribute)]
    omega: PyReadonlyArray1<'py, f64>,
    #[pyo3(attribute)]
    k: PyReadonlyArray1<'py, f64>,
    #[pyo3(attribute)]
    damping: PyReadonlyArray1<'py, f64>,
    #[pyo3(attribute)]
    closing: Closing<'py>,
}

/// The parts of a loop the core takes: model arrays, controller and options.
type Parts = (Vec<f64>, Vec<f64>, Vec<f64>, Controller, LoopOptions);

impl LoopSpec<'_> {
    fn parts(&self) -> PyResult<Parts> {
        let arrays = (self.omega.as_array().to_vec(), self.k.as_array().to_vec(), self.damping.as_array().to_vec());
        Ok((arrays.0, arrays.1, arrays.2, self.closing.controller()?, self.closing.options()?))
    }
}

/// One loop: the plant of one axis closed by a zero-pole-gain controller (in s,
/// or in z when sampled). Returns a dict of the results (see `loop.py`).
#[pyfunction]
pub fn loop_analyse<'py>(py: Python<'py>, spec: LoopSpec<'py>) -> PyResult<Bound<'py, PyDict>> {
    let (omega, k, damping, ctl, opts) = spec.parts()?;
    let model =
        AxisModel { inertia: spec.inertia, rigid_gain: spec.rigid_gain, omega: &omega, k: &k, damping: &damping };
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
pub fn loop_response(py: Python<'_>, spec: LoopSpec<'_>, frequencies: Vec<f64>) -> PyResult<(Vec<f64>, Vec<f64>)> {
    let (omega, k, damping, ctl, opts) = spec.parts()?;
    let model =
        AxisModel { inertia: spec.inertia, rigid_gain: spec.rigid_gain, omega: &omega, k: &k, damping: &damping };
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

/// The loop at every point of `sweep` on `craft`, about `axis` with the modal
/// damping ratios `damping` (one, or one per mode), closed by `closing`, run in
/// `chunks`. Returns flat arrays over the points from `chunks.start` on: the
/// scalars of `SCALARS` and `stable` (n,), and `mode_class` and the `PER_MODE`
/// arrays (n, n_modes).
#[pyfunction]
pub fn loop_portrait<'py>(
    py: Python<'py>,
    craft: PyRef<'py, Craft>,
    sweep: SweepSpec<'py>,
    axis: usize,
    damping: Vec<f64>,
    closing: Closing<'py>,
    chunks: Chunks<'py>,
) -> PyResult<Bound<'py, PyDict>> {
    let (targets, grid) = sweep.grid()?;
    let closing_ = PointLoop { damping, controller: closing.controller()?, opts: closing.options()? };
    let desc = craft.description().clone();
    let lg = LoopGrid::new(desc, targets, grid, axis, sweep.modal()?, closing_).map_err(to_py_err)?;
    let workers = Workers::new(chunks.threads).map_err(to_py_err)?;
    let (n, n_modes) = (lg.n_points(), lg.n_modes());
    let mut cols = Columns {
        scalars: vec![Vec::with_capacity(n); SCALARS.len()],
        stable: Vec::with_capacity(n),
        class: Vec::with_capacity(n * n_modes),
        per_mode: vec![Vec::with_capacity(n * n_modes); PER_MODE.len()],
    };
    let chunk = chunks.size.max(1);
    let mut start = chunks.start.min(n);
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
            cols.push(r, closing.sample_time.is_some());
        }
        chunks.done(py, start, end - start)?;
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
