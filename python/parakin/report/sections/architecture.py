"""Report section: H4 architecture and physical workspace (chapter §2, §5)."""

from __future__ import annotations

import numpy as np

from ...h4 import architecture as HA
from ..plots import h4 as plots_h4
from ..presets import is_h4_chapter
from ..render import Section, md_table


def h4_architecture(robot, ctx):
    """Mobility (Eq. 1), conditions at home (Eqs. 5, 6, 57), the chapter's second FK
    solution checked for interference (§3.2.2) and a coarse workspace (§5)."""


    m = robot.mobility()
    terms = ", ".join(f"{k}: {v:+d}" for k, v in m.terms.items())
    c = robot.architecture_conditions(robot.home)
    cond_rows = [("Eq. (5) value [(w1×w2)×(w3×w4)]·v", float(c.eq5_value)),
                 ("Eq. (5) normalised (n12×n34)·v", float(c.eq5_normalized)),
                 ("Eq. (57) (S_C1×S_C2)·v", float(c.sc_sine)),
                 ("Eq. (6) sin∠(n12, v), sin∠(n34, v)", f"{c.eq6_sine_12:.4g}, {c.eq6_sine_34:.4g}"),
                 ("conditions hold", "yes" if c.ok else "NO: " + ", ".join(c.failed()))]
    md = [f"**Mobility, Eq. (1):** m = {m.mobility} (Σ dof = {m.dof_sum}, L = {m.loops} loops; {terms}).", "",
          "**Architecture conditions at the home pose** (scale-free sines; tolerance 1e-6):", "",
          md_table(["quantity", "value"], cond_rows), ""]
    is_chapter = is_h4_chapter(robot)
    if is_chapter:
        r = HA.second_solution_check(robot)
        rows = []
        for label, ck in (("mode 1 (Eq. 33)", r.check1), ("mode 2 (second solution)", r.check2)):
            s = ck.summary()
            rows.append((label, np.array2string(r.pose1 if ck is r.check1 else r.pose2, precision=5),
                         s["rod_rod_min"], f"{ck.rod_rod_pair[0]}-{ck.rod_rod_pair[1]}", s["parallelogram_min"],
                         s["rod_rail_min"], s["rod_nacelle_min"], np.degrees(s["cone_max_angle"]),
                         ", ".join(s["failed"]) or "none"))
        md += ["**The chapter's two real FK solutions for q = IK(5, −5, −30, π/6)** (§3.2.2; mode 2 by Newton on "
               "Eq. 14 from the printed rounded pose), checked with the default limits (assumed dimensions: rod-pair "
               "spacing 6, rod Ø 1, bars Ø 2, rails Ø 3, cones 40°, stroke ±40):", "",
               md_table(["mode", "pose", "rod–rod min", "pair", "parallelogram min", "rod–rail min",
                         "rod–nacelle min", "max cone [°]", "fails"], rows), "",
               f"Verdict: mode 2 is {'realizable' if r.realizable2 else 'not realizable'} with these dimensions"
               + ("" if r.realizable2 else f" (fails {', '.join(r.failed2)}; crossing parallelogram pairs: "
                  + ", ".join(f"{i + 1}-{j + 1}" for i in range(4) for j in range(i + 1, 4)
                              if r.check2.parallelogram_crossing[i, j]) + ")")
               + ". The chapter says the second solution cannot be realised because the parallelograms interfere; "
               "the crossing of parallelograms 1 and 4 appears for rod-pair spacings ≥ 2.85 (see "
               "docs/derivations/h4_architecture.md).", ""]
    n = 13 if ctx.quick else 25
    r_xy = 0.6 * float(np.min(robot.rod_lengths))
    r_z = 0.9 * float(np.min(robot.rod_lengths))
    xs = robot.home[0] + np.linspace(-r_xy, r_xy, n)
    ys = robot.home[1] + np.linspace(-r_xy, r_xy, n)
    zs = robot.home[2] + np.linspace(-r_z, r_z, n)
    thetas = robot.home[3] + np.radians([-60.0, -30.0, 0.0, 30.0, 60.0])
    ws = robot.workspace(xs, ys, zs, thetas)
    plots_h4.workspace_slices(ws, path=ctx.figure_path("h4_workspace.png"))
    import matplotlib.pyplot as plt

    plt.close("all")
    vol_rows = [(f"{np.degrees(t):.0f}", float(v)) for t, v in zip(ws.thetas, ws.volume)]
    fails = ", ".join(f"{k}: {v}" for k, v in ws.failures.items() if v)
    md += [f"**Workspace by discretisation (§5)**, {n}×{n}×{n} grid per θ (voxel {ws.voxel_volume:.4g}), default "
           "limits:", "", md_table(["θ [°]", "volume"], vol_rows), "",
           f"Union over θ {ws.volume_any:.4g}, intersection {ws.volume_all:.4g}. Grid poses failing each check "
           f"(among the IK-reachable ones; 'reachable' counts the unreachable): {fails or 'none'}."]
    return Section("Architecture and physical workspace", "\n".join(md), ["h4_workspace.png"])
