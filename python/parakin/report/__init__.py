"""Design reports (``parakin analyze``), the reproduction report (``parakin reproduce``),
their rendering, sections, plots and the command line."""

from __future__ import annotations

from .analyze import analyze, reproduce

__all__ = ["analyze", "reproduce"]
