//! Straight-line inverse kinematics and Jacobian of a cable robot
//! (Su et al. 2001, Eqs. 9-12; conventions in [`crate::conventions`]).

use super::model::CableModel;
use crate::batch::{rows_of, run_rows, Out, Threads};
use crate::geometry::rotation_zyx;
use crate::status::Status;
use crate::Result;
use nalgebra::{Matrix3, Vector3};

/// Per-thread scratch for one pose.
#[derive(Debug, Clone)]
pub struct CableData {
    /// Rotation matrix R of the current pose.
    pub rot: Matrix3<f64>,
    /// `R b_i` (world-frame platform anchor offsets).
    pub rb: Vec<Vector3<f64>>,
    /// Cable vectors `l_i = p + R b_i − a_i` (Eq. 9).
    pub l: Vec<Vector3<f64>>,
    /// Straight lengths `|l_i|` (Eq. 12).
    pub lengths: Vec<f64>,
    /// Unit vectors `u_i = l_i / |l_i|`.
    pub u: Vec<Vector3<f64>>,
}

impl CableData {
    /// Scratch sized for `model`.
    pub fn new(model: &CableModel) -> Self {
        let m = model.n_cables();
        CableData {
            rot: Matrix3::identity(),
            rb: vec![Vector3::zeros(); m],
            l: vec![Vector3::zeros(); m],
            lengths: vec![0.0; m],
            u: vec![Vector3::zeros(); m],
        }
    }
}

/// Straight-line inverse kinematics of one pose `[x, y, z, α, β, γ]` (Eqs. 9-12).
///
/// Fills `data`; returns [`Status::InvalidInput`] for a non-finite pose and
/// [`Status::Singular`] when a cable has zero length (its direction is undefined; its
/// unit vector is NaN).
pub fn inverse_kinematics(model: &CableModel, data: &mut CableData, pose: &[f64; 6]) -> Status {
    if pose.iter().any(|v| !v.is_finite()) {
        data.lengths.iter_mut().for_each(|v| *v = f64::NAN);
        data.u.iter_mut().for_each(|v| *v = Vector3::repeat(f64::NAN));
        data.l.iter_mut().for_each(|v| *v = Vector3::repeat(f64::NAN));
        return Status::InvalidInput;
    }
    let p = Vector3::new(pose[0], pose[1], pose[2]);
    data.rot = rotation_zyx(pose[3], pose[4], pose[5]);
    let mut status = Status::Ok;
    for i in 0..model.n_cables() {
        let rb = data.rot * model.platform[i];
        let l = p + rb - model.base[i];
        let n = l.norm();
        data.rb[i] = rb;
        data.l[i] = l;
        data.lengths[i] = n;
        if n > 0.0 && n.is_finite() {
            data.u[i] = l / n;
        } else {
            data.u[i] = Vector3::repeat(f64::NAN);
            status = Status::Singular;
        }
    }
    status
}

/// Write the m × 6 Jacobian (row-major) of the pose last passed to
/// [`inverse_kinematics`]: row i = `[u_iᵀ, ((R b_i) × u_i)ᵀ]`, `l̇ = J [ṗ; ω]`.
pub fn jacobian_into(data: &CableData, out: &mut [f64]) {
    for (i, row) in out.chunks_exact_mut(6).enumerate() {
        let u = data.u[i];
        let c = data.rb[i].cross(&u);
        row[0] = u.x;
        row[1] = u.y;
        row[2] = u.z;
        row[3] = c.x;
        row[4] = c.y;
        row[5] = c.z;
    }
}

fn pose_at(poses: &[f64], r: usize) -> [f64; 6] {
    let mut p = [0.0; 6];
    p.copy_from_slice(&poses[6 * r..6 * r + 6]);
    p
}

/// Output of [`ik_batch`]: row-major arrays.
#[derive(Debug, Clone, PartialEq)]
pub struct CableIkBatch {
    /// (N, m) straight lengths.
    pub lengths: Vec<f64>,
    /// (N, m, 3) unit vectors.
    pub units: Vec<f64>,
    /// (N, m, 3) cable vectors.
    pub vectors: Vec<f64>,
    /// (N,) status codes.
    pub status: Vec<u8>,
}

/// Inverse kinematics of `N` poses given as a row-major `(N, 6)` slice.
pub fn ik_batch(model: &CableModel, poses: &[f64], threads: Threads) -> Result<CableIkBatch> {
    let n = rows_of("poses", poses, 6)?;
    let m = model.n_cables();
    let mut out = CableIkBatch {
        lengths: vec![0.0; n * m],
        units: vec![0.0; n * m * 3],
        vectors: vec![0.0; n * m * 3],
        status: vec![0; n],
    };
    run_rows(
        n,
        threads,
        vec![
            Out { data: &mut out.lengths, width: m },
            Out { data: &mut out.units, width: 3 * m },
            Out { data: &mut out.vectors, width: 3 * m },
        ],
        &mut out.status,
        || CableData::new(model),
        |data, chunk| {
            for r in 0..chunk.len {
                let st = inverse_kinematics(model, data, &pose_at(poses, chunk.start + r));
                chunk.status[r] = st.code();
                for i in 0..m {
                    chunk.outs[0][r * m + i] = data.lengths[i];
                    for k in 0..3 {
                        chunk.outs[1][(r * m + i) * 3 + k] = data.u[i][k];
                        chunk.outs[2][(r * m + i) * 3 + k] = data.l[i][k];
                    }
                }
            }
        },
    )?;
    Ok(out)
}

/// Jacobians of `N` poses: returns `((N, m, 6) row-major, (N,) status)`.
pub fn jacobian_batch(model: &CableModel, poses: &[f64], threads: Threads) -> Result<(Vec<f64>, Vec<u8>)> {
    let n = rows_of("poses", poses, 6)?;
    let m = model.n_cables();
    let mut jac = vec![0.0; n * m * 6];
    let mut status = vec![0u8; n];
    run_rows(
        n,
        threads,
        vec![Out { data: &mut jac, width: 6 * m }],
        &mut status,
        || CableData::new(model),
        |data, chunk| {
            for r in 0..chunk.len {
                let st = inverse_kinematics(model, data, &pose_at(poses, chunk.start + r));
                chunk.status[r] = st.code();
                jacobian_into(data, &mut chunk.outs[0][r * 6 * m..(r + 1) * 6 * m]);
            }
        },
    )?;
    Ok((jac, status))
}

/// Straight lengths only, `(N, m)` row-major, and status: the cheapest IK (no unit or
/// cable vectors are stored).
pub fn lengths_batch(model: &CableModel, poses: &[f64], threads: Threads) -> Result<(Vec<f64>, Vec<u8>)> {
    let n = rows_of("poses", poses, 6)?;
    let m = model.n_cables();
    let mut out = vec![0.0; n * m];
    let mut status = vec![0u8; n];
    run_rows(n, threads, vec![Out { data: &mut out, width: m }], &mut status, || (), |_, chunk| {
        for r in 0..chunk.len {
            let pose = pose_at(poses, chunk.start + r);
            let dst = &mut chunk.outs[0][r * m..(r + 1) * m];
            chunk.status[r] = lengths_into(model, &pose, dst).code();
        }
    })?;
    Ok((out, status))
}

/// Lengths of one pose into `out` (m values), without scratch.
#[inline]
pub fn lengths_into(model: &CableModel, pose: &[f64; 6], out: &mut [f64]) -> Status {
    if pose.iter().any(|v| !v.is_finite()) {
        out.iter_mut().for_each(|v| *v = f64::NAN);
        return Status::InvalidInput;
    }
    let p = Vector3::new(pose[0], pose[1], pose[2]);
    let rot = rotation_zyx(pose[3], pose[4], pose[5]);
    let mut status = Status::Ok;
    for (i, o) in out.iter_mut().enumerate() {
        let n = (p + rot * model.platform[i] - model.base[i]).norm();
        if !(n > 0.0 && n.is_finite()) {
            status = Status::Singular;
        }
        *o = n;
    }
    status
}

/// Lengths `(N, m)` and Jacobians `(N, m, 6)` in one pass (one IK per pose).
pub fn ik_jacobian_batch(model: &CableModel, poses: &[f64], threads: Threads) -> Result<(Vec<f64>, Vec<f64>, Vec<u8>)> {
    let n = rows_of("poses", poses, 6)?;
    let m = model.n_cables();
    let mut lengths = vec![0.0; n * m];
    let mut jac = vec![0.0; n * m * 6];
    let mut status = vec![0u8; n];
    run_rows(
        n,
        threads,
        vec![Out { data: &mut lengths, width: m }, Out { data: &mut jac, width: 6 * m }],
        &mut status,
        || CableData::new(model),
        |data, chunk| {
            for r in 0..chunk.len {
                let st = inverse_kinematics(model, data, &pose_at(poses, chunk.start + r));
                chunk.status[r] = st.code();
                chunk.outs[0][r * m..(r + 1) * m].copy_from_slice(&data.lengths);
                jacobian_into(data, &mut chunk.outs[1][r * 6 * m..(r + 1) * 6 * m]);
            }
        },
    )?;
    Ok((lengths, jac, status))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn fd_jacobian(model: &CableModel, pose: &[f64; 6]) -> Vec<f64> {
        // l̇ = J [ṗ; ω] with ω in the world frame: perturb R by exp([δω]×) R.
        let m = model.n_cables();
        let h = 1e-6;
        let mut out = vec![0.0; m * 6];
        let p0 = Vector3::new(pose[0], pose[1], pose[2]);
        let r0 = rotation_zyx(pose[3], pose[4], pose[5]);
        let lengths = |p: Vector3<f64>, r: Matrix3<f64>| -> Vec<f64> {
            (0..m).map(|i| (p + r * model.platform[i] - model.base[i]).norm()).collect()
        };
        for k in 0..6 {
            let mut d = Vector3::zeros();
            d[k % 3] = h;
            let (lp, lm) = if k < 3 {
                (lengths(p0 + d, r0), lengths(p0 - d, r0))
            } else {
                let rp = nalgebra::Rotation3::new(d).into_inner() * r0;
                let rm = nalgebra::Rotation3::new(-d).into_inner() * r0;
                (lengths(p0, rp), lengths(p0, rm))
            };
            for i in 0..m {
                out[i * 6 + k] = (lp[i] - lm[i]) / (2.0 * h);
            }
        }
        out
    }

    proptest! {
        #![proptest_config(crate::testutil::proptest_config(256))]
        #[test]
        fn jacobian_matches_finite_differences(
            x in -50.0..50.0f64, y in -50.0..50.0f64, z in -200.0..-100.0f64,
            a in -0.5..0.5f64, b in -0.5..0.5f64, g in -0.5..0.5f64,
        ) {
            let model = CableModel::fast_2001();
            let pose = [x, y, z, a, b, g];
            let mut data = CableData::new(&model);
            prop_assert_eq!(inverse_kinematics(&model, &mut data, &pose), Status::Ok);
            let mut jac = vec![0.0; 36];
            jacobian_into(&data, &mut jac);
            let fd = fd_jacobian(&model, &pose);
            for (a, b) in jac.iter().zip(&fd) {
                prop_assert!((a - b).abs() < 1e-6, "{} vs {}", a, b);
            }
        }

        #[test]
        fn fused_kernels_equal_the_separate_ones(
            poses in proptest::collection::vec(-10.0..10.0f64, 6 * 30)
        ) {
            let model = CableModel::fast_2001();
            let full = ik_batch(&model, &poses, Threads::Exactly(1)).unwrap();
            let (l, st) = lengths_batch(&model, &poses, Threads::All).unwrap();
            prop_assert_eq!(&l, &full.lengths);
            prop_assert_eq!(&st, &full.status);
            let (l2, j2, st2) = ik_jacobian_batch(&model, &poses, Threads::Exactly(2)).unwrap();
            let (j, _) = jacobian_batch(&model, &poses, Threads::Exactly(1)).unwrap();
            prop_assert_eq!(&l2, &full.lengths);
            prop_assert_eq!(&j2, &j);
            prop_assert_eq!(&st2, &full.status);
        }

        #[test]
        fn batch_equals_single_and_threads_agree(
            poses in proptest::collection::vec(-10.0..10.0f64, 6 * 40)
        ) {
            let model = CableModel::fast_2001();
            let serial = ik_batch(&model, &poses, Threads::Exactly(1)).unwrap();
            let par = ik_batch(&model, &poses, Threads::All).unwrap();
            prop_assert_eq!(&serial, &par);
            let mut data = CableData::new(&model);
            for r in 0..40 {
                inverse_kinematics(&model, &mut data, &pose_at(&poses, r));
                prop_assert_eq!(&serial.lengths[r * 6..r * 6 + 6], &data.lengths[..]);
            }
        }
    }

    #[test]
    fn home_pose_lengths_are_symmetric_and_known() {
        let model = CableModel::fast_2001();
        let mut data = CableData::new(&model);
        let st = inverse_kinematics(&model, &mut data, &[0.0, 0.0, -150.0, 0.0, 0.0, 0.0]);
        assert_eq!(st, Status::Ok);
        // |(3cos(c∓50) − 250cos(c∓10), …, −150)|: law of cosines with 40° between anchors.
        let horiz2 = 250f64.powi(2) + 9.0 - 2.0 * 250.0 * 3.0 * 40f64.to_radians().cos();
        let expected = (horiz2 + 150f64.powi(2)).sqrt();
        for l in &data.lengths {
            assert!((l - expected).abs() < 1e-9);
        }
    }

    #[test]
    fn nan_pose_is_flagged_not_panicking() {
        let model = CableModel::fast_2001();
        let out = ik_batch(&model, &[f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0], Threads::All).unwrap();
        assert_eq!(out.status, vec![Status::InvalidInput.code()]);
        assert!(out.lengths.iter().all(|v| v.is_nan()));
        assert!(ik_batch(&model, &[0.0; 5], Threads::All).is_err());
    }
}
