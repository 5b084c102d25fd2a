"""H4 architecture checks and physical workspace: pure-numpy reference (the ground truth
that the Rust port and the Python API are tested against).

Source: "A Novel 4-DOF Parallel Manipulator H4", InTech 2008 ("the chapter"), section 2
(Eqs. 1-6, Figs. 3-7), section 3.2.2 (numerical example), section 4.3 (Eq. 57, 63) and
section 5 (workspace restrictions). Conventions are those of ``CONVENTIONS.md``: pose
``[x, y, z, theta]``, theta counter-clockwise about v = +z, ball-joint centres of Eq. (12),
``A_i = P_i + q_i z_i``, branch +1 (actuator above its ball joint). Lengths in the
chapter's units (mm) for the chapter preset; every formula is unit-consistent.

What is here (each function cites the chapter equation it implements):

* mobility count, Eq. (1): :func:`grubler_kutzbach`, :func:`parse_chain`, :func:`h4_mobility`
* the architecture conditions Eqs. (2)-(6) (and Eq. 57, which is equivalent to Eq. 5):
  :func:`architecture_conditions`, with the numerical oracle
  :func:`instantaneous_mobility` (rank of the velocity constraints of the explicit
  parallelogram model; it does not use Eq. 5)
* variants as parameter sets: :func:`chapter_params`, :func:`symmetric_params`,
  :func:`inclined_rails_params`, :func:`rigid_asymmetric_params` (Fig. 7)
* generalised inverse kinematics Eq. (11) with arbitrary rail directions: :func:`ik`
* closure Eq. (14) solved by Newton from a guess: :func:`solve_closure`
* geometry of the physical model (rod pairs, rails, nacelle bars) and the limits of
  section 5: :func:`segment_distance` (closed form), :func:`segment_parallelogram_hits`,
  :func:`parallelogram_distance`, :func:`check_limits`
* the second forward-kinematics solution and its interference (section 3.2.2, Fig. 11):
  :func:`second_solution_interference`
* workspace by discretisation (section 5): :func:`workspace_grid`
* :data:`VALUES`: chapter items (``parakin.papers.h4_chapter``) computed here.

All pose-dependent functions accept one pose ``(4,)`` or a batch ``(N, 4)`` (any leading
shape ``(..., 4)``) and vectorise over the leading axes.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass, field, replace

import numpy as np

from .kinematics import H4_E1, H4_E2, h4_ball_joints, rot_z

# --------------------------------------------------------------------------------------
# small vector helpers
# --------------------------------------------------------------------------------------


def _dot(a, b):
    return np.sum(a * b, axis=-1)


def _norm(a):
    return np.sqrt(_dot(a, a))


def _unit(a, tiny=1e-300):
    n = _norm(a)
    return a / np.where(n > tiny, n, 1.0)[..., None]


# --------------------------------------------------------------------------------------
# 1. mobility count, Eq. (1)
# --------------------------------------------------------------------------------------

#: Degrees of freedom of the lower pairs (spatial).
JOINT_DOF = {"P": 1, "R": 1, "H": 1, "C": 2, "U": 2, "S": 3, "E": 3}


@dataclass(frozen=True)
class ChainGraph:
    """A limb as a graph fragment between ground and a platform body.

    ``joints`` lists the joint letters, ``n_bodies`` the moving bodies inside the limb
    (not ground, not the platform), ``idle`` the idle (internal) DOFs, e.g. the spin of a
    rod between two spherical joints."""

    text: str
    joints: tuple
    n_bodies: int
    idle: int

    @property
    def dof_sum(self):
        return sum(JOINT_DOF[j] for j in self.joints)

    @property
    def connectivity(self):
        """DOF of the limb's tip relative to ground (serial limbs: the joint sum; a
        (U-S)2 / (S-S)2 group counts as one U-U, the chapter's "quasi-equivalence")."""
        if "(" not in self.text:
            return self.dof_sum - self.idle
        # parallelogram group (X-Y)2: equivalent to a U-U pair = 4 DOF
        prefix = self.text.split("(")[0].strip("-")
        return sum(JOINT_DOF[j] for j in prefix.split("-") if j) + 4


def parse_chain(text):
    """Parse a limb description such as ``"P-U-U"``, ``"P-U-S"``, ``"R-U-U"``,
    ``"P-(U-S)2"`` or ``"P-(S-S)2"`` (the chapter's notation, section 2.1.2).

    A parenthesised group ``(J1-...-Jg)n`` at the end is ``n`` identical serial sub-chains
    in parallel from the last prefix body to the platform (a parallelogram for n = 2).
    Every binary link between two S joints adds one idle DOF (rod spin)."""
    text = text.replace(" ", "").upper()
    m = re.fullmatch(r"((?:[A-Z]-)*)(?:\(([A-Z](?:-[A-Z])*)\)(\d+))?([A-Z](?:-[A-Z])*)?", text)
    if m is None:
        raise ValueError(f"cannot parse chain {text!r}")
    prefix = [j for j in m.group(1).split("-") if j]
    if m.group(2) is not None:
        if m.group(4):
            raise ValueError("a parallel group must end the chain")
        sub = m.group(2).split("-")
        n = int(m.group(3))
        joints = tuple(prefix + sub * n)
        n_bodies = len(prefix) + n * (len(sub) - 1)
        idle = n * sum(1 for a, b in zip(sub, sub[1:]) if a == b == "S")
        if prefix and sub and prefix[-1] == "S" and sub[0] == "S":
            raise ValueError("S-S across the group boundary is not supported")
    else:
        serial = prefix + (m.group(4).split("-") if m.group(4) else [])
        if not serial:
            raise ValueError("empty chain")
        joints = tuple(serial)
        n_bodies = len(serial) - 1
        idle = sum(1 for a, b in zip(serial, serial[1:]) if a == b == "S")
    for j in joints:
        if j not in JOINT_DOF:
            raise ValueError(f"unknown joint {j!r} in {text!r}")
    return ChainGraph(text, joints, n_bodies, idle)


@dataclass(frozen=True)
class MobilityCount:
    """Terms of Eq. (1), ``m = sum(dof_i) - 6 L`` (minus idle DOFs)."""

    mobility: int
    dof_sum: int
    loops: int
    n_bodies: int  # including ground
    n_joints: int
    idle: int
    terms: dict = field(default_factory=dict)  # per-chain / platform DOF contributions


def grubler_kutzbach(n_bodies, joint_dofs, idle=0, lam=6):
    """Eq. (1), ``m = sum_i dof_i - 6 L``, with ``L = J - (N - 1)`` independent loops for
    ``J`` joints and ``N`` bodies (ground included), minus ``idle`` internal DOFs.
    ``lam`` = 6 (spatial) or 3 (planar)."""
    joint_dofs = list(joint_dofs)
    loops = len(joint_dofs) - (n_bodies - 1)
    m = sum(joint_dofs) - lam * loops - idle
    return MobilityCount(int(m), int(sum(joint_dofs)), int(loops), int(n_bodies), len(joint_dofs), int(idle))


def h4_mobility(chains=("P-U-U",) * 4, nacelle="articulated"):
    """Mobility of an H4-type mechanism, Eq. (1).

    ``chains``: four (or any number of) limb strings, see :func:`parse_chain`.
    ``nacelle``: ``"articulated"`` = the chapter's nacelle, two lateral bars B1B2, B3B4 and
    the central bar C1C2 joined by two revolute joints (3 bodies, 2 R joints);
    ``"rigid"`` = one platform body (the asymmetric design of Fig. 7); or a tuple
    ``(n_platform_bodies, platform_joint_letters)``.

    For the chapter's design, four P-U-U chains give 4 x 5 = 20, the two R joints 2,
    ``sum = 22``, ``L = 3`` and ``m = 22 - 18 = 4`` (section 2.1.2)."""
    if nacelle == "articulated":
        nb, pj = 3, ("R", "R")
    elif nacelle == "rigid":
        nb, pj = 1, ()
    else:
        nb, pj = nacelle
    graphs = [parse_chain(c) if isinstance(c, str) else c for c in chains]
    n_bodies = 1 + nb + sum(g.n_bodies for g in graphs)
    dofs = [JOINT_DOF[j] for g in graphs for j in g.joints] + [JOINT_DOF[j] for j in pj]
    idle = sum(g.idle for g in graphs)
    res = grubler_kutzbach(n_bodies, dofs, idle)
    terms = {f"chain{i + 1} {g.text}": g.dof_sum for i, g in enumerate(graphs)}
    terms["platform joints " + "-".join(pj)] = sum(JOINT_DOF[j] for j in pj)
    terms["idle DOFs"] = -idle
    terms["6 L"] = -6 * res.loops
    return replace(res, terms=terms)


# --------------------------------------------------------------------------------------
# 3. variants as parameter sets
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class H4Params:
    """Geometry of an H4-type robot.

    ``rail_origins`` P_i (4, 3); ``rail_dirs`` z_i (4, 3), unit; ``rod_lengths`` M_i (4,);
    ``u`` the rod-pair directions ``u_i = B_i1 B_i2`` (4, 3) *as given* (the chapter prints
    them unnormalised) in the frame of the body carrying the nacelle ends of the rods
    (for the articulated nacelle the lateral bars only translate, so ``u_i`` is constant
    in the world frame); a zero row marks a single-rod chain (P-U-S). ``nacelle``:
    ``"articulated"`` (Eq. 12, lateral bars along y, central bar rotating about v) or
    ``"rigid"`` (Fig. 7: ``B_i = B + Rz(theta) b_i`` with ``platform_points`` b_i)."""

    name: str
    h: float
    d: float
    rail_origins: np.ndarray
    rail_dirs: np.ndarray
    rod_lengths: np.ndarray
    u: np.ndarray
    v: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    branch: np.ndarray = field(default_factory=lambda: np.ones(4))
    nacelle: str = "articulated"
    platform_points: np.ndarray | None = None
    chains: tuple = ("P-(S-S)2",) * 4
    home_pose: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, -42.0, 0.0]))
    description: str = ""

    def __post_init__(self):
        for k in ("rail_origins", "rail_dirs", "rod_lengths", "u", "v", "branch", "home_pose"):
            object.__setattr__(self, k, np.asarray(getattr(self, k), dtype=float))
        object.__setattr__(self, "rail_dirs", _unit(self.rail_dirs))
        if self.platform_points is not None:
            object.__setattr__(self, "platform_points", np.asarray(self.platform_points, dtype=float))


def default_u(rail_origins, home_ball_joints, v=(0.0, 0.0, 1.0)):
    """Rod-pair direction rule ``u_i = unit(v x (B_i - P_i))`` at the home pose: the short
    side of each parallelogram is horizontal and perpendicular to the plan view of its rod.
    It reproduces the four vectors printed in section 3.2.2 (up to their length sqrt 2)."""
    return _unit(np.cross(np.asarray(v, float), np.asarray(home_ball_joints, float) - np.asarray(rail_origins, float)))


_CHAPTER_P = np.array([[-48.0, -48.0, 0.0], [-48.0, 48.0, 0.0], [6.0, 48.0, 0.0], [48.0, -6.0, 0.0]])
_CHAPTER_U = np.array([[-1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def chapter_params():
    """Preset of section 3.2.2 (CONVENTIONS ``H4.chapter_example()``): h = d = 6, Qz = 42,
    M1 = M2 = sqrt(3) Qz, M3 = M4 = sqrt(2) Qz, P_i = (a_i, b_i, 0) with (a_i, b_i) =
    (-48, -48), (-48, 48), (6, 48), (48, -6), rails along +z, u_i as printed. This is the
    chapter's *non-symmetric* actuator arrangement (section 2.2): chains 3 and 4 sit at
    (6, 48) and (48, -6) instead of (48, 48) and (48, -48)."""
    qz = 42.0
    return H4Params(
        name="chapter",
        h=6.0,
        d=6.0,
        rail_origins=_CHAPTER_P.copy(),
        rail_dirs=np.tile([0.0, 0.0, 1.0], (4, 1)),
        rod_lengths=np.array([np.sqrt(3) * qz] * 2 + [np.sqrt(2) * qz] * 2),
        u=_CHAPTER_U.copy(),
        description="H4 of section 3.2.2 (Figs. 10-11), non-symmetric arrangement of section 2.2",
    )


def symmetric_params(radius=48.0, qz=42.0, h=6.0, d=6.0):
    """Symmetric arrangement of section 2.2 / Fig. 6(a): four identical P-(S-S)2 chains
    with vertical rails placed at 90 deg from each other around the nacelle, at
    P_i = (-r, -r), (-r, r), (r, r), (r, -r), all rods of the same length so that the home
    pose (0, 0, -Qz, 0) gives q = 0; u_i by :func:`default_u`. The chapter (section 2.2,
    citing Pierrot & Company 1999) says such an arrangement has "internal singularities";
    :func:`architecture_conditions` finds Eq. (5) violated on the whole central axis
    x = y = 0 (any z, theta: the half-turn symmetry maps chains 1, 2 onto 3, 4) and on the
    plane theta = 0, y = 0 (mirror symmetry)."""
    p = np.array([[-radius, -radius, 0.0], [-radius, radius, 0.0], [radius, radius, 0.0], [radius, -radius, 0.0]])
    home = np.array([0.0, 0.0, -qz, 0.0])
    b0 = h4_ball_joints(h, d, home)
    m = _norm(b0 - p)
    return H4Params(
        name="symmetric",
        h=h,
        d=d,
        rail_origins=p,
        rail_dirs=np.tile([0.0, 0.0, 1.0], (4, 1)),
        rod_lengths=m,
        u=default_u(p, b0),
        home_pose=home,
        description="symmetric (90 deg) actuator arrangement, Fig. 6(a) / section 2.2",
    )


def inclined_rails_params(tilt_deg=20.0, base=None):
    """Variant with rails along arbitrary directions z_i: each rail of ``base`` (default
    the chapter preset) is tilted by ``tilt_deg`` about its own origin, its top leaning
    away from the nacelle axis (z_i = cos(t) e_z + sin(t) e_r with e_r the horizontal unit
    vector from the axis to P_i). P_i, M_i and u_i are kept; q = 0 is then no longer the
    home pose. IK uses the general Eq. (11) with d_i . z_i."""
    base = chapter_params() if base is None else base
    t = np.radians(tilt_deg)
    er = _unit(base.rail_origins * np.array([1.0, 1.0, 0.0]))
    z = np.cos(t) * np.array([0.0, 0.0, 1.0]) + np.sin(t) * er
    return replace(base, name=f"inclined{tilt_deg:g}", rail_dirs=z,
                   description=f"{base.name} with rails tilted {tilt_deg:g} deg outward")


def rigid_asymmetric_params():
    """Asymmetric design of section 2.1.3 / Fig. 7(b): a rigid nacelle carried by two
    P-(U-S)2 parallelograms whose short sides are parallel to the rotation axis
    (u1 = u2 = v, so Eq. 2 gives the rotation axis u1) plus two P-U-S single rods
    (u3 = u4 = 0). Rails and rod lengths as the chapter preset; the nacelle points b_i are
    the home offsets of Eq. (12), b_i = (h E1i, d E2i, 0), so at theta = 0 the ball joints
    coincide with those of the articulated preset."""
    base = chapter_params()
    b = np.stack([6.0 * H4_E1, 6.0 * H4_E2, np.zeros(4)], axis=-1)
    u = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    return replace(base, name="rigid_asymmetric", u=u, nacelle="rigid", platform_points=b,
                   chains=("P-(U-S)2", "P-(U-S)2", "P-U-S", "P-U-S"),
                   description="asymmetric design, Fig. 7(b): 2 P-(U-S)2 + 2 P-U-S, rigid nacelle")


PRESETS = {
    "chapter": chapter_params,
    "symmetric": symmetric_params,
    "inclined": inclined_rails_params,
    "rigid_asymmetric": rigid_asymmetric_params,
}


# --------------------------------------------------------------------------------------
# kinematics on top of parakin.reference.kinematics
# --------------------------------------------------------------------------------------


def ball_joints(params, pose):
    """Ball-joint (rod-pair centre) points B_i, shape (..., 4, 3): Eq. (12) for the
    articulated nacelle, ``B + Rz(theta) b_i`` for the rigid one."""
    pose = np.asarray(pose, dtype=float)
    if params.nacelle == "articulated":
        return h4_ball_joints(params.h, params.d, pose)
    R = rot_z(pose[..., 3])
    return pose[..., None, :3] + np.einsum("...jk,ik->...ij", R, params.platform_points)


def end_body_rotation(params, pose):
    """Rotation of the body carrying the nacelle ends of chain i, shape (..., 4, 3, 3):
    identity for the articulated nacelle (the lateral bars only translate, section 2.1.2),
    Rz(theta) for the rigid one."""
    pose = np.asarray(pose, dtype=float)
    if params.nacelle == "articulated":
        return np.broadcast_to(np.eye(3), pose.shape[:-1] + (4, 3, 3))
    R = rot_z(pose[..., 3])
    return np.broadcast_to(R[..., None, :, :], pose.shape[:-1] + (4, 3, 3))


def ik(params, pose, branch=None):
    """Generalised inverse kinematics, Eq. (11):
    ``q_i = d_i.z_i + branch_i sqrt((d_i.z_i)^2 + M_i^2 - |d_i|^2)``, ``d_i = B_i - P_i``,
    for rails along arbitrary unit z_i. NaN where the discriminant is negative."""
    branch = params.branch if branch is None else np.asarray(branch, dtype=float)
    dvec = ball_joints(params, pose) - params.rail_origins
    dz = _dot(dvec, params.rail_dirs)
    disc = dz**2 + params.rod_lengths**2 - _dot(dvec, dvec)
    with np.errstate(invalid="ignore"):
        return dz + branch * np.where(disc >= 0, np.sqrt(np.maximum(disc, 0.0)), np.nan)


def actuator_points(params, q):
    """A_i = P_i + q_i z_i, shape (..., 4, 3)."""
    q = np.asarray(q, dtype=float)
    return params.rail_origins + q[..., None] * params.rail_dirs


def closure_residuals(params, pose, q):
    """Eq. (14) in the general form ``|A_i B_i|^2 - M_i^2`` (Eq. 13), shape (..., 4)."""
    ab = ball_joints(params, pose) - actuator_points(params, q)
    return _dot(ab, ab) - params.rod_lengths**2


def _dB_dpose(params, pose):
    """dB_i/d(x, y, z, theta), shape (..., 4, 3, 4)."""
    pose = np.asarray(pose, dtype=float)
    th = pose[..., 3]
    out = np.zeros(pose.shape[:-1] + (4, 3, 4))
    out[..., 0, 0] = out[..., 1, 1] = out[..., 2, 2] = 1.0
    if params.nacelle == "articulated":
        c, s = np.cos(th)[..., None], np.sin(th)[..., None]
        out[..., 0, 3] = -params.h * H4_E1 * s
        out[..., 1, 3] = params.h * H4_E1 * c
    else:
        b = params.platform_points
        c, s = np.cos(th)[..., None], np.sin(th)[..., None]
        out[..., 0, 3] = -s * b[:, 0] - c * b[:, 1]
        out[..., 1, 3] = c * b[:, 0] - s * b[:, 1]
    return out


def solve_closure(params, q, guess, tol=1e-12, max_iter=50):
    """Forward kinematics by Newton's method on the four closure equations Eq. (14),
    ``|A_i B_i|^2 = M_i^2`` with A_i fixed by ``q``, starting from ``guess`` (4,).

    Returns ``(pose, residuals, converged)``. Used to recover the chapter's second
    assembly mode from its rounded printed pose (section 3.2.2)."""
    x = np.array(guess, dtype=float)
    A = actuator_points(params, q)
    for _ in range(max_iter):
        ab = ball_joints(params, x) - A
        f = _dot(ab, ab) - params.rod_lengths**2
        J = 2.0 * np.einsum("ij,ijk->ik", ab, _dB_dpose(params, x))
        dx = np.linalg.solve(J, -f)
        x = x + dx
        if np.max(np.abs(dx)) < tol * (1.0 + np.max(np.abs(x))):
            break
    r = closure_residuals(params, x, q)
    return x, r, bool(np.max(np.abs(r)) < 1e-8 * np.max(params.rod_lengths) ** 2)


# --------------------------------------------------------------------------------------
# 2. architecture conditions, Eqs. (2)-(6), (57)
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ArchitectureConditions:
    """Values of the chapter's conditions at one pose or a batch (leading shape ``...``).

    Raw vectors (lengths as given): ``AB`` (..., 4, 3) rod vectors B_i - A_i; ``w``
    (..., 4, 3) = ``A_iB_i x u_i`` (Eq. 4); ``w12``, ``w34`` = w1 x w2, w3 x w4 (Eqs. 2-3,
    the only rotation axes of the links B1B2, B3B4); ``eq5_value`` =
    ``[(w1 x w2) x (w3 x w4)] . v`` (Eq. 5, scale-dependent).

    Scale-free measures (used for the booleans, with tolerance ``tol``):
    ``sin_w12`` = |w^1 x w^2| (w^ unit), ``sin_w34``; ``eq5_normalized`` =
    ``[(n12 x n34)] . v`` with n12, n34 the unit axes of Eqs. (2)-(3); ``eq6_sine_12`` =
    |n12 x v| and ``eq6_sine_34`` (Eq. 6: not collinear with v); ``S_C1``, ``S_C2``
    (..., 3) the unit constraint-moment directions of Eq. (51),
    ``(S_n1 x S_n2) x v / |.|`` (zero where undefined); ``sc_sine`` = (S_C1 x S_C2) . v
    (Eq. 57; it equals ``eq5_normalized / (eq6_sine_12 eq6_sine_34)``).

    Booleans: ``pair12_ok`` (w1, w2 not parallel), ``pair34_ok``, ``translation_ok_12``
    (Eq. 6, first line), ``translation_ok_34`` (Eq. 6, second line), ``rotation_ok``
    (Eq. 5 / Eq. 57), ``ok`` (all). For the rigid asymmetric design (Fig. 7) the
    meta-chain condition is ``beta = (A1B1 x A2B2) . u1 != 0`` (section 2.1.3) with
    ``u1 = u2``; it is given as ``beta`` / ``beta_normalized`` and drives ``ok``."""

    AB: np.ndarray
    w: np.ndarray
    w12: np.ndarray
    w34: np.ndarray
    eq5_value: np.ndarray
    eq5_normalized: np.ndarray
    sin_w12: np.ndarray
    sin_w34: np.ndarray
    eq6_sine_12: np.ndarray
    eq6_sine_34: np.ndarray
    S_C1: np.ndarray
    S_C2: np.ndarray
    sc_sine: np.ndarray
    pair12_ok: np.ndarray
    pair34_ok: np.ndarray
    translation_ok_12: np.ndarray
    translation_ok_34: np.ndarray
    rotation_ok: np.ndarray
    ok: np.ndarray
    beta: np.ndarray | None = None
    beta_normalized: np.ndarray | None = None
    reachable: np.ndarray | None = None


def architecture_conditions(params, pose, tol=1e-6, q=None):
    """Eqs. (2)-(6) of section 2.1.2 (and Eq. 57, which is the same condition as Eq. 5)
    at ``pose`` (4,) or (..., 4). The actuator positions come from the IK (Eq. 11, branch
    of ``params``) unless ``q`` is given; unreachable poses give NaN values and False.

    ``w_i = A_iB_i x u_i`` is the axis about which chain i's tip cannot rotate (the
    normal of the parallelogram plane); u_i = B_i1 B_i2 is the rod-pair (short side)
    direction, carried by the lateral bar (constant for the articulated nacelle).
    Identity used: ``[(a x v) x (b x v)] = ((a x b) . v) v`` for unit v, so Eq. (4)'s alpha
    is ``[(w1 x w2) x (w3 x w4)] . v`` (the chapter's intermediate line has the opposite
    sign; it does not matter for ``!= 0``), and ``S_C1 x S_C2 = 0`` (Eq. 57) iff Eq. (5)
    fails. Eq. (6) failing implies Eq. (5) failing."""
    pose = np.asarray(pose, dtype=float)
    qq = ik(params, pose) if q is None else np.asarray(q, dtype=float)
    A = actuator_points(params, qq)
    B = ball_joints(params, pose)
    AB = B - A
    u = np.einsum("...ijk,ik->...ij", end_body_rotation(params, pose), params.u)
    v = _unit(params.v)
    w = np.cross(AB, u)
    w12 = np.cross(w[..., 0, :], w[..., 1, :])
    w34 = np.cross(w[..., 2, :], w[..., 3, :])
    eq5 = _dot(np.cross(w12, w34), v)
    wh = _unit(w)
    c12 = np.cross(wh[..., 0, :], wh[..., 1, :])
    c34 = np.cross(wh[..., 2, :], wh[..., 3, :])
    s12, s34 = _norm(c12), _norm(c34)
    n12, n34 = _unit(c12), _unit(c34)
    eq5n = _dot(np.cross(n12, n34), v)
    sc1, sc2 = np.cross(n12, v), np.cross(n34, v)
    e6_12, e6_34 = _norm(sc1), _norm(sc2)
    sc1, sc2 = _unit(sc1), _unit(sc2)
    scs = _dot(np.cross(sc1, sc2), v)
    reach = np.all(np.isfinite(qq), axis=-1)
    with np.errstate(invalid="ignore"):
        p12 = (s12 > tol) & reach
        p34 = (s34 > tol) & reach
        t12 = p12 & (e6_12 > tol)
        t34 = p34 & (e6_34 > tol)
        rot = t12 & t34 & (np.abs(scs) > tol)
    beta = beta_n = None
    if params.nacelle == "rigid":
        u1 = u[..., 0, :]
        beta = _dot(np.cross(AB[..., 0, :], AB[..., 1, :]), u1)
        beta_n = _dot(np.cross(_unit(AB[..., 0, :]), _unit(AB[..., 1, :])), _unit(u1))
        with np.errstate(invalid="ignore"):
            ok = reach & (np.abs(beta_n) > tol) & np.all(np.isclose(params.u[0], params.u[1]))
    else:
        ok = rot
    return ArchitectureConditions(AB, w, w12, w34, eq5, eq5n, s12, s34, e6_12, e6_34, sc1, sc2, scs,
                                  p12, p34, t12, t34, rot, ok, beta, beta_n, reach)


def instantaneous_mobility(params, pose, spacing=1.0, rtol=1e-9, q=None):
    """Numerical oracle for Eqs. (1), (5), (6), independent of the w_i algebra: the rank
    of the velocity constraints of the explicit rod model.

    Articulated nacelle: unknowns are the twists (omega, velocity of a reference point) of
    lateral bar 1 (ref C1), lateral bar 2 (ref C2), the central bar (ref B) and the four
    actuator rates (22 unknowns). Equations: each rod k of chain i (ends
    ``B_ik = B_i + sigma_k (s/2) u^_i`` on its bar and ``A_ik = A_i + sigma_k (s/2) u^_i``
    on its carriage) keeps its length, ``r_ik . (v_Bik - qdot_i z_i) = 0`` (8); each
    revolute joint about v at C_k: equal point velocity (3) and relative rotation along v
    (2) (10). Rigid nacelle: nacelle twist + 4 rates (10 unknowns), one equation per rod
    (two for a pair, one for a P-U-S chain).

    Returns ``(free, locked, singular_values)``: ``free`` = dimension of the velocity space
    with the actuators free (4 for a sound H4: 3 translations + 1 rotation), ``locked`` =
    dimension with q fixed (0 away from singularities). One pose (4,) only."""
    pose = np.asarray(pose, dtype=float)
    qq = ik(params, pose) if q is None else np.asarray(q, dtype=float)
    A = actuator_points(params, qq)
    B = ball_joints(params, pose)
    z = params.rail_dirs
    uh = _unit(np.einsum("ijk,ik->ij", end_body_rotation(params, pose), params.u))
    v = _unit(params.v)
    rows = []
    if params.nacelle == "articulated":
        x, y, zz, th = pose
        cth, sth = np.cos(th), np.sin(th)
        Bc = np.array([x, y, zz])
        C = [Bc + params.h * np.array([-cth, -sth, 0.0]), Bc + params.h * np.array([cth, sth, 0.0])]
        n_unk = 22  # [w1 v1 | w2 v2 | wN vN | qdot(4)]
        for i in range(4):
            body = 0 if i < 2 else 1
            for sg in (-1.0, 1.0):
                bk = B[i] + sg * spacing / 2 * uh[i]
                ak = A[i] + sg * spacing / 2 * uh[i]
                r = bk - ak
                row = np.zeros(n_unk)
                # v_bk = v_ref + w x (bk - ref) ; r . (w x p) = w . (p x r)
                row[6 * body:6 * body + 3] = np.cross(bk - C[body], r)
                row[6 * body + 3:6 * body + 6] = r
                row[18 + i] = -r @ z[i]
                rows.append(row / np.linalg.norm(row))
        e1 = _unit(np.cross(v, [1.0, 0.0, 0.0]) if abs(v[0]) < 0.9 else np.cross(v, [0.0, 1.0, 0.0]))
        e2 = np.cross(v, e1)
        for body in (0, 1):
            # point C_k: bar velocity v_ref(bar) = nacelle v_B + wN x (C_k - B)
            for k in range(3):
                row = np.zeros(n_unk)
                row[6 * body + 3 + k] = 1.0
                row[15 + k] = -1.0
                ek = np.eye(3)[k]
                row[12:15] = -np.cross(C[body] - Bc, ek)  # -(wN x p).e_k = -wN.(p x e_k)
                rows.append(row)
            for e in (e1, e2):
                row = np.zeros(n_unk)
                row[6 * body:6 * body + 3] = e
                row[12:15] = -e
                rows.append(row)
    else:
        Bc = pose[:3]
        n_unk = 10
        for i in range(4):
            signs = (-1.0, 1.0) if np.linalg.norm(params.u[i]) > 0 else (0.0,)
            for sg in signs:
                bk = B[i] + sg * spacing / 2 * uh[i]
                ak = A[i] + sg * spacing / 2 * uh[i]
                r = bk - ak
                row = np.zeros(n_unk)
                row[0:3] = np.cross(bk - Bc, r)
                row[3:6] = r
                row[6 + i] = -r @ z[i]
                rows.append(row / np.linalg.norm(row))
    K = np.array(rows)
    sv = np.linalg.svd(K, compute_uv=False)
    rank = int(np.sum(sv > rtol * sv[0]))
    Kl = K[:, : n_unk - 4]
    svl = np.linalg.svd(Kl, compute_uv=False)
    rank_l = int(np.sum(svl > rtol * svl[0]))
    return n_unk - rank, (n_unk - 4) - rank_l, sv


# --------------------------------------------------------------------------------------
# 4. geometry: segment distance, parallelograms
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SegmentDistance:
    distance: np.ndarray
    s: np.ndarray  # parameter on segment 1 (p1 + s (q1 - p1))
    t: np.ndarray  # parameter on segment 2
    c1: np.ndarray  # closest point on segment 1
    c2: np.ndarray  # closest point on segment 2


def segment_distance(p1, q1, p2, q2):
    """Minimum distance between segments [p1, q1] and [p2, q2] (broadcast over leading
    axes), closed form (Ericson, Real-Time Collision Detection, sec. 5.1.9): minimise
    |p1 + s d1 - p2 - t d2| over the unit square by the unconstrained stationary point,
    clamping s, recomputing t, clamping t and recomputing s. Handles parallel segments
    (denominator a e - b^2 ~ 0: take s = 0, then the clamp steps give an exact minimiser)
    and degenerate (point) segments."""
    p1, q1, p2, q2 = (np.asarray(a, dtype=float) for a in (p1, q1, p2, q2))
    p1, q1, p2, q2 = np.broadcast_arrays(p1, q1, p2, q2)
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f = _dot(d1, d1), _dot(d2, d2), _dot(d2, r)
    c, b = _dot(d1, r), _dot(d1, d2)
    scale2 = np.maximum(np.maximum(a, e), _dot(r, r))
    pa = a <= 1e-24 * scale2  # segment 1 is a point
    pe = e <= 1e-24 * scale2  # segment 2 is a point
    a_s = np.where(pa, 1.0, a)
    e_s = np.where(pe, 1.0, e)
    denom = a * e - b * b
    par = denom <= 1e-12 * a_s * e_s
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(par, 0.0, np.clip((b * f - c * e) / np.where(par, 1.0, denom), 0.0, 1.0))
        t = (b * s + f) / e_s
        s = np.where(t < 0.0, np.clip(-c / a_s, 0.0, 1.0), np.where(t > 1.0, np.clip((b - c) / a_s, 0.0, 1.0), s))
        t = np.clip(t, 0.0, 1.0)
        # degenerate cases
        s = np.where(pe & ~pa, np.clip(-c / a_s, 0.0, 1.0), s)
        t = np.where(pe, 0.0, t)
        t = np.where(pa & ~pe, np.clip(f / e_s, 0.0, 1.0), t)
        s = np.where(pa, 0.0, s)
    c1 = p1 + s[..., None] * d1
    c2 = p2 + t[..., None] * d2
    return SegmentDistance(_norm(c1 - c2), s, t, c1, c2)


def point_segment_distance(x, p, q):
    """Distance from point x to segment [p, q] (projection clamped to [0, 1])."""
    x, p, q = (np.asarray(a, dtype=float) for a in (x, p, q))
    d = q - p
    dd = _dot(d, d)
    t = np.clip(_dot(x - p, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    return _norm(x - p - t[..., None] * d)


def segment_parallelogram_hits(p, q, o, e1, e2, eps=1e-12):
    """Does segment [p, q] cross the parallelogram ``o + a e1 + b e2``, a, b in [0, 1]?
    Solves ``o + a e1 + b e2 = p + t (q - p)`` (3 x 3 linear system, Cramer's rule);
    a hit needs a, b, t in [0, 1]. Coplanar or degenerate cases (|det| tiny) count as no
    hit (the segment-distance checks cover them). Returns ``(hit, a, b, t)``."""
    p, q, o, e1, e2 = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (p, q, o, e1, e2)))
    dq = p - q  # columns [e1, e2, p - q] . [a, b, t] = p - o
    rhs = p - o
    det = _dot(e1, np.cross(e2, dq))
    scale = _norm(e1) * _norm(e2) * _norm(dq)
    good = np.abs(det) > eps * np.where(scale > 0, scale, 1.0)
    ds = np.where(good, det, 1.0)
    a = _dot(rhs, np.cross(e2, dq)) / ds
    b = _dot(e1, np.cross(rhs, dq)) / ds
    t = _dot(e1, np.cross(e2, rhs)) / ds
    hit = good & (a >= 0) & (a <= 1) & (b >= 0) & (b <= 1) & (t >= 0) & (t <= 1)
    return hit, a, b, t


def point_parallelogram_distance(x, o, e1, e2):
    """Distance from x to the filled parallelogram ``o + a e1 + b e2`` (a, b in [0, 1])."""
    x, o, e1, e2 = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, o, e1, e2)))
    g11, g12, g22 = _dot(e1, e1), _dot(e1, e2), _dot(e2, e2)
    r = x - o
    r1, r2 = _dot(r, e1), _dot(r, e2)
    det = g11 * g22 - g12 * g12
    ok = det > 1e-24 * np.maximum(g11 * g22, 1e-300)
    ds = np.where(ok, det, 1.0)
    a = (g22 * r1 - g12 * r2) / ds
    b = (g11 * r2 - g12 * r1) / ds
    inside = ok & (a >= 0) & (a <= 1) & (b >= 0) & (b <= 1)
    perp = _norm(r - a[..., None] * e1 - b[..., None] * e2)
    edges = [(o, o + e1), (o, o + e2), (o + e1, o + e1 + e2), (o + e2, o + e1 + e2)]
    dedge = np.min(np.stack([point_segment_distance(x, s0, s1) for s0, s1 in edges]), axis=0)
    return np.where(inside, np.minimum(perp, dedge), dedge)


def parallelogram_edges(o, e1, e2):
    """The four edges of parallelogram (o, e1, e2) as (p, q) pairs."""
    return [(o, o + e1), (o + e2, o + e1 + e2), (o, o + e2), (o + e1, o + e1 + e2)]


def parallelogram_distance(o1, e1, f1, o2, e2, f2):
    """Distance between two filled parallelograms (convex planar sets): 0 when they cross
    (an edge of one pierces the other), else the minimum over the 16 edge-edge distances
    and the 8 vertex-face distances. Returns ``(distance, crossing)``."""
    E1 = parallelogram_edges(o1, e1, f1)
    E2 = parallelogram_edges(o2, e2, f2)
    cross = np.zeros(np.broadcast_shapes(np.shape(o1)[:-1], np.shape(o2)[:-1]), dtype=bool)
    for p, q in E1:
        cross = cross | segment_parallelogram_hits(p, q, o2, e2, f2)[0]
    for p, q in E2:
        cross = cross | segment_parallelogram_hits(p, q, o1, e1, f1)[0]
    ds = [segment_distance(p, q, pp, qq).distance for (p, q) in E1 for (pp, qq) in E2]
    vs1 = [o1, o1 + e1, o1 + f1, o1 + e1 + f1]
    vs2 = [o2, o2 + e2, o2 + f2, o2 + e2 + f2]
    ds += [point_parallelogram_distance(x, o2, e2, f2) for x in vs1]
    ds += [point_parallelogram_distance(x, o1, e1, f1) for x in vs2]
    dmin = np.min(np.stack(np.broadcast_arrays(*ds)), axis=0)
    return np.where(cross, 0.0, dmin), cross


# --------------------------------------------------------------------------------------
# 4. physical limits
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class H4Limits:
    """Physical limits (section 5: "mechanical limits on passive joints, interference
    links and limitations due to the actuators"). The chapter gives no dimensions; the
    defaults below are parakin's assumptions for the chapter preset (documented in
    docs/derivations/h4_architecture.md):

    * stroke ``q_min``/``q_max`` per rail: [-40, 40] (the Eq. 33 pose needs
      q = -7.5 .. 15.8);
    * ball-joint cone half-angle ``cone_max`` = 40 deg, measured at both rod ends from
      the mount normals ``normal_A`` (carriage) and ``normal_B`` (nacelle end, in the frame
      of the end body); None = the home rod direction (A->B at A, B->A at B), i.e. the
      sockets are centred at the home pose;
    * parallelogram: rod-pair spacing ``pair_spacing`` (centre-line distance of the two
      rods of one chain, along u_i) = 6 = h = d, rod diameter ``rod_diameter`` = 1;
    * nacelle bars (lateral bars B1B2, B3B4, central bar) of diameter 2; the central bar
      sits ``central_bar_offset`` = -2 along v from the ball-joint plane (below it: the rods
      all rise from their ball joints, so it clears them; 0 = the flat model, where the
      central bar sweeps under the inner ball joints once |theta| exceeds ~50 deg);
      rails (with carriages) of diameter 3.
    Interference is tested on the rod / bar / rail centre lines (capsules)."""

    q_min: np.ndarray = field(default_factory=lambda: np.full(4, -40.0))
    q_max: np.ndarray = field(default_factory=lambda: np.full(4, 40.0))
    cone_max: float = np.radians(40.0)
    normal_A: np.ndarray | None = None
    normal_B: np.ndarray | None = None
    pair_spacing: np.ndarray = field(default_factory=lambda: np.full(4, 6.0))
    rod_diameter: float = 1.0
    nacelle_diameter: float = 2.0
    rail_diameter: float = 3.0
    central_bar_offset: float = -2.0
    check_stroke: bool = True
    check_cone: bool = True
    check_rod_rod: bool = True
    check_parallelograms: bool = True
    check_rod_rail: bool = True
    check_rod_nacelle: bool = True
    check_nacelle_self: bool = True

    def __post_init__(self):
        for k in ("q_min", "q_max", "pair_spacing"):
            object.__setattr__(self, k, np.broadcast_to(np.asarray(getattr(self, k), dtype=float), (4,)).copy())


def default_limits(**kw):
    return H4Limits(**kw)


def rod_segments(params, pose, spacing, q=None):
    """Rod centre lines, shape (..., 4, 2, 2, 3): [chain, rod k, (A end, B end), xyz].
    Rod k of chain i runs from ``A_i + sigma_k (s_i/2) u^_i`` to ``B_i + sigma_k (s_i/2) u^_i``
    (sigma = -1, +1; u^_i = u_i/|u_i| rotated with the end body), so the pair forms the
    parallelogram A_i1 B_i1 B_i2 A_i2 with ``A_i1B_i1 = A_i2B_i2 = A_iB_i`` (section 2.1.2).
    A chain with u_i = 0 has one rod (both entries coincide)."""
    pose = np.asarray(pose, dtype=float)
    qq = ik(params, pose) if q is None else np.asarray(q, dtype=float)
    A = actuator_points(params, qq)
    B = ball_joints(params, pose)
    uh = _unit(np.einsum("...ijk,ik->...ij", end_body_rotation(params, pose), params.u))
    off = np.stack([-0.5 * spacing[:, None] * uh, 0.5 * spacing[:, None] * uh], axis=-2)  # (...,4,2,3)
    a_end = A[..., :, None, :] + off
    b_end = B[..., :, None, :] + off
    return np.stack([a_end, b_end], axis=-2)


def nacelle_segments(params, pose, central_bar_offset=0.0):
    """Nacelle bars as segments, list of ``(name, p, q, chains_on_own_side)``.
    Articulated nacelle: lateral bar 1 = B1B2, lateral bar 2 = B3B4 (at the ball-joint
    height z, Eq. 12), and the two halves of the central bar, B->C1 (side of chains 1-2)
    and B->C2 (side of chains 3-4), shifted by ``central_bar_offset`` along v. A rod is
    tested only against the bars of the other side (its own side carries its ball joints
    and revolute). Rigid nacelle: none (single body)."""
    pose = np.asarray(pose, dtype=float)
    if params.nacelle != "articulated":
        return []
    B = ball_joints(params, pose)
    th = pose[..., 3]
    off = params.h * np.stack([np.cos(th), np.sin(th), np.zeros_like(th)], axis=-1)
    Bc = pose[..., :3] + central_bar_offset * _unit(params.v)
    return [
        ("lateral_bar_1", B[..., 0, :], B[..., 1, :], (0, 1)),
        ("lateral_bar_2", B[..., 2, :], B[..., 3, :], (2, 3)),
        ("central_half_1", Bc, Bc - off, (0, 1)),
        ("central_half_2", Bc, Bc + off, (2, 3)),
    ]


@dataclass(frozen=True)
class LimitsCheck:
    """Per-limit margins (>= 0 means respected) and booleans, leading shape ``...``.

    ``q`` (..., 4); ``reachable`` IK real for all chains; ``stroke_margin`` (..., 4) =
    min(q - q_min, q_max - q); ``cone_A``/``cone_B`` (..., 4) ball-joint angles (rad) at
    the carriage / nacelle end, ``cone_margin`` (..., 4) = cone_max - max(cone_A, cone_B);
    ``rod_rod_min`` (...,) smallest centre-line distance between rods of different chains
    and ``rod_rod_pair`` (..., 2) the chains (1-based) achieving it, ``rod_rod_margin`` =
    rod_rod_min - rod_diameter; ``parallelogram_min`` (...,) smallest distance between the
    filled parallelograms of different chains (0 when they cross), ``parallelogram_pair``,
    ``parallelogram_crossing`` (..., 4, 4) which pairs cross; ``rod_rail_min`` (rods vs the
    rails of the other chains), margin = min - (rod + rail)/2; ``rod_nacelle_min`` (rods vs
    the other side's nacelle bars), margin = min - (rod + nacelle)/2; ``nacelle_self_min``
    (lateral bar 1 vs lateral bar 2), margin = min - nacelle_diameter; ``*_ok`` booleans;
    ``ok`` = reachable and every enabled check. Disabled checks report +inf margins."""

    q: np.ndarray
    reachable: np.ndarray
    stroke_margin: np.ndarray
    stroke_ok: np.ndarray
    cone_A: np.ndarray
    cone_B: np.ndarray
    cone_margin: np.ndarray
    cone_ok: np.ndarray
    rod_rod_min: np.ndarray
    rod_rod_pair: np.ndarray
    rod_rod_margin: np.ndarray
    rod_rod_ok: np.ndarray
    parallelogram_min: np.ndarray
    parallelogram_pair: np.ndarray
    parallelogram_crossing: np.ndarray
    parallelogram_ok: np.ndarray
    rod_rail_min: np.ndarray
    rod_rail_margin: np.ndarray
    rod_rail_ok: np.ndarray
    rod_nacelle_min: np.ndarray
    rod_nacelle_margin: np.ndarray
    rod_nacelle_ok: np.ndarray
    nacelle_self_min: np.ndarray
    nacelle_self_margin: np.ndarray
    nacelle_self_ok: np.ndarray
    ok: np.ndarray

    def failed(self):
        """Names of the checks that fail (single pose)."""
        names = ["reachable", "stroke_ok", "cone_ok", "rod_rod_ok", "parallelogram_ok", "rod_rail_ok",
                 "rod_nacelle_ok", "nacelle_self_ok"]
        return [n for n in names if not np.all(getattr(self, n))]


def _mount_normals(params, limits):
    home = params.home_pose
    qh = ik(params, home)
    ab = ball_joints(params, home) - actuator_points(params, qh)
    nA = _unit(ab) if limits.normal_A is None else _unit(np.asarray(limits.normal_A, float))
    nB = _unit(-ab) if limits.normal_B is None else _unit(np.asarray(limits.normal_B, float))
    if limits.normal_B is None and params.nacelle == "rigid":
        # express the home normal in the nacelle frame
        nB = np.einsum("jk,ij->ik", rot_z(home[3]), nB)
    return nA, nB


def check_limits(params, limits, pose, q=None):
    """Physical limits at ``pose`` (4,) or (..., 4); see :class:`LimitsCheck`.

    Interference model (section 5, "interference links"): rods are the centre lines of
    :func:`rod_segments`; two rods of different chains interfere when their distance is
    below ``rod_diameter``; two parallelograms interfere when they cross (a rod or short
    side of one passes through the other, independent of diameters); rods vs rails of
    other chains and vs the other side's nacelle bars use the half-diameter sums; the two
    lateral bars of the flat nacelle model must stay ``nacelle_diameter`` apart.
    ``q`` may be given (e.g. a forward-kinematics assembly mode) instead of the IK."""
    pose = np.asarray(pose, dtype=float)
    qq = ik(params, pose) if q is None else np.asarray(q, dtype=float)
    lead = pose.shape[:-1]
    reach = np.all(np.isfinite(qq), axis=-1)
    inf = np.full(lead, np.inf)
    ones = np.ones(lead, dtype=bool)

    # stroke
    sm = np.minimum(qq - limits.q_min, limits.q_max - qq)
    stroke_ok = np.all(sm >= 0, axis=-1) if limits.check_stroke else ones
    if not limits.check_stroke:
        sm = np.full(lead + (4,), np.inf)

    # cone angles
    A = actuator_points(params, qq)
    B = ball_joints(params, pose)
    rhat = _unit(B - A)
    nA, nB = _mount_normals(params, limits)
    nBw = np.einsum("...ijk,ik->...ij", end_body_rotation(params, pose), nB)
    with np.errstate(invalid="ignore"):
        cA = np.arccos(np.clip(_dot(rhat, nA), -1.0, 1.0))
        cB = np.arccos(np.clip(_dot(-rhat, nBw), -1.0, 1.0))
        cm = limits.cone_max - np.maximum(cA, cB)
        cone_ok = np.all(cm >= 0, axis=-1) if limits.check_cone else ones
    if not limits.check_cone:
        cm = np.full(lead + (4,), np.inf)

    rods = rod_segments(params, pose, limits.pair_spacing, q=qq)  # (...,4,2,2,3)
    pairs = list(itertools.combinations(range(4), 2))

    # rod-rod
    if limits.check_rod_rod:
        dmins = []
        for i, j in pairs:
            d = segment_distance(rods[..., i, :, None, 0, :], rods[..., i, :, None, 1, :],
                                 rods[..., j, None, :, 0, :], rods[..., j, None, :, 1, :]).distance
            dmins.append(np.min(d.reshape(lead + (4,)), axis=-1))
        dm = np.stack(dmins, axis=-1)
        k = np.argmin(np.where(np.isnan(dm), np.inf, dm), axis=-1)
        rr_min = np.take_along_axis(dm, k[..., None], -1)[..., 0]
        rr_pair = np.array(pairs)[k] + 1
        rr_margin = rr_min - limits.rod_diameter
        with np.errstate(invalid="ignore"):
            rr_ok = rr_margin >= 0
    else:
        rr_min, rr_margin, rr_ok = inf, inf, ones
        rr_pair = np.zeros(lead + (2,), dtype=int)

    # parallelograms (filled quads A_i1 B_i1 B_i2 A_i2)
    cross = np.zeros(lead + (4, 4), dtype=bool)
    if limits.check_parallelograms:
        o = rods[..., 0, 0, :]  # A_i1 (...,4,3)
        e1 = rods[..., 0, 1, :] - rods[..., 0, 0, :]  # rod vector
        e2 = rods[..., 1, 0, :] - rods[..., 0, 0, :]  # s u^
        pdm = []
        for i, j in pairs:
            dist, cr = parallelogram_distance(o[..., i, :], e1[..., i, :], e2[..., i, :],
                                              o[..., j, :], e1[..., j, :], e2[..., j, :])
            pdm.append(dist)
            cross[..., i, j] = cross[..., j, i] = cr
        pdm = np.stack(pdm, axis=-1)
        k = np.argmin(np.where(np.isnan(pdm), np.inf, pdm), axis=-1)
        pg_min = np.take_along_axis(pdm, k[..., None], -1)[..., 0]
        pg_pair = np.array(pairs)[k] + 1
        pg_ok = ~np.any(cross, axis=(-1, -2))
    else:
        pg_min, pg_ok = inf, ones
        pg_pair = np.zeros(lead + (2,), dtype=int)

    # rod-rail (rails of the other chains)
    if limits.check_rod_rail:
        r0 = params.rail_origins + limits.q_min[:, None] * params.rail_dirs
        r1 = params.rail_origins + limits.q_max[:, None] * params.rail_dirs
        ds = []
        for i in range(4):
            for j in range(4):
                if i != j:
                    ds.append(segment_distance(rods[..., i, :, 0, :], rods[..., i, :, 1, :], r0[j], r1[j]).distance)
        rl_min = np.min(np.concatenate(ds, axis=-1), axis=-1)
        rl_margin = rl_min - 0.5 * (limits.rod_diameter + limits.rail_diameter)
        with np.errstate(invalid="ignore"):
            rl_ok = rl_margin >= 0
    else:
        rl_min, rl_margin, rl_ok = inf, inf, ones

    # rod-nacelle (bars of the other side)
    segs = nacelle_segments(params, pose, limits.central_bar_offset)
    if limits.check_rod_nacelle and segs:
        ds = []
        for _, p, qq_, own in segs:
            for i in range(4):
                if i not in own:
                    ds.append(segment_distance(rods[..., i, :, 0, :], rods[..., i, :, 1, :],
                                               p[..., None, :], qq_[..., None, :]).distance)
        rn_min = np.min(np.concatenate(ds, axis=-1), axis=-1)
        rn_margin = rn_min - 0.5 * (limits.rod_diameter + limits.nacelle_diameter)
        with np.errstate(invalid="ignore"):
            rn_ok = rn_margin >= 0
    else:
        rn_min, rn_margin, rn_ok = inf, inf, ones

    # nacelle self-interference (flat model): lateral bar 1 vs lateral bar 2
    if limits.check_nacelle_self and segs:
        ns_min = segment_distance(segs[0][1], segs[0][2], segs[1][1], segs[1][2]).distance
        ns_margin = ns_min - limits.nacelle_diameter
        ns_ok = ns_margin >= 0
    else:
        ns_min, ns_margin, ns_ok = inf, inf, ones

    ok = reach & stroke_ok & cone_ok & rr_ok & pg_ok & rl_ok & rn_ok & ns_ok
    return LimitsCheck(qq, reach, sm, stroke_ok & reach, cA, cB, cm, cone_ok & reach, rr_min, rr_pair, rr_margin,
                       rr_ok & reach, pg_min, pg_pair, cross, pg_ok & reach, rl_min, rl_margin, rl_ok & reach,
                       rn_min, rn_margin, rn_ok & reach, ns_min, ns_margin, ns_ok, ok)


# --------------------------------------------------------------------------------------
# 5. the chapter's second forward-kinematics solution (section 3.2.2, Fig. 11)
# --------------------------------------------------------------------------------------

#: Eq. (33) input pose and the printed second assembly mode (rounded).
CHAPTER_POSE_33 = np.array([5.0, -5.0, -30.0, np.pi / 6])
CHAPTER_Q_33 = np.array([13.021, -7.488, 9.679, 15.770])
CHAPTER_SECOND_POSE_PRINTED = np.array([3.0, -7.95, -14.58, -2.47])


def second_solution(params=None):
    """The chapter's second real assembly mode for q = IK(5, -5, -30, pi/6), recovered by
    Newton on Eq. (14) from the printed rounded pose (3, -7.95, -14.58, -2.47).
    Returns ``(pose, q)``."""
    params = chapter_params() if params is None else params
    q = ik(params, CHAPTER_POSE_33)
    pose, _, conv = solve_closure(params, q, CHAPTER_SECOND_POSE_PRINTED)
    if not conv:
        raise RuntimeError("closure did not converge")
    return pose, q


def second_solution_interference(limits=None, spacings=(0.0, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0)):
    """Interference check of the chapter's second assembly mode (section 3.2.2: "cannot
    be realized in practice because of the mutual interference of the parallelograms",
    Fig. 11) against the first (the expected pose of Eq. 33), with the same q.

    Returns a dict: the two poses, the :class:`LimitsCheck` of each under ``limits``
    (default :class:`H4Limits`), and a sweep over the rod-pair spacing s of the smallest
    rod-rod centre-line distance and the crossing parallelogram pairs (independent of the
    rod diameter), so that the finding does not rest on one assumed dimension."""
    params = chapter_params()
    limits = H4Limits() if limits is None else limits
    pose2, q = second_solution(params)
    pose1 = CHAPTER_POSE_33
    out = {"pose1": pose1, "pose2": pose2, "q": q,
           "check1": check_limits(params, limits, pose1, q=q), "check2": check_limits(params, limits, pose2, q=q),
           "sweep": []}
    for s in spacings:
        lim = replace(limits, pair_spacing=np.full(4, float(s)))
        rows = {}
        for name, p in (("pose1", pose1), ("pose2", pose2)):
            c = check_limits(params, lim, p, q=q)
            crossing = [(i + 1, j + 1) for i, j in itertools.combinations(range(4), 2) if c.parallelogram_crossing[i, j]]
            rows[name] = {"rod_rod_min": float(c.rod_rod_min), "rod_rod_pair": tuple(int(v) for v in c.rod_rod_pair),
                          "crossing": crossing}
        out["sweep"].append({"spacing": float(s), **rows})
    return out


# --------------------------------------------------------------------------------------
# 6. workspace by discretisation (section 5)
# --------------------------------------------------------------------------------------


def pose_grid(xs, ys, zs, thetas):
    """All poses of the grid, shape (n_theta, nx, ny, nz, 4) (theta slowest)."""
    T, X, Y, Z = np.meshgrid(np.asarray(thetas, float), np.asarray(xs, float), np.asarray(ys, float),
                             np.asarray(zs, float), indexing="ij")
    return np.stack([X, Y, Z, T], axis=-1)


@dataclass(frozen=True)
class WorkspaceResult:
    """``reachable`` (n_theta, nx, ny, nz) bool: IK real, branch respected and all enabled
    limits respected (and Eq. 5 when ``require_conditions``). ``volume`` (n_theta,) =
    voxel count x voxel volume (constant-orientation workspaces); ``volume_any`` the
    union over theta (maximal workspace on the grid), ``volume_all`` the intersection
    (total-orientation workspace on the grid); ``failures`` dict check -> count of grid
    poses failing it (a pose can fail several)."""

    xs: np.ndarray
    ys: np.ndarray
    zs: np.ndarray
    thetas: np.ndarray
    reachable: np.ndarray
    voxel_volume: float
    volume: np.ndarray
    volume_any: float
    volume_all: float
    failures: dict


def _spacing(a):
    a = np.asarray(a, dtype=float)
    if a.size < 2:
        return 1.0
    dd = np.diff(a)
    if not np.allclose(dd, dd[0]):
        raise ValueError("grid axes must be uniform")
    return float(abs(dd[0]))


def workspace_grid(params, limits, xs, ys, zs, thetas, require_conditions=False, condition_tol=1e-6, chunk=20000):
    """Workspace by discretisation (section 5): evaluate :func:`check_limits` (and, with
    ``require_conditions``, Eq. 5 via :func:`architecture_conditions` with tolerance
    ``condition_tol`` on ``|sc_sine|``) on the grid ``xs x ys x zs`` for each theta in
    ``thetas`` and count voxels. Uniform axes; each grid point stands for one voxel
    ``dx dy dz``. ``failures`` counts, among the IK-reachable grid poses, those failing each
    check (``"reachable"`` counts the unreachable ones). Evaluated in chunks of ``chunk``."""
    poses = pose_grid(xs, ys, zs, thetas)
    shape = poses.shape[:-1]
    flat = poses.reshape(-1, 4)
    ok = np.zeros(flat.shape[0], dtype=bool)
    checks = ["stroke_ok", "cone_ok", "rod_rod_ok", "parallelogram_ok", "rod_rail_ok", "rod_nacelle_ok",
              "nacelle_self_ok"]
    fails = {n: 0 for n in ["reachable"] + checks + (["conditions_ok"] if require_conditions else [])}
    for s in range(0, flat.shape[0], chunk):
        p = flat[s:s + chunk]
        c = check_limits(params, limits, p)
        good = c.ok
        fails["reachable"] += int(np.sum(~c.reachable))
        for n in checks:
            fails[n] += int(np.sum(c.reachable & ~getattr(c, n)))
        if require_conditions:
            ac = architecture_conditions(params, p, tol=condition_tol, q=c.q).ok
            fails["conditions_ok"] += int(np.sum(c.reachable & ~ac))
            good = good & ac
        ok[s:s + chunk] = good
    reach = ok.reshape(shape)
    vox = _spacing(xs) * _spacing(ys) * _spacing(zs)
    vol = reach.reshape(len(np.atleast_1d(thetas)), -1).sum(axis=1) * vox
    return WorkspaceResult(np.asarray(xs, float), np.asarray(ys, float), np.asarray(zs, float),
                           np.atleast_1d(np.asarray(thetas, float)), reach, vox, vol,
                           float(np.any(reach, axis=0).sum() * vox), float(np.all(reach, axis=0).sum() * vox), fails)


# --------------------------------------------------------------------------------------
# reproduction list
# --------------------------------------------------------------------------------------

#: Constraint-singular pose of section 4.4, Eq. (63) (z free: "z is independent").
CHAPTER_POSE_63 = np.array([-3.6683, 3.3709, -42.0, -2.3905])


def _repro_mobility():
    r = h4_mobility(("P-U-U",) * 4, "articulated")
    return {"mobility": r.mobility, "dof_sum": r.dof_sum, "loops": r.loops}


def _repro_u():
    p = chapter_params()
    return default_u(p.rail_origins, ball_joints(p, p.home_pose))


def _repro_second_pose():
    return second_solution()[0]


def _repro_63():
    c = architecture_conditions(chapter_params(), CHAPTER_POSE_63)
    return {"S_C1": c.S_C1, "S_C2": c.S_C2, "sc_sine": float(c.sc_sine), "eq5_normalized": float(c.eq5_normalized)}


def _repro_symmetric():
    c = architecture_conditions(symmetric_params(), symmetric_params().home_pose)
    return {"eq5_normalized": float(c.eq5_normalized), "rotation_ok": bool(c.rotation_ok),
            "instantaneous_mobility_free": instantaneous_mobility(symmetric_params(), symmetric_params().home_pose)[0]}


def _repro_interference():
    r = second_solution_interference(spacings=())
    c1, c2 = r["check1"], r["check2"]
    return {"pose2": r["pose2"], "pose1_ok": bool(c1.parallelogram_ok and c1.rod_rod_ok),
            "pose2_crossing": [(i + 1, j + 1) for i, j in itertools.combinations(range(4), 2)
                               if c2.parallelogram_crossing[i, j]],
            "pose2_rod_rod_min": float(c2.rod_rod_min), "pose1_rod_rod_min": float(c1.rod_rod_min)}


def _repro_beta():
    # rigid asymmetric design, u1 = u2 = v: rods with parallel plan views but different
    # vectors (A1B1 != A2B2) still give beta = (A1B1 x A2B2) . u1 = 0
    a1b1 = np.array([42.0, 42.0, -42.0])
    a2b2 = np.array([21.0, 21.0, -50.0])
    return float(np.cross(a1b1, a2b2) @ np.array([0.0, 0.0, 1.0]))


VALUES = {
    "Eq. (1): mobility of 4 P-U-U chains + 2 R joints (section 2.1.2)": _repro_mobility,
    "section 3.2.2: rod-pair vectors u_i = B_i1 B_i2": _repro_u,
    "section 3.2.2: second real FK solution (T = -2.882)": _repro_second_pose,
    "Eq. (63)/(57): constraint singularity at x=-3.6683, y=3.3709, theta=-2.3905, "
                                    "S_C1 = -S_C2 = (0.3599, -0.9330, 0)": _repro_63,
    "section 2.2: symmetric (90 deg) actuator arrangement has internal singularities": _repro_symmetric,
    "section 3.2.2 / Fig. 11: second solution not realizable (parallelograms interfere)": _repro_interference,
    "section 2.1.3: beta != 0 'as long as A1B1 != A2B2' (asymmetric design)": _repro_beta,
}
