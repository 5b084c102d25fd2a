//! H4 inverse kinematics (Eq. 11) and Jacobians (Eqs. 34-36).
//! Conventions: [`crate::conventions`].

use super::model::H4Model;
use crate::batch::{self, rows_of, Done, Exec, Fixed, Threads};
use crate::status::Status;
use crate::Result;
use nalgebra::{Matrix4, Vector3};

/// Ball-joint centre `B_i` of chain `i` (0-based) at pose `[x, y, z, θ]`, Eq. (12).
#[inline]
pub fn ball_joint(model: &H4Model, pose: &[f64; 4], i: usize) -> Vector3<f64> {
    let (s, c) = pose[3].sin_cos();
    Vector3::new(
        pose[0] + model.h * model.e1[i] * c,
        pose[1] + model.h * model.e1[i] * s + model.d * model.e2[i],
        pose[2],
    )
}

/// Velocity of `B_i` for a unit rate θ̇ about v = +z: `∂B_i/∂θ = v × BC_k`.
#[inline]
pub fn ball_joint_dtheta(model: &H4Model, pose: &[f64; 4], i: usize) -> Vector3<f64> {
    let (s, c) = pose[3].sin_cos();
    Vector3::new(-model.h * model.e1[i] * s, model.h * model.e1[i] * c, 0.0)
}

/// Result of the inverse kinematics of one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct H4Ik {
    /// Actuator positions (NaN for a chain that cannot reach).
    pub q: [f64; 4],
    /// [`Status::Ok`], [`Status::Unreachable`] or [`Status::InvalidInput`].
    pub status: Status,
    /// First unreachable chain (1-based), 0 if none.
    pub chain: usize,
}

/// Inverse kinematics, Eq. (11): `q_i = d_i·z_i + s_i √((d_i·z_i)² + M_i² − |d_i|²)` with
/// `d_i = B_i − P_i` and branch `s_i = ±1`. A negative discriminant means the rod cannot
/// reach the rail: that chain's q is NaN and the status is [`Status::Unreachable`].
pub fn inverse_kinematics(model: &H4Model, pose: &[f64; 4], branch: &[f64; 4]) -> H4Ik {
    if pose.iter().any(|v| !v.is_finite()) {
        return H4Ik { q: [f64::NAN; 4], status: Status::InvalidInput, chain: 0 };
    }
    let mut q = [0.0; 4];
    let mut status = Status::Ok;
    let mut chain = 0;
    for i in 0..4 {
        let d = ball_joint(model, pose, i) - model.rail_origins[i];
        let dz = d.dot(&model.rail_dirs[i]);
        let disc = dz * dz + model.rod_lengths[i] * model.rod_lengths[i] - d.norm_squared();
        if disc >= 0.0 && disc.is_finite() {
            q[i] = dz + branch[i] * disc.sqrt();
        } else {
            q[i] = f64::NAN;
            if status == Status::Ok {
                status = Status::Unreachable;
                chain = i + 1;
            }
        }
    }
    H4Ik { q, status, chain }
}

/// `(J_q diagonal, J_x)` of Eq. (34) at a pose with actuator positions `q`:
/// `J_q = diag(A_iB_i · z_i)`, row i of `J_x` = `[A_iB_i, A_iB_i · ∂B_i/∂θ]`.
pub fn jacobians(model: &H4Model, pose: &[f64; 4], q: &[f64; 4]) -> ([f64; 4], Matrix4<f64>) {
    let mut jq = [0.0; 4];
    let mut jx = Matrix4::zeros();
    for i in 0..4 {
        let a = model.rail_origins[i] + q[i] * model.rail_dirs[i];
        let ab = ball_joint(model, pose, i) - a;
        jq[i] = ab.dot(&model.rail_dirs[i]);
        jx[(i, 0)] = ab.x;
        jx[(i, 1)] = ab.y;
        jx[(i, 2)] = ab.z;
        jx[(i, 3)] = ab.dot(&ball_joint_dtheta(model, pose, i));
    }
    (jq, jx)
}

/// Relative threshold under which `A_iB_i · z_i` counts as zero (serial singularity:
/// the rod is perpendicular to its rail).
pub const JQ_RTOL: f64 = 1e-12;
/// Reciprocal condition number under which `J_x` counts as singular.
pub const RCOND_MIN: f64 = 1e-12;

/// Inverse Jacobian `J⁻¹ = J_q⁻¹ J_x` (Eq. 35), so `q̇ = J⁻¹ ẋ`. Singular when a
/// rod is perpendicular to its rail.
pub fn inverse_jacobian(model: &H4Model, pose: &[f64; 4], q: &[f64; 4]) -> (Matrix4<f64>, Status) {
    let (jq, jx) = jacobians(model, pose, q);
    let mut out = jx;
    for i in 0..4 {
        let scale = model.rod_lengths[i];
        if !(jq[i].abs() > JQ_RTOL * scale) {
            return (Matrix4::repeat(f64::NAN), Status::Singular);
        }
        for k in 0..4 {
            out[(i, k)] = jx[(i, k)] / jq[i];
        }
    }
    (out, Status::Ok)
}

/// Reciprocal 2-norm condition number σ_min/σ_max of a 4×4 matrix (0 if not finite);
/// singular values by one-sided Jacobi on the stack (nalgebra's SVD if that fails).
pub fn rcond4(m: &Matrix4<f64>) -> f64 {
    if m.iter().any(|v| !v.is_finite()) {
        return 0.0;
    }
    let cols: [[f64; 4]; 4] = std::array::from_fn(|j| std::array::from_fn(|i| m[(i, j)]));
    let sv = match crate::small::jacobi_singular_values(cols) {
        Some(v) => v,
        None => {
            match m.try_svd(false, false, f64::EPSILON, crate::small::SVD_MAX_ITER) {
                Some(d) => [d.singular_values[0], d.singular_values[1], d.singular_values[2], d.singular_values[3]],
                None => return 0.0,
            }
        }
    };
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for s in sv.iter() {
        lo = lo.min(*s);
        hi = hi.max(*s);
    }
    if hi > 0.0 {
        lo / hi
    } else {
        0.0
    }
}

/// Jacobian `J = J_x⁻¹ J_q` (Eq. 36), so `ẋ = J q̇`. Singular when `J_x` is
/// (parallel singularity).
pub fn jacobian(model: &H4Model, pose: &[f64; 4], q: &[f64; 4]) -> (Matrix4<f64>, Status) {
    let (jq, jx) = jacobians(model, pose, q);
    if rcond4(&jx) < RCOND_MIN {
        return (Matrix4::repeat(f64::NAN), Status::Singular);
    }
    match jx.try_inverse() {
        Some(inv) => {
            let mut j = inv;
            for k in 0..4 {
                for r in 0..4 {
                    j[(r, k)] *= jq[k];
                }
            }
            (j, Status::Ok)
        }
        None => (Matrix4::repeat(f64::NAN), Status::Singular),
    }
}

crate::row_outputs! {
    /// Output of [`ik_into`].
    pub struct IkOut / IkBatch () {
        /// (N, 4) actuator positions (NaN for chains that cannot reach).
        q: f64 = [4],
    }
}

crate::row_outputs! {
    /// Output of [`jacobian_batch_into`].
    pub struct JacOut / JacBatch () {
        /// (N, 4, 4) matrices (NaN where not OK).
        jacobian: f64 = [4, 4],
    }
}

/// Inverse kinematics of `(N, 4)` poses into caller buffers.
pub fn ik_into(exec: &Exec<'_>, model: &H4Model, poses: &[f64], branch: &[f64; 4], out: IkOut<'_>, status: &mut [u8]) -> Result<Done> {
    let input = Fixed::<4>::new("poses", poses)?;
    batch::run(exec, &input, out, status, || (), |_, pose, mut o| {
        let ik = inverse_kinematics(model, pose, branch);
        o.q.copy_from_slice(&ik.q);
        ik.status
    })
}

/// Inverse kinematics of `N` poses (row-major `(N, 4)`): `((N, 4) q, (N,) status)`.
pub fn ik_batch(model: &H4Model, poses: &[f64], branch: &[f64; 4], threads: Threads) -> Result<(Vec<f64>, Vec<u8>)> {
    let n = rows_of("poses", poses, 4)?;
    let mut b = IkBatch::alloc(n)?;
    let (v, st) = b.view();
    ik_into(&threads.into(), model, poses, branch, v, st)?;
    Ok((b.q, b.status))
}

/// Which matrix [`jacobian_batch`] returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum H4Jac {
    /// `J⁻¹ = J_q⁻¹ J_x` (Eq. 35).
    Inverse,
    /// `J = J_x⁻¹ J_q` (Eq. 36).
    Forward,
    /// `J_x` of Eq. (34) (its rows scaled by nothing).
    Jx,
}

/// Jacobians of `(N, 4)` poses into caller buffers; the actuator positions come from
/// the inverse kinematics on `branch`.
pub fn jacobian_batch_into(
    exec: &Exec<'_>,
    model: &H4Model,
    poses: &[f64],
    branch: &[f64; 4],
    which: H4Jac,
    out: JacOut<'_>,
    status: &mut [u8],
) -> Result<Done> {
    let input = Fixed::<4>::new("poses", poses)?;
    batch::run(exec, &input, out, status, || (), |_, pose, mut o| {
        let ik = inverse_kinematics(model, pose, branch);
        let (m, st) = if ik.status != Status::Ok {
            (Matrix4::repeat(f64::NAN), ik.status)
        } else {
            match which {
                H4Jac::Inverse => inverse_jacobian(model, pose, &ik.q),
                H4Jac::Forward => jacobian(model, pose, &ik.q),
                H4Jac::Jx => (jacobians(model, pose, &ik.q).1, Status::Ok),
            }
        };
        for i in 0..4 {
            for k in 0..4 {
                o.jacobian[4 * i + k] = m[(i, k)];
            }
        }
        st
    })
}

/// Jacobians of `N` poses: `((N, 4, 4) row-major, (N,) status)`. The actuator positions
/// come from the inverse kinematics on `branch`.
pub fn jacobian_batch(
    model: &H4Model,
    poses: &[f64],
    branch: &[f64; 4],
    which: H4Jac,
    threads: Threads,
) -> Result<(Vec<f64>, Vec<u8>)> {
    let n = rows_of("poses", poses, 4)?;
    let mut b = JacBatch::alloc(n)?;
    let (v, st) = b.view();
    jacobian_batch_into(&threads.into(), model, poses, branch, which, v, st)?;
    Ok((b.jacobian, b.status))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    const UP: [f64; 4] = [1.0; 4];

    #[test]
    fn chapter_eq33_and_origin() {
        let m = H4Model::chapter_example();
        let ik = inverse_kinematics(&m, &[0.0, 0.0, -42.0, 0.0], &UP);
        assert_eq!(ik.status, Status::Ok);
        for q in ik.q {
            assert!(q.abs() < 1e-12);
        }
        // Eq. (33): q = [13.021, −7.488, 9.679, 15.770] at (5, −5, −30, π/6)
        let ik = inverse_kinematics(&m, &[5.0, -5.0, -30.0, PI / 6.0], &UP);
        let printed = [13.021, -7.488, 9.679, 15.770];
        for (q, p) in ik.q.iter().zip(printed) {
            assert!((q - p).abs() < 5e-4, "{q} vs {p}");
        }
    }

    #[test]
    fn chapter_inverse_jacobian_at_origin_up_to_theta_sign() {
        // §3.4 prints J⁻¹ with 4th column (−6, 6, −6, 0); the definition (finite
        // differences, counter-clockwise θ) gives (6, −6, 6, 0). First three columns agree.
        let m = H4Model::chapter_example();
        let pose = [0.0, 0.0, -42.0, 0.0];
        let ik = inverse_kinematics(&m, &pose, &UP);
        let (j, st) = inverse_jacobian(&m, &pose, &ik.q);
        assert_eq!(st, Status::Ok);
        let printed = [[-1.0, -1.0, 1.0, -6.0], [-1.0, 1.0, 1.0, 6.0], [0.0, 1.0, 1.0, -6.0], [1.0, 0.0, 1.0, 0.0]];
        for i in 0..4 {
            for k in 0..3 {
                assert!((j[(i, k)] - printed[i][k]).abs() < 1e-12);
            }
            assert!((j[(i, 3)] + printed[i][3]).abs() < 1e-12);
        }
    }

    #[test]
    fn unreachable_chain_is_named() {
        let m = H4Model::chapter_example();
        let ik = inverse_kinematics(&m, &[500.0, 0.0, -42.0, 0.0], &UP);
        assert_eq!(ik.status, Status::Unreachable);
        assert!(ik.chain >= 1 && ik.q[ik.chain - 1].is_nan());
        let ik = inverse_kinematics(&m, &[f64::NAN, 0.0, 0.0, 0.0], &UP);
        assert_eq!(ik.status, Status::InvalidInput);
    }

    proptest! {
        #![proptest_config(crate::testutil::proptest_config(256))]
        #[test]
        fn inverse_jacobian_matches_fd_and_inverts_jacobian(
            x in -10.0..10.0f64, y in -10.0..10.0f64, z in -60.0..-20.0f64, th in -1.0..1.0f64,
        ) {
            let m = H4Model::chapter_example();
            let pose = [x, y, z, th];
            let ik = inverse_kinematics(&m, &pose, &UP);
            prop_assume!(ik.status == Status::Ok);
            let (ji, st) = inverse_jacobian(&m, &pose, &ik.q);
            prop_assume!(st == Status::Ok);
            let h = 1e-6;
            for k in 0..4 {
                let mut pp = pose;
                let mut pm = pose;
                pp[k] += h;
                pm[k] -= h;
                let qp = inverse_kinematics(&m, &pp, &UP).q;
                let qm = inverse_kinematics(&m, &pm, &UP).q;
                for i in 0..4 {
                    let fd = (qp[i] - qm[i]) / (2.0 * h);
                    prop_assert!((fd - ji[(i, k)]).abs() < 1e-5 * (1.0 + fd.abs()), "{} {} {} {}", i, k, fd, ji[(i, k)]);
                }
            }
            let (j, st) = jacobian(&m, &pose, &ik.q);
            if st == Status::Ok {
                let prod = j * ji;
                prop_assert!((prod - Matrix4::identity()).norm() < 1e-8 * (1.0 + j.norm() * ji.norm()));
            }
        }

        #[test]
        fn batch_threads_agree(poses in proptest::collection::vec(-40.0..10.0f64, 4 * 300)) {
            let m = H4Model::chapter_example();
            let a = ik_batch(&m, &poses, &UP, Threads::Exactly(1)).unwrap();
            let b = ik_batch(&m, &poses, &UP, Threads::Exactly(2)).unwrap();
            prop_assert_eq!(a.1, b.1);
            prop_assert_eq!(a.0.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), b.0.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
        }
    }
}
