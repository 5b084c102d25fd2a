"""Tests of reference.accuracy (Su et al. 2001 Eqs. 47-53, Monte Carlo, H4).

Oracles: forward kinematics solved by scipy.optimize.least_squares on the straight-line
IK (independent of the Newton solver under test), finite differences, the analytic
covariance of a linear map of Gaussian errors, scipy.stats, the H4 chapter's Eq. (33),
and the inverse Jacobian of reference.kinematics.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation
from scipy.stats import halfnorm

from parakin import papers
from reference import accuracy as ac
from reference import trajectory as tr
from reference.kinematics import cable_ik, cable_jacobian, h4_ik, h4_inverse_jacobian

BASE, PLAT = tr.fast_2001_geometry()
POSE = tr.fast_2001_trajectory(120.0)


def lsq_fk(base, plat, lengths, pose0):
    """Oracle FK: least_squares over [p, rotation vector relative to pose0]."""
    R0 = Rotation.from_euler("ZYX", pose0[3:]).as_matrix()

    def res(x):
        R = Rotation.from_rotvec(x[3:]).as_matrix() @ R0
        return np.linalg.norm(x[:3] + plat @ R.T - base, axis=1) - lengths

    sol = least_squares(res, np.r_[pose0[:3], 0, 0, 0], xtol=1e-15, ftol=1e-15, gtol=1e-15)
    return np.r_[sol.x[:3] - pose0[:3], sol.x[3:]]  # pose error [dp, phi] w.r.t. pose0


def lengths0(pose=POSE):
    return np.linalg.norm(pose[:3] + PLAT @ Rotation.from_euler("ZYX", pose[3:]).as_matrix().T - BASE, axis=1)


# --------------------------------------------------------------------------------------
# forward kinematics
# --------------------------------------------------------------------------------------
def test_cable_fk_matches_least_squares_and_ik():
    rng = np.random.default_rng(0)
    L = lengths0() + rng.normal(size=6) * 0.3
    fk = ac.cable_fk(BASE, PLAT, L, POSE)
    assert fk.converged
    np.testing.assert_allclose(cable_ik(BASE, PLAT, fk.poses)[0], L, atol=1e-9)
    np.testing.assert_allclose(tr.pose_error(fk.poses, POSE), lsq_fk(BASE, PLAT, L, POSE), atol=1e-8)


def test_cable_fk_batched_and_sag_offset():
    poses = tr.fast_2001_trajectory(np.array([0.0, 100.0, 200.0]))
    L = cable_ik(BASE, PLAT, poses)[0]
    fk = ac.cable_fk(BASE, PLAT, L, poses + 0.01)
    np.testing.assert_allclose(tr.pose_error(fk.poses, poses), 0, atol=1e-9)
    # a constant sag offset s: paid-out L + s gives the same pose as the chord L
    s = np.linspace(0.05, 0.1, 6)
    fk2 = ac.cable_fk(BASE, PLAT, L + s, poses + 0.01, sag_offset=lambda p: np.broadcast_to(s, p.shape[:-1] + (6,)))
    np.testing.assert_allclose(tr.pose_error(fk2.poses, poses), 0, atol=1e-9)


# --------------------------------------------------------------------------------------
# Eqs. (50)-(51) by finite differences of the exact (least-squares) FK
# --------------------------------------------------------------------------------------
def test_J_l_inverse_columns_finite_differences():
    jac = ac.error_jacobians(BASE, PLAT, POSE)
    eps = 1e-4
    for i in range(6):
        dl = np.zeros(6)
        dl[i] = eps
        col = (lsq_fk(BASE, PLAT, lengths0() + dl, POSE) - lsq_fk(BASE, PLAT, lengths0() - dl, POSE)) / (2 * eps)
        np.testing.assert_allclose(col, jac.J_l_inv[:, i], atol=1e-6 * np.abs(jac.J_l_inv).max())


def test_J_p_columns_finite_differences():
    jac = ac.error_jacobians(BASE, PLAT, POSE)
    eps = 1e-4
    for c in range(36):
        i, j = divmod(c, 6)
        db, da = np.zeros((6, 3)), np.zeros((6, 3))
        (db if j < 3 else da)[i, j % 3] = eps
        plus = lsq_fk(BASE + da, PLAT + db, lengths0(), POSE)
        minus = lsq_fk(BASE - da, PLAT - db, lengths0(), POSE)
        np.testing.assert_allclose((plus - minus) / (2 * eps), jac.J_p[:, c], atol=1e-6 * np.abs(jac.J_p).max())


def test_linearisation_error_is_second_order():
    jac = ac.error_jacobians(BASE, PLAT, POSE)
    rng = np.random.default_rng(5)
    dl0, db0, da0 = rng.normal(size=6), rng.normal(size=(6, 3)), rng.normal(size=(6, 3))
    errs = []
    for s in (0.02, 0.01):
        dl, db, da = s * dl0, 0.1 * s * db0, 0.1 * s * da0
        exact = lsq_fk(BASE + da, PLAT + db, lengths0() + dl, POSE)
        lin = jac.J_l_inv @ dl + jac.J_p @ np.hstack([db, da]).ravel()
        errs.append(np.linalg.norm(exact - lin) / np.linalg.norm(exact))
    assert errs[0] < 0.02
    assert errs[0] / errs[1] == pytest.approx(2.0, rel=0.15)  # relative error ~ s: 2nd order


# --------------------------------------------------------------------------------------
# worst case (Eq. 49)
# --------------------------------------------------------------------------------------
def independent_bound(pose, dl, dp):
    """Eqs. (49)-(51) rebuilt in the test from cable_jacobian with explicit loops."""
    J = cable_jacobian(BASE, PLAT, pose)
    R = Rotation.from_euler("ZYX", pose[3:]).as_matrix()
    u = J[:, :3]
    D = np.zeros((6, 36))
    for i in range(6):
        for k in range(3):
            D[i, 6 * i + k] = u[i] @ R[:, k]
            D[i, 6 * i + 3 + k] = -u[i, k]
    Ji = np.linalg.inv(J)
    return np.abs(Ji).sum(1) * dl + np.abs(Ji @ D).sum(1) * dp


def test_accuracy_bound_matches_independent_build_and_is_batched():
    poses = tr.fast_2001_trajectory(np.linspace(0, 200, 5))
    b = ac.accuracy_bound(BASE, PLAT, poses)
    assert b.worst.shape == (5, 6)
    for k, p in enumerate(poses):
        np.testing.assert_allclose(b.worst[k], independent_bound(p, 0.10, 0.01), rtol=1e-12)
        np.testing.assert_allclose(ac.accuracy_bound(BASE, PLAT, p).worst, b.worst[k], rtol=1e-13)
    np.testing.assert_allclose(b.worst, b.from_lengths + b.from_anchors)


def test_bound_is_attained_by_sign_pattern_under_exact_fk():
    jac = ac.error_jacobians(BASE, PLAT, POSE)
    for scale, rel in ((0.1, 0.015), (1.0, 0.12)):
        dl, dp = 0.10 * scale, 0.01 * scale
        bound = ac.accuracy_bound(BASE, PLAT, POSE, dl=dl, dp=dp).worst
        exact = np.zeros(6)
        for k in range(6):
            sl = np.sign(jac.J_l_inv[k]) * dl
            sp = (np.sign(jac.J_p[k]) * dp).reshape(6, 6)
            exact[k] = abs(lsq_fk(BASE + sp[:, 3:], PLAT + sp[:, :3], lengths0() + sl, POSE)[k])
        np.testing.assert_allclose(exact, bound, rtol=rel)
        # the module's own nonlinear corner evaluation agrees with the least-squares oracle
        _, attained = ac.worst_corner_fk(BASE, PLAT, POSE, dl=dl, dp=dp)
        np.testing.assert_allclose(attained, exact, rtol=1e-7)
    # at Su's full tolerances the linear bound is noticeably optimistic for x and roll
    assert exact[0] > 1.05 * bound[0]


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2**31 - 1))
def test_random_errors_within_tolerance_stay_below_bound(seed):
    rng = np.random.default_rng(seed)
    dl, dp = 0.10, 0.01
    bound = ac.accuracy_bound(BASE, PLAT, POSE, dl=dl, dp=dp).worst
    e_l = rng.uniform(-dl, dl, 6)
    e_p = rng.uniform(-dp, dp, (6, 6))
    exact = lsq_fk(BASE + e_p[:, 3:], PLAT + e_p[:, :3], lengths0() + e_l, POSE)
    assert np.all(np.abs(exact) <= bound * 1.12)  # nonlinear excess at corners < ~10 %


def test_separate_base_and_platform_tolerances():
    only_base = ac.accuracy_bound(BASE, PLAT, POSE, dl=0.0, dp_platform=0.0, dp_base=0.01).worst
    only_plat = ac.accuracy_bound(BASE, PLAT, POSE, dl=0.0, dp_platform=0.01, dp_base=0.0).worst
    both = ac.accuracy_bound(BASE, PLAT, POSE, dl=0.0, dp=0.01).worst
    np.testing.assert_allclose(only_base + only_plat, both, rtol=1e-12)
    # base-anchor errors enter like length errors of u_i . da_i: bound <= dp * sqrt(3) * sum|J^-1|
    jl = np.abs(ac.error_jacobians(BASE, PLAT, POSE).J_l_inv).sum(1)
    assert np.all(only_base <= np.sqrt(3) * 0.01 * jl * (1 + 1e-12))


# --------------------------------------------------------------------------------------
# the printed E_max (Eq. 53)
# --------------------------------------------------------------------------------------
def test_lower_bounds_hold_and_printed_emax_violates_them():
    poses = tr.fast_2001_trajectory(np.linspace(0, 200, 11))
    b = ac.accuracy_bound(BASE, PLAT, poses, dl=0.10, dp=0.0).worst
    pose_lb, uni = ac.worst_case_lower_bounds(BASE, PLAT, poses, dl=0.10)
    assert np.all(b >= pose_lb * (1 - 1e-12)) and np.all(pose_lb >= uni * (1 - 1e-12))
    np.testing.assert_allclose(uni, [0.1, 0.1, 0.1, 0.1 / 3, 0.1 / 3, 0.1 / 3])
    # printed x = 5.94 cm and third orientation 0.0047 rad are below any worst-case bound
    assert ac.SU2001_EMAX_SI[0] < uni[0] and ac.SU2001_EMAX_SI[5] < uni[5]


def test_fast_emax_computed_honestly():
    emax = ac.su2001_emax()
    t = np.linspace(0, 200, 201)
    ref = np.max([independent_bound(p, 0.10, 0.01) for p in tr.fast_2001_trajectory(t)], axis=0)
    np.testing.assert_allclose(emax, ref, rtol=1e-12)
    # position components all below the fine platform's 50 cm, all above 10 cm (lower bound)
    assert np.all(emax[:3] < 0.50) and np.all(emax[:3] > 0.10)
    # far from the print (z printed as the largest, here it is the smallest position error)
    assert emax[2] < emax[0] and ac.SU2001_EMAX_SI[2] > ac.SU2001_EMAX_SI[0]


def test_euler_error_conversion():
    dx = np.array([0, 0, 0, 1e-3, -2e-3, 0.5e-3])
    de = ac.euler_errors(POSE, dx)
    R0 = Rotation.from_euler("ZYX", POSE[3:])
    R1 = Rotation.from_rotvec(dx[3:]) * R0
    np.testing.assert_allclose(de[3:], R1.as_euler("ZYX") - POSE[3:], atol=1e-5)


def test_reproduction_values():
    entries = [papers.entry(item) for item in ac.VALUES]
    assert {e["source"] for e in entries} == {"Su2001", "H4chapter"}
    (h4,) = [e for e in entries if e["source"] == "H4chapter"]
    np.testing.assert_allclose(ac.VALUES[h4["item"]](), h4["published"], atol=2e-3)


# --------------------------------------------------------------------------------------
# Monte Carlo
# --------------------------------------------------------------------------------------
def analytic_rms(pose, sl, sp):
    """Anchor errors act through u.R db - u.da per cable; with isotropic independent errors
    of std sp each term has variance sp^2 (|R^T u| = |u| = 1), so cable i sees an
    equivalent length error of variance sl^2 + 2 sp^2, independent across cables."""
    Ji = np.linalg.inv(cable_jacobian(BASE, PLAT, pose))
    return np.sqrt((Ji**2) @ np.full(6, sl**2 + 2 * sp**2))


@pytest.mark.parametrize("dist", ["normal", "uniform"])
def test_monte_carlo_linear_rms_matches_analytic(dist):
    sl, sp = 0.03, 0.003
    mc = ac.monte_carlo_accuracy(BASE, PLAT, POSE, n=20000, sigma_l=sl, sigma_p=sp, seed=1, distribution=dist)
    ref = analytic_rms(POSE, sl, sp)
    np.testing.assert_allclose(mc.rms, ref, rtol=0.03)
    se = mc.convergence["stderr"][-1]
    assert np.all(np.abs(mc.rms - ref) < 5 * se)
    assert mc.rms_position == pytest.approx(np.sqrt(np.sum(ref[:3] ** 2)), rel=0.03)


def test_monte_carlo_percentiles_gaussian():
    sl, sp = 0.03, 0.003
    mc = ac.monte_carlo_accuracy(BASE, PLAT, POSE, n=20000, sigma_l=sl, sigma_p=sp, seed=2, percentiles=(50, 95))
    ref = analytic_rms(POSE, sl, sp)
    np.testing.assert_allclose(mc.percentiles[95], halfnorm.ppf(0.95) * ref, rtol=0.04)
    np.testing.assert_allclose(mc.percentiles[50], halfnorm.ppf(0.50) * ref, rtol=0.04)


def test_monte_carlo_fk_agrees_with_linear_and_is_deterministic():
    kw = dict(n=1500, sigma_l=0.01, sigma_p=0.001, seed=11)
    lin = ac.monte_carlo_accuracy(BASE, PLAT, POSE, method="linear", **kw)
    fk = ac.monte_carlo_accuracy(BASE, PLAT, POSE, method="fk", **kw)
    assert fk.converged.all()
    # second-order terms are ~ rotation angle (1e-2) relative
    np.testing.assert_allclose(fk.samples, lin.samples, atol=0.03 * np.abs(lin.samples).max())
    np.testing.assert_allclose(fk.rms, lin.rms, rtol=0.01)
    again = ac.monte_carlo_accuracy(BASE, PLAT, POSE, method="fk", **kw)
    np.testing.assert_array_equal(fk.samples, again.samples)
    other = ac.monte_carlo_accuracy(BASE, PLAT, POSE, method="fk", **{**kw, "seed": 12})
    assert not np.allclose(other.samples, fk.samples)


def test_monte_carlo_convergence_and_requirement():
    mc = ac.monte_carlo_accuracy(BASE, PLAT, POSE, n=8000, seed=4)
    conv = mc.convergence
    assert conv["n"][-1] == 8000 and np.all(np.diff(conv["n"]) > 0)
    np.testing.assert_allclose(conv["rms"][-1], mc.rms)
    assert np.all(conv["stderr"][-1] < conv["stderr"][1])
    # Su's tolerances (10 cm / 1 cm as 3 sigma) miss the 10 mm RMS requirement by far
    assert mc.meets_requirement is False and mc.rms_position > 0.03
    s = mc.sigma_scale_for_requirement
    scaled = ac.monte_carlo_accuracy(BASE, PLAT, POSE, n=8000, seed=4, sigma_l=0.1 / 3 * s, sigma_p=0.01 / 3 * s)
    assert scaled.rms_position == pytest.approx(0.010, rel=1e-9)  # same seed, linear model


# --------------------------------------------------------------------------------------
# H4
# --------------------------------------------------------------------------------------
H4 = ac.h4_chapter_example()
H4POSE = np.array([5.0, -5.0, -30.0, np.pi / 6])


def test_h4_preset_origin_and_eq33():
    np.testing.assert_allclose(h4_ik(pose=np.array([0, 0, -42.0, 0]), **H4), 0, atol=1e-12)
    # chapter Eq. (33): q at (5, -5, -30, pi/6)
    np.testing.assert_allclose(h4_ik(pose=H4POSE, **H4), [13.021, -7.488, 9.679, 15.770], atol=5e-4)
    fk = ac.h4_fk_newton(q=np.array([13.021, -7.488, 9.679, 15.770]), pose0=np.array([4, -4, -31, 0.5]), **H4)
    assert fk.converged
    np.testing.assert_allclose(fk.poses, [5, -5, -30, 0.524], atol=2e-3)


def lsq_h4(P, M, q, x0):
    def res(x):
        return ac.h4_closure(H4["h"], H4["d"], P, H4["rail_dirs"], M, q, x)

    return least_squares(res, x0, xtol=1e-15, ftol=1e-15, gtol=1e-15).x


def test_h4_error_jacobians_finite_differences():
    G = ac.h4_error_jacobians(pose=H4POSE, **H4)
    q0 = h4_ik(pose=H4POSE, **H4)
    P0, M0 = H4["rail_origins"], H4["rod_lengths"]
    eps = 1e-5
    for i in range(4):
        e = np.zeros(4)
        e[i] = eps
        col = (lsq_h4(P0, M0, q0 + e, H4POSE) - lsq_h4(P0, M0, q0 - e, H4POSE)) / (2 * eps)
        np.testing.assert_allclose(col, G.G_q[:, i], atol=1e-6)
        col = (lsq_h4(P0, M0 + e, q0, H4POSE) - lsq_h4(P0, M0 - e, q0, H4POSE)) / (2 * eps)
        np.testing.assert_allclose(col, G.G_M[:, i], atol=1e-6)
        for j in range(3):
            dP = np.zeros((4, 3))
            dP[i, j] = eps
            col = (lsq_h4(P0 + dP, M0, q0, H4POSE) - lsq_h4(P0 - dP, M0, q0, H4POSE)) / (2 * eps)
            np.testing.assert_allclose(col, G.G_P[:, 3 * i + j], atol=1e-6)
    # dX/dq is the inverse of the inverse Jacobian of Eq. (35)
    np.testing.assert_allclose(G.G_q, np.linalg.inv(h4_inverse_jacobian(pose=H4POSE, **H4)), atol=1e-10)


def test_h4_bound_and_monte_carlo():
    tol = dict(dq=0.01, dM=0.02, dP=0.01)
    worst, parts = ac.h4_accuracy_bound(pose=H4POSE, **tol, **H4)
    np.testing.assert_allclose(worst, sum(parts.values()))
    rng = np.random.default_rng(9)
    q0 = h4_ik(pose=H4POSE, **H4)
    for _ in range(20):
        dq, dM, dP = rng.uniform(-1, 1, 4) * 0.01, rng.uniform(-1, 1, 4) * 0.02, rng.uniform(-1, 1, (4, 3)) * 0.01
        x = lsq_h4(H4["rail_origins"] + dP, H4["rod_lengths"] + dM, q0 + dq, H4POSE)
        assert np.all(np.abs(x - H4POSE) <= worst * 1.02)
    kw = dict(n=4000, sigma_q=0.005, sigma_M=0.01, sigma_P=0.005, seed=3)
    fk = ac.h4_monte_carlo_accuracy(pose=H4POSE, method="fk", **kw, **H4)
    lin = ac.h4_monte_carlo_accuracy(pose=H4POSE, method="linear", **kw, **H4)
    assert fk.converged.all()
    np.testing.assert_allclose(fk.rms, lin.rms, rtol=0.01)
    G = ac.h4_error_jacobians(pose=H4POSE, **H4)
    ref = np.sqrt(0.005**2 * (G.G_q**2).sum(1) + 0.01**2 * (G.G_M**2).sum(1) + 0.005**2 * (G.G_P**2).sum(1))
    np.testing.assert_allclose(lin.rms, ref, rtol=0.04)
