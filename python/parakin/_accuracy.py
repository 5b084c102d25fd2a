"""Shared pieces of the accuracy analyses (cable robots: :mod:`parakin.cable.accuracy`;
H4: :mod:`parakin.h4.accuracy`): result types common to both, tolerance parsing and the
Monte Carlo summary statistics. A leaf module: it knows no robot class."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

import parakin._core as _core
import parakin._validate as V
from ._display import result_display
from .errors import InputError, SingularityError
from .status import Status


@result_display
@dataclass(frozen=True)
class AccuracyAlong:
    """Bound along a trajectory or over a grid: ``worst`` (N, k) per pose, ``emax`` (k,)
    the component-wise maximum over the OK poses (Su's E_max, Eq. 53), ``argmax`` (k,)
    the pose index attaining it, ``times`` (N,) when a trajectory was given, ``status``."""

    poses: np.ndarray
    worst: np.ndarray
    emax: np.ndarray
    argmax: np.ndarray
    status: np.ndarray
    times: np.ndarray | None = None
    parts: dict = field(default_factory=dict)

    @property
    def argmax_time(self):
        """Times (k,) at which each component's maximum is attained (needs ``times``)."""
        return None if self.times is None else self.times[self.argmax]


@result_display
@dataclass(frozen=True)
class MonteCarloAccuracy:
    """Monte Carlo accuracy at one pose.

    ``samples`` (n, k) pose errors (cable: ``[δp (m), φ (rad)]``; H4: ``[δx, δy, δz, δθ]``),
    ``status`` (n,) per sample (OK, NOT_CONVERGED, SINGULAR; statistics use OK samples
    only); ``rms`` (k,); ``rms_position`` ``√mean|δp_xyz|²``; ``percentiles`` ``{q: (k,) of
    |component|, "position": {q: of |δp_xyz|}}``; ``convergence`` {"n", "rms" (c, k),
    "stderr" (c, k), "rms_position" (c,), "stderr_position" (c,)}: the running estimate
    over the first n samples with its delta-method standard error; ``linear_rms`` (k,) the
    analytic RMS of the linear model (covariance of a linear map of independent errors);
    ``bound`` the worst-case linear bound with tolerances = ``tolerance_factor`` × σ
    (default 3σ); ``requirement_rms``, ``meets_requirement`` and
    ``sigma_scale_for_requirement`` (factor on all σ that meets it, linear scaling);
    ``draws`` (n, w) the drawn errors when requested.
    """

    samples: np.ndarray
    status: np.ndarray
    rms: np.ndarray
    rms_position: float
    percentiles: dict
    convergence: dict
    linear_rms: np.ndarray
    bound: object
    method: str
    seed: int
    requirement_rms: float | None = None
    meets_requirement: bool | None = None
    sigma_scale_for_requirement: float | None = None
    draws: np.ndarray | None = None

    @property
    def n_ok(self) -> int:
        return int(np.sum(self.status == Status.OK))


def _nonneg(x, shape, name):
    if type(x) is float and x >= 0.0 and x != math.inf:  # the common case, without numpy's checks (NaN fails >=)
        return np.full(shape, x)
    a = V.fixed(x, shape, name)
    if np.any(a < 0):
        raise InputError(f"{name}: tolerances must be >= 0", name=name)
    return a


def _anchor_tol(x, m, name):
    """Scalar, (m,) or (m, 3) → (3m,)."""
    if type(x) is float and x >= 0.0 and x != math.inf:  # as _nonneg
        return np.full(3 * m, x)
    a = V.as_float_array(x, name)
    if a.ndim == 1 and a.shape == (m,):
        a = np.repeat(a[:, None], 3, axis=1)
    elif a.ndim == 0:
        a = np.full((m, 3), float(a))
    return _nonneg(a, (m, 3), name).reshape(-1).copy()


def _checkpoints(n: int) -> np.ndarray:
    """The running-estimate checkpoints: ``np.unique(np.clip(np.round(np.geomspace(min(10,
    n), n, 16)).astype(int), 1, n))``, in plain floats (numpy's geomspace costs ≈ 30 µs a
    call): ``10 ** (log10 a + k (log10 n − log10 a) / 15)`` with the end points exact, as
    numpy's ``linspace`` / ``logspace`` compute them."""
    a = min(10, n)
    la, ln = math.log10(a), math.log10(n)
    step = (ln - la) / 15
    vals = [float(a)] + [10.0 ** (k * step + la) for k in range(1, 15)] + [float(n)]
    return np.array(sorted({min(max(int(round(v)), 1), n) for v in vals}), dtype=int)


def _summarise(samples, status, pos_cols, percentiles, requirement_rms, threads=None):
    """Statistics of the OK rows of ``samples`` (n, k), in sample order, computed in Rust
    (``_core.mc_summary``: one pass over the samples, then one selection task per component
    and one for the position on up to ``threads`` threads, bitwise the same for any count;
    the cable Monte Carlo gets the same summary from ``_core.cable_monte_carlo_full``
    directly): the same arithmetic as the numpy expressions
    ``sqrt(mean(x**2, 0))``, ``np.percentile(|x|, q, axis=0)`` (linear interpolation) and
    the cumulative sums of ``x**2``, ``x**4`` at the checkpoints, bit for bit."""
    status = np.ascontiguousarray(status, dtype=np.uint8)
    n = int(np.count_nonzero(status == Status.OK))
    if n == 0:
        raise InputError("no converged Monte Carlo sample to summarise")
    qs = [float(q) for q in percentiles]
    ns = _checkpoints(n)
    summary = _core.mc_summary(np.ascontiguousarray(samples, dtype=float), status, list(pos_cols), qs, ns.tolist(),
                               V.threads(threads))
    return _summary_result(summary, ns, qs, requirement_rms)


def _summary_result(summary, ns, percentiles, requirement_rms):
    """``(rms, rms_position, percentiles, convergence, meets, scale)`` of a
    ``_core.mc_summary`` tuple with checkpoints ``ns``."""
    rms, rms_pos, per, per_pos, c_rms, c_se, c_pos, c_pse = summary
    qs = [float(q) for q in percentiles]
    pct = {q: per[i] for i, q in enumerate(qs)}
    pct["position"] = {q: float(per_pos[i]) for i, q in enumerate(qs)}
    conv = {"n": ns, "rms": c_rms, "stderr": c_se, "rms_position": c_pos, "stderr_position": c_pse}
    meets = scale = None
    if requirement_rms is not None:
        meets = bool(rms_pos <= requirement_rms)
        scale = float(requirement_rms / rms_pos) if rms_pos > 0 else float("inf")
    return rms, float(rms_pos), pct, conv, meets, scale


def _mc_options(percentiles, requirement_rms, tolerance_factor):
    """Validated Monte Carlo summary options: percentiles in [0, 100], a requirement
    (RMS, >= 0) or None, a tolerance factor >= 0."""
    if (type(percentiles) is tuple and percentiles == _DEFAULT_PERCENTILES
            and all(type(q) is float for q in percentiles)):
        pcts = _DEFAULT_PERCENTILES  # the default (plain floats), already valid
    else:
        pcts = _percentiles(percentiles)
    req = None if requirement_rms is None else V.real(requirement_rms, "requirement_rms", 0.0)
    return pcts, req, V.real(tolerance_factor, "tolerance_factor", 0.0)


#: The default percentiles of a Monte Carlo summary.
_DEFAULT_PERCENTILES = (50.0, 95.0, 99.0)


def _percentiles(percentiles):
    """Percentiles validated: a sequence of numbers in [0, 100], as floats."""
    if isinstance(percentiles, (str, bytes)):
        raise InputError(f"percentiles must be a sequence of numbers in [0, 100], got {percentiles!r}",
                         name="percentiles")
    try:
        pcts = tuple(V.real(q, "percentiles", 0.0, 100.0) for q in percentiles)
    except TypeError:  # not iterable
        raise InputError(f"percentiles must be a sequence of numbers in [0, 100], got {percentiles!r}",
                         name="percentiles") from None
    return pcts


def _seed(seed) -> int:
    return V.integer(seed, "seed", 0, 2**64 - 1)


def _check_choice(x, choices, name):
    V.choice(x, name, choices)


def _poses_times(trajectory):
    times = getattr(trajectory, "times", None)
    poses = getattr(trajectory, "poses", trajectory)
    return poses, (None if times is None else np.asarray(times, dtype=float))


def _along(worst, status, poses, times, parts):
    ok = np.asarray(status) == Status.OK
    if not ok.any():
        raise SingularityError("no pose with a regular Jacobian along the trajectory", what="J", rcond=0.0)
    w = np.where(ok[:, None], worst, -np.inf)
    arg = np.argmax(w, axis=0)
    return AccuracyAlong(poses, worst, w.max(axis=0), arg, status, times, parts)


__all__ = ["AccuracyAlong", "MonteCarloAccuracy"]
