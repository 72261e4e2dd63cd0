//! `rockdem._native`: the Python package's compiled half. It reads and writes through
//! `rockdem_io` and runs through `rockdem_io::test_run` and the command line's calibration,
//! so a notebook and the `rockdem` binary give the same numbers from the same files
//! (docs/python.md). The pure-Python half (`rockdem/__init__.py`) wraps the results.

mod analysis;
mod calibrate;
mod errors;
mod objects;
mod run;
mod supervise;
mod tables;

use pyo3::prelude::*;

/// The module: functions, classes and the exception.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // The runs' freed buffers go back to the system, as under the command line.
    rockdem_lab::memory::return_freed_memory();
    m.add("RockdemError", m.py().get_type::<errors::RockdemError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<objects::Material>()?;
    m.add_class::<objects::Specimen>()?;
    m.add_function(wrap_pyfunction!(objects::load_material, m)?)?;
    m.add_function(wrap_pyfunction!(objects::genesis, m)?)?;
    m.add_function(wrap_pyfunction!(objects::load_specimen, m)?)?;
    m.add_function(wrap_pyfunction!(run::run_test, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::thresholds, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::envelope, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate::calibrate, m)?)?;
    Ok(())
}
