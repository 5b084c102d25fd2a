"""Reference sagging-cable statics (Su et al. 2001, section 2, Eqs. 1-13).

Readable pure-numpy/scipy ground truth for the Rust port. Everything is SI (m, N, kg,
s, rad; g = 9.80665 m/s^2). The derivation note is ``docs/derivations/catenary.md``.

Conventions (``CONVENTIONS.md``, "Catenary results per cable")
-----------------------------------------------------------------
Each cable lives in the vertical plane through its two anchors. Plane coordinates:
``x`` horizontal, from the base anchor (x = 0) towards the platform anchor (x = s),
``z`` vertical, up. The platform anchor sits at ``(s, h)`` with

* ``s >= 0`` the horizontal span, ``h = z_platform_anchor - z_base_anchor`` (FAST: h < 0),
* ``q = rho * g`` the cable weight per unit (unstretched) length, N/m,
* ``H > 0`` the horizontal tension component (constant along the cable),
* ``V`` the vertical force that the cable exerts on the *platform* (+ = up),
* ``V_base`` the vertical force that the cable exerts on the *base* anchor (+ = up; a
  cable hanging from a tower top pulls it down, so V_base < 0 normally).
  Vertical balance of the cable: ``V + V_base = -q L0`` (its weight).

The force of cable i on the platform, in the world frame, is ``f_i = -H_i e_i + V_i z``
where ``e_i`` is the horizontal unit vector from the base anchor towards the platform
anchor.

Status rules (never hidden): ``"slack"`` if H <= 0 (or no tension solution exists);
``"drooping"`` if V <= 0: the catenary's lowest point lies at or before the platform end
(inside the span), so the cable arrives at the platform from below and pulls it down;
``"ok"`` otherwise. Single-cable inverse problems add ``"too_short"`` (inextensible cable
shorter than its chord), ``"taut"`` (length equal to the chord: H infinite) and
``"vertical"`` (s = 0: H = 0).

Paper form of the inextensible catenary (Eq. 5): ``z = k ch(x/k + c2) + c1``, k = H/q,
through (0, 0) and (s, h) (Eq. 6). With ``u = s/(2k) = q s / (2H)`` and the "mid-span
parameter" ``m = c2 + u``, Eq. (6) has the closed-form solution
``sh(m) = h / (s sh(u)/u)``, ``c2 = m - u``, ``c1 = -k ch(c2)``; the arc length (Eq. 7) is
``S = sqrt(h^2 + (s sh(u)/u)^2)``; and the end forces are
``V = -(H h/s) u coth(u) - q S/2``, ``V_base = (H h/s) u coth(u) - q S/2``.
These forms avoid the cancellation of ``k ch(.) + c1`` when k is large (taut cables).

Elastic catenary (Irvine 1981, unstretched arc coordinate from base to platform), in the
same variables (H, V at the platform end, L0 unstretched length, EA axial stiffness)::

    s = H L0/EA + (H/q) [asinh((V + q L0)/H) - asinh(V/H)]
    h = -(V L0 + q L0^2/2)/EA + (H/q) [sqrt(1 + (V/H)^2) - sqrt(1 + ((V + q L0)/H)^2)]

This is the textbook form ``x = H L0/EA + (H/q)[asinh(Vt/H) - asinh((Vt - q L0)/H)]``,
``z = Vt L0/EA - q L0^2/(2EA) + (H/q)[...]`` written from the platform end (origin) to
the base end, with ``Vt = V + q L0`` = the vertical force the base support exerts on the
cable, ``x = s`` and ``z = -h``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from scipy import optimize

from .kinematics import cable_jacobian, rotation_zyx

#: Standard gravity, m/s^2.
G0 = 9.80665

# Per-cable status strings.
OK = "ok"
DROOPING = "drooping"
SLACK = "slack"
TOO_SHORT = "too_short"
TAUT = "taut"
VERTICAL = "vertical"

#: Mapping of the per-cable status strings to the Rust ``Status`` names (rust/status.rs).
STATUS_TO_RUST = {OK: "OK", DROOPING: "SLACK", SLACK: "SLACK", TOO_SHORT: "UNREACHABLE",
                  TAUT: "OK", VERTICAL: "OK"}

_SMALL = 0.1  # below this |u| the series expansions are used


# --------------------------------------------------------------------------------------
# Numerically stable scalar helpers (all vectorised)
# --------------------------------------------------------------------------------------

def _f(x):
    return np.asarray(x, dtype=float)


def _shc(u):
    """sinh(u)/u, = 1 at u = 0."""
    u = _f(u)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        out = np.sinh(u) / np.where(u == 0, 1.0, u)
    return np.where(u == 0, 1.0, out)


def _shc_m1_over_u(u):
    """(sinh(u)/u - 1)/u = u/6 + u^3/120 + ... (odd, stable near 0)."""
    u = _f(u)
    a = np.abs(u)
    u2 = u * u
    ser = u * (1 / 6 + u2 * (1 / 120 + u2 * (1 / 5040 + u2 * (1 / 362880 + u2 / 39916800))))
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        uu = np.where(a < _SMALL, 1.0, u)
        direct = (np.sinh(uu) / uu - 1.0) / uu
    return np.where(a < _SMALL, ser, direct)


def _ucoth(u):
    """u coth(u), = 1 at u = 0 (even)."""
    u = _f(u)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = u / np.tanh(np.where(u == 0, 1.0, u))
    return np.where(u == 0, 1.0, out)


def _coth_minus_inv(u):
    """coth(u) - 1/u = u/3 - u^3/45 + ... ; also equals (u coth u - 1)/u and d/du log(sinh u/u)."""
    u = _f(u)
    a = np.abs(u)
    u2 = u * u
    ser = u * (1 / 3 + u2 * (-1 / 45 + u2 * (2 / 945 + u2 * (-1 / 4725 + u2 * (2 / 93555 - u2 * 1382 / 638512875)))))
    with np.errstate(invalid="ignore", divide="ignore"):
        uu = np.where(a < _SMALL, 1.0, u)
        direct = 1.0 / np.tanh(uu) - 1.0 / uu
    return np.where(a < _SMALL, ser, direct)


def _log_shc(u):
    """log(sinh(u)/u) for u >= 0, stable at both ends."""
    u = _f(u)
    u2 = u * u
    ser = u2 * (1 / 6 + u2 * (-1 / 180 + u2 * (1 / 2835 + u2 * (-1 / 37800 + u2 * (1 / 467775 - u2 * 691 / 3831077250)))))
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        mid = np.log(np.sinh(np.clip(u, _SMALL, 30.0)) / np.clip(u, _SMALL, 30.0))
        big = u - np.log(2.0 * np.where(u > 0, u, 1.0)) + np.log1p(-np.exp(-2.0 * u))
    return np.where(u < _SMALL, ser, np.where(u < 30.0, mid, big))


def _ucosh_minus_sinh(u):
    """u cosh(u) - sinh(u) = u^3/3 + u^5/30 + ... (odd)."""
    u = _f(u)
    u2 = u * u
    ser = u * u2 * (1 / 3 + u2 * (1 / 30 + u2 * (1 / 840 + u2 * (1 / 45360 + u2 / 3991680))))
    return np.where(np.abs(u) < _SMALL, ser, u * np.cosh(u) - np.sinh(u))


def _asinhc(w):
    """asinh(w)/w, = 1 at w = 0."""
    w = _f(w)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.arcsinh(w) / np.where(w == 0, 1.0, w)
    return np.where(w == 0, 1.0, out)


def _asinh_diff(x, y):
    """asinh(x) - asinh(y) without cancellation when x and y have the same sign."""
    x, y = np.broadcast_arrays(_f(x), _f(y))
    sx, sy = np.sqrt(1 + x * x), np.sqrt(1 + y * y)
    same = x * y > 0
    den = np.where(same, x * sy + y * sx, 1.0)
    w = (x - y) * (x + y) / den
    return np.where(same, np.arcsinh(w), np.arcsinh(x) - np.arcsinh(y))


def _ratios(a, d):
    """Divided differences over [a, b = a + d] (d >= 0) used by the elastic catenary.

    Returns (R1, R2, R3, R4, RG):
    R1 = (asinh b - asinh a)/d,            R2 = (sqrt(1+b^2) - sqrt(1+a^2))/d,
    R3 = (g(b) - g(a))/d, g(t) = t/sqrt(1+t^2),
    R4 = (1/sqrt(1+a^2) - 1/sqrt(1+b^2))/d,
    RG = (G(b) - G(a))/d, G(t) = t sqrt(1+t^2) + asinh(t).
    All are evaluated without cancellation (limits at d = 0 included).
    """
    a, d = np.broadcast_arrays(_f(a), _f(d))
    b = a + d
    sa, sb = np.sqrt(1 + a * a), np.sqrt(1 + b * b)
    same = (a >= 0) | (b <= 0)  # a and b do not straddle 0
    zero = d == 0
    dd = np.where(zero, 1.0, d)
    with np.errstate(invalid="ignore", divide="ignore"):
        # R1
        den1 = a * sb + b * sa
        w = d * (a + b) / np.where(den1 == 0, 1.0, den1)
        r1_same = np.where(den1 == 0, 1.0, _asinhc(w) * (a + b) / np.where(den1 == 0, 1.0, den1))
        r1_opp = (np.arcsinh(b) - np.arcsinh(a)) / dd
        R1 = np.where(zero, 1 / sa, np.where(same, r1_same, r1_opp))
        # R2 (always stable)
        R2 = (a + b) / (sa + sb)
        # R3: N/d with N = b sa - a sb
        den3 = b * sa + a * sb
        n_same = np.where(den3 == 0, 1.0, (a + b) / np.where(den3 == 0, 1.0, den3))
        n_opp = (b * sa - a * sb) / dd
        Nd = np.where(zero, 1 / sa, np.where(same, n_same, n_opp))
        R3 = Nd / (sa * sb)
        R4 = R2 / (sa * sb)
        # RG: P + R1, P = (b sb - a sa)/d
        denp = b * sb + a * sa
        p_same = np.where(denp == 0, 1.0, (a + b) * (1 + a * a + b * b) / np.where(denp == 0, 1.0, denp))
        p_opp = (b * sb - a * sa) / dd
        P = np.where(zero, (1 + 2 * a * a) / sa, np.where(same, p_same, p_opp))
        RG = P + R1
    return R1, R2, R3, R4, RG


def _two_sq(a):
    """Error-free square (Dekker): a*a = p + e exactly (Rust: use f64::mul_add)."""
    a = _f(a)
    p = a * a
    t = 134217729.0 * a
    hi = t - (t - a)
    lo = a - hi
    e = ((hi * hi - p) + 2.0 * hi * lo) + lo * lo
    return p, e


def _two_sum(a, b):
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


def _sq_diff(L, *xs):
    """L^2 - sum(x^2) with compensated arithmetic: accurate even when the result is tiny
    compared with L^2 (taut cable: L -> chord; near-vertical cable: L -> |h|)."""
    s, err = _two_sq(L)
    for x in xs:
        p, e = _two_sq(x)
        s, e2 = _two_sum(s, -p)
        err = err - e + e2
    return s + err


def _ea(EA):
    return np.inf if EA is None else _f(EA)


# --------------------------------------------------------------------------------------
# Single cable: inextensible catenary of the paper (Eqs. 4-7)
# --------------------------------------------------------------------------------------

@dataclass
class CatenaryCable:
    """One (or a broadcast array of) inextensible catenary cable(s) in plane coordinates.

    Fields (arrays of the broadcast input shape):
    ``s, h, H, q`` inputs; ``k = H/q``, ``c1, c2`` constants of Eq. (5)-(6) (inf/nan for
    q = 0); ``u = q s/(2H)``; ``m`` mid-span parameter (``sh m = h/(s sh(u)/u)``);
    ``length`` arc length S (Eq. 7); ``chord`` sqrt(s^2 + h^2);
    ``slope_base``, ``slope_platform`` dz/dx at x = 0 and x = s;
    ``V`` vertical force on the platform (+ up); ``V_base`` vertical force on the base
    anchor (+ up); ``T_platform``, ``T_base`` tension magnitudes at the two ends;
    ``sag`` maximum vertical distance of the cable below the chord, at ``x_sag``;
    ``x_low, z_low`` lowest point of the (extended) catenary (may lie outside [0, s]);
    ``x_centroid`` horizontal position of the cable's centre of gravity;
    ``platform_share`` = q S x_centroid / s = the part of the cable weight carried by the
    platform in the paper's Eq. (3) (``V = -H h/s - platform_share``);
    ``status`` "ok" / "drooping" / "slack" / (inverse problem) "too_short", "taut",
    "vertical".
    """

    s: np.ndarray
    h: np.ndarray
    H: np.ndarray
    q: np.ndarray
    k: np.ndarray
    c1: np.ndarray
    c2: np.ndarray
    u: np.ndarray
    m: np.ndarray
    length: np.ndarray
    chord: np.ndarray
    slope_base: np.ndarray
    slope_platform: np.ndarray
    V: np.ndarray
    V_base: np.ndarray
    T_platform: np.ndarray
    T_base: np.ndarray
    sag: np.ndarray
    x_sag: np.ndarray
    x_low: np.ndarray
    z_low: np.ndarray
    x_centroid: np.ndarray
    platform_share: np.ndarray
    status: np.ndarray

    def z(self, x):
        """Cable height z(x) (Eq. 5) in the stable form ``z = x shc(x u/s) sh(m - u + x u/s)``,
        equal to ``k ch(x/k + c2) + c1``."""
        x = _f(x)
        with np.errstate(all="ignore"):
            t = x * self.u / self.s
            return x * _shc(t) * np.sinh(self.m - self.u + t)


def _status(H, V):
    H, V = np.broadcast_arrays(_f(H), _f(V))
    st = np.full(H.shape, OK, dtype=object)
    st[V <= 0] = DROOPING
    st[~(H > 0)] = SLACK
    return st


def catenary_from_H(s, h, H, q):
    """Inextensible catenary through (0, 0) and (s, h) with horizontal tension H > 0.

    Implements Eqs. (5)-(7) of Su et al. (2001) in closed form (see the module docstring):
    ``sh(m) = h/(s sh(u)/u)``, ``u = q s/(2H)``, ``c2 = m - u``, ``c1 = -k ch(c2)``,
    ``S = sqrt(h^2 + (s sh(u)/u)^2)`` (Eq. 7), ``V = -H sh(c2 + s/k)``,
    ``V_base = H sh(c2)``. Requires s > 0 (a vertical cable has H = 0: use
    :func:`catenary_from_length`). Accepts broadcastable arrays; ``q = 0`` gives the
    straight massless cable. H <= 0 gives status "slack" and NaN results.
    """
    with np.errstate(all="ignore"):
        return _catenary_from_H(s, h, H, q)


def _catenary_from_H(s, h, H, q):
    s, h, H, q = np.broadcast_arrays(_f(s), _f(h), _f(H), _f(q))
    good = (H > 0) & (s > 0)
    Hs = np.where(good, H, 1.0)
    ss = np.where(s > 0, s, 1.0)
    u = q * ss / (2 * Hs)
    psi = _shc(u)
    D = ss * psi                       # = 2k sh(u)
    S = np.hypot(h, D)
    m = np.arcsinh(h / D)
    phi = _ucoth(u)
    hv = Hs * h / ss * phi             # (H h/s) u coth u = (q h/2) coth u
    V = -hv - q * S / 2
    Vb = hv - q * S / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.where(q > 0, Hs / np.where(q > 0, q, 1.0), np.inf)
        c2 = np.where(q > 0, m - u, np.nan)
        c1 = np.where(q > 0, -k * np.cosh(c2), np.nan)
    slope_b = Vb / Hs
    slope_p = -V / Hs
    # point where the tangent is parallel to the chord: x_sag = s/2 + k xi,
    # xi = asinh(h/s) - asinh(h/(s psi)); k xi = (s/2) (xi/u), stable for u -> 0
    x_ = h / ss
    y_ = h / D
    sx, sy = np.sqrt(1 + x_ * x_), np.sqrt(1 + y_ * y_)
    den = x_ * sy + y_ * sx
    # (x - y)/u = (h/s)(psi - 1)/(u psi)
    dxy_over_u = x_ * _shc_m1_over_u(u) / psi
    with np.errstate(divide="ignore", invalid="ignore"):
        w_over_u = np.where(den != 0, dxy_over_u * (x_ + y_) / np.where(den != 0, den, 1.0), 0.0)
    xi_over_u = _asinhc(w_over_u * u) * w_over_u
    x_sag = ss / 2 + ss / 2 * xi_over_u
    cab = CatenaryCable(s=s, h=h, H=H, q=q, k=k, c1=c1, c2=c2, u=u, m=m, length=S,
                        chord=np.hypot(s, h), slope_base=slope_b, slope_platform=slope_p,
                        V=V, V_base=Vb, T_platform=np.hypot(Hs, V), T_base=np.hypot(Hs, Vb),
                        sag=np.zeros_like(S), x_sag=x_sag, x_low=np.zeros_like(S),
                        z_low=np.zeros_like(S), x_centroid=np.zeros_like(S),
                        platform_share=np.zeros_like(S), status=_status(H, V))
    cab.s = ss
    cab.sag = h / ss * x_sag - cab.z(x_sag)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_low = np.where(u > 0, ss / 2 - ss / (2 * np.where(u > 0, u, 1.0)) * m,
                         np.where(m == 0, np.nan, -np.sign(m) * np.inf))
    cab.x_low = x_low
    cab.z_low = np.where(np.isfinite(x_low), cab.z(np.where(np.isfinite(x_low), x_low, 0.0)),
                         -np.inf)
    # centroid (x_bar = int x dS / S): q S x_bar = -(s V + h H); stable form
    cab.x_centroid = ss / 2 + h * ss / (2 * S) * _coth_minus_inv(u)
    cab.platform_share = q * S * cab.x_centroid / ss
    cab.s = s
    if not np.all(good):
        bad = ~good
        for name in ("k", "c1", "c2", "u", "m", "length", "slope_base", "slope_platform", "V",
                     "V_base", "T_platform", "T_base", "sag", "x_sag", "x_low", "z_low",
                     "x_centroid", "platform_share"):
            arr = np.array(getattr(cab, name), dtype=float)
            arr[bad] = np.nan
            setattr(cab, name, arr)
        st = np.array(cab.status, dtype=object)
        st[(s <= 0) & (H > 0)] = VERTICAL
        cab.status = st
    return cab


def catenary_dV_dH(s, h, H, q):
    """Derivative dV/dH of the platform-end vertical force of the inextensible catenary at
    fixed anchors (used by the Newton Jacobian).

    ``dV/dH = -(h/s)/psi^2 + s psi (u ch u - sh u)/S`` with psi = sh(u)/u, from
    ``V = -(H h/s) u coth u - q S/2`` and ``du/dH = -u/H``.
    """
    s, h, H, q = np.broadcast_arrays(_f(s), _f(h), _f(H), _f(q))
    u = q * s / (2 * H)
    psi = _shc(u)
    S = np.hypot(h, s * psi)
    return -(h / s) / psi**2 + s * psi * _ucosh_minus_sinh(u) / S


def _solve_shc(eps):
    """Solve sinh(u)/u = 1 + eps for u >= 0 (eps >= 0), vectorised.

    Newton on the increasing convex function f(u) = log(sinh(u)/u) - log1p(eps), started
    above the root (u0 = sqrt(6 eps) is an upper bound because sinh(u)/u >= 1 + u^2/6),
    so the iterates decrease monotonically to the root: no bracketing failure possible.
    """
    eps = _f(eps)
    target = np.log1p(eps)
    u = np.sqrt(6.0 * eps)
    ub = 2.0 * np.log(2.0 * (1.0 + eps)) + 1.0  # tighter for large eps, if it is an upper bound
    u = np.where((_log_shc(ub) >= target) & (ub < u), ub, u)
    for _ in range(200):
        f = _log_shc(u) - target
        fp = _coth_minus_inv(u)
        with np.errstate(divide="ignore", invalid="ignore"):
            du = np.where((u > 0) & (fp > 0), f / np.where(fp > 0, fp, 1.0), 0.0)
        du = np.maximum(du, 0.0)  # from above: never step upwards (rounding guard)
        u_new = u - du
        if np.all(du <= 4e-16 * np.maximum(u, 1e-300)):
            u = u_new
            break
        u = u_new
    return u


def catenary_from_length(s, h, L, q):
    """Inverse problem of the inextensible catenary: given the span (s, h), the cable length
    L and the weight per length q, find H (and everything else).

    ``S^2 = h^2 + (s sh(u)/u)^2`` (Eq. 7 in closed form) gives ``sh(u)/u = D/s``,
    ``D = sqrt(L^2 - h^2)``, solved by :func:`_solve_shc` (monotone Newton, accurate for
    the taut cable L -> chord and the near-vertical cable s -> 0); then ``H = q s/(2u)``.

    Special cases (status): L < chord -> "too_short" (NaN); L = chord -> "taut" (H = inf);
    s = 0 -> "vertical" (H = 0, V = -q (L + h)/2, V_base = q (h - L)/2: the strand below
    the platform anchor hangs from it); q = 0 and L > chord -> "slack" (H = V = 0).
    """
    s, h, L, q = np.broadcast_arrays(_f(s), _f(h), _f(L), _f(q))
    c = np.hypot(s, h)
    ah = np.abs(h)
    # L^2 - s^2 - h^2 without cancellation (the taut cable is ill-conditioned otherwise)
    d2 = _sq_diff(L, s, h)
    # L equal to the chord to rounding (|L^2 - c^2| <= 4 ulp of L^2) counts as taut
    d2 = np.where(np.abs(d2) <= 4 * np.finfo(float).eps * L * L, 0.0, d2)
    D = np.sqrt(np.maximum(d2 + s * s, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        eps = np.where(s > 0, d2 / ((D + s) * np.where(s > 0, s, 1.0)), np.nan)
    regular = (s > 0) & (d2 > 0) & (q > 0)
    u = _solve_shc(np.where(regular, eps, 1.0))
    H = np.where(regular, q * s / (2 * np.where(regular, u, 1.0)), np.nan)
    cab = catenary_from_H(np.where(regular, s, 1.0), np.where(regular, h, -1.0),
                          np.where(regular, H, 1.0), np.where(regular, q, 1.0))
    if np.all(regular):
        return cab
    # fill the special cases
    names = [f.name for f in cab.__dataclass_fields__.values() if f.name not in ("status",)]
    out = {n: np.array(getattr(cab, n), dtype=float) for n in names}
    st = np.array(cab.status, dtype=object)
    for n in ("s", "h", "q"):
        out[n] = np.array({"s": s, "h": h, "q": q}[n], dtype=float)
    out["chord"] = c
    out["H"] = H
    irr = ~regular
    for n in names:
        if n not in ("s", "h", "q", "chord"):
            out[n][irr] = np.nan
    out["length"][irr] = L[irr]
    short = ((d2 < 0) & (s > 0)) | ((s == 0) & (L < ah))
    taut = (d2 == 0) & (s > 0)
    vert = (s == 0) & (L >= ah)
    massless_slack = (s > 0) & (d2 > 0) & (q == 0)
    st[short] = TOO_SHORT
    st[taut] = TAUT
    out["H"][taut] = np.inf
    out["u"][taut] = 0.0
    st[vert] = VERTICAL
    out["H"][vert] = 0.0
    out["V"][vert] = -q[vert] * (L[vert] + h[vert]) / 2
    out["V_base"][vert] = q[vert] * (h[vert] - L[vert]) / 2
    out["T_platform"][vert] = np.abs(out["V"][vert])
    out["T_base"][vert] = np.abs(out["V_base"][vert])
    out["x_centroid"][vert] = 0.0
    st[massless_slack] = SLACK
    for n in ("H", "V", "V_base", "T_platform", "T_base"):
        out[n][massless_slack] = 0.0
    res = CatenaryCable(status=st, **out)
    return res


def catenary_curve(s, h, H, q, n=101):
    """Points (x, z) of the catenary (Eq. 5) in plane coordinates, n samples, scalars only."""
    cab = catenary_from_H(float(s), float(h), float(H), float(q))
    x = np.linspace(0.0, float(s), n)
    return x, cab.z(x)


def catenary_curve_world(a, b, H, q, n=101):
    """World-frame points (n, 3) of the inextensible catenary from base anchor ``a`` to the
    platform anchor ``b`` (world coordinates) with horizontal tension H."""
    a, b = _f(a), _f(b)
    d = b - a
    s = np.hypot(d[0], d[1])
    e = d[:2] / s
    x, z = catenary_curve(s, d[2], H, q, n)
    return np.column_stack([a[0] + x * e[0], a[1] + x * e[1], a[2] + z])


# --------------------------------------------------------------------------------------
# Single cable: elastic catenary (Irvine) and straight cable
# --------------------------------------------------------------------------------------

def elastic_catenary_endpoint(H, V, L0, q, EA=None):
    """Platform-anchor position (s, h) relative to the base anchor of an elastic catenary
    with horizontal tension H > 0, platform-end vertical force V (on the platform, + up),
    unstretched length L0, weight per unstretched length q and axial stiffness EA
    (None/inf = inextensible)::

        s = H L0/EA + (H/q)[asinh((V + q L0)/H) - asinh(V/H)]
        h = -(V L0 + q L0^2/2)/EA + (H/q)[sqrt(1 + (V/H)^2) - sqrt(1 + ((V + q L0)/H)^2)]

    evaluated through divided differences (:func:`_ratios`) so that q -> 0 is exact:
    ``s = H L0/EA + L0 R1``, ``h = -(V L0 + q L0^2/2)/EA - L0 R2``.
    """
    H, V, L0, q = np.broadcast_arrays(_f(H), _f(V), _f(L0), _f(q))
    EA = _ea(EA)
    a = V / H
    d = q * L0 / H
    R1, R2, _, _, _ = _ratios(a, d)
    s = H * L0 / EA + L0 * R1
    h = -(V * L0 + q * L0**2 / 2) / EA - L0 * R2
    return s, h


def elastic_catenary_jacobian(H, V, L0, q, EA=None):
    """Analytic partial derivatives of :func:`elastic_catenary_endpoint`, shape (..., 2, 3):
    rows (s, h), columns (H, V, L0)::

        ds/dH  = L0/EA + (L0/H)(R1 - R3)      ds/dV = -(L0/H) R4     ds/dL0 = H/EA + 1/sqrt(1+b^2)
        dh/dH  = (L0/H) R4                    dh/dV = -L0/EA - (L0/H) R3
        dh/dL0 = -(V + q L0)/EA - b/sqrt(1+b^2)

    with a = V/H, b = (V + q L0)/H and the divided differences of :func:`_ratios`
    (note ds/dV = -dh/dH: the flexibility matrix is symmetric up to sign convention).
    """
    H, V, L0, q = np.broadcast_arrays(_f(H), _f(V), _f(L0), _f(q))
    EA = _ea(EA)
    a = V / H
    d = q * L0 / H
    b = a + d
    R1, R2, R3, R4, _ = _ratios(a, d)
    sb = np.sqrt(1 + b * b)
    J = np.empty(H.shape + (2, 3))
    J[..., 0, 0] = L0 / EA + L0 / H * (R1 - R3)
    J[..., 0, 1] = -L0 / H * R4
    J[..., 0, 2] = H / EA + 1 / sb
    J[..., 1, 0] = L0 / H * R4
    J[..., 1, 1] = -L0 / EA - L0 / H * R3
    J[..., 1, 2] = -(V + q * L0) / EA - b / sb
    return J


def elastic_catenary_stretched_length(H, V, L0, q, EA=None):
    """Stretched arc length ``L = L0 + (1/EA) int_0^L0 T dsigma``
    ``= L0 + (H L0/(2 EA)) (G(b) - G(a))/(b - a)``, G(t) = t sqrt(1+t^2) + asinh(t)."""
    H, V, L0, q = np.broadcast_arrays(_f(H), _f(V), _f(L0), _f(q))
    EA = _ea(EA)
    a = V / H
    d = q * L0 / H
    *_, RG = _ratios(a, d)
    return L0 + H * L0 / (2 * EA) * RG


def elastic_catenary_tensions(H, V, L0, q):
    """Tension magnitudes (T_platform, T_base) and the base-anchor vertical force V_base
    (on the base, + up) of a cable with end forces (H, V): ``V_base = -(V + q L0)``."""
    H, V, L0, q = np.broadcast_arrays(_f(H), _f(V), _f(L0), _f(q))
    Vb = -(V + q * L0)
    return np.hypot(H, V), np.hypot(H, Vb), Vb


def elastic_catenary_solve(s, h, L0, q, EA=None, tol=1e-13, max_iter=100):
    """Inverse problem of the elastic catenary, scalars: given the span (s > 0, h), the
    unstretched length L0, q and EA, find (H, V) with ``endpoint(H, V, L0) = (s, h)``.

    Damped Newton on (log H, V) with the analytic Jacobian. Initial guess: the inextensible
    catenary of length L0 if L0 > chord, else the straight elastic cable
    (T = EA (chord/L0 - 1)). Returns ``(H, V, info)`` with info = dict(converged,
    iterations, residual, status).
    """
    s, h, L0, q = float(s), float(h), float(L0), float(q)
    EAv = np.inf if EA is None else float(EA)
    c = np.hypot(s, h)
    if L0 > c * (1 + 1e-9):
        cab = catenary_from_length(s, h, L0, q)
        H, V = float(cab.H), float(cab.V)
        if np.isfinite(EAv):
            # slightly lower tension: the elastic cable is longer than L0
            T = float(cab.T_platform)
            cab2 = catenary_from_length(s, h, L0 * (1 + min(T / EAv, 0.5)), q)
            if np.isfinite(cab2.H):
                H, V = float(cab2.H), float(cab2.V)
    else:
        if not np.isfinite(EAv):
            return np.nan, np.nan, dict(converged=False, iterations=0, residual=np.nan,
                                        status=TOO_SHORT if L0 < c else TAUT)
        T = EAv * (c / L0 - 1) + q * L0
        H, V = T * s / c, -T * h / c - q * L0 / 2
    x = np.array([np.log(H), V])
    scale = max(c, 1.0)

    def res(x):
        sp, hp = elastic_catenary_endpoint(np.exp(x[0]), x[1], L0, q, EAv)
        return np.array([sp - s, hp - h])

    r = res(x)
    it = 0
    for it in range(1, max_iter + 1):
        J = elastic_catenary_jacobian(np.exp(x[0]), x[1], L0, q, EAv)[:, :2].copy()
        J[:, 0] *= np.exp(x[0])
        dx = np.linalg.solve(J, -r)
        lam = 1.0
        nr = np.linalg.norm(r)
        for _ in range(60):
            xn = x + lam * dx
            rn = res(xn)
            if np.all(np.isfinite(rn)) and np.linalg.norm(rn) < nr * (1 - 1e-4 * lam) or nr == 0:
                break
            lam *= 0.5
        x, r = xn, rn
        if np.linalg.norm(r) <= tol * scale or np.all(np.abs(lam * dx) <= 1e-15 * (np.abs(x) + 1)):
            break
    H, V = float(np.exp(x[0])), float(x[1])
    conv = bool(np.linalg.norm(r) <= 1e-9 * scale)
    return H, V, dict(converged=conv, iterations=it, residual=float(np.linalg.norm(r)),
                      status=str(_status(H, V)[()]))


def straight_cable_forces(s, h, T):
    """Straight massless cable with tension T along the chord: returns (H, V) with
    ``H = T s/c``, ``V = -T h/c`` (c = chord); V_base = -V."""
    s, h, T = np.broadcast_arrays(_f(s), _f(h), _f(T))
    c = np.hypot(s, h)
    return T * s / c, -T * h / c


def straight_elastic_tension(chord, L0, EA):
    """Linear-elastic straight massless cable: ``T = EA (chord/L0 - 1)``; T <= 0 means slack
    (returned as is, the caller flags it)."""
    return _f(EA) * (_f(chord) / _f(L0) - 1.0)


def straight_elastic_endpoint(H, V, L0, EA=None):
    """End point of a straight massless linear-elastic cable (the q -> 0 limit of
    :func:`elastic_catenary_endpoint`): ``(s, h) = L0 (1 + T/EA) (H, -V)/T``."""
    H, V, L0 = np.broadcast_arrays(_f(H), _f(V), _f(L0))
    EA = _ea(EA)
    T = np.hypot(H, V)
    f = L0 * (1 + T / EA) / T
    return H * f, -V * f


# --------------------------------------------------------------------------------------
# FAST preset and trajectory (CONVENTIONS.md)
# --------------------------------------------------------------------------------------

#: Home pose of the FAST cabin, [x, y, z, alpha, beta, gamma] (m, rad).
FAST_HOME_POSE = np.array([0.0, 0.0, -150.0, 0.0, 0.0, 0.0])


def fast_2001_geometry():
    """The FAST feed cabin of Su et al. (2001) in SI, exactly per ``CONVENTIONS.md``.

    Returns ``(base (6, 3), platform (6, 3), mass, q_weight)``: base anchors on towers of
    radius 250 m with tops at z = 0 at angles c - 10 deg, c + 10 deg for c = 0, 120, 240 deg
    (cable order i = 0..5: -10, +10, 110, 130, 230, 250 deg); cabin anchors on radius 3 m in
    the cabin plane (platform z = 0), base c -/+ 10 deg cabled to cabin c -/+ 50 deg; cabin
    mass 20 000 kg (weight at p); cable weight per length q = 0.0628 kg/cm = 6.28 kg/m
    times g = 61.58 N/m. The paper's Fig. 3 (the layout) is missing from the available
    text: this is the classical semi-regular 6-6 layout.
    """
    base, plat = [], []
    for c in (0.0, 120.0, 240.0):
        for sgn in (-1.0, 1.0):
            ab = np.radians(c + 10.0 * sgn)
            pb = np.radians(c + 50.0 * sgn)
            base.append([250.0 * np.cos(ab), 250.0 * np.sin(ab), 0.0])
            plat.append([3.0 * np.cos(pb), 3.0 * np.sin(pb), 0.0])
    return np.array(base), np.array(plat), 20_000.0, 6.28 * G0


def fast_2001_trajectory(t):
    """Pose(s) of the FAST example trajectory (CONVENTIONS.md; Su Eq. 8 in parakin's frame):
    ``p(t) = p0 + (0.01, -0.01, -0.005) t`` m and ``R(t) = T Rzyx(w t, w t, w t) T`` with
    w = 0.00075 rad/s, T = diag(1, -1, -1). Since T Rz(a) T = Rz(-a), T Ry(b) T = Ry(-b),
    T Rx(c) T = Rx(c), the pose angles are (alpha, beta, gamma) = (-w t, -w t, +w t).
    ``t`` scalar -> (6,), array (N,) -> (N, 6)."""
    t = _f(t)
    w = 0.00075
    out = np.stack([0.01 * t, -0.01 * t, -150.0 - 0.005 * t, -w * t, -w * t, w * t], axis=-1)
    return out


# --------------------------------------------------------------------------------------
# Platform statics with sagging cables (Eq. 1-3), m = 6
# --------------------------------------------------------------------------------------

@dataclass
class CatenaryStatics:
    """Result of :func:`catenary_statics` (arrays with a leading N for a batch of poses).

    ``H`` horizontal tensions (m,); ``V`` vertical force on the platform (+ up);
    ``V_base`` vertical force on the base anchor (+ up); ``T_platform``, ``T_base`` tension
    magnitudes at the two ends; ``lengths`` catenary (stretched) arc lengths S_i (Eq. 7);
    ``unstretched`` unstretched lengths L0_i (= lengths when inextensible); ``straight``
    chord lengths S_li = |l_i| (Eq. 12); ``delta`` = lengths - straight (Eq. 13);
    ``sag`` max vertical sag below the chord (NaN for the elastic model); ``status``
    per-cable status strings; ``converged``; ``iterations``; ``residual`` = max-norm of the
    equilibrium residual [N, N m] (and end-point residual [m] for the elastic model);
    ``method``.
    """

    H: np.ndarray
    V: np.ndarray
    V_base: np.ndarray
    T_platform: np.ndarray
    T_base: np.ndarray
    lengths: np.ndarray
    unstretched: np.ndarray
    straight: np.ndarray
    delta: np.ndarray
    sag: np.ndarray
    status: np.ndarray
    converged: np.ndarray
    iterations: np.ndarray
    residual: np.ndarray
    method: str = ""
    extra: dict = field(default_factory=dict)


def _per_cable(x, m):
    return np.broadcast_to(_f(x), (m,)).copy()


def cable_plane_geometry(base, platform, pose):
    """Per-cable plane geometry at one pose (6,): returns dict with ``rb`` (m, 3) = R b_i,
    ``l`` (m, 3) cable vectors (Eq. 9), ``s`` horizontal spans, ``h`` height differences
    (platform anchor minus base anchor), ``e`` (m, 3) horizontal unit vectors from base to
    platform anchor, ``chord`` straight lengths (Eq. 12)."""
    pose = _f(pose)
    R = rotation_zyx(pose[3], pose[4], pose[5])
    rb = _f(platform) @ R.T
    l = pose[:3] + rb - _f(base)
    s = np.hypot(l[:, 0], l[:, 1])
    e = np.zeros_like(l)
    with np.errstate(invalid="ignore", divide="ignore"):
        e[:, 0] = l[:, 0] / s
        e[:, 1] = l[:, 1] / s
    return dict(R=R, rb=rb, l=l, s=s, h=l[:, 2], e=e, chord=np.linalg.norm(l, axis=1))


def _external_wrench(mass, g, com_world):
    """Gravity wrench acting on the platform, about p: [F; M]."""
    F = np.array([0.0, 0.0, -mass * g])
    return np.concatenate([F, np.cross(com_world, F)])


def straight_statics(base, platform, mass, pose, g=G0, com=None, wrench=None):
    """Massless straight-cable statics ``J^T f = w`` (Su Eq. 45, CONVENTIONS) for m = 6.
    Returns the tensions f (6,) (or (N, 6)); w = platform weight at the COM unless given."""
    pose = _f(pose)
    if pose.ndim == 2:
        return np.array([straight_statics(base, platform, mass, p, g, com, wrench) for p in pose])
    J = cable_jacobian(base, platform, pose)
    if wrench is None:
        R = rotation_zyx(pose[3], pose[4], pose[5])
        comw = R @ (np.zeros(3) if com is None else _f(com))
        wrench = _external_wrench(mass, g, comw)
    return np.linalg.solve(J.T, _f(wrench))


def _equilibrium_residual(geo, H, V, w_ext):
    """[sum f_i + F_ext; sum rb_i x f_i + M_ext], f_i = -H_i e_i + V_i z."""
    f = -H[:, None] * geo["e"] + V[:, None] * np.array([0.0, 0.0, 1.0])
    return np.concatenate([f.sum(0), np.cross(geo["rb"], f).sum(0)]) + w_ext


def _wrench_columns(geo, dir_vecs):
    """Columns [d_i; rb_i x d_i] (6, m) of unit forces d_i applied at the anchors."""
    return np.vstack([dir_vecs.T, np.cross(geo["rb"], dir_vecs).T])


def _inextensible_one(base, platform, q, pose, w_ext, method, tol, max_iter):
    geo = cable_plane_geometry(base, platform, pose)
    m = len(geo["s"])
    s, h = geo["s"], geo["h"]
    zhat = np.array([0.0, 0.0, 1.0])
    J = cable_jacobian(base, platform, pose)  # rows [u_i, rb_i x u_i]
    # straight massless initial guess: cable forces -f_i u_i, so sum(-f_i u_i) + F = 0
    # and the moments give J^T f = w_ext; its horizontal components are H_i = f_i s_i/|l_i|
    f0 = np.linalg.solve(J.T, w_ext)
    H = f0 * s / geo["chord"]
    H_massless = H.copy()
    scale = max(np.abs(w_ext[:3]).max(), np.abs(q * geo["chord"]).sum(), 1.0)
    it = 0
    converged = False
    H0_bad = bool(np.any(~(H > 0)))
    if H0_bad:
        # some straight cable would push: try anyway from a clamped guess (the cable
        # weights could in principle rescue it); if that fails, report the massless signs
        H = np.where(H > 0, H, 0.05 * np.abs(H).max())

    def resid(Hv):
        cab = catenary_from_H(s, h, Hv, q)
        return _equilibrium_residual(geo, Hv, cab.V, w_ext)

    if method == "fixed_point":
        # Paper's iteration (Eq. 1-3): A H = B with A = J^T diag(chord/s) (geometry only),
        # B = w_ext - sum_i q S_i xbar_i / s_i [z; rb_i x z]  (cable weights, from the shapes)
        Zcols = _wrench_columns(geo, np.tile(zhat, (m, 1)))
        for it in range(1, max_iter + 1):
            cab = catenary_from_H(s, h, H, q)
            B = w_ext - Zcols @ cab.platform_share
            t = np.linalg.solve(J.T, B)
            Hn = t * s / geo["chord"]
            dH = np.abs(Hn - H).max()
            H = Hn
            if np.any(~(H > 0)):
                break
            if dH <= tol * np.abs(H).max():
                converged = True
                break
    elif method == "newton":
        r = resid(H)
        for it in range(1, max_iter + 1):
            dV = catenary_dV_dH(s, h, H, q)
            G = -geo["e"] + dV[:, None] * zhat
            Jac = _wrench_columns(geo, G)
            dH = np.linalg.solve(Jac, -r)
            # keep H > 0: limit the step, then backtrack on the residual norm
            neg = dH < 0
            lam = 1.0
            if np.any(neg):
                lam = min(1.0, 0.9 * np.min(H[neg] / -dH[neg]))
            nr = np.abs(r).max()
            for _ in range(60):
                Hn = H + lam * dH
                rn = resid(Hn)
                if np.abs(rn).max() <= nr or nr <= tol * scale:
                    break
                lam *= 0.5
            step = np.abs(lam * dH).max()
            H, r = Hn, rn
            if np.abs(r).max() <= tol * scale or step <= tol * np.abs(H).max():
                converged = np.abs(r).max() <= 1e-8 * scale
                break
    elif method == "root":
        sol = optimize.root(lambda x: resid(np.exp(x)) / scale, np.log(H), method="hybr",
                            options=dict(xtol=1e-14, maxfev=2000))
        H = np.exp(sol.x)
        it = int(sol.nfev)
        converged = True  # judged below on the residual
    else:
        raise ValueError(f"unknown method {method!r}")
    cab = catenary_from_H(s, h, np.where(H > 0, H, np.nan), q)
    V = np.where(H > 0, cab.V, np.nan)
    res = np.abs(_equilibrium_residual(geo, H, V, w_ext)).max() if np.all(H > 0) else np.inf
    converged = bool(converged and np.all(H > 0) and res <= 1e-8 * scale)
    if H0_bad and not converged:
        H = H_massless
        cab = catenary_from_H(s, h, np.where(H > 0, H, np.nan), q)
        V = np.where(H > 0, cab.V, np.nan)
        res = np.inf
    status = _status(H, V)
    return dict(H=H, V=V, V_base=cab.V_base, T_platform=cab.T_platform, T_base=cab.T_base,
                lengths=cab.length, unstretched=cab.length, straight=geo["chord"],
                delta=cab.length - geo["chord"], sag=cab.sag, status=status,
                converged=converged, iterations=it, residual=res)


def _elastic_one(base, platform, q, EA, pose, w_ext, method, tol, max_iter):
    geo = cable_plane_geometry(base, platform, pose)
    m = len(geo["s"])
    s, h = geo["s"], geo["h"]
    zhat = np.array([0.0, 0.0, 1.0])
    # initial guess: inextensible solution, L0 shortened by the mean strain
    ini = _inextensible_one(base, platform, q, pose, w_ext, "newton", 1e-12, 100)
    scale = max(np.abs(w_ext[:3]).max(), np.abs(q * geo["chord"]).sum(), 1.0)
    if not np.all(ini["H"] > 0):
        H0, V0, L00 = np.full(m, np.nan), np.full(m, np.nan), np.full(m, np.nan)
    else:
        H0, V0 = ini["H"], ini["V"]
        L00 = ini["lengths"] / (1 + 0.5 * (ini["T_platform"] + ini["T_base"]) / EA)
    Zc = _wrench_columns(geo, np.tile(zhat, (m, 1)))
    Ec = _wrench_columns(geo, -geo["e"])

    def resid(x):
        H, V, L0 = x[:m], x[m:2 * m], x[2 * m:]
        sp, hp = elastic_catenary_endpoint(H, V, L0, q, EA)
        return np.concatenate([_equilibrium_residual(geo, H, V, w_ext) / scale, sp - s, hp - h])

    def jac(x):
        H, V, L0 = x[:m], x[m:2 * m], x[2 * m:]
        Jc = elastic_catenary_jacobian(H, V, L0, q, EA)
        Jm = np.zeros((6 + 2 * m, 3 * m))
        Jm[:6, :m] = Ec / scale
        Jm[:6, m:2 * m] = Zc / scale
        idx = np.arange(m)
        for r_, row in ((0, 6), (1, 6 + m)):
            Jm[row + idx, idx] = Jc[:, r_, 0]
            Jm[row + idx, m + idx] = Jc[:, r_, 1]
            Jm[row + idx, 2 * m + idx] = Jc[:, r_, 2]
        return Jm

    x = np.concatenate([H0, V0, L00])
    it = 0
    converged = False
    if not np.all(np.isfinite(x)):
        pass
    elif method == "newton":
        r = resid(x)
        for it in range(1, max_iter + 1):
            dx = np.linalg.solve(jac(x), -r)
            lam = 1.0
            neg = dx[:m] < 0
            if np.any(neg):
                lam = min(1.0, 0.9 * np.min(x[:m][neg] / -dx[:m][neg]))
            nr = np.abs(r).max()
            for _ in range(60):
                xn = x + lam * dx
                rn = resid(xn)
                if np.abs(rn).max() <= nr or nr <= tol:
                    break
                lam *= 0.5
            step = np.abs(lam * dx)
            x, r = xn, rn
            if np.abs(r).max() <= tol or np.all(step <= tol * (np.abs(x) + 1)):
                converged = True
                break
    elif method == "fixed_point":
        # generalised paper iteration: given H, each cable's (V, L0) follow from its two
        # end-point equations; then A H = B as in the inextensible case.
        J = cable_jacobian(base, platform, pose)
        H, V, L0 = H0.copy(), V0.copy(), L00.copy()
        for it in range(1, max_iter + 1):
            for i in range(m):
                y = np.array([V[i], L0[i]])
                for _ in range(50):
                    sp, hp = elastic_catenary_endpoint(H[i], y[0], y[1], q[i], EA[i])
                    rr = np.array([sp - s[i], hp - h[i]])
                    Jc = elastic_catenary_jacobian(H[i], y[0], y[1], q[i], EA[i])[:, 1:]
                    dy = np.linalg.solve(Jc, -rr)
                    y = y + dy
                    if np.abs(dy).max() <= 1e-15 * (np.abs(y).max() + 1):
                        break
                V[i], L0[i] = y
            share = -V - H * h / s
            t = np.linalg.solve(J.T, w_ext - Zc @ share)
            Hn = t * s / geo["chord"]
            dH = np.abs(Hn - H).max()
            H = Hn
            if np.any(~(H > 0)):
                break
            if dH <= tol * np.abs(H).max():
                converged = True
                break
        for i in range(m):  # final consistent (V, L0) for the last H
            if H[i] > 0:
                y = np.array([V[i], L0[i]])
                for _ in range(50):
                    sp, hp = elastic_catenary_endpoint(H[i], y[0], y[1], q[i], EA[i])
                    Jc = elastic_catenary_jacobian(H[i], y[0], y[1], q[i], EA[i])[:, 1:]
                    dy = np.linalg.solve(Jc, -np.array([sp - s[i], hp - h[i]]))
                    y = y + dy
                    if np.abs(dy).max() <= 1e-15 * (np.abs(y).max() + 1):
                        break
                V[i], L0[i] = y
        x = np.concatenate([H, V, L0])
    elif method == "root":
        sol = optimize.root(resid, x, jac=jac, method="hybr", options=dict(xtol=1e-14))
        x = sol.x
        it = int(sol.nfev)
        converged = True  # judged below on the residual (hybr may stop on xtol first)
    else:
        raise ValueError(f"unknown method {method!r}")
    H, V, L0 = x[:m], x[m:2 * m], x[2 * m:]
    ok = np.all(np.isfinite(x)) and np.all(H > 0)
    rvec = resid(x) if ok else np.full(6 + 2 * m, np.inf)
    res = max(np.abs(rvec[:6]).max() * scale, np.abs(rvec[6:]).max())
    converged = bool(converged and ok and np.abs(rvec).max() <= 1e-8)
    Tp, Tb, Vb = elastic_catenary_tensions(H, V, L0, q)
    Ls = elastic_catenary_stretched_length(H, V, L0, q, EA) if ok else np.full(m, np.nan)
    return dict(H=H, V=V, V_base=Vb, T_platform=Tp, T_base=Tb, lengths=Ls, unstretched=L0,
                straight=geo["chord"], delta=Ls - geo["chord"], sag=np.full(m, np.nan),
                status=_status(H, V), converged=converged, iterations=it, residual=res)


def catenary_statics(base, platform, mass, q_weight, pose, method="newton", EA=None,
                     com=None, g=G0, tol=1e-12, max_iter=100):
    """Platform equilibrium with six sagging cables at a given pose (inverse statics).

    Unknowns: the horizontal tensions H_i (inextensible: each cable's shape is fixed by its
    anchors and H_i, its length follows, Eqs. 5-7); with ``EA`` given, the unknowns are
    (H_i, V_i, L0_i), the 2 end-point equations per cable closing the system (the
    unstretched lengths a winch must pay out). Equations: the six equilibrium equations of
    the platform (Eq. 1): ``sum_i (-H_i e_i + V_i z) + F = 0`` and
    ``sum_i (R b_i) x (-H_i e_i + V_i z) + M = 0`` with the weight ``m g`` at the centre of
    mass ``p + R com``.

    Methods: ``"fixed_point"`` (the paper's iteration: H -> shapes -> cable-weight shares ->
    new H from the linear system A H = B of Eq. 1-3; A = J^T diag(|l_i|/s_i)),
    ``"newton"`` (analytic Jacobian, started from the straight massless solution),
    ``"root"`` (scipy.optimize.root, the oracle). All agree to ~1e-12.

    ``q_weight`` N/m scalar or (6,); ``EA`` N scalar, (6,) or None (inextensible);
    ``pose`` (6,) or (N, 6). Returns :class:`CatenaryStatics`. Cables whose H <= 0 or whose
    V <= 0 are flagged in ``status`` (slack / drooping), never hidden; ``converged`` is
    False when no equilibrium with H > 0 was found.
    """
    base, platform = _f(base), _f(platform)
    m = base.shape[0]
    if m != 6:
        raise ValueError("catenary_statics needs exactly 6 cables (square equilibrium system)")
    q = _per_cable(q_weight, m)
    EAv = None if EA is None else _per_cable(EA, m)
    pose = _f(pose)
    poses = pose[None] if pose.ndim == 1 else pose
    rows = []
    for p in poses:
        R = rotation_zyx(p[3], p[4], p[5])
        comw = R @ (np.zeros(3) if com is None else _f(com))
        w_ext = _external_wrench(mass, g, comw)
        if EAv is None:
            rows.append(_inextensible_one(base, platform, q, p, w_ext, method, tol, max_iter))
        else:
            rows.append(_elastic_one(base, platform, q, EAv, p, w_ext, method, tol, max_iter))
    keys = rows[0].keys()
    if pose.ndim == 1:
        out = {k: rows[0][k] for k in keys}
        out["converged"] = np.bool_(out["converged"])
    else:
        out = {k: np.array([r[k] for r in rows]) for k in keys}
    out["status"] = np.array(out["status"], dtype=object)
    return CatenaryStatics(method=method, **out)


def catenary_forward_statics(base, platform, mass, q_weight, L0, EA=None, pose0=None,
                             com=None, g=G0, tol=1e-12):
    """Forward statics (reference only, slow): given the unstretched cable lengths L0 (6,)
    find the equilibrium pose and the end forces.

    Unknowns: pose (6) and (H_i, V_i) (12); equations: the six equilibrium equations and
    the 2 x 6 end-point equations ``elastic_catenary_endpoint(H_i, V_i, L0_i) = (s_i, h_i)
    (pose)`` (EA None = inextensible). Solved with scipy.optimize.root (hybr) from
    ``pose0`` (default: FAST home pose) with (H, V) initialised by the inverse statics at
    pose0. Returns ``(pose, CatenaryStatics at that pose, info)``.
    """
    base, platform = _f(base), _f(platform)
    m = base.shape[0]
    q = _per_cable(q_weight, m)
    L0 = _f(L0)
    EAv = np.inf if EA is None else _per_cable(EA, m)
    pose0 = FAST_HOME_POSE.copy() if pose0 is None else _f(pose0).copy()
    ini = catenary_statics(base, platform, mass, q, pose0, EA=EA, com=com, g=g)
    Hs = mass * g / m
    Lsc = np.abs(L0).max()

    def unpack(x):
        pose = np.concatenate([x[:3] * Lsc, x[3:6]])
        return pose, x[6:6 + m] * Hs, x[6 + m:] * Hs

    def resid(x):
        pose, H, V = unpack(x)
        geo = cable_plane_geometry(base, platform, pose)
        R = geo["R"]
        comw = R @ (np.zeros(3) if com is None else _f(com))
        w_ext = _external_wrench(mass, g, comw)
        sp, hp = elastic_catenary_endpoint(np.abs(H), V, L0, q, EAv)
        return np.concatenate([_equilibrium_residual(geo, H, V, w_ext) / (mass * g),
                               (sp - geo["s"]) / Lsc, (hp - geo["h"]) / Lsc])

    x0 = np.concatenate([pose0[:3] / Lsc, pose0[3:], ini.H / Hs, ini.V / Hs])
    sol = optimize.root(resid, x0, method="hybr", options=dict(xtol=1e-15, maxfev=20000))
    pose, H, V = unpack(sol.x)
    res = np.abs(resid(sol.x)).max()
    st = catenary_statics(base, platform, mass, q, pose, EA=EA, com=com, g=g)
    info = dict(converged=bool(res < 1e-9 and np.all(H > 0)), residual=float(res),
                nfev=int(sol.nfev), H=H, V=V)
    return pose, st, info


# --------------------------------------------------------------------------------------
# Approximation error of the straight-line model (Eq. 13)
# --------------------------------------------------------------------------------------

def approximation_error(base, platform, mass, q_weight, poses, EA=None, method="newton"):
    """Eq. (13): ``S_i - S_li`` (catenary length minus straight length), shape (N, m) for
    poses (N, 6) ((m,) for one pose); with EA: unstretched length minus chord is in
    ``catenary_statics(...).unstretched - .straight``."""
    st = catenary_statics(base, platform, mass, q_weight, poses, method=method, EA=EA)
    return st.delta


def fast_2001_workspace_grid(xy=(-10.0, -5.0, 0.0, 5.0, 10.0), z=(-155.0, -150.0, -145.0),
                             angles=(-0.15, 0.0, 0.15)):
    """A documented stand-in for the paper's (undefined) "six-dimensional tracking
    workspace": the Cartesian product of x, y in ``xy`` (m), z in ``z`` (m) and each of
    alpha, beta, gamma in ``angles`` (rad). Default: 5 x 5 x 3 x 3^3 = 2025 poses, a box
    enclosing the 200 s trajectory (offsets up to (2, -2, -1) m, angles 0.15 rad) with
    margin. Returns (N, 6)."""
    g = np.meshgrid(xy, xy, z, angles, angles, angles, indexing="ij")
    return np.stack([a.ravel() for a in g], axis=-1)


@lru_cache(maxsize=8)
def _fast_trajectory_analysis(t_end=200.0, n=201, q_scale=1.0, w_scale=1.0):
    base, plat, mass, q = fast_2001_geometry()
    t = np.linspace(0.0, t_end, n)
    st = catenary_statics(base, plat, mass * w_scale, q * q_scale, fast_2001_trajectory(t))
    return t, st


@lru_cache(maxsize=2)
def _fast_grid_analysis(key=None):
    base, plat, mass, q = fast_2001_geometry()
    poses = fast_2001_workspace_grid() if key is None else np.array(key)
    return poses, catenary_statics(base, plat, mass, q, poses)


def fast_2001_approximation_error(t_end=200.0, n=201, grid=None):
    """Eq. (13) for the FAST preset: max |S_i - S_li| along the example trajectory
    (t in [0, t_end] s, n samples) and over a workspace grid (default
    :func:`fast_2001_workspace_grid`; pass ``grid=False`` to skip it). Returns a dict
    (metres, N). ``grid_max_taut`` is the maximum over the grid poses where every cable is
    taut (status "ok"); ``grid_max`` includes poses with a drooping cable."""
    t, st = _fast_trajectory_analysis(float(t_end), int(n))
    d = st.delta
    i, j = np.unravel_index(np.argmax(np.abs(d)), d.shape)
    out = dict(trajectory_max=float(np.abs(d).max()), trajectory_argmax_t=float(t[i]),
               trajectory_argmax_cable=int(j), trajectory_per_cable_max=np.abs(d).max(0),
               trajectory_min=float(d.min()), trajectory_home=float(np.abs(d[0]).max()),
               trajectory_variation=float(np.abs(d - d[0]).max()),
               trajectory_all_H_positive=bool(np.all(st.H > 0)),
               trajectory_all_ok=bool(np.all(st.status == OK)),
               trajectory_H_range=(float(st.H.min()), float(st.H.max())),
               trajectory_sag_max=float(np.nanmax(st.sag)),
               trajectory_converged=bool(np.all(st.converged)))
    if grid is not False:
        key = None if grid is None else tuple(map(tuple, _f(grid)))
        poses, sg = _fast_grid_analysis(key)
        dg = sg.delta
        taut = np.all(sg.status == OK, axis=1)
        k = np.argmax(np.where(taut[:, None], np.abs(dg), -1).max(1))
        out.update(grid_size=len(poses), grid_max=float(np.abs(dg).max()),
                   grid_min=float(dg.min()), grid_max_taut=float(np.abs(dg[taut]).max()),
                   grid_argmax_taut_pose=poses[k], grid_drooping_poses=int((~taut).sum()),
                   grid_all_H_positive=bool(np.all(sg.H > 0)),
                   grid_converged=bool(np.all(sg.converged)))
    return out


def delta_length_estimate(s, chord, H, q):
    """Leading-order (parabolic) estimate of the Eq. (13) error of one taut cable:
    ``S - chord ~= q^2 s^4 / (24 H^2 chord)`` (from S^2 = h^2 + s^2 (sh(u)/u)^2 with
    (sh(u)/u)^2 - 1 ~= u^2/3, u = q s/(2H)). Shows what drives it: cable weight squared,
    span to the fourth power, inverse tension squared."""
    return _f(q) ** 2 * _f(s) ** 4 / (24 * _f(H) ** 2 * _f(chord))


def fast_2001_q_scale_for(delta_target=0.10):
    """Factor on the cable weight q for which the max Eq. (13) error along the trajectory
    (21 samples of [0, 200] s) equals ``delta_target`` (m) (sensitivity study; the cabin
    weight is kept). The inextensible statics is homogeneous in (q, m g), so this is the
    reciprocal of :func:`fast_2001_w_scale_for`."""
    def f(k):
        return float(np.abs(_fast_trajectory_analysis(200.0, 21, float(k))[1].delta).max()) - delta_target
    return optimize.brentq(f, 0.01, 1.0, xtol=1e-6)


def fast_2001_w_scale_for(delta_target=0.10):
    """Factor on the cabin weight for which the max Eq. (13) error along the trajectory
    equals ``delta_target`` (m) (sensitivity study; the cable weight is kept)."""
    def f(k):
        return float(np.abs(_fast_trajectory_analysis(200.0, 21, 1.0, float(k))[1].delta).max()) - delta_target
    return optimize.brentq(f, 1.0, 20.0, xtol=1e-6)


def fast_2001_straight_model_pose_error(t=0.0):
    """Pose error of the straight-line model: command the chord lengths S_li of the target
    pose as (inextensible) cable lengths and solve the forward statics. Returns
    (target pose, reached pose, reached - target)."""
    base, plat, mass, q = fast_2001_geometry()
    target = fast_2001_trajectory(float(t))
    chords = np.linalg.norm(cable_plane_geometry(base, plat, target)["l"], axis=1)
    guess = target.copy()
    guess[2] += 0.5
    pose, _, info = catenary_forward_statics(base, plat, mass, q, chords, pose0=guess)
    if not info["converged"]:
        raise RuntimeError("forward statics did not converge")
    return target, pose, pose - target


# --------------------------------------------------------------------------------------
# Reproduction list (consumed by the reproduction report)
# --------------------------------------------------------------------------------------

def _traj_max():
    return fast_2001_approximation_error(grid=False)["trajectory_max"]


def _grid_max_taut():
    return fast_2001_approximation_error()["grid_max_taut"]


def _traj_H_positive():
    return fast_2001_approximation_error(grid=False)["trajectory_all_H_positive"]


def _grid_H_positive():
    return fast_2001_approximation_error()["grid_all_H_positive"]


VALUES = {
    "Eq. (41) cabin weight w = 20 t as a force (N)": lambda: 20_000.0 * G0,
    "Sec. 2 cable load q = 0.0628 kg/cm as a weight per length (N/m)": lambda: fast_2001_geometry()[3],
    "Sec. 2 horizontal forces always positive along the trajectory": _traj_H_positive,
    "Sec. 2 horizontal forces positive over the workspace grid": _grid_H_positive,
    "Eq. (13) max approximation error |S_i - S_li| along the "
                               "trajectory (m)": _traj_max,
    "Eq. (13) max approximation error over the workspace grid, "
                               "taut poses (m)": _grid_max_taut,
}
