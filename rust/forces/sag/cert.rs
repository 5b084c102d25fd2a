//! Infeasibility certificate of the sag-aware statics (inextensible catenary;
//! `docs/derivations/sag_statics.md` §6).
//!
//! For a fixed pose the contribution of cable i to `Wᵀ t` is the curve
//! `g_i(H) = (H e_i − V_i(H) ẑ, r_i × (H e_i − V_i(H) ẑ))` over its admissible horizontal
//! tensions `A_i` (taut branch `H ≥ H_floor`, both end tensions within `[f_min, f_max]`,
//! `T_p ≥ T_p(H_floor)`). If a direction `y ∈ R⁶` has
//! `Σ_i sup_{H ∈ A_i} y·g_i(H) < min_{w ∈ box} … ` — precisely `< y·w_ref + Σ_k |y_k| ρ_k`,
//! the largest `y·w` over the wrench box — then some wrench of the box is balanced by no
//! admissible tensions, whatever the sag shapes: INFEASIBLE.
//!
//! `y·g_i(H) = α_i H − β_i V_i(H)` with `a_i = y_f + y_m × r_i`, `α_i = a_i·e_i`,
//! `β_i = a_i,z`, and `V(H) = −(q h/2) coth u − (q/2) √(h² + s² ψ(u)²)`,
//! `u = q s/(2H)`, `ψ(u) = sinh(u)/u`: every piece is monotone in H, so an interval
//! enclosure over `[H_a, H_b]` is the interval arithmetic of the pieces evaluated at the
//! ends (outward rounded, libm results widened by [`LIBM_REL`]). Best-first bisection of
//! each cable's range tightens the bound until the sum decides, or a budget runs out (no
//! certificate: the caller goes on with the fixed point).

use super::SagWork;
use crate::forces::complement2;
use crate::interval::{iv, Interval};

/// Relative widening of a libm `tanh` / `sinh` result and the division after it
/// (glibc/musl/macOS document ≤ 2 ulp for these; 8 ε is at least 8 ulp).
const LIBM_REL: f64 = 8.0 * f64::EPSILON;

/// Box splits per certificate attempt (over all cables of one direction y).
const BUDGET: usize = 160;

/// Candidate directions tried per attempt.
const CANDIDATES: usize = 3;

/// `[x (1 − r), x (1 + r)]` rounded outward; NaN → the entire line.
#[inline]
fn widen(x: f64) -> Interval {
    if !x.is_finite() {
        return Interval::ENTIRE;
    }
    let d = x.abs() * LIBM_REL;
    Interval::point(x - d).hull(&Interval::point(x + d)) + iv(-f64::MIN_POSITIVE, f64::MIN_POSITIVE)
}

#[inline]
fn coth(x: f64) -> f64 {
    1.0 / x.tanh()
}

#[inline]
fn psi(x: f64) -> f64 {
    x.sinh() / x
}

/// Below this u the Langevin function is enclosed by its series.
const LANGEVIN_SERIES: f64 = 0.1;

/// Enclosure of the Langevin function `L(u) = coth u − 1/u` (increasing) at `u > 0`:
/// the alternating series `u/3 − u³/45 + 2u⁵/945 − u⁷/4725 …` (decreasing terms for
/// u < π) below [`LANGEVIN_SERIES`], else the direct difference widened by its rounding
/// error (a few ε · (coth u + 1/u)).
#[inline]
fn langevin(u: f64) -> Interval {
    if u < LANGEVIN_SERIES {
        let u2 = u * u;
        let s3 = u * (1.0 / 3.0 - u2 * (1.0 / 45.0 - u2 * (2.0 / 945.0)));
        let t7 = u * u2 * u2 * u2 / 4725.0;
        // s3 − t7 ≤ L ≤ s3, widened for the rounding of the few operations
        widen(s3 - t7).hull(&widen(s3))
    } else {
        let (c, r) = (coth(u), 1.0 / u);
        let x = c - r;
        let e = LIBM_REL * (c + r) + LIBM_REL * x.abs();
        Interval::point(x - e).hull(&Interval::point(x + e))
    }
}

/// One cable's data for the bound (all as the fixed point computes them).
#[derive(Debug, Clone, Copy)]
struct Cable {
    /// `α + β h/s`: the coefficient of the part of y·g linear in H.
    k: Interval,
    rho: Interval,
    qs2: Interval,
    qh2: Interval,
    q2: Interval,
    h2: Interval,
    sp: Interval,
    beta: Interval,
    flo: f64,
    fhi: f64,
    h_floor: f64,
    t_floor: f64,
}

/// Enclosures `(y·g, T_p, T_b)` over `H ∈ [a, b]`, `0 < a ≤ b`.
///
/// `(q h/2) coth u = H h/s + (q h/2) L(u)` (L the Langevin function): the part of y·g
/// that grows with H is the single term `(α + β h/s) H`, so the enclosure's overestimate
/// (the dependency between terms) is only that of the bounded sag terms.
#[inline]
fn enclose(c: &Cable, a: f64, b: f64) -> (Interval, Interval, Interval) {
    let hv = iv(a, b);
    let u = c.qs2 / hv;
    // L and ψ are increasing in u > 0
    let lv = langevin(u.lo).hull(&langevin(u.hi));
    let ps = widen(psi(u.lo)).hull(&widen(psi(u.hi)));
    let len = (c.h2 + (c.sp * ps).sqr()).sqrt();
    let sag = c.qh2 * lv;
    let a1 = hv * c.rho + sag;
    let a2 = c.q2 * len;
    let v = -a1 - a2;
    let vb = a1 - a2;
    let h2 = hv.sqr();
    let tp = (h2 + v.sqr()).sqrt();
    let tb = (h2 + vb.sqr()).sqrt();
    // y·g = α H − β V = (α + β h/s) H + β ((q h/2) L + (q/2) len)
    (c.k * hv + c.beta * (sag + a2), tp, tb)
}

/// Upper bound of y·g over the part of `[a, b]` that may be admissible; `None`: no
/// admissible H there (an end tension certainly outside `[f_min, f_max]`).
#[inline]
fn box_upper(c: &Cable, a: f64, b: f64) -> Option<f64> {
    let (phi, tp, tb) = enclose(c, a, b);
    if tp.lo > c.fhi || tb.lo > c.fhi || tp.hi < c.flo || tb.hi < c.flo {
        return None;
    }
    Some(if phi.hi.is_nan() { f64::INFINITY } else { phi.hi })
}

/// A value of y·g at a certainly admissible H (−∞ if x is not certainly admissible).
#[inline]
fn point_lower(c: &Cable, x: f64) -> f64 {
    if !(x >= c.h_floor) {
        return f64::NEG_INFINITY;
    }
    let (phi, tp, tb) = enclose(c, x, x);
    let ok = tp.lo >= c.flo && tb.lo >= c.flo && tp.hi <= c.fhi && tb.hi <= c.fhi && tp.lo >= c.t_floor;
    if ok && phi.lo.is_finite() {
        phi.lo
    } else {
        f64::NEG_INFINITY
    }
}

/// Branch-and-bound state of one cable: boxes `[a, b]` with their upper bounds.
#[derive(Debug, Clone, Default)]
pub(super) struct Bb {
    boxes: Vec<[f64; 3]>,
    lower: f64,
    upper: f64,
    /// Exact (no boxes to refine).
    fixed: bool,
    /// The start's point lower bounds are not computed yet ([`Bb::start_lower`]).
    pending: bool,
}

impl Bb {
    fn reset(&mut self) {
        self.boxes.clear();
        self.lower = f64::NEG_INFINITY;
        self.upper = f64::NEG_INFINITY;
        self.fixed = false;
        self.pending = false;
    }

    fn settle(&mut self) {
        let lower = self.lower;
        self.boxes.retain(|b| !(b[2] < lower));
        self.upper = self.boxes.iter().fold(f64::NEG_INFINITY, |a, b| a.max(b[2]));
    }

    fn start(&mut self, c: &Cable) {
        self.reset();
        let (a, b) = (c.h_floor, c.fhi);
        if !(b.is_finite()) {
            self.upper = f64::INFINITY;
            self.fixed = true;
            return;
        }
        if !(a > 0.0) || a > b {
            // H ≤ T_p ≤ f_max: no H ≥ H_floor is admissible
            self.fixed = true;
            return;
        }
        if let Some(u) = box_upper(c, a, b) {
            self.boxes.push([a, b, u]);
        }
        // the point lower bounds only matter once the upper bounds fail to certify (most
        // certified directions certify on the start's boxes): computed then, by
        // `start_lower`; a single box is never pruned by them (its enclosure contains the
        // values at its points), so `upper` is already final here
        self.pending = true;
        self.settle();
    }

    /// The start's lower bound: y·g at the geometric mean and the ends of the range where
    /// certainly admissible (after [`Bb::start`]; nothing to do otherwise).
    fn start_lower(&mut self, c: &Cable) {
        if !self.pending {
            return;
        }
        self.pending = false;
        let (a, b) = (c.h_floor, c.fhi);
        self.lower = point_lower(c, (a * b).sqrt()).max(point_lower(c, b)).max(point_lower(c, a));
        self.settle();
    }

    /// Split the box with the largest upper bound; false if nothing can be refined.
    fn refine(&mut self, c: &Cable) -> bool {
        if self.fixed || self.boxes.is_empty() {
            return false;
        }
        let mut k = 0;
        for (j, b) in self.boxes.iter().enumerate() {
            if b[2] > self.boxes[k][2] {
                k = j;
            }
        }
        let [a, b, _] = self.boxes.swap_remove(k);
        let x = (a * b).sqrt();
        if !(x > a && x < b) {
            // not splittable in doubles: keep it, it stays the bound
            self.boxes.push([a, b, box_upper(c, a, b).unwrap_or(f64::NEG_INFINITY)]);
            self.fixed = true;
            return false;
        }
        self.lower = self.lower.max(point_lower(c, x));
        for (l, r) in [(a, x), (x, b)] {
            if let Some(u) = box_upper(c, l, r) {
                self.boxes.push([l, r, u]);
            }
        }
        self.settle();
        true
    }
}

/// Scratch of the certificate.
#[derive(Debug, Clone, Default)]
pub(super) struct CertWork {
    bbs: Vec<Bb>,
    cables: Vec<Cable>,
    /// Linear (q = 0) cables: their exact upper bound (None: a catenary cable).
    linear: Vec<Option<f64>>,
    cand: Vec<([f64; 6], f64)>,
    cur: Vec<([f64; 6], f64)>,
    slo: Vec<f64>,
    shi: Vec<f64>,
}

/// Interval `y·x`.
fn dot_iv(y: &[f64; 6], x: &[f64]) -> Interval {
    let mut acc = Interval::ZERO;
    for k in 0..6 {
        acc = acc + Interval::point(y[k]) * Interval::point(x[k]);
    }
    acc
}

/// Does direction `y` certify that no admissible tensions balance any... precisely: the
/// largest `y·w` over the box `w_ref ± half` exceeds the sum of the per-cable suprema?
fn certify_direction(ws: &SagWork, cw: &mut CertWork, y: &[f64; 6], wref: &[f64; 6], half: &[f64; 6], flo: &[f64], fhi: &[f64]) -> bool {
    let m = ws.m();
    let mut target = dot_iv(y, wref);
    for k in 0..6 {
        target = target + Interval::point(y[k].abs()) * Interval::point(half[k]);
    }
    let target = target.lo;
    if !target.is_finite() {
        return false;
    }
    cw.cables.clear();
    cw.linear.clear();
    cw.bbs.resize_with(m, Bb::default);
    for i in 0..m {
        let q = ws.q[i];
        let (lo, hi) = (flo[i], fhi[i]);
        if q == 0.0 {
            // straight cable: t (y·row), t ∈ [lo, hi]
            let k = dot_iv(y, &ws.straight[6 * i..6 * i + 6]);
            let ub = (k * Interval::point(hi)).hi.max((k * Interval::point(lo)).hi);
            cw.linear.push(Some(if lo > hi { f64::NEG_INFINITY } else if ub.is_nan() { f64::INFINITY } else { ub }));
            cw.cables.push(Cable { k: Interval::ZERO, rho: Interval::ZERO, qs2: Interval::ZERO, qh2: Interval::ZERO, q2: Interval::ZERO, h2: Interval::ZERO, sp: Interval::ZERO, beta: Interval::ZERO, flo: lo, fhi: hi, h_floor: 0.0, t_floor: 0.0 });
            continue;
        }
        if !(q > 0.0 && q.is_finite()) {
            return false;
        }
        let r = ws.data.rb[i];
        let p = Interval::point;
        let (yf, ym) = ([p(y[0]), p(y[1]), p(y[2])], [p(y[3]), p(y[4]), p(y[5])]);
        let (rx, ry, rz) = (p(r.x), p(r.y), p(r.z));
        // a = y_f + y_m × r
        let ax = yf[0] + (ym[1] * rz - ym[2] * ry);
        let ay = yf[1] + (ym[2] * rx - ym[0] * rz);
        let az = yf[2] + (ym[0] * ry - ym[1] * rx);
        let e = ws.e[i];
        let (s, h) = (ws.s[i], ws.h[i]);
        let pq = p(q);
        cw.linear.push(None);
        let alpha = ax * p(e.x) + ay * p(e.y);
        let rho = p(h) / p(s);
        cw.cables.push(Cable {
            k: alpha + az * rho,
            rho,
            qs2: pq * p(s) * 0.5,
            qh2: pq * p(h) * 0.5,
            q2: pq * 0.5,
            h2: p(h).sqr(),
            sp: p(s),
            beta: az,
            flo: lo,
            fhi: hi,
            h_floor: ws.h_floor[i],
            t_floor: ws.t_floor[i],
        });
    }
    for i in 0..m {
        let c = cw.cables[i];
        let bb = &mut cw.bbs[i];
        match cw.linear[i] {
            Some(u) => {
                bb.reset();
                bb.upper = u;
                bb.lower = u;
                bb.fixed = true;
            }
            None => bb.start(&c),
        }
    }
    let mut budget = BUDGET;
    let mut lowers = false;
    loop {
        let mut su = Interval::ZERO;
        let mut sl = 0.0f64;
        let mut pick = None;
        let mut gap = 0.0f64;
        for (i, bb) in cw.bbs.iter().enumerate().take(m) {
            su = su + Interval::point(bb.upper);
            sl += bb.lower;
            let g = bb.upper - bb.lower;
            if !bb.fixed && !bb.boxes.is_empty() && (g > gap || g.is_nan()) {
                gap = if g.is_nan() { f64::INFINITY } else { g };
                pick = Some(i);
            }
        }
        if su.hi < target {
            return true;
        }
        if !lowers {
            // the uppers of the start do not certify: the lower bounds, then the sums again
            lowers = true;
            for i in 0..m {
                let c = cw.cables[i];
                cw.bbs[i].start_lower(&c);
            }
            continue;
        }
        // the attained values already reach the target: y cannot certify
        if sl >= target || budget == 0 {
            return false;
        }
        let Some(i) = pick else {
            return false;
        };
        let c = cw.cables[i];
        cw.bbs[i].refine(&c);
        budget -= 1;
    }
}

/// Most violated facet directions of the linearised problem `{rowsᵀ t : lo ≤ t ≤ hi}`
/// against the box `w_ref ± half` (hyperplane shifting): up to [`CANDIDATES`] unit
/// normals with a positive violation, best first, appended to `cw.cand`.
/// On AVX2 the same code compiled for it (the same IEEE operations, no FMA: bitwise the
/// same candidates).
#[allow(clippy::too_many_arguments)]
fn violated_facets(rows: &[f64], m: usize, lo: &[f64], hi: &[f64], wref: &[f64; 6], half: &[f64; 6], combos: &[[usize; 5]], cand: &mut Vec<([f64; 6], f64)>) {
    #[cfg(target_arch = "x86_64")]
    if crate::small::has_avx2() {
        // SAFETY: AVX2 is supported (run-time detection)
        return unsafe { violated_facets_avx2(rows, m, lo, hi, wref, half, combos, cand) };
    }
    violated_facets_body(rows, m, lo, hi, wref, half, combos, cand)
}

/// [`violated_facets_body`] compiled for AVX2.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
unsafe fn violated_facets_avx2(rows: &[f64], m: usize, lo: &[f64], hi: &[f64], wref: &[f64; 6], half: &[f64; 6], combos: &[[usize; 5]], cand: &mut Vec<([f64; 6], f64)>) {
    violated_facets_body(rows, m, lo, hi, wref, half, combos, cand)
}

/// The body of [`violated_facets`].
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn violated_facets_body(rows: &[f64], m: usize, lo: &[f64], hi: &[f64], wref: &[f64; 6], half: &[f64; 6], combos: &[[usize; 5]], cand: &mut Vec<([f64; 6], f64)>) {
    if m == 8 && violated_facets_gale8(rows, lo, hi, wref, half, combos, cand) {
        return;
    }
    violated_facets_tree(rows, m, lo, hi, wref, half, combos, cand)
}

/// The prefix-tree search of [`violated_facets_body`]: one QR of each facet's first four
/// generators (shared by consecutive facets), the fifth's projection on their complement.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn violated_facets_tree(rows: &[f64], m: usize, lo: &[f64], hi: &[f64], wref: &[f64; 6], half: &[f64; 6], combos: &[[usize; 5]], cand: &mut Vec<([f64; 6], f64)>) {
    let row = |i: usize| -> [f64; 6] { std::array::from_fn(|k| rows[6 * i + k]) };
    let dot = |a: &[f64; 6], b: &[f64; 6]| (0..6).map(|k| a[k] * b[k]).sum::<f64>();
    let mut prefix = [usize::MAX; 4];
    let mut qab = [[0.0f64; 6]; 2];
    let mut vol = 0.0;
    for comb in combos {
        let pre = [comb[0], comb[1], comb[2], comb[3]];
        if pre != prefix {
            prefix = pre;
            (qab, vol) = complement2(std::array::from_fn(|c| row(pre[c])));
        }
        if !(vol > 0.0) {
            continue;
        }
        let r5 = row(comb[4]);
        let (ta, tb) = (dot(&qab[0], &r5), dot(&qab[1], &r5));
        let tn = ta.hypot(tb);
        if !(tn > 1e-9 * dot(&r5, &r5).sqrt()) {
            continue;
        }
        let e: [f64; 6] = std::array::from_fn(|k| (tb * qab[0][k] - ta * qab[1][k]) / tn);
        // the two signs share their products: rounding is odd-symmetric, so the
        // products, sums and dots of −e are exactly the negated ones of e (the sign of
        // a zero aside, which changes no comparison below)
        let ke: [f64; 8] = std::array::from_fn(|i| if i < m { dot(&e, &row(i)) } else { 0.0 });
        let (de, ae) = (dot(&e, wref), (0..6).map(|k| e[k].abs() * half[k]).sum::<f64>());
        for sgn in [1.0, -1.0] {
            let n: [f64; 6] = std::array::from_fn(|k| sgn * e[k]);
            let mut sup = 0.0;
            for i in 0..m {
                let k = if m <= 8 { sgn * ke[i] } else { dot(&n, &row(i)) };
                sup += if k >= 0.0 { k * hi[i] } else { k * lo[i] };
            }
            let reach = sgn * de + ae;
            let v = reach - sup;
            if v > 0.0 && v.is_finite() {
                cand.push((n, v));
            }
        }
    }
}

/// Smallest 5-volume of every facet, relative to the product of its five generator
/// norms, for which [`violated_facets_gale8`] runs (the prefix-tree search skips a facet
/// whose fifth generator is within `1e-9 |r₅|` of the span of the other four: ten times
/// that, so both searches take the same facets).
const GALE_FACET_RTOL: f64 = 1e-8;

/// [`violated_facets_body`] for m = 8 by the Gale dual (`docs/derivations/forces.md`, as
/// the straight capacity margin's null-space facets): one Householder QR of the eight rows
/// and the null space `(z₁, z₂)` of `Wᵀ`; the normal of the facet spanned by S is
/// `n = Σ_C ρ_j p_j` over the three generators C off it, `ρ_C = z₁,C × z₂,C`,
/// `p_j = R⁻¹ R⁻ᵀ a_j`, and `e·a_j = 0` on S. The same facets in the same order (`combos`)
/// and the same candidate test; the directions agree with the prefix tree's to rounding
/// (they only propose directions: the proof is [`certify_direction`]'s interval bound).
/// Runs only where rounding cannot change which facets are degenerate: the conditioning
/// guard of the straight margin's null-space path, and every facet's 5-volume above
/// [`GALE_FACET_RTOL`] times its generator norms; else `false` (nothing pushed) and the
/// caller runs the prefix-tree search.
#[inline(always)]
fn violated_facets_gale8(rows: &[f64], lo: &[f64], hi: &[f64], wref: &[f64; 6], half: &[f64; 6], combos: &[[usize; 5]], cand: &mut Vec<([f64; 6], f64)>) -> bool {
    use crate::forces::{gale_guard8, gale_null8, gale_p, gale_qr8};
    const M: usize = 8;
    const F: usize = 56;
    if rows.len() < 6 * M || lo.len() < M || hi.len() < M || combos.len() != F {
        return false;
    }
    let mut a = [[0.0f64; M]; 6];
    let mut norms = [0.0f64; M];
    for i in 0..M {
        let mut n2 = 0.0;
        for k in 0..6 {
            a[k][i] = rows[6 * i + k];
            n2 += a[k][i] * a[k][i];
        }
        norms[i] = n2.sqrt();
    }
    let Some(qr) = gale_qr8(a) else { return false };
    let Some(gall) = gale_guard8(&qr, &norms) else { return false };
    let (z, ri, det) = (gale_null8(&qr), qr.ri, qr.det);
    // p_j = R⁻¹ R⁻ᵀ a_j
    let mut p = [[0.0f64; 6]; M];
    for (j, pj) in p.iter_mut().enumerate() {
        *pj = gale_p(&ri, &rows[6 * j..6 * j + 6]);
    }
    // the facets in the order of `combos`; any (nearly) degenerate one: nothing pushed,
    // the prefix tree decides
    let start = cand.len();
    let (z1, z2) = (&z[0], &z[1]);
    for comb in combos {
        let mut mask = 0u32;
        for &i in comb {
            mask |= 1u32 << (i & 31);
        }
        let mut c = [0usize; 3];
        let mut nc = 0;
        for i in 0..M {
            if mask & (1 << i) == 0 && nc < 3 {
                c[nc] = i;
                nc += 1;
            }
        }
        if nc != 3 || mask.count_ones() != 5 || mask >> M != 0 {
            cand.truncate(start);
            return false;
        }
        let [ja, jb, jc] = c;
        let ra = z1[jb] * z2[jc] - z1[jc] * z2[jb];
        let rb = z1[jc] * z2[ja] - z1[ja] * z2[jc];
        let rc = z1[ja] * z2[jb] - z1[jb] * z2[ja];
        let mut n = [0.0f64; 6];
        let mut n2 = 0.0;
        for k in 0..6 {
            n[k] = ra * p[ja][k] + rb * p[jb][k] + rc * p[jc][k];
            n2 += n[k] * n[k];
        }
        let nl = n2.sqrt();
        if !(det * nl > GALE_FACET_RTOL * (gall / (norms[ja] * norms[jb] * norms[jc]))) {
            cand.truncate(start);
            return false;
        }
        let mut e = [0.0f64; 6];
        let (mut de, mut ae) = (0.0, 0.0);
        for k in 0..6 {
            e[k] = n[k] / nl;
            de += e[k] * wref[k];
            ae += e[k].abs() * half[k];
        }
        let mut ke = [0.0f64; 3];
        for l in 0..3 {
            let j = c[l];
            let mut t = 0.0;
            for k in 0..6 {
                t += e[k] * rows[6 * j + k];
            }
            ke[l] = t;
        }
        for sgn in [1.0, -1.0] {
            let mut sup = 0.0;
            for l in 0..3 {
                let (k, j) = (sgn * ke[l], c[l]);
                sup += if k >= 0.0 { k * hi[j] } else { k * lo[j] };
            }
            let v = (sgn * de + ae) - sup;
            if v > 0.0 && v.is_finite() {
                let mut y = e;
                for v in y.iter_mut() {
                    *v *= sgn;
                }
                cand.push((y, v));
            }
        }
    }
    true
}

/// Try to certify infeasibility at the current iterate of the fixed point: candidate
/// directions from the violated facets of the straight start (`straight`) and of the
/// current structure matrix, each checked by [`certify_direction`] on the catenary curves
/// (which depends on the pose and the direction only, not on the iterate).
pub(super) fn certify(ws: &mut SagWork, wref: &[f64; 6], half: &[f64; 6], flo: &[f64], fhi: &[f64], straight: bool) -> bool {
    let m = ws.m();
    if ws.combos.is_empty() {
        // the facet combinations, made on the first attempt of this workspace only
        ws.combos = crate::forces::combos5(m);
    }
    let mut cw = std::mem::take(&mut ws.cert);
    cw.cand.clear();
    cw.cur.clear();
    if straight {
        cw.slo.clear();
        cw.shi.clear();
        for i in 0..m {
            let l = flo[i].max(ws.t_floor[i]);
            cw.slo.push(l);
            cw.shi.push(fhi[i].max(l));
        }
        violated_facets(&ws.straight, m, &cw.slo, &cw.shi, wref, half, &ws.combos, &mut cw.cand);
    }
    violated_facets(&ws.jac, m, &ws.lo, &ws.hi, wref, half, &ws.combos, &mut cw.cur);
    cw.cand.append(&mut cw.cur);
    cw.cand.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut ok = false;
    let n = cw.cand.len().min(2 * CANDIDATES);
    for j in 0..n {
        let y = cw.cand[j].0;
        if certify_direction(ws, &mut cw, &y, wref, half, flo, fhi) {
            ok = true;
            break;
        }
    }
    ws.cert = cw;
    ok
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Eight rows: a seeded, well-conditioned random set, then one with a repeated row.
    fn rows8(seed: u64, repeat: bool) -> Vec<f64> {
        let mut x = seed;
        let mut next = || {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut r: Vec<f64> = (0..48).map(|_| next()).collect();
        if repeat {
            let (a, b) = r.split_at_mut(6);
            b[..6].copy_from_slice(a);
        }
        r
    }

    #[test]
    fn gale_facets_propose_the_prefix_tree_directions() {
        let combos = crate::forces::combos5(8);
        let (lo, hi) = ([0.5; 8], [3.0; 8]);
        let half = [0.2, 0.3, 0.1, 0.05, 0.02, 0.04];
        let mut used = 0;
        for seed in 0..200u64 {
            let rows = rows8(seed, false);
            // a wrench far enough out that several facets are violated
            let wref: [f64; 6] = std::array::from_fn(|k| 3.0 * rows[k] + 2.0 * rows[6 + k] - 4.0 * rows[12 + k]);
            let (mut g, mut t) = (Vec::new(), Vec::new());
            violated_facets_tree(&rows, 8, &lo, &hi, &wref, &half, &combos, &mut t);
            if !violated_facets_gale8(&rows, &lo, &hi, &wref, &half, &combos, &mut g) {
                assert!(g.is_empty());
                continue;
            }
            used += 1;
            // the same facets, in the same order, up to the sign of a normal with both
            // signs violated (then both are pushed) and rounding
            let key = |c: &[([f64; 6], f64)]| {
                let mut v: Vec<_> = c.iter().map(|(n, v)| (*n, *v)).collect();
                v.sort_by(|a, b| b.1.total_cmp(&a.1));
                v
            };
            let (g, t) = (key(&g), key(&t));
            assert_eq!(g.len(), t.len(), "seed {seed}");
            for ((ng, vg), (nt, vt)) in g.iter().zip(&t) {
                assert!((vg - vt).abs() <= 1e-9 * (1.0 + vt.abs()), "seed {seed}: {vg} vs {vt}");
                let d = (0..6).map(|k| (ng[k] - nt[k]).abs()).fold(0.0, f64::max);
                let n1 = (0..6).map(|k| ng[k] * ng[k]).sum::<f64>();
                assert!(d <= 1e-9 && (n1 - 1.0).abs() < 1e-12, "seed {seed}: {ng:?} vs {nt:?}");
            }
        }
        assert!(used > 150, "the Gale path ran on {used} of 200");
        // a repeated row: every facet with both copies is degenerate: the prefix tree
        let rows = rows8(1, true);
        let mut g = Vec::new();
        assert!(!violated_facets_gale8(&rows, &lo, &hi, &[10.0; 6], &half, &combos, &mut g));
        assert!(g.is_empty());
    }
    use crate::cable::catenary::catenary_end_forces;

    #[test]
    fn enclosure_contains_the_catenary_end_forces() {
        // y·g = α H − β V, T_p = hyp(H, V), T_b = hyp(H, V_b) at points inside [a, b]
        for &(s, h, q) in &[(3.0, -2.0, 0.981), (2.5, 1.5, 0.981), (200.0, -120.0, 61.6), (4.0, 0.0, 2.0)] {
            let p = Interval::point;
            let c = Cable { k: p(0.3) + p(-0.7) * (p(h) / p(s)), rho: p(h) / p(s), qs2: p(q) * p(s) * 0.5, qh2: p(q) * p(h) * 0.5, q2: p(q) * 0.5, h2: p(h).sqr(), sp: p(s), beta: p(-0.7), flo: 0.0, fhi: 1e9, h_floor: 0.0, t_floor: 0.0 };
            let hf = q * s / 2.0;
            for (a, b) in [(hf, 2.0 * hf), (hf, 1000.0 * hf), (3.0 * hf, 3.0 * hf)] {
                let (phi, tp, tb) = enclose(&c, a, b);
                for k in 0..=50 {
                    let x = a * (b / a).powf(k as f64 / 50.0);
                    let (v, vb, _) = catenary_end_forces(s, h, x, q).unwrap();
                    let f = 0.3 * x + 0.7 * v;
                    assert!(phi.lo <= f && f <= phi.hi, "{f} not in {phi:?}");
                    assert!(tp.contains(x.hypot(v)) && tb.contains(x.hypot(vb)));
                }
                // a tight enclosure on a thin box
                let (phi, _, _) = enclose(&c, 2.0 * hf, 2.0 * hf * (1.0 + 1e-9));
                assert!(phi.width() < 1e-6 * (1.0 + phi.mag()));
            }
        }
    }
}
