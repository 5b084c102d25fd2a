//! Criterion benches of the singularity kernels over 1e4 poses (serial and 2 threads):
//! H4 LCAA (Eqs. 58-60), H4 singularity measures, cable det J2 (Su Eq. 39).
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use parakin::batch::Threads;
use parakin::cable::{lsm, CableModel};
use parakin::h4::{lcaa, lines, H4Model};
use std::hint::black_box;

const N: usize = 10_000;

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64) / ((1u64 << 53) as f64)
}

fn poses(k: usize, lo: &[f64], hi: &[f64], seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..N).flat_map(|_| (0..k).map(|j| lo[j] + (hi[j] - lo[j]) * lcg(&mut s)).collect::<Vec<_>>()).collect()
}

fn bench(c: &mut Criterion) {
    let h4 = H4Model::chapter_example();
    let u = lines::u_chapter();
    let hp = poses(4, &[-15.0, -15.0, -60.0, -3.1], &[15.0, 15.0, 0.0, 3.1], 3);
    let cable = CableModel::fast_2001();
    let cp = poses(6, &[-50.0, -50.0, -170.0, -0.3, -0.3, -0.3], &[50.0, 50.0, -130.0, 0.3, 0.3, 0.3], 4);
    let mut g = c.benchmark_group("singularity_1e4");
    g.throughput(Throughput::Elements(N as u64));
    g.sample_size(20);
    for (name, t) in [("1thread", Threads::Exactly(1)), ("2threads", Threads::Exactly(2))] {
        g.bench_function(format!("h4_lcaa_{name}"), |b| b.iter(|| black_box(lcaa::lcaa_batch(&h4, &u, &hp, &[1.0; 4], t))));
        g.bench_function(format!("h4_singularities_{name}"), |b| {
            b.iter(|| black_box(lines::singularities_batch(&h4, &u, &hp, &[1.0; 4], 1e-8, 1e-8, true, t)))
        });
        g.bench_function(format!("cable_det_j2_{name}"), |b| b.iter(|| black_box(lsm::det_j2_batch(&cable, &cp, t))));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
