"""The accuracy plots and the "Accuracy and tracking" report section (both robot kinds)."""

import numpy as np
import pytest

import parakin as pk
from parakin.report.plots import accuracy as pa
from parakin.report.render import Context
from parakin.report.sections.accuracy import accuracy_and_tracking as accuracy_section
from reference import catenary as cat


@pytest.mark.parametrize("robot", [pk.CableRobot.fast_2001(), pk.H4.chapter_example()], ids=["fast", "h4"])
def test_report_section_quick(robot, tmp_path):
    ctx = Context(out=tmp_path, progress=False, quick=True)
    sec = accuracy_section(robot, ctx)
    assert sec.title == "Accuracy and tracking"
    for f in sec.figures:
        assert (tmp_path / f).stat().st_size > 1000
    assert "tracking_error.png" in sec.figures and "accuracy_monte_carlo.png" in sec.figures
    if robot.kind == "cable":
        assert "not reproducible" in sec.markdown and "5.94 cm" in sec.markdown
        assert "cable_shapes.png" in sec.figures
        # the computed E_max printed in the section is the documented one (29.72 cm for x)
        assert "29.72 cm" in sec.markdown


def test_cable_shapes_are_catenaries_through_the_anchors(tmp_path):
    cr = pk.CableRobot.fast_2001()
    pose = pk.fast_2001_trajectory(100.0)
    curves, st = pa.cable_shapes(cr, pose)
    ik = cr.ik_full(pose)
    for i, c in enumerate(curves[0]):
        np.testing.assert_allclose(c[0], cr.base[i], atol=1e-9)
        np.testing.assert_allclose(c[-1], cr.base[i] + ik.vectors[i], atol=1e-6)
        # the arc length of the drawn curve is the catenary length (Eq. 7)
        arc = np.sum(np.linalg.norm(np.diff(c, axis=0), axis=1))
        assert arc == pytest.approx(float(np.atleast_2d(st.lengths)[0, i]), rel=1e-4)
        # and it sags below the chord
        assert c[len(c) // 2, 2] < 0.5 * (c[0, 2] + c[-1, 2])
    fig = pa.plot_cable_shapes(cr, pk.fast_2001_trajectory(np.array([0.0, 200.0])), tmp_path / "s.png")
    assert (tmp_path / "s.png").exists() and fig is not None
