//! Fixed-size (stack) kernels of the straight-line cable model, instantiated for m = 6
//! and m = 8 cables: the arithmetic of [`super::kinematics::inverse_kinematics`] (the
//! results are bitwise identical), with no heap, no scratch and no bounds checks in the
//! per-cable loops, and fused outputs (lengths, Jacobian rows, det J without storing J).
//! Other cable counts use the general (`Vec`-scratch) code.

use super::model::CableModel;
use crate::geometry::rotation_zyx;
use crate::status::Status;
use nalgebra::{Matrix3, Vector3};
#[cfg(target_arch = "x86_64")]
use crate::lanes::F4;

/// The anchors of an `M`-cable robot in fixed arrays.
#[derive(Debug, Clone, Copy)]
pub struct Anchors<const M: usize> {
    /// Base anchors a_i (world).
    pub a: [Vector3<f64>; M],
    /// Platform anchors b_i (platform frame).
    pub b: [Vector3<f64>; M],
}

impl<const M: usize> Anchors<M> {
    /// `Some` when the model has exactly `M` cables.
    pub fn of(model: &CableModel) -> Option<Self> {
        if model.n_cables() != M || model.platform.len() != M {
            return None;
        }
        Some(Anchors { a: std::array::from_fn(|i| model.base[i]), b: std::array::from_fn(|i| model.platform[i]) })
    }
}

/// The straight-line IK of one pose (Eqs. 9-12), on the stack.
#[derive(Debug, Clone, Copy)]
pub struct Ik<const M: usize> {
    /// R of the pose.
    pub rot: Matrix3<f64>,
    /// `R b_i`.
    pub rb: [Vector3<f64>; M],
    /// Cable vectors `l_i = p + R b_i − a_i`.
    pub l: [Vector3<f64>; M],
    /// `|l_i|`.
    pub len: [f64; M],
    /// `l_i / |l_i|` (NaN for a zero-length cable).
    pub u: [Vector3<f64>; M],
    /// OK, SINGULAR (a zero-length cable) or INVALID_INPUT (non-finite pose).
    pub status: Status,
}

/// Straight-line IK of `pose` (same operations as the general code).
#[inline(always)]
pub fn ik<const M: usize>(g: &Anchors<M>, pose: &[f64; 6]) -> Ik<M> {
    let nan3 = Vector3::repeat(f64::NAN);
    if !pose.iter().all(|v| v.is_finite()) {
        return Ik { rot: Matrix3::repeat(f64::NAN), rb: [nan3; M], l: [nan3; M], len: [f64::NAN; M], u: [nan3; M], status: Status::InvalidInput };
    }
    let p = Vector3::new(pose[0], pose[1], pose[2]);
    let rot = rotation_zyx(pose[3], pose[4], pose[5]);
    let mut out = Ik { rot, rb: [nan3; M], l: [nan3; M], len: [0.0; M], u: [nan3; M], status: Status::Ok };
    for i in 0..M {
        let rb = rot * g.b[i];
        let l = p + rb - g.a[i];
        let n = l.norm();
        out.rb[i] = rb;
        out.l[i] = l;
        out.len[i] = n;
        if n > 0.0 && n.is_finite() {
            out.u[i] = l / n;
        } else {
            out.status = Status::Singular;
        }
    }
    out
}

/// Lengths and Jacobian rows of one pose, fused: the arithmetic of [`ik`] +
/// [`jacobian_row`] (bitwise the same values) written straight into `len` (`M` values)
/// and `rows` (`M × 6`, row-major), without the cable and unit vectors kept (a
/// zero-length cable gives a NaN row and SINGULAR; a non-finite pose NaN everywhere and
/// INVALID_INPUT).
#[inline(always)]
pub fn ik_rows_into<const M: usize>(g: &Anchors<M>, pose: &[f64; 6], len: &mut [f64], rows: &mut [f64]) -> Status {
    if !pose.iter().all(|v| v.is_finite()) {
        len.fill(f64::NAN);
        rows.fill(f64::NAN);
        return Status::InvalidInput;
    }
    let p = Vector3::new(pose[0], pose[1], pose[2]);
    let rot = rotation_zyx(pose[3], pose[4], pose[5]);
    let mut status = Status::Ok;
    for (i, (dst, row)) in len.iter_mut().zip(rows.chunks_exact_mut(6)).take(M).enumerate() {
        let rb = rot * g.b[i];
        let l = p + rb - g.a[i];
        let n = l.norm();
        *dst = n;
        let u = if n > 0.0 && n.is_finite() {
            l / n
        } else {
            status = Status::Singular;
            Vector3::repeat(f64::NAN)
        };
        let c = rb.cross(&u);
        row.copy_from_slice(&[u.x, u.y, u.z, c.x, c.y, c.z]);
    }
    status
}

/// [`ik_rows_into`] compiled for AVX2 (the same IEEE operations, no FMA contraction:
/// bitwise the same values; fewer instructions thanks to three-operand and wider
/// vector forms). Callers check [`crate::small::has_avx2`] first.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub unsafe fn ik_rows_into_avx2<const M: usize>(g: &Anchors<M>, pose: &[f64; 6], len: &mut [f64], rows: &mut [f64]) -> Status {
    ik_rows_into(g, pose, len, rows)
}

/// [`ik_rows_into`], on AVX2 when `avx2` (the result of [`crate::small::has_avx2`]).
#[inline(always)]
pub fn ik_rows_fast<const M: usize>(avx2: bool, g: &Anchors<M>, pose: &[f64; 6], len: &mut [f64], rows: &mut [f64]) -> Status {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is the run-time detection result
        return unsafe { ik_rows_into_avx2(g, pose, len, rows) };
    }
    let _ = avx2;
    ik_rows_into(g, pose, len, rows)
}

/// The straight-line IK + Jacobian rows of four poses in AVX2 lanes (lane k = pose k):
/// the operations of [`ik_rows_into`], lane by lane (bitwise its values).
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy)]
pub struct Ik4<const M: usize> {
    /// `|l_i|` per lane.
    pub len: [F4; M],
    /// Jacobian row i = `[u_iᵀ, ((R b_i) × u_i)ᵀ]` per lane (NaN for a zero-length cable).
    pub rows: [[F4; 6]; M],
    /// Bit k set when pose k has no zero-length (or overflowed) cable: OK, else SINGULAR.
    pub ok: u32,
}

/// [`Ik4`] of four poses; `None` unless each is finite with angles within
/// [`crate::geometry::SIN_COS_MAX`] (the caller then takes the scalar [`ik_rows_into`],
/// which also gives such a pose its status).
///
/// # Safety
/// The CPU must support AVX2 (safe to call from AVX2 code).
#[cfg(target_arch = "x86_64")]
#[inline(always)] // (the callers are AVX2 functions; a call would pass Ik4 through memory)
pub unsafe fn ik_rows4<const M: usize>(g: &Anchors<M>, ps: &[[f64; 6]; 4]) -> Option<Ik4<M>> {
    // SAFETY: the caller guarantees AVX2
    let p: [F4; 6] = std::array::from_fn(|j| unsafe { F4::new([ps[0][j], ps[1][j], ps[2][j], ps[3][j]]) });
    ik_lanes4(g, p)
}

/// [`ik_rows4`] of the poses whose coordinate j is lane vector `p[j]`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub fn ik_lanes4<const M: usize>(g: &Anchors<M>, p: [F4; 6]) -> Option<Ik4<M>> {
    let c = p[0];
    let inf = c.splat_like(f64::INFINITY);
    let lim = c.splat_like(crate::geometry::SIN_COS_MAX);
    let mut valid = p[0].abs().lt(inf).and(p[1].abs().lt(inf)).and(p[2].abs().lt(inf));
    for a in &p[3..] {
        valid = valid.and(a.abs().le(lim));
    }
    if valid.bits() != 0b1111 {
        return None;
    }
    let rot = crate::lanes::rotation_zyx4(p[3], p[4], p[5]);
    let (zero, nan) = (c.splat_like(0.0), c.splat_like(f64::NAN));
    let mut ok = valid;
    let mut out = Ik4 { len: [zero; M], rows: [[zero; 6]; M], ok: 0 };
    for i in 0..M {
        let (b, a) = (g.b[i], g.a[i]);
        let (b0, b1, b2) = (c.splat_like(b.x), c.splat_like(b.y), c.splat_like(b.z));
        // R b as nalgebra's gemv: column by column, (R_r0 b0 + R_r1 b1) + R_r2 b2
        let rb: [F4; 3] = std::array::from_fn(|r| (rot[r][0] * b0 + rot[r][1] * b1) + rot[r][2] * b2);
        let l = [(p[0] + rb[0]) - c.splat_like(a.x), (p[1] + rb[1]) - c.splat_like(a.y), (p[2] + rb[2]) - c.splat_like(a.z)];
        let n = ((l[0] * l[0] + l[1] * l[1]) + l[2] * l[2]).sqrt();
        let good = n.gt(zero).and(n.lt(inf));
        ok = ok.and(good);
        let u = [good.select(l[0] / n, nan), good.select(l[1] / n, nan), good.select(l[2] / n, nan)];
        out.len[i] = n;
        out.rows[i] = [u[0], u[1], u[2], rb[1] * u[2] - rb[2] * u[1], rb[2] * u[0] - rb[0] * u[2], rb[0] * u[1] - rb[1] * u[0]];
    }
    out.ok = ok.bits();
    Some(out)
}

/// Lengths (`len`, `n × M`) and Jacobian rows (`rows`, `n × 6M`) of `n` poses with their
/// status codes: [`ik_rows_into`] pose by pose, or on AVX2 (`avx2` = the result of
/// [`crate::small::has_avx2`]) four poses per register ([`ik_rows4`]; the poses that
/// need the scalar path and the last `n mod 4` take it) — bitwise the same values.
#[inline(always)]
pub fn ik_rows_block<const M: usize>(avx2: bool, g: &Anchors<M>, poses: &[[f64; 6]], len: &mut [f64], rows: &mut [f64], status: &mut [u8]) {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is the run-time detection result
        return unsafe { ik_rows_block_avx2(g, poses, len, rows, status) };
    }
    let _ = avx2;
    ik_rows_each(g, poses, len, rows, status);
}

#[inline(always)]
fn ik_rows_each<const M: usize>(g: &Anchors<M>, poses: &[[f64; 6]], len: &mut [f64], rows: &mut [f64], status: &mut [u8]) {
    for (((p, l), j), st) in poses.iter().zip(len.chunks_exact_mut(M)).zip(rows.chunks_exact_mut(6 * M)).zip(status.iter_mut()) {
        *st = ik_rows_into(g, p, l, j).code();
    }
}

/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn ik_rows_block_avx2<const M: usize>(g: &Anchors<M>, poses: &[[f64; 6]], len: &mut [f64], rows: &mut [f64], status: &mut [u8]) {
    let quads = poses.chunks_exact(4).zip(len.chunks_exact_mut(4 * M)).zip(rows.chunks_exact_mut(24 * M)).zip(status.chunks_exact_mut(4));
    for (((p, l), j), st) in quads {
        let ps = [p[0], p[1], p[2], p[3]];
        match ik_rows4(g, &ps) {
            Some(k) => {
                crate::lanes::scatter_rows(&k.len, l, M, 0);
                for (i, row) in k.rows.iter().enumerate() {
                    crate::lanes::scatter_rows(row, j, 6 * M, 6 * i);
                }
                for (lane, s) in st.iter_mut().enumerate() {
                    *s = if k.ok & (1 << lane) != 0 { Status::Ok } else { Status::Singular }.code();
                }
            }
            None => ik_rows_each(g, p, l, j, st),
        }
    }
    let done = poses.len() / 4 * 4;
    if let (Some(p), Some(l), Some(j), Some(st)) = (poses.get(done..), len.get_mut(done * M..), rows.get_mut(done * 6 * M..), status.get_mut(done..)) {
        ik_rows_each(g, p, l, j, st);
    }
}

/// [`lengths`] of `n` poses (`out`: `n × M`) with their status codes, on AVX2 four poses
/// per register (the lengths of [`ik_rows4`]; bitwise the same values).
#[inline(always)]
pub fn lengths_block<const M: usize>(avx2: bool, g: &Anchors<M>, poses: &[[f64; 6]], out: &mut [f64], status: &mut [u8]) {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is the run-time detection result
        return unsafe { lengths_block_avx2(g, poses, out, status) };
    }
    let _ = avx2;
    for ((p, l), st) in poses.iter().zip(out.chunks_exact_mut(M)).zip(status.iter_mut()) {
        *st = lengths(g, p, l).code();
    }
}

/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn lengths_block_avx2<const M: usize>(g: &Anchors<M>, poses: &[[f64; 6]], out: &mut [f64], status: &mut [u8]) {
    for ((p, l), st) in poses.chunks(4).zip(out.chunks_mut(4 * M)).zip(status.chunks_mut(4)) {
        match if p.len() == 4 { ik_rows4(g, &[p[0], p[1], p[2], p[3]]) } else { None } {
            Some(k) => {
                crate::lanes::scatter_rows(&k.len, l, M, 0);
                for (lane, s) in st.iter_mut().enumerate() {
                    *s = if k.ok & (1 << lane) != 0 { Status::Ok } else { Status::Singular }.code();
                }
            }
            None => {
                for ((p, l), s) in p.iter().zip(l.chunks_exact_mut(M)).zip(st.iter_mut()) {
                    *s = lengths(g, p, l).code();
                }
            }
        }
    }
}

/// Lengths only (no unit vectors).
#[inline(always)]
pub fn lengths<const M: usize>(g: &Anchors<M>, pose: &[f64; 6], out: &mut [f64]) -> Status {
    if !pose.iter().all(|v| v.is_finite()) {
        out.fill(f64::NAN);
        return Status::InvalidInput;
    }
    let p = Vector3::new(pose[0], pose[1], pose[2]);
    let rot = rotation_zyx(pose[3], pose[4], pose[5]);
    let mut status = Status::Ok;
    for (i, o) in out.iter_mut().take(M).enumerate() {
        let n = (p + rot * g.b[i] - g.a[i]).norm();
        if !(n > 0.0 && n.is_finite()) {
            status = Status::Singular;
        }
        *o = n;
    }
    status
}

/// Jacobian row i = `[u_iᵀ, ((R b_i) × u_i)ᵀ]`.
#[inline(always)]
pub fn jacobian_row<const M: usize>(k: &Ik<M>, i: usize) -> [f64; 6] {
    let u = k.u[i];
    let c = k.rb[i].cross(&u);
    [u.x, u.y, u.z, c.x, c.y, c.z]
}

/// Write the `M × 6` Jacobian (row-major) into `out`.
#[inline(always)]
pub fn jacobian_into<const M: usize>(k: &Ik<M>, out: &mut [f64]) {
    for (i, row) in out.chunks_exact_mut(6).take(M).enumerate() {
        row.copy_from_slice(&jacobian_row(k, i));
    }
}

/// The 6 × 6 Jacobian as rows (M = 6).
#[inline(always)]
pub fn jacobian6(k: &Ik<6>) -> [[f64; 6]; 6] {
    std::array::from_fn(|i| jacobian_row(k, i))
}

/// Write lengths, unit vectors and cable vectors.
#[inline(always)]
pub fn ik_into<const M: usize>(k: &Ik<M>, lengths: &mut [f64], units: &mut [f64], vectors: &mut [f64]) {
    for (dst, v) in lengths.iter_mut().zip(&k.len) {
        *dst = *v;
    }
    for (i, (u, l)) in units.chunks_exact_mut(3).zip(vectors.chunks_exact_mut(3)).take(M).enumerate() {
        u.copy_from_slice(k.u[i].as_slice());
        l.copy_from_slice(k.l[i].as_slice());
    }
}

/// `(det J, l_1⋯l_6)` of a six-cable pose (det by LU, J never stored).
#[inline(always)]
pub fn det_and_prod(k: &Ik<6>) -> (f64, f64) {
    let det = crate::small::det6(jacobian6(k));
    let prod: f64 = k.len.iter().product();
    (det, prod)
}

/// Run `$fixed` with `$g` bound to `Anchors<6>` or `Anchors<8>` when the model has 6 or 8
/// cables, else `$general`.
#[macro_export]
macro_rules! with_anchors {
    ($model:expr, |$g:ident| $fixed:expr, $general:expr) => {
        if let Some($g) = $crate::cable::fixed::Anchors::<6>::of($model) {
            $fixed
        } else if let Some($g) = $crate::cable::fixed::Anchors::<8>::of($model) {
            $fixed
        } else {
            $general
        }
    };
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::cable::kinematics::{inverse_kinematics, jacobian_into, CableData};
    use crate::cable::CableParams;

    /// An m-cable test robot (anchors on two staggered circles).
    pub(crate) fn cube(m: usize) -> CableModel {
        let mut base = Vec::new();
        let mut platform = Vec::new();
        for k in 0..m {
            let t = k as f64 * std::f64::consts::TAU / m as f64;
            base.push([2.0 * t.cos(), 2.0 * t.sin(), if k % 2 == 0 { 1.5 } else { -1.5 }]);
            platform.push([0.2 * (t + 0.4).cos(), 0.2 * (t + 0.4).sin(), if k % 2 == 0 { 0.05 } else { -0.05 }]);
        }
        CableModel::new(CableParams {
            base,
            platform,
            mass: 1.0,
            com: [0.0; 3],
            cable_mass: vec![0.0; m],
            ea: None,
            f_min: vec![0.0; m],
            f_max: vec![f64::INFINITY; m],
            g: 9.81,
        })
        .unwrap()
    }

    fn poses(n: usize, scale: f64) -> Vec<[f64; 6]> {
        let mut s = 17u64;
        let mut r = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut v: Vec<[f64; 6]> = (0..n).map(|_| [scale * r(), scale * r(), scale * r(), r(), r(), r()]).collect();
        v.push([f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]);
        v
    }

    fn same<const M: usize>(model: &CableModel, ps: &[[f64; 6]]) {
        let g = Anchors::<M>::of(model).unwrap();
        let mut data = CableData::new(model);
        let mut jg = vec![0.0; 6 * M];
        let mut jf = vec![0.0; 6 * M];
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for p in ps {
            let st = inverse_kinematics(model, &mut data, p);
            let k = ik(&g, p);
            assert_eq!(st, k.status);
            assert_eq!(bits(&data.lengths), bits(&k.len));
            let mut lf = vec![0.0; M];
            assert_eq!(lengths(&g, p, &mut lf), st);
            assert_eq!(bits(&lf), bits(&k.len));
            jacobian_into(&data, &mut jg);
            super::jacobian_into(&k, &mut jf);
            assert_eq!(bits(&jg), bits(&jf));
            for avx2 in [false, crate::small::has_avx2()] {
                let (mut lr, mut rows) = (vec![0.0; M], vec![0.0; 6 * M]);
                assert_eq!(ik_rows_fast(avx2, &g, p, &mut lr, &mut rows), st);
                assert_eq!(bits(&lr), bits(&k.len));
                assert_eq!(bits(&rows), bits(&jf));
            }
            for i in 0..M {
                assert_eq!(bits(data.u[i].as_slice()), bits(k.u[i].as_slice()));
                assert_eq!(bits(data.l[i].as_slice()), bits(k.l[i].as_slice()));
            }
        }
    }

    #[test]
    fn stack_kernels_equal_the_general_code_bitwise() {
        same::<6>(&CableModel::fast_2001(), &poses(500, 100.0));
        // a zero-length cable (pose at a_0 − b_0, no rotation): NaN rows, SINGULAR
        let fast = CableModel::fast_2001();
        let z = fast.base[0] - fast.platform[0];
        same::<6>(&fast, &[[z.x, z.y, z.z, 0.0, 0.0, 0.0]]);
        same::<8>(&cube(8), &poses(500, 0.5));
        assert!(Anchors::<6>::of(&cube(8)).is_none() && Anchors::<8>::of(&cube(7)).is_none());
    }

    fn block_is_bitwise_per_pose<const M: usize>(model: &CableModel, ps: &[[f64; 6]]) {
        let g = Anchors::<M>::of(model).unwrap();
        let n = ps.len();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        // the scalar kernel pose by pose is the reference
        let (mut l0, mut j0, mut s0) = (vec![0.0; n * M], vec![0.0; 6 * n * M], vec![0u8; n]);
        for (r, p) in ps.iter().enumerate() {
            s0[r] = ik_rows_into(&g, p, &mut l0[r * M..(r + 1) * M], &mut j0[r * 6 * M..(r + 1) * 6 * M]).code();
        }
        // every block length and start (full quads, tails, quads with a bad pose)
        for start in 0..5.min(n) {
            for len in 0..=(n - start).min(13) {
                for avx2 in [false, crate::small::has_avx2()] {
                    let (mut l, mut j, mut st) = (vec![7.0; len * M], vec![7.0; 6 * len * M], vec![99u8; len]);
                    ik_rows_block(avx2, &g, &ps[start..start + len], &mut l, &mut j, &mut st);
                    assert_eq!(&st[..], &s0[start..start + len]);
                    assert_eq!(bits(&l), bits(&l0[start * M..(start + len) * M]));
                    assert_eq!(bits(&j), bits(&j0[start * 6 * M..(start + len) * 6 * M]));
                    let (mut l2, mut st2) = (vec![7.0; len * M], vec![99u8; len]);
                    lengths_block(avx2, &g, &ps[start..start + len], &mut l2, &mut st2);
                    assert_eq!((bits(&l2), st2), (bits(&l), st));
                }
            }
        }
    }

    #[test]
    fn four_lane_block_is_bitwise_the_scalar_kernel_with_bad_poses_and_tails() {
        let fast = CableModel::fast_2001();
        let z = fast.base[0] - fast.platform[0];
        let mut ps = poses(40, 100.0);
        ps.insert(3, [z.x, z.y, z.z, 0.0, 0.0, 0.0]); // a zero-length cable: SINGULAR
        ps.insert(9, [0.0, 0.0, -150.0, 2e6, 0.0, 0.0]); // an angle for the libm path
        ps.insert(10, [0.0, 0.0, -150.0, -0.0, 1e-300, std::f64::consts::FRAC_PI_2]);
        ps.insert(14, [f64::INFINITY, 0.0, -150.0, 0.0, 0.0, 0.0]);
        ps.insert(15, [1e300, 1e300, 1e300, 0.0, 0.0, 0.0]); // overflowed length: SINGULAR
        ps.insert(21, [0.0, 0.0, -150.0, 0.0, f64::NAN, 0.0]);
        block_is_bitwise_per_pose::<6>(&fast, &ps);
        block_is_bitwise_per_pose::<8>(&cube(8), &poses(30, 0.5));
    }

    #[test]
    fn zero_length_cable_is_singular_in_both() {
        // platform anchor 0 exactly on base anchor 0
        let m = cube(6);
        let p = [m.base[0].x - m.platform[0].x, m.base[0].y - m.platform[0].y, m.base[0].z - m.platform[0].z, 0.0, 0.0, 0.0];
        let k = ik(&Anchors::<6>::of(&m).unwrap(), &p);
        assert_eq!(k.status, Status::Singular);
        assert!(k.u[0].x.is_nan() && k.len[0] == 0.0);
        same::<6>(&m, &[p]);
    }

    #[test]
    fn batches_of_6_7_and_8_cables_agree_with_single_poses() {
        use crate::batch::Threads;
        for m in [6usize, 7, 8] {
            let model = cube(m);
            let ps = poses(700, 0.5);
            let flat: Vec<f64> = ps.iter().flatten().copied().collect();
            let (l, j, st) = crate::cable::kinematics::ik_jacobian_batch(&model, &flat, Threads::Exactly(2)).unwrap();
            let mut data = CableData::new(&model);
            let mut jj = vec![0.0; 6 * m];
            for (r, p) in ps.iter().enumerate() {
                assert_eq!(inverse_kinematics(&model, &mut data, p).code(), st[r]);
                jacobian_into(&data, &mut jj);
                assert_eq!(&l[r * m..(r + 1) * m].iter().map(|x| x.to_bits()).collect::<Vec<_>>(), &data.lengths.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
                assert_eq!(&j[r * 6 * m..(r + 1) * 6 * m].iter().map(|x| x.to_bits()).collect::<Vec<_>>(), &jj.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
            }
        }
    }
}
