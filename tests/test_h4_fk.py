"""H4 forward kinematics (rust/h4/fk.rs via h4.fk / fk_polynomial / fk_track).

Oracles: the chapter's §3.2.2 example (two printed assembly modes), the pure-numpy
reference reference.h4_fk (polynomial coefficients, mode sets), known solutions
(poses pushed through the IK with any branch per chain), and the reference tests' eight-mode
geometry.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, strategies as st

import parakin as pk
from parakin.errors import InputError, NonFiniteError, ShapeError, UnreachablePoseError
from reference import h4_fk as ref
from reference.kinematics import h4_ik

R = pk.H4.chapter_example()
H, D, P, Z, M = ref.chapter_geometry()


def _wd(a, b):
    return np.abs(np.mod(a - b + np.pi, 2 * np.pi) - np.pi)


def _contains(poses, pose, tol=1e-7):
    return any(np.max(np.abs(p[:3] - pose[:3])) < 100 * tol and _wd(p[3], pose[3]) < tol for p in poses)


reachable = st.tuples(st.floats(-15, 15), st.floats(-15, 15), st.floats(-80, -5), st.floats(-3.1, 3.1)).map(
    np.array).filter(lambda p: np.all(np.isfinite(h4_ik(H, D, P, Z, M, p))))
branches = st.lists(st.sampled_from([1.0, -1.0]), min_size=4, max_size=4).map(np.array)


def test_chapter_example_sec322():
    """§3.2.2: q = IK(5, −5, −30, π/6) → T = 0.268 → (5, −5, −30, 0.524) and T = −2.882 →
    (3, −7.95, −14.58, −2.47); exactly two real modes."""
    q = R.ik(ref.CHAPTER_FK_POSE)
    res = R.fk(q)
    assert res.status == 0 and res.n == 2 and res.reason == ""
    a, b = res.poses  # sorted by θ
    np.testing.assert_allclose(b, ref.CHAPTER_FK_POSE, atol=1e-10)
    np.testing.assert_allclose(a, [3, -7.95, -14.58, -2.47], atol=0.01)
    assert np.all(res.residuals < 1e-10)
    np.testing.assert_array_equal(res.branches[1], [1, 1, 1, 1])
    real = np.sort(res.roots[res.roots.imag == 0].real)
    np.testing.assert_allclose(real, [-2.882, 0.268], atol=6e-4)
    assert not res.near_singular.any()


def test_polynomials_direct_and_chapter():
    q = R.ik(ref.CHAPTER_FK_POSE)
    c = R.fk_polynomial(q)
    assert c.shape == (9,)  # degree 8
    cr = ref.fk_polynomial_direct(H, D, P, M, q)
    np.testing.assert_allclose(c / c[np.argmax(np.abs(c))], cr / cr[np.argmax(np.abs(cr))], rtol=1e-9, atol=1e-12)
    ch = R.fk_polynomial(q, method="chapter")
    assert ch.shape == (13,)  # the chapter's "only twelve solutions"
    # chapter polynomial = direct × spurious quartic: every direct root is a chapter root
    for t in np.roots(c):
        assert abs(np.polyval(ch, t)) <= 1e-7 * np.polyval(np.abs(ch), abs(t))
    with pytest.raises(InputError):
        R.fk_polynomial(q, method="nope")


@given(reachable)
def test_direct_polynomial_matches_reference_and_guard(pose):
    q = h4_ik(H, D, P, Z, M, pose)
    for t0 in (0.0, 1.0):
        c = R.fk_polynomial(q, theta0=t0)
        cr = ref.fk_polynomial_direct(H, D, P, M, q, theta0=t0)
        np.testing.assert_allclose(c / np.max(np.abs(c)), cr / np.max(np.abs(cr)), rtol=1e-9, atol=1e-11)
    # tan(θ/2) of the known pose is a root (Eq. 32)
    c = R.fk_polynomial(q)
    t = np.tan(pose[3] / 2)
    assert abs(np.polyval(c, t)) <= 1e-9 * np.sum(np.abs(c)) * max(1.0, abs(t)) ** 8


@given(reachable, branches)
def test_ik_fk_round_trip_and_reference_sets(pose, br):
    """Known solution: the pose pushed through the IK (any branches) is among the modes,
    with its branches; every mode maps back to q; same mode set as the reference."""
    q = h4_ik(H, D, P, Z, M, pose, branch=br)
    res = R.fk(q)
    assert _contains(res.poses, pose)
    k = [i for i, p in enumerate(res.poses) if np.max(np.abs(p[:3] - pose[:3])) < 1e-5 and _wd(p[3], pose[3]) < 1e-7][0]
    np.testing.assert_array_equal(res.branches[k], br)
    assert np.all(res.residuals < 1e-9)
    for p, b in zip(res.poses, res.branches):
        np.testing.assert_allclose(R.ik(p, branch=b), q, atol=1e-8)
    rr = ref.fk(H, D, P, Z, M, q)
    assert rr.n == res.n
    for p in rr.poses:
        assert _contains(res.poses, p, 1e-7)


def test_equal_joint_coordinates_mirror_modes():
    """q = 0 (origin pose): Cramer determinant ≡ 0, double roots; 4 modes (0, 0, ∓42, 0),
    (0.4216, −4.6717, ∓28.365, −2.2491) (docs/derivations/h4_fk.md §4)."""
    res = R.fk(np.zeros(4))
    assert res.n == 4
    for p in ([0, 0, -42, 0], [0, 0, 42, 0], [0.4216, -4.6717, -28.365, -2.2491], [0.4216, -4.6717, 28.365, -2.2491]):
        assert _contains(res.poses, np.array(p), tol=1e-4)


def test_eight_real_assembly_modes():
    """The degree-8 bound is attained (geometry from the reference tests): 8 modes, close
    root pairs."""
    h, d = 16.32, 10.98
    Pg = np.array([[-33.52, -26.81, 0], [35.01, -1.82, 0], [6.74, -58.27, 0], [20.99, 51.88, 0]])
    Mg = np.array([68.16, 59.15, 92.92, 82.75])
    q = np.array([-9.862, -9.8715, -9.869, -9.860])
    rob = pk.H4(Pg, Mg, h, d)
    res = rob.fk(q)
    rr = ref.fk(h, d, Pg, Z, Mg, q)
    assert res.n == rr.n == 8
    for p in rr.poses:
        assert _contains(res.poses, p)


def test_theta_pi_blind_spot():
    pose = np.array([1.0, 2.0, -40.0, np.pi])
    res = R.fk(R.ik(pose))
    assert res.theta0 != 0.0
    assert _contains(res.poses, pose)


def test_batch_padding_status_and_threads():
    rng = np.random.default_rng(2)
    poses = np.c_[rng.uniform(-10, 10, (800, 2)), rng.uniform(-60, -20, 800), rng.uniform(-2, 2, 800)]
    poses = poses[R.ik_full(poses).ok][:400]
    Q = R.ik(poses)
    Q[5] = [0, 0, 0, 1e4]  # unreachable
    Q[7, 2] = np.nan
    res = R.fk(Q, threads=1)
    assert res.poses.shape == (400, 16, 4) and res.count.shape == (400,)
    assert res.status[5] == pk.Status.UNREACHABLE and res.count[5] == 0 and "no real assembly mode" in res.reason[5]
    assert res.status[7] == pk.Status.INVALID_INPUT
    assert np.all(np.isnan(res.poses[5]))
    for i in (0, 1, 100, 399):
        one = R.fk(Q[i])
        k = one.n
        assert res.count[i] == k
        np.testing.assert_array_equal(res.poses[i, :k], one.poses)
        assert np.all(np.isnan(res.poses[i, k:]))
        assert _contains(one.poses, poses[i])
    res2 = R.fk(Q, threads=2)
    assert np.array_equal(res.poses, res2.poses, equal_nan=True)
    np.testing.assert_array_equal(res.status, res2.status)


def test_polynomial_and_roots_of_the_result():
    """``poly`` is the direct polynomial at the returned θ0 and ``roots`` (computed on first
    access) are exactly ``pk.roots(poly)``, the batch row's bitwise the single call's; every
    mode's θ gives a real root of it (numpy.roots as oracle)."""
    rng = np.random.default_rng(7)
    poses = np.c_[rng.uniform(-10, 10, (300, 2)), rng.uniform(-60, -20, 300), rng.uniform(-2, 2, 300)]
    Q = R.ik(poses[R.ik_full(poses).ok][:60])
    Q[3, 1] = np.nan
    res = R.fk(Q, threads=1)
    assert res.poly.shape == (len(Q), 17) and res.roots.shape == (len(Q), 16) and res.roots.dtype == complex
    assert np.all(np.isnan(res.poly[3])) and np.all(np.isnan(res.roots[3]))
    for i in [0, 1, 2, 10, 33, len(Q) - 1]:
        one = R.fk(Q[i])
        np.testing.assert_array_equal(one.roots, pk.roots(one.poly))
        k = len(one.roots)
        assert k == 8 and np.array_equal(res.roots[i, :k], one.roots) and np.all(np.isnan(res.roots[i, k:]))
        assert np.array_equal(res.poly[i, 17 - len(one.poly):], one.poly) and not np.any(res.poly[i, : 17 - len(one.poly)])
        c = R.fk_polynomial(Q[i], theta0=one.theta0)
        np.testing.assert_allclose(one.poly / np.max(np.abs(one.poly)), c / np.max(np.abs(c)), rtol=1e-12, atol=1e-14)
        t = np.roots(one.poly)
        real = t[np.abs(t.imag) <= 1e-7 * (1 + np.abs(t))].real
        for th in one.poses[:, 3]:
            tt = np.tan(np.mod(th - one.theta0 + np.pi, 2 * np.pi) / 2 - np.pi / 2)
            assert np.min(np.abs(real - tt) / (1 + np.abs(tt))) < 1e-8, (th, real)
    # q = 0 has double roots (the real-root fast path declines; the complex solver runs):
    # the same contract
    z = R.fk(np.zeros((1, 4)), threads=1)
    assert z.count[0] == 4
    assert np.array_equal(z.roots[0, :8], pk.roots(z.poly[0]), equal_nan=True)


def test_bad_input():
    with pytest.raises(NonFiniteError):
        R.fk([0, np.nan, 0, 0])
    with pytest.raises(ShapeError):
        R.fk([0, 0, 0])
    with pytest.raises(ValueError):
        R.fk(np.zeros((3, 5)))
    res = R.fk([0, 0, 0, 1e4])
    assert res.n == 0 and res.status == pk.Status.UNREACHABLE and res.poses.shape == (0, 4) and res.reason


# --------------------------------------------------------------------------- tracking


def _traj(n=150):
    t = np.linspace(0, 3, n)
    return np.c_[6 * np.sin(t), 3 * np.sin(2 * t), -42 + 5 * np.sin(t), 1.5 * np.sin(t)]


def test_track_follows_the_trajectory():
    X = _traj()
    Q = R.ik(X)
    tr = R.fk_track(Q, X[0])
    np.testing.assert_allclose(tr.poses, X, atol=1e-8)
    np.testing.assert_array_equal(tr.label, [1, 1, 1, 1])
    assert np.all(tr.branches == 1)
    assert tr.iterations.max() <= 12


@given(reachable, branches, st.floats(0.01, 0.2))
def test_track_equals_the_full_solves_nearest_mode(pose, br, speed):
    """Each tracked pose is the full solve's mode nearest to the previous tracked pose."""
    t = np.linspace(0, 1, 25)[:, None]
    X = pose + speed * np.c_[10 * t, -5 * t, 8 * t, t]
    Q = h4_ik(H, D, P, Z, M, X, branch=br)
    if not np.all(np.isfinite(Q)):
        return
    fulls = [R.fk(q).poses for q in Q]
    # away from parallel singularities (merging modes make "nearest" ambiguous)
    for f in fulls:
        for i in range(len(f)):
            for j in range(i):
                if np.linalg.norm(f[i, :3] - f[j, :3]) + H * _wd(f[i, 3], f[j, 3]) < 0.5:
                    return
    tr = R.fk_track(Q, X[0])
    prev = X[0]
    for k in range(len(t)):
        full = fulls[k]
        d = np.linalg.norm(full[:, :3] - prev[:3], axis=1) + H * _wd(full[:, 3], prev[3])
        near = full[np.argmin(d)]
        np.testing.assert_allclose(tr.poses[k, :3], near[:3], atol=1e-7)
        assert _wd(tr.poses[k, 3], near[3]) < 1e-8
        prev = tr.poses[k]


def test_track_fallback_gives_the_same_answer_and_theta_is_continuous():
    X = np.tile([1.0, 2.0, -40.0, 0.0], (60, 1))
    X[:, 0] += np.linspace(0, 0.5, 60)
    assert np.all(R.ik_full(X).ok)
    X[:, 3] = np.linspace(2.9, 3.4, 60)  # crosses θ = π
    Q = R.ik(X)
    tr = R.fk_track(Q, X[0], max_iter=1)
    np.testing.assert_allclose(tr.poses, X, atol=1e-8)
    assert tr.fallback.any()


def test_track_errors():
    X = _traj(10)
    Q = R.ik(X)
    Q[6] = [0, 0, 0, 1e4]
    with pytest.raises(UnreachablePoseError):
        R.fk_track(Q, X[0])
    with pytest.raises(ValueError):
        R.fk_track(Q[:, :3], X[0])
    Q[6, 0] = np.nan
    with pytest.raises(ValueError):
        R.fk_track(Q, X[0])
