"""H4 architecture checks and the physical workspace (chapter §2, §3.2.2, §5).

* :func:`mobility` — Grübler–Kutzbach count, Eq. (1), with its terms (4 for the chapter's
  design: four P-U-U chains + the nacelle's two R joints, Σ = 22, L = 3).
* :func:`architecture_conditions` — Eq. (5) (rotation existence,
  ``[(w1×w2)×(w3×w4)]·v ≠ 0`` with ``w_i = A_iB_i × u_i``), Eq. (6) (translation:
  ``w1×w2`` and ``w3×w4`` not collinear with v) and Eq. (57) (``S_C1 × S_C2 ≠ 0``, the
  same condition as Eq. 5), batched in Rust.
* :class:`H4Limits` and :func:`check_limits` — actuator stroke, ball-joint cone angles,
  rod–rod / parallelogram / rod–rail / rod–nacelle / nacelle-self interference (closed-form
  segment distances in Rust), nacelle rotation range.
* :func:`workspace` — workspace by discretisation (§5), volume per θ.
* :func:`second_solution_check` — the chapter's second FK assembly mode (§3.2.2, Fig. 11)
  checked for interference.

Conventions: ``CONVENTIONS.md`` (pose ``[x, y, z, θ]``, θ counter-clockwise about v = +z,
ball joints of Eq. 12, ``A_i = P_i + q_i z_i``, branch +1 = actuator above its ball joint).
Lengths are in the robot's unit (the chapter preset: the chapter's mm as printed), angles
in rad. Derivations, assumed dimensions and findings: ``docs/derivations/h4_architecture.md``;
the pure-numpy oracle is ``tests/reference/h4_architecture.py``.
"""

from __future__ import annotations

import math
import re
from dataclasses import asdict, dataclass, field, fields

import numpy as np

import parakin._core as _core
import parakin._validate as V
from .._display import result_display
from .._results import build
from ..errors import InputError, ModelError
from ..status import Status
from .fk_chapter import CHAPTER_POSE_33, chapter_second_solution
from .kinematics import branch_signs as _branch

#: Failure bits of ``_core.h4_workspace_flags`` by check name (defined in Rust).
FAIL_BITS = dict(_core.h4_fail_bits())


# --------------------------------------------------------------------------------------
# Eq. (1): mobility
# --------------------------------------------------------------------------------------

#: Degrees of freedom of the lower pairs.
JOINT_DOF = {"P": 1, "R": 1, "H": 1, "C": 2, "U": 2, "S": 3}


@result_display
@dataclass(frozen=True)
class Mobility:
    """Terms of Eq. (1): ``mobility = dof_sum − 6·loops − idle`` with
    ``loops = n_joints − (n_bodies − 1)`` (bodies include the ground); ``idle`` = spins of
    rods between two spherical joints; ``terms`` = per-chain and nacelle contributions."""

    mobility: int
    dof_sum: int
    loops: int
    n_bodies: int
    n_joints: int
    idle: int
    chains: tuple
    terms: dict = field(default_factory=dict)


def _parse_chain(text: str):
    """``"P-U-U"`` → (joints, moving bodies inside the limb, idle DOFs); a trailing group
    ``(J-..-J)n`` is n sub-chains in parallel (``"P-(S-S)2"`` = a parallelogram)."""
    if not isinstance(text, str):
        raise InputError(f"chains: a chain is a string such as 'P-U-U', got {text!r}", name="chains")
    t = text.replace(" ", "").upper()
    m = re.fullmatch(r"((?:[A-Z]-)*)\(([A-Z](?:-[A-Z])*)\)(\d+)", t)
    if m:
        prefix = [j for j in m.group(1).split("-") if j]
        sub = m.group(2).split("-")
        n = int(m.group(3))
        if not 1 <= n <= 100:
            raise InputError(f"chain {text!r}: {n} parallel sub-chains (expected 1..100)", name="chains")
        joints = prefix + sub * n
        bodies = len(prefix) + n * (len(sub) - 1)
        idle = n * sum(a == b == "S" for a, b in zip(sub, sub[1:]))
    elif re.fullmatch(r"[A-Z](?:-[A-Z])*", t):
        joints = t.split("-")
        bodies = len(joints) - 1
        idle = sum(a == b == "S" for a, b in zip(joints, joints[1:]))
    else:
        raise InputError(f"cannot parse chain {text!r} (e.g. 'P-U-U', 'P-(S-S)2')")
    bad = [j for j in joints if j not in JOINT_DOF]
    if bad:
        raise InputError(f"unknown joint {bad[0]!r} in chain {text!r} (known: {sorted(JOINT_DOF)})")
    return joints, bodies, idle


def mobility(chains=("P-U-U",) * 4, nacelle="articulated") -> Mobility:
    """Mobility of an H4-type mechanism by Eq. (1) (Grübler–Kutzbach, spatial).

    ``chains``: limb strings (chapter notation, §2.1.2): ``"P-U-U"`` (the chapter's count),
    ``"P-(S-S)2"`` (the realised parallelogram, 8 idle rod spins), ``"P-(U-S)2"``,
    ``"R-U-U"`` (rotary actuators), ``"P-U-S"``. ``nacelle``: ``"articulated"`` = two
    lateral bars and the central bar joined by two R joints about v (3 bodies, 2 joints);
    ``"rigid"`` = one platform body (Fig. 7). The count is generic: it cannot see that
    parallel rods stay parallel (that is Eq. 6's job)."""
    if nacelle == "articulated":
        nb, pj = 3, ("R", "R")
    elif nacelle == "rigid":
        nb, pj = 1, ()
    else:
        raise InputError(f"nacelle must be 'articulated' or 'rigid', got {nacelle!r}")
    if isinstance(chains, str) or not isinstance(chains, (list, tuple)) or not chains:
        raise InputError(f"chains must be a non-empty list of limb strings such as ('P-U-U',) * 4, got {chains!r}",
                         name="chains")
    parsed = [_parse_chain(c) for c in chains]
    n_bodies = 1 + nb + sum(p[1] for p in parsed)
    dofs = [JOINT_DOF[j] for p in parsed for j in p[0]] + [JOINT_DOF[j] for j in pj]
    idle = sum(p[2] for p in parsed)
    loops = len(dofs) - (n_bodies - 1)
    m = sum(dofs) - 6 * loops - idle
    terms = {f"chain{i + 1} {c}": sum(JOINT_DOF[j] for j in p[0]) for i, (c, p) in enumerate(zip(chains, parsed))}
    terms["nacelle joints " + ("-".join(pj) or "none")] = sum(JOINT_DOF[j] for j in pj)
    terms["idle DOFs"] = -idle
    terms["-6 L"] = -6 * loops
    return Mobility(int(m), int(sum(dofs)), int(loops), int(n_bodies), len(dofs), int(idle), tuple(chains), terms)


# --------------------------------------------------------------------------------------
# Eqs. (2)-(6), (57): architecture conditions
# --------------------------------------------------------------------------------------

_COND_BOOLS = ("pair12_ok", "pair34_ok", "translation_ok_12", "translation_ok_34", "rotation_ok")


@result_display
@dataclass(frozen=True)
class H4Conditions:
    """The chapter's architecture conditions at one pose (scalars) or N poses (leading N).

    Raw vectors (u_i of unit length): ``AB`` (4, 3) rod vectors B_i − A_i; ``w`` (4, 3)
    ``w_i = A_iB_i × u_i`` (Eq. 4, parallelogram normals); ``w12 = w1×w2``, ``w34 = w3×w4``
    (Eqs. 2-3: the only rotation axes of the lateral bars); ``eq5_value`` =
    ``[(w1×w2)×(w3×w4)]·v`` (Eq. 5, scale-dependent).

    Scale-free measures (compared with ``tol``): ``sin_w12 = |ŵ1×ŵ2|``, ``sin_w34``;
    ``eq5_normalized = (n12×n34)·v`` (unit axes); ``eq6_sine_12 = |n12×v|``,
    ``eq6_sine_34`` (Eq. 6: not collinear with v); ``S_C1``, ``S_C2`` the unit
    constraint-moment directions of Eq. (51); ``sc_sine = (S_C1×S_C2)·v`` (Eq. 57 — the
    same condition as Eq. 5: ``S_C1 × S_C2 = ((w1×w2)×(w3×w4))·v · v`` up to scale).

    Booleans: ``pair12_ok``, ``pair34_ok`` (w1 ∦ w2, w3 ∦ w4), ``translation_ok_12``,
    ``translation_ok_34`` (Eq. 6), ``rotation_ok`` (Eq. 5 with the others: the nacelle can
    rotate about v and the bars only translate), ``ok`` (= rotation_ok), ``reachable``;
    ``status`` (OK / UNREACHABLE / INVALID_INPUT; values NaN and booleans False otherwise)."""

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
    reachable: np.ndarray
    status: np.ndarray
    tol: float = 1e-6

    def failed(self) -> list:
        """Names of the conditions that fail (at any of the poses)."""
        names = ["reachable", *_COND_BOOLS]
        return [n for n in names if not np.all(getattr(self, n))]


def _poses_and_q(pose, q):
    P, single = V.poses(pose, 4)
    Q = None
    if q is not None:
        Q, qs = V.poses(q, 4, "q")
        if Q.shape != P.shape:
            raise InputError(f"q: expected shape {P.shape[1:] if single else P.shape} like the poses, got {np.shape(q)}",
                             name="q")
    return P, single, Q


def architecture_conditions(h4, pose, *, tol=1e-6, q=None, branch=1, threads=None) -> H4Conditions:
    """Eqs. (2)-(6) and (57) at ``pose`` (4,) or (N, 4); see :class:`H4Conditions`.

    Actuator positions from the IK (Eq. 11, ``branch``) unless ``q`` is given (e.g. a
    forward-kinematics assembly mode). The conditions depend only on (x, y, θ) when all
    rails are parallel (a translation along the common rail direction moves every q_i by
    the same amount: §4.4 "z is independent"); inclined rails break that invariance.
    Single pose, unreachable → the fields are NaN / False (no exception: the conditions are
    a diagnostic); check ``.reachable``."""
    P, single, Q = _poses_and_q(pose, q)
    tol = V.real(tol, "tol", 0.0)
    d = _core.h4_conditions(h4._model, P, _branch(branch), Q, V.threads(threads))
    reach = d["status"] == Status.OK
    with np.errstate(invalid="ignore"):
        p12 = reach & (d["sin_w12"] > tol)
        p34 = reach & (d["sin_w34"] > tol)
        t12 = p12 & (d["eq6_sine_12"] > tol)
        t34 = p34 & (d["eq6_sine_34"] > tol)
        rot = t12 & t34 & (np.abs(d["sc_sine"]) > tol)
    d.update(pair12_ok=p12, pair34_ok=p34, translation_ok_12=t12, translation_ok_34=t34, rotation_ok=rot,
             ok=rot.copy(), reachable=reach)
    return build(H4Conditions, d, single, tol=tol)


_CONDITION_TEXT = {
    "pair12_ok": "w1 × w2 = 0 (Eq. 2: parallelograms 1 and 2 are parallel, lateral bar 1 is not held)",
    "pair34_ok": "w3 × w4 = 0 (Eq. 3: parallelograms 3 and 4 are parallel, lateral bar 2 is not held)",
    "translation_ok_12": "w1 × w2 collinear with v (Eq. 6, first line: lateral bar 1 can turn about v)",
    "translation_ok_34": "w3 × w4 collinear with v (Eq. 6, second line: lateral bar 2 can turn about v)",
    "rotation_ok": "[(w1×w2)×(w3×w4)]·v = 0 (Eq. 5 / Eq. 57: no rotation about v exists)",
}


def nominal_workspace(h4, n_xy=5, n_z=3, n_theta=3):
    """The poses :func:`validate_architecture` samples: a box around ``h4.home`` of
    half-width r = 0.25·min(M_i) in x and y (``n_xy`` values each) and in z (``n_z``
    values), and θ ∈ home θ + [−π/4, π/4] (``n_theta`` values): (n_xy² n_z n_theta, 4)."""
    r = 0.25 * float(np.min(h4.rod_lengths))
    x0, y0, z0, t0 = h4.home
    xs = x0 + np.linspace(-r, r, n_xy)
    ys = y0 + np.linspace(-r, r, n_xy)
    zs = z0 + np.linspace(-r, r, n_z)
    ts = t0 + np.linspace(-math.pi / 4, math.pi / 4, n_theta)
    T, X, Y, Z = np.meshgrid(ts, xs, ys, zs, indexing="ij")
    return np.stack([X.ravel(), Y.ravel(), Z.ravel(), T.ravel()], axis=-1)


def validate_architecture(h4, poses=None, *, tol=1e-6, branch=1):
    """Reject a design that cannot rotate about v anywhere in its nominal workspace.

    Evaluates the conditions on ``poses`` (default :func:`nominal_workspace`: 225 poses, a
    few tens of µs in Rust) and raises :class:`ModelError` (``field="architecture"``,
    ``condition`` = the failing condition's name) when no reachable pose satisfies Eq. (5)
    with Eqs. (2), (3), (6), or when no pose is reachable. Returns the share of sampled
    reachable poses where the conditions hold."""
    P = nominal_workspace(h4) if poses is None else V.poses(poses, 4)[0]
    c = architecture_conditions(h4, P, tol=tol, branch=branch)
    reach = np.atleast_1d(c.reachable)
    if not reach.any():
        raise ModelError(f"{h4.name}: no pose of the nominal workspace is reachable (IK, Eq. 11), so the architecture "
                         "conditions cannot be checked", field="architecture", condition="reachable")
    ok = np.atleast_1d(c.ok)
    if ok.any():
        return float(ok[reach].mean())
    for name in _COND_BOOLS:
        if not np.atleast_1d(getattr(c, name))[reach].any():
            raise ModelError(f"{h4.name}: the nacelle cannot rotate about v anywhere in its nominal workspace: "
                             f"{_CONDITION_TEXT[name]} at all {int(reach.sum())} sampled reachable poses",
                             field="architecture", condition=name)
    raise ModelError(f"{h4.name}: the architecture conditions (Eqs. 2-6) never hold together in the nominal workspace",
                     field="architecture", condition="rotation_ok")


# --------------------------------------------------------------------------------------
# physical limits (§5)
# --------------------------------------------------------------------------------------

_CHECKS = ("stroke", "cone", "rod_rod", "parallelograms", "rod_rail", "rod_nacelle", "nacelle_self")


@dataclass(frozen=True, eq=False)
class H4Limits:
    """Physical limits of an H4 (chapter §5: "mechanical limits on passive joints,
    interference links and limitations due to the actuators"). The chapter gives no
    dimensions; the defaults are parakin's assumptions for the chapter preset (mm),
    documented in ``docs/derivations/h4_architecture.md``:

    * ``q_min``, ``q_max``: actuator stroke per rail, [−40, 40] (scalar or 4 values);
    * ``cone_max``: ball-joint cone half-angle (rad), 40°, measured at both rod ends from
      the mount normals ``normal_A`` (carriage end, cone axis towards B_i) and
      ``normal_B`` (nacelle end, towards A_i), (4, 3); ``None`` = the rod direction at the
      robot's home pose (sockets centred at home);
    * ``pair_spacing``: centre-line distance of the two rods of a parallelogram along u_i
      (6 = h = d); ``rod_diameter`` 1; ``nacelle_diameter`` 2 (lateral and central bars);
      ``rail_diameter`` 3 (rail + carriage); ``central_bar_offset`` −2: the central bar
      lies 2 below the ball-joint plane (along v);
    * ``theta_min``, ``theta_max``: nacelle rotation range (rad), default (−π, π);
    * ``check_*``: switch single checks off (their margins are then +inf).

    Interference uses centre lines (capsules): rods of different chains closer than
    ``rod_diameter``; parallelograms of different chains crossing (an edge of one pierces
    the other, independent of diameters); rods vs the other chains' rails
    (``P_j + [q_min, q_max] z_j``) closer than (rod + rail)/2; rods vs the other side's
    nacelle bars closer than (rod + bar)/2; the two lateral bars closer than
    ``nacelle_diameter``."""

    q_min: object = -40.0
    q_max: object = 40.0
    cone_max: float = math.radians(40.0)
    normal_A: object = None
    normal_B: object = None
    pair_spacing: object = 6.0
    rod_diameter: float = 1.0
    nacelle_diameter: float = 2.0
    rail_diameter: float = 3.0
    central_bar_offset: float = -2.0
    theta_min: float = -math.pi
    theta_max: float = math.pi
    check_stroke: bool = True
    check_cone: bool = True
    check_rod_rod: bool = True
    check_parallelograms: bool = True
    check_rod_rail: bool = True
    check_rod_nacelle: bool = True
    check_nacelle_self: bool = True
    check_rotation: bool = True

    def __post_init__(self):
        try:
            for k in ("q_min", "q_max", "pair_spacing"):
                object.__setattr__(self, k, V.fixed(getattr(self, k), (4,), k))
            for k in ("normal_A", "normal_B"):
                if getattr(self, k) is not None:
                    object.__setattr__(self, k, V.fixed(getattr(self, k), (4, 3), k))
            for k in ("cone_max", "rod_diameter", "nacelle_diameter", "rail_diameter", "central_bar_offset",
                      "theta_min", "theta_max"):
                object.__setattr__(self, k, V.real(getattr(self, k), k))
            for f in fields(self):
                if f.name.startswith("check_"):
                    object.__setattr__(self, f.name, V.flag(getattr(self, f.name), f.name))
        except (ValueError, TypeError, OverflowError) as exc:  # InputError is a ValueError
            raise ModelError(f"H4Limits: {exc}", field=getattr(exc, "name", None)) from None
        if self.theta_min > self.theta_max:
            raise ModelError(f"limits: theta_min {self.theta_min} > theta_max {self.theta_max}", field="theta_min")
        # the Rust constructor validates the rest (q_min <= q_max, cone in (0, pi], sizes >= 0)
        _core.H4LimitsModel(self.q_min, self.q_max, self.cone_max, np.tile([0.0, 0.0, 1.0], (4, 1)),
                            np.tile([0.0, 0.0, 1.0], (4, 1)), self.pair_spacing, self.rod_diameter,
                            self.nacelle_diameter, self.rail_diameter, self.central_bar_offset,
                            [getattr(self, "check_" + c) for c in _CHECKS])

    def __eq__(self, other):
        return isinstance(other, H4Limits) and self.to_dict() == other.to_dict()

    __hash__ = None

    def to_dict(self) -> dict:
        """Plain values (lists, floats, bools) for robot files; ``None`` normals omitted."""
        d = {}
        for k, v in asdict(self).items():
            if v is None:
                continue
            d[k] = v.tolist() if isinstance(v, np.ndarray) else v
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "H4Limits":
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise ModelError(f"limits: unknown key {unknown[0]!r} (known: {sorted(known)})", field=unknown[0])
        return cls(**d)

    def replace(self, **kw) -> "H4Limits":
        """A copy with some fields changed."""
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        d.update(kw)
        return H4Limits(**d)


def _mount_normals(h4, limits: H4Limits, branch):
    if limits.normal_A is not None and limits.normal_B is not None:
        return limits.normal_A, limits.normal_B
    home = h4.home
    q, st = _core.h4_ik(h4._model, home.reshape(1, 4), _branch(branch), 1)
    if st[0] != Status.OK:
        raise ModelError(f"{h4.name}: the home pose {home.tolist()} is unreachable, so the default ball-joint mount "
                         "normals (rod directions at home) are undefined: give normal_A / normal_B", field="home")
    ab = h4.ball_joints(home) - (h4.rail_origins + q[0][:, None] * h4.rail_dirs)
    ab = ab / np.linalg.norm(ab, axis=1, keepdims=True)
    nA = ab if limits.normal_A is None else limits.normal_A
    nB = -ab if limits.normal_B is None else limits.normal_B
    return np.ascontiguousarray(nA), np.ascontiguousarray(nB)


def _core_limits(h4, limits, branch=1):
    lim = h4.limits if limits is None else limits
    if lim is None:
        lim = H4Limits()
    if not isinstance(lim, H4Limits):
        raise InputError(f"limits must be a parakin.H4Limits, got {type(lim).__name__}")
    nA, nB = _mount_normals(h4, lim, branch)
    core = _core.H4LimitsModel(lim.q_min, lim.q_max, lim.cone_max, nA, nB, lim.pair_spacing, lim.rod_diameter,
                               lim.nacelle_diameter, lim.rail_diameter, lim.central_bar_offset,
                               [getattr(lim, "check_" + c) for c in _CHECKS])
    return lim, core


_LIMIT_BOOLS = ("reachable", "stroke_ok", "cone_ok", "rod_rod_ok", "parallelogram_ok", "rod_rail_ok",
                "rod_nacelle_ok", "nacelle_self_ok", "rotation_ok")


@result_display
@dataclass(frozen=True)
class H4LimitsCheck:
    """Per-limit margins (≥ 0 means respected), minimum distances and booleans, for one
    pose (scalars / small arrays) or N poses (leading axis N). Lengths in the robot's unit,
    angles in rad.

    ``q`` (4,) actuator positions; ``reachable``; ``stroke_margin`` (4,) =
    min(q − q_min, q_max − q); ``cone_A``, ``cone_B`` (4,) ball-joint angles at the
    carriage / nacelle end; ``cone_margin`` (4,) = cone_max − max(cone_A, cone_B);
    ``rod_rod_min`` smallest centre-line distance between rods of different chains,
    ``rod_rod_pair`` (2,) the chains (1-based), ``rod_rod_margin`` = min − rod_diameter;
    ``parallelogram_min`` smallest distance between the filled parallelograms of different
    chains (0 when crossing), ``parallelogram_pair``, ``parallelogram_crossing`` (4, 4);
    ``rod_rail_min`` / ``rod_rail_margin`` (− (rod + rail)/2); ``rod_nacelle_min`` /
    ``rod_nacelle_margin`` (− (rod + bar)/2); ``nacelle_self_min`` (lateral bar 1 vs 2,
    = 2h|cos θ|) / ``nacelle_self_margin`` (− bar diameter); ``rotation_margin`` =
    min(θ − θ_min, θ_max − θ); ``*_ok`` booleans; ``ok`` = reachable and every enabled
    check; ``status`` (OK, OUT_OF_BOUNDS = some limit violated, UNREACHABLE, INVALID_INPUT).
    Disabled checks report +inf. Unreachable poses: NaN values, False booleans."""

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
    rotation_margin: np.ndarray
    rotation_ok: np.ndarray
    ok: np.ndarray
    status: np.ndarray

    def failed(self) -> list:
        """Names of the checks that fail (at any of the poses)."""
        return [n for n in _LIMIT_BOOLS if not np.all(getattr(self, n))]

    def summary(self) -> dict:
        """Minimum distances and margins of a single pose as plain floats."""
        keys = ("rod_rod_min", "parallelogram_min", "rod_rail_min", "rod_nacelle_min", "nacelle_self_min")
        d = {k: float(np.min(getattr(self, k))) for k in keys}
        d["cone_max_angle"] = float(np.max(np.maximum(self.cone_A, self.cone_B)))
        d["stroke_margin"] = float(np.min(self.stroke_margin))
        d["failed"] = self.failed()
        return d


def check_limits(h4, pose, limits=None, *, q=None, branch=1, threads=None) -> H4LimitsCheck:
    """Physical limits at ``pose`` (4,) or (N, 4); see :class:`H4LimitsCheck`.

    ``limits``: an :class:`H4Limits` (default ``h4.limits``, else ``H4Limits()``).
    ``q`` (4,) / (N, 4): actuator positions to use instead of the IK — to check
    forward-kinematics assembly modes (all share one q). Never raises for a pose that
    violates a limit or is unreachable: look at the booleans / ``status``."""
    P, single, Q = _poses_and_q(pose, q)
    lim, core = _core_limits(h4, limits, branch)
    d = _core.h4_check_limits(h4._model, core, P, _branch(branch), Q, V.threads(threads))
    n = P.shape[0]
    status = d["status"].copy()
    reach = (status == Status.OK) | (status == Status.OUT_OF_BOUNDS)
    with np.errstate(invalid="ignore"):
        rr_m = d["rod_rod_min"] - lim.rod_diameter
        rl_m = d["rod_rail_min"] - 0.5 * (lim.rod_diameter + lim.rail_diameter)
        rn_m = d["rod_nacelle_min"] - 0.5 * (lim.rod_diameter + lim.nacelle_diameter)
        ns_m = d["nacelle_self_min"] - lim.nacelle_diameter
        th = P[:, 3]
        rot_m = np.minimum(th - lim.theta_min, lim.theta_max - th) if lim.check_rotation else np.full(n, np.inf)
        d.update(
            reachable=reach, stroke_ok=reach & np.all(d["stroke_margin"] >= 0, axis=1),
            cone_ok=reach & np.all(d["cone_margin"] >= 0, axis=1), rod_rod_margin=rr_m, rod_rod_ok=reach & (rr_m >= 0),
            parallelogram_ok=reach & ~d["parallelogram_crossing"].any(axis=(1, 2)), rod_rail_margin=rl_m,
            rod_rail_ok=reach & (rl_m >= 0), rod_nacelle_margin=rn_m, rod_nacelle_ok=reach & (rn_m >= 0),
            nacelle_self_margin=ns_m, nacelle_self_ok=reach & (ns_m >= 0), rotation_margin=rot_m,
            rotation_ok=rot_m >= 0)
    ok = reach.copy()
    for k in _LIMIT_BOOLS[1:]:
        ok &= d[k]
    status[(status == Status.OK) & ~ok] = Status.OUT_OF_BOUNDS
    d.update(ok=ok, status=status)
    return build(H4LimitsCheck, d, single)


# --------------------------------------------------------------------------------------
# workspace by discretisation (§5)
# --------------------------------------------------------------------------------------


@result_display(grid={"theta": "thetas", "x": "xs", "y": "ys", "z": "zs"})
@dataclass(frozen=True)
class H4Workspace:
    """Workspace on a grid (chapter §5). ``reachable`` (nθ, nx, ny, nz) bool: IK real and
    every enabled limit respected (and Eq. 5 with ``require_conditions``); ``volume``
    (nθ,) = voxel count × ``voxel_volume`` (dx dy dz; constant-orientation workspaces);
    ``volume_any`` union over θ (maximal workspace on the grid), ``volume_all``
    intersection (total-orientation workspace); ``failures``: per check, how many
    IK-reachable grid poses fail it (``"reachable"`` counts the unreachable ones)."""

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
    require_conditions: bool = False

    def poses(self, i_theta=None) -> np.ndarray:
        """The reachable grid poses (M, 4) (of one θ index if given)."""
        T, X, Y, Z = np.meshgrid(self.thetas, self.xs, self.ys, self.zs, indexing="ij")
        P = np.stack([X, Y, Z, T], axis=-1)
        if i_theta is None:
            return P[self.reachable]
        return P[i_theta][self.reachable[i_theta]]


def _axis(a, name, uniform=True):
    a = V.as_float_array(a, name)
    a = np.atleast_1d(a)
    if a.ndim != 1 or a.size == 0 or not np.all(np.isfinite(a)):
        raise InputError(f"{name}: expected a non-empty 1-D array of finite values, got shape {a.shape}", name=name)
    if uniform and a.size > 1:
        dd = np.diff(a)
        if not np.allclose(dd, dd[0], rtol=1e-9, atol=0) or dd[0] == 0:
            raise InputError(f"{name}: grid axes must be uniform and strictly monotonic", name=name)
    return a


def _spacing(a):
    return 1.0 if a.size < 2 else float(abs(a[1] - a[0]))


def workspace(h4, xs, ys, zs, thetas, limits=None, *, require_conditions=False, condition_tol=1e-6, branch=1,
              threads=None, chunk=1_000_000) -> H4Workspace:
    """Workspace by discretisation (§5): every grid pose ``xs × ys × zs`` for each θ in
    ``thetas`` is checked in Rust (IK, every enabled limit of ``limits``, and with
    ``require_conditions`` also Eq. 5 with tolerance ``condition_tol`` on ``sc_sine``).
    Uniform axes; each grid point stands for one voxel dx dy dz. See :class:`H4Workspace`."""
    chunk = V.integer(chunk, "chunk", 1, 1 << 26)
    require_conditions = V.flag(require_conditions, "require_conditions")
    xs, ys, zs = (_axis(a, n) for a, n in ((xs, "xs"), (ys, "ys"), (zs, "zs")))
    ts = _axis(thetas, "thetas", uniform=False)
    lim, core = _core_limits(h4, limits, branch)
    T, X, Y, Z = np.meshgrid(ts, xs, ys, zs, indexing="ij")
    flat = np.ascontiguousarray(np.stack([X.ravel(), Y.ravel(), Z.ravel(), T.ravel()], axis=-1))
    br = _branch(branch)
    tol = V.real(condition_tol, "condition_tol", 0.0) if require_conditions else None
    flags = np.empty(flat.shape[0], dtype=np.uint32)
    for s in range(0, flat.shape[0], chunk):
        flags[s:s + chunk] = _core.h4_workspace_flags(h4._model, core, flat[s:s + chunk], br, tol, V.threads(threads))
    if lim.check_rotation:
        th = flat[:, 3]
        rot_bad = (th < lim.theta_min) | (th > lim.theta_max)
    else:
        rot_bad = np.zeros(flat.shape[0], dtype=bool)
    unreach = (flags & FAIL_BITS["reachable"]) != 0
    failures = {"reachable": int(unreach.sum())}
    for name, bit in FAIL_BITS.items():
        if name == "reachable" or (name == "conditions_ok" and not require_conditions):
            continue
        failures[name] = int(np.sum(~unreach & ((flags & bit) != 0)))
    failures["rotation_ok"] = int(np.sum(~unreach & rot_bad))
    ok = (flags == 0) & ~rot_bad
    shape = (ts.size, xs.size, ys.size, zs.size)
    reach = ok.reshape(shape)
    vox = _spacing(xs) * _spacing(ys) * _spacing(zs)
    if not math.isfinite(vox):
        raise InputError(f"workspace: the voxel volume {_spacing(xs):g} x {_spacing(ys):g} x {_spacing(zs):g} "
                         "overflows (grid spacings too large)", name="xs")
    vol = reach.reshape(ts.size, -1).sum(axis=1) * vox
    return H4Workspace(xs, ys, zs, ts, reach, vox, vol, float(np.any(reach, axis=0).sum() * vox),
                       float(np.all(reach, axis=0).sum() * vox), failures, bool(require_conditions))


# --------------------------------------------------------------------------------------
# the chapter's second forward-kinematics solution (§3.2.2, Fig. 11)
# --------------------------------------------------------------------------------------


@result_display
@dataclass(frozen=True)
class SecondSolutionCheck:
    """The chapter's two real assembly modes for q = IK(5, −5, −30, π/6) (Eq. 33):
    ``pose1`` the Eq. (33) pose, ``pose2`` the second solution recovered by Newton on the
    closure equations (Eq. 14) from the printed (3, −7.95, −14.58, −2.47); ``check1``,
    ``check2`` their :class:`H4LimitsCheck` with the same ``q``; ``realizable2`` whether
    mode 2 respects every limit, ``failed2`` which checks it fails."""

    q: np.ndarray
    pose1: np.ndarray
    pose2: np.ndarray
    check1: H4LimitsCheck
    check2: H4LimitsCheck

    @property
    def realizable2(self) -> bool:
        return bool(self.check2.ok)

    @property
    def failed2(self) -> list:
        return self.check2.failed()


def second_solution_check(h4, limits=None) -> SecondSolutionCheck:
    """Check the chapter's second FK solution (§3.2.2: "cannot be realized in practice
    because of the mutual interference of the parallelograms") for interference with
    ``limits`` (default :class:`H4Limits`), without forcing the verdict. ``q`` is the
    inverse kinematics of the Eq. (33) pose, the second pose the assembly mode of
    ``h4.fk(q)`` nearest the printed one (:func:`parakin.h4.fk_chapter.chapter_second_solution`)."""
    pose1 = CHAPTER_POSE_33.copy()
    pose2, q = chapter_second_solution(h4)
    c1 = check_limits(h4, pose1, limits, q=q)
    c2 = check_limits(h4, pose2, limits, q=q)
    return SecondSolutionCheck(np.asarray(q), pose1, np.asarray(pose2), c1, c2)


def segment_distance(p1, q1, p2, q2) -> np.ndarray:
    """Closed-form minimum distance between segments [p1, q1] and [p2, q2] (Ericson,
    *Real-Time Collision Detection* §5.1.9), each (3,) or (N, 3) → scalar or (N,)."""
    arrs = [V.as_float_array(a, n) for a, n in zip((p1, q1, p2, q2), ("p1", "q1", "p2", "q2"))]
    single = all(a.ndim == 1 for a in arrs)
    arrs = np.broadcast_arrays(*[np.atleast_2d(a) for a in arrs])
    for a, n in zip(arrs, ("p1", "q1", "p2", "q2")):
        if a.ndim != 2 or a.shape[1] != 3:
            raise InputError(f"{n}: expected shape (3,) or (N, 3), got {a.shape}", name=n)
    d = _core.segment_distance(*[np.ascontiguousarray(a) for a in arrs])
    return float(d[0]) if single else d


__all__ = ["H4Limits", "H4LimitsCheck", "H4Conditions", "H4Workspace", "Mobility", "SecondSolutionCheck",
           "mobility", "architecture_conditions", "check_limits", "workspace", "validate_architecture",
           "nominal_workspace", "second_solution_check", "segment_distance", "FAIL_BITS"]
