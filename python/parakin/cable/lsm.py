"""The local structurization method (LSM) of Su et al. (2001), Eqs. (15)-(37), signs restored.

Six cables; leg 1 (cable 0) carries two extra angle sensors, so its unit direction r_1 is
measured and its leg frame ``[n_1, s_1, r_1]`` is known. Differentiating
``|l_i|² = |l_1 + b_1i + a_1 − a_i|²`` and eliminating the sensor rates gives the velocity
system ``J1 l̇ = J2 [ṗ; ω]`` (derivation: ``docs/derivations/singularity.md`` §2):

* leg 1:      ``l_1 l̇_1 = l_1ᵀ ṗ + (b_1 × l_1)ᵀ ω``
* leg i ≥ 2:  ``l_i l̇_i − h_i l̇_1 = (P l_i)ᵀ ṗ + (b_1 × P l_i + b_1i × l_i)ᵀ ω``

with ``P = I − r_1 r_1ᵀ`` (so ``P l_i = e_i n_1 + g_i s_1``), ``e_i, g_i, h_i`` the
components of l_i along n_1, s_1, r_1 (Eq. 29), ``b_1 = R b'_1`` and ``b_1i = R(b'_i − b'_1)``.
Rows 4-6 then lose their ṗ part by adding multiples of rows 2 and 3: row 3 += q_1 row 2
and row j+3 += q_(j+1) row 2 + q_(j+4) row 3 (original rows), the multipliers solving
``e_(j+3) + q_(j+1) e_2 + q_(j+4) e_3 = 0`` and the same with g (Eqs. 36-37; here by
Cramer's rule). J1 stays lower triangular with the lengths on its diagonal (Eq. 38) and
``J1⁻¹ J2`` is the standard Jacobian. The method divides by e_2 and by ``e_2 g_3 − e_3 g_2``;
where they vanish the matrices are non-finite (the standard Jacobian is still defined).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._display import result_display
from ..errors import InputError, ShapeError
from ..geometry import rotation_zyx


@result_display
@dataclass
class LSMSystem:
    """``J1 l̇ = J2 [ṗ; ω]`` after the elimination (Eqs. 31-35).

    ``J1``, ``J2`` (..., 6, 6); blocks ``J21 = J2[:3, :3]`` (Eq. 33), ``J23 = J2[:3, 3:]``
    (Eq. 35), ``J22 = J2[3:, 3:]`` (Eq. 34), ``lower_left = J2[3:, :3]`` (zero up to
    rounding); ``q`` (..., 7) = q_1..q_7 (Eq. 36); ``k`` (..., 4) = k_1..k_4 =
    −e_(j+2)/e_2 (Eq. 37); ``e, g, h`` (..., 6) the components of every l_i in the leg
    frame; ``lengths`` (..., 6); the leg frame ``n1, s1, r1`` (..., 3)."""

    J1: np.ndarray
    J2: np.ndarray
    J21: np.ndarray
    J22: np.ndarray
    J23: np.ndarray
    lower_left: np.ndarray
    q: np.ndarray
    k: np.ndarray
    e: np.ndarray
    g: np.ndarray
    h: np.ndarray
    lengths: np.ndarray
    n1: np.ndarray
    s1: np.ndarray
    r1: np.ndarray


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def leg_frame(base_anchor, r1, frame="rpy"):
    """Unit vectors ``(n_1, s_1)`` completing the measured leg direction ``r_1`` (..., 3)
    to a right-handed frame ``[n_1, s_1, r_1]``.

    ``"rpy"`` (Eq. 17): ``R_1 = Rz(α_1) Ry(β_1) Rx(γ_1)`` with the fixed azimuth
    ``α_1 = atan2(A_1y, A_1x)``: n_1 is perpendicular to r_1 in the vertical plane of
    azimuth α_1, i.e. along ``ŷ × r_1`` with ``ŷ = Rz(α_1) e_y``. ``"plane"`` (the text):
    n_1 is the outward normal to r_1 in the plane O A_1 B_1, along ``r_1 × (A_1 × r_1)``.
    In both, ``s_1 = r_1 × n_1``."""
    A1 = np.asarray(base_anchor, dtype=float)
    if frame == "rpy":
        a1 = np.arctan2(A1[1], A1[0])
        yhat = np.array([-np.sin(a1), np.cos(a1), 0.0])
        n1 = _unit(np.cross(np.broadcast_to(yhat, r1.shape), r1))
    elif frame == "plane":
        n1 = _unit(np.cross(r1, np.cross(np.broadcast_to(A1, r1.shape), r1)))
    else:
        raise InputError(f"frame must be 'rpy' or 'plane', got {frame!r}", name="frame")
    return n1, np.cross(r1, n1)


def lsm_system(base, platform, pose, frame="rpy") -> LSMSystem:
    """LSM matrices of Su et al. Eqs. (30)-(37) for a six-cable robot.

    ``base`` (6, 3) world anchors a_i, ``platform`` (6, 3) platform anchors b'_i, ``pose``
    (..., 6) = ``[x, y, z, α, β, γ]``; ``frame`` "rpy" or "plane" (see :func:`leg_frame`:
    J1 and J2 depend on it, J1⁻¹ J2, det J1 and det J2 do not)."""
    a = np.asarray(base, dtype=float)
    bp = np.asarray(platform, dtype=float)
    if a.shape != (6, 3) or bp.shape != (6, 3):
        raise ShapeError(f"base, platform: the LSM needs six cables, shapes (6, 3); got {a.shape} and {bp.shape}",
                         name="base", expected="(6, 3)", got=a.shape)
    P = np.asarray(pose, dtype=float)
    if P.ndim == 0 or P.shape[-1] != 6:
        raise ShapeError(f"pose: expected shape (..., 6), got {P.shape}", name="pose", expected="(..., 6)",
                         got=P.shape)
    if frame not in ("rpy", "plane"):
        raise InputError(f"frame must be 'rpy' or 'plane', got {frame!r}", name="frame")
    R = rotation_zyx(P[..., 3], P[..., 4], P[..., 5])
    bw = np.einsum("...ij,mj->...mi", R, bp)  # R b'_i, (..., 6, 3)
    l = P[..., None, :3] + bw - a  # A_i -> B_i
    L = np.linalg.norm(l, axis=-1)
    r1 = l[..., 0, :] / L[..., :1]
    n1, s1 = leg_frame(a[0], r1, frame)
    e = np.einsum("...mi,...i->...m", l, n1)
    g = np.einsum("...mi,...i->...m", l, s1)
    h = np.einsum("...mi,...i->...m", l, r1)

    b1 = bw[..., :1, :]
    lin = l - h[..., None] * r1[..., None, :]  # (I - r1 r1^T) l_i
    mom = np.cross(b1, lin) + np.cross(bw - b1, l)
    lin[..., 0, :] = l[..., 0, :]
    mom[..., 0, :] = np.cross(bw[..., 0, :], l[..., 0, :])
    A2 = np.concatenate([lin, mom], -1)  # rows before the elimination
    A1 = np.zeros(L.shape + (6,))
    A1[..., np.arange(6), np.arange(6)] = L
    A1[..., 1:, 0] = -h[..., 1:]

    with np.errstate(divide="ignore", invalid="ignore"):
        e2, e3, g2, g3 = e[..., 1], e[..., 2], g[..., 1], g[..., 2]
        k = -e[..., 2:6] / e2[..., None]
        q1 = k[..., 0]
        det = e2 * g3 - e3 * g2
        er, gr = e[..., 3:6], g[..., 3:6]
        qa = (e3[..., None] * gr - g3[..., None] * er) / det[..., None]  # q_2, q_3, q_4
        qb = (g2[..., None] * er - e2[..., None] * gr) / det[..., None]  # q_5, q_6, q_7

        def eliminate(M):
            out = M.copy()
            out[..., 2, :] = M[..., 2, :] + q1[..., None] * M[..., 1, :]
            out[..., 3:, :] = M[..., 3:, :] + qa[..., None] * M[..., 1:2, :] + qb[..., None] * M[..., 2:3, :]
            return out

        J1, J2 = eliminate(A1), eliminate(A2)
    q = np.concatenate([q1[..., None], qa, qb], -1)
    return LSMSystem(J1=J1, J2=J2, J21=J2[..., :3, :3], J22=J2[..., 3:, 3:], J23=J2[..., :3, 3:],
                     lower_left=J2[..., 3:, :3], q=q, k=k, e=e, g=g, h=h, lengths=L, n1=n1, s1=s1, r1=r1)


__all__ = ["LSMSystem", "leg_frame", "lsm_system"]
