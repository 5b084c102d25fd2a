"""Dense workspace scans (``pk.scan``, ``pk.grid``, ``pk.find_singularity``).

Modules: :mod:`~parakin.scans.grid` (lazy pose grids), :mod:`~parakin.scans.metrics` (the
metric table and registry), :mod:`~parakin.scans.run` (chunked evaluation, reductions,
Dask), :mod:`~parakin.scans.result` (results, export), :mod:`~parakin.scans.search`
(singularity search). The package is named ``scans`` so that ``parakin.scan`` stays the
function.
"""

from __future__ import annotations

from .grid import NOT_EVALUATED, Grid, grid
from .metrics import MetricSpec, metrics_for, register_metric
from .result import ScanResult, Summary, load_scan
from .run import scan
from .search import SingularitySearch, find_singularity

__all__ = ["scan", "grid", "Grid", "ScanResult", "Summary", "load_scan", "register_metric", "metrics_for",
           "MetricSpec", "find_singularity", "SingularitySearch", "NOT_EVALUATED"]
