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

/// Turn the five inputs of :func:`elastic_catenary_solve` into contiguous float64 arrays
/// of one broadcast shape.
fn broadcast_f64<'py>(py: Python<'py>, names: &[&str], args: &[&Bound<'py, PyAny>]) -> PyResult<(Vec<usize>, Vec<Bound<'py, PyAny>>)> {
    let np = py.import("numpy")?;
    let mut arrs = Vec::with_capacity(args.len());
    for (name, a) in names.iter().zip(args) {
        let arr = np.call_method1("asarray", (a,)).map_err(|e| {
            PyErr::from(Error::Invalid(format!("elastic_catenary_solve: {name} must be a real number or array ({e})")))
        })?;
        let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
        if !matches!(kind.as_str(), "b" | "i" | "u" | "f") {
            return Err(Error::Invalid(format!(
                "elastic_catenary_solve: {name} must be real (got an array of dtype kind {kind:?})"
            ))
            .into());
        }
        arrs.push(arr);
    }
    let b = np.call_method1("broadcast_arrays", pyo3::types::PyTuple::new(py, &arrs)?).map_err(|_| {
        let shapes: Vec<String> = arrs
            .iter()
            .map(|a| a.getattr("shape").and_then(|s| s.str()).map(|s| s.to_string()).unwrap_or_default())
            .collect();
        PyErr::from(Error::Invalid(format!(
            "elastic_catenary_solve: s, h, L0, q, EA of shapes {} do not broadcast together",
            shapes.join(", ")
        )))
    })?;
    let kw = PyDict::new(py);
    kw.set_item("dtype", "float64")?;
    kw.set_item("order", "C")?;
    let mut out = Vec::with_capacity(args.len());
    let mut shape: Vec<usize> = Vec::new();
    for (k, a) in b.try_iter()?.enumerate() {
        // asarray keeps 0-d arrays 0-d (ascontiguousarray would make them 1-d)
        let c = np.call_method("asarray", (a?,), Some(&kw))?;
        if k == 0 {
            shape = c.getattr("shape")?.extract()?;
        }
        out.push(c);
    }
    Ok((shape, out))
}

/// Inverse problem of single elastic catenaries (Irvine), element-wise over broadcastable
/// arrays: horizontal span ``s > 0``, height ``h`` of the far (platform) end above the
/// near (base) end, unstretched length ``l0``, weight per unstretched length ``q`` [N/m],
/// axial stiffness ``ea`` [N] (``inf`` = inextensible) → ``(H, V, converged, iterations,
/// status, residual)`` of the broadcast shape: horizontal tension H [N], vertical force V
/// that the cable exerts on the far end (+ up) [N], converged (bool), iterations
/// (uint32, function evaluations), status (uint8 Status codes: OK, SLACK for a drooping
/// V ≤ 0 or slack massless cable, NOT_CONVERGED, UNREACHABLE for an inextensible cable
/// shorter than or exactly as long as its chord, INVALID_INPUT), residual (end-point
/// residual [m]). ``tol`` is the relative end-point tolerance, ``max_iter`` the
/// evaluation cap per cable.
#[pyfunction]
#[pyo3(signature = (s, h, l0, q, ea, tol=catenary::ELASTIC_TOL, max_iter=catenary::ELASTIC_MAX_ITER, threads=ThreadsArg::ALL))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn elastic_catenary_solve<'py>(
    py: Python<'py>,
    s: &Bound<'py, PyAny>,
    h: &Bound<'py, PyAny>,
    l0: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    ea: &Bound<'py, PyAny>,
    tol: f64,
    max_iter: usize,
    threads: ThreadsArg,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    if !(tol > 0.0 && tol < 1.0) {
        return Err(Error::Invalid(format!("elastic_catenary_solve: tol must be in (0, 1), got {tol}")).into());
    }
    if max_iter == 0 || max_iter > 100_000 {
        return Err(Error::Invalid(format!("elastic_catenary_solve: max_iter must be in 1..=100000, got {max_iter}")).into());
    }
    let (shape, arrs) = broadcast_f64(py, &["s", "h", "L0", "q", "EA"], &[s, h, l0, q, ea])?;
    let ro: Vec<numpy::PyReadonlyArrayDyn<'py, f64>> = arrs
        .iter()
        .map(|a| a.extract::<numpy::PyReadonlyArrayDyn<'py, f64>>().map_err(PyErr::from))
        .collect::<PyResult<_>>()?;
    let sl: Vec<&[f64]> = ro
        .iter()
        .map(|a| a.as_slice().map_err(|_| Error::Invalid("elastic_catenary_solve: internal: array not contiguous".into())))
        .collect::<Result<_, Error>>()?;
    let t = threads.0;
    let out = py.detach(|| catenary::elastic_catenary_batch(sl[0], sl[1], sl[2], sl[3], sl[4], tol, max_iter, t))?;
    // 0-d inputs give 0-d outputs
    let shaped = |a: Bound<'py, PyAny>| -> PyResult<Bound<'py, PyAny>> {
        if shape.is_empty() {
            a.call_method1("reshape", (pyo3::types::PyTuple::empty(py),))
        } else {
            Ok(a)
        }
    };
    Ok((
        shaped(array(py, out.big_h, &shape)?)?,
        shaped(array(py, out.v, &shape)?)?,
        shaped(array(py, out.converged, &shape)?)?,
        shaped(array(py, out.iterations, &shape)?)?,
        shaped(array(py, out.status, &shape)?)?,
        shaped(array(py, out.residual, &shape)?)?,
    ))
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
