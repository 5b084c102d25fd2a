"""pk.roots never silently wrong: badly scaled polynomials and clustered real roots.

Ground truth is the polynomial actually passed in — the *double* coefficients, taken as
exact rationals: its number of real roots by sympy's exact real-root counting, its roots by
mpmath.polyroots at 60 digits. A *silent error* is a polynomial whose unflagged roots have
the wrong real/complex nature (so a wrong real-root count), or an unflagged root farther
than the documented CERT_RTOL = 1e-12 (relative) from every exact root. There must be none;
flags (``roots_full(...).flags != 0``) are allowed and counted.
"""

from __future__ import annotations

import os
from fractions import Fraction

import mpmath
import numpy as np
import pytest
import sympy

import parakin as pk

THOROUGH = os.environ.get("PARAKIN_THOROUGH") == "1" or os.environ.get("HYPOTHESIS_PROFILE") == "thorough"
CERT_RTOL = 1e-12  # documented in rust/roots.rs


def exact_real_count(c) -> int:
    x = sympy.Symbol("x")
    return int(sympy.Poly([sympy.Rational(Fraction(float(v))) for v in c], x).count_roots())


def exact_roots(c, dps=60):
    with mpmath.workdps(dps):
        r = mpmath.polyroots([mpmath.mpf(float(v)) for v in c], maxsteps=800, extraprec=dps)
        return [mpmath.mpc(z) for z in r]


def silent_errors(c, res):
    """List of problems with the unflagged roots of one polynomial (empty: none)."""
    ex = exact_roots(c)
    problems = []
    flags = np.asarray(res.flags)
    z = np.asarray(res.roots)
    if not np.any(flags):
        n_real = exact_real_count(c)
        got = int(np.sum(z.imag == 0))
        if got != n_real:
            problems.append(f"real-root count {got}, exact {n_real}")
    for w, f in zip(z, flags):
        if f:
            continue
        d = min(abs(mpmath.mpc(w) - e) for e in ex)
        e_near = min(ex, key=lambda e: abs(mpmath.mpc(w) - e))
        if d > CERT_RTOL * abs(w) * (1 + 1e-9):
            problems.append(f"root {w!r} off by {float(d):.2e} from {mpmath.nstr(e_near, 17)}")
        # the real/complex nature of each unflagged root is right
        with mpmath.workdps(60):
            exact_is_real = abs(mpmath.im(e_near)) <= mpmath.mpf(10) ** -45 * (1 + abs(e_near))
        if (w.imag == 0) != exact_is_real:
            problems.append(f"root {w!r}: real={w.imag == 0} but the exact root is {mpmath.nstr(e_near, 17)}")
    return problems


def clustered_poly(rng, gap, cluster=2):
    """Degree 16: `cluster` real roots spaced by `gap`, the rest random real roots and
    complex pairs."""
    others = []
    for _ in range(int(rng.integers(0, 8 - cluster // 2 + 1))):
        re, im = rng.uniform(-2, 2), rng.uniform(0.05, 2)
        others += [complex(re, im), complex(re, -im)]
    while len(others) < 16 - cluster:
        others.append(rng.uniform(-3, 3))
    x0 = rng.uniform(-2, 2)
    r = np.array(others[: 16 - cluster] + [x0 + k * gap for k in range(cluster)])
    return np.real(np.poly(r))


# ---------------------------------------------------------------------------------------
# badly scaled polynomials (exact cases of the report)
# ---------------------------------------------------------------------------------------


def test_huge_coefficients_keep_the_complex_pair():
    z = pk.roots([1.0, 1e100, 1e200])
    ref = np.roots([1.0, 1e100, 1e200])  # −5e99 ± 8.66e99i
    assert np.all(z.imag != 0)
    assert np.allclose(np.sort_complex(z), np.sort_complex(ref), rtol=1e-14)
    res = pk.roots_full([1.0, 1e100, 1e200])
    assert not np.any(res.flags)


def test_tiny_root_is_kept():
    c = np.poly([1e-5, 1e-50])
    z = np.sort(pk.roots(c).real)
    assert z[0] == pytest.approx(1e-50, rel=1e-14) and z[1] == pytest.approx(1e-5, rel=1e-14)
    assert not np.any(pk.roots_full(c).flags)


@pytest.mark.parametrize("scale", [1e-300, 1e-150, 1e150, 1e300])
def test_coefficient_scale_does_not_matter(scale):
    c = np.poly([0.5, -1.25, 3.0, 2.0 + 1j, 2.0 - 1j]).real
    z0 = pk.roots(c)
    z = pk.roots(c * scale)
    assert np.allclose(z, z0, rtol=1e-14)


@pytest.mark.parametrize("k", [-200, -100, -30, 30, 100, 200])
def test_variable_scale_does_not_matter(k):
    """p(x/s) for s = 2^k: the roots scale exactly, nothing is lost to over/underflow."""
    roots = np.array([0.5, -1.25, 3.0, 2.0 + 1j, 2.0 - 1j])
    c = np.poly(roots).real
    s = 2.0**k
    cs = c * s ** np.arange(len(c))  # roots of Σ c_j (x/s)^(n−j) are s·roots
    z = pk.roots(cs)
    assert np.allclose(np.sort_complex(z / s), np.sort_complex(pk.roots(c)), rtol=1e-14)


def test_wide_dynamic_range_of_roots():
    r = np.array([1e-120, -3e-60, 1e-10, 7.0, -2e40, 1e90])
    c = np.poly(r)
    res = pk.roots_full(c)
    ex = exact_roots(c, dps=500)  # 210 decades between the roots
    for w, f in zip(res.roots, res.flags):
        assert f == 0
        assert min(abs(mpmath.mpc(w) - e) / abs(e) for e in ex) <= CERT_RTOL


def test_multiple_root_is_flagged_not_silent():
    c = np.array([1.0, -3.0, 3.0, -1.0])  # (x − 1)³ exactly
    res = pk.roots_full(c)
    assert np.all(res.flags != 0)
    assert np.allclose(res.roots, 1.0, atol=1e-4)
    # a pair 2^-26 off the axis: (x − 1)² + 2^-52 is exact in double
    res = pk.roots_full([1.0, -2.0, 1.0 + 2.0**-52])
    assert np.all(res.flags == 0) and np.all(res.roots.imag != 0)
    assert np.allclose(np.abs(res.roots.imag), 2.0**-26, rtol=1e-10)


# ---------------------------------------------------------------------------------------
# clustered real roots against the exact roots (seeded property test)
# ---------------------------------------------------------------------------------------

GAPS = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9]


@pytest.mark.parametrize("gap", GAPS)
def test_close_real_pairs_no_silent_errors(gap):
    seed = np.random.SeedSequence().entropy if THOROUGH else int(round(-np.log10(gap))) * 1000 + 7
    rng = np.random.default_rng(seed)
    n = 100 if THOROUGH else 12
    flagged = 0
    for k in range(n):
        c = clustered_poly(rng, gap)
        res = pk.roots_full(c)
        flagged += bool(np.any(res.flags))
        problems = silent_errors(c, res)
        assert not problems, f"seed {seed} case {k} gap {gap}: {problems}"
    # flags are the exception, not the way out
    assert flagged <= max(1, n // 5), f"seed {seed}: {flagged}/{n} flagged"


@pytest.mark.parametrize("gap", [1e-5, 1e-7])
def test_clusters_of_three_no_silent_errors(gap):
    seed = np.random.SeedSequence().entropy if THOROUGH else 31
    rng = np.random.default_rng(seed)
    for k in range(20 if THOROUGH else 4):
        c = clustered_poly(rng, gap, cluster=3)
        res = pk.roots_full(c)
        problems = silent_errors(c, res)
        assert not problems, f"seed {seed} case {k}: {problems}"


def test_real_root_count_many_close_pairs_fast_check():
    """Many more cases checked on the real-root count only (sympy, exact) — the measure
    of the report: 4 % of such cases used to come back wrong without a flag."""
    seed = np.random.SeedSequence().entropy if THOROUGH else 99
    rng = np.random.default_rng(seed)
    n = 600 if THOROUGH else 60
    bad = flagged = 0
    for k in range(n):
        gap = 10.0 ** rng.uniform(-9, -4)
        c = clustered_poly(rng, gap)
        res = pk.roots_full(c)
        if np.any(res.flags):
            flagged += 1
            continue
        if int(np.sum(res.roots.imag == 0)) != exact_real_count(c):
            bad += 1
    assert bad == 0, f"seed {seed}: {bad} silent wrong counts"
    assert flagged <= n // 10, f"seed {seed}: {flagged}/{n} flagged"


# ---------------------------------------------------------------------------------------
# conjugate pairs: the Aberth iteration mirrors a settled root clear of the real axis onto
# its partner (rust/roots.rs `conj_partner`); near-real pairs, close complex pairs and pairs
# next to real roots must still come out right (mpmath / sympy on the double coefficients)
# ---------------------------------------------------------------------------------------


def pairs_poly(rng, kind):
    """Degree 16 with many complex pairs; `kind` picks the hard part."""
    if kind == "pairs":  # eight well-separated pairs, no real root
        rs = [complex(rng.uniform(-2, 2), rng.uniform(0.1, 2)) for _ in range(8)]
        roots = rs + [z.conjugate() for z in rs]
    elif kind == "near_axis":  # pairs with Im from 1e-5 to 1e-2 |z| (around the 1e-3 cut)
        rs = [complex(x, x * 10.0 ** rng.uniform(-5, -2)) for x in rng.uniform(0.3, 2.5, 5) * rng.choice([-1, 1], 5)]
        roots = rs + [z.conjugate() for z in rs] + list(rng.uniform(-3, 3, 6))
    elif kind == "close_pairs":  # two complex pairs 1e-3..1e-6 apart (isolation test)
        z0 = complex(rng.uniform(-1.5, 1.5), rng.uniform(0.3, 1.5))
        z1 = z0 + 10.0 ** rng.uniform(-6, -3) * np.exp(1j * rng.uniform(0, 2 * np.pi))
        rs = [z0, z1] + [complex(rng.uniform(-2, 2), rng.uniform(0.1, 2)) for _ in range(4)]
        roots = rs + [z.conjugate() for z in rs] + list(rng.uniform(-3, 3, 4))
    else:  # "mixed": pairs beside real roots of the same real part
        rs = [complex(rng.uniform(-2, 2), rng.uniform(0.01, 1)) for _ in range(5)]
        roots = rs + [z.conjugate() for z in rs] + [z.real for z in rs] + [rng.uniform(-3, 3)]
    return np.real(np.poly(np.array(roots)))


@pytest.mark.parametrize("kind", ["pairs", "near_axis", "close_pairs", "mixed"])
def test_conjugate_pairs_no_silent_errors(kind):
    seed = np.random.SeedSequence().entropy if THOROUGH else {"pairs": 5, "near_axis": 6, "close_pairs": 7, "mixed": 8}[kind]
    rng = np.random.default_rng(seed)
    n = 40 if THOROUGH else 6
    flagged = 0
    for k in range(n):
        c = pairs_poly(rng, kind)
        res = pk.roots_full(c)
        z, flags = np.asarray(res.roots), np.asarray(res.flags)
        flagged += bool(np.any(flags))
        problems = silent_errors(c, res)
        assert not problems, f"seed {seed} case {k} {kind}: {problems}"
        # unflagged non-real roots come in exact conjugate pairs
        for w, f in zip(z, flags):
            if f == 0 and w.imag != 0:
                assert np.any((z == np.conj(w)) & (flags == 0)), f"seed {seed} case {k}: {w!r} has no exact conjugate"
    if kind in ("pairs", "mixed"):
        assert flagged == 0, f"seed {seed}: {flagged}/{n} flagged"


# ---------------------------------------------------------------------------------------
# regression cases of the thorough fuzz run: roots beyond the float range
# ---------------------------------------------------------------------------------------

def test_regression_a_root_beyond_the_float_range_is_an_error_not_inf():
    import parakin.errors as E

    # 2.2e-308 z^2 + 1e308 z + 5e-324: the large root -b/a = -4.5e615 is not a double
    # (found by the thorough fuzz run: it came back as inf with status OK)
    c = np.array([2.22507386e-308, 1e308, 4.94065646e-324])
    for fn in (pk.roots, pk.roots_full):
        with pytest.raises(E.InputError, match="beyond the float range"):
            fn(c)
        with pytest.raises(E.InputError, match="beyond the float range"):
            fn(c, threads=1)  # the batched path of a single polynomial
    # a linear row -5e-324 z + 1e308 (root 2e631) in a batch: status OUT_OF_BOUNDS, the
    # other rows (a zero polynomial, 1e-16 z^0) unaffected
    b = np.array([[-5e-324, 1e308], [0.0, 0.0], [0.0, 1e-16]])
    r = pk.roots_full(b)
    assert list(np.asarray(r.status)) == [pk.Status.OUT_OF_BOUNDS, pk.Status.OK, pk.Status.OK]
    assert list(np.asarray(r.degree)) == [1, 0, 0]
    # just inside the range the root comes back exactly
    np.testing.assert_array_equal(pk.roots([1e-300, 1e7]), [-1e307])
