"""Sagging-cable statics in Rust (parakin.cable.statics, CableRobot.catenary_statics) against the
pure-numpy reference (reference.catenary), the paper's equations, finite
differences, limits (EA -> inf, q -> 0) and constructed slack / drooping poses."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import parakin as pk
from parakin import errors as E
from parakin import statics as S
from reference import catenary as cat
from reference.kinematics import cable_vectors, rotation_zyx

G = 9.80665
BASE, PLAT, MASS, Q = cat.fast_2001_geometry()
CR = pk.CableRobot.fast_2001()
HOME = np.array([0.0, 0.0, -150.0, 0.0, 0.0, 0.0])
DROOP_POSE = np.array([-10.0, -10.0, -150.0, 0.15, -0.15, 0.15])   # catenary.md §5
FEW = settings(max_examples=15)


def elastic_robot(ea, cable_mass=6.28):
    return pk.CableRobot(BASE, PLAT, MASS, cable_mass=cable_mass, ea=ea, name="FAST elastic",
                         home=HOME)


def wrench_on_platform(pose, H, V, mass=MASS):
    """Net wrench from the cable end forces -H e + V z and gravity, built from the
    kinematics reference only (independent of both catenary implementations)."""
    l = cable_vectors(BASE, PLAT, pose)
    rb = PLAT @ rotation_zyx(*pose[3:]).T
    e = l.copy()
    e[:, 2] = 0
    e /= np.linalg.norm(e, axis=1)[:, None]
    f = -H[:, None] * e + V[:, None] * np.array([0, 0, 1.0])
    W = np.array([0, 0, -mass * G])
    return np.concatenate([f.sum(0) + W, np.cross(rb, f).sum(0)])


cable_cases = st.tuples(st.floats(1.0, 500.0), st.floats(-2.0, 2.0), st.floats(1e-3, 4.0),
                        st.floats(0.1, 100.0))
poses = st.tuples(st.floats(-15, 15), st.floats(-15, 15), st.floats(-165, -135),
                  st.floats(-0.12, 0.12), st.floats(-0.12, 0.12), st.floats(-0.12, 0.12))


# --- single cable -------------------------------------------------------------------------

def test_heavy_cable_dv_dh_does_not_overflow_where_it_is_finite():
    # regression (a thorough fuzz run): s ψ (u ch u − sh u) overflowed before the division
    # by the arc length, so dV/dH read −inf on an "ok" row; the oracle is V(H) of Su
    # Eqs. 3-7 differentiated by mpmath at 60 digits
    mpmath = pytest.importorskip("mpmath")
    mpmath.mp.dps = 60

    def V(s, h, H, q):
        u = q * s / (2 * H)
        L = mpmath.sqrt(h * h + (s * mpmath.sinh(u) / u) ** 2)
        return -H * h / s * u * mpmath.coth(u) - q * L / 2

    for s, h, H, q in [(1e16, -54.78255955, 1e14, -8.23314065), (1.0, 0.0, 1e-3, -1.3), (1.0, 0.3, 1e-3, 1.0)]:
        got = S.catenary_cable(s, h, H, q)
        want = mpmath.diff(lambda x: V(mpmath.mpf(s), mpmath.mpf(h), x, mpmath.mpf(q)), mpmath.mpf(H))
        assert got["state"] in ("ok", "drooping")
        assert np.isfinite(got["dV_dH"]) and got["dV_dH"] == pytest.approx(float(want), rel=1e-9)
    # |u| = 705: dV/dH itself is beyond the float range — no answer in doubles (all NaN,
    # slack) rather than an infinite derivative on a usable row
    for q in (-1.41, 1.41):
        got = S.catenary_cable(1.0, 0.0, 1e-3, q)
        assert got["state"] == "slack" and np.isnan(got["dV_dH"]) and np.isnan(got["V"])


@given(cable_cases)
def test_catenary_cable_matches_reference(case):
    s, hs, u, q = case
    h, H = hs * s, q * s / (2 * u)
    got = S.catenary_cable(s, h, H, q)
    ref = cat.catenary_from_H(s, h, H, q)
    scale = max(abs(float(ref.V)), abs(float(ref.V_base)), q * float(ref.length))
    for k in ("length", "x_centroid", "x_low", "chord"):
        assert got[k] == pytest.approx(float(getattr(ref, k)), rel=1e-12, abs=1e-12 * s)
    for k in ("V", "V_base", "T_platform", "T_base", "platform_share"):
        assert got[k] == pytest.approx(float(getattr(ref, k)), rel=1e-12, abs=1e-12 * scale)
    assert got["sag"] == pytest.approx(float(ref.sag), rel=1e-9, abs=1e-12 * s)
    assert got["x_sag"] == pytest.approx(float(ref.x_sag), rel=1e-9, abs=1e-12 * s)
    assert got["dV_dH"] == pytest.approx(float(cat.catenary_dV_dH(s, h, H, q)), rel=1e-10, abs=1e-12)
    assert got["state"] == ref.status[()]
    # paper Eq. (6): the curve of Eq. (5) with these constants passes through (s, h)
    if u > 1e-2:
        k = got["k"]
        assert k * math.cosh(s / k + got["c2"]) + got["c1"] == pytest.approx(h, abs=1e-7 * (abs(h) + s))


@given(st.floats(1.0, 500.0), st.floats(-2.0, 2.0), st.floats(-11.0, 1.0), st.floats(0.1, 100.0))
def test_catenary_from_length_matches_reference(s, hs, log_eps, q):
    h = hs * s
    L = math.hypot(s, h) * (1 + 10.0 ** log_eps)
    got = S.catenary_from_length(s, h, L, q)
    ref = cat.catenary_from_length(s, h, L, q)
    assert got["H"] == pytest.approx(float(ref.H), rel=1e-10)
    assert got["length"] == pytest.approx(L, rel=1e-12)
    assert got["state"] == ref.status[()]


def test_catenary_special_cases_and_broadcast():
    s, h, q = 100.0, -50.0, 61.6
    c = math.hypot(s, h)
    out = S.catenary_from_length([1e-6, 0.0, s, s, s, s], [-100, -100, h, h, h, h],
                                 [150, 150, c * 1.01, c * 1.1, c, 0.5 * c], q)
    assert list(out["state"]) == ["drooping", "vertical", "ok", "drooping", "taut", "too_short"]
    assert out["V"][1] == pytest.approx(-q * 25.0, rel=1e-15)
    assert np.isinf(out["H"][4]) and np.isnan(out["H"][5])
    slack = S.catenary_cable([100.0, 100.0], [-50.0, -50.0], [0.0, -5.0], 10.0)
    assert list(slack["state"]) == ["slack", "slack"] and np.all(np.isnan(slack["V"]))
    with pytest.raises(E.InputError):
        S.catenary_cable([1.0, 2.0], [1.0, 2.0, 3.0], 1.0, 1.0)


elastic_cases = st.tuples(st.floats(1e3, 1e6), st.floats(-3.0, 3.0), st.floats(1.0, 400.0),
                          st.floats(0.0, 3.0), st.floats(4.0, 12.0))


@given(elastic_cases)
def test_elastic_catenary_matches_reference_and_finite_differences(case):
    H, a, L0, d, lea = case
    V, q, EA = a * H, d * H / L0, H * 10.0 ** (lea - 3)
    s, h, J, Ls = S.elastic_catenary(H, V, L0, q, EA)
    sr, hr = cat.elastic_catenary_endpoint(H, V, L0, q, EA)
    assert s == pytest.approx(float(sr), rel=1e-12, abs=1e-12 * L0)
    assert h == pytest.approx(float(hr), rel=1e-12, abs=1e-12 * L0)
    assert Ls == pytest.approx(float(cat.elastic_catenary_stretched_length(H, V, L0, q, EA)), rel=1e-13)
    np.testing.assert_allclose(J, cat.elastic_catenary_jacobian(H, V, L0, q, EA), rtol=1e-11, atol=1e-15)
    # analytic partials against central differences of the Rust end point itself
    x = np.array([H, V, L0])
    for col in range(3):
        step = 1e-6 * max(abs(x[col]), H if col == 1 else 1.0)
        xp, xm = x.copy(), x.copy()
        xp[col] += step
        xm[col] -= step
        fp = np.array(S.elastic_catenary(*xp, q, EA)[:2])
        fm = np.array(S.elastic_catenary(*xm, q, EA)[:2])
        fd = (fp - fm) / (2 * step)
        sc = max(1.0, L0 / H)
        np.testing.assert_allclose(J[:, col], fd, rtol=1e-6, atol=1e-7 * sc)


def test_elastic_limits_single_cable():
    # EA -> inf: the Irvine end point with L0 = S reproduces the paper's catenary anchors
    s, h, H, q = 247.0, -150.0, 6.8e4, 61.6
    c = S.catenary_cable(s, h, H, q)
    for EA, tol in ((np.inf, 1e-9), (1e14, 1e-5)):
        se, he, _, _ = S.elastic_catenary(H, c["V"], c["length"], q, EA)
        assert abs(se - s) < tol and abs(he - h) < tol
    # q -> 0: the straight linear-elastic cable (s, h) = L0 (1 + T/EA) (H, -V)/T
    H, V, L0, EA = 4e4, 2.5e4, 300.0, 1e8
    T = math.hypot(H, V)
    s0, h0, _, _ = S.elastic_catenary(H, V, L0, 0.0, EA)
    assert s0 == pytest.approx(L0 * (1 + T / EA) * H / T, rel=1e-14)
    assert h0 == pytest.approx(-L0 * (1 + T / EA) * V / T, rel=1e-14)


# --- platform statics ----------------------------------------------------------------------

def test_home_pose_paper_equations():
    st_ = CR.catenary_statics(HOME)
    assert st_.converged and st_.status == pk.Status.OK and st_.iterations <= 10
    # symmetric 6-6 layout: every cable carries a sixth of the weight at the cabin (Eq. 1)
    np.testing.assert_allclose(st_.V, MASS * G / 6, rtol=1e-12)
    # equilibrium (Eq. 1) from an independent wrench assembly
    assert np.abs(wrench_on_platform(HOME, st_.H, st_.V)).max() < 1e-6
    # vertical balance of each cable: V + V_base = -q S (Eq. 4: S times q is its weight)
    np.testing.assert_allclose(st_.V + st_.V_base, -Q * st_.lengths, rtol=1e-12)
    np.testing.assert_allclose(st_.T_platform, np.hypot(st_.H, st_.V), rtol=1e-14)
    # Eq. (13) with the leading-order estimate q^2 s^4 / (24 H^2 chord) (within 1 %)
    l = cable_vectors(BASE, PLAT, HOME)
    s = np.hypot(l[:, 0], l[:, 1])
    est = cat.delta_length_estimate(s, st_.straight, st_.H, Q)
    np.testing.assert_allclose(st_.delta, est, rtol=1e-2)
    np.testing.assert_allclose(st_.straight, np.linalg.norm(l, axis=1), rtol=1e-14)
    # against the reference solver
    ref = cat.catenary_statics(BASE, PLAT, MASS, Q, HOME)
    for k in ("H", "V", "V_base", "lengths", "delta", "sag"):
        np.testing.assert_allclose(getattr(st_, k), getattr(ref, k), rtol=1e-10)
    assert list(st_.cable_state) == ["ok"] * 6 and np.all(st_.cable_status == 0)


@FEW
@given(poses)
def test_statics_matches_reference_solver(p):
    pose = np.array(p)
    ref = cat.catenary_statics(BASE, PLAT, MASS, Q, pose)
    if not ref.converged:
        return
    for method in ("newton", "paper"):
        try:
            got = CR.catenary_statics(pose, method=method)
        except E.ConvergenceError:
            assert method == "paper"     # the paper's iteration may fail; Newton must not
            continue
        np.testing.assert_allclose(got.H, ref.H, rtol=1e-10)
        np.testing.assert_allclose(got.V, ref.V, rtol=1e-9, atol=1e-6)
        np.testing.assert_allclose(got.delta, ref.delta, rtol=1e-8, atol=1e-10)
        assert list(got.cable_state) == list(ref.status)
        assert np.abs(wrench_on_platform(pose, got.H, got.V)).max() < 1e-6


def test_newton_and_paper_agree_on_trajectory_and_warm_start():
    P = pk.fast_2001_trajectory(np.linspace(0, 200, 41))
    a = CR.catenary_statics(P)
    b = CR.catenary_statics(P, method="paper")
    w = CR.catenary_statics(P, warm_start=True)
    assert np.all(a.converged) and np.all(b.converged) and np.all(w.converged)
    np.testing.assert_allclose(a.H, b.H, rtol=1e-10)
    np.testing.assert_allclose(a.H, w.H, rtol=1e-10)
    # the cold start (the straight solution with half of each cable's weight hung at the
    # platform, within O(u²) of H) takes two Newton steps per pose here, the straight
    # massless start three; the warm start (previous H, or the secant of the last two) never
    # needs more on this coarse (5 s) trajectory
    assert np.all(a.iterations <= 2)
    assert w.iterations.sum() <= a.iterations.sum()
    assert np.all(a.H > 0) and np.all(a.status == pk.Status.OK)


def test_batch_threads_bitwise_identical():
    rng = np.random.default_rng(3)
    P = HOME + rng.uniform(-1, 1, (700, 6)) * [15, 15, 15, 0.12, 0.12, 0.12]
    P[5] = np.nan
    for kw in (dict(), dict(warm_start=True), dict(method="paper")):
        a = CR.catenary_statics(P, threads=1, **kw)
        b = CR.catenary_statics(P, threads=2, **kw)
        for k in ("H", "V", "lengths", "residual", "iterations", "status", "cable_status"):
            np.testing.assert_array_equal(getattr(a, k), getattr(b, k))
    assert a.status[5] == pk.Status.INVALID_INPUT and np.all(np.isnan(a.H[5]))
    # batched rows equal the single calls (cold start)
    one = CR.catenary_statics(P[7])
    np.testing.assert_array_equal(CR.catenary_statics(P[:10]).H[7], one.H)


def test_drooping_cable_is_reported_and_paper_iteration_fails_honestly():
    st_ = CR.catenary_statics(DROOP_POSE)
    ref = cat.catenary_statics(BASE, PLAT, MASS, Q, DROOP_POSE)
    assert st_.converged and st_.status == pk.Status.SLACK
    assert list(st_.cable_state) == list(ref.status) and st_.cable_state[3] == "drooping"
    assert st_.V[3] <= 0 < st_.H[3] and st_.drooping[3] and st_.cable_status[3] == pk.Status.SLACK
    np.testing.assert_allclose(st_.H, ref.H, rtol=1e-10)
    with pytest.raises(E.ConvergenceError) as ei:
        CR.catenary_statics(DROOP_POSE, method="paper")
    assert ei.value.iterations == 100 and ei.value.residual > 0
    b = CR.catenary_statics(np.stack([HOME, DROOP_POSE]), method="paper")
    assert list(b.status) == [pk.Status.OK, pk.Status.NOT_CONVERGED]
    assert list(b.converged) == [True, False]


def test_slack_and_out_of_bounds_poses():
    # cabin above the tower tops: the cables could only hold it by pushing
    above = np.array([0.0, 0.0, 20.0, 0.0, 0.0, 0.0])
    b = CR.catenary_statics(above[None])
    assert b.status[0] == pk.Status.SLACK and not b.converged[0]
    assert np.any(b.cable_state[0] == "slack") and np.any(~(b.H[0] > 0))
    with pytest.raises(E.ConvergenceError):
        CR.catenary_statics(above)
    # straight model: massless tensions directly, the pushing cables are flagged
    s = CR.catenary_statics(above[None], model="straight")
    assert s.status[0] == pk.Status.SLACK and np.all(s.T_platform[0] < 0)
    # tension bounds: 75 kN cables against f_max = 50 kN
    lim = pk.CableRobot(BASE, PLAT, MASS, cable_mass=6.28, f_max=5e4, home=HOME)
    r = lim.catenary_statics(HOME)
    assert r.status == pk.Status.OUT_OF_BOUNDS and np.all(r.cable_status == pk.Status.OUT_OF_BOUNDS)
    assert np.all(r.T_base > 5e4)


def test_elastic_statics_matches_reference_and_limits():
    ea = 1e8
    cr = elastic_robot(ea)
    st_ = cr.catenary_statics(HOME)           # default: elastic, since EA is set
    assert st_.model == "elastic" and st_.converged
    ref = cat.catenary_statics(BASE, PLAT, MASS, Q, HOME, EA=ea)
    for k in ("H", "V", "unstretched", "lengths"):
        np.testing.assert_allclose(getattr(st_, k), getattr(ref, k), rtol=1e-9)
    # catenary.md §6: unstretched length to pay out = chord + 0.21 m, stretch 0.23 m
    np.testing.assert_allclose(st_.unstretched - st_.straight, 0.21, atol=0.01)
    np.testing.assert_allclose(st_.lengths - st_.unstretched, 0.23, atol=0.01)
    p = cr.catenary_statics(HOME, method="paper")
    np.testing.assert_allclose(p.H, st_.H, rtol=1e-9)
    # EA -> inf tends to the inextensible catenary (error ~ 1/EA)
    inext = CR.catenary_statics(HOME)
    errs = []
    for e in (1e9, 1e11, 1e13):
        r = elastic_robot(e).catenary_statics(HOME)
        errs.append(np.abs(r.H - inext.H).max() / inext.H.max())
        np.testing.assert_allclose(r.unstretched, inext.lengths, rtol=10 * 1e5 / e)
    assert errs[0] > errs[1] > errs[2] and errs[2] < 1e-6
    # trajectory: elastic vs reference at one off-home pose
    pose = pk.fast_2001_trajectory(120.0)
    np.testing.assert_allclose(cr.catenary_statics(pose).H,
                               cat.catenary_statics(BASE, PLAT, MASS, Q, pose, EA=ea).H, rtol=1e-9)


def test_cable_weight_to_zero_tends_to_straight_model():
    pose = pk.fast_2001_trajectory(150.0)
    f = np.linalg.solve(CR.jacobian(pose).T, [0, 0, -MASS * G, 0, 0, 0])
    l = cable_vectors(BASE, PLAT, pose)
    H_straight = f * np.hypot(l[:, 0], l[:, 1]) / np.linalg.norm(l, axis=1)
    straight = CR.catenary_statics(pose, model="straight")
    np.testing.assert_allclose(straight.H, H_straight, rtol=1e-10)
    np.testing.assert_allclose(straight.T_platform, f, rtol=1e-10)
    errs = []
    for rho in (1e-2, 1e-4, 1e-6):
        light = pk.CableRobot(BASE, PLAT, MASS, cable_mass=rho, home=HOME)
        r = light.catenary_statics(pose)
        errs.append(np.abs(r.H - H_straight).max() / H_straight.max())
        assert np.abs(r.delta).max() < 1e-3 * rho
    assert errs[0] > errs[1] > errs[2] and errs[2] < 1e-7
    # exactly massless cables: the catenary model is the straight one
    zero = pk.CableRobot(BASE, PLAT, MASS, cable_mass=0.0, home=HOME).catenary_statics(pose)
    np.testing.assert_allclose(zero.H, H_straight, rtol=1e-10)
    # linear-elastic straight cables: unstretched = chord/(1 + T/EA)
    se = elastic_robot(1e8, cable_mass=0.0).catenary_statics(pose, model="straight")
    np.testing.assert_allclose(se.unstretched, se.straight / (1 + f / 1e8), rtol=1e-12)


def test_approximation_error_along_trajectory_matches_reference():
    t = np.linspace(0, 200, 21)
    ae = CR.approximation_error(pk.fast_2001_trajectory(t))
    _, ref = cat._fast_trajectory_analysis(200.0, 21)
    np.testing.assert_allclose(ae.per_cable, np.abs(ref.delta), rtol=1e-8)
    assert ae.max == pytest.approx(float(np.abs(ref.delta).max()), rel=1e-8)
    # catenary.md §6: 3.64 m on cable 0 at t = 200 s, far above the paper's 10 cm
    assert ae.argmax == (20, 0) and 3.5 < ae.max < 3.8
    assert ae.per_pose.shape == (21,) and np.all(ae.status == pk.Status.OK)


def test_cable_curves_follow_the_catenary():
    pts = CR.cable_curves(HOME, n=41)
    assert pts.shape == (6, 41, 3)
    st_ = CR.catenary_statics(HOME)
    R = rotation_zyx(*HOME[3:])
    plat_w = HOME[:3] + PLAT @ R.T
    np.testing.assert_allclose(pts[:, 0], BASE, atol=1e-9)
    np.testing.assert_allclose(pts[:, -1], plat_w, atol=1e-9)
    for i in range(6):
        ref = cat.catenary_curve_world(BASE[i], plat_w[i], st_.H[i], Q, n=41)
        np.testing.assert_allclose(pts[i], ref, atol=1e-8)
        chord_z = np.linspace(BASE[i, 2], plat_w[i, 2], 41)
        assert (chord_z - pts[i, :, 2]).max() == pytest.approx(st_.sag[i], rel=1e-3)
    # elastic curves end at the anchors too; straight curves are the chords
    el = elastic_robot(1e8).cable_curves(HOME, n=11)
    np.testing.assert_allclose(el[:, -1], plat_w, atol=1e-6)
    sc = CR.cable_curves(HOME, n=3, model="straight")
    np.testing.assert_allclose(sc[:, 1], (BASE + plat_w) / 2, atol=1e-9)


def test_bad_input():
    with pytest.raises(E.NonFiniteError):
        CR.catenary_statics([np.nan, 0, -150, 0, 0, 0])
    with pytest.raises(E.ShapeError):
        CR.catenary_statics(np.zeros((3, 5)))
    with pytest.raises(E.InputError):
        CR.catenary_statics(HOME, model="rubber")
    with pytest.raises(E.InputError):
        CR.catenary_statics(HOME, method="magic")
    with pytest.raises(E.InputError):
        CR.catenary_statics(HOME, model="elastic")          # FAST preset has no EA
    with pytest.raises(E.InputError):
        CR.catenary_statics(HOME, tol=0.0)
    with pytest.raises(E.InputError):
        CR.catenary_statics(np.array(["a"] * 6))
    with pytest.raises(E.InputError):
        CR.cable_curves(HOME, n=1)
    with pytest.raises(E.InputError):
        CR.cable_curves(np.stack([HOME, HOME]))
    # 8 cables: the square equilibrium system needs m = 6
    ang = np.radians(np.arange(8) * 45.0)
    base8 = np.c_[10 * np.cos(ang), 10 * np.sin(ang), np.zeros(8)]
    plat8 = np.c_[np.cos(ang + 0.3), np.sin(ang + 0.3), np.zeros(8)]
    with pytest.raises(E.InputError, match="6 cables"):
        pk.CableRobot(base8, plat8, 10.0, cable_mass=0.1).catenary_statics([0, 0, -5, 0, 0, 0])
    # a vertical cable (base anchor right above its platform anchor): singular, not a crash
    pose = np.r_[BASE[0] - PLAT[0], 0, 0, 0]
    pose[2] = -100.0
    with pytest.raises(E.SingularityError):
        CR.catenary_statics(pose)
    assert CR.catenary_statics(pose[None]).status[0] == pk.Status.SINGULAR
    # empty batch
    assert CR.catenary_statics(np.zeros((0, 6))).H.shape == (0, 6)


def test_raw_core_and_extreme_values_do_not_crash():
    with pytest.raises(E.ShapeError):
        pk._core.catenary_statics(CR._model, np.zeros((3, 5)))
    with pytest.raises(E.InputError):
        pk._core.catenary_statics(CR._model, np.zeros((3, 12))[:, ::2])
    with pytest.raises(E.InputError):
        pk._core.catenary_statics(CR._model, np.zeros((2, 6)), "catenary", "newton", 1e-12, 0)
    with pytest.raises(E.ShapeError):
        pk._core.catenary_from_h(np.ones(2), np.ones(3), np.ones(2), np.ones(2))
    with pytest.raises(E.InputError):
        pk._core.cable_curves(CR._model, HOME, 1)
    # absurd poses: status codes, no panic, no hang
    P = np.array([[1e300, 0, -150, 0, 0, 0], [0, 0, -1e-300, 0, 0, 0], [0, 0, -150, 1e6, -1e6, 3.0],
                  [1e5, -1e5, -1e5, 0, 0, 0], [0, 0, -1e8, 0, 0, 0]])
    for model in ("catenary", "straight"):
        for method in ("newton", "paper"):
            r = CR.catenary_statics(P, model=model, method=method)
            assert r.status.shape == (5,)
            ok = r.status == pk.Status.OK
            assert np.all(np.isfinite(r.H[ok]))
    r = elastic_robot(1e8).catenary_statics(P)
    assert r.status.shape == (5,)
    # single-cable functions with extreme arguments
    out = S.catenary_cable([1e-300, 1e300, 100.0], [0.0, -1e300, -50.0], [1e-300, 1.0, 1e300], [1.0, 1.0, 1.0])
    assert out["state"].shape == (3,)
    s, h, J, L = S.elastic_catenary([1e-300, 1e300], [0.0, 1e300], [1.0, 1.0], [1.0, 0.0], [1.0, np.inf])
    assert J.shape == (2, 2, 3)


def test_report_section_handles_other_robots(tmp_path):
    from parakin.report.render import Context
    from parakin.report.sections.statics import catenary_statics as statics_section

    ctx = Context(out=tmp_path, progress=False)
    ang = np.radians(np.arange(8) * 45.0)
    r8 = pk.CableRobot(np.c_[10 * np.cos(ang), 10 * np.sin(ang), np.zeros(8)],
                       np.c_[np.cos(ang + 0.3), np.sin(ang + 0.3), np.zeros(8)], 10.0, cable_mass=0.1)
    sec = statics_section(r8, ctx)
    assert "6 cables" in sec.markdown and sec.figures == []
    small = pk.CableRobot(BASE * 0.1, PLAT * 0.3, 50.0, cable_mass=0.05, name="small")
    sec = statics_section(small, ctx)
    assert "S − S_l" in sec.markdown and "10 cm" not in sec.markdown
    assert all((tmp_path / f).exists() for f in sec.figures)
