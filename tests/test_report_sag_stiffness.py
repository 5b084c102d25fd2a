"""The report section "Stiffness with sagging cables": numbers agree with direct calls,
the figure is written, robots it cannot analyse get their one-line reason."""

import re
from pathlib import Path

import numpy as np

import parakin as pk
from parakin.report.render import Context
from parakin.report.sections.sag_stiffness import TITLE, assumed_ea, sag_stiffness, slice_poses


def test_fast_section_numbers_and_figure(tmp_path):
    cr = pk.CableRobot.fast_2001()
    s = sag_stiffness(cr, Context(out=Path(tmp_path), quick=True))
    assert s.title == TITLE
    assert (tmp_path / "sag_stiffness_map.png").stat().st_size > 10_000
    ea, assumed = assumed_ea(cr)
    assert assumed and np.allclose(ea, 1.0e11 * 6.28 / 7850)
    el = pk.CableRobot(cr.base, cr.platform, cr.mass, cable_mass=cr.cable_mass, ea=ea, home=cr.home)
    row = re.search(r"\| catenary \(inextensible\) \| ([^|]+) \| ([^|]+) \|", s.markdown)
    home = float(el.sag_metrics(cr.home, "catenary").stiffness_min_eig)
    assert float(row.group(1)) == float(f"{home:.4g}")
    _, _, P = slice_poses(cr, 9)
    lo = np.nanmin(el.sag_metrics(P, "elastic").stiffness_min_eig)
    row = re.search(r"\| elastic catenary \| ([^|]+) \| ([^|]+) \|", s.markdown)
    assert float(row.group(2)) == float(f"{lo:.4g}")
    # accuracy table: the straight row is Su's bound along the trajectory
    T = pk.fast_2001_trajectory(np.linspace(0.0, 100.0, 6))
    w = cr.accuracy_bound(T).worst.max(axis=0)
    row = re.search(r"\| straight \(Su Eq. 49\) \| ([^|]+) \|", s.markdown)
    assert float(row.group(1)) == float(f"{w[0] * 100:.2f}")
    assert "poses not PD" in s.markdown


def test_robots_it_cannot_analyse_say_why(tmp_path):
    ip = pk.load_robot("caspr:IPAnema_2")
    s = sag_stiffness(ip, Context(out=Path(tmp_path), quick=True))
    assert s.markdown.startswith("Not analysed") and "8" in s.markdown and not s.figures
    f = pk.CableRobot.fast_2001()
    light = pk.CableRobot(f.base, f.platform, f.mass, home=f.home)
    assert "massless" in sag_stiffness(light, Context(out=Path(tmp_path), quick=True)).markdown
