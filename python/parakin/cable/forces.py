"""Cable forces: force feasibility, tension distribution, capacity margin.

Statics convention (``CONVENTIONS.md``, Su et al. 2001 Eq. 45): ``J`` is the m × 6 cable
Jacobian (row i = ``[u_iᵀ, ((R b_i) × u_i)ᵀ]``, ``u_i`` from base to platform anchor);
tensions ``f ≥ 0`` pull the platform along ``−u_i``; the **applied external wrench**
``w = [F; M]`` (force in N, moment about p in N·m; the platform weight is
``F = (0, 0, −m g)`` at the centre of mass) balances as ``Jᵀ f = w``.

The numeric kernels run in Rust (``parakin._core``), batched over poses with the GIL
released; algorithms and tolerances in ``docs/derivations/forces.md``. Least squares
(:func:`parakin.nnls`, :func:`parakin.bvls`) live in :mod:`parakin.solvers`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import parakin._core as _core
import parakin._validate as V
from .._display import result_display
from .._results import build
from ..errors import InputError, NonFiniteError, ShapeError
from ..geometry import rotation_zyx
from ..status import Status, raise_for_status
from . import tension as _tension

#: relative residual tolerance of the feasibility verdict (``residual ≤ rtol (‖w‖ + ‖|Jᵀ||f|‖)``)
RTOL_RESIDUAL = 1e-9
#: condition number of J above which an m = 6 direct solve is called near-singular
COND_MAX = 1e10

_ZERO_LENGTH = "a cable has zero length at this pose"
_VERDICTS = np.array(["feasible", "infeasible", "marginal", "singular"])
_METHODS = np.array(["direct", "nnls", "bvls"])


def _names(codes, names, none):
    """Code array (uint8; codes past ``names`` = none) → array of names."""
    table = np.full(256, none, dtype=object)
    table[:len(names)] = names
    return table[codes].astype(str)

__all__ = [
    "ForceFeasibility",
    "SagForceFeasibility",
    "SagTensionDistribution",
    "FeasibilityAlong",
    "TensionDistribution",
    "WrenchFeasibleWorkspace",
    "gravity_wrench",
    "force_feasibility",
    "feasibility_along",
    "tension_distribution",
    "capacity_margin",
    "wrench_feasible_workspace",
    "SagWorkspaceComparison",
    "wrench_feasible_workspace_compare",
    "wrench_feasible_boundary",
]


# ---------------------------------------------------------------------------------------
# force feasibility (Su et al. 2001, Sec. 3.2, Eqs. 41-45)
# ---------------------------------------------------------------------------------------


@result_display
@dataclass(frozen=True)
class ForceFeasibility:
    """Result of :meth:`CableRobot.force_feasibility` (batched: leading axis N).

    ``tensions`` (m,) [N]: for m = 6 with a well-conditioned J the unique solution
    ``J⁻ᵀ w`` is in ``unconstrained`` and ``tensions`` holds the constrained least-squares
    tensions (NNLS for ``f_max = ∞``, else BVLS), what Su et al.'s ``nnls`` returns;
    ``residual`` ``‖Jᵀ f − w‖₂`` [N, N·m mixed] of ``tensions``; ``residual_tol`` the
    scale-aware threshold ``rtol (‖w‖ + ‖|Jᵀ| |f|‖)``; ``feasible`` bool; ``exact`` bool
    (the verdict is certain at double precision); ``verdict`` "feasible" / "infeasible" /
    "marginal" (a cable at its limit within rounding: the force-singularity boundary) /
    "singular" (ill-conditioned J, verdict from the residual only); ``status``
    (:class:`parakin.Status`: OK for feasible/marginal, INFEASIBLE, SINGULAR, INVALID_INPUT);
    ``method`` "direct" / "nnls" / "bvls"; ``cond`` 2-norm condition number of J;
    ``margin`` [N] (m = 6) ``min_i min(f_i − f_min,i, f_max,i − f_i)`` of ``J⁻ᵀ w``
    (negative = infeasible; NaN for m > 6); ``unconstrained`` ``J⁻ᵀ w`` or ``pinv(Jᵀ) w``.
    """

    tensions: np.ndarray
    residual: np.ndarray | float
    residual_tol: np.ndarray | float
    feasible: np.ndarray | bool
    exact: np.ndarray | bool
    verdict: np.ndarray | str
    status: np.ndarray | int
    method: np.ndarray | str
    cond: np.ndarray | float
    margin: np.ndarray | float
    unconstrained: np.ndarray


@result_display
@dataclass(frozen=True)
class SagForceFeasibility(ForceFeasibility):
    """:class:`ForceFeasibility` with sagging cables (``cables="catenary"`` / ``"elastic"``):
    the fields refer to the converged load-dependent structure matrix ``W`` (row i =
    ``[d_iᵀ, ((R b_i) × d_i)ᵀ]``, ``d_i`` the unit tangent at the platform anchor) and to
    the platform-end tensions against the effective bounds (limits at both ends, taut
    branch); plus ``horizontal`` (m,) H_i [N], ``tensions_base`` (m,) base-end tensions [N],
    ``iterations`` of the fixed point, ``consistency`` ``max |t − T_p(H)|`` [N] and
    ``cables``. ``status`` NOT_CONVERGED: the fixed point did not converge (``feasible``
    False; a pass that stalls ends early, §3 there). INFEASIBLE with NaN tensions
    (inextensible catenary, finite ``f_max``): not converged after 20 iterations, or at the
    end of the accelerated pass, and certified infeasible (``exact`` True): no admissible
    tensions balance the wrench whatever the sag shapes (``sag_statics.md`` §6)."""

    horizontal: np.ndarray = None
    tensions_base: np.ndarray = None
    iterations: np.ndarray | int = 0
    consistency: np.ndarray | float = float("nan")
    cables: str = "catenary"


#: relative tolerance (change of the horizontal tensions) of the sag-aware fixed point
SAG_TOL = 1e-10
#: iteration cap of the sag-aware fixed point
SAG_MAX_ITER = 200
_CABLES = ("straight", "catenary", "elastic")


def _cables(robot, cables):
    if not isinstance(cables, str) or cables not in _CABLES:
        raise InputError(f"cables must be one of {_CABLES}, got {cables!r}", name="cables")
    if cables == "elastic" and robot.ea is None:
        raise InputError("cables='elastic' needs a robot with cable stiffness EA (ea=...)", name="cables")
    return cables


def _sag_options(tol, max_iter):
    return (V.real(tol, "tol", 0.0, 1.0, open_lo=True, open_hi=True),
            V.integer(max_iter, "max_iter", 1, 100_000))


def _raise_sag_single(single, status, iterations, what):
    if not single:
        return
    status, iterations = status[0], iterations[0]
    if status == Status.SINGULAR:
        raise_for_status(Status.SINGULAR, "cable direction", "a cable is vertical or has zero length at this pose: "
                         "no catenary plane")
    if status == Status.NOT_CONVERGED:
        raise_for_status(Status.NOT_CONVERGED, what, f"{what}: the sag-aware fixed point on the cable tensions did "
                         f"not converge after {int(iterations)} iterations", iterations=int(iterations))


def _bounds(robot, bounds):
    m = robot.n_cables
    if bounds is None:
        lo, hi = robot.f_min, robot.f_max
    else:
        try:
            lo, hi = bounds
        except (TypeError, ValueError):
            raise InputError("bounds must be a pair (f_min, f_max) of scalars or (m,) arrays") from None
        lo = V.fixed(lo, (m,), "f_min", finite=False)
        hi = V.fixed(hi, (m,), "f_max", finite=False)
    lo = np.ascontiguousarray(lo, dtype=float)
    hi = np.ascontiguousarray(hi, dtype=float)
    if not np.all(np.isfinite(lo)) or np.any(np.isnan(hi)) or np.any(lo > hi):
        raise InputError(f"bounds: need finite f_min <= f_max (got {lo.tolist()}, {hi.tolist()})")
    return lo, hi


def _wrench(wrench, N, single):
    if wrench is None:
        return None
    w = V.as_float_array(wrench, "wrench")
    if w.shape == (6,):
        w = np.broadcast_to(w, (N, 6))
    elif w.shape != (N, 6):
        raise ShapeError(f"wrench: expected shape (6,) or ({N}, 6), got {w.shape}", name="wrench",
                         expected=f"(6,) or ({N}, 6)", got=w.shape)
    if single and not np.all(np.isfinite(w)):
        raise NonFiniteError("wrench: contains NaN or infinity", name="wrench", index=0)
    return np.ascontiguousarray(w, dtype=float)


def gravity_wrench(robot, pose) -> np.ndarray:
    """Applied wrench of the platform weight about p: ``F = (0, 0, −m g)``, ``M = (R c) × F``
    with c the centre of mass (platform frame). ``(6,)`` or ``(N, 6)`` [N, N·m]."""
    P, single = V.poses(pose, 6)
    R = rotation_zyx(P[:, 3], P[:, 4], P[:, 5])
    c = np.einsum("nij,j->ni", R, robot.com)
    F = np.zeros((P.shape[0], 3))
    F[:, 2] = -robot.mass * robot.g
    w = np.concatenate([F, np.cross(c, F)], axis=1)
    return w[0] if single else w


def force_feasibility(robot, pose, wrench=None, bounds=None, *, rtol=RTOL_RESIDUAL,
                      cond_max=COND_MAX, cables="straight", tol=SAG_TOL, max_iter=SAG_MAX_ITER,
                      threads=None) -> ForceFeasibility:
    """Can the cables hold the platform? Solve ``Jᵀ f = w`` with ``f_min ≤ f ≤ f_max``.

    ``pose`` (6,) or (N, 6); ``wrench`` the applied external wrench ``[F; M]`` (about p,
    N and N·m), (6,) or (N, 6); ``None`` = the platform weight at its centre of mass.
    ``bounds`` ``(f_min, f_max)`` (scalars or (m,)); ``None`` = the robot's own bounds.

    Verdict (``docs/derivations/forces.md`` §4.4): for m = 6 with ``cond(J) ≤ cond_max`` the
    unique ``J⁻ᵀ w`` decides (``margin`` against its forward-error bound
    ``max(rtol, 60 ε cond) ‖f‖∞``; inside the band: "marginal", not exact). Otherwise the
    constrained least squares always returns *something* (Su et al.: "nnls will still
    return a nonnegative vector"), so the residual decides: feasible iff
    ``residual ≤ rtol (‖w‖ + ‖|Jᵀ| |f|‖)`` (scale-aware: the same verdict in N or kN).

    ``cables``: ``"straight"`` (massless straight cables, the default), ``"catenary"`` or
    ``"elastic"`` (sagging cables with the robot's cable mass, and EA for "elastic": the
    load-dependent structure matrix of ``docs/derivations/sag_statics.md``, solved by a
    fixed point on the horizontal tensions with relative tolerance ``tol`` within
    ``max_iter`` iterations) → a :class:`SagForceFeasibility`.

    Single pose: a zero-length cable raises :class:`~parakin.errors.SingularityError`;
    batched: per-pose ``status``.
    """
    kind = _cables(robot, cables)
    P, single = V.poses(pose, 6)
    lo, hi = _bounds(robot, bounds)
    w = _wrench(wrench, P.shape[0], single)
    rtol = V.real(rtol, "rtol", 0.0, open_lo=True)
    cond_max = V.real(cond_max, "cond_max", 1.0, finite=False)
    if kind != "straight":
        tol, max_iter = _sag_options(tol, max_iter)
        d = _core.cable_feasibility_sag(robot._model, P, w, lo, hi, kind, rtol, cond_max, tol, max_iter,
                                        V.threads(threads))
        _raise_sag_single(single, d["status"], d["iterations"], "force_feasibility")
        d["verdict"] = _names(d["verdict"], _VERDICTS, "invalid")
        d["method"] = _names(d["method"], _METHODS, "none")
        return build(SagForceFeasibility, d, single, cables=kind)
    d = _core.cable_feasibility(robot._model, P, w, lo, hi, rtol, cond_max, V.threads(threads))
    if single and d["status"][0] == Status.SINGULAR and np.isnan(d["residual"][0]):
        raise_for_status(Status.SINGULAR, "cable direction", _ZERO_LENGTH + ": its direction is undefined")
    d["verdict"] = _names(d["verdict"], _VERDICTS, "invalid")
    d["method"] = _names(d["method"], _METHODS, "none")
    return build(ForceFeasibility, d, single)


@result_display
@dataclass(frozen=True)
class FeasibilityAlong:
    """Result of :meth:`CableRobot.feasibility_along`.

    ``times`` (N,) (or the pose indices), ``tensions`` (N, m) [N] (the unique ``J⁻ᵀ w`` for
    m = 6, else the constrained LS tensions), ``feasible`` (N,), ``exact`` (N,),
    ``min_tension`` (N,) [N], ``first_infeasible`` index of the first infeasible sample
    (None if all are feasible), ``loss_time`` the time at which feasibility is first lost
    (refined by root finding on the m = 6 margin when a trajectory callable was given,
    else the first infeasible sample time; None if never lost), ``cable`` the cable
    (0-based) that goes slack / hits its limit first (None if never lost), ``full`` the
    :class:`ForceFeasibility` of all samples.
    """

    times: np.ndarray
    tensions: np.ndarray
    feasible: np.ndarray
    exact: np.ndarray
    min_tension: np.ndarray
    first_infeasible: int | None
    loss_time: float | None
    cable: int | None
    full: ForceFeasibility


def feasibility_along(robot, poses, times=None, wrench=None, bounds=None, *, threads=None) -> FeasibilityAlong:
    """Scan a trajectory for the first loss of force feasibility.

    ``poses``: an ``(N, 6)`` array, or a callable ``t ↦ pose`` (e.g.
    :func:`parakin.fast_2001_trajectory`) evaluated at ``times`` (default ``0..200 s`` in
    201 steps). With a callable and m = 6 the loss time is refined to 1e-9 s by Brent's
    method on the margin of the unique tensions between the last feasible and first
    infeasible sample.
    """
    traj = poses if callable(poses) else None
    if traj is not None:
        t = np.linspace(0.0, 200.0, 201) if times is None else V.as_float_array(times, "times").ravel()
        P = np.atleast_2d(np.asarray(traj(t), dtype=float))
    else:
        P, _ = V.poses(poses, 6)
        P = np.atleast_2d(P)
        t = np.arange(P.shape[0], dtype=float) if times is None else V.as_float_array(times, "times").ravel()
        if t.shape[0] != P.shape[0]:
            raise ShapeError(f"times: expected {P.shape[0]} values, got {t.shape[0]}", name="times")
    res = force_feasibility(robot, P, wrench=wrench, bounds=bounds, threads=threads)
    m6 = robot.n_cables == 6
    ten = np.where(np.isfinite(res.unconstrained), res.unconstrained, res.tensions) if m6 else res.tensions
    feas = np.asarray(res.feasible) & (np.asarray(res.status) != Status.INVALID_INPUT)
    bad = np.flatnonzero(~feas)
    first = int(bad[0]) if bad.size else None
    loss, cable = None, None
    if first is not None:
        loss = float(t[first])
        lo, hi = _bounds(robot, bounds)
        slack = np.minimum(ten[first] - lo, hi - ten[first])
        cable = int(np.nanargmin(slack)) if np.any(np.isfinite(slack)) else None
        if traj is not None and m6 and first > 0 and np.isfinite(res.margin[first]):
            from scipy.optimize import brentq

            def g(tt):
                r = force_feasibility(robot, np.asarray(traj(np.array([tt])), dtype=float).reshape(1, 6),
                                      wrench=None if wrench is None else np.asarray(wrench)[..., :6].reshape(-1, 6)[:1],
                                      bounds=bounds, threads=1)
                return float(r.margin[0])

            a, b = float(t[first - 1]), float(t[first])
            if g(a) > 0 > g(b):
                loss = float(brentq(g, a, b, xtol=1e-9))
    return FeasibilityAlong(t, ten, feas, np.asarray(res.exact), np.nanmin(ten, axis=1), first, loss, cable, res)


# ---------------------------------------------------------------------------------------
# tension distribution for m > 6
# ---------------------------------------------------------------------------------------


@result_display
@dataclass(frozen=True)
class TensionDistribution:
    """Result of :meth:`CableRobot.tension_distribution` (batched: leading axis N).

    ``tensions`` (m,) [N] (NaN when none was found); ``success``; ``status`` "optimal" /
    "feasible" (not proven optimal) / "infeasible" (certified) / "not-found" (the heuristic
    failed: no proof of infeasibility); ``label`` "exact" or "heuristic"; ``method`` the
    method that produced the result; ``dropped`` cables fixed at a bound by the improved
    closed form; ``residual`` ``‖Jᵀ f − w‖``.
    """

    tensions: np.ndarray
    success: np.ndarray | bool
    status: np.ndarray | str
    label: np.ndarray | str
    method: np.ndarray | str
    dropped: np.ndarray | int
    residual: np.ndarray | float


_TD_METHODS = {"auto": "auto", "closed-form": "closed-form", "improved": "improved", "exact": "qp",
               "qp": "qp", "lp-sum": "lp-sum", "lp-max": "lp-max"}


def tension_distribution(robot, pose, wrench=None, method="auto", bounds=None, *, fallback="exact",
                         cables="straight", tol=SAG_TOL, max_iter=SAG_MAX_ITER, threads=None) -> TensionDistribution:
    """Tensions ``f`` with ``Jᵀ f = w`` and ``f_min ≤ f ≤ f_max`` (m ≥ 6, finite bounds).

    ``method``: ``"closed-form"`` (Pott, Bruckmann & Mikelsons 2009: the minimiser of
    ``‖f − f_m‖₂``, ``f_m = (f_min + f_max)/2``; "exact" when within bounds),
    ``"improved"`` (Pott 2014: fix the most violating cable at its bound and repeat;
    results after a fix are labelled "heuristic" - one pinned feasible case is missed),
    ``"exact"`` (the same objective with the bounds, solved exactly as a least-distance
    problem through NNLS: optimal or certified infeasible), ``"lp-sum"`` / ``"lp-max"``
    (``min Σ f`` / ``min max f``, bounded simplex; ``f_max`` may be infinite), or ``"auto"``
    (improved, then ``fallback``, default ``"exact"``).
    ``wrench`` as in :meth:`force_feasibility` (default: weight at the COM).

    Jacobians and the distribution run in the Rust core (:mod:`parakin.cable.tension`).

    ``cables`` ``"catenary"`` / ``"elastic"``: sagging cables (see :func:`force_feasibility`);
    the distribution is re-solved with the load-dependent structure matrix until the
    horizontal tensions converge; ``tensions`` are the platform-end tensions (a
    :class:`SagTensionDistribution`, with ``horizontal`` and ``iterations``; status
    "not-converged" when the fixed point did not converge; "infeasible" with NaN tensions
    when it had not converged after 20 iterations (or at the end of the accelerated pass)
    and the infeasibility certificate of ``sag_statics.md`` §6 decided).
    """
    kind = _cables(robot, cables)
    if not isinstance(method, str) or method not in _TD_METHODS:
        raise InputError(f"unknown method {method!r}; choose from {sorted(_TD_METHODS)}", name="method")
    fb = None if fallback is None else (_TD_METHODS.get(fallback) if isinstance(fallback, str) else "")
    if fallback is not None and fb not in ("qp", "lp-sum", "lp-max"):
        raise InputError(f"unknown fallback {fallback!r}; choose from 'exact', 'lp-sum', 'lp-max', None")
    P, single = V.poses(pose, 6)
    lo, hi = _bounds(robot, bounds)
    if _TD_METHODS[method] in ("closed-form", "improved", "qp", "auto") and not np.all(np.isfinite(hi)):
        raise InputError(f"tension_distribution(method={method!r}) needs finite f_max (the robot has "
                         f"{hi.tolist()}): pass bounds=(f_min, f_max)")
    if kind != "straight":
        return _sag_tension(robot, P, single, wrench, lo, hi, _TD_METHODS[method], fb, kind, tol, max_iter, threads)
    J, st = robot.jacobian(P, return_status=True, threads=threads)
    w = gravity_wrench(robot, P) if wrench is None else _wrench(wrench, P.shape[0], single)
    ok = (st == Status.OK) & np.all(np.isfinite(w), axis=1)
    m = robot.n_cables
    N = P.shape[0]
    out = dict(tensions=np.full((N, m), np.nan), success=np.zeros(N, bool), status=np.full(N, "invalid", dtype=object),
               label=np.full(N, "exact", dtype=object), method=np.full(N, _TD_METHODS[method], dtype=object),
               dropped=np.zeros(N, int), residual=np.full(N, np.nan))
    if single and not ok[0]:
        raise_for_status(Status.SINGULAR, "cable direction", _ZERO_LENGTH)
    if np.any(ok):
        r = _tension.distribute(J[ok], w[ok], lo, hi, method=_TD_METHODS[method], fallback=fb,
                                threads=V.threads(threads))
        for k in out:
            out[k][ok] = getattr(r, k)
    if single:
        return TensionDistribution(out["tensions"][0], bool(out["success"][0]), str(out["status"][0]),
                                   str(out["label"][0]), str(out["method"][0]), int(out["dropped"][0]),
                                   float(out["residual"][0]))
    return TensionDistribution(out["tensions"], out["success"], out["status"].astype(str),
                               out["label"].astype(str), out["method"].astype(str), out["dropped"], out["residual"])


@result_display
@dataclass(frozen=True)
class SagTensionDistribution(TensionDistribution):
    """:class:`TensionDistribution` with sagging cables: ``tensions`` at the platform end,
    plus ``horizontal`` H_i [N], ``iterations`` of the fixed point and ``cables``."""

    horizontal: np.ndarray = None
    iterations: np.ndarray | int = 0
    cables: str = "catenary"


_TD_OUTCOMES = np.array(_core.tension_code_names()["outcome"])
_TD_CODES = np.array(_core.tension_code_names()["method"])


def _sag_tension(robot, P, single, wrench, lo, hi, method, fb, kind, tol, max_iter, threads):
    tol, max_iter = _sag_options(tol, max_iter)
    w = None if wrench is None else _wrench(wrench, P.shape[0], single)
    d = _core.cable_tension_sag(robot._model, P, w, lo, hi, kind, method, fb, RTOL_RESIDUAL, tol, max_iter,
                                V.threads(threads))
    st = d["status"]
    _raise_sag_single(single, st, d["iterations"], "tension_distribution")
    status = _names(d["outcome"], _TD_OUTCOMES, "invalid").astype(object)
    status[(d["outcome"] == 255) & (st == Status.NOT_CONVERGED)] = "not-converged"
    status = status.astype(str)
    out = dict(tensions=d["tensions"], success=np.isin(status, ("optimal", "feasible")), status=status,
               label=np.where(np.isin(status, ("optimal", "infeasible")), "exact", "heuristic"),
               method=_names(d["method"], _TD_CODES, method), dropped=d["dropped"].astype(int),
               residual=d["residual"], horizontal=d["horizontal"], iterations=d["iterations"].astype(int))
    return build(SagTensionDistribution, out, single, cables=kind)


# ---------------------------------------------------------------------------------------
# capacity margin and wrench-feasible workspace (hyperplane shifting)
# ---------------------------------------------------------------------------------------


def _box(x, N, name):
    a = V.as_float_array(x, name)
    if a.shape == (6,):
        a = np.broadcast_to(a, (N, 6))
    elif a.shape != (N, 6):
        raise ShapeError(f"{name}: expected shape (6,) or ({N}, 6), got {a.shape}", name=name,
                         expected=f"(6,) or ({N}, 6)", got=a.shape)
    return np.ascontiguousarray(a, dtype=float)


def capacity_margin(robot, pose, w_lo, w_hi, bounds=None, *, weights=None, cables="straight", tol=SAG_TOL,
                    max_iter=SAG_MAX_ITER, threads=None, return_status=False):
    """Capacity margin of the required wrench box ``[w_lo, w_hi]`` (applied wrenches, N and
    N·m, (6,) or (N, 6)) at ``pose`` (Guay et al. 2014; hyperplane shifting, Gouttefarde
    et al. 2011), for the available wrench zonotope ``{Jᵀ f : f_min ≤ f ≤ f_max}``::

        s = min_S (h_S − |e_Sᵀ (c − w_mid)| − Σ_k |e_S,k| ρ_k)

    ``s > 0``: every wrench of the box is feasible and ``s`` is the Euclidean distance from
    the box to the set's boundary; ``s < 0``: −s is the largest facet violation. The metric
    mixes N and N·m; ``weights`` (6,) maps wrenches by ``diag(weights)`` first (e.g.
    ``(1, 1, 1, 1/L, 1/L, 1/L)``). Needs finite bounds (``bounds`` or the robot's).
    Returns a float (single pose) or (N,) array; ``return_status`` adds the status (OK for
    s ≥ 0, INFEASIBLE, SINGULAR, INVALID_INPUT, OUT_OF_BOUNDS for a margin beyond the float
    range, NOT_CONVERGED; one pose raises for the last two). The margin scales with the
    metric (``weights = k w`` gives ``k s``); nonzero weights whose magnitudes differ by
    more than 1e10 are refused (:class:`InputError`: the weighted Jacobian would be
    numerically rank-deficient at every pose); a zero weight makes it rank-deficient
    (``s ≤ 0``).

    ``cables`` ``"catenary"`` / ``"elastic"`` (sagging cables): the structure matrix and the
    effective tension bounds are those of the operating point of the box centre (the
    tensions of ``min ‖t − t_m‖`` with ``W(t)ᵀ t = (w_lo + w_hi)/2``, found by a fixed point
    on the horizontal tensions), and the margin is the hyperplane-shifting margin of that
    zonotope: a linearisation of the load-dependent wrench set about the operating load
    (``docs/derivations/sag_statics.md``). NOT_CONVERGED: the fixed point did not converge
    (margin NaN; a pass that stalls, §3 there, ends early). INFEASIBLE with a NaN margin
    (inextensible catenary): the fixed point had not converged after 20 iterations, or at
    the end of its accelerated pass, and the infeasibility certificate (§6 there) proved that some wrench
    of the box is balanced by no admissible tensions, whatever the sag shapes: no margin
    value (there is no operating point to linearise about); a finite negative margin is the
    linearised margin of a converged operating point.
    """
    kind = _cables(robot, cables)
    P, single = V.poses(pose, 6)
    lo, hi = _bounds(robot, bounds)
    if not np.all(np.isfinite(hi)):
        raise InputError("capacity_margin needs finite f_max (the available wrench set is unbounded): "
                         "pass bounds=(f_min, f_max)")
    N = P.shape[0]
    bl, bh = _box(w_lo, N, "w_lo"), _box(w_hi, N, "w_hi")
    if single and (not np.all(np.isfinite(bl)) or not np.all(np.isfinite(bh))):
        raise NonFiniteError("w_lo/w_hi: contain NaN or infinity", name="w_lo", index=0)
    if single and np.any(bl > bh):
        raise InputError("capacity_margin: need w_lo <= w_hi")
    W = np.ones(6) if weights is None else V.fixed(weights, (6,), "weights")
    return_status = V.flag(return_status, "return_status")
    if kind != "straight":
        tol, max_iter = _sag_options(tol, max_iter)
        s, it, st = _core.cable_capacity_margin_sag(robot._model, P, bl, bh, lo, hi, W, kind, tol, max_iter,
                                                    V.threads(threads))
        _raise_sag_single(single, st, it, "capacity_margin")
    else:
        s, st = _core.cable_capacity_margin(robot._model, P, bl, bh, lo, hi, W, V.threads(threads))
    if single:
        if st[0] == Status.SINGULAR:
            raise_for_status(st[0], "cable direction", _ZERO_LENGTH)
        if st[0] == Status.OUT_OF_BOUNDS:
            raise InputError("capacity_margin: the margin for these bounds / weights is beyond the floating-point "
                             "range", what="weights")
        raise_for_status(st[0], "capacity_margin", {Status.NOT_CONVERGED: "capacity_margin: the SVD of the "
                                                    "(rank-deficient) weighted Jacobian did not converge"})
        return (float(s[0]), int(st[0])) if return_status else float(s[0])
    return (s, st) if return_status else s


@result_display
@dataclass(frozen=True)
class WrenchFeasibleWorkspace:
    """Poses whose capacity margin is ≥ 0: ``inside`` (N,) bool, ``margin`` (N,),
    ``status`` (N,), ``fraction`` of valid poses inside."""

    inside: np.ndarray
    margin: np.ndarray
    status: np.ndarray
    fraction: float


def wrench_feasible_workspace(robot, poses, w_lo, w_hi, bounds=None, *, weights=None, cables="straight",
                              threads=None):
    """Wrench-feasible workspace over a set of poses (N, 6): a pose belongs to it when every
    wrench of the box ``[w_lo, w_hi]`` is feasible (capacity margin ≥ 0). ``cables`` as in
    :func:`capacity_margin` (sagging cables: the linearised margin about the box centre)."""
    P, _ = V.poses(poses, 6)
    s, st = capacity_margin(robot, P, w_lo, w_hi, bounds, weights=weights, cables=cables, threads=threads,
                            return_status=True)
    # INFEASIBLE with a NaN margin: certified outside (sagging cables, no margin value)
    valid = np.isfinite(s) | (st == Status.INFEASIBLE)
    inside = valid & (s >= 0)
    frac = float(inside.sum() / valid.sum()) if valid.any() else float("nan")
    return WrenchFeasibleWorkspace(inside, s, st, frac)


@result_display
@dataclass(frozen=True)
class SagWorkspaceComparison:
    """Straight vs sagging cables on the same poses: ``straight`` and ``sag``
    (:class:`WrenchFeasibleWorkspace` each), ``cables`` the sag model, ``lost`` (N,) bool
    (inside with straight cables, outside with sag) and ``gained`` (the reverse)."""

    straight: WrenchFeasibleWorkspace
    sag: WrenchFeasibleWorkspace
    cables: str
    lost: np.ndarray
    gained: np.ndarray


def wrench_feasible_workspace_compare(robot, poses, w_lo, w_hi, bounds=None, *, weights=None, cables="catenary",
                                      threads=None) -> SagWorkspaceComparison:
    """The wrench-feasible workspace of ``poses`` with straight and with sagging cables
    (``cables`` "catenary" or "elastic") side by side (see :func:`wrench_feasible_workspace`)."""
    if cables == "straight":
        raise InputError("wrench_feasible_workspace_compare: cables must be 'catenary' or 'elastic'", name="cables")
    a = wrench_feasible_workspace(robot, poses, w_lo, w_hi, bounds, weights=weights, threads=threads)
    b = wrench_feasible_workspace(robot, poses, w_lo, w_hi, bounds, weights=weights, cables=cables, threads=threads)
    valid = (np.isfinite(a.margin) | (a.status == Status.INFEASIBLE)) & (np.isfinite(b.margin) | (b.status == Status.INFEASIBLE))
    return SagWorkspaceComparison(a, b, cables, valid & a.inside & ~b.inside, valid & b.inside & ~a.inside)


def wrench_feasible_boundary(robot, origin, directions, w_lo, w_hi, bounds=None, *, reach, weights=None,
                             cables="straight", samples=64, refine=30, threads=None) -> np.ndarray:
    """Boundary of the wrench-feasible workspace along rays: for each unit translation
    direction ``d_k`` (``directions`` (k, 3)) the distance ``r_k`` [m] from ``origin`` (6,)
    (orientation kept) at which the capacity margin of the box ``[w_lo, w_hi]`` ((6,)) first
    turns negative, within ``reach`` [m]: ``samples`` points per ray, then ``refine``
    bisection steps on the first sign change (batched over the rays). NaN: no sign change
    within reach (or the origin is outside: 0). ``cables`` as in :func:`capacity_margin`."""
    o = V.fixed(origin, (6,), "origin")
    D = V.as_float_array(directions, "directions")
    if D.ndim != 2 or D.shape[1] != 3 or D.shape[0] == 0:
        raise ShapeError(f"directions: expected shape (k, 3), got {D.shape}", name="directions")
    nrm = np.linalg.norm(D, axis=1)
    if not np.all(np.isfinite(nrm)) or np.any(nrm == 0):
        raise InputError("directions: need finite non-zero vectors", name="directions")
    D = D / nrm[:, None]
    reach = V.real(reach, "reach", 0.0, open_lo=True)
    samples = V.integer(samples, "samples", 2, 100_000)
    refine = V.integer(refine, "refine", 0, 200)
    k = D.shape[0]

    def margin(r):  # r (k,) or (k, j) distances
        r = np.asarray(r, dtype=float)
        P = np.broadcast_to(o, r.shape + (6,)).copy()
        P[..., :3] += r[..., None] * D.reshape((k,) + (1,) * (r.ndim - 1) + (3,))
        s = capacity_margin(robot, P.reshape(-1, 6), w_lo, w_hi, bounds, weights=weights, cables=cables,
                            threads=threads)
        return np.asarray(s).reshape(r.shape)

    t = np.linspace(0.0, reach, samples)
    S = margin(np.broadcast_to(t, (k, samples)))
    out = np.full(k, np.nan)
    neg = ~(S >= 0)  # NaN (not evaluated) counts as outside
    has = neg.any(axis=1)
    first = np.argmax(neg, axis=1)
    out[has & (first == 0)] = 0.0
    idx = np.flatnonzero(has & (first > 0))
    if idx.size:
        a = t[first[idx] - 1].copy()
        b = t[first[idx]].copy()
        sub_k = k
        for _ in range(refine):
            mid = 0.5 * (a + b)
            r = np.zeros(sub_k)
            r[idx] = mid
            sm = margin(r)[idx]
            inside = sm >= 0
            a = np.where(inside, mid, a)
            b = np.where(inside, b, mid)
        out[idx] = 0.5 * (a + b)
    return out
