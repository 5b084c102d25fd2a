"""Cable-driven parallel robots: the :class:`CableRobot` model and its kinematics.

Conventions (``CONVENTIONS.md``; Su et al. 2001): world frame z up, gravity −z; base
anchors ``a_i`` (world), platform anchors ``b_i`` (platform frame); pose
``[x, y, z, α, β, γ]`` with ``R = Rz(α) Ry(β) Rx(γ)`` (Eq. 11); cable vector
``l_i = p + R b_i − a_i`` (Eq. 9); unit vector ``u_i`` from base to platform anchor;
Jacobian row ``[u_iᵀ, ((R b_i) × u_i)ᵀ]`` so ``l̇ = J [ṗ; ω]``; statics ``Jᵀ f = w``.
"""

from __future__ import annotations

import numpy as np

import parakin._core as _core
import parakin._validate as V
from ..errors import ModelError
from ..io import toml as _toml
from ..status import Status, raise_for_status
from . import accuracy as _acc
from . import fk as _fk
from . import forces as _forces
from . import singularity as _sing
from . import statics as _statics
from . import stiffness as _stiff
from .kinematics import CableIK

G0 = 9.80665

#: Input types the scalar fast path hands straight to the ``_core.*_one`` entry points
#: (validated there; anything they refuse — and every non-OK status — goes down the batched
#: path, which raises exactly as it always has).
_ONE = frozenset((np.ndarray, list, tuple))


class CableRobot:
    """A cable robot with m ≥ 6 cables (immutable). All parameters in SI units.

    Parameters
    ----------
    base : (m, 3) array_like
        Base anchors ``a_i`` in the world frame [m].
    platform : (m, 3) array_like
        Platform anchors ``b_i`` in the platform frame [m].
    mass : float
        Platform mass [kg].
    com : (3,) array_like
        Centre of mass in the platform frame [m].
    cable_mass : float or (m,) array_like
        Cable mass per length [kg/m].
    ea : float or (m,) array_like or None
        Axial stiffness EA [N]; ``None`` = inextensible.
    f_min, f_max : float or (m,) array_like
        Tension bounds [N].
    g : float
        Gravity [m/s²].
    name : str
        Label used in reports.
    home : (6,) array_like, optional
        Home pose.

    Raises
    ------
    parakin.errors.ModelError
        Invalid parameters, naming the field.
    """

    kind = "cable"

    def __init__(self, base, platform, mass, com=(0.0, 0.0, 0.0), cable_mass=0.0, ea=None,
                 f_min=0.0, f_max=np.inf, g=G0, name="cable robot", home=None):
        try:
            base = V.points(base, "base")
            platform = V.points(platform, "platform")
            m = base.shape[0]
            com = V.fixed(com, (3,), "com", finite=False)
            cm = V.fixed(cable_mass, (m,), "cable_mass", finite=False)
            fmin = V.fixed(f_min, (m,), "f_min", finite=False)
            fmax = V.fixed(f_max, (m,), "f_max", finite=False)
            eav = None if ea is None else V.fixed(ea, (m,), "ea", finite=False)
            mass = V.real(mass, "mass", finite=False)
            g = V.real(g, "g", finite=False)
            _check_scale(base, "base", spread=True)
            _check_scale(platform, "platform", spread=False)
            if home is not None:
                home = V.fixed(home, (6,), "home")
        except ModelError:
            raise
        except ValueError as exc:
            raise ModelError(str(exc), field=getattr(exc, "name", None)) from None
        self._model = _core.CableModel(base, platform, mass, com, cm, fmin, fmax, eav, g)
        self.name = str(name)
        if home is None:
            # centroid of the base anchors, lowered by half their radius (a neutral default)
            c = base.mean(axis=0)
            r = float(np.max(np.linalg.norm(base[:, :2] - c[:2], axis=1)))
            home = np.array([c[0], c[1], c[2] - 0.5 * r, 0.0, 0.0, 0.0])
        self.home = home

    @classmethod
    def _from_model(cls, model, name, home):
        obj = cls.__new__(cls)
        obj._model = model
        obj.name = name
        obj.home = np.asarray(home, dtype=float)
        return obj

    @classmethod
    def fast_2001(cls) -> "CableRobot":
        """The FAST feed cabin of Su et al. (2001), in SI.

        The paper's Fig. 3 (anchor layout) is missing; this is the classical semi-regular
        6-6 layout of ``CONVENTIONS.md``: towers of radius 250 m with tops at z = 0, base
        anchors at 0°/120°/240° ± 10°, cabin (radius 3 m) anchors at 60°/180°/300° ± 10°
        in the cabin plane, base c−10° cabled to cabin c−50° and c+10° to c+50°; cable
        order by base angle −10°, 10°, 110°, 130°, 230°, 250°. Cabin 20 t at p, cables
        6.28 kg/m, inextensible. Home pose (0, 0, −150 m, 0, 0, 0).
        """
        return cls._from_model(_core.CableModel.fast_2001(), "FAST (Su et al. 2001)",
                               [0.0, 0.0, -150.0, 0.0, 0.0, 0.0])

    # --- parameters -------------------------------------------------------------------
    n_cables = property(lambda self: self._model.n_cables, doc="number of cables m")
    base = property(lambda self: self._model.base, doc="(m, 3) base anchors, world frame [m]")
    platform = property(lambda self: self._model.platform, doc="(m, 3) platform anchors [m]")
    mass = property(lambda self: self._model.mass, doc="platform mass [kg]")
    com = property(lambda self: self._model.com, doc="(3,) centre of mass, platform frame [m]")
    cable_mass = property(lambda self: self._model.cable_mass, doc="(m,) cable mass per length [kg/m]")
    ea = property(lambda self: self._model.ea, doc="(m,) axial stiffness EA [N] or None")
    f_min = property(lambda self: self._model.f_min, doc="(m,) tension lower bounds [N]")
    f_max = property(lambda self: self._model.f_max, doc="(m,) tension upper bounds [N]")
    g = property(lambda self: self._model.g, doc="gravity [m/s²]")

    @property
    def weight(self) -> float:
        """Platform weight m g [N]."""
        return self.mass * self.g

    def __repr__(self):
        return f"CableRobot(name={self.name!r}, m={self.n_cables}, mass={self.mass:g} kg)"

    def to_dict(self) -> dict:
        """Plain-Python description (what :meth:`to_toml` writes)."""
        d = {
            "kind": "cable",
            "name": self.name,
            "base": self.base.tolist(),
            "platform": self.platform.tolist(),
            "mass": self.mass,
            "com": self.com.tolist(),
            "cable_mass": self.cable_mass.tolist(),
            "f_min": self.f_min.tolist(),
            "f_max": self.f_max.tolist(),
            "g": self.g,
            "home": self.home.tolist(),
        }
        if self.ea is not None:
            d["ea"] = self.ea.tolist()
        return d

    def to_toml(self, path) -> None:
        """Write a parakin TOML robot file (read back by :func:`parakin.load_robot`)."""
        _toml.save_toml(self, path)

    # --- kinematics -------------------------------------------------------------------
    def ik_full(self, pose, *, threads=None) -> CableIK:
        """Straight-line inverse kinematics with unit and cable vectors and status.

        One pose ``(6,)`` → arrays without the leading axis and an ``int`` status (a
        zero-length cable raises :class:`SingularityError`); ``(N, 6)`` → batched arrays
        and a ``(N,)`` uint8 status (non-finite rows: ``INVALID_INPUT`` and NaN).
        """
        if threads is None and type(pose) in _ONE:  # scalar fast path
            try:
                lengths, units, vectors, st = _core.cable_ik_one(self._model, pose)
            except Exception:  # noqa: BLE001 (the batched path below raises the documented error)
                pass
            else:
                if st == 0:
                    return CableIK(lengths, units, vectors, st)
        P, single = V.poses(pose, 6)
        lengths, units, vectors, status = _core.cable_ik(self._model, P, V.threads(threads))
        if single:
            st = int(status[0])
            if st == Status.SINGULAR:
                zero = np.flatnonzero(lengths[0] == 0)
                if zero.size:
                    i = int(zero[0]) + 1
                    raise_for_status(st, "cable direction", f"cable {i} (numbered from 1) has zero length at this "
                                     "pose: its direction is undefined", cable=i)
                raise_for_status(st, "cable length", f"the cable lengths are not representable at pose "
                                 f"{P[0].tolist()} (overflow: coordinates too large)", cable=0)
            if st != Status.OK:
                raise_for_status(st, "inverse kinematics", f"inverse kinematics failed at pose {P[0].tolist()}")
            return CableIK(lengths[0], units[0], vectors[0], st)
        return CableIK(lengths, units, vectors, status)

    def ik(self, pose, *, threads=None) -> np.ndarray:
        """Straight cable lengths ``|p + R b_i − a_i|`` (Eqs. 9-12): ``(m,)`` or ``(N, m)``.

        A single pose with a zero-length cable raises :class:`SingularityError`; in a batch,
        non-finite rows give NaN (use :meth:`ik_full` for the status array)."""
        if threads is None and type(pose) in _ONE:  # scalar fast path
            try:
                lengths, st = _core.cable_lengths_one(self._model, pose)
            except Exception:  # noqa: BLE001 (the batched path below raises the documented error)
                pass
            else:
                if st == 0:
                    return lengths
        P, single = V.poses(pose, 6)
        lengths, status = _core.cable_lengths(self._model, P, V.threads(threads))
        if single:
            if status[0] == Status.SINGULAR:
                return self.ik_full(P[0]).lengths  # raises with the cable named
            return lengths[0]
        return _nan_rows(status, lengths)

    def ik_jacobian(self, pose, *, threads=None, return_status=False):
        """Lengths and Jacobian in one pass: ``(lengths (m,), J (m, 6))`` or batched
        ``((N, m), (N, m, 6))`` (plus the status array with ``return_status``)."""
        if threads is None and return_status is False and type(pose) in _ONE:  # scalar fast path
            try:
                lengths, jac, st = _core.cable_ik_jacobian_one(self._model, pose)
            except Exception:  # noqa: BLE001 (the batched path below raises the documented error)
                pass
            else:
                if st == 0:
                    return lengths, jac
        P, single = V.poses(pose, 6)
        return_status = V.flag(return_status, "return_status")
        lengths, jac, status = _core.cable_ik_jacobian(self._model, P, V.threads(threads))
        if single:
            if status[0] == Status.SINGULAR:
                return self.ik_full(P[0])  # raises with the cable named
            return (lengths[0], jac[0], int(status[0])) if return_status else (lengths[0], jac[0])
        lengths, jac = _nan_rows(status, lengths, jac)
        return (lengths, jac, status) if return_status else (lengths, jac)

    def jacobian(self, pose, *, threads=None, return_status=False):
        """Jacobian ``(m, 6)`` or ``(N, m, 6)``: row i = ``[u_iᵀ, ((R b_i) × u_i)ᵀ]``,
        ``l̇ = J [ṗ; ω]`` (ω in the world frame); ``Jᵀ`` is the structure matrix of
        ``Jᵀ f = w``. With ``return_status`` also the per-pose status."""
        if threads is None and return_status is False and type(pose) in _ONE:  # scalar fast path
            try:
                jac, st = _core.cable_jacobian_one(self._model, pose)
            except Exception:  # noqa: BLE001 (the batched path below raises the documented error)
                pass
            else:
                if st == 0:
                    return jac
        P, single = V.poses(pose, 6)
        return_status = V.flag(return_status, "return_status")
        jac, status = _core.cable_jacobian(self._model, P, V.threads(threads))
        if single:
            if status[0] == Status.SINGULAR:
                return self.ik_full(P[0])  # raises with the cable named
            return (jac[0], int(status[0])) if return_status else jac[0]
        return (jac, status) if return_status else jac

    # --- sagging cables (Su §2; parakin.cable.statics) ---------------------------------
    def catenary_statics(self, pose, model=None, method="newton", *, warm_start=False, tol=1e-12,
                         max_iter=100, threads=None):
        """Platform equilibrium with sagging cables (Su Eq. 1), m = 6: ``.H``, ``.V``
        (platform end, + up), ``.V_base``, ``.T_platform``, ``.T_base``, ``.lengths``
        (catenary arc), ``.unstretched``, ``.straight``, ``.delta`` (Eq. 13), ``.sag``,
        ``.status``, ``.cable_status``, ``.converged``, ``.iterations``, ``.residual``.
        ``model`` "catenary" | "elastic" | "straight" (default: elastic if EA is set),
        ``method`` "newton" | "paper". See :func:`parakin.cable.statics.catenary_statics`."""
        return _statics.catenary_statics(self, pose, model=model, method=method, warm_start=warm_start,
                                tol=tol, max_iter=max_iter, threads=threads)

    def approximation_error(self, poses, model=None, method="newton", *, warm_start=True, threads=None):
        """Eq. (13): max ``|S_i − S_li|`` per pose (``.per_pose``) and overall (``.max``) [m].
        See :func:`parakin.cable.statics.approximation_error`."""
        return _statics.approximation_error(self, poses, model=model, method=method, warm_start=warm_start,
                                   threads=threads)

    def cable_curves(self, pose, n=101, model=None, method="newton"):
        """World-frame points ``(m, n, 3)`` along each sagging cable at one pose (base
        anchor first). See :func:`parakin.cable.statics.cable_curves`."""
        return _statics.cable_curves(self, pose, n=n, model=model, method=method)

    # --- forward kinematics, cable wrench, stiffness (parakin.cable.fk) ----------------
    def fk(self, lengths, guess=None, model="straight", *, max_iter=100, tol=1e-12, residual_tol=1e-6,
           threads=None):
        """Forward kinematics: the pose for cable lengths ``(m,)`` or ``(N, m)`` → ``.pose``,
        ``.converged``, ``.residual``, ``.status``, ``.iterations`` (``.H``, ``.V`` for the
        sag models). ``model`` "straight" (straight lengths; least squares for m > 6) |
        "catenary" | "elastic" (unstretched lengths, platform in equilibrium under its
        weight). See :func:`parakin.cable.fk.fk`."""
        return _fk.fk(self, lengths, guess, model, max_iter=max_iter, tol=tol, residual_tol=residual_tol,
                      threads=threads)

    def fk_track(self, lengths, pose0=None, model="straight", *, max_iter=100, tol=1e-12, residual_tol=1e-6,
                 threads=None):
        """Forward kinematics along a trajectory ``(N, m)`` (or ``(K, N, m)``), each step
        warm-started from the previous one. See :func:`parakin.cable.fk.fk_track`."""
        return _fk.fk_track(self, lengths, pose0, model, max_iter=max_iter, tol=tol, residual_tol=residual_tol,
                            threads=threads)

    def fk_equilibria(self, lengths, lo, hi, model=None, *, n_starts=64, max_iter=100, tol=1e-12, threads=None):
        """Every equilibrium with sagging cables that a deterministic multi-start finds in
        the pose box ``[lo, hi]``, each labelled stable/unstable (Hessian of the potential
        energy). See :func:`parakin.cable.fk.fk_equilibria`."""
        return _fk.fk_equilibria(self, lengths, lo, hi, model, n_starts=n_starts, max_iter=max_iter, tol=tol,
                                 threads=threads)

    def cable_wrench(self, pose, unstretched, model=None, *, full=False, threads=None):
        """Net wrench ``[F; M about p]`` (6,) the cables exert on the platform at ``pose``
        with unstretched lengths ``unstretched``. See :func:`parakin.cable.fk.cable_wrench`."""
        return _fk.cable_wrench(self, pose, unstretched, model, full=full, threads=threads)

    def stiffness(self, pose, model=None, *, unstretched=None, full=False, threads=None):
        """Stiffness ``−∂(cable_wrench)/∂[x, y, z, α, β, γ]`` (6, 6) at fixed unstretched
        lengths (default: those holding the platform at ``pose``). See
        :func:`parakin.cable.fk.stiffness`."""
        return _fk.stiffness(self, pose, model, unstretched=unstretched, full=full, threads=threads)

    # --- sag-aware sensitivity and stiffness metrics (parakin.cable.stiffness) ----------
    def sensitivity(self, pose, model=None, *, unstretched=None, full=False, threads=None):
        """Sag-aware ``∂[x, y, z, α, β, γ]/∂L0`` (6, m) of the equilibrium with respect to
        the unstretched cable lengths (implicit differentiation; ``model="straight"``: the
        straight-cable FK Jacobian). See :func:`parakin.cable.stiffness.sensitivity`."""
        return _stiff.sensitivity(self, pose, model, unstretched=unstretched, full=full, threads=threads)

    def sag_metrics(self, pose, model=None, *, unstretched=None, threads=None):
        """``stiffness_min_eig`` (smallest eigenvalue of the symmetric equilibrium stiffness
        in ``[p; φ]``) and ``sag_sigma_min`` per pose. See
        :func:`parakin.cable.stiffness.sag_metrics`."""
        return _stiff.sag_metrics(self, pose, model, unstretched=unstretched, threads=threads)

    # --- forces (parakin.cable.forces) ---------------------------------------------------
    def force_feasibility(self, pose, wrench=None, bounds=None, *, rtol=1e-9, cond_max=1e10, cables="straight",
                          threads=None, **sag):
        """Can the cables hold the platform? ``Jᵀ f = w`` with bounded tensions (Su Eq. 45).
        ``wrench=None``: platform weight at the COM; ``bounds=None``: the robot's
        ``(f_min, f_max)``. See :func:`parakin.cable.forces.force_feasibility`."""
        return _forces.force_feasibility(self, pose, wrench, bounds, rtol=rtol, cond_max=cond_max, cables=cables,
                                         threads=threads, **sag)

    def feasibility_along(self, poses, times=None, wrench=None, bounds=None, *, threads=None):
        """First loss of force feasibility along poses or a trajectory ``t ↦ pose``
        (see :func:`parakin.cable.forces.feasibility_along`)."""
        return _forces.feasibility_along(self, poses, times, wrench, bounds, threads=threads)

    def tension_distribution(self, pose, wrench=None, method="auto", bounds=None, *, fallback="exact",
                             cables="straight", threads=None, **sag):
        """Tension distribution for m ≥ 6 (Pott's closed / improved closed form with an
        exact fallback; see :func:`parakin.cable.forces.tension_distribution`)."""
        return _forces.tension_distribution(self, pose, wrench, method, bounds, fallback=fallback, cables=cables,
                                            threads=threads, **sag)

    def capacity_margin(self, pose, w_lo, w_hi, bounds=None, *, weights=None, cables="straight", threads=None,
                        return_status=False, **sag):
        """Capacity margin of the wrench box ``[w_lo, w_hi]`` (hyperplane shifting; see
        :func:`parakin.cable.forces.capacity_margin`)."""
        return _forces.capacity_margin(self, pose, w_lo, w_hi, bounds, weights=weights, cables=cables, threads=threads,
                                      return_status=return_status, **sag)

    def wrench_feasible_workspace(self, poses, w_lo, w_hi, bounds=None, *, weights=None, cables="straight",
                                  threads=None):
        """Which poses hold every wrench of the box (capacity margin ≥ 0; see
        :func:`parakin.cable.forces.wrench_feasible_workspace`)."""
        return _forces.wrench_feasible_workspace(self, poses, w_lo, w_hi, bounds, weights=weights, cables=cables,
                                                 threads=threads)

    # --- singularity (Su §3; parakin.cable.singularity) ---------------------------------
    def lsm_jacobian(self, pose, frame="rpy"):
        """The Jacobian by the local structurization method (Su et al. Eqs. 15-37) with the
        minus signs lost in the paper's extraction restored (``docs/derivations/singularity.md``
        §2): :class:`parakin.cable.singularity.LSMJacobian` with ``J1`` (lower triangular,
        det = l_1⋯l_6, Eq. 38), ``J2`` (Eqs. 32-35), ``jacobian = J1⁻¹ J2`` (equal to
        :meth:`jacobian`: ``l̇ = J [ṗ; ω]``), ``forward = J2⁻¹ J1`` and ``printed = J1 J2⁻¹``
        (the literal Eq. 30, which is neither). ``frame``: leg-1 frame, ``"rpy"`` (Eq. 17) or
        ``"plane"`` (the text's); J1, J2 depend on it, their ratio and determinants do not.
        Six-cable robots only. Pure numpy (the reference implementation): for fast det J2
        use :meth:`det_j2`."""
        return _sing.cable_lsm_jacobian(self, pose, frame)

    def det_j2(self, pose, *, threads=None, return_status=False):
        """``det J2`` of the LSM (Su et al. Eq. 39) = ``l_1⋯l_6 · det J`` exactly, in m⁹:
        it vanishes exactly where the standard Jacobian is singular, with the same sign.
        Float for one pose, (N,) for a batch (Rust, LU per pose; NaN + status for bad rows).
        Six-cable robots only."""
        return _sing.cable_det_j2(self, pose, threads=threads, return_status=return_status)

    def singularities(self, pose, cables="straight", *, unstretched=None, sigma_tol=1e-9, threads=None):
        """Singularity indicators per pose: straight ``sigma_min`` (and ``det`` for 6
        cables) or, with ``cables="catenary"`` / ``"elastic"``, the sag-aware
        ``stiffness_min_eig`` and ``sag_sigma_min`` with ``.singular`` where the stiffness
        loses positive definiteness or the sag structure matrix loses rank. See
        :func:`parakin.cable.singularity.cable_singularities`."""
        return _sing.cable_singularities(self, pose, cables, unstretched=unstretched, sigma_tol=sigma_tol,
                                         threads=threads)

    def __reduce__(self):
        """Pickle as ``to_dict()`` (rebuilt by the validated constructor), so robots can
        be shipped to Dask workers (``pk.scan(..., client=...)``)."""
        return (_from_dict, (self.to_dict(),))

    # --- accuracy (Su §4; parakin.cable.accuracy) --------------------------------------
    def accuracy_bound(self, pose, dl=0.10, dp=0.01, *, dp_platform=None, dp_base=None, cables="straight",
                       unstretched=None, threads=None):
        """Worst-case pose error over error signs (Su et al. Eqs. 49-53): ``.worst`` (6,) or
        (N, 6) [m, m, m, rad, rad, rad] = ``.from_lengths`` (``|δl| ≤ dl``) + ``.from_anchors``
        (``|δp| ≤ dp`` per anchor coordinate). ``cables="catenary" | "elastic"``: the
        sag-aware bound (``dl`` on the unstretched lengths). See :mod:`parakin.cable.accuracy`."""
        return _acc.cable_accuracy_bound(self, pose, dl, dp, dp_platform=dp_platform, dp_base=dp_base, cables=cables,
                                         unstretched=unstretched, threads=threads)

    def accuracy_along(self, poses, dl=0.10, dp=0.01, *, threads=None, **kw):
        """:meth:`accuracy_bound` over a trajectory / grid with the component-wise maximum
        ``.emax`` (Su's E_max, Eq. 53), ``.argmax`` (and ``.argmax_time``)."""
        return _acc.cable_accuracy_along(self, poses, dl, dp, threads=threads, **kw)

    def monte_carlo_accuracy(self, pose, n=10000, sigma_l=0.10 / 3, sigma_p=0.01 / 3, seed=0, method="linear",
                             requirement_rms=None, **kw):
        """Monte Carlo accuracy at one pose (samples drawn in Rust from ``seed``; method
        "linear" or "fk"): samples, RMS, percentiles, convergence, linear bound, requirement
        check. See :func:`parakin.cable.accuracy.cable_monte_carlo_accuracy`."""
        return _acc.cable_monte_carlo_accuracy(self, pose, n, sigma_l, sigma_p, seed, method, requirement_rms, **kw)

    def sag_effect(self, poses, *, threads=None):
        """Pose error from commanding straight-line lengths to sagging cables (Su Eq. 13
        feeding Eq. 49). See :func:`parakin.cable.accuracy.sag_effect`."""
        return _acc.sag_effect(self, poses, threads=threads)


def _nan_rows(status, *arrays):
    """Batched outputs without their status: a row that is not OK and holds an infinity
    (a length that overflowed) becomes NaN, so that callers never see an infinite length."""
    # only the rows that are not OK are inspected (no pass over the full outputs)
    rows = np.flatnonzero(status != Status.OK)
    out = []
    for a in arrays:
        if rows.size:
            bad = rows[~np.isfinite(a[rows]).all(axis=tuple(range(1, a.ndim)))]
            if bad.size:
                a = a.copy()
                a[bad] = np.nan
        out.append(a)
    return out[0] if len(out) == 1 else tuple(out)


#: Robot dimensions parakin computes with: coordinates and anchor spreads within
#: [1e-100, 1e100] (squared lengths must neither overflow nor underflow in double precision).
SCALE_RANGE = (1e-100, 1e100)


def _check_scale(points: np.ndarray, name: str, spread: bool) -> None:
    """Anchor coordinates of a size double precision can square: |coordinate| ≤ 1e100 and,
    for the base (``spread``), an anchor spread of at least 1e-100."""
    finite = points[np.isfinite(points)]
    if finite.size and np.max(np.abs(finite)) > SCALE_RANGE[1]:
        raise ModelError(f"{name}: coordinates up to {np.max(np.abs(finite)):.3g} exceed {SCALE_RANGE[1]:g} "
                         "(lengths would overflow)", field=name)
    if spread and finite.size == points.size and points.shape[0] > 1:
        ext = float(np.max(np.ptp(points, axis=0)))
        if 0 < ext < SCALE_RANGE[0]:
            raise ModelError(f"{name}: the anchors span only {ext:.3g} (below {SCALE_RANGE[0]:g}: lengths would "
                             "underflow); use another length unit", field=name)


def _from_dict(d: dict) -> CableRobot:
    """Inverse of :meth:`CableRobot.to_dict` (what pickling stores)."""
    d = dict(d)
    d.pop("kind", None)
    return CableRobot(**d)


__all__ = ["CableRobot", "G0"]
