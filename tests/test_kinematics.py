"""Foundation kinematics: Rust (parakin._core) against the numpy reference, the papers,
finite differences and invariants."""

import math

import numpy as np
import pytest
from hypothesis import given, strategies as st
from hypothesis.extra.numpy import arrays

import parakin as pk
from reference import kinematics as ref

FAST = pk.CableRobot.fast_2001()
H4 = pk.H4.chapter_example()


def fast_poses(n_max=50):
    row = st.tuples(st.floats(-60, 60), st.floats(-60, 60), st.floats(-220, -80),
                    st.floats(-0.6, 0.6), st.floats(-0.6, 0.6), st.floats(-0.6, 0.6))
    return st.lists(row, min_size=1, max_size=n_max).map(lambda r: np.array(r, dtype=float))


def h4_poses(n_max=50):
    row = st.tuples(st.floats(-12, 12), st.floats(-12, 12), st.floats(-60, -20), st.floats(-1.2, 1.2))
    return st.lists(row, min_size=1, max_size=n_max).map(lambda r: np.array(r, dtype=float))


def random_cable_robot(draw_seed, m):
    rng = np.random.default_rng(draw_seed)
    base = rng.uniform(-10, 10, (m, 3))
    base[:, 2] = rng.uniform(5, 10, m)
    plat = rng.uniform(-1, 1, (m, 3))
    return pk.CableRobot(base, plat, mass=rng.uniform(1, 100))


# --- cable robot -----------------------------------------------------------------------

def test_fast_home_lengths_closed_form():
    # law of cosines: base and cabin anchors 40° apart seen from the axis, 150 m below
    horiz2 = 250.0**2 + 3.0**2 - 2 * 250.0 * 3.0 * math.cos(math.radians(40))
    np.testing.assert_allclose(FAST.ik(FAST.home), np.full(6, math.sqrt(horiz2 + 150.0**2)), rtol=1e-14)


def test_fast_preset_matches_conventions_layout():
    ang_b = np.degrees(np.arctan2(FAST.base[:, 1], FAST.base[:, 0])) % 360
    ang_p = np.degrees(np.arctan2(FAST.platform[:, 1], FAST.platform[:, 0])) % 360
    np.testing.assert_allclose(ang_b, [350, 10, 110, 130, 230, 250], atol=1e-9)
    np.testing.assert_allclose(ang_p, [310, 50, 70, 170, 190, 290], atol=1e-9)
    np.testing.assert_allclose(FAST.base[:, 2], 0)
    np.testing.assert_allclose(np.linalg.norm(FAST.platform, axis=1), 3.0)
    assert FAST.mass == 20000 and FAST.g == 9.80665
    np.testing.assert_allclose(FAST.cable_mass, 6.28)  # 0.0628 kg/cm
    np.testing.assert_allclose(FAST.weight, 1.96133e5)  # paper: 1.96e5 N


@given(fast_poses())
def test_cable_ik_matches_reference(P):
    res = FAST.ik_full(P)
    L, U, Lv = ref.cable_ik(FAST.base, FAST.platform, P)
    np.testing.assert_allclose(res.lengths, L, rtol=1e-13)
    np.testing.assert_allclose(res.units, U, atol=1e-13)
    np.testing.assert_allclose(res.vectors, Lv, rtol=1e-12, atol=1e-10)
    assert np.all(res.status == 0)


@given(st.integers(0, 2**32 - 1), st.integers(6, 12))
def test_cable_jacobian_matches_reference_on_random_robots(seed, m):
    robot = random_cable_robot(seed, m)
    P = np.random.default_rng(seed).uniform([-2, -2, -2, -1, -1, -1], [2, 2, 2, 1, 1, 1], (5, 6))
    np.testing.assert_allclose(robot.jacobian(P), ref.cable_jacobian(robot.base, robot.platform, P), atol=1e-12)


def _rotvec(w):
    th = np.linalg.norm(w)
    if th == 0:
        return np.eye(3)
    k = w / th
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(th) * K + (1 - math.cos(th)) * K @ K


@given(fast_poses(1))
def test_cable_jacobian_is_derivative_of_lengths(P):
    """l̇ = J [ṗ; ω] with ω in the world frame: central differences with R ← exp([δω]×) R."""
    pose = P[0]
    J = FAST.jacobian(pose)
    R = ref.rotation_zyx(*pose[3:])
    p = pose[:3]
    h = 1e-5

    def lengths(p, R):
        return np.linalg.norm(p + FAST.platform @ R.T - FAST.base, axis=1)

    fd = np.empty((6, 6))
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        fd[:, k] = (lengths(p + e, R) - lengths(p - e, R)) / (2 * h)
        fd[:, 3 + k] = (lengths(p, _rotvec(e) @ R) - lengths(p, _rotvec(-e) @ R)) / (2 * h)
    np.testing.assert_allclose(J, fd, atol=2e-7)


def test_cable_batch_threads_bitwise_identical_and_equal_to_loop():
    rng = np.random.default_rng(1)
    P = rng.uniform([-50, -50, -200, -0.5, -0.5, -0.5], [50, 50, -100, 0.5, 0.5, 0.5], (3000, 6))
    a = FAST.jacobian(P, threads=1)
    b = FAST.jacobian(P, threads=2)
    c = FAST.jacobian(P, threads=0)
    assert a.tobytes() == b.tobytes() == c.tobytes()
    for i in (0, 17, 2999):
        assert FAST.jacobian(P[i]).tobytes() == a[i].tobytes()
        assert FAST.ik(P[i]).tobytes() == FAST.ik(P, threads=2)[i].tobytes()


def test_zero_length_cable_is_singular():
    robot = pk.CableRobot(FAST.base, FAST.platform, 1.0)
    pose = np.r_[FAST.base[0] - FAST.platform[0], 0, 0, 0]
    with pytest.raises(pk.errors.SingularityError):
        robot.ik_full(pose)
    res = robot.ik_full(np.stack([pose, FAST.home]))
    assert list(res.status) == [pk.Status.SINGULAR, pk.Status.OK]
    assert np.isnan(res.units[0, 0]).all()


# --- H4 --------------------------------------------------------------------------------

def test_h4_chapter_eq33_and_origin():
    np.testing.assert_allclose(H4.ik([0, 0, -42, 0]), 0, atol=1e-12)
    # Eq. (33), printed to 3 decimals
    np.testing.assert_allclose(H4.ik([5, -5, -30, math.pi / 6]), [13.021, -7.488, 9.679, 15.770], atol=5e-4)


def test_h4_inverse_jacobian_at_origin_vs_chapter():
    """§3.4 prints J⁻¹ at the origin; columns 1-3 agree, column 4 has the opposite sign
    (the chapter's (A_iB_i × BC_k)·v is −(velocity of B_i)·A_iB_i for a CCW θ)."""
    printed = np.array([[-1, -1, 1, -6], [-1, 1, 1, 6], [0, 1, 1, -6], [1, 0, 1, 0]], float)
    J = H4.inverse_jacobian([0, 0, -42, 0])
    np.testing.assert_allclose(J[:, :3], printed[:, :3], atol=1e-12)
    np.testing.assert_allclose(J[:, 3], -printed[:, 3], atol=1e-12)


@given(h4_poses())
def test_h4_ik_matches_reference(P):
    q = H4.ik(P)
    r = ref.h4_ik(H4.h, H4.d, H4.rail_origins, H4.rail_dirs, H4.rod_lengths, P)
    np.testing.assert_allclose(q, r, rtol=1e-12, atol=1e-11)
    np.testing.assert_array_equal(np.isnan(q), np.isnan(r))


@given(h4_poses(1), st.sampled_from([1, -1]))
def test_h4_inverse_jacobian_is_derivative_of_ik(P, branch):
    pose = P[0]
    res = H4.ik_full(P, branch)
    if res.status[0] != 0:
        return
    J = H4.inverse_jacobian(pose, branch)
    np.testing.assert_allclose(J, ref.h4_inverse_jacobian(H4.h, H4.d, H4.rail_origins, H4.rail_dirs,
                                                          H4.rod_lengths, pose, branch), rtol=1e-11, atol=1e-11)
    h = 1e-6
    fd = np.empty((4, 4))
    for k in range(4):
        e = np.zeros(4)
        e[k] = h
        fd[:, k] = (H4.ik(pose + e, branch) - H4.ik(pose - e, branch)) / (2 * h)
    np.testing.assert_allclose(J, fd, rtol=1e-5, atol=1e-5)


@given(h4_poses(1))
def test_h4_forward_jacobian_inverts(P):
    pose = P[0]
    try:
        Ji = H4.inverse_jacobian(pose)
        J = H4.jacobian(pose)
    except (pk.errors.UnreachablePoseError, pk.errors.SingularityError):
        return
    np.testing.assert_allclose(J @ Ji, np.eye(4), atol=1e-8 * np.linalg.cond(Ji))
    jq, jx = H4.jacobians(pose)
    np.testing.assert_allclose(np.linalg.solve(jx, np.diag(jq)), J, rtol=1e-8, atol=1e-10)


def test_h4_unreachable_names_chain_and_batch_flags():
    with pytest.raises(pk.errors.UnreachablePoseError) as ei:
        H4.ik([200.0, 0, -42, 0])
    assert ei.value.chain in (1, 2, 3, 4)
    res = H4.ik_full(np.array([[200.0, 0, -42, 0], [0, 0, -42, 0], [np.nan, 0, 0, 0]]))
    assert list(res.status) == [pk.Status.UNREACHABLE, pk.Status.OK, pk.Status.INVALID_INPUT]
    assert np.isnan(res.q[0]).any() and res.chain[0] >= 1 and res.chain[1] == 0
    assert np.isnan(res.q[2]).all()


def test_h4_singular_jx_raises():
    # det(J_x) changes sign along θ at the origin position (a parallel singularity, near
    # θ ≈ −1.244 for the chapter design); root-find it and check the typed error there.
    from scipy.optimize import brentq

    def f(th):
        return np.linalg.det(H4.jacobians([0.0, 0.0, -42.0, th])[1])

    assert f(-1.3) * f(-1.2) < 0
    th0 = brentq(f, -1.3, -1.2, xtol=1e-15)
    with pytest.raises(pk.errors.SingularityError):
        H4.jacobian([0.0, 0.0, -42.0, th0])
    J, status = H4.jacobian(np.array([[0.0, 0.0, -42.0, th0], [0, 0, -42, 0]]))
    assert list(status) == [pk.Status.SINGULAR, pk.Status.OK]
    assert np.isnan(J[0]).all() and np.isfinite(J[1]).all()
    # the inverse Jacobian is still fine there (not a serial singularity)
    assert np.isfinite(H4.inverse_jacobian([0.0, 0.0, -42.0, th0])).all()


def test_h4_batch_threads_identical():
    rng = np.random.default_rng(2)
    P = rng.uniform([-10, -10, -60, -1], [10, 10, -20, 1], (2000, 4))
    a, sa = H4.inverse_jacobian(P, threads=1)
    b, sb = H4.inverse_jacobian(P, threads=2)
    assert a.tobytes() == b.tobytes() and (sa == sb).all()
    assert H4.ik(P, threads=1).tobytes() == H4.ik(P, threads=2).tobytes()


def test_status_table_matches_rust():
    assert pk._core.status_codes() == [(s.value, s.name) for s in pk.Status]


@given(fast_poses())
def test_fused_ik_jacobian_equals_separate_calls(P):
    L, J = FAST.ik_jacobian(P)
    assert L.tobytes() == FAST.ik(P).tobytes() == FAST.ik_full(P).lengths.tobytes()
    assert J.tobytes() == FAST.jacobian(P).tobytes()
    l1, j1 = FAST.ik_jacobian(P[0])
    assert l1.shape == (6,) and j1.shape == (6, 6)
