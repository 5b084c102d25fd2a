"""Readable pure-numpy reference kinematics (the oracle for the Rust hot paths).

Conventions are those of ``CONVENTIONS.md`` (see also ``parakin/conventions.py``):

Cable robot
    pose ``[x, y, z, alpha, beta, gamma]``, ``R = Rz(alpha) Ry(beta) Rx(gamma)``
    (Su et al. 2001, Eq. 11); cable vector ``l_i = p + R b_i - a_i`` (Eq. 9), straight
    length ``|l_i|`` (Eq. 12), unit vector ``u_i = l_i / |l_i|`` pointing from the base
    anchor to the platform anchor; Jacobian row ``[u_i^T, ((R b_i) x u_i)^T]`` so that
    ``ldot = J [pdot; omega]`` with omega in the world frame.

H4 (chapter section 3)
    pose ``[x, y, z, theta]``; ball-joint centres (Eq. 12)
    ``B_i = [x + h E1i cos(theta), y + h E1i sin(theta) + d E2i, z]``; actuator points
    ``A_i = P_i + q_i z_i``; inverse kinematics Eq. (11)
    ``q_i = d_i.z_i + branch * sqrt((d_i.z_i)^2 + M_i^2 - |d_i|^2)``, ``d_i = B_i - P_i``.

Every function accepts one pose ``(k,)`` or a batch ``(N, k)`` and vectorises over the
leading axis. These are deliberately simple; they are what the Rust code is tested against.
"""

from __future__ import annotations

import numpy as np

#: E-sign pattern of the chapter, Eq. (12): rows E1, E2; columns chains 1..4.
H4_E1 = np.array([-1.0, -1.0, 1.0, 1.0])
H4_E2 = np.array([-1.0, 1.0, 1.0, -1.0])


def rot_x(a):
    """Rotation about x by ``a`` (rad), shape (..., 3, 3)."""
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2)


def rot_y(a):
    """Rotation about y by ``a`` (rad), shape (..., 3, 3)."""
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def rot_z(a):
    """Rotation about z by ``a`` (rad), shape (..., 3, 3)."""
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def rotation_zyx(alpha, beta, gamma):
    """``R = Rz(alpha) Ry(beta) Rx(gamma)`` (Su et al. Eq. 11)."""
    return rot_z(alpha) @ rot_y(beta) @ rot_x(gamma)


def cable_vectors(base, platform, pose):
    """Cable vectors ``l_i = p + R b_i - a_i`` (Eq. 9), shape (..., m, 3)."""
    pose = np.asarray(pose, dtype=float)
    R = rotation_zyx(pose[..., 3], pose[..., 4], pose[..., 5])
    rb = np.einsum("...jk,mk->...mj", R, np.asarray(platform, dtype=float))
    return pose[..., None, :3] + rb - np.asarray(base, dtype=float)


def cable_ik(base, platform, pose):
    """Straight-line inverse kinematics (Eqs. 9-12).

    Returns ``(lengths (..., m), units (..., m, 3), vectors (..., m, 3))``.
    """
    l = cable_vectors(base, platform, pose)
    n = np.linalg.norm(l, axis=-1)
    return n, l / n[..., None], l


def cable_jacobian(base, platform, pose):
    """Jacobian / transposed structure matrix, shape (..., m, 6):
    row i = ``[u_i, (R b_i) x u_i]`` so that ``ldot = J [pdot; omega]``."""
    pose = np.asarray(pose, dtype=float)
    R = rotation_zyx(pose[..., 3], pose[..., 4], pose[..., 5])
    rb = np.einsum("...jk,mk->...mj", R, np.asarray(platform, dtype=float))
    l = pose[..., None, :3] + rb - np.asarray(base, dtype=float)
    u = l / np.linalg.norm(l, axis=-1)[..., None]
    return np.concatenate([u, np.cross(rb, u)], axis=-1)


def h4_ball_joints(h, d, pose, e1=H4_E1, e2=H4_E2):
    """Ball-joint centres ``B_i`` (Eq. 12), shape (..., 4, 3)."""
    pose = np.asarray(pose, dtype=float)
    x, y, z, th = (pose[..., i, None] for i in range(4))
    bx = x + h * np.asarray(e1) * np.cos(th)
    by = y + h * np.asarray(e1) * np.sin(th) + d * np.asarray(e2)
    bz = np.broadcast_to(z, bx.shape)
    return np.stack([bx, by, bz], axis=-1)


def h4_dB_dtheta(h, pose, e1=H4_E1):
    """Velocity of ``B_i`` per unit rate of theta about v = +z, shape (..., 4, 3)."""
    pose = np.asarray(pose, dtype=float)
    th = pose[..., 3, None]
    dx = -h * np.asarray(e1) * np.sin(th)
    dy = h * np.asarray(e1) * np.cos(th)
    return np.stack([dx, dy, np.zeros_like(dx)], axis=-1)


def h4_ik(h, d, rail_origins, rail_dirs, rod_lengths, pose, branch=1):
    """H4 inverse kinematics, Eq. (11); NaN where a chain cannot reach (negative
    discriminant). ``branch`` is +1 or -1 (scalar or per chain, shape (4,))."""
    B = h4_ball_joints(h, d, pose)
    dvec = B - np.asarray(rail_origins, dtype=float)
    zdir = np.asarray(rail_dirs, dtype=float)
    dz = np.einsum("...ij,ij->...i", dvec, zdir)
    disc = dz**2 + np.asarray(rod_lengths, dtype=float) ** 2 - np.einsum("...ij,...ij->...i", dvec, dvec)
    with np.errstate(invalid="ignore"):
        return dz + np.asarray(branch, dtype=float) * np.where(disc >= 0, np.sqrt(disc), np.nan)


def h4_jacobians(h, d, rail_origins, rail_dirs, rod_lengths, pose, branch=1):
    """``(J_q (..., 4), J_x (..., 4, 4))`` of Eq. (34): ``J_q qdot = J_x xdot`` with
    ``J_q = diag(A_iB_i . z_i)``, row i of ``J_x`` = ``[A_iB_i, A_iB_i . dB_i/dtheta]``.

    The 4th column is the velocity of B_i under a unit theta rate about v (+z). The
    chapter prints it as ``(A_iB_i x BC_k) . v``, which has the opposite sign for a
    counter-clockwise theta; we follow the definition (finite differences agree)."""
    q = h4_ik(h, d, rail_origins, rail_dirs, rod_lengths, pose, branch)
    zdir = np.asarray(rail_dirs, dtype=float)
    A = np.asarray(rail_origins, dtype=float) + q[..., None] * zdir
    AB = h4_ball_joints(h, d, pose) - A
    jq = np.einsum("...ij,ij->...i", AB, zdir)
    col4 = np.einsum("...ij,...ij->...i", AB, h4_dB_dtheta(h, pose))
    jx = np.concatenate([AB, col4[..., None]], axis=-1)
    return jq, jx


def h4_inverse_jacobian(h, d, rail_origins, rail_dirs, rod_lengths, pose, branch=1):
    """``J^-1 = J_q^-1 J_x`` (Eq. 35), so that ``qdot = J^-1 xdot``."""
    jq, jx = h4_jacobians(h, d, rail_origins, rail_dirs, rod_lengths, pose, branch)
    return jx / jq[..., None]
