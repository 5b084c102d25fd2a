"""Pose grids for :func:`parakin.scan`: lazy Cartesian products of named coordinate axes
(the other coordinates held at a base pose); poses are generated chunk by chunk, never all
at once."""

from __future__ import annotations

import math

import numpy as np

import parakin._validate as V
from ..errors import InputError

#: Status fill value of poses a partial (interrupted) scan did not evaluate. Not a
#: :class:`parakin.Status` code.
NOT_EVALUATED = 255

COORDS = {"cable": ("x", "y", "z", "alpha", "beta", "gamma"), "h4": ("x", "y", "z", "theta")}
_COORD_ALIASES = {"a": "alpha", "b": "beta", "g": "gamma", "th": "theta"}
DEFAULT_CHUNK = 1 << 16
#: Largest grid (pose indices must fit an int64 with room for arithmetic).
MAX_POSES = 1 << 62


class Grid:
    """The lazy Cartesian product of 1-D axes over some pose coordinates, the others fixed
    at ``base``. Poses are numbered in C order (last axis fastest); ``shape`` is the axes'
    lengths in the order given. Build with :func:`grid`."""

    def __init__(self, kind: str, names, axes, base):
        self.kind = kind
        self.names = tuple(names)
        self.coords = tuple(COORDS[kind].index(n) for n in self.names)
        self.axes = tuple(np.ascontiguousarray(a, dtype=float) for a in axes)
        self.base = np.ascontiguousarray(base, dtype=float)
        self.shape = tuple(len(a) for a in self.axes)
        self.size = math.prod(self.shape)  # exact (Python int): never wraps
        if self.size > MAX_POSES:
            raise InputError(f"grid: {' x '.join(map(str, self.shape))} = {self.size} poses exceeds the limit "
                             f"of {MAX_POSES} (2**62) poses", name="grid")

    def poses(self, start: int = 0, stop: int | None = None) -> np.ndarray:
        """Poses ``start..stop`` as an ``(n, k)`` array (materialises them: use for chunks)."""
        stop = self.size if stop is None else stop
        idx = np.arange(start, stop, dtype=np.int64)
        P = np.tile(self.base, (idx.size, 1))
        if self.shape:
            sub = np.unravel_index(idx, self.shape)
            for c, a, s in zip(self.coords, self.axes, sub):
                P[:, c] = a[s]
        return P

    def pose(self, index) -> np.ndarray:
        """The pose at a flat index or a multi-index tuple."""
        if isinstance(index, tuple):
            index = int(np.ravel_multi_index(index, self.shape))
        return self.poses(int(index), int(index) + 1)[0]

    def __repr__(self):
        ax = ", ".join(f"{n}[{len(a)}]" for n, a in zip(self.names, self.axes))
        return f"Grid({self.kind}: {ax}; size {self.size})"


def _coord_name(kind, key):
    names = COORDS[kind]
    if isinstance(key, (int, np.integer)):
        if not 0 <= int(key) < len(names):
            raise InputError(f"coordinate index {key} out of range for a {kind} pose {names}")
        return names[int(key)]
    k = _COORD_ALIASES.get(str(key), str(key))
    if k not in names:
        raise InputError(f"unknown pose coordinate {key!r} for a {kind} robot; use one of {names}")
    return k


def grid(robot, axes=None, *, base=None, **kw) -> Grid:
    """A lazy pose grid for ``robot``: ``grid(robot, x=np.linspace(...), y=..., base=pose)``
    or ``grid(robot, {"x": ..., "theta": ...})``. Coordinates not named stay at ``base``
    (default ``robot.home``). Cable coordinates: x, y, z [m], alpha, beta, gamma [rad]
    (``R = Rz(α) Ry(β) Rx(γ)``); H4: x, y, z, theta. Axis values must be finite."""
    kind = getattr(robot, "kind", None)
    if kind not in COORDS:
        raise InputError(f"grid: expected a parakin robot (CableRobot or H4), got {type(robot).__name__}",
                         name="robot")
    k = len(COORDS[kind])
    items = list((axes or {}).items()) if isinstance(axes, dict) else list(axes or [])
    items += list(kw.items())
    names, arrays = [], []
    for key, a in items:
        n = _coord_name(kind, key)
        if n in names:
            raise InputError(f"coordinate {n!r} given twice")
        arr = V.as_float_array(a, f"axis {n}")
        arr = np.atleast_1d(arr)
        if arr.ndim != 1:
            raise InputError(f"axis {n}: expected a 1-D array, got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise InputError(f"axis {n}: non-finite values")
        names.append(n)
        arrays.append(arr)
    b = V.fixed(robot.home if base is None else base, (k,), "base")
    return Grid(kind, names, arrays, b)


__all__ = ["Grid", "grid", "COORDS", "NOT_EVALUATED", "DEFAULT_CHUNK"]
