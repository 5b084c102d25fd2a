"""Report section: forward kinematics with sagging cables — the equilibria of one set of
unstretched lengths — and trajectory tracking with a sagging-cable cabin (straight vs sag).
In the cable report for six-cable robots with heavy cables; the tracking part for the FAST
preset (its trajectory)."""

from __future__ import annotations

import numpy as np

from ...motion.fast2001 import fast_2001_trajectory
from ...motion.tracking import compare_sag_tracking
from ..presets import is_fast_2001
from ..render import Section, md_table, pyplot

TITLE = "Forward kinematics and tracking with sagging cables"


def fk_equilibria_section(robot, ctx, pose=None):
    """Every equilibrium that the multi-start sag FK finds for the unstretched lengths of
    ``pose`` (default the robot's home pose), each with its stability label, in a box of
    ±30 m, ±π about z and x, ±0.5 rad about y around it."""
    pose = robot.home if pose is None else np.asarray(pose, float)
    model = "catenary" if robot.ea is None else "elastic"
    L0 = robot.catenary_statics(pose, model=model).unstretched
    half = np.array([30.0, 30.0, 30.0, np.pi, 0.5, np.pi])
    n = 32 if ctx.quick else 128
    e = robot.fk_equilibria(L0, pose - half, pose + half, model=model, n_starts=n)
    rows = [(np.array2string(e.pose[k], precision=4), "stable" if e.stable[k] else "unstable",
             float(e.eig[k, 0]), float(e.residual[k])) for k in range(e.count)]
    md = [f"Unstretched lengths of the pose {np.array2string(pose, precision=3)} ({model} cables): "
          f"**{e.count}** distinct equilibria from {n} deterministic starts (box centre + Halton points; "
          f"{e.n_converged} converged), **{e.n_stable}** stable. Stability: the Hessian of the potential "
          "energy in (p, rotation vector) — cables and weight — positive definite.",
          md_table(["pose (x, y, z, α, β, γ)", "stability", "smallest Hessian eigenvalue", "residual [N]"], rows)]
    return Section("FK equilibria", "\n\n".join(md)), e


def sag_tracking_section(robot, ctx, trajectory=None):
    """Tracking error of the PID loop with the cabin at the straight-cable FK vs at the
    sagging-cable equilibrium of the paid-out lengths (``simulate_tracking(plant=...)``).
    ``trajectory``: ``(times, poses)``; default the FAST trajectory on [0, 200 s]
    (``[0, 40 s]`` when quick)."""
    if trajectory is None:
        t = np.linspace(0.0, 40.0 if ctx.quick else 200.0, 401 if ctx.quick else 2001)
        trajectory = (t, fast_2001_trajectory(t))
    model = "catenary" if robot.ea is None else "elastic"
    c = compare_sag_tracking(robot, trajectory, model=model)
    md = ["The same PID loop (Eq. 46, default gains, ideal laser) with two cabin models: straight "
          "cables (the cabin at the straight-line FK of the paid-out lengths) and sagging cables (the "
          "paid-out lengths are unstretched lengths, the cabin at the catenary equilibrium; sag FK per "
          "sample). The laser feedback sees the sag error and the loop corrects it.",
          md_table(["cabin model", "RMS position [m]", "max position [m]", "RMS orientation [rad]",
                    "max orientation [rad]"], c.table)]
    figs = []
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for name, r in (("straight", c.straight), (model, c.sag)):
        ax.semilogy(r.t, np.maximum(np.linalg.norm(r.pose_error[:, :3], axis=1), 1e-12), label=name)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|position error| [m]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(ctx.figure_path("sag_tracking.png"), dpi=110)
    plt.close(fig)
    figs.append("sag_tracking.png")
    return Section("Tracking with sagging cables (straight vs sag)", "\n\n".join(md), figs), c


def sag_fk_and_tracking(robot, ctx):
    """Both parts as one report section: "FK equilibria" and "tracking with sagging cables
    (straight vs sag)"."""
    if robot.n_cables != 6:
        return Section(TITLE, f"Not analysed: the sagging-cable FK equilibria and the sag plant of the tracking "
                              f"loop are for six cables (this robot has {robot.n_cables}).")
    if not np.any(np.asarray(robot.cable_mass) > 0):
        return Section(TITLE, "Not analysed: the cables are massless (no sag); the straight-cable FK applies.")
    a, _ = fk_equilibria_section(robot, ctx)
    md = f"### {a.title}\n\n{a.markdown}"
    figs = list(a.figures)
    if is_fast_2001(robot):
        b, _ = sag_tracking_section(robot, ctx)
        md += f"\n\n### {b.title}\n\n{b.markdown}"
        figs += b.figures
    else:
        md += ("\n\nTracking with sagging cables: run `parakin.motion.tracking.compare_sag_tracking(robot, "
               "(times, poses))` with this robot's trajectory (the report has one only for the FAST preset).")
    return Section(TITLE, md, figs)


__all__ = ["TITLE", "fk_equilibria_section", "sag_tracking_section", "sag_fk_and_tracking"]
