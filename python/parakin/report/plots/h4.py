"""Plots of H4 workspaces and architecture conditions (matplotlib, Agg-safe).

* :func:`workspace_slices` — x–y slices of an :class:`parakin.H4Workspace` at one z, one
  panel per θ, with the volume per θ in the titles.
* :func:`workspace_volume` — volume of the constant-orientation workspaces against θ.
* :func:`conditions_map` — the scale-free Eq. (5) / Eq. (57) measure ``|sc_sine|`` over an
  x–y slice (its zero set is the constraint-singular surface, Eq. 64).
"""

from __future__ import annotations

import numpy as np


def _plt():
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
        try:
            matplotlib.use("Agg")
        except Exception:  # pragma: no cover - backend already fixed by the user
            pass
    import matplotlib.pyplot as plt

    return plt


def workspace_slices(ws, z=None, thetas=None, path=None, max_panels=6):
    """x–y slices of ``ws`` (an :class:`parakin.H4Workspace`) at height ``z`` (default the
    z index with the most reachable voxels over all θ), one panel per θ index (at most
    ``max_panels``; ``thetas`` = indices to show). Returns the figure; saved to ``path``."""
    plt = _plt()
    if z is None:
        iz = int(np.argmax(ws.reachable.sum(axis=(0, 1, 2))))
    else:
        iz = int(np.argmin(np.abs(ws.zs - float(z))))
    idx = list(range(len(ws.thetas)))[:max_panels] if thetas is None else list(thetas)
    n = len(idx)
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n + 0.5, 3.4), squeeze=False)
    ext = [ws.xs[0], ws.xs[-1], ws.ys[0], ws.ys[-1]]
    for ax, it in zip(axes[0], idx):
        ax.imshow(ws.reachable[it, :, :, iz].T, origin="lower", extent=ext, cmap="Blues", vmin=0, vmax=1.3,
                  interpolation="nearest", aspect="equal")
        ax.set_title(f"θ = {np.degrees(ws.thetas[it]):.0f}°, V = {ws.volume[it]:.4g}", fontsize=9)
        ax.set_xlabel("x")
    axes[0][0].set_ylabel("y")
    fig.suptitle(f"Reachable, limit-respecting set: slice z = {ws.zs[iz]:.4g}"
                 + (" (with Eq. 5)" if ws.require_conditions else ""), fontsize=10)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


def workspace_volume(ws, path=None):
    """Volume of the constant-orientation workspaces against θ (degrees)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5, 3.2))
    ax.plot(np.degrees(ws.thetas), ws.volume, "o-")
    ax.set_xlabel("θ [deg]")
    ax.set_ylabel("volume")
    ax.set_title("Workspace volume per orientation")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


def conditions_map(h4, xs, ys, z, theta, path=None):
    """``log10 |sc_sine|`` (Eq. 57 / Eq. 5, scale-free) over the x–y grid at (z, θ)."""
    plt = _plt()
    X, Y = np.meshgrid(np.asarray(xs, float), np.asarray(ys, float), indexing="ij")
    P = np.stack([X.ravel(), Y.ravel(), np.full(X.size, float(z)), np.full(X.size, float(theta))], axis=-1)
    c = h4.architecture_conditions(P)
    with np.errstate(divide="ignore", invalid="ignore"):
        val = np.log10(np.abs(c.sc_sine)).reshape(X.shape)
    fig, ax = plt.subplots(figsize=(4.6, 3.8))
    im = ax.pcolormesh(X, Y, val, shading="auto", cmap="magma")
    fig.colorbar(im, ax=ax, label="log10 |(S_C1 × S_C2)·v|")
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(f"Eq. (5)/(57) measure, z = {z:g}, θ = {np.degrees(theta):.0f}°", fontsize=9)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


__all__ = ["workspace_slices", "workspace_volume", "conditions_map"]
