"""The InTech chapter "A Novel 4-DOF Parallel Manipulator H4": printed values and the
reproduction entries.

The chapter's printed numbers are the constants below (its length unit, as printed). Every
``computed`` callable in :data:`REPRODUCTIONS` evaluates the claim with the public parakin
API (``parakin.H4.chapter_example()`` / ``parakin.H4.symmetric()`` and their methods). Paper
formulas that parakin deliberately does not implement because they are misprints (the
acceleration matrix J_a of Eq. 41, the column Gram matrix as a reading of Eq. 60) and two
searches are written here on top of product outputs, each marked where it is defined.

Conventions (``CONVENTIONS.md``): pose ``[x, y, z, theta]``, theta counter-clockwise about
v = +z (the chapter's section 3.4 uses the opposite sign; see the entries).
"""

from __future__ import annotations

import itertools
import math
from functools import lru_cache

import numpy as np

import parakin as pk

# --------------------------------------------------------------------------------------
# printed values
# --------------------------------------------------------------------------------------

#: Section 3.2.2 / Eq. (33): the example pose and its printed actuator coordinates.
EQ33_POSE = np.array([5.0, -5.0, -30.0, math.pi / 6])
EQ33_POSE_PRINTED = [5.0, -5.0, -30.0, 0.524]
EQ33_Q_PRINTED = [13.021, -7.488, 9.679, 15.770]
#: Section 3.2.2: rod-pair vectors u_i = B_i1 B_i2 as printed (lengths sqrt 2, sqrt 2, 1, 1).
U_PRINTED = np.array([[-1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
#: Section 3.2.2: the second real FK solution (T = -2.882) and both assembly modes as printed.
SECOND_POSE_PRINTED = np.array([3.0, -7.95, -14.58, -2.47])
ASSEMBLY_MODES_PRINTED = [[5, -5, -30, 0.524], [3, -7.95, -14.58, -2.47]]
REAL_ROOTS_PRINTED = [0.268, -2.882]
#: Sections 3.2.1-3.2.2: the degree stated for the FK polynomial and the "twelve solutions".
FK_DEGREE_PRINTED = 16
FK_SOLUTIONS_PRINTED = 12
#: Eq. (1): mobility count of section 2.1.2.
MOBILITY_PRINTED = {"mobility": 4, "dof_sum": 22, "loops": 3}
#: Section 3.4: the "origin pose" (q = 0), J^-1 there, the example rates and twist.
ORIGIN_POSE = np.array([0.0, 0.0, -42.0, 0.0])
INVERSE_JACOBIAN_PRINTED = [[-1, -1, 1, -6], [-1, 1, 1, 6], [0, 1, 1, -6], [1, 0, 1, 0]]
QDOT_PRINTED = [1, -1, 1, None]  # the 4th rate is missing in the chapter
TWIST_PRINTED = [0.5, -0.25, 0.5, -0.125]
#: Eq. (37): the pose of the approximate Jacobian J_0 used in the quasi-Newton example.
EQ37_J0_POSE = np.array([2.0, -1.0, -42.0, 0.1])
#: Section 3.5: ``q'' = (10, -10, 10, 10)`` at rest gives ``|a| = 23`` and ``|theta''| = 2.5``.
QDDOT_PRINTED = np.array([10.0, -10.0, 10.0, 10.0])
ACCELERATION_PRINTED = [23, 2.5]
#: Section 3.6.2: condition number at the origin pose.
CONDITION_NUMBER_PRINTED = 8.56
#: Eqs. (62)-(63): the singular poses, printed to 4 decimals (z free: J_S does not depend on it).
ARCHITECTURE_POSE_PRINTED = np.array([-9.5812, -9.4130, 0.0, -1.5080])
CONSTRAINT_POSE_PRINTED = np.array([-3.6683, 3.3709, 0.0, -2.3905])
CONSTRAINT_POSE_63 = np.array([-3.6683, 3.3709, -42.0, -2.3905])
#: Section 4.4: the closest linear complexes (axis, moments about B) and S_C1.
ARCHITECTURE_AXIS_PRINTED = np.array([0.0, 0.0, 1.0, -5.2937, -0.3331, 0.0])
ARCHITECTURE_PITCH_PRINTED = -9.4047
CONSTRAINT_AXIS_PRINTED = np.array([0.9137, 0.3524, -0.2024, 0.3208, -0.2064, 1.0887])
CONSTRAINT_PITCH_PRINTED = 1.0469
SC1_PRINTED = np.array([0.3599, -0.9330, 0.0])
#: Figs. 21-22: the neighbourhood x in [-10.1, -9.1], y in [-9.9, -8.9] at theta = -1.5080, z = 0.
MAP_X = (-10.1, -9.1)
MAP_Y = (-9.9, -8.9)
MAP_THETA = -1.5080


# --------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------


@lru_cache(maxsize=1)
def _robot():
    return pk.H4.chapter_example()


def _degree(c):
    nz = np.flatnonzero(np.abs(np.asarray(c)) > 0)
    return int(len(c) - 1 - nz[0])


def _eq33_q():
    return _robot().ik(EQ33_POSE)


def _second_mode():
    """The second assembly mode for q = IK(Eq. 33 pose): Newton on the closure (Eq. 14)
    from the printed rounded pose (``fk_track`` over one sample)."""
    return _robot().fk_track(_eq33_q()[None], SECOND_POSE_PRINTED).poses[0]


def chapter_acceleration_matrix(h4, pose, branch=1):
    """``J_q^-1 J_a`` with J_a as printed in Eq. (41) (from the printed Eq. 39): row i =
    ``[u_x, u_y, u_z, -(u_x cos theta + u_y sin theta) h E1i] / (u_i . z_i)``, u_i = B_i - A_i.
    The chapter's formula, not the kinematics (Eq. 39 multiplies theta'' by the position
    offset instead of its derivative): kept to show where its 23 / 2.5 come from."""
    pose = np.asarray(pose, dtype=float)
    q = h4.ik(pose, branch)
    u = h4.ball_joints(pose) - (h4.rail_origins + q[:, None] * h4.rail_dirs)
    th = pose[3]
    col4 = -(u[:, 0] * math.cos(th) + u[:, 1] * math.sin(th)) * h4.h * h4.e1
    jq, _ = h4.jacobians(pose, branch)
    return np.column_stack([u, col4]) / jq[:, None]


def minimum_condition_number(h4, n_starts=6, seed=0, box=((-30.0, 30.0), (-30.0, 30.0), (-math.pi, math.pi)),
                             z=-42.0):
    """Smallest homogenised 2-norm condition number over (x, y, theta) and the
    characteristic length L: Nelder-Mead from ``n_starts`` random reachable starts in
    ``box`` (z fixed: with parallel rails J^-1 does not depend on z). A search, not a
    proof. Returns ``(kappa, pose, L)``."""
    from scipy.optimize import minimize

    rng = np.random.default_rng(seed)

    def kappa(v):
        x, y, th, lg = v
        k = h4.condition_number(np.array([[x, y, z, th]]), length=math.exp(lg))[0]
        return float(k) if np.isfinite(k) else 1e12

    best = (math.inf, None, None)
    found = 0
    while found < n_starts:
        v0 = [rng.uniform(*box[0]), rng.uniform(*box[1]), rng.uniform(*box[2]), math.log(rng.uniform(1.0, 30.0))]
        if kappa(v0) >= 1e12:
            continue
        found += 1
        r = minimize(kappa, v0, method="Nelder-Mead", options=dict(maxiter=3000, xatol=1e-9, fatol=1e-12))
        if r.fun < best[0]:
            best = (float(r.fun), np.array([r.x[0], r.x[1], z, r.x[2]]), float(math.exp(r.x[3])))
    return best


def _acc_summary(xdd):
    return [float(np.linalg.norm(xdd[:3])), float(abs(xdd[3]))]


# --------------------------------------------------------------------------------------
# section 2 / 3.2.2: architecture
# --------------------------------------------------------------------------------------


def _mobility():
    m = _robot().mobility(("P-U-U",) * 4)
    return {"mobility": m.mobility, "dof_sum": m.dof_sum, "loops": m.loops}


def _eq63_conditions():
    c = _robot().architecture_conditions(CONSTRAINT_POSE_63)
    return {"S_C1": c.S_C1, "S_C2": c.S_C2, "sc_sine": float(c.sc_sine), "eq5_normalized": float(c.eq5_normalized)}


def _symmetric():
    """Eq. (5) at the symmetric layout's home pose, and the instantaneous mobility with the
    actuators free: 6 minus the rank of the two constraint moments S_C1, S_C2 (Eq. 51)
    that the chains impose on the nacelle (4 when they are independent)."""
    s = pk.H4.symmetric()
    c = s.architecture_conditions(s.home)
    sv = np.linalg.svd(np.column_stack([c.S_C1, c.S_C2]), compute_uv=False)
    rank = int(np.sum(sv > 1e-9 * sv[0]))
    return {"eq5_normalized": float(c.eq5_normalized), "rotation_ok": bool(c.rotation_ok),
            "instantaneous_mobility_free": 6 - rank}


def _interference():
    h4 = _robot()
    q = _eq33_q()
    pose2 = _second_mode()
    lim = pk.H4Limits()
    c1 = h4.check_limits(EQ33_POSE, lim, q=q)
    c2 = h4.check_limits(pose2, lim, q=q)
    return {"pose2": pose2, "pose1_ok": bool(c1.parallelogram_ok and c1.rod_rod_ok),
            "pose2_crossing": [(i + 1, j + 1) for i, j in itertools.combinations(range(4), 2)
                               if c2.parallelogram_crossing[i, j]],
            "pose2_rod_rod_min": float(c2.rod_rod_min), "pose1_rod_rod_min": float(c1.rod_rod_min)}


def _beta_counterexample():
    """Rigid asymmetric design with u_1 = u_2 = v: rods with parallel plan views but
    different vectors still give beta = (A1B1 x A2B2) . u_1 = 0 (plain vector algebra)."""
    a1b1 = np.array([42.0, 42.0, -42.0])
    a2b2 = np.array([21.0, 21.0, -50.0])
    return float(np.cross(a1b1, a2b2) @ np.array([0.0, 0.0, 1.0]))


# --------------------------------------------------------------------------------------
# section 3.2: forward kinematics
# --------------------------------------------------------------------------------------


def _eq33_newton():
    h4 = _robot()
    tr = h4.fk_track(np.array([EQ33_Q_PRINTED], dtype=float), np.array([4.0, -4.0, -31.0, 0.5]))
    return tr.poses[0].tolist()


def _direct_degree():
    return _degree(_robot().fk_polynomial(_eq33_q()))


def _chapter_degree():
    return _degree(_robot().fk_polynomial(_eq33_q(), method="chapter"))


def _real_roots():
    r = pk.roots(_robot().fk_polynomial(_eq33_q()))
    return sorted(r[np.abs(r.imag) < 1e-9].real.tolist(), reverse=True)


def _assembly_modes():
    poses = _robot().fk(_eq33_q()).poses
    return poses[np.argsort(-np.tan(poses[:, 3] / 2))].tolist()


# --------------------------------------------------------------------------------------
# sections 3.4-3.6: velocities, accelerations, dexterity
# --------------------------------------------------------------------------------------

_QDOT = np.array([1.0, -1.0, 1.0, 1.0])
_TWIST_CCW = np.array([0.5, -0.25, 0.5, 0.125])


def _quasi_newton_twist():
    h4 = _robot()
    J0 = h4.jacobian(EQ37_J0_POSE)
    return h4.twist(ORIGIN_POSE, _QDOT, method="quasi-newton", J0=J0).round(10).tolist()


def _chapter_acceleration():
    A = chapter_acceleration_matrix(_robot(), ORIGIN_POSE)
    return _acc_summary(np.linalg.solve(A, QDDOT_PRINTED))


# --------------------------------------------------------------------------------------
# section 4.4: singularities by line geometry
# --------------------------------------------------------------------------------------


@lru_cache(maxsize=1)
def projected_architecture_pose():
    """Eq. (62) pose projected onto the rank-deficient set (z = 0)."""
    return _robot().project_to_singularity(ARCHITECTURE_POSE_PRINTED, "architecture").pose


@lru_cache(maxsize=1)
def projected_constraint_pose():
    """Eq. (63) pose projected onto the constraint-singular surface (z = 0)."""
    return _robot().project_to_singularity(CONSTRAINT_POSE_PRINTED, "constraint").pose


def _arch_lcaa():
    return _robot().lcaa(projected_architecture_pose())


def _cons_lcaa():
    return _robot().lcaa(projected_constraint_pose())


def _cons_sc():
    c = _robot().architecture_conditions(projected_constraint_pose())
    return c.S_C1, c.S_C2


def _arch_rank_ratio_printed():
    s = np.linalg.svd(_robot().governing_lines(ARCHITECTURE_POSE_PRINTED)[:, :4], compute_uv=False)
    return float(s[-1] / s[0])


def _column_gram_pitch():
    """The closest-complex pitch with ``M = J_S^T J_S`` (a reading of Eq. 60's "Gramian of
    J_S") in place of ``Omega J_S J_S^T Omega``: minimise ``[x; xbar]^T M [x; xbar]`` over
    ``|x| = 1`` (exact reduction to the 3x3 Schur complement), pitch = x . xbar."""
    J = _robot().governing_lines(projected_architecture_pose())
    M = J.T @ J
    A, B, C = M[:3, :3], M[:3, 3:], M[3:, 3:]
    Cp = np.linalg.pinv(C)
    S = A - B @ Cp @ B.T
    _, vecs = np.linalg.eigh(0.5 * (S + S.T))
    x = vecs[:, 0]
    xbar = -Cp @ B.T @ x
    return float(x @ xbar)


def _origin_frame_axis():
    """Architecture-case axis with moments about the world origin (z = 0) instead of B."""
    pose = projected_architecture_pose()
    a = _arch_lcaa().axis
    return np.concatenate([a[:3], a[3:] + np.cross(pose[:3], a[:3])])


def _map_reachable_fraction():
    xs = np.linspace(*MAP_X, 41)
    ys = np.linspace(*MAP_Y, 41)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    poses = np.stack([X, Y, np.zeros_like(X), np.full_like(X, MAP_THETA)], -1).reshape(-1, 4)
    q = _robot().ik(poses)
    return float(np.mean(~np.isnan(q).any(axis=-1)))


def _map_min_sigma_off_point():
    """sigma on the det J_S = 0 locus crossing the Figs. 21-22 window, away from the
    rank-deficient point: the root of det J_S along the line x = -9.2 (theta = -1.5080)."""
    from scipy.optimize import brentq

    h4 = _robot()
    x = -9.2

    def det_at(y):
        J = h4.governing_lines(np.array([[x, y, 0.0, MAP_THETA]]))[0]
        return float(np.linalg.det(J)) if np.all(np.isfinite(J)) else math.nan

    ys = np.linspace(*MAP_Y, 101)
    vals = np.array([det_at(y) for y in ys])
    ok = np.isfinite(vals[:-1]) & np.isfinite(vals[1:]) & (np.sign(vals[:-1]) != np.sign(vals[1:]))
    i = int(np.flatnonzero(ok)[0])
    yr = float(brentq(det_at, ys[i], ys[i + 1], xtol=1e-14))
    r = h4.lcaa(np.array([x, yr, 0.0, MAP_THETA]))
    arch = projected_architecture_pose()
    return {"x": x, "y": yr, "sigma": float(r.sigma), "pitch": float(r.pitch),
            "distance_to_rank_deficient_pose": float(math.hypot(x - arch[0], yr - arch[1]))}


# --------------------------------------------------------------------------------------
# reproduction entries
# --------------------------------------------------------------------------------------

_ACCURACY = [
    {
        "source": "H4chapter",
        "item": "Eq. (33) q = (13.021, -7.488, 9.679, 15.770) -> pose (5, -5, -30, 0.524) by Newton FK",
        "published": EQ33_POSE_PRINTED,
        "computed": _eq33_newton,
        "status": "reproduced",
        "reason": "Newton on the closure Eq. (14) from a nearby start; agreement to the 3 decimals "
        "printed for q.",
    },
]

_ARCHITECTURE = [
    {"source": "H4chapter", "item": "Eq. (1): mobility of 4 P-U-U chains + 2 R joints (section 2.1.2)",
     "published": MOBILITY_PRINTED, "computed": _mobility, "status": "reproduced",
     "reason": "Grubler-Kutzbach with L = J - N + 1 = 14 - 12 + 1 = 3 independent loops"},
    {"source": "H4chapter", "item": "section 3.2.2: rod-pair vectors u_i = B_i1 B_i2",
     "published": U_PRINTED.tolist(), "computed": lambda: _robot().u, "status": "reproduced", "compare": "direction",
     "reason": "computed = unit directions; the printed u_i are parallel to unit(v x (B_i - P_i)) at the home "
               "pose (short side horizontal, perpendicular to the rod's plan view); printed lengths sqrt2, sqrt2, 1, 1 "
               "do not matter for Eqs. (2)-(6)"},
    {"source": "H4chapter", "item": "section 3.2.2: second real FK solution (T = -2.882)",
     "published": SECOND_POSE_PRINTED.tolist(), "computed": _second_mode, "status": "reproduced",
     "reason": "Newton on Eq. (14) from the printed rounded pose converges to "
               "(3.0033, -7.9510, -14.5791, -2.4737), tan(theta/2) = -2.8822"},
    {"source": "H4chapter", "item": "Eq. (63)/(57): constraint singularity at x=-3.6683, y=3.3709, theta=-2.3905, "
                                    "S_C1 = -S_C2 = (0.3599, -0.9330, 0)",
     "published": {"S_C1": SC1_PRINTED.tolist(), "S_C2": (-SC1_PRINTED).tolist(), "sc_sine": 0.0},
     "computed": _eq63_conditions, "status": "reproduced",
     "reason": "S_C1 = unit((S_n1 x S_n2) x v) with S_ni = unit(A_iB_i x u_i); Eq. (57) fails iff Eq. (5) "
               "fails; |sc_sine| ~ 3e-6 at the 4-digit printed pose; independent of z (translation invariance)"},
    {"source": "H4chapter", "item": "section 2.2: symmetric (90 deg) actuator arrangement has internal singularities",
     "published": "internal singularities (qualitative)", "computed": _symmetric,
     "status": "reproduced-under-convention",
     "reason": "symmetric layout built from the text (rails at (+-48, +-48), u_i by the section 3.2.2 rule): "
               "Eq. (5) = 0 on the central axis x = y = 0 (all z, theta) and on theta = 0, y = 0; the rod model "
               "has 5 instantaneous DOFs there"},
    {"source": "H4chapter", "item": "section 3.2.2 / Fig. 11: second solution not realizable (parallelograms interfere)",
     "published": "mutual interference of the parallelograms", "computed": _interference,
     "status": "reproduced-under-convention",
     "reason": "with parakin's assumed parallelogram (rod-pair spacing 6 = d, rods 1 thick) the parallelograms of "
               "chains 1 and 4 cross at the second pose and not at the first; for spacings below ~2.9 they do "
               "not cross and the rods of chains 1 and 4 pass 0.1-2.5 apart, so the verdict depends on dimensions "
               "the chapter does not give"},
    {"source": "H4chapter", "item": "section 2.1.3: beta != 0 'as long as A1B1 != A2B2' (asymmetric design)",
     "published": "beta != 0 whenever A1B1 != A2B2", "computed": _beta_counterexample, "status": "not-reproducible",
     "reason": "(a x u) x (b x u) = ((a x b) . u) u, so beta = (A1B1 x A2B2) . u1, which vanishes whenever "
               "A1B1, A2B2, u1 are coplanar; the computed counterexample has A1B1 != A2B2 and beta = 0"},
]

_FK = [
    dict(
        source="H4chapter",
        item="Eq. (33) q1..q4 (IK of (5, -5, -30, pi/6))",
        published=EQ33_Q_PRINTED,
        computed=lambda: _eq33_q().tolist(),
        status="reproduced",
        reason="Eq. (11) with branch +1 on the section 3.2.2 geometry gives the printed values to 3 decimals.",
    ),
    dict(
        source="H4chapter",
        item="Sec. 3.2.1 degree of the FK polynomial",
        published=FK_DEGREE_PRINTED,
        computed=_direct_degree,
        status="not-reproducible",
        reason="The minimal polynomial has degree 8 (three linear closure differences, two with constant "
        "coefficients, leave a trigonometric quartic); 16 is Choi et al.'s monomial bound, never attained.",
    ),
    dict(
        source="H4chapter",
        item="Sec. 3.2.2 'only twelve solutions'",
        published=FK_SOLUTIONS_PRINTED,
        computed=_chapter_degree,
        status="reproduced",
        reason="Eq. (30) in lowest terms = lambda_0 factor (degree 4 in T, no real roots, spurious: the common "
        "leading coefficient of the two z-quadratics) x the true degree-8 polynomial (sympy proof in the tests).",
    ),
    dict(
        source="H4chapter",
        item="Sec. 3.2.2 real roots T",
        published=REAL_ROOTS_PRINTED,
        computed=_real_roots,
        status="reproduced",
        reason="The two real roots of the degree-8 polynomial for q = IK(5, -5, -30, pi/6) are 0.26796 and -2.88228.",
    ),
    dict(
        source="H4chapter",
        item="Sec. 3.2.2 assembly modes (x, y, z, theta)",
        published=ASSEMBLY_MODES_PRINTED,
        computed=_assembly_modes,
        status="reproduced",
        reason="Back-substitution and Newton polishing give (5, -5, -30, 0.5236) and (2.998, -7.953, -14.578, -2.4737).",
    ),
]

_MOTION = [
    dict(
        source="H4chapter",
        item="Sec. 3.4 J^-1 at the origin pose",
        published=INVERSE_JACOBIAN_PRINTED,
        computed=lambda: _robot().inverse_jacobian(ORIGIN_POSE).round(12).tolist(),
        status="reproduced-under-convention",
        reason="Columns 1-3 agree; the 4th is (+6, -6, +6, 0) for the counter-clockwise theta of Eq. (12) "
        "(finite differences of the IK), the chapter's (A_iB_i x BC_k).v has the cross product reversed.",
    ),
    dict(
        source="H4chapter",
        item="Sec. 3.4 example: missing 4th joint rate",
        published=QDOT_PRINTED,
        computed=lambda: _robot().joint_velocity(ORIGIN_POSE, _TWIST_CCW).round(12).tolist(),
        status="reproduced-under-convention",
        reason="qdot = J^-1 xdot of the printed twist is (1, -1, 1, 1) with the chapter's clockwise theta "
        "(thetadot = -0.125), i.e. thetadot = +0.125 counter-clockwise: the missing rate is 1.",
    ),
    dict(
        source="H4chapter",
        item="Sec. 3.4 example twist for qdot = (1, -1, 1, 1)",
        published=TWIST_PRINTED,
        computed=lambda: _robot().twist(ORIGIN_POSE, _QDOT).round(12).tolist(),
        status="reproduced-under-convention",
        reason="Solving J^-1 xdot = qdot gives (0.5, -0.25, 0.5, +0.125); the sign of thetadot flips because the "
        "chapter's J^-1 uses a clockwise theta.",
    ),
    dict(
        source="H4chapter",
        item="Eq. (37) quasi-Newton twist (J_0 from the pose (2, -1, -42, 0.1))",
        published=TWIST_PRINTED,
        computed=_quasi_newton_twist,
        status="reproduced-under-convention",
        reason="The iteration of Eq. (37) with an approximate J_0 converges to the same twist as the direct "
        "solve (thetadot sign as in the previous entry).",
    ),
    dict(
        source="H4chapter",
        item="Sec. 3.5 example (q'' = (10, -10, 10, 10) at rest, origin pose): |a|, |theta''|",
        published=ACCELERATION_PRINTED,
        computed=lambda: _acc_summary(_robot().forward_acceleration(ORIGIN_POSE, np.zeros(4), QDDOT_PRINTED)),
        status="not-reproducible",
        reason="The correct relation (q'' = J^-1 x'' at rest) gives x'' = (5, -2.5, 5, 1.25): 7.5 and 1.25; the "
        "published 23 and 2.5 come from the erroneous Eqs. (39)-(41) (see next entry).",
    ),
    dict(
        source="H4chapter",
        item="Sec. 3.5 example evaluated with the printed Eqs. (39)-(41)",
        published=ACCELERATION_PRINTED,
        computed=_chapter_acceleration,
        status="reproduced-under-convention",
        reason="With the chapter's own J_a of Eq. (41) x'' = (5, -10, 20, 2.5): 22.9 m/s^2 and 2.5 rad/s^2, so the "
        "published numbers follow from its misprinted Eq. (39), not from the kinematics.",
    ),
    dict(
        source="H4chapter",
        item="Sec. 3.6.2 condition number at the origin pose",
        published=CONDITION_NUMBER_PRINTED,
        computed=lambda: float(_robot().condition_number(ORIGIN_POSE)),
        status="reproduced",
        reason="2-norm condition number of the raw J^-1 of Eq. (35) (4th column in the chapter's length units) "
        "is 8.559; other norms give 12.06 (Frobenius), 23.25 (1), 11.25 (inf).",
    ),
    dict(
        source="H4chapter",
        item="Sec. 3.6.2 no isotropic pose (min condition number)",
        published="no isotropic pose (kappa > 1)",
        computed=lambda: minimum_condition_number(_robot())[0],
        status="reproduced",
        reason="A multi-start search over (x, y, theta) and the characteristic length finds min kappa = 1.649 > 1 "
        "(numerical search, not a proof).",
    ),
]

_LINES = [
    {
        "source": "H4chapter",
        "item": "Eq. (62): first four columns of J_S rank deficient at x=-9.5812, y=-9.4130, theta=-1.5080",
        "published": 0.0,
        "computed": _arch_rank_ratio_printed,
        "tolerance": 1e-4,
        "status": "reproduced",
        "reason": "sigma_4/sigma_1 of J_S[:, :4] is ~1e-5 at the 4-decimal pose and ~1e-16 after "
                  "projecting onto the set (moves < 4e-5, within the rounding).",
    },
    {
        "source": "H4chapter",
        "item": "Section 4.4 architecture case: closest linear complex axis A",
        "published": ARCHITECTURE_AXIS_PRINTED,
        "computed": lambda: _arch_lcaa().axis,
        "tolerance": 1e-4,
        "status": "reproduced",
        "reason": "M = Omega J_S J_S^T Omega, moments about B, |c| = 1, at the projected pose; the "
                  "-5.29363 vs printed -5.2937 (one unit in the last digit: the chapter's exact pose lies "
                  "elsewhere on the singular curve inside the rounding box); at the rounded pose itself "
                  "the axis reads -5.29399 and the pitch -9.40509.",
    },
    {
        "source": "H4chapter",
        "item": "Section 4.4 architecture case: pitch p = c.cbar/|c|^2",
        "published": ARCHITECTURE_PITCH_PRINTED,
        "computed": lambda: float(_arch_lcaa().pitch),
        "tolerance": 5e-5,
        "status": "reproduced",
        "reason": "pitch is independent of the moment reference point.",
    },
    {
        "source": "H4chapter",
        "item": "Section 4.4 architecture case: sigma = sqrt(lambda/(k-5)) = 0",
        "published": 0.0,
        "computed": lambda: float(_arch_lcaa().sigma),
        "tolerance": 1e-6,
        "status": "reproduced",
        "reason": "k = 6 lines; exactly singular after projection.",
    },
    {
        "source": "H4chapter",
        "item": "Discussion: the architecture singularity satisfies Type I (condition 3c, A1A2 and "
                "A3A4 intersection points superposed)",
        "published": "3c",
        "computed": lambda: _robot().singularities(projected_architecture_pose()).condition,
        "status": "not-reproducible",
        "reason": "With J_S as defined in Eq. (51), lines 1, 2 always meet at C1 and lines 3, 4 at "
                  "C2, |C1C2| = 2h = 12, so the two intersection points can never coincide. The "
                  "rank-deficient configuration is condition 3b (Type II): the pencils at C1 and C2 "
                  "share the line C1C2 (their planes are distinct).",
    },
    {
        "source": "H4chapter",
        "item": "Eq. (63): constraint singularity (S_C1 x S_C2).v = 0 at x=-3.6683, y=3.3709, theta=-2.3905",
        "published": 0.0,
        "computed": lambda: float(_robot().singularities(CONSTRAINT_POSE_PRINTED).constraint),
        "tolerance": 1e-4,
        "status": "reproduced",
        "reason": "residual ~7e-6 at the rounded pose; 0 after projection (moves ~1e-5).",
    },
    {
        "source": "H4chapter",
        "item": "Section 4.4: S_C1 = [0.3599 -0.9330 0]",
        "published": SC1_PRINTED,
        "computed": lambda: _cons_sc()[0],
        "tolerance": 1e-4,
        "status": "reproduced",
        "reason": "S_ni = unit(A_iB_i x u_i), S_C1 = unit((S_n1 x S_n2) x v) with A_iB_i from A_i to B_i.",
    },
    {
        "source": "H4chapter",
        "item": "Section 4.4: S_C2 = -S_C1",
        "published": -SC1_PRINTED,
        "computed": lambda: _cons_sc()[1],
        "tolerance": 1e-4,
        "status": "reproduced",
        "reason": "same cross-product order for chains 3-4.",
    },
    {
        "source": "H4chapter",
        "item": "Section 4.4 constraint case: closest linear complex axis A",
        "published": CONSTRAINT_AXIS_PRINTED,
        "computed": lambda: _cons_lcaa().axis,
        "tolerance": 5e-5,
        "status": "reproduced",
        "reason": "same matrix, frame (B) and normalisation as the architecture case.",
    },
    {
        "source": "H4chapter",
        "item": "Section 4.4 constraint case: pitch",
        "published": CONSTRAINT_PITCH_PRINTED,
        "computed": lambda: float(_cons_lcaa().pitch),
        "tolerance": 5e-5,
        "status": "reproduced",
        "reason": "All six axis coordinates and the pitch agree to the printed 4 decimals at the "
                  "projected pose; at the rounded pose three axis coordinates are off by up to 2e-4.",
    },
    {
        "source": "H4chapter",
        "item": "Section 4.4 constraint case: axis direction perpendicular to S_C1 (a . S_C1 = 0)",
        "published": 0.0,
        "computed": lambda: float(_cons_lcaa().axis[:3] @ _cons_sc()[0]),
        "tolerance": 1e-8,
        "status": "reproduced",
        "reason": "The closest complex's axis is perpendicular to the constraint direction, as the chapter states.",
    },
    {
        "source": "H4chapter",
        "item": "Eq. (60): 'M is the Gramian matrix of J_S' (read as J_S^T J_S): architecture pitch",
        "published": ARCHITECTURE_PITCH_PRINTED,
        "computed": _column_gram_pitch,
        "status": "not-reproducible",
        "reason": "The Gram of the columns, J_S^T J_S, lives in force-coefficient space and does not "
                  "give the printed numbers; Eq. (60) itself defines M = Omega J_S J_S^T Omega.",
    },
    {
        "source": "H4chapter",
        "item": "Frame of the LCAA axis: moments about the world origin (z = 0) instead of B",
        "published": ARCHITECTURE_AXIS_PRINTED,
        "computed": _origin_frame_axis,
        "status": "not-reproducible",
        "reason": "With moments about O the axis moment becomes ~(-14.71, 9.25, 0); the printed "
                  "axis is in the nacelle frame at B (any z: J_S about B does not depend on z).",
    },
    {
        "source": "H4chapter",
        "item": "Figs. 21-22 window x in [-10.1,-9.1], y in [-9.9,-8.9], theta=-1.5080: fraction "
                "of the window reachable (branch +1)",
        "published": 1.0,
        "computed": _map_reachable_fraction,
        "status": "not-reproducible",
        "reason": "Only ~40% of the window is reachable: chains 3/4 (rods nearly horizontal at the "
                  "singular pose, cos theta_3 ~ 0.02) have a negative Eq. (11) discriminant there; "
                  "the figures cannot show real sigma over the whole square.",
    },
    {
        "source": "H4chapter",
        "item": "Section 4.4 after Fig. 22: in the neighbourhood 'the manipulator is no longer in a "
                "singular position' (sigma > 0 off the singular pose)",
        "published": "sigma > 0",
        "computed": _map_min_sigma_off_point,
        "status": "not-reproducible",
        "reason": "sigma vanishes on the whole det J_S = 0 curve (the Type-II / 4x4-Jacobian "
                  "singularity locus) that crosses the window, not only at the rank-deficient "
                  "point; e.g. on the line x = -9.2 the locus is crossed at y = -9.484, 0.39 from "
                  "the Eq. (62) pose, with sigma ~ 1e-14 (computed: a dict with that point).",
    },
]

#: Every checked statement of the chapter.
REPRODUCTIONS = _ACCURACY + _ARCHITECTURE + _FK + _MOTION + _LINES

__all__ = [
    "EQ33_POSE", "EQ33_POSE_PRINTED", "EQ33_Q_PRINTED", "U_PRINTED", "SECOND_POSE_PRINTED",
    "ASSEMBLY_MODES_PRINTED", "REAL_ROOTS_PRINTED", "FK_DEGREE_PRINTED", "FK_SOLUTIONS_PRINTED",
    "MOBILITY_PRINTED", "ORIGIN_POSE", "INVERSE_JACOBIAN_PRINTED", "QDOT_PRINTED", "TWIST_PRINTED",
    "EQ37_J0_POSE", "QDDOT_PRINTED", "ACCELERATION_PRINTED", "CONDITION_NUMBER_PRINTED",
    "ARCHITECTURE_POSE_PRINTED", "CONSTRAINT_POSE_PRINTED", "CONSTRAINT_POSE_63", "ARCHITECTURE_AXIS_PRINTED",
    "ARCHITECTURE_PITCH_PRINTED", "CONSTRAINT_AXIS_PRINTED", "CONSTRAINT_PITCH_PRINTED", "SC1_PRINTED",
    "MAP_X", "MAP_Y", "MAP_THETA", "chapter_acceleration_matrix", "minimum_condition_number",
    "projected_architecture_pose", "projected_constraint_pose", "REPRODUCTIONS",
]
