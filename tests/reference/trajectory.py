"""Reference trajectories and pose/rotation helpers (pure numpy).

Conventions (``CONVENTIONS.md``): a cable-robot pose is ``[x, y, z, alpha, beta, gamma]``
with ``R = Rz(alpha) Ry(beta) Rx(gamma)`` (Su et al. 2001, Eq. 11); rates are ``[pdot,
omega]`` with ``omega`` the angular velocity in the world frame; orientation *errors* are
small rotation vectors ``phi`` in the world frame (``R_actual = exp([phi]x) R_nominal``),
the quantity the Jacobian rows ``[u_i, (R b_i) x u_i]`` act on.

Contents
--------
* ``rotation_to_zyx`` / ``pose_to_rotation`` / ``rotation_to_pose``: ZYX angles <-> matrix,
  with the gimbal-lock case (cos(beta) = 0) handled by setting gamma = 0.
* ``rotvec_to_matrix`` / ``matrix_to_rotvec``: exponential and logarithm maps of SO(3).
* ``zyx_rate_matrix``, ``euler_rates_to_omega``, ``omega_to_euler_rates``: the map
  ``omega = E(alpha, beta) [alpha_dot, beta_dot, gamma_dot]``.
* ``fast_2001_trajectory(t)`` and its analytic twist ``fast_2001_twist(t)``: Su et al. Eq. (8)
  applied in the paper's z-down frame and mapped to parakin's z-up frame.
* ``point_to_point``: synchronised trapezoidal or jerk-limited (double-S) rest-to-rest
  motion between two poses.
* ``pose_grid``: a Cartesian grid of poses (for workspace scans).
* ``fast_2001_geometry``: the FAST preset anchors (the layout of ``CONVENTIONS.md``), so
  the reference layer does not depend on the compiled extension.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kinematics import rotation_zyx

#: The paper's frame is z-down; parakin's is z-up. T = diag(1, -1, -1) is the rotation by
#: pi about x that maps one onto the other (det T = +1, T = T^-1).
FAST_FRAME_FLIP = np.diag([1.0, -1.0, -1.0])
#: Home pose of the FAST cabin (m, rad).
FAST_HOME = np.array([0.0, 0.0, -150.0, 0.0, 0.0, 0.0])
#: Su et al. Eq. (8): [V (cm/s); Omega (rad/s)] in the paper's z-down frame, as printed.
SU2001_EQ8_TWIST_PRINTED = np.array([1.0, 1.0, 0.5, 0.00075, 0.00075, 0.00075])
#: Eq. (8) in SI (m/s, rad/s), still in the paper's frame.
SU2001_EQ8_TWIST_SI = SU2001_EQ8_TWIST_PRINTED * np.array([0.01, 0.01, 0.01, 1.0, 1.0, 1.0])


# --------------------------------------------------------------------------------------
# FAST preset geometry
# --------------------------------------------------------------------------------------
def fast_2001_geometry():
    """Anchors of the FAST preset (``CONVENTIONS.md``), SI.

    Returns ``(base (6, 3), platform (6, 3))``. Su et al. give a = 25000 cm, b = 300 cm,
    h0 = 15000 cm, splay 20 deg, pair spacing 120 deg; their Fig. 3 (the layout) is missing,
    so this is the classical semi-regular 6-6 layout: base anchors at 0/120/240 deg +- 10 deg
    on radius 250 m at z = 0, cabin anchors at 60/180/300 deg +- 10 deg on radius 3 m in the
    cabin plane; base c-10 is cabled to cabin c-50, base c+10 to cabin c+50. Cable order
    by base angle -10, +10, 110, 130, 230, 250 deg.
    """
    base, plat = [], []
    for c in (0.0, 120.0, 240.0):
        for s in (-1.0, 1.0):
            ab, pb = np.radians(c + 10.0 * s), np.radians(c + 50.0 * s)
            base.append([250.0 * np.cos(ab), 250.0 * np.sin(ab), 0.0])
            plat.append([3.0 * np.cos(pb), 3.0 * np.sin(pb), 0.0])
    return np.array(base), np.array(plat)


# --------------------------------------------------------------------------------------
# Rotations
# --------------------------------------------------------------------------------------
def skew(v):
    """Cross-product matrix ``[v]x`` with ``[v]x w = v x w``, shape (..., 3, 3)."""
    v = np.asarray(v, dtype=float)
    K = np.zeros(v.shape[:-1] + (3, 3))
    K[..., 0, 1], K[..., 0, 2] = -v[..., 2], v[..., 1]
    K[..., 1, 0], K[..., 1, 2] = v[..., 2], -v[..., 0]
    K[..., 2, 0], K[..., 2, 1] = -v[..., 1], v[..., 0]
    return K


def rotvec_to_matrix(phi):
    """Exponential map ``exp([phi]x)`` (Rodrigues), shape (..., 3, 3)."""
    phi = np.asarray(phi, dtype=float)
    th2 = np.sum(phi * phi, axis=-1)[..., None, None]
    th = np.sqrt(th2)
    K = skew(phi)
    small = th < 1e-4
    ths = np.where(small, 1.0, th)
    # series to O(th^4) below 1e-4 rad: error < 1e-17
    a = np.where(small, 1.0 - th2 / 6.0 + th2**2 / 120.0, np.sin(ths) / ths)
    b = np.where(small, 0.5 - th2 / 24.0 + th2**2 / 720.0, (1.0 - np.cos(ths)) / ths**2)
    return np.eye(3) + a * K + b * (K @ K)


def matrix_to_rotvec(R):
    """Logarithm map: rotation vector ``phi`` with ``exp([phi]x) = R``, shape (..., 3).

    Angles in [0, pi]; near pi the axis is taken from the symmetric part of R."""
    R = np.asarray(R, dtype=float)
    tr = np.trace(R, axis1=-2, axis2=-1)
    c = np.clip((tr - 1.0) / 2.0, -1.0, 1.0)
    th = np.arccos(c)
    w = np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1)
    s = np.sin(th)
    small = th < 1e-6
    near_pi = th > np.pi - 1e-6
    with np.errstate(invalid="ignore", divide="ignore"):
        fac = np.where(small, 0.5 + th**2 / 12.0, th / (2.0 * np.where(s == 0, 1.0, s)))
    out = fac[..., None] * w
    if np.any(near_pi):
        # axis from R + I = 2 n n^T (theta = pi); sign fixed by the antisymmetric part
        B = (R + np.eye(3)) / 2.0
        diag = np.stack([B[..., 0, 0], B[..., 1, 1], B[..., 2, 2]], -1)
        k = np.argmax(diag, axis=-1)
        col = np.take_along_axis(B, k[..., None, None] * np.ones((1, 3, 1), dtype=int), axis=-1)[..., 0]
        n = col / np.sqrt(np.maximum(np.take_along_axis(diag, k[..., None], -1), 1e-300))
        sign = np.where(np.einsum("...i,...i->...", n, w) < 0, -1.0, 1.0)
        out = np.where(near_pi[..., None], (sign * th)[..., None] * n, out)
    return out


def rotation_to_zyx(R, tol=1e-10):
    """ZYX angles ``(alpha, beta, gamma)`` with ``R = Rz(alpha) Ry(beta) Rx(gamma)``
    (Eq. 11), shape (..., 3); beta in [-pi/2, pi/2].

    Gimbal lock (|cos beta| < ``tol``, i.e. R[2,0] = -+1): only alpha -+ gamma is defined;
    we return gamma = 0 and alpha = atan2(-R[0,1], R[1,1]), which reproduces R exactly
    for both beta = +pi/2 and beta = -pi/2."""
    R = np.asarray(R, dtype=float)
    s = np.clip(-R[..., 2, 0], -1.0, 1.0)
    beta = np.arcsin(s)
    cb = np.hypot(R[..., 0, 0], R[..., 1, 0])  # = |cos beta|, better conditioned than sqrt(1-s^2)
    lock = cb < tol
    alpha = np.where(lock, np.arctan2(-R[..., 0, 1], R[..., 1, 1]), np.arctan2(R[..., 1, 0], R[..., 0, 0]))
    gamma = np.where(lock, 0.0, np.arctan2(R[..., 2, 1], R[..., 2, 2]))
    beta = np.where(lock, np.sign(s) * np.pi / 2.0, np.arctan2(s, cb))
    return np.stack([alpha, beta, gamma], -1)


def pose_to_rotation(pose):
    """Rotation matrix of a pose ``[x, y, z, alpha, beta, gamma]``, shape (..., 3, 3)."""
    pose = np.asarray(pose, dtype=float)
    return rotation_zyx(pose[..., 3], pose[..., 4], pose[..., 5])


def rotation_to_pose(p, R):
    """Pose ``[p, alpha, beta, gamma]`` from position (..., 3) and rotation (..., 3, 3)."""
    p = np.asarray(p, dtype=float)
    ang = rotation_to_zyx(R)
    return np.concatenate([np.broadcast_to(p, ang.shape[:-1] + (3,)), ang], -1)


def pose_error(pose_actual, pose_nominal):
    """Pose error ``[p_a - p_n, phi]`` with ``R_a = exp([phi]x) R_n`` (world frame),
    shape (..., 6): the coordinates in which ``J^-1 dl`` is expressed."""
    pa, pn = np.asarray(pose_actual, dtype=float), np.asarray(pose_nominal, dtype=float)
    Ra, Rn = pose_to_rotation(pa), pose_to_rotation(pn)
    phi = matrix_to_rotvec(Ra @ np.swapaxes(Rn, -1, -2))
    return np.concatenate([pa[..., :3] - pn[..., :3], phi], -1)


def zyx_rate_matrix(alpha, beta):
    """``E`` with ``omega = E [alpha_dot, beta_dot, gamma_dot]`` for ``R = Rz Ry Rx``
    (omega in the world frame), shape (..., 3, 3). Singular at cos(beta) = 0.

    Columns: e_z, Rz(alpha) e_y, Rz(alpha) Ry(beta) e_x."""
    a, b = np.asarray(alpha, dtype=float), np.asarray(beta, dtype=float)
    sa, ca, sb, cb = np.sin(a), np.cos(a), np.sin(b), np.cos(b)
    z, o = np.zeros_like(a + b), np.ones_like(a + b)
    return np.stack(
        [np.stack([z, -sa, ca * cb], -1), np.stack([z, ca, sa * cb], -1), np.stack([o, z, -sb], -1)], -2
    )


def euler_rates_to_omega(angles, rates):
    """World angular velocity from ZYX angle rates, shape (..., 3)."""
    angles = np.asarray(angles, dtype=float)
    return np.einsum("...ij,...j->...i", zyx_rate_matrix(angles[..., 0], angles[..., 1]), rates)


def omega_to_euler_rates(angles, omega):
    """ZYX angle rates from the world angular velocity (fails at gimbal lock)."""
    angles = np.asarray(angles, dtype=float)
    E = zyx_rate_matrix(angles[..., 0], angles[..., 1])
    return np.linalg.solve(E, np.asarray(omega, dtype=float)[..., None])[..., 0]


# --------------------------------------------------------------------------------------
# FAST trajectory (Su et al. Eq. 8)
# --------------------------------------------------------------------------------------
def _fast_angles_paper(t):
    return 0.00075 * np.asarray(t, dtype=float)


def fast_2001_trajectory(t):
    """Example tracking trajectory of Su et al. (2001), Eq. (8), in parakin's frame.

    The paper's twist [1, 1, 0.5 cm/s, 0.00075 rad/s x 3] is read in its z-down frame as a
    constant linear velocity and constant ZYX angle rates, starting at the home pose:
    ``p(t) = p0 + (0.01, -0.01, -0.005) t`` (m) and ``R(t) = T Rzyx(w t, w t, w t) T`` with
    ``w = 0.00075 rad/s`` and ``T = diag(1, -1, -1)``. The pose angles are those of R(t)
    (Rz Ry Rx). Scalar t gives (6,), an array (N,) gives (N, 6). Units: s -> m, rad.

    The paper's angular "velocity" is thus interpreted as Euler-angle rates: the true
    angular velocity equals Eq. (8) at t = 0 only (15 % off at t = 200 s), see
    ``fast_2001_twist``. The paper's "t = 200 min" is implausible (the cabin would turn
    9 rad); analyse t in [0, 200 s] unless you have a reason to go further.
    """
    t = np.asarray(t, dtype=float)
    a = _fast_angles_paper(t)
    T = FAST_FRAME_FLIP
    R = T @ rotation_zyx(a, a, a) @ T
    p = FAST_HOME[:3] + np.multiply.outer(t, T @ SU2001_EQ8_TWIST_SI[:3])
    return rotation_to_pose(p, R)


def fast_2001_twist(t):
    """Analytic twist ``[pdot, omega]`` (world frame, SI) of ``fast_2001_trajectory``.

    ``omega = T E(a, a) [w, w, w]`` with ``a = w t``; equals ``T`` times Eq. (8) at t = 0."""
    t = np.asarray(t, dtype=float)
    a = _fast_angles_paper(t)
    T = FAST_FRAME_FLIP
    om_paper = np.einsum("...ij,j->...i", zyx_rate_matrix(a, a), SU2001_EQ8_TWIST_SI[3:])
    om = om_paper @ T.T
    v = np.broadcast_to(T @ SU2001_EQ8_TWIST_SI[:3], om.shape)
    return np.concatenate([v, om], -1)


# --------------------------------------------------------------------------------------
# Point-to-point motion
# --------------------------------------------------------------------------------------
@dataclass
class ProfileSegments:
    """A rest-to-rest normalised profile s(t) in [0, 1] made of constant-jerk pieces."""

    durations: np.ndarray  # (k,)
    jerks: np.ndarray  # (k,)
    accel0: np.ndarray  # (k,) acceleration at each piece start (allows jumps: trapezoid)

    @property
    def total_time(self):
        return float(np.sum(self.durations))

    def evaluate(self, t):
        """(s, sdot, sddot) at times t (any shape)."""
        t = np.asarray(t, dtype=float)
        starts = np.concatenate([[0.0], np.cumsum(self.durations)])
        s0, v0 = [0.0], [0.0]
        for d, j, a in zip(self.durations, self.jerks, self.accel0):
            s0.append(s0[-1] + v0[-1] * d + a * d**2 / 2 + j * d**3 / 6)
            v0.append(v0[-1] + a * d + j * d**2 / 2)
        s0, v0 = np.array(s0), np.array(v0)
        tc = np.clip(t, 0.0, starts[-1])
        k = np.clip(np.searchsorted(starts, tc, side="right") - 1, 0, len(self.durations) - 1)
        tau = tc - starts[k]
        j, a = self.jerks[k], self.accel0[k]
        s = s0[k] + v0[k] * tau + a * tau**2 / 2 + j * tau**3 / 6
        v = v0[k] + a * tau + j * tau**2 / 2
        acc = a + j * tau
        done = t >= starts[-1]
        # normalise the end exactly (s(T) = 1 up to rounding); hold after T
        s = np.where(done, 1.0, s)
        v = np.where(done, 0.0, v)
        acc = np.where(done, 0.0, acc)
        return s, v, acc


def trapezoid_profile(h, vmax, amax):
    """Minimum-time rest-to-rest trapezoidal (or triangular) profile for a distance h > 0.

    Trapezoid when h >= vmax^2/amax: T = h/vmax + vmax/amax; else triangle T = 2 sqrt(h/amax).
    Returned normalised (s from 0 to 1)."""
    if h <= 0:
        return ProfileSegments(np.zeros(1), np.zeros(1), np.zeros(1))
    if h >= vmax**2 / amax:
        ta, tv = vmax / amax, h / vmax - vmax / amax
    else:
        ta, tv = np.sqrt(h / amax), 0.0
    a = amax / h
    return ProfileSegments(np.array([ta, tv, ta]), np.zeros(3), np.array([a, 0.0, -a]))


def double_s_profile(h, vmax, amax, jmax):
    """Minimum-time rest-to-rest jerk-limited (double-S / 7-segment) profile, distance h > 0.

    Biagiotti & Melchiorri, *Trajectory Planning for Automatic Machines* (2008), Sec. 3.4,
    specialised to zero boundary velocities and accelerations:
    Tj = amax/jmax, Ta = Tj + vmax/amax if vmax jmax >= amax^2 else Tj = sqrt(vmax/jmax),
    Ta = 2 Tj; cruise Tv = h/vmax - Ta; if Tv < 0 the peak velocity is not reached: with
    Delta = amax^4/jmax^2 + 4 h amax, Ta = (amax^2/jmax + sqrt(Delta)) / (2 amax), and if
    then Ta < 2 Tj the acceleration limit is not reached either: Tj = (h / (2 jmax))^(1/3),
    Ta = 2 Tj. Returned normalised."""
    if h <= 0:
        return ProfileSegments(np.zeros(1), np.zeros(1), np.zeros(1))
    if vmax * jmax >= amax**2:
        tj = amax / jmax
        ta = tj + vmax / amax
    else:
        tj = np.sqrt(vmax / jmax)
        ta = 2 * tj
    tv = h / vmax - ta
    if tv < 0:
        tv = 0.0
        tj = amax / jmax
        delta = amax**4 / jmax**2 + 4 * h * amax
        ta = (amax**2 / jmax + np.sqrt(delta)) / (2 * amax)
        if ta < 2 * tj:
            tj = (h / (2 * jmax)) ** (1.0 / 3.0)
            ta = 2 * tj
    tca = ta - 2 * tj  # constant-acceleration time
    j = jmax / h
    d = np.array([tj, tca, tj, tv, tj, tca, tj])
    jerks = np.array([j, 0.0, -j, 0.0, -j, 0.0, j])
    alim = j * tj  # normalised peak acceleration actually reached
    acc0 = np.array([0.0, alim, alim, 0.0, 0.0, -alim, -alim])
    return ProfileSegments(d, jerks, acc0)


@dataclass
class PointToPoint:
    """Result of ``point_to_point``."""

    times: np.ndarray  # (N,)
    poses: np.ndarray  # (N, k)
    pose_rates: np.ndarray  # (N, k) d(pose)/dt (Euler-angle rates for a 6-vector pose)
    pose_accels: np.ndarray  # (N, k)
    rates: np.ndarray  # (N, k): [pdot, omega (world)] for k = 6, else = pose_rates
    duration: float
    profile: ProfileSegments


def point_to_point(pose0, pose1, vmax, amax, dt, jmax=None):
    """Synchronised rest-to-rest motion from ``pose0`` to ``pose1``.

    Every coordinate follows ``q(t) = q0 + (q1 - q0) s(t)`` with one normalised profile
    s (0 -> 1), so the motion is a straight segment in pose coordinates and all coordinates
    start and stop together. ``vmax``, ``amax`` (and ``jmax``) are per-coordinate limits
    (scalar or shape (k,)); the profile is the minimum-time trapezoid (``jmax=None``) or
    double-S (``jmax`` given) whose normalised limits are the tightest over the moving
    coordinates, min_k vmax_k/|dq_k| etc., hence no coordinate exceeds its own limit.

    For a 6-vector cable pose ``rates`` are ``[pdot, omega]`` (world angular velocity from
    the Euler rates, ``zyx_rate_matrix``); otherwise rates = pose rates. Times run from 0 to
    the duration in steps of ``dt`` (the final time is always included).
    """
    q0, q1 = np.asarray(pose0, dtype=float), np.asarray(pose1, dtype=float)
    dq = q1 - q0
    k = q0.shape[-1]
    vmax = np.broadcast_to(np.asarray(vmax, dtype=float), (k,))
    amax = np.broadcast_to(np.asarray(amax, dtype=float), (k,))
    if np.any(vmax <= 0) or np.any(amax <= 0):
        raise ValueError("vmax and amax must be positive")
    moving = np.abs(dq) > 0
    if not np.any(moving):
        prof = ProfileSegments(np.zeros(1), np.zeros(1), np.zeros(1))
    else:
        vs = np.min(vmax[moving] / np.abs(dq[moving]))
        as_ = np.min(amax[moving] / np.abs(dq[moving]))
        if jmax is None:
            prof = trapezoid_profile(1.0, vs, as_)
        else:
            jmax = np.broadcast_to(np.asarray(jmax, dtype=float), (k,))
            js = np.min(jmax[moving] / np.abs(dq[moving]))
            prof = double_s_profile(1.0, vs, as_, js)
    T = prof.total_time
    n = int(np.floor(T / dt + 1e-9))
    times = np.arange(n + 1) * dt
    if times[-1] < T - 1e-12:
        times = np.append(times, T)
    s, sd, sdd = prof.evaluate(times)
    poses = q0 + np.multiply.outer(s, dq)
    prates = np.multiply.outer(sd, dq)
    paccs = np.multiply.outer(sdd, dq)
    if k == 6:
        om = euler_rates_to_omega(poses[:, 3:], prates[:, 3:])
        rates = np.concatenate([prates[:, :3], om], -1)
    else:
        rates = prates.copy()
    return PointToPoint(times, poses, prates, paccs, rates, T, prof)


def pose_grid(center, half_widths, counts):
    """Cartesian grid of poses around ``center``: coordinate j takes ``counts[j]`` values
    evenly spaced in ``center[j] +- half_widths[j]`` (count 1 -> the centre only).
    Returns (N, k) with N = prod(counts), last coordinate varying fastest."""
    c = np.asarray(center, dtype=float)
    hw = np.broadcast_to(np.asarray(half_widths, dtype=float), c.shape)
    cnt = np.broadcast_to(np.asarray(counts, dtype=int), c.shape)
    axes = [np.linspace(ci - hi, ci + hi, ni) if ni > 1 else np.array([ci]) for ci, hi, ni in zip(c, hw, cnt)]
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([m.ravel() for m in mesh], -1)


def numeric_twist(pose_fn, t, h=1e-3):
    """Twist ``[pdot, omega]`` of a pose function by central differences:
    ``omega = log(R(t+h) R(t-h)^T) / (2h)`` (world frame). A check, not a hot path."""
    t = np.asarray(t, dtype=float)
    pp, pm = pose_fn(t + h), pose_fn(t - h)
    v = (pp[..., :3] - pm[..., :3]) / (2 * h)
    Rp, Rm = pose_to_rotation(pp), pose_to_rotation(pm)
    om = matrix_to_rotvec(Rp @ np.swapaxes(Rm, -1, -2)) / (2 * h)
    return np.concatenate([v, om], -1)


# --------------------------------------------------------------------------------------
# Reproductions (Su et al. 2001)
# --------------------------------------------------------------------------------------
def _eq8_linear_in_paper_frame_cm():
    tw = numeric_twist(fast_2001_trajectory, 50.0)
    return ((FAST_FRAME_FLIP @ tw[:3]) * 100.0).tolist()


def _eq8_angular_in_paper_frame_t0():
    tw = numeric_twist(fast_2001_trajectory, 0.0, h=1e-2)
    return (FAST_FRAME_FLIP @ tw[3:]).tolist()


def _motion_at_200min():
    """[displacement of p (m), rotation angle swept, integral of |omega| dt (rad)] at 200 min."""
    t = np.linspace(0.0, 200 * 60.0, 20001)
    disp = np.linalg.norm(fast_2001_trajectory(t[-1])[:3] - FAST_HOME[:3])
    w = np.linalg.norm(fast_2001_twist(t)[:, 3:], axis=-1)
    swept = np.sum((w[1:] + w[:-1]) / 2 * np.diff(t))
    return [float(disp), float(swept)]


VALUES = {
    "Eq. (8) linear velocity V [cm/s] (paper's z-down frame)": _eq8_linear_in_paper_frame_cm,
    "Eq. (8) angular velocity Omega [rad/s] at t = 0 (paper's frame)": _eq8_angular_in_paper_frame_t0,
    "Fig. 4: cable appearance 'at time t = 200 min' "
        "([cabin displacement m, rotation swept rad] at that time)": _motion_at_200min,
}
