"""Report sections common to both robot kinds: the robot overview and the Jacobian checks
(analytic Jacobian against finite differences of the inverse kinematics, condition map)."""

from __future__ import annotations

import math
import time

import numpy as np

from ...geometry import rotation_zyx
from ..render import Section, md_table, pyplot


def cable_robot(robot, ctx):
    plt = pyplot()
    rows = [("cables m", robot.n_cables), ("platform mass [kg]", robot.mass), ("weight [N]", robot.weight),
            ("g [m/s²]", robot.g), ("cable mass [kg/m]", ", ".join(f"{v:g}" for v in robot.cable_mass)),
            ("EA [N]", "inextensible" if robot.ea is None else ", ".join(f"{v:g}" for v in robot.ea)),
            ("tension bounds [N]", f"[{robot.f_min.min():g}, {robot.f_max.max():g}]"),
            ("home pose", np.array2string(robot.home, precision=4))]
    anchors = md_table(["i", "base a_i [m] (world)", "platform b_i [m] (platform)"],
                       [(i, np.array2string(a, precision=3), np.array2string(b, precision=3))
                        for i, (a, b) in enumerate(zip(robot.base, robot.platform))])
    ik = robot.ik_full(robot.home)
    R = rotation_zyx(*robot.home[3:])
    pts = robot.home[:3] + robot.platform @ R.T
    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot(projection="3d")
    for a, b in zip(robot.base, pts):
        ax.plot(*np.c_[a, b], color="tab:blue", lw=1)
    ax.scatter(*robot.base.T, color="k", s=12, label="base anchors")
    ring = np.r_[pts, pts[:1]]
    ax.plot(*ring.T, color="tab:red", lw=2, label="platform")
    ax.set_xlabel("x [m]"); ax.set_ylabel("y [m]"); ax.set_zlabel("z [m]")
    ax.set_title(f"{robot.name}: geometry at the home pose (straight cables)")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(ctx.figure_path("geometry.png"), dpi=110)
    plt.close(fig)
    ik_tab = md_table(["cable", "straight length [m]", "unit vector u_i"],
                      [(i, float(l), np.array2string(u, precision=4)) for i, (l, u) in enumerate(zip(ik.lengths, ik.units))])
    md = (md_table(["parameter", "value"], rows) + "\n\n" + anchors +
          "\n\n**Inverse kinematics at the home pose** (Su et al. Eqs. 9-12):\n\n" + ik_tab)
    return Section("Robot", md, ["geometry.png"])


def h4_robot(robot, ctx):
    plt = pyplot()
    rows = [("h", robot.h), ("d", robot.d), ("rod lengths M_i", np.array2string(robot.rod_lengths, precision=4)),
            ("E1", robot.e1.tolist()), ("E2", robot.e2.tolist()), ("home pose", robot.home.tolist())]
    rails = md_table(["chain", "rail origin P_i", "rail direction z_i"],
                     [(i + 1, robot.rail_origins[i].tolist(), np.array2string(robot.rail_dirs[i], precision=3))
                      for i in range(4)])
    q = robot.ik(robot.home)
    B = robot.ball_joints(robot.home)
    A = robot.rail_origins + q[:, None] * robot.rail_dirs
    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot(projection="3d")
    for i in range(4):
        top = robot.rail_origins[i] + (np.nanmax(q) + 20) * robot.rail_dirs[i]
        bot = robot.rail_origins[i] + (np.nanmin(q) - 20) * robot.rail_dirs[i]
        ax.plot(*np.c_[bot, top], color="0.6", lw=3)
        ax.plot(*np.c_[A[i], B[i]], color="tab:blue", lw=1.5)
    C = robot.home[:3]
    th = robot.home[3]
    C1 = C + robot.h * np.array([-math.cos(th), -math.sin(th), 0])
    C2 = C + robot.h * np.array([math.cos(th), math.sin(th), 0])
    ax.plot(*np.c_[C1, C2], color="tab:red", lw=3, label="nacelle C1-C2")
    ax.plot(*np.c_[B[0], B[1]], color="tab:red", lw=2)
    ax.plot(*np.c_[B[2], B[3]], color="tab:red", lw=2)
    ax.scatter(*A.T, color="k", s=15, label="actuators A_i")
    ax.set_title(f"{robot.name} at the home pose")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(ctx.figure_path("geometry.png"), dpi=110)
    plt.close(fig)
    ik_tab = md_table(["chain", "q_i (Eq. 11, branch +1)", "B_i (Eq. 12)"],
                      [(i + 1, float(q[i]), np.array2string(B[i], precision=4)) for i in range(4)])
    md = md_table(["parameter", "value"], rows) + "\n\n" + rails + "\n\n**Inverse kinematics at the home pose**:\n\n" + ik_tab
    return Section("Robot", md, ["geometry.png"])


def _fd_check(robot, poses):
    """Max |analytic − central finite difference| of the Jacobian over ``poses``."""
    worst = 0.0
    h = 1e-6
    for pose in poses:
        if robot.kind == "cable":
            J = robot.jacobian(pose)
            R = rotation_zyx(*pose[3:])
            fd = np.empty_like(J)

            def L(p, R):
                return np.linalg.norm(p + robot.platform @ R.T - robot.base, axis=1)

            for k in range(3):
                e = np.zeros(3)
                e[k] = h
                fd[:, k] = (L(pose[:3] + e, R) - L(pose[:3] - e, R)) / (2 * h)
                K = np.zeros((3, 3))
                K[(k + 2) % 3, (k + 1) % 3] = h
                K[(k + 1) % 3, (k + 2) % 3] = -h
                Rp = (np.eye(3) + K + K @ K / 2) @ R
                Rm = (np.eye(3) - K + K @ K / 2) @ R
                fd[:, 3 + k] = (L(pose[:3], Rp) - L(pose[:3], Rm)) / (2 * h)
        else:
            J = robot.inverse_jacobian(pose)
            fd = np.empty((4, 4))
            for k in range(4):
                e = np.zeros(4)
                e[k] = h
                fd[:, k] = (robot.ik(pose + e) - robot.ik(pose - e)) / (2 * h)
        worst = max(worst, float(np.max(np.abs(J - fd))))
    return worst


def jacobian_checks(robot, ctx):
    plt = pyplot()
    rng = np.random.default_rng(0)
    home = robot.home
    if robot.kind == "cable":
        span = np.array([0.1, 0.1, 0.1]) * np.ptp(robot.base, axis=0).max()
        pert = np.c_[rng.uniform(-1, 1, (20, 3)) * span, rng.uniform(-0.2, 0.2, (20, 3))]
    else:
        pert = np.c_[rng.uniform(-8, 8, (20, 3)), rng.uniform(-0.5, 0.5, (20, 1))]
    poses = home + pert
    if robot.kind == "h4":
        poses = poses[robot.ik_full(poses).ok]
    err = _fd_check(robot, np.vstack([home, poses]))
    # condition-number map over an x-y slice through the home pose
    n = 41 if ctx.quick else 121
    if robot.kind == "cable":
        r = 0.45 * np.ptp(robot.base[:, 0])
    else:
        r = 20.0
    xs = home[0] + np.linspace(-r, r, n)
    ys = home[1] + np.linspace(-r, r, n)
    X, Y = np.meshgrid(xs, ys)
    P = np.tile(home, (n * n, 1))
    P[:, 0] = X.ravel()
    P[:, 1] = Y.ravel()
    t0 = time.perf_counter()
    if robot.kind == "cable":
        J = robot.jacobian(P)
        ok = np.isfinite(J).all(axis=(1, 2))
    else:
        J, st = robot.inverse_jacobian(P)
        ok = st == 0
    cond = np.full(n * n, np.nan)
    if ok.any():
        s = np.linalg.svd(J[ok], compute_uv=False)
        cond[ok] = s[:, 0] / s[:, -1]
    dt = time.perf_counter() - t0
    C = cond.reshape(n, n)
    fig, ax = plt.subplots(figsize=(6, 5))
    im = ax.pcolormesh(X, Y, np.log10(C), shading="auto", cmap="viridis")
    fig.colorbar(im, ax=ax, label="log10 cond₂(J)")
    ax.set_xlabel("x"); ax.set_ylabel("y"); ax.set_aspect("equal")
    ax.set_title(f"Jacobian condition number, slice z = {home[2]:g}, orientation of home")
    fig.tight_layout()
    fig.savefig(ctx.figure_path("condition_map.png"), dpi=110)
    plt.close(fig)
    finite = C[np.isfinite(C)]
    what = "J (Su: l̇ = J[ṗ; ω])" if robot.kind == "cable" else "J⁻¹ = J_q⁻¹J_x (Eq. 35)"
    cond_home = float(np.linalg.cond(robot.jacobian(home) if robot.kind == "cable" else robot.inverse_jacobian(home)))
    md = (f"Analytic {what} against central finite differences of the inverse kinematics at the home "
          f"pose and {len(poses)} random nearby poses: max abs difference **{err:.2e}**.\n\n"
          f"Condition number at home: **{cond_home:.4g}**. Over the {n}×{n} slice "
          f"({ok.sum()} valid poses, computed in {dt * 1e3:.1f} ms): min {finite.min():.4g}, "
          f"median {np.median(finite):.4g}, max {finite.max():.4g}." if finite.size else "no valid pose in the slice")
    return Section("Jacobian checks and dexterity", md, ["condition_map.png"])
