use super::*;
use crate::row_outputs;
use std::time::Duration;

row_outputs! {
    /// Test result with one column of each element type.
    pub struct Probe / ProbeOwned (w: usize) {
        /// (N, w) f64
        a: f64 = [w],
        /// (N,) u8
        b: u8 = [],
        /// (N, 2) bool
        c as "flag": bool = [2],
        /// (N,) u32
        d: u32 = [],
    }
}

fn probe_kernel(_: &mut (), (i, x): (usize, &[f64; 2]), mut o: Probe<'_>) -> Status {
    let g = i as f64;
    for (k, v) in o.a.iter_mut().enumerate() {
        *v = (g + k as f64).sin() * x[0] + x[1];
    }
    o.b[0] = (i % 251) as u8;
    o.c[0] = i % 3 == 0;
    o.c[1] = i % 5 == 0;
    o.d[0] = (i as u32).wrapping_mul(2_654_435_761);
    if i % 7 == 0 {
        Status::Singular
    } else {
        Status::Ok
    }
}

fn run_probe(n: usize, threads: Threads) -> ProbeOwned {
    let xs: Vec<f64> = (0..2 * n).map(|k| 0.5 + k as f64 * 1e-3).collect();
    let input = (Index(n), Fixed::<2>::new("x", &xs).unwrap());
    let mut own = ProbeOwned::alloc(n, 3).unwrap();
    let (view, st) = own.view();
    let done = run(&Exec::new(threads), &input, view, st, || (), probe_kernel).unwrap();
    assert_eq!(done, Done { rows: n, evaluated: n, interrupted: false });
    own
}

#[test]
fn typed_outputs_serial_and_parallel_identical_and_correct() {
    let n = 1000;
    let s = run_probe(n, Threads::Exactly(1));
    assert_eq!(s, run_probe(n, Threads::All));
    assert_eq!(s, run_probe(n, Threads::Exactly(2)));
    assert_eq!(s, run_probe(n, Threads::Exactly(1000)));
    // values from the definition, not from the driver
    let i = 778usize;
    let x0 = 0.5 + (2 * i) as f64 * 1e-3;
    let x1 = 0.5 + (2 * i + 1) as f64 * 1e-3;
    assert_eq!(s.a[3 * i + 2], ((i + 2) as f64).sin() * x0 + x1);
    assert_eq!(s.b[i], (778 % 251) as u8);
    assert_eq!(&s.c[2 * i..2 * i + 2], &[false, false]);
    assert_eq!(&s.c[2 * 15..2 * 15 + 2], &[true, true]);
    assert_eq!(s.d[i], 778u32.wrapping_mul(2_654_435_761));
    assert_eq!(s.status[i], Status::Ok.code());
    assert_eq!(s.status[700], Status::Singular.code());
}

#[test]
fn layout_is_the_one_field_list() {
    let f = Probe::layout(3);
    let names: Vec<_> = f.iter().map(|f| f.name).collect();
    assert_eq!(names, ["a", "b", "flag", "d"]);
    assert_eq!(f[0].shape, vec![3]);
    assert_eq!(f[2].dtype, Dtype::Bool);
    assert_eq!(layout_bytes(&f, 10), 10 * (24 + 1 + 2 + 4) + 10);
}

#[test]
fn empty_batch_and_mismatched_sizes() {
    assert_eq!(run_probe(0, Threads::All).status.len(), 0);
    let mut own = ProbeOwned::alloc(4, 3).unwrap();
    let (view, st) = own.view();
    let xs = [0.0; 6]; // 3 rows for 4 outputs
    let input = (Index(4), Fixed::<2>::new("x", &xs).unwrap());
    assert!(run(&Exec::serial(), &input, view, st, || (), probe_kernel).is_err());
    assert!(Fixed::<6>::new("poses", &[0.0; 7]).is_err());
    let mut a = vec![0.0; 3];
    let mut st = vec![0u8; 2];
    let r = run_rows(2, Threads::All, vec![Out { data: &mut a, width: 2 }], &mut st, || (), |_, _| {});
    assert!(r.is_err());
    assert!(rows_of("poses", &[1.0; 7], 6).is_err());
}

#[test]
fn reset_runs_at_every_chunk_start() {
    row_outputs! {
        struct Cnt / CntOwned () { k: u32 = [] }
    }
    let n = 3 * CHUNK + 17;
    let go = |t| {
        let mut o = CntOwned::alloc(n).unwrap();
        let (v, st) = o.view();
        run_reset(&Exec::new(t), &Index(n), v, st, || 0u32, |c| *c = 0, |c, _, mut out: Cnt<'_>| {
            out.k[0] = *c;
            *c += 1;
            Status::Ok
        })
        .unwrap();
        o.k
    };
    let s = go(Threads::Exactly(1));
    assert_eq!(s, go(Threads::Exactly(2)));
    for (i, &k) in s.iter().enumerate() {
        assert_eq!(k as usize, i % CHUNK);
    }
}

#[test]
fn legacy_chunk_interface_serial_equals_parallel() {
    let n = 1000;
    let go = |t| {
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
    let s = go(Threads::Exactly(1));
    assert_eq!(s, go(Threads::All));
    assert_eq!(s, go(Threads::Exactly(2)));
    assert!(s.1.iter().all(|&x| x == 0));
    assert_eq!(s.0[2 * 999 + 1], 999f64.sqrt());
}

/// A kernel slow enough (≈ 64 ms per chunk) for the cancellation poll to fire.
fn slow_run(threads: Threads) -> (ProbeOwned, Done) {
    let n = 8 * CHUNK;
    let xs = vec![1.0; 2 * n];
    let input = (Index(n), Fixed::<2>::new("x", &xs).unwrap());
    let mut own = ProbeOwned::alloc(n, 3).unwrap();
    let (view, st) = own.view();
    let calls = AtomicUsize::new(0);
    let cancel = || {
        calls.fetch_add(1, Ordering::Relaxed);
        true
    };
    let exec = Exec::new(threads).with_cancel(&cancel);
    let done = run(&exec, &input, view, st, || (), |s, r, o| {
        std::thread::sleep(Duration::from_micros(250));
        probe_kernel(s, r, o)
    })
    .unwrap();
    assert!(calls.load(Ordering::Relaxed) >= 1);
    (own, done)
}

fn check_interrupted(own: &ProbeOwned, done: Done) {
    assert!(done.interrupted);
    assert!(done.evaluated >= CHUNK && done.evaluated < done.rows, "{done:?}");
    assert_eq!(done.evaluated % CHUNK, 0);
    let finished = own.status.iter().filter(|&&s| s != NOT_EVALUATED).count();
    assert_eq!(finished, done.evaluated);
    for (i, &s) in own.status.iter().enumerate() {
        if s == NOT_EVALUATED {
            assert!(own.a[3 * i..3 * i + 3].iter().all(|v| v.is_nan()));
            assert_eq!(own.d[i], 0);
        } else {
            // finished rows keep their values
            assert_eq!(own.a[3 * i], (i as f64).sin() + 1.0);
            assert_eq!(s, if i % 7 == 0 { 2 } else { 0 });
        }
    }
}

#[test]
fn cancellation_keeps_finished_rows_serial() {
    let (own, done) = slow_run(Threads::Exactly(1));
    check_interrupted(&own, done);
    // serial: the prefix is finished
    assert!(own.status[..done.evaluated].iter().all(|&s| s != NOT_EVALUATED));
}

#[test]
fn cancellation_keeps_finished_rows_parallel() {
    if rayon::current_num_threads() < 2 {
        return;
    }
    let (own, done) = slow_run(Threads::Exactly(2));
    check_interrupted(&own, done);
}

#[test]
fn fold_is_ordered_bounded_and_thread_independent() {
    let n = 100_003;
    let go = |t| {
        let mut acc: Vec<(usize, f64)> = Vec::new();
        let d = fold(&Exec::new(t), n, 1000, || (), |_, r| (r.start, r.map(|i| (i as f64).sqrt()).sum::<f64>()), |a| acc.push(a));
        (acc, d)
    };
    let (s, d) = go(Threads::Exactly(1));
    assert_eq!(d, Done { rows: n, evaluated: n, interrupted: false });
    assert_eq!(s.len(), 101);
    assert!(s.windows(2).all(|w| w[0].0 + 1000 == w[1].0));
    let (p, _) = go(Threads::Exactly(2));
    let bits = |v: &[(usize, f64)]| v.iter().map(|(i, x)| (*i, x.to_bits())).collect::<Vec<_>>();
    assert_eq!(bits(&s), bits(&p));
    assert_eq!(bits(&s), bits(&go(Threads::All).0));
    // cancelled fold: merged blocks are exactly a prefix
    let cancel = || true;
    let mut seen = Vec::new();
    let d = fold(&Exec::new(Threads::Exactly(2)).with_cancel(&cancel), 40, 1, || (), |_, r| {
        std::thread::sleep(Duration::from_millis(20));
        r.start
    }, |i| seen.push(i));
    if rayon::current_num_threads() >= 2 {
        assert!(d.interrupted);
    }
    assert_eq!(seen, (0..seen.len()).collect::<Vec<_>>());
    assert_eq!(seen.len(), d.evaluated);
}

#[test]
fn thread_counts_are_validated_in_one_place() {
    assert_eq!(Threads::checked(0).unwrap(), Threads::All);
    assert_eq!(Threads::checked(1).unwrap(), Threads::Exactly(1));
    let max = max_threads() as i128;
    assert_eq!(Threads::checked(max).unwrap(), Threads::Exactly(max as usize));
    for bad in [-1, max + 1, 1 << 40, i128::MAX] {
        let e = Threads::checked(bad).unwrap_err().to_string();
        assert!(e.contains("threads"), "{e}");
    }
    // an absurd count never spawns more workers than the pool has
    assert!(Threads::Exactly(1 << 40).workers(1 << 20) <= rayon::current_num_threads());
}

#[test]
fn memory_is_checked_before_allocating() {
    let e = ProbeOwned::alloc(usize::MAX / 4, 3).unwrap_err();
    assert!(matches!(e, Error::Memory { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(msg.contains("EiB") || msg.contains("PiB"), "{msg}");
    assert!(check_memory("x", 1 << 20).is_ok());
    assert!(matches!(check_memory("x", u128::MAX), Err(Error::Memory { .. })));
}
