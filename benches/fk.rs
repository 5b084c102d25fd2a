//! Criterion benches: polynomial roots (degree 16), H4 forward kinematics (all modes) and
//! FK tracking per step.
use criterion::{criterion_group, criterion_main, Criterion};
use parakin::h4::fk::{fk_track, forward_kinematics, TrackOptions};
use parakin::h4::kinematics::inverse_kinematics;
use parakin::h4::H4Model;
use parakin::roots::roots;
use std::hint::black_box;

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64) / ((1u64 << 53) as f64)
}

fn bench(c: &mut Criterion) {
    let mut s = 3u64;
    let polys: Vec<Vec<f64>> = (0..256).map(|_| (0..17).map(|_| lcg(&mut s) - 0.5).collect()).collect();
    let m = H4Model::chapter_example();
    let qs: Vec<[f64; 4]> = (0..256)
        .filter_map(|_| {
            let p = [20.0 * lcg(&mut s) - 10.0, 20.0 * lcg(&mut s) - 10.0, -60.0 + 40.0 * lcg(&mut s), 4.0 * lcg(&mut s) - 2.0];
            let ik = inverse_kinematics(&m, &p, &[1.0; 4]);
            (ik.status == parakin::Status::Ok).then_some(ik.q)
        })
        .collect();
    let n_steps = 1000;
    let mut traj = Vec::with_capacity(4 * n_steps);
    for k in 0..n_steps {
        let t = k as f64 * 0.003;
        let p = [6.0 * t.sin(), 3.0 * (2.0 * t).sin(), -42.0 + 5.0 * t.sin(), 1.5 * t.sin()];
        traj.extend(inverse_kinematics(&m, &p, &[1.0; 4]).q);
    }
    let mut g = c.benchmark_group("fk");
    g.bench_function("roots_deg16_x256", |b| b.iter(|| for p in &polys { black_box(roots(black_box(p)).ok()); }));
    g.bench_function("h4_fk_all_modes_x256", |b| b.iter(|| for q in &qs { black_box(forward_kinematics(&m, black_box(q))); }));
    g.bench_function("h4_fk_track_1000_steps", |b| {
        b.iter(|| black_box(fk_track(&m, black_box(&traj), &[0.0, 0.0, -42.0, 0.0], &TrackOptions::default()).ok()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
