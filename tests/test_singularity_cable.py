"""Cable LSM (Su et al. 2001, Eqs. 15-39): ``CableRobot.lsm_jacobian`` and the Rust
``CableRobot.det_j2`` against the standard Jacobian, numpy's determinant, the ten-term
Laplace expansion of Eq. (39) in the reference, and constructed singular poses (Fichter
1986: the semi-regular 6-6 platform turned by 90 deg; a Brent root of det J on a line)."""

import numpy as np
import pytest

import parakin as pk
from parakin import errors
from reference import cable_singularity as C
from reference.kinematics import cable_jacobian

cr = pk.CableRobot.fast_2001()
BASE, PLAT = cr.base, cr.platform
HOME = np.array([0.0, 0.0, -150.0, 0.0, 0.0, 0.0])


def wide_poses(n, seed=0):
    lo, hi = C.fast_workspace_box("wide")
    return np.random.default_rng(seed).uniform(lo, hi, (n, 6))


def test_lsm_jacobian_equals_standard_jacobian():
    P = np.vstack([pk.fast_2001_trajectory(np.linspace(0, 200, 11)), wide_poses(30)])
    r = cr.lsm_jacobian(P)
    J = cr.jacobian(P)
    scale = np.abs(J).max(axis=(1, 2))[:, None, None]
    assert np.all(np.abs(r.jacobian - J) <= 1e-9 * scale)
    # the q_j of Eqs. (36)-(37) (signs restored) clear the lower-left block of J2
    assert np.all(np.abs(r.lower_left).max(axis=(1, 2)) <= 1e-9 * np.abs(r.J2[:, :3, :3]).max(axis=(1, 2)))
    # Eq. (38): J1 lower triangular with det = l_1...l_6
    np.testing.assert_allclose(np.triu(r.J1, 1), 0.0, atol=0)
    np.testing.assert_allclose(np.linalg.det(r.J1), np.prod(cr.ik(P), axis=1), rtol=1e-12)
    np.testing.assert_allclose(r.det_j1, np.prod(cr.ik(P), axis=1), rtol=1e-14)
    # forward = inverse of J; the printed Eq. (30) J1 J2^-1 is not the Jacobian
    np.testing.assert_allclose(r.forward @ J, np.broadcast_to(np.eye(6), J.shape), atol=1e-8)
    assert np.all(np.abs(r.printed - J).max(axis=(1, 2)) > 1.0)
    # frame independence of J1^-1 J2 and det J2
    rp = cr.lsm_jacobian(P[:5], frame="plane")
    np.testing.assert_allclose(rp.jacobian, r.jacobian[:5], atol=1e-9)
    np.testing.assert_allclose(rp.det_j2, r.det_j2[:5], rtol=1e-9)
    one = cr.lsm_jacobian(P[0])
    assert one.J1.shape == (6, 6) and np.ndim(one.det_j2) == 0


def test_det_j2_equals_eq39_and_prod_l_det_j():
    P = np.vstack([pk.fast_2001_trajectory(np.linspace(0, 200, 21)), wide_poses(200, seed=1)])
    d = cr.det_j2(P)
    np.testing.assert_allclose(d, C.det_j2_eq39(BASE, PLAT, P), rtol=1e-9)
    np.testing.assert_allclose(d, np.prod(cr.ik(P), axis=1) * np.linalg.det(cable_jacobian(BASE, PLAT, P)),
                               rtol=1e-10)
    # the LSM's own det J21 det J22 (through the q_j) agrees too
    np.testing.assert_allclose(d[:21], C.det_j2(BASE, PLAT, P[:21]), rtol=1e-8)
    # the paper: det J2 > 0 along the trajectory (Fig. 6); here 1.86e16 ... 2.04e16 m^9
    assert np.all(d[:21] > 1.8e16) and np.all(d[:21] < 2.1e16)
    assert isinstance(cr.det_j2(P[0]), float)


@pytest.mark.parametrize("z", [-150.0, -100.0])
def test_det_j2_vanishes_where_det_j_does_fichter(z):
    home = np.array([0.0, 0.0, z, 0.0, 0.0, 0.0])
    pose, s = C.find_singular_pose(BASE, PLAT, home, [0, 0, 0, 1, 0, 0], 1.4, 1.7)
    assert abs(s - np.pi / 2) < 1e-10
    d0 = cr.det_j2(home)
    assert abs(cr.det_j2(pose)) < 1e-12 * abs(d0)
    e = np.array([0, 0, 0, 1e-4, 0, 0])
    lo, hi = cr.det_j2(np.array([pose - e, pose + e]))
    assert lo * hi < 0
    # same sign as det J on both sides
    assert np.sign(lo) == np.sign(np.linalg.det(cr.jacobian(pose - e)))


def test_det_j2_vanishes_at_a_general_singular_pose():
    direction = np.array([8.0, -5.0, 10.0, 1.0, 0.2, -0.1])
    s_grid = np.linspace(0.0, 2.5, 251)
    d = np.array([np.linalg.det(cable_jacobian(BASE, PLAT, HOME + s * direction)) for s in s_grid])
    i = int(np.flatnonzero(np.sign(d[:-1]) != np.sign(d[1:]))[0])
    pose, _ = C.find_singular_pose(BASE, PLAT, HOME, direction, s_grid[i], s_grid[i + 1])
    v = cr.det_j2(np.array([pose, pose - 1e-4 * direction, pose + 1e-4 * direction]))
    assert abs(v[0]) < 1e-9 * np.abs(v[1:]).max()
    assert v[1] * v[2] < 0


def test_det_j2_batch_status_threads_and_errors():
    P = wide_poses(1000, seed=3)
    P[7] = np.nan
    a, sa = cr.det_j2(P, threads=1, return_status=True)
    b, sb = cr.det_j2(P, threads=2, return_status=True)
    assert a.tobytes() == b.tobytes() and np.array_equal(sa, sb)
    assert sa[7] == pk.Status.INVALID_INPUT and np.isnan(a[7])
    assert np.all(sa[np.arange(1000) != 7] == 0)
    with pytest.raises(errors.NonFiniteError):
        cr.det_j2([np.nan] * 6)
    with pytest.raises(errors.ShapeError):
        cr.det_j2(np.zeros((2, 5)))
    # the LSM is a six-cable construction
    ang = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    base8 = np.c_[10 * np.cos(ang), 10 * np.sin(ang), np.zeros(8)]
    plat8 = np.c_[np.cos(ang + 0.3), np.sin(ang + 0.3), np.zeros(8)]
    r8 = pk.CableRobot(base8, plat8, mass=10.0)
    with pytest.raises(errors.InputError):
        r8.det_j2([0, 0, -5, 0, 0, 0])
    with pytest.raises(errors.InputError):
        r8.lsm_jacobian([0, 0, -5, 0, 0, 0])
    with pytest.raises(errors.InputError):
        cr.lsm_jacobian(HOME, frame="bogus")
