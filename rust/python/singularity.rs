//! Bindings for the singularity analyses: H4 governing lines, singularity measures and
//! LCAA (chapter §4), and the cable LSM determinant det J2 (Su et al. Eq. 39).

use super::cable::PyCableModel;
use super::h4::PyH4Model;
use super::run::{Batch, ThreadsArg};
use super::util::{rows, vector};
use crate::cable::lsm;
use crate::h4::{lcaa, lines};
use nalgebra::Vector3;
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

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
#[pyo3(signature = (model, poses, branch, u, threads=ThreadsArg::ALL))]
fn h4_governing_lines<'py>(
    py: Python<'py>,
    model: &PyH4Model,
    poses: PyReadonlyArray2<'py, f64>,
    branch: PyReadonlyArray1<'py, f64>,
    u: PyReadonlyArray2<'py, f64>,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyTuple>> {
    let (m, p, br, uu) = (&*model.inner, rows("poses", &poses, 4)?, four("branch", &branch)?, rod_dirs(&u)?);
    let mut b = Batch::new(py, p.len() / 4, lines::LinesOut::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        lines::governing_lines_into(exec, m, &uu, p, &br, v, st)
    })?;
    b.tuple(py)
}

/// Singularity measures of ``(N, 4)`` poses → dict of arrays: ``det``, ``constraint``,
/// ``constraint_raw``, ``parallel``, ``klein_max``, ``rank_ratio`` (N,); ``c_norms``,
/// ``architecture`` (N, 2); ``serial``, ``rod_singular_values`` (N, 4); ``rank`` (N,)
/// int64 (−1 = not classified); ``condition`` (N,) uint8 line-condition code (255 = none);
/// ``status`` (N,). ``classify=False`` skips the SVD/Grassmann outputs.
#[pyfunction]
#[pyo3(signature = (model, poses, branch, u, rank_rtol=lines::RANK_RTOL, meet_atol=lines::MEET_ATOL, classify=true, threads=ThreadsArg::ALL))]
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
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    let (m, p, br, uu) = (&*model.inner, rows("poses", &poses, 4)?, four("branch", &branch)?, rod_dirs(&u)?);
    if !(rank_rtol.is_finite() && rank_rtol >= 0.0 && meet_atol.is_finite() && meet_atol >= 0.0) {
        return Err(crate::Error::Invalid("rank_rtol and meet_atol must be finite and >= 0".into()).into());
    }
    let mut b = Batch::new(py, p.len() / 4, lines::SingOut::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        lines::singularities_into(exec, m, &uu, p, &br, rank_rtol, meet_atol, classify, v, st)
    })?;
    b.dict(py)
}

/// LCAA (Eqs. 58-60) of the governing lines at ``(N, 4)`` poses → dict of arrays:
/// ``complex``, ``axis`` (N, 6); ``pitch``, ``eigenvalue``, ``sigma`` (N,);
/// ``eigenvalues`` (N, 3); ``degenerate`` (N,) bool; ``status`` (N,).
#[pyfunction]
#[pyo3(signature = (model, poses, branch, u, threads=ThreadsArg::ALL))]
fn h4_lcaa<'py>(
    py: Python<'py>,
    model: &PyH4Model,
    poses: PyReadonlyArray2<'py, f64>,
    branch: PyReadonlyArray1<'py, f64>,
    u: PyReadonlyArray2<'py, f64>,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    let (m, p, br, uu) = (&*model.inner, rows("poses", &poses, 4)?, four("branch", &branch)?, rod_dirs(&u)?);
    let mut b = Batch::new(py, p.len() / 4, lcaa::LcaaOut::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        lcaa::lcaa_into(exec, m, &uu, p, &br, v, st)
    })?;
    b.dict(py)
}

/// det J2 of the LSM (Su Eq. 39 = l_1⋯l_6 det J) of ``(N, 6)`` poses → a dict of (N,)
/// arrays ``det_j2``, ``det_j``, ``prod_l`` and ``status``. Six-cable robots only.
#[pyfunction]
#[pyo3(signature = (model, poses, threads=ThreadsArg::ALL))]
fn cable_det_j2<'py>(py: Python<'py>, model: &PyCableModel, poses: PyReadonlyArray2<'py, f64>, threads: ThreadsArg) -> PyResult<Bound<'py, PyDict>> {
    let (m, p) = (&*model.inner, rows("poses", &poses, 6)?);
    let mut b = Batch::new(py, p.len() / 6, lsm::DetJ2Out::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        lsm::det_j2_into(exec, m, p, v, st)
    })?;
    b.dict(py)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(h4_governing_lines, m)?)?;
    m.add_function(wrap_pyfunction!(h4_singularities, m)?)?;
    m.add_function(wrap_pyfunction!(h4_lcaa, m)?)?;
    m.add_function(wrap_pyfunction!(cable_det_j2, m)?)?;
    Ok(())
}
