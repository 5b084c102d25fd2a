"""The seed papers: their printed values and the reproduction entries checked against them.

One module per paper: :mod:`parakin.papers.su2001` (Su et al. 2001, the FAST cable robot)
and :mod:`parakin.papers.h4_chapter` (the H4 chapter). Each holds the paper's printed
numbers as named constants and a list ``REPRODUCTIONS`` of entries (dicts):

* ``source`` ("Su2001" | "H4chapter"), ``item`` (the statement checked),
* ``published`` (the printed value or statement),
* ``computed`` (zero-argument callable evaluating it with the public parakin API),
* ``status`` (one of :data:`STATUSES`), ``reason``,
* optional ``tolerance`` (absolute, replaces half a unit of the last printed digit) and
  ``compare`` ("direction": compare unit vectors).

:func:`collect` evaluates every entry for the reproduction report; :func:`entry` looks one
up by its ``item`` text (the key the test oracles use for their own computed values).
"""

from __future__ import annotations

from . import h4_chapter, su2001

STATUSES = ("reproduced", "reproduced-under-convention", "not-reproducible")

#: The paper modules, in report order.
PAPERS = (su2001, h4_chapter)


def entry(item: str) -> dict:
    """The entry (not evaluated) whose ``item`` text is ``item``; ``KeyError`` if none."""
    for mod in PAPERS:
        for e in mod.REPRODUCTIONS:
            if e["item"] == item:
                return e
    raise KeyError(f"no reproduction entry with item {item!r}")


def collect() -> list[dict]:
    """All entries of all papers, each a copy with ``module`` (the paper module's name) and
    ``computed_value`` (the evaluated ``computed``; an exception is recorded as the string
    ``"error: Type: message"`` with ``error=True``, shown in the report and failed by the
    regression tests)."""
    out = []
    for mod in PAPERS:
        name = mod.__name__.rsplit(".", 1)[-1]
        for e in mod.REPRODUCTIONS:
            e = dict(e)
            e["module"] = name
            try:
                e["computed_value"] = e["computed"]()
            except Exception as exc:  # noqa: BLE001 - reported, not hidden
                e["computed_value"] = f"error: {type(exc).__name__}: {exc}"
                e["error"] = True
            out.append(e)
    return out


__all__ = ["STATUSES", "PAPERS", "collect", "entry", "su2001", "h4_chapter"]
