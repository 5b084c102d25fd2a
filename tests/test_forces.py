"""Rust force kernels (NNLS, BVLS, force feasibility, capacity margin, tension distribution)
against independent oracles: scipy.optimize.nnls / lsq_linear (full-rank problems), the
pure-numpy reference (reference.forces), HiGHS LPs, ConvexHull vertex enumeration
and the analytic FAST home tensions (docs/derivations/forces.md)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import linprog, lsq_linear
from scipy.optimize import nnls as scipy_nnls
from scipy.spatial import ConvexHull

import parakin as pk
from parakin import forces as PF
from parakin.errors import ConvergenceError, InputError, NonFiniteError, ShapeError
from reference import forces as REF
from reference.kinematics import cable_jacobian

G0 = 9.80665
seeds = st.integers(0, 2**31 - 1)


def cube8_geometry():
    base, plat = [], []
    for sx, sy, sz in itertools.product((-1, 1), repeat=3):
        base.append([2.0 * sx, 2.0 * sy, 2.0 * sz])
        plat.append([-0.15 * sx, 0.10 * sy, 0.05 * sz] if sz > 0 else [0.15 * sx, -0.10 * sy, 0.05 * sz])
    return np.array(base), np.array(plat)


def cube_robot(m=8, mass=5.0, f_min=10.0, f_max=1000.0):
    base, plat = cube8_geometry()
    return pk.CableRobot(base[:m], plat[:m], mass, com=(0.0, 0.0, 0.02), f_min=f_min, f_max=f_max)


def lp_feasible(J, w, lo, hi):
    """HiGHS: is {f : J^T f = w, lo <= f <= hi} non-empty? (rows scaled)"""
    AT = J.T
    rn = np.linalg.norm(AT, axis=1)
    s = max(np.max(np.abs(w)), np.max(np.abs(np.r_[lo, hi][np.isfinite(np.r_[lo, hi])])), 1.0)
    bnds = [(a / s, None if np.isinf(b) else b / s) for a, b in zip(lo, hi)]
    r = linprog(np.zeros(J.shape[0]), A_eq=AT / rn[:, None], b_eq=w / rn / s, bounds=bnds, method="highs")
    assert r.status in (0, 2), r.message
    return r.status == 0


# ---------------------------------------------------------------------------------------
# NNLS / BVLS
# ---------------------------------------------------------------------------------------


@given(seed=seeds, m=st.sampled_from([3, 6, 8]), n=st.sampled_from([2, 6, 8]))
def test_nnls_matches_scipy_full_rank(seed, m, n):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(m, n))
    b = rng.normal(size=m) * 10.0 ** rng.uniform(-3, 3)
    x, rn = pk.nnls(A, b)
    xs, rs = scipy_nnls(A, b)
    assert abs(rn - rs) <= 1e-9 * max(np.linalg.norm(b), 1e-300)
    np.testing.assert_allclose(A @ x, A @ xs, atol=1e-9 * np.linalg.norm(b))
    if n <= m:  # full column rank: x unique
        np.testing.assert_allclose(x, xs, atol=1e-8 * max(np.abs(xs).max(), 1e-300) + 1e-12)
    assert np.all(x >= 0)


@given(seed=seeds, k=st.sampled_from([1, 2, 3]))
def test_nnls_exact_rank_deficient_matches_reference(seed, k):
    # exactly representable integer matrices of rank k (no rounding-level independence)
    rng = np.random.default_rng(seed)
    A = rng.integers(-3, 4, size=(6, k)) @ rng.integers(-3, 4, size=(k, 8))
    A = A.astype(float)
    b = rng.integers(-5, 6, size=6).astype(float)
    x, rn = pk.nnls(A, b)
    xr, rr = REF.nnls(A, b)
    assert abs(rn - rr) <= 1e-9 * max(np.linalg.norm(b), 1.0)
    np.testing.assert_allclose(A @ x, A @ xr, atol=1e-9 * max(np.linalg.norm(b), 1.0))
    # KKT: dual <= 0, complementary
    w = A.T @ (b - A @ x)
    sc = np.linalg.norm(A, axis=0).max() * max(np.linalg.norm(b), 1.0)
    assert np.all(x >= 0) and np.all(w <= 1e-8 * sc) and np.all(np.abs(w[x > 0]) <= 1e-8 * sc)


def test_nnls_known_and_degenerate():
    x, rn = pk.nnls(np.eye(3), [1.0, -2.0, 3.0])
    np.testing.assert_array_equal(x, [1.0, 0.0, 3.0])
    assert rn == pytest.approx(2.0, rel=1e-15)
    x, rn = pk.nnls(np.zeros((4, 3)), np.ones(4))  # zero matrix
    np.testing.assert_array_equal(x, 0.0)
    assert rn == pytest.approx(2.0)
    x, rn = pk.nnls(np.ones((3, 2)), np.zeros(3))  # b = 0
    np.testing.assert_array_equal(x, 0.0)
    assert rn == 0.0


def test_nnls_batched_broadcast_and_threads_bitwise():
    rng = np.random.default_rng(1)
    A = rng.normal(size=(700, 6, 8))
    b = rng.normal(size=(700, 6))
    x, rn = pk.nnls(A, b)
    assert x.shape == (700, 8) and rn.shape == (700,)
    for i in (0, 333, 699):
        xi, ri = pk.nnls(A[i], b[i])
        np.testing.assert_array_equal(x[i], xi)
        assert rn[i] == ri
    x1, r1 = pk.nnls(A, b, threads=1)
    x2, r2 = pk.nnls(A, b, threads=2)
    np.testing.assert_array_equal(x1, x2)
    np.testing.assert_array_equal(r1, r2)
    # broadcast one A against many b
    xb, _ = pk.nnls(A[0], b[:5].reshape(5, 6))
    np.testing.assert_array_equal(xb[3], pk.nnls(A[0], b[3])[0])
    xq, rq = pk.nnls(A[:6].reshape(2, 3, 6, 8), b[:6].reshape(2, 3, 6))
    assert xq.shape == (2, 3, 8) and rq.shape == (2, 3)


def test_nnls_bad_input_and_cap():
    with pytest.raises(ShapeError):
        pk.nnls(np.ones((3, 2)), np.ones(4))
    with pytest.raises(NonFiniteError):
        pk.nnls(np.array([[np.nan, 1.0]]), [1.0])
    with pytest.raises(InputError):
        pk.nnls(np.array([["a"]]), [1.0])
    rng = np.random.default_rng(3)
    A = rng.normal(size=(20, 20))
    b = rng.normal(size=20)
    _, ref_r = scipy_nnls(A, b)
    with pytest.raises(ConvergenceError):  # RuntimeError, as scipy
        pk.nnls(A, b, maxiter=1)
    assert pk.nnls(A, b)[1] == pytest.approx(ref_r, rel=1e-9)


@given(seed=seeds, m=st.sampled_from([6, 8]), n=st.sampled_from([3, 6]))
def test_bvls_matches_lsq_linear_and_reference(seed, m, n):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(m, n))
    b = rng.normal(size=m) * 3
    lo = rng.uniform(-1, 0, n)
    hi = lo + rng.uniform(0.1, 2, n)
    x, rn = pk.bvls(A, b, lo, hi)
    xr, rr = REF.bvls(A, b, lo, hi)
    s = lsq_linear(A, b, bounds=(lo, hi), method="bvls", tol=1e-14)
    assert abs(rn - rr) <= 1e-9 * max(rr, 1.0)
    assert rn <= np.linalg.norm(A @ s.x - b) + 1e-9 * max(rr, 1.0)
    np.testing.assert_allclose(x, xr, atol=1e-8)  # full column rank: unique
    assert np.all(x >= lo) and np.all(x <= hi)


def test_bvls_infinite_bounds_is_nnls_and_errors():
    rng = np.random.default_rng(5)
    A = rng.normal(size=(6, 8))
    b = rng.normal(size=6)
    x, rn = pk.bvls(A, b, 0.0, np.inf)
    assert rn == pytest.approx(scipy_nnls(A, b)[1], rel=1e-9, abs=1e-12)
    with pytest.raises(InputError):
        pk.bvls(A, b, 1.0, 0.0)
    with pytest.raises(InputError):
        pk.bvls(A, b, np.nan, 1.0)


# ---------------------------------------------------------------------------------------
# force feasibility: FAST (Su et al. 2001, Sec. 3.2, Eq. 45)
# ---------------------------------------------------------------------------------------


def test_fast_home_tensions_analytic():
    cr = pk.CableRobot.fast_2001()
    r = cr.force_feasibility([0, 0, -150.0, 0, 0, 0])
    # symmetric home: f = m g |l| / (6 * 150 m), |l|² = 250² + 3² − 2·250·3 cos 40° + 150²
    L = np.sqrt(250**2 + 9 - 1500 * np.cos(np.deg2rad(40)) + 150**2)
    expect = 20000 * G0 * L / 900.0
    np.testing.assert_allclose(r.unconstrained, expect, rtol=1e-12)
    np.testing.assert_allclose(r.tensions, expect, rtol=1e-9)
    assert expect == pytest.approx(63108.1, abs=0.05)
    assert r.feasible and r.exact and r.verdict == "feasible" and r.method == "direct"
    assert r.status == pk.Status.OK and r.margin == pytest.approx(expect, rel=1e-12)


def test_fast_trajectory_matches_reference_and_stays_feasible():
    cr = pk.CableRobot.fast_2001()
    t = np.linspace(0, 200, 201)
    P = pk.fast_2001_trajectory(t)
    r = cr.force_feasibility(P)
    J = cable_jacobian(cr.base, cr.platform, P)
    ref = REF.force_feasibility(J, REF.gravity_wrench(cr.mass))
    assert np.all(r.feasible) and np.all(r.exact)
    np.testing.assert_array_equal(r.verdict, ref.status)
    np.testing.assert_allclose(r.unconstrained, ref.unconstrained, rtol=1e-10)
    np.testing.assert_allclose(r.cond, ref.cond, rtol=1e-9)
    # forces.md §5: weakest cable 0, 22.0 kN at t = 200 s
    assert r.unconstrained[-1, 0] == pytest.approx(22.0e3, abs=60)
    assert r.unconstrained[-1].argmin() == 0


def test_fast_loss_of_feasibility_time():
    cr = pk.CableRobot.fast_2001()
    along = cr.feasibility_along(pk.fast_2001_trajectory, times=np.linspace(0, 400, 401))
    assert along.first_infeasible == 275
    assert along.cable == 0
    ref_t = REF._fast_loss_time()  # brentq on the reference J^{-T} w
    assert along.loss_time == pytest.approx(ref_t, abs=1e-6)
    assert along.loss_time == pytest.approx(274.90, abs=0.01)
    # default range [0, 200 s]: never lost
    a2 = cr.feasibility_along(pk.fast_2001_trajectory)
    assert a2.first_infeasible is None and a2.loss_time is None and np.all(a2.feasible)
    # plain pose array: the first infeasible sample index
    a3 = cr.feasibility_along(pk.fast_2001_trajectory(np.arange(270.0, 280.0)))
    assert a3.first_infeasible == 5 and a3.loss_time == 5.0


def test_fast_upward_load_infeasible_and_bounds():
    cr = pk.CableRobot.fast_2001()
    home = [0, 0, -150.0, 0, 0, 0]
    r = cr.force_feasibility(home, wrench=[0, 0, +1e5, 0, 0, 0])
    assert not r.feasible and r.exact and r.status == pk.Status.INFEASIBLE
    # bounds below the 63.1 kN needed: infeasible; above: feasible (BVLS route)
    assert not cr.force_feasibility(home, bounds=(0.0, 6.0e4)).feasible
    rb = cr.force_feasibility(home, bounds=(0.0, 7.0e4))
    assert rb.feasible and rb.residual <= rb.residual_tol


@given(seed=seeds, m=st.sampled_from([6, 7, 8]), bounded=st.booleans())
def test_feasibility_matches_reference_and_lp(seed, m, bounded):
    rng = np.random.default_rng(seed)
    cr = cube_robot(m=m, f_min=0.0 if not bounded else 10.0, f_max=np.inf if not bounded else 1000.0)
    pose = np.r_[rng.uniform(-0.4, 0.4, 3), rng.uniform(-0.2, 0.2, 3)]
    w = np.r_[rng.normal(size=3) * 300.0, rng.normal(size=3) * 30.0]
    r = cr.force_feasibility(pose, wrench=w)
    J = cable_jacobian(cr.base, cr.platform, pose)
    ref = REF.force_feasibility(J, w, bounds=(cr.f_min, cr.f_max))
    assert r.verdict == ref.status and r.exact == ref.exact and r.method == ref.method
    assert r.residual == pytest.approx(ref.residual, rel=1e-6, abs=1e-9 * np.linalg.norm(w))
    if r.exact:
        assert r.feasible == lp_feasible(J, w, cr.f_min, cr.f_max)
    assert np.all(r.tensions >= cr.f_min - 1e-9) and np.all(r.tensions <= cr.f_max)


def test_feasibility_scale_invariant_and_default_wrench():
    cr = cube_robot()
    pose = np.array([0.1, -0.2, 0.3, 0.1, 0.05, -0.1])
    rng = np.random.default_rng(9)
    w = rng.normal(size=6)
    r0 = cr.force_feasibility(pose, wrench=w, bounds=(0.0, np.inf))
    for s in (1e-6, 1e6):
        r = cr.force_feasibility(pose, wrench=s * w, bounds=(0.0, np.inf))
        assert r.verdict == r0.verdict and r.feasible == r0.feasible
        np.testing.assert_allclose(r.tensions, s * r0.tensions, rtol=1e-7, atol=1e-10 * s)
    # default wrench = weight at the COM: F = (0, 0, -m g), M = (R c) x F
    rd = cr.force_feasibility(pose)
    wg = PF.gravity_wrench(cr, pose)
    re = cr.force_feasibility(pose, wrench=wg)
    np.testing.assert_array_equal(rd.tensions, re.tensions)
    assert wg[2] == pytest.approx(-5.0 * G0) and abs(wg[3]) + abs(wg[4]) > 0


def test_feasibility_batch_status_and_threads():
    cr = cube_robot()
    rng = np.random.default_rng(2)
    P = np.c_[rng.uniform(-0.4, 0.4, (600, 3)), rng.uniform(-0.2, 0.2, (600, 3))]
    P[7, 2] = np.nan
    a = cr.force_feasibility(P, threads=1)
    b = cr.force_feasibility(P, threads=2)
    np.testing.assert_array_equal(a.tensions, b.tensions)
    np.testing.assert_array_equal(a.status, b.status)
    assert a.status[7] == pk.Status.INVALID_INPUT and np.all(np.isnan(a.tensions[7]))
    ok = np.delete(np.arange(600), 7)
    assert set(np.unique(a.status[ok])) <= {pk.Status.OK, pk.Status.INFEASIBLE}
    assert np.all((a.status[ok] == pk.Status.OK) == a.feasible[ok])
    with pytest.raises(ShapeError):
        cr.force_feasibility(P, wrench=np.zeros((3, 6)))
    with pytest.raises(NonFiniteError):
        cr.force_feasibility([0, 0, np.inf, 0, 0, 0])
    with pytest.raises(InputError):
        cr.force_feasibility(P[0], bounds=(5.0, 1.0))


# ---------------------------------------------------------------------------------------
# tension distribution (m > 6)
# ---------------------------------------------------------------------------------------


def test_tension_distribution_labels_and_oracles():
    cr = cube_robot()
    rng = np.random.default_rng(4)
    n_found = 0
    for _ in range(40):
        pose = np.r_[rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.2, 0.2, 3)]
        w = np.r_[rng.normal(size=3) * 300.0, rng.normal(size=3) * 30.0]
        J = cable_jacobian(cr.base, cr.platform, pose)
        feas = lp_feasible(J, w, cr.f_min, cr.f_max)
        ex = cr.tension_distribution(pose, wrench=w, method="exact")
        assert ex.label == "exact" and ex.success == feas
        au = cr.tension_distribution(pose, wrench=w)
        assert au.success == feas  # exact fallback
        cf = cr.tension_distribution(pose, wrench=w, method="closed-form")
        if cf.success:
            # within bounds: the closed form is the exact bounded optimum, equal to the QP
            assert cf.label == "exact"
            np.testing.assert_allclose(cf.tensions, ex.tensions, rtol=1e-7, atol=1e-6)
        for r in (ex, au, cf):
            if r.success:
                n_found += 1
                np.testing.assert_allclose(J.T @ r.tensions, w, atol=1e-7 * (np.linalg.norm(w) + 1e3))
                assert np.all(r.tensions >= cr.f_min - 1e-9) and np.all(r.tensions <= cr.f_max + 1e-9)
        im = cr.tension_distribution(pose, wrench=w, method="improved")
        if im.success and im.dropped > 0:
            assert im.label == "heuristic"
    assert n_found > 10


def test_tension_distribution_batch_and_errors():
    cr = cube_robot()
    P = np.zeros((3, 6))
    P[1, 0] = 0.2
    r = cr.tension_distribution(P)
    assert r.tensions.shape == (3, 8) and r.success.shape == (3,)
    assert np.all(r.success)
    np.testing.assert_allclose(r.tensions[0], cr.tension_distribution(P[0]).tensions)
    with pytest.raises(InputError):
        pk.CableRobot.fast_2001().tension_distribution([0, 0, -150.0, 0, 0, 0])  # f_max = inf
    with pytest.raises(InputError):
        cr.tension_distribution(P[0], method="simplex")


# ---------------------------------------------------------------------------------------
# capacity margin (hyperplane shifting) vs reference and vertex enumeration
# ---------------------------------------------------------------------------------------


def hull_margin(J, lo, hi, wlo, whi):
    """Vertex enumeration: ConvexHull of the 2^m zonotope vertices; margin of the box =
    min over facets of (offset − max over box vertices of n·v)."""
    m = J.shape[0]
    V = np.array([J.T @ np.where(s, hi, lo) for s in itertools.product([0, 1], repeat=m)])
    hull = ConvexHull(V)
    eq = hull.equations  # n·x + d <= 0 inside, |n| = 1
    box = np.array(list(itertools.product(*zip(wlo, whi))))
    return float(np.min(-eq[:, 6][:, None] - eq[:, :6] @ box.T))


@pytest.mark.parametrize("m", [6, 7, 8])
def test_capacity_margin_vs_vertex_enumeration(m):
    rng = np.random.default_rng(m)
    cr = cube_robot(m=m, f_min=0.0, f_max=100.0)
    for k in range(3):
        pose = np.r_[rng.uniform(-0.3, 0.3, 3), rng.uniform(-0.1, 0.1, 3)]
        J = cable_jacobian(cr.base, cr.platform, pose)
        c = J.T @ np.full(m, 50.0)
        wlo = c - rng.uniform(0, 3, 6)
        whi = c + rng.uniform(0, 3, 6)
        s = cr.capacity_margin(pose, wlo, whi)
        ref = REF.capacity_margin(J, cr.f_min, cr.f_max, wlo, whi)
        assert s == pytest.approx(ref, rel=1e-9, abs=1e-9)
        if s > 0:  # exact distance for a box inside: equals the hull facet clearance
            assert s == pytest.approx(hull_margin(J, cr.f_min, cr.f_max, wlo, whi), rel=1e-6, abs=1e-6)


def test_capacity_margin_batch_weights_threads():
    cr = cube_robot(f_min=10.0, f_max=1000.0)
    rng = np.random.default_rng(11)
    P = np.c_[rng.uniform(-0.4, 0.4, (300, 3)), rng.uniform(-0.2, 0.2, (300, 3))]
    wlo = np.array([-20.0, -20, -80, -2, -2, -2])
    whi = -wlo
    W = np.array([1, 1, 1, 2.0, 2.0, 2.0])
    s1 = cr.capacity_margin(P, wlo, whi, weights=W, threads=1)
    s2 = cr.capacity_margin(P, wlo, whi, weights=W, threads=2)
    np.testing.assert_array_equal(s1, s2)
    J = cable_jacobian(cr.base, cr.platform, P)
    ref = REF.capacity_margin(J, cr.f_min, cr.f_max, wlo, whi, weights=W)
    np.testing.assert_allclose(s1, ref, rtol=1e-9, atol=1e-7)
    ws = cr.wrench_feasible_workspace(P, wlo, whi)
    np.testing.assert_array_equal(ws.inside, cr.capacity_margin(P, wlo, whi) >= 0)
    assert 0.0 < ws.fraction <= 1.0
    with pytest.raises(InputError):
        pk.CableRobot.fast_2001().capacity_margin([0, 0, -150.0, 0, 0, 0], np.zeros(6), np.zeros(6))
    with pytest.raises(InputError):
        cr.capacity_margin(P[0], whi, wlo)


def test_capacity_margin_sign_matches_lp_for_point_boxes():
    cr = cube_robot(f_min=10.0, f_max=1000.0)
    rng = np.random.default_rng(12)
    for _ in range(20):
        pose = np.r_[rng.uniform(-0.4, 0.4, 3), rng.uniform(-0.2, 0.2, 3)]
        w = np.r_[rng.normal(size=3) * 300.0, rng.normal(size=3) * 30.0]
        s = cr.capacity_margin(pose, w, w)
        J = cable_jacobian(cr.base, cr.platform, pose)
        if abs(s) > 1e-6:
            assert (s > 0) == lp_feasible(J, w, cr.f_min, cr.f_max)
