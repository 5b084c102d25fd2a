"""Report section: sagging cables (catenary statics, Su et al. §2)."""

from __future__ import annotations

import numpy as np

from ...errors import ParakinError
from ...motion.fast2001 import fast_2001_trajectory
from ...papers.su2001 import fast_2001_workspace_grid
from ..presets import is_fast_2001
from ..render import Section, md_table, pyplot


def catenary_statics(robot, ctx):
    """Statics at home with sagging cables, the Eq. (13) approximation error along the
    FAST trajectory (or around home), and the cable shapes at home (Su et al. §2)."""


    title = "Sagging cables (catenary statics)"
    if robot.n_cables != 6:
        return Section(title, f"Catenary statics needs exactly 6 cables (square equilibrium system, "
                               f"Su Eq. 1); this robot has {robot.n_cables}. Skipped.")
    if not np.any(robot.cable_mass > 0):
        note = "The cables are massless: the catenary equals the straight cable (shown for completeness).\n\n"
    else:
        note = ""
    model = "catenary"
    try:
        st = robot.catenary_statics(robot.home, model=model)
    except ParakinError as exc:
        return Section(title, f"No catenary equilibrium at the home pose: {exc}")
    plt = pyplot()
    rows = [(i, st.H[i] / 1e3, st.V[i] / 1e3, st.V_base[i] / 1e3, st.T_platform[i] / 1e3, st.T_base[i] / 1e3,
             st.sag[i], st.lengths[i], st.straight[i], st.delta[i], str(st.cable_state[i])) for i in range(6)]
    tab = md_table(["cable", "H [kN]", "V platform [kN]", "V base [kN]", "T platform [kN]", "T base [kN]",
                     "sag [m]", "arc S [m]", "chord S_l [m]", "S − S_l [m]", "state"], rows)
    q = robot.cable_mass * robot.g
    # --- approximation error along a path -------------------------------------------------
    fast = is_fast_2001(robot)
    if fast:
        t = np.linspace(0.0, 200.0, 201)
        P = fast_2001_trajectory(t)
        xlab, xs, where = "t [s]", t, "the FAST example trajectory (Eq. 8, t ∈ [0, 200] s)"
    else:
        span = 0.05 * float(np.ptp(robot.base, axis=0).max())
        k = np.linspace(-1.0, 1.0, 41)
        P = np.tile(robot.home, (3 * k.size, 1))
        for j in range(3):
            P[j * k.size:(j + 1) * k.size, j] += span * k
        xs = np.arange(len(P))
        xlab = "pose index (x, y, z sweeps of ±5 % of the base size)"
        where = "sweeps of x, y and z by ±5 % of the base size around the home pose"
    ae = robot.approximation_error(P, model=model)
    d = ae.per_cable
    fig, ax = plt.subplots(figsize=(7, 4))
    for i in range(6):
        ax.plot(xs, d[:, i], label=f"cable {i}")
    ax.axhline(0.10, color="k", ls="--", lw=1, label="paper: 10 cm")
    ax.set_xlabel(xlab)
    ax.set_ylabel("|S_i − S_li| [m]")
    ax.set_yscale("log")
    ax.set_title("Eq. (13): catenary minus straight length")
    ax.legend(fontsize=7, ncol=2)
    fig.subplots_adjust(left=0.1, right=0.97, bottom=0.13, top=0.9)
    fig.savefig(ctx.figure_path("catenary_error.png"), dpi=100)
    plt.close(fig)
    n_bad = int(np.sum(ae.status != 0))
    if np.isfinite(ae.max):
        i0, c0 = ae.argmax
        Hs = ae.statics.H[i0, c0]
        at = f"t = {xs[i0]:g} s" if fast else f"pose index {i0}: {np.array2string(P[i0], precision=3)}"
        worst = (f"The largest difference is **{ae.max:.3f} m** (cable {c0}, at {at}; "
                 f"H = {Hs / 1e3:.3g} kN there).")
    else:
        worst = "No pose converged."
    cmp = ""
    if fast:
        cmp = (f"\n\n**Compared with the paper.** Su et al. state a maximum error of 10 cm for Eq. (13). "
               f"We get {ae.max:.2f} m along the trajectory ({ae.max / 0.10:.0f}× the paper's value) and "
               f"{float(np.abs(st.delta).max()):.2f} m already at home, with the paper's own cable weight "
               f"(0.0628 kg/cm) and cabin (20 t). To leading order S − S_l ≈ q² s⁴/(24 H² S_l) "
               f"(s the horizontal span): the cable weight squared, the span to the fourth power and the "
               f"inverse horizontal tension squared. The orientation along the trajectory unloads one cable "
               f"(H falls to {ae.statics.H.min() / 1e3:.1f} kN), which drives the maximum. The anchor layout "
               f"is an assumption (the paper's Fig. 3 is missing), but the home value depends only on the "
               f"span, drop, q and m g printed in the paper. The 10 cm figure is not reproduced "
               f"(docs/derivations/catenary.md §6).")
    if fast:
        grid = fast_2001_workspace_grid()
        ag = robot.approximation_error(grid, model=model, warm_start=False)
        taut = np.all(ag.statics.cable_state == "ok", axis=1) & (ag.status == 0)
        n_droop = int(np.sum(np.any(ag.statics.cable_state == "drooping", axis=1)))
        gmax = float(np.nanmax(ag.per_pose[taut])) if taut.any() else float("nan")
        cmp += (f"\n\n**Workspace grid** ({len(grid)} poses: x, y ∈ {{−10, −5, 0, 5, 10}} m, z ∈ {{−155, −150, "
                f"−145}} m, α, β, γ ∈ {{−0.15, 0, 0.15}} rad; a box around the trajectory): max |S − S_l| = "
                f"**{gmax:.2f} m** over the {int(taut.sum())} poses with all cables taut; {n_droop} poses have a "
                f"drooping cable (V ≤ 0 at the cabin), where the difference reaches {ag.max:.0f} m; "
                f"min H over the grid {np.nanmin(ag.statics.H) / 1e3:.2f} kN (the paper's claim that the "
                f"horizontal forces stay positive holds).")
    md_err = (f"Approximation error of the straight-line model (Eq. 13) over {where}, {len(P)} poses "
              f"({n_bad} not OK: see status). {worst}{cmp}")
    # --- cable shapes at home --------------------------------------------------------------
    pts = robot.cable_curves(robot.home, n=61, model=model)
    fig = plt.figure(figsize=(11, 4.5))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax2 = fig.add_subplot(1, 2, 2)
    for i in range(6):
        c = pts[i]
        ax3.plot(*c.T, lw=1.5, label=f"cable {i}")
        ax3.plot(*np.c_[c[0], c[-1]], color="0.6", lw=0.8, ls="--")
        chord_z = np.linspace(c[0, 2], c[-1, 2], len(c))
        xh = np.hypot(c[:, 0] - c[0, 0], c[:, 1] - c[0, 1])
        ax2.plot(xh, c[:, 2] - chord_z, label=f"cable {i}")
    ax3.set_xlabel("x [m]"); ax3.set_ylabel("y [m]"); ax3.set_zlabel("z [m]")
    ax3.set_title("cables at home (dashed: chords)")
    ax2.set_xlabel("horizontal distance from base anchor [m]")
    ax2.set_ylabel("z − z_chord [m]")
    ax2.set_title("sag below the chord")
    ax2.legend(fontsize=7)
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.12, top=0.9, wspace=0.25)
    fig.savefig(ctx.figure_path("catenary_shapes.png"), dpi=100)
    plt.close(fig)
    md = (note + f"Inextensible catenary (Su Eqs. 4-7), platform equilibrium (Eq. 1) by Newton with the analytic "
          f"Jacobian: {st.iterations} iterations, residual {st.residual:.2e} N. Cable weight "
          f"q = {', '.join(f'{v:.4g}' for v in np.unique(q))} N/m. V is the force on the platform (+ up).\n\n"
          + tab + "\n\n" + md_err)
    return Section(title, md, ["catenary_error.png", "catenary_shapes.png"])
