//! Binding of `flexcraft_core::transfer`: polynomials in u = s² (ascending) and
//! partial fractions, arrays in and out.

use crate::craft::Craft;
use crate::errors::to_py_err;
use flexcraft_core::transfer::{self, structure, Options, PartialFractions, Polynomials};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

type Pair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);
/// C(u), D(u) and J_α (kg·m²).
type WithInertia<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, f64);

fn pair(py: Python<'_>, p: Polynomials) -> Pair<'_> {
    (p.c.into_pyarray(py), p.d.into_pyarray(py))
}

fn modes_dict(py: Python<'_>, pf: PartialFractions) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("omega", pf.omega.into_pyarray(py))?;
    out.set_item("k", pf.k.into_pyarray(py))?;
    out.set_item("multiplicity", pf.multiplicity.into_pyarray(py))?;
    out.set_item("spread", pf.spread.into_pyarray(py))?;
    out.set_item("omega_error", pf.omega_error.into_pyarray(py))?;
    out.set_item("k_error", pf.k_error.into_pyarray(py))?;
    out.set_item("condition", pf.condition.into_pyarray(py))?;
    out.set_item("rigid_gain", pf.rigid_gain)?;
    Ok(out)
}

/// C(u), D(u) (ascending in u = s², C monic) of g/s² + Σ k_i/(s² + ω_i²).
#[pyfunction]
pub fn transfer_polynomials<'py>(
    py: Python<'py>,
    omega: PyReadonlyArray1<'py, f64>,
    k: PyReadonlyArray1<'py, f64>,
    rigid_gain: f64,
) -> PyResult<Pair<'py>> {
    let (omega, k) = (omega.as_array().to_vec(), k.as_array().to_vec());
    let p = py.detach(|| transfer::polynomials(&omega, &k, rigid_gain)).map_err(to_py_err)?;
    Ok(pair(py, p))
}

/// C(u), D(u) of one axis straight from the structure (no eigenvectors), and J_α.
#[pyfunction]
pub fn structure_polynomials<'py>(
    py: Python<'py>,
    craft: PyRef<'py, Craft>,
    axis: usize,
) -> PyResult<WithInertia<'py>> {
    let desc = craft.description();
    let (p, inertia) = py.detach(|| structure::structure_polynomials(desc, axis)).map_err(to_py_err)?;
    let (c, d) = pair(py, p);
    Ok((c, d, inertia))
}

/// `flexcraft._native.Tolerances`: the partial-fraction route's tolerances
/// (`flexcraft_core::transfer::Options`).
#[derive(FromPyObject)]
pub struct Tolerances {
    #[pyo3(attribute)]
    cluster_tol: f64,
    #[pyo3(attribute)]
    precision: f64,
    #[pyo3(attribute)]
    rtol: f64,
    #[pyo3(attribute)]
    k_tol: f64,
}

impl From<Tolerances> for Options {
    fn from(t: Tolerances) -> Self {
        Options { cluster_tol: t.cluster_tol, precision: t.precision, rtol: t.rtol, k_tol: t.k_tol }
    }
}

/// Modes of D(u)/(u C(u)) (ascending coefficients in u).
#[pyfunction]
pub fn partial_fractions<'py>(
    py: Python<'py>,
    c: PyReadonlyArray1<'py, f64>,
    d: PyReadonlyArray1<'py, f64>,
    tolerances: Tolerances,
) -> PyResult<Bound<'py, PyDict>> {
    let (c, d) = (c.as_array().to_vec(), d.as_array().to_vec());
    let opts = Options::from(tolerances);
    let pf = py.detach(|| transfer::partial_fractions(&c, &d, &opts)).map_err(to_py_err)?;
    modes_dict(py, pf)
}

/// Modes of num(s)/den(s), coefficients highest power first, checked for the
/// double integrator and even powers.
#[pyfunction]
pub fn transfer_function_modes<'py>(
    py: Python<'py>,
    num: PyReadonlyArray1<'py, f64>,
    den: PyReadonlyArray1<'py, f64>,
    odd_tol: f64,
    tolerances: Tolerances,
) -> PyResult<Bound<'py, PyDict>> {
    let (num, den) = (num.as_array().to_vec(), den.as_array().to_vec());
    let opts = Options::from(tolerances);
    let pf = py.detach(|| transfer::from_transfer_function(&num, &den, odd_tol, &opts)).map_err(to_py_err)?;
    modes_dict(py, pf)
}
