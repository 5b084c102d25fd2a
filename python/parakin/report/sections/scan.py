"""Report section: workspace singularity scan."""

from __future__ import annotations

import numpy as np

from ...motion.fast2001 import fast_2001_trajectory
from ...scans import find_singularity, grid, scan
from ..plots import scan as plots_scan
from ..presets import is_fast_2001
from ..render import Section, md_table, pyplot


def workspace_scan(robot, ctx):
    """Cable: det J along the FAST trajectory (or a line through home) and a global
    singularity search in a box around home; H4: an x-y slice of det J⁻¹ and reachability."""


    plt = pyplot()
    home = robot.home
    if robot.kind == "cable":
        is_fast = is_fast_2001(robot)
        t = np.linspace(0.0, 200.0, 101 if ctx.quick else 401)
        if is_fast:
            P = fast_2001_trajectory(t)
            what = "the FAST trajectory (Su et al. Eq. 8, t in [0, 200 s])"
        else:
            span = 0.05 * float(np.ptp(robot.base, axis=0).max())
            P = home + np.outer(t / 200.0, [span, -span, -0.5 * span, -0.15, -0.15, 0.15])
            what = "a line from home (0.05 of the base span, 0.15 rad)"
        metric = "det" if robot.n_cables == 6 else "sigma_min"
        res = scan(robot, P, metrics=[metric, "cond"], progress=False)
        v = res[metric]
        fig, ax = plt.subplots(figsize=(6, 3.6))
        plots_scan.plot_trajectory_metric(t, v, ax=ax, label=metric,
                                          ylabel="det J [m³]" if metric == "det" else "σ_min(J)")
        ax.set_title(f"{metric} along {what.split(' (')[0]}")
        fig.tight_layout()
        fig.savefig(ctx.figure_path("scan_trajectory.png"), dpi=110)
        plt.close(fig)
        span = 0.04 * float(np.ptp(robot.base, axis=0).max())
        d = np.array([span, span, span, 0.1, 0.1, 0.1])
        fs = find_singularity(robot, home - d, home + d, metric=metric, n_grid=64 if ctx.quick else 729,
                              n_starts=1 if ctx.quick else 3, maxiter=200 if ctx.quick else 800)
        rows = [(f"min {metric} along the path", float(np.nanmin(v)), f"t = {t[int(np.nanargmin(v))]:.4g} s"),
                (f"max {metric} along the path", float(np.nanmax(v)), ""),
                ("max cond₂(J) along the path", float(np.nanmax(res["cond"])), ""),
                (f"global min |{metric}| in home ± {np.array2string(d, precision=3)}", fs.value,
                 "pose " + np.array2string(fs.pose, precision=4)),
                ("search evaluations (grid + Nelder–Mead)", fs.evaluations, "")]
        md = (f"{metric} of the standard Jacobian (row i = [u_iᵀ, ((R b_i) × u_i)ᵀ], Su Eq. 14) along {what}, "
              f"{len(t)} poses, and a global search of min |{metric}| (grid seeding + bounded Nelder–Mead) in a box "
              "around home. " + ("det J > 0 all along the path: no kinematic singularity (Su et al. Fig. 6 "
                                 "shows det J2 = l1…l6 det J, same sign). " if metric == "det" and np.all(v > 0) else "")
              + "\n\n" + md_table(["quantity", "value", "where"], rows))
        return Section("Workspace singularity scan", md, ["scan_trajectory.png"])
    n = 61 if ctx.quick else 161
    r = 30.0 if np.allclose(home, [0, 0, -42, 0]) else 0.5 * float(np.mean(robot.rod_lengths))
    g = grid(robot, x=home[0] + np.linspace(-r, r, n), y=home[1] + np.linspace(-r, r, n), base=home)
    res = scan(robot, g, metrics=["det", "det_jx", "reachable"], progress=False)
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.6))
    plots_scan.plot_slice(res, "det", ax=axs[0], title="det J⁻¹ (Eq. 35), θ and z of home")
    plots_scan.plot_slice(res, "reachable", ax=axs[1], cmap="Greys", contour_zero=False, title="reachable (Eq. 11)")
    for a in axs:
        a.set_aspect("equal")
    fig.tight_layout()
    fig.savefig(ctx.figure_path("scan_slice.png"), dpi=110)
    plt.close(fig)
    det = res["det"]
    reach = res["reachable"] == 1
    finite = det[np.isfinite(det)]
    sign_change = finite.size and finite.min() < 0 < finite.max()
    rows = [("grid", f"{n} × {n}, x, y in home ± {r:g}"), ("reachable fraction", float(reach.mean())),
            ("det J⁻¹ at home", float(scan(robot, home, metrics=["det"], progress=False)["det"][0])),
            ("det J⁻¹ range (reachable)", f"[{finite.min():.4g}, {finite.max():.4g}]" if finite.size else "—"),
            ("parallel singular curve (det J_x = 0) crosses the slice", "yes" if sign_change else "no"),
            ("time [s]", round(res.elapsed, 3))]
    md = ("Slice of the workspace through the home pose (z and θ of home): det J⁻¹ with J⁻¹ = J_q⁻¹ J_x (Eq. 35), "
          "blank where a chain cannot reach its rail (Eq. 11 discriminant < 0); the black line is det = 0.\n\n"
          + md_table(["quantity", "value"], rows))
    return Section("Workspace singularity scan", md, ["scan_slice.png"])
