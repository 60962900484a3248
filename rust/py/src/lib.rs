//! `flexcraft._core`: a thin pyo3 binding of flexcraft-core, one file per core
//! module. A spacecraft crosses once, as the `Craft` handle of its checked
//! description; sweeps and options as the Python objects that hold them, read by
//! attribute; work runs with the GIL released; results come back as numpy arrays.

mod control_sweep;
mod convert;
mod craft;
mod errors;
mod loop_analysis;
mod modal;
mod phase;
mod portrait;
mod refine;
mod structured;
mod transfer;

use flexcraft_core::ElementKind;

/// Sweeps allocate many small matrices per grid point on every thread; glibc's
/// malloc cost about a quarter of the Rust time there (perf), mimalloc's
/// thread-local heaps far less. Only Rust allocations use it.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The parameter layout of every element kind: kind → [(field, shape), ...].
#[pyfunction]
fn layout(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    for kind in ElementKind::ALL {
        let fields: Vec<(&str, Vec<usize>)> = kind.layout().iter().map(|f| (f.name, f.shape.to_vec())).collect();
        out.set_item(kind.name(), fields)?;
    }
    Ok(out)
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<craft::Craft>()?;
    m.add_function(wrap_pyfunction!(layout, m)?)?;
    m.add_class::<phase::PyPlant>()?;
    m.add_class::<phase::PyCarry>()?;
    m.add_class::<phase::PyRunOptions>()?;
    m.add_function(wrap_pyfunction!(modal::lagrange_model, m)?)?;
    m.add_function(wrap_pyfunction!(modal::modal, m)?)?;
    m.add_function(wrap_pyfunction!(phase::phase_propagate, m)?)?;
    m.add_function(wrap_pyfunction!(phase::phase_sample, m)?)?;
    m.add_function(wrap_pyfunction!(phase::phase_outputs, m)?)?;
    m.add_function(wrap_pyfunction!(phase::control_run, m)?)?;
    m.add_function(wrap_pyfunction!(control_sweep::control_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(portrait::portrait, m)?)?;
    m.add_function(wrap_pyfunction!(portrait::portrait_stages, m)?)?;
    m.add_function(wrap_pyfunction!(loop_analysis::loop_analyse, m)?)?;
    m.add_function(wrap_pyfunction!(loop_analysis::loop_portrait, m)?)?;
    m.add_function(wrap_pyfunction!(loop_analysis::loop_response, m)?)?;
    m.add_function(wrap_pyfunction!(refine::refine, m)?)?;
    m.add_function(wrap_pyfunction!(structured::structured_modal, m)?)?;
    m.add_function(wrap_pyfunction!(structured::route_costs, m)?)?;
    m.add_function(wrap_pyfunction!(transfer::transfer_polynomials, m)?)?;
    m.add_function(wrap_pyfunction!(transfer::structure_polynomials, m)?)?;
    m.add_function(wrap_pyfunction!(transfer::partial_fractions, m)?)?;
    m.add_function(wrap_pyfunction!(transfer::transfer_function_modes, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("INERTIA_RTOL", flexcraft_core::elements::params::INERTIA_RTOL)?;
    m.add("PERPENDICULAR_RTOL", flexcraft_core::elements::params::PERPENDICULAR_RTOL)?;
    m.add("BEAM_MAX_ELEMENTS", flexcraft_core::description::beam_layout::MAX_ELEMENTS)?;
    m.add("STRUCTURED_KERNELS", flexcraft_core::structured::kernels())?;
    Ok(())
}
