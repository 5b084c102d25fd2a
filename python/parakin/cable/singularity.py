"""Cable-robot singularity: ``det J2`` of the local structurization method (LSM) and the
LSM Jacobian itself (Su et al. 2001, Eqs. 15-39, signs restored; derivation in
``docs/derivations/singularity.md`` §2).

``det J2 = l_1 ⋯ l_6 · det J`` exactly, so it vanishes where the standard Jacobian is
singular, with the same sign. Six-cable robots only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import parakin._core as _core
import parakin._validate as V
from .._display import result_display
from ..errors import InputError
from ..status import Status, raise_for_status
from .lsm import lsm_system


@result_display
@dataclass(frozen=True)
class LSMJacobian:
    """The local structurization method (Su et al. Eqs. 15-37), reconstructed signs.

    ``J1`` (6, 6) lower triangular with ``det J1 = l_1...l_6`` (Eq. 38); ``J2`` (6, 6) with
    the block structure of Eqs. (32)-(35) (``lower_left = J2[3:, :3]`` is zero);
    ``jacobian = J1^-1 J2``, which equals the standard Jacobian ``cr.jacobian(pose)``
    (``ldot = J [pdot; omega]``); ``forward = J2^-1 J1`` its inverse; ``printed = J1 J2^-1``,
    the literal Eq. (30), which is neither (kept to document the misprint); ``det_j1``,
    ``det_j2`` (= ``l_1...l_6 det J``), ``q`` (7,) and ``k`` (4,) of Eqs. (36)-(37).
    Batched: leading N axis."""

    J1: np.ndarray
    J2: np.ndarray
    jacobian: np.ndarray
    forward: np.ndarray
    printed: np.ndarray
    det_j1: np.ndarray | float
    det_j2: np.ndarray | float
    lower_left: np.ndarray
    q: np.ndarray
    k: np.ndarray



def _six(robot, what):
    if robot.n_cables != 6:
        raise InputError(f"{what}: the local structurization method (Su et al. Eqs. 15-39) needs exactly 6 cables, "
                         f"this robot has {robot.n_cables}", name="robot")


def cable_det_j2(robot, pose, *, threads=None, return_status=False):
    _six(robot, "det_j2")
    P, single = V.poses(pose, 6)
    return_status = V.flag(return_status, "return_status")
    d = _core.cable_det_j2(robot._model, P, V.threads(threads))
    out, st = d["det_j2"], d["status"]
    if single:
        raise_for_status(st[0], "cable direction", {Status.SINGULAR: "a cable has zero length at this pose"})
        return (float(out[0]), int(st[0])) if return_status else float(out[0])
    return (out, st) if return_status else out


def cable_lsm_jacobian(robot, pose, frame="rpy") -> LSMJacobian:
    _six(robot, "lsm_jacobian")
    if frame not in ("rpy", "plane"):
        raise InputError(f"frame must be 'rpy' or 'plane', got {frame!r}", name="frame")
    P, single = V.poses(pose, 6, allow_nonfinite_rows=False)
    lengths = robot.ik(P)
    if np.any(lengths == 0):
        raise_for_status(Status.SINGULAR, "cable direction", "a cable has zero length at this pose")
    with np.errstate(divide="ignore", invalid="ignore"):
        s = lsm_system(robot.base, robot.platform, P, frame=frame)
        bad = ~np.isfinite(s.J1).all(axis=(1, 2)) | ~np.isfinite(s.J2).all(axis=(1, 2))
        if np.any(bad):
            raise_for_status(
                Status.SINGULAR, "LSM elimination",
                "LSM undefined at this pose: e_2 = l_2 . n_1 or g_3 + k_1 g_2 vanishes (Eqs. 36-37 divide by them; "
                "the standard Jacobian is still defined -- use cr.jacobian)")
        jac = np.linalg.solve(s.J1, s.J2)
        fwd = np.full_like(jac, np.nan)
        printed = np.full_like(jac, np.nan)
        for r in range(jac.shape[0]):  # J2 is singular exactly where J is: NaN there
            try:
                fwd[r] = np.linalg.solve(s.J2[r], s.J1[r])
                printed[r] = s.J1[r] @ np.linalg.inv(s.J2[r])
            except np.linalg.LinAlgError:
                pass
    dj1 = np.prod(lengths, axis=-1)
    dj2 = np.linalg.det(s.J2)
    res = LSMJacobian(J1=s.J1, J2=s.J2, jacobian=jac, forward=fwd, printed=printed, det_j1=dj1, det_j2=dj2,
                      lower_left=s.lower_left, q=s.q, k=s.k)
    if single:
        return LSMJacobian(**{k: (v[0] if np.ndim(v) else v) for k, v in res.__dict__.items()})
    return res


__all__ = ["LSMJacobian", "cable_det_j2", "cable_lsm_jacobian"]
