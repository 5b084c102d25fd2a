"""Report sections beyond the robot overview and Jacobian checks.

Later work registers sections here with :func:`parakin.report.section` (forward
kinematics, statics, singularities, accuracy, tracking ...).
"""

# --- area: fk ---
import numpy as _np_fk

from .report import Section as _Section_fk, _plt as _plt_fk, md_table as _md_fk, section as _section_fk


@_section_fk("h4", 30, "Forward kinematics")
def _h4_forward_kinematics(robot, ctx):
    """Assembly modes of the chapter's example (§3.2.2), an IK∘FK round trip, κ at home
    and the degree-8 polynomial over T with its real roots."""
    plt = _plt_fk()
    rows = []
    ex_pose = _np_fk.array([5.0, -5.0, -30.0, _np_fk.pi / 6])
    q_ex = robot.ik_full(ex_pose)
    md = []
    if q_ex.ok:
        res = robot.fk(q_ex.q)
        for p, b, r in zip(res.poses, res.branches, res.residuals):
            rows.append((_np_fk.array2string(p, precision=4), b.tolist(), float(r.max()),
                         float(_np_fk.tan(p[3] / 2))))
        md.append(f"**Assembly modes** for q = IK(5, −5, −30, π/6) = {_np_fk.array2string(q_ex.q, precision=3)} "
                  f"(chapter §3.2.2 prints (5, −5, −30, 0.524) and (3, −7.95, −14.58, −2.47), T = 0.268 and "
                  f"−2.882):\n\n" + _md_fk(["pose (x, y, z, θ)", "branches", "max residual", "T = tan(θ/2)"], rows))
    # IK∘FK round trip on random poses near home
    rng = _np_fk.random.default_rng(0)
    n = 100 if ctx.quick else 400
    P = robot.home + _np_fk.c_[rng.uniform(-10, 10, (n, 3)), rng.uniform(-1.5, 1.5, (n, 1))]
    ik = robot.ik_full(P)
    P, Q = P[ik.ok], ik.q[ik.ok]
    fkb = robot.fk(Q)
    err = []
    for i in range(len(P)):
        k = int(fkb.count[i])
        if k == 0:
            err.append(_np_fk.inf)
            continue
        d = _np_fk.max(_np_fk.abs(fkb.poses[i, :k, :3] - P[i, :3]), axis=1)
        dth = _np_fk.abs(_np_fk.mod(fkb.poses[i, :k, 3] - P[i, 3] + _np_fk.pi, 2 * _np_fk.pi) - _np_fk.pi)
        err.append(float(_np_fk.min(_np_fk.maximum(d, dth))))
    err = _np_fk.array(err)
    maxres = float(_np_fk.nanmax(fkb.residuals)) if fkb.residuals.size else float("nan")
    md.append(f"**IK∘FK round trip** on {len(P)} random reachable poses: pose recovered in every case: "
              f"**{bool(_np_fk.all(err < 1e-7))}**, max pose error {err.max():.2e}, max closure residual "
              f"(Eq. 14, all modes) {maxres:.2e}; modes per q: {_np_fk.bincount(fkb.count.astype(int)).tolist()} "
              f"(count of q with 0, 1, 2, ... modes).")
    try:
        kappa = robot.condition_number(robot.home)
        md.append(f"**Condition number at home** (Eq. 42, 2-norm of the raw J⁻¹): **{kappa:.4f}** "
                  f"(chapter ≈ 8.56 at its origin pose).")
    except Exception as exc:  # pragma: no cover - singular home
        md.append(f"Condition number at home: not available ({exc}).")
    figs = []
    if q_ex.ok:
        c = robot.fk_polynomial(q_ex.q)
        T = _np_fk.linspace(-4, 2, 800)
        v = _np_fk.polyval(c, T) / _np_fk.max(_np_fk.abs(c))
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(T, _np_fk.sign(v) * _np_fk.log10(1 + _np_fk.abs(v) * 1e6), lw=1.5)
        rts = res.roots[res.roots.imag == 0].real
        ax.plot(rts, _np_fk.zeros_like(rts), "o", color="tab:red", label="real roots")
        for t in rts:
            ax.annotate(f"T = {t:.3f}", (t, 0), textcoords="offset points", xytext=(4, 8), fontsize=8)
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xlabel("T = tan(θ/2)")
        ax.set_ylabel("sign·log10(1 + 1e6 |F(T)|/max|c|)")
        ax.set_title(f"degree-{len(c) - 1} FK polynomial, q = IK(5, −5, −30, π/6)")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(ctx.figure_path("fk_polynomial.png"), dpi=110)
        plt.close(fig)
        figs.append("fk_polynomial.png")
    return _Section_fk("Forward kinematics", "\n\n".join(md), figs)


# --- area: statics ---
from .report import Section as _Section, _plt as _plt_statics, md_table as _md_table, section as _section


def _is_fast_preset(robot) -> bool:
    import numpy as _np

    from .cable import CableRobot

    f = CableRobot.fast_2001()
    return (robot.n_cables == 6 and _np.allclose(robot.base, f.base) and _np.allclose(robot.platform, f.platform)
            and robot.mass == f.mass and _np.allclose(robot.cable_mass, f.cable_mass))


@_section("cable", 30, "Sagging cables (catenary statics)")
def _catenary_statics_section(robot, ctx):
    """Statics at home with sagging cables, the Eq. (13) approximation error along the
    FAST trajectory (or around home), and the cable shapes at home (Su et al. §2)."""
    import numpy as _np

    from . import fast_2001_trajectory
    from .errors import ParakinError

    title = "Sagging cables (catenary statics)"
    if robot.n_cables != 6:
        return _Section(title, f"Catenary statics needs exactly 6 cables (square equilibrium system, "
                               f"Su Eq. 1); this robot has {robot.n_cables}. Skipped.")
    if not _np.any(robot.cable_mass > 0):
        note = "The cables are massless: the catenary equals the straight cable (shown for completeness).\n\n"
    else:
        note = ""
    model = "catenary"
    try:
        st = robot.catenary_statics(robot.home, model=model)
    except ParakinError as exc:
        return _Section(title, f"No catenary equilibrium at the home pose: {exc}")
    plt = _plt_statics()
    rows = [(i, st.H[i] / 1e3, st.V[i] / 1e3, st.V_base[i] / 1e3, st.T_platform[i] / 1e3, st.T_base[i] / 1e3,
             st.sag[i], st.lengths[i], st.straight[i], st.delta[i], str(st.cable_state[i])) for i in range(6)]
    tab = _md_table(["cable", "H [kN]", "V platform [kN]", "V base [kN]", "T platform [kN]", "T base [kN]",
                     "sag [m]", "arc S [m]", "chord S_l [m]", "S − S_l [m]", "state"], rows)
    q = robot.cable_mass * robot.g
    # --- approximation error along a path -------------------------------------------------
    fast = _is_fast_preset(robot)
    if fast:
        t = _np.linspace(0.0, 200.0, 201)
        P = fast_2001_trajectory(t)
        xlab, xs, where = "t [s]", t, "the FAST example trajectory (Eq. 8, t ∈ [0, 200] s)"
    else:
        span = 0.05 * float(_np.ptp(robot.base, axis=0).max())
        k = _np.linspace(-1.0, 1.0, 41)
        P = _np.tile(robot.home, (3 * k.size, 1))
        for j in range(3):
            P[j * k.size:(j + 1) * k.size, j] += span * k
        xs = _np.arange(len(P))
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
    n_bad = int(_np.sum(ae.status != 0))
    if _np.isfinite(ae.max):
        i0, c0 = ae.argmax
        Hs = ae.statics.H[i0, c0]
        at = f"t = {xs[i0]:g} s" if fast else f"pose index {i0}: {_np.array2string(P[i0], precision=3)}"
        worst = (f"The largest difference is **{ae.max:.3f} m** (cable {c0}, at {at}; "
                 f"H = {Hs / 1e3:.3g} kN there).")
    else:
        worst = "No pose converged."
    cmp = ""
    if fast:
        cmp = (f"\n\n**Compared with the paper.** Su et al. state a maximum error of 10 cm for Eq. (13). "
               f"We get {ae.max:.2f} m along the trajectory ({ae.max / 0.10:.0f}× the paper's value) and "
               f"{float(_np.abs(st.delta).max()):.2f} m already at home, with the paper's own cable weight "
               f"(0.0628 kg/cm) and cabin (20 t). To leading order S − S_l ≈ q² s⁴/(24 H² S_l) "
               f"(s the horizontal span): the cable weight squared, the span to the fourth power and the "
               f"inverse horizontal tension squared. The orientation along the trajectory unloads one cable "
               f"(H falls to {ae.statics.H.min() / 1e3:.1f} kN), which drives the maximum. The anchor layout "
               f"is an assumption (the paper's Fig. 3 is missing), but the home value depends only on the "
               f"span, drop, q and m g printed in the paper. The 10 cm figure is not reproduced "
               f"(docs/derivations/catenary.md §6).")
    if fast:
        from .reference.catenary import fast_2001_workspace_grid

        grid = fast_2001_workspace_grid()
        ag = robot.approximation_error(grid, model=model, warm_start=False)
        taut = _np.all(ag.statics.cable_state == "ok", axis=1) & (ag.status == 0)
        n_droop = int(_np.sum(_np.any(ag.statics.cable_state == "drooping", axis=1)))
        gmax = float(_np.nanmax(ag.per_pose[taut])) if taut.any() else float("nan")
        cmp += (f"\n\n**Workspace grid** ({len(grid)} poses: x, y ∈ {{−10, −5, 0, 5, 10}} m, z ∈ {{−155, −150, "
                f"−145}} m, α, β, γ ∈ {{−0.15, 0, 0.15}} rad; a box around the trajectory): max |S − S_l| = "
                f"**{gmax:.2f} m** over the {int(taut.sum())} poses with all cables taut; {n_droop} poses have a "
                f"drooping cable (V ≤ 0 at the cabin), where the difference reaches {ag.max:.0f} m; "
                f"min H over the grid {_np.nanmin(ag.statics.H) / 1e3:.2f} kN (the paper's claim that the "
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
        ax3.plot(*_np.c_[c[0], c[-1]], color="0.6", lw=0.8, ls="--")
        chord_z = _np.linspace(c[0, 2], c[-1, 2], len(c))
        xh = _np.hypot(c[:, 0] - c[0, 0], c[:, 1] - c[0, 1])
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
          f"q = {', '.join(f'{v:.4g}' for v in _np.unique(q))} N/m. V is the force on the platform (+ up).\n\n"
          + tab + "\n\n" + md_err)
    return _Section(title, md, ["catenary_error.png", "catenary_shapes.png"])

# --- area: forces ---
import numpy as _np

from .report import Section as _Section
from .report import _plt as _forces_plt
from .report import md_table as _md_table
from .report import section as _section


@_section("cable", 40, "Force feasibility")
def _force_feasibility_section(robot, ctx):
    """Tensions at home, feasibility along the FAST trajectory (or around home), Su §3.2."""
    from . import forces as _F
    from .trajectory import fast_2001_trajectory

    plt = _forces_plt()
    m = robot.n_cables
    home = robot.home
    r0 = robot.force_feasibility(home)
    lines = [f"Statics `Jᵀ f = w` (Su et al. Eq. 45) with the platform weight at its centre of mass "
             f"(w = [0, 0, −{robot.weight:.6g} N, M]); tension bounds "
             f"[{robot.f_min.min():g}, {robot.f_max.max():g}] N; straight cables.", ""]
    ten0 = r0.unconstrained if m == 6 else r0.tensions
    lines.append(_md_table(["cable", "tension at home [N]"], [(i, float(f)) for i, f in enumerate(ten0)]))
    lines += ["", f"Verdict at home: **{r0.verdict}** (exact: {r0.exact}, method {r0.method}, "
                  f"cond(J) = {r0.cond:.4g}, residual {r0.residual:.3g} ≤ tol {r0.residual_tol:.3g}: "
                  f"{r0.residual <= r0.residual_tol})."]
    is_fast = m == 6 and _np.allclose(home, [0, 0, -150.0, 0, 0, 0]) and abs(robot.mass - 20000.0) < 1e-9
    if is_fast:
        t = _np.linspace(0.0, 400.0, 401)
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
        t = _np.linspace(-1.0, 1.0, 201)
        span = 0.25 * float(_np.ptp(robot.base, axis=0).max())
        P = _np.tile(home, (t.size, 1))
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
    return _Section("Force feasibility", "\n\n".join(x for x in lines if x), ["tensions.png"])

# --- area: importers ---

# --- area: singularity ---
def _is_h4_chapter(robot):
    import numpy as np

    from .h4 import H4

    ref = H4.chapter_example()
    return all(np.array_equal(getattr(robot, k), getattr(ref, k))
               for k in ("rail_origins", "rail_dirs", "rod_lengths", "e1", "e2")) and \
        robot.h == ref.h and robot.d == ref.d


from .report import section as _section  # noqa: E402


@_section("h4", 40, "Singularities and the linear complex approximation")
def _h4_singularity_section(robot, ctx):
    """Chapter §4: the two LCAA cases (printed vs computed after projection), σ / det J_S
    map near the architecture singularity (Figs. 21-22) and the constraint singular surface
    (Eq. 64, Fig. 20)."""
    import time

    import numpy as np

    from .plots_singularity import plot_constraint_surface, plot_lcaa_map
    from .report import Section, _plt, md_table
    from .singularity import CHAPTER_ARCHITECTURE_POSE, CHAPTER_CONSTRAINT_POSE

    plt = _plt()
    t0 = time.perf_counter()
    md = []
    chapter = _is_h4_chapter(robot)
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

# --- area: scan ---
from .report import Section as _ScanSection, section as _scan_section, md_table as _scan_table


@_scan_section("any", 50, "Workspace singularity scan")
def _workspace_scan_section(robot, ctx):
    """Cable: det J along the FAST trajectory (or a line through home) and a global
    singularity search in a box around home; H4: an x-y slice of det J⁻¹ and reachability."""
    import numpy as np

    from . import plots_scan
    from .report import _plt
    from .workspace_scan import find_singularity, grid, scan

    plt = _plt()
    home = robot.home
    if robot.kind == "cable":
        is_fast = robot.n_cables == 6 and np.allclose(home, [0, 0, -150, 0, 0, 0])
        t = np.linspace(0.0, 200.0, 101 if ctx.quick else 401)
        if is_fast:
            from .trajectory import fast_2001_trajectory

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
              + "\n\n" + _scan_table(["quantity", "value", "where"], rows))
        return _ScanSection("Workspace singularity scan", md, ["scan_trajectory.png"])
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
          + _scan_table(["quantity", "value"], rows))
    return _ScanSection("Workspace singularity scan", md, ["scan_slice.png"])


# --- area: accuracy ---

from .report import section as _acc_section


@_acc_section("any", 60, "Accuracy and tracking")
def _accuracy_and_tracking(robot, ctx):
    """Worst-case bound, Monte Carlo and a short tracking simulation (parakin.accuracy,
    parakin.control)."""
    from .report_accuracy import accuracy_section

    return accuracy_section(robot, ctx)


# --- area: architecture ---
from .report import section as _arch_section  # noqa: E402


@_arch_section("h4", 35, "Architecture and physical workspace")
def _h4_architecture_section(robot, ctx):
    """Mobility (Eq. 1), conditions at home (Eqs. 5, 6, 57), the chapter's second FK
    solution checked for interference (§3.2.2) and a coarse workspace (§5)."""
    import numpy as np

    from . import h4_architecture as HA
    from . import plots_h4
    from .report import Section, md_table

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
    is_chapter = robot.name == "H4 (chapter example)"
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
