//! The scalar fast path: one pose / one actuator vector / one polynomial goes straight to
//! the kernel — no batch machinery, no GIL release (the work is shorter than releasing
//! it), outputs without the leading N axis. Validation is done here, once: wrong length →
//! `ShapeError`, NaN/inf → `NonFiniteError` naming the argument (as the Python
//! single-pose wrappers do); the status of the computation is returned as an int.
//!
//! The argument may be a float64 ndarray (fast) or any sequence of numbers.

use super::cable::PyCableModel;
use super::h4::{parse_which, PyH4Model};
use super::run::zeros;
use crate::batch::Dtype;
use crate::cable::fixed::{self, Anchors};
use crate::cable::kinematics::{inverse_kinematics, jacobian_into, lengths_into, CableData};
use crate::h4::{fk, kinematics as hk};
use crate::Error;
use nalgebra::Matrix4;
use numpy::{PyArray1, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyFloat, PyInt, PyList, PyTuple};

/// Read the values of `obj` into `out` (at most `out.len()` of them) and return how many
/// there are. Accepted, strictly (so that nothing is read differently from the batched
/// path's `numpy.asarray(x, float64)`): a 1-D float64 ndarray, or a list/tuple of Python
/// floats/ints (numpy float64 scalars are floats). Any other ndarray (0-d, 2-D, another
/// dtype) or element type → an error (the Python wrappers then take the batched path,
/// which converts or refuses as documented). More values than `out` holds → a shape error
/// (`expected` describes the accepted shape; built only on error).
fn read_values(obj: &Bound<'_, PyAny>, name: &str, expected: &dyn Fn() -> String, out: &mut [f64]) -> PyResult<usize> {
    let cap = out.len();
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        let shape = a.shape();
        if shape.len() != 1 {
            return Err(Error::shape(name, expected(), shape).into());
        }
        let Ok(a) = a.cast::<PyArray1<f64>>() else {
            return Err(Error::Invalid(format!("{name}: expected a float64 array, got dtype {}", a.dtype())).into());
        };
        let n = shape[0];
        if n > cap {
            return Err(Error::shape(name, expected(), shape).into());
        }
        // Plain reads of n values while holding the GIL (the call never releases it, so no
        // Python code can write the array meanwhile); no reference into the array is
        // created, so no borrow bookkeeping is needed.
        let stride = a.strides()[0];
        let p = a.data() as *const u8;
        for (k, o) in out[..n].iter_mut().enumerate() {
            // SAFETY: element k of a (n,) float64 array lives at data + k·stride (bytes;
            // any stride, possibly negative or unaligned: read_unaligned).
            *o = unsafe { std::ptr::read_unaligned(p.offset(k as isize * stride) as *const f64) };
        }
        return Ok(n);
    }
    let item = |o: &mut f64, v: Bound<'_, PyAny>| -> PyResult<()> {
        if let Ok(f) = v.cast::<PyFloat>() {
            *o = f.value();
        } else if v.is_instance_of::<PyInt>() {
            *o = v.extract::<f64>().map_err(|_| Error::Invalid(format!("{name}: an integer beyond the float range")))?;
        } else {
            return Err(Error::Invalid(format!("{name}: expected numbers, got an element of type {}", v.get_type())).into());
        }
        Ok(())
    };
    if let Ok(l) = obj.cast::<PyList>() {
        let n = l.len();
        if n > cap {
            return Err(Error::shape(name, expected(), &[n]).into());
        }
        for (k, o) in out[..n].iter_mut().enumerate() {
            item(o, l.get_item(k)?)?;
        }
        return Ok(n);
    }
    if let Ok(t) = obj.cast::<PyTuple>() {
        let n = t.len();
        if n > cap {
            return Err(Error::shape(name, expected(), &[n]).into());
        }
        for (k, o) in out[..n].iter_mut().enumerate() {
            item(o, t.get_item(k)?)?;
        }
        return Ok(n);
    }
    Err(Error::Invalid(format!("{name}: expected a float64 array or a list/tuple of numbers, got {}", obj.get_type())).into())
}

/// `K` finite values from a 1-D float64 ndarray or a list/tuple of numbers.
fn values<const K: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; K]> {
    let mut out = [0.0; K];
    let expected = || format!("({K},)");
    let n = read_values(obj, name, &expected, &mut out)?;
    if n != K {
        return Err(Error::shape(name, expected(), &[n]).into());
    }
    crate::error::check_finite(name, &out)?;
    Ok(out)
}

/// A new C-contiguous array of `shape` holding `data` (same length).
fn array_of<'py>(py: Python<'py>, dtype: Dtype, shape: &[usize], bytes: &[u8]) -> PyResult<Bound<'py, PyAny>> {
    let (a, p) = zeros(py, dtype, shape)?;
    // SAFETY: `p` holds Π shape × dtype.size() zeroed bytes, just allocated.
    unsafe { std::ptr::copy_nonoverlapping(bytes.as_ptr(), p, bytes.len()) };
    Ok(a)
}

fn f64_array<'py>(py: Python<'py>, shape: &[usize], data: &[f64]) -> PyResult<Bound<'py, PyAny>> {
    let n: usize = shape.iter().product();
    if n != data.len() {
        return Err(Error::Invalid("internal: array size".into()).into());
    }
    // SAFETY: f64 → bytes view of the same memory.
    let bytes = unsafe { std::slice::from_raw_parts(data.as_ptr() as *const u8, std::mem::size_of_val(data)) };
    array_of(py, Dtype::F64, shape, bytes)
}

/// Straight-line IK of one pose (6,) → ``(lengths (m,), units (m, 3), vectors (m, 3),
/// status int)``.
#[pyfunction]
fn cable_ik_one<'py>(py: Python<'py>, model: &PyCableModel, pose: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
    let p = values::<6>(pose, "pose")?;
    let m = &*model.inner;
    let mc = m.n_cables();
    let (mut l, mut u, mut v) = (vec![0.0; mc], vec![0.0; 3 * mc], vec![0.0; 3 * mc]);
    let st = crate::with_anchors!(
        m,
        |g| {
            let k = fixed::ik(&g, &p);
            fixed::ik_into(&k, &mut l, &mut u, &mut v);
            k.status
        },
        {
            let mut d = CableData::new(m);
            let st = inverse_kinematics(m, &mut d, &p);
            l.copy_from_slice(&d.lengths);
            for i in 0..mc {
                u[3 * i..3 * i + 3].copy_from_slice(d.u[i].as_slice());
                v[3 * i..3 * i + 3].copy_from_slice(d.l[i].as_slice());
            }
            st
        }
    );
    PyTuple::new(
        py,
        [f64_array(py, &[mc], &l)?, f64_array(py, &[mc, 3], &u)?, f64_array(py, &[mc, 3], &v)?, st.code().into_pyobject(py)?.into_any()],
    )
}

/// Straight lengths of one pose → ``(lengths (m,), status int)``.
#[pyfunction]
fn cable_lengths_one<'py>(py: Python<'py>, model: &PyCableModel, pose: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
    let p = values::<6>(pose, "pose")?;
    let m = &*model.inner;
    let mut l = vec![0.0; m.n_cables()];
    let st = crate::with_anchors!(m, |g| fixed::lengths(&g, &p, &mut l), lengths_into(m, &p, &mut l));
    PyTuple::new(py, [f64_array(py, &[l.len()], &l)?, st.code().into_pyobject(py)?.into_any()])
}

fn jacobian_of(m: &crate::cable::CableModel, p: &[f64; 6], l: &mut [f64], j: &mut [f64]) -> crate::Status {
    crate::with_anchors!(
        m,
        |g| {
            let k = fixed::ik(&g, p);
            l.copy_from_slice(&k.len);
            fixed::jacobian_into(&k, j);
            k.status
        },
        {
            let mut d = CableData::new(m);
            let st = inverse_kinematics(m, &mut d, p);
            l.copy_from_slice(&d.lengths);
            jacobian_into(&d, j);
            st
        }
    )
}

/// Jacobian of one pose → ``(J (m, 6), status int)``.
#[pyfunction]
fn cable_jacobian_one<'py>(py: Python<'py>, model: &PyCableModel, pose: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
    let p = values::<6>(pose, "pose")?;
    let m = &*model.inner;
    let mc = m.n_cables();
    let (mut l, mut j) = (vec![0.0; mc], vec![0.0; 6 * mc]);
    let st = jacobian_of(m, &p, &mut l, &mut j);
    PyTuple::new(py, [f64_array(py, &[mc, 6], &j)?, st.code().into_pyobject(py)?.into_any()])
}

/// Lengths and Jacobian of one pose → ``(lengths (m,), J (m, 6), status int)``.
#[pyfunction]
fn cable_ik_jacobian_one<'py>(py: Python<'py>, model: &PyCableModel, pose: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
    let p = values::<6>(pose, "pose")?;
    let m = &*model.inner;
    let mc = m.n_cables();
    let (mut l, mut j) = (vec![0.0; mc], vec![0.0; 6 * mc]);
    let st = jacobian_of(m, &p, &mut l, &mut j);
    PyTuple::new(py, [f64_array(py, &[mc], &l)?, f64_array(py, &[mc, 6], &j)?, st.code().into_pyobject(py)?.into_any()])
}

/// det J2 of one pose (six cables) → ``(det_j2, det_j, prod_l, status int)``.
#[pyfunction]
fn cable_det_j2_one<'py>(py: Python<'py>, model: &PyCableModel, pose: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
    let p = values::<6>(pose, "pose")?;
    let g = Anchors::<6>::of(&model.inner).ok_or_else(|| {
        Error::Invalid(format!("det_j2 needs exactly 6 cables, the model has {}", model.inner.n_cables()))
    })?;
    let k = fixed::ik(&g, &p);
    let (a, b, c) = if k.status == crate::Status::Ok {
        let (det, prod) = fixed::det_and_prod(&k);
        (prod * det, det, prod)
    } else {
        (f64::NAN, f64::NAN, f64::NAN)
    };
    (a, b, c, k.status.code()).into_pyobject(py)
}

/// H4 IK of one pose (4,) on ``branch`` (4,) → ``(q (4,), status int)``.
#[pyfunction]
fn h4_ik_one<'py>(py: Python<'py>, model: &PyH4Model, pose: &Bound<'py, PyAny>, branch: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
    let p = values::<4>(pose, "pose")?;
    let br = values::<4>(branch, "branch")?;
    let ik = hk::inverse_kinematics(&model.inner, &p, &br);
    PyTuple::new(py, [f64_array(py, &[4], &ik.q)?, ik.status.code().into_pyobject(py)?.into_any()])
}

/// H4 Jacobian of one pose → ``(M (4, 4), status int)``; ``which`` as ``h4_jacobian``.
#[pyfunction]
fn h4_jacobian_one<'py>(
    py: Python<'py>,
    model: &PyH4Model,
    pose: &Bound<'py, PyAny>,
    branch: &Bound<'py, PyAny>,
    which: &str,
) -> PyResult<Bound<'py, PyTuple>> {
    let p = values::<4>(pose, "pose")?;
    let br = values::<4>(branch, "branch")?;
    let w = parse_which(which)?;
    let m = &*model.inner;
    let ik = hk::inverse_kinematics(m, &p, &br);
    let (j, st) = if ik.status != crate::Status::Ok {
        (Matrix4::repeat(f64::NAN), ik.status)
    } else {
        match w {
            hk::H4Jac::Inverse => hk::inverse_jacobian(m, &p, &ik.q),
            hk::H4Jac::Forward => hk::jacobian(m, &p, &ik.q),
            hk::H4Jac::Jx => (hk::jacobians(m, &p, &ik.q).1, crate::Status::Ok),
        }
    };
    let rows: Vec<f64> = (0..4).flat_map(|i| (0..4).map(move |k| (i, k))).map(|(i, k)| j[(i, k)]).collect();
    PyTuple::new(py, [f64_array(py, &[4, 4], &rows)?, st.code().into_pyobject(py)?.into_any()])
}

/// H4 FK of one actuator vector (4,) → ``(poses (k, 4), residuals (k, 4), branches (k, 4)
/// int64, near_singular (k,) bool, k int, poly (c,) float64, theta0 float, status int)``
/// with the k real assembly modes (no padding) and the direct polynomial (highest power
/// first, leading zeros stripped; its roots are ``poly_roots_one(poly)``).
#[pyfunction]
fn h4_fk_one<'py>(py: Python<'py>, model: &PyH4Model, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
    let qq = values::<4>(q, "q")?;
    let (modes, poly, theta0, status) = fk::forward_kinematics_poly(&model.inner, &qq);
    let k = modes.len();
    let poses: Vec<f64> = modes.iter().flat_map(|m| m.pose).collect();
    let res: Vec<f64> = modes.iter().flat_map(|m| m.residuals).collect();
    let br: Vec<i64> = modes.iter().flat_map(|m| m.branches.map(|b| b as i64)).collect();
    let near: Vec<u8> = modes.iter().map(|m| u8::from(m.near_singular)).collect();
    // SAFETY: i64 → bytes view of the same memory.
    let br_bytes = unsafe { std::slice::from_raw_parts(br.as_ptr() as *const u8, std::mem::size_of_val(&br[..])) };
    let items: [Bound<'py, PyAny>; 8] = [
        f64_array(py, &[k, 4], &poses)?,
        f64_array(py, &[k, 4], &res)?,
        // (k, 4) int64 and (k,) bool made in one step each (no reshape call)
        array_of(py, Dtype::I64, &[k, 4], br_bytes)?,
        array_of(py, Dtype::Bool, &[k], &near)?,
        k.into_pyobject(py)?.into_any(),
        PyArray1::from_vec(py, poly).into_any(),
        theta0.into_pyobject(py)?.into_any(),
        status.code().into_pyobject(py)?.into_any(),
    ];
    PyTuple::new(py, items)
}

/// Roots of one polynomial (n+1,) (highest power first) → ``(roots (k,) complex128,
/// flags (k,) uint8, degree int, status int)``; k = the degree after leading zeros.
#[pyfunction]
fn poly_roots_one<'py>(py: Python<'py>, coeffs: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
    const CAP: usize = crate::roots::MAX_DEGREE + 1;
    let mut buf = [0.0; CAP];
    let n = read_values(coeffs, "coeffs", &|| format!("(1..={CAP},)"), &mut buf)?;
    let c = &buf[..n];
    if c.is_empty() {
        return Err(Error::Invalid(format!("roots: 0 coefficients; expected 1..={CAP}")).into());
    }
    crate::error::check_finite("coeffs", c)?;
    let r = crate::roots::roots(c)?;
    let st = crate::roots::roots_status(&r);
    let k = r.z.len();
    let items: [Bound<'py, PyAny>; 4] = [
        PyArray1::from_vec(py, r.z).into_any(),
        PyArray1::from_vec(py, r.flags).into_any(),
        k.into_pyobject(py)?.into_any(),
        st.code().into_pyobject(py)?.into_any(),
    ];
    PyTuple::new(py, items)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(cable_ik_one, m)?)?;
    m.add_function(wrap_pyfunction!(cable_lengths_one, m)?)?;
    m.add_function(wrap_pyfunction!(cable_jacobian_one, m)?)?;
    m.add_function(wrap_pyfunction!(cable_ik_jacobian_one, m)?)?;
    m.add_function(wrap_pyfunction!(cable_det_j2_one, m)?)?;
    m.add_function(wrap_pyfunction!(h4_ik_one, m)?)?;
    m.add_function(wrap_pyfunction!(h4_jacobian_one, m)?)?;
    m.add_function(wrap_pyfunction!(h4_fk_one, m)?)?;
    m.add_function(wrap_pyfunction!(poly_roots_one, m)?)?;
    Ok(())
}
