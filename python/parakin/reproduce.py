"""Collect the ``REPRODUCTIONS`` lists of the reference modules for the reproduction report.

Each entry: ``source`` ("Su2001" | "H4chapter"), ``item``, ``published``, ``computed``
(zero-argument callable), ``status`` ("reproduced" | "reproduced-under-convention" |
"not-reproducible"), ``reason``.
"""

from __future__ import annotations

import importlib
import pkgutil

STATUSES = ("reproduced", "reproduced-under-convention", "not-reproducible")


def collect() -> list[dict]:
    """All entries, with ``computed_value`` evaluated (errors are reported as such)."""
    from . import reference

    out = []
    for info in sorted(pkgutil.iter_modules(reference.__path__), key=lambda i: i.name):
        mod = importlib.import_module(f"{reference.__name__}.{info.name}")
        for e in getattr(mod, "REPRODUCTIONS", []):
            e = dict(e)
            e["module"] = info.name
            try:
                e["computed_value"] = e["computed"]()
            except Exception as exc:  # shown in the report, and failed by the regression test
                e["computed_value"] = f"error: {type(exc).__name__}: {exc}"
                e["error"] = True
            out.append(e)
    return out
