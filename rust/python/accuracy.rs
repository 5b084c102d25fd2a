//! Bindings for kinematic accuracy (bounds, Monte Carlo) and the straight-line FK used by
//! the tracking simulation. Thin: re-check shapes, release the GIL, return arrays.

use super::cable::PyCableModel;
use super::h4::PyH4Model;
use super::run::{run_detached, Batch, ThreadsArg};
use super::util::{array, rows};
use crate::accuracy::{self, CableTolerances, Distribution, H4Tolerances, McMethod};
use crate::Error;
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// Memory check of a Monte Carlo output before the Rust side allocates it.
fn batch_check(n: usize, fields: Vec<crate::batch::Field>) -> Result<(), Error> {
    crate::batch::check_memory(&format!("{n} Monte Carlo samples"), crate::batch::layout_bytes(&fields, n))
}

/// `(samples (n, k), status (n,), draws (n, w))` of a Monte Carlo run; after an interrupt
/// the caught exception is raised with this tuple as `partial`.
fn mc_result<'py>(py: Python<'py>, o: accuracy::McBatch, caught: Option<PyErr>, kw: &[usize; 2]) -> PyResult<Bound<'py, PyTuple>> {
    let n = o.status.len();
    let evaluated = o.status.iter().filter(|&&s| s != crate::status::NOT_EVALUATED).count();
    let t = PyTuple::new(py, [array(py, o.samples, &[n, kw[0]])?, array(py, o.status, &[n])?, array(py, o.draws, &[n, kw[1]])?])?;
    match caught {
        None => Ok(t),
        Some(e) => Err(super::run::with_partial(py, e, t.into_any(), evaluated)),
    }
}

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
#[pyo3(signature = (model, poses, dl, dp_platform, dp_base, threads=ThreadsArg::ALL))]
fn cable_accuracy_bound<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    poses: PyReadonlyArray2<'py, f64>,
    dl: PyReadonlyArray1<'py, f64>,
    dp_platform: PyReadonlyArray1<'py, f64>,
    dp_base: PyReadonlyArray1<'py, f64>,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyTuple>> {
    let (m, p) = (&*model.inner, rows("poses", &poses, 6)?);
    let mc = m.n_cables();
    let tol = CableTolerances {
        dl: flat1("dl", &dl, mc)?,
        dp_platform: flat1("dp_platform", &dp_platform, 3 * mc)?,
        dp_base: flat1("dp_base", &dp_base, 3 * mc)?,
    };
    let mut b = Batch::new(py, p.len() / 6, accuracy::CableBoundOut::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        accuracy::cable_bound_into(exec, m, p, &tol, v, st)
    })?;
    b.tuple(py)
}


/// Monte Carlo accuracy of a cable robot at one pose (6,): ``n`` samples with standard
/// deviations ``sigma_l`` (m,), ``sigma_platform`` (3m,), ``sigma_base`` (3m,) →
/// ``(samples (n, 6) [δp, φ], status (n,), draws (n, 7m) or (n, 0))``.
#[pyfunction]
#[pyo3(signature = (model, pose, n, sigma_l, sigma_platform, sigma_base, seed=0, distribution="normal", method="linear", return_draws=false, threads=ThreadsArg::ALL))]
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
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyTuple>> {
    let run = cable_mc_run(py, model, pose, n, [sigma_l, sigma_platform, sigma_base], seed, distribution, method, return_draws, threads)?;
    mc_result(py, run.batch, run.caught, &[6, run.width])
}

/// The validated inputs and the kernel run of a cable Monte Carlo call (shared by
/// [`cable_monte_carlo`] and [`cable_monte_carlo_full`]).
struct CableMcRun {
    pose: [f64; 6],
    sig: CableTolerances,
    batch: accuracy::McBatch,
    caught: Option<PyErr>,
    /// Draw columns per sample (7m, or 0 without draws).
    width: usize,
}

/// Validate the inputs of a cable Monte Carlo call and run its kernel (GIL released).
#[allow(clippy::too_many_arguments)]
fn cable_mc_run<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    pose: PyReadonlyArray1<'py, f64>,
    n: usize,
    sigmas: [PyReadonlyArray1<'py, f64>; 3],
    seed: u64,
    distribution: &str,
    method: &str,
    return_draws: bool,
    threads: ThreadsArg,
) -> PyResult<CableMcRun> {
    let m = &*model.inner;
    let mc = m.n_cables();
    let p: [f64; 6] = fixed("pose", &pose)?;
    let [sigma_l, sigma_platform, sigma_base] = sigmas;
    let sig = CableTolerances {
        dl: flat1("sigma_l", &sigma_l, mc)?,
        dp_platform: flat1("sigma_platform", &sigma_platform, 3 * mc)?,
        dp_base: flat1("sigma_base", &sigma_base, 3 * mc)?,
    };
    let d = parse_dist(distribution)?;
    let me = parse_method(method)?;
    let w = if return_draws { 7 * mc } else { 0 };
    batch_check(n, accuracy::McOut::layout(6, w))?;
    let (r, caught) = run_detached(py, threads.0, |exec| accuracy::cable_monte_carlo_exec(m, &p, n, &sig, seed, d, me, return_draws, exec));
    Ok(CableMcRun { pose: p, sig, batch: r?, caught, width: w })
}

/// Straight-line FK by Newton: lengths (N, m), start poses (N, 6) or (1, 6) →
/// ``(poses (N, 6), max |residual| (N,), status (N,))``.
#[pyfunction]
#[pyo3(signature = (model, lengths, pose0, max_iter=50, threads=ThreadsArg::ALL))]
fn accuracy_cable_fk<'py>(
    py: Python<'py>,
    model: &PyCableModel,
    lengths: PyReadonlyArray2<'py, f64>,
    pose0: PyReadonlyArray2<'py, f64>,
    max_iter: usize,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyTuple>> {
    let m = &*model.inner;
    let n = lengths.shape()[0];
    let l = rows("lengths", &lengths, m.n_cables())?;
    let p0 = rows("pose0", &pose0, 6)?;
    let mut b = Batch::new(py, n, accuracy::CableFkOut::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        accuracy::cable_fk_into(exec, m, l, p0, max_iter.min(1000), v, st)
    })?;
    b.tuple(py)
}

/// H4 worst-case bound of an ``(N, 4)`` pose array → ``(worst, actuator, rod_length,
/// rail_position)`` each (N, 4) and ``status`` (N,). ``dP`` is (12,) chain-major.
#[pyfunction]
#[pyo3(signature = (model, poses, branch, dq, dm, dp, threads=ThreadsArg::ALL))]
#[allow(clippy::too_many_arguments)]
fn h4_accuracy_bound<'py>(
    py: Python<'py>,
    model: &PyH4Model,
    poses: PyReadonlyArray2<'py, f64>,
    branch: PyReadonlyArray1<'py, f64>,
    dq: PyReadonlyArray1<'py, f64>,
    dm: PyReadonlyArray1<'py, f64>,
    dp: PyReadonlyArray1<'py, f64>,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyTuple>> {
    let p = rows("poses", &poses, 4)?;
    let br: [f64; 4] = fixed("branch", &branch)?;
    let tol = H4Tolerances { dq: fixed("dq", &dq)?, dm: fixed("dM", &dm)?, dp: fixed("dP", &dp)? };
    let m = &*model.inner;
    let mut b = Batch::new(py, p.len() / 4, accuracy::H4BoundOut::layout())?;
    b.run(py, threads, |o, exec| {
        let (v, st) = o.parts()?;
        accuracy::h4_bound_into(exec, m, p, &br, &tol, v, st)
    })?;
    b.tuple(py)
}

/// Monte Carlo accuracy of an H4 at one pose (4,) → ``(samples (n, 4), status (n,),
/// draws (n, 20) [δq, δM, δP] or (n, 0))``.
#[pyfunction]
#[pyo3(signature = (model, pose, branch, n, sigma_q, sigma_m, sigma_p, seed=0, distribution="normal", method="fk", return_draws=false, threads=ThreadsArg::ALL))]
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
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyTuple>> {
    let p: [f64; 4] = fixed("pose", &pose)?;
    let br: [f64; 4] = fixed("branch", &branch)?;
    let sig = H4Tolerances { dq: fixed("sigma_q", &sigma_q)?, dm: fixed("sigma_M", &sigma_m)?, dp: fixed("sigma_P", &sigma_p)? };
    let d = parse_dist(distribution)?;
    let me = parse_method(method)?;
    let m = &*model.inner;
    let w = if return_draws { 20 } else { 0 };
    batch_check(n, accuracy::McOut::layout(4, w))?;
    let (r, caught) = run_detached(py, threads.0, |exec| accuracy::h4_monte_carlo_exec(m, &p, &br, n, &sig, seed, d, me, return_draws, exec));
    mc_result(py, r?, caught, &[4, w])
}

/// Monte Carlo summary over the OK rows of ``samples`` (n, k) (see
/// ``accuracy::mc_summary``) → ``(rms (k,), rms_position, percentiles (q, k),
/// percentiles_position (q,), conv_rms (c, k), conv_stderr (c, k), conv_rms_position (c,),
/// conv_stderr_position (c,))``.
#[pyfunction]
#[pyo3(signature = (samples, status, pos_cols, percentiles, checkpoints, threads=ThreadsArg::ALL))]
fn mc_summary<'py>(
    py: Python<'py>,
    samples: PyReadonlyArray2<'py, f64>,
    status: PyReadonlyArray1<'py, u8>,
    pos_cols: Vec<usize>,
    percentiles: Vec<f64>,
    checkpoints: Vec<usize>,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyTuple>> {
    let k = samples.shape()[1];
    let s = samples.as_slice().map_err(|_| Error::Invalid("samples: array must be C-contiguous".into()))?;
    let st = status.as_slice().map_err(|_| Error::Invalid("status: array must be contiguous".into()))?;
    let r = py.detach(|| accuracy::mc_summary_on(s, k, st, &pos_cols, &percentiles, &checkpoints, threads.0))?;
    summary_tuple(py, r, k, percentiles.len(), checkpoints.len())
}

/// The tuple of [`mc_summary`] from a summary of `k` components, `nq` percentiles and
/// `nc` checkpoints.
fn summary_tuple(py: Python<'_>, r: accuracy::McSummary, k: usize, nq: usize, nc: usize) -> PyResult<Bound<'_, PyTuple>> {
    let items: [Bound<'_, PyAny>; 8] = [
        array(py, r.rms, &[k])?,
        r.rms_position.into_pyobject(py)?.into_any(),
        array(py, r.percentiles, &[nq, k])?,
        array(py, r.percentiles_position, &[nq])?,
        array(py, r.conv_rms, &[nc, k])?,
        array(py, r.conv_stderr, &[nc, k])?,
        array(py, r.conv_rms_position, &[nc])?,
        array(py, r.conv_stderr_position, &[nc])?,
    ];
    PyTuple::new(py, items)
}

/// [`cable_monte_carlo`] and everything the Python result needs in one call: ``(samples
/// (n, 6), status (n,), draws (n, 7m) or (n, 0), summary, checkpoints (c,) int64,
/// linear_rms (6,), (worst (6,), from_lengths (6,), from_anchors (6,), bound status))``
/// with ``summary`` the tuple of [`mc_summary`] of the OK samples (position columns
/// 0..3, ``checkpoints`` = ``accuracy::mc_checkpoints`` of the OK count) and the bound
/// Su's at ``tolerance_factor`` × σ. No OK sample: ``InputError``. An interrupt raises
/// with ``(samples, status, draws)`` as ``partial``, as [`cable_monte_carlo`].
#[pyfunction]
#[pyo3(signature = (model, pose, n, sigma_l, sigma_platform, sigma_base, seed=0, distribution="normal", method="linear", return_draws=false, percentiles=vec![50.0, 95.0, 99.0], tolerance_factor=3.0, threads=ThreadsArg::ALL))]
#[allow(clippy::too_many_arguments)]
fn cable_monte_carlo_full<'py>(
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
    percentiles: Vec<f64>,
    tolerance_factor: f64,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyTuple>> {
    let m = &*model.inner;
    let CableMcRun { pose: p, sig, batch: o, caught, width: w } =
        cable_mc_run(py, model, pose, n, [sigma_l, sigma_platform, sigma_base], seed, distribution, method, return_draws, threads)?;
    if caught.is_some() {
        return mc_result(py, o, caught, &[6, w]);
    }
    let x = py.detach(|| accuracy::cable_monte_carlo_summary(m, &p, &sig, &o, &percentiles, tolerance_factor, threads.0))?;
    let nc = x.checkpoints.len();
    let ck: Vec<i64> = x.checkpoints.iter().map(|&c| c as i64).collect();
    let b = x.bound;
    let bound: [Bound<'py, PyAny>; 4] = [
        array(py, b.worst, &[6])?,
        array(py, b.from_lengths, &[6])?,
        array(py, b.from_anchors, &[6])?,
        b.status[0].into_pyobject(py)?.into_any(),
    ];
    let kernel = mc_result(py, o, None, &[6, w])?;
    let items: [Bound<'py, PyAny>; 7] = [
        kernel.get_item(0)?,
        kernel.get_item(1)?,
        kernel.get_item(2)?,
        summary_tuple(py, x.summary, 6, percentiles.len(), nc)?.into_any(),
        array(py, ck, &[nc])?,
        array(py, x.linear_rms.to_vec(), &[6])?,
        PyTuple::new(py, bound)?.into_any(),
    ];
    PyTuple::new(py, items)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(cable_accuracy_bound, m)?)?;
    m.add_function(wrap_pyfunction!(cable_monte_carlo, m)?)?;
    m.add_function(wrap_pyfunction!(accuracy_cable_fk, m)?)?;
    m.add_function(wrap_pyfunction!(h4_accuracy_bound, m)?)?;
    m.add_function(wrap_pyfunction!(h4_monte_carlo, m)?)?;
    m.add_function(wrap_pyfunction!(mc_summary, m)?)?;
    m.add_function(wrap_pyfunction!(cable_monte_carlo_full, m)?)?;
    Ok(())
}
