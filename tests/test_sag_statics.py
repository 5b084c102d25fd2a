"""Sag-aware statics of the platform (issue 13): force feasibility, tension distribution,
capacity margin and wrench-feasible workspace with catenary / elastic cables, checked
against the independent numpy/scipy oracle ``tests/reference/sag_statics.py``."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import parakin as pk
import parakin._core as _core
from parakin.errors import ConvergenceError, InputError
from parakin.status import Status

import reference.sag_statics as ref

FAST = pk.CableRobot.fast_2001()


def _with_mass(robot, cable_mass=0.1, ea=None):
    return pk.CableRobot(robot.base, robot.platform, robot.mass, robot.com, cable_mass=cable_mass,
                         ea=robot.ea if ea is None else ea, f_min=robot.f_min, f_max=robot.f_max, home=robot.home,
                         name=robot.name)


IPA = _with_mass(pk.load_robot("caspr:IPAnema_2"))
COG = _with_mass(pk.load_robot("caspr:CoGiRo"))


def _q(robot):
    return robot.cable_mass * robot.g


def _weight(robot, pose):
    return pk.cable.forces.gravity_wrench(robot, pose)


offsets = st.tuples(*[st.floats(-1.0, 1.0) for _ in range(6)])


def _pose(robot, off, lin, ang):
    return robot.home + np.array(off) * np.array([lin, lin, lin, ang, ang, ang])


# --- m = 6: FAST ---------------------------------------------------------------------------


@settings(max_examples=8, deadline=None)
@given(offsets)
def test_fast_feasibility_matches_oracle(off):
    pose = _pose(FAST, off, 40.0, 0.05)
    w = _weight(FAST, pose)
    r = FAST.force_feasibility(pose, cables="catenary")
    o = ref.solve(FAST.base, FAST.platform, _q(FAST), pose, w, FAST.f_min, FAST.f_max, step="min-distance")
    assert o["converged"] and r.status in (Status.OK, Status.INFEASIBLE)
    np.testing.assert_allclose(r.unconstrained, o["t"], rtol=1e-7)
    np.testing.assert_allclose(r.horizontal, o["H"], rtol=1e-7)
    # the parakin tensions balance the wrench with the oracle's catenary forces
    res = ref.equilibrium_residual(FAST.base, FAST.platform, _q(FAST), pose, r.horizontal, w)
    assert np.max(np.abs(res)) < 1e-6 * FAST.weight
    feasible = np.all(o["t"] >= o["lo"] - 1e-6) and np.all(o["t"] <= o["hi"] + 1e-6)
    assert r.feasible == feasible


def test_fast_base_tension_and_bounds():
    pose = np.array([20.0, -35.0, -140.0, 0.02, -0.03, 0.05])
    r = FAST.force_feasibility(pose, cables="catenary")
    # inextensible catenary: T_base − T_platform = q (z_base − z_platform) exactly
    R = ref.rot_zyx(*pose[3:])
    dz = FAST.base[:, 2] - (pose[2] + (FAST.platform @ R.T)[:, 2])
    np.testing.assert_allclose(r.tensions_base - r.tensions, _q(FAST) * dz, rtol=1e-8)
    # an upper bound between the platform and the base tension of the heaviest cable
    # makes the pose infeasible with sag (the straight verdict ignores the base end)
    k = int(np.argmax(r.tensions_base))
    fmax = 0.5 * (r.tensions[k] + r.tensions_base[k])
    assert not FAST.force_feasibility(pose, bounds=(0.0, fmax), cables="catenary").feasible
    o = ref.solve(FAST.base, FAST.platform, _q(FAST), pose, _weight(FAST, pose), 0.0, fmax, step="lp")
    assert not o["feasible"]


@settings(max_examples=5, deadline=None)
@given(offsets)
def test_fast_capacity_margin_matches_oracle(off):
    pose = _pose(FAST, off, 30.0, 0.04)
    W = FAST.weight
    lo = np.array([-2e3, -2e3, -W - 1e4, -1e4, -1e4, -1e4])
    hi = np.array([2e3, 2e3, -W + 1e4, 1e4, 1e4, 1e4])
    s = FAST.capacity_margin(pose, lo, hi, bounds=(1e3, 3e5), cables="catenary")
    so, _ = ref.capacity_margin(FAST.base, FAST.platform, _q(FAST), pose, lo, hi, 1e3, 3e5)
    assert s == pytest.approx(so, rel=1e-7, abs=1e-6 * W)


def test_fast_elastic_matches_oracle():
    ea = np.full(6, 2.0e8)
    rob = _with_mass(FAST, FAST.cable_mass, ea=ea)
    pose = np.array([15.0, 25.0, -145.0, 0.01, 0.02, -0.03])
    w = _weight(rob, pose)
    r = rob.force_feasibility(pose, cables="elastic")
    o = ref.solve(rob.base, rob.platform, _q(rob), pose, w, rob.f_min, rob.f_max, model="elastic", EA=ea,
                  step="min-distance")
    np.testing.assert_allclose(r.unconstrained, o["t"], rtol=1e-7)
    # the elastic result differs from the inextensible one, but little (stiff cables)
    c = rob.force_feasibility(pose, cables="catenary")
    d = np.abs(r.unconstrained - c.unconstrained) / c.unconstrained
    assert 0 < d.max() < 1e-2
    # EA -> inf reproduces the inextensible catenary
    stiff = _with_mass(FAST, FAST.cable_mass, ea=np.full(6, 1e15))
    np.testing.assert_allclose(stiff.force_feasibility(pose, cables="elastic").unconstrained, c.unconstrained,
                               rtol=1e-6)


# --- m = 8: IPAnema 2 and CoGiRo (cable mass 0.1 kg/m) ----------------------------------------


@pytest.mark.parametrize("robot,lin", [(IPA, 0.3), (COG, 1.0)], ids=["IPAnema_2", "CoGiRo"])
@settings(max_examples=4, deadline=None)
@given(off=offsets)
def test_m8_tension_distribution_matches_oracle(robot, lin, off):
    pose = _pose(robot, off, lin, 0.05)
    w = _weight(robot, pose)
    r = robot.tension_distribution(pose, method="exact", cables="catenary")
    o = ref.solve(robot.base, robot.platform, _q(robot), pose, w, robot.f_min, robot.f_max, step="qp")
    assert o["converged"]
    assert r.success == o["feasible"]
    if r.success:
        np.testing.assert_allclose(r.tensions, o["t"], rtol=1e-5, atol=1e-6 * robot.f_max.max())
        res = ref.equilibrium_residual(robot.base, robot.platform, _q(robot), pose, r.horizontal, w)
        assert np.max(np.abs(res)) < 1e-5 * max(robot.weight, 1.0)
    f = robot.force_feasibility(pose, cables="catenary")
    assert f.feasible == o["feasible"]


@pytest.mark.parametrize("robot", [IPA, COG], ids=["IPAnema_2", "CoGiRo"])
def test_m8_capacity_margin_matches_oracle(robot):
    W = robot.weight
    lo = np.array([-5.0, -5.0, -W - 10.0, -0.5, -0.5, -0.5])
    hi = np.array([5.0, 5.0, -W + 10.0, 0.5, 0.5, 0.5])
    for k in range(4):
        pose = robot.home + 0.1 * np.array([np.cos(k), np.sin(k), 0.5 * np.sin(2 * k), 0.1, -0.1, 0.2 * k])
        s = robot.capacity_margin(pose, lo, hi, cables="catenary")
        so, _ = ref.capacity_margin(robot.base, robot.platform, _q(robot), pose, lo, hi, robot.f_min, robot.f_max)
        assert s == pytest.approx(so, rel=1e-6, abs=1e-7 * robot.f_max.max())
        # sag changes the margin (0.1 kg/m) but not by much on these small robots
        assert s != robot.capacity_margin(pose, lo, hi)


@pytest.mark.parametrize("robot,lin", [(IPA, 0.3), (COG, 1.0)], ids=["IPAnema_2", "CoGiRo"])
@settings(max_examples=5, deadline=None)
@given(off=offsets)
def test_m8_capacity_margin_matches_oracle_random_poses(robot, lin, off):
    # random poses around home; the oracle's margin (scipy hyperplane shifting on its own
    # converged catenary structure matrix) equals parakin's, or both report no operating point
    pose = _pose(robot, off, lin, 0.05)
    W = robot.weight
    lo = np.array([-5.0, -5.0, -W - 10.0, -0.5, -0.5, -0.5])
    hi = np.array([5.0, 5.0, -W + 10.0, 0.5, 0.5, 0.5])
    s, stt = robot.capacity_margin(pose[None], lo, hi, cables="catenary", return_status=True)
    assert stt[0] in (Status.OK, Status.INFEASIBLE, Status.NOT_CONVERGED)
    if stt[0] == Status.NOT_CONVERGED:  # reported, with no number
        assert np.isnan(s[0])
        return
    so, o = ref.capacity_margin(robot.base, robot.platform, _q(robot), pose, lo, hi, robot.f_min, robot.f_max)
    assert o["converged"]
    assert s[0] == pytest.approx(so, rel=1e-6, abs=1e-7 * robot.f_max.max())
    assert (stt[0] == Status.OK) == (so >= 0)


def test_m8_capacity_margin_where_the_plain_fixed_point_fails():
    # CoGiRo (0.1 kg/m) poses up to 3 m from home (seeded): at these rows the operating point's
    # plain fixed point oscillates (the oracle's plain map does not converge either); parakin
    # returned NOT_CONVERGED at all eight.
    # The under-relaxed fallback finds the oracle's (under-relaxed) fixed point; what is left
    # must be NOT_CONVERGED with no number
    robot = COG
    rng = np.random.default_rng(5)
    P = robot.home + rng.uniform(-1, 1, (2000, 6)) * [3.0, 3.0, 3.0, 0.2, 0.2, 0.2]
    rows = [34, 259, 480, 529, 707, 851, 989, 998]
    W = robot.weight
    lo = np.array([-5.0, -5.0, -W - 10.0, -0.5, -0.5, -0.5])
    hi = np.array([5.0, 5.0, -W + 10.0, 0.5, 0.5, 0.5])
    s, stt = robot.capacity_margin(P[rows], lo, hi, cables="catenary", return_status=True)
    w = 0.5 * (lo + hi)
    solved = certified = 0
    for k, r in enumerate(rows):
        plain = ref.solve(robot.base, robot.platform, _q(robot), P[r], w, robot.f_min, robot.f_max,
                          step="min-distance", omega=1.0, max_iter=200)
        assert not plain["converged"]
        if stt[k] == Status.NOT_CONVERGED:
            assert np.isnan(s[k])
            continue
        solved += 1
        assert stt[k] in (Status.OK, Status.INFEASIBLE)
        so, o = ref.capacity_margin(robot.base, robot.platform, _q(robot), P[r], lo, hi, robot.f_min, robot.f_max)
        assert o["converged"]
        if stt[k] == Status.INFEASIBLE and np.isnan(s[k]):
            # INFEASIBLE by the sag certificate (tried after 20 iterations without
            # convergence, before the under-relaxed fallback): no margin value; the
            # oracle's linearised margin agrees on the verdict and its sampled cable
            # curves cannot reach some wrench of the box
            certified += 1
            assert so < 0, r
            assert ref.box_unreachable(robot.base, robot.platform, _q(robot), P[r], lo, hi, robot.f_min,
                                       robot.f_max), r
            continue
        assert s[k] == pytest.approx(so, rel=1e-6, abs=1e-7 * robot.f_max.max()), r
    assert solved == len(rows)
    assert certified < solved  # the fallback still decides some rows with a margin value


def _cube8():
    b8, p8 = [], []
    for sx in (-1, 1):
        for sy in (-1, 1):
            for sz in (-1, 1):
                b8.append([2.0 * sx, 2.0 * sy, 2.0 * sz])
                p8.append([-0.15 * sx, 0.10 * sy, 0.05 * sz] if sz > 0 else [0.15 * sx, -0.10 * sy, 0.05 * sz])
    return pk.CableRobot(b8, p8, 5.0, cable_mass=0.1, f_min=10.0, f_max=1000.0)


def test_m8_certificate_infeasible_poses_are_unreachable_by_the_oracle():
    # the benchmark's 8-cable cube (seeded poses): where the operating point's fixed point
    # has no fixed point, the sag certificate reports INFEASIBLE with a NaN margin; the
    # oracle's densely sampled catenary curves (convex hulls, linprog) cannot reach some
    # wrench of the box there, and can reach every box vertex at poses reported OK
    robot = _cube8()
    rng = np.random.default_rng(0)
    P = np.c_[rng.uniform(-0.4, 0.4, (120, 3)), rng.uniform(-0.2, 0.2, (120, 3))]
    lo = np.array([-20.0, -20, -80, -2, -2, -2])
    s, stt = robot.capacity_margin(P, lo, -lo, cables="catenary", threads=1, return_status=True)
    s2, st2 = robot.capacity_margin(P, lo, -lo, cables="catenary", threads=2, return_status=True)
    assert np.array_equal(s.view(np.int64), s2.view(np.int64)) and np.array_equal(stt, st2)
    cert = np.flatnonzero((stt == Status.INFEASIBLE) & np.isnan(s))
    assert len(cert) >= 10
    assert (stt == Status.NOT_CONVERGED).sum() <= 3
    # finite negative margins stay INFEASIBLE with a number, OK rows have s >= 0
    assert np.all(s[stt == Status.OK] >= 0) and np.all(s[(stt == Status.INFEASIBLE) & ~np.isnan(s)] < 0)
    q = _q(robot)
    for r in cert[:6]:
        assert ref.box_unreachable(robot.base, robot.platform, q, P[r], lo, -lo, 10.0, 1000.0), r
    ok = np.flatnonzero(stt == Status.OK)
    assert not ref.box_unreachable(robot.base, robot.platform, q, P[ok[0]], lo, -lo, 10.0, 1000.0)
    # the straight cables agree that these poses are outside
    ss, sst = robot.capacity_margin(P[cert], lo, -lo, threads=1, return_status=True)
    assert np.all(sst == Status.INFEASIBLE)
    # the workspace counts certified rows as decided (outside), not as missing
    wfw = robot.wrench_feasible_workspace(P, lo, -lo, cables="catenary")
    assert not wfw.inside[cert].any()
    decided = np.isfinite(s) | (stt == Status.INFEASIBLE)
    assert wfw.fraction == (stt == Status.OK).sum() / decided.sum()


def test_m8_certificate_for_feasibility_and_tension_distribution():
    # the platform weight at the cube's seeded poses: where the feasibility fixed point has
    # no fixed point the certificate reports INFEASIBLE (NaN tensions, exact verdict); the
    # oracle's sampled catenary curves cannot reach the weight there; the tension
    # distribution's fixed point reports INFEASIBLE at the same rows
    robot = _cube8()
    rng = np.random.default_rng(0)
    P = np.c_[rng.uniform(-0.4, 0.4, (400, 3)), rng.uniform(-0.2, 0.2, (400, 3))]
    f = robot.force_feasibility(P, bounds=(10.0, 1000.0), cables="catenary", threads=1)
    f2 = robot.force_feasibility(P, bounds=(10.0, 1000.0), cables="catenary", threads=2)
    assert np.array_equal(f.status, f2.status) and np.array_equal(f.tensions.view(np.int64), f2.tensions.view(np.int64))
    cert = np.flatnonzero((f.status == Status.INFEASIBLE) & np.isnan(f.tensions).all(axis=1))
    assert len(cert) >= 3
    assert np.all(f.exact[cert]) and not f.feasible[cert].any()
    w = np.array([0.0, 0.0, -robot.mass * robot.g, 0.0, 0.0, 0.0])
    q = _q(robot)
    for r in cert[:4]:
        curves = ref.curve_samples(robot.base, robot.platform, q, P[r], 10.0, 1000.0)
        assert not ref.reachable_by_hulls(curves, w), r
    td = robot.tension_distribution(P[cert], bounds=(10.0, 1000.0), cables="catenary")
    assert np.all(td.status == "infeasible") and np.isnan(td.tensions).all()
    assert np.all(td.iterations == 20)  # decided by the certificate


def test_m8_certificate_after_the_accelerated_pass_and_the_stall_test():
    # the cube's seeded poses (as above): where the accelerated fixed point of the operating
    # point stalls (it cannot reach the tolerance within its budget at its observed rate,
    # tested from iteration 120 on) or runs out, the certificate is tried once more on its
    # last iterate before the under-relaxed pass. Rows it proves end INFEASIBLE with a NaN
    # margin after those 120 iterations (they ended NOT_CONVERGED after 400 before): the
    # oracle's sampled catenary curves cannot reach some wrench of the box there, and the
    # straight cables are infeasible too. Rows it cannot prove run the relaxed pass, whose
    # own stall test ends them NOT_CONVERGED (no number) before its 200 iterations.
    robot = _cube8()
    rng = np.random.default_rng(0)
    P = np.c_[rng.uniform(-0.4, 0.4, (400, 3)), rng.uniform(-0.2, 0.2, (400, 3))]
    lo = np.tile([-20.0, -20, -80, -2, -2, -2], (400, 1))
    args = (robot._model, P, lo, -lo, np.full(8, 10.0), np.full(8, 1000.0), np.ones(6), "catenary", 1e-10, 200)
    s, it, stt = _core.cable_capacity_margin_sag(*args, 1)
    s2, it2, st2 = _core.cable_capacity_margin_sag(*args, 2)
    assert np.array_equal(s.view(np.int64), s2.view(np.int64)) and np.array_equal(stt, st2) and np.array_equal(it, it2)
    late = np.flatnonzero((stt == Status.INFEASIBLE) & np.isnan(s) & (it > 20))
    assert len(late) >= 2 and np.all(it[late] == 120)
    q = _q(robot)
    for r in late:
        assert ref.box_unreachable(robot.base, robot.platform, q, P[r], lo[r], -lo[r], 10.0, 1000.0), r
    ss, sst = robot.capacity_margin(P[late], lo[0], -lo[0], threads=1, return_status=True)
    assert np.all(sst == Status.INFEASIBLE)
    nc = np.flatnonzero(stt == Status.NOT_CONVERGED)
    assert len(nc) >= 1 and np.all(np.isnan(s[nc]))
    # stalled in both passes: fewer than the 400 iterations of two full passes
    assert np.all((it[nc] >= 120 + 40) & (it[nc] < 400))
    # a finite number only at converged rows: OK rows s >= 0, INFEASIBLE rows s < 0
    assert np.all(s[stt == Status.OK] >= 0) and np.all(s[(stt == Status.INFEASIBLE) & ~np.isnan(s)] < 0)


# --- limits ----------------------------------------------------------------------------------


@pytest.mark.parametrize("base", [FAST, IPA], ids=["FAST", "IPAnema_2"])
def test_light_cables_reproduce_straight(base):
    light = _with_mass(base, 1e-9)
    pose = base.home + np.array([0.01, -0.02, 0.01, 0.02, 0.0, -0.01]) * np.array([100, 100, 100, 1, 1, 1.0]
                                                                             if base is FAST else 1)
    W = base.weight
    lo = np.array([-1.0, -1.0, -W - 1.0, -0.1, -0.1, -0.1]) * np.array([1, 1, 1, 1, 1, 1])
    hi = lo + np.array([2.0, 2.0, 2.0, 0.2, 0.2, 0.2])
    b = (float(base.f_min.max()) + 1.0, float(base.f_max.min()) if np.isfinite(base.f_max).all() else 5e5)
    s0 = light.capacity_margin(pose, lo, hi, bounds=b)
    s1 = light.capacity_margin(pose, lo, hi, bounds=b, cables="catenary")
    assert s1 == pytest.approx(s0, rel=1e-6, abs=1e-9 * b[1])
    t0 = light.tension_distribution(pose, method="exact", bounds=b)
    t1 = light.tension_distribution(pose, method="exact", bounds=b, cables="catenary")
    np.testing.assert_allclose(t1.tensions, t0.tensions, rtol=1e-6, atol=1e-9 * b[1])
    f0 = light.force_feasibility(pose, bounds=b)
    f1 = light.force_feasibility(pose, bounds=b, cables="catenary")
    assert f0.feasible == f1.feasible


def test_straight_default_is_bitwise_unchanged():
    P = FAST.home + np.array([[0, 0, 0, 0, 0, 0], [10, -5, 3, 0.01, 0.02, 0.0]])
    d = _core.cable_feasibility(FAST._model, P, None, FAST.f_min, FAST.f_max, 1e-9, 1e10, 1)
    r = FAST.force_feasibility(P, cables="straight", threads=1)
    assert np.array_equal(r.tensions, d["tensions"]) and np.array_equal(r.residual, d["residual"])
    W = FAST.weight
    lo, hi = np.array([0, 0, -W - 1e3, 0, 0, 0.0]), np.array([0, 0, -W + 1e3, 0, 0, 0.0])
    s, _ = _core.cable_capacity_margin(FAST._model, P, np.tile(lo, (2, 1)), np.tile(hi, (2, 1)),
                                       np.full(6, 1e3), np.full(6, 3e5), np.ones(6), 1)
    assert np.array_equal(FAST.capacity_margin(P, lo, hi, bounds=(1e3, 3e5), threads=1), s)


# --- batching, statuses and errors ---------------------------------------------------------------


def test_batch_statuses_and_thread_independence():
    rng = np.random.default_rng(7)
    P = FAST.home + rng.uniform(-1, 1, (30, 6)) * np.array([40, 40, 20, 0.05, 0.05, 0.05])
    P[3] = np.nan
    a = FAST.force_feasibility(P, cables="catenary", threads=1)
    b = FAST.force_feasibility(P, cables="catenary", threads=2)
    assert a.status[3] == Status.INVALID_INPUT and np.all(np.isnan(a.tensions[3]))
    assert np.array_equal(a.tensions, b.tensions, equal_nan=True)
    W = FAST.weight
    lo, hi = np.array([0, 0, -W - 1e3, 0, 0, 0.0]), np.array([0, 0, -W + 1e3, 0, 0, 0.0])
    s1, st1 = FAST.capacity_margin(P, lo, hi, bounds=(1e3, 3e5), cables="catenary", threads=1, return_status=True)
    s2, _ = FAST.capacity_margin(P, lo, hi, bounds=(1e3, 3e5), cables="catenary", threads=2, return_status=True)
    assert np.array_equal(s1, s2, equal_nan=True) and st1[3] == Status.INVALID_INPUT
    wfw = FAST.wrench_feasible_workspace(P, lo, hi, bounds=(1e3, 3e5), cables="catenary")
    assert np.array_equal(wfw.margin, s1, equal_nan=True) and 0 <= wfw.fraction <= 1


def test_typed_errors():
    with pytest.raises(InputError):
        FAST.force_feasibility(FAST.home, cables="sagging")
    with pytest.raises(InputError):
        FAST.capacity_margin(FAST.home, np.zeros(6), np.zeros(6), bounds=(0, 1e5), cables="elastic")
    with pytest.raises(InputError):
        FAST.tension_distribution(FAST.home, bounds=(0, 1e6), cables="catenary", tol=0.0)
    with pytest.raises(ConvergenceError):
        FAST.force_feasibility(FAST.home + np.array([30, -20, 0, 0.03, 0, 0]), cables="catenary", max_iter=2)
    d = _core.cable_feasibility_sag(FAST._model, FAST.home[None], None, FAST.f_min, FAST.f_max, "catenary",
                                    max_iter=2)
    assert d["status"][0] == Status.NOT_CONVERGED and not d["feasible"][0]


# --- workspace comparison, rays, scan metrics, report section ---------------------------------


def _fast_box():
    W = FAST.weight
    d = 0.1 * W * np.array([1, 1, 1, 3, 3, 3])
    w = np.array([0, 0, -W, 0, 0, 0.0])
    return w - d, w + d, (6.3e3, 1.6e5), np.array([1, 1, 1, 1 / 3, 1 / 3, 1 / 3])


def test_boundary_along_rays_is_a_sign_change():
    lo, hi, b, wts = _fast_box()
    D = np.array([[1.0, 0, 0], [0, 1.0, 0], [-1.0, -1.0, 0]])
    for cables in ("straight", "catenary"):
        r = pk.cable.forces.wrench_feasible_boundary(FAST, FAST.home, D, lo, hi, b, reach=100.0, weights=wts,
                                                     cables=cables)
        assert np.all(np.isfinite(r)) and np.all(r > 0)
        Dn = D / np.linalg.norm(D, axis=1)[:, None]
        for k in range(3):
            inner = FAST.home.copy()
            inner[:3] += (r[k] - 1e-3) * Dn[k]
            outer = FAST.home.copy()
            outer[:3] += (r[k] + 1e-3) * Dn[k]
            assert FAST.capacity_margin(inner, lo, hi, b, weights=wts, cables=cables) >= 0
            assert FAST.capacity_margin(outer, lo, hi, b, weights=wts, cables=cables) < 0
    with pytest.raises(InputError):
        pk.cable.forces.wrench_feasible_boundary(FAST, FAST.home, np.zeros((1, 3)), lo, hi, b, reach=1.0)


def test_workspace_compare_agrees_with_the_two_calls():
    lo, hi, b, wts = _fast_box()
    P = FAST.home + np.c_[np.linspace(-15, 15, 13), np.zeros((13, 5))]
    c = pk.cable.forces.wrench_feasible_workspace_compare(FAST, P, lo, hi, b, weights=wts)
    s = FAST.capacity_margin(P, lo, hi, b, weights=wts, cables="catenary")
    assert np.array_equal(c.sag.margin, s) and np.array_equal(c.straight.margin,
                                                              FAST.capacity_margin(P, lo, hi, b, weights=wts))
    assert np.array_equal(c.gained, c.sag.inside & ~c.straight.inside)
    assert c.sag.inside.sum() >= c.straight.inside.sum()  # FAST: sag widens this slice (oracle-checked margins)


def test_scan_metrics():
    P = COG.home + np.c_[np.linspace(-0.5, 0.5, 5), np.zeros((5, 5))]
    res = pk.scan(COG, P, metrics=["feasible_catenary", "capacity_margin", "capacity_margin_catenary",
                                   "min_tension_catenary"], progress=False)
    np.testing.assert_array_equal(res["feasible_catenary"], COG.force_feasibility(P, cables="catenary").feasible)
    w = pk.cable.forces.gravity_wrench(COG, P)
    np.testing.assert_array_equal(res["capacity_margin_catenary"], COG.capacity_margin(P, w, w, cables="catenary"))
    np.testing.assert_array_equal(res["capacity_margin"], COG.capacity_margin(P, w, w))
    r = pk.scan(FAST, FAST.home[None], metrics=["capacity_margin_catenary"], progress=False)
    assert np.isnan(r["capacity_margin_catenary"][0])  # f_max = inf: no margin


def test_report_section(tmp_path):
    from parakin.report.render import Context
    from parakin.report.sections.sag_wrench import TITLE, sag_wrench_feasible_workspace

    s = sag_wrench_feasible_workspace(FAST, Context(out=tmp_path, progress=False, quick=True))
    assert s.title == TITLE and (tmp_path / "capacity_margin_sag.png").exists()
    assert "fraction inside, catenary cables" in s.markdown and "Boundary along horizontal rays" in s.markdown
    light = pk.load_robot("caspr:IPAnema_2")  # no cable mass: says so in one line
    s2 = sag_wrench_feasible_workspace(light, Context(out=tmp_path, progress=False, quick=True))
    assert "Not analysed" in s2.markdown
