"""Plots of the wrench-feasible workspace (capacity margin map) and the cable-cable distance
map over an x-y slice. Each function takes pyplot and returns the figure."""

from __future__ import annotations

import numpy as np


def plot_margin_map(plt, xs, ys, margin_box, margin_weight, *, title=""):
    """Capacity margin of the wrench box (colour, zero contour solid) and of the weight alone
    (zero contour dashed) over ``xs`` × ``ys`` (arrays (nx, ny), ``indexing="ij"``)."""
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    fig, ax = plt.subplots(figsize=(6.4, 5))
    v = np.nanmax(np.abs(margin_box)) if np.any(np.isfinite(margin_box)) else 1.0
    im = ax.pcolormesh(X, Y, margin_box, shading="auto", cmap="RdBu", vmin=-v, vmax=v)
    fig.colorbar(im, ax=ax, label="capacity margin s [N] (box around the weight)")
    for M, ls, lab in ((margin_box, "-", "s = 0 (box)"), (margin_weight, "--", "s = 0 (weight only)")):
        if np.nanmin(M) < 0 < np.nanmax(M):
            ax.contour(X, Y, M, levels=[0.0], colors="k", linestyles=ls, linewidths=1.2)
            ax.plot([], [], color="k", ls=ls, label=lab)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    return fig


def plot_distance_map(plt, xs, ys, dmin, clearance, *, title=""):
    """Smallest cable-cable distance over the slice, with the clearance contour."""
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    fig, ax = plt.subplots(figsize=(6.4, 5))
    im = ax.pcolormesh(X, Y, dmin, shading="auto", cmap="viridis")
    fig.colorbar(im, ax=ax, label="min distance between two cables [m]")
    if np.nanmin(dmin) < clearance < np.nanmax(dmin):
        ax.contour(X, Y, dmin, levels=[clearance], colors="tab:red", linewidths=1.2)
        ax.plot([], [], color="tab:red", label=f"clearance {clearance:.3g} m")
        ax.legend(fontsize=7, loc="upper right")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return fig
