//! Four f64 lanes in one AVX2 register ([`F4`]), for kernels that evaluate four poses at
//! once (SIMD across poses), and the lane twins of scalar kernels:
//! [`sin_cos4`] / [`rotation_zyx4`] of [`crate::geometry::sin_cos`] /
//! [`crate::geometry::rotation_zyx`], [`det6_4`] of [`crate::small::det6`].
//!
//! The rule: a lane does exactly the IEEE operations (add, sub, mul, div, sqrt, compare,
//! select, sign flip; no FMA) the scalar twin does on the same inputs, in the same order,
//! so each lane is bitwise the scalar result, and a lane never depends on its
//! neighbours. Branches of the scalar code become per-lane selects (both sides computed;
//! the unused side may hold garbage, NaN or ∞, which is discarded).
//!
//! An [`F4`] can only be made by the `#[target_feature(enable = "avx2")]` constructors,
//! so holding one proves the CPU has AVX2 (callers check [`crate::small::has_avx2`]);
//! its operators are plain inlined functions around the intrinsics.

#![cfg(target_arch = "x86_64")]

use crate::geometry::{COS_P, FRAC_2_PI, PIO2, ROUND_MAGIC, SIN_COS_MAX, SIN_COS_NO_REDUCTION, SIN_COS_TINY, SIN_P};
use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Four f64 lanes (lane k = element k of [`F4::to_array`]).
#[derive(Debug, Clone, Copy)]
#[repr(transparent)]
pub struct F4(__m256d);

/// A per-lane condition (all bits set where true), the result of a comparison.
#[derive(Debug, Clone, Copy)]
#[repr(transparent)]
pub struct M4(__m256d);

impl F4 {
    /// All four lanes `v`.
    ///
    /// # Safety
    /// The CPU must support AVX2 (safe to call from AVX2 code).
    #[target_feature(enable = "avx2")]
    #[inline]
    pub fn splat(v: f64) -> F4 {
        F4(_mm256_set1_pd(v))
    }
    /// Lanes from an array.
    ///
    /// # Safety
    /// The CPU must support AVX2 (safe to call from AVX2 code).
    #[target_feature(enable = "avx2")]
    #[inline]
    pub fn new(v: [f64; 4]) -> F4 {
        F4(_mm256_set_pd(v[3], v[2], v[1], v[0]))
    }
    /// All four lanes `v`, from a value that proves AVX2 (for code without the feature).
    #[inline(always)]
    pub fn splat_like(self, v: f64) -> F4 {
        self.c(v)
    }
    /// Another constant, from a value that proves AVX2 (for helpers without the feature).
    #[inline(always)]
    fn c(self, v: f64) -> F4 {
        // SAFETY: an F4 exists, so AVX2 is available
        F4(unsafe { _mm256_set1_pd(v) })
    }
    /// The register itself (for kernels written on the raw intrinsics).
    #[inline(always)]
    pub fn raw(self) -> __m256d {
        self.0
    }
    /// The lanes.
    #[inline(always)]
    pub fn to_array(self) -> [f64; 4] {
        let mut out = [0.0; 4];
        // SAFETY: AVX2 (an F4 exists); `out` holds 4 f64
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
        out
    }
    /// `|x|` (the sign bit cleared, as `f64::abs`).
    #[inline(always)]
    pub fn abs(self) -> F4 {
        // SAFETY: AVX2 (an F4 exists)
        F4(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
    }
    /// `√x` (IEEE, correctly rounded as `f64::sqrt`).
    #[inline(always)]
    pub fn sqrt(self) -> F4 {
        // SAFETY: AVX2 (an F4 exists)
        F4(unsafe { _mm256_sqrt_pd(self.0) })
    }
    /// The sign bit flipped where `m` (as `-x`, also on NaN).
    #[inline(always)]
    pub fn neg_where(self, m: M4) -> F4 {
        // SAFETY: AVX2 (an F4 exists)
        F4(unsafe { _mm256_xor_pd(self.0, _mm256_and_pd(m.0, _mm256_set1_pd(-0.0))) })
    }
    /// `self > o` per lane (false with a NaN, as `>`).
    #[inline(always)]
    pub fn gt(self, o: F4) -> M4 {
        // SAFETY: AVX2 (an F4 exists)
        M4(unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0) })
    }
    /// `self < o` per lane.
    #[inline(always)]
    pub fn lt(self, o: F4) -> M4 {
        // SAFETY: AVX2 (an F4 exists)
        M4(unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0) })
    }
    /// `self <= o` per lane.
    #[inline(always)]
    pub fn le(self, o: F4) -> M4 {
        // SAFETY: AVX2 (an F4 exists)
        M4(unsafe { _mm256_cmp_pd::<_CMP_LE_OQ>(self.0, o.0) })
    }
    /// `self == o` per lane (`0 == −0`; false with a NaN, as `==`).
    #[inline(always)]
    pub fn eq(self, o: F4) -> M4 {
        // SAFETY: AVX2 (an F4 exists)
        M4(unsafe { _mm256_cmp_pd::<_CMP_EQ_OQ>(self.0, o.0) })
    }
}

impl M4 {
    /// `if m { a } else { b }` per lane.
    #[inline(always)]
    pub fn select(self, a: F4, b: F4) -> F4 {
        // SAFETY: AVX2 (an M4 exists)
        F4(unsafe { _mm256_blendv_pd(b.0, a.0, self.0) })
    }
    /// Both conditions.
    #[inline(always)]
    pub fn and(self, o: M4) -> M4 {
        // SAFETY: AVX2 (an M4 exists)
        M4(unsafe { _mm256_and_pd(self.0, o.0) })
    }
    /// Either condition.
    #[inline(always)]
    pub fn or(self, o: M4) -> M4 {
        // SAFETY: AVX2 (an M4 exists)
        M4(unsafe { _mm256_or_pd(self.0, o.0) })
    }
    /// Bit k set when lane k is true.
    #[inline(always)]
    pub fn bits(self) -> u32 {
        // SAFETY: AVX2 (an M4 exists)
        unsafe { _mm256_movemask_pd(self.0) as u32 }
    }
}

macro_rules! binop {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl $tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, o: F4) -> F4 {
                // SAFETY: AVX2 (an F4 exists)
                F4(unsafe { $intr(self.0, o.0) })
            }
        }
    };
}
/// `−x` (the sign bit flipped, as scalar negation).
impl Neg for F4 {
    type Output = F4;
    #[inline(always)]
    fn neg(self) -> F4 {
        // SAFETY: AVX2 (an F4 exists)
        F4(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
    }
}

binop!(Add, add, _mm256_add_pd);
binop!(Sub, sub, _mm256_sub_pd);
binop!(Mul, mul, _mm256_mul_pd);
binop!(Div, div, _mm256_div_pd);

/// `(sin x, cos x)` per lane, bitwise [`crate::geometry::sin_cos`] of each lane: its
/// reduction and polynomials in lanes where every |x| ≤ [`SIN_COS_MAX`], else the scalar
/// function lane by lane.
#[inline(always)]
pub fn sin_cos4(x: F4) -> (F4, F4) {
    if x.abs().le(x.c(SIN_COS_MAX)).bits() != 0b1111 {
        let v = x.to_array();
        let sc = v.map(crate::geometry::sin_cos);
        // SAFETY: AVX2 (an F4 exists)
        return unsafe { (F4::new(sc.map(|p| p.0)), F4::new(sc.map(|p| p.1))) };
    }
    if x.abs().lt(x.c(SIN_COS_NO_REDUCTION)).bits() == 0b1111 {
        // k = 0 in every lane (as the scalar shortcut): hi = x, lo = +0, no quadrant
        let (s, c) = kernel4(x, x.c(0.0));
        let tiny = x.abs().lt(x.c(SIN_COS_TINY));
        return (tiny.select(x, s), tiny.select(x.c(1.0), c));
    }
    let t = x * x.c(FRAC_2_PI) + x.c(ROUND_MAGIC);
    let k = t - x.c(ROUND_MAGIC);
    // the operations of geometry::sin_cos, one for one
    let (h, l) = two_diff(x - k * x.c(PIO2[0]), k * x.c(PIO2[1]));
    let (h, e) = two_diff(h, k * x.c(PIO2[2]));
    let l = l + e;
    let (h, e) = two_diff(h, k * x.c(PIO2[3]));
    let l = l + e;
    let hi = h + l;
    let lo = l - (hi - h);
    let (s, c) = kernel4(hi, lo);
    let tiny = x.abs().lt(x.c(SIN_COS_TINY));
    let (s, c) = (tiny.select(x, s), tiny.select(x.c(1.0), c));
    // quadrant: swap when bit 0 of k, sin negated when bit 1 of k, cos when bit 1 of
    // k + 1 (the low bits of t are k's); select and sign flip read only the sign bit, so
    // the shifted integers serve as conditions
    // SAFETY: AVX2 (an F4 exists)
    unsafe {
        let qi = _mm256_castpd_si256(t.0);
        let swap = M4(_mm256_castsi256_pd(_mm256_slli_epi64::<63>(qi)));
        let sin_neg = M4(_mm256_castsi256_pd(_mm256_slli_epi64::<62>(qi)));
        let cos_neg = M4(_mm256_castsi256_pd(_mm256_slli_epi64::<62>(_mm256_add_epi64(qi, _mm256_set1_epi64x(1)))));
        (swap.select(c, s).neg_where(sin_neg), swap.select(s, c).neg_where(cos_neg))
    }
}

/// `(sin r, cos r)` of `r = hi + lo` per lane (the polynomials of `geometry::sin_cos`).
#[inline(always)]
fn kernel4(hi: F4, lo: F4) -> (F4, F4) {
    let x = hi;
    let z = hi * hi;
    let w = z * z;
    let p = |i: usize| x.c(SIN_P[i]);
    let sr = (p(1) + z * (p(2) + z * p(3))) + (z * w) * (p(4) + z * p(5));
    let v = z * hi;
    let s = hi - ((z * (x.c(0.5) * lo - v * sr) - lo) - v * p(0));
    let q = |i: usize| x.c(COS_P[i]);
    let cr = z * (q(0) + z * (q(1) + z * q(2))) + (w * w) * (q(3) + z * (q(4) + z * q(5)));
    let hz = x.c(0.5) * z;
    let one = x.c(1.0);
    let w1 = one - hz;
    let c = w1 + (((one - w1) - hz) + (z * cr - hi * lo));
    (s, c)
}

/// `a − b = s + e` exactly (the two-sum of `geometry::sin_cos`).
#[inline(always)]
fn two_diff(a: F4, b: F4) -> (F4, F4) {
    let s = a - b;
    let bb = s - a;
    (s, (a - (s - bb)) - (b + bb))
}

/// [`crate::geometry::rotation_zyx`] of each lane: `R[i][j]`, bitwise the scalar matrix.
#[inline(always)]
pub fn rotation_zyx4(alpha: F4, beta: F4, gamma: F4) -> [[F4; 3]; 3] {
    let (sa, ca) = sin_cos4(alpha);
    let (sb, cb) = sin_cos4(beta);
    let (sg, cg) = sin_cos4(gamma);
    [
        [ca * cb, ca * sb * sg - sa * cg, ca * sb * cg + sa * sg],
        [sa * cb, sa * sb * sg + ca * cg, sa * sb * cg - ca * sg],
        [-sb, cb * sg, cb * cg],
    ]
}

/// One elimination step of [`det6_4`]: [`crate::small`]'s `lu_reduce` per lane (first
/// largest |a_i0| as pivot, the rows selected per lane). Returns `(|pivot|, pivot,
/// swapped, complement)`.
#[inline(always)]
fn lu_reduce4<const N: usize, const N1: usize>(a: &[[F4; N]; N]) -> (F4, F4, M4, [[F4; N1]; N1]) {
    let c = a[0][0];
    let mut best = a[0][0].abs();
    let mut p = c.c(0.0);
    for (i, row) in a.iter().enumerate().skip(1) {
        let v = row[0].abs();
        let m = v.gt(best);
        best = m.select(v, best);
        p = m.select(c.c(i as f64), p);
    }
    let is: [M4; N] = std::array::from_fn(|i| p.eq(c.c(i as f64)));
    let mut pr = a[0];
    for i in 1..N {
        for j in 0..N {
            pr[j] = is[i].select(a[i][j], pr[j]);
        }
    }
    let piv = pr[0];
    let mut s = [[c; N1]; N1];
    for i in 1..N {
        // after the swap of rows 0 and p, row i is the old row 0 when i == p
        let f = is[i].select(a[0][0], a[i][0]) / piv;
        for j in 1..N {
            let rij = is[i].select(a[0][j], a[i][j]);
            s[i - 1][j - 1] = rij - f * pr[j];
        }
    }
    (best, piv, p.gt(c.c(0.0)), s)
}

/// [`crate::small::det6`] of each lane (the same pivots, per lane, and operations):
/// bitwise the scalar determinant, also for ties, zero pivot columns, signed zeros,
/// subnormals, infinities and NaN.
#[inline(always)]
pub fn det6_4(a: [[F4; 6]; 6]) -> F4 {
    let mut det = a[0][0].c(1.0);
    let mut zero = a[0][0].c(0.0).gt(a[0][0].c(0.0)); // all false
    macro_rules! step {
        ($m:expr, $n:literal, $n1:literal) => {{
            let (best, piv, swapped, s) = lu_reduce4::<$n, $n1>(&$m);
            zero = zero.or(best.eq(best.c(0.0)));
            det = det.neg_where(swapped) * piv;
            s
        }};
    }
    let a5 = step!(a, 6, 5);
    let a4 = step!(a5, 5, 4);
    let a3 = step!(a4, 4, 3);
    let a2 = step!(a3, 3, 2);
    let a1 = step!(a2, 2, 1);
    let a0 = a1[0][0];
    zero = zero.or(a0.abs().eq(a0.c(0.0)));
    zero.select(a0.c(0.0), det * a0)
}

/// `[[a0 b0 c0 d0], [a1 b1 c1 d1], …]`: the 4 × 4 transpose of four lanes vectors.
#[inline(always)]
fn transpose4(a: F4, b: F4, c: F4, d: F4) -> [F4; 4] {
    // SAFETY: AVX2 (an F4 exists)
    unsafe {
        let t0 = _mm256_unpacklo_pd(a.0, b.0);
        let t1 = _mm256_unpackhi_pd(a.0, b.0);
        let t2 = _mm256_unpacklo_pd(c.0, d.0);
        let t3 = _mm256_unpackhi_pd(c.0, d.0);
        [
            F4(_mm256_permute2f128_pd::<0x20>(t0, t2)),
            F4(_mm256_permute2f128_pd::<0x20>(t1, t3)),
            F4(_mm256_permute2f128_pd::<0x31>(t0, t2)),
            F4(_mm256_permute2f128_pd::<0x31>(t1, t3)),
        ]
    }
}

/// Four row-major 4-vectors (`s[4k..4k + 4]` = row k) as four lane vectors: element j
/// of the result holds `s[j]`, `s[4 + j]`, `s[8 + j]`, `s[12 + j]` (loads and shuffles
/// only, so the lanes carry the input bits).
///
/// # Safety
/// The CPU must support AVX2 (safe to call from AVX2 code).
#[target_feature(enable = "avx2")]
#[inline]
pub fn rows4_to_lanes(s: &[f64; 16]) -> [F4; 4] {
    // SAFETY: AVX2 (this function's feature); each load reads inside `s` (16 values)
    unsafe {
        let ld = |i: usize| F4(_mm256_loadu_pd(s.as_ptr().add(i)));
        transpose4(ld(0), ld(4), ld(8), ld(12))
    }
}

/// Four row-major 6-vectors (`s[6k..6k + 6]` = row k) as six lane vectors: element j
/// of the result holds `s[j]`, `s[6 + j]`, `s[12 + j]`, `s[18 + j]` (loads and shuffles
/// only, so the lanes carry the input bits).
///
/// # Safety
/// The CPU must support AVX2 (safe to call from AVX2 code).
#[target_feature(enable = "avx2")]
#[inline]
pub fn rows6_to_lanes(s: &[f64; 24]) -> [F4; 6] {
    // SAFETY: AVX2 (this function's feature); each load reads inside `s` (24 values)
    unsafe {
        let ld = |i: usize| F4(_mm256_loadu_pd(s.as_ptr().add(i)));
        let [c0, c1, c2, c3] = transpose4(ld(0), ld(6), ld(12), ld(18));
        let ld2 = |i: usize| _mm_loadu_pd(s.as_ptr().add(i));
        let a = _mm256_set_m128d(ld2(16), ld2(4)); // rows 0 and 2, elements 4 and 5
        let b = _mm256_set_m128d(ld2(22), ld2(10)); // rows 1 and 3
        [c0, c1, c2, c3, F4(_mm256_unpacklo_pd(a, b)), F4(_mm256_unpackhi_pd(a, b))]
    }
}

/// Write lane k of `v[j]` to `out[k · stride + offset + j]` (four rows of a row-major
/// output, `W` values each): 4 × 4 transposes, then pairs, then single values.
/// `out` must hold `3 · stride + offset + W` values at least (else nothing is written;
/// the callers' sizes are checked by the row driver).
#[inline(always)]
pub fn scatter_rows<const W: usize>(v: &[F4; W], out: &mut [f64], stride: usize, offset: usize) {
    if out.len() < 3 * stride + offset + W {
        return;
    }
    let mut j = 0;
    while j + 4 <= W {
        let t = transpose4(v[j], v[j + 1], v[j + 2], v[j + 3]);
        for (k, tk) in t.iter().enumerate() {
            let dst = &mut out[k * stride + offset + j..k * stride + offset + j + 4];
            // SAFETY: AVX2 (an F4 exists); `dst` holds 4 values
            unsafe { _mm256_storeu_pd(dst.as_mut_ptr(), tk.0) };
        }
        j += 4;
    }
    if j + 2 <= W {
        // SAFETY: AVX2 (an F4 exists); each destination holds 2 values
        unsafe {
            let lo = _mm256_unpacklo_pd(v[j].0, v[j + 1].0); // lanes 0 and 2
            let hi = _mm256_unpackhi_pd(v[j].0, v[j + 1].0); // lanes 1 and 3
            let parts = [
                _mm256_castpd256_pd128(lo),
                _mm256_castpd256_pd128(hi),
                _mm256_extractf128_pd::<1>(lo),
                _mm256_extractf128_pd::<1>(hi),
            ];
            for (k, pk) in parts.iter().enumerate() {
                let dst = &mut out[k * stride + offset + j..k * stride + offset + j + 2];
                _mm_storeu_pd(dst.as_mut_ptr(), *pk);
            }
        }
        j += 2;
    }
    if j < W {
        for (k, x) in v[j].to_array().iter().enumerate() {
            out[k * stride + offset + j] = *x;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::sin_cos;

    fn quads(v: &[f64]) -> impl Iterator<Item = [f64; 4]> + '_ {
        // every value in every lane position
        (0..v.len()).map(move |i| std::array::from_fn(|k| v[(i + 7 * k) % v.len()]))
    }

    #[test]
    fn sin_cos4_is_bitwise_the_scalar_sin_cos() {
        if !crate::small::has_avx2() {
            return;
        }
        let v = crate::geometry::sin_cos_tests::hard_angles();
        for q in quads(&v) {
            // SAFETY: AVX2 checked above
            let (s, c) = sin_cos4(unsafe { F4::new(q) });
            for k in 0..4 {
                let (ws, wc) = sin_cos(q[k]);
                assert_eq!(s.to_array()[k].to_bits(), ws.to_bits(), "sin {}", q[k]);
                assert_eq!(c.to_array()[k].to_bits(), wc.to_bits(), "cos {}", q[k]);
            }
        }
    }

    #[test]
    fn rotation4_is_bitwise_the_scalar_rotation() {
        if !crate::small::has_avx2() {
            return;
        }
        let v = crate::geometry::sin_cos_tests::hard_angles();
        for (i, a) in quads(&v).enumerate().step_by(3) {
            let b: [f64; 4] = std::array::from_fn(|k| v[(i * 5 + 3 * k + 1) % v.len()]);
            let g: [f64; 4] = std::array::from_fn(|k| v[(i * 11 + k + 2) % v.len()]);
            // SAFETY: AVX2 checked above
            let r = rotation_zyx4(unsafe { F4::new(a) }, unsafe { F4::new(b) }, unsafe { F4::new(g) });
            for k in 0..4 {
                let w = crate::geometry::rotation_zyx(a[k], b[k], g[k]);
                for (row, wr) in r.iter().zip(0..3) {
                    for (x, wc) in row.iter().zip(0..3) {
                        assert_eq!(x.to_array()[k].to_bits(), w[(wr, wc)].to_bits());
                    }
                }
            }
        }
    }

    #[test]
    fn det6_4_is_bitwise_det6_on_ties_zero_columns_and_non_finite_entries() {
        if !crate::small::has_avx2() {
            return;
        }
        let ms = crate::small::tests::hard_matrices();
        for (i, _) in ms.iter().enumerate() {
            // four different matrices per call, each in every lane position over the loop
            let four: [[[f64; 6]; 6]; 4] = std::array::from_fn(|k| ms[(i + 997 * k) % ms.len()]);
            // SAFETY: AVX2 checked above
            let a: [[F4; 6]; 6] = std::array::from_fn(|r| std::array::from_fn(|c| unsafe { F4::new(std::array::from_fn(|k| four[k][r][c])) }));
            let d = det6_4(a).to_array();
            for k in 0..4 {
                assert_eq!(d[k].to_bits(), crate::small::det6(four[k]).to_bits(), "{:?}", four[k]);
            }
        }
    }

    #[test]
    fn rows6_to_lanes_puts_row_k_element_j_in_lane_k_of_vector_j() {
        if !crate::small::has_avx2() {
            return;
        }
        // distinct values with unusual bits (signed zero, NaN payload, subnormal)
        let mut s: [f64; 24] = std::array::from_fn(|i| 1.5 + i as f64);
        s[7] = -0.0;
        s[16] = f64::from_bits(0x7ff8_0000_0000_1234);
        s[23] = 5e-324;
        // SAFETY: AVX2 checked above
        let v = unsafe { rows6_to_lanes(&s) };
        for (j, vj) in v.iter().enumerate() {
            for (k, x) in vj.to_array().iter().enumerate() {
                assert_eq!(x.to_bits(), s[6 * k + j].to_bits(), "row {k} element {j}");
            }
        }
    }

    #[test]
    fn scatter_rows_writes_lane_k_to_row_k() {
        if !crate::small::has_avx2() {
            return;
        }
        for w in [1usize, 2, 3, 5, 6, 8] {
            let stride = w + 3;
            let mut out = vec![-1.0; 3 * stride + 2 + w];
            // SAFETY: AVX2 checked above
            let v: Vec<F4> = (0..w).map(|j| unsafe { F4::new(std::array::from_fn(|k| (10 * k + j) as f64)) }).collect();
            match w {
                1 => scatter_rows::<1>(&[v[0]], &mut out, stride, 2),
                2 => scatter_rows::<2>(&[v[0], v[1]], &mut out, stride, 2),
                3 => scatter_rows::<3>(&std::array::from_fn(|j| v[j]), &mut out, stride, 2),
                5 => scatter_rows::<5>(&std::array::from_fn(|j| v[j]), &mut out, stride, 2),
                6 => scatter_rows::<6>(&std::array::from_fn(|j| v[j]), &mut out, stride, 2),
                _ => scatter_rows::<8>(&std::array::from_fn(|j| v[j]), &mut out, stride, 2),
            }
            for (i, x) in out.iter().enumerate() {
                let (k, j) = (i / stride, (i % stride).wrapping_sub(2));
                let want = if i >= 2 && j < w && k < 4 { (10 * k + j) as f64 } else { -1.0 };
                assert_eq!(*x, want, "w {w} at {i}");
            }
        }
    }
}
