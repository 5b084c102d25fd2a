use super::cable::{CableCol, CableMetrics};
use super::h4::H4Metrics;
use super::*;
use crate::cable::kinematics::{inverse_kinematics, jacobian_into, CableData};
use crate::cable::CableModel;
use crate::h4::kinematics as hk;
use crate::h4::H4Model;
use nalgebra::{DMatrix, Matrix6};

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

#[test]
fn grid_is_c_ordered_product_over_chosen_coordinates() {
    let g = AxesGrid::new(vec![1.0, 2.0, 3.0, 4.0], vec![3, 0], vec![vec![10.0, 20.0], vec![-1.0, -2.0, -3.0]]).unwrap();
    assert_eq!(g.len(), 6);
    let mut p = [0.0; 4];
    g.pose_into(0, &mut p);
    assert_eq!(p, [-1.0, 2.0, 3.0, 10.0]);
    g.pose_into(1, &mut p); // last axis fastest
    assert_eq!(p, [-2.0, 2.0, 3.0, 10.0]);
    g.pose_into(5, &mut p);
    assert_eq!(p, [-3.0, 2.0, 3.0, 20.0]);
    assert!(AxesGrid::new(vec![0.0; 4], vec![4], vec![vec![1.0]]).is_err());
    assert!(AxesGrid::new(vec![0.0; 4], vec![1, 1], vec![vec![1.0], vec![2.0]]).is_err());
    assert!(AxesGrid::new(vec![0.0; 4], vec![1], vec![]).is_err());
}

#[test]
fn fast_home_det_and_fichter_singularity() {
    // docs/derivations/singularity.md §3: det J at home = 34.625 m³; Fichter (1986):
    // the semi-regular 6-6 platform turned by 90° about the vertical is singular.
    let model = CableModel::fast_2001();
    let k = CableMetrics::from_names(&model, &names(&["det", "det_j2", "reachable", "min_length"])).unwrap();
    let poses = [0.0, 0.0, -150.0, 0.0, 0.0, 0.0, 0.0, 0.0, -150.0, std::f64::consts::FRAC_PI_2, 0.0, 0.0];
    let (v, st) = scan_full(&k, Poses::Explicit(&poses), 0, 2, Threads::Exactly(1)).unwrap();
    assert_eq!(st, vec![0, 0]);
    assert!((v[0] - 34.625).abs() < 5e-3, "{}", v[0]);
    let horiz2 = 250f64.powi(2) + 9.0 - 2.0 * 250.0 * 3.0 * 40f64.to_radians().cos();
    let l = (horiz2 + 150f64.powi(2)).sqrt();
    assert!((v[1] / (l.powi(6) * v[0]) - 1.0).abs() < 1e-12);
    assert_eq!(v[2], 1.0);
    assert!((v[3] - l).abs() < 1e-9);
    assert!(v[4].abs() < 1e-9 * v[0], "{}", v[4]);
}

#[test]
fn singular_values_match_an_independent_eigensolver() {
    let model = CableModel::fast_2001();
    let k = CableMetrics::from_names(&model, &names(&["sigma_min", "sigma_max", "cond"])).unwrap();
    let mut data = CableData::new(&model);
    let mut jac = vec![0.0; 36];
    let mut s = k.scratch();
    let mut out = [0.0; 3];
    for (i, pose) in [[3.0, -4.0, -140.0, 0.2, -0.1, 0.05], [40.0, 10.0, -170.0, -0.3, 0.3, 0.1]].iter().enumerate() {
        assert_eq!(k.eval(&mut s, pose, &mut out), Status::Ok);
        inverse_kinematics(&model, &mut data, pose);
        jacobian_into(&data, &mut jac);
        let j = Matrix6::from_row_slice(&jac);
        let ev = (j.transpose() * j).symmetric_eigen().eigenvalues;
        let lo = ev.iter().copied().fold(f64::INFINITY, f64::min).sqrt();
        let hi = ev.iter().copied().fold(0.0, f64::max).sqrt();
        assert!((out[0] - lo).abs() < 1e-10 * hi, "{i}");
        assert!((out[1] - hi).abs() < 1e-12 * hi);
        assert!((out[2] - hi / lo).abs() < 1e-8 * hi / lo);
    }
}

#[test]
fn det_needs_six_cables_and_bad_rows_are_flagged() {
    let m6 = CableModel::fast_2001();
    let mut p = crate::cable::CableParams {
        base: m6.base.iter().map(|v| [v.x, v.y, v.z]).chain([[0.0, 300.0, 10.0]]).collect(),
        platform: m6.platform.iter().map(|v| [v.x, v.y, v.z]).chain([[0.0, 1.0, 1.0]]).collect(),
        mass: 1.0,
        com: [0.0; 3],
        cable_mass: vec![0.0; 7],
        ea: None,
        f_min: vec![0.0; 7],
        f_max: vec![f64::INFINITY; 7],
        g: 9.81,
    };
    let m7 = CableModel::new(p.clone()).unwrap();
    assert!(CableMetrics::new(&m7, vec![CableCol::Det]).is_err());
    let k7 = CableMetrics::new(&m7, vec![CableCol::SigmaMin, CableCol::Reachable]).unwrap();
    let poses = [0.0, 0.0, -150.0, 0.0, 0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0];
    let (v, st) = scan_full(&k7, Poses::Explicit(&poses), 0, 2, Threads::All).unwrap();
    assert_eq!(st, vec![0, Status::InvalidInput.code()]);
    assert!(v[0] > 0.0 && v[1] == 1.0 && v[2].is_nan() && v[3] == 0.0);
    // σ_min of the 7 × 6 J against the dynamic SVD of the same matrix via JᵀJ
    let mut data = CableData::new(&m7);
    inverse_kinematics(&m7, &mut data, &[0.0, 0.0, -150.0, 0.0, 0.0, 0.0]);
    let mut jac = vec![0.0; 42];
    jacobian_into(&data, &mut jac);
    let j = DMatrix::from_row_slice(7, 6, &jac);
    let ev = (j.transpose() * &j).symmetric_eigen().eigenvalues;
    assert!((v[0] - ev.min().sqrt()).abs() < 1e-10);
    assert!(CableCol::parse("nope").is_err());
    p.base.pop();
    assert!(scan_full(&k7, Poses::Explicit(&poses[..11]), 0, 1, Threads::All).is_err());
    assert!(scan_full(&k7, Poses::Explicit(&poses), 1, 3, Threads::All).is_err());
}

fn h4_grid() -> AxesGrid {
    let xs: Vec<f64> = (0..37).map(|i| -30.0 + i as f64 * 1.7).collect();
    let ys: Vec<f64> = (0..29).map(|i| -25.0 + i as f64 * 1.9).collect();
    let th: Vec<f64> = (0..7).map(|i| -1.2 + i as f64 * 0.4).collect();
    AxesGrid::new(vec![0.0, 0.0, -42.0, 0.0], vec![0, 1, 3], vec![xs, ys, th]).unwrap()
}

#[test]
fn h4_metrics_match_the_kinematics_module() {
    let m = H4Model::chapter_example();
    let k = H4Metrics::from_names(&m, [1.0; 4], &names(&["det_inv", "det_jx", "reachable", "cond"])).unwrap();
    let g = h4_grid();
    let (v, st) = scan_full(&k, Poses::Grid(&g), 0, g.len(), Threads::Exactly(2)).unwrap();
    let mut pose = [0.0; 4];
    let (mut n_ok, mut n_bad) = (0, 0);
    for i in 0..g.len() {
        g.pose_into(i, &mut pose);
        let ik = hk::inverse_kinematics(&m, &pose, &[1.0; 4]);
        if ik.status != Status::Ok {
            assert_eq!(st[i], ik.status.code());
            assert_eq!(v[4 * i + 2], 0.0);
            assert!(v[4 * i].is_nan());
            n_bad += 1;
            continue;
        }
        let (ji, s) = hk::inverse_jacobian(&m, &pose, &ik.q);
        assert_eq!(s.code(), st[i]);
        let d = ji.determinant();
        assert!((v[4 * i] - d).abs() <= 1e-9 * d.abs().max(1e-12), "{i}: {} vs {}", v[4 * i], d);
        assert!((v[4 * i + 3] - ji.svd(false, false).singular_values.max() / ji.svd(false, false).singular_values.min()).abs() < 1e-6 * v[4 * i + 3]);
        n_ok += 1;
    }
    assert!(n_ok > 100 && n_bad > 100, "{n_ok} {n_bad}");
    // origin: J⁻¹ = [[-1,-1,1,6],[-1,1,1,-6],[0,1,1,6],[1,0,1,0]] (chapter §3.4 with the
    // definition's 4th-column sign); its determinant is 48 (numpy.linalg.det).
    let (v, _) = scan_full(&k, Poses::Explicit(&[0.0, 0.0, -42.0, 0.0]), 0, 1, Threads::Exactly(1)).unwrap();
    assert!((v[0] - 48.0).abs() < 1e-9, "{}", v[0]);
    assert!(H4Metrics::new(&m, [1.0, 0.5, 1.0, 1.0], vec![]).is_err());
}

#[test]
fn threads_and_range_splits_are_bitwise_identical() {
    let m = H4Model::chapter_example();
    let k = H4Metrics::from_names(&m, [1.0; 4], &names(&["det_inv", "sigma_min", "reachable"])).unwrap();
    let g = h4_grid();
    let n = g.len();
    let bins = vec![Some(vec![-100.0, 0.0, 10.0, 50.0, 1000.0]), None, Some(vec![0.0, 0.5, 1.0])];
    let full1 = scan_full(&k, Poses::Grid(&g), 0, n, Threads::Exactly(1)).unwrap();
    let full2 = scan_full(&k, Poses::Grid(&g), 0, n, Threads::Exactly(2)).unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&full1.0), bits(&full2.0));
    assert_eq!(full1.1, full2.1);
    let r1 = scan_reduce(&k, Poses::Grid(&g), 0, n, Threads::Exactly(1), &bins).unwrap();
    let r2 = scan_reduce(&k, Poses::Grid(&g), 0, n, Threads::All, &bins).unwrap();
    assert_eq!(r1, r2);
    // the reduction against a naive pass over the full output
    for c in 0..3 {
        let col: Vec<(usize, f64)> = (0..n).map(|i| (i, full1.0[3 * i + c])).filter(|(_, v)| !v.is_nan()).collect();
        let (imin, vmin) = col.iter().copied().fold((usize::MAX, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        let (imax, vmax) = col.iter().copied().fold((usize::MAX, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
        let acc = &r1.cols[c];
        assert_eq!((acc.min, acc.argmin as usize, acc.max, acc.argmax as usize), (vmin, imin, vmax, imax));
        assert_eq!(acc.count as usize, col.len());
        let mean = col.iter().map(|p| p.1).sum::<f64>() / col.len() as f64;
        assert!((acc.mean() - mean).abs() < 1e-12 * mean.abs().max(1.0));
        if let Some(e) = &bins[c] {
            for b in 0..e.len() - 1 {
                let last = b == e.len() - 2;
                let cnt = col.iter().filter(|p| p.1 >= e[b] && (p.1 < e[b + 1] || (last && p.1 == e[b + 1]))).count();
                assert_eq!(acc.hist[b] as usize, cnt, "col {c} bin {b}");
            }
        }
    }
    let mut counts = [0u64; 8];
    for s in &full1.1 {
        counts[*s as usize] += 1;
    }
    assert_eq!(r1.status_counts, counts);
    // split into calls at SUBCHUNK multiples, merged in order → identical
    let cut = SUBCHUNK * 2;
    let mut a = scan_reduce(&k, Poses::Grid(&g), 0, cut, Threads::All, &bins).unwrap();
    a.merge(&scan_reduce(&k, Poses::Grid(&g), cut, n, Threads::All, &bins).unwrap());
    assert_eq!(a, r1);
    assert!(scan_reduce(&k, Poses::Grid(&g), 0, n, Threads::All, &[None]).is_err());
    assert!(scan_reduce(&k, Poses::Grid(&g), 0, n, Threads::All, &[Some(vec![1.0, 0.0]), None, None]).is_err());
}

#[test]
fn jacobi_singular_values_agree_with_nalgebra_and_stay_accurate_near_singularity() {
    let model = CableModel::fast_2001();
    let mut data = CableData::new(&model);
    let mut jac = vec![0.0; 36];
    for pose in [[3.0, -4.0, -140.0, 0.2, -0.1, 0.05], [0.0, 0.0, -150.0, std::f64::consts::FRAC_PI_2, 0.0, 0.0]] {
        inverse_kinematics(&model, &mut data, &pose);
        jacobian_into(&data, &mut jac);
        let mut a = super::cable::jacobi_singular_values6(&jac).unwrap().to_vec();
        let mut b = Matrix6::from_row_slice(&jac).singular_values().as_slice().to_vec();
        a.sort_by(|x, y| x.total_cmp(y));
        b.sort_by(|x, y| x.total_cmp(y));
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-12 * b[5], "{x} {y}");
        }
    }
    assert!(super::cable::jacobi_singular_values6(&[f64::NAN; 36]).is_none());
    assert!(super::cable::jacobi_singular_values6(&[1.0; 35]).is_none());
}

#[test]
fn preconditioned_jacobi_matches_nalgebra_on_random_graded_and_tall_matrices() {
    use nalgebra::DMatrix;
    let mut s = 21u64;
    let mut r = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((s >> 11) as f64) / ((1u64 << 53) as f64) - 0.5
    };
    fn check<const M: usize>(a: &[[f64; 6]; M]) {
        let cols: [[f64; M]; 6] = std::array::from_fn(|j| std::array::from_fn(|i| a[i][j]));
        let mut got = super::cable::jacobi_singular_values(&mut cols.clone()).unwrap().to_vec();
        let flat: Vec<f64> = a.iter().flatten().copied().collect();
        let mut want = DMatrix::from_row_slice(M, 6, &flat).singular_values().as_slice().to_vec();
        got.sort_by(|x, y| x.total_cmp(y));
        want.sort_by(|x, y| x.total_cmp(y));
        for (x, y) in got.iter().zip(&want) {
            assert!((x - y).abs() <= 1e-13 * want[5], "{got:?} vs {want:?}");
        }
    }
    for t in 0..300 {
        let mut a6: [[f64; 6]; 6] = std::array::from_fn(|_| std::array::from_fn(|_| r()));
        if t % 3 == 1 {
            // graded columns
            for row in a6.iter_mut() {
                for (j, v) in row.iter_mut().enumerate() {
                    *v *= 10f64.powi(-(2 * j as i32));
                }
            }
        }
        if t % 3 == 2 {
            // nearly rank deficient: last column ≈ combination of the first two
            for row in a6.iter_mut() {
                row[5] = row[0] - 2.0 * row[1] + 1e-9 * row[5];
            }
        }
        check(&a6);
        let a8: [[f64; 6]; 8] = std::array::from_fn(|_| std::array::from_fn(|_| r()));
        check(&a8);
    }
    // a zero column: one zero singular value
    let mut z: [[f64; 6]; 6] = std::array::from_fn(|_| std::array::from_fn(|_| r()));
    for row in z.iter_mut() {
        row[3] = 0.0;
    }
    check(&z);
}

#[test]
fn avx2_build_of_the_cable_kernel_is_bitwise_the_portable_one() {
    // the AVX2 build runs the same IEEE operations (no FMA contraction): every column,
    // status and NaN must carry the same bits as the portable build, for 6 and 8 cables
    let all = names(&["det", "sigma_min", "sigma_max", "cond", "det_j2", "reachable", "min_length", "max_length"]);
    let fast = CableModel::fast_2001();
    let mut s = 23u64;
    let mut r = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((s >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut poses: Vec<f64> = (0..2000).flat_map(|_| [50.0 * r(), 50.0 * r(), -150.0 + 20.0 * r(), r(), r(), r()]).collect();
    poses.extend([f64::NAN, 0.0, -150.0, 0.0, 0.0, 0.0]);
    let z = fast.base[0] - fast.platform[0];
    poses.extend([z.x, z.y, z.z, 0.0, 0.0, 0.0]); // a zero-length cable
    poses.extend([0.0, 0.0, -150.0, std::f64::consts::FRAC_PI_2, 0.0, 0.0]); // Fichter singular
    poses.extend((0..200).flat_map(|i| [0.01 * i as f64, 0.0, 0.0, 0.001 * i as f64, 0.0, 0.0])); // for the cube
    let cube = crate::cable::fixed::tests::cube(8);
    for (model, names) in [(&fast, all.clone()), (&cube, names(&["sigma_min", "sigma_max", "cond", "min_length"]))] {
        let mut k = CableMetrics::from_names(model, &names).unwrap();
        let w = names.len();
        let n = poses.len() / 6;
        let mut run = |avx2: bool| {
            k.avx2 = avx2;
            let mut vals = vec![0.0; n * w];
            let mut st = vec![0u8; n];
            let mut scratch = k.scratch();
            for i in 0..n {
                st[i] = k.eval(&mut scratch, &poses[6 * i..6 * i + 6], &mut vals[w * i..w * (i + 1)]).code();
            }
            (vals.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), st)
        };
        let portable = run(false);
        assert_eq!(run(crate::small::has_avx2()), portable);
    }
}

#[test]
fn four_lane_det_scan_is_bitwise_the_portable_kernel_pose_by_pose() {
    // scan_full and scan_reduce evaluate blocks (on AVX2: IK + J, det and singular values
    // of four poses per register, 6 and 8 cables); every value and status must carry the
    // bits of the portable kernel run pose by pose, with bad poses inside quads and every
    // tail length
    let fast = CableModel::fast_2001();
    let mut s = 29u64;
    let mut r = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((s >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut poses: Vec<f64> = (0..600).flat_map(|_| [50.0 * r(), 50.0 * r(), -150.0 + 20.0 * r(), r(), r(), r()]).collect();
    let z = fast.base[0] - fast.platform[0];
    let bad = [
        [f64::NAN, 0.0, -150.0, 0.0, 0.0, 0.0],
        [z.x, z.y, z.z, 0.0, 0.0, 0.0],
        [0.0, 0.0, -150.0, std::f64::consts::FRAC_PI_2, 0.0, 0.0],
        [0.0, 0.0, -150.0, 3e6, -0.0, 0.0],
        [1e300, 0.0, 1e300, 0.0, 0.0, 0.0],
        [1e100, 1e100, 1e100, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 5e-324, 0.0],
    ];
    for (i, b) in bad.iter().enumerate() {
        poses[6 * (37 * i + 5)..6 * (37 * i + 6)].copy_from_slice(b);
    }
    // the cube: the same poses scaled to its size, bad ones kept
    let cube = crate::cable::fixed::tests::cube(8);
    let small: Vec<f64> = poses.chunks(6).flat_map(|p| if p.iter().all(|v| v.abs() < 1e3) { [p[0] / 200.0, p[1] / 200.0, (p[2] + 150.0) / 200.0, p[3], p[4], p[5]] } else { [p[0], p[1], p[2], p[3], p[4], p[5]] }).collect();
    let sets: [(&CableModel, &[&str], &Vec<f64>); 7] = [
        (&fast, &["det"][..], &poses),
        (&fast, &["det", "det_j2", "reachable", "min_length", "max_length"], &poses),
        (&fast, &["reachable", "max_length"], &poses),
        // singular values of four poses per register (`sigma::jacobi_sv_rows4`)
        (&fast, &["det", "sigma_min", "sigma_max", "cond"], &poses),
        (&fast, &["sigma_min"], &poses),
        (&cube, &["sigma_min", "sigma_max", "cond", "min_length"], &small),
        (&cube, &["cond"], &poses),
    ];
    for (model, cols, poses) in sets {
        let mut k = CableMetrics::from_names(model, &names(cols)).unwrap();
        let w = cols.len();
        let n = poses.len() / 6;
        k.avx2 = false;
        let mut want = vec![0.0; n * w];
        let mut want_st = vec![0u8; n];
        let mut scratch = k.scratch();
        for i in 0..n {
            want_st[i] = k.eval(&mut scratch, &poses[6 * i..6 * i + 6], &mut want[w * i..w * (i + 1)]).code();
        }
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for avx2 in [false, crate::small::has_avx2()] {
            k.avx2 = avx2;
            for (start, stop) in [(0, n), (1, n - 2), (3, 10), (593, 600), (5, 6)] {
                let (v, st) = scan_full(&k, Poses::Explicit(&poses), start, stop, Threads::Exactly(2)).unwrap();
                assert_eq!(bits(&v), bits(&want[start * w..stop * w]), "{cols:?} {start}..{stop}");
                assert_eq!(&st[..], &want_st[start..stop]);
            }
            let red = scan_reduce(&k, Poses::Explicit(&poses), 1, n, Threads::Exactly(1), &vec![None; w]).unwrap();
            for c in 0..w {
                let col: Vec<f64> = (1..n).map(|i| want[i * w + c]).filter(|v| !v.is_nan()).collect();
                let lo = col.iter().copied().fold(f64::INFINITY, f64::min);
                assert_eq!(red.cols[c].min.to_bits(), lo.to_bits());
            }
        }
    }
}

#[test]
fn four_lane_det_scan_of_a_grid_is_bitwise_the_portable_kernel_pose_by_pose() {
    // grid poses take the lanes through pose-by-pose loading (explicit poses load four
    // rows at once): the same bits and statuses as the portable kernel, every tail
    let fast = CableModel::fast_2001();
    let grid = AxesGrid::new(
        vec![0.0, 0.0, -150.0, 0.0, 0.0, 0.0],
        vec![0, 3, 5],
        vec![vec![-40.0, -0.0, 3.0, 25.0, f64::NAN, 1e300, 7.5], vec![0.0, 0.3, std::f64::consts::FRAC_PI_2, -1.0, 3e6], vec![0.1, -0.2, 0.0]],
    )
    .unwrap();
    let n = 7 * 5 * 3;
    for cols in [&["det"][..], &["det", "det_j2", "reachable"]] {
        let mut k = CableMetrics::from_names(&fast, &names(cols)).unwrap();
        let w = cols.len();
        k.avx2 = false;
        let (mut want, mut want_st) = (vec![0.0; n * w], vec![0u8; n]);
        let mut scratch = k.scratch();
        let mut p = [0.0; 6];
        for i in 0..n {
            grid.pose_into(i, &mut p);
            want_st[i] = k.eval(&mut scratch, &p, &mut want[w * i..w * (i + 1)]).code();
        }
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for avx2 in [false, crate::small::has_avx2()] {
            k.avx2 = avx2;
            for (start, stop) in [(0, n), (1, n - 2), (3, 10), (6, 7)] {
                let (v, st) = scan_full(&k, Poses::Grid(&grid), start, stop, Threads::Exactly(2)).unwrap();
                assert_eq!(bits(&v), bits(&want[start * w..stop * w]), "{cols:?} {start}..{stop}");
                assert_eq!(&st[..], &want_st[start..stop]);
            }
        }
    }
}
