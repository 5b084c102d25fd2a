//! Criterion benches: cable IK + Jacobian and H4 IK over 1e5 poses (serial and all threads).
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use parakin::batch::Threads;
use parakin::cable::{kinematics as ck, CableModel};
use parakin::h4::{kinematics as hk, H4Model};
use std::hint::black_box;

const N: usize = 100_000;

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64) / ((1u64 << 53) as f64)
}

fn cable_poses() -> Vec<f64> {
    let mut s = 1u64;
    (0..N)
        .flat_map(|_| {
            let mut r = |a: f64, b: f64| a + (b - a) * lcg(&mut s);
            [r(-50.0, 50.0), r(-50.0, 50.0), r(-200.0, -100.0), r(-0.3, 0.3), r(-0.3, 0.3), r(-0.3, 0.3)]
        })
        .collect()
}

fn h4_poses() -> Vec<f64> {
    let mut s = 2u64;
    (0..N)
        .flat_map(|_| {
            let mut r = |a: f64, b: f64| a + (b - a) * lcg(&mut s);
            [r(-10.0, 10.0), r(-10.0, 10.0), r(-60.0, -20.0), r(-1.0, 1.0)]
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let cable = CableModel::fast_2001();
    let cp = cable_poses();
    let h4 = H4Model::chapter_example();
    let hp = h4_poses();
    let mut g = c.benchmark_group("kinematics_1e5");
    g.throughput(Throughput::Elements(N as u64));
    g.sample_size(20);
    for (name, t) in [("1thread", Threads::Exactly(1)), ("all", Threads::All)] {
        g.bench_function(format!("cable_ik_{name}"), |b| b.iter(|| black_box(ck::ik_batch(&cable, &cp, t))));
        g.bench_function(format!("cable_jacobian_{name}"), |b| {
            b.iter(|| black_box(ck::jacobian_batch(&cable, &cp, t)))
        });
        g.bench_function(format!("h4_ik_{name}"), |b| b.iter(|| black_box(hk::ik_batch(&h4, &hp, &[1.0; 4], t))));
        g.bench_function(format!("h4_inverse_jacobian_{name}"), |b| {
            b.iter(|| black_box(hk::jacobian_batch(&h4, &hp, &[1.0; 4], hk::H4Jac::Inverse, t)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
