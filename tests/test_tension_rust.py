"""The Rust tension distribution (m ≥ 6) against independent oracles.

Oracles: the numpy reference ``reference.forces.tension_distribution`` (same algorithms,
numpy SVD / lstsq and scipy HiGHS, shares no code with the Rust kernel), scipy's
``linprog`` (HiGHS) for the LP optima and the feasibility verdict, scipy's ``minimize``
(SLSQP) for the QP optimum, and the equilibrium/bounds of every returned distribution.
"""

import itertools

import numpy as np
import pytest
from scipy.optimize import linprog, minimize

import parakin as pk
from parakin import _core
from parakin.errors import InputError

try:
    from reference import forces as ref_forces
    from reference.kinematics import cable_jacobian
except ImportError:
    from parakin.reference import forces as ref_forces
    from parakin.reference.kinematics import cable_jacobian

LO, HI = 10.0, 1000.0
NAMES = _core.tension_code_names()
OUTCOME = np.array(NAMES["outcome"])
METHOD = np.array(NAMES["method"])


def cube8_geometry():
    """8-cable cube robot of the derivation note: base at the corners of [-2, 2]^3, a
    0.3 x 0.2 x 0.1 m box platform with crossed cables."""
    base, plat = [], []
    for sx, sy, sz in itertools.product((-1, 1), repeat=3):
        base.append([2.0 * sx, 2.0 * sy, 2.0 * sz])
        plat.append([-0.15 * sx, 0.10 * sy, 0.05 * sz] if sz > 0 else [0.15 * sx, -0.10 * sy, 0.05 * sz])
    return np.array(base), np.array(plat)


def problems(n, seed, wscale=1.0):
    rng = np.random.default_rng(seed)
    base, plat = cube8_geometry()
    poses = np.c_[rng.uniform(-0.5, 0.5, (n, 3)), rng.uniform(-0.2, 0.2, (n, 3))]
    J = np.ascontiguousarray(cable_jacobian(base, plat, poses))
    w = np.c_[rng.normal(size=(n, 3)) * 300.0, rng.normal(size=(n, 3)) * 30.0] * wscale
    return J, np.ascontiguousarray(w)


def rust(J, w, method="auto", fallback="qp", lo=LO, hi=HI, threads=0):
    m = J.shape[1]
    return _core.tension_distribution_batch(J, w, np.full(m, float(lo)), np.full(m, float(hi)), method, fallback,
                                            threads=threads)


def lp_margin(J, w, lo, hi):
    """Largest uniform clearance s of a distribution from the bounds (HiGHS), -inf if none."""
    m = J.shape[0]
    c = np.r_[np.zeros(m), -1.0]
    A_ub = np.hstack([np.vstack([-np.eye(m), np.eye(m)]), np.ones((2 * m, 1))])
    b_ub = np.r_[-lo, hi]
    r = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=np.hstack([J.T, np.zeros((6, 1))]), b_eq=w,
                bounds=[(None, None)] * (m + 1), method="highs")
    return -r.fun if r.status == 0 else -np.inf


def check_distributions(J, w, r, lo=LO, hi=HI):
    """Every success lies within the bounds and balances the wrench."""
    ok = np.isin(OUTCOME[r["outcome"]], ("optimal", "feasible"))
    f = r["tensions"][ok]
    assert np.all(f >= lo) and np.all(f <= hi)
    res = np.einsum("nji,nj->ni", J[ok], f) - w[ok]
    assert np.max(np.abs(res), initial=0.0) <= 1e-9 * HI
    np.testing.assert_allclose(r["residual"][ok], np.linalg.norm(res, axis=1), atol=1e-9 * HI)
    assert np.all(np.isnan(r["tensions"][~ok]))
    return ok


@pytest.mark.parametrize("method", ["closed-form", "improved", "qp", "auto", "lp-sum", "lp-max"])
def test_rust_matches_the_reference_oracle(method):
    J, w = problems(400, 11, wscale=1.3)
    r = rust(J, w, method)
    ref = ref_forces.tension_distribution(J, w, LO, HI, method=method)
    ok = check_distributions(J, w, r)
    np.testing.assert_array_equal(OUTCOME[r["outcome"]], ref.status)
    np.testing.assert_array_equal(METHOD[r["method"]], ref.method)
    np.testing.assert_array_equal(r["dropped"], ref.dropped)
    np.testing.assert_array_equal(ok, ref.success)
    assert 20 < ok.sum() < 400  # both kinds of rows are exercised
    if method.startswith("lp"):
        # LP optima need not be unique: compare the objective
        obj = (lambda f: f.sum(1)) if method == "lp-sum" else (lambda f: f.max(1))
        np.testing.assert_allclose(obj(r["tensions"][ok]), obj(ref.tensions[ok]), atol=1e-6 * HI)
    else:
        np.testing.assert_allclose(r["tensions"][ok], ref.tensions[ok], atol=1e-8 * HI)


def test_lp_methods_equal_scipy_linprog():
    J, w = problems(150, 3, wscale=1.5)
    lo, hi = np.full(8, LO), np.full(8, HI)
    rs = rust(J, w, "lp-sum")
    rm = rust(J, w, "lp-max")
    n_feas = 0
    for k in range(len(w)):
        a = linprog(np.ones(8), A_eq=J[k].T, b_eq=w[k], bounds=list(zip(lo, hi)), method="highs")
        c = np.r_[np.zeros(8), 1.0]
        b = linprog(c, A_ub=np.hstack([np.eye(8), -np.ones((8, 1))]), b_ub=np.zeros(8),
                    A_eq=np.hstack([J[k].T, np.zeros((6, 1))]), b_eq=w[k], bounds=list(zip(lo, hi)) + [(None, None)],
                    method="highs")
        if abs(lp_margin(J[k], w[k], lo, hi)) < 1e-6 * HI:
            continue  # on the feasibility boundary the verdict is not certain
        assert (a.status == 0) == (OUTCOME[rs["outcome"][k]] == "optimal")
        assert (b.status == 0) == (OUTCOME[rm["outcome"][k]] == "optimal")
        if a.status == 0:
            n_feas += 1
            assert rs["tensions"][k].sum() == pytest.approx(a.fun, abs=1e-6 * HI)
            assert rm["tensions"][k].max() == pytest.approx(b.fun, abs=1e-6 * HI)
        else:
            assert a.status == 2 and OUTCOME[rs["outcome"][k]] == "infeasible"
    assert 10 < n_feas < 140


def test_qp_is_the_scipy_minimum_and_certifies_infeasibility():
    J, w = problems(60, 5, wscale=1.4)
    lo, hi = np.full(8, LO), np.full(8, HI)
    fm = 0.5 * (lo + hi)
    r = rust(J, w, "qp")
    check_distributions(J, w, r)
    n_feas = 0
    for k in range(len(w)):
        margin = lp_margin(J[k], w[k], lo, hi)
        if abs(margin) < 1e-6 * HI:
            continue
        if margin < 0:
            assert OUTCOME[r["outcome"][k]] == "infeasible"
            continue
        n_feas += 1
        assert OUTCOME[r["outcome"][k]] == "optimal"
        f = r["tensions"][k]
        opt = minimize(lambda x: 0.5 * np.sum((x - fm) ** 2) / HI**2, f + 5.0, jac=lambda x: (x - fm) / HI**2,
                       bounds=list(zip(lo, hi)), constraints=[{"type": "eq", "fun": lambda x: (J[k].T @ x - w[k]) / HI,
                                                               "jac": lambda x: J[k].T / HI}],
                       method="SLSQP", options={"ftol": 1e-15, "maxiter": 500})
        assert opt.success
        # ours is at least as good as SLSQP's (which stops at its tolerance) and close to it
        assert np.sum((f - fm) ** 2) <= np.sum((opt.x - fm) ** 2) + 1e-6 * HI
        np.testing.assert_allclose(f, opt.x, atol=1e-3 * HI)
    assert n_feas > 5


def test_pinned_case_where_the_improved_closed_form_misses():
    # derivation note §4.5: cube seed 589, w x 1.5 — the improved method fixes the wrong cable
    rng = np.random.default_rng(589)
    base, plat = cube8_geometry()
    pose = np.r_[rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.2, 0.2, 3)]
    J = cable_jacobian(base, plat, pose)[None]
    w = 1.5 * np.r_[rng.normal(size=3) * 300.0, rng.normal(size=3) * 30.0][None]
    assert lp_margin(J[0], w[0], np.full(8, LO), np.full(8, HI)) > 10.0
    imp = rust(J, w, "improved")
    assert OUTCOME[imp["outcome"][0]] == "not-found" and np.all(np.isnan(imp["tensions"]))
    auto = rust(J, w)
    assert OUTCOME[auto["outcome"][0]] == "optimal" and METHOD[auto["method"][0]] == "qp"
    for fb in ("lp-sum", "lp-max"):
        r = rust(J, w, fallback=fb)
        assert OUTCOME[r["outcome"][0]] == "optimal" and METHOD[r["method"][0]] == fb
    r = rust(J, w, fallback=None)
    assert OUTCOME[r["outcome"][0]] == "not-found" and METHOD[r["method"][0]] == "auto"


def test_poses_path_equals_the_jacobian_path_and_threads_agree():
    base, plat = cube8_geometry()
    cr = pk.CableRobot(base, plat, mass=30.0, f_min=LO, f_max=HI)
    rng = np.random.default_rng(2)
    P = np.c_[rng.uniform(-0.4, 0.4, (3000, 3)), rng.uniform(-0.2, 0.2, (3000, 3))]
    J = np.ascontiguousarray(cr.jacobian(P))
    W = np.tile([0.0, 0.0, -30.0 * cr.g, 0.0, 0.0, 0.0], (len(P), 1))
    lo, hi = np.full(8, LO), np.full(8, HI)
    a = _core.cable_tension_distribution(cr._model, P, None, lo, hi, "auto", "qp", threads=1)
    b = _core.cable_tension_distribution(cr._model, P, None, lo, hi, "auto", "qp", threads=2)
    c = rust(J, W, threads=1)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])  # bitwise, serial vs parallel
    np.testing.assert_allclose(a["tensions"], c["tensions"], rtol=1e-12, atol=1e-9)
    np.testing.assert_array_equal(a["outcome"], c["outcome"])
    check_distributions(J, W, a)


def test_infinite_upper_bounds_only_for_lp_and_bad_input():
    J, w = problems(3, 1)
    r = rust(J, w, "lp-sum", hi=np.inf)
    ok = OUTCOME[r["outcome"]] == "optimal"
    assert ok.any() and np.all(r["tensions"][ok] >= LO)
    for method in ("closed-form", "improved", "qp", "auto"):
        with pytest.raises(InputError):
            rust(J, w, method, hi=np.inf)
    with pytest.raises(InputError):
        rust(J, w, "simplex")
    with pytest.raises(InputError):
        rust(J, w, fallback="improved")
    with pytest.raises(InputError):
        rust(J, w, lo=2 * HI)  # f_min > f_max
    Jb = J.copy()
    Jb[1, 2, 3] = np.nan
    r = rust(Jb, w)
    assert OUTCOME[r["outcome"][1]] == "invalid" and r["status"][1] == pk.Status.INVALID_INPUT
    assert np.all(np.isnan(r["tensions"][1])) and OUTCOME[r["outcome"][0]] != "invalid"
    with pytest.raises(InputError):
        rust(J[:, :5], w)  # m < 6


def test_fast_home_has_equal_tensions_with_m_equal_six():
    # m = 6: the distribution is unique; at home all six FAST tensions equal 63 108.1 N
    cr = pk.CableRobot.fast_2001()
    home = np.array([[0.0, 0.0, -150.0, 0.0, 0.0, 0.0]])
    r = _core.cable_tension_distribution(cr._model, home, None, np.zeros(6), np.full(6, 1e6), "auto", "qp")
    assert OUTCOME[r["outcome"][0]] == "optimal"
    np.testing.assert_allclose(r["tensions"][0], 63108.1, rtol=1e-6)
