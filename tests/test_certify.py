"""pk.certify and h4.fk(certified=True) (issue 14).

Oracles: float evaluations by independent numpy code (tests/reference is not needed: the
checks below are the definitions — det J from the CONVENTIONS.md Jacobian rows, lengths
|p + R b − a|, tensions from numpy.linalg.solve), mpmath for the interval enclosures, and
the closure equations of CONVENTIONS.md for the FK modes."""

import math
import signal
import threading
import time

import numpy as np
import pytest

import parakin as pk
from parakin import _core
from parakin.certify import certify

HOME = np.array([0.0, 0.0, -150.0, 0.0, 0.0, 0.0])
HALF = np.array([0.5, 0.5, 0.5, 0.01, 0.01, 0.01])


@pytest.fixture(scope="module")
def fast():
    return pk.CableRobot.fast_2001()


def _rot(a, b, g):
    ca, sa, cb, sb, cg, sg = math.cos(a), math.sin(a), math.cos(b), math.sin(b), math.cos(g), math.sin(g)
    rz = np.array([[ca, -sa, 0], [sa, ca, 0], [0, 0, 1]])
    ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    rx = np.array([[1, 0, 0], [0, cg, -sg], [0, sg, cg]])
    return rz @ ry @ rx


def _jac(robot, pose):
    """Independent Jacobian (CONVENTIONS.md rows [u, (R b) × u]) and lengths."""
    R = _rot(*pose[3:])
    rb = robot.platform @ R.T
    l = pose[:3] + rb - robot.base
    n = np.linalg.norm(l, axis=1)
    u = l / n[:, None]
    return np.hstack([u, np.cross(rb, u)]), n


def test_home_box_proved(fast):
    r = certify(fast, HOME - HALF, HOME + HALF, ["nonsingular", "lengths", "force_feasible"], l_min=100.0, l_max=400.0)
    for p in r.properties:
        assert r.verdict[p] == "proved"
        assert r.fraction[p]["proved"] == 1.0
        assert r.witness[p] is None
    # soundness at random points of the proved box (independent float oracle)
    rng = np.random.default_rng(1)
    s0 = None
    for _ in range(200):
        pose = HOME - HALF + 2 * HALF * rng.random(6)
        J, n = _jac(fast, pose)
        d = np.linalg.det(J)
        s0 = np.sign(d) if s0 is None else s0
        assert np.sign(d) == s0 and d != 0
        assert np.all((n >= 100) & (n <= 400))
        f = np.linalg.solve(J.T, [0, 0, -fast.mass * fast.g, 0, 0, 0])
        assert np.all(f >= 0)


def test_straddling_singularity_violated(fast):
    # det J₂ (float) changes sign between α = 1.57 and 1.58 at the home position
    lo = np.array([-0.01, -0.01, -150.01, 1.55, -0.001, -0.001])
    hi = np.array([0.01, 0.01, -149.99, 1.60, 0.001, 0.001])
    r = certify(fast, lo, hi, ["nonsingular"], max_boxes=200)
    assert r.verdict["nonsingular"] == "violated"
    w = r.witness["nonsingular"]
    assert np.all((lo <= w) & (w <= hi))
    J, _ = _jac(fast, w)
    d_home = np.linalg.det(_jac(fast, HOME)[0])
    assert abs(np.linalg.det(J)) < 1e-9 * abs(d_home)
    # the sign changes along the box: a certified "proved" would be wrong
    assert np.sign(np.linalg.det(_jac(fast, lo)[0])) != np.sign(np.linalg.det(_jac(fast, hi)[0]))


def test_fraction_sums_to_one_and_shrinking_never_flips(fast):
    lo = np.array([-0.01, -0.01, -150.01, 1.3, -0.001, -0.001])
    hi = np.array([0.01, 0.01, -149.99, 1.65, 0.001, 0.001])
    r = certify(fast, lo, hi, ["nonsingular", "lengths"], l_min=250, l_max=320, max_boxes=3000)
    assert r.verdict["nonsingular"] == "violated" and r.fraction["nonsingular"]["proved"] > 0.5
    for p in r.properties:
        assert sum(r.fraction[p].values()) == pytest.approx(1.0, abs=1e-12)
    codes = r.boxes["codes"]
    assert len(codes) == len(r.boxes["lo"])
    # a proved sub-box re-certified alone (and halves of it) stays proved
    j = list(r.properties).index("nonsingular")
    proved = np.nonzero(codes[:, j] == 1)[0]
    assert len(proved) > 0
    for b in proved[:5]:
        blo, bhi = r.boxes["lo"][b], r.boxes["hi"][b]
        c = 0.5 * (blo + bhi)
        for sub in [(blo, bhi), (blo, c), (c, bhi)]:
            assert certify(fast, *sub, ["nonsingular"]).verdict["nonsingular"] == "proved"
    # the witness is inside the box and sits at a sign change of det J
    w = r.witness["nonsingular"]
    assert w is not None and np.all((lo <= w) & (w <= hi))


def test_monotone_random_boxes(fast):
    rng = np.random.default_rng(7)
    for _ in range(20):
        c = HOME + np.array([20, 20, 20, 1.6, 0.3, 0.3]) * (2 * rng.random(6) - 1)
        h = np.array([1, 1, 1, 0.02, 0.02, 0.02]) * rng.random(6)
        big = certify(fast, c - h, c + h, ["nonsingular"], max_boxes=50)
        small = certify(fast, c - h / 4, c + h / 4, ["nonsingular"], max_boxes=50)
        if big.verdict["nonsingular"] == "proved":
            assert small.verdict["nonsingular"] == "proved"
        if small.verdict["nonsingular"] == "violated":
            assert big.verdict["nonsingular"] != "proved"


def test_force_upward_wrench_violated(fast):
    r = certify(fast, HOME - HALF, HOME + HALF, ["force_feasible"], wrench=[0, 0, 1e5, 0, 0, 0], max_boxes=200)
    assert r.verdict["force_feasible"] == "violated"
    J, _ = _jac(fast, r.witness["force_feasible"])
    f = np.linalg.solve(J.T, [0, 0, 1e5, 0, 0, 0])
    assert np.any(f < 0)


def test_force_bounds_tight_is_not_proved(fast):
    # tensions at home are 63108 N each (Su's weight split over six cables): an upper
    # bound below that must be violated, one just above proved on a small box
    r = certify(fast, HOME - HALF, HOME + HALF, ["force_feasible"], f_min=0, f_max=6.0e4, max_boxes=200)
    assert r.verdict["force_feasible"] == "violated"
    r = certify(fast, HOME - HALF / 10, HOME + HALF / 10, ["force_feasible"], f_min=6.2e4, f_max=6.4e4)
    assert r.verdict["force_feasible"] == "proved"


def test_serial_equals_parallel(fast):
    lo = np.array([-0.5, -0.5, -150.5, 1.50, -0.01, -0.01])
    hi = np.array([0.5, 0.5, -149.5, 1.65, 0.01, 0.01])
    a = certify(fast, lo, hi, ["nonsingular"], max_boxes=500, threads=1)
    b = certify(fast, lo, hi, ["nonsingular"], max_boxes=500)
    assert np.array_equal(a.boxes["lo"], b.boxes["lo"]) and np.array_equal(a.boxes["codes"], b.boxes["codes"])
    assert np.array_equal(a.witness["nonsingular"], b.witness["nonsingular"])


def test_budget_and_bad_input(fast):
    lo = np.array([-0.5, -0.5, -150.5, 1.50, -0.01, -0.01])
    hi = np.array([0.5, 0.5, -149.5, 1.65, 0.01, 0.01])
    r = certify(fast, lo, hi, ["nonsingular"], max_boxes=3)
    assert r.n_boxes == 3 and r.budget["exhausted"]
    assert sum(r.fraction["nonsingular"].values()) == pytest.approx(1.0)
    with pytest.raises(pk.errors.InputError):
        certify(fast, hi, lo)
    with pytest.raises(pk.errors.InputError):
        certify(fast, lo, hi, ["nosuch"])
    with pytest.raises(pk.errors.InputError):
        certify(fast, lo, [np.nan] * 6)
    with pytest.raises(pk.errors.InputError):
        certify(object(), lo, hi)


def test_ctrl_c_returns_partial(fast):
    lo = np.array([-5, -5, -155, -1.6, -0.3, -0.3])
    hi = np.array([5, 5, -145, 1.6, 0.3, 0.3])
    timer = threading.Timer(0.3, lambda: signal.raise_signal(signal.SIGINT))
    timer.start()
    try:
        r = certify(fast, lo, hi, ["nonsingular"], max_boxes=10**8, batch=256)
    finally:
        timer.cancel()
    assert r.interrupted
    assert sum(r.fraction["nonsingular"].values()) == pytest.approx(1.0)


@pytest.mark.parametrize("at", [1, 2, 3, 4, 5, 6, 7, 8])
def test_ctrl_c_in_the_middle_of_a_step_keeps_a_consistent_partial_result(fast, monkeypatch, at):
    """Regression: a Ctrl-C that landed between the updates of the open boxes' lower and
    upper corners (found by the CI run: 8192 lower vs 7680 upper corners, a ValueError
    instead of the partial result). The interrupt is injected at the at-th array
    concatenation of the run, i.e. inside the work-list update of some step."""
    lo = np.array([-5, -5, -155, -1.6, -0.3, -0.3])
    hi = np.array([5, 5, -145, 1.6, 0.3, 0.3])
    real = np.concatenate
    calls = [0]

    def flaky(*a, **k):
        calls[0] += 1
        if calls[0] == at:
            raise KeyboardInterrupt
        return real(*a, **k)

    monkeypatch.setattr(np, "concatenate", flaky)
    r = certify(fast, lo, hi, ["nonsingular"], max_boxes=2000, threads=1)
    monkeypatch.setattr(np, "concatenate", real)
    assert r.interrupted and calls[0] > at
    b = r.boxes
    assert b["lo"].shape == b["hi"].shape and len(b["codes"]) == len(b["lo"])
    # the boxes tile the initial box: no box lost, none counted twice
    assert sum(r.fraction["nonsingular"].values()) == pytest.approx(1.0, rel=1e-12)
    assert np.all(b["lo"] <= b["hi"]) and np.all(b["lo"] >= lo) and np.all(b["hi"] <= hi)


def test_h4_nonsingular():
    h4 = pk.H4.chapter_example()
    c = np.array([0.0, 0.0, -42.0, 0.0])
    h = np.array([1.0, 1.0, 1.0, 0.05])
    r = certify(h4, c - h, c + h, ["nonsingular"])
    assert r.verdict["nonsingular"] == "proved"
    rng = np.random.default_rng(3)
    for _ in range(100):
        p = c - h + 2 * h * rng.random(4)
        assert np.isfinite(np.linalg.det(h4.inverse_jacobian(p)))


def test_h4_nonsingular_violated_at_sign_change():
    h4 = pk.H4.chapter_example()
    # scan θ at the origin for a sign change of det J⁻¹ (float, product code is fine for
    # locating a box; the check of the witness below is the independent part)
    th = np.linspace(-1.5, 1.5, 601)
    P = np.tile([0.0, 0.0, -42.0, 0.0], (len(th), 1))
    P[:, 3] = th
    d = np.array([np.linalg.det(h4.inverse_jacobian(p)) for p in P])
    k = np.nonzero(np.sign(d[1:]) != np.sign(d[:-1]))[0]
    if len(k) == 0:
        pytest.skip("no sign change of det J⁻¹ along θ at the origin")
    lo = P[k[0]] - [0.01, 0.01, 0.01, 0]
    hi = P[k[0] + 1] + [0.01, 0.01, 0.01, 0]
    r = certify(h4, lo, hi, ["nonsingular"], max_boxes=500)
    assert r.verdict["nonsingular"] == "violated"
    w = r.witness["nonsingular"]
    assert np.all((lo <= w) & (w <= hi))


def _closure(h4, pose, q):
    """CONVENTIONS.md closure |B_i − A_i| − M_i (independent float oracle)."""
    x, y, z, t = pose
    e1, e2 = h4.e1, h4.e2
    B = np.stack([x + h4.h * e1 * math.cos(t), y + h4.h * e1 * math.sin(t) + h4.d * e2, np.full(4, z)], axis=1)
    A = h4.rail_origins + np.asarray(q)[:, None] * h4.rail_dirs
    return np.linalg.norm(B - A, axis=1) - h4.rod_lengths


@pytest.mark.parametrize("q", [[0, 0, 0, 0], [13.021, -7.488, 9.679, 15.770], [5, -3, 2, 1]])
def test_h4_fk_certified(q):
    h4 = pk.H4.chapter_example()
    f = h4.fk(q, certified=True)
    assert f.certified is True
    assert f.enclosures.shape == (f.count, 4, 2)
    for pose, enc in zip(f.poses, f.enclosures):
        assert np.all(enc[:, 1] - enc[:, 0] < 1e-8)
        th = pose[3] + 2 * math.pi * np.round((0.5 * (enc[3, 0] + enc[3, 1]) - pose[3]) / (2 * math.pi))
        p = np.array([*pose[:3], th])
        assert np.all(np.abs(p - enc.mean(axis=1)) < 1e-8)
        assert np.max(np.abs(_closure(h4, pose, q))) < 1e-8
    # plain call unchanged
    assert h4.fk(q).certified is None


def test_h4_fk_certified_batch_and_unreachable():
    h4 = pk.H4.chapter_example()
    f = h4.fk([[0, 0, 0, 0], [1e4, 0, 0, 0]], certified=True)
    assert f.certified.tolist() == [True, True]
    assert f.count[1] == 0


def test_interval_mpmath_enclosure(fast):
    """The Rust box kinematics enclose mpmath lengths at points of a box (via a
    degenerate box certify of the length bounds: l ∈ [l−1e-9, l+1e-9] must be proved)."""
    mpmath = pytest.importorskip("mpmath")
    mpmath.mp.dps = 40
    rng = np.random.default_rng(5)
    for _ in range(20):
        pose = HOME + np.array([10, 10, 10, 0.3, 0.3, 0.3]) * (2 * rng.random(6) - 1)
        a_, b_, g_ = (mpmath.mpf(v) for v in pose[3:])
        R = mpmath.matrix(_rot_mp(mpmath, a_, b_, g_))
        ls = []
        for i in range(6):
            b = mpmath.matrix([mpmath.mpf(v) for v in fast.platform[i]])
            rb = R * b
            l = [mpmath.mpf(pose[k]) + rb[k] - mpmath.mpf(fast.base[i][k]) for k in range(3)]
            ls.append(mpmath.sqrt(sum(c * c for c in l)))
        lmin, lmax = float(min(ls)), float(max(ls))
        r = certify(fast, pose, pose, ["lengths"], l_min=lmin * (1 - 1e-12), l_max=lmax * (1 + 1e-12))
        assert r.verdict["lengths"] == "proved"


def _rot_mp(mp, a, b, g):
    ca, sa, cb, sb, cg, sg = mp.cos(a), mp.sin(a), mp.cos(b), mp.sin(b), mp.cos(g), mp.sin(g)
    return [[ca * cb, ca * sb * sg - sa * cg, ca * sb * cg + sa * sg],
            [sa * cb, sa * sb * sg + ca * cg, sa * sb * cg - ca * sg],
            [-sb, cb * sg, cb * cg]]


def test_fast_tracking_box_proved(fast):
    """Su et al.'s claim on the example trajectory (t ∈ [0, 200 s]): the bounding box of
    the poses is proved singularity-free and force-feasible with the cabin weight."""
    P = pk.fast_2001_trajectory(np.linspace(0, 200, 401))
    r = certify(fast, P.min(0), P.max(0), ["nonsingular", "force_feasible"], max_boxes=20000)
    assert r.verdict == {"nonsingular": "proved", "force_feasible": "proved"}
    rng = np.random.default_rng(11)
    for _ in range(100):
        pose = P.min(0) + (P.max(0) - P.min(0)) * rng.random(6)
        J, _ = _jac(fast, pose)
        f = np.linalg.solve(J.T, [0, 0, -fast.mass * fast.g, 0, 0, 0])
        assert np.all(f > 0)


# --------------------------------------------------------------------------- m > 6 cables
# Oracle: scipy.optimize.linprog (HiGHS) on the independent Jacobian _jac and the weight
# wrench [0, 0, −m g, (R c) × F]; it shares no code with the interval proof or BVLS.

IPA_C = np.array([0.0, 0.0, 2.0, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def ipanema():
    return pk.load_robot("caspr:IPAnema_2")


def _weight(robot, pose):
    F = np.array([0.0, 0.0, -robot.mass * robot.g])
    return np.concatenate([F, np.cross(_rot(*pose[3:]) @ robot.com, F)])


def _lp_margin(robot, pose, w=None):
    """max t s.t. Jᵀ f = w, f_min + t ≤ f ≤ f_max − t: feasible iff t ≥ 0 (t < 0: the bounds
    must be relaxed by −t to balance w; None: not even then)."""
    from scipy.optimize import linprog
    J, _ = _jac(robot, pose)
    w = _weight(robot, pose) if w is None else np.asarray(w, float)
    m = robot.n_cables
    lo, hi = robot.f_min, robot.f_max
    A_ub = np.block([[-np.eye(m), np.ones((m, 1))], [np.eye(m), np.ones((m, 1))]])
    b_ub = np.concatenate([-lo, hi])
    r = linprog(np.r_[np.zeros(m), -1.0], A_ub=A_ub, b_ub=b_ub, A_eq=np.hstack([J.T, np.zeros((6, 1))]), b_eq=w,
                bounds=[(None, None)] * (m + 1), method="highs")
    return -r.fun if r.status == 0 else None


def test_redundant_box_proved(ipanema):
    h = np.array([0.05, 0.05, 0.05, 0.0436, 0.0436, 0.0436])  # 10 cm / 5° box
    r = certify(ipanema, IPA_C - h, IPA_C + h, ["force_feasible"], max_boxes=20000)
    assert r.verdict["force_feasible"] == "proved" and r.fraction["force_feasible"]["proved"] == 1.0
    rng = np.random.default_rng(2)
    for _ in range(100):
        t = _lp_margin(ipanema, IPA_C - h + 2 * h * rng.random(6))
        assert t is not None and t >= 0


def test_redundant_violated_witness(ipanema):
    h = np.array([0.05, 0.05, 0.05, 0.02, 0.02, 0.02])
    up = [0, 0, 2000.0, 0, 0, 0]
    r = certify(ipanema, IPA_C - h, IPA_C + h, ["force_feasible"], wrench=up, max_boxes=50)
    assert r.verdict["force_feasible"] == "violated"
    w = r.witness["force_feasible"]
    assert np.all((IPA_C - h <= w) & (w <= IPA_C + h))
    t = _lp_margin(ipanema, w, up)
    assert t is None or t < -1.0
    # and the float test agrees
    assert not ipanema.force_feasibility(w, wrench=up).feasible


def test_wrench_list(fast, ipanema):
    # every wrench of the list must be feasible: the weight alone proves, adding an
    # upward wrench violates (m = 6 and m = 8)
    for robot, c, h in [(fast, HOME, HALF / 10), (ipanema, IPA_C, np.array([0.01] * 3 + [0.005] * 3))]:
        wt = np.array([0, 0, -robot.mass * robot.g, 0, 0, 0])
        both = np.array([wt, 1.02 * wt])
        assert certify(robot, c - h, c + h, ["force_feasible"], wrench=both).verdict["force_feasible"] == "proved"
        up = np.array([wt, [0, 0, 1e7, 0, 0, 0]])
        r = certify(robot, c - h, c + h, ["force_feasible"], wrench=up, max_boxes=50)
        assert r.verdict["force_feasible"] == "violated"
    with pytest.raises(pk.errors.InputError):
        certify(fast, HOME - HALF, HOME + HALF, ["force_feasible"], wrench=np.zeros((0, 6)))
    with pytest.raises(pk.errors.InputError):
        certify(fast, HOME - HALF, HOME + HALF, ["force_feasible"], wrench=np.zeros((2, 5)))


from hypothesis import given, strategies as st  # noqa: E402


@given(c=st.lists(st.floats(-1, 1), min_size=6, max_size=6), w=st.lists(st.floats(0.05, 1), min_size=6, max_size=6),
       big=st.booleans())
def test_redundant_soundness(ipanema, c, w, big):
    """Random small boxes in the IPAnema frame: no sample of a proved box is infeasible by
    linprog, every witness is infeasible by linprog (a heavier platform load makes part of
    the frame infeasible)."""
    c = np.array([3.0, 2.5, 2.5, 0.4, 0.4, 0.4]) * np.asarray(c) + [0, 0, 2.5, 0, 0, 0]
    h = np.array([0.03, 0.03, 0.03, 0.02, 0.02, 0.02]) * np.asarray(w)
    wr = [0, 0, -800.0 if big else -98.0665, 0, 0, 0]
    r = certify(ipanema, c - h, c + h, ["force_feasible"], wrench=wr, max_boxes=30, threads=1)
    codes = r.boxes["codes"][:, 0]
    rng = np.random.default_rng(0)
    for blo, bhi in zip(r.boxes["lo"][codes == 1], r.boxes["hi"][codes == 1]):
        for _ in range(3):
            t = _lp_margin(ipanema, blo + (bhi - blo) * rng.random(6), wr)
            assert t is not None and t >= -1e-9
    if r.witness["force_feasible"] is not None:
        p = r.witness["force_feasible"]
        assert np.all((c - h <= p) & (p <= c + h))
        t = _lp_margin(ipanema, p, wr)
        assert t is None or t < 0

# ------------------------------------------------------------------ H4: J_S, limits (oracles: tests/reference)

from dataclasses import replace as _replace  # noqa: E402

from hypothesis import given, settings, strategies as st  # noqa: E402

import reference.h4_architecture as _HA  # noqa: E402
import reference.h4_lines as _HL  # noqa: E402

H4R = pk.H4.chapter_example()
_REF = _replace(_HA.chapter_params(), u=H4R.u)
_REF_LINES = _replace(_HL.h4_chapter_params(), u=H4R.u)
_REF_LIM = _HA.H4Limits()
#: chapter §4.4, Eq. (62): the architecture-singularity pose as printed (z = 0)
ARCH = np.array([-9.5812, -9.4130, 0.0, -1.5080])
H4_HOME = np.array([0.0, 0.0, -42.0, 0.0])


def _factors(P):
    """Oracle (constraint, parallel, serial (4,)) at poses (n, 4): det J_S = constraint ·
    parallel, det J⁻¹ = parallel / det J_P (reference.h4_lines)."""
    P = np.atleast_2d(P)
    _, c, p = _HL.h4_det_factors(P, _REF_LINES)
    s = np.einsum("nii->ni", _HL.h4_serial_jacobian(P, _REF_LINES))
    return c, p, s


def _corners(lo, hi):
    m = np.array(np.meshgrid(*[[0, 1]] * 4, indexing="ij")).reshape(4, -1).T
    return np.vstack([0.5 * (lo + hi), lo + m * (hi - lo)])


def _limits_ok(P):
    chk = _HA.check_limits(_REF, _REF_LIM, np.atleast_2d(P))
    th = np.atleast_2d(P)[:, 3]
    return chk.reachable & chk.stroke_ok & chk.cone_ok & (th >= -math.pi) & (th <= math.pi)


def _is_singular_witness(w, lo, hi, which):
    """The witness sits on a zero of a factor of det J_S (or of det J⁻¹): relative to the
    factor's size over the box corners it is tiny."""
    c, p, s = _factors(np.vstack([w, _corners(lo, hi)]))
    rel = [abs(p[0]) / np.nanmax(np.abs(p[1:])), abs(c[0]) / np.nanmax(np.abs(c[1:]))]
    if which == "nonsingular":
        rel += [np.min(np.abs(s[0]) / np.nanmax(np.abs(s[1:]), axis=0))]
    return min(rel) < 1e-7


def test_h4_architecture_singularity_box_violated():
    h = np.array([0.01, 0.01, 0.01, 0.001])
    lo, hi = ARCH - h, ARCH + h
    # the oracle: the whole box is reachable and det J_S takes both signs in it (else
    # "violated" could not be right)
    c, p, _ = _factors(_corners(lo, hi))
    assert np.all(np.isfinite(c * p)) and np.any(c * p > 0) and np.any(c * p < 0)
    r = certify(H4R, lo, hi, ["nonsingular", "constraint_nonsingular"], max_boxes=2000)
    for prop in r.properties:
        assert r.verdict[prop] == "violated"
        w = r.witness[prop]
        assert np.all((lo <= w) & (w <= hi))
        assert _is_singular_witness(w, lo, hi, prop)


def test_h4_regular_box_proved():
    h = np.array([0.5, 0.5, 0.5, 0.02])
    lo, hi = H4_HOME - h, H4_HOME + h
    r = certify(H4R, lo, hi, ["nonsingular", "constraint_nonsingular", "limits"])
    assert r.verdict == {"nonsingular": "proved", "constraint_nonsingular": "proved", "limits": "proved"}
    P = lo + (hi - lo) * np.random.default_rng(2).random((300, 4))
    c, p, s = _factors(P)
    for v in (c, p, *s.T):
        assert np.all(np.sign(v) == np.sign(v[0])) and np.all(v != 0)
    assert np.all(_limits_ok(P))


def test_h4_limits_violated_by_stroke():
    # q_max = 5 at the origin box: the oracle's IK gives q up to ~ ±0.5 h here, so a stroke
    # of [-40, 0.1] is violated somewhere in a box where q_3 > 0.1
    lim = pk.H4Limits(q_max=0.1)
    h = np.array([0.5, 0.5, 0.5, 0.02])
    lo, hi = H4_HOME - h, H4_HOME + h
    r = certify(H4R, lo, hi, ["limits"], limits=lim, max_boxes=500)
    assert r.verdict["limits"] == "violated"
    w = r.witness["limits"]
    q = _HA.ik(_REF, w)
    assert np.all((lo <= w) & (w <= hi)) and np.any(q > 0.1)
    # a box where every q stays below the bound is proved
    lo2, hi2 = H4_HOME - [0.01, 0.01, 2.0, 0.001], H4_HOME - [-0.01, -0.01, 1.0, -0.001]
    assert np.all(_HA.ik(_REF, _corners(lo2, hi2)) < 0.1)
    assert certify(H4R, lo2, hi2, ["limits"], limits=lim).verdict["limits"] == "proved"


_box_st = st.tuples(st.floats(-25, 25), st.floats(-25, 25), st.floats(-60, -20), st.floats(-1.4, 1.4),
                    st.floats(0.01, 3.0), st.floats(0.01, 3.0), st.floats(0.01, 3.0), st.floats(0.001, 0.2))


@settings(max_examples=30)
@given(_box_st)
def test_h4_soundness_random_boxes(b):
    c = np.array(b[:4])
    h = np.array(b[4:])
    lo, hi = c - h, c + h
    props = ["nonsingular", "constraint_nonsingular", "limits"]
    r = certify(H4R, lo, hi, props, max_boxes=40)
    rng = np.random.default_rng(0)
    for j, prop in enumerate(props):
        proved = np.nonzero(r.boxes["codes"][:, j] == 1)[0]
        for bi in proved[:6]:
            blo, bhi = r.boxes["lo"][bi], r.boxes["hi"][bi]
            P = blo + (bhi - blo) * rng.random((20, 4))
            if prop == "limits":
                assert np.all(_limits_ok(P))
                continue
            cc, pp, ss = _factors(P)
            vals = [cc, pp] + (list(ss.T) if prop == "nonsingular" else [])
            for v in vals:
                assert np.all(np.isfinite(v)) and np.all(np.sign(v) == np.sign(v[0])) and np.all(v != 0)
        w = r.witness[prop]
        if w is not None:
            assert np.all((lo <= w) & (w <= hi))
            if prop == "limits":
                assert not _limits_ok(w)[0]
            else:
                assert _is_singular_witness(w, lo, hi, prop)


def test_h4_serial_equals_parallel_and_bad_input():
    h = np.array([0.5, 0.5, 0.5, 0.02])
    a = certify(H4R, ARCH - h, ARCH + h, ["nonsingular", "limits"], max_boxes=300, threads=1)
    b = certify(H4R, ARCH - h, ARCH + h, ["nonsingular", "limits"], max_boxes=300)
    assert np.array_equal(a.boxes["lo"], b.boxes["lo"]) and np.array_equal(a.boxes["codes"], b.boxes["codes"])
    with pytest.raises(pk.errors.InputError):
        certify(H4R, ARCH - h, ARCH + h, ["limits"], limits="tight")
    with pytest.raises(pk.errors.InputError):
        certify(H4R, ARCH - h, ARCH + h, ["nonsingular"], limits=pk.H4Limits())
    with pytest.raises(pk.errors.InputError):
        certify(pk.CableRobot.fast_2001(), HOME - HALF, HOME + HALF, limits=pk.H4Limits())
    with pytest.raises(pk.errors.InputError):
        certify(H4R, ARCH - h, ARCH + h, progress="yes")


# ------------------------------------------------------------------ infrastructure


def test_progress_callback(fast):
    lo = np.array([-0.01, -0.01, -150.01, 1.3, -0.001, -0.001])
    hi = np.array([0.01, 0.01, -149.99, 1.65, 0.001, 0.001])
    seen = []
    r = certify(fast, lo, hi, ["nonsingular", "lengths"], l_min=250, l_max=320, max_boxes=3000,
                progress=lambda d: seen.append((time.perf_counter(), d)))
    assert seen and seen[-1][1]["done"] and not any(d["done"] for _, d in seen[:-1])
    ts = [t for t, _ in seen[:-1]]
    assert all(b - a >= 0.19 for a, b in zip(ts, ts[1:]))
    last = seen[-1][1]
    assert last["n_boxes"] == r.n_boxes and last["open"] > 0 and r.budget["exhausted"]
    assert set(last["fraction"]) == {"nonsingular", "lengths"}
    for p in r.properties:
        for v in ("proved", "violated", "undecided"):
            assert last["fraction"][p][v] == pytest.approx(r.fraction[p][v], abs=1e-12)
    # shares are monotone: decided volume never shrinks
    pr = [d["fraction"]["nonsingular"]["proved"] for _, d in seen]
    assert all(b >= a - 1e-12 for a, b in zip(pr, pr[1:]))


def test_progress_true_prints_to_stderr(fast, capsys):
    certify(fast, HOME - HALF, HOME + HALF, ["nonsingular"], progress=True)
    err = capsys.readouterr().err
    assert "certify:" in err and "nonsingular" in err and err.endswith("\n")


def test_dask_client_identical():
    distributed = pytest.importorskip("distributed")
    cr = pk.CableRobot.fast_2001()
    lo = np.array([-0.5, -0.5, -150.5, 1.50, -0.01, -0.01])
    hi = np.array([0.5, 0.5, -149.5, 1.65, 0.01, 0.01])
    h = np.array([0.5, 0.5, 0.5, 0.02])
    local_c = certify(cr, lo, hi, ["nonsingular", "force_feasible"], max_boxes=400, batch=64)
    local_h = certify(H4R, ARCH - h, ARCH + h, ["nonsingular", "limits"], max_boxes=300, batch=64)
    with distributed.Client(processes=False, n_workers=2, threads_per_worker=1, dashboard_address=None) as client:
        dc = certify(cr, lo, hi, ["nonsingular", "force_feasible"], max_boxes=400, batch=64, client=client)
        dh = certify(H4R, ARCH - h, ARCH + h, ["nonsingular", "limits"], max_boxes=300, batch=64, client=client)
    for a, b in ((local_c, dc), (local_h, dh)):
        assert a.verdict == b.verdict and a.fraction == b.fraction
        for key in ("lo", "hi", "codes"):
            assert np.array_equal(a.boxes[key], b.boxes[key])
        for p in a.properties:
            assert (a.witness[p] is None) == (b.witness[p] is None)
            if a.witness[p] is not None:
                assert np.array_equal(a.witness[p], b.witness[p])


def test_ctrl_c_inside_a_long_batch(fast):
    """With the default batch (2048 boxes, several seconds of kernel work), Ctrl-C still
    returns within about a kernel call (capped at ~0.2 s) of the signal."""
    lo = np.array([-20, -20, -170, -1.6, -0.5, -0.5])
    hi = np.array([20, 20, -130, 1.6, 0.5, 0.5])
    when = []

    def fire():
        when.append(time.perf_counter())
        signal.raise_signal(signal.SIGINT)

    timer = threading.Timer(1.0, fire)
    timer.start()
    try:
        r = certify(fast, lo, hi, ["nonsingular", "force_feasible"], max_boxes=10**8, threads=1)
    finally:
        timer.cancel()
    back = time.perf_counter()
    assert r.interrupted and when
    assert back - when[0] < 1.0
    assert sum(r.fraction["nonsingular"].values()) == pytest.approx(1.0)
