"""All complex roots of real polynomials (Rust: Aberth–Ehrlich + compensated polishing).

``pk.roots(coeffs)`` takes coefficients in ``numpy.roots`` order (highest power first).
See ``rust/roots.rs`` for the algorithm and the close-pair rule.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _core
from . import _validate as V
from .errors import InputError, NonFiniteError

MAX_DEGREE = 32
FLAG_OK = 0
FLAG_CLOSE_PAIR = 1
FLAG_NOT_CONVERGED = 2


@dataclass(frozen=True)
class RootsResult:
    """``roots`` complex (..., n) (NaN-padded where leading zeros lower the degree;
    a single 1-D input gives exactly the effective degree, like numpy), ``flags`` uint8
    per root (0 ok, 1 = one of a conjugate pair that double precision cannot tell from two
    close real roots / a double real root, 2 = not converged), ``degree`` effective degree,
    ``status`` (0 OK, 5 INVALID_INPUT for non-finite rows in a batch)."""

    roots: np.ndarray
    flags: np.ndarray
    degree: np.ndarray | int
    status: np.ndarray | int


def roots_full(coeffs, *, threads=None) -> RootsResult:
    """Roots with per-root flags; see :func:`roots`."""
    c = V.as_float_array(coeffs, "coeffs")
    if c.ndim == 0:
        raise InputError("coeffs: expected a 1-D coefficient array (or (..., n+1) batch), got a scalar", name="coeffs")
    if c.shape[-1] < 1 or c.shape[-1] > MAX_DEGREE + 1:
        raise InputError(f"coeffs: {c.shape[-1]} coefficients; expected 1..{MAX_DEGREE + 1} (degree <= {MAX_DEGREE})",
                         name="coeffs")
    single = c.ndim == 1
    if single and not np.all(np.isfinite(c)):
        idx = int(np.flatnonzero(~np.isfinite(c))[0])
        raise NonFiniteError(f"coeffs: non-finite value at index {idx}", name="coeffs", index=idx)
    lead = c.shape[:-1]
    flat = np.ascontiguousarray(c.reshape(-1, c.shape[-1]))
    re, im, fl, deg, st = _core.poly_roots(flat, V.threads(threads))
    z = re + 1j * im
    w = c.shape[-1] - 1
    if single:
        k = int(deg[0])
        return RootsResult(z[0, :k].copy(), fl[0, :k].copy(), k, int(st[0]))
    return RootsResult(z.reshape(lead + (w,)), fl.reshape(lead + (w,)), np.nan_to_num(deg, nan=0.0).reshape(lead).astype(int),
                       st.reshape(lead))


def roots(coeffs, *, threads=None) -> np.ndarray:
    """All complex roots of a real polynomial, ``numpy.roots`` coefficient order.

    ``coeffs`` (n+1,) → (k,) complex128 with k the degree after stripping leading zeros
    (trailing zeros give exact zero roots), as ``numpy.roots``; a batch (..., n+1) →
    (..., n), NaN-padded where leading zeros lower a row's degree (non-finite rows: NaN).
    Real roots have an imaginary part of exactly 0. Order: ascending real part, then
    imaginary part. Degree ≤ 32. Close real roots come back as two real roots, or — when
    double precision cannot tell them from a complex pair — flagged in
    :func:`roots_full` (``flags == 1``). GIL released; batches run on all cores.
    """
    return roots_full(coeffs, threads=threads).roots


__all__ = ["roots", "roots_full", "RootsResult", "MAX_DEGREE", "FLAG_OK", "FLAG_CLOSE_PAIR", "FLAG_NOT_CONVERGED"]
