//! Criterion benches: catenary platform statics (m = 6, FAST preset) per pose, over the
//! FAST trajectory (1000 poses), serial and all threads, cold and warm-started, Newton and
//! the paper's fixed point, and the elastic model.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use parakin::batch::Threads;
use parakin::cable::statics::{statics_batch, CableKind, Method, StaticsOptions};
use parakin::cable::CableModel;
use std::hint::black_box;

const N: usize = 1000;

fn trajectory() -> Vec<f64> {
    (0..N)
        .flat_map(|k| {
            let t = 200.0 * k as f64 / (N - 1) as f64;
            let w = 0.00075;
            [0.01 * t, -0.01 * t, -150.0 - 0.005 * t, -w * t, -w * t, w * t]
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let model = CableModel::fast_2001();
    let mut elastic = CableModel::fast_2001();
    elastic.ea = Some(vec![1e8; 6]);
    let poses = trajectory();
    let mut g = c.benchmark_group("catenary_statics_1e3");
    g.throughput(Throughput::Elements(N as u64));
    g.sample_size(10);
    let cases: [(&str, &CableModel, StaticsOptions, Threads); 6] = [
        ("newton_serial", &model, StaticsOptions::default(), Threads::Exactly(1)),
        ("newton_all_threads", &model, StaticsOptions::default(), Threads::All),
        ("newton_warm_serial", &model, StaticsOptions { warm_start: true, ..Default::default() }, Threads::Exactly(1)),
        ("paper_serial", &model, StaticsOptions { method: Method::Paper, ..Default::default() }, Threads::Exactly(1)),
        ("elastic_newton_serial", &elastic, StaticsOptions { kind: CableKind::Elastic, ..Default::default() }, Threads::Exactly(1)),
        ("straight_serial", &model, StaticsOptions { kind: CableKind::Straight, ..Default::default() }, Threads::Exactly(1)),
    ];
    for (name, m, opt, t) in cases {
        g.bench_function(name, |b| b.iter(|| statics_batch(m, black_box(&poses), &opt, t)));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
