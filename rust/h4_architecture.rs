//! H4 architecture conditions (chapter §2.1.2, Eqs. 2-6 and the equivalent Eq. 57) and
//! physical limits (§5: actuator stroke, ball-joint cones, interference of rods,
//! parallelograms, rails and nacelle bars), batched over `(N, 4)` poses.
//!
//! Conventions: [`crate::conventions`] / `CONVENTIONS.md` (pose `[x, y, z, θ]`, Eq. 12
//! ball joints, `A_i = P_i + q_i z_i`). The formulas follow the pure-numpy reference
//! `tests/reference/h4_architecture.py` exactly (same exclusion rules, same margin
//! definitions, same tolerances); the derivations are in
//! `docs/derivations/h4_architecture.md`.
//!
//! Only the articulated nacelle of Eq. (12) is modelled here (the rigid nacelle of Fig. 7
//! lives in the reference only).

use crate::batch::{self, rows_of, Done, Exec, Fixed, Threads};
use crate::error::{check_finite, Error, Result};
use crate::h4::kinematics::{ball_joint, inverse_kinematics};
use crate::h4::H4Model;
use crate::status::Status;
use nalgebra::Vector3;

type V3 = Vector3<f64>;

// ----------------------------------------------------------------------------------------
// geometry primitives
// ----------------------------------------------------------------------------------------

/// Minimum distance between segments `[p1, q1]` and `[p2, q2]` in closed form (Ericson,
/// *Real-Time Collision Detection* §5.1.9): the unconstrained stationary point, clamp s,
/// recompute t, clamp t and recompute s. Parallel segments (`a e − b² ≤ 1e-12 a e`) take
/// s = 0; a segment with `|d|² ≤ 1e-24·scale²` is a point. Returns `(distance, s, t)`.
#[inline]
pub fn segment_distance(p1: &V3, q1: &V3, p2: &V3, q2: &V3) -> (f64, f64, f64) {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.dot(&d1);
    let e = d2.dot(&d2);
    let f = d2.dot(&r);
    let c = d1.dot(&r);
    let b = d1.dot(&d2);
    let scale2 = a.max(e).max(r.dot(&r));
    let pa = a <= 1e-24 * scale2;
    let pe = e <= 1e-24 * scale2;
    let a_s = if pa { 1.0 } else { a };
    let e_s = if pe { 1.0 } else { e };
    let denom = a * e - b * b;
    let par = denom <= 1e-12 * a_s * e_s;
    let cl = |x: f64| x.clamp(0.0, 1.0);
    let mut s = if par { 0.0 } else { cl((b * f - c * e) / denom) };
    let mut t = (b * s + f) / e_s;
    if t < 0.0 {
        s = cl(-c / a_s);
    } else if t > 1.0 {
        s = cl((b - c) / a_s);
    }
    t = cl(t);
    if pe && !pa {
        s = cl(-c / a_s);
    }
    if pe {
        t = 0.0;
    }
    if pa && !pe {
        t = cl(f / e_s);
    }
    if pa {
        s = 0.0;
    }
    let c1 = p1 + s * d1;
    let c2 = p2 + t * d2;
    ((c1 - c2).norm(), s, t)
}

/// Distance from point `x` to segment `[p, q]` (projection clamped to [0, 1]).
#[inline]
pub fn point_segment_distance(x: &V3, p: &V3, q: &V3) -> f64 {
    let d = q - p;
    let dd = d.dot(&d);
    let t = ((x - p).dot(&d) / if dd > 0.0 { dd } else { 1.0 }).clamp(0.0, 1.0);
    (x - p - t * d).norm()
}

/// Does segment `[p, q]` cross the parallelogram `o + α e1 + β e2` (α, β ∈ [0, 1])?
/// Cramer's rule on `o + α e1 + β e2 = p + t (q − p)`; a hit needs α, β, t ∈ [0, 1] and
/// `|det| > 1e-12 |e1||e2||q − p|` (coplanar cases are no hit: distances cover them).
#[inline]
pub fn segment_parallelogram_hit(p: &V3, q: &V3, o: &V3, e1: &V3, e2: &V3) -> bool {
    let dq = p - q;
    let rhs = p - o;
    let e2xdq = e2.cross(&dq);
    let det = e1.dot(&e2xdq);
    let scale = e1.norm() * e2.norm() * dq.norm();
    if !(det.abs() > 1e-12 * if scale > 0.0 { scale } else { 1.0 }) {
        return false;
    }
    let a = rhs.dot(&e2xdq) / det;
    let b = e1.dot(&rhs.cross(&dq)) / det;
    let t = e1.dot(&e2.cross(&rhs)) / det;
    (0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b) && (0.0..=1.0).contains(&t)
}

/// Distance from `x` to the filled parallelogram `o + α e1 + β e2`.
#[inline]
pub fn point_parallelogram_distance(x: &V3, o: &V3, e1: &V3, e2: &V3) -> f64 {
    let g11 = e1.dot(e1);
    let g12 = e1.dot(e2);
    let g22 = e2.dot(e2);
    let r = x - o;
    let r1 = r.dot(e1);
    let r2 = r.dot(e2);
    let det = g11 * g22 - g12 * g12;
    let ok = det > 1e-24 * (g11 * g22).max(1e-300);
    let ds = if ok { det } else { 1.0 };
    let a = (g22 * r1 - g12 * r2) / ds;
    let b = (g11 * r2 - g12 * r1) / ds;
    let inside = ok && (0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b);
    let oe1 = o + e1;
    let oe2 = o + e2;
    let oee = o + e1 + e2;
    let dedge = point_segment_distance(x, o, &oe1)
        .min(point_segment_distance(x, o, &oe2))
        .min(point_segment_distance(x, &oe1, &oee))
        .min(point_segment_distance(x, &oe2, &oee));
    if inside {
        (r - a * e1 - b * e2).norm().min(dedge)
    } else {
        dedge
    }
}

/// Distance between two filled parallelograms `(o, e, f)`: 0 when they cross (an edge of
/// one pierces the other), else the minimum of the 16 edge–edge and 8 vertex–face
/// distances. Returns `(distance, crossing)`.
pub fn parallelogram_distance(o1: &V3, e1: &V3, f1: &V3, o2: &V3, e2: &V3, f2: &V3) -> (f64, bool) {
    let edges = |o: &V3, e: &V3, f: &V3| [(*o, o + e), (o + f, o + e + f), (*o, o + f), (o + e, o + e + f)];
    let ea = edges(o1, e1, f1);
    let eb = edges(o2, e2, f2);
    let mut cross = false;
    for (p, q) in ea.iter() {
        cross |= segment_parallelogram_hit(p, q, o2, e2, f2);
    }
    for (p, q) in eb.iter() {
        cross |= segment_parallelogram_hit(p, q, o1, e1, f1);
    }
    if cross {
        return (0.0, true);
    }
    let mut d = f64::INFINITY;
    for (p, q) in ea.iter() {
        for (pp, qq) in eb.iter() {
            d = nan_min(d, segment_distance(p, q, pp, qq).0);
        }
    }
    for x in [*o1, o1 + e1, o1 + f1, o1 + e1 + f1] {
        d = nan_min(d, point_parallelogram_distance(&x, o2, e2, f2));
    }
    for x in [*o2, o2 + e2, o2 + f2, o2 + e2 + f2] {
        d = nan_min(d, point_parallelogram_distance(&x, o1, e1, f1));
    }
    (d, false)
}

/// `min` that propagates NaN (like `np.min`).
#[inline]
fn nan_min(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}

#[inline]
fn unit(a: &V3) -> V3 {
    let n = a.norm();
    if n > 1e-300 {
        a / n
    } else {
        *a
    }
}

// ----------------------------------------------------------------------------------------
// architecture conditions, Eqs. (2)-(6), (57)
// ----------------------------------------------------------------------------------------

/// Values per pose of [`conditions_batch`], in this order (width [`COND_W`]):
/// `AB` (4×3, B_i − A_i), `w` (4×3, `w_i = A_iB_i × u_i`, Eq. 4, unit u_i), `w12`, `w34`
/// (3 each, Eqs. 2-3), `eq5_value` (`[(w1×w2)×(w3×w4)]·v`, Eq. 5), `eq5_normalized`
/// (`(n12×n34)·v`, unit axes), `sin_w12` = |ŵ1×ŵ2|, `sin_w34`, `eq6_sine_12` = |n12×v|,
/// `eq6_sine_34` (Eq. 6: not collinear with v), `S_C1`, `S_C2` (3 each, Eq. 51 constraint
/// moments), `sc_sine` = (S_C1×S_C2)·v (Eq. 57, the same condition as Eq. 5).
pub const COND_W: usize = 43;

/// Eqs. (2)-(6) and (57) at one pose with actuator positions `q` (all finite).
pub fn conditions(model: &H4Model, pose: &[f64; 4], q: &[f64; 4], out: &mut [f64]) {
    let v = model.axis;
    let mut ab = [V3::zeros(); 4];
    let mut w = [V3::zeros(); 4];
    for i in 0..4 {
        let a = model.rail_origins[i] + q[i] * model.rail_dirs[i];
        ab[i] = ball_joint(model, pose, i) - a;
        w[i] = ab[i].cross(&model.u[i]);
    }
    let w12 = w[0].cross(&w[1]);
    let w34 = w[2].cross(&w[3]);
    let eq5 = w12.cross(&w34).dot(&v);
    let wh = w.map(|x| unit(&x));
    let c12 = wh[0].cross(&wh[1]);
    let c34 = wh[2].cross(&wh[3]);
    let (s12, s34) = (c12.norm(), c34.norm());
    let (n12, n34) = (unit(&c12), unit(&c34));
    let eq5n = n12.cross(&n34).dot(&v);
    let sc1 = n12.cross(&v);
    let sc2 = n34.cross(&v);
    let (e12, e34) = (sc1.norm(), sc2.norm());
    let (sc1, sc2) = (unit(&sc1), unit(&sc2));
    let scs = sc1.cross(&sc2).dot(&v);
    let mut k = 0;
    let mut put = |x: f64| {
        if let Some(slot) = out.get_mut(k) {
            *slot = x;
        }
        k += 1;
    };
    for vec in ab.iter().chain(w.iter()).chain([w12, w34].iter()) {
        put(vec.x);
        put(vec.y);
        put(vec.z);
    }
    for x in [eq5, eq5n, s12, s34, e12, e34] {
        put(x);
    }
    for vec in [sc1, sc2] {
        put(vec.x);
        put(vec.y);
        put(vec.z);
    }
    put(scs);
}

/// Actuator positions of a row: the given `q` row, or the IK on `branch`.
/// Returns `(q, status)` with status OK, UNREACHABLE or INVALID_INPUT.
fn q_of(model: &H4Model, pose: &[f64; 4], q: Option<&[f64; 4]>, branch: &[f64; 4]) -> ([f64; 4], Status) {
    if pose.iter().any(|v| !v.is_finite()) {
        return ([f64::NAN; 4], Status::InvalidInput);
    }
    match q {
        Some(qs) => {
            let qq = *qs;
            if qq.iter().any(|v| v.is_nan()) {
                (qq, Status::Unreachable)
            } else if qq.iter().any(|v| !v.is_finite()) {
                ([f64::NAN; 4], Status::InvalidInput)
            } else {
                (qq, Status::Ok)
            }
        }
        None => {
            let ik = inverse_kinematics(model, pose, branch);
            (ik.q, ik.status)
        }
    }
}

fn check_q(poses_n: usize, q: Option<&[f64]>) -> Result<()> {
    if let Some(qs) = q {
        let nq = rows_of("q", qs, 4)?;
        if nq != poses_n {
            return Err(Error::shape("q", format!("({poses_n}, 4) like the poses"), &[nq, 4]));
        }
    }
    Ok(())
}

crate::row_outputs! {
    /// Output of [`conditions_into`] (the [`COND_W`] values by name; NaN where not OK).
    pub struct ConditionsOut / ConditionsBatch () {
        /// (N, 4, 3) rod vectors B_i − A_i.
        ab as "AB": f64 = [4, 3],
        /// (N, 4, 3) `w_i = A_iB_i × u_i` (Eq. 4).
        w: f64 = [4, 3],
        /// (N, 3) `w1 × w2` (Eq. 2).
        w12: f64 = [3],
        /// (N, 3) `w3 × w4` (Eq. 3).
        w34: f64 = [3],
        /// (N,) `[(w1×w2)×(w3×w4)]·v` (Eq. 5).
        eq5_value: f64 = [],
        /// (N,) `(n12×n34)·v`.
        eq5_normalized: f64 = [],
        /// (N,) |ŵ1×ŵ2|.
        sin_w12: f64 = [],
        /// (N,) |ŵ3×ŵ4|.
        sin_w34: f64 = [],
        /// (N,) |n12×v| (Eq. 6).
        eq6_sine_12: f64 = [],
        /// (N,) |n34×v| (Eq. 6).
        eq6_sine_34: f64 = [],
        /// (N, 3) unit constraint-moment direction S_C1 (Eq. 51).
        sc1 as "S_C1": f64 = [3],
        /// (N, 3) S_C2.
        sc2 as "S_C2": f64 = [3],
        /// (N,) `(S_C1×S_C2)·v` (Eq. 57).
        sc_sine: f64 = [],
    }
}

/// Scatter one row of [`conditions`] (`c`, width [`COND_W`]) into its named outputs.
fn put_conditions(c: &[f64], o: &mut ConditionsOut<'_>) {
    o.ab.copy_from_slice(&c[0..12]);
    o.w.copy_from_slice(&c[12..24]);
    o.w12.copy_from_slice(&c[24..27]);
    o.w34.copy_from_slice(&c[27..30]);
    o.eq5_value[0] = c[C_EQ5];
    o.eq5_normalized[0] = c[C_EQ5N];
    o.sin_w12[0] = c[C_S12];
    o.sin_w34[0] = c[C_S34];
    o.eq6_sine_12[0] = c[C_E12];
    o.eq6_sine_34[0] = c[C_E34];
    o.sc1.copy_from_slice(&c[36..39]);
    o.sc2.copy_from_slice(&c[39..42]);
    o.sc_sine[0] = c[C_SCS];
}

crate::row_outputs! {
    /// Output of [`check_limits_into`] (the [`LIM_W`] values by name). Unreachable rows:
    /// `q` as given (or NaN), NaN values, pairs 0, no crossing; disabled checks: +inf.
    pub struct LimitsOut / LimitsBatch () {
        /// (N, 4) actuator positions.
        q: f64 = [4],
        /// (N, 4) min(q − q_min, q_max − q).
        stroke_margin: f64 = [4],
        /// (N, 4) cone angle at the carriage end [rad].
        cone_a as "cone_A": f64 = [4],
        /// (N, 4) cone angle at the nacelle end [rad].
        cone_b as "cone_B": f64 = [4],
        /// (N, 4) cone_max − max(cone_A, cone_B).
        cone_margin: f64 = [4],
        /// (N,) rod–rod minimum centre-line distance.
        rod_rod_min: f64 = [],
        /// (N, 2) the chains (1-based) of `rod_rod_min` (0 = none).
        rod_rod_pair: i64 = [2],
        /// (N,) parallelogram minimum distance (0 when crossing).
        parallelogram_min: f64 = [],
        /// (N, 2) the chains (1-based) of `parallelogram_min` (0 = none).
        parallelogram_pair: i64 = [2],
        /// (N, 4, 4) parallelograms i and j cross.
        parallelogram_crossing: bool = [4, 4],
        /// (N,) rod–rail minimum distance.
        rod_rail_min: f64 = [],
        /// (N,) rod–nacelle minimum distance.
        rod_nacelle_min: f64 = [],
        /// (N,) lateral bar 1 – lateral bar 2 distance.
        nacelle_self_min: f64 = [],
    }
}

/// A chain number stored as f64 in the [`LIM_W`] layout → i64 (NaN → 0).
fn chain_no(x: f64) -> i64 {
    if x.is_finite() {
        x as i64
    } else {
        0
    }
}

/// Scatter one row of [`check_limits`] (`b`, width [`LIM_W`]) into its named outputs.
fn put_limits(b: &[f64], o: &mut LimitsOut<'_>) {
    o.q.copy_from_slice(&b[L_Q..L_Q + 4]);
    o.stroke_margin.copy_from_slice(&b[L_STROKE..L_STROKE + 4]);
    o.cone_a.copy_from_slice(&b[L_CONE_A..L_CONE_A + 4]);
    o.cone_b.copy_from_slice(&b[L_CONE_B..L_CONE_B + 4]);
    o.cone_margin.copy_from_slice(&b[L_CONE_M..L_CONE_M + 4]);
    o.rod_rod_min[0] = b[L_RR];
    o.rod_rod_pair[0] = chain_no(b[L_RR + 1]);
    o.rod_rod_pair[1] = chain_no(b[L_RR + 2]);
    o.parallelogram_min[0] = b[L_PG];
    o.parallelogram_pair[0] = chain_no(b[L_PG + 1]);
    o.parallelogram_pair[1] = chain_no(b[L_PG + 2]);
    for (dst, src) in o.parallelogram_crossing.iter_mut().zip(&b[L_CROSS..L_CROSS + 16]) {
        *dst = *src > 0.5;
    }
    o.rod_rail_min[0] = b[L_RL];
    o.rod_nacelle_min[0] = b[L_RN];
    o.nacelle_self_min[0] = b[L_NS];
}

crate::row_outputs! {
    /// Output of [`workspace_flags_into`].
    pub struct FlagsOut / FlagsBatch () {
        /// (N,) failure bit masks.
        flags: u32 = [],
    }
}

/// The `q` rows, if given, as an input (checked against the pose count).
fn q_input(n: usize, q: Option<&[f64]>) -> Result<Option<Fixed<'_, 4>>> {
    check_q(n, q)?;
    q.map(|qs| Fixed::<4>::new("q", qs)).transpose()
}

/// Architecture conditions of `(N, 4)` poses into caller buffers. Actuator positions from
/// `q` (`(N, 4)`, e.g. forward-kinematics assembly modes) or the IK on `branch`.
/// Unreachable / non-finite rows are NaN with status UNREACHABLE / INVALID_INPUT.
pub fn conditions_into(
    exec: &Exec<'_>,
    model: &H4Model,
    poses: &[f64],
    q: Option<&[f64]>,
    branch: &[f64; 4],
    out: ConditionsOut<'_>,
    status: &mut [u8],
) -> Result<Done> {
    let n = rows_of("poses", poses, 4)?;
    let input = (Fixed::<4>::new("poses", poses)?, q_input(n, q)?);
    batch::run(exec, &input, out, status, || [0.0f64; COND_W], |buf, (pose, qr), mut o| {
        let (qq, st) = q_of(model, pose, qr, branch);
        if st == Status::Ok {
            conditions(model, pose, &qq, buf);
        } else {
            buf.fill(f64::NAN);
        }
        put_conditions(buf, &mut o);
        st
    })
}

/// Architecture conditions of `N` poses (row-major `(N, 4)`); see [`conditions_into`].
pub fn conditions_batch(
    model: &H4Model,
    poses: &[f64],
    q: Option<&[f64]>,
    branch: &[f64; 4],
    threads: Threads,
) -> Result<ConditionsBatch> {
    let n = rows_of("poses", poses, 4)?;
    let mut b = ConditionsBatch::alloc(n)?;
    let (v, st) = b.view();
    conditions_into(&threads.into(), model, poses, q, branch, v, st)?;
    Ok(b)
}

// ----------------------------------------------------------------------------------------
// physical limits (§5)
// ----------------------------------------------------------------------------------------

/// Which checks [`check_limits`] performs (all on by default).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LimitChecks {
    pub stroke: bool,
    pub cone: bool,
    pub rod_rod: bool,
    pub parallelograms: bool,
    pub rod_rail: bool,
    pub rod_nacelle: bool,
    pub nacelle_self: bool,
}

impl Default for LimitChecks {
    fn default() -> Self {
        LimitChecks {
            stroke: true,
            cone: true,
            rod_rod: true,
            parallelograms: true,
            rod_rail: true,
            rod_nacelle: true,
            nacelle_self: true,
        }
    }
}

/// Physical limits of an H4 (§5). Lengths in the model's unit, angles in rad. The chapter
/// gives no dimensions; parakin's defaults for the chapter preset are set in Python
/// (`parakin.H4Limits`) and documented in `docs/derivations/h4_architecture.md`.
#[derive(Debug, Clone, PartialEq)]
pub struct H4Limits {
    /// Actuator stroke `[q_min, q_max]` per rail.
    pub q_min: [f64; 4],
    pub q_max: [f64; 4],
    /// Ball-joint cone half-angle (rad), measured from the mount normals at both rod ends.
    pub cone_max: f64,
    /// Unit mount normals at the carriage end (cone axis, pointing from A_i towards B_i
    /// at the design pose) and at the nacelle end (pointing from B_i towards A_i).
    pub normal_a: [V3; 4],
    pub normal_b: [V3; 4],
    /// Centre-line distance of the two rods of one chain, along u_i.
    pub pair_spacing: [f64; 4],
    pub rod_diameter: f64,
    pub nacelle_diameter: f64,
    pub rail_diameter: f64,
    /// Offset of the central bar along v from the ball-joint plane.
    pub central_bar_offset: f64,
    pub checks: LimitChecks,
}

impl H4Limits {
    /// parakin's default limits (`parakin.H4Limits()`: stroke [−40, 40], 40° cones,
    /// spacing 6, rod 1, bars 2, rails 3, central bar −2, every check on) with the cone
    /// axes along the rod directions at the pose `home` (branch +1): sockets centred there.
    pub fn home_centred(model: &H4Model, home: &[f64; 4]) -> Result<Self> {
        let ik = inverse_kinematics(model, home, &[1.0; 4]);
        let na: [V3; 4] = std::array::from_fn(|i| {
            let a = model.rail_origins[i] + ik.q[i] * model.rail_dirs[i];
            (ball_joint(model, home, i) - a).normalize()
        });
        H4Limits::new(H4Limits {
            q_min: [-40.0; 4],
            q_max: [40.0; 4],
            cone_max: 40f64.to_radians(),
            normal_a: na,
            normal_b: na.map(|x| -x),
            pair_spacing: [6.0; 4],
            rod_diameter: 1.0,
            nacelle_diameter: 2.0,
            rail_diameter: 3.0,
            central_bar_offset: -2.0,
            checks: LimitChecks::default(),
        })
    }

    /// Validate: finite values, q_min ≤ q_max, cone_max in (0, π], non-negative sizes,
    /// non-zero normals (normalised here).
    pub fn new(mut l: H4Limits) -> Result<Self> {
        let fin = |field: &str, v: &[f64]| check_finite(field, v).map_err(|_| Error::model(field, "contains NaN or infinity"));
        fin("q_min", &l.q_min)?;
        fin("q_max", &l.q_max)?;
        fin("cone_max", &[l.cone_max])?;
        fin("pair_spacing", &l.pair_spacing)?;
        fin("rod_diameter", &[l.rod_diameter])?;
        fin("nacelle_diameter", &[l.nacelle_diameter])?;
        fin("rail_diameter", &[l.rail_diameter])?;
        fin("central_bar_offset", &[l.central_bar_offset])?;
        for i in 0..4 {
            if l.q_min[i] > l.q_max[i] {
                return Err(Error::model("q_min", format!("chain {}: q_min {} > q_max {}", i + 1, l.q_min[i], l.q_max[i])));
            }
            if l.pair_spacing[i] < 0.0 {
                return Err(Error::model("pair_spacing", format!("chain {}: must be >= 0", i + 1)));
            }
        }
        if !(l.cone_max > 0.0 && l.cone_max <= std::f64::consts::PI) {
            return Err(Error::model("cone_max", format!("must be in (0, pi], got {}", l.cone_max)));
        }
        for (name, x) in [("rod_diameter", l.rod_diameter), ("nacelle_diameter", l.nacelle_diameter), ("rail_diameter", l.rail_diameter)] {
            if x < 0.0 {
                return Err(Error::model(name, format!("must be >= 0, got {x}")));
            }
        }
        for (name, ns) in [("normal_A", &mut l.normal_a), ("normal_B", &mut l.normal_b)] {
            for i in 0..4 {
                let n = ns[i].norm();
                if !(n > 1e-12) || !n.is_finite() {
                    return Err(Error::model(name, format!("chain {}: zero or non-finite normal", i + 1)));
                }
                ns[i] /= n;
            }
        }
        Ok(l)
    }
}

/// Values per pose of [`check_limits_batch`] (width [`LIM_W`]), offsets below.
/// Unreachable rows are NaN; disabled checks give +inf minima/margins.
pub const LIM_W: usize = 45;
pub const L_Q: usize = 0; // q (4)
pub const L_STROKE: usize = 4; // stroke margin min(q − q_min, q_max − q) (4)
pub const L_CONE_A: usize = 8; // cone angle at the carriage end (4, rad)
pub const L_CONE_B: usize = 12; // cone angle at the nacelle end (4, rad)
pub const L_CONE_M: usize = 16; // cone margin cone_max − max(cone_A, cone_B) (4)
pub const L_RR: usize = 20; // rod–rod min centre-line distance, then the chain pair (1-based) (3)
pub const L_PG: usize = 23; // parallelogram min distance (0 when crossing), pair (3)
pub const L_CROSS: usize = 26; // 4×4 crossing matrix (1.0 = crossing) (16)
pub const L_RL: usize = 42; // rod–rail min distance
pub const L_RN: usize = 43; // rod–nacelle min distance
pub const L_NS: usize = 44; // lateral bar 1 – lateral bar 2 distance

const PAIRS: [(usize, usize); 6] = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];

/// Rod centre lines of chain `i`: `[rod k][A end, B end]`, rod k from
/// `A_i + σ_k (s_i/2) û_i` to `B_i + σ_k (s_i/2) û_i`, σ = (−1, +1).
fn rods_of(a: &V3, b: &V3, u: &V3, s: f64) -> [[V3; 2]; 2] {
    let off = 0.5 * s * u;
    [[a - off, b - off], [a + off, b + off]]
}

/// Physical limits at one pose with actuator positions `q` (finite), written into `out`
/// (width [`LIM_W`]). Returns the failure bit mask (see [`FAIL_STROKE`] …; 0 = all
/// respected).
pub fn check_limits(model: &H4Model, lim: &H4Limits, pose: &[f64; 4], q: &[f64; 4], out: &mut [f64]) -> u32 {
    let mut buf = [0.0f64; LIM_W];
    let ck = lim.checks;
    let mut fail = 0u32;
    let mut a = [V3::zeros(); 4];
    let mut b = [V3::zeros(); 4];
    for i in 0..4 {
        a[i] = model.rail_origins[i] + q[i] * model.rail_dirs[i];
        b[i] = ball_joint(model, pose, i);
    }
    // stroke and cones
    for i in 0..4 {
        buf[L_Q + i] = q[i];
        let sm = (q[i] - lim.q_min[i]).min(lim.q_max[i] - q[i]);
        buf[L_STROKE + i] = if ck.stroke { sm } else { f64::INFINITY };
        if ck.stroke && !(sm >= 0.0) {
            fail |= FAIL_STROKE;
        }
        let rhat = unit(&(b[i] - a[i]));
        let ca = rhat.dot(&lim.normal_a[i]).clamp(-1.0, 1.0).acos();
        let cb = (-rhat).dot(&lim.normal_b[i]).clamp(-1.0, 1.0).acos();
        buf[L_CONE_A + i] = ca;
        buf[L_CONE_B + i] = cb;
        let cm = lim.cone_max - ca.max(cb);
        buf[L_CONE_M + i] = if ck.cone { cm } else { f64::INFINITY };
        if ck.cone && !(cm >= 0.0) {
            fail |= FAIL_CONE;
        }
    }
    let rods: [[[V3; 2]; 2]; 4] = std::array::from_fn(|i| rods_of(&a[i], &b[i], &model.u[i], lim.pair_spacing[i]));
    // rod-rod
    if ck.rod_rod {
        let (mut best, mut bp) = (f64::INFINITY, 0usize);
        let mut first = f64::NAN;
        for (k, &(i, j)) in PAIRS.iter().enumerate() {
            let mut d = f64::INFINITY;
            for ri in rods[i].iter() {
                for rj in rods[j].iter() {
                    d = nan_min(d, segment_distance(&ri[0], &ri[1], &rj[0], &rj[1]).0);
                }
            }
            if k == 0 {
                first = d;
            }
            if d < best {
                best = d;
                bp = k;
            }
        }
        let m = if best.is_finite() { best } else { first };
        buf[L_RR] = m;
        buf[L_RR + 1] = (PAIRS[bp].0 + 1) as f64;
        buf[L_RR + 2] = (PAIRS[bp].1 + 1) as f64;
        if !(m - lim.rod_diameter >= 0.0) {
            fail |= FAIL_ROD_ROD;
        }
    } else {
        buf[L_RR] = f64::INFINITY;
    }
    // parallelograms (filled quads A_i1 B_i1 B_i2 A_i2)
    if ck.parallelograms {
        let (mut best, mut bp) = (f64::INFINITY, 0usize);
        let mut first = f64::NAN;
        let mut any = false;
        for (k, &(i, j)) in PAIRS.iter().enumerate() {
            let (oi, ei, fi) = (rods[i][0][0], rods[i][0][1] - rods[i][0][0], rods[i][1][0] - rods[i][0][0]);
            let (oj, ej, fj) = (rods[j][0][0], rods[j][0][1] - rods[j][0][0], rods[j][1][0] - rods[j][0][0]);
            let (d, cr) = parallelogram_distance(&oi, &ei, &fi, &oj, &ej, &fj);
            if cr {
                any = true;
                buf[L_CROSS + 4 * i + j] = 1.0;
                buf[L_CROSS + 4 * j + i] = 1.0;
            }
            if k == 0 {
                first = d;
            }
            if d < best {
                best = d;
                bp = k;
            }
        }
        buf[L_PG] = if best.is_finite() { best } else { first };
        buf[L_PG + 1] = (PAIRS[bp].0 + 1) as f64;
        buf[L_PG + 2] = (PAIRS[bp].1 + 1) as f64;
        if any {
            fail |= FAIL_PARALLELOGRAM;
        }
    } else {
        buf[L_PG] = f64::INFINITY;
    }
    // rods vs the other chains' rails P_j + [q_min, q_max] z_j
    if ck.rod_rail {
        let mut d = f64::INFINITY;
        for j in 0..4 {
            let r0 = model.rail_origins[j] + lim.q_min[j] * model.rail_dirs[j];
            let r1 = model.rail_origins[j] + lim.q_max[j] * model.rail_dirs[j];
            for (i, ri) in rods.iter().enumerate() {
                if i != j {
                    for rod in ri.iter() {
                        d = nan_min(d, segment_distance(&rod[0], &rod[1], &r0, &r1).0);
                    }
                }
            }
        }
        buf[L_RL] = d;
        if !(d - 0.5 * (lim.rod_diameter + lim.rail_diameter) >= 0.0) {
            fail |= FAIL_ROD_RAIL;
        }
    } else {
        buf[L_RL] = f64::INFINITY;
    }
    // nacelle bars: lateral bars B1B2, B3B4; central halves B→C1, B→C2 (offset along v)
    let (s, c) = pose[3].sin_cos();
    let off = model.h * V3::new(c, s, 0.0);
    let bc = V3::new(pose[0], pose[1], pose[2]) + lim.central_bar_offset * model.axis;
    let segs: [(V3, V3, usize); 4] = [(b[0], b[1], 0), (b[2], b[3], 1), (bc, bc - off, 0), (bc, bc + off, 1)];
    if ck.rod_nacelle {
        let mut d = f64::INFINITY;
        for (p0, p1, side) in segs.iter() {
            for (i, ri) in rods.iter().enumerate() {
                let own = if i < 2 { 0 } else { 1 };
                if own != *side {
                    for rod in ri.iter() {
                        d = nan_min(d, segment_distance(&rod[0], &rod[1], p0, p1).0);
                    }
                }
            }
        }
        buf[L_RN] = d;
        if !(d - 0.5 * (lim.rod_diameter + lim.nacelle_diameter) >= 0.0) {
            fail |= FAIL_ROD_NACELLE;
        }
    } else {
        buf[L_RN] = f64::INFINITY;
    }
    if ck.nacelle_self {
        let d = segment_distance(&b[0], &b[1], &b[2], &b[3]).0;
        buf[L_NS] = d;
        if !(d - lim.nacelle_diameter >= 0.0) {
            fail |= FAIL_NACELLE_SELF;
        }
    } else {
        buf[L_NS] = f64::INFINITY;
    }
    let n = out.len().min(LIM_W);
    out[..n].copy_from_slice(&buf[..n]);
    fail
}

/// Failure bits of [`check_limits`] / [`workspace_flags_batch`].
pub const FAIL_UNREACHABLE: u32 = 1;
pub const FAIL_STROKE: u32 = 2;
pub const FAIL_CONE: u32 = 4;
pub const FAIL_ROD_ROD: u32 = 8;
pub const FAIL_PARALLELOGRAM: u32 = 16;
pub const FAIL_ROD_RAIL: u32 = 32;
pub const FAIL_ROD_NACELLE: u32 = 64;
pub const FAIL_NACELLE_SELF: u32 = 128;
/// Eq. (5)/(57) fails: `|sc_sine| ≤ tol` or a pair/translation condition fails.
pub const FAIL_CONDITIONS: u32 = 256;

/// Physical limits of `(N, 4)` poses into caller buffers. Status OK = every enabled
/// limit respected, OUT_OF_BOUNDS = some limit violated (values still filled),
/// UNREACHABLE (NaN values) / INVALID_INPUT. Actuator positions from `q` (e.g. a
/// forward-kinematics assembly mode) or the IK on `branch`.
#[allow(clippy::too_many_arguments)]
pub fn check_limits_into(
    exec: &Exec<'_>,
    model: &H4Model,
    lim: &H4Limits,
    poses: &[f64],
    q: Option<&[f64]>,
    branch: &[f64; 4],
    out: LimitsOut<'_>,
    status: &mut [u8],
) -> Result<Done> {
    let n = rows_of("poses", poses, 4)?;
    let input = (Fixed::<4>::new("poses", poses)?, q_input(n, q)?);
    batch::run(exec, &input, out, status, || [0.0f64; LIM_W], |buf, (pose, qr), mut o| {
        let (qq, st) = q_of(model, pose, qr, branch);
        let st = if st == Status::Ok {
            if check_limits(model, lim, pose, &qq, buf) == 0 {
                Status::Ok
            } else {
                Status::OutOfBounds
            }
        } else {
            buf.fill(f64::NAN);
            buf[L_Q..L_Q + 4].copy_from_slice(&qq);
            st
        };
        put_limits(buf, &mut o);
        st
    })
}

/// Physical limits of `N` poses; see [`check_limits_into`].
pub fn check_limits_batch(
    model: &H4Model,
    lim: &H4Limits,
    poses: &[f64],
    q: Option<&[f64]>,
    branch: &[f64; 4],
    threads: Threads,
) -> Result<LimitsBatch> {
    let n = rows_of("poses", poses, 4)?;
    let mut b = LimitsBatch::alloc(n)?;
    let (v, st) = b.view();
    check_limits_into(&threads.into(), model, lim, poses, q, branch, v, st)?;
    Ok(b)
}

/// Failure bit masks of `(N, 4)` poses for workspace scans into caller buffers (one u32
/// per pose; status OK where the mask is 0, else OUT_OF_BOUNDS). Bit
/// [`FAIL_UNREACHABLE`] for unreachable / non-finite rows, the limit bits of
/// [`check_limits`], and with `condition_tol = Some(tol)` also [`FAIL_CONDITIONS`] where
/// Eq. (5) fails (`|sc_sine| ≤ tol`, or `sin_w12`, `sin_w34`, `eq6_sine_*` ≤ tol).
#[allow(clippy::too_many_arguments)]
pub fn workspace_flags_into(
    exec: &Exec<'_>,
    model: &H4Model,
    lim: &H4Limits,
    poses: &[f64],
    branch: &[f64; 4],
    condition_tol: Option<f64>,
    out: FlagsOut<'_>,
    status: &mut [u8],
) -> Result<Done> {
    let input = Fixed::<4>::new("poses", poses)?;
    batch::run(exec, &input, out, status, || ([0.0f64; LIM_W], [0.0f64; COND_W]), |(buf, cbuf), pose, mut o| {
        let (qq, st) = q_of(model, pose, None, branch);
        let mut f = 0u32;
        if st != Status::Ok {
            f = FAIL_UNREACHABLE;
        } else {
            f |= check_limits(model, lim, pose, &qq, buf);
            if let Some(tol) = condition_tol {
                conditions(model, pose, &qq, cbuf);
                if !conditions_ok(cbuf, tol) {
                    f |= FAIL_CONDITIONS;
                }
            }
        }
        o.flags[0] = f;
        if f == 0 {
            Status::Ok
        } else {
            Status::OutOfBounds
        }
    })
}

/// Failure bit masks of `N` poses for workspace scans (see [`workspace_flags_into`]).
pub fn workspace_flags_batch(
    model: &H4Model,
    lim: &H4Limits,
    poses: &[f64],
    branch: &[f64; 4],
    condition_tol: Option<f64>,
    threads: Threads,
) -> Result<Vec<u32>> {
    let n = rows_of("poses", poses, 4)?;
    let mut b = FlagsBatch::alloc(n)?;
    let (v, st) = b.view();
    workspace_flags_into(&threads.into(), model, lim, poses, branch, condition_tol, v, st)?;
    Ok(b.flags)
}

crate::row_outputs! {
    /// Output of [`segment_distance_into`].
    pub struct SegmentOut / SegmentBatch () {
        /// (N,) closed-form segment–segment distances.
        distance: f64 = [],
    }
}

/// Distances between segments `[p1, q1]` and `[p2, q2]`, rows of `(N, 3)` endpoint
/// arrays, into caller buffers.
pub fn segment_distance_into(exec: &Exec<'_>, p1: &[f64], q1: &[f64], p2: &[f64], q2: &[f64], out: SegmentOut<'_>, status: &mut [u8]) -> Result<Done> {
    let n = rows_of("p1", p1, 3)?;
    let rows = |name, a| -> Result<Fixed<'_, 3>> {
        let f = Fixed::<3>::new(name, a)?;
        if f.as_rows().len() != n {
            return Err(Error::shape(name, format!("({n}, 3) like p1"), &[a.len() / 3, 3]));
        }
        Ok(f)
    };
    let input = (rows("p1", p1)?, rows("q1", q1)?, rows("p2", p2)?, rows("q2", q2)?);
    let v = |a: &[f64; 3]| Vector3::new(a[0], a[1], a[2]);
    batch::run(exec, &input, out, status, || (), |_, (a, b, c, d), mut o| {
        o.distance[0] = segment_distance(&v(a), &v(b), &v(c), &v(d)).0;
        Status::Ok
    })
}

/// Offsets into the [`COND_W`] layout.
pub const C_EQ5: usize = 30;
pub const C_EQ5N: usize = 31;
pub const C_S12: usize = 32;
pub const C_S34: usize = 33;
pub const C_E12: usize = 34;
pub const C_E34: usize = 35;
pub const C_SCS: usize = 42;

/// The boolean of the conditions (Eq. 5 with Eq. 6 and the pair conditions), each
/// scale-free sine compared with `tol` (same rule as the reference's `ok`).
pub fn conditions_ok(c: &[f64], tol: f64) -> bool {
    c.len() >= COND_W
        && c[C_S12] > tol
        && c[C_S34] > tol
        && c[C_E12] > tol
        && c[C_E34] > tol
        && c[C_SCS].abs() > tol
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn v(a: [f64; 3]) -> V3 {
        V3::new(a[0], a[1], a[2])
    }

    fn brute_seg(p1: &V3, q1: &V3, p2: &V3, q2: &V3) -> f64 {
        let n = 400;
        let mut best = f64::INFINITY;
        for i in 0..=n {
            let a = p1 + (q1 - p1) * (i as f64 / n as f64);
            for j in 0..=n {
                let b = p2 + (q2 - p2) * (j as f64 / n as f64);
                best = best.min((a - b).norm());
            }
        }
        best
    }

    fn chapter_limits() -> H4Limits {
        H4Limits::home_centred(&H4Model::chapter_example(), &[0.0, 0.0, -42.0, 0.0]).unwrap()
    }

    #[test]
    fn segment_distance_known_values() {
        // crossing skew lines 1 apart
        let d = segment_distance(&v([-1.0, 0.0, 0.0]), &v([1.0, 0.0, 0.0]), &v([0.0, -1.0, 1.0]), &v([0.0, 1.0, 1.0]));
        assert!((d.0 - 1.0).abs() < 1e-15);
        // parallel, overlapping, 2 apart
        let d = segment_distance(&v([0.0, 0.0, 0.0]), &v([2.0, 0.0, 0.0]), &v([1.0, 2.0, 0.0]), &v([3.0, 2.0, 0.0]));
        assert!((d.0 - 2.0).abs() < 1e-15);
        // collinear, gap of 1
        let d = segment_distance(&v([0.0, 0.0, 0.0]), &v([1.0, 0.0, 0.0]), &v([2.0, 0.0, 0.0]), &v([3.0, 0.0, 0.0]));
        assert!((d.0 - 1.0).abs() < 1e-15);
        // both points
        let d = segment_distance(&v([0.0, 0.0, 0.0]), &v([0.0, 0.0, 0.0]), &v([3.0, 4.0, 0.0]), &v([3.0, 4.0, 0.0]));
        assert!((d.0 - 5.0).abs() < 1e-15);
    }

    #[test]
    fn lateral_bar_distance_closed_form() {
        // the two lateral bars of Eq. (12) are 2h|cos θ| = 12|cos θ| apart
        let m = H4Model::chapter_example();
        let lim = chapter_limits();
        for th in [0.0, 0.3, -0.9, 1.2] {
            let pose = [1.0, -2.0, -40.0, th];
            let ik = inverse_kinematics(&m, &pose, &[1.0; 4]);
            let mut out = [0.0; LIM_W];
            check_limits(&m, &lim, &pose, &ik.q, &mut out);
            assert!((out[L_NS] - 12.0 * f64::cos(th).abs()).abs() < 1e-12, "{th}");
        }
    }

    #[test]
    fn home_respects_all_limits_and_cones_are_zero() {
        let m = H4Model::chapter_example();
        let lim = chapter_limits();
        let pose = [0.0, 0.0, -42.0, 0.0];
        let ik = inverse_kinematics(&m, &pose, &[1.0; 4]);
        let mut out = [0.0; LIM_W];
        assert_eq!(check_limits(&m, &lim, &pose, &ik.q, &mut out), 0);
        for i in 0..4 {
            assert!(out[L_CONE_A + i].abs() < 1e-7 && out[L_CONE_B + i].abs() < 1e-7);
            assert!((out[L_STROKE + i] - 40.0).abs() < 1e-12);
        }
    }

    #[test]
    fn symmetric_axis_fails_eq5() {
        // §2.2: rails at (±48, ±48) at 90°: on x = y = 0 the half-turn maps chains 1,2 onto 3,4
        let p = [[-48.0, -48.0, 0.0], [-48.0, 48.0, 0.0], [48.0, 48.0, 0.0], [48.0, -48.0, 0.0]];
        let home = [0.0, 0.0, -42.0, 0.0];
        let mut base = H4Model::chapter_example().params();
        base.rail_origins = p;
        base.u = None;
        let m0 = H4Model::new(base.clone()).unwrap();
        let rods: [f64; 4] = std::array::from_fn(|i| (ball_joint(&m0, &home, i) - m0.rail_origins[i]).norm());
        base.rod_lengths = rods;
        let m = H4Model::new(base).unwrap();
        let mut c = [0.0; COND_W];
        for th in [0.0, 0.4, -0.7] {
            let pose = [0.0, 0.0, -35.0, th];
            let ik = inverse_kinematics(&m, &pose, &[1.0; 4]);
            conditions(&m, &pose, &ik.q, &mut c);
            assert!(c[C_SCS].abs() < 1e-9, "{th}: {}", c[C_SCS]);
            assert!(!conditions_ok(&c, 1e-6));
        }
        let pose = [5.0, 3.0, -35.0, 0.2];
        let ik = inverse_kinematics(&m, &pose, &[1.0; 4]);
        conditions(&m, &pose, &ik.q, &mut c);
        assert!(conditions_ok(&c, 1e-6));
    }

    proptest! {
        #![proptest_config(crate::testutil::proptest_config(256))]
        #[test]
        fn segment_distance_vs_brute_force(a in proptest::collection::vec(-3.0..3.0f64, 12)) {
            let (p1, q1, p2, q2) = (v([a[0], a[1], a[2]]), v([a[3], a[4], a[5]]), v([a[6], a[7], a[8]]), v([a[9], a[10], a[11]]));
            let d = segment_distance(&p1, &q1, &p2, &q2).0;
            let bf = brute_seg(&p1, &q1, &p2, &q2);
            // the closed form is a lower bound, and the sampled grid is within one step of it
            let step = ((q1 - p1).norm() + (q2 - p2).norm()) / 400.0;
            prop_assert!(d <= bf + 1e-12);
            prop_assert!(bf - d <= step + 1e-12);
        }

        #[test]
        fn limits_batch_threads_agree(poses in proptest::collection::vec(-1.0..1.0f64, 4 * 300)) {
            let m = H4Model::chapter_example();
            let lim = chapter_limits();
            let p: Vec<f64> = poses.chunks(4).flat_map(|r| [20.0 * r[0], 20.0 * r[1], -42.0 + 20.0 * r[2], 1.2 * r[3]]).collect();
            let a = check_limits_batch(&m, &lim, &p, None, &[1.0; 4], Threads::Exactly(1)).unwrap();
            let b = check_limits_batch(&m, &lim, &p, None, &[1.0; 4], Threads::Exactly(2)).unwrap();
            let bits = |v: &Vec<f64>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            prop_assert_eq!(&a.status, &b.status);
            for (x, y) in [(&a.q, &b.q), (&a.stroke_margin, &b.stroke_margin), (&a.cone_margin, &b.cone_margin), (&a.rod_rod_min, &b.rod_rod_min), (&a.parallelogram_min, &b.parallelogram_min), (&a.rod_rail_min, &b.rod_rail_min), (&a.rod_nacelle_min, &b.rod_nacelle_min), (&a.nacelle_self_min, &b.nacelle_self_min)] {
                prop_assert_eq!(bits(x), bits(y));
            }
            prop_assert_eq!((&a.rod_rod_pair, &a.parallelogram_pair, &a.parallelogram_crossing), (&b.rod_rod_pair, &b.parallelogram_pair, &b.parallelogram_crossing));
            let c = conditions_batch(&m, &p, None, &[1.0; 4], Threads::Exactly(1)).unwrap();
            let d = conditions_batch(&m, &p, None, &[1.0; 4], Threads::Exactly(2)).unwrap();
            for (x, y) in [(&c.ab, &d.ab), (&c.w, &d.w), (&c.eq5_value, &d.eq5_value), (&c.sc_sine, &d.sc_sine), (&c.sc1, &d.sc1)] {
                prop_assert_eq!(bits(x), bits(y));
            }
        }
    }

    #[test]
    fn bad_inputs_are_errors_or_status() {
        let m = H4Model::chapter_example();
        let lim = chapter_limits();
        assert!(check_limits_batch(&m, &lim, &[1.0; 7], None, &[1.0; 4], Threads::All).is_err());
        assert!(check_limits_batch(&m, &lim, &[0.0; 8], Some(&[0.0; 4]), &[1.0; 4], Threads::All).is_err());
        let st = check_limits_batch(&m, &lim, &[f64::NAN, 0.0, -42.0, 0.0, 500.0, 0.0, -42.0, 0.0], None, &[1.0; 4], Threads::All).unwrap().status;
        assert_eq!(st, vec![Status::InvalidInput.code(), Status::Unreachable.code()]);
        let mut bad = lim.clone();
        bad.q_min[0] = 50.0;
        assert!(matches!(H4Limits::new(bad), Err(Error::Model { field, .. }) if field == "q_min"));
    }
}
