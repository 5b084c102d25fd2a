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

import dataclasses
import math

import numpy as np

import parakin._core as _core
import parakin._validate as V
from ..errors import ModelError
from ..io import toml as _toml
from ..status import Status, raise_for_status
from . import accuracy as _acc
from . import architecture as _arch
from . import fk as _fk
from . import singularity as _sing
from .architecture import H4Limits
from .kinematics import E1_CHAPTER, E2_CHAPTER, ball_joints as _ball_joints, branch_signs as _branch
from .kinematics import H4IK


#: Scalar fast path: input types handed straight to ``_core.h4_*_one`` (validated there;
#: anything refused, and every non-OK status, goes down the batched path, which raises as
#: it always has), and the branch arrays of ``branch=+1`` / ``branch=-1``.
_ONE = frozenset((np.ndarray, list, tuple))
_BRANCH_ONE = {1: np.ones(4), -1: -np.ones(4)}
for _b in _BRANCH_ONE.values():
    _b.flags.writeable = False


def _branch_one(branch):
    """The branch array of an ``int`` ±1 branch (the common case), else ``None``."""
    return _BRANCH_ONE.get(branch) if type(branch) is int else None


class H4:
    """An H4 robot (immutable).

    Parameters
    ----------
    rail_origins : (4, 3) array_like
        Rail origins ``P_i``.
    rod_lengths : (4,) array_like
        Parallelogram rod lengths ``M_i``.
    h, d : float
        Nacelle offsets of Eq. (12).
    rail_dirs : (4, 3) array_like, optional
        Rail directions ``z_i`` (default +z for all).
    e1, e2 : (4,) array_like, optional
        E-sign patterns of Eq. (12) (default the chapter's).
    axis : (3,) array_like
        Nacelle revolute axis v (only +z is supported by Eq. 12).
    name, home : str, (4,) array_like
        Label and home pose ``[x, y, z, θ]``.
    u : (4, 3) array_like, optional
        Rod-pair directions ``u_i = B_i1 B_i2`` (§3.2.2; normalised). Default: the
        chapter's rule ``u_i ∥ v × (B_i − P_i)`` at x = y = θ = 0, which reproduces the
        printed u_i of the chapter preset.
    limits : H4Limits, optional
        :class:`parakin.H4Limits` physical limits (default ``None`` = ``H4Limits()``).
    check_architecture : bool
        If true, reject (``ModelError``) a design that cannot rotate about v anywhere in
        its nominal workspace (:func:`parakin.h4.architecture.validate_architecture`).

    Raises
    ------
    parakin.errors.ModelError
        Invalid parameters, naming the field.
    """

    kind = "h4"

    def __init__(self, rail_origins, rod_lengths, h, d, rail_dirs=None, e1=E1_CHAPTER,
                 e2=E2_CHAPTER, axis=(0.0, 0.0, 1.0), name="H4", home=None, u=None, limits=None,
                 check_architecture=False):
        try:
            P = V.fixed(rail_origins, (4, 3), "rail_origins", finite=False)
            Z = V.fixed(np.tile([0.0, 0.0, 1.0], (4, 1)) if rail_dirs is None else rail_dirs,
                        (4, 3), "rail_dirs", finite=False)
            M = V.fixed(rod_lengths, (4,), "rod_lengths", finite=False)
            e1 = V.fixed(e1, (4,), "e1", finite=False)
            e2 = V.fixed(e2, (4,), "e2", finite=False)
            ax = V.fixed(axis, (3,), "axis", finite=False)
            U = None if u is None else V.fixed(u, (4, 3), "u", finite=False)
            h = V.real(h, "h", finite=False)
            d = V.real(d, "d", finite=False)
            check_architecture = V.flag(check_architecture, "check_architecture")
            if home is not None:
                home = V.fixed(home, (4,), "home")
        except ModelError:
            raise
        except ValueError as exc:
            raise ModelError(str(exc), field=getattr(exc, "name", None)) from None
        self._model = _core.H4Model(P, Z, M, h, d, e1, e2, ax, U)
        self.name = str(name)
        self.home = np.array([0.0, 0.0, -float(np.mean(M)) / math.sqrt(2), 0.0]) if home is None else home
        self._init_architecture(limits, check_architecture)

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
            **self._architecture_dict(),
        }

    def to_toml(self, path) -> None:
        """Write a parakin TOML robot file (read back by :func:`parakin.load_robot`)."""
        _toml.save_toml(self, path)

    # --- geometry ---------------------------------------------------------------------
    def ball_joints(self, pose) -> np.ndarray:
        """Ball-joint centres ``B_i`` (Eq. 12): (4, 3) or (N, 4, 3)."""
        P, single = V.poses(pose, 4)
        B = _ball_joints(self.h, self.d, self.e1, self.e2, P)
        B[~np.isfinite(P).all(axis=1)] = np.nan  # non-finite rows of a batch: undefined, as in every batch
        return B[0] if single else B

    # --- inverse kinematics -----------------------------------------------------------
    def ik_full(self, pose, branch=1, *, threads=None) -> H4IK:
        """Inverse kinematics (Eq. 11) with status. Single pose: raises
        :class:`UnreachablePoseError` naming the chain; batch: status ``UNREACHABLE`` and NaN
        for that chain, ``INVALID_INPUT`` for non-finite rows."""
        if threads is None and type(pose) in _ONE and (b := _branch_one(branch)) is not None:  # fast path
            try:
                q, st = _core.h4_ik_one(self._model, pose, b)
            except Exception:  # noqa: BLE001 (the batched path below raises the documented error)
                pass
            else:
                if st == 0:
                    return H4IK(q, st, 0)
        P, single = V.poses(pose, 4)
        q, status = _core.h4_ik(self._model, P, _branch(branch), V.threads(threads))
        bad = np.isnan(q)
        chain = np.where(bad.any(axis=1), bad.argmax(axis=1) + 1, 0)
        chain[status != Status.UNREACHABLE] = 0
        if single:
            if status[0] == Status.UNREACHABLE:
                c = int(chain[0])
                raise_for_status(
                    Status.UNREACHABLE, "inverse kinematics",
                    f"pose {P[0].tolist()} is unreachable: chain {c} (rod length {self.rod_lengths[c - 1]:g}) "
                    f"cannot reach its rail", chain=c, pose=P[0].copy())
            return H4IK(q[0], int(status[0]), 0)
        return H4IK(q, status, chain)

    def ik(self, pose, branch=1, *, threads=None) -> np.ndarray:
        """Actuator positions ``q`` (4,) or (N, 4), Eq. (11). ``branch=+1`` is the
        chapter's (actuator above its ball joint)."""
        if threads is None and type(pose) in _ONE and (b := _branch_one(branch)) is not None:  # fast path
            try:
                q, st = _core.h4_ik_one(self._model, pose, b)
            except Exception:  # noqa: BLE001 (ik_full below raises the documented error)
                pass
            else:
                if st == 0:
                    return q
        return self.ik_full(pose, branch, threads=threads).q

    def _jac(self, pose, branch, which, threads, what):
        if threads is None and type(pose) in _ONE and (b := _branch_one(branch)) is not None:  # fast path
            try:
                J, st = _core.h4_jacobian_one(self._model, pose, b, which)
            except Exception:  # noqa: BLE001 (the batched path below raises the documented error)
                pass
            else:
                if st == 0:
                    return J
        P, single = V.poses(pose, 4)
        J, status = _core.h4_jacobian(self._model, P, _branch(branch), which, V.threads(threads))
        if single:
            st = int(status[0])
            if st == Status.UNREACHABLE:
                self.ik_full(P[0], branch)  # raises with the chain named
            raise_for_status(st, what, {Status.SINGULAR: f"{what} is singular at pose {P[0].tolist()}"})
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

    # --- forward kinematics, velocities, accelerations, dexterity (§3.2-3.6; parakin.h4.fk)
    def fk(self, q, *, limits=None, realizable=False, threads=None, certified=False):
        """All real assembly modes for joint coordinates ``q`` (4,) or (N, 4) →
        :class:`parakin.h4.fk.H4FK` (``.poses``, ``.residuals``, ``.branches``,
        ``.near_singular``, ``.roots``, ``.status``, ``.reason``). Unreachable q → empty
        result with status UNREACHABLE and a reason.

        With ``limits`` (an :class:`parakin.H4Limits`, or ``True`` for the robot's own /
        default limits) or ``realizable=True``, every mode is checked against the physical
        limits (stroke, ball-joint cones, rod/parallelogram interference, rotation range):
        ``.limits`` holds the :class:`parakin.H4LimitsCheck` of the modes and ``.realizable``
        their ``ok`` flags; ``realizable=True`` keeps only the realizable modes (single q).
        ``certified=True`` proves the number of real modes and encloses each one
        (``.certified``, ``.enclosures``; see :func:`parakin.h4.fk.fk`)."""
        if limits is None and realizable is False and threads is None and certified is False and type(q) in _ONE:  # fast path
            out = _fk._fk_one(self, q)
            if out is not None:
                return out
        realizable = V.flag(realizable, "realizable")
        res = _fk.fk(self, q, threads=threads, certified=certified)
        if limits is None and not realizable:
            return res
        lim = None if limits is True else limits
        if np.ndim(res.count) == 0:
            k = int(res.count)
            qq = V.fixed(q, (4,), "q")
            if k == 0:
                chk = None
                ok = np.zeros(0, dtype=bool)
            else:
                chk = self.check_limits(res.poses, lim, q=np.tile(qq, (k, 1)))
                ok = np.asarray(chk.ok, dtype=bool).reshape(k)
            out = dataclasses.replace(res)
            if realizable and k:
                keep = np.flatnonzero(ok)
                out = dataclasses.replace(res, poses=res.poses[keep], residuals=res.residuals[keep],
                                          branches=res.branches[keep], near_singular=res.near_singular[keep],
                                          count=int(keep.size),
                                          enclosures=None if res.enclosures is None else res.enclosures[keep])
                chk = self.check_limits(out.poses, lim, q=np.tile(qq, (keep.size, 1))) if keep.size else None
                ok = ok[keep]
            object.__setattr__(out, "limits", chk)
            object.__setattr__(out, "realizable", ok)
            return out
        # batch: per-row flags over the padded (N, 16) modes
        Q = np.asarray(q, dtype=float)
        N, kmax = res.poses.shape[:2]
        flat = res.poses.reshape(-1, 4)
        valid = np.isfinite(flat).all(axis=1)
        ok = np.zeros(N * kmax, dtype=bool)
        if valid.any():
            chk = self.check_limits(flat[valid], lim, q=np.repeat(Q, kmax, axis=0)[valid])
            ok[valid] = np.asarray(chk.ok, dtype=bool)
        out = dataclasses.replace(res)
        object.__setattr__(out, "limits", None)
        object.__setattr__(out, "realizable", ok.reshape(N, kmax))
        return out

    def fk_polynomial(self, q, method="direct", theta0=0.0):
        """FK polynomial in T = tan((θ − θ0)/2), highest power first: ``"direct"`` (degree
        8, minimal) or ``"chapter"`` (Eqs. 15-32, degree 12 = 8 × spurious quartic)."""
        return _fk.fk_polynomial(self, q, method, theta0)

    def fk_track(self, q_traj, pose0, **options):
        """Real-time FK along ``q_traj`` (N, 4) from ``pose0`` → :class:`parakin.h4.fk.H4Track`;
        raises :class:`UnreachablePoseError` when no assembly mode continues."""
        return _fk.fk_track(self, q_traj, pose0, **options)

    def joint_velocity(self, pose, xdot, branch=1):
        """``q̇ = J⁻¹ ẋ`` (Eq. 35)."""
        return _fk.joint_velocity(self, pose, xdot, branch)

    def twist(self, pose, qdot, method="solve", branch=1, **kw):
        """Nacelle twist ẋ from q̇: solve ``J⁻¹ ẋ = q̇`` (Eq. 36) or ``method="quasi-newton"``
        (Eq. 37 corrected)."""
        return _fk.twist(self, pose, qdot, method, branch, **kw)

    def acceleration(self, pose, xdot, xddot, branch=1):
        """Joint accelerations ``q̈ = J⁻¹ ẍ + (d/dt J⁻¹) ẋ`` (derived from Eq. 12)."""
        return _fk.acceleration(self, pose, xdot, xddot, branch)

    def forward_acceleration(self, pose, xdot, qddot, branch=1):
        """Nacelle acceleration ``ẍ = J (q̈ − (d/dt J⁻¹) ẋ)``."""
        return _fk.forward_acceleration(self, pose, xdot, qddot, branch)

    def homogenised_inverse_jacobian(self, pose, length=None, branch=1):
        """``J⁻¹ diag(1, 1, 1, 1/L)`` (characteristic length L)."""
        return _fk.homogenised_inverse_jacobian(self, pose, length, branch)

    def condition_number(self, pose, length=None, ord=2, branch=1):
        """``κ = ‖J⁻¹‖‖J‖`` (Eq. 42), 2-norm; ≈ 8.559 at the chapter's origin pose."""
        return _fk.condition_number(self, pose, length, ord, branch)

    def manipulability(self, pose, length=None, branch=1):
        """``|det J| = 1/|det J⁻¹|`` (§3.6.1)."""
        return _fk.manipulability(self, pose, length, branch)

    def optimal_characteristic_length(self, pose, bounds=(1e-2, 1e3), branch=1):
        """``(L, κ)`` minimising the homogenised condition number at one pose."""
        return _fk.optimal_characteristic_length(self, pose, bounds, branch)

    def is_isotropic(self, pose, length=None, tol=1e-9, branch=1):
        """``κ == 1`` within ``tol`` (``length="optimal"`` allowed)."""
        return _fk.is_isotropic(self, pose, length, tol, branch)

    # --- singularities and the closest linear complex (§4; parakin.h4.singularity) ---
    def governing_lines(self, pose, branch=1, *, u=None, threads=None, return_status=False):
        """Governing-line matrix ``J_S`` (chapter Eq. 51): (6, 6) or (N, 6, 6).

        Columns are Plücker lines (direction; moment about the nacelle centre B):
        ``[S_i; BC_k × S_i]`` for the rod forces (S_i unit from B_i towards A_i; k = 1 for
        chains 1-2, 2 for 3-4) and ``[0; S_C1]``, ``[0; S_C2]`` for the constraint moments
        (``S_C = unit((S_n × S_n') × v)``, ``S_ni = unit(A_iB_i × u_i)``), so
        ``J_S [f; m_C] = [F_e; M_e]`` (Eq. 52). ``u`` (4, 3): parallelogram short-side
        directions (default: the chapter's printed ones). Independent of z. Single pose:
        unreachable → :class:`UnreachablePoseError`, undefined S_C → :class:`SingularityError`;
        batched: NaN rows (``return_status=True`` also returns the status)."""
        return _sing.h4_governing_lines(self, pose, branch, u=u, threads=threads, return_status=return_status)

    def lcaa(self, pose, branch=1, *, u=None, threads=None):
        """Closest linear complex of the six governing lines (chapter Eqs. 58-60).

        Returns :class:`parakin.h4.singularity.H4LCAA` with ``.axis`` (6,) Plücker ``(c, c̄ − p c)``
        (moments about B), ``.pitch``, ``.sigma`` (= √λ, 0 at a singularity), ``.eigenvalue`` λ,
        ``.complex`` (c, c̄) with ``|c| = 1``; batched inputs give arrays and a ``.status``.
        Matrix: ``M = Ω J_S J_Sᵀ Ω`` with ``D = diag(1,1,1,0,0,0)`` (exact 3×3 Schur reduction).
        This reproduces the chapter's two cases (§4.4) to the printed digits *after* projecting
        its 4-decimal poses with :meth:`project_to_singularity` (tests)."""
        return _sing.h4_lcaa(self, pose, branch, u=u, threads=threads)

    def singularities(self, pose, branch=1, *, u=None, rank_rtol=1e-8, meet_atol=1e-8, serial_tol=1e-9,
                      threads=None):
        """Named singularity measures (:class:`parakin.h4.singularity.H4Singularities`):
        ``det`` (det J_S = ``constraint × parallel``), ``constraint`` ((S_C1 × S_C2)·v, Eqs.
        57/64), ``parallel`` (zero iff J⁻¹ of Eq. 35 is singular), ``architecture`` (both zero
        iff rank J_S[:, :4] < 4), ``serial`` (diag of J_P, Eqs. 54-56) and ``serial_singular``,
        ``condition`` / ``type`` (Grassmann 3a/3b/3c/3d; "Type II" = 3b), ``rank_ratio``,
        ``klein_max`` (Eq. 53). One pose or (N, 4) poses (arrays + ``status``)."""
        return _sing.h4_singularities(self, pose, branch, u=u, rank_rtol=rank_rtol, meet_atol=meet_atol,
                                serial_tol=serial_tol, threads=threads)

    def serial_jacobian(self, pose, branch=1, *, threads=None):
        """``J_P = diag(cos θ_i)``, ``cos θ_i = z_i·S_i`` (chapter Eqs. 54-56): (4, 4) or
        (N, 4, 4). Serial singularity where a rod is perpendicular to its rail."""
        return _sing.h4_serial_jacobian(self, pose, branch, threads=threads)

    def project_to_singularity(self, pose, kind="architecture", branch=1, *, u=None, free=(0, 1, 3),
                               tol=1e-14, maxiter=50):
        """Nearest pose on a singular set by minimum-norm Gauss-Newton (central differences)
        over the coordinates ``free`` (default x, y, θ; z is irrelevant for J_S).

        ``kind``: ``"architecture"`` (both conditions of ``singularities().architecture``: a
        curve in (x, y, θ)), ``"constraint"`` ((S_C1 × S_C2)·v = 0, Eq. 64) or ``"parallel"``.
        The chapter prints its singular poses to 4 decimals, too few for its LCAA digits:
        project them first (moves < 4e-5). Returns :class:`parakin.h4.singularity.Projection`."""
        return _sing.h4_project_to_singularity(self, pose, kind, branch, u=u, free=free, tol=tol, maxiter=maxiter)

    def lcaa_map(self, xs, ys, theta=-1.5080, z=0.0, branch=1, *, u=None, threads=None):
        """σ and pitch of the closest linear complex (plus λ, det J_S, constraint and parallel
        factors) over the grid ``xs × ys`` at fixed (θ, z): the chapter's Figs. 21-22 use
        x ∈ [−10.1, −9.1], y ∈ [−9.9, −8.9], θ = −1.5080, z = 0. Returns
        :class:`parakin.h4.singularity.LCAAMap` ((nx, ny) arrays, ``indexing="ij"``; NaN where a
        chain cannot reach)."""
        return _sing.h4_lcaa_map(self, xs, ys, theta, z, branch, u=u, threads=threads)

    def constraint_surface(self, xs, ys, n_theta=721, z=0.0, branch=1, *, u=None, max_roots=8, threads=None):
        """The constraint-singular surface (Eq. 64, Fig. 20) as θ(x, y): all θ ∈ [−π, π) with
        (S_C1 × S_C2)·v = 0 per grid node, (nx, ny, max_roots) ascending, NaN-padded. Sign
        changes of the smooth unnormalised product on an ``n_theta`` grid, refined by
        bisection (60 halvings); roots where S_C is undefined or a chain cannot reach are
        dropped."""
        return _sing.h4_constraint_surface(self, xs, ys, n_theta, z, branch, u=u, max_roots=max_roots, threads=threads)

    def __reduce__(self):
        """Pickle as ``to_dict()`` (rebuilt by the validated constructor), so robots can
        be shipped to Dask workers (``pk.scan(..., client=...)``)."""
        return (_from_dict, (self.to_dict(),))

    # --- accuracy (parakin.h4.accuracy) ---
    def accuracy_bound(self, pose, dq=0.01, dM=0.01, dP=0.01, branch=1, *, threads=None):
        """Worst-case pose error ``[x, y, z, θ]`` for actuator (dq), rod-length (dM) and
        rail-position (dP) tolerances: ``.worst`` = ``.actuator + .rod_length +
        .rail_position``. See :func:`parakin.h4.accuracy.h4_accuracy_bound`."""
        return _acc.h4_accuracy_bound(self, pose, dq, dM, dP, branch, threads=threads)

    def accuracy_along(self, poses, dq=0.01, dM=0.01, dP=0.01, branch=1, *, threads=None):
        """:meth:`accuracy_bound` over many poses with the component-wise maximum ``.emax``."""
        return _acc.h4_accuracy_along(self, poses, dq, dM, dP, branch, threads=threads)

    def monte_carlo_accuracy(self, pose, n=5000, sigma_q=0.01 / 3, sigma_M=0.01 / 3, sigma_P=0.01 / 3, seed=0,
                             method="fk", requirement_rms=None, **kw):
        """Monte Carlo accuracy at one pose (actuator, rod-length, rail-origin errors; Rust).
        See :func:`parakin.h4.accuracy.h4_monte_carlo_accuracy`."""
        return _acc.h4_monte_carlo_accuracy(self, pose, n, sigma_q, sigma_M, sigma_P, seed, method, requirement_rms, **kw)

    # --- architecture, limits and workspace (§2, §5; parakin.h4.architecture) ---
    limits = None  # H4Limits or None (= H4Limits() defaults); set by __init__ / presets

    u = property(lambda self: self._model.u, doc="(4, 3) unit rod-pair directions u_i (§3.2.2)")

    def _init_architecture(self, limits, check_architecture):
        if limits is not None and not isinstance(limits, H4Limits):
            if isinstance(limits, dict):
                limits = H4Limits.from_dict(limits)
            else:
                raise ModelError(f"limits must be a parakin.H4Limits or a dict, got {type(limits).__name__}",
                                 field="limits")
        self.limits = limits
        if check_architecture:
            _arch.validate_architecture(self)

    def _architecture_dict(self) -> dict:
        d = {"u": self.u.tolist()}
        if self.limits is not None:
            d["limits"] = self.limits.to_dict()
        return d

    @classmethod
    def symmetric(cls, radius=48.0, qz=42.0, h=6.0, d=6.0, limits=None) -> "H4":
        """The symmetric (90°) actuator arrangement of §2.2 / Fig. 6(a): vertical rails at
        ``P_i = (−r, −r), (−r, r), (r, r), (r, −r)``, rod lengths such that the home pose
        ``(0, 0, −qz, 0)`` gives q = 0, u_i by the §3.2.2 rule. The chapter says such an
        arrangement has "internal singularities": Eq. (5) fails on the whole central axis
        x = y = 0 (every z, θ) and on the plane θ = 0, y = 0 (see
        :meth:`architecture_conditions`)."""
        try:
            radius, qz, h, d = (V.real(v, n) for v, n in ((radius, "radius"), (qz, "qz"), (h, "h"), (d, "d")))
        except ValueError as exc:
            raise ModelError(str(exc), field=getattr(exc, "name", None)) from None
        P = np.array([[-radius, -radius, 0.0], [-radius, radius, 0.0], [radius, radius, 0.0], [radius, -radius, 0.0]])
        home = np.array([0.0, 0.0, -float(qz), 0.0])
        B = np.stack([h * np.array(E1_CHAPTER), d * np.array(E2_CHAPTER), np.full(4, -float(qz))], axis=-1)
        M = np.linalg.norm(B - P, axis=1)
        return cls(P, M, h, d, name=f"H4 symmetric (r = {radius:g})", home=home, limits=limits,
                   check_architecture=True)

    @classmethod
    def asymmetric(cls) -> "H4":
        """The chapter's non-symmetric arrangement (§2.2, §3.2.2, Figs. 10-11): the
        :meth:`chapter_example` preset, in which chains 3 and 4 sit at (6, 48) and (48, −6)
        instead of (48, 48) and (48, −48), breaking the half-turn and mirror symmetries that
        cause the symmetric layout's internal singularities."""
        return cls.chapter_example()

    @classmethod
    def inclined_rails(cls, tilt_deg=20.0, base=None, limits=None) -> "H4":
        """Rails along arbitrary directions z_i: each rail of ``base`` (default the chapter
        preset) tilted by ``tilt_deg`` about its origin, its top leaning away from the
        nacelle axis, ``z_i = cos t e_z + sin t e_r`` (e_r the horizontal unit vector from the
        axis to P_i). P_i, M_i, u_i and the home pose of ``base`` are kept (q ≠ 0 at home).
        The IK is the general Eq. (11) with ``d_i·z_i``."""
        base = cls.chapter_example() if base is None else base
        if not isinstance(base, H4):
            raise ModelError(f"inclined_rails: base must be an H4, got {type(base).__name__}", field="base")
        try:
            tilt_deg = V.real(tilt_deg, "tilt_deg", -90.0, 90.0)
        except ValueError as exc:
            raise ModelError(str(exc), field="tilt_deg") from None
        t = math.radians(tilt_deg)
        er = base.rail_origins * np.array([1.0, 1.0, 0.0])
        n = np.linalg.norm(er, axis=1, keepdims=True)
        if np.any(n < 1e-12):
            raise ModelError("inclined_rails: a rail origin lies on the nacelle axis (no outward direction)",
                             field="rail_origins")
        Z = math.cos(t) * np.array([0.0, 0.0, 1.0]) + math.sin(t) * er / n
        return cls(base.rail_origins, base.rod_lengths, base.h, base.d, rail_dirs=Z, e1=base.e1, e2=base.e2,
                   name=f"{base.name}, rails tilted {float(tilt_deg):g}°", home=base.home, u=base.u,
                   limits=limits if limits is not None else base.limits, check_architecture=True)

    def mobility(self, chains=("P-U-U",) * 4):
        """Eq. (1) mobility count with its terms (:func:`parakin.h4.architecture.mobility`);
        4 for the chapter's design (Σ = 4·5 + 2 = 22, L = 3, 22 − 18 = 4)."""
        return _arch.mobility(chains, "articulated")

    def architecture_conditions(self, pose, *, tol=1e-6, q=None, branch=1, threads=None):
        """Eqs. (2)-(6), (57) at one pose (4,) or many (N, 4) → :class:`parakin.H4Conditions`
        (named fields: ``eq5_value``, ``sc_sine``, ``eq6_sine_12`` …, booleans ``rotation_ok`` …)."""
        return _arch.architecture_conditions(self, pose, tol=tol, q=q, branch=branch, threads=threads)

    def validate_architecture(self, poses=None, *, tol=1e-6):
        """Raise ``ModelError`` if the nacelle cannot rotate about v anywhere in the nominal
        workspace (:func:`parakin.h4.architecture.nominal_workspace`); else return the share
        of sampled reachable poses where the conditions hold."""
        return _arch.validate_architecture(self, poses, tol=tol)

    def check_limits(self, pose, limits=None, *, q=None, branch=1, threads=None):
        """Physical limits at one pose (4,) or many (N, 4) → :class:`parakin.H4LimitsCheck`
        (margins, minimum distances, booleans, ``failed()``). ``q`` replaces the IK, e.g. by
        the common actuator vector of forward-kinematics assembly modes."""
        return _arch.check_limits(self, pose, limits, q=q, branch=branch, threads=threads)

    def workspace(self, xs, ys, zs, thetas, limits=None, require_conditions=False, *, condition_tol=1e-6,
                  branch=1, threads=None):
        """Workspace by discretisation (§5) → :class:`parakin.H4Workspace` (boolean grid
        (nθ, nx, ny, nz), volume per θ, failures per check)."""
        return _arch.workspace(self, xs, ys, zs, thetas, limits, require_conditions=require_conditions,
                         condition_tol=condition_tol, branch=branch, threads=threads)


def _from_dict(d: dict) -> H4:
    """Inverse of :meth:`H4.to_dict` (what pickling stores)."""
    d = dict(d)
    d.pop("kind", None)
    return H4(**d)


__all__ = ["H4", "E1_CHAPTER", "E2_CHAPTER"]
