"""Single elastic catenary inverse (Irvine): ``parakin._core.elastic_catenary_solve``.

Oracle, independent of parakin: Irvine's closed-form end-point equations evaluated in
mpmath (50 digits),

    s = H L0/EA + (H/q) [asinh((V + q L0)/H) − asinh(V/H)]
    h = −(V L0 + q L0²/2)/EA + (H/q) [√(1 + (V/H)²) − √(1 + ((V + q L0)/H)²)],

(V the vertical force on the far end, + up). A known (H, V) gives the end point, rounded
to doubles; ``mpmath.findroot`` then solves the rounded problem exactly, and parakin's
answer must match it within the problem's own conditioning (a backward error of a few
units of rounding times the condition number of the 2 × 2 end-point map), and its
end-point residual — evaluated in mpmath — must be at rounding level. Cases cover
q·L0/H over 12 decades (1e-8 … 1e4), EA/H over 12 decades (1 … 1e12) and EA = ∞, from
hanging to taut, the light 2.6 m / 0.023 kg/m cable at tens of newtons and heavy
near-taut lines.
"""

import os

import mpmath as mp
import numpy as np
import pytest

from parakin import _core

G = 9.80665
THOROUGH = os.environ.get("PARAKIN_THOROUGH") == "1" or os.environ.get("HYPOTHESIS_PROFILE") == "thorough"
STATUS = {name: code for code, name in _core.status_codes()}
EPS = np.finfo(float).eps
mp.mp.dps = 50


# ---------------------------------------------------------------------------------------
# oracle
# ---------------------------------------------------------------------------------------


def endpoint_mp(H, V, L0, q, EA):
    """Irvine's end point in mpmath (EA = inf: inextensible; q = 0: straight limit)."""
    H, V, L0, q = (mp.mpf(x) for x in (H, V, L0, q))
    inv_ea = mp.mpf(0) if EA == np.inf else 1 / mp.mpf(EA)
    if q == 0:
        T = mp.sqrt(H**2 + V**2)
        f = L0 * (1 + T * inv_ea) / T
        return H * f, -V * f
    s = H * L0 * inv_ea + (H / q) * (mp.asinh((V + q * L0) / H) - mp.asinh(V / H))
    h = -(V * L0 + q * L0**2 / 2) * inv_ea + (H / q) * (
        mp.sqrt(1 + (V / H) ** 2) - mp.sqrt(1 + ((V + q * L0) / H) ** 2)
    )
    return s, h


def residual_scale(s, h, L0, q, EA):
    """Size of the terms of the end point: L0, the chord and the weight stretch q L0²/EA
    (the documented scale of the solver's tolerance)."""
    w = 0.0 if EA == np.inf else q * L0 * L0 / EA
    return max(L0, float(np.hypot(s, h)), w if np.isfinite(w) else 0.0)


def inextensible_inverse_mp(s, h, L0, q):
    """EA = ∞: the catenary through (s, h) of length L0 in closed form up to one monotone
    scalar root: sinh(u)/u = √(L0² − h²)/s, H = q s/(2u), V = −(H h/s) u coth u − q L0/2
    (well-posed even where the 2 × 2 end-point map is nearly singular)."""
    s, h, L0, q = (mp.mpf(x) for x in (s, h, L0, q))
    psi = mp.sqrt(L0**2 - h**2) / s
    f = lambda u: mp.log(mp.sinh(u) / u) - mp.log(psi)  # noqa: E731
    lo = mp.mpf(10) ** -30
    hi = 2 * mp.log(2 * psi) + 2
    for _ in range(400):  # bisection: robust, 1e-100 relative after 400 halvings
        mid = (lo + hi) / 2
        if f(mid) > 0:
            hi = mid
        else:
            lo = mid
    u = (lo + hi) / 2
    H = q * s / (2 * u)
    V = -(H * h / s) * u * mp.coth(u) - q * L0 / 2
    return H, V


def exact_inverse(s, h, L0, q, EA, H0, V0):
    """(H, V) solving the end-point equations for the double inputs, in mpmath."""
    if EA == np.inf:
        return inextensible_inverse_mp(s, h, L0, q)
    s, h = mp.mpf(s), mp.mpf(h)

    def f(H, V):
        sp, hp = endpoint_mp(H, V, L0, q, EA)
        return [sp - s, hp - h]

    scale = residual_scale(float(s), float(h), L0, q, EA)
    with mp.workdps(80):
        H, V = mp.findroot(f, (mp.mpf(H0), mp.mpf(V0)), maxsteps=500, verify=False)
        r = f(H, V)
        err = mp.hypot(r[0], r[1])
    assert err <= mp.mpf(10) ** -35 * scale, f"oracle did not converge: {(float(s), float(h), L0, q, EA, H0, V0)}"
    return H, V


def jacobian_inv_norm(H, V, L0, q, EA):
    """‖J⁻¹‖₂ of the end-point map (H, V) → (s, h), by mpmath differentiation."""
    J = mp.matrix(2, 2)
    for col in range(2):
        def comp(x, row, col=col):
            args = [H, V]
            args[col] = x
            return endpoint_mp(args[0], args[1], L0, q, EA)[row]
        for row in range(2):
            J[row, col] = mp.diff(lambda x: comp(x, row), [H, V][col])
    Ji = J**-1
    return float(mp.sqrt(sum(Ji[i, j] ** 2 for i in range(2) for j in range(2))))


def solve(s, h, L0, q, EA, **kw):
    H, V, conv, it, st, res = _core.elastic_catenary_solve(s, h, L0, q, EA, **kw)
    return float(H), float(V), bool(conv), int(it), int(st), float(res)


def check_against_oracle(H, V, L0, q, EA, label=""):
    """Round-trip one known solution through the rounded end point; return the result."""
    s_mp, h_mp = endpoint_mp(H, V, L0, q, EA)
    s, h = float(s_mp), float(h_mp)
    chord = float(mp.hypot(s, h))
    if EA == np.inf and mp.mpf(L0) ** 2 - mp.mpf(s) ** 2 - mp.mpf(h) ** 2 <= 0:
        # rounding the end point made the inextensible cable too short: no solution
        Hp, Vp, conv, it, st, res = solve(s, h, L0, q, EA)
        assert st == STATUS["UNREACHABLE"] and not conv, label
        return None
    Hx, Vx = exact_inverse(s, h, L0, q, EA, H, V)
    Hp, Vp, conv, it, st, res = solve(s, h, L0, q, EA)
    scale = residual_scale(s, h, L0, q, EA)
    assert conv, f"{label}: not converged, status {st}, {it} evaluations"
    assert st == (STATUS["OK"] if Vp > 0 else STATUS["SLACK"]), label
    assert it <= 80, label
    # backward error, in exact arithmetic: parakin's (H, V) reproduce the end point
    sp, hp = endpoint_mp(Hp, Vp, L0, q, EA)
    back = float(mp.hypot(sp - s, hp - h))
    assert back <= 1e-14 * scale, f"{label}: backward error {back / scale:.2e}"
    assert res <= 1e-12 * scale, label
    # forward error within the conditioning of the rounded problem
    T = float(mp.hypot(Hx, Vx))
    kinv = jacobian_inv_norm(Hx, Vx, L0, q, EA)
    tol = 1e-11 * T + 20 * kinv * EPS * scale
    assert abs(Hp - float(Hx)) <= tol, f"{label}: H {Hp!r} vs {float(Hx)!r} (tol {tol:.2e})"
    assert abs(Vp - float(Vx)) <= tol, f"{label}: V {Vp!r} vs {float(Vx)!r} (tol {tol:.2e})"
    if abs(Vx) > tol:
        assert (Vp > 0) == (Vx > 0), label  # drooping or not: the status is right
    return Hp, Vp, float(Hx), float(Vx), kinv * scale / T


# ---------------------------------------------------------------------------------------
# across the parameter range
# ---------------------------------------------------------------------------------------

D_DECADES = [-8, -6, -4, -3, -2, -1, 0, 1, 2, 3, 4]  # q L0/H
EA_DECADES = [0, 2, 4, 6, 8, 10, 12, None]  # EA/H (None: inextensible)
SLOPES = [(-0.5, 0.7), (-1.0, -2.0), (0.0, 3.0)]  # V/H = -t d + r: hanging ↔ taut, up or down


@pytest.mark.parametrize("ld", D_DECADES)
@pytest.mark.parametrize("lea", EA_DECADES)
def test_round_trip_across_twelve_decades(ld, lea):
    H = 250.0
    L0 = 3.7
    d = 10.0**ld
    q = d * H / L0
    EA = np.inf if lea is None else H * 10.0**lea
    for t, r in SLOPES:
        t = -t if t < 0 else t
        V = (-d * t + r) * H
        check_against_oracle(H, V, L0, q, EA, label=f"d=1e{ld} EA/H=1e{lea} t={t} r={r}")


def test_random_round_trips_seeded():
    seed = np.random.SeedSequence().entropy if THOROUGH else 20240612
    rng = np.random.default_rng(seed)
    n = 400 if THOROUGH else 60
    for k in range(n):
        d = 10 ** rng.uniform(-8, 4)
        ea_h = np.inf if rng.random() < 0.15 else 10 ** rng.uniform(0, 12)
        H = 10 ** rng.uniform(-2, 7)
        L0 = 10 ** rng.uniform(-2, 3)
        V = (-d * rng.random() + rng.uniform(-3, 3)) * H
        check_against_oracle(H, V, L0, d * H / L0, ea_h * H, label=f"seed {seed} case {k}")


def test_taut_limit_sag_to_zero():
    """Sag → 0 at fixed geometry: the answer follows the oracle all the way; with finite
    EA the tension stays finite and tends to the straight elastic bar."""
    L0, EA = 10.0, 1e6
    for ld in range(-1, -10, -1):
        d = 10.0**ld
        H = 5e3
        q = d * H / L0
        V = 0.5 * H - q * L0 / 2
        out = check_against_oracle(H, V, L0, q, EA, label=f"d=1e{ld}")
        assert out is not None
    # the q → 0 limit is the straight elastic bar T = EA (c/L0 − 1)
    s, h = 9.0, -4.5
    c = np.hypot(s, h)
    L0 = 0.999 * c
    T = EA * (c - L0) / L0
    for q in [1e-3, 1e-6, 1e-9, 0.0]:
        Hp, Vp, conv, _, st, _ = solve(s, h, L0, q, EA)
        assert conv and st == STATUS["OK"]
        assert abs(Hp - T * s / c) <= 1e-9 * T + 2 * q * L0
        assert abs(Vp - (-T * h / c - q * L0 / 2)) <= 1e-9 * T + 2 * q * L0


def test_inextensible_taut_limit_matches_closed_form():
    """EA = ∞, L0 → chord: compare with the exact catenary H = q s/(2u),
    sinh(u)/u = √(L0² − h²)/s, solved in mpmath for the double inputs."""
    s, h, q = 40.0, -30.0, 61.6
    c = 50.0
    for rel in [1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-14]:
        L0 = c * (1 + rel)
        eps = (mp.mpf(L0) ** 2 - mp.mpf(h) ** 2) / mp.mpf(s) ** 2
        u = mp.findroot(lambda x: mp.sinh(x) / x - mp.sqrt(eps), mp.sqrt(6 * (mp.sqrt(eps) - 1)))
        H_ref = q * s / (2 * u)
        Hp, Vp, conv, _, st, _ = solve(s, h, L0, q, np.inf)
        assert conv and st == STATUS["OK"]
        assert abs(Hp - float(H_ref)) <= 1e-12 * float(H_ref) * max(1.0, 1e-16 / rel * 1e2), (rel, Hp, H_ref)


# ---------------------------------------------------------------------------------------
# the cases of the report
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("tension", [10.0, 20.0, 40.0, 80.0])
@pytest.mark.parametrize("EA", [2e3, 3e4, 1e6, np.inf])
@pytest.mark.parametrize("angle", [0.0, 30.0, -45.0, 80.0])
def test_light_indoor_cable(tension, EA, angle):
    """A 2.6 m cable of 0.023 kg/m at tens of newtons (small indoor cable robots)."""
    q = 0.023 * G
    L0 = 2.6
    th = np.radians(angle)
    H = tension * np.cos(th)
    V = tension * np.sin(th)
    if H <= 0:
        pytest.skip("vertical")
    out = check_against_oracle(H, V, L0, q, EA, label=f"T={tension} EA={EA} angle={angle}")
    if out is not None:
        Hp, Vp, Hx, Vx, cond = out
        # these are well-posed: a few digits are never lost
        assert abs(Hp - Hx) <= 1e-9 * tension and abs(Vp - Vx) <= 1e-9 * tension


@pytest.mark.parametrize("EA", [1e8, 1e9, 1e10, np.inf])
@pytest.mark.parametrize("tension", [2e5, 1e6, 5e6])
def test_heavy_near_taut_line(EA, tension):
    """FAST-like steel cables (6.28 kg/m, 250 m) pulled nearly straight."""
    q = 6.28 * G
    L0 = 250.0
    H = tension * np.cos(np.radians(31))
    V = tension * np.sin(np.radians(31))
    check_against_oracle(H, V, L0, q, EA, label=f"EA={EA} T={tension}")


def test_regression_case_of_the_random_proptest():
    """The case a random proptest seed found (H off by 2e-4 with converged=True before)."""
    H, vr, L0, d, lea = 1000.0, -1.8938012727598468, 1.0, 0.004373976434653048, 9.242216917184129
    check_against_oracle(H, vr * H, L0, d * H / L0, H * 10**lea, label="regression")


# ---------------------------------------------------------------------------------------
# special cases, statuses, bad input, array handling
# ---------------------------------------------------------------------------------------


def test_special_cases_and_statuses():
    # inextensible and too short: no solution
    Hp, Vp, conv, _, st, _ = solve(3.0, -4.0, 4.99, 1.0, np.inf)
    assert np.isnan(Hp) and np.isnan(Vp) and not conv and st == STATUS["UNREACHABLE"]
    # inextensible and exactly as long as the chord (3-4-5): infinite tension
    Hp, Vp, conv, _, st, _ = solve(3.0, -4.0, 5.0, 1.0, np.inf)
    assert Hp == np.inf and not conv and st == STATUS["UNREACHABLE"]
    # massless cable longer than its chord: slack, no force
    for EA in [1e5, np.inf]:
        Hp, Vp, conv, _, st, _ = solve(3.0, -4.0, 6.0, 0.0, EA)
        assert (Hp, Vp, conv, st) == (0.0, 0.0, True, STATUS["SLACK"])
    # massless elastic bar stretched: T = EA (c/L0 − 1) exactly (3-4-5 triangle)
    Hp, Vp, conv, _, st, _ = solve(3.0, -4.0, 4.0, 0.0, 1e4)
    T = 1e4 * (5.0 - 4.0) / 4.0
    assert conv and st == STATUS["OK"]
    assert abs(Hp - T * 3 / 5) <= 1e-12 * T and abs(Vp - T * 4 / 5) <= 1e-12 * T
    # a drooping cable (lowest point beyond the far end, V ≤ 0) is reported as SLACK
    Hp, Vp, conv, _, st, _ = solve(10.0, 0.0, 12.0, 5.0, 1e6)
    assert conv and Vp < 0 and st == STATUS["SLACK"]


@pytest.mark.parametrize(
    "args",
    [
        (0.0, -1.0, 2.0, 1.0, 1e5),
        (-1.0, -1.0, 2.0, 1.0, 1e5),
        (np.nan, -1.0, 2.0, 1.0, 1e5),
        (1.0, np.inf, 2.0, 1.0, 1e5),
        (1.0, -1.0, 0.0, 1.0, 1e5),
        (1.0, -1.0, -2.0, 1.0, 1e5),
        (1.0, -1.0, np.inf, 1.0, 1e5),
        (1.0, -1.0, 2.0, -1.0, 1e5),
        (1.0, -1.0, 2.0, np.inf, 1e5),
        (1.0, -1.0, 2.0, 1.0, 0.0),
        (1.0, -1.0, 2.0, 1.0, -1e5),
        (1.0, -1.0, 2.0, 1.0, np.nan),
        (1.5e308, 1.5e308, 2.0, 1.0, 1e5),
    ],
)
def test_invalid_input_is_a_status(args):
    Hp, Vp, conv, it, st, res = solve(*args)
    assert np.isnan(Hp) and np.isnan(Vp) and not conv and st == STATUS["INVALID_INPUT"]


def test_hostile_magnitudes_never_claim_a_bad_answer():
    """Inputs over the whole double range: every row ends within the evaluation cap, and
    converged/OK/SLACK is never attached to a non-finite or inaccurate answer."""
    seed = np.random.SeedSequence().entropy if THOROUGH else 7
    rng = np.random.default_rng(seed)
    n = 200_000 if THOROUGH else 20_000
    e = lambda w: 10.0 ** rng.uniform(-w, w, n)  # noqa: E731
    w = np.where(rng.random(n) < 0.5, 300.0, 12.0)
    s, L0, q, EA = e(w), e(w), e(w), e(w)
    h = np.where(rng.random(n) < 0.5, -1, 1) * e(w)
    EA = np.where(rng.random(n) < 0.1, np.inf, EA)
    H, V, conv, it, st, res = _core.elastic_catenary_solve(s, h, L0, q, EA, max_iter=200)
    good = (st == STATUS["OK"]) | (st == STATUS["SLACK"])
    assert np.array_equal(good, conv), f"seed {seed}"
    assert np.all(np.isfinite(H[conv]) & np.isfinite(V[conv]) & (H[conv] >= 0)), f"seed {seed}"
    assert np.all(it <= 200)
    assert np.all(np.isin(st, [STATUS[k] for k in ("OK", "SLACK", "NOT_CONVERGED", "UNREACHABLE", "INVALID_INPUT")]))
    # where the magnitudes are moderate (12 decades) almost every problem that has a
    # solution converges (UNREACHABLE: inextensible and shorter than the chord)
    moderate = (w == 12.0) & (st != STATUS["UNREACHABLE"])
    assert conv[moderate].mean() > 0.999, f"seed {seed}: {conv[moderate].mean()}"
    # the converged ones satisfy the end-point equations (check a sample in mpmath)
    idx = np.flatnonzero(conv & (H > 0) & (w == 12.0))[:40]
    for i in idx:
        sp, hp = endpoint_mp(H[i], V[i], L0[i], q[i], EA[i])
        scale = residual_scale(s[i], h[i], L0[i], q[i], EA[i])
        assert float(mp.hypot(sp - s[i], hp - h[i])) <= 1e-12 * scale, (seed, i)


def test_broadcasting_and_shapes():
    q = 0.023 * G
    H, V, conv, it, st, res = _core.elastic_catenary_solve(2.5, -0.3, 2.6, q, 1e5)
    assert H.shape == V.shape == conv.shape == st.shape == ()
    assert conv.dtype == bool and st.dtype == np.uint8 and it.dtype == np.uint32
    s = np.linspace(2.0, 2.7, 6).reshape(2, 3)
    EA = np.array([[1e4], [np.inf]])
    H2, V2, conv2, *_ = _core.elastic_catenary_solve(s, -0.3, 2.6, q, EA)
    assert H2.shape == (2, 3)
    for i in range(2):
        for j in range(3):
            h1 = solve(s[i, j], -0.3, 2.6, q, EA[i, 0])
            assert h1[0] == H2[i, j] or (np.isnan(h1[0]) and np.isnan(H2[i, j]))
    # non-contiguous input, integer input
    sv = np.ones((4, 6))[:, ::2] * 2.5
    assert _core.elastic_catenary_solve(sv, -0.3, 2.6, q, 1e5)[0].shape == (4, 3)
    assert bool(_core.elastic_catenary_solve(3, -4, 4, 0, 10000)[2])
    # serial and parallel are bitwise identical
    big = np.linspace(2.0, 2.7, 3000)
    a = _core.elastic_catenary_solve(big, -0.3, 2.6, q, 1e5, threads=1)
    b = _core.elastic_catenary_solve(big, -0.3, 2.6, q, 1e5, threads=2)
    for x, y in zip(a, b):
        assert np.array_equal(x, y, equal_nan=True)


def test_bad_arguments_raise_typed_errors():
    from parakin.errors import InputError

    with pytest.raises(InputError, match="broadcast"):
        _core.elastic_catenary_solve([1.0, 2.0], [1.0, 2.0, 3.0], 1.0, 1.0, 1.0)
    with pytest.raises(InputError, match="real"):
        _core.elastic_catenary_solve("x", 1.0, 1.0, 1.0, 1.0)
    with pytest.raises(InputError, match="real"):
        _core.elastic_catenary_solve(1j, 1.0, 1.0, 1.0, 1.0)
    with pytest.raises(InputError, match="tol"):
        _core.elastic_catenary_solve(1.0, 1.0, 1.0, 1.0, 1.0, tol=0.0)
    with pytest.raises(InputError, match="tol"):
        _core.elastic_catenary_solve(1.0, 1.0, 1.0, 1.0, 1.0, tol=np.nan)
    with pytest.raises(InputError, match="max_iter"):
        _core.elastic_catenary_solve(1.0, 1.0, 1.0, 1.0, 1.0, max_iter=0)


def test_iteration_cap_is_reported():
    q = 6.28 * G
    H, V, conv, it, st, res = _core.elastic_catenary_solve(100.0, -60.0, 150.0, q, 1e9, max_iter=1)
    assert int(it) <= 1 and not bool(conv) and int(st) == STATUS["NOT_CONVERGED"]


def test_public_wrapper_pk_statics_elastic_catenary_solve():
    """``pk.statics.elastic_catenary_solve(s, h, L0, q, EA)`` (CONVENTIONS name): the
    mpmath end point of a known (H, V) comes back, scalars for scalars, arrays for arrays."""
    import parakin as pk

    H0, V0, L0, q, EA = 50.0, 3.0, 2.6, 0.023 * G, 2.0e5
    s, h = (float(x) for x in endpoint_mp(H0, V0, L0, q, EA))
    r = pk.statics.elastic_catenary_solve(s, h, L0, q, EA)
    assert isinstance(r.H, float) and isinstance(r.converged, bool) and r.status == 0
    assert r.H == pytest.approx(H0, rel=1e-7) and r.V == pytest.approx(V0, rel=1e-6, abs=1e-6)
    rb = pk.statics.elastic_catenary_solve(np.array([s, s]), np.array([h, h]), L0, q, [EA, np.inf])
    assert rb.H.shape == (2,) and rb.converged[0] and rb.H[0] == pytest.approx(H0, rel=1e-7)
    with pytest.raises(pk.errors.InputError):
        pk.statics.elastic_catenary_solve(s, h, L0, q, EA, max_iter=0)
