//! The local structurization method (LSM) of Su et al. 2001 (§3.1, Eqs. 15-39): the
//! determinant of J2 (Eq. 39) for six-cable robots, batched.
//!
//! The LSM writes the velocity relation as `J1 l̇ = J2 [ṗ; ω]` with J1 lower triangular,
//! `det J1 = l_1 ⋯ l_6` (Eq. 38), and `J1⁻¹ J2 = J`, the standard Jacobian (the paper's
//! printed Eq. 30 `J = J1 J2⁻¹` lost its meaning in extraction; see
//! `docs/derivations/singularity.md` §2.4). Hence `det J2 = l_1 ⋯ l_6 · det J`
//! exactly (Eq. 39 is its ten-term Laplace expansion, signs restored): det J2 vanishes
//! exactly where det J does, with the same sign. This module computes it that way (LU of
//! the 6 × 6 standard Jacobian), never through the q_j of Eqs. (36)-(37), which divide by
//! quantities that vanish at regular poses.

use super::fixed::{self, Anchors};
use super::kinematics::{jacobian_into, CableData};
use super::model::CableModel;
use crate::batch::{self, rows_of, Done, Exec, Fixed, Threads};
use crate::status::Status;
use crate::{Error, Result};

/// `(det J2, det J, l_1⋯l_6)` of one pose whose IK is in `data` (lengths in model units,
/// det J in length³, det J2 in length⁹).
pub fn det_j2_of(data: &CableData) -> (f64, f64, f64) {
    let mut buf = [0.0; 36];
    jacobian_into(data, &mut buf);
    let rows: [[f64; 6]; 6] = std::array::from_fn(|i| std::array::from_fn(|k| buf[6 * i + k]));
    let det = crate::small::det6(rows);
    let prod: f64 = data.lengths.iter().take(6).product();
    (prod * det, det, prod)
}

crate::row_outputs! {
    /// Outputs of [`det_j2_into`].
    pub struct DetJ2Out / DetJ2Batch () {
        /// (N,) `det J2 = l_1⋯l_6 · det J` (Eq. 39; NaN where the status is not OK).
        det_j2: f64 = [],
        /// (N,) `det J`.
        det_j: f64 = [],
        /// (N,) `l_1⋯l_6`.
        prod_l: f64 = [],
    }
}

fn check_six(model: &CableModel) -> Result<()> {
    if model.n_cables() != 6 {
        return Err(Error::Invalid(format!(
            "det_j2: the local structurization method (Su et al. Eqs. 15-39) needs exactly 6 cables, the model has {}",
            model.n_cables()
        )));
    }
    Ok(())
}

/// `det J2` of `(N, 6)` poses into caller buffers (see [`det_j2_batch`]).
pub fn det_j2_into(exec: &Exec<'_>, model: &CableModel, poses: &[f64], out: DetJ2Out<'_>, status: &mut [u8]) -> Result<Done> {
    check_six(model)?;
    let input = Fixed::<6>::new("poses", poses)?;
    let g = Anchors::<6>::of(model).ok_or_else(|| Error::Invalid("det_j2: needs 6 cables".into()))?;
    // fused IK + J + det (J never stored)
    batch::run(exec, &input, out, status, || (), |_, p, mut o| {
        let k = fixed::ik(&g, p);
        if k.status == Status::Ok {
            let (det, prod) = fixed::det_and_prod(&k);
            let v = [prod * det, det, prod];
            (o.det_j2[0], o.det_j[0], o.prod_l[0]) = (v[0], v[1], v[2]);
            // a value that is not finite never carries OK: NaN (singular arithmetic) or an
            // overflow of l_1⋯l_6 · det J (astronomical lengths)
            if v.iter().any(|x| x.is_nan()) {
                return Status::Singular;
            }
            if v.iter().any(|x| x.is_infinite()) {
                return Status::OutOfBounds;
            }
        } else {
            (o.det_j2[0], o.det_j[0], o.prod_l[0]) = (f64::NAN, f64::NAN, f64::NAN);
        }
        k.status
    })
}

/// `det J2` (Eq. 39, = `l_1⋯l_6 · det J`), `det J` and `l_1⋯l_6` of `N` poses (row-major
/// `(N, 6)`) → the typed batch (`det_j2`, `det_j`, `prod_l`, `status`, each (N,)). Only for
/// six-cable robots (the LSM is a 6-6 construction): other models are an
/// [`Error::Invalid`]. Status: IK status (INVALID_INPUT for non-finite rows, SINGULAR for
/// a zero-length cable); NaN outputs where not OK.
pub fn det_j2_batch(model: &CableModel, poses: &[f64], threads: Threads) -> Result<DetJ2Batch> {
    check_six(model)?;
    let n = rows_of("poses", poses, 6)?;
    let mut b = DetJ2Batch::alloc(n)?;
    let (v, st) = b.view();
    det_j2_into(&threads.into(), model, poses, v, st)?;
    Ok(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fichter_singularity_of_the_fast_preset() {
        // Semi-regular 6-6, platform parallel to the base and centred: singular when turned
        // by ±90° about the vertical (Fichter 1986). det J2 changes sign across α = π/2.
        let m = CableModel::fast_2001();
        let h = std::f64::consts::FRAC_PI_2;
        let poses = [0.0, 0.0, -150.0, h - 1e-3, 0.0, 0.0, 0.0, 0.0, -150.0, h + 1e-3, 0.0, 0.0, 0.0, 0.0, -150.0, h, 0.0, 0.0, 0.0, 0.0, -150.0, 0.0, 0.0, 0.0];
        let b = det_j2_batch(&m, &poses, Threads::Exactly(1)).unwrap();
        let d = &b.det_j2;
        assert!(b.status.iter().all(|&s| s == 0));
        assert!(d[0] * d[1] < 0.0);
        assert!(d[2].abs() < 1e-12 * d[3].abs());
        assert!((d[3] - b.det_j[3] * b.prod_l[3]).abs() <= 1e-12 * d[3].abs());
        let bad = [f64::NAN; 6];
        let b = det_j2_batch(&m, &bad, Threads::Exactly(1)).unwrap();
        assert_eq!(b.status[0], Status::InvalidInput.code());
        assert!(b.det_j2[0].is_nan() && b.det_j[0].is_nan() && b.prod_l[0].is_nan());
    }

    #[test]
    fn regression_subnormal_angle_gives_a_finite_determinant() {
        // cr.det_j2([0,0,0,0,5e-324,0]) returned NaN with status OK: all cables horizontal
        // (a zero column of J) and subnormal entries
        let m = CableModel::fast_2001();
        let b = det_j2_batch(&m, &[0.0, 0.0, 0.0, 0.0, 5e-324, 0.0], Threads::Exactly(1)).unwrap();
        assert_eq!(b.status[0], Status::Ok.code());
        assert_eq!(b.det_j2[0], 0.0); // exactly singular: det J = 0
        // whatever the pose, a non-finite value never carries OK
        for x in [1e40, 1e50, 1e53, 1e100] {
            let b = det_j2_batch(&m, &[x, 0.0, 0.0, 0.0, 0.0, 0.0], Threads::Exactly(1)).unwrap();
            let o = [b.det_j2[0], b.det_j[0], b.prod_l[0]];
            assert!(o.iter().all(|v| v.is_finite()) || b.status[0] != Status::Ok.code(), "{x}: {o:?} {:?}", b.status);
        }
    }
}
