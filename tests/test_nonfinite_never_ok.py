"""A NaN or infinite result never carries status OK or converged=True (regressions of the
hostile-input campaign)."""

import numpy as np
import pytest

import parakin as pk
from parakin import _core

STATUS = {name: code for code, name in _core.status_codes()}


@pytest.fixture(scope="module")
def fast():
    return pk.CableRobot.fast_2001()


def test_det_j2_subnormal_angle(fast):
    # used to return NaN with status OK: all six cables horizontal (J has a zero column)
    # and subnormal entries; the partial-pivoting LU divided by a subnormal pivot
    val, st = fast.det_j2([0, 0, 0, 0, 5e-324, 0], return_status=True)
    assert st == STATUS["OK"]
    assert val == 0.0  # u_z = 0 for every cable: det J = 0 exactly
    vals, sts = fast.det_j2(np.array([[0, 0, 0, 0, 5e-324, 0], [0, 0, 0, 0, 1e-300, 0], [0, 0, -150, 0, 0, 0]]),
                            return_status=True)
    assert np.all(np.isfinite(vals) | (sts != STATUS["OK"]))


def test_scan_det_subnormal_angle(fast):
    res = pk.scan(fast, np.array([[0, 0, 0, 0, 5e-324, 0.0], [0, 0, 0, 1e-320, 0, 0.0]]), metrics=["det", "det_j2"])
    assert np.all(res["det"] == 0.0) and np.all(res["det_j2"] == 0.0)


def test_catenary_statics_overflow_is_not_converged(fast):
    # used to report converged=True with V = −inf, T = inf (the NaN of ∞ − ∞ was dropped by
    # the max-norm of the residual); then NOT_CONVERGED (the Newton iterates overflowed).
    # Since the cold start carries half of each cable's weight, Newton converges there: the
    # platform hangs 1000 km straight below the symmetric towers, so each cable holds a
    # sixth of its weight at the platform end (vertical force balance, by symmetry)
    r = fast.catenary_statics(np.array([[0, 0, -1e6, 0, 0, 0], [0, 0, -150, 0, 0, 0]]))
    assert r.converged[0] and r.status[0] == STATUS["OK"]
    assert np.all(np.isfinite(r.V[0])) and np.all(np.isfinite(r.H[0])) and np.all(np.isfinite(r.lengths[0]))
    np.testing.assert_allclose(r.V[0], fast.weight / 6, rtol=1e-8)
    assert r.converged[1] and r.status[1] == STATUS["OK"]
    # the rule, over a batch of extreme poses: non-finite outputs are never converged/OK
    poses = np.array([[0, 0, z, 0, 0, 0] for z in (-1e3, -1e5, -1e7, -1e9, 1e5)], dtype=float)
    r = fast.catenary_statics(poses)
    fields = [r.H, r.V, r.lengths]
    finite = np.all([np.all(np.isfinite(f), axis=1) for f in fields], axis=0)
    assert np.all(finite | ~np.asarray(r.converged))
    assert np.all(finite | (np.asarray(r.status) != STATUS["OK"]))
