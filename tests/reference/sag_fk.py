"""Reference forward kinematics with sagging (inextensible catenary) cables.

Independent numpy/scipy ground truth for ``cr.fk(L0, model="catenary")``: imports nothing
of parakin. SI units; pose ``[x, y, z, α, β, γ]`` with ``R = Rz(α) Ry(β) Rx(γ)``
(scipy ``Rotation.from_euler("ZYX", [α, β, γ])``), cable vector ``l = p + R b − a``.

One cable (its vertical plane; x horizontal from the base anchor, z up; platform end at
``(s, h)``, weight ``q`` per length, ``a = H/q``): ``z(x) = a cosh((x − x0)/a) + C``.
With ``u = s/(2a)`` and ``μ = (s − 2 x0)/(2a)``:

* end condition ``h = 2a sinh(μ) sinh(u)``  →  ``μ = asinh(h / (2a sinh u))``;
* arc length ``L² = h² + (2a sinh u)²``, so given ``L`` (> chord) ``sinh(u)/u =
  √(L² − h²)/s`` fixes u (brentq) and ``H = q s/(2u)``;
* the force on the platform is minus the tension along the tangent ``(1, z'(s))``:
  ``f = −H e + V ẑ`` with ``V = −H sinh(μ + u)``.

FK: ``scipy.optimize.least_squares`` on the six pose coordinates of the platform
equilibrium ``Σ f_i + F_g = 0``, ``Σ (R b_i) × f_i + (R c) × F_g = 0`` (scaled by the
weight). Inverse (pose → unstretched lengths): the horizontal tensions of the first six
cables solve the equilibrium by ``scipy.optimize.fsolve`` with the others fixed
(``h_fixed``, default from the least-norm straight tensions, with a uniform pretension of
the weight added in the null space if a tension is below 10 % of the largest; a redundant robot's tension distribution is a choice), and each ``L`` follows
in closed form.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq, fsolve, least_squares, linprog
from scipy.spatial.transform import Rotation

G = 9.80665


def rot(angles):
    return Rotation.from_euler("ZYX", np.asarray(angles, float)).as_matrix()


def _plane(base, platform, pose):
    R = rot(pose[3:])
    rb = platform @ R.T
    lv = np.asarray(pose[:3], float) + rb - base
    s = np.hypot(lv[:, 0], lv[:, 1])
    e = np.c_[lv[:, 0] / s, lv[:, 1] / s, np.zeros(len(s))]
    return R, rb, lv, s, lv[:, 2], e


def cable_from_H(s, h, H, q):
    """Arc length and V (force on the platform, + up) of a catenary with horizontal tension H."""
    a = H / q
    u = s / (2 * a)
    mu = np.arcsinh(h / (2 * a * np.sinh(u)))
    return np.sqrt(h * h + (2 * a * np.sinh(u)) ** 2), -H * np.sinh(mu + u)


def cable_from_length(s, h, L, q):
    """(H, V) of an inextensible catenary of length L spanning (s, h); None if L ≤ chord."""
    r2 = L * L - h * h
    if not (r2 > s * s):
        return None
    r = np.sqrt(r2) / s
    # sinh(u)/u = r, u in (0, ∞); sinh(u)/u grows like e^u/(2u)
    hi = 1.0
    while np.sinh(hi) / hi < r:
        hi *= 2.0
    u = brentq(lambda x: np.sinh(x) / x - r, 1e-12, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=500)
    H = q * s / (2 * u)
    return H, cable_from_H(s, h, H, q)[1]


def residual(robot, pose, L0):
    """Equilibrium residual (6,) [N, N m] of the platform at ``pose`` with unstretched lengths L0
    (NaN if a cable cannot reach its anchor)."""
    base, platform, q = robot["base"], robot["platform"], robot["q"]
    R, rb, lv, s, h, e = _plane(base, platform, pose)
    F = np.zeros(3)
    M = np.zeros(3)
    for i in range(len(L0)):
        hv = cable_from_length(s[i], h[i], L0[i], q[i])
        if hv is None:
            return np.full(6, np.nan)
        f = -hv[0] * e[i] + hv[1] * np.array([0.0, 0.0, 1.0])
        F += f
        M += np.cross(rb[i], f)
    fg = np.array([0.0, 0.0, -robot["mass"] * G])
    F += fg
    M += np.cross(R @ robot["com"], fg)
    return np.r_[F, M]


def fk(robot, L0, guess):
    """Equilibrium pose for unstretched lengths L0 by least squares from ``guess``; returns
    (pose, max |residual| / weight)."""
    w = robot["mass"] * G
    L0 = np.asarray(L0, float)

    def fun(x):
        r = residual(robot, x, L0)
        return np.where(np.isfinite(r), r / w, 1e3)

    sol = least_squares(fun, np.asarray(guess, float), x_scale=np.r_[np.full(3, 1.0), np.full(3, 0.01)],
                        xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=2000, method="lm")
    return sol.x, float(np.max(np.abs(fun(sol.x))))


def unstretched(robot, pose, h_fixed=None):
    """Unstretched lengths (m,) holding the platform at ``pose``: the first six horizontal
    tensions from the equilibrium (fsolve from the straight tensions), the others fixed at
    ``h_fixed`` (default the horizontal part of the least-norm straight tensions); returns
    (L0, H, V)."""
    base, platform, q = robot["base"], robot["platform"], robot["q"]
    pose = np.asarray(pose, float)
    R, rb, lv, s, h, e = _plane(base, platform, pose)
    m = len(base)
    u = lv / np.linalg.norm(lv, axis=1)[:, None]
    A = np.r_[u.T, np.cross(rb, u).T]  # (6, m): J^T
    fg = np.array([0.0, 0.0, -robot["mass"] * G])
    wg = np.r_[fg, np.cross(R @ robot["com"], fg)]
    t = np.linalg.pinv(A) @ wg  # straight cables pull along -u: J^T t = w
    if m > 6 and np.min(t) <= 0.1 * np.max(t):
        # pretension: the null-space part closest to a uniform tension of the weight, or if
        # that leaves a tension below 10 % of the weight, the one maximising the smallest
        # tension (linprog) scaled to a largest tension of 2 weights
        wt = robot["mass"] * G
        ns = np.linalg.svd(A)[2][6:].T
        t1 = t + ns @ (ns.T @ (np.full(m, wt) - t))
        if np.min(t1) < 0.1 * wt:
            k = ns.shape[1]
            c = np.r_[np.zeros(k), -1.0]
            res = linprog(c, A_ub=np.c_[-ns, np.ones(m)], b_ub=t, bounds=[(-10 * wt, 10 * wt)] * k + [(None, 2 * wt)])
            if res.status == 0 and res.x[-1] > 0:
                t1 = t + ns @ res.x[:k]
        t = t1
    H0 = t * s / np.linalg.norm(lv, axis=1)
    Hfix = H0[6:] if h_fixed is None else np.asarray(h_fixed, float)
    zhat = np.array([0.0, 0.0, 1.0])

    def eq(Hs):
        H = np.r_[Hs, Hfix]
        F = fg.copy()
        M = np.cross(R @ robot["com"], fg)
        for i in range(m):
            _, Vi = cable_from_H(s[i], h[i], H[i], q[i])
            f = -H[i] * e[i] + Vi * zhat
            F += f
            M += np.cross(rb[i], f)
        return np.r_[F, M] / robot["mass"] / G

    Hs, info, ier, msg = fsolve(eq, H0[:6], xtol=1e-14, full_output=True)
    if np.max(np.abs(eq(Hs))) > 1e-10:
        raise RuntimeError(f"reference inverse statics failed: {msg}")
    H = np.r_[Hs, Hfix]
    LV = [cable_from_H(s[i], h[i], H[i], q[i]) for i in range(m)]
    return np.array([x[0] for x in LV]), H, np.array([x[1] for x in LV])


def robot_dict(base, platform, mass, com, cable_mass, g=G):
    return dict(base=np.asarray(base, float), platform=np.asarray(platform, float), mass=float(mass),
                com=np.asarray(com, float), q=np.asarray(cable_mass, float) * g)
