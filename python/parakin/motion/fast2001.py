"""Trajectories.

``fast_2001_trajectory(t)``: the constant-twist trajectory of Su et al. (2001), Eq. (8):
twist [1, 1, 0.5 cm/s, 0.00075 rad/s × 3] applied in the paper's z-down frame. In
parakin's z-up world frame (``CONVENTIONS.md``):

    p(t) = p0 + (0.01, −0.01, −0.005)·t  [m],   p0 = (0, 0, −150 m)
    R(t) = T · Rzyx(a, a, a) · T,  a = 0.00075 t,  T = diag(1, −1, −1)

Conjugation by T (a half turn about x) flips the signs of the z and y rotations:
``T Rz(a) T = Rz(−a)``, ``T Ry(a) T = Ry(−a)``, ``T Rx(a) T = Rx(a)``, so the pose angles
are exactly ``(α, β, γ) = (−a, −a, a)``. The paper's "t = 200 min" is implausible (the
cabin would turn 9 rad); analyse t ∈ [0, 200 s] by default.
"""

from __future__ import annotations

import numpy as np

from .._validate import as_float_array
from ..errors import NonFiniteError

FAST_P0 = np.array([0.0, 0.0, -150.0])
FAST_VELOCITY = np.array([0.01, -0.01, -0.005])  # m/s in the z-up frame
FAST_RATE = 0.00075  # rad/s about each axis of the paper's z-down frame


def fast_2001_trajectory(t):
    """Pose(s) ``[x, y, z, α, β, γ]`` of the FAST trajectory at time(s) ``t`` [s].

    Scalar ``t`` → (6,); array of N times → (N, 6).
    """
    ta = as_float_array(t, "t")
    if not np.all(np.isfinite(ta)):
        raise NonFiniteError("t: times must be finite", name="t", index=int(np.flatnonzero(~np.isfinite(ta.ravel()))[0]))
    single = ta.ndim == 0
    tt = ta.reshape(-1)
    a = FAST_RATE * tt
    out = np.empty((tt.size, 6))
    out[:, :3] = FAST_P0 + tt[:, None] * FAST_VELOCITY
    out[:, 3] = -a
    out[:, 4] = -a
    out[:, 5] = a
    return out[0] if single else out


__all__ = ["fast_2001_trajectory", "FAST_P0", "FAST_VELOCITY", "FAST_RATE"]
