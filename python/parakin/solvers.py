"""Numerical solvers on arrays, batched over leading axes (all in Rust):

* :func:`roots`, :func:`roots_full` — all complex roots of real polynomials
  (Aberth–Ehrlich + compensated polishing; coefficients in ``numpy.roots`` order, highest
  power first; see ``rust/roots.rs`` for the algorithm and the close-pair rule);
* :func:`real_roots` — only the real roots, by a real-only solver where that is safe
  (``rust/real_roots.rs``), with a proved count;
* :func:`nnls`, :func:`bvls` — non-negative and bounded-variable least squares, drop-in
  for :func:`scipy.optimize.nnls` (``rust/forces/lsq.rs``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import parakin._core as _core
import parakin._validate as V
from ._display import result_display
from .errors import ConvergenceError, InputError, NonFiniteError, ShapeError
from .status import Status

MAX_DEGREE = 32
FLAG_OK = 0
FLAG_CLOSE_PAIR = 1
FLAG_NOT_CONVERGED = 2


@result_display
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


#: Scalar fast path: input types handed straight to ``_core.poly_roots_one`` (validated
#: there; anything it refuses goes down the batched path, which raises as it always has).
_ONE = frozenset((np.ndarray, list, tuple))


def _coeff_rows(coeffs):
    """Validated coefficients of :func:`roots_full` / :func:`real_roots`:
    ``(array, single, batch shape, contiguous (N, n+1) rows)``; a single non-finite row
    raises (a batch gets per-row status)."""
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
    return c, single, c.shape[:-1], np.ascontiguousarray(c.reshape(-1, c.shape[-1]))


def roots_full(coeffs, *, threads=None) -> RootsResult:
    """Roots with per-root flags; see :func:`roots`."""
    if threads is None and type(coeffs) in _ONE:  # scalar fast path
        try:
            z, fl, k, st = _core.poly_roots_one(coeffs)
        except Exception:  # noqa: BLE001 (the batched path below raises the documented error)
            pass
        else:
            if st != Status.OUT_OF_BOUNDS:
                return RootsResult(z, fl, k, st)
    c, single, lead, flat = _coeff_rows(coeffs)
    re, im, fl, deg, st = _core.poly_roots(flat, V.threads(threads))
    z = re + 1j * im
    w = c.shape[-1] - 1
    if single:
        if st[0] == Status.OUT_OF_BOUNDS:
            raise InputError(f"coeffs: a root lies beyond the float range (|z| > 1.8e308; roots {z[0, : int(deg[0])]}): "
                             "rescale the variable", name="coeffs")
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
    :func:`roots_full` (``flags == 1``). A root beyond the float range (``[5e-324, 1e308]``:
    z = −2e631) raises :class:`~parakin.errors.InputError` for one polynomial and gives
    the row status OUT_OF_BOUNDS in a batch, never ``inf`` with status OK. GIL released;
    batches run on all cores.
    """
    if threads is None and type(coeffs) in _ONE:  # scalar fast path
        try:
            z, _fl, _k, st = _core.poly_roots_one(coeffs)
        except Exception:  # noqa: BLE001 (roots_full raises the documented error)
            pass
        else:
            if st != Status.OUT_OF_BOUNDS:
                return z
    return roots_full(coeffs, threads=threads).roots


@result_display
@dataclass(frozen=True)
class RealRootsResult:
    """``roots`` float (..., n) ascending, NaN-padded (a single 1-D input gives exactly
    ``count`` of them), ``count`` real roots per polynomial, ``exact`` whether that count is
    proved, ``status`` (0 OK, 5 INVALID_INPUT for non-finite rows in a batch, 6
    OUT_OF_BOUNDS for a root beyond the float range)."""

    roots: np.ndarray
    count: np.ndarray | int
    exact: np.ndarray | bool
    status: np.ndarray | int


def real_roots(coeffs, *, threads=None) -> RealRootsResult:
    """The real roots of real polynomials, ``numpy.roots`` coefficient order, degree ≤ 32:
    (n+1,) or a batch (..., n+1).

    Faster than :func:`roots` where only the real roots matter (forward kinematics,
    intersections): a real-only solver (``rust/real_roots.rs``: the derivative chain,
    Newton in brackets, every sign it relies on above Horner's rounding bound) answers
    when every real root is simple and no cluster of roots lies within ``2e-3 (1 + |x|)``
    of the real axis; otherwise the real ones among :func:`roots_full`'s certified roots.
    ``exact`` is True when the count is proved: always on the fast path, and on the other
    path when every root is certified (``flags == 0``); False when a close pair or double
    root could not be told from a complex pair — those are not in ``roots`` and the count
    may be short by them. An exact zero root of multiplicity k (k trailing zero
    coefficients) appears k times, as in :func:`roots`. GIL released; batches run on all
    cores (identical results).
    """
    c, single, lead, flat = _coeff_rows(coeffs)
    r, cnt, exact, st = _core.poly_real_roots(flat, V.threads(threads))
    w = c.shape[-1] - 1
    if single:
        if st[0] == Status.OUT_OF_BOUNDS:
            raise InputError("coeffs: a root lies beyond the float range (|x| > 1.8e308): rescale the variable",
                             name="coeffs")
        k = int(cnt[0])
        return RealRootsResult(r[0, :k].copy(), k, bool(exact[0]), int(st[0]))
    return RealRootsResult(r.reshape(lead + (w,)), cnt.astype(int).reshape(lead), exact.reshape(lead), st.reshape(lead))


def _check_finite(A, b):
    for name, a in (("A", A), ("b", b)):
        if not np.all(np.isfinite(a)):
            raise NonFiniteError(f"{name}: contains NaN or infinity", name=name,
                                 index=int(np.flatnonzero(~np.isfinite(a.ravel()))[0]))


def _ab(A, b, check=True):
    """Validated ``(A (N, m, n), b (N, m), batch, m, n)``. With ``check=False`` non-finite
    entries are left to the caller: the Rust batch marks their rows INVALID_INPUT, and the
    caller then raises what :func:`_check_finite` raises (this saves a pass over A)."""
    A = V.as_float_array(A, "A")
    b = V.as_float_array(b, "b")
    if A.ndim < 2 or b.ndim < 1 or A.shape[-2] != b.shape[-1]:
        raise ShapeError(f"nnls: incompatible shapes A {A.shape}, b {b.shape} (need A (..., m, n), b (..., m))",
                         name="A", expected="A (..., m, n), b (..., m)", got=(A.shape, b.shape))
    if A.shape[-1] == 0 or A.shape[-2] == 0:
        raise ShapeError(f"nnls: A must have m, n >= 1, got {A.shape}", name="A", expected="m, n >= 1", got=A.shape)
    if check:
        _check_finite(A, b)
    try:
        batch = np.broadcast_shapes(A.shape[:-2], b.shape[:-1])
    except ValueError:
        _check_finite(A, b)  # a non-finite entry is reported first, as with check
        raise ShapeError(f"nnls: batch axes of A {A.shape} and b {b.shape} do not broadcast",
                         name="A", expected="broadcastable leading axes", got=(A.shape, b.shape)) from None
    m, n = A.shape[-2:]
    if A.ndim == 3 and b.ndim == 2 and A.shape[0] == b.shape[0]:
        return A, b, batch, m, n  # already (N, m, n), (N, m) and contiguous
    N = int(np.prod(batch)) if batch else 1
    A3 = np.ascontiguousarray(np.broadcast_to(A, batch + (m, n)).reshape(N, m, n))
    b2 = np.ascontiguousarray(np.broadcast_to(b, batch + (m,)).reshape(N, m))
    return A3, b2, batch, m, n


def _finish(x, rnorm, status, batch, n, what):
    if not status.any():  # every row OK (0): nothing to raise
        if batch == ():
            return x[0], float(rnorm[0])
        return x.reshape(batch + (n,)), rnorm.reshape(batch)
    bad = status == Status.NOT_CONVERGED
    if np.any(bad):
        raise ConvergenceError(f"{what}: maximum number of iterations reached in {int(bad.sum())} problem(s)",
                               what=what, iterations=None, residual=float(np.nanmax(rnorm[bad])))
    over = status == Status.OUT_OF_BOUNDS
    if np.any(over):
        k = int(np.flatnonzero(over)[0])
        raise InputError(f"{what}: the least-squares solution of {int(over.sum())} problem(s) (the first: number {k} "
                         "of the flattened batch) is beyond the float range (|x| > 1.8e308): rescale A or b",
                         name="b", index=k)
    if batch == ():
        return x[0], float(rnorm[0])
    return x.reshape(batch + (n,)), rnorm.reshape(batch)


def nnls(A, b, *, maxiter=None, tol=None, threads=None):
    """Non-negative least squares ``min ‖A x − b‖₂ s.t. x ≥ 0`` (Lawson–Hanson, in Rust).

    Drop-in for :func:`scipy.optimize.nnls`: ``A (m, n)``, ``b (m,)`` → ``(x (n,), rnorm)``;
    leading axes are batch axes and broadcast: ``A (..., m, n)``, ``b (..., m)`` →
    ``x (..., n)``, ``rnorm (...)``. Problems run in parallel (``threads``; results do not
    depend on it).

    Algorithm: Lawson & Hanson (1974) Ch. 23 with the independence and z-test safeguards of
    their Fortran code; dual tolerance ``10 max(m, n) ε max_j‖a_j‖ (‖b‖ + Σ_j ‖a_j‖ |x_j|)``
    (scale-invariant; ``tol`` overrides it); cap ``maxiter`` inner passes (default ``3 n``,
    as scipy). Hitting the cap raises :class:`~parakin.errors.ConvergenceError` (a
    ``RuntimeError``, as scipy). ``x`` is unique only for full column rank; ``A x`` and
    ``rnorm`` always are. Non-finite input raises :class:`~parakin.errors.NonFiniteError`;
    a solution beyond the float range (e.g. ``nnls([[1e-200]], [1e200])``, x = 1e400)
    raises :class:`~parakin.errors.InputError`, never returns ``inf``.
    """
    A0 = V.as_float_array(A, "A")
    b0 = V.as_float_array(b, "b")
    A3, b2, batch, m, n = _ab(A0, b0, check=False)
    try:
        mi = None if maxiter is None else V.integer(maxiter, "maxiter", 1, 10**9)
        tl = None if tol is None else V.real(tol, "tol", 0.0, open_lo=True)
        th = V.threads(threads)
    except Exception:
        _check_finite(A0, b0)  # a non-finite entry is reported first
        raise
    x, rn, st = _core.nnls_batch(A3, b2, mi, tl, th)
    if st.any() and np.any(st == Status.INVALID_INPUT):  # (OK is 0)
        _check_finite(A0, b0)
    return _finish(x, rn, st, batch, n, "nnls")


def bvls(A, b, lo, hi, *, maxiter=None, tol=None, threads=None):
    """Bounded-variable least squares ``min ‖A x − b‖₂ s.t. lo ≤ x ≤ hi`` (Stark & Parker
    1995, in Rust). Bounds are scalars or ``(..., n)`` and may be ±inf (``lo = 0, hi = inf``
    is NNLS). Batching as :func:`nnls`; default cap ``10 n + 10`` inner passes. Returns
    ``(x, rnorm)``. ``lo > hi`` or NaN bounds raise :class:`~parakin.errors.InputError`, and
    so does a solution beyond the float range (as :func:`nnls`)."""
    A3, b2, batch, m, n = _ab(A, b)
    lo = V.as_float_array(lo, "lo")
    hi = V.as_float_array(hi, "hi")
    try:
        L = np.broadcast_to(lo, batch + (n,)) if lo.ndim else np.full(batch + (n,), float(lo))
        H = np.broadcast_to(hi, batch + (n,)) if hi.ndim else np.full(batch + (n,), float(hi))
    except ValueError:
        raise ShapeError(f"bvls: bounds of shapes {lo.shape}, {hi.shape} do not broadcast to {batch + (n,)}",
                         name="lo", expected=str(batch + (n,)), got=(lo.shape, hi.shape)) from None
    if np.any(np.isnan(L)) or np.any(np.isnan(H)) or np.any(L > H) or np.any(L == np.inf) or np.any(H == -np.inf):
        raise InputError("bvls: need lo <= hi, lo < inf, hi > -inf and no NaN")
    N = A3.shape[0]
    L2 = np.ascontiguousarray(L.reshape(N, n), dtype=float)
    H2 = np.ascontiguousarray(H.reshape(N, n), dtype=float)
    mi = None if maxiter is None else V.integer(maxiter, "maxiter", 1, 10**9)
    tl = None if tol is None else V.real(tol, "tol", 0.0, open_lo=True)
    x, rn, st = _core.bvls_batch(A3, b2, L2, H2, mi, tl, V.threads(threads))
    return _finish(x, rn, st, batch, n, "bvls")



__all__ = ["roots", "roots_full", "real_roots", "RealRootsResult", "nnls", "bvls", "RootsResult", "MAX_DEGREE", "FLAG_OK", "FLAG_CLOSE_PAIR", "FLAG_NOT_CONVERGED"]
