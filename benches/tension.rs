//! Criterion benches: tension distribution of an 8-cable robot (cube of the derivation
//! note), every method, 1e4 poses, serial and all threads.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use parakin::batch::Threads;
use parakin::cable::{CableModel, CableParams};
use parakin::forces::tension::{tension_batch_poses, TdMethod, TdOptions};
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
    let mut s = 11u64;
    let cube = cube8();
    let poses: Vec<f64> = (0..N).flat_map(|_| [0.4 * lcg(&mut s), 0.4 * lcg(&mut s), 0.4 * lcg(&mut s), 0.2 * lcg(&mut s), 0.2 * lcg(&mut s), 0.2 * lcg(&mut s)]).collect();
    let wr: Vec<f64> = (0..N).flat_map(|_| [400.0 * lcg(&mut s), 400.0 * lcg(&mut s), 400.0 * lcg(&mut s), 40.0 * lcg(&mut s), 40.0 * lcg(&mut s), 40.0 * lcg(&mut s)]).collect();
    let (lo, hi) = ([10.0; 8], [1000.0; 8]);
    let mut g = c.benchmark_group("tension_m8_1e4");
    g.sample_size(10);
    g.throughput(Throughput::Elements(N as u64));
    for method in [TdMethod::Auto, TdMethod::ClosedForm, TdMethod::Improved, TdMethod::Qp, TdMethod::LpSum, TdMethod::LpMax] {
        let opt = TdOptions { method, ..Default::default() };
        g.bench_function(format!("{}_serial", method.name()), |bn| {
            bn.iter(|| tension_batch_poses(&cube, black_box(&poses), Some(&wr), &lo, &hi, opt, Threads::Exactly(1)))
        });
    }
    g.bench_function("auto_all", |bn| {
        bn.iter(|| tension_batch_poses(&cube, black_box(&poses), Some(&wr), &lo, &hi, TdOptions::default(), Threads::All))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
