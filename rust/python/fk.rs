//! Bindings for the polynomial root finder and the H4 forward kinematics.

use super::h4::PyH4Model;
use super::util::{array, rows, vector};
use crate::h4::fk::{self, TrackOptions, MAX_MODES, MAX_ROOTS};
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// Roots of ``(N, n+1)`` real polynomials (highest power first) →
/// ``(re (N, n), im (N, n), flags (N, n) u8, degree (N,), status (N,))``; NaN-padded
/// where leading zeros lower the degree.
#[pyfunction]
#[pyo3(signature = (coeffs, threads=0))]
fn poly_roots<'py>(
    py: Python<'py>,
    coeffs: PyReadonlyArray2<'py, f64>,
    threads: usize,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let shape = coeffs.shape().to_vec();
    let (n, k) = (shape[0], shape[1]);
    let flat = rows("coeffs", &coeffs, k)?;
    let t = super::util::threads(threads);
    let r = py.detach(|| crate::roots::roots_batch(flat, k, t))?;
    let w = k.saturating_sub(1);
    let flags: Vec<u8> = r.flags.iter().map(|&f| f as u8).collect();
    Ok((
        array(py, r.re, &[n, w])?,
        array(py, r.im, &[n, w])?,
        array(py, flags, &[n, w])?,
        array(py, r.degree, &[n])?,
        array(py, r.status, &[n])?,
    ))
}

/// H4 FK of ``(N, 4)`` actuator vectors → ``(poses (N, M, 4), residuals (N, M, 4),
/// branches (N, M, 4), near_singular (N, M), count (N,), roots (N, R, 2), theta0 (N,),
/// status (N,))`` with M = MAX_MODES, R = MAX_ROOTS, NaN padding.
#[pyfunction]
#[pyo3(signature = (model, q, threads=0))]
#[allow(clippy::type_complexity)]
fn h4_fk<'py>(
    py: Python<'py>,
    model: &PyH4Model,
    q: PyReadonlyArray2<'py, f64>,
    threads: usize,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let n = q.shape()[0];
    let flat = rows("q", &q, 4)?;
    let m = model.inner.clone();
    let t = super::util::threads(threads);
    let b = py.detach(|| fk::fk_batch(&m, flat, t))?;
    Ok(vec![
        array(py, b.poses, &[n, MAX_MODES, 4])?,
        array(py, b.residuals, &[n, MAX_MODES, 4])?,
        array(py, b.branches, &[n, MAX_MODES, 4])?,
        array(py, b.near_singular, &[n, MAX_MODES])?,
        array(py, b.count, &[n])?,
        array(py, b.roots, &[n, MAX_ROOTS, 2])?,
        array(py, b.theta0, &[n])?,
        array(py, b.status, &[n])?,
    ])
}

/// Direct FK polynomial (highest power first) of ``(N, 4)`` actuator vectors at ``theta0``
/// (``None``: the rotation guard) → ``(coeffs (N, ncoef), theta0 (N,), status (N,))``.
#[pyfunction]
#[pyo3(signature = (model, q, theta0=None))]
fn h4_fk_polynomial<'py>(
    py: Python<'py>,
    model: &PyH4Model,
    q: PyReadonlyArray2<'py, f64>,
    theta0: Option<f64>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let n = q.shape()[0];
    let flat = rows("q", &q, 4)?;
    if let Some(t) = theta0 {
        if !t.is_finite() {
            return Err(crate::Error::NonFinite { name: "theta0".into(), index: 0 }.into());
        }
    }
    let m = model.inner.clone();
    let (c, t0, st, k) = py.detach(|| fk::fk_polynomial_batch(&m, flat, theta0))?;
    Ok((array(py, c, &[n, k])?, array(py, t0, &[n])?, array(py, st, &[n])?))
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
    m.add_function(wrap_pyfunction!(h4_fk, m)?)?;
    m.add_function(wrap_pyfunction!(h4_fk_polynomial, m)?)?;
    m.add_function(wrap_pyfunction!(h4_fk_track, m)?)?;
    Ok(())
}
