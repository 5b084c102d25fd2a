"""pk.roots: all complex roots of real polynomials (rust/roots.rs).

Oracle: mpmath.polyroots at 60 digits on the *double* coefficients (the exact roots of the
polynomial actually passed in). numpy.roots' error is measured next to parakin's.
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest

import parakin as pk
from parakin.errors import InputError, NonFiniteError


def _exact(c):
    with mpmath.workdps(60):
        r = mpmath.polyroots([mpmath.mpf(float(v)) for v in c], maxsteps=400, extraprec=400)
    return np.array([complex(z) for z in r])


def _match_err(got, exact):
    """Max relative error after greedy nearest matching."""
    left = list(exact)
    err = 0.0
    for g in sorted(got, key=lambda z: -abs(z)):
        k = int(np.argmin([abs(g - e) for e in left]))
        e = left.pop(k)
        err = max(err, abs(g - e) / max(abs(e), 1e-300))
    return err


def _poly(rng, kind):
    if kind == "random":
        return rng.standard_normal(17)
    if kind == "clustered":
        r = 1.0 + 1e-2 * rng.standard_normal(8)
        return np.poly(np.r_[r, rng.uniform(-3, 3, 8)])
    if kind == "wide":
        r = 10.0 ** rng.uniform(-3, 3, 16) * rng.choice([-1, 1], 16)
        return np.poly(r)
    if kind == "ill-scaled":
        return rng.standard_normal(17) * 10.0 ** rng.uniform(-8, 8, 17)
    raise ValueError(kind)


@pytest.mark.parametrize("kind", ["random", "clustered", "wide", "ill-scaled"])
def test_against_mpmath_and_numpy(kind):
    rng = np.random.default_rng({"random": 1, "clustered": 2, "wide": 3, "ill-scaled": 4}[kind])
    e_pk, e_np = [], []
    for _ in range(6):
        c = _poly(rng, kind)
        ex = _exact(c)
        e_pk.append(_match_err(pk.roots(c), ex))
        e_np.append(_match_err(np.roots(c), ex))
    print(f"{kind}: max rel root error parakin {max(e_pk):.2e} numpy {max(e_np):.2e}")
    # backward-stable accuracy: never much worse than numpy's eigenvalue route
    assert max(e_pk) <= 10 * max(e_np) + 1e-13


def test_real_roots_are_exactly_real_and_conjugates_paired():
    rng = np.random.default_rng(5)
    for _ in range(20):
        c = rng.standard_normal(13)
        z = pk.roots(c)
        ex = _exact(c)
        n_real = int(np.sum(np.abs(ex.imag) < 1e-30 + 1e-12 * np.abs(ex)))
        assert int(np.sum(z.imag == 0.0)) == n_real
        cz = z[z.imag > 0]
        for w in cz:
            assert np.min(np.abs(z - np.conj(w))) == 0.0


@pytest.mark.parametrize("gap", [1e-3, 1e-5, 1e-6, 1e-7, 1e-8])
def test_close_real_pairs_are_real_or_flagged(gap):
    """A close pair of real roots is never silently a complex pair: the exact roots of the
    rounded coefficients (mpmath) that are real come back real, or the pair is flagged."""
    rng = np.random.default_rng(int(-np.log10(gap)))
    for _ in range(5):
        x = rng.uniform(-2, 2)
        c = np.poly(np.r_[x, x + gap, rng.uniform(-3, 3, 6)])
        res = pk.roots_full(c)
        ex = _exact(c)
        for z, f in zip(res.roots, res.flags):
            if z.imag != 0.0 and f == 0:  # an unflagged complex root must be complex exactly
                assert abs(ex[np.argmin(np.abs(ex - z))].imag) > 0.0
        win = max(10 * gap, 1e-4)
        near = res.roots[np.abs(res.roots - x) < win]
        exn = ex[np.abs(ex - x) < win]
        assert near.size == 2
        if np.all(np.abs(exn.imag) == 0) and np.all(res.flags[np.abs(res.roots - x) < win] == 0):
            assert np.all(near.imag == 0.0)
            np.testing.assert_allclose(np.sort(near.real), np.sort(exn.real), atol=1e-3 * gap)


def test_numpy_conventions_and_batches():
    np.testing.assert_allclose(np.sort(pk.roots([1, -3, 2]).real), [1, 2], atol=1e-15)
    z = pk.roots([0.0, 0.0, 1.0, -1.0, 0.0])
    assert z.shape == (2,) and np.sum(z == 0) == 1
    assert pk.roots([0.0, 0.0]).shape == (0,)
    assert pk.roots([3.0]).shape == (0,)
    C = np.array([[1.0, -3.0, 2.0], [0.0, 1.0, -5.0], [np.nan, 1.0, 1.0]])
    res = pk.roots_full(C)
    assert res.roots.shape == (3, 2)
    np.testing.assert_allclose(np.sort(res.roots[0].real), [1, 2])
    assert res.roots[1, 0] == 5.0 and np.isnan(res.roots[1, 1].real)
    np.testing.assert_array_equal(res.status, [0, 0, 5])
    np.testing.assert_array_equal(res.degree[:2], [2, 1])
    B = np.random.default_rng(0).standard_normal((2, 3, 9))
    assert pk.roots(B).shape == (2, 3, 8)
    np.testing.assert_array_equal(pk.roots(B[1, 2]), pk.roots(B)[1, 2])


def test_threads_bitwise():
    C = np.random.default_rng(1).standard_normal((700, 17))
    a = pk.roots(C, threads=1)
    b = pk.roots(C, threads=2)
    assert np.array_equal(a.view(np.float64), b.view(np.float64), equal_nan=True)


def test_bad_input():
    with pytest.raises(NonFiniteError):
        pk.roots([1.0, np.inf])
    with pytest.raises(InputError):
        pk.roots(np.ones(40))
    with pytest.raises(InputError):
        pk.roots(2.0)
    with pytest.raises(InputError):
        pk.roots(np.array(["a", "b"]))
