"""Cable-robot singularity: ``det J2`` of the local structurization method (LSM) and the
LSM Jacobian itself (Su et al. 2001, Eqs. 15-39, signs restored; derivation in
``docs/derivations/singularity.md`` §2).

``det J2 = l_1 ⋯ l_6 · det J`` exactly, so it vanishes where the standard Jacobian is
singular, with the same sign. Six-cable robots only.

:func:`cable_singularities` gives per-pose singularity indicators, for straight cables
(``sigma_min`` of J) or, with ``cables="catenary" | "elastic"``, for sagging cables: the
equilibrium stiffness losing positive definiteness or the sag-aware structure matrix
losing rank (:mod:`parakin.cable.stiffness`) — singularities a straight-cable analysis
cannot see.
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
from .stiffness import rigid_sigma_min, sag_metrics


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



@result_display
@dataclass(frozen=True)
class CableSingularity:
    """Singularity indicators per pose (scalars for one pose, (N,) for a batch).

    ``sigma_min``: smallest singular value of the straight-cable Jacobian J; ``det``:
    det J (6 cables, else None); for the sag models ``stiffness_min_eig`` (smallest
    eigenvalue of the symmetric equilibrium stiffness in ``[p; φ]``; None for straight
    cables) and ``sag_sigma_min`` (σ_min of the sag-aware structure matrix; straight:
    ``sigma_min``); ``singular``: straight ``sigma_min ≤ sigma_tol``; sag models
    ``stiffness_min_eig ≤ 0`` (the equilibrium is not stable) or ``sag_sigma_min ≤
    sigma_tol``; False where the status is not OK/SLACK; ``status``; ``cables``."""

    sigma_min: np.ndarray | float
    det: np.ndarray | float | None
    stiffness_min_eig: np.ndarray | float | None
    sag_sigma_min: np.ndarray | float
    singular: np.ndarray | bool
    status: np.ndarray | int
    cables: str = "straight"


def cable_singularities(robot, pose, cables="straight", *, unstretched=None, sigma_tol=1e-9, threads=None):
    """Singularity indicators of one pose (6,) or (N, 6) poses (:class:`CableSingularity`),
    for straight cables or, with ``cables="catenary"`` / ``"elastic"``, sag-aware
    (``unstretched=None``: the lengths holding the platform at each pose, six cables).
    Never raises for a bad pose of a batch: see ``status``."""
    V.choice(cables, "cables", ("straight", "catenary", "elastic"))
    tol = V.real(sigma_tol, "sigma_tol", 0.0)
    P, single = V.poses(pose, 6)
    smin, st = rigid_sigma_min(robot, P, threads=threads)
    st = np.asarray(st, dtype=np.uint8).copy()
    det = np.full(len(P), np.nan)
    ok = st == Status.OK
    if robot.n_cables == 6 and ok.any():
        det[ok] = np.linalg.det(robot.jacobian(P[ok]))
    if cables == "straight":
        eig = np.full(len(P), np.nan)
        sag = np.asarray(smin, dtype=float)
        singular = sag <= tol
    else:
        r = sag_metrics(robot, P, cables, unstretched=unstretched, threads=threads)
        eig, sag = np.asarray(r.stiffness_min_eig, dtype=float), np.asarray(r.sag_sigma_min, dtype=float)
        sst = np.asarray(r.status, dtype=np.uint8)
        st = np.where(st == Status.OK, sst, st).astype(np.uint8)
        singular = (eig <= 0) | (sag <= tol)
    singular = singular & np.isin(st, (Status.OK, Status.SLACK))
    det = det if robot.n_cables == 6 else None
    eig = None if cables == "straight" else eig
    res = CableSingularity(np.asarray(smin, dtype=float), det, eig, sag, singular, st, cables)
    if single:
        s0 = int(st[0])
        raise_for_status(s0, "cable singularity indicators", result=res)
        return CableSingularity(float(res.sigma_min[0]), None if det is None else float(det[0]),
                                None if eig is None else float(eig[0]), float(sag[0]), bool(singular[0]), s0, cables)
    return res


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


__all__ = ["LSMJacobian", "CableSingularity", "cable_det_j2", "cable_lsm_jacobian", "cable_singularities"]
