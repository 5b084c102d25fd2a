"""Report section: the wrench-feasible workspace with sagging cables, straight vs catenary
(:func:`parakin.cable.forces.wrench_feasible_workspace_compare`, the sag-aware capacity
margin of ``docs/derivations/sag_statics.md``), over an x-y slice through home and along
horizontal rays from home (:func:`parakin.cable.forces.wrench_feasible_boundary`).

Not wired into ``analyze``; call :func:`sag_wrench_feasible_workspace` like the other
sections (``robot``, ``ctx``) → :class:`Section`.
"""

from __future__ import annotations

import time

import numpy as np

from ...cable.forces import gravity_wrench, wrench_feasible_boundary, wrench_feasible_workspace_compare
from ...status import Status
from ..render import Section, md_table, pyplot
from .wrench import BOX_FRACTION, _scale, _slice

TITLE = "Wrench-feasible workspace with sagging cables (straight vs catenary)"
#: tension limits used when the robot has none (f_max = ∞), as multiples of the largest
#: straight-cable tension at home: f_min = LOW × that, f_max = HIGH × that
LOW, HIGH = 0.1, 2.5
#: number of horizontal rays from home
N_RAYS = 8


def section_bounds(robot):
    """``(f_min, f_max, sentence)``: the robot's limits when f_max is finite, else limits
    derived from the straight-cable tensions at home (stated in the section)."""
    if np.all(np.isfinite(robot.f_max)):
        return robot.f_min, robot.f_max, "the robot's tension limits"
    t = robot.force_feasibility(robot.home).tensions
    tmax = float(np.nanmax(t))
    lo, hi = np.full(robot.n_cables, LOW * tmax), np.full(robot.n_cables, HIGH * tmax)
    return lo, hi, (f"f_min = {LOW:g} and f_max = {HIGH:g} × the largest straight-cable tension at home "
                    f"({tmax:.4g} N): the robot file gives no upper limit")


def _plot(plt, xs, ys, s0, s1, title):
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
    vals = np.concatenate([s0[np.isfinite(s0)], s1[np.isfinite(s1)]])
    vmax = float(np.max(np.abs(vals))) if vals.size else 1.0
    for ax, s, name in zip(axes, (s0, s1), ("straight cables", "catenary cables")):
        im = ax.pcolormesh(xs, ys, s.T, cmap="RdBu", vmin=-vmax, vmax=vmax, shading="auto")
        if np.nanmin(s) < 0 < np.nanmax(s):
            ax.contour(xs, ys, s.T, levels=[0.0], colors="k", linewidths=1.2)
        if name.startswith("catenary") and np.nanmin(s0) < 0 < np.nanmax(s0):
            ax.contour(xs, ys, s0.T, levels=[0.0], colors="k", linewidths=0.8, linestyles="--")
        ax.set_title(name)
        ax.set_xlabel("x [m]")
        ax.set_aspect("equal")
    axes[0].set_ylabel("y [m]")
    fig.colorbar(im, ax=axes, label="capacity margin [N]")
    fig.suptitle(title)
    return fig


def sag_wrench_feasible_workspace(robot, ctx, title=TITLE):
    """Capacity margin of the weight ± box over an x-y slice through home and the boundary
    along horizontal rays, with straight and with catenary cables side by side."""
    if not np.any(robot.cable_mass > 0):
        return Section(title, "Not analysed: the robot's cables have no mass (cable_mass = 0), so sagging "
                              "cables are straight and the straight-cable section applies unchanged.")
    t0 = time.perf_counter()
    n = 21 if ctx.quick else 61
    L = _scale(robot)
    mg = robot.weight
    lo, hi, how = section_bounds(robot)
    d = BOX_FRACTION * mg * np.r_[1, 1, 1, L, L, L]
    weights = np.r_[1, 1, 1, 1 / L, 1 / L, 1 / L]
    # boundary along horizontal rays from home
    ang = np.linspace(0, 2 * np.pi, N_RAYS, endpoint=False)
    D = np.c_[np.cos(ang), np.sin(ang), np.zeros(N_RAYS)]
    reach = 0.5 * float(np.ptp(robot.base[:, :2], axis=0).max())
    wh = gravity_wrench(robot, robot.home)
    kw = dict(reach=reach, weights=weights, samples=12 if ctx.quick else 32, refine=12 if ctx.quick else 24)
    r0 = wrench_feasible_boundary(robot, robot.home, D, wh - d, wh + d, (lo, hi), **kw)
    r1 = wrench_feasible_boundary(robot, robot.home, D, wh - d, wh + d, (lo, hi), cables="catenary", **kw)
    # the slice: 1.5 × the largest boundary distance around home (the base extent if unbounded)
    rb = np.concatenate([r0[np.isfinite(r0)], r1[np.isfinite(r1)]])
    if rb.size and rb.max() > 0:
        half = 1.5 * float(rb.max())
        xs = robot.home[0] + np.linspace(-half, half, n)
        ys = robot.home[1] + np.linspace(-half, half, n)
        X, Y = np.meshgrid(xs, ys, indexing="ij")
        P = np.tile(robot.home, (n * n, 1))
        P[:, 0], P[:, 1] = X.ravel(), Y.ravel()
    else:
        xs, ys, P = _slice(robot, n)
    w = gravity_wrench(robot, P)
    cmp = wrench_feasible_workspace_compare(robot, P, w - d, w + d, (lo, hi), weights=weights)
    s0, s1 = cmp.straight.margin, cmp.sag.margin
    nc = int(np.sum(cmp.sag.status == Status.NOT_CONVERGED))
    both = np.isfinite(s0) & np.isfinite(s1)
    f0 = float(np.mean(s0[both] >= 0)) if both.any() else float("nan")
    f1 = float(np.mean(s1[both] >= 0)) if both.any() else float("nan")
    dt = time.perf_counter() - t0
    plt = pyplot()
    fig = _plot(plt, xs, ys, s0.reshape(n, n), s1.reshape(n, n),
                f"capacity margin, z = {robot.home[2]:g} m (dashed: straight boundary)")
    fig.savefig(ctx.figure_path("capacity_margin_sag.png"), dpi=110)
    plt.close(fig)

    def fmt(r):
        return "beyond reach" if not np.isfinite(r) else f"{r:.4g}"

    rows = [("slice", f"{n} × {n}: x ∈ [{xs[0]:.3g}, {xs[-1]:.3g}] m, y ∈ [{ys[0]:.3g}, {ys[-1]:.3g}] m, z and "
                      f"orientation of home"),
            ("tension limits", how),
            ("cable weight per length q [N/m]", f"{float(np.max(robot.cable_mass * robot.g)):.4g}"),
            ("required wrench box", f"weight ± {BOX_FRACTION:g} m g per force axis, ± {BOX_FRACTION:g} m g L per "
                                    f"moment axis (L = {L:.4g} m)"),
            ("**fraction inside, straight cables**", f"**{f0:.4f}**"),
            ("**fraction inside, catenary cables**", f"**{f1:.4f}**"),
            ("poses lost / gained by sag", f"{int(cmp.lost.sum())} / {int(cmp.gained.sum())}"),
            ("poses where the sag fixed point did not converge (left out of both fractions)", nc),
            ("time [s]", round(dt, 3))]
    ray_rows = [(f"{np.degrees(a):.0f}°", fmt(a0), fmt(a1)) for a, a0, a1 in zip(ang, r0, r1)]
    md = (f"Sagging cables change the direction of the force at the platform (the catenary tangent, not the "
          f"chord) and add the cable weight, and the tension limit binds at the upper (base) end: the structure "
          f"matrix depends on the load. The margin is the hyperplane-shifting capacity margin of the load-dependent "
          f"wrench set linearised at the operating point of the box centre (fixed point on the cable tensions; "
          f"docs/derivations/sag_statics.md). Inextensible catenary cables; tension limits: {how}.\n\n"
          + md_table(["quantity", "value"], rows)
          + f"\n\n**Boundary along horizontal rays from home** (distance [m] at which the margin first turns "
            f"negative, within {reach:.4g} m):\n\n"
          + md_table(["direction", "straight [m]", "catenary [m]"], ray_rows))
    return Section(title, md, ["capacity_margin_sag.png"])


__all__ = ["sag_wrench_feasible_workspace", "section_bounds", "TITLE"]
