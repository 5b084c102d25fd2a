"""The design report's sections, listed explicitly per robot kind, in report order."""

from __future__ import annotations

from .accuracy import accuracy_and_tracking
from .architecture import h4_architecture
from .fk import h4_forward_kinematics
from .forces import force_feasibility
from .robot import cable_robot, h4_robot, jacobian_checks
from .scan import workspace_scan
from .singularity import h4_singularities
from .statics import catenary_statics

#: kind -> [(title, section function)]: each function is ``(robot, ctx) -> Section``.
SECTIONS = {
    "cable": [
        ("Robot", cable_robot),
        ("Jacobian checks and dexterity", jacobian_checks),
        ("Sagging cables (catenary statics)", catenary_statics),
        ("Force feasibility", force_feasibility),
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

__all__ = ["SECTIONS"]
