//! Binding of `flexcraft_core::control::{grid_plants, run_many}`: native
//! closed-loop runs over a portrait grid of the spacecraft (single axis) and a
//! list of law parameter sets, with the GIL released.

use crate::convert::SweepSpec;
use crate::craft::Craft;
use crate::errors::{to_py_err, ModelError};
use crate::phase::{axis_law, OnOffLaw};
use flexcraft_core::control::{grid_plants, run_many, AxisLaw, RunOptions, Settle};
use flexcraft_core::phase::EventOptions;
use flexcraft_core::portrait::Workers;
use numpy::ndarray::{Array2, Array3};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `flexcraft._native.Runs`: how every closed-loop run of a sweep goes: from
/// (α, α̇) = `x0` (rad, rad/s), flexure at rest, to `t_end` (s); law set j
/// settled within `bands[j]` (rad) on `samples` equally spaced times; event
/// tolerance `rel_tol`, at most `max_switches` switches; `threads` workers.
#[derive(FromPyObject)]
pub struct Runs {
    #[pyo3(attribute)]
    x0: (f64, f64),
    #[pyo3(attribute)]
    t_end: f64,
    #[pyo3(attribute)]
    bands: Vec<f64>,
    #[pyo3(attribute)]
    samples: usize,
    #[pyo3(attribute)]
    rel_tol: f64,
    #[pyo3(attribute)]
    max_switches: usize,
    #[pyo3(attribute)]
    threads: Option<usize>,
}

/// Run every law set on the plant of every point of `sweep` (no paths: the
/// base spacecraft alone) about `axis`, with modal damping ratio `damping`.
///
/// `law_sets[j]` is one `control.Relay` or `PWPF` law. Returns arrays of shape
/// (n_laws, n_points): `impulse`, `firings`, `last_switch`, `settling`,
/// `modal_energy` (…, n_modes), and `error` (a list of lists of messages,
/// empty where the run succeeded).
#[pyfunction]
pub fn control_sweep<'py>(
    py: Python<'py>,
    craft: PyRef<'py, Craft>,
    sweep: SweepSpec<'py>,
    axis: usize,
    damping: f64,
    law_sets: Vec<OnOffLaw>,
    runs: Runs,
) -> PyResult<Bound<'py, PyDict>> {
    let desc = craft.description();
    let (targets, grid) = sweep.grid()?;
    let laws = law_sets.iter().map(|l| axis_law(l, 0, 1)).collect::<PyResult<Vec<AxisLaw>>>()?;
    let Runs { x0, t_end, bands, samples, rel_tol, max_switches, threads } = runs;
    let opts = RunOptions { events: EventOptions { rel_tol, ..EventOptions::default() }, max_switches };
    if bands.len() != laws.len() {
        return Err(ModelError::new_err((
            "band",
            format!("needs one settling band per law set ({}), got {}", laws.len(), bands.len()),
        )));
    }
    let modal = sweep.modal()?;
    let workers = Workers::new(threads).map_err(to_py_err)?;
    let runs = py
        .detach(|| {
            workers.install(|| {
                let plants = grid_plants(desc, &targets, &grid, axis, damping, &modal)?;
                let n_modes = plants.iter().find_map(|p| p.as_ref().ok()).map_or(0, |p| p.n_modes());
                let ok: Vec<usize> = (0..plants.len()).filter(|&i| plants[i].is_ok()).collect();
                let good: Vec<_> = ok.iter().filter_map(|&i| plants[i].as_ref().ok().cloned()).collect();
                let mut state = vec![0.0; 2 + 2 * n_modes];
                state[0] = x0.0;
                state[1] = x0.1;
                let starts = vec![state; good.len()];
                let per_law = laws
                    .iter()
                    .zip(&bands)
                    .map(|(law, &band)| {
                        let settle = Settle { band, samples };
                        run_many(&good, std::slice::from_ref(law), &starts, t_end, &opts, Some(&settle))
                    })
                    .collect::<flexcraft_core::Result<Vec<_>>>()?;
                Ok::<_, flexcraft_core::CoreError>((plants, ok, per_law, n_modes))
            })
        })
        .map_err(to_py_err)?;
    let (plants, ok, per_law, n_modes) = runs;
    let (n_law, n_pts) = (laws.len(), plants.len());
    let mut impulse = Array2::<f64>::from_elem((n_law, n_pts), f64::NAN);
    let mut firings = Array2::<i64>::from_elem((n_law, n_pts), -1);
    let mut last = Array2::<f64>::from_elem((n_law, n_pts), f64::NAN);
    let mut settling = Array2::<f64>::from_elem((n_law, n_pts), f64::NAN);
    let mut energy = Array3::<f64>::from_elem((n_law, n_pts, n_modes), f64::NAN);
    let mut errors = vec![vec![String::new(); n_pts]; n_law];
    for (l, results) in per_law.into_iter().enumerate() {
        for (i, p) in plants.iter().enumerate() {
            if let Err(e) = p {
                errors[l][i] = e.to_string();
            }
        }
        for (&i, r) in ok.iter().zip(results) {
            match r {
                Ok(s) => {
                    impulse[(l, i)] = s.impulse[0];
                    firings[(l, i)] = s.firings as i64;
                    last[(l, i)] = s.last_switch;
                    settling[(l, i)] = s.settling;
                    for (m, e) in s.modal_energy.iter().enumerate() {
                        energy[(l, i, m)] = *e;
                    }
                }
                Err(e) => errors[l][i] = e.to_string(),
            }
        }
    }
    let d = PyDict::new(py);
    d.set_item("impulse", impulse.into_pyarray(py))?;
    d.set_item("firings", firings.into_pyarray(py))?;
    d.set_item("last_switch", last.into_pyarray(py))?;
    d.set_item("settling", settling.into_pyarray(py))?;
    d.set_item("modal_energy", energy.into_pyarray(py))?;
    d.set_item("error", errors)?;
    Ok(d)
}
