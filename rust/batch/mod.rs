//! Batched execution: the ONE typed row driver every batched kernel runs on.
//!
//! A kernel is a closure `(scratch, input row, output rows) -> Status` (the model and the
//! options are captured). [`run`] owns everything else:
//! - **fixed chunking**: rows are split into chunks of [`CHUNK`] rows, each processed in
//!   order by one worker, so a row's result never depends on the thread count (serial
//!   and parallel runs are bitwise identical; [`run_reset`] resets the scratch at each
//!   chunk start for kernels that carry state from row to row, e.g. warm starts);
//! - **threads**: at most [`Threads::workers`] workers of the process's one rayon pool
//!   (no pool per thread count); `Exactly(1)` runs on the calling thread;
//! - **per-thread scratch** (Pinocchio's `Data`): made once per worker by `init`;
//! - **typed outputs** ([`RowSet`], declared with [`row_outputs!`](crate::row_outputs)):
//!   f64 / u8 / bool / u32 / i64 columns written in place into caller buffers (the numpy
//!   arrays Python receives; no intermediate `Vec` and copy), and the per-row status;
//! - **cancellation** ([`Exec::cancel`]): checked on the calling thread about every
//!   [`POLL`]; when it fires, workers stop after their current chunk, finished rows are
//!   kept and every unfinished row gets status [`NOT_EVALUATED`] and unset values
//!   (NaN / 0; unless [`Exec::fill_unfinished`] is off), and [`Done::interrupted`] is
//!   set. The evaluated rows are always the prefix `0 .. Done::evaluated` (chunks are
//!   claimed in order and every claimed chunk is finished).
//!
//! [`fold`] is the reducing variant (scans that keep no per-row output): fixed blocks,
//! per-block partial results merged in index order, memory bounded independently of N.
//!
//! [`run_rows`] is the older chunk-level interface (f64 outputs only), kept for code not
//! yet ported; it runs on the same driver.

mod exec;
mod io;

pub use exec::{available_cores, check_memory, max_threads, Exec, Threads, POLL, THREADS_PER_CORE_CAP};
pub use io::{
    alloc_vec, layout_bytes, raw_col, vec_col, Col, Dtype, Elem, Field, Fixed, Flat, Index, RawView, Repeat, RowInput,
    RowSet,
};

use crate::error::{Error, Result};
use crate::status::{Status, NOT_EVALUATED};
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard};
use std::time::Instant;

/// Rows per work item (fixed: results never depend on the thread count).
pub const CHUNK: usize = 256;

/// What a driver call did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Done {
    /// Rows of the batch.
    pub rows: usize,
    /// Rows evaluated (all of them unless interrupted).
    pub evaluated: usize,
    /// The cancellation check fired: unfinished rows have status [`NOT_EVALUATED`].
    pub interrupted: bool,
}

impl Done {
    fn complete(n: usize) -> Self {
        Done { rows: n, evaluated: n, interrupted: false }
    }
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Count of running workers, with a condition variable the polling thread waits on.
struct Live {
    count: Mutex<usize>,
    cv: Condvar,
}

impl Live {
    fn new(n: usize) -> Self {
        Live { count: Mutex::new(n), cv: Condvar::new() }
    }
    /// Wait until every worker is done or `POLL` has passed; true while some still run.
    fn wait(&self) -> bool {
        let g = lock(&self.count);
        let (g, _) = self.cv.wait_timeout_while(g, POLL, |c| *c != 0).unwrap_or_else(|e| e.into_inner());
        *g != 0
    }
}

/// Decrements [`Live`] when a worker ends (also when it unwinds).
struct LiveGuard<'a>(&'a Live);

impl Drop for LiveGuard<'_> {
    fn drop(&mut self) {
        let mut g = lock(&self.0.count);
        *g = g.saturating_sub(1);
        self.0.cv.notify_all();
    }
}

/// Run `workers` copies of `work` on the pool; with a cancellation check (and not already
/// inside the pool), the calling thread polls it meanwhile and sets `stop` when it fires.
fn spawn_workers<W: Fn() + Sync>(exec: &Exec<'_>, workers: usize, stop: &AtomicBool, work: W) {
    let poll = exec.cancel.is_some() && rayon::current_thread_index().is_none();
    if poll {
        let live = Live::new(workers);
        rayon::in_place_scope(|sc| {
            for _ in 0..workers {
                sc.spawn(|_| {
                    let _g = LiveGuard(&live);
                    work();
                });
            }
            while live.wait() {
                if exec.cancelled() {
                    stop.store(true, Ordering::Relaxed);
                    break;
                }
            }
        });
    } else {
        rayon::scope(|sc| {
            for _ in 0..workers {
                sc.spawn(|_| work());
            }
        });
    }
}

/// The remaining rows of a batch, handed out chunk by chunk.
struct Rest<'s, O> {
    start: usize,
    out: O,
    status: &'s mut [u8],
}

/// Chunk-level core: `chunk(scratch, first row, outputs, statuses)` for consecutive
/// chunks of [`CHUNK`] rows (`status.len()` rows in all).
fn drive<O, S, FI, C>(exec: &Exec<'_>, out: O, status: &mut [u8], init: FI, chunk: C) -> Done
where
    O: RowSet,
    FI: Fn() -> S + Sync,
    C: Fn(&mut S, usize, O, &mut [u8]) + Sync,
{
    drive_rows(exec, CHUNK, out, status, init, chunk)
}

/// [`drive`] with chunks of `rows` rows (≥ 1).
fn drive_rows<O, S, FI, C>(exec: &Exec<'_>, rows: usize, out: O, status: &mut [u8], init: FI, chunk: C) -> Done
where
    O: RowSet,
    FI: Fn() -> S + Sync,
    C: Fn(&mut S, usize, O, &mut [u8]) + Sync,
{
    let rows = rows.max(1);
    let n = status.len();
    if n == 0 {
        return Done::complete(0);
    }
    let workers = exec.threads.workers(n.div_ceil(rows));
    if workers <= 1 {
        let mut s = init();
        let mut rest = Rest { start: 0, out, status };
        let mut last = Instant::now();
        while !rest.status.is_empty() {
            let len = rows.min(rest.status.len());
            let (o1, o2) = rest.out.split_rows(len);
            let (s1, s2) = std::mem::take(&mut rest.status).split_at_mut(len);
            chunk(&mut s, rest.start, o1, s1);
            rest = Rest { start: rest.start + len, out: o2, status: s2 };
            if !rest.status.is_empty() && exec.cancel.is_some() && last.elapsed() >= POLL {
                last = Instant::now();
                if exec.cancelled() {
                    if exec.fill_unfinished {
                        rest.out.fill_unset();
                    }
                    rest.status.fill(NOT_EVALUATED);
                    return Done { rows: n, evaluated: rest.start, interrupted: true };
                }
            }
        }
        return Done::complete(n);
    }
    let queue = Mutex::new(Some(Rest { start: 0, out, status }));
    let stop = AtomicBool::new(false);
    let evaluated = AtomicUsize::new(0);
    let claim = || -> Option<(usize, O, &mut [u8])> {
        let mut g = lock(&queue);
        let r = g.take()?;
        if r.status.is_empty() {
            *g = Some(r);
            return None;
        }
        let len = rows.min(r.status.len());
        let (o1, o2) = r.out.split_rows(len);
        let (s1, s2) = r.status.split_at_mut(len);
        *g = Some(Rest { start: r.start + len, out: o2, status: s2 });
        Some((r.start, o1, s1))
    };
    spawn_workers(exec, workers, &stop, || {
        let mut s = init();
        while !stop.load(Ordering::Relaxed) {
            let Some((start, o, st)) = claim() else { break };
            let len = st.len();
            chunk(&mut s, start, o, st);
            evaluated.fetch_add(len, Ordering::Relaxed);
        }
    });
    if let Some(mut r) = queue.into_inner().unwrap_or_else(|e| e.into_inner()) {
        if exec.fill_unfinished {
            r.out.fill_unset();
        }
        r.status.fill(NOT_EVALUATED);
    }
    Done { rows: n, evaluated: evaluated.into_inner(), interrupted: stop.into_inner() }
}

fn check_sizes<I: RowInput, O: RowSet>(input: &I, out: &O, n: usize) -> Result<()> {
    let ni = input.check_rows()?;
    if ni != n && ni != usize::MAX {
        return Err(Error::Invalid(format!("internal: {ni} input rows for {n} output rows")));
    }
    out.check(n)
}

/// Run `kernel` on every row: `status.len()` rows, inputs from `input`, outputs written
/// into `out` (one-row views of it), the returned status into `status`. See the module
/// docs for chunking, threads, scratch and cancellation. Mismatched buffer sizes are an
/// error (never a panic).
pub fn run<I, O, S, FI, K>(exec: &Exec<'_>, input: &I, out: O, status: &mut [u8], init: FI, kernel: K) -> Result<Done>
where
    I: RowInput,
    O: RowSet,
    FI: Fn() -> S + Sync,
    K: Fn(&mut S, I::Row, O) -> Status + Sync,
{
    run_reset(exec, input, out, status, init, |_| {}, kernel)
}

/// [`run`] with chunks of `rows` rows instead of [`CHUNK`], for costly kernels whose rows
/// are independent (a batch of a few hundred rows then still spreads over the threads;
/// results never depend on the chunking).
pub fn run_chunked<I, O, S, FI, K>(
    exec: &Exec<'_>,
    rows: usize,
    input: &I,
    out: O,
    status: &mut [u8],
    init: FI,
    kernel: K,
) -> Result<Done>
where
    I: RowInput,
    O: RowSet,
    FI: Fn() -> S + Sync,
    K: Fn(&mut S, I::Row, O) -> Status + Sync,
{
    let n = status.len();
    check_sizes(input, &out, n)?;
    Ok(drive_rows(exec, rows, out, status, init, |s, start, mut o, st| {
        for (r, code) in st.iter_mut().enumerate() {
            let (row, rest) = o.split_rows(1);
            o = rest;
            *code = kernel(s, input.row(start + r), row).code();
        }
    }))
}

/// [`run`] for kernels that take a whole chunk (e.g. four rows per SIMD register):
/// `kernel(scratch, first row, outputs of the chunk, statuses of the chunk)` for
/// consecutive chunks of [`CHUNK`] rows; it writes every value and status code of its
/// rows. A row's result must not depend on the other rows of its chunk (then it never
/// depends on the threads). The kernel reads its inputs itself; `input` fixes the row
/// count (checked against the outputs).
pub fn run_chunks<I, O, S, FI, K>(exec: &Exec<'_>, input: &I, out: O, status: &mut [u8], init: FI, kernel: K) -> Result<Done>
where
    I: RowInput,
    O: RowSet,
    FI: Fn() -> S + Sync,
    K: Fn(&mut S, usize, O, &mut [u8]) + Sync,
{
    let n = status.len();
    check_sizes(input, &out, n)?;
    Ok(drive(exec, out, status, init, kernel))
}

/// [`run`] with `reset(scratch)` called at the start of every chunk, for kernels whose
/// scratch carries state from one row to the next (warm starts): each chunk then starts
/// from the same state whatever the threads.
pub fn run_reset<I, O, S, FI, R, K>(
    exec: &Exec<'_>,
    input: &I,
    out: O,
    status: &mut [u8],
    init: FI,
    reset: R,
    kernel: K,
) -> Result<Done>
where
    I: RowInput,
    O: RowSet,
    FI: Fn() -> S + Sync,
    R: Fn(&mut S) + Sync,
    K: Fn(&mut S, I::Row, O) -> Status + Sync,
{
    let n = status.len();
    check_sizes(input, &out, n)?;
    Ok(drive(exec, out, status, init, |s, start, mut o, st| {
        reset(s);
        for (r, code) in st.iter_mut().enumerate() {
            let (row, rest) = o.split_rows(1);
            o = rest;
            *code = kernel(s, input.row(start + r), row).code();
        }
    }))
}

/// Reduce `0..n` without per-row output: `part(scratch, block)` for fixed blocks of
/// `block` indices (the last one shorter), the partial results passed to `merge` in index
/// order. Bitwise identical for any thread count; memory is bounded (a few blocks per
/// worker at a time), not proportional to `n`. On cancellation the blocks merged so far
/// are exactly the first [`Done::evaluated`] indices.
pub fn fold<S, A, FI, P, M>(exec: &Exec<'_>, n: usize, block: usize, init: FI, part: P, mut merge: M) -> Done
where
    A: Send,
    FI: Fn() -> S + Sync,
    P: Fn(&mut S, Range<usize>) -> A + Sync,
    M: FnMut(A),
{
    let block = block.max(1);
    let n_blocks = n.div_ceil(block);
    let range = |b: usize| b * block..((b + 1) * block).min(n);
    let workers = exec.threads.workers(n_blocks);
    let mut last = Instant::now();
    if workers <= 1 {
        let mut s = init();
        for b in 0..n_blocks {
            merge(part(&mut s, range(b)));
            if b + 1 < n_blocks && exec.cancel.is_some() && last.elapsed() >= POLL {
                last = Instant::now();
                if exec.cancelled() {
                    return Done { rows: n, evaluated: range(b).end, interrupted: true };
                }
            }
        }
        return Done::complete(n);
    }
    let per_round = 4 * workers;
    let slots: Vec<Mutex<Option<A>>> = (0..per_round).map(|_| Mutex::new(None)).collect();
    let stop = AtomicBool::new(false);
    let mut first = 0;
    while first < n_blocks {
        let count = per_round.min(n_blocks - first);
        let next = AtomicUsize::new(0);
        spawn_workers(exec, workers.min(count), &stop, || {
            let mut s = init();
            while !stop.load(Ordering::Relaxed) {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= count {
                    break;
                }
                let a = part(&mut s, range(first + k));
                *lock(&slots[k]) = Some(a);
            }
        });
        // merge the contiguous prefix of finished blocks, in order
        let mut merged = 0;
        for slot in slots.iter().take(count) {
            match lock(slot).take() {
                Some(a) => {
                    merge(a);
                    merged += 1;
                }
                None => break,
            }
        }
        for slot in slots.iter() {
            lock(slot).take();
        }
        first += merged;
        if stop.load(Ordering::Relaxed) || merged < count {
            return Done { rows: n, evaluated: if first < n_blocks { first * block } else { n }, interrupted: true };
        }
        if first < n_blocks && exec.cancel.is_some() && last.elapsed() >= POLL {
            last = Instant::now();
            if exec.cancelled() {
                return Done { rows: n, evaluated: first * block, interrupted: true };
            }
        }
    }
    Done::complete(n)
}

// ---------------------------------------------------------------------------------------
// the chunk-level interface (f64 outputs), on the same driver
// ---------------------------------------------------------------------------------------

/// One f64 output buffer of [`run_rows`]: `data.len() == n_rows * width`.
pub struct Out<'a> {
    pub data: &'a mut [f64],
    pub width: usize,
}

/// A chunk of work handed to a [`run_rows`] kernel: rows `start .. start + len` of the
/// batch, the matching pieces of each output buffer (piece `k` has `len * width_k`
/// values) and of the status array.
pub struct Chunk<'a> {
    pub start: usize,
    pub len: usize,
    pub outs: Vec<&'a mut [f64]>,
    pub status: &'a mut [u8],
}

/// Chunk-level interface: `kernel(scratch, chunk)` for every chunk of a batch of `n`
/// rows. Prefer [`run`] (typed outputs, per-row kernels). Mismatched buffers are an
/// `Err`, not a panic.
pub fn run_rows<S, I, K>(n: usize, threads: Threads, outs: Vec<Out<'_>>, status: &mut [u8], init: I, kernel: K) -> Result<()>
where
    I: Fn() -> S + Sync + Send,
    K: Fn(&mut S, &mut Chunk<'_>) + Sync + Send,
{
    if status.len() != n {
        return Err(Error::Invalid(format!("internal: status buffer has {} entries for {} rows", status.len(), n)));
    }
    let cols: Vec<Col<'_, f64>> = outs.into_iter().map(|o| Col::new("output", o.data, o.width)).collect();
    cols.check(n)?;
    drive(&Exec::new(threads), cols, status, init, |s, start, o, st| {
        let len = st.len();
        let mut c = Chunk { start, len, outs: o.into_iter().map(Col::into_values).collect(), status: st };
        kernel(s, &mut c);
    });
    Ok(())
}

/// Check a row-major `(n, k)` batch: length multiple of `k`. Returns `n`.
pub fn rows_of(name: &str, data: &[f64], k: usize) -> Result<usize> {
    if k == 0 || data.len() % k != 0 {
        return Err(Error::shape(name, format!("(N, {k})"), &[data.len()]));
    }
    Ok(data.len() / k)
}

#[cfg(test)]
mod tests;
