"""Scan results: :class:`ScanResult` (full metric arrays or :class:`Summary` reductions),
with xarray export, ``.npz`` save and :func:`load_scan`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._display import result_display
from .grid import COORDS, DEFAULT_CHUNK, Grid


@result_display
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


@result_display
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


__all__ = ["ScanResult", "Summary", "load_scan", "_summary"]
