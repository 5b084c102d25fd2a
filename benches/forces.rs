//! Criterion benches: batched NNLS (6×6, 6×8), FAST force feasibility and the capacity
//! margin of an 8-cable robot (serial and all threads).
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use parakin::batch::Threads;
use parakin::cable::{CableModel, CableParams};
use parakin::forces;
use std::hint::black_box;

const N: usize = 10_000;

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
}

fn cube8() -> CableModel {
    let mut base = Vec::new();
    let mut platform = Vec::new();
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0f64, 1.0] {
                base.push([2.0 * sx, 2.0 * sy, 2.0 * sz]);
                platform.push(if sz > 0.0 { [-0.15 * sx, 0.1 * sy, 0.05 * sz] } else { [0.15 * sx, -0.1 * sy, 0.05 * sz] });
            }
        }
    }
    CableModel::new(CableParams {
        base,
        platform,
        mass: 5.0,
        com: [0.0; 3],
        cable_mass: vec![0.0; 8],
        ea: None,
        f_min: vec![10.0; 8],
        f_max: vec![1000.0; 8],
        g: 9.80665,
    })
    .expect("valid bench robot")
}

fn bench(c: &mut Criterion) {
    let mut s = 7u64;
    let mut g = c.benchmark_group("forces_1e4");
    g.sample_size(10);
    g.throughput(Throughput::Elements(N as u64));
    for n in [6usize, 8] {
        let a: Vec<f64> = (0..N * 6 * n).map(|_| lcg(&mut s)).collect();
        let b: Vec<f64> = (0..N * 6).map(|_| lcg(&mut s)).collect();
        for (name, t) in [("serial", Threads::Exactly(1)), ("all", Threads::All)] {
            g.bench_function(format!("nnls_6x{n}_{name}"), |bn| {
                bn.iter(|| forces::nnls_batch(black_box(&a), black_box(&b), 6, n, None, None, t))
            });
        }
    }
    let fast = CableModel::fast_2001();
    let fp: Vec<f64> = (0..N)
        .flat_map(|k| {
            let t = 200.0 * k as f64 / N as f64;
            let a = 0.00075 * t;
            [0.01 * t, -0.01 * t, -150.0 - 0.005 * t, -a, -a, a]
        })
        .collect();
    let cube = cube8();
    let cp: Vec<f64> = (0..N).flat_map(|_| [0.4 * lcg(&mut s), 0.4 * lcg(&mut s), 0.4 * lcg(&mut s), 0.2 * lcg(&mut s), 0.2 * lcg(&mut s), 0.2 * lcg(&mut s)]).collect();
    let wlo: Vec<f64> = (0..N).flat_map(|_| [-20.0, -20.0, -80.0, -2.0, -2.0, -2.0]).collect();
    let whi: Vec<f64> = wlo.iter().map(|v| -v).collect();
    for (name, t) in [("serial", Threads::Exactly(1)), ("all", Threads::All)] {
        g.bench_function(format!("fast_feasibility_{name}"), |bn| {
            bn.iter(|| forces::feasibility_batch(&fast, black_box(&fp), None, &[0.0; 6], &[f64::INFINITY; 6], forces::FeasibilityOptions::default(), t))
        });
        g.bench_function(format!("capacity_margin_m8_{name}"), |bn| {
            bn.iter(|| forces::capacity_margin_batch(&cube, black_box(&cp), &wlo, &whi, &[10.0; 8], &[1000.0; 8], &[1.0; 6], t))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
