"""Kinematic accuracy (Rust) against the pure-numpy reference and analytic results.

Oracles: ``reference.accuracy`` (Su et al. Eqs. 49-51, Newton FK, H4 closure FK),
the geometry-free lower bound of docs/derivations/accuracy_control.md §2.3, the analytic
covariance of a linear map of independent errors, and the printed Eq. (53) values.
"""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import parakin as pk
from parakin import _core
from parakin.errors import InputError, NonFiniteError, ShapeError, UnreachablePoseError
from reference import accuracy as ra
from reference import trajectory as rt
from reference.kinematics import cable_ik, h4_ik

CR = pk.CableRobot.fast_2001()
H4 = pk.H4.chapter_example()
BASE, PLAT = rt.fast_2001_geometry()
EX = ra.h4_chapter_example()

pose_strategy = st.tuples(
    st.floats(-20, 20), st.floats(-20, 20), st.floats(-170, -130),
    st.floats(-0.2, 0.2), st.floats(-0.2, 0.2), st.floats(-0.2, 0.2),
).map(np.array)


def test_preset_geometry_matches_reference():
    np.testing.assert_allclose(CR.base, BASE, atol=1e-12)
    np.testing.assert_allclose(CR.platform, PLAT, atol=1e-12)


@given(pose_strategy, st.floats(0.0, 0.2), st.floats(0.0, 0.05))
def test_bound_matches_reference(pose, dl, dp):
    b = CR.accuracy_bound(pose, dl=dl, dp=dp)
    r = ra.accuracy_bound(BASE, PLAT, pose, dl=dl, dp=dp)
    np.testing.assert_allclose(b.worst, r.worst, rtol=1e-9, atol=1e-14)
    np.testing.assert_allclose(b.from_lengths, r.from_lengths, rtol=1e-9, atol=1e-14)
    np.testing.assert_allclose(b.from_anchors, r.from_anchors, rtol=1e-9, atol=1e-14)
    # geometry-free lower bound (§2.3): every position component >= dl, orientation >= dl/|b|
    assert np.all(b.from_lengths[:3] >= dl * (1 - 1e-12))
    assert np.all(b.from_lengths[3:] >= dl / 3.0 * (1 - 1e-12))


def test_bound_per_cable_and_separate_anchor_tolerances():
    pose = rt.fast_2001_trajectory(80.0)
    dl = np.linspace(0.05, 0.15, 6)
    dpp = np.linspace(0.001, 0.006, 18).reshape(6, 3)
    dpb = np.linspace(0.01, 0.02, 18).reshape(6, 3)
    b = CR.accuracy_bound(pose, dl=dl, dp_platform=dpp, dp_base=dpb)
    r = ra.accuracy_bound(BASE, PLAT, pose, dl=dl, dp_platform=dpp, dp_base=dpb)
    np.testing.assert_allclose(b.worst, r.worst, rtol=1e-10)


def test_fast_emax_along_trajectory_against_reference_and_docs():
    t = np.linspace(0.0, 200.0, 201)
    tr = pk.Trajectory(t, pk.fast_2001_trajectory(t))
    al = CR.accuracy_along(tr)
    np.testing.assert_allclose(al.emax, ra.su2001_emax(), rtol=1e-10)
    # documented values (accuracy_control.md §2.4): 29.72, 37.23, 25.54 cm, 0.2164, 0.1648, 0.0811
    got = al.emax * [100, 100, 100, 1, 1, 1]
    assert np.all(np.abs(got - [29.72, 37.23, 25.54, 0.2164, 0.1648, 0.0811]) <= [0.005] * 3 + [5e-5] * 3), got
    np.testing.assert_array_equal(al.argmax_time[[0, 1, 2]], [0.0, 200.0, 0.0])
    # the printed E_max violates the lower bounds (x < 10 cm, third orientation < 0.033 rad)
    assert pk.cable.accuracy.SU2001_EMAX_SI[0] < 0.10 and pk.cable.accuracy.SU2001_EMAX_SI[5] < 0.1 / 3


def test_bound_batch_status_and_threads_bitwise():
    rng = np.random.default_rng(3)
    P = rt.FAST_HOME + rng.uniform(-1, 1, (700, 6)) * [20, 20, 20, 0.2, 0.2, 0.2]
    P[5, 2] = np.nan
    a = CR.accuracy_bound(P, threads=1)
    b = CR.accuracy_bound(P, threads=2)
    assert a.worst.shape == (700, 6)
    assert a.status[5] == pk.Status.INVALID_INPUT and np.isnan(a.worst[5]).all()
    assert np.sum(a.status != 0) == 1
    assert a.worst.tobytes() == b.worst.tobytes()
    # a zero-length cable: the platform anchor on the base anchor
    pose = np.r_[BASE[0] - PLAT[0], 0, 0, 0]
    assert CR.accuracy_bound(pose[None]).status[0] == pk.Status.SINGULAR


def test_bad_inputs_raise_typed_errors():
    with pytest.raises(NonFiniteError):
        CR.accuracy_bound([0, 0, np.nan, 0, 0, 0])
    with pytest.raises(ShapeError):
        CR.accuracy_bound(np.zeros(5))
    with pytest.raises(InputError):
        CR.accuracy_bound(rt.FAST_HOME, dl=-0.1)
    with pytest.raises(ShapeError):
        CR.accuracy_bound(rt.FAST_HOME, dl=np.ones(4))
    with pytest.raises(InputError):
        CR.monte_carlo_accuracy(rt.FAST_HOME, n=10, method="exact")
    with pytest.raises(InputError):
        CR.monte_carlo_accuracy(rt.FAST_HOME, n=0)
    with pytest.raises(InputError):
        CR.monte_carlo_accuracy(rt.FAST_HOME, n=10, seed=-1)
    with pytest.raises(UnreachablePoseError):
        H4.accuracy_bound([500.0, 0, -42, 0])
    with pytest.raises(UnreachablePoseError):
        H4.monte_carlo_accuracy([500.0, 0, -42, 0], n=10)
    with pytest.raises(ShapeError):
        _core.cable_accuracy_bound(CR._model, np.zeros((2, 6)), np.zeros(5), np.zeros(18), np.zeros(18))


# --------------------------------------------------------------------------------------
# Monte Carlo
# --------------------------------------------------------------------------------------
def test_monte_carlo_fk_equals_reference_fk_on_the_same_draws():
    pose = rt.fast_2001_trajectory(150.0)
    mc = CR.monte_carlo_accuracy(pose, n=300, method="fk", seed=11, return_draws=True)
    d = mc.draws
    dl, db, da = d[:, :6], d[:, 6:24].reshape(-1, 6, 3), d[:, 24:].reshape(-1, 6, 3)
    L0 = cable_ik(BASE, PLAT, pose)[0]
    fk = ra.cable_fk(BASE + da, PLAT + db, L0 + dl, pose)
    assert np.all(fk.converged) and np.all(mc.status == 0)
    np.testing.assert_allclose(mc.samples, rt.pose_error(fk.poses, pose), atol=1e-9)
    # and the linear method is J_l^-1 dl + J_p dp on the same draws
    lin = CR.monte_carlo_accuracy(pose, n=300, method="linear", seed=11, return_draws=True)
    np.testing.assert_array_equal(lin.draws, d)
    jac = ra.error_jacobians(BASE, PLAT, pose)
    dpv = np.concatenate([db, da], axis=-1).reshape(-1, 36)
    np.testing.assert_allclose(lin.samples, dl @ jac.J_l_inv.T + dpv @ jac.J_p.T, atol=1e-12)


@pytest.mark.parametrize("dist", ["normal", "uniform"])
def test_monte_carlo_rms_matches_linear_covariance(dist):
    sl, sp = 0.03, 0.004
    mc = CR.monte_carlo_accuracy(rt.FAST_HOME, n=20000, sigma_l=sl, sigma_p=sp, seed=2, distribution=dist,
                                 requirement_rms=0.010, return_draws=True)
    cov = ra.linear_covariance(BASE, PLAT, rt.FAST_HOME, sl, sp)
    np.testing.assert_allclose(mc.rms, np.sqrt(np.diag(cov)), rtol=0.03)
    np.testing.assert_allclose(mc.linear_rms, np.sqrt(np.diag(cov)), rtol=1e-9)
    # draws have the requested standard deviations
    np.testing.assert_allclose(mc.draws[:, :6].std(), sl, rtol=0.02)
    np.testing.assert_allclose(mc.draws[:, 6:].std(), sp, rtol=0.02)
    if dist == "uniform":
        assert np.abs(mc.draws[:, :6]).max() <= np.sqrt(3) * sl
    # requirement check and the sigma scale (linear model: RMS scales with sigma)
    assert mc.meets_requirement is (mc.rms_position <= 0.010)
    assert mc.sigma_scale_for_requirement == pytest.approx(0.010 / mc.rms_position)
    # convergence: last running value is the final estimate, standard errors shrink ~ 1/sqrt(n)
    c = mc.convergence
    assert c["n"][-1] == 20000 and c["rms_position"][-1] == pytest.approx(mc.rms_position)
    assert c["stderr_position"][-1] < c["stderr_position"][2]
    # the bound beside it: 3-sigma worst case of the linear model covers the 99th percentile
    assert np.all(mc.bound.worst >= mc.percentiles[99.0])


def test_monte_carlo_fast_default_vs_requirement_docs():
    # accuracy_control.md §2.6: FAST at home, Su's tolerances as 3 sigma -> 56 mm RMS position
    mc = CR.monte_carlo_accuracy(rt.FAST_HOME, n=20000, requirement_rms=0.010, seed=0)
    assert mc.rms_position == pytest.approx(0.056, abs=0.002)
    assert mc.meets_requirement is False
    assert mc.sigma_scale_for_requirement == pytest.approx(0.178, abs=0.008)


def test_monte_carlo_deterministic_and_thread_independent():
    a = CR.monte_carlo_accuracy(rt.FAST_HOME, n=1000, method="fk", seed=4, threads=1)
    b = CR.monte_carlo_accuracy(rt.FAST_HOME, n=1000, method="fk", seed=4, threads=2)
    c = CR.monte_carlo_accuracy(rt.FAST_HOME, n=500, method="fk", seed=4, threads=2)
    d = CR.monte_carlo_accuracy(rt.FAST_HOME, n=1000, method="fk", seed=5)
    assert a.samples.tobytes() == b.samples.tobytes()
    # the summary (parallel per column) too, bit for bit
    assert a.rms.tobytes() == b.rms.tobytes() and a.rms_position == b.rms_position
    for q in (50.0, 95.0, 99.0):
        assert a.percentiles[q].tobytes() == b.percentiles[q].tobytes()
        assert a.percentiles["position"][q] == b.percentiles["position"][q]
    for key in ("rms", "stderr", "rms_position", "stderr_position"):
        assert a.convergence[key].tobytes() == b.convergence[key].tobytes(), key
    # counter-based: the first 500 samples do not depend on n
    assert a.samples[:500].tobytes() == c.samples.tobytes()
    assert not np.allclose(a.samples, d.samples)


def test_h4_bound_matches_reference():
    rng = np.random.default_rng(1)
    P = H4.home + np.c_[rng.uniform(-10, 10, (50, 3)), rng.uniform(-0.6, 0.6, (50, 1))]
    P = np.vstack([P, [5.0, -5.0, -30.0, np.pi / 6]])
    b = H4.accuracy_bound(P, dq=0.01, dM=0.02, dP=0.005)
    ok = b.status == 0
    assert ok.sum() > 40
    w, parts = ra.h4_accuracy_bound(pose=P[ok], dq=0.01, dM=0.02, dP=0.005, **EX)
    np.testing.assert_allclose(b.worst[ok], w, rtol=1e-9)
    np.testing.assert_allclose(b.rail_position[ok], parts["rail_position"], rtol=1e-9)
    # docs §2.7: worst case at the Eq. (33) pose with 0.01 everywhere = [0.052, 0.057, 0.048, 0.0083]
    one = H4.accuracy_bound([5.0, -5.0, -30.0, np.pi / 6])
    assert np.all(np.abs(one.worst - [0.052, 0.057, 0.048, 0.0083]) <= [6e-4, 6e-4, 6e-4, 6e-5]), one.worst


def test_h4_monte_carlo_fk_equals_reference_on_the_same_draws():
    pose = np.array([5.0, -5.0, -30.0, np.pi / 6])
    mc = H4.monte_carlo_accuracy(pose, n=400, seed=3, return_draws=True)
    d = mc.draws
    dq, dM, dP = d[:, :4], d[:, 4:8], d[:, 8:].reshape(-1, 4, 3)
    q0 = h4_ik(EX["h"], EX["d"], EX["rail_origins"], EX["rail_dirs"], EX["rod_lengths"], pose)
    fk = ra.h4_fk_newton(EX["h"], EX["d"], EX["rail_origins"] + dP, EX["rail_dirs"], EX["rod_lengths"] + dM, q0 + dq, pose)
    assert np.all(fk.converged) and np.all(mc.status == 0)
    np.testing.assert_allclose(mc.samples, fk.poses - pose, atol=1e-9)
    lin = H4.monte_carlo_accuracy(pose, n=20000, seed=3, method="linear")
    np.testing.assert_allclose(lin.rms, lin.linear_rms, rtol=0.03)
    # docs §2.7: FK and linear RMS agree to about 1 %
    np.testing.assert_allclose(mc.rms, lin.linear_rms, rtol=0.15)


def test_straight_line_fk_inverts_ik_and_flags_bad_rows():
    rng = np.random.default_rng(0)
    P = rt.FAST_HOME + rng.uniform(-1, 1, (50, 6)) * [10, 10, 10, 0.1, 0.1, 0.1]
    L = cable_ik(BASE, PLAT, P)[0]
    L[3, 0] = np.nan
    poses, res, status = _core.accuracy_cable_fk(CR._model, L, rt.FAST_HOME[None, :])
    assert status[3] == pk.Status.INVALID_INPUT
    ok = np.arange(50) != 3
    assert np.all(status[ok] == 0)
    np.testing.assert_allclose(rt.pose_error(poses[ok], P[ok]), 0, atol=1e-9)


# --------------------------------------------------------------------------------------
# straight cables where the cables sag
# --------------------------------------------------------------------------------------
def test_sag_effect_uses_the_catenary_and_is_consistent():
    from reference import catenary as cat

    poses = pk.fast_2001_trajectory(np.array([0.0, 200.0]))
    se = CR.sag_effect(poses)
    base, plat, mass, q = cat.fast_2001_geometry()
    ref = cat.approximation_error(base, plat, mass, q, poses)
    np.testing.assert_allclose(se.delta_l, ref, rtol=1e-9)
    # documented (catenary reference): about 0.44 m at home, every cable
    np.testing.assert_allclose(se.delta_l[0], 0.44, atol=0.01)
    # exact straight-line FK of the shortened chords matches -J^-1 dl to first order
    J = CR.jacobian(poses)
    lin = -np.linalg.solve(J, se.delta_l[..., None])[..., 0]
    np.testing.assert_allclose(se.pose_error_linear, lin, rtol=1e-10)
    for k in range(2):
        p = poses[k, :3] + se.pose_error_fk[k, :3]
        R = rt.rotvec_to_matrix(se.pose_error_fk[k, 3:]) @ rt.pose_to_rotation(poses[k])
        chord = np.linalg.norm(p + plat @ R.T - base, axis=1)
        np.testing.assert_allclose(chord, CR.ik(poses[k]) - se.delta_l[k], atol=1e-8)
    # first order agreement where the sag is small relative to the geometry (home)
    np.testing.assert_allclose(se.pose_error_fk[0], se.pose_error_linear[0], atol=0.05 * np.abs(se.pose_error_linear[0]).max())
    assert np.all(se.status == 0)
    assert np.all(se.bound >= np.abs(se.pose_error_linear) - 1e-12)


def _numpy_summary(samples, qs):
    """The Monte Carlo statistics written directly in numpy (the oracle of mc_summary)."""
    n = len(samples)
    sq = samples**2
    pos_sq = sq[:, [0, 1, 2]].sum(-1)
    per = np.percentile(np.abs(samples), qs, axis=0)
    per_pos = np.percentile(np.sqrt(pos_sq), qs)
    ns = np.unique(np.clip(np.round(np.geomspace(min(10, n), n, 16)).astype(int), 1, n))
    csum, csum2 = np.cumsum(sq, axis=0), np.cumsum(sq**2, axis=0)
    psum, psum2 = np.cumsum(pos_sq), np.cumsum(pos_sq**2)
    rows = []
    with np.errstate(invalid="ignore", divide="ignore"):
        for k in ns:
            ms = csum[k - 1] / k
            var = (csum2[k - 1] - k * ms**2) / (k - 1) if k > 1 else np.full_like(ms, np.nan)
            pm = psum[k - 1] / k
            pv = (psum2[k - 1] - k * pm**2) / (k - 1) if k > 1 else np.nan
            rows.append((np.sqrt(ms), np.sqrt(np.maximum(var, 0)) / (2 * np.sqrt(ms) * np.sqrt(k)), np.sqrt(pm),
                         np.sqrt(max(pv, 0.0)) / (2 * np.sqrt(pm) * np.sqrt(k)) if k > 1 else np.nan))
    conv = {"n": ns, "rms": np.array([r[0] for r in rows]), "stderr": np.array([r[1] for r in rows]),
            "rms_position": np.array([r[2] for r in rows]), "stderr_position": np.array([r[3] for r in rows])}
    return np.sqrt(sq.mean(0)), float(np.sqrt(pos_sq.mean())), per, per_pos, conv


@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("n", [1, 2, 7, 129, 1001, 20000])
def test_monte_carlo_summary_is_numpys_bit_for_bit(n, threads):
    # one task per component and one for the position: any thread count gives numpy's bits
    from parakin._accuracy import _summarise
    rng = np.random.default_rng(n)
    samples = rng.standard_normal((n, 6)) * [1e-2, 2e-2, 3e-2, 1e-3, 1e-3, 2e-3]
    samples[::3] = np.round(samples[::3], 3)  # ties among the order statistics
    status = np.where(rng.random(n) < 0.1, 3, 0).astype(np.uint8)
    status[0] = 0
    samples[status != 0] = np.nan  # failed samples carry NaN and must be skipped
    qs = (0.0, 12.5, 50.0, 50.0, 95.0, 99.0, 99.99, 100.0)
    rms, rms_pos, pct, conv, meets, scale = _summarise(samples, status, [0, 1, 2], qs, 0.01, threads)
    r_rms, r_pos, r_per, r_per_pos, r_conv = _numpy_summary(samples[status == 0], qs)
    np.testing.assert_array_equal(rms, r_rms)
    assert rms_pos == r_pos
    for i, q in enumerate(qs):
        np.testing.assert_array_equal(pct[q], r_per[i])
        assert pct["position"][q] == r_per_pos[i]
    for key in ("n", "rms", "stderr", "rms_position", "stderr_position"):
        np.testing.assert_array_equal(conv[key], r_conv[key], err_msg=key)
    assert meets is (r_pos <= 0.01)


@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("n", [1, 2, 10, 11, 999, 4000])
@pytest.mark.parametrize("method", ["linear", "fk"])
def test_monte_carlo_result_from_one_rust_call_is_numpys(n, method, threads):
    # the summary, the linear RMS and the bound come from the same Rust call as the
    # samples: the statistics are numpy's on the OK samples bit for bit (the checkpoints
    # included), the linear RMS the analytic covariance of the linear map, the bound Su's
    # at 3 sigma of the same robot and pose
    pose = CR.home + np.array([0.4, -0.3, 1.0, 0.01, -0.02, 0.015])
    sl, sp = 0.3, 0.03  # 9x Su's tolerances: the FK takes its fallback on some samples
    qs = (50.0, 95.0, 99.0, 0.0, 100.0)
    mc = CR.monte_carlo_accuracy(pose, n=n, sigma_l=sl, sigma_p=sp, seed=5, method=method, requirement_rms=0.05,
                                 percentiles=qs, threads=threads)
    ok = mc.status == 0
    r_rms, r_pos, r_per, r_per_pos, r_conv = _numpy_summary(mc.samples[ok], qs)
    np.testing.assert_array_equal(mc.rms, r_rms)
    assert mc.rms_position == r_pos
    for i, q in enumerate(qs):
        np.testing.assert_array_equal(mc.percentiles[q], r_per[i])
        assert mc.percentiles["position"][q] == r_per_pos[i]
    for key in ("n", "rms", "stderr", "rms_position", "stderr_position"):
        np.testing.assert_array_equal(mc.convergence[key], r_conv[key], err_msg=key)
        assert mc.convergence[key].dtype == r_conv[key].dtype, key
    assert mc.meets_requirement is (r_pos <= 0.05) and mc.sigma_scale_for_requirement == 0.05 / r_pos
    np.testing.assert_allclose(mc.linear_rms, np.sqrt(np.diag(ra.linear_covariance(BASE, PLAT, pose, sl, sp))),
                               rtol=1e-12)
    b = CR.accuracy_bound(pose, 3 * sl, 3 * sp)
    for a, w in ((mc.bound.worst, b.worst), (mc.bound.from_lengths, b.from_lengths),
                 (mc.bound.from_anchors, b.from_anchors)):
        np.testing.assert_array_equal(a, w)


def test_monte_carlo_checkpoints_are_numpys_geomspace():
    # the running-estimate checkpoints are computed in Rust from the OK count: numpy's
    # geomspace, rounded half to even, clipped and made unique, for every small count and
    # a few large ones
    for n in [*range(1, 400), 999, 1000, 1001, 4095, 10000, 31623, 100000]:
        mc = CR.monte_carlo_accuracy(CR.home, n=n, seed=n, threads=1)
        want = np.unique(np.clip(np.round(np.geomspace(min(10, n), n, 16)).astype(int), 1, n))
        np.testing.assert_array_equal(mc.convergence["n"], want, err_msg=str(n))


def test_monte_carlo_summary_rejects_bad_input():
    from parakin._accuracy import _summarise
    with pytest.raises(InputError, match="no converged"):
        _summarise(np.zeros((3, 6)), np.full(3, 3, np.uint8), [0, 1, 2], (50.0,), None)
    with pytest.raises(Exception, match="checkpoints"):
        _core.mc_summary(np.zeros((3, 6)), np.zeros(3, np.uint8), [0, 1, 2], [50.0], [4])
    with pytest.raises(Exception, match="pos_cols"):
        _core.mc_summary(np.zeros((3, 6)), np.zeros(3, np.uint8), [6], [50.0], [3])
    with pytest.raises(Exception, match="percentiles"):
        _core.mc_summary(np.zeros((3, 6)), np.zeros(3, np.uint8), [0], [101.0], [3])
    with pytest.raises(Exception, match="samples"):
        _core.mc_summary(np.zeros((3, 6)), np.zeros(4, np.uint8), [0], [50.0], [3])


def test_monte_carlo_checkpoints_are_numpys_geomspace_rounded():
    # the running-estimate checkpoints in plain floats against numpy's geomspace (the
    # expression they replace), on every n up to 3000 and on 2000 seeded larger ones
    from parakin._accuracy import _checkpoints

    rng = np.random.default_rng(5)
    for n in [*range(1, 3001), *rng.integers(3001, 10_000_001, 2000).tolist(), 10_000_000]:
        want = np.unique(np.clip(np.round(np.geomspace(min(10, n), n, 16)).astype(int), 1, n))
        got = _checkpoints(int(n))
        assert got.tolist() == want.tolist(), n


def test_monte_carlo_bound_records_the_anchor_tolerances_it_used():
    from parakin.cable.accuracy import cable_accuracy_bound

    cr = pk.CableRobot.fast_2001()
    mc = cr.monte_carlo_accuracy(cr.home, n=50, sigma_l=0.02, sigma_p=0.004, tolerance_factor=2.0)
    want = cable_accuracy_bound(cr, cr.home, 0.04, dp_platform=0.008, dp_base=0.008)
    np.testing.assert_array_equal(mc.bound.worst, want.worst)
    np.testing.assert_array_equal(mc.bound.dp, np.full((6, 3), 0.008))
    mc2 = cr.monte_carlo_accuracy(cr.home, n=50, sigma_platform=0.001, sigma_base=0.003)
    want2 = cable_accuracy_bound(cr, cr.home, 0.1, dp_platform=0.003, dp_base=0.009)
    np.testing.assert_allclose(mc2.bound.worst, want2.worst, rtol=1e-15)
    assert mc2.bound.dp.shape == (2, 6, 3)
    np.testing.assert_allclose(mc2.bound.dp[1], 0.009, rtol=1e-15)


def test_cable_linear_rms_is_the_analytic_linear_covariance():
    # the public analytic RMS (the Monte Carlo result computes its own in Rust now): equal
    # tolerances per cable and per anchor coordinate, against the oracle's covariance
    from parakin.cable.accuracy import cable_linear_rms

    pose = CR.home + np.array([0.4, -0.3, 1.0, 0.01, -0.02, 0.015])
    m = CR.n_cables
    sl, sp = 0.03, 0.004
    got = cable_linear_rms(CR, pose, np.full(m, sl), np.full(3 * m, sp), np.full(3 * m, sp))
    ref = np.sqrt(np.diag(ra.linear_covariance(BASE, PLAT, pose, sl, sp)))
    np.testing.assert_allclose(got, ref, rtol=1e-12)
    # and the Monte Carlo result's linear RMS at the same tolerances agrees with it
    mc = CR.monte_carlo_accuracy(pose, n=16, sigma_l=sl, sigma_p=sp, seed=1)
    np.testing.assert_allclose(mc.linear_rms, got, rtol=1e-12)


@pytest.mark.parametrize("method", ["linear", "fk"])
def test_core_monte_carlo_kernel_is_the_full_calls_samples(method):
    # _core.cable_monte_carlo (the bare kernel) and the one-call _core.cable_monte_carlo_full
    # run the same draws and solves: the same samples, status and draws, bit for bit
    m = CR.n_cables
    pose = CR.home + np.array([0.4, -0.3, 1.0, 0.01, -0.02, 0.015])
    sl, sp = np.full(m, 0.05), np.full(3 * m, 0.01)
    a = _core.cable_monte_carlo(CR._model, pose, 300, sl, sp, sp, 7, "normal", method, True, 1)
    b = _core.cable_monte_carlo_full(CR._model, pose, 300, sl, sp, sp, 7, "normal", method, True, [50.0], 3.0, 2)
    for x, y in zip(a, b[:3]):
        assert x.dtype == y.dtype and x.shape == y.shape
        assert x.tobytes() == y.tobytes()
    assert np.count_nonzero(a[1] == 0) > 250  # mostly OK samples: the comparison is not of NaNs
