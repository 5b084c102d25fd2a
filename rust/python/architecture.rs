//! Bindings for the H4 architecture conditions and physical limits
//! (`crate::h4_architecture`).

use super::h4::PyH4Model;
use super::run::{Batch, ThreadsArg};
use super::util::{rows, vector};
use crate::h4_architecture::{self as arch, H4Limits, LimitChecks};
use nalgebra::Vector3;
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

fn four3(name: &str, a: &PyReadonlyArray2<'_, f64>) -> Result<[Vector3<f64>; 4], crate::Error> {
    let s = rows(name, a, 3)?;
    if s.len() != 12 {
        return Err(crate::Error::shape(name, "(4, 3)", a.shape()));
    }
    Ok(std::array::from_fn(|i| Vector3::new(s[3 * i], s[3 * i + 1], s[3 * i + 2])))
}

fn four(name: &str, a: &PyReadonlyArray1<'_, f64>) -> Result<[f64; 4], crate::Error> {
    let s = vector(name, a, 4)?;
    Ok([s[0], s[1], s[2], s[3]])
}

/// Validated physical limits of an H4 (immutable). Build it through ``parakin.H4Limits``.
#[pyclass(frozen, name = "H4LimitsModel", module = "parakin._core")]
pub struct PyH4Limits {
    pub inner: Arc<H4Limits>,
}

#[pymethods]
impl PyH4Limits {
    /// ``checks`` = 7 booleans: stroke, cone, rod_rod, parallelograms, rod_rail,
    /// rod_nacelle, nacelle_self.
    #[new]
    #[pyo3(signature = (q_min, q_max, cone_max, normal_a, normal_b, pair_spacing, rod_diameter, nacelle_diameter, rail_diameter, central_bar_offset, checks))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        q_min: PyReadonlyArray1<'_, f64>,
        q_max: PyReadonlyArray1<'_, f64>,
        cone_max: f64,
        normal_a: PyReadonlyArray2<'_, f64>,
        normal_b: PyReadonlyArray2<'_, f64>,
        pair_spacing: PyReadonlyArray1<'_, f64>,
        rod_diameter: f64,
        nacelle_diameter: f64,
        rail_diameter: f64,
        central_bar_offset: f64,
        checks: [bool; 7],
    ) -> PyResult<Self> {
        let l = H4Limits {
            q_min: four("q_min", &q_min)?,
            q_max: four("q_max", &q_max)?,
            cone_max,
            normal_a: four3("normal_A", &normal_a)?,
            normal_b: four3("normal_B", &normal_b)?,
            pair_spacing: four("pair_spacing", &pair_spacing)?,
            rod_diameter,
            nacelle_diameter,
            rail_diameter,
            central_bar_offset,
            checks: LimitChecks {
                stroke: checks[0],
                cone: checks[1],
                rod_rod: checks[2],
                parallelograms: checks[3],
                rod_rail: checks[4],
                rod_nacelle: checks[5],
                nacelle_self: checks[6],
            },
        };
        Ok(PyH4Limits { inner: Arc::new(H4Limits::new(l)?) })
    }
}

fn opt_q<'a>(q: &'a Option<PyReadonlyArray2<'_, f64>>) -> Result<Option<&'a [f64]>, crate::Error> {
    match q {
        Some(a) => Ok(Some(rows("q", a, 4)?)),
        None => Ok(None),
    }
}

/// Architecture conditions (Eqs. 2-6, 57) of ``(N, 4)`` poses → dict of arrays: ``AB``,
/// ``w`` (N, 4, 3); ``w12``, ``w34``, ``S_C1``, ``S_C2`` (N, 3); ``eq5_value``,
/// ``eq5_normalized``, ``sin_w12``, ``sin_w34``, ``eq6_sine_12``, ``eq6_sine_34``,
/// ``sc_sine``, ``status`` (N,). ``q`` (N, 4) overrides the IK.
#[pyfunction]
#[pyo3(signature = (model, poses, branch, q=None, threads=ThreadsArg::ALL))]
fn h4_conditions<'py>(
    py: Python<'py>,
    model: &PyH4Model,
    poses: PyReadonlyArray2<'py, f64>,
    branch: PyReadonlyArray1<'py, f64>,
    q: Option<PyReadonlyArray2<'py, f64>>,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    let (m, p, br, qs) = (&*model.inner, rows("poses", &poses, 4)?, four("branch", &branch)?, opt_q(&q)?);
    let mut b = Batch::new(py, p.len() / 4, arch::ConditionsOut::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        arch::conditions_into(exec, m, p, qs, &br, v, st)
    })?;
    b.dict(py)
}

/// Physical limits of ``(N, 4)`` poses → dict of arrays: ``q``, ``stroke_margin``,
/// ``cone_A``, ``cone_B``, ``cone_margin`` (N, 4); ``rod_rod_min``, ``parallelogram_min``,
/// ``rod_rail_min``, ``rod_nacelle_min``, ``nacelle_self_min`` (N,); ``rod_rod_pair``,
/// ``parallelogram_pair`` (N, 2) int64 (1-based chains, 0 = none);
/// ``parallelogram_crossing`` (N, 4, 4) bool; ``status`` (N,) uint8. ``q`` (N, 4)
/// overrides the IK (assembly modes).
#[pyfunction]
#[pyo3(signature = (model, limits, poses, branch, q=None, threads=ThreadsArg::ALL))]
fn h4_check_limits<'py>(
    py: Python<'py>,
    model: &PyH4Model,
    limits: &PyH4Limits,
    poses: PyReadonlyArray2<'py, f64>,
    branch: PyReadonlyArray1<'py, f64>,
    q: Option<PyReadonlyArray2<'py, f64>>,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    let (m, l) = (&*model.inner, &*limits.inner);
    let (p, br, qs) = (rows("poses", &poses, 4)?, four("branch", &branch)?, opt_q(&q)?);
    let mut b = Batch::new(py, p.len() / 4, arch::LimitsOut::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        arch::check_limits_into(exec, m, l, p, qs, &br, v, st)
    })?;
    b.dict(py)
}

/// Failure bit masks (uint32, (N,)) of ``(N, 4)`` poses for workspace scans: bit 0
/// unreachable, 1 stroke, 2 cone, 3 rod-rod, 4 parallelogram, 5 rod-rail, 6 rod-nacelle,
/// 7 nacelle self, 8 Eq. (5) conditions (only with ``condition_tol``).
#[pyfunction]
#[pyo3(signature = (model, limits, poses, branch, condition_tol=None, threads=ThreadsArg::ALL))]
fn h4_workspace_flags<'py>(
    py: Python<'py>,
    model: &PyH4Model,
    limits: &PyH4Limits,
    poses: PyReadonlyArray2<'py, f64>,
    branch: PyReadonlyArray1<'py, f64>,
    condition_tol: Option<f64>,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyAny>> {
    let (m, l) = (&*model.inner, &*limits.inner);
    let (p, br) = (rows("poses", &poses, 4)?, four("branch", &branch)?);
    let mut b = Batch::new(py, p.len() / 4, arch::FlagsOut::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        arch::workspace_flags_into(exec, m, l, p, &br, condition_tol, v, st)
    })?;
    b.finish(py, |b| b.get("flags"))
}

/// The failure bits of :func:`h4_workspace_flags`, named by the check that fails them
/// (the ``*_ok`` names of ``H4LimitsCheck``; ``reachable`` = unreachable or non-finite).
#[pyfunction]
fn h4_fail_bits() -> Vec<(&'static str, u32)> {
    vec![
        ("reachable", arch::FAIL_UNREACHABLE),
        ("stroke_ok", arch::FAIL_STROKE),
        ("cone_ok", arch::FAIL_CONE),
        ("rod_rod_ok", arch::FAIL_ROD_ROD),
        ("parallelogram_ok", arch::FAIL_PARALLELOGRAM),
        ("rod_rail_ok", arch::FAIL_ROD_RAIL),
        ("rod_nacelle_ok", arch::FAIL_ROD_NACELLE),
        ("nacelle_self_ok", arch::FAIL_NACELLE_SELF),
        ("conditions_ok", arch::FAIL_CONDITIONS),
    ]
}

/// Closed-form segment–segment distances of ``(N, 3)`` endpoint arrays → ``(N,)``.
#[pyfunction]
#[pyo3(signature = (p1, q1, p2, q2, threads=ThreadsArg::ALL))]
fn segment_distance<'py>(
    py: Python<'py>,
    p1: PyReadonlyArray2<'py, f64>,
    q1: PyReadonlyArray2<'py, f64>,
    p2: PyReadonlyArray2<'py, f64>,
    q2: PyReadonlyArray2<'py, f64>,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyAny>> {
    let (a, b_, c, d) = (rows("p1", &p1, 3)?, rows("q1", &q1, 3)?, rows("p2", &p2, 3)?, rows("q2", &q2, 3)?);
    let mut b = Batch::new(py, a.len() / 3, arch::SegmentOut::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        arch::segment_distance_into(exec, a, b_, c, d, v, st)
    })?;
    b.finish(py, |b| b.get("distance"))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyH4Limits>()?;
    m.add_function(wrap_pyfunction!(h4_conditions, m)?)?;
    m.add_function(wrap_pyfunction!(h4_check_limits, m)?)?;
    m.add_function(wrap_pyfunction!(h4_workspace_flags, m)?)?;
    m.add_function(wrap_pyfunction!(h4_fail_bits, m)?)?;
    m.add_function(wrap_pyfunction!(segment_distance, m)?)?;
    Ok(())
}
