"""Product implementations that replace run-time uses of the numpy oracles.

Checked against the oracles (``reference.*``), scipy.spatial.transform.Rotation, finite
differences, closed-form profiles and exact sympy algebra; none of these shares code with
the functions under test.
"""

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import parakin as pk
from parakin import geometry as geo
from parakin.cable.lsm import lsm_system
from parakin.errors import ConvergenceError, InputError, ShapeError
from parakin.h4.fk_chapter import (CHAPTER_POSE_33, CHAPTER_SECOND_POSE_PRINTED, chapter_second_solution,
                                   fk_polynomial_chapter)
from parakin.motion import profiles as prof

try:
    from reference import cable_singularity as ref_cs
    from reference import h4_architecture as ref_arch
    from reference import h4_fk as ref_fk
    from reference import kinematics as ref_kin
    from reference import trajectory as ref_traj
except ImportError:
    from parakin.reference import cable_singularity as ref_cs
    from parakin.reference import h4_architecture as ref_arch
    from parakin.reference import h4_fk as ref_fk
    from parakin.reference import kinematics as ref_kin
    from parakin.reference import trajectory as ref_traj

angle = st.floats(-3.1, 3.1)
vec3 = st.tuples(st.floats(-3.0, 3.0), st.floats(-3.0, 3.0), st.floats(-3.0, 3.0))


def scipy_R(angles):
    """R = Rz(a) Ry(b) Rx(c): scipy's intrinsic 'ZYX'."""
    return Rotation.from_euler("ZYX", np.atleast_2d(angles)).as_matrix()


def random_rotvecs(n, seed, max_angle=np.pi):
    rng = np.random.default_rng(seed)
    ax = rng.normal(size=(n, 3))
    ax /= np.linalg.norm(ax, axis=1, keepdims=True)
    return ax * rng.uniform(0.0, max_angle, (n, 1))


# ==================================================================================== geometry
@given(angle, st.floats(-1.5, 1.5), angle)
def test_rotation_zyx_matches_scipy_and_oracle(a, b, c):
    R = geo.rotation_zyx(a, b, c)
    np.testing.assert_allclose(R, scipy_R([a, b, c])[0], atol=1e-15)
    np.testing.assert_allclose(R, ref_kin.rotation_zyx(a, b, c), atol=1e-15)


def test_rotation_zyx_batched_and_pose_to_rotation():
    rng = np.random.default_rng(3)
    ang = rng.uniform(-3, 3, (4, 5, 3))
    R = geo.rotation_zyx(ang[..., 0], ang[..., 1], ang[..., 2])
    assert R.shape == (4, 5, 3, 3)
    np.testing.assert_allclose(R.reshape(-1, 3, 3), scipy_R(ang.reshape(-1, 3)), atol=1e-15)
    poses = np.concatenate([rng.normal(size=(4, 5, 3)), ang], -1)
    np.testing.assert_array_equal(geo.pose_to_rotation(poses), R)
    np.testing.assert_allclose(geo.pose_to_rotation(poses), ref_traj.pose_to_rotation(poses), atol=1e-15)
    # broadcasting of the three angles
    assert geo.rotation_zyx(np.zeros(7), 0.3, 0.0).shape == (7, 3, 3)


@given(angle, st.floats(-1.55, 1.55), angle)
def test_rotation_to_zyx_inverts_rotation_zyx(a, b, c):
    R = scipy_R([a, b, c])[0]
    ang = geo.rotation_to_zyx(R)
    np.testing.assert_allclose(ang, [a, b, c], atol=1e-11)
    np.testing.assert_allclose(ang, ref_traj.rotation_to_zyx(R), atol=1e-12)


@pytest.mark.parametrize("beta", [np.pi / 2, -np.pi / 2])
def test_rotation_to_zyx_gimbal_lock_rule(beta):
    for a, c in [(0.3, -0.5), (2.0, 1.0), (-2.5, 0.7)]:
        R = scipy_R([a, beta, c])[0]
        ang = geo.rotation_to_zyx(R)
        assert ang[2] == 0.0 and ang[1] == beta
        np.testing.assert_allclose(scipy_R(ang)[0], R, atol=1e-14)
        np.testing.assert_allclose(ang, ref_traj.rotation_to_zyx(R), atol=1e-14)


def test_rotvec_maps_match_scipy_over_all_angles():
    r = random_rotvecs(2000, 0)
    R = geo.rotvec_to_matrix(r)
    np.testing.assert_allclose(R, Rotation.from_rotvec(r).as_matrix(), atol=2e-15)
    np.testing.assert_allclose(geo.matrix_to_rotvec(R), r, atol=3e-15)
    np.testing.assert_allclose(geo.matrix_to_rotvec(R), Rotation.from_matrix(R).as_rotvec(), atol=3e-15)
    ok = np.linalg.norm(r, axis=1) < np.pi - 1e-3  # the oracle's logarithm is inexact near a half turn
    np.testing.assert_allclose(geo.matrix_to_rotvec(R[ok]), ref_traj.matrix_to_rotvec(R[ok]), atol=1e-9)
    assert R.shape == (2000, 3, 3) and geo.matrix_to_rotvec(R.reshape(40, 50, 3, 3)).shape == (40, 50, 3)


@pytest.mark.parametrize("angle_", [0.0, 1e-300, 1e-12, 1e-8, 1e-5, 1e-3, 1e-2, 0.05, 0.2, 0.5])
def test_rotvec_maps_small_angles(angle_):
    r = random_rotvecs(200, 1, 1.0)
    r = r / np.linalg.norm(r, axis=1, keepdims=True) * angle_
    R = geo.rotvec_to_matrix(r)
    np.testing.assert_allclose(R, Rotation.from_rotvec(r).as_matrix(), atol=1e-16)
    # relative accuracy of the logarithm, also far below the identity's rounding
    phi = geo.matrix_to_rotvec(Rotation.from_rotvec(r).as_matrix())
    np.testing.assert_allclose(phi, r, rtol=1e-9 if angle_ < 1e-8 else 1e-13, atol=1e-22)


def test_matrix_to_rotvec_relative_accuracy_sweep():
    th = np.geomspace(1e-9, 3.0, 4001)
    r = random_rotvecs(th.size, 6, 1.0)
    r = r / np.linalg.norm(r, axis=1, keepdims=True) * th[:, None]
    phi = geo.matrix_to_rotvec(Rotation.from_rotvec(r).as_matrix())
    err = np.linalg.norm(phi - r, axis=1) / th
    assert np.max(err) < 2e-14


@pytest.mark.parametrize("eps", [1e-14, 1e-12, 1e-9, 1e-7, 1e-5, 1e-3])
def test_matrix_to_rotvec_near_half_turn(eps):
    r = random_rotvecs(500, 2, 1.0)
    r = r / np.linalg.norm(r, axis=1, keepdims=True) * (np.pi - eps)
    phi = geo.matrix_to_rotvec(Rotation.from_rotvec(r).as_matrix())
    np.testing.assert_allclose(phi, r, atol=2e-15)


def test_matrix_to_rotvec_exact_half_turn():
    for axis in [(1, 0, 0), (0, -1, 0), (0, 0, 1), (1, -2, 2), (-3, 1, 0.5)]:
        n = np.array(axis, float) / np.linalg.norm(axis)
        R = 2 * np.outer(n, n) - np.eye(3)  # rotation by pi about n
        phi = geo.matrix_to_rotvec(R)
        assert abs(np.linalg.norm(phi) - np.pi) < 1e-15
        np.testing.assert_allclose(np.abs(phi), np.pi * np.abs(n), atol=1e-15)
        assert phi[np.argmax(np.abs(phi))] > 0  # documented sign choice
        np.testing.assert_allclose(geo.rotvec_to_matrix(phi), R, atol=1e-15)


@given(vec3, vec3)
def test_skew_is_the_cross_product(v, w):
    np.testing.assert_allclose(geo.skew(np.array(v)) @ np.array(w), np.cross(v, w), atol=1e-14)
    S = geo.skew(np.array([v, w]))
    assert S.shape == (2, 3, 3)
    np.testing.assert_array_equal(S, -np.swapaxes(S, -1, -2))


@given(st.lists(st.floats(-5, 5), min_size=6, max_size=6), st.lists(st.floats(-5, 5), min_size=6, max_size=6))
def test_pose_error_matches_oracle_and_definition(a, b):
    a, b = np.array(a), np.array(b)
    a[4], b[4] = np.clip(a[4], -1.5, 1.5), np.clip(b[4], -1.5, 1.5)
    err = geo.pose_error(a, b)
    ref = ref_traj.pose_error(a, b)
    np.testing.assert_allclose(err[:3], a[:3] - b[:3], atol=1e-15)
    Ra, Rb = scipy_R(a[3:])[0], scipy_R(b[3:])[0]
    # R_a = exp([phi]x) R_b with phi from scipy's own exponential map
    np.testing.assert_allclose(Rotation.from_rotvec(err[3:]).as_matrix() @ Rb, Ra, atol=1e-13)
    assert np.linalg.norm(err[3:]) <= np.pi + 1e-15
    if np.linalg.norm(ref[3:]) < np.pi - 1e-4:  # the oracle's logarithm is inexact at a half turn
        np.testing.assert_allclose(err, ref, atol=1e-9)


def test_pose_error_batched_broadcast():
    rng = np.random.default_rng(5)
    A = rng.normal(size=(3, 4, 6))
    b = rng.normal(size=6)
    E = geo.pose_error(A, b)
    assert E.shape == (3, 4, 6)
    np.testing.assert_allclose(E, ref_traj.pose_error(A, b), atol=1e-9)
    np.testing.assert_allclose(geo.pose_error(b, b), np.zeros(6), atol=1e-15)


def test_geometry_shape_errors():
    with pytest.raises(ShapeError):
        geo.pose_to_rotation(np.zeros(5))
    with pytest.raises(ShapeError):
        geo.matrix_to_rotvec(np.eye(2))
    with pytest.raises(ShapeError):
        geo.rotvec_to_matrix(np.zeros((3, 2)))
    with pytest.raises(ShapeError):
        geo.skew(1.0)
    with pytest.raises(ShapeError):
        geo.pose_error(np.zeros(6), np.zeros(4))


# ==================================================================================== profiles
def _compare_p2p(a, b):
    for f in ("times", "poses", "pose_rates", "pose_accels", "rates"):
        x, y = getattr(a, f), getattr(b, f)
        assert x.shape == y.shape, f
        np.testing.assert_allclose(x, y, rtol=1e-9, atol=1e-9 * max(1.0, np.max(np.abs(y))), err_msg=f)
    assert a.duration == pytest.approx(b.duration, rel=1e-12)
    np.testing.assert_allclose(a.profile.durations, b.profile.durations, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(a.profile.jerks, b.profile.jerks, rtol=1e-10)
    np.testing.assert_allclose(a.profile.accel0, b.profile.accel0, rtol=1e-10, atol=1e-12)


@given(
    st.sampled_from([4, 6]),
    st.integers(0, 2**31 - 1),
    st.floats(0.05, 3.0),
    st.floats(0.05, 3.0),
    st.one_of(st.none(), st.floats(0.05, 20.0)),
    st.floats(0.01, 0.5),
)
def test_point_to_point_matches_oracle(k, seed, vmax, amax, jmax, dt):
    rng = np.random.default_rng(seed)
    q0 = rng.normal(size=k)
    q1 = q0 + rng.normal(size=k) * rng.uniform(0.01, 3.0)
    if k == 6:
        q0[3:] *= 0.3
        q1[3:] *= 0.3
    vm = vmax * rng.uniform(0.5, 1.5, k)
    am = amax * rng.uniform(0.5, 1.5, k)
    jm = None if jmax is None else jmax * rng.uniform(0.5, 1.5, k)
    a = prof.point_to_point(q0, q1, vm, am, dt, jm)
    b = ref_traj.point_to_point(q0, q1, vm, am, dt, jm)
    _compare_p2p(a, b)


def test_point_to_point_at_rest_and_one_coordinate_still():
    q = np.array([1.0, 2.0, 3.0, 0.1])
    _compare_p2p(prof.point_to_point(q, q, 1.0, 1.0, 0.1), ref_traj.point_to_point(q, q, 1.0, 1.0, 0.1))
    q1 = q + np.array([0.0, 0.5, 0.0, 0.0])
    _compare_p2p(prof.point_to_point(q, q1, 1.0, 1.0, 0.1, 5.0), ref_traj.point_to_point(q, q1, 1.0, 1.0, 0.1, 5.0))


@pytest.mark.parametrize("h,v,a,expected", [
    (4.0, 1.0, 1.0, 4.0 / 1.0 + 1.0 / 1.0),  # trapezoid: T = h/v + v/a
    (0.25, 1.0, 1.0, 2 * np.sqrt(0.25 / 1.0)),  # triangle: T = 2 sqrt(h/a)
    (9.0, 2.0, 0.5, 9.0 / 2.0 + 2.0 / 0.5),  # h = 9 >= v^2/a = 8: trapezoid
])
def test_trapezoid_minimum_time_closed_form(h, v, a, expected):
    r = prof.point_to_point(np.zeros(1), np.array([h]), v, a, 0.01)
    assert r.duration == pytest.approx(expected, rel=1e-14)
    assert r.poses[-1, 0] == pytest.approx(h, rel=1e-14) and r.times[-1] == pytest.approx(expected, rel=1e-14)


@pytest.mark.parametrize("h,v,a,j,expected", [
    # v, a reached: T = h/v + a/j + v/a
    (10.0, 1.0, 1.0, 10.0, 10.0 + 0.1 + 1.0),
    # a not reached (v j < a^2): T = h/v + 2 sqrt(v/j)
    (10.0, 1.0, 5.0, 1.0, 10.0 + 2.0),
    # neither v nor a reached: T = 4 (h / (2 j))^(1/3)
    (0.002, 10.0, 10.0, 1.0, 4 * (0.001) ** (1 / 3)),
    # v not reached, a reached: v_peak solves v^2/a + v a/j = h, T = 2 (a/j + v/a)
    (1.0, 10.0, 1.0, 10.0, 2 * (0.1 + (0.5 * (-0.1 + np.sqrt(0.01 + 4.0))) / 1.0)),
])
def test_double_s_minimum_time_closed_form(h, v, a, j, expected):
    r = prof.point_to_point(np.zeros(1), np.array([h]), v, a, 0.001, j)
    assert r.duration == pytest.approx(expected, rel=1e-12)


@given(st.integers(0, 2**31 - 1), st.booleans())
def test_point_to_point_respects_limits_and_rests(seed, jerk):
    rng = np.random.default_rng(seed)
    q0, q1 = rng.normal(size=6) * 0.5, rng.normal(size=6) * 0.5
    vm, am, jm = rng.uniform(0.1, 2, 6), rng.uniform(0.1, 2, 6), rng.uniform(0.5, 10, 6)
    r = prof.point_to_point(q0, q1, vm, am, 0.01, jm if jerk else None)
    t = np.linspace(0, r.duration, 4001)
    s, sd, sdd = r.profile.evaluate(t)
    dq = np.abs(q1 - q0)
    assert np.all(np.outer(np.abs(sd), dq) <= vm * (1 + 1e-9))
    assert np.all(np.outer(np.abs(sdd), dq) <= am * (1 + 1e-9))
    assert s[0] == 0.0 and s[-1] == 1.0 and sd[0] == 0.0 and sd[-1] == 0.0
    np.testing.assert_allclose(r.poses[0], q0, atol=0)
    np.testing.assert_allclose(r.poses[-1], q1, atol=1e-12)
    # minimum time: a limit that is not reached leaves no phase at that limit
    v_sat = np.max(np.outer(np.abs(sd), dq) / vm) > 1 - 1e-6
    a_sat = np.max(np.outer(np.abs(sdd), dq) / am) > 1 - 1e-6
    d = r.profile.durations
    if jerk:
        np.testing.assert_allclose(np.max(np.outer(np.abs(r.profile.jerks), dq) / jm), 1.0, rtol=1e-12)
        assert v_sat or d[3] == 0.0
        assert a_sat or (d[1] == 0.0 and d[5] == 0.0)
    else:
        assert a_sat and (v_sat or d[1] == 0.0)
    # s, sdot, sddot are consistent: finite differences
    step = 1e-6
    tm = np.linspace(0.01, r.duration - 0.01, 37) * 0.999 + 1e-4
    sp_, sdp, _ = r.profile.evaluate(tm + step)
    sm_, sdm, _ = r.profile.evaluate(tm - step)
    _, sd0, sdd0 = r.profile.evaluate(tm)
    np.testing.assert_allclose((sp_ - sm_) / (2 * step), sd0, atol=1e-7)
    if jerk:  # trapezoid acceleration jumps: differentiate velocity only where smooth
        np.testing.assert_allclose((sdp - sdm) / (2 * step), sdd0, atol=1e-5 * max(1.0, np.max(np.abs(sdd0))))


def test_point_to_point_rates_are_world_angular_velocity():
    q0 = np.array([0.0, 0.0, -150.0, 0.1, -0.2, 0.3])
    q1 = np.array([1.0, -2.0, -149.0, 0.6, 0.3, -0.4])
    r = prof.point_to_point(q0, q1, 0.5, 0.2, 0.05, 1.0)
    h = 1e-5
    tt = r.times[1:-1:7]
    ang = lambda t: q0[3:] + (q1[3:] - q0[3:]) * r.profile.evaluate(t)[0][:, None]  # noqa: E731
    om = Rotation.from_matrix(scipy_R(ang(tt + h)) @ np.swapaxes(scipy_R(ang(tt - h)), -1, -2)).as_rotvec() / (2 * h)
    idx = np.searchsorted(r.times, tt)
    np.testing.assert_allclose(r.rates[idx, 3:], om, atol=1e-8)
    np.testing.assert_allclose(r.rates[:, :3], r.pose_rates[:, :3], atol=0)


def test_point_to_point_bad_input():
    with pytest.raises(InputError):
        prof.point_to_point(np.zeros(2), np.ones(2), 0.0, 1.0, 0.1)
    with pytest.raises(InputError):
        prof.point_to_point(np.zeros(2), np.ones(2), 1.0, 1.0, 0.1, jmax=-1.0)
    with pytest.raises(InputError):
        prof.point_to_point(np.zeros(2), np.ones(2), 1.0, 1.0, 0.0)
    with pytest.raises(ShapeError):
        prof.point_to_point(np.zeros(2), np.ones(3), 1.0, 1.0, 0.1)


def test_fast_2001_twist_matches_oracle_and_finite_differences():
    t = np.linspace(0.0, 200.0, 21)
    tw = prof.fast_2001_twist(t)
    assert tw.shape == (21, 6) and prof.fast_2001_twist(3.0).shape == (6,)
    np.testing.assert_allclose(tw, ref_traj.fast_2001_twist(t), atol=1e-16)
    h = 1e-2
    pp, pm = pk.fast_2001_trajectory(t + h), pk.fast_2001_trajectory(t - h)
    om = Rotation.from_matrix(scipy_R(pp[:, 3:]) @ np.swapaxes(scipy_R(pm[:, 3:]), -1, -2)).as_rotvec() / (2 * h)
    np.testing.assert_allclose(tw[:, 3:], om, rtol=1e-8, atol=1e-14)
    np.testing.assert_allclose(tw[:, :3], (pp[:, :3] - pm[:, :3]) / (2 * h), atol=1e-12)
    # Eq. (8) at t = 0 in the paper's z-down frame: T omega = (0.00075, 0.00075, 0.00075)
    np.testing.assert_allclose(np.diag([1.0, -1.0, -1.0]) @ tw[0, 3:], [0.00075] * 3, atol=1e-18)


def test_angular_velocity_exact_for_constant_rate_and_close_for_fast():
    w0 = np.array([0.3, -0.2, 0.5])
    R0 = scipy_R([0.4, 0.1, -0.7])[0]
    t = np.cumsum(np.r_[0.0, np.random.default_rng(9).uniform(0.05, 0.2, 40)])  # non-uniform steps
    R = Rotation.from_rotvec(np.outer(t, w0)).as_matrix() @ R0
    np.testing.assert_allclose(prof.angular_velocity(t, R), np.tile(w0, (t.size, 1)), atol=1e-13)
    tf = np.linspace(0.0, 200.0, 201)
    Rf = scipy_R(pk.fast_2001_trajectory(tf)[:, 3:])
    om = prof.angular_velocity(tf, Rf)
    np.testing.assert_allclose(om[1:-1], prof.fast_2001_twist(tf)[1:-1, 3:], rtol=1e-6)
    np.testing.assert_allclose(om[[0, -1]], prof.fast_2001_twist(tf)[[0, -1], 3:], rtol=1e-3)  # one-sided
    assert prof.angular_velocity(t[:2], R[:2]).shape == (2, 3)
    with pytest.raises(ShapeError):
        prof.angular_velocity(t[:1], R[:1])


# ==================================================================================== LSM
def _fast():
    cr = pk.CableRobot.fast_2001()
    return cr, np.asarray(cr.base), np.asarray(cr.platform)


def _random_poses(n, seed):
    rng = np.random.default_rng(seed)
    P = pk.fast_2001_trajectory(rng.uniform(0, 200, n))
    return P + rng.normal(size=(n, 6)) * [8, 8, 8, 0.25, 0.25, 0.25]


@pytest.mark.parametrize("frame", ["rpy", "plane"])
def test_lsm_matches_oracle(frame):
    cr, base, plat = _fast()
    P = np.concatenate([pk.fast_2001_trajectory(np.linspace(0, 200, 5)), _random_poses(40, 11)])
    a, b = lsm_system(base, plat, P, frame), ref_cs.lsm_system(base, plat, P, frame)
    for f in ("J1", "J2", "J21", "J22", "J23", "q", "k", "e", "g", "h", "lengths", "n1", "s1", "r1"):
        x, y = getattr(a, f), getattr(b, f)
        assert x.shape == y.shape, f
        scale = np.max(np.abs(y), axis=tuple(range(1, y.ndim)), keepdims=True)
        np.testing.assert_allclose(x / scale, y / scale, atol=1e-11, err_msg=f)
    # the eliminated block is rounding for both
    scale = np.max(np.abs(a.J21), axis=(1, 2))
    assert np.all(np.max(np.abs(a.lower_left), axis=(1, 2)) < 1e-11 * scale)


@given(st.integers(0, 2**31 - 1), st.sampled_from(["rpy", "plane"]))
def test_lsm_structure_and_jacobian(seed, frame):
    cr, base, plat = _fast()
    P = _random_poses(1, seed)[0]
    s = lsm_system(base, plat, P, frame)
    L = cr.ik(P)
    np.testing.assert_allclose(s.lengths, L, rtol=1e-13)
    # J1 lower triangular with the lengths on the diagonal (Eq. 38)
    np.testing.assert_array_equal(np.triu(s.J1, 1), 0.0)
    np.testing.assert_allclose(np.diag(s.J1), L, rtol=1e-14)
    # J1^-1 J2 is the standard Jacobian (Rust), det J2 = prod(l) det J (Eq. 39)
    J = cr.jacobian(P)
    np.testing.assert_allclose(np.linalg.solve(s.J1, s.J2), J, atol=1e-9 * np.max(np.abs(J)))
    assert np.linalg.det(s.J2) == pytest.approx(np.prod(L) * np.linalg.det(J), rel=1e-8)
    assert np.max(np.abs(s.lower_left)) < 1e-11 * np.max(np.abs(s.J21))
    # the leg frame is orthonormal and right-handed, r1 along cable 0
    F = np.stack([s.n1, s.s1, s.r1], -1)
    np.testing.assert_allclose(F.T @ F, np.eye(3), atol=1e-14)
    assert np.linalg.det(F) == pytest.approx(1.0, abs=1e-14)
    l0 = P[:3] + scipy_R(P[3:])[0] @ plat[0] - base[0]
    np.testing.assert_allclose(s.r1, l0 / np.linalg.norm(l0), atol=1e-15)
    np.testing.assert_allclose(s.e * s.e + s.g * s.g + s.h * s.h, L * L, rtol=1e-12)


def test_lsm_rpy_frame_is_eq17_euler_frame():
    # R_1 = Rz(alpha_1) Ry(beta_1) Rx(gamma_1), alpha_1 = atan2(A_1y, A_1x): solve beta, gamma
    # from r_1 by least squares in scipy and compare the first two columns
    from scipy.optimize import least_squares

    cr, base, plat = _fast()
    a1 = np.arctan2(base[0, 1], base[0, 0])
    for P in _random_poses(5, 21):
        s = lsm_system(base, plat, P, "rpy")
        sol = least_squares(lambda x: scipy_R([a1, x[0], x[1]])[0][:, 2] - s.r1, [0.0, 0.0], xtol=1e-15, ftol=1e-15)
        R1 = scipy_R([a1, sol.x[0], sol.x[1]])[0]
        np.testing.assert_allclose(R1[:, 0], s.n1, atol=1e-9)
        np.testing.assert_allclose(R1[:, 1], s.s1, atol=1e-9)


def test_lsm_plane_frame_lies_in_plane_o_a1_b1():
    cr, base, plat = _fast()
    for P in _random_poses(5, 22):
        s = lsm_system(base, plat, P, "plane")
        normal = np.cross(base[0], s.r1)  # normal of the plane through O, A_1 and along r_1
        assert abs(np.dot(s.n1, normal)) < 1e-12 * np.linalg.norm(normal)
        assert np.dot(s.n1, base[0]) > 0  # outward


def test_lsm_velocity_system_by_finite_differences():
    cr, base, plat = _fast()
    rng = np.random.default_rng(4)
    for P in _random_poses(4, 23):
        v, w = rng.normal(size=3), rng.normal(size=3) * 0.05
        R0 = scipy_R(P[3:])[0]

        def lengths(t):
            R = Rotation.from_rotvec(t * w).as_matrix() @ R0
            return np.linalg.norm(P[:3] + t * v + plat @ R.T - base, axis=1)

        h = 1e-4
        ldot = (lengths(h) - lengths(-h)) / (2 * h)
        s = lsm_system(base, plat, P)
        lhs, rhs = s.J1 @ ldot, s.J2 @ np.r_[v, w]
        np.testing.assert_allclose(lhs, rhs, atol=1e-6 * np.max(np.abs(rhs)))


def test_lsm_frames_agree_on_invariants_and_batch_shapes():
    cr, base, plat = _fast()
    P = _random_poses(12, 24).reshape(3, 4, 6)
    a, b = lsm_system(base, plat, P, "rpy"), lsm_system(base, plat, P, "plane")
    assert a.J1.shape == (3, 4, 6, 6) and a.q.shape == (3, 4, 7) and a.k.shape == (3, 4, 4)
    np.testing.assert_allclose(np.linalg.solve(a.J1, a.J2), np.linalg.solve(b.J1, b.J2), atol=1e-9)
    np.testing.assert_allclose(np.linalg.det(a.J2), np.linalg.det(b.J2), rtol=1e-8)
    assert not np.allclose(a.J2, b.J2)  # the frames do differ


def test_lsm_bad_input():
    cr, base, plat = _fast()
    with pytest.raises(InputError):
        lsm_system(base, plat, np.zeros(6) + [0, 0, -150, 0, 0, 0], frame="xyz")
    with pytest.raises(ShapeError):
        lsm_system(base[:5], plat[:5], np.array([0, 0, -150.0, 0, 0, 0]))
    with pytest.raises(ShapeError):
        lsm_system(base, plat, np.zeros(5))


# ==================================================================================== H4 chapter FK
def _h4():
    h = pk.H4.chapter_example()
    return h, (h.h, h.d, np.asarray(h.rail_origins), np.asarray(h.rod_lengths))


def _qs():
    h, _ = _h4()
    rng = np.random.default_rng(8)
    poses = np.array([CHAPTER_POSE_33, [0.0, 0.0, -42.0, 0.0], [3.0, 4.0, -35.0, -0.8], [-6.0, 2.0, -40.0, 1.2]])
    return [np.asarray(h.ik(p)) for p in poses] + [rng.normal(size=4) * 6 for _ in range(4)]


@pytest.mark.parametrize("theta0", [0.0, 0.9, -2.0])
def test_fk_chapter_matches_oracle(theta0):
    h, (hh, dd, P, M) = _h4()
    for q in _qs():
        a = fk_polynomial_chapter(hh, dd, P, M, q, None, theta0)
        b = ref_fk.fk_polynomial_chapter(hh, dd, P, M, q, None, theta0)
        assert a.shape == (13,)
        np.testing.assert_allclose(a, b, atol=1e-11 * np.max(np.abs(b)))
        raw = fk_polynomial_chapter(hh, dd, P, M, q, None, theta0, reduced=False)
        raw_ref = ref_fk.fk_polynomial_chapter(hh, dd, P, M, q, None, theta0, reduced=False)
        assert raw.shape == (37,)
        np.testing.assert_allclose(raw, raw_ref, atol=1e-8 * np.max(np.abs(raw_ref)))  # the oracle's cancels


def test_fk_chapter_general_geometry_matches_oracle():
    rng = np.random.default_rng(12)
    for _ in range(5):
        hh, dd = rng.uniform(3, 9, 2)
        P = np.c_[rng.uniform(-60, 60, (4, 2)), rng.uniform(-2, 2, 4)]
        M = rng.uniform(50, 80, 4)
        q = rng.uniform(-10, 10, 4)
        a = fk_polynomial_chapter(hh, dd, P, M, q, None, 0.3)
        b = ref_fk.fk_polynomial_chapter(hh, dd, P, M, q, None, 0.3)
        np.testing.assert_allclose(a, b, atol=1e-11 * np.max(np.abs(b)))


def test_fk_chapter_batched_and_rail_dirs():
    h, (hh, dd, P, M) = _h4()
    Q = np.stack(_qs())
    out = fk_polynomial_chapter(hh, dd, P, M, Q)
    assert out.shape == (len(Q), 13)
    np.testing.assert_allclose(out[2], fk_polynomial_chapter(hh, dd, P, M, Q[2]), rtol=1e-13, atol=0)
    np.testing.assert_allclose(fk_polynomial_chapter(hh, dd, P, M, Q.reshape(2, 4, 4)).reshape(-1, 13), out)
    np.testing.assert_allclose(fk_polynomial_chapter(hh, dd, P[:, :2], M, Q), out)
    Z = np.array([[0.1, 0.0, 1.0], [0.0, 0.2, 1.0], [0.0, 0.0, 2.0], [-0.1, 0.1, 1.0]])
    np.testing.assert_allclose(fk_polynomial_chapter(hh, dd, P, M, Q[0], Z),
                               ref_fk.fk_polynomial_chapter(hh, dd, P, M, Q[0], Z), rtol=0,
                               atol=1e-11 * np.max(np.abs(ref_fk.fk_polynomial_chapter(hh, dd, P, M, Q[0], Z))))


def test_fk_chapter_exact_against_sympy():
    """Eqs. (15)-(30) evaluated literally in exact rational arithmetic, times
    (1+T^2)^2 Delta_0T^4, cancelled to a polynomial (M enters only squared)."""
    T = sp.symbols("T")
    K = sp.QQ.frac_field(T)  # exact rational functions of T, kept in lowest terms
    T = K.gens[0]
    hh, dd = K(6), K(6)
    P = [(-48, -48), (-48, 48), (6, 48), (48, -6)]
    M2 = [3 * 42**2, 3 * 42**2 + 150, 2 * 42**2, 2 * 42**2 - 70]  # distinct rods: each M_i in its place
    qs = [sp.Rational(13, 1), sp.Rational(-15, 2), sp.Rational(39, 4), sp.Rational(63, 4)]
    q = [K(x) for x in qs]
    E1, E2 = (-1, -1, 1, 1), (-1, 1, 1, -1)
    c, s = (1 - T**2) / (1 + T**2), 2 * T / (1 + T**2)
    At, Bt, Ct, Dt = [], [], [], []
    for i in range(4):
        Pi, Qi = hh * E1[i], dd * E2[i]
        a, b = K(P[i][0]), K(P[i][1])
        At.append(2 * (Pi * c - a))
        Bt.append(2 * (Pi * s + Qi - b))
        Ct.append(-2 * q[i])
        Dt.append(a**2 + b**2 + q[i] ** 2 - 2 * Pi * (a * c + b * s - Qi * s) - 2 * Qi * b + Pi**2 + Qi**2 - M2[i])
    d23 = [At[1] - At[2], Bt[1] - Bt[2], Ct[1] - Ct[2], Dt[1] - Dt[2]]
    d24 = [At[1] - At[3], Bt[1] - Bt[3], Ct[1] - Ct[3], Dt[1] - Dt[3]]
    D0 = d23[0] * d24[1] - d24[0] * d23[1]
    e1 = (d23[1] * d24[2] - d24[1] * d23[2]) / D0
    e2 = (d23[1] * d24[3] - d24[1] * d23[3]) / D0
    e3 = (d24[0] * d23[2] - d23[0] * d24[2]) / D0
    e4 = (d24[0] * d23[3] - d23[0] * d24[3]) / D0
    l0 = e1**2 + e3**2 + 1
    l1 = 2 * e1 * e2 + 2 * e3 * e4 + At[1] * e1 + Bt[1] * e3 + Ct[1]
    l2 = e2**2 + e4**2 + At[1] * e2 + Bt[1] * e4 + Dt[1]
    l1p = 2 * e1 * e2 + 2 * e3 * e4 + At[0] * e1 + Bt[0] * e3 + Ct[0]
    l2p = e2**2 + e4**2 + At[0] * e2 + Bt[0] * e4 + Dt[0]
    eq30 = l0 * ((l1 - l1p) * (l1 * l2p - l1p * l2) + l0 * (l2 - l2p) ** 2)
    p = eq30 * (1 + T**2) ** 2 * ((1 + T**2) * D0) ** 4
    assert p.denom == 1  # a polynomial after cancellation
    exact = np.array([float(x) for x in p.numer.to_dense()])
    assert exact.size == 13
    ours = fk_polynomial_chapter(6.0, 6.0, np.array(P, float), np.sqrt(np.array(M2, float)), np.array(qs, float))
    np.testing.assert_allclose(ours, exact, rtol=0, atol=1e-13 * np.max(np.abs(exact)))


def test_fk_chapter_roots_contain_every_assembly_mode():
    h, (hh, dd, P, M) = _h4()
    for q in _qs()[:4]:
        p = fk_polynomial_chapter(hh, dd, P, M, q)
        fk = h.fk(q)
        if fk.count == 0:
            continue
        Tm = np.tan(np.asarray(fk.poses)[:, 3] / 2)
        vals = np.abs(np.polyval(p, Tm)) / (np.max(np.abs(p)) * np.maximum(1.0, np.abs(Tm)) ** 12)
        assert np.all(vals < 1e-10)
        # the chapter's polynomial = direct (Rust) x quartic without real roots
        direct = np.asarray(h.fk_polynomial(q, method="direct"))
        quo, rem = np.polydiv(p / np.max(np.abs(p)), direct / np.max(np.abs(direct)))
        assert quo.size == 5 and np.max(np.abs(rem)) < 1e-9 * np.max(np.abs(quo))
        assert np.all(np.abs(np.roots(quo).imag) > 1e-3)


def test_fk_chapter_bad_input():
    h, (hh, dd, P, M) = _h4()
    with pytest.raises(ShapeError):
        fk_polynomial_chapter(hh, dd, P, M, np.zeros(3))
    with pytest.raises(ShapeError):
        fk_polynomial_chapter(hh, dd, P[:3], M, np.zeros(4))
    # Delta_0 = 0 for every theta when the rail of chain 4 sits 2d below that of chain 3:
    # then C_3 - C_2 and C_4 - C_2 have the same horizontal part for every theta
    P0 = P.copy()
    P0[3] = P0[2] - [0.0, 2 * dd, 0.0]
    with pytest.raises(ValueError, match="Delta_0"):
        fk_polynomial_chapter(hh, dd, P0, M, np.zeros(4))
    P0[3, 0] += 1.0  # one unit off: the route exists again
    assert np.all(np.isfinite(fk_polynomial_chapter(hh, dd, P0, M, np.zeros(4))))


def test_chapter_second_solution():
    h, _ = _h4()
    pose2, q = chapter_second_solution(h)
    pose_ref, q_ref = ref_arch.second_solution()
    np.testing.assert_allclose(q, q_ref, rtol=1e-13)
    np.testing.assert_allclose(pose2, pose_ref, atol=1e-9)
    # it is a closure solution for the same q, different from the Eq. (33) pose, near the print
    np.testing.assert_allclose(np.asarray(h.ik(pose2)), q, atol=1e-9)
    assert np.max(np.abs(pose2 - CHAPTER_POSE_33)) > 1.0
    np.testing.assert_allclose(pose2, CHAPTER_SECOND_POSE_PRINTED, atol=0.005)
    with pytest.raises(ConvergenceError):
        chapter_second_solution(h, tol=1e-6)
