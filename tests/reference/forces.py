"""Readable reference for cable-force feasibility and tension distribution.

This module is the ground truth the Rust port is checked against. Everything is plain
numpy (plus scipy's HiGHS LP for the LP-based distributions). Conventions are those of
``CONVENTIONS.md``; the derivation note is ``docs/derivations/forces.md``.

Statics convention
------------------
``J`` is the (m, 6) cable Jacobian of :func:`parakin.reference.kinematics.cable_jacobian`,
row i = ``[u_i^T, ((R b_i) x u_i)^T]`` with ``u_i`` the unit vector from the base anchor to
the platform anchor. Cable i pulls the platform with the force ``-f_i u_i`` (towards its
base anchor) applied at ``p + R b_i``. Static equilibrium of the platform under the cable
forces and the *applied external wrench* ``w = [F; M]`` (force, and moment about p; for
gravity ``F = (0, 0, -m g)``) is

    sum_i (-f_i u_i) + F = 0,   sum_i (R b_i) x (-f_i u_i) + M = 0
    <=>  J^T f = w                                              (Su et al. 2001, Eq. 45)

so ``w`` in ``J^T f = w`` is the applied load itself (gravity pointing down), *not* minus
it. The same equation follows from virtual work, Eqs. (42)-(44):
``F^T Pdot = f^T ldot = f^T J Pdot`` for every twist ``Pdot``.

Public functions
----------------
``nnls``                 Lawson-Hanson active-set non-negative least squares
``bvls``                 Stark-Parker bounded-variable least squares
``ldp``                  Lawson-Hanson least-distance programming (via ``nnls``)
``gravity_wrench``       applied wrench of a weight (about p)
``force_feasibility``    Su et al. Eq. 45 with f >= 0 (or bounds) and a residual verdict
``tension_distribution`` closed-form / improved closed-form (Pott) / exact QP / LP
``zonotope_facets``      available-wrench-set facets by hyperplane shifting
``capacity_margin``      signed clearance of a wrench box inside the available wrench set

``VALUES`` maps Su et al. (2001) statements (the ``item`` texts of
``parakin.papers.su2001``) to callables computing them here.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from .kinematics import cable_jacobian, rotation_zyx

#: standard gravity, m/s^2 (CONVENTIONS.md)
G0 = 9.80665
EPS = np.finfo(float).eps

#: default relative tolerance of the equilibrium residual (see ``force_feasibility``)
RTOL_RESIDUAL = 1e-9
#: condition number of J above which an m = 6 direct solve is called near-singular
COND_MAX = 1e10
#: relative threshold below which a generator subset / singular value counts as degenerate
RANK_RTOL = 1e-10

__all__ = [
    "G0",
    "NNLSResult",
    "nnls",
    "BVLSResult",
    "bvls",
    "LDPResult",
    "ldp",
    "gravity_wrench",
    "ForceFeasibility",
    "force_feasibility",
    "TensionDistribution",
    "tension_distribution",
    "zonotope_facets",
    "capacity_margin",
    "VALUES",
]


# ---------------------------------------------------------------------------------------
# small linear-algebra helpers
# ---------------------------------------------------------------------------------------


def _check_finite(**arrays):
    for name, a in arrays.items():
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name} must be finite (got NaN or inf)")


def _lstsq(A, b):
    """Minimum-norm least-squares solution of ``A x = b`` (SVD; works for 0 columns)."""
    if A.shape[1] == 0:
        return np.zeros(0)
    return np.linalg.lstsq(A, b, rcond=None)[0]


def _orth_residual(Q, a):
    """Component of ``a`` orthogonal to the columns of the orthonormal ``Q``."""
    if Q.shape[1] == 0:
        return a.copy()
    return a - Q @ (Q.T @ a)


def _dual_tolerance(A, b, x, m, n):
    """Scale-aware threshold for the dual vector ``w = A^T (b - A x)``.

    Rounding error in ``r = b - A x`` is about ``eps (|b| + sum_j |a_j| |x_j|)`` and in
    ``a_j^T r`` a further factor ``|a_j|``; ``10 max(m, n)`` is head-room. Invariant under
    scaling ``A`` or ``b``.
    """
    cn = np.linalg.norm(A, axis=0)
    amax = cn.max() if cn.size else 0.0
    mag = np.linalg.norm(b) + float(cn @ np.abs(x)) if cn.size else np.linalg.norm(b)
    return 10.0 * max(m, n) * EPS * amax * mag


# ---------------------------------------------------------------------------------------
# NNLS: Lawson & Hanson (1974), "Solving Least Squares Problems", Ch. 23, Algorithm NNLS
# ---------------------------------------------------------------------------------------


@dataclass
class NNLSResult:
    """Outcome of one NNLS solve.

    ``x`` solution (n,), ``rnorm`` = ``|A x - b|_2``, ``dual`` = ``A^T (b - A x)`` (the
    Lagrange multipliers of ``x >= 0``; ``<= tol`` at a KKT point), ``passive`` boolean
    mask of the final passive set P, ``iterations`` inner-loop passes (scipy counting),
    ``converged`` False only if the iteration cap was hit (the iterate is still >= 0).
    """

    x: np.ndarray
    rnorm: float
    dual: np.ndarray
    passive: np.ndarray
    iterations: int
    converged: bool
    tol: float


def _nnls_single(A, b, maxiter=None, tol=None):
    """Lawson-Hanson NNLS for one problem, step by step (LH 1974, Ch. 23.3).

    Steps (LH numbering in brackets):

    [1]  P = {}, Z = {0..n-1}, x = 0.
    [2]  dual w = A^T (b - A x).
    [3]  stop if Z is empty, |P| = min(m, n), or max_{j in Z} w_j <= tol.
    [4]  candidate t = argmax_{j in Z} w_j.
         Safeguards of the LH Fortran code (kept by scipy's C translation):
         (a) independence: reject t if the part of column a_t orthogonal to span(A_P) is
             <= 100 eps |a_t| (column numerically dependent on P);
         (b) ztest: solve the least-squares problem on P + {t}; reject t unless its
             coefficient z_t > 0 (otherwise rounding would make it leave at once).
         A rejected t gets w_t := 0 and the next largest dual is tried; if no candidate
         survives, stop (the dual is non-positive up to rounding).
    [5]  move t to P; z = argmin |A_P z_P - b| with z_Z = 0.
    [6]  if z_j > 0 for all j in P: x = z, go to [2].
    [7-11] else alpha = min_{j in P, z_j <= 0} x_j / (x_j - z_j); x += alpha (z - x);
         move to Z every j in P with x_j <= 0 (the arg-min index is set exactly to 0);
         go to [5].
    Each pass through [5]-[11] counts one iteration; the cap is ``maxiter`` (default
    3 n, as scipy). Reaching it returns the current (feasible) iterate with
    ``converged=False``.
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float)
    m, n = A.shape
    if maxiter is None:
        maxiter = 3 * n
    x = np.zeros(n)
    P = np.zeros(n, dtype=bool)
    it = 0
    converged = True
    colnorm = np.linalg.norm(A, axis=0)
    tol_used = 0.0
    while True:
        r = b - A @ x  # [2]
        w = A.T @ r
        tol_j = _dual_tolerance(A, b, x, m, n) if tol is None else float(tol)
        tol_used = max(tol_used, tol_j)
        if P.all() or P.sum() >= min(m, n):  # [3]
            break
        cand = (~P) & (w > tol_j)
        Q = np.linalg.qr(A[:, P])[0] if P.any() else np.zeros((m, 0))
        z = None
        while cand.any():  # [4] with safeguards
            t = int(np.argmax(np.where(cand, w, -np.inf)))
            a_perp = _orth_residual(Q, A[:, t])
            if np.linalg.norm(a_perp) <= 100.0 * EPS * colnorm[t]:
                cand[t] = False  # (a) dependent column
                continue
            trial = P.copy()
            trial[t] = True
            zt = np.zeros(n)
            zt[trial] = _lstsq(A[:, trial], b)
            if zt[t] <= 0.0:
                cand[t] = False  # (b) ztest failed
                continue
            z = zt
            break
        if z is None:
            break  # no admissible candidate: KKT up to rounding
        P[t] = True  # [5]
        while True:  # inner loop [5]-[11]
            it += 1
            if it > maxiter:
                converged = False
                break
            if np.all(z[P] > 0.0):  # [6]
                x = z
                break
            neg = P & (z <= 0.0)  # [7-11]
            ratios = np.full(n, np.inf)
            ratios[neg] = x[neg] / (x[neg] - z[neg])
            j_alpha = int(np.argmin(ratios))
            alpha = ratios[j_alpha]
            x = x + alpha * (z - x)
            x[j_alpha] = 0.0
            P &= x > 0.0
            x[~P] = 0.0
            z = np.zeros(n)
            z[P] = _lstsq(A[:, P], b)
        if not converged:
            break
    x[~P] = 0.0
    r = b - A @ x
    return NNLSResult(
        x=x,
        rnorm=float(np.linalg.norm(r)),
        dual=A.T @ r,
        passive=P.copy(),
        iterations=it,
        converged=converged,
        tol=tol_used,
    )


def nnls(A, b, *, maxiter=None, tol=None, full_output=False):
    """Non-negative least squares ``min |A x - b|_2  s.t.  x >= 0`` (Lawson-Hanson).

    ``A`` (..., m, n), ``b`` (..., m); leading axes are batch axes (broadcast). Returns
    ``(x, rnorm)`` like :func:`scipy.optimize.nnls`: ``x`` (..., n), ``rnorm`` (...).
    ``maxiter`` caps inner iterations per problem (default 3 n); ``tol`` overrides the
    scale-aware dual tolerance. If a problem hits the cap a ``RuntimeError`` is raised
    (as scipy does) unless ``full_output=True``, which returns an object array of
    :class:`NNLSResult` shaped like the batch (a single result for unbatched input).

    The solution ``x`` is unique when ``A`` has full column rank; the fitted vector
    ``A x`` and ``rnorm`` are always unique (projection of ``b`` on the cone of A).
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float)
    if A.ndim < 2 or b.ndim < 1 or A.shape[-2] != b.shape[-1]:
        raise ValueError(f"incompatible shapes A {A.shape}, b {b.shape}")
    _check_finite(A=A, b=b)
    batch = np.broadcast_shapes(A.shape[:-2], b.shape[:-1])
    m, n = A.shape[-2:]
    Ab = np.broadcast_to(A, batch + (m, n))
    bb = np.broadcast_to(b, batch + (m,))
    xs = np.zeros(batch + (n,))
    rn = np.zeros(batch)
    res = np.empty(batch, dtype=object)
    for idx in np.ndindex(*batch):
        out = _nnls_single(Ab[idx], bb[idx], maxiter=maxiter, tol=tol)
        if not out.converged and not full_output:
            raise RuntimeError("nnls: maximum number of iterations reached")
        xs[idx], rn[idx], res[idx] = out.x, out.rnorm, out
    if full_output:
        return res[()] if batch == () else res
    return (xs, float(rn)) if batch == () else (xs, rn)


# ---------------------------------------------------------------------------------------
# BVLS: Stark & Parker (1995), Computational Statistics 10, 129-141
# ---------------------------------------------------------------------------------------


@dataclass
class BVLSResult:
    """Outcome of one BVLS solve: ``x``, ``rnorm``, ``state`` (n,) with -1 at the lower
    bound, +1 at the upper bound, 0 free; ``dual`` = ``A^T (b - A x)``; ``iterations``;
    ``converged``."""

    x: np.ndarray
    rnorm: float
    state: np.ndarray
    dual: np.ndarray
    iterations: int
    converged: bool


def _bvls_single(A, b, lo, hi, maxiter=None, tol=None):
    """Stark-Parker BVLS for one problem (their steps in brackets).

    [1]  start: every variable at a finite bound (lower if finite, else upper); a
         variable with both bounds infinite starts free; fixed variables (lo = hi) stay
         bound. Free variables are solved for by least squares (they are unbounded, so
         the start is feasible).
    [2]  dual w = A^T (b - A x).
    [3]  KKT: stop if no bound variable can improve, i.e. w_j <= tol at a lower bound and
         w_j >= -tol at an upper bound.
    [4]  t = argmax of s_j w_j (s_j = +1 at lower, -1 at upper bound); free it.
         Safeguards as in NNLS: reject t if its column is numerically dependent on the
         free columns, or if the least-squares value z_t does not move into the interior
         (z_t <= lo_t when t came from its lower bound, z_t >= hi_t from its upper); a
         rejected t is skipped for this pass.
    [5]  z = argmin |A_F z - (b - A_B x_B)| over the free set F.
    [6]  if lo_j < z_j < hi_j for all j in F: x_F = z, go to [2].
    [7-11] else alpha = min over violating j of (bound_j - x_j) / (z_j - x_j),
         x_F += alpha (z - x_F), the arg-min variable is put exactly on its bound and any
         free variable at or beyond a bound joins that bound set; go to [5].
    One pass through [5]-[11] is one iteration; cap ``maxiter`` (default 10 n + 10).
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float)
    m, n = A.shape
    lo = np.broadcast_to(np.asarray(lo, dtype=float), (n,)).copy()
    hi = np.broadcast_to(np.asarray(hi, dtype=float), (n,)).copy()
    if np.any(lo > hi) or np.any(np.isnan(lo)) or np.any(np.isnan(hi)):
        raise ValueError("bvls: need lo <= hi")
    if maxiter is None:
        maxiter = 10 * n + 10
    colnorm = np.linalg.norm(A, axis=0)
    state = np.where(np.isfinite(lo), -1, np.where(np.isfinite(hi), 1, 0)).astype(int)
    x = np.where(state == -1, lo, np.where(state == 1, hi, 0.0))
    fixed = lo == hi

    def solve_free(F):
        rhs = b - A[:, ~F] @ x[~F]
        z = x.copy()
        z[F] = _lstsq(A[:, F], rhs)
        return z

    F = state == 0
    if F.any():
        x = solve_free(F)
    it = 0
    converged = True
    while True:
        r = b - A @ x  # [2]
        w = A.T @ r
        tol_j = _dual_tolerance(A, b, x, m, n) if tol is None else float(tol)
        F = state == 0
        score = np.where(state == -1, w, np.where(state == 1, -w, -np.inf))
        cand = (~F) & (~fixed) & (score > tol_j)  # [3]
        Q = np.linalg.qr(A[:, F])[0] if F.any() else np.zeros((m, 0))
        z = None
        while cand.any():  # [4]
            t = int(np.argmax(np.where(cand, score, -np.inf)))
            if np.linalg.norm(_orth_residual(Q, A[:, t])) <= 100.0 * EPS * colnorm[t]:
                cand[t] = False
                continue
            trial = F.copy()
            trial[t] = True
            zt = solve_free(trial)
            moves_in = zt[t] > lo[t] if state[t] == -1 else zt[t] < hi[t]
            if not moves_in:
                cand[t] = False
                continue
            z, F = zt, trial
            state[t] = 0
            break
        if z is None:
            break
        while True:  # [5]-[11]
            it += 1
            if it > maxiter:
                converged = False
                break
            below = F & (z <= lo)
            above = F & (z >= hi)
            if not (below.any() or above.any()):  # [6]
                x = z
                break
            ratios = np.full(n, np.inf)
            ratios[below] = (lo[below] - x[below]) / (z[below] - x[below])
            ratios[above] = (hi[above] - x[above]) / (z[above] - x[above])
            j = int(np.argmin(ratios))
            alpha = min(max(ratios[j], 0.0), 1.0)
            x = np.where(F, x + alpha * (z - x), x)
            x[j] = lo[j] if below[j] else hi[j]
            to_lo = F & (x <= lo)
            to_hi = F & (x >= hi)
            x[to_lo], state[to_lo] = lo[to_lo], -1
            x[to_hi], state[to_hi] = hi[to_hi], 1
            F = state == 0
            z = solve_free(F)
        if not converged:
            break
    r = b - A @ x
    return BVLSResult(x=x, rnorm=float(np.linalg.norm(r)), state=state.copy(), dual=A.T @ r,
                      iterations=it, converged=converged)


def bvls(A, b, lo, hi, *, maxiter=None, tol=None, full_output=False):
    """Bounded-variable least squares ``min |A x - b|_2  s.t.  lo <= x <= hi``
    (Stark & Parker 1995). Bounds may be +-inf; ``lo = 0, hi = inf`` is NNLS.

    ``A`` (..., m, n), ``b`` (..., m), ``lo``/``hi`` scalars or (..., n). Returns
    ``(x, rnorm)``; ``full_output=True`` returns :class:`BVLSResult` objects instead.
    Raises ``RuntimeError`` at the iteration cap unless ``full_output``.
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float)
    if A.ndim < 2 or b.ndim < 1 or A.shape[-2] != b.shape[-1]:
        raise ValueError(f"incompatible shapes A {A.shape}, b {b.shape}")
    _check_finite(A=A, b=b)
    m, n = A.shape[-2:]
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    batch = np.broadcast_shapes(A.shape[:-2], b.shape[:-1],
                                lo.shape[:-1] if lo.ndim else (), hi.shape[:-1] if hi.ndim else ())
    Ab = np.broadcast_to(A, batch + (m, n))
    bb = np.broadcast_to(b, batch + (m,))
    lb = np.broadcast_to(lo, batch + (n,))
    hb = np.broadcast_to(hi, batch + (n,))
    xs = np.zeros(batch + (n,))
    rn = np.zeros(batch)
    res = np.empty(batch, dtype=object)
    for idx in np.ndindex(*batch):
        out = _bvls_single(Ab[idx], bb[idx], lb[idx], hb[idx], maxiter=maxiter, tol=tol)
        if not out.converged and not full_output:
            raise RuntimeError("bvls: maximum number of iterations reached")
        xs[idx], rn[idx], res[idx] = out.x, out.rnorm, out
    if full_output:
        return res[()] if batch == () else res
    return (xs, float(rn)) if batch == () else (xs, rn)


# ---------------------------------------------------------------------------------------
# LDP: Lawson & Hanson (1974), Ch. 23.4 (least distance programming through NNLS)
# ---------------------------------------------------------------------------------------


@dataclass
class LDPResult:
    """``min |x|_2 s.t. G x >= h``: ``x`` (None if infeasible), ``feasible``,
    ``nnls_rnorm`` (the NNLS residual; 0 <=> infeasible, 1 <=> x = 0)."""

    x: np.ndarray | None
    feasible: bool
    nnls_rnorm: float


def ldp(G, h, *, tol=1e-10):
    """Least-distance programming ``min |x|_2  s.t.  G x >= h`` (Lawson-Hanson Ch. 23).

    Algorithm LDP: with ``E = [G^T; h^T]`` ((n+1) x k) and ``F = e_{n+1}``, solve the NNLS
    ``min |E u - F|, u >= 0`` and set ``r = E u - F``. If ``|r| = 0`` the constraints are
    inconsistent; otherwise ``x = -r[:n] / r[n]`` (and ``r[n] = -1/(1 + |x|^2)``).

    For a scale-free verdict the rows of ``G`` are normalised (``G_j x >= h_j`` has the
    same solution set after dividing by ``|G_j|``) and ``h`` is divided by ``max |h|``;
    the verdict "infeasible" is ``|r| <= tol`` in these units (``tol`` relative; default
    1e-10 resolves solutions up to ``|x| ~ 1e10 max|h|``). A zero row of ``G`` means the
    constraint ``0 >= h_j``: infeasible if ``h_j > 0`` (scaled), otherwise dropped.
    """
    G = np.asarray(G, dtype=float)
    h = np.asarray(h, dtype=float)
    k, n = G.shape
    keep = np.isfinite(h)  # h = -inf: always satisfied
    G, h = G[keep], h[keep]
    if h.size == 0 or np.all(h <= 0.0):
        return LDPResult(x=np.zeros(n), feasible=True, nnls_rnorm=1.0)
    gn = np.linalg.norm(G, axis=1)
    zero = gn <= RANK_RTOL * max(gn.max(), 1e-300)
    if np.any(h[zero] > 0.0):
        # 0 >= h_j > 0 is violated; report it unless h_j is rounding-level
        hz = h[zero]
        if np.any(hz > tol * np.max(np.abs(h[~zero]), initial=np.max(np.abs(hz)))):
            return LDPResult(x=None, feasible=False, nnls_rnorm=0.0)
    G, h, gn = G[~zero], h[~zero], gn[~zero]
    if h.size == 0 or np.all(h <= 0.0):
        return LDPResult(x=np.zeros(n), feasible=True, nnls_rnorm=1.0)
    Gs = G / gn[:, None]
    hs = h / gn
    s = np.max(np.abs(hs))
    hs = hs / s
    E = np.vstack([Gs.T, hs[None, :]])
    Fv = np.zeros(n + 1)
    Fv[n] = 1.0
    out = _nnls_single(E, Fv)
    r = E @ out.x - Fv
    rn = float(np.linalg.norm(r))
    if rn <= tol or -r[n] <= tol * tol:
        return LDPResult(x=None, feasible=False, nnls_rnorm=rn)
    return LDPResult(x=-r[:n] / r[n] * s, feasible=True, nnls_rnorm=rn)


# ---------------------------------------------------------------------------------------
# wrenches
# ---------------------------------------------------------------------------------------


def gravity_wrench(mass, com=(0.0, 0.0, 0.0), g=G0):
    """Applied wrench ``[F; M]`` of a weight, moment about p: ``F = (0, 0, -m g)``,
    ``M = c x F`` with ``c`` the centre of mass relative to p in the world frame.
    ``mass`` scalar or (...,), ``com`` (..., 3). Returns (..., 6)."""
    mass = np.asarray(mass, dtype=float)
    com = np.asarray(com, dtype=float)
    F = np.zeros(np.broadcast_shapes(mass.shape, com.shape[:-1]) + (3,))
    F[..., 2] = -mass * g
    return np.concatenate([F, np.cross(np.broadcast_to(com, F.shape), F)], axis=-1)


# ---------------------------------------------------------------------------------------
# force feasibility: Su et al. (2001) Sec. 3.2, Eqs. (41)-(45)
# ---------------------------------------------------------------------------------------


@dataclass
class ForceFeasibility:
    """Result of :func:`force_feasibility` (arrays shaped like the batch).

    ``tensions`` (..., m): the constrained least-squares tensions (NNLS for f >= 0, BVLS
    for finite upper bounds) - what MATLAB's ``nnls`` returns in Su et al.'s procedure;
    ``residual``: ``|J^T f - w|_2`` of those tensions; ``residual_tol``: the scale-aware
    threshold ``rtol (|w| + | |J^T| |f| |)``; ``feasible``: bool; ``status``: one of
    "feasible", "infeasible", "marginal" (within rounding of a bound: a cable at its
    limit, the force-singularity boundary), "singular" (m = 6 and cond(J) > cond_max:
    verdict from the residual only); ``exact``: True when the verdict is certain at
    double precision (see the note); ``method``: "direct" (m = 6), "nnls" or "bvls";
    ``cond``: 2-norm condition number of J; ``margin``: for m = 6 the distance of the
    unique solution from its bounds, ``min_i min(f_i - lo_i, hi_i - f_i)`` (N, negative =
    infeasible), NaN for m > 6; ``unconstrained``: ``J^{-T} w`` (m = 6) or the minimum-norm
    solution ``pinv(J^T) w`` (m > 6).
    """

    tensions: np.ndarray
    residual: np.ndarray
    residual_tol: np.ndarray
    feasible: np.ndarray
    status: np.ndarray
    exact: np.ndarray
    method: np.ndarray
    cond: np.ndarray
    margin: np.ndarray
    unconstrained: np.ndarray


def _bounds_arrays(bounds, m):
    if bounds is None:
        return np.zeros(m), np.full(m, np.inf)
    lo, hi = bounds
    lo = np.broadcast_to(np.asarray(lo, dtype=float), (m,)).copy()
    hi = np.broadcast_to(np.asarray(hi, dtype=float), (m,)).copy()
    if np.any(np.isnan(lo)) or np.any(np.isnan(hi)) or np.any(lo > hi):
        raise ValueError("need f_min <= f_max (no NaN)")
    if np.any(lo == np.inf) or np.any(hi == -np.inf):
        raise ValueError("need f_min < inf and f_max > -inf")
    return lo, hi


def _constrained_ls(AT, w, lo, hi):
    """Constrained least-squares tensions: NNLS if the upper bounds are infinite (after
    the shift f = lo + g), otherwise BVLS."""
    if np.all(np.isinf(hi)) and np.all(np.isfinite(lo)):
        g, _ = nnls(AT, w - AT @ lo)
        return lo + g, "nnls"
    f, _ = bvls(AT, w, lo, hi)
    return f, "bvls"


def _force_feasibility_single(J, w, lo, hi, rtol, cond_max):
    m = J.shape[0]
    AT = J.T
    sv = np.linalg.svd(J, compute_uv=False)
    cond = sv[0] / sv[-1] if sv[-1] > 0 else np.inf
    f, method = _constrained_ls(AT, w, lo, hi)
    res = float(np.linalg.norm(AT @ f - w))
    tol = rtol * (np.linalg.norm(w) + np.linalg.norm(np.abs(AT) @ np.abs(f)))
    unconstrained = np.linalg.lstsq(AT, w, rcond=None)[0]
    margin = np.nan
    if m == 6 and np.isfinite(cond) and cond <= cond_max:
        # unique solution f = J^{-T} w; its forward error is ~ cond * eps * |f|
        fu = np.linalg.solve(AT, w)
        unconstrained = fu
        margin = float(np.min(np.minimum(fu - lo, hi - fu)))
        tol_f = max(rtol, 10.0 * m * EPS * cond) * max(np.max(np.abs(fu)), 1e-300)
        if margin > tol_f:
            status, feasible, exact = "feasible", True, True
        elif margin < -tol_f:
            status, feasible, exact = "infeasible", False, True
        else:
            status, feasible, exact = "marginal", True, False
        method = "direct"
        # the constrained LS must agree with the direct verdict (checked in the tests)
    else:
        feasible = res <= tol
        if m == 6 or not (np.isfinite(cond) and cond <= cond_max):
            # near-singular J: the residual verdict depends on the tolerance
            status, exact = "singular", False
        elif feasible:
            status, exact = "feasible", True
        elif res <= 1e3 * tol:
            status, exact = "marginal", False
        else:
            status, exact = "infeasible", True
    return f, res, tol, feasible, status, exact, method, cond, margin, unconstrained


def force_feasibility(J, w, bounds=None, *, rtol=RTOL_RESIDUAL, cond_max=COND_MAX):
    """Can the cables hold the platform in static equilibrium? (Su et al. 2001, Eq. 45)

    Solve ``J^T f = w`` with ``f >= 0`` (``bounds=None``) or ``f_min <= f <= f_max``
    (``bounds=(f_min, f_max)``, scalars or (m,)), where ``w`` is the applied external wrench
    (``[0, 0, -m g, 0, 0, 0]`` for a weight at p, cf. Eq. 41 and :func:`gravity_wrench`).

    * m = 6 and ``cond(J) <= cond_max``: the solution is unique, ``f = J^{-T} w``; the
      verdict is the sign of ``margin`` compared with its forward-error bound
      ``max(rtol, 60 eps cond) |f|_inf`` - "exact" unless it falls inside (then
      "marginal": a cable tension is zero/at its limit within rounding, i.e. the pose is
      on the force-singularity boundary).
    * otherwise (m > 6, or m = 6 near-singular): constrained least squares (NNLS / BVLS)
      as in Su et al.'s text; since it "will still return a nonnegative vector" the
      residual decides: feasible iff ``|J^T f - w| <= rtol (|w| + | |J^T| |f| |)``.
      ``res`` within a factor 1e3 above the threshold is "marginal" (not exact).

    ``J`` (..., m, 6), ``w`` (..., 6) broadcast. Returns :class:`ForceFeasibility`.
    """
    J = np.asarray(J, dtype=float)
    w = np.asarray(w, dtype=float)
    _check_finite(J=J, w=w)
    m = J.shape[-2]
    lo, hi = _bounds_arrays(bounds, m)
    batch = np.broadcast_shapes(J.shape[:-2], w.shape[:-1])
    Jb = np.broadcast_to(J, batch + (m, 6))
    wb = np.broadcast_to(w, batch + (6,))
    out = {k: [] for k in ("f", "res", "tol", "feas", "status", "exact", "method", "cond",
                           "margin", "unc")}
    for idx in np.ndindex(*batch):
        vals = _force_feasibility_single(Jb[idx], wb[idx], lo, hi, rtol, cond_max)
        for k, v in zip(out, vals):
            out[k].append(v)

    def shape(k, tail=()):
        return np.array(out[k]).reshape(batch + tail)

    return ForceFeasibility(
        tensions=shape("f", (m,)), residual=shape("res"), residual_tol=shape("tol"),
        feasible=shape("feas").astype(bool), status=shape("status"),
        exact=shape("exact").astype(bool), method=shape("method"), cond=shape("cond"),
        margin=shape("margin"), unconstrained=shape("unc", (m,)))


# ---------------------------------------------------------------------------------------
# tension distribution for m > 6
# ---------------------------------------------------------------------------------------


@dataclass
class TensionDistribution:
    """Result of :func:`tension_distribution` (arrays shaped like the batch).

    ``tensions`` (..., m) (NaN where none was found); ``success``; ``status``: "optimal"
    (exact optimum of the method's objective), "feasible" (a feasible distribution, not
    proven optimal), "infeasible" (certified: no f within bounds satisfies J^T f = w),
    "not-found" (heuristic failed - no proof of infeasibility); ``label``: "exact" or
    "heuristic"; ``method``: the method that produced the result; ``dropped``: number of
    cables the improved closed form fixed at a bound; ``residual``: ``|J^T f - w|``.
    """

    tensions: np.ndarray
    success: np.ndarray
    status: np.ndarray
    label: np.ndarray
    method: np.ndarray
    dropped: np.ndarray
    residual: np.ndarray


def _closed_form(AT, w, lo, hi, fm, improved, rtol):
    """Closed form (Pott, Bruckmann, Mikelsons 2009) and its improved iteration (Pott
    2014). In parakin's convention ``A^T f = w`` (Pott writes ``A^T f + w = 0``):

        f = f_m + pinv(A^T) (w - A^T f_m),   f_m = (f_min + f_max) / 2,

    the minimiser of ``|f - f_m|_2`` on ``A^T f = w``. Improved: while some tension violates
    its bounds, fix the most violating cable (largest ``lo_i - f_i`` or ``f_i - hi_i``) at
    the violated bound, move its contribution to the right-hand side and recompute with
    the remaining cables; give up when fewer than ``rank`` (= 6) cables remain free.
    """
    n, m = AT.shape
    scale = max(np.max(np.abs(np.r_[lo, hi, fm])), 1e-300)
    tol_f = rtol * scale
    free = np.ones(m, dtype=bool)
    f = fm.copy()
    dropped = 0
    rank = np.linalg.matrix_rank(AT)
    while True:
        rhs = w - AT[:, ~free] @ f[~free] - AT[:, free] @ fm[free]
        f[free] = fm[free] + _lstsq(AT[:, free], rhs)
        res = float(np.linalg.norm(AT @ f - w))
        res_ok = res <= rtol * (np.linalg.norm(w) + np.linalg.norm(np.abs(AT) @ np.abs(f)))
        v_lo = lo - f
        v_hi = f - hi
        viol = np.maximum(v_lo, v_hi)
        viol[~free] = -np.inf
        if res_ok and np.all(viol <= tol_f):
            f = np.clip(f, lo, hi)
            return f, True, dropped, res
        if not improved or not res_ok:
            return f, False, dropped, res
        i = int(np.argmax(viol))
        f[i] = lo[i] if v_lo[i] >= v_hi[i] else hi[i]
        free[i] = False
        dropped += 1
        if free.sum() < rank or np.linalg.matrix_rank(AT[:, free]) < rank:
            return f, False, dropped, res


def _qp_min_deviation(AT, w, lo, hi, fm, rtol):
    """Exact ``min |f - f_m|_2  s.t.  A^T f = w,  lo <= f <= hi`` via LDP (Lawson-Hanson).

    ``f0 = f_m + pinv(A^T)(w - A^T f_m)`` (closed form, f0 - f_m is orthogonal to the null
    space), ``f = f0 + N lam`` with N an orthonormal null-space basis of A^T, so that
    ``|f - f_m|^2 = |f0 - f_m|^2 + |lam|^2`` and the bounds read
    ``[N; -N] lam >= [lo - f0; f0 - hi]``: an LDP problem in lam.
    """
    n, m = AT.shape
    f0 = fm + _lstsq(AT, w - AT @ fm)
    res = float(np.linalg.norm(AT @ f0 - w))
    if res > rtol * (np.linalg.norm(w) + np.linalg.norm(np.abs(AT) @ np.abs(f0))):
        return None, res  # w outside the range of J^T: no solution at all
    U, s, Vt = np.linalg.svd(AT)
    rank = int(np.sum(s > RANK_RTOL * s[0])) if s.size and s[0] > 0 else 0
    N = Vt[rank:].T  # (m, m - rank)
    G = np.vstack([N, -N])
    h = np.r_[lo - f0, f0 - hi]
    out = ldp(G, h)
    if not out.feasible:
        return None, res
    f = f0 + N @ out.x
    return f, float(np.linalg.norm(AT @ f - w))


def _lp(AT, w, lo, hi, objective):
    """HiGHS LP: "lp-sum" ``min sum f``; "lp-max" ``min t s.t. f_i <= t``.
    Equality rows are scaled to unit norm and forces to O(1) (HiGHS tolerances are
    absolute, ~1e-7)."""
    from scipy.optimize import linprog

    n, m = AT.shape
    rn = np.linalg.norm(AT, axis=1)
    rn[rn == 0] = 1.0
    Aeq = AT / rn[:, None]
    fin = np.r_[np.abs(lo[np.isfinite(lo)]), np.abs(hi[np.isfinite(hi)])]
    s = max(np.max(np.abs(w / rn)) if w.size else 0.0, np.max(fin) if fin.size else 0.0, 1e-300)
    beq = w / rn / s
    blo, bhi = lo / s, hi / s
    bnds = [(None if np.isinf(a) else a, None if np.isinf(b_) else b_) for a, b_ in zip(blo, bhi)]
    if objective == "lp-sum":
        r = linprog(np.ones(m), A_eq=Aeq, b_eq=beq, bounds=bnds, method="highs")
        x = r.x
    else:
        c = np.r_[np.zeros(m), 1.0]
        Aub = np.hstack([np.eye(m), -np.ones((m, 1))])
        r = linprog(c, A_ub=Aub, b_ub=np.zeros(m), A_eq=np.hstack([Aeq, np.zeros((n, 1))]),
                    b_eq=beq, bounds=bnds + [(None, None)], method="highs")
        x = None if r.x is None else r.x[:m]
    if r.status == 0:
        return x * s, "optimal"
    if r.status == 2:
        return None, "infeasible"
    return None, "not-found"  # unbounded / numerical trouble: reported, not hidden


_METHODS = ("closed-form", "improved", "qp", "lp-sum", "lp-max", "auto")


def _tension_single(J, w, lo, hi, method, fallback, rtol):
    AT = J.T
    m = AT.shape[1]
    nan = np.full(m, np.nan)
    needs_fm = method in ("closed-form", "improved", "qp", "auto") or fallback == "qp"
    fm = 0.5 * (lo + hi) if needs_fm else None
    if needs_fm and not np.all(np.isfinite(fm)):
        raise ValueError(f"method {method!r} needs finite f_min and f_max")

    def resid(f):
        return float(np.linalg.norm(AT @ f - w)) if f is not None else np.nan

    if method in ("closed-form", "improved", "auto"):
        f, ok, dropped, res = _closed_form(AT, w, lo, hi, fm, method != "closed-form", rtol)
        if ok:
            # no drop: f minimises |f - f_m| on J^T f = w and satisfies the bounds, hence
            # it is the exact bounded optimum; after drops it is merely feasible.
            label = "exact" if dropped == 0 else "heuristic"
            status = "optimal" if dropped == 0 else "feasible"
            name = "closed-form" if dropped == 0 else "improved"
            return f, True, status, label, name, dropped, res
        if method != "auto" or fallback is None:
            return nan, False, "not-found", "heuristic", method, dropped, res
        method = fallback
    else:
        dropped = 0
    if method == "qp":
        f, res = _qp_min_deviation(AT, w, lo, hi, fm, rtol)
        if f is None:
            return nan, False, "infeasible", "exact", "qp", dropped, res
        return np.clip(f, lo, hi), True, "optimal", "exact", "qp", dropped, resid(f)
    if method in ("lp-sum", "lp-max"):
        f, status = _lp(AT, w, lo, hi, method)
        if f is None:
            label = "exact" if status == "infeasible" else "heuristic"
            return nan, False, status, label, method, dropped, np.nan
        f = np.clip(f, lo, hi)
        return f, True, "optimal", "exact", method, dropped, resid(f)
    raise ValueError(f"unknown method {method!r}; choose from {_METHODS}")


def tension_distribution(J, w, f_min, f_max, *, method="auto", fallback="qp",
                         rtol=RTOL_RESIDUAL):
    """Cable tensions ``f`` with ``J^T f = w`` and ``f_min <= f <= f_max`` for m >= 6.

    Methods:

    * ``"closed-form"`` - Pott, Bruckmann & Mikelsons (2009): ``f = f_m + pinv(J^T)(w -
      J^T f_m)``, ``f_m = (f_min + f_max)/2``. When it lies within the bounds it is the
      *exact* minimiser of ``|f - f_m|_2`` (label "exact"); otherwise "not-found".
    * ``"improved"`` - Pott (2014), improved closed form: fix the most violating cable at
      its violated bound, remove it, repeat while >= 6 cables remain. Feasible results
      after at least one fix are labelled "heuristic" (feasible, not optimal); a failure
      proves nothing ("not-found").
    * ``"qp"`` - exact ``min |f - f_m|_2`` with the bounds (null-space + LDP through NNLS);
      certifies infeasibility. Needs finite bounds.
    * ``"lp-sum"`` / ``"lp-max"`` - HiGHS LP minimising ``sum f`` / ``max f``; exact
      (certified infeasible or optimal). ``f_max`` may be infinite.
    * ``"auto"`` (default) - ``"improved"``, then ``fallback`` (``"qp"``, ``"lp-sum"``,
      ``"lp-max"`` or None) when it finds nothing.

    ``J`` (..., m, 6), ``w`` (..., 6), bounds scalars or (m,). Returns
    :class:`TensionDistribution`.
    """
    J = np.asarray(J, dtype=float)
    w = np.asarray(w, dtype=float)
    _check_finite(J=J, w=w)
    m = J.shape[-2]
    lo, hi = _bounds_arrays((f_min, f_max), m)
    if method not in _METHODS:
        raise ValueError(f"unknown method {method!r}; choose from {_METHODS}")
    batch = np.broadcast_shapes(J.shape[:-2], w.shape[:-1])
    Jb = np.broadcast_to(J, batch + (m, 6))
    wb = np.broadcast_to(w, batch + (6,))
    cols = [[] for _ in range(7)]
    for idx in np.ndindex(*batch):
        vals = _tension_single(Jb[idx], wb[idx], lo, hi, method, fallback, rtol)
        for c, v in zip(cols, vals):
            c.append(v)
    arr = [np.array(c).reshape(batch + ((m,) if k == 0 else ())) for k, c in enumerate(cols)]
    return TensionDistribution(tensions=arr[0], success=arr[1].astype(bool), status=arr[2],
                               label=arr[3], method=arr[4], dropped=arr[5].astype(int),
                               residual=arr[6].astype(float))


# ---------------------------------------------------------------------------------------
# available wrench set and capacity margin (hyperplane shifting)
# ---------------------------------------------------------------------------------------


def _generalized_cross(M):
    """Normal of the hyperplane spanned by the n-1 columns of M (..., n, n-1):
    ``e_k = (-1)^k det(M without row k)`` (cofactor expansion)."""
    n = M.shape[-2]
    comps = []
    for k in range(n):
        minor = np.delete(M, k, axis=-2)
        comps.append((-1.0) ** k * np.linalg.det(minor))
    return np.stack(comps, axis=-1)


def zonotope_facets(J, f_min, f_max, *, weights=None, rank_rtol=RANK_RTOL):
    """Facets of the available wrench set ``{J^T f : f_min <= f <= f_max}`` by hyperplane
    shifting (Bouchard, Gosselin & Moore 2010; Gouttefarde & Krut 2010).

    The set is the zonotope ``c + sum_i [-1, 1] d_i a_i`` with ``a_i`` the rows of J,
    ``c = J^T (f_min + f_max)/2``, ``d_i = (f_max,i - f_min,i)/2``. For every subset S of
    5 generators spanning a hyperplane, its unit normal e (generalised cross product)
    gives the two facets ``+-e^T (w - c) <= h_S``, ``h_S = sum_{i not in S} d_i |e^T a_i|``.
    Subsets with ``|e| <= rank_rtol prod_j |a_j|`` (dependent generators) are skipped. If
    ``rank(J) < 6`` the left-null directions of J^T are added with ``h = 0`` (flat set).

    ``weights`` (6,): optional metric, the set is mapped by ``diag(weights)`` first
    (forces and moments have different units). ``J`` (..., m, 6); returns
    ``(normals (..., K, 6), half_widths (..., K), center (..., 6), valid (..., K))`` with
    one row per subset (only ``+e`` stored; the facet pair is ``|e^T (w - c)| <= h``).
    Invalid rows have ``valid = False`` (normals zero, h = inf).
    """
    J = np.asarray(J, dtype=float)
    _check_finite(J=J)
    m = J.shape[-2]
    lo = np.broadcast_to(np.asarray(f_min, dtype=float), J.shape[:-2] + (m,))
    hi = np.broadcast_to(np.asarray(f_max, dtype=float), J.shape[:-2] + (m,))
    if np.any(~np.isfinite(lo)) or np.any(~np.isfinite(hi)) or np.any(lo > hi):
        raise ValueError("capacity margin needs finite tension bounds f_min <= f_max")
    A = J if weights is None else J * np.asarray(weights, dtype=float)  # rows W a_i
    d = 0.5 * (hi - lo)
    c = np.einsum("...ij,...i->...j", A, 0.5 * (lo + hi))
    combos = np.array(list(combinations(range(m), 5)), dtype=int).reshape(-1, 5)
    if combos.shape[0]:
        M = np.swapaxes(A[..., combos, :], -1, -2)  # (..., K, 6, 5)
        e = _generalized_cross(M)  # (..., K, 6)
        en = np.linalg.norm(e, axis=-1)
        gn = np.prod(np.linalg.norm(A[..., combos, :], axis=-1), axis=-1)
        valid = en > rank_rtol * gn
        e = np.where(valid[..., None], e / np.where(valid, en, 1.0)[..., None], 0.0)
        h = np.einsum("...i,...ki->...k", d, np.abs(np.einsum("...kj,...ij->...ki", e, A)))
        h = np.where(valid, h, np.inf)
    else:
        e = np.zeros(A.shape[:-2] + (0, 6))
        h = np.zeros(A.shape[:-2] + (0,))
        valid = np.zeros(A.shape[:-2] + (0,), dtype=bool)
    # left-null directions of J^T (flat set): |e^T (w - c)| <= 0
    U, s, _ = np.linalg.svd(np.swapaxes(A, -1, -2))  # (..., 6, 6), (..., min)
    smax = s[..., :1] if s.shape[-1] else np.zeros(A.shape[:-2] + (1,))
    s_full = np.zeros(A.shape[:-2] + (6,))
    s_full[..., : s.shape[-1]] = s
    null = s_full <= rank_rtol * smax  # (..., 6)
    e_null = np.swapaxes(U, -1, -2)  # rows = left singular vectors
    e = np.concatenate([e, np.where(null[..., None], e_null, 0.0)], axis=-2)
    h = np.concatenate([h, np.where(null, 0.0, np.inf)], axis=-1)
    valid = np.concatenate([valid, null], axis=-1)
    return e, h, c, valid


def capacity_margin(J, f_min, f_max, w_box_lo, w_box_hi, *, weights=None,
                    return_details=False):
    """Capacity margin (Guay, Cardou, Cruz-Ruiz & Caro 2014; hyperplane shifting,
    Gouttefarde et al. 2011): the signed clearance of the required wrench box
    ``[w_box_lo, w_box_hi]`` inside the available wrench zonotope of
    :func:`zonotope_facets`:

        s = min_S ( h_S - |e_S^T (c - w_mid)| - sum_k |e_S,k| rho_k ),

    ``w_mid``/``rho`` the box centre/half-sides (after ``weights``). ``s > 0``: every
    wrench of the box is feasible and ``s`` is the Euclidean distance from the box to the
    boundary of the set (for a box inside a polytope the minimum over facet hyperplanes is
    exact); ``s < 0``: some wrench of the box is infeasible and ``-s`` is the largest
    violation of a facet inequality (a lower bound of the Euclidean distance from the
    farthest box vertex to the set). ``rank(J) < 6`` gives ``s <= 0``.

    ``J`` (..., m, 6); bounds scalars or (..., m); boxes (..., 6). Returns ``s`` (...) or,
    with ``return_details``, ``(s, dict(normals, half_widths, center, valid, slack))``.
    """
    e, h, c, valid = zonotope_facets(J, f_min, f_max, weights=weights)
    lo = np.asarray(w_box_lo, dtype=float)
    hi = np.asarray(w_box_hi, dtype=float)
    if weights is not None:
        W = np.asarray(weights, dtype=float)
        lo, hi = lo * W, hi * W
        lo, hi = np.minimum(lo, hi), np.maximum(lo, hi)
    _check_finite(w_box_lo=lo, w_box_hi=hi)
    if np.any(lo > hi):
        raise ValueError("need w_box_lo <= w_box_hi")
    mid = 0.5 * (lo + hi)
    rho = 0.5 * (hi - lo)
    dc = np.einsum("...kj,...j->...k", e, c - mid)
    spread = np.einsum("...kj,...j->...k", np.abs(e), rho)
    slack = np.where(valid, h - np.abs(dc) - spread, np.inf)
    s = np.min(slack, axis=-1)
    if return_details:
        return s, dict(normals=e, half_widths=h, center=c, valid=valid, slack=slack)
    return s


# ---------------------------------------------------------------------------------------
# Su et al. (2001) FAST preset, private: only for VALUES. The public preset is
# CableRobot.fast_2001() (CONVENTIONS.md); the tests rebuild it independently.
# ---------------------------------------------------------------------------------------

_FAST_MASS = 20000.0  # kg (20 t)
_FAST_P0 = np.array([0.0, 0.0, -150.0])  # m (h0 = 15000 cm)
_FAST_RATE = 0.00075  # rad/s
_FAST_VEL = np.array([0.01, -0.01, -0.005])  # m/s in parakin's frame


def _fast_geometry():
    """Base anchors (6, 3) and cabin anchors (6, 3) of the FAST preset (CONVENTIONS.md:
    a = 25000 cm, b = 300 cm, splay 20 deg, pairs 120 deg apart; assumed layout)."""
    base_deg = np.array([-10.0, 10.0, 110.0, 130.0, 230.0, 250.0])
    cabin_deg = base_deg + np.array([-40.0, 40.0, -40.0, 40.0, -40.0, 40.0])
    tb, tc = np.deg2rad(base_deg), np.deg2rad(cabin_deg)
    base = np.c_[250.0 * np.cos(tb), 250.0 * np.sin(tb), np.zeros(6)]
    cabin = np.c_[3.0 * np.cos(tc), 3.0 * np.sin(tc), np.zeros(6)]
    return base, cabin


def _fast_pose(t):
    """Trajectory of CONVENTIONS.md: ``T Rzyx(a, a, a) T`` with ``T = diag(1, -1, -1)``
    equals ``Rz(-a) Ry(-a) Rx(a)`` (T is a half-turn about x), a = 0.00075 t."""
    t = np.asarray(t, dtype=float)
    a = _FAST_RATE * t
    p = _FAST_P0 + t[..., None] * _FAST_VEL
    return np.concatenate([p, np.stack([-a, -a, a], axis=-1)], axis=-1)


def _fast_tensions(t):
    """Unique cable tensions J^{-T} w along the trajectory, (..., 6) in N."""
    base, cabin = _fast_geometry()
    J = cable_jacobian(base, cabin, _fast_pose(t))
    return np.linalg.solve(np.swapaxes(J, -1, -2), gravity_wrench(_FAST_MASS))


def _fast_loss_time(t_hi=3000.0):
    """First time (s) at which a tension of the extended trajectory reaches zero."""
    from scipy.optimize import brentq

    ts = np.linspace(0.0, t_hi, 3001)
    fmin = _fast_tensions(ts).min(axis=-1)
    k = int(np.argmax(fmin < 0))
    if fmin[k] >= 0:
        return np.inf
    return brentq(lambda t: _fast_tensions(np.array(t)).min(), ts[k - 1], ts[k], xtol=1e-9)


def _fast_trajectory_summary():
    ts = np.linspace(0.0, 200.0, 201)
    base, cabin = _fast_geometry()
    res = force_feasibility(cable_jacobian(base, cabin, _fast_pose(ts)),
                            gravity_wrench(_FAST_MASS))
    return dict(all_feasible=bool(res.feasible.all()),
                all_exact=bool(res.exact.all()),
                min_tension_N=float(res.tensions.min()),
                max_cond=float(res.cond.max()))


def _eq45_physical_check():
    """Max |J^T f - (sum of -f_i u_i, sum (R b_i) x (-f_i u_i)) - ... |: compare Eq. 45 with
    the cable forces summed directly from the anchor geometry at a trajectory pose."""
    base, cabin = _fast_geometry()
    pose = _fast_pose(np.array(120.0))
    f = _fast_tensions(np.array(120.0))
    R = rotation_zyx(*pose[3:])
    rb = cabin @ R.T
    l = pose[:3] + rb - base
    u = l / np.linalg.norm(l, axis=1)[:, None]
    Fc = -(f[:, None] * u).sum(axis=0)
    Mc = np.cross(rb, -(f[:, None] * u)).sum(axis=0)
    w = gravity_wrench(_FAST_MASS)
    return float(np.max(np.abs(np.r_[Fc, Mc] + w)) / np.linalg.norm(w))


VALUES = {
    "Eq. (41): external wrench of the 20 t cabin, F = [0, 0, 1.96e5, 0, 0, 0] N": lambda: float(-gravity_wrench(_FAST_MASS)[2]),
    "Eq. (45): J^T f = F with f >= 0 (virtual work, Eqs. 42-44); computed: "
        "relative mismatch between J^T f = w and the directly summed cable wrench "
        "(-f_i u_i at p + R b_i) plus the weight, at t = 120 s": _eq45_physical_check,
    "Sec. 3.2: no force singularity (NNLS residual zero, tensions positive) along "
        "the example trajectory; computed: min tension (N) over t in [0, 200 s]": lambda: _fast_trajectory_summary()["min_tension_N"],
    "Sec. 3.2: the force singularity 'does not appear to happen' - where the "
        "extended example trajectory loses feasibility (s)": _fast_loss_time,
    "Sec. 3.2: no force singularity 'in the whole six-dimensional workspace'": lambda: None,
}
