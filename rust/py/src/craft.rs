//! `Craft`: the core's checked description of one spacecraft, built once from
//! `Spacecraft.flatten()` and taken by every binding that works on a spacecraft
//! (as rustworkx's functions take a `PyGraph`).

use crate::errors::to_py_err;
use flexcraft_core::{CoreError, Description, ElementKind, Translation};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::sync::Arc;

/// A checked flat description; immutable, shared (not copied) by
/// `with_translation` and by the bindings that run on it.
#[pyclass(frozen, module = "flexcraft._core")]
pub struct Craft {
    desc: Arc<Description>,
}

impl Craft {
    /// The description the core works on.
    pub fn description(&self) -> &Description {
        &self.desc
    }
}

fn translation_name(t: Translation) -> &'static str {
    match t {
        Translation::Free => "free",
        Translation::Locked => "locked",
    }
}

#[pymethods]
impl Craft {
    /// Check the arrays of `Spacecraft.flatten()`: translation ("free" or
    /// "locked"), element kinds, offsets (n_elements + 1,) and params.
    #[new]
    fn new(
        translation: &str,
        kinds: Vec<String>,
        offsets: PyReadonlyArray1<'_, i64>,
        params: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Self> {
        let translation = Translation::parse(translation).map_err(to_py_err)?;
        let kinds = kinds.iter().map(|k| ElementKind::parse(k)).collect::<Result<Vec<_>, _>>().map_err(to_py_err)?;
        let offsets =
            offsets.as_array().iter().map(|&o| usize::try_from(o)).collect::<Result<Vec<_>, _>>().map_err(|_| {
                to_py_err(CoreError::InvalidDescription { reason: "offsets must be non-negative".into() })
            })?;
        let desc = Description::new(translation, kinds, offsets, params.as_array().to_vec()).map_err(to_py_err)?;
        Ok(Craft { desc: Arc::new(desc) })
    }

    /// "free" or "locked".
    #[getter]
    fn translation(&self) -> &'static str {
        translation_name(self.desc.translation)
    }

    /// The same craft with the hub's translation `translation` ("free" or
    /// "locked"); itself when it already has it.
    fn with_translation(slf: &Bound<'_, Self>, translation: &str) -> PyResult<Py<Self>> {
        let t = Translation::parse(translation).map_err(to_py_err)?;
        let this = slf.get();
        if t == this.desc.translation {
            return Ok(slf.clone().unbind());
        }
        let mut desc = (*this.desc).clone();
        desc.translation = t;
        Py::new(slf.py(), Craft { desc: Arc::new(desc) })
    }

    /// Pickled as the arrays it was built from (the Dask backend ships it).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let d = slf.get().description();
        let kinds: Vec<&str> = d.kinds().iter().map(|k| k.name()).collect();
        let mut offsets = vec![0i64];
        for j in 0..kinds.len() {
            offsets.push(offsets[j] + d.element_params(j).len() as i64);
        }
        let params: Bound<'py, PyArray1<f64>> = d.params().to_vec().into_pyarray(py);
        let args = (translation_name(d.translation), kinds, offsets.into_pyarray(py), params);
        Ok((py.get_type::<Craft>().into_any(), args.into_pyobject(py)?))
    }

    fn __repr__(&self) -> String {
        format!(
            "Craft({} elements, {} parameters, translation {:?})",
            self.desc.kinds().len(),
            self.desc.params().len(),
            self.translation()
        )
    }
}
