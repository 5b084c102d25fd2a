//! Bindings for cable robots.

use super::run::{Batch, ThreadsArg};
use super::util::{array, rows};
use crate::cable::kinematics;
use crate::cable::{CableModel, CableParams};
use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::sync::Arc;

/// Validated cable-robot parameters (immutable). Build it through
/// ``parakin.CableRobot``; this is the native half.
#[pyclass(frozen, name = "CableModel", module = "parakin._core")]
pub struct PyCableModel {
    pub inner: Arc<CableModel>,
}

fn points(name: &str, a: &PyReadonlyArray2<'_, f64>) -> Result<Vec<[f64; 3]>, crate::Error> {
    let s = rows(name, a, 3)?;
    Ok(s.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

#[pymethods]
impl PyCableModel {
    #[new]
    #[pyo3(signature = (base, platform, mass, com, cable_mass, f_min, f_max, ea=None, g=crate::cable::model::G0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        base: PyReadonlyArray2<'_, f64>,
        platform: PyReadonlyArray2<'_, f64>,
        mass: f64,
        com: PyReadonlyArray1<'_, f64>,
        cable_mass: PyReadonlyArray1<'_, f64>,
        f_min: PyReadonlyArray1<'_, f64>,
        f_max: PyReadonlyArray1<'_, f64>,
        ea: Option<PyReadonlyArray1<'_, f64>>,
        g: f64,
    ) -> PyResult<Self> {
        let com_s = super::util::vector("com", &com, 3)?;
        let params = CableParams {
            base: points("base", &base)?,
            platform: points("platform", &platform)?,
            mass,
            com: [com_s[0], com_s[1], com_s[2]],
            cable_mass: cable_mass.as_slice().map_err(|_| crate::Error::Invalid("cable_mass: not contiguous".into()))?.to_vec(),
            ea: match ea {
                Some(a) => Some(a.as_slice().map_err(|_| crate::Error::Invalid("ea: not contiguous".into()))?.to_vec()),
                None => None,
            },
            f_min: f_min.as_slice().map_err(|_| crate::Error::Invalid("f_min: not contiguous".into()))?.to_vec(),
            f_max: f_max.as_slice().map_err(|_| crate::Error::Invalid("f_max: not contiguous".into()))?.to_vec(),
            g,
        };
        Ok(PyCableModel { inner: Arc::new(CableModel::new(params)?) })
    }

    /// The FAST preset of Su et al. (2001) (see ``CONVENTIONS.md``).
    #[staticmethod]
    fn fast_2001() -> Self {
        PyCableModel { inner: Arc::new(CableModel::fast_2001()) }
    }

    #[getter]
    fn n_cables(&self) -> usize {
        self.inner.n_cables()
    }
    #[getter]
    fn base<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self.inner.base.iter().flat_map(|a| [a.x, a.y, a.z]).collect();
        array(py, v, &[self.inner.n_cables(), 3])
    }
    #[getter]
    fn platform<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self.inner.platform.iter().flat_map(|a| [a.x, a.y, a.z]).collect();
        array(py, v, &[self.inner.n_cables(), 3])
    }
    #[getter]
    fn mass(&self) -> f64 {
        self.inner.mass
    }
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let c = self.inner.com;
        array(py, vec![c.x, c.y, c.z], &[3])
    }
    #[getter]
    fn cable_mass<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array(py, self.inner.cable_mass.clone(), &[self.inner.n_cables()])
    }
    #[getter]
    fn ea<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        match &self.inner.ea {
            Some(e) => Ok(Some(array(py, e.clone(), &[e.len()])?)),
            None => Ok(None),
        }
    }
    #[getter]
    fn f_min<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array(py, self.inner.f_min.clone(), &[self.inner.n_cables()])
    }
    #[getter]
    fn f_max<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array(py, self.inner.f_max.clone(), &[self.inner.n_cables()])
    }
    #[getter]
    fn g(&self) -> f64 {
        self.inner.g
    }
}

/// Straight-line IK of an ``(N, 6)`` pose array →
/// ``(lengths (N, m), units (N, m, 3), vectors (N, m, 3), status (N,) uint8)``.
#[pyfunction]
#[pyo3(signature = (model, poses, threads=ThreadsArg::ALL))]
fn cable_ik<'py>(py: Python<'py>, model: &PyCableModel, poses: PyReadonlyArray2<'py, f64>, threads: ThreadsArg) -> PyResult<Bound<'py, PyTuple>> {
    let (m, p) = (&*model.inner, rows("poses", &poses, 6)?);
    let mut b = Batch::new_written(py, p.len() / 6, kinematics::IkOut::layout(m.n_cables()))?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        kinematics::ik_into(exec, m, p, v, st)
    })?;
    b.tuple(py)
}

/// Jacobians of an ``(N, 6)`` pose array → ``(J (N, m, 6), status (N,))``.
#[pyfunction]
#[pyo3(signature = (model, poses, threads=ThreadsArg::ALL))]
fn cable_jacobian<'py>(py: Python<'py>, model: &PyCableModel, poses: PyReadonlyArray2<'py, f64>, threads: ThreadsArg) -> PyResult<Bound<'py, PyTuple>> {
    let (m, p) = (&*model.inner, rows("poses", &poses, 6)?);
    let mut b = Batch::new_written(py, p.len() / 6, kinematics::JacOut::layout(m.n_cables()))?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        kinematics::jacobian_batch_into(exec, m, p, v, st)
    })?;
    b.tuple(py)
}

/// Straight lengths only → ``(lengths (N, m), status (N,))``.
#[pyfunction]
#[pyo3(signature = (model, poses, threads=ThreadsArg::ALL))]
fn cable_lengths<'py>(py: Python<'py>, model: &PyCableModel, poses: PyReadonlyArray2<'py, f64>, threads: ThreadsArg) -> PyResult<Bound<'py, PyTuple>> {
    let (m, p) = (&*model.inner, rows("poses", &poses, 6)?);
    let mut b = Batch::new_written(py, p.len() / 6, kinematics::LengthsOut::layout(m.n_cables()))?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        kinematics::lengths_batch_into(exec, m, p, v, st)
    })?;
    b.tuple(py)
}

/// Lengths and Jacobians in one pass → ``(lengths (N, m), J (N, m, 6), status (N,))``.
#[pyfunction]
#[pyo3(signature = (model, poses, threads=ThreadsArg::ALL))]
fn cable_ik_jacobian<'py>(py: Python<'py>, model: &PyCableModel, poses: PyReadonlyArray2<'py, f64>, threads: ThreadsArg) -> PyResult<Bound<'py, PyTuple>> {
    let (m, p) = (&*model.inner, rows("poses", &poses, 6)?);
    let mut b = Batch::new_written(py, p.len() / 6, kinematics::IkJacOut::layout(m.n_cables()))?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        kinematics::ik_jacobian_into(exec, m, p, v, st)
    })?;
    b.tuple(py)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyCableModel>()?;
    m.add_function(wrap_pyfunction!(cable_ik, m)?)?;
    m.add_function(wrap_pyfunction!(cable_jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(cable_lengths, m)?)?;
    m.add_function(wrap_pyfunction!(cable_ik_jacobian, m)?)?;
    Ok(())
}
