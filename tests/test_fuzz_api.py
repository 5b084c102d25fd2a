"""Hostile-input fuzz campaign over the public API (issue 12).

Every public entry point gets a hypothesis strategy of hostile arguments: NaN, ±inf,
1e308, 5e-324, -0.0 and other special values; wrong shapes (0-d, extra axes, empty,
huge-but-allocatable); wrong dtypes (complex, object, str, bool, int8, big-endian ...);
non-contiguous, reversed, broadcast and read-only arrays; Python objects that are not
arrays; degenerate geometry, unreachable poses, slack cables; absurd option values
(``threads=-1, 2**40, 1.5, nan, 'x'``, ``chunk_size=0``, ``tol``, ``max_iter``, ``rtol``,
``cond_max``, ``branch``, ``method``, ``model`` ...); hostile robot files.

The contract each call must meet (:func:`call`):

* it returns normally, and then every status array is uint8 with documented codes, rows
  with status OK carry finite outputs, and a single-pose answer is finite; or
* it raises a :class:`parakin.errors.ParakinError` with a non-empty message (or, where
  documented, ``KeyError`` for an unknown preset, ``FileNotFoundError`` for a missing
  file, ``OSError`` from the file writers, ``SystemExit(2)`` from the CLI's argument
  parser);
* within :data:`CALL_BUDGET` seconds (a ``SIGALRM`` guard raises inside Python code;
  elapsed time is checked after every call, so a slow native call fails too).

Anything else (TypeError, IndexError, OverflowError, ZeroDivisionError, numpy errors,
RecursionError, MemoryError, a pyo3 ``PanicException``, which is a ``BaseException``) is a
failure. Known defects that live in Rust or in modules being rewritten elsewhere are
listed in :data:`KNOWN` (matched by entry and message, counted, not failed) and each one
has a strict ``xfail`` regression test below, so that the fix makes it XPASS and the
entry is removed.

Generation: each example's first draws (robot, batch or single, which mutation ...) are
hypothesis choices, the rest come from a numpy generator seeded by hypothesis, so every
run is reproducible (derandomized in CI) at a fraction of the cost of a hypothesis draw
per value. No in-process guard can interrupt native code, so a watchdog thread ends the
process (naming the call) if a call never returns; inputs that once hung the Rust kernel
(capacity-margin weights spanning 1e308) also have a regression test in a subprocess.

Sizes: the default (CI) hypothesis profile runs 60 examples per entry point (about half
a minute of CPU); ``HYPOTHESIS_PROFILE=thorough`` (or ``PARAKIN_THOROUGH=1``) runs 2000
per entry point with random seeds, over 1e5 hostile calls, and the last test of this
module prints the totals (``PARAKIN_FUZZ_REPORT=path`` also writes them to a file).
"""

from __future__ import annotations

import contextlib
import dataclasses
import faulthandler
import functools
import io
import math
import os
import pickle
import re
import resource
import signal
import sys
import threading
import time
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, note, settings
from hypothesis import strategies as st

import parakin as pk
from parakin.io.examples import DATA as EXAMPLES_DATA
from parakin import errors as E
from parakin._validate import MAX_THREADS
from parakin.report import cli
from parakin.scans.grid import COORDS
from parakin.h4.architecture import workspace as h4_workspace

DATA = EXAMPLES_DATA  # the robot files bundled with the package
THOROUGH = os.environ.get("HYPOTHESIS_PROFILE") == "thorough" or os.environ.get("PARAKIN_THOROUGH") == "1"
#: Examples per entry point: the profile's count in CI; the thorough run scales it up to
#: reach >= 1e5 calls in total.
N_EXAMPLES = 2000 if THOROUGH else settings().max_examples
#: The thorough run draws fresh seeds (whichever of the two variables asked for it).
RANDOM_SEEDS = {"derandomize": False} if THOROUGH else {}
#: Seconds one call may take before it counts as a hang.
CALL_BUDGET = 10.0
#: Seconds a hostile robot file may take to be rejected (the slowest takes ~0.7 s on an idle
#: 2-core machine; the budget leaves room for a loaded CI machine and still catches a hang or
#: an unbounded read).
FILE_BUDGET = 6.0

# ---------------------------------------------------------------------------------------
# the contract
# ---------------------------------------------------------------------------------------


class Hang(BaseException):
    """Raised by the SIGALRM guard inside a call that exceeded its budget."""


@dataclasses.dataclass
class Stats:
    calls: int = 0
    returned: int = 0
    raised: int = 0
    known: int = 0
    failures: int = 0
    slowest: float = 0.0
    slowest_what: str = ""


STATS = Stats()
KNOWN_SEEN: dict = {}


@dataclasses.dataclass(frozen=True)
class Known:
    """A known defect: ``what`` (regex on the entry name) and ``message`` (regex on
    ``"<ExceptionType>: <message>"`` or on the contract violation) identify it."""

    id: str
    what: str
    message: str
    where: str


#: Known defects outside this branch's reach (Rust, or Python being rewritten on another
#: branch). Each has a strict-xfail regression test in this module.
KNOWN: list[Known] = [
]


class ContractViolation(AssertionError):
    pass


def _short(x, n=300):
    try:
        if isinstance(x, np.ndarray):
            s = f"ndarray(shape={x.shape}, dtype={x.dtype}, c={x.flags.c_contiguous}, w={x.flags.writeable}, " \
                f"data={np.array2string(x.ravel()[:n // 20], threshold=n // 20)})"
        else:
            s = repr(x)
    except Exception as exc:  # a hostile object's repr may itself fail
        s = f"<unrepresentable {type(x).__name__}: {exc}>"
    return s if len(s) <= n else s[:n] + "..."


def _known(what, message):
    for k in KNOWN:
        if re.search(k.what, what) and re.search(k.message, message, re.S):
            KNOWN_SEEN[k.id] = KNOWN_SEEN.get(k.id, 0) + 1
            STATS.known += 1
            note(f"known defect {k.id}: {what}: {message[:200]}")
            return True
    return False


def _violation(what, message, args=(), kw=None):
    if _known(what, message):
        return
    STATS.failures += 1
    detail = "\n  ".join([f"arg{i} = {_short(a)}" for i, a in enumerate(args)] +
                         [f"{k} = {_short(v)}" for k, v in (kw or {}).items()])
    raise ContractViolation(f"{what}: {message}\n  {detail}")


_INFLIGHT = [None]  # (start time, budget) of the call in progress
_CALLING = [None]  # (what, args, kw) of the call in progress (formatted only by the watchdog)


def _watchdog():
    """Last resort for a native call that never returns (no Python code runs in it, so
    SIGALRM cannot interrupt it): dump every thread's stack and end the process instead of
    blocking CI forever."""
    while True:
        time.sleep(1.0)
        cur = _INFLIGHT[0]
        if cur is not None and time.monotonic() - cur[0] > 6 * cur[1]:
            what, args, kw = _CALLING[0] or ("?", (), {})
            detail = "\n  ".join([f"arg{i} = {_short(a, 2000)}" for i, a in enumerate(args)] +
                                 [f"{k} = {_short(v, 2000)}" for k, v in kw.items()])
            sys.stderr.write(f"\nfuzz watchdog: {what} has not returned for {6 * cur[1]:.0f} s\n  {detail}\n")
            faulthandler.dump_traceback(all_threads=True)
            os._exit(70)


threading.Thread(target=_watchdog, name="fuzz-watchdog", daemon=True).start()


@contextlib.contextmanager
def _alarm(seconds):
    def handler(signum, frame):
        raise Hang(f"call exceeded {seconds} s")

    old = signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    _INFLIGHT[0] = (time.monotonic(), seconds)
    try:
        yield
    finally:
        _INFLIGHT[0] = None
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def call(what, fn, *args, allow=(), check=None, budget=CALL_BUDGET, **kw):
    """Call ``fn(*args, **kw)`` under the contract (see the module docstring).

    ``allow``: further documented exception types. ``check(out)``: contract checks of a
    normal return (raise :class:`ContractViolation` through :func:`_violation`). Returns
    ``("ok", out)``, ``("error", exc)`` or ``("known", exc)``."""
    STATS.calls += 1
    _CALLING[0] = (what, args, kw)
    t0 = time.monotonic()
    try:
        with _alarm(budget):
            try:
                out = fn(*args, **kw)
            except Hang:
                raise
            except E.ParakinError as exc:
                res = ("error", exc)
            except allow as exc:  # noqa: B030 (a tuple of types)
                res = ("error", exc)
            except (KeyboardInterrupt, ContractViolation):
                raise
            except BaseException as exc:  # PanicException is a BaseException
                res = ("bad", exc)
            else:
                res = ("ok", out)
    except Hang:
        _violation(what, f"HANG: no return within {budget} s", args, kw)
        return ("known", None)
    dt = time.monotonic() - t0
    if dt > STATS.slowest:
        STATS.slowest, STATS.slowest_what = dt, what
    if dt > budget:
        _violation(what, f"HANG: took {dt:.1f} s (budget {budget} s)", args, kw)
    kind, val = res
    if kind == "bad":
        _violation(what, f"{type(val).__module__}.{type(val).__name__}: {val}", args, kw)
        return ("known", val)
    if kind == "error":
        STATS.raised += 1
        if isinstance(val, E.ParakinError) and not str(val).strip():
            _violation(what, f"{type(val).__name__} with an empty message", args, kw)
        return res
    STATS.returned += 1
    if check is not None:
        try:
            check(val)
        except ContractViolation:
            raise
        except AssertionError as exc:
            _violation(what, f"contract: {exc}", args, kw)
            return ("known", val)
        except Exception as exc:  # the check itself must not crash on a legal output
            _violation(what, f"output not inspectable: {type(exc).__name__}: {exc}", args, kw)
            return ("known", val)
    return res


# --- output checks ----------------------------------------------------------------------

STATUS_CODES = set(range(8))


def _is_num(a):
    return isinstance(a, np.ndarray) and a.dtype.kind in "fc"


def _fields(out):
    """Name -> value of a result object (dataclass, tuple, dict)."""
    if dataclasses.is_dataclass(out) and not isinstance(out, type):
        return {f.name: getattr(out, f.name) for f in dataclasses.fields(out)}
    if isinstance(out, dict):
        return dict(out)
    if isinstance(out, (tuple, list)):
        return {f"[{i}]": v for i, v in enumerate(out)}
    return {"value": out}


def check_status_array(st, codes=STATUS_CODES, name="status"):
    assert isinstance(st, np.ndarray), f"{name} is {type(st).__name__}, not an array"
    assert st.dtype == np.uint8, f"{name} dtype {st.dtype}, expected uint8"
    bad = set(np.unique(st).tolist()) - set(codes)
    assert not bad, f"{name} holds undocumented codes {sorted(bad)}"


def check_finite(name, a):
    """A single answer: every float is finite."""
    if isinstance(a, (float, np.floating, complex, np.complexfloating)):
        assert np.isfinite(a), f"{name} = {a} in a normal single-pose answer"
    elif _is_num(np.asarray(a)) and isinstance(a, np.ndarray):
        bad = ~np.isfinite(a)
        assert not bad.any(), f"{name}: non-finite value(s) {a[bad][:4]} in a normal single-pose answer"


def check_result(out, *, single, allow=(), status_name="status", codes=STATUS_CODES, nan_ok=False):
    """Generic result check. ``single``: the call got one pose (no per-row status: every
    float finite, except fields in ``allow``). Batched with a status: status uint8 in
    ``codes``; rows with status OK finite (except ``allow``). Batched without a status
    (``nan_ok``): NaN allowed (undefined rows), infinities not."""
    f = _fields(out)
    stv = f.get(status_name)
    if single:
        if stv is not None and not isinstance(stv, np.ndarray):
            assert int(stv) in codes, f"status {stv} not a documented code"
            if int(stv) != 0:
                return
        for k, v in f.items():
            if k not in allow and k != status_name:
                check_finite(k, v)
        return
    if isinstance(stv, np.ndarray):
        check_status_array(stv, codes, status_name)
        n = stv.shape[0]
        ok = stv.reshape(n, -1)[:, 0] == 0 if stv.ndim > 1 else stv == 0
        for k, v in f.items():
            if k in allow or k == status_name or not _is_num(v) or v.ndim == 0 or v.shape[0] != n:
                continue
            bad = ~np.isfinite(v[ok])
            if bad.any():
                rows = np.flatnonzero(ok)[np.flatnonzero(bad.reshape(bad.shape[0], -1).any(axis=1))]
                raise AssertionError(f"{k}: non-finite output on row(s) {rows[:5].tolist()} with status OK "
                                     f"(values {v[rows[0]].ravel()[:6]})")
        return
    if nan_ok:
        for k, v in f.items():
            if k not in allow and _is_num(v):
                assert not np.isinf(v).any(), f"{k}: infinite output in a batch without a status"


def checker(**kw):
    return lambda out: check_result(out, **kw)


# ---------------------------------------------------------------------------------------
# hostile values
# ---------------------------------------------------------------------------------------

SPECIAL = [math.nan, math.inf, -math.inf, 1e308, -1e308, 1.7976931348623157e308, 5e-324, -5e-324, -0.0, 0.0,
           1e-300, 1e300, 1e155, -1e155, 2.2250738585072014e-308, 1e16, 1e-16, 1.0, -1.0]


class _Weird:
    """An object numpy can only hold as dtype=object."""

    def __repr__(self):
        return "<Weird>"


HOSTILE_SCALARS = [math.nan, math.inf, -math.inf, -1, -1.0, 0, 0.0, -0.0, 5e-324, 1e-300, 1e300, 1e308, 2**31,
                   2**40, 2**63, 2**64, 10**400, 1.5, True, False, None, "x", "", "1", "nan", 1j, complex(1, 0),
                   [1.0], [[1.0]], (), np.array([1.0, 2.0]), np.float64(math.nan), np.int64(-1),
                   np.uint64(2**64 - 1), np.float32(1.5), np.bool_(True), Decimal("1.5"), Decimal("NaN"),
                   Fraction(1, 3), b"1", _Weird(), {"a": 1}, {1, 2}, slice(1), Ellipsis]
HOSTILE_STRINGS = ["", " ", "x", "NEWTON", "newton ", "None", "\x00", "é", "a" * 10000, None, 1, 1.0, b"newton",
                   ["newton"], math.nan, True, _Weird()]
THREADS_VALID = [None, 0, 1, 2, np.int64(2), 2.0, MAX_THREADS]
THREADS_HOSTILE = [-1, -2**40, 2**40, 2**64, MAX_THREADS + 1, 1.5, math.nan, math.inf, "x", "2", True, None, [2],
                   np.float64(math.nan), 1j, Decimal("2"), Fraction(5, 2), _Weird()]


@functools.lru_cache(maxsize=None)
def _ints(lo, hi):
    """Cached integer strategies (building a strategy per draw costs more than the call)."""
    return st.integers(lo, hi)


class D:
    """Convenience wrapper around hypothesis' ``data`` (every draw is hypothesis-seeded:
    the numpy generator's seed is drawn too, so runs are reproducible)."""

    #: The first draws of an example go through hypothesis (the top-level decisions, which
    #: it then explores and shrinks); later ones through the seeded numpy generator, since a
    #: hypothesis draw costs ~0.5 ms, far more than most calls under test.
    HYPOTHESIS_DRAWS = 10

    def __init__(self, data):
        self.data = data
        self.n = 0
        self.rng = np.random.default_rng(data.draw(_ints(0, 2**32 - 1)))

    def int(self, lo, hi):
        self.n += 1
        if self.n <= self.HYPOTHESIS_DRAWS:
            return self.data.draw(_ints(lo, hi))
        return int(self.rng.integers(lo, hi, endpoint=True))

    def choice(self, seq, label=None):
        seq = seq if isinstance(seq, (list, tuple)) else list(seq)
        return seq[self.int(0, len(seq) - 1)]

    def flag(self, p=0.5):
        return self.int(0, 999) < int(1000 * p)

    def opt(self, valid, hostile=HOSTILE_SCALARS, p=0.2, label=None):
        """A valid option value (one of ``valid``) most of the time, a hostile one with
        probability ``p``."""
        if self.flag(p):
            return self.choice(hostile, label)
        return self.choice(valid, label)

    def threads(self, p=0.25):
        return self.opt(THREADS_VALID, THREADS_HOSTILE, p, "threads")

    def text(self, valid, p=0.2):
        return self.opt(valid, HOSTILE_STRINGS, p)


def _noise(d, shape, scale):
    s = d.choice([0.0, 1e-12, 1e-3, 0.1, 1.0, 10.0, 1e3, 1e6]) * scale
    return d.rng.standard_normal(shape) * s


def inject(d, a, p=0.35):
    """Replace some entries of float array ``a`` by special values."""
    a = np.array(a, dtype=float, copy=True)
    if a.size and d.flag(p):
        k = d.int(1, min(a.size, 4))
        for _ in range(k):
            a.flat[d.int(0, a.size - 1)] = d.choice(SPECIAL)
    return a


def mutate(d, a, p=0.3, huge=True):
    """A structural mutation of a numeric array: shape, dtype, layout or Python type."""
    if not d.flag(p):
        return a
    kind = d.choice(["shape", "dtype", "layout", "layout", "py"])
    a = np.asarray(a, dtype=float)
    if kind == "shape":
        opts = ["0d", "drop", "add", "newaxis", "lastaxis", "empty0", "emptylast", "stack", "transpose"]
        if huge:
            opts += ["huge"]
        m = d.choice(opts)
        flat = a.ravel()
        if m == "0d":
            return np.float64(flat[0] if flat.size else 1.0)
        if m == "drop":
            return flat[:-1] if flat.size else flat
        if m == "add":
            return np.append(flat, 1.0)
        if m == "newaxis":
            return a[None]
        if m == "lastaxis":
            return a[..., None]
        if m == "empty0":
            return np.zeros((0,) + a.shape[1:])
        if m == "emptylast":
            return np.zeros(a.shape[:-1] + (0,)) if a.ndim else np.zeros(0)
        if m == "stack":
            return np.stack([a, a, a])
        if m == "transpose":
            return a.T
        return np.zeros((1, 1 << 20)) if d.flag() else np.zeros(1 << 20)
    if kind == "dtype":
        m = d.choice(["complex", "complexi", "object", "objnone", "str", "bool", "int8", "uint64", "float16",
                      "float32", ">f8", "longdouble", "datetime", "void"])
        with np.errstate(all="ignore"):
            if m == "complex":
                return a.astype(complex)
            if m == "complexi":
                return a + 1j
            if m == "object":
                return a.astype(object)
            if m == "objnone":
                o = a.astype(object)
                if o.size:
                    o.flat[0] = None
                return o
            if m == "str":
                return a.astype(str)
            if m == "bool":
                return a.astype(bool)
            if m == "int8":
                return np.nan_to_num(a).astype(np.int8)
            if m == "uint64":
                return np.nan_to_num(np.abs(a)).astype(np.uint64)
            if m == "float16":
                return a.astype(np.float16)
            if m == "float32":
                return a.astype(np.float32)
            if m == ">f8":
                return a.astype(">f8")
            if m == "longdouble":
                return a.astype(np.longdouble)
            if m == "datetime":
                return np.zeros(a.shape, dtype="M8[s]")
            return np.zeros(a.shape, dtype="V8")
    if kind == "layout":
        m = d.choice(["strided", "fortran", "reversed", "readonly", "broadcast", "readonly_strided"])
        if a.ndim == 0:
            return a
        if m in ("strided", "readonly_strided"):
            big = np.zeros(a.shape[:-1] + (2 * a.shape[-1],))
            big[..., ::2] = a
            v = big[..., ::2]
            if m == "readonly_strided":
                v.setflags(write=False)
            return v
        if m == "fortran":
            return np.asfortranarray(a)
        if m == "reversed":
            return np.ascontiguousarray(a[::-1])[::-1]
        if m == "readonly":
            b = a.copy()
            b.setflags(write=False)
            return b
        return np.broadcast_to(a[:1] if a.ndim > 1 and a.shape[0] else a, a.shape) if a.size else a
    m = d.choice(["list", "liststr", "ragged", "none", "str", "dict", "set", "bytes", "decimal", "fraction",
                  "generator", "masked", "matrix", "tuple"])
    if m == "list":
        return a.tolist()
    if m == "liststr":
        lst = a.ravel().tolist()
        if lst:
            lst[0] = "1.0x"
        return lst
    if m == "ragged":
        return [[1.0, 2.0], [3.0]]
    if m == "none":
        return None
    if m == "str":
        return "0 0 0 0 0 0"
    if m == "dict":
        return {"x": 1.0}
    if m == "set":
        return {1.0, 2.0}
    if m == "bytes":
        return a.tobytes()
    if m == "decimal":
        return [Decimal(repr(float(x))) for x in a.ravel()]
    if m == "fraction":
        return [Fraction(1, 3)] * a.size
    if m == "generator":
        return (float(x) for x in a.ravel())
    if m == "masked":
        return np.ma.masked_array(a, mask=np.zeros(a.shape, bool) | (a.size > 0))
    if m == "matrix":
        try:
            return np.asmatrix(np.atleast_2d(a))
        except ValueError:  # numpy.matrix holds 2-D data only
            return a.tolist()
    return tuple(a.ravel().tolist())


def hostile(d, a, *, p_inject=0.35, p_mutate=0.3, huge=True):
    """``a`` (a valid float array) with special values injected and/or a structural
    mutation."""
    return mutate(d, inject(d, a, p_inject), p_mutate, huge)


# ---------------------------------------------------------------------------------------
# robots and poses
# ---------------------------------------------------------------------------------------

FAST = pk.CableRobot.fast_2001()
IPA = pk.load_robot(DATA / "caspr" / "IPAnema_2")
FAST_EA = pk.CableRobot(FAST.base, FAST.platform, FAST.mass, cable_mass=FAST.cable_mass, ea=2.0e9, f_min=0.0,
                        f_max=5.0e6, name="FAST elastic", home=FAST.home)
H4C = pk.H4.chapter_example()
H4S = pk.H4.symmetric()
CABLES = [FAST, IPA, FAST_EA]
H4S_ = [H4C, H4S]


def scale(robot):
    """Typical length of a robot's workspace [its length unit]."""
    pts = robot.base if robot.kind == "cable" else robot.rail_origins
    with np.errstate(all="ignore"):
        s = float(np.nanmax(np.ptp(np.asarray(pts, dtype=float), axis=0))) / 5.0
    return s if math.isfinite(s) and s > 0 else 1.0


def cable_special_poses(robot):
    """Degenerate poses: a cable of zero length, the platform above/at the anchors, far away,
    gimbal lock, huge angles."""
    a, b = robot.base, robot.platform
    h = robot.home
    zero = np.array([*(a[0] - b[0]), 0.0, 0.0, 0.0])
    top = a[:, 2].max()
    return [h, zero, np.array([h[0], h[1], top + 10.0, 0, 0, 0]), np.array([h[0], h[1], top, 0, 0, 0]),
            np.array([1e6, 0, 0, 0, 0, 0]), np.array([*h[:3], 0, math.pi / 2, 0]), np.array([*h[:3], 1e10, 0, 0]),
            np.array([*h[:3], math.pi, math.pi, math.pi]), np.array([1e155, 0, 0, 0, 0, 0]),
            np.array([0, 0, 0, 0, 5e-324, 0]), np.array([*h[:2], -1e6, 0, 0, 0])]


def h4_special_poses(robot):
    h = robot.home
    return [h, np.array([1000.0, 0, -42, 0]), np.array([0.0, 0, 0, 0]), np.array([0, 0, -42, math.pi / 2]),
            np.array([0, 0, 1e6, 0]), np.array([-9.6, -9.4, 0, -1.508]), np.array([0, 0, -42, 1e10]),
            np.array([5, -5, -30, math.pi / 6]), np.array([0, 0, -1e-300, 0])]


def pose_array(d, robot, *, batch=None, realistic=None):
    """A (k,) or (N, k) float pose array near ``robot.home`` with special poses mixed in."""
    k = 6 if robot.kind == "cable" else 4
    specials = cable_special_poses(robot) if robot.kind == "cable" else h4_special_poses(robot)
    batch = d.flag(0.55) if batch is None else batch
    n = d.choice([0, 1, 2, 3, 5, 8]) if batch else 1
    sc = scale(robot)
    P = np.tile(robot.home, (n, 1)).astype(float)
    if n:
        amp = np.r_[np.full(3, sc), np.full(k - 3, 0.3)]
        P = P + d.rng.standard_normal((n, k)) * amp * d.choice([0.0, 1e-9, 0.01, 0.1, 0.5, 2.0, 100.0])
        for i in range(n):
            if d.flag(0.25):
                P[i] = d.choice(specials)
    return P if batch else P[0]


def poses(d, robot, **kw):
    """Hostile pose argument."""
    return hostile(d, pose_array(d, robot, **kw))


def wrench(d, n=None):
    w = np.array([0.0, 0.0, -FAST.weight, 0.0, 0.0, 0.0]) * d.choice([1.0, 0.0, -1.0, 1e-3, 1e3])
    if n and d.flag(0.3):
        w = np.tile(w, (n, 1)) + d.rng.standard_normal((n, 6))
    return hostile(d, w)


def bounds_arg(d, robot):
    m = robot.n_cables
    lo = d.choice([0.0, 1.0, -1.0, 1e3, np.zeros(m), np.full(m, 10.0)])
    hi = d.choice([1e6, 5e6, math.inf, 1e308, np.full(m, 2e6), 0.0, 200.0])
    if d.flag(0.3):
        return d.choice([None, (lo,), (lo, hi, 1), "x", 5.0, (math.nan, 1.0), (1.0, 0.0), (hostile(d, np.full(m, 1.0)),
                                                                                        hostile(d, np.full(m, 9e6)))])
    return d.choice([None, (lo, hi)])


def n_rows(P):
    a = np.asarray(P) if isinstance(P, np.ndarray) else None
    return a.shape[0] if a is not None and a.ndim == 2 else None


def is_single(P, k):
    """Whether a (possibly hostile) argument was accepted as one pose."""
    try:
        a = np.asarray(P, dtype=float)
    except Exception:
        return False
    return a.shape == (k,)


# ---------------------------------------------------------------------------------------
# the table of entry points
# ---------------------------------------------------------------------------------------

ENTRIES: dict = {}


def entry(name, examples=1.0):
    """Register ``fn(d)`` as the fuzz driver of entry point ``name``; ``examples`` scales
    the number of hypothesis examples (slow entry points run fewer)."""

    def deco(fn):
        ENTRIES[name] = (fn, examples)
        return fn

    return deco


def _cable(d, six=False):
    return d.choice([FAST, FAST_EA] if six else CABLES, label="robot")


def _h4(d):
    return d.choice(H4S_, label="robot")


def _rows(arrays, status, **kw):
    """Check a tuple-style batched answer: ``arrays`` by name with their ``status``."""
    check_result(dict(arrays, status=status), single=False, **kw)


def _maybe_status(out, names, single, return_status, nan_ok=True):
    """Check ``out`` of a method with ``return_status``: ``(a, b, ..., status)`` or ``(a, b, ...)``
    (or a bare array for one name)."""
    vals = list(out) if isinstance(out, tuple) else [out]
    if single:
        for n, v in zip(names, vals):
            check_finite(n, v)
        if return_status:
            assert int(vals[-1]) in STATUS_CODES
        return
    if return_status:
        _rows(dict(zip(names, vals[:-1])), vals[-1])
    elif nan_ok:
        check_result(dict(zip(names, vals)), single=False, nan_ok=True)


# --- CableRobot: kinematics -------------------------------------------------------------

@entry("CableRobot.ik")
def _(d):
    r = _cable(d)
    P = poses(d, r)
    call("CableRobot.ik", r.ik, P, threads=d.threads(), check=checker(single=is_single(P, 6), nan_ok=True))


@entry("CableRobot.ik_full")
def _(d):
    r = _cable(d)
    P = poses(d, r)
    call("CableRobot.ik_full", r.ik_full, P, threads=d.threads(), check=checker(single=is_single(P, 6)))


@entry("CableRobot.ik_jacobian")
def _(d):
    r = _cable(d)
    P = poses(d, r)
    rs = d.opt([False, True], [None, 1, "yes", np.array([1, 2])], 0.1)
    single = is_single(P, 6)
    call("CableRobot.ik_jacobian", r.ik_jacobian, P, threads=d.threads(), return_status=rs,
         check=lambda o: _maybe_status(o, ["lengths", "J"], single, bool(rs) if isinstance(rs, bool) else rs))


@entry("CableRobot.jacobian")
def _(d):
    r = _cable(d)
    P = poses(d, r)
    rs = d.choice([False, True])
    single = is_single(P, 6)
    call("CableRobot.jacobian", r.jacobian, P, threads=d.threads(), return_status=rs,
         check=lambda o: _maybe_status(o, ["J"], single, rs))


# --- CableRobot: sagging cables -----------------------------------------------------------

def _check_statics(out, single):
    """Statics contract: status codes documented; a converged or OK answer is finite
    (``sag`` is NaN for the elastic model by definition)."""
    allow = ("sag",) if out.model == "elastic" else ()
    f = _fields(out)
    if single:
        assert int(out.status) in STATUS_CODES
        if out.converged or int(out.status) == 0:
            for k, v in f.items():
                if k not in allow:
                    check_finite(k, v)
        return
    check_status_array(out.status)
    conv = np.asarray(out.converged, bool)
    st_ok = np.asarray(out.status) == 0
    for k, v in f.items():
        if k in allow or not _is_num(v) or v.ndim == 0:
            continue
        if not v.size:
            continue
        bad = ~np.isfinite(v.reshape(v.shape[0], -1)).all(axis=1)
        assert not np.any(bad & st_ok), f"{k}: non-finite output on row(s) {np.flatnonzero(bad & st_ok)[:4]} " \
                                        f"with status OK"
        assert not np.any(bad & conv), f"{k}: non-finite output on row(s) {np.flatnonzero(bad & conv)[:4]} " \
                                       f"reported converged (status {np.asarray(out.status)[bad & conv][:4]})"


MODELS = [None, "catenary", "elastic", "straight"]


@entry("CableRobot.catenary_statics", 0.7)
def _(d):
    r = _cable(d)
    P = poses(d, r)
    kw = dict(model=d.text(MODELS), method=d.text(["newton", "paper"]),
              warm_start=d.opt([False, True], [None, 1, "x", np.array([1.0, 2.0])], 0.1),
              tol=d.opt([1e-12, 1e-8, 1e-3]), max_iter=d.opt([100, 1, 3, 1000]), threads=d.threads())
    single = is_single(P, 6)
    call("CableRobot.catenary_statics", r.catenary_statics, P, check=lambda o: _check_statics(o, single), **kw)


@entry("CableRobot.fk_equilibria", 0.3)
def _(d):
    r = _cable(d)
    m = r.n_cables
    L = d.opt([np.full(m, 400.0), np.full(m, 5.0)], [np.ones(m), np.full(m, np.nan), np.zeros(3), -np.ones(m)], 0.3)
    lo = d.opt([r.home - 1.0], [np.full(6, np.nan), r.home + 2.0, np.zeros(2)], 0.2)
    hi = r.home + 1.0
    call("CableRobot.fk_equilibria", r.fk_equilibria, L, lo, hi, model=d.text(["catenary", "elastic"]),
         n_starts=d.opt([2, 3], [0, -1, 1.5, 10**9], 0.2), max_iter=d.opt([20, 5], [0, -3], 0.2),
         threads=d.threads(), check=lambda o: check_status_array(np.atleast_1d(o.status)))


@entry("CableRobot.approximation_error", 0.5)
def _(d):
    r = _cable(d)
    P = poses(d, r)

    def chk(o):
        check_status_array(o.status)
        _check_statics(o.statics, False)
        assert np.isnan(o.max) or np.isfinite(o.max), f"max = {o.max}"

    call("CableRobot.approximation_error", r.approximation_error, P, model=d.text(MODELS),
         method=d.text(["newton", "paper"]), warm_start=d.choice([True, False]), threads=d.threads(), check=chk)


@entry("CableRobot.cable_curves", 0.5)
def _(d):
    r = _cable(d)
    P = poses(d, r, batch=d.flag(0.2))
    call("CableRobot.cable_curves", r.cable_curves, P, n=d.opt([2, 3, 101]), model=d.text(MODELS),
         method=d.text(["newton", "paper"]), check=lambda o: check_finite("points", o))


# --- CableRobot: sag-aware sensitivity and stiffness metrics ------------------------------

def _l0_arg(d, r, P):
    if d.flag(0.6):
        return None
    try:
        L = r.catenary_statics(np.asarray(P, dtype=float), model="catenary").unstretched if r.n_cables == 6 else None
    except Exception:
        L = None
    if L is None:
        L = np.asarray(r.ik(r.home)) * 1.001
    return hostile(d, np.asarray(L, dtype=float))


@entry("CableRobot.sensitivity", 0.5)
def _(d):
    r = _cable(d)
    P = poses(d, r)
    call("CableRobot.sensitivity", r.sensitivity, P, d.text(MODELS), unstretched=_l0_arg(d, r, P), full=True,
         threads=d.threads(), check=checker(single=is_single(P, 6)))


@entry("CableRobot.sag_metrics", 0.5)
def _(d):
    r = _cable(d)
    P = poses(d, r)
    call("CableRobot.sag_metrics", r.sag_metrics, P, d.text(MODELS), unstretched=_l0_arg(d, r, P),
         threads=d.threads(), check=checker(single=is_single(P, 6)))


@entry("CableRobot.singularities", 0.5)
def _(d):
    r = _cable(d)
    P = poses(d, r)
    call("CableRobot.singularities", r.singularities, P, d.text(["straight", "catenary", "elastic"]),
         sigma_tol=d.opt([1e-9, 0.0, 1.0]), threads=d.threads(), check=checker(single=is_single(P, 6)))


# --- CableRobot: forces -------------------------------------------------------------------

@entry("CableRobot.force_feasibility")
def _(d):
    r = _cable(d)
    P = poses(d, r)
    n = n_rows(P)
    allow = () if r.n_cables == 6 else ("margin",)
    call("CableRobot.force_feasibility", r.force_feasibility, P, d.choice([None, None, wrench(d, n)]),
         bounds_arg(d, r), rtol=d.opt([1e-9, 1e-3, 1e-15]), cond_max=d.opt([1e10, 1.0, math.inf, 1e300]),
         threads=d.threads(), check=checker(single=is_single(P, 6), allow=allow))


def _traj_callable(d):
    kind = d.choice(["fast", "nan", "shape", "scalar"])
    if kind == "fast":
        return pk.fast_2001_trajectory
    if kind == "nan":
        return lambda t: np.full((np.size(t), 6), np.nan)
    if kind == "shape":
        return lambda t: np.zeros((np.size(t), 5))
    return lambda t: 1.0


@entry("CableRobot.feasibility_along", 0.5)
def _(d):
    r = _cable(d)
    if d.flag(0.4):
        P = _traj_callable(d)
        times = d.choice([None, np.linspace(0, 200, 11), hostile(d, np.linspace(0, 10, 5)), [], "x"])
    else:
        P = poses(d, r, batch=True)
        k = n_rows(P) or 1
        times = d.choice([None, np.arange(float(k)), hostile(d, np.arange(float(k))), np.arange(k + 1.0)])
    call("CableRobot.feasibility_along", r.feasibility_along, P, times, d.choice([None, wrench(d)]),
         bounds_arg(d, r), threads=d.threads())


@entry("CableRobot.tension_distribution", 0.5)
def _(d):
    r = d.choice([IPA, IPA, FAST_EA, FAST])
    P = poses(d, r)
    call("CableRobot.tension_distribution", r.tension_distribution, P, d.choice([None, None, wrench(d, n_rows(P))]),
         d.text(["auto", "closed-form", "improved", "exact", "qp", "lp-sum", "lp-max"]), bounds_arg(d, r),
         fallback=d.text(["exact", "lp-sum", "lp-max", None]), threads=d.threads())


def _box(d):
    w = np.array([50.0, 50.0, 50.0, 5.0, 5.0, 5.0]) * d.choice([1.0, 0.0, 1e3, 1e-3])
    c = np.array([0, 0, -IPA.weight, 0, 0, 0])
    lo, hi = c - w, c + w
    if d.flag(0.15):
        lo, hi = hi, lo
    return hostile(d, lo), hostile(d, hi)


def _weights(d):
    """Wrench weights, from uniformly tiny or huge (1e±100, 1e308: the margin scales with
    them) to a metric spanning 1e308 (refused; it once hung the Rust kernel)."""
    if d.flag(0.6):
        return None
    w = np.ones(6) * d.choice([1.0, 1e-3, 1e3, 0.0, 1e100, 1e-100, 1e308])
    if d.flag(0.4):
        w[d.int(0, 5)] = d.choice([math.nan, math.inf, -math.inf, -1.0, 0.0, 5e-324, 1e-300, -0.0, 1e308])
    return mutate(d, w, 0.2)


@entry("CableRobot.capacity_margin")
def _(d):
    r = d.choice([IPA, IPA, FAST_EA, FAST])
    P = poses(d, r)
    lo, hi = _box(d)
    rs = d.choice([False, True])
    single = is_single(P, 6)
    call("CableRobot.capacity_margin", r.capacity_margin, P, lo, hi, bounds_arg(d, r),
         weights=_weights(d), threads=d.threads(), return_status=rs,
         check=lambda o: _maybe_status(o, ["margin"], single, rs))


@entry("CableRobot.capacity_margin(cables)", 0.5)
def _(d):
    r = d.choice([IPA, FAST_EA, FAST])
    P = poses(d, r)
    lo, hi = _box(d)
    rs = d.choice([False, True])
    single = is_single(P, 6)
    call("CableRobot.capacity_margin(cables)", r.capacity_margin, P, lo, hi, bounds_arg(d, r),
         weights=_weights(d), cables=d.text(["catenary", "elastic", "straight", "sag"]),
         max_iter=d.opt([200, 1, 0, 10**9]), threads=d.threads(), return_status=rs,
         check=lambda o: _maybe_status(o, ["margin"], single, rs))


@entry("CableRobot.tension_distribution(cables)", 0.3)
def _(d):
    r = d.choice([IPA, FAST_EA, FAST])
    P = poses(d, r)
    call("CableRobot.tension_distribution(cables)", r.tension_distribution, P,
         d.choice([None, None, wrench(d, n_rows(P))]), d.text(["auto", "exact", "lp-sum", "closed-form"]),
         bounds_arg(d, r), cables=d.text(["catenary", "elastic"]), max_iter=d.opt([200, 1, -1]),
         threads=d.threads())


@entry("CableRobot.force_feasibility(cables)", 0.5)
def _(d):
    r = _cable(d)
    P = poses(d, r)
    call("CableRobot.force_feasibility(cables)", r.force_feasibility, P,
         d.choice([None, None, wrench(d, n_rows(P))]), bounds_arg(d, r),
         cables=d.text(["catenary", "elastic", "straight"]), tol=d.opt([1e-10, 0.5, 0.0, math.nan]),
         threads=d.threads())


@entry("CableRobot.wrench_feasible_workspace", 0.5)
def _(d):
    r = d.choice([IPA, FAST_EA])
    P = poses(d, r, batch=True)
    lo, hi = _box(d)
    call("CableRobot.wrench_feasible_workspace", r.wrench_feasible_workspace, P, lo, hi, bounds_arg(d, r),
         weights=_weights(d), threads=d.threads(),
         check=lambda o: check_status_array(o.status))


# --- CableRobot: singularity and accuracy ---------------------------------------------------

@entry("CableRobot.lsm_jacobian", 0.5)
def _(d):
    r = _cable(d)
    P = poses(d, r)
    single = is_single(P, 6)

    def chk(o):
        if single:
            for k in ("J1", "J2", "jacobian", "det_j1", "det_j2", "q", "k"):
                check_finite(k, getattr(o, k))

    call("CableRobot.lsm_jacobian", r.lsm_jacobian, P, frame=d.text(["rpy", "plane"]), check=chk)


@entry("CableRobot.det_j2")
def _(d):
    r = _cable(d)
    P = poses(d, r)
    rs = d.choice([False, True])
    single = is_single(P, 6)
    call("CableRobot.det_j2", r.det_j2, P, threads=d.threads(), return_status=rs,
         check=lambda o: _maybe_status(o, ["det_j2"], single, rs))


def _tol(d, m, name):
    return hostile(d, d.choice([0.1, 0.0, np.full(m, 0.01), np.full((m, 3), 0.01)]), p_mutate=0.2)


@entry("CableRobot.accuracy_bound")
def _(d):
    r = _cable(d)
    P = poses(d, r)
    m = r.n_cables
    kw = {}
    if d.flag(0.3):
        kw["dp_platform"] = _tol(d, m, "dp_platform")
    if d.flag(0.3):
        kw["dp_base"] = _tol(d, m, "dp_base")
    call("CableRobot.accuracy_bound", r.accuracy_bound, P, _tol(d, m, "dl"), _tol(d, m, "dp"), threads=d.threads(),
         check=checker(single=is_single(P, 6), allow=("dl", "dp")), **kw)


@entry("CableRobot.accuracy_along", 0.5)
def _(d):
    r = _cable(d)
    if d.flag(0.3):
        arg = pk.Trajectory(np.arange(4.0), np.tile(r.home, (4, 1)) + d.rng.standard_normal((4, 6)) * 0.01)
    else:
        arg = poses(d, r, batch=True)
    call("CableRobot.accuracy_along", r.accuracy_along, arg, _tol(d, r.n_cables, "dl"), 0.01, threads=d.threads())


@entry("CableRobot.monte_carlo_accuracy", 0.4)
def _(d):
    r = _cable(d)
    P = poses(d, r, batch=d.flag(0.1))
    kw = dict(n=d.opt([1, 2, 50, 200]), sigma_l=d.opt([0.03, 0.0, 1e-9]), sigma_p=d.opt([0.003, 0.0]),
              seed=d.opt([0, 1, 2**64 - 1]), method=d.text(["linear", "fk"]),
              requirement_rms=d.opt([None, 0.01, 0.0]), threads=d.threads())
    if d.flag(0.2):
        kw["distribution"] = d.text(["normal", "uniform"])
    if d.flag(0.2):
        kw["percentiles"] = d.choice([(50.0,), (), (101.0,), (math.nan,), ("x",), (-1.0,)])
    if d.flag(0.2):
        kw["tolerance_factor"] = d.opt([3.0, 0.0])
    if d.flag(0.1):
        kw["return_draws"] = d.choice([True, False])
    call("CableRobot.monte_carlo_accuracy", r.monte_carlo_accuracy, P, **kw)


@entry("CableRobot.sag_effect", 0.3)
def _(d):
    r = _cable(d)
    P = poses(d, r, batch=True)
    call("CableRobot.sag_effect", r.sag_effect, P, threads=d.threads(), check=lambda o: check_status_array(o.status))


# --- CableRobot: construction, files, pickling -----------------------------------------------

def _cable_kwargs(d):
    base = FAST.base.copy()
    plat = FAST.platform.copy()
    geo = d.choice(["ok", "ok", "coincident", "collinear", "planar_plat", "tiny", "huge", "eight", "five", "zero"])
    if geo == "coincident":
        base[1] = base[0]
    elif geo == "collinear":
        base[:, 1:] = 0.0
    elif geo == "planar_plat":
        plat[:] = 0.0
    elif geo == "tiny":
        base, plat = base * 1e-300, plat * 1e-300
    elif geo == "huge":
        base = base * 1e300
    elif geo == "eight":
        base, plat = IPA.base.copy(), IPA.platform.copy()
    elif geo == "five":
        base, plat = base[:5], plat[:5]
    elif geo == "zero":
        base[:] = 0.0
    m = base.shape[0]
    kw = dict(base=hostile(d, base, p_inject=0.15, p_mutate=0.15), platform=hostile(d, plat, p_inject=0.15, p_mutate=0.15),
              mass=d.opt([20000.0, 1.0, 0.0, -1.0]))
    for k, valid in (("com", [(0.0, 0.0, 0.0), np.zeros(3)]), ("cable_mass", [0.0, 6.28, np.full(m, 1.0)]),
                     ("ea", [None, 1e9, np.full(m, 1e6)]), ("f_min", [0.0, 10.0]), ("f_max", [math.inf, 1e6]),
                     ("g", [9.80665, 0.0, 1.62]), ("name", ["x", ""]), ("home", [None, FAST.home])):
        if d.flag(0.3):
            kw[k] = d.opt(valid, HOSTILE_SCALARS + [hostile(d, np.zeros(6))], 0.4)
    return kw


@entry("CableRobot()", 1.0)
def _(d):
    kw = _cable_kwargs(d)
    st_, r = call("CableRobot()", pk.CableRobot, allow=(), **kw)
    if st_ == "ok":
        # the robot was accepted: its basic calls keep the contract too
        P = pose_array(d, r, batch=d.flag(0.5))
        call("CableRobot().ik_full", r.ik_full, P, check=checker(single=P.ndim == 1))
        call("CableRobot().jacobian", r.jacobian, P, check=lambda o: _maybe_status(o, ["J"], P.ndim == 1, False))
        if r.n_cables == 6 and d.flag(0.5):
            call("CableRobot().catenary_statics", r.catenary_statics, P, max_iter=30,
                 check=lambda o: _check_statics(o, P.ndim == 1))
        if d.flag(0.3):
            call("CableRobot().force_feasibility", r.force_feasibility, P)
        if d.flag(0.2):
            call("CableRobot() pickle", lambda: pickle.loads(pickle.dumps(r)))


@entry("CableRobot.to_toml", 0.5)
def _(d):
    r = d.choice(CABLES + H4S_)
    tmp = _tmpdir()
    target = d.choice([tmp / "robot.toml", tmp, tmp / "missing" / "x.toml", str(tmp / "r.toml"), None, 1, b"x",
                       tmp / "robot.toml" / "sub.toml", "", "\x00"])
    st_, _ = call("to_toml", r.to_toml, target, allow=(OSError,))
    if st_ == "ok" and isinstance(target, (str, Path)) and Path(target).is_file():
        st2, back = call("load_robot(to_toml)", pk.load_robot, target)
        assert st2 == "ok", f"to_toml wrote a file load_robot cannot read: {back!r}"
        assert np.array_equal(back.home, r.home)


_TMP = []


def _tmpdir():
    if not _TMP:
        import tempfile

        _TMP.append(Path(tempfile.mkdtemp(prefix="parakin-fuzz-")))
    return _TMP[0]


# --- H4 -------------------------------------------------------------------------------------

BRANCH_VALID = [1, -1, [1, -1, 1, -1], np.array([1, 1, -1, -1]), (1, 1, 1, 1)]
BRANCH_HOSTILE = [0, 2, -2, 1.5, math.nan, math.inf, "x", "+", None, True, [1, 1], [1, 1, 1, 1, 1], [[1, 1, 1, 1]],
                  np.array([1, 0, 1, 1]), np.array([1.0, math.nan, 1, 1]), [1, "x", 1, 1], 2**64, _Weird()]


def _branch(d, p=0.2):
    return d.opt(BRANCH_VALID, BRANCH_HOSTILE, p, "branch")


def _h4_pose_call(name, method, *, status=True, batched_tuple=False, extra=None, threads=True, examples=1.0):
    """Register a driver for an H4 method ``method(pose, branch, threads=...)``."""

    @entry(f"H4.{name}", examples)
    def _(d):
        r = _h4(d)
        P = poses(d, r)
        single = is_single(P, 4)
        kw = {"threads": d.threads()} if threads else {}
        if extra:
            kw.update(extra(d))

        def chk(o):
            if batched_tuple and not single and isinstance(o, tuple):
                _rows({"J": o[0]}, o[1])
            elif status:
                check_result(o, single=single, allow=("chain",))
            elif single:
                for k, v in _fields(o).items():
                    check_finite(k, v)

        call(f"H4.{name}", getattr(r, method), P, _branch(d), check=chk, **kw)


_h4_pose_call("ik_full", "ik_full")
_h4_pose_call("ik", "ik", status=False)
_h4_pose_call("inverse_jacobian", "inverse_jacobian", status=False, batched_tuple=True)
_h4_pose_call("jacobian", "jacobian", status=False, batched_tuple=True)
_h4_pose_call("jacobians", "jacobians", status=False)
_h4_pose_call("serial_jacobian", "serial_jacobian", status=False)
_h4_pose_call("lcaa", "lcaa", extra=lambda d: {"u": d.choice([None, None, hostile(d, pk.h4.singularity.U_CHAPTER)])})
_h4_pose_call("governing_lines", "governing_lines", status=False,
              extra=lambda d: {"u": d.choice([None, None, hostile(d, pk.h4.singularity.U_CHAPTER)]),
                               "return_status": d.choice([False, True])})


@entry("H4.architecture_conditions")
def _(d):
    r = _h4(d)
    P = poses(d, r)
    q = None if d.flag(0.7) else hostile(d, np.zeros(4) if is_single(P, 4) else np.zeros((n_rows(P) or 1, 4)))
    call("H4.architecture_conditions", r.architecture_conditions, P, tol=d.opt([1e-6, 0.0, 1.0]), q=q,
         branch=_branch(d), threads=d.threads())


@entry("H4.singularities")
def _(d):
    r = _h4(d)
    P = poses(d, r)
    single = is_single(P, 4)
    kw = dict(u=d.choice([None, None, hostile(d, pk.h4.singularity.U_CHAPTER)]), rank_rtol=d.opt([1e-8, 0.0, 1.0]),
              meet_atol=d.opt([1e-8, 0.0]), serial_tol=d.opt([1e-9, 0.0]), threads=d.threads())
    call("H4.singularities", r.singularities, P, _branch(d),
         check=checker(single=single, allow=("condition", "type", "serial_singular", "rank")), **kw)


@entry("H4.ball_joints")
def _(d):
    r = _h4(d)
    P = poses(d, r)
    call("H4.ball_joints", r.ball_joints, P, check=checker(single=is_single(P, 4), nan_ok=True))


def _h4_limits(d):
    if not d.flag(0.4):
        return None
    kw = {}
    for k, valid in (("q_min", [-40.0, -1e6]), ("q_max", [40.0, 1e6]), ("cone_max", [0.7, math.pi, 1e-9]),
                     ("rod_diameter", [1.0, 0.0]), ("theta_min", [-math.pi]), ("theta_max", [math.pi]),
                     ("pair_spacing", [6.0, 0.0]), ("normal_A", [None, np.tile([0, 0, 1.0], (4, 1))]),
                     ("check_cone", [True, False])):
        if d.flag(0.3):
            kw[k] = d.opt(valid, HOSTILE_SCALARS, 0.4)
    st_, lim = call("H4Limits()", pk.H4Limits, **kw)
    return lim if st_ == "ok" else d.choice([None, "x", {"q_min": 1}, 1.0])


@entry("H4.check_limits")
def _(d):
    r = _h4(d)
    P = poses(d, r)
    q = None
    if d.flag(0.3):
        q = hostile(d, np.zeros(4) if is_single(P, 4) else np.zeros((n_rows(P) or 1, 4)))
    def chk(o):
        # documented: a check switched off has margin +inf (and only +inf)
        f = _fields(o)
        margins = tuple(k for k in f if k.endswith(("_margin", "_min")))
        check_result({k: (np.where(np.isposinf(v), 0.0, v) if k in margins else v) for k, v in f.items()},
                     single=is_single(P, 4), allow=("failed",))

    call("H4.check_limits", r.check_limits, P, _h4_limits(d), q=q, branch=_branch(d), threads=d.threads(),
         check=chk)


def _qvec(d, r, batch=None):
    """Joint coordinates: IK of poses near home (some unreachable), hostile."""
    P = pose_array(d, r, batch=batch)
    q = np.asarray(r.ik(np.atleast_2d(P)), dtype=float)
    q = np.where(np.isfinite(q), q, d.choice([0.0, 1e3, -1e3]))
    q = q if np.ndim(P) == 2 else q[0]
    return hostile(d, q)


@entry("H4.fk")
def _(d):
    r = _h4(d)
    q = _qvec(d, r)
    kw = {}
    if d.flag(0.2):
        kw["limits"] = d.choice([True, None, pk.H4Limits(), "x"])
    if d.flag(0.2):
        kw["realizable"] = d.choice([True, False])
    single = is_single(q, 4)

    def chk(o):
        if single:
            assert int(o.status) in STATUS_CODES
            assert o.poses.shape == (o.count, 4), f"poses {o.poses.shape} for count {o.count}"
            check_finite("poses", o.poses)
            check_finite("residuals", o.residuals)
        else:
            check_status_array(o.status)
            cnt = np.asarray(o.count)
            for i in range(cnt.shape[0]):
                k = int(cnt[i])
                assert np.isfinite(o.poses[i, :k]).all(), f"row {i}: non-finite mode among its {k} modes"
                assert np.isnan(o.poses[i, k:]).all(), f"row {i}: padding beyond {k} modes is not NaN"

    call("H4.fk", r.fk, q, threads=d.threads(), check=chk, **kw)


@entry("H4.fk_polynomial")
def _(d):
    r = _h4(d)
    q = _qvec(d, r)
    call("H4.fk_polynomial", r.fk_polynomial, q, d.text(["direct", "chapter"]), d.opt([0.0, None, 1.0, math.pi]))


@entry("H4.fk_track", 0.7)
def _(d):
    r = _h4(d)
    n = d.choice([1, 2, 5, 20])
    P = np.tile(r.home, (n, 1)) + np.linspace(0, 1, n)[:, None] * d.choice([0.0, 1.0, 10.0, 100.0]) * \
        d.rng.standard_normal(4)
    q = np.asarray(r.ik(P), dtype=float)
    q = hostile(d, np.where(np.isfinite(q), q, 0.0))
    pose0 = hostile(d, r.home)
    kw = {}
    for k, valid in (("max_iter", [12, 1]), ("max_dtheta", [0.25, 1e-9]), ("max_dx_rel", [0.1, 10.0]),
                     ("singular_rcond", [1e-7, 0.0, 1.0])):
        if d.flag(0.25):
            kw[k] = d.opt(valid, HOSTILE_SCALARS, 0.5)
    call("H4.fk_track", r.fk_track, q, pose0, check=lambda o: check_finite("poses", o.poses), **kw)


def _rates(d, P, k=4):
    n = n_rows(P)
    v = d.rng.standard_normal(4) * d.choice([0.0, 1.0, 1e3])
    if n and d.flag(0.3):
        v = d.rng.standard_normal((n, 4))
    return hostile(d, v, p_mutate=0.2)


def _h4_rate_call(name, nrates, extra=None, examples=1.0):
    @entry(f"H4.{name}", examples)
    def _(d):
        r = _h4(d)
        P = poses(d, r)
        single = is_single(P, 4)
        args = [_rates(d, P) for _ in range(nrates)]
        kw = extra(d) if extra else {}
        call(f"H4.{name}", getattr(r, name), P, *args, branch=_branch(d),
             check=(lambda o: check_finite(name, o)) if single else None, **kw)


_h4_rate_call("joint_velocity", 1)
_h4_rate_call("acceleration", 2)
_h4_rate_call("forward_acceleration", 2)


@entry("H4.twist")
def _(d):
    r = _h4(d)
    P = poses(d, r)
    single = is_single(P, 4)
    kw = dict(method=d.text(["solve", "quasi-newton", "quasi_newton"]))
    if kw["method"] != "solve" and d.flag(0.5):
        kw.update(tol=d.opt([1e-12, 1e-3]), maxiter=d.opt([500, 0, 1]))
        if d.flag(0.3):
            kw["J0"] = hostile(d, np.eye(4))
    call("H4.twist", r.twist, P, _rates(d, P), branch=_branch(d),
         check=(lambda o: check_finite("twist", o)) if single else None, **kw)


LENGTHS = [None, 1.0, 42.0, 1e-9]


@entry("H4.homogenised_inverse_jacobian")
def _(d):
    r = _h4(d)
    P = poses(d, r)
    call("H4.homogenised_inverse_jacobian", r.homogenised_inverse_jacobian, P, d.opt(LENGTHS), _branch(d))


@entry("H4.condition_number")
def _(d):
    r = _h4(d)
    P = poses(d, r)
    call("H4.condition_number", r.condition_number, P, d.opt(LENGTHS), d.opt([2, 1, np.inf, -2, "fro"]), _branch(d))


@entry("H4.manipulability")
def _(d):
    r = _h4(d)
    P = poses(d, r)
    call("H4.manipulability", r.manipulability, P, d.opt(LENGTHS), _branch(d))


@entry("H4.optimal_characteristic_length", 0.5)
def _(d):
    r = _h4(d)
    P = poses(d, r, batch=d.flag(0.2))
    b = d.opt([(1e-2, 1e3), (1.0, 10.0)], [(0.0, 1.0), (-1.0, 1.0), (10.0, 1.0), (math.nan, 1.0), (1.0,), "x",
                                            None, (1e-300, 1e300), (math.inf, math.inf), 5.0], 0.3)
    call("H4.optimal_characteristic_length", r.optimal_characteristic_length, P, b, _branch(d),
         check=lambda o: (check_finite("L", o[0]), check_finite("kappa", o[1])))


@entry("H4.is_isotropic", 0.5)
def _(d):
    r = _h4(d)
    P = poses(d, r, batch=d.flag(0.3))
    call("H4.is_isotropic", r.is_isotropic, P, d.opt(LENGTHS + ["optimal"]), d.opt([1e-9, 0.0, 1.0]), _branch(d))


@entry("H4.project_to_singularity", 0.5)
def _(d):
    r = _h4(d)
    P = poses(d, r, batch=d.flag(0.1))
    kw = dict(kind=d.text(["architecture", "constraint", "parallel"]), u=d.choice([None, None, np.eye(4, 3)]),
              free=d.opt([(0, 1, 3), (0,), (3,), [0, 1]], [(), (4,), (0, 0), ("x",), (1.5,), None, 3, (-1,)], 0.2),
              tol=d.opt([1e-14, 1e-6]), maxiter=d.opt([50, 0, 3]))
    call("H4.project_to_singularity", r.project_to_singularity, P, branch=_branch(d), **kw)


def _axis(d, c, s, n_max=6):
    n = d.choice([1, 2, 3, n_max])
    a = np.linspace(c - s, c + s, n)
    return hostile(d, a, p_mutate=0.15, huge=False)


@entry("H4.lcaa_map", 0.5)
def _(d):
    r = _h4(d)
    call("H4.lcaa_map", r.lcaa_map, _axis(d, -9.6, 0.5), _axis(d, -9.4, 0.5), d.opt([-1.508, 0.0]), d.opt([0.0, -42.0]),
         _branch(d), u=d.choice([None, None, hostile(d, pk.h4.singularity.U_CHAPTER)]), threads=d.threads())


@entry("H4.constraint_surface", 0.3)
def _(d):
    r = _h4(d)
    kw = dict(n_theta=d.opt([3, 16, 60]), z=d.opt([0.0, -42.0]), max_roots=d.opt([8, 1, 0]), threads=d.threads())
    call("H4.constraint_surface", r.constraint_surface, _axis(d, -9.6, 0.5, 3), _axis(d, -9.4, 0.5, 3),
         branch=_branch(d), **kw)


@entry("H4.accuracy_bound")
def _(d):
    r = _h4(d)
    P = poses(d, r)
    tol = [0.01, 0.0, np.full(4, 0.01)]
    call("H4.accuracy_bound", r.accuracy_bound, P, hostile(d, d.choice(tol), p_mutate=0.2),
         hostile(d, d.choice(tol), p_mutate=0.2), hostile(d, d.choice(tol + [np.full((4, 3), 0.01)]), p_mutate=0.2),
         _branch(d), threads=d.threads(), check=checker(single=is_single(P, 4)))


@entry("H4.accuracy_along", 0.5)
def _(d):
    r = _h4(d)
    P = poses(d, r, batch=True)
    call("H4.accuracy_along", r.accuracy_along, P, 0.01, hostile(d, 0.01), 0.01, _branch(d), threads=d.threads())


@entry("H4.monte_carlo_accuracy", 0.4)
def _(d):
    r = _h4(d)
    P = poses(d, r, batch=d.flag(0.1))
    kw = dict(n=d.opt([1, 2, 50]), sigma_q=d.opt([0.003, 0.0]), sigma_M=d.opt([0.003, 0.0]),
              sigma_P=d.opt([0.003, 0.0]), seed=d.opt([0, 7]), method=d.text(["fk", "linear"]),
              requirement_rms=d.opt([None, 0.01]))
    call("H4.monte_carlo_accuracy", r.monte_carlo_accuracy, P, **kw)


@entry("H4.mobility")
def _(d):
    r = _h4(d)
    chains = d.opt([("P-U-U",) * 4, ("R-U-U",) * 4, ["P-S-S"] * 4],
                   [(), ("P-U-U",), ("X-Y",) * 4, ("",) * 4, "P-U-U", None, (1, 2, 3, 4), ("P-U-U-" * 1000,) * 4,
                    ("P--U",) * 4, ("p-u-u",) * 4], 0.5)
    call("H4.mobility", r.mobility, chains)


@entry("H4.validate_architecture", 0.3)
def _(d):
    r = _h4(d)
    P = d.choice([None, pose_array(d, r, batch=True)])
    if P is not None:
        P = hostile(d, P)
    call("H4.validate_architecture", r.validate_architecture, P, tol=d.opt([1e-6, 0.0, 1.0]))


@entry("H4.workspace", 0.5)
def _(d):
    r = _h4(d)
    kw = dict(limits=_h4_limits(d), require_conditions=d.choice([False, True]), condition_tol=d.opt([1e-6, 0.0]),
              branch=_branch(d), threads=d.threads())
    fn = r.workspace
    if d.flag(0.4):  # the free function also takes the chunk size
        fn = lambda *a, **k: h4_workspace(r, *a, **k)  # noqa: E731
        kw["chunk"] = d.opt([1_000_000, 1, 7], HOSTILE_SCALARS, 0.5)
    call("H4.workspace", fn, _axis(d, 0, 20), _axis(d, 0, 20), _axis(d, -42, 10), _axis(d, 0, 1), **kw,
         check=lambda o: (check_finite("volume", o.volume), check_finite("voxel_volume", o.voxel_volume)))


@entry("H4()")
def _(d):
    P = H4C.rail_origins.copy()
    M = H4C.rod_lengths.copy()
    geo = d.choice(["ok", "ok", "coincident", "zero_rods", "huge", "tiny", "flat_dirs"])
    Z = None
    if geo == "coincident":
        P[1] = P[0]
    elif geo == "zero_rods":
        M[:] = 0.0
    elif geo == "huge":
        P = P * 1e300
    elif geo == "tiny":
        P, M = P * 1e-300, M * 1e-300
    elif geo == "flat_dirs":
        Z = np.tile([1.0, 0.0, 0.0], (4, 1))
    kw = dict(rail_origins=hostile(d, P, p_inject=0.15, p_mutate=0.15), rod_lengths=hostile(d, M, p_inject=0.15,
                                                                                          p_mutate=0.15),
              h=d.opt([6.0, 0.0, -6.0]), d=d.opt([6.0, 0.0]))
    if Z is not None or d.flag(0.2):
        kw["rail_dirs"] = hostile(d, Z if Z is not None else H4C.rail_dirs, p_mutate=0.2)
    for k, valid in (("e1", [(1, -1, 1, -1), np.ones(4)]), ("e2", [(1, 1, -1, -1)]), ("axis", [(0, 0, 1.0), (1, 0, 0)]),
                     ("name", ["h"]), ("home", [None, H4C.home, (0, 0, 0, 0)]), ("u", [None, np.eye(4, 3)]),
                     ("limits", [None, {"q_min": -10.0}, {"bogus": 1}]), ("check_architecture", [False, True])):
        if d.flag(0.2):
            kw[k] = d.opt(valid, HOSTILE_SCALARS + [hostile(d, np.zeros(4))], 0.4)
    st_, r = call("H4()", pk.H4, **kw)
    if st_ == "ok":
        P = pose_array(d, r)
        call("H4().ik_full", r.ik_full, P, check=checker(single=P.ndim == 1, allow=("chain",)))
        if d.flag(0.3):
            call("H4().fk", r.fk, np.zeros(4))
        if d.flag(0.2):
            call("H4() pickle", lambda: pickle.loads(pickle.dumps(r)))


@entry("H4.symmetric/inclined_rails", 0.5)
def _(d):
    if d.flag():
        kw = {k: d.opt([v], HOSTILE_SCALARS, 0.3) for k, v in (("radius", 48.0), ("qz", 42.0), ("h", 6.0), ("d", 6.0))}
        call("H4.symmetric", pk.H4.symmetric, **kw)
    else:
        call("H4.inclined_rails", pk.H4.inclined_rails, d.opt([20.0, 0.0, -20.0, 89.0], HOSTILE_SCALARS, 0.4),
             d.choice([None, H4C, "x", FAST]))


# --- solvers ----------------------------------------------------------------------------------

def _poly(d):
    n = d.choice([0, 1, 2, 3, 4, 8, 16, 32, 33, 40])
    batch = d.flag(0.3)
    shape = ((d.choice([0, 1, 3]),) if batch else ()) + (n,)
    c = d.rng.standard_normal(shape) * 10.0 ** d.rng.integers(-200, 200, size=shape) if d.flag(0.3) else \
        d.rng.standard_normal(shape)
    if n and d.flag(0.2):
        c[..., : d.int(1, n)] = 0.0  # leading zeros
    if n and d.flag(0.1):
        c[...] = 0.0
    if n > 2 and d.flag(0.2):  # clustered real roots
        c[...] = np.poly(np.r_[1.0, 1.0 + 1e-6, d.rng.standard_normal(n - 3)]) if not batch else c
    return hostile(d, c)


def _check_roots(o, single):
    flags = np.asarray(o.flags)
    assert set(np.unique(flags).tolist()) <= {0, 1, 2}, f"flags {np.unique(flags)}"
    if single:
        assert int(o.status) in STATUS_CODES
        assert o.roots.shape == (int(o.degree),), f"{o.roots.shape} roots for degree {o.degree}"
        check_finite("roots", o.roots)
    else:
        check_status_array(o.status)
        deg = np.asarray(o.degree)
        n_fin = np.isfinite(o.roots).sum(axis=-1)
        ok = np.asarray(o.status) == 0
        assert np.array_equal(n_fin[ok], deg[ok]), "finite roots != degree on an OK row"


def _check_real_roots(o, single):
    if single:
        assert int(o.status) in STATUS_CODES
        assert o.roots.shape == (int(o.count),), f"{o.roots.shape} roots for count {o.count}"
        check_finite("roots", o.roots)
        assert np.all(np.diff(o.roots) >= 0), "real roots not ascending"
    else:
        check_status_array(o.status)
        ok = np.asarray(o.status) == 0
        n_fin = np.isfinite(o.roots).sum(axis=-1)
        assert np.array_equal(n_fin[ok], np.asarray(o.count)[ok]), "finite roots != count on an OK row"
        with np.errstate(invalid="ignore"):
            assert not np.any(np.diff(o.roots, axis=-1) < 0), "real roots not ascending"


@entry("roots")
def _(d):
    c = _poly(d)
    single = is_single(c, np.size(np.asarray(c, dtype=object))) and np.ndim(np.asarray(c, dtype=object)) == 1
    call("roots", pk.roots, c, threads=d.threads())
    call("roots_full", pk.roots_full, c, threads=d.threads(), check=lambda o: _check_roots(o, single))
    call("real_roots", pk.real_roots, c, threads=d.threads(), check=lambda o: _check_real_roots(o, single))


def _lsq_problem(d):
    m, n = d.choice([1, 2, 3, 6]), d.choice([1, 2, 3, 8])
    batch = (d.choice([0, 1, 3]),) if d.flag(0.25) else ()
    A = d.rng.standard_normal(batch + (m, n)) * d.choice([1.0, 1.0, 1e-200, 1e200, 1e-10])
    if d.flag(0.2):
        A[..., :, 0] = 0.0  # a zero column
    if n > 1 and d.flag(0.2):
        A[..., :, 1] = A[..., :, 0]  # dependent columns
    b = d.rng.standard_normal(batch + (m,)) * d.choice([1.0, 1e200, 1e-200])
    return hostile(d, A, p_inject=0.2), hostile(d, b, p_inject=0.2), n


def _check_lsq(o, lo=0.0, hi=math.inf):
    x, rn = o
    x = np.asarray(x)
    rn = np.asarray(rn)
    assert np.isfinite(x).all(), f"x non-finite: {x.ravel()[:6]}"
    assert np.isfinite(rn).all() and (rn >= 0).all(), f"rnorm {rn.ravel()[:6]}"
    with np.errstate(invalid="ignore"):
        lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)  # accepted, so convertible
        assert np.all(x >= lo) and np.all(x <= hi), "x outside its bounds"


def _solver_opts(d):
    kw = {"threads": d.threads()}
    if d.flag(0.3):
        kw["maxiter"] = d.opt([None, 1, 100])
    if d.flag(0.3):
        kw["tol"] = d.opt([None, 1e-12, 1.0])
    return kw


@entry("nnls")
def _(d):
    A, b, _ = _lsq_problem(d)
    call("nnls", pk.nnls, A, b, check=_check_lsq, **_solver_opts(d))


@entry("bvls")
def _(d):
    A, b, n = _lsq_problem(d)
    lo = d.choice([0.0, -1.0, -math.inf, -1e308, np.zeros(n), np.full(n, -math.inf)])
    hi = d.choice([1.0, math.inf, 1e308, np.ones(n), np.full(n, math.inf)])
    lo, hi = hostile(d, lo, p_inject=0.1, p_mutate=0.1), hostile(d, hi, p_inject=0.1, p_mutate=0.1)
    call("bvls", pk.bvls, A, b, lo, hi, check=lambda o: _check_lsq(o, lo, hi), **_solver_opts(d))


# --- scans ---------------------------------------------------------------------------------------

SCAN_METRICS = {"cable": ["det", "sigma_min", "cond", "det_j2", "reachable", "min_length", "feasible",
                          "min_tension", "catenary_error", "stiffness_min_eig", "sag_sigma_min"],
                "h4": ["det", "det_jx", "sigma_min", "cond", "reachable", "lcaa_sigma", "det_js", "limits_ok"]}


def _metric_fn(d):
    kind = d.choice(["ok", "status300", "status-1", "short", "float_status", "nan"])

    def fn(P):
        n = len(P)
        if kind == "ok":
            return np.ones(n), np.zeros(n, np.uint8)
        if kind == "status300":
            return np.ones(n), np.full(n, 300)
        if kind == "status-1":
            return np.ones(n), np.full(n, -1)
        if kind == "short":
            return np.ones(max(n - 1, 0))
        if kind == "float_status":
            return np.ones(n), np.full(n, 0.5)
        return np.full(n, np.nan)

    fn.__name__ = f"user_{kind}"
    return fn


def _grid_or_poses(d, r):
    names = COORDS[r.kind]
    if d.flag(0.4):
        return poses(d, r, batch=True)
    axes = {}
    for _ in range(d.choice([0, 1, 2, 3])):
        c = d.opt(list(names), ["w", 7, -1, None, 1.5, "ALPHA", ""], 0.1)
        n = d.choice([1, 2, 3, 7, 20])
        axes[c] = hostile(d, r.home[names.index(c)] + np.linspace(-1, 1, n) * scale(r) * 0.2
                          if c in names else np.linspace(0, 1, n), p_mutate=0.1, huge=False)
    base = d.choice([None, None, hostile(d, r.home, p_mutate=0.2)])
    st_, g = call("grid", pk.grid, r, axes, base=base)
    if st_ != "ok":
        return None
    assert g.size == math.prod(g.shape)
    return g


@entry("scan", 0.7)
def _(d):
    r = d.choice(CABLES + H4S_)
    g = _grid_or_poses(d, r)
    if g is None:
        return
    pool = SCAN_METRICS[r.kind]
    metrics = d.opt([[d.choice(pool)], [d.choice(pool), d.choice(pool)], d.choice(pool)],
                    [[], ["nope"], "nope", None, 5, [_metric_fn(d)], [("u", _metric_fn(d))]], 0.25)
    reduce = d.opt([None, None, "min", "summary", ("hist", [0.0, 1.0, 2.0])],
                   ["bogus", {"zz": "min"}, ("hist", [1.0]), ("hist", [2.0, 1.0]), ("hist", [0.0, math.nan]), 5,
                    ("hist",), ["min", "max"]], 0.2)
    kw = dict(chunk_size=d.opt([1, 2, 7, 1 << 16], HOSTILE_SCALARS + [2**60, 1 << 25], 0.25), progress=False,
              threads=d.threads())
    if r.kind == "h4":
        kw["branch"] = _branch(d)

    def chk(o):
        codes = STATUS_CODES | {pk.scans.NOT_EVALUATED}
        if o.status is not None:
            check_status_array(o.status, codes)
        assert o.complete and o.n_evaluated == o.size, f"complete={o.complete}, n_evaluated={o.n_evaluated}, " \
                                                       f"size={o.size}"
        assert int(np.sum(o.status_counts)) <= o.n_evaluated

    call("scan", pk.scan, r, g, metrics, reduce, check=chk, **kw)


@entry("find_singularity", 0.3)
def _(d):
    r = d.choice([FAST, H4C, IPA])
    k = 6 if r.kind == "cable" else 4
    lo = r.home - d.choice([0.0, 0.1, 1.0]) * np.r_[np.ones(3) * scale(r) * 0.1, np.ones(k - 3) * 0.1]
    hi = 2 * r.home - lo
    if d.flag(0.1):
        lo, hi = hi, lo
    kw = dict(metric=d.text(["det", "sigma_min", "cond", "catenary_error"]), method=d.text(["grid+local", "de"]),
              seed=d.opt([0, 1]), n_grid=d.opt([16, 2, 64]), n_starts=d.opt([1, 2]), maxiter=d.opt([20, 1, 50]),
              threads=d.threads(), popsize=d.opt([5, 2]))
    if r.kind == "h4":
        kw["branch"] = _branch(d)
    call("find_singularity", pk.find_singularity, r, hostile(d, lo, p_mutate=0.15), hostile(d, hi, p_mutate=0.15),
         check=lambda o: (check_finite("pose", o.pose)), **kw)


@entry("register_metric")
def _(d):
    name = d.text([f"fuzz_metric_{d.int(0, 3)}"])
    call("register_metric", pk.register_metric, name, d.text(["cable", "h4", "any"]),
         d.choice([None, _metric_fn(d), "x", 5]), rust=d.choice([None, None, "det", "bogus", 5]),
         overwrite=d.choice([True, False]))


# --- files --------------------------------------------------------------------------------------

@entry("load_robot")
def _(d):
    tmp = _tmpdir()
    arg = d.choice(["fast-2001", "FAST_2001", "h4", "H4-Chapter", "fast", "nope", "", " ", "\x00", "a" * 5000,
                    str(DATA / "caspr" / "IPAnema_2"), DATA / "caspr" / "IPAnema_2" / "IPAnema_2_cables.xml",
                    DATA / "wirex" / "IPAnema2.wcrfx", DATA / "caspr", DATA, tmp, tmp / "none.toml",
                    None, 1, 1.5, b"fast-2001", ["fast-2001"], _Weird(), Path("/dev/null"), "/dev/null",
                    Path("/proc/self/status")])
    call("load_robot", pk.load_robot, arg, allow=(FileNotFoundError,))


@entry("preset")
def _(d):
    call("preset", pk.preset, d.text(["fast-2001", "h4-chapter", "fast", "h4", "FAST_2001"], 0.5), allow=(KeyError,))


# --- motion ---------------------------------------------------------------------------------------

def _traj_args(d, k):
    n = d.choice([0, 1, 2, 3, 10, 40])
    t = np.arange(float(n)) * d.choice([0.1, 1.0, 1e-9, 1e9])
    if d.flag(0.1):
        t = t[::-1]
    home = FAST.home if k == 6 else H4C.home
    P = np.tile(home, (n, 1)) + d.rng.standard_normal((n, k)) * d.choice([0.0, 0.01, 1.0])
    return hostile(d, t, p_mutate=0.15), hostile(d, P, p_mutate=0.15)


@entry("Trajectory")
def _(d):
    k = d.choice([6, 4])
    t, P = _traj_args(d, k)
    tw = None if d.flag(0.7) else hostile(d, np.zeros(np.shape(P)) if isinstance(P, np.ndarray) else np.zeros(3))
    st_, tr = call("Trajectory", pk.Trajectory, t, P, tw)
    if st_ == "ok":
        call("Trajectory.resample", tr.resample, d.opt([0.1, 1.0, tr.duration / 3 or 1.0],
                                                       HOSTILE_SCALARS + [1e-12, 1e-300], 0.5),
             check=lambda o: check_finite("poses", o.poses))
        call("Trajectory.pose", tr.pose, hostile(d, np.linspace(-1, 50, 5)))
        call("Trajectory.twist", tr.twist, d.opt([0.0, [0.0, 1.0]], HOSTILE_SCALARS, 0.5))


@entry("point_to_point")
def _(d):
    k = d.choice([6, 4])
    home = FAST.home if k == 6 else H4C.home
    p0 = hostile(d, home, p_mutate=0.15)
    # moves of 1e9 give more samples than allowed at any dt drawn here: rejected before any work
    p1 = hostile(d, home + d.rng.standard_normal(k) * d.choice([0.0, 1.0, 10.0, 1e9]), p_mutate=0.15)
    kw = dict(vmax=d.opt([1.0, 0.1], HOSTILE_SCALARS, 0.25), amax=d.opt([1.0, 10.0], HOSTILE_SCALARS, 0.25),
              dt=d.opt([0.1, 0.5], HOSTILE_SCALARS + [1e-9, 1e-300], 0.3),
              jmax=d.opt([None, 5.0], HOSTILE_SCALARS, 0.2))
    call("point_to_point", pk.point_to_point, p0, p1, check=lambda o: check_finite("poses", o.poses), **kw)


@entry("simulate_tracking", 0.3)
def _(d):
    r = d.choice([FAST, H4C, IPA])
    k = 6 if r.kind == "cable" else 4
    n = d.choice([2, 5, 20])
    t = np.arange(float(n)) * 0.1
    P = np.tile(r.home, (n, 1)) + np.linspace(0, 1, n)[:, None] * d.rng.standard_normal(k) * \
        d.choice([0.0, 0.01, 1.0, 1e3]) * scale(r) / 10
    traj = d.choice([pk.Trajectory(t, P), (t, P), (t, hostile(d, P)), P, None, (t,)])
    kw = dict(seed=d.opt([0, 1, 2**64 - 1]), dt=d.opt([None, 0.1, 0.05], HOSTILE_SCALARS + [1e-9], 0.2),
              initial_pose=d.choice([None, None, hostile(d, r.home)]), feedforward=d.choice([False, True]),
              match_delay=d.choice([False, True]))
    m = r.n_cables if r.kind == "cable" else 4
    if d.flag(0.3):
        kw["gains"] = _gains(d, m)
    if d.flag(0.3):
        kw["winch"] = _winch(d)
    if d.flag(0.3):
        kw["laser"] = _laser(d)
    if r.kind == "h4":
        kw["branch"] = _branch(d)
    elif d.flag(0.2):
        kw["sag_offset"] = d.choice([None, "catenary", "x", lambda p: np.zeros(r.n_cables)])
    call("simulate_tracking", pk.simulate_tracking, r, traj, **kw,
         check=lambda o: check_finite("t", o.t))


@entry("fast_2001_trajectory/motion")
def _(d):
    if d.flag():
        call("fast_2001_trajectory", pk.fast_2001_trajectory,
             d.opt([0.0, 10.0, np.linspace(0, 200, 5)], HOSTILE_SCALARS + [hostile(d, np.linspace(0, 200, 5))], 0.4))
    else:
        call("fast_2001_motion", pk.fast_2001_motion, d.opt([10.0, 1.0], HOSTILE_SCALARS, 0.3),
             d.opt([0.1, 1.0], HOSTILE_SCALARS + [1e-12], 0.3))


# --- single-cable statics -----------------------------------------------------------------------

def _cable_vals(d, center):
    v = center * d.choice([1.0, 0.0, -1.0, 1e-9, 1e9]) + (d.rng.standard_normal(d.choice([(), (3,), (2, 2)]))
                                                           * center * 0.1 if d.flag(0.3) else 0.0)
    return hostile(d, np.asarray(v, dtype=float), p_mutate=0.15, huge=False)  # a huge array broadcasts: valid work


def _check_cable_dict(o):
    state = np.asarray(o["state"])
    ok = state == "ok"
    for k, v in o.items():
        if k == "state":
            continue
        a = np.asarray(v, dtype=float)
        if a.shape == state.shape:
            bad = ~np.isfinite(a) & ok
            assert not bad.any(), f"{k}: non-finite value {a[bad].ravel()[:3]} where state == 'ok'"


@entry("statics.catenary_cable")
def _(d):
    call("statics.catenary_cable", pk.statics.catenary_cable, _cable_vals(d, 100.0), _cable_vals(d, -50.0),
         _cable_vals(d, 1e5), _cable_vals(d, 61.6), check=_check_cable_dict)


@entry("statics.catenary_from_length")
def _(d):
    call("statics.catenary_from_length", pk.statics.catenary_from_length, _cable_vals(d, 100.0),
         _cable_vals(d, -50.0), _cable_vals(d, 112.0), _cable_vals(d, 61.6), check=_check_cable_dict)


@entry("statics.elastic_catenary")
def _(d):
    call("statics.elastic_catenary", pk.statics.elastic_catenary, _cable_vals(d, 1e5), _cable_vals(d, 3e4),
         _cable_vals(d, 150.0), _cable_vals(d, 61.6), d.choice([None, _cable_vals(d, 1e9)]))


@entry("statics.elastic_catenary_solve")
def _(d):
    def chk(o):
        f = _fields(o)
        st_ = np.asarray(o.status)
        conv = np.asarray(o.converged, bool)
        for k in ("H", "V", "residual"):
            a = np.asarray(f[k], dtype=float)
            bad = ~np.isfinite(a) & (conv | (st_ == 0))
            assert not bad.any(), f"{k}: non-finite value {a[bad].ravel()[:3]} on a converged / OK element"
        assert set(np.unique(st_).tolist()) <= STATUS_CODES, f"status {np.unique(st_)}"

    kw = {}
    if d.flag(0.3):
        kw["tol"] = d.opt([1e-12, 1e-6])
    if d.flag(0.3):
        kw["max_iter"] = d.opt([200, 1, 5])
    call("statics.elastic_catenary_solve", pk.statics.elastic_catenary_solve, _cable_vals(d, 100.0),
         _cable_vals(d, -50.0), _cable_vals(d, 112.0), _cable_vals(d, 61.6),
         d.choice([None, _cable_vals(d, 1e9), math.inf]), threads=d.threads(), check=chk, **kw)


# --- control --------------------------------------------------------------------------------------

def _winch(d):
    if d.flag(0.5):
        return d.choice([None, pk.control.FAST_WINCH, pk.WinchModel()])
    kw = {}
    for k, valid in (("kind", ["velocity", "position"]), ("tau", [0.2, 0.0, 1e-3]), ("gain", [1.0, 10.0]),
                     ("rate_limit", [math.inf, 0.5]), ("accel_limit", [math.inf, 0.5]), ("u_limit", [math.inf, 1.0])):
        if d.flag(0.4):
            kw[k] = d.opt(valid, HOSTILE_SCALARS if k != "kind" else HOSTILE_STRINGS, 0.4)
    st_, w = call("WinchModel()", pk.WinchModel, **kw)
    return w if st_ == "ok" else d.choice([None, "x", 1.0])


def _laser(d):
    if d.flag(0.5):
        return d.choice([None, pk.control.FAST_LASER, pk.LaserModel()])
    kw = {k: d.opt(valid, HOSTILE_SCALARS, 0.4) for k, valid in (("sigma_position", [0.0, 0.002]),
                                                                 ("sigma_angle", [0.0, 1e-4]),
                                                                 ("delay", [0.0, 0.1]), ("rate_filter", [0.0, 0.2]))
          if d.flag(0.4)}
    st_, las = call("LaserModel()", pk.LaserModel, **kw)
    return las if st_ == "ok" else d.choice([None, "x"])


def _gains(d, m):
    if d.flag(0.4):
        return None
    kw = {k: d.opt(valid, HOSTILE_SCALARS + [np.ones(m), np.ones(m + 1)], 0.3)
          for k, valid in (("kp", [1.0, 5.0, np.full(m, 2.0)]), ("ki", [0.0, 0.5]), ("kd", [0.0, 0.1]))}
    st_, g = call("PIDGains()", pk.PIDGains, **kw)
    return g if st_ == "ok" else d.choice([None, "x"])


@entry("tune_pid", 0.5)
def _(d):
    kw = dict(method=d.text(["zn", "grid"]), rule=d.text(["no_overshoot", "classic", "P", "PI"]),
              dt=d.opt([0.01, 0.05, 0.1]))
    if d.flag(0.5):
        kw["delay"] = d.opt([None, 0.1, 0.0, 0.05])
    if d.flag(0.3):
        kw["laser"] = _laser(d)
    if d.flag(0.2):
        kw["t_end"] = d.opt([None, 5.0, 1.0])
    if d.flag(0.2):
        kw["grid"] = d.choice([None, {"kp": [1.0, 2.0], "ki": [0.0], "kd": [0.0]}, {"kp": []}, {"x": 1}, "x",
                               {"kp": [math.nan], "ki": [0.0], "kd": [0.0]}])
    if d.flag(0.1):
        kw["reference"] = d.choice([lambda t: np.zeros_like(t), lambda t: 1.0, lambda t: np.full(3, np.nan)])
    call("tune_pid", pk.tune_pid, _winch(d), **kw)


@entry("simulate_winch_loop", 0.5)
def _(d):
    n, m = d.choice([2, 3, 20]), d.choice([1, 2, 6])
    t = np.arange(float(n)) * d.choice([0.01, 0.1])
    ld = np.ones((n, m)) * 100.0 + np.linspace(0, 0.1, n)[:, None]
    kw = {}
    for k, valid in (("sigma_length", [0.0, 0.001]), ("delay", [0.0, 0.05]), ("rate_filter", [0.0, 0.2]),
                     ("seed", [0, 1]), ("feedforward", [False, True]), ("match_delay", [False, True])):
        if d.flag(0.3):
            kw[k] = d.opt(valid, HOSTILE_SCALARS, 0.4)
    if d.flag(0.2):
        kw["lengths_initial"] = hostile(d, np.full(m, 100.0))
    if d.flag(0.2):
        kw["rates_desired"] = hostile(d, np.zeros((n, m)))
    if d.flag(0.1):
        kw["noise"] = hostile(d, np.zeros((n, m)))
    call("simulate_winch_loop", pk.control.simulate_winch_loop, hostile(d, t, p_mutate=0.15),
         hostile(d, ld[:, 0] if m == 1 and d.flag() else ld, p_mutate=0.15), _gains(d, m), _winch(d), **kw)


@entry("cable.tension.distribute", 0.5)
def _(d):
    n, m = d.choice([0, 1, 3]), d.choice([6, 8])
    r = IPA if m == 8 else FAST_EA
    P = np.tile(r.home, (max(n, 1), 1))[:n] if n else np.zeros((0, 6))
    J = r.jacobian(P) if n else np.zeros((0, m, 6))
    w = np.tile([0, 0, -r.weight, 0, 0, 0.0], (n, 1))
    call("cable.tension.distribute", pk.cable.tension.distribute, hostile(d, J), hostile(d, w),
         hostile(d, np.asarray(d.choice([0.0, 1.0, np.zeros(m)])), p_mutate=0.2),
         hostile(d, np.asarray(d.choice([200.0, 5e6, np.full(m, 1e4)])), p_mutate=0.2),
         method=d.text(["auto", "closed-form", "improved", "qp", "lp-sum", "lp-max"]),
         fallback=d.text(["qp", "lp-sum", "lp-max", None]), rtol=d.opt([1e-9, 1e-3]), threads=d.threads())


@entry("examples")
def _(d):
    if d.flag(0.3):
        call("examples", pk.examples)
        return
    names = list(pk.examples())
    name = d.opt(names, ["caspr:", "caspr:nope", "wirex:../../etc/passwd", "caspr:../caspr/IPAnema_2", ":",
                         "wirex:", "CASPR:IPAnema_2", "caspr:IPAnema_2/../IPAnema_2"], 0.4)
    st_, r = call("load_robot(example)", pk.load_robot, name, allow=(FileNotFoundError,))
    if st_ == "ok":
        call("load_robot(example).ik_full", r.ik_full, r.home, check=checker(single=True, allow=("chain",)))


# --- geometry, configuration ---------------------------------------------------------------------

@entry("geometry")
def _(d):
    g = pk.geometry
    R0 = g.rotation_zyx(0.3, -0.2, 0.1)
    fn = d.choice(["rotation_zyx", "pose_to_rotation", "rotation_to_zyx", "rotvec_to_matrix", "matrix_to_rotvec",
                   "pose_error", "skew"])
    if fn == "rotation_zyx":
        args = [hostile(d, np.asarray(v)) for v in (0.3, -0.2, 0.1)]
    elif fn in ("pose_to_rotation",):
        args = [hostile(d, FAST.home)]
    elif fn in ("rotation_to_zyx", "matrix_to_rotvec"):
        args = [hostile(d, R0)]
    elif fn == "rotvec_to_matrix":
        args = [hostile(d, np.array([0.1, 0.2, 0.3]))]
    elif fn == "pose_error":
        args = [hostile(d, FAST.home), hostile(d, FAST.home)]
    else:
        args = [hostile(d, np.array([1.0, 2.0, 3.0]))]
    call(f"geometry.{fn}", getattr(g, fn), *args)


@entry("set_threads")
def _(d):
    old = pk.config.get_threads()
    try:
        call("set_threads", pk.set_threads, d.opt(THREADS_VALID[1:], THREADS_HOSTILE, 0.6))
        assert 0 <= pk.config.get_threads() <= MAX_THREADS
    finally:
        pk.set_threads(old)


# --- command line --------------------------------------------------------------------------------

POSE_TOKENS = ["0", "-150", "1e3", "nan", "inf", "-inf", "1e999", "0x10", "1_000", ";", ",", "", " ", "a", "١٢",
               "--", "-", "1,2", "1;2", "\x00", "1e-400", "5e-324", "+1", ".5", "1.", "e5"]


def _cli_argv(d):
    cmd = d.choice(["info", "ik", "ik", "analyze", "reproduce", "bogus", "", "--help", "-h"])
    robot = d.choice(["fast-2001", "h4-chapter", "nope", "", str(DATA / "caspr" / "IPAnema_2"),
                      str(_tmpdir() / "missing.toml"), str(_hostile_file(d))])
    if cmd == "ik":
        k = d.choice([0, 1, 4, 6, 7, 12])
        toks = [d.choice(POSE_TOKENS[:3]) if d.flag(0.7) else d.choice(POSE_TOKENS) for _ in range(k)]
        return ["ik", robot] + toks
    if cmd == "info":
        return ["info", robot] + d.choice([[], ["extra"]])
    if cmd in ("analyze", "reproduce"):
        plain = _tmpdir() / "plain_file"
        plain.write_text("x")
        out = d.choice(["", " ", str(plain / "sub"), str(plain), "\x00"])  # never a usable folder: stays fast
        args = [cmd] + ([robot] if cmd == "analyze" else []) + ["--out", out, "--no-progress"]
        return args + d.choice([[], ["--quick"]])
    return [cmd] if cmd else []


@entry("cli.main", 0.7)
def _(d):
    argv = _cli_argv(d)

    def run():
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                rc = cli.main(argv)
            except SystemExit as exc:  # argparse: usage errors exit 2, --help exits 0
                rc = ("exit", exc.code)
        return rc, out.getvalue(), err.getvalue()

    def chk(o):
        rc, out, err = o
        if isinstance(rc, tuple):
            assert rc[1] in (0, 2), f"SystemExit({rc[1]!r})"
            return
        assert rc in (0, 1, 2), f"exit code {rc!r}"
        if rc:
            assert err.startswith("error:") or "error" in err, f"exit {rc} without an error message: {err!r}"
        else:
            assert out.strip(), f"exit 0 without output for {argv}"
            assert "Traceback" not in err

    call("cli.main", run, check=chk)


# --- hostile robot files ---------------------------------------------------------------------------

def _templates():
    tmp = _tmpdir() / "templates"
    tmp.mkdir(exist_ok=True)
    FAST_EA.to_toml(tmp / "cable.toml")
    H4C.to_toml(tmp / "h4.toml")
    cab = DATA / "caspr" / "IPAnema_2"
    return {"cable.toml": (tmp / "cable.toml").read_bytes(), "h4.toml": (tmp / "h4.toml").read_bytes(),
            "_cables.xml": (cab / "IPAnema_2_cables.xml").read_bytes(),
            "_bodies.xml": (cab / "IPAnema_2_bodies.xml").read_bytes(),
            ".wcrfx": (DATA / "wirex" / "IPAnema2.wcrfx").read_bytes()}


TEMPLATES = _templates()
NUM_RE = re.compile(rb"-?\d+(\.\d+)?(e-?\d+)?")
HOSTILE_TOKENS = [b"nan", b"inf", b"-inf", b"1e999", b"-0", b"1" + b"0" * 400, b"x", b"true", b"[]", b"{}", b'"1"',
                  b"0x10", b"1_000", b"\xff", b"\x00", b"[[[[1]]]]", b"5e-324", b"-1e308", b"", b"1.", b"&amp;",
                  b"&lol;", b"]]>", b"<x/>"]
_FILE_N = [0]


def _mutate_bytes(d, data, xml):
    for _ in range(d.choice([1, 1, 2, 3])):
        m = d.choice(["number", "number", "truncate", "drop_line", "dup_line", "insert", "key", "nest", "entity",
                      "encoding"] if xml else ["number", "number", "truncate", "drop_line", "dup_line", "insert",
                                                "key", "nest", "table"])
        lines = data.split(b"\n")
        if m == "number":
            nums = list(NUM_RE.finditer(data))
            if nums:
                k = nums[d.int(0, len(nums) - 1)]
                data = data[:k.start()] + d.choice(HOSTILE_TOKENS) + data[k.end():]
        elif m == "truncate":
            data = data[:d.int(0, len(data))]
        elif m == "drop_line" and lines:
            i = d.int(0, len(lines) - 1)
            data = b"\n".join(lines[:i] + lines[i + 1:])
        elif m == "dup_line" and lines:
            i = d.int(0, len(lines) - 1)
            data = b"\n".join(lines[:i + 1] + lines[i:])
        elif m == "insert":
            i = d.int(0, len(data))
            data = data[:i] + d.choice(HOSTILE_TOKENS + [b"\n", b"=", b"\"", b"<", b">", b"'''", b"\xc3("]) + data[i:]
        elif m == "key":
            data = data.replace(d.choice([b"mass", b"base", b"kind", b"cable", b"link", b"attachment", b"location",
                                          b"platform", b"rod_lengths", b"chain"]), d.choice([b"", b"x", b"mass"]), 1)
        elif m == "nest":
            depth = d.choice([10, 200, 1000, 5000])
            data += (b"\nzz = " + b"[" * depth + b"]" * depth) if not xml else \
                data.replace(b"</", b"<a>" * depth + b"</a>" * depth + b"</", 1)
        elif m == "table":
            data += d.choice([b"\n[limits]\nq_min = \"x\"\n", b"\n[[base]]\n", b"\nkind = \"h4\"\n",
                              b"\nlimits = { bogus = 1 }\n"])
        elif m == "entity":
            decl = d.choice([b'<!DOCTYPE r [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;&lol;&lol;">]>',
                             b'<!DOCTYPE r [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>',
                             b'<!DOCTYPE r SYSTEM "http://127.0.0.1:9/x.dtd">',
                             b'<!DOCTYPE r [<!ENTITY % p SYSTEM "file:///etc/passwd"> %p;]>'])
            i = data.find(b"?>")
            data = data[:i + 2] + b"\n" + decl + data[i + 2:] if i >= 0 else decl + data
            if d.flag():
                data = data.replace(b"<location>", b"<location>&lol2;", 1)
        elif m == "encoding":
            data = re.sub(rb'encoding="[^"]*"', b'encoding="' + d.choice([b"klingon", b"utf-16", b"ascii", b"x"]) + b'"',
                          data, 1)
    return data


def _hostile_file(d):
    """Write a mutated robot file (TOML, CASPR pair or WireX) into a fresh folder; returns
    the path to load."""
    kind = d.choice(["cable.toml", "h4.toml", "caspr", ".wcrfx"])
    _FILE_N[0] += 1
    folder = _tmpdir() / f"f{_FILE_N[0]}"
    folder.mkdir()
    if kind == "caspr":
        which = d.choice(["_cables.xml", "_bodies.xml"])
        for part in ("_cables.xml", "_bodies.xml"):
            data = TEMPLATES[part]
            if part == which:
                data = _mutate_bytes(d, data, True)
            (folder / f"r{part}").write_bytes(data)
        return d.choice([folder, folder / "r_cables.xml", folder / "r_bodies.xml"])
    data = _mutate_bytes(d, TEMPLATES[kind], kind == ".wcrfx")
    path = folder / ("robot.toml" if kind.endswith(".toml") else "robot.wcrfx")
    path.write_bytes(data)
    return path


@entry("load_robot(mutated file)", 1.5)
def _(d):
    path = _hostile_file(d)
    st_, r = call("load_robot(mutated file)", pk.load_robot, path, budget=FILE_BUDGET)
    if st_ == "ok":  # still a valid file: the robot must work
        call("load_robot(mutated file).ik", r.ik_full, r.home, check=checker(single=True, allow=("chain",)))


# ---------------------------------------------------------------------------------------
# the generated tests: one per entry point
# ---------------------------------------------------------------------------------------

@pytest.fixture(scope="module", autouse=True)
def _bounded_memory():
    """Cap the address space so that an unbounded allocation fails with MemoryError (a
    contract failure) instead of exhausting the shared machine."""
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    vm = 0
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmSize:"):
                vm = int(line.split()[1]) * 1024
    cap = vm + (8 << 30)
    if hard != resource.RLIM_INFINITY:
        cap = min(cap, hard)
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    yield
    resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def _make_test(name, fn, factor):
    n = max(5, int(round(N_EXAMPLES * factor)))

    @settings(max_examples=n, deadline=None, suppress_health_check=list(HealthCheck), **RANDOM_SEEDS)
    @given(data=st.data())
    def test(data):
        fn(D(data))

    test.__name__ = "test_fuzz_" + re.sub(r"\W+", "_", name).strip("_")
    test.__qualname__ = test.__name__
    test.__doc__ = f"Hostile arguments to {name} keep the contract (module docstring)."
    return test


for _name, (_fn, _factor) in list(ENTRIES.items()):
    _t = _make_test(_name, _fn, _factor)
    assert _t.__name__ not in globals(), _t.__name__
    globals()[_t.__name__] = _t
del _name, _fn, _factor, _t


# ---------------------------------------------------------------------------------------
# regression cases of the defects the campaign found and this branch fixed
# ---------------------------------------------------------------------------------------

def _raises(exc_type, fn, *args, **kw):
    """``fn`` raises ``exc_type`` (a ParakinError subclass) with a message naming ``name``
    when given."""
    name = kw.pop("_names", None)
    with pytest.raises(exc_type) as ei:
        fn(*args, **kw)
    assert str(ei.value).strip()
    if name:
        assert name in str(ei.value), str(ei.value)
    return ei.value


def test_regression_int_beyond_float_range_is_an_input_error():
    """10**400 (a Python int) in an array argument raised OverflowError."""
    _raises(E.InputError, FAST.ik, [10**400, 0, 0, 0, 0, 0], _names="pose")
    _raises(E.ModelError, pk.CableRobot, FAST.base, FAST.platform, 1.0, home=[10**400, 0, 0, 0, 0, 0],
            _names="home")
    _raises(E.ModelError, pk.H4, H4C.rail_origins, [10**400] * 4, 6.0, 6.0)


@pytest.mark.parametrize("bad", [np.array([1, 2]), "yes", None, 2, math.nan])
def test_regression_yes_no_options_are_validated(bad):
    """``return_status=np.array([1, 2])`` raised numpy's "truth value is ambiguous"
    ValueError; strings and None were silently taken as True/False."""
    P = np.tile(FAST.home, (2, 1))
    _raises(E.InputError, FAST.ik_jacobian, P, return_status=bad, _names="return_status")
    _raises(E.InputError, FAST.jacobian, P, return_status=bad, _names="return_status")
    _raises(E.InputError, FAST.det_j2, P, return_status=bad, _names="return_status")
    _raises(E.InputError, IPA.capacity_margin, IPA.home, -np.ones(6), np.ones(6), return_status=bad,
            _names="return_status")
    _raises(E.InputError, FAST.catenary_statics, P, warm_start=bad, _names="warm_start")
    _raises(E.InputError, H4C.governing_lines, H4C.home, return_status=bad, _names="return_status")
    _raises(E.InputError, H4C.fk, np.zeros(4), realizable=bad, _names="realizable")
    _raises(E.InputError, H4C.workspace, [0.0], [0.0], [-42.0], [0.0], require_conditions=bad,
            _names="require_conditions")
    _raises(E.ModelError, pk.H4, H4C.rail_origins, H4C.rod_lengths, 6.0, 6.0, check_architecture=bad,
            _names="check_architecture")
    # the documented values keep working
    assert len(FAST.jacobian(P, return_status=True)) == 2
    assert len(FAST.jacobian(P, return_status=np.bool_(False))) == 2  # (2, 6, 6) array


@pytest.mark.parametrize("bad", [None, 1, b"robot.toml", "", " ", "a\x00b.toml"])
def test_regression_to_toml_rejects_non_paths(bad):
    """``robot.to_toml(None)`` / ``(1)`` / ``(b"x")`` raised pathlib's TypeError, a NUL
    character numpy's ValueError."""
    _raises(E.InputError, FAST.to_toml, bad)
    _raises(E.InputError, H4C.to_toml, bad)


def test_regression_load_robot_overlong_name():
    """A 5000-character name raised OSError(ENAMETOOLONG) from ``Path.exists``."""
    _raises(E.RobotFileError, pk.load_robot, "a" * 5000, _names="cannot access")
    _raises(E.InputError, pk.load_robot, "a\x00b")
    with pytest.raises(FileNotFoundError):
        pk.load_robot("no-such-robot.toml")


def test_to_toml_unwritable_target_raises_oserror(tmp_path):
    """Documented: a target that cannot be written raises the operating system's error."""
    with pytest.raises(OSError):
        FAST.to_toml(tmp_path / "missing" / "x.toml")
    FAST.to_toml(tmp_path / "x.toml")
    assert np.array_equal(pk.load_robot(tmp_path / "x.toml").base, FAST.base)


@pytest.mark.parametrize("bad", [["exact"], {"a": 1}, None, 1.5])
def test_regression_tension_distribution_method_must_be_a_name(bad):
    """``method=['newton']`` raised "unhashable type: 'list'" (a TypeError)."""
    _raises(E.InputError, IPA.tension_distribution, IPA.home, None, bad, _names="method")
    _raises(E.InputError, IPA.tension_distribution, IPA.home, None, "auto", fallback=[1], _names="fallback")


def test_regression_sag_effect_singular_row_is_nan():
    """A batch with one pose of singular J (platform in the anchor plane) raised numpy's
    LinAlgError for the whole batch; now that row is NaN and the others are computed."""
    P = np.array([FAST.home, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]])
    assert np.linalg.det(FAST.jacobian(P[1])) == 0.0  # exactly singular
    r = FAST.sag_effect(P)
    assert np.isnan(r.pose_error_linear[1]).all()
    assert np.isfinite(r.pose_error_linear[0]).all()
    # the regular row is the first-order pose error -J⁻¹ δl (Su Eq. 13 into Eq. 49)
    np.testing.assert_allclose(r.pose_error_linear[0], -np.linalg.solve(FAST.jacobian(P[0]), r.delta_l[0]))


@pytest.mark.parametrize("bad", ["x", {1, 2}, 1j, Ellipsis, [1.0], 10**400, math.nan])
def test_regression_h4_real_options_are_validated(bad):
    """Real-valued H4 options went through ``float()``: strings, None, sets, complex
    numbers and huge ints raised TypeError / ValueError / OverflowError, and a zero
    characteristic length ZeroDivisionError."""
    P = np.tile(H4C.home, (2, 1))
    _raises(E.InputError, H4C.singularities, P, rank_rtol=bad, _names="rank_rtol")
    _raises(E.InputError, H4C.singularities, P, meet_atol=bad, _names="meet_atol")
    _raises(E.InputError, H4C.singularities, P, serial_tol=bad, _names="serial_tol")
    _raises(E.InputError, H4C.fk_polynomial, np.zeros(4), theta0=bad, _names="theta0")
    _raises(E.InputError, H4C.lcaa_map, [0.0], [0.0], theta=bad, _names="theta")
    _raises(E.InputError, H4C.lcaa_map, [0.0], [0.0], z=bad, _names="z")
    _raises(E.InputError, H4C.constraint_surface, [0.0], [0.0], n_theta=8, z=bad, _names="z")
    _raises(E.InputError, H4C.constraint_surface, [0.0], [0.0], n_theta=8, max_roots=bad, _names="max_roots")
    _raises(E.InputError, H4C.manipulability, H4C.home, bad, _names="length")
    _raises(E.InputError, H4C.condition_number, H4C.home, bad, _names="length")
    _raises(E.InputError, H4C.homogenised_inverse_jacobian, H4C.home, bad, _names="length")
    _raises(E.InputError, H4C.is_isotropic, H4C.home, None, bad, _names="tol")
    _raises(E.InputError, H4C.project_to_singularity, H4C.home, tol=bad, _names="tol")
    _raises(E.InputError, H4C.monte_carlo_accuracy, H4C.home, n=5, requirement_rms=bad, _names="requirement_rms")
    _raises(E.InputError, FAST.monte_carlo_accuracy, FAST.home, n=5, tolerance_factor=bad, _names="tolerance_factor")
    _raises(E.ModelError, pk.H4.inclined_rails, bad)
    _raises(E.ModelError, pk.H4Limits, cone_max=bad)
    _raises(E.InputError, H4C.singularities, P, rank_rtol=None, _names="rank_rtol")  # None is no tolerance


@pytest.mark.parametrize("length", [0, 0.0, -1.0, 5e-324, math.inf])
def test_regression_characteristic_length_must_be_positive(length):
    """``manipulability(pose, 0)`` raised ZeroDivisionError; 5e-324 gave 1/L = inf."""
    _raises(E.InputError, H4C.manipulability, H4C.home, length, _names="length")


def test_regression_h4_option_shapes_and_choices():
    """``ord='x'`` raised numpy's ValueError, ``free=3`` "int is not iterable",
    ``bounds=None`` "NoneType is not subscriptable", a non-string chain AttributeError,
    ``chains=None`` TypeError, ``percentiles=(101,)`` numpy's ValueError."""
    _raises(E.InputError, H4C.condition_number, H4C.home, None, "x", _names="ord")
    _raises(E.InputError, H4C.condition_number, H4C.home, None, 3, _names="ord")
    assert H4C.condition_number(H4C.home, None, np.inf) > 1.0
    _raises(E.InputError, H4C.project_to_singularity, H4C.home, free=3, _names="free")
    _raises(E.InputError, H4C.project_to_singularity, H4C.home, free=(0, 4), _names="free")
    _raises(E.InputError, H4C.project_to_singularity, H4C.home, maxiter=-1, _names="maxiter")
    _raises(E.InputError, H4C.optimal_characteristic_length, H4C.home, None, _names="bounds")
    _raises(E.InputError, H4C.optimal_characteristic_length, H4C.home, (10.0, 1.0), _names="bounds")
    _raises(E.InputError, H4C.mobility, None, _names="chains")
    _raises(E.InputError, H4C.mobility, (1, 2, 3, 4), _names="chains")
    _raises(E.InputError, H4C.mobility, "P-U-U", _names="chains")
    _raises(E.InputError, H4C.mobility, ("P-(S-S)99999999999",) * 4, _names="chains")  # was a huge list
    assert H4C.mobility().mobility == 4  # the chapter's count (Eq. 1)
    _raises(E.InputError, FAST.monte_carlo_accuracy, FAST.home, n=5, percentiles=(101.0,), _names="percentiles")
    _raises(E.InputError, FAST.monte_carlo_accuracy, FAST.home, n=5, percentiles="50", _names="percentiles")
    _raises(E.ModelError, pk.H4Limits, check_cone="x")
    _raises(E.ModelError, pk.H4.inclined_rails, 20.0, FAST, _names="base")


def test_regression_h4_maps_bound_their_size():
    """``lcaa_map`` / ``constraint_surface`` allocate nx × ny (× n_theta) poses at once:
    a size beyond the limit is an InputError naming it, not a MemoryError."""
    x = np.linspace(-10, -9, 5000)
    _raises(E.InputError, H4C.lcaa_map, x, x, _names="poses")
    _raises(E.InputError, H4C.constraint_surface, x[:200], x[:200], n_theta=721, _names="poses")


def test_regression_trajectory_sample_counts_are_bounded():
    """A tiny ``dt`` or a huge move built the sample array first: numpy's MemoryError
    ("Unable to allocate 142 PiB"), "Maximum allowed size exceeded", or an OverflowError
    from int(inf). Now an InputError names the sample count before allocating."""
    tr = pk.Trajectory([0.0, 10.0], np.tile(FAST.home, (2, 1)))
    _raises(E.InputError, tr.resample, 1e-12, _names="samples")
    _raises(E.InputError, tr.resample, [0.1], _names="dt")
    _raises(E.InputError, pk.point_to_point, FAST.home, FAST.home + 1e6, 1e-9, 1.0, 0.1, _names="samples")
    _raises(E.InputError, pk.point_to_point, FAST.home, FAST.home + 1.0, 1.0, 1.0, 1e-300, _names="samples")
    _raises(E.InputError, pk.point_to_point, FAST.home, FAST.home + 1.0, 5e-324, 1.0, 0.1, _names="vmax")
    _raises(E.InputError, pk.point_to_point, FAST.home, FAST.home + 1.0, 1.0, 1.0, "x", _names="dt")
    assert len(pk.point_to_point(FAST.home, FAST.home + 1.0, 1.0, 1.0, 2**64).times) == 2  # dt > duration
    _raises(E.InputError, pk.fast_2001_motion, 200.0, 1e-12, _names="samples")
    _raises(E.InputError, pk.fast_2001_motion, math.inf, 0.1, _names="t_end")
    _raises(E.InputError, pk.fast_2001_motion, {}, 0.1, _names="t_end")
    _raises(E.InputError, tr.pose, "x", _names="t")
    # documented sampling is unchanged: 0, dt, ..., t_end
    m = pk.fast_2001_motion(200.0, 0.1)
    assert len(m) == 2001 and m.times[-1] == pytest.approx(200.0)
    p2p = pk.point_to_point(np.zeros(4), np.ones(4), 1.0, 1.0, 0.1)
    assert p2p.times[0] == 0.0 and p2p.duration == pytest.approx(2.0)  # triangle: 2 sqrt(1/a)


@pytest.mark.parametrize("bad", ["1.0x", {1.0, 2.0}, b"\x00" * 24, [[1.0, 2.0], [3.0]], (x for x in [1.0])])
def test_regression_geometry_rejects_non_arrays(bad):
    """The rotation helpers used ``np.asarray(x, float)``: strings, sets, bytes, ragged
    lists and generators raised TypeError / ValueError."""
    g = pk.geometry
    _raises(E.InputError, g.skew, bad)
    _raises(E.InputError, g.rotation_zyx, bad, 0.0, 0.0)
    _raises(E.InputError, g.pose_to_rotation, bad)
    _raises(E.InputError, g.rotation_to_zyx, bad)
    _raises(E.InputError, g.matrix_to_rotvec, bad)
    _raises(E.InputError, g.rotvec_to_matrix, bad)
    _raises(E.InputError, g.pose_error, bad, FAST.home)


def test_regression_geometry_shapes_that_do_not_broadcast():
    g = pk.geometry
    _raises(E.ShapeError, g.rotation_zyx, np.zeros(2), np.zeros(3), 0.0)
    _raises(E.ShapeError, g.pose_error, np.zeros((2, 6)), np.zeros((3, 6)))
    _raises(E.InputError, g.rotation_to_zyx, np.eye(3), tol="x", _names="tol")
    # the documented conventions hold: R = Rz(a) Ry(b) Rx(g) and back
    ang = np.array([0.3, -0.2, 0.1])
    np.testing.assert_allclose(g.rotation_to_zyx(g.rotation_zyx(*ang)), ang, atol=1e-15)


@pytest.mark.parametrize("bad", [None, 1, 1.5, b"fast-2001", ["fast-2001"], True])
def test_regression_preset_name_must_be_a_string(bad):
    """``pk.preset(None)`` raised AttributeError ("'NoneType' object has no attribute
    'lower'"), ``pk.preset(b"...")`` TypeError."""
    _raises(E.InputError, pk.preset, bad, _names="preset")
    with pytest.raises(KeyError):  # documented for an unknown name
        pk.preset("no-such-robot")


def test_regression_scan_metrics_and_registry_arguments():
    """``scan(..., metrics=None)`` / ``metrics=5`` raised "object is not iterable";
    ``register_metric(['a'], ...)`` "unhashable type: 'list'"."""
    for bad in (None, 5, 1.5, {"det"}):
        _raises(E.InputError, pk.scan, FAST, FAST.home[None], bad, progress=False, _names="metrics")
    _raises(E.InputError, pk.register_metric, ["a"], "cable", lambda P: P[:, 0], _names="name")
    _raises(E.InputError, pk.register_metric, "fuzz_reg", ["cable"], lambda P: P[:, 0], _names="kind")
    _raises(E.InputError, pk.register_metric, "fuzz_reg", "cable", "not callable", _names="fn")
    _raises(E.InputError, pk.register_metric, "fuzz_reg", "cable", rust=5, _names="rust")
    assert "fuzz_reg" not in pk.scans.metrics_for("cable")


def test_regression_batched_outputs_without_status_hold_no_infinity():
    """``cr.ik`` / ``cr.ik_jacobian`` (no status returned) gave infinite lengths for a
    pose whose lengths overflow (1e155 m), ``h4.ball_joints`` infinite joints for a
    non-finite row: such rows are NaN now (their status, in ``ik_full``, is not OK)."""
    P = np.array([[1e155, 0, 0, 0, 0, 0], FAST.home, [np.inf, 0, 0, 0, 0, 0]])
    st = FAST.ik_full(P).status
    assert st[0] != pk.Status.OK and st[1] == pk.Status.OK and st[2] == pk.Status.INVALID_INPUT
    L = FAST.ik(P)
    assert np.isnan(L[[0, 2]]).all()
    # row 1: |p + R b_i - a_i| at the home pose, computed independently
    np.testing.assert_allclose(L[1], np.linalg.norm(FAST.home[:3] + FAST.platform - FAST.base, axis=1), rtol=1e-14)
    L2, J2 = FAST.ik_jacobian(P)
    assert np.isnan(L2[0]).all() and np.isnan(J2[0]).all() and np.isfinite(J2[1]).all()
    B = H4C.ball_joints(np.array([[np.inf, 0, 0, 0], H4C.home]))
    assert np.isnan(B[0]).all() and np.isfinite(B[1]).all()


def test_regression_joint_velocity_overflow():
    """``h4.joint_velocity(pose, [1e308, ...])`` returned -inf for one pose."""
    _raises(E.InputError, H4C.joint_velocity, H4C.home, [1e308, 1e308, 0, 0], _names="overflow")
    qd = H4C.joint_velocity(np.tile(H4C.home, (2, 1)), np.array([[1e308, 1e308, 0, 0], [0, 0, 1.0, 0]]))
    assert np.isnan(qd[0]).all()
    np.testing.assert_allclose(qd[1], 1.0, rtol=1e-12)  # vertical rails, pure ż: every q̇_i = ż


# ---------------------------------------------------------------------------------------
# threads: results are bitwise identical for threads=1 and threads=2
# ---------------------------------------------------------------------------------------

def _same_bits(a, b, path="out"):
    """``a`` and ``b`` are bitwise identical (arrays byte for byte, NaN payloads included)."""
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        for f in dataclasses.fields(a):
            _same_bits(getattr(a, f.name), getattr(b, f.name), f"{path}.{f.name}")
    elif isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for k in a:
            _same_bits(a[k], b[k], f"{path}[{k!r}]")
    elif isinstance(a, (tuple, list)):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _same_bits(x, y, f"{path}[{i}]")
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape, path
        if a.dtype.kind == "O":
            assert a.tolist() == b.tolist(), path
        else:
            assert a.tobytes() == b.tobytes(), f"{path} differs between threads=1 and threads=2"
    elif isinstance(a, float):
        if path.endswith(".elapsed"):  # wall time, not a result
            return
        assert np.float64(a).tobytes() == np.float64(b).tobytes(), path
    else:
        assert a == b, path


def _batch(d, r, n_min=3, n_max=40):
    k = 6 if r.kind == "cable" else 4
    n = d.int(n_min, n_max)
    P = np.tile(r.home, (n, 1)) + d.rng.standard_normal((n, k)) * np.r_[np.full(3, scale(r) * 0.3),
                                                                          np.full(k - 3, 0.2)]
    if d.flag(0.3):
        P[d.int(0, n - 1)] = np.nan
    return P


def _threads_cases():
    """name -> builder(d, r, P) drawing every input first and returning ``f(threads)``."""

    def grid_scan(d, r, P):
        g = pk.grid(r, x=r.home[0] + np.linspace(-1, 1, d.int(2, 30)) * scale(r),
                    y=r.home[1] + np.linspace(-1, 1, 7) * scale(r))
        red, cs = d.choice([None, "summary"]), d.choice([7, 64])
        return lambda t: pk.scan(r, g, ["sigma_min", "cond"], reduce=red, chunk_size=cs, progress=False, threads=t)

    def mc(d, r, P):
        seed, method = d.int(0, 9), d.choice(["linear", "fk"])
        return lambda t: FAST.monte_carlo_accuracy(FAST.home, n=200, seed=seed, method=method, threads=t)

    def statics(d, r, P):
        Q, ws = _batch(d, FAST), d.choice([False, True])
        return lambda t: FAST.catenary_statics(Q, warm_start=ws, threads=t)

    def lsq(d, r, P, bounded):
        A = d.rng.standard_normal((d.int(1, 30), 8, 6) if bounded else (d.int(1, 30), 6, 8))
        b = d.rng.standard_normal(A.shape[1])
        if bounded:
            return lambda t: pk.bvls(A, b, -1.0, 1.0, threads=t)
        return lambda t: pk.nnls(A, b, threads=t)

    def h4(fn):
        def build(d, r, P):
            Q = _batch(d, H4C)
            return lambda t: fn(Q, t)
        return build

    def roots(d, r, P):
        C = d.rng.standard_normal((d.int(1, 30), d.int(2, 17)))
        return lambda t: pk.roots_full(C, threads=t)

    def real_roots(d, r, P):
        C = d.rng.standard_normal((d.int(1, 30), d.int(2, 17)))
        return lambda t: pk.real_roots(C, threads=t)

    box = np.r_[5, 5, 5, 1, 1, 1.0]

    def cap(d, r, P):
        Q = _batch(d, IPA)
        return lambda t: IPA.capacity_margin(Q, -box, box, threads=t, return_status=True)

    def dj2(d, r, P):
        Q = _batch(d, FAST)
        return lambda t: FAST.det_j2(Q, threads=t, return_status=True)

    return {
        "CableRobot.ik_full": lambda d, r, P: lambda t: r.ik_full(P, threads=t),
        "CableRobot.ik_jacobian": lambda d, r, P: lambda t: r.ik_jacobian(P, threads=t, return_status=True),
        "CableRobot.catenary_statics": statics,
        "CableRobot.force_feasibility": lambda d, r, P: lambda t: r.force_feasibility(P, threads=t),
        "CableRobot.capacity_margin": cap,
        "CableRobot.det_j2": dj2,
        "CableRobot.accuracy_bound": lambda d, r, P: lambda t: r.accuracy_bound(P, threads=t),
        "CableRobot.monte_carlo_accuracy": mc,
        "H4.ik_full": h4(lambda Q, t: H4C.ik_full(Q, threads=t)),
        "H4.fk": h4(lambda Q, t: H4C.fk(np.nan_to_num(H4C.ik(Q)), threads=t)),
        "H4.lcaa": h4(lambda Q, t: H4C.lcaa(Q, threads=t)),
        "H4.singularities": h4(lambda Q, t: H4C.singularities(Q, threads=t)),
        "H4.check_limits": h4(lambda Q, t: H4C.check_limits(Q, threads=t)),
        "H4.accuracy_bound": h4(lambda Q, t: H4C.accuracy_bound(Q, threads=t)),
        "roots_full": roots,
        "real_roots": real_roots,
        "nnls": lambda d, r, P: lsq(d, r, P, False),
        "bvls": lambda d, r, P: lsq(d, r, P, True),
        "scan": grid_scan,
        "H4.workspace": lambda d, r, P: lambda t: H4C.workspace(np.linspace(-20, 20, 9), np.linspace(-20, 20, 9),
                                                                np.linspace(-50, -30, 5), [0.0, 0.5], threads=t),
    }


THREADS_CASES = _threads_cases()


@settings(max_examples=max(20, N_EXAMPLES // 2), deadline=None, suppress_health_check=list(HealthCheck),
          **RANDOM_SEEDS)
@given(data=st.data())
def test_threads_bitwise_identical(data):
    """Valid random inputs: every batched entry point gives bitwise identical results with
    threads=1 and threads=2 (the inputs are drawn once and reused)."""
    d = D(data)
    name = d.choice(sorted(THREADS_CASES), label="entry")
    r = d.choice(CABLES)
    f = THREADS_CASES[name](d, r, _batch(d, r))  # every input drawn here, once
    out = []
    for t in (1, 2):
        st_, res = call(f"threads {name}", f, t)
        assert st_ == "ok", f"{name} failed on a valid input: {res!r}"
        out.append(res)
    _same_bits(out[0], out[1], name)


def test_regression_find_singularity_options():
    """``n_starts=1.5`` raised "'float' object cannot be interpreted as an integer",
    ``n_grid=-1`` a complex-power TypeError, a non-robot AttributeError."""
    lo, hi = FAST.home - 1.0, FAST.home + 1.0
    for kw, name in ((dict(n_starts=1.5), "n_starts"), (dict(n_grid=-1), "n_grid"), (dict(maxiter="x"), "maxiter"),
                     (dict(popsize=0), "popsize"), (dict(method="simplex"), "method"),
                     (dict(method="de", seed=-1), "seed")):
        _raises(E.InputError, pk.find_singularity, FAST, lo, hi, _names=name, **kw)
    _raises(E.InputError, pk.find_singularity, "robot", lo, hi, _names="robot")
    _raises(E.InputError, pk.find_singularity, FAST, lo, hi, ["det"], _names="metric")  # was "unhashable type"
    r = pk.find_singularity(H4C, H4C.home - [1, 1, 0, 0.1], H4C.home + [1, 1, 0, 0.1], n_grid=16, maxiter=20)
    assert r.value == abs(r.metric_value) and np.all(np.abs(r.pose - H4C.home) <= [1, 1, 0, 0.1])


# ---------------------------------------------------------------------------------------
# known defects outside this branch (Rust): strict xfails, one per KNOWN entry; a fix
# makes its test XPASS (a failure under strict=True): then drop the KNOWN entry too
# ---------------------------------------------------------------------------------------

def _no_panic(fn, *args, **kw):
    try:
        return fn(*args, **kw)
    except E.ParakinError:
        raise
    except BaseException as exc:  # PanicException is a BaseException: turn it into a plain failure
        pytest.fail(f"{type(exc).__name__}: {exc}")


def test_known_bvls_free_variables_do_not_panic():
    x, rnorm = _no_panic(pk.bvls, [[1.0, 1.0, 1.0]], [1.0], -np.inf, np.inf)
    assert abs(sum(x) - 1.0) < 1e-12 and rnorm < 1e-12  # any x with x1 + x2 + x3 = 1 is optimal


def test_known_nnls_is_scale_invariant():
    A = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    b = np.array([1.0, 2.0, 3.0])
    x, rnorm = pk.nnls(A * 1e200, b * 1e200)
    # the optimum of the unscaled problem is x = (0, 0.5): A[:, 1] / 2 = b exactly
    np.testing.assert_allclose(x, [0.0, 0.5], atol=1e-12)
    assert np.isfinite(rnorm)


def test_known_det_j2_nan_comes_with_a_status():
    v, st = FAST.det_j2(np.array([[0, 0, 0, 0, 5e-324, 0], [1e6, 0, 0, 0, 0, 0]]), return_status=True)
    assert not np.any(np.isnan(v) & (st == pk.Status.OK)), (v, st)


def test_known_roots_of_a_badly_scaled_quadratic():
    r = pk.roots_full([1.0, 1e100, 1e200])
    # exact roots: 1e100 (-1 ± i sqrt(3)) / 2, a complex pair
    ok = np.allclose(np.sort_complex(r.roots), 1e100 * np.array([-0.5 - 0.8660254037844386j,
                                                                  -0.5 + 0.8660254037844386j]), rtol=1e-12)
    assert ok or np.all(r.flags != 0), r


def test_known_catenary_statics_converged_is_finite():
    try:
        st = FAST.catenary_statics([0, 0, -1e6, 0, 0, 0])
    except E.ParakinError:
        return  # a typed refusal is fine too
    assert np.all(np.isfinite(st.V)) and np.all(np.isfinite(st.T_platform)), (st.converged, st.V)


def test_regression_accuracy_bound_overflow_is_reported():
    """The worst-case bound of tolerance 1e308 overflowed to inf with status OK: it is
    OUT_OF_BOUNDS per row (NaN), and one pose raises an InputError."""
    with pytest.raises(E.InputError, match="floating-point range"):
        FAST.accuracy_bound(FAST.home, 0.1, 1e308)
    b = FAST.accuracy_bound(np.tile(FAST.home, (2, 1)), 0.1, [1e308] * 6)
    assert np.all(b.status == pk.Status.OUT_OF_BOUNDS) and np.all(np.isnan(b.worst)), (b.status, b.worst)
    # the bound is linear in the tolerances: 1e300 is finite, 1e301 times that of 0.1
    b1, bk = FAST.accuracy_bound(FAST.home, 0.1, 0.1), FAST.accuracy_bound(FAST.home, 0.1, 1e300)
    np.testing.assert_allclose(bk.from_anchors, 1e301 * b1.from_anchors, rtol=1e-12)
    with pytest.raises(E.InputError, match="floating-point range"):
        H4C.accuracy_bound(H4C.home, 1e308, 1e308, 1e308)


def test_regression_catenary_cable_ok_state_is_finite():
    """c1 = -inf (k = 1e300) with state 'ok' for a tiny q; q = 0 gave k = inf, c1 = NaN
    with 'ok'. A straight (or straight to rounding) cable is 'taut' (length = chord);
    a buoyant cable (q < 0) has finite Eq. 5-6 parameters with k < 0."""
    r = pk.statics.catenary_cable(100.0, -5e10, 1.0, 1e-300)
    assert r["state"] == "taut" and r["length"] == pytest.approx(math.hypot(100.0, 5e10), rel=1e-15), r
    r0 = pk.statics.catenary_cable(300.0, -200.0, 1e4, 0.0)
    assert r0["state"] == "taut" and r0["V"] == pytest.approx(1e4 * 200 / 300, rel=1e-15)
    rb = pk.statics.catenary_cable(100.0, -50.0, 1e5, -61.6)
    assert rb["state"] == "ok" and rb["k"] < 0
    x = np.linspace(0.0, 100.0, 5)  # Eq. 5 through both anchors
    z = rb["k"] * np.cosh(x / rb["k"] + rb["c2"]) + rb["c1"]
    assert abs(z[0]) < 1e-6 and abs(z[-1] + 50.0) < 1e-6, z


def test_regression_capacity_margin_is_equivariant_under_uniform_weights():
    """Uniform weights 1e100 gave margin +inf with status OK (the facet volumes overflowed)."""
    P = np.r_[FAST_EA.home[:3], 0.78, 0.13, 0.26]
    c = np.array([0, 0, -FAST_EA.weight, 0, 0, 0.0])
    w = np.array([0.05, 0.05, 0.05, 0.005, 0.005, 0.005])
    s1, st1 = FAST_EA.capacity_margin(P, c - w, c + w, return_status=True)
    # weights W = k I scale the wrench zonotope and the box alike: the margin scales by k
    for k in (1e100, 1e-100):
        sk, stk = FAST_EA.capacity_margin(P, c - w, c + w, weights=np.full(6, k), return_status=True)
        assert stk == st1 and sk == pytest.approx(k * s1, rel=1e-9), (k, sk, stk, s1, st1)


def test_regression_lsq_solution_beyond_the_float_range_is_an_error():
    # min |1e-200 x - 1e200|: the exact solution x = 1e400 is not a double (was x = inf, OK)
    with pytest.raises(E.InputError, match="beyond the float range"):
        pk.nnls([[1e-200]], [1e200])
    with pytest.raises(E.InputError, match="beyond the float range"):
        pk.bvls([[1e-200]], [1e200], 0.0, np.inf)
    # one such problem in a batch is reported too
    with pytest.raises(E.InputError, match="beyond the float range"):
        pk.nnls(np.array([[[1.0]], [[1e-200]]]), np.array([[2.0], [1e200]]))
    # just inside the range the exact solution 1e300 comes back
    x, rnorm = pk.nnls([[1e-200]], [1e100])
    assert x[0] == pytest.approx(1e300, rel=1e-15) and rnorm == pytest.approx(0.0, abs=1e86)


def test_regression_force_feasibility_margin_is_finite_when_ok():
    """A singular pose (cond 1.6e54) with cond_max = 1e300 was 'feasible' with margin inf
    and status OK: the direct solve overflowed to NaN tensions, which min() skipped."""
    r = FAST.force_feasibility(np.array([[1e6, 0, 0, 0, -5e-324, 0]]), bounds=(1.0, 1e308), rtol=1e-15,
                               cond_max=1e300)
    assert not (r.status[0] == pk.Status.OK and not np.isfinite(r.margin[0])), (r.status, r.margin, r.verdict)


def test_regression_fk_track_start_angle_overflow():
    """fk_track from theta0 = 1.8e308 returned inf/NaN poses: the start angle counts
    modulo 2 pi (the reported angle keeps its turns)."""
    q = np.tile(H4C.ik(H4C.home), (5, 1))
    th = 1.79769313e308
    tr = H4C.fk_track(q, [0.0, -1.0, -5e-324, th])
    assert np.isfinite(tr.poses).all(), tr.poses[0]
    # the same track as from the start angle reduced mod 2 pi (numpy's remainder)
    red = H4C.fk_track(q, [0.0, -1.0, -5e-324, np.remainder(th + np.pi, 2 * np.pi) - np.pi])
    np.testing.assert_array_equal(tr.poses[:, :3], red.poses[:, :3])
    # three turns away: the same poses, three turns away
    tr3 = H4C.fk_track(q, np.r_[H4C.home[:3], H4C.home[3] + 6 * np.pi])
    np.testing.assert_allclose(tr3.poses[:, 3], H4C.home[3] + 6 * np.pi, atol=1e-9)


def test_regression_elastic_catenary_solve_denormal_span():
    """A denormal span panicked (f64::clamp with min > max)."""
    r = _no_panic(pk.statics.elastic_catenary_solve, 5e-324, -59.7, 1e16, 61.6, 1e18)
    assert int(r.status) in STATUS_CODES


HANG_CASE = """
import numpy as np, parakin as pk
f = pk.CableRobot.fast_2001()
r = pk.CableRobot(f.base, f.platform, 20000.0, f_max=5e6, home=[0, 0, -150, 0, 0, 0])
c = np.array([0, 0, -r.weight, 0, 0, 0.0]); w = np.array([0.05, 0.05, 0.05, 0.005, 0.005, 0.005])
try:
    r.capacity_margin([0, 0, -150, 0.78, 0.13, 0.26], c - w, c + w, weights=[1, 1, 1, 1e308, 1e308, 1], threads=1)
except pk.errors.InputError as exc:
    assert "weights" in str(exc), exc
    print("refused")
print("returned")
"""


def test_regression_capacity_margin_huge_weights_hang():
    """Weights (1, 1, 1, 1e308, 1e308, 1) at a rotated pose: the Rust kernel never returned
    (an unbounded SVD); now an InputError (a metric spanning more than 1e10). Run in a
    subprocess with a timeout so that a regression cannot block the suite."""
    import subprocess

    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(Path(pk.__file__).parents[1]),
                                                       os.environ.get("PYTHONPATH", "")]))
    try:
        out = subprocess.run([sys.executable, "-c", HANG_CASE], capture_output=True, text=True, timeout=60, env=env)
    except subprocess.TimeoutExpired:
        pytest.fail("capacity_margin did not return within 60 s (interpreter start-up included; the call takes milliseconds)")
    assert out.returncode == 0 and "refused" in out.stdout and "returned" in out.stdout, out.stderr[-2000:]


def test_known_table_matches_the_xfails():
    """Every KNOWN entry has its strict xfail above (ids appear in the reasons)."""
    import inspect

    src = inspect.getsource(sys.modules[__name__])
    for k in KNOWN:
        assert f'reason="{k.id}:' in src, k.id


# ---------------------------------------------------------------------------------------
# hostile robot files: every one is a RobotFileError within FILE_BUDGET seconds
# ---------------------------------------------------------------------------------------

_CABLE_TOML = TEMPLATES["cable.toml"].decode()


def _toml_with(**replace):
    """The cable TOML template with ``key = value`` lines replaced (value None: dropped)."""
    lines = []
    for line in _CABLE_TOML.splitlines():
        key = line.split("=")[0].strip()
        if key in replace:
            if replace[key] is not None:
                lines.append(f"{key} = {replace[key]}")
            continue
        lines.append(line)
    return "\n".join(lines) + "\n"


def _caspr_pair(folder, cables=None, bodies=None):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "r_cables.xml").write_bytes(TEMPLATES["_cables.xml"] if cables is None else cables)
    (folder / "r_bodies.xml").write_bytes(TEMPLATES["_bodies.xml"] if bodies is None else bodies)
    return folder / "r_cables.xml"


LAUGHS = (b'<?xml version="1.0"?>\n<!DOCTYPE lolz [<!ENTITY lol "lol">'
          + b"".join(b'<!ENTITY lol%d "%s">' % (i, (b"&lol%d;" % (i - 1) if i > 1 else b"&lol;") * 10)
                     for i in range(1, 10))
          + b']>\n<cables default_cable_set="x"><cable_set id="x">&lol9;</cable_set></cables>')
XXE = (b'<?xml version="1.0"?>\n<!DOCTYPE cables [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>\n'
       b'<cables><cable_set id="x">&xxe;</cable_set></cables>')
PARAM_XXE = (b'<?xml version="1.0"?>\n<!DOCTYPE cables [<!ENTITY % p SYSTEM "http://127.0.0.1:9/evil.dtd"> %p;]>\n'
             b"<cables/>")


def _hostile_files(tmp):
    """name -> path of a hostile robot file built in ``tmp``."""
    out = {}

    def toml(name, text):
        p = tmp / name / "robot.toml"
        p.parent.mkdir(parents=True)
        p.write_bytes(text if isinstance(text, bytes) else text.encode())
        out[name] = p

    toml("invalid_utf8", b"\xff\xfe\x00kind = \"cable\"\n" + TEMPLATES["cable.toml"])
    toml("utf8_in_key", _CABLE_TOML.replace("mass", "m\u00e4ss", 1))
    toml("nested_1000", _CABLE_TOML + "zz = " + "[" * 1000 + "]" * 1000 + "\n")
    toml("nested_tables_1000", _CABLE_TOML + "zz = " + "{a = " * 1000 + "1" + "}" * 1000 + "\n")
    toml("int_400_digits", _toml_with(mass="1" + "0" * 400))
    toml("int_in_array_400_digits", _toml_with(com="[0, 0, " + "9" * 400 + "]"))
    toml("mass_string", _toml_with(mass='"heavy"'))
    toml("mass_nan", _toml_with(mass="nan"))
    toml("mass_inf", _toml_with(mass="inf"))
    toml("base_string", _toml_with(base='"x"'))
    toml("base_ragged", _toml_with(base="[[1, 2, 3], [4, 5]]"))
    toml("base_deep", _toml_with(base="[[[[1.0]]]]"))
    toml("base_bools", _toml_with(base="[[true, false, true]]"))
    toml("base_table", _toml_with(base="{ a = 1 }"))
    toml("home_short", _toml_with(home="[1, 2]"))
    toml("f_max_bool", _toml_with(f_max="true"))
    toml("f_min_gt_f_max", _toml_with(f_min="1e9", f_max="1.0"))
    toml("missing_base", _toml_with(base=None))
    toml("missing_mass", _toml_with(mass=None))
    toml("missing_kind", _toml_with(kind=None))
    toml("kind_unknown", _toml_with(kind='"hexapod"'))
    toml("kind_h4_with_cable_keys", _toml_with(kind='"h4"'))
    toml("version_2", _toml_with(version="2"))
    toml("unknown_key", _CABLE_TOML + "bogus = 1\n")
    toml("duplicate_key", _CABLE_TOML + "mass = 2.0\n")
    toml("name_not_string", _toml_with(name="42"))
    toml("datetime_value", _toml_with(mass="1979-05-27T07:32:00Z"))
    toml("empty", "")
    toml("nul_bytes", b"\x00" * 100)
    toml("truncated", _CABLE_TOML[: len(_CABLE_TOML) // 2])
    toml("h4_limits_bad", TEMPLATES["h4.toml"].decode() + "\n[limits]\nq_min = \"x\"\n")
    toml("h4_limits_unknown", TEMPLATES["h4.toml"].decode().replace("limits = {", "limits = { bogus = 1, ", 1)
         if "limits = {" in TEMPLATES["h4.toml"].decode() else TEMPLATES["h4.toml"].decode() + "limits = { bogus = 1 }\n")
    big = tmp / "big_10MB" / "robot.toml"
    big.parent.mkdir()
    with open(big, "wb") as fh:
        fh.write(TEMPLATES["cable.toml"])
        fh.write((b"# " + b"x" * 1021 + b"\n") * (10 * 1024))
    out["big_10MB"] = big
    d = tmp / "dir_named_robot.toml" / "robot.toml"
    d.mkdir(parents=True)
    out["dir_named_robot.toml"] = d
    out["caspr_billion_laughs"] = _caspr_pair(tmp / "laughs", cables=LAUGHS)
    out["caspr_external_entity"] = _caspr_pair(tmp / "xxe", cables=XXE)
    out["caspr_parameter_entity"] = _caspr_pair(tmp / "pxxe", cables=PARAM_XXE)
    out["caspr_unknown_encoding"] = _caspr_pair(
        tmp / "enc", cables=b'<?xml version="1.0" encoding="klingon"?>\n' + TEMPLATES["_cables.xml"].split(b"?>", 1)[1])
    out["caspr_utf16_declared"] = _caspr_pair(
        tmp / "enc16", cables=b'<?xml version="1.0" encoding="utf-16"?>\n' + TEMPLATES["_cables.xml"].split(b"?>", 1)[1])
    out["caspr_truncated"] = _caspr_pair(tmp / "trunc", cables=TEMPLATES["_cables.xml"][:300])
    out["caspr_bodies_truncated"] = _caspr_pair(tmp / "btrunc", bodies=TEMPLATES["_bodies.xml"][:200])
    out["caspr_not_xml"] = _caspr_pair(tmp / "notxml", cables=b"\xff\xfe garbage \x00")
    out["caspr_deep"] = _caspr_pair(tmp / "deep", cables=b"<cables>" + b"<a>" * 100000 + b"</a>" * 100000 + b"</cables>")
    out["caspr_nan_location"] = _caspr_pair(
        tmp / "nanloc", cables=re.sub(rb"<location>[^<]*</location>", b"<location>nan 0 0</location>",
                                      TEMPLATES["_cables.xml"], count=1))
    out["caspr_one_cable"] = _caspr_pair(
        tmp / "one", cables=re.sub(rb"(<cable_ideal.*?</cable_ideal>)(.*)(</cable_set>)", rb"\1\3",
                                   TEMPLATES["_cables.xml"], flags=re.S))
    (tmp / "lonely").mkdir()
    (tmp / "lonely" / "r_cables.xml").write_bytes(TEMPLATES["_cables.xml"])
    out["caspr_missing_bodies"] = tmp / "lonely" / "r_cables.xml"
    w = tmp / "wirex_truncated.wcrfx"
    w.write_bytes(TEMPLATES[".wcrfx"][:500])
    out["wirex_truncated"] = w
    w = tmp / "wirex_laughs.wcrfx"
    w.write_bytes(LAUGHS.replace(b"cables", b"models"))
    out["wirex_billion_laughs"] = w
    w = tmp / "wirex_nan.wcrfx"
    w.write_bytes(re.sub(rb'x="[^"]*"', b'x="nan"', TEMPLATES[".wcrfx"], count=1))
    out["wirex_nan"] = w
    w = tmp / "robot.xyz"
    w.write_text("x")
    out["unsupported_suffix"] = w
    return out


HOSTILE_FILE_NAMES = [
    "big_10MB", "caspr_billion_laughs", "caspr_bodies_truncated", "caspr_deep", "caspr_external_entity",
    "caspr_missing_bodies", "caspr_nan_location", "caspr_not_xml", "caspr_one_cable", "caspr_parameter_entity",
    "caspr_truncated", "caspr_unknown_encoding", "caspr_utf16_declared", "datetime_value", "dir_named_robot.toml",
    "duplicate_key", "empty", "f_max_bool", "f_min_gt_f_max", "h4_limits_bad", "h4_limits_unknown", "home_short",
    "int_400_digits", "int_in_array_400_digits", "invalid_utf8", "kind_h4_with_cable_keys", "kind_unknown",
    "mass_inf", "mass_nan", "mass_string", "missing_base", "missing_kind", "missing_mass", "name_not_string",
    "base_bools", "base_deep", "base_ragged", "base_string", "base_table", "nested_1000", "nested_tables_1000",
    "nul_bytes", "truncated", "unknown_key", "unsupported_suffix", "utf8_in_key", "version_2", "wirex_billion_laughs",
    "wirex_nan", "wirex_truncated"]


@pytest.fixture(scope="module")
def hostile_files(tmp_path_factory):
    files = _hostile_files(tmp_path_factory.mktemp("hostile"))
    assert sorted(files) == sorted(HOSTILE_FILE_NAMES)
    return files


def _rejects(path, budget=FILE_BUDGET):
    t0 = time.monotonic()
    with _alarm(budget):
        try:
            r = pk.load_robot(path)
        except E.RobotFileError as exc:
            assert path.parent.name in str(exc), f"the message does not name the file: {exc}"
            r = exc
        except Hang:
            pytest.fail(f"{path}: not rejected within {budget} s")
    dt = time.monotonic() - t0
    assert dt < budget, f"{path}: took {dt:.2f} s"
    return r


@pytest.mark.parametrize("name", HOSTILE_FILE_NAMES)
def test_hostile_robot_file_is_rejected_quickly(hostile_files, name):
    STATS.calls += 1
    r = _rejects(hostile_files[name])
    assert isinstance(r, E.RobotFileError), f"{name}: loaded as {r!r}"
    if name == "caspr_external_entity":
        assert "root:" not in str(r)  # /etc/passwd was never read


def _symlink_or_skip(target, link):
    try:
        link.symlink_to(target)
    except (OSError, NotImplementedError) as exc:
        pytest.skip(f"symlinks not allowed here: {exc}")
    return link


@pytest.mark.parametrize("name", ["x.toml", "x_cables.xml", "x_bodies.xml", "x.wcrfx"])
def test_symlink_to_dev_zero_is_rejected_quickly(tmp_path, name):
    """A symlink to /dev/zero reports st_size 0 and never ends: the reader must stop at
    its size cap, fast."""
    if not os.path.exists("/dev/zero"):
        pytest.skip("no /dev/zero")
    STATS.calls += 1
    link = _symlink_or_skip("/dev/zero", tmp_path / name)
    if name.endswith(".xml"):
        other = name.replace("cables", "OTHER").replace("bodies", "cables").replace("OTHER", "bodies")
        (tmp_path / other).write_bytes(TEMPLATES["_" + other.split("_", 1)[1]])
    assert isinstance(_rejects(link), E.RobotFileError)


@pytest.mark.parametrize("name", ["x.toml", "x_cables.xml", "x.wcrfx"])
def test_fifo_is_rejected_without_blocking(tmp_path, name):
    """Opening a FIFO for reading blocks until a writer appears: the reader must refuse
    anything that is not a regular file instead of hanging."""
    if not hasattr(os, "mkfifo"):
        pytest.skip("no FIFOs")
    STATS.calls += 1
    p = tmp_path / name
    os.mkfifo(p)
    if name.endswith(".xml"):
        (tmp_path / "x_bodies.xml").write_bytes(TEMPLATES["_bodies.xml"])
    assert isinstance(_rejects(p), E.RobotFileError)


@pytest.mark.parametrize("bad", [None, 1, 1.5, b"robot.toml", ["robot.toml"], _Weird(), "", "a\x00.toml"])
def test_load_robot_non_path_argument_is_an_input_error(bad):
    STATS.calls += 1
    with pytest.raises(E.InputError):
        pk.load_robot(bad)


def test_regression_control_models_and_options_are_validated():
    """WinchModel('x' fields) raised "'>' not supported between str and int" (TypeError),
    an array field numpy's truth-value ValueError; tune_pid(winch='x') AttributeError,
    dt / delay / grid values went through float(); simulate_winch_loop's delay, noise and
    rates raised TypeError/ValueError; a reference of the wrong length a reshape error."""
    for kw, name in ((dict(tau="x"), "tau"), (dict(gain=np.array([1.0, 2.0])), "gain"), (dict(gain=0.0), "gain"),
                     (dict(kind=["velocity"]), "kind"), (dict(rate_limit=math.nan), "rate_limit"),
                     (dict(u_limit=-1.0), "u_limit")):
        _raises(E.InputError, pk.WinchModel, _names=name, **kw)
    assert pk.WinchModel(rate_limit=math.inf).rate_limit == math.inf  # unlimited stays allowed
    for kw, name in ((dict(delay=-1.0), "delay"), (dict(sigma_angle="x"), "sigma_angle"),
                     (dict(rate_filter=math.inf), "rate_filter")):
        _raises(E.InputError, pk.LaserModel, _names=name, **kw)
    _raises(E.InputError, pk.tune_pid, "x", delay=0.1, _names="winch")
    _raises(E.InputError, pk.tune_pid, None, delay=0.1, dt={1, 2}, _names="dt")
    _raises(E.InputError, pk.tune_pid, None, delay="x", _names="delay")
    _raises(E.InputError, pk.tune_pid, None, delay=0.1, method=["zn"], _names="method")
    _raises(E.InputError, pk.tune_pid, None, delay=0.1, method="grid", reference=lambda t: np.zeros(3),
            _names="reference")
    _raises(E.InputError, pk.tune_pid, None, delay=0.1, method="grid", t_end=1e9, dt=1e-3, _names="samples")
    t = np.arange(10) * 0.1
    ld = np.full(10, 100.0)
    g = pk.PIDGains(1.0)
    _raises(E.InputError, pk.control.simulate_winch_loop, t, ld, g, delay=_Weird(), _names="delay")
    _raises(E.InputError, pk.control.simulate_winch_loop, t, ld, g, sigma_length=[1.0], _names="sigma_length")
    _raises(E.InputError, pk.control.simulate_winch_loop, t, ld, g, seed=-1, _names="seed")
    _raises(E.InputError, pk.control.simulate_winch_loop, t, ld, g, noise="1.0x", _names="noise")
    _raises(E.InputError, pk.control.simulate_winch_loop, t, ld, g, rates_desired=np.zeros(3))
    _raises(E.InputError, pk.control.simulate_winch_loop, t, ["1.0x"] * 10, g, _names="lengths_desired")
    _raises(E.InputError, pk.control.simulate_winch_loop, t, ld, pk.PIDGains(kp="x"))
    # a valid loop still tracks a constant reference exactly
    r = pk.control.simulate_winch_loop(t, ld, g)
    np.testing.assert_allclose(r.lengths_actual, 100.0)


def test_regression_tension_distribute_arguments():
    """``distribute(..., threads=None)`` raised "int() argument must be ... not NoneType",
    a list method pyo3's TypeError, bounds of the wrong shape numpy's broadcast error."""
    J = IPA.jacobian(IPA.home[None])
    w = np.array([[0, 0, -IPA.weight, 0, 0, 0.0]])
    dist = pk.cable.tension.distribute
    assert dist(J, w, 0.0, 200.0, threads=None).status[0] == "optimal"
    _raises(E.InputError, dist, J, w, 0.0, 200.0, method=["qp"], _names="method")
    _raises(E.InputError, dist, J, w, 0.0, 200.0, fallback="exact", _names="fallback")
    _raises(E.InputError, dist, J, w, 0.0, 200.0, rtol="x", _names="rtol")
    _raises(E.InputError, dist, J, w, 0.0, 200.0, threads=math.nan, _names="threads")
    _raises(E.ShapeError, dist, J, w, np.zeros(3), 200.0, _names="f_min")
    _raises(E.InputError, dist, "J", w, 0.0, 200.0, _names="J")


def test_regression_scan_refuses_an_output_it_cannot_hold():
    """A full-output scan of 2**46 poses raised numpy's MemoryError ("Unable to allocate
    512 TiB") instead of a typed error naming the size; now it is refused before any
    allocation (reduced metrics need no per-pose memory and stay allowed)."""
    ax = np.linspace(-1.0, 1.0, 2**16)
    g = pk.grid(FAST, x=ax, y=ax, z=FAST.home[2] + np.linspace(-1, 1, 2**14))
    t0 = time.monotonic()
    _raises(E.InputError, pk.scan, FAST, g, ["det"], progress=False, _names="GiB")
    assert time.monotonic() - t0 < 1.0


def _scan_peak(n, chunk):
    import tracemalloc

    g = pk.grid(FAST, x=np.linspace(-10, 10, n))
    tracemalloc.start()
    try:
        r = pk.scan(FAST, g, ["det", "cond"], reduce="summary", chunk_size=chunk, progress=lambda done, tot: None,
                    threads=1)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert r.complete and r["det"].count == n
    return peak


def test_regression_reduced_scan_memory_does_not_grow_with_the_pose_count():
    """A reduced scan kept one accumulator per chunk and the list of every chunk's bounds
    (and summed them for each progress call): memory and time grew with N / chunk_size.
    Now the accumulators are merged as the chunks arrive."""
    small, large = _scan_peak(500, 1), _scan_peak(4000, 1)
    assert large < 1.5 * small + 200_000, (small, large)  # 8x the chunks, not 8x the memory


def test_regression_reduced_scan_is_unchanged_by_streaming_merges():
    """The streamed merge gives the same reductions as the full output (index order)."""
    P = np.tile(FAST.home, (300, 1)) + np.random.default_rng(5).standard_normal((300, 6)) * [20, 20, 20, .2, .2, .2]
    full = pk.scan(FAST, P, ["det"], chunk_size=7, progress=False)
    red = pk.scan(FAST, P, ["det"], reduce="summary", chunk_size=7, progress=False)
    v = full["det"]
    assert red["det"].min == np.nanmin(v) and red["det"].argmin == int(np.nanargmin(v))
    assert red["det"].max == np.nanmax(v) and red["det"].count == int(np.sum(~np.isnan(v)))


def test_regression_dask_scan_with_more_chunks_than_in_flight():
    """Dask scans submitted every chunk at once (one future per chunk, memory growing with
    N); now at most a window is in flight, and out-of-order results still merge in index
    order: bitwise identical to the local scan."""
    distributed = pytest.importorskip("distributed")
    P = np.tile(FAST.home, (400, 1)) + np.random.default_rng(3).standard_normal((400, 6)) * [20, 20, 20, .2, .2, .2]
    local = pk.scan(FAST, P, ["det", "cond"], reduce={"det": "summary"}, chunk_size=7, progress=False)
    with distributed.Client(processes=False, n_workers=2, threads_per_worker=1, dashboard_address=None) as client:
        remote = pk.scan(FAST, P, ["det", "cond"], reduce={"det": "summary"}, chunk_size=7, progress=False,
                         client=client)  # 58 chunks, a window of 16
    assert remote.complete and remote["cond"].tobytes() == local["cond"].tobytes()
    a, b = remote["det"], local["det"]
    assert (a.min, a.argmin, a.max, a.argmax, a.mean, a.count) == (b.min, b.argmin, b.max, b.argmax, b.mean, b.count)


def test_regression_ragged_times_and_singular_characteristic_length():
    """``Trajectory([[1, 2], [3]], ...)`` and ``point_to_point([[1, 2], [3]], ...)`` raised
    numpy's "inhomogeneous shape" ValueError (``np.shape`` of a ragged list);
    ``optimal_characteristic_length`` at a singular pose returned κ = inf."""
    _raises(E.InputError, pk.Trajectory, [[1.0, 2.0], [3.0]], np.zeros((2, 6)), _names="times")
    _raises(E.InputError, pk.Trajectory, [0.0, math.nan], np.zeros((2, 6)), _names="times")
    _raises(E.InputError, pk.point_to_point, [[1.0, 2.0], [3.0]], np.zeros(6), 1.0, 1.0, 0.1, _names="pose0")
    P, br = np.array([0.0, 0.0, -1e-300, 0.0]), [1, 1, -1, -1]  # symmetric layout, mixed branches: det J⁻¹ = 0
    assert np.linalg.det(H4S.inverse_jacobian(P, br)) == 0.0
    _raises(E.SingularityError, H4S.optimal_characteristic_length, P, branch=br)
    L, kappa = H4C.optimal_characteristic_length(H4C.home)
    assert kappa <= H4C.condition_number(H4C.home, L) + 1e-12 and kappa <= H4C.condition_number(H4C.home, 1.0)


def test_regression_accuracy_dp_and_extreme_profile_limits():
    """``accuracy_bound(pose, dl, dp={...}, dp_platform=..., dp_base=...)`` raised
    float()'s TypeError (``dp`` was only converted for the result); a large amax / jmax
    raised OverflowError (34, 'Numerical result out of range') in the double-S profile
    ((amax/jmax)**2): now the root is computed without overflow, and limits whose profile
    underflows (it would not cover the distance) raise InputError."""
    _raises(E.InputError, FAST.accuracy_bound, FAST.home, 0.1, {"x": 1}, dp_platform=0.01, dp_base=0.01,
            _names="dp")
    assert float(FAST.accuracy_bound(FAST.home).dp) == 0.01  # the tolerance as given
    _raises(E.InputError, pk.point_to_point, np.zeros(4), np.ones(4), 1e-200, 1e200, 0.1, 1e-300, _names="vmax")
    # jerk-limited, amax never reached: v = (sqrt(jmax)/2)^(2/3) and T = 4 sqrt(v/jmax) (Biagiotti §3.4)
    tr = pk.point_to_point(np.zeros(4), np.ones(4), 1.0, 1e200, 0.5, 1e-10)
    v = (np.sqrt(1e-10) / 2) ** (2 / 3)
    assert tr.duration == pytest.approx(4 * np.sqrt(v / 1e-10), rel=1e-9)
    tr = pk.point_to_point(np.zeros(4), np.ones(4), 1.0, 2.0, 0.01, 10.0)  # double-S, reachable limits
    assert np.all(np.abs(tr.pose_rates) <= 1.0 + 1e-9) and tr.poses[-1] == pytest.approx(np.ones(4))


def test_regression_control_delays_and_extreme_winches():
    """A laser delay of 1e308 s raised OverflowError (int(inf) in simulate_tracking, "int
    too big to convert" in simulate_winch_loop); tune_pid on a winch with tau = 1e308
    raised OverflowError (34) from sqrt(1 + (ω τ)²)."""
    t = np.arange(10) * 0.1
    r = pk.control.simulate_winch_loop(t, np.full(10, 100.0), pk.PIDGains(1.0), delay=1e308)
    # a delay longer than the run: the loop only ever sees the initial length, which is the
    # reference: nothing moves
    np.testing.assert_allclose(r.lengths_actual, 100.0)
    tr = pk.Trajectory(t, np.tile(H4C.home, (10, 1)))
    out = pk.simulate_tracking(H4C, tr, pk.PIDGains(1.0), laser=pk.LaserModel(delay=1e308))
    assert np.isfinite(out.pose_actual).all()
    _raises(E.InputError, pk.tune_pid, pk.WinchModel(tau=1e308, gain=5e-324), delay=0.1, _names="winch")
    ku, tu = pk.control.ultimate_point(pk.WinchModel(tau=1e300), 0.1)
    assert np.isfinite(ku) and np.isfinite(tu)
    # the velocity drive with tau = 0: atan(0) + ω L = π/2, K_u = ω / K
    ku, tu = pk.control.ultimate_point(pk.WinchModel(tau=0.0), 0.1)
    assert ku == pytest.approx(np.pi / 2 / 0.1) and tu == pytest.approx(2 * np.pi / (np.pi / 2 / 0.1))


def test_regression_tracking_seed_and_norm_order_types():
    """``simulate_tracking(..., seed=inf)`` raised OverflowError from int(inf);
    ``condition_number(pose, ord=Decimal(2))`` passed validation and then failed in numpy
    ("Invalid norm order for matrices")."""
    tr = pk.Trajectory([0.0, 0.1], np.tile(FAST.home, (2, 1)))
    for bad in (math.inf, math.nan, -1, 2**64, 1.5, "x"):
        _raises(E.InputError, pk.simulate_tracking, FAST, tr, seed=bad, _names="seed")
    k2 = H4C.condition_number(H4C.home)
    for o in (Decimal("2"), Fraction(2), np.float32(2.0), 2.0):
        assert H4C.condition_number(H4C.home, None, o) == k2
    J = H4C.inverse_jacobian(H4C.home)
    assert H4C.condition_number(H4C.home, None, Decimal("Infinity")) == pytest.approx(np.linalg.cond(J, np.inf))


def test_regression_workspace_voxel_overflow_and_short_tuning_run():
    """``h4.workspace(xs=[1e308, 20], ...)`` returned NaN volumes (an overflowing voxel
    times zero counts); ``tune_pid(method='grid', t_end=1e-300)`` raised IndexError (a
    run of one sample)."""
    _raises(E.InputError, H4C.workspace, [1e308, 20.0], [0.0, 20.0], [-42.0], [0.0], _names="voxel")
    ws = H4C.workspace([-1.0, 0.0, 1.0], [-1.0, 0.0, 1.0], [-42.0], [0.0])
    assert ws.voxel_volume == 1.0 and np.isfinite(ws.volume).all()
    _raises(E.InputError, pk.tune_pid, None, delay=0.1, method="grid", dt=0.01, t_end=1e-300, _names="t_end")


# ---------------------------------------------------------------------------------------
# the campaign's totals (keep this test last in the module)
# ---------------------------------------------------------------------------------------

def test_zz_campaign_summary(capsys):
    """Print the number of hostile calls and contract failures of this session (the
    thorough run's figure for the issue's closing note); no failure went unreported."""
    s = STATS
    lines = [f"fuzz campaign: {s.calls} hostile calls ({s.returned} returned, {s.raised} raised typed errors), "
             f"{s.failures} contract failures, {s.known} hits of {len(KNOWN_SEEN)} known defects "
             f"{dict(sorted(KNOWN_SEEN.items()))}; slowest call {s.slowest:.2f} s ({s.slowest_what}); "
             f"profile {'thorough' if THOROUGH else 'ci'}, {N_EXAMPLES} examples per entry point"]
    with capsys.disabled():
        print("\n" + "\n".join(lines))
    out = os.environ.get("PARAKIN_FUZZ_REPORT")
    if out:
        Path(out).write_text(lines[0] + "\n")
    assert s.failures == 0, lines[0]
