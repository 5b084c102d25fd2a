"""Reference line geometry and singularity analysis of the H4 (chapter section 4, Eqs. 43-64).

Readable pure-numpy/scipy implementations; every public function cites the equation it
implements. Derivations, reconstructions of garbled equations and the comparison with the
printed numbers are in ``docs/derivations/singularity.md``.

Conventions (``CONVENTIONS.md``)
--------------------------------
* Pose ``[x, y, z, theta]`` (one pose ``(4,)`` or a batch ``(N, 4)``); nacelle centre
  ``B = (x, y, z)``; ``C1 = B + h(-cos t, -sin t, 0)``, ``C2 = B + h(cos t, sin t, 0)``;
  chains 1, 2 hang from C1, chains 3, 4 from C2; rails ``z_i`` (+z); branch +1 of Eq. (11).
* Plucker line / wrench ``L = (l; lbar)`` = (direction; moment about the nacelle centre B).
  A twist is written ``(omega; v_B)`` with ``v_B`` the velocity of the point B; a line and a
  twist are reciprocal when ``l . v_B + lbar . omega = 0`` (Eq. 45).
* Governing lines (Eq. 51), the six *columns* of ``J_S``::

      [S_i; BC_k x S_i]  (i = 1..4, k = 1 for chains 1-2, k = 2 for chains 3-4)
      [0; S_C1], [0; S_C2]

  ``S_i`` unit vector from ``B_i`` towards ``A_i``; ``S_ni = unit(A_iB_i x u_i)`` (the
  direction of the moment a parallelogram can transmit, section 4.2, ``u_i = B_i1 B_i2``);
  ``S_C1 = unit((S_n1 x S_n2) x v)``, ``S_C2 = unit((S_n3 x S_n4) x v)`` (Eqs. 48-49).
* Linear complex ``C = (c, cbar)``: the set of lines with ``cbar . l + c . lbar = 0``; as a
  twist it is ``omega = c``, ``v_B = cbar``; pitch ``p = c.cbar / |c|^2``; axis
  ``(c, cbar - p c) / |c|`` (section 4.1.2). LCAA results are normalised ``|c| = 1`` with
  the largest-magnitude component of ``c`` positive.

Key results (see the derivation note)
-------------------------------------
* ``det J_S = [(S_C1 x S_C2) . v] * [((S_1 x S_2) x (S_3 x S_4)) . ((C2 - C1) x v)]``
  exactly: the constraint factor of Eq. (64) times a "parallel" factor that vanishes
  exactly where the 4x4 inverse Jacobian of Eq. (35) is singular.
* The first four columns are rank deficient iff C2 lies in the plane of rods 1-2 through
  C1 and C1 in the plane of rods 3-4 through C2 (two planar pencils sharing the line C1C2,
  Grassmann condition 3b = the chapter's Type II). Lines 1, 2 always meet at C1 and 3, 4 at
  C2 (|C1C2| = 2h), so condition 3c (Type I) cannot occur for this J_S.
* The chapter's LCAA numbers are reproduced with ``M = Omega J_S J_S^T Omega`` (Omega swaps
  the two 3-blocks), moments about B (so z is irrelevant: J_S does not depend on z), the
  normalisation ``|c| = 1`` and ``sigma = sqrt(lambda / (k - 5))`` with k = 6.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg as sla
from scipy import optimize

from .kinematics import h4_ball_joints, h4_ik

#: Rotation axis of the nacelle, v = +z (chapter section 3.2.2).
V_AXIS = np.array([0.0, 0.0, 1.0])

#: The 6x6 block swap Omega = [[0, I], [I, 0]]: ``L^T Omega X = l.xbar + lbar.x``.
OMEGA = np.block([[np.zeros((3, 3)), np.eye(3)], [np.eye(3), np.zeros((3, 3))]])

#: Printed poses (x, y, theta) of the chapter, rounded to 4 decimals there.
CHAPTER_ARCHITECTURE_POSE = np.array([-9.5812, -9.4130, 0.0, -1.5080])  # Eq. (62), z = 0
CHAPTER_CONSTRAINT_POSE = np.array([-3.6683, 3.3709, 0.0, -2.3905])  # Eq. (63), z = 0
#: Printed LCAA results (section 4.4).
CHAPTER_ARCHITECTURE_AXIS = np.array([0.0, 0.0, 1.0, -5.2937, -0.3331, 0.0])
CHAPTER_ARCHITECTURE_PITCH = -9.4047
CHAPTER_CONSTRAINT_AXIS = np.array([0.9137, 0.3524, -0.2024, 0.3208, -0.2064, 1.0887])
CHAPTER_CONSTRAINT_PITCH = 1.0469
CHAPTER_CONSTRAINT_SC1 = np.array([0.3599, -0.9330, 0.0])
#: Fig. 21-22 neighbourhood (section 4.4): x in [-10.1, -9.1], y in [-9.9, -8.9], z = 0.
CHAPTER_MAP_X = (-10.1, -9.1)
CHAPTER_MAP_Y = (-9.9, -8.9)
CHAPTER_MAP_THETA = -1.5080


# --------------------------------------------------------------------------------------
# parameters and geometry
# --------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class H4Params:
    """Geometry of the H4 (chapter Figs. 10-11).

    ``rail_origins`` P_i (4, 3), ``rail_dirs`` z_i (4, 3) unit, ``rod_lengths`` M_i (4,),
    ``u`` the unit rod-pair directions ``u_i = B_i1 B_i2`` (4, 3), constant in the world
    frame because the lateral bars B1B2, B3B4 only translate (section 2.1.2)."""

    h: float
    d: float
    rail_origins: np.ndarray
    rail_dirs: np.ndarray
    rod_lengths: np.ndarray
    u: np.ndarray
    qz: float = 42.0


def h4_chapter_params() -> H4Params:
    """Preset of section 3.2.2 (CONVENTIONS ``H4.chapter_example()``).

    h = d = 6, Qz = 42, M1 = M2 = sqrt(3) Qz, M3 = M4 = sqrt(2) Qz, P_i = (a_i, b_i, 0) with
    (a_i, b_i) = (-48, -48), (-48, 48), (6, 48), (48, -6), rails +z, and the printed
    ``u = [u1 u2 u3 u4] = [[-1, 1, 1, 0], [1, 1, 0, -1], [0, 0, 0, 0]]`` (columns),
    normalised here (only directions matter)."""
    qz = 42.0
    u = np.array([[-1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    return H4Params(
        h=6.0,
        d=6.0,
        rail_origins=np.array([[-48.0, -48.0, 0.0], [-48.0, 48.0, 0.0], [6.0, 48.0, 0.0], [48.0, -6.0, 0.0]]),
        rail_dirs=np.tile([0.0, 0.0, 1.0], (4, 1)),
        rod_lengths=np.array([np.sqrt(3.0) * qz] * 2 + [np.sqrt(2.0) * qz] * 2),
        u=u / np.linalg.norm(u, axis=1)[:, None],
        qz=qz,
    )


def _p(params):
    return h4_chapter_params() if params is None else params


def _unit(a):
    n = np.linalg.norm(a, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return a / n


@dataclass
class H4Geometry:
    """Points and unit vectors of one pose or a batch (leading axes ``...``).

    ``q`` (..., 4) actuator positions (Eq. 11, NaN if unreachable); ``A`` (..., 4, 3)
    actuator points; ``Bj`` (..., 4, 3) ball-joint centres B_i (Eq. 12); ``centre`` (..., 3)
    the nacelle centre B; ``BC`` (..., 4, 3) the vector B->C_k of each chain; ``C``
    (..., 2, 3) the points C1, C2; ``S`` (..., 4, 3) unit B_i->A_i; ``w`` (..., 4, 3)
    ``A_iB_i x u_i``; ``Sn`` unit ``w``; ``c_raw`` (..., 2, 3) the unnormalised
    ``(S_n1 x S_n2) x v`` and ``(S_n3 x S_n4) x v``; ``SC`` (..., 2, 3) their unit vectors
    ``S_C1``, ``S_C2`` (Eqs. 48-49)."""

    q: np.ndarray
    A: np.ndarray
    Bj: np.ndarray
    centre: np.ndarray
    BC: np.ndarray
    C: np.ndarray
    S: np.ndarray
    w: np.ndarray
    Sn: np.ndarray
    c_raw: np.ndarray
    SC: np.ndarray


def h4_geometry(pose, params=None, branch=1) -> H4Geometry:
    """All points and directions entering J_S (Eqs. 7-12, 46-51)."""
    P = _p(params)
    pose = np.asarray(pose, dtype=float)
    q = h4_ik(P.h, P.d, P.rail_origins, P.rail_dirs, P.rod_lengths, pose, branch)
    A = P.rail_origins + q[..., None] * P.rail_dirs
    Bj = h4_ball_joints(P.h, P.d, pose)
    centre = pose[..., :3]
    th = pose[..., 3]
    bc1 = P.h * np.stack([-np.cos(th), -np.sin(th), np.zeros_like(th)], axis=-1)
    BC = np.stack([bc1, bc1, -bc1, -bc1], axis=-2)
    C = centre[..., None, :] + np.stack([bc1, -bc1], axis=-2)
    AB = Bj - A
    S = _unit(A - Bj)
    w = np.cross(AB, P.u)
    Sn = _unit(w)
    c1 = np.cross(np.cross(Sn[..., 0, :], Sn[..., 1, :]), V_AXIS)
    c2 = np.cross(np.cross(Sn[..., 2, :], Sn[..., 3, :]), V_AXIS)
    c_raw = np.stack([c1, c2], axis=-2)
    return H4Geometry(q=q, A=A, Bj=Bj, centre=centre, BC=BC, C=C, S=S, w=w, Sn=Sn, c_raw=c_raw, SC=_unit(c_raw))


def h4_constraint_directions(pose, params=None, branch=1):
    """``(S_C1, S_C2)`` (each (..., 3)): unit vectors along ``(S_n1 x S_n2) x v`` and
    ``(S_n3 x S_n4) x v`` with ``S_ni = unit(A_iB_i x u_i)`` (section 4.2, Eqs. 48-49)."""
    g = h4_geometry(pose, params, branch)
    return g.SC[..., 0, :], g.SC[..., 1, :]


def h4_governing_lines(pose, params=None, branch=1):
    """Governing-line matrix ``J_S`` (Eq. 51), shape (..., 6, 6); columns are Plucker
    coordinates (direction; moment about B): ``[S_i; BC_k x S_i]`` for the rod forces
    f_1..f_4 and ``[0; S_C1]``, ``[0; S_C2]`` for the constraint moments m_C1, m_C2, so
    that ``J_S [f; m_C] = [F_e; M_e]`` (Eqs. 51-52). Independent of z."""
    g = h4_geometry(pose, params, branch)
    force = np.concatenate([g.S, np.cross(g.BC, g.S)], axis=-1)
    cons = np.concatenate([np.zeros_like(g.SC), g.SC], axis=-1)
    return np.swapaxes(np.concatenate([force, cons], axis=-2), -1, -2)


def klein_form(lines):
    """Klein quadric form ``l1 l4 + l2 l5 + l3 l6`` of each column (Eq. 53; also the Plucker
    relation Eq. 44). ``lines`` (..., 6, k) -> (..., k); zero for real lines."""
    lines = np.asarray(lines, dtype=float)
    return np.sum(lines[..., :3, :] * lines[..., 3:, :], axis=-2)


def reciprocal_product(lines, twist):
    """``l . v_B + lbar . omega`` for each column of ``lines`` (..., 6, k) with the twist
    ``(omega; v_B)`` (..., 6) (Eq. 45 with the wrench (F, M) = (l, lbar)). -> (..., k)."""
    lines = np.asarray(lines, dtype=float)
    twist = np.asarray(twist, dtype=float)
    return np.einsum("...ik,...i->...k", lines, np.einsum("ij,...j->...i", OMEGA, twist))


def h4_serial_jacobian(pose, params=None, branch=1):
    """``J_P = diag(cos theta_i)`` with ``cos theta_i = z_i . S_i`` (Eqs. 54-56), (..., 4, 4):
    ``J_P f = tau`` maps rod forces to actuator forces. Serial (actuator) singularity when a
    rod is perpendicular to its rail (the chapter prints theta_i = pi/2 + k pi, k = 1..n;
    k = 0 belongs there too). Equals ``-diag(J_q) / M_i`` with J_q of Eq. (34)."""
    P = _p(params)
    g = h4_geometry(pose, params, branch)
    c = np.einsum("...ij,ij->...i", g.S, P.rail_dirs)
    return c[..., :, None] * np.eye(4)


# --------------------------------------------------------------------------------------
# singularity conditions
# --------------------------------------------------------------------------------------
def h4_constraint_residual(pose, params=None, branch=1, normalized=True):
    """Constraint-singularity function ``(S_C1 x S_C2) . v`` (Eqs. 57, 64), (...,).

    ``normalized=False`` gives the smooth product ``(c1 x c2) . v`` of the unnormalised
    directions (= |c1||c2| times the normalised value); it also vanishes where
    ``S_n1 x S_n2 || v`` (c1 = 0), where S_C1 is undefined -- filter those roots."""
    g = h4_geometry(pose, params, branch)
    c = g.SC if normalized else g.c_raw
    return np.cross(c[..., 0, :], c[..., 1, :]) @ V_AXIS


def h4_parallel_factor(pose, params=None, branch=1):
    """``((S_1 x S_2) x (S_3 x S_4)) . ((C2 - C1) x v)`` (...,): the second factor of det J_S.
    Zero iff a twist (theta_dot v; v_B) of the 4-DOF motion is reciprocal to the four rod
    lines, i.e. iff the 4x4 inverse Jacobian of Eq. (35) is singular (Type-II / parallel
    singularity of the 4-DOF robot). Exactly: ``det J_x = M1 M2 M3 M4 * factor`` and
    ``det J^-1 = factor / det J_P`` (v = +z; Eq. 34 with the definition-consistent sign of
    the theta column)."""
    g = h4_geometry(pose, params, branch)
    n1 = np.cross(g.S[..., 0, :], g.S[..., 1, :])
    n2 = np.cross(g.S[..., 2, :], g.S[..., 3, :])
    c = g.C[..., 1, :] - g.C[..., 0, :]
    return np.einsum("...i,...i->...", np.cross(n1, n2), np.cross(c, V_AXIS))


def h4_det_factors(pose, params=None, branch=1):
    """``(det J_S, constraint factor, parallel factor)`` with
    ``det J_S = constraint * parallel`` exactly (derivation note, section H4.2)."""
    J = h4_governing_lines(pose, params, branch)
    return np.linalg.det(J), h4_constraint_residual(pose, params, branch), h4_parallel_factor(pose, params, branch)


def h4_architecture_residual(pose, params=None, branch=1):
    """Architecture-singularity conditions (..., 2): ``[(C2 - C1) . (S_1 x S_2),
    (C1 - C2) . (S_3 x S_4)]``. Both vanish iff the first four columns of J_S are linearly
    dependent (for S_1 not parallel to S_2 and S_3 not parallel to S_4): the pencils of
    lines 1-2 (through C1) and 3-4 (through C2) then share the line C1C2 (condition 3b)."""
    g = h4_geometry(pose, params, branch)
    c = g.C[..., 1, :] - g.C[..., 0, :]
    g1 = np.einsum("...i,...i->...", c, np.cross(g.S[..., 0, :], g.S[..., 1, :]))
    g2 = np.einsum("...i,...i->...", -c, np.cross(g.S[..., 2, :], g.S[..., 3, :]))
    return np.stack([g1, g2], axis=-1)


def classify_lines(lines, rank_rtol=1e-8, meet_atol=1e-8):
    """Grassmann classification of a set of lines (section 4.1.2, after Merlet 2006).

    ``lines`` (6, k) Plucker columns with unit directions. Returns a dict with ``rank``,
    ``singular_values``, ``pairs`` (list of intersecting index pairs; parallel lines meet at
    infinity and count) and ``condition``:

    * ``"full"`` rank k (no dependency);
    * for rank 3 (four lines spanning a "plane" of line space): ``"3c"`` all lines through
      one point (possibly at infinity), ``"3d"`` all coplanar, ``"3b"`` two planar pencils
      with a common line (some but not all pairs meet), ``"3a"`` a regulus (no pair meets);
    * ``"rank<=2"`` otherwise (pencil or coincident lines).

    A set in which every pair meets is concurrent or coplanar; a regulus has no meeting
    pair; so the pair test separates 3a/3b/{3c, 3d}. ``meet_atol`` is in length units."""
    L = np.asarray(lines, dtype=float)
    k = L.shape[1]
    sv = np.linalg.svd(L, compute_uv=False)
    rank = int(np.sum(sv > rank_rtol * sv[0]))
    pairs = []
    for a in range(k):
        for b in range(a + 1, k):
            if abs(L[:3, a] @ L[3:, b] + L[:3, b] @ L[3:, a]) <= meet_atol:
                pairs.append((a, b))
    if rank == k:
        cond = "full"
    elif rank == 3:
        if len(pairs) == k * (k - 1) // 2:
            # concurrent (3c) if a common point (or a common direction) exists, else coplanar
            l, m = L[:3].T, L[3:].T
            if np.all(np.linalg.norm(np.cross(l[0], l), axis=1) <= 1e-8):
                cond = "3c"
            else:
                # X x l_i = m_i  <=>  -[l_i]x X = m_i
                Amat = np.concatenate([-_skew(li) for li in l])
                X, *_ = np.linalg.lstsq(Amat, m.reshape(-1), rcond=None)
                cond = "3c" if np.linalg.norm(Amat @ X - m.reshape(-1)) <= meet_atol * k else "3d"
        elif pairs:
            cond = "3b"
        else:
            cond = "3a"
    else:
        cond = "rank<=2"
    return {"rank": rank, "singular_values": sv, "pairs": pairs, "condition": cond}


def _skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


#: Chapter section 4.3 names: Type I = condition 3c, Type II = condition 3b.
GRASSMANN_TYPE = {"3c": "Type I", "3b": "Type II", "3d": "coplanar (3d)", "3a": "regulus (3a)"}


def h4_architecture_type(pose, params=None, branch=1, rank_rtol=1e-8, meet_atol=1e-8):
    """Classify the first four columns of J_S (section 4.3) at one pose: the dict of
    :func:`classify_lines` plus ``type`` ("Type I", "Type II", ... or None when the four
    lines are independent)."""
    J = h4_governing_lines(pose, params, branch)
    out = classify_lines(J[:, :4], rank_rtol, meet_atol)
    out["type"] = GRASSMANN_TYPE.get(out["condition"])
    return out


# --------------------------------------------------------------------------------------
# projection onto singular sets (the chapter rounds its poses to 4 decimals)
# --------------------------------------------------------------------------------------
def newton_project(fun, x0, tol=1e-14, maxiter=50, step=1e-7):
    """Minimum-norm Gauss-Newton projection onto ``{x : fun(x) = 0}``: ``x <- x -
    pinv(J) f`` with a central-difference Jacobian. Returns ``(x, f(x), iterations)``.
    From a rounded pose this converges to (approximately) the nearest point of the set."""
    x = np.asarray(x0, dtype=float).copy()
    for it in range(maxiter):
        f = np.atleast_1d(fun(x))
        if not np.all(np.isfinite(f)) or np.max(np.abs(f)) <= tol:
            return x, f, it  # converged, or left the reachable set (f is NaN there)
        J = np.stack([(np.atleast_1d(fun(x + step * e)) - np.atleast_1d(fun(x - step * e))) / (2 * step)
                      for e in np.eye(x.size)], axis=-1)
        if not np.all(np.isfinite(J)):
            return x, f, it
        x = x - np.linalg.pinv(J) @ f
    return x, np.atleast_1d(fun(x)), maxiter


def _project(pose, res, params, branch, free=(0, 1, 3)):
    pose = np.asarray(pose, dtype=float).copy()
    free = list(free)

    def fun(v):
        p = pose.copy()
        p[free] = v
        return res(p, params, branch)

    v, f, _ = newton_project(fun, pose[free])
    out = pose.copy()
    out[free] = v
    return out, f


def h4_project_architecture(pose, params=None, branch=1, free=(0, 1, 3)):
    """Nearest (min-norm Newton) pose with a rank-deficient first-four-column block, moving
    the coordinates ``free`` (default x, y, theta; z is irrelevant). Returns
    ``(pose, residual)``. The set is a curve in (x, y, theta): two conditions."""
    return _project(pose, h4_architecture_residual, params, branch, free)


def h4_trace_architecture_curve(pose, step=0.01, n_steps=10, sign=1.0, params=None, branch=1):
    """Follow the architecture-singular curve (both conditions of
    :func:`h4_architecture_residual`, a curve in (x, y, theta)) from a pose on it:
    predictor along the null vector of the residual Jacobian (oriented by ``sign`` on its
    largest component), min-norm Newton corrector. Stops early at the reachable-set
    boundary. Returns an (n, 4) array of poses (z kept), the start included."""
    pose = np.asarray(pose, dtype=float)
    free = [0, 1, 3]

    def fun(v):
        p = pose.copy()
        p[free] = v
        return h4_architecture_residual(p, params, branch)

    x = pose[free].copy()
    out = [pose.copy()]
    t_prev = None
    for _ in range(n_steps):
        J = np.stack([(fun(x + 1e-7 * e) - fun(x - 1e-7 * e)) / 2e-7 for e in np.eye(3)], axis=-1)
        if not np.all(np.isfinite(J)):
            break
        t = np.linalg.svd(J)[2][-1]
        if t_prev is None:
            t = t * sign * np.sign(t[np.argmax(np.abs(t))])
        elif t @ t_prev < 0:
            t = -t
        y, f, _ = newton_project(fun, x + step * t)
        if not np.all(np.isfinite(f)) or np.max(np.abs(f)) > 1e-10:
            break
        x, t_prev = y, t
        p = pose.copy()
        p[free] = x
        out.append(p)
    return np.array(out)


def h4_project_constraint(pose, params=None, branch=1, free=(0, 1, 3)):
    """Nearest (min-norm Newton) pose on the constraint-singular surface
    ``(S_C1 x S_C2) . v = 0`` (Eq. 64). Returns ``(pose, residual)``."""
    return _project(pose, h4_constraint_residual, params, branch, free)


# --------------------------------------------------------------------------------------
# LCAA (Eqs. 58-60)
# --------------------------------------------------------------------------------------
@dataclass
class LCAAResult:
    """Closest linear complex (Eqs. 58-60) of a set of k lines.

    ``complex`` (..., 6) the complex ``chi = (c, cbar)`` with ``|c| = 1`` (= the twist
    ``omega = c``, ``v_B = cbar``); ``axis`` (..., 6) ``(c, cbar - p c)``; ``pitch`` (...)
    ``c . cbar``; ``eigenvalue`` (...) the smallest generalised eigenvalue lambda = F(chi);
    ``sigma`` (...) ``sqrt(lambda / (k - 5))``; ``eigenvalues`` (..., 3) all finite
    generalised eigenvalues, ascending; ``degenerate`` (...) True when the direction Gram
    block is rank deficient (then cbar is not unique: the min-norm one is returned)."""

    complex: np.ndarray
    axis: np.ndarray
    pitch: np.ndarray
    eigenvalue: np.ndarray
    sigma: np.ndarray
    eigenvalues: np.ndarray
    degenerate: np.ndarray


def lcaa_matrix(lines):
    """``M = Omega (L L^T) Omega`` (Eq. 60): ``chi^T M chi = sum_i (xbar . l_i + x . lbar_i)^2``
    for the columns ``L_i = (l_i; lbar_i)`` of ``lines`` (..., 6, k). "The Gramian of J_S"
    of the chapter is this matrix -- the Gram matrix of the block-swapped lines, *not*
    ``J_S^T J_S``."""
    L = np.asarray(lines, dtype=float)
    G = L @ np.swapaxes(L, -1, -2)
    return OMEGA @ G @ OMEGA


def complex_moments(lines, chi):
    """Moments ``m(L_i, C) = |cbar . l_i + c . lbar_i| / |c|`` (Eq. 58), (..., k)."""
    chi = np.asarray(chi, dtype=float)
    return np.abs(reciprocal_product(lines, chi)) / np.linalg.norm(chi[..., :3], axis=-1)[..., None]


def _fix_sign(chi):
    c = chi[..., :3]
    idx = np.argmax(np.abs(c), axis=-1)
    s = np.sign(np.take_along_axis(c, idx[..., None], axis=-1))
    s = np.where(s == 0, 1.0, s)
    return chi * s


def lcaa(lines, method="schur", rcond=1e-12):
    """Closest linear complex to the lines (Pottmann et al. 1999; chapter Eqs. 58-60).

    Minimises ``F(chi) = chi^T M chi`` subject to ``chi^T D chi = |x|^2 = 1`` with
    ``D = diag(1, 1, 1, 0, 0, 0)``: the generalised eigenproblem ``M chi = lambda D chi``.
    Because D is singular the pencil has three infinite eigenvalues; the finite ones are
    those of the 3x3 Schur complement (``method="schur"``, default)::

        M = [[M11, M12], [M21, M22]]  (M22 = sum l_i l_i^T, the direction Gram block)
        S = M11 - M12 M22^+ M21,   S x = lambda x,   xbar = -M22^+ M21 x

    (valid with the pseudo-inverse because M is PSD). ``method="qz"`` solves the 6x6 pencil
    with ``scipy.linalg.eig(M, D)`` and drops the infinite eigenvalues (a cross-check; it
    is unreliable when M22 is singular). ``lines`` (..., 6, k), k > 5 for sigma."""
    L = np.asarray(lines, dtype=float)
    k = L.shape[-1]
    M = lcaa_matrix(L)
    if method == "schur":
        M11, M12, M22 = M[..., :3, :3], M[..., :3, 3:], M[..., 3:, 3:]
        M21 = np.swapaxes(M12, -1, -2)
        Pinv = np.linalg.pinv(M22, rcond=rcond, hermitian=True)
        S = M11 - M12 @ Pinv @ M21
        S = 0.5 * (S + np.swapaxes(S, -1, -2))
        lam, V = np.linalg.eigh(S)
        x = V[..., :, 0]
        xbar = -np.einsum("...ij,...j->...i", Pinv @ M21, x)
        chi = np.concatenate([x, xbar], axis=-1)
        sv22 = np.linalg.eigvalsh(M22)
        degenerate = sv22[..., 0] <= rcond * np.maximum(sv22[..., -1], 1e-300)
    elif method == "qz":
        D = np.diag([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
        flat = M.reshape(-1, 6, 6)
        lam_l, chi_l = [], []
        for Mi in flat:
            w, vr = sla.eig(Mi, D)
            ok = np.isfinite(w) & (np.abs(w) < 1e12 * max(1.0, np.abs(Mi).max()))
            wf, vf = w[ok].real, vr[:, ok].real
            order = np.argsort(wf)
            wf, vf = wf[order], vf[:, order]
            if wf.size < 3:  # singular pencil: pad (method unreliable here)
                wf = np.concatenate([wf, np.full(3 - wf.size, np.nan)])
            lam_l.append(wf[:3])
            v0 = vf[:, 0] / np.linalg.norm(vf[:3, 0])
            chi_l.append(v0)
        lam = np.array(lam_l).reshape(M.shape[:-2] + (3,))
        chi = np.array(chi_l).reshape(M.shape[:-2] + (6,))
        degenerate = np.zeros(M.shape[:-2], dtype=bool)
    else:
        raise ValueError(f"unknown method {method!r}")
    chi = _fix_sign(chi)
    c, cbar = chi[..., :3], chi[..., 3:]
    pitch = np.einsum("...i,...i->...", c, cbar) / np.einsum("...i,...i->...", c, c)
    axis = np.concatenate([c, cbar - pitch[..., None] * c], axis=-1)
    # lambda_min = F(chi) evaluated from the residuals (Eq. 60), not from chi^T M chi or the
    # eigenvalue: near a singularity the squared residuals are accurate to ~eps^2 while
    # chi^T M chi carries an absolute rounding error ~eps |M| (sigma = sqrt would be ~1e-8).
    lam0 = np.sum(reciprocal_product(L, chi) ** 2, axis=-1)
    with np.errstate(invalid="ignore"):
        sigma = np.sqrt(np.maximum(lam0, 0.0) / (k - 5)) if k > 5 else np.full_like(lam0, np.nan)
    return LCAAResult(complex=chi, axis=axis, pitch=pitch, eigenvalue=lam0, sigma=sigma,
                      eigenvalues=lam, degenerate=degenerate)


def h4_lcaa(pose, params=None, branch=1, method="schur"):
    """LCAA of the six governing lines of J_S at the pose(s) (section 4.3-4.4); axis moments
    about the nacelle centre B; ``sigma = sqrt(lambda)`` (k = 6)."""
    return lcaa(h4_governing_lines(pose, params, branch), method=method)


def h4_null_twist(pose, params=None, branch=1):
    """Unit twist ``(omega; v_B)`` most nearly reciprocal to all columns of J_S (last left
    singular vector of ``J_S`` mapped through Omega). Exactly reciprocal at a singularity.
    Returns ``(twist (..., 6), smallest singular value (...))``."""
    J = h4_governing_lines(pose, params, branch)
    U, s, _ = np.linalg.svd(J)
    u = U[..., :, -1]  # u^T J = s_min v^T; u = (v_B part; omega part)
    twist = np.concatenate([u[..., 3:], u[..., :3]], axis=-1)
    return twist, s[..., -1]


# --------------------------------------------------------------------------------------
# maps (Figs. 20-22)
# --------------------------------------------------------------------------------------
def h4_lcaa_map(xs, ys, theta=CHAPTER_MAP_THETA, z=0.0, params=None, branch=1):
    """sigma and pitch of the closest linear complex over the grid ``xs x ys`` at fixed
    (theta, z) (Figs. 21-22; the chapter uses x in [-10.1, -9.1], y in [-9.9, -8.9],
    z = 0, theta = -1.5080). Returns a dict of (nx, ny) arrays (``indexing="ij"``):
    ``sigma``, ``pitch``, ``eigenvalue``, ``det`` (det J_S), ``reachable`` (bool; every
    field is NaN where some chain cannot reach, i.e. the Eq. (11) discriminant < 0)."""
    X, Y = np.meshgrid(np.asarray(xs, float), np.asarray(ys, float), indexing="ij")
    poses = np.stack([X, Y, np.full_like(X, z), np.full_like(X, theta)], axis=-1).reshape(-1, 4)
    P = _p(params)
    q = h4_ik(P.h, P.d, P.rail_origins, P.rail_dirs, P.rod_lengths, poses, branch)
    ok = ~np.isnan(q).any(axis=-1)
    out = {k: np.full(poses.shape[0], np.nan) for k in ("sigma", "pitch", "eigenvalue", "det")}
    if ok.any():
        J = h4_governing_lines(poses[ok], params, branch)
        r = lcaa(J)
        out["sigma"][ok], out["pitch"][ok], out["eigenvalue"][ok] = r.sigma, r.pitch, r.eigenvalue
        out["det"][ok] = np.linalg.det(J)
    out = {k: v.reshape(X.shape) for k, v in out.items()}
    out["reachable"] = ok.reshape(X.shape)
    out["x"], out["y"] = X, Y
    return out


def h4_constraint_surface(xs, ys, n_theta=721, z=0.0, params=None, branch=1, max_roots=8):
    """The constraint-singular surface of Eq. (64)/Fig. 20 as theta(x, y): for every grid
    node all theta in [-pi, pi) with ``(S_C1 x S_C2) . v = 0``. Sign changes of the smooth
    unnormalised product on an ``n_theta`` grid are refined with Brent's method; roots
    where ``c1`` or ``c2`` vanish (S_C undefined) or a chain is unreachable are dropped.
    Returns an array (nx, ny, max_roots), NaN-padded, ascending in theta."""
    xs, ys = np.asarray(xs, float), np.asarray(ys, float)
    th = np.linspace(-np.pi, np.pi, n_theta, endpoint=False)
    out = np.full((xs.size, ys.size, max_roots), np.nan)
    for i, x in enumerate(xs):
        for j, y in enumerate(ys):
            poses = np.stack([np.full_like(th, x), np.full_like(th, y), np.full_like(th, z), th], axis=-1)
            f = h4_constraint_residual(poses, params, branch, normalized=False)
            fw = np.append(f, f[0])  # periodic
            tw = np.append(th, np.pi)
            roots = []
            for a in range(n_theta):
                fa, fb = fw[a], fw[a + 1]
                if not (np.isfinite(fa) and np.isfinite(fb)) or fa * fb > 0:
                    continue

                def g(t):
                    return float(h4_constraint_residual(np.array([x, y, z, t]), params, branch, normalized=False))

                if fa == 0.0:
                    r = tw[a]
                elif fb == 0.0:
                    r = tw[a + 1]
                else:
                    r = optimize.brentq(g, tw[a], tw[a + 1], xtol=1e-14)
                geo = h4_geometry(np.array([x, y, z, r]), params, branch)
                if np.min(np.linalg.norm(geo.c_raw, axis=-1)) < 1e-9:
                    continue  # S_C1 or S_C2 undefined: not a root of the normalised Eq. (64)
                r = (r + np.pi) % (2 * np.pi) - np.pi
                if all(abs(r - s) > 1e-9 for s in roots):
                    roots.append(r)
            roots = sorted(roots)[:max_roots]
            out[i, j, : len(roots)] = roots
    return out


# --------------------------------------------------------------------------------------
# reproductions (chapter section 4.4)
# --------------------------------------------------------------------------------------
def projected_architecture_pose():
    """Eq. (62) pose projected onto the rank-deficient set (z = 0)."""
    return h4_project_architecture(CHAPTER_ARCHITECTURE_POSE)[0]


def projected_constraint_pose():
    """Eq. (63) pose projected onto the constraint-singular surface (z = 0)."""
    return h4_project_constraint(CHAPTER_CONSTRAINT_POSE)[0]


def _arch_lcaa():
    return h4_lcaa(projected_architecture_pose())


def _cons_lcaa():
    return h4_lcaa(projected_constraint_pose())


def _arch_rank_ratio_printed():
    s = np.linalg.svd(h4_governing_lines(CHAPTER_ARCHITECTURE_POSE)[:, :4], compute_uv=False)
    return float(s[-1] / s[0])


def _arch_type():
    return h4_architecture_type(projected_architecture_pose())["condition"]


def _cons_sc1():
    return h4_constraint_directions(projected_constraint_pose())[0]


def _cons_sc2():
    return h4_constraint_directions(projected_constraint_pose())[1]


def _wrong_gram_pitch():
    """Pitch with the column Gram J_S^T J_S in place of Omega J_S J_S^T Omega."""
    J = h4_governing_lines(projected_architecture_pose())
    M = J.T @ J
    M11, M12, M22 = M[:3, :3], M[:3, 3:], M[3:, 3:]
    S = M11 - M12 @ np.linalg.pinv(M22) @ M12.T
    lam, V = np.linalg.eigh(0.5 * (S + S.T))
    x = V[:, 0]
    xb = -np.linalg.pinv(M22) @ M12.T @ x
    return float(x @ xb)


def _origin_frame_axis():
    """Architecture-case axis with moments about the world origin (z = 0) instead of B."""
    pose = projected_architecture_pose()
    r = _arch_lcaa()
    c, m = r.axis[:3], r.axis[3:]
    return np.concatenate([c, m + np.cross(pose[:3], c)])


def _map_reachable_fraction():
    xs = np.linspace(*CHAPTER_MAP_X, 41)
    ys = np.linspace(*CHAPTER_MAP_Y, 41)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    P = h4_chapter_params()
    poses = np.stack([X, Y, np.zeros_like(X), np.full_like(X, CHAPTER_MAP_THETA)], -1).reshape(-1, 4)
    q = h4_ik(P.h, P.d, P.rail_origins, P.rail_dirs, P.rod_lengths, poses)
    return float(np.mean(~np.isnan(q).any(axis=-1)))


def _map_min_sigma_off_point():
    """sigma on the det J_S = 0 locus crossing the Fig. 21 window, away from the
    rank-deficient point: the root of det J_S along the line x = -9.2 (theta = -1.5080)."""
    x = -9.2

    def det_at(y):
        return float(np.linalg.det(h4_governing_lines(np.array([x, y, 0.0, CHAPTER_MAP_THETA]))))

    ys = np.linspace(*CHAPTER_MAP_Y, 101)
    with np.errstate(invalid="ignore"):
        vals = np.array([det_at(y) for y in ys])
    ok = np.isfinite(vals[:-1]) & np.isfinite(vals[1:]) & (np.sign(vals[:-1]) != np.sign(vals[1:]))
    i = int(np.flatnonzero(ok)[0])
    yr = optimize.brentq(det_at, ys[i], ys[i + 1], xtol=1e-14)
    pose = np.array([x, yr, 0.0, CHAPTER_MAP_THETA])
    r = h4_lcaa(pose)
    arch = projected_architecture_pose()
    return {"x": x, "y": yr, "sigma": float(r.sigma), "pitch": float(r.pitch),
            "distance_to_rank_deficient_pose": float(np.hypot(x - arch[0], yr - arch[1]))}


VALUES = {
    "Eq. (62): first four columns of J_S rank deficient at x=-9.5812, y=-9.4130, theta=-1.5080": _arch_rank_ratio_printed,
    "Section 4.4 architecture case: closest linear complex axis A": lambda: _arch_lcaa().axis,
    "Section 4.4 architecture case: pitch p = c.cbar/|c|^2": lambda: float(_arch_lcaa().pitch),
    "Section 4.4 architecture case: sigma = sqrt(lambda/(k-5)) = 0": lambda: float(_arch_lcaa().sigma),
    "Discussion: the architecture singularity satisfies Type I (condition 3c, A1A2 and "
                "A3A4 intersection points superposed)": _arch_type,
    "Eq. (63): constraint singularity (S_C1 x S_C2).v = 0 at x=-3.6683, y=3.3709, theta=-2.3905": lambda: float(h4_constraint_residual(CHAPTER_CONSTRAINT_POSE)),
    "Section 4.4: S_C1 = [0.3599 -0.9330 0]": _cons_sc1,
    "Section 4.4: S_C2 = -S_C1": _cons_sc2,
    "Section 4.4 constraint case: closest linear complex axis A": lambda: _cons_lcaa().axis,
    "Section 4.4 constraint case: pitch": lambda: float(_cons_lcaa().pitch),
    "Section 4.4 constraint case: axis direction perpendicular to S_C1 (a . S_C1 = 0)": lambda: float(_cons_lcaa().axis[:3] @ _cons_sc1()),
    "Eq. (60): 'M is the Gramian matrix of J_S' (read as J_S^T J_S): architecture pitch": _wrong_gram_pitch,
    "Frame of the LCAA axis: moments about the world origin (z = 0) instead of B": _origin_frame_axis,
    "Figs. 21-22 window x in [-10.1,-9.1], y in [-9.9,-8.9], theta=-1.5080: fraction "
                "of the window reachable (branch +1)": _map_reachable_fraction,
    "Section 4.4 after Fig. 22: in the neighbourhood 'the manipulator is no longer in a "
                "singular position' (sigma > 0 off the singular pose)": _map_min_sigma_off_point,
}
