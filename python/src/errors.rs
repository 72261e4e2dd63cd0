//! rockdem's errors as Python exceptions, with the command line's messages.

use pyo3::exceptions::{PyException, PyKeyboardInterrupt};
use pyo3::prelude::*;
use rockdem_engine::EngineError;

pyo3::create_exception!(
    _native,
    RockdemError,
    PyException,
    "A bad file, key or value, or a test that could not be run: the message is the command line's."
);

/// The exception for `e`: `KeyboardInterrupt` for a run stopped on request, else a
/// [`RockdemError`] whose message is the whole chain, as the command line prints it.
pub fn to_py(e: anyhow::Error) -> PyErr {
    if e.chain().any(|c| matches!(c.downcast_ref::<EngineError>(), Some(EngineError::Interrupted { .. }))) {
        return PyKeyboardInterrupt::new_err(format!("{e:#}"));
    }
    RockdemError::new_err(format!("{e:#}"))
}

/// `anyhow` results into Python ones.
pub trait IntoPy<T> {
    /// The result with a Python exception.
    fn py_err(self) -> PyResult<T>;
}

impl<T, E: Into<anyhow::Error>> IntoPy<T> for Result<T, E> {
    fn py_err(self) -> PyResult<T> {
        self.map_err(|e| to_py(e.into()))
    }
}
