"""Tests of reference.control (Su et al. 2001 Sec. 4, Eq. 46: per-winch PID).

Oracles: the closed-form step response of P control on a first-order plant (continuous
and exact discrete), scipy.signal.lsim of the continuous closed loop, the textbook
ultimate point of an integrator with dead time (K_u = pi / (2 K L), T_u = 4 L), direct
evaluation of the open-loop frequency response, and the ramp error constant of a type-1
loop (e_ss = v / (K K_p)).
"""

import numpy as np
import pytest
from scipy import signal

from parakin import papers
from reference import control as c
from reference import trajectory as tr
from reference.kinematics import cable_ik

BASE, PLAT = tr.fast_2001_geometry()


# --------------------------------------------------------------------------------------
# SISO loop against analytic responses
# --------------------------------------------------------------------------------------
def test_p_control_first_order_plant_step():
    tau, K, kp, r, dt = 0.5, 2.0, 1.5, 0.1, 1e-3
    w = c.WinchModel("position", tau=tau, gain=K)
    t = np.arange(0.0, 3.0, dt)
    res = c.simulate_winch_loop(t, np.full_like(t, r), c.PIDGains(kp), w, lengths_initial=0.0)
    KK = K * kp
    # exact discrete closed loop: y+ = a y + (1 - a) K kp (r - y)
    a = np.exp(-dt / tau)
    lam = a - (1 - a) * KK
    y_discrete = r * KK / (1 + KK) * (1 - lam ** np.arange(len(t)))
    np.testing.assert_allclose(res.lengths_actual, y_discrete, atol=1e-14)
    # continuous: y = r KK/(1+KK) (1 - exp(-(1+KK) t / tau)); sampling error O(dt)
    y_cont = r * KK / (1 + KK) * (1 - np.exp(-(1 + KK) * t / tau))
    assert np.max(np.abs(res.lengths_actual - y_cont)) < 2 * dt * r * (1 + KK) / tau
    # steady-state offset of P control: r / (1 + K kp)
    assert res.length_error[-1] == pytest.approx(r / (1 + KK), rel=1e-6)


def test_pid_velocity_winch_matches_continuous_closed_loop():
    w = c.WinchModel("velocity", tau=0.3, gain=1.5)
    kp, ki, kd, dt = 2.0, 1.0, 0.3, 2e-3
    t = np.arange(0.0, 6.0, dt)
    ref = 0.05 * np.sin(0.7 * t) + 0.02 * t
    res = c.simulate_winch_loop(t, ref, c.PIDGains(kp, ki, kd), w, lengths_initial=0.0, rates_desired=0.035 * np.cos(0.7 * t) + 0.02)
    num = np.polymul([kd, kp, ki], [w.gain])  # C(s) G(s) = (kd s^2 + kp s + ki) K / (s^2 (tau s + 1))
    den = np.polymul([1.0, 0.0, 0.0], [w.tau, 1.0])
    _, y, _ = signal.lsim(signal.lti(num, np.polyadd(den, num)), ref, t)
    assert np.max(np.abs(res.lengths_actual - y)) < 5e-4 * np.max(np.abs(y))


def test_ramp_error_decreases_with_gain_and_matches_error_constant():
    w = c.WinchModel("velocity", tau=0.2, gain=1.0)
    dt = 0.02
    t = np.arange(0.0, 30.0, dt)
    v = 0.012
    errs = []
    for kp in (0.5, 1.0, 2.0, 4.0):
        res = c.simulate_winch_loop(t, v * t, c.PIDGains(kp), w, lengths_initial=0.0)
        errs.append(res.length_error[-1])
        assert res.length_error[-1] == pytest.approx(v / (w.gain * kp), rel=1e-6)
    assert np.all(np.diff(errs) < 0)


def test_fast_tracking_error_decreases_with_gain_zero_noise():
    dt = 0.1
    t = np.arange(0.0, 40.0, dt)
    poses = tr.fast_2001_trajectory(t)
    w = c.WinchModel("velocity", tau=0.2)
    rms = []
    for kp in (0.5, 1.0, 2.0):
        res = c.simulate_tracking(BASE, PLAT, t, poses, c.PIDGains(kp), w, rates_desired=tr.fast_2001_twist(t))
        assert res.fk_converged.all()
        late = t > 20
        rms.append(np.sqrt(np.mean(np.sum(res.pose_error[late, :3] ** 2, -1))))
        # steady ramp error per cable ~ ldot_d / (K kp)
        np.testing.assert_allclose(res.length_error[-1], res.length_rates_desired[-1] / kp, rtol=0.02, atol=1e-6)
    assert rms[0] > rms[1] > rms[2]


# --------------------------------------------------------------------------------------
# cabin simulation
# --------------------------------------------------------------------------------------
def test_cabin_step_response_decouples_into_first_order_loops():
    tau, K, kp, dt = 0.4, 1.0, 3.0, 0.01
    w = c.WinchModel("position", tau=tau, gain=K)
    t = np.arange(0.0, 2.0, dt)
    home = tr.FAST_HOME
    start = home + np.array([0.3, -0.2, 0.1, 0.002, -0.001, 0.003])
    res = c.simulate_tracking(BASE, PLAT, t, np.tile(home, (len(t), 1)), c.PIDGains(kp), w, initial_pose=start)
    l_start = cable_ik(BASE, PLAT, start)[0]
    l_goal = cable_ik(BASE, PLAT, home)[0]
    a = np.exp(-dt / tau)
    lam = a - (1 - a) * K * kp
    k = np.arange(len(t))[:, None]
    # position plant around l_start: deviation y -> (l_goal - l_start) K kp/(1 + K kp)
    y = (l_goal - l_start) * K * kp / (1 + K * kp) * (1 - lam**k)
    np.testing.assert_allclose(res.lengths_actual - l_start, y, atol=1e-9)


def test_integral_action_compensates_sag_and_geometry_error():
    # closing the loop on the measured pose removes a constant sag offset and anchor errors
    dt = 0.05
    t = np.arange(0.0, 40.0, dt)
    home = np.tile(tr.FAST_HOME, (len(t), 1))
    rng = np.random.default_rng(0)
    true_base = BASE + rng.normal(size=BASE.shape) * 0.01
    sag = np.full(6, 0.10)
    g = c.tune_pid(c.WinchModel("velocity", tau=0.2), delay=0.0 + 0.1, dt=dt, rule="no_overshoot").gains
    res = c.simulate_tracking(
        BASE, PLAT, t, home, g, c.WinchModel("velocity", tau=0.2), c.LaserModel(delay=0.1),
        true_base=true_base, sag_offset=lambda p: sag,
    )
    assert np.max(np.abs(res.pose_error[-1])) < 1e-6
    # ... while the paid-out lengths differ from the desired straight-line ones by sag + geometry
    chord_true = cable_ik(true_base, PLAT, tr.FAST_HOME)[0]
    np.testing.assert_allclose(res.lengths_actual[-1], chord_true + sag, atol=1e-6)
    assert np.max(np.abs(res.lengths_actual[-1] - res.lengths_desired[-1])) > 0.09


def test_measurement_delay_makes_cabin_run_ahead_unless_matched():
    dt, delay = 0.1, 0.2
    t = np.arange(0.0, 40.0, dt)
    w = c.WinchModel("velocity", tau=0.2)
    g = c.tune_pid(w, delay=delay, dt=dt, rule="no_overshoot").gains
    kw = dict(base=BASE, platform=PLAT, t=t, poses_desired=tr.fast_2001_trajectory, gains=g, winch=w,
              laser=c.LaserModel(delay=delay), rates_desired=tr.fast_2001_twist(t))
    plain = c.simulate_tracking(**kw)
    matched = c.simulate_tracking(match_delay=True, **kw)
    late = t > 25
    # Eq. (46) on a delayed measurement: l(t - delay) -> l_d(t), the cabin leads by v * delay
    lead = plain.pose_error[late, :3].mean(0)
    np.testing.assert_allclose(lead, tr.fast_2001_twist(32.0)[:3] * delay, rtol=0.05)
    assert np.max(np.abs(matched.pose_error[late, :3])) < 0.05 * np.max(np.abs(lead))


def test_determinism_with_seed():
    dt = 0.1
    t = np.arange(0.0, 10.0, dt)
    kw = dict(base=BASE, platform=PLAT, t=t, poses_desired=tr.fast_2001_trajectory, gains=c.PIDGains(1.0, 0.2, 0.1),
              winch=c.FAST_WINCH, laser=c.LaserModel(0.002, 1e-4, 0.2, 0.2))
    a = c.simulate_tracking(seed=5, **kw)
    b = c.simulate_tracking(seed=5, **kw)
    d = c.simulate_tracking(seed=6, **kw)
    np.testing.assert_array_equal(a.pose_actual, b.pose_actual)
    np.testing.assert_array_equal(a.u, b.u)
    assert not np.allclose(a.pose_measured, d.pose_measured)
    # measurement noise reaches the measured poses with the requested size
    dev = a.pose_measured[2:, :3] - a.pose_actual[:-2, :3]  # delay 0.2 s = 2 samples
    assert np.std(dev) == pytest.approx(0.002, rel=0.2)


def test_saturation_flagged():
    dt = 0.01
    t = np.arange(0.0, 5.0, dt)
    step = np.where(t >= 1.0, 0.5, 0.0)
    free = c.simulate_winch_loop(t, step, c.PIDGains(3.0), c.WinchModel("velocity", tau=0.1), lengths_initial=0.0)
    assert all(v == 0 for v in free.saturation_events.values())
    w = c.WinchModel("velocity", tau=0.1, rate_limit=0.2, accel_limit=1.0, u_limit=1.0)
    sat = c.simulate_winch_loop(t, step, c.PIDGains(3.0), w, lengths_initial=0.0)
    for key in ("command", "rate", "accel"):
        assert sat.saturated[key].any() and sat.saturation_events[key] >= 1
    assert np.max(np.abs(sat.rates_actual)) <= 0.2 + 1e-12
    assert np.max(np.abs(np.diff(sat.rates_actual))) <= 1.0 * dt + 1e-12
    assert np.max(np.abs(sat.u)) <= 1.0
    # the command is flagged exactly where the unsaturated output exceeds the limit
    np.testing.assert_array_equal(sat.saturated["command"], np.abs(sat.u_unsaturated) > 1.0)


def test_anti_windup_limits_overshoot():
    # a 1 m step through a 0.1 m/s drive (or a 0.1 command limit) takes >= 10 s; a PI
    # integrator that kept integrating would overshoot by ~ ki * (area of the error) / kp,
    # i.e. metres. With conditional integration the overshoot stays small.
    dt = 0.01
    t = np.arange(0.0, 30.0, dt)
    step = np.where(t >= 0.5, 1.0, 0.0)
    for w in (c.WinchModel("velocity", tau=0.1, rate_limit=0.1), c.WinchModel("velocity", tau=0.1, u_limit=0.1)):
        res = c.simulate_winch_loop(t, step, c.PIDGains(2.0, 1.0), w, lengths_initial=0.0)
        assert -np.min(res.length_error) < 0.05
        assert abs(res.length_error[-1]) < 1e-3


# --------------------------------------------------------------------------------------
# tuning
# --------------------------------------------------------------------------------------
def test_ultimate_point_integrator_with_dead_time():
    K, L = 1.3, 0.05
    ku, tu = c.ultimate_point(c.WinchModel("velocity", tau=0.0, gain=K), L)
    assert ku == pytest.approx(np.pi / (2 * K * L), rel=1e-10)
    assert tu == pytest.approx(4 * L, rel=1e-10)
    assert c.ultimate_point(c.WinchModel("velocity", tau=0.2), 0.0)[0] == np.inf


@pytest.mark.parametrize("kind", ["velocity", "position"])
def test_ultimate_point_frequency_response(kind):
    w = c.WinchModel(kind, tau=0.3, gain=0.8)
    L = 0.07
    ku, tu = c.ultimate_point(w, L)
    s = 1j * 2 * np.pi / tu
    G = w.gain * np.exp(-s * L) / ((w.tau * s + 1) * (s if kind == "velocity" else 1.0))
    assert abs(ku * G) == pytest.approx(1.0, rel=1e-9)
    assert np.angle(G) == pytest.approx(np.pi, abs=1e-9) or np.angle(G) == pytest.approx(-np.pi, abs=1e-9)


def test_ultimate_gain_is_marginal_in_simulation():
    w = c.WinchModel("velocity", tau=0.2, gain=1.3)
    dt, delay = 0.005, 0.05
    ku, tu = c.ultimate_point(w, delay + dt / 2)
    t = np.arange(0.0, 20 * tu, dt)
    n = len(t)

    def growth(f):
        e = c.simulate_winch_loop(t, np.full(n, 0.01), c.PIDGains(f * ku), w, lengths_initial=0.0, delay=delay).length_error
        a1 = np.ptp(e[n // 4 : n // 2])
        a2 = np.ptp(e[3 * n // 4 :])
        return a2 / a1

    assert growth(0.9) < 0.5
    assert growth(1.1) > 2.0


def test_zn_rules_and_grid_tuning():
    w = c.WinchModel("velocity", tau=0.2, rate_limit=0.5, accel_limit=0.5)
    zn = c.tune_pid(w, delay=0.1, dt=0.05)
    ku, tu = zn.ultimate_gain, zn.ultimate_period
    assert zn.gains.kp == pytest.approx(0.6 * ku)
    assert zn.gains.ki == pytest.approx(0.6 * ku / (0.5 * tu))
    assert zn.gains.kd == pytest.approx(0.6 * ku * 0.125 * tu)
    g = c.tune_pid(w, delay=0.1, dt=0.05, method="grid", rule="no_overshoot", t_end=10.0)
    costs = g.table[:, 3]
    assert g.cost == np.min(costs)
    zn_row = np.argmin(np.abs(g.table[:, 0] - c._zn(ku, tu, "no_overshoot").kp) + np.abs(g.table[:, 1] - c._zn(ku, tu, "no_overshoot").ki)
                       + np.abs(g.table[:, 2] - c._zn(ku, tu, "no_overshoot").kd))
    assert g.cost <= costs[zn_row]
    # the chosen loop is stable on the reference it was tuned on
    t = np.arange(0.0, 20.0, 0.05)
    r = c.simulate_winch_loop(t, np.full_like(t, 0.01), g.gains, w, lengths_initial=0.0, delay=0.1)
    assert abs(r.length_error[-1]) < 1e-3


def test_reproductions_list():
    for item in c.VALUES:
        assert papers.entry(item)["status"] in papers.STATUSES
    assert list(c.VALUES.values())[0]() < 1e-9
