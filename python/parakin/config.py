"""Process-wide defaults.

``threads``: default thread count of batched calls (0 = all cores via rayon's global
pool, which honours ``RAYON_NUM_THREADS``; 1 = serial on the calling thread; at most
``4 × cores``). Every batched call also takes ``threads=`` explicitly. Results never
depend on it.
"""

from __future__ import annotations

from ._validate import MAX_THREADS, default_threads, set_default_threads


def set_threads(n: int) -> None:
    """Set the default thread count of batched calls (0 = all cores, at most
    :data:`MAX_THREADS`); a bad value raises :class:`parakin.errors.InputError`."""
    set_default_threads(n)


def get_threads() -> int:
    """The current default thread count of batched calls."""
    return default_threads()


__all__ = ["set_threads", "get_threads", "MAX_THREADS"]
