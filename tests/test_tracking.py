"""Trajectories and the tracking simulation against the reference and analytic results.

Oracles: the pure-numpy reference ``reference.control.simulate_tracking`` (numpy
Newton FK), the SISO winch loop (decoupling of Eq. 46 with exact geometry and an ideal
laser, accuracy_control.md §3.3), the analytic twist of Eq. (8), the profile limits.
"""

import numpy as np
import pytest

import parakin as pk
from parakin.errors import InputError
from reference import control as rc
from reference import trajectory as rt

CR = pk.CableRobot.fast_2001()
H4 = pk.H4.chapter_example()
BASE, PLAT = rt.fast_2001_geometry()


# --------------------------------------------------------------------------------------
# trajectories
# --------------------------------------------------------------------------------------
def test_numeric_twists_of_eq8_match_the_analytic_twist():
    t = np.linspace(0.0, 200.0, 2001)
    tr = pk.Trajectory(t, pk.fast_2001_trajectory(t))
    ana = rt.fast_2001_twist(t)
    np.testing.assert_allclose(tr.twists[1:-1], ana[1:-1], atol=1e-9)
    np.testing.assert_allclose(tr.pose(55.55), pk.fast_2001_trajectory(55.55), atol=1e-9)
    m = pk.fast_2001_motion(10.0, 0.5)
    np.testing.assert_allclose(m.twists, rt.fast_2001_twist(m.times), atol=1e-15)


@pytest.mark.parametrize("jmax", [None, 2.0])
def test_point_to_point_limits_and_endpoints(jmax):
    p0 = np.array([0.0, 0.0, -150.0, 0.0, 0.0, 0.0])
    p1 = np.array([2.0, -1.0, -149.0, 0.05, 0.0, -0.02])
    vmax, amax = 0.5, 0.4
    tr = pk.point_to_point(p0, p1, vmax, amax, 0.01, jmax=jmax)
    np.testing.assert_allclose(tr.poses[0], p0)
    np.testing.assert_allclose(tr.poses[-1], p1, atol=1e-12)
    assert np.max(np.abs(tr.pose_rates)) <= vmax * (1 + 1e-9)
    assert np.max(np.abs(tr.pose_accels)) <= amax * (1 + 1e-9)
    # the largest move (x, 2 m) hits the velocity limit
    assert np.max(np.abs(tr.pose_rates[:, 0])) == pytest.approx(vmax, rel=1e-6)
    # rates are the derivative of the poses
    np.testing.assert_allclose(np.gradient(tr.poses[:, 0], tr.times)[2:-2], tr.pose_rates[2:-2, 0], atol=5e-3)
    with pytest.raises(InputError):
        pk.point_to_point(p0, p1, -1.0, amax, 0.01)
    with pytest.raises(InputError):
        pk.Trajectory([0.0, 0.0], np.zeros((2, 6)))


# --------------------------------------------------------------------------------------
# cable tracking
# --------------------------------------------------------------------------------------
def test_cable_tracking_equals_reference_simulation():
    dt = 0.05
    t = np.arange(0.0, 15.0 + dt / 2, dt)
    tr = pk.Trajectory(t, pk.fast_2001_trajectory(t), rt.fast_2001_twist(t))
    g = pk.PIDGains(1.5, 2.0, 0.5)
    laser = pk.LaserModel(0.002, 1e-4, 0.1, 0.2)
    start = tr.poses[0] + np.array([0.05, -0.03, 0.02, 0.001, 0.0, -0.001])
    # the oracle draws its laser noise with numpy's default_rng(3); the product draws its own
    # (counter-based, in Rust), so the oracle's sequence is passed in
    rng = np.random.default_rng(3)
    noise = np.c_[rng.standard_normal((len(t), 3)) * laser.sigma_position,
                  rng.standard_normal((len(t), 3)) * laser.sigma_angle]
    ours = pk.simulate_tracking(CR, tr, g, rc.FAST_WINCH, laser, initial_pose=start, noise=noise)
    ref = rc.simulate_tracking(BASE, PLAT, t, tr.poses, g, rc.FAST_WINCH, laser, seed=3,
                               rates_desired=tr.twists, initial_pose=start)
    np.testing.assert_allclose(ours.lengths_actual, ref.lengths_actual, atol=1e-8)
    np.testing.assert_allclose(ours.pose_error, ref.pose_error, atol=1e-8)
    np.testing.assert_allclose(ours.u, ref.u, atol=1e-7)
    assert np.all(ours.fk_converged)
    assert ours.rms_position_error == pytest.approx(ref.rms_position_error, rel=1e-6)
    # deterministic with a seed, different with another
    seeded = pk.simulate_tracking(CR, tr, g, rc.FAST_WINCH, laser, seed=3, initial_pose=start)
    again = pk.simulate_tracking(CR, tr, g, rc.FAST_WINCH, laser, seed=3, initial_pose=start)
    np.testing.assert_array_equal(again.pose_actual, seeded.pose_actual)
    other = pk.simulate_tracking(CR, tr, g, rc.FAST_WINCH, laser, seed=4, initial_pose=start)
    assert not np.allclose(other.pose_measured, seeded.pose_measured)


def test_cable_tensions_hold_the_weight_and_slack_is_flagged():
    dt = 0.1
    t = np.arange(0.0, 5.0, dt)
    tr = pk.Trajectory(t, pk.fast_2001_trajectory(t))
    res = pk.simulate_tracking(CR, tr, pk.PIDGains(1.0), seed=0)
    J = CR.jacobian(res.pose_actual)
    W = np.tile([0.0, 0.0, -CR.weight, 0.0, 0.0, 0.0], (len(t), 1))
    np.testing.assert_allclose(np.einsum("nji,nj->ni", J, res.tensions), W, atol=1e-6 * CR.weight)
    assert np.all(res.tensions > 0) and not res.slack.any() and res.slack_events.sum() == 0
    # a cabin hauled far off-centre needs a pushing cable: flagged slack
    off = np.tile(rt.FAST_HOME + [200.0, 0, 100.0, 0, 0, 0], (len(t), 1))
    res2 = pk.simulate_tracking(CR, pk.Trajectory(t, off), pk.PIDGains(1.0), seed=0)
    assert res2.slack.any() and res2.slack_events.sum() >= 1


def test_delay_makes_the_cabin_run_ahead_unless_matched():
    dt, delay = 0.1, 0.2
    t = np.arange(0.0, 40.0, dt)
    tr = pk.Trajectory(t, pk.fast_2001_trajectory(t), rt.fast_2001_twist(t))
    w = pk.WinchModel("velocity", tau=0.2)
    g = pk.tune_pid(w, laser=pk.LaserModel(delay=delay), dt=dt).gains
    plain = pk.simulate_tracking(CR, tr, g, w, pk.LaserModel(delay=delay))
    matched = pk.simulate_tracking(CR, tr, g, w, pk.LaserModel(delay=delay), match_delay=True)
    late = t > 25
    np.testing.assert_allclose(plain.pose_error[late, :3].mean(0), rt.fast_2001_twist(32.0)[:3] * delay, rtol=0.05)
    assert np.max(np.abs(matched.pose_error[late, :3])) < 0.05 * np.max(np.abs(plain.pose_error[late, :3]))


def test_catenary_sag_offset_is_compensated_by_the_pose_feedback():
    dt = 0.1
    t = np.arange(0.0, 30.0, dt)
    tr = pk.Trajectory(t, np.tile(rt.FAST_HOME, (len(t), 1)))
    w = pk.WinchModel("velocity", tau=0.2)
    g = pk.tune_pid(w, delay=0.1, dt=dt).gains
    start = rt.FAST_HOME + [0.5, -0.3, 0.2, 0.0, 0.0, 0.0]
    res = pk.simulate_tracking(CR, tr, g, w, pk.LaserModel(delay=0.1), sag_offset="catenary", initial_pose=start)
    # the cables pay out chord + sag (~0.44 m each at home) and the pose converges
    delta = pk.cable.accuracy.sag_length_offset(CR, rt.FAST_HOME)[0][0]
    np.testing.assert_allclose(res.lengths_actual[-1], CR.ik(rt.FAST_HOME) + delta, atol=1e-4)
    assert np.max(np.abs(res.pose_error[-1])) < 1e-4
    assert res.max_position_error > 0.5  # it started 0.62 m away


def test_saturation_events_counted():
    dt = 0.05
    t = np.arange(0.0, 10.0, dt)
    goal = rt.FAST_HOME + [1.0, 0, 0, 0, 0, 0]
    tr = pk.Trajectory(t, np.tile(goal, (len(t), 1)))
    w = pk.WinchModel("velocity", tau=0.2, rate_limit=0.05, accel_limit=0.5)
    res = pk.simulate_tracking(CR, tr, pk.PIDGains(2.0), w, initial_pose=rt.FAST_HOME)
    assert res.saturated["rate"].any() and res.saturation_events["rate"].sum() >= 1
    assert np.max(np.abs(np.diff(res.lengths_actual, axis=0))) <= 0.05 * dt * (1 + 1e-9)


# --------------------------------------------------------------------------------------
# H4 tracking
# --------------------------------------------------------------------------------------
def test_h4_tracking_decouples_into_siso_loops():
    # exact geometry, ideal sensor: q_measured = IK(FK(q)) = q, so each actuator is the SISO loop
    goal = H4.home + np.array([5.0, -5.0, 12.0, np.pi / 6])
    tr = pk.point_to_point(H4.home, goal, vmax=[50, 50, 50, 2.0], amax=[200, 200, 200, 8.0], dt=0.005).resample(0.005)
    w = pk.WinchModel("velocity", tau=0.02)
    g = pk.PIDGains(20.0, 5.0, 0.1)
    res = pk.simulate_tracking(H4, tr, g, w)
    qd = H4.ik(tr.poses)
    Ji, _ = H4.inverse_jacobian(tr.poses)
    siso = rc.simulate_winch_loop(tr.times, qd, g, w, lengths_initial=qd[0],
                                  rates_desired=np.einsum("nij,nj->ni", Ji, tr.twists))
    np.testing.assert_allclose(res.actual, siso.lengths_actual, atol=1e-8)
    assert np.all(res.fk_status == 0)
    # the pose error follows from the actuator error through the forward Jacobian, small at the end
    np.testing.assert_allclose(H4.ik(res.pose_actual), res.actual, atol=1e-8)
    err = np.linalg.norm(res.pose_error[:, :3], axis=1)
    assert err[-1] < 0.5 * err.max()
    assert res.slack_events.sum() == 0 and res.tensions is None


def test_h4_tracking_with_noise_is_deterministic():
    goal = H4.home + np.array([3.0, 2.0, 5.0, 0.2])
    tr = pk.point_to_point(H4.home, goal, 40.0, 200.0, 0.01).resample(0.01)
    las = pk.LaserModel(0.01, 1e-4, 0.01)
    a = pk.simulate_tracking(H4, tr, laser=las, winch=pk.WinchModel(tau=0.02), seed=1)
    b = pk.simulate_tracking(H4, tr, laser=las, winch=pk.WinchModel(tau=0.02), seed=1)
    np.testing.assert_array_equal(a.pose_actual, b.pose_actual)
    assert np.isfinite(a.rms_position_error) and a.rms_position_error < 1.0


def test_bad_tracking_inputs():
    t = np.arange(0.0, 1.0, 0.1)
    with pytest.raises(InputError):
        pk.simulate_tracking(CR, pk.Trajectory(t, np.zeros((len(t), 4)) + H4.home))
    with pytest.raises(InputError):
        pk.simulate_tracking(CR, "not a trajectory")
    with pytest.raises(InputError):
        pk.simulate_tracking(CR, pk.Trajectory(t, np.tile(rt.FAST_HOME, (len(t), 1))), laser=pk.LaserModel(delay=-1))
    with pytest.raises(InputError):
        pk.tune_pid(pk.WinchModel(), delay=0.1, rule="aggressive")
    with pytest.raises(InputError):
        pk.tune_pid(pk.WinchModel(), delay=0.1, dt=0.0)
    far = np.tile([500.0, 0, -42, 0], (len(t), 1))
    with pytest.raises(InputError):
        pk.simulate_tracking(H4, pk.Trajectory(t, far))
