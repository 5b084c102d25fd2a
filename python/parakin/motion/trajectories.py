"""Trajectories: point-to-point moves and user-supplied pose samples.

``point_to_point(pose0, pose1, vmax, amax, dt, jmax=None)``: synchronised rest-to-rest
motion (trapezoidal, or jerk-limited double-S when ``jmax`` is given; Biagiotti &
Melchiorri 2008 §3.4), every coordinate on one normalised profile so they start and stop
together and none exceeds its own limit. ``Trajectory(times, poses)``: pose samples with
interpolation and numeric twists. Both give a :class:`Trajectory`, accepted by
``simulate_tracking`` and ``accuracy_along``. Numpy (:mod:`parakin.motion.profiles`): not
a hot path.

Poses are ``[x, y, z, α, β, γ]`` (cable robots, R = Rz(α)Ry(β)Rx(γ)) or ``[x, y, z, θ]``
(H4). Twists of 6-vector poses are ``[ṗ, ω]`` with ω the angular velocity in the world
frame; for other poses they are the pose rates. Note that interpolating ZYX angles
linearly is not a geodesic in SO(3) (negligible for small rotations).
"""

from __future__ import annotations

import numpy as np

import parakin._validate as V
from ..errors import InputError
from ..geometry import matrix_to_rotvec, pose_to_rotation
from . import profiles as _profiles
from .fast2001 import fast_2001_trajectory


class Trajectory:
    """Pose samples ``poses`` (N, k) at strictly increasing ``times`` (N,) [s].

    ``twists`` (N, k) optional: ``[ṗ, ω]`` for k = 6 (else pose rates); computed by
    central differences (rotation-vector differences for the orientation) when omitted.
    ``pose(t)`` interpolates linearly (clamped at the ends); ``resample(dt)`` gives a
    uniformly sampled copy (what the tracking simulation needs).
    """

    def __init__(self, times, poses, twists=None):
        t = V.as_float_array(times, "times")
        if t.ndim != 1 or t.size < 2:
            raise InputError("times: need a 1-D array of at least 2 times", name="times")
        if not np.all(np.isfinite(t)):
            raise InputError("times: non-finite values", name="times")
        if np.any(np.diff(t) <= 0):
            raise InputError("times must be strictly increasing", name="times")
        P = V.as_float_array(poses, "poses")
        if P.ndim != 2 or P.shape[0] != t.size or P.shape[1] not in (4, 6):
            raise InputError(f"poses: expected shape ({t.size}, 6) or ({t.size}, 4), got {P.shape}", name="poses")
        if not np.all(np.isfinite(P)):
            raise InputError("poses: non-finite values", name="poses")
        self.times = t
        self.poses = np.ascontiguousarray(P)
        if twists is None:
            self.twists = self._numeric_twists()
        else:
            self.twists = V.fixed(twists, P.shape, "twists")

    @property
    def dof(self) -> int:
        return self.poses.shape[1]

    @property
    def duration(self) -> float:
        return float(self.times[-1] - self.times[0])

    def __len__(self):
        return self.times.size

    def __repr__(self):
        return f"Trajectory(N={len(self)}, dof={self.dof}, t=[{self.times[0]:g}, {self.times[-1]:g}] s)"

    def _numeric_twists(self):
        t, P = self.times, self.poses
        rates = np.gradient(P, t, axis=0)
        if self.dof != 6:
            return rates
        R = pose_to_rotation(P)
        om = np.zeros((len(t), 3))
        # central differences of the rotation: ω ≈ log(R_{k+1} R_{k-1}ᵀ) / (t_{k+1} − t_{k-1})
        om[1:-1] = matrix_to_rotvec(R[2:] @ np.swapaxes(R[:-2], -1, -2)) / (t[2:] - t[:-2])[:, None]
        om[0] = matrix_to_rotvec(R[1] @ R[0].T) / (t[1] - t[0])
        om[-1] = matrix_to_rotvec(R[-1] @ R[-2].T) / (t[-1] - t[-2])
        return np.concatenate([rates[:, :3], om], axis=1)

    def pose(self, t):
        """Linearly interpolated pose(s) at time(s) ``t`` (clamped to the time range)."""
        ta = V.as_float_array(t, "t")
        out = np.stack([np.interp(ta, self.times, self.poses[:, j]) for j in range(self.dof)], axis=-1)
        return out

    def twist(self, t):
        """Linearly interpolated twist(s) at time(s) ``t``."""
        ta = V.as_float_array(t, "t")
        return np.stack([np.interp(ta, self.times, self.twists[:, j]) for j in range(self.dof)], axis=-1)

    def resample(self, dt):
        """Uniformly sampled copy with step ``dt`` [s] (last time included if on the grid)."""
        dt = V.real(dt, "dt", 0.0, open_lo=True)
        n = _profiles.sample_count(self.duration, dt)
        t = self.times[0] + np.arange(n + 1) * dt
        return Trajectory(t, self.pose(t), self.twist(t))

    def is_uniform(self, rtol=1e-9) -> bool:
        d = np.diff(self.times)
        return bool(np.all(np.abs(d - d[0]) <= rtol * d[0]))


def fast_2001_motion(t_end=200.0, dt=0.1):
    """The Su et al. Eq. (8) trajectory on [0, t_end] as a :class:`Trajectory` with its
    analytic twists (:func:`parakin.motion.profiles.fast_2001_twist`)."""
    t_end = V.real(t_end, "t_end", 0.0)
    dt = V.real(dt, "dt", 0.0, open_lo=True)
    t = np.arange(_profiles.sample_count(t_end, dt) + 1) * dt
    return Trajectory(t, fast_2001_trajectory(t), _profiles.fast_2001_twist(t))


def point_to_point(pose0, pose1, vmax, amax, dt, jmax=None) -> Trajectory:
    """Synchronised rest-to-rest move from ``pose0`` to ``pose1`` (same length k).

    ``vmax``, ``amax`` (and ``jmax`` for a jerk-limited double-S profile; trapezoid when
    None): positive scalars or (k,) per-coordinate limits (m/s, rad/s, ...). Sampled every
    ``dt`` s, final time included. Returns a :class:`Trajectory` whose ``twists`` are
    ``[ṗ, ω]`` (k = 6) and which carries ``pose_rates``, ``pose_accels`` and ``duration``.
    """
    q0 = V.as_float_array(pose0, "pose0")
    q0 = V.fixed(q0, q0.shape, "pose0")
    q1 = V.fixed(pose1, q0.shape, "pose1")
    if q0.ndim != 1:
        raise InputError("pose0/pose1 must be 1-D poses", name="pose0")
    k = q0.size
    vm = V.fixed(vmax, (k,), "vmax")
    am = V.fixed(amax, (k,), "amax")
    jm = None if jmax is None else V.fixed(jmax, (k,), "jmax")
    if np.any(vm <= 0) or np.any(am <= 0) or (jm is not None and np.any(jm <= 0)):
        raise InputError("vmax, amax and jmax must be positive")
    dt = V.real(dt, "dt", 0.0, open_lo=True)
    r = _profiles.point_to_point(q0, q1, vm, am, dt, jm)
    if len(r.times) < 2:
        times = np.array([0.0, dt])
        poses = np.vstack([r.poses[:1], r.poses[:1]])
        tr = Trajectory(times, poses, np.zeros_like(poses))
    else:
        tr = Trajectory(r.times, r.poses, r.rates)
    tr.pose_rates = r.pose_rates
    tr.pose_accels = r.pose_accels
    tr.profile = r.profile
    return tr


__all__ = ["Trajectory", "point_to_point", "fast_2001_motion"]
