"""The Rust PID tracking loop (``parakin.motion.tracking`` / ``parakin.motion.control``)
against independent oracles.

Oracles: the numpy reference loop ``reference.control`` (``simulate_tracking`` for cable
robots, ``_pid_loop`` driven by a numpy H4 Newton FK written here, ``simulate_winch_loop``),
fed with the *same* noise sequence; closed-form responses (exact discrete first-order
closed loop, zero-order-hold lag of the velocity drive); the textbook ultimate point of an
integrator with dead time; sample statistics of the seeded laser noise.
"""

import numpy as np
import pytest

import parakin as pk
from parakin.errors import InputError
from parakin.motion import control as mc
from parakin.motion import tracking as mt

try:
    from reference import control as rc
    from reference import kinematics as rk
    from reference import trajectory as rt
except ImportError:
    from parakin.reference import control as rc
    from parakin.reference import kinematics as rk
    from parakin.reference import trajectory as rt

CR = pk.CableRobot.fast_2001()
H4 = pk.H4.chapter_example()
BASE, PLAT = rt.fast_2001_geometry()
HOME = np.array([0.0, 0.0, -150.0, 0.0, 0.0, 0.0])


def oracle_noise(seed, n, laser, k=3):
    """The noise the numpy oracle draws for ``seed`` (position first, then rotation)."""
    rng = np.random.default_rng(seed)
    return np.c_[rng.standard_normal((n, 3)) * laser.sigma_position, rng.standard_normal((n, k)) * laser.sigma_angle]


# --------------------------------------------------------------------------------------
# cable robot against the numpy oracle, same noise
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("match_delay,feedforward", [(False, False), (True, True)])
def test_cable_loop_equals_the_numpy_oracle_with_the_same_noise(match_delay, feedforward):
    dt = 0.05
    t = np.arange(0.0, 20.0 + dt / 2, dt)
    tw = rt.fast_2001_twist(t)
    tr = pk.Trajectory(t, pk.fast_2001_trajectory(t), tw)
    g = mc.PIDGains(1.5, 2.0, 0.5)
    laser = mc.LaserModel(0.002, 1e-4, 0.1, 0.2)
    start = tr.poses[0] + np.array([0.05, -0.03, 0.02, 0.001, 0.0, -0.001])
    ours = mt.simulate_tracking(CR, tr, g, mc.FAST_WINCH, laser, initial_pose=start, noise=oracle_noise(3, len(t), laser),
                                match_delay=match_delay, feedforward=feedforward)
    ref = rc.simulate_tracking(BASE, PLAT, t, tr.poses, rc.PIDGains(1.5, 2.0, 0.5), rc.FAST_WINCH,
                               rc.LaserModel(0.002, 1e-4, 0.1, 0.2), seed=3, rates_desired=tw, initial_pose=start,
                               match_delay=match_delay, feedforward=feedforward)
    np.testing.assert_allclose(ours.lengths_desired, ref.lengths_desired, atol=1e-12)
    np.testing.assert_allclose(ours.lengths_actual, ref.lengths_actual, atol=1e-9)
    np.testing.assert_allclose(ours.lengths_measured, ref.lengths_measured, atol=1e-9)
    np.testing.assert_allclose(ours.pose_error, ref.pose_error, atol=1e-9)
    np.testing.assert_allclose(ours.pose_measured, ref.pose_measured, atol=1e-9)
    np.testing.assert_allclose(ours.u, ref.u, atol=1e-8)
    np.testing.assert_allclose(ours.length_error, ref.length_error, atol=1e-9)
    for key in ("command", "rate", "accel"):
        np.testing.assert_array_equal(ours.saturated[key], ref.saturated[key])
    assert np.all(ours.fk_converged) and np.all(ref.fk_converged)
    assert ours.rms_position_error == pytest.approx(ref.rms_position_error, rel=1e-7)


def test_cable_loop_with_saturations_and_constant_sag_equals_the_oracle():
    dt = 0.05
    t = np.arange(0.0, 12.0, dt)
    goal = HOME + [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    P = np.tile(goal, (len(t), 1))
    w = mc.WinchModel("velocity", tau=0.2, rate_limit=0.05, accel_limit=0.5, u_limit=0.2)
    sag = np.linspace(0.1, 0.2, 6)
    true_base = BASE + np.array([0.01, -0.01, 0.005])
    true_robot = pk.CableRobot(true_base, PLAT, mass=CR.mass, f_min=CR.f_min, f_max=CR.f_max)
    laser = mc.LaserModel(0.001, 5e-5, 0.1, 0.0)
    ours = mt.simulate_tracking(CR, pk.Trajectory(t, P, np.zeros_like(P)), mc.PIDGains(2.0, 0.5, 0.0), w, laser,
                                initial_pose=HOME, true_robot=true_robot, sag_offset=lambda p: sag,
                                noise=oracle_noise(8, len(t), laser))
    ref = rc.simulate_tracking(BASE, PLAT, t, P, rc.PIDGains(2.0, 0.5, 0.0),
                               rc.WinchModel("velocity", tau=0.2, rate_limit=0.05, accel_limit=0.5, u_limit=0.2),
                               rc.LaserModel(0.001, 5e-5, 0.1, 0.0), seed=8, rates_desired=np.zeros_like(P),
                               true_base=true_base, sag_offset=lambda p: sag, initial_pose=HOME)
    assert ours.saturated["rate"].any() and ours.saturated["command"].any()
    for key in ("command", "rate", "accel"):
        np.testing.assert_array_equal(ours.saturated[key], ref.saturated[key])
    np.testing.assert_allclose(ours.lengths_actual, ref.lengths_actual, atol=1e-9)
    np.testing.assert_allclose(ours.pose_error, ref.pose_error, atol=1e-9)
    # a constant sag table is the same model as the constant callable
    table = mt.simulate_tracking(CR, pk.Trajectory(t, P, np.zeros_like(P)), mc.PIDGains(2.0, 0.5, 0.0), w, laser,
                                 initial_pose=HOME, true_robot=true_robot, sag_offset=np.tile(sag, (len(t), 1)),
                                 noise=oracle_noise(8, len(t), laser))
    np.testing.assert_allclose(table.lengths_actual, ours.lengths_actual, atol=1e-10)


# --------------------------------------------------------------------------------------
# known solutions
# --------------------------------------------------------------------------------------
def test_cabin_with_position_winches_follows_the_exact_discrete_first_order_loop():
    # exact geometry, ideal laser, constant target: IK(FK(l)) = l decouples the six loops,
    # each the P loop on K/(τ s + 1): y_k = r KK/(1+KK) (1 − λ^k), λ = a − (1 − a) KK
    tau, K, kp, dt = 0.5, 2.0, 1.5, 0.01
    t = np.arange(0.0, 4.0, dt)
    start = HOME + np.array([0.3, -0.2, 0.1, 0.002, -0.001, 0.001])
    P = np.tile(HOME, (len(t), 1))
    res = mt.simulate_tracking(CR, pk.Trajectory(t, P, np.zeros_like(P)), mc.PIDGains(kp),
                               mc.WinchModel("position", tau=tau, gain=K), initial_pose=start)
    l0, ld = CR.ik(start), CR.ik(HOME)
    a, KK = np.exp(-dt / tau), K * kp
    lam = a - (1 - a) * KK
    y = (ld - l0)[None, :] * KK / (1 + KK) * (1 - lam ** np.arange(len(t)))[:, None]
    np.testing.assert_allclose(res.lengths_actual - l0, y, atol=1e-9)
    assert np.all(res.fk_status == 0)


def test_constant_target_without_noise_or_delay_converges_to_it():
    dt = 0.05
    t = np.arange(0.0, 100.0, dt)
    P = np.tile(HOME, (len(t), 1))
    start = HOME + np.array([0.5, -0.4, 0.3, 0.003, 0.002, -0.004])
    res = mt.simulate_tracking(CR, pk.Trajectory(t, P, np.zeros_like(P)), mc.PIDGains(2.0, 0.5, 0.1),
                               mc.WinchModel("velocity", tau=0.2), initial_pose=start)
    assert np.max(np.abs(res.pose_error[-1])) < 1e-9
    np.testing.assert_allclose(res.lengths_actual[-1], CR.ik(HOME), atol=1e-9)
    goal = H4.home + np.array([5.0, -5.0, 12.0, 0.5])
    t4 = np.arange(0.0, 3.0, 0.005)
    P4 = np.tile(goal, (len(t4), 1))
    r4 = mt.simulate_tracking(H4, pk.Trajectory(t4, P4, np.zeros_like(P4)), mc.PIDGains(20.0, 0.0, 0.1),
                              mc.WinchModel("velocity", tau=0.02), initial_pose=H4.home)
    assert np.max(np.abs(r4.pose_error[-1])) < 1e-8
    assert r4.tensions is None and not r4.slack.any()


def test_winch_loop_step_and_ramp_against_closed_forms():
    # P control of the position plant: exact discrete closed loop
    tau, K, kp, r, dt = 0.5, 2.0, 1.5, 0.1, 1e-3
    t = np.arange(0.0, 3.0, dt)
    res = mc.simulate_winch_loop(t, np.full_like(t, r), mc.PIDGains(kp), mc.WinchModel("position", tau=tau, gain=K),
                                 lengths_initial=0.0)
    a, KK = np.exp(-dt / tau), K * kp
    lam = a - (1 - a) * KK
    np.testing.assert_allclose(res.lengths_actual, r * KK / (1 + KK) * (1 - lam ** np.arange(len(t))), atol=1e-14)
    assert res.length_error[-1] == pytest.approx(r / (1 + KK), rel=1e-6)
    # velocity drive under a pure feed-forward ramp l̇_d = c (K_P = 0): ZOH lag
    # v_k = c (1 − a^k), l_k = c k dt − c τ (1 − a^k)
    tau, c, dt = 0.2, 0.3, 0.01
    t = np.arange(0.0, 5.0, dt)
    res = mc.simulate_winch_loop(t, c * t, mc.PIDGains(0.0), mc.WinchModel("velocity", tau=tau), lengths_initial=0.0,
                                 rates_desired=np.full_like(t, c), feedforward=True)
    ak = np.exp(-dt / tau) ** np.arange(len(t))
    np.testing.assert_allclose(res.lengths_actual, c * t - c * tau * (1 - ak), atol=1e-13)
    np.testing.assert_allclose(res.rates_actual, c * (1 - ak), atol=1e-13)


def test_winch_loop_equals_the_oracle_with_noise_delay_and_limits():
    w = dict(kind="velocity", tau=0.3, gain=1.5, rate_limit=0.04, accel_limit=0.3, u_limit=0.5)
    dt = 0.02
    t = np.arange(0.0, 12.0, dt)
    ref_l = np.c_[0.05 * np.sin(0.7 * t) + 0.02 * t, 0.1 * (t > 1.0), -0.03 * t]
    noise = np.random.default_rng(4).standard_normal(ref_l.shape) * 1e-3
    ours = mc.simulate_winch_loop(t, ref_l, mc.PIDGains([2.0, 1.0, 3.0], [1.0, 0.0, 0.5], [0.3, 0.1, 0.0]),
                                  mc.WinchModel(**w), lengths_initial=0.0, delay=0.06, rate_filter=0.1,
                                  noise=noise, match_delay=True)
    ref = rc.simulate_winch_loop(t, ref_l, rc.PIDGains(np.array([2.0, 1.0, 3.0]), np.array([1.0, 0.0, 0.5]),
                                                       np.array([0.3, 0.1, 0.0])),
                                 rc.WinchModel(**w), lengths_initial=0.0, sigma_length=1e-3, seed=4, delay=0.06,
                                 rate_filter=0.1, match_delay=True)
    assert ours.saturated["rate"].any() and ours.saturated["accel"].any()
    np.testing.assert_allclose(ours.lengths_actual, ref.lengths_actual, atol=1e-13)
    np.testing.assert_allclose(ours.u, ref.u, atol=1e-12)
    for key in ("command", "rate", "accel"):
        np.testing.assert_array_equal(ours.saturated[key], ref.saturated[key])
        np.testing.assert_array_equal(ours.saturation_events[key], ref.saturation_events[key])


# --------------------------------------------------------------------------------------
# H4 against a numpy loop with the same noise
# --------------------------------------------------------------------------------------
def _h4_oracle(robot, true_rods, tr, g, w, laser, noise, start, branch=1):
    """``reference.control._pid_loop`` with a numpy H4 measurement: Newton on the closure
    equations (Eq. 14) of the true robot, laser = delayed pose + noise, nominal IK (Eq. 11)."""
    h, d, P, Z, M = robot.h, robot.d, robot.rail_origins, robot.rail_dirs, robot.rod_lengths
    Mt = np.asarray(true_rods, dtype=float)
    t, pd = tr.times, tr.poses
    qd = rk.h4_ik(h, d, P, Z, M, pd, branch)
    qdd = np.einsum("nij,nj->ni", rk.h4_inverse_jacobian(h, d, P, Z, M, pd, branch), tr.twists)
    q0 = rk.h4_ik(h, d, P, Z, Mt, start, branch)
    nd = int(round(laser.delay / (t[1] - t[0])))
    act = np.zeros_like(pd)
    state = {"x": np.array(start, dtype=float)}

    def fk(q, x):
        for _ in range(51):
            B = rk.h4_ball_joints(h, d, x)
            AB = B - (P + q[:, None] * Z)
            F = np.sum(AB * AB, axis=1) - Mt**2
            if np.max(np.abs(F)) <= 1e-14 * Mt.max() ** 2:
                break
            Jx = np.c_[AB, np.sum(AB * rk.h4_dB_dtheta(h, x), axis=1)]
            x = x + np.linalg.solve(2.0 * Jx, -F)
        return x

    def measure(k, qk):
        state["x"] = fk(qk, state["x"])
        act[k] = state["x"]
        pm = act[max(k - nd, 0)] + noise[k]
        qm = rk.h4_ik(h, d, P, Z, M, pm, branch)
        return np.where(np.isfinite(qm), qm, qk)

    o = rc._pid_loop(t, qd, qdd, g, w, q0, measure, False, laser.rate_filter)
    return o, act


def test_h4_loop_equals_a_numpy_loop_with_the_same_noise_and_rod_errors():
    goal = H4.home + np.array([3.0, 2.0, 5.0, 0.2])
    tr = pk.point_to_point(H4.home, goal, 40.0, 200.0, 0.01).resample(0.01)
    laser = mc.LaserModel(0.01, 1e-4, 0.02, 0.01)
    rods = H4.rod_lengths + np.array([0.02, -0.01, 0.0, 0.015])
    true_h4 = pk.H4(H4.rail_origins, rods, H4.h, H4.d)
    noise = oracle_noise(1, len(tr.times), laser, k=1)
    g = mc.PIDGains(15.0, 3.0, 0.05)
    w = mc.WinchModel("velocity", tau=0.02, rate_limit=60.0)
    ours = mt.simulate_tracking(H4, tr, g, w, laser, true_robot=true_h4, noise=noise)
    o, act = _h4_oracle(H4, rods, tr, rc.PIDGains(15.0, 3.0, 0.05), rc.WinchModel("velocity", tau=0.02, rate_limit=60.0),
                        laser, noise, tr.poses[0])
    np.testing.assert_allclose(ours.actual, o.l_act, atol=1e-9)
    np.testing.assert_allclose(ours.measured, o.l_meas, atol=1e-9)
    np.testing.assert_allclose(ours.pose_actual, act, atol=1e-9)
    np.testing.assert_allclose(ours.u, o.u, atol=1e-7)
    assert np.all(ours.fk_status == 0)


def test_h4_decouples_into_siso_loops_with_exact_geometry():
    goal = H4.home + np.array([5.0, -5.0, 12.0, np.pi / 6])
    tr = pk.point_to_point(H4.home, goal, vmax=[50, 50, 50, 2.0], amax=[200, 200, 200, 8.0], dt=0.005).resample(0.005)
    w = mc.WinchModel("velocity", tau=0.02)
    g = mc.PIDGains(20.0, 5.0, 0.1)
    res = mt.simulate_tracking(H4, tr, g, w)
    qd = H4.ik(tr.poses)
    Ji, _ = H4.inverse_jacobian(tr.poses)
    siso = rc.simulate_winch_loop(tr.times, qd, rc.PIDGains(20.0, 5.0, 0.1), rc.WinchModel("velocity", tau=0.02),
                                  lengths_initial=qd[0], rates_desired=np.einsum("nij,nj->ni", Ji, tr.twists))
    np.testing.assert_allclose(res.actual, siso.lengths_actual, atol=1e-8)
    np.testing.assert_allclose(H4.ik(res.pose_actual), res.actual, atol=1e-8)


# --------------------------------------------------------------------------------------
# seeded noise, delay, tuning
# --------------------------------------------------------------------------------------
def test_seeded_noise_is_reproducible_with_the_laser_statistics():
    dt = 0.01
    t = np.arange(0.0, 100.0, dt)
    P = np.tile(HOME, (len(t), 1))
    laser = mc.LaserModel(0.002, 1e-4, 0.0, 0.0)
    kw = dict(gains=mc.PIDGains(0.5), winch=mc.WinchModel(tau=0.2), laser=laser)
    tr = pk.Trajectory(t, P, np.zeros_like(P))
    a = mt.simulate_tracking(CR, tr, seed=5, **kw)
    b = mt.simulate_tracking(CR, tr, seed=5, **kw)
    c = mt.simulate_tracking(CR, tr, seed=6, **kw)
    np.testing.assert_array_equal(a.pose_measured, b.pose_measured)
    np.testing.assert_array_equal(a.actual, b.actual)
    assert not np.allclose(a.pose_measured, c.pose_measured)
    # no delay: measured − actual is the noise; N(0, σ²) per component
    dp = a.pose_measured[:, :3] - a.pose_actual[:, :3]
    n = len(t)
    np.testing.assert_allclose(dp.std(axis=0), 0.002, rtol=4 / np.sqrt(2 * n) * 3)
    assert np.all(np.abs(dp.mean(axis=0)) < 4 * 0.002 / np.sqrt(n))
    Ra = rt.pose_to_rotation(a.pose_actual)
    Rm = rt.pose_to_rotation(a.pose_measured)
    phi = rt.matrix_to_rotvec(Rm @ np.swapaxes(Ra, -1, -2))
    np.testing.assert_allclose(phi.std(axis=0), 1e-4, rtol=4 / np.sqrt(2 * n) * 3)
    assert abs(np.corrcoef(dp[:, 0], phi[:, 0])[0, 1]) < 4 / np.sqrt(n)


def test_delay_makes_the_cabin_run_ahead_unless_matched():
    dt, delay = 0.1, 0.2
    t = np.arange(0.0, 40.0, dt)
    tr = pk.Trajectory(t, pk.fast_2001_trajectory(t), rt.fast_2001_twist(t))
    w = mc.WinchModel("velocity", tau=0.2)
    g = mc.tune_pid(w, laser=mc.LaserModel(delay=delay), dt=dt).gains
    plain = mt.simulate_tracking(CR, tr, g, w, mc.LaserModel(delay=delay))
    matched = mt.simulate_tracking(CR, tr, g, w, mc.LaserModel(delay=delay), match_delay=True)
    late = t > 25
    np.testing.assert_allclose(plain.pose_error[late, :3].mean(0), rt.fast_2001_twist(32.0)[:3] * delay, rtol=0.05)
    assert np.max(np.abs(matched.pose_error[late, :3])) < 0.05 * np.max(np.abs(plain.pose_error[late, :3]))


def test_tuning_matches_the_textbook_point_and_the_oracle_grid():
    # integrator with dead time (τ = 0): K_u = π / (2 K L), T_u = 4 L
    w0 = mc.WinchModel("velocity", tau=0.0, gain=2.0)
    ku, tu = mc.ultimate_point(w0, 0.1)
    assert ku == pytest.approx(np.pi / (2 * 2.0 * 0.1), rel=1e-12) and tu == pytest.approx(0.4, rel=1e-12)
    w = mc.WinchModel("velocity", tau=0.2, rate_limit=0.5, accel_limit=0.5)
    zn = mc.tune_pid(w, delay=0.1, dt=0.05)
    rzn = rc.tune_pid(rc.WinchModel("velocity", tau=0.2, rate_limit=0.5, accel_limit=0.5), delay=0.1, dt=0.05,
                      rule="no_overshoot")
    assert (zn.gains.kp, zn.gains.ki, zn.gains.kd) == pytest.approx((rzn.gains.kp, rzn.gains.ki, rzn.gains.kd), rel=1e-12)
    grid = mc.tune_pid(w, delay=0.1, dt=0.05, method="grid", rule="no_overshoot", t_end=10.0)
    rgrid = rc.tune_pid(rc.WinchModel("velocity", tau=0.2, rate_limit=0.5, accel_limit=0.5), delay=0.1, dt=0.05,
                        method="grid", rule="no_overshoot", t_end=10.0)
    np.testing.assert_allclose(grid.table, rgrid.table, rtol=1e-10)
    assert grid.cost == pytest.approx(rgrid.cost, rel=1e-10) and grid.table.shape == (48, 4)
    assert mc.FAST_WINCH.rate_limit == 0.5 and mc.FAST_LASER.delay == 0.1


def test_fast_200s_at_100hz_runs_in_rust():
    # the case: FAST, Eq. (8), 200 s at 100 Hz with the illustrative winch/laser
    tr = pk.fast_2001_motion(200.0, 0.01)
    res = mt.simulate_tracking(CR, tr, winch=mc.FAST_WINCH, laser=mc.FAST_LASER, seed=0)
    assert res.actual.shape == (20001, 6) and np.all(res.fk_converged)
    assert 1e-4 < res.rms_position_error < 4e-3 and not res.slack.any()


def test_bad_tracking_inputs():
    t = np.arange(0.0, 1.0, 0.1)
    P = np.tile(HOME, (len(t), 1))
    tr = pk.Trajectory(t, P)
    with pytest.raises(InputError):
        mt.simulate_tracking(CR, pk.Trajectory(t, np.zeros((len(t), 4)) + H4.home))
    with pytest.raises(InputError):
        mt.simulate_tracking(CR, "not a trajectory")
    with pytest.raises(InputError):
        mt.simulate_tracking(CR, tr, laser=mc.LaserModel(delay=-1))
    with pytest.raises(InputError):
        mt.simulate_tracking(CR, tr, mc.PIDGains(1.0), seed=-3)
    with pytest.raises(InputError):
        mt.simulate_tracking(CR, tr, mc.PIDGains(1.0), noise=np.zeros((3, 6)))
    with pytest.raises(InputError):
        mt.simulate_tracking(CR, tr, mc.PIDGains(1.0), sag_offset="parabola")
    with pytest.raises(InputError):
        mt.simulate_tracking(CR, tr, mc.PIDGains([1.0, 2.0]))
    with pytest.raises(InputError):
        mt.simulate_tracking(CR, tr, mc.PIDGains(1.0), winch="fast")
    with pytest.raises(InputError):
        mt.simulate_tracking(H4, pk.Trajectory(t, np.tile([500.0, 0, -42, 0], (len(t), 1))))
    with pytest.raises(InputError):
        mc.tune_pid(mc.WinchModel(), delay=0.1, rule="aggressive")
    with pytest.raises(InputError):
        mc.tune_pid(mc.WinchModel(), delay=0.1, dt=0.0)
    with pytest.raises(InputError):
        mc.WinchModel("torque")
    # a sag callable that raises: the Python exception comes through
    with pytest.raises(ZeroDivisionError):
        mt.simulate_tracking(CR, tr, mc.PIDGains(1.0), sag_offset=lambda p: 1 / 0)
