"""parakin — analysis of parallel manipulators.

Sagging-cable robots (Su et al. 2001, the FAST feed cabin; CASPR/WireX robots) and H4
Schoenflies robots (the InTech chapter "A Novel 4-DOF Parallel Manipulator H4"). The
numeric hot paths are Rust (``parakin._core``); this package is a thin, validated numpy
layer over them.

Quick start::

    import parakin as pk
    cr = pk.CableRobot.fast_2001()
    cr.ik(pk.fast_2001_trajectory(10.0))      # six straight cable lengths [m]
    h4 = pk.H4.chapter_example()
    h4.ik([5, -5, -30, 3.14159 / 6])          # Eq. (33): [13.021, -7.488, 9.679, 15.770]

Layout: leaf modules (:mod:`~parakin.errors`, :mod:`~parakin.status`,
:mod:`~parakin.config`, :mod:`~parakin.geometry`, :mod:`~parakin.solvers`), one package per
robot (:mod:`parakin.cable`, :mod:`parakin.h4`), then :mod:`parakin.motion`,
:mod:`parakin.scans`, :mod:`parakin.io`, :mod:`parakin.papers` and :mod:`parakin.report`.
Imports run one way, from the top of this list to the bottom. Conventions: CONVENTIONS.md.
"""

from __future__ import annotations

from . import _core, errors, geometry, solvers
from ._core import __version__
from .cable import CableRobot
from .cable import forces, statics
from .cable.statics import ApproximationError, CatenaryStatics
from .certify import CertifyResult, certify
from .config import set_threads
from .h4 import H4
from .h4.architecture import H4Conditions, H4Limits, H4LimitsCheck, H4Workspace
from .io.load import examples, load_robot, preset
from .motion import Trajectory, control, fast_2001_motion, fast_2001_trajectory, point_to_point
from .motion.control import LaserModel, PIDGains, WinchModel, tune_pid
from .motion.tracking import TrackingResult, simulate_tracking
from .scans import find_singularity, grid, register_metric, scan
from .solvers import bvls, nnls, real_roots, roots, roots_full
from .status import Status

__all__ = [
    "ApproximationError", "CableRobot", "CatenaryStatics", "H4", "H4Conditions", "H4Limits", "H4LimitsCheck",
    "H4Workspace", "LaserModel", "PIDGains", "Status", "TrackingResult", "Trajectory", "WinchModel",
    "__version__", "bvls", "control", "errors", "examples", "fast_2001_motion", "fast_2001_trajectory",
    "find_singularity", "forces", "geometry", "grid", "load_robot", "nnls",
    "point_to_point", "preset", "real_roots", "register_metric", "roots", "roots_full", "scan", "set_threads",
    "simulate_tracking", "solvers", "statics", "tune_pid",
]
__all__ += ["CertifyResult", "certify"]
