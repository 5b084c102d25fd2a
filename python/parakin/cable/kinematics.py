"""Result types of the cable-robot kinematics (Su et al. 2001, Eqs. 9-12)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._display import result_display


@result_display
@dataclass(frozen=True)
class CableIK:
    """Straight-line inverse kinematics (Su et al. Eqs. 9-12).

    Single pose: ``lengths (m,)``, ``units (m, 3)``, ``vectors (m, 3)``, ``status`` int.
    Batch of N: leading axis N on every array, ``status (N,)`` uint8 (see ``Status``).
    """

    lengths: np.ndarray
    units: np.ndarray
    vectors: np.ndarray
    status: np.ndarray | int

    @property
    def ok(self):
        """True (or a boolean array) where the status is OK."""
        return np.asarray(self.status) == 0


__all__ = ["CableIK"]
