//! Straight-line inverse kinematics and Jacobian of a cable robot
//! (Su et al. 2001, Eqs. 9-12; conventions in [`crate::conventions`]).

use super::fixed;
use super::model::CableModel;
use crate::batch::{self, rows_of, Done, Exec, Fixed, Threads};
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

#[cfg(test)]
fn pose_at(poses: &[f64], r: usize) -> [f64; 6] {
    let mut p = [0.0; 6];
    p.copy_from_slice(&poses[6 * r..6 * r + 6]);
    p
}

crate::row_outputs! {
    /// Outputs of [`ik_into`]: straight-line IK per pose.
    pub struct IkOut / CableIkBatch (m: usize) {
        /// (N, m) straight lengths.
        lengths: f64 = [m],
        /// (N, m, 3) unit vectors.
        units: f64 = [m, 3],
        /// (N, m, 3) cable vectors.
        vectors: f64 = [m, 3],
    }
}

crate::row_outputs! {
    /// Outputs of [`jacobian_into`]: the m × 6 Jacobian per pose.
    pub struct JacOut / JacBatch (m: usize) {
        /// (N, m, 6) Jacobians, row i = `[u_iᵀ, ((R b_i) × u_i)ᵀ]`.
        jacobian: f64 = [m, 6],
    }
}

crate::row_outputs! {
    /// Outputs of [`lengths_into`].
    pub struct LengthsOut / LengthsBatch (m: usize) {
        /// (N, m) straight lengths.
        lengths: f64 = [m],
    }
}

crate::row_outputs! {
    /// Outputs of [`ik_jacobian_into`].
    pub struct IkJacOut / IkJacBatch (m: usize) {
        /// (N, m) straight lengths.
        lengths: f64 = [m],
        /// (N, m, 6) Jacobians.
        jacobian: f64 = [m, 6],
    }
}

/// Inverse kinematics of `(N, 6)` poses into caller buffers (see [`IkOut`]).
pub fn ik_into(exec: &Exec<'_>, model: &CableModel, poses: &[f64], out: IkOut<'_>, status: &mut [u8]) -> Result<Done> {
    let input = Fixed::<6>::new("poses", poses)?;
    crate::with_anchors!(
        model,
        |g| batch::run(exec, &input, out, status, || (), |_, pose, mut o| {
            let k = fixed::ik(&g, pose);
            fixed::ik_into(&k, &mut o.lengths, &mut o.units, &mut o.vectors);
            k.status
        }),
        batch::run(exec, &input, out, status, || CableData::new(model), |data, pose, mut o| {
            let st = inverse_kinematics(model, data, pose);
            o.lengths.copy_from_slice(&data.lengths);
            for (i, (u, l)) in o.units.chunks_exact_mut(3).zip(o.vectors.chunks_exact_mut(3)).enumerate() {
                u.copy_from_slice(data.u[i].as_slice());
                l.copy_from_slice(data.l[i].as_slice());
            }
            st
        })
    )
}

/// Inverse kinematics of `N` poses given as a row-major `(N, 6)` slice.
pub fn ik_batch(model: &CableModel, poses: &[f64], threads: Threads) -> Result<CableIkBatch> {
    let n = rows_of("poses", poses, 6)?;
    let mut b = CableIkBatch::alloc(n, model.n_cables())?;
    let (v, st) = b.view();
    ik_into(&threads.into(), model, poses, v, st)?;
    Ok(b)
}

/// Jacobians of `(N, 6)` poses into caller buffers (see [`JacOut`]).
pub fn jacobian_batch_into(exec: &Exec<'_>, model: &CableModel, poses: &[f64], out: JacOut<'_>, status: &mut [u8]) -> Result<Done> {
    let input = Fixed::<6>::new("poses", poses)?;
    let avx2 = crate::small::has_avx2();
    crate::with_anchors!(
        model,
        |g| batch::run_chunks(exec, &input, out, status, || vec![0.0; batch::CHUNK * g.a.len()], |len, first, mut o, st| {
            let rows = &input.as_rows()[first..first + st.len()];
            let len = &mut len[..st.len() * g.a.len()];
            fixed::ik_rows_block(avx2, &g, rows, len, o.jacobian.values(), st)
        }),
        batch::run(exec, &input, out, status, || CableData::new(model), |data, pose, mut o| {
            let st = inverse_kinematics(model, data, pose);
            jacobian_into(data, &mut o.jacobian);
            st
        })
    )
}

/// Jacobians of `N` poses: returns `((N, m, 6) row-major, (N,) status)`.
pub fn jacobian_batch(model: &CableModel, poses: &[f64], threads: Threads) -> Result<(Vec<f64>, Vec<u8>)> {
    let n = rows_of("poses", poses, 6)?;
    let mut b = JacBatch::alloc(n, model.n_cables())?;
    let (v, st) = b.view();
    jacobian_batch_into(&threads.into(), model, poses, v, st)?;
    Ok((b.jacobian, b.status))
}

/// Straight lengths of `(N, 6)` poses into caller buffers (see [`LengthsOut`]).
pub fn lengths_batch_into(exec: &Exec<'_>, model: &CableModel, poses: &[f64], out: LengthsOut<'_>, status: &mut [u8]) -> Result<Done> {
    let input = Fixed::<6>::new("poses", poses)?;
    let avx2 = crate::small::has_avx2();
    crate::with_anchors!(
        model,
        |g| batch::run_chunks(exec, &input, out, status, || (), |_, first, mut o, st| {
            fixed::lengths_block(avx2, &g, &input.as_rows()[first..first + st.len()], o.lengths.values(), st)
        }),
        batch::run(exec, &input, out, status, || (), |_, pose, mut o| lengths_into(model, pose, &mut o.lengths))
    )
}

/// Straight lengths only, `(N, m)` row-major, and status: the cheapest IK (no unit or
/// cable vectors are stored).
pub fn lengths_batch(model: &CableModel, poses: &[f64], threads: Threads) -> Result<(Vec<f64>, Vec<u8>)> {
    let n = rows_of("poses", poses, 6)?;
    let mut b = LengthsBatch::alloc(n, model.n_cables())?;
    let (v, st) = b.view();
    lengths_batch_into(&threads.into(), model, poses, v, st)?;
    Ok((b.lengths, b.status))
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

/// Lengths and Jacobians of `(N, 6)` poses in one pass into caller buffers.
pub fn ik_jacobian_into(exec: &Exec<'_>, model: &CableModel, poses: &[f64], out: IkJacOut<'_>, status: &mut [u8]) -> Result<Done> {
    let input = Fixed::<6>::new("poses", poses)?;
    let avx2 = crate::small::has_avx2();
    crate::with_anchors!(
        model,
        |g| batch::run_chunks(exec, &input, out, status, || (), |_, first, mut o, st| {
            let rows = &input.as_rows()[first..first + st.len()];
            fixed::ik_rows_block(avx2, &g, rows, o.lengths.values(), o.jacobian.values(), st)
        }),
        batch::run(exec, &input, out, status, || CableData::new(model), |data, pose, mut o| {
            let st = inverse_kinematics(model, data, pose);
            o.lengths.copy_from_slice(&data.lengths);
            jacobian_into(data, &mut o.jacobian);
            st
        })
    )
}

/// Lengths `(N, m)` and Jacobians `(N, m, 6)` in one pass (one IK per pose).
pub fn ik_jacobian_batch(model: &CableModel, poses: &[f64], threads: Threads) -> Result<(Vec<f64>, Vec<f64>, Vec<u8>)> {
    let n = rows_of("poses", poses, 6)?;
    let mut b = IkJacBatch::alloc(n, model.n_cables())?;
    let (v, st) = b.view();
    ik_jacobian_into(&threads.into(), model, poses, v, st)?;
    Ok((b.lengths, b.jacobian, b.status))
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
