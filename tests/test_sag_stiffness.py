"""Sag-aware sensitivity ∂pose/∂L0, stiffness eigenvalues, the sag structure matrix, the
sag-aware accuracy bound and singularity indicators (parakin.cable.stiffness).

Oracles: tests/reference/stiffness.py (scipy-solved catenaries, finite differences of the
net wrench and of the scipy-solved equilibrium; imports nothing of parakin), the
straight-cable FK Jacobian (J⁻¹ from cr.jacobian and finite differences of cr.fk), and
the light-cable / stiff-cable limits.
"""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import parakin as pk
import reference.stiffness as ref
from parakin.errors import InputError, ParakinError

POSE = np.array([3.0, -2.0, -148.0, 0.05, -0.03, 0.04])


def _ref_robot(cr):
    return ref.Robot(cr.base, cr.platform, cr.mass, cr.com, cr.cable_mass, cr.ea, cr.g)


def _with(cr, **kw):
    d = dict(base=cr.base, platform=cr.platform, mass=cr.mass, com=cr.com, cable_mass=cr.cable_mass, ea=cr.ea,
             f_min=cr.f_min, f_max=cr.f_max, g=cr.g, home=cr.home)
    d.update(kw)
    return pk.CableRobot(**d)


def _e_inv(pose):
    a, b = pose[3], pose[4]
    E = np.array([[0, -np.sin(a), np.cos(a) * np.cos(b)], [0, np.cos(a), np.sin(a) * np.cos(b)], [1, 0, -np.sin(b)]])
    T = np.eye(6)
    T[3:, 3:] = np.linalg.inv(E)
    return T


def _close(a, b, rtol):
    a, b = np.asarray(a), np.asarray(b)
    assert np.max(np.abs(a - b)) <= rtol * np.max(np.abs(b)), (np.max(np.abs(a - b)), np.max(np.abs(b)))


@pytest.mark.parametrize("model", ["catenary", "elastic"])
def test_sensitivity_and_stiffness_match_the_oracle_fast(model):
    cr = pk.CableRobot.fast_2001() if model == "catenary" else _with(pk.CableRobot.fast_2001(), ea=2e8)
    s = cr.sensitivity(POSE, model, full=True)
    A, B, S, r = ref.sensitivity(_ref_robot(cr), POSE, s.unstretched, model)
    assert np.max(np.abs(r)) <= 1e-6 * cr.weight  # the default lengths hold the platform at the pose
    _close(s.stiffness_twist, A, 1e-5)
    _close(s.dwrench, B, 1e-5)
    _close(s.twist, S, 1e-5)
    _close(s.sensitivity, _e_inv(POSE) @ S, 1e-5)
    _close(s.eigenvalues, np.linalg.eigvalsh((A + A.T) / 2), 1e-5)
    assert s.status == pk.Status.OK and bool(s.stable)


def test_sensitivity_is_the_derivative_of_the_scipy_solved_equilibrium():
    cr = pk.CableRobot.fast_2001()
    S = cr.sensitivity(POSE)  # pose coordinates
    L0 = cr.catenary_statics(POSE).unstretched
    rob = _ref_robot(cr)
    h = 1e-3
    for i in range(6):
        lp, lm = L0.copy(), L0.copy()
        lp[i] += h
        lm[i] -= h
        xp, rp = ref.equilibrium(rob, lp, POSE)
        xm, rm = ref.equilibrium(rob, lm, POSE)
        assert max(rp, rm) <= 1e-6 * cr.weight
        fd = (xp - xm) / (2 * h)
        assert np.max(np.abs(S[:, i] - fd)) <= 1e-4 * np.max(np.abs(S[:, i])), (i, S[:, i], fd)


def test_straight_is_the_inverse_jacobian_and_fd_of_straight_fk():
    cr = pk.CableRobot.fast_2001()
    s = cr.sensitivity(POSE, "straight", full=True)
    J = cr.jacobian(POSE)
    np.testing.assert_allclose(s.twist, np.linalg.inv(J), rtol=0, atol=1e-12 * np.abs(np.linalg.inv(J)).max())
    L = cr.ik(POSE)
    h = 1e-5
    for i in range(6):
        lp, lm = L.copy(), L.copy()
        lp[i] += h
        lm[i] -= h
        fd = (cr.fk(lp, POSE).pose - cr.fk(lm, POSE).pose) / (2 * h)
        assert np.max(np.abs(s.sensitivity[:, i] - fd)) <= 1e-6 * np.max(np.abs(fd))
    # m > 6: the least-squares FK Jacobian (pseudo-inverse)
    ip = pk.load_robot("caspr:IPAnema_2")
    p = ip.home + np.array([0.2, -0.1, 0.1, 0.05, 0.02, -0.03])
    np.testing.assert_allclose(ip.sensitivity(p, "straight", full=True).twist, np.linalg.pinv(ip.jacobian(p)),
                               atol=1e-10)


def test_light_and_stiff_cable_limits_reproduce_straight():
    f = pk.CableRobot.fast_2001()
    Ji = np.linalg.inv(f.jacobian(POSE))
    errs = []
    for rho in (1e-1, 1e-2, 1e-3):
        r = _with(f, cable_mass=rho)
        errs.append(np.abs(r.sensitivity(POSE, "catenary", full=True).twist - Ji).max() / np.abs(Ji).max())
    assert errs[0] > 5 * errs[1] > 25 * errs[2] and errs[2] < 1e-3, errs
    cat = f.sensitivity(POSE, "catenary")
    e = [np.abs(_with(f, ea=ea).sensitivity(POSE, "elastic") - cat).max() / np.abs(cat).max() for ea in (1e9, 1e12)]
    assert e[1] < 1e-2 * e[0] and e[1] < 1e-5, e
    # sag structure matrix → J in the light-cable limit
    sj = np.linalg.svd(f.jacobian(POSE), compute_uv=False).min()
    assert abs(float(_with(f, cable_mass=1e-4).sag_metrics(POSE, "catenary").sag_sigma_min) - sj) <= 1e-5 * sj


def _robots():
    ip = pk.load_robot("caspr:IPAnema_2")
    ip = _with(ip, cable_mass=np.full(8, 0.1))
    cg = pk.load_robot("wirex:CoGiRo")
    return {"fast": pk.CableRobot.fast_2001(), "ipanema": ip, "cogiro": cg}


ROBOTS = _robots()
#: Centres of the random poses (CoGiRo's file home, z = 1 m, cannot hold its weight).
CENTRE = {"fast": ROBOTS["fast"].home, "ipanema": ROBOTS["ipanema"].home, "cogiro": np.array([0.0, 0.0, 2.5, 0, 0, 0])}


def _equilibrium_pose(cr, centre, u):
    """A random reachable pose near home and unstretched lengths with the platform in
    equilibrium there (m > 6: lengths from a straight tension distribution with the
    parabolic sag correction, then the sag FK)."""
    if cr.n_cables == 6:
        span = np.array([20.0, 20.0, 20.0, 0.05, 0.05, 0.05])
        pose = centre + span * np.asarray(u)
        L0 = cr.catenary_statics(pose, model="catenary").unstretched
        return pose, L0
    span = np.array([0.3, 0.3, 0.2, 0.05, 0.05, 0.05])
    guess = centre + span * np.asarray(u)
    td = cr.tension_distribution(guess)
    if not td.success:
        return None
    t = np.maximum(np.asarray(td.tensions), 0.2 * np.max(td.tensions))
    ik = cr.ik_full(guess)
    c = np.asarray(ik.lengths)
    s = np.hypot(*(ik.vectors[:, :2].T))
    q = cr.cable_mass * cr.g
    L0 = c + q**2 * s**2 * c / (24 * t**2)
    fk = cr.fk(L0, guess, model="catenary")
    return fk.pose, L0


@settings(max_examples=9)
@example("fast", [0.0] * 6)
@example("ipanema", [0.5, -0.3, 0.2, 0.1, -0.8, 0.4])
@example("cogiro", [-1.0, 0.3, -1.0, 0.5, 0.2, -0.9])
@given(st.sampled_from(sorted(ROBOTS)), st.lists(st.floats(-1, 1), min_size=6, max_size=6))
def test_hypothesis_oracle_on_random_equilibria(name, u):
    cr = ROBOTS[name]
    try:
        out = _equilibrium_pose(cr, CENTRE[name], u)
    except ParakinError:
        out = None
    if out is None:  # no straight tension distribution at this guess
        assert u != [0.0] * 6 or name != "cogiro"
        return
    pose, L0 = out
    s = cr.sensitivity(pose, "catenary", unstretched=L0, full=True)
    assert s.residual <= 1e-6 * max(cr.weight, 1.0)
    # light, nearly taut cables of the small robots are very stiff and nonlinear: small steps
    h = (1e-4, 1e-6, 1e-4) if name == "fast" else (3e-8, 3e-9, 3e-8)
    A, B, S, r = ref.sensitivity(_ref_robot(cr), pose, L0, "catenary", hp=h[0], hr=h[1], hl=h[2])
    assert np.max(np.abs(r)) <= 1e-6 * max(cr.weight, 1.0)
    _close(s.dwrench, B, 1e-4)
    _close(s.stiffness_twist, A, 1e-4)
    _close(s.twist, S, 1e-4)
    _close(s.eigenvalues, np.linalg.eigvalsh((A + A.T) / 2), 1e-4)


def test_scan_metrics_equal_sag_metrics_and_are_thread_independent():
    cr = pk.CableRobot.fast_2001()
    rng = np.random.default_rng(3)
    P = cr.home + rng.uniform(-1, 1, (40, 6)) * np.array([20, 20, 20, 0.05, 0.05, 0.05])
    names = ["stiffness_min_eig", "sag_sigma_min", "stiffness_min_eig_catenary", "sag_sigma_min_catenary"]
    r1 = pk.scan(cr, P, metrics=names, threads=1, progress=False)
    r2 = pk.scan(cr, P, metrics=names, threads=2, progress=False)
    m = cr.sag_metrics(P)
    for n in names:
        assert np.array_equal(r1[n], r2[n])
    assert np.array_equal(r1["stiffness_min_eig"], m.stiffness_min_eig)
    assert np.array_equal(r1["sag_sigma_min"], m.sag_sigma_min)
    a = cr.sag_metrics(P, threads=1)
    b = cr.sag_metrics(P, threads=2)
    assert np.array_equal(a.stiffness_min_eig, b.stiffness_min_eig) and np.array_equal(a.status, b.status)
    assert np.all(a.stiffness_min_eig > 0)
    with pytest.raises(InputError):
        pk.scan(cr, P, metrics=["stiffness_min_eig_elastic"], progress=False)  # no EA
    with pytest.raises(InputError):
        pk.scan(ROBOTS["ipanema"], P[:2], metrics=["stiffness_min_eig"], progress=False)  # m = 8, no lengths


def test_top_heavy_platform_is_a_sag_singularity_straight_cables_do_not_see():
    # centre of mass 12 m above the anchors: the equilibrium is unstable (sym(A) not PD),
    # while rigid straight cables (6 of them fix the pose) see a regular Jacobian
    cr = _with(pk.CableRobot.fast_2001(), com=(0.0, 0.0, 12.0))
    s = cr.singularities(POSE, cables="catenary")
    assert s.stiffness_min_eig < 0 and s.singular
    st = cr.singularities(POSE)
    assert not st.singular and st.sigma_min > 0.5
    A = ref.sensitivity(_ref_robot(cr), POSE, cr.catenary_statics(POSE).unstretched)[0]
    assert np.linalg.eigvalsh((A + A.T) / 2)[0] < 0
    assert not pk.CableRobot.fast_2001().singularities(POSE, cables="catenary").singular


def test_sag_accuracy_bound():
    cr = pk.CableRobot.fast_2001()
    dl, dp = 0.1, 0.01
    b = cr.accuracy_bound(POSE, dl, dp, cables="catenary")
    s = cr.sensitivity(POSE, full=True)
    A, B, S, _ = ref.sensitivity(_ref_robot(cr), POSE, s.unstretched)
    _close(b.from_lengths, np.abs(S).sum(axis=1) * dl, 1e-5)
    np.testing.assert_allclose(b.from_anchors, np.abs(s.anchors).sum(axis=1) * dp, rtol=1e-14)
    # default unchanged; light cables → the straight bound
    base = cr.accuracy_bound(POSE, dl, dp)
    light = _with(cr, cable_mass=1e-4)
    _close(light.accuracy_bound(POSE, dl, dp, cables="catenary").worst, base.worst, 1e-3)
    batch = cr.accuracy_bound(np.array([POSE, POSE]), dl, dp, cables="catenary")
    np.testing.assert_array_equal(batch.worst[1], b.worst)
    with pytest.raises(InputError):
        cr.accuracy_bound(POSE, cables="bogus")


def test_bad_input():
    cr = pk.CableRobot.fast_2001()
    with pytest.raises(InputError):
        cr.sensitivity(POSE, "elastic")  # no EA
    with pytest.raises(InputError):
        cr.sensitivity(POSE, "nonsense")
    with pytest.raises(InputError):
        cr.sensitivity(POSE, unstretched=-np.ones(6))
    with pytest.raises(ParakinError):
        cr.sensitivity(POSE, unstretched=np.ones(6))  # shorter than the chords
    with pytest.raises(InputError):
        cr.sag_metrics(POSE, "straight")  # bars need EA
    bad = np.array([POSE, [np.nan] * 6, POSE])
    r = cr.sensitivity(bad, full=True)
    assert list(r.status) == [pk.Status.OK, pk.Status.INVALID_INPUT, pk.Status.OK]
    assert np.isnan(r.sensitivity[1]).all()
    m = cr.sag_metrics(bad)
    assert m.status[1] == pk.Status.INVALID_INPUT and np.isnan(m.stiffness_min_eig[1])
