"""The paper modules (``parakin.papers``): the reproduction entries computed with the public
parakin API.

1. Regression against the print: every entry marked "reproduced" whose published value is
   numeric matches its computed value to the printed digits (half a unit of the last
   printed digit, or the entry's own ``tolerance``); every numeric "not-reproducible" entry
   really differs from the print by more than that.
2. Cross-check against the numpy oracles: the oracle modules map each entry's ``item`` text
   to their own computation of it (``VALUES``; the printed values and the reasons live only
   here, in ``parakin.papers``). Every product entry has an oracle value, and every numeric
   leaf of the product's computed value agrees with the oracle's to
   ``|product - oracle| <= ATOL + RTOL |oracle|`` (RTOL = 1e-6, ATOL = 1e-9); booleans,
   strings and None must be equal.
3. The helpers the report needs agree with their oracle counterparts, and nothing under
   ``parakin/papers`` imports the oracles.
"""

import ast
import importlib
import math
import pkgutil
from pathlib import Path

import numpy as np
import pytest

import parakin as pk
from parakin import papers
from parakin.papers import h4_chapter, su2001

try:  # the oracles live in tests/reference (importable as ``reference``) or, before the move, in the package
    import reference as _oracle_pkg
except ImportError:  # pragma: no cover - depends on the layout
    from parakin import reference as _oracle_pkg


def _oracle(name):
    return importlib.import_module(f"{_oracle_pkg.__name__}.{name}")


def _oracle_values():
    out = {}
    for info in sorted(pkgutil.iter_modules(_oracle_pkg.__path__), key=lambda i: i.name):
        for item, fn in getattr(_oracle(info.name), "VALUES", {}).items():
            assert item not in out, f"two oracles compute {item!r}"
            out[item] = fn()
    return out


ENTRIES = papers.collect()
ORACLE = _oracle_values()

RTOL = 1e-6
ATOL = 1e-9


# --------------------------------------------------------------------------------------
# 1. regression against the printed digits
# --------------------------------------------------------------------------------------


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


def _id(e):
    return f"{e['module']}:{e['item'][:50]}"


def test_entries_are_well_formed():
    assert {e["module"] for e in ENTRIES} == {"su2001", "h4_chapter"}
    for e in ENTRIES:
        assert e["source"] in ("Su2001", "H4chapter"), e["item"]
        assert e["status"] in papers.STATUSES, e["item"]
        assert e["reason"].strip(), e["item"]
        assert not e.get("error"), (e["item"], e["computed_value"])
    items = [e["item"] for e in ENTRIES]
    assert len(items) == len(set(items)), "item texts must be unique (they identify an entry)"
    # one paper per module
    assert {e["source"] for e in ENTRIES if e["module"] == "su2001"} == {"Su2001"}
    assert {e["source"] for e in ENTRIES if e["module"] == "h4_chapter"} == {"H4chapter"}


def test_entry_lookup():
    e = papers.entry(ENTRIES[0]["item"])
    assert e["item"] == ENTRIES[0]["item"] and callable(e["computed"])
    with pytest.raises(KeyError):
        papers.entry("no such item")


def test_collect_records_errors_instead_of_raising(monkeypatch):
    def boom():
        raise RuntimeError("no such thing")

    monkeypatch.setattr(su2001, "REPRODUCTIONS", [dict(su2001.REPRODUCTIONS[0], computed=boom)])
    monkeypatch.setattr(h4_chapter, "REPRODUCTIONS", [])
    (e,) = papers.collect()
    assert e["error"] is True
    assert e["computed_value"] == "error: RuntimeError: no such thing"
    assert e["module"] == "su2001"


def test_there_are_numeric_checks_in_both_papers():
    assert {e["source"] for e in REPRODUCED} == {"Su2001", "H4chapter"}
    assert len(REPRODUCED) >= 20


@pytest.mark.parametrize("e", REPRODUCED, ids=_id)
def test_reproduced_entries_match_the_print(e):
    p, c = _numeric(e)
    assert np.all(_within(e, p, c)), (e["item"], p, c)


@pytest.mark.parametrize("e", NOT_REPRO, ids=_id)
def test_not_reproducible_entries_really_differ(e):
    p, c = _numeric(e)
    assert not np.all(_within(e, p, c)), (e["item"], p, c)
    assert math.isfinite(float(np.max(np.abs(p - c))))


# --------------------------------------------------------------------------------------
# 2. cross-check with the oracles' own computed values
# --------------------------------------------------------------------------------------


def _mismatches(p, o, path="value"):
    """Leaves of two computed values that differ beyond the stated tolerance."""
    if isinstance(o, dict):
        if not isinstance(p, dict) or p.keys() != o.keys():
            return [f"{path}: keys {sorted(p) if isinstance(p, dict) else type(p)} != {sorted(o)}"]
        return [m for k in o for m in _mismatches(p[k], o[k], f"{path}[{k!r}]")]
    if o is None or isinstance(o, str):
        return [] if (type(p) is type(o) and p == o) else [f"{path}: {p!r} != {o!r}"]
    if isinstance(o, (bool, np.bool_)):
        return [] if (isinstance(p, (bool, np.bool_)) and bool(p) == bool(o)) else [f"{path}: {p!r} != {o!r}"]
    try:
        pa, oa = np.asarray(p, dtype=float), np.asarray(o, dtype=float)
    except (TypeError, ValueError):
        return [f"{path}: not numeric: {p!r} vs {o!r}"]
    if pa.shape != oa.shape:
        return [f"{path}: shape {pa.shape} != {oa.shape}"]
    bad = ~(np.abs(pa - oa) <= ATOL + RTOL * np.abs(oa))
    bad &= ~(np.isnan(pa) & np.isnan(oa))
    if np.any(bad):
        return [f"{path}: product {pa[bad].tolist()} vs oracle {oa[bad].tolist()}"]
    return []


def test_the_comparison_can_fail():
    assert _mismatches({"a": [1.0, 2.0], "b": True, "c": "3b"}, {"a": [1.0, 2.0], "b": True, "c": "3b"}) == []
    assert _mismatches(1.0 + 2e-6, 1.0)  # beyond RTOL
    assert _mismatches(1e-8, 0.0)  # beyond ATOL
    assert _mismatches([1.0, 2.0], [1.0, 2.0, 3.0])
    assert _mismatches({"a": 1.0}, {"b": 1.0})
    assert _mismatches(False, True) and _mismatches("3c", "3b") and _mismatches(0.0, None)
    assert _mismatches(np.float64(1.0), True)


def test_every_oracle_entry_is_carried_over():
    assert ORACLE, "the oracle modules no longer compute the reproduction items"
    assert sorted(e["item"] for e in ENTRIES) == sorted(ORACLE)


@pytest.mark.parametrize("e", ENTRIES, ids=_id)
def test_computed_value_matches_the_oracle(e):
    assert _mismatches(e["computed_value"], ORACLE[e["item"]]) == []


# --------------------------------------------------------------------------------------
# 3. helpers and import hygiene
# --------------------------------------------------------------------------------------


def test_printed_constants_match_the_oracles():
    np.testing.assert_array_equal(su2001.EMAX_PRINTED, _oracle("accuracy").SU2001_EMAX_PRINTED)
    np.testing.assert_array_equal(su2001.EMAX_SI, _oracle("accuracy").SU2001_EMAX_SI)
    assert (su2001.DL, su2001.DP) == (_oracle("accuracy").SU2001_DL, _oracle("accuracy").SU2001_DP)
    lines = _oracle("h4_lines")
    np.testing.assert_array_equal(h4_chapter.ARCHITECTURE_AXIS_PRINTED, lines.CHAPTER_ARCHITECTURE_AXIS)
    np.testing.assert_array_equal(h4_chapter.CONSTRAINT_AXIS_PRINTED, lines.CHAPTER_CONSTRAINT_AXIS)


def test_workspace_grid_matches_the_oracle():
    g = su2001.fast_2001_workspace_grid()
    assert g.shape == (2025, 6)
    np.testing.assert_array_equal(g, _oracle("catenary").fast_2001_workspace_grid())
    small = su2001.fast_2001_workspace_grid(xy=(0.0, 1.0), z=(-150.0,), angles=(0.0,))
    np.testing.assert_array_equal(small[:, :2], [[0, 0], [0, 1], [1, 0], [1, 1]])


def test_workspace_box_encloses_the_trajectory():
    lo, hi = su2001.fast_workspace_box("tracking")
    P = pk.fast_2001_trajectory(np.linspace(0.0, su2001.T_END, 101))
    assert np.all(P >= lo - 1e-12) and np.all(P <= hi + 1e-12)
    np.testing.assert_allclose(lo, [0.0, -2.0, -151.0, -0.15, -0.15, 0.0], atol=1e-12)
    with pytest.raises(ValueError):
        su2001.fast_workspace_box("everything")


def test_worst_case_lower_bounds():
    cr = pk.CableRobot.fast_2001()
    poses = pk.fast_2001_trajectory(np.linspace(0.0, 200.0, 5))
    spec, uni = su2001.worst_case_lower_bounds(cr, poses)
    ospec, ouni = _oracle("accuracy").worst_case_lower_bounds(cr.base, cr.platform, poses)
    np.testing.assert_allclose(spec, ospec, rtol=1e-12)
    np.testing.assert_allclose(uni, ouni, rtol=1e-15)
    np.testing.assert_allclose(uni, [0.1, 0.1, 0.1, 0.1 / 3, 0.1 / 3, 0.1 / 3], rtol=1e-12)
    # they bound the product's actual worst case from length errors from below
    worst = cr.accuracy_bound(poses, dl=su2001.DL, dp=0.0).from_lengths
    assert np.all(worst >= spec * (1 - 1e-12)) and np.all(spec >= uni * (1 - 1e-12))


def test_eq39_expansion_and_as_extracted_signs_match_the_oracle():
    cs = _oracle("cable_singularity")
    cr = pk.CableRobot.fast_2001()
    poses = pk.fast_2001_trajectory(np.linspace(0.0, 200.0, 7))
    np.testing.assert_allclose(su2001.eq39_expansion(cr, poses), cs.det_j2_eq39(cr.base, cr.platform, poses),
                               rtol=1e-10)
    # Eq. 39 = l_1...l_6 det J (the product's Rust det_j2)
    np.testing.assert_allclose(su2001.eq39_expansion(cr, poses), cr.det_j2(poses), rtol=1e-10)
    pose = pk.fast_2001_trajectory(100.0)
    ref = cs.lsm_system(cr.base, cr.platform, pose, signs="as-extracted").J2
    np.testing.assert_allclose(su2001.lsm_as_extracted(cr, pose), ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())


def test_chapter_acceleration_matrix_matches_the_oracle():
    hm = _oracle("h4_motion")
    h4 = pk.H4.chapter_example()
    for pose in (h4_chapter.ORIGIN_POSE, h4_chapter.EQ33_POSE):
        ref = hm.chapter_acceleration_matrix(h4.h, h4.d, h4.rail_origins, h4.rail_dirs, h4.rod_lengths, pose)
        np.testing.assert_allclose(h4_chapter.chapter_acceleration_matrix(h4, pose), ref, rtol=1e-12, atol=1e-12)


def _imports(path):
    tree = ast.parse(Path(path).read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = ("." * node.level) + (node.module or "")
            yield base
            yield from (f"{base}.{a.name}" for a in node.names)


def test_papers_do_not_import_the_oracles():
    files = sorted(Path(papers.__file__).parent.glob("*.py"))
    assert len(files) >= 3
    for f in files:
        for name in _imports(f):
            assert "reference" not in name.split("."), (f.name, name)
