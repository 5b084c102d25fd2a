"""Small typed result objects (rather than bare tuples)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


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


@dataclass(frozen=True)
class H4IK:
    """H4 inverse kinematics (chapter Eq. 11).

    ``q`` (4,) or (N, 4) actuator positions (NaN for chains that cannot reach),
    ``status`` (see ``Status``), ``chain``: first unreachable chain, 1-based (0 = none;
    batched: per row).
    """

    q: np.ndarray
    status: np.ndarray | int
    chain: np.ndarray | int = field(default=0)

    @property
    def ok(self):
        return np.asarray(self.status) == 0
