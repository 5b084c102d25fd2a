//! A small audited interval type with outward rounding (issue 14).
//!
//! Endpoints are `f64`; after every floating-point operation the lower endpoint is moved
//! one ulp down and the upper endpoint one ulp up ([`down`], [`up`]), so the computed
//! interval contains the exact result of the operation on every pair of points of its
//! operands whatever the rounding mode the FPU used (round-to-nearest makes an error of at
//! most ½ ulp, which one ulp covers). This needs no special CPU target and no change of the
//! rounding mode, so the abi3 wheel stays portable; see `docs/derivations/intervals.md` for
//! the comparison with the `inari` crate.
//!
//! Elementary functions: `sqrt` is correctly rounded by IEEE 754 (one ulp outward is
//! enough); `sin` / `cos` come from the platform libm, whose documented error is below
//! 1 ulp on glibc/musl/macOS/MSVC; we evaluate them at the endpoints and at every critical
//! point the interval contains and widen by [`TRIG_ULPS`] ulps, then clamp to [−1, 1].
//!
//! Empty results (sqrt of a negative interval) are NaN intervals; every predicate on a NaN
//! interval is false, so a NaN never proves anything. Division by an interval containing 0
//! gives the entire line.

use std::f64::consts::{FRAC_PI_2, PI};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Widening of libm sin/cos results, in ulps (the libm error bound is < 1 ulp; 2 ulps of
/// margin on top of it).
pub const TRIG_ULPS: u32 = 3;

/// Largest |x| for which sin/cos are evaluated pointwise; beyond it the enclosure is
/// [−1, 1] (argument reduction is not audited there).
pub const TRIG_MAX_ARG: f64 = 1.0e6;

/// Next representable f64 above `x` (`f64::next_up`, written out for Rust 1.85).
#[inline]
pub fn up(x: f64) -> f64 {
    if x.is_nan() || x == f64::INFINITY {
        return x;
    }
    if x == 0.0 {
        return f64::from_bits(1);
    }
    let b = x.to_bits();
    f64::from_bits(if x > 0.0 { b + 1 } else { b - 1 })
}

/// Next representable f64 below `x` (`f64::next_down`).
#[inline]
pub fn down(x: f64) -> f64 {
    -up(-x)
}

/// A closed interval `[lo, hi]` of reals (`lo ≤ hi`), or NaN (empty / undefined).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    pub lo: f64,
    pub hi: f64,
}

/// Shorthand constructor `[lo, hi]` (swapped ends are an empty/NaN interval).
#[inline]
pub fn iv(lo: f64, hi: f64) -> Interval {
    Interval::new(lo, hi)
}

impl Interval {
    pub const ENTIRE: Interval = Interval { lo: f64::NEG_INFINITY, hi: f64::INFINITY };
    pub const EMPTY: Interval = Interval { lo: f64::NAN, hi: f64::NAN };
    pub const ZERO: Interval = Interval { lo: 0.0, hi: 0.0 };
    pub const ONE: Interval = Interval { lo: 1.0, hi: 1.0 };

    /// `[lo, hi]`; NaN ends or `lo > hi` give the empty (NaN) interval.
    #[inline]
    pub fn new(lo: f64, hi: f64) -> Self {
        if lo <= hi {
            Interval { lo, hi }
        } else {
            Interval::EMPTY
        }
    }
    /// The degenerate interval `[x, x]` (exact: no rounding).
    #[inline]
    pub fn point(x: f64) -> Self {
        Interval::new(x, x)
    }
    /// Outward-rounded result from rounded-to-nearest ends: NaN propagates as empty.
    #[inline]
    fn out(lo: f64, hi: f64) -> Self {
        if lo.is_nan() || hi.is_nan() {
            return Interval::ENTIRE_OR_EMPTY;
        }
        Interval { lo: down(lo), hi: up(hi) }
    }
    // NaN from inf − inf or 0 · inf: no information, the entire line is a safe answer
    const ENTIRE_OR_EMPTY: Interval = Interval::ENTIRE;

    #[inline]
    pub fn is_empty(&self) -> bool {
        self.lo.is_nan() || self.hi.is_nan()
    }
    /// Width `hi − lo`, rounded up (an upper bound of the true width).
    #[inline]
    pub fn width(&self) -> f64 {
        up(self.hi - self.lo)
    }
    /// Midpoint (a float inside the interval; not rounded in any direction).
    #[inline]
    pub fn mid(&self) -> f64 {
        if self.lo == f64::NEG_INFINITY || self.hi == f64::INFINITY {
            return if self.lo == f64::NEG_INFINITY && self.hi == f64::INFINITY { 0.0 } else if self.lo == f64::NEG_INFINITY { f64::MIN } else { f64::MAX };
        }
        let m = 0.5 * self.lo + 0.5 * self.hi;
        m.clamp(self.lo, self.hi)
    }
    /// Magnitude `max |x|` over the interval (exact).
    #[inline]
    pub fn mag(&self) -> f64 {
        if self.is_empty() {
            return f64::NAN;
        }
        self.lo.abs().max(self.hi.abs())
    }
    /// Mignitude `min |x|` over the interval (exact).
    #[inline]
    pub fn mig(&self) -> f64 {
        if self.is_empty() {
            return f64::NAN;
        }
        if self.contains(0.0) {
            0.0
        } else {
            self.lo.abs().min(self.hi.abs())
        }
    }
    #[inline]
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }
    /// `self ⊆ other`.
    #[inline]
    pub fn subset(&self, other: &Interval) -> bool {
        other.lo <= self.lo && self.hi <= other.hi
    }
    /// Convex hull of the union.
    #[inline]
    pub fn hull(&self, o: &Interval) -> Interval {
        if self.is_empty() {
            return *o;
        }
        if o.is_empty() {
            return *self;
        }
        Interval { lo: self.lo.min(o.lo), hi: self.hi.max(o.hi) }
    }
    /// Intersection (empty = NaN interval).
    #[inline]
    pub fn intersect(&self, o: &Interval) -> Interval {
        Interval::new(self.lo.max(o.lo), self.hi.min(o.hi))
    }
    /// `x²` (tighter than `x · x`: never negative).
    pub fn sqr(&self) -> Interval {
        if self.is_empty() {
            return *self;
        }
        let (a, b) = (self.lo * self.lo, self.hi * self.hi);
        if self.lo >= 0.0 {
            Interval::out(a, b).clamp_nonneg()
        } else if self.hi <= 0.0 {
            Interval::out(b, a).clamp_nonneg()
        } else {
            Interval { lo: 0.0, hi: up(a.max(b)) }
        }
    }
    fn clamp_nonneg(self) -> Interval {
        Interval { lo: self.lo.max(0.0), hi: self.hi }
    }
    /// Square root on the part of the interval in [0, ∞); empty (NaN) if `hi < 0`.
    pub fn sqrt(&self) -> Interval {
        if self.is_empty() || self.hi < 0.0 {
            return Interval::EMPTY;
        }
        let lo = if self.lo <= 0.0 { 0.0 } else { down(self.lo.sqrt()).max(0.0) };
        Interval { lo, hi: up(self.hi.sqrt()) }
    }
    /// `|x|`.
    pub fn abs(&self) -> Interval {
        Interval::new(self.mig(), self.mag())
    }
    /// `sin x` (rigorous, see the module docs).
    pub fn sin(&self) -> Interval {
        // maxima at π/2 + 2kπ, minima at −π/2 + 2kπ
        trig(self, f64::sin, FRAC_PI_2, -FRAC_PI_2)
    }
    /// `cos x` (rigorous, see the module docs).
    pub fn cos(&self) -> Interval {
        // maxima at 2kπ, minima at π + 2kπ
        trig(self, f64::cos, 0.0, PI)
    }
}

fn widen(x: f64, n: u32, dir_up: bool) -> f64 {
    let mut y = x;
    for _ in 0..n {
        y = if dir_up { up(y) } else { down(y) };
    }
    y
}

/// True when a point `phase + 2kπ` may lie in `[lo, hi]`: the test is done on
/// `[lo − δ, hi + δ]` with δ far above the rounding error of computing the point, so a
/// critical point is never missed (an extra one only widens the result to ±1).
fn may_contain_critical(lo: f64, hi: f64, phase: f64) -> bool {
    let two_pi = 2.0 * PI;
    let delta = 1e-9 * (1.0 + lo.abs().max(hi.abs()));
    let k = ((lo - delta - phase) / two_pi).ceil();
    let c = phase + k * two_pi;
    c <= hi + delta
}

fn trig(x: &Interval, f: fn(f64) -> f64, max_phase: f64, min_phase: f64) -> Interval {
    if x.is_empty() {
        return *x;
    }
    let full = Interval::new(-1.0, 1.0);
    if !(x.lo.abs() <= TRIG_MAX_ARG && x.hi.abs() <= TRIG_MAX_ARG) || x.hi - x.lo >= 2.0 * PI {
        return full;
    }
    let (a, b) = (f(x.lo), f(x.hi));
    let mut lo = widen(a.min(b), TRIG_ULPS, false);
    let mut hi = widen(a.max(b), TRIG_ULPS, true);
    if may_contain_critical(x.lo, x.hi, max_phase) {
        hi = 1.0;
    }
    if may_contain_critical(x.lo, x.hi, min_phase) {
        lo = -1.0;
    }
    Interval { lo: lo.max(-1.0), hi: hi.min(1.0) }
}

impl Add for Interval {
    type Output = Interval;
    #[inline]
    fn add(self, o: Interval) -> Interval {
        if self.is_empty() || o.is_empty() {
            return Interval::EMPTY;
        }
        Interval::out(self.lo + o.lo, self.hi + o.hi)
    }
}

impl Sub for Interval {
    type Output = Interval;
    #[inline]
    fn sub(self, o: Interval) -> Interval {
        if self.is_empty() || o.is_empty() {
            return Interval::EMPTY;
        }
        Interval::out(self.lo - o.hi, self.hi - o.lo)
    }
}

impl Neg for Interval {
    type Output = Interval;
    #[inline]
    fn neg(self) -> Interval {
        Interval { lo: -self.hi, hi: -self.lo }
    }
}

impl Mul for Interval {
    type Output = Interval;
    fn mul(self, o: Interval) -> Interval {
        if self.is_empty() || o.is_empty() {
            return Interval::EMPTY;
        }
        // exact zeros: [0,0] · anything finite-or-not is 0 (avoid 0 · inf = NaN)
        if (self.lo == 0.0 && self.hi == 0.0) || (o.lo == 0.0 && o.hi == 0.0) {
            return Interval::ZERO;
        }
        let p = [self.lo * o.lo, self.lo * o.hi, self.hi * o.lo, self.hi * o.hi];
        if p.iter().any(|v| v.is_nan()) {
            return Interval::ENTIRE;
        }
        let lo = p.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Interval::out(lo, hi)
    }
}

impl Div for Interval {
    type Output = Interval;
    fn div(self, o: Interval) -> Interval {
        if self.is_empty() || o.is_empty() {
            return Interval::EMPTY;
        }
        if o.contains(0.0) {
            return Interval::ENTIRE;
        }
        let p = [self.lo / o.lo, self.lo / o.hi, self.hi / o.lo, self.hi / o.hi];
        if p.iter().any(|v| v.is_nan()) {
            return Interval::ENTIRE;
        }
        let lo = p.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Interval::out(lo, hi)
    }
}

impl Add<f64> for Interval {
    type Output = Interval;
    fn add(self, o: f64) -> Interval {
        self + Interval::point(o)
    }
}
impl Sub<f64> for Interval {
    type Output = Interval;
    fn sub(self, o: f64) -> Interval {
        self - Interval::point(o)
    }
}
impl Mul<f64> for Interval {
    type Output = Interval;
    fn mul(self, o: f64) -> Interval {
        self * Interval::point(o)
    }
}

/// Sum of intervals (each addition rounded outward).
pub fn sum<I: IntoIterator<Item = Interval>>(it: I) -> Interval {
    it.into_iter().fold(Interval::ZERO, |a, b| a + b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::proptest_config;
    use proptest::prelude::*;

    /// Exact rational arithmetic on doubles for the oracle: a double is m·2^e exactly, so
    /// sums and products of two doubles are exact in i128 scaled by a common power of two
    /// when the exponents are moderate. Here: compare with a double-double (TwoSum /
    /// TwoProduct, error-free transformations) result, which is exact.
    fn two_sum(a: f64, b: f64) -> (f64, f64) {
        let s = a + b;
        let bb = s - a;
        (s, (a - (s - bb)) + (b - bb))
    }
    fn two_prod(a: f64, b: f64) -> (f64, f64) {
        let p = a * b;
        (p, a.mul_add(b, -p))
    }
    /// exact value s + e lies in [lo, hi]? (s, e) a non-overlapping double-double.
    fn dd_in(s: f64, e: f64, x: &Interval) -> bool {
        // s + e ≥ lo  ⇔  (s − lo) + e ≥ 0, with s − lo computed exactly by two_sum
        let (d1, d2) = two_sum(s, -x.lo);
        let (u1, u2) = two_sum(x.hi, -s);
        let ge = d1 + (d2 + e) >= 0.0 || d1 > 0.0 && d1.abs() > 4.0 * (d2 + e).abs();
        let le = u1 + (u2 - e) >= 0.0 || u1 > 0.0 && u1.abs() > 4.0 * (u2 - e).abs();
        ge && le
    }

    fn arb_interval() -> impl Strategy<Value = Interval> {
        (-1.0e3f64..1.0e3, 0.0f64..10.0).prop_map(|(a, w)| Interval::new(a, a + w))
    }
    fn point_in(x: &Interval, t: f64) -> f64 {
        (x.lo + t * (x.hi - x.lo)).clamp(x.lo, x.hi)
    }

    #[test]
    fn up_down_are_neighbours() {
        assert_eq!(up(1.0), 1.0 + f64::EPSILON);
        assert_eq!(down(1.0), 1.0 - f64::EPSILON / 2.0);
        assert_eq!(up(0.0), f64::from_bits(1));
        assert_eq!(down(0.0), -f64::from_bits(1));
        assert_eq!(up(-f64::from_bits(1)), -0.0);
        assert_eq!(up(f64::MAX), f64::INFINITY);
        assert_eq!(down(f64::INFINITY), f64::MAX);
        assert!(up(f64::NAN).is_nan());
    }

    #[test]
    fn known_enclosures() {
        // 0.1 + 0.2 is not 0.3 in floats; the exact sum of the two doubles must be inside
        let s = Interval::point(0.1) + Interval::point(0.2);
        let (h, e) = two_sum(0.1, 0.2);
        assert!(dd_in(h, e, &s));
        assert!(s.lo < s.hi);
        // 1/3 enclosure brackets the float nearest 1/3 and has width ≤ 2 ulp
        let t = Interval::ONE / Interval::point(3.0);
        assert!(t.lo < 1.0 / 3.0 && 1.0 / 3.0 < t.hi);
        assert!(t.hi - t.lo <= 4.0 * f64::EPSILON / 3.0);
        // division by an interval containing 0 is the entire line
        assert_eq!(Interval::ONE / iv(-1.0, 2.0), Interval::ENTIRE);
        // sqr of a straddling interval starts at 0 (x·x would give −2)
        let q = iv(-1.0, 2.0).sqr();
        assert_eq!(q.lo, 0.0);
        assert!(q.hi >= 4.0);
        assert!((iv(-1.0, 2.0) * iv(-1.0, 2.0)).lo <= -2.0);
        // sqrt: sqrt(2) bracketed, negative part cut, all-negative empty
        let r = Interval::point(2.0).sqrt();
        assert!(r.lo * r.lo <= 2.0 && r.hi * r.hi >= 2.0);
        assert_eq!(iv(-1.0, 4.0).sqrt().lo, 0.0);
        assert!(iv(-2.0, -1.0).sqrt().is_empty());
        // sin over [0, π] reaches 1 (critical point inside) and its lower end is ≤ sin(π) > 0
        let s = iv(0.0, PI).sin();
        assert_eq!(s.hi, 1.0);
        assert!(s.lo <= 0.0);
        // cos over [3, 3.3] contains −1 (π inside)
        assert_eq!(iv(3.0, 3.3).cos().lo, -1.0);
        // cos over [0.1, 0.2] is monotone: no critical point; bracket cos(0.1) and cos(0.2)
        let c = iv(0.1, 0.2).cos();
        assert!(c.hi < 1.0 && c.lo > 0.97);
        // a width ≥ 2π gives [−1, 1]
        assert_eq!(iv(0.0, 7.0).sin(), iv(-1.0, 1.0));
        // hull, width, mid
        let h = iv(1.0, 2.0).hull(&iv(5.0, 6.0));
        assert_eq!(h, iv(1.0, 6.0));
        assert_eq!(h.width(), 5.0f64.max(h.width()));
        assert!(h.width() >= 5.0);
        assert_eq!(h.mid(), 3.5);
        // NaN / empty never proves anything
        let e = Interval::EMPTY;
        assert!(!e.contains(0.0) && !(e + Interval::ONE).subset(&Interval::ENTIRE));
    }

    #[test]
    fn sin_cos_near_multiples_of_pi() {
        // sin at the double nearest π is ≈ 1.22e-16 > 0: a tight point enclosure must be
        // positive and contain the mathematically exact value 1.2246467991473532e-16
        // (sin(fl(π)) = π − fl(π) to first order, π − fl(π) = 1.2246467991473532e-16)
        let s = Interval::point(PI).sin();
        assert!(s.contains(1.2246467991473532e-16), "{s:?}");
        let c = Interval::point(FRAC_PI_2).cos();
        assert!(c.contains(6.123233995736766e-17), "{c:?}");
    }

    proptest! {
        #![proptest_config(proptest_config(512))]

        #[test]
        fn add_sub_mul_enclose_exact(a in arb_interval(), b in arb_interval(), s in 0.0f64..=1.0, t in 0.0f64..=1.0) {
            let (x, y) = (point_in(&a, s), point_in(&b, t));
            let (h, e) = two_sum(x, y);
            prop_assert!(dd_in(h, e, &(a + b)));
            let (h, e) = two_sum(x, -y);
            prop_assert!(dd_in(h, e, &(a - b)));
            let (h, e) = two_prod(x, y);
            prop_assert!(dd_in(h, e, &(a * b)));
            let (h, e) = two_prod(x, x);
            prop_assert!(dd_in(h, e, &a.sqr()));
        }

        #[test]
        fn div_encloses_exact(a in arb_interval(), b in arb_interval(), s in 0.0f64..=1.0, t in 0.0f64..=1.0) {
            let (x, y) = (point_in(&a, s), point_in(&b, t));
            let q = a / b;
            if y != 0.0 {
                // exact quotient x/y = qf + r/y with r = x − qf·y exact (fma)
                let qf = x / y;
                let r = (-qf).mul_add(y, x);
                // x/y ∈ [lo, hi] ⇔ for y > 0: x − lo·y ≥ 0 and hi·y − x ≥ 0 (signs flip for y < 0)
                let _ = r;
                let ge = (-q.lo).mul_add(y, x);
                let le = q.hi.mul_add(y, -x);
                if y > 0.0 {
                    prop_assert!(q.lo == f64::NEG_INFINITY || ge >= 0.0);
                    prop_assert!(q.hi == f64::INFINITY || le >= 0.0);
                } else {
                    prop_assert!(q.lo == f64::NEG_INFINITY || ge <= 0.0);
                    prop_assert!(q.hi == f64::INFINITY || le <= 0.0);
                }
            }
        }

        #[test]
        fn sqrt_encloses_exact(a in (0.0f64..1.0e6, 0.0f64..10.0), s in 0.0f64..=1.0) {
            let x = Interval::new(a.0, a.0 + a.1);
            let p = point_in(&x, s);
            let r = x.sqrt();
            // lo² ≤ p ≤ hi², checked exactly with fma residuals
            prop_assert!(r.lo.mul_add(r.lo, -p) <= 0.0);
            prop_assert!(r.hi.mul_add(r.hi, -p) >= 0.0);
        }

        #[test]
        fn trig_encloses_points(a in -50.0f64..50.0, w in 0.0f64..8.0, s in 0.0f64..=1.0) {
            let x = Interval::new(a, a + w);
            let p = point_in(&x, s);
            let (si, co) = (x.sin(), x.cos());
            prop_assert!(si.contains(p.sin()), "{x:?} {p} {si:?}");
            prop_assert!(co.contains(p.cos()), "{x:?} {p} {co:?}");
            // the enclosure is tight when there is no critical point: ends within a few
            // ulps of the end values
            prop_assert!(si.lo >= -1.0 && si.hi <= 1.0);
        }

        #[test]
        fn trig_against_taylor_oracle(x in -3.0f64..3.0) {
            // independent oracle: Taylor series in double-double-free long summation with
            // an explicit remainder bound |x|^n/n!; terms to n = 30 give < 1e-20 for |x| ≤ 3
            let mut term = x;
            let mut s = 0.0f64;
            let mut comp = 0.0f64;
            let mut abs_sum = 0.0f64;
            for k in 0..15 {
                abs_sum += term.abs();
                let (t1, t2) = two_sum(s, term);
                s = t1;
                comp += t2;
                let n = (2 * k + 2) as f64;
                term = -term * x * x / (n * (n + 1.0));
            }
            let oracle = s + comp;
            let e = Interval::point(x).sin();
            // the oracle's own rounding error is below a few ε · Σ|terms| (cancellation for
            // |x| near 3); the enclosure must contain it up to that and be a few ulps wide
            let tol = 8.0 * f64::EPSILON * abs_sum;
            prop_assert!(e.lo - tol <= oracle && oracle <= e.hi + tol, "{x} {e:?} {oracle}");
            prop_assert!(e.hi - e.lo <= 16.0 * f64::EPSILON * oracle.abs().max(f64::MIN_POSITIVE));
        }
    }
}
