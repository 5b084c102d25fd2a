"""The H4 chapter's route to the forward-kinematics polynomial (§3.2.1, Eqs. 15-32), and the
chapter's second assembly mode (§3.2.2).

Closure i (Eq. 14) is a sphere: ``|X − C_i(θ)|² = M_i²`` with X = (x, y, z) and centre
``C_i = A_i − (h E1i cos θ, h E1i sin θ + d E2i, 0)``; in the chapter's notation
``(Ã_i, B̃_i, C̃_i) = −2 C_i`` and ``D̃_i = |C_i|² − M_i²`` (Eq. 15).

The chapter subtracts closure 2 from closures 3 and 4 (Eqs. 20-21): two planes with normals
``n_23 = 2(C_3 − C_2)``, ``n_24 = 2(C_4 − C_2)`` whose intersection is the line of
Eqs. (22)-(23), direction ``n_23 × n_24 = (Δ11, Δ21, Δ0)``. On it closures 2 and 1 become
two quadratics in z with the same leading coefficient ``λ0 = |n_23 × n_24|² / Δ0²``
(Eqs. 24, 27), and Eq. (30) is their resultant. Their difference is the plane of
closure 2 − closure 1, normal ``n_21 = 2(C_1 − C_2)``, so the common root of the two
quadratics is the point X* where the three planes meet, and (with D3 = det[n_23; n_24;
n_21] = Δ0 (λ1 − λ1'), N = D3 X* the Cramer numerators)::

    Eq. (30) = λ0 (λ1 − λ1')² · (closure 2 at X*) = |n_23 × n_24|² (|N − D3 C_2|² − D3² M_2²) / Δ0⁴.

The chapter's polynomial in ``T = tan((θ − θ0)/2)`` (Eq. 32), cleared of its
denominators, is therefore ``(1 + T²)⁶ L0(θ) F2(θ)`` with the division-free trigonometric
polynomials ``L0 = |n_23 × n_24|²`` (degree 2: the spurious quartic, no real roots) and
``F2 = |N − D3 C_2|² − D3² M_2²`` (degree 4: the assembly modes). Both are sampled on a
uniform grid of θ, turned into Fourier coefficients and expanded in T with
``e^{ikφ} (1 + T²)^K = (1 + iT)^{K+k} (1 − iT)^{K−k}``.

Chapter E-sign pattern only: E1 = (−1, −1, 1, 1), E2 = (−1, 1, 1, −1) (CONVENTIONS.md).
"""

from __future__ import annotations

import numpy as np

from ..errors import ConvergenceError, ShapeError

_E1 = np.array([-1.0, -1.0, 1.0, 1.0])
_E2 = np.array([-1.0, 1.0, 1.0, -1.0])

#: Eq. (33) pose of the chapter's example and the second assembly mode as printed (rounded).
CHAPTER_POSE_33 = np.array([5.0, -5.0, -30.0, np.pi / 6.0])
CHAPTER_SECOND_POSE_PRINTED = np.array([3.0, -7.95, -14.58, -2.47])

_N_SAMPLES = 32  # > 2 x (trigonometric degree 10 of the unreduced polynomial)


def _expansion(K):
    """Rows k = −K..K: coefficients (highest power first, length 2K + 1) of
    ``(1 + iT)^(K+k) (1 − iT)^(K−k)``."""
    rows = []
    for k in range(-K, K + 1):
        c = np.array([1.0 + 0j])
        for _ in range(K + k):
            c = np.convolve(c, [1j, 1.0])
        for _ in range(K - k):
            c = np.convolve(c, [-1j, 1.0])
        rows.append(c)
    return np.array(rows)


def _to_tan_half(f, K):
    """Samples ``f`` (..., N) of a real trigonometric polynomial of degree ≤ K in φ on the
    grid φ_n = 2π n / N → coefficients of ``(1 + T²)^K f`` in T = tan(φ/2), (..., 2K + 1)."""
    n = f.shape[-1]
    F = np.fft.fft(f, axis=-1) / n  # F[k] = coefficient of e^{ikφ}, k mod n
    c = np.concatenate([F[..., n - K:], F[..., : K + 1]], axis=-1)  # k = −K..K
    return np.real(c @ _expansion(K))


def _pieces(h, d, P, Z, M, q, theta):
    """Δ0, L0 = |n_23 × n_24|², F2 and |n_23| |n_24| at angles ``theta`` (S,), batched
    over q (..., 4): arrays (..., S)."""
    A = P + q[..., :, None] * Z  # (..., 4, 3)
    c, s = np.cos(theta), np.sin(theta)
    off = np.stack([h * _E1[:, None] * c, h * _E1[:, None] * s + d * _E2[:, None], np.zeros((4, theta.size))], -1)
    C = A[..., :, None, :] - off  # (..., 4, S, 3) sphere centres
    C = np.moveaxis(C, -3, 0)  # (4, ..., S, 3)
    n23, n24, n21 = 2.0 * (C[2] - C[1]), 2.0 * (C[3] - C[1]), 2.0 * (C[0] - C[1])
    Dt = np.einsum("i...k,i...k->i...", C, C) - (M**2).reshape((4,) + (1,) * (C.ndim - 2))
    rhs = -np.stack([Dt[1] - Dt[2], Dt[1] - Dt[3], Dt[1] - Dt[0]], -1)  # (..., S, 3)
    w = np.cross(n23, n24)
    L0 = np.einsum("...k,...k->...", w, w)
    rows = np.stack([n23, n24, n21], -2)  # (..., S, 3, 3)
    D3 = np.einsum("...k,...k->...", n21, w)
    N = np.stack([np.linalg.det(np.concatenate([rows[..., :j], rhs[..., None], rows[..., j + 1:]], -1))
                  for j in range(3)], -1)
    r = N - D3[..., None] * C[1]
    F2 = np.einsum("...k,...k->...", r, r) - (D3 * M[1]) ** 2
    return w[..., 2], L0, F2, np.linalg.norm(n23, axis=-1) * np.linalg.norm(n24, axis=-1)


def fk_polynomial_chapter(h, d, P, M, q, Z=None, theta0=0.0, reduced=True):
    """The chapter's forward-kinematics polynomial (Eqs. 15-32) in ``T = tan((θ − θ0)/2)``,
    coefficients highest power first.

    ``h, d`` nacelle dimensions, ``P`` rail origins (4, 3) or (4, 2), ``M`` rod lengths (4,),
    ``q`` joint coordinates (4,) or (..., 4), ``Z`` unit rail directions (4, 3) (default +z).
    ``reduced=True``: ``Eq30(T) (1 + T²)² Δ0T(T)⁴`` with ``Δ0T = (1 + T²) Δ0``, degree 12
    (13 coefficients) = spurious quartic × the degree-8 assembly-mode polynomial.
    ``reduced=False``: the route with every λ multiplied by Δ0² and every term homogenised,
    ``(1 + T²)⁸ Δ0T⁴`` times the reduced one, degree 36 (37 coefficients).
    Raises ValueError if Δ0 vanishes for every θ (Eqs. 22-23 do not exist)."""
    P = np.asarray(P, dtype=float)
    if P.shape == (4, 2):
        P = np.concatenate([P, np.zeros((4, 1))], -1)
    Z = np.tile([0.0, 0.0, 1.0], (4, 1)) if Z is None else np.asarray(Z, dtype=float)
    M = np.asarray(M, dtype=float)
    q = np.asarray(q, dtype=float)
    if P.shape != (4, 3) or Z.shape != (4, 3) or M.shape != (4,) or q.ndim == 0 or q.shape[-1] != 4:
        raise ShapeError(f"expected P (4, 3), Z (4, 3), M (4,), q (..., 4); got {P.shape}, {Z.shape}, {M.shape}, "
                         f"{q.shape}", name="q", expected="(..., 4)", got=q.shape)
    Z = Z / np.linalg.norm(Z, axis=-1, keepdims=True)
    phi = 2.0 * np.pi * np.arange(_N_SAMPLES) / _N_SAMPLES
    D0, L0, F2, nn = _pieces(float(h), float(d), P, Z, M, q, float(theta0) + phi)
    if np.any(np.max(np.abs(D0), axis=-1) <= 1e-12 * np.max(nn, axis=-1)):
        raise ValueError("Delta_0 = 0 identically: the chapter's Eqs. (22)-(23) do not exist")
    if reduced:
        return _to_tan_half(L0 * F2, 6)
    return _to_tan_half(L0 * F2 * D0**4, 18)


def chapter_second_solution(h4, tol=0.05):
    """The chapter's second real assembly mode (§3.2.2) for ``q = h4.ik(CHAPTER_POSE_33)``:
    the mode of ``h4.fk(q)`` nearest the printed (3, −7.95, −14.58, −2.47) (θ compared
    modulo 2π). Returns ``(pose (4,), q (4,))``; ConvergenceError if no mode lies within
    ``tol`` of the printed pose in every coordinate."""
    q = np.asarray(h4.ik(CHAPTER_POSE_33), dtype=float)
    modes = np.atleast_2d(np.asarray(h4.fk(q).poses, dtype=float))
    if modes.shape[0] == 0:
        raise ConvergenceError("forward kinematics found no real assembly mode for the chapter's q")
    diff = modes - CHAPTER_SECOND_POSE_PRINTED
    diff[:, 3] = (diff[:, 3] + np.pi) % (2.0 * np.pi) - np.pi
    dist = np.max(np.abs(diff), axis=-1)
    i = int(np.argmin(dist))
    if dist[i] > tol:
        raise ConvergenceError(f"no assembly mode within {tol} of the chapter's printed second solution "
                               f"(nearest differs by {dist[i]:.3g})")
    return modes[i].copy(), q


__all__ = ["CHAPTER_POSE_33", "CHAPTER_SECOND_POSE_PRINTED", "fk_polynomial_chapter", "chapter_second_solution"]
