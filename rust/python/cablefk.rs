//! Bindings for the cable-robot forward kinematics, cable wrench and stiffness
//! (`crate::cable::fk`).

use super::cable::PyCableModel;
use super::run::{Batch, ThreadsArg};
use super::util::rows;
use crate::cable::fk::{self, FkModel, FkOptions};
use super::util::{array, vector};
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn options(kind: &str, max_iter: usize, tol: f64, residual_tol: f64) -> Result<FkOptions, crate::Error> {
    Ok(FkOptions { model: FkModel::parse(kind)?, max_iter, tol, residual_tol })
}

/// Forward kinematics of ``(N, m)`` cable lengths (straight lengths, or unstretched
/// lengths for the sag models) from ``guess`` ``(N, 6)`` or ``(1, 6)`` → dict
/// ``pose (N, 6), residual (N,), iterations (N,) u32, converged (N,) bool, H (N, m),
/// V (N, m), status (N,)``.
#[pyfunction]
#[pyo3(signature = (model, lengths, guess, kind="straight", max_iter=100, tol=1e-12, residual_tol=1e-6, threads=ThreadsArg::ALL))]
#[allow(clippy::too_many_arguments)]
fn cable_fk<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    lengths: PyReadonlyArray2<'py, f64>,
    guess: PyReadonlyArray2<'py, f64>,
    kind: &str,
    max_iter: usize,
    tol: f64,
    residual_tol: f64,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    let m = &*model.inner;
    let nc = m.n_cables();
    let l = rows("lengths", &lengths, nc)?;
    let g = rows("guess", &guess, 6)?;
    let opt = options(kind, max_iter, tol, residual_tol)?;
    fk::check_options(m, &opt)?;
    let mut b = Batch::new(py, lengths.shape()[0], fk::FkOut::layout(nc))?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        fk::fk_into(exec, m, l, g, &opt, v, st)
    })?;
    b.dict(py)
}

/// Tracking FK: ``lengths`` ``(K, t·m)`` (K trajectories of t steps), ``pose0`` ``(K, 6)``
/// or ``(1, 6)`` → dict ``pose (K, t, 6), residual, iterations, converged, step_status
/// (K, t), H, V (K, t, m), status (K,)``.
#[pyfunction]
#[pyo3(signature = (model, lengths, t, pose0, kind="straight", max_iter=100, tol=1e-12, residual_tol=1e-6, threads=ThreadsArg::ALL))]
#[allow(clippy::too_many_arguments)]
fn cable_fk_track<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    lengths: PyReadonlyArray2<'py, f64>,
    t: usize,
    pose0: PyReadonlyArray2<'py, f64>,
    kind: &str,
    max_iter: usize,
    tol: f64,
    residual_tol: f64,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    let m = &*model.inner;
    let nc = m.n_cables();
    if t == 0 {
        return Err(crate::Error::Invalid("fk_track: the trajectory needs at least one step".into()).into());
    }
    let w = t.checked_mul(nc).ok_or_else(|| crate::Error::Invalid("fk_track: trajectory too long".into()))?;
    let l = rows("lengths", &lengths, w)?;
    let g = rows("pose0", &pose0, 6)?;
    let opt = options(kind, max_iter, tol, residual_tol)?;
    fk::check_options(m, &opt)?;
    let mut b = Batch::new(py, lengths.shape()[0], fk::TrackOut::layout(t, nc))?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        fk::fk_track_into(exec, m, l, t, g, &opt, v, st)
    })?;
    b.dict(py)
}

/// Net cable wrench ``[F; M about p]`` and stiffness ``−∂W/∂[x, y, z, α, β, γ]`` of
/// ``(N, 6)`` poses with unstretched lengths ``(N, m)`` or ``(1, m)`` → dict ``wrench
/// (N, 6), stiffness (N, 6, 6), H (N, m), V (N, m), status (N,)``.
#[pyfunction]
#[pyo3(signature = (model, poses, unstretched, kind="catenary", threads=ThreadsArg::ALL))]
fn cable_wrench<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    poses: PyReadonlyArray2<'py, f64>,
    unstretched: PyReadonlyArray2<'py, f64>,
    kind: &str,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    let m = &*model.inner;
    let nc = m.n_cables();
    let p = rows("poses", &poses, 6)?;
    let l0 = rows("unstretched", &unstretched, nc)?;
    let kind = FkModel::parse(kind)?;
    fk::check_wrench_model(m, kind)?;
    let mut b = Batch::new(py, poses.shape()[0], fk::WrenchOut::layout(nc))?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        fk::wrench_into(exec, m, kind, p, l0, v, st)
    })?;
    b.dict(py)
}

/// Every equilibrium found by multi-start sag FK: ``lengths`` ``(N, m)`` unstretched
/// lengths, starts at the box centre then Halton points in ``[lo, hi]`` (6,) each →
/// dict ``count, n_stable, n_converged (N,) u32; pose (N, S, 6), residual (N, S),
/// stable (N, S) bool, eig (N, S, 6), status (N, S) u8, H, V (N, S, m), start (N, S) u32``
/// (S = n_starts; slot j < count holds the j-th distinct equilibrium in start order).
#[pyfunction]
#[pyo3(signature = (model, lengths, lo, hi, n_starts=64, kind="catenary", max_iter=100, tol=1e-12, threads=ThreadsArg::ALL))]
#[allow(clippy::too_many_arguments)]
fn cable_fk_equilibria<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    lengths: PyReadonlyArray2<'py, f64>,
    lo: PyReadonlyArray1<'py, f64>,
    hi: PyReadonlyArray1<'py, f64>,
    n_starts: usize,
    kind: &str,
    max_iter: usize,
    tol: f64,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    let m = model.inner.clone();
    let nc = m.n_cables();
    let l = rows("lengths", &lengths, nc)?.to_vec();
    let mut a = [0.0; 6];
    let mut b = [0.0; 6];
    a.copy_from_slice(vector("lo", &lo, 6)?);
    b.copy_from_slice(vector("hi", &hi, 6)?);
    let opt = options(kind, max_iter, tol, 1e-6)?;
    let r = py.detach(|| fk::equilibria(&m, &l, &a, &b, n_starts, &opt, threads.0))?;
    let (n, s) = (r.n, r.slots);
    let d = PyDict::new(py);
    d.set_item("count", array(py, r.count, &[n])?)?;
    d.set_item("n_stable", array(py, r.n_stable, &[n])?)?;
    d.set_item("n_converged", array(py, r.n_converged, &[n])?)?;
    d.set_item("pose", array(py, r.pose, &[n, s, 6])?)?;
    d.set_item("residual", array(py, r.residual, &[n, s])?)?;
    d.set_item("stable", array(py, r.stable, &[n, s])?)?;
    d.set_item("eig", array(py, r.eig, &[n, s, 6])?)?;
    d.set_item("status", array(py, r.status, &[n, s])?)?;
    d.set_item("H", array(py, r.big_h, &[n, s, nc])?)?;
    d.set_item("V", array(py, r.v, &[n, s, nc])?)?;
    d.set_item("start", array(py, r.start, &[n, s])?)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(cable_fk, m)?)?;
    m.add_function(wrap_pyfunction!(cable_fk_track, m)?)?;
    m.add_function(wrap_pyfunction!(cable_wrench, m)?)?;
    m.add_function(wrap_pyfunction!(cable_fk_equilibria, m)?)?;
    Ok(())
}
