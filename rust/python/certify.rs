//! Bindings of the certified box tests (issue 14); the bisection driver is
//! `parakin.certify` (Python), which calls [`certify_cable_boxes`] once per generation.

use super::cable::PyCableModel;
use super::util::{array, rows};
use crate::certify::{self, CableProps, ForceSpec, N_PROPS};
use crate::Error;
use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

fn vec_of(name: &str, a: &Option<PyReadonlyArray1<'_, f64>>, m: usize) -> PyResult<Option<Vec<f64>>> {
    match a {
        None => Ok(None),
        Some(a) => Ok(Some(super::util::vector(name, a, m)?.to_vec())),
    }
}

/// Evaluate boxes ``[lo, hi]`` ((N, 6) each) of poses for the cable robot ``model``.
/// ``todo`` (N, 3) uint8 marks the properties (nonsingular, lengths, force_feasible) to
/// test per box; ``wrench`` (k, 6) applied wrenches that must all be feasible (None: the
/// platform weight). Returns ``(codes (N, 3) uint8, witness (N, 3, 6), split (N,) int32)``
/// with codes 0 undecided, 1 proved, 2 violated, 3 skipped, and the suggested split
/// dimension (−1 = none). GIL released; ``parallel`` runs the
/// boxes on rayon (results identical to the serial run).
#[pyfunction]
#[pyo3(signature = (model, lo, hi, todo, nonsingular, lengths=None, f_min=None, f_max=None, wrench=None, parallel=true))]
#[allow(clippy::too_many_arguments)]
pub fn certify_cable_boxes<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    lo: PyReadonlyArray2<'py, f64>,
    hi: PyReadonlyArray2<'py, f64>,
    todo: PyReadonlyArray2<'py, u8>,
    nonsingular: bool,
    lengths: Option<(f64, f64)>,
    f_min: Option<PyReadonlyArray1<'py, f64>>,
    f_max: Option<PyReadonlyArray1<'py, f64>>,
    wrench: Option<PyReadonlyArray2<'py, f64>>,
    parallel: bool,
) -> PyResult<Bound<'py, PyTuple>> {
    let m = model.inner.n_cables();
    let lo_s = rows("lo", &lo, 6)?;
    let hi_s = rows("hi", &hi, 6)?;
    if lo_s.len() != hi_s.len() {
        return Err(Error::Invalid(format!("lo and hi differ in length ({} vs {} rows)", lo_s.len() / 6, hi_s.len() / 6)).into());
    }
    let n = lo_s.len() / 6;
    let t_shape = { use numpy::PyUntypedArrayMethods; todo.shape().to_vec() };
    if t_shape != [n, N_PROPS] {
        return Err(Error::shape("todo", format!("({n}, {N_PROPS})"), &t_shape).into());
    }
    let todo_s = todo.as_slice().map_err(|_| Error::Invalid("todo: array must be C-contiguous".into()))?;
    let fmin = vec_of("f_min", &f_min, m)?;
    let fmax = vec_of("f_max", &f_max, m)?;
    let w: Vec<[f64; 6]> = match &wrench {
        None => Vec::new(),
        Some(a) => {
            let r = rows("wrench", a, 6)?;
            if r.is_empty() || r.iter().any(|v| !v.is_finite()) {
                return Err(Error::Invalid("wrench: need at least one finite (6,) row".into()).into());
            }
            r.chunks_exact(6).map(|c| std::array::from_fn(|k| c[k])).collect()
        }
    };
    let force = match (fmin, fmax) {
        (Some(a), Some(b)) => Some(ForceSpec { f_min: a, f_max: b, wrenches: w }),
        (None, None) => None,
        _ => return Err(Error::Invalid("f_min and f_max go together".into()).into()),
    };
    let props = CableProps { nonsingular, lengths, force };
    let inner = model.inner.clone();
    let (lo_v, hi_v, todo_v) = (lo_s.to_vec(), hi_s.to_vec(), todo_s.to_vec());
    let res = py.detach(move || certify::eval_cable_boxes(&inner, &props, &lo_v, &hi_v, &todo_v, parallel));
    let split: Vec<i32> = res.iter().map(|o| o.split).collect();
    let mut codes = Vec::with_capacity(n * N_PROPS);
    let mut wit = Vec::with_capacity(n * N_PROPS * 6);
    for o in &res {
        codes.extend_from_slice(&o.codes);
        for w in &o.witness {
            wit.extend_from_slice(w);
        }
    }
    PyTuple::new(py, [array(py, codes, &[n, N_PROPS])?, array(py, wit, &[n, N_PROPS, 6])?, array(py, split, &[n])?])
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(certify_cable_boxes, m)?)?;
    m.add_function(wrap_pyfunction!(h4_fk_certify, m)?)?;
    m.add_function(wrap_pyfunction!(certify_h4_boxes, m)?)?;
    Ok(())
}

/// Certified H4 forward kinematics of one actuator vector ``q`` (4,), given the float
/// modes ``modes`` (k, 4) to match. Returns ``(enclosures (E, 4, 2), mode_box (k,) int64
/// (−1 = none), certified, undecided, n_boxes, theta_a)``; GIL released.
#[pyfunction]
#[pyo3(signature = (model, q, modes, max_boxes=2_000_000))]
pub fn h4_fk_certify<'py>(
    py: Python<'py>,
    model: &super::h4::PyH4Model,
    q: PyReadonlyArray1<'py, f64>,
    modes: PyReadonlyArray2<'py, f64>,
    max_boxes: usize,
) -> PyResult<Bound<'py, PyTuple>> {
    let qs = super::util::vector("q", &q, 4)?;
    let q4 = [qs[0], qs[1], qs[2], qs[3]];
    let ms = rows("modes", &modes, 4)?;
    let mv: Vec<[f64; 4]> = ms.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]).collect();
    let inner = model.inner.clone();
    let r = py.detach(move || certify::h4::certify_fk(&inner, &q4, &mv, max_boxes));
    let e = r.enclosures.len();
    let enc: Vec<f64> = r.enclosures.iter().flat_map(|b| b.iter().flat_map(|v| [v.lo, v.hi])).collect();
    let mb: Vec<i64> = r.mode_box.iter().map(|b| b.map_or(-1, |v| v as i64)).collect();
    let k = mb.len();
    PyTuple::new(
        py,
        [
            array(py, enc, &[e, 4, 2])?,
            array(py, mb, &[k])?,
            pyo3::types::PyBool::new(py, r.certified).to_owned().into_any(),
            r.undecided.into_pyobject(py)?.into_any(),
            r.n_boxes.into_pyobject(py)?.into_any(),
            r.theta_a.into_pyobject(py)?.into_any(),
        ],
    )
}

/// Box tests for the H4 ``model`` over boxes ``[lo, hi]`` ((N, 4) each), IK branch
/// ``branch`` (±1) for every chain. ``todo`` (N, 3) uint8 marks the properties
/// (nonsingular = det J⁻¹ ≠ 0 and det J_S ≠ 0, constraint_nonsingular = det J_S ≠ 0,
/// limits) to test per box; ``limits`` an ``H4LimitsModel`` (its stroke and cone checks
/// are used) and ``theta`` an optional ``(theta_min, theta_max)`` range for "limits".
/// Returns ``(codes (N, 3) uint8, witness (N, 3, 4))`` (0 undecided, 1 proved,
/// 2 violated, 3 skipped). GIL released; rayon over boxes when ``parallel``.
#[pyfunction]
#[pyo3(signature = (model, lo, hi, todo, branch=1.0, limits=None, theta=None, parallel=true))]
#[allow(clippy::too_many_arguments)]
pub fn certify_h4_boxes<'py>(
    py: Python<'py>,
    model: &super::h4::PyH4Model,
    lo: PyReadonlyArray2<'py, f64>,
    hi: PyReadonlyArray2<'py, f64>,
    todo: PyReadonlyArray2<'py, u8>,
    branch: f64,
    limits: Option<PyRef<'py, super::architecture::PyH4Limits>>,
    theta: Option<(f64, f64)>,
    parallel: bool,
) -> PyResult<Bound<'py, PyTuple>> {
    use crate::certify::h4::{H4LimitSpec, H4_N_PROPS};
    let lo_s = rows("lo", &lo, 4)?.to_vec();
    let hi_s = rows("hi", &hi, 4)?.to_vec();
    if lo_s.len() != hi_s.len() {
        return Err(Error::Invalid("lo and hi differ in length".into()).into());
    }
    if branch != 1.0 && branch != -1.0 {
        return Err(Error::Invalid(format!("branch must be +1 or -1, got {branch}")).into());
    }
    let n = lo_s.len() / 4;
    let t_shape = { use numpy::PyUntypedArrayMethods; todo.shape().to_vec() };
    if t_shape != [n, H4_N_PROPS] {
        return Err(Error::shape("todo", format!("({n}, {H4_N_PROPS})"), &t_shape).into());
    }
    let todo_v = todo.as_slice().map_err(|_| Error::Invalid("todo: array must be C-contiguous".into()))?.to_vec();
    if let Some((a, b)) = theta {
        if !(a <= b) {
            return Err(Error::Invalid(format!("theta range must be ordered, got ({a}, {b})")).into());
        }
    }
    let spec = limits.map(|l| H4LimitSpec { lim: (*l.inner).clone(), theta });
    let inner = model.inner.clone();
    let res = py.detach(move || certify::h4::eval_h4_boxes(&inner, &lo_s, &hi_s, &todo_v, branch, spec.as_ref(), parallel));
    let codes: Vec<u8> = res.iter().flat_map(|r| r.codes).collect();
    let wit: Vec<f64> = res.iter().flat_map(|r| r.witness.iter().flatten().copied().collect::<Vec<_>>()).collect();
    PyTuple::new(py, [array(py, codes, &[n, H4_N_PROPS])?, array(py, wit, &[n, H4_N_PROPS, 4])?])
}
