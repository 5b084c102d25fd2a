//! Criterion benches: the PID tracking loop — FAST on Eq. (8) for 200 s at 100 Hz with the
//! illustrative winch and laser (the case), an H4 move, and a 48-channel winch-loop
//! tuning grid.
use criterion::{criterion_group, criterion_main, Criterion};
use parakin::cable::CableModel;
use parakin::control::{simulate_cable, simulate_h4, winch_loop, CableTracking, Gains, H4Tracking, LoopSettings, NoSag, Noise, WinchKind, WinchModel, FK_MAX_ITER};
use parakin::h4::H4Model;
use std::hint::black_box;

fn fast_eq8(n: usize, dt: f64) -> (Vec<f64>, Vec<f64>) {
    // poses of CONVENTIONS.md; twists [ṗ, ω] by central differences of the rotation are not
    // needed for timing: the linear velocity and a constant ω suffice
    let mut p = Vec::with_capacity(6 * n);
    let mut tw = Vec::with_capacity(6 * n);
    for k in 0..n {
        let t = k as f64 * dt;
        let a = 0.00075 * t;
        p.extend_from_slice(&[0.01 * t, -0.01 * t, -150.0 - 0.005 * t, -a, -a, a]);
        tw.extend_from_slice(&[0.01, -0.01, -0.005, 0.0, 0.0, 0.00075]);
    }
    (p, tw)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("tracking");
    g.sample_size(10);
    let fast = CableModel::fast_2001();
    let n = 20_001;
    let (poses, twists) = fast_eq8(n, 0.01);
    let (kp, ki, kd) = ([2.05; 6], [4.15; 6], [0.68; 6]);
    let winch = WinchModel { kind: WinchKind::Velocity, tau: 0.2, gain: 1.0, rate_limit: 0.5, accel_limit: 0.5, u_limit: f64::INFINITY };
    let settings = LoopSettings { dt: 0.01, gains: Gains { kp: &kp, ki: &ki, kd: &kd }, winch, delay: 10, rate_filter: 0.2, feedforward: false, match_delay: false };
    let inp = CableTracking {
        nominal: &fast,
        truth: &fast,
        poses: &poses,
        twists: &twists,
        initial_pose: [0.0, 0.0, -150.0, 0.0, 0.0, 0.0],
        settings,
        noise: Noise::Seeded { seed: 0, sigma_position: 0.002, sigma_angle: 1e-4 },
        fk_max_iter: FK_MAX_ITER,
    };
    g.bench_function("fast_200s_100hz", |bn| bn.iter(|| simulate_cable(black_box(&inp), &mut NoSag)));

    let h4 = H4Model::chapter_example();
    let m = 2000;
    let hp: Vec<f64> = (0..m).flat_map(|k| {
        let s = (k as f64 / m as f64).min(1.0);
        [5.0 * s, -5.0 * s, -42.0 + 12.0 * s, 0.5 * s]
    }).collect();
    let ht: Vec<f64> = (0..m).flat_map(|_| [2.5, -2.5, 6.0, 0.25]).collect();
    let (hkp, hki, hkd) = ([20.0; 4], [5.0; 4], [0.1; 4]);
    let hw = WinchModel { kind: WinchKind::Velocity, tau: 0.02, ..winch };
    let hs = LoopSettings { dt: 0.001, gains: Gains { kp: &hkp, ki: &hki, kd: &hkd }, winch: hw, delay: 2, rate_filter: 0.0, feedforward: false, match_delay: false };
    let hin = H4Tracking {
        nominal: &h4,
        truth: &h4,
        poses: &hp,
        twists: &ht,
        branch: [1.0; 4],
        initial_pose: [0.0, 0.0, -42.0, 0.0],
        settings: hs,
        noise: Noise::Seeded { seed: 1, sigma_position: 0.01, sigma_angle: 1e-4 },
        fk_max_iter: FK_MAX_ITER,
    };
    g.bench_function("h4_2000_steps", |bn| bn.iter(|| simulate_h4(black_box(&hin))));

    // tuning grid: 48 gain triples as channels, 10 s at 20 Hz
    let steps = 201;
    let ch = 48;
    let refs: Vec<f64> = (0..steps).flat_map(|k| std::iter::repeat(if k >= 20 { 0.01 } else { 0.0 }).take(ch)).collect();
    let rates = vec![0.0; steps * ch];
    let gkp: Vec<f64> = (0..ch).map(|i| 0.5 + 0.05 * i as f64).collect();
    let gki: Vec<f64> = (0..ch).map(|i| 0.1 * (i % 4) as f64).collect();
    let gkd: Vec<f64> = (0..ch).map(|i| 0.05 * (i % 3) as f64).collect();
    let gs = LoopSettings { dt: 0.05, gains: Gains { kp: &gkp, ki: &gki, kd: &gkd }, winch, delay: 2, rate_filter: 0.0, feedforward: false, match_delay: false };
    let l0 = vec![0.0; ch];
    g.bench_function("winch_grid_48x201", |bn| {
        bn.iter(|| winch_loop(steps, ch, black_box(&refs), &rates, &l0, &gs, Noise::Seeded { seed: 0, sigma_position: 0.0, sigma_angle: 0.0 }))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
