"""The Python benchmark script runs and prints every goal row with finite figures.

A smoke run with a tiny N (figures meaningless, ratios not checked): it guards the
benchmark code itself — a broken baseline call or a renamed API would otherwise only be
seen when someone measures.
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# the rows of the performance table of the Rust-core issue, in order
GOAL_NAMES = [
    "cable IK + Jacobian", "det scan from poses (IK + J + det)", "det + sigma_min scan",
    "pk.roots degree 16, batched", "h4.fk all modes, batched", "h4.fk_track per step", "NNLS 6x6 batched",
    "NNLS 6x8 batched", "capacity margin, m = 8", "sag capacity margin, m = 8 (vs straight)",
    "sag capacity margin, FAST (vs straight)", "LCAA batched (J_S included in parakin)",
    "catenary equilibrium m = 6, cold", "tension distribution, m = 8", "simulate_tracking FAST 200 s @ 100 Hz",
    "Monte Carlo accuracy, exact FK",
]


def _run(*args: str) -> str:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "python"), str(ROOT / "tests"), env.get("PYTHONPATH", "")])
    r = subprocess.run([sys.executable, str(ROOT / "benches" / "bench_python.py"), *args], capture_output=True,
                       text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    return r.stdout


def test_goal_rows_all_printed_with_finite_times():
    out = _run("--only", "goals", "--n", "200", "--repeat", "1")
    rows = [ln for ln in out.splitlines() if "| 1 thr" in ln]
    assert [ln[:40].rstrip() for ln in rows] == GOAL_NAMES
    for ln in rows:
        t1 = float(re.search(r"1 thr\s+([0-9.]+) us", ln).group(1))
        t2 = float(re.search(r"2 thr\s+([0-9.]+) us", ln).group(1))
        assert math.isfinite(t1) and t1 > 0 and math.isfinite(t2) and t2 > 0, ln
        assert re.search(r"goal .*: (met|NOT met)", ln), ln


def test_latency_rows_all_printed():
    out = _run("--only", "latency", "--repeat", "1")
    rows = [ln for ln in out.splitlines() if ln.startswith("single call")]
    assert len(rows) == 5
    for ln in rows:
        assert float(re.search(r"([0-9.]+) us \| goal", ln).group(1)) > 0, ln


def test_scaling_rounds_and_median_printed():
    out = _run("--only", "scaling", "--n", "200", "--repeat", "1")
    rounds = [float(m.group(1)) for m in re.finditer(r"\| ([0-9.]+)x over 1 +\[N=200\]", out)]
    assert len(rounds) == 5 and all(math.isfinite(r) and r > 0 for r in rounds), out
    med = re.search(r"median of the rounds +([0-9.]+)x over 1 .*goal >= 1.7x: (met|NOT met)", out)
    assert med is not None, out
    # the printed median is the median of the printed rounds (to their 2 printed digits)
    assert abs(float(med.group(1)) - sorted(rounds)[2]) <= 0.006, out
