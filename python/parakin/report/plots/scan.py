"""Plots of scan results: a metric along a trajectory (Su et al. 2001, Fig. 6: det J2 /
det J along the FAST tracking trajectory) and 2-D workspace slices (heat maps) of a
:class:`parakin.workspace_scan.ScanResult` over two axes.

Each function draws into ``ax`` (a new figure when None) and returns ``(fig, ax)``.
"""

from __future__ import annotations

import numpy as np


def _axes(ax, figsize=(6, 4)):
    if ax is None:
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=figsize)
        return fig, ax
    return ax.figure, ax


def plot_trajectory_metric(t, values, *, ax=None, label="det J", ylabel="det J [m³]", xlabel="t [s]",
                           mark_min=True, zero_line=True):
    """``values`` (N,) against ``t`` (N,) — e.g. ``pk.scan(cr, pk.fast_2001_trajectory(t),
    ["det"])["det"]`` (Su Fig. 6). Marks the minimum and the zero level."""
    t = np.asarray(t, dtype=float)
    v = np.asarray(values, dtype=float)
    if t.shape != v.shape or t.ndim != 1:
        raise ValueError(f"t and values must be 1-D of the same length, got {t.shape} and {v.shape}")
    fig, ax = _axes(ax)
    ax.plot(t, v, color="tab:blue", lw=1.5, label=label)
    if mark_min and np.any(np.isfinite(v)):
        i = int(np.nanargmin(v))
        ax.plot([t[i]], [v[i]], "o", color="tab:red", ms=5, label=f"min {v[i]:.4g} at {t[i]:.4g}")
    if zero_line and np.nanmin(v) < 0 < np.nanmax(v):
        ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig, ax


def plot_slice(res, metric, *, x=None, y=None, select=None, ax=None, log=False, absolute=False, cmap="viridis",
               title=None, colorbar=True, contour_zero=True):
    """Heat map of ``res[metric]`` over two axes of a grid scan (``x``, ``y``: axis names,
    default the first two). Further axes are fixed by ``select={name: index}`` (default
    index 0). NaN (unreachable / undefined) is left blank. ``log``: log10 of
    ``|value|``; ``absolute``: |value|. The zero contour is drawn where the metric changes
    sign (a singular curve)."""
    if res.axes is None or len(res.axes) < 2:
        raise ValueError("plot_slice needs a scan over a grid with at least two axes (pk.grid)")
    names = list(res.axes)
    x = names[0] if x is None else x
    y = names[1] if y is None else y
    if x not in names or y not in names or x == y:
        raise ValueError(f"x and y must be two different axes of the scan {names}")
    data = np.asarray(res[metric], dtype=float)
    if data.shape != tuple(len(res.axes[n]) for n in names):
        raise ValueError(f"{metric!r} is reduced in this scan; plot_slice needs its full output")
    select = dict(select or {})
    idx = tuple(slice(None) if n in (x, y) else int(select.get(n, 0)) for n in names)
    sl = data[idx]
    if names.index(x) > names.index(y):
        sl = sl.T  # now (x, y)
    fig, ax = _axes(ax, (6, 5))
    X, Y = res.axes[x], res.axes[y]
    val = np.abs(sl) if (absolute or log) else sl
    if log:
        with np.errstate(divide="ignore"):
            val = np.log10(val)
    mesh = ax.pcolormesh(X, Y, val.T, shading="auto", cmap=cmap)
    if colorbar:
        fig.colorbar(mesh, ax=ax, label=("log10 |%s|" % metric) if log else metric)
    if contour_zero and not (absolute or log):
        finite = sl[np.isfinite(sl)]
        if finite.size and finite.min() < 0 < finite.max():
            ax.contour(X, Y, np.where(np.isfinite(sl), sl, np.nan).T, levels=[0.0], colors="k", linewidths=1)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    fixed = [f"{n} = {res.axes[n][select.get(n, 0)]:.4g}" for n in names if n not in (x, y)]
    ax.set_title(title or f"{metric} over ({x}, {y})" + (f", {', '.join(fixed)}" if fixed else ""))
    return fig, ax


__all__ = ["plot_trajectory_metric", "plot_slice"]
