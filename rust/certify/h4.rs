//! Certified H4 answers (issue 14): verified forward kinematics (every real assembly mode
//! of the four closure equations enclosed in a box proved to hold exactly one solution,
//! and the rest of the reachable pose space proved free of solutions) and the
//! nonsingularity of the inverse Jacobian over a box of poses.
//!
//! FK: the closure equations Φ_i(x, y, z, θ) = |B_i − A_i|² − M_i² = 0 (Eq. 14) are
//! solved by branch and bound over the bounded region they allow (|B_i − A_i| = M_i puts
//! x, y, z within M_i + h + d of A_i; θ over one period [θa, θa + 2π) with θa in the
//! widest gap between the float modes). Per box X: exclusion when 0 ∉ Φ_i(X) for some i
//! (natural interval extension), else the Krawczyk operator
//! K(X) = x̃ − C Φ(x̃) + (I − C Φ'(X))(X − x̃), C ≈ Φ'(x̃)⁻¹: K ∩ X = ∅ ⇒ no solution,
//! K ⊂ int X ⇒ exactly one solution, in K; else bisect. The count is proved when no box is
//! left undecided. The actuator points `A_i = P_i + q_i z_i` are enclosed in intervals,
//! so the statement is about the exact closure equations for the given double q.

use super::kin::cross;
use crate::h4::H4Model;
use crate::interval::{sum, Interval as I};
use std::f64::consts::PI;

type X4 = [I; 4];

/// Outcome of [`certify_fk`].
#[derive(Debug, Clone)]
pub struct CertifiedFk {
    /// Enclosures (proved to contain exactly one real solution each), θ in [θa, θa + 2π].
    pub enclosures: Vec<X4>,
    /// For each input mode, the index of the enclosure holding it (None if none).
    pub mode_box: Vec<Option<usize>>,
    /// Boxes left undecided (at the minimal width or when the budget ran out).
    pub undecided: usize,
    /// Boxes processed.
    pub n_boxes: usize,
    /// θa of the period used.
    pub theta_a: f64,
    /// True when the number of solutions and every enclosure are proved and every float
    /// mode lies in its own enclosure, one to one.
    pub certified: bool,
}

fn actuators(model: &H4Model, q: &[f64; 4]) -> [[I; 3]; 4] {
    std::array::from_fn(|i| {
        let p = model.rail_origins[i];
        let z = model.rail_dirs[i];
        let qi = I::point(q[i]);
        [I::point(p.x) + qi * z.x, I::point(p.y) + qi * z.y, I::point(p.z) + qi * z.z]
    })
}

/// `u_i = B_i − A_i` over the box.
fn rod(model: &H4Model, a: &[[I; 3]; 4], x: &X4, i: usize) -> ([I; 3], [I; 3]) {
    let (s, c) = (x[3].sin(), x[3].cos());
    let he = model.h * model.e1[i];
    let u = [x[0] + c * he - a[i][0], x[1] + s * he + model.d * model.e2[i] - a[i][1], x[2] - a[i][2]];
    // ∂B_i/∂θ
    let db = [-(s * he), c * he, I::ZERO];
    (u, db)
}

fn phi(model: &H4Model, a: &[[I; 3]; 4], x: &X4) -> X4 {
    std::array::from_fn(|i| {
        let (u, _) = rod(model, a, x, i);
        sum(u.iter().map(|c| c.sqr())) - I::point(model.rod_lengths[i]).sqr()
    })
}

fn dphi(model: &H4Model, a: &[[I; 3]; 4], x: &X4) -> [[I; 4]; 4] {
    std::array::from_fn(|i| {
        let (u, db) = rod(model, a, x, i);
        let two = I::point(2.0);
        [two * u[0], two * u[1], two * u[2], two * sum((0..3).map(|k| u[k] * db[k]))]
    })
}

fn inv4(m: &[[f64; 4]; 4]) -> Option<[[f64; 4]; 4]> {
    let rows: Vec<Vec<f64>> = m.iter().map(|r| r.to_vec()).collect();
    let inv = super::inverse(&rows)?;
    Some(std::array::from_fn(|i| std::array::from_fn(|j| inv[i][j])))
}

enum BoxTest {
    Empty,
    Unique(X4),
    Split,
}

/// The Krawczyk image K(X) (None when the midpoint Jacobian is singular in floats).
fn krawczyk_image(model: &H4Model, a: &[[I; 3]; 4], x: &X4) -> Option<X4> {
    let xt: [f64; 4] = std::array::from_fn(|k| x[k].mid());
    let pt: X4 = std::array::from_fn(|k| I::point(xt[k]));
    let fx = phi(model, a, &pt);
    let jx = dphi(model, a, x);
    let jm: [[f64; 4]; 4] = std::array::from_fn(|i| std::array::from_fn(|j| jx[i][j].mid()));
    let c = inv4(&jm)?;
    let mut k = [I::ZERO; 4];
    for i in 0..4 {
        let cf = sum((0..4).map(|j| fx[j] * c[i][j]));
        let mut acc = I::point(xt[i]) - cf;
        for j in 0..4 {
            let cj = sum((0..4).map(|l| jx[l][j] * c[i][l]));
            let g = if i == j { I::ONE - cj } else { -cj };
            acc = acc + g * (x[j] - xt[j]);
        }
        k[i] = acc;
    }
    Some(k)
}

fn krawczyk(model: &H4Model, a: &[[I; 3]; 4], x: &X4) -> BoxTest {
    let f = phi(model, a, x);
    if f.iter().any(|v| !v.contains(0.0)) {
        return BoxTest::Empty;
    }
    let Some(k) = krawczyk_image(model, a, x) else { return BoxTest::Split };
    if (0..4).any(|i| k[i].intersect(&x[i]).is_empty()) {
        return BoxTest::Empty;
    }
    if (0..4).all(|i| x[i].lo < k[i].lo && k[i].hi < x[i].hi) {
        return BoxTest::Unique(k);
    }
    BoxTest::Split
}

/// Certified FK of one actuator vector `q`; `modes` are the float modes (θ in (−π, π])
/// to be matched with the enclosures. `max_boxes` bounds the work.
pub fn certify_fk(model: &H4Model, q: &[f64; 4], modes: &[[f64; 4]], max_boxes: usize) -> CertifiedFk {
    let mut out = CertifiedFk { enclosures: vec![], mode_box: vec![None; modes.len()], undecided: 0, n_boxes: 0, theta_a: -PI, certified: false };
    if q.iter().any(|v| !v.is_finite()) {
        out.undecided = 1;
        return out;
    }
    let a = actuators(model, q);
    // position bounds: |B_i − A_i| = M_i with |B_i − (x, y + d e2, z)| = h
    let mut bx = [I::ENTIRE; 3];
    for i in 0..4 {
        let r = model.rod_lengths[i] + model.h.abs();
        let off = [0.0, model.d * model.e2[i], 0.0];
        for k in 0..3 {
            let c = a[i][k] - off[k];
            bx[k] = bx[k].intersect(&(c + I::new(-r, r)));
        }
    }
    if bx.iter().any(|v| v.is_empty()) {
        // no pose can close all four chains: proved no real mode
        out.certified = modes.is_empty();
        return out;
    }
    // θa in the widest gap between the float modes
    let mut ths: Vec<f64> = modes.iter().map(|m| m[3].rem_euclid(2.0 * PI)).collect();
    ths.sort_by(|u, v| u.total_cmp(v));
    let theta_a = if ths.is_empty() {
        -PI
    } else {
        let mut best = (ths[0] + 2.0 * PI - ths[ths.len() - 1], ths[ths.len() - 1]);
        for w in ths.windows(2) {
            if w[1] - w[0] > best.0 {
                best = (w[1] - w[0], w[0]);
            }
        }
        // into [−π, π)
        (best.1 + 0.5 * best.0 + PI).rem_euclid(2.0 * PI) - PI
    };
    out.theta_a = theta_a;
    let root: X4 = [bx[0], bx[1], bx[2], I::new(theta_a, theta_a + 2.0 * PI)];
    let scale = [1.0, 1.0, 1.0, model.h.abs().max(1e-300)];
    let size = (0..3).map(|k| root[k].width()).fold(0.0f64, f64::max).max(1.0);
    let min_w = 1e-11 * size;
    let mut stack = vec![root];
    while let Some(x) = stack.pop() {
        out.n_boxes += 1;
        if out.n_boxes > max_boxes {
            out.undecided += 1 + stack.len();
            break;
        }
        match krawczyk(model, &a, &x) {
            BoxTest::Empty => {}
            BoxTest::Unique(k) => {
                // X holds exactly one solution, and it lies in K; K ∩ K(K) keeps it
                // (Krawczyk's theorem: every solution in Y lies in K(Y)); iterate to a
                // few-ulp enclosure
                let mut y = k;
                for _ in 0..60 {
                    let Some(ky) = krawczyk_image(model, &a, &y) else { break };
                    let ny: X4 = std::array::from_fn(|i| y[i].intersect(&ky[i]));
                    if ny.iter().any(|v| v.is_empty()) || ny == y {
                        break;
                    }
                    y = ny;
                }
                out.enclosures.push(y)
            }
            BoxTest::Split => {
                let d = (0..4).max_by(|&u, &v| (x[u].width() * scale[u]).total_cmp(&(x[v].width() * scale[v]))).unwrap_or(0);
                if x[d].width() * scale[d] <= min_w {
                    out.undecided += 1;
                    continue;
                }
                let m = x[d].mid();
                let (mut l, mut r) = (x, x);
                l[d] = I::new(x[d].lo, m);
                r[d] = I::new(m, x[d].hi);
                stack.push(r);
                stack.push(l);
            }
        }
    }
    // match float modes to enclosures (θ mapped into the period)
    let mut used = vec![0usize; out.enclosures.len()];
    for (mi, mode) in modes.iter().enumerate() {
        let mut th = mode[3];
        while th < theta_a {
            th += 2.0 * PI;
        }
        while th > theta_a + 2.0 * PI {
            th -= 2.0 * PI;
        }
        let p = [mode[0], mode[1], mode[2], th];
        // an enclosure is a few ulps wide: accept a float mode within 1e-9 (relative) of it
        let tol = |k: usize| 1e-9 * (1.0 + p[k].abs());
        let hit: Vec<usize> = (0..out.enclosures.len())
            .filter(|&e| (0..4).all(|k| out.enclosures[e][k].lo - tol(k) <= p[k] && p[k] <= out.enclosures[e][k].hi + tol(k)))
            .collect();
        if hit.len() == 1 {
            out.mode_box[mi] = Some(hit[0]);
            used[hit[0]] += 1;
        }
    }
    out.certified = out.undecided == 0
        && out.enclosures.len() == modes.len()
        && out.mode_box.iter().all(|b| b.is_some())
        && used.iter().all(|&u| u == 1);
    out
}

// ------------------------------------------------------------------ nonsingularity

/// Box test of det J⁻¹ ≠ 0 over a pose box (branch +1 of Eq. 11 per chain):
/// PROVED when every `A_iB_i·z_i` keeps its sign (no serial singularity, J_q invertible)
/// and ‖I − C J_x(box)‖∞ < 1; VIOLATED (with witness) when det J_x or some `A_iB_i·z_i`
/// changes sign between two float samples; else UNDECIDED. Returns (code, witness).
pub fn nonsingular_box(model: &H4Model, lo: &[f64; 4], hi: &[f64; 4], branch: f64) -> (u8, [f64; 4]) {
    let nan = [f64::NAN; 4];
    if (0..4).any(|k| !(lo[k].is_finite() && hi[k].is_finite() && lo[k] <= hi[k])) {
        return (super::UNDECIDED, nan);
    }
    let x: X4 = std::array::from_fn(|k| I::new(lo[k], hi[k]));
    let rows = jx_box(model, &x, branch);
    let centre: [f64; 4] = std::array::from_fn(|k| x[k].mid());
    let fc = jx_float(model, &centre, branch);
    if let (Some(rows), Some((jc, _))) = (&rows, &fc) {
        let jq_ok = rows.iter().all(|r| !r.1.contains(0.0));
        if jq_ok {
            if let Some(c) = inv4(jc) {
                let cv: Vec<Vec<f64>> = c.iter().map(|r| r.to_vec()).collect();
                let a: Vec<[I; 6]> = rows.iter().map(|r| [r.0[0], r.0[1], r.0[2], r.0[3], I::ZERO, I::ZERO]).collect();
                // contraction() works on 6 columns; the 4×4 case pads with zero columns
                // and the identity rows 4, 5 give 1 − 0 = 1 on the diagonal: use a 4×4 copy
                let beta = contraction4(&cv, &a);
                if beta < 1.0 {
                    return (super::PROVED, nan);
                }
            }
        }
    }
    // violation: sign changes of det J_x or of some A_iB_i·z_i between samples
    let mut pts = vec![centre];
    for mask in 0..16u32 {
        pts.push(std::array::from_fn(|k| if mask >> k & 1 == 1 { hi[k] } else { lo[k] }));
    }
    let vals: Vec<Option<[f64; 5]>> = pts.iter().map(|p| signs_at(model, p, branch)).collect();
    if let Some(v0) = vals[0] {
        for (k, v) in vals.iter().enumerate().skip(1) {
            if let Some(v) = v {
                for s in 0..5 {
                    if v0[s] == 0.0 {
                        return (super::VIOLATED, pts[0]);
                    }
                    if v[s].signum() != v0[s].signum() {
                        // a segment leaving the reachable set proves nothing: try the next
                        if let Some(w) = bisect4(model, &pts[0], &pts[k], s, v0[s], branch) {
                            return (super::VIOLATED, w);
                        }
                    }
                }
            }
        }
    }
    (super::UNDECIDED, nan)
}

fn contraction4(c: &[Vec<f64>], a: &[[I; 6]]) -> f64 {
    let mut beta = 0.0f64;
    for i in 0..4 {
        let mut row = I::ZERO;
        for j in 0..4 {
            let ca = sum((0..4).map(|k| a[k][j] * c[i][k]));
            let e = if i == j { I::ONE - ca } else { -ca };
            row = row + I::point(e.mag());
        }
        if row.is_empty() {
            return f64::INFINITY;
        }
        beta = beta.max(row.hi);
    }
    beta
}

/// Per chain over a pose box: `A_iB_i = B_i − A_i`, the actuator position `q_i`
/// (Eq. 11, `branch`) and `∂B_i/∂θ`; None when some chain cannot be closed somewhere in
/// the box (IK square root of a possibly negative number).
#[allow(clippy::type_complexity)]
fn chains_box(model: &H4Model, x: &X4, branch: f64) -> Option<[([I; 3], I, [I; 3]); 4]> {
    let (s, c) = (x[3].sin(), x[3].cos());
    let mut out = [([I::ZERO; 3], I::ZERO, [I::ZERO; 3]); 4];
    for (i, o) in out.iter_mut().enumerate() {
        let he = model.h * model.e1[i];
        let b = [x[0] + c * he, x[1] + s * he + model.d * model.e2[i], x[2]];
        let p = model.rail_origins[i];
        let z = model.rail_dirs[i];
        let bp = [b[0] - p.x, b[1] - p.y, b[2] - p.z];
        let t = sum((0..3).map(|k| bp[k] * [z.x, z.y, z.z][k]));
        let n2 = sum(bp.iter().map(|v| v.sqr()));
        let disc = t.sqr() - n2 + I::point(model.rod_lengths[i]).sqr();
        if disc.is_empty() || disc.lo < 0.0 {
            return None;
        }
        let q = t + disc.sqrt() * branch;
        let a = [I::point(p.x) + q * z.x, I::point(p.y) + q * z.y, I::point(p.z) + q * z.z];
        let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let db = [-(s * he), c * he, I::ZERO];
        *o = (ab, q, db);
    }
    Some(out)
}

/// Interval rows of J_x and `A_iB_i·z_i` over a pose box (see [`chains_box`]).
fn jx_box(model: &H4Model, x: &X4, branch: f64) -> Option<Vec<([I; 4], I)>> {
    let ch = chains_box(model, x, branch)?;
    Some(
        (0..4)
            .map(|i| {
                let (ab, _, db) = ch[i];
                let z = model.rail_dirs[i];
                let jq = sum((0..3).map(|k| ab[k] * [z.x, z.y, z.z][k]));
                let rot = sum((0..3).map(|k| ab[k] * db[k]));
                ([ab[0], ab[1], ab[2], rot], jq)
            })
            .collect(),
    )
}

fn jx_float(model: &H4Model, pose: &[f64; 4], branch: f64) -> Option<([[f64; 4]; 4], [f64; 4])> {
    let ik = crate::h4::kinematics::inverse_kinematics(model, pose, &[branch; 4]);
    if ik.status != crate::status::Status::Ok {
        return None;
    }
    let (jq, jx) = crate::h4::kinematics::jacobians(model, pose, &ik.q);
    Some((std::array::from_fn(|i| std::array::from_fn(|j| jx[(i, j)])), jq))
}

/// det J_x and the four `A_iB_i·z_i` at a pose (None when unreachable).
fn signs_at(model: &H4Model, pose: &[f64; 4], branch: f64) -> Option<[f64; 5]> {
    let (jx, jq) = jx_float(model, pose, branch)?;
    let d = crate::small::det(jx);
    Some([d, jq[0], jq[1], jq[2], jq[3]])
}

/// Bisection for a sign change of measure `s` of [`signs_at`] on the segment p→q; None
/// when a midpoint is unreachable (the sign change may come from leaving the reachable
/// set, not from a zero).
fn bisect4(model: &H4Model, p: &[f64; 4], q: &[f64; 4], s: usize, v0: f64, branch: f64) -> Option<[f64; 4]> {
    bisect_sign(p, q, v0, |x| signs_at(model, x, branch).map(|v| v[s]))
}

// ------------------------------------------------------- constraint singularities, limits

/// Properties of [`eval_h4_box`], in this order in the code arrays.
pub const H4_NONSINGULAR: usize = 0;
pub const H4_CONSTRAINT: usize = 1;
pub const H4_LIMITS: usize = 2;
pub const H4_N_PROPS: usize = 3;

/// The two factors of `det J_S = constraint · parallel` (derivation note §4.2-4.3) up to
/// positive factors, over a pose box: `g = (n_1 × n_2)·v` with `n_1 = w_1 × w_2`,
/// `n_2 = w_3 × w_4`, `w_i = A_iB_i × u_i` (the unnormalised `(S_C1 × S_C2)·v`: the
/// normalisations `|w_i|`, `|c_k|` are positive, so `g ≠ 0` ⇔ `S_C1`, `S_C2` defined and
/// the constraint factor ≠ 0), and `p = ((a_1 × a_2) × (a_3 × a_4))·((C2 − C1) × v)` with
/// `a_i = A_iB_i` (`S_i = −a_i/|a_i|`: four sign flips and positive scales). v = +z.
fn js_factors_box(model: &H4Model, x: &X4, branch: f64) -> Option<[I; 2]> {
    let ch = chains_box(model, x, branch)?;
    let ab: [[I; 3]; 4] = std::array::from_fn(|i| ch[i].0);
    let w: [[I; 3]; 4] = std::array::from_fn(|i| {
        let u = model.u[i];
        cross(&ab[i], &[I::point(u.x), I::point(u.y), I::point(u.z)])
    });
    let n1 = cross(&w[0], &w[1]);
    let n2 = cross(&w[2], &w[3]);
    let g = n1[0] * n2[1] - n1[1] * n2[0];
    let m = cross(&cross(&ab[0], &ab[1]), &cross(&ab[2], &ab[3]));
    let h = I::point(model.h);
    let k = h * model.e1[2] - h * model.e1[0];
    let (s, c) = (x[3].sin(), x[3].cos());
    // (C2 − C1) × v = k (sin θ, −cos θ, 0)
    let p = (m[0] * s - m[1] * c) * k;
    Some([g, p])
}

/// Float `[constraint_raw, parallel]` at a pose (the product's singularity measures).
fn js_factors_at(model: &H4Model, pose: &[f64; 4], branch: f64) -> Option<[f64; 2]> {
    let g = crate::h4::lines::line_geometry(model, &model.u, pose, &[branch; 4]).ok()?;
    let s = crate::h4::lines::singularities_of(model, &g, 0.0, 0.0, false);
    Some([s.constraint_raw, s.parallel])
}

fn samples4(lo: &[f64; 4], hi: &[f64; 4]) -> Vec<[f64; 4]> {
    let mut pts = vec![std::array::from_fn(|k| I::new(lo[k], hi[k]).mid())];
    for mask in 0..16u32 {
        pts.push(std::array::from_fn(|k| if mask >> k & 1 == 1 { hi[k] } else { lo[k] }));
    }
    pts
}

/// Bisection on the segment p→q for a sign change of `f` (value `v0 ≠ 0` at p); None when
/// `f` is undefined at a midpoint (see [`bisect4`]).
fn bisect_sign(p: &[f64; 4], q: &[f64; 4], v0: f64, f: impl Fn(&[f64; 4]) -> Option<f64>) -> Option<[f64; 4]> {
    let at = |t: f64| -> [f64; 4] { std::array::from_fn(|k| p[k] + t * (q[k] - p[k])) };
    let (mut a, mut b) = (0.0f64, 1.0f64);
    for _ in 0..80 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        match f(&at(m)) {
            Some(v) if v == 0.0 => return Some(at(m)),
            Some(v) if v.signum() == v0.signum() => a = m,
            Some(_) => b = m,
            None => return None,
        }
    }
    Some(at(0.5 * (a + b)))
}

/// Box test of `det J_S ≠ 0` (constraint singularities and the parallel factor):
/// PROVED when the interval enclosures of both factors of [`js_factors_box`] exclude 0;
/// VIOLATED when a factor (float, [`js_factors_at`]) changes sign between the centre and
/// a corner (witness located by bisection on the segment, where `det J_S` changes sign)
/// or is exactly 0 at the centre; else UNDECIDED. Returns (code, witness).
pub fn constraint_box(model: &H4Model, lo: &[f64; 4], hi: &[f64; 4], branch: f64) -> (u8, [f64; 4]) {
    let nan = [f64::NAN; 4];
    if (0..4).any(|k| !(lo[k].is_finite() && hi[k].is_finite() && lo[k] <= hi[k])) {
        return (super::UNDECIDED, nan);
    }
    let x: X4 = std::array::from_fn(|k| I::new(lo[k], hi[k]));
    if let Some(f) = js_factors_box(model, &x, branch) {
        if f.iter().all(|v| !v.is_empty() && !v.contains(0.0)) {
            return (super::PROVED, nan);
        }
    }
    let pts = samples4(lo, hi);
    let vals: Vec<Option<[f64; 2]>> = pts.iter().map(|p| js_factors_at(model, p, branch)).collect();
    if let Some(v0) = vals[0] {
        for s in 0..2 {
            if v0[s] == 0.0 {
                return (super::VIOLATED, pts[0]);
            }
        }
        for (k, v) in vals.iter().enumerate().skip(1) {
            if let Some(v) = v {
                for s in 0..2 {
                    if v[s].is_finite() && v0[s].is_finite() && v[s].signum() != v0[s].signum() {
                        if let Some(w) = bisect_sign(&pts[0], &pts[k], v0[s], |p| js_factors_at(model, p, branch).map(|f| f[s])) {
                            return (super::VIOLATED, w);
                        }
                    }
                }
            }
        }
    }
    (super::UNDECIDED, nan)
}

/// What the "limits" property checks: the actuator stroke and the ball-joint cones of
/// `lim` (only its `checks.stroke` / `checks.cone` flags and the fields they use), and the
/// rotation range `[theta_min, theta_max]` (None = not checked). Every pose must also be
/// reachable (IK real with the branch).
#[derive(Debug, Clone)]
pub struct H4LimitSpec {
    pub lim: crate::h4_architecture::H4Limits,
    pub theta: Option<(f64, f64)>,
}

/// Float limit check at a pose: true when the pose violates (unreachable, stroke, cone or
/// rotation range).
fn limits_violated_at(model: &H4Model, spec: &H4LimitSpec, pose: &[f64; 4], branch: f64) -> bool {
    use crate::h4_architecture::{check_limits, FAIL_CONE, FAIL_STROKE, LIM_W};
    if let Some((a, b)) = spec.theta {
        if !(a <= pose[3] && pose[3] <= b) {
            return true;
        }
    }
    let ik = crate::h4::kinematics::inverse_kinematics(model, pose, &[branch; 4]);
    if ik.status != crate::status::Status::Ok {
        return true;
    }
    let mut out = [0.0; LIM_W];
    check_limits(model, &spec.lim, pose, &ik.q, &mut out) & (FAIL_STROKE | FAIL_CONE) != 0
}

/// Box test of the limits of `spec`: PROVED when the IK is real over the whole box, every
/// `q_i` enclosure lies in `[q_min_i, q_max_i]`, the cone cosines `A_iB_i·n_A/M_i` and
/// `−A_iB_i·n_B/M_i` (|A_iB_i| = M_i exactly on the closure) are ≥ cos(cone_max), and θ
/// lies in the range; VIOLATED with the first float sample (centre, corners) that
/// violates; else UNDECIDED.
pub fn limits_box(model: &H4Model, spec: &H4LimitSpec, lo: &[f64; 4], hi: &[f64; 4], branch: f64) -> (u8, [f64; 4]) {
    let nan = [f64::NAN; 4];
    if (0..4).any(|k| !(lo[k].is_finite() && hi[k].is_finite() && lo[k] <= hi[k])) {
        return (super::UNDECIDED, nan);
    }
    let x: X4 = std::array::from_fn(|k| I::new(lo[k], hi[k]));
    let ck = spec.lim.checks;
    let theta_ok = spec.theta.is_none_or(|(a, b)| a <= lo[3] && hi[3] <= b);
    if theta_ok {
        if let Some(ch) = chains_box(model, &x, branch) {
            let cmax = I::point(spec.lim.cone_max).cos().hi;
            let ok = (0..4).all(|i| {
                let (ab, q, _) = ch[i];
                let stroke = !ck.stroke || (spec.lim.q_min[i] <= q.lo && q.hi <= spec.lim.q_max[i]);
                let cone = !ck.cone || {
                    let m = I::point(model.rod_lengths[i]);
                    let (na, nb) = (spec.lim.normal_a[i], spec.lim.normal_b[i]);
                    let da = sum((0..3).map(|k| ab[k] * na[k])) / m;
                    let db = -(sum((0..3).map(|k| ab[k] * nb[k])) / m);
                    !da.is_empty() && !db.is_empty() && da.lo >= cmax && db.lo >= cmax
                };
                stroke && cone && !q.is_empty()
            });
            if ok {
                return (super::PROVED, nan);
            }
        }
    }
    for p in samples4(lo, hi) {
        if limits_violated_at(model, spec, &p, branch) {
            return (super::VIOLATED, p);
        }
    }
    (super::UNDECIDED, nan)
}

/// Result of one H4 box.
#[derive(Debug, Clone, Copy)]
pub struct H4Outcome {
    pub codes: [u8; H4_N_PROPS],
    pub witness: [[f64; 4]; H4_N_PROPS],
}

/// Evaluate the properties marked in `todo` on one box: "nonsingular" (det J⁻¹ ≠ 0 by
/// [`nonsingular_box`] and det J_S ≠ 0 by [`constraint_box`]: proved when both are,
/// violated when either is), "constraint_nonsingular" ([`constraint_box`]) and "limits"
/// ([`limits_box`]; UNDECIDED when `limits` is None). Codes of unmarked properties are
/// [`super::SKIPPED`].
pub fn eval_h4_box(model: &H4Model, lo: &[f64; 4], hi: &[f64; 4], branch: f64, todo: [bool; H4_N_PROPS], limits: Option<&H4LimitSpec>) -> H4Outcome {
    let nan = [f64::NAN; 4];
    let mut out = H4Outcome { codes: [super::SKIPPED; H4_N_PROPS], witness: [nan; H4_N_PROPS] };
    let cons = if todo[H4_NONSINGULAR] || todo[H4_CONSTRAINT] { Some(constraint_box(model, lo, hi, branch)) } else { None };
    if todo[H4_NONSINGULAR] {
        let (cj, wj) = nonsingular_box(model, lo, hi, branch);
        let (cc, wc) = cons.unwrap_or((super::UNDECIDED, nan));
        out.codes[H4_NONSINGULAR] = if cj == super::VIOLATED {
            out.witness[H4_NONSINGULAR] = wj;
            super::VIOLATED
        } else if cc == super::VIOLATED {
            out.witness[H4_NONSINGULAR] = wc;
            super::VIOLATED
        } else if cj == super::PROVED && cc == super::PROVED {
            super::PROVED
        } else {
            super::UNDECIDED
        };
    }
    if let (true, Some((c, w))) = (todo[H4_CONSTRAINT], cons) {
        out.codes[H4_CONSTRAINT] = c;
        out.witness[H4_CONSTRAINT] = w;
    }
    if todo[H4_LIMITS] {
        let (c, w) = match limits {
            Some(spec) => limits_box(model, spec, lo, hi, branch),
            None => (super::UNDECIDED, nan),
        };
        out.codes[H4_LIMITS] = c;
        out.witness[H4_LIMITS] = w;
    }
    out
}

/// [`eval_h4_box`] over `n` boxes (`lo`, `hi` row-major (n, 4); `todo` (n, 3) 0/1), on
/// rayon when `parallel`; identical for any thread count.
pub fn eval_h4_boxes(model: &H4Model, lo: &[f64], hi: &[f64], todo: &[u8], branch: f64, limits: Option<&H4LimitSpec>, parallel: bool) -> Vec<H4Outcome> {
    use rayon::prelude::*;
    let n = lo.len() / 4;
    let one = |b: usize| {
        let l: [f64; 4] = std::array::from_fn(|k| lo[4 * b + k]);
        let h: [f64; 4] = std::array::from_fn(|k| hi[4 * b + k]);
        let t: [bool; H4_N_PROPS] = std::array::from_fn(|k| todo[H4_N_PROPS * b + k] != 0);
        eval_h4_box(model, &l, &h, branch, t, limits)
    };
    if parallel {
        (0..n).into_par_iter().map(one).collect()
    } else {
        (0..n).map(one).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chapter_origin_fk_is_certified() {
        let model = H4Model::chapter_example();
        let q = [0.0; 4];
        let sol = crate::h4::fk::forward_kinematics(&model, &q);
        let modes: Vec<[f64; 4]> = sol.modes.iter().map(|m| m.pose).collect();
        let c = certify_fk(&model, &q, &modes, 2_000_000);
        assert!(c.certified, "{} enclosures, {} modes, {} undecided, {} boxes", c.enclosures.len(), modes.len(), c.undecided, c.n_boxes);
        // the origin pose (0, 0, −42, 0) closes every chain with q = 0
        let near = |e: &I, v: f64| e.lo - 1e-9 <= v && v <= e.hi + 1e-9;
        assert!(c.enclosures.iter().any(|e| near(&e[0], 0.0) && near(&e[1], 0.0) && near(&e[2], -42.0)
            && (-2..=2).any(|k| near(&e[3], 2.0 * PI * k as f64))));
        // every enclosure is tiny
        assert!(c.enclosures.iter().all(|e| e.iter().all(|v| v.width() < 1e-8)));
    }

    #[test]
    fn a_missing_mode_is_not_certified() {
        let model = H4Model::chapter_example();
        let q = [0.0; 4];
        let sol = crate::h4::fk::forward_kinematics(&model, &q);
        let modes: Vec<[f64; 4]> = sol.modes.iter().map(|m| m.pose).collect();
        assert!(!modes.is_empty());
        let c = certify_fk(&model, &q, &modes[1..], 2_000_000);
        assert!(!c.certified);
    }
    fn spec(q_max: f64) -> H4LimitSpec {
        use crate::h4_architecture::LimitChecks;
        let m = H4Model::chapter_example();
        let mut lim = crate::h4_architecture::H4Limits::home_centred(&m, &[0.0, 0.0, -42.0, 0.0]).unwrap();
        lim.q_max = [q_max; 4];
        lim.checks = LimitChecks { stroke: true, cone: true, rod_rod: false, parallelograms: false, rod_rail: false, rod_nacelle: false, nacelle_self: false };
        H4LimitSpec { lim, theta: Some((-PI, PI)) }
    }

    #[test]
    fn home_box_all_proved() {
        let model = H4Model::chapter_example();
        let lo = [-0.5, -0.5, -42.5, -0.02];
        let hi = [0.5, 0.5, -41.5, 0.02];
        let o = eval_h4_box(&model, &lo, &hi, 1.0, [true; 3], Some(&spec(40.0)));
        assert_eq!(o.codes, [crate::certify::PROVED; 3], "{o:?}");
        // without limits the limits property stays undecided; skipped ones are skipped
        let o = eval_h4_box(&model, &lo, &hi, 1.0, [false, true, true], None);
        assert_eq!(o.codes, [crate::certify::SKIPPED, crate::certify::PROVED, crate::certify::UNDECIDED]);
    }

    #[test]
    fn architecture_pose_box_violated_on_a_zero() {
        // chapter §4.4, Eq. (62): det J_S changes sign near (−9.5812, −9.4130, z, −1.5080)
        // (the box is reachable; the parallel factor takes both signs at its corners)
        let model = H4Model::chapter_example();
        let c = [-9.5812, -9.4130, 0.0, -1.5080];
        let h = [0.01, 0.01, 0.01, 0.001];
        let lo: [f64; 4] = std::array::from_fn(|k| c[k] - h[k]);
        let hi: [f64; 4] = std::array::from_fn(|k| c[k] + h[k]);
        let (code, w) = constraint_box(&model, &lo, &hi, 1.0);
        assert_eq!(code, crate::certify::VIOLATED);
        assert!((0..4).all(|k| lo[k] <= w[k] && w[k] <= hi[k]));
        // one factor of det J_S is ~0 at the witness against its size at the box centre
        let f = js_factors_at(&model, &w, 1.0).unwrap();
        let f0 = js_factors_at(&model, &c, 1.0).unwrap();
        assert!((0..2).any(|s| f[s].abs() < 1e-9 * f0[s].abs()), "{f:?} vs {f0:?}");
    }

    #[test]
    fn stroke_bound_violated() {
        let model = H4Model::chapter_example();
        let lo = [-0.5, -0.5, -42.5, -0.02];
        let hi = [0.5, 0.5, -41.5, 0.02];
        let (code, w) = limits_box(&model, &spec(0.1), &lo, &hi, 1.0);
        assert_eq!(code, crate::certify::VIOLATED);
        let ik = crate::h4::kinematics::inverse_kinematics(&model, &w, &[1.0; 4]);
        assert!(ik.q.iter().any(|&q| q > 0.1));
    }
}
