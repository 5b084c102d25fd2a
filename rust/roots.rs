//! All complex roots of a real polynomial (degree ≤ [`MAX_DEGREE`]).
//!
//! Coefficients are in `numpy.roots` order (highest power first). Leading zeros are
//! stripped (the degree drops, as in numpy); trailing zeros give exact zero roots.
//!
//! Algorithm (chosen on evidence, see `docs/benchmarks.md` and `tests/test_roots.py`):
//! 1. scaling by powers of two (exact: the scaled polynomial has exactly the given roots,
//!    times 2^−e): the leading coefficient to [0.5, 2) and the variable by the Fujiwara
//!    radius `ρ ≈ max_k |a_k/a_0|^(1/k)`, so every root of the scaled polynomial has
//!    modulus ≤ 2 and its coefficients are ≤ ~1 (badly scaled inputs such as
//!    `[1, 1e100, 1e200]` become `[1, 1, 1]`);
//! 2. Bini's initial approximations from the upper convex hull of `(i, log|a_i|)`;
//! 3. Aberth–Ehrlich simultaneous iteration (Gauss–Seidel updates), `p/p'` on the reversed
//!    polynomial for `|z| > 1`; a root stops when `|p(z)|` is below the running
//!    rounding-error bound of Horner's rule, at most [`MAX_ITER`] sweeps;
//! 4. classification: conjugate pairing, real roots polished by Newton with compensated
//!    Horner; a close pair near the real axis is decided at the critical point `x*` of p
//!    (`p(x*)·p''(x*) < 0` ⇒ two real roots `x* ± √(−2p/p'')`, else a complex pair);
//! 5. **certification** (Braess–Hadeler / Carstensen inclusion): with the Weierstrass
//!    corrections `W_i = p(z_i)/(a_0 ∏_{j≠i}(z_i − z_j))` evaluated by compensated
//!    (double-double accurate) Horner, its error bound added, every zero lies in the union
//!    of the disks `D(z_i, n|W_i|)` and each connected component of k disks holds exactly k
//!    zeros. An isolated disk with a real centre therefore holds exactly one real zero; an
//!    isolated disk clear of the real axis one non-real zero; two overlapping disks with
//!    real centres hold two real zeros when p changes sign twice across them (checked
//!    with compensated evaluation and its error bound).
//! 6. roots that are not certified, or whose disk is wider than [`CERT_RTOL`]·|z|, get
//!    Aberth sweeps with compensated evaluation of p and p' (as if in twice the working
//!    precision, so close real pairs down to ~1e-12 apart separate) and step 4-5 again, up
//!    to [`REFINE_ROUNDS`] rounds.
//!
//! Guarantee: a root with flag [`FLAG_OK`] is certified — its real/complex nature is
//! proved (so the number of real roots among the unflagged ones is exact) and it lies
//! within `CERT_RTOL · |z|` of a zero of the exact polynomial with the given double
//! coefficients. Otherwise the flag is [`FLAG_CLOSE_PAIR`] (in a cluster that double-double
//! evaluation could not resolve: a close pair, a multiple root, or a near-real complex
//! pair) or [`FLAG_NOT_CONVERGED`] (isolated, but the accuracy was not certified).
//!
//! Output order: ascending real part, then imaginary part.

use crate::batch::{self, rows_of, Done, Exec, Flat, Threads};
use crate::error::{Error, Result};
use crate::status::Status;
use nalgebra::Complex;

type C = Complex<f64>;

/// |z| without underflow or overflow of the squares (the scaled polynomial's values span
/// the whole exponent range).
#[inline(always)]
fn md(z: C) -> f64 {
    let d = z.re * z.re + z.im * z.im;
    if d > 1e-290 && d < 1e290 {
        d.sqrt()
    } else {
        z.re.hypot(z.im)
    }
}

/// a/b without intermediate over/underflow: `a b̄/|b|²` when |b|² is in range, else
/// Smith's algorithm.
#[inline(always)]
fn cdiv(a: C, b: C) -> C {
    let d = b.re * b.re + b.im * b.im;
    if d > 1e-290 && d < 1e290 {
        // a · (1/b): never forms a·b̄, which underflows when a and b are both tiny
        let inv = 1.0 / d;
        let (ir, ii) = (b.re * inv, -b.im * inv);
        C::new(a.re * ir - a.im * ii, a.re * ii + a.im * ir)
    } else {
        cdiv_smith(a, b)
    }
}

#[inline(never)]
fn cdiv_smith(a: C, b: C) -> C {
    if b.re.abs() >= b.im.abs() {
        if b.re == 0.0 {
            return C::new(a.re / b.re, a.im / b.re);
        }
        let r = b.im / b.re;
        let d = b.re + b.im * r;
        C::new((a.re + a.im * r) / d, (a.im - a.re * r) / d)
    } else {
        let r = b.re / b.im;
        let d = b.re * r + b.im;
        C::new((a.re * r + a.im) / d, (a.im * r - a.re) / d)
    }
}

#[inline(always)]
fn cinv(b: C) -> C {
    let d = b.re * b.re + b.im * b.im;
    if d > 1e-290 && d < 1e290 {
        let inv = 1.0 / d;
        C::new(b.re * inv, -b.im * inv)
    } else {
        cdiv_smith(C::new(1.0, 0.0), b)
    }
}

/// Largest supported degree (a multiple of four: the Aberth sums run over blocks of four).
pub const MAX_DEGREE: usize = 32;
/// Cap on Aberth sweeps.
pub const MAX_ITER: usize = 400;
/// Root computed normally.
pub const FLAG_OK: u8 = 0;
/// One root of a conjugate pair that double precision cannot tell from a pair of close
/// real roots (or a double real root).
pub const FLAG_CLOSE_PAIR: u8 = 1;
/// The root could not be certified to [`CERT_RTOL`] (isolated, but not accurate enough,
/// or the scaled polynomial was not exact).
pub const FLAG_NOT_CONVERGED: u8 = 2;
/// Relative accuracy certified for every root with [`FLAG_OK`].
pub const CERT_RTOL: f64 = 1e-12;
/// Rounds of compensated refinement for roots that are not certified at once.
pub const REFINE_ROUNDS: usize = 4;

const EPS: f64 = f64::EPSILON;

/// Roots of one polynomial.
#[derive(Debug, Clone, PartialEq)]
pub struct Roots {
    /// Roots (length = effective degree).
    pub z: Vec<C>,
    /// Per-root flags ([`FLAG_OK`], [`FLAG_CLOSE_PAIR`], [`FLAG_NOT_CONVERGED`]).
    pub flags: Vec<u8>,
}

// ---------------------------------------------------------------------------------------
// evaluation helpers (coefficients highest power first)
// ---------------------------------------------------------------------------------------

#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let z = s - a;
    (s, (a - (s - z)) + (b - z))
}

#[inline]
fn split(a: f64) -> (f64, f64) {
    let c = 134217729.0 * a;
    let hi = c - (c - a);
    (hi, a - hi)
}

#[inline]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    (p, al * bl - (((p - ah * bh) - al * bh) - ah * bl))
}

/// Compensated Horner (Graillat–Langlois–Louvet): `p(x)` as if in twice the precision.
/// Returns `(value, error bound)`.
fn comp_horner(c: &[f64], x: f64) -> (f64, f64) {
    let n = c.len().saturating_sub(1) as f64;
    let mut s = c[0];
    let mut err = 0.0;
    let mut abs = c[0].abs();
    let ax = x.abs();
    for &ci in &c[1..] {
        let (p, pe) = two_prod(s, x);
        let (s2, se) = two_sum(p, ci);
        s = s2;
        err = err * x + (pe + se);
        abs = abs * ax + ci.abs();
    }
    let v = s + err;
    let g = 2.0 * n * EPS / (1.0 - 2.0 * n * EPS);
    (v, EPS * v.abs() + 4.0 * g * g * abs)
}

/// `(p, p', p'')` at a real `x` by plain Horner.
fn horner3(c: &[f64], x: f64) -> (f64, f64, f64) {
    let (mut p, mut d1, mut d2) = (c[0], 0.0, 0.0);
    for &ci in &c[1..] {
        d2 = d2 * x + d1;
        d1 = d1 * x + p;
        p = p * x + ci;
    }
    (p, d1, 2.0 * d2)
}

/// `(p(z), p'(z), Σ|a_i||z|^i)` at a complex `z` by Horner.
#[inline]
fn horner_c(c: &[f64], z: C) -> (C, C, f64) {
    let mut p = C::new(c[0], 0.0);
    let mut d = C::new(0.0, 0.0);
    let az = md(z);
    let mut abs = c[0].abs();
    for &ci in &c[1..] {
        d = d * z + p;
        p = p * z + ci;
        abs = abs * az + ci.abs();
    }
    (p, d, abs)
}

/// Newton correction `p(z)/p'(z) = num/den` as a fraction (the Aberth step then takes one
/// complex division, `num/(den − num·s)`) and whether `|p(z)|` is within rounding noise,
/// from a Horner triple `(p, p', Σ|a_i||x|^i)` evaluated at `z` (`big` false) or, for
/// `|z| > 1`, on the reversed polynomial at `y = 1/z` (no overflow):
/// `p/p' = z r / (n r − y r')`.
#[inline(always)]
fn ratio_from(n: f64, z: C, y: C, big: bool, h: (C, C, f64)) -> Newton {
    let (p, d, abs) = h;
    let small = md(p) <= 4.0 * n * EPS * abs;
    if big {
        Newton { num: z * p, den: p * n - y * d, small }
    } else {
        Newton { num: p, den: d, small }
    }
}

/// A Newton correction `num/den` (see [`ratio_from`]).
#[derive(Clone, Copy)]
struct Newton {
    num: C,
    den: C,
    small: bool,
}

impl Newton {
    const ZERO: Newton = Newton { num: C::new(0.0, 0.0), den: C::new(1.0, 0.0), small: false };
    /// Whether `num/den` is a finite number (a zero `den` with a nonzero `num`, or
    /// non-finite parts, are not).
    #[inline(always)]
    fn finite(&self) -> bool {
        let ok = self.num.re.is_finite() && self.num.im.is_finite() && self.den.re.is_finite() && self.den.im.is_finite();
        ok && (self.den.re != 0.0 || self.den.im != 0.0 || (self.num.re == 0.0 && self.num.im == 0.0))
    }
}

/// [`horner_c`] at two points at once (the two SSE2 lanes on x86-64; bitwise the scalar
/// results), `ac` = `|c|`.
#[inline(always)]
fn horner_c2(c: &[f64], ac: &[f64], a: C, b: C) -> ((C, C, f64), (C, C, f64)) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        let m = c.len().min(ac.len());
        // SAFETY: SSE2 is part of the x86-64 baseline; indices are below m ≤ both lengths.
        unsafe {
            let x = _mm_set_pd(b.re, a.re);
            let y = _mm_set_pd(b.im, a.im);
            let az = _mm_set_pd(md(b), md(a));
            let mut pr = _mm_set1_pd(*c.get_unchecked(0));
            let mut pi = _mm_setzero_pd();
            let mut dr = _mm_setzero_pd();
            let mut di = _mm_setzero_pd();
            let mut ab = _mm_set1_pd(*ac.get_unchecked(0));
            for k in 1..m {
                // d = d z + p; p = p z + c_k; abs = abs |z| + |c_k|  (the scalar order)
                let ndr = _mm_add_pd(_mm_sub_pd(_mm_mul_pd(dr, x), _mm_mul_pd(di, y)), pr);
                let ndi = _mm_add_pd(_mm_add_pd(_mm_mul_pd(dr, y), _mm_mul_pd(di, x)), pi);
                let npr = _mm_add_pd(_mm_sub_pd(_mm_mul_pd(pr, x), _mm_mul_pd(pi, y)), _mm_set1_pd(*c.get_unchecked(k)));
                let npi = _mm_add_pd(_mm_mul_pd(pr, y), _mm_mul_pd(pi, x));
                ab = _mm_add_pd(_mm_mul_pd(ab, az), _mm_set1_pd(*ac.get_unchecked(k)));
                dr = ndr;
                di = ndi;
                pr = npr;
                pi = npi;
            }
            let mut o = [[0.0f64; 2]; 5];
            _mm_storeu_pd(o[0].as_mut_ptr(), pr);
            _mm_storeu_pd(o[1].as_mut_ptr(), pi);
            _mm_storeu_pd(o[2].as_mut_ptr(), dr);
            _mm_storeu_pd(o[3].as_mut_ptr(), di);
            _mm_storeu_pd(o[4].as_mut_ptr(), ab);
            let lane = |l: usize| (C::new(o[0][l], o[1][l]), C::new(o[2][l], o[3][l]), o[4][l]);
            (lane(0), lane(1))
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = ac;
        (horner_c(c, a), horner_c(c, b))
    }
}

/// [`horner_c`] at four points at once with AVX (bitwise the scalar results, lane by
/// lane), `ac` = `|c|`.
///
/// # Safety
/// The CPU must support AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline]
unsafe fn horner_c4_avx(c: &[f64], ac: &[f64], z: [C; 4]) -> [(C, C, f64); 4] {
    use std::arch::x86_64::*;
    let m = c.len().min(ac.len());
    let x = _mm256_set_pd(z[3].re, z[2].re, z[1].re, z[0].re);
    let y = _mm256_set_pd(z[3].im, z[2].im, z[1].im, z[0].im);
    let az = _mm256_set_pd(md(z[3]), md(z[2]), md(z[1]), md(z[0]));
    let mut pr = _mm256_set1_pd(c[0]);
    let mut pi = _mm256_setzero_pd();
    let mut dr = _mm256_setzero_pd();
    let mut di = _mm256_setzero_pd();
    let mut ab = _mm256_set1_pd(ac[0]);
    for k in 1..m {
        // d = d z + p; p = p z + c_k; abs = abs |z| + |c_k|  (the scalar order)
        let ndr = _mm256_add_pd(_mm256_sub_pd(_mm256_mul_pd(dr, x), _mm256_mul_pd(di, y)), pr);
        let ndi = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dr, y), _mm256_mul_pd(di, x)), pi);
        let npr = _mm256_add_pd(_mm256_sub_pd(_mm256_mul_pd(pr, x), _mm256_mul_pd(pi, y)), _mm256_set1_pd(*c.get_unchecked(k)));
        let npi = _mm256_add_pd(_mm256_mul_pd(pr, y), _mm256_mul_pd(pi, x));
        ab = _mm256_add_pd(_mm256_mul_pd(ab, az), _mm256_set1_pd(*ac.get_unchecked(k)));
        dr = ndr;
        di = ndi;
        pr = npr;
        pi = npi;
    }
    let mut o = [[0.0f64; 4]; 5];
    _mm256_storeu_pd(o[0].as_mut_ptr(), pr);
    _mm256_storeu_pd(o[1].as_mut_ptr(), pi);
    _mm256_storeu_pd(o[2].as_mut_ptr(), dr);
    _mm256_storeu_pd(o[3].as_mut_ptr(), di);
    _mm256_storeu_pd(o[4].as_mut_ptr(), ab);
    std::array::from_fn(|l| (C::new(o[0][l], o[1][l]), C::new(o[2][l], o[3][l]), o[4][l]))
}

/// [`horner_c`] at four points (AVX when `avx`, else two [`horner_c2`] passes: bitwise the
/// same results either way).
#[inline(always)]
fn horner_c4(c: &[f64], ac: &[f64], z: [C; 4], avx: bool) -> [(C, C, f64); 4] {
    #[cfg(target_arch = "x86_64")]
    if avx {
        // SAFETY: the caller detected AVX
        return unsafe { horner_c4_avx(c, ac, z) };
    }
    let _ = avx;
    let (a, b) = horner_c2(c, ac, z[0], z[1]);
    let (e, f) = horner_c2(c, ac, z[2], z[3]);
    [a, b, e, f]
}

/// Whether the CPU has AVX (detected once per polynomial; the results do not depend on it).
#[inline(always)]
fn has_avx() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Unit vectors of [`initial_points`]: `e^{iσ}` (σ = 0.7) and `e^{2πi/m}`, `m = 1..=MAX_DEGREE`,
/// as `C::from_polar(1.0, θ)` computes them.
struct Trig {
    sigma: C,
    step: [C; MAX_DEGREE + 1],
}

fn trig() -> &'static Trig {
    static T: std::sync::OnceLock<Trig> = std::sync::OnceLock::new();
    T.get_or_init(|| Trig {
        sigma: C::from_polar(1.0, 0.7),
        step: std::array::from_fn(|m| if m == 0 { C::new(1.0, 0.0) } else { C::from_polar(1.0, 2.0 * std::f64::consts::PI / m as f64) }),
    })
}

/// Bini's starting points from the upper convex hull of `(i, log|a_i|)`, `a_i` the
/// coefficient of `z^i`.
fn initial_points(c: &[f64], out: &mut [C]) {
    let n = (c.len() - 1).min(MAX_DEGREE);
    // low-first log moduli
    let mut lg = [f64::NEG_INFINITY; MAX_DEGREE + 1];
    for (i, v) in lg.iter_mut().enumerate().take(n + 1) {
        let a = c[n - i].abs();
        *v = if a > 0.0 { a.ln() } else { f64::NEG_INFINITY };
    }
    let mut hull = [0usize; MAX_DEGREE + 1];
    let mut nh = 0;
    for i in 0..=n {
        if !lg[i].is_finite() {
            continue;
        }
        while nh >= 2 {
            let a = hull[nh - 2];
            let b = hull[nh - 1];
            // remove b if it lies on or below the segment a -> i
            let cross = (b as f64 - a as f64) * (lg[i] - lg[a]) - (i as f64 - a as f64) * (lg[b] - lg[a]);
            if cross >= 0.0 {
                nh -= 1;
            } else {
                break;
            }
        }
        hull[nh] = i;
        nh += 1;
    }
    let sigma = 0.7;
    let mut idx = 0;
    for w in hull[..nh].windows(2) {
        let (k, l) = (w[0], w[1]);
        let m = l - k;
        let r = ((lg[k] - lg[l]) / m as f64).exp();
        // r e^{i(2π (j/m + k/n) + σ)}, j = 0..m: one sin_cos for the first point and one for
        // the rotation step (the points move by rounding only; Aberth does not care)
        // the unit vectors are computed once per process (the very from_polar values, so
        // the points are bitwise those of from_polar per call): e^{iσ} for the first
        // segment (k = 0: its angle is σ exactly) and the steps e^{2πi/m}
        let t = trig();
        let p0 = if k == 0 { t.sigma } else { C::from_polar(1.0, 2.0 * std::f64::consts::PI * (k as f64 / n as f64) + sigma) };
        let mut p = C::new(r * p0.re, r * p0.im);
        let step = t.step[m.min(MAX_DEGREE)];
        for _ in 0..m {
            if idx < out.len() {
                out[idx] = p;
                idx += 1;
            }
            p *= step;
        }
    }
    while idx < out.len() {
        out[idx] = C::from_polar(1.0, idx as f64);
        idx += 1;
    }
}

/// Polish a real root by Newton with compensated residuals (on the reversed polynomial
/// for |x| > 1). Returns the polished root.
pub(crate) fn polish_real(c: &[f64], rev: &[f64], x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let (poly, inv) = if x.abs() > 1.0 { (rev, true) } else { (c, false) };
    let mut t = if inv { 1.0 / x } else { x };
    let (mut v, mut bound) = comp_horner(poly, t);
    for _ in 0..6 {
        if v.abs() <= bound {
            break; // at the rounding level of the compensated evaluation
        }
        let (_, d, _) = horner3(poly, t);
        if d == 0.0 || !d.is_finite() {
            break;
        }
        let dt = v / d;
        let tn = t - dt;
        let (vn, bn) = comp_horner(poly, tn);
        if !(vn.abs() <= v.abs()) {
            break;
        }
        v = vn;
        bound = bn;
        t = tn;
        if dt.abs() <= EPS * t.abs() {
            break;
        }
    }
    if inv { 1.0 / t } else { t }
}

/// Decide a cluster of two roots near the real axis with centre `x0` and half-size
/// `half` at the critical point `x*` of `p` (Newton on `p'`): `p(x*)·p''(x*) < 0` ⇒ two
/// real roots `x* ± √(−2p/p'')`; `> 0` ⇒ the complex pair `x* ± i√(2p/p'')`; `|p(x*)|`
/// below the compensated error bound ⇒ undecidable in double precision: the best guess
/// with [`FLAG_CLOSE_PAIR`].
fn resolve_cluster(c: &[f64], x0: f64, half: f64) -> (C, C, u8) {
    let mut xs = x0;
    for _ in 0..8 {
        let (_, d1, d2) = horner3(c, xs);
        if d2 == 0.0 || !d2.is_finite() {
            break;
        }
        let step = d1 / d2;
        if !step.is_finite() || (xs - step - x0).abs() > 4.0 * half {
            break;
        }
        xs -= step;
        if step.abs() <= EPS * xs.abs() {
            break;
        }
    }
    let (p, bound) = comp_horner(c, xs);
    let (_, _, d2) = horner3(c, xs);
    if !(d2.abs() > 0.0) || !p.is_finite() {
        return (C::new(x0, half), C::new(x0, -half), FLAG_CLOSE_PAIR);
    }
    let flag = if p.abs() <= bound { FLAG_CLOSE_PAIR } else { FLAG_OK };
    let r = -2.0 * p / d2;
    if r >= 0.0 {
        let s = r.sqrt();
        (C::new(xs - s, 0.0), C::new(xs + s, 0.0), flag)
    } else {
        let s = (-r).sqrt();
        (C::new(xs, s), C::new(xs, -s), flag)
    }
}

/// `x · 2^e`, exact whenever the result is a normal number.
#[inline]
fn mul_pow2(x: f64, e: i32) -> f64 {
    if (-1000..=1000).contains(&e) {
        // the loop's single step (bitwise the same), without the loop tests
        return x * f64::from_bits(((e + 1023) as u64) << 52);
    }
    let mut x = x;
    let mut e = e;
    while e != 0 && x != 0.0 && x.is_finite() {
        let step = e.clamp(-1000, 1000);
        x *= f64::from_bits(((step + 1023) as u64) << 52);
        e -= step;
    }
    x
}

/// Exact power-of-two scaling (see the module doc): returns the coefficients of
/// `2^−e0 p(2^e_ρ w)`, `e_ρ`, and whether the scaling was exact (no coefficient fell into
/// the subnormal range); the first `c.len()` entries of the array are the coefficients.
fn scale_coeffs(c: &[f64]) -> ([f64; MAX_DEGREE + 1], i32, bool) {
    let l0 = c[0].abs().log2();
    // Fujiwara exponent, and the exponents that keep every scaled coefficient
    // 2^(L_k − k e) (L_k = log2|a_k/a_0|) inside the normal range
    let mut lr = f64::NEG_INFINITY;
    let (mut e_lo, mut e_hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for (k, &ck) in c.iter().enumerate().skip(1) {
        if ck != 0.0 {
            let lk = ck.abs().log2() - l0;
            let kf = k as f64;
            lr = lr.max(lk / kf);
            e_lo = e_lo.max((lk - 1015.0) / kf);
            e_hi = e_hi.min((lk + 1015.0) / kf);
        }
    }
    // one ceil / floor after the loop: both are monotone, so max_k ⌈x_k⌉ = ⌈max_k x_k⌉ and
    // min_k ⌊y_k⌋ = ⌊min_k y_k⌋ (bitwise the per-term rounding; ±∞ stay ±∞)
    let (e_lo, e_hi) = (e_lo.ceil(), e_hi.floor());
    let mut e = if lr.is_finite() { lr.round() } else { 0.0 };
    if e_lo <= e_hi {
        // badly spread roots: stay as close to the Fujiwara radius as exactness allows
        e = e.clamp(e_lo, e_hi);
    }
    let e_rho = e.clamp(-1100.0, 1100.0) as i32;
    let e0 = l0.round() as i32;
    let mut out = [0.0f64; MAX_DEGREE + 1];
    let mut exact = true;
    for (k, (&ck, o)) in c.iter().zip(out.iter_mut()).enumerate() {
        let v = mul_pow2(mul_pow2(ck, -e0), -e_rho * k as i32);
        if ck != 0.0 && !(v.abs() >= f64::MIN_POSITIVE && v.is_finite()) {
            exact = false;
        }
        *o = v;
    }
    (out, e_rho, exact)
}

#[inline]
fn two_prod_c(a: C, b: C) -> (C, C) {
    let (h1, e1) = two_prod(a.re, b.re);
    let (h2, e2) = two_prod(a.im, b.im);
    let (h3, e3) = two_prod(a.re, b.im);
    let (h4, e4) = two_prod(a.im, b.re);
    let (s1, f1) = two_sum(h1, -h2);
    let (s2, f2) = two_sum(h3, h4);
    (C::new(s1, s2), C::new((e1 - e2) + f1, (e3 + e4) + f2))
}

#[inline]
fn two_sum_c(a: C, b: C) -> (C, C) {
    let (r, er) = two_sum(a.re, b.re);
    let (i, ei) = two_sum(a.im, b.im);
    (C::new(r, i), C::new(er, ei))
}

/// Compensated Horner at a complex `z` for `p` and `p'` (as if in twice the working
/// precision): `(p, p', bound on the error of p)`.
fn comp_horner_c(c: &[f64], z: C) -> (C, C, f64) {
    let n = (c.len() - 1) as f64;
    let zero = C::new(0.0, 0.0);
    let mut s = C::new(c[0], 0.0);
    let mut es = zero;
    let mut d = zero;
    let mut ed = zero;
    let az = md(z);
    let mut abs = c[0].abs();
    for &ci in &c[1..] {
        let (pd, epd) = two_prod_c(d, z);
        let (dn, esd) = two_sum_c(pd, s);
        ed = ed * z + (epd + esd) + es;
        d = dn;
        let (ps, eps) = two_prod_c(s, z);
        let (sr, esr) = two_sum(ps.re, ci);
        es = es * z + eps + C::new(esr, 0.0);
        s = C::new(sr, ps.im);
        abs = abs * az + ci.abs();
    }
    let p = s + es;
    let dp = d + ed;
    (p, dp, 2.0 * EPS * md(p) + 128.0 * n * n * EPS * EPS * abs * (1.0 + 4.0 * n * EPS))
}

/// Plain Horner at a complex z with a running error bound (Higham-style): `(p, bound)`,
/// |computed − exact| ≤ bound.
#[inline]
fn horner_c_bound(c: &[f64], z: C) -> (C, f64) {
    let az = md(z);
    let mut s = C::new(c[0], 0.0);
    let mut mu = 0.0f64;
    // |s| of this step is the next step's; bounded above by |Re s| + |Im s| (no square
    // root per coefficient). Rigour: the Higham bound |computed − exact| ≤ 1.01 ε μ holds
    // with μ built from the true moduli |s_k|; μ is a sum of nonnegative terms increasing
    // in every |s_k| (and in |z|), so replacing each |s_k| by an upper bound only enlarges
    // μ: still an upper bound. |x + iy| ≤ |x| + |y|, and fl(|x| + |y|) ≥ max(|x|, |y|)
    // falls short of |s| by at most a relative ε²/8 (only when the smaller part is below
    // half an ulp of the larger), far inside the 1.01 factor, which covered the rounding
    // of the square root in md before.
    let mut ms = s.re.abs() + s.im.abs();
    for &ci in &c[1..] {
        let t = ms * az;
        s = s * z + ci;
        ms = s.re.abs() + s.im.abs();
        mu = mu * az + 2.83 * t + ms;
    }
    (s, 1.01 * EPS * mu)
}

/// [`horner_c_bound`] and `p'(z)` in one pass (the same operations for `p` and its bound):
/// `(p, bound, p')`.
#[inline]
fn horner_c_bound_d(c: &[f64], z: C) -> (C, f64, C) {
    let az = md(z);
    let mut s = C::new(c[0], 0.0);
    let mut d = C::new(0.0, 0.0);
    let mut mu = 0.0f64;
    // |Re s| + |Im s| ≥ |s|: see horner_c_bound
    let mut ms = s.re.abs() + s.im.abs();
    for &ci in &c[1..] {
        let t = ms * az;
        d = d * z + s;
        s = s * z + ci;
        ms = s.re.abs() + s.im.abs();
        mu = mu * az + 2.83 * t + ms;
    }
    (s, 1.01 * EPS * mu, d)
}

/// Plain Horner at a real x with a running error bound: `(p, bound)`.
#[inline]
fn horner_r_bound(c: &[f64], x: f64) -> (f64, f64) {
    let ax = x.abs();
    let mut s = c[0];
    let mut mu = 0.0f64;
    for &ci in &c[1..] {
        let t = s.abs() * ax;
        s = s * x + ci;
        mu = mu * ax + t + s.abs();
    }
    (s, 1.01 * EPS * mu)
}

/// The roots of [`certify`] in SoA form (zero-padded to [`MAX_DEGREE`]) for the AVX lane
/// products of [`inclusion_radius`], and whether the CPU has AVX.
struct Soa {
    re: [f64; MAX_DEGREE],
    im: [f64; MAX_DEGREE],
    avx: bool,
}

impl Soa {
    fn new(z: &[C]) -> Soa {
        let mut s = Soa { re: [0.0; MAX_DEGREE], im: [0.0; MAX_DEGREE], avx: has_avx() };
        for (k, w) in z.iter().enumerate().take(MAX_DEGREE) {
            s.re[k] = w.re;
            s.im[k] = w.im;
        }
        s
    }
}

/// The lane products of [`inclusion_radius`]'s fast path with AVX: lane `l` multiplies the
/// `|f_j|²` of the `j ≡ l (mod 4)`, `j ≠ i`, `j < n`, in increasing `j` (bitwise the
/// scalar loop: a masked lane multiplies by 1), `f_j = z_i − z_j` or (`big`)
/// `1 − z_j · izi`; and whether every such `|f_j|²` is in `[1e-8, 1e8]`.
///
/// # Safety
/// The CPU must support AVX; `n ≤ MAX_DEGREE`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn factor_lanes_avx(soa: &Soa, n: usize, i: usize, zi: C, izi: C, big: bool) -> ([f64; 4], bool) {
    use std::arch::x86_64::*;
    let one = _mm256_set1_pd(1.0);
    let zero = _mm256_setzero_pd();
    let lo = _mm256_set1_pd(1e-8);
    let hi = _mm256_set1_pd(1e8);
    let vn = _mm256_set1_pd(n as f64);
    let vi = _mm256_set1_pd(i as f64);
    let four = _mm256_set1_pd(4.0);
    let (zr, zim) = (_mm256_set1_pd(zi.re), _mm256_set1_pd(zi.im));
    let (ir, ii) = (_mm256_set1_pd(izi.re), _mm256_set1_pd(izi.im));
    let mut idx = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
    let mut acc = one;
    let mut bad = zero;
    let mut j = 0;
    while j < n {
        let valid = _mm256_and_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(idx, vn), _mm256_cmp_pd::<_CMP_NEQ_OQ>(idx, vi));
        let xr = _mm256_loadu_pd(soa.re.as_ptr().add(j));
        let xi = _mm256_loadu_pd(soa.im.as_ptr().add(j));
        let (dr, di) = if big {
            // q = z_j · izi (num-complex's operation order), f = (1 − Re q, 0 − Im q)
            let qr = _mm256_sub_pd(_mm256_mul_pd(xr, ir), _mm256_mul_pd(xi, ii));
            let qi = _mm256_add_pd(_mm256_mul_pd(xr, ii), _mm256_mul_pd(xi, ir));
            (_mm256_sub_pd(one, qr), _mm256_sub_pd(zero, qi))
        } else {
            (_mm256_sub_pd(zr, xr), _mm256_sub_pd(zim, xi))
        };
        let q = _mm256_add_pd(_mm256_mul_pd(dr, dr), _mm256_mul_pd(di, di));
        let inr = _mm256_and_pd(_mm256_cmp_pd::<_CMP_GE_OQ>(q, lo), _mm256_cmp_pd::<_CMP_LE_OQ>(q, hi));
        bad = _mm256_or_pd(bad, _mm256_andnot_pd(inr, valid));
        acc = _mm256_mul_pd(acc, _mm256_blendv_pd(one, q, valid));
        idx = _mm256_add_pd(idx, four);
        j += 4;
    }
    let mut o = [0.0f64; 4];
    _mm256_storeu_pd(o.as_mut_ptr(), acc);
    (o, _mm256_movemask_pd(bad) == 0)
}

/// Inclusion radius of root `i`: `n (|p(z_i)| + bound)/|a_0 ∏_{j≠i}(z_i − z_j)|`, with p
/// evaluated plainly or (`comp`) by compensated Horner; the product is kept in range by
/// exponent tracking. Slightly inflated for the rounding of the radius itself.
fn inclusion_radius(c: &[f64], rev: &[f64], z: &[C], soa: &Soa, i: usize, comp: bool) -> f64 {
    let n = z.len();
    let zi = z[i];
    let big = md(zi) > 1.0;
    // |p(z_i)| (+ its bound); for |z_i| > 1 through the reversed polynomial r(y) = yⁿ p(1/y):
    // |p(z)| = |z|ⁿ |r(y)|, y = fl(1/z) evaluated with the extra term 2ε|y||r'(y)| for the
    // rounding of y, and the |z|ⁿ folded into the product below
    let (pv, bnd) = if !big {
        match (zi.im == 0.0, comp) {
            (true, false) => {
                let (v, b) = horner_r_bound(c, zi.re);
                (v.abs(), b)
            }
            (true, true) => {
                let (v, b) = comp_horner(c, zi.re);
                (v.abs(), b)
            }
            (false, false) => {
                let (p, b) = horner_c_bound(c, zi);
                (md(p), b)
            }
            (false, true) => {
                let (p, _, b) = comp_horner_c(c, zi);
                (md(p), b)
            }
        }
    } else {
        let y = cinv(zi);
        let (r, b, dr) = if comp {
            let (r, _, b) = comp_horner_c(rev, y);
            (md(r), b, horner_c(rev, y).1)
        } else {
            // p and p' of the plain Horner in one pass (p' as horner_c computes it)
            let (r, b, dr) = horner_c_bound_d(rev, y);
            (md(r), b, dr)
        };
        (r, b + 4.0 * EPS * md(y) * md(dr))
    };
    let num = pv + bnd;
    if num == 0.0 {
        return 0.0;
    }
    // ∏|z_i − z_j|² (or ∏|1 − z_j/z_i|² for |z_i| > 1) with exponent tracking
    let mut prod = 1.0f64;
    let mut ex = 0i32;
    // z_j / z_i as z_j · (1/z_i): the very operations of `cdiv` when |z_i|² is in range
    let dzi = zi.re * zi.re + zi.im * zi.im;
    let inv_ok = dzi > 1e-290 && dzi < 1e290;
    let izi = if inv_ok { cinv(zi) } else { C::new(0.0, 0.0) };
    // z_i − z_j, or 1 − z_j/z_i for |z_i| > 1
    #[inline(always)]
    fn factor(zi: C, zj: C, izi: C, big: bool, inv_ok: bool) -> C {
        if big {
            let q = if inv_ok { zj * izi } else { cdiv(zj, zi) };
            C::new(1.0, 0.0) - q
        } else {
            zi - zj
        }
    }
    // fast path: every factor in [1e-8, 1e8] (n ≤ 32: four lane products of at most 8
    // factors each stay in [1e-64, 1e64], their product in the normal range) without
    // range tests per factor; the tracked loop below otherwise
    let mut lanes = [1.0f64; 4];
    let mut in_range = n <= MAX_DEGREE;
    #[cfg(target_arch = "x86_64")]
    let lanes_done = if soa.avx && in_range && (inv_ok || !big) {
        // SAFETY: AVX detected; n ≤ MAX_DEGREE (a multiple of four) checked just above
        let (l, ok) = unsafe { factor_lanes_avx(soa, n, i, zi, izi, big) };
        lanes = l;
        in_range = ok;
        true
    } else {
        false
    };
    #[cfg(not(target_arch = "x86_64"))]
    let lanes_done = false;
    for j in 0..if lanes_done { 0 } else { n } {
        if j != i {
            let d = factor(zi, z[j], izi, big, inv_ok);
            let q = d.re * d.re + d.im * d.im;
            in_range &= (1e-8..=1e8).contains(&q);
            lanes[j & 3] *= q;
        }
    }
    if in_range {
        prod = (lanes[0] * lanes[1]) * (lanes[2] * lanes[3]);
    }
    let tracked = if in_range { 0 } else { n };
    for j in 0..tracked {
        if j != i {
            let d = factor(zi, z[j], izi, big, inv_ok);
            let mut q = d.re * d.re + d.im * d.im;
            if !(q > 1e-250 && q < 1e250) {
                let m = d.re.abs().max(d.im.abs());
                if m == 0.0 || !m.is_finite() {
                    return f64::INFINITY;
                }
                let e = m.log2().round() as i32;
                let (a, b) = (mul_pow2(d.re, -e), mul_pow2(d.im, -e));
                q = a * a + b * b;
                ex += 2 * e;
            }
            prod *= q;
            if !(prod > 1e-100 && prod < 1e100) {
                let e = prod.log2().round() as i32;
                prod = mul_pow2(prod, -e);
                ex += e;
            }
        }
    }
    let (half, odd) = (ex.div_euclid(2), ex.rem_euclid(2));
    let pr = (mul_pow2(prod, odd)).sqrt() * c[0].abs();
    let mut r = mul_pow2(n as f64 * num / pr, -half) * (1.0 + 1e-9);
    if big {
        // |z|ⁿ/∏|z_i − z_j| = |z_i| / ∏|1 − z_j/z_i|
        r *= md(zi);
    }
    if r.is_nan() {
        f64::INFINITY
    } else {
        r
    }
}

/// Certify the classified roots `z` (see the module doc); returns per-root flags (the
/// first `z.len()` entries).
fn certify(c: &[f64], rev: &[f64], z: &[C]) -> [u8; MAX_DEGREE] {
    let n = z.len().min(MAX_DEGREE);
    let mut r = [f64::INFINITY; MAX_DEGREE];
    let soa = Soa::new(&z[..n]);
    for i in 0..n {
        if z[i].im != 0.0 {
            // conjugate partner met before (classification makes pairs exact conjugates),
            // whichever of the two comes first: the same radius
            if let Some(j) = (0..i).find(|&j| z[j] == z[i].conj()) {
                r[i] = r[j];
                continue;
            }
        }
        // plain evaluation with a running bound first, compensated where that is not enough
        let mut ri = inclusion_radius(c, rev, &z[..n], &soa, i, false);
        if !(ri <= CERT_RTOL * md(z[i])) {
            ri = ri.min(inclusion_radius(c, rev, &z[..n], &soa, i, true));
        }
        r[i] = ri;
    }
    // connected components of overlapping disks (union-find)
    let mut comp = [0usize; MAX_DEGREE];
    for (i, v) in comp.iter_mut().enumerate().take(n) {
        *v = i;
    }
    fn find(comp: &mut [usize], mut i: usize) -> usize {
        while comp[i] != i {
            comp[i] = comp[comp[i]];
            i = comp[i];
        }
        i
    }
    let mut any_overlap = false;
    for i in 0..n {
        for j in (i + 1)..n {
            // |Δre| or |Δim| beyond r_i + r_j already decides (md(d) ≥ max(|Δre|, |Δim|)
            // in floating point too): no square root for the clearly disjoint pairs
            let d = z[i] - z[j];
            let rr = r[i] + r[j];
            if d.re.abs() > rr || d.im.abs() > rr {
                continue;
            }
            if !(md(d) > rr) {
                let (a, b) = (find(&mut comp, i), find(&mut comp, j));
                comp[a] = b;
                any_overlap = true;
            }
        }
    }
    let mut root = [0usize; MAX_DEGREE];
    let mut size = [0usize; MAX_DEGREE];
    for i in 0..n {
        root[i] = if any_overlap { find(&mut comp, i) } else { i };
        size[root[i]] += 1;
    }
    let mut flags = [FLAG_CLOSE_PAIR; MAX_DEGREE];
    for i in 0..n {
        let accurate = |k: usize| r[k] <= CERT_RTOL * md(z[k]);
        let sz = size[root[i]];
        if sz == 1 {
            let ok_kind = z[i].im == 0.0 || z[i].im.abs() > r[i];
            flags[i] = if !ok_kind {
                FLAG_CLOSE_PAIR
            } else if accurate(i) {
                FLAG_OK
            } else {
                FLAG_NOT_CONVERGED
            };
        } else if sz == 2 {
            let Some(o) = (0..n).find(|&j| j != i && root[j] == root[i]) else { continue };
            if !(z[i].im == 0.0 && z[o].im == 0.0) {
                continue;
            }
            // two real centres x1 < x2 in one component: two real zeros iff p changes sign
            // at l < x1 < m < x2 < r inside the component, l ≥ x1 − r1, r ≤ x2 + r2
            let (i1, i2) = if z[i].re <= z[o].re { (i, o) } else { (o, i) };
            let (x1, x2) = (z[i1].re, z[i2].re);
            let gap = x2 - x1;
            let l = x1 - (0.5 * gap).min(r[i1]);
            let rr = x2 + (0.5 * gap).min(r[i2]);
            let m = 0.5 * (x1 + x2);
            let sgn = |x: f64| {
                if x.abs() <= 1.0 {
                    let (v, b) = comp_horner(c, x);
                    return if v.abs() > b { v.signum() } else { 0.0 };
                }
                // p(x) = xⁿ r(1/x); 1/x is rounded, so the sign is that of p at a point
                // within 2 ulp of x: accepted only if that cannot leave the intervals
                let (v, b) = comp_horner(rev, 1.0 / x);
                let xs = if (c.len() - 1) % 2 == 1 { x.signum() } else { 1.0 };
                if v.abs() > b {
                    v.signum() * xs
                } else {
                    0.0
                }
            };
            let (sl, sm, sr) = (sgn(l), sgn(m), sgn(rr));
            let room = 8.0 * EPS * x1.abs().max(x2.abs());
            let two_real = gap > 0.0
                && x1 - l > room
                && m - x1 > room
                && x2 - m > room
                && rr - x2 > room
                && sl != 0.0
                && sm != 0.0
                && sr != 0.0
                && sl != sm
                && sm != sr;
            // each zero lies in (l, m) or (m, rr): the error bound is that half-width
            let half = (m - l).max(rr - m);
            flags[i] = if !two_real {
                FLAG_CLOSE_PAIR
            } else if half <= CERT_RTOL * md(z[i]) {
                FLAG_OK
            } else {
                FLAG_NOT_CONVERGED
            };
        }
    }
    flags
}

/// Aberth sweeps with compensated evaluation on the roots marked `active` (the others
/// stay as they are but enter the Aberth sums).
fn refine(c: &[f64], z: &mut [C], active: &[bool], sweeps: usize) {
    let n = z.len();
    let one = C::new(1.0, 0.0);
    for _ in 0..sweeps {
        let mut moved = false;
        for i in 0..n {
            if !active[i] || md(z[i]) > 256.0 {
                continue; // direct evaluation only (|z| ≤ 2 after Fujiwara scaling)
            }
            let (p, dp, bnd) = comp_horner_c(c, z[i]);
            if md(p) <= bnd {
                continue;
            }
            let ratio = cdiv(p, dp);
            if !(ratio.re.is_finite() && ratio.im.is_finite()) {
                continue;
            }
            let mut s = C::new(0.0, 0.0);
            for j in 0..n {
                if j != i {
                    s += cinv(z[i] - z[j]);
                }
            }
            let w = cdiv(ratio, one - ratio * s);
            if w.re.is_finite() && w.im.is_finite() {
                z[i] -= w;
                moved |= md(w) > 2.0 * EPS * md(z[i]);
            }
        }
        if !moved {
            break;
        }
    }
}

/// Roots and flags of a scaled polynomial (degree ≥ 2): Aberth, classification,
/// certification, and compensated refinement of what is not certified.
/// The first `c.len() − 1` entries of the arrays are the roots and their flags.
fn solve_scaled(c: &[f64], rev: &[f64]) -> ([C; MAX_DEGREE], [u8; MAX_DEGREE]) {
    let n = (c.len() - 1).min(MAX_DEGREE);
    let mut zr = aberth_raw(c, rev);
    let mut z = classify(c, rev, &zr[..n]);
    let mut flags = certify(c, rev, &z[..n]);
    for _ in 0..REFINE_ROUNDS {
        if flags[..n].iter().all(|&f| f == FLAG_OK) {
            break;
        }
        let mut active = [false; MAX_DEGREE];
        for (a, &f) in active.iter_mut().zip(&flags[..n]) {
            *a = f != FLAG_OK;
        }
        refine(c, &mut zr[..n], &active[..n], 8);
        z = classify(c, rev, &zr[..n]);
        flags = certify(c, rev, &z[..n]);
    }
    (z, flags)
}

/// All roots of one real polynomial (highest power first). Errors: non-finite
/// coefficients, degree > [`MAX_DEGREE`].
pub fn roots(coeffs: &[f64]) -> Result<Roots> {
    let (z, flags, len) = roots_stack(coeffs)?;
    Ok(Roots { z: z[..len].to_vec(), flags: flags[..len].to_vec() })
}

/// [`roots`] into stack arrays: `(roots, flags, count)`, the first `count` entries (no
/// allocation: the batched driver's per-row path).
pub(crate) fn roots_stack(coeffs: &[f64]) -> Result<([C; MAX_DEGREE], [u8; MAX_DEGREE], usize)> {
    crate::error::check_finite("coeffs", coeffs)?;
    let first = match coeffs.iter().position(|&v| v != 0.0) {
        Some(f) => f,
        None => return Ok(([C::new(0.0, 0.0); MAX_DEGREE], [FLAG_OK; MAX_DEGREE], 0)),
    };
    let mut c = &coeffs[first..];
    let mut zeros = 0;
    while c.len() > 1 && c[c.len() - 1] == 0.0 {
        c = &c[..c.len() - 1];
        zeros += 1;
    }
    let n = c.len() - 1;
    if n + zeros > MAX_DEGREE {
        return Err(Error::Invalid(format!("roots: degree {} exceeds the maximum {}", n + zeros, MAX_DEGREE)));
    }
    // roots and flags on the stack (n + zeros ≤ MAX_DEGREE checked above), sorted there,
    // then one copy into the result vectors
    let mut z = [C::new(0.0, 0.0); MAX_DEGREE];
    let mut flags = [FLAG_OK; MAX_DEGREE];
    let total = (n + zeros).min(MAX_DEGREE);
    if n == 1 {
        z[0] = C::new(-c[1] / c[0], 0.0);
    } else if n >= 2 {
        let (cn, e_rho, exact) = scale_coeffs(c);
        let cn = &cn[..c.len()];
        // reversed coefficients on the stack (n ≤ MAX_DEGREE checked above)
        let mut rev = [0.0f64; MAX_DEGREE + 1];
        for (r, &v) in rev.iter_mut().zip(cn.iter().rev()) {
            *r = v;
        }
        let (zz, ff) = solve_scaled(cn, &rev[..cn.len()]);
        for (((w, &f), zo), fo) in zz.iter().zip(&ff).zip(z.iter_mut()).zip(flags.iter_mut()).take(n) {
            let back = C::new(mul_pow2(w.re, e_rho), mul_pow2(w.im, e_rho));
            let ok = back.re.is_finite() && back.im.is_finite() && exact;
            *zo = back;
            *fo = if ok { f } else { f.max(FLAG_NOT_CONVERGED) };
        }
    }
    // the trailing zeros' exact zero roots (flag OK) are the arrays' initial entries
    // sort: ascending real part, then imaginary part (stable insertion sort in place: the
    // order of the small-slice stable sort, without the index vector and two copies)
    // (re, then im, an unordered NaN part counting as equal: partial_cmp's order)
    let greater = |a: C, b: C| {
        if a.re > b.re {
            true
        } else if a.re < b.re {
            false
        } else {
            a.im > b.im
        }
    };
    {
        let (z, flags) = (&mut z[..total], &mut flags[..total]);
        for k in 1..z.len() {
            let (zk, fk) = (z[k], flags[k]);
            let mut m = k;
            while m > 0 && greater(z[m - 1], zk) {
                z[m] = z[m - 1];
                flags[m] = flags[m - 1];
                m -= 1;
            }
            z[m] = zk;
            flags[m] = fk;
        }
    }
    Ok((z, flags, total))
}

/// Aberth-sum accumulators, four lanes (lane `l` takes the `j ≡ l (mod 4)`):
/// `[Σ re, Σ im, min |z − x|², max |z − x|²]`.
type Acc4 = [[f64; 4]; 4];

/// The Aberth terms of the blocks of four roots `4k .. 4k + 3` (`4k < n`) into the four
/// lanes, AVX: a lane with `j = i` or `j ≥ n` adds `d·0 = 0` (its reciprocal masked to 0)
/// and leaves min/max alone; returned reduced as [`reduce`] does (bitwise).
///
/// # Safety
/// The CPU must support AVX; `re`, `im` hold at least `4⌈n/4⌉` finite entries.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline]
unsafe fn aberth_lanes_avx(re: &[f64], im: &[f64], i: usize, n: usize) -> (C, f64, f64) {
    use std::arch::x86_64::*;
    let vzr = _mm256_set1_pd(*re.get_unchecked(i));
    let vzi = _mm256_set1_pd(*im.get_unchecked(i));
    let one = _mm256_set1_pd(1.0);
    let inf = _mm256_set1_pd(f64::INFINITY);
    let vn = _mm256_set1_pd(n as f64);
    let vi = _mm256_set1_pd(i as f64);
    let four = _mm256_set1_pd(4.0);
    let mut idx = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
    let mut sr = _mm256_setzero_pd();
    let mut si = _mm256_setzero_pd();
    let mut mn = inf;
    let mut mx = _mm256_setzero_pd();
    let mut j = 0;
    while j < n {
        let valid = _mm256_and_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(idx, vn), _mm256_cmp_pd::<_CMP_NEQ_OQ>(idx, vi));
        let dr = _mm256_sub_pd(vzr, _mm256_loadu_pd(re.as_ptr().add(j)));
        let di = _mm256_sub_pd(vzi, _mm256_loadu_pd(im.as_ptr().add(j)));
        let d = _mm256_add_pd(_mm256_mul_pd(dr, dr), _mm256_mul_pd(di, di));
        let inv = _mm256_and_pd(_mm256_div_pd(one, d), valid);
        sr = _mm256_add_pd(sr, _mm256_mul_pd(dr, inv));
        si = _mm256_sub_pd(si, _mm256_mul_pd(di, inv));
        // (d < m ? d : m) lane-wise: minpd(d, m) returns m when either is NaN
        mn = _mm256_min_pd(_mm256_blendv_pd(inf, d, valid), mn);
        mx = _mm256_max_pd(_mm256_and_pd(d, valid), mx);
        idx = _mm256_add_pd(idx, four);
        j += 4;
    }
    // the reduction of `reduce` in registers, the same operations in the same order:
    // (l0 + l1) + (l2 + l3) for the sums, lmin(lmin(l0, l1), lmin(l2, l3)) with minpd's
    // (a < b ? a : b), likewise max
    let h = _mm256_hadd_pd(sr, si); // [sr0 + sr1, si0 + si1, sr2 + sr3, si2 + si3]
    let s2 = _mm_add_pd(_mm256_castpd256_pd128(h), _mm256_extractf128_pd::<1>(h));
    let m = _mm256_min_pd(mn, _mm256_permute_pd::<0b0101>(mn)); // [min(l0,l1), ·, min(l2,l3), ·]
    let x = _mm256_max_pd(mx, _mm256_permute_pd::<0b0101>(mx));
    let m1 = _mm_min_sd(_mm256_castpd256_pd128(m), _mm256_extractf128_pd::<1>(m));
    let x1 = _mm_max_sd(_mm256_castpd256_pd128(x), _mm256_extractf128_pd::<1>(x));
    let mut o = [0.0f64; 2];
    _mm_storeu_pd(o.as_mut_ptr(), s2);
    (C::new(o[0], o[1]), _mm_cvtsd_f64(m1), _mm_cvtsd_f64(x1))
}

/// The lane reduction of the Aberth sums: `(Σ, min, max)`.
#[inline(always)]
fn reduce(acc: &Acc4) -> (C, f64, f64) {
    let s = C::new((acc[0][0] + acc[0][1]) + (acc[0][2] + acc[0][3]), (acc[1][0] + acc[1][1]) + (acc[1][2] + acc[1][3]));
    let lmin = |a: f64, b: f64| if a < b { a } else { b };
    let lmax = |a: f64, b: f64| if a > b { a } else { b };
    (s, lmin(lmin(acc[2][0], acc[2][1]), lmin(acc[2][2], acc[2][3])), lmax(lmax(acc[3][0], acc[3][1]), lmax(acc[3][2], acc[3][3])))
}

/// [`aberth_lanes_avx`] in portable code, lane by lane bitwise the same operations.
#[inline(always)]
fn aberth_lanes_scalar(re: &[f64], im: &[f64], i: usize, n: usize) -> Acc4 {
    let (zr, zi) = (re[i], im[i]);
    let mut acc: Acc4 = [[0.0; 4], [0.0; 4], [f64::INFINITY; 4], [0.0; 4]];
    let mut j0 = 0;
    while j0 < n {
        for l in 0..4 {
            let j = j0 + l;
            let valid = j < n && j != i;
            let (xr, xi) = if j < re.len().min(im.len()) { (re[j], im[j]) } else { (0.0, 0.0) };
            let dr = zr - xr;
            let di = zi - xi;
            let d = dr * dr + di * di;
            let inv = if valid { 1.0 / d } else { 0.0 };
            acc[0][l] += dr * inv;
            acc[1][l] -= di * inv;
            let dm = if valid { d } else { f64::INFINITY };
            acc[2][l] = if dm < acc[2][l] { dm } else { acc[2][l] };
            let dx = if valid { d } else { 0.0 };
            acc[3][l] = if dx > acc[3][l] { dx } else { acc[3][l] };
        }
        j0 += 4;
    }
    acc
}

/// Aberth sum `Σ_{j≠i} 1/(z_i − z_j)` over the first `n` roots in SoA form (`re`, `im`
/// padded with finite entries to a multiple of four), four lanes `j mod 4` (AVX when
/// `avx`, else portable code with bitwise the same lane arithmetic), reduced as
/// `(l0 + l1) + (l2 + l3)`. `None` when some `|z_i − z_j|²` leaves `(1e-290, 1e290)`
/// (the caller then takes the guarded path).
#[inline(always)]
fn aberth_sum(re: &[f64; MAX_DEGREE], im: &[f64; MAX_DEGREE], n: usize, i: usize, avx: bool) -> Option<C> {
    let n = n.min(MAX_DEGREE);
    #[cfg(target_arch = "x86_64")]
    // SAFETY: AVX only when the caller detected it; MAX_DEGREE is a multiple of four, so
    // the blocks up to 4⌈n/4⌉ ≤ MAX_DEGREE are inside the arrays
    let (s, dmin, dmax) = if avx { unsafe { aberth_lanes_avx(re, im, i, n) } } else { reduce(&aberth_lanes_scalar(re, im, i, n)) };
    #[cfg(not(target_arch = "x86_64"))]
    let (s, dmin, dmax) = {
        let _ = avx;
        reduce(&aberth_lanes_scalar(re, im, i, n))
    };
    (dmin > 1e-290 && dmax < 1e290 && s.re.is_finite() && s.im.is_finite()).then_some(s)
}

/// Conjugate symmetry of a real polynomial: the approximation that will converge to
/// `conj(z_i)`, for `z_i` clear of the real axis (`Im z_i > 1e-3 |z_i|`): the one nearest
/// to `conj(z_i)`, if it is within `0.1 Im z_i` of it and every other approximation
/// (`z_i` included) is at least 4× farther. `None` when there is no such clear partner or
/// it has stopped already.
#[inline(never)]
fn conj_partner(re: &[f64; MAX_DEGREE], im: &[f64; MAX_DEGREE], n: usize, done: &[bool], i: usize) -> Option<usize> {
    let n = n.min(done.len()).min(MAX_DEGREE);
    if i >= n {
        return None;
    }
    let zc = C::new(re[i], -im[i]);
    let dim = -zc.im;
    if !(dim > 1e-3 * md(zc)) {
        return None; // near the real axis: left to the iteration and the classification
    }
    // |Δ|² to conj(z_i) of every approximation (a loop the compiler vectorises; the
    // operations of z_j − conj(z_i)), j = i as +∞
    let mut q = [f64::INFINITY; MAX_DEGREE];
    for ((qj, &x), &y) in q.iter_mut().zip(re).zip(im).take(n) {
        let (dr, di) = (x - zc.re, y - zc.im);
        *qj = dr * dr + di * di;
    }
    q[i] = f64::INFINITY;
    // the nearest (the first of equals; an overflow only makes the test fail) and the
    // smallest |Δ|² of the others, in one pass
    let (mut best, mut d1, mut d2) = (usize::MAX, f64::INFINITY, f64::INFINITY);
    for (j, &qj) in q.iter().enumerate().take(n) {
        if qj < d1 {
            best = j;
            d2 = d1;
            d1 = qj;
        } else if qj < d2 {
            d2 = qj;
        }
    }
    if !(best < n && !done[best] && d1 <= 1e-2 * dim * dim) {
        return None;
    }
    // clear: every other approximation at least 4× farther (|Δ|² ≥ 16 d1; z_i itself is at
    // |Δ|² = 4 dim² ≥ 16 d1 by the test above); d2 is the least |Δ|² of j ≠ best (a NaN
    // |Δ|² is never below a limit)
    (!(d2 < 16.0 * d1)).then_some(best)
}

/// Aberth–Ehrlich iteration from Bini's starting points: the raw iterates (the first
/// `c.len() − 1` entries). With AVX the whole iteration is compiled for AVX, so the
/// four-lane Horner and Aberth sums inline into it (the same operations: bitwise the
/// portable results).
fn aberth_raw(c: &[f64], rev: &[f64]) -> [C; MAX_DEGREE] {
    #[cfg(target_arch = "x86_64")]
    if has_avx() {
        // SAFETY: AVX detected
        return unsafe { aberth_raw_avx(c, rev) };
    }
    aberth_raw_body(c, rev, false)
}

/// [`aberth_raw_body`] compiled for AVX.
///
/// # Safety
/// The CPU must support AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn aberth_raw_avx(c: &[f64], rev: &[f64]) -> [C; MAX_DEGREE] {
    aberth_raw_body(c, rev, true)
}

/// The iteration of [`aberth_raw`]; `avx`: the CPU has AVX.
#[inline(always)]
fn aberth_raw_body(c: &[f64], rev: &[f64], avx: bool) -> [C; MAX_DEGREE] {
    let n = (c.len() - 1).min(MAX_DEGREE);
    let mut zbuf = [C::new(0.0, 0.0); MAX_DEGREE];
    let z = &mut zbuf[..n];
    initial_points(c, z);
    // SoA copy of the iterates for the vectorised Aberth sums
    let mut re = [0.0f64; MAX_DEGREE];
    let mut im = [0.0f64; MAX_DEGREE];
    for (k, w) in z.iter().enumerate().take(MAX_DEGREE) {
        re[k] = w.re;
        im[k] = w.im;
    }
    let n = n.min(MAX_DEGREE);
    let nf = (c.len() - 1) as f64;
    let mut ac = [0.0f64; MAX_DEGREE + 1];
    let mut arev = [0.0f64; MAX_DEGREE + 1];
    for (k, (a, r)) in c.iter().zip(rev).enumerate().take(MAX_DEGREE + 1) {
        ac[k] = a.abs();
        arev[k] = r.abs();
    }
    // stack state (z.len() = n ≤ MAX_DEGREE): no allocation
    let mut done = [false; MAX_DEGREE];
    let mut last = [f64::INFINITY; MAX_DEGREE];
    let mut mate: [Option<usize>; MAX_DEGREE] = [None; MAX_DEGREE];
    let mut tried = [false; MAX_DEGREE];
    let mut left = n;
    // per-sweep scratch, initialised once: every entry of `ratios` is rewritten in each
    // sweep before it is read, lo/hi below their counts likewise
    let mut ratios = [Newton::ZERO; MAX_DEGREE];
    let (mut lo, mut hi) = ([0usize; MAX_DEGREE], [0usize; MAX_DEGREE]);
    for _sweep in 0..MAX_ITER {
        if left == 0 {
            break;
        }
        // Newton corrections of all active roots first (z_i does not move before its own
        // update in the Gauss–Seidel sweep), four roots per Horner pass (then two, one)
        let (mut nlo, mut nhi) = (0, 0);
        for i in 0..n {
            if !done[i] {
                if z[i].norm_sqr() <= 1.0 {
                    lo[nlo] = i;
                    nlo += 1;
                } else {
                    hi[nhi] = i;
                    nhi += 1;
                }
            } else {
                // a mate released later in this sweep reads this (the zero correction)
                ratios[i] = Newton::ZERO;
            }
        }
        for (list, cnt, big) in [(&lo, nlo, false), (&hi, nhi, true)] {
            let (poly, ap) = if big { (rev, &arev[..=n]) } else { (c, &ac[..=n]) };
            // the evaluation point: z, or 1/z on the reversed polynomial (a function forced
            // inline: as a closure it stayed an out-of-line call in the AVX iteration)
            #[inline(always)]
            fn point(w: C, big: bool) -> C {
                if big {
                    cinv(w)
                } else {
                    w
                }
            }
            let mut k = 0;
            while k + 3 < cnt {
                let ix = [list[k], list[k + 1], list[k + 2], list[k + 3]];
                // (element by element: `ix.map(pt)` stays an out-of-line call here)
                let ys = [point(z[ix[0]], big), point(z[ix[1]], big), point(z[ix[2]], big), point(z[ix[3]], big)];
                let hs = horner_c4(poly, ap, ys, avx);
                for l in 0..4 {
                    ratios[ix[l]] = ratio_from(nf, z[ix[l]], ys[l], big, hs[l]);
                }
                k += 4;
            }
            while k + 1 < cnt {
                let (a, b) = (list[k], list[k + 1]);
                let (ya, yb) = (point(z[a], big), point(z[b], big));
                let (ha, hb) = horner_c2(poly, ap, ya, yb);
                ratios[a] = ratio_from(nf, z[a], ya, big, ha);
                ratios[b] = ratio_from(nf, z[b], yb, big, hb);
                k += 2;
            }
            if k < cnt {
                let a = list[k];
                let ya = point(z[a], big);
                ratios[a] = ratio_from(nf, z[a], ya, big, horner_c(poly, ya));
            }
        }
        for i in 0..n {
            if done[i] {
                continue;
            }
            let nt = ratios[i];
            if nt.small || !nt.finite() {
                done[i] = true;
                left -= 1;
                continue;
            }
            let s = match aberth_sum(&re, &im, n, i, avx) {
                Some(s) => s,
                None => {
                    // some |z_i − z_j|² out of range: the over/underflow-safe reciprocals
                    let mut s = C::new(0.0, 0.0);
                    for j in 0..n {
                        if j != i {
                            s += cinv(z[i] - z[j]);
                        }
                    }
                    s
                }
            };
            // w = r/(1 − r s), r = num/den: one complex division
            let w = cdiv(nt.num, nt.den - nt.num * s);
            if w.re.is_finite() && w.im.is_finite() {
                z[i] -= w;
                re[i] = z[i].re;
                im[i] = z[i].im;
                let wn = md(w);
                let zn = md(z[i]);
                // conjugate symmetry: a root clear of the real axis that has settled (a step
                // ≤ 5e-2 |z|) takes its clear partner near the conjugate along: the partner
                // becomes the exact conjugate after every step and is not iterated itself (a
                // real polynomial's Aberth step at conj(z) is the conjugate step); released
                // again if the root comes near the real axis
                if let Some(j) = mate[i] {
                    if !(z[i].im > 1e-3 * zn) || wn > 0.25 * z[i].im {
                        mate[i] = None;
                        done[j] = false;
                        left += 1;
                    }
                } else if !tried[i] && z[i].im > 0.0 && wn <= 5e-2 * zn {
                    tried[i] = true;
                    if let Some(j) = conj_partner(&re, &im, n, &done[..n], i) {
                        mate[i] = Some(j);
                        done[j] = true;
                        left -= 1;
                    }
                }
                if let Some(j) = mate[i] {
                    z[j] = z[i].conj();
                    re[j] = z[j].re;
                    im[j] = z[j].im;
                }
                // converged (a step ≤ 1e-10 |z| leaves an error ~ the step squared, far below
                // the rounding noise: the next step would only confirm it), or stagnating at
                // the rounding-noise level
                if wn <= 1e-10 * zn || (wn >= last[i] && wn <= 1e-7 * zn) {
                    done[i] = true;
                    left -= 1;
                }
                last[i] = wn;
            }
        }
    }
    zbuf
}

/// Classification of raw iterates (indices kept): close pairs near the real axis decided at
/// the critical point, conjugate pairing, real roots snapped to the axis and polished.
fn classify(c: &[f64], rev: &[f64], raw: &[C]) -> [C; MAX_DEGREE] {
    let n = raw.len().min(MAX_DEGREE);
    let mut zbuf = [C::new(0.0, 0.0); MAX_DEGREE];
    zbuf[..n].copy_from_slice(&raw[..n]);
    let z = &mut zbuf[..n];
    // close clusters of two roots near the real axis: decide real pair / complex pair /
    // undecidable at the critical point (compensated evaluation)
    let mut handled = [false; MAX_DEGREE];
    for i in 0..n {
        if handled[i] {
            continue;
        }
        // a root off the axis by more than 2e-3 |z_i| fails the near-axis test below
        // whatever its neighbour (|z_j| ≤ |z_i| + d_ij bounds the cluster's scale by
        // |z_i|/(1 − 5e-4)): no neighbour search
        if z[i].im.abs() > 2e-3 * md(z[i]) {
            continue;
        }
        // the nearest neighbour by |Δ|² (md is √ of it, monotone, when that is in range;
        // md's guarded path otherwise)
        let (mut j, mut q1) = (usize::MAX, f64::INFINITY);
        for k in 0..n {
            if k != i {
                let d = z[k] - z[i];
                let q = d.re * d.re + d.im * d.im;
                if j == usize::MAX || q < q1 {
                    (j, q1) = (k, q);
                }
            }
        }
        if !(q1 > 1e-290 && q1 < 1e290) {
            let mut best: Option<(usize, f64)> = None;
            for k in 0..n {
                if k != i {
                    let dd = md(z[k] - z[i]);
                    if best.is_none_or(|(_, b)| dd < b) {
                        best = Some((k, dd));
                    }
                }
            }
            let Some((k, _)) = best else { continue };
            j = k;
        }
        if j >= n || handled[j] {
            continue;
        }
        let dij = md(z[j] - z[i]);
        // relative to the cluster's modulus (the scaled polynomial has roots of all
        // magnitudes below 2: absolute thresholds would merge every small root)
        let scale = 0.5 * (md(z[i]) + md(z[j]));
        let near_axis = z[i].im.abs() <= 1e-3 * scale && z[j].im.abs() <= 1e-3 * scale;
        if !near_axis || dij > 1e-3 * scale {
            continue;
        }
        // the least distance of the others to z_i, z_j: √ of the least |Δ|² (the same
        // number, md being √ in range), md per term when that is out of range
        let mut iq = f64::INFINITY;
        for k in 0..n {
            if k != i && k != j {
                let (a, b) = (z[k] - z[i], z[k] - z[j]);
                iq = iq.min(a.re * a.re + a.im * a.im).min(b.re * b.re + b.im * b.im);
            }
        }
        let mut iso = f64::INFINITY;
        if iq > 1e-290 && iq < 1e290 {
            iso = iq.sqrt();
        } else {
            for k in 0..n {
                if k != i && k != j {
                    iso = iso.min(md(z[k] - z[i])).min(md(z[k] - z[j]));
                }
            }
        }
        if dij >= 0.25 * iso {
            continue;
        }
        let inv = (0.5 * (z[i].re + z[j].re)).abs() > 1.0;
        let (poly, zi, zj) = if inv { (rev, cinv(z[i]), cinv(z[j])) } else { (c, z[i], z[j]) };
        let x0 = 0.5 * (zi.re + zj.re);
        let half = 0.5 * md(zi - zj) + 0.5 * (zi.im.abs() + zj.im.abs());
        let (a, b, _flag) = resolve_cluster(poly, x0, half.max(1e-300));
        let back = |w: C| if inv { cinv(w) } else { w };
        let (mut a, mut b) = (back(a), back(b));
        if a.im == 0.0 && b.im == 0.0 {
            a = C::new(polish_real(c, rev, a.re), 0.0);
            b = C::new(polish_real(c, rev, b.re), 0.0);
        } else {
            // complex pair: the better of the model pair and the (symmetrised) iterates,
            // then Newton with compensated evaluation (plain Horner is noise here), exact
            // conjugates
            a = C::new(a.re, a.im.abs());
            let it = C::new(0.5 * (raw[i].re + raw[j].re), 0.5 * (raw[i].im.abs() + raw[j].im.abs()));
            let pa = md(comp_horner_c(c, a).0);
            let pi = md(comp_horner_c(c, it).0);
            let mut best = pa;
            if it.im > 0.0 && (pi < pa || !pa.is_finite()) {
                a = it;
                best = pi;
            }
            for _ in 0..6 {
                if md(a) > 256.0 {
                    break;
                }
                let (p, dp, bnd) = comp_horner_c(c, a);
                if md(p) <= bnd {
                    break;
                }
                let r = cdiv(p, dp);
                if !(r.re.is_finite() && r.im.is_finite()) {
                    break;
                }
                let an = a - r;
                let pn = md(comp_horner_c(c, an).0);
                if !(pn < best) {
                    break;
                }
                best = pn;
                a = an;
            }
            a = C::new(a.re, a.im.abs());
            b = a.conj();
        }
        z[i] = a;
        z[j] = b;
        handled[i] = true;
        handled[j] = true;
    }
    // conjugate pairing of the rest
    let mut partner: [Option<usize>; MAX_DEGREE] = [None; MAX_DEGREE];
    for i in 0..n {
        if handled[i] || partner[i].is_some() || !(z[i].im > 0.0) {
            continue;
        }
        let free = |j: usize, partner: &[Option<usize>]| j != i && !handled[j] && partner[j].is_none() && z[j].im < 0.0;
        // an exact conjugate (the iteration's conjugate mates) is the nearest (distance 0;
        // md is 0 only for 0), and the first one is the one the search below keeps
        if let Some(j) = (0..n).find(|&j| z[j] == z[i].conj() && free(j, &partner)) {
            partner[i] = Some(j);
            partner[j] = Some(i);
            continue;
        }
        let mut best: Option<(usize, f64)> = None;
        for j in 0..n {
            if j == i || handled[j] || partner[j].is_some() || !(z[j].im < 0.0) {
                continue;
            }
            let dist = md(z[j] - z[i].conj());
            if best.is_none_or(|(_, b)| dist < b) {
                best = Some((j, dist));
            }
        }
        if let Some((j, dist)) = best {
            if dist < z[i].im {
                partner[i] = Some(j);
                partner[j] = Some(i);
            }
        }
    }
    for i in 0..n {
        if handled[i] {
            continue;
        }
        match partner[i] {
            None => {
                z[i] = C::new(polish_real(c, rev, z[i].re), 0.0);
            }
            Some(j) if z[i].im > 0.0 => {
                let m = C::new(0.5 * (z[i].re + z[j].re), 0.5 * (z[i].im - z[j].im));
                z[i] = m;
                z[j] = m.conj();
            }
            Some(_) => {}
        }
    }
    zbuf
}

crate::row_outputs! {
    /// Outputs of [`roots_into`], `w = n_coef − 1` slots per row, NaN-padded (flags 0)
    /// when leading zeros lower the degree.
    pub struct RootsOut / RootsBatch (w: usize) {
        /// (N, w) real parts.
        re: f64 = [w],
        /// (N, w) imaginary parts.
        im: f64 = [w],
        /// (N, w) root flags ([`FLAG_OK`], [`FLAG_CLOSE_PAIR`], [`FLAG_NOT_CONVERGED`]).
        flags: u8 = [w],
        /// (N,) effective degree (0 for rows with status INVALID_INPUT).
        degree: u32 = [],
    }
}

fn check_coef(n_coef: usize) -> Result<()> {
    if n_coef < 1 || n_coef > MAX_DEGREE + 1 {
        return Err(Error::Invalid(format!("roots: {} coefficients per row; expected 1..={}", n_coef, MAX_DEGREE + 1)));
    }
    Ok(())
}

/// Batched roots of `N` polynomials of `n_coef` coefficients each (row-major) into
/// caller buffers; status [`Status::InvalidInput`] for non-finite rows.
pub fn roots_into(exec: &Exec<'_>, coeffs: &[f64], n_coef: usize, out: RootsOut<'_>, status: &mut [u8]) -> Result<Done> {
    check_coef(n_coef)?;
    let input = Flat::new("coeffs", coeffs, n_coef)?;
    batch::run(exec, &input, out, status, || (), |_, row, mut o| {
        o.re.fill(f64::NAN);
        o.im.fill(f64::NAN);
        o.flags.fill(FLAG_OK);
        match roots_stack(row) {
            Ok((z, flags, len)) => {
                let z = &z[..len.min(MAX_DEGREE)];
                for (k, (zz, f)) in z.iter().zip(&flags).enumerate().take(o.re.len()) {
                    o.re[k] = zz.re;
                    o.im[k] = zz.im;
                    o.flags[k] = *f;
                }
                o.degree[0] = z.len() as u32;
                finite_status(z)
            }
            Err(_) => {
                o.degree[0] = 0;
                Status::InvalidInput
            }
        }
    })
}

/// Row status of a computed root set: [`Status::OutOfBounds`] when a root lies beyond the
/// double range (e.g. `[5e-324, 1e308]`: the root 2e631 overflows to infinity), else OK.
pub fn roots_status(r: &Roots) -> Status {
    finite_status(&r.z)
}

/// [`roots_status`] of a slice of roots.
fn finite_status(z: &[C]) -> Status {
    if z.iter().all(|w| w.re.is_finite() && w.im.is_finite()) {
        Status::Ok
    } else {
        Status::OutOfBounds
    }
}

/// See [`RootsOut`].
pub fn roots_batch(coeffs: &[f64], n_coef: usize, threads: Threads) -> Result<RootsBatch> {
    check_coef(n_coef)?;
    let n = rows_of("coeffs", coeffs, n_coef)?;
    let mut b = RootsBatch::alloc(n, n_coef - 1)?;
    let (v, st) = b.view();
    roots_into(&threads.into(), coeffs, n_coef, v, st)?;
    Ok(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly_from_roots(rs: &[f64]) -> Vec<f64> {
        let mut c = vec![1.0];
        for &r in rs {
            let mut n = vec![0.0; c.len() + 1];
            for (i, &v) in c.iter().enumerate() {
                n[i] += v;
                n[i + 1] -= r * v;
            }
            c = n;
        }
        c
    }

    #[test]
    fn simple_real_and_complex() {
        let r = roots(&[1.0, -6.0, 11.0, -6.0]).unwrap();
        let got: Vec<f64> = r.z.iter().map(|z| z.re).collect();
        for (g, e) in got.iter().zip([1.0, 2.0, 3.0]) {
            assert!((g - e).abs() < 1e-14);
        }
        assert!(r.z.iter().all(|z| z.im == 0.0));
        let r = roots(&[1.0, 0.0, 1.0]).unwrap();
        assert!((r.z[0] - C::new(0.0, -1.0)).norm() < 1e-15 && (r.z[1] - C::new(0.0, 1.0)).norm() < 1e-15);
    }

    #[test]
    fn leading_and_trailing_zeros_like_numpy() {
        let r = roots(&[0.0, 0.0, 2.0, -4.0, 0.0, 0.0]).unwrap();
        assert_eq!(r.z.len(), 3);
        assert_eq!(r.z.iter().filter(|z| z.norm() == 0.0).count(), 2);
        assert!(r.z.iter().any(|z| (z.re - 2.0).abs() < 1e-15));
        assert!(roots(&[0.0, 0.0]).unwrap().z.is_empty());
        assert!(roots(&[f64::NAN, 1.0]).is_err());
        assert!(roots(&vec![1.0; 40]).is_err());
    }

    #[test]
    fn wilkinson_like_and_wide_range() {
        let rs: Vec<f64> = (1..=12).map(|k| k as f64).collect();
        let r = roots(&poly_from_roots(&rs)).unwrap();
        for (z, e) in r.z.iter().zip(&rs) {
            assert!((z.re - e).abs() < 1e-6 * e, "{z} vs {e}");
        }
        let rs = [1e-6, 1e-3, 1.0, 1e3, 1e6];
        let r = roots(&poly_from_roots(&rs)).unwrap();
        for (z, e) in r.z.iter().zip(&rs) {
            assert!(((z.re - e) / e).abs() < 1e-12, "{z} vs {e}");
        }
    }

    #[test]
    fn close_real_pair_is_real_or_flagged() {
        for gap in [1e-4, 1e-6, 1e-8] {
            let c = poly_from_roots(&[-0.7, 0.3, 0.3 + gap, 1.9, 2.5]);
            let r = roots(&c).unwrap();
            for (z, f) in r.z.iter().zip(&r.flags) {
                assert!(z.im == 0.0 || *f == FLAG_CLOSE_PAIR, "gap {gap}: {z} flag {f}");
            }
        }
    }

    #[test]
    fn badly_scaled_polynomials() {
        // −5e99 ± 8.66e99 i (a real pair before the Fujiwara scaling)
        let r = roots(&[1.0, 1e100, 1e200]).unwrap();
        for z in &r.z {
            assert!((z.re + 5e99).abs() < 1e-14 * 5e99 && (z.im.abs() - 0.75f64.sqrt() * 1e100).abs() < 1e-14 * 1e100, "{z}");
        }
        assert_eq!(r.flags, vec![FLAG_OK; 2]);
        // np.poly([1e-5, 1e-50]): the tiny root survives
        let r = roots(&[1.0, -(1e-5 + 1e-50), 1e-5 * 1e-50]).unwrap();
        assert!((r.z[0].re - 1e-50).abs() < 1e-14 * 1e-50 && (r.z[1].re - 1e-5).abs() < 1e-14 * 1e-5, "{:?}", r.z);
        assert_eq!(r.flags, vec![FLAG_OK; 2]);
        // roots over 210 decades (coefficients as numpy.poly rounds them)
        let c = [1.0e+000, -1.0e+090, -2.0e+130, 1.4e+131, -1.4e+121, -4.2e+061, 4.2e-059];
        let r = roots(&c).unwrap();
        let want = [-2e40, -3e-60, 1e-120, 1e-10, 7.0, 1e90];
        for (z, w) in r.z.iter().zip(want) {
            assert!(z.im == 0.0 && ((z.re - w) / w).abs() < 1e-9, "{z} vs {w}");
        }
        assert!(r.flags.iter().all(|&f| f == FLAG_OK));
        // exact power-of-two rescaling of the variable moves nothing
        let base = poly_from_roots(&[0.5, -1.25, 3.0, 2.0]);
        let r0 = roots(&base).unwrap();
        for k in [-200i32, -60, 60, 200] {
            let sc: Vec<f64> = base.iter().enumerate().map(|(j, v)| mul_pow2(*v, k * j as i32)).collect();
            let r = roots(&sc).unwrap();
            for (a, b) in r.z.iter().zip(&r0.z) {
                assert_eq!(mul_pow2(b.re, k), a.re);
            }
        }
    }

    #[test]
    fn certified_or_flagged() {
        // (x − 1)³ exactly: a triple root cannot be certified
        let r = roots(&[1.0, -3.0, 3.0, -1.0]).unwrap();
        assert!(r.flags.iter().all(|&f| f != FLAG_OK), "{:?}", r.flags);
        // (x − 1)² + 2^-52 (exact): the pair 1 ± 2^-26 i is proved complex
        let r = roots(&[1.0, -2.0, 1.0 + f64::EPSILON]).unwrap();
        assert_eq!(r.flags, vec![FLAG_OK; 2]);
        assert!(r.z.iter().all(|z| (z.im.abs() - 2f64.powi(-26)).abs() < 1e-10 * 2f64.powi(-26)));
        // (x − 1)(x − 1 − 2^-40) (exact): two real roots 2^-40 apart, proved real
        let d = 2f64.powi(-40);
        let r = roots(&[1.0, -(2.0 + d), 1.0 + d]).unwrap();
        assert_eq!(r.flags, vec![FLAG_OK; 2]);
        assert!(r.z[0] == C::new(1.0, 0.0) && r.z[1] == C::new(1.0 + d, 0.0), "{:?}", r.z);
    }

    proptest::proptest! {
        #![proptest_config(crate::testutil::proptest_config(256))]
        /// Separated known roots: every unflagged root is close to a known one, its
        /// real/complex nature right, and flags are rare.
        #[test]
        fn separated_roots_are_found_and_certified(nr in 0usize..7, nc in 0usize..4, vals in proptest::collection::vec(0.0..1.0f64, 20), lsc in -60i32..60) {
            let mut known: Vec<C> = Vec::new();
            for k in 0..nr {
                known.push(C::new(-3.0 + 6.0 * (k as f64 + 0.2 + 0.6 * vals[k]) / nr as f64, 0.0));
            }
            for k in 0..nc {
                let z = C::new(-2.0 + 4.0 * vals[7 + k], 0.3 + 1.5 * vals[11 + k]);
                known.push(z);
                known.push(z.conj());
            }
            proptest::prop_assume!(known.len() >= 2);
            // expand with complex arithmetic (real coefficients), scaled by 2^lsc
            let mut c = vec![C::new(1.0, 0.0)];
            for r in &known {
                let mut n = vec![C::new(0.0, 0.0); c.len() + 1];
                for (i, &v) in c.iter().enumerate() {
                    n[i] += v;
                    n[i + 1] -= r * v;
                }
                c = n;
            }
            let coeffs: Vec<f64> = c.iter().enumerate().map(|(j, v)| mul_pow2(v.re, lsc * j as i32)).collect();
            let r = roots(&coeffs).unwrap();
            proptest::prop_assert_eq!(r.z.len(), known.len());
            for (z, f) in r.z.iter().zip(&r.flags) {
                let zz = C::new(mul_pow2(z.re, -lsc), mul_pow2(z.im, -lsc));
                let best = known.iter().min_by(|a, b| md(*a - zz).partial_cmp(&md(*b - zz)).unwrap()).unwrap();
                proptest::prop_assert!(md(best - zz) < 1e-6, "{} vs {}", zz, best);
                if *f == FLAG_OK {
                    proptest::prop_assert_eq!(zz.im == 0.0, best.im == 0.0);
                }
            }
            proptest::prop_assert!(r.flags.iter().all(|&f| f == FLAG_OK), "{:?} {:?}", r.z, r.flags);
        }
    }

    #[test]
    fn conj_partner_only_for_a_clear_partner() {
        let done = [false; 4];
        let conj_partner = |z: &[C; 4], done: &[bool], i: usize| {
            let (mut re, mut im) = ([0.0; MAX_DEGREE], [0.0; MAX_DEGREE]);
            for (k, w) in z.iter().enumerate() {
                re[k] = w.re;
                im[k] = w.im;
            }
            conj_partner(&re, &im, 4, done, i)
        };
        // the approximation near conj(z_0) is its partner
        let z = [C::new(1.0, 1.0), C::new(1.02, -0.99), C::new(3.0, 0.0), C::new(-1.0, 0.5)];
        assert_eq!(conj_partner(&z, &done, 0), Some(1));
        // stopped already: none
        assert_eq!(conj_partner(&z, &[false, true, false, false], 0), None);
        // too far from conj(z_0) (more than 0.1 Im z_0): none
        let z = [C::new(1.0, 1.0), C::new(1.2, -0.9), C::new(3.0, 0.0), C::new(-1.0, 0.5)];
        assert_eq!(conj_partner(&z, &done, 0), None);
        // a second approximation as close: not clear, none
        let z = [C::new(1.0, 1.0), C::new(1.02, -0.99), C::new(0.98, -1.01), C::new(-1.0, 0.5)];
        assert_eq!(conj_partner(&z, &done, 0), None);
        // near the real axis (Im ≤ 1e-3 |z|): left to the classification
        let z = [C::new(1.0, 5e-4), C::new(1.0, -5e-4), C::new(3.0, 0.0), C::new(-1.0, 0.5)];
        assert_eq!(conj_partner(&z, &done, 0), None);
    }

    #[test]
    fn conjugate_pairs_are_exact_conjugates() {
        // (x² + 1)(x² − 2x + 5)(x² + 4x + 13)(x − 0.5)(x + 3): roots ±i, 1 ± 2i, −2 ± 3i, 0.5, −3
        let mut c = vec![1.0];
        for q in [[1.0, 0.0, 1.0], [1.0, -2.0, 5.0], [1.0, 4.0, 13.0], [0.0, 1.0, -0.5], [0.0, 1.0, 3.0]] {
            let mut n = vec![0.0; c.len() + 2];
            for (i, &v) in c.iter().enumerate() {
                for (k, &qk) in q.iter().enumerate() {
                    n[i + k] += v * qk;
                }
            }
            c = n;
        }
        let c: Vec<f64> = c.into_iter().skip_while(|&v| v == 0.0).collect();
        let r = roots(&c).unwrap();
        let want = [C::new(-3.0, 0.0), C::new(-2.0, -3.0), C::new(-2.0, 3.0), C::new(0.0, -1.0), C::new(0.0, 1.0), C::new(0.5, 0.0), C::new(1.0, -2.0), C::new(1.0, 2.0)];
        assert_eq!(r.z.len(), 8);
        for (z, w) in r.z.iter().zip(want) {
            assert!((z - w).norm() < 1e-13, "{z} vs {w}");
        }
        assert!(r.flags.iter().all(|&f| f == FLAG_OK));
        for z in r.z.iter().filter(|z| z.im > 0.0) {
            assert!(r.z.contains(&z.conj()), "{z}");
        }
    }

    #[test]
    fn batch_serial_equals_parallel() {
        let mut s = 7u64;
        let mut rnd = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64) / ((1u64 << 53) as f64) - 0.5
        };
        let c: Vec<f64> = (0..17 * 600).map(|_| rnd()).collect();
        let a = roots_batch(&c, 17, Threads::Exactly(1)).unwrap();
        let b = roots_batch(&c, 17, Threads::Exactly(2)).unwrap();
        let bits = |v: &Vec<f64>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.re), bits(&b.re));
        assert_eq!(bits(&a.im), bits(&b.im));
        assert_eq!(a.status, b.status);
        assert!(a.degree.iter().all(|&d| d == 16));
    }

    /// The AVX Aberth sums and four-point Horner are bitwise the portable code (so results
    /// do not depend on the CPU), including the masked lanes (j = i, j ≥ n).
    #[test]
    fn avx_lanes_match_portable_code() {
        let mut s = 13u64;
        let mut rnd = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64) / ((1u64 << 53) as f64) * 4.0 - 2.0
        };
        let c: Vec<f64> = (0..17).map(|_| rnd()).collect();
        let ac: Vec<f64> = c.iter().map(|v| v.abs()).collect();
        for n in [2usize, 3, 5, 8, 13, 16, 31, 32] {
            let mut re = [0.0f64; MAX_DEGREE];
            let mut im = [0.0f64; MAX_DEGREE];
            for k in 0..n {
                re[k] = rnd();
                im[k] = rnd();
            }
            for i in 0..n {
                let a = aberth_lanes_scalar(&re, &im, i, n);
                // the plain sum as the reference for the value (not the bits)
                let mut e = C::new(0.0, 0.0);
                for j in (0..n).filter(|&j| j != i) {
                    e += C::new(1.0, 0.0) / (C::new(re[i], im[i]) - C::new(re[j], im[j]));
                }
                let g = aberth_sum(&re, &im, n, i, false).unwrap();
                assert!((g - e).norm() <= 1e-12 * (1.0 + e.norm()), "{g} vs {e}");
                #[cfg(target_arch = "x86_64")]
                if has_avx() {
                    // SAFETY: AVX detected; the arrays hold MAX_DEGREE ≥ 4⌈n/4⌉ entries
                    let b = unsafe { aberth_lanes_avx(&re, &im, i, n) };
                    let bits = |x: (C, f64, f64)| [x.0.re, x.0.im, x.1, x.2].map(f64::to_bits);
                    assert_eq!(bits(reduce(&a)), bits(b), "n {n} i {i}");
                }
            }
        }
        let z = [C::new(0.3, -0.7), C::new(-1.1, 0.2), C::new(0.0, 0.9), C::new(1.7, 0.0)];
        for avx in [false, has_avx()] {
            let h = horner_c4(&c, &ac, z, avx);
            for l in 0..4 {
                let (p, d, a) = horner_c(&c, z[l]);
                let bits = |t: (C, C, f64)| [t.0.re, t.0.im, t.1.re, t.1.im, t.2].map(f64::to_bits);
                assert_eq!(bits(h[l]), bits((p, d, a)));
            }
        }
    }

    /// Row i of the batch is bitwise the single call `roots` of that row, wherever it sits
    /// in the batch: random, clustered, multiple, near-real-pair, wide-range and badly
    /// scaled rows, rows with lowered degrees and non-finite rows.
    #[test]
    fn batch_rows_equal_single_calls() {
        let mut s = 29u64;
        let mut rnd = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64) / ((1u64 << 53) as f64)
        };
        let w = 17;
        let mut rows: Vec<Vec<f64>> = Vec::new();
        for k in 0..480 {
            let kind = k % 12;
            let row: Vec<f64> = match kind {
                // clusters of close real roots / a double root / near-real complex pairs
                1 => {
                    let mut r: Vec<f64> = (0..16).map(|_| 4.0 * rnd() - 2.0).collect();
                    r[1] = r[0] + 1e-7 * rnd();
                    r[3] = r[2] * (1.0 + 1e-13);
                    poly_from_roots(&r)
                }
                2 => {
                    let mut r: Vec<f64> = (0..16).map(|_| 1.0 + 1e-2 * (rnd() - 0.5)).collect();
                    r[15] = 3.0 * rnd();
                    poly_from_roots(&r)
                }
                3 => {
                    let r: Vec<f64> = (0..16).map(|_| (10f64).powf(6.0 * rnd() - 3.0) * if rnd() < 0.5 { -1.0 } else { 1.0 }).collect();
                    poly_from_roots(&r)
                }
                4 => (0..w).map(|_| (rnd() - 0.5) * (10f64).powf(16.0 * rnd() - 8.0)).collect(),
                5 => {
                    // (x − 1)^4 times a random factor: a fourfold root
                    let mut r: Vec<f64> = (0..16).map(|_| 2.0 * rnd() - 1.0).collect();
                    for v in r.iter_mut().take(4) {
                        *v = 0.75;
                    }
                    poly_from_roots(&r)
                }
                6 => (0..w).map(|j| if j % 5 == 0 { (rnd() - 0.5) * (10f64).powf(280.0 * rnd() - 140.0) } else { 0.0 }).map(|v| if v == 0.0 { 1e-300 } else { v }).collect(),
                7 if k % 24 == 7 => {
                    // a lowered degree (leading zero) or a trailing zero
                    let mut r: Vec<f64> = (0..w).map(|_| rnd() - 0.5).collect();
                    if k % 48 == 7 {
                        r[0] = 0.0;
                    } else {
                        r[16] = 0.0;
                    }
                    r
                }
                8 if k == 8 => {
                    let mut r: Vec<f64> = (0..w).map(|_| rnd() - 0.5).collect();
                    r[3] = f64::NAN;
                    r
                }
                9 => {
                    // x^16 − a: roots on a circle (many conjugate mates)
                    let mut r = vec![0.0; w];
                    r[0] = 1.0;
                    r[16] = -(0.5 + rnd());
                    r
                }
                _ => (0..w).map(|_| rnd() - 0.5).collect(),
            };
            rows.push(row);
        }
        let flat: Vec<f64> = rows.concat();
        let b = roots_batch(&flat, w, Threads::Exactly(1)).unwrap();
        let mut solved = 0;
        for (r, row) in rows.iter().enumerate() {
            let (re, im, fl) = (&b.re[r * 16..r * 16 + 16], &b.im[r * 16..r * 16 + 16], &b.flags[r * 16..r * 16 + 16]);
            match roots(row) {
                Ok(one) => {
                    assert_eq!(b.degree[r] as usize, one.z.len(), "row {r}");
                    for (k, z) in one.z.iter().enumerate() {
                        assert_eq!((re[k].to_bits(), im[k].to_bits(), fl[k]), (z.re.to_bits(), z.im.to_bits(), one.flags[k]), "row {r} root {k}");
                    }
                    solved += 1;
                }
                Err(_) => assert_eq!(b.status[r], Status::InvalidInput.code(), "row {r}"),
            }
        }
        assert!(solved >= 470);
        // the same rows shifted by one: other neighbours, the same bits
        let b2 = roots_batch(&flat[w..], w, Threads::Exactly(1)).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&b2.re), bits(&b.re[16..]));
        assert_eq!(bits(&b2.im), bits(&b.im[16..]));
        assert_eq!(b2.flags, b.flags[16..].to_vec());
        // and some flagged rows among them (the close-pair / not-converged paths ran)
        assert!(b.flags.iter().any(|&f| f != FLAG_OK));
    }
}
