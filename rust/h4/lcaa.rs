//! Linear complex approximation (LCAA) of a set of lines (Pottmann et al. 1999; H4
//! chapter §4.3-4.4, Eqs. 58-60), batched over H4 poses.
//!
//! A linear complex `χ = (c, c̄)` is the set of lines `(l, l̄)` with `c̄·l + c·l̄ = 0`; as a
//! twist it is `ω = c`, `v_B = c̄` (moments and velocities about the nacelle centre B for
//! the H4). The moment of a line about the complex is `m(L, χ) = |c̄·l + c·l̄| / |c|`
//! (Eq. 58). The closest complex minimises `F(χ) = Σ_i (c̄·l_i + c·l̄_i)² = χᵀ M χ` with
//! `M = Ω (J_S J_Sᵀ) Ω` (Eq. 60; Ω swaps the two 3-blocks: "the Gramian of J_S" is this
//! matrix, not `J_Sᵀ J_S`) subject to `χᵀ D χ = |c|² = 1`, `D = diag(1, 1, 1, 0, 0, 0)`.
//!
//! D is singular (three infinite eigenvalues of the pencil `M χ = λ D χ`), so the finite
//! ones are found from the 3 × 3 Schur complement: with `M = [[M11, M12], [M21, M22]]`
//! (`M22 = Σ l_i l_iᵀ`, the direction Gram),
//! `S = M11 − M12 M22⁺ M21`, `S c = λ c` (smallest λ), `c̄ = −M22⁺ M21 c`
//! (the pseudo-inverse is valid because M is positive semidefinite). Normalisation
//! `|c| = 1`, sign such that the largest-magnitude component of c is positive (first index
//! on ties); pitch `p = c·c̄`; axis `(c, c̄ − p c)` (a real line); `λ = F(χ)` evaluated from
//! the residuals (accurate to ~ε² near a singularity, where `χᵀMχ` would carry ~ε|M|);
//! `σ = √(λ / (k − 5))` with k lines (k = 6 for the H4, σ = √λ).
//!
//! The batched H4 LCAA ([`lcaa_into`], [`lcaa_pose`]) runs a fused kernel
//! (`h4::lcaa_fused`: the IK, the line geometry and the H4-specific Schur complement
//! `S = C + 4h² [e]× A P⁻¹ B [e]×ᵀ` of the two rod pairs, tridiagonal in the nacelle frame),
//! four poses per AVX2 register, each lane bitwise the single-pose path; poses it does
//! not accept (unreachable, singular, ill-conditioned `M22`, close eigenvalues) take the
//! general path below.

use super::lcaa_fused::{kernel, Ctx};
use super::lines::{line_geometry, H4LineGeometry};
use super::model::H4Model;
use crate::batch::{self, rows_of, Done, Exec, Fixed, Threads};
use crate::status::Status;
use crate::Result;
use nalgebra::{Matrix3, SymmetricEigen, Vector3, Vector6};

/// Relative cut of the symmetric pseudo-inverse of `M22`.
pub const PINV_RCOND: f64 = 1e-12;

/// The closest linear complex of a set of lines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lcaa {
    /// `χ = (c, c̄)` with `|c| = 1` (= the twist `ω = c`, `v_B = c̄`).
    pub complex: [f64; 6],
    /// Axis of the complex as a Plücker line `(c, c̄ − p c)`.
    pub axis: [f64; 6],
    /// Pitch `p = c·c̄ / |c|²` (length units).
    pub pitch: f64,
    /// Smallest generalised eigenvalue `λ = F(χ)` (from the residuals).
    pub eigenvalue: f64,
    /// `σ = √(λ / (k − 5))` (NaN for k ≤ 5).
    pub sigma: f64,
    /// All three finite eigenvalues of the Schur complement, ascending (as computed by the
    /// eigen-solver; `eigenvalues[0]` ≈ `eigenvalue`).
    pub eigenvalues: [f64; 3],
    /// True when the direction Gram `M22` is rank deficient (then `c̄` is the min-norm one).
    pub degenerate: bool,
}

fn sym_eigen_sorted(m: Matrix3<f64>) -> ([f64; 3], Matrix3<f64>) {
    let Some(e) = SymmetricEigen::try_new(m, f64::EPSILON, crate::small::SVD_MAX_ITER) else {
        return ([f64::NAN; 3], Matrix3::from_element(f64::NAN));
    };
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&a, &b| e.eigenvalues[a].partial_cmp(&e.eigenvalues[b]).unwrap_or(std::cmp::Ordering::Equal));
    let vals = [e.eigenvalues[idx[0]], e.eigenvalues[idx[1]], e.eigenvalues[idx[2]]];
    let vecs = Matrix3::from_columns(&[
        e.eigenvectors.column(idx[0]).into_owned(),
        e.eigenvectors.column(idx[1]).into_owned(),
        e.eigenvectors.column(idx[2]).into_owned(),
    ]);
    (vals, vecs)
}

/// Eigenvalues (ascending) of a symmetric 3 × 3 matrix (Smith 1961 normalisation, the
/// smallest by Newton on the characteristic cubic, the others from the deflated quadratic) and
/// the unit eigenvector of the smallest one from cross products of the rows of
/// `S − λ_min I`. Returns `None` when the two smallest eigenvalues are too close
/// (relative gap < 1e-4) for the cross-product vector to be accurate: the caller then
/// uses the iterative solver.
fn sym3_smallest_closed_form(s: &Matrix3<f64>) -> Option<([f64; 3], Vector3<f64>)> {
    let p1 = s[(0, 1)] * s[(0, 1)] + s[(0, 2)] * s[(0, 2)] + s[(1, 2)] * s[(1, 2)];
    let q = (s[(0, 0)] + s[(1, 1)] + s[(2, 2)]) / 3.0;
    let p2 = (s[(0, 0)] - q).powi(2) + (s[(1, 1)] - q).powi(2) + (s[(2, 2)] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    if !(p > 0.0) || !p.is_finite() {
        return None; // multiple of the identity (or non-finite): all eigenvalues tie
    }
    let b = (s - Matrix3::identity() * q) / p;
    let r = (b.determinant() / 2.0).clamp(-1.0, 1.0);
    // B = (S − q I)/p has trace 0 and |B|² = 6: its eigenvalues are the roots of
    // f(β) = β³ − 3β − 2r, all in [−2, 2], the smallest in [−2, −1]. Newton from
    // β₀ = −1 − √(2(1 − r)/3) (f(β₀) = −δ³ ≤ 0, δ = √(2(1 − r)/3): left of every root,
    // where f is increasing and concave, so the iterates rise monotonically to the
    // smallest root) instead of 2 cos((acos r + 2π)/3): no acos, no cos
    let mut beta = -1.0 - (2.0 * (1.0 - r) / 3.0).sqrt();
    for _ in 0..12 {
        let b2 = beta * beta;
        let fp = 3.0 * (b2 - 1.0);
        let f = (b2 - 3.0) * beta - 2.0 * r;
        if !(fp > 0.0) {
            break;
        }
        let d = f / fp;
        beta -= d;
        if !(d.abs() > 4.0 * f64::EPSILON) {
            break;
        }
    }
    // the other two roots from f(β) = (β − β₁)(β² + β₁ β + β₁² − 3)
    let disc = (12.0 - 3.0 * beta * beta).max(0.0).sqrt();
    let l_min = q + p * beta;
    let l_max = q + p * (0.5 * (disc - beta));
    let l_mid = 3.0 * q - l_max - l_min;
    let scale = l_max.abs().max(l_min.abs()).max(f64::MIN_POSITIVE);
    if !(l_mid - l_min > 1e-4 * scale) {
        return None;
    }
    let a = s - Matrix3::identity() * l_min;
    let r0 = Vector3::new(a[(0, 0)], a[(0, 1)], a[(0, 2)]);
    let r1 = Vector3::new(a[(1, 0)], a[(1, 1)], a[(1, 2)]);
    let r2 = Vector3::new(a[(2, 0)], a[(2, 1)], a[(2, 2)]);
    let cands = [r0.cross(&r1), r0.cross(&r2), r1.cross(&r2)];
    let mut best = cands[0];
    for c in &cands[1..] {
        if c.norm_squared() > best.norm_squared() {
            best = *c;
        }
    }
    let n = best.norm();
    if !(n > 0.0) || !n.is_finite() {
        return None;
    }
    Some(([l_min, l_mid, l_max], best / n))
}

/// LCAA of `lines` (Plücker `(l; l̄)`, any count k ≥ 1; σ needs k > 5). Returns `None`
/// when the input is not finite or the direction Gram is zero.
///
/// Fast path: `M22⁻¹` by the adjugate when `M22` is well conditioned and closed-form 3 × 3
/// eigenvalues with a cross-product eigenvector when the smallest eigenvalue is separated;
/// otherwise nalgebra's symmetric eigen-solver (pseudo-inverse with relative cut
/// [`PINV_RCOND`]). Both paths solve the same equations (tested against each other).
pub fn lcaa_lines(lines: &[Vector6<f64>]) -> Option<Lcaa> {
    lcaa_lines_impl(lines, true)
}

/// [`lcaa_lines`] with the fast closed-form path switched on or off (for testing).
pub fn lcaa_lines_impl(lines: &[Vector6<f64>], fast: bool) -> Option<Lcaa> {
    let mut m22 = Matrix3::zeros(); // Σ l lᵀ
    let mut m11 = Matrix3::zeros(); // Σ l̄ l̄ᵀ
    let mut m12 = Matrix3::zeros(); // Σ l̄ lᵀ
    for li in lines {
        let l = Vector3::new(li[0], li[1], li[2]);
        let lb = Vector3::new(li[3], li[4], li[5]);
        m22 += l * l.transpose();
        m11 += lb * lb.transpose();
        m12 += lb * l.transpose();
    }
    // (three plain loops: the chained iterator did not inline and cost as much as the
    // rest of the Gram sums; a scalar upper-triangle version that skips the lines at
    // infinity, and a branch-free finiteness test (Σ 0·v = 0), measured more instructions
    // than these vectorised full products and the 27 tests)
    lcaa_of_gram(lines, m11, m12, m22, fast)
}

/// [`lcaa_lines`] of the six governing lines of the H4 (columns of `J_S`, Eq. 51): the
/// Gram sums skip the zero directions of the two lines at infinity `[0; S_C]` (the same
/// sums as [`lcaa_lines`] otherwise, in the same order).
fn lcaa_h4(lines: &[Vector6<f64>; 6]) -> Option<Lcaa> {
    let mut m22 = Matrix3::zeros();
    let mut m11 = Matrix3::zeros();
    let mut m12 = Matrix3::zeros();
    for li in &lines[..4] {
        let l = Vector3::new(li[0], li[1], li[2]);
        let lb = Vector3::new(li[3], li[4], li[5]);
        m22 += l * l.transpose();
        m11 += lb * lb.transpose();
        m12 += lb * l.transpose();
    }
    for li in &lines[4..] {
        let lb = Vector3::new(li[3], li[4], li[5]);
        m11 += lb * lb.transpose();
    }
    lcaa_of_gram(lines, m11, m12, m22, true)
}

/// The LCAA from the Gram blocks `M11 = Σ l̄ l̄ᵀ`, `M12 = Σ l̄ lᵀ`, `M22 = Σ l lᵀ` of `lines`.
#[inline(always)]
fn lcaa_of_gram(lines: &[Vector6<f64>], m11: Matrix3<f64>, m12: Matrix3<f64>, m22: Matrix3<f64>, fast: bool) -> Option<Lcaa> {
    let finite = |m: &Matrix3<f64>| m.as_slice().iter().all(|v| v.is_finite());
    if !(finite(&m11) && finite(&m12) && finite(&m22)) {
        return None;
    }
    // M22⁺: adjugate inverse when well conditioned (det vs (trace/3)³), else eigen pinv
    let tr = m22.trace();
    let det22 = m22.determinant();
    let mut pinv = None;
    let mut degenerate = false;
    if fast && tr > 0.0 && det22 > 1e-6 * (tr / 3.0).powi(3) {
        pinv = m22.try_inverse();
    }
    let pinv = match pinv {
        Some(p) => p,
        None => {
            let (w, v) = sym_eigen_sorted(m22);
            let wmax = w[2].abs().max(w[0].abs());
            if !(wmax > 0.0) {
                return None;
            }
            let mut p = Matrix3::zeros();
            for k in 0..3 {
                if w[k].abs() > PINV_RCOND * wmax {
                    let col = v.column(k);
                    p += (col * col.transpose()) / w[k];
                }
            }
            degenerate = w[0] <= PINV_RCOND * wmax.max(1e-300);
            p
        }
    };
    let pm21 = pinv * m12.transpose(); // M22⁺ M21
    let mut s = m11 - m12 * pm21;
    s = 0.5 * (s + s.transpose());
    let closed = if fast { sym3_smallest_closed_form(&s) } else { None };
    let (lam, mut c) = match closed {
        Some((l, v)) => (l, v),
        None => {
            let (l, vs) = sym_eigen_sorted(s);
            (l, vs.column(0).into_owned())
        }
    };
    let cn = c.norm();
    if !(cn > 0.0) {
        return None;
    }
    c /= cn;
    let mut cb = -(pm21 * c);
    // sign rule: largest-magnitude component of c positive (first index on ties)
    let mut imax = 0;
    for k in 1..3 {
        if c[k].abs() > c[imax].abs() {
            imax = k;
        }
    }
    if c[imax] < 0.0 {
        c = -c;
        cb = -cb;
    }
    let pitch = c.dot(&cb) / c.dot(&c);
    let ax = cb - pitch * c;
    let mut f = 0.0;
    for li in lines {
        let r = li[0] * cb[0] + li[1] * cb[1] + li[2] * cb[2] + li[3] * c[0] + li[4] * c[1] + li[5] * c[2];
        f += r * r;
    }
    let k = lines.len();
    let sigma = if k > 5 { (f.max(0.0) / (k as f64 - 5.0)).sqrt() } else { f64::NAN };
    Some(Lcaa {
        complex: [c[0], c[1], c[2], cb[0], cb[1], cb[2]],
        axis: [c[0], c[1], c[2], ax[0], ax[1], ax[2]],
        pitch,
        eigenvalue: f,
        sigma,
        eigenvalues: lam,
        degenerate,
    })
}

/// The six columns of `J_S` (Eq. 51) as Plücker lines, in its order: `[S_i; BC_i × S_i]`,
/// `[0; S_C1]`, `[0; S_C2]` (the values of `governing_lines_of`, without the matrix).
fn governing_line_columns(g: &H4LineGeometry) -> [Vector6<f64>; 6] {
    let mut out = [Vector6::zeros(); 6];
    for i in 0..4 {
        let (s, m) = (g.s[i], g.bc[i].cross(&g.s[i]));
        out[i] = Vector6::new(s[0], s[1], s[2], m[0], m[1], m[2]);
    }
    for k in 0..2 {
        out[4 + k] = Vector6::new(0.0, 0.0, 0.0, g.sc[k][0], g.sc[k][1], g.sc[k][2]);
    }
    out
}

crate::row_outputs! {
    /// Output of [`lcaa_into`] (NaN / false where not OK).
    pub struct LcaaOut / LcaaBatch () {
        /// (N, 6) the linear complex.
        complex: f64 = [6],
        /// (N, 6) its axis (Plücker).
        axis: f64 = [6],
        /// (N,) pitch.
        pitch: f64 = [],
        /// (N,) eigenvalue.
        eigenvalue: f64 = [],
        /// (N,) σ.
        sigma: f64 = [],
        /// (N, 3) eigenvalues.
        eigenvalues: f64 = [3],
        /// (N,) degenerate complex.
        degenerate: bool = [],
    }
}

/// LCAA of the six governing lines of one pose: the fused kernel
/// (`h4::lcaa_fused`: IK, line geometry and the H4 Schur complement in the nacelle
/// frame, closed-form eigenvalues) where its fast path applies, else
/// [`line_geometry`] and the Gram LCAA (pseudo-inverse, iterative eigen-solver). Errors
/// as [`line_geometry`] ([`Status::Singular`] also when the LCAA is undefined).
pub fn lcaa_pose(model: &H4Model, u: &[Vector3<f64>; 4], pose: &[f64; 4], branch: &[f64; 4]) -> std::result::Result<Lcaa, Status> {
    Job::new(model, u, branch).pose(pose)
}

/// A robot, its rod-pair directions and branch, with the kernel's constants.
struct Job<'a> {
    k: Ctx,
    model: &'a H4Model,
    u: &'a [Vector3<f64>; 4],
    branch: &'a [f64; 4],
}

impl<'a> Job<'a> {
    fn new(model: &'a H4Model, u: &'a [Vector3<f64>; 4], branch: &'a [f64; 4]) -> Self {
        Job { k: Ctx::new(model, u, branch), model, u, branch }
    }

    /// [`lcaa_pose`].
    #[inline(always)]
    fn pose(&self, pose: &[f64; 4]) -> std::result::Result<Lcaa, Status> {
        lcaa_pose_ctx(&self.k, self.model, self.u, pose, self.branch)
    }

    /// [`Self::pose`] out of line (the rare rows the lanes hand back).
    #[inline(never)]
    fn fallback(&self, pose: &[f64; 4]) -> std::result::Result<Lcaa, Status> {
        self.pose(pose)
    }
}

#[inline(always)]
fn lcaa_pose_ctx(k: &Ctx, model: &H4Model, u: &[Vector3<f64>; 4], pose: &[f64; 4], branch: &[f64; 4]) -> std::result::Result<Lcaa, Status> {
    let o = kernel::<f64>(k, *pose);
    if o.ok {
        return Ok(Lcaa {
            complex: o.complex,
            axis: o.axis,
            pitch: o.pitch,
            eigenvalue: o.eigenvalue,
            sigma: o.sigma,
            eigenvalues: o.eigenvalues,
            degenerate: false,
        });
    }
    general_pose(model, u, pose, branch)
}

#[inline(never)]
fn general_pose(model: &H4Model, u: &[Vector3<f64>; 4], pose: &[f64; 4], branch: &[f64; 4]) -> std::result::Result<Lcaa, Status> {
    let g = line_geometry(model, u, pose, branch)?;
    lcaa_h4(&governing_line_columns(&g)).ok_or(Status::Singular)
}

/// Write row `r` of a chunk's outputs.
fn write_row(o: &mut LcaaOut<'_>, r: usize, res: &std::result::Result<Lcaa, Status>) -> u8 {
    match res {
        Ok(l) => {
            o.complex[6 * r..6 * r + 6].copy_from_slice(&l.complex);
            o.axis[6 * r..6 * r + 6].copy_from_slice(&l.axis);
            o.pitch[r] = l.pitch;
            o.eigenvalue[r] = l.eigenvalue;
            o.sigma[r] = l.sigma;
            o.eigenvalues[3 * r..3 * r + 3].copy_from_slice(&l.eigenvalues);
            o.degenerate[r] = l.degenerate;
            Status::Ok.code()
        }
        Err(st) => {
            o.complex[6 * r..6 * r + 6].fill(f64::NAN);
            o.axis[6 * r..6 * r + 6].fill(f64::NAN);
            o.pitch[r] = f64::NAN;
            o.eigenvalue[r] = f64::NAN;
            o.sigma[r] = f64::NAN;
            o.eigenvalues[3 * r..3 * r + 3].fill(f64::NAN);
            o.degenerate[r] = false;
            st.code()
        }
    }
}

/// The LCAA of a chunk of poses (`o` and `status` its rows): [`lcaa_pose`] pose by pose,
/// or on AVX2 (`avx2` = [`crate::small::has_avx2`]) eight poses per step in two
/// registers (then one group of four), the poses the kernel does not accept and the last
/// `n mod 4` by [`lcaa_pose`] — bitwise the same values.
fn lcaa_block(avx2: bool, j: &Job<'_>, poses: &[[f64; 4]], mut o: LcaaOut<'_>, status: &mut [u8]) {
    #[allow(unused_mut)]
    let mut done = 0;
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is the run-time detection result
        done = unsafe { lcaa_quads_avx2(j, poses, &mut o, status) };
    }
    let _ = avx2;
    for r in done..poses.len().min(status.len()) {
        status[r] = write_row(&mut o, r, &j.pose(&poses[r]));
    }
}

/// The groups of eight and four of [`lcaa_block`]; returns the rows done.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn lcaa_quads_avx2(j: &Job<'_>, poses: &[[f64; 4]], o: &mut LcaaOut<'_>, status: &mut [u8]) -> usize {
    use super::lcaa_fused::{half, F8};
    use crate::lanes::rows4_to_lanes;
    let lanes = |base: usize| match poses.get(base..base + 4).and_then(|q| q.as_flattened().try_into().ok()) {
        Some(q) => rows4_to_lanes(q),
        None => rows4_to_lanes(&[f64::NAN; 16]),
    };
    let n = poses.len().min(status.len()) / 4 * 4;
    let mut base = 0;
    // eight poses per step (two registers: two independent dependency chains)
    while base + 8 <= n {
        let (lo, hi) = (lanes(base), lanes(base + 4));
        let v = kernel(&j.k, std::array::from_fn::<F8, 4, _>(|i| F8([lo[i], hi[i]])));
        store_quad(j, poses, o, status, base, &half(&v, 0));
        store_quad(j, poses, o, status, base + 4, &half(&v, 1));
        base += 8;
    }
    if base < n {
        store_quad(j, poses, o, status, base, &kernel(&j.k, lanes(base)));
        base += 4;
    }
    base
}

/// Write the four results of rows `base .. base + 4`; the lanes the kernel did not
/// accept by [`lcaa_pose`].
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn store_quad(j: &Job<'_>, poses: &[[f64; 4]], o: &mut LcaaOut<'_>, status: &mut [u8], base: usize, v: &super::lcaa_fused::Out<crate::lanes::F4>) {
    use crate::lanes::scatter_rows;
    scatter_rows(&v.complex, &mut o.complex[6 * base..], 6, 0);
    scatter_rows(&v.axis, &mut o.axis[6 * base..], 6, 0);
    scatter_rows(&[v.pitch], &mut o.pitch[base..], 1, 0);
    scatter_rows(&[v.eigenvalue], &mut o.eigenvalue[base..], 1, 0);
    scatter_rows(&[v.sigma], &mut o.sigma[base..], 1, 0);
    scatter_rows(&v.eigenvalues, &mut o.eigenvalues[3 * base..], 3, 0);
    o.degenerate[base..base + 4].copy_from_slice(&[false; 4]);
    status[base..base + 4].copy_from_slice(&[Status::Ok.code(); 4]);
    let okb = v.ok.bits();
    if okb != 0b1111 {
        for lane in 0..4 {
            if okb & (1 << lane) == 0 {
                let r = base + lane;
                status[r] = write_row(o, r, &j.fallback(&poses[r]));
            }
        }
    }
}

/// LCAA of the governing lines at `(N, 4)` poses into caller buffers (see [`lcaa_batch`]).
pub fn lcaa_into(
    exec: &Exec<'_>,
    model: &H4Model,
    u: &[Vector3<f64>; 4],
    poses: &[f64],
    branch: &[f64; 4],
    out: LcaaOut<'_>,
    status: &mut [u8],
) -> Result<Done> {
    lcaa_into_with(exec, crate::small::has_avx2(), model, u, poses, branch, out, status)
}

/// [`lcaa_into`] with the four-pose path on or off (`avx2` must be false without AVX2).
#[allow(clippy::too_many_arguments)]
fn lcaa_into_with(
    exec: &Exec<'_>,
    avx2: bool,
    model: &H4Model,
    u: &[Vector3<f64>; 4],
    poses: &[f64],
    branch: &[f64; 4],
    out: LcaaOut<'_>,
    status: &mut [u8],
) -> Result<Done> {
    let input = Fixed::<4>::new("poses", poses)?;
    let j = Job::new(model, u, branch);
    let avx2 = avx2 && crate::small::has_avx2();
    batch::run_chunks(exec, &input, out, status, || (), |_, first, o, st| {
        lcaa_block(avx2, &j, &input.as_rows()[first..first + st.len()], o, st)
    })
}

/// LCAA of the six governing lines `J_S` (Eq. 51, moments about B) at `N` poses
/// (row-major `(N, 4)`) → [`LcaaBatch`]. Status as
/// [`line_geometry`]; NaN outputs where not OK.
pub fn lcaa_batch(
    model: &H4Model,
    u: &[Vector3<f64>; 4],
    poses: &[f64],
    branch: &[f64; 4],
    threads: Threads,
) -> Result<LcaaBatch> {
    let n = rows_of("poses", poses, 4)?;
    let mut b = LcaaBatch::alloc(n)?;
    let (v, st) = b.view();
    lcaa_into(&threads.into(), model, u, poses, branch, v, st)?;
    Ok(b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::h4::lines::{governing_lines_of, u_chapter};

    #[test]
    fn line_columns_are_the_columns_of_js() {
        let m = H4Model::chapter_example();
        let g = line_geometry(&m, &u_chapter(), &[1.0, -2.0, -40.0, 0.3], &[1.0; 4]).unwrap();
        assert_eq!(governing_line_columns(&g), crate::h4::lines::columns(&governing_lines_of(&g)));
    }

    #[test]
    fn lines_of_a_known_complex_are_recovered() {
        // complex with axis along d through point a, pitch p: c = d, c̄ = a × d + p d.
        let d = Vector3::new(0.3, -0.4, 0.866).normalize();
        let a = Vector3::new(1.0, 2.0, -0.5);
        let p = 0.7;
        let cb: Vector3<f64> = a.cross(&d) + p * d;
        // lines in the complex: pick a direction l and a point x with cb·l + d·(x × l) = 0
        let mut lines = Vec::new();
        let dirs = [[1.0, 0.0, 0.2], [0.0, 1.0, -0.3], [0.5, 0.5, 1.0], [-1.0, 0.3, 0.1], [0.2, -1.0, 0.4], [0.7, 0.1, -0.6], [0.1, 0.9, 0.9]];
        for (k, dd) in dirs.iter().enumerate() {
            let l = Vector3::new(dd[0], dd[1], dd[2]).normalize();
            // moment lb with l·lb = 0 and cb·l + d·lb = 0: lb = t1 e1 + t2 e2 in l⊥
            let e1 = l.cross(&Vector3::new(0.3, 0.7, 0.1 + k as f64)).normalize();
            let e2 = l.cross(&e1);
            // choose t2 free, solve t1
            let t2 = 0.5 * k as f64 - 1.0;
            let t1 = -(cb.dot(&l) + t2 * d.dot(&e2)) / d.dot(&e1);
            let lb = t1 * e1 + t2 * e2;
            lines.push(Vector6::new(l.x, l.y, l.z, lb.x, lb.y, lb.z));
        }
        let r = lcaa_lines(&lines).unwrap();
        assert!(r.eigenvalue < 1e-20, "{}", r.eigenvalue);
        assert!((r.pitch - p).abs() < 1e-10);
        let s = if d[2] > 0.0 { 1.0 } else { -1.0 };
        for k in 0..3 {
            assert!((r.complex[k] - s * d[k]).abs() < 1e-10);
            assert!((r.complex[k + 3] - s * cb[k]).abs() < 1e-10);
        }
        // axis is a real line through a: moment = a × direction
        let m = a.cross(&Vector3::new(r.axis[0], r.axis[1], r.axis[2]));
        for k in 0..3 {
            assert!((r.axis[k + 3] - m[k]).abs() < 1e-10);
        }
    }

    #[test]
    fn fast_and_iterative_paths_agree() {
        let m = H4Model::chapter_example();
        let u = u_chapter();
        let mut seed = 11u64;
        let mut n_ok = 0;
        for _ in 0..400 {
            let mut r = || {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((seed >> 11) as f64) / ((1u64 << 53) as f64)
            };
            let pose = [-15.0 + 30.0 * r(), -15.0 + 30.0 * r(), -40.0, -3.0 + 6.0 * r()];
            let Ok(g) = crate::h4::lines::line_geometry(&m, &u, &pose, &[1.0; 4]) else { continue };
            let cols = crate::h4::lines::columns(&governing_lines_of(&g));
            let (a, b) = (lcaa_lines_impl(&cols, true).unwrap(), lcaa_lines_impl(&cols, false).unwrap());
            // the batched path's Gram skips the zero directions of the lines at infinity:
            // the same sums (exact zeros left out), the same results
            assert_eq!(lcaa_h4(&cols).unwrap(), a);
            if b.eigenvalues[1] - b.eigenvalues[0] < 1e-4 * b.eigenvalues[2] {
                continue;
            }
            n_ok += 1;
            for k in 0..6 {
                assert!((a.complex[k] - b.complex[k]).abs() < 1e-9 * (1.0 + b.complex[k].abs()), "{:?} {:?}", a, b);
            }
            assert!((a.eigenvalue - b.eigenvalue).abs() <= 1e-8 * b.eigenvalue + 1e-24);
            for k in 0..3 {
                assert!((a.eigenvalues[k] - b.eigenvalues[k]).abs() <= 1e-9 * b.eigenvalues[2]);
            }
        }
        assert!(n_ok > 50);
    }

    #[test]
    fn chapter_architecture_case() {
        // projected Eq. (62) pose (derivation note §4.5): axis (0 0 1 −5.2937 −0.3331 0),
        // pitch −9.4047, σ = 0
        let m = H4Model::chapter_example();
        let out =
            lcaa_batch(&m, &u_chapter(), &[-9.581202, -9.413010, 0.0, -1.507961], &[1.0; 4], Threads::Exactly(1))
                .unwrap();
        assert_eq!(out.status[0], 0);
        assert!((out.pitch[0] + 9.4047).abs() < 2e-4, "{}", out.pitch[0]);
        let printed = [0.0, 0.0, 1.0, -5.2937, -0.3331, 0.0];
        for k in 0..6 {
            assert!((out.axis[k] - printed[k]).abs() < 2e-4, "{k}: {}", out.axis[k]);
        }
        assert!(out.sigma[0] < 1e-4);
    }

    fn lcg(s: &mut u64) -> f64 {
        *s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*s >> 11) as f64) / ((1u64 << 53) as f64)
    }

    /// The chapter robot and one with the rod pairs split differently (E1 = −1, +1, −1, +1).
    fn models() -> [H4Model; 2] {
        let m = H4Model::chapter_example();
        let mut p = m.params();
        p.e1 = [-1.0, 1.0, -1.0, 1.0];
        [m, H4Model::new(p).unwrap()]
    }

    #[test]
    fn h4_schur_is_the_general_schur_complement() {
        // S = C + 4h² [e]× A P⁻¹ B [e]×ᵀ (nacelle frame, module doc of lcaa_fused) against
        // M11 − M12 M22⁻¹ M21 of the six columns of J_S, rotated back to the world frame
        use crate::h4::lcaa_fused::{geometry, schur};
        let mut seed = 21u64;
        for m in models() {
            let u = m.u;
            let k = Ctx::new(&m, &u, &[1.0; 4]);
            let mut n_ok = 0;
            for _ in 0..300 {
                let pose = [-15.0 + 30.0 * lcg(&mut seed), -15.0 + 30.0 * lcg(&mut seed), -50.0 + 20.0 * lcg(&mut seed), -3.0 + 6.0 * lcg(&mut seed)];
                let Ok(g) = line_geometry(&m, &u, &pose, &[1.0; 4]) else { continue };
                let cols = governing_line_columns(&g);
                let (mut m11, mut m12, mut m22) = (Matrix3::zeros(), Matrix3::zeros(), Matrix3::zeros());
                for li in &cols {
                    let l = Vector3::new(li[0], li[1], li[2]);
                    let lb = Vector3::new(li[3], li[4], li[5]);
                    m22 += l * l.transpose();
                    m11 += lb * lb.transpose();
                    m12 += lb * l.transpose();
                }
                let Some(inv) = m22.try_inverse() else { continue };
                let general = m11 - m12 * inv * m12.transpose();
                let geo = geometry::<f64>(&k, pose);
                let sch = schur::<f64>(&k, &geo);
                assert!(geo.ok && sch.ok);
                let [s00, s01, s11, s12, s22] = sch.s;
                let sn = Matrix3::new(s00, s01, 0.0, s01, s11, s12, 0.0, s12, s22);
                let r = Matrix3::new(geo.cs, -geo.sn, 0.0, geo.sn, geo.cs, 0.0, 0.0, 0.0, 1.0);
                let world = r * sn * r.transpose();
                let scale = general.abs().max();
                assert!((world - general).abs().max() <= 1e-11 * scale, "{world} vs {general}");
                // the nacelle-frame rod directions are the world ones turned by −θ
                for i in 0..4 {
                    let si = r * Vector3::new(geo.s[i][0], geo.s[i][1], geo.s[i][2]);
                    assert!((si - g.s[i]).norm() < 1e-14);
                }
                n_ok += 1;
            }
            assert!(n_ok > 100, "{n_ok}");
        }
    }

    #[test]
    fn fused_kernel_agrees_with_the_general_path() {
        let mut seed = 5u64;
        for (m, br) in models().into_iter().zip([[1.0; 4], [1.0, -1.0, 1.0, 1.0]]) {
            let u = m.u;
            let (mut n_fast, mut n_gen) = (0, 0);
            for _ in 0..600 {
                let pose = [-15.0 + 30.0 * lcg(&mut seed), -15.0 + 30.0 * lcg(&mut seed), -50.0 + 20.0 * lcg(&mut seed), -3.0 + 6.0 * lcg(&mut seed)];
                let b = general_pose(&m, &u, &pose, &br);
                let fast = kernel::<f64>(&Ctx::new(&m, &u, &br), pose).ok;
                let a = lcaa_pose(&m, &u, &pose, &br);
                if !fast {
                    // not accepted: the general path itself
                    assert_eq!(a, b);
                    n_gen += 1;
                    continue;
                }
                n_fast += 1;
                // against the iterative eigen-solver of the general path; the closed-form
                // eigenvector (here and in the general fast path) is accurate to about
                // ε |S| / gap
                let (a, b) = (a.unwrap(), b.unwrap());
                let g = line_geometry(&m, &u, &pose, &br).unwrap();
                let it = lcaa_lines_impl(&governing_line_columns(&g), false).unwrap();
                let gap = (it.eigenvalues[1] - it.eigenvalues[0]) / it.eigenvalues[2];
                let tol = 1e-12 + 2e-13 / gap;
                for k in 0..6 {
                    assert!((a.complex[k] - it.complex[k]).abs() < tol * (1.0 + it.complex[k].abs()), "{a:?} {it:?}");
                    assert!((a.axis[k] - it.axis[k]).abs() < tol * (1.0 + it.axis[k].abs()), "{a:?} {it:?}");
                }
                let cbn = (it.complex[3].powi(2) + it.complex[4].powi(2) + it.complex[5].powi(2)).sqrt();
                assert!((a.pitch - it.pitch).abs() < tol * (1.0 + cbn), "{gap:e} {} {} {a:?}", a.pitch, it.pitch);
                assert!((a.eigenvalue - b.eigenvalue).abs() <= 1e-8 * b.eigenvalue + 1e-24, "{a:?} {b:?}");
                for k in 0..3 {
                    assert!((a.eigenvalues[k] - it.eigenvalues[k]).abs() <= 1e-10 * it.eigenvalues[2]);
                }
                assert!(!a.degenerate && !b.degenerate);
            }
            assert!(n_fast > 200 && n_gen > 50, "{n_fast} {n_gen}");
        }
    }

    #[test]
    fn near_singular_eigenvalue_from_the_residuals() {
        // poses approaching the architecture singularity of the chapter (σ → 0): λ of the
        // fused kernel and of the general path agree far below ε·|S|
        let m = H4Model::chapter_example();
        let u = u_chapter();
        let k = Ctx::new(&m, &u, &[1.0; 4]);
        let p0 = [-9.581202, -9.413010, 0.0, -1.507961];
        let mut n = 0;
        for j in 0..8 {
            let d = 10f64.powi(-(j as i32));
            let pose = [p0[0] + d, p0[1] - 0.5 * d, 0.0, p0[3] + 0.3 * d];
            let a = kernel::<f64>(&k, pose);
            let b = general_pose(&m, &u, &pose, &[1.0; 4]).unwrap();
            if !a.ok {
                continue;
            }
            n += 1;
            assert!((a.eigenvalue - b.eigenvalue).abs() <= 1e-6 * b.eigenvalue + 1e-26, "{d}: {} {}", a.eigenvalue, b.eigenvalue);
        }
        assert!(n >= 4, "{n}");
    }

    /// Poses in and out of the workspace with bad ones: non-finite, unreachable, huge θ
    /// (the lanes' sin_cos falls back per lane), x = y = θ = 0 (tied eigenvalues: the
    /// general path), the near-singular chapter pose.
    fn mixed_poses(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        let bad: [[f64; 4]; 8] = [
            [f64::NAN, 0.0, -42.0, 0.0],
            [0.0, 0.0, -42.0, f64::INFINITY],
            [500.0, 0.0, -42.0, 0.0],
            [1.0, 2.0, f64::NEG_INFINITY, 0.1],
            [1.0, -2.0, -40.0, 3.0e7],
            [0.0, 0.0, -42.0, 0.0],
            [-9.581202, -9.413010, 0.0, -1.507961],
            [2.0, 1.0, -42.0, f64::NAN],
        ];
        (0..n)
            .flat_map(|_| {
                let r = lcg(&mut s);
                if r < 0.2 {
                    bad[(lcg(&mut s) * 8.0) as usize % 8]
                } else {
                    [-15.0 + 30.0 * lcg(&mut s), -15.0 + 30.0 * lcg(&mut s), -50.0 + 20.0 * lcg(&mut s), -3.0 + 6.0 * lcg(&mut s)]
                }
            })
            .collect()
    }

    fn run_with(m: &H4Model, poses: &[f64], avx2: bool, threads: Threads) -> LcaaBatch {
        let n = poses.len() / 4;
        let mut b = LcaaBatch::alloc(n).unwrap();
        let (v, st) = b.view();
        lcaa_into_with(&threads.into(), avx2, m, &m.u, poses, &[1.0; 4], v, st).unwrap();
        b
    }

    fn assert_same(a: &LcaaBatch, b: &LcaaBatch) {
        let bits = |v: &Vec<f64>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(a.status, b.status);
        assert_eq!(a.degenerate, b.degenerate);
        for (x, y) in [(&a.complex, &b.complex), (&a.axis, &b.axis), (&a.pitch, &b.pitch), (&a.eigenvalue, &b.eigenvalue), (&a.sigma, &b.sigma), (&a.eigenvalues, &b.eigenvalues)] {
            assert_eq!(bits(x), bits(y));
        }
    }

    #[test]
    fn four_pose_lanes_are_bitwise_the_scalar_path() {
        for m in models() {
            // every tail length, bad poses anywhere in a group of four
            for n in 0..=21 {
                for seed in 0..6 {
                    let poses = mixed_poses(n, 100 * n as u64 + seed);
                    let a = run_with(&m, &poses, true, Threads::Exactly(1));
                    let b = run_with(&m, &poses, false, Threads::Exactly(1));
                    assert_same(&a, &b);
                    // and the scalar path is lcaa_pose row by row
                    for r in 0..n {
                        let p: [f64; 4] = poses[4 * r..4 * r + 4].try_into().unwrap();
                        match lcaa_pose(&m, &m.u, &p, &[1.0; 4]) {
                            Ok(l) => {
                                assert_eq!(b.status[r], 0);
                                assert_eq!(b.complex[6 * r..6 * r + 6].iter().map(|x| x.to_bits()).collect::<Vec<_>>(), l.complex.map(f64::to_bits));
                                assert_eq!(b.eigenvalue[r].to_bits(), l.eigenvalue.to_bits());
                            }
                            Err(st) => assert_eq!(b.status[r], st.code()),
                        }
                    }
                }
            }
            // groups with every pattern of accepted / rejected lanes
            let good = [3.0, -2.0, -42.0, 0.4];
            let bad = [500.0, 0.0, -42.0, 0.0];
            for mask in 0..16u32 {
                let poses: Vec<f64> = (0..4).flat_map(|l| if mask & (1 << l) != 0 { bad } else { good }).collect();
                let a = run_with(&m, &poses, true, Threads::Exactly(1));
                assert_same(&a, &run_with(&m, &poses, false, Threads::Exactly(1)));
                assert_eq!(a.status.iter().filter(|&&s| s == Status::Unreachable.code()).count(), mask.count_ones() as usize);
            }
        }
    }

    #[test]
    fn serial_and_parallel_agree_bitwise() {
        let m = H4Model::chapter_example();
        let poses = mixed_poses(3 * crate::batch::CHUNK + 7, 9);
        let a = run_with(&m, &poses, true, Threads::Exactly(1));
        assert_same(&a, &run_with(&m, &poses, true, Threads::Exactly(2)));
        assert_same(&a, &lcaa_batch(&m, &m.u, &poses, &[1.0; 4], Threads::All).unwrap());
        let n_ok = a.status.iter().filter(|&&s| s == 0).count();
        assert!(n_ok > 300, "{n_ok}");
    }
}
