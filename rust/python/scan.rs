//! Bindings for dense scans (`crate::scan`): one chunk of a scan per call, GIL released.
//!
//! A chunk is a range `start..stop` of pose indices of either an explicit `(n, k)` pose
//! array (passed already sliced: indices are rows of `poses`) or a lazy axes grid
//! (`base`, `coords`, `axes`; indices are flat C-order grid indices). Adding a kernel:
//! implement `crate::scan::PoseMetric` and add an arm to `with_kernel!`.

use super::cable::PyCableModel;
use super::h4::PyH4Model;
use super::run::{run_detached, with_partial, Batch, ThreadsArg};
use super::util::array;
use crate::batch::Done;
use crate::scan::cable::CableMetrics;
use crate::scan::h4::H4Metrics;
use crate::scan::reduce::ReduceOut;
use crate::scan::{scan_full_into, scan_reduce_exec, AxesGrid, Poses, ScanOut};
use crate::Error;
use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use std::sync::Arc;

enum Model {
    Cable(Arc<crate::cable::CableModel>),
    H4(Arc<crate::h4::H4Model>),
}

fn model_of(model: &Bound<'_, PyAny>) -> PyResult<Model> {
    if let Ok(m) = model.cast::<PyCableModel>() {
        return Ok(Model::Cable(m.get().inner.clone()));
    }
    if let Ok(m) = model.cast::<PyH4Model>() {
        return Ok(Model::H4(m.get().inner.clone()));
    }
    Err(Error::Invalid("model must be a parakin._core.CableModel or H4Model".into()).into())
}

/// Plain-Rust pose source (no Python object is touched while detached): explicit poses
/// are the borrowed rows of the (read-only borrowed) numpy array, as in the other batched
/// bindings, not a copy.
enum Source<'a> {
    Explicit(&'a [f64]),
    Grid(AxesGrid),
}

#[allow(clippy::too_many_arguments)]
fn source<'a>(
    k: usize,
    poses: Option<&'a PyReadonlyArray2<'_, f64>>,
    base: Option<PyReadonlyArray1<'_, f64>>,
    coords: Vec<usize>,
    axes: Vec<PyReadonlyArray1<'_, f64>>,
) -> Result<Source<'a>, Error> {
    match (poses, base) {
        (Some(p), None) => Ok(Source::Explicit(super::util::rows("poses", p, k)?)),
        (None, Some(b)) => {
            let bs = super::util::vector("base", &b, k)?.to_vec();
            let mut ax = Vec::with_capacity(axes.len());
            for (j, a) in axes.iter().enumerate() {
                let v = a.as_slice().map_err(|_| Error::Invalid(format!("axis {j}: not contiguous")))?;
                ax.push(v.to_vec());
            }
            AxesGrid::new(bs, coords, ax)
        }
        .map(Source::Grid),
        _ => Err(Error::Invalid("give exactly one of poses= or base= (+ coords, axes)".into())),
    }
}

macro_rules! with_kernel {
    ($model:expr, $names:expr, $branch:expr, |$k:ident| $body:expr) => {
        match $model {
            Model::Cable(m) => {
                let $k = CableMetrics::from_names(&m, $names)?;
                $body
            }
            Model::H4(m) => {
                let $k = H4Metrics::from_names(&m, $branch, $names)?;
                $body
            }
        }
    };
}

fn branch_of(b: Option<PyReadonlyArray1<'_, f64>>) -> Result<[f64; 4], Error> {
    match b {
        None => Ok([1.0; 4]),
        Some(a) => {
            let s = super::util::vector("branch", &a, 4)?;
            Ok([s[0], s[1], s[2], s[3]])
        }
    }
}

fn span(start: usize, stop: usize) -> Result<usize, Error> {
    stop.checked_sub(start).ok_or_else(|| Error::Invalid(format!("range {start}..{stop} is reversed")))
}

/// Evaluate metric columns ``names`` on poses ``start..stop`` →
/// ``(values (n, len(names)), status (n,) uint8)``.
#[pyfunction]
#[pyo3(signature = (model, names, start, stop, poses=None, base=None, coords=Vec::new(), axes=Vec::new(), branch=None, threads=ThreadsArg::ALL))]
#[allow(clippy::too_many_arguments)]
fn scan_chunk<'py>(
    py: Python<'py>,
    model: &Bound<'py, PyAny>,
    names: Vec<String>,
    start: usize,
    stop: usize,
    poses: Option<PyReadonlyArray2<'py, f64>>,
    base: Option<PyReadonlyArray1<'py, f64>>,
    coords: Vec<usize>,
    axes: Vec<PyReadonlyArray1<'py, f64>>,
    branch: Option<PyReadonlyArray1<'py, f64>>,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyTuple>> {
    let model = model_of(model)?;
    let k = match model {
        Model::Cable(_) => 6,
        Model::H4(_) => 4,
    };
    let src = source(k, poses.as_ref(), base, coords, axes)?;
    let br = branch_of(branch)?;
    let n = span(start, stop)?;
    let mut b = Batch::new_written(py, n, ScanOut::layout(names.len()))?;
    b.run(py, threads, |o, exec| {
        let ps = match &src {
            Source::Explicit(v) => Poses::Explicit(v),
            Source::Grid(g) => Poses::Grid(g),
        };
        let (v, st) = o.parts()?;
        with_kernel!(model, &names, br, |kern| scan_full_into(exec, &kern, ps, start, stop, v, st))
    })?;
    b.tuple(py)
}

fn reduce_dict<'py>(py: Python<'py>, out: &ReduceOut) -> PyResult<Bound<'py, PyDict>> {
    let w = out.cols.len();
    let d = PyDict::new(py);
    d.set_item("min", array(py, out.cols.iter().map(|a| a.min).collect::<Vec<_>>(), &[w])?)?;
    d.set_item("argmin", array(py, out.cols.iter().map(|a| a.argmin).collect::<Vec<_>>(), &[w])?)?;
    d.set_item("max", array(py, out.cols.iter().map(|a| a.max).collect::<Vec<_>>(), &[w])?)?;
    d.set_item("argmax", array(py, out.cols.iter().map(|a| a.argmax).collect::<Vec<_>>(), &[w])?)?;
    d.set_item("sum", array(py, out.cols.iter().map(|a| a.sum).collect::<Vec<_>>(), &[w])?)?;
    d.set_item("count", array(py, out.cols.iter().map(|a| a.count).collect::<Vec<_>>(), &[w])?)?;
    let hist = PyList::empty(py);
    for a in &out.cols {
        if a.edges.is_some() {
            let nb = a.hist.len();
            hist.append(array(py, a.hist.clone(), &[nb])?)?;
        } else {
            hist.append(py.None())?;
        }
    }
    d.set_item("hist", hist)?;
    d.set_item("status_counts", array(py, out.status_counts.to_vec(), &[8])?)?;
    d.set_item("n", out.n)?;
    Ok(d)
}

/// Reduce metric columns ``names`` over poses ``start..stop`` without storing them →
/// dict with ``min, argmin, max, argmax, sum, count`` (each (len(names),)), ``hist``
/// (list of count arrays or None), ``status_counts`` (8,), ``n``. Memory does not grow
/// with the range; after Ctrl-C the exception carries the reduction of the first
/// ``n`` poses as ``partial``.
#[pyfunction]
#[pyo3(signature = (model, names, start, stop, poses=None, base=None, coords=Vec::new(), axes=Vec::new(), branch=None, bins=Vec::new(), threads=ThreadsArg::ALL))]
#[allow(clippy::too_many_arguments)]
fn scan_chunk_reduce<'py>(
    py: Python<'py>,
    model: &Bound<'py, PyAny>,
    names: Vec<String>,
    start: usize,
    stop: usize,
    poses: Option<PyReadonlyArray2<'py, f64>>,
    base: Option<PyReadonlyArray1<'py, f64>>,
    coords: Vec<usize>,
    axes: Vec<PyReadonlyArray1<'py, f64>>,
    branch: Option<PyReadonlyArray1<'py, f64>>,
    bins: Vec<Option<PyReadonlyArray1<'py, f64>>>,
    threads: ThreadsArg,
) -> PyResult<Bound<'py, PyDict>> {
    let model = model_of(model)?;
    let k = match model {
        Model::Cable(_) => 6,
        Model::H4(_) => 4,
    };
    let src = source(k, poses.as_ref(), base, coords, axes)?;
    let br = branch_of(branch)?;
    let mut edges: Vec<Option<Vec<f64>>> = Vec::with_capacity(bins.len());
    for (j, b) in bins.iter().enumerate() {
        edges.push(match b {
            None => None,
            Some(a) => Some(a.as_slice().map_err(|_| Error::Invalid(format!("bins {j}: not contiguous")))?.to_vec()),
        });
    }
    if edges.is_empty() {
        edges = vec![None; names.len()];
    }
    let (r, caught) = run_detached(py, threads.0, |exec| -> Result<(ReduceOut, Done), Error> {
        let ps = match &src {
            Source::Explicit(v) => Poses::Explicit(v),
            Source::Grid(g) => Poses::Grid(g),
        };
        with_kernel!(model, &names, br, |kern| scan_reduce_exec(exec, &kern, ps, start, stop, &edges))
    });
    let (out, done) = r?;
    let d = reduce_dict(py, &out)?;
    match caught {
        None if !done.interrupted => Ok(d),
        c => {
            let e = c.unwrap_or_else(|| pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted"));
            Err(with_partial(py, e, d.into_any(), done.evaluated))
        }
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(scan_chunk, m)?)?;
    m.add_function(wrap_pyfunction!(scan_chunk_reduce, m)?)?;
    Ok(())
}
