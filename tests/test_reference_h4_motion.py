"""Tests of the H4 velocity / acceleration / dexterity reference (reference.h4_motion).

Oracles: finite differences of the inverse kinematics (kinematics.py) and of the forward
kinematics (h4_fk.fk) along trajectories, the chapter's printed matrices and numbers, exact
sympy determinants, and a hand-built isotropic layout (a Hadamard matrix).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

from reference import h4_motion as hm
from reference.h4_fk import chapter_geometry, fk
from reference.kinematics import h4_ball_joints, h4_ik

G = chapter_geometry()
H, D, P, Z, M = G
O = hm.ORIGIN_POSE
HYP = settings(max_examples=20, deadline=None, database=None)

#: J^-1 at the origin pose as printed in section 3.4 (clockwise-theta 4th column).
J_INV_PRINTED = np.array([[-1, -1, 1, -6], [-1, 1, 1, 6], [0, 1, 1, -6], [1, 0, 1, 0]], dtype=float)
FLIP = np.diag([1.0, 1.0, 1.0, -1.0])  # theta -> -theta

pose_st = st.tuples(st.floats(-12, 12), st.floats(-12, 12), st.floats(-70, -10), st.floats(-1.0, 1.0)).map(np.array).filter(
    lambda p: np.all(np.isfinite(h4_ik(H, D, P, Z, M, p)))
)
rate_st = st.lists(st.floats(-2, 2), min_size=4, max_size=4).map(np.array)


def _ik(p, branch=1):
    return h4_ik(H, D, P, Z, M, p, branch)


def _well_conditioned(pose, branch=1, bound=10.0):
    """Away from serial singularities (rods nearly perpendicular to their rails), where
    finite differences lose accuracy: max |J^-1| below ``bound``."""
    return bool(np.max(np.abs(hm.inverse_jacobian(*G, pose, branch=branch))) < bound)


# --------------------------------------------------------------------------- velocities


@HYP
@given(pose_st, st.lists(st.sampled_from([1, -1]), min_size=4, max_size=4))
def test_inverse_jacobian_matches_finite_differences_of_ik(pose, br):
    Ji = hm.inverse_jacobian(*G, pose, branch=np.array(br))
    eps = 1e-6
    for j in range(4):
        e = np.zeros(4)
        e[j] = eps
        fd = (_ik(pose + e, np.array(br)) - _ik(pose - e, np.array(br))) / (2 * eps)
        np.testing.assert_allclose(Ji[:, j], fd, rtol=1e-6, atol=1e-6)


def test_sec34_printed_inverse_jacobian_under_theta_sign():
    """Section 3.4: columns 1-3 as printed; the printed 4th column is ours with theta
    reversed (clockwise). Finite differences of the IK decide which is consistent with Eq. (12)."""
    Ji = hm.inverse_jacobian(*G, O)
    np.testing.assert_allclose(Ji[:, :3], J_INV_PRINTED[:, :3], atol=1e-12)
    np.testing.assert_allclose(Ji @ FLIP, J_INV_PRINTED, atol=1e-12)
    eps = 1e-6
    fd4 = (_ik(O + [0, 0, 0, eps]) - _ik(O - [0, 0, 0, eps])) / (2 * eps)
    np.testing.assert_allclose(fd4, [6, -6, 6, 0], atol=1e-6)  # counter-clockwise theta (Eq. 12)


def test_sec34_example_twist_and_missing_rate():
    """Section 3.4: qdot = (1, -1, 1, ?) -> xdot = (0.5, -0.25, 0.5, -0.125). With the printed
    J^-1 the missing 4th rate is 1; with CONVENTIONS' counter-clockwise theta the same qdot
    gives thetadot = +0.125."""
    x_pub = np.array([0.5, -0.25, 0.5, -0.125])
    np.testing.assert_allclose(J_INV_PRINTED @ x_pub, [1, -1, 1, 1], atol=1e-12)  # paper-internal
    np.testing.assert_allclose(hm.inverse_jacobian(*G, O) @ x_pub, [-0.5, 0.5, -0.5, 1], atol=1e-12)
    xd = hm.twist(*G, O, [1, -1, 1, 1])
    np.testing.assert_allclose(xd, [0.5, -0.25, 0.5, 0.125], atol=1e-12)


@HYP
@given(pose_st, rate_st)
def test_twist_matches_finite_differences_of_forward_kinematics(pose, qdot):
    """Independent oracle: the FK solved at q +- eps qdot (mode nearest the pose)."""
    assume(_well_conditioned(pose))
    q = _ik(pose)
    xd = hm.twist(*G, pose, qdot)
    np.testing.assert_allclose(hm.inverse_jacobian(*G, pose) @ xd, qdot, atol=1e-9)
    eps = 1e-5

    def near(qq):
        poses = fk(H, D, P, Z, M, qq).poses
        return poses[np.argmin(np.linalg.norm(poses - pose, axis=1))]

    fd = (near(q + eps * qdot) - near(q - eps * qdot)) / (2 * eps)
    np.testing.assert_allclose(xd, fd, rtol=1e-4, atol=1e-5)
    np.testing.assert_allclose(hm.jacobian(*G, pose) @ qdot, xd, atol=1e-9)


@HYP
@given(pose_st)
def test_jacobian_is_inverse_of_inverse_jacobian(pose):
    np.testing.assert_allclose(hm.jacobian(*G, pose) @ hm.inverse_jacobian(*G, pose), np.eye(4), atol=1e-9)


def test_quasi_newton_eq37_agrees_with_direct_solve():
    qdot = np.array([1.0, -1.0, 1.0, 1.0])
    x_direct = hm.twist(*G, O, qdot)
    x1, k1 = hm.twist_quasi_newton(*G, O, qdot)  # exact J_0: one step
    assert k1 == 1
    np.testing.assert_allclose(x1, x_direct, atol=1e-12)
    J0 = hm.jacobian(*G, [2.0, -1.0, -42.0, 0.1])  # approximate J_0 from a nearby pose
    x2, k2 = hm.twist_quasi_newton(*G, O, qdot, J0=J0)
    assert k2 > 1
    np.testing.assert_allclose(x2, x_direct, atol=1e-10)
    pose = np.array([3.0, 1.0, -35.0, 0.4])
    x3, _ = hm.twist_quasi_newton(*G, pose, qdot, J0=hm.jacobian(*G, pose + [0.5, 0.5, 0, 0.05]))
    np.testing.assert_allclose(x3, hm.twist(*G, pose, qdot), atol=1e-10)
    with pytest.raises(RuntimeError):
        hm.twist_quasi_newton(*G, O, qdot, J0=-hm.jacobian(*G, O), maxiter=50)


def test_velocity_batch_shapes():
    poses = np.array([O, [1.0, 2.0, -40.0, 0.3]])
    qd = np.array([[1.0, -1, 1, 1], [0.1, 0.2, 0.3, 0.4]])
    xd = hm.twist(*G, poses, qd)
    assert xd.shape == (2, 4)
    np.testing.assert_allclose(hm.joint_velocity(*G, poses, xd), qd, atol=1e-12)
    assert hm.jacobian(*G, poses).shape == (2, 4, 4)


# --------------------------------------------------------------------------- accelerations


def _traj(p0, v, a, w):
    """pose(t) = p0 + v t + a t^2 / 2 + w sin(t)."""
    return lambda t: p0 + v * t + 0.5 * a * t * t + w * np.sin(t)


@HYP
@given(pose_st, rate_st, rate_st, rate_st, st.lists(st.sampled_from([1, -1]), min_size=4, max_size=4))
def test_acceleration_matches_second_differences_of_ik(pose, v, a, w, br):
    """qddot = J^-1 xddot + (d/dt J^-1) xdot against central second differences of q(t) =
    IK(pose(t)) on a curved trajectory (pose, velocity and acceleration at t = 0)."""
    br = np.array(br)
    assume(_well_conditioned(pose, br))
    v = v * np.array([1, 1, 1, 0.2])
    w = w * np.array([1, 1, 1, 0.1])
    f = _traj(pose, v, a, w)
    xdot, xddot = v + w, a  # d/dt and d2/dt2 at t = 0
    e = 1e-4
    qm, q0, qp = _ik(f(-e), br), _ik(f(0.0), br), _ik(f(e), br)
    fd = (qp - 2 * q0 + qm) / e**2
    if not np.all(np.isfinite(fd)):
        return
    qdd = hm.acceleration(*G, pose, xdot, xddot, branch=br)
    np.testing.assert_allclose(qdd, fd, rtol=1e-4, atol=2e-3)
    np.testing.assert_allclose(hm.acceleration_closed_form(*G, pose, xdot, xddot, branch=br), qdd, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(hm.forward_acceleration(*G, pose, xdot, qdd, branch=br), xddot, atol=1e-8)


@HYP
@given(pose_st, rate_st)
def test_inverse_jacobian_dot_matches_finite_differences(pose, xdot):
    xdot = xdot * np.array([1, 1, 1, 0.2])
    e = 1e-6
    fd = (hm.inverse_jacobian(*G, pose + e * xdot) - hm.inverse_jacobian(*G, pose - e * xdot)) / (2 * e)
    np.testing.assert_allclose(hm.inverse_jacobian_dot(*G, pose, xdot), fd, rtol=1e-5, atol=1e-6)


def test_ball_joint_acceleration_printed_eq39_vs_definition():
    """Eq. (39) as printed, a_B = [xdd - h E1 cos th thdd, ydd - h E1 sin th thdd, zdd], is not
    the second derivative of Eq. (12); the corrected form (used by acceleration_closed_form)
    matches second differences."""
    p0, v, a = np.array([2.0, -1.0, -40.0, 0.5]), np.array([0.3, 0.2, -0.1, 0.7]), np.array([1.0, -2.0, 0.5, 1.5])
    f = _traj(p0, v, a, np.zeros(4))
    e = 1e-4
    fd = (h4_ball_joints(H, D, f(e)) - 2 * h4_ball_joints(H, D, f(0.0)) + h4_ball_joints(H, D, f(-e))) / e**2
    th, thd, thdd = p0[3], v[3], a[3]
    e1 = np.array([-1, -1, 1, 1.0])
    good = np.stack([a[0] - H * e1 * (np.sin(th) * thdd + np.cos(th) * thd**2),
                     a[1] + H * e1 * (np.cos(th) * thdd - np.sin(th) * thd**2), np.full(4, a[2])], axis=-1)
    printed = np.stack([a[0] - H * e1 * np.cos(th) * thdd, a[1] - H * e1 * np.sin(th) * thdd, np.full(4, a[2])], axis=-1)
    np.testing.assert_allclose(good, fd, atol=1e-5)
    assert np.max(np.abs(printed - fd)) > 1.0


def test_sec35_example_correct_and_as_printed():
    """Section 3.5: origin pose, at rest, qddot = (10, -10, 10, 10) -> published |a| = 23 m/s^2,
    thetaddot = 2.5 rad/s^2. Correct kinematics: xddot = (5, -2.5, 5, 1.25) (|a| = 7.5), checked
    by second differences of the IK; the printed Eq. (41) gives (5, -10, 20, 2.5) (|a| = 22.9)."""
    qdd = np.array([10.0, -10, 10, 10])
    xdd = hm.forward_acceleration(*G, O, np.zeros(4), qdd)
    np.testing.assert_allclose(xdd, [5, -2.5, 5, 1.25], atol=1e-12)
    e = 1e-3
    f = lambda t: O + 0.5 * xdd * t * t  # noqa: E731
    np.testing.assert_allclose((_ik(f(e)) - 2 * _ik(f(0)) + _ik(f(-e))) / e**2, qdd, atol=1e-4)
    xdd_pr = hm.forward_acceleration_chapter(*G, O, qdd)
    np.testing.assert_allclose(xdd_pr, [5, -10, 20, 2.5], atol=1e-12)
    assert round(float(np.linalg.norm(xdd_pr[:3]))) == 23 and xdd_pr[3] == pytest.approx(2.5)
    f2 = lambda t: O + 0.5 * xdd_pr * t * t  # noqa: E731
    q_pr = (_ik(f2(e)) - 2 * _ik(f2(0)) + _ik(f2(-e))) / e**2
    assert np.max(np.abs(q_pr - qdd)) > 1.0  # the printed relation does not produce qddot
    # at rest the correct matrix is J^-1 itself; the printed J_q^-1 J_a differs
    assert np.max(np.abs(hm.chapter_acceleration_matrix(*G, O) - hm.inverse_jacobian(*G, O))) > 1.0


# --------------------------------------------------------------------------- dexterity


def test_sec362_condition_number_at_origin():
    """Section 3.6.2: kappa ~ 8.56 at the origin pose: 2-norm, raw J^-1; the printed matrix
    (other theta sign) has the same value, other norms do not reproduce it."""
    k = hm.condition_number(*G, O)
    assert k == pytest.approx(8.56, abs=5e-3)
    assert k == pytest.approx(np.linalg.cond(J_INV_PRINTED), rel=1e-12)
    for ord_ in ("fro", 1, np.inf):
        assert abs(hm.condition_number(*G, O, ord=ord_) - 8.56) > 1.0


def test_condition_number_is_norm_product():
    """Eq. (42) literally: ||J^-1||_2 ||J||_2 with J from Eq. (36)."""
    for pose in (O, np.array([3.0, -2.0, -50.0, 0.7])):
        k = np.linalg.norm(hm.inverse_jacobian(*G, pose), 2) * np.linalg.norm(hm.jacobian(*G, pose), 2)
        assert hm.condition_number(*G, pose) == pytest.approx(k, rel=1e-10)


def test_manipulability_exact_determinant():
    """|det J| = 1 / |det J^-1|; at the origin det J^-1 = +-48 exactly (sympy, printed matrix)."""
    import sympy

    det = sympy.Matrix(J_INV_PRINTED.astype(int).tolist()).det()
    assert abs(int(det)) == 48
    assert hm.manipulability(*G, O) == pytest.approx(1 / 48, rel=1e-12)
    pose = np.array([3.0, -2.0, -50.0, 0.7])
    assert hm.manipulability(*G, pose) == pytest.approx(abs(np.linalg.det(hm.jacobian(*G, pose))), rel=1e-10)


def _isotropic_layout(h=5.0, d=3.0, t=40.0):
    """Hand-built layout whose J^-1 at (0, 0, -t, 0) is the Hadamard matrix
    rows (a_i, b_i, 1, -h c_i): rods along -(a_i, b_i, 1) with a = (1, 1, -1, -1),
    b = (1, -1, 1, -1). Then J^-T J^-1 = 4 I once the 4th column is divided by L = h."""
    a, b = np.array([1, 1, -1, -1.0]), np.array([1, -1, 1, -1.0])
    pose = np.array([0.0, 0.0, -t, 0.0])
    B = h4_ball_joints(h, d, pose)
    u = -t * np.c_[a, b, np.ones(4)]  # u_i = B_i - A_i
    A = B - u  # on the plane z = 0
    Pl = A.copy()
    Ml = np.linalg.norm(u, axis=1)
    return (h, d, Pl, np.tile([0, 0, 1.0], (4, 1)), Ml), pose


def test_isotropy_on_a_hand_built_layout_and_not_on_the_chapter_one():
    g, pose = _isotropic_layout()
    Ji = hm.homogenised_inverse_jacobian(*g, pose, length=g[0])
    np.testing.assert_allclose(Ji.T @ Ji, 4 * np.eye(4), atol=1e-12)
    assert hm.condition_number(*g, pose, length=g[0]) == pytest.approx(1.0, abs=1e-12)
    assert hm.is_isotropic(*g, pose, length=g[0])
    L, k = hm.optimal_characteristic_length(*g, pose)
    assert L == pytest.approx(g[0], rel=1e-5) and k == pytest.approx(1.0, abs=1e-7)  # kink at the minimum
    assert not hm.is_isotropic(*g, pose)  # raw (L = 1): not isotropic
    # chapter geometry at the origin pose: not isotropic for any characteristic length
    L, k = hm.optimal_characteristic_length(*G, O)
    assert k > 2.0 and not hm.is_isotropic(*G, O, length="optimal")
    for dL in (0.9, 1.1):
        assert hm.condition_number(*G, O, length=L * dL) > k


def test_minimum_condition_number_search_is_consistent():
    k, pose, L = hm.minimum_condition_number(*G, n_starts=2, seed=1)
    assert 1.0 < k < hm.condition_number(*G, O, length=H)
    assert hm.condition_number(*G, pose, length=L) == pytest.approx(k, rel=1e-9)
    # J^-1 does not depend on z for rails along +z (the IK shifts all actuators with z)
    np.testing.assert_allclose(hm.inverse_jacobian(*G, pose + [0, 0, 17.0, 0]), hm.inverse_jacobian(*G, pose), atol=1e-12)


def test_dexterity_batch_and_unreachable():
    poses = np.array([O, [3.0, -2.0, -50.0, 0.7], [500.0, 0, 0, 0]])
    k = hm.condition_number(*G, poses)
    assert k.shape == (3,) and np.isnan(k[2])
    assert k[0] == pytest.approx(hm.condition_number(*G, O))
