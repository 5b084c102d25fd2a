"""Independent oracle for the sag-aware statics of a cable robot (numpy/scipy only,
nothing of parakin).

Each cable hangs in the vertical plane through its anchors as the catenary
``z(x) = k (cosh((x − x0)/k) − cosh(x0/k))``, ``k = H/q``, through the base anchor (0, 0)
and the platform anchor (s, h); the vertex offset is found by ``scipy.optimize.brentq``
on ``2 k sinh(s/2k) sinh(y) = h`` (``y = (s − 2 x0)/(2k)``). The elastic
(Irvine) cable with horizontal tension H solves its end-point equations for (V, L0) with
``scipy.optimize.fsolve``. Force on the platform ``f = −H e + V ẑ``, ``V = −H z'(s)``.

The platform problem (conventions of CONVENTIONS.md: applied wrench ``w`` about p balances
as ``Σ T_i [d_i; r_i × d_i] = w``, ``d_i`` the unit tangent at the platform, pointing from
the cable towards the platform) is solved by the fixed point "tensions → shapes → structure
matrix → tensions" with the tensions of each step from ``scipy.optimize.linprog`` /
``scipy.optimize.minimize`` (feasibility, least deviation from the mid-range) or the
least-squares minimum-distance solution (capacity-margin operating point); the margin of the
converged zonotope comes from ``reference.forces.capacity_margin`` (an oracle, too).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq, fsolve, linprog, minimize

from . import forces as ref_forces

U_MAX = 1.0  # taut branch: q s / (2 H) <= U_MAX (the documented model limit)


def rot_zyx(a, b, c):
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    rz = np.array([[ca, -sa, 0], [sa, ca, 0], [0, 0, 1]])
    ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    rx = np.array([[1, 0, 0], [0, cc, -sc], [0, sc, cc]])
    return rz @ ry @ rx


def catenary_end(s, h, H, q):
    """Inextensible catenary through (0, 0) and (s, h) with horizontal tension H, weight q
    per length: returns (V_platform, V_base, length) (vertical forces + up)."""
    if q == 0.0:
        c = np.hypot(s, h)
        return -H * h / s, H * h / s, c
    k = H / q
    # through both ends: k (cosh A − cosh B) = 2 k sinh(s/2k) sinh(y) = h with
    # A = (s − x0)/k = y + s/(2k), B = −x0/k = y − s/(2k); solved for y by brentq
    c = 2 * k * np.sinh(s / (2 * k))
    ylim = np.arcsinh(abs(h) / c) + 1.0
    y = brentq(lambda y: c * np.sinh(y) - h, -ylim, ylim, xtol=1e-15, rtol=1e-15, maxiter=500)
    slope_p = np.sinh(y + s / (2 * k))
    slope_b = np.sinh(y - s / (2 * k))
    length = c * np.cosh(y)
    return -H * slope_p, H * slope_b, length


def elastic_end(s, h, H, q, EA):
    """Irvine elastic catenary with horizontal tension H ending at (s, h): (V, V_base, L0),
    V the vertical force on the platform (+ up), L0 the unstretched length."""
    v0, _, L = catenary_end(s, h, H, q)

    def endpoint(x):
        V, L0 = x
        # Lagrangian coordinate p from the platform end: vertical force in the cable
        # element (on the platform side) is V + q p; platform at p = 0, base at p = L0
        a, b = V / H, (V + q * L0) / H
        xs = H * L0 / EA + H / q * (np.arcsinh(b) - np.arcsinh(a))
        zs = -(V * L0 + q * L0 ** 2 / 2) / EA + H / q * (np.sqrt(1 + a * a) - np.sqrt(1 + b * b))
        return [xs - s, zs - h]

    sol, info, ier, _ = fsolve(endpoint, [v0, L / (1 + np.hypot(H, v0) / EA)], full_output=True, xtol=1e-13)
    if ier != 1:
        raise RuntimeError("elastic end: fsolve failed")
    V, L0 = sol
    return V, -V - q * L0, L0


def _geometry(base, platform, pose):
    R = rot_zyx(*pose[3:])
    rb = platform @ R.T
    l = pose[:3] + rb - base
    return R, rb, l


def shapes(base, platform, q, EA, pose, H, model):
    """Structure-matrix rows W (m, 6), platform and base tensions for horizontal tensions H."""
    _, rb, l = _geometry(base, platform, pose)
    m = len(base)
    W = np.zeros((m, 6))
    tp, tb = np.zeros(m), np.zeros(m)
    for i in range(m):
        s = np.hypot(l[i, 0], l[i, 1])
        h = l[i, 2]
        e = np.array([l[i, 0] / s, l[i, 1] / s, 0.0])
        if model == "elastic":
            V, Vb, _ = elastic_end(s, h, H[i], q[i], EA[i])
        else:
            V, Vb, _ = catenary_end(s, h, H[i], q[i])
        tp[i], tb[i] = np.hypot(H[i], V), np.hypot(H[i], Vb)
        d = (H[i] * e - np.array([0.0, 0.0, V])) / tp[i]
        W[i, :3] = d
        W[i, 3:] = np.cross(rb[i], d)
    return W, tp, tb


def floors(base, platform, q, EA, pose, model):
    """Taut-branch floor H_f = q s/(2 U_MAX) and the platform tension there."""
    _, _, l = _geometry(base, platform, pose)
    s = np.hypot(l[:, 0], l[:, 1])
    hf = q * s / (2 * U_MAX)
    tf = np.zeros(len(base))
    for i in range(len(base)):
        if hf[i] > 0:
            V = (elastic_end(s[i], l[i, 2], hf[i], q[i], EA[i])[0] if model == "elastic"
                 else catenary_end(s[i], l[i, 2], hf[i], q[i])[0])
            tf[i] = np.hypot(hf[i], V)
    return hf, tf


def effective_bounds(tp, tb, f_min, f_max, tfloor):
    d = tb - tp
    lo = np.maximum(f_min - np.minimum(d, 0), tfloor)
    hi = f_max - np.maximum(d, 0)
    return lo, hi


def _step_lp(W, w, lo, hi):
    """Feasible tensions closest (1-norm) to the mid-range by linprog; None if infeasible."""
    m = W.shape[0]
    tm = 0.5 * (lo + np.where(np.isfinite(hi), hi, lo + 1.0))
    # variables t (m), e (m) >= |t − tm|
    c = np.concatenate([np.zeros(m), np.ones(m)])
    A_ub = np.block([[np.eye(m), -np.eye(m)], [-np.eye(m), -np.eye(m)]])
    b_ub = np.concatenate([tm, -tm])
    A_eq = np.hstack([W.T, np.zeros((6, m))])
    bnds = [(lo[i], hi[i] if np.isfinite(hi[i]) else None) for i in range(m)] + [(0, None)] * m
    r = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=w, bounds=bnds, method="highs")
    return r.x[:m] if r.status == 0 else None


def _step_qp(W, w, lo, hi):
    """``min ‖t − t_m‖₂`` with ``Wᵀ t = w``, ``lo ≤ t ≤ hi`` by SLSQP (finite bounds)."""
    tm = 0.5 * (lo + hi)
    start = _step_lp(W, w, lo, hi)
    if start is None:
        return None
    sc = max(np.abs(tm).max(), 1.0)
    r = minimize(lambda t: 0.5 * np.sum((t - tm / sc) ** 2), start / sc, jac=lambda t: t - tm / sc,
                 constraints=[{"type": "eq", "fun": lambda t: W.T @ t - w / sc, "jac": lambda t: W.T}],
                 bounds=list(zip(lo / sc, hi / sc)), method="SLSQP", options={"ftol": 1e-16, "maxiter": 500})
    x = r.x * sc
    ok = (np.linalg.norm(W.T @ x - w) <= 1e-8 * max(np.linalg.norm(w), sc)
          and np.all(x >= lo - 1e-8 * sc) and np.all(x <= hi + 1e-8 * sc))
    return x if (r.success or ok) else start


def _step_min_distance(W, w, lo, hi):
    tm = np.where(np.isfinite(hi), 0.5 * (lo + hi), lo)
    dt, *_ = np.linalg.lstsq(W.T, w - W.T @ tm, rcond=None)
    return tm + dt


def solve(base, platform, q, pose, w, f_min, f_max, *, model="catenary", EA=None, step="lp", tol=1e-11,
          max_iter=500, omega=None):
    """Fixed point of the sag-aware statics: returns dict(t, H, W, lo, hi, tp, tb, feasible,
    converged). ``step``: "lp" (feasibility), "qp" (least deviation), "min-distance".
    ``omega``: under-relaxation ``H ← H + ω (g(H) − H)``; None: the plain map, and if that
    does not converge (it oscillates where the fixed point repels), ω = 0.2."""
    if omega is None:
        r = solve(base, platform, q, pose, w, f_min, f_max, model=model, EA=EA, step=step, tol=tol,
                  max_iter=max_iter, omega=1.0)
        if r["converged"]:
            return r
        return solve(base, platform, q, pose, w, f_min, f_max, model=model, EA=EA, step=step, tol=tol,
                     max_iter=max_iter, omega=0.2)
    base, platform = np.asarray(base, float), np.asarray(platform, float)
    q = np.asarray(q, float)
    m = len(base)
    EA = np.full(m, np.inf) if EA is None else np.asarray(EA, float)
    f_min, f_max = np.broadcast_to(f_min, (m,)).astype(float), np.broadcast_to(f_max, (m,)).astype(float)
    pose = np.asarray(pose, float)
    w = np.asarray(w, float)
    _, rb, l = _geometry(base, platform, pose)
    L = np.linalg.norm(l, axis=1)
    u = l / L[:, None]
    J = np.hstack([u, np.cross(rb, u)])
    hf, tf = floors(base, platform, q, EA, pose, model)
    fn = {"lp": _step_lp, "qp": _step_qp, "min-distance": _step_min_distance}[step]
    lo0, hi0 = np.maximum(f_min, tf), np.maximum(f_max, np.maximum(f_min, tf))
    t = fn(J, w, lo0, hi0)
    if t is None:
        t = _step_min_distance(J, w, lo0, hi0)
    s = np.hypot(l[:, 0], l[:, 1])
    H = np.maximum(np.maximum(t, tf) * s / L, hf)
    converged = False
    feasible = True
    for _ in range(max_iter):
        W, tp, tb = shapes(base, platform, q, EA, pose, H, model)
        lo, hi = effective_bounds(tp, tb, f_min, f_max, tf)
        feasible = True
        if np.any(lo > hi):
            feasible = False
            hi = np.maximum(hi, lo)
        tn = fn(W, w, lo, hi)
        if tn is None:
            feasible = False
            tn = _step_min_distance(W, w, lo, hi)
        Hn = np.maximum(np.maximum(tn, tf) * H / tp, hf)
        done = np.max(np.abs(Hn - H)) <= tol * np.max(Hn)
        H, t = (Hn if done else H + omega * (Hn - H)), tn
        if done:
            converged = True
            break
    W, tp, tb = shapes(base, platform, q, EA, pose, H, model)
    lo, hi = effective_bounds(tp, tb, f_min, f_max, tf)
    return dict(t=t, H=H, W=W, lo=lo, hi=hi, tp=tp, tb=tb, feasible=feasible and converged, converged=converged)


def equilibrium_residual(base, platform, q, pose, H, w, *, model="catenary", EA=None):
    """``Σ_i wrench(f_i(H_i)) + w`` with the forces of the shapes at H (should be 0)."""
    m = len(base)
    EA = np.full(m, np.inf) if EA is None else np.asarray(EA, float)
    W, tp, _ = shapes(np.asarray(base, float), np.asarray(platform, float), np.asarray(q, float),
                      EA, np.asarray(pose, float), np.asarray(H, float), model)
    return w - W.T @ tp


def capacity_margin(base, platform, q, pose, w_lo, w_hi, f_min, f_max, *, model="catenary", EA=None):
    """Linearised sag-aware capacity margin: the zonotope of the structure matrix and the
    effective bounds at the minimum-distance operating point of the box centre."""
    w_lo, w_hi = np.asarray(w_lo, float), np.asarray(w_hi, float)
    r = solve(base, platform, q, pose, 0.5 * (w_lo + w_hi), f_min, f_max, model=model, EA=EA, step="min-distance")
    lo, hi = r["lo"], r["hi"]
    s = float(ref_forces.capacity_margin(r["W"], lo, np.maximum(hi, lo), w_lo, w_hi))
    if np.any(hi < lo):
        s = min(s, float(np.min(hi - lo)))
    return s, r


def curve_samples(base, platform, q, pose, f_min, f_max, n=400):
    """Admissible points of each cable's wrench curve ``H ↦ T_p(H) [d; r × d]`` (inextensible
    catenary through the fixed ends): H log-spaced over ``[H_floor, f_max]`` (``H ≤ T_p``),
    kept where ``H ≥ H_floor``, both end tensions lie in ``[f_min, f_max]`` and ``T_p ≥
    T_p(H_floor)``. Returns a list of (k, 6) arrays, one per cable."""
    base, platform, q = np.asarray(base, float), np.asarray(platform, float), np.asarray(q, float)
    pose = np.asarray(pose, float)
    m = len(base)
    f_min = np.broadcast_to(np.asarray(f_min, float), (m,))
    f_max = np.broadcast_to(np.asarray(f_max, float), (m,))
    _, rb, l = _geometry(base, platform, pose)
    hf, tf = floors(base, platform, q, np.full(m, np.inf), pose, "catenary")
    out = []
    for i in range(m):
        s, h = np.hypot(l[i, 0], l[i, 1]), l[i, 2]
        e = np.array([l[i, 0] / s, l[i, 1] / s, 0.0])
        pts = []
        for H in np.geomspace(max(hf[i], 1e-9), f_max[i], n):
            V, Vb, _ = catenary_end(s, h, H, q[i])
            tp, tb = np.hypot(H, V), np.hypot(H, Vb)
            if not (f_min[i] <= min(tp, tb) and max(tp, tb) <= f_max[i] and tp >= tf[i] and H >= hf[i]):
                continue
            g = H * e - np.array([0.0, 0.0, V])
            pts.append(np.r_[g, np.cross(rb[i], g)])
        out.append(np.array(pts).reshape(-1, 6))
    return out


def reachable_by_hulls(curves, w):
    """Is ``w`` in the Minkowski sum of the convex hulls of the sampled cable curves (a
    linprog feasibility problem in the convex weights)? A wrench outside it is balanced by
    no admissible tensions (up to the sampling); False also if a cable has no admissible
    point."""
    if any(len(c) == 0 for c in curves):
        return False
    n = sum(len(c) for c in curves)
    A_eq = np.zeros((6 + len(curves), n))
    b_eq = np.r_[np.asarray(w, float), np.ones(len(curves))]
    j = 0
    for i, c in enumerate(curves):
        A_eq[:6, j:j + len(c)] = c.T
        A_eq[6 + i, j:j + len(c)] = 1.0
        j += len(c)
    r = linprog(np.zeros(n), A_eq=A_eq, b_eq=b_eq, bounds=(0, None), method="highs")
    return r.status == 0


def box_unreachable(base, platform, q, pose, w_lo, w_hi, f_min, f_max, n=400):
    """Some vertex of the wrench box ``[w_lo, w_hi]`` is not reachable by
    :func:`reachable_by_hulls` (the sag-aware box is then not wrench-feasible)."""
    import itertools

    curves = curve_samples(base, platform, q, pose, f_min, f_max, n)
    w_lo, w_hi = np.asarray(w_lo, float), np.asarray(w_hi, float)
    for corner in itertools.product((0, 1), repeat=6):
        w = np.where(np.array(corner) == 1, w_hi, w_lo)
        if not reachable_by_hulls(curves, w):
            return True
    return False
