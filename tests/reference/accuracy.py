"""Kinematic accuracy: Su et al. (2001) Sec. 5, Eqs. (47)-(53), plus Monte Carlo and the H4.

Linear error model (reconstructed Eqs. 49-51)
---------------------------------------------
The commanded lengths are the straight-line lengths of the nominal geometry at the nominal
pose. In reality cable i is longer by ``dl_i`` (the "generalised length error", Eq. 47:
the sag approximation error, 10 cm) and the joint centres sit at ``a_i + da_i`` (world
frame) and ``b_i + db_i`` (platform frame) (Eq. 48: 1 cm). Linearising the closure
``|p + R (b_i + db_i) - (a_i + da_i)| = l_i + dl_i`` about the nominal pose gives

    J_l dx + D dp = dl,    D row i = [ ... u_i^T R (cols of db_i) , -u_i^T (cols of da_i) ... ]

with ``J_l`` the 6 x 6 Jacobian of Eq. (50), rows ``[u_i^T, ((R b_i) x u_i)^T]`` and
``dx = [dp_xyz; phi]`` (phi: small rotation vector in the world frame). Hence

    dx = J_l^-1 dl + J_p dp,    J_p = -J_l^-1 D   (6 x 36, Eq. 51),

where ``dp`` stacks, cable by cable, ``[db_i (3, platform frame), da_i (3, world)]``.
The worst case over independent error signs bounded by |dl_i| <= dl, |dp_j| <= dp is
(Eq. 49 read as a bound) ``|E_k| <= dl sum_i |J_l^-1|_ki + dp sum_j |J_p|_kj``, attained
by choosing each error's sign; that is ``accuracy_bound``.

Everything is SI (m, rad). Pose errors are ``[dx, dy, dz, phi_x, phi_y, phi_z]``; the
orientation part is a rotation vector, not ZYX angle differences (``euler_errors`` converts).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .kinematics import cable_ik, cable_jacobian, h4_ball_joints, h4_dB_dtheta, h4_ik
from .trajectory import FAST_HOME as FAST_HOME_POSE
from .trajectory import (
    fast_2001_geometry,
    fast_2001_trajectory,
    pose_error,
    pose_grid,
    pose_to_rotation,
    rotation_to_pose,
    rotvec_to_matrix,
    zyx_rate_matrix,
)

#: Su et al. Eq. (53) as printed: [x, y, z (cm), three orientation errors (rad)].
SU2001_EMAX_PRINTED = np.array([5.94, 12.79, 42.33, 0.1164, 0.0674, 0.0047])
#: The same in SI (m, rad).
SU2001_EMAX_SI = SU2001_EMAX_PRINTED * np.array([0.01, 0.01, 0.01, 1.0, 1.0, 1.0])
#: Eq. (47): generalised length error (approximation error, Eq. 13) 10 cm; Eq. (48): 1 cm.
SU2001_DL = 0.10
SU2001_DP = 0.01


# --------------------------------------------------------------------------------------
# helpers: batched anchors
# --------------------------------------------------------------------------------------
def _cable_state(base, platform, p, R):
    """(rb, l, n, u) for anchors that may be batched: base/platform (..., m, 3)."""
    rb = np.einsum("...jk,...mk->...mj", R, platform)
    l = p[..., None, :] + rb - base
    n = np.linalg.norm(l, axis=-1)
    return rb, l, n, l / n[..., None]


def _jac_from(rb, u):
    return np.concatenate([u, np.cross(rb, u)], axis=-1)


def _solve_step(J, r):
    """Gauss-Newton step solving J d = -r (square) or the normal equations (m > 6)."""
    if J.shape[-2] == J.shape[-1]:
        return np.linalg.solve(J, -r[..., None])[..., 0]
    JT = np.swapaxes(J, -1, -2)
    return np.linalg.solve(JT @ J, -(JT @ r[..., None]))[..., 0]


@dataclass
class CableFK:
    """Result of ``cable_fk``."""

    poses: np.ndarray  # (..., 6)
    rotations: np.ndarray  # (..., 3, 3)
    residuals: np.ndarray  # (..., m): |l_i(pose)| - target chord length
    converged: np.ndarray  # (...,) bool
    iterations: int


def cable_fk(base, platform, lengths, pose0, tol=1e-11, max_iter=50, sag_offset=None, rotation0=None):
    """Straight-line forward kinematics by Newton / Gauss-Newton (Eqs. 9-12 inverted).

    Solves ``|p + R b_i - a_i| = lengths_i - s_i(pose)`` for the pose, where ``s`` is an
    optional sag offset function (pose (..., 6) -> (..., m): paid-out length minus chord
    length; None = straight cables). Updates are ``p += dp``, ``R <- exp([phi]x) R`` so the
    iteration has no Euler singularity. Anchors may be batched ((..., m, 3)), as may lengths
    and the start pose (``rotation0`` optionally gives the start rotation matrix directly).
    Stops when every |residual| < tol (m). With m > 6 the result is the least-squares pose
    (an approximation: real redundant cable robots distribute tension, not length error).
    """
    base = np.asarray(base, dtype=float)
    platform = np.asarray(platform, dtype=float)
    L = np.asarray(lengths, dtype=float)
    pose0 = np.asarray(pose0, dtype=float)
    shape = np.broadcast_shapes(L.shape[:-1], pose0.shape[:-1], base.shape[:-2], platform.shape[:-2])
    p = np.array(np.broadcast_to(pose0[..., :3], shape + (3,)))
    R0 = pose_to_rotation(pose0) if rotation0 is None else np.asarray(rotation0, dtype=float)
    R = np.array(np.broadcast_to(R0, shape + (3, 3)))
    it = 0
    while True:
        target = L if sag_offset is None else L - sag_offset(rotation_to_pose(p, R))
        rb, l, n, u = _cable_state(base, platform, p, R)
        res = n - target
        if np.max(np.abs(res), initial=0.0) < tol or it >= max_iter:
            break
        d = _solve_step(_jac_from(rb, u), res)
        p = p + d[..., :3]
        R = rotvec_to_matrix(d[..., 3:]) @ R
        it += 1
    conv = np.max(np.abs(res), axis=-1) < max(tol * 10, 1e-9)
    return CableFK(rotation_to_pose(p, R), R, res, conv, it)


# --------------------------------------------------------------------------------------
# Su et al. Eqs. (49)-(51)
# --------------------------------------------------------------------------------------
@dataclass
class ErrorJacobians:
    J_l: np.ndarray  # (..., m, 6)  Eq. (50)
    J_l_inv: np.ndarray  # (..., 6, m)  inverse (pseudo-inverse for m > 6)
    D: np.ndarray  # (..., m, 6m)  anchor-error to length-mismatch map
    J_p: np.ndarray  # (..., 6, 6m)  Eq. (51): -J_l^-1 D


def error_jacobians(base, platform, pose):
    """``J_l`` (Eq. 50), ``J_l^-1``, ``D`` and ``J_p = -J_l^-1 D`` (Eq. 51) at a pose.

    Column order of ``D``/``J_p``: for cable i, columns 6i..6i+2 are the platform-anchor
    error ``db_i`` (platform frame) and 6i+3..6i+5 the base-anchor error ``da_i`` (world)."""
    base = np.asarray(base, dtype=float)
    platform = np.asarray(platform, dtype=float)
    pose = np.asarray(pose, dtype=float)
    m = base.shape[-2]
    R = pose_to_rotation(pose)
    J = cable_jacobian(base, platform, pose)
    u = J[..., :3]
    uR = np.einsum("...mj,...jk->...mk", u, R)  # u_i^T R
    D = np.zeros(pose.shape[:-1] + (m, 6 * m))
    for i in range(m):
        D[..., i, 6 * i : 6 * i + 3] = uR[..., i, :]
        D[..., i, 6 * i + 3 : 6 * i + 6] = -u[..., i, :]
    Jinv = np.linalg.inv(J) if m == 6 else np.linalg.pinv(J)
    return ErrorJacobians(J, Jinv, D, -Jinv @ D)


def _per_entry(x, m, per):
    """Broadcast a tolerance to (m,) or (m*per,) entries."""
    x = np.asarray(x, dtype=float)
    if x.ndim == 0:
        return np.full(m * per, float(x))
    if x.shape == (m,) and per > 1:
        return np.repeat(x, per)
    return x.reshape(-1)


@dataclass
class AccuracyBound:
    """Result of ``accuracy_bound``; every array has the pose's leading shape."""

    worst: np.ndarray  # (..., 6) worst-case |E| (m, rad)
    from_lengths: np.ndarray  # (..., 6) dl part
    from_anchors: np.ndarray  # (..., 6) dp part
    jacobians: ErrorJacobians = field(repr=False)


def accuracy_bound(base, platform, pose, dl=SU2001_DL, dp=SU2001_DP, dp_platform=None, dp_base=None):
    """Worst-case pose error over error signs, Su et al. Eq. (49) with Eqs. (50)-(51).

    ``|E_k| <= sum_i |J_l^-1|_ki dl_i + sum_j |J_p|_kj dp_j``: the bound on each pose
    component when every length error is within +-dl (scalar or (m,)) and every anchor
    coordinate error within +-dp. ``dp_platform`` / ``dp_base`` (scalar, (m,) or (m, 3))
    override ``dp`` for the cabin / base joints. pose (6,) or (N, 6). Each component's
    bound is attained by its own sign pattern (they are not attained simultaneously).
    """
    base = np.asarray(base, dtype=float)
    m = base.shape[-2]
    jac = error_jacobians(base, platform, pose)
    dlv = _per_entry(dl, m, 1)
    dpp = _per_entry(dp if dp_platform is None else dp_platform, m, 3).reshape(m, 3)
    dpb = _per_entry(dp if dp_base is None else dp_base, m, 3).reshape(m, 3)
    dpv = np.concatenate([dpp, dpb], axis=-1).reshape(-1)
    a = np.abs(jac.J_l_inv) @ dlv
    b = np.abs(jac.J_p) @ dpv
    return AccuracyBound(a + b, a, b, jac)


@dataclass
class AccuracyAlong:
    poses: np.ndarray  # (N, 6)
    worst: np.ndarray  # (N, 6)
    emax: np.ndarray  # (6,) component-wise max over the poses (the paper's E_max)
    argmax: np.ndarray  # (6,) index of the pose attaining it


def accuracy_along(base, platform, poses, **kw):
    """``accuracy_bound`` over a set of poses (trajectory samples or a grid) and the
    component-wise maximum, the quantity Su et al. report as E_max (Eq. 53)."""
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    w = accuracy_bound(base, platform, poses, **kw).worst
    return AccuracyAlong(poses, w, w.max(axis=0), w.argmax(axis=0))


def worst_corner_fk(base, platform, pose, dl=SU2001_DL, dp=SU2001_DP):
    """Exact (nonlinear) error at each component's linear worst-case corner.

    For component k the errors take the signs of row k of ``J_l^-1`` and ``J_p`` at full
    tolerance; the perturbed robot is solved by ``cable_fk``. Returns ``(errors (6, 6),
    attained (6,))`` with ``errors[k]`` the full pose error of corner k and ``attained[k] =
    |errors[k, k]|`` to compare with ``accuracy_bound(...).worst[k]``: at Su's tolerances the
    linear bound underestimates the exact corner error by up to about 26 % on the FAST
    trajectory (rotations of 0.2 rad are not small). One pose (6,)."""
    base = np.asarray(base, dtype=float)
    platform = np.asarray(platform, dtype=float)
    pose = np.asarray(pose, dtype=float)
    m = base.shape[0]
    jac = error_jacobians(base, platform, pose)
    sl = np.sign(jac.J_l_inv) * dl  # (6, m)
    sp = (np.sign(jac.J_p) * dp).reshape(6, m, 6)
    L0 = cable_ik(base, platform, pose)[0]
    fk = cable_fk(base + sp[..., 3:], platform + sp[..., :3], L0 + sl, pose)
    err = pose_error(fk.poses, pose)
    return err, np.abs(np.diagonal(err))


def worst_case_lower_bounds(base, platform, pose, dl=SU2001_DL):
    """Geometry-free lower bound on the worst-case error from length errors alone.

    Row k of J_l^-1, r_k, satisfies ``r_k . J_l[:, k] = 1`` so ``sum_i |r_ki| >=
    1 / max_i |J_l[i, k]|``. Position columns are unit-vector components (|.| <= 1), so the
    worst-case position error is >= dl whatever the geometry; orientation columns are
    ``((R b_i) x u_i)_k`` with |.| <= |b_i|, so the orientation error is >= dl / max|b_i|.
    Returns (pose-specific bound (..., 6), universal bound (6,))."""
    J = cable_jacobian(base, platform, pose)
    pose_specific = dl / np.max(np.abs(J), axis=-2)
    bmax = np.max(np.linalg.norm(np.asarray(platform, dtype=float), axis=-1))
    universal = np.array([dl, dl, dl, dl / bmax, dl / bmax, dl / bmax])
    return pose_specific, universal


def euler_errors(pose, dx):
    """Convert pose errors ``[dp, phi]`` to ``[dp, d(alpha, beta, gamma)]`` (first order):
    ``d(angles) = E(alpha, beta)^-1 phi`` (see ``trajectory.zyx_rate_matrix``)."""
    pose, dx = np.asarray(pose, dtype=float), np.asarray(dx, dtype=float)
    E = zyx_rate_matrix(pose[..., 3], pose[..., 4])
    dang = np.linalg.solve(E, dx[..., 3:, None])[..., 0]
    return np.concatenate([dx[..., :3], dang], -1)


# --------------------------------------------------------------------------------------
# Monte Carlo
# --------------------------------------------------------------------------------------
@dataclass
class MonteCarlo:
    """Result of ``monte_carlo_accuracy`` / ``h4_monte_carlo_accuracy``."""

    samples: np.ndarray  # (n, k) pose errors
    rms: np.ndarray  # (k,) per-component RMS
    rms_position: float  # sqrt(mean |dp_xyz|^2)
    percentiles: dict  # {q: (k,) percentile of |component|}, plus "position": {q: value}
    convergence: dict  # {"n": (c,), "rms": (c, k), "stderr": (c, k), "rms_position": (c,)}
    requirement_rms: float | None = None
    meets_requirement: bool | None = None
    sigma_scale_for_requirement: float | None = None  # linear model: scale all sigmas by this
    converged: np.ndarray | None = None  # (n,) FK convergence flags (method "fk")


def _draw(rng, shape, sigma, distribution):
    sigma = np.asarray(sigma, dtype=float)
    if distribution == "normal":
        return rng.standard_normal(shape) * sigma
    if distribution == "uniform":  # same standard deviation: U(-sqrt(3) s, sqrt(3) s)
        return rng.uniform(-1.0, 1.0, shape) * np.sqrt(3.0) * sigma
    raise ValueError("distribution must be 'normal' or 'uniform'")


def _summarise(samples, pos_cols, percentiles, requirement_rms):
    n = samples.shape[0]
    sq = samples**2
    rms = np.sqrt(sq.mean(0))
    pos_sq = sq[:, pos_cols].sum(-1)
    rms_pos = float(np.sqrt(pos_sq.mean()))
    pct = {q: np.percentile(np.abs(samples), q, axis=0) for q in percentiles}
    pct["position"] = {q: float(np.percentile(np.sqrt(pos_sq), q)) for q in percentiles}
    ns = np.unique(np.clip(np.round(np.geomspace(min(10, n), n, 12)).astype(int), 1, n))
    c_rms, c_se, c_pos = [], [], []
    for k in ns:
        ms = sq[:k].mean(0)
        r = np.sqrt(ms)
        # delta method: se(sqrt(mean x^2)) = sd(x^2) / (2 rms sqrt(k))
        sd = sq[:k].std(0, ddof=1) if k > 1 else np.full(sq.shape[1], np.nan)
        with np.errstate(invalid="ignore", divide="ignore"):
            c_se.append(sd / (2 * r * np.sqrt(k)))
        c_rms.append(r)
        c_pos.append(np.sqrt(pos_sq[:k].mean()))
    conv = {"n": ns, "rms": np.array(c_rms), "stderr": np.array(c_se), "rms_position": np.array(c_pos)}
    meets = scale = None
    if requirement_rms is not None:
        meets = bool(rms_pos <= requirement_rms)
        scale = float(requirement_rms / rms_pos) if rms_pos > 0 else np.inf
    return rms, rms_pos, pct, conv, meets, scale


def monte_carlo_accuracy(
    base,
    platform,
    pose,
    n=10000,
    sigma_l=SU2001_DL / 3.0,
    sigma_p=SU2001_DP / 3.0,
    seed=0,
    distribution="normal",
    method="linear",
    requirement_rms=0.010,
    percentiles=(50.0, 95.0, 99.0),
):
    """Statistical accuracy of a cable robot at one pose.

    Length errors ``dl_i`` (std ``sigma_l``, scalar or (m,)) and anchor-coordinate errors
    (std ``sigma_p``; platform anchors in the platform frame, base anchors in the world)
    are drawn independently, ``distribution`` "normal" or "uniform" (same std). The
    defaults read Su's tolerances (10 cm, 1 cm) as 3-sigma bounds. ``method``:
    "linear" -> ``dx = J_l^-1 dl + J_p dp`` (vectorised); "fk" -> the exact pose error of
    the perturbed robot by Newton forward kinematics (``cable_fk``) from the nominal pose.
    ``requirement_rms`` (m) is checked against the RMS position error (FAST: 10 mm RMS,
    the figure of the project brief, not stated in Su et al.). Deterministic for a seed.
    """
    base = np.asarray(base, dtype=float)
    platform = np.asarray(platform, dtype=float)
    pose = np.asarray(pose, dtype=float)
    m = base.shape[0]
    rng = np.random.default_rng(seed)
    dl = _draw(rng, (n, m), sigma_l, distribution)
    db = _draw(rng, (n, m, 3), sigma_p, distribution)
    da = _draw(rng, (n, m, 3), sigma_p, distribution)
    conv = None
    if method == "linear":
        jac = error_jacobians(base, platform, pose)
        dpv = np.concatenate([db, da], axis=-1).reshape(n, 6 * m)
        samples = dl @ jac.J_l_inv.T + dpv @ jac.J_p.T
    elif method == "fk":
        L0 = cable_ik(base, platform, pose)[0]
        fk = cable_fk(base + da, platform + db, L0 + dl, pose)
        samples = pose_error(fk.poses, pose)
        conv = fk.converged
    else:
        raise ValueError("method must be 'linear' or 'fk'")
    rms, rms_pos, pct, cv, meets, scale = _summarise(samples, [0, 1, 2], percentiles, requirement_rms)
    return MonteCarlo(samples, rms, rms_pos, pct, cv, requirement_rms, meets, scale, conv)


def linear_covariance(base, platform, pose, sigma_l, sigma_p):
    """Covariance of the linear pose error for independent errors with std sigma_l,
    sigma_p: ``sigma_l^2 J_l^-1 J_l^-T + sigma_p^2 J_p J_p^T`` (6, 6)."""
    jac = error_jacobians(base, platform, pose)
    return sigma_l**2 * jac.J_l_inv @ jac.J_l_inv.T + sigma_p**2 * jac.J_p @ jac.J_p.T


# --------------------------------------------------------------------------------------
# H4 (chapter Sec. 3): rod-length, rail-position and actuator tolerances
# --------------------------------------------------------------------------------------
def h4_chapter_example():
    """The chapter's example H4 (Sec. 3.2.2), as in ``CONVENTIONS.md`` (chapter units)."""
    qz = 42.0
    return dict(
        h=6.0,
        d=6.0,
        rail_origins=np.array([[-48.0, -48.0, 0.0], [-48.0, 48.0, 0.0], [6.0, 48.0, 0.0], [48.0, -6.0, 0.0]]),
        rail_dirs=np.tile([0.0, 0.0, 1.0], (4, 1)),
        rod_lengths=np.array([np.sqrt(3) * qz, np.sqrt(3) * qz, np.sqrt(2) * qz, np.sqrt(2) * qz]),
    )


def h4_closure(h, d, rail_origins, rail_dirs, rod_lengths, q, pose):
    """Closure residuals ``|A_i - B_i|^2 - M_i^2`` (chapter Eqs. 13-14), shape (..., 4);
    ``A_i = P_i + q_i z_i``. Geometry may be batched ((..., 4, 3), (..., 4))."""
    A = np.asarray(rail_origins, dtype=float) + np.asarray(q, dtype=float)[..., None] * np.asarray(rail_dirs, dtype=float)
    B = h4_ball_joints(h, d, pose)
    AB = B - A
    return np.einsum("...ij,...ij->...i", AB, AB) - np.asarray(rod_lengths, dtype=float) ** 2


def _h4_jx(h, d, rail_origins, rail_dirs, q, pose):
    A = np.asarray(rail_origins, dtype=float) + np.asarray(q, dtype=float)[..., None] * np.asarray(rail_dirs, dtype=float)
    AB = h4_ball_joints(h, d, pose) - A
    col4 = np.einsum("...ij,...ij->...i", AB, h4_dB_dtheta(h, pose))
    return np.concatenate([AB, col4[..., None]], axis=-1), AB


@dataclass
class H4FK:
    poses: np.ndarray  # (..., 4)
    residuals: np.ndarray  # (..., 4) closure residuals (length^2)
    converged: np.ndarray  # (...,)
    iterations: int


def h4_fk_newton(h, d, rail_origins, rail_dirs, rod_lengths, q, pose0, tol=1e-12, max_iter=50):
    """H4 forward kinematics by Newton on the closure equations (Eq. 14) from ``pose0``:
    ``2 J_x dX = -F`` with ``J_x`` rows ``[A_iB_i, A_iB_i . dB_i/dtheta]`` (Eq. 34). Finds
    the assembly mode connected to ``pose0``; batched over q / geometry / pose0."""
    q = np.asarray(q, dtype=float)
    X = np.array(np.broadcast_to(np.asarray(pose0, dtype=float), np.broadcast_shapes(
        q.shape[:-1], np.shape(pose0)[:-1], np.shape(rail_origins)[:-2], np.shape(rod_lengths)[:-1]) + (4,)))
    it = 0
    for it in range(1, max_iter + 1):
        F = h4_closure(h, d, rail_origins, rail_dirs, rod_lengths, q, X)
        Jx, _ = _h4_jx(h, d, rail_origins, rail_dirs, q, X)
        dX = np.linalg.solve(2.0 * Jx, -F[..., None])[..., 0]
        X = X + dX
        if np.max(np.abs(dX), initial=0.0) < tol:
            break
    F = h4_closure(h, d, rail_origins, rail_dirs, rod_lengths, q, X)
    scale = np.max(np.asarray(rod_lengths, dtype=float)) ** 2
    return H4FK(X, F, np.max(np.abs(F), axis=-1) < 1e-9 * scale, it)


@dataclass
class H4ErrorJacobians:
    J_x: np.ndarray  # (..., 4, 4)
    G_q: np.ndarray  # (..., 4, 4)   dX / dq  (= J_x^-1 diag(J_q): the forward Jacobian)
    G_M: np.ndarray  # (..., 4, 4)   dX / dM  (rod lengths)
    G_P: np.ndarray  # (..., 4, 12)  dX / dP  (rail origins, 3 per chain, chain-major)


def h4_error_jacobians(h, d, rail_origins, rail_dirs, rod_lengths, pose, branch=1):
    """Linear H4 error model. Differentiating ``|P_i + q_i z_i - B_i(X)|^2 = M_i^2``:
    ``A_iB_i . dB_i = (A_iB_i . z_i) dq_i + M_i dM_i + A_iB_i . dP_i`` with
    ``A_iB_i . dB_i = J_x dX`` (Eq. 34), so ``dX = J_x^-1 [diag(J_q) dq + diag(M) dM +
    blockdiag(A_iB_i^T) dP]``. Returns the three maps (pose error per unit error)."""
    q = h4_ik(h, d, rail_origins, rail_dirs, rod_lengths, pose, branch)
    Jx, AB = _h4_jx(h, d, rail_origins, rail_dirs, q, pose)
    zdir = np.asarray(rail_dirs, dtype=float)
    jq = np.einsum("...ij,ij->...i", AB, zdir)
    Jinv = np.linalg.inv(Jx)
    M = np.asarray(rod_lengths, dtype=float)
    Gq = Jinv * jq[..., None, :]
    GM = Jinv * M[..., None, :]
    Bp = np.zeros(np.shape(AB)[:-2] + (4, 12))
    for i in range(4):
        Bp[..., i, 3 * i : 3 * i + 3] = AB[..., i, :]
    return H4ErrorJacobians(Jx, Gq, GM, Jinv @ Bp)


def h4_accuracy_bound(h, d, rail_origins, rail_dirs, rod_lengths, pose, dq=0.01, dM=0.01, dP=0.01, branch=1):
    """Worst-case H4 pose error ``[x, y, z, theta]`` for |dq_i| <= dq (actuator), |dM_i| <= dM
    (rod length) and |dP_ij| <= dP (rail-origin coordinates): row sums of absolute values.
    Returns (worst (..., 4), dict of the three parts)."""
    G = h4_error_jacobians(h, d, rail_origins, rail_dirs, rod_lengths, pose, branch)
    parts = {
        "actuator": np.abs(G.G_q).sum(-1) * dq,
        "rod_length": np.abs(G.G_M).sum(-1) * dM,
        "rail_position": np.abs(G.G_P).sum(-1) * dP,
    }
    return parts["actuator"] + parts["rod_length"] + parts["rail_position"], parts


def h4_monte_carlo_accuracy(
    h,
    d,
    rail_origins,
    rail_dirs,
    rod_lengths,
    pose,
    n=5000,
    sigma_q=0.0,
    sigma_M=0.01,
    sigma_P=0.01,
    seed=0,
    distribution="normal",
    method="fk",
    branch=1,
    requirement_rms=None,
    percentiles=(50.0, 95.0, 99.0),
):
    """Monte Carlo H4 accuracy at a pose: rod lengths ``M_i + dM_i``, rail origins
    ``P_i + dP_i`` (3 coordinates each) and actuator readings ``q_i + dq_i``; the actual
    pose is found by Newton FK from the nominal pose (method "fk") or by the linear model
    (method "linear"). Samples are ``[dx, dy, dz, dtheta]`` (chapter units, rad)."""
    rng = np.random.default_rng(seed)
    P = np.asarray(rail_origins, dtype=float)
    M = np.asarray(rod_lengths, dtype=float)
    pose = np.asarray(pose, dtype=float)
    dq = _draw(rng, (n, 4), sigma_q, distribution)
    dM = _draw(rng, (n, 4), sigma_M, distribution)
    dP = _draw(rng, (n, 4, 3), sigma_P, distribution)
    conv = None
    if method == "linear":
        G = h4_error_jacobians(h, d, P, rail_dirs, M, pose, branch)
        samples = dq @ G.G_q.T + dM @ G.G_M.T + dP.reshape(n, 12) @ G.G_P.T
    elif method == "fk":
        q0 = h4_ik(h, d, P, rail_dirs, M, pose, branch)
        fk = h4_fk_newton(h, d, P + dP, rail_dirs, M + dM, q0 + dq, pose)
        samples = fk.poses - pose
        conv = fk.converged
    else:
        raise ValueError("method must be 'linear' or 'fk'")
    rms, rms_pos, pct, cv, meets, scale = _summarise(samples, [0, 1, 2], percentiles, requirement_rms)
    return MonteCarlo(samples, rms, rms_pos, pct, cv, requirement_rms, meets, scale, conv)


# --------------------------------------------------------------------------------------
# Su et al. E_max (Eq. 53): honest computation and the conventions tried
# --------------------------------------------------------------------------------------
def su2001_emax(t_end=200.0, n_t=201, dl=SU2001_DL, dp=SU2001_DP):
    """E_max of Eq. (53) computed honestly for the FAST preset: the worst-case bound
    (Eqs. 49-51) maximised component-wise along ``fast_2001_trajectory`` on [0, t_end]."""
    base, plat = fast_2001_geometry()
    t = np.linspace(0.0, t_end, n_t)
    return accuracy_along(base, plat, fast_2001_trajectory(t), dl=dl, dp=dp).emax


def su2001_emax_variants(n_t=101):
    """E_max under the readings of Eqs. (49)-(53) one might try, in the paper's units
    (cm, rad) for direct comparison with the printed [5.94, 12.79, 42.33, 0.1164, 0.0674,
    0.0047]. None comes close (see docs/derivations/accuracy_control.md)."""
    base, plat = fast_2001_geometry()
    to_paper = np.array([100.0, 100.0, 100.0, 1.0, 1.0, 1.0])
    out = {}
    t200 = np.linspace(0.0, 200.0, n_t)
    tmin = np.linspace(0.0, 200.0 * 60.0, n_t)
    poses = fast_2001_trajectory(t200)
    jac = error_jacobians(base, plat, poses)
    wc = np.abs(jac.J_l_inv).sum(-1) * SU2001_DL + np.abs(jac.J_p).sum(-1) * SU2001_DP
    out["worst-case, rotation vector, t in [0, 200 s] (parakin)"] = wc.max(0) * to_paper
    out["worst-case, home pose"] = wc[0] * to_paper
    out["worst-case, length errors only"] = (np.abs(jac.J_l_inv).sum(-1) * SU2001_DL).max(0) * to_paper
    out["worst-case, anchor errors only"] = (np.abs(jac.J_p).sum(-1) * SU2001_DP).max(0) * to_paper
    # ZYX Euler-angle errors instead of the rotation vector (orientation rows E^-1 J^-1)
    E = zyx_rate_matrix(poses[:, 3], poses[:, 4])
    Einv = np.linalg.inv(E)
    rl = np.concatenate([jac.J_l_inv[:, :3], Einv @ jac.J_l_inv[:, 3:]], 1)
    rp = np.concatenate([jac.J_p[:, :3], Einv @ jac.J_p[:, 3:]], 1)
    wce = np.abs(rl).sum(-1) * SU2001_DL + np.abs(rp).sum(-1) * SU2001_DP
    out["worst-case, ZYX angle errors (alpha, beta, gamma)"] = wce.max(0) * to_paper
    # 2-norm of the rows (RSS of independent errors, one sigma = tolerance)
    rss = np.sqrt((jac.J_l_inv**2).sum(-1)) * SU2001_DL + np.sqrt((jac.J_p**2).sum(-1)) * SU2001_DP
    out["RSS rows |J_l^-1|_2 dl + |J_p|_2 dp"] = rss.max(0) * to_paper
    # literal Eq. (49): absolute value of the products with all errors equal and positive
    lit = np.abs(jac.J_l_inv @ np.full(6, SU2001_DL)) + np.abs(jac.J_p @ np.full(36, SU2001_DP))
    out["literal |J_l^-1 (dl 1)| + |J_p (dp 1)| (all errors +)"] = lit.max(0) * to_paper
    # a workspace box enclosing the 200 s trajectory (the paper's workspace is undefined):
    # x, y +-10 m, z +-5 m, each angle +-0.15 rad, 5 x 5 x 3 x 3^3 = 2025 poses (the same box as
    # catenary.fast_2001_workspace_grid)
    box = pose_grid(FAST_HOME_POSE, [10.0, 10.0, 5.0, 0.15, 0.15, 0.15], [5, 5, 3, 3, 3, 3])
    out["worst-case, workspace box (x, y +-10 m, z +-5 m, angles +-0.15 rad)"] = (
        accuracy_along(base, plat, box).emax * to_paper
    )
    # the paper's 200 min
    jm = error_jacobians(base, plat, fast_2001_trajectory(tmin))
    wcm = np.abs(jm.J_l_inv).sum(-1) * SU2001_DL + np.abs(jm.J_p).sum(-1) * SU2001_DP
    out["worst-case, t in [0, 200 min]"] = wcm.max(0) * to_paper
    return out


def _emax_component(k):
    return lambda: float(su2001_emax()[k] * (100.0 if k < 3 else 1.0))


def _within_50cm():
    return float(np.max(su2001_emax()[:3]) * 100.0)


def _lower_bound_component(k):
    def f():
        base, plat = fast_2001_geometry()
        _, uni = worst_case_lower_bounds(base, plat, fast_2001_trajectory(0.0))
        return float(uni[k] * (100.0 if k < 3 else 1.0))

    return f


def _h4_fk_eq33():
    ex = h4_chapter_example()
    q = np.array([13.021, -7.488, 9.679, 15.770])
    return h4_fk_newton(q=q, pose0=np.array([4.0, -4.0, -31.0, 0.5]), **ex).poses.tolist()


_EMAX_NAMES = ["x (cm)", "y (cm)", "z (cm)", "orientation 1 (rad)", "orientation 2 (rad)", "orientation 3 (rad)"]

VALUES = {
    **{f"Eq. (53) E_max {_EMAX_NAMES[k]}": _emax_component(k) for k in range(6)},
    "Sec. 5: max position error component below the fine platform's 50 cm tolerance (cm)": _within_50cm,
    "Eq. (49)-(53) consistency: lower bound on worst-case x error (cm) vs printed 5.94": _lower_bound_component(0),
    "Eq. (49)-(53) consistency: lower bound on worst-case orientation error (rad) vs printed 0.0047": _lower_bound_component(5),
    "Eq. (33) q = (13.021, -7.488, 9.679, 15.770) -> pose (5, -5, -30, 0.524) by Newton FK": _h4_fk_eq33,
}
