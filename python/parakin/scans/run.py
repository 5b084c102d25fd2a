"""Dense workspace scans: singularity / dexterity metrics over pose grids, chunked, on
rayon threads, optionally on a Dask cluster.

Quick start::

    import numpy as np, parakin as pk
    cr = pk.CableRobot.fast_2001()
    g = pk.grid(cr, x=np.linspace(-50, 50, 201), y=np.linspace(-50, 50, 201))  # others = home
    res = pk.scan(cr, g, metrics=["det", "sigma_min", "cond"])
    res["det"]                  # (201, 201) det J [m³], axes order (x, y)
    res.axes["x"], res.status   # coordinates, per-pose status (parakin.Status)
    res.to_xarray()             # xarray.Dataset (if xarray is installed)
    res.save("scan.npz")        # or .nc / .zarr via xarray

    # 1e8 poses in bounded memory: reductions instead of full output
    res = pk.scan(cr, big_grid, metrics=["det"], reduce={"det": "min"})
    res["det"].min, res["det"].argmin_pose, res.status_counts

Metrics
-------
Rust kernels (one IK + Jacobian per pose shared by all requested metrics):

* cable (pose ``[x, y, z, α, β, γ]``; Jacobian row ``[u_iᵀ, ((R b_i) × u_i)ᵀ]``,
  ``l̇ = J [ṗ; ω]``, Su et al. Eq. 14): ``det`` (det J, m³; 6 cables only), ``sigma_min``,
  ``sigma_max``, ``cond`` (alias ``condition``; σ_max/σ_min, inf at a singularity),
  ``det_j2`` (Su Eq. 39, = l₁…l₆ det J, m⁹), ``reachable`` (1/0), ``min_length``,
  ``max_length`` (straight cable lengths, m). The columns of J mix units, so σ and cond
  depend on the length unit (SI here).
* H4 (pose ``[x, y, z, θ]``): ``det_inv`` (alias ``det``; det J⁻¹, ``J⁻¹ = J_q⁻¹ J_x``,
  Eq. 35), ``det_jx`` (det J_x, Eq. 34; 0 at parallel singularities), ``sigma_min``,
  ``sigma_max``, ``cond`` of J⁻¹, ``reachable``. IK branch: ``branch=`` (default +1, the
  chapter's). At a serial singularity (a rod ⟂ its rail) J⁻¹ metrics are NaN with status
  SINGULAR.

Python metrics (evaluated chunk by chunk, no Rust change needed): the table in
:mod:`parakin.scans.metrics` (force feasibility, catenary length error, LCAA σ ...), or your
own registered with :func:`register_metric` (``fn(robot, poses (n, k)) -> values (n,)`` or
``(values, status)``), or passed inline in ``metrics=`` as ``(name, fn)`` or a bare
callable ``fn(poses (n, k))``. A batched Rust kernel plugs in by implementing the Rust trait
``parakin::scan::PoseMetric`` and one match arm in ``rust/python/scan.rs``, then
``register_metric(name, kind, rust="column")``.

Statuses and NaN
----------------
Each pose gets one status (the Rust kernel's, else the first non-OK status of a Python
metric): 0 OK, 1 UNREACHABLE, 2 SINGULAR, 5 INVALID_INPUT (non-finite pose) ...; metrics
that are undefined at a pose are NaN there. Reductions skip NaN.

Interrupts
----------
Ctrl-C (``KeyboardInterrupt``) between chunks — or raised by a ``progress`` callback —
stops the scan cleanly: :func:`scan` returns the partial result with ``complete=False``;
entries not evaluated are NaN with status :data:`NOT_EVALUATED` (255, a fill value, not a
:class:`parakin.Status` code) and ``evaluated`` False; reductions cover the evaluated
poses only (``n_evaluated``). A chunk in progress in Rust stops within ~50 ms; with
every metric reduced (``reduce=``) its finished prefix is kept in the reductions.

Determinism
-----------
Pose values never depend on the thread count, the chunk size or where they run (local or
Dask): every pose is computed by the same code. Reductions are merged chunk by chunk in
index order, so they are bitwise identical for a given ``chunk_size`` (local, any number
of threads, or Dask).
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass

import numpy as np

import parakin._core as _core
import parakin._validate as V
from ..errors import InputError
from ..h4.kinematics import branch_signs as _branch
from .grid import COORDS, DEFAULT_CHUNK, NOT_EVALUATED, Grid, grid
from .metrics import metrics_for
from .result import ScanResult, _summary


@dataclass
class _Plan:
    kind: str
    rust_names: list  # Rust columns evaluated (unique)
    metric_cols: dict  # metric name -> ("rust", column index) | ("py", fn, takes_robot)
    names: list  # metric names in order
    grid: Grid | None
    reduce: dict  # name -> bins (None = no histogram) for reduced metrics
    branch: np.ndarray | None
    rust_reduce_only: bool  # every metric reduced and evaluated in Rust


def _grid_kwargs(plan, poses):
    if poses is not None:
        return {"poses": poses}
    g = plan.grid
    return {"base": g.base, "coords": list(g.coords), "axes": list(g.axes)}


def _acc_from_values(v, offset, bins):
    """Chunk reduction of a value array with the Rust accumulator's semantics."""
    ok = ~np.isnan(v)
    d = {"min": math.inf, "argmin": -1, "max": -math.inf, "argmax": -1, "sum": 0.0, "count": int(ok.sum()),
         "hist": None}
    if ok.any():
        i = int(np.nanargmin(v))
        j = int(np.nanargmax(v))
        d.update(min=float(v[i]), argmin=offset + i, max=float(v[j]), argmax=offset + j,
                 sum=float(np.sum(v[ok])))
    if bins is not None:
        d["hist"] = np.histogram(v[ok], bins=bins)[0].astype(np.uint64)
    return d


def _reduce_acc(plan: _Plan, r: dict, start: int, lo: int) -> dict:
    """A chunk result from the dict of ``scan_chunk_reduce`` (rows from ``lo``)."""
    acc = {}
    for name in plan.names:
        c = plan.metric_cols[name][1]
        imin, imax = int(r["argmin"][c]), int(r["argmax"][c])
        acc[name] = {"min": float(r["min"][c]), "argmin": imin + (start - lo) if imin >= 0 else -1,
                     "max": float(r["max"][c]), "argmax": imax + (start - lo) if imax >= 0 else -1,
                     "sum": float(r["sum"][c]), "count": int(r["count"][c]), "hist": r["hist"][c]}
    return {"values": {}, "status": None, "acc": acc, "status_counts": np.asarray(r["status_counts"], np.int64)}


def _eval_chunk(robot, plan: _Plan, start: int, stop: int, threads: int, poses=None):
    """Evaluate one chunk. ``poses``: the chunk's rows of an explicit pose array (None for
    grids). Returns ``{"values": {name: (n,)}, "status": (n,), "acc": {name: dict},
    "status_counts": (8,)}`` (values only for metrics not reduced)."""
    model = robot._model
    n = stop - start
    kw = _grid_kwargs(plan, poses)
    lo, hi = (0, n) if poses is not None else (start, stop)
    extra = {} if plan.branch is None else {"branch": plan.branch}
    if plan.rust_reduce_only:
        bins = [plan.reduce.get(_rust_owner(plan, c)) for c in plan.rust_names]
        try:
            r = _core.scan_chunk_reduce(model, plan.rust_names, lo, hi, bins=bins, threads=threads, **kw, **extra)
        except KeyboardInterrupt as exc:
            # the kernel's partial reduction covers the chunk's first rows_evaluated poses:
            # keep it (attached for scan() to merge) instead of dropping the finished work
            part, k = getattr(exc, "partial", None), getattr(exc, "rows_evaluated", 0)
            if isinstance(part, dict) and k:
                exc.chunk_result = (_reduce_acc(plan, part, start, lo), int(k))
            raise
        return _reduce_acc(plan, r, start, lo)
    if plan.rust_names:
        try:
            vals, status = _core.scan_chunk(model, plan.rust_names, lo, hi, threads=threads, **kw, **extra)
        except KeyboardInterrupt as exc:
            # the kernel hands back its first rows_evaluated rows: keep them when every
            # metric is a Rust one (a Python metric would still have to run on them)
            part, k = getattr(exc, "partial", None), getattr(exc, "rows_evaluated", 0)
            if isinstance(part, tuple) and k and all(plan.metric_cols[m][0] == "rust" for m in plan.names):
                exc.chunk_result = (_chunk_out(robot, plan, part[0], part[1], start, start + k, None), int(k))
            raise
    else:
        vals, status = np.empty((n, 0)), np.zeros(n, np.uint8)
    return _chunk_out(robot, plan, vals, status, start, stop, poses)


def _chunk_out(robot, plan: _Plan, vals, status, start: int, stop: int, poses):
    """The chunk result of :func:`_eval_chunk` from the Rust kernels' values (n, k) and
    status (n,) for poses ``start..stop``: the Python metrics evaluated, the reduced
    metrics accumulated."""
    n = stop - start
    status = np.asarray(status, dtype=np.uint8)  # a fresh array of the call: no copy
    P = None
    out = {}
    for name in plan.names:
        col = plan.metric_cols[name]
        if col[0] == "rust":
            out[name] = np.ascontiguousarray(vals[:, col[1]])
            continue
        if P is None:
            P = poses if poses is not None else plan.grid.poses(start, stop)
            P = np.ascontiguousarray(P, dtype=float)
        res = col[1](robot, P) if col[2] else col[1](P)
        st = None
        if isinstance(res, tuple):
            res, st = res
        v = np.asarray(res, dtype=float).reshape(-1)
        if v.shape != (n,):
            raise InputError(f"scan metric {name!r} returned {v.size} values for a chunk of {n} poses")
        out[name] = v
        if st is not None:
            st = np.asarray(st).reshape(-1)
            if st.shape != (n,) or st.dtype.kind not in "biu" or (st.size and (st.min() < 0 or st.max() > 7)):
                raise InputError(f"scan metric {name!r} returned status codes that are not parakin.Status "
                                 f"values 0..7 for each of the {n} poses (got dtype {st.dtype}, shape {st.shape}"
                                 + (f", range {st.min()}..{st.max()})" if st.size and st.dtype.kind in "biu" else ")"),
                                 name="metrics")
            st = st.astype(np.uint8)
            fill = (status == 0) & (st != 0)
            status[fill] = st[fill]
    acc = {name: _acc_from_values(out.pop(name), start, plan.reduce[name]) for name in list(out) if name in plan.reduce}
    return {"values": out, "status": status, "acc": acc, "status_counts": _status_counts(status)}


def _status_counts(status):
    """Counts of the status codes 0..7 of a chunk (one pass when every pose is OK, the
    common case; ``np.bincount`` would first widen the codes to 64-bit integers)."""
    counts = np.zeros(8, np.int64)
    bad = np.count_nonzero(status)
    counts[0] = status.size - bad
    if bad:
        for code in range(1, 8):
            counts[code] = np.count_nonzero(status == code)
    return counts


def _rust_owner(plan, col):
    for name in plan.names:
        c = plan.metric_cols[name]
        if c[0] == "rust" and plan.rust_names[c[1]] == col:
            return name
    return None


def _merge(a, b):
    """Merge the accumulator of the following chunk ``b`` into ``a`` (in place)."""
    if b["argmin"] >= 0 and (a["argmin"] < 0 or b["min"] < a["min"]):
        a["min"], a["argmin"] = b["min"], b["argmin"]
    if b["argmax"] >= 0 and (a["argmax"] < 0 or b["max"] > a["max"]):
        a["max"], a["argmax"] = b["max"], b["argmax"]
    a["sum"] += b["sum"]
    a["count"] += b["count"]
    if b["hist"] is not None:
        a["hist"] = np.asarray(b["hist"], np.int64) if a["hist"] is None else a["hist"] + np.asarray(b["hist"], np.int64)


def _parse_metrics(robot, metrics):
    kind = robot.kind
    known = metrics_for(kind)
    if isinstance(metrics, str) or callable(metrics):
        metrics = [metrics]
    if not isinstance(metrics, (list, tuple)):
        raise InputError(f"metrics: expected a metric name, a callable or a list of them, got {metrics!r}",
                         name="metrics")
    names, cols, rust_names = [], {}, []
    for m in metrics:
        if isinstance(m, str):
            if m not in known:
                raise InputError(f"unknown scan metric {m!r} for a {kind} robot; registered: {sorted(known)}")
            spec = known[m]
            name = m
            if spec.rust is not None:
                if spec.rust not in rust_names:
                    rust_names.append(spec.rust)
                col = ("rust", rust_names.index(spec.rust))
            else:
                col = ("py", spec.fn, True)
        elif isinstance(m, tuple) and len(m) == 2 and isinstance(m[0], str) and callable(m[1]):
            name, col = m[0], ("py", m[1], False)
        elif callable(m):
            name, col = getattr(m, "__name__", "metric"), ("py", m, False)
        else:
            raise InputError(f"a metric is a registered name, a (name, fn) pair or a callable; got {m!r}")
        if name in cols:
            raise InputError(f"metric {name!r} requested twice")
        names.append(name)
        cols[name] = col
    if not names:
        raise InputError("scan: no metrics requested")
    if kind == "cable" and robot.n_cables != 6:
        bad = [n for n in names if cols[n][0] == "rust" and rust_names[cols[n][1]] in ("det", "det_j2")]
        if bad:
            raise InputError(f"metrics {bad} need a square Jacobian (6 cables); this robot has {robot.n_cables} "
                             "cables: use sigma_min or cond")
    return names, cols, rust_names


_REDUCERS = ("min", "max", "argmin", "argmax", "mean", "count", "summary", "hist")


def _parse_reduce(reduce, names):
    if reduce is None:
        return {}
    if isinstance(reduce, (str, tuple)):
        reduce = {n: reduce for n in names}
    if not isinstance(reduce, dict):
        raise InputError(f"reduce must be None, a reducer name or a dict {{metric: reducer}}, got {reduce!r}")
    out = {}
    for name, spec in reduce.items():
        if name not in names:
            raise InputError(f"reduce: {name!r} is not one of the requested metrics {names}")
        specs = spec if isinstance(spec, list) else [spec]
        bins = None
        for s in specs:
            if isinstance(s, dict):
                s = ("hist", s.get("hist", s.get("bins")))
            if isinstance(s, tuple):
                if len(s) != 2 or s[0] != "hist":
                    raise InputError(f"reduce[{name!r}]: a tuple reducer is ('hist', bins), got {s!r}")
                b = V.as_float_array(s[1], f"reduce[{name!r}] bins")
                if b.ndim != 1 or b.size < 2 or not np.all(np.isfinite(b)) or np.any(np.diff(b) <= 0):
                    raise InputError(f"reduce[{name!r}]: bins must be >= 2 finite, strictly increasing edges")
                bins = np.ascontiguousarray(b)
            elif s not in _REDUCERS or s == "hist":
                raise InputError(f"reduce[{name!r}]: unknown reducer {s!r}; use one of "
                                 f"{[r for r in _REDUCERS if r != 'hist']} or ('hist', bins)")
        out[name] = bins
    return out


def _as_grid(robot, grid_arg):
    k = len(COORDS[robot.kind])
    if isinstance(grid_arg, Grid):
        if grid_arg.kind != robot.kind:
            raise InputError(f"grid built for a {grid_arg.kind} robot, scanning a {robot.kind} robot")
        return grid_arg, None
    if isinstance(grid_arg, dict) or (isinstance(grid_arg, list) and grid_arg and isinstance(grid_arg[0], tuple)):
        return grid(robot, grid_arg), None
    P = V.as_float_array(grid_arg, "poses")
    if P.ndim == 1 and P.shape == (k,):
        P = P.reshape(1, k)
    if P.ndim != 2 or P.shape[1] != k:
        raise InputError(f"poses: expected shape (N, {k}), got {P.shape}")
    return None, np.ascontiguousarray(P)


def scan(robot, grid, metrics=("det",), reduce=None, *, chunk_size: int = DEFAULT_CHUNK, progress=True,
         client=None, threads=None, branch=1) -> ScanResult:
    """Evaluate ``metrics`` over a dense set of poses of ``robot``.

    Parameters
    ----------
    robot : CableRobot or H4
        :class:`parakin.CableRobot` or :class:`parakin.H4`.
    grid : (N, k) array_like, Grid, dict or list
        An ``(N, k)`` pose array, a :class:`Grid` (:func:`grid`), or a dict / list of
        ``(coordinate, axis)`` pairs (others at ``robot.home``).
    metrics : sequence
        Registered names (see the module docs; ``metrics_for(robot.kind)``), inline
        ``(name, fn)`` pairs or callables ``fn(poses (n, k)) -> (n,)`` (or ``(values,
        status)``).
    reduce : None, reducer or dict, optional
        None (full output for every metric) or ``{metric: reducer}`` (or one reducer
        for all) with reducer ``"min"``, ``"max"``, ``"mean"``, ``"summary"`` (all give the
        same :class:`Summary`: min/argmin/max/argmax/mean/count), ``("hist", bins)`` or a
        list of these. Reduced metrics keep no per-pose output, so 1e8+ poses fit in
        bounded memory (with every metric reduced, ``status`` is None too and only
        ``status_counts`` is kept).
    chunk_size : int
        Poses per chunk (the unit of progress, interruption and Dask tasks; inside a
        chunk Rust splits the work over rayon threads).
    progress : bool or callable
        True (tqdm bar), False, or a callable ``progress(done, total)`` called after
        every chunk (raising KeyboardInterrupt from it stops the scan cleanly).
    client : dask.distributed.Client, optional
        Chunks are shipped to its workers, which call the same Rust kernel; results are
        identical to the local scan. Point it at a real cluster with
        ``Client("tcp://scheduler-host:8786")``; every worker needs the same parakin
        version installed (``pip install parakin`` in the workers' environment, e.g.
        ``dask worker tcp://scheduler-host:8786 --nthreads 1 --nworkers <cores>``). The
        robot and the grid are scattered once; explicit pose arrays travel chunk by chunk.
    threads : int, optional
        Rayon threads per chunk (None = ``pk.set_threads`` default, 0 = all cores); with
        a ``client`` the default is 1 per task (give the workers one thread per core).
    branch : int or (4,) array_like
        H4 IK branch (+1/−1 or four of them).

    Returns
    -------
    ScanResult
        The scan's result. Interrupts: see the module docs.
    """
    t0 = time.perf_counter()
    g, P = _as_grid(robot, grid)
    names, cols, rust_names = _parse_metrics(robot, metrics)
    red = _parse_reduce(reduce, names)
    chunk_size = V.integer(chunk_size, "chunk_size", 1, 1 << 24)
    if threads is None:
        threads = 1 if client is not None else V.threads(None)
    threads = V.threads(threads)
    br = _branch(branch) if robot.kind == "h4" else None
    rust_only = bool(names) and all(n in red for n in names) and all(cols[n][0] == "rust" for n in names)
    plan = _Plan(robot.kind, rust_names, cols, names, g, red, br, rust_only)
    N = g.size if g is not None else P.shape[0]
    shape = g.shape if g is not None else (N,)
    full = [n for n in names if n not in red]
    keep_status = not rust_only
    _check_memory(N, len(full), keep_status)
    # per-pose outputs are allocated when the first chunk arrives: a chunk that is the
    # whole scan is adopted as it is (no second pass over the output)
    values = dict.fromkeys(full)
    status = None
    evaluated = None
    n_chunks = -(-N // chunk_size)

    def bound(i):
        return i * chunk_size, min((i + 1) * chunk_size, N)

    # reductions are merged chunk by chunk in index order as the chunks arrive (bitwise
    # identical for a given chunk_size, whatever the order of completion); only chunks
    # that arrived ahead of a missing one wait, so memory does not grow with N
    totals = {n: {"min": math.inf, "argmin": -1, "max": -math.inf, "argmax": -1, "sum": 0.0, "count": 0,
                  "hist": None} for n in red}
    pending: dict[int, dict] = {}
    merged = [0]  # chunks merged so far (a prefix 0..merged-1)
    counts = np.zeros(8, np.int64)
    done = [0, 0]  # chunks stored, poses stored
    bar = None
    cb = progress if callable(progress) else None
    if progress is True:
        try:
            from tqdm.auto import tqdm

            bar = tqdm(total=N, desc="scan", unit="pose", leave=False)
        except ImportError:  # pragma: no cover
            bar = None

    def store(i, out, rows=None):
        nonlocal status, evaluated
        s, e = bound(i)
        if rows is not None:  # the evaluated prefix of an interrupted chunk
            e = s + rows
        whole = rows is None and s == 0 and e == N
        for n in full:
            v = out["values"][n]
            # only the Rust kernels' arrays are adopted (a Python metric may return a view
            # of its input)
            if (whole and values[n] is None and cols[n][0] == "rust" and v.dtype == np.float64 and v.shape == (N,)
                    and v.flags.writeable):
                values[n] = v
                continue
            if values[n] is None:
                values[n] = np.full(N, np.nan)
            values[n][s:e] = v
        if keep_status:
            st = out["status"]
            if whole and status is None and st.dtype == np.uint8 and st.shape == (N,) and st.flags.writeable:
                status, evaluated = st, np.ones(N, bool)
            else:
                if status is None:
                    status, evaluated = np.full(N, NOT_EVALUATED, np.uint8), np.zeros(N, bool)
                status[s:e] = st
                evaluated[s:e] = True
        pending[i] = out["acc"]
        while merged[0] in pending:
            acc = pending.pop(merged[0])
            for n in red:
                _merge(totals[n], acc[n])
            merged[0] += 1
        counts[:] += out["status_counts"]
        done[0] += 1
        done[1] += e - s
        if bar is not None:
            bar.update(e - s)
        if cb is not None:
            cb(done[1], N)

    complete = True
    try:
        if client is None:
            for i in range(n_chunks):
                s, e = bound(i)
                try:
                    out = _eval_chunk(robot, plan, s, e, threads, None if P is None else P[s:e])
                except KeyboardInterrupt as exc:
                    if getattr(exc, "chunk_result", None) is not None:
                        store(i, exc.chunk_result[0], exc.chunk_result[1])
                    raise
                store(i, out)
        else:
            complete = _run_dask(client, robot, plan, n_chunks, bound, P, threads, store)
    except KeyboardInterrupt:
        complete = False
    finally:
        if bar is not None:
            bar.close()
    if done[0] < n_chunks:
        complete = False
    # chunks that finished after a missing one (interrupted Dask runs) are merged last,
    # still in index order
    for i in sorted(pending):
        for n in red:
            _merge(totals[n], pending[i][n])
    n_eval = int(done[1])
    posefn = (g.pose if g is not None else (lambda i: P[int(i)].copy()))
    summaries = {}
    for n in red:
        tot = totals[n]
        hist = tot["hist"]
        if red[n] is not None and hist is None:
            hist = np.zeros(red[n].size - 1, np.int64)
        mean = tot["sum"] / tot["count"] if tot["count"] else math.nan
        summaries[n] = _summary(tot["min"], tot["argmin"], tot["max"], tot["argmax"], mean, tot["count"],
                                None if hist is None else np.asarray(hist, np.int64), red[n], shape, posefn)
    if keep_status and status is None:  # nothing stored (interrupted before the first chunk)
        status, evaluated = np.full(N, NOT_EVALUATED, np.uint8), np.zeros(N, bool)
    vals = {n: (np.full(N, np.nan) if v is None else v).reshape(shape) for n, v in values.items()}
    return ScanResult(kind=robot.kind, metrics=names, shape=shape, values=vals, summaries=summaries,
                      status=None if status is None else status.reshape(shape), status_counts=counts,
                      evaluated=None if evaluated is None else evaluated.reshape(shape), complete=complete,
                      n_evaluated=n_eval, axes=None if g is None else dict(zip(g.names, g.axes)),
                      base=None if g is None else g.base.copy(), poses=P, elapsed=time.perf_counter() - t0,
                      robot_name=getattr(robot, "name", ""), chunk_size=chunk_size, _grid=g)


def _run_dask(client, robot, plan, n_chunks, bound, P, threads, store, window=None):
    """Ship the chunks to the workers of ``client``, at most ``window`` in flight (default
    4 per worker thread, at least 16), and store results as they complete."""
    try:
        from distributed import as_completed
    except ImportError as exc:  # pragma: no cover
        raise ImportError("scan(client=...) needs dask.distributed (pip install 'dask[distributed]')") from exc
    robot_f = client.scatter(robot, broadcast=True, hash=False)
    plan_f = client.scatter(plan, broadcast=True, hash=False)
    if window is None:
        try:
            window = max(16, 4 * sum(client.nthreads().values()))
        except Exception:  # noqa: BLE001 (an unusual client)
            window = 16
    futures = {}

    def submit(i):
        s, e = bound(i)
        f = client.submit(_eval_chunk, robot_f, plan_f, s, e, threads, None if P is None else P[s:e], pure=False)
        futures[f] = i
        return f

    nxt = min(window, n_chunks)
    ac = as_completed([submit(i) for i in range(nxt)])
    try:
        for fut in ac:
            i = futures.pop(fut)
            store(i, fut.result())
            if nxt < n_chunks:
                ac.add(submit(nxt))
                nxt += 1
    except KeyboardInterrupt:
        client.cancel(list(futures))
        return False
    return True


#: Largest full (per-pose) scan output held in memory: half the physical memory (or
#: 16 GiB where it is unknown). Reduced metrics (``reduce=``) need no per-pose memory.
def _memory_cap() -> int:
    try:
        return int(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE") // 2)
    except (ValueError, OSError, AttributeError):  # pragma: no cover
        return 16 << 30


def _check_memory(n_poses: int, n_full: int, keep_status: bool) -> None:
    """Refuse, before allocating, a per-pose output larger than :func:`_memory_cap`."""
    need = n_poses * (8 * n_full + (2 if keep_status else 0))
    cap = _memory_cap()
    if need > cap:
        raise InputError(f"scan: the per-pose output of {n_poses} poses ({n_full} full metric(s)"
                         f"{' + status' if keep_status else ''}) needs {need / 2**30:.3g} GiB, more than the "
                         f"{cap / 2**30:.3g} GiB allowed: reduce the metrics (reduce={{...}}) or scan a smaller grid",
                         name="grid")


__all__ = ["scan"]
