"""The native row driver seen from Python: validated ``threads=``, memory checked before
allocating, Ctrl-C honoured within a fraction of a second keeping the finished rows,
typed outputs, and the single-pose entry points (independent numpy oracles)."""

import _thread
import os
import threading
import time

import numpy as np
import pytest

from parakin import _core
from parakin.errors import InputError

NOT_EVALUATED = 255


@pytest.fixture(scope="module")
def fast():
    return _core.CableModel.fast_2001()


def fast_poses(n, seed=0):
    rng = np.random.default_rng(seed)
    P = np.empty((n, 6))
    P[:, 0:2] = rng.uniform(-40, 40, (n, 2))
    P[:, 2] = rng.uniform(-170, -130, n)
    P[:, 3:] = rng.uniform(-0.2, 0.2, (n, 3))
    return P


def numpy_lengths(model, P):
    """Straight cable lengths |p + R b_i − a_i| with R = Rz(α) Ry(β) Rx(γ) (numpy)."""
    a, b = model.base, model.platform
    ca, sa = np.cos(P[:, 3]), np.sin(P[:, 3])
    cb, sb = np.cos(P[:, 4]), np.sin(P[:, 4])
    cg, sg = np.cos(P[:, 5]), np.sin(P[:, 5])
    R = np.empty((len(P), 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 0, 2] = ca * cb, ca * sb * sg - sa * cg, ca * sb * cg + sa * sg
    R[:, 1, 0], R[:, 1, 1], R[:, 1, 2] = sa * cb, sa * sb * sg + ca * cg, sa * sb * cg - ca * sg
    R[:, 2, 0], R[:, 2, 1], R[:, 2, 2] = -sb, cb * sg, cb * cg
    v = P[:, None, :3] + np.einsum("nij,mj->nmi", R, b) - a[None]
    return np.linalg.norm(v, axis=2)


# --------------------------------------------------------------------------- threads

@pytest.mark.parametrize("bad", [-1, 2**40, 2**64, 10**30, 1.5, 2.0, float("nan"), float("inf"), "x", None, True, [2]])
def test_bad_thread_counts_are_input_errors_naming_threads(fast, bad):
    with pytest.raises(InputError, match="threads"):
        _core.cable_lengths(fast, fast_poses(3), threads=bad)


def test_thread_counts_accepted_and_results_identical(fast):
    P = fast_poses(3000)
    ref = _core.cable_lengths(fast, P, threads=1)
    cap = 4 * (os.cpu_count() or 1)
    for t in [0, 2, np.int64(3), cap]:
        got = _core.cable_lengths(fast, P, threads=t)
        assert np.array_equal(got[0], ref[0]) and np.array_equal(got[1], ref[1])
    with pytest.raises(InputError, match="threads"):
        _core.cable_lengths(fast, P, threads=cap + 1)


def test_many_thread_counts_do_not_grow_os_threads(fast):
    """Each distinct count used to cache a pool forever (8..39 gave 754 OS threads)."""
    P = fast_poses(600)

    def os_threads():
        return len(os.listdir("/proc/self/task")) if os.path.isdir("/proc/self/task") else threading.active_count()

    _core.cable_lengths(fast, P, threads=0)
    before = os_threads()
    for t in range(1, 4 * (os.cpu_count() or 1) + 1):
        _core.cable_lengths(fast, P, threads=t)
    assert os_threads() <= before


# --------------------------------------------------------------------------- memory

def test_output_memory_is_checked_before_allocating():
    """A 1.6e13-pose grid chunk needs far more than any machine: a clear MemoryError
    naming the size, raised at once (no allocation attempted, no abort)."""
    h4 = _core.H4Model.chapter_example()
    axes = [np.linspace(-1, 1, 2000)] * 4
    t0 = time.perf_counter()
    with pytest.raises(MemoryError, match=r"TiB|PiB"):
        _core.scan_chunk(h4, ["det_inv", "cond"], 0, 2000**4, base=np.array([0.0, 0.0, -42.0, 0.0]),
                         coords=[0, 1, 2, 3], axes=axes)
    assert time.perf_counter() - t0 < 5.0


def test_reversed_range_is_an_input_error():
    h4 = _core.H4Model.chapter_example()
    with pytest.raises(InputError, match="reversed"):
        _core.scan_chunk(h4, ["det_inv"], 5, 2, poses=np.zeros((10, 4)))


# --------------------------------------------------------------------------- Ctrl-C

def interrupt_after(seconds):
    t = threading.Timer(seconds, _thread.interrupt_main)
    t.start()
    return t


@pytest.mark.parametrize("threads", [1, 2])
def test_ctrl_c_stops_a_long_call_quickly_and_keeps_finished_rows(fast, threads):
    # ≈ 1.5 µs per pose cold on two threads (2026-12): 4e5 poses take ≈ 0.6 s there,
    # six times the timer (2e5 poses against 0.3 s once raced: the call had finished and
    # the interrupt hit the timer's join instead)
    P = fast_poses(400_000, seed=1)
    timer = interrupt_after(0.1)
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt) as info:
        _core.catenary_statics(fast, P, threads=threads)
        timer.join()
    elapsed = time.perf_counter() - t0
    timer.join()
    assert elapsed < 0.1 + 2.0, elapsed  # stops well within 0.5 s of the signal, with margin for load
    assert hasattr(info.value, "partial"), "the call finished before the interrupt: give it more poses"
    d = info.value.partial
    k = info.value.rows_evaluated
    assert 0 < k < len(P)
    # the partial holds the evaluated prefix: every array cut to its first k rows, none of
    # them "not evaluated"
    assert all(len(a) == k for a in d.values()), {n: a.shape for n, a in d.items()}
    st = d["status"]
    assert np.all(st != NOT_EVALUATED)
    # the finished rows are exactly what a fresh call gives for them
    idx = np.arange(0, k, max(1, k // 300))
    ref = _core.catenary_statics(fast, np.ascontiguousarray(P[idx]), threads=1)
    for k in ["H", "V", "T_platform", "residual"]:
        np.testing.assert_array_equal(d[k][idx], ref[k])
    np.testing.assert_array_equal(st[idx], ref["status"])


def test_ctrl_c_in_a_reduced_scan_returns_the_prefix():
    h4 = _core.H4Model.chapter_example()
    axes = [np.linspace(-30, 30, 400), np.linspace(-30, 30, 400), np.linspace(-1, 1, 400)]
    base = np.array([0.0, 0.0, -42.0, 0.0])
    n = 400**3
    timer = interrupt_after(0.3)
    with pytest.raises(KeyboardInterrupt) as info:
        _core.scan_chunk_reduce(h4, ["det_inv"], 0, n, base=base, coords=[0, 1, 3], axes=axes, threads=2)
        timer.join()
    timer.join()
    part = info.value.partial
    k = info.value.rows_evaluated
    assert 0 < k < n and part["n"] == k and part["status_counts"].sum() == k
    # the partial reduction is the reduction of the first k poses
    ref = _core.scan_chunk_reduce(h4, ["det_inv"], 0, k, base=base, coords=[0, 1, 3], axes=axes, threads=1)
    for key in ["min", "argmin", "max", "argmax", "sum", "count", "status_counts"]:
        np.testing.assert_array_equal(part[key], ref[key])


def test_short_calls_never_look_at_signals(fast):
    # nothing pending: a normal call returns normally (and no stray partial attribute)
    out = _core.cable_ik(fast, fast_poses(10))
    assert len(out) == 4 and out[3].dtype == np.uint8


# --------------------------------------------------------------------------- typed outputs

def test_typed_outputs(fast):
    h4 = _core.H4Model.chapter_example()
    q, st = _core.h4_ik(h4, np.array([[0.0, 0.0, -42.0, 0.0], [5.0, -5.0, -30.0, 0.5]]), np.ones(4))
    assert (st == 0).all()
    fk = _core.h4_fk(h4, q)
    assert fk[3].dtype == np.bool_ and fk[3].shape == (2, 16)
    assert fk[4].dtype == np.uint32 and (fk[4] >= 1).all()
    r = _core.poly_roots(np.array([[1.0, -3.0, 2.0], [np.nan, 1.0, 1.0]]))
    assert r[3].dtype == np.uint32 and list(r[3]) == [2, 0] and list(r[4]) == [0, 5]
    d = _core.catenary_statics(fast, fast_poses(5))
    assert d["converged"].dtype == np.bool_ and d["iterations"].dtype == np.uint32
    assert d["cable_status"].dtype == np.uint8 and d["status"].dtype == np.uint8


def test_typed_feasibility_dtypes_and_no_verdict_code(fast):
    P = np.vstack([fast_poses(50, seed=3), [[np.nan, 0, -150, 0, 0, 0]]])
    lo, hi = np.zeros(6), np.full(6, np.inf)
    d = _core.cable_feasibility(fast, P, None, lo, hi)
    assert d["tensions"].shape == d["unconstrained"].shape == (51, 6)
    for name in ["residual", "residual_tol", "cond", "margin"]:
        assert d[name].dtype == np.float64 and d[name].shape == (51,)
    assert d["verdict"].dtype == np.uint8 and d["method"].dtype == np.uint8
    assert d["feasible"].dtype == np.bool_ and d["exact"].dtype == np.bool_
    assert d["verdict"][-1] == 255 and d["method"][-1] == 255 and d["status"][-1] == 5
    assert np.isnan(d["residual"][-1]) and not d["feasible"][-1]
    assert (d["verdict"][:-1] < 4).all() and (d["method"][:-1] < 3).all()
    # home pose: equal tensions m g |l| / (6 · 150) (forces.md §5), an independent value
    l = np.sqrt(250**2 + 3**2 - 2 * 250 * 3 * np.cos(np.radians(40)) + 150**2)
    h = _core.cable_feasibility(fast, np.array([[0.0, 0, -150, 0, 0, 0]]), None, lo, hi)
    np.testing.assert_allclose(h["tensions"][0], 20000 * 9.80665 * l / 900, rtol=1e-12)
    assert h["exact"][0] and h["feasible"][0]


def test_batched_lengths_match_numpy(fast):
    P = fast_poses(2000, seed=5)
    L, st = _core.cable_lengths(fast, P, threads=2)
    np.testing.assert_allclose(L, numpy_lengths(fast, P), rtol=1e-13)
    assert (st == 0).all()


# --------------------------------------------------------------------------- scalar fast path

def test_single_pose_entry_points_equal_the_batch(fast):
    P = fast_poses(20, seed=7)
    L, U, Vv, st = _core.cable_ik(fast, P)
    LJ, J, _ = _core.cable_ik_jacobian(fast, P)
    Dd = _core.cable_det_j2(fast, P)
    D = np.stack([Dd["det_j2"], Dd["det_j"], Dd["prod_l"]], axis=1)
    for r in range(len(P)):
        l, u, v, s = _core.cable_ik_one(fast, P[r])
        assert s == st[r] and np.array_equal(l, L[r]) and np.array_equal(u, U[r]) and np.array_equal(v, Vv[r])
        assert np.array_equal(_core.cable_lengths_one(fast, list(P[r]))[0], L[r])  # a plain list works too
        j, s2 = _core.cable_jacobian_one(fast, P[r])
        assert s2 == st[r] and np.array_equal(j, J[r])
        l2, j2, _ = _core.cable_ik_jacobian_one(fast, P[r])
        assert np.array_equal(l2, LJ[r]) and np.array_equal(j2, J[r])
        assert np.array_equal(np.array(_core.cable_det_j2_one(fast, P[r])[:3]), D[r])
    np.testing.assert_allclose(_core.cable_lengths_one(fast, P[0])[0], numpy_lengths(fast, P[:1])[0], rtol=1e-13)


def test_single_pose_validation_is_done_in_rust(fast):
    from parakin.errors import NonFiniteError, ShapeError

    with pytest.raises(NonFiniteError) as e:
        _core.cable_ik_one(fast, [0.0, 0.0, np.nan, 0.0, 0.0, 0.0])
    assert e.value.name == "pose" and e.value.index == 2
    with pytest.raises(ShapeError):
        _core.cable_ik_one(fast, np.zeros(5))
    with pytest.raises(InputError):
        _core.cable_ik_one(fast, "abcdef")
    h4 = _core.H4Model.chapter_example()
    with pytest.raises(NonFiniteError):
        _core.h4_ik_one(h4, [0.0, 0.0, -42.0, np.inf], np.ones(4))
    with pytest.raises(NonFiniteError):
        _core.poly_roots_one([1.0, np.nan])


def test_single_h4_and_roots_entry_points_equal_the_batch():
    h4 = _core.H4Model.chapter_example()
    P = np.array([[0.0, 0.0, -42.0, 0.0], [5.0, -5.0, -30.0, np.pi / 6], [3.0, 2.0, -38.0, -0.4]])
    Q, st = _core.h4_ik(h4, P, np.ones(4))
    # chapter Eq. (33): q = [13.021, -7.488, 9.679, 15.770] at (5, -5, -30, pi/6)
    np.testing.assert_allclose(Q[1], [13.021, -7.488, 9.679, 15.770], atol=2e-3)
    JI, _ = _core.h4_jacobian(h4, P, np.ones(4), "inverse")
    fk = _core.h4_fk(h4, Q)
    for r in range(len(P)):
        q, s = _core.h4_ik_one(h4, P[r], np.ones(4))
        assert s == st[r] and np.array_equal(q, Q[r])
        assert np.array_equal(_core.h4_jacobian_one(h4, P[r], np.ones(4), "inverse")[0], JI[r])
        poses, res, br, near, k, poly, th0, s = _core.h4_fk_one(h4, Q[r])
        assert k == fk[4][r] and s == fk[7][r] and th0 == fk[6][r]
        assert np.array_equal(poses, fk[0][r, :k]) and np.array_equal(near, fk[3][r, :k])
        assert np.array_equal(br, fk[2][r, :k].astype(np.int64))
        # the single call's polynomial is the batch row's with the zero padding stripped
        row = fk[5][r]
        assert np.array_equal(poly, row[len(row) - len(poly):]) and not np.any(row[: len(row) - len(poly)])
        # the commanded pose is one of the assembly modes
        assert np.min(np.abs(poses - P[r]).max(axis=1)) < 1e-8
    c = np.poly([3.0, -1.0, 0.5, 2.0 + 1.0j, 2.0 - 1.0j]).real
    z, fl, deg, s = _core.poly_roots_one(c)
    assert deg == 5 and s == 0 and fl.dtype == np.uint8
    np.testing.assert_allclose(np.sort_complex(z), np.sort_complex(np.roots(c)), atol=1e-12)
    re, im, flb, degb, _ = _core.poly_roots(c.reshape(1, -1))
    assert np.array_equal(z, re[0] + 1j * im[0]) and np.array_equal(fl, flb[0]) and degb[0] == deg
