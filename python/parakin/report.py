"""Design reports: ``parakin analyze ROBOT --out DIR`` and ``parakin reproduce --out DIR``.

A report is a list of sections; each section is a function ``(robot, ctx) -> Section``
registered for a robot kind with :func:`section`. Sections write their figures into the
output folder and return Markdown. The report is written as ``report.md`` and as a
self-contained ``report.html`` (figures inlined as base64 PNG).
"""

from __future__ import annotations

import base64
import html
import math
import re
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

_SECTIONS: dict[str, list[tuple[int, str, Callable]]] = {"cable": [], "h4": []}


@dataclass
class Section:
    title: str
    markdown: str
    figures: list[str] = field(default_factory=list)  # file names inside the output dir


@dataclass
class Context:
    out: Path
    progress: bool = True
    quick: bool = False
    timings: dict = field(default_factory=dict)

    def figure_path(self, name: str) -> Path:
        return self.out / name


def section(kind: str, order: int, title: str):
    """Register a report section for ``kind`` ("cable" | "h4" | "any")."""

    def deco(fn):
        kinds = ("cable", "h4") if kind == "any" else (kind,)
        for k in kinds:
            _SECTIONS[k].append((order, title, fn))
            _SECTIONS[k].sort(key=lambda t: t[0])
        return fn

    return deco


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def md_table(header, rows) -> str:
    def fmt(v):
        if isinstance(v, float):
            return f"{v:.6g}"
        return str(v)

    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(fmt(v) for v in r) + " |" for r in rows]
    return "\n".join(out)


def progress(iterable, ctx: Context, desc: str, total=None):
    if not ctx.progress:
        return iterable
    from tqdm.auto import tqdm

    return tqdm(iterable, desc=desc, total=total, leave=False)


# --- sections common to both kinds ----------------------------------------------------

@section("cable", 10, "Robot")
def _cable_robot(robot, ctx):
    plt = _plt()
    rows = [("cables m", robot.n_cables), ("platform mass [kg]", robot.mass), ("weight [N]", robot.weight),
            ("g [m/s²]", robot.g), ("cable mass [kg/m]", ", ".join(f"{v:g}" for v in robot.cable_mass)),
            ("EA [N]", "inextensible" if robot.ea is None else ", ".join(f"{v:g}" for v in robot.ea)),
            ("tension bounds [N]", f"[{robot.f_min.min():g}, {robot.f_max.max():g}]"),
            ("home pose", np.array2string(robot.home, precision=4))]
    anchors = md_table(["i", "base a_i [m] (world)", "platform b_i [m] (platform)"],
                       [(i, np.array2string(a, precision=3), np.array2string(b, precision=3))
                        for i, (a, b) in enumerate(zip(robot.base, robot.platform))])
    ik = robot.ik_full(robot.home)
    from .reference.kinematics import rotation_zyx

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


@section("h4", 10, "Robot")
def _h4_robot(robot, ctx):
    plt = _plt()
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
    from .reference.kinematics import rotation_zyx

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


@section("any", 20, "Jacobian checks and dexterity")
def _jacobian_section(robot, ctx):
    plt = _plt()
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


# --- writer -----------------------------------------------------------------------------

def _write(out: Path, title: str, intro: str, sections: list[Section], elapsed: float) -> Path:
    md = [f"# {title}", "", intro, ""]
    for s in sections:
        md += [f"## {s.title}", "", s.markdown, ""]
        for f in s.figures:
            md += [f"![{f}]({f})", ""]
    md += [f"_Report generated by parakin in {elapsed:.1f} s._", ""]
    text = "\n".join(md)
    (out / "report.md").write_text(text)
    (out / "report.html").write_text(_html(title, text, out))
    return out / "report.md"


def _html(title, md_text, out: Path) -> str:
    """Minimal Markdown → self-contained HTML (tables, headings, images, paragraphs)."""
    lines = md_text.split("\n")
    body, i = [], 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("|"):
            rows = []
            while i < len(lines) and lines[i].startswith("|"):
                rows.append(lines[i])
                i += 1
            cells = [[c.strip() for c in r.strip("|").split("|")] for r in rows if not re.match(r"^\|(-+\|)+$", r)]
            t = ["<table>"]
            for k, r in enumerate(cells):
                tag = "th" if k == 0 else "td"
                t.append("<tr>" + "".join(f"<{tag}>{_inline(c)}</{tag}>" for c in r) + "</tr>")
            body.append("\n".join(t) + "</table>")
            continue
        m = re.match(r"^!\[(.*)\]\((.*)\)$", line)
        if m:
            p = out / m.group(2)
            if p.exists():
                data = base64.b64encode(p.read_bytes()).decode()
                body.append(f'<p><img alt="{html.escape(m.group(1))}" src="data:image/png;base64,{data}"/></p>')
        elif line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            body.append(f"<h{level}>{_inline(line[level:].strip())}</h{level}>")
        elif line.strip():
            body.append(f"<p>{_inline(line)}</p>")
        i += 1
    css = ("body{font-family:sans-serif;max-width:60em;margin:auto;padding:1em}"
           "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:2px 6px;font-size:90%}"
           "img{max-width:100%}")
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
            f"<style>{css}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")


def _inline(s: str) -> str:
    s = html.escape(s)
    s = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", s)
    s = re.sub(r"`(.+?)`", r"<code>\1</code>", s)
    s = re.sub(r"(?<![\w*])_(.+?)_(?!\w)", r"<i>\1</i>", s)
    return s


def analyze(robot, out, *, progress: bool = True, quick: bool = False) -> Path:
    """Write the design report of ``robot`` into folder ``out``; returns the Markdown path."""
    from . import report_sections  # noqa: F401  (registers the later sections)

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ctx = Context(out=out, progress=progress, quick=quick)
    t0 = time.perf_counter()
    sections = []
    todo = _SECTIONS[robot.kind]
    for order, title, fn in progress_iter(todo, ctx):
        ts = time.perf_counter()
        try:
            sections.append(fn(robot, ctx))
        except Exception as exc:  # a failing section is reported, not hidden
            sections.append(Section(title, f"**This section failed:** `{type(exc).__name__}: {exc}`"))
        ctx.timings[title] = time.perf_counter() - ts
    elapsed = time.perf_counter() - t0
    timing = md_table(["section", "time [s]"], [(k, round(v, 3)) for k, v in ctx.timings.items()])
    sections.append(Section("Timing", timing))
    intro = (f"Design report for **{robot.name}** ({robot.kind}). Conventions: see CONVENTIONS.md "
             "(SI units for statics; the H4 chapter preset keeps the chapter's numbers as printed).")
    return _write(out, f"parakin design report: {robot.name}", intro, sections, elapsed)


def progress_iter(todo, ctx):
    return progress(todo, ctx, "report sections", total=len(todo))


def reproduce(out, *, progress: bool = True) -> Path:
    """Every number checked from both seeds: published beside computed, status and reason."""
    from .reproduce import collect

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    entries = collect()
    sections = []
    for source, title in (("Su2001", "Su et al. 2001 (FAST cable robot)"), ("H4chapter", "H4 chapter")):
        rows = []
        for e in entries:
            if e["source"] != source:
                continue
            rows.append((e["item"], _short(e["published"]), _short(e["computed_value"]), e["status"],
                         e["reason"]))
        counts = {}
        for r in rows:
            counts[r[3]] = counts.get(r[3], 0) + 1
        summary = ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
        sections.append(Section(title, f"{len(rows)} items: {summary}.\n\n" +
                                md_table(["item", "published", "computed", "status", "reason"], rows)))
    elapsed = time.perf_counter() - t0
    intro = ("Every number of the two seed documents that parakin checks, with the published value beside the "
             "computed one. Status: *reproduced* (to the printed digits), *reproduced-under-convention* (with the "
             "stated convention), *not-reproducible* (with the reason). Where a printed value contradicts the "
             "paper's own definitions, parakin follows the definitions.")
    return _write(out, "parakin reproduction report", intro, sections, elapsed)


def _short(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (list, tuple, np.ndarray)):
        a = np.asarray(v, dtype=object).ravel()
        if a.size > 8:
            return "[" + ", ".join(_short(x) for x in a[:8]) + ", …]"
        return "[" + ", ".join(_short(x) for x in a) + "]"
    if isinstance(v, (np.floating,)):
        return f"{float(v):.6g}"
    return str(v).replace("|", "/").replace("\n", " ")
