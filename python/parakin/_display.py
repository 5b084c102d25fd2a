"""Notebook-friendly display of result objects, written once for every result dataclass.

:func:`result_display` is a class decorator (put it above ``@dataclass``) that gives a
result type

* ``__repr__``: a short readable summary - the class name, "single" or the batch size
  (or grid shape), the per-status counts of a batched result, and one line per field
  with its type, shape and a short value (range of a numeric array, counts of a boolean
  or text array, the values of a short vector);
* ``_repr_html_``: the same as a small HTML table (Jupyter);
* ``to_xarray()`` when ``grid=`` names the grid axes: an ``xarray.Dataset`` with one
  variable per field shaped like the grid and the axes as coordinates (xarray is an
  optional dependency, imported when called).

The batch size is read from the result's ``status`` field (or, without one, from
``success`` / ``feasible`` / ``ok`` / ``verdict``): an array means a batch, a scalar a
single pose. Nothing here depends on a particular result class.
"""

from __future__ import annotations

import dataclasses
import html

import numpy as np

from .status import Status

#: fields tried in order to tell a single result from a batch
BATCH_FIELDS = ("status", "success", "feasible", "ok", "verdict")
#: at most this many field lines in a summary (the rest are counted)
MAX_FIELDS = 20
#: each summary line is cut to this many characters
MAX_WIDTH = 100

__all__ = ["result_display", "summary_lines", "BATCH_FIELDS"]


def _num(x) -> str:
    x = float(x)
    return f"{x:.4g}"


def _counts(a, limit=4) -> str:
    vals, cnt = np.unique(np.asarray(a).astype(str).ravel(), return_counts=True)
    order = np.argsort(-cnt, kind="stable")
    parts = [f"{vals[i]} {cnt[i]}" for i in order[:limit]]
    if len(order) > limit:
        parts.append(f"… {len(order) - limit} more")
    return ", ".join(parts)


def _status_counts(st) -> str:
    a = np.asarray(st)
    if a.dtype.kind in "iu":
        names = {int(s): s.name for s in Status}
        vals, cnt = np.unique(a.ravel(), return_counts=True)
        return ", ".join(f"{names.get(int(v), str(int(v)))} {int(c)}" for v, c in zip(vals, cnt))
    if a.dtype.kind == "b":
        return f"{int(a.sum())}/{a.size} True"
    return _counts(a)


def _array(a: np.ndarray) -> str:
    shape = "(" + ", ".join(str(s) for s in a.shape) + ("," if a.ndim == 1 else "") + ")"
    head = f"{'str' if a.dtype.kind in 'OUS' else a.dtype} {shape}"
    if a.size == 0:
        return head
    k = a.dtype.kind
    if k == "b":
        return f"{head} {int(a.sum())}/{a.size} True"
    if k in "iuf":
        if a.ndim <= 1 and a.size <= 6:
            return "[" + ", ".join(_num(v) for v in a) + "]"
        fin = a[np.isfinite(a)] if k == "f" else a.ravel()
        txt = head
        if fin.size:
            txt += f" ∈ [{_num(fin.min())}, {_num(fin.max())}]"
        n_nan = a.size - fin.size
        if n_nan:
            txt += f", {n_nan} non-finite"
        return txt
    if k == "c":
        return head
    if a.ndim <= 1 and a.size <= 3:
        return "[" + ", ".join(repr(str(v))[:30] for v in a) + "]"
    return f"{head}: {_counts(a)}"


def _value(v) -> str:
    """One short text for a field value."""
    if v is None:
        return "None"
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return _num(v)
    if isinstance(v, str):
        return repr(v) if len(v) <= 40 else repr(v[:37] + "...")
    if isinstance(v, np.ndarray):
        return _array(v)
    if hasattr(type(v), "__parakin_display__"):
        return _header(v)
    if isinstance(v, dict):
        keys = list(v)
        txt = ", ".join(str(k) for k in keys[:5]) + (", …" if len(keys) > 5 else "")
        return f"dict ({len(keys)}): {txt}"
    if isinstance(v, (list, tuple)):
        if len(v) <= 6 and all(isinstance(x, (int, float, bool, str, np.number)) for x in v):
            return type(v).__name__ + " [" + ", ".join(_value(x) for x in v) + "]"
        return f"{type(v).__name__} of {len(v)}"
    if dataclasses.is_dataclass(v):
        return type(v).__name__
    r = repr(v)
    return r if len(r) <= 60 else type(v).__name__


def _batch(obj):
    """("single" | "batch", shape) from the first batch field the object has, else (None, None)."""
    for name in BATCH_FIELDS:
        if hasattr(obj, name):
            v = getattr(obj, name)
            if isinstance(v, np.ndarray) and v.ndim >= 1:
                return "batch", v.shape, name
            if v is not None:
                return "single", None, name
    return None, None, None


def _header(obj) -> str:
    cls = type(obj).__name__
    kind, shape, field = _batch(obj)
    if kind == "single":
        return f"{cls} (single)"
    if kind == "batch":
        if len(shape) == 1:
            return f"{cls} (batch of {shape[0]})"
        return f"{cls} (grid {' × '.join(str(s) for s in shape)} = {int(np.prod(shape))})"
    return cls


def _fields(obj):
    for f in dataclasses.fields(obj):
        if f.name.startswith("_") or not f.repr:
            continue
        yield f.name, getattr(obj, f.name)


def _status_text(v) -> str:
    a = np.asarray(v)
    if a.ndim == 0 and a.dtype.kind in "iu":
        code = int(a)
        return Status(code).name if code in Status._value2member_map_ else str(code)
    if a.ndim >= 1:
        shape = "(" + ", ".join(str(s) for s in a.shape) + ("," if a.ndim == 1 else "") + ")"
        return f"{'str' if a.dtype.kind in 'OUS' else a.dtype} {shape}: {_status_counts(a)}"
    return _value(v)


def _items(obj):
    """(label, text) per field; a dict of arrays gives one item per key."""
    for name, v in _fields(obj):
        if name == "status" and v is not None:
            yield name, _status_text(v)
        elif isinstance(v, dict) and 0 < len(v) <= 6 and all(isinstance(x, np.ndarray) for x in v.values()):
            for k, x in v.items():
                yield f"{name}[{k!r}]", _value(x)
        else:
            yield name, _value(v)


def summary_lines(obj) -> list[str]:
    """The lines of a result's summary: header (with the status counts of a batch), then
    one line per field (at most :data:`MAX_FIELDS`), each at most :data:`MAX_WIDTH` long."""
    lines = [_header(obj)]
    kind, _, field = _batch(obj)
    if kind == "batch":
        lines[0] += f" · {field}: {_status_counts(getattr(obj, field))}"
    items = list(_items(obj))
    shown = items[:MAX_FIELDS]
    width = min(max((len(n) for n, _ in shown), default=0), 24)
    lines += [f"  {n:<{width}}  {t}" for n, t in shown]
    if len(items) > MAX_FIELDS:
        lines.append(f"  … {len(items) - MAX_FIELDS} more fields")
    return [ln if len(ln) <= MAX_WIDTH else ln[:MAX_WIDTH - 1] + "…" for ln in lines]


def _repr(self) -> str:
    return "\n".join(summary_lines(self))


def _repr_html(self) -> str:
    head = summary_lines(self)[0]
    items = list(_items(self))
    rows = [f"<tr><th style='text-align:left'>{html.escape(n)}</th><td style='text-align:left'>{html.escape(t)}</td></tr>"
            for n, t in items[:MAX_FIELDS]]
    if len(items) > MAX_FIELDS:
        rows.append(f"<tr><td colspan='2'>… {len(items) - MAX_FIELDS} more fields</td></tr>")
    return (f"<table><caption style='text-align:left'><b>{html.escape(head)}</b></caption>"
            + "".join(rows) + "</table>")


def _grid_to_xarray(self, grid):
    try:
        import xarray as xr
    except ImportError as exc:  # pragma: no cover - optional dependency
        raise ImportError(f"{type(self).__name__}.to_xarray needs xarray (pip install xarray)") from exc
    coords = {}
    for dim, src in grid.items():
        c = src(self) if callable(src) else getattr(self, src)
        coords[dim] = np.asarray(c)
    dims = tuple(coords)
    shape = tuple(len(c) for c in coords.values())
    data, attrs = {}, {}
    axis_fields = {src for src in grid.values() if isinstance(src, str)}
    for name, v in _fields(self):
        if name in axis_fields or name in coords:
            continue
        if isinstance(v, np.ndarray) and v.shape == shape:
            data[name] = (dims, v)
        elif isinstance(v, np.ndarray) and v.ndim == 1 and [len(c) for c in coords.values()].count(v.size) == 1:
            data[name] = ((dims[[len(c) for c in coords.values()].index(v.size)],), v)
        elif isinstance(v, (bool, np.bool_)):
            attrs[name] = int(v)
        elif isinstance(v, (int, float, str, np.number)):
            attrs[name] = v
    attrs["result"] = type(self).__name__
    return xr.Dataset(data, coords=coords, attrs=attrs)


def result_display(cls=None, *, grid=None):
    """Class decorator for result dataclasses (apply it above ``@dataclass``): adds
    ``__repr__`` and ``_repr_html_`` (see the module docstring) and, with ``grid`` (a dict
    dim name → field name or ``fn(result) -> 1-D coordinates``, in the order of the array
    axes), ``to_xarray()``."""

    def wrap(c):
        c.__repr__ = _repr
        c._repr_html_ = _repr_html
        c.__parakin_display__ = True
        if grid is not None:
            def to_xarray(self):
                """An ``xarray.Dataset``: every field shaped like the grid as a variable, the
                grid axes as coordinates, scalar fields in ``attrs``. Needs xarray."""
                return _grid_to_xarray(self, grid)

            c.to_xarray = to_xarray
        return c

    return wrap if cls is None else wrap(cls)
