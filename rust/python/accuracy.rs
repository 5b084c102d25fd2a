//! Bindings for kinematic accuracy (bounds, Monte Carlo) and the straight-line FK used by
//! the tracking simulation. Thin: re-check shapes, release the GIL, return arrays.

use super::cable::PyCableModel;
use super::h4::PyH4Model;
use super::util::{array, rows};
use crate::accuracy::{self, CableTolerances, Distribution, H4Tolerances, McMethod};
use crate::Error;
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

type Arr<'py> = Bound<'py, PyAny>;

fn flat1(name: &str, a: &PyReadonlyArray1<'_, f64>, k: usize) -> Result<Vec<f64>, Error> {
    let s = super::util::vector(name, a, k)?;
    Ok(s.to_vec())
}

fn fixed<const K: usize>(name: &str, a: &PyReadonlyArray1<'_, f64>) -> Result<[f64; K], Error> {
    let s = super::util::vector(name, a, K)?;
    let mut out = [0.0; K];
    out.copy_from_slice(s);
    Ok(out)
}

fn parse_dist(d: &str) -> Result<Distribution, Error> {
    match d {
        "normal" => Ok(Distribution::Normal),
        "uniform" => Ok(Distribution::Uniform),
        o => Err(Error::Invalid(format!("distribution must be 'normal' or 'uniform', got {o:?}"))),
    }
}

fn parse_method(d: &str) -> Result<McMethod, Error> {
    match d {
        "linear" => Ok(McMethod::Linear),
        "fk" => Ok(McMethod::Fk),
        o => Err(Error::Invalid(format!("method must be 'linear' or 'fk', got {o:?}"))),
    }
}

/// Worst-case bound (Su Eqs. 49-51) of an ``(N, 6)`` pose array with tolerances ``dl``
/// (m,), ``dp_platform`` (3m,), ``dp_base`` (3m,) → ``(worst, from_lengths, from_anchors)``
/// each (N, 6) and ``status`` (N,).
#[pyfunction]
#[pyo3(signature = (model, poses, dl, dp_platform, dp_base, threads=0))]
fn cable_accuracy_bound<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    poses: PyReadonlyArray2<'py, f64>,
    dl: PyReadonlyArray1<'py, f64>,
    dp_platform: PyReadonlyArray1<'py, f64>,
    dp_base: PyReadonlyArray1<'py, f64>,
    threads: usize,
) -> PyResult<(Arr<'py>, Arr<'py>, Arr<'py>, Arr<'py>)> {
    let n = poses.shape()[0];
    let flat = rows("poses", &poses, 6)?;
    let m = model.inner.clone();
    let mc = m.n_cables();
    let tol = CableTolerances {
        dl: flat1("dl", &dl, mc)?,
        dp_platform: flat1("dp_platform", &dp_platform, 3 * mc)?,
        dp_base: flat1("dp_base", &dp_base, 3 * mc)?,
    };
    let t = super::util::threads(threads);
    let o = py.detach(|| accuracy::cable_bound_batch(&m, flat, &tol, t))?;
    Ok((array(py, o.worst, &[n, 6])?, array(py, o.from_lengths, &[n, 6])?, array(py, o.from_anchors, &[n, 6])?, array(py, o.status, &[n])?))
}

/// Monte Carlo accuracy of a cable robot at one pose (6,): ``n`` samples with standard
/// deviations ``sigma_l`` (m,), ``sigma_platform`` (3m,), ``sigma_base`` (3m,) →
/// ``(samples (n, 6) [δp, φ], status (n,), draws (n, 7m) or (n, 0))``.
#[pyfunction]
#[pyo3(signature = (model, pose, n, sigma_l, sigma_platform, sigma_base, seed=0, distribution="normal", method="linear", return_draws=false, threads=0))]
#[allow(clippy::too_many_arguments)]
fn cable_monte_carlo<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    pose: PyReadonlyArray1<'py, f64>,
    n: usize,
    sigma_l: PyReadonlyArray1<'py, f64>,
    sigma_platform: PyReadonlyArray1<'py, f64>,
    sigma_base: PyReadonlyArray1<'py, f64>,
    seed: u64,
    distribution: &str,
    method: &str,
    return_draws: bool,
    threads: usize,
) -> PyResult<(Arr<'py>, Arr<'py>, Arr<'py>)> {
    let m = model.inner.clone();
    let mc = m.n_cables();
    let p: [f64; 6] = fixed("pose", &pose)?;
    let sig = CableTolerances {
        dl: flat1("sigma_l", &sigma_l, mc)?,
        dp_platform: flat1("sigma_platform", &sigma_platform, 3 * mc)?,
        dp_base: flat1("sigma_base", &sigma_base, 3 * mc)?,
    };
    let d = parse_dist(distribution)?;
    let me = parse_method(method)?;
    let t = super::util::threads(threads);
    let o = py.detach(|| accuracy::cable_monte_carlo(&m, &p, n, &sig, seed, d, me, return_draws, t))?;
    let w = if return_draws { 7 * mc } else { 0 };
    Ok((array(py, o.samples, &[n, 6])?, array(py, o.status, &[n])?, array(py, o.draws, &[n, w])?))
}

/// Straight-line FK by Newton: lengths (N, m), start poses (N, 6) or (1, 6) →
/// ``(poses (N, 6), max |residual| (N,), status (N,))``.
#[pyfunction]
#[pyo3(signature = (model, lengths, pose0, max_iter=50, threads=0))]
fn accuracy_cable_fk<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    lengths: PyReadonlyArray2<'py, f64>,
    pose0: PyReadonlyArray2<'py, f64>,
    max_iter: usize,
    threads: usize,
) -> PyResult<(Arr<'py>, Arr<'py>, Arr<'py>)> {
    let m = model.inner.clone();
    let n = lengths.shape()[0];
    let l = rows("lengths", &lengths, m.n_cables())?;
    let p0 = rows("pose0", &pose0, 6)?;
    let t = super::util::threads(threads);
    let (poses, res, st) = py.detach(|| accuracy::cable_fk_batch(&m, l, p0, max_iter.min(1000), t))?;
    Ok((array(py, poses, &[n, 6])?, array(py, res, &[n])?, array(py, st, &[n])?))
}

/// H4 worst-case bound of an ``(N, 4)`` pose array → ``(worst, actuator, rod_length,
/// rail_position)`` each (N, 4) and ``status`` (N,). ``dP`` is (12,) chain-major.
#[pyfunction]
#[pyo3(signature = (model, poses, branch, dq, dm, dp, threads=0))]
#[allow(clippy::too_many_arguments)]
fn h4_accuracy_bound<'py>(
    py: Python<'py>,
    model: &PyH4Model,
    poses: PyReadonlyArray2<'py, f64>,
    branch: PyReadonlyArray1<'py, f64>,
    dq: PyReadonlyArray1<'py, f64>,
    dm: PyReadonlyArray1<'py, f64>,
    dp: PyReadonlyArray1<'py, f64>,
    threads: usize,
) -> PyResult<(Arr<'py>, Arr<'py>, Arr<'py>, Arr<'py>, Arr<'py>)> {
    let n = poses.shape()[0];
    let flat = rows("poses", &poses, 4)?;
    let br: [f64; 4] = fixed("branch", &branch)?;
    let tol = H4Tolerances { dq: fixed("dq", &dq)?, dm: fixed("dM", &dm)?, dp: fixed("dP", &dp)? };
    let m = model.inner.clone();
    let t = super::util::threads(threads);
    let o = py.detach(|| accuracy::h4_bound_batch(&m, flat, &br, &tol, t))?;
    Ok((
        array(py, o.worst, &[n, 4])?,
        array(py, o.actuator, &[n, 4])?,
        array(py, o.rod_length, &[n, 4])?,
        array(py, o.rail_position, &[n, 4])?,
        array(py, o.status, &[n])?,
    ))
}

/// Monte Carlo accuracy of an H4 at one pose (4,) → ``(samples (n, 4), status (n,),
/// draws (n, 20) [δq, δM, δP] or (n, 0))``.
#[pyfunction]
#[pyo3(signature = (model, pose, branch, n, sigma_q, sigma_m, sigma_p, seed=0, distribution="normal", method="fk", return_draws=false, threads=0))]
#[allow(clippy::too_many_arguments)]
fn h4_monte_carlo<'py>(
    py: Python<'py>,
    model: &PyH4Model,
    pose: PyReadonlyArray1<'py, f64>,
    branch: PyReadonlyArray1<'py, f64>,
    n: usize,
    sigma_q: PyReadonlyArray1<'py, f64>,
    sigma_m: PyReadonlyArray1<'py, f64>,
    sigma_p: PyReadonlyArray1<'py, f64>,
    seed: u64,
    distribution: &str,
    method: &str,
    return_draws: bool,
    threads: usize,
) -> PyResult<(Arr<'py>, Arr<'py>, Arr<'py>)> {
    let p: [f64; 4] = fixed("pose", &pose)?;
    let br: [f64; 4] = fixed("branch", &branch)?;
    let sig = H4Tolerances { dq: fixed("sigma_q", &sigma_q)?, dm: fixed("sigma_M", &sigma_m)?, dp: fixed("sigma_P", &sigma_p)? };
    let d = parse_dist(distribution)?;
    let me = parse_method(method)?;
    let m = model.inner.clone();
    let t = super::util::threads(threads);
    let o = py.detach(|| accuracy::h4_monte_carlo(&m, &p, &br, n, &sig, seed, d, me, return_draws, t))?;
    let w = if return_draws { 20 } else { 0 };
    Ok((array(py, o.samples, &[n, 4])?, array(py, o.status, &[n])?, array(py, o.draws, &[n, w])?))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(cable_accuracy_bound, m)?)?;
    m.add_function(wrap_pyfunction!(cable_monte_carlo, m)?)?;
    m.add_function(wrap_pyfunction!(accuracy_cable_fk, m)?)?;
    m.add_function(wrap_pyfunction!(h4_accuracy_bound, m)?)?;
    m.add_function(wrap_pyfunction!(h4_monte_carlo, m)?)?;
    Ok(())
}
