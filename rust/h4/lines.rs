//! H4 line geometry and singularity analysis (chapter §4, Eqs. 43-57, 64).
//!
//! Conventions (`CONVENTIONS.md`, `docs/derivations/singularity.md` §4):
//! - Plücker lines / wrenches `L = (l; l̄)` = (direction; moment about the nacelle centre
//!   `B = (x, y, z)`). A twist is `(ω; v_B)`; line and twist are reciprocal when
//!   `l·v_B + l̄·ω = 0` (Eq. 45).
//! - Governing lines `J_S` (Eq. 51), six columns: `[S_i; BC_i × S_i]` for the four rod
//!   forces (`S_i` the unit vector from `B_i` towards `A_i`, `BC_i = h E1i (cos θ, sin θ, 0)`
//!   the vector from B to the revolute centre `C_k` of chain i: k = 1 for chains 1-2, k = 2
//!   for chains 3-4 with the chapter's E1) and `[0; S_C1]`, `[0; S_C2]` for the constraint
//!   moments, with `S_ni = unit(A_iB_i × u_i)` and `S_C1 = unit((S_n1 × S_n2) × v)`,
//!   `S_C2 = unit((S_n3 × S_n4) × v)` (Eqs. 48-49). `u_i = B_i1B_i2` are the directions of
//!   the short sides of the parallelograms (constant: the lateral bars only translate);
//!   [`U_CHAPTER`] holds the chapter's printed values.
//! - `J_S` does not depend on z (vertical rails, moments about B).
//!
//! Closed forms (derivation note §4.2-4.3), used instead of 6 × 6 factorisations:
//! - `det J_S = [(S_C1 × S_C2)·v] · [((S_1 × S_2) × (S_3 × S_4))·((C2 − C1) × v)]`
//!   = constraint factor (Eqs. 57, 64) × parallel factor (zero iff `J⁻¹` of Eq. 35 is
//!   singular, Type-II singularity of the 4-DOF robot);
//! - rank `J_S[:, :4] < 4` iff `(C2 − C1)·(S_1 × S_2) = 0` and `(C1 − C2)·(S_3 × S_4) = 0`
//!   (two planar pencils sharing the line C1C2: Grassmann condition 3b).

use super::model::H4Model;
use crate::batch::{self, rows_of, Done, Exec, Fixed, Threads};
use crate::status::Status;
use crate::Result;
use nalgebra::{Matrix6, Matrix6x4, Vector3, Vector6};

/// The chapter's rod-pair directions `u_i = B_i1B_i2` (§3.2.2, printed as the columns of
/// `[[-1, 1, 1, 0], [1, 1, 0, -1], [0, 0, 0, 0]]`), normalised (only directions matter).
pub fn u_chapter() -> [Vector3<f64>; 4] {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    [Vector3::new(-s, s, 0.0), Vector3::new(s, s, 0.0), Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, -1.0, 0.0)]
}

/// Same as [`u_chapter`], as plain arrays.
pub const U_CHAPTER: [[f64; 3]; 4] = [
    [-std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::FRAC_1_SQRT_2, 0.0],
    [std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::FRAC_1_SQRT_2, 0.0],
    [1.0, 0.0, 0.0],
    [0.0, -1.0, 0.0],
];

/// Relative threshold under which a direction counts as undefined (zero vector).
pub const ZERO_RTOL: f64 = 1e-12;

/// Points and directions of one pose entering `J_S`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct H4LineGeometry {
    /// Actuator positions (Eq. 11).
    pub q: [f64; 4],
    /// Unit vectors `S_i` from `B_i` towards `A_i`.
    pub s: [Vector3<f64>; 4],
    /// `BC_i`: from the nacelle centre B to the revolute centre of chain i.
    pub bc: [Vector3<f64>; 4],
    /// `(S_n1 × S_n2) × v` and `(S_n3 × S_n4) × v` before normalisation.
    pub c_raw: [Vector3<f64>; 2],
    /// `S_C1`, `S_C2` (unit; NaN when undefined).
    pub sc: [Vector3<f64>; 2],
}

/// Line geometry of one pose (branch per chain, ±1, Eq. 11). Errors as a status:
/// [`Status::InvalidInput`] (non-finite pose), [`Status::Unreachable`] (a chain cannot
/// reach), [`Status::Singular`] (`S_C1` or `S_C2` undefined: `S_n1 × S_n2 ∥ v`, or a
/// parallelogram plane degenerate).
pub fn line_geometry(
    model: &H4Model,
    u: &[Vector3<f64>; 4],
    pose: &[f64; 4],
    branch: &[f64; 4],
) -> std::result::Result<H4LineGeometry, Status> {
    // the inverse kinematics fused in (the expressions of `inverse_kinematics` and
    // `ball_joint`, bitwise, with one sin_cos and each ball joint computed once)
    if pose.iter().any(|v| !v.is_finite()) {
        return Err(Status::InvalidInput);
    }
    let (sn_t, cs_t) = pose[3].sin_cos();
    let ball = |i: usize| {
        Vector3::new(
            pose[0] + model.h * model.e1[i] * cs_t,
            pose[1] + model.h * model.e1[i] * sn_t + model.d * model.e2[i],
            pose[2],
        )
    };
    let bj = [ball(0), ball(1), ball(2), ball(3)];
    let mut q = [0.0; 4];
    for i in 0..4 {
        let d = bj[i] - model.rail_origins[i];
        let dz = d.dot(&model.rail_dirs[i]);
        let disc = dz * dz + model.rod_lengths[i] * model.rod_lengths[i] - d.norm_squared();
        if !(disc >= 0.0 && disc.is_finite()) {
            return Err(Status::Unreachable);
        }
        q[i] = dz + branch[i] * disc.sqrt();
    }
    let v = Vector3::z();
    let mut s = [Vector3::zeros(); 4];
    let mut bc = [Vector3::zeros(); 4];
    let mut sn = [Vector3::zeros(); 4];
    let mut singular = false;
    for i in 0..4 {
        let a = model.rail_origins[i] + q[i] * model.rail_dirs[i];
        let ab = bj[i] - a;
        let m = ab.norm();
        if !(m > 0.0) {
            return Err(Status::Singular);
        }
        s[i] = -ab / m;
        bc[i] = Vector3::new(model.h * model.e1[i] * cs_t, model.h * model.e1[i] * sn_t, 0.0);
        let w = ab.cross(&u[i]);
        let wn = w.norm();
        if !(wn > ZERO_RTOL * m) {
            singular = true;
        }
        sn[i] = w / wn;
    }
    let c_raw = [sn[0].cross(&sn[1]).cross(&v), sn[2].cross(&sn[3]).cross(&v)];
    let mut sc = [Vector3::repeat(f64::NAN); 2];
    for k in 0..2 {
        let n = c_raw[k].norm();
        if n > ZERO_RTOL && !singular {
            sc[k] = c_raw[k] / n;
        } else {
            singular = true;
        }
    }
    if singular {
        return Err(Status::Singular);
    }
    Ok(H4LineGeometry { q, s, bc, c_raw, sc })
}

/// The governing-line matrix `J_S` (Eq. 51), columns `[S_i; BC_i × S_i]`, `[0; S_C1]`,
/// `[0; S_C2]` (moments about B), so that `J_S [f; m_C] = [F_e; M_e]` (Eq. 52).
pub fn governing_lines_of(g: &H4LineGeometry) -> Matrix6<f64> {
    let mut js = Matrix6::zeros();
    for i in 0..4 {
        let m = g.bc[i].cross(&g.s[i]);
        for r in 0..3 {
            js[(r, i)] = g.s[i][r];
            js[(r + 3, i)] = m[r];
        }
    }
    for k in 0..2 {
        for r in 0..3 {
            js[(r + 3, 4 + k)] = g.sc[k][r];
        }
    }
    js
}

/// Klein-quadric form `l1 l4 + l2 l5 + l3 l6` of each column (Eq. 53): zero for real lines.
pub fn klein_form(js: &Matrix6<f64>) -> [f64; 6] {
    let mut out = [0.0; 6];
    for (k, o) in out.iter_mut().enumerate() {
        *o = js[(0, k)] * js[(3, k)] + js[(1, k)] * js[(4, k)] + js[(2, k)] * js[(5, k)];
    }
    out
}

/// Grassmann classification of four lines (chapter §4.1.2/4.3, after Merlet 2006).
#[repr(u8)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineCondition {
    /// The lines are linearly independent (no architecture singularity).
    Full = 0,
    /// Rank 3, no pair meets: a regulus (condition 3a).
    Regulus3a = 1,
    /// Rank 3, two planar pencils with a common line (condition 3b, the chapter's Type II).
    Pencils3b = 2,
    /// Rank 3, all lines through one point (condition 3c, the chapter's Type I).
    Concurrent3c = 3,
    /// Rank 3, all lines coplanar (condition 3d).
    Coplanar3d = 4,
    /// Rank ≤ 2 (a pencil or coincident lines).
    RankLe2 = 5,
}

/// Architecture-singularity analysis of the first four columns of `J_S`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArchitectureInfo {
    /// Singular values of `J_S[:, :4]`, descending.
    pub singular_values: [f64; 4],
    /// Numerical rank (relative threshold `rank_rtol`).
    pub rank: usize,
    /// Grassmann condition.
    pub condition: LineCondition,
}

/// Classify four Plücker lines (unit directions) by rank and pairwise intersection.
/// `rank_rtol` is relative to the largest singular value; `meet_atol` is in length units
/// (two lines meet when their reciprocal product `l_a·l̄_b + l_b·l̄_a` is below it; parallel
/// lines meet at infinity and count).
pub fn classify_four_lines(lines: &Matrix6x4<f64>, rank_rtol: f64, meet_atol: f64) -> ArchitectureInfo {
    let svals = match lines.try_svd(false, false, f64::EPSILON, crate::small::SVD_MAX_ITER) {
        Some(d) => d.singular_values,
        None => nalgebra::Vector4::repeat(f64::NAN),
    };
    let mut sv = [0.0; 4];
    for (k, s) in svals.iter().enumerate().take(4) {
        sv[k] = *s;
    }
    sv.sort_by(|a, b| b.partial_cmp(a).unwrap_or(std::cmp::Ordering::Equal));
    let rank = sv.iter().filter(|&&s| s > rank_rtol * sv[0]).count();
    let col = |k: usize| -> (Vector3<f64>, Vector3<f64>) {
        (
            Vector3::new(lines[(0, k)], lines[(1, k)], lines[(2, k)]),
            Vector3::new(lines[(3, k)], lines[(4, k)], lines[(5, k)]),
        )
    };
    let condition = if rank == 4 {
        LineCondition::Full
    } else if rank == 3 {
        let mut n_pairs = 0;
        for a in 0..4 {
            for b in (a + 1)..4 {
                let (la, ma) = col(a);
                let (lb, mb) = col(b);
                if (la.dot(&mb) + lb.dot(&ma)).abs() <= meet_atol {
                    n_pairs += 1;
                }
            }
        }
        if n_pairs == 6 {
            // concurrent (common point, or common direction = point at infinity) or coplanar
            let (l0, _) = col(0);
            let parallel = (0..4).all(|k| l0.cross(&col(k).0).norm() <= 1e-8);
            if parallel {
                LineCondition::Concurrent3c
            } else {
                // least-squares point X with X × l_k = m_k
                let mut a = nalgebra::SMatrix::<f64, 12, 3>::zeros();
                let mut rhs = nalgebra::SVector::<f64, 12>::zeros();
                for k in 0..4 {
                    let (l, m) = col(k);
                    let sk = -l.cross_matrix();
                    for r in 0..3 {
                        for c in 0..3 {
                            a[(3 * k + r, c)] = sk[(r, c)];
                        }
                        rhs[3 * k + r] = m[r];
                    }
                }
                let x = match a.try_svd(true, true, f64::EPSILON, crate::small::SVD_MAX_ITER) {
                    Some(d) => d.solve(&rhs, 1e-14),
                    None => Err("SVD did not converge"),
                };
                let resid = match x {
                    Ok(x) => (a * x - rhs).norm(),
                    Err(_) => f64::INFINITY,
                };
                if resid <= meet_atol * 4.0 {
                    LineCondition::Concurrent3c
                } else {
                    LineCondition::Coplanar3d
                }
            }
        } else if n_pairs > 0 {
            LineCondition::Pencils3b
        } else {
            LineCondition::Regulus3a
        }
    } else {
        LineCondition::RankLe2
    };
    ArchitectureInfo { singular_values: sv, rank, condition }
}

/// Default relative rank threshold of the architecture classification.
pub const RANK_RTOL: f64 = 1e-8;
/// Default intersection tolerance (length units) of the classification.
pub const MEET_ATOL: f64 = 1e-8;

/// Singularity measures of one pose (derivation note §4.2-4.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct H4Singularities {
    /// `det J_S` = `constraint · parallel` (closed form, exact identity).
    pub det: f64,
    /// Constraint factor `(S_C1 × S_C2)·v` (Eqs. 57, 64); zero at constraint singularities.
    pub constraint: f64,
    /// Smooth unnormalised `(c1 × c2)·v` with `c_k` before normalisation (root-finding).
    pub constraint_raw: f64,
    /// `|c1|`, `|c2|` (S_C undefined where one vanishes).
    pub c_norms: [f64; 2],
    /// Parallel factor `((S_1 × S_2) × (S_3 × S_4))·((C2 − C1) × v)`: zero iff `J⁻¹`
    /// (Eq. 35) is singular.
    pub parallel: f64,
    /// Architecture conditions `[(C2 − C1)·(S_1 × S_2), (C1 − C2)·(S_3 × S_4)]`.
    pub architecture: [f64; 2],
    /// `cos θ_i = z_i·S_i`, the diagonal of `J_P` (Eqs. 54-56); zero = serial singularity.
    pub serial: [f64; 4],
    /// Grassmann analysis of `J_S[:, :4]`.
    pub arch: ArchitectureInfo,
    /// Largest |Klein form| over the six columns (Eq. 53; ~1e-16 for real lines).
    pub klein_max: f64,
}

/// All singularity measures of one pose from its line geometry. With `classify = false`
/// the SVD-based Grassmann analysis is skipped (its fields are NaN / [`LineCondition::Full`]
/// with rank 0) — the cheap path for dense scans of the closed-form factors.
pub fn singularities_of(
    model: &H4Model,
    g: &H4LineGeometry,
    rank_rtol: f64,
    meet_atol: f64,
    classify: bool,
) -> H4Singularities {
    let v = Vector3::z();
    let constraint = g.sc[0].cross(&g.sc[1]).dot(&v);
    let constraint_raw = g.c_raw[0].cross(&g.c_raw[1]).dot(&v);
    let n12 = g.s[0].cross(&g.s[1]);
    let n34 = g.s[2].cross(&g.s[3]);
    let c21 = g.bc[2] - g.bc[0]; // C2 − C1 (C_k = B + BC_k)
    let parallel = n12.cross(&n34).dot(&c21.cross(&v));
    let architecture = [c21.dot(&n12), -c21.dot(&n34)];
    let mut serial = [0.0; 4];
    for i in 0..4 {
        serial[i] = model.rail_dirs[i].dot(&g.s[i]);
    }
    let js = governing_lines_of(g);
    let arch = if classify {
        let four: Matrix6x4<f64> = js.fixed_columns::<4>(0).into_owned();
        classify_four_lines(&four, rank_rtol, meet_atol)
    } else {
        ArchitectureInfo { singular_values: [f64::NAN; 4], rank: 0, condition: LineCondition::Full }
    };
    let klein_max = klein_form(&js).iter().fold(0.0f64, |a, b| a.max(b.abs()));
    H4Singularities {
        det: constraint * parallel,
        constraint,
        constraint_raw,
        c_norms: [g.c_raw[0].norm(), g.c_raw[1].norm()],
        parallel,
        architecture,
        serial,
        arch,
        klein_max,
    }
}

crate::row_outputs! {
    /// Output of [`governing_lines_into`].
    pub struct LinesOut / LinesBatch () {
        /// (N, 6, 6) `J_S` row-major (NaN where not OK).
        lines: f64 = [6, 6],
    }
}

crate::row_outputs! {
    /// Output of [`singularities_into`] (NaN / −1 / 255 where not OK; with
    /// `classify = false` the SVD outputs `rod_singular_values`, `rank`, `condition`,
    /// `rank_ratio` are NaN / −1 / 255).
    pub struct SingOut / SingBatch () {
        /// (N,) `det J_S`.
        det: f64 = [],
        /// (N,) normalised constraint measure.
        constraint: f64 = [],
        /// (N,) raw constraint measure.
        constraint_raw: f64 = [],
        /// (N, 2) |c1|, |c2|.
        c_norms: f64 = [2],
        /// (N,) parallel-singularity measure.
        parallel: f64 = [],
        /// (N, 2) architecture measures.
        architecture: f64 = [2],
        /// (N, 4) serial measures (cos of the rod angles).
        serial: f64 = [4],
        /// (N, 4) singular values of `J_S[:, :4]`, descending.
        rod_singular_values: f64 = [4],
        /// (N,) rank of the four rod lines (−1 = not classified).
        rank: i64 = [],
        /// (N,) [`LineCondition`] code (255 = not classified).
        condition: u8 = [],
        /// (N,) largest Klein-form value.
        klein_max: f64 = [],
        /// (N,) sv4 / sv1.
        rank_ratio: f64 = [],
    }
}

/// No condition code (unclassified or failed row) in [`SingOut::condition`].
pub const NO_CONDITION: u8 = 255;

/// `J_S` of `(N, 4)` poses into caller buffers (see [`governing_lines_batch`]).
pub fn governing_lines_into(
    exec: &Exec<'_>,
    model: &H4Model,
    u: &[Vector3<f64>; 4],
    poses: &[f64],
    branch: &[f64; 4],
    out: LinesOut<'_>,
    status: &mut [u8],
) -> Result<Done> {
    let input = Fixed::<4>::new("poses", poses)?;
    batch::run(exec, &input, out, status, || (), |_, p, mut o| match line_geometry(model, u, p, branch) {
        Ok(g) => {
            let js = governing_lines_of(&g);
            for i in 0..6 {
                for k in 0..6 {
                    o.lines[6 * i + k] = js[(i, k)];
                }
            }
            Status::Ok
        }
        Err(st) => {
            o.lines.fill(f64::NAN);
            st
        }
    })
}

/// `J_S` of `N` poses (row-major `(N, 4)`) → `((N, 6, 6) row-major, (N,) status)`; NaN
/// where the status is not OK (see [`line_geometry`]).
pub fn governing_lines_batch(
    model: &H4Model,
    u: &[Vector3<f64>; 4],
    poses: &[f64],
    branch: &[f64; 4],
    threads: Threads,
) -> Result<(Vec<f64>, Vec<u8>)> {
    let n = rows_of("poses", poses, 4)?;
    let mut b = LinesBatch::alloc(n)?;
    let (v, st) = b.view();
    governing_lines_into(&threads.into(), model, u, poses, branch, v, st)?;
    Ok((b.lines, b.status))
}

/// Singularity measures of `(N, 4)` poses into caller buffers (see
/// [`singularities_batch`]).
#[allow(clippy::too_many_arguments)]
pub fn singularities_into(
    exec: &Exec<'_>,
    model: &H4Model,
    u: &[Vector3<f64>; 4],
    poses: &[f64],
    branch: &[f64; 4],
    rank_rtol: f64,
    meet_atol: f64,
    classify: bool,
    out: SingOut<'_>,
    status: &mut [u8],
) -> Result<Done> {
    let input = Fixed::<4>::new("poses", poses)?;
    batch::run(exec, &input, out, status, || (), |_, p, mut o| match line_geometry(model, u, p, branch) {
        Ok(g) => {
            let s = singularities_of(model, &g, rank_rtol, meet_atol, classify);
            o.det[0] = s.det;
            o.constraint[0] = s.constraint;
            o.constraint_raw[0] = s.constraint_raw;
            o.c_norms.copy_from_slice(&s.c_norms);
            o.parallel[0] = s.parallel;
            o.architecture.copy_from_slice(&s.architecture);
            o.serial.copy_from_slice(&s.serial);
            o.klein_max[0] = s.klein_max;
            o.rod_singular_values.copy_from_slice(&s.arch.singular_values);
            o.rank_ratio[0] = s.arch.singular_values[3] / s.arch.singular_values[0];
            o.rank[0] = if classify { s.arch.rank as i64 } else { -1 };
            o.condition[0] = if classify { s.arch.condition as u8 } else { NO_CONDITION };
            Status::Ok
        }
        Err(st) => {
            for c in [&mut o.det, &mut o.constraint, &mut o.constraint_raw, &mut o.c_norms, &mut o.parallel, &mut o.architecture,
                      &mut o.serial, &mut o.rod_singular_values, &mut o.klein_max, &mut o.rank_ratio] {
                c.fill(f64::NAN);
            }
            o.rank[0] = -1;
            o.condition[0] = NO_CONDITION;
            st
        }
    })
}

/// Singularity measures of `N` poses (see [`SingOut`] and [`singularities_into`]).
#[allow(clippy::too_many_arguments)]
pub fn singularities_batch(
    model: &H4Model,
    u: &[Vector3<f64>; 4],
    poses: &[f64],
    branch: &[f64; 4],
    rank_rtol: f64,
    meet_atol: f64,
    classify: bool,
    threads: Threads,
) -> Result<SingBatch> {
    let n = rows_of("poses", poses, 4)?;
    let mut b = SingBatch::alloc(n)?;
    let (v, st) = b.view();
    singularities_into(&threads.into(), model, u, poses, branch, rank_rtol, meet_atol, classify, v, st)?;
    Ok(b)
}

/// Lines as columns → [`Vector6`] list (helper for the LCAA).
pub fn columns(js: &Matrix6<f64>) -> [Vector6<f64>; 6] {
    let mut out = [Vector6::zeros(); 6];
    for (k, o) in out.iter_mut().enumerate() {
        *o = js.column(k).into_owned();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const UP: [f64; 4] = [1.0; 4];

    #[test]
    fn chapter_constraint_directions_and_det_identity() {
        let m = H4Model::chapter_example();
        let u = u_chapter();
        // Eq. (63) pose, projected (derivation note §4.5): S_C1 = −S_C2 = [0.3599 −0.9330 0]
        let pose = [-3.668294, 3.370883, 0.0, -2.390462];
        let g = line_geometry(&m, &u, &pose, &UP).unwrap();
        assert!((g.sc[0] - Vector3::new(0.3599, -0.9330, 0.0)).norm() < 1e-4);
        assert!((g.sc[1] + Vector3::new(0.3599, -0.9330, 0.0)).norm() < 1e-4);
        // det J_S closed form against nalgebra's LU determinant, at a generic pose
        let pose = [2.0, -3.0, -40.0, 0.4];
        let g = line_geometry(&m, &u, &pose, &UP).unwrap();
        let js = governing_lines_of(&g);
        let s = singularities_of(&m, &g, RANK_RTOL, MEET_ATOL, true);
        assert!((s.det - js.determinant()).abs() < 1e-12 * (1.0 + s.det.abs()));
        assert!(s.klein_max < 1e-13);
        assert_eq!(s.arch.condition, LineCondition::Full);
    }

    #[test]
    fn classification_of_known_line_sets() {
        let line = |p: Vector3<f64>, d: Vector3<f64>| {
            let d = d.normalize();
            let m = p.cross(&d);
            Vector6::new(d.x, d.y, d.z, m.x, m.y, m.z)
        };
        let mk = |ls: [Vector6<f64>; 4]| Matrix6x4::from_columns(&ls);
        let o = Vector3::new(1.0, 2.0, 3.0);
        // bundle through one point: only rank 3 if the directions are coplanar? no: 4 lines
        // through a point span a rank-3 set always (3-D space of directions).
        let bundle = mk([
            line(o, Vector3::new(1.0, 0.0, 0.0)),
            line(o, Vector3::new(0.0, 1.0, 0.0)),
            line(o, Vector3::new(0.0, 0.0, 1.0)),
            line(o, Vector3::new(1.0, 1.0, 1.0)),
        ]);
        assert_eq!(classify_four_lines(&bundle, RANK_RTOL, MEET_ATOL).condition, LineCondition::Concurrent3c);
        // planar field z = 0
        let z0 = |x: f64, y: f64| Vector3::new(x, y, 0.0);
        let plane = mk([
            line(z0(0.0, 0.0), Vector3::new(1.0, 0.0, 0.0)),
            line(z0(0.0, 1.0), Vector3::new(1.0, 2.0, 0.0)),
            line(z0(3.0, 0.0), Vector3::new(0.0, 1.0, 0.0)),
            line(z0(-1.0, 2.0), Vector3::new(1.0, -1.0, 0.0)),
        ]);
        assert_eq!(classify_four_lines(&plane, RANK_RTOL, MEET_ATOL).condition, LineCondition::Coplanar3d);
        // regulus: one ruling of the hyperboloid x² + y² − z² = 1: lines through
        // (cos t, sin t, 0) with direction (−sin t, cos t, 1)
        let rul = |t: f64| line(Vector3::new(t.cos(), t.sin(), 0.0), Vector3::new(-t.sin(), t.cos(), 1.0));
        let reg = mk([rul(0.0), rul(1.0), rul(2.5), rul(4.0)]);
        assert_eq!(classify_four_lines(&reg, RANK_RTOL, MEET_ATOL).condition, LineCondition::Regulus3a);
        // generic lines: full rank
        let gen = mk([
            line(Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.2, 0.0)),
            line(Vector3::new(1.0, 0.0, 0.5), Vector3::new(0.0, 1.0, 0.3)),
            line(Vector3::new(0.0, 2.0, 0.0), Vector3::new(0.3, 0.0, 1.0)),
            line(Vector3::new(-1.0, 1.0, 2.0), Vector3::new(1.0, 1.0, 1.0)),
        ]);
        assert_eq!(classify_four_lines(&gen, RANK_RTOL, MEET_ATOL).condition, LineCondition::Full);
    }

    #[test]
    fn bad_poses_give_a_status() {
        let m = H4Model::chapter_example();
        let u = u_chapter();
        assert_eq!(line_geometry(&m, &u, &[500.0, 0.0, -42.0, 0.0], &UP).unwrap_err(), Status::Unreachable);
        assert_eq!(line_geometry(&m, &u, &[f64::NAN, 0.0, -42.0, 0.0], &UP).unwrap_err(), Status::InvalidInput);
    }

    #[test]
    fn fused_ik_is_the_inverse_kinematics() {
        // line_geometry computes the IK itself (one sin_cos): the same q, bitwise, and
        // UNREACHABLE exactly where inverse_kinematics reports it
        use crate::h4::kinematics::inverse_kinematics;
        let m = H4Model::chapter_example();
        let u = u_chapter();
        let mut s = 3u64;
        let (mut n_ok, mut n_unreach) = (0, 0);
        for k in 0..600 {
            let mut r = || {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((s >> 11) as f64) / ((1u64 << 53) as f64)
            };
            // half inside the workspace, half mostly beyond it
            let w = if k % 2 == 0 { 15.0 } else { 60.0 };
            let pose = [w * (2.0 * r() - 1.0), w * (2.0 * r() - 1.0), -42.0 + 5.0 * (2.0 * r() - 1.0), -3.0 + 6.0 * r()];
            let br = [if r() < 0.5 { 1.0 } else { -1.0 }, 1.0, -1.0, 1.0];
            let ik = inverse_kinematics(&m, &pose, &br);
            match line_geometry(&m, &u, &pose, &br) {
                Ok(g) => {
                    assert_eq!(ik.status, Status::Ok);
                    assert_eq!(g.q.map(f64::to_bits), ik.q.map(f64::to_bits));
                    n_ok += 1;
                }
                Err(Status::Unreachable) => {
                    assert_eq!(ik.status, Status::Unreachable);
                    n_unreach += 1;
                }
                Err(st) => assert_eq!((st, ik.status), (Status::Singular, Status::Ok)),
            }
        }
        assert!(n_ok > 50 && n_unreach > 50, "{n_ok} {n_unreach}");
    }

    #[test]
    fn batch_threads_agree_bitwise() {
        let m = H4Model::chapter_example();
        let u = u_chapter();
        let mut s = 7u64;
        let poses: Vec<f64> = (0..4 * 700)
            .map(|k| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let r = ((s >> 11) as f64) / ((1u64 << 53) as f64);
                match k % 4 {
                    2 => -60.0 + 40.0 * r,
                    3 => -3.0 + 6.0 * r,
                    _ => -20.0 + 40.0 * r,
                }
            })
            .collect();
        let a = singularities_batch(&m, &u, &poses, &UP, RANK_RTOL, MEET_ATOL, true, Threads::Exactly(1)).unwrap();
        let b = singularities_batch(&m, &u, &poses, &UP, RANK_RTOL, MEET_ATOL, true, Threads::Exactly(2)).unwrap();
        assert_eq!(a.status, b.status);
        let bits = |v: &Vec<f64>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for (x, y) in [(&a.det, &b.det), (&a.constraint, &b.constraint), (&a.serial, &b.serial), (&a.rod_singular_values, &b.rod_singular_values), (&a.rank_ratio, &b.rank_ratio)] {
            assert_eq!(bits(x), bits(y));
        }
        assert_eq!((&a.rank, &a.condition), (&b.rank, &b.condition));
    }
}
