"""Reference certification of the FAST tracking box with mpmath's interval arithmetic.

An independent oracle for the certified entries of ``parakin.papers.su2001``: it shares no
code with parakin's Rust interval type or its bisection. mpmath's ``iv`` context rounds
every operation outward (including sin, cos, sqrt), so the enclosures below are rigorous.

Per box X (depth-first bisection; split along the dimension whose half-width step changes
the preconditioned float Jacobian most):

* nonsingular: J(X) by the natural interval extension of the CONVENTIONS rows
  ``[u_i, (R b_i) x u_i]``; with ``C = J(c)^-1`` (numpy, at the centre),
  ``||I - C J(X)||_inf < 1`` (upper bound) proves every J in J(X) invertible.
* force_feasible (m = 6, constant wrench w = cabin weight at p): with ``C = J(c)^-T``,
  ``x~ = C w``, ``beta = ||I - C J(X)^T||_inf < 1`` and ``z = C (w - J(X)^T x~)``, every
  tension vector satisfies ``||f - x~||_inf <= ||z||_inf / (1 - beta)``; proved when the
  resulting lower bounds are >= 0 (f_min = 0, f_max = inf in the preset), after three
  Krawczyk steps ``X <- X ∩ (x~ + z + (I - C J^T)(X - x~))``.

The oracle only proves (it returns "proved" and the proved volume share when every box is
proved within its depth limit, "undecided" otherwise; it never looks for violations)."""

from __future__ import annotations

from functools import lru_cache

import mpmath
import numpy as np

from .cable_singularity import fast_geometry, fast_weight_wrench, fast_workspace_box
from .kinematics import cable_jacobian

iv = mpmath.iv


def _rot(a, b, g):
    ca, sa, cb, sb, cg, sg = iv.cos(a), iv.sin(a), iv.cos(b), iv.sin(b), iv.cos(g), iv.sin(g)
    return [[ca * cb, ca * sb * sg - sa * cg, ca * sb * cg + sa * sg],
            [sa * cb, sa * sb * sg + ca * cg, sa * sb * cg - ca * sg],
            [-sb, cb * sg, cb * cg]]


def _jac_box(base, platform, lo, hi):
    X = [iv.mpf([float(a), float(b)]) for a, b in zip(lo, hi)]
    R = _rot(X[3], X[4], X[5])
    rows = []
    for a, b in zip(base, platform):
        rb = [sum((R[i][j] * float(b[j]) for j in range(3)), iv.mpf(0)) for i in range(3)]
        l = [X[i] + rb[i] - float(a[i]) for i in range(3)]
        n = iv.sqrt(l[0] ** 2 + l[1] ** 2 + l[2] ** 2)
        u = [c / n for c in l]
        m = [rb[1] * u[2] - rb[2] * u[1], rb[2] * u[0] - rb[0] * u[2], rb[0] * u[1] - rb[1] * u[0]]
        rows.append(u + m)
    return rows  # 6 x 6 intervals


def _beta(C, A):
    """Upper bound of ||I - C A||_inf (C float 6 x 6, A interval 6 x 6) and I - C A."""
    G = [[(1 if i == j else 0) - sum((A[k][j] * float(C[i, k]) for k in range(6)), iv.mpf(0)) for j in range(6)]
         for i in range(6)]
    beta = max(float(sum((abs(g) for g in row), iv.mpf(0)).b) for row in G)
    return beta, G


def _force_proved(C, A, w, beta, G):
    xt = C @ w
    r = [float(w[i]) - sum((A[i][j] * float(xt[j]) for j in range(6)), iv.mpf(0)) for i in range(6)]
    z = [sum((r[k] * float(C[i, k]) for k in range(6)), iv.mpf(0)) for i in range(6)]
    zn = max(float(abs(v).b) for v in z)
    rad = float((iv.mpf(zn) / (1 - iv.mpf(beta))).b)
    x = [iv.mpf([float(xt[i]) - rad, float(xt[i]) + rad]) for i in range(6)]
    # Krawczyk steps X <- X ∩ (x~ + z + G (X - x~)): every solution in X stays in it
    for _ in range(3):
        d = [x[j] - float(xt[j]) for j in range(6)]
        k = [float(xt[i]) + z[i] + sum((G[i][j] * d[j] for j in range(6)), iv.mpf(0)) for i in range(6)]
        x = [iv.mpf([max(float(x[i].a), float(k[i].a)), min(float(x[i].b), float(k[i].b))]) for i in range(6)]
    return all(float(v.a) >= 0.0 for v in x)


def _box_test(base, platform, w, lo, hi, todo):
    """Which of ``todo`` ("nonsingular", "force_feasible") are proved on [lo, hi]."""
    c = 0.5 * (lo + hi)
    Jc = cable_jacobian(base, platform, c)
    J = _jac_box(base, platform, lo, hi)
    out = set()
    if "nonsingular" in todo and _beta(np.linalg.inv(Jc), J)[0] < 1.0:
        out.add("nonsingular")
    if "force_feasible" in todo:
        A = [[J[j][i] for j in range(6)] for i in range(6)]  # J^T
        C = np.linalg.inv(Jc.T)
        beta, G = _beta(C, A)
        if beta < 1.0 and _force_proved(C, A, w, beta, G):
            out.add("force_feasible")
    return out


def _split_dim(base, platform, lo, hi):
    """The dimension whose half-width step changes the preconditioned Jacobian most
    (float heuristic; dimensions of zero width never)."""
    c = 0.5 * (lo + hi)
    Jc = cable_jacobian(base, platform, c)
    C = np.linalg.inv(Jc)
    best, bd = -1.0, 0
    for d in range(6):
        if not hi[d] > lo[d]:
            continue
        p = c.copy()
        p[d] = hi[d]
        v = np.max(np.sum(np.abs(C @ (cable_jacobian(base, platform, p) - Jc)), axis=1))
        if v > best:
            best, bd = v, d
    return bd


@lru_cache(maxsize=1)
def certify_tracking_box(max_depth=16):
    """``{prop: {"verdict", "proved", "violated", "undecided", "witness"}}`` for
    "nonsingular" and "force_feasible" over ``fast_workspace_box("tracking")``."""
    base, platform = fast_geometry()
    w = fast_weight_wrench()
    lo0, hi0 = (np.asarray(v, dtype=float) for v in fast_workspace_box("tracking"))
    live = hi0 > lo0
    width0 = np.where(live, hi0 - lo0, 1.0)
    props = ("nonsingular", "force_feasible")
    proved = dict.fromkeys(props, 0.0)
    stack = [(lo0, hi0, 0, frozenset(props))]
    with mpmath.workdps(15):
        while stack:
            lo, hi, depth, todo = stack.pop()
            got = _box_test(base, platform, w, lo, hi, todo)
            vol = float(np.prod(np.where(live, (hi - lo) / width0, 1.0)))
            for p in got:
                proved[p] += vol
            todo = todo - got
            if not todo or depth >= max_depth:
                continue
            d = _split_dim(base, platform, lo, hi)
            mid = 0.5 * (lo[d] + hi[d])
            a_hi, b_lo = hi.copy(), lo.copy()
            a_hi[d] = mid
            b_lo[d] = mid
            stack += [(b_lo, hi, depth + 1, todo), (lo, a_hi, depth + 1, todo)]
    out = {}
    for p in props:
        done = abs(proved[p] - 1.0) < 1e-12
        out[p] = {"verdict": "proved" if done else "undecided", "undecided": 0.0 if done else 1.0 - proved[p],
                  "proved": 1.0 if done else proved[p], "violated": 0.0, "witness": None}
    return out


VALUES = {
    "Section 3.1: no kinematic singularity over the tracking box, certified "
    "(pk.certify 'nonsingular': verdict and volume shares proved/violated/undecided)":
        lambda: certify_tracking_box()["nonsingular"],
    "Section 3.2: force feasibility over the tracking box, certified (pk.certify "
    "'force_feasible', cabin weight: verdict and volume shares)":
        lambda: certify_tracking_box()["force_feasible"],
}

__all__ = ["certify_tracking_box", "VALUES"]
