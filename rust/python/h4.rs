//! Bindings for H4 robots.

use super::run::{Batch, ThreadsArg};
use super::util::{array, rows, vector};
use crate::h4::kinematics::{self, H4Jac};
use crate::h4::{H4Model, H4Params};
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::sync::Arc;

/// Validated H4 parameters (immutable). Build it through ``parakin.H4``.
#[pyclass(frozen, name = "H4Model", module = "parakin._core")]
pub struct PyH4Model {
    pub inner: Arc<H4Model>,
}

fn four3(name: &str, a: &PyReadonlyArray2<'_, f64>) -> Result<[[f64; 3]; 4], crate::Error> {
    let s = rows(name, a, 3)?;
    if s.len() != 12 {
        return Err(crate::Error::shape(name, "(4, 3)", a.shape()));
    }
    let mut out = [[0.0; 3]; 4];
    for i in 0..4 {
        out[i].copy_from_slice(&s[3 * i..3 * i + 3]);
    }
    Ok(out)
}

fn four(name: &str, a: &PyReadonlyArray1<'_, f64>) -> Result<[f64; 4], crate::Error> {
    let s = vector(name, a, 4)?;
    Ok([s[0], s[1], s[2], s[3]])
}

#[pymethods]
impl PyH4Model {
    #[new]
    #[pyo3(signature = (rail_origins, rail_dirs, rod_lengths, h, d, e1, e2, axis, u=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        rail_origins: PyReadonlyArray2<'_, f64>,
        rail_dirs: PyReadonlyArray2<'_, f64>,
        rod_lengths: PyReadonlyArray1<'_, f64>,
        h: f64,
        d: f64,
        e1: PyReadonlyArray1<'_, f64>,
        e2: PyReadonlyArray1<'_, f64>,
        axis: PyReadonlyArray1<'_, f64>,
        u: Option<PyReadonlyArray2<'_, f64>>,
    ) -> PyResult<Self> {
        let ax = vector("axis", &axis, 3)?;
        let p = H4Params {
            rail_origins: four3("rail_origins", &rail_origins)?,
            rail_dirs: four3("rail_dirs", &rail_dirs)?,
            rod_lengths: four("rod_lengths", &rod_lengths)?,
            h,
            d,
            e1: four("e1", &e1)?,
            e2: four("e2", &e2)?,
            axis: [ax[0], ax[1], ax[2]],
            u: match &u {
                Some(a) => Some(four3("u", a)?),
                None => None,
            },
        };
        Ok(PyH4Model { inner: Arc::new(H4Model::new(p)?) })
    }

    /// The chapter's example design (§3.2.2).
    #[staticmethod]
    fn chapter_example() -> Self {
        PyH4Model { inner: Arc::new(H4Model::chapter_example()) }
    }

    #[getter]
    fn rail_origins<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array(py, self.inner.rail_origins.iter().flat_map(|v| [v.x, v.y, v.z]).collect(), &[4, 3])
    }
    #[getter]
    fn rail_dirs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array(py, self.inner.rail_dirs.iter().flat_map(|v| [v.x, v.y, v.z]).collect(), &[4, 3])
    }
    #[getter]
    fn rod_lengths<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array(py, self.inner.rod_lengths.to_vec(), &[4])
    }
    #[getter]
    fn h(&self) -> f64 {
        self.inner.h
    }
    #[getter]
    fn d(&self) -> f64 {
        self.inner.d
    }
    #[getter]
    fn e1<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array(py, self.inner.e1.to_vec(), &[4])
    }
    #[getter]
    fn e2<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array(py, self.inner.e2.to_vec(), &[4])
    }
    #[getter]
    fn axis<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let a = self.inner.axis;
        array(py, vec![a.x, a.y, a.z], &[3])
    }
    /// (4, 3) unit rod-pair directions u_i (§3.2.2).
    #[getter]
    fn u<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array(py, self.inner.u.iter().flat_map(|v| [v.x, v.y, v.z]).collect(), &[4, 3])
    }
}

/// ``which`` of [`h4_jacobian`].
pub(crate) fn parse_which(which: &str) -> Result<H4Jac, crate::Error> {
    match which {
        "inverse" => Ok(H4Jac::Inverse),
        "forward" => Ok(H4Jac::Forward),
        "jx" => Ok(H4Jac::Jx),
        other => Err(crate::Error::Invalid(format!("which must be 'inverse', 'forward' or 'jx', got {other:?}"))),
    }
}

/// H4 IK of an ``(N, 4)`` pose array with per-chain ``branch`` (4,) →
/// ``(q (N, 4), status (N,))``; unreachable chains are NaN.
#[pyfunction]
#[pyo3(signature = (model, poses, branch, threads=ThreadsArg::ALL))]
fn h4_ik<'py>(
    py: Python<'py>,
    model: &PyH4Model,
    poses: PyReadonlyArray2<'py, f64>,
    branch: PyReadonlyArray1<'py, f64>,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyTuple>> {
    let (m, p, br) = (&*model.inner, rows("poses", &poses, 4)?, four("branch", &branch)?);
    let mut b = Batch::new(py, p.len() / 4, kinematics::IkOut::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        kinematics::ik_into(exec, m, p, &br, v, st)
    })?;
    b.tuple(py)
}

/// H4 Jacobians of an ``(N, 4)`` pose array → ``(M (N, 4, 4), status (N,))`` where
/// ``which`` is ``"inverse"`` (J⁻¹ = J_q⁻¹ J_x, Eq. 35), ``"forward"`` (J = J_x⁻¹ J_q,
/// Eq. 36) or ``"jx"`` (J_x of Eq. 34).
#[pyfunction]
#[pyo3(signature = (model, poses, branch, which, threads=ThreadsArg::ALL))]
fn h4_jacobian<'py>(
    py: Python<'py>,
    model: &PyH4Model,
    poses: PyReadonlyArray2<'py, f64>,
    branch: PyReadonlyArray1<'py, f64>,
    which: &str,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyTuple>> {
    let (m, p, br) = (&*model.inner, rows("poses", &poses, 4)?, four("branch", &branch)?);
    let w = parse_which(which)?;
    let mut b = Batch::new(py, p.len() / 4, kinematics::JacOut::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        kinematics::jacobian_batch_into(exec, m, p, &br, w, v, st)
    })?;
    b.tuple(py)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyH4Model>()?;
    m.add_function(wrap_pyfunction!(h4_ik, m)?)?;
    m.add_function(wrap_pyfunction!(h4_jacobian, m)?)?;
    Ok(())
}
