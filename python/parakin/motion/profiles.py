"""Motion profiles: synchronised rest-to-rest moves, the FAST twist, numeric angular velocity.

* ``point_to_point(q0, q1, vmax, amax, dt, jmax=None)``: every coordinate follows
  ``q(t) = q0 + (q1 − q0) s(t)`` on one normalised minimum-time profile s: 0 → 1,
  trapezoidal (``jmax=None``) or jerk-limited double-S (Biagiotti & Melchiorri,
  *Trajectory Planning for Automatic Machines*, 2008, §3.4, zero boundary rates). The
  normalised limits are the tightest over the moving coordinates (``min_k vmax_k/|Δq_k|``, …),
  so no coordinate exceeds its own limit and all start and stop together.
* ``fast_2001_twist(t)``: the analytic twist ``[ṗ, ω]`` of ``fast_2001_trajectory``.
* ``angular_velocity(t, R)``: world angular velocity of sampled rotations by central
  differences of the rotation, ``ω_k ≈ log(R_{k+1} R_{k−1}ᵀ) / (t_{k+1} − t_{k−1})``.

The profile is built from its peak velocity and peak acceleration and stored as
constant-jerk pieces; s, ṡ, s̈ come from integrating the piecewise-linear acceleration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import PPoly

from .._display import result_display
from ..errors import InputError, ShapeError
from ..geometry import matrix_to_rotvec, rotation_zyx
from .fast2001 import FAST_RATE, FAST_VELOCITY


@dataclass
class Profile:
    """Normalised rest-to-rest profile s(t) ∈ [0, 1] made of constant-jerk pieces:
    ``durations`` (k,), ``jerks`` (k,), ``accel0`` (k,) the acceleration at each piece's
    start (a trapezoid jumps there)."""

    durations: np.ndarray
    jerks: np.ndarray
    accel0: np.ndarray

    @property
    def total_time(self) -> float:
        return float(np.sum(self.durations))

    def evaluate(self, t):
        """``(s, ṡ, s̈)`` at times ``t`` (any shape); clamped before 0, at rest (s = 1)
        from the end time on."""
        t = np.asarray(t, dtype=float)
        T = self.total_time
        if T <= 0.0:
            one = np.ones_like(t)
            return one, np.zeros_like(t), np.zeros_like(t)
        br = np.concatenate([[0.0], np.cumsum(self.durations)])
        acc = PPoly(np.stack([self.jerks, self.accel0]), br, extrapolate=False)
        vel = acc.antiderivative()
        pos = vel.antiderivative()
        tc = np.clip(t, 0.0, T)
        s, v, a = pos(tc), vel(tc), acc(tc)
        done = t >= T
        return np.where(done, 1.0, s), np.where(done, 0.0, v), np.where(done, 0.0, a)


def _rest():
    return Profile(np.zeros(1), np.zeros(1), np.zeros(1))


def trapezoid(vmax, amax):
    """Minimum-time rest-to-rest profile over a unit distance with velocity and
    acceleration limits: peak velocity ``v = min(vmax, √amax)`` (a triangle when the
    limit is not reached), ramps of ``v/amax``, cruise ``1/v − v/amax``."""
    cruise = float(vmax) < float(np.sqrt(amax))
    v = float(vmax) if cruise else float(np.sqrt(amax))
    ta = v / amax
    tc = max(1.0 / v - ta, 0.0) if cruise else 0.0
    return Profile(np.array([ta, tc, ta]), np.zeros(3), np.array([amax, 0.0, -amax]))


def double_s(vmax, amax, jmax):
    """Minimum-time jerk-limited rest-to-rest profile over a unit distance.

    Chosen by peak velocity v and peak acceleration a = min(amax, √(v jmax)): the speed-up
    takes ``a/jmax + v/a`` and covers half of its duration times v. Largest admissible v:
    vmax if the speed-up and slow-down fit in the distance, else the root of
    ``v (a/jmax + v/a) = 1`` — with a = amax a quadratic in v, with a = √(v jmax)
    ``v = (√jmax / 2)^(2/3)``."""
    vmax, amax, jmax = float(vmax), float(amax), float(jmax)

    def peak_acc(v):
        return min(amax, np.sqrt(v * jmax))

    def ramp(v):
        a = peak_acc(v)
        return a / jmax + v / a

    v = vmax
    cruise = v * ramp(v) <= 1.0
    if not cruise:
        # acceleration limit reached: v^2 / amax + v amax / jmax - 1 = 0, i.e. with r = amax/jmax
        # v = amax (-r + sqrt(r^2 + 4/amax)) / 2 = 2 / (r + sqrt(r^2 + 4/amax)) (no cancellation,
        # no overflow of r^2)
        r = amax / jmax
        v = 2.0 / (r + float(np.hypot(r, 2.0 / np.sqrt(amax))))
        if v * jmax < amax * amax:  # acceleration limit not reached after all
            v = (np.sqrt(jmax) / 2.0) ** (2.0 / 3.0)
    a = peak_acc(v)
    tj = a / jmax
    tca = max(v / a - tj, 0.0) if a == amax else 0.0
    tv = max(1.0 / v - ramp(v), 0.0) if cruise else 0.0
    d = np.array([tj, tca, tj, tv, tj, tca, tj])
    jerks = np.array([jmax, 0.0, -jmax, 0.0, -jmax, 0.0, jmax])
    acc0 = np.array([0.0, a, a, 0.0, 0.0, -a, -a])
    return Profile(d, jerks, acc0)


#: Most samples a trajectory may hold (80 MB per coordinate column of float64).
MAX_SAMPLES = 10_000_000


def sample_count(duration, dt) -> int:
    """``floor(duration / dt)`` (+ 1e-9 against rounding) when it gives at most
    :data:`MAX_SAMPLES` samples, else :class:`InputError` naming the count."""
    n = duration / dt + 1e-9
    if not np.isfinite(n) or n + 1 > MAX_SAMPLES:
        raise InputError(f"a duration of {duration:g} s sampled every {dt:g} s gives {n:.3g} samples, more than "
                         f"{MAX_SAMPLES}: use a larger dt", name="dt")
    return int(np.floor(n))


def _distance(prof) -> float:
    """Distance a normalised profile covers (1 when its limits are representable):
    constant-jerk pieces integrated in closed form."""
    s = v = 0.0
    for d, j, a in zip(prof.durations, prof.jerks, prof.accel0):
        s += v * d + a * d * d / 2.0 + j * d**3 / 6.0
        v += a * d + j * d * d / 2.0
    return float(s)


def _omega_from_euler_rates(angles, rates):
    """World angular velocity of ``R = Rz(α) Ry(β) Rx(γ)`` from the angle rates:
    ``ω = α̇ e_z + β̇ Rz(α) e_y + γ̇ R e_x`` (each rate turns about its axis as moved by the
    rotations to its left)."""
    al = angles[..., 0]
    R = rotation_zyx(angles[..., 0], angles[..., 1], angles[..., 2])
    ez = np.zeros(al.shape + (3,))
    ez[..., 2] = 1.0
    ey = np.stack([-np.sin(al), np.cos(al), np.zeros_like(al)], -1)
    return rates[..., :1] * ez + rates[..., 1:2] * ey + rates[..., 2:3] * R[..., :, 0]


@result_display
@dataclass
class PointToPoint:
    """Result of :func:`point_to_point`: ``times`` (N,), ``poses``, ``pose_rates``,
    ``pose_accels`` (N, k), ``rates`` (N, k) = ``[ṗ, ω]`` (world ω) for k = 6 else the pose
    rates, ``duration`` [s], ``profile``."""

    times: np.ndarray
    poses: np.ndarray
    pose_rates: np.ndarray
    pose_accels: np.ndarray
    rates: np.ndarray
    duration: float
    profile: Profile


def point_to_point(q0, q1, vmax, amax, dt, jmax=None) -> PointToPoint:
    """Synchronised minimum-time rest-to-rest move from ``q0`` to ``q1`` (k,).

    ``vmax``, ``amax`` (and ``jmax`` for double-S) are positive scalars or (k,)
    per-coordinate limits. Sampled at ``0, dt, 2 dt, …`` with the end time always included."""
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
    if q0.ndim != 1 or q1.shape != q0.shape:
        raise ShapeError(f"q0, q1: expected two poses of the same shape (k,), got {q0.shape} and {q1.shape}",
                         name="q0", expected="(k,)", got=q0.shape)
    k = q0.size
    lim = {n: np.broadcast_to(np.asarray(x, dtype=float), (k,)) for n, x in (("vmax", vmax), ("amax", amax))
           + ((("jmax", jmax),) if jmax is not None else ())}
    for n, x in lim.items():
        if not np.all(x > 0):
            raise InputError(f"{n} must be positive", name=n)
    dt = float(dt)
    if not (dt > 0 and np.isfinite(dt)):
        raise InputError("dt must be a positive finite time step", name="dt")
    dq = q1 - q0
    span = np.abs(dq)
    mv = span > 0
    if not np.any(mv):
        prof = _rest()
    else:
        with np.errstate(all="ignore"):
            scaled = {n: float(np.min(x[mv] / span[mv])) for n, x in lim.items()}
        bad = [n for n, v in scaled.items() if not (0.0 < v < np.inf)]
        if bad:
            raise InputError(f"{', '.join(bad)}: the limits relative to the distance {float(np.max(span)):g} are not "
                             "representable (a zero or infinite normalised limit)", name=bad[0])
        try:
            with np.errstate(all="ignore"):
                if jmax is None:
                    prof = trapezoid(scaled["vmax"], scaled["amax"])
                else:
                    prof = double_s(scaled["vmax"], scaled["amax"], scaled["jmax"])
        except (OverflowError, ZeroDivisionError):
            prof = None
        if prof is None or not np.all(np.isfinite(prof.durations)) or not np.all(np.isfinite(prof.accel0)) \
                or not abs(_distance(prof) - 1.0) <= 1e-6:
            raise InputError(f"vmax, amax{', jmax' if jmax is not None else ''}: the limits relative to the distance "
                             f"{float(np.max(span)):g} give no representable profile", name="vmax")
    T = prof.total_time
    n = sample_count(T, dt)
    times = dt * np.arange(n + 1)
    if times[-1] < T - 1e-12:
        times = np.append(times, T)
    s, sd, sdd = prof.evaluate(times)
    poses = q0[None, :] + s[:, None] * dq[None, :]
    prates = sd[:, None] * dq[None, :]
    paccs = sdd[:, None] * dq[None, :]
    if k == 6:
        rates = np.concatenate([prates[:, :3], _omega_from_euler_rates(poses[:, 3:], prates[:, 3:])], -1)
    else:
        rates = prates.copy()
    return PointToPoint(times, poses, prates, paccs, rates, T, prof)


def fast_2001_twist(t):
    """Analytic twist ``[ṗ, ω]`` (world frame, SI) of ``fast_2001_trajectory(t)``.

    In parakin's frame the trajectory has constant velocity and ZYX angles
    ``(−w t, −w t, w t)`` (w = 0.00075 rad/s), hence constant angle rates (−w, −w, w);
    ω follows from those rates. Scalar t → (6,), (N,) → (N, 6)."""
    t = np.asarray(t, dtype=float)
    a = FAST_RATE * t
    ang = np.stack([-a, -a, a], -1)
    rates = np.broadcast_to(np.array([-FAST_RATE, -FAST_RATE, FAST_RATE]), ang.shape)
    om = _omega_from_euler_rates(ang, rates)
    v = np.broadcast_to(FAST_VELOCITY, om.shape)
    return np.concatenate([v, om], -1)


def angular_velocity(t, R):
    """World angular velocity (N, 3) of rotations ``R`` (N, 3, 3) sampled at strictly
    increasing times ``t`` (N,), N ≥ 2: central differences of the rotation inside,
    one-sided differences at both ends."""
    t = np.asarray(t, dtype=float)
    R = np.asarray(R, dtype=float)
    if t.ndim != 1 or t.size < 2 or R.shape != (t.size, 3, 3):
        raise ShapeError(f"t, R: expected (N,) and (N, 3, 3) with N >= 2, got {t.shape} and {R.shape}",
                         name="R", expected="(N,), (N, 3, 3)", got=R.shape)
    # neighbours: k-1 and k+1 inside, (0, 1) and (N-2, N-1) at the ends
    idx = np.arange(t.size)
    lo = np.clip(idx - 1, 0, t.size - 2)
    hi = np.clip(idx + 1, 1, t.size - 1)
    rel = R[hi] @ np.swapaxes(R[lo], -1, -2)
    return matrix_to_rotvec(rel) / (t[hi] - t[lo])[:, None]


__all__ = ["Profile", "PointToPoint", "trapezoid", "double_s", "point_to_point", "fast_2001_twist",
           "angular_velocity"]
