"""Scan metrics contributed by the statics, force and singularity areas.

Registered into :func:`parakin.scan`'s metric registry when :mod:`parakin` is imported.
Each is a Python-level metric evaluated chunk by chunk on the batched Rust kernels of its
area (so it also runs on Dask workers):

H4: ``lcaa_sigma``, ``lcaa_pitch`` (closest linear complex, Eqs. 58-60), ``det_js``
(det J_S, Eq. 51), ``constraint`` ((S_C1 × S_C2)·v, Eq. 57), ``parallel`` (parallel
singularity factor), ``limits_ok`` (1 where every physical limit of ``robot.limits`` or
the defaults holds).

Cable: ``feasible`` (1 where Jᵀf = w has f within the tension bounds, weight as the load),
``min_tension`` [N], ``catenary_error`` (max |S_i − S_li| over the cables, Su Eq. 13, m).
"""

from __future__ import annotations

import numpy as np

from .status import Status
from .workspace_scan import metrics_for, register_metric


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


def _catenary_error(robot, poses):
    st = robot.catenary_statics(poses)
    status = np.asarray(st.status, dtype=np.uint8)
    err = np.max(np.abs(np.asarray(st.delta, dtype=float)), axis=-1)
    err = np.where(status == Status.NOT_CONVERGED, np.nan, err)
    return err, status


_EXTRA = {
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
    },
}

for _kind, _metrics in _EXTRA.items():
    _have = metrics_for(_kind)
    for _name, (_fn, _doc) in _metrics.items():
        if _name not in _have:
            register_metric(_name, _kind, _fn, doc=_doc)
