"""Tests of the sagging-cable reference (tests/reference/catenary.py).

Every reference value comes from an independent oracle: the paper's own Eq. (5)-(7)
solved numerically (scipy brentq + quad), direct numerical integration of the cable
equilibrium ODE (scipy solve_ivp), mpmath at high precision, sympy derivatives, finite
differences, scipy.spatial.transform for rotations, or known closed-form solutions
(symmetry, vertical hanging cable, massless limit).
"""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import pytest
import sympy as sp
from hypothesis import Phase, given, settings, assume, strategies as st
from scipy import integrate, optimize
from scipy.spatial.transform import Rotation

from parakin import papers
from reference import catenary as cat
from reference.kinematics import cable_jacobian, cable_vectors, rotation_zyx

G = 9.80665
FAST = cat.fast_2001_geometry()
SET = settings(max_examples=25, deadline=None, database=None,
               phases=[Phase.explicit, Phase.reuse, Phase.generate, Phase.shrink])


# --------------------------------------------------------------------------------------
# independent oracles
# --------------------------------------------------------------------------------------

def paper_catenary(s, h, H, q):
    """Eq. (5)-(7) solved numerically: c2 from Eq. (6) by brentq, S by quad (Eq. 7)."""
    k = H / q
    f = lambda c2: k * math.cosh(s / k + c2) - k * math.cosh(c2) - h
    c2 = optimize.brentq(f, -60.0, 60.0, xtol=1e-15, rtol=1e-15, maxiter=500)
    c1 = -k * math.cosh(c2)
    y = lambda x: k * math.cosh(x / k + c2) + c1
    yp = lambda x: math.sinh(x / k + c2)
    S = integrate.quad(lambda x: math.sqrt(1 + yp(x) ** 2), 0, s, epsabs=0, epsrel=1e-13, limit=200)[0]
    xbar = integrate.quad(lambda x: x * math.sqrt(1 + yp(x) ** 2), 0, s, epsabs=0, epsrel=1e-13, limit=200)[0] / S
    res = optimize.minimize_scalar(lambda x: -(h * x / s - y(x)), bounds=(0, s), method="bounded",
                                   options=dict(xatol=1e-10 * s))
    return dict(c1=c1, c2=c2, S=S, V=-H * yp(s), V_base=H * yp(0), xbar=xbar,
                sag=-res.fun, x_sag=res.x, x_low=-k * c2, y=y)


def integrate_cable(H, V, L0, q, EA=np.inf):
    """Cable equilibrium ODE integrated along the unstretched arc sigma from the base
    (sigma = 0) to the platform end (sigma = L0): tension vector (H, -V - q (L0 - sigma))
    (force on the platform end is (-H, V)); returns (s, h, stretched length)."""
    def rhs(sig, y):
        tz = -V - q * (L0 - sig)
        T = math.hypot(H, tz)
        st_ = 1 + T / EA
        return [st_ * H / T, st_ * tz / T, st_]
    sol = integrate.solve_ivp(rhs, (0, L0), [0.0, 0.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-12 * L0)
    return sol.y[0, -1], sol.y[1, -1], sol.y[2, -1]


def wrench_on_platform(base, platform, pose, H, V, mass, com=np.zeros(3)):
    """Net wrench on the platform (about p) from the cable end forces -H e + V z and gravity,
    computed from the kinematics module's cable vectors (independent of catenary.py)."""
    l = cable_vectors(base, platform, pose)
    R = rotation_zyx(*pose[3:])
    rb = np.asarray(platform) @ R.T
    e = l.copy()
    e[:, 2] = 0
    e /= np.linalg.norm(e, axis=1)[:, None]
    f = -H[:, None] * e + V[:, None] * np.array([0, 0, 1.0])
    W = np.array([0, 0, -mass * G])
    F = f.sum(0) + W
    M = np.cross(rb, f).sum(0) + np.cross(R @ com, W)
    return np.concatenate([F, M])


cable_cases = st.tuples(
    st.floats(1.0, 500.0),          # s
    st.floats(-2.0, 2.0),           # h/s
    st.floats(1e-3, 4.0),           # u = q s/(2H)
    st.floats(0.1, 100.0),          # q
)


# --------------------------------------------------------------------------------------
# numerical helpers against mpmath
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("u", [1e-8, 1e-4, 0.03, 0.0999, 0.1001, 0.5, 3.0, 29.9, 30.1, 200.0])
def test_stable_helpers_match_mpmath(u):
    mp.mp.dps = 40
    U = mp.mpf(u)
    assert cat._log_shc(u) == pytest.approx(float(mp.log(mp.sinh(U) / U)), rel=1e-13)
    assert cat._coth_minus_inv(u) == pytest.approx(float(mp.coth(U) - 1 / U), rel=1e-12)
    if u < 50:
        assert cat._ucosh_minus_sinh(u) == pytest.approx(float(U * mp.cosh(U) - mp.sinh(U)), rel=1e-12)
        assert cat._shc_m1_over_u(u) == pytest.approx(float((mp.sinh(U) / U - 1) / U), rel=1e-12)
        assert cat._ucoth(u) == pytest.approx(float(U * mp.coth(U)), rel=1e-14)


@SET
@given(st.floats(-50, 50), st.floats(0, 50))
def test_divided_differences_match_mpmath(a, d):
    # enough digits that the differences over [a, a + d] are exact to double precision
    mp.mp.dps = 40 + int(2 * max(0.0, -math.log10(d))) if d > 0 else 40
    A, B = mp.mpf(a), mp.mpf(a) + mp.mpf(d)
    R1, R2, R3, R4, RG = cat._ratios(a, d)
    g = lambda t: t / mp.sqrt(1 + t * t)
    G_ = lambda t: t * mp.sqrt(1 + t * t) + mp.asinh(t)
    if d == 0:
        ref = [1 / mp.sqrt(1 + A * A), A / mp.sqrt(1 + A * A), (1 + A * A) ** mp.mpf(-1.5),
               A * (1 + A * A) ** mp.mpf(-1.5), 2 * mp.sqrt(1 + A * A)]
    else:
        D = B - A
        ref = [(mp.asinh(B) - mp.asinh(A)) / D, (mp.sqrt(1 + B * B) - mp.sqrt(1 + A * A)) / D,
               (g(B) - g(A)) / D, (1 / mp.sqrt(1 + A * A) - 1 / mp.sqrt(1 + B * B)) / D,
               (G_(B) - G_(A)) / D]
    for got, want in zip((R1, R2, R3, R4, RG), ref):
        assert float(got) == pytest.approx(float(want), rel=1e-11, abs=1e-300)


# --------------------------------------------------------------------------------------
# inextensible catenary (Eqs. 5-7)
# --------------------------------------------------------------------------------------

@SET
@given(cable_cases)
def test_catenary_from_H_matches_paper_equations(case):
    s, hs, u, q = case
    h = hs * s
    H = q * s / (2 * u)
    ref = paper_catenary(s, h, H, q)
    cab = cat.catenary_from_H(s, h, H, q)
    scale = max(abs(ref["V"]), abs(ref["V_base"]), q * ref["S"])
    assert float(cab.c2) == pytest.approx(ref["c2"], rel=1e-9, abs=1e-9)
    assert float(cab.length) == pytest.approx(ref["S"], rel=1e-11)
    assert float(cab.V) == pytest.approx(ref["V"], abs=1e-9 * scale)
    assert float(cab.V_base) == pytest.approx(ref["V_base"], abs=1e-9 * scale)
    assert float(cab.x_centroid) == pytest.approx(ref["xbar"], rel=1e-9, abs=1e-9 * s)
    assert float(cab.sag) == pytest.approx(ref["sag"], rel=1e-6, abs=1e-9 * s)
    assert float(cab.x_sag) == pytest.approx(ref["x_sag"], abs=1e-5 * s)
    assert float(cab.x_low) == pytest.approx(ref["x_low"], rel=1e-9, abs=1e-9 * s)
    # the curve passes through both anchors (Eq. 6) and matches Eq. (5) inside the span
    xs = np.linspace(0, s, 7)
    assert np.allclose(cab.z(xs), [ref["y"](x) for x in xs], rtol=1e-9, atol=1e-9 * (abs(h) + s))
    assert abs(float(cab.z(s)) - h) <= 1e-10 * (abs(h) + s)
    # vertical balance: V + V_base = -q S; tension magnitudes
    assert float(cab.V + cab.V_base) == pytest.approx(-q * ref["S"], rel=1e-10, abs=1e-9 * scale)
    assert float(cab.T_platform) == pytest.approx(math.hypot(H, ref["V"]), rel=1e-9)
    # paper's Eq. (3) moment balance about the base anchor: V = -H h/s - q S xbar/s
    assert float(cab.V) == pytest.approx(-H * h / s - q * ref["S"] * ref["xbar"] / s, abs=1e-9 * scale)
    # status rule: drooping <=> lowest point at or before the platform end
    assert (cab.status[()] == cat.DROOPING) == (ref["x_low"] <= s)


def test_catenary_from_H_massless_limit_and_known_values():
    # q = 0: straight line, V = -H h/s exactly, no sag
    cab = cat.catenary_from_H(300.0, -200.0, 1e4, 0.0)
    assert float(cab.V) == pytest.approx(1e4 * 200 / 300, rel=1e-15)
    assert float(cab.length) == pytest.approx(math.hypot(300, 200), rel=1e-15)
    assert float(cab.sag) == pytest.approx(0.0, abs=1e-12)
    # tiny q converges to the massless values with an O(q) error
    for q in (1e-6, 1e-9):
        c2 = cat.catenary_from_H(300.0, -200.0, 1e4, q)
        assert abs(float(c2.V) - float(cab.V)) < 1e3 * q
    # level cable: the classical catenary sag k (ch(s/2k) - 1) and V = -q S/2 (drooping)
    s, H, q = 200.0, 5e3, 20.0
    k = H / q
    cab = cat.catenary_from_H(s, 0.0, H, q)
    assert float(cab.sag) == pytest.approx(k * (math.cosh(s / (2 * k)) - 1), rel=1e-12)
    assert float(cab.length) == pytest.approx(2 * k * math.sinh(s / (2 * k)), rel=1e-14)
    assert float(cab.V) == pytest.approx(-q * float(cab.length) / 2, rel=1e-13)
    assert cab.status[()] == cat.DROOPING
    # H <= 0 is slack, never hidden
    bad = cat.catenary_from_H([100.0, 100.0], [-50.0, -50.0], [0.0, -5.0], 10.0)
    assert list(bad.status) == [cat.SLACK, cat.SLACK] and np.all(np.isnan(bad.V))


@SET
@given(cable_cases)
def test_dV_dH_matches_finite_differences(case):
    s, hs, u, q = case
    h, H = hs * s, q * s / (2 * u)
    e = 1e-5 * H
    fd = (cat.catenary_from_H(s, h, H + e, q).V - cat.catenary_from_H(s, h, H - e, q).V) / (2 * e)
    assert float(cat.catenary_dV_dH(s, h, H, q)) == pytest.approx(float(fd), rel=1e-6, abs=1e-7)


# --------------------------------------------------------------------------------------
# inverse problem: length -> H
# --------------------------------------------------------------------------------------

@SET
@given(st.floats(1.0, 500.0), st.floats(-2.0, 2.0), st.floats(-11.0, 1.0), st.floats(0.1, 100.0))
def test_catenary_from_length_matches_mpmath_root(s, hs, log_eps, q):
    h = hs * s
    c = math.hypot(s, h)
    L = c * (1 + 10.0 ** log_eps)
    cab = cat.catenary_from_length(s, h, L, q)
    assert cab.status[()] in (cat.OK, cat.DROOPING)
    mp.mp.dps = 50
    D = mp.sqrt(mp.mpf(L) ** 2 - mp.mpf(h) ** 2)
    r = D / mp.mpf(s)
    u0 = mp.sqrt(6 * (r - 1)) if r < 2 else mp.log(2 * r) + mp.log(mp.log(2 * r) + 1)
    uref = mp.findroot(lambda x: mp.log(mp.sinh(x) / x) - mp.log(r), u0)
    assert float(cab.H) == pytest.approx(float(mp.mpf(q) * s / (2 * uref)), rel=1e-10)
    # the forward model with that H reproduces the length
    assert float(cat.catenary_from_H(s, h, cab.H, q).length) == pytest.approx(L, rel=1e-12)


def test_catenary_from_length_special_cases():
    q = 61.6
    # near-vertical cable: H -> 0 and V -> -q (L + h)/2 (the strand below the platform
    # anchor hangs from it), continuous with the exactly vertical case
    near = cat.catenary_from_length(1e-6, -100.0, 150.0, q)
    vert = cat.catenary_from_length(0.0, -100.0, 150.0, q)
    assert vert.status[()] == cat.VERTICAL and float(vert.H) == 0.0
    assert float(vert.V) == pytest.approx(-q * 25.0, rel=1e-15)
    assert float(vert.V_base) == pytest.approx(-q * 125.0, rel=1e-15)
    assert float(near.H) < 1e-5
    assert float(near.V) == pytest.approx(-q * 25.0, rel=1e-6)
    assert float(near.V_base) == pytest.approx(-q * 125.0, rel=1e-6)
    # lowest point of the hanging loop: z = (z_a + z_b - L)/2 = -125
    assert float(near.z_low) == pytest.approx(-125.0, rel=1e-5)
    # taut cable, L -> chord: tension -> infinity along the chord, V/H -> -h/s
    s, h = 100.0, -50.0
    c = math.hypot(s, h)
    taut = cat.catenary_from_length(s, h, c * (1 + 1e-12), q)
    assert float(taut.H) > 1e9
    assert float(taut.V / taut.H) == pytest.approx(-h / s, rel=1e-5)
    exact = cat.catenary_from_length(s, h, c, q)
    assert exact.status[()] == cat.TAUT and np.isinf(exact.H)
    short = cat.catenary_from_length(s, h, c * (1 - 1e-9), q)
    assert short.status[()] == cat.TOO_SHORT and np.isnan(short.H)
    # massless cable longer than its chord is slack (no tension)
    ml = cat.catenary_from_length(s, h, 2 * c, 0.0)
    assert ml.status[()] == cat.SLACK and float(ml.H) == 0.0
    # vectorised: mixed cases in one call keep their own status
    mix = cat.catenary_from_length([1e-6, 0.0, s, s, s, s], [-100, -100, h, h, h, h],
                                   [150, 150, c * 1.01, c * 1.1, c, 0.5 * c], q)
    assert list(mix.status) == [cat.DROOPING, cat.VERTICAL, cat.OK, cat.DROOPING, cat.TAUT, cat.TOO_SHORT]
    assert float(mix.V[2]) > 0 and float(mix.V[3]) <= 0 and float(mix.x_low[3]) <= s


# --------------------------------------------------------------------------------------
# elastic catenary (Irvine)
# --------------------------------------------------------------------------------------

elastic_cases = st.tuples(
    st.floats(1e3, 1e6),     # H
    st.floats(-3.0, 3.0),    # V/H
    st.floats(1.0, 400.0),   # L0
    st.floats(0.0, 3.0),     # q L0 / H
    st.floats(4.0, 12.0),    # log10 EA / H ratio scale
)


@SET
@given(elastic_cases)
def test_elastic_endpoint_and_length_match_ode_integration(case):
    H, a, L0, d, lea = case
    V = a * H
    q = d * H / L0
    EA = H * 10.0 ** (lea - 3)
    s, h = cat.elastic_catenary_endpoint(H, V, L0, q, EA)
    Ls = cat.elastic_catenary_stretched_length(H, V, L0, q, EA)
    s_ref, h_ref, L_ref = integrate_cable(H, V, L0, q, EA)
    assert float(s) == pytest.approx(s_ref, rel=1e-9, abs=1e-9 * L0)
    assert float(h) == pytest.approx(h_ref, rel=1e-9, abs=1e-9 * L0)
    assert float(Ls) == pytest.approx(L_ref, rel=1e-10)


@SET
@given(elastic_cases)
def test_elastic_jacobian_matches_finite_differences(case):
    H, a, L0, d, lea = case
    V, q, EA = a * H, d * H / L0, H * 10.0 ** (lea - 3)
    J = cat.elastic_catenary_jacobian(H, V, L0, q, EA)
    x = np.array([H, V, L0])
    steps = np.array([1e-6 * H, 1e-6 * H, 1e-6 * L0])
    for j in range(3):
        xp, xm = x.copy(), x.copy()
        xp[j] += steps[j]
        xm[j] -= steps[j]
        fp = np.array(cat.elastic_catenary_endpoint(*xp, q, EA))
        fm = np.array(cat.elastic_catenary_endpoint(*xm, q, EA))
        fd = (fp - fm) / (2 * steps[j])
        scale = np.abs(J[:, :]).max(axis=1) + 1e-12
        assert np.all(np.abs(J[:, j] - fd) <= 1e-6 * scale + 1e-9)


def test_elastic_jacobian_matches_sympy():
    Hs, Vs, Ls, qs, Es = sp.symbols("H V L0 q EA", positive=True)
    a, b = Vs / Hs, (Vs + qs * Ls) / Hs
    s_expr = Hs * Ls / Es + Hs / qs * (sp.asinh(b) - sp.asinh(a))
    h_expr = -(Vs * Ls + qs * Ls**2 / 2) / Es + Hs / qs * (sp.sqrt(1 + a**2) - sp.sqrt(1 + b**2))
    vals = {Hs: 5.0e4, Vs: 2.0e4, Ls: 290.0, qs: 61.6, Es: 1.2e8}
    J = cat.elastic_catenary_jacobian(5.0e4, 2.0e4, 290.0, 61.6, 1.2e8)
    s_num, h_num = cat.elastic_catenary_endpoint(5.0e4, 2.0e4, 290.0, 61.6, 1.2e8)
    assert float(s_num) == pytest.approx(float(s_expr.subs(vals)), rel=1e-13)
    assert float(h_num) == pytest.approx(float(h_expr.subs(vals)), rel=1e-13)
    for i, e in enumerate((s_expr, h_expr)):
        for j, v in enumerate((Hs, Vs, Ls)):
            assert J[i, j] == pytest.approx(float(sp.diff(e, v).subs(vals)), rel=1e-10, abs=1e-14)


@SET
@given(cable_cases)
def test_elastic_tends_to_inextensible_catenary(case):
    s, hs, u, q = case
    h, H = hs * s, q * s / (2 * u)
    cab = cat.catenary_from_H(s, h, H, q)
    # EA = inf: the Irvine form with L0 = S reproduces the anchors of the paper's catenary
    s0, h0 = cat.elastic_catenary_endpoint(H, cab.V, cab.length, q, None)
    assert float(s0) == pytest.approx(s, rel=1e-11)
    assert float(h0) == pytest.approx(h, abs=1e-11 * (abs(h) + s))
    # finite EA: the difference decays like 1/EA
    T = float(cab.T_platform)
    d1 = np.hypot(*(np.array(cat.elastic_catenary_endpoint(H, cab.V, cab.length, q, 1e4 * T)) - [s0, h0]))
    d2 = np.hypot(*(np.array(cat.elastic_catenary_endpoint(H, cab.V, cab.length, q, 1e6 * T)) - [s0, h0]))
    assert d1 > 0 and d2 == pytest.approx(d1 / 100, rel=1e-3)


def test_elastic_tends_to_straight_cable_as_q_vanishes():
    H, V, L0, EA = 4e4, 2.5e4, 300.0, 1e8
    T = math.hypot(H, V)
    s_ref = L0 * (1 + T / EA) * H / T          # straight linear-elastic cable
    h_ref = -L0 * (1 + T / EA) * V / T
    s0, h0 = cat.elastic_catenary_endpoint(H, V, L0, 0.0, EA)   # exactly q = 0
    assert float(s0) == pytest.approx(s_ref, rel=1e-15) and float(h0) == pytest.approx(h_ref, rel=1e-15)
    assert np.allclose(cat.straight_elastic_endpoint(H, V, L0, EA), (s_ref, h_ref), rtol=1e-15)
    prev = None
    for q in (1e-2, 1e-4, 1e-6):
        sq, hq = cat.elastic_catenary_endpoint(H, V, L0, q, EA)
        err = math.hypot(float(sq) - s_ref, float(hq) - h_ref)
        if prev is not None:
            assert err == pytest.approx(prev / 100, rel=1e-2)   # O(q)
        prev = err
    Ls = cat.elastic_catenary_stretched_length(H, V, L0, 0.0, EA)
    assert float(Ls) == pytest.approx(L0 * (1 + T / EA), rel=1e-15)
    assert float(cat.straight_elastic_tension(L0 * (1 + T / EA), L0, EA)) == pytest.approx(T, rel=1e-9)
    Hs, Vs = cat.straight_cable_forces(s_ref, h_ref, T)
    assert float(Hs) == pytest.approx(H, rel=1e-12) and float(Vs) == pytest.approx(V, rel=1e-12)


@settings(SET, max_examples=15)
@given(st.floats(5.0, 400.0), st.floats(-1.5, 0.5), st.floats(-4.0, 0.0), st.floats(1.0, 100.0),
       st.floats(6.0, 10.0))
def test_elastic_solve_round_trip_and_scipy(s, hs, log_eps, q, lea):
    h = hs * s
    L0 = math.hypot(s, h) * (1 + 10.0**log_eps)
    EA = 10.0**lea
    H, V, info = cat.elastic_catenary_solve(s, h, L0, q, EA)
    assert info["converged"]
    s1, h1, _ = integrate_cable(H, V, L0, q, EA)   # independent: ODE reaches the anchor
    assert s1 == pytest.approx(s, rel=1e-8) and h1 == pytest.approx(h, abs=1e-8 * s)
    sol = optimize.root(lambda x: np.array(cat.elastic_catenary_endpoint(x[0], x[1], L0, q, EA)) - [s, h],
                        [H * 1.01, V + 0.01 * abs(V) + 1], method="hybr")
    assert sol.success
    assert sol.x[0] == pytest.approx(H, rel=1e-7) and sol.x[1] == pytest.approx(V, rel=1e-7, abs=1e-6 * H)


def test_elastic_solve_shorter_than_chord_stretches():
    s, h, EA, q = 200.0, -100.0, 1e8, 60.0
    c = math.hypot(s, h)
    H, V, info = cat.elastic_catenary_solve(s, h, 0.999 * c, q, EA)
    assert info["converged"] and H > 0
    s1, h1, _ = integrate_cable(H, V, 0.999 * c, q, EA)
    assert s1 == pytest.approx(s, rel=1e-9) and h1 == pytest.approx(h, rel=1e-9)
    # the cable must stretch beyond the chord (plus its sag), so T exceeds EA (c/L0 - 1)
    T = math.hypot(H, V)
    assert EA * (1 / 0.999 - 1) < T < 1.5 * EA * (1 / 0.999 - 1)
    assert np.isnan(cat.elastic_catenary_solve(s, h, 0.999 * c, q, None)[0])


# --------------------------------------------------------------------------------------
# FAST preset and trajectory
# --------------------------------------------------------------------------------------

def test_fast_geometry_matches_conventions_text():
    base, plat, mass, q = FAST
    assert base.shape == (6, 3) and plat.shape == (6, 3)
    assert np.allclose(np.linalg.norm(base[:, :2], axis=1), 250.0) and np.allclose(base[:, 2], 0)
    assert np.allclose(np.linalg.norm(plat[:, :2], axis=1), 3.0) and np.allclose(plat[:, 2], 0)
    ang_b = np.degrees(np.arctan2(base[:, 1], base[:, 0])) % 360
    ang_p = np.degrees(np.arctan2(plat[:, 1], plat[:, 0])) % 360
    assert np.allclose(ang_b, [350, 10, 110, 130, 230, 250])
    assert np.allclose(ang_p, [310, 50, 70, 170, 190, 290])
    # each base anchor is cabled to the nearest cabin anchor
    for i in range(6):
        d = np.linalg.norm(plat[:, :2] / 3.0 - base[i, :2] / 250.0, axis=1)
        assert np.argmin(d) == i
    assert mass == 20_000.0
    assert q == pytest.approx(0.0628 * 100 * G)   # 0.0628 kg/cm -> N/m


def test_fast_trajectory_matches_definition():
    t = np.array([0.0, 37.0, 200.0])
    poses = cat.fast_2001_trajectory(t)
    assert poses.shape == (3, 6) and cat.fast_2001_trajectory(5.0).shape == (6,)
    T = np.diag([1.0, -1.0, -1.0])
    for ti, p in zip(t, poses):
        w = 0.00075 * ti
        Rzyx = Rotation.from_euler("ZYX", [w, w, w]).as_matrix()  # Rz Ry Rx
        assert np.allclose(rotation_zyx(*p[3:]), T @ Rzyx @ T, atol=1e-15)
        assert np.allclose(p[:3], [0.01 * ti, -0.01 * ti, -150 - 0.005 * ti])


# --------------------------------------------------------------------------------------
# platform statics (Eq. 1)
# --------------------------------------------------------------------------------------

def test_home_pose_symmetric_known_solution():
    base, plat, mass, q = FAST
    # by the 3-fold symmetry and the mirror symmetry of the layout all six cables carry
    # the same load: V_i = m g/6; H then follows from the paper's catenary (brentq oracle)
    geo_l = cable_vectors(base, plat, cat.FAST_HOME_POSE)
    s = float(np.hypot(geo_l[0, 0], geo_l[0, 1]))
    h = float(geo_l[0, 2])
    Href = optimize.brentq(lambda H: paper_catenary(s, h, H, q)["V"] - mass * G / 6, 1e4, 1e6, xtol=1e-9)
    ref = paper_catenary(s, h, Href, q)
    for method in ("newton", "fixed_point", "root"):
        res = cat.catenary_statics(base, plat, mass, q, cat.FAST_HOME_POSE, method=method)
        assert res.converged and list(res.status) == [cat.OK] * 6
        assert np.allclose(res.H, Href, rtol=1e-9)
        assert np.allclose(res.V, mass * G / 6, rtol=1e-10)
        assert np.allclose(res.lengths, ref["S"], rtol=1e-11)
        assert np.allclose(res.delta, ref["S"] - math.hypot(s, h), rtol=1e-8)
        assert np.allclose(res.sag, ref["sag"], rtol=1e-6)


poses_near_home = st.tuples(st.floats(-15, 15), st.floats(-15, 15), st.floats(-165, -135),
                            st.floats(-0.12, 0.12), st.floats(-0.12, 0.12), st.floats(-0.12, 0.12))


@settings(SET, max_examples=10)
@given(poses_near_home)
def test_statics_methods_agree_and_satisfy_equilibrium(pose):
    base, plat, mass, q = FAST
    pose = np.array(pose)
    res = {m: cat.catenary_statics(base, plat, mass, q, pose, method=m) for m in ("newton", "fixed_point", "root")}
    ref = res["newton"]
    assume(ref.converged)
    for m in ("fixed_point", "root"):
        assert res[m].converged
        assert np.allclose(res[m].H, ref.H, rtol=1e-9)
        assert np.allclose(res[m].lengths, ref.lengths, rtol=1e-12)
    # independent equilibrium check (kinematics module geometry)
    w = wrench_on_platform(base, plat, pose, ref.H, ref.V, mass)
    assert np.abs(w).max() < 1e-6 * mass * G
    # each cable with (H_i, V_i, S_i) integrated from its base anchor reaches its platform anchor
    l = cable_vectors(base, plat, pose)
    for i in range(6):
        s_i, h_i, _ = integrate_cable(ref.H[i], ref.V[i], ref.lengths[i], q)
        assert s_i == pytest.approx(np.hypot(l[i, 0], l[i, 1]), rel=1e-9)
        assert h_i == pytest.approx(l[i, 2], rel=1e-9)
    assert np.allclose(ref.straight, np.linalg.norm(l, axis=1), rtol=1e-14)
    assert np.all(ref.delta > 0)   # a sagging cable is longer than its chord


def test_statics_massless_limit_equals_straight_statics():
    base, plat, mass, _ = FAST
    pose = np.array([5.0, -3.0, -148.0, 0.05, -0.03, 0.02])
    J = cable_jacobian(base, plat, pose)
    R = rotation_zyx(*pose[3:])
    f = np.linalg.solve(J.T, np.array([0, 0, -mass * G, 0, 0, 0]))
    l = cable_vectors(base, plat, pose)
    s = np.hypot(l[:, 0], l[:, 1])
    res = cat.catenary_statics(base, plat, mass, 0.0, pose)
    assert np.allclose(res.H * np.linalg.norm(l, axis=1) / s, f, rtol=1e-10)
    assert np.allclose(res.lengths, np.linalg.norm(l, axis=1), rtol=1e-14)
    assert np.allclose(cat.straight_statics(base, plat, mass, pose), f, rtol=1e-12)


def test_statics_batch_shapes_and_com_offset():
    base, plat, mass, q = FAST
    poses = cat.fast_2001_trajectory(np.array([0.0, 100.0, 200.0]))
    res = cat.catenary_statics(base, plat, mass, q, poses)
    assert res.H.shape == (3, 6) and res.status.shape == (3, 6) and res.converged.shape == (3,)
    for k in range(3):
        one = cat.catenary_statics(base, plat, mass, q, poses[k])
        assert np.allclose(one.H, res.H[k], rtol=1e-12)
    com = np.array([0.3, -0.2, -1.0])
    rc = cat.catenary_statics(base, plat, mass, q, poses[1], com=com)
    assert rc.converged
    assert np.abs(wrench_on_platform(base, plat, poses[1], rc.H, rc.V, mass, com)).max() < 1e-6 * mass * G
    assert not np.allclose(rc.H, res.H[1], rtol=1e-3)


def test_statics_flags_slack_and_drooping_cables():
    base, plat, mass, q = FAST
    # outside the tower circle: two cables would have to push -> slack, not converged
    res = cat.catenary_statics(base, plat, mass, q, np.array([400.0, 0, -150, 0, 0, 0]))
    assert not res.converged and cat.SLACK in list(res.status)
    assert np.all(res.H[res.status == cat.SLACK] <= 0)
    # a strongly tilted pose near the grid corner: cable 0 arrives from below (V <= 0)
    pose = np.array([-10.0, -10.0, -145.0, -0.15, -0.15, 0.15])
    res = cat.catenary_statics(base, plat, mass, q, pose)
    assert res.converged and res.status[0] == cat.DROOPING and res.V[0] <= 0 and res.H[0] > 0
    assert np.abs(wrench_on_platform(base, plat, pose, res.H, res.V, mass)).max() < 1e-6 * mass * G


def test_fixed_point_never_silently_wrong_near_a_drooping_cable():
    # the paper's iteration loses its contraction when a cable's H is small (its weight
    # share then depends strongly on H); it must then say so rather than return a wrong H
    base, plat, mass, q = FAST
    pose = np.array([-10.0, -10.0, -150.0, 0.15, -0.15, 0.15])
    nw = cat.catenary_statics(base, plat, mass, q, pose, method="newton")
    fp = cat.catenary_statics(base, plat, mass, q, pose, method="fixed_point", max_iter=100)
    assert nw.converged and np.abs(wrench_on_platform(base, plat, pose, nw.H, nw.V, mass)).max() < 1e-6 * mass * G
    if fp.converged:
        assert np.allclose(fp.H, nw.H, rtol=1e-8)
    else:
        assert fp.iterations == 100 and not np.allclose(fp.H, nw.H, rtol=1e-8)


@pytest.mark.parametrize("EA", [1e8, 1e9])
def test_elastic_statics(EA):
    base, plat, mass, q = FAST
    pose = cat.fast_2001_trajectory(120.0)
    res = {m: cat.catenary_statics(base, plat, mass, q, pose, EA=EA, method=m) for m in ("newton", "fixed_point", "root")}
    ref = res["newton"]
    assert ref.converged
    for m in ("fixed_point", "root"):
        assert res[m].converged and np.allclose(res[m].H, ref.H, rtol=1e-8)
        assert np.allclose(res[m].unstretched, ref.unstretched, rtol=1e-12)
    assert np.abs(wrench_on_platform(base, plat, pose, ref.H, ref.V, mass)).max() < 1e-6 * mass * G
    l = cable_vectors(base, plat, pose)
    inext = cat.catenary_statics(base, plat, mass, q, pose)
    for i in range(6):
        s_i, h_i, Ls = integrate_cable(ref.H[i], ref.V[i], ref.unstretched[i], q, EA)
        assert s_i == pytest.approx(np.hypot(l[i, 0], l[i, 1]), rel=1e-9)
        assert h_i == pytest.approx(l[i, 2], rel=1e-9)
        assert ref.lengths[i] == pytest.approx(Ls, rel=1e-10)
        # stretch lies between the end tensions' strains
        lo, hi = sorted([ref.T_platform[i], ref.T_base[i]])
        assert lo * ref.unstretched[i] / EA <= ref.lengths[i] - ref.unstretched[i] <= hi * ref.unstretched[i] / EA
    assert np.all(ref.unstretched < inext.lengths)
    stiff = cat.catenary_statics(base, plat, mass, q, pose, EA=1e16)
    assert np.allclose(stiff.H, inext.H, rtol=1e-7)
    assert np.allclose(stiff.unstretched, inext.lengths, rtol=1e-10)


def test_forward_statics_round_trip():
    base, plat, mass, q = FAST
    target = np.array([3.0, -2.0, -152.0, 0.02, -0.01, 0.03])
    for EA in (None, 2e8):
        inv = cat.catenary_statics(base, plat, mass, q, target, EA=EA)
        guess = target + np.array([1.0, -0.5, 0.8, -0.01, 0.01, 0.01])
        pose, stat, info = cat.catenary_forward_statics(base, plat, mass, q, inv.unstretched, EA=EA, pose0=guess)
        assert info["converged"]
        assert np.allclose(pose[:3], target[:3], atol=1e-7) and np.allclose(pose[3:], target[3:], atol=1e-9)
        assert np.allclose(stat.unstretched, inv.unstretched, rtol=1e-10)


def test_straight_model_pose_error_at_home_matches_first_order_estimate():
    # commanding the chord lengths: every (identical) cable is Delta S too short, so the
    # cabin rises by about Delta S / |d chord/dz| = Delta S |l| / |h| (symmetry keeps x, y, R)
    base, plat, mass, q = FAST
    target, reached, err = cat.fast_2001_straight_model_pose_error(0.0)
    l = cable_vectors(base, plat, target)
    res = cat.catenary_statics(base, plat, mass, q, target)
    est = res.delta[0] * np.linalg.norm(l[0]) / abs(l[0, 2])
    assert err[2] == pytest.approx(est, rel=0.02) and err[2] > 0.8
    assert np.abs(err[[0, 1, 3, 4, 5]]).max() < 1e-9
    # at the reached pose the catenaries have exactly the commanded lengths
    at = cat.catenary_statics(base, plat, mass, q, reached)
    assert np.allclose(at.lengths, np.linalg.norm(l, axis=1), rtol=1e-10)


# --------------------------------------------------------------------------------------
# approximation error (Eq. 13) and reproduction list
# --------------------------------------------------------------------------------------

def test_approximation_error_along_trajectory_against_paper_oracle():
    base, plat, mass, q = FAST
    t = np.array([0.0, 200.0])
    poses = cat.fast_2001_trajectory(t)
    d = cat.approximation_error(base, plat, mass, q, poses)
    res = cat.catenary_statics(base, plat, mass, q, poses)
    for k in range(2):
        l = cable_vectors(base, plat, poses[k])
        for i in range(6):
            s, h = np.hypot(l[i, 0], l[i, 1]), l[i, 2]
            ref = paper_catenary(s, h, res.H[k, i], q)
            assert d[k, i] == pytest.approx(ref["S"] - np.linalg.norm(l[i]), rel=1e-8)
            # the leading-order estimate q^2 s^4 / (24 H^2 chord) explains it (u <= 0.35 here)
            est = cat.delta_length_estimate(s, np.linalg.norm(l[i]), res.H[k, i], q)
            assert d[k, i] == pytest.approx(est, rel=0.15)
    # the paper's "10 cm" (Eq. 13) is exceeded at every cable, at home and at t = 200 s
    assert np.all(d > 0.10)
    assert d[0].max() == pytest.approx(0.43896, rel=1e-4)
    assert d[1].max() == pytest.approx(3.6414, rel=1e-4) and np.argmax(d[1]) == 0


def test_reproductions_list_is_well_formed():
    assert len(cat.VALUES) >= 4
    byitem = {}
    for item, fn in cat.VALUES.items():
        e = papers.entry(item)
        assert e["source"] == "Su2001" and e["status"] in papers.STATUSES and callable(fn)
        byitem[item] = {"item": item, "published": e["published"], "computed": fn}
    w = next(e for k, e in byitem.items() if k.startswith("Eq. (41)"))
    assert w["computed"]() == pytest.approx(w["published"], rel=1e-3)
    hpos = next(e for k, e in byitem.items() if "always positive" in k)
    assert hpos["computed"]() is True
    e13 = [e for k, e in byitem.items() if k.startswith("Eq. (13)")]
    assert len(e13) == 2
    traj = next(e for e in e13 if "trajectory" in e["item"])
    assert traj["computed"]() > 3 * traj["published"]
