"""Tests of reference.forces against independent oracles.

Oracles: scipy.optimize.nnls / lsq_linear / linprog (HiGHS), scipy.spatial.ConvexHull,
closed-form solutions derived by hand (stated in each test), brute-force enumeration of
basic solutions (the fundamental theorem of LP that Su et al. quote in Sec. 3.2), and a
directly summed force/moment balance. No expected value is produced by the code under
test.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq, linprog, lsq_linear
from scipy.optimize import nnls as scipy_nnls
from scipy.spatial import ConvexHull

from parakin import papers
from reference import forces as F
from reference.kinematics import cable_jacobian, rotation_zyx

G0 = 9.80665
SETTINGS = settings(max_examples=60, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow])
seeds = st.integers(min_value=0, max_value=2**32 - 1)


# ---------------------------------------------------------------------------------------
# geometry helpers (test-local, built from the CONVENTIONS text, not from the module)
# ---------------------------------------------------------------------------------------


def fast_geometry():
    """FAST preset: towers r = 250 m at z = 0, cabin r = 3 m; base c-10 -> cabin c-50,
    base c+10 -> cabin c+50 for c = 0, 120, 240 deg; cables ordered by base angle
    -10, 10, 110, 130, 230, 250 deg."""
    pairs = []
    for c in (0.0, 120.0, 240.0):
        pairs.append((c - 10.0, c - 50.0))
        pairs.append((c + 10.0, c + 50.0))
    order = [-10.0, 10.0, 110.0, 130.0, 230.0, 250.0]
    pairs.sort(key=lambda p: order.index(p[0]))
    base = np.array([[250 * np.cos(np.radians(a)), 250 * np.sin(np.radians(a)), 0.0] for a, _ in pairs])
    cabin = np.array([[3 * np.cos(np.radians(b)), 3 * np.sin(np.radians(b)), 0.0] for _, b in pairs])
    return base, cabin


def fast_pose(t):
    """p(t) = p0 + (0.01, -0.01, -0.005) t, R(t) = T Rzyx(a, a, a) T, a = 0.00075 t;
    the angles are extracted from the matrix (R = Rz(al) Ry(be) Rx(ga))."""
    T = np.diag([1.0, -1.0, -1.0])
    a = 0.00075 * t
    R = T @ rotation_zyx(a, a, a) @ T
    al = np.arctan2(R[1, 0], R[0, 0])
    be = -np.arcsin(R[2, 0])
    ga = np.arctan2(R[2, 1], R[2, 2])
    p = np.array([0.0, 0.0, -150.0]) + t * np.array([0.01, -0.01, -0.005])
    return np.r_[p, al, be, ga]


W_FAST = np.array([0.0, 0.0, -20000.0 * G0, 0.0, 0.0, 0.0])


def cube8_geometry():
    """8-cable fully constrained robot: base anchors at the corners of [-2, 2]^3, platform
    anchors at the corners of a 0.3 x 0.2 x 0.1 box, top cables crossed in x and bottom
    cables crossed in y (so that the cables also resist moments)."""
    base, plat = [], []
    for sx, sy, sz in itertools.product((-1, 1), repeat=3):
        base.append([2.0 * sx, 2.0 * sy, 2.0 * sz])
        if sz > 0:
            plat.append([-0.15 * sx, 0.10 * sy, 0.05 * sz])
        else:
            plat.append([0.15 * sx, -0.10 * sy, 0.05 * sz])
    return np.array(base), np.array(plat)


def lp_feasible(J, w, lo, hi):
    """Independent oracle: is {f : J^T f = w, lo <= f <= hi} non-empty? (HiGHS, scaled)"""
    AT = J.T
    rn = np.linalg.norm(AT, axis=1)
    s = max(np.max(np.abs(w)), np.max(np.abs(np.r_[lo, hi][np.isfinite(np.r_[lo, hi])])), 1.0)
    bnds = [(a / s, None if np.isinf(b) else b / s) for a, b in zip(lo, hi)]
    r = linprog(np.zeros(J.shape[0]), A_eq=AT / rn[:, None], b_eq=w / rn / s, bounds=bnds,
                method="highs")
    assert r.status in (0, 2), r.message
    return r.status == 0


def lp_margin(J, w, lo, hi):
    """Largest t with a solution f >= lo + t, f <= hi - t (LP), to skip borderline cases."""
    m = J.shape[0]
    AT = J.T
    rn = np.linalg.norm(AT, axis=1)
    s = max(np.max(np.abs(w)), np.max(np.abs(np.r_[lo, hi][np.isfinite(np.r_[lo, hi])])), 1.0)
    A_ub = np.vstack([np.hstack([-np.eye(m), np.ones((m, 1))])]
                     + ([np.hstack([np.eye(m), np.ones((m, 1))])] if np.all(np.isfinite(hi)) else []))
    b_ub = np.r_[-lo / s] if not np.all(np.isfinite(hi)) else np.r_[-lo / s, hi / s]
    r = linprog(np.r_[np.zeros(m), -1.0], A_ub=A_ub, b_ub=b_ub,
                A_eq=np.hstack([AT / rn[:, None], np.zeros((6, 1))]), b_eq=w / rn / s,
                bounds=[(None, None)] * (m + 1), method="highs")
    if r.status == 2:
        return -np.inf
    if r.status == 3:
        return np.inf
    return -r.fun * s


# ---------------------------------------------------------------------------------------
# NNLS
# ---------------------------------------------------------------------------------------


def check_kkt_nnls(A, b, x, rtol=1e-8):
    """KKT of NNLS: x >= 0, dual w = A^T(b - Ax) <= 0 (up to tol), w_j = 0 where x_j > 0."""
    w = A.T @ (b - A @ x)
    scale = (np.linalg.norm(A, axis=0).max() if A.size else 1) * (np.linalg.norm(b) + 1e-300)
    assert np.all(x >= 0)
    assert np.all(w <= rtol * scale)
    assert np.all(np.abs(w[x > 0]) <= rtol * scale)


def test_nnls_textbook_example():
    # min (x1 - 2)^2 + (x1 - 1)^2 + (x2 - 1)^2 -> x1 = mean(2, 1) = 1.5, x2 = 1,
    # residual (0.5, -0.5, 0): norm sqrt(0.5)
    A = np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    x, r = F.nnls(A, np.array([2.0, 1.0, 1.0]))
    np.testing.assert_allclose(x, [1.5, 1.0], atol=1e-15)
    assert r == pytest.approx(np.sqrt(0.5), rel=1e-15)
    # b in the negative orthant: A^T b <= 0 so x = 0 satisfies KKT; rnorm = |b| = sqrt 3
    x, r = F.nnls(A, -np.ones(3))
    np.testing.assert_array_equal(x, [0.0, 0.0])
    assert r == pytest.approx(np.sqrt(3.0), rel=1e-15)


@SETTINGS
@given(seed=seeds, m=st.integers(1, 9), n=st.integers(1, 9))
def test_nnls_matches_scipy_random(seed, m, n):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(m, n)) * 10.0 ** rng.uniform(-3, 3)
    b = rng.normal(size=m) * 10.0 ** rng.uniform(-3, 3)
    x, r = F.nnls(A, b)
    xs, rs = scipy_nnls(A, b)
    assert r == pytest.approx(rs, rel=1e-9, abs=1e-12 * np.linalg.norm(b))
    np.testing.assert_allclose(A @ x, A @ xs, rtol=0, atol=1e-9 * np.linalg.norm(b))
    check_kkt_nnls(A, b, x)
    if m >= n and np.linalg.cond(A) < 1e6:
        np.testing.assert_allclose(x, xs, rtol=0, atol=1e-8 * (np.abs(xs).max() + 1e-300))


@SETTINGS
@given(seed=seeds, m=st.integers(2, 8), n=st.integers(2, 9), k=st.integers(1, 4))
def test_nnls_rank_deficient(seed, m, n, k):
    rng = np.random.default_rng(seed)
    k = max(1, min(k, m - 1, n - 1))
    # integer factors: A = B C is exactly rank k in floating point, so scipy is a valid
    # oracle (with rounded factors its answer can blow up to |x| ~ 1e14 and violate KKT)
    A = (rng.integers(-3, 4, size=(m, k)) @ rng.integers(-3, 4, size=(k, n))).astype(float)
    b = rng.normal(size=m)
    x, r = F.nnls(A, b)
    xs, rs = scipy_nnls(A, b)
    # x is not unique, but the projection A x and the residual are
    assert r == pytest.approx(rs, rel=1e-8, abs=1e-10)
    np.testing.assert_allclose(A @ x, A @ xs, atol=1e-8 * np.linalg.norm(b))
    check_kkt_nnls(A, b, x, rtol=1e-7)


@SETTINGS
@given(seed=seeds, m=st.integers(2, 8), n=st.integers(2, 9), k=st.integers(1, 4))
def test_nnls_numerically_rank_deficient_satisfies_kkt(seed, m, n, k):
    # rounded low-rank product: the KKT conditions certify optimality independently of
    # any other solver; the residual is never worse than |b| (x = 0) and the
    # solution stays of the size of the data (no blow-up through rounding-level columns)
    rng = np.random.default_rng(seed)
    k = max(1, min(k, m - 1, n - 1))
    A = rng.normal(size=(m, k)) @ rng.normal(size=(k, n))
    b = rng.normal(size=m)
    x, r = F.nnls(A, b)
    check_kkt_nnls(A, b, x, rtol=1e-7)
    assert r <= np.linalg.norm(b) * (1 + 1e-12)
    assert np.abs(x).max() <= 1e8 * np.linalg.norm(b) / np.linalg.norm(A, 2)


@SETTINGS
@given(seed=seeds)
def test_nnls_zero_and_duplicate_columns(seed):
    rng = np.random.default_rng(seed)
    A0 = rng.normal(size=(6, 4))
    b = rng.normal(size=6)
    x0, r0 = scipy_nnls(A0, b)
    # zero columns never enter the passive set (their dual is exactly 0)
    Az = np.hstack([A0[:, :2], np.zeros((6, 1)), A0[:, 2:], np.zeros((6, 1))])
    x, r = F.nnls(Az, b)
    assert x[2] == 0.0 and x[5] == 0.0
    np.testing.assert_allclose(x[[0, 1, 3, 4]], x0, atol=1e-10 * (1 + np.abs(x0).max()))
    assert r == pytest.approx(r0, rel=1e-10)
    # duplicated columns: the pair shares the single column's coefficient
    Ad = np.hstack([A0, A0[:, [1]], A0[:, [3]]])
    x, r = F.nnls(Ad, b)
    assert r == pytest.approx(r0, rel=1e-10, abs=1e-12)
    np.testing.assert_allclose([x[0], x[1] + x[4], x[2], x[3] + x[5]], x0,
                               atol=1e-9 * (1 + np.abs(x0).max()))


def test_nnls_b_zero_and_in_cone_and_outside():
    rng = np.random.default_rng(7)
    A = rng.normal(size=(6, 8))
    x, r = F.nnls(A, np.zeros(6))
    assert np.all(x == 0.0) and r == 0.0
    # b in the cone: b = A x0 with x0 >= 0 -> residual 0 (wide A: x not unique)
    x0 = np.abs(rng.normal(size=8)) * (rng.random(8) > 0.4)
    x, r = F.nnls(A, A @ x0)
    assert r <= 1e-12 * np.linalg.norm(A @ x0)
    # tall full-rank A: b = A x0 recovers x0 exactly, zeros included
    At = rng.normal(size=(9, 5))
    x0 = np.array([0.0, 2.0, 0.0, 0.5, 3.0])
    x, r = F.nnls(At, At @ x0)
    np.testing.assert_allclose(x, x0, atol=1e-12)
    # outside: A >= 0 and b <= 0: A^T b <= 0 so x = 0 is the KKT point, rnorm = |b|
    Ap = np.abs(rng.normal(size=(5, 7)))
    b = -np.abs(rng.normal(size=5))
    x, r = F.nnls(Ap, b)
    assert np.all(x == 0.0)
    assert r == pytest.approx(np.linalg.norm(b), rel=1e-15)


def test_safeguards_terminate_without_dual_tolerance():
    # With tol = 0 rounding-level positive duals of duplicated / exactly dependent columns
    # are candidates; the Lawson-Hanson safeguards (independence test, z_t > 0 test) must
    # reject them instead of cycling to the iteration cap, and the result is a KKT point.
    for seed in range(40):
        rng = np.random.default_rng(seed)
        A0 = (rng.integers(-3, 4, size=(6, 3)) @ rng.integers(-3, 4, size=(3, 8))).astype(float)
        A = np.hstack([A0, A0[:, :3]])
        b = rng.normal(size=6)
        out = F.nnls(A, b, tol=0.0, full_output=True)
        assert out.converged
        assert out.rnorm == pytest.approx(scipy_nnls(A, b)[1], rel=1e-9, abs=1e-12)
        check_kkt_nnls(A, b, out.x)
        lo, hi = -np.ones(11), np.ones(11)
        outb = F.bvls(A, b, lo, hi, tol=0.0, full_output=True)
        assert outb.converged
        check_kkt_bvls(A, b, lo, hi, outb.x)


def test_nnls_batched_and_broadcast():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(4, 3, 6, 7))
    b = rng.normal(size=(3, 6))
    x, r = F.nnls(A, b)
    assert x.shape == (4, 3, 7) and r.shape == (4, 3)
    for i, j in itertools.product(range(4), range(3)):
        xs, rs = scipy_nnls(A[i, j], b[j])
        assert r[i, j] == pytest.approx(rs, rel=1e-10)
        np.testing.assert_allclose(x[i, j], xs, atol=1e-10 * (1 + np.abs(xs).max()))


def test_nnls_scale_invariance():
    rng = np.random.default_rng(11)
    A = rng.normal(size=(6, 8))
    b = rng.normal(size=6)
    x, r = F.nnls(A, b)
    for ca, cb in [(1e-6, 1e5), (1e4, 1e-7)]:
        xs, rs = F.nnls(ca * A, cb * b)
        np.testing.assert_allclose(xs, x * cb / ca, rtol=1e-9, atol=1e-12 * cb / ca)
        assert rs == pytest.approx(r * cb, rel=1e-9)


def test_nnls_iteration_cap():
    rng = np.random.default_rng(5)
    A = rng.normal(size=(10, 8))
    b = A @ np.abs(rng.normal(size=8))  # all 8 columns end up passive: >= 8 iterations
    with pytest.raises(RuntimeError):
        F.nnls(A, b, maxiter=2)
    out = F.nnls(A, b, maxiter=2, full_output=True)
    assert not out.converged and out.iterations == 3 and np.all(out.x >= 0)
    out = F.nnls(A, b, full_output=True)
    assert out.converged and out.iterations <= 3 * 8 and out.passive.all()


# ---------------------------------------------------------------------------------------
# BVLS
# ---------------------------------------------------------------------------------------


def check_kkt_bvls(A, b, lo, hi, x, rtol=1e-8):
    """KKT of BVLS: lo <= x <= hi; dual w = A^T(b - Ax): w <= 0 at lo, w >= 0 at hi,
    w = 0 in between."""
    w = A.T @ (b - A @ x)
    scale = np.linalg.norm(A, axis=0).max() * (np.linalg.norm(b) + np.linalg.norm(A) * np.linalg.norm(x) + 1e-300)
    tol = rtol * scale
    assert np.all(x >= lo) and np.all(x <= hi)
    at_lo = x <= lo
    at_hi = x >= hi
    free = ~(at_lo | at_hi)
    assert np.all(w[at_lo & ~at_hi] <= tol)
    assert np.all(w[at_hi & ~at_lo] >= -tol)
    assert np.all(np.abs(w[free]) <= tol)


@SETTINGS
@given(seed=seeds, m=st.integers(1, 9), n=st.integers(1, 8))
def test_bvls_matches_lsq_linear(seed, m, n):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(m, n))
    b = rng.normal(size=m) * 3.0
    lo = rng.normal(size=n) - 0.5
    hi = lo + rng.uniform(0.1, 2.0, size=n)
    x, r = F.bvls(A, b, lo, hi)
    ref = lsq_linear(A, b, bounds=(lo, hi), method="bvls", tol=1e-14)
    cost = 0.5 * r**2
    assert cost <= ref.cost * (1 + 1e-9) + 1e-14  # never worse than scipy
    check_kkt_bvls(A, b, lo, hi, x)
    assert r == pytest.approx(np.linalg.norm(A @ x - b), rel=1e-12, abs=1e-14)
    if m >= n and np.linalg.cond(A) < 1e6:
        assert cost == pytest.approx(ref.cost, rel=1e-8, abs=1e-13)
        np.testing.assert_allclose(x, ref.x, atol=1e-7)


def test_bvls_special_cases():
    rng = np.random.default_rng(2)
    A = rng.normal(size=(7, 5))
    b = rng.normal(size=7)
    # lo = 0, hi = inf is NNLS
    x, r = F.bvls(A, b, 0.0, np.inf)
    xs, rs = scipy_nnls(A, b)
    np.testing.assert_allclose(x, xs, atol=1e-12)
    # no bounds: ordinary least squares
    x, r = F.bvls(A, b, -np.inf, np.inf)
    np.testing.assert_allclose(x, np.linalg.lstsq(A, b, rcond=None)[0], atol=1e-12)
    # A = I: separable, x = clip(b, lo, hi)
    bb = rng.normal(size=5) * 2
    lo, hi = -np.ones(5) * 0.5, np.ones(5)
    x, r = F.bvls(np.eye(5), bb, lo, hi)
    np.testing.assert_allclose(x, np.clip(bb, lo, hi), atol=1e-15)
    # a fixed variable (lo == hi) stays put; the rest solve the reduced problem
    lo = np.array([-1.0, 0.3, -1.0, -1.0, -1.0])
    hi = np.array([1.0, 0.3, 1.0, 1.0, 1.0])
    x, r = F.bvls(A, b, lo, hi)
    assert x[1] == 0.3
    keep = [0, 2, 3, 4]
    ref = lsq_linear(A[:, keep], b - A[:, 1] * 0.3, bounds=(lo[keep], hi[keep]), method="bvls", tol=1e-14)
    np.testing.assert_allclose(x[keep], ref.x, atol=1e-8)


@SETTINGS
@given(seed=seeds)
def test_bvls_degenerate(seed):
    rng = np.random.default_rng(seed)
    A0 = rng.normal(size=(6, 3)) @ rng.normal(size=(3, 5))  # rank 3
    A = np.hstack([A0, np.zeros((6, 1)), A0[:, [0]]])  # + zero and duplicate column
    b = rng.normal(size=6) * 4
    lo = -rng.uniform(0, 1, 7)
    hi = rng.uniform(0, 1, 7)
    x, r = F.bvls(A, b, lo, hi)
    ref = lsq_linear(A, b, bounds=(lo, hi), method="trf", tol=1e-14, lsq_solver="exact")
    ref2 = lsq_linear(A, b, bounds=(lo, hi), method="bvls", tol=1e-14)
    best = min(ref.cost, ref2.cost)
    assert 0.5 * r**2 <= best * (1 + 1e-7) + 1e-12
    check_kkt_bvls(A, b, lo, hi, x, rtol=1e-7)


# ---------------------------------------------------------------------------------------
# LDP
# ---------------------------------------------------------------------------------------


def test_ldp_known_solutions():
    # min |x| s.t. x1 >= 1, x2 >= 1: x = (1, 1)
    out = F.ldp(np.eye(2), np.ones(2))
    assert out.feasible
    np.testing.assert_allclose(out.x, [1.0, 1.0], atol=1e-14)
    # min |x| s.t. x1 + x2 >= 2: projection of 0 on the half-plane, x = (1, 1)
    out = F.ldp(np.array([[1.0, 1.0]]), np.array([2.0]))
    np.testing.assert_allclose(out.x, [1.0, 1.0], atol=1e-14)
    # x1 >= 1 and -x1 >= 0 is empty
    out = F.ldp(np.array([[1.0, 0.0], [-1.0, 0.0]]), np.array([1.0, 0.0]))
    assert not out.feasible and out.x is None
    # scale free: the same problem in kN-like units
    out = F.ldp(np.eye(2) * 1e-3, np.array([1e5, 2e5]))
    np.testing.assert_allclose(out.x, [1e8, 2e8], rtol=1e-12)


# ---------------------------------------------------------------------------------------
# force feasibility (Su et al. 2001 Sec. 3.2)
# ---------------------------------------------------------------------------------------


def test_gravity_wrench():
    # F = (0, 0, -m g); centre of mass 1 m along +x: M = c x F = (0, m g, 0)
    np.testing.assert_allclose(F.gravity_wrench(2.0), [0, 0, -2 * G0, 0, 0, 0])
    np.testing.assert_allclose(F.gravity_wrench(2.0, com=[1.0, 0, 0]), [0, 0, -2 * G0, 0, 2 * G0, 0])
    assert F.gravity_wrench([1.0, 2.0]).shape == (2, 6)


def summed_cable_wrench(base, cabin, pose, f):
    """Resultant force and moment about p of the cable forces -f_i u_i at p + R b_i."""
    R = rotation_zyx(*pose[3:])
    rb = cabin @ R.T
    l = pose[:3] + rb - base
    u = l / np.linalg.norm(l, axis=1)[:, None]
    fc = -f[:, None] * u
    return np.r_[fc.sum(axis=0), np.cross(rb, fc).sum(axis=0)]


@pytest.mark.parametrize("t", [0.0, 73.0, 200.0])
def test_eq45_sign_against_direct_force_balance(t):
    base, cabin = fast_geometry()
    pose = fast_pose(t)
    res = F.force_feasibility(cable_jacobian(base, cabin, pose), W_FAST)
    # cables + applied weight must balance: sum of cable wrench = -w
    np.testing.assert_allclose(summed_cable_wrench(base, cabin, pose, res.tensions), -W_FAST,
                               atol=1e-9 * 20000 * G0)
    assert np.all(res.tensions > 0)


def test_fast_home_tensions_analytic():
    # At home the layout has 3-fold and mirror symmetry, so all tensions are equal and
    # the vertical balance gives f = m g / (6 sin(theta)), sin(theta) = 150 / |l|.
    base, cabin = fast_geometry()
    pose = np.array([0, 0, -150.0, 0, 0, 0])
    ll = np.linalg.norm(pose[:3] + cabin - base, axis=1)
    expected = 20000 * G0 * ll / (6 * 150.0)
    res = F.force_feasibility(cable_jacobian(base, cabin, pose), W_FAST)
    np.testing.assert_allclose(res.tensions, expected, rtol=1e-12)
    np.testing.assert_allclose(res.unconstrained, expected, rtol=1e-12)
    assert res.feasible and res.exact and res.status == "feasible" and res.method == "direct"
    assert res.residual <= res.residual_tol
    # Eq. (41) weight: 20 t -> 1.96e5 N (paper, g = 9.8); SI g gives 1.96133e5 N
    assert -F.gravity_wrench(20000.0)[2] == pytest.approx(1.96e5, rel=1e-3)


def test_fast_trajectory_feasible_on_default_range():
    base, cabin = fast_geometry()
    ts = np.linspace(0.0, 200.0, 41)
    poses = np.array([fast_pose(t) for t in ts])
    J = cable_jacobian(base, cabin, poses)
    res = F.force_feasibility(J, W_FAST)
    assert res.tensions.shape == (41, 6) and res.feasible.shape == (41,)
    assert res.feasible.all() and res.exact.all() and (res.method == "direct").all()
    # independent oracle: the unique solution by numpy, and the LP
    f = np.linalg.solve(np.swapaxes(J, 1, 2), W_FAST)
    np.testing.assert_allclose(res.tensions, f, rtol=1e-9)
    assert all(lp_feasible(J[k], W_FAST, np.zeros(6), np.full(6, np.inf)) for k in (0, 20, 40))
    # the weakest cable is cable 0 (base -10 deg), ~22.0 kN at t = 200 s
    assert np.argmin(f[-1]) == 0
    assert f[-1, 0] == pytest.approx(22043.29, rel=1e-5)
    assert list(F.VALUES.values())[2]() == pytest.approx(f[:, 0].min(), rel=1e-9)
    # module's private trajectory = the conventions' T Rzyx T construction
    np.testing.assert_allclose(F._fast_pose(np.array(137.0)), fast_pose(137.0), atol=1e-14)


def test_fast_trajectory_loss_of_feasibility():
    # independent: root of the minimum unique tension (own geometry, numpy solve)
    base, cabin = fast_geometry()

    def fmin(t):
        J = cable_jacobian(base, cabin, fast_pose(t))
        return np.linalg.solve(J.T, W_FAST).min()

    t_star = brentq(fmin, 200.0, 400.0, xtol=1e-10)
    assert t_star == pytest.approx(274.9028, abs=1e-3)
    assert F._fast_loss_time() == pytest.approx(t_star, abs=1e-6)
    before = F.force_feasibility(cable_jacobian(base, cabin, fast_pose(t_star - 5)), W_FAST)
    after = F.force_feasibility(cable_jacobian(base, cabin, fast_pose(t_star + 5)), W_FAST)
    at = F.force_feasibility(cable_jacobian(base, cabin, fast_pose(t_star)), W_FAST)
    assert before.status == "feasible" and after.status == "infeasible" and after.exact
    assert at.status == "marginal" and not at.exact
    # Su's NNLS route: after the loss the non-negative least squares has a non-zero
    # residual (no zero-residual f >= 0 exists), confirmed by the LP
    assert after.residual > 1e3 * after.residual_tol
    assert not lp_feasible(cable_jacobian(base, cabin, fast_pose(t_star + 5)), W_FAST,
                           np.zeros(6), np.full(6, np.inf))


def test_upward_load_is_infeasible_with_known_residual():
    # every u_i points down (platform below the towers), so sum f_i u_iz <= 0 and an
    # upward load cannot be held; the best f >= 0 is f = 0 with residual m g.
    base, cabin = fast_geometry()
    J = cable_jacobian(base, cabin, fast_pose(50.0))
    res = F.force_feasibility(J, -W_FAST)
    assert res.status == "infeasible" and res.exact and not res.feasible
    np.testing.assert_allclose(res.tensions, 0.0, atol=1e-9)
    assert res.residual == pytest.approx(20000 * G0, rel=1e-12)


def test_tension_bounds_on_fast_home():
    base, cabin = fast_geometry()
    J = cable_jacobian(base, cabin, np.array([0, 0, -150.0, 0, 0, 0]))
    f_home = 20000 * G0 * np.linalg.norm(np.array([0, 0, -150.0]) + cabin[0] - base[0]) / (6 * 150.0)
    assert F.force_feasibility(J, W_FAST, bounds=(0.0, 0.99 * f_home)).status == "infeasible"
    assert F.force_feasibility(J, W_FAST, bounds=(1.01 * f_home, 2e5)).status == "infeasible"
    ok = F.force_feasibility(J, W_FAST, bounds=(0.99 * f_home, 1.01 * f_home))
    assert ok.status == "feasible"
    assert ok.margin == pytest.approx(0.01 * f_home, rel=1e-6)


def test_marginal_and_singular_m6():
    rng = np.random.default_rng(4)
    J = rng.normal(size=(6, 6))
    f = np.abs(rng.normal(size=6)) + 0.5
    f[2] = 0.0  # a slack cable: on the force-singularity boundary
    res = F.force_feasibility(J, J.T @ f)
    assert res.status == "marginal" and res.feasible and not res.exact
    f[2] = -1e-3
    assert F.force_feasibility(J, J.T @ f).status == "infeasible"
    f[2] = 1e-3
    assert F.force_feasibility(J, J.T @ f).status == "feasible"
    # two identical rows: kinematically singular J, verdict from the residual only
    Js = J.copy()
    Js[5] = Js[4]
    f = np.abs(rng.normal(size=6)) + 0.5
    res = F.force_feasibility(Js, Js.T @ f)
    assert res.status == "singular" and res.feasible and not res.exact
    res = F.force_feasibility(Js, Js.T @ f + 1e-3 * np.linalg.svd(Js)[0][:, -1])
    assert res.status == "singular" and not res.feasible


def test_degenerate_inputs():
    rng = np.random.default_rng(12)
    J6, J8 = rng.normal(size=(6, 6)), rng.normal(size=(8, 6))
    # w = 0: zero tensions hold it; for m = 6 every cable is exactly slack -> marginal
    r = F.force_feasibility(J6, np.zeros(6))
    assert r.status == "marginal" and r.feasible and np.all(r.tensions == 0)
    r = F.force_feasibility(J8, np.zeros(6))
    assert r.status == "feasible" and np.all(r.tensions == 0) and r.residual == 0
    for call in (lambda: F.force_feasibility(J6 * np.nan, np.zeros(6)),
                 lambda: F.force_feasibility(J6, np.zeros(6), bounds=(1.0, 0.0)),
                 lambda: F.force_feasibility(J6, np.zeros(6), bounds=(np.nan, 1.0)),
                 lambda: F.nnls(np.eye(2), [np.inf, 0.0]),
                 lambda: F.bvls(np.eye(2), [1.0, 0.0], 1.0, 0.0),
                 lambda: F.tension_distribution(J8, np.zeros(6), 0.0, np.inf, method="qp"),
                 lambda: F.capacity_margin(J8, 0.0, np.inf, np.zeros(6), np.zeros(6))):
        with pytest.raises(ValueError):
            call()


@SETTINGS
@given(seed=seeds, m=st.sampled_from([6, 7, 8]), bounded=st.booleans())
def test_feasibility_matches_lp_oracle(seed, m, bounded):
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(m, 6))
    scale = 10.0 ** rng.uniform(-2, 4)
    # wrenches generated by tensions around the bounds: roughly half are feasible
    w = J.T @ (scale * rng.uniform(-0.15, 1.1, m))
    lo = np.zeros(m) if not bounded else np.full(m, 0.1 * scale)
    hi = np.full(m, np.inf) if not bounded else np.full(m, 1.0 * scale)
    res = F.force_feasibility(J, w, bounds=None if not bounded else (lo, hi))
    margin = lp_margin(J, w, lo, hi)
    if abs(margin) <= 1e-6 * scale or res.status in ("marginal", "singular"):
        return  # borderline: not an exact verdict, nothing to compare
    assert res.feasible == (margin > 0)
    assert res.exact
    if m == 6:
        # the constrained least-squares route (Su's NNLS) agrees with the direct verdict
        assert (res.residual <= res.residual_tol) == res.feasible
    assert np.all(res.tensions >= lo - 1e-12) and np.all(res.tensions <= hi)


def test_feasibility_scale_invariant():
    base, cabin = cube8_geometry()
    J = cable_jacobian(base, cabin, np.array([0.1, -0.2, 0.3, 0.1, 0.05, -0.1]))
    rng = np.random.default_rng(9)
    w = rng.normal(size=6)
    ref = F.force_feasibility(J, w)
    for s in (1e-6, 1e6):
        r = F.force_feasibility(J, s * w)
        assert r.status == ref.status
        np.testing.assert_allclose(r.tensions, s * ref.tensions, rtol=1e-8, atol=1e-12 * s)


# ---------------------------------------------------------------------------------------
# tension distribution (8-cable cube robot)
# ---------------------------------------------------------------------------------------

LO8, HI8 = 10.0, 1000.0


def cube8_problem(seed):
    rng = np.random.default_rng(seed)
    base, plat = cube8_geometry()
    pose = np.r_[rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.2, 0.2, 3)]
    J = cable_jacobian(base, plat, pose)
    w = np.r_[rng.normal(size=3) * 300.0, rng.normal(size=3) * 30.0]
    return J, w


def test_cube8_is_fully_constrained():
    # 0 in the interior of the cone of the cable wrenches: J^T f = 0 with all f >= 1 solvable
    base, plat = cube8_geometry()
    J = cable_jacobian(base, plat, np.zeros(6))
    assert np.linalg.matrix_rank(J) == 6
    assert lp_feasible(J, np.zeros(6), np.ones(8), np.full(8, 1e3))


def kkt_min_deviation(J, w, fm):
    """min |f - fm| s.t. J^T f = w via the KKT system [[I, J], [J^T, 0]] (equality only)."""
    m = J.shape[0]
    K = np.block([[np.eye(m), J], [J.T, np.zeros((6, 6))]])
    sol = np.linalg.solve(K, np.r_[fm, w])
    return sol[:m]


def basic_solutions(J, w, lo, hi):
    """All basic solutions of {J^T f = w, lo <= f <= hi}: 6 basic cables, the others at a
    bound (fundamental theorem of LP, cf. Su et al. Sec. 3.2)."""
    m = J.shape[0]
    AT = J.T
    out = []
    for B in itertools.combinations(range(m), 6):
        N = [i for i in range(m) if i not in B]
        if abs(np.linalg.det(AT[:, B])) < 1e-12:
            continue
        for bnd in itertools.product(*[(lo[i], hi[i]) for i in N]):
            f = np.zeros(m)
            f[N] = bnd
            f[list(B)] = np.linalg.solve(AT[:, B], w - AT[:, N] @ np.array(bnd))
            if np.all(f >= lo - 1e-7) and np.all(f <= hi + 1e-7):
                out.append(f)
    return out


def min_norm_polygon(G, h):
    """Oracle for the r = 2 LDP: min |x| on {G x >= h} in the plane, from the candidates
    0, projections of 0 on each line and pairwise line intersections."""
    cands = [np.zeros(2)]
    for g, hh in zip(G, h):
        if np.linalg.norm(g) > 1e-12:
            cands.append(g * hh / (g @ g))
    for (g1, h1), (g2, h2) in itertools.combinations(zip(G, h), 2):
        M = np.array([g1, g2])
        if abs(np.linalg.det(M)) > 1e-12:
            cands.append(np.linalg.solve(M, [h1, h2]))
    feas = [c for c in cands if np.all(G @ c >= h - 1e-9 * (1 + np.abs(h).max()))]
    return min(feas, key=np.linalg.norm) if feas else None


def check_improved_spec(J, w, lo, hi, imp):
    """Pott (2014): the first cable fixed is the one the closed form violates most, at the
    violated bound; with a single fix the others are the closed form of the reduced robot."""
    if not (imp.success and imp.dropped >= 1):
        return False, False
    fm = 0.5 * (lo + hi)
    f_cf = kkt_min_deviation(J, w, fm)
    viol = np.maximum(lo - f_cf, f_cf - hi)
    i = int(np.argmax(viol))
    bound = lo[i] if lo[i] - f_cf[i] >= f_cf[i] - hi[i] else hi[i]
    assert imp.tensions[i] == bound
    if imp.dropped == 1:
        keep = [k for k in range(len(lo)) if k != i]
        f_red = kkt_min_deviation(J[keep], w - J[i] * bound, fm[keep])
        np.testing.assert_allclose(imp.tensions[keep], f_red, rtol=1e-9)
    return int(np.sum(viol > 0)) > 1, bound == hi[i]


def test_improved_closed_form_follows_pott_2014():
    lo, hi = np.full(8, LO8), np.full(8, HI8)
    n_checked = n_multi = n_upper = 0
    for seed in range(120):
        J, w = cube8_problem(seed)
        for scale in (1.0, 1.5, 2.0):
            imp = F.tension_distribution(J, scale * w, LO8, HI8, method="improved")
            if imp.success and imp.dropped >= 1:
                multi, upper = check_improved_spec(J, scale * w, lo, hi, imp)
                n_checked, n_multi, n_upper = n_checked + 1, n_multi + multi, n_upper + upper
    # enough cases where the choice of cable matters, and where it is fixed at f_max
    assert n_checked >= 10 and n_multi >= 3 and n_upper >= 3


def test_closed_form_equals_kkt_oracle():
    J, _ = cube8_problem(0)
    fm = np.full(8, 0.5 * (LO8 + HI8))
    w = np.array([20.0, -10.0, 50.0, 2.0, -1.0, 0.5])
    res = F.tension_distribution(J, w, LO8, HI8, method="closed-form")
    assert res.success and res.label == "exact" and res.status == "optimal" and res.dropped == 0
    np.testing.assert_allclose(res.tensions, kkt_min_deviation(J, w, fm), rtol=1e-10)


@settings(max_examples=40, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=seeds)
def test_tension_methods_consistent_with_oracles(seed):
    J, w = cube8_problem(seed)
    lo, hi = np.full(8, LO8), np.full(8, HI8)
    fm = 0.5 * (lo + hi)
    feasible = lp_feasible(J, w, lo, hi)
    margin = lp_margin(J, w, lo, hi)
    cf = F.tension_distribution(J, w, LO8, HI8, method="closed-form")
    imp = F.tension_distribution(J, w, LO8, HI8, method="improved")
    qp = F.tension_distribution(J, w, LO8, HI8, method="qp")
    auto = F.tension_distribution(J, w, LO8, HI8)
    # anything reported as a solution satisfies equilibrium and the bounds
    for r in (cf, imp, qp, auto):
        if r.success:
            assert np.all(r.tensions >= lo) and np.all(r.tensions <= hi)
            np.testing.assert_allclose(J.T @ r.tensions, w, atol=1e-8 * (np.abs(w).max() + HI8))
            assert feasible or abs(margin) < 1e-6
    # the improved method starts from the closed form
    if cf.success:
        assert imp.success and imp.dropped == 0
        np.testing.assert_allclose(imp.tensions, cf.tensions, rtol=1e-12)
        np.testing.assert_allclose(cf.tensions, kkt_min_deviation(J, w, fm), rtol=1e-9)
    assert imp.label == ("exact" if imp.success and imp.dropped == 0 else "heuristic")
    check_improved_spec(J, w, lo, hi, imp)
    if abs(margin) > 1e-6 * HI8:
        # the exact methods decide feasibility like the LP oracle
        assert qp.success == feasible and qp.label == "exact"
        assert auto.success == feasible
        if not feasible:
            assert not imp.success and not cf.success
            assert qp.status == "infeasible" and auto.status == "infeasible"
    if qp.success:
        # qp is the exact min |f - fm| with bounds: no feasible answer is closer to fm
        for r in (cf, imp):
            if r.success:
                assert np.linalg.norm(qp.tensions - fm) <= np.linalg.norm(r.tensions - fm) + 1e-9 * HI8
        # independent 2-D oracle of the LDP in null-space coordinates
        U, s, Vt = np.linalg.svd(J.T)
        N = Vt[6:].T
        f0 = kkt_min_deviation(J, w, fm)
        lam = min_norm_polygon(np.vstack([N, -N]), np.r_[lo - f0, f0 - hi])
        assert lam is not None
        np.testing.assert_allclose(qp.tensions, np.clip(f0 + N @ lam, lo, hi), atol=1e-7 * HI8)


@settings(max_examples=15, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=seeds)
def test_lp_sum_and_max_against_basic_solutions(seed):
    J, w = cube8_problem(seed)
    lo, hi = np.full(8, LO8), np.full(8, HI8)
    sols = basic_solutions(J, w, lo, hi)
    rs = F.tension_distribution(J, w, LO8, HI8, method="lp-sum")
    rm = F.tension_distribution(J, w, LO8, HI8, method="lp-max")
    if not sols:
        assert not rs.success and rs.status == "infeasible" and rs.label == "exact"
        assert not rm.success
        return
    assert rs.success and rs.label == "exact"
    # an LP optimum is attained at a basic solution (vertex)
    assert rs.tensions.sum() == pytest.approx(min(f.sum() for f in sols), rel=1e-7)
    # min max f: bisection on the upper bound with basic-solution feasibility
    a, b = LO8, min(f.max() for f in sols)
    for _ in range(30):
        c = 0.5 * (a + b)
        if basic_solutions(J, w, lo, np.full(8, c)):
            b = c
        else:
            a = c
    assert rm.success and rm.tensions.max() == pytest.approx(b, rel=1e-6)


def test_improved_closed_form_is_a_heuristic():
    """Count, on the cube robot, the feasible problems that each method solves: the
    improved closed form solves at least the closed form's cases, the exact QP all the
    LP-feasible ones."""
    n_cf = n_imp = n_qp = n_lp = 0
    for seed in range(60):
        J, w = cube8_problem(seed)
        w = w * 2.0
        n_lp += lp_feasible(J, w, np.full(8, LO8), np.full(8, HI8))
        n_cf += F.tension_distribution(J, w, LO8, HI8, method="closed-form").success
        n_imp += F.tension_distribution(J, w, LO8, HI8, method="improved").success
        n_qp += F.tension_distribution(J, w, LO8, HI8, method="qp").success
    assert n_cf <= n_imp <= n_qp == n_lp
    assert n_cf < n_lp  # the plain closed form misses feasible cases on this robot


def test_improved_closed_form_can_miss_a_feasible_distribution():
    # found by search on the cube robot: the LP proves a distribution with 13 N of
    # clearance from the bounds exists, the improved closed form fixes the wrong cable
    J, w = cube8_problem(589)
    w = 1.5 * w
    lo, hi = np.full(8, LO8), np.full(8, HI8)
    assert lp_margin(J, w, lo, hi) > 10.0
    imp = F.tension_distribution(J, w, LO8, HI8, method="improved")
    assert not imp.success and imp.status == "not-found" and imp.label == "heuristic"
    auto = F.tension_distribution(J, w, LO8, HI8)
    assert auto.success and auto.method == "qp" and auto.label == "exact"
    for fb in ("lp-sum", "lp-max"):
        r = F.tension_distribution(J, w, LO8, HI8, fallback=fb)
        assert r.success and r.method == fb and r.label == "exact"
    r = F.tension_distribution(J, w, LO8, HI8, fallback=None)
    assert not r.success and r.label == "heuristic"


def test_tension_distribution_batched():
    Js, ws = zip(*(cube8_problem(s) for s in range(5)))
    J, w = np.array(Js), np.array(ws)
    res = F.tension_distribution(J, w, LO8, HI8)
    assert res.tensions.shape == (5, 8) and res.success.shape == (5,)
    for k in range(5):
        one = F.tension_distribution(J[k], w[k], LO8, HI8)
        np.testing.assert_array_equal(res.tensions[k], one.tensions)
        assert res.label[k] == one.label


# ---------------------------------------------------------------------------------------
# capacity margin / available wrench set
# ---------------------------------------------------------------------------------------


def zonotope_hull(J, lo, hi):
    """Convex hull of the 2^m vertices J^T f, f_i in {lo_i, hi_i} (qhull)."""
    m = J.shape[0]
    V = np.array([J.T @ np.where(np.array(s) > 0, hi, lo) for s in itertools.product((0, 1), repeat=m)])
    return ConvexHull(V)


def hull_margin(J, lo, hi, wlo, whi, hull=None):
    """Oracle: facets of the zonotope from the convex hull of its 2^m vertices."""
    hull = zonotope_hull(J, lo, hi) if hull is None else hull
    nrm, off = hull.equations[:, :6], hull.equations[:, 6]  # n.x + off <= 0 inside
    mid, rho = 0.5 * (wlo + whi), 0.5 * (whi - wlo)
    return np.min(-off - nrm @ mid - np.abs(nrm) @ rho)


def test_capacity_margin_box_known_solution():
    # J^T = I (one cable per wrench axis, fictitious): the available set is the box
    # [f_min, f_max]^6, so the clearance of [wlo, whi] is min_k min(f_max - whi_k, wlo_k - f_min)
    lo, hi = np.array([1.0, 2, 3, 4, 5, 6]), np.array([10.0, 12, 9, 20, 8, 30])
    wlo = np.array([2.0, 4, 4, 5, 6, 7])
    whi = np.array([3.0, 5, 6, 7, 7, 10])
    s = F.capacity_margin(np.eye(6), lo, hi, wlo, whi)
    assert s == pytest.approx(np.min(np.minimum(hi - whi, wlo - lo)), rel=1e-12)
    s = F.capacity_margin(np.eye(6), lo, hi, wlo - 2, whi)
    assert s == pytest.approx(-1.0, rel=1e-12)  # wlo_0 - 2 = 0 < f_min = 1


@pytest.mark.parametrize("m", [6, 7, 8])
def test_capacity_margin_matches_convex_hull(m):
    rng = np.random.default_rng(100 + m)
    for _ in range(4):
        J = rng.normal(size=(m, 6))
        lo = rng.uniform(0, 1, m)
        hi = lo + rng.uniform(1, 3, m)
        c = J.T @ (0.5 * (lo + hi))
        hull = zonotope_hull(J, lo, hi)
        for size in (0.05, 0.3, 2.0):
            off = rng.normal(size=6) * size
            wlo = c + off - size * rng.uniform(0, 1, 6)
            whi = c + off + size * rng.uniform(0, 1, 6)
            s = F.capacity_margin(J, lo, hi, wlo, whi)
            assert s == pytest.approx(hull_margin(J, lo, hi, wlo, whi, hull), rel=1e-8, abs=1e-9)
        # a metric: moments divided by a characteristic length (hull of mapped vertices)
        W = np.array([1.0, 1.0, 1.0, 0.5, 0.5, 0.5])
        s = F.capacity_margin(J, lo, hi, wlo, whi, weights=W)
        assert s == pytest.approx(hull_margin(J * W, lo, hi, wlo * W, whi * W), rel=1e-8, abs=1e-9)


def test_capacity_margin_is_a_distance():
    # for a point inside, moving it by s along the binding facet normal reaches the
    # boundary: slightly less stays feasible, slightly more is infeasible (LP oracle)
    rng = np.random.default_rng(21)
    base, plat = cube8_geometry()
    J = cable_jacobian(base, plat, np.array([0.2, 0.1, -0.1, 0.05, 0.0, 0.1]))
    lo, hi = np.full(8, LO8), np.full(8, HI8)
    for _ in range(5):
        w = rng.normal(size=6) * np.r_[100, 100, 100, 10, 10, 10]
        s, d = F.capacity_margin(J, lo, hi, w, w, return_details=True)
        k = np.argmin(d["slack"])
        e = d["normals"][k]
        e = e if e @ (w - d["center"]) >= 0 else -e
        if s > 0:
            assert lp_feasible(J, w + 0.999 * s * e, lo, hi)
            assert not lp_feasible(J, w + 1.001 * s * e, lo, hi)
        assert (s > 0) == lp_feasible(J, w, lo, hi)


@SETTINGS
@given(seed=seeds, m=st.sampled_from([6, 7, 8, 9]))
def test_capacity_margin_sign_is_membership(seed, m):
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(m, 6))
    lo, hi = np.zeros(m), np.ones(m)
    w = J.T @ rng.uniform(-0.3, 1.3, m)
    s = F.capacity_margin(J, lo, hi, w, w)
    if abs(s) < 1e-9:
        return
    assert (s > 0) == lp_feasible(J, w, lo, hi)


def test_capacity_margin_degenerate_and_batched():
    rng = np.random.default_rng(8)
    J = rng.normal(size=(7, 6))
    J[:, 5] = 0.0  # no cable can produce the 6th wrench component: flat available set
    assert F.capacity_margin(J, 0.0, 1.0, np.zeros(6), np.zeros(6)) <= 1e-12
    assert F.capacity_margin(J, 0.0, 1.0, -0.1 * np.ones(6), 0.1 * np.ones(6)) < 0
    base, plat = cube8_geometry()
    poses = np.c_[rng.uniform(-0.3, 0.3, (4, 3)), rng.uniform(-0.1, 0.1, (4, 3))]
    Jb = cable_jacobian(base, plat, poses)
    # rank 4 (two wrench components unreachable): no 5-subset spans a hyperplane, the
    # set is flat and a point displaced by d along a missing axis has margin -d
    J4 = rng.normal(size=(8, 6))
    J4[:, 4:] = 0.0
    c = J4.T @ np.full(8, 0.5)
    w = c + np.array([0, 0, 0, 0, 0.3, 0.0])
    assert F.capacity_margin(J4, 0.0, 1.0, w, w) == pytest.approx(-0.3, rel=1e-12)
    assert F.capacity_margin(J4, 0.0, 1.0, c, c) == pytest.approx(0.0, abs=1e-12)
    sb = F.capacity_margin(Jb, LO8, HI8, -np.ones(6), np.ones(6))
    assert sb.shape == (4,)
    for k in range(4):
        assert sb[k] == pytest.approx(F.capacity_margin(Jb[k], LO8, HI8, -np.ones(6), np.ones(6)), rel=1e-12)
        assert sb[k] == pytest.approx(hull_margin(Jb[k], np.full(8, LO8), np.full(8, HI8), -np.ones(6), np.ones(6)), rel=1e-7)


# ---------------------------------------------------------------------------------------
# reproduction list
# ---------------------------------------------------------------------------------------


def test_reproductions_list_well_formed():
    assert len(F.VALUES) >= 4
    for item, fn in F.VALUES.items():
        r = papers.entry(item)
        assert r["source"] == "Su2001" and r["status"] in papers.STATUSES
        val = fn()
        if r["status"] != "not-reproducible":
            assert val is not None
    # Eq. (41): 20 t at g = 9.8 is 1.96e5 N; with g = 9.80665 the published value is
    # reproduced to the 3 digits printed
    first, second = list(F.VALUES)[:2]
    assert F.VALUES[first]() == pytest.approx(papers.entry(first)["published"], rel=1e-3)
    assert F.VALUES[second]() < 1e-12
