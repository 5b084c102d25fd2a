"""One way to build result objects: a result type is a frozen dataclass whose field list
is the one place its names are written; the Rust core returns batched arrays keyed by the
same names. :func:`build` takes the fields a dataclass declares from such a mapping (row 0
as plain Python scalars for a single pose), so no field list is repeated by hand."""

from __future__ import annotations

import dataclasses

import numpy as np


def _row0(v):
    """Row 0 of a batched array: a Python scalar for 1-D input, an array otherwise."""
    a = v[0]
    return a.item() if isinstance(a, np.generic) else a


def build(cls, data, single: bool, **fixed):
    """``cls(**fields)`` from ``data`` (name → batched array) and ``fixed`` (name → value
    used as is). Fields with defaults may be missing from both."""
    kw = {}
    for f in dataclasses.fields(cls):
        if f.name in fixed:
            kw[f.name] = fixed[f.name]
        elif f.name in data:
            kw[f.name] = _row0(data[f.name]) if single else data[f.name]
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise KeyError(f"{cls.__name__}: no value for field {f.name!r}")
    return cls(**kw)


__all__ = ["build"]
