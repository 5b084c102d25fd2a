"""H4 velocities, accelerations and dexterity: reference implementation (chapter 3.3-3.6).

Pure numpy/scipy, the ground truth for the Rust port; see ``docs/derivations/h4_fk.md``.

Conventions (``CONVENTIONS.md``): pose ``[x, y, z, theta]``, theta counter-clockwise about
v = +z; rates ``xdot = [xdot, ydot, zdot, thetadot]``; ``qdot = J^-1 xdot`` with
``J^-1 = J_q^-1 J_x`` (Eq. 35) whose 4th column is the velocity of B_i under a unit
counter-clockwise theta rate (finite differences of the IK agree). The chapter prints that
column as ``(A_iB_i x BC_k).v`` which has the opposite sign (a clockwise theta); its
section 3.4 example is reproduced only with that sign (see ``MOTION_VALUES``).

Notation used below: ``u_i = B_i - A_i`` (the chapter's vector A_iB_i), ``z_i`` the rail
direction, ``D_i = [e_x, e_y, e_z, dB_i/dtheta]`` (3 x 4) so that ``Bdot_i = D_i xdot``.

* velocity (Eq. 34):  ``(u_i . z_i) qdot_i = u_i . D_i xdot``
* acceleration (derived from Eq. 12 and the closure |u_i|^2 = M_i^2, replaces Eqs. 39-41):
  ``(u_i . z_i) qddot_i = u_i . Bddot_i + |udot_i|^2``, with
  ``Bddot_i = D_i xddot + thetadot^2 d2B_i/dtheta2`` and ``udot_i = Bdot_i - qdot_i z_i``;
  equivalently ``qddot = J^-1 xddot + (d/dt J^-1) xdot``.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize, minimize_scalar

from .h4_fk import actuator_points, chapter_geometry
from .kinematics import H4_E1, h4_ball_joints, h4_dB_dtheta, h4_ik, h4_inverse_jacobian, h4_jacobians

__all__ = [
    "ORIGIN_POSE",
    "inverse_jacobian",
    "jacobian",
    "joint_velocity",
    "twist",
    "twist_quasi_newton",
    "inverse_jacobian_dot",
    "acceleration",
    "acceleration_closed_form",
    "forward_acceleration",
    "chapter_acceleration_matrix",
    "forward_acceleration_chapter",
    "homogenised_inverse_jacobian",
    "condition_number",
    "manipulability",
    "optimal_characteristic_length",
    "is_isotropic",
    "minimum_condition_number",
    "MOTION_VALUES",
]

#: The chapter's "origin pose" (Fig. 11): q = 0.
ORIGIN_POSE = np.array([0.0, 0.0, -42.0, 0.0])


def _rails(P, Z):
    P = np.asarray(P, dtype=float)
    if P.shape[-1] == 2:
        P = np.concatenate([P, np.zeros(P.shape[:-1] + (1,))], axis=-1)
    Z = np.tile([0.0, 0.0, 1.0], (4, 1)) if Z is None else np.asarray(Z, dtype=float)
    return P, Z / np.linalg.norm(Z, axis=-1, keepdims=True)


def _d2B_dtheta2(h, pose):
    """Second derivative of B_i with respect to theta, (..., 4, 3)."""
    pose = np.asarray(pose, dtype=float)
    th = pose[..., 3, None]
    e1 = np.asarray(H4_E1)
    return np.stack([-h * e1 * np.cos(th), -h * e1 * np.sin(th), np.zeros_like(th * e1)], axis=-1)


def _D(h, pose):
    """``D_i = [e_x, e_y, e_z, dB_i/dtheta]`` as (..., 4, 3, 4)."""
    pose = np.asarray(pose, dtype=float)
    dB = h4_dB_dtheta(h, pose)  # (..., 4, 3)
    eye = np.broadcast_to(np.eye(3), dB.shape[:-1] + (3, 3))
    return np.concatenate([eye, dB[..., None]], axis=-1)


def _u(h, d, P, Z, M, pose, branch):
    """Rod vectors ``u_i = B_i - A_i`` with A_i from the IK branch, (..., 4, 3)."""
    P, Z = _rails(P, Z)
    q = h4_ik(h, d, P, Z, M, pose, branch)
    return h4_ball_joints(h, d, pose) - actuator_points(P, Z, q), q, Z


# ----------------------------------------------------------------------------------------
# velocities (sections 3.3-3.4)
# ----------------------------------------------------------------------------------------


def inverse_jacobian(h, d, P, Z, M, pose, branch=1):
    """``J^-1 = J_q^-1 J_x`` (Eq. 35), (..., 4, 4): ``qdot = J^-1 xdot``."""
    P, Z = _rails(P, Z)
    return h4_inverse_jacobian(h, d, P, Z, M, pose, branch)


def jacobian(h, d, P, Z, M, pose, branch=1):
    """``J = J_x^-1 J_q`` (Eq. 36), (..., 4, 4): ``xdot = J qdot``."""
    P, Z = _rails(P, Z)
    jq, jx = h4_jacobians(h, d, P, Z, M, pose, branch)
    return np.linalg.solve(jx, jq[..., :, None] * np.eye(4))


def joint_velocity(h, d, P, Z, M, pose, xdot, branch=1):
    """``qdot = J^-1 xdot`` (Eq. 35); pose/xdot (4,) or (N, 4)."""
    Ji = inverse_jacobian(h, d, P, Z, M, pose, branch)
    return np.einsum("...ij,...j->...i", Ji, np.asarray(xdot, dtype=float))


def twist(h, d, P, Z, M, pose, qdot, branch=1):
    """Nacelle twist from joint rates: solve ``J^-1 xdot = qdot`` (Eqs. 35-36)."""
    Ji = inverse_jacobian(h, d, P, Z, M, pose, branch)
    qdot = np.asarray(qdot, dtype=float)
    return np.linalg.solve(Ji, qdot[..., None])[..., 0]


def twist_quasi_newton(h, d, P, Z, M, pose, qdot, J0=None, xdot0=None, tol=1e-12, maxiter=500, branch=1):
    """Quasi-Newton scheme Eq. (37) (printed garbled as ``J_{k+1} = J_k + J_0 (qdot - J^-1 J_k)``):

        xdot_{k+1} = xdot_k + J_0 (qdot - J^-1 xdot_k),

    ``J_0`` an approximate Jacobian (e.g. computed at a nearby pose; default: the exact
    ``jacobian`` at ``pose``, which converges in one step). Converges iff the spectral
    radius of ``I - J_0 J^-1`` is < 1. Stops when ``max|qdot - J^-1 xdot_k| < tol (1 +
    max|qdot|)``. Returns ``(xdot, iterations)``; raises RuntimeError if not converged."""
    Ji = inverse_jacobian(h, d, P, Z, M, pose, branch)
    J0 = np.linalg.inv(Ji) if J0 is None else np.asarray(J0, dtype=float)
    qdot = np.asarray(qdot, dtype=float)
    x = np.zeros(4) if xdot0 is None else np.array(xdot0, dtype=float)
    for k in range(maxiter + 1):
        r = qdot - Ji @ x
        if np.max(np.abs(r)) < tol * (1.0 + np.max(np.abs(qdot))):
            return x, k
        x = x + J0 @ r
    raise RuntimeError("quasi-Newton iteration (Eq. 37) did not converge")


# ----------------------------------------------------------------------------------------
# accelerations (section 3.5)
# ----------------------------------------------------------------------------------------


def inverse_jacobian_dot(h, d, P, Z, M, pose, xdot, branch=1):
    """Time derivative of ``J^-1`` along the motion with twist ``xdot``, (..., 4, 4).

    ``J^-1_ij = (u_i . D_ij) / (u_i . z_i)``, so by the quotient rule
    ``d/dt J^-1_ij = [(udot_i . D_ij + u_i . Ddot_ij)(u_i . z_i) - (u_i . D_ij)(udot_i . z_i)]
    / (u_i . z_i)^2`` with ``udot_i = D_i xdot - qdot_i z_i`` and ``Ddot_i4 =
    thetadot d2B_i/dtheta2`` (the other columns of D_i are constant)."""
    xdot = np.asarray(xdot, dtype=float)
    u, q, Zu = _u(h, d, P, Z, M, pose, branch)
    D = _D(h, pose)  # (..., 4, 3, 4)
    Ji = inverse_jacobian(h, d, P, Z, M, pose, branch)
    qdot = np.einsum("...ij,...j->...i", Ji, xdot)
    Bdot = np.einsum("...iak,...k->...ia", D, xdot)
    udot = Bdot - qdot[..., None] * Zu
    Ddot = np.zeros_like(D)
    Ddot[..., 3] = xdot[..., 3, None, None] * _d2B_dtheta2(h, pose)
    uz = np.einsum("...ia,ia->...i", u, Zu)
    udz = np.einsum("...ia,ia->...i", udot, Zu)
    uD = np.einsum("...ia,...iak->...ik", u, D)
    num = (np.einsum("...ia,...iak->...ik", udot, D) + np.einsum("...ia,...iak->...ik", u, Ddot)) * uz[..., None] - uD * udz[..., None]
    return num / (uz**2)[..., None]


def acceleration(h, d, P, Z, M, pose, xdot, xddot, branch=1):
    """Joint accelerations ``qddot = J^-1 xddot + (d/dt J^-1) xdot`` (Eq. 38 with the
    derivative of Eq. 35 done right), (..., 4)."""
    Ji = inverse_jacobian(h, d, P, Z, M, pose, branch)
    Jid = inverse_jacobian_dot(h, d, P, Z, M, pose, xdot, branch)
    return np.einsum("...ij,...j->...i", Ji, np.asarray(xddot, dtype=float)) + np.einsum("...ij,...j->...i", Jid, np.asarray(xdot, dtype=float))


def acceleration_closed_form(h, d, P, Z, M, pose, xdot, xddot, branch=1):
    """Same as ``acceleration`` from the twice-differentiated closure (the correct form of
    Eqs. 39-40): ``(u_i . z_i) qddot_i = u_i . Bddot_i + |udot_i|^2``, where
    ``Bddot_i = [xdd - h E1i (sin th thdd + cos th thd^2), ydd + h E1i (cos th thdd -
    sin th thd^2), zdd]`` (Eq. 12 differentiated twice)."""
    xdot = np.asarray(xdot, dtype=float)
    xddot = np.asarray(xddot, dtype=float)
    u, q, Zu = _u(h, d, P, Z, M, pose, branch)
    D = _D(h, pose)
    Bdot = np.einsum("...iak,...k->...ia", D, xdot)
    Bdd = np.einsum("...iak,...k->...ia", D, xddot) + (xdot[..., 3] ** 2)[..., None, None] * _d2B_dtheta2(h, pose)
    uz = np.einsum("...ia,ia->...i", u, Zu)
    qdot = np.einsum("...ia,...ia->...i", u, Bdot) / uz
    udot = Bdot - qdot[..., None] * Zu
    return (np.einsum("...ia,...ia->...i", u, Bdd) + np.einsum("...ia,...ia->...i", udot, udot)) / uz


def forward_acceleration(h, d, P, Z, M, pose, xdot, qddot, branch=1):
    """Nacelle acceleration from joint accelerations: ``xddot = J (qddot - (d/dt J^-1) xdot)``."""
    Ji = inverse_jacobian(h, d, P, Z, M, pose, branch)
    Jid = inverse_jacobian_dot(h, d, P, Z, M, pose, xdot, branch)
    rhs = np.asarray(qddot, dtype=float) - np.einsum("...ij,...j->...i", Jid, np.asarray(xdot, dtype=float))
    return np.linalg.solve(Ji, rhs[..., None])[..., 0]


def chapter_acceleration_matrix(h, d, P, Z, M, pose, branch=1):
    """``J_q^-1 J_a`` with J_a **as printed** in Eq. (41) (from the printed Eq. 39):
    row i = ``[u_x, u_y, u_z, -(u_x cos th + u_y sin th) h E1i] / (u_i . z_i)``.

    Documented for the reproduction only; it is wrong: Eq. (39) writes the acceleration of
    B_i as ``[xdd - h E1i cos th thdd, ydd - h E1i sin th thdd, zdd]`` (theta-ddot multiplying
    the position offset instead of its derivative, no centripetal term) and Eq. (40) drops
    ``|udot_i|^2``. Even at rest it differs from J^-1 (the correct matrix at rest)."""
    u, q, Zu = _u(h, d, P, Z, M, pose, branch)
    th = np.asarray(pose, dtype=float)[..., 3, None]
    col4 = -(u[..., 0] * np.cos(th) + u[..., 1] * np.sin(th)) * h * np.asarray(H4_E1)
    Ja = np.concatenate([u, col4[..., None]], axis=-1)
    return Ja / np.einsum("...ia,ia->...i", u, Zu)[..., None]


def forward_acceleration_chapter(h, d, P, Z, M, pose, qddot, branch=1):
    """``xddot`` solving the printed Eq. (41), ``J_q qddot = J_a xddot`` (at rest, as in the
    chapter's example). Reproduces the chapter's 23 m/s^2 / 2.5 rad/s^2; NOT the kinematics."""
    A = chapter_acceleration_matrix(h, d, P, Z, M, pose, branch)
    return np.linalg.solve(A, np.asarray(qddot, dtype=float)[..., None])[..., 0]


# ----------------------------------------------------------------------------------------
# dexterity (section 3.6)
# ----------------------------------------------------------------------------------------


def homogenised_inverse_jacobian(h, d, P, Z, M, pose, length=None, branch=1):
    """``J^-1 diag(1, 1, 1, 1/L)``: the rate of ``L theta`` (a length) replaces theta-dot, so
    all entries are dimensionless. ``length=None`` returns the raw J^-1 (Eq. 35)."""
    Ji = inverse_jacobian(h, d, P, Z, M, pose, branch)
    if length is None:
        return Ji
    return Ji * np.array([1.0, 1.0, 1.0, 1.0 / float(length)])


def condition_number(h, d, P, Z, M, pose, length=None, ord=2, branch=1):
    """``kappa = ||J^-1|| ||J||`` (Eq. 42), 2-norm by default, raw J^-1 unless a
    characteristic ``length`` homogenises it. Chapter: ~8.56 at the origin pose (raw, 2-norm:
    8.559). Invariant under the sign convention of theta. (...,)"""
    Ji = homogenised_inverse_jacobian(h, d, P, Z, M, pose, length, branch)
    ok = np.all(np.isfinite(Ji), axis=(-2, -1))
    out = np.full(ok.shape, np.nan)
    if np.any(ok):
        out[ok] = np.linalg.cond(Ji[ok] if Ji.ndim > 2 else Ji, ord)
    return out if out.ndim else float(out)  # NaN where a chain cannot reach


def manipulability(h, d, P, Z, M, pose, length=None, branch=1):
    """Yoshikawa's index ``sqrt(det(J J^T)) = |det J| = 1 / |det J^-1|`` (section 3.6.1)."""
    Ji = homogenised_inverse_jacobian(h, d, P, Z, M, pose, length, branch)
    return 1.0 / np.abs(np.linalg.det(Ji))


def optimal_characteristic_length(h, d, P, Z, M, pose, bounds=(1e-2, 1e3), branch=1):
    """Characteristic length L minimising the 2-norm condition number at one pose.
    Returns ``(L, kappa)``."""
    f = lambda lg: condition_number(h, d, P, Z, M, pose, np.exp(lg), 2, branch)  # noqa: E731
    r = minimize_scalar(f, bounds=(np.log(bounds[0]), np.log(bounds[1])), method="bounded", options=dict(xatol=1e-10))
    return float(np.exp(r.x)), float(r.fun)


def is_isotropic(h, d, P, Z, M, pose, length=None, tol=1e-9, branch=1):
    """Isotropy (section 3.6.2): ``kappa == 1`` within ``tol``, i.e. ``J^-T J^-1`` a multiple
    of the identity. With ``length='optimal'`` the best characteristic length is used."""
    if isinstance(length, str) and length == "optimal":
        k = optimal_characteristic_length(h, d, P, Z, M, pose, branch=branch)[1]
    else:
        k = condition_number(h, d, P, Z, M, pose, length, 2, branch)
    return bool(np.all(np.asarray(k) - 1.0 <= tol))


def minimum_condition_number(h, d, P, Z, M, n_starts=6, seed=0, box=((-30, 30), (-30, 30), (-np.pi, np.pi)), z=-42.0, branch=1):
    """Multi-start Nelder-Mead search (starts drawn in ``box`` and inside the reachable
    workspace) of min over (x, y, theta, L) of the homogenised 2-norm condition number (J^-1 does not depend on z for rails along a common direction,
    so z is fixed). A numerical search, not a proof. Returns ``(kappa, pose, L)``."""
    rng = np.random.default_rng(seed)

    def f(v):
        x, y, th, lg = v
        k = condition_number(h, d, P, Z, M, [x, y, z, th], np.exp(lg), 2, branch)
        return float(k) if np.isfinite(k) else 1e12

    best = (np.inf, None, None)
    starts = 0
    while starts < n_starts:
        v0 = [rng.uniform(*box[0]), rng.uniform(*box[1]), rng.uniform(*box[2]), np.log(rng.uniform(1.0, 30.0))]
        if f(v0) >= 1e12:  # start only inside the reachable workspace
            continue
        starts += 1
        r = minimize(f, v0, method="Nelder-Mead", options=dict(maxiter=3000, xatol=1e-9, fatol=1e-12))
        if r.fun < best[0]:
            best = (float(r.fun), np.array([r.x[0], r.x[1], z, r.x[2]]), float(np.exp(r.x[3])))
    return best


# ----------------------------------------------------------------------------------------
# reproduction values (collected into h4_fk.VALUES)
# ----------------------------------------------------------------------------------------

_QDOT_EXAMPLE = np.array([1.0, -1.0, 1.0, 1.0])  # 4th rate missing in the chapter: it is 1
_QDDOT_EXAMPLE = np.array([10.0, -10.0, 10.0, 10.0])


def _g():
    return chapter_geometry()


def _acc_summary(xdd):
    return [float(np.linalg.norm(xdd[:3])), float(abs(xdd[3]))]


MOTION_VALUES = {
    "Sec. 3.4 J^-1 at the origin pose": lambda: inverse_jacobian(*_g(), ORIGIN_POSE).round(12).tolist(),
    "Sec. 3.4 example: missing 4th joint rate": lambda: joint_velocity(*_g(), ORIGIN_POSE, [0.5, -0.25, 0.5, 0.125]).round(12).tolist(),
    "Sec. 3.4 example twist for qdot = (1, -1, 1, 1)": lambda: twist(*_g(), ORIGIN_POSE, _QDOT_EXAMPLE).round(12).tolist(),
    "Eq. (37) quasi-Newton twist (J_0 from the pose (2, -1, -42, 0.1))": lambda: twist_quasi_newton(
            *_g(), ORIGIN_POSE, _QDOT_EXAMPLE, J0=jacobian(*_g(), [2.0, -1.0, -42.0, 0.1])
        )[0].round(10).tolist(),
    "Sec. 3.5 example (q'' = (10, -10, 10, 10) at rest, origin pose): |a|, |theta''|": lambda: _acc_summary(forward_acceleration(*_g(), ORIGIN_POSE, np.zeros(4), _QDDOT_EXAMPLE)),
    "Sec. 3.5 example evaluated with the printed Eqs. (39)-(41)": lambda: _acc_summary(forward_acceleration_chapter(*_g(), ORIGIN_POSE, _QDDOT_EXAMPLE)),
    "Sec. 3.6.2 condition number at the origin pose": lambda: float(condition_number(*_g(), ORIGIN_POSE)),
    "Sec. 3.6.2 no isotropic pose (min condition number)": lambda: minimum_condition_number(*_g())[0],
}
