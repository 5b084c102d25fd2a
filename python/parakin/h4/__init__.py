"""H4 Schoenflies-motion parallel robots (the InTech chapter "A Novel 4-DOF Parallel
Manipulator H4").

:class:`~parakin.h4.model.H4` is the immutable model; its methods are thin wrappers over
the area modules: :mod:`~parakin.h4.kinematics` (shared geometry), :mod:`~parakin.h4.fk`
(forward kinematics, velocities, dexterity), :mod:`~parakin.h4.fk_chapter` (the chapter's
elimination route), :mod:`~parakin.h4.architecture` (mobility, conditions, limits,
workspace), :mod:`~parakin.h4.singularity` (governing lines, LCAA),
:mod:`~parakin.h4.accuracy`.
"""

from __future__ import annotations

from .model import H4

__all__ = ["H4"]
