//! Instruction-count probe of the batched kernels, for `valgrind --tool=callgrind`
//! (counts do not depend on the machine load, unlike timings).
//!
//! ```text
//! cargo build --release --example kernel_probe
//! valgrind --tool=callgrind --toggle-collect='kernel_probe::case_*' \
//!     target/release/examples/kernel_probe <case>
//! ```
//! One case per run (`all` runs every case; `list` prints them). Each `case_*` function
//! is `#[inline(never)]`, so only its work is counted (inputs are made outside). Every
//! case runs serially (1 thread) on a fixed input; divide the count by the row count for
//! instructions per row.
use parakin::batch::Threads;
use parakin::cable::{CableModel, CableParams};
use parakin::h4::H4Model;
use std::hint::black_box;

const T1: Threads = Threads::Exactly(1);

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
}

fn cube8() -> CableModel {
    cube8_with(0.0)
}

fn cube8_with(cable_mass: f64) -> CableModel {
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
        cable_mass: vec![cable_mass; 8],
        ea: None,
        f_min: vec![10.0; 8],
        f_max: vec![1000.0; 8],
        g: 9.80665,
    })
    .expect("valid probe robot")
}

fn fast_poses(n: usize) -> Vec<f64> {
    let mut s = 1u64;
    (0..n)
        .flat_map(|_| {
            let mut r = |a: f64| a * lcg(&mut s);
            [r(50.0), r(50.0), -150.0 + r(20.0), r(0.3), r(0.3), r(0.3)]
        })
        .collect()
}

fn cube_poses(n: usize) -> Vec<f64> {
    let mut s = 3u64;
    (0..n).flat_map(|_| [0.4 * lcg(&mut s), 0.4 * lcg(&mut s), 0.4 * lcg(&mut s), 0.2 * lcg(&mut s), 0.2 * lcg(&mut s), 0.2 * lcg(&mut s)]).collect()
}

fn h4_poses(n: usize) -> Vec<f64> {
    let mut s = 5u64;
    (0..n).flat_map(|_| [10.0 * lcg(&mut s), 10.0 * lcg(&mut s), -42.0 + 5.0 * lcg(&mut s), 0.5 * lcg(&mut s)]).collect()
}

const N: usize = 10_000;

#[inline(never)]
fn case_cable_ik(m: &CableModel, p: &[f64]) {
    black_box(parakin::cable::kinematics::ik_batch(m, p, T1).ok());
}
#[inline(never)]
fn case_cable_lengths(m: &CableModel, p: &[f64]) {
    black_box(parakin::cable::kinematics::lengths_batch(m, p, T1).ok());
}
#[inline(never)]
fn case_cable_ik_jacobian(m: &CableModel, p: &[f64]) {
    black_box(parakin::cable::kinematics::ik_jacobian_batch(m, p, T1).ok());
}
#[inline(never)]
fn case_cable_jacobian(m: &CableModel, p: &[f64]) {
    black_box(parakin::cable::kinematics::jacobian_batch(m, p, T1).ok());
}
#[inline(never)]
fn case_det_j2(m: &CableModel, p: &[f64]) {
    black_box(parakin::cable::lsm::det_j2_batch(m, p, T1).ok());
}
#[inline(never)]
fn case_scan(m: &CableModel, p: &[f64], names: &[&str]) {
    let names: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    let k = parakin::scan::cable::CableMetrics::from_names(m, &names).expect("metric");
    let n = p.len() / 6;
    black_box(parakin::scan::scan_full(&k, parakin::scan::Poses::Explicit(p), 0, n, T1).ok());
}
/// Row-major `(n, M, 6)` Jacobians → per-matrix columns, lane-interleaved in fours.
fn jacobian_lanes<const M: usize>(j: &[f64]) -> Vec<[[[f64; 4]; M]; 6]> {
    j.chunks_exact(4 * 6 * M)
        .map(|b| std::array::from_fn(|c| std::array::from_fn(|i| std::array::from_fn(|l| b[l * 6 * M + 6 * i + c]))))
        .collect()
}
#[inline(never)]
fn case_sigma_x4<const M: usize>(js: &[[[[f64; 4]; M]; 6]]) {
    let avx2 = parakin::small::has_avx2();
    for b in js {
        black_box(parakin::scan::sigma::jacobi_sv_x4(black_box(b), avx2));
    }
}
#[inline(never)]
fn case_sigma_one<const M: usize>(js: &[[[[f64; 4]; M]; 6]]) {
    for b in js {
        for l in 0..4 {
            let mut c: [[f64; M]; 6] = std::array::from_fn(|j| std::array::from_fn(|i| b[j][i][l]));
            black_box(parakin::scan::sigma::jacobi_sv(black_box(&mut c)));
        }
    }
}
#[inline(never)]
fn case_nnls(a: &[f64], b: &[f64], n: usize) {
    black_box(parakin::forces::nnls_batch(a, b, 6, n, None, None, T1).ok());
}
#[inline(never)]
fn case_feasibility(m: &CableModel, p: &[f64]) {
    let k = m.n_cables();
    black_box(
        parakin::forces::feasibility_batch(m, p, None, &vec![0.0; k], &vec![f64::INFINITY; k], Default::default(), T1).ok(),
    );
}
#[inline(never)]
fn case_capacity(m: &CableModel, p: &[f64], wlo: &[f64], whi: &[f64]) {
    black_box(parakin::forces::capacity_margin_batch(m, p, wlo, whi, &[10.0; 8], &[1000.0; 8], &[1.0; 6], T1).ok());
}
/// The sag-aware (catenary) capacity margin of the benchmark's m = 8 cube with 0.1 kg/m
/// cables, on the same poses and box as `capacity_m8`.
#[inline(never)]
fn case_sag_capacity(m: &CableModel, p: &[f64], wlo: &[f64], whi: &[f64]) {
    use parakin::forces::sag::{sag_capacity_margin_batch, Cables, SagOptions};
    black_box(sag_capacity_margin_batch(m, p, wlo, whi, &[10.0; 8], &[1000.0; 8], &[1.0; 6], Cables::Catenary, SagOptions::default(), T1).ok());
}
/// The sag-aware (catenary) capacity margin of FAST as the Python benchmark's "sag
/// capacity margin, FAST" row: 1000 poses about home (±30 m, ±0.03 rad), the box
/// ±(2e3, 2e3, 1e4, 1e4, 1e4, 1e4) about minus the weight, tensions in [1e3, 3e5] N.
#[inline(never)]
fn case_sag_capacity_fast(m: &CableModel, p: &[f64], wlo: &[f64], whi: &[f64]) {
    use parakin::forces::sag::{sag_capacity_margin_batch, Cables, SagOptions};
    black_box(sag_capacity_margin_batch(m, p, wlo, whi, &[1e3; 6], &[3e5; 6], &[1.0; 6], Cables::Catenary, SagOptions::default(), T1).ok());
}
#[inline(never)]
fn case_roots(c: &[f64]) {
    black_box(parakin::roots::roots_batch(c, 17, T1).ok());
}
/// The single-call latency benchmark's polynomial (`numpy.random.default_rng(1)
/// .standard_normal(17)`), 1000 scalar calls.
const LATENCY_POLY: [f64; 17] = [
    0.345584192064786, 0.8216181435011584, 0.33043707618338714, -1.303157231604361, 0.9053558666731177,
    0.4463745723640113, -0.5369532353602852, 0.5811181041963531, 0.36457239618607573, 0.294132496655526,
    0.02842224131579679, 0.5467129866124469, -0.7364540870016669, -0.16290994799305278, -0.48211931267997826,
    0.5988462126346276, 0.03972210748165899,
];
#[inline(never)]
fn case_roots_one() {
    for _ in 0..1000 {
        black_box(parakin::roots::roots(black_box(&LATENCY_POLY)).ok());
    }
}
#[inline(never)]
fn case_h4_fk_one(m: &H4Model, q: &[f64; 4]) {
    for _ in 0..1000 {
        black_box(parakin::h4::fk::forward_kinematics(m, black_box(q)));
    }
}
#[inline(never)]
fn case_h4_ik(m: &H4Model, p: &[f64]) {
    black_box(parakin::h4::kinematics::ik_batch(m, p, &[1.0; 4], T1).ok());
}
#[inline(never)]
fn case_h4_jacobian(m: &H4Model, p: &[f64]) {
    black_box(parakin::h4::kinematics::jacobian_batch(m, p, &[1.0; 4], parakin::h4::kinematics::H4Jac::Inverse, T1).ok());
}
#[inline(never)]
fn case_h4_fk(m: &H4Model, q: &[f64]) {
    black_box(parakin::h4::fk::fk_batch(m, q, T1).ok());
}
#[inline(never)]
fn case_h4_fk_track(m: &H4Model, q: &[f64], p0: &[f64; 4]) {
    black_box(parakin::h4::fk::fk_track(m, q, p0, &Default::default()).ok());
}
#[inline(never)]
fn case_h4_lcaa(m: &H4Model, p: &[f64]) {
    let u = m.u;
    black_box(parakin::h4::lcaa::lcaa_batch(m, &u, p, &[1.0; 4], T1).ok());
}
#[inline(never)]
fn case_statics(m: &CableModel, p: &[f64]) {
    let b = parakin::cable::statics::statics_batch(m, p, &Default::default(), T1).ok();
    if std::env::var_os("PROBE_DIGEST").is_some() {
        let out = b.as_ref().map(|b| {
            let a: Vec<f64> = [&b.v[..], &b.v_base, &b.t_platform, &b.t_base, &b.lengths, &b.sag, &b.residual].concat();
            (a, b.big_h.clone(), b.iterations.clone())
        });
        digest(&format!("statics{}", p.len() / 6), out.as_ref().map(|(a, h, i)| (&a[..], &h[..], &i[..])));
        if let Some(b) = &b {
            let fields: [(&str, &[f64]); 8] = [("H", &b.big_h), ("V", &b.v), ("V_base", &b.v_base), ("T_platform", &b.t_platform),
                ("T_base", &b.t_base), ("lengths", &b.lengths), ("sag", &b.sag), ("residual", &b.residual)];
            for (f, v) in fields {
                field_change(&format!("statics{}.{f}", p.len() / 6), v);
            }
        }
    }
}
#[inline(never)]
fn case_sag_fk_cold(m: &CableModel, l0: &[f64], guess: &[f64; 6], truth: &[f64]) {
    let opt = parakin::cable::fk::FkOptions { model: parakin::cable::fk::FkModel::Catenary, ..Default::default() };
    let b = parakin::cable::fk::fk_batch(m, l0, guess, &opt, T1).ok();
    if let (Some(b), Some(_)) = (&b, std::env::var_os("PROBE_DIGEST")) {
        let n = truth.len() / 6;
        let back = (0..n).filter(|&r| (0..6).all(|k| (b.pose[6 * r + k] - truth[6 * r + k]).abs() <= 1e-6)).count();
        let conv = b.converged.iter().filter(|&&c| c).count();
        println!("sag_fk_cold: {conv} of {n} converged, {back} at the pose the lengths came from");
    }
    digest("sag_fk_cold", b.as_ref().map(|b| (&b.pose[..], &b.big_h[..], &b.iterations[..])));
}
#[inline(never)]
fn case_sag_fk_track(m: &CableModel, l0: &[f64], pose0: &[f64; 6]) {
    let opt = parakin::cable::fk::FkOptions { model: parakin::cable::fk::FkModel::Catenary, ..Default::default() };
    let b = parakin::cable::fk::fk_track_batch(m, l0, l0.len() / m.n_cables(), pose0, &opt, T1).ok();
    digest("sag_fk_track", b.as_ref().map(|b| (&b.pose[..], &b.big_h[..], &b.iterations[..])));
}
/// With `PROBE_DIGEST` set: print a digest of the bits of the poses and tensions, the
/// summed iterations and the mean pose difference to a reference dump (a bitwise check
/// of an optimisation; outside the counted work it is negligible).
#[inline(never)]
fn digest(name: &str, r: Option<(&[f64], &[f64], &[u32])>) {
    if std::env::var_os("PROBE_DIGEST").is_none() {
        return;
    }
    let Some((pose, h, it)) = r else { return println!("{name}: failed") };
    let mut x = 0xcbf29ce484222325u64;
    for v in pose.iter().chain(h) {
        x = (x ^ v.to_bits()).wrapping_mul(0x100000001b3);
    }
    let iters: u64 = it.iter().map(|&k| k as u64).sum();
    println!("{name}: digest {x:016x} iterations {iters}");
    if let Ok(path) = std::env::var("PROBE_DIGEST") {
        if path.is_empty() {
            return;
        }
        let file = format!("{path}.{name}");
        match std::fs::read(&file) {
            Ok(bytes) => {
                let old: Vec<f64> = bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8]))).collect();
                let new: Vec<f64> = pose.iter().chain(h).copied().collect();
                let (mut dp, mut dh) = (0.0f64, 0.0f64);
                for (k, (a, b)) in old.iter().zip(&new).enumerate() {
                    let d = if a.is_nan() && b.is_nan() { 0.0 } else { ((a - b) / a.abs().max(1.0)).abs() };
                    if k < pose.len() { dp = dp.max(d) } else { dh = dh.max(d) }
                }
                println!("{name}: max rel. change pose {dp:.3e}, H {dh:.3e}");
            }
            Err(_) => {
                let bytes: Vec<u8> = pose.iter().chain(h).flat_map(|v| v.to_le_bytes()).collect();
                let _ = std::fs::write(&file, bytes);
            }
        }
    }
}
/// With `PROBE_DIGEST=<file>`: the largest relative change of one output field against
/// `<file>.<name>` (written on the first run), and how many entries changed bits.
fn field_change(name: &str, v: &[f64]) {
    let Some(path) = std::env::var_os("PROBE_DIGEST").and_then(|p| p.into_string().ok()).filter(|p| !p.is_empty()) else { return };
    let file = format!("{path}.{name}");
    match std::fs::read(&file) {
        Ok(bytes) => {
            let old: Vec<f64> = bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8]))).collect();
            let (mut d, mut n) = (0.0f64, 0usize);
            for (a, b) in old.iter().zip(v) {
                if a.to_bits() != b.to_bits() && !(a.is_nan() && b.is_nan()) {
                    n += 1;
                    d = d.max(((a - b) / a.abs().max(f64::MIN_POSITIVE)).abs());
                }
            }
            println!("  {name}: {n} of {} changed, max rel. change {d:.3e}", v.len());
        }
        Err(_) => {
            let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
            let _ = std::fs::write(&file, bytes);
        }
    }
}

#[inline(never)]
fn case_accuracy_bound(m: &CableModel, p: &[f64]) {
    let tol = parakin::accuracy::CableTolerances { dl: vec![1e-3; 6], dp_platform: vec![1e-3; 18], dp_base: vec![1e-3; 18] };
    black_box(parakin::accuracy::cable_bound_batch(m, p, &tol, T1).ok());
}
#[inline(never)]
fn case_single_ik(m: &CableModel, p: &[f64]) {
    // 1000 separate one-pose batched calls: the per-call overhead of the batch path
    for r in 0..1000 {
        black_box(parakin::cable::kinematics::ik_batch(m, &p[6 * r..6 * r + 6], T1).ok());
    }
}

#[inline(never)]
fn case_monte_carlo(m: &CableModel, method: parakin::accuracy::McMethod) {
    let tol = parakin::accuracy::CableTolerances { dl: vec![0.1 / 3.0; 6], dp_platform: vec![0.01 / 3.0; 18], dp_base: vec![0.01 / 3.0; 18] };
    let home = [0.0, 0.0, -150.0, 0.0, 0.0, 0.0];
    black_box(parakin::accuracy::cable_monte_carlo(m, &home, N, &tol, 0, parakin::accuracy::Distribution::Normal, method, false, T1).ok());
}

#[inline(never)]
fn case_mc_summary(samples: &[f64], status: &[u8]) {
    let n = status.len();
    let ck: Vec<usize> = (0..16).map(|j| ((n as f64).powf(j as f64 / 15.0).round() as usize).clamp(1, n)).collect();
    let mut ck2 = ck.clone();
    ck2.dedup();
    black_box(parakin::accuracy::mc_summary(samples, 6, status, &[0, 1, 2], &[50.0, 95.0, 99.0], &ck2).ok());
}

fn main() {
    let case = std::env::args().nth(1).unwrap_or_else(|| "list".into());
    let fast = CableModel::fast_2001();
    let cube = cube8();
    let cube_sag = cube8_with(0.1);
    let h4 = H4Model::chapter_example();
    let fp = fast_poses(N);
    let cp = cube_poses(N);
    let hp = h4_poses(N);
    let mut s = 11u64;
    let a6: Vec<f64> = (0..N * 36).map(|_| lcg(&mut s)).collect();
    let a8: Vec<f64> = (0..N * 48).map(|_| lcg(&mut s)).collect();
    let b6: Vec<f64> = (0..N * 6).map(|_| lcg(&mut s)).collect();
    let coef: Vec<f64> = (0..1000 * 17).map(|_| lcg(&mut s)).collect();
    let wlo: Vec<f64> = (0..1000).flat_map(|_| [-20.0, -20.0, -80.0, -2.0, -2.0, -2.0]).collect();
    let whi: Vec<f64> = wlo.iter().map(|v| -v).collect();
    // H4 actuator vectors from the IK of the probe poses
    let (hq, _) = parakin::h4::kinematics::ik_batch(&h4, &hp[..4000], &[1.0; 4], T1).expect("ik");
    let hq: Vec<f64> = hq.into_iter().map(|v| if v.is_finite() { v } else { 0.0 }).collect();
    // the fk_track trajectory of the Python benchmark (5000 steps)
    let track: Vec<[f64; 4]> = (0..5000)
        .map(|k| {
            let t = 3.0 * k as f64 / 4999.0;
            [6.0 * t.sin(), 3.0 * (2.0 * t).sin(), -42.0 + 5.0 * t.sin(), 1.5 * t.sin()]
        })
        .collect();
    let tq: Vec<f64> = track.iter().flat_map(|p| parakin::h4::kinematics::inverse_kinematics(&h4, p, &[1.0; 4]).q).collect();
    // the FAST trajectory of the Python benchmarks (t in [0, 200] s) and its unstretched
    // catenary lengths: 2000 poses for the sag FK, 200 for the cold statics
    let fast_traj = |n: usize| -> Vec<f64> {
        (0..n)
            .flat_map(|k| {
                let t = 200.0 * k as f64 / (n - 1) as f64;
                let a = 0.00075 * t;
                [0.01 * t, -0.01 * t, -150.0 - 0.005 * t, -a, -a, a]
            })
            .collect()
    };
    let ft = fast_traj(2000);
    let ft200 = fast_traj(200);
    let sag_l0 = parakin::cable::statics::statics_batch(&fast, &ft, &Default::default(), T1).expect("statics").unstretched;
    let home = [0.0, 0.0, -150.0, 0.0, 0.0, 0.0];
    // the scan's Jacobians (FAST and the 8-cable cube), for the σ kernels alone
    let jf = jacobian_lanes::<6>(&parakin::cable::kinematics::jacobian_batch(&fast, &fp, T1).expect("jacobian").0);
    let jc = jacobian_lanes::<8>(&parakin::cable::kinematics::jacobian_batch(&cube, &cp, T1).expect("jacobian").0);
    let all = [
        "sigma_x4", "sigma_one", "sigma_x4_m8", "sigma_one_m8",
        "cable_ik", "cable_lengths", "cable_ik_jacobian", "cable_jacobian", "cable_ik_jacobian_m8", "det_j2", "scan_det",
        "scan_det_sigma_min", "scan_sigma_min_m8", "nnls_6x6", "nnls_6x8", "feasibility", "capacity_m8", "sag_capacity_m8", "sag_capacity_fast", "roots16",
        "roots_one", "h4_fk_one",
        "h4_ik", "h4_jacobian", "h4_fk", "h4_fk_track", "h4_lcaa", "statics", "accuracy_bound", "single_ik", "mc_fk",
        "mc_linear", "mc_summary", "sag_fk_cold", "sag_fk_track", "statics_traj",
    ];
    // the single-call latency benchmark's q: h4.ik([5, -5, -30, π/6])
    let h4_q1 = parakin::h4::kinematics::inverse_kinematics(&h4, &[5.0, -5.0, -30.0, std::f64::consts::PI / 6.0], &[1.0; 4]).q;
    let run = |c: &str| match c {
        "cable_ik" => case_cable_ik(&fast, &fp),
        "cable_lengths" => case_cable_lengths(&fast, &fp),
        "cable_ik_jacobian" => case_cable_ik_jacobian(&fast, &fp),
        "cable_jacobian" => case_cable_jacobian(&fast, &fp),
        "cable_ik_jacobian_m8" => case_cable_ik_jacobian(&cube, &cp),
        "det_j2" => case_det_j2(&fast, &fp),
        "scan_det" => case_scan(&fast, &fp, &["det"]),
        "scan_det_sigma_min" => case_scan(&fast, &fp, &["det", "sigma_min"]),
        "sigma_x4" => case_sigma_x4(&jf),
        "sigma_one" => case_sigma_one(&jf),
        "sigma_x4_m8" => case_sigma_x4(&jc),
        "sigma_one_m8" => case_sigma_one(&jc),
        "scan_sigma_min_m8" => case_scan(&cube, &cp, &["sigma_min"]),
        "nnls_6x6" => case_nnls(&a6, &b6, 6),
        "nnls_6x8" => case_nnls(&a8, &b6, 8),
        "feasibility" => case_feasibility(&fast, &fp[..6000]),
        "capacity_m8" => case_capacity(&cube, &cp[..6000], &wlo, &whi),
        "sag_capacity_m8" => case_sag_capacity(&cube_sag, &cp[..6000], &wlo, &whi),
        "sag_capacity_m8_stats" => {
            use parakin::forces::sag::{sag_capacity_margin_batch, Cables, SagOptions};
            if let Ok(b) = sag_capacity_margin_batch(&cube_sag, &cp[..6000], &wlo, &whi, &[10.0; 8], &[1000.0; 8], &[1.0; 6], Cables::Catenary, SagOptions::default(), T1) {
                let mut hist = std::collections::BTreeMap::new();
                for (k, &it) in b.iterations.iter().enumerate() {
                    *hist.entry((b.status[k], it)).or_insert(0usize) += 1;
                }
                println!("(status, iterations): count {hist:?}");
                let fin: Vec<f64> = b.margin.iter().copied().filter(|v| v.is_finite()).collect();
                println!("finite margins {} sum {:.17e}", fin.len(), fin.iter().sum::<f64>());
            }
        }
        "sag_capacity_fast" => {
            let mut s = 13u64;
            let pf: Vec<f64> = (0..1000)
                .flat_map(|_| {
                    let mut r = |a: f64| a * lcg(&mut s);
                    [r(30.0), r(30.0), -150.0 + r(30.0), r(0.03), r(0.03), r(0.03)]
                })
                .collect();
            let mg = fast.mass * fast.g;
            let flo: Vec<f64> = (0..1000).flat_map(|_| [-2e3, -2e3, -mg - 1e4, -1e4, -1e4, -1e4]).collect();
            let fhi: Vec<f64> = (0..1000).flat_map(|_| [2e3, 2e3, -mg + 1e4, 1e4, 1e4, 1e4]).collect();
            case_sag_capacity_fast(&fast, &pf, &flo, &fhi)
        }
        "mc_fk" => case_monte_carlo(&fast, parakin::accuracy::McMethod::Fk),
        "mc_linear" => case_monte_carlo(&fast, parakin::accuracy::McMethod::Linear),
        "mc_summary" => case_mc_summary(&a6[..6 * N], &vec![0u8; N]),
        "roots16" => case_roots(&coef),
        "roots_one" => case_roots_one(),
        "h4_fk_one" => case_h4_fk_one(&h4, &h4_q1),
        "h4_ik" => case_h4_ik(&h4, &hp),
        "h4_jacobian" => case_h4_jacobian(&h4, &hp),
        "h4_fk" => case_h4_fk(&h4, &hq),
        "h4_fk_track" => case_h4_fk_track(&h4, &tq, &track[0]),
        "h4_lcaa" => case_h4_lcaa(&h4, &hp),
        "statics" => case_statics(&fast, &fp[..6000]),
        "statics_traj" => case_statics(&fast, &ft200),
        "sag_fk_cold" => case_sag_fk_cold(&fast, &sag_l0, &home, &ft),
        "sag_fk_track" => case_sag_fk_track(&fast, &sag_l0, &ft[..6].try_into().expect("6")),
        "accuracy_bound" => case_accuracy_bound(&fast, &fp),
        "single_ik" => case_single_ik(&fast, &fp),
        other => eprintln!("unknown case {other:?}; cases: {all:?}"),
    };
    match case.as_str() {
        "list" => println!("{}", all.join("\n")),
        "all" => all.iter().for_each(|c| run(c)),
        c => run(c),
    }
}
