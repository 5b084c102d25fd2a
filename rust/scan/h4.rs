//! H4 scan metrics (chapter §3.4, Eqs. 34-36): det J⁻¹ with `J⁻¹ = J_q⁻¹ J_x` (Eq. 35),
//! det J_x (Eq. 34; zero at parallel singularities), σ_min, σ_max and cond₂ of J⁻¹, and
//! IK reachability (Eq. 11 on the chosen branch). Conventions: `crate::conventions`.

use super::PoseMetric;
use crate::error::{Error, Result};
use crate::h4::kinematics::{inverse_kinematics, jacobians, JQ_RTOL};
use crate::h4::H4Model;
use crate::status::Status;
use nalgebra::Matrix4;

/// One output column of [`H4Metrics`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum H4Col {
    /// 1 when every chain reaches its rail (Eq. 11 discriminant ≥ 0), else 0.
    Reachable,
    /// det J⁻¹ = det J_x / Π (A_iB_i · z_i).
    DetInv,
    /// det J_x.
    DetJx,
    /// Smallest singular value of J⁻¹.
    SigmaMin,
    /// Largest singular value of J⁻¹.
    SigmaMax,
    /// cond₂(J⁻¹) = σ_max / σ_min (inf when σ_min = 0).
    Cond,
}

impl H4Col {
    /// Parse a column name (`reachable`, `det_inv`, `det_jx`, `sigma_min`, `sigma_max`, `cond`).
    pub fn parse(name: &str) -> Result<Self> {
        Ok(match name {
            "reachable" => H4Col::Reachable,
            "det_inv" => H4Col::DetInv,
            "det_jx" => H4Col::DetJx,
            "sigma_min" => H4Col::SigmaMin,
            "sigma_max" => H4Col::SigmaMax,
            "cond" => H4Col::Cond,
            other => {
                return Err(Error::Invalid(format!(
                    "unknown H4 scan metric {other:?}; known: reachable, det_inv, det_jx, sigma_min, sigma_max, cond"
                )))
            }
        })
    }
}

/// The H4 metric kernel on IK branch `branch` (each ±1).
#[derive(Debug, Clone)]
pub struct H4Metrics<'a> {
    model: &'a H4Model,
    branch: [f64; 4],
    cols: Vec<H4Col>,
    need_svd: bool,
}

impl<'a> H4Metrics<'a> {
    /// Kernel for `cols` on `branch`.
    pub fn new(model: &'a H4Model, branch: [f64; 4], cols: Vec<H4Col>) -> Result<Self> {
        if branch.iter().any(|b| *b != 1.0 && *b != -1.0) {
            return Err(Error::Invalid(format!("branch must be four of +1/-1, got {branch:?}")));
        }
        let need_svd = cols.iter().any(|c| matches!(c, H4Col::SigmaMin | H4Col::SigmaMax | H4Col::Cond));
        Ok(H4Metrics { model, branch, cols, need_svd })
    }
    /// Kernel from column names.
    pub fn from_names(model: &'a H4Model, branch: [f64; 4], names: &[String]) -> Result<Self> {
        let cols = names.iter().map(|n| H4Col::parse(n)).collect::<Result<Vec<_>>>()?;
        Self::new(model, branch, cols)
    }
}

impl PoseMetric for H4Metrics<'_> {
    type Scratch = ();
    fn pose_width(&self) -> usize {
        4
    }
    fn width(&self) -> usize {
        self.cols.len()
    }
    fn scratch(&self) {}
    fn eval(&self, _: &mut (), pose: &[f64], out: &mut [f64]) -> Status {
        let p = [pose[0], pose[1], pose[2], pose[3]];
        let ik = inverse_kinematics(self.model, &p, &self.branch);
        if ik.status != Status::Ok {
            for (o, c) in out.iter_mut().zip(&self.cols) {
                *o = if *c == H4Col::Reachable { 0.0 } else { f64::NAN };
            }
            return ik.status;
        }
        let (jq, jx) = jacobians(self.model, &p, &ik.q);
        let det_jx = crate::small::det::<4>(std::array::from_fn(|i| std::array::from_fn(|k| jx[(i, k)])));
        // serial singularity: a rod perpendicular to its rail (J_q singular)
        let serial = (0..4).any(|i| !(jq[i].abs() > JQ_RTOL * self.model.rod_lengths[i]));
        let status = if serial { Status::Singular } else { Status::Ok };
        let det_inv = if serial { f64::NAN } else { det_jx / (jq[0] * jq[1] * jq[2] * jq[3]) };
        let (smin, smax) = if self.need_svd && !serial {
            let mut ji = Matrix4::zeros();
            for i in 0..4 {
                for k in 0..4 {
                    ji[(i, k)] = jx[(i, k)] / jq[i];
                }
            }
            let sv = match ji.try_svd(false, false, f64::EPSILON, crate::small::SVD_MAX_ITER) {
                Some(d) => d.singular_values,
                None => nalgebra::Vector4::repeat(f64::NAN),
            };
            (sv.iter().copied().fold(f64::INFINITY, f64::min), sv.iter().copied().fold(0.0f64, f64::max))
        } else {
            (f64::NAN, f64::NAN)
        };
        for (o, c) in out.iter_mut().zip(&self.cols) {
            *o = match c {
                H4Col::Reachable => 1.0,
                H4Col::DetInv => det_inv,
                H4Col::DetJx => det_jx,
                H4Col::SigmaMin => smin,
                H4Col::SigmaMax => smax,
                H4Col::Cond => {
                    if serial {
                        f64::NAN
                    } else if smin > 0.0 {
                        smax / smin
                    } else {
                        f64::INFINITY
                    }
                }
            };
        }
        // NaN never carries OK
        if status == Status::Ok && out.iter().any(|v| v.is_nan()) {
            return Status::Singular;
        }
        status
    }
}
