"""The design report's sections, listed explicitly per robot kind, in report order."""

from __future__ import annotations

from .accuracy import accuracy_and_tracking
from .architecture import h4_architecture
from .fk import h4_forward_kinematics
from ..presets import is_fast_2001
from .forces import force_feasibility
from .robot import cable_robot, h4_robot, jacobian_checks
from .sag_stiffness import TITLE as SAG_STIFFNESS, sag_stiffness
from .sag_tracking import TITLE as SAG_FK, sag_fk_and_tracking
from .sag_wrench import TITLE as SAG_WRENCH, sag_wrench_feasible_workspace
from .scan import workspace_scan
from .singularity import h4_singularities
from .statics import catenary_statics
from .wrench import cable_interference, wrench_feasible_workspace

#: kind -> [(title, section function)]: each function is ``(robot, ctx) -> Section``.
SECTIONS = {
    "cable": [
        ("Robot", cable_robot),
        ("Jacobian checks and dexterity", jacobian_checks),
        ("Sagging cables (catenary statics)", catenary_statics),
        ("Force feasibility", force_feasibility),
        ("Wrench-feasible workspace (capacity margin)", wrench_feasible_workspace),
        ("Cable-cable interference", cable_interference),
        (SAG_WRENCH, sag_wrench_feasible_workspace),
        (SAG_STIFFNESS, sag_stiffness),
        (SAG_FK, sag_fk_and_tracking),
        ("Workspace singularity scan", workspace_scan),
        ("Accuracy and tracking", accuracy_and_tracking),
    ],
    "h4": [
        ("Robot", h4_robot),
        ("Jacobian checks and dexterity", jacobian_checks),
        ("Forward kinematics", h4_forward_kinematics),
        ("Architecture and physical workspace", h4_architecture),
        ("Singularities and the linear complex approximation", h4_singularities),
        ("Workspace singularity scan", workspace_scan),
        ("Accuracy and tracking", accuracy_and_tracking),
    ],
}

#: sections the paper presets leave out, so their reports stay the chapter reports (preset
#: test -> titles); every other robot of the kind gets them (or their one-line reason).
PRESET_OMITS = [
    (is_fast_2001, {"Wrench-feasible workspace (capacity margin)", "Cable-cable interference"}),
]


def sections_for(robot) -> list:
    """The report's ``(title, function)`` list for ``robot``: :data:`SECTIONS` of its kind
    minus :data:`PRESET_OMITS` when it is a paper preset."""
    omit = set()
    for test, titles in PRESET_OMITS:
        if test(robot):
            omit |= titles
    return [(t, fn) for t, fn in SECTIONS[robot.kind] if t not in omit]


__all__ = ["SECTIONS", "PRESET_OMITS", "sections_for"]
