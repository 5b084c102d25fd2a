"""pk.real_roots (rust/real_roots.rs): the real roots of real polynomials.

Oracles: known solutions (polynomials built from their roots), mpmath.polyroots in 60
digits (independent of both parakin solvers), and pk.roots (the certified complex solver,
a different algorithm) for the batch contract.
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import parakin as pk
from parakin.errors import InputError, NonFiniteError


def _from_roots(real, pairs=(), lead=1.0):
    c = np.array([lead])
    for r in real:
        c = np.convolve(c, [1.0, -r])
    for a, b in pairs:
        c = np.convolve(c, [1.0, -2 * a, a * a + b * b])
    return c


def _mp_real(c):
    """The real roots by mpmath in 60 digits (a root is real when its imaginary part is
    below 1e-30 of its modulus); None when mpmath does not converge."""
    mpmath.mp.dps = 60
    c = np.trim_zeros(np.asarray(c, dtype=float), "f")
    zeros = len(c) - len(np.trim_zeros(c, "b"))  # trailing zeros: exact zero roots
    c = np.trim_zeros(c, "b")
    if len(c) <= 1:
        return [0.0] * zeros
    try:
        z = mpmath.polyroots([mpmath.mpf(float(v)) for v in c], maxsteps=100, extraprec=150)
    except mpmath.libmp.NoConvergence:
        return None
    real = [float(mpmath.re(w)) for w in z if abs(mpmath.im(w)) <= mpmath.mpf(10) ** -30 * abs(w)]
    return sorted(real + [0.0] * zeros)


def test_known_solutions():
    r = pk.real_roots([1.0, -6.0, 11.0, -6.0])
    assert r.count == 3 and r.exact and r.status == 0
    np.testing.assert_allclose(r.roots, [1, 2, 3], rtol=1e-15)
    assert pk.real_roots([1.0, 0.0, 1.0]).count == 0
    c = _from_roots([-2.1, -1.7, -0.1, 0.0065], [(0.032, 0.89), (0.06, 0.83)], 1.6e15)
    r = pk.real_roots(c)
    assert r.count == 4 and r.exact
    np.testing.assert_allclose(r.roots, [-2.1, -1.7, -0.1, 0.0065], rtol=1e-12)
    # leading zeros lower the degree, a trailing zero is the root 0, a constant has none
    r = pk.real_roots([0.0, 0.0, 1.0, -3.0, 2.0, 0.0])
    np.testing.assert_allclose(r.roots, [0, 1, 2], atol=1e-15)
    # x^2 (x - 0.5) (-2): the zero root of multiplicity two is there twice, and proved
    r = pk.real_roots([-2.0, 1.0, 0.0, 0.0])
    assert r.count == 3 and r.exact
    np.testing.assert_array_equal(r.roots, [0.0, 0.0, 0.5])
    assert pk.real_roots([5.0]).count == 0 and pk.real_roots([0.0, 0.0]).count == 0


def test_clusters_take_the_certified_solver():
    # a double root and a near-real pair: the real-only path declines; what comes back is
    # the complex solver's real roots, with the count flagged when it is not proved
    for c in (_from_roots([1.0, 1.0, -2.0]), _from_roots([-1.0], [(0.3, 1e-9)]), _from_roots([0.5, 0.5 + 1e-9, 3.0])):
        r = pk.real_roots(c)
        z = pk.roots_full(c)
        real = np.sort(z.roots[z.roots.imag == 0].real)
        np.testing.assert_array_equal(r.roots, real)
        assert r.exact == bool(np.all(z.flags == 0))
    # a well separated complex pair 0.2 off the axis is not a cluster
    r = pk.real_roots(_from_roots([0.3, 0.4], [(-0.5, 0.2)]))
    assert r.exact and r.count == 2


# coefficients 0 or of modulus 1e-6..10 (mpmath's own tolerance is absolute: roots near
# 1e-180 come back as 0 from it)
_coef = st.one_of(st.just(0.0), st.floats(1e-6, 10), st.floats(-10, -1e-6))


@settings(deadline=None)
@given(st.lists(_coef, min_size=2, max_size=13))
def test_against_mpmath(c):
    c = np.array(c)
    if c[0] == 0 or not np.any(c[1:]):
        return
    r = pk.real_roots(c)
    if not r.exact:
        return
    ex = _mp_real(c)
    if ex is None:
        return
    assert r.count == len(ex), (c, r.roots, ex)
    dc = np.polyder(c)
    for got, want in zip(r.roots, ex):
        # within a few times Horner's noise width around the root, or 1e-13 relative
        with np.errstate(all="ignore"):
            width = 2 * len(c) * np.finfo(float).eps * np.polyval(np.abs(c), abs(want)) / abs(np.polyval(dc, want))
        if not np.isfinite(width):
            width = np.inf if abs(got - want) > 0 else 0.0
        assert abs(got - want) <= 8 * width + 1e-13 * abs(want) + 1e-300, (c, got, want)


def test_batch_equals_single_and_threads():
    rng = np.random.default_rng(4)
    C = rng.standard_normal((3000, 11))
    C[7, 3] = np.nan
    a = pk.real_roots(C, threads=1)
    b = pk.real_roots(C, threads=2)
    assert a.roots.shape == (3000, 10) and a.count.shape == (3000,)
    np.testing.assert_array_equal(a.roots, b.roots)
    np.testing.assert_array_equal(a.count, b.count)
    assert a.status[7] == pk.Status.INVALID_INPUT and a.count[7] == 0 and np.all(np.isnan(a.roots[7]))
    for i in (0, 1, 2, 100, 2999):
        one = pk.real_roots(C[i])
        assert one.count == a.count[i] and one.exact == a.exact[i]
        np.testing.assert_array_equal(one.roots, a.roots[i, : one.count])
        assert np.all(np.isnan(a.roots[i, one.count:]))
    # the same real roots as the certified complex solver, where both are proved
    z = pk.roots_full(C[:500])
    for i in range(500):
        if a.exact[i] and np.all(z.flags[i] == 0) and i != 7:
            real = np.sort(z.roots[i][z.roots[i].imag == 0].real)
            assert a.count[i] == len(real)
            np.testing.assert_allclose(a.roots[i, : a.count[i]], real, rtol=1e-10, atol=1e-12)
    # batch axes
    assert pk.real_roots(C[:12].reshape(3, 4, 11)).roots.shape == (3, 4, 10)


def test_bad_input():
    with pytest.raises(NonFiniteError):
        pk.real_roots([1.0, np.inf, 2.0])
    with pytest.raises(InputError):
        pk.real_roots(np.ones(34))
    with pytest.raises(InputError):
        pk.real_roots(3.0)
    with pytest.raises(InputError):
        pk.real_roots(np.ones((2, 0)))
