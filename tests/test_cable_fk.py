"""Cable-robot forward kinematics (straight, catenary, elastic), cable wrench and stiffness.

Oracles: the inverse problems (``cr.ik``; ``cr.catenary_statics``, a different solver with
the tensions as unknowns) in round trips, scipy.optimize.least_squares for the
least-squares pose of a redundant robot, central finite differences for the stiffness, the
closed-form FAST home lengths (law of cosines).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import parakin as pk
from parakin.errors import ConvergenceError, InputError, NonFiniteError, ShapeError, UnreachablePoseError
from parakin.status import Status

CR = pk.CableRobot.fast_2001()
HOME = np.array([0.0, 0.0, -150.0, 0.0, 0.0, 0.0])
POSES = np.array([
    [0.0, 0.0, -150.0, 0.0, 0.0, 0.0],
    [10.0, -5.0, -140.0, 0.05, -0.04, 0.03],
    [-20.0, 15.0, -170.0, -0.1, 0.05, 0.08],
    [30.0, 25.0, -130.0, 0.2, 0.1, -0.1],
])


def _fast_ea(ea=1e8):
    return pk.CableRobot(CR.base, CR.platform, CR.mass, cable_mass=CR.cable_mass, ea=ea, name="FAST+EA",
                         home=HOME)


def _close(a, b, tp, ta):
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    return np.all(np.abs(a[:, :3] - b[:, :3]) <= tp) and np.all(np.abs(a[:, 3:] - b[:, 3:]) <= ta)


# --- straight cables -----------------------------------------------------------------------

def test_known_solution_home():
    horiz2 = 250.0**2 + 9.0 - 2 * 250.0 * 3.0 * np.cos(np.radians(40.0))
    L = np.full(6, np.sqrt(horiz2 + 150.0**2))
    r = CR.fk(L, guess=[5.0, -3.0, -140.0, 0.1, -0.05, 0.05])
    assert r.status == Status.OK and r.converged
    assert _close(r.pose, HOME, 1e-8, 1e-10)
    assert r.residual < 1e-9


@given(st.lists(st.floats(-1, 1), min_size=6, max_size=6))
def test_straight_round_trip_fast(u):
    pose = HOME + np.array(u) * [20, 20, 25, 0.15, 0.15, 0.15]  # near home: the same assembly mode
    r = CR.fk(CR.ik(pose))
    assert r.status == Status.OK
    assert _close(r.pose, pose, 1e-7, 1e-9)


def test_straight_round_trip_m8_caspr():
    ipa = pk.load_robot("caspr:IPAnema_2")
    rng = np.random.default_rng(3)
    poses = ipa.home + rng.uniform(-1, 1, (50, 6)) * [1.5, 1.0, 0.7, 0.3, 0.2, 0.2]
    r = ipa.fk(ipa.ik(poses))
    assert np.all(r.status == Status.OK)
    assert _close(r.pose, poses, 1e-9, 1e-9)
    assert r.pose.shape == (50, 6) and r.H.shape == (50, 8)


def test_least_squares_pose_matches_scipy_m8():
    from scipy.optimize import least_squares
    from scipy.spatial.transform import Rotation

    ipa = pk.load_robot("caspr:IPAnema_2")
    pose = np.array([0.3, -0.2, 3.0, 0.1, 0.05, -0.05])
    L = ipa.ik(pose) + 1e-3 * np.sin(1.7 * np.arange(8))

    def res(x):
        R = Rotation.from_euler("ZYX", x[3:]).as_matrix()
        return np.linalg.norm(x[:3] + ipa.platform @ R.T - ipa.base, axis=1) - L

    ref = least_squares(res, ipa.home, xtol=1e-15, ftol=1e-15, gtol=1e-15)
    r = ipa.fk(L, residual_tol=1e-2)
    assert r.status == Status.OK
    assert _close(r.pose, ref.x, 1e-8, 1e-8)
    assert abs(r.residual - np.max(np.abs(ref.fun))) < 1e-9
    with pytest.raises(UnreachablePoseError):
        ipa.fk(L)  # default residual_tol: inconsistent at the 1e-3 m level


def test_batch_threads_bitwise_and_guess_rows():
    L = CR.ik(POSES)
    a = CR.fk(L, threads=1)
    b = CR.fk(L, threads=2)
    assert np.array_equal(a.pose, b.pose) and np.array_equal(a.status, b.status)
    c = CR.fk(L, guess=POSES + [0.5, -0.5, 0.5, 0.02, -0.02, 0.02])
    assert _close(c.pose, POSES, 1e-7, 1e-9)
    with pytest.raises(InputError):
        CR.fk(L, guess=np.zeros((3, 6)))


def test_tracking_straight_and_sag():
    t = np.linspace(0, 200, 41)
    poses = pk.fast_2001_trajectory(t)
    tr = CR.fk_track(CR.ik(poses), poses[0])
    assert tr.pose.shape == (41, 6) and tr.track_status == Status.OK
    assert _close(tr.pose, poses, 1e-7, 1e-9)
    cold = CR.fk(CR.ik(poses), guess=poses[0])
    assert tr.iterations.sum() < cold.iterations.sum()
    L0 = CR.catenary_statics(poses).unstretched
    trc = CR.fk_track(L0, poses[0], model="catenary")
    assert np.all(trc.status == Status.OK)
    assert _close(trc.pose, poses, 1e-6, 1e-8)
    both = CR.fk_track(np.stack([L0, L0]), model="catenary", threads=2)
    assert both.pose.shape == (2, 41, 6) and np.array_equal(both.pose[0], both.pose[1])
    assert np.array_equal(both.pose[0], CR.fk_track(L0, model="catenary", threads=1).pose)


# --- sagging cables ------------------------------------------------------------------------

def test_catenary_round_trip_fast():
    stt = CR.catenary_statics(POSES[:3])
    assert np.all(stt.status == Status.OK)
    r = CR.fk(stt.unstretched, model="catenary")
    assert np.all(r.status == Status.OK), r.status
    assert _close(r.pose, POSES[:3], 1e-6, 1e-8)
    np.testing.assert_allclose(r.H, stt.H, rtol=1e-6)
    np.testing.assert_allclose(r.V, stt.V, rtol=1e-6, atol=1e-3)
    # sag matters: straight FK of the same lengths misses the pose by decimetres
    s = CR.fk(stt.unstretched)
    assert np.all(np.abs(s.pose[:, 2] - POSES[:3, 2]) > 0.05)


def test_catenary_fk_with_a_drooping_cable_from_a_near_guess():
    # POSES[3]: cable 6 droops (V < 0, 54 m of excess length): the straight-cable start
    # fails, Newton from a guess next to the pose finds the equilibrium, labelled SLACK
    stt = CR.catenary_statics(POSES[3])
    assert stt.status == Status.SLACK and stt.cable_state[5] == "drooping"
    r = CR.fk(stt.unstretched, guess=POSES[3] + 0.01, model="catenary")
    assert r.status == Status.SLACK and r.converged
    assert _close(r.pose, POSES[3], 1e-6, 1e-8)
    assert r.V[5] < 0


def test_elastic_round_trip_fast_with_ea():
    cr = _fast_ea(1e8)
    stt = cr.catenary_statics(POSES[:3], model="elastic")
    r = cr.fk(stt.unstretched, model="elastic")
    assert np.all(r.status == Status.OK), r.status
    assert _close(r.pose, POSES[:3], 1e-6, 1e-8)
    one = cr.fk(stt.unstretched[1], model="elastic")
    assert isinstance(one.converged, bool) and _close(one.pose, POSES[1], 1e-6, 1e-8)


def test_sag_fk_threads_bitwise():
    L0 = CR.catenary_statics(POSES).unstretched
    a = CR.fk(L0, model="catenary", threads=1)
    b = CR.fk(L0, model="catenary", threads=2)
    assert np.array_equal(a.pose, b.pose, equal_nan=True) and np.array_equal(a.H, b.H, equal_nan=True)
    assert np.array_equal(a.status, b.status)


# --- bad input -----------------------------------------------------------------------------

def test_bad_input_single_raises_typed():
    L = CR.ik(HOME)
    with pytest.raises(ShapeError):
        CR.fk(L[:5])
    with pytest.raises(NonFiniteError):
        CR.fk(np.r_[np.nan, L[1:]])
    with pytest.raises(InputError):
        CR.fk(np.r_[-1.0, L[1:]])
    with pytest.raises(InputError):
        CR.fk(L, model="rubber")
    with pytest.raises(InputError):
        CR.fk(L, model="elastic")  # no EA
    with pytest.raises((UnreachablePoseError, ConvergenceError)):
        CR.fk(np.ones(6))
    with pytest.raises((UnreachablePoseError, ConvergenceError)):
        CR.fk(np.ones(6), model="catenary")


def test_bad_input_batch_statuses():
    L = CR.ik(POSES)
    L[1, 2] = np.nan
    L[2, 0] = -5.0
    L[3] = 1.0
    for model in ("straight", "catenary"):
        r = CR.fk(L, model=model)
        assert r.status[0] in (Status.OK, Status.SLACK) if model == "catenary" else r.status[0] == Status.OK
        assert r.status[1] == Status.INVALID_INPUT and r.status[2] == Status.INVALID_INPUT
        assert r.status[3] in (Status.UNREACHABLE, Status.NOT_CONVERGED) and not r.converged[3]
        assert np.all(np.isnan(r.pose[1])) and np.all(np.isnan(r.pose[2]))


# --- cable wrench and stiffness --------------------------------------------------------------

def _fd_stiffness(cr, pose, L0, model):
    K = np.zeros((6, 6))
    for c in range(6):
        h = 1e-4 if c < 3 else 1e-6
        e = np.zeros(6)
        e[c] = h
        K[:, c] = -(cr.cable_wrench(pose + e, L0, model) - cr.cable_wrench(pose - e, L0, model)) / (2 * h)
    return K


@pytest.mark.parametrize("model", ["catenary", "elastic", "straight"])
def test_stiffness_central_differences(model):
    cr = _fast_ea(2e8)
    pose = np.array([3.0, -2.0, -148.0, 0.05, -0.03, 0.04])
    smodel = "catenary" if model == "catenary" else model
    L0 = cr.catenary_statics(pose, model=smodel).unstretched
    K = cr.stiffness(pose, model, unstretched=L0)
    fd = _fd_stiffness(cr, pose, L0, model)
    np.testing.assert_allclose(K, fd, atol=1e-6 * np.abs(fd).max())
    # default unstretched lengths: those of the statics at this pose
    np.testing.assert_array_equal(cr.stiffness(pose, model), K)


def test_cable_wrench_balances_weight_and_batches():
    stt = CR.catenary_statics(POSES)
    W = CR.cable_wrench(POSES, stt.unstretched, "catenary")
    assert W.shape == (4, 6)
    np.testing.assert_allclose(W[:, 2], CR.weight, rtol=1e-7)
    np.testing.assert_allclose(W[:, [0, 1, 3, 4, 5]], 0, atol=1e-6 * CR.weight)
    full = CR.cable_wrench(POSES[0], stt.unstretched[0], "catenary", full=True)
    assert full.stiffness.shape == (6, 6) and full.status == Status.OK
    with pytest.raises(UnreachablePoseError):
        CR.cable_wrench(HOME, np.ones(6), "catenary")
    with pytest.raises(InputError):
        CR.cable_wrench(HOME, stt.unstretched[0], "straight")  # no EA
    b = CR.cable_wrench(POSES, np.ones(6), "catenary")
    assert np.all(np.isnan(b))


def test_stiffness_heavy_cable_limit_and_ea_limit():
    # EA → ∞: the elastic stiffness tends to the inextensible catenary one
    pose = np.array([2.0, 1.0, -150.0, 0.02, 0.0, -0.01])
    K_cat = CR.stiffness(pose, "catenary")
    K_el = _fast_ea(1e16).stiffness(pose, "elastic")
    np.testing.assert_allclose(K_el, K_cat, rtol=1e-5, atol=1e-7 * np.abs(K_cat).max())
    # the translational block is positive definite at a stable equilibrium
    assert np.all(np.linalg.eigvalsh(0.5 * (K_cat[:3, :3] + K_cat[:3, :3].T)) > 0)
