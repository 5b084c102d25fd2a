//! The ONE binding helper of batched calls:
//! threads (validated) → numpy outputs allocated from the result type's field list
//! (memory checked first) → GIL released → the row driver writes straight into them
//! (Ctrl-C checked about every 50 ms) → arrays returned as a tuple or a dict.
//!
//! ```ignore
//! let mut b = Batch::new(py, n, CableIkOut::layout(m))?;
//! b.run(py, threads, |bufs, exec| {
//!     let (view, status) = bufs.parts()?;
//!     kinematics::ik_into(exec, &model, poses, view, status)
//! })?;
//! b.tuple(py)   // (lengths, units, vectors, status)
//! ```
//!
//! **Interrupts.** When Ctrl-C (or any signal whose Python handler raises) arrives during
//! a call, the workers finish the chunk they are on and stop (the finished rows are always
//! the first ones), and the call raises the exception the signal handler raised (normally
//! `KeyboardInterrupt`) with two extra attributes: `rows_evaluated` (k) and `partial`:
//! what the call would have returned for its first k rows (every array cut to its first
//! k rows, exactly the values a call on those rows alone gives; no row of it has status
//! 255). So `except KeyboardInterrupt as e: e.partial` keeps the work done. The rows not
//! evaluated are never written (on a huge output the interrupt costs nothing extra).

use crate::batch::{check_memory, layout_bytes, Done, Dtype, Exec, Field, RawView, Threads};
use crate::Error;
use numpy::npyffi::{self, npy_intp};
use numpy::{PyArrayDescrMethods, PY_ARRAY_API};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyTuple};
use pyo3::BoundObject;
use std::os::raw::c_int;
use std::sync::Mutex;

/// A `threads=` argument, validated once here: an integer in `0 ..= 4 × cores`
/// (0 = all cores). Bools, floats, strings, NaN and out-of-range values are an
/// `InputError` naming `threads`.
#[derive(Debug, Clone, Copy)]
pub struct ThreadsArg(pub Threads);

impl ThreadsArg {
    pub const ALL: ThreadsArg = ThreadsArg(Threads::All);
}

impl<'a, 'py> FromPyObject<'a, 'py> for ThreadsArg {
    type Error = PyErr;
    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        let bad = |what: String| -> PyErr {
            Error::Invalid(format!(
                "threads must be an integer in 0..={} (0 = all cores), got {what}",
                crate::batch::max_threads()
            ))
            .into()
        };
        if obj.is_instance_of::<PyBool>() {
            return Err(bad(format!("the bool {}", obj.repr().map(|r| r.to_string()).unwrap_or_default())));
        }
        match obj.extract::<i64>() {
            Ok(v) => Ok(ThreadsArg(Threads::checked(v as i128)?)),
            Err(_) => {
                let repr = obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into());
                let ty = obj.get_type().name().map(|n| n.to_string()).unwrap_or_default();
                Err(bad(format!("{repr} ({ty})")))
            }
        }
    }
}

/// Raw output buffers handed to the detached closure (the numpy arrays stay owned by
/// [`Batch`] on the calling side).
pub struct Bufs {
    n: usize,
    fields: Vec<Field>,
    ptrs: Vec<*mut u8>,
    status: *mut u8,
}

// SAFETY: the pointers refer to freshly allocated numpy arrays that no other code can
// reach until the call returns; they are used by one thread at a time (the driver splits
// them into disjoint rows).
unsafe impl Send for Bufs {}

impl Bufs {
    /// The typed view of the outputs and the status slice.
    pub fn parts<'a, V: RawView<'a>>(&'a mut self) -> crate::Result<(V, &'a mut [u8])> {
        // SAFETY: see `Batch::new`: each pointer holds n × width elements of the field's
        // dtype (zeroed, or float64 of any bit pattern for `new_written`), alive and
        // unaliased while `self` is borrowed.
        let view = unsafe { V::from_raw(self.n, &self.fields, &self.ptrs)? };
        let status: &'a mut [u8] =
            if self.n == 0 { &mut [] } else { unsafe { std::slice::from_raw_parts_mut(self.status, self.n) } };
        Ok((view, status))
    }
}

/// A zeroed C-contiguous numpy array and its data pointer; allocation failure is a
/// `MemoryError`, never an abort.
pub(crate) fn zeros<'py>(py: Python<'py>, dtype: Dtype, shape: &[usize]) -> PyResult<(Bound<'py, PyAny>, *mut u8)> {
    alloc(py, dtype, shape, true)
}

/// A C-contiguous numpy array (zeroed or not) and its data pointer; allocation failure
/// is a `MemoryError`, never an abort.
fn alloc<'py>(py: Python<'py>, dtype: Dtype, shape: &[usize], zeroed: bool) -> PyResult<(Bound<'py, PyAny>, *mut u8)> {
    let descr = match dtype {
        Dtype::F64 => numpy::dtype::<f64>(py),
        Dtype::U8 => numpy::dtype::<u8>(py),
        Dtype::Bool => numpy::dtype::<bool>(py),
        Dtype::U32 => numpy::dtype::<u32>(py),
        Dtype::I64 => numpy::dtype::<i64>(py),
    };
    let mut dims: Vec<npy_intp> = Vec::with_capacity(shape.len());
    for &d in shape {
        dims.push(npy_intp::try_from(d).map_err(|_| Error::Memory { what: "an output".into(), bytes: u128::MAX, available: None })?);
    }
    // SAFETY: PyArray_Zeros steals the descriptor reference; a NULL result has set a
    // Python error (MemoryError), which `from_owned_ptr_or_err` returns.
    unsafe {
        let ptr = if zeroed {
            PY_ARRAY_API.PyArray_Zeros(py, dims.len() as c_int, dims.as_mut_ptr(), descr.into_dtype_ptr(), 0)
        } else {
            PY_ARRAY_API.PyArray_Empty(py, dims.len() as c_int, dims.as_mut_ptr(), descr.into_dtype_ptr(), 0)
        };
        let obj = Bound::from_owned_ptr_or_err(py, ptr)?;
        let data = (*(ptr as *mut npyffi::PyArrayObject)).data as *mut u8;
        Ok((obj, data))
    }
}

/// The outputs of one batched call (see the module docs).
pub struct Batch<'py> {
    names: Vec<&'static str>,
    arrays: Vec<Bound<'py, PyAny>>,
    status: Bound<'py, PyAny>,
    bufs: Option<Bufs>,
    interrupt: Option<(PyErr, usize)>,
}

impl<'py> Batch<'py> {
    /// Allocate the `(n, *shape)` arrays of `fields` and the `(n,)` uint8 status, after
    /// checking the memory they need.
    pub fn new(py: Python<'py>, n: usize, fields: Vec<Field>) -> PyResult<Self> {
        Self::new_with(py, n, fields, true)
    }

    /// [`Batch::new`] without zeroing the field arrays (one pass less over the output
    /// memory), for kernels that write every value of every row they are given (the
    /// driver fills the rows of an interrupted call with NaN / 0 itself). The status
    /// array is zeroed as always. Only for float64 fields (every bit pattern of the
    /// fresh memory is a valid f64); other dtypes are zeroed.
    pub fn new_written(py: Python<'py>, n: usize, fields: Vec<Field>) -> PyResult<Self> {
        let all_f64 = fields.iter().all(|f| f.dtype == Dtype::F64);
        Self::new_with(py, n, fields, !all_f64)
    }

    fn new_with(py: Python<'py>, n: usize, fields: Vec<Field>, zeroed: bool) -> PyResult<Self> {
        check_memory(&format!("the outputs of {n} rows"), layout_bytes(&fields, n))?;
        let mut arrays = Vec::with_capacity(fields.len());
        let mut ptrs = Vec::with_capacity(fields.len());
        for f in &fields {
            let mut shape = Vec::with_capacity(1 + f.shape.len());
            shape.push(n);
            shape.extend_from_slice(&f.shape);
            let (a, p) = alloc(py, f.dtype, &shape, zeroed)?;
            arrays.push(a);
            ptrs.push(p);
        }
        let (status, sp) = zeros(py, Dtype::U8, &[n])?;
        let names = fields.iter().map(|f| f.name).collect();
        Ok(Batch { names, arrays, status, bufs: Some(Bufs { n, fields, ptrs, status: sp }), interrupt: None })
    }

    /// Run `f` once with the GIL released and a Ctrl-C check installed. Errors of `f`
    /// are raised; an interrupt is raised by [`Batch::tuple`] / [`Batch::dict`] /
    /// [`Batch::finish`] after the partial result is built.
    pub fn run<F>(&mut self, py: Python<'py>, threads: ThreadsArg, f: F) -> PyResult<Done>
    where
        F: FnOnce(&mut Bufs, &Exec<'_>) -> crate::Result<Done> + Send,
    {
        let mut bufs = self.bufs.take().ok_or_else(|| Error::Invalid("internal: batch run twice".into()))?;
        let (done, caught) = run_detached_with(py, threads.0, false, |exec| f(&mut bufs, exec));
        let done = done?;
        if done.interrupted || caught.is_some() {
            let e = caught.unwrap_or_else(|| PyKeyboardInterrupt::new_err("interrupted"));
            self.interrupt = Some((e, done.evaluated));
        }
        Ok(done)
    }

    /// The output array `name`.
    pub fn get(&self, name: &str) -> PyResult<Bound<'py, PyAny>> {
        match self.names.iter().position(|n| *n == name) {
            Some(k) => Ok(self.arrays[k].clone()),
            None => Err(Error::Invalid(format!("internal: no output {name}")).into()),
        }
    }

    /// Build the return value with `build`; after an interrupt, raise instead with the
    /// value attached as `partial`.
    pub fn finish<R, B>(mut self, py: Python<'py>, build: B) -> PyResult<R>
    where
        R: IntoPyObject<'py>,
        B: FnOnce(&Self) -> PyResult<R>,
    {
        let Some((e, evaluated)) = self.interrupt.take() else {
            return build(&self);
        };
        // the evaluated rows are the prefix 0..evaluated: hand back views of just those
        // (the driver did not write the rest, so an interrupted call over a huge output
        // never touches its unevaluated pages)
        let mut b = self;
        let cut = pyo3::types::PySlice::new(py, 0, evaluated as isize, 1);
        for a in b.arrays.iter_mut() {
            *a = a.get_item(&cut)?;
        }
        b.status = b.status.get_item(&cut)?;
        let partial = build(&b)?.into_pyobject(py).map_err(Into::into)?;
        Err(with_partial(py, e, partial.into_any().into_bound(), evaluated))
    }

    /// `(field arrays…, status)` in declaration order.
    pub fn tuple(self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        self.finish(py, |b| {
            let mut items: Vec<Bound<'py, PyAny>> = b.arrays.clone();
            items.push(b.status.clone());
            PyTuple::new(py, items)
        })
    }

    /// `{name: array, …, "status": status}`.
    pub fn dict(self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.finish(py, |b| {
            let d = b.fields_dict(py)?;
            d.set_item("status", &b.status)?;
            Ok(d)
        })
    }

    /// `{name: array, …}` without the status (for results whose rows cannot fail).
    pub fn dict_without_status(self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.finish(py, |b| b.fields_dict(py))
    }

    fn fields_dict(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, a) in self.names.iter().zip(&self.arrays) {
            d.set_item(*name, a)?;
        }
        Ok(d)
    }
}

/// Attach the partial result of an interrupted call to the exception the signal handler
/// raised (`partial`, `rows_evaluated`; best effort: an exception without a `__dict__`
/// just lacks them).
pub fn with_partial<'py>(py: Python<'py>, e: PyErr, partial: Bound<'py, PyAny>, evaluated: usize) -> PyErr {
    let ev = e.value(py);
    let _ = ev.setattr("partial", partial);
    let _ = ev.setattr("rows_evaluated", evaluated);
    e
}

/// Run `f` with the GIL released and a cancellation check that re-acquires it briefly
/// on the calling thread to run Python's signal handlers. Returns `f`'s result and the
/// exception a handler raised, if any.
pub fn run_detached<R, F>(py: Python<'_>, threads: Threads, f: F) -> (R, Option<PyErr>)
where
    F: FnOnce(&Exec<'_>) -> R + Send,
    R: Send,
{
    run_detached_with(py, threads, true, f)
}

/// [`run_detached`] with [`Exec::fill_unfinished`] set to `fill`.
fn run_detached_with<R, F>(py: Python<'_>, threads: Threads, fill: bool, f: F) -> (R, Option<PyErr>)
where
    F: FnOnce(&Exec<'_>) -> R + Send,
    R: Send,
{
    let caught: Mutex<Option<PyErr>> = Mutex::new(None);
    let cancel = || -> bool {
        Python::attach(|py| match py.check_signals() {
            Ok(()) => false,
            Err(e) => {
                if let Ok(mut g) = caught.lock() {
                    g.get_or_insert(e);
                }
                true
            }
        })
    };
    let r = py.detach(|| {
        let exec = Exec::new(threads).with_cancel(&cancel);
        f(&if fill { exec } else { exec.without_unfinished_fill() })
    });
    (r, caught.into_inner().unwrap_or_else(|e| e.into_inner()))
}
