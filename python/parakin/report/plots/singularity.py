"""Plots of singularity analyses (matplotlib; imported lazily).

* :func:`plot_lcaa_map` — σ (or pitch, det J_S ...) of the closest linear complex over an
  (x, y) slice (H4 chapter Figs. 21-22), from :meth:`parakin.H4.lcaa_map`.
* :func:`plot_constraint_surface` — the constraint-singular surface θ(x, y) of Eq. (64)
  (Fig. 20), from :meth:`parakin.H4.constraint_surface`.
* :func:`plot_det_along` — a determinant along a trajectory (Su et al. Fig. 6: det J2).

Each function draws into ``ax`` (a new figure when None) and returns the axes.
"""

from __future__ import annotations

import numpy as np


def _axes(ax, projection=None, figsize=(6, 5)):
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=figsize)
    return fig.add_subplot(111, projection=projection)


def plot_lcaa_map(m, what="sigma", ax=None, log=None, mark=None, contour_det=True):
    """Colour map of ``getattr(m, what)`` (``"sigma"``, ``"pitch"``, ``"eigenvalue"``,
    ``"det"``, ``"constraint"``, ``"parallel"``) over the grid of an
    :class:`parakin.singularity.LCAAMap`. ``log`` (default: True for sigma/eigenvalue) plots
    log10|value|. Unreachable nodes stay blank. ``contour_det`` overlays the det J_S = 0
    curve (where σ vanishes too); ``mark`` (x, y) marks a pose (e.g. the projected Eq. 62
    pose)."""
    ax = _axes(ax)
    v = np.asarray(getattr(m, what), dtype=float)
    if log is None:
        log = what in ("sigma", "eigenvalue")
    label = what
    if log:
        with np.errstate(divide="ignore", invalid="ignore"):
            v = np.log10(np.maximum(np.abs(v), 1e-17))
        label = f"log10 |{what}|"
    im = ax.pcolormesh(m.x, m.y, v, shading="auto", cmap="viridis")
    ax.figure.colorbar(im, ax=ax, label=label)
    if contour_det and np.isfinite(m.det).sum() > 3 and m.x.shape[0] > 1 and m.x.shape[1] > 1:
        d = np.where(np.isfinite(m.det), m.det, np.nan)
        try:
            ax.contour(m.x, m.y, d, levels=[0.0], colors="w", linewidths=1.0)
        except (ValueError, TypeError):
            pass
    if mark is not None:
        ax.plot([mark[0]], [mark[1]], "r+", ms=12, mew=2)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(f"{what} of the closest linear complex, θ = {m.theta:.4f}, z = {m.z:g}")
    return ax


def plot_constraint_surface(xs, ys, roots, ax=None):
    """Scatter of the constraint-singular surface θ(x, y) (Eq. 64, Fig. 20): ``roots``
    (nx, ny, k) from :meth:`parakin.H4.constraint_surface` (NaN-padded)."""
    ax = _axes(ax, projection="3d", figsize=(7, 5.5))
    X, Y = np.meshgrid(np.asarray(xs, float), np.asarray(ys, float), indexing="ij")
    r = np.asarray(roots, dtype=float)
    ok = np.isfinite(r)
    Xb = np.broadcast_to(X[:, :, None], r.shape)[ok]
    Yb = np.broadcast_to(Y[:, :, None], r.shape)[ok]
    if ok.any():  # one scatter call (matplotlib 3-D is slow per call)
        ax.scatter(Xb, Yb, r[ok], s=3, c=r[ok], cmap="plasma", vmin=-np.pi, vmax=np.pi)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("θ [rad]")
    ax.set_title("constraint singularities (S_C1 × S_C2)·v = 0")
    return ax


def plot_det_along(t, det, ax=None, label="det J2", xlabel="t [s]"):
    """A determinant along a trajectory parameter (Su et al. Fig. 6)."""
    ax = _axes(ax, figsize=(6, 3.5))
    ax.plot(np.asarray(t, float), np.asarray(det, float), label=label)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(label)
    ax.legend()
    return ax


__all__ = ["plot_lcaa_map", "plot_constraint_surface", "plot_det_along"]
