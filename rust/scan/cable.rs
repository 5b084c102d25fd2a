//! Cable-robot scan metrics: the m × 6 Jacobian J (row i = `[u_iᵀ, ((R b_i) × u_i)ᵀ]`,
//! `l̇ = J [ṗ; ω]`, Su et al. Eq. 14), its determinant (m = 6 only), singular values and
//! 2-norm condition number, det J2 = l_1…l_6 det J (Su Eq. 39 after the sign
//! reconstruction of `docs/derivations/singularity.md` §2.4), straight-line IK
//! reachability and the min/max straight cable length (Eq. 12).
//!
//! Units: det J in m³ (first three columns dimensionless, last three lengths), σ in
//! mixed units, det J2 in m⁹; lengths in m.

use super::{PoseMetric, Poses};
use crate::cable::fixed::{self, Anchors};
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
    /// The only column is det (the block kernel then writes det and status directly).
    det_only: bool,
    /// A column needs the cable lengths (det_j2, min_length, max_length).
    need_len: bool,
    a6: Option<Anchors<6>>,
    a8: Option<Anchors<8>>,
    /// Evaluate the 6/8-cable path with its AVX2 build.
    pub(crate) avx2: bool,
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
        Ok(CableMetrics {
            model,
            det_only: cols[..] == [CableCol::Det],
            need_len: cols.iter().any(|c| matches!(c, CableCol::DetJ2 | CableCol::MinLength | CableCol::MaxLength)),
            cols,
            need_det,
            need_svd,
            a6: Anchors::of(model),
            a8: Anchors::of(model),
            avx2: crate::small::has_avx2(),
        })
    }
    /// Kernel from column names.
    pub fn from_names(model: &'a CableModel, names: &[String]) -> Result<Self> {
        let cols = names.iter().map(|n| CableCol::parse(n)).collect::<Result<Vec<_>>>()?;
        Self::new(model, cols)
    }
}

impl CableMetrics<'_> {
    /// [`Self::eval_fixed`], compiled for AVX2 when the CPU has it (bitwise the same).
    #[inline(always)]
    fn eval_fast<const M: usize>(&self, g: &Anchors<M>, p: &[f64; 6], out: &mut [f64]) -> Status {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: `avx2` is the run-time detection result (`small::has_avx2`)
            return unsafe { self.eval_fixed_avx2(g, p, out) };
        }
        self.eval_fixed(g, p, out)
    }

    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn eval_fixed_avx2<const M: usize>(&self, g: &Anchors<M>, p: &[f64; 6], out: &mut [f64]) -> Status {
        self.eval_fixed(g, p, out)
    }

    /// The stack path for 6 and 8 cables: fused IK + J (+ det, + singular values), J
    /// never stored, the same values as the general path.
    #[inline(always)]
    fn eval_fixed<const M: usize>(&self, g: &Anchors<M>, p: &[f64; 6], out: &mut [f64]) -> Status {
        let mut len = [0.0; M];
        let mut rows = [[0.0; 6]; M];
        let status = fixed::ik_rows_into(g, p, &mut len, rows.as_flattened_mut());
        if status != Status::Ok {
            return self.unreachable(status, out);
        }
        let det = if self.need_det && M == 6 {
            let sq: [[f64; 6]; 6] = std::array::from_fn(|i| rows[i]);
            crate::small::det6(sq)
        } else {
            f64::NAN
        };
        let (smin, smax) = if self.need_svd {
            let mut cols: [[f64; M]; 6] = std::array::from_fn(|j| std::array::from_fn(|i| rows[i][j]));
            extremes(&jacobi_singular_values(&mut cols).unwrap_or_else(|| svd_fallback(&rows)))
        } else {
            (f64::NAN, f64::NAN)
        };
        self.finish(&len, det, smin, smax, out)
    }

    /// The selected columns of a pose whose IK succeeded, from its lengths, det J and
    /// extreme singular values (NaN where not computed), and the row's status.
    #[inline(always)]
    fn finish(&self, len: &[f64], det: f64, smin: f64, smax: f64, out: &mut [f64]) -> Status {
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
                CableCol::DetJ2 => len.iter().product::<f64>() * det,
                CableCol::Reachable => 1.0,
                CableCol::MinLength => len.iter().copied().fold(f64::INFINITY, f64::min),
                CableCol::MaxLength => len.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            };
        }
        value_status(&self.cols, out)
    }

    /// The row of a pose whose IK failed (`status`): reachable 0, every other column NaN.
    #[inline(always)]
    fn unreachable(&self, status: Status, out: &mut [f64]) -> Status {
        for (o, c) in out.iter_mut().zip(&self.cols) {
            *o = if *c == CableCol::Reachable { 0.0 } else { f64::NAN };
        }
        status
    }

    /// [`PoseMetric::eval_block`] of six cables when det is the only column: IK + J and
    /// det J of four poses per register as [`Self::eval_block_avx2`], det and status
    /// written directly (the values and statuses of [`Self::finish`] /
    /// [`Self::unreachable`]: NaN SINGULAR, ±∞ OUT_OF_BOUNDS, IK failure NaN SINGULAR).
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn eval_block_det_avx2(&self, g: &Anchors<6>, poses: Poses<'_>, first: usize, out: &mut [f64], status: &mut [u8]) {
        let n = status.len();
        let mut ps = [[0.0; 6]; 4];
        let mut r = 0;
        while r < n {
            let quad = r + 4 <= n;
            match quad_ik(g, poses, first + r, quad, &mut ps) {
                Some(k) => {
                    let det = crate::lanes::det6_4(k.rows).to_array();
                    let vals: [f64; 4] = std::array::from_fn(|lane| if k.ok & (1 << lane) != 0 { det[lane] } else { f64::NAN });
                    if let (Some(o), Some(st)) = (out.get_mut(r..r + 4), status.get_mut(r..r + 4)) {
                        o.copy_from_slice(&vals);
                        for (s, v) in st.iter_mut().zip(&vals) {
                            *s = if v.is_nan() {
                                Status::Singular
                            } else if v.is_infinite() {
                                Status::OutOfBounds
                            } else {
                                Status::Ok
                            }
                            .code();
                        }
                    }
                    r += 4;
                }
                None => {
                    let m = if quad { 4 } else { n - r };
                    for i in r..r + m {
                        poses.pose_into(first + i, 6, &mut ps[0]);
                        status[i] = self.eval_fixed(g, &ps[0], &mut out[i..i + 1]).code();
                    }
                    r += m;
                }
            }
        }
    }

    /// [`PoseMetric::eval_block`] of six or eight cables on AVX2: IK + J, det J and the
    /// singular values of four poses per register ([`fixed::ik_rows4`],
    /// [`crate::lanes::det6_4`], [`super::sigma::jacobi_sv_rows4`]; each bitwise its
    /// one-pose kernel), the columns then lane by lane as [`Self::eval_fixed`] (bitwise
    /// its values); poses the lanes do not take and the last `n mod 4` by
    /// [`Self::eval_fixed`].
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn eval_block_avx2<const M: usize>(&self, g: &Anchors<M>, poses: Poses<'_>, first: usize, out: &mut [f64], status: &mut [u8]) {
        let w = self.cols.len();
        let n = status.len();
        let mut ps = [[0.0; 6]; 4];
        let mut r = 0;
        while r < n {
            let quad = r + 4 <= n;
            match quad_ik(g, poses, first + r, quad, &mut ps) {
                Some(k) => {
                    let det = if self.need_det && M == 6 {
                        crate::lanes::det6_4(std::array::from_fn(|i| k.rows[i])).to_array()
                    } else {
                        [f64::NAN; 4]
                    };
                    let sv = if self.need_svd {
                        let raw: [[std::arch::x86_64::__m256d; 6]; M] = std::array::from_fn(|i| std::array::from_fn(|j| k.rows[i][j].raw()));
                        super::sigma::jacobi_sv_rows4::<M>(&raw)
                    } else {
                        [None; 4]
                    };
                    let mut lens = [[0.0; 4]; M];
                    for (l, v) in lens.iter_mut().zip(&k.len) {
                        *l = v.to_array();
                    }
                    for lane in 0..4 {
                        let o = &mut out[(r + lane) * w..(r + lane + 1) * w];
                        let st = if k.ok & (1 << lane) != 0 {
                            // the lane's lengths only where a column reads them
                            let buf: [f64; M];
                            let len: &[f64] = if self.need_len {
                                buf = std::array::from_fn(|i| lens[i][lane]);
                                &buf
                            } else {
                                &[]
                            };
                            let (smin, smax) = if self.need_svd {
                                // the lane's rows only for the rare fallback SVD
                                extremes(&sv[lane].unwrap_or_else(|| svd_fallback::<M>(&std::array::from_fn(|i| std::array::from_fn(|j| k.rows[i][j].to_array()[lane])))))
                            } else {
                                (f64::NAN, f64::NAN)
                            };
                            self.finish(len, det[lane], smin, smax, o)
                        } else {
                            self.unreachable(Status::Singular, o)
                        };
                        status[r + lane] = st.code();
                    }
                    r += 4;
                }
                None => {
                    let m = if quad { 4 } else { n - r };
                    for i in r..r + m {
                        poses.pose_into(first + i, 6, &mut ps[0]);
                        status[i] = self.eval_fixed(g, &ps[0], &mut out[i * w..(i + 1) * w]).code();
                    }
                    r += m;
                }
            }
        }
    }
}

/// IK + J of the four poses `at..at + 4` in lanes ([`fixed::ik_rows4`]; explicit poses
/// loaded four rows at once); `None` unless `quad` and the lanes take every pose.
///
/// # Safety
/// The CPU must support AVX2 (safe to call from AVX2 code).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn quad_ik<const M: usize>(g: &Anchors<M>, poses: Poses<'_>, at: usize, quad: bool, ps: &mut [[f64; 6]; 4]) -> Option<fixed::Ik4<M>> {
    if !quad {
        return None;
    }
    if let Poses::Explicit(p) = poses {
        if let Some(s) = p.get(at * 6..(at + 4) * 6).and_then(|s| <&[f64; 24]>::try_from(s).ok()) {
            // SAFETY: the caller guarantees AVX2
            return fixed::ik_lanes4(g, unsafe { crate::lanes::rows6_to_lanes(s) });
        }
    }
    for (k, p) in ps.iter_mut().enumerate() {
        poses.pose_into(at + k, 6, p);
    }
    // SAFETY: the caller guarantees AVX2
    unsafe { fixed::ik_rows4(g, ps) }
}

/// The singular values of the `M × 6` `rows` by the general SVD: the fallback where the
/// Jacobi has not converged (rare: 40 sweeps).
fn svd_fallback<const M: usize>(rows: &[[f64; 6]; M]) -> [f64; 6] {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    match DMatrix::from_row_slice(M, 6, &flat).try_svd(false, false, f64::EPSILON, crate::small::SVD_MAX_ITER) {
        Some(d) => std::array::from_fn(|i| d.singular_values.get(i).copied().unwrap_or(f64::NAN)),
        None => [f64::NAN; 6],
    }
}

/// `(σ_min, σ_max)` of singular values `sv`.
#[inline(always)]
fn extremes(sv: &[f64; 6]) -> (f64, f64) {
    (sv.iter().copied().fold(f64::INFINITY, f64::min), sv.iter().copied().fold(0.0f64, f64::max))
}

/// Status of a computed row: NaN never carries OK (SINGULAR); an overflowed determinant
/// (astronomical lengths) neither (OUT_OF_BOUNDS). cond = ∞ at an exactly singular pose
/// is a value, not a failure.
fn value_status(cols: &[CableCol], out: &[f64]) -> Status {
    if out.iter().any(|v| v.is_nan()) {
        Status::Singular
    } else if cols.iter().zip(out).any(|(c, v)| matches!(c, CableCol::Det | CableCol::DetJ2) && v.is_infinite()) {
        Status::OutOfBounds
    } else {
        Status::Ok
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
        if let Some(g) = &self.a6 {
            return self.eval_fast(g, &p, out);
        }
        if let Some(g) = &self.a8 {
            return self.eval_fast(g, &p, out);
        }
        let st = inverse_kinematics(self.model, &mut s.data, &p);
        if st != Status::Ok {
            return self.unreachable(st, out);
        }
        jacobian_into(&s.data, &mut s.jac);
        let m = self.model.n_cables();
        let det = if self.need_det {
            let rows: [[f64; 6]; 6] = std::array::from_fn(|i| std::array::from_fn(|k| s.jac[6 * i + k]));
            crate::small::det6(rows)
        } else {
            f64::NAN
        };
        let (smin, smax) = if self.need_svd {
            let sv = if m == 6 {
                match jacobi_singular_values6(&s.jac) {
                    Some(v) => v.to_vec(),
                    None => match Matrix6::from_row_slice(&s.jac).try_svd(false, false, f64::EPSILON, crate::small::SVD_MAX_ITER) {
                        Some(d) => d.singular_values.as_slice().to_vec(),
                        None => vec![f64::NAN; 6],
                    },
                }
            } else {
                match DMatrix::from_row_slice(m, 6, &s.jac).try_svd(false, false, f64::EPSILON, crate::small::SVD_MAX_ITER) {
                    Some(d) => d.singular_values.as_slice().to_vec(),
                    None => vec![f64::NAN; 6],
                }
            };
            let lo = sv.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = sv.iter().copied().fold(0.0f64, f64::max);
            (lo, hi)
        } else {
            (f64::NAN, f64::NAN)
        };
        self.finish(&s.data.lengths, det, smin, smax, out)
    }
    fn eval_block(&self, s: &mut CableScratch, poses: Poses<'_>, first: usize, out: &mut [f64], status: &mut [u8]) {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: `avx2` is the run-time detection result (`small::has_avx2`)
            if let Some(g) = &self.a6 {
                if self.det_only {
                    return unsafe { self.eval_block_det_avx2(g, poses, first, out, status) };
                }
                return unsafe { self.eval_block_avx2(g, poses, first, out, status) };
            }
            if let Some(g) = &self.a8 {
                return unsafe { self.eval_block_avx2(g, poses, first, out, status) };
            }
        }
        super::eval_each(self, s, poses, first, out, status);
    }
}

/// Singular values of a row-major 6 × 6 matrix by one-sided (Hestenes) Jacobi rotations
/// on its columns: high relative accuracy (also for tiny σ near a singularity) and much
/// faster than a general SVD for this size. `None` if it has not converged in 40 sweeps
/// (the caller then falls back to nalgebra's SVD) or the input is not finite.
pub fn jacobi_singular_values6(a: &[f64]) -> Option<[f64; 6]> {
    if a.len() != 36 {
        return None;
    }
    let mut c = [[0.0f64; 6]; 6]; // c[j] = column j
    for i in 0..6 {
        for j in 0..6 {
            c[j][i] = a[6 * i + j];
        }
    }
    jacobi_singular_values(&mut c)
}

/// Singular values of the `M × 6` matrix whose columns are `c` (M ≥ 6), by one-sided
/// Jacobi rotations: [`super::sigma::jacobi_sv`] (its docs give the algorithm and the
/// accuracy). `None` for non-finite input or no convergence in 40 sweeps.
#[inline(always)]
pub fn jacobi_singular_values<const M: usize>(c: &mut [[f64; M]; 6]) -> Option<[f64; 6]> {
    super::sigma::jacobi_sv(c)
}
