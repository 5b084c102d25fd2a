//! The one place where [`crate::Error`] becomes a Python exception.
//!
//! Classes live in `parakin.errors`; structured fields become exception attributes.
//! [`Error::Memory`] (an output larger than the memory available, checked before
//! allocating) is Python's own `MemoryError`, with the size in the message.

use crate::Error;
use pyo3::exceptions::{PyMemoryError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn build(py: Python<'_>, err: &Error) -> PyResult<PyErr> {
    let msg = err.to_string();
    let kw = PyDict::new(py);
    let class = match err {
        Error::Model { field, reason } => {
            kw.set_item("field", field)?;
            kw.set_item("reason", reason)?;
            "ModelError"
        }
        Error::Shape { name, expected, got } => {
            kw.set_item("name", name)?;
            kw.set_item("expected", expected)?;
            kw.set_item("got", got.clone())?;
            "ShapeError"
        }
        Error::NonFinite { name, index } => {
            kw.set_item("name", name)?;
            kw.set_item("index", *index)?;
            "NonFiniteError"
        }
        Error::Unreachable { chain, reason } => {
            kw.set_item("chain", *chain)?;
            kw.set_item("reason", reason)?;
            "UnreachablePoseError"
        }
        Error::Singular { what, rcond } => {
            kw.set_item("what", what)?;
            kw.set_item("rcond", *rcond)?;
            "SingularityError"
        }
        Error::Convergence { what, iterations, residual } => {
            kw.set_item("what", what)?;
            kw.set_item("iterations", *iterations)?;
            kw.set_item("residual", *residual)?;
            "ConvergenceError"
        }
        Error::Invalid(_) => "InputError",
        Error::Memory { .. } => return Ok(PyMemoryError::new_err(msg)),
    };
    let module = py.import("parakin.errors")?;
    let cls = module.getattr(class)?;
    let value = cls.call((msg,), Some(&kw))?;
    Ok(PyErr::from_value(value))
}

impl From<Error> for PyErr {
    fn from(err: Error) -> PyErr {
        Python::attach(|py| match build(py, &err) {
            Ok(e) => e,
            // parakin.errors missing (should not happen): still a clear exception
            Err(_) => match err {
                Error::Convergence { .. } | Error::Singular { .. } => PyRuntimeError::new_err(err.to_string()),
                _ => PyValueError::new_err(err.to_string()),
            },
        })
    }
}
