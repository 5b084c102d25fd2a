//! Small rotation helpers (nalgebra fixed-size types).

use nalgebra::{Matrix3, Vector3};

/// `R = Rz(α)·Ry(β)·Rx(γ)` (Su et al. 2001, Eq. 11), in closed form, with the sines and
/// cosines of [`sin_cos`] (the one rotation of the core: the scalar and the 4-lane
/// batched kernels give bitwise the same matrix).
#[inline]
pub fn rotation_zyx(alpha: f64, beta: f64, gamma: f64) -> Matrix3<f64> {
    let (sa, ca) = sin_cos(alpha);
    let (sb, cb) = sin_cos(beta);
    let (sg, cg) = sin_cos(gamma);
    Matrix3::new(
        ca * cb,
        ca * sb * sg - sa * cg,
        ca * sb * cg + sa * sg,
        sa * cb,
        sa * sb * sg + ca * cg,
        sa * sb * cg - ca * sg,
        -sb,
        cb * sg,
        cb * cg,
    )
}

/// Largest |x| [`sin_cos`] reduces itself (beyond: the libm `sin_cos`). Below it the
/// multiple `k` of π/2 has at most 20 bits, so `k` times each 33-bit part of π/2 is exact.
pub const SIN_COS_MAX: f64 = 1.0e6;
/// `1.5 · 2⁵²`: `(y + MAGIC) − MAGIC` rounds `|y| < 2⁵¹` to the nearest integer (ties to
/// even) with two additions, and the low bits of `y + MAGIC` are that integer's.
pub(crate) const ROUND_MAGIC: f64 = 6755399441055744.0;
/// 2/π.
pub(crate) const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
/// π/2 in four parts (fdlibm `__ieee754_rem_pio2`: `pio2_1`, `pio2_2`, `pio2_3` of 33
/// significant bits each, then `pio2_3t`): Cody–Waite reduction
/// `r = x − k (P1 + P2 + P3 + P4)` with the products `k P1..k P3` exact.
pub(crate) const PIO2: [f64; 4] = [
    f64::from_bits(0x3ff9_21fb_5440_0000),
    f64::from_bits(0x3dd0_b461_1a60_0000),
    f64::from_bits(0x3ba3_198a_2e00_0000),
    f64::from_bits(0x397b_839a_2520_49c1),
];
/// Odd minimax polynomial of sin on [−π/4, π/4] (fdlibm / musl `__sin`, `S1..S6`).
pub(crate) const SIN_P: [f64; 6] = [
    f64::from_bits(0xbfc5_5555_5555_5549),
    f64::from_bits(0x3f81_1111_1110_f8a6),
    f64::from_bits(0xbf2a_01a0_19c1_61d5),
    f64::from_bits(0x3ec7_1de3_57b1_fe7d),
    f64::from_bits(0xbe5a_e5e6_8a2b_9ceb),
    f64::from_bits(0x3de5_d93a_5acf_d57c),
];
/// Even minimax polynomial of cos on [−π/4, π/4] (fdlibm / musl `__cos`, `C1..C6`).
pub(crate) const COS_P: [f64; 6] = [
    f64::from_bits(0x3fa5_5555_5555_554c),
    f64::from_bits(0xbf56_c16c_16c1_5177),
    f64::from_bits(0x3efa_01a0_19cb_1590),
    f64::from_bits(0xbe92_7e4f_809c_52ad),
    f64::from_bits(0x3e21_ee9e_bdb4_b1c4),
    f64::from_bits(0xbda8_fae9_be88_38d4),
];
/// Below this |x| the multiple k of π/2 is 0 (|x · 2/π| < 0.5 with margin).
pub(crate) const SIN_COS_NO_REDUCTION: f64 = 0.78;

/// Below this |x| the sine is x and the cosine 1 (both correctly rounded; keeps the sign
/// of a zero argument: sin(−0) = −0).
pub(crate) const SIN_COS_TINY: f64 = 7.450_580_596_923_828e-9; // 2⁻²⁷

/// `(sin x, cos x)`, within about 1 ulp of the exact values: the fdlibm / musl method —
/// `k` = the nearest integer to `x · 2/π`, `r = x − k π/2` as a double-double `hi + lo`
/// (Cody–Waite with π/2 in four parts [`PIO2`], the products `k P1..k P3` exact for
/// |k| < 2²⁰, the differences by exact two-sums, so no cancellation near a multiple of
/// π/2 loses digits), the `__sin(hi, lo)` / `__cos(hi, lo)` polynomials on |r| ≤ π/4,
/// the quadrant by a swap and sign flips. For |x| > [`SIN_COS_MAX`] and non-finite x the
/// libm `sin_cos`. Branch-free apart from that test, so the 4-lane twin
/// ([`crate::lanes::sin_cos4`]) does the identical IEEE operations per lane: bitwise the
/// same values.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if !(x.abs() <= SIN_COS_MAX) {
        return x.sin_cos();
    }
    if x.abs() < SIN_COS_NO_REDUCTION {
        // k = 0: the reduction below gives exactly hi = x, lo = +0 (x ≠ 0) and no swap
        // or sign flip; skipping it changes no bit
        return if x.abs() < SIN_COS_TINY { (x, 1.0) } else { sin_cos_kernel(x, 0.0) };
    }
    let t = x * FRAC_2_PI + ROUND_MAGIC;
    let k = t - ROUND_MAGIC;
    let q = t.to_bits();
    let (h, l) = two_diff(x - k * PIO2[0], k * PIO2[1]);
    let (h, e) = two_diff(h, k * PIO2[2]);
    let l = l + e;
    let (h, e) = two_diff(h, k * PIO2[3]);
    let l = l + e;
    let hi = h + l;
    let lo = l - (hi - h);
    let (s, c) = sin_cos_kernel(hi, lo);
    let (s, c) = if x.abs() < SIN_COS_TINY { (x, 1.0) } else { (s, c) };
    let (a, b) = if q & 1 != 0 { (c, s) } else { (s, c) };
    let sign = 1u64 << 63;
    (f64::from_bits(a.to_bits() ^ ((q << 62) & sign)), f64::from_bits(b.to_bits() ^ ((q.wrapping_add(1) << 62) & sign)))
}

/// `a − b = s + e` exactly (Knuth's two-sum of `a` and `−b`; no condition on the sizes).
#[inline(always)]
fn two_diff(a: f64, b: f64) -> (f64, f64) {
    let s = a - b;
    let bb = s - a;
    (s, (a - (s - bb)) - (b + bb))
}

/// `(sin r, cos r)` of `r = hi + lo`, |r| ≲ π/4 (musl `__sin(hi, lo, 1)`, `__cos(hi, lo)`).
#[inline(always)]
fn sin_cos_kernel(hi: f64, lo: f64) -> (f64, f64) {
    let z = hi * hi;
    let w = z * z;
    let sr = (SIN_P[1] + z * (SIN_P[2] + z * SIN_P[3])) + (z * w) * (SIN_P[4] + z * SIN_P[5]);
    let v = z * hi;
    let s = hi - ((z * (0.5 * lo - v * sr) - lo) - v * SIN_P[0]);
    let cr = z * (COS_P[0] + z * (COS_P[1] + z * COS_P[2])) + (w * w) * (COS_P[3] + z * (COS_P[4] + z * COS_P[5]));
    let hz = 0.5 * z;
    let w1 = 1.0 - hz;
    let c = w1 + (((1.0 - w1) - hz) + (z * cr - hi * lo));
    (s, c)
}

/// Vector from a 3-slice (caller guarantees the length).
#[inline]
pub fn v3(s: &[f64]) -> Vector3<f64> {
    Vector3::new(s[0], s[1], s[2])
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn zyx_matches_product_of_elementary_rotations() {
        let (a, b, g) = (0.3, -0.7, 1.1);
        let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), a);
        let ry = nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), b);
        let rx = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), g);
        let expected = (rz * ry * rx).into_inner();
        assert_relative_eq!(rotation_zyx(a, b, g), expected, epsilon = 1e-14);
    }
}

#[cfg(test)]
pub(crate) mod sin_cos_tests {
    use super::*;

    /// Arguments that exercise every branch and quadrant of sin_cos: zeros, tiny and
    /// subnormal values, points next to multiples of π/2 (also far out), the range limit,
    /// beyond it, non-finite values, and seeded random ones on several scales.
    pub(crate) fn hard_angles() -> Vec<f64> {
        let mut v = vec![0.0, -0.0, 5e-324, -5e-324, 1e-300, 7.450580596923828e-9, 7.45058059692383e-9, 1e-8, -3e-9];
        v.extend([SIN_COS_MAX, -SIN_COS_MAX, SIN_COS_MAX * (1.0 + f64::EPSILON), 1e7, -3e15, 1e300, f64::MAX]);
        v.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
        for k in [1.0, 2.0, 3.0, 4.0, 5.0, 7.0, 100.0, 355.0, 6381.0, 12345.0, 636_619.0, -1.0, -2.0, -710.0] {
            let c = k * std::f64::consts::FRAC_PI_2;
            let mut x = c;
            for _ in 0..4 {
                x = x.next_down();
            }
            for _ in 0..9 {
                v.push(x);
                x = x.next_up();
            }
            v.push(c * 0.5); // odd multiples of π/4 (quadrant boundaries of the reduction)
        }
        let mut s = 23u64;
        for scale in [1e-3, 0.5, 1.0, 3.2, 10.0, 1e3, 1e5, 9e5] {
            for _ in 0..2000 {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                v.push(scale * (((s >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0));
            }
        }
        v
    }


    fn ulps(a: f64, b: f64) -> u64 {
        // distance in units of the last place (both finite, same sign or near zero)
        let key = |x: f64| {
            let b = x.to_bits() as i64;
            if b < 0 { i64::MIN - b } else { b }
        };
        key(a).abs_diff(key(b))
    }

    #[test]
    fn sin_cos_is_within_one_ulp_of_libm_and_exact_at_zero() {
        // libm (glibc: correctly rounded in nearly all cases) as the independent oracle
        let (mut worst_s, mut worst_c, mut equal, mut n) = (0u64, 0u64, 0usize, 0usize);
        for x in hard_angles() {
            let (s, c) = sin_cos(x);
            let (ws, wc) = x.sin_cos();
            if !x.is_finite() {
                assert!(s.is_nan() && c.is_nan());
                continue;
            }
            worst_s = worst_s.max(ulps(s, ws));
            worst_c = worst_c.max(ulps(c, wc));
            equal += usize::from(s == ws && c == wc);
            n += 1;
        }
        assert!(worst_s <= 1 && worst_c <= 1, "{worst_s} {worst_c}");
        assert!(equal * 10 >= n * 9, "{equal} of {n}"); // the musl kernels round like libm mostly
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(-0.0).0.to_bits(), (-0.0f64).to_bits());
        assert_eq!(sin_cos(std::f64::consts::FRAC_PI_2).0, 1.0);
        assert_eq!(sin_cos(std::f64::consts::PI).1, -1.0);
    }
}
