"""Report section: stiffness with sagging cables (straight vs catenary / elastic) — the
minimum eigenvalue of the equilibrium stiffness over a workspace slice and the sag-aware
accuracy bound against Su's straight one (``parakin.cable.stiffness``)."""

from __future__ import annotations

import numpy as np

from ...cable.model import CableRobot
from ...motion.fast2001 import fast_2001_trajectory
from ...status import Status
from ..presets import is_fast_2001
from ..render import Section, md_table, pyplot

#: Steel density [kg/m³] and an effective wire-rope modulus [Pa]: the EA assumed when the
#: robot has none (FAST: the paper gives the cable mass 6.28 kg/m but no EA).
STEEL_DENSITY = 7850.0
ROPE_MODULUS = 1.0e11

TITLE = "Stiffness with sagging cables (straight vs catenary/elastic)"


def assumed_ea(robot):
    """(EA per cable [N], assumed?): the robot's EA, else steel rope of its cable mass
    (``E ρ_cable/ρ_steel``)."""
    if robot.ea is not None:
        return np.asarray(robot.ea, dtype=float), False
    return ROPE_MODULUS * np.asarray(robot.cable_mass, dtype=float) / STEEL_DENSITY, True


def _with_ea(robot, ea):
    return CableRobot(robot.base, robot.platform, robot.mass, com=robot.com, cable_mass=robot.cable_mass, ea=ea,
                      f_min=robot.f_min, f_max=robot.f_max, g=robot.g, name=robot.name, home=robot.home)


def slice_poses(robot, n):
    """An n × n horizontal slice through ``robot.home`` (orientation of home), half-width
    a sixth of the base anchors' horizontal extent. Returns (xs, ys, poses (n·n, 6))."""
    r = 0.5 * float(np.max(np.ptp(np.asarray(robot.base)[:, :2], axis=0)))
    w = r / 3.0
    xs = robot.home[0] + np.linspace(-w, w, n)
    ys = robot.home[1] + np.linspace(-w, w, n)
    X, Y = np.meshgrid(xs, ys, indexing="xy")
    P = np.tile(robot.home, (n * n, 1))
    P[:, 0], P[:, 1] = X.ravel(), Y.ravel()
    return xs, ys, P


def sag_stiffness(robot, ctx):
    """Stiffness min-eigenvalue maps (straight bars, catenary, elastic catenary) over a
    horizontal slice, the sag-aware σ_min against the straight one, and the sag-aware
    accuracy bound against Su's straight bound (home and, for FAST, along the trajectory)."""
    if robot.n_cables != 6:
        return Section(TITLE, f"Not analysed: the unstretched lengths that hold the platform at a pose are unique "
                              f"only for 6 cables (this robot has {robot.n_cables}); "
                              "`cr.sensitivity(pose, unstretched=...)` takes them explicitly.")
    if not np.any(np.asarray(robot.cable_mass) > 0):
        return Section(TITLE, "Not analysed: the cables are massless (no sag); the straight-cable analyses apply.")
    plt = pyplot()
    ea, assumed = assumed_ea(robot)
    el = _with_ea(robot, ea)
    n = 9 if ctx.quick else 25
    xs, ys, P = slice_poses(robot, n)
    models = [("straight (elastic bars)", "straight"), ("catenary (inextensible)", "catenary"),
              ("elastic catenary", "elastic")]
    maps, rows = {}, []
    for label, m in models:
        r = el.sag_metrics(P, m)
        e = np.where(np.isin(r.status, (Status.OK, Status.SLACK)), r.stiffness_min_eig, np.nan)
        maps[label] = e.reshape(n, n)
        h = el.sag_metrics(robot.home, m)
        ok = np.isfinite(e)
        rows.append([label, f"{float(h.stiffness_min_eig):.4g}", f"{np.nanmin(e):.4g}" if ok.any() else "—",
                     f"{np.nanmax(e):.4g}" if ok.any() else "—", f"{int(np.sum(ok & (e <= 0)))}",
                     f"{float(h.sag_sigma_min):.6f}"])
    sig = el.singularities(robot.home)
    md = []
    ea_txt = (f"EA = {ea[0]:.3g} N assumed (steel rope of the cable mass: E = {ROPE_MODULUS:.1e} Pa × "
              f"ρ_cable/{STEEL_DENSITY:.0f} kg/m³; the robot gives no EA)" if assumed else f"EA = {ea[0]:.3g} N")
    md.append(
        "Equilibrium stiffness `A = −∂(W + w_g)/∂[p; φ]` (cables plus weight, small rotations "
        "`R ← exp([φ]×) R`), its symmetric part being the Hessian of the potential energy: the smallest "
        "eigenvalue is positive where the equilibrium is stable (mixed units N/m, N, N·m/rad). The unstretched "
        f"lengths at each pose are those that hold the platform there. {ea_txt}. Slice: z = {robot.home[2]:g} m, "
        f"orientation of home, {n}×{n} poses.\n\n"
        + md_table(["cables", "min eig at home", "min over slice", "max over slice", "poses not PD",
                    "sag σ_min at home"], rows)
        + f"\n\nStraight-cable σ_min(J) at home: {sig.sigma_min:.6f} (the sag σ_min uses the directions of "
          "∂f_i/∂L0_i instead of the chords; they coincide in the light-cable limit).")
    # accuracy: Su's straight bound vs the sag-aware one (unstretched-length errors)
    dl, dp = 0.10, 0.01
    if is_fast_2001(robot):
        T = fast_2001_trajectory(np.linspace(0.0, 100.0, 6 if ctx.quick else 21))
        where = "along fast_2001_trajectory, t ∈ [0, 100 s]"
    else:
        T = robot.home[None]
        where = "at home"
    arows = []
    for label, c, rob in [("straight (Su Eq. 49)", "straight", robot), ("catenary", "catenary", robot),
                          ("elastic catenary", "elastic", el)]:
        b = rob.accuracy_bound(T, dl, dp, cables=c)
        ok = np.isin(b.status, (Status.OK, Status.SLACK))
        w = np.nanmax(np.where(ok[:, None], b.worst, np.nan), axis=0) if ok.any() else np.full(6, np.nan)
        arows.append([label] + [f"{v * 100:.2f}" for v in w[:3]] + [f"{v:.4f}" for v in w[3:]] + [f"{int(ok.sum())}/{len(T)}"])
    md.append(
        f"**Accuracy bound with sag** ({where}; dl = {dl} m, dp = {dp} m, worst case over error signs, "
        "component-wise maximum): the straight bound maps length errors through `J⁻¹`; the sag-aware one maps "
        "errors of the unstretched (paid-out) lengths and of the anchors through the equilibrium sensitivity "
        "`A⁻¹ ∂W/∂(L0, anchors)`: with compliant (sagging or elastic) cables the equilibrium, not the cable "
        "geometry alone, fixes the pose, and the rotational geometric stiffness of the tensions "
        "(`[f_i]× [R b_i]×`) competes with the cables' axial (sag) stiffness.\n\n"
        + md_table(["cables", "x [cm]", "y [cm]", "z [cm]", "φx [rad]", "φy [rad]", "φz [rad]", "poses"], arows))
    fig, axes = plt.subplots(1, 3, figsize=(13, 4), sharey=True)
    for ax, (label, _) in zip(axes, models):
        e = maps[label]
        with np.errstate(invalid="ignore", divide="ignore"):
            img = np.where(e > 0, np.log10(e), np.nan)
        im = ax.pcolormesh(xs, ys, img, shading="auto", cmap="viridis")
        bad = ~(e > 0)
        if bad.any():
            X, Y = np.meshgrid(xs, ys, indexing="xy")
            ax.plot(X[bad], Y[bad], "x", color="tab:red", ms=4, label="not PD / failed")
            ax.legend(fontsize=7, loc="upper right")
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("x [m]")
        ax.set_aspect("equal")
        fig.colorbar(im, ax=ax, label="log10 min eig")
    axes[0].set_ylabel("y [m]")
    fig.suptitle(f"smallest stiffness eigenvalue, z = {robot.home[2]:g} m", fontsize=10)
    fig.tight_layout()
    fig.savefig(ctx.figure_path("sag_stiffness_map.png"), dpi=110)
    plt.close(fig)
    return Section(TITLE, "\n\n".join(md), ["sag_stiffness_map.png"])


__all__ = ["sag_stiffness", "assumed_ea", "slice_poses", "TITLE"]
