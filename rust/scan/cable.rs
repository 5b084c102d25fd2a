//! Cable-robot scan metrics: the m × 6 Jacobian J (row i = `[u_iᵀ, ((R b_i) × u_i)ᵀ]`,
//! `l̇ = J [ṗ; ω]`, Su et al. Eq. 14), its determinant (m = 6 only), singular values and
//! 2-norm condition number, det J2 = l_1…l_6 det J (Su Eq. 39 after the sign
//! reconstruction of `docs/derivations/singularity.md` §2.4), straight-line IK
//! reachability and the min/max straight cable length (Eq. 12).
//!
//! Units: det J in m³ (first three columns dimensionless, last three lengths), σ in
//! mixed units, det J2 in m⁹; lengths in m.

use super::PoseMetric;
use crate::cable::kinematics::{inverse_kinematics, jacobian_into, CableData};
use crate::cable::CableModel;
use crate::error::{Error, Result};
use crate::status::Status;
use nalgebra::{DMatrix, Matrix6};

/// One output column of [`CableMetrics`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CableCol {
    /// det J (m = 6).
    Det,
    /// Smallest singular value of J.
    SigmaMin,
    /// Largest singular value of J.
    SigmaMax,
    /// σ_max / σ_min (inf when σ_min = 0).
    Cond,
    /// det J2 = (Π l_i) det J (Su Eq. 39, m = 6).
    DetJ2,
    /// 1 when the straight-line IK succeeds (all cables of non-zero length), else 0.
    Reachable,
    /// Shortest straight cable length.
    MinLength,
    /// Longest straight cable length.
    MaxLength,
}

impl CableCol {
    /// Parse a column name (`det`, `sigma_min`, `sigma_max`, `cond`, `det_j2`,
    /// `reachable`, `min_length`, `max_length`).
    pub fn parse(name: &str) -> Result<Self> {
        Ok(match name {
            "det" => CableCol::Det,
            "sigma_min" => CableCol::SigmaMin,
            "sigma_max" => CableCol::SigmaMax,
            "cond" => CableCol::Cond,
            "det_j2" => CableCol::DetJ2,
            "reachable" => CableCol::Reachable,
            "min_length" => CableCol::MinLength,
            "max_length" => CableCol::MaxLength,
            other => {
                return Err(Error::Invalid(format!(
                    "unknown cable scan metric {other:?}; known: det, sigma_min, sigma_max, cond, det_j2, \
                     reachable, min_length, max_length"
                )))
            }
        })
    }
}

/// The cable metric kernel: evaluates the selected columns, computing the SVD only when a
/// σ/cond column is selected and the LU determinant only for det/det_j2.
#[derive(Debug, Clone)]
pub struct CableMetrics<'a> {
    model: &'a CableModel,
    cols: Vec<CableCol>,
    need_det: bool,
    need_svd: bool,
}

impl<'a> CableMetrics<'a> {
    /// Kernel for `cols`; det/det_j2 need m = 6 (an [`Error::Invalid`] otherwise).
    pub fn new(model: &'a CableModel, cols: Vec<CableCol>) -> Result<Self> {
        let need_det = cols.iter().any(|c| matches!(c, CableCol::Det | CableCol::DetJ2));
        if need_det && model.n_cables() != 6 {
            return Err(Error::Invalid(format!(
                "det / det_j2 need a square Jacobian (6 cables); this robot has {} (use sigma_min or cond)",
                model.n_cables()
            )));
        }
        let need_svd = cols.iter().any(|c| matches!(c, CableCol::SigmaMin | CableCol::SigmaMax | CableCol::Cond));
        Ok(CableMetrics { model, cols, need_det, need_svd })
    }
    /// Kernel from column names.
    pub fn from_names(model: &'a CableModel, names: &[String]) -> Result<Self> {
        let cols = names.iter().map(|n| CableCol::parse(n)).collect::<Result<Vec<_>>>()?;
        Self::new(model, cols)
    }
}

/// Scratch of [`CableMetrics`].
pub struct CableScratch {
    data: CableData,
    jac: Vec<f64>,
}

impl PoseMetric for CableMetrics<'_> {
    type Scratch = CableScratch;
    fn pose_width(&self) -> usize {
        6
    }
    fn width(&self) -> usize {
        self.cols.len()
    }
    fn scratch(&self) -> CableScratch {
        CableScratch { data: CableData::new(self.model), jac: vec![0.0; 6 * self.model.n_cables()] }
    }
    fn eval(&self, s: &mut CableScratch, pose: &[f64], out: &mut [f64]) -> Status {
        let mut p = [0.0; 6];
        p.copy_from_slice(&pose[..6]);
        let st = inverse_kinematics(self.model, &mut s.data, &p);
        if st != Status::Ok {
            for (o, c) in out.iter_mut().zip(&self.cols) {
                *o = if *c == CableCol::Reachable { 0.0 } else { f64::NAN };
            }
            return st;
        }
        jacobian_into(&s.data, &mut s.jac);
        let m = self.model.n_cables();
        let det = if self.need_det { Matrix6::from_row_slice(&s.jac).determinant() } else { f64::NAN };
        let (smin, smax) = if self.need_svd {
            let sv = if m == 6 {
                match jacobi_singular_values6(&s.jac) {
                    Some(v) => v.to_vec(),
                    None => Matrix6::from_row_slice(&s.jac).singular_values().as_slice().to_vec(),
                }
            } else {
                DMatrix::from_row_slice(m, 6, &s.jac).singular_values().as_slice().to_vec()
            };
            let lo = sv.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = sv.iter().copied().fold(0.0f64, f64::max);
            (lo, hi)
        } else {
            (f64::NAN, f64::NAN)
        };
        let lengths = &s.data.lengths;
        for (o, c) in out.iter_mut().zip(&self.cols) {
            *o = match c {
                CableCol::Det => det,
                CableCol::SigmaMin => smin,
                CableCol::SigmaMax => smax,
                CableCol::Cond => {
                    if smin > 0.0 {
                        smax / smin
                    } else {
                        f64::INFINITY
                    }
                }
                CableCol::DetJ2 => lengths.iter().product::<f64>() * det,
                CableCol::Reachable => 1.0,
                CableCol::MinLength => lengths.iter().copied().fold(f64::INFINITY, f64::min),
                CableCol::MaxLength => lengths.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            };
        }
        Status::Ok
    }
}

/// Singular values of a row-major 6 × 6 matrix by one-sided (Hestenes) Jacobi rotations
/// on its columns: high relative accuracy (also for tiny σ near a singularity) and much
/// faster than a general SVD for this size. `None` if it has not converged in 40 sweeps
/// (the caller then falls back to nalgebra's SVD) or the input is not finite.
pub fn jacobi_singular_values6(a: &[f64]) -> Option<[f64; 6]> {
    if a.len() != 36 || a.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut c = [[0.0f64; 6]; 6]; // c[j] = column j
    for i in 0..6 {
        for j in 0..6 {
            c[j][i] = a[6 * i + j];
        }
    }
    let mut nrm = [0.0f64; 6];
    for j in 0..6 {
        nrm[j] = c[j].iter().map(|v| v * v).sum();
    }
    const TOL: f64 = 4e-15 * 6.0;
    for _sweep in 0..40 {
        let mut rotated = false;
        for p in 0..5 {
            for q in (p + 1)..6 {
                let (cp, cq) = (c[p], c[q]);
                let g: f64 = (0..6).map(|k| cp[k] * cq[k]).sum();
                let (al, be) = (nrm[p], nrm[q]);
                if g == 0.0 || g.abs() <= TOL * (al * be).sqrt() {
                    continue;
                }
                rotated = true;
                let zeta = (be - al) / (2.0 * g);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let cs = 1.0 / (1.0 + t * t).sqrt();
                let sn = cs * t;
                for k in 0..6 {
                    c[p][k] = cs * cp[k] - sn * cq[k];
                    c[q][k] = sn * cp[k] + cs * cq[k];
                }
                nrm[p] = c[p].iter().map(|v| v * v).sum();
                nrm[q] = c[q].iter().map(|v| v * v).sum();
            }
        }
        if !rotated {
            let mut sv = [0.0; 6];
            for j in 0..6 {
                sv[j] = nrm[j].sqrt();
            }
            return Some(sv);
        }
    }
    None
}
