//! Real roots of a real polynomial when every one of them is simple and well separated:
//! the fast path of the H4 forward kinematics, which keeps only the real roots of its
//! degree-8 polynomial (`rust/h4/fk.rs`). Where the answer needs more care — a cluster
//! of roots near the real axis, a sign that rounding could flip — it declines (`None`)
//! and the caller takes the full complex solver ([`crate::roots::roots`]).
//!
//! Method (derivative chain, no complex arithmetic): the real root of `p⁽ⁿ⁻¹⁾` (linear)
//! splits the real line into two pieces on which `p⁽ⁿ⁻²⁾` is monotone, so each holds at
//! most one root of it, present exactly when the values at the ends differ in sign (or,
//! for an unbounded piece, the value at its end and the sign at infinity); those roots
//! split the line for `p⁽ⁿ⁻³⁾`, and so on down to `p`. The split points of a level are the
//! roots of its first and second derivatives (so it is monotone with one convexity on
//! every piece) and the extreme roots of all higher derivatives. Each root is found by
//! Newton's method kept inside its bracket (a bisection step when Newton would leave it),
//! started at the end where `f f'' > 0` (Fourier's condition: monotone convergence) or
//! at a quadratic or secant estimate inside. Beyond the extreme roots of every higher
//! derivative all Taylor coefficients of `f` have one sign, so the root there lies within
//! `min_k (|f|/|f⁽ᵏ⁾/k!|)^(1/k)` (k ≤ 2) of that end: the unbounded piece gets a bracket.
//!
//! A sign is used only when it is **trusted**: `|p̂(x)|` above the running error bound of
//! Horner's rule, `2 n ε Σ|a_i||x|ⁱ` (twice the standard `γ_2n` bound), else the call
//! declines (a split point that is not a root of the level's derivative — f monotone
//! across it — is dropped instead). With trusted signs at every bracket end the count is
//! exact: the computed roots are all the real roots of the polynomial with the given
//! double coefficients.
//!
//! **Clusters** (docs/derivations/h4_fk.md §5.1): a group of `m` roots (real or complex)
//! within `ρ` of a real point has a root `x` of `p⁽ᵐ⁻¹⁾` near it (conjugate symmetry),
//! where the Taylor coefficients `c_i = p⁽ⁱ⁾(x)/i!` satisfy `|c_i| ≲ C(m, i) ρ^(m−i) |c_m|`
//! for every `i < m`. The call declines when that holds with `ρ = CLUSTER_TOL (1 + |x|)`
//! at a real root of p′, p″ or p‴ (m = 2, 3, 4): close real pairs, double roots, near-real
//! complex pairs (`|Im| ≲ CLUSTER_TOL (1 + |x|)`) and clusters of three or four. What it
//! returns is then the complete set of real roots, none of them part of such a cluster.

/// Largest degree handled (higher degrees decline).
pub const MAX_REAL_DEGREE: usize = 16;

/// Relative cluster radius (to `1 + |x|`) below which the fast path declines.
pub const CLUSTER_TOL: f64 = 2e-3;

const EPS: f64 = f64::EPSILON;

/// Newton–bisection steps per bracket before the call declines.
const MAX_STEPS: usize = 200;

/// `(p(x), p'(x), Σ|a_i||x|ⁱ)` by Horner's rule.
#[inline(always)]
fn eval(c: &[f64], x: f64) -> (f64, f64, f64) {
    let ax = x.abs();
    let mut p = c[0];
    let mut d = 0.0;
    let mut a = c[0].abs();
    for &ci in &c[1..] {
        d = d * x + p;
        p = p * x + ci;
        a = a * ax + ci.abs();
    }
    (p, d, a)
}

/// The root of `c` in `(lo, hi)`, where `c` is monotone and `c(lo)` has the (trusted)
/// sign `s_lo`, `c(hi)` the other, by Newton's method from `x` with the bracket kept by
/// the signs: a bisection step whenever Newton would leave it. Stops at a value within
/// Horner's error bound, a step below `4ε|x|`, a step that quadratic convergence puts
/// below `ε|x|` for the next one (`|Δ|³ ≤ ε|x| |Δ_prev|²` with `|Δ| < 10⁻³|Δ_prev|`), or a
/// bracket of width `2ε|x|`. `None` after [`MAX_STEPS`] or at a non-finite value.
fn solve_bracket(c: &[f64], mut lo: f64, mut hi: f64, s_lo: f64, mut x: f64) -> Option<f64> {
    let n = (c.len() - 1) as f64;
    let mut prev = f64::INFINITY;
    for _ in 0..MAX_STEPS {
        let (p, d, a) = eval(c, x);
        if !(p.is_finite() && d.is_finite()) {
            return None;
        }
        if p.abs() <= 2.0 * n * EPS * a {
            return Some(x);
        }
        if (p > 0.0) == (s_lo > 0.0) {
            lo = x;
        } else {
            hi = x;
        }
        let dx = p / d;
        let xn = x - dx;
        let inside = xn > lo && xn < hi;
        if inside {
            let s = dx.abs();
            if s <= 4.0 * EPS * x.abs() || (prev.is_finite() && s < 1e-3 * prev && s * s * s <= EPS * xn.abs() * prev * prev) {
                return Some(xn);
            }
            prev = s;
            x = xn;
        } else {
            prev = f64::INFINITY;
            x = 0.5 * (lo + hi);
        }
        if hi - lo <= 2.0 * EPS * lo.abs().max(hi.abs()) {
            return Some(0.5 * (lo + hi));
        }
    }
    None
}

/// Distance bound from `x` to the root of `lv[j]` beyond `x` (right of the largest, or
/// left of the least, real root of every higher derivative): there every Taylor
/// coefficient `t_k = p⁽ʲ⁺ᵏ⁾(x)/k!`, `k ≥ 1`, has one sign, opposite to `t_0`'s, so the
/// root `h` has `|t_k| hᵏ ≤ |t_0|` for each k: `h ≤ min_k (|t_0|/|t_k|)^(1/k)`, k ≤ 2.
fn tail_step(lv: &Levels, j: usize, x: f64, t0: f64) -> f64 {
    const INV_FACT: [f64; 3] = [1.0, 1.0, 0.5];
    let mut h = f64::INFINITY;
    for k in 1..=2usize {
        if j + k > lv.n {
            break;
        }
        let tk = (eval(lv.get(j + k), x).0 * INV_FACT[k]).abs();
        if tk > 0.0 {
            let r = t0.abs() / tk;
            h = h.min(if k == 1 { r } else { r.sqrt() });
        }
    }
    h
}

/// The coefficients of `p, p', …, p⁽ⁿ⁾`, packed (level j has `n − j + 1`).
struct Levels {
    n: usize,
    c: [f64; LEVELS_LEN],
    off: [usize; MAX_REAL_DEGREE + 1],
}

const LEVELS_LEN: usize = (MAX_REAL_DEGREE + 1) * (MAX_REAL_DEGREE + 2) / 2;

impl Levels {
    fn new(p: &[f64]) -> Levels {
        let n = p.len() - 1;
        let mut lv = Levels { n, c: [0.0; LEVELS_LEN], off: [0; MAX_REAL_DEGREE + 1] };
        lv.c[..=n].copy_from_slice(p);
        let mut o = 0usize;
        for j in 1..=n {
            let len_prev = n - j + 2;
            let prev = o;
            o += len_prev;
            lv.off[j] = o;
            let deg = (len_prev - 1) as f64;
            for i in 0..len_prev - 1 {
                lv.c[o + i] = lv.c[prev + i] * (deg - i as f64);
            }
        }
        lv
    }
    #[inline(always)]
    fn get(&self, j: usize) -> &[f64] {
        let o = self.off[j];
        &self.c[o..o + self.n - j + 1]
    }
}

/// All real roots of `c` (highest power first), ascending, into `out`: `Some(count)` when
/// each is simple and no cluster lies near the real axis (see the module text), `None`
/// when the call declines (degree 0 or above [`MAX_REAL_DEGREE`], a zero leading
/// coefficient, non-finite coefficients, an untrusted sign, a cluster, no convergence).
pub fn separated_real_roots(c: &[f64], out: &mut [f64; MAX_REAL_DEGREE]) -> Option<usize> {
    let n = c.len().checked_sub(1)?;
    if n == 0 || n > MAX_REAL_DEGREE || c[0] == 0.0 || c.iter().any(|v| !v.is_finite()) {
        return None;
    }
    if n == 1 {
        let r = -c[1] / c[0];
        out[0] = r;
        return r.is_finite().then_some(1);
    }
    let lv = Levels::new(c);
    // roots of level j + 1 (`cur`) and j + 2 (`inf`), ascending; lo_all/hi_all: the least
    // and largest real root of every level above j
    let mut cur = [0.0f64; MAX_REAL_DEGREE];
    let mut inf = [0.0f64; MAX_REAL_DEGREE];
    let lin = lv.get(n - 1);
    cur[0] = -lin[1] / lin[0];
    if !cur[0].is_finite() {
        return None;
    }
    let (mut mc, mut mi) = (1usize, 0usize);
    let (mut lo_all, mut hi_all) = (cur[0], cur[0]);
    const INV_FACT: [f64; 5] = [1.0, 1.0, 0.5, 1.0 / 6.0, 1.0 / 24.0];
    for j in (0..n - 1).rev() {
        // cluster test at the real roots x of p⁽ʲ⁺¹⁾ (m = j + 2 ≤ 4): every Taylor
        // coefficient c_i, i < m − 1, within C(m, i) ρ^(m−i) |c_m| (c_(m−1) = 0 there)
        let mord = j + 2;
        if mord <= 4 {
            const BINOM: [[f64; 4]; 5] = [[0.0; 4], [0.0; 4], [1.0, 0.0, 0.0, 0.0], [1.0, 3.0, 0.0, 0.0], [1.0, 4.0, 6.0, 0.0]];
            for &x in &cur[..mc] {
                let cm = eval(lv.get(mord), x).0.abs() * INV_FACT[mord];
                let r = CLUSTER_TOL * (1.0 + x.abs());
                let mut cluster = true;
                for i in 0..mord - 1 {
                    let ci = eval(lv.get(i), x).0.abs() * INV_FACT[i];
                    if ci > BINOM[mord][i] * r.powi((mord - i) as i32) * cm {
                        cluster = false;
                        break;
                    }
                }
                if cluster {
                    return None;
                }
            }
        }
        let f = lv.get(j);
        if f.len() == 3 {
            // the quadratic level in closed form (stable: q = −(b + sgn b √D)/2, roots q/a,
            // c/q); a discriminant within rounding of 0 (a double root) declines
            let (a, b, cc) = (f[0], f[1], f[2]);
            let disc = b * b - 4.0 * a * cc;
            if !(disc.abs() > 8.0 * EPS * (b * b + 4.0 * (a * cc).abs())) {
                return None;
            }
            let mut next = [0.0f64; MAX_REAL_DEGREE];
            let mut k = 0usize;
            if disc > 0.0 {
                let q = -0.5 * (b + disc.sqrt().copysign(b));
                let (r1, r2) = (q / a, cc / q);
                if !(r1.is_finite() && r2.is_finite()) {
                    return None;
                }
                next[0] = r1.min(r2);
                next[1] = r1.max(r2);
                k = 2;
                lo_all = lo_all.min(next[0]);
                hi_all = hi_all.max(next[1]);
            }
            inf = cur;
            mi = mc;
            cur = next;
            mc = k;
            continue;
        }
        let d2 = lv.get(j + 2);
        // split points: the roots of p⁽ʲ⁺¹⁾ and p⁽ʲ⁺²⁾ and the extreme roots above (merged,
        // ascending, equal values once): f is monotone with one convexity between two
        // (a split point that is not a root of f' — an inflection point or an extreme root
        // of a higher derivative — where f is within rounding of 0 is dropped: f is
        // monotone across it, so the two pieces merge into one bracket)
        const NP: usize = 2 * MAX_REAL_DEGREE + 2;
        let mut pts = [0.0f64; NP];
        let mut vals = [0.0f64; NP];
        let mut np = 0usize;
        let deg = (f.len() - 1) as f64;
        {
            let (mut a, mut b) = (0usize, 0usize);
            let mut push = |v: f64, critical: bool| -> Option<()> {
                if np > 0 && !(pts[np - 1] < v) {
                    return Some(());
                }
                let (p, _, s) = eval(f, v);
                if p.abs() > 2.0 * deg * EPS * s {
                    pts[np] = v;
                    vals[np] = p;
                    np += 1;
                    Some(())
                } else if critical || !p.is_finite() {
                    None // untrusted sign at a root of f' (a double root within rounding)
                } else {
                    Some(())
                }
            };
            // the extreme points start the tails' Taylor bounds, valid only from them: an
            // untrusted sign there declines as at a root of f'
            push(lo_all, true)?;
            while a < mc || b < mi {
                if b >= mi || (a < mc && cur[a] <= inf[b]) {
                    a += 1;
                    push(cur[a - 1].clamp(lo_all, hi_all), true)?;
                } else {
                    b += 1;
                    push(inf[b - 1].clamp(lo_all, hi_all), false)?;
                }
            }
            push(hi_all, true)?;
        }
        if np == 0 {
            return None;
        }
        let mut next = [0.0f64; MAX_REAL_DEGREE];
        let mut k = 0usize;
        let lead = f[0];
        // left tail: a root below lo_all when f(lo_all) differs in sign from f(−∞)
        let s_minf = if (f.len() - 1) % 2 == 0 { lead } else { -lead };
        if (vals[0] > 0.0) != (s_minf > 0.0) {
            let h = tail_step(&lv, j, pts[0], vals[0]);
            if !(h.is_finite() && h > 0.0) {
                return None;
            }
            let x0 = pts[0] - h;
            next[k] = solve_bracket(f, pts[0] - 2.0 * h, pts[0], -vals[0].signum(), x0)?;
            k += 1;
        }
        for w in 0..np - 1 {
            let (u, v) = (pts[w], pts[w + 1]);
            let (fu, fv) = (vals[w], vals[w + 1]);
            if (fu > 0.0) == (fv > 0.0) {
                continue;
            }
            if k >= MAX_REAL_DEGREE {
                return None;
            }
            // start: Newton from the end where f f'' > 0 (Fourier: monotone convergence),
            // bettered by the quadratic step from the other end or the secant point when
            // that lies inside
            let s2 = eval(d2, 0.5 * (u + v)).0;
            let fourier_u = (fu > 0.0) == (s2 > 0.0);
            let (other, fo) = if fourier_u { (v, fv) } else { (u, fu) };
            let mut x0 = if fourier_u { u } else { v };
            let e = eval(d2, other).0;
            if e != 0.0 {
                let cand = if fo * e < 0.0 {
                    let h = (2.0 * (fo / e).abs()).sqrt();
                    if fourier_u {
                        other - h
                    } else {
                        other + h
                    }
                } else {
                    u - fu * (v - u) / (fv - fu)
                };
                if cand > u && cand < v {
                    x0 = cand;
                }
            }
            next[k] = solve_bracket(f, u, v, fu.signum(), x0)?;
            k += 1;
        }
        // right tail: a root above hi_all when f(hi_all) differs in sign from f(+∞)
        if (vals[np - 1] > 0.0) != (lead > 0.0) {
            if k >= MAX_REAL_DEGREE {
                return None;
            }
            let xr = pts[np - 1];
            let h = tail_step(&lv, j, xr, vals[np - 1]);
            if !(h.is_finite() && h > 0.0) {
                return None;
            }
            next[k] = solve_bracket(f, xr, xr + 2.0 * h, vals[np - 1].signum(), xr + h)?;
            k += 1;
        }
        if k > 0 {
            lo_all = lo_all.min(next[0]);
            hi_all = hi_all.max(next[k - 1]);
        }
        inf = cur;
        mi = mc;
        cur = next;
        mc = k;
    }
    out[..mc].copy_from_slice(&cur[..mc]);
    Some(mc)
}

/// The real roots of one polynomial (highest power first) for the public call: the fast
/// path (its roots polished by Newton with compensated residuals), else the real ones
/// among the complex solver's certified roots. Returns
/// `(roots ascending, count, exact)`; `exact` is false when the complex solver left some
/// root unclassified or uncertified (a close pair or double root within rounding: its
/// real part is not among the roots, and the count may be short by those). Errors:
/// non-finite coefficients, degree above [`crate::roots::MAX_DEGREE`].
pub fn real_roots(coeffs: &[f64], out: &mut [f64; crate::roots::MAX_DEGREE]) -> crate::error::Result<(usize, bool)> {
    crate::error::check_finite("coeffs", coeffs)?;
    let first = coeffs.iter().position(|&v| v != 0.0).unwrap_or(coeffs.len());
    let c = &coeffs[first..];
    let mut fast = [0.0f64; MAX_REAL_DEGREE];
    if c.len() > 1 {
        if let Some(k) = separated_real_roots(c, &mut fast) {
            // Newton with compensated residuals (as the complex solver polishes its real
            // roots): plain Horner leaves a root anywhere in its rounding-noise band
            let mut rev = [0.0f64; MAX_REAL_DEGREE + 1];
            for (r, &v) in rev.iter_mut().zip(c.iter().rev()) {
                *r = v;
            }
            for (o, &x) in out.iter_mut().zip(&fast[..k]) {
                *o = crate::roots::polish_real(c, &rev[..c.len()], x);
            }
            out[..k].sort_by(f64::total_cmp);
            return Ok((k, true));
        }
    }
    let (z, flags, len) = crate::roots::roots_stack(coeffs)?;
    let mut k = 0usize;
    let mut exact = true;
    for (w, &f) in z.iter().zip(&flags).take(len) {
        exact &= f == crate::roots::FLAG_OK;
        if w.im == 0.0 && k < out.len() {
            out[k] = w.re;
            k += 1;
        }
    }
    // roots_stack sorts by real part (then imaginary): the real ones come out ascending
    Ok((k, exact))
}

crate::row_outputs! {
    /// Outputs of [`real_roots_into`], `w = n_coef − 1` slots per row.
    pub struct RealRootsOut / RealRootsBatch (w: usize) {
        /// (N, w) real roots, ascending, NaN-padded.
        roots: f64 = [w],
        /// (N,) number of real roots.
        count: u32 = [],
        /// (N,) whether the count is proved (see [`real_roots`]).
        exact: bool = [],
    }
}

/// Batched [`real_roots`] of `N` polynomials of `n_coef` coefficients each (row-major)
/// into caller buffers; status INVALID_INPUT for non-finite rows, OUT_OF_BOUNDS where a
/// root lies beyond the double range.
pub fn real_roots_into(exec: &crate::batch::Exec<'_>, coeffs: &[f64], n_coef: usize, out: RealRootsOut<'_>, status: &mut [u8]) -> crate::error::Result<crate::batch::Done> {
    use crate::status::Status;
    if n_coef < 1 || n_coef > crate::roots::MAX_DEGREE + 1 {
        return Err(crate::error::Error::Invalid(format!("real_roots: {} coefficients per row; expected 1..={}", n_coef, crate::roots::MAX_DEGREE + 1)));
    }
    let input = crate::batch::Flat::new("coeffs", coeffs, n_coef)?;
    crate::batch::run(exec, &input, out, status, || (), |_, row, mut o| {
        o.roots.fill(f64::NAN);
        let mut r = [0.0f64; crate::roots::MAX_DEGREE];
        match real_roots(row, &mut r) {
            Ok((k, exact)) => {
                let k = k.min(o.roots.len());
                o.roots[..k].copy_from_slice(&r[..k]);
                o.count[0] = k as u32;
                o.exact[0] = exact;
                if r[..k].iter().all(|v| v.is_finite()) {
                    Status::Ok
                } else {
                    Status::OutOfBounds
                }
            }
            Err(_) => {
                o.count[0] = 0;
                o.exact[0] = false;
                Status::InvalidInput
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from_roots(r: &[f64], pairs: &[(f64, f64)], lead: f64) -> Vec<f64> {
        let mut c = vec![lead];
        let mul = |c: &mut Vec<f64>, f: &[f64]| {
            let mut o = vec![0.0; c.len() + f.len() - 1];
            for (i, a) in c.iter().enumerate() {
                for (k, b) in f.iter().enumerate() {
                    o[i + k] += a * b;
                }
            }
            *c = o;
        };
        for &x in r {
            mul(&mut c, &[1.0, -x]);
        }
        for &(a, b) in pairs {
            mul(&mut c, &[1.0, -2.0 * a, a * a + b * b]);
        }
        c
    }

    #[test]
    fn known_real_roots_and_pairs() {
        let c = from_roots(&[-2.1, -1.7, -0.1, 0.0065], &[(0.032, 0.89), (0.06, 0.83)], 1.6e15);
        let mut out = [0.0; MAX_REAL_DEGREE];
        let k = separated_real_roots(&c, &mut out).expect("separated");
        assert_eq!(k, 4);
        for (got, want) in out[..k].iter().zip([-2.1, -1.7, -0.1, 0.0065]) {
            assert!((got - want).abs() <= 1e-13 * (1.0 + want.abs()), "{got} vs {want}");
        }
        // no real root at all
        let c = from_roots(&[], &[(0.5, 1.0), (-1.0, 0.3)], -3.0);
        assert_eq!(separated_real_roots(&c, &mut out), Some(0));
    }

    #[test]
    fn declines_clusters_and_bad_input() {
        let mut out = [0.0; MAX_REAL_DEGREE];
        // close real pair, near-real complex pair, triple cluster, double root
        for c in [
            from_roots(&[0.5, 0.5005, -1.0], &[], 1.0),
            from_roots(&[-1.0], &[(0.3, 1e-5)], 1.0),
            from_roots(&[0.7], &[(0.7, 1e-4)], 2.0),
            from_roots(&[2.0, 2.0, 0.1], &[(0.0, 1.0)], 1.0),
        ] {
            assert_eq!(separated_real_roots(&c, &mut out), None, "{c:?}");
        }
        assert_eq!(separated_real_roots(&[0.0, 1.0, 2.0], &mut out), None);
        assert_eq!(separated_real_roots(&[1.0, f64::NAN, 2.0], &mut out), None);
        assert_eq!(separated_real_roots(&[1.0], &mut out), None);
        assert_eq!(separated_real_roots(&vec![1.0; MAX_REAL_DEGREE + 2], &mut out), None);
    }

    #[test]
    fn root_at_an_inflection_point_and_low_degrees() {
        let mut out = [0.0; MAX_REAL_DEGREE];
        // (x − 1)(x − 2)(x − 3): the middle root is the inflection point
        assert_eq!(separated_real_roots(&[1.0, -6.0, 11.0, -6.0], &mut out), Some(3));
        for (g, w) in out[..3].iter().zip([1.0, 2.0, 3.0]) {
            assert!((g - w).abs() <= 4e-15 * w, "{g} vs {w}");
        }
        assert_eq!(separated_real_roots(&[2.0, -3.0], &mut out), Some(1));
        assert_eq!(out[0], 1.5);
        assert_eq!(separated_real_roots(&[1.0, 0.0, 1.0], &mut out), Some(0));
        assert_eq!(separated_real_roots(&[1.0, -3.0, 2.0], &mut out), Some(2));
        assert_eq!((out[0], out[1]), (1.0, 2.0));
    }

    #[test]
    fn pair_just_outside_the_cluster_radius_is_separate() {
        // a complex pair 0.05 off the axis and a real pair 0.1 apart: well separated
        let c = from_roots(&[0.3, 0.4], &[(-0.5, 0.05)], 1.0);
        let mut out = [0.0; MAX_REAL_DEGREE];
        assert_eq!(separated_real_roots(&c, &mut out), Some(2));
        assert!((out[0] - 0.3).abs() < 1e-14 && (out[1] - 0.4).abs() < 1e-14);
    }

    /// The independent complex solver (`crate::roots`, Aberth–Ehrlich with certification)
    /// as oracle on seeded random polynomials: where the fast path answers, it has exactly
    /// the certified real roots (count and values); on constructed well-separated cases it
    /// must answer.
    #[test]
    fn agrees_with_the_complex_solver_on_random_polynomials() {
        let mut s: u64 = 0x2545_f491_4f6c_dd1d;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut answered, mut constructed) = (0, 0);
        for case in 0..6000 {
            let c: Vec<f64> = if case % 2 == 0 {
                // standard-normal-like coefficients (sum of uniforms), degree 2..16
                let n = 2 + case / 2 % 15;
                (0..=n).map(|_| (0..4).map(|_| rnd() - 0.5).sum::<f64>()).collect()
            } else {
                // roots placed on a grid 0.05 apart (well separated), pairs 0.2 off the axis
                let nr = case / 2 % 7;
                let np = case / 14 % 4;
                let mut slots: Vec<f64> = (0..80).map(|k| -2.0 + 0.05 * k as f64).collect();
                let mut rs = vec![];
                for _ in 0..nr {
                    let k = (rnd() * slots.len() as f64) as usize % slots.len();
                    rs.push(slots.remove(k));
                }
                let ps: Vec<(f64, f64)> = (0..np).map(|_| (4.0 * rnd() - 2.0, 0.2 + rnd())).collect();
                if nr + 2 * np == 0 {
                    continue;
                }
                constructed += 1;
                from_roots(&rs, &ps, 0.5 + rnd())
            };
            let mut out = [0.0; MAX_REAL_DEGREE];
            let got = separated_real_roots(&c, &mut out);
            if case % 2 == 1 {
                assert!(got.is_some(), "declined a well-separated case {c:?}");
            }
            let Some(k) = got else { continue };
            answered += 1;
            let r = crate::roots::roots(&c).unwrap();
            let mut real: Vec<f64> = r.z.iter().zip(&r.flags).filter(|(z, _)| z.im == 0.0).map(|(z, _)| z.re).collect();
            assert!(r.flags.iter().all(|&f| f == crate::roots::FLAG_OK), "oracle not certified for {c:?}");
            real.sort_by(|a, b| a.partial_cmp(b).unwrap());
            assert_eq!(k, real.len(), "{c:?}: {:?} vs {real:?}", &out[..k]);
            // to the accuracy Horner's rule allows: the noise width 2nε Σ|a_i||w|ⁱ / |p'(w)|
            // (a few times it), or 1e-14 relative for well-conditioned roots
            for (g, w) in out[..k].iter().zip(&real) {
                let (_, d, a) = eval(&c, *w);
                let width = 2.0 * (c.len() - 1) as f64 * EPS * a / d.abs();
                assert!((g - w).abs() <= 8.0 * width + 1e-14 * (1.0 + w.abs()), "{c:?}: {g} vs {w} (noise width {width:e})");
            }
        }
        assert!(constructed > 2500 && answered > 5000, "{constructed} constructed, {answered} answered");
    }
}
