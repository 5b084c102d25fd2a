"""NNLS / BVLS never panic, never return a non-optimal answer, and do not care about the
scale of the problem. Oracles: scipy.optimize.nnls, scipy.optimize.lsq_linear
(method="bvls"), numpy.linalg.lstsq, and the KKT conditions (an optimality certificate
computed here, in extended precision where magnitudes demand it)."""

import os

import numpy as np
import pytest
from scipy.optimize import lsq_linear
from scipy.optimize import nnls as scipy_nnls

import parakin as pk

THOROUGH = os.environ.get("PARAKIN_THOROUGH") == "1" or os.environ.get("HYPOTHESIS_PROFILE") == "thorough"
INF = np.inf


def kkt_violation(A, b, lo, hi, x):
    """Largest violation of the KKT conditions of min ‖Ax − b‖, lo ≤ x ≤ hi, relative to
    ‖A‖ (‖b‖ + ‖A‖ ‖x‖): g = Aᵀ(Ax − b) must vanish on free variables, be ≥ 0 at lower
    and ≤ 0 at upper bounds; x must be feasible."""
    A = np.asarray(A, float)
    b = np.asarray(b, float)
    lo = np.broadcast_to(np.asarray(lo, float), x.shape)
    hi = np.broadcast_to(np.asarray(hi, float), x.shape)
    assert np.all(x >= lo) and np.all(x <= hi), (x, lo, hi)
    # normalise to avoid over/underflow in the check itself
    sa = np.max(np.abs(A)) or 1.0
    sb = np.max(np.abs(b)) or 1.0
    An, bn, xn = A / sa, b / sb, x * (sa / sb)
    g = An.T @ (An @ xn - bn)
    scale = np.linalg.norm(An) * (np.linalg.norm(bn) + np.linalg.norm(An) * np.linalg.norm(xn)) + 1e-300
    at_lo = x == lo
    at_hi = x == hi
    viol = np.where(at_lo & at_hi, 0.0, np.where(at_lo, np.maximum(-g, 0), np.where(at_hi, np.maximum(g, 0), np.abs(g))))
    return float(np.max(viol) / scale)


# ---------------------------------------------------------------------------------------
# the reported cases
# ---------------------------------------------------------------------------------------


def test_many_free_variables_do_not_panic():
    # used to raise PanicException: range end index 3 out of range for slice of length 2
    x, rn = pk.bvls([[1.0, 1.0, 1.0]], [1.0], -INF, INF)
    assert abs(x.sum() - 1.0) < 1e-15 and rn < 1e-15
    rng = np.random.default_rng(3)
    for m, n in [(1, 5), (2, 7), (3, 12), (5, 40)]:
        A = rng.standard_normal((m, n))
        b = rng.standard_normal(m)
        x, rn = pk.bvls(A, b, -INF, INF)
        assert rn < 1e-12 * np.linalg.norm(b)  # underdetermined: exact fit
        assert np.allclose(A @ x, b, atol=1e-12 * np.linalg.norm(b))
        # mixed: some free, some bounded
        lo = np.where(np.arange(n) % 3 == 0, 0.0, -INF)
        hi = np.where(np.arange(n) % 3 == 1, 0.5, INF)
        x, rn = pk.bvls(A, b, lo, hi)
        assert kkt_violation(A, b, lo, hi, x) < 1e-12
        ref = lsq_linear(A, b, bounds=(lo, hi), method="bvls", tol=1e-14)
        assert rn <= np.linalg.norm(A @ ref.x - b) + 1e-12 * np.linalg.norm(b)


def test_zero_or_dependent_free_column():
    x, rn = pk.bvls([[0.0, 1.0]], [10.0], -INF, INF)
    assert np.array_equal(x, [0.0, 10.0]) and rn == 0.0
    A = np.array([[1.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 0.0]])
    b = np.array([2.0, 3.0, 1.0])
    x, rn = pk.bvls(A, b, -INF, INF)
    ref = np.linalg.lstsq(A, b, rcond=None)[0]
    assert abs(rn - np.linalg.norm(A @ ref - b)) < 1e-14
    assert np.allclose(A @ x, A @ ref, atol=1e-14)
    rng = np.random.default_rng(11)
    fails = 0
    for _ in range(300):
        m, n = rng.integers(1, 6), rng.integers(2, 8)
        A = rng.standard_normal((m, n))
        A[:, rng.integers(n)] = 0.0
        j, k = rng.choice(n, 2, replace=False)
        A[:, k] = A[:, j] * rng.uniform(-2, 2)
        b = rng.standard_normal(m)
        lo = np.where(rng.random(n) < 0.5, -INF, rng.uniform(-1, 0, n))
        hi = np.where(rng.random(n) < 0.5, INF, rng.uniform(0, 1, n))
        x, rn = pk.bvls(A, b, lo, hi)
        fails += kkt_violation(A, b, lo, hi, x) > 1e-11
    assert fails == 0


@pytest.mark.parametrize("sa,sb", [(1e200, 1e200), (1e-190, 1.0), (1.0, 1e-300), (1e-300, 1e-300), (1e150, 1e-150), (1e300, 1.0)])
def test_nnls_is_scale_invariant(sa, sb):
    rng = np.random.default_rng(5)
    A = rng.standard_normal((8, 5))
    b = rng.standard_normal(8)
    x0, r0 = scipy_nnls(A, b)
    assert r0 > 0.1 and np.count_nonzero(x0) >= 1
    x, rn = pk.nnls(A * sa, b * sb)
    assert np.allclose(x, x0 * (sb / sa), rtol=1e-10, atol=1e-12 * np.max(x0) * (sb / sa))
    assert rn == pytest.approx(r0 * sb, rel=1e-12)
    # column scaling does not change the active set
    d = 10.0 ** rng.uniform(-150, 150, 5)
    xd, rnd = pk.nnls(A * d, b)
    assert np.allclose(xd * d, x0, rtol=1e-9, atol=1e-12 * np.max(x0))
    assert rnd == pytest.approx(r0, rel=1e-12)


def test_rnorm_beyond_the_square_root_of_the_double_range():
    A = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    b = np.array([1.0, -1.0, 3.0])
    x0, r0 = scipy_nnls(A, b)
    for s in [1e160, 1e250, 1e-160, 1e-250]:
        x, rn = pk.nnls(A, b * s)
        assert np.isfinite(rn) and rn == pytest.approx(r0 * s, rel=1e-13)
        assert np.allclose(x, x0 * s, rtol=1e-13)


def test_huge_finite_bounds_are_no_bounds():
    rng = np.random.default_rng(8)
    A = rng.standard_normal((6, 4))
    b = rng.standard_normal(6)
    ref = np.linalg.lstsq(A, b, rcond=None)[0]
    x, rn = pk.bvls(A, b, -1e308, 1e308)
    assert np.allclose(x, ref, rtol=1e-12, atol=1e-14)
    assert rn == pytest.approx(np.linalg.norm(A @ ref - b), rel=1e-12)
    x, rn = pk.bvls(A, b, -1e308, 1e-308)  # a tiny finite upper bound
    assert kkt_violation(A, b, -1e308, 1e-308, x) < 1e-12


# ---------------------------------------------------------------------------------------
# random problems against scipy
# ---------------------------------------------------------------------------------------


def _seed(default):
    return np.random.SeedSequence().entropy if THOROUGH else default


def test_nnls_random_against_scipy():
    seed = _seed(101)
    rng = np.random.default_rng(seed)
    n_cases = 4000 if THOROUGH else 400
    for k in range(n_cases):
        m, n = int(rng.integers(1, 12)), int(rng.integers(1, 12))
        A = rng.standard_normal((m, n)) * 10.0 ** rng.uniform(-100, 100)
        if rng.random() < 0.3 and n > 1:
            A[:, 1] = A[:, 0]
        b = rng.standard_normal(m) * 10.0 ** rng.uniform(-100, 100)
        x, rn = pk.nnls(A, b)
        xs, rs = scipy_nnls(A / np.abs(A).max(), b / np.abs(b).max(), maxiter=50 * n)
        rs *= np.abs(b).max()
        bn = np.linalg.norm(b)
        assert rn <= rs + 1e-10 * bn, f"seed {seed} case {k}: {rn} vs scipy {rs}"
        assert abs(rn - np.linalg.norm(A @ x - b)) <= 1e-12 * bn + 1e-12 * rn, f"seed {seed} case {k}"
        assert kkt_violation(A, b, 0.0, INF, x) < 1e-10, f"seed {seed} case {k}"
        if m >= n and np.linalg.cond(A) < 1e6:
            xs2, _ = scipy_nnls(A, b)
            assert np.allclose(x, xs2, rtol=1e-7, atol=1e-9 * np.abs(xs2).max(initial=0) + 1e-300), f"seed {seed} case {k}"


def test_bvls_random_against_scipy():
    seed = _seed(202)
    rng = np.random.default_rng(seed)
    n_cases = 3000 if THOROUGH else 300
    for k in range(n_cases):
        m, n = int(rng.integers(1, 10)), int(rng.integers(1, 10))
        A = rng.standard_normal((m, n))
        b = rng.standard_normal(m) * 3
        kind = rng.integers(0, 5, n)
        l = rng.uniform(-2, 0.5, n)
        h = l + rng.uniform(0, 2, n)
        lo = np.select([kind == 0, kind == 1, kind == 2, kind == 3], [-INF, 0.0, l, -INF], l)
        hi = np.select([kind == 0, kind == 1, kind == 2, kind == 3], [INF, INF, h, h], l)  # kind 4: fixed
        x, rn = pk.bvls(A, b, lo, hi)
        assert kkt_violation(A, b, lo, hi, x) < 1e-11, f"seed {seed} case {k}"
        if np.all(lo < hi):
            ref = lsq_linear(A, b, bounds=(lo, hi), method="bvls", tol=1e-14, max_iter=1000)
            rr = np.linalg.norm(A @ ref.x - b)
            assert rn <= rr + 1e-10 * np.linalg.norm(b), f"seed {seed} case {k}: {rn} vs scipy {rr}"
            if m >= n and np.linalg.cond(A) < 1e6:
                assert np.allclose(x, ref.x, atol=1e-7), f"seed {seed} case {k}"


def test_batched_results_equal_single_problems():
    rng = np.random.default_rng(4)
    A = rng.standard_normal((50, 3, 5))
    b = rng.standard_normal((50, 3))
    x, rn = pk.bvls(A, b, -INF, INF)
    for i in range(0, 50, 7):
        xi, ri = pk.bvls(A[i], b[i], -INF, INF)
        assert np.array_equal(x[i], xi) and rn[i] == ri
