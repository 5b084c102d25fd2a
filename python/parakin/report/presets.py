"""Is this robot one of the papers' presets? The one place the report decides it (a user's
file with the same geometry counts as the preset: its paper comparisons then apply)."""

from __future__ import annotations

import numpy as np

from ..cable.model import CableRobot
from ..h4.model import H4


def is_fast_2001(robot) -> bool:
    """The FAST cabin of Su et al. 2001: same anchors, cabin mass and cable mass as
    :meth:`CableRobot.fast_2001`."""
    if getattr(robot, "kind", None) != "cable" or robot.n_cables != 6:
        return False
    f = CableRobot.fast_2001()
    return bool(np.allclose(robot.base, f.base) and np.allclose(robot.platform, f.platform)
                and robot.mass == f.mass and np.allclose(robot.cable_mass, f.cable_mass))


def is_h4_chapter(robot) -> bool:
    """The H4 chapter's example design (:meth:`H4.chapter_example`), exactly."""
    if getattr(robot, "kind", None) != "h4":
        return False
    ref = H4.chapter_example()
    return all(np.array_equal(getattr(robot, k), getattr(ref, k))
               for k in ("rail_origins", "rail_dirs", "rod_lengths", "e1", "e2")) and \
        robot.h == ref.h and robot.d == ref.d


__all__ = ["is_fast_2001", "is_h4_chapter"]
