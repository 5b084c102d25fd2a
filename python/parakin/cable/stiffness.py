"""Sag-aware sensitivity and stiffness of the platform equilibrium. Numerics in Rust
(``rust/cable/stiffness.rs``); derivation: ``docs/derivations/cable_fk.md`` §5.

At an equilibrium ``r(x, L0) = W(x, L0) + w_g(x) = 0`` (``W`` the net cable wrench of
:func:`parakin.cable.fk.cable_wrench`, ``w_g`` the platform weight, ``x = [p; φ]`` with the
world-frame small rotation ``R ← exp([δφ]×) R``), implicit differentiation gives

    A dx = B dL0,   A = −∂r/∂x (6 × 6),   B = ∂W/∂L0 (6 × m),

so ``∂x/∂L0 = A⁻¹ B``: how the platform moves when the unstretched (paid-out) cable
lengths change. Each cable's end force depends on its own ``L0`` only (the catenary /
elastic-catenary end-point equations, differentiated analytically). ``A`` is the
stiffness of :func:`parakin.cable.fk.stiffness` in ``[p; φ]`` coordinates plus the load
term (zero when the centre of mass is at p).

Models: ``"catenary"`` (inextensible sagging cables), ``"elastic"`` (Irvine, the robot's
EA), ``"straight"`` — rigid straight cables: the straight-cable FK Jacobian ``J⁻¹``
(pseudo-inverse for m > 6), the light-cable (mass → 0) and stiff (EA → ∞) limit of the
other two.

Scan metrics (``pk.scan``): ``stiffness_min_eig`` — the smallest eigenvalue of the
symmetric part of ``A``, the Hessian of the potential energy in the exponential
coordinates ``[p; φ]`` (positive ⇔ a stable equilibrium; mixed units N/m, N, N·m/rad);
``sag_sigma_min`` — the smallest singular value of the sag-aware structure matrix ``B̂``
(column i ``[d_i; (R b_i) × d_i]``, ``d_i`` the unit direction of ``∂f_i/∂L0_i``; it is
``Jᵀ`` for straight cables, so this is the straight ``sigma_min`` in the light-cable
limit). Where ``sym(A)`` loses positive definiteness or ``B̂`` loses rank the pose is
singular for the sagging cables, though a straight-cable analysis may not see it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import parakin._core as _core
import parakin._validate as V
from .._display import result_display
from .._results import build
from ..errors import InputError
from ..status import Status, raise_for_status

_MODELS = ("straight", "catenary", "elastic")


@result_display
@dataclass(frozen=True)
class Sensitivity:
    """Sensitivity of the equilibrium at one pose (leading axis N for a batch).

    ``sensitivity`` (6, m) ``∂[x, y, z, α, β, γ]/∂L0``; ``twist`` (6, m) ``∂[p; φ]/∂L0``
    (φ the world-frame small rotation); ``anchors`` (6, 6m) ``∂[p; φ]`` with respect to
    the platform anchors (platform frame, m × 3) then the base anchors (world, m × 3);
    ``dwrench`` (6, m) ``∂W/∂L0`` [N/m, N] (straight cables: ``Jᵀ``); ``stiffness_twist``
    (6, 6) ``A = −∂(W + w_g)/∂[p; φ]``; ``eigenvalues`` (6,) of ``sym(A)``, ascending;
    ``sag_sigma_min``; ``unstretched`` (m,) the lengths used (these three are None for
    rigid straight cables); ``residual`` the max-norm of ``W + w_g`` [N, N·m] (≈ 0 at an equilibrium: with
    lengths given explicitly, check it); ``status`` (OK, SLACK: a cable is slack or
    drooping, SINGULAR: ``A`` or J singular, the sensitivity is NaN, UNREACHABLE: an
    inextensible cable shorter than its chord, NOT_CONVERGED: the statics failed);
    ``model``."""

    sensitivity: np.ndarray
    twist: np.ndarray
    anchors: np.ndarray
    dwrench: np.ndarray
    stiffness_twist: np.ndarray | None
    eigenvalues: np.ndarray | None
    sag_sigma_min: np.ndarray | float
    unstretched: np.ndarray | None
    residual: np.ndarray | float
    status: np.ndarray | int
    model: str = "catenary"

    @property
    def stable(self):
        """True (or a boolean array) where ``sym(A)`` is positive definite (None for rigid
        straight cables)."""
        return None if self.eigenvalues is None else np.asarray(self.eigenvalues)[..., 0] > 0


@result_display
@dataclass(frozen=True)
class SagMetrics:
    """``stiffness_min_eig`` and ``sag_sigma_min`` per pose (see the module docs),
    ``status``, ``model``."""

    stiffness_min_eig: np.ndarray | float
    sag_sigma_min: np.ndarray | float
    status: np.ndarray | int
    model: str = "catenary"


def _model(robot, model, allow_straight=True):
    if model is None:
        return "catenary" if robot.ea is None else "elastic"
    if model not in _MODELS or (model == "straight" and not allow_straight):
        raise InputError(f"model must be one of {_MODELS}, got {model!r}", name="model")
    if model == "elastic" and robot.ea is None:
        raise InputError("model='elastic' needs a robot with cable stiffness EA (ea=...)", name="model")
    return model


def _lengths(robot, P, unstretched, model):
    if unstretched is None:
        if model != "straight" and robot.n_cables != 6:
            raise InputError(f"give unstretched=... for a robot with {robot.n_cables} cables: the unstretched lengths "
                             "that hold the platform at a pose are unique only for 6 cables", name="unstretched")
        return None
    L, single = V.poses(unstretched, robot.n_cables, "unstretched")
    if single and not np.all(L > 0):
        raise InputError("unstretched: lengths must be > 0", name="unstretched")
    if not single and L.shape[0] != P.shape[0]:
        raise InputError(f"unstretched: expected ({robot.n_cables},) or ({P.shape[0]}, {robot.n_cables}), got {L.shape}",
                         name="unstretched")
    return L


def _raise_single(st, what, res=None):
    if st == Status.INVALID_INPUT:
        raise InputError(f"{what}: invalid input (non-finite pose or non-positive lengths)", name="pose")
    raise_for_status(st, what, {
        Status.UNREACHABLE: f"{what}: a cable is shorter than (or as long as) the chord to its anchor",
        Status.SINGULAR: f"{what}: the equilibrium Jacobian (stiffness) or the cable geometry is singular here",
        Status.NOT_CONVERGED: f"{what}: the platform statics at this pose did not converge",
    }, result=res)


def _kind(model, rigid_straight):
    return ("rigid" if rigid_straight else "straight") if model == "straight" else model


def sensitivity(robot, pose, model=None, *, unstretched=None, full=False, threads=None):
    """Sag-aware sensitivity ``∂[x, y, z, α, β, γ]/∂L0`` (6, m) — or (N, 6, m) — of the
    platform equilibrium with respect to the unstretched cable lengths, by implicit
    differentiation (see the module docs). ``model`` ``"catenary"`` | ``"elastic"`` |
    ``"straight"`` (rigid straight cables: the straight FK Jacobian, J⁻¹ for m = 6; default
    elastic if the robot has EA, else catenary). ``unstretched=None``: the lengths that
    hold the platform at ``pose`` under its weight (``robot.catenary_statics(pose,
    model).unstretched``, six-cable robots; give them explicitly for m > 6 — the pose must
    then be an equilibrium of them, see ``.residual``). ``full=True`` returns
    :class:`Sensitivity`. One pose: raises on a non-OK, non-SLACK status."""
    model = _model(robot, model)
    P, single = V.poses(pose, 6)
    L = _lengths(robot, P, unstretched, model)
    d = _core.cable_sensitivity(robot._model, P, L, _kind(model, True), V.threads(threads))
    if model == "straight":  # rigid cables: no stiffness, lengths are the chords
        d = {k: v for k, v in d.items() if k not in ("stiffness_twist", "eigenvalues", "unstretched")}
        res = build(Sensitivity, d, single, model=model, stiffness_twist=None, eigenvalues=None, unstretched=None)
    else:
        res = build(Sensitivity, d, single, model=model)
    if single:
        _raise_single(int(res.status), f"sensitivity ({model})", res)
    return res if full else res.sensitivity


def sag_metrics(robot, pose, model=None, *, unstretched=None, threads=None) -> SagMetrics:
    """``stiffness_min_eig`` and ``sag_sigma_min`` (module docs) per pose, batched in Rust.
    ``model="straight"``: straight linear-elastic bars ``t = EA (|l|/L0 − 1)`` (needs EA;
    ``sag_sigma_min`` is then σ_min of J). Never raises for a bad pose: see ``status``."""
    model = _model(robot, model)
    if model == "straight" and robot.ea is None:
        raise InputError("model='straight' stiffness treats the cables as linear-elastic bars and needs EA (ea=...)",
                         name="model")
    P, single = V.poses(pose, 6)
    L = _lengths(robot, P, unstretched, model)
    d = _core.cable_sag_metrics(robot._model, P, L, _kind(model, False), V.threads(threads))
    return build(SagMetrics, d, single, model=model)


def rigid_sigma_min(robot, pose, *, threads=None):
    """σ_min of the straight-cable Jacobian and a status per pose (``sag_sigma_min`` of
    rigid straight cables)."""
    P, single = V.poses(pose, 6)
    d = _core.cable_sag_metrics(robot._model, P, None, "rigid", V.threads(threads))
    return (float(d["sag_sigma_min"][0]), int(d["status"][0])) if single else (d["sag_sigma_min"], d["status"])


__all__ = ["Sensitivity", "SagMetrics", "sensitivity", "sag_metrics", "rigid_sigma_min"]
