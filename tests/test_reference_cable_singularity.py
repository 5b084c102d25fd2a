"""Tests of the cable-robot singularity reference (Su et al. 2001, section 3).

Reference values come from the paper's definitions, known solutions (Fichter's
rotation-by-90-degree singularity of semi-regular hexagonal platforms, D3 symmetry at the
home pose), finite differences and independent numpy/scipy computations.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import linalg as sla
from scipy import optimize

from parakin import papers
from reference import cable_singularity as C
from reference.kinematics import cable_ik, cable_jacobian, rotation_zyx

BASE, PLAT = C.fast_geometry()
HOME = C.FAST_HOME

pose_st = st.tuples(
    st.floats(-30, 30), st.floats(-30, 30), st.floats(-170, -120),
    st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-0.3, 0.3),
).map(np.array)
FAST = settings(max_examples=25, deadline=None)


# ----------------------------------------------------------------------------- preset
def test_fast_geometry_layout():
    ang_b = np.degrees(np.arctan2(BASE[:, 1], BASE[:, 0]))
    ang_p = np.degrees(np.arctan2(PLAT[:, 1], PLAT[:, 0]))
    np.testing.assert_allclose(np.linalg.norm(BASE, axis=1), 250.0)
    np.testing.assert_allclose(np.linalg.norm(PLAT, axis=1), 3.0)
    np.testing.assert_allclose(BASE[:, 2], 0.0)
    np.testing.assert_allclose(PLAT[:, 2], 0.0)
    np.testing.assert_allclose(np.mod(ang_b, 360), [350, 10, 110, 130, 230, 250], atol=1e-12)
    # base c-10 -> cabin c-50, base c+10 -> cabin c+50
    np.testing.assert_allclose(np.mod(ang_p - ang_b + 180, 360) - 180, [-40, 40] * 3, atol=1e-12)


def test_fast_trajectory_matches_conjugated_rotation():
    for t in (0.0, 57.0, 200.0):
        pose = C.fast_trajectory(t)
        phi = 0.00075 * t
        T = np.diag([1.0, -1.0, -1.0])
        R_def = T @ rotation_zyx(phi, phi, phi) @ T
        np.testing.assert_allclose(rotation_zyx(*pose[3:]), R_def, atol=1e-15)
        np.testing.assert_allclose(pose[:3], [0.01 * t, -0.01 * t, -150 - 0.005 * t])
    assert C.fast_trajectory(np.linspace(0, 200, 7)).shape == (7, 6)


def test_home_tensions_equal_by_symmetry():
    # D3 x mirror symmetry: all six cables equivalent, so f_i = m g / (6 |u_z|)
    _, u, _ = cable_ik(BASE, PLAT, HOME)
    ff = C.force_feasibility(BASE, PLAT, HOME)
    expected = C.FAST_MASS * C.G0 / (6 * abs(u[0, 2]))
    np.testing.assert_allclose(ff.tensions, expected, rtol=1e-10)
    assert ff.feasible and ff.relative_residual < 1e-12


# ----------------------------------------------------------------------------- Jacobian
@FAST
@given(pose_st, st.integers(0, 10**6))
def test_euler_rate_matrix_against_finite_differences(pose, seed):
    rate = np.random.default_rng(seed).normal(size=3)
    E = C.euler_rate_matrix(pose)
    eps = 1e-6
    dR = (rotation_zyx(*(pose[3:] + eps * rate)) - rotation_zyx(*(pose[3:] - eps * rate))) / (2 * eps)
    W = dR @ rotation_zyx(*pose[3:]).T
    np.testing.assert_allclose([W[2, 1], W[0, 2], W[1, 0]], E @ rate, atol=1e-8)


@FAST
@given(pose_st, st.integers(0, 10**6))
def test_standard_jacobian_is_rate_of_lengths(pose, seed):
    rng = np.random.default_rng(seed)
    pd, rd = rng.normal(size=3), rng.normal(size=3) * 0.01
    rate = np.concatenate([pd, rd])
    eps = 1e-5
    ldot_fd = (cable_ik(BASE, PLAT, pose + eps * rate)[0] - cable_ik(BASE, PLAT, pose - eps * rate)[0]) / (2 * eps)
    twist = np.concatenate([pd, C.euler_rate_matrix(pose) @ rd])
    np.testing.assert_allclose(cable_jacobian(BASE, PLAT, pose) @ twist, ldot_fd, atol=1e-8)


def test_jacobian_metrics_against_scipy():
    poses = C.fast_trajectory(np.array([0.0, 100.0, 200.0]))
    jm = C.jacobian_metrics(BASE, PLAT, poses)
    for i, p in enumerate(poses):
        J = cable_jacobian(BASE, PLAT, p)
        s = sla.svdvals(J)
        assert jm.det[i] == pytest.approx(sla.det(J), rel=1e-12)
        assert jm.sigma_min[i] == pytest.approx(s[-1], rel=1e-12)
        assert jm.condition[i] == pytest.approx(np.linalg.cond(J, 2), rel=1e-10)


# ----------------------------------------------------------------------------- LSM
@FAST
@given(pose_st)
def test_lsm_equals_standard_jacobian(pose):
    J = cable_jacobian(BASE, PLAT, pose)
    s = C.lsm_system(BASE, PLAT, pose)
    L = cable_ik(BASE, PLAT, pose)[0]
    # Eq. (31): lower triangular with the lengths on the diagonal -> Eq. (38)
    np.testing.assert_allclose(np.triu(s.J1, 1), 0.0, atol=0)
    np.testing.assert_allclose(np.diag(s.J1), L, rtol=1e-14)
    assert np.linalg.det(s.J1) == pytest.approx(np.prod(L), rel=1e-10)
    # the q_j of Eq. (36) eliminate the pdot part of rows 4-6 (Eq. 32 block structure)
    assert np.abs(s.lower_left).max() <= 1e-9 * np.abs(s.J21).max()
    # J1^-1 J2 = J (inverse Jacobian), J2^-1 J1 = J^-1 (forward Jacobian)
    np.testing.assert_allclose(np.linalg.solve(s.J1, s.J2), J, atol=1e-10 * np.abs(J).max())
    np.testing.assert_allclose(C.lsm_forward_jacobian(BASE, PLAT, pose) @ J, np.eye(6), atol=1e-8)


@FAST
@given(pose_st)
def test_det_j2_expansion_and_factorisation(pose):
    s = C.lsm_system(BASE, PLAT, pose)
    l = cable_ik(BASE, PLAT, pose)[2]
    ref = np.prod(cable_ik(BASE, PLAT, pose)[0]) * np.linalg.det(cable_jacobian(BASE, PLAT, pose))
    eq39 = C.det_j2_eq39(BASE, PLAT, pose)
    assert eq39 == pytest.approx(ref, rel=1e-9)
    assert np.linalg.det(s.J2) == pytest.approx(ref, rel=1e-8)
    assert C.det_j2(BASE, PLAT, pose) == pytest.approx(ref, rel=1e-8)
    # det J21 = l1 . (l2 x l3)
    assert np.linalg.det(s.J21) == pytest.approx(l[0] @ np.cross(l[1], l[2]), rel=1e-9)


def test_lsm_frame_independence():
    pose = C.fast_trajectory(150.0)
    a = C.lsm_system(BASE, PLAT, pose, frame="rpy")
    b = C.lsm_system(BASE, PLAT, pose, frame="plane")
    assert np.abs(a.J1 - b.J1).max() > 1.0  # the frames really differ ...
    np.testing.assert_allclose(np.linalg.solve(a.J1, a.J2), np.linalg.solve(b.J1, b.J2), atol=1e-10)
    assert np.linalg.det(a.J21) * np.linalg.det(a.J22) == pytest.approx(
        np.linalg.det(b.J21) * np.linalg.det(b.J22), rel=1e-9)
    for s in (a, b):  # both orthonormal right-handed [n s r]
        R1 = np.stack([s.n1, s.s1, s.r1], axis=-1)
        np.testing.assert_allclose(R1.T @ R1, np.eye(3), atol=1e-14)
        assert np.linalg.det(R1) == pytest.approx(1.0)


def test_as_extracted_signs_fail():
    pose = C.fast_trajectory(80.0)
    J = cable_jacobian(BASE, PLAT, pose)
    s = C.lsm_system(BASE, PLAT, pose, signs="as-extracted")
    assert np.abs(s.lower_left).max() > 0.1 * np.abs(s.J21).max()
    assert np.abs(np.linalg.solve(s.J1, s.J2) - J).max() > 0.1
    # Eq. (30) printed as J = J1 J2^-1: neither J nor J^-1
    r = C.lsm_system(BASE, PLAT, pose)
    P = r.J1 @ np.linalg.inv(r.J2)
    assert np.linalg.norm(P - J) > 0.5 * np.linalg.norm(J)
    assert np.linalg.norm(P - np.linalg.inv(J)) > 0.5 * np.linalg.norm(np.linalg.inv(J))


def test_eq39_sign_pattern():
    """The printed Eq. (39) shows '+' before the (4,5), (3,6), (3,4), (2,5), (2,3) terms and no
    sign (a dropped '-') before (4,6), (3,5), (2,6), (2,4); the first term (5,6) is +."""
    signs = dict(C.EQ39_TERMS)
    assert len(signs) == 10
    negative = sorted(p for p, s in signs.items() if s < 0)
    assert negative == [(2, 4), (2, 6), (3, 5), (4, 6)]
    assert sorted(p for p, s in signs.items() if s > 0) == [(2, 3), (2, 5), (3, 4), (3, 6), (4, 5), (5, 6)]


@FAST
@given(pose_st, st.integers(0, 10**6))
def test_sensor_rates_eq27_against_finite_differences(pose, seed):
    rng = np.random.default_rng(seed)
    pd, rd = rng.normal(size=3), rng.normal(size=3) * 0.01
    rate = np.concatenate([pd, rd])
    eps = 1e-5
    ang = lambda p: C.lsm_sensor_angles(BASE, PLAT, p)  # noqa: E731
    fd = (ang(pose + eps * rate) - ang(pose - eps * rate)) / (2 * eps)
    twist = np.concatenate([pd, C.euler_rate_matrix(pose) @ rd])
    np.testing.assert_allclose(C.lsm_sensor_rates(BASE, PLAT, pose, twist), fd, atol=1e-9)


# ----------------------------------------------------------------------------- singular poses
@pytest.mark.parametrize("z", [-150.0, -100.0])
def test_fichter_singularity_and_lsm_determinant(z):
    """Known solution: a semi-regular hexagonal 6-6 platform in a plane parallel to the base,
    centred on the base axis, is singular when turned by 90 deg about the vertical
    (Fichter 1986). det J2 (built through the LSM elimination) must vanish there too."""
    home = np.array([0.0, 0.0, z, 0.0, 0.0, 0.0])
    pose, s = C.find_singular_pose(BASE, PLAT, home, [0, 0, 0, 1, 0, 0], 1.4, 1.7)
    assert s == pytest.approx(np.pi / 2, abs=1e-12)
    scale2 = abs(C.det_j2(BASE, PLAT, home))
    assert abs(C.det_j2(BASE, PLAT, pose)) < 1e-12 * scale2
    assert abs(C.det_j2_eq39(BASE, PLAT, pose)) < 1e-12 * scale2
    assert C.jacobian_metrics(BASE, PLAT, pose).sigma_min < 1e-12
    assert C.det_j1(BASE, PLAT, pose) > 1e14  # J1 stays regular
    signs = []
    for ds in (-1e-3, 1e-3):  # det J2 changes sign across the root, together with det J
        p = pose + ds * np.array([0, 0, 0, 1, 0, 0])
        sj2 = np.sign(C.det_j2(BASE, PLAT, p))
        assert sj2 == np.sign(np.linalg.det(cable_jacobian(BASE, PLAT, p)))
        signs.append(sj2)
    assert signs[0] == -signs[1]


def test_singular_pose_on_a_general_line():
    direction = np.array([8.0, -5.0, 10.0, 1.0, 0.2, -0.1])
    s_grid = np.linspace(0.0, 2.5, 251)
    d = [np.linalg.det(cable_jacobian(BASE, PLAT, HOME + s * direction)) for s in s_grid]
    i = int(np.flatnonzero(np.sign(d[:-1]) != np.sign(d[1:]))[0])
    pose, s = C.find_singular_pose(BASE, PLAT, HOME, direction, s_grid[i], s_grid[i + 1])
    scale2 = abs(C.det_j2(BASE, PLAT, HOME))
    assert abs(C.det_j2(BASE, PLAT, pose)) < 1e-11 * scale2
    assert abs(C.det_j2_eq39(BASE, PLAT, pose)) < 1e-11 * scale2
    # the singular value decomposition agrees: a (numerically) null twist exists
    assert sla.svdvals(cable_jacobian(BASE, PLAT, pose))[-1] < 1e-10
    lo, hi = pose - 1e-4 * direction, pose + 1e-4 * direction
    assert np.sign(C.det_j2(BASE, PLAT, lo)) != np.sign(C.det_j2(BASE, PLAT, hi))


# ----------------------------------------------------------------------------- force singularity
def test_nnls_residual_matches_sign_of_exact_tensions():
    lo, hi = C.fast_workspace_box("wide")
    P = lo + np.random.default_rng(3).random((120, 6)) * (hi - lo)
    ff = C.force_feasibility(BASE, PLAT, P)
    w = C.fast_weight_wrench()
    exact = np.array([np.linalg.solve(cable_jacobian(BASE, PLAT, p).T, w) for p in P])
    nonneg = exact.min(axis=1) >= 0
    assert nonneg.any() and (~nonneg).any()  # both classes present
    np.testing.assert_array_equal(ff.feasible, nonneg)
    np.testing.assert_allclose(ff.tensions[nonneg], exact[nonneg], rtol=1e-8, atol=1e-6)
    assert np.all(ff.relative_residual[~nonneg] > 1e-6)


def test_cabin_above_towers_is_force_singular():
    # every cable pulls the cabin downwards: no f >= 0 can carry the weight
    pose = np.array([0.0, 0.0, 20.0, 0.0, 0.0, 0.0])
    _, u, _ = cable_ik(BASE, PLAT, pose)
    assert np.all(u[:, 2] > 0)
    ff = C.force_feasibility(BASE, PLAT, pose)
    assert not ff.feasible
    # the best NNLS can do: no vertical force at all -> residual >= the weight's z part
    assert ff.residual >= C.FAST_MASS * C.G0 - 1e-6


def test_trajectory_free_of_both_singularities():
    """Su et al. section 3: no kinematic and no force singularity along the example trajectory
    (t in [0, 200 s])."""
    res = C.singularity_scan(BASE, PLAT, C.fast_trajectory(np.linspace(0, 200, 101)))
    assert np.all(res["det"] > 0) and np.all(res["det_j2"] > 0)
    assert np.all(res["feasible"]) and np.all(res["min_tension"] > 0)
    np.testing.assert_allclose(res["det_j2"], res["det_j1"] * res["det"], rtol=1e-9)


def test_workspace_minimum_against_brute_force():
    lo, hi = C.fast_workspace_box("tracking")
    f = lambda P: np.linalg.det(cable_jacobian(BASE, PLAT, P))  # noqa: E731
    v, p = C.workspace_minimum(f, lo, hi, n=256, n_refine=2)
    assert np.all(p >= lo - 1e-12) and np.all(p <= hi + 1e-12)
    assert v == pytest.approx(f(p[None])[0])
    brute = f(lo + np.random.default_rng(0).random((4000, 6)) * (hi - lo)).min()
    assert v <= brute + 1e-9
    assert v > 0  # the paper's claim on the tracking box


# ----------------------------------------------------------------------------- reproductions
def test_reproductions_table():
    for item, fn in C.VALUES.items():
        r = papers.entry(item)
        assert r["source"] == "Su2001" and r["status"] in papers.STATUSES
        val = fn()
        if "tolerance" in r and r["status"] != "not-reproducible":
            err = np.abs(np.asarray(val, float) - np.asarray(r["published"], float))
            assert np.all(err <= r["tolerance"]), r["item"]


def test_first_singular_time_if_minutes():
    """Independent check of the 't = 200 min' finding: det J changes sign near t = 730 s."""
    t = list(C.VALUES.values())[-1]()
    d = [np.linalg.det(cable_jacobian(BASE, PLAT, C.fast_trajectory(s))) for s in (t - 1.0, t + 1.0)]
    assert d[0] > 0 > d[1]
    assert 200.0 < t < 12000.0
    det_t = lambda s: np.linalg.det(cable_jacobian(BASE, PLAT, C.fast_trajectory(s)))  # noqa: E731
    assert optimize.brentq(det_t, t - 1, t + 1) == pytest.approx(t, abs=1e-6)
