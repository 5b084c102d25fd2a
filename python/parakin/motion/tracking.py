"""Trajectory-tracking simulation with independent per-actuator PID loops (Su et al. 2001
§4, Eq. 46) for cable robots and H4 robots, and PID tuning.

Eq. (46): ``u_i = K_P (l_di − l_i) + K_I ∫(l_di − l_i) dt + K_D (l̇_di − l̇_i)``, one
controller per winch (H4: per linear actuator, with ``q_i`` in place of ``l_i``).

What is modelled (a *model*: Su et al. give no gains, winch data or results)
----------------------------------------------------------------------------
* **Desired actuator values**: straight-line IK (Eq. 12) of the desired poses with the
  nominal geometry (H4: Eq. 11 on ``branch``); desired rates ``l̇_d = J [ṗ; ω]`` from the
  trajectory's twists (H4: ``q̇_d = J⁻¹ ẋ``, Eq. 35).
* **Controller**: discrete, sample time dt; integral ``I_k = Σ e_j dt`` with conditional
  integration (anti-windup: frozen while the command limit or the drive's rate/torque
  limit is active in the error's direction); derivative from the backward difference of
  the measured values, optionally first-order filtered (``LaserModel.rate_filter``); output
  clipped at ``±WinchModel.u_limit``; optional feed-forward.
* **Winch / actuator** (:class:`WinchModel`): ``"velocity"`` (speed-controlled drum,
  ``τ v̇ + v = K u``, ``l̇ = v``) or ``"position"`` (``τ l̇ + (l − l₀) = K u``); exact
  zero-order-hold update while unsaturated; rate ``|l̇| ≤ rate_limit`` and torque
  ``|l̈| ≤ accel_limit`` saturations, every clip flagged.
* **Laser positioning** (:class:`LaserModel`): the actual pose ``delay`` s ago (whole
  samples) plus Gaussian noise (position per axis [m], orientation as a rotation vector
  [rad]; H4: on θ), converted to actuator values by the *nominal* IK.
* **Cabin / nacelle response: quasi-static**. Cable robot: the pose is the straight-line
  FK (Newton, Rust) of the paid-out lengths minus an optional sag offset (arc − chord per
  cable) with the *true* geometry (``true_robot``, default the nominal one). The sag
  offset is ``sag_offset(pose) -> (m,)`` evaluated at the previous pose and refined once
  (two FK passes per sample), or ``"catenary"``: the catenary model
  (:func:`parakin.cable.accuracy.sag_length_offset`) evaluated along the desired trajectory
  about once per second and interpolated in time. H4: the pose is the FK (Newton on the
  closure equations, Eq. 14, warm start) of the actual actuator positions. **Not modelled**:
  cabin/cable dynamics, vibration, cable elasticity, the motor load of the cable tension.
* **Slack**: for cable robots the tensions that hold the platform weight at the actual
  pose, ``Jᵀ f = w`` (least squares for m > 6), are computed each sample; a cable with
  ``f_i < f_min,i`` (or ≤ 0) is flagged slack (a straight-cable quasi-static model cannot
  push: the flag says the pose is not statically feasible).

Because the loop closes on the *measured pose*, integral action removes sag and geometry
errors up to what the laser sees. Eq. (46) compares the delayed measurement with the
current reference, so with a delayed laser the cabin runs *ahead* by ≈ twist × delay;
``match_delay=True`` compares with the reference delayed by the same number of samples.
Deterministic for a given ``seed``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

import parakin._core as _core
import parakin._validate as V
from ..cable.accuracy import sag_length_offset
from ..errors import InputError
from ..geometry import pose_error, pose_to_rotation, rotvec_to_matrix
from ..status import Status
from . import control as _rc
from .control import FAST_LASER, FAST_WINCH, LaserModel, PIDGains, Tuning, WinchModel, ZN_RULES, ultimate_point
from .trajectories import Trajectory


@dataclass
class TrackingResult:
    """Output of :func:`simulate_tracking` (time along axis 0).

    ``t`` (N,); ``pose_desired``, ``pose_actual``, ``pose_measured`` (N, k);
    ``pose_error`` (N, k): cable ``[p_a − p_d, φ]`` with ``R_a = exp([φ]×) R_d``; H4
    ``X_a − X_d``; ``desired``, ``actual``, ``measured`` (N, m): actuator values (cable
    lengths [m] / H4 q); ``length_error`` (N, m): desired minus nominal IK of the actual
    pose (noise-free); ``measured_error`` (N, m): what the controllers see; ``u``,
    ``u_unsaturated`` (N, m); ``saturated`` {"command", "rate", "accel"} (N, m) bool and
    ``saturation_events`` (m,) counts of episodes; ``tensions`` (N, m) [N] and ``slack``
    (N, m) bool, ``slack_events`` (m,) (cable robots; H4: None / zeros); ``fk_status``
    (N,); summaries ``rms_position_error``, ``max_position_error``,
    ``rms_orientation_error``, ``rms_length_error`` (m,), ``control_effort`` (m,) RMS of u.
    """

    kind: str
    t: np.ndarray
    pose_desired: np.ndarray
    pose_actual: np.ndarray
    pose_measured: np.ndarray
    pose_error: np.ndarray
    desired: np.ndarray
    actual: np.ndarray
    measured: np.ndarray
    length_error: np.ndarray
    measured_error: np.ndarray
    u: np.ndarray
    u_unsaturated: np.ndarray
    saturated: dict
    saturation_events: dict
    tensions: np.ndarray | None
    slack: np.ndarray
    slack_events: np.ndarray
    fk_status: np.ndarray
    rms_position_error: float = 0.0
    max_position_error: float = 0.0
    rms_orientation_error: float = 0.0
    rms_length_error: np.ndarray = field(default_factory=lambda: np.zeros(0))
    control_effort: np.ndarray = field(default_factory=lambda: np.zeros(0))

    # cable-robot names
    lengths_desired = property(lambda self: self.desired)
    lengths_actual = property(lambda self: self.actual)
    lengths_measured = property(lambda self: self.measured)

    @property
    def fk_converged(self):
        return self.fk_status == Status.OK


def _uniform(trajectory, dt):
    if isinstance(trajectory, Trajectory):
        tr = trajectory
    elif isinstance(trajectory, tuple) and len(trajectory) in (2, 3):
        tr = Trajectory(*trajectory)
    else:
        raise InputError("trajectory must be a parakin.Trajectory or a (times, poses[, twists]) tuple")
    if dt is not None:
        tr = tr.resample(dt)
    elif not tr.is_uniform():
        d = np.diff(tr.times)
        tr = tr.resample(float(np.min(d)))
    return tr


def _events(flags):
    f = np.asarray(flags, bool)
    return (np.sum(f[1:] & ~f[:-1], axis=0) + f[0]).astype(int)


def _noise(seed, n, sig_p, sig_a, na):
    rng = np.random.default_rng(seed)
    return rng.standard_normal((n, 3)) * sig_p, rng.standard_normal((n, na)) * sig_a


def simulate_tracking(robot, trajectory, gains=None, winch=None, laser=None, seed=0, *, dt=None, sag_offset=None,
                      true_robot=None, initial_pose=None, feedforward=False, match_delay=False, branch=1):
    """Track ``trajectory`` with independent PID actuator loops (Eq. 46); see the module
    docstring for exactly what is modelled.

    ``robot``: a :class:`CableRobot` or :class:`H4`; ``trajectory``: a
    :class:`parakin.Trajectory` (resampled to ``dt`` if given, or to its smallest step if
    not uniform) or a ``(times, poses[, twists])`` tuple; ``gains``: :class:`PIDGains`
    (scalars or per actuator; default Ziegler-Nichols "no_overshoot" from
    :func:`tune_pid` for the winch and laser delay); ``winch``: :class:`WinchModel`
    (default 0.2 s velocity drive, no limits); ``laser``: :class:`LaserModel` (default
    ideal); ``sag_offset``: None, a callable ``pose -> (m,)`` or ``"catenary"`` (cable
    robots); ``true_robot``: the real robot (geometry errors), default ``robot``;
    ``initial_pose``: actual start pose (default the first desired pose). Returns a
    :class:`TrackingResult`; identical for identical ``seed``.
    """
    tr = _uniform(trajectory, dt)
    winch = winch or WinchModel()
    laser = laser or LaserModel()
    if not isinstance(winch, WinchModel) or not isinstance(laser, LaserModel):
        raise InputError("winch must be a WinchModel and laser a LaserModel")
    if laser.delay < 0 or laser.sigma_position < 0 or laser.sigma_angle < 0 or laser.rate_filter < 0:
        raise InputError("laser delay, noise and rate filter must be >= 0")
    step = float(tr.times[1] - tr.times[0])
    if gains is None:
        gains = tune_pid(winch, delay=laser.delay, dt=step, rule="no_overshoot").gains
    if robot.kind == "cable":
        if tr.dof != 6:
            raise InputError("a cable robot needs (N, 6) poses")
        return _simulate_cable(robot, tr, gains, winch, laser, V.integer(seed, "seed", 0, 2**64 - 1), sag_offset, true_robot or robot,
                               initial_pose, feedforward, match_delay)
    if robot.kind == "h4":
        if tr.dof != 4:
            raise InputError("an H4 needs (N, 4) poses")
        if sag_offset is not None:
            raise InputError("sag_offset applies to cable robots only")
        return _simulate_h4(robot, tr, gains, winch, laser, V.integer(seed, "seed", 0, 2**64 - 1), true_robot or robot, initial_pose,
                            feedforward, match_delay, branch)
    raise InputError(f"unknown robot kind {getattr(robot, 'kind', None)!r}")


def _catenary_offset_fn(robot, tr):
    """Sag offset (arc − chord) along the desired trajectory, ~1 s spacing, interpolated in time."""
    n = int(min(len(tr), max(2, np.ceil(tr.duration) + 1)))
    ts = np.linspace(tr.times[0], tr.times[-1], n)
    delta, _, _ = sag_length_offset(robot, tr.pose(ts))
    table = np.array([np.interp(tr.times, ts, delta[:, i]) for i in range(delta.shape[1])]).T
    return table


def _gravity_wrenches(robot, R):
    """Gravity wrenches [F; M about p] for rotations R (N, 3, 3): weight at p + R com."""
    F = np.array([0.0, 0.0, -robot.mass * robot.g])
    c = R @ robot.com
    return np.concatenate([np.broadcast_to(F, c.shape), np.cross(c, F)], axis=1)


def _rot(a, b, g):
    """R = Rz(a) Ry(b) Rx(g) (Eq. 11) for one pose (scalar math: fast in the time loop)."""
    sa, ca, sb, cb, sg, cg = math.sin(a), math.cos(a), math.sin(b), math.cos(b), math.sin(g), math.cos(g)
    return np.array([[ca * cb, ca * sb * sg - sa * cg, ca * sb * cg + sa * sg],
                     [sa * cb, sa * sb * sg + ca * cg, sa * sb * cg - ca * sg],
                     [-sb, cb * sg, cb * cg]])


def _zyx(R):
    """ZYX angles of one rotation matrix (same convention and gimbal rule as the reference)."""
    s = min(1.0, max(-1.0, -R[2, 0]))
    cb = math.hypot(R[0, 0], R[1, 0])
    if cb < 1e-10:
        return (math.atan2(-R[0, 1], R[1, 1]), math.copysign(math.pi / 2, s), 0.0)
    return (math.atan2(R[1, 0], R[0, 0]), math.atan2(s, cb), math.atan2(R[2, 1], R[2, 2]))


def _simulate_cable(robot, tr, gains, winch, laser, seed, sag_offset, true_robot, initial_pose, feedforward,
                    match_delay):
    t, pd = tr.times, tr.poses
    N, m = len(t), robot.n_cables
    step = float(t[1] - t[0])
    ld = robot.ik(pd)
    J = robot.jacobian(pd)
    ldd = np.einsum("nij,nj->ni", J, tr.twists)
    table = None
    if isinstance(sag_offset, str):
        if sag_offset != "catenary":
            raise InputError("sag_offset must be None, a callable or 'catenary'")
        table = _catenary_offset_fn(true_robot, tr)
        sag_fn = None
    else:
        sag_fn = sag_offset

    def offset(k, pose):
        if table is not None:
            return table[k]
        if sag_fn is None:
            return 0.0
        return np.asarray(sag_fn(pose), dtype=float)

    p_init = pd[0] if initial_pose is None else V.fixed(initial_pose, (6,), "initial_pose")
    l_init = true_robot.ik(p_init) + offset(0, p_init)
    nd = int(round(laser.delay / step))
    noise_p, noise_r = _noise(seed, N, laser.sigma_position, laser.sigma_angle, 3)
    noise_R = rotvec_to_matrix(noise_r)
    pose_act = np.zeros((N, 6))
    pose_meas = np.zeros((N, 6))
    fk_status = np.zeros(N, np.uint8)
    state = {"pose": np.array(p_init, dtype=float)}
    tm = true_robot._model
    base, plat = robot.base, robot.platform
    passes = 1 if (sag_fn is None) else 2

    def measure(k, lk):
        pose = state["pose"]
        st = Status.OK
        for _ in range(passes):
            chord = (lk - offset(k, pose)).reshape(1, -1)
            P, _, S = _core.accuracy_cable_fk(tm, chord, pose.reshape(1, 6), 50, 1)
            if S[0] == Status.OK or S[0] == Status.NOT_CONVERGED:
                pose = P[0]
            st = int(S[0])
        state["pose"] = pose
        pose_act[k], fk_status[k] = pose, st
        j = max(k - nd, 0)
        pj = pose_act[j]
        Rm = noise_R[k] @ _rot(pj[3], pj[4], pj[5])
        pm = pj[:3] + noise_p[k]
        pose_meas[k, :3] = pm
        pose_meas[k, 3:] = _zyx(Rm)
        return np.sqrt(np.sum((pm + plat @ Rm.T - base) ** 2, axis=-1))

    ref, rref = (_rc._delayed(ld, nd), _rc._delayed(ldd, nd)) if match_delay else (ld, ldd)
    o = _rc._pid_loop(t, ref, rref, gains, winch, l_init, measure, feedforward, laser.rate_filter)
    perr = pose_error(pose_act, pd)
    lerr = ld - robot.ik(pose_act)
    # tensions holding the weight at the actual pose (true geometry): Jᵀ f = w
    Ja = true_robot.jacobian(pose_act)
    W = _gravity_wrenches(true_robot, pose_to_rotation(pose_act))
    if m == 6:
        f = np.linalg.solve(np.swapaxes(Ja, 1, 2), W[..., None])[..., 0]
    else:
        f = np.einsum("nij,nj->ni", np.linalg.pinv(np.swapaxes(Ja, 1, 2)), W)
    slack = (f <= 0) | (f < true_robot.f_min)
    sat = {"command": o.sat_u, "rate": o.sat_rate, "accel": o.sat_acc}
    pos = np.linalg.norm(perr[:, :3], axis=1)
    return TrackingResult(
        "cable", t, pd, pose_act, pose_meas, perr, ld, o.l_act, o.l_meas, lerr, ld - o.l_meas, o.u, o.u_raw, sat,
        {k: _events(v) for k, v in sat.items()}, f, slack, _events(slack), fk_status,
        rms_position_error=float(np.sqrt(np.mean(pos**2))), max_position_error=float(pos.max()),
        rms_orientation_error=float(np.sqrt(np.mean(np.sum(perr[:, 3:] ** 2, -1)))),
        rms_length_error=np.sqrt(np.mean(lerr**2, 0)), control_effort=np.sqrt(np.mean(o.u**2, 0)))


def _h4_fk(robot, q, x0, max_iter=50):
    """H4 FK by Newton on the closure ``|B_i(X) − P_i − q_i z_i|² = M_i²`` (Eq. 14)."""
    Pz, Z, M = robot.rail_origins, robot.rail_dirs, robot.rod_lengths
    h, d, e1, e2 = robot.h, robot.d, robot.e1, robot.e2
    x = np.array(x0, dtype=float)
    scale = float(np.max(M)) ** 2
    for _ in range(max_iter + 1):
        c, s = np.cos(x[3]), np.sin(x[3])
        B = np.column_stack([x[0] + h * e1 * c, x[1] + h * e1 * s + d * e2, np.full(4, x[2])])
        AB = B - (Pz + q[:, None] * Z)
        F = np.einsum("ij,ij->i", AB, AB) - M**2
        if np.max(np.abs(F)) <= 1e-14 * scale:
            break
        dB = np.column_stack([-h * e1 * s, h * e1 * c, np.zeros(4)])
        Jx = np.column_stack([AB, np.einsum("ij,ij->i", AB, dB)])
        try:
            x = x + np.linalg.solve(2.0 * Jx, -F)
        except np.linalg.LinAlgError:
            return x, Status.SINGULAR
    ok = np.isfinite(F).all() and np.max(np.abs(F)) <= 1e-9 * scale
    return x, (Status.OK if ok else Status.NOT_CONVERGED)


def _simulate_h4(robot, tr, gains, winch, laser, seed, true_robot, initial_pose, feedforward, match_delay, branch):
    t, pd = tr.times, tr.poses
    N = len(t)
    step = float(t[1] - t[0])
    ik = robot.ik_full(pd, branch)
    if np.any(ik.status != Status.OK):
        k = int(np.flatnonzero(ik.status != Status.OK)[0])
        raise InputError(f"desired pose at t = {t[k]:g} s is unreachable (status {int(ik.status[k])})")
    qd = ik.q
    Ji, st = robot.inverse_jacobian(pd, branch)
    if np.any(st != Status.OK):
        raise InputError("the desired trajectory crosses a serial singularity (J⁻¹ undefined)")
    qdd = np.einsum("nij,nj->ni", Ji, tr.twists)
    p_init = pd[0] if initial_pose is None else V.fixed(initial_pose, (4,), "initial_pose")
    q_init = true_robot.ik(p_init, branch)
    nd = int(round(laser.delay / step))
    noise_p, noise_a = _noise(seed, N, laser.sigma_position, laser.sigma_angle, 1)
    pose_act = np.zeros((N, 4))
    pose_meas = np.zeros((N, 4))
    fk_status = np.zeros(N, np.uint8)
    state = {"pose": np.array(p_init, dtype=float)}

    def measure(k, qk):
        x, s = _h4_fk(true_robot, qk, state["pose"])
        state["pose"] = x
        pose_act[k], fk_status[k] = x, s
        j = max(k - nd, 0)
        pm = pose_act[j].copy()
        pm[:3] += noise_p[k]
        pm[3] += noise_a[k, 0]
        pose_meas[k] = pm
        qm = robot.ik_full(pm[None, :], branch).q[0]
        return np.where(np.isfinite(qm), qm, qk)

    ref, rref = (_rc._delayed(qd, nd), _rc._delayed(qdd, nd)) if match_delay else (qd, qdd)
    o = _rc._pid_loop(t, ref, rref, gains, winch, q_init, measure, feedforward, laser.rate_filter)
    perr = pose_act - pd
    qa_nom = robot.ik_full(pose_act, branch).q
    lerr = qd - qa_nom
    sat = {"command": o.sat_u, "rate": o.sat_rate, "accel": o.sat_acc}
    pos = np.linalg.norm(perr[:, :3], axis=1)
    slack = np.zeros((N, 4), bool)
    return TrackingResult(
        "h4", t, pd, pose_act, pose_meas, perr, qd, o.l_act, o.l_meas, lerr, qd - o.l_meas, o.u, o.u_raw, sat,
        {k: _events(v) for k, v in sat.items()}, None, slack, np.zeros(4, int), fk_status,
        rms_position_error=float(np.sqrt(np.mean(pos**2))), max_position_error=float(pos.max()),
        rms_orientation_error=float(np.sqrt(np.mean(perr[:, 3] ** 2))),
        rms_length_error=np.sqrt(np.mean(lerr**2, 0)), control_effort=np.sqrt(np.mean(o.u**2, 0)))


def tune_pid(winch=None, delay=None, dt=0.01, method="zn", rule="no_overshoot", *, laser=None, reference=None,
             t_end=None, grid=None) -> Tuning:
    """Tune K_P, K_I, K_D for one actuator loop.

    ``method="zn"``: Ziegler-Nichols ultimate-cycle ``rule`` (``ZN_RULES``: "P", "PI",
    "classic", "no_overshoot") on the linear winch with the effective delay
    ``L = delay + dt/2`` (measurement delay plus zero-order hold); ``"grid"``: simulate the
    winch loop with its saturations on a step + ramp reference over a gain grid (default
    0.25-1.5× the ZN gains) and keep the least RMS error. ``delay`` defaults to
    ``laser.delay`` (or 0). Returns ``Tuning`` (``.gains``, ``.ultimate_gain``,
    ``.ultimate_period``, ``.cost``, ``.table``). Zero delay has no finite ultimate gain:
    give a grid.
    """
    if delay is None:
        delay = 0.0 if laser is None else laser.delay
    if rule not in ZN_RULES:
        raise InputError(f"rule must be one of {sorted(ZN_RULES)}, got {rule!r}")
    if not float(dt) > 0:
        raise InputError("dt must be > 0")
    try:
        return _rc.tune_pid(winch or WinchModel(), float(delay), float(dt), method, rule, reference, t_end, grid)
    except ValueError as exc:
        raise InputError(str(exc)) from None


__all__ = [
    "PIDGains",
    "WinchModel",
    "LaserModel",
    "Tuning",
    "TrackingResult",
    "FAST_WINCH",
    "FAST_LASER",
    "ZN_RULES",
    "simulate_tracking",
    "tune_pid",
    "ultimate_point",
]
