"""Tests of the H4 architecture / physical-workspace reference (reference.h4_architecture).

Reference values come from the chapter (equation numbers cited), known mechanisms, closed
forms, brute-force sampling, finite differences or an independent oracle (the velocity-
constraint rank of the explicit rod model, scipy's least squares), never from the code
under test.
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.optimize import least_squares

from parakin import papers
from reference import h4_architecture as H
from reference.kinematics import h4_ball_joints, h4_ik

SET = settings(max_examples=40, deadline=None)
CH = H.chapter_params()
QZ = 42.0


def brute_segment_distance(p1, q1, p2, q2, n=401):
    s = np.linspace(0.0, 1.0, n)
    a = p1 + s[:, None] * (q1 - p1)
    b = p2 + s[:, None] * (q2 - p2)
    return np.min(np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1))


def brute_parallelogram_distance(o1, e1, f1, o2, e2, f2, n=61):
    s = np.linspace(0.0, 1.0, n)
    g = np.stack(np.meshgrid(s, s, indexing="ij"), -1).reshape(-1, 2)
    a = o1 + g[:, :1] * e1 + g[:, 1:] * f1
    b = o2 + g[:, :1] * e2 + g[:, 1:] * f2
    return np.min(np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1))


# ------------------------------------------------------------------ Eq. (1) mobility


def test_mobility_chapter_design_eq1():
    # section 2.1.2: 4 x 5 (P-U-U) + 2 (R joints) = 22 = 4 + 6 x 3, so m = 4, L = 3
    r = H.h4_mobility(("P-U-U",) * 4, "articulated")
    assert (r.mobility, r.dof_sum, r.loops) == (4, 22, 3)
    assert r.terms["chain1 P-U-U"] == 5 and r.terms["platform joints R-R"] == 2


@pytest.mark.parametrize(
    "chains,nacelle,expected",
    [
        (("P-(S-S)2",) * 4, "articulated", 4),  # Fig. 10, with 8 idle rod spins
        (("P-(U-S)2",) * 4, "articulated", 4),  # Fig. 3(b)
        (("R-U-U",) * 4, "articulated", 4),  # Fig. 6(b), rotary actuators
        (("P-U-U", "P-U-U", "P-U-S", "P-U-S"), "rigid", 4),  # Fig. 7(a)
        (("P-(U-S)2", "P-(U-S)2", "P-U-S", "P-U-S"), "rigid", 4),  # Fig. 7(b)
        (("R-(S-S)2",) * 3, "rigid", 3),  # Clavel's Delta (known 3 DOF)
        (("P-U-U",) * 3, "rigid", 3),  # linear Delta / 3-PUU translational (known 3)
        (("U-P-S",) * 6, "rigid", 6),  # Gough-Stewart (known 6)
    ],
)
def test_mobility_known_mechanisms(chains, nacelle, expected):
    assert H.h4_mobility(chains, nacelle).mobility == expected


def test_parse_chain_and_idle():
    g = H.parse_chain("P-(S-S)2")
    assert g.joints == ("P", "S", "S", "S", "S") and g.n_bodies == 3 and g.idle == 2
    g = H.parse_chain("P-U-S")
    assert g.n_bodies == 2 and g.idle == 0 and g.dof_sum == 6
    # the chapter's quasi-equivalence: P-(U-S)2 and P-U-U both give the tip 5 DOF
    assert H.parse_chain("P-(U-S)2").connectivity == H.parse_chain("P-U-U").connectivity == 5
    with pytest.raises(ValueError):
        H.parse_chain("P-X-U")
    # planar four-bar with lambda = 3: 4 bodies, 4 R joints -> 1
    assert H.grubler_kutzbach(4, [1, 1, 1, 1], lam=3).mobility == 1


# ------------------------------------------------------------------ presets / IK


def test_chapter_u_rule_reproduces_printed_u():
    # section 3.2.2 prints u = [(-1,1,0), (1,1,0), (1,0,0), (0,-1,0)]
    u = H.default_u(CH.rail_origins, h4_ball_joints(6, 6, CH.home_pose))
    printed = np.array([[-1, 1, 0], [1, 1, 0], [1, 0, 0], [0, -1, 0]], float)
    printed /= np.linalg.norm(printed, axis=1)[:, None]
    np.testing.assert_allclose(u, printed, atol=1e-15)


def test_ik_matches_eq33_and_existing_reference():
    q = H.ik(CH, H.CHAPTER_POSE_33)
    np.testing.assert_allclose(q, [13.021, -7.488, 9.679, 15.770], atol=6e-4)  # Eq. (33)
    np.testing.assert_allclose(H.ik(CH, CH.home_pose), 0.0, atol=1e-12)  # origin pose gives q = 0
    ref = h4_ik(6, 6, CH.rail_origins, CH.rail_dirs, CH.rod_lengths, H.CHAPTER_POSE_33)
    np.testing.assert_allclose(q, ref, rtol=1e-14)


pose_st = st.tuples(st.floats(-15, 15), st.floats(-15, 15), st.floats(-55, -25), st.floats(-1.2, 1.2)).map(np.array)


@SET
@given(pose=pose_st, tilt=st.floats(0, 35), branch=st.sampled_from([1.0, -1.0]))
def test_general_rail_ik_satisfies_closure(pose, tilt, branch):
    # Eq. (11) with arbitrary z_i must satisfy Eq. (9)/(13): |P_i + q_i z_i - B_i| = M_i
    p = H.inclined_rails_params(tilt)
    q = H.ik(p, pose, branch=np.full(4, branch))
    B = h4_ball_joints(6, 6, pose)
    if np.all(np.isfinite(q)):
        L = np.linalg.norm(p.rail_origins + q[:, None] * p.rail_dirs - B, axis=1)
        np.testing.assert_allclose(L, p.rod_lengths, rtol=1e-10)


def test_rigid_nacelle_ball_joints_match_eq12_at_theta0():
    r = H.rigid_asymmetric_params()
    pose = np.array([3.0, -2.0, -35.0, 0.0])
    np.testing.assert_allclose(H.ball_joints(r, pose), h4_ball_joints(6, 6, pose), atol=1e-12)
    pose[3] = 0.4  # rigid: all four points turn about B (distances to B preserved, pattern rotated)
    b = H.ball_joints(r, pose) - pose[:3]
    np.testing.assert_allclose(np.linalg.norm(b, axis=1), np.sqrt(72.0), rtol=1e-12)
    np.testing.assert_allclose(np.arctan2(b[2, 1], b[2, 0]), np.pi / 4 + 0.4, atol=1e-12)


# ------------------------------------------------------------------ Eqs. (2)-(6), (57)


def _w_from_scratch(p, pose):
    q = h4_ik(p.h, p.d, p.rail_origins, p.rail_dirs, p.rod_lengths, pose)
    AB = h4_ball_joints(p.h, p.d, pose) - (p.rail_origins + q[:, None] * p.rail_dirs)
    return np.cross(AB, p.u)


@SET
@given(pose=pose_st)
def test_eq4_eq5_identity(pose):
    # Eq. (4): [(w1 x w2) x v] x [(w3 x w4) x v] = alpha v, and Eq. (5) is alpha's value
    w = _w_from_scratch(CH, pose)
    v = np.array([0, 0, 1.0])
    lhs = np.cross(np.cross(np.cross(w[0], w[1]), v), np.cross(np.cross(w[2], w[3]), v))
    c = H.architecture_conditions(CH, pose)
    scale = np.linalg.norm(np.cross(w[0], w[1])) * np.linalg.norm(np.cross(w[2], w[3]))
    np.testing.assert_allclose(lhs, c.eq5_value * v, atol=1e-9 * scale)
    # the chapter's intermediate line writes (w3 x w4).[(w1 x w2) x v] = -[...].v = alpha:
    # that expression is -alpha (a sign slip of the chapter, harmless for "!= 0")
    mid = np.cross(w[2], w[3]) @ np.cross(np.cross(w[0], w[1]), v)
    np.testing.assert_allclose(mid, -c.eq5_value, atol=1e-9 * scale)


def test_eq63_constraint_singularity_reproduced():
    # section 4.4, Eq. (63): x = -3.6683, y = 3.3709, theta = -2.3905, S_C1 = -S_C2 = (0.3599, -0.9330, 0)
    for z in (-50.0, -42.0, -30.0):  # "z is independent of the singularities"
        c = H.architecture_conditions(CH, np.array([-3.6683, 3.3709, z, -2.3905]))
        np.testing.assert_allclose(c.S_C1, [0.3599, -0.9330, 0.0], atol=6e-5)
        np.testing.assert_allclose(c.S_C2, [-0.3599, 0.9330, 0.0], atol=6e-5)
        assert abs(c.sc_sine) < 1e-4  # Eq. (57) fails: S_C1 x S_C2 = 0
    # contrast: a regular pose is far from it
    assert abs(H.architecture_conditions(CH, H.CHAPTER_POSE_33).sc_sine) > 0.5


def test_eq63_oracle_nearly_singular():
    # independent oracle: the rod model's velocity constraints nearly lose rank at Eq. (63)
    sv63 = H.instantaneous_mobility(CH, np.array([-3.6683, 3.3709, -42.0, -2.3905]))[2]
    sv33 = H.instantaneous_mobility(CH, H.CHAPTER_POSE_33)[2]
    assert sv63[-1] / sv63[0] < 1e-5 < sv33[-1] / sv33[0]


@settings(max_examples=25, deadline=None)
@given(pose=pose_st)
def test_conditions_agree_with_velocity_oracle_chapter(pose):
    c = H.architecture_conditions(CH, pose)
    if not c.reachable:
        return
    free, locked, sv = H.instantaneous_mobility(CH, pose)
    if c.ok and abs(c.sc_sine) > 1e-3:
        assert free == 4  # 3 translations + 1 rotation (Eq. 1 count realised)


@settings(max_examples=20, deadline=None)
@given(z=st.floats(-55, -30), th=st.floats(-np.pi, np.pi))
def test_symmetric_arrangement_internal_singularity_on_axis(z, th):
    # section 2.2: the 90 deg arrangement has internal singularities. On the central axis
    # x = y = 0 the half-turn symmetry maps chains 1,2 onto 3,4 and w3 x w4 = Rz(pi)(w1 x w2),
    # so Eq. (5) fails for every z and theta; the rod model gains a 5th DOF there.
    s = H.symmetric_params()
    pose = np.array([0.0, 0.0, z, th])
    c = H.architecture_conditions(s, pose)
    if not c.reachable:
        return
    assert not c.rotation_ok and abs(c.eq5_normalized) < 1e-9
    assert H.instantaneous_mobility(s, pose)[0] == 5
    # the chapter's non-symmetric arrangement is regular at the same pose
    cc = H.architecture_conditions(CH, pose)
    if cc.reachable:
        assert H.instantaneous_mobility(CH, pose)[0] == 4 or abs(cc.sc_sine) < 1e-3


def test_symmetric_plane_theta0_y0():
    s = H.symmetric_params()
    xs = np.linspace(-10, 10, 5)
    poses = np.array([[x, 0.0, -40.0, 0.0] for x in xs])
    c = H.architecture_conditions(s, poses)
    assert not np.any(c.rotation_ok)
    assert all(H.instantaneous_mobility(s, p)[0] == 5 for p in poses)
    # off that plane it is regular
    p = np.array([4.0, 3.0, -40.0, 0.3])
    assert H.architecture_conditions(s, p).ok and H.instantaneous_mobility(s, p)[0] == 4


def test_eq6_failure_implies_eq5_failure_and_extra_dof():
    # u1, u2 parallel to the plan views of the rods make w1, w2 horizontal, so
    # w1 x w2 is collinear with v: Eq. (6) fails, Eq. (5) then fails too, and the
    # lateral bar B1B2 can turn about v (rod model: 5 DOFs)
    u = CH.u.copy()
    u[0] = [1.0, 1.0, 0.0]
    u[1] = [1.0, -1.0, 0.0]
    p = replace(CH, u=u)
    c = H.architecture_conditions(p, p.home_pose)
    assert not c.translation_ok_12 and c.translation_ok_34 and not c.rotation_ok
    assert abs(c.eq5_value) < 1e-6 * np.linalg.norm(c.w12) * np.linalg.norm(c.w34) + 1e-9
    assert H.instantaneous_mobility(p, p.home_pose)[0] == 5


@SET
@given(pose=pose_st, dz=st.floats(-10, 10))
def test_conditions_invariant_under_translation_along_rails(pose, dz):
    # rails along +z: B_i and q_i both shift by dz, A_iB_i and w_i are unchanged
    c0 = H.architecture_conditions(CH, pose)
    c1 = H.architecture_conditions(CH, pose + [0, 0, dz, 0])
    if c0.reachable and c1.reachable:
        np.testing.assert_allclose(c1.w, c0.w, atol=1e-9)
        np.testing.assert_allclose(c1.eq5_value, c0.eq5_value, rtol=1e-9, atol=1e-6)
        assert c1.ok == c0.ok


@SET
@given(pose=pose_st, t=st.floats(-8, 8))
def test_conditions_invariant_along_common_inclined_rail_direction(pose, t):
    zc = np.array([np.sin(0.3), 0.0, np.cos(0.3)])
    p = replace(CH, rail_dirs=np.tile(zc, (4, 1)))
    c0 = H.architecture_conditions(p, pose)
    c1 = H.architecture_conditions(p, pose + np.r_[t * zc, 0.0])
    if c0.reachable and c1.reachable:
        np.testing.assert_allclose(c1.AB, c0.AB, atol=1e-9)
        np.testing.assert_allclose(c1.sc_sine, c0.sc_sine, atol=1e-9)


def test_conditions_not_invariant_under_horizontal_translation():
    c0 = H.architecture_conditions(CH, H.CHAPTER_POSE_33)
    c1 = H.architecture_conditions(CH, H.CHAPTER_POSE_33 + [4.0, 0, 0, 0])
    assert abs(c1.eq5_normalized - c0.eq5_normalized) > 1e-3


def test_rigid_asymmetric_beta_and_oracle():
    # section 2.1.3: (A1B1 x u1) x (A2B2 x u1) = beta u1
    r = H.rigid_asymmetric_params()
    c = H.architecture_conditions(r, r.home_pose)
    a, b, u1 = c.AB[0], c.AB[1], r.u[0]
    np.testing.assert_allclose(np.cross(np.cross(a, u1), np.cross(b, u1)), c.beta * u1, atol=1e-9)
    assert c.ok and H.instantaneous_mobility(r, r.home_pose)[0] == 4
    # the chapter's "beta != 0 as long as A1B1 != A2B2" is too weak: coplanar rods give 0
    assert list(H.VALUES.values())[-1]() == 0.0


def test_batched_conditions_equal_single():
    rng = np.random.default_rng(3)
    P = np.column_stack([rng.uniform(-10, 10, 7), rng.uniform(-10, 10, 7), rng.uniform(-50, -30, 7),
                         rng.uniform(-1, 1, 7)])
    cb = H.architecture_conditions(CH, P)
    for k in range(7):
        c = H.architecture_conditions(CH, P[k])
        np.testing.assert_allclose(cb.sc_sine[k], c.sc_sine, rtol=1e-12)
        assert cb.ok[k] == c.ok


# ------------------------------------------------------------------ closure / second FK solution


def test_second_solution_reproduces_printed_pose():
    pose2, q = H.second_solution()
    # section 3.2.2: x = 3, y = -7.95, z = -14.58, theta = -2.47, T = -2.882
    np.testing.assert_allclose(pose2, [3.0, -7.95, -14.58, -2.47], atol=5.1e-3)
    assert abs(np.tan(pose2[3] / 2) - (-2.882)) < 5e-4
    # independent oracle: scipy least squares on Eq. (14)
    def res(x):
        B = h4_ball_joints(6, 6, x)
        return np.sum((B - (CH.rail_origins + q[:, None] * CH.rail_dirs)) ** 2, axis=1) - CH.rod_lengths**2
    sol = least_squares(res, [3.0, -7.95, -14.58, -2.47], xtol=1e-14, ftol=1e-14, gtol=1e-14)
    np.testing.assert_allclose(pose2, sol.x, atol=1e-8)
    # and it is a genuinely different assembly mode with the same q (branch +1)
    np.testing.assert_allclose(H.ik(CH, pose2), q, atol=1e-8)


def test_solve_closure_recovers_eq33_pose():
    q = H.ik(CH, H.CHAPTER_POSE_33)
    pose, r, conv = H.solve_closure(CH, q, H.CHAPTER_POSE_33 + [0.5, -0.5, 1.0, 0.1])
    assert conv
    np.testing.assert_allclose(pose, H.CHAPTER_POSE_33, atol=1e-9)


# ------------------------------------------------------------------ segment distance


vec = st.tuples(*[st.floats(-10, 10)] * 3).map(np.array)


@settings(max_examples=120, deadline=None)
@given(p1=vec, q1=vec, p2=vec, q2=vec, mode=st.sampled_from(["general", "parallel", "point1", "point2", "collinear"]))
def test_segment_distance_vs_brute_force(p1, q1, p2, q2, mode):
    if mode == "parallel":
        q2 = p2 + 0.7 * (q1 - p1)
    elif mode == "point1":
        q1 = p1.copy()
    elif mode == "point2":
        q2 = p2.copy()
    elif mode == "collinear":
        d = q1 - p1
        p2, q2 = p1 + 0.4 * d, p1 + 1.7 * d
    r = H.segment_distance(p1, q1, p2, q2)
    n = 301
    bf = brute_segment_distance(p1, q1, p2, q2, n)
    bound = (np.linalg.norm(q1 - p1) + np.linalg.norm(q2 - p2)) / (2 * (n - 1))
    assert r.distance <= bf + 1e-9
    assert bf <= r.distance + bound + 1e-9
    # returned points lie on the segments and realise the distance
    np.testing.assert_allclose(r.c1, p1 + r.s * (q1 - p1), atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(r.c1 - r.c2), r.distance, atol=1e-9)
    assert 0 <= r.s <= 1 and 0 <= r.t <= 1


def test_segment_distance_known_values():
    # skew perpendicular lines 3 apart, crossing inside both segments
    d = H.segment_distance([-1, 0, 0], [1, 0, 0], [0, -1, 3], [0, 1, 3]).distance
    assert d == pytest.approx(3.0, abs=1e-14)
    # parallel, overlapping: distance = separation
    d = H.segment_distance([0, 0, 0], [4, 0, 0], [1, 2, 0], [6, 2, 0]).distance
    assert d == pytest.approx(2.0, abs=1e-14)
    # parallel, disjoint end-to-end: endpoint distance
    d = H.segment_distance([0, 0, 0], [1, 0, 0], [3, 1, 0], [5, 1, 0]).distance
    assert d == pytest.approx(np.sqrt(5.0), abs=1e-14)
    # batched broadcasting
    r = H.segment_distance(np.zeros((5, 3)), np.tile([1.0, 0, 0], (5, 1)), [[0, 1, 0]], [[1, 1, 0]])
    np.testing.assert_allclose(r.distance, 1.0)


def test_segment_parallelogram_known_cases():
    o, e1, e2 = np.zeros(3), np.array([2.0, 0, 0]), np.array([0.5, 1.0, 0])
    hit, a, b, t = H.segment_parallelogram_hits([1.25, 0.5, -1], [1.25, 0.5, 3], o, e1, e2)
    assert hit and (a, b, t) == pytest.approx((0.5, 0.5, 0.25))
    assert not H.segment_parallelogram_hits([1.25, 0.5, 0.5], [1.25, 0.5, 3], o, e1, e2)[0]  # stops short
    assert not H.segment_parallelogram_hits([0.2, 0.9, -1], [0.2, 0.9, 1], o, e1, e2)[0]  # outside the slanted side
    assert not H.segment_parallelogram_hits([0, 0, 1], [3, 0, 1], o, e1, e2)[0]  # parallel to the plane


@settings(max_examples=40, deadline=None)
@given(p=vec, q=vec, o=vec, e1=vec, e2=vec)
def test_segment_parallelogram_hit_consistent_with_sampling(p, q, o, e1, e2):
    hit, a, b, t = H.segment_parallelogram_hits(p, q, o, e1, e2)
    s = np.linspace(0, 1, 201)
    seg = p + s[:, None] * (q - p)
    g = np.stack(np.meshgrid(s[::5], s[::5], indexing="ij"), -1).reshape(-1, 2)
    quad = o + g[:, :1] * e1 + g[:, 1:] * e2
    bf = np.min(np.linalg.norm(seg[:, None] - quad[None], axis=-1))
    bound = np.linalg.norm(q - p) / 400 + (np.linalg.norm(e1) + np.linalg.norm(e2)) / 80 + 1e-9
    if hit:
        assert bf <= bound
        np.testing.assert_allclose(o + a * e1 + b * e2, p + t * (q - p), atol=1e-7 * (1 + np.abs(o).max()))


@settings(max_examples=30, deadline=None)
@given(o1=vec, e1=vec, f1=vec, o2=vec, e2=vec, f2=vec)
def test_parallelogram_distance_vs_brute_force(o1, e1, f1, o2, e2, f2):
    d, cross = H.parallelogram_distance(o1, e1, f1, o2, e2, f2)
    n = 31
    bf = brute_parallelogram_distance(o1, e1, f1, o2, e2, f2, n)
    bound = sum(np.linalg.norm(x) for x in (e1, f1, e2, f2)) / (2 * (n - 1)) + 1e-9
    assert d <= bf + 1e-9
    assert bf <= d + bound


# ------------------------------------------------------------------ limits


def test_rod_segments_form_parallelograms():
    L = H.H4Limits()
    rods = H.rod_segments(CH, H.CHAPTER_POSE_33, L.pair_spacing)
    for i in range(4):
        v0 = rods[i, 0, 1] - rods[i, 0, 0]
        v1 = rods[i, 1, 1] - rods[i, 1, 0]
        np.testing.assert_allclose(v0, v1, atol=1e-12)  # A_i1B_i1 = A_i2B_i2
        assert np.linalg.norm(v0) == pytest.approx(CH.rod_lengths[i], rel=1e-12)  # |A_iB_i| = M_i
        assert np.linalg.norm(rods[i, 1, 0] - rods[i, 0, 0]) == pytest.approx(6.0)  # spacing along u_i


def test_check_limits_home_and_cone_angles():
    L = H.H4Limits()
    c = H.check_limits(CH, L, CH.home_pose)
    assert c.ok and c.failed() == []
    np.testing.assert_allclose(c.cone_A, 0.0, atol=1e-7)  # sockets centred at home
    np.testing.assert_allclose(c.stroke_margin, 40.0)
    # at the Eq. 33 pose the cone angle equals the angle between the rod and its home direction
    c = H.check_limits(CH, L, H.CHAPTER_POSE_33)
    q = h4_ik(6, 6, CH.rail_origins, CH.rail_dirs, CH.rod_lengths, H.CHAPTER_POSE_33)
    ab = h4_ball_joints(6, 6, H.CHAPTER_POSE_33) - (CH.rail_origins + q[:, None] * CH.rail_dirs)
    ab0 = h4_ball_joints(6, 6, CH.home_pose) - CH.rail_origins
    ang = np.arccos(np.sum(ab * ab0, 1) / np.linalg.norm(ab, axis=1) / np.linalg.norm(ab0, axis=1))
    np.testing.assert_allclose(c.cone_A, ang, atol=1e-12)
    np.testing.assert_allclose(c.cone_B, ang, atol=1e-12)  # lateral bars translate: same at both ends
    # stroke violation is detected
    tight = replace(L, q_max=np.full(4, 10.0))
    ct = H.check_limits(CH, tight, H.CHAPTER_POSE_33)
    assert not ct.stroke_ok and "stroke_ok" in ct.failed()
    np.testing.assert_allclose(ct.stroke_margin, np.minimum(q + 40, 10 - q), atol=1e-9)


def test_lateral_bar_distance_closed_form():
    # flat nacelle: lateral bars are parallel to y, 2h|cos theta| apart (when overlapping in y)
    L = H.H4Limits()
    for th in (0.0, 0.5, 1.2, -2.0):
        c = H.check_limits(CH, L, np.array([0.0, 0.0, -40.0, th]))
        assert c.nacelle_self_min == pytest.approx(12 * abs(np.cos(th)), abs=1e-9)
    assert not H.check_limits(CH, L, np.array([0.0, 0.0, -40.0, np.pi / 2 - 0.05])).nacelle_self_ok


def test_check_limits_min_distances_vs_brute_force_at_second_pose():
    L = H.H4Limits()
    pose2, q = H.second_solution()
    c = H.check_limits(CH, L, pose2, q=q)
    rods = H.rod_segments(CH, pose2, L.pair_spacing, q=q)
    bf = min(brute_segment_distance(rods[i, a, 0], rods[i, a, 1], rods[j, b, 0], rods[j, b, 1], 301)
             for i, j in itertools.combinations(range(4), 2) for a in range(2) for b in range(2))
    assert c.rod_rod_min <= bf + 1e-9 and bf <= c.rod_rod_min + 2 * 73 / 600
    # parallelograms of chains 1 and 4 cross: independent check by sign changes of the
    # plane distance along the edges of one parallelogram, located inside the other
    assert c.parallelogram_crossing[0, 3] and c.parallelogram_min == 0.0

    def quad(i):
        return rods[i, 0, 0], rods[i, 0, 1] - rods[i, 0, 0], rods[i, 1, 0] - rods[i, 0, 0]

    def pierces(edge_quad, face_quad):
        o, e, f = face_quad
        nrm = np.cross(e, f)
        oo, ee, ff = edge_quad
        found = False
        for p0, p1 in ((oo, oo + ee), (oo + ff, oo + ee + ff), (oo, oo + ff), (oo + ee, oo + ee + ff)):
            t = np.linspace(0, 1, 2001)
            pts = p0 + t[:, None] * (p1 - p0)
            sd = (pts - o) @ nrm
            for k in np.nonzero(np.sign(sd[1:]) != np.sign(sd[:-1]))[0]:
                ab = np.linalg.lstsq(np.column_stack([e, f]), pts[k] - o, rcond=None)[0]
                found |= bool(np.all(ab > -1e-3) and np.all(ab < 1 + 1e-3))
        return found

    assert pierces(quad(3), quad(0)) or pierces(quad(0), quad(3))
    # and no other pair crosses
    for i, j in itertools.combinations(range(4), 2):
        if (i, j) != (0, 3):
            assert not (pierces(quad(i), quad(j)) or pierces(quad(j), quad(i)))
            assert not c.parallelogram_crossing[i, j]


def test_second_solution_interference_finding():
    # section 3.2.2: the second assembly mode "cannot be realized in practice because of
    # the mutual interference of the parallelograms" (Fig. 11)
    r = H.second_solution_interference()
    assert r["check1"].ok  # the expected pose respects every default limit
    assert not r["check2"].parallelogram_ok and r["check2"].failed() == ["parallelogram_ok"]
    crossing = [(i + 1, j + 1) for i, j in itertools.combinations(range(4), 2)
                if r["check2"].parallelogram_crossing[i, j]]
    assert crossing == [(1, 4)]
    sweep = {row["spacing"]: row for row in r["sweep"]}
    for row in r["sweep"]:
        assert row["pose1"]["crossing"] == []  # never at the first pose
    # spacing 0 = rod-pair centre lines: chains 1 and 4 pass ~2.47 apart (brute force below)
    assert sweep[0.0]["pose2"]["rod_rod_pair"] == (1, 4)
    pose2, q = r["pose2"], r["q"]
    A = CH.rail_origins + q[:, None] * CH.rail_dirs
    B = h4_ball_joints(6, 6, pose2)
    bf = brute_segment_distance(A[0], B[0], A[3], B[3], 1601)
    assert sweep[0.0]["pose2"]["rod_rod_min"] == pytest.approx(bf, abs=0.05)
    assert sweep[6.0]["pose2"]["crossing"] == [(1, 4)] and sweep[2.0]["pose2"]["crossing"] == []


def test_batched_limits_equal_single():
    rng = np.random.default_rng(5)
    P = np.column_stack([rng.uniform(-15, 15, 6), rng.uniform(-15, 15, 6), rng.uniform(-50, -20, 6),
                         rng.uniform(-2.5, 2.5, 6)])
    L = H.H4Limits()
    cb = H.check_limits(CH, L, P)
    for k in range(6):
        c = H.check_limits(CH, L, P[k])
        for f in ("rod_rod_min", "parallelogram_min", "rod_rail_min", "rod_nacelle_min", "nacelle_self_min"):
            np.testing.assert_allclose(getattr(cb, f)[k], getattr(c, f), rtol=1e-12)
        assert cb.ok[k] == c.ok


# ------------------------------------------------------------------ workspace


def _single_chain_robot(M=10.0):
    # four coincident chains on one vertical rail through the origin, point nacelle:
    # reachable set of B for stroke [0, D] is {rho <= M, z + sqrt(M^2 - rho^2) in [0, D]},
    # volume pi M^2 D by Cavalieri (each vertical line meets it in a length-D interval)
    return replace(CH, h=0.0, d=0.0, rail_origins=np.zeros((4, 3)), rod_lengths=np.full(4, M),
                   home_pose=np.array([0.0, 0.0, -M, 0.0]))


def _only(limits, **on):
    off = {k: False for k in ("check_stroke", "check_cone", "check_rod_rod", "check_parallelograms",
                              "check_rod_rail", "check_rod_nacelle", "check_nacelle_self")}
    off.update(on)
    return replace(limits, **off)


def test_workspace_volume_known_solution_stroke():
    p = _single_chain_robot()
    L = _only(H.H4Limits(q_min=0.0, q_max=10.0), check_stroke=True)
    xs = np.arange(-10.25, 10.3, 0.5)
    zs = np.arange(-19.9, 10.2, 0.5)
    W = H.workspace_grid(p, L, xs, xs, zs, [0.0])
    assert W.volume[0] == pytest.approx(np.pi * 100 * 10, rel=0.03)
    assert W.volume[0] == W.reachable.sum() * 0.125


def test_workspace_volume_known_solution_cone():
    # vertical mounts, cone half-angle 30 deg: rho <= M sin 30 -> volume pi (M/2)^2 D
    p = _single_chain_robot()
    L = _only(H.H4Limits(q_min=0.0, q_max=10.0, cone_max=np.radians(30), normal_A=np.tile([0, 0, -1.0], (4, 1)),
                         normal_B=np.tile([0, 0, 1.0], (4, 1))), check_stroke=True, check_cone=True)
    xs = np.arange(-6.1, 6.2, 0.4)
    zs = np.arange(-19.9, 10.2, 0.4)
    W = H.workspace_grid(p, L, xs, xs, zs, [0.0])
    assert W.volume[0] == pytest.approx(np.pi * 25 * 10, rel=0.04)


@pytest.fixture(scope="module")
def chapter_ws():
    xs = np.linspace(-30, 30, 11)
    zs = np.linspace(-70, -10, 11)
    th = [0.0, np.pi / 4, -np.pi / 2.5]
    return H.workspace_grid(CH, H.H4Limits(), xs, xs, zs, th)


def test_workspace_reported_poses_respect_limits(chapter_ws):
    W = chapter_ws
    idx = np.argwhere(W.reachable)
    assert 50 < len(idx) < W.reachable.size
    rng = np.random.default_rng(11)
    L = H.H4Limits()
    for k in rng.choice(len(idx), 25, replace=False):
        t, i, j, m = idx[k]
        pose = np.array([W.xs[i], W.ys[j], W.zs[m], W.thetas[t]])
        # independent re-check: IK of kinematics.py, closure, stroke, cone, sampled distances
        q = h4_ik(6, 6, CH.rail_origins, CH.rail_dirs, CH.rod_lengths, pose)
        assert np.all(np.isfinite(q)) and np.all(q >= -40) and np.all(q <= 40)
        A = CH.rail_origins + q[:, None] * CH.rail_dirs
        B = h4_ball_joints(6, 6, pose)
        np.testing.assert_allclose(np.linalg.norm(B - A, axis=1), CH.rod_lengths, rtol=1e-10)
        ab0 = h4_ball_joints(6, 6, CH.home_pose) - CH.rail_origins
        ang = np.arccos(np.sum((B - A) * ab0, 1) / CH.rod_lengths / np.linalg.norm(ab0, axis=1))
        assert np.all(ang <= np.radians(40) + 1e-12)
        rods = H.rod_segments(CH, pose, L.pair_spacing)
        for a, b in itertools.combinations(range(4), 2):
            for ra in range(2):
                for rb in range(2):
                    assert brute_segment_distance(rods[a, ra, 0], rods[a, ra, 1], rods[b, rb, 0], rods[b, rb, 1],
                                                  101) >= L.rod_diameter
        for a in range(4):
            for b in range(4):
                if a != b:
                    for ra in range(2):
                        assert brute_segment_distance(rods[a, ra, 0], rods[a, ra, 1], CH.rail_origins[b] + [0, 0, -40],
                                                      CH.rail_origins[b] + [0, 0, 40], 101) >= 2.0
        assert 12 * abs(np.cos(pose[3])) >= 2.0  # lateral bars apart


def test_workspace_volume_is_count_times_voxel(chapter_ws):
    W = chapter_ws
    vox = 6.0 * 6.0 * 6.0
    assert W.voxel_volume == pytest.approx(vox)
    np.testing.assert_allclose(W.volume, W.reachable.reshape(3, -1).sum(1) * vox)
    assert W.volume_all <= W.volume.min() <= W.volume.max() <= W.volume_any
    # theta = 0 reaches more than the strongly turned nacelle (cone and stroke bite)
    assert W.volume[0] > W.volume[2]


def test_workspace_with_conditions_symmetric_excludes_axis():
    s = H.symmetric_params()
    xs = np.linspace(-8, 8, 5)  # contains x = y = 0
    zs = np.linspace(-50, -30, 3)
    W = H.workspace_grid(s, H.H4Limits(), xs, xs, zs, [0.3], require_conditions=True, condition_tol=1e-6)
    assert not np.any(W.reachable[0, 2, 2, :])  # the central axis is singular (Eq. 5 fails)
    assert W.reachable[0, 1, 3, 1] and W.failures["conditions_ok"] >= 3


# ------------------------------------------------------------------ reproductions list


def test_reproductions_structure_and_values():
    assert len(H.VALUES) >= 6
    for item, fn in H.VALUES.items():
        e = papers.entry(item)
        assert e["source"] == "H4chapter" and e["status"] in papers.STATUSES
        fn()  # callable without arguments

    def find(key):
        (item,) = [k for k in H.VALUES if key in k]
        return {"published": papers.entry(item)["published"], "computed": H.VALUES[item]}

    assert find("Eq. (1)")["computed"]() == {"mobility": 4, "dof_sum": 22, "loops": 3}
    r = find("rod-pair vectors")
    pub = np.array(r["published"])
    np.testing.assert_allclose(r["computed"](), pub / np.linalg.norm(pub, axis=1)[:, None], atol=1e-12)
    r = find("second real FK")
    np.testing.assert_allclose(r["computed"](), r["published"], atol=5.1e-3)
    r = find("Eq. (63)")
    np.testing.assert_allclose(r["computed"]()["S_C1"], r["published"]["S_C1"], atol=6e-5)
    r = find("not realizable")
    assert r["computed"]()["pose2_crossing"] == [(1, 4)] and r["computed"]()["pose1_ok"]
