//! Criterion benches of the accuracy kernels: Su's worst-case bound over 1e5 poses and
//! Monte Carlo (linear and exact FK) at the FAST home pose and the H4 chapter pose.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use parakin::accuracy::{self, CableTolerances, Distribution, H4Tolerances, McMethod};
use parakin::batch::Threads;
use parakin::cable::CableModel;
use parakin::h4::H4Model;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let cable = CableModel::fast_2001();
    let n = 100_000usize;
    let poses: Vec<f64> = (0..n)
        .flat_map(|k| {
            let t = 200.0 * k as f64 / n as f64;
            let a = 0.00075 * t;
            [0.01 * t, -0.01 * t, -150.0 - 0.005 * t, -a, -a, a]
        })
        .collect();
    let tol = CableTolerances { dl: vec![0.1; 6], dp_platform: vec![0.01; 18], dp_base: vec![0.01; 18] };
    let sig = CableTolerances { dl: vec![0.1 / 3.0; 6], dp_platform: vec![0.01 / 3.0; 18], dp_base: vec![0.01 / 3.0; 18] };
    let home = [0.0, 0.0, -150.0, 0.0, 0.0, 0.0];
    let h4 = H4Model::chapter_example();
    let hs = H4Tolerances { dq: [0.01 / 3.0; 4], dm: [0.01 / 3.0; 4], dp: [0.01 / 3.0; 12] };
    let hpose = [5.0, -5.0, -30.0, std::f64::consts::FRAC_PI_6];
    let mut g = c.benchmark_group("accuracy");
    g.sample_size(10);
    for (name, t) in [("1thread", Threads::Exactly(1)), ("all", Threads::All)] {
        g.throughput(Throughput::Elements(n as u64));
        g.bench_function(format!("cable_bound_1e5_{name}"), |b| {
            b.iter(|| black_box(accuracy::cable_bound_batch(&cable, &poses, &tol, t)))
        });
        g.throughput(Throughput::Elements(10_000));
        g.bench_function(format!("cable_mc_fk_1e4_{name}"), |b| {
            b.iter(|| black_box(accuracy::cable_monte_carlo(&cable, &home, 10_000, &sig, 1, Distribution::Normal, McMethod::Fk, false, t)))
        });
        g.bench_function(format!("cable_mc_linear_1e4_{name}"), |b| {
            b.iter(|| black_box(accuracy::cable_monte_carlo(&cable, &home, 10_000, &sig, 1, Distribution::Normal, McMethod::Linear, false, t)))
        });
        g.bench_function(format!("h4_mc_fk_1e4_{name}"), |b| {
            b.iter(|| black_box(accuracy::h4_monte_carlo(&h4, &hpose, &[1.0; 4], 10_000, &hs, 1, Distribution::Normal, McMethod::Fk, false, t)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
