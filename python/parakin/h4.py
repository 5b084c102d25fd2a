"""H4 Schoenflies-motion parallel robots: the :class:`H4` model and its kinematics.

Conventions (``CONVENTIONS.md``; chapter §3): pose ``[x, y, z, θ]``, θ the nacelle
rotation about v = +z (counter-clockwise); ball joints (Eq. 12)
``B_i = [x + h E1i cos θ, y + h E1i sin θ + d E2i, z]``; actuators ``A_i = P_i + q_i z_i``;
inverse kinematics Eq. (11) with branch ``s_i = ±1``; ``J_q q̇ = J_x ẋ`` (Eq. 34),
``J⁻¹ = J_q⁻¹ J_x`` (Eq. 35), ``J = J_x⁻¹ J_q`` (Eq. 36). The 4th column of ``J_x`` is
``A_iB_i · ∂B_i/∂θ``; the chapter prints ``(A_iB_i × BC_k)·v``, the opposite sign for
a counter-clockwise θ — parakin follows the definition (finite differences agree).
"""

from __future__ import annotations

import math

import numpy as np

from . import _core
from . import _validate as V
from .errors import ModelError, SingularityError, UnreachablePoseError
from .results import H4IK
from .status import Status

E1_CHAPTER = (-1.0, -1.0, 1.0, 1.0)
E2_CHAPTER = (-1.0, 1.0, 1.0, -1.0)


def _branch(branch) -> np.ndarray:
    b = np.asarray(branch, dtype=float)
    if b.ndim == 0:
        b = np.full(4, float(b))
    if b.shape != (4,) or not np.all(np.isin(b, (-1.0, 1.0))):
        raise ValueError(f"branch must be +1, -1 or four of them, got {branch!r}")
    return np.ascontiguousarray(b)


class H4:
    """An H4 robot (immutable).

    Parameters
    ----------
    rail_origins : (4, 3) rail origins ``P_i``
    rod_lengths : (4,) parallelogram rod lengths ``M_i``
    h, d : nacelle offsets of Eq. (12)
    rail_dirs : (4, 3) rail directions ``z_i`` (default +z for all)
    e1, e2 : E-sign patterns of Eq. (12) (default the chapter's)
    axis : nacelle revolute axis v (only +z is supported by Eq. 12)
    name, home : label and home pose ``[x, y, z, θ]``

    Invalid parameters raise :class:`parakin.errors.ModelError` naming the field.
    """

    kind = "h4"

    def __init__(self, rail_origins, rod_lengths, h, d, rail_dirs=None, e1=E1_CHAPTER,
                 e2=E2_CHAPTER, axis=(0.0, 0.0, 1.0), name="H4", home=None):
        try:
            P = V.fixed(rail_origins, (4, 3), "rail_origins", finite=False)
            Z = V.fixed(np.tile([0.0, 0.0, 1.0], (4, 1)) if rail_dirs is None else rail_dirs,
                        (4, 3), "rail_dirs", finite=False)
            M = V.fixed(rod_lengths, (4,), "rod_lengths", finite=False)
            e1 = V.fixed(e1, (4,), "e1", finite=False)
            e2 = V.fixed(e2, (4,), "e2", finite=False)
            ax = V.fixed(axis, (3,), "axis", finite=False)
            h = float(h)
            d = float(d)
        except ValueError as exc:
            raise ModelError(str(exc), field=getattr(exc, "name", None)) from None
        self._model = _core.H4Model(P, Z, M, h, d, e1, e2, ax)
        self.name = str(name)
        self.home = V.fixed([0.0, 0.0, -float(np.mean(M)) / math.sqrt(2), 0.0] if home is None else home,
                            (4,), "home")

    @classmethod
    def chapter_example(cls) -> "H4":
        """The chapter's example design (§3.2.2): h = d = 6, Qz = 42, M1 = M2 = √3·Qz,
        M3 = M4 = √2·Qz, rails along +z at (a_i, b_i) = (−48, −48), (−48, 48), (6, 48),
        (48, −6). Numbers as printed (mm). Origin pose (0, 0, −42, 0) gives q = 0."""
        obj = cls.__new__(cls)
        obj._model = _core.H4Model.chapter_example()
        obj.name = "H4 (chapter example)"
        obj.home = np.array([0.0, 0.0, -42.0, 0.0])
        return obj

    rail_origins = property(lambda self: self._model.rail_origins, doc="(4, 3) rail origins P_i")
    rail_dirs = property(lambda self: self._model.rail_dirs, doc="(4, 3) unit rail directions z_i")
    rod_lengths = property(lambda self: self._model.rod_lengths, doc="(4,) rod lengths M_i")
    h = property(lambda self: self._model.h, doc="nacelle offset h")
    d = property(lambda self: self._model.d, doc="nacelle offset d")
    e1 = property(lambda self: self._model.e1, doc="(4,) E1 signs")
    e2 = property(lambda self: self._model.e2, doc="(4,) E2 signs")
    axis = property(lambda self: self._model.axis, doc="(3,) revolute axis v")

    def __repr__(self):
        return f"H4(name={self.name!r}, h={self.h:g}, d={self.d:g})"

    def to_dict(self) -> dict:
        return {
            "kind": "h4",
            "name": self.name,
            "rail_origins": self.rail_origins.tolist(),
            "rail_dirs": self.rail_dirs.tolist(),
            "rod_lengths": self.rod_lengths.tolist(),
            "h": self.h,
            "d": self.d,
            "e1": self.e1.tolist(),
            "e2": self.e2.tolist(),
            "axis": self.axis.tolist(),
            "home": self.home.tolist(),
        }

    def to_toml(self, path) -> None:
        """Write a parakin TOML robot file (read back by :func:`parakin.load_robot`)."""
        from .io import save_toml

        save_toml(self, path)

    # --- geometry ---------------------------------------------------------------------
    def ball_joints(self, pose) -> np.ndarray:
        """Ball-joint centres ``B_i`` (Eq. 12): (4, 3) or (N, 4, 3)."""
        P, single = V.poses(pose, 4)
        th = P[:, 3:4]
        e1, e2 = self.e1, self.e2
        B = np.stack([P[:, 0:1] + self.h * e1 * np.cos(th),
                      P[:, 1:2] + self.h * e1 * np.sin(th) + self.d * e2,
                      np.broadcast_to(P[:, 2:3], (P.shape[0], 4))], axis=-1)
        return B[0] if single else B

    # --- inverse kinematics -----------------------------------------------------------
    def ik_full(self, pose, branch=1, *, threads=None) -> H4IK:
        """Inverse kinematics (Eq. 11) with status. Single pose: raises
        :class:`UnreachablePoseError` naming the chain; batch: status ``UNREACHABLE`` and NaN
        for that chain, ``INVALID_INPUT`` for non-finite rows."""
        P, single = V.poses(pose, 4)
        q, status = _core.h4_ik(self._model, P, _branch(branch), V.threads(threads))
        bad = np.isnan(q)
        chain = np.where(bad.any(axis=1), bad.argmax(axis=1) + 1, 0)
        chain[status != Status.UNREACHABLE] = 0
        if single:
            if status[0] == Status.UNREACHABLE:
                c = int(chain[0])
                raise UnreachablePoseError(
                    f"pose {P[0].tolist()} is unreachable: chain {c} (rod length {self.rod_lengths[c - 1]:g}) "
                    f"cannot reach its rail", chain=c, pose=P[0].copy())
            return H4IK(q[0], int(status[0]), 0)
        return H4IK(q, status, chain)

    def ik(self, pose, branch=1, *, threads=None) -> np.ndarray:
        """Actuator positions ``q`` (4,) or (N, 4), Eq. (11). ``branch=+1`` is the
        chapter's (actuator above its ball joint)."""
        return self.ik_full(pose, branch, threads=threads).q

    def _jac(self, pose, branch, which, threads, what):
        P, single = V.poses(pose, 4)
        J, status = _core.h4_jacobian(self._model, P, _branch(branch), which, V.threads(threads))
        if single:
            st = int(status[0])
            if st == Status.UNREACHABLE:
                self.ik_full(P[0], branch)  # raises with the chain named
            if st == Status.SINGULAR:
                raise SingularityError(f"{what} is singular at pose {P[0].tolist()}", what=what, rcond=0.0)
            return J[0]
        return J, status

    def inverse_jacobian(self, pose, branch=1, *, threads=None):
        """``J⁻¹ = J_q⁻¹ J_x`` (Eq. 35), ``q̇ = J⁻¹ ẋ``: (4, 4); batched → ``(J (N,4,4), status)``.
        Singular (a rod perpendicular to its rail) → :class:`SingularityError`."""
        return self._jac(pose, branch, "inverse", threads, "J_q (serial singularity)")

    def jacobian(self, pose, branch=1, *, threads=None):
        """``J = J_x⁻¹ J_q`` (Eq. 36), ``ẋ = J q̇``: (4, 4); batched → ``(J, status)``.
        Singular ``J_x`` (parallel singularity) → :class:`SingularityError`."""
        return self._jac(pose, branch, "forward", threads, "J_x (parallel singularity)")

    def jacobians(self, pose, branch=1, *, threads=None):
        """``(J_q, J_x)`` of Eq. (34): ``J_q`` as its diagonal (4,) and ``J_x`` (4, 4)
        (batched: leading N axis)."""
        P, single = V.poses(pose, 4)
        q = self.ik(P, branch, threads=threads)
        jx, _ = _core.h4_jacobian(self._model, P, _branch(branch), "jx", V.threads(threads))
        A = self.rail_origins + q[..., None] * self.rail_dirs
        AB = self.ball_joints(P) - A
        jq = np.einsum("nij,ij->ni", AB, self.rail_dirs)
        if single:
            if np.isnan(q[0]).any():
                self.ik_full(P[0], branch)
            return jq[0], jx[0]
        return jq, jx

    # --- area: fk ---

    # --- area: statics ---

    # --- area: forces ---

    # --- area: importers ---

    # --- area: singularity ---

    # --- area: scan ---
    def __reduce__(self):
        """Pickle as ``to_dict()`` (rebuilt by the validated constructor), so robots can
        be shipped to Dask workers (``pk.scan(..., client=...)``)."""
        from ._robot_pickle import rebuild_robot

        return (rebuild_robot, (self.to_dict(),))

    # --- area: accuracy ---

    # --- area: architecture ---


__all__ = ["H4", "E1_CHAPTER", "E2_CHAPTER"]
