"""``parakin analyze ROBOT --out DIR`` and ``parakin reproduce --out DIR``.

A design report is the explicit list of sections for the robot's kind
(:data:`parakin.report.sections.SECTIONS`, minus the
sections a paper preset leaves out: :func:`~parakin.report.sections.sections_for`); each section is a function
``(robot, ctx) -> Section`` that writes its figures into the output folder and returns
Markdown. The report is written as ``report.md`` and as a self-contained ``report.html``.
"""

from __future__ import annotations

import time
from pathlib import Path

from ..papers import collect
from . import render
from .render import Context, Section, md_table, short, write_report
from .sections import sections_for


def analyze(robot, out, *, progress: bool = True, quick: bool = False) -> Path:
    """Write the design report of ``robot`` into folder ``out``; returns the Markdown path."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ctx = Context(out=out, progress=progress, quick=quick)
    t0 = time.perf_counter()
    sections = []
    todo = sections_for(robot)
    for title, fn in render.progress(todo, ctx, "report sections", total=len(todo)):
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
    return write_report(out, f"parakin design report: {robot.name}", intro, sections, elapsed)



def reproduce(out, *, progress: bool = True) -> Path:
    """Every number checked from both seeds: published beside computed, status and reason."""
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
            rows.append((e["item"], short(e["published"]), short(e["computed_value"]), e["status"],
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
    return write_report(out, "parakin reproduction report", intro, sections, elapsed)


__all__ = ["analyze", "reproduce"]
