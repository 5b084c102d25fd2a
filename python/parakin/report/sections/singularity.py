"""Report section: H4 singularities and the linear complex approximation (chapter §4)."""

from __future__ import annotations

import time

import numpy as np

from ...h4.singularity import CHAPTER_ARCHITECTURE_POSE, CHAPTER_CONSTRAINT_POSE
from ..plots.singularity import plot_constraint_surface, plot_lcaa_map
from ..presets import is_h4_chapter
from ..render import Section, md_table, pyplot


def h4_singularities(robot, ctx):
    """Chapter §4: the two LCAA cases (printed vs computed after projection), σ / det J_S
    map near the architecture singularity (Figs. 21-22) and the constraint singular surface
    (Eq. 64, Fig. 20)."""


    plt = pyplot()
    t0 = time.perf_counter()
    md = []
    chapter = is_h4_chapter(robot)
    figs = []
    if chapter:
        pa = robot.project_to_singularity(CHAPTER_ARCHITECTURE_POSE, "architecture")
        pc = robot.project_to_singularity(CHAPTER_CONSTRAINT_POSE, "constraint")
        ra, rc = robot.lcaa(pa.pose), robot.lcaa(pc.pose)
        sa, sc = robot.singularities(pa.pose), robot.singularities(pc.pose)
        J = robot.governing_lines(pc.pose)

        def v(a):
            return "(" + ", ".join(f"{x:.4f}".replace("-0.0000", "0.0000") for x in np.asarray(a)) + ")"

        rows = [
            ["architecture (Eq. 62)", "pose (x, y, θ)", "(-9.5812, -9.4130, -1.5080)",
             "(" + ", ".join(f"{x:.6f}" for x in pa.pose[[0, 1, 3]]) + ")"],
            ["", "axis", "(0, 0, 1, -5.2937, -0.3331, 0)", v(ra.axis)],
            ["", "pitch", "-9.4047", f"{ra.pitch:.4f}"],
            ["", "σ", "0", f"{ra.sigma:.1e}"],
            ["", "Grassmann type", "Type I (3c)", f"{sa.type} ({sa.condition})"],
            ["constraint (Eq. 63)", "pose (x, y, θ)", "(-3.6683, 3.3709, -2.3905)",
             "(" + ", ".join(f"{x:.6f}" for x in pc.pose[[0, 1, 3]]) + ")"],
            ["", "S_C1", "(0.3599, -0.9330, 0)", v(J[3:, 4])],
            ["", "axis", "(0.9137, 0.3524, -0.2024, 0.3208, -0.2064, 1.0887)", v(rc.axis)],
            ["", "pitch", "1.0469", f"{rc.pitch:.4f}"],
            ["", "σ", "0", f"{rc.sigma:.1e}"],
        ]
        md.append(
            "The chapter's two cases (§4.4), evaluated with `M = Ω J_S J_Sᵀ Ω` (Ω swaps the direction and "
            "moment blocks), `D = diag(1,1,1,0,0,0)` via the exact 3×3 Schur reduction, |c| = 1, moments "
            "about the nacelle centre B, σ = √λ. The printed poses are rounded to 4 decimals; they are first "
            f"projected onto the singular sets (moved by {pa.moved:.1e} and {pc.moved:.1e}).\n\n"
            + md_table(["case", "quantity", "printed", "computed"], rows)
            + "\n\nThe chapter calls the architecture case Type I (3c); with its own Eq. (51) lines 1-2 always "
            "meet at C1 and lines 3-4 at C2 (|C1C2| = 2h), so the rank-deficient set is condition 3b (Type II). "
            f"det J_S there = {sa.det:.1e}, constraint factor {sa.constraint:.3f} (a pure architecture case). The computed axis "
            f"coordinate {ra.axis[3]:.5f} rounds to one unit below the printed -5.2937 (the chapter's exact pose lies "
            f"elsewhere on the singular curve inside its rounding box; at the rounded pose itself it reads "
            f"{robot.lcaa(CHAPTER_ARCHITECTURE_POSE).axis[3]:.5f}). At "
            f"the constraint case the rod columns stay independent (σ₄/σ₁ = {sc.rank_ratio:.2e}).")
        xs = np.linspace(-10.1, -9.1, 41 if ctx.quick else 121)
        ys = np.linspace(-9.9, -8.9, 41 if ctx.quick else 121)
        theta, z, mark = -1.5080, 0.0, pa.pose[:2]
    else:
        home = robot.home
        xs = home[0] + np.linspace(-10, 10, 41 if ctx.quick else 121)
        ys = home[1] + np.linspace(-10, 10, 41 if ctx.quick else 121)
        theta, z, mark = float(home[3]), float(home[2]), None
    m = robot.lcaa_map(xs, ys, theta=theta, z=z)
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.5))
    plot_lcaa_map(m, "sigma", ax=axs[0], mark=mark)
    plot_lcaa_map(m, "det", ax=axs[1], mark=mark, log=False)
    axs[0].set_title("log10 σ of the closest linear complex")
    axs[1].set_title("det J_S (white: det J_S = 0)")
    fig.tight_layout()
    fig.savefig(ctx.figure_path("h4_lcaa_map.png"), dpi=100)
    plt.close(fig)
    figs.append("h4_lcaa_map.png")
    reach = float(np.mean(m.reachable))
    fin = m.sigma[np.isfinite(m.sigma)]
    md.append(
        f"\n\nσ and det J_S over x ∈ [{xs[0]:g}, {xs[-1]:g}], y ∈ [{ys[0]:g}, {ys[-1]:g}] at θ = {theta:.4f}, "
        f"z = {z:g} ({xs.size}×{ys.size} grid; {100 * reach:.0f}% reachable"
        + (f"; σ from {fin.min():.1e} to {fin.max():.3g}" if fin.size else "") + "). "
        "σ vanishes along the whole det J_S = 0 curve (the parallel-singularity locus), not only at the "
        "rank-deficient pose.")
    nxy = 9 if ctx.quick else 25
    cx = np.linspace(-10, 10, nxy) + (0.0 if chapter else robot.home[0])
    cy = np.linspace(-10, 10, nxy) + (0.0 if chapter else robot.home[1])
    roots = robot.constraint_surface(cx, cy, n_theta=181 if ctx.quick else 361, z=z)
    ax = plot_constraint_surface(cx, cy, roots)
    ax.figure.savefig(ctx.figure_path("h4_constraint_surface.png"), dpi=100)
    plt.close(ax.figure)
    figs.append("h4_constraint_surface.png")
    n_roots = int(np.isfinite(roots).sum())
    md.append(
        f"\n\nConstraint singular surface (S_C1 × S_C2)·v = 0 (Eq. 64, Fig. 20): {n_roots} roots θ over a "
        f"{nxy}×{nxy} (x, y) grid (z = {z:g}; J_S does not depend on z). Computed in "
        f"{time.perf_counter() - t0:.2f} s.")
    return Section("Singularities and the linear complex approximation", "".join(md), figs)
