"""Reference sensitivity and stiffness of a cable-robot platform equilibrium with sagging
cables, for testing ``parakin.cable.stiffness``. Imports nothing of parakin.

Method (independent of parakin's analytic derivatives): each cable's end force comes
from solving its end-point equations with scipy — the textbook inextensible relation
``L² − h² = (2H/q)² sinh²(q s/(2H))`` by ``brentq`` for H, the vertical force by
``brentq`` on the (monotone) height equation, and for elastic cables a ``scipy.optimize.root``
refinement of Irvine's equations. The equilibrium Jacobian ``A = −∂r/∂[p; φ]``
(R ← exp([φ]×) R) and ``B = ∂W/∂L0`` are central finite differences of the net wrench,
``∂[p; φ]/∂L0 = A⁻¹ B``.

Conventions (``CONVENTIONS.md``): ``l_i = p + R b_i − a_i``, R = Rz(α) Ry(β) Rx(γ), force
of cable i on the platform ``f_i = −H_i e_i + V_i ẑ`` (e_i horizontal unit vector from the
base anchor towards the platform anchor), moments about p, gravity −z.
"""

from __future__ import annotations

import numpy as np
from scipy import optimize
from scipy.spatial.transform import Rotation

G0 = 9.80665


def rot_zyx(a, b, g):
    return Rotation.from_euler("ZYX", [a, b, g]).as_matrix()


def endpoint(H, V, L0, q, EA):
    """Irvine's elastic catenary end point (s, h) of a cable from its base to its far end
    (V: vertical force on the far end, + up); EA = inf: inextensible."""
    c = 0.0 if np.isinf(EA) else 1.0 / EA
    s = H * L0 * c + (H / q) * (np.arcsinh((V + q * L0) / H) - np.arcsinh(V / H))
    h = -(V * L0 + q * L0**2 / 2) * c + (H / q) * (np.sqrt(1 + (V / H) ** 2) - np.sqrt(1 + ((V + q * L0) / H) ** 2))
    return s, h


def cable_hv(s, h, L0, q, EA=np.inf):
    """(H, V) of one cable spanning (s, h) with unstretched length L0."""
    r = np.sqrt(max(L0**2 - h**2, 0.0)) / s
    if not r > 1.0:
        raise ValueError("inextensible cable shorter than its chord")
    k = optimize.brentq(lambda k: np.sinh(k) / k - r, 1e-12, 60.0, xtol=1e-15, rtol=1e-15)
    H = q * s / (2 * k)

    def hres(a):
        return endpoint(H, a * H, L0, q, np.inf)[1] - h

    lo, hi = -1.0, 1.0
    while hres(lo) < 0:
        lo *= 2
    while hres(hi) > 0:
        hi *= 2
    a = optimize.brentq(hres, lo, hi, xtol=1e-15, rtol=1e-15)
    H, V = H, a * H
    if np.isinf(EA):
        return H, V
    sc = np.array([H, H])

    def f(x):
        ss, hh = endpoint(x[0] * sc[0], x[1] * sc[1], L0, q, EA)
        return [(ss - s) / L0, (hh - h) / L0]

    sol = optimize.root(f, [1.0, V / H], method="hybr", tol=1e-15)
    # an elastic cable is longer: H drops; continuation in 1/EA if the direct start fails
    if not sol.success or np.max(np.abs(f(sol.x))) > 1e-12:
        x = np.array([1.0, V / H])
        for t in np.linspace(0.1, 1.0, 10):
            e = EA / t

            def g(x, e=e):
                ss, hh = endpoint(x[0] * sc[0], x[1] * sc[1], L0, q, e)
                return [(ss - s) / L0, (hh - h) / L0]

            x = optimize.root(g, x, method="hybr", tol=1e-15).x
        sol = optimize.root(f, x, method="hybr", tol=1e-15)
    return sol.x[0] * sc[0], sol.x[1] * sc[1]


class Robot:
    """Plain data: base (m, 3), platform (m, 3), mass, com (3,), cable_mass (m,) kg/m,
    ea (m,) or None, g."""

    def __init__(self, base, platform, mass, com, cable_mass, ea=None, g=G0):
        self.base = np.asarray(base, float)
        self.platform = np.asarray(platform, float)
        self.mass = float(mass)
        self.com = np.asarray(com, float)
        self.q = np.asarray(cable_mass, float) * g
        self.ea = None if ea is None else np.asarray(ea, float)
        self.g = g


def residual(rob, p, R, L0, model):
    """Net wrench of cables plus weight [F; M about p]."""
    w = np.zeros(6)
    for i in range(len(L0)):
        rb = R @ rob.platform[i]
        l = p + rb - rob.base[i]
        s = np.hypot(l[0], l[1])
        e = np.array([l[0] / s, l[1] / s, 0.0])
        EA = np.inf if model == "catenary" else rob.ea[i]
        H, V = cable_hv(s, l[2], L0[i], rob.q[i], EA)
        f = -H * e + np.array([0.0, 0.0, V])
        w[:3] += f
        w[3:] += np.cross(rb, f)
    fg = np.array([0.0, 0.0, -rob.mass * rob.g])
    w[:3] += fg
    w[3:] += np.cross(R @ rob.com, fg)
    return w


def sensitivity(rob, pose, L0, model="catenary", hp=1e-4, hr=1e-6, hl=1e-4):
    """(A, B, S, r): A = −∂r/∂[p; φ], B = ∂r/∂L0, S = A⁻¹ B = ∂[p; φ]/∂L0, r the residual
    at the pose — all by central differences of :func:`residual`."""
    p0 = np.asarray(pose[:3], float)
    R0 = rot_zyx(*pose[3:])
    L0 = np.asarray(L0, float)
    A = np.zeros((6, 6))
    for c in range(6):
        h = hp if c < 3 else hr
        d = np.zeros(6)
        d[c] = h
        rp = residual(rob, p0 + d[:3], Rotation.from_rotvec(d[3:]).as_matrix() @ R0, L0, model)
        rm = residual(rob, p0 - d[:3], Rotation.from_rotvec(-d[3:]).as_matrix() @ R0, L0, model)
        A[:, c] = -(rp - rm) / (2 * h)
    B = np.zeros((6, len(L0)))
    for i in range(len(L0)):
        lp, lm = L0.copy(), L0.copy()
        lp[i] += hl
        lm[i] -= hl
        B[:, i] = (residual(rob, p0, R0, lp, model) - residual(rob, p0, R0, lm, model)) / (2 * hl)
    return A, B, np.linalg.solve(A, B), residual(rob, p0, R0, L0, model)


def equilibrium(rob, L0, guess, model="catenary"):
    """The pose [p, ZYX angles] where the platform is in equilibrium (scipy root on
    [p; φ] from ``guess``)."""
    p0 = np.asarray(guess[:3], float)
    R0 = rot_zyx(*guess[3:])
    F = rob.mass * rob.g + 1.0

    def f(x):
        R = Rotation.from_rotvec(x[3:]).as_matrix() @ R0
        return residual(rob, p0 + x[:3], R, L0, model) / F

    sol = optimize.root(f, np.zeros(6), method="hybr", tol=1e-14)
    R = Rotation.from_rotvec(sol.x[3:]).as_matrix() @ R0
    a = Rotation.from_matrix(R).as_euler("ZYX")
    return np.concatenate([p0 + sol.x[:3], a]), np.max(np.abs(f(sol.x))) * F
