"""The scalar fast path of the single-call wrappers (``threads=None``, one pose / q /
polynomial as a float64 array, list or tuple → ``_core.*_one``) gives bit for bit what the
batched path gives (forced here with ``threads=1``), and bad input raises the same
exception (type and message) on both. The batched path is the oracle of these tests; its
values are checked against the references elsewhere (test_kinematics, test_h4_fk,
test_roots)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import parakin as pk
import parakin._core as _core
from parakin.errors import InputError, NonFiniteError, ShapeError, SingularityError, UnreachablePoseError

CR = pk.CableRobot.fast_2001()
H4 = pk.H4.chapter_example()


def same(a, b):
    """Bitwise equality of two results (arrays: dtype, shape and bytes; tuples/lists and
    dataclasses field by field; scalars: type and value, NaN equal to NaN)."""
    if dataclasses.is_dataclass(a):
        assert type(a) is type(b)
        for f in dataclasses.fields(a):
            same(getattr(a, f.name), getattr(b, f.name))
        return
    if isinstance(a, (tuple, list)):
        assert type(a) is type(b) and len(a) == len(b)
        for x, y in zip(a, b):
            same(x, y)
        return
    if isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray)
        assert a.dtype == b.dtype and a.shape == b.shape
        assert a.tobytes() == b.tobytes()
        return
    assert type(a) is type(b), (a, b)
    assert a == b or (a != a and b != b)


def raised(fn):
    try:
        fn()
    except Exception as exc:  # noqa: BLE001
        return type(exc), str(exc)
    return None


CABLE_CALLS = {
    "ik": lambda x, **kw: CR.ik(x, **kw),
    "ik_full": lambda x, **kw: CR.ik_full(x, **kw),
    "jacobian": lambda x, **kw: CR.jacobian(x, **kw),
    "ik_jacobian": lambda x, **kw: CR.ik_jacobian(x, **kw),
}
H4_POSE_CALLS = {
    "ik": lambda x, **kw: H4.ik(x, **kw),
    "ik_minus": lambda x, **kw: H4.ik(x, -1, **kw),
    "ik_full": lambda x, **kw: H4.ik_full(x, **kw),
    "inverse_jacobian": lambda x, **kw: H4.inverse_jacobian(x, **kw),
    "jacobian": lambda x, **kw: H4.jacobian(x, **kw),
}


def cable_poses():
    rng = np.random.default_rng(11)
    P = rng.uniform([-50, -50, -200, -0.3, -0.3, -0.3], [50, 50, -100, 0.3, 0.3, 0.3], (25, 6))
    return [P[i] for i in range(len(P))]


def h4_poses():
    rng = np.random.default_rng(12)
    P = np.c_[rng.uniform(-10, 10, (25, 2)), rng.uniform(-50, -25, 25), rng.uniform(-1, 1, 25)]
    return [P[i] for i in range(len(P))]


@pytest.mark.parametrize("name", sorted(CABLE_CALLS))
def test_cable_fast_path_is_bitwise_the_batched_path(name):
    f = CABLE_CALLS[name]
    for p in cable_poses():
        for x in (p, p.tolist(), tuple(p.tolist()), p[::-1].copy()[::-1]):  # array, list, tuple, strided view
            same(f(x), f(p, threads=1))


@pytest.mark.parametrize("name", sorted(H4_POSE_CALLS))
def test_h4_fast_path_is_bitwise_the_batched_path(name):
    f = H4_POSE_CALLS[name]
    n = 0
    for p in h4_poses():
        ref = raised(lambda: f(p, threads=1))
        if ref is not None:  # an unreachable / singular pose: the same exception on both
            assert raised(lambda: f(p)) == ref
            continue
        n += 1
        for x in (p, p.tolist(), tuple(p.tolist())):
            same(f(x), f(p, threads=1))
    assert n >= 10


def test_h4_fk_fast_path_is_bitwise_the_batched_path():
    qs = [H4.ik(p) for p in h4_poses() if raised(lambda: H4.ik(p)) is None]
    qs.append(np.array([500.0, -500.0, 500.0, -500.0]))  # unreachable: status, no exception
    assert len(qs) >= 10
    for q in qs:
        ref = H4.fk(q, threads=1)
        for x in (q, q.tolist(), tuple(q.tolist())):
            same(H4.fk(x), ref)
            same(pk.h4.fk.fk(H4, x), ref)
    assert H4.fk(qs[-1]).status == pk.Status.UNREACHABLE and H4.fk(qs[-1]).reason


def test_roots_fast_path_is_bitwise_the_batched_path():
    rng = np.random.default_rng(13)
    cases = [rng.standard_normal(17) for _ in range(20)]
    cases += [np.array([0.0, 0.0, 1.0, -3.0, 2.0]), np.array([2.0]), np.array([1.0, -2.0, 1.0]),
              np.poly([1.0, 1.0 + 1e-9, -2.0]), np.array([1.0, 0.0, 0.0])]
    for c in cases:
        for x in (c, c.tolist(), tuple(c.tolist())):
            same(pk.roots(x), pk.roots(c, threads=1))
            same(pk.roots_full(x), pk.roots_full(c, threads=1))


BAD_POSES_6 = [np.zeros(5), [0.0] * 7, np.zeros(()), np.float64(1.0), 3.0, "abcdef", ["a"] * 6, [1j] * 6,
               [0.0, 0.0, np.nan, 0.0, 0.0, 0.0], np.array([0.0, 0.0, -100.0, np.inf, 0.0, 0.0]), [10**400] * 6,
               np.zeros((6, 1)), [[0.0] * 6], [np.array([1.0])] * 6, np.zeros(6, dtype=complex), None, {}]


@pytest.mark.parametrize("name", sorted(CABLE_CALLS))
def test_cable_bad_input_raises_the_same_on_both_paths(name):
    f = CABLE_CALLS[name]
    for x in BAD_POSES_6:
        fast, ref = raised(lambda: f(x)), raised(lambda: f(x, threads=1))
        assert fast == ref, (x, fast, ref)
        if ref is None:  # accepted by the batched path (a 2-D input): batched-shaped result on both
            same(f(x), f(x, threads=1))
    for x in (np.zeros(5), [0.0] * 7, np.zeros(()), np.zeros((6, 1))):
        with pytest.raises(ShapeError):
            f(x)
    for x in ("abcdef", ["a"] * 6, [1j] * 6, np.zeros(6, dtype=complex), [10**400] * 6):
        with pytest.raises(InputError):
            f(x)
    with pytest.raises(NonFiniteError):
        f([0.0, 0.0, np.nan, 0.0, 0.0, 0.0])


def test_cable_other_inputs_the_batched_path_accepts_give_the_same_answer():
    """Inputs the fast path refuses but numpy converts (int arrays, numeric strings, numpy
    scalars of other types, (1, 6) batches) come back as the batched path gives them."""
    home = [0.0, 0.0, -150.0, 0.0, 0.0, 0.0]
    for x in (np.array([0, 0, -150, 0, 0, 0]), [str(v) for v in home], [np.float32(v) for v in home],
              [0, 0, -150, 0, 0, 0], [True, False, -150.0, 0.0, 0.0, 0.0], np.array([home]), [home]):
        for f in CABLE_CALLS.values():
            same(f(x), f(x, threads=1))
    one = CR.ik(np.array([home]))
    assert one.shape == (1, 6)  # a (1, 6) input stays batched-shaped
    assert CR.jacobian([home]).shape == (1, 6, 6)


def test_cable_singular_pose_raises_the_same_on_both_paths():
    # the platform anchor of cable 1 placed on its base anchor: zero length, direction undefined
    a, b = CR.base[0], CR.platform[0]
    p = np.r_[a - b, 0.0, 0.0, 0.0]
    for f in CABLE_CALLS.values():
        fast, ref = raised(lambda: f(p)), raised(lambda: f(p, threads=1))
        assert fast == ref and fast[0] is SingularityError
    assert _core.cable_lengths_one(CR._model, p)[1] == pk.Status.SINGULAR


def test_h4_bad_input_raises_the_same_on_both_paths():
    bad = [np.zeros(3), [0.0] * 5, np.zeros(()), "abcd", ["a"] * 4, [0.0, 0.0, np.nan, 0.0], np.zeros((4, 1)),
           [[0.0, 0.0, -42.0, 0.0]], np.array([[0.0, 0.0, -42.0, 0.0]]), [1e6, 0.0, -42.0, 0.0], None]
    for f in [*H4_POSE_CALLS.values(), lambda x, **kw: H4.fk(x, **kw)]:
        for x in bad:
            fast, ref = raised(lambda: f(x)), raised(lambda: f(x, threads=1))
            assert fast == ref, (x, fast, ref)
            if ref is None:
                same(f(x), f(x, threads=1))
    for f in H4_POSE_CALLS.values():
        with pytest.raises(UnreachablePoseError):
            f([1e6, 0.0, -42.0, 0.0])  # the nacelle far from every rail
    assert H4.ik(np.array([[0.0, 0.0, -42.0, 0.0]])).shape == (1, 4)
    # branch forms other than an int ±1 take the batched path and agree
    p = np.array([5.0, -5.0, -30.0, np.pi / 6])
    for br in (1.0, np.int64(1), True, [1, 1, 1, 1], (-1, -1, -1, -1)):
        same(H4.ik(p, br), H4.ik(p, br, threads=1))
    for br in (2, 0, "x", [1, 1, 1]):
        assert raised(lambda: H4.ik(p, br)) == raised(lambda: H4.ik(p, br, threads=1)) != None  # noqa: E711


def test_roots_bad_input_raises_the_same_on_both_paths():
    bad = [[], np.zeros(0), np.zeros(()), 3.0, "abc", ["a", "b"], [1.0, np.nan], [1.0] * 34, np.zeros((17, 1)),
           np.zeros((1, 17)), [[1.0, 2.0]], [1j, 1.0], np.array([1.0, 2.0], dtype=complex), None]
    for f in (pk.roots, pk.roots_full):
        for x in bad:
            fast, ref = raised(lambda: f(x)), raised(lambda: f(x, threads=1))
            assert fast == ref, (x, fast, ref)
            if ref is None:
                same(f(x), f(x, threads=1))
    assert pk.roots(np.ones((17, 1))).shape == (17, 0)  # a batch of constants stays a batch
    with pytest.raises(NonFiniteError):
        pk.roots([1.0, np.nan])
