"""Regression suite of the reproduction report: every entry marked "reproduced" whose
published value is numeric must match the computed value to the printed digits (half a unit
of the last printed digit, or the entry's own ``tolerance``); "not-reproducible" entries
must really differ from the print by more than that."""

import math

import numpy as np
import pytest

from parakin.reproduce import collect

ENTRIES = collect()


def _half_unit(x: float) -> float:
    """Half a unit of the last printed digit of ``x`` (as the paper prints it)."""
    if x == 0:
        return 5e-5
    s = repr(float(x))
    if "e" in s:
        mant, exp = s.split("e")
        d = len(mant.split(".")[1]) if "." in mant else 0
        return 0.5 * 10.0 ** (int(exp) - d)
    whole, frac = s.split(".")
    frac = frac.rstrip("0")
    if frac:
        return 0.5 * 10.0 ** (-len(frac))
    tz = len(whole) - len(whole.rstrip("0"))  # e.g. 196000 printed as 1.96e5
    return 0.5 * 10.0 ** tz


def _numeric(e):
    try:
        p = np.asarray(e["published"], dtype=float)
        c = np.asarray(e["computed_value"], dtype=float)
    except (TypeError, ValueError):
        return None
    if p.shape != c.shape or not np.all(np.isfinite(p)):
        return None
    if e.get("compare") == "direction":
        p = p / np.linalg.norm(p, axis=-1, keepdims=True)
        c = c / np.linalg.norm(c, axis=-1, keepdims=True)
    return p, c


def _within(e, p, c):
    tol = e.get("tolerance")
    if tol is not None:
        t = np.full(p.shape, float(tol))
    elif e.get("compare") == "direction":
        t = np.full(p.shape, 5e-4)
    else:
        t = np.vectorize(_half_unit)(p)
    return np.abs(p - c) <= t * (1 + 1e-9) + 1e-12


REPRODUCED = [e for e in ENTRIES if e["status"] == "reproduced" and _numeric(e) is not None]
NOT_REPRO = [e for e in ENTRIES if e["status"] == "not-reproducible" and _numeric(e) is not None
             and e.get("tolerance") is None]


def test_there_are_numeric_checks_in_both_papers():
    assert {e["source"] for e in REPRODUCED} == {"Su2001", "H4chapter"}
    assert len(REPRODUCED) >= 20


@pytest.mark.parametrize("e", REPRODUCED, ids=lambda e: f"{e['module']}:{e['item'][:50]}")
def test_reproduced_entries_match_the_print(e):
    p, c = _numeric(e)
    assert np.all(_within(e, p, c)), (e["item"], p, c)


@pytest.mark.parametrize("e", NOT_REPRO, ids=lambda e: f"{e['module']}:{e['item'][:50]}")
def test_not_reproducible_entries_really_differ(e):
    p, c = _numeric(e)
    assert not np.all(_within(e, p, c)), (e["item"], p, c)
    assert math.isfinite(float(np.max(np.abs(p - c))))
