"""Tension distribution for m ≥ 6 cables, in Rust (``parakin._core``; batched, GIL
released): tensions ``f`` with ``Jᵀ f = w`` and ``f_min ≤ f ≤ f_max``.

Methods (``docs/derivations/forces.md`` §4.5): ``"closed-form"`` (Pott, Bruckmann &
Mikelsons 2009), ``"improved"`` (Pott 2014), ``"qp"`` (exact ``min ‖f − f_m‖₂`` with the
bounds: null space + least-distance programming through NNLS), ``"lp-sum"`` / ``"lp-max"``
(``min Σ f`` / ``min max f``: a bounded-variable simplex on the scaled problem) and
``"auto"`` (improved, then ``fallback``). :meth:`CableRobot.tension_distribution` is the
user-facing entry point; :func:`distribute` works on given Jacobians.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import parakin._core as _core
import parakin._validate as V
from .._display import result_display
from ..errors import ShapeError

_NAMES = _core.tension_code_names()
_OUTCOME = np.array(_NAMES["outcome"])
_METHOD = np.array(_NAMES["method"])
_METHODS = ("auto", "closed-form", "improved", "qp", "lp-sum", "lp-max")
_FALLBACKS = ("qp", "lp-sum", "lp-max")

__all__ = ["Distribution", "distribute"]


@result_display
@dataclass(frozen=True)
class Distribution:
    """Result of :func:`distribute`, arrays over the batch: ``tensions`` (N, m) (NaN where
    none was found), ``success``, ``status`` ("optimal", "feasible", "infeasible",
    "not-found", "invalid" for a non-finite row), ``label`` ("exact" when optimal or
    certified infeasible, else "heuristic"), ``method`` (the method used), ``dropped``
    (cables fixed at a bound by the improved closed form), ``residual`` ``‖Jᵀ f − w‖``."""

    tensions: np.ndarray
    success: np.ndarray
    status: np.ndarray
    label: np.ndarray
    method: np.ndarray
    dropped: np.ndarray
    residual: np.ndarray


def distribute(J, w, f_min, f_max, *, method="auto", fallback="qp", rtol=1e-9, threads=0) -> Distribution:
    """Tension distribution of Jacobians ``J`` (N, m, 6) and applied wrenches ``w`` (N, 6)
    with bounds ``f_min``, ``f_max`` (scalars or (m,)). Bad bounds or options raise
    :class:`~parakin.errors.InputError`."""
    J = np.ascontiguousarray(V.as_float_array(J, "J"))
    w = np.ascontiguousarray(V.as_float_array(w, "w"))
    if J.ndim != 3 or J.shape[2] != 6 or w.shape != (J.shape[0], 6):
        raise ShapeError(f"distribute: need J (N, m, 6) and w (N, 6), got {J.shape} and {w.shape}",
                         name="J", expected="(N, m, 6), (N, 6)", got=(J.shape, w.shape))
    m = J.shape[1]
    lo = V.fixed(f_min, (m,), "f_min", finite=False)
    hi = V.fixed(f_max, (m,), "f_max", finite=False)
    V.choice(method, "method", _METHODS)
    if fallback is not None:
        V.choice(fallback, "fallback", _FALLBACKS)
    d = _core.tension_distribution_batch(J, w, lo, hi, method, fallback, V.real(rtol, "rtol", 0.0, open_lo=True),
                                         V.threads(threads))
    status = _OUTCOME[d["outcome"]]
    return Distribution(d["tensions"], np.isin(status, ("optimal", "feasible")), status,
                        np.where(np.isin(status, ("optimal", "infeasible")), "exact", "heuristic"),
                        _METHOD[d["method"]], d["dropped"].astype(int), d["residual"])
