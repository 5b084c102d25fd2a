//! Single-cable models of a sagging cable (Su et al. 2001, Eqs. 4-7; Irvine 1981), in the
//! vertical plane through its two anchors.
//!
//! Plane coordinates (see `docs/derivations/catenary.md` §1): `x` horizontal, from the
//! base anchor (x = 0) towards the platform anchor (x = s ≥ 0); `z` vertical, up; the
//! platform anchor sits at `(s, h)`, `h = z_platform − z_base` (FAST: h ≈ −150 m).
//! `q` is the cable weight per (unstretched) length [N/m], `H > 0` the horizontal tension,
//! `V` the vertical force the cable exerts on the **platform** (+ up), `V_base` the vertical
//! force it exerts on the base anchor (+ up, normally < 0): `V + V_base = −q L0`.
//!
//! Everything is evaluated in cancellation-free forms (the paper's `k ch(x/k + c2) + c1`
//! cancels catastrophically for taut cables; Irvine's `(H/q)[asinh b − asinh a]` for light
//! cables), so `q = 0` is exact and the taut limit is accurate. The pure-numpy oracle is
//! `tests/reference/catenary.py`.

use crate::status::Status;

/// Below this |u| the series expansions are used.
const SMALL: f64 = 0.1;

/// Per-cable state of a single-cable computation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CableState {
    /// H > 0 and V > 0: the cable pulls the platform up towards its base anchor.
    Ok,
    /// H > 0, V ≤ 0: the catenary's lowest point lies at or before the platform end; the
    /// cable arrives from below and pulls the platform down.
    Drooping,
    /// H ≤ 0 (or no tension solution): slack.
    Slack,
    /// Inverse problem: inextensible cable shorter than its chord.
    TooShort,
    /// Inverse problem: length equal to the chord (H = ∞). Forward problem: a straight
    /// cable (q = 0, or so light that k = H/q overflows): length = chord, no finite
    /// catenary parameters.
    Taut,
    /// s = 0: vertical cable (H = 0).
    Vertical,
}

impl CableState {
    /// Name as used by the reference implementation.
    pub fn name(self) -> &'static str {
        match self {
            CableState::Ok => "ok",
            CableState::Drooping => "drooping",
            CableState::Slack => "slack",
            CableState::TooShort => "too_short",
            CableState::Taut => "taut",
            CableState::Vertical => "vertical",
        }
    }
    /// Small integer code (0..=5 in declaration order) used by the bindings.
    pub fn code(self) -> u8 {
        self as u8
    }
}

// ---------------------------------------------------------------------------------------
// stable scalar helpers
// ---------------------------------------------------------------------------------------

/// `(sinh u, cosh u)` from one `expm1` for |u| < 20 (cancellation-free for u → 0:
/// `sinh = em (1 + 1/e)/2`, `cosh = (e + 1/e)/2`, `e = 1 + em`, `em = expm1 |u|`; a few ulp,
/// like libm's own expm1-based `sinh`), libm `sinh` / `cosh` beyond (and for NaN).
#[inline]
pub fn sinh_cosh(u: f64) -> (f64, f64) {
    let a = u.abs();
    if a < 20.0 {
        let em = a.exp_m1();
        let e = 1.0 + em;
        let r = 1.0 / e;
        // em (0.5 + 0.5 r), not 0.5 em (1 + r): no underflow of a subnormal em
        let sh = em * (0.5 + 0.5 * r);
        (sh.copysign(u), 0.5 * (e + r))
    } else {
        (u.sinh(), u.cosh())
    }
}

/// `√(a² + b²)`: the plain formula where neither square can overflow or underflow to a
/// loss (within 1 ulp of libm `hypot`), libm `hypot` otherwise (huge, tiny, ∞, NaN).
#[inline]
pub fn hyp(a: f64, b: f64) -> f64 {
    let (x, y) = (a.abs(), b.abs());
    let mx = if x > y { x } else { y };
    if mx > 1e-150 && mx < 1e150 {
        (a * a + b * b).sqrt()
    } else {
        a.hypot(b)
    }
}

/// sinh(u)/u, = 1 at u = 0.
#[inline]
pub fn shc(u: f64) -> f64 {
    if u == 0.0 {
        1.0
    } else {
        u.sinh() / u
    }
}

/// (sinh(u)/u − 1)/u = u/6 + u³/120 + … (odd).
#[inline]
pub fn shc_m1_over_u(u: f64) -> f64 {
    if u.abs() < SMALL {
        let u2 = u * u;
        u * (1.0 / 6.0 + u2 * (1.0 / 120.0 + u2 * (1.0 / 5040.0 + u2 * (1.0 / 362880.0 + u2 / 39916800.0))))
    } else {
        (u.sinh() / u - 1.0) / u
    }
}

/// u coth(u), = 1 at u = 0.
#[inline]
pub fn ucoth(u: f64) -> f64 {
    if u == 0.0 {
        1.0
    } else {
        u / u.tanh()
    }
}

/// coth(u) − 1/u = u/3 − u³/45 + … (= d/du log(sinh(u)/u)).
#[inline]
pub fn coth_minus_inv(u: f64) -> f64 {
    if u.abs() < SMALL {
        let u2 = u * u;
        u * (1.0 / 3.0
            + u2 * (-1.0 / 45.0
                + u2 * (2.0 / 945.0 + u2 * (-1.0 / 4725.0 + u2 * (2.0 / 93555.0 - u2 * 1382.0 / 638512875.0)))))
    } else {
        1.0 / u.tanh() - 1.0 / u
    }
}

/// log(sinh(u)/u) for u ≥ 0, stable at both ends.
#[inline]
pub fn log_shc(u: f64) -> f64 {
    if u < SMALL {
        let u2 = u * u;
        u2 * (1.0 / 6.0
            + u2 * (-1.0 / 180.0
                + u2 * (1.0 / 2835.0 + u2 * (-1.0 / 37800.0 + u2 * (1.0 / 467775.0 - u2 * 691.0 / 3831077250.0)))))
    } else if u < 30.0 {
        (u.sinh() / u).ln()
    } else {
        u - (2.0 * u).ln() + (-(-2.0 * u).exp()).ln_1p()
    }
}

/// u cosh(u) − sinh(u) = u³/3 + u⁵/30 + … (odd).
#[inline]
pub fn ucosh_minus_sinh(u: f64) -> f64 {
    if u.abs() < SMALL {
        let u2 = u * u;
        u * u2 * (1.0 / 3.0 + u2 * (1.0 / 30.0 + u2 * (1.0 / 840.0 + u2 * (1.0 / 45360.0 + u2 / 3991680.0))))
    } else {
        u * u.cosh() - u.sinh()
    }
}

/// asinh(w)/w, = 1 at w = 0.
#[inline]
pub fn asinhc(w: f64) -> f64 {
    if w == 0.0 {
        1.0
    } else {
        w.asinh() / w
    }
}

/// Divided differences over `[a, b = a + d]` (d ≥ 0) used by the elastic catenary:
/// `(R1, R2, R3, R4, RG)` with `R1 = (asinh b − asinh a)/d`, `R2 = (√(1+b²) − √(1+a²))/d`,
/// `R3 = (g(b) − g(a))/d` (g(t) = t/√(1+t²)), `R4 = (1/√(1+a²) − 1/√(1+b²))/d`,
/// `RG = (G(b) − G(a))/d` (G(t) = t√(1+t²) + asinh t), all without cancellation (limits at
/// d = 0 included).
pub fn ratios(a: f64, d: f64) -> (f64, f64, f64, f64, f64) {
    let b = a + d;
    let sa = (1.0 + a * a).sqrt();
    let sb = (1.0 + b * b).sqrt();
    let same = a >= 0.0 || b <= 0.0;
    if d == 0.0 {
        let r1 = 1.0 / sa;
        let r2 = a / sa;
        let r3 = 1.0 / (sa * sa * sa);
        let r4 = r2 / (sa * sa);
        let rg = (1.0 + 2.0 * a * a) / sa + r1;
        return (r1, r2, r3, r4, rg);
    }
    let r1 = if same {
        let den1 = a * sb + b * sa;
        if den1 == 0.0 {
            1.0
        } else {
            let w = d * (a + b) / den1;
            asinhc(w) * (a + b) / den1
        }
    } else {
        (b.asinh() - a.asinh()) / d
    };
    let r2 = (a + b) / (sa + sb);
    let nd = if same {
        let den3 = b * sa + a * sb;
        if den3 == 0.0 {
            1.0
        } else {
            (a + b) / den3
        }
    } else {
        (b * sa - a * sb) / d
    };
    let r3 = nd / (sa * sb);
    let r4 = r2 / (sa * sb);
    let p = if same {
        let denp = b * sb + a * sa;
        if denp == 0.0 {
            1.0
        } else {
            (a + b) * (1.0 + a * a + b * b) / denp
        }
    } else {
        (b * sb - a * sa) / d
    };
    (r1, r2, r3, r4, p + r1)
}

/// Error-free square: `a·a = p + e` exactly.
#[inline]
fn two_sq(a: f64) -> (f64, f64) {
    let p = a * a;
    (p, a.mul_add(a, -p))
}

#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `L² − s² − h²` with compensated arithmetic (accurate when tiny compared with L²).
pub fn sq_diff(l: f64, s: f64, h: f64) -> f64 {
    let (mut acc, mut err) = two_sq(l);
    for x in [s, h] {
        let (p, e) = two_sq(x);
        let (s2, e2) = two_sum(acc, -p);
        acc = s2;
        err = err - e + e2;
    }
    acc + err
}

// ---------------------------------------------------------------------------------------
// inextensible catenary (Su et al. Eqs. 4-7)
// ---------------------------------------------------------------------------------------

/// One inextensible catenary cable through (0, 0) and (s, h) (Su et al. Eqs. 5-7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Catenary {
    /// Horizontal span s [m].
    pub s: f64,
    /// Height difference h = z_platform − z_base [m].
    pub h: f64,
    /// Horizontal tension H [N].
    pub big_h: f64,
    /// Weight per length q [N/m].
    pub q: f64,
    /// k = H/q [m] (∞ for q = 0), Eq. (5).
    pub k: f64,
    /// Constant c1 of Eq. (5)-(6) (NaN for q = 0).
    pub c1: f64,
    /// Constant c2 of Eq. (5)-(6) (NaN for q = 0).
    pub c2: f64,
    /// u = q s/(2H).
    pub u: f64,
    /// Mid-span parameter m = c2 + u, `sh m = h/(s sh(u)/u)`.
    pub m: f64,
    /// Arc length S (Eq. 7) [m].
    pub length: f64,
    /// Chord √(s² + h²) [m].
    pub chord: f64,
    /// dz/dx at the base anchor.
    pub slope_base: f64,
    /// dz/dx at the platform anchor.
    pub slope_platform: f64,
    /// Vertical force on the platform (+ up) [N].
    pub v: f64,
    /// Vertical force on the base anchor (+ up) [N].
    pub v_base: f64,
    /// Tension magnitude at the platform end [N].
    pub t_platform: f64,
    /// Tension magnitude at the base end [N].
    pub t_base: f64,
    /// Maximum vertical distance below the chord [m], at `x_sag`.
    pub sag: f64,
    /// Where the tangent is parallel to the chord [m].
    pub x_sag: f64,
    /// Lowest point of the (extended) catenary (may lie outside [0, s]).
    pub x_low: f64,
    pub z_low: f64,
    /// Horizontal position of the cable's centre of gravity [m].
    pub x_centroid: f64,
    /// Part of the cable weight carried by the platform (paper Eq. 3): `V = −H h/s − share`.
    pub platform_share: f64,
    /// Cable state.
    pub state: CableState,
}

impl Catenary {
    /// This catenary reported with its `dV/dH` = `dv` ([`catenary_dv_dh`] at its point).
    /// Where the derivative itself lies beyond the float range (a cable so heavy against
    /// its tension that `u ch u` overflows, |u| ≳ 705) while the catenary reads OK or
    /// DROOPING, there is no answer in doubles: the row becomes NaN SLACK, the rule of
    /// [`catenary_from_h`] for overflowing forces or length. A SLACK row (all NaN) reports
    /// a NaN derivative too.
    pub fn with_dv_dh(self, dv: f64) -> (Catenary, f64) {
        let Catenary { s, h, big_h, q, .. } = self;
        if self.state == CableState::Slack {
            return (self, f64::NAN);
        }
        if !dv.is_finite() && matches!(self.state, CableState::Ok | CableState::Drooping) {
            return (Catenary::nan(s, h, big_h, q, CableState::Slack), f64::NAN);
        }
        (self, dv)
    }

    fn nan(s: f64, h: f64, big_h: f64, q: f64, state: CableState) -> Self {
        let n = f64::NAN;
        Catenary {
            s,
            h,
            big_h,
            q,
            k: n,
            c1: n,
            c2: n,
            u: n,
            m: n,
            length: n,
            chord: s.hypot(h),
            slope_base: n,
            slope_platform: n,
            v: n,
            v_base: n,
            t_platform: n,
            t_base: n,
            sag: n,
            x_sag: n,
            x_low: n,
            z_low: n,
            x_centroid: n,
            platform_share: n,
            state,
        }
    }

    /// Cable height z(x) (Eq. 5) in the stable form `z = x shc(x u/s) sh(m − u + x u/s)`,
    /// equal to `k ch(x/k + c2) + c1`.
    #[inline]
    pub fn z(&self, x: f64) -> f64 {
        let t = x * self.u / self.s;
        x * shc(t) * (self.m - self.u + t).sinh()
    }
}

/// Inextensible catenary with horizontal tension `H` through (0, 0) and (s, h)
/// (Su et al. Eqs. 5-7 in closed form; `docs/derivations/catenary.md` §3):
/// `u = q s/(2H)`, `ψ = sh(u)/u`, `sh m = h/(s ψ)`, `S = √(h² + (s ψ)²)` (Eq. 7),
/// `V = −(H h/s) u coth u − q S/2`, `V_base = (H h/s) u coth u − q S/2`.
/// `q = 0` gives the straight massless cable exactly, with state `Taut` (k = ∞, no
/// finite Eq. 5-6 parameters or lowest point), as does a cable so light that those
/// parameters overflow; `q < 0` (buoyant) gives k < 0. H ≤ 0 → `Slack` (NaN results), as
/// do forces or lengths beyond the float range and a NaN q; s ≤ 0 → `Vertical` (NaN: use
/// [`catenary_from_length`]). `Ok` and `Drooping` results are finite.
pub fn catenary_from_h(s: f64, h: f64, big_h: f64, q: f64) -> Catenary {
    if !(big_h > 0.0) {
        return Catenary::nan(s, h, big_h, q, CableState::Slack);
    }
    if !(s > 0.0) {
        return Catenary::nan(s, h, big_h, q, CableState::Vertical);
    }
    let cr = core(s, h, big_h, q);
    let Core { u, dd, len, v, vb, .. } = cr;
    let m = (h / dd).asinh();
    // Eq. 5-6 parameters; z = k ch(x/k + c2) + c1 holds for either sign of q (q < 0, a
    // buoyant cable, gives k < 0); q = 0 (straight) has none: k = ±∞, c1 = c2 = NaN
    let (k, c2, c1) = if q != 0.0 {
        let k = big_h / q;
        let c2 = m - u;
        (k, c2, -k * c2.cosh())
    } else {
        (f64::INFINITY, f64::NAN, f64::NAN)
    };
    let (x_sag, sag) = sag_point(s, h, &cr, m);
    let mut c = Catenary {
        s,
        h,
        big_h,
        q,
        k,
        c1,
        c2,
        u,
        m,
        length: len,
        chord: hyp(s, h),
        slope_base: vb / big_h,
        slope_platform: -v / big_h,
        v,
        v_base: vb,
        t_platform: hyp(big_h, v),
        t_base: hyp(big_h, vb),
        sag: 0.0,
        x_sag,
        x_low: 0.0,
        z_low: 0.0,
        x_centroid: s / 2.0 + h * s / (2.0 * len) * coth_minus_inv(u),
        platform_share: 0.0,
        state: if v <= 0.0 || v.is_nan() { CableState::Drooping } else { CableState::Ok },
    };
    c.sag = sag;
    c.x_low = if u != 0.0 {
        s / 2.0 - s / (2.0 * u) * m
    } else if m == 0.0 {
        f64::NAN
    } else {
        -m.signum() * f64::INFINITY
    };
    c.z_low = if c.x_low.is_finite() { c.z(c.x_low) } else { f64::NEG_INFINITY };
    c.platform_share = q * len * c.x_centroid / s;
    // a straight cable (q = 0), or one so nearly straight that the vertex and the Eq. 5-6
    // parameters lie beyond the float range (tiny q: k = H/q, c1 = −k ch c2 overflow), is
    // taut: its length is the chord (to rounding) and it has no finite catenary
    // parameters, which OK / DROOPING promise. If the forces or the length themselves
    // overflow (spans or tensions near the float limit) there is no answer in doubles.
    let physical = [c.length, c.v, c.v_base, c.t_platform, c.t_base, c.slope_base, c.slope_platform];
    if physical.iter().any(|x| !x.is_finite()) {
        return Catenary::nan(s, h, big_h, q, CableState::Slack);
    }
    let closed_form = [c.k, c.c1, c.c2, c.x_low, c.z_low, c.sag, c.x_sag, c.x_centroid, c.platform_share];
    if closed_form.iter().any(|x| !x.is_finite()) {
        c.state = CableState::Taut;
    }
    c
}

/// The end forces, tensions, length and sag of [`catenary_from_h`] (the same values,
/// bitwise, by the same expressions) without the shape parameters the statics do not
/// report: `(V, V_base, T_platform, T_base, length, sag)`; `None` where that function
/// returns NaN (slack, vertical, or forces / length beyond the float range).
pub fn catenary_statics_outputs(s: f64, h: f64, big_h: f64, q: f64) -> Option<[f64; 6]> {
    if !(big_h > 0.0) || !(s > 0.0) {
        return None;
    }
    statics_outputs_of(s, h, big_h, &core(s, h, big_h, q))
}

/// [`catenary_statics_outputs`] from the [`Core`] a solver already evaluated at the same
/// `(s, h, H, q)` (the same values, bitwise: no second hyperbolic evaluation).
#[inline]
pub(crate) fn catenary_statics_outputs_core(s: f64, h: f64, big_h: f64, c: &Core) -> Option<[f64; 6]> {
    if !(big_h > 0.0) || !(s > 0.0) {
        return None;
    }
    statics_outputs_of(s, h, big_h, c)
}

#[inline]
fn statics_outputs_of(s: f64, h: f64, big_h: f64, c: &Core) -> Option<[f64; 6]> {
    let (v, vb, len) = (c.v, c.vb, c.len);
    let (tp, tb) = (hyp(big_h, v), hyp(big_h, vb));
    let physical = [len, v, vb, tp, tb, vb / big_h, -v / big_h];
    if physical.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let (_, sag) = sag_point(s, h, c, f64::NAN);
    Some([v, vb, tp, tb, len, sag])
}

/// The point of maximum sag below the chord and the sag there: `(x_sag, sag)`.
/// `x_sag = s/2 + k ξ`, `ξ = asinh(h/s) − asinh(h/(sψ))`, `k ξ = (s/2)(ξ/u)` (stable for
/// u → 0); `sag = (h/s) x_sag − z(x_sag)`, `z(x) = x shc(t) sh(m − u + t)`, `t = x u/s`
/// (Eq. 5). For |u|, |t| < 20 the hyperbolic functions of `m − u + t` come from those of
/// u (the core's), of t (one `expm1`) and of m (`sh m = h/(s ψ)`, `ch m = √(1 + sh² m)`):
/// no `asinh(h/(s ψ))`, no second `sinh`. `m` is that asinh if the caller has it (NaN:
/// computed here when needed).
#[inline]
fn sag_point(s: f64, h: f64, c: &Core, m: f64) -> (f64, f64) {
    let Core { u, sh, ch, psi, dd, .. } = *c;
    let xx = h / s;
    let yy = h / dd;
    let sx = (1.0 + xx * xx).sqrt();
    let sy = (1.0 + yy * yy).sqrt();
    let den = xx * sy + yy * sx;
    let fast = u.abs() < 20.0;
    // (ψ − 1)/u: the series below SMALL, else from the core's ψ
    let pm1 = if u.abs() < SMALL || !fast { shc_m1_over_u(u) } else { (psi - 1.0) / u };
    let dxy_over_u = xx * pm1 / psi;
    let w_over_u = if den != 0.0 { dxy_over_u * (xx + yy) / den } else { 0.0 };
    let xi_over_u = asinhc_fast(w_over_u * u) * w_over_u;
    let x_sag = s / 2.0 + s / 2.0 * xi_over_u;
    let t = x_sag * u / s;
    let z = if fast && t.abs() < 20.0 {
        let (sht, cht) = sinh_cosh(t);
        let shc_t = if t == 0.0 { 1.0 } else { sht / t };
        // sh(c2 + t), c2 = m − u: sh c2 = sh m ch u − ch m sh u, ch c2 = ch m ch u − sh m sh u
        let (sh2, ch2) = (yy * ch - sy * sh, sy * ch - yy * sh);
        x_sag * shc_t * (sh2 * cht + ch2 * sht)
    } else {
        let m = if m.is_nan() { yy.asinh() } else { m };
        x_sag * shc(t) * (m - u + t).sinh()
    };
    (x_sag, xx * x_sag - z)
}

/// asinh(w)/w (= 1 at w = 0) as `log1p(|w| + w²/(1 + √(1 + w²)))/|w|` (no `hypot`) where
/// w² neither overflows nor underflows; [`asinhc`] elsewhere.
#[inline]
fn asinhc_fast(w: f64) -> f64 {
    let a = w.abs();
    if a > 1e-150 && a < 1e150 {
        let a2 = a * a;
        (a + a2 / (1.0 + (1.0 + a2).sqrt())).ln_1p() / a
    } else {
        asinhc(w)
    }
}

/// dV/dH of the platform-end vertical force at fixed anchors (Newton Jacobian):
/// `dV/dH = −(h/s)/ψ² + s ψ (u ch u − sh u)/S`.
#[inline]
pub fn catenary_dv_dh(s: f64, h: f64, big_h: f64, q: f64) -> f64 {
    core(s, h, big_h, q).dv_dh(s, h)
}

/// The quantities of [`catenary_from_h`] that the statics solvers need at every
/// iterate, from one `sinh_cosh`: `u`, `sh u`, `ch u`, `ψ = sh(u)/u`, `s ψ`, the length
/// `S = √(h² + (s ψ)²)` and the vertical end forces.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Core {
    u: f64,
    sh: f64,
    ch: f64,
    psi: f64,
    dd: f64,
    len: f64,
    v: f64,
    vb: f64,
}

#[inline]
fn core(s: f64, h: f64, big_h: f64, q: f64) -> Core {
    let u = q * s / (2.0 * big_h);
    let (sh, ch) = sinh_cosh(u);
    // ψ = sh(u)/u, φ = u coth u = u ch(u)/sh(u), both 1 at u = 0
    let (psi, phi) = if u == 0.0 { (1.0, 1.0) } else { (sh / u, u * ch / sh) };
    let dd = s * psi;
    let len = hyp(h, dd);
    let hv = big_h * h / s * phi;
    let v = -hv - q * len / 2.0;
    let vb = hv - q * len / 2.0;
    Core { u, sh, ch, psi, dd, len, v, vb }
}

impl Core {
    /// `dV/dH = −(h/s)/ψ² + s ψ (u ch u − sh u)/S`.
    #[inline]
    fn dv_dh(&self, s: f64, h: f64) -> f64 {
        let u = self.u;
        let w = if u.abs() < SMALL { ucosh_minus_sinh(u) } else { u * self.ch - self.sh };
        let t = self.dd * w / self.len;
        // dd w overflows before dd w / S does (heavy cables, |u| ≳ 350): 0 < dd/S ≤ 1
        let t = if t.is_finite() { t } else { w * (self.dd / self.len) };
        -(h / s) / (self.psi * self.psi) + t
    }

    /// The finiteness test of [`catenary_from_h`] on the physical outputs (length, end
    /// forces, tensions, slopes): false → that function reports `Slack` with NaN.
    #[inline]
    fn physical(&self, big_h: f64) -> bool {
        let (v, vb) = (self.v, self.vb);
        // every entry is surely finite (the common case, no hypot) ...
        let (av, avb) = (v.abs(), vb.abs());
        if self.len < 1e300 && big_h > 1e-150 && big_h < 1e150 && av < 1e150 && avb < 1e150 {
            return true;
        }
        // ... or test them as catenary_from_h does
        [self.len, v, vb, hyp(big_h, v), hyp(big_h, vb), vb / big_h, -v / big_h].iter().all(|x| x.is_finite())
    }
}

/// [`catenary_v_dv`] and the [`Core`] it evaluated (for [`catenary_statics_outputs_core`]
/// at the same point; a default core where V is NaN for H ≤ 0 or s ≤ 0).
#[inline]
pub(crate) fn catenary_v_dv_core(s: f64, h: f64, big_h: f64, q: f64) -> (f64, f64, Core) {
    if !(big_h > 0.0) || !(s > 0.0) {
        return (f64::NAN, f64::NAN, Core::default());
    }
    let c = core(s, h, big_h, q);
    if !c.physical(big_h) {
        return (f64::NAN, c.dv_dh(s, h), c);
    }
    (c.v, c.dv_dh(s, h), c)
}

/// `V` of [`catenary_from_h`] (the same value, NaN in the same cases) and `dV/dH` of
/// [`catenary_dv_dh`], from one hyperbolic evaluation: the Newton solvers need both at
/// every iterate and nothing else of the catenary.
#[inline]
pub fn catenary_v_dv(s: f64, h: f64, big_h: f64, q: f64) -> (f64, f64) {
    if !(big_h > 0.0) || !(s > 0.0) {
        return (f64::NAN, f64::NAN);
    }
    let c = core(s, h, big_h, q);
    if !c.physical(big_h) {
        return (f64::NAN, c.dv_dh(s, h));
    }
    (c.v, c.dv_dh(s, h))
}

/// `(V, V_base, length)` of [`catenary_from_h`] (the same values) without its shape
/// parameters, from one hyperbolic evaluation; `None` where that function has no finite
/// answer (slack, vertical, or forces / length beyond the float range).
#[inline]
pub fn catenary_end_forces(s: f64, h: f64, big_h: f64, q: f64) -> Option<(f64, f64, f64)> {
    if !(big_h > 0.0) || !(s > 0.0) {
        return None;
    }
    let c = core(s, h, big_h, q);
    c.physical(big_h).then_some((c.v, c.vb, c.len))
}

/// Solve `sinh(u)/u = 1 + eps` (eps ≥ 0) for u ≥ 0: monotone Newton from above on the
/// increasing convex `log(sinh u/u) − log1p(eps)` (never fails to bracket).
pub fn solve_shc(eps: f64) -> f64 {
    solve_shc_counted(eps).0
}

/// [`solve_shc`] with the number of Newton steps taken.
pub fn solve_shc_counted(eps: f64) -> (f64, usize) {
    let target = eps.ln_1p();
    let mut u = (6.0 * eps).sqrt();
    let ub = 2.0 * (2.0 * (1.0 + eps)).ln() + 1.0;
    if log_shc(ub) >= target && ub < u {
        u = ub;
    }
    let mut it = 0;
    for k in 1..=200 {
        it = k;
        let f = log_shc(u) - target;
        let fp = coth_minus_inv(u);
        let du = if u > 0.0 && fp > 0.0 { (f / fp).max(0.0) } else { 0.0 };
        let un = u - du;
        if du <= 4e-16 * u.max(1e-300) || !un.is_finite() {
            u = if un.is_finite() { un } else { u };
            break;
        }
        u = un;
    }
    (u, it)
}

/// Inverse problem: given the span (s, h), the cable length `L` and q, find H (and all
/// of [`Catenary`]). `S² = h² + (s ψ)²` gives `ψ(u) = √(L² − h²)/s`, solved by
/// [`solve_shc`] with `L² − s² − h²` in compensated arithmetic; then `H = q s/(2u)`.
/// Special cases: L < chord → `TooShort` (NaN); L = chord (to 4 ulp of L²) → `Taut`
/// (H = ∞); s = 0 → `Vertical` (H = 0, `V = −q (L + h)/2`, `V_base = q (h − L)/2`);
/// q = 0 and L > chord → `Slack` (H = V = 0).
pub fn catenary_from_length(s: f64, h: f64, l: f64, q: f64) -> Catenary {
    if !(s.is_finite() && h.is_finite() && l.is_finite() && q.is_finite()) || s < 0.0 || q < 0.0 {
        return Catenary::nan(s, h, f64::NAN, q, CableState::Slack);
    }
    let mut d2 = sq_diff(l, s, h);
    if d2.abs() <= 4.0 * f64::EPSILON * l * l {
        d2 = 0.0;
    }
    if s == 0.0 {
        if l < h.abs() {
            let mut c = Catenary::nan(s, h, f64::NAN, q, CableState::TooShort);
            c.length = l;
            return c;
        }
        let mut c = Catenary::nan(s, h, 0.0, q, CableState::Vertical);
        c.length = l;
        c.v = -q * (l + h) / 2.0;
        c.v_base = q * (h - l) / 2.0;
        c.t_platform = c.v.abs();
        c.t_base = c.v_base.abs();
        c.x_centroid = 0.0;
        return c;
    }
    if d2 < 0.0 {
        let mut c = Catenary::nan(s, h, f64::NAN, q, CableState::TooShort);
        c.length = l;
        return c;
    }
    if d2 == 0.0 {
        let mut c = Catenary::nan(s, h, f64::INFINITY, q, CableState::Taut);
        c.length = l;
        c.u = 0.0;
        return c;
    }
    if q == 0.0 {
        let mut c = Catenary::nan(s, h, 0.0, q, CableState::Slack);
        c.length = l;
        c.v = 0.0;
        c.v_base = 0.0;
        c.t_platform = 0.0;
        c.t_base = 0.0;
        return c;
    }
    let dd = (d2 + s * s).max(0.0).sqrt();
    let eps = d2 / ((dd + s) * s);
    let u = solve_shc(eps);
    catenary_from_h(s, h, q * s / (2.0 * u), q)
}

// ---------------------------------------------------------------------------------------
// elastic catenary (Irvine) and straight cables
// ---------------------------------------------------------------------------------------

/// Platform-anchor position `(s, h)` relative to the base anchor of an elastic catenary
/// (Irvine) with horizontal tension H > 0, platform-end vertical force V (on the platform,
/// + up), unstretched length L0, weight per unstretched length q and axial stiffness `ea`
/// (`f64::INFINITY` = inextensible):
///
/// `s = H L0/EA + (H/q)[asinh((V + q L0)/H) − asinh(V/H)]`,
/// `h = −(V L0 + q L0²/2)/EA + (H/q)[√(1 + (V/H)²) − √(1 + ((V + q L0)/H)²)]`,
///
/// evaluated as `s = H L0/EA + L0 R1`, `h = −(V L0 + q L0²/2)/EA − L0 R2` ([`ratios`]).
pub fn elastic_endpoint(big_h: f64, v: f64, l0: f64, q: f64, ea: f64) -> (f64, f64) {
    let a = v / big_h;
    let d = q * l0 / big_h;
    let (r1, r2, ..) = ratios(a, d);
    (big_h * l0 / ea + l0 * r1, -(v * l0 + q * l0 * l0 / 2.0) / ea - l0 * r2)
}

/// Analytic partial derivatives of [`elastic_endpoint`]: rows (s, h), columns (H, V, L0):
/// `∂s/∂H = L0/EA + (L0/H)(R1 − R3)`, `∂s/∂V = −(L0/H) R4`, `∂s/∂L0 = H/EA + 1/√(1+b²)`,
/// `∂h/∂H = (L0/H) R4`, `∂h/∂V = −L0/EA − (L0/H) R3`, `∂h/∂L0 = −(V + q L0)/EA − b/√(1+b²)`,
/// with a = V/H, b = (V + q L0)/H.
pub fn elastic_jacobian(big_h: f64, v: f64, l0: f64, q: f64, ea: f64) -> [[f64; 3]; 2] {
    let a = v / big_h;
    let d = q * l0 / big_h;
    let b = a + d;
    let (r1, _r2, r3, r4, _) = ratios(a, d);
    let sb = (1.0 + b * b).sqrt();
    [
        [l0 / ea + l0 / big_h * (r1 - r3), -l0 / big_h * r4, big_h / ea + 1.0 / sb],
        [l0 / big_h * r4, -l0 / ea - l0 / big_h * r3, -(v + q * l0) / ea - b / sb],
    ]
}

/// Stretched arc length `L = L0 + (H L0/(2 EA)) (G(b) − G(a))/(b − a)`,
/// `G(t) = t√(1+t²) + asinh t`.
pub fn elastic_stretched_length(big_h: f64, v: f64, l0: f64, q: f64, ea: f64) -> f64 {
    let a = v / big_h;
    let d = q * l0 / big_h;
    let rg = ratios(a, d).4;
    l0 + big_h * l0 / (2.0 * ea) * rg
}

/// Result of [`elastic_solve`] (kept for callers of the old interface; see
/// [`elastic_catenary_solve`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticSolve {
    pub big_h: f64,
    pub v: f64,
    pub converged: bool,
    pub iterations: usize,
    /// |(s, h) residual| [m].
    pub residual: f64,
    pub state: CableState,
}

/// Inverse problem of one elastic catenary (old interface): [`elastic_catenary_solve`]
/// with the result in an [`ElasticSolve`].
pub fn elastic_solve(s: f64, h: f64, l0: f64, q: f64, ea: f64, tol: f64, max_iter: usize) -> ElasticSolve {
    let r = elastic_catenary_solve(s, h, l0, q, ea, tol, max_iter);
    ElasticSolve {
        big_h: r.big_h,
        v: r.v,
        converged: r.converged,
        iterations: r.iterations,
        residual: r.residual,
        state: r.state,
    }
}

/// Result of [`elastic_catenary_solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticCatenary {
    /// Horizontal tension H [N] (NaN when there is no solution, +∞ for an inextensible
    /// cable exactly as long as its chord).
    pub big_h: f64,
    /// Vertical force the cable exerts on the platform (far) end, + up [N].
    pub v: f64,
    /// The end-point residual meets the tolerance (never true for a non-finite H or V).
    pub converged: bool,
    /// Function evaluations of the scalar root search (bracketing included).
    pub iterations: usize,
    /// Euclidean norm of the end-point residual `elastic_endpoint(H, V, L0) − (s, h)` [m].
    pub residual: f64,
    /// Cable state (ok / drooping / slack / too short / taut).
    pub state: CableState,
    /// Status: OK (converged, V > 0), SLACK (converged, drooping V ≤ 0 or slack massless
    /// cable), NOT_CONVERGED, UNREACHABLE (inextensible cable shorter than or exactly as
    /// long as its chord: no finite tension), INVALID_INPUT (NaN/inf, s ≤ 0, L0 ≤ 0,
    /// q < 0, EA ≤ 0).
    pub status: Status,
}

impl ElasticCatenary {
    /// Massless cable at least as long as its chord: H = V = 0 exactly.
    fn slack_massless() -> Self {
        ElasticCatenary {
            big_h: 0.0,
            v: 0.0,
            converged: true,
            iterations: 0,
            residual: 0.0,
            state: CableState::Slack,
            status: Status::Slack,
        }
    }

    fn fail(state: CableState, status: Status) -> Self {
        ElasticCatenary {
            big_h: f64::NAN,
            v: f64::NAN,
            converged: false,
            iterations: 0,
            residual: f64::NAN,
            state,
            status,
        }
    }
}

/// A point of the scalar search of [`elastic_catenary_solve`]: the horizontal tension H
/// and the rigid span `s_r = s − H L0/EA`, both kept to full relative precision: while
/// `H L0/EA ≤ s/2` H is primary (s_r follows without cancellation); beyond, s_r is primary
/// and `H = (s − s_r) EA/L0` (strongly stretched cables, H next to its limit EA s/L0).
#[derive(Debug, Clone, Copy)]
struct Pt {
    big_h: f64,
    sr: f64,
    chart_sr: bool,
}

impl Pt {
    fn from_h(s: f64, ae: f64, big_h: f64) -> Pt {
        Pt { big_h, sr: s - big_h * ae, chart_sr: false }
    }
    fn from_sr(s: f64, ae: f64, sr: f64) -> Pt {
        Pt { big_h: (s - sr) / ae, sr, chart_sr: true }
    }
    /// The point of generalized coordinate z (continuous, increasing in H): `z =
    /// ln(H/H_ref)` for z ≤ 0 (H chart, `H_ref = EA s/(2 L0)`, the chart boundary),
    /// `z = −ln(2 s_r/s)` for z > 0 (s_r chart). Without an s_r chart (`H_ref` = 1):
    /// `z = ln H`.
    fn from_z(s: f64, ae: f64, z: f64, href: f64, sr_chart_ok: bool) -> Pt {
        if z <= 0.0 || !sr_chart_ok {
            Pt::from_h(s, ae, href * z.exp())
        } else {
            Pt::from_sr(s, ae, 0.5 * s * (-z).exp())
        }
    }
    fn z(&self, s: f64, href: f64) -> f64 {
        if self.chart_sr {
            -(2.0 * self.sr / s).ln()
        } else {
            (self.big_h / href).ln()
        }
    }
    /// Strict order along the search line (H increasing).
    fn lt(&self, o: &Pt) -> bool {
        match (self.chart_sr, o.chart_sr) {
            (false, false) => self.big_h < o.big_h,
            (true, true) => self.sr > o.sr,
            (false, true) => true,
            (true, false) => false,
        }
    }
    /// Relative distance between two points of the same chart (∞ across charts).
    fn rel_gap(&self, o: &Pt) -> f64 {
        match (self.chart_sr, o.chart_sr) {
            (false, false) => (self.big_h / o.big_h).ln().abs(),
            (true, true) => (self.sr / o.sr).ln().abs(),
            _ => f64::INFINITY,
        }
    }
}

/// One evaluation of the scalar equation of [`elastic_catenary_solve`] at horizontal
/// tension `H`: `F = L0 − S` (S the arc length of the inextensible catenary with tension H
/// over the rigid span), `dF/d ln H`, and the platform-end vertical force `V`.
#[derive(Debug, Clone, Copy)]
struct ElasticEval {
    f: f64,
    df: f64,
    v: f64,
    /// Rounding-error level of `f` [m].
    noise: f64,
}

/// d(u coth u)/du = coth u − u/sh²u (= 2u/3 − 4u³/45 + …).
#[inline]
fn ducoth(u: f64) -> f64 {
    if u.abs() < SMALL {
        let u2 = u * u;
        u * (2.0 / 3.0 + u2 * (-4.0 / 45.0 + u2 * (4.0 / 315.0 + u2 * (-8.0 / 4725.0))))
    } else {
        let sh = u.sinh();
        1.0 / u.tanh() - u / sh / sh
    }
}

/// The scalar equation of the elastic inverse at H (q > 0, finite EA).
///
/// With `a_e = L0/EA`: rigid span `s_r = s − H a_e`, `u = q s_r/(2H)`,
/// `K = H u coth(u)/s_r`, `h_r = h/(1 + K a_e)`, mid-arc vertical force `P = −K h_r`,
/// `S = √(h_r² + (s_r sh(u)/u)²)`, `F = L0 − S` (evaluated as `(L0² − S²)/(L0 + S)` with
/// `L0² − s_r² − h_r²` in compensated arithmetic when S ≈ L0), `V = P − q L0/2`.
fn elastic_eval(s: f64, h: f64, l0: f64, q: f64, ea: f64, pt: Pt) -> ElasticEval {
    let ae = l0 / ea;
    let (big_h, sr) = (pt.big_h, pt.sr);
    if !(sr > 0.0) || !(big_h > 0.0) {
        // beyond the largest admissible tension: the rigid span vanishes, S → 0
        return ElasticEval { f: l0, df: f64::NAN, v: f64::NAN, noise: 0.0 };
    }
    let u = q * sr / (2.0 * big_h);
    let psi = shc(u);
    // s_r sh(u)/u without overflow of sh(u) (u > 710 can still give a finite product)
    let d = if u < 700.0 { sr * psi } else { (sr.ln() + u - (2.0 * u).ln()).exp() };
    let uc = ucoth(u);
    let k = big_h * uc / sr;
    let den = 1.0 + k * ae;
    let hr = h / den;
    let big_s = hr.hypot(d);
    if !big_s.is_finite() || !k.is_finite() {
        // tension far too small: the catenary through the span is astronomically long
        return ElasticEval { f: f64::NEG_INFINITY, df: f64::NAN, v: f64::NAN, noise: 0.0 };
    }
    let f = if big_s > 0.5 * l0 && big_s < 2.0 * l0 && u < 700.0 {
        let pm1 = u * shc_m1_over_u(u); // ψ − 1
        let num = sq_diff(l0, sr, hr) - sr * sr * pm1 * (psi + 1.0);
        num / (l0 + big_s)
    } else {
        l0 - big_s
    };
    // derivatives with respect to H
    let dsr = -ae;
    let du = -(u + q * ae / 2.0) / big_h;
    let dd = d * (dsr / sr + coth_minus_inv(u) * du);
    let dk = uc * s / (sr * sr) + big_h / sr * ducoth(u) * du;
    let dhr = -h * ae * dk / (den * den);
    let ds = if big_s > 0.0 { (hr * dhr + d * dd) / big_s } else { f64::NAN };
    let p = -k * hr;
    // rounding level of F: s_r carries the rounding of s − H L0/EA in the H chart
    let noise = 8.0 * f64::EPSILON * (l0 + if pt.chart_sr { sr } else { s } + hr.abs());
    ElasticEval { f, df: -big_h * ds, v: p - q * l0 / 2.0, noise }
}

/// Parabolic taut-cable estimate of the horizontal tension: the mean tension T solves
/// `L0 (1 + T/EA) = c + p² c³/(24 T²)` (stretch = geometric excess of a parabola with
/// transverse load p = q L0 s/c² per chord length), a convex increasing cubic solved by
/// Newton from an upper bound; `H = T s/c`.
fn parabolic_guess(s: f64, c: f64, l0: f64, q: f64, ea: f64) -> f64 {
    let p = q * l0 * s / (c * c);
    let kp = p * p * c * c * c / 24.0;
    let ae = l0 / ea;
    let tb = (kp / ae).cbrt();
    let mut t = if l0 > c {
        let ta = (kp / (l0 - c)).sqrt();
        ta.min(tb)
    } else {
        tb + (c - l0) / ae
    };
    for _ in 0..30 {
        let g = t * t * (ae * t + (l0 - c)) - kp;
        let dg = t * (3.0 * ae * t + 2.0 * (l0 - c));
        if !(dg > 0.0) || !g.is_finite() {
            break;
        }
        let tn = t - g / dg;
        if !(tn > 0.0) || !tn.is_finite() {
            break;
        }
        let done = (t - tn).abs() <= 1e-6 * t;
        t = tn;
        if done {
            break;
        }
    }
    t * s / c
}

/// [`elastic_endpoint`] and [`elastic_jacobian`] (the same values, bitwise) from one
/// evaluation of [`ratios`].
pub fn elastic_endpoint_jacobian(big_h: f64, v: f64, l0: f64, q: f64, ea: f64) -> ((f64, f64), [[f64; 3]; 2]) {
    let a = v / big_h;
    let d = q * l0 / big_h;
    let b = a + d;
    let (r1, r2, r3, r4, _) = ratios(a, d);
    let sb = (1.0 + b * b).sqrt();
    let end = (big_h * l0 / ea + l0 * r1, -(v * l0 + q * l0 * l0 / 2.0) / ea - l0 * r2);
    let jac = [
        [l0 / ea + l0 / big_h * (r1 - r3), -l0 / big_h * r4, big_h / ea + 1.0 / sb],
        [l0 / big_h * r4, -l0 / ea - l0 / big_h * r3, -(v + q * l0) / ea - b / sb],
    ];
    (end, jac)
}

/// Length scale of the end-point tolerance of [`elastic_catenary_solve`]:
/// `max(L0, chord, q L0²/EA)`. The end point is a sum of terms of at most that size (the
/// elastic displacements are bounded by the chord, the weight term `q L0²/(2 EA)` is
/// not), so a residual below `tol` times it is a backward error of relative size `tol`.
/// It depends on the inputs only.
pub fn elastic_residual_scale(s: f64, h: f64, l0: f64, q: f64, ea: f64) -> f64 {
    let w = if ea.is_finite() { q * l0 * (l0 / ea) } else { 0.0 };
    l0.max(s.hypot(h)).max(if w.is_finite() { w } else { 0.0 })
}

/// The solution `(H, V)` checked against the end point, with the end-point Jacobian at it
/// (the `ratios` of the check serve both).
fn finish_elastic_solution(s: f64, h: f64, l0: f64, q: f64, ea: f64, tol: f64, big_h: f64, v: f64, iterations: usize) -> (ElasticCatenary, Option<[[f64; 3]; 2]>) {
    let ((sp, hp), jac) = elastic_endpoint_jacobian(big_h, v, l0, q, ea);
    let residual = (sp - s).hypot(hp - h);
    let scale = elastic_residual_scale(s, h, l0, q, ea);
    let converged = big_h.is_finite() && big_h > 0.0 && v.is_finite() && residual <= tol * scale;
    let state = state_of(big_h, v);
    let status = if !converged {
        Status::NotConverged
    } else if state == CableState::Ok {
        Status::Ok
    } else {
        Status::Slack
    };
    (ElasticCatenary { big_h, v, converged, iterations, residual, state, status }, Some(jac))
}

/// Default relative end-point tolerance of [`elastic_catenary_solve`].
pub const ELASTIC_TOL: f64 = 1e-12;
/// Default evaluation cap of [`elastic_catenary_solve`].
pub const ELASTIC_MAX_ITER: usize = 200;

/// Inverse problem of one elastic catenary (Irvine): given the platform-anchor position
/// `(s > 0, h)` relative to the base anchor, the unstretched length `L0 > 0`, the weight
/// per unstretched length `q ≥ 0` [N/m] and the axial stiffness `ea > 0` [N] (`+∞` =
/// inextensible), find the horizontal tension H and the platform-end vertical force V
/// (+ up) with `elastic_endpoint(H, V, L0, q, EA) = (s, h)`.
///
/// Method (globally convergent from the slack to the taut limit; derivation in
/// `docs/derivations/catenary.md` §4): the elastic stretch moves the end by
/// `(L0/EA)(H, −P)`, `P = V + q L0/2` the mid-arc vertical force, so the rigid part spans
/// `s_r = s − H L0/EA`, `h_r = h + L0 P/EA` as an inextensible catenary of length L0. For a
/// given H the vertical relation of that catenary, `P = −(H h_r/s_r) u coth u`, is linear
/// in P and gives `h_r = h/(1 + K L0/EA)`, `K = H u coth(u)/s_r`, `u = q s_r/(2H)`, in
/// closed form. What remains is one scalar equation `S(H) = L0`, S the arc length of the
/// inextensible catenary with tension H over (s_r, h_r), strictly decreasing from +∞
/// (H → 0) to 0 (H → EA s/L0): a unique root, bracketed and found by Newton in ln H
/// safeguarded by bisection (geometric mean), started at the smaller of the parabolic
/// taut-cable estimate (stretch balanced against the sag of a parabola: right for taut and
/// stiff cables) and the inextensible catenary of length L0 (an upper bound on H: right
/// for slack cables). `S − L0` is evaluated in compensated arithmetic next to the taut
/// limit. EA = ∞ uses [`catenary_from_length`] (closed form up to a monotone 1-D Newton);
/// q = 0 the straight elastic bar `T = EA (c − L0)/L0`.
///
/// `tol` is the relative tolerance of the end-point residual (`|residual| ≤ tol ·`
/// [`elastic_residual_scale`]; values below 4 ε are raised to 4 ε); `max_iter` caps the
/// function evaluations. Never panics; failures are in `status`. Limits: a cable whose
/// strain `chord/L0 − 1` exceeds ~1e15 is followed in the s_r chart to full precision;
/// beyond the floating-point range (e.g. `sinh` of the catenary parameter overflowing at
/// the solution) the result is NOT_CONVERGED, never a wrong converged answer.
pub fn elastic_catenary_solve(s: f64, h: f64, l0: f64, q: f64, ea: f64, tol: f64, max_iter: usize) -> ElasticCatenary {
    elastic_catenary_solve_jac(s, h, l0, q, ea, tol, max_iter).0
}

/// [`elastic_catenary_solve`] and, whenever it returns a finite-tension candidate
/// (converged or not), [`elastic_jacobian`] at its `(H, V)` (the same values, computed
/// with the end-point check); `None` for the early exits (invalid input, too short or
/// taut, massless slack: no Jacobian there).
pub fn elastic_catenary_solve_jac(s: f64, h: f64, l0: f64, q: f64, ea: f64, tol: f64, max_iter: usize) -> (ElasticCatenary, Option<[[f64; 3]; 2]>) {
    let tol = if tol.is_finite() && tol > 0.0 { tol.max(4.0 * f64::EPSILON) } else { ELASTIC_TOL };
    let max_iter = max_iter.max(1);
    let finite = s.is_finite() && h.is_finite() && l0.is_finite() && q.is_finite();
    if !finite || !(s > 0.0) || !(l0 > 0.0) || !(q >= 0.0) || !(ea > 0.0) {
        return (ElasticCatenary::fail(CableState::Slack, Status::InvalidInput), None);
    }
    let c = s.hypot(h);
    if !c.is_finite() {
        return (ElasticCatenary::fail(CableState::Slack, Status::InvalidInput), None);
    }
    if ea == f64::INFINITY {
        // inextensible: L0² − s² − h² in compensated arithmetic decides too short / taut;
        // any positive excess, however small, has a finite-tension solution
        let d2 = sq_diff(l0, s, h);
        if d2 < 0.0 {
            return (ElasticCatenary::fail(CableState::TooShort, Status::Unreachable), None);
        }
        if d2 == 0.0 {
            return (ElasticCatenary { big_h: f64::INFINITY, ..ElasticCatenary::fail(CableState::Taut, Status::Unreachable) }, None);
        }
        if q == 0.0 {
            return (ElasticCatenary::slack_massless(), None);
        }
        let dd = (d2 + s * s).sqrt();
        let eps = d2 / ((dd + s) * s);
        let (u, it) = solve_shc_counted(eps);
        let big_h = q * s / (2.0 * u);
        if !(big_h > 0.0 && big_h.is_finite()) {
            return (ElasticCatenary { iterations: it, ..ElasticCatenary::fail(CableState::Taut, Status::NotConverged) }, None);
        }
        // V of catenary_from_h (the same value, NaN in the same cases) without its shape
        let v = catenary_end_forces(s, h, big_h, q).map_or(f64::NAN, |c| c.0);
        return finish_elastic_solution(s, h, l0, q, ea, tol, big_h, v, it);
    }
    if q == 0.0 {
        if l0 >= c {
            // massless and not stretched: slack, no force
            return (ElasticCatenary::slack_massless(), None);
        }
        let t = ea * ((c - l0) / l0);
        let (big_h, v) = straight_forces(s, h, t);
        return finish_elastic_solution(s, h, l0, q, ea, tol, big_h, v, 0);
    }
    // --- general case: scalar root of F(H) = L0 − S(H), increasing in H on (0, H_max) ---
    let ae = l0 / ea;
    let h_max = s / ae; // may be +∞ (EA s/L0 overflows): then the H chart only
    let sr_ok = h_max.is_finite() && ae > 0.0;
    let href = if sr_ok { 0.5 * h_max } else { 1.0 };
    let mut evals = 0usize;
    let eval = |pt: Pt, evals: &mut usize| {
        *evals += 1;
        elastic_eval(s, h, l0, q, ea, pt)
    };
    // starting point: the smaller of the parabolic taut estimate and the inextensible
    // catenary of length L0 (an upper bound on H)
    let mut h0 = parabolic_guess(s, c, l0, q, ea);
    if l0 > c {
        let cab = catenary_from_length(s, h, l0, q);
        if cab.big_h > 0.0 && cab.big_h.is_finite() && !(cab.big_h >= h0) {
            h0 = cab.big_h;
        }
    }
    if !(h0 > 0.0 && h0.is_finite()) {
        h0 = (q * l0).max(f64::MIN_POSITIVE);
    }
    let p0 = if sr_ok && h0 * ae > 0.5 * s {
        // the guess lies in the s_r chart: s_r from the straight elastic bar, at least
        // a sliver of the span
        // (no f64::clamp: it panics when 0.5 s rounds below MIN_POSITIVE, a denormal span)
        let half = 0.5 * s;
        let sr = if l0 < c { s * (l0 / c) } else { half };
        Pt::from_sr(s, ae, sr.min(half).max(f64::MIN_POSITIVE.min(half)))
    } else {
        Pt::from_h(s, ae, h0)
    };
    let e0 = eval(p0, &mut evals);
    if e0.f == 0.0 {
        return finish_elastic_solution(s, h, l0, q, ea, tol, p0.big_h, e0.v, evals);
    }
    // bracket [lo, hi] with F(lo) < 0 < F(hi): steps of growing size in z
    let mut lo: Option<(Pt, ElasticEval)> = None;
    let mut hi: Option<(Pt, ElasticEval)> = None;
    if e0.f > 0.0 {
        hi = Some((p0, e0));
    } else {
        lo = Some((p0, e0));
    }
    let z_lo_limit = (f64::MIN_POSITIVE / href).ln().max(-1500.0);
    let z_hi_limit = if sr_ok { -(2.0 * f64::MIN_POSITIVE / s).ln().min(1500.0) } else { (f64::MAX / href).ln() };
    let mut z = p0.z(s, href);
    let mut step = 1.5f64;
    while lo.is_none() || hi.is_none() {
        if evals >= max_iter || !z.is_finite() {
            break;
        }
        z = if lo.is_none() { (z - step).max(z_lo_limit) } else { (z + step).min(z_hi_limit) };
        let pt = Pt::from_z(s, ae, z, href, sr_ok);
        if !(pt.big_h > 0.0 && pt.big_h.is_finite() && pt.sr > 0.0) {
            break;
        }
        let ey = eval(pt, &mut evals);
        if ey.f == 0.0 {
            return finish_elastic_solution(s, h, l0, q, ea, tol, pt.big_h, ey.v, evals);
        }
        if ey.f < 0.0 {
            lo = Some((pt, ey));
        } else if ey.f > 0.0 {
            hi = Some((pt, ey));
        } else {
            break; // NaN: cannot bracket
        }
        if (lo.is_none() && z <= z_lo_limit) || (hi.is_none() && z >= z_hi_limit) {
            break;
        }
        step *= 2.0;
    }
    let (Some((mut lo, e_lo)), Some((mut hi, e_hi))) = (lo, hi) else {
        // no bracket within the evaluation budget or the floating-point range: report
        // the start honestly as not converged
        let (mut r, j) = finish_elastic_solution(s, h, l0, q, ea, tol, p0.big_h, e0.v, evals);
        r.converged = false;
        r.status = Status::NotConverged;
        return (r, j);
    };
    // safeguarded Newton (as rtsafe) in ln H (H chart) or ln s_r (s_r chart), bisection in
    // z as the fallback; start from the bracket end with the smaller |F|
    let (mut x, mut e) = if e_hi.f.abs() < e_lo.f.abs() { (hi, e_hi) } else { (lo, e_lo) };
    let mut dz_old = f64::INFINITY;
    let mut dz = f64::INFINITY;
    while evals < max_iter && !(e.f.abs() <= e.noise) {
        if lo.rel_gap(&hi) <= 4.0 * f64::EPSILON {
            break;
        }
        // Newton in the chart of x: d ln H = −F/(dF/d ln H); in the s_r chart
        // d ln s_r = −F/(dF/d ln s_r), dF/d ln s_r = −(s_r/(H ae)) dF/d ln H
        let newton = if e.df > 0.0 && e.df.is_finite() && e.f.is_finite() {
            let st = e.f / e.df;
            if x.chart_sr {
                let k = x.sr / (x.big_h * ae);
                let dl = st / k; // + : s_r grows (H falls) when F > 0
                Some((Pt::from_sr(s, ae, x.sr * dl.exp()), st.abs()))
            } else {
                Some((Pt::from_h(s, ae, x.big_h * (-st).exp()), st.abs()))
            }
        } else {
            None
        };
        let mut use_newton = false;
        let mut xn = x;
        if let Some((pn, st)) = newton {
            // a Newton point that leaves its chart is re-expressed in the right one
            let pn = if sr_ok && !pn.chart_sr && pn.big_h * ae > 0.5 * s {
                Pt::from_sr(s, ae, (s - pn.big_h * ae).max(0.0))
            } else if pn.chart_sr && pn.sr > 0.5 * s {
                Pt::from_h(s, ae, pn.big_h)
            } else {
                pn
            };
            if lo.lt(&pn) && pn.lt(&hi) && 2.0 * st <= dz_old && pn.sr > 0.0 && pn.big_h > 0.0 {
                use_newton = true;
                xn = pn;
                dz_old = dz;
                dz = st;
            }
        }
        if !use_newton {
            let zm = 0.5 * (lo.z(s, href) + hi.z(s, href));
            let mut m = Pt::from_z(s, ae, zm, href, sr_ok);
            if !(lo.lt(&m) && m.lt(&hi)) {
                // z rounding: bisect the primary variable of the chart instead
                m = if lo.chart_sr == hi.chart_sr {
                    if lo.chart_sr {
                        Pt::from_sr(s, ae, lo.sr.sqrt() * hi.sr.sqrt())
                    } else {
                        Pt::from_h(s, ae, lo.big_h.sqrt() * hi.big_h.sqrt())
                    }
                } else {
                    Pt::from_h(s, ae, 0.5 * h_max)
                };
            }
            if !(lo.lt(&m) && m.lt(&hi)) {
                break; // lo and hi are adjacent doubles
            }
            dz_old = dz;
            dz = 0.5 * lo.rel_gap(&hi).min(1e300);
            xn = m;
        }
        x = xn;
        e = eval(x, &mut evals);
        if e.f < 0.0 {
            lo = x;
        } else if e.f > 0.0 {
            hi = x;
        } else {
            break; // exact root (or NaN: reported through the residual)
        }
        if use_newton && dz <= 2.0 * f64::EPSILON {
            break;
        }
    }
    finish_elastic_solution(s, h, l0, q, ea, tol, x.big_h, e.v, evals)
}

/// Output of [`elastic_catenary_batch`] (one entry per cable).
#[derive(Debug, Clone, PartialEq)]
pub struct ElasticCatenaryBatch {
    pub big_h: Vec<f64>,
    pub v: Vec<f64>,
    pub converged: Vec<bool>,
    pub iterations: Vec<u32>,
    pub status: Vec<u8>,
    pub residual: Vec<f64>,
}

/// [`elastic_catenary_solve`] element-wise over equal-length slices, on rayon in fixed
/// chunks (results do not depend on the thread count).
#[allow(clippy::too_many_arguments)]
pub fn elastic_catenary_batch(
    s: &[f64],
    h: &[f64],
    l0: &[f64],
    q: &[f64],
    ea: &[f64],
    tol: f64,
    max_iter: usize,
    threads: crate::batch::Threads,
) -> crate::Result<ElasticCatenaryBatch> {
    let n = s.len();
    for (name, a) in [("h", h), ("L0", l0), ("q", q), ("EA", ea)] {
        if a.len() != n {
            return Err(crate::Error::shape(name, format!("({n},)"), &[a.len()]));
        }
    }
    let mut big_h = vec![0.0; n];
    let mut v = vec![0.0; n];
    let mut conv = vec![0.0; n];
    let mut iters = vec![0.0; n];
    let mut resid = vec![0.0; n];
    let mut status = vec![0u8; n];
    crate::batch::run_rows(
        n,
        threads,
        vec![
            crate::batch::Out { data: &mut big_h, width: 1 },
            crate::batch::Out { data: &mut v, width: 1 },
            crate::batch::Out { data: &mut conv, width: 1 },
            crate::batch::Out { data: &mut iters, width: 1 },
            crate::batch::Out { data: &mut resid, width: 1 },
        ],
        &mut status,
        || (),
        |_, c| {
            for r in 0..c.len {
                let i = c.start + r;
                let e = elastic_catenary_solve(s[i], h[i], l0[i], q[i], ea[i], tol, max_iter);
                c.outs[0][r] = e.big_h;
                c.outs[1][r] = e.v;
                c.outs[2][r] = if e.converged { 1.0 } else { 0.0 };
                c.outs[3][r] = e.iterations as f64;
                c.outs[4][r] = e.residual;
                c.status[r] = e.status.code();
            }
        },
    )?;
    Ok(ElasticCatenaryBatch {
        big_h,
        v,
        converged: conv.iter().map(|&x| x != 0.0).collect(),
        iterations: iters.iter().map(|&x| x as u32).collect(),
        status,
        residual: resid,
    })
}

/// Cable state from (H, V): H ≤ 0 or NaN → `Slack`; V ≤ 0 → `Drooping`; else `Ok`.
#[inline]
pub fn state_of(big_h: f64, v: f64) -> CableState {
    if !(big_h > 0.0) {
        CableState::Slack
    } else if !(v > 0.0) {
        CableState::Drooping
    } else {
        CableState::Ok
    }
}

/// Straight massless cable with tension T along the chord: `(H, V) = (T s/c, −T h/c)`
/// (V on the platform, + up; c the chord).
#[inline]
pub fn straight_forces(s: f64, h: f64, t: f64) -> (f64, f64) {
    let c = s.hypot(h);
    (t * s / c, -t * h / c)
}

/// Linear-elastic straight massless cable: `T = EA (chord/L0 − 1)` (T ≤ 0: slack).
#[inline]
pub fn straight_elastic_tension(chord: f64, l0: f64, ea: f64) -> f64 {
    ea * (chord / l0 - 1.0)
}

/// End point of a straight massless linear-elastic cable (the q → 0 limit of
/// [`elastic_endpoint`]): `(s, h) = L0 (1 + T/EA) (H, −V)/T`, T = √(H² + V²).
#[inline]
pub fn straight_elastic_endpoint(big_h: f64, v: f64, l0: f64, ea: f64) -> (f64, f64) {
    let t = big_h.hypot(v);
    let f = l0 * (1.0 + t / ea) / t;
    (big_h * f, -v * f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(a.abs()) + abs
    }

    #[test]
    fn level_cable_known_values() {
        // classical symmetric catenary: sag k (ch(s/2k) − 1), S = 2k sh(s/2k), V = −q S/2
        let (s, big_h, q) = (200.0, 5e3, 20.0);
        let k = big_h / q;
        let c = catenary_from_h(s, 0.0, big_h, q);
        assert!(close(c.sag, k * ((s / (2.0 * k)).cosh() - 1.0), 1e-12, 0.0));
        assert!(close(c.length, 2.0 * k * (s / (2.0 * k)).sinh(), 1e-14, 0.0));
        assert!(close(c.v, -q * c.length / 2.0, 1e-13, 0.0));
        assert_eq!(c.state, CableState::Drooping);
        // massless: straight line exactly
        let c0 = catenary_from_h(300.0, -200.0, 1e4, 0.0);
        assert!(close(c0.v, 1e4 * 200.0 / 300.0, 1e-15, 0.0));
        assert!(close(c0.length, 300f64.hypot(200.0), 1e-15, 0.0));
        assert!(c0.sag.abs() < 1e-12);
        assert_eq!(catenary_from_h(100.0, -50.0, 0.0, 1.0).state, CableState::Slack);
        assert!(catenary_from_h(100.0, -50.0, -1.0, 1.0).v.is_nan());
    }

    #[test]
    fn closed_form_states_are_finite_or_not_ok() {
        let finite = |c: &Catenary| [c.k, c.c1, c.c2, c.x_low, c.z_low, c.sag, c.x_sag, c.length, c.v, c.v_base].iter().all(|v| v.is_finite());
        // q = 0: straight, k = ∞ → taut (was 'ok' with k = ∞, c1 = NaN)
        let c0 = catenary_from_h(300.0, -200.0, 1e4, 0.0);
        assert_eq!(c0.state, CableState::Taut);
        assert!(close(c0.length, 300f64.hypot(200.0), 1e-15, 0.0));
        // q so small that c1 = −k ch(c2) overflows (k = 1e300): straight to rounding → taut
        let c1 = catenary_from_h(100.0, -5e10, 1.0, 1e-300);
        assert_eq!(c1.state, CableState::Taut);
        assert!(close(c1.length, 100f64.hypot(5e10), 1e-15, 0.0) && c1.v.is_finite());
        // q < 0 (buoyant): the Eq. 5 form k ch(x/k + c2) + c1 holds with k < 0
        let cb = catenary_from_h(100.0, -50.0, 1e5, -61.6);
        assert!(finite(&cb) && cb.k < 0.0 && cb.state == CableState::Ok);
        for x in [0.0, 25.0, 60.0, 100.0] {
            let z5 = cb.k * (x / cb.k + cb.c2).cosh() + cb.c1;
            assert!(close(cb.z(x), z5, 1e-9, 1e-9), "x = {x}: {} vs {z5}", cb.z(x));
        }
        // a span at the float limit: the length overflows → no answer (slack, NaN)
        let cf = catenary_from_h(1e308, -1e308, 1e5, 61.6);
        assert!(cf.state != CableState::Ok && cf.state != CableState::Drooping || finite(&cf));
        // every OK / drooping result over a sweep of q across 600 orders is finite
        for e in -300..300 {
            for q in [10f64.powi(e), -(10f64.powi(e))] {
                for (s, h, big_h) in [(100.0, -50.0, 1e5), (100.0, -5e10, 1.0), (1e-3, 20.0, 1e-200)] {
                    let c = catenary_from_h(s, h, big_h, q);
                    if matches!(c.state, CableState::Ok | CableState::Drooping) {
                        assert!(finite(&c), "s {s} h {h} H {big_h} q {q}: {c:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn elastic_solve_denormal_span_does_not_panic() {
        // 0.5 s rounds to 0 < MIN_POSITIVE: f64::clamp(MIN_POSITIVE, 0) panicked
        for s in [5e-324, 1e-320, 1e-310, 1e-300] {
            let r = elastic_catenary_solve(s, -59.7, 1e16, 61.6, 1e18, ELASTIC_TOL, ELASTIC_MAX_ITER);
            if r.converged {
                assert!(r.big_h.is_finite() && r.v.is_finite() && r.residual <= ELASTIC_TOL * elastic_residual_scale(s, -59.7, 1e16, 61.6, 1e18));
            } else {
                assert_ne!(r.status, Status::Ok);
            }
        }
    }

    #[test]
    fn inverse_special_cases() {
        let q = 61.6;
        let vert = catenary_from_length(0.0, -100.0, 150.0, q);
        assert_eq!(vert.state, CableState::Vertical);
        assert!(close(vert.v, -q * 25.0, 1e-15, 0.0));
        let (s, h) = (100.0f64, -50.0f64);
        let c = s.hypot(h);
        assert_eq!(catenary_from_length(s, h, c, q).state, CableState::Taut);
        assert_eq!(catenary_from_length(s, h, c * (1.0 - 1e-9), q).state, CableState::TooShort);
        assert_eq!(catenary_from_length(s, h, 2.0 * c, 0.0).state, CableState::Slack);
        assert_eq!(catenary_from_length(f64::NAN, h, c, q).state, CableState::Slack);
        let taut = catenary_from_length(s, h, c * (1.0 + 1e-12), q);
        assert!(taut.big_h > 1e9);
    }

    proptest! {
        #![proptest_config(crate::testutil::proptest_config(256))]
        #[test]
        fn inverse_round_trip_and_dvdh(s in 1.0..500.0f64, hs in -2.0..2.0f64, u in 1e-3..4.0f64, q in 0.1..100.0f64) {
            let h = hs * s;
            let big_h = q * s / (2.0 * u);
            let c = catenary_from_h(s, h, big_h, q);
            // the curve passes through the platform anchor (Eq. 6)
            prop_assert!((c.z(s) - h).abs() <= 1e-10 * (h.abs() + s));
            let back = catenary_from_length(s, h, c.length, q);
            prop_assert!(close(back.big_h, big_h, 1e-9, 0.0), "{} vs {}", back.big_h, big_h);
            // vertical balance
            prop_assert!(close(c.v + c.v_base, -q * c.length, 1e-10, 1e-9 * c.t_platform));
            // dV/dH against central differences
            let e = 1e-5 * big_h;
            let fd = (catenary_from_h(s, h, big_h + e, q).v - catenary_from_h(s, h, big_h - e, q).v) / (2.0 * e);
            prop_assert!(close(catenary_dv_dh(s, h, big_h, q), fd, 1e-6, 1e-7));
        }

        #[test]
        fn elastic_jacobian_matches_fd(big_h in 1e3..1e6f64, vr in -3.0..3.0f64, l0 in 1.0..400.0f64,
                                       d in 0.0..3.0f64, lea in 4.0..12.0f64) {
            let v = vr * big_h;
            let q = d * big_h / l0;
            let ea = big_h * 10f64.powf(lea);
            let j = elastic_jacobian(big_h, v, l0, q, ea);
            let x = [big_h, v, l0];
            for col in 0..3 {
                let step = 1e-6 * x[col].abs().max(if col == 1 { big_h } else { 1.0 });
                let mut xp = x;
                let mut xm = x;
                xp[col] += step;
                xm[col] -= step;
                let p = elastic_endpoint(xp[0], xp[1], xp[2], q, ea);
                let m = elastic_endpoint(xm[0], xm[1], xm[2], q, ea);
                let fs = (p.0 - m.0) / (2.0 * step);
                let fh = (p.1 - m.1) / (2.0 * step);
                let sc = (l0 / big_h).max(1.0) * if col == 1 { 1.0 } else { 1.0 };
                prop_assert!((j[0][col] - fs).abs() <= 1e-6 * sc.max(j[0][col].abs()), "ds col {}: {} vs {}", col, j[0][col], fs);
                prop_assert!((j[1][col] - fh).abs() <= 1e-6 * sc.max(j[1][col].abs()), "dh col {}: {} vs {}", col, j[1][col], fh);
            }
            // inverse problem round trip
            let (s, h) = elastic_endpoint(big_h, v, l0, q, ea);
            prop_assume!(s > 1e-6 * l0);
            let sol = elastic_solve(s, h, l0, q, ea, 1e-13, 100);
            prop_assert!(sol.converged, "{:?}", sol);
            let tol = 1e-9 + 100.0 * f64::EPSILON * condition(big_h, v, l0, q, ea, s, h);
            prop_assert!(close(sol.big_h, big_h, tol, tol * v.abs()), "{:?} H {} tol {}", sol, big_h, tol);
        }

        #[test]
        fn elastic_scalar_equation_derivative_matches_fd(ld in -8.0..4.0f64, lea in 0.0..12.0f64, t in 0.0..1.0f64,
                                                          r in -3.0..3.0f64, l0 in 0.01..1000.0f64, fac in 0.5..2.0f64) {
            // a point on the manifold (s, h) of a known solution, evaluated at H·fac
            let big_h = 1e3;
            let d = 10f64.powf(ld);
            let v = (-d * t + r) * big_h;
            let q = d * big_h / l0;
            let ea = big_h * 10f64.powf(lea);
            let (s, h) = elastic_endpoint(big_h, v, l0, q, ea);
            let x = big_h * fac;
            prop_assume!(x < 0.5 * ea * s / l0);
            let pt = |hh: f64| Pt::from_h(s, l0 / ea, hh);
            let e = elastic_eval(s, h, l0, q, ea, pt(x));
            let st = 1e-6f64;
            let ep = elastic_eval(s, h, l0, q, ea, pt(x * st.exp()));
            let em = elastic_eval(s, h, l0, q, ea, pt(x * (-st).exp()));
            let fd = (ep.f - em.f) / (2.0 * st);
            prop_assert!(e.df >= 0.0, "F not increasing: {}", e.df);
            prop_assert!((e.df - fd).abs() <= 1e-5 * e.df.abs() + 1e-9 * l0, "{} vs {}", e.df, fd);
        }

        #[test]
        fn elastic_inverse_round_trip_wide_range(ld in -8.0..4.0f64, lea in 0.0..12.0f64, t in 0.0..1.0f64,
                                                 r in -3.0..3.0f64, l0 in 0.01..1000.0f64, lh in -3.0..9.0f64) {
            // q L0/H over 12 decades, EA/H over 12 decades, slopes from hanging to taut
            let big_h = 10f64.powf(lh);
            let d = 10f64.powf(ld);
            let v = (-d * t + r) * big_h;
            let q = d * big_h / l0;
            let ea = big_h * 10f64.powf(lea);
            let (s, h) = elastic_endpoint(big_h, v, l0, q, ea);
            prop_assume!(s > 0.0);
            let sol = elastic_catenary_solve(s, h, l0, q, ea, ELASTIC_TOL, ELASTIC_MAX_ITER);
            let scale = elastic_residual_scale(s, h, l0, q, ea);
            prop_assert!(sol.converged, "{:?}", sol);
            prop_assert!(sol.residual <= 1e-12 * scale, "{:?}", sol);
            prop_assert!(sol.iterations <= 80, "{:?}", sol);
            let tol = 1e-9 + 100.0 * f64::EPSILON * condition(big_h, v, l0, q, ea, s, h);
            let tmag = big_h.hypot(v);
            prop_assert!((sol.big_h - big_h).abs() <= tol * tmag, "{:?} H {} tol {}", sol, big_h, tol);
            prop_assert!((sol.v - v).abs() <= tol * tmag, "{:?} V {} tol {}", sol, v, tol);
            prop_assert_eq!(sol.status, if v > 0.0 { Status::Ok } else { Status::Slack });
        }
    }

    proptest! {
        #![proptest_config(crate::testutil::proptest_config(2000))]
        /// Hostile inputs over the whole double range: never a panic, the evaluation cap
        /// holds, and `converged` / `status` never claim a non-finite or inaccurate answer.
        #[test]
        fn elastic_inverse_hostile_inputs(ls in -300.0..300.0f64, lh in -300.0..300.0f64, hsign in -1.0..1.0f64,
                                          ll in -300.0..300.0f64, lq in -300.0..300.0f64, lea in -300.0..310.0f64,
                                          maxit in 1usize..300) {
            let p = |e: f64| 10f64.powf(e);
            let (s, h, l0, q) = (p(ls), hsign.signum() * p(lh), p(ll), p(lq));
            let ea = if lea > 308.0 { f64::INFINITY } else { p(lea) };
            let r = elastic_catenary_solve(s, h, l0, q, ea, 1e-12, maxit);
            prop_assert!(r.iterations <= maxit.max(200), "{:?}", r);
            if r.converged {
                prop_assert!(r.big_h.is_finite() && r.v.is_finite() && r.big_h >= 0.0, "{:?}", r);
                prop_assert!(matches!(r.status, Status::Ok | Status::Slack), "{:?}", r);
                let (sp, hp) = elastic_endpoint(r.big_h, r.v, l0, q, ea);
                let sc = elastic_residual_scale(s, h, l0, q, ea);
                if r.big_h > 0.0 {
                    prop_assert!((sp - s).hypot(hp - h) <= 1e-12 * sc, "{:?} {} {}", r, sp, hp);
                }
            } else {
                prop_assert!(!matches!(r.status, Status::Ok | Status::Slack), "{:?}", r);
            }
        }
    }

    /// Relative condition number of the inverse: ‖J⁻¹‖ ‖(s, h)‖ / ‖(H, V)‖ (J the 2 × 2
    /// end-point Jacobian in (H, V)).
    fn condition(big_h: f64, v: f64, l0: f64, q: f64, ea: f64, s: f64, h: f64) -> f64 {
        let j = elastic_jacobian(big_h, v, l0, q, ea);
        let (a, b, c, d) = (j[0][0], j[0][1], j[1][0], j[1][1]);
        let det = a * d - b * c;
        let inv = (a * a + b * b + c * c + d * d).sqrt() / det.abs();
        inv * l0.max(s.hypot(h)) / big_h.hypot(v)
    }

    /// Regression: the case a random-seed run of `elastic_jacobian_matches_fd` found (a
    /// short, stiff, nearly taut cable): the old solver stopped with a residual the test
    /// accepted as converged while H was off by far more than 1e-6.
    #[test]
    fn regression_elastic_taut_stiff_short_cable() {
        let (big_h, vr, l0, d, lea) = (1000.0, -1.8938012727598468, 1.0, 0.004373976434653048, 9.242216917184129);
        let v = vr * big_h;
        let q = d * big_h / l0;
        let ea = big_h * 10f64.powf(lea);
        let (s, h) = elastic_endpoint(big_h, v, l0, q, ea);
        let sol = elastic_solve(s, h, l0, q, ea, 1e-13, 100);
        assert!(sol.converged, "{sol:?}");
        assert!(close(sol.big_h, big_h, 1e-6, 1e-6 * v.abs()), "{sol:?}");
        assert!(close(sol.v, v, 1e-6, 1e-6 * big_h), "{sol:?}");
    }

    #[test]
    fn elastic_limits() {
        // EA → ∞ reproduces the inextensible catenary with L0 = S
        let (s, h, big_h, q) = (247.0, -150.0, 6.8e4, 61.6);
        let c = catenary_from_h(s, h, big_h, q);
        let (se, he) = elastic_endpoint(big_h, c.v, c.length, q, f64::INFINITY);
        assert!((se - s).abs() < 1e-9 && (he - h).abs() < 1e-9);
        let (s2, h2) = elastic_endpoint(big_h, c.v, c.length, q, 1e16);
        assert!((s2 - s).abs() < 1e-6 && (h2 - h).abs() < 1e-6);
        // q → 0: straight elastic cable
        let (sa, ha) = elastic_endpoint(1e4, 5e3, 100.0, 0.0, 1e7);
        let (sb, hb) = straight_elastic_endpoint(1e4, 5e3, 100.0, 1e7);
        assert!((sa - sb).abs() < 1e-12 && (ha - hb).abs() < 1e-12);
        assert!(elastic_solve(-1.0, 0.0, 1.0, 1.0, 1.0, 1e-12, 10).big_h.is_nan());
    }

    proptest! {
        #![proptest_config(crate::testutil::proptest_config(512))]
        /// The lean evaluations the solvers use are bitwise the quantities of the full ones
        /// (their documented contract): `catenary_statics_outputs` against
        /// `catenary_from_h`, `elastic_endpoint_jacobian` against `elastic_endpoint` and
        /// `elastic_jacobian`, and the Jacobian `elastic_catenary_solve_jac` returns
        /// against `elastic_jacobian` at its (H, V); over the whole double range
        /// (slack, vertical, overflowing, massless and drooping cables included).
        #[test]
        fn lean_evaluations_are_bitwise_the_full_ones(ls in -200.0..200.0f64, hs in -3.0..3.0f64, lh in -200.0..200.0f64,
                                                       lq in -200.0..200.0f64, lea in -5.0..20.0f64, sign in -1.0..1.0f64) {
            let s = 10f64.powf(ls * 0.01) * if sign < -0.9 { 0.0 } else { 1.0 };
            let h = hs * s.max(1e-3);
            let big_h = 10f64.powf(lh * 0.02) * if sign > 0.9 { -1.0 } else { 1.0 };
            let q = if lq < -150.0 { 0.0 } else { 10f64.powf(lq * 0.01) };
            let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
            let full = catenary_from_h(s, h, big_h, q);
            let want = [full.v, full.v_base, full.t_platform, full.t_base, full.length, full.sag];
            match catenary_statics_outputs(s, h, big_h, q) {
                Some(got) => for k in 0..6 {
                    prop_assert!(same(got[k], want[k]), "{} {:?} {:?}", k, got, want);
                },
                None => prop_assert!(want.iter().all(|x| x.is_nan()), "{:?}", want),
            }
            let ea = if lea > 18.0 { f64::INFINITY } else { 10f64.powf(lea) };
            let (l0, v) = (1.1 * s.hypot(h).max(1e-3), -0.3 * big_h);
            let (end, jac) = elastic_endpoint_jacobian(big_h, v, l0, q, ea);
            let (e2, j2) = (elastic_endpoint(big_h, v, l0, q, ea), elastic_jacobian(big_h, v, l0, q, ea));
            prop_assert!(same(end.0, e2.0) && same(end.1, e2.1));
            for r in 0..2 {
                for c in 0..3 {
                    prop_assert!(same(jac[r][c], j2[r][c]));
                }
            }
            let (ec, j) = elastic_catenary_solve_jac(s, h, l0, q, ea, 1e-15, 200);
            let ec2 = elastic_catenary_solve(s, h, l0, q, ea, 1e-15, 200);
            prop_assert!(same(ec.big_h, ec2.big_h) && same(ec.v, ec2.v) && ec.status == ec2.status);
            if let Some(j) = j {
                let jw = elastic_jacobian(ec.big_h, ec.v, l0, q, ea);
                for r in 0..2 {
                    for c in 0..3 {
                        prop_assert!(same(j[r][c], jw[r][c]));
                    }
                }
            }
        }
    }
}
