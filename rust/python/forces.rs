//! Bindings for cable forces: batched NNLS/BVLS, force feasibility, capacity margin.

use super::cable::PyCableModel;
use super::run::{Batch, ThreadsArg};
use super::util::rows;
use crate::forces;
use crate::forces::sag;
use crate::Error;
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

fn flat3<'a>(name: &str, a: &'a PyReadonlyArray3<'_, f64>) -> Result<&'a [f64], Error> {
    a.as_slice().map_err(|_| Error::Invalid(format!("{name}: array must be C-contiguous")))
}

fn slice1<'a>(name: &str, a: &'a PyReadonlyArray1<'_, f64>, k: usize) -> Result<&'a [f64], Error> {
    super::util::vector(name, a, k)
}

/// Batched NNLS: ``A (N, m, n)``, ``b (N, m)`` → ``(x (N, n), rnorm (N,), status (N,))``.
#[pyfunction]
#[pyo3(signature = (a, b, maxiter=None, tol=None, threads=ThreadsArg::ALL))]
fn nnls_batch<'py>(
    py: Python<'py>,
    a: PyReadonlyArray3<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    maxiter: Option<usize>,
    tol: Option<f64>,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyTuple>> {
    let sh = a.shape().to_vec();
    let (nb, m, n) = (sh[0], sh[1], sh[2]);
    let af = flat3("A", &a)?;
    let bf = rows("b", &b, m)?;
    if b.shape()[0] != nb {
        return Err(Error::shape("b", format!("({nb}, {m})"), b.shape()).into());
    }
    let mut out = Batch::new(py, nb, forces::LsqOut::layout(n))?;
    out.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        forces::nnls_into(exec, af, bf, m, n, maxiter, tol, v, st)
    })?;
    out.tuple(py)
}

/// Batched BVLS: ``A (N, m, n)``, ``b (N, m)``, ``lo, hi (N, n)`` → ``(x, rnorm, status)``.
#[pyfunction]
#[pyo3(signature = (a, b, lo, hi, maxiter=None, tol=None, threads=ThreadsArg::ALL))]
#[allow(clippy::too_many_arguments)]
fn bvls_batch<'py>(
    py: Python<'py>,
    a: PyReadonlyArray3<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    lo: PyReadonlyArray2<'py, f64>,
    hi: PyReadonlyArray2<'py, f64>,
    maxiter: Option<usize>,
    tol: Option<f64>,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyTuple>> {
    let sh = a.shape().to_vec();
    let (nb, m, n) = (sh[0], sh[1], sh[2]);
    let af = flat3("A", &a)?;
    let bf = rows("b", &b, m)?;
    let lf = rows("lo", &lo, n)?;
    let hf = rows("hi", &hi, n)?;
    let mut out = Batch::new(py, nb, forces::LsqOut::layout(n))?;
    out.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        forces::bvls_into(exec, af, bf, lf, hf, m, n, maxiter, tol, v, st)
    })?;
    out.tuple(py)
}

/// Shared argument handling of the two feasibility bindings; runs the kernel.
#[allow(clippy::too_many_arguments)]
fn feasibility<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    poses: &PyReadonlyArray2<'py, f64>,
    wrench: &Option<PyReadonlyArray2<'py, f64>>,
    f_min: &PyReadonlyArray1<'py, f64>,
    f_max: &PyReadonlyArray1<'py, f64>,
    rtol: f64,
    cond_max: f64,
    threads: ThreadsArg,
) -> PyResult<Batch<'py>> {
    let mdl = &*model.inner;
    let mc = mdl.n_cables();
    let p = rows("poses", poses, 6)?;
    let wf = match wrench {
        Some(w) => Some(rows("wrench", w, 6)?),
        None => None,
    };
    let lo = slice1("f_min", f_min, mc)?;
    let hi = slice1("f_max", f_max, mc)?;
    if !(rtol.is_finite() && rtol > 0.0) || cond_max.is_nan() {
        return Err(Error::Invalid(format!("rtol must be finite and > 0 (got {rtol}), cond_max not NaN")).into());
    }
    let opt = forces::FeasibilityOptions { rtol, cond_max };
    let mut out = Batch::new(py, p.len() / 6, forces::FeasibilityOut::layout(mc))?;
    out.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        forces::feasibility_into(exec, mdl, p, wf, lo, hi, opt, v, st)
    })?;
    Ok(out)
}

/// Force feasibility of ``(N, 6)`` poses → dict of typed arrays: ``tensions``,
/// ``unconstrained`` (N, m); ``residual``, ``residual_tol``, ``cond``, ``margin`` (N,);
/// ``verdict``, ``method`` (N,) uint8 (255 = none); ``feasible``, ``exact`` (N,) bool;
/// ``status`` (N,). ``wrench``: ``None`` (weight at the COM) or (N, 6).
#[pyfunction]
#[pyo3(signature = (model, poses, wrench, f_min, f_max, rtol=forces::RTOL_RESIDUAL, cond_max=forces::COND_MAX, threads=ThreadsArg::ALL))]
#[allow(clippy::too_many_arguments)]
fn cable_feasibility<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    poses: PyReadonlyArray2<'py, f64>,
    wrench: Option<PyReadonlyArray2<'py, f64>>,
    f_min: PyReadonlyArray1<'py, f64>,
    f_max: PyReadonlyArray1<'py, f64>,
    rtol: f64,
    cond_max: f64,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    feasibility(py, model, &poses, &wrench, &f_min, &f_max, rtol, cond_max, threads)?.dict(py)
}

/// Capacity margin of ``(N, 6)`` poses for wrench boxes ``(N, 6)`` → ``(s (N,), status)``.
#[pyfunction]
#[pyo3(signature = (model, poses, w_lo, w_hi, f_min, f_max, weights, threads=ThreadsArg::ALL))]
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
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyTuple>> {
    let mdl = &*model.inner;
    let mc = mdl.n_cables();
    let p = rows("poses", &poses, 6)?;
    let bl = rows("w_lo", &w_lo, 6)?;
    let bh = rows("w_hi", &w_hi, 6)?;
    let lo = slice1("f_min", &f_min, mc)?;
    let hi = slice1("f_max", &f_max, mc)?;
    let ws = slice1("weights", &weights, 6)?;
    let mut wa = [0.0; 6];
    wa.copy_from_slice(ws);
    let mut out = Batch::new(py, p.len() / 6, forces::CapacityOut::layout())?;
    out.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        forces::capacity_margin_into(exec, mdl, p, bl, bh, lo, hi, &wa, v, st)
    })?;
    out.tuple(py)
}

/// Sag-aware force feasibility (``cables`` "catenary" | "elastic") of ``(N, 6)`` poses →
/// dict: the :func:`cable_feasibility` fields for the converged load-dependent structure
/// matrix plus ``horizontal``, ``tensions_base`` (N, m), ``iterations`` (N,) u32 and
/// ``consistency`` (N,) (see ``forces::sag``).
#[pyfunction]
#[pyo3(signature = (model, poses, wrench, f_min, f_max, cables, rtol=forces::RTOL_RESIDUAL, cond_max=forces::COND_MAX, tol=1e-10, max_iter=200, threads=ThreadsArg::ALL))]
#[allow(clippy::too_many_arguments)]
fn cable_feasibility_sag<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    poses: PyReadonlyArray2<'py, f64>,
    wrench: Option<PyReadonlyArray2<'py, f64>>,
    f_min: PyReadonlyArray1<'py, f64>,
    f_max: PyReadonlyArray1<'py, f64>,
    cables: &str,
    rtol: f64,
    cond_max: f64,
    tol: f64,
    max_iter: usize,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    let mdl = &*model.inner;
    let mc = mdl.n_cables();
    let p = rows("poses", &poses, 6)?;
    let wf = match &wrench {
        Some(w) => Some(rows("wrench", w, 6)?),
        None => None,
    };
    let lo = slice1("f_min", &f_min, mc)?;
    let hi = slice1("f_max", &f_max, mc)?;
    if !(rtol.is_finite() && rtol > 0.0) || cond_max.is_nan() {
        return Err(Error::Invalid(format!("rtol must be finite and > 0 (got {rtol}), cond_max not NaN")).into());
    }
    let kind = sag::Cables::parse(cables)?;
    let fopt = forces::FeasibilityOptions { rtol, cond_max };
    let opt = sag::SagOptions { tol, max_iter };
    let mut out = Batch::new(py, p.len() / 6, sag::SagFeasOut::layout(mc))?;
    out.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        sag::sag_feasibility_into(exec, mdl, p, wf, lo, hi, kind, fopt, opt, v, st)
    })?;
    out.dict(py)
}

/// Sag-aware capacity margin of ``(N, 6)`` poses → ``(s (N,), iterations (N,), status)``.
#[pyfunction]
#[pyo3(signature = (model, poses, w_lo, w_hi, f_min, f_max, weights, cables, tol=1e-10, max_iter=200, threads=ThreadsArg::ALL))]
#[allow(clippy::too_many_arguments)]
fn cable_capacity_margin_sag<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    poses: PyReadonlyArray2<'py, f64>,
    w_lo: PyReadonlyArray2<'py, f64>,
    w_hi: PyReadonlyArray2<'py, f64>,
    f_min: PyReadonlyArray1<'py, f64>,
    f_max: PyReadonlyArray1<'py, f64>,
    weights: PyReadonlyArray1<'py, f64>,
    cables: &str,
    tol: f64,
    max_iter: usize,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyTuple>> {
    let mdl = &*model.inner;
    let mc = mdl.n_cables();
    let p = rows("poses", &poses, 6)?;
    let bl = rows("w_lo", &w_lo, 6)?;
    let bh = rows("w_hi", &w_hi, 6)?;
    let lo = slice1("f_min", &f_min, mc)?;
    let hi = slice1("f_max", &f_max, mc)?;
    let ws = slice1("weights", &weights, 6)?;
    let mut wa = [0.0; 6];
    wa.copy_from_slice(ws);
    let kind = sag::Cables::parse(cables)?;
    let opt = sag::SagOptions { tol, max_iter };
    let mut out = Batch::new(py, p.len() / 6, sag::SagCapOut::layout())?;
    out.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        sag::sag_capacity_margin_into(exec, mdl, p, bl, bh, lo, hi, &wa, kind, opt, v, st)
    })?;
    out.tuple(py)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(cable_feasibility_sag, m)?)?;
    m.add_function(wrap_pyfunction!(cable_capacity_margin_sag, m)?)?;
    m.add_function(wrap_pyfunction!(nnls_batch, m)?)?;
    m.add_function(wrap_pyfunction!(bvls_batch, m)?)?;
    m.add_function(wrap_pyfunction!(cable_feasibility, m)?)?;
    m.add_function(wrap_pyfunction!(cable_capacity_margin, m)?)?;
    Ok(())
}
