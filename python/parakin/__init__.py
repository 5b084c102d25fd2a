"""parakin — analysis of parallel manipulators.

Sagging-cable robots (Su et al. 2001, the FAST feed cabin) and H4 Schoenflies robots
(the InTech chapter "A Novel 4-DOF Parallel Manipulator H4"). The numeric hot paths are
Rust (``parakin._core``); this package is a thin, validated numpy layer over them.

Quick start::

    import parakin as pk
    cr = pk.CableRobot.fast_2001()
    cr.ik(pk.fast_2001_trajectory(10.0))      # six straight cable lengths [m]
    h4 = pk.H4.chapter_example()
    h4.ik([5, -5, -30, 3.14159 / 6])          # Eq. (33): [13.021, -7.488, 9.679, 15.770]

Conventions: see ``parakin.conventions`` (mirrors ``CONVENTIONS.md``).
"""

from __future__ import annotations

from . import _core, errors
from ._core import __version__
from .cable import CableRobot
from .config import set_threads
from .h4 import H4
from .io import load_robot, preset
from .status import Status
from .trajectory import fast_2001_trajectory

# --- area: fk ---
from . import h4_fk
from .roots import roots, roots_full

# --- area: statics ---
from . import statics
from .statics import CatenaryStatics, ApproximationError

# --- area: forces ---
from . import forces
from .forces import bvls, nnls

# --- area: importers ---
from . import importers

# --- area: singularity ---

# --- area: scan ---
from . import scan_metrics as _scan_metrics  # noqa: E402,F401  (registers cross-area metrics)
from .workspace_scan import find_singularity, grid, register_metric, scan

# --- area: accuracy ---
from . import accuracy, control, motion
from .control import LaserModel, PIDGains, TrackingResult, WinchModel, simulate_tracking, tune_pid
from .motion import Trajectory, fast_2001_motion, point_to_point

# --- area: architecture ---
from . import h4_architecture
from .h4_architecture import H4Conditions, H4Limits, H4LimitsCheck, H4Workspace

__all__ = [
    "CableRobot",
    "H4",
    "Status",
    "errors",
    "fast_2001_trajectory",
    "load_robot",
    "preset",
    "set_threads",
    "__version__",

    # --- area: fk ---
    "h4_fk",
    "roots",
    "roots_full",

    # --- area: statics ---
    "statics",
    "CatenaryStatics",
    "ApproximationError",

    # --- area: forces ---
    "forces",
    "nnls",
    "bvls",

    # --- area: importers ---
    "importers",

    # --- area: singularity ---

    # --- area: scan ---
    "find_singularity",
    "grid",
    "register_metric",
    "scan",

    # --- area: accuracy ---
    "LaserModel",
    "PIDGains",
    "TrackingResult",
    "Trajectory",
    "WinchModel",
    "fast_2001_motion",
    "point_to_point",
    "simulate_tracking",
    "tune_pid",

    # --- area: architecture ---
    "H4Limits",
    "H4LimitsCheck",
    "H4Conditions",
    "H4Workspace",
    "h4_architecture",
]
