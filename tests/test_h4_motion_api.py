"""H4 velocities, accelerations and dexterity through the public API (parakin.h4.fk).

Oracles: the chapter's §3.4 / §3.5 / §3.6 numbers (corrected where the printed equations
are wrong, see docs/derivations/h4_fk.md §6-8), second differences of the IK, and the
pure-numpy reference reference.h4_motion.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, strategies as st

import parakin as pk
from parakin.errors import ConvergenceError, UnreachablePoseError
from reference import h4_motion as hm
from reference.h4_fk import chapter_geometry
from reference.kinematics import h4_ik

R = pk.H4.chapter_example()
G = chapter_geometry()
O = np.array([0.0, 0.0, -42.0, 0.0])
pose_st = st.tuples(st.floats(-12, 12), st.floats(-12, 12), st.floats(-70, -10), st.floats(-1.0, 1.0)).map(
    np.array).filter(lambda p: np.all(np.isfinite(h4_ik(*G, p))))
rate_st = st.lists(st.floats(-2, 2), min_size=4, max_size=4).map(np.array)


def test_sec34_twist_example():
    """§3.4: q̇ = (1, −1, 1, ?) → ẋ = (0.5, −0.25, 0.5, −0.125) printed; the missing 4th rate
    is 1 and θ̇ = +0.125 for the counter-clockwise θ of CONVENTIONS.md."""
    qd = np.array([1.0, -1.0, 1.0, 1.0])
    np.testing.assert_allclose(R.twist(O, qd), [0.5, -0.25, 0.5, 0.125], atol=1e-12)
    np.testing.assert_allclose(R.joint_velocity(O, [0.5, -0.25, 0.5, 0.125]), qd, atol=1e-12)
    J0 = hm.jacobian(*G, [2.0, -1.0, -42.0, 0.1])
    np.testing.assert_allclose(R.twist(O, qd, method="quasi-newton", J0=J0), [0.5, -0.25, 0.5, 0.125], atol=1e-10)
    with pytest.raises(ConvergenceError):
        R.twist(O, qd, method="quasi-newton", J0=-hm.jacobian(*G, O), maxiter=50)


@given(pose_st, rate_st)
def test_twist_matches_reference_and_inverts(pose, qd):
    x = R.twist(pose, qd)
    np.testing.assert_allclose(x, hm.twist(*G, pose, qd), rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(R.joint_velocity(pose, x), qd, rtol=1e-8, atol=1e-8)


@given(pose_st, rate_st, rate_st, rate_st)
def test_acceleration_against_second_differences_and_reference(pose, v, a, w):
    assume(np.max(np.abs(hm.inverse_jacobian(*G, pose))) < 10)
    v = v * np.array([1, 1, 1, 0.2])
    w = w * np.array([1, 1, 1, 0.1])
    f = lambda t: pose + v * t + 0.5 * a * t * t + w * np.sin(t)  # noqa: E731
    xd, xdd = v + w, a
    e = 1e-4
    fd = (R.ik(f(e)) - 2 * R.ik(f(0.0)) + R.ik(f(-e))) / e**2
    assume(np.all(np.isfinite(fd)))
    qdd = R.acceleration(pose, xd, xdd)
    np.testing.assert_allclose(qdd, fd, rtol=1e-4, atol=2e-3)
    np.testing.assert_allclose(qdd, hm.acceleration(*G, pose, xd, xdd), rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(R.forward_acceleration(pose, xd, qdd), xdd, atol=1e-8)


def test_sec35_acceleration_example():
    """§3.5: q̈ = (10, −10, 10, 10) at rest at the origin pose → ẍ = (5, −2.5, 5, 1.25):
    7.5 and 1.25 (the printed 23 / 2.5 come from the wrong Eq. 39)."""
    xdd = R.forward_acceleration(O, np.zeros(4), [10.0, -10.0, 10.0, 10.0])
    np.testing.assert_allclose(xdd, [5, -2.5, 5, 1.25], atol=1e-12)
    assert np.linalg.norm(xdd[:3]) == pytest.approx(7.5)


def test_dexterity_at_the_origin_pose():
    """§3.6.2: κ ≈ 8.56 (2-norm, raw J⁻¹ of Eq. 35: 8.559); homogenised with L = h = 6:
    2.119, optimal L = 5.364 → 2.083; manipulability 1/48 (det J⁻¹ = 48); not isotropic."""
    assert R.condition_number(O) == pytest.approx(8.559, abs=5e-4)
    assert R.condition_number(O) == pytest.approx(float(hm.condition_number(*G, O)), rel=1e-12)
    assert R.condition_number(O, length=6.0) == pytest.approx(2.119, abs=5e-4)
    L, k = R.optimal_characteristic_length(O)
    assert L == pytest.approx(5.364, abs=2e-3) and k == pytest.approx(2.083, abs=5e-4)
    assert R.manipulability(O) == pytest.approx(1 / 48, rel=1e-12)
    assert not R.is_isotropic(O) and not R.is_isotropic(O, length="optimal")
    np.testing.assert_allclose(R.homogenised_inverse_jacobian(O, 6.0)[:, 3], [1, -1, 1, 0], atol=1e-12)


def test_dexterity_batches_and_unreachable():
    P = np.array([O, [5.0, -5.0, -30.0, 0.5], [500.0, 0, -42, 0]])
    k = R.condition_number(P)
    assert k.shape == (3,) and np.isnan(k[2])
    np.testing.assert_allclose(k[:2], hm.condition_number(*G, P[:2]), rtol=1e-12)
    m = R.manipulability(P)
    assert np.isnan(m[2]) and m[0] == pytest.approx(1 / 48)
    x = R.twist(P, np.ones(4))
    assert np.all(np.isnan(x[2])) and np.all(np.isfinite(x[:2]))
    with pytest.raises(UnreachablePoseError):
        R.condition_number(P[2])
    with pytest.raises(ValueError):
        R.twist(O, [1.0, 2.0])
    with pytest.raises(ValueError):
        R.acceleration(O, [np.nan, 0, 0, 0], np.zeros(4))
