//! Criterion benches: H4 architecture conditions and physical-limit checks (closed-form
//! segment distances, parallelogram crossings) over 1e4 poses, serial and all threads.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use parakin::batch::Threads;
use parakin::h4::H4Model;
use parakin::h4_architecture::{self as arch, H4Limits};
use std::hint::black_box;

const N: usize = 10_000;

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64) / ((1u64 << 53) as f64)
}

fn poses() -> Vec<f64> {
    let mut s = 3u64;
    (0..N)
        .flat_map(|_| {
            let mut r = |a: f64, b: f64| a + (b - a) * lcg(&mut s);
            [r(-30.0, 30.0), r(-30.0, 30.0), r(-80.0, -10.0), r(-1.2, 1.2)]
        })
        .collect()
}

fn limits(m: &H4Model) -> H4Limits {
    H4Limits::home_centred(m, &[0.0, 0.0, -42.0, 0.0]).expect("valid limits")
}

fn bench(c: &mut Criterion) {
    let m = H4Model::chapter_example();
    let lim = limits(&m);
    let p = poses();
    let mut g = c.benchmark_group("h4_architecture_1e4");
    g.throughput(Throughput::Elements(N as u64));
    g.sample_size(20);
    for (name, t) in [("serial", Threads::Exactly(1)), ("all_threads", Threads::All)] {
        g.bench_function(format!("check_limits_{name}"), |b| {
            b.iter(|| arch::check_limits_batch(&m, &lim, black_box(&p), None, &[1.0; 4], t).expect("ok"))
        });
        g.bench_function(format!("conditions_{name}"), |b| {
            b.iter(|| arch::conditions_batch(&m, black_box(&p), None, &[1.0; 4], t).expect("ok"))
        });
        g.bench_function(format!("workspace_flags_{name}"), |b| {
            b.iter(|| arch::workspace_flags_batch(&m, &lim, black_box(&p), &[1.0; 4], Some(1e-6), t).expect("ok"))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
