"""Rotations and pose errors: free functions on arrays, batched over leading axes.

Conventions (``CONVENTIONS.md``): a cable-robot pose is ``[x, y, z, α, β, γ]`` with
``R = Rz(α) Ry(β) Rx(γ)`` (Su et al. 2001, Eq. 11); angular velocities and orientation
errors are world-frame vectors; an orientation error is the rotation vector ``φ`` with
``R_a = exp([φ]×) R_n``.

The exponential and logarithm maps go through unit quaternions (Shepperd's branch choice
for the logarithm), which keeps both accurate at small angles and near a half turn.
"""

from __future__ import annotations

import numpy as np

from ._validate import as_float_array, real as V_real
from .errors import ShapeError


def _broadcast(*arrays, names):
    try:
        return np.broadcast_arrays(*arrays)
    except ValueError:
        raise ShapeError(f"{', '.join(names)}: shapes {[a.shape for a in arrays]} do not broadcast", name=names[0],
                         expected="broadcastable shapes", got=tuple(a.shape for a in arrays)) from None


def _last(a, n, name):
    a = as_float_array(a, name)
    if a.ndim == 0 or a.shape[-1] != n:
        raise ShapeError(f"{name}: expected shape (..., {n}), got {a.shape}", name=name,
                         expected=f"(..., {n})", got=a.shape)
    return a


def _mat(a, name):
    a = as_float_array(a, name)
    if a.ndim < 2 or a.shape[-2:] != (3, 3):
        raise ShapeError(f"{name}: expected shape (..., 3, 3), got {a.shape}", name=name,
                         expected="(..., 3, 3)", got=a.shape)
    return a


def skew(v):
    """Cross-product matrix ``[v]×`` (``[v]× w = v × w``): (..., 3) → (..., 3, 3)."""
    v = _last(v, 3, "v")
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    o = np.zeros_like(x)
    return np.stack([np.stack([o, -z, y], -1), np.stack([z, o, -x], -1), np.stack([-y, x, o], -1)], -2)


def rotation_zyx(alpha, beta, gamma):
    """``R = Rz(α) Ry(β) Rx(γ)`` (Su et al. Eq. 11); the angles broadcast, result (..., 3, 3)."""
    a, b, g = _broadcast(*(as_float_array(x, n) for x, n in ((alpha, "alpha"), (beta, "beta"), (gamma, "gamma"))),
                         names=("alpha", "beta", "gamma"))
    ca, sa, cb, sb, cg, sg = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(g), np.sin(g)
    r0 = np.stack([ca * cb, ca * sb * sg - sa * cg, ca * sb * cg + sa * sg], -1)
    r1 = np.stack([sa * cb, sa * sb * sg + ca * cg, sa * sb * cg - ca * sg], -1)
    r2 = np.stack([-sb, cb * sg, cb * cg], -1)
    return np.stack([r0, r1, r2], -2)


def pose_to_rotation(pose):
    """Rotation matrix of cable poses ``[x, y, z, α, β, γ]``: (..., 6) → (..., 3, 3)."""
    p = _last(pose, 6, "pose")
    return rotation_zyx(p[..., 3], p[..., 4], p[..., 5])


def rotation_to_zyx(R, tol=1e-10):
    """ZYX angles ``(α, β, γ)`` with ``R = Rz(α) Ry(β) Rx(γ)``: (..., 3, 3) → (..., 3),
    β in [−π/2, π/2].

    At gimbal lock (``|cos β| < tol``) only α ∓ γ is defined: γ = 0 and
    α = atan2(−R01, R11), which reproduces R for β = +π/2 and for β = −π/2."""
    R = _mat(R, "R")
    tol = V_real(tol, "tol", 0.0)
    sb = np.clip(-R[..., 2, 0], -1.0, 1.0)
    cb_first = np.hypot(R[..., 0, 0], R[..., 1, 0])  # |cos β| from the first column
    cb_last = np.hypot(R[..., 2, 1], R[..., 2, 2])  # |cos β| from the last row
    lock = cb_first < tol
    alpha = np.where(lock, np.arctan2(-R[..., 0, 1], R[..., 1, 1]), np.arctan2(R[..., 1, 0], R[..., 0, 0]))
    gamma = np.where(lock, 0.0, np.arctan2(R[..., 2, 1], R[..., 2, 2]))
    beta = np.where(lock, np.copysign(np.pi / 2.0, sb), np.arctan2(sb, cb_last))
    return np.stack([alpha, beta, gamma], -1)


def rotvec_to_matrix(r):
    """Exponential map ``exp([r]×)``: rotation vectors (..., 3) → (..., 3, 3).

    Through the unit quaternion ``(cos(θ/2), sin(θ/2) r/θ)``, ``θ = |r|``; the factor
    ``sin(θ/2)/θ`` is ``sinc`` (exact at θ = 0)."""
    r = _last(r, 3, "r")
    th = np.sqrt(np.einsum("...i,...i->...", r, r))
    w = np.cos(0.5 * th)
    v = r * (0.5 * np.sinc(th / (2.0 * np.pi)))[..., None]
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    r0 = np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1)
    r1 = np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1)
    r2 = np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)
    return np.stack([r0, r1, r2], -2)


def _quaternion(R):
    """Unit quaternion (w, x, y, z), w ≥ 0, of rotation matrices (Shepperd 1978: the
    component of largest magnitude is taken from the diagonal, the others from sums and
    differences of off-diagonal pairs divided by it)."""
    r00, r11, r22 = R[..., 0, 0], R[..., 1, 1], R[..., 2, 2]
    c = np.stack([1 + r00 + r11 + r22, 1 + r00 - r11 - r22, 1 - r00 + r11 - r22, 1 - r00 - r11 + r22], -1)
    k = np.argmax(c, axis=-1)
    big = 0.5 * np.sqrt(np.maximum(np.max(c, axis=-1), 0.0))  # >= 1/2 for a rotation
    f = 0.25 / np.where(big > 0, big, 1.0)
    d21, d02, d10 = R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]
    s01, s02, s12 = R[..., 0, 1] + R[..., 1, 0], R[..., 0, 2] + R[..., 2, 0], R[..., 1, 2] + R[..., 2, 1]
    cases = [
        np.stack([big, d21 * f, d02 * f, d10 * f], -1),
        np.stack([d21 * f, big, s01 * f, s02 * f], -1),
        np.stack([d02 * f, s01 * f, big, s12 * f], -1),
        np.stack([d10 * f, s02 * f, s12 * f, big], -1),
    ]
    q = np.choose(k[..., None], cases)
    return np.where(q[..., :1] < 0, -q, q)


def matrix_to_rotvec(R):
    """Logarithm map: the rotation vector ``φ`` with ``exp([φ]×) = R``, ``|φ|`` in [0, π]:
    (..., 3, 3) → (..., 3). At exactly a half turn the axis sign makes its largest
    component positive."""
    R = _mat(R, "R")
    q = _quaternion(R)
    w, v = q[..., 0], q[..., 1:]
    n = np.sqrt(np.einsum("...i,...i->...", v, v))
    # φ = v · 2 atan2(n, w) / n; for n ≪ w the series of atan(x)/x, x = n/w
    small = n < 1e-3 * w
    x2 = np.where(small, (n / np.where(w > 0, w, 1.0)) ** 2, 0.0)
    series = 2.0 / np.where(w > 0, w, 1.0) * (1 - x2 / 3 + x2 * x2 / 5 - x2**3 / 7)
    with np.errstate(divide="ignore", invalid="ignore"):
        exact = 2.0 * np.arctan2(n, w) / n
    fac = np.where(small, series, exact)
    return v * fac[..., None]


def pose_error(pose_a, pose_b):
    """Pose error ``[p_a − p_b, φ]`` with ``R_a = exp([φ]×) R_b`` (world frame), (..., 6):
    the coordinates in which ``J⁻¹ δl`` is expressed. The two arguments broadcast."""
    a, b = _last(pose_a, 6, "pose_a"), _last(pose_b, 6, "pose_b")
    Ra, Rb = pose_to_rotation(a), pose_to_rotation(b)
    _broadcast(a, b, names=("pose_a", "pose_b"))
    phi = matrix_to_rotvec(Ra @ np.swapaxes(Rb, -1, -2))
    dp = a[..., :3] - b[..., :3]
    dp, phi = np.broadcast_arrays(dp, phi)
    return np.concatenate([dp, phi], -1)


__all__ = ["skew", "rotation_zyx", "pose_to_rotation", "rotation_to_zyx", "rotvec_to_matrix", "matrix_to_rotvec",
           "pose_error"]
