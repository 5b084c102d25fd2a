"""H4 geometry shared by every H4 module (a leaf: imports nothing of the robot class).

Conventions (``CONVENTIONS.md``; chapter §3): pose ``[x, y, z, θ]``, θ the nacelle rotation
about v = +z (counter-clockwise); ball joints (Eq. 12)
``B_i = [x + h E1i cos θ, y + h E1i sin θ + d E2i, z]``; actuators ``A_i = P_i + q_i z_i``;
inverse kinematics Eq. (11) with one branch sign ``s_i = ±1`` per chain.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._display import result_display
from ..errors import InputError

#: E-sign patterns of Eq. (12) for the chapter's design.
E1_CHAPTER = (-1.0, -1.0, 1.0, 1.0)
E2_CHAPTER = (-1.0, 1.0, 1.0, -1.0)


def branch_signs(branch) -> np.ndarray:
    """The four branch signs of Eq. (11) as a contiguous float array: ``+1``, ``-1`` or
    four of them. Anything else raises :class:`InputError` naming ``branch``."""
    try:
        b = np.asarray(branch, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"branch must be +1, -1 or four of them, got {branch!r}", name="branch") from None
    if b.ndim == 0:
        b = np.full(4, float(b))
    if b.shape != (4,) or not np.all(np.isin(b, (-1.0, 1.0))):
        raise InputError(f"branch must be +1, -1 or four of them, got {branch!r}", name="branch")
    return np.ascontiguousarray(b)


def ball_joints(h: float, d: float, e1, e2, P: np.ndarray) -> np.ndarray:
    """Ball-joint centres ``B_i`` (Eq. 12) of an ``(N, 4)`` pose array: ``(N, 4, 3)``."""
    th = P[:, 3:4]
    e1 = np.asarray(e1, dtype=float)
    e2 = np.asarray(e2, dtype=float)
    return np.stack([P[:, 0:1] + h * e1 * np.cos(th),
                     P[:, 1:2] + h * e1 * np.sin(th) + d * e2,
                     np.broadcast_to(P[:, 2:3], (P.shape[0], 4))], axis=-1)


@result_display
@dataclass(frozen=True)
class H4IK:
    """H4 inverse kinematics (chapter Eq. 11).

    ``q`` (4,) or (N, 4) actuator positions (NaN for chains that cannot reach),
    ``status`` (see ``Status``), ``chain``: first unreachable chain, 1-based (0 = none;
    batched: per row).
    """

    q: np.ndarray
    status: np.ndarray | int
    chain: np.ndarray | int = field(default=0)

    @property
    def ok(self):
        return np.asarray(self.status) == 0


__all__ = ["H4IK", "E1_CHAPTER", "E2_CHAPTER", "branch_signs", "ball_joints"]
