"""H4 singularity analysis in Rust (parakin.H4.governing_lines / singularities / lcaa /
project_to_singularity / lcaa_map / constraint_surface) against the pure-numpy reference
(``reference.h4_lines``), numpy/scipy oracles (np.linalg.det, SVD) and the chapter's
printed numbers (section 4.4, after projecting its 4-decimal poses onto the singular sets).
"""

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import parakin as pk
from parakin import errors
from reference import h4_lines as H
from parakin.h4.singularity import CHAPTER_ARCHITECTURE_POSE, CHAPTER_CONSTRAINT_POSE, U_CHAPTER

h4 = pk.H4.chapter_example()
pose_st = st.tuples(st.floats(-15, 15), st.floats(-15, 15), st.floats(-60, 0), st.floats(-np.pi, np.pi)).map(np.array)


def reachable(pose):
    return bool(h4.ik_full(np.atleast_2d(pose)).ok[0])


def random_poses(n, seed=0):
    rng = np.random.default_rng(seed)
    P = rng.uniform([-15, -15, -60, -np.pi], [15, 15, 0, np.pi], (n, 4))
    return P


# ----------------------------------------------------------------------------- J_S
@given(pose_st)
def test_governing_lines_match_reference(pose):
    assume(reachable(pose))
    J = h4.governing_lines(pose)
    np.testing.assert_allclose(J, H.h4_governing_lines(pose), atol=1e-12)


def test_governing_lines_batched_status_and_z_independence():
    P = random_poses(400)
    P[3] = [500.0, 0.0, -42.0, 0.0]  # unreachable
    P[5] = [np.nan, 0.0, -42.0, 0.0]
    J, st_ = h4.governing_lines(P, return_status=True)
    assert st_[3] == pk.Status.UNREACHABLE and st_[5] == pk.Status.INVALID_INPUT
    assert np.isnan(J[3]).all() and np.isnan(J[5]).all()
    ok = st_ == 0
    ref = H.h4_governing_lines(P[ok])
    np.testing.assert_allclose(J[ok], ref, atol=1e-12)
    # reference NaN pattern = our status pattern (unreachable rows)
    with np.errstate(invalid="ignore"):
        ref_all = H.h4_governing_lines(np.nan_to_num(P, nan=0.0))
    assert np.array_equal(np.isnan(ref_all).any(axis=(1, 2))[np.isfinite(P).all(1)],
                          (st_ == pk.Status.UNREACHABLE)[np.isfinite(P).all(1)])
    Q = P[ok].copy()
    Q[:, 2] = -17.0
    J2 = h4.governing_lines(Q)
    np.testing.assert_allclose(J2, J[ok], atol=1e-12)


def test_single_pose_errors():
    with pytest.raises(errors.UnreachablePoseError):
        h4.governing_lines([500.0, 0.0, -42.0, 0.0])
    with pytest.raises(errors.NonFiniteError):
        h4.lcaa([np.nan, 0.0, -42.0, 0.0])
    with pytest.raises(errors.ShapeError):
        h4.singularities(np.zeros((3, 5)))
    with pytest.raises(errors.InputError):
        h4.project_to_singularity([0, 0, 0, 0], kind="nonsense")
    with pytest.raises(errors.ShapeError):
        h4.lcaa([0.0, 0.0, -42.0, 0.0], u=np.ones((3, 3)))
    with pytest.raises(errors.InputError):
        h4.lcaa([0.0, 0.0, -42.0, 0.0], u=np.zeros((4, 3)))


# ----------------------------------------------------------------------------- measures
def test_singularity_measures_against_numpy_and_reference():
    P = random_poses(300, seed=1)
    s = h4.singularities(P)
    ok = s.status == 0
    assert ok.sum() > 50
    Q = P[ok]
    J = H.h4_governing_lines(Q)
    # det J_S closed form = numpy's LU determinant of the reference matrix
    np.testing.assert_allclose(s.det[ok], np.linalg.det(J), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(s.constraint[ok], H.h4_constraint_residual(Q), atol=1e-12)
    np.testing.assert_allclose(s.constraint_raw[ok], H.h4_constraint_residual(Q, normalized=False), atol=1e-12)
    np.testing.assert_allclose(s.parallel[ok], H.h4_parallel_factor(Q), atol=1e-12)
    np.testing.assert_allclose(s.architecture[ok], H.h4_architecture_residual(Q), atol=1e-10)
    np.testing.assert_allclose(s.serial[ok], np.diagonal(H.h4_serial_jacobian(Q), axis1=1, axis2=2), atol=1e-12)
    np.testing.assert_allclose(s.rod_singular_values[ok], np.linalg.svd(J[:, :, :4], compute_uv=False), rtol=1e-9)
    assert np.all(s.klein_max[ok] < 1e-12)  # Eq. (53)
    assert set(s.condition[ok]) == {"full"}
    JP = h4.serial_jacobian(Q)
    np.testing.assert_allclose(JP, H.h4_serial_jacobian(Q), atol=1e-12)


def test_serial_singularity_at_the_reach_limit():
    # chain 4 (rail at (48, -6), e1 = +1, e2 = -1): at y = 0, theta = 0 its ball joint is
    # (x + 6, -6); |d_xy| = M4 when x = 42 - M4: the rod lies horizontal (cos theta_4 = 0).
    M4 = np.sqrt(2) * 42
    x = 42.0 - M4 + 1e-9
    s = h4.singularities([x, 0.0, -42.0, 0.0])
    assert abs(s.serial[3]) < 1e-4 and not s.serial_singular  # default tol 1e-9
    assert np.all(np.abs(s.serial[:3]) > 0.1)
    s2 = h4.singularities([x, 0.0, -42.0, 0.0], serial_tol=1e-3)
    assert s2.serial_singular
    with pytest.raises(errors.UnreachablePoseError):
        h4.singularities([42.0 - M4 - 1e-6, 0.0, -42.0, 0.0])


# ----------------------------------------------------------------------------- LCAA
@given(pose_st)
def test_lcaa_matches_reference(pose):
    assume(reachable(pose))
    r = h4.lcaa(pose)
    ref = H.h4_lcaa(pose)
    assume(ref.eigenvalues[1] - ref.eigenvalues[0] > 1e-6 * (1 + ref.eigenvalues[2]))
    np.testing.assert_allclose(r.eigenvalues, ref.eigenvalues, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(r.eigenvalue, ref.eigenvalue, rtol=1e-7, atol=1e-20)
    np.testing.assert_allclose(r.complex, ref.complex, atol=1e-8)
    np.testing.assert_allclose(r.axis, ref.axis, atol=1e-8)
    np.testing.assert_allclose(r.pitch, ref.pitch, atol=1e-8)
    # lambda is the minimum of the Rayleigh quotient: no unit-c complex does better
    J = H.h4_governing_lines(pose)
    rng = np.random.default_rng(0)
    for _ in range(5):
        chi = np.asarray(r.complex) + 1e-3 * rng.standard_normal(6)
        chi = chi / np.linalg.norm(chi[:3])
        assert np.sum(H.reciprocal_product(J, chi) ** 2) >= r.eigenvalue * (1 - 1e-9)


def test_lcaa_batched_equals_single_and_threads_bitwise():
    P = random_poses(700, seed=2)
    a = h4.lcaa(P, threads=1)
    b = h4.lcaa(P, threads=2)
    for f in ("axis", "pitch", "sigma", "eigenvalue", "complex", "eigenvalues", "status"):
        x, y = np.asarray(getattr(a, f)), np.asarray(getattr(b, f))
        assert x.tobytes() == y.tobytes(), f
    i = int(np.flatnonzero(a.status == 0)[0])
    one = h4.lcaa(P[i])
    np.testing.assert_array_equal(one.axis, a.axis[i])
    assert one.pitch == a.pitch[i] and one.sigma == a.sigma[i]
    s1 = h4.singularities(P, threads=1)
    s2 = h4.singularities(P, threads=2)
    assert np.asarray(s1.det).tobytes() == np.asarray(s2.det).tobytes()


def test_projection_matches_reference_and_stays_in_rounding_box():
    pa = h4.project_to_singularity(CHAPTER_ARCHITECTURE_POSE, "architecture")
    pc = h4.project_to_singularity(CHAPTER_CONSTRAINT_POSE, "constraint")
    assert pa.converged and pc.converged
    assert pa.moved < 4e-5 * np.sqrt(3) and pc.moved < 4e-5 * np.sqrt(3)
    assert np.all(np.abs((pa.pose - CHAPTER_ARCHITECTURE_POSE)[[0, 1, 3]]) <= 5e-5)
    assert np.all(np.abs((pc.pose - CHAPTER_CONSTRAINT_POSE)[[0, 1, 3]]) <= 5e-5)
    np.testing.assert_allclose(pa.pose, H.projected_architecture_pose(), atol=1e-8)
    np.testing.assert_allclose(pc.pose, H.projected_constraint_pose(), atol=1e-8)


def test_chapter_architecture_case():
    """Chapter section 4.4, Eq. (62): x = -9.5812, y = -9.4130, theta = -1.5080 (z = 0):
    axis [0 0 1 -5.2937 -0.3331 0], pitch -9.4047, sigma = 0, after projection onto the
    rank-deficient set (the printed pose is rounded to 4 decimals)."""
    pose = h4.project_to_singularity(CHAPTER_ARCHITECTURE_POSE, "architecture").pose
    r = h4.lcaa(pose)
    # -5.29363 vs printed -5.2937: within one unit of the last printed digit
    np.testing.assert_allclose(r.axis, [0, 0, 1, -5.2937, -0.3331, 0], atol=1e-4)
    np.testing.assert_allclose(r.pitch, -9.4047, atol=5e-5)
    assert r.sigma < 1e-9
    s = h4.singularities(pose)
    assert s.rank == 3 and s.rank_ratio < 1e-12
    # the chapter calls it Type I (3c); with Eq. (51) it is 3b (Type II): lines 1-2 meet at
    # C1, 3-4 at C2, |C1C2| = 2h
    assert s.condition == "3b" and s.type == "Type II"
    assert abs(s.constraint) > 0.5  # a pure architecture case
    # at the rounded pose the rank deficiency is only approximate (sigma_4/sigma_1 ~ 1e-5)
    s0 = h4.singularities(CHAPTER_ARCHITECTURE_POSE)
    assert 1e-7 < s0.rank_ratio < 1e-4 and s0.condition == "full"
    # the complex, as a twist, is reciprocal to all six governing lines (free motion)
    J = h4.governing_lines(pose)
    np.testing.assert_allclose(H.reciprocal_product(J, r.complex), 0.0, atol=1e-9)


def test_chapter_constraint_case():
    """Chapter section 4.4, Eq. (63): x = -3.6683, y = 3.3709, theta = -2.3905: S_C1 =
    -S_C2 = [0.3599 -0.9330 0], axis [0.9137 0.3524 -0.2024 0.3208 -0.2064 1.0887],
    pitch 1.0469 -- every printed digit after projection onto (S_C1 x S_C2).v = 0."""
    pose = h4.project_to_singularity(CHAPTER_CONSTRAINT_POSE, "constraint").pose
    r = h4.lcaa(pose)
    np.testing.assert_allclose(r.axis, [0.9137, 0.3524, -0.2024, 0.3208, -0.2064, 1.0887], atol=5e-5)
    np.testing.assert_allclose(r.pitch, 1.0469, atol=5e-5)
    assert r.sigma < 1e-9
    J = h4.governing_lines(pose)
    np.testing.assert_allclose(J[3:, 4], [0.3599, -0.9330, 0.0], atol=5e-5)
    np.testing.assert_allclose(J[3:, 5], [-0.3599, 0.9330, 0.0], atol=5e-5)
    assert abs(r.axis[:3] @ J[3:, 4]) < 1e-8  # axis perpendicular to S_C1 (chapter's claim)
    s = h4.singularities(pose)
    assert abs(s.constraint) < 1e-13 and abs(s.det) < 1e-12
    assert s.rank == 4 and s.rank_ratio > 1e-3  # rod columns independent: pure constraint case


# ----------------------------------------------------------------------------- maps
def test_lcaa_map_matches_reference():
    xs = np.linspace(-10.1, -9.1, 9)
    ys = np.linspace(-9.9, -8.9, 7)
    m = h4.lcaa_map(xs, ys)
    ref = H.h4_lcaa_map(xs, ys)
    assert np.array_equal(m.reachable, ref["reachable"])
    assert 0.2 < m.reachable.mean() < 0.7  # only part of the chapter's window is reachable
    ok = m.reachable
    np.testing.assert_allclose(m.sigma[ok], ref["sigma"][ok], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(m.det[ok], ref["det"][ok], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(m.pitch[ok], ref["pitch"][ok], rtol=1e-6, atol=1e-8)
    assert np.isnan(m.sigma[~ok]).all()
    np.testing.assert_array_equal(m.x[:, 0], xs)


def test_constraint_surface_matches_reference():
    xs = np.array([-3.6683, 0.0])
    ys = np.array([3.3709, -4.0])
    got = h4.constraint_surface(xs, ys, n_theta=181)
    ref = H.h4_constraint_surface(xs, ys, n_theta=181)
    np.testing.assert_array_equal(np.isnan(got), np.isnan(ref))
    np.testing.assert_allclose(got[np.isfinite(got)], ref[np.isfinite(ref)], atol=1e-9)
    # derivation note 4.6: at (x, y) of Eq. (63) the roots are -2.97389 and -2.39045
    r = got[0, 0][np.isfinite(got[0, 0])]
    assert np.any(np.abs(r - (-2.97389)) < 1e-5) and np.any(np.abs(r - (-2.39045)) < 1e-5)
    # every root is a root of Eq. (64)
    for i in range(2):
        for j in range(2):
            for t in got[i, j][np.isfinite(got[i, j])]:
                assert abs(h4.singularities([xs[i], ys[j], 0.0, t]).constraint) < 1e-9
