"""Pickle support for robots (Dask ships them to workers): a robot pickles as its
``to_dict()`` and is rebuilt by the validated constructor."""

from __future__ import annotations


def rebuild_robot(d: dict):
    """Inverse of ``robot.to_dict()`` (what ``robot.__reduce__`` pickles)."""
    d = dict(d)
    kind = d.pop("kind")
    if kind == "cable":
        from .cable import CableRobot

        return CableRobot(**d)
    if kind == "h4":
        from .h4 import H4

        return H4(**d)
    raise ValueError(f"cannot rebuild a robot of kind {kind!r}")
