//! Array plumbing shared by the bindings.

use crate::Error;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// Borrow a C-contiguous `(N, k)` float64 array as a flat slice.
pub fn rows<'a>(name: &str, a: &'a PyReadonlyArray2<'_, f64>, k: usize) -> Result<&'a [f64], Error> {
    let shape = a.shape();
    if shape[1] != k {
        return Err(Error::shape(name, format!("(N, {k})"), shape));
    }
    a.as_slice().map_err(|_| Error::Invalid(format!("{name}: array must be C-contiguous")))
}

/// Borrow a contiguous 1-D float64 array of exactly `k` values.
pub fn vector<'a>(name: &str, a: &'a PyReadonlyArray1<'_, f64>, k: usize) -> Result<&'a [f64], Error> {
    let shape = a.shape();
    if shape[0] != k {
        return Err(Error::shape(name, format!("({k},)"), shape));
    }
    a.as_slice().map_err(|_| Error::Invalid(format!("{name}: array must be contiguous")))
}

/// Turn a flat vector into a numpy array of the given shape.
pub fn array<'py, T: numpy::Element>(py: Python<'py>, data: Vec<T>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    let a = PyArray1::from_vec(py, data);
    Ok(a.reshape(shape.to_vec())?.into_any())
}

