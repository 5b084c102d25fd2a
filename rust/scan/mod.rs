//! Dense workspace scans: metric kernels evaluated over lazily generated pose grids,
//! chunk by chunk, with reductions that need no full output.
//!
//! Design
//! - A metric kernel implements [`PoseMetric`]: for one pose of width
//!   [`PoseMetric::pose_width`] it writes [`PoseMetric::width`] values (its selected
//!   columns, e.g. `det`, `sigma_min`) and returns a [`Status`]. Kernels own no mutable
//!   state; per-thread scratch comes from [`PoseMetric::scratch`]. Kernels here:
//!   [`cable::CableMetrics`] (det J, σ_min, σ_max, cond₂ of the m × 6 Jacobian, det J2 of
//!   Su Eq. 39, reachability, min/max cable length) and [`h4::H4Metrics`] (det J⁻¹,
//!   det J_x, σ/cond of J⁻¹, reachability). Other areas plug in by implementing the trait
//!   (e.g. an H4 constraint-singularity or LCAA-σ kernel, a cable force-margin kernel) and
//!   adding one match arm in `rust/python/scan.rs`; the executor and the reductions are
//!   generic.
//! - A pose source ([`Poses`]) is an explicit row-major `(N, k)` slice or an [`AxesGrid`]:
//!   the lazy Cartesian product of 1-D axes over a subset of the pose coordinates, the
//!   other coordinates fixed at a base pose, flattened in C order (last axis fastest).
//! - [`scan_full`] evaluates a range of grid indices into `(n, width)` values + statuses
//!   (through [`crate::batch::run`]); [`scan_reduce`] evaluates a range into
//!   per-column [`reduce::Acc`] accumulators (min/argmin, max/argmax, sum/count for the
//!   mean, optional histogram) and per-status counts, without storing the values.
//!   Work is split into fixed sub-chunks of [`SUBCHUNK`] poses whose partial results are
//!   merged in index order as they come ([`crate::batch::fold`]: memory bounded, not
//!   growing with the range), so every result is bitwise identical for any thread count
//!   (and for any split of the index range into calls, as long as the calls are merged in
//!   order with [`reduce::Acc::merge`]).

pub mod cable;
pub mod h4;
pub mod reduce;
pub mod sigma;

use crate::batch::{self, Done, Exec, Index, Threads};
use crate::error::{Error, Result};
use crate::status::Status;
use reduce::{Acc, ReduceOut};

/// Poses per work item of [`scan_reduce`] (fixed: results never depend on the threads).
pub const SUBCHUNK: usize = 2048;
/// Poses per [`PoseMetric::eval_block`] call within a [`scan_reduce`] work item.
const REDUCE_BLOCK: usize = 256;

/// A batched pose metric (see the module docs). `eval` must not panic for any finite or
/// non-finite pose; it writes exactly `width()` values into `out`.
pub trait PoseMetric: Sync {
    /// Per-thread scratch.
    type Scratch: Send;
    /// Number of pose coordinates k (6 for cable robots, 4 for the H4).
    fn pose_width(&self) -> usize;
    /// Number of output values per pose.
    fn width(&self) -> usize;
    /// Fresh scratch.
    fn scratch(&self) -> Self::Scratch;
    /// Evaluate one pose (`pose.len() == pose_width()`, `out.len() == width()`).
    fn eval(&self, scratch: &mut Self::Scratch, pose: &[f64], out: &mut [f64]) -> Status;
    /// Evaluate poses `first .. first + status.len()` of `poses` into `out` (`width()`
    /// values per pose) and their status codes. By default [`eval`](Self::eval) pose by
    /// pose; a kernel may take several poses at once (SIMD across poses) as long as each
    /// pose's values are bitwise those of `eval`.
    fn eval_block(&self, scratch: &mut Self::Scratch, poses: Poses<'_>, first: usize, out: &mut [f64], status: &mut [u8]) {
        eval_each(self, scratch, poses, first, out, status);
    }
}

/// [`PoseMetric::eval_block`] pose by pose.
pub fn eval_each<M: PoseMetric + ?Sized>(metric: &M, scratch: &mut M::Scratch, poses: Poses<'_>, first: usize, out: &mut [f64], status: &mut [u8]) {
    let (k, w) = (metric.pose_width(), metric.width());
    let mut pose = [0.0; 16];
    let Some(pose) = pose.get_mut(..k) else {
        let mut v = vec![0.0; k];
        for (i, st) in status.iter_mut().enumerate() {
            poses.pose_into(first + i, k, &mut v);
            *st = metric.eval(scratch, &v, &mut out[i * w..(i + 1) * w]).code();
        }
        return;
    };
    for (i, st) in status.iter_mut().enumerate() {
        poses.pose_into(first + i, k, pose);
        *st = metric.eval(scratch, pose, &mut out[i * w..(i + 1) * w]).code();
    }
}

/// The lazy Cartesian product of 1-D axes over some pose coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct AxesGrid {
    base: Vec<f64>,
    coords: Vec<usize>,
    axes: Vec<Vec<f64>>,
    len: usize,
}

impl AxesGrid {
    /// `base` (k,) fixes the coordinates not scanned; `coords[j]` is the pose coordinate
    /// that `axes[j]` runs over (distinct, < k). An empty axis list is the single pose
    /// `base`.
    pub fn new(base: Vec<f64>, coords: Vec<usize>, axes: Vec<Vec<f64>>) -> Result<Self> {
        let k = base.len();
        if coords.len() != axes.len() {
            return Err(Error::Invalid(format!("{} coordinates for {} axes", coords.len(), axes.len())));
        }
        for (j, &c) in coords.iter().enumerate() {
            if c >= k {
                return Err(Error::Invalid(format!("axis {j}: coordinate {c} out of range for a pose of width {k}")));
            }
            if coords[..j].contains(&c) {
                return Err(Error::Invalid(format!("coordinate {c} is scanned by two axes")));
            }
        }
        let mut len: usize = 1;
        for (j, a) in axes.iter().enumerate() {
            len = len
                .checked_mul(a.len())
                .ok_or_else(|| Error::Invalid(format!("axis {j}: grid size overflows")))?;
        }
        Ok(AxesGrid { base, coords, axes, len })
    }
    /// Number of poses.
    pub fn len(&self) -> usize {
        self.len
    }
    /// True when some axis is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// Write pose number `flat` (C order, last axis fastest) into `out` (length k).
    pub fn pose_into(&self, flat: usize, out: &mut [f64]) {
        out.copy_from_slice(&self.base);
        let mut rest = flat;
        for j in (0..self.axes.len()).rev() {
            let n = self.axes[j].len().max(1);
            let i = rest % n;
            rest /= n;
            if let Some(v) = self.axes[j].get(i) {
                out[self.coords[j]] = *v;
            }
        }
    }
}

/// Where the poses of a scan come from.
#[derive(Debug, Clone, Copy)]
pub enum Poses<'a> {
    /// Row-major `(n, k)` poses; index `i` is row `i`.
    Explicit(&'a [f64]),
    /// A lazy grid; index `i` is grid pose `i`.
    Grid(&'a AxesGrid),
}

impl Poses<'_> {
    fn check(&self, k: usize, start: usize, stop: usize) -> Result<()> {
        if stop < start {
            return Err(Error::Invalid(format!("range {start}..{stop} is reversed")));
        }
        match self {
            Poses::Explicit(p) => {
                if p.len() % k != 0 {
                    return Err(Error::shape("poses", format!("(N, {k})"), &[p.len()]));
                }
                if stop > p.len() / k {
                    return Err(Error::Invalid(format!("range end {stop} beyond {} poses", p.len() / k)));
                }
            }
            Poses::Grid(g) => {
                if g.base.len() != k {
                    return Err(Error::shape("base", format!("({k},)"), &[g.base.len()]));
                }
                if stop > g.len() {
                    return Err(Error::Invalid(format!("range end {stop} beyond {} grid poses", g.len())));
                }
            }
        }
        Ok(())
    }
    #[inline]
    fn pose_into(&self, i: usize, k: usize, out: &mut [f64]) {
        match self {
            Poses::Explicit(p) => out.copy_from_slice(&p[i * k..(i + 1) * k]),
            Poses::Grid(g) => g.pose_into(i, out),
        }
    }
}

crate::row_outputs! {
    /// Output of [`scan_full_into`].
    pub struct ScanOut / ScanBatch (width: usize) {
        /// (n, width) metric values.
        values: f64 = [width],
    }
}

/// Evaluate poses `start..stop` of `poses` into caller buffers (`stop − start` rows).
pub fn scan_full_into<M: PoseMetric>(
    exec: &Exec<'_>,
    metric: &M,
    poses: Poses<'_>,
    start: usize,
    stop: usize,
    out: ScanOut<'_>,
    status: &mut [u8],
) -> Result<Done> {
    let k = metric.pose_width();
    poses.check(k, start, stop)?;
    let w = metric.width();
    if out.values.width() != w {
        return Err(Error::Invalid(format!("internal: scan output of width {} for {} metric columns", out.values.width(), w)));
    }
    batch::run_chunks(exec, &Index(stop - start), out, status, || metric.scratch(), |s, first, mut o, st| {
        metric.eval_block(s, poses, start + first, o.values.values(), st)
    })
}

/// Evaluate poses `start..stop` of `poses`: returns `((stop − start) × width` row-major
/// values, `(stop − start)` status codes).
pub fn scan_full<M: PoseMetric>(
    metric: &M,
    poses: Poses<'_>,
    start: usize,
    stop: usize,
    threads: Threads,
) -> Result<(Vec<f64>, Vec<u8>)> {
    poses.check(metric.pose_width(), start, stop)?;
    let mut b = ScanBatch::alloc(stop - start, metric.width())?;
    let (v, st) = b.view();
    scan_full_into(&threads.into(), metric, poses, start, stop, v, st)?;
    Ok((b.values, b.status))
}

/// Evaluate poses `start..stop` and reduce them column by column (no full output).
/// `bins[c]` (increasing edges, ≥ 2) requests a histogram of column `c` with
/// `numpy.histogram` semantics (last bin closed; values outside the edges not counted).
/// Indices in the accumulators are global (`start + local`).
pub fn scan_reduce<M: PoseMetric>(
    metric: &M,
    poses: Poses<'_>,
    start: usize,
    stop: usize,
    threads: Threads,
    bins: &[Option<Vec<f64>>],
) -> Result<ReduceOut> {
    scan_reduce_exec(&threads.into(), metric, poses, start, stop, bins).map(|(r, _)| r)
}

/// [`scan_reduce`] with cancellation: memory stays bounded whatever the range (partial
/// results of [`SUBCHUNK`] poses are merged in order as they come); on cancellation the
/// reduction covers exactly the first [`Done::evaluated`] poses of the range.
pub fn scan_reduce_exec<M: PoseMetric>(
    exec: &Exec<'_>,
    metric: &M,
    poses: Poses<'_>,
    start: usize,
    stop: usize,
    bins: &[Option<Vec<f64>>],
) -> Result<(ReduceOut, Done)> {
    let k = metric.pose_width();
    poses.check(k, start, stop)?;
    let w = metric.width();
    if bins.len() != w {
        return Err(Error::Invalid(format!("{} histogram specs for {} columns", bins.len(), w)));
    }
    for (c, b) in bins.iter().enumerate() {
        if let Some(e) = b {
            if e.len() < 2 || e.iter().any(|v| !v.is_finite()) || e.windows(2).any(|p| !(p[1] > p[0])) {
                return Err(Error::Invalid(format!(
                    "column {c}: histogram bins must be >= 2 finite, strictly increasing edges"
                )));
            }
        }
    }
    let mut total = ReduceOut::new(bins);
    let done = batch::fold(
        exec,
        stop - start,
        SUBCHUNK,
        || (metric.scratch(), vec![0.0; REDUCE_BLOCK * w], vec![0u8; REDUCE_BLOCK]),
        |(s, vals, sts), r| {
            let mut out = ReduceOut::new(bins);
            let mut i = start + r.start;
            while i < start + r.end {
                let n = REDUCE_BLOCK.min(start + r.end - i);
                metric.eval_block(s, poses, i, &mut vals[..n * w], &mut sts[..n]);
                for (j, st) in sts[..n].iter().enumerate() {
                    out.push((i + j) as u64, &vals[j * w..(j + 1) * w], *st);
                }
                i += n;
            }
            out
        },
        |part| total.merge(&part),
    );
    Ok((total, done))
}

/// Convenience: the accumulator of one column.
pub fn column(out: &ReduceOut, c: usize) -> Option<&Acc> {
    out.cols.get(c)
}

#[cfg(test)]
mod tests;
