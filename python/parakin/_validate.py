"""Thin input validation shared by the public wrappers (like ``scipy.optimize.nnls``).

Everything becomes a C-contiguous float64 array; shape errors quote the offending shape.
"""

from __future__ import annotations

import math
import operator
import os

import numpy as np

from .errors import InputError, NonFiniteError, ShapeError


def as_float_array(x, name: str) -> np.ndarray:
    """``np.ascontiguousarray(x, dtype=float64)`` with a clear error for non-numeric input."""
    if isinstance(x, np.ndarray) and x.dtype.kind not in "biuf":
        raise InputError(f"{name}: expected a real numeric array, got dtype {x.dtype}", name=name)
    try:
        a = np.asarray(x, dtype=np.float64)
        if a.ndim:
            a = np.ascontiguousarray(a)
    except (TypeError, ValueError, OverflowError) as exc:  # OverflowError: an int beyond the float range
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


#: Upper bound of ``threads=``: more threads than this only adds contention.
MAX_THREADS = 4 * (os.cpu_count() or 1)


def _show(x, n: int = 60) -> str:
    """``repr(x)`` cut to ``n`` characters (a 400-digit integer makes no clear message)."""
    try:
        r = repr(x)
    except Exception:  # noqa: BLE001 (a hostile object's repr)
        r = f"<{type(x).__name__}>"
    return r if len(r) <= n else r[: n - 3] + "..."


def integer(x, name: str, lo: int, hi: int) -> int:
    """An integer option in ``[lo, hi]``: ints, or floats/numpy scalars with an integral
    value; anything else (bool, NaN, inf, 1.5, strings) raises :class:`InputError` naming
    the option."""
    if isinstance(x, (bool, np.bool_)):
        raise InputError(f"{name} must be an integer, got {_show(x)}", name=name)
    try:
        v = operator.index(x)
    except TypeError:
        try:
            f = float(x)
        except (TypeError, ValueError):
            raise InputError(f"{name} must be an integer, got {_show(x)}", name=name) from None
        if not math.isfinite(f) or f != int(f):
            raise InputError(f"{name} must be an integer, got {_show(x)}", name=name) from None
        v = int(f)
    if not lo <= v <= hi:
        raise InputError(f"{name} must be in [{lo}, {hi}], got {v}", name=name)
    return v


_default_threads = 0


def set_default_threads(n) -> None:
    """Set the process default of ``threads=`` (what :func:`parakin.set_threads` does)."""
    global _default_threads
    _default_threads = integer(n, "threads", 0, MAX_THREADS)


def default_threads() -> int:
    return _default_threads


def threads(n) -> int:
    """Thread count: ``None`` = the process default (:func:`parakin.set_threads`), 0 = all
    cores (rayon's pool), 1 = serial, at most :data:`MAX_THREADS`."""
    if n is None:
        return _default_threads
    return integer(n, "threads", 0, MAX_THREADS)


def real(x, name: str, lo: float = -math.inf, hi: float = math.inf, *, open_lo: bool = False,
         open_hi: bool = False, finite: bool = True) -> float:
    """A real option in ``[lo, hi]`` (``open_lo``/``open_hi`` exclude the ends): a number
    (not bool, not complex); NaN, and infinities when ``finite``, raise :class:`InputError`
    naming the option."""
    if isinstance(x, (bool, np.bool_)) or isinstance(x, (complex, np.complexfloating)):
        raise InputError(f"{name} must be a real number, got {_show(x)}", name=name)
    try:
        v = float(x)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{name} must be a real number, got {_show(x)}", name=name) from None
    if math.isnan(v) or (finite and math.isinf(v)):
        raise InputError(f"{name} must be a finite real number, got {_show(x)}", name=name)
    if v < lo or v > hi or (open_lo and v == lo) or (open_hi and v == hi):
        lb = "(" if open_lo else "["
        rb = ")" if open_hi else "]"
        raise InputError(f"{name} must be in {lb}{lo:g}, {hi:g}{rb}, got {v:g}", name=name)
    return v


def flag(x, name: str) -> bool:
    """A yes/no option: ``bool``/``numpy.bool_`` or the integers 0 and 1; anything else
    (arrays, strings, None, NaN ...) raises :class:`InputError` naming the option."""
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)) and x in (0, 1):
        return bool(x)
    raise InputError(f"{name} must be True or False, got {_show(x)}", name=name)


def choice(x, name: str, choices) -> str:
    """One of ``choices`` (strings), else :class:`InputError` listing them."""
    if not isinstance(x, str) or x not in choices:
        raise InputError(f"{name} must be one of {tuple(choices)}, got {_show(x)}", name=name)
    return x
