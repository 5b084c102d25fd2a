"""Reference singularity analysis of the six-cable FAST robot (Su et al. 2001, section 3).

Readable pure-numpy/scipy implementations; each public function cites the equation it
implements. Derivations, the reconstruction of the garbled Eqs. (18)-(39) and the
comparison with the printed values are in ``docs/derivations/singularity.md``.

Conventions (``CONVENTIONS.md``): SI units; pose ``[x, y, z, alpha, beta, gamma]`` with
``R = Rz(alpha) Ry(beta) Rx(gamma)`` (Eq. 11); cable vector ``l_i = p + R b_i - a_i``
(Eq. 9, from the base anchor A_i to the platform anchor B_i); rates ``Pdot = [pdot; omega]``
with omega the angular velocity in the world frame; the (inverse) Jacobian
``J = [u_i^T, ((R b_i) x u_i)^T]`` gives ``ldot = J Pdot`` (Eq. 14); statics ``J^T f = w``
(Eq. 45) with w the external wrench about p.

Contents
--------
* FAST preset: :func:`fast_geometry`, :func:`fast_trajectory`, :func:`fast_weight_wrench`,
  :func:`fast_workspace_box`.
* Standard-Jacobian metrics: :func:`jacobian_metrics` (det, sigma_min, condition number).
* Local structurization method (LSM, Eqs. 15-39): :func:`leg_frame`, :func:`lsm_system`
  (J1, J2 with the block structure of Eqs. 31-35 and the q_j of Eqs. 36-37),
  :func:`lsm_inverse_jacobian` (= J1^-1 J2 = J), :func:`lsm_forward_jacobian`
  (= J2^-1 J1 = J^-1), :func:`det_j1` (Eq. 38), :func:`det_j2_eq39` (Eq. 39),
  :func:`lsm_sensor_angles` / :func:`lsm_sensor_rates` (Eqs. 16-18, 27).
* Singular poses: :func:`find_singular_pose` (1-D root of det J along a line).
* Force singularity (Eq. 45): :func:`force_feasibility` (NNLS residual).
* Scans: :func:`singularity_scan`, :func:`workspace_minimum`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize
from scipy.stats import qmc

from .kinematics import cable_ik, cable_jacobian, cable_vectors, rot_z, rotation_zyx

#: Standard gravity (CONVENTIONS).
G0 = 9.80665
#: Cabin mass, 20 t (Su et al. section 2 / Eq. 41).
FAST_MASS = 20000.0
FAST_BASE_RADIUS = 250.0
FAST_CABIN_RADIUS = 3.0
#: Home pose p0 = (0, 0, -150 m), R = I.
FAST_HOME = np.array([0.0, 0.0, -150.0, 0.0, 0.0, 0.0])
#: Eq. (8) in parakin's z-up frame: linear velocity (m/s) and the Euler-angle rate (rad/s).
FAST_VELOCITY = np.array([0.01, -0.01, -0.005])
FAST_RATE = 0.00075


# --------------------------------------------------------------------------------------
# FAST preset
# --------------------------------------------------------------------------------------
def fast_geometry():
    """FAST preset anchors (CONVENTIONS.md), SI: ``(base (6, 3), platform (6, 3))``.

    Su et al.'s Fig. 3 is missing; this is the classical semi-regular 6-6 layout: base
    anchors on radius 250 m at z = 0 at 0/120/240 deg +- 10 deg; cabin anchors on radius 3 m
    in the cabin plane at 60/180/300 deg +- 10 deg; base c-10 -> cabin c-50, base c+10 ->
    cabin c+50; cable order by base angle -10, +10, 110, 130, 230, 250 deg."""
    base, plat = [], []
    for c in (0.0, 120.0, 240.0):
        for s in (-1.0, 1.0):
            a, b = np.radians(c + 10.0 * s), np.radians(c + 50.0 * s)
            base.append([FAST_BASE_RADIUS * np.cos(a), FAST_BASE_RADIUS * np.sin(a), 0.0])
            plat.append([FAST_CABIN_RADIUS * np.cos(b), FAST_CABIN_RADIUS * np.sin(b), 0.0])
    return np.array(base), np.array(plat)


def fast_trajectory(t):
    """FAST example trajectory (Eq. 8 in the paper's z-down frame, CONVENTIONS): pose(s)
    (..., 6) for t (s): ``p = p0 + (0.01, -0.01, -0.005) t`` and ``R = T Rzyx(phi, phi, phi) T``
    with ``phi = 0.00075 t``, ``T = diag(1, -1, -1)``. Since T = Rx(pi),
    ``T Rz(a) T = Rz(-a)``, ``T Ry(b) T = Ry(-b)``, ``T Rx(c) T = Rx(c)``, so the ZYX angles
    are ``(-phi, -phi, phi)`` exactly."""
    t = np.asarray(t, dtype=float)
    phi = FAST_RATE * t
    p = FAST_HOME[:3] + FAST_VELOCITY * t[..., None]
    return np.concatenate([p, np.stack([-phi, -phi, phi], axis=-1)], axis=-1)


def fast_weight_wrench(mass=FAST_MASS, g=G0):
    """External wrench of the cabin weight about p (CONVENTIONS; Eq. 41 in parakin's z-up
    frame): ``[0, 0, -m g, 0, 0, 0]`` N, N m."""
    return np.array([0.0, 0.0, -mass * g, 0.0, 0.0, 0.0])


def fast_workspace_box(kind="tracking"):
    """Bounds ``(lo (6,), hi (6,))`` of a 6-D pose box (m, rad).

    The paper checks "the entire six-dimensional (tracking) workspace" without bounds.
    ``"tracking"`` (default): the bounding box of :func:`fast_trajectory` over t in
    [0, 200 s]: x in [0, 2], y in [-2, 0], z in [-151, -150], alpha, beta in [-0.15, 0],
    gamma in [0, 0.15]. ``"wide"``: an exploratory box |x|, |y| <= 50, z in [-170, -130],
    |angles| <= 0.3."""
    if kind == "tracking":
        a, b = fast_trajectory(0.0), fast_trajectory(200.0)
        return np.minimum(a, b), np.maximum(a, b)
    if kind == "wide":
        return (np.array([-50.0, -50.0, -170.0, -0.3, -0.3, -0.3]),
                np.array([50.0, 50.0, -130.0, 0.3, 0.3, 0.3]))
    raise ValueError(kind)


def euler_rate_matrix(pose):
    """``E`` (..., 3, 3) with ``omega = E [alpha_dot, beta_dot, gamma_dot]`` for
    ``R = Rz(alpha) Ry(beta) Rx(gamma)``: ``omega = alpha_dot e_z + beta_dot Rz e_y +
    gamma_dot Rz Ry e_x``. The paper's Jacobian rows act on omega (Eq. 23 uses
    ``bdot = omega x b``); multiply by E for the Euler-rate Jacobian ``J E``."""
    pose = np.asarray(pose, dtype=float)
    a, b = pose[..., 3], pose[..., 4]
    ca, sa, cb, sb = np.cos(a), np.sin(a), np.cos(b), np.sin(b)
    z, o = np.zeros_like(a), np.ones_like(a)
    c0 = np.stack([z, z, o], -1)
    c1 = np.stack([-sa, ca, z], -1)
    c2 = np.stack([ca * cb, sa * cb, -sb], -1)
    return np.stack([c0, c1, c2], -1)


# --------------------------------------------------------------------------------------
# standard Jacobian metrics
# --------------------------------------------------------------------------------------
@dataclass
class JacobianMetrics:
    """``det`` (...), ``sigma_min``, ``sigma_max``, ``condition`` (2-norm, sigma_max /
    sigma_min), ``singular_values`` (..., 6). Columns mix units (dimensionless force part,
    length moment part): det scales as length^3 and the condition number depends on the
    length unit (SI here)."""

    det: np.ndarray
    sigma_min: np.ndarray
    sigma_max: np.ndarray
    condition: np.ndarray
    singular_values: np.ndarray


def jacobian_metrics(base, platform, pose):
    """Determinant, smallest/largest singular value and condition number of the standard
    Jacobian J (Eq. 14, ``kinematics.cable_jacobian``)."""
    J = cable_jacobian(base, platform, pose)
    s = np.linalg.svd(J, compute_uv=False)
    with np.errstate(divide="ignore"):
        cond = s[..., 0] / s[..., -1]
    return JacobianMetrics(det=np.linalg.det(J), sigma_min=s[..., -1], sigma_max=s[..., 0], condition=cond,
                           singular_values=s)


# --------------------------------------------------------------------------------------
# local structurization method (Eqs. 15-39)
# --------------------------------------------------------------------------------------
def leg_frame(base_anchor, l1, mode="rpy"):
    """Leg frame ``R_1 = [n_1 s_1 r_1]`` of leg 1 (Eqs. 16-18). ``r_1 = l_1/|l_1|``.

    ``mode="rpy"`` (default): ``R_1 = Rz(alpha_1) Ry(beta_1) Rx(gamma_1)`` with the fixed
    ``alpha_1 = atan2(A_1y, A_1x)`` (Eq. 17; atan2, not tan^-1 of the ratio) and
    (beta_1, gamma_1) the two sensor angles solved from r_1. ``mode="plane"``: ``n_1`` is
    the outward unit normal to r_1 in the plane O A_1 B_1 (the text's description), which
    is a different frame unless B_1 lies in the vertical plane of A_1. Everything that
    matters (J1^-1 J2, det J1, det J2) is frame-independent; J1, J2 themselves are not.

    Returns ``(n1, s1, r1, beta1, gamma1)`` (vectors (..., 3); angles NaN for "plane")."""
    A1 = np.asarray(base_anchor, dtype=float)
    l1 = np.asarray(l1, dtype=float)
    r1 = l1 / np.linalg.norm(l1, axis=-1, keepdims=True)
    if mode == "rpy":
        alpha1 = np.arctan2(A1[1], A1[0])
        rp = np.einsum("ij,...j->...i", rot_z(-alpha1), r1)  # (s_b c_g, -s_g, c_b c_g)
        gamma1 = -np.arcsin(np.clip(rp[..., 1], -1.0, 1.0))
        beta1 = np.arctan2(rp[..., 0], rp[..., 2])
        R1 = rotation_zyx(np.full_like(beta1, alpha1), beta1, gamma1)
        return R1[..., :, 0], R1[..., :, 1], r1, beta1, gamma1
    if mode == "plane":
        n = A1 - np.einsum("...i,i->...", r1, A1)[..., None] * r1
        n1 = n / np.linalg.norm(n, axis=-1, keepdims=True)
        s1 = np.cross(r1, n1)
        nan = np.full(r1.shape[:-1], np.nan)
        return n1, s1, r1, nan, nan
    raise ValueError(mode)


@dataclass
class LSMSystem:
    """The LSM velocity system ``J1 ldot = J2 Pdot`` (Eqs. 28-35), Pdot = [pdot; omega].

    ``J1`` (..., 6, 6) lower triangular, diag = leg lengths (Eq. 31); ``J2`` (..., 6, 6)
    with blocks ``J21 = J2[:3, :3]`` (Eq. 33), ``J23 = J2[:3, 3:]`` (Eq. 35), ``J22 =
    J2[3:, 3:]`` (Eq. 34) and ``lower_left = J2[3:, :3]`` (zero when the q_j are right);
    ``q`` (..., 7) = q_1..q_7 (Eq. 36), ``k`` (..., 4) = k_1..k_4 (Eq. 37), ``e, g, h``
    (..., 6) = l_i.n_1, l_i.s_1, l_i.r_1 (Eq. 29; index 0 is leg 1); ``lengths`` (..., 6);
    the frame ``n1, s1, r1``."""

    J1: np.ndarray
    J2: np.ndarray
    J21: np.ndarray
    J22: np.ndarray
    J23: np.ndarray
    lower_left: np.ndarray
    q: np.ndarray
    k: np.ndarray
    e: np.ndarray
    g: np.ndarray
    h: np.ndarray
    lengths: np.ndarray
    n1: np.ndarray
    s1: np.ndarray
    r1: np.ndarray


def _lsm_raw(base, platform, pose, frame):
    """Rows of Eqs. (24) and (28) before the elimination."""
    pose = np.asarray(pose, dtype=float)
    l = cable_vectors(base, platform, pose)  # (..., 6, 3), A_i -> B_i
    L = np.linalg.norm(l, axis=-1)
    R = rotation_zyx(pose[..., 3], pose[..., 4], pose[..., 5])
    b = np.einsum("...jk,mk->...mj", R, np.asarray(platform, dtype=float))  # b_i = R b'_i
    b1 = b[..., 0, :]
    b1i = b - b1[..., None, :]  # B_1 -> B_i
    n1, s1, r1, _, _ = leg_frame(np.asarray(base, dtype=float)[0], l[..., 0, :], frame)
    e = np.einsum("...ij,...j->...i", l, n1)
    g = np.einsum("...ij,...j->...i", l, s1)
    h = np.einsum("...ij,...j->...i", l, r1)
    shape = pose.shape[:-1]
    J1raw = np.zeros(shape + (6, 6))
    J1raw[..., np.arange(6), np.arange(6)] = L
    J1raw[..., 1:, 0] = -h[..., 1:]
    lin = e[..., :, None] * n1[..., None, :] + g[..., :, None] * s1[..., None, :]
    ang = (e[..., :, None] * np.cross(b1, n1)[..., None, :] + g[..., :, None] * np.cross(b1, s1)[..., None, :]
           + np.cross(b1i, l))
    lin[..., 0, :] = l[..., 0, :]
    ang[..., 0, :] = np.cross(b1, l[..., 0, :])
    J2raw = np.concatenate([lin, ang], axis=-1)
    return J1raw, J2raw, e, g, h, L, n1, s1, r1, l, b1i


def lsm_system(base, platform, pose, frame="rpy", signs="reconstructed"):
    """LSM matrices J1, J2 of Su et al. Eqs. (30)-(37).

    Rows: leg 1, ``l_1 ldot_1 = l_1^T pdot + (b_1 x l_1)^T omega`` (Eq. 24); legs i >= 2,
    Eq. (28): ``l_i ldot_i - h_i ldot_1 = (e_i n_1 + g_i s_1)^T pdot + (e_i b_1 x n_1 +
    g_i b_1 x s_1 + b_1i x l_i)^T omega``. Then row operations eliminate the pdot part of
    rows 4-6: row3 += q_1 row2, row(j+3) += q_(j+1) row2 + q_(j+4) row3 (j = 1, 2, 3).

    ``signs="reconstructed"`` (default) uses the minus signs the extraction lost::

        k_j = -e_(j+2) / e_2             (j = 1..4)            Eq. (37)
        q_1 = k_1,  q_(j+4) = -(g_(j+3) + k_(j+1) g_2) / (g_3 + k_1 g_2),
        q_(j+1) = q_(j+4) q_1 + k_(j+1)   (j = 1, 2, 3)        Eq. (36)

    and J1's first column ``-h_2, -(h_3 + q_1 h_2), ...`` (Eq. 31). ``signs="as-extracted"``
    takes every printed sign literally (all +); it does *not* zero the lower-left block and
    J1^-1 J2 is then not the Jacobian (kept to document the misprint)."""
    J1raw, J2raw, e, g, h, L, n1, s1, r1, _, _ = _lsm_raw(base, platform, pose, frame)
    if signs == "reconstructed":
        sk = -1.0
        sq = -1.0
    elif signs == "as-extracted":
        sk = 1.0
        sq = 1.0
        J1raw = J1raw.copy()
        J1raw[..., 1:, 0] *= -1.0
    else:
        raise ValueError(signs)
    e2, e3, g2, g3 = e[..., 1], e[..., 2], g[..., 1], g[..., 2]
    k = sk * e[..., 2:6] / e2[..., None]  # k_1..k_4
    q1 = k[..., 0]
    den = g3 + k[..., 0] * g2
    qb = sq * (g[..., 3:6] + k[..., 1:4] * g2[..., None]) / den[..., None]  # q_5, q_6, q_7
    qa = qb * q1[..., None] + k[..., 1:4]  # q_2, q_3, q_4
    q = np.concatenate([q1[..., None], qa, qb], axis=-1)
    shape = np.shape(q1)
    Q = np.broadcast_to(np.eye(6), shape + (6, 6)).copy()
    Q[..., 2, 1] = q1
    Q[..., 3:6, 1] = qa
    Q[..., 3:6, 2] = qb
    J1 = Q @ J1raw
    J2 = Q @ J2raw
    return LSMSystem(J1=J1, J2=J2, J21=J2[..., :3, :3], J22=J2[..., 3:, 3:], J23=J2[..., :3, 3:],
                     lower_left=J2[..., 3:, :3], q=q, k=k, e=e, g=g, h=h, lengths=L, n1=n1, s1=s1, r1=r1)


def lsm_inverse_jacobian(base, platform, pose, frame="rpy"):
    """``J1^-1 J2`` (..., 6, 6): ``ldot = J1^-1 J2 [pdot; omega]``; equals the standard
    Jacobian of Eq. (14). (The paper prints ``J = J1 J2^-1``, Eq. 30, which is neither this
    nor the forward Jacobian.)"""
    s = lsm_system(base, platform, pose, frame)
    return np.linalg.solve(s.J1, s.J2)


def lsm_forward_jacobian(base, platform, pose, frame="rpy"):
    """``J2^-1 J1`` (..., 6, 6): ``[pdot; omega] = J2^-1 J1 ldot`` (the forward Jacobian)."""
    s = lsm_system(base, platform, pose, frame)
    return np.linalg.solve(s.J2, s.J1)


def det_j1(base, platform, pose):
    """Eq. (38): ``det J1 = l_1 l_2 ... l_6`` (product of the straight cable lengths)."""
    return np.prod(cable_ik(base, platform, pose)[0], axis=-1)


#: Eq. (39): the ten (j, k) pairs (1-based legs) and their Laplace signs (-1)^(1+j+k).
EQ39_TERMS = tuple(((j, k), (-1) ** (1 + j + k)) for j in range(2, 7) for k in range(j + 1, 7))


def det_j2_eq39(base, platform, pose):
    """Eq. (39): ``det J2 = sum_(j<k) (-1)^(1+j+k) [l_1 . (l_j x l_k)] [(b_1a x l_a) .
    ((b_1b x l_b) x (b_1c x l_c))]`` over the ten pairs {j, k} of legs 2..6, {a < b < c}
    the other three. This is the Laplace expansion (along the pdot columns) of the 6x6
    determinant with rows ``[l_i^T, (b_1i x l_i)^T]``; the extracted text lost the minus
    signs of the (4,6), (3,5), (2,6), (2,4) terms. No divisions: robust everywhere, and
    ``det J2 = l_1...l_6 det J``."""
    _, _, _, _, _, _, _, _, _, l, b1i = _lsm_raw(base, platform, pose, "rpy")
    mom = np.cross(b1i, l)
    total = 0.0
    for (j, k), sgn in EQ39_TERMS:
        a, b, c = [m for m in range(2, 7) if m not in (j, k)]
        t1 = np.einsum("...i,...i->...", l[..., 0, :], np.cross(l[..., j - 1, :], l[..., k - 1, :]))
        t2 = np.einsum("...i,...i->...", mom[..., a - 1, :], np.cross(mom[..., b - 1, :], mom[..., c - 1, :]))
        total = total + sgn * t1 * t2
    return total


def det_j2(base, platform, pose, frame="rpy"):
    """``det J2 = det(J21) det(J22)`` (Eqs. 32-34, block triangular after the elimination);
    ``det J21 = l_1 . (l_2 x l_3)``. Divides by e_2 and g_3 + k_1 g_2 (see the note)."""
    s = lsm_system(base, platform, pose, frame)
    return np.linalg.det(s.J21) * np.linalg.det(s.J22)


def lsm_sensor_angles(base, platform, pose):
    """The two extra sensor angles ``(beta_1, gamma_1)`` of leg 1 (Eqs. 16-18, RPY frame)."""
    l = cable_vectors(base, platform, pose)
    _, _, _, b, g = leg_frame(np.asarray(base, dtype=float)[0], l[..., 0, :], "rpy")
    return np.stack([b, g], axis=-1)


def lsm_sensor_rates(base, platform, pose, twist):
    """Eq. (27): ``thetadot_1 = (1/l_1) (G^T G)^-1 G^T (pdot + omega x b_1)`` with
    ``rdot_1 = G thetadot_1``, ``G = [cos(gamma_1) n_1, -s_1]`` and thetadot_1 =
    (beta_1_dot, gamma_1_dot). (The paper prints ``[(1/c_1) n_1^T; s_1^T]``: the sign of the
    s_1 row depends on the sign convention of gamma_1.) ``twist`` = [pdot; omega] (..., 6)."""
    pose = np.asarray(pose, dtype=float)
    twist = np.asarray(twist, dtype=float)
    l = cable_vectors(base, platform, pose)
    n1, s1, _, _, g1 = leg_frame(np.asarray(base, dtype=float)[0], l[..., 0, :], "rpy")
    R = rotation_zyx(pose[..., 3], pose[..., 4], pose[..., 5])
    b1 = np.einsum("...jk,k->...j", R, np.asarray(platform, dtype=float)[0])
    v = twist[..., :3] + np.cross(twist[..., 3:], b1)
    L1 = np.linalg.norm(l[..., 0, :], axis=-1)
    bd = np.einsum("...i,...i->...", n1, v) / (np.cos(g1) * L1)
    gd = -np.einsum("...i,...i->...", s1, v) / L1
    return np.stack([bd, gd], axis=-1)


# --------------------------------------------------------------------------------------
# singular poses
# --------------------------------------------------------------------------------------
def find_singular_pose(base, platform, pose0, direction, s_lo, s_hi, xtol=1e-14):
    """Root ``s*`` of ``det J(pose0 + s direction)`` in [s_lo, s_hi] (Brent; the bracket
    must contain a sign change). Returns ``(pose, s*)``."""
    pose0 = np.asarray(pose0, dtype=float)
    direction = np.asarray(direction, dtype=float)

    def f(s):
        return float(np.linalg.det(cable_jacobian(base, platform, pose0 + s * direction)))

    s = optimize.brentq(f, s_lo, s_hi, xtol=xtol, rtol=4 * np.finfo(float).eps)
    return pose0 + s * direction, s


# --------------------------------------------------------------------------------------
# force singularity (Eq. 45)
# --------------------------------------------------------------------------------------
@dataclass
class ForceFeasibility:
    """``tensions`` (..., m) NNLS solution of ``J^T f = w, f >= 0``; ``residual`` (...)
    ``|J^T f - w|``; ``relative_residual`` residual / |w|; ``feasible`` (...) relative
    residual <= rtol (no force singularity); ``tensions_exact`` (..., m) the unique
    unconstrained solution for m = 6 (NaN otherwise); ``min_tension_exact`` its minimum
    (the margin: feasible iff >= 0 when J is regular)."""

    tensions: np.ndarray
    residual: np.ndarray
    relative_residual: np.ndarray
    feasible: np.ndarray
    tensions_exact: np.ndarray
    min_tension_exact: np.ndarray


def force_feasibility(base, platform, pose, wrench=None, rtol=1e-9):
    """Force-singularity test of Su et al. section 3.2 (Eq. 45): solve ``J^T f = w`` with
    ``f >= 0`` by NNLS (``scipy.optimize.nnls``) and check that the residual is zero. The
    default wrench is the cabin weight (:func:`fast_weight_wrench`)."""
    pose = np.asarray(pose, dtype=float)
    w = fast_weight_wrench() if wrench is None else np.asarray(wrench, dtype=float)
    J = cable_jacobian(base, platform, pose)
    shape, m = J.shape[:-2], J.shape[-2]
    Jf = J.reshape((-1,) + J.shape[-2:])
    wf = np.broadcast_to(w, shape + (6,)).reshape(-1, 6)
    f = np.empty((Jf.shape[0], m))
    r = np.empty(Jf.shape[0])
    for i in range(Jf.shape[0]):
        f[i], r[i] = optimize.nnls(Jf[i].T, wf[i])
    wn = np.linalg.norm(wf, axis=-1)
    rel = r / np.where(wn > 0, wn, 1.0)
    if m == 6:
        with np.errstate(all="ignore"):
            try:
                fe = np.linalg.solve(np.swapaxes(Jf, -1, -2), wf[..., None])[..., 0]
            except np.linalg.LinAlgError:
                fe = np.array([np.linalg.lstsq(Ji.T, wi, rcond=None)[0] for Ji, wi in zip(Jf, wf)])
    else:
        fe = np.full((Jf.shape[0], m), np.nan)
    return ForceFeasibility(tensions=f.reshape(shape + (m,)), residual=r.reshape(shape),
                            relative_residual=rel.reshape(shape), feasible=(rel <= rtol).reshape(shape),
                            tensions_exact=fe.reshape(shape + (m,)), min_tension_exact=fe.min(axis=-1).reshape(shape))


# --------------------------------------------------------------------------------------
# scans
# --------------------------------------------------------------------------------------
def singularity_scan(base, platform, poses, wrench=None):
    """Kinematic and force-singularity metrics over a pose set (N, 6) (Figs. 4, 6; Eqs. 38-45).

    Returns a dict of (N,) arrays: ``det`` (det J, m^3), ``det_j1`` (Eq. 38, m^6),
    ``det_j2`` (Eq. 39, m^9), ``sigma_min``, ``condition``, ``nnls_residual`` (relative),
    ``feasible``, ``min_tension`` (N, of the unique solution)."""
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    jm = jacobian_metrics(base, platform, poses)
    ff = force_feasibility(base, platform, poses, wrench)
    return {"det": jm.det, "det_j1": det_j1(base, platform, poses), "det_j2": det_j2_eq39(base, platform, poses),
            "sigma_min": jm.sigma_min, "condition": jm.condition, "nnls_residual": ff.relative_residual,
            "feasible": ff.feasible, "min_tension": ff.min_tension_exact}


def workspace_minimum(fun, lo, hi, n=1024, seed=0, n_refine=4):
    """Global minimum of a scalar pose function over the box [lo, hi] (6-D): a scrambled
    Sobol sample of ``n`` poses (``fun`` must accept (N, 6)) followed by bounded L-BFGS-B
    refinement (in unit-box coordinates) from the ``n_refine`` best samples. Returns
    ``(value, pose)``. A sampling search: it can miss a narrow minimum, say so."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    span = np.where(hi > lo, hi - lo, 1.0)
    u = qmc.Sobol(6, scramble=True, seed=seed).random(n)
    P = lo + u * (hi - lo)
    vals = np.asarray(fun(P), dtype=float)
    best_v, best_p = float(np.min(vals)), P[int(np.argmin(vals))]
    for i in np.argsort(vals)[:n_refine]:
        res = optimize.minimize(lambda x: float(np.asarray(fun((lo + x * span)[None]))[0]), u[i],
                                method="L-BFGS-B", bounds=[(0.0, 1.0 if hi[j] > lo[j] else 0.0) for j in range(6)])
        if res.fun < best_v:
            best_v, best_p = float(res.fun), lo + res.x * span
    return best_v, best_p


# --------------------------------------------------------------------------------------
# reproductions (Su et al. 2001, section 3)
# --------------------------------------------------------------------------------------
_T200 = np.linspace(0.0, 200.0, 401)


def _eq38_ratio():
    base, plat = fast_geometry()
    poses = fast_trajectory(_T200[::50])
    s = lsm_system(base, plat, poses)
    return float(np.max(np.abs(np.linalg.det(s.J1) / det_j1(base, plat, poses) - 1.0)) + 1.0)


def _eq39_ratio():
    base, plat = fast_geometry()
    poses = fast_trajectory(_T200[::50])
    return float(np.max(np.abs(det_j2(base, plat, poses) / det_j2_eq39(base, plat, poses) - 1.0)) + 1.0)


def _lower_left(signs):
    base, plat = fast_geometry()
    s = lsm_system(base, plat, fast_trajectory(100.0), signs=signs)
    return float(np.max(np.abs(s.lower_left)) / np.max(np.abs(s.J21)))


def _eq30_printed():
    base, plat = fast_geometry()
    pose = fast_trajectory(100.0)
    s = lsm_system(base, plat, pose)
    J = cable_jacobian(base, plat, pose)
    P = s.J1 @ np.linalg.inv(s.J2)
    Ji = np.linalg.inv(J)
    return {"|J1 J2^-1 - J| / |J|": float(np.linalg.norm(P - J) / np.linalg.norm(J)),
            "|J1 J2^-1 - J^-1| / |J^-1|": float(np.linalg.norm(P - Ji) / np.linalg.norm(Ji))}


def _eq30_reconstructed():
    base, plat = fast_geometry()
    pose = fast_trajectory(100.0)
    J = cable_jacobian(base, plat, pose)
    return float(np.linalg.norm(lsm_inverse_jacobian(base, plat, pose) - J) / np.linalg.norm(J))


def _eq40_values():
    base, plat = fast_geometry()
    poses = fast_trajectory(_T200)
    d2 = det_j2_eq39(base, plat, poses)
    d = np.linalg.det(cable_jacobian(base, plat, poses))
    return {"det_J2_min_m9": float(d2.min()), "det_J2_min_cm9": float(d2.min() * 1e18),
            "det_J_min_m3": float(d.min()), "det_J_min_cm3": float(d.min() * 1e6),
            "det_J_home_m3": float(d[0])}


def _tracking_box_min_det():
    base, plat = fast_geometry()
    lo, hi = fast_workspace_box("tracking")
    v, _ = workspace_minimum(lambda P: np.linalg.det(cable_jacobian(base, plat, P)), lo, hi, n=512, n_refine=2)
    return v


def _force_trajectory_residual():
    base, plat = fast_geometry()
    ff = force_feasibility(base, plat, fast_trajectory(_T200[::4]))
    return float(ff.relative_residual.max())


def _first_singular_time_200min():
    base, plat = fast_geometry()
    t = np.linspace(0.0, 12000.0, 12001)
    d = np.linalg.det(cable_jacobian(base, plat, fast_trajectory(t)))
    i = int(np.flatnonzero(np.sign(d[:-1]) != np.sign(d[1:]))[0])
    f = lambda s: float(np.linalg.det(cable_jacobian(base, plat, fast_trajectory(s))))  # noqa: E731
    return optimize.brentq(f, t[i], t[i + 1])


VALUES = {
    "Eq. (38): det(J1) = l1 l2 l3 l4 l5 l6 (ratio det J1 / prod l)": _eq38_ratio,
    "Eq. (39): det(J2) = det(J21) det(J22) = ten-term expansion (ratio)": _eq39_ratio,
    "Eqs. (36)-(37) with reconstructed signs: pdot block of rows 4-6 of J2 eliminated "
                "(max |J2[3:, :3]| / max |J21|)": lambda: _lower_left("reconstructed"),
    "Eqs. (36)-(37) with the signs as extracted (all +): max |J2[3:, :3]| / max |J21|": lambda: _lower_left("as-extracted"),
    "Eq. (30): J = J1 J2^-1 used as ldot = J Pdot (Eq. 14)": _eq30_printed,
    "Eq. (30) read as J = J1^-1 J2: equals the standard Jacobian (relative difference)": _eq30_reconstructed,
    "Eq. (40): det(J2)_min along the example trajectory = 1.131 x 10^5 (exponent sign "
                "possibly lost: 10^-5)": _eq40_values,
    "Section 3.1: det(J2) > 0 over the six-dimensional tracking workspace (min det J, m^3)": _tracking_box_min_det,
    "Section 3.2: no force singularity (Eq. 45 NNLS residual zero) along the trajectory": _force_trajectory_residual,
    "Eq. (41): cabin weight 1.96e5 N": lambda: float(-fast_weight_wrench()[2]),
    "Singularity-free example trajectory if 't = 200 min' (Fig. 4 caption) is taken "
                "literally: first time det J = 0 (s)": _first_singular_time_200min,
}
