//! Certified answers over boxes of poses (issue 14): per box and property, *proved*
//! (holds at every pose of the box, shown in interval arithmetic), *violated* (a float
//! witness pose inside the box violates it) or *undecided* (split further). The bisection
//! work list lives in the Python driver (`parakin.certify`); this module evaluates one
//! box, and [`eval_cable_boxes`] a batch of boxes on rayon (each box is independent, so
//! the verdicts do not depend on the thread count).
//!
//! Tests, per property (the derivations are in `docs/derivations/intervals.md`):
//! - nonsingular: J(box) enclosed by the interval kinematics, C = J(c)⁻¹ (m = 6) or
//!   (J(c)ᵀJ(c))⁻¹J(c)ᵀ (m > 6) in floats; ‖I − C·J(box)‖∞ < 1 in interval arithmetic ⇒
//!   C·J is invertible for every J in the box ⇒ J has full rank 6 everywhere. Violated
//!   (m = 6): det J has opposite signs at two sample points (centre, corners) ⇒ by the
//!   intermediate value theorem det J = 0 on the segment; the witness is located by
//!   bisection on it.
//! - lengths: the length enclosures inside [l_min, l_max]; violated if a sample is outside.
//! - force_feasible (m = 6): Jᵀ f = w over the box enclosed by the preconditioned
//!   Krawczyk operator (β = ‖I − C Aᵀ‖∞ < 1 gives the a-priori enclosure
//!   x̃ ± ‖C(w − A x̃)‖∞ / (1 − β), refined by K(X) = x̃ + C(w − A x̃) + (I − C A)(X − x̃));
//!   proved if the enclosure lies in [f_min, f_max]; violated if the float solution at a
//!   sample leaves the bounds. m > 6 (`force.rs`): a tension field certified over the box
//!   (six tensions enclosed by the same Krawczyk operator, the others held constant);
//!   violated when the float bounded least squares is infeasible at a sample. A list of
//!   wrenches: every one is checked.

mod force;
pub mod h4;
pub mod kin;

use crate::cable::kinematics::{inverse_kinematics, jacobian_into, CableData};
use crate::cable::CableModel;
use crate::interval::{sum, Interval as I};
use crate::status::Status;
use kin::{box_kinematics, box_of, cross, mat_vec, BoxKin};
use rayon::prelude::*;

/// Verdict codes per box and property.
pub const UNDECIDED: u8 = 0;
pub const PROVED: u8 = 1;
pub const VIOLATED: u8 = 2;
/// Property not evaluated for this box (already decided for the parent, or not asked).
pub const SKIPPED: u8 = 3;

/// Properties, in this order in the code arrays.
pub const NONSINGULAR: usize = 0;
pub const LENGTHS: usize = 1;
pub const FORCE: usize = 2;
pub const N_PROPS: usize = 3;

/// What to certify (an absent field is not checked).
#[derive(Debug, Clone)]
pub struct CableProps {
    pub nonsingular: bool,
    /// `(l_min, l_max)`.
    pub lengths: Option<(f64, f64)>,
    /// Force feasibility: bounds per cable and the external wrench (`None` = the
    /// platform weight at its centre of mass).
    pub force: Option<ForceSpec>,
}

#[derive(Debug, Clone)]
pub struct ForceSpec {
    pub f_min: Vec<f64>,
    pub f_max: Vec<f64>,
    /// Applied wrenches that must all be feasible (the vertices of a wrench set); empty =
    /// the platform weight at its centre of mass (rotating with the platform).
    pub wrenches: Vec<[f64; 6]>,
}

impl ForceSpec {
    /// The wrenches to check: `None` stands for the platform weight.
    fn list(&self) -> Vec<Option<&[f64; 6]>> {
        if self.wrenches.is_empty() {
            vec![None]
        } else {
            self.wrenches.iter().map(Some).collect()
        }
    }
}

/// Result of one box.
#[derive(Debug, Clone, Copy)]
pub struct BoxOutcome {
    pub codes: [u8; N_PROPS],
    /// Witness pose per property (NaN unless violated).
    pub witness: [[f64; 6]; N_PROPS],
    /// Suggested split dimension: the largest `‖C (J(c + h_d e_d) − J(c))‖∞` over the
    /// dimensions of non-zero width (h_d the half width; C the preconditioner, or the
    /// identity); −1 when the box is degenerate. A heuristic only (floats).
    pub split: i32,
}

// ---------------------------------------------------------------- float helpers

/// Inverse of a square matrix (n ≤ 6, row-major Vec) by Gauss-Jordan with partial
/// pivoting; `None` when singular in floats. Only a preconditioner: its accuracy does not
/// affect the rigour of the tests that use it.
fn inverse(a: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let n = a.len();
    let mut m: Vec<Vec<f64>> = a.to_vec();
    let mut inv: Vec<Vec<f64>> = (0..n).map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect()).collect();
    for c in 0..n {
        let p = (c..n).max_by(|&x, &y| m[x][c].abs().total_cmp(&m[y][c].abs()))?;
        if !(m[p][c].abs() > 0.0) || !m[p][c].is_finite() {
            return None;
        }
        m.swap(c, p);
        inv.swap(c, p);
        let d = m[c][c];
        for j in 0..n {
            m[c][j] /= d;
            inv[c][j] /= d;
        }
        for r in 0..n {
            if r != c {
                let f = m[r][c];
                if f != 0.0 {
                    for j in 0..n {
                        m[r][j] -= f * m[c][j];
                        inv[r][j] -= f * inv[c][j];
                    }
                }
            }
        }
    }
    if inv.iter().flatten().all(|v| v.is_finite()) {
        Some(inv)
    } else {
        None
    }
}

/// Float state at one pose: Jacobian rows (m × 6), lengths, status.
struct FloatAt {
    jac: Vec<[f64; 6]>,
    lengths: Vec<f64>,
    rb_com: [f64; 3],
    ok: bool,
}

fn float_at(model: &CableModel, data: &mut CableData, pose: &[f64; 6]) -> FloatAt {
    let st = inverse_kinematics(model, data, pose);
    let m = model.n_cables();
    let mut flat = vec![0.0; 6 * m];
    jacobian_into(data, &mut flat);
    let jac = flat.chunks_exact(6).map(|r| std::array::from_fn(|k| r[k])).collect();
    let rc = data.rot * model.com;
    FloatAt { jac, lengths: data.lengths.clone(), rb_com: [rc.x, rc.y, rc.z], ok: st == Status::Ok }
}

fn det6(jac: &[[f64; 6]]) -> f64 {
    let a: [[f64; 6]; 6] = std::array::from_fn(|i| jac[i]);
    crate::small::det6(a)
}

/// Float wrench at a pose (`None` = the platform weight).
fn wrench_at(model: &CableModel, wrench: Option<&[f64; 6]>, rb_com: &[f64; 3]) -> [f64; 6] {
    match wrench {
        Some(w) => *w,
        None => {
            let fz = -model.mass * model.g;
            // M = (R c) × F with F = (0, 0, fz)
            [0.0, 0.0, fz, rb_com[1] * fz, -rb_com[0] * fz, 0.0]
        }
    }
}

/// Float solution of Jᵀ f = w (m = 6).
fn tensions_at(f: &FloatAt, w: &[f64; 6]) -> Option<[f64; 6]> {
    let at: Vec<Vec<f64>> = (0..6).map(|r| (0..6).map(|c| f.jac[c][r]).collect()).collect();
    let inv = inverse(&at)?;
    Some(std::array::from_fn(|i| (0..6).map(|j| inv[i][j] * w[j]).sum()))
}

// ---------------------------------------------------------------- interval helpers

/// Upper bound of ‖I − C·A‖∞ for a float C (6 × n) and interval A (n × 6); also returns
/// the interval matrix G = I − C·A.
fn contraction(c: &[Vec<f64>], a: &[[I; 6]]) -> (f64, [[I; 6]; 6]) {
    let n = a.len();
    let mut g = [[I::ZERO; 6]; 6];
    let mut beta = 0.0f64;
    for i in 0..6 {
        let mut row = I::ZERO;
        for j in 0..6 {
            let ca = sum((0..n).map(|k| a[k][j] * c[i][k]));
            let e = if i == j { I::ONE - ca } else { -ca };
            g[i][j] = e;
            row = row + I::point(e.mag());
        }
        if row.is_empty() || row.hi.is_nan() {
            return (f64::INFINITY, g);
        }
        beta = beta.max(row.hi);
    }
    (beta, g)
}

/// The 65 sample poses of a box: centre first, then the 64 corners.
fn samples(lo: &[f64; 6], hi: &[f64; 6]) -> Vec<[f64; 6]> {
    let mut v = Vec::with_capacity(65);
    v.push(std::array::from_fn(|k| crate::interval::Interval::new(lo[k], hi[k]).mid()));
    for mask in 0..64u32 {
        v.push(std::array::from_fn(|k| if mask >> k & 1 == 1 { hi[k] } else { lo[k] }));
    }
    v
}

/// Bisection on the segment p→q (det of opposite signs at the ends): a pose where det J
/// changes sign within one float step, or is zero.
fn locate_zero(model: &CableModel, data: &mut CableData, p: &[f64; 6], q: &[f64; 6], dp: f64) -> [f64; 6] {
    let at = |t: f64| -> [f64; 6] { std::array::from_fn(|k| p[k] + t * (q[k] - p[k])) };
    let (mut a, mut b) = (0.0f64, 1.0f64);
    let sa = dp.signum();
    for _ in 0..80 {
        let mid = 0.5 * (a + b);
        if mid <= a || mid >= b {
            break;
        }
        let f = float_at(model, data, &at(mid));
        let d = det6(&f.jac);
        if d == 0.0 {
            return at(mid);
        }
        if d.signum() == sa {
            a = mid;
        } else {
            b = mid;
        }
    }
    at(0.5 * (a + b))
}

// ---------------------------------------------------------------- one box

/// Evaluate the properties not marked [`SKIPPED`] in `todo` on the box `[lo, hi]`.
pub fn eval_cable_box(model: &CableModel, props: &CableProps, lo: &[f64; 6], hi: &[f64; 6], todo: [bool; N_PROPS]) -> BoxOutcome {
    let nan = [f64::NAN; 6];
    let mut out = BoxOutcome { codes: [SKIPPED; N_PROPS], witness: [nan; N_PROPS], split: -1 };
    let want = [todo[NONSINGULAR] && props.nonsingular, todo[LENGTHS] && props.lengths.is_some(), todo[FORCE] && props.force.is_some()];
    for k in 0..N_PROPS {
        if want[k] {
            out.codes[k] = UNDECIDED;
        }
    }
    if !want.iter().any(|&w| w) {
        return out;
    }
    if (0..6).any(|k| !(lo[k].is_finite() && hi[k].is_finite() && lo[k] <= hi[k])) {
        return out;
    }
    let m = model.n_cables();
    let bk: BoxKin = box_kinematics(model, &box_of(lo, hi));
    let mut data = CableData::new(model);
    let pts = samples(lo, hi);
    let centre = float_at(model, &mut data, &pts[0]);
    let centre = &centre;
    // the 65 float samples, computed only when some property is not proved
    let mut fl_cache: Option<Vec<FloatAt>> = None;
    // preconditioner from the centre Jacobian
    let precond: Option<Vec<Vec<f64>>> = if centre.ok {
        if m == 6 {
            let j: Vec<Vec<f64>> = centre.jac.iter().map(|r| r.to_vec()).collect();
            inverse(&j)
        } else {
            let jtj: Vec<Vec<f64>> = (0..6).map(|a| (0..6).map(|b| (0..m).map(|i| centre.jac[i][a] * centre.jac[i][b]).sum()).collect()).collect();
            inverse(&jtj).map(|n| (0..6).map(|a| (0..m).map(|i| (0..6).map(|b| n[a][b] * centre.jac[i][b]).sum()).collect()).collect())
        }
    } else {
        None
    };

    if want[NONSINGULAR] {
        if let Some(c) = &precond {
            let (beta, _) = contraction(c, &bk.jac);
            if beta < 1.0 {
                out.codes[NONSINGULAR] = PROVED;
            }
        }
        if out.codes[NONSINGULAR] != PROVED && m == 6 {
            let fl = fl_cache.get_or_insert_with(|| pts.iter().map(|p| float_at(model, &mut data, p)).collect());
            let dets: Vec<f64> = fl.iter().map(|f| if f.ok { det6(&f.jac) } else { f64::NAN }).collect();
            if let Some(z) = dets.iter().position(|&d| d == 0.0) {
                out.codes[NONSINGULAR] = VIOLATED;
                out.witness[NONSINGULAR] = pts[z];
            } else if dets[0].is_finite() {
                if let Some(k) = dets.iter().position(|d| d.is_finite() && d.signum() != dets[0].signum()) {
                    out.codes[NONSINGULAR] = VIOLATED;
                    out.witness[NONSINGULAR] = locate_zero(model, &mut data, &pts[0], &pts[k], dets[0]);
                }
            }
        }
    }

    if let (true, Some((lmin, lmax))) = (want[LENGTHS], props.lengths) {
        if bk.lengths.iter().all(|l| lmin <= l.lo && l.hi <= lmax) {
            out.codes[LENGTHS] = PROVED;
        } else if let Some(k) = fl_cache.get_or_insert_with(|| pts.iter().map(|p| float_at(model, &mut data, p)).collect()).iter().position(|f| f.lengths.iter().any(|&l| l < lmin || l > lmax)) {
            out.codes[LENGTHS] = VIOLATED;
            out.witness[LENGTHS] = pts[k];
        }
    }

    if let (true, Some(spec)) = (want[FORCE], &props.force) {
        // every wrench of the list must be proved; one violated wrench violates
        let mut all_proved = true;
        for wr in spec.list() {
            let code = if m == 6 { force_box(model, spec, wr, &bk, centre) } else { force::redundant_box(model, spec, wr, &bk, centre) };
            if code == PROVED {
                continue;
            }
            all_proved = false;
            let fl = fl_cache.get_or_insert_with(|| pts.iter().map(|p| float_at(model, &mut data, p)).collect());
            if let Some(k) = force_witness(model, spec, wr, fl) {
                out.codes[FORCE] = VIOLATED;
                out.witness[FORCE] = pts[k];
                break;
            }
        }
        if all_proved {
            out.codes[FORCE] = PROVED;
        }
    }
    if out.codes.iter().any(|&c| c == UNDECIDED || c == VIOLATED) {
        out.split = split_dim(model, &mut data, lo, hi, centre, precond.as_ref());
    }
    out
}

/// The first float sample at which `wrench` is infeasible: m = 6, `J⁻ᵀ w` leaves the
/// bounds by more than 1e-9 of its size; m > 6, the bounded least squares of
/// [`crate::forces::force_feasibility`] says "infeasible" (residual above 1e3 times its
/// tolerance, a verdict exact at double precision).
fn force_witness(model: &CableModel, spec: &ForceSpec, wrench: Option<&[f64; 6]>, fl: &[FloatAt]) -> Option<usize> {
    let m = model.n_cables();
    let mut ws = force::WitnessWork::new(spec, m);
    for (k, f) in fl.iter().enumerate() {
        if !f.ok {
            continue;
        }
        let w = wrench_at(model, wrench, &f.rb_com);
        if m == 6 {
            if let Some(t) = tensions_at(f, &w) {
                let scale = t.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                let tol = 1e-9 * scale;
                if (0..6).any(|i| t[i] < spec.f_min[i] - tol || t[i] > spec.f_max[i] + tol) {
                    return Some(k);
                }
            }
        } else if force::infeasible_at(f, m, &w, spec, &mut ws) {
            return Some(k);
        }
    }
    None
}

fn split_dim(model: &CableModel, data: &mut CableData, lo: &[f64; 6], hi: &[f64; 6], centre: &FloatAt, c: Option<&Vec<Vec<f64>>>) -> i32 {
    let mut best = (-1i32, -1.0f64);
    let cp: [f64; 6] = std::array::from_fn(|k| I::new(lo[k], hi[k]).mid());
    for d in 0..6 {
        let h = 0.5 * (hi[d] - lo[d]);
        if !(h > 0.0) {
            continue;
        }
        let mut p = cp;
        p[d] = hi[d];
        let f = float_at(model, data, &p);
        let m = model.n_cables();
        let mut norm = 0.0f64;
        match c {
            Some(c) => {
                for i in 0..6 {
                    let mut row = 0.0;
                    for j in 0..6 {
                        row += (0..m).map(|k| c[i][k] * (f.jac[k][j] - centre.jac[k][j])).sum::<f64>().abs();
                    }
                    norm = norm.max(row);
                }
            }
            None => {
                for k in 0..m {
                    norm = norm.max((0..6).map(|j| (f.jac[k][j] - centre.jac[k][j]).abs()).sum());
                }
            }
        }
        // a NaN sensitivity ranks last; ties keep the lower dimension (deterministic)
        let norm = if norm.is_finite() { norm } else { 0.0 };
        if norm > best.1 {
            best = (d as i32, norm);
        }
    }
    best.0
}

/// Interval wrench over the box (`None` = the platform weight).
fn wrench_box(model: &CableModel, wrench: Option<&[f64; 6]>, bk: &BoxKin) -> [I; 6] {
    match wrench {
        Some(w) => std::array::from_fn(|k| I::point(w[k])),
        None => {
            let rc = mat_vec(&bk.rot, &[model.com.x, model.com.y, model.com.z]);
            let f = [I::ZERO, I::ZERO, I::point(-model.mass) * model.g];
            let mm = cross(&rc, &f);
            [f[0], f[1], f[2], mm[0], mm[1], mm[2]]
        }
    }
}

/// Enclosure of the tensions over the box: the cables `s` solve
/// `Σ_{j∈s} J_j(x)ᵀ f_j = w(x) − Σ_{k∉s} J_k(x)ᵀ f_k` with the other tensions held at the
/// floats `fixed[k]` (`fixed[s[j]]` is ignored). Preconditioned Krawczyk operator on the
/// 6 × 6 system `A = [J_sᵀ](box)`: `C = A(c)⁻¹`, `x̃ = C r(c)`; with
/// `β = ‖I − C A‖∞ < 1` every solution satisfies `‖f_s − x̃‖∞ ≤ ‖C(w − A_all f̃)‖∞ / (1 − β)`
/// (f̃ = x̃ on s, `fixed` elsewhere), refined by three steps
/// `X ← X ∩ (x̃ + C(w − A_all f̃) + (I − C A)(X − x̃))`. `None` when the centre is
/// invalid, `A(c)` is singular in floats or `β ≥ 1`.
fn tension_box(model: &CableModel, wrench: Option<&[f64; 6]>, bk: &BoxKin, centre: &FloatAt, s: &[usize; 6], fixed: &[f64]) -> Option<[I; 6]> {
    if !centre.ok {
        return None;
    }
    let m = bk.jac.len();
    let a: Vec<[I; 6]> = (0..6).map(|r| std::array::from_fn(|c| bk.jac[s[c]][r])).collect();
    let at: Vec<Vec<f64>> = (0..6).map(|r| (0..6).map(|c| centre.jac[s[c]][r]).collect()).collect();
    let c = inverse(&at)?;
    let w = wrench_box(model, wrench, bk);
    let wc = wrench_at(model, wrench, &centre.rb_com);
    let in_s = |k: usize| s.contains(&k);
    // right-hand side at the centre (floats; only the choice of x̃ depends on it)
    let rc: [f64; 6] = std::array::from_fn(|i| wc[i] - (0..m).filter(|&k| !in_s(k)).map(|k| centre.jac[k][i] * fixed[k]).sum::<f64>());
    let xt: [f64; 6] = std::array::from_fn(|i| (0..6).map(|j| c[i][j] * rc[j]).sum());
    let mut ft = fixed.to_vec();
    for (j, &k) in s.iter().enumerate() {
        ft[k] = xt[j];
    }
    // residual enclosure z = C (w − A_all f̃) over the box
    let r: [I; 6] = std::array::from_fn(|i| w[i] - sum((0..m).map(|k| bk.jac[k][i] * ft[k])));
    let z: [I; 6] = std::array::from_fn(|i| sum((0..6).map(|k| r[k] * c[i][k])));
    let (beta, g) = contraction(&c, &a);
    if !(beta < 1.0) {
        return None;
    }
    let zn = z.iter().fold(0.0f64, |acc, v| acc.max(v.mag()));
    let rad = (I::point(zn) / (I::ONE - I::point(beta))).hi;
    if !rad.is_finite() {
        return None;
    }
    let mut x: [I; 6] = std::array::from_fn(|i| I::point(xt[i]) + I::new(-rad, rad));
    for _ in 0..3 {
        let d: [I; 6] = std::array::from_fn(|i| x[i] - xt[i]);
        let k: [I; 6] = std::array::from_fn(|i| I::point(xt[i]) + z[i] + sum((0..6).map(|j| g[i][j] * d[j])));
        let nx: [I; 6] = std::array::from_fn(|i| x[i].intersect(&k[i]));
        if nx.iter().any(|v| v.is_empty()) {
            // cannot happen for a sound operator with a solution inside; stay safe
            return None;
        }
        x = nx;
    }
    Some(x)
}

/// m = 6: Krawczyk enclosure of `J⁻ᵀ w` over the box; PROVED if inside the bounds.
fn force_box(model: &CableModel, spec: &ForceSpec, wrench: Option<&[f64; 6]>, bk: &BoxKin, centre: &FloatAt) -> u8 {
    match tension_box(model, wrench, bk, centre, &[0, 1, 2, 3, 4, 5], &[0.0; 6]) {
        Some(x) if (0..6).all(|i| spec.f_min[i] <= x[i].lo && x[i].hi <= spec.f_max[i]) => PROVED,
        _ => UNDECIDED,
    }
}

/// Evaluate `n` boxes (`lo`, `hi` row-major (n, 6); `todo` (n, N_PROPS) 0/1) in parallel.
/// Results are written per box; identical for any thread count.
pub fn eval_cable_boxes(model: &CableModel, props: &CableProps, lo: &[f64], hi: &[f64], todo: &[u8], parallel: bool) -> Vec<BoxOutcome> {
    let n = lo.len() / 6;
    let one = |b: usize| {
        let l: [f64; 6] = std::array::from_fn(|k| lo[6 * b + k]);
        let h: [f64; 6] = std::array::from_fn(|k| hi[6 * b + k]);
        let t: [bool; N_PROPS] = std::array::from_fn(|k| todo[N_PROPS * b + k] != 0);
        eval_cable_box(model, props, &l, &h, t)
    };
    if parallel {
        (0..n).into_par_iter().map(one).collect()
    } else {
        (0..n).map(one).collect()
    }
}

#[cfg(test)]
mod tests;
