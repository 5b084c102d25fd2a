"""Notebook display of result objects: a short ``repr`` (class, single/batch, status counts,
key fields), an HTML table for Jupyter, ``to_xarray`` on grid results."""

import re

import numpy as np
import pytest

import parakin as pk
from parakin import _display
from parakin.cable import forces, kinematics, statics, tension
from parakin.h4 import architecture, fk, kinematics as h4k, singularity
from parakin.scans import result as scan_result

MAX_LINES = _display.MAX_FIELDS + 2


def _check_short(text, cls_name, fields):
    lines = text.split("\n")
    assert lines[0].startswith(cls_name)
    assert len(lines) <= MAX_LINES and all(len(ln) <= _display.MAX_WIDTH for ln in lines)
    for f in fields:
        assert any(ln.strip().startswith(f) for ln in lines[1:]), (f, text)
    return lines


@pytest.fixture(scope="module")
def ipanema():
    return pk.load_robot("caspr:IPAnema_2")


def _poses(robot, n):
    P = np.tile(robot.home, (n, 1))
    P[:, 0] += np.linspace(-4.0, 4.0, n)  # the ends leave the feasible set
    return P


def test_tension_distribution_single_and_batch(ipanema):
    one = ipanema.tension_distribution(ipanema.home)
    lines = _check_short(repr(one), "TensionDistribution", ["tensions", "status", "method", "residual"])
    assert lines[0] == "TensionDistribution (single)"
    assert "'optimal'" in repr(one) and "float64 (8,)" in repr(one)
    P = _poses(ipanema, 5)
    many = ipanema.tension_distribution(P)
    lines = _check_short(repr(many), "TensionDistribution", ["tensions", "success", "status"])
    assert lines[0].startswith("TensionDistribution (batch of 5)")
    for s in ("optimal", "infeasible"):
        k = int(np.sum(many.status == s))
        assert k > 0 and f"{s} {k}" in lines[0]
    assert "(5, 8)" in repr(many)


def test_force_feasibility_names_status_codes(ipanema):
    r = ipanema.force_feasibility(_poses(ipanema, 7))
    lines = _check_short(repr(r), "ForceFeasibility", ["tensions", "verdict", "status"])
    n_ok, n_inf = int(np.sum(r.status == pk.Status.OK)), int(np.sum(r.status == pk.Status.INFEASIBLE))
    assert n_ok and n_inf and n_ok + n_inf == 7
    assert f"OK {n_ok}" in lines[0] and f"INFEASIBLE {n_inf}" in lines[0]


def test_large_batches_stay_short(ipanema):
    P = np.tile(ipanema.home, (20000, 1))
    P[:, 1] += np.linspace(-1, 1, 20000)
    ik = ipanema.ik_full(P)
    text = repr(ik)
    _check_short(text, "CableIK (batch of 20000)", ["lengths", "units", "status"])
    assert len(text) < 1500
    one = ipanema.ik_full(ipanema.home)
    _check_short(repr(one), "CableIK (single)", ["lengths"])


def test_h4_results_single_and_batch():
    h = pk.H4.chapter_example()
    one = h.ik_full(h.home)
    lines = _check_short(repr(one), "H4IK (single)", ["q", "status"])
    assert any(ln.split() == ["status", "OK"] for ln in lines)
    P = np.tile(h.home, (4, 1))
    P[:, 0] += [0.0, 5.0, 500.0, 0.0]  # one unreachable pose
    many = h.ik_full(P)
    lines = _check_short(repr(many), "H4IK (batch of 4)", ["q", "status"])
    assert "UNREACHABLE 1" in lines[0] and "OK 3" in lines[0]
    f = h.fk(h.ik(h.home))
    _check_short(repr(f), "H4FK", ["poses"] if hasattr(f, "poses") else [])


def test_repr_html_is_a_table(ipanema):
    r = ipanema.tension_distribution(_poses(ipanema, 3))
    h = r._repr_html_()
    assert h.startswith("<table") and h.endswith("</table>") and "TensionDistribution (batch of 3)" in h
    assert h.count("<tr>") == len(repr(r).split("\n")) - 1
    assert set(re.findall(r"</?([a-z]+)", h)) == {"table", "caption", "b", "tr", "th", "td"}  # text is escaped
    assert "&#x27;optimal&#x27;" not in h and "optimal" in h


def test_scan_grid_repr_and_xarray(ipanema):
    xs, ys = np.linspace(-1, 1, 5), np.linspace(-0.5, 0.5, 4)
    g = pk.grid(ipanema, x=xs, y=ys, base=ipanema.home)
    s = pk.scan(ipanema, g, metrics=["cond"], progress=False)
    lines = _check_short(repr(s), "ScanResult (grid 5 × 4 = 20)", ["values['cond']", "status"])
    assert "OK 20" in lines[0]
    assert "<table" in s._repr_html_()
    pytest.importorskip("xarray")
    ds = s.to_xarray()
    np.testing.assert_array_equal(ds["x"].values, xs)
    np.testing.assert_array_equal(ds["y"].values, ys)
    assert ds["cond"].dims == ("x", "y")


def test_grid_results_to_xarray():
    pytest.importorskip("xarray")
    h = pk.H4.chapter_example()
    xs, ys = np.linspace(-10, 10, 5), np.linspace(-8, 8, 3)
    m = h.lcaa_map(xs, ys)
    ds = m.to_xarray()
    np.testing.assert_allclose(ds["x"].values, xs)
    np.testing.assert_allclose(ds["y"].values, ys)
    np.testing.assert_array_equal(ds["sigma"].values, m.sigma)
    assert ds["sigma"].dims == ("x", "y") and ds.attrs["theta"] == m.theta
    zs, th = np.linspace(-60, -30, 3), np.array([0.0, 0.3])
    w = h.workspace(xs, ys, zs, th)
    ds = w.to_xarray()
    for dim, v in (("theta", th), ("x", xs), ("y", ys), ("z", zs)):
        np.testing.assert_allclose(ds[dim].values, v)
    np.testing.assert_array_equal(ds["reachable"].values, w.reachable)
    np.testing.assert_allclose(ds["volume"].values, w.volume)
    assert ds["volume"].dims == ("theta",)


RESULT_CLASSES = [forces.ForceFeasibility, forces.FeasibilityAlong, forces.TensionDistribution,
                  forces.WrenchFeasibleWorkspace, tension.Distribution, kinematics.CableIK,
                  statics.CatenaryStatics, statics.ApproximationError, statics.ElasticCatenarySolution,
                  architecture.H4LimitsCheck, architecture.H4Workspace, architecture.H4Conditions,
                  singularity.H4LCAA, singularity.H4Singularities, singularity.LCAAMap, fk.H4FK, fk.H4Track,
                  h4k.H4IK, scan_result.ScanResult, scan_result.Summary]


@pytest.mark.parametrize("cls", RESULT_CLASSES, ids=lambda c: c.__name__)
def test_result_classes_use_the_one_display(cls):
    assert cls.__repr__ is _display._repr and cls._repr_html_ is _display._repr_html
