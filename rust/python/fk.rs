//! Bindings for the polynomial root finder and the H4 forward kinematics.

use super::h4::PyH4Model;
use super::run::{Batch, ThreadsArg};
use super::util::{array, rows, vector};
use crate::h4::fk::{self, TrackOptions};
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// The rows of an ``(N, n+1)`` coefficient array: `(coefficients, n + 1, N)`, with
/// `1 ≤ n + 1 ≤ MAX_DEGREE + 1` checked (`what` names the call in the error).
fn poly_rows<'a>(what: &str, coeffs: &'a PyReadonlyArray2<'_, f64>) -> PyResult<(&'a [f64], usize, usize)> {
    let k = coeffs.shape()[1];
    if k == 0 || k > crate::roots::MAX_DEGREE + 1 {
        return Err(crate::Error::Invalid(format!("{}: {} coefficients per row; expected 1..={}", what, k, crate::roots::MAX_DEGREE + 1)).into());
    }
    Ok((rows("coeffs", coeffs, k)?, k, coeffs.shape()[0]))
}

/// Roots of ``(N, n+1)`` real polynomials (highest power first) →
/// ``(re (N, n), im (N, n), flags (N, n) u8, degree (N,) u32, status (N,))``; NaN-padded
/// where leading zeros lower the degree (degree 0 for non-finite rows).
#[pyfunction]
#[pyo3(signature = (coeffs, threads=ThreadsArg::ALL))]
fn poly_roots<'py>(py: Python<'py>, coeffs: PyReadonlyArray2<'py, f64>, threads: ThreadsArg) -> PyResult<Bound<'py, PyTuple>> {
    let (c, k, n) = poly_rows("roots", &coeffs)?;
    let mut b = Batch::new(py, n, crate::roots::RootsOut::layout(k - 1))?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        crate::roots::roots_into(exec, c, k, v, st)
    })?;
    b.tuple(py)
}

/// Real roots of ``(N, n+1)`` polynomials → ``(roots (N, n) ascending NaN-padded,
/// count (N,) u32, exact (N,) bool, status (N,))`` (``rust/real_roots.rs``).
#[pyfunction]
#[pyo3(signature = (coeffs, threads=ThreadsArg::ALL))]
fn poly_real_roots<'py>(py: Python<'py>, coeffs: PyReadonlyArray2<'py, f64>, threads: ThreadsArg) -> PyResult<Bound<'py, PyTuple>> {
    let (c, k, n) = poly_rows("real_roots", &coeffs)?;
    let mut b = Batch::new(py, n, crate::real_roots::RealRootsOut::layout(k - 1))?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        crate::real_roots::real_roots_into(exec, c, k, v, st)
    })?;
    b.tuple(py)
}

/// H4 FK of ``(N, 4)`` actuator vectors → ``(poses (N, M, 4), residuals (N, M, 4),
/// branches (N, M, 4), near_singular (N, M) bool, count (N,) u32, poly (N, R + 1),
/// theta0 (N,), status (N,))`` with M = MAX_MODES, R = MAX_ROOTS, NaN padding; ``poly``
/// the direct polynomial, left-padded with zeros (NaN for non-finite q).
#[pyfunction]
#[pyo3(signature = (model, q, threads=ThreadsArg::ALL))]
fn h4_fk<'py>(py: Python<'py>, model: &PyH4Model, q: PyReadonlyArray2<'py, f64>, threads: ThreadsArg) -> PyResult<Bound<'py, PyTuple>> {
    let (m, qs) = (&*model.inner, rows("q", &q, 4)?);
    let mut b = Batch::new(py, qs.len() / 4, fk::FkOut::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        fk::fk_into(exec, m, qs, v, st)
    })?;
    b.tuple(py)
}

/// Direct FK polynomial (highest power first) of ``(N, 4)`` actuator vectors at ``theta0``
/// (``None``: the rotation guard) → ``(coeffs (N, ncoef), theta0 (N,), status (N,))``.
#[pyfunction]
#[pyo3(signature = (model, q, theta0=None, threads=ThreadsArg::ALL))]
fn h4_fk_polynomial<'py>(
    py: Python<'py>,
    model: &PyH4Model,
    q: PyReadonlyArray2<'py, f64>,
    theta0: Option<f64>,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyTuple>> {
    let (m, qs) = (&*model.inner, rows("q", &q, 4)?);
    if let Some(t) = theta0 {
        if !t.is_finite() {
            return Err(crate::Error::NonFinite { name: "theta0".into(), index: 0 }.into());
        }
    }
    let mut b = Batch::new(py, qs.len() / 4, fk::FkPolyOut::layout(fk::fk_polynomial_width(m)?))?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        fk::fk_polynomial_into(exec, m, qs, theta0, v, st)
    })?;
    b.tuple(py)
}

/// FK tracking along ``q_traj (N, 4)`` from ``pose0 (4,)`` → ``(poses (N, 4), iterations
/// (N,), fallback (N,) u8, branches (N, 4), label (4,))``. Raises UnreachablePoseError when
/// no assembly mode continues the trajectory.
#[pyfunction]
#[pyo3(signature = (model, q_traj, pose0, max_iter=12, max_dtheta=0.25, max_dx_rel=0.1, singular_rcond=1e-7))]
#[allow(clippy::too_many_arguments)]
fn h4_fk_track<'py>(
    py: Python<'py>,
    model: &PyH4Model,
    q_traj: PyReadonlyArray2<'py, f64>,
    pose0: PyReadonlyArray1<'py, f64>,
    max_iter: usize,
    max_dtheta: f64,
    max_dx_rel: f64,
    singular_rcond: f64,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let n = q_traj.shape()[0];
    let flat = rows("q_traj", &q_traj, 4)?;
    let p0 = vector("pose0", &pose0, 4)?;
    let p0 = [p0[0], p0[1], p0[2], p0[3]];
    if !(max_dtheta > 0.0 && max_dx_rel > 0.0 && singular_rcond >= 0.0 && max_iter >= 1 && max_iter <= 1000) {
        return Err(crate::Error::Invalid("fk_track: need max_iter in 1..=1000, max_dtheta > 0, max_dx_rel > 0, singular_rcond >= 0".into()).into());
    }
    let o = TrackOptions { max_iter, max_dtheta, max_dx_rel, singular_rcond };
    let m = model.inner.clone();
    let tr = py.detach(|| fk::fk_track(&m, flat, &p0, &o))?;
    Ok(vec![
        array(py, tr.poses, &[n, 4])?,
        array(py, tr.iterations, &[n])?,
        array(py, tr.fallback, &[n])?,
        array(py, tr.branches, &[n, 4])?,
        array(py, tr.label.to_vec(), &[4])?,
    ])
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(poly_roots, m)?)?;
    m.add_function(wrap_pyfunction!(poly_real_roots, m)?)?;
    m.add_function(wrap_pyfunction!(h4_fk, m)?)?;
    m.add_function(wrap_pyfunction!(h4_fk_polynomial, m)?)?;
    m.add_function(wrap_pyfunction!(h4_fk_track, m)?)?;
    Ok(())
}
