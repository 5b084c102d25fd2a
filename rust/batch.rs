//! Batched execution over rows of a pose array.
//!
//! Rows are split into fixed-size chunks ([`CHUNK`] rows); each chunk is processed by the
//! same kernel code with its own scratch, so the result of a row never depends on the
//! number of threads: serial and parallel runs are bitwise identical.

use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// Rows per work item.
pub const CHUNK: usize = 256;

/// How many threads a batched call may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Threads {
    /// rayon's global pool (all cores, or `RAYON_NUM_THREADS`).
    All,
    /// Exactly this many threads (1 = serial, on the calling thread, no rayon).
    Exactly(usize),
}

impl Threads {
    /// 0 → [`Threads::All`], n → [`Threads::Exactly`].
    pub fn from_count(n: usize) -> Self {
        if n == 0 {
            Threads::All
        } else {
            Threads::Exactly(n)
        }
    }
}

fn pool(n: usize) -> Option<Arc<rayon::ThreadPool>> {
    static POOLS: OnceLock<Mutex<HashMap<usize, Arc<rayon::ThreadPool>>>> = OnceLock::new();
    let pools = POOLS.get_or_init(|| Mutex::new(HashMap::new()));
    let mut guard = pools.lock().ok()?;
    if let Some(p) = guard.get(&n) {
        return Some(p.clone());
    }
    let p = Arc::new(rayon::ThreadPoolBuilder::new().num_threads(n).build().ok()?);
    guard.insert(n, p.clone());
    Some(p)
}

/// One output buffer of a batched call: `data.len() == n_rows * width`.
pub struct Out<'a> {
    pub data: &'a mut [f64],
    pub width: usize,
}

/// A chunk of work handed to a kernel: rows `start .. start + len` of the batch, and the
/// matching pieces of each output buffer (piece `k` has `len * width_k` values) and of the
/// status array.
pub struct Chunk<'a> {
    pub start: usize,
    pub len: usize,
    pub outs: Vec<&'a mut [f64]>,
    pub status: &'a mut [u8],
}

/// Run `kernel` over all rows of a batch of `n` rows, filling `outs` and `status`.
///
/// `init` makes the per-thread scratch. Buffers whose length does not match `n * width`
/// are a programming error of the caller; they are reported as `Err` rather than a panic.
pub fn run_rows<S, I, K>(
    n: usize,
    threads: Threads,
    outs: Vec<Out<'_>>,
    status: &mut [u8],
    init: I,
    kernel: K,
) -> crate::Result<()>
where
    I: Fn() -> S + Sync + Send,
    K: Fn(&mut S, &mut Chunk<'_>) + Sync + Send,
{
    if status.len() != n {
        return Err(crate::Error::Invalid(format!(
            "internal: status buffer has {} entries for {} rows",
            status.len(),
            n
        )));
    }
    for (k, o) in outs.iter().enumerate() {
        if o.data.len() != n * o.width {
            return Err(crate::Error::Invalid(format!(
                "internal: output {} has {} values for {} rows of width {}",
                k,
                o.data.len(),
                n,
                o.width
            )));
        }
    }
    if n == 0 {
        return Ok(());
    }
    let n_chunks = n.div_ceil(CHUNK);
    // Split every buffer into per-chunk pieces, then regroup them by chunk.
    let mut per_buf: Vec<std::vec::IntoIter<&mut [f64]>> = outs
        .into_iter()
        .map(|o| {
            let w = o.width.max(1);
            let step = CHUNK * w;
            if o.width == 0 {
                // zero-width output: give every chunk an empty slice
                let v: Vec<&mut [f64]> = (0..n_chunks).map(|_| Default::default()).collect();
                v.into_iter()
            } else {
                o.data.chunks_mut(step).collect::<Vec<_>>().into_iter()
            }
        })
        .collect();
    let mut chunks: Vec<Chunk<'_>> = Vec::with_capacity(n_chunks);
    for (ci, st) in status.chunks_mut(CHUNK).enumerate() {
        let pieces: Vec<&mut [f64]> = per_buf.iter_mut().filter_map(|it| it.next()).collect();
        chunks.push(Chunk { start: ci * CHUNK, len: st.len(), outs: pieces, status: st });
    }
    match threads {
        Threads::Exactly(1) => {
            let mut s = init();
            for c in chunks.iter_mut() {
                kernel(&mut s, c);
            }
        }
        Threads::Exactly(k) => match pool(k) {
            Some(p) => p.install(|| {
                chunks.par_iter_mut().for_each_init(&init, |s, c| kernel(s, c));
            }),
            None => {
                let mut s = init();
                for c in chunks.iter_mut() {
                    kernel(&mut s, c);
                }
            }
        },
        Threads::All => {
            chunks.par_iter_mut().for_each_init(&init, |s, c| kernel(s, c));
        }
    }
    Ok(())
}

/// Check a row-major `(n, k)` batch: length multiple of `k`. Returns `n`.
pub fn rows_of(name: &str, data: &[f64], k: usize) -> crate::Result<usize> {
    if k == 0 || data.len() % k != 0 {
        return Err(crate::Error::shape(name, format!("(N, {k})"), &[data.len()]));
    }
    Ok(data.len() / k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serial_and_parallel_fill_identically() {
        let n = 1000;
        let run = |t| {
            let mut a = vec![0.0; n * 2];
            let mut st = vec![9u8; n];
            run_rows(n, t, vec![Out { data: &mut a, width: 2 }], &mut st, || (), |_, c| {
                for r in 0..c.len {
                    let g = (c.start + r) as f64;
                    c.outs[0][2 * r] = g.sin();
                    c.outs[0][2 * r + 1] = g.sqrt();
                    c.status[r] = 0;
                }
            })
            .unwrap();
            (a, st)
        };
        let s = run(Threads::Exactly(1));
        assert_eq!(s, run(Threads::All));
        assert_eq!(s, run(Threads::Exactly(2)));
        assert!(s.1.iter().all(|&x| x == 0));
        assert_eq!(s.0[2 * 999 + 1], 999f64.sqrt());
    }

    #[test]
    fn mismatched_buffers_are_errors_not_panics() {
        let mut a = vec![0.0; 3];
        let mut st = vec![0u8; 2];
        let r = run_rows(2, Threads::All, vec![Out { data: &mut a, width: 2 }], &mut st, || (), |_, _| {});
        assert!(r.is_err());
        assert!(rows_of("poses", &[1.0; 7], 6).is_err());
    }
}
