"""Report section: force feasibility (Su et al. §3.2)."""

from __future__ import annotations

import numpy as np

from ...motion.fast2001 import fast_2001_trajectory
from ..presets import is_fast_2001
from ..render import Section, md_table, pyplot
from .wrench import tension_distribution_section


def force_feasibility(robot, ctx):
    """Tensions at home, feasibility along the FAST trajectory (or around home), Su §3.2.
    Redundant robots (m > 6): the tension distribution within the bounds instead of the
    least-squares tensions (:func:`.wrench.tension_distribution_section`)."""

    m = robot.n_cables
    if m > 6:
        return tension_distribution_section(robot, ctx)
    plt = pyplot()
    home = robot.home
    r0 = robot.force_feasibility(home)
    lines = [f"Statics `Jᵀ f = w` (Su et al. Eq. 45) with the platform weight at its centre of mass "
             f"(w = [0, 0, −{robot.weight:.6g} N, M]); tension bounds "
             f"[{robot.f_min.min():g}, {robot.f_max.max():g}] N; straight cables.", ""]
    ten0 = r0.unconstrained if m == 6 else r0.tensions
    lines.append(md_table(["cable", "tension at home [N]"], [(i, float(f)) for i, f in enumerate(ten0)]))
    lines += ["", f"Verdict at home: **{r0.verdict}** (exact: {r0.exact}, method {r0.method}, "
                  f"cond(J) = {r0.cond:.4g}, residual {r0.residual:.3g} ≤ tol {r0.residual_tol:.3g}: "
                  f"{r0.residual <= r0.residual_tol})."]
    is_fast = is_fast_2001(robot)
    if is_fast:
        t = np.linspace(0.0, 400.0, 401)
        along = robot.feasibility_along(fast_2001_trajectory, times=t)
        xlab = "t [s]"
        inrange = along.feasible[t <= 200.0]
        lines += ["", f"**Along the FAST example trajectory** (CONVENTIONS: t ∈ [0, 200 s], extended to "
                      f"400 s): feasible at all {int(inrange.size)} samples of [0, 200 s]: {bool(inrange.all())}; "
                      f"smallest tension on [0, 200 s] {float(along.min_tension[t <= 200].min()):.4g} N."]
        if along.loss_time is not None:
            lines.append(f"Feasibility is first lost at **t = {along.loss_time:.2f} s** (cable {along.cable} goes "
                         f"slack), beyond the default range.")
        lines.append("Paper (§3.2): no force singularity along the tracking trajectory and 'in the whole "
                     "six-dimensional workspace'. Reproduced for the trajectory on [0, 200 s]; the whole-"
                     "workspace claim cannot be checked (the workspace is not defined), and the trajectory "
                     "itself leaves the feasible set when extended (orientation-driven).")
    else:
        t = np.linspace(-1.0, 1.0, 201)
        span = 0.25 * float(np.ptp(robot.base, axis=0).max())
        P = np.tile(home, (t.size, 1))
        P[:, 0] += span * t
        along = robot.feasibility_along(P, times=t * span)
        xlab = "x offset from home [m]"
        lines += ["", f"**Around home** (x from −{span:.3g} to +{span:.3g} m): feasible at "
                      f"{int(along.feasible.sum())}/{t.size} samples."]
        if along.first_infeasible is not None:
            lines.append(f"First infeasible sample at x offset {along.loss_time:.4g} m.")
    fig, ax = plt.subplots(figsize=(7, 4))
    for i in range(m):
        ax.plot(along.times, along.tensions[:, i] / 1e3, lw=1.2, label=f"cable {i}")
    ax.axhline(robot.f_min.min() / 1e3, color="k", lw=0.8, ls="--")
    if along.loss_time is not None:
        ax.axvline(along.loss_time, color="tab:red", lw=1, ls=":", label="feasibility lost")
    ax.set_xlabel(xlab)
    ax.set_ylabel("tension [kN]")
    ax.set_title(f"{robot.name}: cable tensions (Jᵀ f = w)")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(ctx.figure_path("tensions.png"), dpi=110)
    plt.close(fig)
    return Section("Force feasibility", "\n\n".join(x for x in lines if x), ["tensions.png"])
