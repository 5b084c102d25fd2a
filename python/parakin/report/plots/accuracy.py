"""Figures for accuracy and tracking (matplotlib, Agg backend; each function returns the
figure and saves it when ``path`` is given).

* :func:`plot_tracking` — pose and length tracking errors over time (Eq. 46 simulation).
* :func:`plot_cable_shapes` — sagging cable curves along a trajectory (Su et al. Fig. 4),
  from the reference catenary model (inextensible catenaries, Eqs. 5-7).
* :func:`plot_monte_carlo` — running RMS with its standard error (convergence of the
  estimate) and histograms of the position error components, linear bound beside them.
"""

from __future__ import annotations

import numpy as np


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path):
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


def plot_tracking(res, path=None, title=None):
    """Tracking errors of a :class:`parakin.control.TrackingResult`: position error
    components [mm], orientation error [mrad] and actuator (length) errors [mm / units]."""
    plt = _plt()
    fig, ax = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    t = res.t
    for j, name in enumerate("xyz"):
        ax[0].plot(t, res.pose_error[:, j] * 1e3, lw=1, label=f"δ{name}")
    ax[0].set_ylabel("position error [mm]" if res.kind == "cable" else "position error [units × 1e-3]")
    ax[0].legend(fontsize=8, ncol=3)
    k = res.pose_error.shape[1]
    for j in range(3, k):
        ax[1].plot(t, res.pose_error[:, j] * 1e3, lw=1, label=("φx", "φy", "φz")[j - 3] if k == 6 else "δθ")
    ax[1].set_ylabel("orientation error [mrad]")
    ax[1].legend(fontsize=8, ncol=3)
    for i in range(res.length_error.shape[1]):
        ax[2].plot(t, res.length_error[:, i] * 1e3, lw=0.8, label=f"{i + 1}")
    ax[2].set_ylabel("length error [mm]" if res.kind == "cable" else "actuator error [units × 1e-3]")
    ax[2].set_xlabel("t [s]")
    ax[2].legend(fontsize=7, ncol=6, title="actuator", title_fontsize=7)
    ev = int(np.sum([np.sum(v) for v in res.saturation_events.values()]))
    rms = f"{res.rms_position_error * 1e3:.3g} mm" if res.kind == "cable" else f"{res.rms_position_error:.3g}"
    fig.suptitle(title or f"Tracking (Eq. 46 PID per actuator): RMS position error {rms}, "
                 f"saturation episodes {ev}, slack samples {int(res.slack.any(axis=1).sum())}", fontsize=9)
    fig.tight_layout()
    return _save(fig, path)


def cable_shapes(robot, poses, n=101):
    """Sagging cable curves (world frame) at each pose: ``(curves, statics)`` with
    ``curves`` a list over poses of ``(m, n, 3)`` arrays (base anchor first) from
    :meth:`CableRobot.cable_curves` with inextensible catenaries, and the batched
    :meth:`CableRobot.catenary_statics` of the same poses."""
    P = np.atleast_2d(np.asarray(poses, dtype=float))
    st = robot.catenary_statics(P, model="catenary")
    curves = [robot.cable_curves(pose, n=n, model="catenary") for pose in P]
    return curves, st


def plot_cable_shapes(robot, poses, path=None, labels=None, title=None):
    """Side views of the sagging cables (catenary statics) at a few poses along a
    trajectory, with the straight chords dashed: Su et al. Fig. 4."""
    plt = _plt()
    P = np.atleast_2d(np.asarray(poses, dtype=float))
    curves, st = cable_shapes(robot, P)
    fig, ax = plt.subplots(1, 2, figsize=(10, 4.5))
    colors = plt.cm.viridis(np.linspace(0, 0.9, len(P)))
    for k, cs in enumerate(curves):
        lab = None if labels is None else labels[k]
        for i, c in enumerate(cs):
            r = np.hypot(c[:, 0] - c[0, 0], c[:, 1] - c[0, 1])
            ax[0].plot(r, c[:, 2], color=colors[k], lw=1, label=lab if i == 0 else None)
            ax[0].plot([r[0], r[-1]], [c[0, 2], c[-1, 2]], color=colors[k], lw=0.5, ls="--")
            # sag below the chord vs the horizontal distance
            chord_z = c[0, 2] + (c[-1, 2] - c[0, 2]) * r / max(r[-1], 1e-12)
            ax[1].plot(r, chord_z - c[:, 2], color=colors[k], lw=1)
    ax[0].set_xlabel("horizontal distance from the tower [m]")
    ax[0].set_ylabel("z [m]")
    ax[0].set_title("cables (catenary solid, chord dashed)", fontsize=9)
    if labels is not None:
        ax[0].legend(fontsize=8)
    ax[1].set_xlabel("horizontal distance from the tower [m]")
    ax[1].set_ylabel("sag below the chord [m]")
    ax[1].set_title("sag", fontsize=9)
    fig.suptitle(title or f"{robot.name}: cable shapes along the trajectory (cf. Su et al. Fig. 4)", fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def plot_monte_carlo(mc, path=None, title=None, unit_scale=1e3, unit="mm"):
    """Monte Carlo convergence (running RMS of the position error ± 2 standard errors, the
    analytic linear RMS dashed) and histograms of δx, δy, δz with the linear worst-case
    bound marked."""
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    c = mc.convergence
    r = c["rms_position"] * unit_scale
    se = c["stderr_position"] * unit_scale
    ax[0].semilogx(c["n"], r, "o-", ms=3, label="running RMS position error")
    ax[0].fill_between(c["n"], r - 2 * se, r + 2 * se, alpha=0.3, label="± 2 standard errors")
    lin = float(np.sqrt(np.sum(mc.linear_rms[:3] ** 2))) * unit_scale
    ax[0].axhline(lin, ls="--", color="k", lw=1, label=f"linear model {lin:.3g} {unit}")
    if mc.requirement_rms is not None:
        ax[0].axhline(mc.requirement_rms * unit_scale, color="tab:red", lw=1,
                      label=f"requirement {mc.requirement_rms * unit_scale:.3g} {unit}")
    ax[0].set_xlabel("samples n")
    ax[0].set_ylabel(f"RMS position error [{unit}]")
    ax[0].legend(fontsize=8)
    ok = mc.status == 0
    w = np.asarray(mc.bound.worst)
    for j, name in enumerate("xyz"):
        ax[1].hist(mc.samples[ok, j] * unit_scale, bins=60, histtype="step", density=True, label=f"δ{name}")
        ax[1].axvline(w[j] * unit_scale, color=f"C{j}", lw=0.6, ls=":")
        ax[1].axvline(-w[j] * unit_scale, color=f"C{j}", lw=0.6, ls=":")
    ax[1].set_xlabel(f"error [{unit}] (dotted: linear worst-case bound at 3σ)")
    ax[1].set_ylabel("density")
    ax[1].legend(fontsize=8)
    fig.suptitle(title or f"Monte Carlo accuracy ({mc.method}, n = {len(mc.samples)}, seed {mc.seed})", fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


__all__ = ["plot_tracking", "plot_cable_shapes", "plot_monte_carlo", "cable_shapes"]
