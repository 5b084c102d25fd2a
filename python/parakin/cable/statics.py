"""Sagging-cable statics (Su et al. 2001, §2, Eqs. 1-13): single-cable models and the
platform equilibrium of a six-cable robot. Numerics in Rust (``rust/cable/catenary.rs``,
``rust/cable/statics.rs``); oracle: ``tests/reference/catenary.py``; derivation:
``docs/derivations/catenary.md``.

Conventions (``CONVENTIONS.md``), SI units (m, N, kg):

* each cable lies in the vertical plane through its anchors; ``s`` horizontal span,
  ``h = z_platform − z_base``; ``q = ρ g`` weight per (unstretched) length [N/m];
* ``H > 0`` horizontal tension; ``V`` vertical force the cable exerts on the platform
  (+ up); ``V_base`` vertical force on the base anchor (+ up); ``V + V_base = −q L0``;
* force of cable i on the platform: ``f_i = −H_i e_i + V_i ẑ`` (``e_i`` horizontal unit
  vector from base towards platform anchor); equilibrium (Eq. 1) with the platform weight
  at its centre of mass, moments about p;
* a cable with ``H ≤ 0`` is slack, one with ``V ≤ 0`` at the platform end is drooping
  (its lowest point lies inside the span; it reaches the platform from below): both are
  reported (per cable ``cable_status == Status.SLACK`` and ``cable_state``), never hidden.

Usage::

    import parakin as pk
    cr = pk.CableRobot.fast_2001()
    st = cr.catenary_statics(cr.home)            # inextensible catenary, Newton
    st.H, st.V, st.delta                         # N, N, m (Eq. 13: arc − chord)
    pk.CableRobot.fast_2001().approximation_error(pk.fast_2001_trajectory(range(201))).max
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import parakin._core as _core
import parakin._validate as V
from .._display import result_display
from ..errors import InputError
from .._results import build
from ..status import Status, raise_for_status

#: ``cable_state`` names, indexed by the native state code.
CABLE_STATES = np.array(["ok", "drooping", "slack", "too_short", "taut", "vertical"])

_MODELS = ("catenary", "elastic", "straight")
_METHODS = ("newton", "paper")


@result_display
@dataclass(frozen=True)
class CatenaryStatics:
    """Platform statics with sagging cables at one pose (arrays ``(m,)``) or a batch
    (leading axis N). Units: N, m.

    ``H`` horizontal tensions; ``V`` vertical force on the platform (+ up); ``V_base``
    vertical force on the base anchor (+ up); ``T_platform``, ``T_base`` tension magnitudes
    at the two ends; ``lengths`` catenary (stretched) arc lengths S_i (Eq. 7);
    ``unstretched`` unstretched lengths L0_i (= lengths when inextensible; straight model
    with EA: ``|l_i|/(1 + T_i/EA)``); ``straight`` chord lengths ``S_li = |l_i|`` (Eq. 12);
    ``delta = lengths − straight`` (Eq. 13); ``sag`` maximum vertical sag below the chord
    (NaN for the elastic model, 0 for the straight one); ``status`` per pose (``Status``
    int, or (N,) uint8); ``cable_status`` per cable (Status codes: OK, SLACK for slack or
    drooping, OUT_OF_BOUNDS for a tension outside [f_min, f_max]); ``cable_state`` per
    cable ("ok", "drooping", "slack"); ``converged``; ``iterations``; ``residual``
    max-norm of the equilibrium residual [N, N·m] (elastic: max with the end-point
    residual [m]); ``model``, ``method``.
    """

    H: np.ndarray
    V: np.ndarray
    V_base: np.ndarray
    T_platform: np.ndarray
    T_base: np.ndarray
    lengths: np.ndarray
    unstretched: np.ndarray
    straight: np.ndarray
    delta: np.ndarray
    sag: np.ndarray
    status: np.ndarray | int
    cable_status: np.ndarray
    cable_state: np.ndarray
    converged: np.ndarray | bool
    iterations: np.ndarray | int
    residual: np.ndarray | float
    model: str = "catenary"
    method: str = "newton"

    @property
    def tensions(self) -> np.ndarray:
        """Tension magnitudes at the platform end [N] (= ``T_platform``)."""
        return self.T_platform

    @property
    def slack(self) -> np.ndarray:
        """Boolean per cable: H ≤ 0 (no tension)."""
        return self.cable_state == "slack"

    @property
    def drooping(self) -> np.ndarray:
        """Boolean per cable: V ≤ 0 at the platform end (lowest point inside the span)."""
        return self.cable_state == "drooping"

    @property
    def ok(self):
        """True (or a boolean array) where the per-pose status is OK."""
        return np.asarray(self.status) == Status.OK


@result_display
@dataclass(frozen=True)
class ApproximationError:
    """Eq. (13): ``|S_i − S_li|``, catenary arc length minus straight length [m].

    ``per_cable`` (N, m); ``per_pose`` (N,) max over the cables; ``max`` overall (over
    converged poses; NaN if none); ``argmax`` (pose index, cable index) of ``max``;
    ``status`` (N,) per-pose statics status; ``statics`` the full :class:`CatenaryStatics`.
    """

    per_cable: np.ndarray
    per_pose: np.ndarray
    max: float
    argmax: tuple
    status: np.ndarray
    statics: CatenaryStatics


def _model_name(robot, model):
    if model is None:
        return "catenary" if robot.ea is None else "elastic"
    if model not in _MODELS:
        raise InputError(f"model must be one of {_MODELS}, got {model!r}", name="model")
    return model


def _check_method(method):
    if method not in _METHODS:
        raise InputError(f"method must be one of {_METHODS}, got {method!r}", name="method")
    return method


def catenary_statics(robot, pose, model=None, method="newton", *, warm_start=False, tol=1e-12,
                     max_iter=100, threads=None) -> CatenaryStatics:
    """Equilibrium of the platform of a six-cable robot with sagging cables (Su Eq. 1).

    ``pose`` ``(6,)`` or ``(N, 6)`` ``[x, y, z, α, β, γ]`` (m, rad). ``model``:
    ``"catenary"`` (inextensible, Su Eqs. 4-7; unknowns H_i), ``"elastic"`` (Irvine, with
    the robot's EA; unknowns H_i, V_i, L0_i — the unstretched lengths to pay out),
    ``"straight"`` (massless straight cables, ``Jᵀ f = w``); default: elastic if the robot
    has an EA, else catenary. ``method``: ``"newton"`` (analytic Jacobian, started from the
    straight massless solution) or ``"paper"`` (the fixed-point iteration ``A H = B`` of
    Eq. 1; it stops contracting next to drooping cables and then reports
    non-convergence). ``warm_start``: batched only; within fixed chunks of 256 rows each
    row starts from the previous row's solution (results then do not depend on the thread
    count, bitwise, but may differ from cold starts by rounding).

    One pose → arrays ``(6,)``; raises :class:`ConvergenceError` (``iterations``,
    ``residual``, ``result``) if no equilibrium was found and :class:`SingularityError` for
    degenerate geometry (a vertical cable). A batch never raises for a bad row: see
    ``status`` (NOT_CONVERGED, SLACK, SINGULAR, INVALID_INPUT, OUT_OF_BOUNDS).
    """
    kind = _model_name(robot, model)
    _check_method(method)
    if kind == "elastic" and robot.ea is None:
        raise InputError("model='elastic' needs a robot with cable stiffness EA (ea=...)", name="model")
    P, single = V.poses(pose, 6)
    tol = V.real(tol, "tol", 0.0, 1.0, open_lo=True, open_hi=True)
    max_iter = V.integer(max_iter, "max_iter", 1, 100_000)
    d = _core.catenary_statics(robot._model, P, kind, method, tol, max_iter, V.flag(warm_start, "warm_start"),
                               V.threads(threads))
    data = dict(d, cable_state=CABLE_STATES[d["cable_state"]])
    res = build(CatenaryStatics, data, single, model=kind, method=method)
    if single:
        if res.status == Status.SINGULAR:
            raise_for_status(res.status, "cable geometry", "degenerate cable geometry at this pose (a vertical or "
                             "zero-length cable, or a singular structure matrix)")
        if not res.converged:
            bad = [i for i, s in enumerate(res.cable_state) if s != "ok"]
            why = (f"; cables {bad} are {[str(res.cable_state[i]) for i in bad]} in the last iterate"
                   if bad else "")
            raise_for_status(
                Status.NOT_CONVERGED, "catenary statics",
                f"catenary statics ({kind}, {method}) did not converge after {res.iterations} "
                f"iterations (residual {res.residual:.3e}){why}",
                iterations=res.iterations, residual=res.residual, result=res)
    return res


def approximation_error(robot, poses, model=None, method="newton", *, warm_start=True,
                        threads=None) -> ApproximationError:
    """Eq. (13): ``max |S_i − S_li|`` (catenary arc length − straight length) per pose and
    overall, over ``poses`` ``(N, 6)`` (or one pose). Non-converged poses get NaN and are
    left out of the maximum (see ``.status``). Warm-started along the rows by default
    (a trajectory)."""
    P, _ = V.poses(poses, 6)
    st = catenary_statics(robot, P, model=model, method=method, warm_start=warm_start,
                          threads=threads)
    err = np.abs(st.delta)
    err = np.where(st.converged[:, None], err, np.nan)
    per_pose = np.max(err, axis=1) if err.size else np.zeros(0)
    if np.all(np.isnan(err)):
        mx, arg = float("nan"), (-1, -1)
    else:
        k = int(np.nanargmax(err))
        arg = tuple(int(v) for v in np.unravel_index(k, err.shape))
        mx = float(err[arg])
    return ApproximationError(per_cable=err, per_pose=per_pose, max=mx, argmax=arg,
                              status=st.status, statics=st)


def cable_curves(robot, pose, n=101, model=None, method="newton") -> np.ndarray:
    """World-frame points along each cable at one pose, ``(m, n, 3)`` [m], base anchor
    first, platform anchor last, from the solved statics (``model`` as in
    :func:`catenary_statics`). For plots."""
    kind = _model_name(robot, model)
    _check_method(method)
    P, single = V.poses(pose, 6)
    if not single:
        raise InputError("cable_curves takes one pose (6,)", name="pose")
    n = V.integer(n, "n", 2, 1_000_000)
    pts, _ = _core.cable_curves(robot._model, np.ascontiguousarray(P[0]), n, kind, method)
    return pts


# --- single-cable models (thin, element-wise over broadcast arrays) ----------------------

def _bcast(*args, names):
    try:
        arrs = np.broadcast_arrays(*[V.as_float_array(a, nm) for a, nm in zip(args, names)])
    except ValueError as exc:
        raise InputError(f"{', '.join(names)}: shapes do not broadcast ({exc})") from None
    shape = arrs[0].shape
    return shape, [np.ascontiguousarray(a.ravel()) for a in arrs]


def _cat_result(d, shape):
    out = {k: v.reshape(shape) for k, v in d.items() if k != "state"}
    out["state"] = CABLE_STATES[d["state"]].reshape(shape)
    if shape == ():
        out = {k: (v[()] if k == "state" else float(v)) for k, v in out.items()}
    return out


def catenary_cable(s, h, H, q) -> dict:
    """Inextensible catenary through (0, 0) and (s, h) with horizontal tension H (Su Eqs.
    5-7, closed form, element-wise; units m, N, N/m). Returns a dict with ``length`` (Eq.
    7), ``V``, ``V_base``, ``T_platform``, ``T_base``, ``slope_base``, ``slope_platform``,
    ``sag``, ``x_sag``, ``x_low``, ``z_low``, ``x_centroid``, ``platform_share``, ``k``,
    ``c1``, ``c2`` (Eq. 5-6), ``u = q s/(2H)``, ``m``, ``chord``, ``dV_dH``, ``state``."""
    shape, (s, h, H, q) = _bcast(s, h, H, q, names=("s", "h", "H", "q"))
    return _cat_result(_core.catenary_from_h(s, h, H, q), shape)


def catenary_from_length(s, h, L, q) -> dict:
    """Inverse problem: catenary of length L over the span (s, h) (element-wise): same
    fields as :func:`catenary_cable` plus ``H``; ``state`` "too_short" (L < chord, NaN),
    "taut" (L = chord, H = inf), "vertical" (s = 0, H = 0), "slack" (q = 0, L > chord)."""
    shape, (s, h, L, q) = _bcast(s, h, L, q, names=("s", "h", "L", "q"))
    return _cat_result(_core.catenary_from_length(s, h, L, q), shape)


def elastic_catenary(H, V_, L0, q, EA=None):
    """Elastic catenary (Irvine) end point relative to the base anchor, element-wise:
    returns ``(s, h, jacobian, stretched)`` with ``jacobian[..., 2, 3]`` the analytic
    partials of (s, h) w.r.t. (H, V, L0) and ``stretched`` the stretched arc length.
    ``V_`` is the vertical force on the platform (+ up); EA None = inextensible."""
    EA = np.inf if EA is None else EA
    shape, (H, V_, L0, q, EA) = _bcast(H, V_, L0, q, EA, names=("H", "V", "L0", "q", "EA"))
    s, h, j, st = _core.elastic_catenary(H, V_, L0, q, EA)
    return s.reshape(shape), h.reshape(shape), j.reshape(shape + (2, 3)), st.reshape(shape)


@result_display
@dataclass(frozen=True)
class ElasticCatenarySolution:
    """One elastic (Irvine) catenary from its end point (arrays broadcast like the inputs;
    scalars for scalar inputs): ``H`` horizontal tension [N] (> 0), ``V`` vertical force
    that the cable exerts on its far (platform) end [N] (+ up, CONVENTIONS), ``converged``,
    ``iterations``, ``status`` (:class:`parakin.Status`: OK; SLACK for a solution whose
    lowest point lies inside the span (V ≤ 0: drooping); UNREACHABLE for an inextensible
    cable shorter than (or exactly as long as) the chord; NOT_CONVERGED; INVALID_INPUT)
    and ``residual`` (end-point mismatch [m])."""

    H: np.ndarray | float
    V: np.ndarray | float
    converged: np.ndarray | bool
    iterations: np.ndarray | int
    status: np.ndarray | int
    residual: np.ndarray | float


def elastic_catenary_solve(s, h, L0, q, EA=None, *, tol=1e-12, max_iter=200, threads=None) -> ElasticCatenarySolution:
    """The single-cable elastic catenary inverse (Irvine): horizontal span ``s`` > 0 [m],
    height ``h`` of the far end above the near end [m], unstretched length ``L0`` [m],
    weight per length ``q`` [N/m] and axial stiffness ``EA`` [N] (``None`` or inf =
    inextensible) → ``.H``, ``.V``, ``.converged`` (element-wise over broadcast arrays,
    Rust). A globally convergent method from the slack to the taut limit: one monotone
    scalar equation in the tension, bracketed and solved by safeguarded Newton from the
    parabolic/inextensible start (``docs/derivations/catenary.md``). Non-convergence and
    impossible inputs are statuses, never exceptions."""
    EA = np.inf if EA is None else EA
    shape, (s_, h_, L_, q_, E_) = _bcast(s, h, L0, q, EA, names=("s", "h", "L0", "q", "EA"))
    tol = V.real(tol, "tol", 0.0, 1.0, open_lo=True, open_hi=True)
    max_iter = V.integer(max_iter, "max_iter", 1, 100_000)
    H, Vv, conv, it, st, res = _core.elastic_catenary_solve(s_, h_, L_, q_, E_, tol, max_iter, V.threads(threads))
    out = dict(H=H, V=Vv, converged=conv, iterations=it, status=st, residual=res)
    if shape == ():
        return build(ElasticCatenarySolution, out, True)
    return ElasticCatenarySolution(**{k: np.asarray(v).reshape(shape) for k, v in out.items()})


__all__ = ["CatenaryStatics", "ApproximationError", "ElasticCatenarySolution", "catenary_statics",
           "approximation_error", "cable_curves", "catenary_cable", "catenary_from_length", "elastic_catenary",
           "elastic_catenary_solve", "CABLE_STATES"]
