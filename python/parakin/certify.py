"""Certified answers over a box of poses (issue 14): ``pk.certify(robot, lo, hi, ...)``.

Branch-and-bound bisection over the box ``[lo, hi]``: every sub-box gets, per property, a
verdict *proved* (holds at every pose of the sub-box, shown in outward-rounded interval
arithmetic in the Rust core, ``rust/certify``), *violated* (a float witness pose inside
the sub-box violates it) or *undecided* (split along its widest dimension, relative to
the initial box, until ``min_width`` or the budget is reached). Volumes are summed per
verdict: ``res.fraction["nonsingular"]["proved"] == 0.997`` reads "proved on 99.7 % of
the volume". The work list is processed breadth first in a fixed order and every box is
evaluated independently, so the verdicts do not depend on the thread count.

A *violated* sub-box is one in which a violation was found (with its witness). Violated
boxes are split further like undecided ones (``refine_violated=True``) so that the
violated share shrinks towards the volume where the property fails, down to boxes of
``min_width``; it still over-estimates that volume (the witness, not the share, is the
proof). Ctrl-C (``KeyboardInterrupt``) stops the run
and returns the partial result, its unfinished boxes undecided and ``interrupted=True``.

Derivations: ``docs/derivations/intervals.md``.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from . import _core
from . import _validate as V
from .errors import InputError
from .h4.architecture import H4Limits, _CHECKS, _mount_normals

__all__ = ["CertifyResult", "certify", "PROPERTIES"]

#: Properties of cable robots, in the order of the Rust code arrays.
PROPERTIES = ("nonsingular", "lengths", "force_feasible")
H4_PROPERTIES = ("nonsingular", "constraint_nonsingular", "limits")
_NAMES = {0: "undecided", 1: "proved", 2: "violated"}
UNDECIDED, PROVED, VIOLATED, SKIPPED = 0, 1, 2, 3


@dataclass
class CertifyResult:
    """Outcome of :func:`certify`.

    ``verdict[prop]`` is "violated" when some sub-box holds a witness, "proved" when every
    sub-box is proved, else "undecided"; ``fraction[prop]`` maps each verdict to its share
    of the box volume (shares sum to 1); ``witness[prop]`` a pose (6,) for "violated"
    (else None). ``boxes`` holds the final sub-boxes: ``lo``, ``hi`` (n, k) and ``codes``
    (n, len(properties)) with 0 undecided, 1 proved, 2 violated.
    """

    properties: tuple
    verdict: dict
    fraction: dict
    witness: dict
    boxes: dict
    n_boxes: int
    elapsed: float
    budget: dict
    notes: dict = field(default_factory=dict)
    interrupted: bool = False

    def summary(self) -> str:
        lines = []
        for p in self.properties:
            f = self.fraction[p]
            s = f"{p}: {self.verdict[p]} (proved {100 * f['proved']:.4g} %, violated {100 * f['violated']:.4g} %, undecided {100 * f['undecided']:.4g} %)"
            if self.witness[p] is not None:
                s += f", witness {np.array2string(self.witness[p], precision=6)}"
            if p in self.notes:
                s += f" [{self.notes[p]}]"
            lines.append(s)
        lines.append(f"{self.n_boxes} boxes in {self.elapsed:.3g} s" + (" (interrupted)" if self.interrupted else "")
                     + (" (budget exhausted)" if self.budget.get("exhausted") else ""))
        return "\n".join(lines)

    __str__ = summary


def _box(lo, hi, k):
    lo = V.fixed(lo, (k,), "lo")
    hi = V.fixed(hi, (k,), "hi")
    if np.any(lo > hi):
        i = int(np.argmax(lo > hi))
        raise InputError(f"lo must not exceed hi (component {i}: {lo[i]} > {hi[i]})")
    return lo, hi


def certify(robot, lo, hi, properties=("nonsingular",), *, l_min=None, l_max=None, wrench=None,
            f_min=None, f_max=None, min_width=None, max_boxes=100_000, time_budget=None,
            batch=2048, threads=None, refine_violated=True, limits=None, progress=None,
            client=None) -> CertifyResult:
    """Certify ``properties`` over the pose box ``[lo, hi]`` of ``robot``.

    Parameters
    ----------
    robot : CableRobot (6-D box ``[x, y, z, α, β, γ]``) or H4 (4-D box ``[x, y, z, θ]``,
        the IK branch +1 of every chain).
    properties : cable robots: names among "nonsingular" (the Jacobian has full rank 6 at
        every pose), "lengths" (every straight cable length in ``[l_min, l_max]``),
        "force_feasible" (m = 6: the tensions ``f = J⁻ᵀ w`` lie in ``[f_min, f_max]``; m > 6:
        some tensions in ``[f_min, f_max]`` balance the wrench at every pose — proved by a
        tension field whose m − 6 held tensions are constant over the sub-box and six are
        enclosed in interval arithmetic; violated at a pose where bounded least squares
        finds no balancing tensions, the residual far above its tolerance). H4:
        "nonsingular" (det J⁻¹ ≠ 0 — J_q and J_x invertible — and det J_S ≠ 0),
        "constraint_nonsingular" (det J_S ≠ 0 alone: the constraint factor
        ``(S_C1 × S_C2)·v`` and the parallel factor of det J_S both nonzero) and "limits"
        (every pose reachable, every actuator within its stroke ``[q_min, q_max]``, both
        ball-joint cone angles of every rod within ``cone_max``, θ within
        ``[theta_min, theta_max]``; interference checks are not certified).
    l_min, l_max : length bounds [m]; default the robot's ``l_min`` / ``l_max`` if it has
        them, else 0 and +inf.
    wrench : (6,) applied external wrench ``[F; M about p]``, or (k, 6) wrenches that must
        all be feasible (e.g. the vertices of a wrench box: the feasible wrenches at a pose
        form a convex set, so the vertices being feasible proves their convex hull); default
        the platform weight at its centre of mass (rotating with the platform).
    f_min, f_max : tension bounds, scalar or (m,); default the robot's.
    min_width : scalar or (k,) smallest box width per dimension that is still split;
        default 1/64 of the initial width.
    max_boxes : budget of evaluated boxes; time_budget : seconds (None = no limit).
    batch : boxes per call of the Rust kernel; threads : 1 = serial, else rayon.
    refine_violated : keep splitting boxes holding a violation (False: stop at the first
        violation of each box).
    limits : H4 only: an :class:`parakin.H4Limits` for "limits" (default the robot's
        ``limits``, else ``H4Limits()``); its ``check_stroke``, ``check_cone`` and
        ``check_rotation`` switches apply.
    progress : None/False, True (one updating line on stderr) or a callable called with a
        dict ``{"n_boxes", "open", "elapsed", "fraction": {prop: {"proved", "violated",
        "undecided"}}, "done"}`` at most every 0.2 s during the run and once at the end
        (``done`` True). Shares so far: proved / violated volume of the decided boxes,
        the rest undecided. Raising ``KeyboardInterrupt`` from it stops the run like Ctrl-C.
    client : dask.distributed.Client, optional. Each breadth-first batch of ``batch`` boxes
        is split into chunks evaluated on the client's workers (the robot and the settings
        are scattered once); results are gathered in order, so the verdicts are identical
        to the local run. Every worker needs the same parakin installed.

    Without a ``client`` a batch is cut so that one call of the Rust kernel lasts about
    0.2 s at most (the rate is measured as the run goes), so Ctrl-C and ``progress``
    respond within that time; the verdicts do not depend on the cut (breadth-first order).
    """
    refine = V.flag(refine_violated, "refine_violated")
    t0 = time.perf_counter()
    kind = getattr(robot, "kind", None)
    if isinstance(properties, str):
        properties = (properties,)
    props = tuple(properties)
    max_boxes = V.integer(max_boxes, "max_boxes", 1, 10**9)
    batch = V.integer(batch, "batch", 1, 10**6)
    if time_budget is not None:
        time_budget = V.real(time_budget, "time_budget", 0.0)
    if kind == "cable":
        k, allowed = 6, PROPERTIES
    elif kind == "h4":
        k, allowed = 4, H4_PROPERTIES
    else:
        raise InputError(f"certify needs a CableRobot or an H4, got {type(robot).__name__}")
    for p in props:
        if p not in allowed:
            raise InputError(f"unknown property {p!r} for a {kind} robot; choose from {allowed}")
    if len(set(props)) != len(props) or not props:
        raise InputError(f"properties must be distinct names, at least one, got {props}")
    lo, hi = _box(lo, hi, k)
    width0 = hi - lo
    ref = np.where(width0 > 0, width0, 1.0)
    if min_width is None:
        mw = width0 / 64.0
    else:
        mw = np.broadcast_to(np.asarray(V.as_float_array(min_width, "min_width"), dtype=float), (k,)).copy()
        if not np.all(np.isfinite(mw)) or np.any(mw < 0):
            raise InputError("min_width must be finite and ≥ 0")
    notes = {}
    if limits is not None and kind != "h4":
        raise InputError("limits= applies to an H4 only (cable robots: l_min, l_max)")
    budget = {"max_boxes": max_boxes, "time_budget": time_budget, "min_width": mw, "exhausted": False}
    # run options for _bisect (removed from ``budget`` before it is returned)
    budget["_opts"] = {"progress": _progress_fn(progress), "client": client, "names": allowed, "props": props,
                       "width0": width0}

    if kind == "h4":
        branch = 1.0
        parallel = V.threads(threads) != 1 if threads is not None else True
        want = np.array([p in props for p in H4_PROPERTIES])
        lim_args = theta = None
        if want[2]:
            lim = robot.limits if limits is None else limits
            lim = H4Limits() if lim is None else lim
            if not isinstance(lim, H4Limits):
                raise InputError(f"limits must be a parakin.H4Limits, got {type(lim).__name__}")
            nA, nB = _mount_normals(robot, lim, branch)
            checks = [bool(lim.check_stroke), bool(lim.check_cone)] + [False] * (len(_CHECKS) - 2)
            # plain values (the core limits object is built per call: it need not pickle)
            lim_args = (lim.q_min, lim.q_max, lim.cone_max, nA, nB, lim.pair_spacing, lim.rod_diameter,
                        lim.nacelle_diameter, lim.rail_diameter, lim.central_bar_offset, checks)
            theta = (float(lim.theta_min), float(lim.theta_max)) if lim.check_rotation else None
            notes["limits"] = ("stroke" * lim.check_stroke + ", cone" * lim.check_cone
                               + ", rotation range" * lim.check_rotation).strip(", ") + " limits and reachability; " \
                "interference (rods, rails, parallelograms, nacelle) is not certified"
        elif limits is not None:
            raise InputError('limits= is used by the "limits" property only')

        def evaluate(blo, bhi, todo):
            core = None if lim_args is None else _core.H4LimitsModel(*lim_args)
            c, w = _core.certify_h4_boxes(robot._model, np.ascontiguousarray(blo), np.ascontiguousarray(bhi),
                                          np.ascontiguousarray(todo), branch, limits=core, theta=theta,
                                          parallel=parallel)
            return c, w, None

        notes["nonsingular"] = ("det J⁻¹ ≠ 0 (J_q and J_x invertible) and det J_S ≠ 0 (constraint and parallel "
                                "factors), IK branch +1 for every chain")
        known0 = np.where(want, UNDECIDED, SKIPPED).astype(np.uint8)
        lo_a, hi_a, codes_a, wit, n_eval, interrupted = _bisect(lo, hi, mw, ref, known0, evaluate, max_boxes,
                                                                 time_budget, batch, t0, budget, refine)
        idx = [H4_PROPERTIES.index(p) for p in props]
        return _finish(props, lo_a, hi_a, codes_a[:, idx], {p: wit[H4_PROPERTIES.index(p)] for p in props}, width0,
                       t0, budget, notes, n_eval, interrupted)

    m = robot.n_cables
    want = np.array([p in props for p in PROPERTIES])
    kw = {}
    if want[1]:
        a = getattr(robot, "l_min", None) if l_min is None else l_min
        b = getattr(robot, "l_max", None) if l_max is None else l_max
        a = 0.0 if a is None else V.real(a, "l_min")
        b = math.inf if b is None else V.real(b, "l_max", finite=False)
        if not a <= b:
            raise InputError(f"l_min must not exceed l_max ({a} > {b})")
        kw["lengths"] = (float(a), float(b))
    if want[2]:
        fa = robot.f_min if f_min is None else f_min
        fb = robot.f_max if f_max is None else f_max
        fa = np.ascontiguousarray(np.broadcast_to(V.as_float_array(fa, "f_min"), (m,)), dtype=float)
        fb = np.ascontiguousarray(np.broadcast_to(V.as_float_array(fb, "f_max"), (m,)), dtype=float)
        if np.any(np.isnan(fa)) or np.any(np.isnan(fb)) or np.any(fa > fb):
            raise InputError("f_min, f_max must be ordered, not NaN")
        kw["f_min"], kw["f_max"] = fa, fb
        if wrench is not None:
            wr = V.as_float_array(wrench, "wrench")
            if wr.ndim == 1:
                wr = wr[None, :]
            if wr.ndim != 2 or wr.shape[1] != 6 or wr.shape[0] == 0:
                raise InputError(f"wrench: expected shape (6,) or (k, 6) with k ≥ 1, got {np.shape(wrench)}")
            if not np.all(np.isfinite(wr)):
                raise InputError("wrench: contains NaN or infinity")
            kw["wrench"] = np.ascontiguousarray(wr, dtype=float)
        if m > 6:
            notes["force_feasible"] = ("m > 6 cables: proved = a certified feasible tension field (m − 6 tensions "
                                       "held at centre values, six solved in interval arithmetic); violated = a "
                                       "sample where bounded least squares is infeasible")
    if want[0] and m > 6:
        notes["nonsingular"] = "m > 6: proofs of full rank only; a violation is never reported (no sign test)"
    parallel = V.threads(threads) != 1 if threads is not None else True

    def evaluate(blo, bhi, todo):
        return _core.certify_cable_boxes(robot._model, np.ascontiguousarray(blo), np.ascontiguousarray(bhi),
                                         np.ascontiguousarray(todo), bool(want[0]), parallel=parallel, **kw)

    known0 = np.where(want, UNDECIDED, SKIPPED).astype(np.uint8)
    lo_a, hi_a, codes_a, wit, n_eval, interrupted = _bisect(lo, hi, mw, ref, known0, evaluate, max_boxes, time_budget,
                                                             batch, t0, budget, refine)
    idx = [PROPERTIES.index(p) for p in props]
    codes_a = codes_a[:, idx]
    return _finish(props, lo_a, hi_a, codes_a, {p: wit[PROPERTIES.index(p)] for p in props}, width0, t0, budget, notes,
                   n_eval, interrupted)


#: Target duration of one local call of the Rust kernel (s): Ctrl-C and progress respond
#: within about this time.
CALL_SECONDS = 0.2
#: Smallest interval between two progress reports (s).
PROGRESS_SECONDS = 0.2


def _progress_fn(progress):
    """None, or a callable taking the progress dict (``True``: a line on stderr)."""
    if progress is None or progress is False:
        return None
    if progress is True:
        return _print_progress
    if callable(progress):
        return progress
    raise InputError(f"progress must be None, a bool or a callable, got {type(progress).__name__}")


def _print_progress(d):
    parts = [f"{d['n_boxes']} boxes, {d['open']} open, {d['elapsed']:.1f} s"]
    for p, f in d["fraction"].items():
        parts.append(f"{p}: {100 * f['proved']:.3g}% proved, {100 * f['violated']:.3g}% violated")
    sys.stderr.write("\rcertify: " + " | ".join(parts) + "\x1b[K" + ("\n" if d["done"] else ""))
    sys.stderr.flush()


def _volumes(lo, hi, width0):
    live = width0 > 0
    if not len(lo):
        return np.zeros(0)
    return np.prod(np.where(live, (hi - lo) / np.where(live, width0, 1.0), 1.0), axis=1)


def _call(fn, *args):
    """Worker-side call of a scattered kernel (Dask)."""
    return fn(*args)


class _DaskKernel:
    """``evaluate`` on the workers of a Dask client: the kernel (it holds the robot and the
    settings) is scattered once; a batch is cut into chunks, gathered in order."""

    def __init__(self, client, evaluate):
        try:
            import distributed  # noqa: F401
        except ImportError as exc:  # pragma: no cover
            raise ImportError("certify(client=...) needs dask.distributed (pip install 'dask[distributed]')") from exc
        self.client = client
        self.fn = client.scatter(evaluate, broadcast=True, hash=False)
        try:
            self.slots = max(1, sum(client.nthreads().values()))
        except Exception:  # noqa: BLE001 (an unusual client)
            self.slots = 1

    def __call__(self, blo, bhi, todo):
        n = len(blo)
        k = max(1, min(2 * self.slots, n // 8 or 1))
        cuts = np.linspace(0, n, k + 1).astype(int)
        futs = [self.client.submit(_call, self.fn, blo[a:b], bhi[a:b], todo[a:b], pure=False)
                for a, b in zip(cuts[:-1], cuts[1:]) if b > a]
        try:
            res = self.client.gather(futs)
        except BaseException:
            self.client.cancel(futs)
            raise
        codes = np.concatenate([r[0] for r in res])
        wit = np.concatenate([r[1] for r in res])
        split = None if any(r[2] is None for r in res) else np.concatenate([r[2] for r in res])
        return codes, wit, split


def _bisect(lo, hi, mw, ref, known0, evaluate, max_boxes, time_budget, batch, t0, budget, refine=True):
    """Breadth-first bisection work list. ``evaluate(lo, hi, todo)`` → ``(codes (n, P),
    witness (n, P, k), split (n,) or None)`` for the boxes (split: the kernel's suggested
    dimension, −1 / None = the widest relative to the initial box); ``known0`` (P,) the initial code per property
    (UNDECIDED = to test, SKIPPED = not asked). Returns the final boxes, their codes
    (SKIPPED mapped to UNDECIDED), the first witness per property, the number of
    evaluated boxes and the interrupt flag. Run options (progress callback, Dask client,
    property names) come in ``budget["_opts"]``, removed here.

    Locally a batch is cut to about :data:`CALL_SECONDS` of kernel time (measured rate);
    with a client it is ``batch`` boxes cut into chunks for the workers. Either way boxes
    are taken from the front of the queue in order, so the result does not depend on the
    cut."""
    opts = budget.pop("_opts", None) or {}
    report = opts.get("progress")
    client = opts.get("client")
    names, props = opts.get("names", ()), opts.get("props", ())
    width0 = opts.get("width0", hi - lo)
    k = len(lo)
    P = len(known0)
    # The whole state of the bisection, replaced by ONE assignment per step (a Ctrl-C
    # arriving mid-step leaves the previous, consistent state): open boxes (lo, hi, codes),
    # final boxes [(lo, hi, codes), …], evaluated count, first witness per property and
    # decided volume per property and code (final boxes).
    state = ((lo[None, :].copy(), hi[None, :].copy(), known0[None, :].copy()), [], 0, [None] * P, np.zeros((P, 3)))
    interrupted = False
    cols = [names.index(p) for p in props if p in names] if report is not None else []
    last_report = [time.perf_counter()]

    def send(done):
        (P_lo, P_hi, P_known), _, n_eval, _, fin_vol = state
        frac = {}
        if len(P_lo):
            ov = _volumes(P_lo, P_hi, width0)
        for j in cols:
            pv = fin_vol[j, PROVED] + (float(ov[P_known[:, j] == PROVED].sum()) if len(P_lo) else 0.0)
            vv = fin_vol[j, VIOLATED]
            frac[names[j]] = {"proved": pv, "violated": vv, "undecided": max(0.0, 1.0 - pv - vv)}
        report({"n_boxes": int(n_eval), "open": int(len(P_lo)), "elapsed": time.perf_counter() - t0,
                "fraction": frac, "done": bool(done)})
        last_report[0] = time.perf_counter()

    if client is not None:
        evaluate = _DaskKernel(client, evaluate)
        cap = batch
    else:
        cap = min(batch, 16)
    try:
        while len(state[0][0]):
            (P_lo, P_hi, P_known), F, n_eval, witness, fin_vol = state
            if n_eval >= max_boxes or (time_budget is not None and time.perf_counter() - t0 > time_budget):
                budget["exhausted"] = True
                break
            take = min(cap, len(P_lo), max_boxes - n_eval)
            blo, bhi, bknown = P_lo[:take], P_hi[:take], P_known[:take]
            todo = (bknown == UNDECIDED).astype(np.uint8)
            tc = time.perf_counter()
            codes, wit, split = evaluate(blo, bhi, todo)
            dt = time.perf_counter() - tc
            if client is None:
                # next cut: about CALL_SECONDS of kernel time, growing at most 8-fold a step
                cap = int(min(batch, 8 * take + 16, max(1.0, CALL_SECONDS * take / max(dt, 1e-6))))
            new = np.where(todo.astype(bool), codes, bknown).astype(np.uint8)
            P_lo, P_hi, P_known = P_lo[take:], P_hi[take:], P_known[take:]
            witness = list(witness)
            for j in range(P):
                if witness[j] is None:
                    hit = np.nonzero(todo[:, j].astype(bool) & (codes[:, j] == VIOLATED))[0]
                    if len(hit):
                        witness[j] = np.array(wit[hit[0], j], dtype=float)
            open_ = np.any((new == UNDECIDED) | (new == VIOLATED), axis=1) if refine else np.any(new == UNDECIDED, axis=1)
            splittable = np.any((bhi - blo) > mw, axis=1)
            fin = ~(open_ & splittable)
            F = F + [(blo[fin], bhi[fin], new[fin])]
            if cols and np.any(fin):
                fin_vol = fin_vol.copy()
                fv = _volumes(blo[fin], bhi[fin], width0)
                for j in cols:
                    for c in (PROVED, VIOLATED):
                        fin_vol[j, c] += float(fv[new[fin][:, j] == c].sum())
            s = ~fin
            if np.any(s):
                slo, shi, sk = blo[s], bhi[s], new[s]
                rel = np.where((shi - slo) > mw, (shi - slo) / ref, -1.0)
                d = np.argmax(rel, axis=1)
                r = np.arange(len(d))
                if split is not None:
                    sd = split[s]
                    ok = (sd >= 0) & ((shi - slo)[r, np.clip(sd, 0, k - 1)] > mw[np.clip(sd, 0, k - 1)])
                    d = np.where(ok, sd, d)
                mid = 0.5 * slo[r, d] + 0.5 * shi[r, d]
                a_hi = shi.copy()
                a_hi[r, d] = mid
                b_lo = slo.copy()
                b_lo[r, d] = mid
                # children in a fixed order: (left, right) of each parent
                c_lo = np.stack([slo, b_lo], axis=1).reshape(-1, k)
                c_hi = np.stack([a_hi, shi], axis=1).reshape(-1, k)
                P_lo = np.concatenate([P_lo, c_lo])
                P_hi = np.concatenate([P_hi, c_hi])
                # violated properties are re-tested in the children (the violated share
                # shrinks to the boxes that really hold a violation)
                sk = np.where(sk == VIOLATED, UNDECIDED, sk).astype(np.uint8)
                P_known = np.concatenate([P_known, np.repeat(sk, 2, axis=0)])
            state = ((P_lo, P_hi, P_known), F, n_eval + take, witness, fin_vol)
            if report is not None and time.perf_counter() - last_report[0] >= PROGRESS_SECONDS:
                send(False)
    except KeyboardInterrupt:
        interrupted = True
    (P_lo, P_hi, P_known), F, n_eval, witness, _ = state
    if len(P_lo):
        # unfinished boxes: what was not decided is undecided (a parent's violation is
        # not inherited: the witness may lie in the sibling)
        P_known = np.where(P_known == VIOLATED, UNDECIDED, P_known).astype(np.uint8)
    if report is not None:
        try:
            send(True)
        except KeyboardInterrupt:
            interrupted = True
    if len(P_lo):
        F = F + [(P_lo, P_hi, P_known)]
    lo_a = np.concatenate([f[0] for f in F]) if F else np.zeros((0, k))
    hi_a = np.concatenate([f[1] for f in F]) if F else np.zeros((0, k))
    codes_a = np.concatenate([f[2] for f in F]) if F else np.zeros((0, P), np.uint8)
    codes_a = np.where(codes_a == SKIPPED, UNDECIDED, codes_a).astype(np.uint8)
    return lo_a, hi_a, codes_a, witness, n_eval, interrupted


def _finish(props, lo, hi, codes, witness, width0, t0, budget, notes, n_eval, interrupted):
    vol = _volumes(lo, hi, width0)
    verdict, fraction = {}, {}
    for j, p in enumerate(props):
        share = {name: float(vol[codes[:, j] == c].sum()) for c, name in _NAMES.items()}
        fraction[p] = share
        if witness.get(p) is not None or np.any(codes[:, j] == VIOLATED):
            verdict[p] = "violated"
        elif len(codes) and np.all(codes[:, j] == PROVED):
            verdict[p] = "proved"
        else:
            verdict[p] = "undecided"
    return CertifyResult(properties=props, verdict=verdict, fraction=fraction, witness=witness,
                         boxes={"lo": lo, "hi": hi, "codes": codes}, n_boxes=int(n_eval),
                         elapsed=time.perf_counter() - t0, budget=budget, notes=notes, interrupted=interrupted)
