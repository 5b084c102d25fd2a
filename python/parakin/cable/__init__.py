"""Cable-driven parallel robots (Su et al. 2001 and CASPR/WireX-style robots).

:class:`~parakin.cable.model.CableRobot` is the immutable model; its methods are thin
wrappers over the free functions of the area modules: :mod:`~parakin.cable.kinematics`
(result types), :mod:`~parakin.cable.statics` (sagging cables), :mod:`~parakin.cable.forces`
(feasibility, capacity margin), :mod:`~parakin.cable.tension` (tension distribution),
:mod:`~parakin.cable.singularity` (LSM, det J2), :mod:`~parakin.cable.accuracy`.
Conventions: ``CONVENTIONS.md`` (frames, pose, Jacobian row ``[u_iᵀ, ((R b_i) × u_i)ᵀ]``,
statics ``Jᵀ f = w``).
"""

from __future__ import annotations

from .model import G0, CableRobot

__all__ = ["CableRobot", "G0"]
