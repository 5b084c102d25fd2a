"""Report section: H4 forward kinematics (chapter §3.2)."""

from __future__ import annotations

import numpy as np

from ..render import Section, md_table, pyplot


def h4_forward_kinematics(robot, ctx):
    """Assembly modes of the chapter's example (§3.2.2), an IK∘FK round trip, κ at home
    and the degree-8 polynomial over T with its real roots."""
    plt = pyplot()
    rows = []
    ex_pose = np.array([5.0, -5.0, -30.0, np.pi / 6])
    q_ex = robot.ik_full(ex_pose)
    md = []
    if q_ex.ok:
        res = robot.fk(q_ex.q)
        for p, b, r in zip(res.poses, res.branches, res.residuals):
            rows.append((np.array2string(p, precision=4), b.tolist(), float(r.max()),
                         float(np.tan(p[3] / 2))))
        md.append(f"**Assembly modes** for q = IK(5, −5, −30, π/6) = {np.array2string(q_ex.q, precision=3)} "
                  f"(chapter §3.2.2 prints (5, −5, −30, 0.524) and (3, −7.95, −14.58, −2.47), T = 0.268 and "
                  f"−2.882):\n\n" + md_table(["pose (x, y, z, θ)", "branches", "max residual", "T = tan(θ/2)"], rows))
    # IK∘FK round trip on random poses near home
    rng = np.random.default_rng(0)
    n = 100 if ctx.quick else 400
    P = robot.home + np.c_[rng.uniform(-10, 10, (n, 3)), rng.uniform(-1.5, 1.5, (n, 1))]
    ik = robot.ik_full(P)
    P, Q = P[ik.ok], ik.q[ik.ok]
    fkb = robot.fk(Q)
    err = []
    for i in range(len(P)):
        k = int(fkb.count[i])
        if k == 0:
            err.append(np.inf)
            continue
        d = np.max(np.abs(fkb.poses[i, :k, :3] - P[i, :3]), axis=1)
        dth = np.abs(np.mod(fkb.poses[i, :k, 3] - P[i, 3] + np.pi, 2 * np.pi) - np.pi)
        err.append(float(np.min(np.maximum(d, dth))))
    err = np.array(err)
    maxres = float(np.nanmax(fkb.residuals)) if fkb.residuals.size else float("nan")
    md.append(f"**IK∘FK round trip** on {len(P)} random reachable poses: pose recovered in every case: "
              f"**{bool(np.all(err < 1e-7))}**, max pose error {err.max():.2e}, max closure residual "
              f"(Eq. 14, all modes) {maxres:.2e}; modes per q: {np.bincount(fkb.count.astype(int)).tolist()} "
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
        T = np.linspace(-4, 2, 800)
        v = np.polyval(c, T) / np.max(np.abs(c))
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(T, np.sign(v) * np.log10(1 + np.abs(v) * 1e6), lw=1.5)
        rts = res.roots[res.roots.imag == 0].real
        ax.plot(rts, np.zeros_like(rts), "o", color="tab:red", label="real roots")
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
    return Section("Forward kinematics", "\n\n".join(md), figs)
