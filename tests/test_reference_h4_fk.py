"""Tests of the H4 forward-kinematics reference (reference.h4_fk).

Reference values come from the chapter (equation / section numbers in the test names),
from known solutions (poses pushed through the inverse kinematics of kinematics.py), from
finite differences, from scipy (multi-start least squares) and from exact sympy algebra.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

from parakin import papers
from reference import h4_fk
from reference.h4_fk import (
    CHAPTER_FK_POSE,
    actuator_points,
    choose_theta0,
    chapter_geometry,
    closure_jacobian,
    closure_jacobian_q,
    closure_residuals,
    fk,
    fk_polynomial_chapter,
    fk_polynomial_direct,
    positions_from_theta,
)
from reference.kinematics import h4_ik, h4_jacobians

H, D, P, Z, M = chapter_geometry()
HYP = settings(max_examples=20, deadline=None, database=None)


def _wrapdiff(a, b):
    return np.abs(np.mod(a - b + np.pi, 2 * np.pi) - np.pi)


def _contains(poses, pose, tol=1e-7):
    for p in poses:
        if np.max(np.abs(p[:3] - pose[:3])) < tol * 100 and _wrapdiff(p[3], pose[3]) < tol:
            return True
    return False


def _poly_vanishes(c, t, rel=1e-9):
    """|c(t)| small against the size of its terms sum |c_k| |t|^k."""
    c = np.asarray(c)
    scale = np.sum(np.abs(c)) * max(1.0, abs(t)) ** (c.size - 1)
    return abs(np.polyval(c, t)) <= rel * scale


reachable_pose = st.tuples(
    st.floats(-15, 15), st.floats(-15, 15), st.floats(-80, -5), st.floats(-1.2, 1.2)
).map(np.array).filter(lambda p: np.all(np.isfinite(h4_ik(H, D, P, Z, M, p))))


# --------------------------------------------------------------------------- chapter numbers


def test_eq33_inverse_kinematics_values():
    """Eq. (33): q for (5, -5, -30, pi/6), printed to 3 decimals."""
    q = h4_ik(H, D, P, Z, M, CHAPTER_FK_POSE)
    np.testing.assert_allclose(q, [13.021, -7.488, 9.679, 15.770], atol=6e-4)


def test_sec322_real_roots_of_the_polynomial():
    """Section 3.2.2: the two real roots T = 0.268 and T = -2.882 (and no others)."""
    q = h4_ik(H, D, P, Z, M, CHAPTER_FK_POSE)
    for c in (fk_polynomial_direct(H, D, P, M, q), fk_polynomial_chapter(H, D, P, M, q)):
        r = np.roots(c)
        real = np.sort(r[np.abs(r.imag) < 1e-8].real)
        np.testing.assert_allclose(real, [-2.882, 0.268], atol=6e-4)
    assert fk_polynomial_direct(H, D, P, M, q).size == 9  # degree 8
    assert fk_polynomial_chapter(H, D, P, M, q).size == 13  # degree 12 ("only twelve")


def test_sec322_assembly_modes():
    """Section 3.2.2: T = 0.268 -> (5, -5, -30, 0.524); T = -2.882 -> (3, -7.95, -14.58, -2.47)."""
    q = h4_ik(H, D, P, Z, M, CHAPTER_FK_POSE)
    res = fk(H, D, P, Z, M, q)
    assert res.n == 2
    order = np.argsort(-res.poses[:, 3])
    m1, m2 = res.poses[order]
    np.testing.assert_allclose(m1, [5, -5, -30, 0.524], atol=5e-4)
    np.testing.assert_allclose(m2, [3, -7.95, -14.58, -2.47], atol=5e-3)
    np.testing.assert_allclose(m1, CHAPTER_FK_POSE, atol=1e-10)
    assert np.all(res.residuals < 1e-10)
    assert np.all(res.branches == 1)
    # the second mode is a genuine assembly mode: the IK of branch +1 maps it back to q
    np.testing.assert_allclose(h4_ik(H, D, P, Z, M, m2), q, atol=1e-9)


# --------------------------------------------------------------------------- the sympy proof


def _sympy_route(h, d, a, b, qz, M2, theta_shift=None):
    """Exact construction over Q(T) of (i) the chapter's Eq. (30) after Eq. (32) and (ii) an
    independent minimal elimination (pairs (1,2), (1,3), (1,4), closure 4 -- a different
    choice than the numpy code). Returns a dict of sympy polynomial-ring elements."""
    from sympy import QQ
    from sympy.polys.fields import field

    K, T = field("T", QQ)
    c, s = (1 - T**2) / (1 + T**2), 2 * T / (1 + T**2)
    if theta_shift == "pi/2":  # theta = pi/2 + phi, T = tan(phi/2)
        c, s = -s, c
    E1, E2 = [-1, -1, 1, 1], [-1, 1, 1, -1]
    Pp = [h * e for e in E1]
    Qq = [d * e for e in E2]
    At = [2 * (Pp[i] * c - a[i]) for i in range(4)]  # Eq. (15)
    Bt = [2 * (Pp[i] * s + Qq[i] - b[i]) for i in range(4)]
    Ct = [K(-2 * qz[i]) for i in range(4)]
    Dt = [a[i] ** 2 + b[i] ** 2 + qz[i] ** 2 - 2 * Pp[i] * (a[i] * c + b[i] * s - Qq[i] * s) - 2 * Qq[i] * b[i] + Pp[i] ** 2 + Qq[i] ** 2 - M2[i] for i in range(4)]
    dA23, dB23, dC23, dD23 = At[1] - At[2], Bt[1] - Bt[2], Ct[1] - Ct[2], Dt[1] - Dt[2]  # Eq. (20)
    dA24, dB24, dC24, dD24 = At[1] - At[3], Bt[1] - Bt[3], Ct[1] - Ct[3], Dt[1] - Dt[3]  # Eq. (21)
    D0 = dA23 * dB24 - dA24 * dB23
    e1 = (dB23 * dC24 - dB24 * dC23) / D0  # Eqs. (22)-(23)
    e2 = (dB23 * dD24 - dB24 * dD23) / D0
    e3 = (dA24 * dC23 - dA23 * dC24) / D0
    e4 = (dA24 * dD23 - dA23 * dD24) / D0
    l0 = e1**2 + e3**2 + 1  # Eq. (24)
    l1 = 2 * e1 * e2 + 2 * e3 * e4 + At[1] * e1 + Bt[1] * e3 + Ct[1]
    l2 = e2**2 + e4**2 + At[1] * e2 + Bt[1] * e4 + Dt[1]
    l1p = 2 * e1 * e2 + 2 * e3 * e4 + At[0] * e1 + Bt[0] * e3 + Ct[0]  # Eq. (27)
    l2p = e2**2 + e4**2 + At[0] * e2 + Bt[0] * e4 + Dt[0]
    dl1, dl2 = l1 - l1p, l2 - l2p
    eq30 = l0 * (dl1 * (l1 * l2p - l1p * l2) + l0 * dl2**2)  # Eq. (30)
    # (ii) direct: Eq. (15) minus Eq. (15): linear in x, y, z; Cramer; closure 4
    rows = [(At[0] - At[j], Bt[0] - Bt[j], Ct[0] - Ct[j], -(Dt[0] - Dt[j])) for j in (1, 2, 3)]

    def det3(m):
        return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))

    Mx = [list(r[:3]) for r in rows]
    det = det3(Mx)
    X = []
    for k in range(3):
        Mk = [[r[3] if col == k else r[col] for col in range(3)] for r in rows]
        X.append(det3(Mk) / det)
    x, y, z = X
    closure4 = x * x + y * y + z * z + At[3] * x + Bt[3] * y + Ct[3] * z + Dt[3]  # Eq. (19)
    return dict(T=T, eq30=eq30, l0=l0, D0=D0, direct=closure4, c=c, s=s)


def _rational_chapter_inputs():
    from sympy import QQ

    h = d = QQ(6)
    a = [QQ(-48), QQ(-48), QQ(6), QQ(48)]
    b = [QQ(-48), QQ(48), QQ(48), QQ(-6)]
    qz = [QQ(13021, 1000), QQ(-7488, 1000), QQ(9679, 1000), QQ(15770, 1000)]  # Eq. (33) as printed
    M2 = [QQ(3 * 42**2)] * 2 + [QQ(2 * 42**2)] * 2  # M1 = M2 = sqrt(3) Qz, M3 = M4 = sqrt(2) Qz
    return h, d, a, b, qz, M2


def _dense(p):
    return [float(v) for v in p.to_dense()]


def test_sympy_proof_chapter_polynomial_factorisation():
    """Exact proof on rational inputs (the chapter geometry, q of Eq. 33 as printed):

    numerator(Eq. 30 after Eq. 32) = const * numerator(lambda_0) * F, where F is the minimal
    (direct) polynomial, of degree 8 and irreducible over Q; numerator(lambda_0) has degree 4
    and no real root (spurious); the denominator is (1+T^2)^2 numerator(Delta_0)^4. Hence the
    chapter's polynomial has degree 12 ("only twelve solutions"), and the FK degree is 8."""
    from sympy import Poly, symbols

    r = _sympy_route(*_rational_chapter_inputs())
    num, den = r["eq30"].numer, r["eq30"].denom
    F = r["direct"].numer
    L0 = r["l0"].numer
    D0 = r["D0"].numer
    ring = num.ring
    Tg = ring.gens[0]
    assert (num.degree(), den.degree()) == (12, 12)
    assert F.degree() == 8 and L0.degree() == 4 and D0.degree() == 2
    quo, rem = num.div(L0 * F)
    assert rem == 0 and quo.degree() == 0  # num = const * lambda_0-factor * F
    quo, rem = den.div((Tg**2 + 1) ** 2 * D0**4)
    assert rem == 0 and quo.degree() == 0
    Ts = symbols("T")
    PF, PL0, PD0 = (Poly(p.as_expr(), Ts) for p in (F, L0, D0))
    factors = PF.factor_list()[1]
    assert len(factors) == 1 and factors[0][0].degree() == 8 and factors[0][1] == 1  # irreducible
    assert PL0.count_roots() == 0  # spurious factor: no real root
    assert PD0.count_roots() == 0
    assert PF.count_roots() == 2  # the chapter's two real roots
    roots = sorted(float(v) for v in PF.nroots(n=15) if abs(complex(v).imag) < 1e-12)
    np.testing.assert_allclose(roots, [-2.882, 0.268], atol=6e-4)
    # lambda_0 is a sum of squares (e1^2 + e3^2 + 1 > 0 for real theta): no real root, as found
    # the numpy constructions agree with the exact polynomials (same rational inputs in floats)
    qf = np.array([13.021, -7.488, 9.679, 15.770])
    Mf = np.sqrt([3 * 42.0**2] * 2 + [2 * 42.0**2] * 2)
    cd = fk_polynomial_direct(6.0, 6.0, P, Mf, qf)
    ce = np.array(_dense(F))
    np.testing.assert_allclose(cd / cd[0], ce / ce[0], rtol=1e-9, atol=1e-12)
    cc = fk_polynomial_chapter(6.0, 6.0, P, Mf, qf)
    cn = np.array(_dense(num))
    np.testing.assert_allclose(cc / cc[0], cn / cn[0], rtol=1e-8, atol=1e-12)


def test_sympy_factorisation_on_a_random_geometry():
    """The same identity on an arbitrary (non-chapter) geometry, exact rationals taken from
    the float inputs: numerator(Eq. 30) = const * numerator(lambda_0) * F, deg F = 8; the numpy
    polynomials match the exact ones to ~1e-12 (normalised by the largest coefficient)."""
    from sympy import QQ

    rng = np.random.default_rng(42)
    h, d = rng.uniform(1, 20, 2)
    Pg = np.c_[rng.uniform(-60, 60, (4, 2)), np.zeros(4)]
    Mg, q = rng.uniform(20, 100, 4), rng.uniform(-60, 60, 4)
    fr = lambda x: QQ(*np.float64(x).as_integer_ratio())  # noqa: E731
    A = actuator_points(Pg, Z, q)
    r = _sympy_route(fr(h), fr(d), [fr(v) for v in A[:, 0]], [fr(v) for v in A[:, 1]], [fr(v) for v in A[:, 2]], [fr(v) ** 2 for v in Mg])
    num, F, L0 = r["eq30"].numer, r["direct"].numer, r["l0"].numer
    quo, rem = num.div(L0 * F)
    assert rem == 0 and quo.degree() == 0 and F.degree() == 8 and num.degree() == 12

    def nrm(c):
        c = np.asarray(c, dtype=float)
        return c / c[np.argmax(np.abs(c))]

    np.testing.assert_allclose(nrm(fk_polynomial_direct(h, d, Pg, Mg, q)), nrm(_dense(F)), atol=1e-12)
    np.testing.assert_allclose(nrm(fk_polynomial_chapter(h, d, Pg, Mg, q)), nrm(_dense(num)), atol=1e-10)


def test_sympy_theta_pi_blind_spot_and_rotation():
    """A solution at theta = pi makes the T^8 coefficient vanish exactly (T = tan(theta/2) =
    infinity): the polynomial drops to degree 7. Rotating the half-angle variable,
    T' = tan((theta - pi/2)/2), restores degree 8 with the root at T' = tan(pi/4) = 1."""
    from sympy import QQ

    h = d = QQ(6)
    a = [QQ(-48), QQ(-48), QQ(6), QQ(48)]
    b = [QQ(-48), QQ(48), QQ(48), QQ(-6)]
    qz = [QQ(1, 2), QQ(-3, 4), QQ(5, 4), QQ(2)]
    E1, E2 = [-1, -1, 1, 1], [-1, 1, 1, -1]
    pose = (QQ(1), QQ(-2), QQ(-40))  # theta = pi: B_i = (x - h E1i, y + d E2i, z)
    B = [(pose[0] - h * E1[i], pose[1] + d * E2[i], pose[2]) for i in range(4)]
    M2 = [(B[i][0] - a[i]) ** 2 + (B[i][1] - b[i]) ** 2 + (B[i][2] - qz[i]) ** 2 for i in range(4)]
    r0 = _sympy_route(h, d, a, b, qz, M2)
    F0 = r0["direct"].numer
    assert F0.degree() == 7  # leading coefficient exactly zero
    r1 = _sympy_route(h, d, a, b, qz, M2, theta_shift="pi/2")
    F1 = r1["direct"].numer
    assert F1.degree() == 8
    assert F1(QQ(1)) == 0  # T' = 1  <->  theta = pi
    # numerically: relative leading coefficient ~ round-off, choose_theta0 rotates, fk finds it
    Pn = np.array([[float(a[i]), float(b[i]), 0.0] for i in range(4)])
    Mn = np.sqrt([float(v) for v in M2])
    qn = np.array([float(v) for v in qz])
    c0 = fk_polynomial_direct(6.0, 6.0, Pn, Mn, qn)
    assert abs(c0[0]) < 1e-12 * np.max(np.abs(c0))
    t0 = choose_theta0(6.0, 6.0, Pn, Mn, qn)
    assert t0 != 0.0
    c1 = fk_polynomial_direct(6.0, 6.0, Pn, Mn, qn, theta0=t0)
    assert _poly_vanishes(c1, np.tan((np.pi - t0) / 2))
    res = fk(6.0, 6.0, Pn, Z, Mn, qn)
    assert _contains(res.poses, np.array([1.0, -2.0, -40.0, np.pi]))


# --------------------------------------------------------------------------- polynomials


@HYP
@given(reachable_pose)
def test_polynomials_vanish_at_tan_half_theta_of_known_poses(pose):
    """Known solution: q = IK(pose) => both polynomials vanish at T = tan(theta/2); a
    rotated polynomial vanishes at tan((theta - theta0)/2)."""
    q = h4_ik(H, D, P, Z, M, pose)
    t = np.tan(pose[3] / 2)
    assert _poly_vanishes(fk_polynomial_direct(H, D, P, M, q), t)
    assert _poly_vanishes(fk_polynomial_chapter(H, D, P, M, q), t, rel=1e-8)
    assert _poly_vanishes(fk_polynomial_direct(H, D, P, M, q, theta0=0.7), np.tan((pose[3] - 0.7) / 2))


def test_raw_chapter_polynomial_carries_the_cleared_denominators():
    """Raw route (every lambda times Delta_0^2, all terms homogenised): degree 36 =
    (1+T^2)^8 Delta_0(T)^4 x reduced (degree 12); Delta_0 evaluated from its definition
    Delta_0 = dA23 dB24 - dA24 dB23 (Eqs. 20-23) at theta(T), times (1+T^2)."""
    q = h4_ik(H, D, P, Z, M, CHAPTER_FK_POSE)
    raw = fk_polynomial_chapter(H, D, P, M, q, reduced=False)
    red = fk_polynomial_chapter(H, D, P, M, q)
    assert raw.size == 37 and red.size == 13
    A = actuator_points(P, Z, q)
    E1, E2 = np.array([-1, -1, 1, 1.0]), np.array([-1, 1, 1, -1.0])
    for t in (-1.7, -0.3, 0.2, 0.9, 2.5):
        th = 2 * np.arctan(t)
        Ac = 2 * (H * E1 * np.cos(th) - A[:, 0])
        Bc = 2 * (H * E1 * np.sin(th) + D * E2 - A[:, 1])
        delta0 = (Ac[1] - Ac[2]) * (Bc[1] - Bc[3]) - (Ac[1] - Ac[3]) * (Bc[1] - Bc[2])
        w = 1 + t * t
        np.testing.assert_allclose(np.polyval(raw, t), w**8 * (w * delta0) ** 4 * np.polyval(red, t), rtol=1e-8)


def test_batch_polynomials():
    qs = h4_ik(H, D, P, Z, M, np.array([[0, 0, -42, 0], [5, -5, -30, np.pi / 6], [1, 2, -50, -0.4]]))
    cb = fk_polynomial_direct(H, D, P, M, qs)
    assert cb.shape == (3, 9)
    for i in range(3):
        np.testing.assert_array_equal(cb[i], fk_polynomial_direct(H, D, P, M, qs[i]))
    assert fk_polynomial_chapter(H, D, P, M, qs).shape == (3, 13)
    res = fk(H, D, P, Z, M, qs)
    assert isinstance(res, list) and len(res) == 3


# --------------------------------------------------------------------------- fk


@HYP
@given(reachable_pose, st.lists(st.sampled_from([1, -1]), min_size=4, max_size=4))
def test_fk_recovers_known_poses_with_branches(pose, br):
    """Known solution: every pose pushed through the IK (any branch per chain) is among the
    FK modes, with its branches; every mode maps back to q through the IK of its branches."""
    br = np.array(br)
    q = h4_ik(H, D, P, Z, M, pose, branch=br)
    res = fk(H, D, P, Z, M, q)
    assert _contains(res.poses, pose)
    k = [i for i, p in enumerate(res.poses) if np.max(np.abs(p[:3] - pose[:3])) < 1e-5 and _wrapdiff(p[3], pose[3]) < 1e-7][0]
    np.testing.assert_array_equal(res.branches[k], br)
    assert np.all(res.residuals < 1e-9)
    for p, b in zip(res.poses, res.branches):
        np.testing.assert_allclose(h4_ik(H, D, P, Z, M, p, branch=b), q, atol=1e-8)
    assert res.n <= 8


def test_fk_against_multistart_least_squares():
    """Independent oracle: scipy least_squares on Eq. (14) from many random starts; every
    distinct converged real solution must be among the FK modes."""
    from scipy.optimize import least_squares

    rng = np.random.default_rng(3)
    for q in (h4_ik(H, D, P, Z, M, CHAPTER_FK_POSE), np.array([43.58, 4.975, -24.03, -9.278]), np.zeros(4)):
        res = fk(H, D, P, Z, M, q)
        found = 0
        for _ in range(30):
            x0 = np.r_[rng.uniform(-40, 40, 2), rng.uniform(-90, 90), rng.uniform(-np.pi, np.pi)]
            sol = least_squares(lambda p: closure_residuals(H, D, P, Z, M, q, p), x0, xtol=1e-15, ftol=1e-15, gtol=1e-15)
            if np.max(np.abs(sol.fun)) < 1e-8:
                found += 1
                assert _contains(res.poses, sol.x, tol=1e-6), (q, sol.x, res.poses)
        assert found > 0


def test_fk_equal_joint_coordinates_double_roots():
    """q1 = q2 = q3 = q4 (e.g. the origin pose, q = 0): the Cramer determinant of the
    difference system vanishes for every theta (its z column is zero), each real theta carries
    the two mirror solutions z and 2 q - z, and the polynomial has double roots."""
    q = np.zeros(4)
    c = fk_polynomial_direct(H, D, P, M, q)
    dc = np.polyder(c)
    assert _poly_vanishes(c, 0.0) and _poly_vanishes(dc, 0.0, rel=1e-9)  # double root at T = 0
    X = positions_from_theta(H, D, P, Z, M, q, 0.0)
    assert any(np.allclose(x, [0, 0, -42], atol=1e-9) for x in X)
    assert any(np.allclose(x, [0, 0, 42], atol=1e-9) for x in X)
    res = fk(H, D, P, Z, M, q)
    assert _contains(res.poses, np.array([0, 0, -42.0, 0]))
    assert _contains(res.poses, np.array([0, 0, 42.0, 0]))
    assert res.n % 2 == 0
    for p in res.poses:  # mirror partner present
        assert _contains(res.poses, np.array([p[0], p[1], -p[2], p[3]]))


def test_fk_eight_real_assembly_modes():
    """The degree-8 bound is attained: a geometry with 8 real assembly modes (close root pairs
    near equal q: a close-roots stress case as well)."""
    h, d = 16.32, 10.98
    Pg = np.array([[-33.52, -26.81, 0], [35.01, -1.82, 0], [6.74, -58.27, 0], [20.99, 51.88, 0]])
    Mg = np.array([68.16, 59.15, 92.92, 82.75])
    q = np.array([-9.862, -9.8715, -9.869, -9.860])
    r = np.roots(fk_polynomial_direct(h, d, Pg, Mg, q))
    assert np.all(np.abs(r.imag) < 1e-9)
    res = fk(h, d, Pg, Z, Mg, q)
    assert res.n == 8
    assert np.all(res.residuals < 1e-9)
    for p, b in zip(res.poses, res.branches):
        np.testing.assert_allclose(h4_ik(h, d, Pg, Z, Mg, p, branch=b), q, atol=1e-8)


@HYP
@given(
    st.tuples(st.floats(-6, 6), st.floats(-6, 6), st.floats(-60, -25), st.floats(-1, 1)).map(np.array),
    st.lists(st.floats(-0.3, 0.3), min_size=8, max_size=8),
)
def test_fk_tilted_rails(pose, tilt):
    """Rails not along +z (the elimination only uses A_i = P_i + q_i z_i)."""
    Zt = np.c_[np.reshape(tilt, (4, 2)), np.ones(4)]
    Zt /= np.linalg.norm(Zt, axis=1, keepdims=True)
    q = h4_ik(H, D, P, Zt, M, pose)
    if not np.all(np.isfinite(q)):
        return
    res = fk(H, D, P, Zt, M, q)
    assert _contains(res.poses, pose)
    assert np.all(res.residuals < 1e-9)


def test_theta0_rotation_gives_the_same_modes():
    q = h4_ik(H, D, P, Z, M, [2.0, 3.0, -50.0, -0.6])
    a = fk(H, D, P, Z, M, q, theta0=0.0).poses
    b = fk(H, D, P, Z, M, q, theta0=1.3).poses
    assert a.shape == b.shape
    for p in b:
        assert _contains(a, p)


# --------------------------------------------------------------------------- closure Jacobian


@HYP
@given(
    st.tuples(st.floats(-20, 20), st.floats(-20, 20), st.floats(-80, 0), st.floats(-3, 3)).map(np.array),
    st.lists(st.floats(-30, 30), min_size=4, max_size=4).map(np.array),
)
def test_closure_jacobian_matches_finite_differences(pose, q):
    J = closure_jacobian(H, D, P, Z, M, q, pose)
    eps = 1e-6
    for j in range(4):
        e = np.zeros(4)
        e[j] = eps * (1.0 if j == 3 else 10.0)
        fd = (closure_residuals(H, D, P, Z, M, q, pose + e) - closure_residuals(H, D, P, Z, M, q, pose - e)) / (2 * e[j])
        np.testing.assert_allclose(J[:, j], fd, rtol=1e-6, atol=1e-5)


def test_closure_jacobian_q_matches_finite_differences():
    pose, q = np.array([3.0, -2.0, -45.0, 0.4]), np.array([1.0, -2.0, 3.0, 0.5])
    Zt = np.c_[[0.1, -0.2, 0.0, 0.3], [0.0, 0.1, -0.1, 0.2], np.ones(4)]
    Zt /= np.linalg.norm(Zt, axis=1, keepdims=True)
    jq = closure_jacobian_q(H, D, P, Zt, M, q, pose)
    for i in range(4):
        e = np.zeros(4)
        e[i] = 1e-6
        fd = (closure_residuals(H, D, P, Zt, M, q + e, pose) - closure_residuals(H, D, P, Zt, M, q - e, pose)) / 2e-6
        np.testing.assert_allclose(fd, np.where(np.arange(4) == i, jq[i], 0.0), atol=1e-5)


@HYP
@given(reachable_pose)
def test_closure_jacobian_is_twice_jx_on_the_manifold(pose):
    """Cross-check with the independent Eq. (34) code of kinematics.py: dPhi/dpose = 2 J_x."""
    q = h4_ik(H, D, P, Z, M, pose)
    _, jx = h4_jacobians(H, D, P, Z, M, pose)
    np.testing.assert_allclose(closure_jacobian(H, D, P, Z, M, q, pose), 2 * jx, rtol=1e-12, atol=1e-9)


def test_closure_batch_shapes():
    poses = np.array([[0, 0, -42, 0], [1, 2, -40, 0.3]])
    q = h4_ik(H, D, P, Z, M, poses)
    assert closure_residuals(H, D, P, Z, M, q, poses).shape == (2, 4)
    assert closure_jacobian(H, D, P, Z, M, q, poses).shape == (2, 4, 4)
    np.testing.assert_allclose(closure_residuals(H, D, P, Z, M, q, poses), 0, atol=1e-9)


# --------------------------------------------------------------------------- reproduction list


def test_reproductions_list():
    by = h4_fk.VALUES
    assert len(by) >= 10
    for item, fn in by.items():
        r = papers.entry(item)
        assert r["source"] == "H4chapter" and r["status"] in papers.STATUSES and callable(fn)
    np.testing.assert_allclose(by["Sec. 3.2.2 real roots T"](), [0.268, -2.882], atol=6e-4)
    assert by["Sec. 3.2.1 degree of the FK polynomial"]() == 8
    assert by["Sec. 3.2.2 'only twelve solutions'"]() == 12
    np.testing.assert_allclose(by["Sec. 3.2.2 assembly modes (x, y, z, theta)"](),
                               [[5, -5, -30, 0.524], [3, -7.95, -14.58, -2.47]], atol=5e-3)


def test_reference_modules_import_nothing_of_parakin():
    """The oracles are independent of the product: every reference module imports in a clean
    interpreter that has only tests/ on its path, without loading any parakin module."""
    import pathlib
    import subprocess
    import sys

    tests_dir = pathlib.Path(h4_fk.__file__).resolve().parents[1]
    code = (
        "import sys, pkgutil, importlib; sys.path.insert(0, %r); import reference; "
        "mods = [importlib.import_module('reference.' + m.name) for m in pkgutil.iter_modules(reference.__path__)]; "
        "bad = sorted(m for m in sys.modules if m == 'parakin' or m.startswith('parakin.')); "
        "assert not bad, bad; print(len(mods))" % str(tests_dir)
    )
    out = subprocess.run([sys.executable, "-I", "-c", code], capture_output=True, text=True, timeout=120,
                         cwd=str(tests_dir.parent.parent))
    assert out.returncode == 0, out.stderr
    assert int(out.stdout.strip()) >= 10
