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

use super::kinematics::{inverse_kinematics, jacobian_into, CableData};
use super::model::CableModel;
use crate::batch::{rows_of, run_rows, Out, Threads};
use crate::status::Status;
use crate::{Error, Result};
use nalgebra::Matrix6;

/// `(det J2, det J, l_1⋯l_6)` of one pose whose IK is in `data` (lengths in model units,
/// det J in length³, det J2 in length⁹).
pub fn det_j2_of(data: &CableData) -> (f64, f64, f64) {
    let mut buf = [0.0; 36];
    jacobian_into(data, &mut buf);
    let j = Matrix6::from_row_slice(&buf);
    let det = j.lu().determinant();
    let prod: f64 = data.lengths.iter().take(6).product();
    (prod * det, det, prod)
}

/// `det J2` (Eq. 39, = `l_1⋯l_6 · det J`), `det J` and `l_1⋯l_6` of `N` poses (row-major
/// `(N, 6)`) → `((N, 3) row-major [det_j2, det_j, prod_l], (N,) status)`. Only for
/// six-cable robots (the LSM is a 6-6 construction): other models are an
/// [`Error::Invalid`]. Status: IK status (INVALID_INPUT for non-finite rows, SINGULAR for
/// a zero-length cable); NaN outputs where not OK.
pub fn det_j2_batch(model: &CableModel, poses: &[f64], threads: Threads) -> Result<(Vec<f64>, Vec<u8>)> {
    if model.n_cables() != 6 {
        return Err(Error::Invalid(format!(
            "det_j2: the local structurization method (Su et al. Eqs. 15-39) needs exactly 6 cables, the model has {}",
            model.n_cables()
        )));
    }
    let n = rows_of("poses", poses, 6)?;
    let mut out = vec![0.0; n * 3];
    let mut status = vec![0u8; n];
    run_rows(n, threads, vec![Out { data: &mut out, width: 3 }], &mut status, || CableData::new(model), |data, chunk| {
        for r in 0..chunk.len {
            let g = chunk.start + r;
            let mut p = [0.0; 6];
            p.copy_from_slice(&poses[6 * g..6 * g + 6]);
            let st = inverse_kinematics(model, data, &p);
            let dst = &mut chunk.outs[0][3 * r..3 * r + 3];
            if st == Status::Ok {
                let (a, b, c) = det_j2_of(data);
                dst.copy_from_slice(&[a, b, c]);
            } else {
                dst.iter_mut().for_each(|v| *v = f64::NAN);
            }
            chunk.status[r] = st.code();
        }
    })?;
    Ok((out, status))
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
        let (out, st) = det_j2_batch(&m, &poses, Threads::Exactly(1)).unwrap();
        assert!(st.iter().all(|&s| s == 0));
        assert!(out[0] * out[3] < 0.0);
        assert!(out[6].abs() < 1e-12 * out[9].abs());
        assert!((out[9] - out[10] * out[11]).abs() <= 1e-12 * out[9].abs());
        let bad = [f64::NAN; 6];
        let (o, s) = det_j2_batch(&m, &bad, Threads::Exactly(1)).unwrap();
        assert_eq!(s[0], Status::InvalidInput.code());
        assert!(o[0].is_nan());
    }
}
