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

Python metrics (evaluated chunk by chunk, no Rust change needed): register them with
:func:`register_metric` (``fn(robot, poses (n, k)) -> values (n,)`` or
``(values, status)``), or pass them inline in ``metrics=`` as ``(name, fn)`` or a bare
callable ``fn(poses (n, k))``. Other areas register theirs this way (force feasibility
margin, catenary length error, LCAA σ ...); a batched Rust kernel plugs in later by
implementing the Rust trait ``parakin::scan::PoseMetric`` and one match arm in
``rust/python/scan.rs``, then ``register_metric(name, kind, rust="column")``.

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
poses only (``n_evaluated``). A chunk in progress in Rust finishes first (chunks take
milliseconds).

Determinism
-----------
Pose values never depend on the thread count, the chunk size or where they run (local or
Dask): every pose is computed by the same code. Reductions are merged chunk by chunk in
index order, so they are bitwise identical for a given ``chunk_size`` (local, any number
of threads, or Dask).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from . import _core
from . import _validate as V
from .errors import InputError
from .status import Status

#: Status fill value of poses a partial (interrupted) scan did not evaluate. Not a
#: :class:`parakin.Status` code.
NOT_EVALUATED = 255

COORDS = {"cable": ("x", "y", "z", "alpha", "beta", "gamma"), "h4": ("x", "y", "z", "theta")}
_COORD_ALIASES = {"a": "alpha", "b": "beta", "g": "gamma", "th": "theta"}
DEFAULT_CHUNK = 1 << 16


# ----------------------------------------------------------------------------------------
# metric registry
# ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class MetricSpec:
    """A scan metric: evaluated by the Rust kernel column ``rust`` of its robot kind, or by
    the Python function ``fn(robot, poses (n, k)) -> values (n,) | (values, status)``."""

    name: str
    kind: str
    rust: str | None = None
    fn: Callable | None = None
    doc: str = ""


_REGISTRY: dict[tuple[str, str], MetricSpec] = {}


def register_metric(name: str, kind: str, fn: Callable | None = None, *, rust: str | None = None,
                    doc: str = "", overwrite: bool = False) -> MetricSpec:
    """Register a scan metric ``name`` for robots of ``kind`` ("cable" | "h4" | "any").

    Give either ``rust`` (a column name of the Rust kernel of that kind) or ``fn``
    (``fn(robot, poses) -> values`` with ``poses`` a C-contiguous ``(n, k)`` float64 chunk
    and ``values`` ``(n,)``; or ``(values, status)`` with a ``(n,)`` uint8 status per
    ``parakin.Status``). A Python metric runs chunk by chunk with the GIL held (on Dask
    workers it is shipped with cloudpickle)."""
    if (rust is None) == (fn is None):
        raise InputError("register_metric: give exactly one of rust= or fn=")
    kinds = ("cable", "h4") if kind == "any" else (kind,)
    spec = None
    for k in kinds:
        if k not in COORDS:
            raise InputError(f"register_metric: kind must be 'cable', 'h4' or 'any', got {kind!r}")
        if (k, name) in _REGISTRY and not overwrite:
            raise InputError(f"scan metric {name!r} is already registered for {k} robots (overwrite=True replaces it)")
        spec = MetricSpec(name, k, rust, fn, doc)
        _REGISTRY[(k, name)] = spec
    return spec


def metrics_for(kind: str) -> dict[str, MetricSpec]:
    """All registered metrics of a robot kind, by name."""
    return {n: s for (k, n), s in _REGISTRY.items() if k == kind}


for _n, _d in (("det", "det J [m³] (6 cables)"), ("sigma_min", "smallest singular value of J"),
               ("sigma_max", "largest singular value of J"), ("cond", "σ_max/σ_min of J"),
               ("det_j2", "Su Eq. 39: l1…l6 det J [m⁹]"), ("reachable", "1 if the straight-line IK succeeds"),
               ("min_length", "shortest straight cable [m]"), ("max_length", "longest straight cable [m]")):
    register_metric(_n, "cable", rust=_n, doc=_d)
register_metric("condition", "cable", rust="cond", doc="alias of cond")
for _n, _c, _d in (("det_inv", "det_inv", "det J⁻¹ (Eq. 35)"), ("det", "det_inv", "alias of det_inv"),
                   ("det_jx", "det_jx", "det J_x (Eq. 34)"), ("sigma_min", "sigma_min", "σ_min of J⁻¹"),
                   ("sigma_max", "sigma_max", "σ_max of J⁻¹"), ("cond", "cond", "cond₂ of J⁻¹"),
                   ("condition", "cond", "alias of cond"), ("reachable", "reachable", "1 if every chain reaches")):
    register_metric(_n, "h4", rust=_c, doc=_d)


# ----------------------------------------------------------------------------------------
# grids
# ----------------------------------------------------------------------------------------
class Grid:
    """The lazy Cartesian product of 1-D axes over some pose coordinates, the others fixed
    at ``base``. Poses are numbered in C order (last axis fastest); ``shape`` is the axes'
    lengths in the order given. Build with :func:`grid`."""

    def __init__(self, kind: str, names, axes, base):
        self.kind = kind
        self.names = tuple(names)
        self.coords = tuple(COORDS[kind].index(n) for n in self.names)
        self.axes = tuple(np.ascontiguousarray(a, dtype=float) for a in axes)
        self.base = np.ascontiguousarray(base, dtype=float)
        self.shape = tuple(len(a) for a in self.axes)
        self.size = int(np.prod(self.shape, dtype=np.int64)) if self.shape else 1

    def poses(self, start: int = 0, stop: int | None = None) -> np.ndarray:
        """Poses ``start..stop`` as an ``(n, k)`` array (materialises them: use for chunks)."""
        stop = self.size if stop is None else stop
        idx = np.arange(start, stop, dtype=np.int64)
        P = np.tile(self.base, (idx.size, 1))
        if self.shape:
            sub = np.unravel_index(idx, self.shape)
            for c, a, s in zip(self.coords, self.axes, sub):
                P[:, c] = a[s]
        return P

    def pose(self, index) -> np.ndarray:
        """The pose at a flat index or a multi-index tuple."""
        if isinstance(index, tuple):
            index = int(np.ravel_multi_index(index, self.shape))
        return self.poses(int(index), int(index) + 1)[0]

    def __repr__(self):
        ax = ", ".join(f"{n}[{len(a)}]" for n, a in zip(self.names, self.axes))
        return f"Grid({self.kind}: {ax}; size {self.size})"


def _coord_name(kind, key):
    names = COORDS[kind]
    if isinstance(key, (int, np.integer)):
        if not 0 <= int(key) < len(names):
            raise InputError(f"coordinate index {key} out of range for a {kind} pose {names}")
        return names[int(key)]
    k = _COORD_ALIASES.get(str(key), str(key))
    if k not in names:
        raise InputError(f"unknown pose coordinate {key!r} for a {kind} robot; use one of {names}")
    return k


def grid(robot, axes=None, *, base=None, **kw) -> Grid:
    """A lazy pose grid for ``robot``: ``grid(robot, x=np.linspace(...), y=..., base=pose)``
    or ``grid(robot, {"x": ..., "theta": ...})``. Coordinates not named stay at ``base``
    (default ``robot.home``). Cable coordinates: x, y, z [m], alpha, beta, gamma [rad]
    (``R = Rz(α) Ry(β) Rx(γ)``); H4: x, y, z, theta. Axis values must be finite."""
    kind = robot.kind
    k = len(COORDS[kind])
    items = list((axes or {}).items()) if isinstance(axes, dict) else list(axes or [])
    items += list(kw.items())
    names, arrays = [], []
    for key, a in items:
        n = _coord_name(kind, key)
        if n in names:
            raise InputError(f"coordinate {n!r} given twice")
        arr = V.as_float_array(a, f"axis {n}")
        arr = np.atleast_1d(arr)
        if arr.ndim != 1:
            raise InputError(f"axis {n}: expected a 1-D array, got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise InputError(f"axis {n}: non-finite values")
        names.append(n)
        arrays.append(arr)
    b = V.fixed(robot.home if base is None else base, (k,), "base")
    return Grid(kind, names, arrays, b)


# ----------------------------------------------------------------------------------------
# plan and per-chunk evaluation (module-level so Dask can ship them)
# ----------------------------------------------------------------------------------------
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
        r = _core.scan_chunk_reduce(model, plan.rust_names, lo, hi, bins=bins, threads=threads, **kw, **extra)
        acc = {}
        for name in plan.names:
            c = plan.metric_cols[name][1]
            imin, imax = int(r["argmin"][c]), int(r["argmax"][c])
            acc[name] = {"min": float(r["min"][c]), "argmin": imin + (start - lo) if imin >= 0 else -1,
                         "max": float(r["max"][c]), "argmax": imax + (start - lo) if imax >= 0 else -1,
                         "sum": float(r["sum"][c]), "count": int(r["count"][c]), "hist": r["hist"][c]}
        return {"values": {}, "status": None, "acc": acc, "status_counts": np.asarray(r["status_counts"], np.int64)}
    if plan.rust_names:
        vals, status = _core.scan_chunk(model, plan.rust_names, lo, hi, threads=threads, **kw, **extra)
    else:
        vals, status = np.empty((n, 0)), np.zeros(n, np.uint8)
    status = np.array(status, dtype=np.uint8)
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
            st = np.asarray(st).reshape(-1).astype(np.uint8)
            fill = (status == 0) & (st != 0)
            status[fill] = st[fill]
    acc = {name: _acc_from_values(out.pop(name), start, plan.reduce[name]) for name in list(out) if name in plan.reduce}
    counts = np.bincount(status, minlength=256)[:8].astype(np.int64)
    return {"values": out, "status": status, "acc": acc, "status_counts": counts}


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


# ----------------------------------------------------------------------------------------
# results
# ----------------------------------------------------------------------------------------
@dataclass
class Summary:
    """Reduction of one metric over the evaluated poses (NaN skipped). ``argmin`` /
    ``argmax`` are flat indices into the grid (−1 if no value), ``*_index`` the matching
    multi-indices, ``*_pose`` the poses; ``hist`` the counts for ``bins`` (numpy.histogram
    semantics) when requested."""

    min: float
    argmin: int
    argmin_index: tuple
    argmin_pose: np.ndarray | None
    max: float
    argmax: int
    argmax_index: tuple
    argmax_pose: np.ndarray | None
    mean: float
    count: int
    hist: np.ndarray | None = None
    bins: np.ndarray | None = None


@dataclass
class ScanResult:
    """Result of :func:`scan`. ``res[name]``: the full metric array shaped like the grid
    (``(N,)`` for an ``(N, k)`` pose array, the axes' shape for a :class:`Grid`), or a
    :class:`Summary` for reduced metrics. ``status`` (grid-shaped uint8, None when every
    metric was reduced), ``status_counts`` (8,) over the evaluated poses, ``axes``
    (name → values) and ``base`` for grids, ``poses`` for explicit arrays, ``complete``,
    ``evaluated`` (grid-shaped bool), ``n_evaluated``, ``elapsed`` [s]."""

    kind: str
    metrics: list
    shape: tuple
    values: dict
    summaries: dict
    status: np.ndarray | None
    status_counts: np.ndarray
    evaluated: np.ndarray | None
    complete: bool
    n_evaluated: int
    axes: dict | None = None
    base: np.ndarray | None = None
    poses: np.ndarray | None = None
    elapsed: float = 0.0
    robot_name: str = ""
    chunk_size: int = DEFAULT_CHUNK
    _grid: Grid | None = field(default=None, repr=False)

    def __getitem__(self, name):
        if name in self.values:
            return self.values[name]
        if name in self.summaries:
            return self.summaries[name]
        raise KeyError(f"{name!r} is not a metric of this scan (metrics: {self.metrics})")

    def __contains__(self, name):
        return name in self.values or name in self.summaries

    def keys(self):
        return list(self.metrics)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))

    def pose(self, index) -> np.ndarray:
        """The pose at a flat index (or a multi-index tuple for grids)."""
        if self._grid is not None:
            return self._grid.pose(index)
        if isinstance(index, tuple):
            index = index[0]
        return np.asarray(self.poses)[int(index)].copy()

    def to_xarray(self):
        """An ``xarray.Dataset``: one variable per full metric and ``status`` (dims = the
        axes' names for grids, ``pose`` for pose arrays, with a ``poses`` (pose, coord)
        variable), summaries and metadata in ``attrs``. Needs xarray."""
        try:
            import xarray as xr
        except ImportError as exc:  # pragma: no cover
            raise ImportError("ScanResult.to_xarray needs xarray (pip install xarray)") from exc
        coords_names = COORDS[self.kind]
        if self.axes is not None:
            dims = tuple(self.axes)
            coords = {k: np.asarray(v) for k, v in self.axes.items()}
        else:
            dims = ("pose",)
            coords = {"pose": np.arange(self.shape[0]), "coord": list(coords_names)}
        data = {k: (dims, v) for k, v in self.values.items()}
        if self.status is not None:
            data["status"] = (dims, self.status)
        if self.evaluated is not None:
            data["evaluated"] = (dims, self.evaluated)
        if self.poses is not None:
            data["poses"] = (("pose", "coord"), np.asarray(self.poses))
        attrs = {"kind": self.kind, "robot": self.robot_name, "complete": int(self.complete),
                 "n_evaluated": self.n_evaluated, "status_counts": np.asarray(self.status_counts),
                 "metrics": ",".join(self.metrics), "chunk_size": self.chunk_size}
        if self.base is not None:
            attrs["base"] = np.asarray(self.base)
            attrs["base_coords"] = ",".join(coords_names)
        for name, s in self.summaries.items():
            for f in ("min", "argmin", "max", "argmax", "mean", "count"):
                attrs[f"{name}_{f}"] = getattr(s, f)
            if s.hist is not None:
                attrs[f"{name}_hist"] = np.asarray(s.hist)
                attrs[f"{name}_bins"] = np.asarray(s.bins)
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def save(self, path) -> None:
        """Write the result: ``.npz`` (numpy, default for other suffixes), ``.nc`` (netCDF
        via xarray) or ``.zarr`` (via xarray + zarr). Read an .npz back with
        :func:`load_scan`."""
        from pathlib import Path

        p = Path(path)
        if p.suffix in (".nc", ".netcdf"):
            self.to_xarray().to_netcdf(p)
            return
        if p.suffix == ".zarr":
            self.to_xarray().to_zarr(p, mode="w")
            return
        arrs = {f"value__{k}": v for k, v in self.values.items()}
        for name, s in self.summaries.items():
            arrs[f"summary__{name}"] = np.array([s.min, s.argmin, s.max, s.argmax, s.mean, s.count], dtype=float)
            if s.hist is not None:
                arrs[f"hist__{name}"] = np.asarray(s.hist)
                arrs[f"bins__{name}"] = np.asarray(s.bins)
        if self.status is not None:
            arrs["status"] = self.status
        if self.evaluated is not None:
            arrs["evaluated"] = self.evaluated
        if self.axes is not None:
            for k, v in self.axes.items():
                arrs[f"axis__{k}"] = v
            arrs["axes_order"] = np.array(list(self.axes))
        if self.base is not None:
            arrs["base"] = self.base
        if self.poses is not None:
            arrs["poses"] = np.asarray(self.poses)
        arrs["status_counts"] = np.asarray(self.status_counts)
        arrs["meta"] = np.array([self.kind, self.robot_name, str(int(self.complete)), str(self.n_evaluated),
                                 ",".join(self.metrics), ",".join(str(s) for s in self.shape), str(self.chunk_size)])
        np.savez_compressed(p, **arrs)  # numpy appends ".npz" when missing


def load_scan(path) -> ScanResult:
    """Read a :class:`ScanResult` written by ``res.save("….npz")``."""
    z = np.load(path, allow_pickle=False)
    kind, name, complete, n_eval, metrics, shape, chunk = [str(s) for s in z["meta"]]
    metrics = metrics.split(",") if metrics else []
    shape = tuple(int(s) for s in shape.split(",")) if shape else ()
    values = {k[len("value__"):]: z[k] for k in z.files if k.startswith("value__")}
    axes = None
    if "axes_order" in z.files:
        axes = {str(k): z[f"axis__{k}"] for k in z["axes_order"]}
    base = z["base"] if "base" in z.files else None
    summaries = {}
    for k in z.files:
        if k.startswith("summary__"):
            m = k[len("summary__"):]
            a = z[k]
            summaries[m] = _summary(float(a[0]), int(a[1]), float(a[2]), int(a[3]), float(a[4]), int(a[5]),
                                    z[f"hist__{m}"] if f"hist__{m}" in z.files else None,
                                    z[f"bins__{m}"] if f"bins__{m}" in z.files else None, shape, None)
    g = Grid(kind, list(axes), list(axes.values()), base) if axes is not None else None
    res = ScanResult(kind=kind, metrics=metrics, shape=shape, values=values, summaries=summaries,
                     status=z["status"] if "status" in z.files else None, status_counts=z["status_counts"],
                     evaluated=z["evaluated"] if "evaluated" in z.files else None, complete=bool(int(complete)),
                     n_evaluated=int(n_eval), axes=axes, base=base,
                     poses=z["poses"] if "poses" in z.files else None, robot_name=name, chunk_size=int(chunk), _grid=g)
    for m, s in res.summaries.items():
        s.argmin_pose = res.pose(s.argmin) if s.argmin >= 0 else None
        s.argmax_pose = res.pose(s.argmax) if s.argmax >= 0 else None
    return res


def _summary(vmin, imin, vmax, imax, mean, count, hist, bins, shape, posefn):
    def mi(i):
        return tuple(int(x) for x in np.unravel_index(i, shape)) if i >= 0 and shape else ()

    return Summary(min=vmin if imin >= 0 else math.nan, argmin=imin, argmin_index=mi(imin),
                   argmin_pose=posefn(imin) if (posefn and imin >= 0) else None,
                   max=vmax if imax >= 0 else math.nan, argmax=imax, argmax_index=mi(imax),
                   argmax_pose=posefn(imax) if (posefn and imax >= 0) else None,
                   mean=mean, count=count, hist=hist, bins=bins)


# ----------------------------------------------------------------------------------------
# scan
# ----------------------------------------------------------------------------------------
def _parse_metrics(robot, metrics):
    kind = robot.kind
    known = metrics_for(kind)
    if isinstance(metrics, str) or callable(metrics):
        metrics = [metrics]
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
    robot : :class:`parakin.CableRobot` or :class:`parakin.H4`
    grid : an ``(N, k)`` pose array, a :class:`Grid` (:func:`grid`), or a dict / list of
        ``(coordinate, axis)`` pairs (others at ``robot.home``)
    metrics : registered names (see the module docs; ``metrics_for(robot.kind)``), inline
        ``(name, fn)`` pairs or callables ``fn(poses (n, k)) -> (n,)`` (or ``(values,
        status)``)
    reduce : None (full output for every metric) or ``{metric: reducer}`` (or one reducer
        for all) with reducer ``"min"``, ``"max"``, ``"mean"``, ``"summary"`` (all give the
        same :class:`Summary`: min/argmin/max/argmax/mean/count), ``("hist", bins)`` or a
        list of these. Reduced metrics keep no per-pose output, so 1e8+ poses fit in
        bounded memory (with every metric reduced, ``status`` is None too and only
        ``status_counts`` is kept).
    chunk_size : poses per chunk (the unit of progress, interruption and Dask tasks;
        inside a chunk Rust splits the work over rayon threads)
    progress : True (tqdm bar), False, or a callable ``progress(done, total)`` called after
        every chunk (raising KeyboardInterrupt from it stops the scan cleanly)
    client : a ``dask.distributed.Client``: chunks are shipped to its workers, which call
        the same Rust kernel; results are identical to the local scan. Point it at a real
        cluster with ``Client("tcp://scheduler-host:8786")``; every worker needs the same
        parakin version installed (``pip install parakin`` in the workers' environment, e.g.
        ``dask worker tcp://scheduler-host:8786 --nthreads 1 --nworkers <cores>``). The
        robot and the grid are scattered once; explicit pose arrays travel chunk by chunk.
    threads : rayon threads per chunk (None = ``pk.set_threads`` default, 0 = all cores);
        with a ``client`` the default is 1 per task (give the workers one thread per core)
    branch : H4 IK branch (+1/−1 or four of them)

    Returns a :class:`ScanResult`. Interrupts: see the module docs.
    """
    from .h4 import _branch

    t0 = time.perf_counter()
    g, P = _as_grid(robot, grid)
    names, cols, rust_names = _parse_metrics(robot, metrics)
    red = _parse_reduce(reduce, names)
    chunk_size = int(chunk_size)
    if chunk_size < 1:
        raise InputError(f"chunk_size must be >= 1, got {chunk_size}")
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
    values = {n: np.full(N, np.nan) for n in full}
    status = np.full(N, NOT_EVALUATED, np.uint8) if keep_status else None
    evaluated = np.zeros(N, bool) if keep_status else None
    bounds = [(s, min(s + chunk_size, N)) for s in range(0, N, chunk_size)]
    accs: dict[int, dict] = {}
    counts = np.zeros(8, np.int64)
    done_chunks = []
    bar = None
    cb = progress if callable(progress) else None
    if progress is True:
        try:
            from tqdm.auto import tqdm

            bar = tqdm(total=N, desc="scan", unit="pose", leave=False)
        except ImportError:  # pragma: no cover
            bar = None

    def store(i, out):
        s, e = bounds[i]
        for n in full:
            values[n][s:e] = out["values"][n]
        if keep_status:
            status[s:e] = out["status"]
            evaluated[s:e] = True
        accs[i] = out["acc"]
        counts[:] += out["status_counts"]
        done_chunks.append(i)
        if bar is not None:
            bar.update(e - s)
        if cb is not None:
            cb(sum(bounds[j][1] - bounds[j][0] for j in done_chunks), N)

    complete = True
    try:
        if client is None:
            for i, (s, e) in enumerate(bounds):
                store(i, _eval_chunk(robot, plan, s, e, threads, None if P is None else P[s:e]))
        else:
            complete = _run_dask(client, robot, plan, bounds, P, threads, store)
    except KeyboardInterrupt:
        complete = False
    finally:
        if bar is not None:
            bar.close()
    if len(done_chunks) < len(bounds):
        complete = False
    n_eval = int(sum(bounds[i][1] - bounds[i][0] for i in done_chunks))
    posefn = (g.pose if g is not None else (lambda i: P[int(i)].copy()))
    summaries = {}
    for n in red:
        tot = {"min": math.inf, "argmin": -1, "max": -math.inf, "argmax": -1, "sum": 0.0, "count": 0, "hist": None}
        for i in sorted(accs):
            _merge(tot, accs[i][n])
        hist = tot["hist"]
        if red[n] is not None and hist is None:
            hist = np.zeros(red[n].size - 1, np.int64)
        mean = tot["sum"] / tot["count"] if tot["count"] else math.nan
        summaries[n] = _summary(tot["min"], tot["argmin"], tot["max"], tot["argmax"], mean, tot["count"],
                                None if hist is None else np.asarray(hist, np.int64), red[n], shape, posefn)
    vals = {n: v.reshape(shape) for n, v in values.items()}
    return ScanResult(kind=robot.kind, metrics=names, shape=shape, values=vals, summaries=summaries,
                      status=None if status is None else status.reshape(shape), status_counts=counts,
                      evaluated=None if evaluated is None else evaluated.reshape(shape), complete=complete,
                      n_evaluated=n_eval, axes=None if g is None else dict(zip(g.names, g.axes)),
                      base=None if g is None else g.base.copy(), poses=P, elapsed=time.perf_counter() - t0,
                      robot_name=getattr(robot, "name", ""), chunk_size=chunk_size, _grid=g)


def _run_dask(client, robot, plan, bounds, P, threads, store):
    """Ship the chunks to the workers of ``client``; store results as they complete."""
    try:
        from distributed import as_completed
    except ImportError as exc:  # pragma: no cover
        raise ImportError("scan(client=...) needs dask.distributed (pip install 'dask[distributed]')") from exc
    robot_f = client.scatter(robot, broadcast=True, hash=False)
    plan_f = client.scatter(plan, broadcast=True, hash=False)
    futures = {}
    for i, (s, e) in enumerate(bounds):
        f = client.submit(_eval_chunk, robot_f, plan_f, s, e, threads, None if P is None else P[s:e], pure=False)
        futures[f] = i
    try:
        for fut in as_completed(list(futures)):
            store(futures[fut], fut.result())
    except KeyboardInterrupt:
        client.cancel(list(futures))
        return False
    return True


# ----------------------------------------------------------------------------------------
# singularity search
# ----------------------------------------------------------------------------------------
@dataclass
class SingularitySearch:
    """Result of :func:`find_singularity`: ``pose`` (k,), ``value`` = |metric| there,
    ``metric_value`` (signed), ``evaluations`` (poses evaluated), ``method``, ``metric``,
    ``seed_pose`` / ``seed_value`` (the best grid seed, for grid+local)."""

    pose: np.ndarray
    value: float
    metric_value: float
    evaluations: int
    method: str
    metric: str
    seed_pose: np.ndarray | None = None
    seed_value: float | None = None


def _nelder_mead(f, x0, maxiter=2000, xatol=1e-10, fatol=0.0, scale=0.05):
    """Nelder–Mead in the unit box (points clipped to [0, 1]); returns (x, fx, n_eval)."""
    n = x0.size
    pts = [np.clip(x0, 0, 1)]
    for i in range(n):
        y = x0.copy()
        y[i] = y[i] + scale if y[i] + scale <= 1 else y[i] - scale
        pts.append(np.clip(y, 0, 1))
    S = np.array(pts)
    F = np.array([f(x) for x in S])
    nev = n + 1
    a, gmm, rho, sig = 1.0, 1.0 + 2.0 / n, 0.75 - 1.0 / (2 * n), 1.0 - 1.0 / n  # adaptive (Gao & Han 2012)
    for _ in range(maxiter):
        o = np.argsort(F, kind="stable")
        S, F = S[o], F[o]
        if np.max(np.abs(S[1:] - S[0])) <= xatol or (F[-1] - F[0]) <= fatol * max(abs(F[0]), 1e-300):
            break
        c = S[:-1].mean(axis=0)
        xr = np.clip(c + a * (c - S[-1]), 0, 1)
        fr = f(xr)
        nev += 1
        if fr < F[0]:
            xe = np.clip(c + gmm * (xr - c), 0, 1)
            fe = f(xe)
            nev += 1
            S[-1], F[-1] = (xe, fe) if fe < fr else (xr, fr)
        elif fr < F[-2]:
            S[-1], F[-1] = xr, fr
        else:
            if fr < F[-1]:
                xc = np.clip(c + rho * (xr - c), 0, 1)
            else:
                xc = np.clip(c + rho * (S[-1] - c), 0, 1)
            fc = f(xc)
            nev += 1
            if fc < min(fr, F[-1]):
                S[-1], F[-1] = xc, fc
            else:
                S[1:] = S[0] + sig * (S[1:] - S[0])
                F[1:] = [f(x) for x in S[1:]]
                nev += n
    i = int(np.argmin(F))
    return S[i], float(F[i]), nev


def find_singularity(robot, box_lo, box_hi, metric="det", method="grid+local", seed=0, *, n_grid=4096,
                     n_starts=4, maxiter=3000, threads=None, branch=1, popsize=30) -> SingularitySearch:
    """Global minimum of ``|metric|`` (``"det"`` or ``"sigma_min"``, or any registered Rust
    metric) over the pose box ``[box_lo, box_hi]`` (coordinates with lo = hi stay fixed).

    ``method="grid+local"``: a regular grid of about ``n_grid`` poses (box corners
    included) seeds a bounded Nelder–Mead refinement (in unit-box coordinates) from the
    ``n_starts`` best grid poses. ``method="de"``: ``scipy.optimize.differential_evolution``
    (needs scipy) with the Rust batched metric as the vectorised objective, seeded by
    ``seed``. Unreachable / undefined poses count as +inf. Both are searches, not proofs:
    a dense :func:`scan` validates them. The H4 ``det`` is det J⁻¹, which also vanishes at
    parallel singularities (det J_x = 0); use ``metric="det_jx"`` for those alone."""
    from .h4 import _branch

    kind = robot.kind
    k = len(COORDS[kind])
    lo = V.fixed(box_lo, (k,), "box_lo")
    hi = V.fixed(box_hi, (k,), "box_hi")
    if np.any(hi < lo):
        raise InputError("find_singularity: box_hi must be >= box_lo")
    spec = metrics_for(kind).get(metric)
    if spec is None or spec.rust is None:
        raise InputError(f"find_singularity: metric must be a Rust scan metric of a {kind} robot "
                         f"(e.g. 'det', 'sigma_min'), got {metric!r}")
    if kind == "cable" and spec.rust in ("det", "det_j2") and robot.n_cables != 6:
        raise InputError("find_singularity: det needs 6 cables; use metric='sigma_min'")
    thr = V.threads(threads)
    extra = {"branch": _branch(branch)} if kind == "h4" else {}
    free = np.flatnonzero(hi > lo)
    span = hi - lo
    count = [0]

    def batch(P):
        P = np.ascontiguousarray(np.atleast_2d(P), dtype=float)
        v, _ = _core.scan_chunk(robot._model, [spec.rust], 0, P.shape[0], poses=P, threads=thr, **extra)
        count[0] += P.shape[0]
        return v[:, 0]

    def obj_abs(P):
        v = np.abs(batch(P))
        return np.where(np.isnan(v), np.inf, v)

    def to_pose(u):
        P = np.tile(lo, (np.atleast_2d(u).shape[0], 1))
        P[:, free] = lo[free] + np.atleast_2d(u) * span[free]
        return P

    if free.size == 0:
        v = batch(lo[None])[0]
        return SingularitySearch(lo.copy(), abs(v), v, count[0], method, metric)
    if method == "grid+local":
        per = max(2, int(math.floor(n_grid ** (1.0 / free.size) + 1e-9)))
        axes = {COORDS[kind][c]: np.linspace(lo[c], hi[c], per) for c in free}
        g = grid(robot, axes, base=lo)
        seeds = g.poses()
        f = obj_abs(seeds)
        order = np.argsort(f, kind="stable")[:max(1, int(n_starts))]
        best_u, best_f = None, math.inf
        for j in order:
            u0 = (seeds[j, free] - lo[free]) / span[free]
            u, fu, _ = _nelder_mead(lambda u: float(obj_abs(to_pose(u))[0]), u0, maxiter=maxiter,
                                    scale=0.5 / per)
            if fu < best_f:
                best_u, best_f = u, fu
        pose = to_pose(best_u)[0]
        val = float(batch(pose[None])[0])
        return SingularitySearch(pose, abs(val), val, count[0], method, metric, seeds[order[0]].copy(),
                                 float(f[order[0]]))
    if method == "de":
        try:
            from scipy.optimize import differential_evolution
        except ImportError as exc:  # pragma: no cover
            raise ImportError("find_singularity(method='de') needs scipy") from exc

        def fun(x):
            x = np.asarray(x, dtype=float)
            if x.ndim == 1:
                return float(obj_abs(to_pose(x[None]))[0])
            r = obj_abs(to_pose(x.T))
            return np.where(np.isfinite(r), r, 1e300)

        res = differential_evolution(fun, [(0.0, 1.0)] * free.size, seed=seed, vectorized=True, updating="deferred",
                                     popsize=popsize, tol=0, atol=0, maxiter=maxiter // 10 + 1, polish=False)
        u, _, _ = _nelder_mead(lambda u: float(obj_abs(to_pose(u))[0]), np.asarray(res.x), maxiter=maxiter,
                               scale=1e-3)
        pose = to_pose(u)[0]
        val = float(batch(pose[None])[0])
        return SingularitySearch(pose, abs(val), val, count[0], method, metric)
    raise InputError(f"find_singularity: method must be 'grid+local' or 'de', got {method!r}")


__all__ = ["scan", "grid", "Grid", "ScanResult", "Summary", "register_metric", "metrics_for", "MetricSpec",
           "find_singularity", "SingularitySearch", "load_scan", "NOT_EVALUATED"]
