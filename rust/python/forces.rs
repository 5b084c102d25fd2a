//! Bindings for cable forces: batched NNLS/BVLS, force feasibility, capacity margin.

use super::cable::PyCableModel;
use super::util::{array, rows};
use crate::forces;
use crate::Error;
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;

fn flat3<'a>(name: &str, a: &'a PyReadonlyArray3<'_, f64>) -> Result<&'a [f64], Error> {
    a.as_slice().map_err(|_| Error::Invalid(format!("{name}: array must be C-contiguous")))
}

fn slice1<'a>(name: &str, a: &'a PyReadonlyArray1<'_, f64>, k: usize) -> Result<&'a [f64], Error> {
    super::util::vector(name, a, k)
}

/// Batched NNLS: ``A (N, m, n)``, ``b (N, m)`` → ``(x (N, n), rnorm (N,), status (N,))``.
#[pyfunction]
#[pyo3(signature = (a, b, maxiter=None, tol=None, threads=0))]
fn nnls_batch<'py>(
    py: Python<'py>,
    a: PyReadonlyArray3<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    maxiter: Option<usize>,
    tol: Option<f64>,
    threads: usize,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let sh = a.shape().to_vec();
    let (nb, m, n) = (sh[0], sh[1], sh[2]);
    let af = flat3("A", &a)?;
    let bf = rows("b", &b, m)?;
    if b.shape()[0] != nb {
        return Err(Error::shape("b", format!("({nb}, {m})"), b.shape()).into());
    }
    let t = super::util::threads(threads);
    let out = py.detach(|| forces::nnls_batch(af, bf, m, n, maxiter, tol, t))?;
    Ok((array(py, out.x, &[nb, n])?, array(py, out.rnorm, &[nb])?, array(py, out.status, &[nb])?))
}

/// Batched BVLS: ``A (N, m, n)``, ``b (N, m)``, ``lo, hi (N, n)`` → ``(x, rnorm, status)``.
#[pyfunction]
#[pyo3(signature = (a, b, lo, hi, maxiter=None, tol=None, threads=0))]
#[allow(clippy::too_many_arguments)]
fn bvls_batch<'py>(
    py: Python<'py>,
    a: PyReadonlyArray3<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    lo: PyReadonlyArray2<'py, f64>,
    hi: PyReadonlyArray2<'py, f64>,
    maxiter: Option<usize>,
    tol: Option<f64>,
    threads: usize,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let sh = a.shape().to_vec();
    let (nb, m, n) = (sh[0], sh[1], sh[2]);
    let af = flat3("A", &a)?;
    let bf = rows("b", &b, m)?;
    let lf = rows("lo", &lo, n)?;
    let hf = rows("hi", &hi, n)?;
    let t = super::util::threads(threads);
    let out = py.detach(|| forces::bvls_batch(af, bf, lf, hf, m, n, maxiter, tol, t))?;
    Ok((array(py, out.x, &[nb, n])?, array(py, out.rnorm, &[nb])?, array(py, out.status, &[nb])?))
}

/// Force feasibility of ``(N, 6)`` poses → ``(tensions (N, m), unconstrained (N, m),
/// scalars (N, 8), status (N,))``; scalars = residual, residual_tol, cond, margin,
/// verdict, method, feasible, exact. ``wrench``: ``None`` (weight at the COM) or (N, 6).
#[pyfunction]
#[pyo3(signature = (model, poses, wrench, f_min, f_max, rtol=forces::RTOL_RESIDUAL, cond_max=forces::COND_MAX, threads=0))]
#[allow(clippy::too_many_arguments)]
fn cable_force_feasibility<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    poses: PyReadonlyArray2<'py, f64>,
    wrench: Option<PyReadonlyArray2<'py, f64>>,
    f_min: PyReadonlyArray1<'py, f64>,
    f_max: PyReadonlyArray1<'py, f64>,
    rtol: f64,
    cond_max: f64,
    threads: usize,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let n = poses.shape()[0];
    let mdl = model.inner.clone();
    let mc = mdl.n_cables();
    let flat = rows("poses", &poses, 6)?;
    let wf = match &wrench {
        Some(w) => Some(rows("wrench", w, 6)?),
        None => None,
    };
    let lo = slice1("f_min", &f_min, mc)?;
    let hi = slice1("f_max", &f_max, mc)?;
    if !(rtol.is_finite() && rtol > 0.0) || cond_max.is_nan() {
        return Err(Error::Invalid(format!("rtol must be finite and > 0 (got {rtol}), cond_max not NaN")).into());
    }
    let opt = forces::FeasibilityOptions { rtol, cond_max };
    let t = super::util::threads(threads);
    let out = py.detach(|| forces::feasibility_batch(&mdl, flat, wf, lo, hi, opt, t))?;
    Ok((
        array(py, out.tensions, &[n, mc])?,
        array(py, out.unconstrained, &[n, mc])?,
        array(py, out.scalars, &[n, forces::FEAS_SCALARS])?,
        array(py, out.status, &[n])?,
    ))
}

/// Capacity margin of ``(N, 6)`` poses for wrench boxes ``(N, 6)`` → ``(s (N,), status)``.
#[pyfunction]
#[pyo3(signature = (model, poses, w_lo, w_hi, f_min, f_max, weights, threads=0))]
#[allow(clippy::too_many_arguments)]
fn cable_capacity_margin<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    poses: PyReadonlyArray2<'py, f64>,
    w_lo: PyReadonlyArray2<'py, f64>,
    w_hi: PyReadonlyArray2<'py, f64>,
    f_min: PyReadonlyArray1<'py, f64>,
    f_max: PyReadonlyArray1<'py, f64>,
    weights: PyReadonlyArray1<'py, f64>,
    threads: usize,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let n = poses.shape()[0];
    let mdl = model.inner.clone();
    let mc = mdl.n_cables();
    let flat = rows("poses", &poses, 6)?;
    let bl = rows("w_lo", &w_lo, 6)?;
    let bh = rows("w_hi", &w_hi, 6)?;
    let lo = slice1("f_min", &f_min, mc)?;
    let hi = slice1("f_max", &f_max, mc)?;
    let ws = slice1("weights", &weights, 6)?;
    let mut wa = [0.0; 6];
    wa.copy_from_slice(ws);
    let t = super::util::threads(threads);
    let (s, st) = py.detach(|| forces::capacity_margin_batch(&mdl, flat, bl, bh, lo, hi, &wa, t))?;
    Ok((array(py, s, &[n])?, array(py, st, &[n])?))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(nnls_batch, m)?)?;
    m.add_function(wrap_pyfunction!(bvls_batch, m)?)?;
    m.add_function(wrap_pyfunction!(cable_force_feasibility, m)?)?;
    m.add_function(wrap_pyfunction!(cable_capacity_margin, m)?)?;
    Ok(())
}
