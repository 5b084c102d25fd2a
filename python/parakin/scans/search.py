"""Singularity search: the pose of smallest ``|metric|`` in a box (grid seeding + local
Nelder–Mead, or differential evolution)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import parakin._core as _core
import parakin._validate as V
from .._display import result_display
from ..errors import InputError
from ..h4.kinematics import branch_signs as _branch
from .grid import COORDS, grid
from .metrics import metrics_for


@result_display
@dataclass
class SingularitySearch:
    """Result of :func:`find_singularity`: ``pose`` (k,), ``value`` = ``|metric|`` there,
    ``metric_value`` (signed), ``evaluations`` (poses evaluated), ``method``, ``metric``,
    ``seed_pose`` / ``seed_value`` (the best grid seed, for grid+local)."""

    pose: np.ndarray
    value: float
    metric_value: float
    evaluations: int
    method: str
    metric: str
    seed_pose: np.ndarray | None = None
    seed_value: float | None = None


def _nelder_mead(f, x0, maxiter=2000, xatol=1e-10, fatol=0.0, scale=0.05):
    """Nelder–Mead in the unit box (points clipped to [0, 1]); returns (x, fx, n_eval)."""
    n = x0.size
    pts = [np.clip(x0, 0, 1)]
    for i in range(n):
        y = x0.copy()
        y[i] = y[i] + scale if y[i] + scale <= 1 else y[i] - scale
        pts.append(np.clip(y, 0, 1))
    S = np.array(pts)
    F = np.array([f(x) for x in S])
    nev = n + 1
    a, gmm, rho, sig = 1.0, 1.0 + 2.0 / n, 0.75 - 1.0 / (2 * n), 1.0 - 1.0 / n  # adaptive (Gao & Han 2012)
    for _ in range(maxiter):
        o = np.argsort(F, kind="stable")
        S, F = S[o], F[o]
        if np.max(np.abs(S[1:] - S[0])) <= xatol or (F[-1] - F[0]) <= fatol * max(abs(F[0]), 1e-300):
            break
        c = S[:-1].mean(axis=0)
        xr = np.clip(c + a * (c - S[-1]), 0, 1)
        fr = f(xr)
        nev += 1
        if fr < F[0]:
            xe = np.clip(c + gmm * (xr - c), 0, 1)
            fe = f(xe)
            nev += 1
            S[-1], F[-1] = (xe, fe) if fe < fr else (xr, fr)
        elif fr < F[-2]:
            S[-1], F[-1] = xr, fr
        else:
            if fr < F[-1]:
                xc = np.clip(c + rho * (xr - c), 0, 1)
            else:
                xc = np.clip(c + rho * (S[-1] - c), 0, 1)
            fc = f(xc)
            nev += 1
            if fc < min(fr, F[-1]):
                S[-1], F[-1] = xc, fc
            else:
                S[1:] = S[0] + sig * (S[1:] - S[0])
                F[1:] = [f(x) for x in S[1:]]
                nev += n
    i = int(np.argmin(F))
    return S[i], float(F[i]), nev


def find_singularity(robot, box_lo, box_hi, metric="det", method="grid+local", seed=0, *, n_grid=4096,
                     n_starts=4, maxiter=3000, threads=None, branch=1, popsize=30) -> SingularitySearch:
    """Global minimum of ``|metric|`` (``"det"`` or ``"sigma_min"``, or any registered Rust
    metric) over the pose box ``[box_lo, box_hi]`` (coordinates with lo = hi stay fixed).

    ``method="grid+local"``: a regular grid of about ``n_grid`` poses (box corners
    included) seeds a bounded Nelder–Mead refinement (in unit-box coordinates) from the
    ``n_starts`` best grid poses. ``method="de"``: ``scipy.optimize.differential_evolution``
    (needs scipy) with the Rust batched metric as the vectorised objective, seeded by
    ``seed``. Unreachable / undefined poses count as +inf. Both are searches, not proofs:
    a dense :func:`scan` validates them. The H4 ``det`` is det J⁻¹, which also vanishes at
    parallel singularities (det J_x = 0); use ``metric="det_jx"`` for those alone."""
    kind = getattr(robot, "kind", None)
    if kind not in COORDS:
        raise InputError(f"find_singularity: expected a parakin robot (CableRobot or H4), got {type(robot).__name__}",
                         name="robot")
    V.choice(method, "method", ("grid+local", "de"))
    n_grid = V.integer(n_grid, "n_grid", 1, 10_000_000)
    n_starts = V.integer(n_starts, "n_starts", 1, 10_000)
    maxiter = V.integer(maxiter, "maxiter", 0, 10_000_000)
    popsize = V.integer(popsize, "popsize", 1, 100_000)
    if method == "de":
        seed = V.integer(seed, "seed", 0, 2**32 - 1)
    k = len(COORDS[kind])
    lo = V.fixed(box_lo, (k,), "box_lo")
    hi = V.fixed(box_hi, (k,), "box_hi")
    if np.any(hi < lo):
        raise InputError("find_singularity: box_hi must be >= box_lo")
    spec = metrics_for(kind).get(metric) if isinstance(metric, str) else None
    if spec is None or spec.rust is None:
        raise InputError(f"find_singularity: metric must be a Rust scan metric of a {kind} robot "
                         f"(e.g. 'det', 'sigma_min'), got {metric!r}")
    if kind == "cable" and spec.rust in ("det", "det_j2") and robot.n_cables != 6:
        raise InputError("find_singularity: det needs 6 cables; use metric='sigma_min'")
    thr = V.threads(threads)
    extra = {"branch": _branch(branch)} if kind == "h4" else {}
    free = np.flatnonzero(hi > lo)
    span = hi - lo
    count = [0]

    def batch(P):
        P = np.ascontiguousarray(np.atleast_2d(P), dtype=float)
        v, _ = _core.scan_chunk(robot._model, [spec.rust], 0, P.shape[0], poses=P, threads=thr, **extra)
        count[0] += P.shape[0]
        return v[:, 0]

    def obj_abs(P):
        v = np.abs(batch(P))
        return np.where(np.isnan(v), np.inf, v)

    def to_pose(u):
        P = np.tile(lo, (np.atleast_2d(u).shape[0], 1))
        P[:, free] = lo[free] + np.atleast_2d(u) * span[free]
        return P

    if free.size == 0:
        v = batch(lo[None])[0]
        return SingularitySearch(lo.copy(), abs(v), v, count[0], method, metric)
    if method == "grid+local":
        per = max(2, int(math.floor(n_grid ** (1.0 / free.size) + 1e-9)))
        axes = {COORDS[kind][c]: np.linspace(lo[c], hi[c], per) for c in free}
        g = grid(robot, axes, base=lo)
        seeds = g.poses()
        f = obj_abs(seeds)
        order = np.argsort(f, kind="stable")[:max(1, int(n_starts))]
        best_u, best_f = None, math.inf
        for j in order:
            u0 = (seeds[j, free] - lo[free]) / span[free]
            u, fu, _ = _nelder_mead(lambda u: float(obj_abs(to_pose(u))[0]), u0, maxiter=maxiter,
                                    scale=0.5 / per)
            if fu < best_f:
                best_u, best_f = u, fu
        pose = to_pose(best_u)[0]
        val = float(batch(pose[None])[0])
        return SingularitySearch(pose, abs(val), val, count[0], method, metric, seeds[order[0]].copy(),
                                 float(f[order[0]]))
    if method == "de":
        try:
            from scipy.optimize import differential_evolution
        except ImportError as exc:  # pragma: no cover
            raise ImportError("find_singularity(method='de') needs scipy") from exc

        def fun(x):
            x = np.asarray(x, dtype=float)
            if x.ndim == 1:
                return float(obj_abs(to_pose(x[None]))[0])
            r = obj_abs(to_pose(x.T))
            return np.where(np.isfinite(r), r, 1e300)

        res = differential_evolution(fun, [(0.0, 1.0)] * free.size, seed=seed, vectorized=True, updating="deferred",
                                     popsize=popsize, tol=0, atol=0, maxiter=maxiter // 10 + 1, polish=False)
        u, _, _ = _nelder_mead(lambda u: float(obj_abs(to_pose(u))[0]), np.asarray(res.x), maxiter=maxiter,
                               scale=1e-3)
        pose = to_pose(u)[0]
        val = float(batch(pose[None])[0])
        return SingularitySearch(pose, abs(val), val, count[0], method, metric)
    raise InputError(f"find_singularity: method must be 'grid+local' or 'de', got {method!r}")


__all__ = ["SingularitySearch", "find_singularity"]
