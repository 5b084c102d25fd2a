"""The scan metrics: one explicit table per robot kind.

Rust metrics are columns of the batched scan kernels (``rust/scan/``): one IK + Jacobian
per pose shared by every requested column. Python metrics are evaluated chunk by chunk on
the batched Rust kernels of their area (so they also run on Dask workers):

* H4: ``lcaa_sigma``, ``lcaa_pitch`` (closest linear complex, Eqs. 58-60), ``det_js``
  (det J_S, Eq. 51), ``constraint`` ((S_C1 × S_C2)·v, Eq. 57), ``parallel`` (parallel
  singularity factor), ``limits_ok`` (1 where every physical limit of ``robot.limits`` or
  the defaults holds).
* Cable: ``feasible`` (1 where Jᵀf = w has f within the tension bounds, weight as the
  load), ``min_tension`` [N], ``catenary_error`` (max ``|S_i − S_li|`` over the cables, Su
  Eq. 13, m), ``stiffness_min_eig`` / ``sag_sigma_min`` (sag-aware stability and rank,
  :mod:`parakin.cable.stiffness`; ``_catenary``, ``_elastic``, ``_straight`` variants; six
  cables: the unstretched lengths are those holding the platform at each pose),
  ``capacity_margin`` (of the platform weight, robot bounds) and the sagging-cable
  variants ``feasible_catenary``, ``min_tension_catenary``, ``capacity_margin_catenary``.

Users add their own with :func:`register_metric`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..cable.forces import gravity_wrench
from ..errors import InputError
from ..status import Status
from .grid import COORDS


@dataclass(frozen=True)
class MetricSpec:
    """A scan metric: evaluated by the Rust kernel column ``rust`` of its robot kind, or by
    the Python function ``fn(robot, poses (n, k)) -> values (n,) | (values, status)``."""

    name: str
    kind: str
    rust: str | None = None
    fn: Callable | None = None
    doc: str = ""


_REGISTRY: dict[tuple[str, str], MetricSpec] = {}


def register_metric(name: str, kind: str, fn: Callable | None = None, *, rust: str | None = None,
                    doc: str = "", overwrite: bool = False) -> MetricSpec:
    """Register a scan metric ``name`` for robots of ``kind`` ("cable" | "h4" | "any").

    Give either ``rust`` (a column name of the Rust kernel of that kind) or ``fn``
    (``fn(robot, poses) -> values`` with ``poses`` a C-contiguous ``(n, k)`` float64 chunk
    and ``values`` ``(n,)``; or ``(values, status)`` with a ``(n,)`` uint8 status per
    ``parakin.Status``). A Python metric runs chunk by chunk with the GIL held (on Dask
    workers it is shipped with cloudpickle)."""
    if not isinstance(name, str) or not name:
        raise InputError(f"register_metric: the name must be a non-empty string, got {name!r}", name="name")
    if (rust is None) == (fn is None):
        raise InputError("register_metric: give exactly one of rust= or fn=")
    if fn is not None and not callable(fn):
        raise InputError(f"register_metric: fn must be callable, got {fn!r}", name="fn")
    if rust is not None and not isinstance(rust, str):
        raise InputError(f"register_metric: rust must be a column name (str), got {rust!r}", name="rust")
    if not isinstance(kind, str):
        raise InputError(f"register_metric: kind must be 'cable', 'h4' or 'any', got {kind!r}", name="kind")
    kinds = ("cable", "h4") if kind == "any" else (kind,)
    spec = None
    for k in kinds:
        if k not in COORDS:
            raise InputError(f"register_metric: kind must be 'cable', 'h4' or 'any', got {kind!r}")
        if (k, name) in _REGISTRY and not overwrite:
            raise InputError(f"scan metric {name!r} is already registered for {k} robots (overwrite=True replaces it)")
        spec = MetricSpec(name, k, rust, fn, doc)
        _REGISTRY[(k, name)] = spec
    return spec


def metrics_for(kind: str) -> dict[str, MetricSpec]:
    """All registered metrics of a robot kind, by name."""
    return {n: s for (k, n), s in _REGISTRY.items() if k == kind}


def _lcaa(field):
    def fn(robot, poses):
        r = robot.lcaa(poses)
        return np.asarray(getattr(r, field), dtype=float), np.asarray(r.status, dtype=np.uint8)

    return fn


def _sing(field):
    def fn(robot, poses):
        s = robot.singularities(poses)
        return np.asarray(getattr(s, field), dtype=float), np.asarray(s.status, dtype=np.uint8)

    return fn


def _limits_ok(robot, poses):
    c = robot.check_limits(poses)
    return np.asarray(c.ok, dtype=float), np.asarray(c.status, dtype=np.uint8)


def _feasible(robot, poses):
    r = robot.force_feasibility(poses)
    return np.asarray(r.feasible, dtype=float), np.asarray(r.status, dtype=np.uint8)


def _min_tension(robot, poses):
    r = robot.force_feasibility(poses)
    return np.min(np.asarray(r.tensions, dtype=float), axis=-1), np.asarray(r.status, dtype=np.uint8)


def _sag(field, model=None):
    def fn(robot, poses):
        r = robot.sag_metrics(poses, model)
        return np.asarray(getattr(r, field), dtype=float), np.asarray(r.status, dtype=np.uint8)
    return fn


def _feasible_sag(robot, poses):
    r = robot.force_feasibility(poses, cables="catenary")
    return np.asarray(r.feasible, dtype=float), np.asarray(r.status, dtype=np.uint8)


def _min_tension_sag(robot, poses):
    r = robot.force_feasibility(poses, cables="catenary")
    return np.min(np.asarray(r.tensions, dtype=float), axis=-1), np.asarray(r.status, dtype=np.uint8)


def _weight_margin(cables):
    def fn(robot, poses):
        n = len(poses)
        if not np.all(np.isfinite(robot.f_max)):
            # the available wrench set is unbounded: no capacity margin
            return np.full(n, np.nan), np.full(n, Status.INVALID_INPUT, dtype=np.uint8)
        w = gravity_wrench(robot, poses)
        s, st = robot.capacity_margin(poses, w, w, cables=cables, return_status=True)
        return np.asarray(s, dtype=float), np.asarray(st, dtype=np.uint8)
    return fn


def _catenary_error(robot, poses):
    st = robot.catenary_statics(poses)
    status = np.asarray(st.status, dtype=np.uint8)
    err = np.max(np.abs(np.asarray(st.delta, dtype=float)), axis=-1)
    err = np.where(status == Status.NOT_CONVERGED, np.nan, err)
    return err, status


#: Rust kernel columns per kind: name -> (column, doc).
RUST_METRICS = {
    "cable": {
        "det": ("det", "det J [m³] (6 cables)"),
        "sigma_min": ("sigma_min", "smallest singular value of J"),
        "sigma_max": ("sigma_max", "largest singular value of J"),
        "cond": ("cond", "σ_max/σ_min of J"),
        "condition": ("cond", "alias of cond"),
        "det_j2": ("det_j2", "Su Eq. 39: l1…l6 det J [m⁹]"),
        "reachable": ("reachable", "1 if the straight-line IK succeeds"),
        "min_length": ("min_length", "shortest straight cable [m]"),
        "max_length": ("max_length", "longest straight cable [m]"),
    },
    "h4": {
        "det_inv": ("det_inv", "det J⁻¹ (Eq. 35)"),
        "det": ("det_inv", "alias of det_inv"),
        "det_jx": ("det_jx", "det J_x (Eq. 34)"),
        "sigma_min": ("sigma_min", "σ_min of J⁻¹"),
        "sigma_max": ("sigma_max", "σ_max of J⁻¹"),
        "cond": ("cond", "cond₂ of J⁻¹"),
        "condition": ("cond", "alias of cond"),
        "reachable": ("reachable", "1 if every chain reaches"),
    },
}

#: Python metrics per kind: name -> (fn(robot, poses) -> (values, status), doc).
PYTHON_METRICS = {
    "h4": {
        "lcaa_sigma": (_lcaa("sigma"), "σ of the closest linear complex (LCAA, Eqs. 58-60)"),
        "lcaa_pitch": (_lcaa("pitch"), "pitch of the closest linear complex"),
        "det_js": (_sing("det"), "det J_S of the governing lines (Eq. 51)"),
        "constraint": (_sing("constraint"), "(S_C1 × S_C2)·v, zero at constraint singularities (Eq. 57)"),
        "parallel": (_sing("parallel"), "parallel-singularity factor of det J_S"),
        "limits_ok": (_limits_ok, "1 where all physical limits hold (stroke, cones, interference)"),
    },
    "cable": {
        "feasible": (_feasible, "1 where the weight is balanced with tensions within bounds"),
        "min_tension": (_min_tension, "smallest cable tension balancing the weight [N] (straight cables)"),
        "catenary_error": (_catenary_error, "max |catenary − straight length| over cables [m] (Su Eq. 13)"),
        "stiffness_min_eig": (_sag("stiffness_min_eig"), "smallest eigenvalue of the symmetric equilibrium "
                              "stiffness in [p; φ] (elastic catenary with EA, else catenary; > 0: stable)"),
        "stiffness_min_eig_catenary": (_sag("stiffness_min_eig", "catenary"), "stiffness_min_eig, inextensible "
                                       "catenaries"),
        "stiffness_min_eig_elastic": (_sag("stiffness_min_eig", "elastic"), "stiffness_min_eig, elastic "
                                      "catenaries (needs EA)"),
        "stiffness_min_eig_straight": (_sag("stiffness_min_eig", "straight"), "stiffness_min_eig, straight "
                                       "linear-elastic bars (needs EA)"),
        "sag_sigma_min": (_sag("sag_sigma_min"), "σ_min of the sag-aware structure matrix (unit ∂f_i/∂L0_i "
                          "directions; σ_min of J for straight cables)"),
        "sag_sigma_min_catenary": (_sag("sag_sigma_min", "catenary"), "sag_sigma_min, inextensible catenaries"),
        "sag_sigma_min_elastic": (_sag("sag_sigma_min", "elastic"), "sag_sigma_min, elastic catenaries (needs EA)"),
        "feasible_catenary": (_feasible_sag, "1 where the weight is balanced within bounds with sagging "
                              "(inextensible catenary) cables"),
        "min_tension_catenary": (_min_tension_sag, "smallest platform-end tension balancing the weight [N] "
                                 "(catenary cables)"),
        "capacity_margin": (_weight_margin("straight"), "capacity margin of the platform weight [N, N·m mixed] "
                            "(straight cables, robot bounds; NaN for unbounded f_max)"),
        "capacity_margin_catenary": (_weight_margin("catenary"), "capacity margin of the platform weight with "
                                     "catenary cables (linearised at the weight)"),
    },
}


for _kind, _table in RUST_METRICS.items():
    for _name, (_col, _doc) in _table.items():
        register_metric(_name, _kind, rust=_col, doc=_doc)
for _kind, _table in PYTHON_METRICS.items():
    for _name, (_fn, _doc) in _table.items():
        register_metric(_name, _kind, _fn, doc=_doc)


__all__ = ["MetricSpec", "register_metric", "metrics_for", "RUST_METRICS", "PYTHON_METRICS"]
