"""Per-winch PID tracking control of a cable robot: Su et al. (2001) Sec. 4, Eq. (46).

Eq. (46):  ``u_i = K_P (l_di - l_i) + K_I int (l_di - l_i) dt + K_D (ldot_di - ldot_i)``,
one independent controller per winch; ``l_di`` from the approximate (straight-line)
kinematics of the desired pose, ``l_i`` from the cabin pose measured by a laser
positioning system (Fig. 7).

What is simulated (all of it is a *model*, the paper gives no gains, winch data or results)

* Desired lengths: straight-line IK (Eq. 12) of the desired poses, nominal geometry; desired
  rates from the desired twist (``l_dot = J [pdot; omega]``) or by central differences.
* Controller (discrete, sample time dt): ``e_k = l_d,k - l_m,k``,
  ``u_k = K_P e_k + K_I I_k + K_D (ldot_d,k - ldot_m,k)`` with ``I_k = sum_{j<=k} e_j dt``
  (conditional integration: frozen while the command, or the drive's rate/torque limit,
  is saturated in the error's direction), ``ldot_m`` the backward difference of the measured lengths, optionally low-
  pass filtered; output clipped to +-u_limit. Optional feed-forward ``ldot_d / gain``.
* Winch (``WinchModel``): "velocity": ``tau vdot + v = gain u``, ``ldot = v`` (a speed-
  controlled drum, integrator + lag); "position": ``tau ldot + (l - l_0) = gain u`` (a
  first-order plant, used for the analytic step test). Exact zero-order-hold update while
  unsaturated; rate saturation ``|ldot| <= rate_limit`` and torque saturation modelled as
  ``|ldot_dot| <= accel_limit`` (torque / inertia; the cable-tension load on the motor is
  not modelled). Every clip is flagged.
* Laser positioning (``LaserModel``): the actual pose delayed by ``delay`` (whole samples)
  plus Gaussian noise (position per axis, orientation as a rotation vector), converted to
  lengths by the nominal straight-line IK.
* Cabin: quasi-static. The pose is the straight-line forward kinematics (Newton,
  ``accuracy.cable_fk``) of the actual paid-out lengths minus an optional sag offset
  ``sag_offset(pose) -> (m,)`` (arc minus chord length); cabin dynamics, cable elasticity,
  vibration and catenary statics are not modelled (pass a sag offset to mimic sag). The
  "true" geometry may differ from the nominal one the controller uses.

Because the controller closes the loop on the *measured pose*, a sag offset or geometry
error is compensated in the lengths (the pose converges) up to what the laser sees.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .kinematics import cable_ik, cable_jacobian
from .trajectory import (
    fast_2001_geometry,
    fast_2001_trajectory,
    fast_2001_twist,
    pose_error,
    pose_to_rotation,
    rotation_to_pose,
    rotvec_to_matrix,
)


# --------------------------------------------------------------------------------------
# models
# --------------------------------------------------------------------------------------
@dataclass
class WinchModel:
    """Winch actuator model (see module docstring). Units: u is whatever the gain maps to
    m/s ("velocity") or m ("position"); limits in m/s, m/s^2 and units of u."""

    kind: str = "velocity"
    tau: float = 0.2
    gain: float = 1.0
    rate_limit: float = np.inf
    accel_limit: float = np.inf
    u_limit: float = np.inf

    def __post_init__(self):
        if self.kind not in ("velocity", "position"):
            raise ValueError("kind must be 'velocity' or 'position'")
        if self.tau < 0 or self.gain <= 0:
            raise ValueError("tau >= 0 and gain > 0 required")

    def step(self, l, v, u, dt, l0):
        """One sample: state (l, v) under held input u -> (l, v, rate_flag, accel_flag)."""
        a = np.exp(-dt / self.tau) if self.tau > 0 else 0.0
        if self.kind == "velocity":
            ku = self.gain * u
            v_new = a * v + (1 - a) * ku
            dl_exact = ku * dt + (v - ku) * self.tau * (1 - a)
        else:
            target = l0 + self.gain * u
            l_new = target + a * (l - target)
            dl_exact = l_new - l
            v_new = dl_exact / dt
        acc_flag = np.abs(v_new - v) > self.accel_limit * dt
        v_new = np.clip(v_new, v - self.accel_limit * dt, v + self.accel_limit * dt)
        rate_flag = np.abs(v_new) > self.rate_limit
        v_new = np.clip(v_new, -self.rate_limit, self.rate_limit)
        clipped = acc_flag | rate_flag
        if self.kind == "velocity":
            dl = np.where(clipped, 0.5 * (v + v_new) * dt, dl_exact)
        else:
            dl = np.where(clipped, v_new * dt, dl_exact)
        return l + dl, v_new, rate_flag, acc_flag


@dataclass
class LaserModel:
    """Laser positioning system: delay (s, rounded to whole samples), Gaussian noise on the
    measured position (m, per axis) and orientation (rad, rotation-vector components), and
    the time constant (s) of a first-order filter on the length-rate estimate (0 = none)."""

    sigma_position: float = 0.0
    sigma_angle: float = 0.0
    delay: float = 0.0
    rate_filter: float = 0.0


@dataclass
class PIDGains:
    kp: float | np.ndarray = 1.0
    ki: float | np.ndarray = 0.0
    kd: float | np.ndarray = 0.0


# --------------------------------------------------------------------------------------
# the discrete loop shared by the SISO and the cabin simulations
# --------------------------------------------------------------------------------------
@dataclass
class _LoopOut:
    l_act: np.ndarray
    v_act: np.ndarray
    l_meas: np.ndarray
    u: np.ndarray
    u_raw: np.ndarray
    sat_u: np.ndarray
    sat_rate: np.ndarray
    sat_acc: np.ndarray


def _pid_loop(t, l_d, ld_dot, gains, winch, l_init, measure, feedforward, rate_filter):
    N, m = l_d.shape
    dt = float(t[1] - t[0]) if N > 1 else 1.0
    kp, ki, kd = (np.broadcast_to(np.asarray(g, dtype=float), (m,)) for g in (gains.kp, gains.ki, gains.kd))
    l_act = np.zeros((N, m))
    v_act = np.zeros((N, m))
    l_meas = np.zeros((N, m))
    u = np.zeros((N, m))
    u_raw = np.zeros((N, m))
    sat_u = np.zeros((N, m), bool)
    sat_r = np.zeros((N, m), bool)
    sat_a = np.zeros((N, m), bool)
    l_act[0] = l_init
    l0 = np.array(l_init, dtype=float)
    integ = np.zeros(m)
    rate_est = np.zeros(m)
    beta = np.exp(-dt / rate_filter) if rate_filter > 0 else 0.0
    for k in range(N):
        l_meas[k] = measure(k, l_act[k])
        if k > 0:
            raw = (l_meas[k] - l_meas[k - 1]) / dt
            rate_est = beta * rate_est + (1 - beta) * raw
        e = l_d[k] - l_meas[k]
        edot = ld_dot[k] - rate_est
        integ_try = integ + e * dt
        ff = 0.0
        if feedforward:
            ff = ld_dot[k] / winch.gain if winch.kind == "velocity" else (l_d[k] - l0) / winch.gain
        ur = kp * e + ki * integ_try + kd * edot + ff
        uc = np.clip(ur, -winch.u_limit, winch.u_limit)
        su = uc != ur
        # conditional integration (anti-windup): do not integrate into a saturation, be it
        # the command limit or the drive's rate/torque limit reported at this sample
        act_sat = (sat_r[k] | sat_a[k]) & (np.sign(e) == np.sign(v_act[k]))
        hold = (su & (np.sign(e) == np.sign(ur))) | act_sat
        integ = np.where(hold, integ, integ_try)
        if np.any(hold):
            ur = kp * e + ki * integ + kd * edot + ff
            uc = np.clip(ur, -winch.u_limit, winch.u_limit)
            su = uc != ur
        u[k], u_raw[k], sat_u[k] = uc, ur, su
        if k + 1 < N:
            l_act[k + 1], v_act[k + 1], sat_r[k + 1], sat_a[k + 1] = winch.step(l_act[k], v_act[k], uc, dt, l0)
    return _LoopOut(l_act, v_act, l_meas, u, u_raw, sat_u, sat_r, sat_a)


def _delayed(x, nd):
    """x shifted by nd samples (held at the first value)."""
    if nd <= 0:
        return x
    return np.concatenate([np.repeat(x[:1], nd, axis=0), x[:-nd]], axis=0)


def _events(flags):
    """Number of saturation episodes (rising edges) per winch."""
    f = np.asarray(flags, bool)
    rising = f[1:] & ~f[:-1]
    return (rising.sum(0) + f[0]).astype(int)


@dataclass
class WinchLoopResult:
    t: np.ndarray
    lengths_desired: np.ndarray  # (N, m)
    lengths_actual: np.ndarray  # (N, m)
    lengths_measured: np.ndarray  # (N, m)
    length_error: np.ndarray  # (N, m) desired - actual
    rates_actual: np.ndarray  # (N, m)
    u: np.ndarray  # (N, m) applied controller output
    u_unsaturated: np.ndarray  # (N, m)
    saturated: dict  # "command", "rate", "accel": (N, m) bool
    saturation_events: dict  # same keys: (m,) number of episodes


def simulate_winch_loop(
    t,
    lengths_desired,
    gains,
    winch=None,
    lengths_initial=None,
    rates_desired=None,
    sigma_length=0.0,
    delay=0.0,
    rate_filter=0.0,
    feedforward=False,
    seed=0,
    match_delay=False,
):
    """Independent per-winch loops with the lengths measured directly (noise ``sigma_length``,
    ``delay`` s): Eq. (46) on the winch model alone, without the cabin. ``t`` uniform (N,),
    ``lengths_desired`` (N,) or (N, m). ``match_delay``: compare the measurement with the
    reference delayed by the same number of samples (see ``simulate_tracking``). Used for
    step responses and tuning."""
    t = np.asarray(t, dtype=float)
    ld = np.asarray(lengths_desired, dtype=float)
    squeeze = ld.ndim == 1
    ld = ld.reshape(len(t), -1)
    winch = winch or WinchModel()
    rd = np.gradient(ld, t, axis=0) if rates_desired is None else np.asarray(rates_desired, float).reshape(ld.shape)
    l_init = ld[0] if lengths_initial is None else np.broadcast_to(np.asarray(lengths_initial, float), ld.shape[1:])
    dt = t[1] - t[0]
    nd = int(round(delay / dt))
    rng = np.random.default_rng(seed)
    noise = rng.standard_normal(ld.shape) * sigma_length
    hist = np.zeros_like(ld)

    def measure(k, lk):
        hist[k] = lk
        return hist[max(k - nd, 0)] + noise[k]

    ref, rref = (_delayed(ld, nd), _delayed(rd, nd)) if match_delay else (ld, rd)
    o = _pid_loop(t, ref, rref, gains, winch, l_init, measure, feedforward, rate_filter)
    sat = {"command": o.sat_u, "rate": o.sat_rate, "accel": o.sat_acc}
    res = WinchLoopResult(
        t, ld, o.l_act, o.l_meas, ld - o.l_act, o.v_act, o.u, o.u_raw, sat, {k: _events(v) for k, v in sat.items()}
    )
    if squeeze:
        for name in ("lengths_desired", "lengths_actual", "lengths_measured", "length_error", "rates_actual", "u", "u_unsaturated"):
            setattr(res, name, getattr(res, name)[:, 0])
        res.saturated = {k: v[:, 0] for k, v in res.saturated.items()}
        res.saturation_events = {k: int(v[0]) for k, v in res.saturation_events.items()}
    return res


# --------------------------------------------------------------------------------------
# cabin tracking simulation
# --------------------------------------------------------------------------------------
def _fk_single(base, plat, L, p, R, tol, max_iter, sag_offset):
    """Lean single-pose version of ``accuracy.cable_fk`` for the time loop (same Newton
    iteration: p += dp, R <- exp([phi]x) R). Returns (p, R, residuals)."""
    for it in range(max_iter + 1):
        target = L if sag_offset is None else L - sag_offset(rotation_to_pose(p, R))
        rb = plat @ R.T
        lv = p + rb - base
        n = np.sqrt(np.einsum("ij,ij->i", lv, lv))
        r = n - target
        if np.max(np.abs(r)) < tol or it == max_iter:
            break
        u = lv / n[:, None]
        mom = np.stack(
            [rb[:, 1] * u[:, 2] - rb[:, 2] * u[:, 1], rb[:, 2] * u[:, 0] - rb[:, 0] * u[:, 2], rb[:, 0] * u[:, 1] - rb[:, 1] * u[:, 0]],
            -1,
        )
        J = np.hstack([u, mom])
        d = np.linalg.solve(J, -r) if J.shape[0] == 6 else np.linalg.lstsq(J, -r, rcond=None)[0]
        p = p + d[:3]
        R = rotvec_to_matrix(d[3:]) @ R
    return p, R, r


@dataclass
class TrackingResult:
    t: np.ndarray
    pose_desired: np.ndarray  # (N, 6)
    pose_actual: np.ndarray  # (N, 6)
    pose_measured: np.ndarray  # (N, 6) laser output
    pose_error: np.ndarray  # (N, 6) [p_a - p_d, phi], R_a = exp(phi) R_d
    lengths_desired: np.ndarray  # (N, m) straight-line IK of the desired poses (nominal geometry)
    length_rates_desired: np.ndarray  # (N, m)
    lengths_actual: np.ndarray  # (N, m) paid-out lengths
    lengths_measured: np.ndarray  # (N, m) IK (nominal) of the laser poses
    length_error: np.ndarray  # (N, m) l_d - IK_nominal(actual pose): noise-free length error
    measured_length_error: np.ndarray  # (N, m) l_d - l_m: what the controllers see
    u: np.ndarray  # (N, m)
    u_unsaturated: np.ndarray  # (N, m)
    saturated: dict  # "command", "rate", "accel": (N, m) bool
    saturation_events: dict  # (m,) number of episodes per winch
    fk_converged: np.ndarray  # (N,) bool
    rms_position_error: float = 0.0
    rms_orientation_error: float = 0.0
    rms_length_error: np.ndarray = field(default_factory=lambda: np.zeros(0))
    control_effort: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (m,) RMS of u


def simulate_tracking(
    base,
    platform,
    t,
    poses_desired,
    gains,
    winch=None,
    laser=None,
    seed=0,
    rates_desired=None,
    true_base=None,
    true_platform=None,
    sag_offset=None,
    initial_pose=None,
    feedforward=False,
    match_delay=False,
):
    """Track a pose trajectory with six independent PID winch loops (Eq. 46).

    ``t`` (N,) uniform, ``poses_desired`` (N, 6) or a callable of t. ``rates_desired``:
    desired twists [pdot, omega] (N, 6) for ``ldot_d = J twist`` (else central
    differences of l_d). ``true_base``/``true_platform``: the real anchors (default the
    nominal ones). ``sag_offset(pose) -> (m,)``: paid-out minus chord length of the real
    cables. ``initial_pose``: actual start pose (default the first desired pose).
    ``match_delay``: compare the delayed measurement with the reference delayed by the same
    number of samples. Eq. (46) as printed (False) drives ``l(t - delay)`` to ``l_d(t)``,
    so the cabin runs *ahead* of the desired pose by about ``twist * delay`` (1.5 mm for
    Eq. 8 and a 0.1 s delay); with True it tracks ``l_d(t)``. Returns a ``TrackingResult``;
    deterministic for a given seed.
    """
    base = np.asarray(base, dtype=float)
    platform = np.asarray(platform, dtype=float)
    t = np.asarray(t, dtype=float)
    pd = poses_desired(t) if callable(poses_desired) else np.asarray(poses_desired, dtype=float)
    winch = winch or WinchModel()
    laser = laser or LaserModel()
    tb = base if true_base is None else np.asarray(true_base, dtype=float)
    tp = platform if true_platform is None else np.asarray(true_platform, dtype=float)
    N, m = len(t), base.shape[0]
    dt = t[1] - t[0]
    ld = cable_ik(base, platform, pd)[0]
    if rates_desired is None:
        ldd = np.gradient(ld, t, axis=0)
    else:
        ldd = np.einsum("nij,nj->ni", cable_jacobian(base, platform, pd), np.asarray(rates_desired, float))
    p_init = pd[0] if initial_pose is None else np.asarray(initial_pose, dtype=float)
    l_init = cable_ik(tb, tp, p_init)[0] + (0.0 if sag_offset is None else sag_offset(p_init))
    nd = int(round(laser.delay / dt))
    rng = np.random.default_rng(seed)
    noise_p = rng.standard_normal((N, 3)) * laser.sigma_position
    noise_r = rng.standard_normal((N, 3)) * laser.sigma_angle
    rot_act = np.zeros((N, 3, 3))
    noise_R = rotvec_to_matrix(noise_r)
    p_act = np.zeros((N, 3))
    p_meas = np.zeros((N, 3))
    rot_meas = np.zeros((N, 3, 3))
    res_max = np.zeros(N)
    state = {"p": np.array(p_init[:3], dtype=float), "R": pose_to_rotation(p_init)}

    def measure(k, lk):
        p, R, r = _fk_single(tb, tp, lk, state["p"], state["R"], 1e-10, 30, sag_offset)
        state["p"], state["R"] = p, R
        p_act[k], rot_act[k], res_max[k] = p, R, np.max(np.abs(r))
        j = max(k - nd, 0)
        Rm = noise_R[k] @ rot_act[j]
        pm = p_act[j] + noise_p[k]
        p_meas[k], rot_meas[k] = pm, Rm
        return np.linalg.norm(pm + platform @ Rm.T - base, axis=-1)

    ref, rref = (_delayed(ld, nd), _delayed(ldd, nd)) if match_delay else (ld, ldd)
    o = _pid_loop(t, ref, rref, gains, winch, l_init, measure, feedforward, laser.rate_filter)
    pose_act = rotation_to_pose(p_act, rot_act)
    pose_meas = rotation_to_pose(p_meas, rot_meas)
    conv = res_max < 1e-9
    perr = pose_error(pose_act, pd)
    sat = {"command": o.sat_u, "rate": o.sat_rate, "accel": o.sat_acc}
    lerr = ld - cable_ik(base, platform, pose_act)[0]
    return TrackingResult(
        t=t,
        pose_desired=pd,
        pose_actual=pose_act,
        pose_measured=pose_meas,
        pose_error=perr,
        lengths_desired=ld,
        length_rates_desired=ldd,
        lengths_actual=o.l_act,
        lengths_measured=o.l_meas,
        length_error=lerr,
        measured_length_error=ld - o.l_meas,
        u=o.u,
        u_unsaturated=o.u_raw,
        saturated=sat,
        saturation_events={k: _events(v) for k, v in sat.items()},
        fk_converged=conv,
        rms_position_error=float(np.sqrt(np.mean(np.sum(perr[:, :3] ** 2, -1)))),
        rms_orientation_error=float(np.sqrt(np.mean(np.sum(perr[:, 3:] ** 2, -1)))),
        rms_length_error=np.sqrt(np.mean(lerr**2, 0)),
        control_effort=np.sqrt(np.mean(o.u**2, 0)),
    )


# --------------------------------------------------------------------------------------
# tuning
# --------------------------------------------------------------------------------------
def _bisect(f, lo, hi, iters=200):
    """Root of an increasing function on [lo, hi] by bisection (no scipy dependency)."""
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if mid == lo or mid == hi:
            break
        if f(mid) < 0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def ultimate_point(winch, delay):
    """Ultimate gain and period (Ziegler-Nichols) of the linear winch with a pure delay
    ``delay`` (s) under proportional control: the frequency where the open-loop phase is
    -pi. "velocity": ``G = K e^{-sL} / (s (tau s + 1))``, phase condition
    ``atan(w tau) + w L = pi/2``, ``K_u = w sqrt(1 + w^2 tau^2) / K``; "position":
    ``G = K e^{-sL} / (tau s + 1)``, ``atan(w tau) + w L = pi``, ``K_u = sqrt(1 + w^2 tau^2)/K``.
    Returns (K_u, T_u = 2 pi / w); (inf, nan) if the phase never reaches -pi (L = 0)."""
    L, tau, K = float(delay), float(winch.tau), float(winch.gain)
    target = np.pi / 2 if winch.kind == "velocity" else np.pi
    if L <= 0:
        return np.inf, np.nan
    f = lambda w: np.arctan(w * tau) + w * L - target  # noqa: E731  (increasing in w)
    w = _bisect(f, 0.0, target / L)  # f(0) < 0 <= f(target / L)
    if winch.kind == "velocity":
        ku = w * np.sqrt(1 + (w * tau) ** 2) / K
    else:
        ku = np.sqrt(1 + (w * tau) ** 2) / K
    return float(ku), float(2 * np.pi / w)


#: Ziegler-Nichols ultimate-cycle rules: (Kp/Ku, Ti/Tu, Td/Tu); Ti = inf -> no integral.
ZN_RULES = {
    "P": (0.5, np.inf, 0.0),
    "PI": (0.45, 1 / 1.2, 0.0),
    "classic": (0.6, 0.5, 0.125),
    "no_overshoot": (0.2, 0.5, 1 / 3),
}


@dataclass
class Tuning:
    gains: PIDGains
    method: str
    ultimate_gain: float
    ultimate_period: float
    effective_delay: float
    cost: float | None = None
    table: np.ndarray | None = None  # grid: rows [kp, ki, kd, cost]


def _zn(ku, tu, rule):
    a, ti, td = ZN_RULES[rule]
    kp = a * ku
    return PIDGains(kp, 0.0 if not np.isfinite(ti) else kp / (ti * tu), kp * td * tu)


def tune_pid(winch=None, delay=0.0, dt=0.01, method="zn", rule="classic", reference=None, t_end=None, grid=None):
    """Tune K_P, K_I, K_D for one winch.

    ``method="zn"``: Ziegler-Nichols ultimate-cycle rule ``rule`` (``ZN_RULES``) on the
    linear winch with the effective delay ``L = delay + dt/2`` (measurement delay plus the
    zero-order hold). ``method="grid"``: simulate ``simulate_winch_loop`` (with the winch's
    saturations) on ``reference`` (callable t -> desired length deviation; default a
    1 cm step at 1 s followed by a 1 cm/s ramp from the half time) for every gain triple of
    ``grid`` (dict of arrays kp/ki/kd; default 0.25-1.5 x the ZN gains) and keep the one with
    the least RMS length error (unstable or non-finite runs cost inf).
    """
    winch = winch or WinchModel()
    L = float(delay) + dt / 2.0
    ku, tu = ultimate_point(winch, L)
    if method == "zn":
        if not np.isfinite(ku):
            raise ValueError("no finite ultimate gain (zero delay): Ziegler-Nichols is not applicable")
        return Tuning(_zn(ku, tu, rule), f"zn-{rule}", ku, tu, L)
    if method != "grid":
        raise ValueError("method must be 'zn' or 'grid'")
    if grid is None:
        if not np.isfinite(ku):
            raise ValueError("give an explicit grid when the ultimate gain is infinite")
        g0 = _zn(ku, tu, rule)
        grid = {
            "kp": g0.kp * np.array([0.25, 0.5, 1.0, 1.5]),
            "ki": g0.ki * np.array([0.0, 0.5, 1.0, 2.0]),
            "kd": g0.kd * np.array([0.0, 0.5, 1.0]),
        }
    t_end = t_end or max(10.0, 20 * (tu if np.isfinite(tu) else 1.0))
    t = np.arange(0.0, t_end + dt / 2, dt)
    if reference is None:
        half = t_end / 2
        reference = lambda s: 0.01 * (s >= 1.0) + 0.01 * np.maximum(s - half, 0.0)  # noqa: E731
    ref = np.asarray(reference(t), dtype=float)
    rows = []
    for kp in grid["kp"]:
        for ki in grid["ki"]:
            for kd in grid["kd"]:
                r = simulate_winch_loop(t, ref, PIDGains(kp, ki, kd), winch, lengths_initial=0.0, delay=delay)
                e = r.length_error
                cost = float(np.sqrt(np.mean(e**2))) if np.all(np.isfinite(e)) and np.max(np.abs(e)) < 1e3 else np.inf
                rows.append([kp, ki, kd, cost])
    table = np.array(rows)
    best = table[np.argmin(table[:, 3])]
    return Tuning(PIDGains(*best[:3]), "grid", ku, tu, L, float(best[3]), table)


# --------------------------------------------------------------------------------------
# FAST defaults and reproductions
# --------------------------------------------------------------------------------------
#: Illustrative FAST winch (not from the paper): speed-controlled drum, 0.2 s lag,
#: 0.5 m/s and 0.5 m/s^2 limits.
FAST_WINCH = WinchModel(kind="velocity", tau=0.2, gain=1.0, rate_limit=0.5, accel_limit=0.5)
#: Illustrative laser positioning system (not from the paper): 0.1 s delay, 2 mm and
#: 0.1 mrad (1 sigma) noise, 0.2 s rate filter.
FAST_LASER = LaserModel(sigma_position=0.002, sigma_angle=1e-4, delay=0.1, rate_filter=0.2)


def simulate_fast_2001(t_end=60.0, dt=0.05, gains=None, winch=FAST_WINCH, laser=FAST_LASER, seed=0, **kw):
    """The FAST preset tracking the Eq. (8) trajectory (``fast_2001_trajectory``) with the
    illustrative winch and laser; gains default to Ziegler-Nichols "no_overshoot"."""
    base, plat = fast_2001_geometry()
    t = np.arange(0.0, t_end + dt / 2, dt)
    if gains is None:
        gains = tune_pid(winch, laser.delay, dt, rule="no_overshoot").gains
    return simulate_tracking(
        base, plat, t, fast_2001_trajectory(t), gains, winch, laser, seed, rates_desired=fast_2001_twist(t), **kw
    )


def _decoupling_check():
    """Max |difference| (m) between the cabin simulation (exact geometry, no noise/delay)
    and six independent SISO winch loops fed with the same desired lengths."""
    base, plat = fast_2001_geometry()
    dt = 0.05
    t = np.arange(0.0, 20.0 + dt / 2, dt)
    poses = fast_2001_trajectory(t)
    g = PIDGains(2.0, 0.5, 0.1)
    w = WinchModel("velocity", tau=0.2)
    start = poses[0] + np.array([0.05, -0.03, 0.02, 0.001, 0.0, -0.001])
    full = simulate_tracking(base, plat, t, poses, g, w, rates_desired=fast_2001_twist(t), initial_pose=start)
    ldd = np.einsum("nij,nj->ni", cable_jacobian(base, plat, poses), fast_2001_twist(t))
    siso = simulate_winch_loop(t, full.lengths_desired, g, w, lengths_initial=full.lengths_actual[0], rates_desired=ldd)
    return float(np.max(np.abs(full.lengths_actual - siso.lengths_actual)))


def _fast_rms_position_mm():
    return simulate_fast_2001(t_end=60.0).rms_position_error * 1000.0


VALUES = {
    "Sec. 4 / Eq. (46): each winch controller is independent of the other five "
        "(max deviation, m, between the cabin simulation and six SISO loops)": _decoupling_check,
    "Sec. 1: tracking requirement 'state error of less than 4 mm' vs the simulated "
        "coarse-loop RMS position error (mm) on Eq. (8), illustrative winch/laser": _fast_rms_position_mm,
}
