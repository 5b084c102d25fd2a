//! Criterion benches of dense scans: FAST det / σ_min over 1e5 explicit poses (1 thread
//! and all threads) and a reduced (min) H4 det J⁻¹ scan over a 1e6-pose lazy grid.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use parakin::batch::Threads;
use parakin::cable::CableModel;
use parakin::h4::H4Model;
use parakin::scan::cable::CableMetrics;
use parakin::scan::h4::H4Metrics;
use parakin::scan::{scan_full, scan_reduce, AxesGrid, Poses};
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
            [r(-50.0, 50.0), r(-50.0, 50.0), r(-170.0, -130.0), r(-0.3, 0.3), r(-0.3, 0.3), r(-0.3, 0.3)]
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let cable = CableModel::fast_2001();
    let cp = cable_poses();
    let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let det = CableMetrics::from_names(&cable, &names(&["det"])).unwrap_or_else(|e| panic!("{e}"));
    let dsv = CableMetrics::from_names(&cable, &names(&["det", "sigma_min"])).unwrap_or_else(|e| panic!("{e}"));
    let mut g = c.benchmark_group("scan_fast_1e5");
    g.throughput(Throughput::Elements(N as u64));
    g.sample_size(10);
    for (name, t) in [("1thread", Threads::Exactly(1)), ("2threads", Threads::Exactly(2))] {
        g.bench_function(format!("det_{name}"), |b| b.iter(|| black_box(scan_full(&det, Poses::Explicit(&cp), 0, N, t))));
        g.bench_function(format!("det_sigma_min_{name}"), |b| {
            b.iter(|| black_box(scan_full(&dsv, Poses::Explicit(&cp), 0, N, t)))
        });
    }
    g.finish();
    let h4 = H4Model::chapter_example();
    let k = H4Metrics::from_names(&h4, [1.0; 4], &names(&["det_inv"])).unwrap_or_else(|e| panic!("{e}"));
    let ax = |a: f64, b: f64, n: usize| (0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect::<Vec<_>>();
    let grid = AxesGrid::new(vec![0.0, 0.0, -42.0, 0.0], vec![0, 1, 3], vec![ax(-30.0, 30.0, 100), ax(-30.0, 30.0, 100), ax(-1.0, 1.0, 100)])
        .unwrap_or_else(|e| panic!("{e}"));
    let mut g = c.benchmark_group("scan_h4_grid_1e6_min");
    g.throughput(Throughput::Elements(grid.len() as u64));
    g.sample_size(10);
    for (name, t) in [("1thread", Threads::Exactly(1)), ("2threads", Threads::Exactly(2))] {
        g.bench_function(name, |b| b.iter(|| black_box(scan_reduce(&k, Poses::Grid(&grid), 0, grid.len(), t, &[None]))));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
