//! The arithmetic of the kernels written once for one value (`f64`) and for lanes
//! ([`crate::lanes::F4`], and the LCAA's two-register `F8`): the same IEEE operations in the
//! same order (no FMA), so a lane is bitwise the scalar value; branches are selects.

#[cfg(target_arch = "x86_64")]
use crate::lanes::{M4, F4};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The operations of a generic kernel, on one value or on lanes.
pub(crate) trait Num:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// A per-pose condition.
    type M: Copy;
    /// The constant `v` (as many lanes as `self`).
    fn c(self, v: f64) -> Self;
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    fn gt(self, o: Self) -> Self::M;
    fn lt(self, o: Self) -> Self::M;
    fn le(self, o: Self) -> Self::M;
    fn sel(m: Self::M, a: Self, b: Self) -> Self;
    fn and(a: Self::M, b: Self::M) -> Self::M;
    fn any(m: Self::M) -> bool;
    /// [`crate::geometry::sin_cos`] (lanes: its bitwise twin).
    fn sin_cos(self) -> (Self, Self);
    /// `if self > o { self } else { o }`.
    #[inline(always)]
    fn max_(self, o: Self) -> Self {
        Self::sel(self.gt(o), self, o)
    }
    /// `if self < o { self } else { o }`.
    #[inline(always)]
    fn min_(self, o: Self) -> Self {
        Self::sel(self.lt(o), self, o)
    }
    /// `if self < lim { x } else { y }`.
    #[inline(always)]
    fn if_lt(self, lim: Self, x: Self, y: Self) -> Self {
        Self::sel(self.lt(lim), x, y)
    }
}

impl Num for f64 {
    type M = bool;
    #[inline(always)]
    fn c(self, v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn gt(self, o: f64) -> bool {
        self > o
    }
    #[inline(always)]
    fn lt(self, o: f64) -> bool {
        self < o
    }
    #[inline(always)]
    fn le(self, o: f64) -> bool {
        self <= o
    }
    #[inline(always)]
    fn sel(m: bool, a: f64, b: f64) -> f64 {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn and(a: bool, b: bool) -> bool {
        a & b
    }
    #[inline(always)]
    fn any(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn sin_cos(self) -> (f64, f64) {
        crate::geometry::sin_cos(self)
    }
}

#[cfg(target_arch = "x86_64")]
impl Num for F4 {
    type M = M4;
    #[inline(always)]
    fn c(self, v: f64) -> F4 {
        self.splat_like(v)
    }
    #[inline(always)]
    fn sqrt(self) -> F4 {
        F4::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> F4 {
        F4::abs(self)
    }
    #[inline(always)]
    fn gt(self, o: F4) -> M4 {
        F4::gt(self, o)
    }
    #[inline(always)]
    fn lt(self, o: F4) -> M4 {
        F4::lt(self, o)
    }
    #[inline(always)]
    fn le(self, o: F4) -> M4 {
        F4::le(self, o)
    }
    #[inline(always)]
    fn sel(m: M4, a: F4, b: F4) -> F4 {
        m.select(a, b)
    }
    #[inline(always)]
    fn and(a: M4, b: M4) -> M4 {
        a.and(b)
    }
    #[inline(always)]
    fn any(m: M4) -> bool {
        m.bits() != 0
    }
    #[inline(always)]
    fn sin_cos(self) -> (F4, F4) {
        crate::lanes::sin_cos4(self)
    }
}

/// `x · y` of 3-vectors, `x₀y₀ + x₁y₁ + x₂y₂` in that order.
#[inline(always)]
pub(crate) fn dot3<T: Num>(x: &[T; 3], y: &[T; 3]) -> T {
    x[0] * y[0] + x[1] * y[1] + x[2] * y[2]
}
