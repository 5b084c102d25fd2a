//! Bindings for sagging-cable statics (single-cable models and platform equilibrium).

use super::cable::PyCableModel;
use super::run::{Batch, ThreadsArg};
use super::util::{array, rows};
use crate::cable::catenary;
use crate::cable::catenary_batch as cb;
use crate::cable::statics::{self, CableKind, Method, StaticsOptions};
use crate::Error;
use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

fn options(model: &str, method: &str, tol: f64, max_iter: usize, warm_start: bool) -> Result<StaticsOptions, Error> {
    let kind = match model {
        "catenary" => CableKind::Catenary,
        "elastic" => CableKind::Elastic,
        "straight" => CableKind::Straight,
        other => {
            return Err(Error::Invalid(format!(
                "model must be 'catenary', 'elastic' or 'straight', got {other:?}"
            )))
        }
    };
    let method = match method {
        "newton" => Method::Newton,
        "paper" => Method::Paper,
        other => return Err(Error::Invalid(format!("method must be 'newton' or 'paper', got {other:?}"))),
    };
    Ok(StaticsOptions { kind, method, tol, max_iter, warm_start })
}

/// Platform statics with sagging cables over an ``(N, 6)`` pose array. Returns a dict of
/// arrays: ``H, V, V_base, T_platform, T_base, lengths, unstretched, straight, delta, sag``
/// (N, 6), ``cable_status`` (N, 6) uint8 (Status codes), ``cable_state`` (N, 6) uint8
/// (0 ok, 1 drooping, 2 slack, 3 too_short, 4 taut, 5 vertical), ``status`` (N,) uint8,
/// ``converged`` (N,) bool, ``iterations`` (N,) uint32, ``residual`` (N,).
#[pyfunction]
#[pyo3(signature = (model, poses, kind="catenary", method="newton", tol=1e-12, max_iter=100, warm_start=false, threads=ThreadsArg::ALL))]
#[allow(clippy::too_many_arguments)]
fn catenary_statics<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    poses: PyReadonlyArray2<'py, f64>,
    kind: &str,
    method: &str,
    tol: f64,
    max_iter: usize,
    warm_start: bool,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    let (m, p) = (&*model.inner, rows("poses", &poses, 6)?);
    let opt = options(kind, method, tol, max_iter, warm_start)?;
    statics::check_model(m, &opt)?;
    let mut b = Batch::new(py, p.len() / 6, statics::StaticsOut::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        statics::statics_into(exec, m, p, &opt, v, st)
    })?;
    b.dict(py)
}

/// World-frame points along the six cables at one pose: ``(6, n, 3)`` (base anchor
/// first), after solving the statics with ``kind``/``method``; also returns the per-pose
/// status code. Non-converged solves raise ``ConvergenceError``.
#[pyfunction]
#[pyo3(signature = (model, pose, n=101, kind="catenary", method="newton"))]
fn cable_curves<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    pose: PyReadonlyArray1<'py, f64>,
    n: usize,
    kind: &str,
    method: &str,
) -> PyResult<(Bound<'py, PyAny>, u8)> {
    let p = super::util::vector("pose", &pose, 6)?;
    let mut pz = [0.0; 6];
    pz.copy_from_slice(p);
    let opt = options(kind, method, 1e-12, 100, false)?;
    let m = model.inner.clone();
    let (pts, st) = py.detach(|| -> Result<(Vec<f64>, u8), Error> {
        let r = statics::statics(&m, &pz, &opt)?;
        Ok((statics::cable_curves(&m, &pz, &r, opt.kind, n)?, r.status.code()))
    })?;
    Ok((array(py, pts, &[6, n, 3])?, st))
}

fn same_len(names: &[&str], arrs: &[&[f64]]) -> Result<usize, Error> {
    let n = arrs[0].len();
    for (nm, a) in names.iter().zip(arrs) {
        if a.len() != n {
            return Err(Error::shape(*nm, format!("({n},)"), &[a.len()]));
        }
    }
    Ok(n)
}

fn slice1<'a>(name: &str, a: &'a PyReadonlyArray1<'_, f64>) -> Result<&'a [f64], Error> {
    a.as_slice().map_err(|_| Error::Invalid(format!("{name}: array must be contiguous")))
}

/// Inextensible catenaries from H (Su Eqs. 5-7), element-wise over 1-D arrays
/// ``s, h, H, q`` of equal length → dict of (n,) arrays (fields of ``Catenary`` plus
/// ``dV_dH`` and ``state`` codes).
#[pyfunction]
#[pyo3(signature = (s, h, big_h, q, threads=ThreadsArg::ALL))]
fn catenary_from_h<'py>(
    py: Python<'py>,
    s: PyReadonlyArray1<'py, f64>,
    h: PyReadonlyArray1<'py, f64>,
    big_h: PyReadonlyArray1<'py, f64>,
    q: PyReadonlyArray1<'py, f64>,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    let (s, h, hh, q) = (slice1("s", &s)?, slice1("h", &h)?, slice1("H", &big_h)?, slice1("q", &q)?);
    let n = same_len(&["s", "h", "H", "q"], &[s, h, hh, q])?;
    let mut b = Batch::new(py, n, cb::CatenaryOut::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        cb::catenary_from_h_into(exec, s, h, hh, q, v, st)
    })?;
    b.dict_without_status(py)
}

/// Inverse problem element-wise: catenaries of length ``L`` over spans (s, h) → dict as
/// :func:`catenary_from_h`.
#[pyfunction]
#[pyo3(signature = (s, h, length, q, threads=ThreadsArg::ALL))]
fn catenary_from_length<'py>(
    py: Python<'py>,
    s: PyReadonlyArray1<'py, f64>,
    h: PyReadonlyArray1<'py, f64>,
    length: PyReadonlyArray1<'py, f64>,
    q: PyReadonlyArray1<'py, f64>,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    let (s, h, l, q) = (slice1("s", &s)?, slice1("h", &h)?, slice1("L", &length)?, slice1("q", &q)?);
    let n = same_len(&["s", "h", "L", "q"], &[s, h, l, q])?;
    let mut b = Batch::new(py, n, cb::CatenaryOut::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        cb::catenary_from_length_into(exec, s, h, l, q, v, st)
    })?;
    b.dict_without_status(py)
}

/// Elastic catenary (Irvine) element-wise: ``(s, h, jacobian (n, 2, 3), stretched)`` for
/// 1-D arrays ``H, V, L0, q, EA`` (EA = inf: inextensible).
#[pyfunction]
#[pyo3(signature = (big_h, v, l0, q, ea, threads=ThreadsArg::ALL))]
fn elastic_catenary<'py>(
    py: Python<'py>,
    big_h: PyReadonlyArray1<'py, f64>,
    v: PyReadonlyArray1<'py, f64>,
    l0: PyReadonlyArray1<'py, f64>,
    q: PyReadonlyArray1<'py, f64>,
    ea: PyReadonlyArray1<'py, f64>,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyTuple>> {
    let (hh, vv, ll, q, ea) = (slice1("H", &big_h)?, slice1("V", &v)?, slice1("L0", &l0)?, slice1("q", &q)?, slice1("EA", &ea)?);
    let n = same_len(&["H", "V", "L0", "q", "EA"], &[hh, vv, ll, q, ea])?;
    let mut b = Batch::new(py, n, cb::ElasticOut::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        cb::elastic_catenary_into(exec, hh, vv, ll, q, ea, v, st)
    })?;
    // (s, h, jacobian, stretched): the status (always OK) is not part of this API
    b.finish(py, |b| PyTuple::new(py, [b.get("s")?, b.get("h")?, b.get("jacobian")?, b.get("stretched")?]))
}

/// Inverse elastic catenary of one cable: ``(H, V, converged, iterations, residual)``.
#[pyfunction]
#[pyo3(signature = (s, h, l0, q, ea, tol=1e-13, max_iter=100))]
fn elastic_catenary_solve(s: f64, h: f64, l0: f64, q: f64, ea: f64, tol: f64, max_iter: usize) -> (f64, f64, bool, usize, f64) {
    let r = catenary::elastic_solve(s, h, l0, q, ea, tol, max_iter.min(10_000));
    (r.big_h, r.v, r.converged, r.iterations, r.residual)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(catenary_statics, m)?)?;
    m.add_function(wrap_pyfunction!(cable_curves, m)?)?;
    m.add_function(wrap_pyfunction!(catenary_from_h, m)?)?;
    m.add_function(wrap_pyfunction!(catenary_from_length, m)?)?;
    m.add_function(wrap_pyfunction!(elastic_catenary, m)?)?;
    m.add_function(wrap_pyfunction!(elastic_catenary_solve, m)?)?;
    Ok(())
}
