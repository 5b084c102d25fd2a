//! Bindings for the sag-aware sensitivity, stiffness eigenvalues and scan metrics
//! (`crate::cable::stiffness`).

use super::cable::PyCableModel;
use super::run::{Batch, ThreadsArg};
use super::util::rows;
use crate::cable::stiffness::{self, SensModel};
use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The checked arguments shared by the sensitivity kernels: poses (N, 6), unstretched
/// lengths (N or 1, m) if given, and the cable model (valid for this robot).
fn sens_args<'a>(
    m: &crate::cable::CableModel,
    poses: &'a PyReadonlyArray2<'_, f64>,
    unstretched: Option<&'a PyReadonlyArray2<'_, f64>>,
    kind: &str,
) -> PyResult<(&'a [f64], Option<&'a [f64]>, SensModel)> {
    let p = rows("poses", poses, 6)?;
    let l0 = match unstretched {
        Some(a) => Some(rows("unstretched", a, m.n_cables())?),
        None => None,
    };
    let kind = SensModel::parse(kind)?;
    stiffness::check_sens_model(m, kind, l0.is_some())?;
    Ok((p, l0, kind))
}

/// Sensitivity of the equilibrium at ``(N, 6)`` poses with unstretched lengths ``(N, m)``,
/// ``(1, m)`` or ``None`` (from the statics, m = 6) → dict ``sensitivity (N, 6, m),
/// twist (N, 6, m), anchors (N, 6, 6m), dwrench (N, 6, m), stiffness_twist (N, 6, 6),
/// eigenvalues (N, 6), sag_sigma_min (N,), unstretched (N, m), residual (N,), status``.
/// ``kind``: ``"rigid" | "straight" | "catenary" | "elastic"``.
#[pyfunction]
#[pyo3(signature = (model, poses, unstretched=None, kind="catenary", threads=ThreadsArg::ALL))]
fn cable_sensitivity<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    poses: PyReadonlyArray2<'py, f64>,
    unstretched: Option<PyReadonlyArray2<'py, f64>>,
    kind: &str,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    let m = &*model.inner;
    let nc = m.n_cables();
    let (p, l0, kind) = sens_args(m, &poses, unstretched.as_ref(), kind)?;
    let mut b = Batch::new(py, poses.shape()[0], stiffness::SensOut::layout(nc))?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        stiffness::sensitivity_into(exec, m, kind, p, l0, v, st)
    })?;
    b.dict(py)
}

/// Scan metrics of ``(N, 6)`` poses → dict ``stiffness_min_eig (N,), sag_sigma_min (N,),
/// status (N,)`` (see ``cable_sensitivity`` for the arguments).
#[pyfunction]
#[pyo3(signature = (model, poses, unstretched=None, kind="catenary", threads=ThreadsArg::ALL))]
fn cable_sag_metrics<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    poses: PyReadonlyArray2<'py, f64>,
    unstretched: Option<PyReadonlyArray2<'py, f64>>,
    kind: &str,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    let m = &*model.inner;
    let (p, l0, kind) = sens_args(m, &poses, unstretched.as_ref(), kind)?;
    let mut b = Batch::new(py, poses.shape()[0], stiffness::SagMetricsOut::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        stiffness::sag_metrics_into(exec, m, kind, p, l0, v, st)
    })?;
    b.dict(py)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(cable_sensitivity, m)?)?;
    m.add_function(wrap_pyfunction!(cable_sag_metrics, m)?)?;
    Ok(())
}
