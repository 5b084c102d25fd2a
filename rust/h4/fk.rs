//! H4 forward kinematics (chapter §3.2, Eqs. 12-32): every real assembly mode, and
//! real-time tracking. Derivation and pitfalls: `docs/derivations/h4_fk.md`; the Python
//! oracle is `tests/reference/h4_fk.py` (same construction, same tolerances).
//!
//! Closure equations, Eq. (14): `Φ_i = |B_i − A_i|² − M_i² = 0` with `B_i` of Eq. (12) and
//! `A_i = P_i + q_i z_i`. Written as `X·X + 2 X·g_i(θ) + K_i(θ) = 0` (X = (x, y, z)), the
//! pairwise differences are linear in X; Cramer's rule on the pairs (1,2), (3,4), (1,3)
//! and closure 1 give the *direct* polynomial `F` in `T = tan((θ − θ0)/2)`: degree 8 for
//! the chapter's E-pattern (rows (1,2) and (3,4) have constant coefficients because
//! E11 = E12, E13 = E14). The Weierstrass blind spot θ = θ0 + π (leading coefficient
//! `F(θ0 + π)`) is guarded by rotating the half-angle variable (θ0 from
//! [`THETA0_CANDIDATES`]).

use super::model::H4Model;
use crate::batch::{self, rows_of, Done, Exec, Fixed, Threads};
use crate::error::{Error, Result};
use crate::real_roots::{separated_real_roots, MAX_REAL_DEGREE};
use crate::roots::{roots, FLAG_CLOSE_PAIR};
use crate::status::Status;
use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

/// Largest weight of a homogenised trigonometric polynomial handled here (degree 14 in T):
/// the entries of the elimination have weight ≤ 1, so its 3×3 determinants ≤ 3 and `F`
/// ≤ 7 for every E-pattern.
const KMAX: usize = 7;
/// Maximum number of real assembly modes returned per input (padding width of batches).
pub const MAX_MODES: usize = 16;
/// θ0 candidates of the rotation guard, tried in order (θ0 = 0 is the chapter's variable).
pub const THETA0_CANDIDATES: [f64; 5] = [0.0, std::f64::consts::FRAC_PI_2, 1.0, -1.0, 2.0];
/// `|c_lead| / max|c|` under which θ0 is rotated.
pub const THETA0_REL: f64 = 1e-6;
/// Roots with `|Im T| ≤ IMAG_TOL (1 + |T|)` are tried as real (close pairs may come out
/// slightly complex; Newton decides).
pub const IMAG_TOL: f64 = 1e-4;
/// Two modes are the same when `max|ΔX| < DEDUP_TOL (1 + max M)` and `|Δθ| < DEDUP_TOL`.
pub const DEDUP_TOL: f64 = 1e-7;
/// Reciprocal condition number (of the closure Jacobian with its θ column divided by h)
/// under which a mode is flagged near-singular (parallel singularity, merging modes).
pub const NEAR_SINGULAR_RCOND: f64 = 1e-6;

// ---------------------------------------------------------------------------------------
// homogenised trigonometric polynomials  p(θ) = c(T) / (1 + T²)^k  (Eq. 32)
// ---------------------------------------------------------------------------------------

/// `c` low power first, `deg c ≤ 2k < N`. The capacity `N` is fixed per stage of the
/// elimination (entries 3, 2×2 minors 5, determinants 7, `F` 2 KMAX + 1): a product's
/// capacity covers the sum of the operands' weights by a compile-time check, so the
/// weight bound of [`KMAX`] is proven by the types and no operation can fail. The
/// coefficients above `2k` are zero, so the loops run over the whole capacity (constant
/// bounds, unrolled): the extra terms are exact zeros.
#[derive(Clone, Copy, Debug)]
struct Tp<const N: usize> {
    c: [f64; N],
    k: usize,
}

#[allow(clippy::needless_range_loop)]
impl<const N: usize> Tp<N> {
    #[inline(always)]
    fn konst(v: f64) -> Tp<N> {
        let mut c = [0.0; N];
        c[0] = v;
        Tp { c, k: 0 }
    }
    /// Times `(1 + T²)^(k − self.k)`, one factor at a time: `n_i = c_i + c_{i−2}`
    /// (`k ≤ (N − 1)/2`; a larger `k` stops at the capacity).
    #[inline(always)]
    fn lift(&self, k: usize) -> Tp<N> {
        let mut out = *self;
        while out.k < k && 2 * out.k + 2 < N {
            let mut n = [0.0; N];
            for i in 0..N - 2 {
                n[i] += out.c[i];
                n[i + 2] += out.c[i];
            }
            n[N - 2] += out.c[N - 2];
            n[N - 1] += out.c[N - 1];
            out.c = n;
            out.k += 1;
        }
        out
    }
    #[inline(always)]
    fn add(&self, o: &Tp<N>) -> Tp<N> {
        let k = self.k.max(o.k);
        let mut c = [0.0; N];
        if self.k == k && o.k == k {
            // no lifting (the common case): no copies
            for i in 0..N {
                c[i] = self.c[i] + o.c[i];
            }
            return Tp { c, k };
        }
        let (a, b) = (self.lift(k), o.lift(k));
        for i in 0..N {
            c[i] = a.c[i] + b.c[i];
        }
        Tp { c, k }
    }
    /// `a − b` (lifting as [`add`](Self::add); `a + (−1·b)` is `a − b` exactly).
    #[inline(always)]
    fn sub(&self, o: &Tp<N>) -> Tp<N> {
        let k = self.k.max(o.k);
        let mut c = [0.0; N];
        if self.k == k && o.k == k {
            for i in 0..N {
                c[i] = self.c[i] - o.c[i];
            }
            return Tp { c, k };
        }
        let (a, b) = (self.lift(k), o.lift(k));
        for i in 0..N {
            c[i] = a.c[i] - b.c[i];
        }
        Tp { c, k }
    }
    #[inline(always)]
    fn scale(&self, s: f64) -> Tp<N> {
        let mut out = *self;
        for v in out.c.iter_mut() {
            *v *= s;
        }
        out
    }
    /// Product (coefficient convolution, zero coefficients of `self` skipped); `C ≥ N + B − 1`
    /// is checked at compile time, so `2 (k_a + k_b) < C`.
    #[inline(always)]
    fn mul<const B: usize, const C: usize>(&self, o: &Tp<B>) -> Tp<C> {
        const { assert!(C + 1 >= N + B) };
        let mut c = [0.0; C];
        for i in 0..N {
            let ai = self.c[i];
            if ai == 0.0 {
                continue;
            }
            for j in 0..B {
                c[i + j] += ai * o.c[j];
            }
        }
        Tp { c, k: self.k + o.k }
    }
}

impl<const N: usize> Tp<N> {
    /// [`mul`](Self::mul) without skipping the zero coefficients of `self`: for finite
    /// operands bitwise the same (a skipped `±0` product added to an accumulator that
    /// started at `+0` changes nothing), straight-line code.
    #[inline(always)]
    fn mul_dense<const B: usize, const C: usize>(&self, o: &Tp<B>) -> Tp<C> {
        const { assert!(C + 1 >= N + B) };
        let mut c = [0.0; C];
        for i in 0..N {
            for j in 0..B {
                c[i + j] += self.c[i] * o.c[j];
            }
        }
        Tp { c, k: self.k + o.k }
    }
    /// Zero-padded (`+0`) to capacity `M ≥ N`, same `k`.
    #[inline(always)]
    fn widen<const M: usize>(&self) -> Tp<M> {
        const { assert!(M >= N) };
        let mut c = [0.0; M];
        c[..N].copy_from_slice(&self.c);
        Tp { c, k: self.k }
    }
}

impl Tp<3> {
    /// `α cos θ + β sin θ + γ` with θ = θ0 + φ, T = tan(φ/2): `[γ+a, 2b, γ−a]` (low first);
    /// `sc0 = θ0.sin_cos()`.
    #[inline(always)]
    fn lin(alpha: f64, beta: f64, gamma: f64, sc0: (f64, f64)) -> Tp<3> {
        if alpha == 0.0 && beta == 0.0 {
            return Tp::konst(gamma);
        }
        let (s0, c0) = sc0;
        let a = alpha * c0 + beta * s0;
        let b = -alpha * s0 + beta * c0;
        Tp { c: [gamma + a, 2.0 * b, gamma - a], k: 1 }
    }
}

/// `det r` and Cramer's numerators `det r_c` (`r` with column `c` replaced by `v`), each
/// expanded along row 0 as `e00 (e11 e22 − e12 e21) − e01 (e10 e22 − e12 e20)
/// + e02 (e10 e21 − e11 e20)`. The 2×2 minors that the four determinants have in common
/// are formed once (24 products instead of 36); every product keeps its operand order and
/// every difference its operands, so the results are bitwise those of four separate
/// expansions.
fn cramer3(r: &[[Tp<3>; 3]; 3], v: &[Tp<3>; 3]) -> (Tp<7>, [Tp<7>; 3]) {
    let m = |a: &Tp<3>, b: &Tp<3>| -> Tp<5> { a.mul(b) };
    let m2 = |a: &Tp<3>, b: &Tp<5>| -> Tp<7> { a.mul(b) };
    // minors of r (columns 12, 02, 01 of rows 1-2)
    let t0 = m(&r[1][1], &r[2][2]).sub(&m(&r[1][2], &r[2][1]));
    let t1 = m(&r[1][0], &r[2][2]).sub(&m(&r[1][2], &r[2][0]));
    let t2 = m(&r[1][0], &r[2][1]).sub(&m(&r[1][1], &r[2][0]));
    // minors with a column replaced by v: a is t1 with column 0 replaced and t0 with
    // column 1 replaced; c is t2 with column 1 and t1 with column 2 replaced; p − q is t2
    // with column 0 replaced, q − p t0 with column 2 replaced
    let a = m(&v[1], &r[2][2]).sub(&m(&r[1][2], &v[2]));
    let c = m(&r[1][0], &v[2]).sub(&m(&v[1], &r[2][0]));
    let (p, q) = (m(&v[1], &r[2][1]), m(&r[1][1], &v[2]));
    let (b, b_sw) = (p.sub(&q), q.sub(&p));
    let (e00, e01, e02) = (&r[0][0], &r[0][1], &r[0][2]);
    let d = m2(e00, &t0).sub(&m2(e01, &t1)).add(&m2(e02, &t2));
    let n0 = m2(&v[0], &t0).sub(&m2(e01, &a)).add(&m2(e02, &b));
    let n1 = m2(e00, &a).sub(&m2(&v[0], &t1)).add(&m2(e02, &c));
    let n2 = m2(e00, &b_sw).sub(&m2(e01, &c)).add(&m2(&v[0], &t2));
    (d, [n0, n1, n2])
}

/// Trig-linear coefficients `(α, β, γ)` of `g_i` (three components) and `K_i`.
fn closure_terms(model: &H4Model, a: &[Vector3<f64>; 4]) -> ([[[f64; 3]; 3]; 4], [[f64; 3]; 4]) {
    let (h, d) = (model.h, model.d);
    let mut g = [[[0.0; 3]; 3]; 4];
    let mut k = [[0.0; 3]; 4];
    for i in 0..4 {
        let (e1, e2) = (model.e1[i], model.e2[i]);
        let (ax, ay, az) = (a[i].x, a[i].y, a[i].z);
        g[i] = [[h * e1, 0.0, -ax], [0.0, h * e1, d * e2 - ay], [0.0, 0.0, -az]];
        let m = model.rod_lengths[i];
        k[i] = [
            -2.0 * h * e1 * ax,
            2.0 * h * e1 * (d * e2 - ay),
            h * h + ax * ax + (d * e2 - ay) * (d * e2 - ay) + az * az - m * m,
        ];
    }
    (g, k)
}

/// Actuator points `A_i = P_i + q_i z_i`.
pub fn actuator_points(model: &H4Model, q: &[f64; 4]) -> [Vector3<f64>; 4] {
    let a = |i: usize| model.rail_origins[i] + q[i] * model.rail_dirs[i];
    [a(0), a(1), a(2), a(3)]
}

/// Pairs of chains (0-based) of the direct elimination.
const DIRECT_PAIRS: [(usize, usize); 3] = [(0, 1), (2, 3), (0, 2)];

/// Direct (minimal) FK polynomial in `T = tan((θ − θ0)/2)`, coefficients **highest power
/// first**: `F = N·N + 2 D3 N·g_1 + D3² K_1` (closure 1 times `D3²` with `X = N/D3`, Cramer
/// on the differences of Eq. 14 for the pairs (1,2), (3,4), (1,3)). Degree 8 (9
/// coefficients) for the chapter's E-pattern; other E-patterns give up to 2·7 + 1.
/// The leading coefficient equals `F(θ0 + π)`.
pub fn fk_polynomial(model: &H4Model, q: &[f64; 4], theta0: f64) -> Result<Vec<f64>> {
    let (c, n) = fk_polynomial_arr(model, q, theta0);
    Ok(c[..n].to_vec())
}

/// Coefficient slots of [`fk_polynomial_arr`].
const NCOEF: usize = 2 * KMAX + 1;

/// [`fk_polynomial`] into a stack array: `(coefficients highest first, count)`.
fn fk_polynomial_arr(model: &H4Model, q: &[f64; 4], theta0: f64) -> ([f64; NCOEF], usize) {
    let a = actuator_points(model, q);
    let (g, k) = closure_terms(model, &a);
    // one sin_cos of θ0 for all the trigonometric-linear entries (θ0 = 0: exactly (0, 1))
    let sc0 = if theta0 == 0.0 { (theta0, 1.0) } else { theta0.sin_cos() };
    let lin = |u: &[f64; 3], v: &[f64; 3], s: f64| Tp::lin(s * (u[0] - v[0]), s * (u[1] - v[1]), s * (u[2] - v[2]), sc0);
    let mut r = [[Tp::konst(0.0); 3]; 3];
    let mut rhs = [Tp::konst(0.0); 3];
    for (m, &(i, j)) in DIRECT_PAIRS.iter().enumerate() {
        for c in 0..3 {
            r[m][c] = lin(&g[i][c], &g[j][c], 2.0);
        }
        rhs[m] = lin(&k[i], &k[j], -1.0);
    }
    let g1c = |c: usize| Tp::lin(g[0][c][0], g[0][c][1], g[0][c][2], sc0);
    let g1 = [g1c(0), g1c(1), g1c(2)];
    let k1 = Tp::lin(k[0][0], k[0][1], k[0][2], sc0);
    // the chapter's E-pattern (rows (1,2) and (3,4) constant, everything else of weight 1)
    // with every intermediate finite (|entries| < 1e30: products of at most eight of them
    // in sums of ≤ 15 terms stay below 1e230): the same arithmetic on exact capacities
    let small = |v: f64| v.abs() < 1e30;
    let pattern = r[0].iter().chain(r[1].iter()).all(|e| e.k == 0)
        && r[2][2].k == 0
        && r[2][..2].iter().chain(rhs.iter()).chain(g1[..2].iter()).all(|e| e.k == 1)
        && g1[2].k == 0
        && k1.k == 1;
    if pattern && theta0.is_finite() && g.iter().flatten().flatten().all(|&v| small(v)) && k.iter().flatten().all(|&v| small(v)) {
        return fk_polynomial_const_rows(&r, &rhs, &g1, &k1);
    }
    let (d3, nn) = cramer3(&r, &rhs);
    const W: usize = NCOEF;
    let sq = |u: &Tp<7>| -> Tp<W> { u.mul(u) };
    let ngt = |u: &Tp<7>, v: &Tp<3>| -> Tp<9> { u.mul(v) };
    let nsq = sq(&nn[0]).add(&sq(&nn[1])).add(&sq(&nn[2]));
    let ng = ngt(&nn[0], &g1[0]).add(&ngt(&nn[1], &g1[1])).add(&ngt(&nn[2], &g1[2]));
    let d3ng: Tp<W> = d3.mul::<9, W>(&ng).scale(2.0);
    let d3sq: Tp<13> = d3.mul(&d3);
    let f = nsq.add(&d3ng).add(&d3sq.mul::<3, W>(&k1));
    let w = f.k.max(4);
    let f = f.lift(w);
    let mut out = [0.0; NCOEF];
    let n = (2 * w + 1).min(NCOEF);
    for (o, i) in out.iter_mut().zip((0..n).rev()) {
        *o = f.c[i];
    }
    (out, n)
}

/// [`cramer3`] and the assembly of `F` of [`fk_polynomial_arr`] for the chapter's
/// E-pattern: rows 0 and 1 of `r`, `r[2][2]` and `g1[2]` constants (weight 0), every other
/// entry of weight 1, on capacities `2 k + 1`: bitwise the general path for finite entries. The
/// general path's products, sums and lifts see the same operands in the same order; the
/// terms it has in addition multiply or add the exact `+0` above a polynomial's degree,
/// and an accumulator that starts at `+0` never becomes `−0`, so they change nothing.
#[inline(never)]
fn fk_polynomial_const_rows(r: &[[Tp<3>; 3]; 3], v: &[Tp<3>; 3], g1: &[Tp<3>; 3], k1: &Tp<3>) -> ([f64; NCOEF], usize) {
    let c0 = |e: &Tp<3>| Tp::<1> { c: [e.c[0]], k: 0 };
    let (r0, r1) = (r[0].each_ref().map(c0), r[1].each_ref().map(c0));
    let (r20, r21, r22) = (&r[2][0], &r[2][1], c0(&r[2][2]));
    let cc = |a: &Tp<1>, b: &Tp<1>| -> Tp<3> { a.mul_dense::<1, 1>(b).widen() };
    let cl = |a: &Tp<1>, b: &Tp<3>| -> Tp<3> { a.mul_dense(b) };
    let lc = |a: &Tp<3>, b: &Tp<1>| -> Tp<3> { a.mul_dense(b) };
    let ll = |a: &Tp<3>, b: &Tp<3>| -> Tp<5> { a.mul_dense(b) };
    let w5 = |a: Tp<3>| -> Tp<5> { a.widen() };
    // minors (cramer3's names and operand orders)
    let t0 = cc(&r1[1], &r22).sub(&cl(&r1[2], r21));
    let t1 = cc(&r1[0], &r22).sub(&cl(&r1[2], r20));
    let t2 = cl(&r1[0], r21).sub(&cl(&r1[1], r20));
    let a = lc(&v[1], &r22).sub(&cl(&r1[2], &v[2]));
    let c = w5(cl(&r1[0], &v[2])).sub(&ll(&v[1], r20));
    let (p, q) = (ll(&v[1], r21), w5(cl(&r1[1], &v[2])));
    let (b, b_sw) = (p.sub(&q), q.sub(&p));
    let (e00, e01, e02) = (&r0[0], &r0[1], &r0[2]);
    let c3 = |a: &Tp<1>, b: &Tp<3>| -> Tp<3> { a.mul_dense(b) };
    let c5 = |a: &Tp<1>, b: &Tp<5>| -> Tp<5> { a.mul_dense(b) };
    let l5 = |a: &Tp<3>, b: &Tp<3>| -> Tp<5> { a.mul_dense(b) };
    let d = c3(e00, &t0).sub(&c3(e01, &t1)).add(&c3(e02, &t2));
    let n0 = l5(&v[0], &t0).sub(&c3(e01, &a).widen()).add(&c5(e02, &b));
    let n1 = c3(e00, &a).widen::<5>().sub(&l5(&v[0], &t1)).add(&c5(e02, &c));
    let n2 = c5(e00, &b_sw).sub(&c5(e01, &c)).add(&l5(&v[0], &t2));
    let nn = [n0, n1, n2];
    // F = N·N + 2 D3 N·g_1 + D3² K_1
    let sq = |u: &Tp<5>| -> Tp<9> { u.mul_dense(u) };
    let ngt = |u: &Tp<5>, w: &Tp<3>| -> Tp<7> { u.mul_dense(w) };
    let nsq = sq(&nn[0]).add(&sq(&nn[1])).add(&sq(&nn[2]));
    let ng2: Tp<5> = nn[2].mul_dense::<1, 5>(&c0(&g1[2]));
    let ng = ngt(&nn[0], &g1[0]).add(&ngt(&nn[1], &g1[1])).add(&ng2.widen());
    let d3ng: Tp<9> = d.mul_dense::<7, 9>(&ng).scale(2.0);
    let d3sq: Tp<5> = d.mul_dense(&d);
    let dk: Tp<7> = d3sq.mul_dense::<3, 7>(k1);
    let f = nsq.add(&d3ng).add(&dk.widen::<9>());
    let mut out = [0.0; NCOEF];
    for (o, i) in out.iter_mut().zip((0..9).rev()) {
        *o = f.c[i];
    }
    (out, 9)
}

/// θ0 of the rotation guard: the first candidate whose `|c_lead|/max|c| > THETA0_REL`,
/// else the best one. Returns `(θ0, coefficients)`.
pub fn choose_theta0(model: &H4Model, q: &[f64; 4]) -> Result<(f64, Vec<f64>)> {
    let (t0, c, n) = choose_theta0_arr(model, q);
    Ok((t0, c[..n].to_vec()))
}

/// [`choose_theta0`] on stack arrays: `(θ0, coefficients, count)`.
fn choose_theta0_arr(model: &H4Model, q: &[f64; 4]) -> (f64, [f64; NCOEF], usize) {
    let mut best: Option<(f64, f64, [f64; NCOEF], usize)> = None;
    for &t0 in THETA0_CANDIDATES.iter() {
        let (c, n) = fk_polynomial_arr(model, q, t0);
        let mx = c[..n].iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
        let r = c[0].abs() / mx;
        if r > THETA0_REL {
            return (t0, c, n);
        }
        if best.as_ref().is_none_or(|b| r > b.1) {
            best = Some((t0, r, c, n));
        }
    }
    match best {
        Some((t0, _, c, n)) => (t0, c, n),
        // unreachable (the candidate list is not empty): the first candidate
        None => (THETA0_CANDIDATES[0], [0.0; NCOEF], NCOEF.min(9)),
    }
}

/// `sin_cos` of the last angle asked for: the tracking evaluates residuals, Jacobian and
/// branches at the same θ; the cached values are bitwise those of a fresh call.
#[derive(Clone, Copy)]
struct SinCos {
    bits: u64,
    sc: (f64, f64),
    valid: bool,
}

impl SinCos {
    fn new() -> SinCos {
        SinCos { bits: 0, sc: (0.0, 1.0), valid: false }
    }
    #[inline]
    fn get(&mut self, theta: f64) -> (f64, f64) {
        if !(self.valid && self.bits == theta.to_bits()) {
            self.sc = theta.sin_cos();
            self.bits = theta.to_bits();
            self.valid = true;
        }
        self.sc
    }
}

/// Closure residuals Φ_i of Eq. (14).
#[inline]
pub fn closure_residuals(model: &H4Model, a: &[Vector3<f64>; 4], pose: &[f64; 4]) -> Vector4<f64> {
    closure_residuals_c(model, a, pose, &mut SinCos::new())
}

#[inline]
fn closure_residuals_c(model: &H4Model, a: &[Vector3<f64>; 4], pose: &[f64; 4], sc: &mut SinCos) -> Vector4<f64> {
    let b = joints_c(model, pose, sc);
    let mut f = Vector4::zeros();
    for i in 0..4 {
        let u = b[i] - a[i];
        f[i] = u.norm_squared() - model.rod_lengths[i] * model.rod_lengths[i];
    }
    f
}

/// The four ball joints `B_i` (the formula of [`ball_joint`](super::kinematics::ball_joint), bitwise) with one `sin_cos`.
#[inline]
fn joints_c(model: &H4Model, pose: &[f64; 4], sc: &mut SinCos) -> [Vector3<f64>; 4] {
    let (s, c) = sc.get(pose[3]);
    std::array::from_fn(|i| {
        Vector3::new(
            pose[0] + model.h * model.e1[i] * c,
            pose[1] + model.h * model.e1[i] * s + model.d * model.e2[i],
            pose[2],
        )
    })
}

/// `B_i` and `∂B_i/∂θ` (the formulas of [`ball_joint`](super::kinematics::ball_joint) and [`ball_joint_dtheta`](super::kinematics::ball_joint_dtheta),
/// bitwise) with one `sin_cos`.
#[inline]
fn joints_dtheta(model: &H4Model, pose: &[f64; 4], sc: &mut SinCos) -> ([Vector3<f64>; 4], [Vector3<f64>; 4]) {
    let (s, c) = sc.get(pose[3]);
    let b = std::array::from_fn(|i| {
        Vector3::new(
            pose[0] + model.h * model.e1[i] * c,
            pose[1] + model.h * model.e1[i] * s + model.d * model.e2[i],
            pose[2],
        )
    });
    let db = std::array::from_fn(|i| Vector3::new(-model.h * model.e1[i] * s, model.h * model.e1[i] * c, 0.0));
    (b, db)
}

/// Analytic Jacobian of Eq. (14) in (x, y, z, θ): row i = `2 u_i·[e_x, e_y, e_z, ∂B_i/∂θ]`
/// (= 2 J_x of Eq. 34 on the closure manifold).
#[inline]
pub fn closure_jacobian(model: &H4Model, a: &[Vector3<f64>; 4], pose: &[f64; 4]) -> Matrix4<f64> {
    closure_jacobian_c(model, a, pose, &mut SinCos::new())
}

#[inline]
fn closure_jacobian_c(model: &H4Model, a: &[Vector3<f64>; 4], pose: &[f64; 4], sc: &mut SinCos) -> Matrix4<f64> {
    let (b, db) = joints_dtheta(model, pose, sc);
    let mut j = Matrix4::zeros();
    for i in 0..4 {
        let u = b[i] - a[i];
        j[(i, 0)] = 2.0 * u.x;
        j[(i, 1)] = 2.0 * u.y;
        j[(i, 2)] = 2.0 * u.z;
        j[(i, 3)] = 2.0 * u.dot(&db[i]);
    }
    j
}

/// [`closure_residuals_c`] and [`closure_jacobian_c`] at one pose from one set of joints
/// (bitwise the two separate evaluations).
#[inline]
fn closure_residuals_jacobian_c(model: &H4Model, a: &[Vector3<f64>; 4], pose: &[f64; 4], sc: &mut SinCos) -> (Vector4<f64>, Matrix4<f64>) {
    let (b, db) = joints_dtheta(model, pose, sc);
    let mut f = Vector4::zeros();
    let mut j = Matrix4::zeros();
    for i in 0..4 {
        let u = b[i] - a[i];
        f[i] = u.norm_squared() - model.rod_lengths[i] * model.rod_lengths[i];
        j[(i, 0)] = 2.0 * u.x;
        j[(i, 1)] = 2.0 * u.y;
        j[(i, 2)] = 2.0 * u.z;
        j[(i, 3)] = 2.0 * u.dot(&db[i]);
    }
    (f, j)
}

/// Candidate positions X for a given θ (back-substitution): SVD of the differences (1,2),
/// (1,3), (1,4); the (pseudo-)solution when σ3 > 1e-12 σ1 and, when σ3 ≤ 1e-4 σ1 (Cramer
/// determinant vanishing, e.g. equal q), also the two intersections of the solution line
/// with closure 1. Up to 3 candidates.
fn positions_from_theta(model: &H4Model, a: &[Vector3<f64>; 4], theta: f64, out: &mut Cands, sc: &mut SinCos) {
    out.n = 0;
    let p0 = [0.0, 0.0, 0.0, theta];
    let mut g = [Vector3::zeros(); 4];
    let mut k = [0.0; 4];
    let b = joints_c(model, &p0, sc);
    for i in 0..4 {
        g[i] = b[i] - a[i];
        k[i] = g[i].norm_squared() - model.rod_lengths[i] * model.rod_lengths[i];
    }
    let mut r = Matrix3::zeros();
    let mut rhs = Vector3::zeros();
    for m in 0..3 {
        let row = 2.0 * (g[0] - g[m + 1]);
        r[(m, 0)] = row.x;
        r[(m, 1)] = row.y;
        r[(m, 2)] = row.z;
        rhs[m] = -(k[0] - k[m + 1]);
    }
    if r.iter().any(|v| !v.is_finite()) || rhs.iter().any(|v| !v.is_finite()) {
        return;
    }
    // well conditioned (σ3/σ1 ≥ 1/(‖R‖_F ‖R⁻¹‖_F) clears the 1e-4 of the line–sphere
    // branch with a factor 2 to spare): the SVD would push the solution only; take it
    // from the inverse (Newton polishes every candidate)
    if let Some(ri) = r.try_inverse() {
        let lb = 1.0 / (r.norm() * ri.norm());
        if lb.is_finite() && lb >= 2e-4 {
            let x = ri * rhs;
            if x.iter().all(|v| v.is_finite()) {
                out.push(x);
                return;
            }
        }
    }
    let Some(svd) = r.try_svd(true, true, f64::EPSILON, crate::small::SVD_MAX_ITER) else { return };
    let (u, vt) = match (svd.u, svd.v_t) {
        (Some(u), Some(vt)) => (u, vt),
        _ => return,
    };
    let s = svd.singular_values;
    if s[0] == 0.0 || s[1] < 1e-9 * s[0] {
        return;
    }
    let utr = u.transpose() * rhs;
    if s[2] > 1e-12 * s[0] {
        let y = Vector3::new(utr[0] / s[0], utr[1] / s[1], utr[2] / s[2]);
        out.push(vt.transpose() * y);
    }
    if s[2] <= 1e-4 * s[0] {
        let xp = vt.row(0).transpose() * (utr[0] / s[0]) + vt.row(1).transpose() * (utr[1] / s[1]);
        let n = vt.row(2).transpose();
        let bq = n.dot(&(xp + g[0]));
        let cq = xp.dot(&xp) + 2.0 * xp.dot(&g[0]) + k[0];
        let disc = bq * bq - cq;
        if disc >= -1e-9 * (bq * bq).max(cq.abs()).max(1.0) {
            let sq = disc.max(0.0).sqrt();
            out.push(xp + (-bq + sq) * n);
            out.push(xp + (-bq - sq) * n);
        }
    }
}

/// Up to 3 candidate positions of [`positions_from_theta`] on the stack.
struct Cands {
    x: [Vector3<f64>; 3],
    n: usize,
}

impl Cands {
    #[inline]
    fn push(&mut self, v: Vector3<f64>) {
        if self.n < 3 {
            self.x[self.n] = v;
            self.n += 1;
        }
    }
    #[inline]
    fn as_slice(&self) -> &[Vector3<f64>] {
        &self.x[..self.n]
    }
}

/// Least-squares-safe Newton step `J Δ = −F`: LU when well conditioned, else the SVD
/// pseudo-inverse with numpy's lstsq cutoff.
fn newton_step(j: &Matrix4<f64>, f: &Vector4<f64>) -> Option<Vector4<f64>> {
    let a: [[f64; 4]; 4] = std::array::from_fn(|r| std::array::from_fn(|c| j[(r, c)]));
    if let Some(x) = lu_step(a, [-f[0], -f[1], -f[2], -f[3]]) {
        return Some(Vector4::new(x[0], x[1], x[2], x[3]));
    }
    let svd = j.try_svd(true, true, f64::EPSILON, crate::small::SVD_MAX_ITER)?;
    let smax = svd.singular_values.max();
    let eps = 4.0 * f64::EPSILON * smax;
    svd.solve(&(-f), eps).ok().filter(|x| x.iter().all(|v| v.is_finite()))
}

/// `a x = b` by [`crate::small::solve`]'s elimination and back substitution (the arithmetic
/// of nalgebra's `lu()` / `solve()`), accepted when the pivots satisfy
/// `min|u_kk| > 1e-10 max|u_kk|` and `x` is finite; `None` sends the caller to the SVD.
#[inline]
fn lu_step(a: [[f64; 4]; 4], b: [f64; 4]) -> Option<[f64; 4]> {
    let (u, y) = crate::small::lu_eliminate(a, b.map(|v| [v]))?;
    let (lo, hi) = (0..4).fold((f64::INFINITY, 0.0f64), |(lo, hi), i| (lo.min(u[i][i].abs()), hi.max(u[i][i].abs())));
    if !(hi > 0.0 && lo > 1e-10 * hi) {
        return None;
    }
    let x = crate::small::lu_back_substitute(&u, y).map(|[v]| v);
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Newton polishing on Eq. (14) (≤ 50 iterations, stop when `max|Δ| < 1e-13 (1 + max|X|)`);
/// converged when `max|Φ| < 1e-9 max M²`.
pub fn polish(model: &H4Model, a: &[Vector3<f64>; 4], pose: [f64; 4]) -> ([f64; 4], bool) {
    polish_c(model, a, pose, &mut SinCos::new())
}

/// [`polish`] with the caller's `sin_cos` cache (left at the returned θ).
fn polish_c(model: &H4Model, a: &[Vector3<f64>; 4], pose: [f64; 4], sc: &mut SinCos) -> ([f64; 4], bool) {
    let mut p = pose;
    let scale = model.rod_lengths.iter().fold(0.0f64, |m, v| m.max(v * v));
    for _ in 0..50 {
        let (f, j) = closure_residuals_jacobian_c(model, a, &p, sc);
        let step = match newton_step(&j, &f) {
            Some(s) => s,
            None => break,
        };
        for i in 0..4 {
            p[i] += step[i];
        }
        if p.iter().any(|v| !v.is_finite()) {
            return (p, false);
        }
        let mx = p[0].abs().max(p[1].abs()).max(p[2].abs());
        if step.amax() < 1e-13 * (1.0 + mx) {
            break;
        }
    }
    let f = closure_residuals_c(model, a, &p, sc);
    (p, f.amax() < 1e-9 * scale)
}

/// Wrap an angle to (−π, π].
#[inline]
pub fn wrap(t: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let w = (t + pi).rem_euclid(2.0 * pi) - pi;
    if w == -pi { pi } else { w }
}

/// One real assembly mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// Pose `[x, y, z, θ]`, θ in (−π, π].
    pub pose: [f64; 4],
    /// `||A_iB_i| − M_i|` per chain.
    pub residuals: [f64; 4],
    /// Branch of Eq. (11) per chain: `sign((A_i − B_i)·z_i)` (+1 = actuator above its ball
    /// joint along the rail, the chapter's), 0 at a serial singularity.
    pub branches: [f64; 4],
    /// Near a parallel singularity (close roots / ill-conditioned closure Jacobian).
    pub near_singular: bool,
}

/// All real assembly modes for one actuator vector.
#[derive(Debug, Clone, PartialEq)]
pub struct FkSolution {
    /// Modes sorted by (θ, z).
    pub modes: Vec<Mode>,
    /// All complex roots T of the polynomial (ascending real part).
    pub roots: Vec<nalgebra::Complex<f64>>,
    /// Half-angle offset θ0 (T = tan((θ − θ0)/2)).
    pub theta0: f64,
    /// [`Status::Ok`] (≥ 1 mode), [`Status::Unreachable`] (no real mode),
    /// [`Status::InvalidInput`] (non-finite q), [`Status::Singular`] (polynomial ≡ 0).
    pub status: Status,
}

/// Branch signs and residuals of a pose.
fn mode_info_c(model: &H4Model, a: &[Vector3<f64>; 4], pose: &[f64; 4], sc: &mut SinCos) -> ([f64; 4], [f64; 4]) {
    let b = joints_c(model, pose, sc);
    let mut res = [0.0; 4];
    let mut br = [0.0; 4];
    for i in 0..4 {
        let u = b[i] - a[i];
        res[i] = (u.norm() - model.rod_lengths[i]).abs();
        let s = -u.dot(&model.rail_dirs[i]);
        br[i] = if s > 0.0 { 1.0 } else if s < 0.0 { -1.0 } else { 0.0 };
    }
    (res, br)
}

/// Whether the closure Jacobian `j` with its θ column divided by h (dimensionless) has
/// rcond below `thr`.
fn scaled_rcond_below(model: &H4Model, mut j: Matrix4<f64>, thr: f64) -> bool {
    for i in 0..4 {
        j[(i, 3)] /= model.h;
    }
    rcond_below(&j, thr)
}

/// [`mode_info_c`] and [`closure_jacobian_c`] at one pose from one set of joints (bitwise
/// the separate evaluations).
fn mode_info_jacobian_c(model: &H4Model, a: &[Vector3<f64>; 4], pose: &[f64; 4], sc: &mut SinCos) -> ([f64; 4], [f64; 4], Matrix4<f64>) {
    let (b, db) = joints_dtheta(model, pose, sc);
    let mut res = [0.0; 4];
    let mut br = [0.0; 4];
    let mut j = Matrix4::zeros();
    for i in 0..4 {
        let u = b[i] - a[i];
        res[i] = (u.norm() - model.rod_lengths[i]).abs();
        let s = -u.dot(&model.rail_dirs[i]);
        br[i] = if s > 0.0 { 1.0 } else if s < 0.0 { -1.0 } else { 0.0 };
        j[(i, 0)] = 2.0 * u.x;
        j[(i, 1)] = 2.0 * u.y;
        j[(i, 2)] = 2.0 * u.z;
        j[(i, 3)] = 2.0 * u.dot(&db[i]);
    }
    (res, br, j)
}

/// `rcond4(j) < thr`, decided without the singular values when the cheap lower bound
/// `σ_min/σ_max ≥ 1/(‖J‖_F ‖J⁻¹‖_F)` already clears `thr` with a factor 2 to spare (the
/// rounding of the bound is ~κ ε ≪ 1 there); otherwise by [`rcond4`](super::kinematics::rcond4).
/// Same decision as `rcond4(j) < thr`.
#[inline]
fn rcond_below(j: &Matrix4<f64>, thr: f64) -> bool {
    let a: [[f64; 4]; 4] = std::array::from_fn(|r| std::array::from_fn(|c| j[(r, c)]));
    if let Some(ninv) = inv_norm_frobenius4(a) {
        let lb = 1.0 / (j.norm() * ninv);
        if lb.is_finite() && lb >= 2.0 * thr && thr <= 1e-4 {
            return false;
        }
    }
    super::kinematics::rcond4(j) < thr
}

/// `‖A⁻¹‖_F` of a 4×4 matrix (rows) from its LU factors with partial pivoting,
/// `P A = L U`: `A⁻¹ = U⁻¹ L⁻¹ P` and the row permutation leaves the Frobenius norm
/// unchanged, so the sum of squares runs over the columns `U⁻¹ (L⁻¹ e_c)` (backward stable:
/// relative error ~ κ ε). `None` for an exactly zero pivot.
#[inline]
#[allow(clippy::needless_range_loop)]
fn inv_norm_frobenius4(mut a: [[f64; 4]; 4]) -> Option<f64> {
    let mut rinv = [0.0; 4];
    for k in 0..4 {
        let mut p = k;
        let mut best = a[k][k].abs();
        for i in (k + 1)..4 {
            let v = a[i][k].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if best == 0.0 {
            return None;
        }
        a.swap(p, k);
        let inv = 1.0 / a[k][k];
        rinv[k] = inv;
        for i in (k + 1)..4 {
            let l = a[i][k] * inv;
            a[i][k] = l;
            for j in (k + 1)..4 {
                a[i][j] -= l * a[k][j];
            }
        }
    }
    let mut s = 0.0;
    for c in 0..4 {
        // y = L⁻¹ e_c (unit lower triangular), then x = U⁻¹ y
        let mut y = [0.0; 4];
        y[c] = 1.0;
        for i in (c + 1)..4 {
            let mut t = 0.0;
            for j in c..i {
                t -= a[i][j] * y[j];
            }
            y[i] = t;
        }
        for i in (0..4).rev() {
            let mut t = y[i];
            for j in (i + 1)..4 {
                t -= a[i][j] * y[j];
            }
            y[i] = t * rinv[i];
            s += y[i] * y[i];
        }
    }
    Some(s.sqrt())
}

/// `|Im T| ≤ IMAG_TOL (1 + |T|)`, with `|T|` (a `hypot`) only where the cheap bounds
/// `|Re T| ≤ |T| ≤ 2 max(|Re T|, |Im T|)` (margins far above the rounding of `hypot`) do
/// not decide: the same decision.
#[inline]
fn nearly_real(t: &nalgebra::Complex<f64>) -> bool {
    let (re, im) = (t.re.abs(), t.im.abs());
    if im <= IMAG_TOL * (1.0 + re) {
        return true;
    }
    if im > IMAG_TOL * (1.0 + 2.0 * re.max(im)) {
        return false;
    }
    im <= IMAG_TOL * (1.0 + t.norm())
}

/// Forward kinematics: every real assembly mode (chapter §3.2).
///
/// 1. θ0 by [`choose_theta0`], direct polynomial (degree 8); 2. all roots
/// ([`crate::roots::roots`]), keep `|Im T| ≤ IMAG_TOL (1 + |T|)` (and flagged close pairs);
/// 3. θ = θ0 + 2 atan(Re T), positions by SVD back-substitution with the line–sphere
/// fallback; 4. Newton on the four Eq. (14) residuals, keep converged ones; 5. de-duplicate,
/// sort by (θ, z), residuals, branches and the near-singularity flag.
pub fn forward_kinematics(model: &H4Model, q: &[f64; 4]) -> FkSolution {
    let mut sol = FkStack::new();
    fk_stack(model, q, &mut sol);
    let roots = if sol.roots_known { sol.roots } else { roots(&sol.coeffs[..sol.ncoef]).map(|r| r.z).unwrap_or_default() };
    FkSolution { modes: sol.modes[..sol.n].to_vec(), roots, theta0: sol.theta0, status: sol.status }
}

/// [`forward_kinematics`] without the complex roots: the modes, the direct polynomial
/// (highest power first, leading zeros stripped; empty when it was not formed), θ0 and
/// the status. The roots are `crate::roots::roots(poly)` (bitwise what
/// [`forward_kinematics`] returns), left to the caller that wants them.
pub fn forward_kinematics_poly(model: &H4Model, q: &[f64; 4]) -> (Vec<Mode>, Vec<f64>, f64, Status) {
    let mut sol = FkStack::new();
    fk_stack(model, q, &mut sol);
    let c = &sol.coeffs[..sol.ncoef];
    let first = c.iter().position(|&v| v != 0.0).unwrap_or(c.len());
    (sol.modes[..sol.n].to_vec(), c[first..].to_vec(), sol.theta0, sol.status)
}

/// [`forward_kinematics`] with the modes in a stack array (`modes[..n]`).
struct FkStack {
    modes: [Mode; MAX_MODES],
    n: usize,
    /// All complex roots when the full solver ran (`roots_known`); the real-root fast path
    /// leaves them to be computed from `coeffs` on demand (bitwise the same: the same
    /// solver on the same coefficients).
    roots: Vec<nalgebra::Complex<f64>>,
    roots_known: bool,
    /// The direct polynomial (`coeffs[..ncoef]`, highest power first; `ncoef = 0` when it
    /// was not formed: non-finite q).
    coeffs: [f64; NCOEF],
    ncoef: usize,
    theta0: f64,
    status: Status,
}

const NO_MODE: Mode = Mode { pose: [0.0; 4], residuals: [0.0; 4], branches: [0.0; 4], near_singular: false };

impl FkStack {
    fn new() -> FkStack {
        FkStack { modes: [NO_MODE; MAX_MODES], n: 0, roots: vec![], roots_known: true, coeffs: [0.0; NCOEF], ncoef: 0, theta0: 0.0, status: Status::Ok }
    }
}

/// [`forward_kinematics`] into `out` (a buffer reused across the rows of a batch; every
/// field is overwritten).
fn fk_stack(model: &H4Model, q: &[f64; 4], out: &mut FkStack) {
    out.n = 0;
    out.roots = vec![];
    out.roots_known = true;
    out.ncoef = 0;
    out.theta0 = 0.0;
    out.status = fk_stack_status(model, q, out);
}

fn fk_stack_status(model: &H4Model, q: &[f64; 4], out: &mut FkStack) -> Status {
    if q.iter().any(|v| !v.is_finite()) {
        return Status::InvalidInput;
    }
    let (theta0, coeffs, ncoef) = choose_theta0_arr(model, q);
    out.theta0 = theta0;
    out.coeffs = coeffs;
    out.ncoef = ncoef.min(NCOEF);
    let coeffs = &coeffs[..ncoef.min(NCOEF)];
    if coeffs.iter().all(|&c| c == 0.0) {
        return Status::Singular;
    }
    // the candidate T (real parts) and whether each is one of a flagged close pair:
    // the real-root fast path when every real root is simple and no cluster lies near the
    // real axis (then there is nothing else to try: the full solver's nearly-real roots
    // are the real ones), else all complex roots
    let mut ts = [(0.0f64, false); MAX_ROOTS];
    let mut nt = 0usize;
    let mut reals = [0.0f64; MAX_REAL_DEGREE];
    if let Some(k) = separated_real_roots(coeffs, &mut reals) {
        for (slot, &t) in ts.iter_mut().zip(&reals[..k]) {
            *slot = (t, false);
            nt += 1;
        }
        out.roots_known = false;
    } else {
        let rt = match roots(coeffs) {
            Ok(r) => r,
            Err(_) => return Status::Singular,
        };
        for (t, &flag) in rt.z.iter().zip(&rt.flags) {
            let close = flag == FLAG_CLOSE_PAIR;
            if !(close || nearly_real(t)) {
                continue;
            }
            // a conjugate pair gives the same real part: skip the second one
            if t.im < 0.0 && rt.z.iter().any(|o| o.im > 0.0 && (o.conj() - t).norm() == 0.0) {
                continue;
            }
            if nt < MAX_ROOTS {
                ts[nt] = (t.re, close);
                nt += 1;
            }
        }
        out.roots = rt.z;
        out.roots_known = true;
    }
    let a = actuator_points(model, q);
    let mscale = 1.0 + model.rod_lengths.iter().fold(0.0f64, |m, v| m.max(*v));
    let found = &mut out.modes;
    let mut nf = 0usize;
    let mut cand = Cands { x: [Vector3::zeros(); 3], n: 0 };
    for &(t_re, close) in &ts[..nt] {
        let th = theta0 + 2.0 * t_re.atan();
        // one sin_cos cache for the back-substitution, the polishing (which starts at th)
        // and the mode's branches and rcond (at the polished θ)
        let mut sc = SinCos::new();
        positions_from_theta(model, &a, th, &mut cand, &mut sc);
        for x in cand.as_slice().iter() {
            let (mut p, ok) = polish_c(model, &a, [x.x, x.y, x.z, th], &mut sc);
            if !ok {
                continue;
            }
            p[3] = wrap(p[3]);
            let dup = found[..nf].iter().any(|f| {
                let dx = (p[0] - f.pose[0]).abs().max((p[1] - f.pose[1]).abs()).max((p[2] - f.pose[2]).abs());
                dx < DEDUP_TOL * mscale && wrap(p[3] - f.pose[3]).abs() < DEDUP_TOL
            });
            if dup || nf >= MAX_MODES {
                continue;
            }
            let (res, br, j) = mode_info_jacobian_c(model, &a, &p, &mut sc);
            let near = close || scaled_rcond_below(model, j, NEAR_SINGULAR_RCOND);
            found[nf] = Mode { pose: p, residuals: res, branches: br, near_singular: near };
            nf += 1;
        }
    }
    found[..nf].sort_by(|u, v| {
        u.pose[3].partial_cmp(&v.pose[3]).unwrap_or(std::cmp::Ordering::Equal).then(
            u.pose[2].partial_cmp(&v.pose[2]).unwrap_or(std::cmp::Ordering::Equal),
        )
    });
    out.n = nf;
    if nf == 0 {
        Status::Unreachable
    } else {
        Status::Ok
    }
}

/// Root slots per row: [`FkOut::poly`] has `MAX_ROOTS + 1` coefficients.
pub const MAX_ROOTS: usize = 16;

crate::row_outputs! {
    /// Batched forward kinematics of `(N, 4)` actuator vectors (modes NaN-padded).
    pub struct FkOut / FkBatch () {
        /// `(N, MAX_MODES, 4)` poses, NaN-padded.
        poses: f64 = [MAX_MODES, 4],
        /// `(N, MAX_MODES, 4)` residuals, NaN-padded.
        residuals: f64 = [MAX_MODES, 4],
        /// `(N, MAX_MODES, 4)` branches, NaN-padded.
        branches: f64 = [MAX_MODES, 4],
        /// `(N, MAX_MODES)` near-singularity flags (false-padded).
        near_singular: bool = [MAX_MODES],
        /// `(N,)` number of real modes per row.
        count: u32 = [],
        /// `(N, MAX_ROOTS + 1)` the direct polynomial in T, highest power first, left-padded
        /// with zeros (its roots are those of the unpadded one: [`crate::roots::roots`]
        /// strips leading zeros); NaN where it was not formed (non-finite q).
        poly: f64 = [MAX_ROOTS + 1],
        /// `(N,)` θ0 used.
        theta0: f64 = [],
    }
}

/// Forward kinematics of `(N, 4)` actuator vectors into caller buffers (see [`FkOut`]);
/// rows are independent (identical for any thread count).
pub fn fk_into(exec: &Exec<'_>, model: &H4Model, q: &[f64], out: FkOut<'_>, status: &mut [u8]) -> Result<Done> {
    let input = Fixed::<4>::new("q", q)?;
    batch::run(exec, &input, out, status, FkStack::new, |sol, qq, mut o| {
        fk_stack(model, qq, sol);
        let nm = sol.n.min(MAX_MODES);
        for (m, md) in sol.modes[..nm].iter().enumerate() {
            o.poses[4 * m..4 * m + 4].copy_from_slice(&md.pose);
            o.residuals[4 * m..4 * m + 4].copy_from_slice(&md.residuals);
            o.branches[4 * m..4 * m + 4].copy_from_slice(&md.branches);
            o.near_singular[m] = md.near_singular;
        }
        o.poses[4 * nm..].fill(f64::NAN);
        o.residuals[4 * nm..].fill(f64::NAN);
        o.branches[4 * nm..].fill(f64::NAN);
        o.near_singular[nm..].fill(false);
        o.count[0] = nm as u32;
        let nc = sol.ncoef.min(o.poly.len());
        let pad = o.poly.len() - nc;
        if nc == 0 {
            o.poly.fill(f64::NAN);
        } else {
            o.poly[..pad].fill(0.0);
            o.poly[pad..].copy_from_slice(&sol.coeffs[..nc]);
        }
        o.theta0[0] = sol.theta0;
        sol.status
    })
}

/// See [`FkOut`]; rows are independent (identical for any thread count).
pub fn fk_batch(model: &H4Model, q: &[f64], threads: Threads) -> Result<FkBatch> {
    let n = rows_of("q", q, 4)?;
    let mut b = FkBatch::alloc(n)?;
    let (v, st) = b.view();
    fk_into(&threads.into(), model, q, v, st)?;
    Ok(b)
}

crate::row_outputs! {
    /// Output of [`fk_polynomial_into`].
    pub struct FkPolyOut / FkPolyBatch (ncoef: usize) {
        /// (N, ncoef) coefficients, highest power first (NaN where not OK).
        coeffs: f64 = [ncoef],
        /// (N,) θ0 used.
        theta0: f64 = [],
    }
}

/// Coefficients per row of the direct polynomial of `model`.
pub fn fk_polynomial_width(model: &H4Model) -> Result<usize> {
    Ok(fk_polynomial(model, &[0.0; 4], 0.0)?.len())
}

/// Direct polynomials of `(N, 4)` actuator vectors at a fixed θ0 (`None`: the rotation
/// guard per row) into caller buffers (width [`fk_polynomial_width`]). Status
/// INVALID_INPUT for non-finite rows, SINGULAR where the elimination fails.
pub fn fk_polynomial_into(exec: &Exec<'_>, model: &H4Model, q: &[f64], theta0: Option<f64>, out: FkPolyOut<'_>, status: &mut [u8]) -> Result<Done> {
    let input = Fixed::<4>::new("q", q)?;
    batch::run(exec, &input, out, status, || (), |_, qq, mut o| {
        o.coeffs.fill(f64::NAN);
        o.theta0[0] = f64::NAN;
        if qq.iter().any(|v| !v.is_finite()) {
            return Status::InvalidInput;
        }
        let r = match theta0 {
            Some(t) => fk_polynomial(model, qq, t).map(|c| (t, c)),
            None => choose_theta0(model, qq),
        };
        match r {
            Ok((t0, c)) => {
                let m = c.len().min(o.coeffs.len());
                o.coeffs[..m].copy_from_slice(&c[..m]);
                o.theta0[0] = t0;
                Status::Ok
            }
            Err(_) => Status::Singular,
        }
    })
}

/// Direct polynomials of `(N, 4)` actuator vectors at a fixed θ0 (`None`: the rotation
/// guard per row). Returns `(coefficients (N, ncoef), θ0 (N,), status (N,), ncoef)`.
pub fn fk_polynomial_batch(model: &H4Model, q: &[f64], theta0: Option<f64>) -> Result<(Vec<f64>, Vec<f64>, Vec<u8>, usize)> {
    let n = rows_of("q", q, 4)?;
    let ncoef = fk_polynomial_width(model)?;
    let mut b = FkPolyBatch::alloc(n, ncoef)?;
    let (v, st) = b.view();
    fk_polynomial_into(&Exec::serial(), model, q, theta0, v, st)?;
    Ok((b.coeffs, b.theta0, b.status, ncoef))
}

// ---------------------------------------------------------------------------------------
// tracking
// ---------------------------------------------------------------------------------------

/// Options of [`fk_track`].
#[derive(Debug, Clone, Copy)]
pub struct TrackOptions {
    /// Newton iterations per step before falling back to the full solve.
    pub max_iter: usize,
    /// Largest accepted |Δθ| of one Newton step (rad); longer steps are scaled down.
    pub max_dtheta: f64,
    /// Largest accepted |ΔX| of one Newton step, as a fraction of max M.
    pub max_dx_rel: f64,
    /// Fall back when the closure Jacobian's rcond (θ column / h) drops below this.
    pub singular_rcond: f64,
}

impl Default for TrackOptions {
    fn default() -> Self {
        TrackOptions { max_iter: 12, max_dtheta: 0.25, max_dx_rel: 0.1, singular_rcond: 1e-7 }
    }
}

/// Result of [`fk_track`].
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// `(N, 4)` poses (θ continuous along the trajectory, not wrapped).
    pub poses: Vec<f64>,
    /// `(N,)` Newton iterations per step (full-solve steps count 0).
    pub iterations: Vec<f64>,
    /// `(N,)` 1 where the full polynomial solve was used.
    pub fallback: Vec<u8>,
    /// `(N, 4)` branches per step.
    pub branches: Vec<f64>,
    /// The assembly-mode label: branches of the first tracked pose.
    pub label: [f64; 4],
}

fn pose_dist(model: &H4Model, a: &[f64; 4], b: &[f64; 4]) -> f64 {
    let dt = wrap(a[3] - b[3]) * model.h;
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2) + dt * dt).sqrt()
}

/// Newton continuation from `start` for actuators `a`; `None` if it fails or nears a
/// singularity. Returns `(pose, iterations)`.
fn track_newton(model: &H4Model, a: &[Vector3<f64>; 4], start: [f64; 4], o: &TrackOptions, sc: &mut SinCos) -> Option<([f64; 4], usize)> {
    let scale = model.rod_lengths.iter().fold(0.0f64, |m, v| m.max(v * v));
    let mmax = scale.sqrt();
    let tol = 1e-12 * scale;
    let mut p = start;
    let mut f = closure_residuals_c(model, a, &p, sc);
    let mut fn2 = f.norm_squared();
    for it in 0..=o.max_iter {
        if f.amax() <= tol {
            let mut j = closure_jacobian_c(model, a, &p, sc);
            for i in 0..4 {
                j[(i, 3)] /= model.h;
            }
            if rcond_below(&j, o.singular_rcond) {
                return None;
            }
            return Some((p, it));
        }
        if it == o.max_iter {
            break;
        }
        let j = closure_jacobian_c(model, a, &p, sc);
        let lu = j.lu();
        let uu = lu.u();
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for i in 0..4 {
            lo = lo.min(uu[(i, i)].abs());
            hi = hi.max(uu[(i, i)].abs());
        }
        if !(hi > 0.0) || lo < 1e-10 * hi {
            return None;
        }
        let mut step = lu.solve(&(-f))?;
        // step control: bounded step, then backtracking on |Φ|
        let mut s = 1.0f64;
        if step[3].abs() > o.max_dtheta {
            s = s.min(o.max_dtheta / step[3].abs());
        }
        let dx = (step[0] * step[0] + step[1] * step[1] + step[2] * step[2]).sqrt();
        if dx > o.max_dx_rel * mmax {
            s = s.min(o.max_dx_rel * mmax / dx);
        }
        step *= s;
        let mut accepted = false;
        for _ in 0..8 {
            let cand = [p[0] + step[0], p[1] + step[1], p[2] + step[2], p[3] + step[3]];
            let fc = closure_residuals_c(model, a, &cand, sc);
            let n2 = fc.norm_squared();
            if n2.is_finite() && (n2 < fn2 || fc.amax() <= tol) {
                p = cand;
                f = fc;
                fn2 = n2;
                accepted = true;
                break;
            }
            step *= 0.5;
        }
        if !accepted {
            return None;
        }
    }
    None
}

/// Real-time FK along a trajectory `q_traj` `(N, 4)`, starting from `pose0` (a pose near
/// the assembly mode to follow).
///
/// Each step: Newton on Eq. (14) from the linear prediction of the two previous poses (the
/// analytic 4×4 closure Jacobian, LU, at most `max_iter` iterations, bounded steps with
/// backtracking). Fallback to [`forward_kinematics`] (nearest mode to the prediction,
/// θ unwrapped to the nearest turn) when Newton fails, the Jacobian nears a singularity,
/// or the branches (the mode label) change. The start angle counts modulo 2π (the
/// tracking runs on it reduced to (−π, π]; the reported θ keeps its turns). Errors: [`Error::Unreachable`] when no real
/// mode exists at a step, [`Error::NonFinite`] for NaN/inf input.
pub fn fk_track(model: &H4Model, q_traj: &[f64], pose0: &[f64; 4], o: &TrackOptions) -> Result<Track> {
    let n = rows_of("q_traj", q_traj, 4)?;
    crate::error::check_finite("q_traj", q_traj)?;
    crate::error::check_finite("pose0", pose0)?;
    // θ is an angle: the tracking arithmetic runs on the start angle reduced to (−π, π]
    // (a start like 1.8e308 would overflow the linear prediction 2 θ1 − θ2 and has no
    // sub-radian resolution), and the reported poses add the turns back
    let (theta_start, theta_offset) = if pose0[3].abs() <= std::f64::consts::PI {
        (pose0[3], 0.0)
    } else {
        let t = wrap(pose0[3]);
        (t, pose0[3] - t)
    };
    let pose0 = &[pose0[0], pose0[1], pose0[2], theta_start];
    let mut poses = vec![0.0; n * 4];
    let mut iters = vec![0.0; n];
    let mut fb = vec![0u8; n];
    let mut brs = vec![0.0; n * 4];
    let mut label = [0.0; 4];
    let mut prev: Option<[f64; 4]> = None;
    let mut prev2: Option<[f64; 4]> = None;
    for k in 0..n {
        let q = [q_traj[4 * k], q_traj[4 * k + 1], q_traj[4 * k + 2], q_traj[4 * k + 3]];
        let a = actuator_points(model, &q);
        let pred = match (prev, prev2) {
            (Some(p1), Some(p2)) => [0, 1, 2, 3].map(|i| 2.0 * p1[i] - p2[i]),
            (Some(p1), None) => p1,
            _ => *pose0,
        };
        let base = prev.unwrap_or(*pose0);
        let mut sc = SinCos::new();
        let mut res = track_newton(model, &a, pred, o, &mut sc);
        if res.is_none() && prev2.is_some() {
            res = track_newton(model, &a, base, o, &mut sc);
        }
        let accepted = res.and_then(|(p, it)| {
            let (_, br) = mode_info_c(model, &a, &p, &mut sc);
            let jump = (p[3] - base[3]).abs() > 0.5 || pose_dist(model, &p, &base) > 0.25 * model.rod_lengths[0].max(model.rod_lengths[3]);
            if (k > 0 && br != label) || jump {
                None
            } else {
                Some((p, it, br))
            }
        });
        let (p, it, br, used_fb) = match accepted {
            Some((p, it, br)) => (p, it, br, false),
            None => {
                let sol = forward_kinematics(model, &q);
                if sol.modes.is_empty() {
                    return Err(Error::Unreachable {
                        chain: 0,
                        reason: format!("fk_track: step {k}: q = {q:?} has no real assembly mode to continue"),
                    });
                }
                let mut best = sol.modes[0];
                let mut bd = f64::INFINITY;
                for m in sol.modes.iter() {
                    let d = pose_dist(model, &m.pose, &pred);
                    if d < bd {
                        bd = d;
                        best = *m;
                    }
                }
                let mut p = best.pose;
                // unwrap θ to the turn nearest the prediction
                let turns = ((pred[3] - p[3]) / (2.0 * std::f64::consts::PI)).round();
                p[3] += turns * 2.0 * std::f64::consts::PI;
                (p, 0usize, best.branches, true)
            }
        };
        if k == 0 {
            label = br;
        }
        poses[4 * k..4 * k + 4].copy_from_slice(&[p[0], p[1], p[2], p[3] + theta_offset]);
        brs[4 * k..4 * k + 4].copy_from_slice(&br);
        iters[k] = it as f64;
        fb[k] = used_fb as u8;
        prev2 = prev;
        prev = Some(p);
    }
    Ok(Track { poses, iterations: iters, fallback: fb, branches: brs, label })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::h4::kinematics::inverse_kinematics;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    #[test]
    fn chapter_example_two_modes() {
        let m = H4Model::chapter_example();
        let q = inverse_kinematics(&m, &[5.0, -5.0, -30.0, PI / 6.0], &[1.0; 4]).q;
        let c = fk_polynomial(&m, &q, 0.0).unwrap();
        assert_eq!(c.len(), 9);
        let sol = forward_kinematics(&m, &q);
        assert_eq!(sol.status, Status::Ok);
        assert_eq!(sol.modes.len(), 2);
        let a = sol.modes[0].pose; // θ = −2.47 first
        let b = sol.modes[1].pose;
        assert!((b[0] - 5.0).abs() < 1e-9 && (b[1] + 5.0).abs() < 1e-9 && (b[2] + 30.0).abs() < 1e-9 && (b[3] - PI / 6.0).abs() < 1e-9);
        assert!((a[0] - 3.0).abs() < 0.01 && (a[1] + 7.95).abs() < 0.01 && (a[2] + 14.58).abs() < 0.01 && (a[3] + 2.47).abs() < 0.01);
        // the real roots are the chapter's T = 0.268 and −2.882
        let real: Vec<f64> = sol.roots.iter().filter(|z| z.im == 0.0).map(|z| z.re).collect();
        assert_eq!(real.len(), 2);
        assert!((real[0] + 2.882).abs() < 6e-4 && (real[1] - 0.268).abs() < 6e-4);
    }

    #[test]
    fn equal_joint_coordinates_give_mirror_modes() {
        let m = H4Model::chapter_example();
        let sol = forward_kinematics(&m, &[0.0; 4]);
        assert_eq!(sol.modes.len(), 4, "{:?}", sol.modes);
        assert!(sol.modes.iter().any(|md| (md.pose[2] + 42.0).abs() < 1e-8 && md.pose[3].abs() < 1e-8));
    }

    #[test]
    fn bad_input_statuses() {
        let m = H4Model::chapter_example();
        assert_eq!(forward_kinematics(&m, &[f64::NAN, 0.0, 0.0, 0.0]).status, Status::InvalidInput);
        let far = forward_kinematics(&m, &[0.0, 0.0, 0.0, 1e4]);
        assert_eq!(far.status, Status::Unreachable);
        assert!(far.modes.is_empty());
        assert!(fk_track(&m, &[0.0, 0.0, 0.0, 1e4], &[0.0, 0.0, -42.0, 0.0], &TrackOptions::default()).is_err());
    }

    #[test]
    fn tracking_start_angle_counts_modulo_two_pi() {
        // a start angle of 1.8e308 overflowed the prediction 2 θ1 − θ2 (inf/NaN poses);
        // a start k turns away tracks the same poses k turns away
        let m = H4Model::chapter_example();
        let home = [0.0, 0.0, -42.0, 0.0];
        let mut q = Vec::new();
        for i in 0..6 {
            let t = i as f64 * 0.05;
            q.extend(inverse_kinematics(&m, &[t, -t, -42.0 + t, 0.3 * t], &[1.0; 4]).q);
        }
        let o = TrackOptions::default();
        let base = fk_track(&m, &q, &home, &o).unwrap();
        for turns in [1.0, -3.0, 1e6] {
            let tr = fk_track(&m, &q, &[0.0, 0.0, -42.0, turns * 2.0 * PI], &o).unwrap();
            for k in 0..6 {
                for c in 0..3 {
                    assert!((tr.poses[4 * k + c] - base.poses[4 * k + c]).abs() < 1e-9);
                }
                let d = tr.poses[4 * k + 3] - base.poses[4 * k + 3] - turns * 2.0 * PI;
                assert!(d.abs() < 1e-9 * (1.0 + turns.abs()), "turns {turns}, step {k}: {d}");
            }
        }
        for th in [1.79769313e308, -1e300, 1e20] {
            let tr = fk_track(&m, &q, &[0.0, -1.0, -5e-324, th], &o).unwrap();
            let reduced = fk_track(&m, &q, &[0.0, -1.0, -5e-324, wrap(th)], &o).unwrap();
            assert!(tr.poses.iter().all(|v| v.is_finite()), "{th}: {:?}", &tr.poses[..4]);
            for k in 0..6 {
                for c in 0..3 {
                    assert_eq!(tr.poses[4 * k + c], reduced.poses[4 * k + c]);
                }
                // the turns are kept: θ − θ_reduced = th − wrap(th) to the rounding of th
                let d = tr.poses[4 * k + 3] - reduced.poses[4 * k + 3] - (th - wrap(th));
                assert!(d.abs() <= 4.0 * f64::EPSILON * th.abs(), "{th}: {d}");
            }
        }
    }

    #[test]
    fn theta_pi_is_guarded() {
        let m = H4Model::chapter_example();
        let pose = [1.0, 2.0, -40.0, PI];
        let q = inverse_kinematics(&m, &pose, &[1.0; 4]).q;
        let sol = forward_kinematics(&m, &q);
        assert!(sol.theta0 != 0.0);
        assert!(sol.modes.iter().any(|md| pose_dist(&m, &md.pose, &pose) < 1e-8));
    }

    #[test]
    fn batch_threads_bitwise() {
        let m = H4Model::chapter_example();
        let mut q = Vec::new();
        for i in 0..300 {
            let t = i as f64 * 0.01;
            let pose = [5.0 * t.sin(), 4.0 * t.cos(), -40.0 + t, 0.5 * t.sin()];
            q.extend(inverse_kinematics(&m, &pose, &[1.0; 4]).q);
        }
        let a = fk_batch(&m, &q, Threads::Exactly(1)).unwrap();
        let b = fk_batch(&m, &q, Threads::Exactly(2)).unwrap();
        let bits = |v: &Vec<f64>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.poses), bits(&b.poses));
        assert_eq!(a.status, b.status);
        assert!(a.count.iter().all(|&c| c >= 1));
    }

    #[test]
    fn tracking_follows_a_smooth_trajectory() {
        let m = H4Model::chapter_example();
        let mut q = Vec::new();
        let mut truth = Vec::new();
        for i in 0..200 {
            let t = i as f64 * 0.02;
            let pose = [6.0 * t.sin(), 3.0 * (2.0 * t).sin(), -42.0 + 5.0 * t.sin(), 0.8 * t.sin()];
            q.extend(inverse_kinematics(&m, &pose, &[1.0; 4]).q);
            truth.push(pose);
        }
        let tr = fk_track(&m, &q, &truth[0], &TrackOptions::default()).unwrap();
        for (k, p) in truth.iter().enumerate() {
            let got = [tr.poses[4 * k], tr.poses[4 * k + 1], tr.poses[4 * k + 2], tr.poses[4 * k + 3]];
            assert!(pose_dist(&m, &got, p) < 1e-8, "step {k}: {got:?} vs {p:?}");
        }
    }

    #[test]
    fn single_call_equals_the_batch_row() {
        let m = H4Model::chapter_example();
        let mut q = Vec::new();
        for i in 0..40 {
            let t = i as f64 * 0.37;
            q.extend(inverse_kinematics(&m, &[6.0 * t.sin(), 5.0 * t.cos(), -45.0 + 8.0 * t.sin(), 3.0 * (0.7 * t).sin()], &[1.0; 4]).q);
        }
        q.extend([0.0; 4]);
        q.extend([0.0, 0.0, 0.0, 1e4]);
        let b = fk_batch(&m, &q, Threads::Exactly(1)).unwrap();
        for r in 0..q.len() / 4 {
            let sol = forward_kinematics(&m, &[q[4 * r], q[4 * r + 1], q[4 * r + 2], q[4 * r + 3]]);
            assert_eq!(sol.status as u8, b.status[r]);
            assert_eq!(sol.modes.len(), b.count[r] as usize);
            assert_eq!(sol.theta0.to_bits(), b.theta0[r].to_bits());
            for (k, md) in sol.modes.iter().enumerate() {
                let o = r * MAX_MODES * 4 + 4 * k;
                for c in 0..4 {
                    assert_eq!(md.pose[c].to_bits(), b.poses[o + c].to_bits());
                    assert_eq!(md.residuals[c].to_bits(), b.residuals[o + c].to_bits());
                    assert_eq!(md.branches[c].to_bits(), b.branches[o + c].to_bits());
                }
                assert_eq!(md.near_singular, b.near_singular[r * MAX_MODES + k]);
            }
            // the roots of the row's (zero-padded) polynomial are bitwise the single call's
            let w = MAX_ROOTS + 1;
            let poly = &b.poly[r * w..(r + 1) * w];
            if poly.iter().all(|v| v.is_finite()) {
                let z = crate::roots::roots(poly).unwrap().z;
                assert_eq!(z.len(), sol.roots.len());
                for (u, v) in z.iter().zip(&sol.roots) {
                    assert_eq!((u.re.to_bits(), u.im.to_bits()), (v.re.to_bits(), v.im.to_bits()));
                }
            } else {
                assert!(sol.roots.is_empty() && poly.iter().all(|v| v.is_nan()));
            }
        }
    }

    /// Matrices for the small dense kernels: random, graded, nearly singular, needing pivots.
    fn test_matrices() -> Vec<Matrix4<f64>> {
        let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut out = Vec::new();
        for i in 0..200 {
            let mut m = Matrix4::from_fn(|_, _| rnd());
            if i % 4 == 1 {
                // graded columns
                for c in 0..4 {
                    let f = 10f64.powi(3 * c as i32 - 4);
                    for r in 0..4 {
                        m[(r, c)] *= f;
                    }
                }
            }
            if i % 4 == 2 {
                // nearly dependent last row
                let e = 10f64.powi(-((i % 13) as i32));
                for c in 0..4 {
                    m[(3, c)] = m[(0, c)] + e * m[(3, c)];
                }
            }
            if i % 4 == 3 {
                // zero leading entry: the first pivot needs a row swap
                m[(0, 0)] = 0.0;
            }
            out.push(m);
        }
        out
    }

    #[test]
    fn inverse_frobenius_norm_matches_the_explicit_inverse() {
        for m in test_matrices() {
            let a: [[f64; 4]; 4] = std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]));
            let got = inv_norm_frobenius4(a).unwrap();
            // oracle: nalgebra's cofactor inverse (different algorithm), κ ε accuracy
            let inv = m.try_inverse().unwrap();
            let kappa = m.norm() * inv.norm();
            let want = inv.norm();
            assert!((got - want).abs() <= 1e-13 * kappa * want, "{got} vs {want} (κ_F = {kappa:e})");
        }
        let mut z = [[1.0, 2.0, 3.0, 4.0], [2.0, 1.0, 0.0, 1.0], [0.5, 0.0, 1.0, 2.0], [1.0, 1.0, 1.0, 1.0]];
        for row in z.iter_mut() {
            row[2] = 0.0;
        }
        assert!(inv_norm_frobenius4(z).is_none(), "exactly zero pivot column");
    }

    #[test]
    fn stack_newton_step_is_nalgebras_lu_solve() {
        for (i, m) in test_matrices().into_iter().enumerate() {
            let b = Vector4::new(1.0, -2.0, 0.5, 3.0 + i as f64);
            let lu = m.lu();
            let uu = lu.u();
            let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
            for k in 0..4 {
                lo = lo.min(uu[(k, k)].abs());
                hi = hi.max(uu[(k, k)].abs());
            }
            let a: [[f64; 4]; 4] = std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]));
            let got = lu_step(a, [b[0], b[1], b[2], b[3]]);
            if hi > 0.0 && lo > 1e-10 * hi {
                let want = lu.solve(&b).unwrap();
                let got = got.unwrap();
                for k in 0..4 {
                    assert_eq!(got[k].to_bits(), want[k].to_bits(), "matrix {i}");
                }
            } else {
                assert!(got.is_none(), "matrix {i}: pivot ratio {:e}", lo / hi);
            }
        }
    }

    #[test]
    fn other_e_pattern_polynomial_vanishes_at_known_poses() {
        // an E-pattern whose rows (1,2) and (3,4) are trigonometric too (weights up to 7):
        // F(tan(θ/2)) = 0 at the θ of a pose built by inverse kinematics
        let mut p = H4Model::chapter_example().params();
        p.e1 = [1.0, -1.0, 1.0, -1.0];
        let m = H4Model::new(p).unwrap();
        let mut checked = 0;
        for pose in [[2.0, -3.0, -40.0, 0.4], [-4.0, 1.0, -35.0, -1.1], [0.5, 0.5, -50.0, 2.0]] {
            let ik = inverse_kinematics(&m, &pose, &[1.0; 4]);
            if ik.status != Status::Ok {
                continue;
            }
            checked += 1;
            let c = fk_polynomial(&m, &ik.q, 0.0).unwrap();
            let t = (pose[3] / 2.0).tan();
            let (mut v, mut s) = (0.0, 0.0);
            for &ci in &c {
                v = v * t + ci;
                s = s * t.abs() + ci.abs();
            }
            assert!(c.len() > 9, "degree {}", c.len() - 1);
            assert!(v.abs() <= 1e-10 * s, "{pose:?}: F = {v:e} of {s:e}");
            let sol = forward_kinematics(&m, &ik.q);
            assert!(sol.modes.iter().any(|md| pose_dist(&m, &md.pose, &pose) < 1e-8), "{pose:?}: {:?}", sol.modes);
        }
        assert!(checked >= 2);
    }

    proptest! {
        #![proptest_config(crate::testutil::proptest_config(256))]
        #[test]
        fn ik_fk_round_trip(x in -12.0..12.0f64, y in -12.0..12.0f64, z in -70.0..-10.0f64, th in -3.0..3.0f64) {
            let m = H4Model::chapter_example();
            let pose = [x, y, z, th];
            let ik = inverse_kinematics(&m, &pose, &[1.0; 4]);
            prop_assume!(ik.status == Status::Ok);
            let sol = forward_kinematics(&m, &ik.q);
            prop_assert!(sol.modes.iter().any(|md| pose_dist(&m, &md.pose, &pose) < 1e-7), "{:?} not in {:?}", pose, sol.modes);
            for md in &sol.modes {
                prop_assert!(md.residuals.iter().all(|r| *r < 1e-9));
            }
        }
    }
}
