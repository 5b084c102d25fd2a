//! Bindings for the singularity analyses: H4 governing lines, singularity measures and
//! LCAA (chapter §4), and the cable LSM determinant det J2 (Su et al. Eq. 39).

use super::cable::PyCableModel;
use super::h4::PyH4Model;
use super::util::{array, rows, vector};
use crate::cable::lsm;
use crate::h4::{lcaa, lines};
use nalgebra::Vector3;
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

fn four(name: &str, a: &PyReadonlyArray1<'_, f64>) -> Result<[f64; 4], crate::Error> {
    let s = vector(name, a, 4)?;
    Ok([s[0], s[1], s[2], s[3]])
}

fn rod_dirs(u: &PyReadonlyArray2<'_, f64>) -> Result<[Vector3<f64>; 4], crate::Error> {
    let s = rows("u", u, 3)?;
    if s.len() != 12 {
        return Err(crate::Error::shape("u", "(4, 3)", u.shape()));
    }
    let mut out = [Vector3::zeros(); 4];
    for i in 0..4 {
        let v = Vector3::new(s[3 * i], s[3 * i + 1], s[3 * i + 2]);
        let n = v.norm();
        if !(n > 0.0) || !n.is_finite() {
            return Err(crate::Error::Invalid(format!("u: row {} must be a finite nonzero direction", i)));
        }
        out[i] = v / n;
    }
    Ok(out)
}

/// Governing lines J_S (Eq. 51) of ``(N, 4)`` poses → ``(J (N, 6, 6), status (N,))``.
#[pyfunction]
#[pyo3(signature = (model, poses, branch, u, threads=0))]
fn h4_governing_lines<'py>(
    py: Python<'py>,
    model: &PyH4Model,
    poses: PyReadonlyArray2<'py, f64>,
    branch: PyReadonlyArray1<'py, f64>,
    u: PyReadonlyArray2<'py, f64>,
    threads: usize,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let n = poses.shape()[0];
    let flat = rows("poses", &poses, 4)?;
    let br = four("branch", &branch)?;
    let uu = rod_dirs(&u)?;
    let m = model.inner.clone();
    let t = super::util::threads(threads);
    let (j, st) = py.detach(|| lines::governing_lines_batch(&m, &uu, flat, &br, t))?;
    Ok((array(py, j, &[n, 6, 6])?, array(py, st, &[n])?))
}

/// Singularity measures of ``(N, 4)`` poses → ``(values (N, 20), status (N,))``; column
/// order documented in ``rust/h4/lines.rs`` (``SING_WIDTH``); ``classify=False`` skips
/// the SVD/Grassmann columns (NaN).
#[pyfunction]
#[pyo3(signature = (model, poses, branch, u, rank_rtol=lines::RANK_RTOL, meet_atol=lines::MEET_ATOL, classify=true, threads=0))]
#[allow(clippy::too_many_arguments)]
fn h4_singularities<'py>(
    py: Python<'py>,
    model: &PyH4Model,
    poses: PyReadonlyArray2<'py, f64>,
    branch: PyReadonlyArray1<'py, f64>,
    u: PyReadonlyArray2<'py, f64>,
    rank_rtol: f64,
    meet_atol: f64,
    classify: bool,
    threads: usize,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let n = poses.shape()[0];
    let flat = rows("poses", &poses, 4)?;
    let br = four("branch", &branch)?;
    let uu = rod_dirs(&u)?;
    if !(rank_rtol.is_finite() && rank_rtol >= 0.0 && meet_atol.is_finite() && meet_atol >= 0.0) {
        return Err(crate::Error::Invalid("rank_rtol and meet_atol must be finite and >= 0".into()).into());
    }
    let m = model.inner.clone();
    let t = super::util::threads(threads);
    let (v, st) = py.detach(|| lines::singularities_batch(&m, &uu, flat, &br, rank_rtol, meet_atol, classify, t))?;
    Ok((array(py, v, &[n, lines::SING_WIDTH])?, array(py, st, &[n])?))
}

/// LCAA (Eqs. 58-60) of the governing lines at ``(N, 4)`` poses → ``(values (N, 19),
/// status (N,))``: complex (6), axis (6), pitch, eigenvalue, sigma, eigenvalues (3),
/// degenerate.
#[pyfunction]
#[pyo3(signature = (model, poses, branch, u, threads=0))]
fn h4_lcaa<'py>(
    py: Python<'py>,
    model: &PyH4Model,
    poses: PyReadonlyArray2<'py, f64>,
    branch: PyReadonlyArray1<'py, f64>,
    u: PyReadonlyArray2<'py, f64>,
    threads: usize,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let n = poses.shape()[0];
    let flat = rows("poses", &poses, 4)?;
    let br = four("branch", &branch)?;
    let uu = rod_dirs(&u)?;
    let m = model.inner.clone();
    let t = super::util::threads(threads);
    let (v, st) = py.detach(|| lcaa::lcaa_batch(&m, &uu, flat, &br, t))?;
    Ok((array(py, v, &[n, lcaa::LCAA_WIDTH])?, array(py, st, &[n])?))
}

/// det J2 of the LSM (Su Eq. 39 = l_1⋯l_6 det J) of ``(N, 6)`` poses →
/// ``(values (N, 3) [det_j2, det_j, prod_l], status (N,))``. Six-cable robots only.
#[pyfunction]
#[pyo3(signature = (model, poses, threads=0))]
fn cable_det_j2<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    poses: PyReadonlyArray2<'py, f64>,
    threads: usize,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let n = poses.shape()[0];
    let flat = rows("poses", &poses, 6)?;
    let m = model.inner.clone();
    let t = super::util::threads(threads);
    let (v, st) = py.detach(|| lsm::det_j2_batch(&m, flat, t))?;
    Ok((array(py, v, &[n, 3])?, array(py, st, &[n])?))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(h4_governing_lines, m)?)?;
    m.add_function(wrap_pyfunction!(h4_singularities, m)?)?;
    m.add_function(wrap_pyfunction!(h4_lcaa, m)?)?;
    m.add_function(wrap_pyfunction!(cable_det_j2, m)?)?;
    Ok(())
}
