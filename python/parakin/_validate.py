"""Thin input validation shared by the public wrappers (like ``scipy.optimize.nnls``).

Everything becomes a C-contiguous float64 array; shape errors quote the offending shape.
"""

from __future__ import annotations

import numpy as np

from .errors import NonFiniteError, ShapeError, InputError


def as_float_array(x, name: str) -> np.ndarray:
    """``np.ascontiguousarray(x, dtype=float64)`` with a clear error for non-numeric input."""
    if isinstance(x, np.ndarray) and x.dtype.kind not in "biuf":
        raise InputError(f"{name}: expected a real numeric array, got dtype {x.dtype}", name=name)
    try:
        a = np.asarray(x, dtype=np.float64)
        if a.ndim:
            a = np.ascontiguousarray(a)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: cannot convert to a float64 array ({exc})", name=name) from None
    return a


def poses(x, k: int, name: str = "pose", *, allow_nonfinite_rows: bool = True):
    """Validate one pose ``(k,)`` or a batch ``(N, k)``.

    Returns ``(array2d, single)``: a contiguous ``(N, k)`` float64 array and whether the
    input was a single pose. A single pose must be finite (``NonFiniteError``); in a batch,
    non-finite rows are allowed (they get status ``INVALID_INPUT``) unless
    ``allow_nonfinite_rows`` is false.
    """
    a = as_float_array(x, name)
    if a.ndim == 1:
        if a.shape != (k,):
            raise ShapeError(f"{name}: expected shape ({k},) or (N, {k}), got {a.shape}",
                             name=name, expected=f"({k},) or (N, {k})", got=a.shape)
        if not np.all(np.isfinite(a)):
            idx = int(np.flatnonzero(~np.isfinite(a))[0])
            raise NonFiniteError(f"{name}: non-finite value at index {idx}: {a.tolist()}",
                                 name=name, index=idx)
        return a.reshape(1, k), True
    if a.ndim == 2 and a.shape[1] == k:
        if not allow_nonfinite_rows and not np.all(np.isfinite(a)):
            idx = int(np.flatnonzero(~np.isfinite(a.ravel()))[0])
            raise NonFiniteError(f"{name}: non-finite value at flat index {idx}", name=name, index=idx)
        return a, False
    raise ShapeError(f"{name}: expected shape ({k},) or (N, {k}), got {a.shape}",
                     name=name, expected=f"({k},) or (N, {k})", got=a.shape)


def fixed(x, shape: tuple, name: str, *, finite: bool = True) -> np.ndarray:
    """A float64 array of exactly ``shape`` (scalars broadcast when ``shape`` is 1-D)."""
    a = as_float_array(x, name)
    if a.ndim == 0 and len(shape) == 1:
        a = np.full(shape, float(a))
    if a.shape != tuple(shape):
        raise ShapeError(f"{name}: expected shape {tuple(shape)}, got {a.shape}",
                         name=name, expected=str(tuple(shape)), got=a.shape)
    if finite and not np.all(np.isfinite(a)):
        idx = int(np.flatnonzero(~np.isfinite(a.ravel()))[0])
        raise NonFiniteError(f"{name}: non-finite value at flat index {idx}", name=name, index=idx)
    return np.ascontiguousarray(a)


def points(x, name: str) -> np.ndarray:
    """An ``(m, 3)`` float64 point array."""
    a = as_float_array(x, name)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ShapeError(f"{name}: expected shape (m, 3), got {a.shape}", name=name,
                         expected="(m, 3)", got=a.shape)
    return a


def threads(n) -> int:
    """Thread count: ``None``/0 = all cores (rayon's pool), 1 = serial."""
    from . import config

    if n is None:
        n = config.threads
    n = int(n)
    if n < 0:
        raise InputError(f"threads must be >= 0, got {n}")
    return n
