use super::*;
use crate::cable::fk::{cable_wrench, fk_sag, fk_straight, wrench_at, FkModel, FkOptions};
use crate::cable::kinematics::lengths_into;
use crate::cable::statics::statics;

fn fast_ea(ea: f64) -> CableModel {
    let mut m = CableModel::fast_2001();
    m.ea = Some(vec![ea; 6]);
    m
}

fn fast_mass(rho: f64) -> CableModel {
    let mut m = CableModel::fast_2001();
    m.cable_mass = vec![rho; 6];
    m
}

fn eq_lengths(model: &CableModel, kind: SensModel, pose: &[f64; 6]) -> Vec<f64> {
    let opt = StaticsOptions { kind: statics_kind(kind), ..Default::default() };
    statics(model, pose, &opt).unwrap().unstretched
}

fn residual(model: &CableModel, kind: SensModel, pose: &[f64; 6], l0: &[f64]) -> Vector6<f64> {
    let p = Vector3::new(pose[0], pose[1], pose[2]);
    let rot = rotation_zyx(pose[3], pose[4], pose[5]);
    let cw = wrench_at(model, kind.wrench_kind(), l0, &p, &rot).unwrap();
    let fg = Vector3::new(0.0, 0.0, -model.mass * model.g);
    let mg = (rot * model.com).cross(&fg);
    cw.w + Vector6::new(fg.x, fg.y, fg.z, mg.x, mg.y, mg.z)
}

const POSE: [f64; 6] = [3.0, -2.0, -148.0, 0.05, -0.03, 0.04];

#[test]
fn dwrench_dl0_matches_central_differences() {
    for (model, kind) in [
        (CableModel::fast_2001(), SensModel::Catenary),
        (fast_ea(2e8), SensModel::Elastic),
        (fast_ea(2e8), SensModel::Bars),
    ] {
        let l0 = eq_lengths(&model, kind, &POSE);
        let s = sensitivity(&model, kind, &POSE, &l0).unwrap();
        for i in 0..6 {
            let h = 1e-6 * l0[i];
            let mut lp = l0.clone();
            let mut lm = l0.clone();
            lp[i] += h;
            lm[i] -= h;
            let fd = (residual(&model, kind, &POSE, &lp) - residual(&model, kind, &POSE, &lm)) / (2.0 * h);
            let sc = fd.amax();
            for k in 0..6 {
                assert!((s.b[(k, i)] - fd[k]).abs() <= 1e-5 * sc, "{kind:?} cable {i} row {k}: {} vs {}", s.b[(k, i)], fd[k]);
            }
        }
    }
}

#[test]
fn stiffness_twist_agrees_with_the_cable_wrench_stiffness() {
    // com = 0 on FAST: A·blockdiag(I, E) is the (cables only) Euler-angle stiffness
    for (model, kind) in [(CableModel::fast_2001(), SensModel::Catenary), (fast_ea(2e8), SensModel::Elastic), (fast_ea(2e8), SensModel::Bars)] {
        let l0 = eq_lengths(&model, kind, &POSE);
        let s = sensitivity(&model, kind, &POSE, &l0).unwrap();
        let (_, k) = cable_wrench(&model, kind.wrench_kind(), &POSE, &l0).unwrap();
        let e = euler_rate_matrix(POSE[3], POSE[4]);
        let mut t = Matrix6::identity();
        t.fixed_view_mut::<3, 3>(3, 3).copy_from(&e);
        let ka = s.a * t;
        assert!((ka - k).amax() <= 1e-9 * k.amax(), "{kind:?}");
        // at an equilibrium A is symmetric (the moment of the net wrench vanishes)
        assert!((s.a - s.a.transpose()).amax() <= 1e-6 * s.a.amax(), "{kind:?}");
        assert!(s.residual <= 1e-6 * model.mass * model.g);
    }
}

#[test]
fn load_term_matches_central_differences_off_centre() {
    // a centre of mass off p: A includes −∂(R c × F_g)/∂φ; check A against central
    // differences of the residual along exp([δφ]×) R
    let mut model = CableModel::fast_2001();
    model.com = Vector3::new(0.3, -0.2, -0.5);
    let l0 = eq_lengths(&model, SensModel::Catenary, &POSE);
    let s = sensitivity(&model, SensModel::Catenary, &POSE, &l0).unwrap();
    let p = Vector3::new(POSE[0], POSE[1], POSE[2]);
    let r0 = rotation_zyx(POSE[3], POSE[4], POSE[5]);
    let res = |dx: &Vector6<f64>| {
        let pp = p + Vector3::new(dx[0], dx[1], dx[2]);
        let rr = nalgebra::Rotation3::new(Vector3::new(dx[3], dx[4], dx[5])).into_inner() * r0;
        let a = crate::accuracy::rotation_to_zyx(&rr);
        residual(&model, SensModel::Catenary, &[pp.x, pp.y, pp.z, a[0], a[1], a[2]], &l0)
    };
    for c in 0..6 {
        let h = if c < 3 { 1e-4 } else { 1e-7 };
        let mut e = Vector6::zeros();
        e[c] = h;
        let fd = -(res(&e) - res(&(-e))) / (2.0 * h);
        let sc = s.a.column(c).amax();
        for k in 0..6 {
            assert!((s.a[(k, c)] - fd[k]).abs() <= 1e-5 * sc, "col {c} row {k}: {} vs {}", s.a[(k, c)], fd[k]);
        }
    }
}

#[test]
fn anchor_derivatives_match_central_differences() {
    for (model, kind) in [(CableModel::fast_2001(), SensModel::Catenary), (fast_ea(2e8), SensModel::Elastic), (fast_ea(2e8), SensModel::Bars)] {
        let l0 = eq_lengths(&model, kind, &POSE);
        let s = sensitivity(&model, kind, &POSE, &l0).unwrap();
        // B_anchor = A · anchors
        let ban = s.a * &s.anchors;
        for col in 0..36 {
            let (i, k, base) = ((col % 18) / 3, col % 3, col >= 18);
            let h = 1e-5;
            let mut mp = model.clone();
            let mut mm = model.clone();
            if base {
                mp.base[i][k] += h;
                mm.base[i][k] -= h;
            } else {
                mp.platform[i][k] += h;
                mm.platform[i][k] -= h;
            }
            let fd = (residual(&mp, kind, &POSE, &l0) - residual(&mm, kind, &POSE, &l0)) / (2.0 * h);
            let sc = fd.amax().max(1.0);
            for r in 0..6 {
                assert!((ban[(r, col)] - fd[r]).abs() <= 1e-5 * sc, "{kind:?} col {col} row {r}: {} vs {}", ban[(r, col)], fd[r]);
            }
        }
    }
}

#[test]
fn sensitivity_matches_finite_differences_of_the_sag_fk() {
    let model = CableModel::fast_2001();
    let l0 = eq_lengths(&model, SensModel::Catenary, &POSE);
    let s = sensitivity(&model, SensModel::Catenary, &POSE, &l0).unwrap();
    let sp = to_pose_coords(&s.twist, &POSE).unwrap();
    let opt = FkOptions { model: FkModel::Catenary, ..Default::default() };
    for i in 0..6 {
        let h = 1e-4;
        let mut lp = l0.clone();
        let mut lm = l0.clone();
        lp[i] += h;
        lm[i] -= h;
        let a = fk_sag(&model, &lp, &POSE, &opt, true);
        let b = fk_sag(&model, &lm, &POSE, &opt, true);
        assert!(a.converged && b.converged);
        for k in 0..6 {
            let fd = (a.pose[k] - b.pose[k]) / (2.0 * h);
            let sc = sp.column(i).iter().take(if k < 3 { 3 } else { 6 }).skip(if k < 3 { 0 } else { 3 }).fold(0.0f64, |x, v| x.max(v.abs()));
            assert!((sp[(k, i)] - fd).abs() <= 1e-4 * sc + 1e-9, "cable {i} coord {k}: {} vs {fd}", sp[(k, i)]);
        }
    }
}

#[test]
fn rigid_is_the_straight_fk_jacobian() {
    let model = CableModel::fast_2001();
    let s = sensitivity(&model, SensModel::Rigid, &POSE, &[]).unwrap();
    let sp = to_pose_coords(&s.twist, &POSE).unwrap();
    let mut l = vec![0.0; 6];
    assert_eq!(lengths_into(&model, &POSE, &mut l), Status::Ok);
    for i in 0..6 {
        let h = 1e-5;
        let mut lp = l.clone();
        let mut lm = l.clone();
        lp[i] += h;
        lm[i] -= h;
        let a = fk_straight(&model, &lp, &POSE, &FkOptions::default());
        let b = fk_straight(&model, &lm, &POSE, &FkOptions::default());
        for k in 0..6 {
            let fd = (a.pose[k] - b.pose[k]) / (2.0 * h);
            assert!((sp[(k, i)] - fd).abs() <= 1e-5 * sp.column(i).amax(), "{i} {k}: {} vs {fd}", sp[(k, i)]);
        }
    }
}

#[test]
fn light_and_stiff_limits_reproduce_the_straight_results() {
    let pose = [2.0, 1.0, -152.0, 0.02, 0.01, -0.03];
    let rig = sensitivity(&CableModel::fast_2001(), SensModel::Rigid, &pose, &[]).unwrap();
    let sc = rig.twist.amax();
    // cable mass → 0: the catenary sensitivity tends to J⁻¹ (error ∝ mass)
    let mut prev = f64::INFINITY;
    for rho in [1e-1, 1e-2, 1e-3] {
        let m = fast_mass(rho);
        let l0 = eq_lengths(&m, SensModel::Catenary, &pose);
        let s = sensitivity(&m, SensModel::Catenary, &pose, &l0).unwrap();
        let err = (&s.twist - &rig.twist).amax() / sc;
        assert!(err < prev * 0.2, "rho {rho}: {err} (prev {prev})");
        prev = err;
        let ea = sag_sigma_min(&s);
        let er = sag_sigma_min(&rig);
        assert!((ea - er).abs() <= 50.0 * rho * er, "rho {rho}: sigma {ea} vs {er}");
    }
    assert!(prev < 1e-3, "{prev}");
    // EA → ∞: the elastic catenary tends to the inextensible one
    let cat = {
        let m = CableModel::fast_2001();
        let l0 = eq_lengths(&m, SensModel::Catenary, &pose);
        sensitivity(&m, SensModel::Catenary, &pose, &l0).unwrap()
    };
    let mut prev = f64::INFINITY;
    for ea in [1e9, 1e11, 1e13] {
        let m = fast_ea(ea);
        let l0 = eq_lengths(&m, SensModel::Elastic, &pose);
        let s = sensitivity(&m, SensModel::Elastic, &pose, &l0).unwrap();
        let err = (&s.twist - &cat.twist).amax() / cat.twist.amax();
        assert!(err < prev * 0.1, "EA {ea}: {err}");
        prev = err;
    }
    // straight bars with EA → ∞: J⁻¹
    let m = fast_ea(1e13);
    let l0 = eq_lengths(&m, SensModel::Bars, &pose);
    let s = sensitivity(&m, SensModel::Bars, &pose, &l0).unwrap();
    assert!((&s.twist - &rig.twist).amax() <= 1e-4 * sc);
    assert!((sag_sigma_min(&s) - sag_sigma_min(&rig)).abs() <= 1e-9 * sag_sigma_min(&rig));
}

#[test]
fn eigenvalues_are_positive_at_fast_and_metrics_batch_is_thread_independent() {
    let model = CableModel::fast_2001();
    let mut poses = Vec::new();
    for k in 0..300 {
        let t = k as f64;
        poses.extend_from_slice(&[0.1 * (t * 0.37).sin() * 30.0, 3.0 * (t * 0.11).cos(), -150.0 + 10.0 * (t * 0.05).sin(), 0.01 * (t * 0.3).sin(), 0.02 * (t * 0.7).cos(), -0.01]);
    }
    let a = sag_metrics_batch(&model, SensModel::Catenary, &poses, None, Threads::Exactly(1)).unwrap();
    let b = sag_metrics_batch(&model, SensModel::Catenary, &poses, None, Threads::All).unwrap();
    assert_eq!(a.status, b.status);
    assert!(a.stiffness_min_eig.iter().zip(&b.stiffness_min_eig).all(|(x, y)| x.to_bits() == y.to_bits()));
    assert!(a.sag_sigma_min.iter().zip(&b.sag_sigma_min).all(|(x, y)| x.to_bits() == y.to_bits()));
    assert!(a.status.iter().all(|s| *s == Status::Ok.code()));
    assert!(a.stiffness_min_eig.iter().all(|v| *v > 0.0));
    let c = sensitivity_batch(&model, SensModel::Catenary, &poses[..60], None, Threads::Exactly(1)).unwrap();
    let d = sensitivity_batch(&model, SensModel::Catenary, &poses[..60], None, Threads::All).unwrap();
    assert_eq!(c, d);
    for r in 0..10 {
        assert_eq!(c.eigenvalues[6 * r].to_bits(), a.stiffness_min_eig[r].to_bits());
    }
}

#[test]
fn bad_input_is_reported() {
    let model = CableModel::fast_2001();
    assert!(check_sens_model(&model, SensModel::Elastic, true).is_err());
    assert!(check_sens_model(&model, SensModel::Bars, true).is_err());
    let nan = [f64::NAN, 0.0, -150.0, 0.0, 0.0, 0.0];
    assert_eq!(sensitivity(&model, SensModel::Catenary, &nan, &[290.0; 6]).unwrap_err(), Status::InvalidInput);
    assert_eq!(sensitivity(&model, SensModel::Catenary, &POSE, &[-1.0; 6]).unwrap_err(), Status::InvalidInput);
    // inextensible cables shorter than their chords
    assert_eq!(sensitivity(&model, SensModel::Catenary, &POSE, &[1.0; 6]).unwrap_err(), Status::Unreachable);
    let b = sag_metrics_batch(&model, SensModel::Catenary, &nan, None, Threads::Exactly(1)).unwrap();
    assert_eq!(b.status[0], Status::InvalidInput.code());
    assert!(b.stiffness_min_eig[0].is_nan());
    assert!(sag_metrics_batch(&model, SensModel::Catenary, &POSE, Some(&[290.0; 5]), Threads::Exactly(1)).is_err());
}

#[test]
fn statics_forces_reused_agree_with_resolved_cables() {
    // lengths from the statics reuse its (H, V); given lengths re-solve every cable
    let model = fast_ea(2e8);
    let poses = [POSE, [2.0, 1.0, -152.0, 0.02, 0.01, -0.03]].concat();
    for kind in [SensModel::Catenary, SensModel::Elastic] {
        let a = sensitivity_batch(&model, kind, &poses, None, Threads::Exactly(1)).unwrap();
        let b = sensitivity_batch(&model, kind, &poses, Some(&a.unstretched), Threads::Exactly(1)).unwrap();
        assert_eq!(a.status, b.status);
        let sc = a.twist.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        assert!(a.twist.iter().zip(&b.twist).all(|(x, y)| (x - y).abs() <= 1e-8 * sc), "{kind:?}");
        let se = a.stiffness_twist.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        assert!(a.stiffness_twist.iter().zip(&b.stiffness_twist).all(|(x, y)| (x - y).abs() <= 1e-8 * se));
    }
}
