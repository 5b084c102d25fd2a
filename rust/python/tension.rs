//! Bindings for the tension distribution (m ≥ 6): from batched Jacobians or from a cable
//! model and poses. Results come back as a dict built from one field list.

use super::cable::PyCableModel;
use super::util::{array, rows, vector};
use crate::forces::tension::{self, TdMethod, TdOptions, TdOutcome, TensionBatch};
use crate::forces::RTOL_RESIDUAL;
use crate::Error;
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArrayMethods};
use super::run::{Batch, ThreadsArg};
use crate::forces::sag;
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn options(method: &str, fallback: Option<&str>, rtol: f64) -> Result<TdOptions, Error> {
    let names = || TdMethod::ALL.iter().map(|m| m.name()).collect::<Vec<_>>().join(", ");
    let method = TdMethod::parse(method).ok_or_else(|| Error::Invalid(format!("unknown method {method:?}; choose from {}, exact", names())))?;
    let fallback = match fallback {
        None => None,
        Some(f) => match TdMethod::parse(f) {
            Some(fb @ (TdMethod::Qp | TdMethod::LpSum | TdMethod::LpMax)) => Some(fb),
            _ => return Err(Error::Invalid(format!("unknown fallback {f:?}; choose from 'qp' ('exact'), 'lp-sum', 'lp-max' or None"))),
        },
    };
    Ok(TdOptions { method, fallback, rtol })
}

fn to_dict<'py>(py: Python<'py>, out: TensionBatch, n: usize, m: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("tensions", array(py, out.tensions, &[n, m])?)?;
    d.set_item("residual", array(py, out.residual, &[n])?)?;
    d.set_item("outcome", array(py, out.outcome, &[n])?)?;
    d.set_item("method", array(py, out.method, &[n])?)?;
    d.set_item("dropped", array(py, out.dropped, &[n])?)?;
    d.set_item("status", array(py, out.status, &[n])?)?;
    Ok(d)
}

/// Tension distribution of batched Jacobians ``J (N, m, 6)`` and applied wrenches
/// ``w (N, 6)`` with bounds ``f_min, f_max (m,)``. ``method``: "auto", "closed-form",
/// "improved", "qp" (= "exact"), "lp-sum", "lp-max"; ``fallback`` (auto only): "qp",
/// "lp-sum", "lp-max" or None. Returns a dict: ``tensions (N, m)``, ``residual (N,)``,
/// ``outcome (N,) u8``, ``method (N,) u8`` (the method used), ``dropped (N,) u32``,
/// ``status (N,) u8`` (see :func:`tension_code_names`).
#[pyfunction]
#[pyo3(signature = (jac, w, f_min, f_max, method="auto", fallback=Some("qp"), rtol=RTOL_RESIDUAL, threads=ThreadsArg::ALL))]
#[allow(clippy::too_many_arguments)]
fn tension_distribution_batch<'py>(
    py: Python<'py>,
    jac: PyReadonlyArray3<'py, f64>,
    w: PyReadonlyArray2<'py, f64>,
    f_min: PyReadonlyArray1<'py, f64>,
    f_max: PyReadonlyArray1<'py, f64>,
    method: &str,
    fallback: Option<&str>,
    rtol: f64,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    let sh = jac.shape().to_vec();
    let (n, m) = (sh[0], sh[1]);
    if sh[2] != 6 {
        return Err(Error::shape("J", "(N, m, 6)", &sh).into());
    }
    let jf = jac.as_slice().map_err(|_| Error::Invalid("J: array must be C-contiguous".into()))?;
    let wf = rows("w", &w, 6)?;
    if w.shape()[0] != n {
        return Err(Error::shape("w", format!("({n}, 6)"), w.shape()).into());
    }
    let lo = vector("f_min", &f_min, m)?;
    let hi = vector("f_max", &f_max, m)?;
    let opt = options(method, fallback, rtol)?;
    let t = threads.0;
    let out = py.detach(|| tension::tension_batch(jf, wf, m, lo, hi, opt, t))?;
    to_dict(py, out, n, m)
}

/// Tension distribution of a cable robot at ``(N, 6)`` poses: Jacobians from the
/// straight-line kinematics; ``wrench`` ``(N, 6)`` or None (platform weight at the COM).
/// Same options and dict as :func:`tension_distribution_batch`; ``status`` SINGULAR marks a
/// zero-length cable.
#[pyfunction]
#[pyo3(signature = (model, poses, wrench, f_min, f_max, method="auto", fallback=Some("qp"), rtol=RTOL_RESIDUAL, threads=ThreadsArg::ALL))]
#[allow(clippy::too_many_arguments)]
fn cable_tension_distribution<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    poses: PyReadonlyArray2<'py, f64>,
    wrench: Option<PyReadonlyArray2<'py, f64>>,
    f_min: PyReadonlyArray1<'py, f64>,
    f_max: PyReadonlyArray1<'py, f64>,
    method: &str,
    fallback: Option<&str>,
    rtol: f64,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    let n = poses.shape()[0];
    let mdl = model.inner.clone();
    let m = mdl.n_cables();
    let flat = rows("poses", &poses, 6)?;
    let wf = match &wrench {
        Some(w) => Some(rows("wrench", w, 6)?),
        None => None,
    };
    let lo = vector("f_min", &f_min, m)?;
    let hi = vector("f_max", &f_max, m)?;
    let opt = options(method, fallback, rtol)?;
    let t = threads.0;
    let out = py.detach(|| tension::tension_batch_poses(&mdl, flat, wf, lo, hi, opt, t))?;
    to_dict(py, out, n, m)
}

/// Names of the integer codes of the tension-distribution results:
/// ``{"outcome": [...], "method": [...]}`` indexed by code.
#[pyfunction]
fn tension_code_names(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let outcomes = [TdOutcome::Optimal, TdOutcome::Feasible, TdOutcome::Infeasible, TdOutcome::NotFound, TdOutcome::Invalid];
    d.set_item("outcome", outcomes.iter().map(|o| o.name()).collect::<Vec<_>>())?;
    d.set_item("method", TdMethod::ALL.iter().map(|m| m.name()).collect::<Vec<_>>())?;
    Ok(d)
}

/// Sag-aware tension distribution (``cables`` "catenary" | "elastic") at ``(N, 6)`` poses
/// → dict: ``tensions``, ``horizontal`` (N, m), ``residual``, ``outcome``, ``method``,
/// ``dropped``, ``iterations``, ``status`` (N,) (codes as :func:`tension_code_names`).
#[pyfunction]
#[pyo3(signature = (model, poses, wrench, f_min, f_max, cables, method="auto", fallback=Some("qp"), rtol=RTOL_RESIDUAL, tol=1e-10, max_iter=200, threads=ThreadsArg::ALL))]
#[allow(clippy::too_many_arguments)]
fn cable_tension_sag<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    poses: PyReadonlyArray2<'py, f64>,
    wrench: Option<PyReadonlyArray2<'py, f64>>,
    f_min: PyReadonlyArray1<'py, f64>,
    f_max: PyReadonlyArray1<'py, f64>,
    cables: &str,
    method: &str,
    fallback: Option<&str>,
    rtol: f64,
    tol: f64,
    max_iter: usize,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    let mdl = &*model.inner;
    let m = mdl.n_cables();
    let flat = rows("poses", &poses, 6)?;
    let wf = match &wrench {
        Some(w) => Some(rows("wrench", w, 6)?),
        None => None,
    };
    let lo = vector("f_min", &f_min, m)?;
    let hi = vector("f_max", &f_max, m)?;
    let td = options(method, fallback, rtol)?;
    let kind = sag::Cables::parse(cables)?;
    let opt = sag::SagOptions { tol, max_iter };
    let mut out = Batch::new(py, flat.len() / 6, sag::SagTdOut::layout(m))?;
    out.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        sag::sag_tension_into(exec, mdl, flat, wf, lo, hi, td, kind, opt, v, st)
    })?;
    out.dict(py)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(cable_tension_sag, m)?)?;
    m.add_function(wrap_pyfunction!(tension_distribution_batch, m)?)?;
    m.add_function(wrap_pyfunction!(cable_tension_distribution, m)?)?;
    m.add_function(wrap_pyfunction!(tension_code_names, m)?)?;
    Ok(())
}
