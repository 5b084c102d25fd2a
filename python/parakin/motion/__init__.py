"""Motion: trajectories (:mod:`~parakin.motion.trajectories`, the FAST example of
:mod:`~parakin.motion.fast2001`), motion profiles (:mod:`~parakin.motion.profiles`), the
PID, winch and laser models (:mod:`~parakin.motion.control`) and the tracking simulation
(:mod:`~parakin.motion.tracking`)."""

from __future__ import annotations

from .fast2001 import fast_2001_trajectory
from .trajectories import Trajectory, fast_2001_motion, point_to_point

__all__ = ["Trajectory", "fast_2001_motion", "fast_2001_trajectory", "point_to_point"]
