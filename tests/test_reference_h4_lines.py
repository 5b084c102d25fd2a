"""Tests of the H4 line-geometry / singularity reference (chapter section 4, Eqs. 43-64).

References: the chapter's printed numbers (section 4.4, projected from their 4-decimal
poses onto the singular sets), finite differences of the inverse kinematics, the 4x4
inverse Jacobian of ``kinematics`` (itself checked against finite differences), lines
constructed to lie in a known linear complex, and scipy's generalised eigensolver /
optimiser as independent oracles.
"""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy import optimize

from parakin import papers
from reference import h4_lines as H
from reference.kinematics import h4_ik, h4_inverse_jacobian, h4_jacobians

P = H.h4_chapter_params()
KIN = (P.h, P.d, P.rail_origins, P.rail_dirs, P.rod_lengths)
FAST = settings(max_examples=25, deadline=None)

pose_st = st.tuples(st.floats(-15, 15), st.floats(-15, 15), st.floats(-60, 0), st.floats(-np.pi, np.pi)).map(np.array)


def reachable(pose):
    return not np.isnan(h4_ik(*KIN, pose)).any()


ARCH = H.projected_architecture_pose()
CONS = H.projected_constraint_pose()


# ----------------------------------------------------------------------------- governing lines
def test_preset_origin_pose_and_u():
    np.testing.assert_allclose(h4_ik(*KIN, [0.0, 0.0, -42.0, 0.0]), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(P.u, axis=1), 1.0)
    np.testing.assert_allclose(P.u * np.array([[np.sqrt(2)], [np.sqrt(2)], [1], [1]]),
                               [[-1, 1, 0], [1, 1, 0], [1, 0, 0], [0, -1, 0]], atol=1e-15)


@FAST
@given(pose_st)
def test_governing_lines_structure(pose):
    assume(reachable(pose))
    J = H.h4_governing_lines(pose)
    g = H.h4_geometry(pose)
    # Eq. (53): every column on the Klein quadric
    np.testing.assert_allclose(H.klein_form(J), 0.0, atol=1e-12)
    # rod lines: unit directions from B_i towards A_i, passing through C1 (chains 1-2) / C2 (3-4)
    np.testing.assert_allclose(np.linalg.norm(J[:3, :4], axis=0), 1.0)
    for i in range(4):
        np.testing.assert_allclose(np.cross(g.A[i] - g.Bj[i], J[:3, i]), 0.0, atol=1e-10)
        Ck = g.C[0] if i < 2 else g.C[1]
        mom_about_C = J[3:, i] - np.cross(Ck - g.centre, J[:3, i])
        np.testing.assert_allclose(mom_about_C, 0.0, atol=1e-12)
    # constraint columns: pure moments, unit, perpendicular to v
    np.testing.assert_allclose(J[:3, 4:], 0.0)
    np.testing.assert_allclose(np.linalg.norm(J[3:, 4:], axis=0), 1.0)
    np.testing.assert_allclose(J[5, 4:], 0.0, atol=1e-12)
    # J_S does not depend on z
    p2 = pose.copy()
    p2[2] += 17.0
    np.testing.assert_allclose(H.h4_governing_lines(p2), J, atol=1e-12)


@FAST
@given(pose_st, st.integers(0, 10**6))
def test_power_balance_with_inverse_kinematics(pose, seed):
    """For any admissible twist (theta_dot v; v_B) the reciprocal products with the rod lines
    equal J_P qdot (qdot by finite differences of Eq. 11) and vanish for the constraint
    moments: the virtual-work reading of Eqs. (51)-(56)."""
    assume(reachable(pose))
    jq, _ = h4_jacobians(*KIN, pose)
    assume(np.min(np.abs(jq)) > 1e-2 * P.rod_lengths.max())
    xdot = np.random.default_rng(seed).normal(size=4)
    eps = 1e-6
    qp, qm = h4_ik(*KIN, pose + eps * xdot), h4_ik(*KIN, pose - eps * xdot)
    assume(not (np.isnan(qp).any() or np.isnan(qm).any()))
    qdot = (qp - qm) / (2 * eps)
    twist = np.concatenate([[0.0, 0.0, xdot[3]], xdot[:3]])
    r = H.reciprocal_product(H.h4_governing_lines(pose), twist)
    JP = H.h4_serial_jacobian(pose)
    np.testing.assert_allclose(r[:4], JP @ qdot, atol=1e-6 * (1 + np.abs(qdot).max()))
    np.testing.assert_allclose(r[4:], 0.0, atol=1e-12)


@FAST
@given(pose_st)
def test_serial_jacobian_against_Jq(pose):
    assume(reachable(pose))
    jq, _ = h4_jacobians(*KIN, pose)
    JP = H.h4_serial_jacobian(pose)
    np.testing.assert_allclose(np.diag(JP), -jq / P.rod_lengths, atol=1e-12)
    np.testing.assert_allclose(JP - np.diag(np.diag(JP)), 0.0)


def test_serial_singularity_at_workspace_boundary():
    """At the reach limit of a chain (Eq. 11 discriminant = 0) its rod is perpendicular to
    the rail: cos theta_i = 0 and J_P is singular (Eqs. 54-56)."""
    from reference.kinematics import h4_ball_joints

    def disc(x):
        Bj = h4_ball_joints(P.h, P.d, np.array([x, 0.2, -30.0, 0.3]))
        dxy = Bj[:, :2] - P.rail_origins[:, :2]
        return P.rod_lengths ** 2 - np.sum(dxy ** 2, axis=1)

    x_lim = optimize.brentq(lambda x: disc(x).min(), -60.0, 0.0, xtol=1e-14)
    chain = int(np.argmin(disc(x_lim)))
    pose = np.array([x_lim + 1e-9, 0.2, -30.0, 0.3])  # just inside the reachable set
    assert reachable(pose)
    cos = np.diag(H.h4_serial_jacobian(pose))
    assert abs(cos[chain]) < 1e-3
    assert np.all(np.abs(np.delete(cos, chain)) > 0.05)
    far = np.diag(H.h4_serial_jacobian(np.array([0.0, 0.2, -30.0, 0.3])))
    assert abs(far[chain]) > 0.05


# ----------------------------------------------------------------------------- determinant
@FAST
@given(pose_st)
def test_det_factorisation(pose):
    assume(reachable(pose))
    det, cons, par = H.h4_det_factors(pose)
    assert det == pytest.approx(cons * par, rel=1e-9, abs=1e-12)


@FAST
@given(pose_st)
def test_parallel_factor_is_the_4x4_determinant(pose):
    """Exact identities: det J_x = M1 M2 M3 M4 * parallel factor, hence
    det J^-1 (Eq. 35) = parallel factor / det J_P (kinematics module as the oracle)."""
    assume(reachable(pose))
    _, jx = h4_jacobians(*KIN, pose)
    par = H.h4_parallel_factor(pose)
    assert np.linalg.det(jx) == pytest.approx(np.prod(P.rod_lengths) * par, rel=1e-9, abs=1e-6)
    JP = H.h4_serial_jacobian(pose)
    assume(abs(np.linalg.det(JP)) > 1e-6)
    assert np.linalg.det(h4_inverse_jacobian(*KIN, pose)) == pytest.approx(par / np.linalg.det(JP), rel=1e-8, abs=1e-9)


def test_det_js_vanishes_with_4x4_jacobian():
    """det J_S = 0 exactly where the 4x4 inverse Jacobian (Eq. 35) is singular (off the
    constraint singularity): find a root of det J^-1 along a line and check det J_S, the
    LCAA sigma and the twist."""
    base = np.array([-9.2, -9.9, 0.0, -1.5080])
    f = lambda y: np.linalg.det(h4_inverse_jacobian(*KIN, base + [0, y, 0, 0]))  # noqa: E731
    ys = np.linspace(0.0, 1.0, 101)
    with np.errstate(invalid="ignore"):
        v = np.array([f(y) for y in ys])
    ok = np.isfinite(v[:-1]) & np.isfinite(v[1:]) & (np.sign(v[:-1]) != np.sign(v[1:]))
    i = int(np.flatnonzero(ok)[0])
    y0 = optimize.brentq(f, ys[i], ys[i + 1], xtol=1e-14)
    pose = base + [0, y0, 0, 0]
    det, cons, par = H.h4_det_factors(pose)
    assert abs(cons) > 0.1 and abs(par) < 1e-10
    r = H.h4_lcaa(pose)
    assert r.sigma < 1e-8
    # the complex is the null twist of the 4-DOF robot: vertical axis, J^-1 [v_B; omega_z] = 0
    np.testing.assert_allclose(r.complex[:3], [0, 0, 1], atol=1e-8)
    xdot = np.concatenate([r.complex[3:], [r.complex[2]]])
    Jinv = h4_inverse_jacobian(*KIN, pose)
    assert np.abs(Jinv @ xdot).max() < 1e-8 * np.abs(Jinv).max() * np.linalg.norm(xdot)


# ----------------------------------------------------------------------------- LCAA
def _complex_lines(c, cbar, k, rng):
    """k random lines of the linear complex {L : cbar.l + c.lbar = 0}."""
    out = []
    while len(out) < k:
        p = rng.normal(size=3) * 5
        # a line through p with direction l has lbar = p x l; it lies in the complex iff
        # cbar.l + c.(p x l) = l.(cbar + c x p) = 0
        n = cbar + np.cross(c, p)
        l = np.cross(n, rng.normal(size=3))
        l /= np.linalg.norm(l)
        out.append(np.concatenate([l, np.cross(p, l)]))
    return np.array(out).T


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_lcaa_recovers_known_complex(seed):
    rng = np.random.default_rng(seed)
    c = rng.normal(size=3)
    c /= np.linalg.norm(c)
    pitch = rng.normal() * 3
    point = rng.normal(size=3) * 4
    cbar = np.cross(point, c) + pitch * c  # screw with axis through `point`
    L = _complex_lines(c, cbar, 8, rng)
    np.testing.assert_allclose(H.reciprocal_product(L, np.concatenate([c, cbar])), 0.0, atol=1e-12)
    r = H.lcaa(L)
    s = np.sign(r.complex[:3] @ c)
    np.testing.assert_allclose(s * r.complex, np.concatenate([c, cbar]), atol=1e-9)
    assert r.pitch == pytest.approx(pitch, abs=1e-9)
    np.testing.assert_allclose(r.axis[3:], np.cross(point, r.axis[:3]), atol=1e-9)  # axis through `point`
    assert r.sigma < 1e-10


@FAST
@given(pose_st)
def test_lcaa_schur_equals_qz_and_is_the_minimum(pose):
    assume(reachable(pose))
    J = H.h4_governing_lines(pose)
    a, b = H.lcaa(J, "schur"), H.lcaa(J, "qz")
    assume(a.eigenvalues[1] - a.eigenvalues[0] > 1e-6 * max(1.0, a.eigenvalues[2]))
    np.testing.assert_allclose(a.eigenvalues, b.eigenvalues, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(a.complex, b.complex, rtol=1e-6, atol=1e-7)
    # lambda = F(chi) = sum of squared moments (Eqs. 58-60); the axis is a real line
    assert a.eigenvalue == pytest.approx(np.sum(H.complex_moments(J, a.complex) ** 2), rel=1e-9, abs=1e-14)
    assert a.eigenvalue == pytest.approx(a.eigenvalues[0], rel=1e-6, abs=1e-10)
    assert abs(a.axis[:3] @ a.axis[3:]) < 1e-10
    assert np.linalg.norm(a.complex[:3]) == pytest.approx(1.0)
    # Rayleigh-quotient minimisation as an independent oracle
    M = H.lcaa_matrix(J)

    def rq(chi):
        return chi @ M @ chi / (chi[:3] @ chi[:3])

    best = min(optimize.minimize(rq, x0, method="BFGS").fun
               for x0 in np.random.default_rng(0).normal(size=(4, 6)))
    assert a.eigenvalue <= best + 1e-8 * max(1.0, best)


def test_lcaa_batched_matches_single():
    poses = np.array([ARCH, CONS, [1.0, -2.0, -30.0, 0.4]])
    rb = H.h4_lcaa(poses)
    for i, p in enumerate(poses):
        r = H.h4_lcaa(p)
        np.testing.assert_allclose(rb.axis[i], r.axis, atol=1e-12)
        assert rb.pitch[i] == pytest.approx(r.pitch, abs=1e-12)


# ----------------------------------------------------------------------------- chapter cases
def test_architecture_case_eq62():
    # the projection stays inside the 4-decimal rounding box of the printed pose
    assert np.all(np.abs(ARCH - H.CHAPTER_ARCHITECTURE_POSE) <= 5e-5)
    J = H.h4_governing_lines(ARCH)
    s = np.linalg.svd(J[:, :4], compute_uv=False)
    assert s[-1] < 1e-12 * s[0]
    r = H.h4_lcaa(ARCH)
    np.testing.assert_allclose(r.axis, H.CHAPTER_ARCHITECTURE_AXIS, atol=1e-4)
    assert r.pitch == pytest.approx(H.CHAPTER_ARCHITECTURE_PITCH, abs=5e-5)
    r0 = H.h4_lcaa(H.CHAPTER_ARCHITECTURE_POSE)  # the rounded pose misses the printed pitch
    assert abs(r0.pitch - H.CHAPTER_ARCHITECTURE_PITCH) > 2e-4
    assert r.sigma < 1e-10
    # the closest complex is the twist left free: reciprocal to every governing line
    np.testing.assert_allclose(H.reciprocal_product(J, r.complex), 0.0, atol=1e-10)
    # ... and it is the null twist of the 4x4 inverse Jacobian (independent kinematics)
    xdot = np.concatenate([r.complex[3:], [r.complex[2]]])
    assert np.abs(h4_inverse_jacobian(*KIN, ARCH) @ xdot).max() < 1e-9


def test_architecture_case_is_condition_3b_not_3c():
    t = H.h4_architecture_type(ARCH)
    assert t["rank"] == 3
    assert t["condition"] == "3b" and t["type"] == "Type II"
    assert (0, 1) in t["pairs"] and (2, 3) in t["pairs"]
    g = H.h4_geometry(ARCH)
    n1 = np.cross(g.S[0], g.S[1])
    n2 = np.cross(g.S[2], g.S[3])
    c = g.C[1] - g.C[0]
    # C1C2 lies in both pencil planes; the planes are distinct
    assert abs(c @ n1) < 1e-12 and abs(c @ n2) < 1e-12
    assert np.linalg.norm(np.cross(n1 / np.linalg.norm(n1), n2 / np.linalg.norm(n2))) > 0.5
    assert np.linalg.norm(c) == pytest.approx(2 * P.h)


def test_classify_lines_known_configurations():
    rng = np.random.default_rng(5)
    X = np.array([1.0, 2.0, -1.0])
    dirs = rng.normal(size=(4, 3))
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    bundle = np.array([np.concatenate([d, np.cross(X, d)]) for d in dirs]).T
    assert H.classify_lines(bundle)["condition"] == "3c"
    plane_dirs = np.c_[dirs[:, :2], np.zeros(4)]
    plane_dirs /= np.linalg.norm(plane_dirs, axis=1)[:, None]
    pts = np.c_[rng.normal(size=(4, 2)), np.zeros(4)]
    field = np.array([np.concatenate([d, np.cross(p, d)]) for d, p in zip(plane_dirs, pts)]).T
    assert H.classify_lines(field)["condition"] == "3d"
    generic = np.array([np.concatenate([d, np.cross(rng.normal(size=3), d)]) for d in dirs]).T
    assert H.classify_lines(generic)["condition"] == "full"
    # three lines of one ruling of a hyperboloid x^2 + y^2 - z^2 = 1 and a fourth of the same ruling
    reg = []
    for t in (0.0, 1.0, 2.0, 3.5):
        p = np.array([np.cos(t), np.sin(t), 0.0])
        d = np.array([-np.sin(t), np.cos(t), 1.0]) / np.sqrt(2)
        reg.append(np.concatenate([d, np.cross(p, d)]))
    assert H.classify_lines(np.array(reg).T)["condition"] == "3a"


def test_architecture_set_is_a_curve():
    """Two conditions in (x, y, theta): the rank-deficient set is a curve, not an isolated
    configuration. Trace it from the Eq. (62) pose and check every point independently."""
    curve = H.h4_trace_architecture_curve(ARCH, step=0.015, n_steps=6, sign=1.0)
    assert len(curve) == 7
    assert np.linalg.norm(curve[-1, :2] - ARCH[:2]) > 0.05
    for pose in curve:
        s = np.linalg.svd(H.h4_governing_lines(pose)[:, :4], compute_uv=False)
        assert s[-1] < 1e-10 * s[0]
        assert H.h4_architecture_type(pose)["condition"] == "3b"
    # the other way the curve leaves the reachable set (rod 3 becomes horizontal)
    other = H.h4_trace_architecture_curve(ARCH, step=0.04, n_steps=12, sign=-1.0)
    assert len(other) < 13
    assert abs(H.h4_serial_jacobian(other[-1])[2, 2]) < abs(H.h4_serial_jacobian(ARCH)[2, 2])


def test_constraint_case_eq63():
    assert np.all(np.abs(CONS - H.CHAPTER_CONSTRAINT_POSE) <= 5e-5)
    s1, s2 = H.h4_constraint_directions(CONS)
    np.testing.assert_allclose(s1, H.CHAPTER_CONSTRAINT_SC1, atol=1e-4)
    np.testing.assert_allclose(s2, -H.CHAPTER_CONSTRAINT_SC1, atol=1e-4)
    assert np.linalg.norm(np.cross(s1, s2)) < 1e-12
    r = H.h4_lcaa(CONS)
    np.testing.assert_allclose(r.axis, H.CHAPTER_CONSTRAINT_AXIS, atol=5e-5)  # all printed digits
    assert r.pitch == pytest.approx(H.CHAPTER_CONSTRAINT_PITCH, abs=5e-5)
    # at the 4-decimal pose itself the printed digits are *not* all reproduced
    r0 = H.h4_lcaa(H.CHAPTER_CONSTRAINT_POSE)
    assert np.abs(r0.axis - H.CHAPTER_CONSTRAINT_AXIS).max() > 1e-4
    assert abs(r.axis[:3] @ s1) < 1e-10  # a . S_C1 = 0
    J = H.h4_governing_lines(CONS)
    np.testing.assert_allclose(H.reciprocal_product(J, r.complex), 0.0, atol=1e-10)
    # the first four columns stay independent: a pure constraint singularity
    s = np.linalg.svd(J[:, :4], compute_uv=False)
    assert s[-1] > 1e-3 * s[0]


def test_null_twist_from_svd_matches_lcaa():
    for pose in (ARCH, CONS):
        tw, smin = H.h4_null_twist(pose)
        assert smin < 1e-10
        r = H.h4_lcaa(pose)
        tw = tw / np.linalg.norm(tw[:3]) * np.sign(tw[:3] @ r.complex[:3])
        np.testing.assert_allclose(tw, r.complex, atol=1e-8)


# ----------------------------------------------------------------------------- maps
def test_constraint_surface_roots():
    xs = np.array([-3.6683, 0.0, 4.0])
    ys = np.array([3.3709, -2.0])
    roots = H.h4_constraint_surface(xs, ys, n_theta=181)
    assert np.isfinite(roots).any()
    for i, x in enumerate(xs):
        for j, y in enumerate(ys):
            for t in roots[i, j][np.isfinite(roots[i, j])]:
                assert abs(H.h4_constraint_residual(np.array([x, y, 0.0, t]))) < 1e-10
    r0 = roots[0, 0][np.isfinite(roots[0, 0])]
    assert np.min(np.abs(r0 - H.CHAPTER_CONSTRAINT_POSE[3])) < 1e-3


def test_lcaa_map_neighbourhood():
    xs = np.linspace(*H.CHAPTER_MAP_X, 11)
    ys = np.linspace(*H.CHAPTER_MAP_Y, 11)
    m = H.h4_lcaa_map(xs, ys)
    assert m["sigma"].shape == (11, 11)
    # reachability matches the Eq. (11) discriminant
    X, Y = m["x"], m["y"]
    poses = np.stack([X, Y, np.zeros_like(X), np.full_like(X, H.CHAPTER_MAP_THETA)], -1)
    np.testing.assert_array_equal(m["reachable"], ~np.isnan(h4_ik(*KIN, poses)).any(-1))
    assert 0.2 < m["reachable"].mean() < 0.8
    ok = m["reachable"]
    assert np.all(m["sigma"][ok] >= 0) and np.all(np.isnan(m["sigma"][~ok]))
    # sigma is small exactly where det J_S changes sign between neighbouring nodes
    for i in range(11):
        for j in range(10):
            if ok[i, j] and ok[i, j + 1] and np.sign(m["det"][i, j]) != np.sign(m["det"][i, j + 1]):
                assert min(m["sigma"][i, j], m["sigma"][i, j + 1]) < 0.2
    # the pitch near the singular pose approaches the singular complex's pitch
    near = H.h4_lcaa_map([ARCH[0] + 1e-5], [ARCH[1]], theta=ARCH[3])
    assert near["pitch"][0, 0] == pytest.approx(H.CHAPTER_ARCHITECTURE_PITCH, abs=1e-3)


# ----------------------------------------------------------------------------- reproductions
def test_reproductions_table():
    for item, fn in H.VALUES.items():
        r = papers.entry(item)
        assert r["source"] == "H4chapter" and r["status"] in papers.STATUSES
        val = fn()
        if "tolerance" in r and r["status"] != "not-reproducible":
            err = np.abs(np.asarray(val, float) - np.asarray(r["published"], float))
            assert np.all(err <= r["tolerance"]), r["item"]
