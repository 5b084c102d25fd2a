//! How a batched call runs: thread count (validated once, here), cancellation, and the
//! memory check done before any output is allocated.

use crate::error::{Error, Result};
use std::sync::OnceLock;
use std::time::Duration;

/// How many threads a batched call may use.
///
/// Threads come from ONE pool per process (rayon's global pool, sized by the core count
/// or `RAYON_NUM_THREADS`); no pool is ever created per thread count. `Exactly(k)` runs at
/// most `k` workers of it (so never more than the pool has); `Exactly(1)` runs serially on
/// the calling thread, without rayon. Results never depend on the choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Threads {
    /// Every thread of the pool.
    All,
    /// At most this many threads (1 = serial, on the calling thread).
    Exactly(usize),
}

/// Cap of an explicit thread count, as a multiple of the available cores.
pub const THREADS_PER_CORE_CAP: usize = 4;

/// Cores available to this process (at least 1).
pub fn available_cores() -> usize {
    static CORES: OnceLock<usize> = OnceLock::new();
    *CORES.get_or_init(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1))
}

/// The largest accepted explicit thread count: 4 × the available cores.
pub fn max_threads() -> usize {
    THREADS_PER_CORE_CAP * available_cores()
}

impl Threads {
    /// 0 → [`Threads::All`], n → [`Threads::Exactly`] (unchecked; the driver never runs
    /// more workers than its pool has whatever `n` is). User-facing code uses
    /// [`Threads::checked`].
    pub fn from_count(n: usize) -> Self {
        if n == 0 {
            Threads::All
        } else {
            Threads::Exactly(n)
        }
    }

    /// The ONE validation of a user's thread count: an integer in `0 ..= max_threads()`
    /// (0 = all cores); anything else is an error naming `threads`.
    pub fn checked(n: i128) -> Result<Self> {
        let max = max_threads();
        if n < 0 || n > max as i128 {
            return Err(Error::Invalid(format!(
                "threads must be an integer in 0..={max} (0 = all cores; at most {THREADS_PER_CORE_CAP} per core), got {n}"
            )));
        }
        Ok(Threads::from_count(n as usize))
    }

    /// Workers to run for `items` work items: at most the pool size, at least 1.
    pub fn workers(self, items: usize) -> usize {
        if items <= 1 || self == Threads::Exactly(1) {
            return 1; // serial: the pool is not even started
        }
        let pool = rayon::current_num_threads().max(1);
        let want = match self {
            Threads::All => pool,
            Threads::Exactly(k) => k.min(pool),
        };
        want.min(items).max(1)
    }
}

/// How often a long call looks for a cancellation request.
pub const POLL: Duration = Duration::from_millis(50);

/// Execution settings of one driver call: the threads and an optional cancellation check.
///
/// `cancel` is called on the calling thread only, about every [`POLL`] while the call
/// runs (never for calls shorter than that); when it returns true, workers finish the
/// chunk they are on and stop, and the call returns with the unfinished rows marked
/// `NOT_EVALUATED` ([`crate::status::NOT_EVALUATED`]).
#[derive(Clone, Copy)]
pub struct Exec<'c> {
    pub threads: Threads,
    pub cancel: Option<&'c (dyn Fn() -> bool + Sync)>,
    /// After a cancellation, write the unset value (NaN / 0) into the rows that were not
    /// evaluated (default). `false` leaves their values as they are (only their status
    /// is set to `NOT_EVALUATED`): for callers that hand back only the evaluated prefix,
    /// so an interrupted call over a huge fresh output does not touch its untouched pages.
    pub fill_unfinished: bool,
}

impl std::fmt::Debug for Exec<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Exec")
            .field("threads", &self.threads)
            .field("cancel", &self.cancel.is_some())
            .field("fill_unfinished", &self.fill_unfinished)
            .finish()
    }
}

impl<'c> Exec<'c> {
    /// No cancellation.
    pub fn new(threads: Threads) -> Self {
        Exec { threads, cancel: None, fill_unfinished: true }
    }
    /// Serial, no cancellation.
    pub fn serial() -> Self {
        Exec::new(Threads::Exactly(1))
    }
    /// With a cancellation check.
    pub fn with_cancel(self, cancel: &'c (dyn Fn() -> bool + Sync)) -> Self {
        Exec { cancel: Some(cancel), ..self }
    }
    /// Leave the values of unevaluated rows unwritten after a cancellation (see
    /// [`Exec::fill_unfinished`]).
    pub fn without_unfinished_fill(self) -> Self {
        Exec { fill_unfinished: false, ..self }
    }
    pub(crate) fn cancelled(&self) -> bool {
        self.cancel.is_some_and(|c| c())
    }
}

impl From<Threads> for Exec<'static> {
    fn from(t: Threads) -> Self {
        Exec::new(t)
    }
}

/// Sizes below this are allocated without asking the system.
const CHECK_ABOVE: u128 = 64 << 20;

/// Memory the system can give now (Linux `MemAvailable`, else `None` = unknown).
fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kb.checked_mul(1024)
}

/// Check, before allocating, that `bytes` for `what` can be had: more than the address
/// space or than the memory available is an [`Error::Memory`] naming the size. Small
/// sizes are not checked (their allocation is fallible anyway).
pub fn check_memory(what: &str, bytes: u128) -> Result<()> {
    if bytes > isize::MAX as u128 {
        return Err(Error::Memory { what: what.to_string(), bytes, available: None });
    }
    if bytes <= CHECK_ABOVE {
        return Ok(());
    }
    match available_memory() {
        Some(avail) if bytes > avail as u128 => Err(Error::Memory { what: what.to_string(), bytes, available: Some(avail) }),
        _ => Ok(()),
    }
}
