"""Design reports of redundant (m > 6) and user cable robots: the tension distribution within
the bounds, the capacity-margin (wrench-feasible workspace) slice, cable-cable interference,
and one clear line for every analysis that does not apply.

Numbers are read back from the written report and checked against independent oracles:
``Jᵀ f = w`` with the weight wrench built here (scipy rotation), the bounds, the optimum of
``min ‖f − f_m‖`` with the bounds and the capacity margin from ``tests/reference/forces.py``.
"""

import csv
import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import parakin as pk
import reference.forces as ref
from parakin.report import cli
from parakin.report.sections import wrench as W

G0 = 9.80665


def _analyze(robot, out):
    assert cli.main(["analyze", str(robot), "--out", str(out), "--quick", "--no-progress"]) == 0
    return (out / "report.md").read_text()


def _table_after(md, heading):
    """Rows (lists of cell strings) of the first Markdown table after the line ``heading``."""
    lines = md.split("\n")
    i = next(k for k, ln in enumerate(lines) if ln.startswith(heading))
    while not lines[i].startswith("|"):
        i += 1
    rows = []
    while i < len(lines) and lines[i].startswith("|"):
        rows.append([c.strip() for c in lines[i].strip().strip("|").split("|")])
        i += 1
    return rows[0], rows[2:]


def _weight_wrench(robot, pose):
    R = Rotation.from_euler("ZYX", pose[3:]).as_matrix()  # Rz(α) Ry(β) Rx(γ)
    F = np.array([0.0, 0.0, -robot.mass * G0])
    return np.r_[F, np.cross(R @ robot.com, F)]


def _sections(md):
    return [ln[3:] for ln in md.split("\n") if ln.startswith("## ")]


@pytest.fixture(scope="module")
def ipanema_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("ipanema")
    return out, _analyze("caspr:IPAnema_2", out)


def test_ipanema_tension_distribution_within_bounds(ipanema_report):
    out, md = ipanema_report
    robot = pk.load_robot("caspr:IPAnema_2")
    assert robot.n_cables == 8
    assert "This section failed" not in md
    # the home table: every tension within [f_min, f_max] and not the least-squares answer
    # with cables at exactly 0 N
    hdr, rows = _table_after(md, "**Tension distribution at the home pose:**")
    assert hdr[:4] == ["cable", "f_min [N]", "tension [N]", "f_max [N]"] and len(rows) == 8
    f_home = np.array([float(r[2]) for r in rows])
    assert np.all(f_home >= robot.f_min) and np.all(f_home <= robot.f_max)
    assert np.all(f_home > 1.0)
    # every pose of the per-pose table: the statics and the bounds, checked independently
    _, verdicts = _table_after(md, "**Method and verdict per pose**")
    assert [v[3] for v in verdicts] == ["optimal"] * 5 and all(v[-1] == "yes" for v in verdicts)
    with open(out / "tension_distribution.csv") as fh:
        data = list(csv.DictReader(fh))
    _, tens_rows = _table_after(md, "**Tensions per pose [N]:**")
    assert len(data) == len(tens_rows) == 5
    lo, hi = robot.f_min, robot.f_max
    fm = 0.5 * (lo + hi)
    for row, md_row in zip(data, tens_rows):
        pose = np.array([float(row[k]) for k in ("x", "y", "z", "a", "b", "c")])
        f = np.array([float(row[f"f_{i}"]) for i in range(8)])
        np.testing.assert_allclose([float(v) for v in md_row[1:]], f, rtol=1e-5)  # the report prints these
        J = robot.jacobian(pose)
        w = _weight_wrench(robot, pose)
        assert np.linalg.norm(J.T @ f - w) <= 1e-9 * robot.weight
        assert np.all(f >= lo - 1e-9) and np.all(f <= hi + 1e-9)
        # the optimum of min ‖f − f_m‖₂ within the bounds, from the reference implementation
        r = ref.tension_distribution(J, w, lo, hi, method="qp")
        np.testing.assert_allclose(f, r.tensions, rtol=1e-7, atol=1e-7 * hi.max())
        assert np.linalg.norm(f - fm) <= np.linalg.norm(r.tensions - fm) + 1e-9
    # the home row of the CSV is the home table
    np.testing.assert_allclose(f_home, [float(data[0][f"f_{i}"]) for i in range(8)], rtol=1e-5)
    assert "every tension is within its bounds: **True**" in md


def test_ipanema_capacity_margin_figure_and_numbers(ipanema_report):
    out, md = ipanema_report
    robot = pk.load_robot("caspr:IPAnema_2")
    assert (out / "capacity_margin.png").stat().st_size > 10_000
    assert (out / "cable_interference.png").stat().st_size > 10_000
    assert "![capacity_margin.png](capacity_margin.png)" in md
    _, rows = _table_after(md, "Wrench-feasible workspace over an x-y slice")
    vals = {r[0]: r[1] for r in rows}
    frac = float(re.sub(r"\*", "", vals["**fraction of the slice with positive margin (box)**"]))
    frac_w = float(vals["fraction of the slice with positive margin (weight only)"])
    assert 0.0 < frac < frac_w < 1.0  # a smaller box-feasible set inside the static one
    # margins at home against the reference hyperplane-shifting implementation
    home = robot.home
    J = robot.jacobian(home)
    w = _weight_wrench(robot, home)
    L = float(np.max(np.linalg.norm(robot.platform, axis=1)))
    d = W.BOX_FRACTION * robot.mass * G0 * np.r_[1, 1, 1, L, L, L]
    weights = np.r_[1, 1, 1, 1 / L, 1 / L, 1 / L]
    s_box = ref.capacity_margin(J, robot.f_min, robot.f_max, w - d, w + d, weights=weights)
    s_w = ref.capacity_margin(J, robot.f_min, robot.f_max, w, w, weights=weights)
    assert float(vals["capacity margin at home (box) [N]"]) == pytest.approx(float(s_box), rel=1e-5)
    assert float(vals["capacity margin at home (weight only) [N]"]) == pytest.approx(float(s_w), rel=1e-5)
    assert 0 < s_box < s_w


def test_cable_interference_distance_matches_brute_force():
    """The smallest cable-cable distance at home against a dense sampling of both segments."""
    robot = pk.load_robot("caspr:IPAnema_2")
    pairs = W._pairs(robot)
    d, k = W.min_cable_distance(robot, robot.home[None], pairs)
    ends = robot.home[:3] + robot.platform  # home orientation is zero
    t = np.linspace(0, 1, 801)
    best = np.inf
    for i, j in pairs:
        A = robot.base[i] + t[:, None] * (ends[i] - robot.base[i])
        B = robot.base[j] + t[:, None] * (ends[j] - robot.base[j])
        best = min(best, float(np.min(np.linalg.norm(A[:, None] - B[None], axis=2))))
    assert d[0] <= best + 1e-12 and d[0] == pytest.approx(best, abs=0.02 * np.max(np.ptp(robot.base, axis=0)) / 800)


def test_user_toml_with_eight_cables_gets_the_same_sections(ipanema_report, tmp_path):
    _, md_ref = ipanema_report
    robot = pk.load_robot("caspr:IPAnema_2")
    f = tmp_path / "my_robot.toml"
    robot.to_toml(f)
    md = _analyze(f, tmp_path / "r")
    assert "This section failed" not in md
    assert _sections(md) == _sections(md_ref)
    for s in ("Force feasibility", "Wrench-feasible workspace (capacity margin)", "Cable-cable interference"):
        assert s in _sections(md)
    assert "Tension distribution at the home pose" in md
    assert (tmp_path / "r" / "capacity_margin.png").exists()
    # analyses that do not apply say so in one line
    assert "Catenary statics needs exactly 6 cables" in md
    assert "Exact-FK Monte Carlo not run" in md


def test_infinite_f_max_says_why_capacity_margin_is_not_analysed(tmp_path):
    robot = pk.load_robot("caspr:IPAnema_2")
    d = robot.to_dict()
    d["f_max"] = [float("inf")] * 8
    r2 = pk.CableRobot(**{k: d[k] for k in ("base", "platform", "mass", "com")}, f_min=0.0, f_max=np.inf,
                       name="user robot", home=robot.home)
    from parakin.report import analyze

    md = analyze(r2, tmp_path, progress=False, quick=True).read_text()
    assert "This section failed" not in md
    assert "Not analysed: the capacity margin needs finite tension limits" in md
    assert "method `lp-sum`" in md and "Cable-cable interference" in _sections(md)


def test_fast_2001_report_keeps_its_chapter_sections(tmp_path):
    md = _analyze("fast-2001", tmp_path)
    secs = _sections(md)
    assert "Wrench-feasible workspace (capacity margin)" not in secs and "Cable-cable interference" not in secs
    assert "Tension distribution at the home pose" not in md
