"""Tests of reference.trajectory (Su et al. 2001 Eq. 8, rotations, point-to-point).

Oracles: scipy.spatial.transform.Rotation (independent rotation code), central finite
differences, closed-form minimum-time profiles, and the paper's Eq. (8) numbers.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from parakin import papers
from reference import trajectory as tr

T = np.diag([1.0, -1.0, -1.0])
EQ8 = np.array([1.0, 1.0, 0.5, 0.00075, 0.00075, 0.00075])  # Su et al. Eq. (8), cm/s and rad/s


def scipy_R(pose):
    """R = Rz(alpha) Ry(beta) Rx(gamma) = intrinsic 'ZYX' in scipy."""
    pose = np.atleast_2d(pose)
    return Rotation.from_euler("ZYX", pose[:, 3:6]).as_matrix()


def scipy_twist(fn, t, h=1e-3):
    pp, pm = np.atleast_2d(fn(t + h)), np.atleast_2d(fn(t - h))
    v = (pp[:, :3] - pm[:, :3]) / (2 * h)
    Rp, Rm = scipy_R(pp), scipy_R(pm)
    om = Rotation.from_matrix(Rp @ np.swapaxes(Rm, -1, -2)).as_rotvec() / (2 * h)
    return np.hstack([v, om])


# --------------------------------------------------------------------------------------
# FAST trajectory, Eq. (8)
# --------------------------------------------------------------------------------------
def test_trajectory_shapes_and_home():
    assert tr.fast_2001_trajectory(0.0).shape == (6,)
    assert tr.fast_2001_trajectory(np.linspace(0, 200, 7)).shape == (7, 6)
    np.testing.assert_allclose(tr.fast_2001_trajectory(0.0), [0, 0, -150, 0, 0, 0], atol=1e-15)


def test_trajectory_matches_definition_with_scipy_rotations():
    t = np.array([0.0, 37.0, 120.0, 200.0])
    poses = tr.fast_2001_trajectory(t)
    a = 0.00075 * t
    R_expected = T @ Rotation.from_euler("ZYX", np.stack([a, a, a], -1)).as_matrix() @ T
    np.testing.assert_allclose(scipy_R(poses), R_expected, atol=1e-14)
    np.testing.assert_allclose(poses[:, :3], np.array([0, 0, -150.0]) + np.outer(t, [0.01, -0.01, -0.005]), atol=1e-12)


def test_trajectory_angles_closed_form():
    # T Rz(a) T = Rz(-a), T Ry(a) T = Ry(-a), T Rx(a) T = Rx(a): angles (-a, -a, a)
    t = np.linspace(0.0, 200.0, 9)
    a = 0.00075 * t
    np.testing.assert_allclose(tr.fast_2001_trajectory(t)[:, 3:], np.stack([-a, -a, a], -1), atol=1e-14)


def test_eq8_linear_velocity_in_paper_frame():
    # Eq. (8): V = [1, 1, 0.5] cm/s in the paper's z-down frame, at every time
    for t in (0.0, 80.0, 200.0):
        tw = scipy_twist(tr.fast_2001_trajectory, t)[0]
        np.testing.assert_allclose(T @ tw[:3] * 100.0, EQ8[:3], rtol=1e-8)


def test_eq8_angular_velocity_at_t0_and_drift_later():
    tw0 = scipy_twist(tr.fast_2001_trajectory, 0.0, h=1e-2)[0]
    np.testing.assert_allclose(T @ tw0[3:], EQ8[3:], rtol=1e-6)
    # Euler rates != angular velocity away from t = 0: ~15 % at 200 s (documented)
    tw = scipy_twist(tr.fast_2001_trajectory, 200.0)[0]
    rel = np.linalg.norm(T @ tw[3:] - EQ8[3:]) / np.linalg.norm(EQ8[3:])
    assert 0.10 < rel < 0.20


def test_analytic_twist_matches_finite_differences():
    t = np.array([0.0, 50.0, 133.0, 200.0])
    np.testing.assert_allclose(tr.fast_2001_twist(t), scipy_twist(tr.fast_2001_trajectory, t), atol=1e-10)


# --------------------------------------------------------------------------------------
# rotations
# --------------------------------------------------------------------------------------
angles = st.floats(-np.pi + 1e-3, np.pi - 1e-3)
betas = st.floats(-np.pi / 2 + 1e-3, np.pi / 2 - 1e-3)


@settings(max_examples=60, deadline=None)
@given(angles, betas, angles)
def test_zyx_roundtrip_against_scipy(a, b, g):
    R = Rotation.from_euler("ZYX", [a, b, g]).as_matrix()
    ang = tr.rotation_to_zyx(R)
    np.testing.assert_allclose(ang, [a, b, g], atol=1e-8)
    np.testing.assert_allclose(tr.pose_to_rotation(np.r_[0, 0, 0, ang]), R, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(angles, angles, st.sampled_from([-1.0, 1.0]))
def test_gimbal_lock_reconstructs_rotation(a, g, s):
    R = Rotation.from_euler("ZYX", [a, s * np.pi / 2, g]).as_matrix()
    ang = tr.rotation_to_zyx(R)
    assert ang[2] == 0.0 and abs(ang[1] - s * np.pi / 2) < 1e-12
    np.testing.assert_allclose(Rotation.from_euler("ZYX", ang).as_matrix(), R, atol=1e-12)


def test_rotvec_exp_log_against_scipy():
    rng = np.random.default_rng(3)
    v = rng.normal(size=(50, 3))
    v = np.vstack([v, [[1e-9, 0, 0], [0, 2e-5, -1e-5], [0, 0, np.pi - 1e-9], [np.pi, 0, 0]]])
    np.testing.assert_allclose(tr.rotvec_to_matrix(v), Rotation.from_rotvec(v).as_matrix(), atol=1e-12)
    R = Rotation.from_rotvec(v).as_matrix()
    # log is unique for angles < pi; compare rotations (not vectors) at exactly pi
    np.testing.assert_allclose(Rotation.from_rotvec(tr.matrix_to_rotvec(R)).as_matrix(), R, atol=1e-9)
    ok = np.linalg.norm(v, axis=1) < np.pi - 1e-6
    wrapped = Rotation.from_rotvec(v[ok]).as_rotvec()
    np.testing.assert_allclose(tr.matrix_to_rotvec(R[ok]), wrapped, atol=1e-9)


def test_euler_rates_to_omega_finite_differences():
    rng = np.random.default_rng(7)
    for _ in range(5):
        ang = rng.uniform(-1, 1, 3)
        rates = rng.normal(size=3)
        h = 1e-6
        Rp = Rotation.from_euler("ZYX", ang + h * rates).as_matrix()
        Rm = Rotation.from_euler("ZYX", ang - h * rates).as_matrix()
        om_fd = Rotation.from_matrix(Rp @ Rm.T).as_rotvec() / (2 * h)
        np.testing.assert_allclose(tr.euler_rates_to_omega(ang, rates), om_fd, atol=1e-8)
        np.testing.assert_allclose(tr.omega_to_euler_rates(ang, om_fd), rates, atol=1e-7)


def test_pose_error_is_world_rotation_vector():
    pn = np.array([1.0, 2.0, 3.0, 0.3, -0.2, 0.1])
    phi = np.array([0.01, -0.02, 0.005])
    Ra = Rotation.from_rotvec(phi).as_matrix() @ scipy_R(pn)[0]
    pa = np.r_[pn[:3] + [0.1, 0, -0.2], Rotation.from_matrix(Ra).as_euler("ZYX")]
    np.testing.assert_allclose(tr.pose_error(pa, pn), np.r_[0.1, 0, -0.2, phi], atol=1e-12)


# --------------------------------------------------------------------------------------
# point to point
# --------------------------------------------------------------------------------------
def test_trapezoid_and_triangle_minimum_times():
    # single moving coordinate: trapezoid T = D/v + v/a when D >= v^2/a, else 2 sqrt(D/a)
    r = tr.point_to_point([0.0], [3.0], 0.5, 0.2, 0.001)
    assert r.duration == pytest.approx(3.0 / 0.5 + 0.5 / 0.2, rel=1e-12)
    r = tr.point_to_point([0.0], [1.0], 0.5, 0.2, 0.001)
    assert r.duration == pytest.approx(2 * np.sqrt(1.0 / 0.2), rel=1e-12)


def test_double_s_known_time_and_limits():
    # Biagiotti & Melchiorri: vmax*jmax >= amax^2 and cruise reached: T = h/v + a/j + v/a
    h, v, a, j = 10.0, 1.0, 1.0, 2.0
    r = tr.point_to_point([0.0], [h], v, a, 1e-3, jmax=j)
    assert r.duration == pytest.approx(h / v + a / j + v / a, rel=1e-12)
    s, sd, sdd = r.profile.evaluate(np.array([r.duration - 1e-9]))
    assert abs(s[0] - 1.0) < 1e-8 and abs(sd[0]) < 1e-7
    jerk = np.diff(r.pose_accels[:, 0]) / np.diff(r.times)
    assert np.max(np.abs(r.pose_rates)) <= v * (1 + 1e-9)
    assert np.max(np.abs(r.pose_accels)) <= a * (1 + 1e-9)
    assert np.max(np.abs(jerk)) <= j * (1 + 1e-6)


@settings(max_examples=40, deadline=None)
@given(
    st.floats(0.01, 50.0),
    st.floats(0.05, 3.0),
    st.floats(0.05, 3.0),
    st.one_of(st.none(), st.floats(0.05, 5.0)),
)
def test_profiles_reach_target_within_limits(h, v, a, j):
    prof = tr.trapezoid_profile(h, v, a) if j is None else tr.double_s_profile(h, v, a, j)
    T_ = prof.total_time
    tt = np.linspace(0.0, T_, 2001)
    s, sd, sdd = prof.evaluate(tt[:-1])
    s_end, sd_end, _ = prof.evaluate(np.array([T_ * (1 - 1e-12)]))
    assert abs(s_end[0] - 1.0) < 1e-8 and abs(sd_end[0]) * h < 1e-6 * max(1, v)
    assert np.all(np.diff(s) >= -1e-12)  # monotone
    assert np.max(sd) * h <= v * (1 + 1e-9)
    assert np.max(np.abs(sdd)) * h <= a * (1 + 1e-9)
    if j is None:
        expected = h / v + v / a if h >= v**2 / a else 2 * np.sqrt(h / a)
        assert T_ == pytest.approx(expected, rel=1e-12)


def test_point_to_point_synchronised_pose_and_rates():
    p0 = np.array([0.0, 0.0, -150.0, 0.0, 0.0, 0.0])
    p1 = np.array([2.0, -1.0, -151.0, 0.05, -0.02, 0.03])
    vmax = np.array([0.1, 0.1, 0.05, 0.002, 0.002, 0.002])
    amax = np.array([0.02, 0.02, 0.01, 0.0005, 0.0005, 0.0005])
    r = tr.point_to_point(p0, p1, vmax, amax, 0.05)
    np.testing.assert_allclose(r.poses[0], p0, atol=1e-14)
    np.testing.assert_allclose(r.poses[-1], p1, atol=1e-12)
    # synchronised: every coordinate at the same fraction of its travel
    frac = (r.poses - p0) / (p1 - p0)
    np.testing.assert_allclose(frac, np.repeat(frac[:, :1], 6, axis=1), atol=1e-12)
    assert np.all(np.abs(r.pose_rates) <= vmax * (1 + 1e-9))
    assert np.all(np.abs(r.pose_accels) <= amax * (1 + 1e-9))
    # limiting coordinate actually reaches its limit (minimum time)
    assert np.any(np.isclose(np.max(np.abs(r.pose_rates), 0), vmax, rtol=1e-9)) or np.any(
        np.isclose(np.max(np.abs(r.pose_accels), 0), amax, rtol=1e-9)
    )
    # rates vs finite differences of poses; omega vs scipy finite differences
    fd = np.gradient(r.poses, r.times, axis=0)
    np.testing.assert_allclose(r.pose_rates[1:-1], fd[1:-1], atol=2e-3 * np.abs(p1 - p0).max())
    k = len(r.times) // 3
    h = 1e-4
    R = lambda tt: Rotation.from_euler("ZYX", p0[3:] + (p1[3:] - p0[3:]) * r.profile.evaluate(tt)[0])  # noqa: E731
    om = (R(r.times[k] + h) * R(r.times[k] - h).inv()).as_rotvec() / (2 * h)
    np.testing.assert_allclose(r.rates[k, 3:], om, atol=1e-9)


def test_pose_grid():
    g = tr.pose_grid([0, 0, -150, 0, 0, 0], [10, 10, 5, 0.1, 0, 0], [3, 3, 2, 2, 1, 1])
    assert g.shape == (36, 6)
    assert set(np.unique(g[:, 0])) == {-10.0, 0.0, 10.0}
    assert set(np.unique(g[:, 2])) == {-155.0, -145.0}
    assert np.all(g[:, 4] == 0)


def test_fast_geometry_layout():
    base, plat = tr.fast_2001_geometry()
    ang_b = np.degrees(np.arctan2(base[:, 1], base[:, 0])) % 360
    ang_p = np.degrees(np.arctan2(plat[:, 1], plat[:, 0])) % 360
    np.testing.assert_allclose(ang_b, [350, 10, 110, 130, 230, 250], atol=1e-9)
    np.testing.assert_allclose(ang_p, [310, 50, 70, 170, 190, 290], atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(base, axis=1), 250.0)
    np.testing.assert_allclose(np.linalg.norm(plat, axis=1), 3.0)


def test_reproductions_list():
    items = list(tr.VALUES)
    e = [papers.entry(item) for item in items]
    assert all(x["status"] in papers.STATUSES for x in e)
    np.testing.assert_allclose(tr.VALUES[items[0]](), e[0]["published"], rtol=1e-8)
    np.testing.assert_allclose(tr.VALUES[items[1]](), e[1]["published"], rtol=1e-6)
    disp, swept = tr.VALUES[items[2]]()
    assert disp == pytest.approx(np.sqrt(120**2 + 120**2 + 60**2))
    assert swept > 9.0  # more than the 9 rad of each Euler angle: implausible
