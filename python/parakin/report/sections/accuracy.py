"""Report section "Accuracy and tracking".

Cable robots: Su's worst-case bound (Eqs. 49-53) at home and along the trajectory (for the
FAST preset: the Eq. (8) trajectory on [0, 200 s], compared with the printed E_max and the
reason it differs), Monte Carlo RMS against the 10 mm requirement, the effect of straight
cables where they sag, a short tracking simulation and the cable shapes (Su Fig. 4).
H4: the bound (actuator, rod-length, rail tolerances), Monte Carlo, a tracking simulation.
"""

from __future__ import annotations

import time

import numpy as np

from ...motion import control as C
from ...motion.fast2001 import fast_2001_trajectory
from ...motion.trajectories import fast_2001_motion, point_to_point
from ...motion.tracking import simulate_tracking
from ...papers.su2001 import EMAX_PRINTED as SU2001_EMAX_PRINTED, worst_case_lower_bounds
from ..plots.accuracy import plot_cable_shapes, plot_monte_carlo, plot_tracking
from ..presets import is_fast_2001
from ..render import Section, md_table


def _close(fig):
    import matplotlib.pyplot as plt

    plt.close(fig)


def _fmt_pose_err(v, kind="cable"):
    v = np.asarray(v, dtype=float)
    if kind == "cable":
        return [f"{x * 100:.2f} cm" for x in v[:3]] + [f"{x:.4f} rad" for x in v[3:]]
    return [f"{x:.4g}" for x in v[:3]] + [f"{v[3]:.4g} rad"]


def accuracy_and_tracking(robot, ctx):
    if robot.kind == "cable":
        return _cable(robot, ctx)
    return _h4(robot, ctx)


def _cable(robot, ctx):
    t0 = time.perf_counter()
    md = []
    figs = []
    fast = is_fast_2001(robot)
    hdr = ["", "x", "y", "z", "φx", "φy", "φz"]
    b = robot.accuracy_bound(robot.home)
    rows = [("worst case (dl 10 cm, dp 1 cm)", *_fmt_pose_err(b.worst)),
            ("from length errors", *_fmt_pose_err(b.from_lengths)),
            ("from anchor errors", *_fmt_pose_err(b.from_anchors))]
    md.append("**Worst-case kinematic error bound** (Su et al. Eqs. 49-51: |E| ≤ |J_l⁻¹|Δl + |J_p|Δp, worst "
              "case over error signs, each component with its own sign pattern; orientation as a rotation "
              "vector about the world axes) at the home pose:\n\n" + md_table(hdr, rows))
    if fast:
        tr = fast_2001_motion(200.0, 1.0)
        along = robot.accuracy_along(tr)
        printed = SU2001_EMAX_PRINTED * np.array([0.01, 0.01, 0.01, 1, 1, 1])
        _, uni = worst_case_lower_bounds(robot, robot.home)
        rows = [("computed E_max, t ∈ [0, 200 s]", *_fmt_pose_err(along.emax)),
                ("attained at t [s]", *[f"{x:g}" for x in along.argmax_time]),
                ("printed Eq. (53)", *_fmt_pose_err(printed)),
                ("geometry-free lower bound", *_fmt_pose_err(uni))]
        md.append("**Along the Eq. (8) trajectory** (component-wise maximum, Su's E_max):\n\n" + md_table(hdr, rows) +
                  "\n\nThe printed E_max is **not reproducible**: any worst-case bound with Δl = 10 cm has every "
                  "position component ≥ 10 cm and every orientation component ≥ Δl/|b| = 0.033 rad for a 3 m "
                  "cabin (row k of J_l⁻¹ satisfies r_k·J_l[:, k] = 1), yet the print has x = 5.94 cm and "
                  "0.0047 rad. Fig. 3 (layout) is missing and the \"tracking workspace\" is not defined; no reading "
                  "tried (Euler-angle errors, RSS, signed sum, 200 min) matches (docs/derivations/"
                  "accuracy_control.md §2.4). What is reproduced: the largest position component "
                  f"({100 * along.emax[:3].max():.1f} cm) stays below the fine platform's 50 cm. At these "
                  "tolerances the linear bound is up to 26 % optimistic (exact FK at the worst corners).")
    # Monte Carlo
    n = 4000 if ctx.quick else 20000
    mc_lin = robot.monte_carlo_accuracy(robot.home, n=n, method="linear", requirement_rms=0.010, seed=1)
    redundant = robot.n_cables > 6
    # m > 6: independent length errors admit no pose with every cable at its length (the
    # exact FK has no solution), so only the linear (least-squares) propagation applies
    mcs = (mc_lin,) if redundant else (
        mc_lin, robot.monte_carlo_accuracy(robot.home, n=n // 4, method="fk", requirement_rms=0.010, seed=1))
    _close(plot_monte_carlo(mc_lin, ctx.figure_path("accuracy_monte_carlo.png")))
    figs.append("accuracy_monte_carlo.png")
    rows = [(f"{m.method}, n = {len(m.samples)}", f"{1e3 * m.rms_position:.1f} mm",
             f"{1e3 * m.percentiles['position'][95.0]:.1f} mm",
             ", ".join(f"{1e3 * x:.1f}" for x in m.rms[:3]) + " mm",
             "yes" if m.meets_requirement else "no", f"{m.sigma_scale_for_requirement:.3f}")
            for m in mcs]
    md.append("**Monte Carlo** at home: independent Gaussian errors, σ_l = 10/3 cm on each cable length, σ_p = 1/3 cm "
              "on each anchor coordinate (Su's tolerances read as 3σ), sampled in Rust from a seed:\n\n" +
              md_table(["method", "RMS position", "95 % of ‖δp‖", "RMS x, y, z", "meets 10 mm RMS",
                        "σ scale to meet it"], rows) +
              f"\n\nAnalytic linear RMS position {1e3 * np.sqrt(np.sum(mc_lin.linear_rms[:3] ** 2)):.1f} mm. "
              "This is the open-loop (length-controlled) accuracy; the laser feedback below removes most of it." +
              (f"\n\nExact-FK Monte Carlo not run: with m = {robot.n_cables} > 6 cables, independently perturbed "
               "lengths admit no pose with every cable at its length (the linear row is the least-squares pose "
               "error)." if redundant else ""))
    # sag effect
    if robot.n_cables == 6 and np.any(robot.cable_mass > 0):
        sp = np.vstack([robot.home, fast_2001_motion(200.0, 200.0).poses[-1]]) if fast else robot.home[None]
        try:
            se = robot.sag_effect(sp)
            rows = [(f"pose {k}", f"{np.abs(se.delta_l[k]).max():.3f} m",
                     f"{1e2 * np.linalg.norm(se.pose_error_fk[k, :3]):.1f} cm",
                     f"{1e2 * np.linalg.norm(se.pose_error_linear[k, :3]):.1f} cm") for k in range(len(sp))]
            md.append(f"**Straight cables where the cables sag** (sag model: {se.model}): catenary minus chord "
                      "length δl fed into the pose (chords shorter by δl when the straight-line lengths are paid "
                      "out):\n\n" + md_table(["pose", "max δl", "‖δp‖ exact FK", "‖δp‖ linear"], rows) +
                      ("\n\n(pose 0 = home, pose 1 = Eq. (8) at t = 200 s.) Su's 10 cm approximation error "
                       "(Eq. 13) is not what the stated cable weight gives with this layout." if fast else ""))
        except Exception as exc:  # the sag model may fail on odd robots: say so
            md.append(f"Sag effect not computed: `{type(exc).__name__}: {exc}`")
    elif np.any(robot.cable_mass > 0):
        md.append(f"Sag effect on the pose not analysed: the catenary statics needs exactly 6 cables "
                  f"(this robot has {robot.n_cables}).")
    # tracking
    if fast:
        t_end = 20.0 if ctx.quick else 60.0
        tr = fast_2001_motion(t_end, 0.05)
        winch, laser = C.FAST_WINCH, C.FAST_LASER
    else:
        span = 0.02 * float(np.ptp(robot.base, axis=0).max())
        goal = robot.home + np.r_[span, -span, 0.5 * span, 0.01, -0.01, 0.01]
        tr = point_to_point(robot.home, goal, vmax=0.2 * span, amax=0.2 * span, dt=0.05).resample(0.05)
        winch, laser = C.FAST_WINCH, C.FAST_LASER
    tun = C.tune_pid(winch, laser=laser, dt=0.05)
    res = simulate_tracking(robot, tr, tun.gains, winch, laser, seed=0)
    _close(plot_tracking(res, ctx.figure_path("tracking_error.png")))
    figs.append("tracking_error.png")
    ev = {k: int(v.sum()) for k, v in res.saturation_events.items()}
    if redundant:
        # the simulation's tensions are the minimum-norm solution (negative entries = "slack");
        # a redundant robot holds the cabin whenever a distribution within the bounds exists
        ok = np.all(np.isfinite(res.pose_actual), axis=1)
        tdist = robot.tension_distribution(res.pose_actual[ok], method="auto" if np.all(np.isfinite(robot.f_max))
                                           else "lp-sum")
        slack_txt = (f"samples without a tension distribution within the bounds (see Force feasibility) "
                     f"{int(np.sum(~np.asarray(tdist.success)) + np.sum(~ok))}")
    else:
        slack_txt = f"slack samples {int(res.slack.any(axis=1).sum())}"
    md.append(f"**Tracking simulation** (Eq. 46, one PID per winch, gains Ziegler-Nichols \"no overshoot\" K_P = "
              f"{tun.gains.kp:.3g}, K_I = {tun.gains.ki:.3g}, K_D = {tun.gains.kd:.3g}; illustrative winch τ = "
              f"{winch.tau} s, ≤ {winch.rate_limit} m/s, ≤ {winch.accel_limit} m/s²; laser delay {laser.delay} s, "
              f"noise {1e3 * laser.sigma_position:g} mm / {1e3 * laser.sigma_angle:g} mrad; quasi-static cabin, "
              f"straight cables; {tr.duration:g} s at {1 / (tr.times[1] - tr.times[0]):g} Hz): RMS position error "
              f"**{1e3 * res.rms_position_error:.2f} mm** (max {1e3 * res.max_position_error:.2f} mm), RMS "
              f"orientation error {1e3 * res.rms_orientation_error:.3f} mrad, saturation episodes {ev}, "
              f"{slack_txt}. With a delayed laser the cabin runs ahead of the "
              "reference by ≈ twist × delay (Eq. 46 compares the delayed measurement with the current reference).")
    if fast and robot.n_cables == 6:
        ts = np.array([0.0, 100.0, 200.0])

        _close(plot_cable_shapes(robot, fast_2001_trajectory(ts), ctx.figure_path("cable_shapes.png"),
                                 labels=[f"t = {x:g} s" for x in ts]))
        figs.append("cable_shapes.png")
    md.append(f"_Section computed in {time.perf_counter() - t0:.2f} s._")
    return Section("Accuracy and tracking", "\n\n".join(md), figs)


def _h4(robot, ctx):
    t0 = time.perf_counter()
    md, figs = [], []
    tol = 0.01
    b = robot.accuracy_bound(robot.home, tol, tol, tol)
    hdr = ["", "x", "y", "z", "θ"]
    rows = [("worst case", *_fmt_pose_err(b.worst, "h4")), ("actuators", *_fmt_pose_err(b.actuator, "h4")),
            ("rod lengths", *_fmt_pose_err(b.rod_length, "h4")),
            ("rail positions", *_fmt_pose_err(b.rail_position, "h4"))]
    md.append(f"**Worst-case error bound** at the home pose (linearised closure, Eq. 34: δX = J_x⁻¹[J_q δq + M δM + "
              f"A_iB_iᵀ δP]) for tolerances {tol} on each actuator position, rod length and rail-origin coordinate "
              "(robot units; the chapter gives no accuracy numbers of its own):\n\n" + md_table(hdr, rows))
    rng = np.random.default_rng(0)
    grid = robot.home + np.c_[rng.uniform(-10, 10, (400, 3)), rng.uniform(-0.5, 0.5, (400, 1))]
    al = robot.accuracy_along(grid, tol, tol, tol)
    okn = int(np.sum(al.status == 0))
    md.append(f"Over {len(grid)} random poses near home ({okn} reachable and regular) the component-wise maximum is "
              f"[{', '.join(f'{x:.4g}' for x in al.emax)}].")
    n = 2000 if ctx.quick else 10000
    mc = robot.monte_carlo_accuracy(robot.home, n=n, method="fk", seed=1)
    _close(plot_monte_carlo(mc, ctx.figure_path("accuracy_monte_carlo.png"), unit_scale=1.0, unit="units"))
    figs.append("accuracy_monte_carlo.png")
    md.append(f"**Monte Carlo** (exact FK by Newton on the closure, n = {n}, σ = {tol}/3 on every error source): RMS "
              f"[{', '.join(f'{x:.4g}' for x in mc.rms)}], RMS position {mc.rms_position:.4g}, 95 % of ‖δp‖ "
              f"{mc.percentiles['position'][95.0]:.4g}; linear model RMS "
              f"[{', '.join(f'{x:.4g}' for x in mc.linear_rms)}].")
    goal = robot.home + np.array([5.0, -5.0, 12.0, np.pi / 6])
    tr = point_to_point(robot.home, goal, vmax=[50, 50, 50, 2.0], amax=[200, 200, 200, 8.0], dt=0.005).resample(0.005)
    winch = C.WinchModel("velocity", tau=0.02, gain=1.0)
    laser = C.LaserModel(sigma_position=0.005, sigma_angle=1e-4, delay=0.005)
    tun = C.tune_pid(winch, laser=laser, dt=0.005)
    try:
        res = simulate_tracking(robot, tr, tun.gains, winch, laser, seed=0)
        _close(plot_tracking(res, ctx.figure_path("tracking_error.png")))
        figs.append("tracking_error.png")
        md.append(f"**Tracking simulation** of a {tr.duration:.2f} s point-to-point move to {np.round(goal, 3).tolist()} "
                  f"(PID per actuator on q from the IK, Ziegler-Nichols gains K_P = {tun.gains.kp:.3g}, K_I = "
                  f"{tun.gains.ki:.3g}, K_D = {tun.gains.kd:.3g}; actuator τ = {winch.tau} s; pose sensor delay "
                  f"{laser.delay} s, noise {laser.sigma_position}; nacelle pose by Newton FK): RMS position error "
                  f"**{res.rms_position_error:.4g}** (max {res.max_position_error:.4g}), RMS θ error "
                  f"{res.rms_orientation_error:.3g} rad.")
    except Exception as exc:
        md.append(f"Tracking simulation not run: `{type(exc).__name__}: {exc}`")
    md.append(f"_Section computed in {time.perf_counter() - t0:.2f} s._")
    return Section("Accuracy and tracking", "\n\n".join(md), figs)
