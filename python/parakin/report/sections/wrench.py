"""Report sections for redundant and user cable robots: the tension distribution within
``[f_min, f_max]`` (m > 6; :meth:`CableRobot.tension_distribution`, Rust), the
wrench-feasible workspace over an x-y slice (capacity margin, hyperplane shifting,
:meth:`CableRobot.capacity_margin`) and cable-cable interference of the straight cables
(closed-form segment distances, :func:`parakin.h4.architecture.segment_distance`).

Every function returns a :class:`Section`; where an analysis does not apply to the robot
the section says so in one line (no silent omission).
"""

from __future__ import annotations

import csv
import time

import numpy as np

from ...cable.forces import gravity_wrench
from ...geometry import rotation_zyx
from ...h4.architecture import segment_distance
from ..plots import wrench as plots_wrench
from ..render import Section, md_table, pyplot

#: relative tolerance of the "every tension within its bounds" check (of max |f_max|, |f_min|, 1 N)
BOUND_RTOL = 1e-9
#: half-width of the required wrench box: this fraction of the platform weight (forces, N) and
#: of weight × platform size L (moments, N·m)
BOX_FRACTION = 0.10
#: cable-cable clearance reported, as a fraction of the platform size L (no cable diameter in the model)
CLEARANCE_FRACTION = 0.01


def _scale(robot):
    """Platform size L [m]: the largest distance of a platform anchor from the platform origin."""
    L = float(np.max(np.linalg.norm(robot.platform, axis=1)))
    return L if L > 0 else 1.0


def _method(robot):
    """Distribution method and the sentence that states it: Pott's improved closed form with
    the exact fallback when f_max is finite, else the LP min Σ f (f_max may be infinite)."""
    if np.all(np.isfinite(robot.f_max)):
        return "auto", ("method `auto`: Pott's improved closed form (min ‖f − f_m‖₂, f_m = (f_min + f_max)/2), "
                        "falling back to the exact least-distance solution where the closed form fails")
    return "lp-sum", ("method `lp-sum` (min Σ f with the bounds, bounded simplex): f_max is infinite, so the "
                      "closed forms centred on (f_min + f_max)/2 do not apply")


def report_poses(robot):
    """Home and four poses around it (x, −y, z offsets of 0.1 / 0.1 / 0.05 of the base size,
    one tilted by 0.1 rad about each axis), with their labels."""
    s = 0.1 * float(np.ptp(robot.base, axis=0).max())
    home = robot.home
    off = [("home", np.zeros(6)), ("home + x", np.r_[s, 0, 0, 0, 0, 0]), ("home − y", np.r_[0, -s, 0, 0, 0, 0]),
           ("home + z", np.r_[0, 0, 0.5 * s, 0, 0, 0]), ("home tilted 0.1 rad", np.r_[0, 0, 0, 0.1, -0.1, 0.1])]
    return [k for k, _ in off], np.array([home + d for _, d in off])


def within_bounds(robot, f):
    """Per row: every tension within [f_min, f_max] up to :data:`BOUND_RTOL` (NaN rows: False)."""
    f = np.atleast_2d(f)
    lo, hi = robot.f_min, robot.f_max
    tol = BOUND_RTOL * max(1.0, float(np.max(np.abs(lo))), float(np.max(np.abs(hi[np.isfinite(hi)]), initial=0.0)))
    return np.all(np.isfinite(f), axis=1) & np.all(f >= lo - tol, axis=1) & np.all(f <= hi + tol, axis=1)


def tension_distribution_section(robot, ctx, title="Force feasibility"):
    """m > 6: the tension distribution at home and a few poses (method, verdict, every tension
    against its bounds), and along a line through home; replaces the least-squares tensions of
    the square case."""
    plt = pyplot()
    m = robot.n_cables
    method, how = _method(robot)
    labels, P = report_poses(robot)
    td = robot.tension_distribution(P, method=method)
    W = gravity_wrench(robot, P)
    J = robot.jacobian(P)
    res = np.linalg.norm(np.einsum("nij,ni->nj", J, np.nan_to_num(td.tensions)) - W, axis=1)
    inb = within_bounds(robot, td.tensions)
    lo, hi = robot.f_min, robot.f_max
    lines = [f"Redundant robot (m = {m} > 6): the statics `Jᵀ f = w` (Su et al. Eq. 45; w the platform weight at its "
             f"centre of mass, [0, 0, −{robot.weight:.6g} N, M]) has a {m - 6}-dimensional family of solutions. "
             f"Tension distribution within the bounds [f_min, f_max] per cable, {how}. Straight cables."]
    lines.append("**Tension distribution at the home pose:**")
    lines.append(md_table(["cable", "f_min [N]", "tension [N]", "f_max [N]", "within bounds"],
                          [(i, float(lo[i]), float(td.tensions[0, i]), float(hi[i]),
                            "yes" if lo[i] - 1e-9 <= td.tensions[0, i] <= hi[i] + 1e-9 else "no")
                           for i in range(m)]))
    lines.append("**Method and verdict per pose** (status: optimal / feasible = solution within the bounds, "
                 "infeasible = certified that none exists, not-found = the heuristic failed without proof; "
                 "label: exact or heuristic):")
    rows = []
    for k, name in enumerate(labels):
        f = td.tensions[k]
        ok = bool(td.success[k])
        rows.append((name, np.array2string(P[k], precision=3), str(td.method[k]), str(td.status[k]), str(td.label[k]),
                     float(np.min(f)) if ok else "—", float(np.max(f)) if ok else "—",
                     f"{res[k]:.2e}" if ok else "—", ("yes" if inb[k] else "**no**") if ok else "—"))
    lines.append(md_table(["pose", "pose [m, rad]", "method", "status", "label", "min f [N]", "max f [N]",
                           "‖Jᵀf − w‖ [N, N·m]", "all within bounds"], rows))
    lines.append("**Tensions per pose [N]:**")
    lines.append(md_table(["pose"] + [f"f_{i}" for i in range(m)],
                          [(name, *[float(v) if np.isfinite(v) else "—" for v in td.tensions[k]])
                           for k, name in enumerate(labels)]))
    with open(ctx.figure_path("tension_distribution.csv"), "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["pose", "x", "y", "z", "a", "b", "c", "status", "method"] + [f"f_{i}" for i in range(m)])
        for k, name in enumerate(labels):
            wr.writerow([name, *[repr(float(v)) for v in P[k]], td.status[k], td.method[k],
                         *[repr(float(v)) for v in td.tensions[k]]])
    # along a line through home (x), batched
    t = np.linspace(-1.0, 1.0, 81 if ctx.quick else 201)
    span = 0.25 * float(np.ptp(robot.base, axis=0).max())
    Q = np.tile(robot.home, (t.size, 1))
    Q[:, 0] += span * t
    ta = robot.tension_distribution(Q, method=method)
    solved = np.asarray(ta.success)
    counts = {s: int(np.sum(ta.status == s)) for s in np.unique(ta.status)}
    all_in = bool(np.all(within_bounds(robot, ta.tensions[solved]))) if solved.any() else True
    n_ok = int(solved.sum()) + int(np.sum(td.success))
    verdict = (f"in all {n_ok} poses with a distribution (these and the table's) every tension is within its "
               f"bounds: **{all_in and bool(np.all(inb[td.success]))}**" if n_ok else
               "**no pose has a tension distribution within the bounds** (the weight cannot be held there)")
    lines.append(f"**Along x through home** (offsets −{span:.3g} to +{span:.3g} m, {t.size} poses): status "
                 f"{', '.join(f'{k} {v}' for k, v in sorted(counts.items()))}; {verdict}.")
    fig, ax = plt.subplots(figsize=(7, 4))
    x = span * t
    for i in range(m):
        ax.plot(x, ta.tensions[:, i], lw=1.2, label=f"cable {i}")
    ax.axhline(float(lo.min()), color="k", lw=0.8, ls="--", label="f_min")
    if np.all(np.isfinite(hi)):
        ax.axhline(float(hi.max()), color="k", lw=0.8, ls=":", label="f_max")
    bad = ~solved
    if bad.any():
        ax.plot(x[bad], np.full(bad.sum(), float(lo.min())), "x", color="tab:red", ms=4, label="no distribution")
    ax.set_xlabel("x offset from home [m]")
    ax.set_ylabel("tension [N]")
    ax.set_title(f"{robot.name}: tension distribution ({method})")
    ax.legend(fontsize=7, ncol=3)
    fig.tight_layout()
    fig.savefig(ctx.figure_path("tensions.png"), dpi=110)
    plt.close(fig)
    return Section(title, "\n\n".join(lines), ["tensions.png"])


def _slice(robot, n):
    """x-y slice at the home z and orientation over the base's x-y extent (95 %)."""
    lo, hi = robot.base[:, :2].min(axis=0), robot.base[:, :2].max(axis=0)
    c, h = 0.5 * (lo + hi), 0.475 * (hi - lo)
    h = np.where(h > 0, h, 0.5 * float(np.ptp(robot.base, axis=0).max()))
    xs = c[0] + np.linspace(-h[0], h[0], n)
    ys = c[1] + np.linspace(-h[1], h[1], n)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    P = np.tile(robot.home, (n * n, 1))
    P[:, 0] = X.ravel()
    P[:, 1] = Y.ravel()
    return xs, ys, P


def wrench_feasible_workspace(robot, ctx):
    """Capacity margin of a wrench box around the weight over an x-y slice through home."""
    title = "Wrench-feasible workspace (capacity margin)"
    if not np.all(np.isfinite(robot.f_max)):
        return Section(title, f"Not analysed: the capacity margin needs finite tension limits and this robot has "
                              f"f_max = {robot.f_max.max():g} N (the available wrench set is unbounded). Give f_max "
                              f"in the robot file to get the wrench-feasible workspace.")
    t0 = time.perf_counter()
    n = 41 if ctx.quick else 101
    xs, ys, P = _slice(robot, n)
    L = _scale(robot)
    w = gravity_wrench(robot, P)
    mg = robot.weight
    d = BOX_FRACTION * mg * np.r_[1, 1, 1, L, L, L]
    weights = np.r_[1, 1, 1, 1 / L, 1 / L, 1 / L]
    s_box, st = robot.capacity_margin(P, w - d, w + d, weights=weights, return_status=True)
    s_g = robot.capacity_margin(P, w, w, weights=weights)
    valid = np.isfinite(s_box)
    frac_box = float(np.mean(s_box[valid] > 0)) if valid.any() else float("nan")
    frac_g = float(np.mean(s_g[valid] > 0)) if valid.any() else float("nan")
    wh = gravity_wrench(robot, robot.home)
    home_box = robot.capacity_margin(robot.home, wh - d, wh + d, weights=weights)
    home_g = robot.capacity_margin(robot.home, wh, wh, weights=weights)
    dt = time.perf_counter() - t0
    plt = pyplot()
    fig = plots_wrench.plot_margin_map(plt, xs, ys, s_box.reshape(n, n), s_g.reshape(n, n),
                                       title=f"capacity margin, z = {robot.home[2]:g} m, orientation of home")
    fig.savefig(ctx.figure_path("capacity_margin.png"), dpi=110)
    plt.close(fig)
    sv = s_box[valid]
    rows = [("slice", f"{n} × {n}: x ∈ [{xs[0]:.3g}, {xs[-1]:.3g}] m, y ∈ [{ys[0]:.3g}, {ys[-1]:.3g}] m, z and "
                      f"orientation of home"),
            ("required wrench box", f"weight ± {BOX_FRACTION:g} m g = ± {BOX_FRACTION * mg:.4g} N per force axis, "
                                    f"± {BOX_FRACTION * mg * L:.4g} N·m per moment axis"),
            ("capacity margin at home (box) [N]", float(home_box)),
            ("capacity margin at home (weight only) [N]", float(home_g)),
            ("**fraction of the slice with positive margin (box)**", f"**{frac_box:.4f}**"),
            ("fraction of the slice with positive margin (weight only)", f"{frac_g:.4f}"),
            ("margin range over the slice (box) [N]", f"[{sv.min():.4g}, {sv.max():.4g}]" if sv.size else "—"),
            ("poses not evaluated (cable of zero length)", int((~valid).sum())),
            ("time [s]", round(dt, 3))]
    md = (f"Wrench-feasible workspace over an x-y slice (Gouttefarde et al. 2011 hyperplane shifting; Guay et al. "
          f"2014 capacity margin): a pose belongs to it when every wrench of the required box is in the available "
          f"set {{Jᵀ f : f_min ≤ f ≤ f_max}}; the margin s is the distance from the box to the boundary of that "
          f"set (s > 0 inside). Moments are scaled by 1/L, L = {L:.4g} m (the platform size), so s is in N. "
          f"Straight cables; a sagging-cable margin is not computed (catenary statics needs exactly 6 cables).\n\n"
          + md_table(["quantity", "value"], rows))
    return Section(title, md, ["capacity_margin.png"])


def _pairs(robot):
    """Cable pairs (i < j) that share no anchor (cables that share one touch there by design)."""
    m = robot.n_cables
    out = []
    for i in range(m):
        for j in range(i + 1, m):
            if np.allclose(robot.base[i], robot.base[j]) or np.allclose(robot.platform[i], robot.platform[j]):
                continue
            out.append((i, j))
    return out


def min_cable_distance(robot, P, pairs):
    """(N,) smallest straight-cable distance over ``pairs`` and (N,) index of that pair."""
    R = rotation_zyx(P[:, 3], P[:, 4], P[:, 5])
    ends = P[:, None, :3] + np.einsum("nij,mj->nmi", R, robot.platform)  # (N, m, 3)
    D = np.empty((len(P), len(pairs)))
    for k, (i, j) in enumerate(pairs):
        D[:, k] = segment_distance(np.broadcast_to(robot.base[i], (len(P), 3)), ends[:, i],
                                   np.broadcast_to(robot.base[j], (len(P), 3)), ends[:, j])
    return D.min(axis=1), D.argmin(axis=1)


def cable_interference(robot, ctx):
    """Smallest distance between any two straight cables at home and over the x-y slice."""
    title = "Cable-cable interference"
    pairs = _pairs(robot)
    if not pairs:
        return Section(title, "Not analysed: every pair of cables shares an anchor.")
    t0 = time.perf_counter()
    n = 41 if ctx.quick else 101
    xs, ys, P = _slice(robot, n)
    L = _scale(robot)
    c = CLEARANCE_FRACTION * L
    dmin, arg = min_cable_distance(robot, P, pairs)
    dh, ah = min_cable_distance(robot, robot.home[None], pairs)
    close = dmin < c
    dt = time.perf_counter() - t0
    plt = pyplot()
    fig = plots_wrench.plot_distance_map(plt, xs, ys, dmin.reshape(n, n), c,
                                         title=f"min cable-cable distance, z = {robot.home[2]:g} m")
    fig.savefig(ctx.figure_path("cable_interference.png"), dpi=110)
    plt.close(fig)
    worst = int(np.nanargmin(dmin))
    rows = [("cable pairs checked", f"{len(pairs)} (of {robot.n_cables * (robot.n_cables - 1) // 2}; pairs sharing "
                                    f"an anchor are skipped)"),
            ("min distance at home [m]", f"{dh[0]:.4g} (cables {pairs[int(ah[0])][0]}, {pairs[int(ah[0])][1]})"),
            ("min distance over the slice [m]", f"{dmin[worst]:.4g} (cables {pairs[int(arg[worst])][0]}, "
                                                f"{pairs[int(arg[worst])][1]}, at x = {P[worst, 0]:.3g}, "
                                                f"y = {P[worst, 1]:.3g})"),
            (f"fraction of the slice closer than {c:.3g} m", f"{float(close.mean()):.4f}"),
            ("time [s]", round(dt, 3))]
    md = (f"Straight cables as segments from the base anchor to the platform anchor; the distance of every pair "
          f"by the closed-form segment distance (Ericson §5.1.9) over the same x-y slice as the capacity margin. "
          f"The model has no cable diameter: the clearance shown is {CLEARANCE_FRACTION:g} × the platform size "
          f"({c:.3g} m). Cable-platform and cable-environment collisions are not analysed (the model has no "
          f"platform or environment body).\n\n" + md_table(["quantity", "value"], rows))
    return Section(title, md, ["cable_interference.png"])


__all__ = ["tension_distribution_section", "wrench_feasible_workspace", "cable_interference", "report_poses",
           "within_bounds", "min_cable_distance"]
